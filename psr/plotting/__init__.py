"""Figures, and the design explorer's page. matplotlib (and plotly, for the page) is
imported inside each function, so the core never needs it.

The package sits above the model (docs/architecture.md): it draws what the model
computes and imports nothing from the config layer or the front ends. By topic:

- :mod:`psr.plotting.workspace`: one design's workspace (paper Fig. 3), the lookup
  table's interpolation error, the workspace validation path;
- :mod:`psr.plotting.study`: the parameter study and its refinement (Tables II and III,
  Fig. 4, the continuous optima, grid convergence, the polygon ensemble);
- :mod:`psr.plotting.robust`: the robust designs (the worst case over the build
  tolerance, psr/robust.py);
- :mod:`psr.plotting.motion`: profiles, boat motion, replay, the IMU comparison, the rig
  at a pose and its animation;
- :mod:`psr.plotting.forces`: forces and torques, static force maps, a sized rig;
- :mod:`psr.plotting.twin`: a motion file's run in the MuJoCo twin (psr.twin);
- :mod:`psr.plotting.explorer`: the design explorer's page (reports/explorer.html);
- :mod:`psr.plotting.common`: what they share; every figure is written by
  :func:`psr.plotting.common.save_figure`.

Every public name is here too: ``from psr import plotting; plotting.plot_rig(...)``.
"""

from .common import GIF_MARK, JPEG_MARK
from .explorer import EXPLORER_DIV, explorer_figure, explorer_html, write_explorer
from .forces import plot_force_maps, plot_forces, plot_sizing
from .motion import (ANIMATION_DPI, ANIMATION_INCHES, MAX_GIF_FRAMES, animate_rig, draw_rig, frame_plan, marker_path,
                     plot_boat_profile, plot_imu_comparison, plot_profile, plot_replay, plot_rig)
from .robust import plot_robust
from .study import (plot_convergence, plot_optimal_workspaces, plot_optimum, plot_polygon_sensitivity,
                    plot_study_area, plot_study_force)
from .twin import plot_simulation
from .workspace import (plot_coupling, plot_interpolation_error, plot_validation_path,
                        plot_workspace_with_slider_curves, slider_curves)

__all__ = ["ANIMATION_DPI", "ANIMATION_INCHES", "EXPLORER_DIV", "GIF_MARK", "JPEG_MARK", "MAX_GIF_FRAMES",
           "animate_rig", "draw_rig", "explorer_figure", "explorer_html", "frame_plan", "marker_path", "plot_boat_profile",
           "plot_convergence", "plot_coupling", "plot_force_maps", "plot_forces", "plot_imu_comparison",
           "plot_interpolation_error", "plot_optimal_workspaces", "plot_optimum", "plot_polygon_sensitivity",
           "plot_profile", "plot_replay", "plot_rig", "plot_robust", "plot_simulation", "plot_sizing",
           "plot_study_area", "plot_study_force", "plot_validation_path", "plot_workspace_with_slider_curves",
           "slider_curves", "write_explorer"]
