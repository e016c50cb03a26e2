"""psr: design study and motion files for 3-PSR parallel mechanisms (Talke et al. 2019).

Modules, in the order the data flows: :mod:`psr.model` (the equations, in CasADi),
:mod:`psr.forward` (forward kinematics), :mod:`psr.workspace` (one design's workspace),
:mod:`psr.config` and :mod:`psr.study` (the parameter study), :mod:`psr.refine` (the
study beyond its grid: continuous optimum, discretisation error, polygon sensitivity),
:mod:`psr.rig`, :mod:`psr.lookup` and :mod:`psr.inverse` (path generation), :mod:`psr.waves` and
:mod:`psr.motion` (motion profiles), :mod:`psr.export` and :mod:`psr.imu` (the rig's
files and its measurements), :mod:`psr.plotting` (figures), :mod:`psr.explorer` (the
design explorer's page).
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
