"""Figures. matplotlib is imported inside each function, so the core never needs it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import shapely

from .workspace import Sweep, Workspace, surge_sway


def _figure(figsize=(6.0, 5.4)):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=figsize, constrained_layout=True)
    return plt, fig, ax


def _draw_region(ax, geometry, **style):
    for part in getattr(geometry, "geoms", [geometry]):
        if part.is_empty:
            continue
        x, y = part.exterior.xy
        ax.fill(x, y, **style)
        for ring in part.interiors:
            hx, hy = ring.xy
            ax.fill(hx, hy, color="white")


def _axes(ax, title):
    ax.set_xlabel("roll (deg)")
    ax.set_ylabel("pitch (deg)")
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
    ax.set_title(title, fontsize=10)


def _save(plt, fig, path):
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130)
    plt.close(fig)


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


def plot_workspace_with_slider_curves(sweep: Sweep, valid: np.ndarray, workspace: Workspace, path) -> None:
    """Paper Fig. 3a analogue: the workspace with the slider curves S1, S2, S3."""
    plt, fig, ax = _figure()
    _draw_region(ax, workspace.geometry, color="0.85", label="workspace")
    colors = {"S1": "tab:blue", "S2": "tab:red", "S3": "tab:green"}
    for name, curves in slider_curves(sweep, valid).items():
        for k, c in enumerate(curves):
            ax.plot(c[:, 0], c[:, 1], color=colors[name], lw=1.2, label=name if k == 0 else None)
    d = sweep.design
    _axes(ax, f"workspace, r = {d.r:g}, l = {d.l:g}, d = {d.d:g}: {workspace.area_deg2:.0f} deg$^2$, "
              f"{workspace.pieces} piece(s)")
    ax.legend(loc="upper right", fontsize=8)
    _save(plt, fig, path)


def plot_coupling(sweep: Sweep, valid: np.ndarray, quantity: str, path, polygon: shapely.Polygon | None = None) -> None:
    """Paper Fig. 3b analogue: the valid grid points coloured by yaw, surge or sway."""
    values = {"yaw": sweep.yaw_deg, "surge": surge_sway(sweep)[0], "sway": surge_sway(sweep)[1]}[quantity]
    unit = "deg" if quantity == "yaw" else "r"
    plt, fig, ax = _figure()
    order = np.argsort(np.abs(values[valid]))  # largest on top, where the sheets overlap
    sc = ax.scatter(sweep.roll_deg[valid][order], sweep.pitch_deg[valid][order], c=values[valid][order],
                    s=2, cmap="viridis" if quantity == "yaw" else "coolwarm", rasterized=True)
    fig.colorbar(sc, ax=ax, label=f"{quantity} ({unit})", shrink=0.8)
    if polygon is not None:
        x, y = polygon.exterior.xy
        ax.plot(x, y, "k--", lw=1.2, label="scoring polygon")
        ax.legend(loc="upper right", fontsize=8)
    d = sweep.design
    _axes(ax, f"{quantity} coupling, r = {d.r:g}, l = {d.l:g}, d = {d.d:g}")
    _save(plt, fig, path)
