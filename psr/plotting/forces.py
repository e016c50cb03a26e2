"""Figures of forces and sizing: belt forces and torques over a profile against the
motors' curve, static forces over a workspace, and a sized rig (psr size)."""

from __future__ import annotations

import numpy as np
import shapely

from ..workspace import Sweep
from . import common
from .common import draw_region, new_figure, roll_pitch_axes


def plot_forces(forces, motor, path) -> None:
    """Belt force and motor torque of each slider over time, the torque against what the
    motor has at that moment (its pull-out curve over the safety factor), and every tick's
    torque against speed on the curve. Each panel's legend sits beside it, off the data."""
    plt, fig, _ = new_figure(figsize=(8.0, 7.5))
    fig.clf()
    axes = fig.subplots(3, 1)
    colours = ("tab:blue", "tab:orange", "tab:green")
    t = forces.t_s
    for i, c in enumerate(colours):
        axes[0].plot(t, forces.force_n[:, i], color=c, lw=1, label=f"slider {i + 1}")
        axes[1].plot(t, np.abs(forces.torque_nm[:, i]), color=c, lw=1, label=f"slider {i + 1} needs")
        axes[1].plot(t, forces.available_nm[:, i], color=c, lw=0.8, ls="--", label=f"slider {i + 1} has")
        axes[2].plot(np.abs(forces.speed_rev_s[:, i]), np.abs(forces.torque_nm[:, i]), ".", ms=2, color=c,
                     label=f"slider {i + 1}")
    curve = np.asarray(motor.pullout_curve)
    axes[2].plot(curve[:, 0], curve[:, 1], "k-", lw=1.5, label="pull-out curve")
    axes[2].plot(curve[:, 0], curve[:, 1] / motor.safety_factor, "k--", lw=1, label=f"/ {motor.safety_factor:g}")
    axes[0].set_ylabel("belt force (N)")
    axes[1].set_ylabel("|torque| (N m)")
    axes[1].set_xlabel("time (s)")
    axes[0].set_xlabel("time (s)")
    axes[2].set_xlabel("motor speed (rev/s)")
    axes[2].set_ylabel("|torque| (N m)")
    least = float(np.min(forces.min_margin))
    axes[0].set_title(f"forces and torques: least margin {least:.2f} (available / required)", fontsize=10)
    for a in axes:
        a.grid(alpha=0.3)
        # beside the axes: inside, "best" still covered the force curves
        a.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False, markerscale=3)
    fig.set_layout_engine("constrained")
    common.save_figure(plt, fig, path)


def plot_force_maps(sweep: Sweep, fmap, path, workspace=None) -> None:
    """Static belt force of each slider and the condition number of the input-output
    Jacobian over the rig's workspace (``fmap.valid``), outlined, on the physical branch
    drawn in grey around it: where the kinematic-lock corners cost force.

    Colour is spent on the workspace alone: the three force panels share one linear scale,
    the workspace's least to largest force of any slider (outside it the forces grow
    without bound towards kinematic lock); the condition number's scale is linear too,
    its least to largest in the workspace, the largest the title's figure.
    """
    plt, fig, _ = new_figure(figsize=(11.0, 8.8))
    fig.clf()
    axes = fig.subplots(2, 2).ravel()
    on_branch = fmap.solved & np.isfinite(fmap.condition)
    inside, outside = on_branch & fmap.valid, on_branch & ~fmap.valid
    roll, pitch = sweep.roll_deg[inside], sweep.pitch_deg[inside]
    force = fmap.force_n[inside]
    lo, hi = (float(force.min()), float(force.max())) if force.size else (0.0, 1.0)

    def branch(ax):
        ax.scatter(sweep.roll_deg[outside], sweep.pitch_deg[outside], s=5, color="0.85", rasterized=True,
                   label="outside the workspace", gid="outside")

    for i in range(3):
        branch(axes[i])
        order = np.argsort(np.abs(force[:, i]))  # largest on top where the sheets overlap
        sc = axes[i].scatter(roll[order], pitch[order], c=force[order, i], s=5, cmap="magma", vmin=lo, vmax=hi,
                             rasterized=True)
        span = f"{force[:, i].min():.0f} .. {force[:, i].max():.0f} N" if force.size else "none"
        roll_pitch_axes(axes[i], f"slider {i + 1}: static belt force, {span} in the workspace")
        fig.colorbar(sc, ax=axes[i], label="force (N)", shrink=0.8)
    cond = fmap.condition[inside]
    order = np.argsort(cond)
    branch(axes[3])
    sc = axes[3].scatter(roll[order], pitch[order], c=cond[order], s=5, cmap="viridis", rasterized=True)
    fig.colorbar(sc, ax=axes[3], label="condition number of dx/dh", shrink=0.8)
    roll_pitch_axes(axes[3], f"input-output Jacobian: condition up to {fmap.max_condition:.3g} in the workspace")
    if workspace is not None:
        for a in axes:
            for part in getattr(workspace, "geoms", [workspace]):
                x, y = part.exterior.xy
                a.plot(x, y, "c-", lw=1.2)
        axes[0].plot([], [], "c-", lw=1.2, label="the rig's workspace")
    if roll.size:  # the view is the workspace's, with a margin of the branch around it
        pad = 0.15 * max(np.ptp(roll), np.ptp(pitch), 1.0)
        for a in axes:
            a.set_xlim(roll.min() - pad, roll.max() + pad)
            a.set_ylim(pitch.min() - pad, pitch.max() + pad)
    handles, names = axes[0].get_legend_handles_labels()
    fig.legend(handles, names, loc="outside lower center", ncol=len(names), fontsize=8, markerscale=2.5)
    d = sweep.design
    fig.suptitle(f"static forces over the workspace, l = {d.l:g} r, d = {d.d:g} r, gamma = {d.gamma_deg:g} deg",
                 fontsize=11)
    common.save_figure(plt, fig, path)


