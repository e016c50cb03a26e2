"""Figures of one design's workspace in the roll-pitch plane: the slider curves (paper
Fig. 3a), the coupling of yaw, surge and sway (Fig. 3b), the lookup table's interpolation
error and the workspace validation path (Fig. 4)."""

from __future__ import annotations

import numpy as np
import shapely

from ..workspace import Sweep, Workspace, surge_sway
from . import common
from .common import draw_region, new_figure, roll_pitch_axes


def slider_curves(sweep: Sweep, valid: np.ndarray, count: int = 3) -> dict[str, list[np.ndarray]]:
    """Paths (roll, pitch) traced by moving one slider with the other two fixed.

    S2: slider 2 moves (a row of the grid); S3: slider 3 moves (a column); S1: slider 1
    moves, the same as sliders 2 and 3 moving together the other way (a diagonal).
    ``count`` curves each, at different heights of the other sliders; each curve is
    cut where the constraints stop holding.
    """
    n = sweep.grid.n
    rp = np.stack([sweep.roll_deg, sweep.pitch_deg], axis=-1)
    picks = np.linspace(0.3, 0.7, count)
    lines = {"S1": [], "S2": [], "S3": []}
    for f in picks:
        k = int(round(f * (n - 1)))
        lines["S2"].append(np.where(valid[:, k, None], rp[:, k], np.nan))
        lines["S3"].append(np.where(valid[k, :, None], rp[k, :], np.nan))
        offset = k - n // 2
        idx = np.arange(max(0, offset), min(n, n + offset))
        lines["S1"].append(np.where(valid[idx, idx - offset, None], rp[idx, idx - offset], np.nan))
    return lines


def plot_workspace_with_slider_curves(sweep: Sweep, valid: np.ndarray, workspace: Workspace, path,
                                      boundary_area_deg2: float | None = None) -> None:
    """Paper Fig. 3a analogue: the workspace with the slider curves S1, S2, S3.

    The title gives ``boundary_area_deg2`` (deg^2), the boundary rule's area the study
    ranks by (:func:`psr.workspace.workspace_areas`), with the whole cells' area
    (``workspace.area_deg2``, the paper's rule) beside it; without it, the whole cells'."""
    plt, fig, ax = new_figure()
    draw_region(ax, workspace.geometry, color="0.85", label="workspace")
    colors = {"S1": "tab:blue", "S2": "tab:red", "S3": "tab:green"}
    for name, curves in slider_curves(sweep, valid).items():
        for k, c in enumerate(curves):
            ax.plot(c[:, 0], c[:, 1], color=colors[name], lw=1.2, label=name if k == 0 else None)
    d = sweep.design
    if boundary_area_deg2 is None:
        area = f"{workspace.area_deg2:.0f} deg$^2$ (whole cells)"
    else:
        area = (f"{boundary_area_deg2:.0f} deg$^2$ (boundary rule, as ranked; "
                f"whole cells {workspace.area_deg2:.0f} deg$^2$)")
    roll_pitch_axes(ax, f"workspace, r = {d.r:g}, l = {d.l:g}, d = {d.d:g}, {workspace.pieces} piece(s)\n{area}")
    ax.legend(loc="upper right", fontsize=8)
    common.save_figure(plt, fig, path)


def plot_coupling(sweep: Sweep, valid: np.ndarray, quantity: str, path, polygon: shapely.Polygon | None = None) -> None:
    """Paper Fig. 3b analogue: the valid grid points coloured by yaw, surge or sway."""
    values = {"yaw": sweep.yaw_deg, "surge": surge_sway(sweep)[0], "sway": surge_sway(sweep)[1]}[quantity]
    unit = "deg" if quantity == "yaw" else "r"
    plt, fig, ax = new_figure()
    order = np.argsort(np.abs(values[valid]))  # largest on top, where the sheets overlap
    sc = ax.scatter(sweep.roll_deg[valid][order], sweep.pitch_deg[valid][order], c=values[valid][order],
                    s=2, cmap="viridis" if quantity == "yaw" else "coolwarm", rasterized=True)
    fig.colorbar(sc, ax=ax, label=f"{quantity} ({unit})", shrink=0.8)
    if polygon is not None:
        x, y = polygon.exterior.xy
        ax.plot(x, y, "k--", lw=1.2, label="scoring polygon")
        ax.legend(loc="upper right", fontsize=8)
    d = sweep.design
    roll_pitch_axes(ax, f"{quantity} coupling, r = {d.r:g}, l = {d.l:g}, d = {d.d:g}")
    common.save_figure(plt, fig, path)


def plot_interpolation_error(errors, path) -> None:
    """Map of the three-axis interpolation's error over the workspace (degrees, log colour)."""
    from matplotlib.colors import LogNorm

    plt, fig, ax = new_figure()
    e = errors["error_deg"].to_numpy()
    ok = np.isfinite(e) & (e > 0)
    sc = ax.scatter(errors["roll_deg"][ok], errors["pitch_deg"][ok], c=e[ok], s=3, cmap="magma",
                    norm=LogNorm(vmin=max(e[ok].min(), 1e-5), vmax=e[ok].max()), rasterized=True)
    fig.colorbar(sc, ax=ax, label="interpolation error (deg)", shrink=0.8)
    near = errors["nearest_deg"].to_numpy()
    roll_pitch_axes(ax, f"Eq. 17 interpolation: mean {np.nanmean(e):.4f}, 95 % {np.nanpercentile(e, 95):.4f}, "
              f"max {np.nanmax(e):.4f} deg\n(nearest table point: mean {near.mean():.4f} deg)")
    common.save_figure(plt, fig, path)


def plot_validation_path(region, path_deg, path, levels=None) -> None:
    """The validation path on the rig's workspace (paper Fig. 4); the legend below the axes."""
    plt, fig, ax = new_figure(figsize=(6.0, 5.9))
    draw_region(ax, region.geometry, color="tab:orange", alpha=0.4, label="ball-joint workspace")
    ax.plot(path_deg[:, 0], path_deg[:, 1], "k--", lw=1, label="validation path")
    sets = f" (level sets {', '.join(f'{p:.0%}' for p in levels)})" if levels else ""
    roll_pitch_axes(ax, "workspace validation path" + sets)
    fig.legend(loc="outside lower center", ncol=2, fontsize=8)
    common.save_figure(plt, fig, path)
