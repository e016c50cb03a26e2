"""psr: design study and motion files for 3-PSR parallel mechanisms (Talke et al. 2019).

The package is built in layers that never import upward, bottom to top: validation
primitives, files, the geometry (:mod:`psr.model`, :mod:`psr.forward`,
:mod:`psr.workspace`), the physics (:mod:`psr.dynamics`, :mod:`psr.waves`,
:mod:`psr.rig`), motion (:mod:`psr.lookup`, :mod:`psr.inverse`, :mod:`psr.motion`,
:mod:`psr.export`, :mod:`psr.imu`), the study (:mod:`psr.study`, :mod:`psr.refine`,
:mod:`psr.robust`, :mod:`psr.explorer`), the config layer (:mod:`psr.config`), the MuJoCo
twin (:mod:`psr.twin`, MuJoCo an optional dependency), presentation (:mod:`psr.plotting`)
and the front ends (:mod:`psr.sizing`, :mod:`psr.cli`).
docs/architecture.md draws the layers and says what each module owns.
"""

from . import _entry

if _entry.started_as_command():  # before numpy and CasADi load: a Ctrl-C now exits in one line
    _entry.install()

from .design import Design, DesignError, NoHomePose, rail_directions  # noqa: E402
from .forward import (GridSolution, NoSolution, PointSolution, Pose, evaluate_pose, forward,  # noqa: E402
                      solve_grid, solve_points)

__all__ = [
    "Design", "DesignError", "NoHomePose", "NoSolution", "GridSolution", "PointSolution", "Pose",
    "evaluate_pose", "forward", "rail_directions", "solve_grid", "solve_points",
]
__version__ = "0.1.0"