def plot_sizing(workspace, envelopes, forces, path, title: str = "") -> None:
    """A sized rig (psr size, docs/sizing.md): left, the requirement's roll-pitch samples
    and their convex envelope inside the rig's workspace (``workspace``, a
    :class:`psr.workspace.Workspace`); right, the least torque margin of the three motors
    over time for each requirement profile (``forces``: (label, ProfileForces) pairs),
    against 1 (the pull-out curve over the safety factor)."""
    plt, fig, _ = new_figure(figsize=(11.0, 4.8))
    fig.clf()
    left, right = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1, 1.4]})
    draw_region(left, workspace.geometry, color="tab:blue", alpha=0.25, lw=0)
    colours = ("tab:red", "tab:orange", "tab:purple", "tab:brown", "tab:pink")
    for k, (label, roll, pitch) in enumerate(envelopes):
        c = colours[k % len(colours)]
        left.plot(roll, pitch, ".", ms=1.5, color=c, alpha=0.5)
        pts = shapely.MultiPoint(np.stack([roll, pitch], 1)).convex_hull
        if pts.geom_type == "Polygon":
            x, y = pts.exterior.xy
            left.plot(x, y, "-", color=c, lw=1.2, label=f"{label}: envelope")
    left.plot([], [], "s", color="tab:blue", alpha=0.25, label="the rig's workspace")
    roll_pitch_axes(left, "requirement in the workspace")
    left.legend(fontsize=7, loc="lower center")
    for k, (label, f) in enumerate(forces):
        margin = np.min(np.where(np.isfinite(f.margin), f.margin, np.nan), axis=1)
        right.plot(f.t_s, margin, lw=0.8, color=colours[k % len(colours)], label=f"{label} (least {np.nanmin(margin):.2f})")
    right.axhline(1.0, color="k", ls="--", lw=1, label="1: curve / safety factor")
    right.set_xlabel("time (s), lead-in and lead-out included")
    right.set_ylabel("least torque margin of the three motors")
    finite = [np.min(np.where(np.isfinite(f.margin), f.margin, np.nan), axis=1) for _, f in forces]
    top = max([float(np.nanpercentile(m, 90)) for m in finite if np.isfinite(m).any()] or [3.0])
    right.set_ylim(0, max(2.0, min(8.0, 1.3 * top)))
    right.grid(alpha=0.3)
    right.legend(fontsize=7, loc="upper right")
    right.set_title("torque margin (available / required)", fontsize=10)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.set_layout_engine("constrained")
    common.save_figure(plt, fig, path)
