"""psr: design study and motion files for 3-PSR parallel mechanisms (Talke et al. 2019)."""

from .design import Design, DesignError, NoHomePose, rail_directions
from .forward import (GridSolution, NoSolution, PointSolution, Pose, evaluate_pose, forward,
                      solve_grid, solve_points)

__all__ = [
    "Design", "DesignError", "NoHomePose", "NoSolution", "GridSolution", "PointSolution", "Pose",
    "evaluate_pose", "forward", "rail_directions", "solve_grid", "solve_points",
]
__version__ = "0.1.0"
