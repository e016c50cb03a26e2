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
    import io

    from .files import atomic_write, check_target

    check_target(path)
    buf = io.BytesIO()
    fig.savefig(buf, dpi=130, format=Path(path).suffix.lstrip(".").lower() or "png")
    plt.close(fig)
    atomic_write(path, buf.getvalue())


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


def plot_study_area(table, top, path) -> None:
    """Area over the (l, d) grid: Table II score and Table III score, top designs marked."""
    plt, fig, axes = _figure(figsize=(11.0, 4.8))
    fig.clf()
    axes = fig.subplots(1, 2)
    ls, ds = np.sort(table["l"].unique()), np.sort(table["d"].unique())
    ok = table["has_home_pose"] & (table["pieces"] == 1)
    for ax, column, label, name in ((axes[0], "polygon_area_deg2", "Table II: area inside the polygon", "II"),
                                    (axes[1], "bj_area_deg2", "Table III: ball-joint area, best gamma", "III")):
        grid = np.full((len(ds), len(ls)), np.nan)
        li, di = np.searchsorted(ls, table["l"]), np.searchsorted(ds, table["d"])
        values = np.where(ok, table[column].to_numpy(float), np.nan)
        grid[di, li] = values
        step_l = ls[1] - ls[0] if len(ls) > 1 else 1.0
        step_d = ds[1] - ds[0] if len(ds) > 1 else 1.0
        extent = (ls[0] - step_l / 2, ls[-1] + step_l / 2, ds[0] - step_d / 2, ds[-1] + step_d / 2)
        im = ax.imshow(grid, origin="lower", extent=extent, aspect="auto", cmap="viridis")
        fig.colorbar(im, ax=ax, label="area (deg$^2$)")
        best = top[top["table"] == name]
        ax.plot(best["l"], best["d"], "o", mfc="none", mec="red", ms=8, label="top six")
        for _, r in best.iterrows():
            ax.annotate(str(int(r["rank"])), (r["l"], r["d"]), color="red", fontsize=7,
                        xytext=(4, 4), textcoords="offset points")
        paper = best[["paper_l", "paper_d"]].dropna()
        ax.plot(paper["paper_l"], paper["paper_d"], "x", color="white", ms=6, label="paper's top six")
        ax.set_xlabel("arm length l (r)")
        ax.set_ylabel("platform edge d (r)")
        ax.set_title(label, fontsize=10)
        ax.legend(loc="upper right", fontsize=7)
    fig.set_layout_engine("constrained")
    _save(plt, fig, path)


def plot_optimal_workspaces(regions: dict, polygon_vertices, path, validation_path=None) -> None:
    """Paper Fig. 4 analogue: the Table II optimum and the Table III (ball-joint) optimum.

    ``regions`` as from :func:`psr.study.optimal_workspaces`; ``validation_path`` an
    optional (N, 2) roll-pitch path drawn dashed.
    """
    plt, fig, ax = _figure()
    styles = {"II": dict(color="tab:blue", alpha=0.35), "III": dict(color="tab:orange", alpha=0.6)}
    for table, (design, region) in regions.items():
        label = (f"Table II optimum l = {design.l:g}, d = {design.d:g}: {region.area_deg2:.0f} deg$^2$"
                 if table == "II" else
                 f"Table III optimum l = {design.l:g}, d = {design.d:g}, gamma = {design.gamma_deg:g}: "
                 f"{region.area_deg2:.0f} deg$^2$")
        _draw_region(ax, region.geometry, label=label, **styles[table])
    poly = np.asarray(list(polygon_vertices) + [polygon_vertices[0]])
    ax.plot(poly[:, 0], poly[:, 1], "k-", lw=1, label="scoring polygon")
    if validation_path is not None:
        ax.plot(validation_path[:, 0], validation_path[:, 1], "k--", lw=1, label="workspace validation path")
    _axes(ax, "optimal workspaces (paper Fig. 4)")
    ax.legend(loc="lower center", fontsize=7)
    _save(plt, fig, path)


def plot_interpolation_error(errors, path) -> None:
    """Map of the three-axis interpolation's error over the workspace (degrees, log colour)."""
    from matplotlib.colors import LogNorm

    plt, fig, ax = _figure()
    e = errors["error_deg"].to_numpy()
    ok = np.isfinite(e) & (e > 0)
    sc = ax.scatter(errors["roll_deg"][ok], errors["pitch_deg"][ok], c=e[ok], s=3, cmap="magma",
                    norm=LogNorm(vmin=max(e[ok].min(), 1e-5), vmax=e[ok].max()), rasterized=True)
    fig.colorbar(sc, ax=ax, label="interpolation error (deg)", shrink=0.8)
    near = errors["nearest_deg"].to_numpy()
    _axes(ax, f"Eq. 17 interpolation: mean {np.nanmean(e):.4f}, 95 % {np.nanpercentile(e, 95):.4f}, "
              f"max {np.nanmax(e):.4f} deg\n(nearest table point: mean {near.mean():.4f} deg)")
    _save(plt, fig, path)


def _profile_axes(container, profile, title):
    """Roll, pitch and heave over time on three stacked axes of ``container``."""
    axes = container.subplots(3, 1, sharex=True)
    for a, values, label in zip(axes, (profile.roll_deg, profile.pitch_deg, profile.heave_m),
                                ("roll (deg)", "pitch (deg)", "heave (m)")):
        a.plot(profile.t_s, values, lw=1)
        a.set_ylabel(label)
        a.grid(alpha=0.3)
    axes[-1].set_xlabel("time (s)")
    axes[0].set_title(title, fontsize=10)
    return axes


def plot_profile(profile, path, title: str | None = None) -> None:
    """Roll, pitch and heave of a motion profile over time (paper Figs. 7-8)."""
    plt, fig, ax = _figure(figsize=(8.0, 5.5))
    fig.clf()
    _profile_axes(fig, profile, title or f"motion profile: {profile.meta.get('generator', '')}")
    fig.set_layout_engine("constrained")
    _save(plt, fig, path)


def plot_validation_path(region, path_deg, path, levels=None) -> None:
    """The validation path on the rig's workspace (paper Fig. 4)."""
    plt, fig, ax = _figure()
    _draw_region(ax, region.geometry, color="tab:orange", alpha=0.4, label="ball-joint workspace")
    ax.plot(path_deg[:, 0], path_deg[:, 1], "k--", lw=1, label="validation path")
    _axes(ax, "workspace validation path" + (f" (level sets {', '.join(f'{p:.0%}' for p in levels)})" if levels else ""))
    ax.legend(loc="lower center", fontsize=8)
    _save(plt, fig, path)


def plot_boat_profile(profile, sea, hull, path, title: str | None = None) -> None:
    """Paper Fig. 8: the ocean surface at t = 0 with the hull's three points, and the
    boat's roll, pitch and heave over time."""
    from .waves import surface_grid

    plt, fig, _ = _figure(figsize=(12.0, 5.0))
    fig.clf()
    left, right = fig.subfigures(1, 2, width_ratios=[1, 1.3])
    ax = left.subplots()
    x, y, eta = surface_grid(sea, 0.0)
    step = x[1] - x[0]
    im = ax.imshow(eta, origin="lower", extent=(x[0], x[-1] + step, y[0], y[-1] + step), cmap="Blues_r")
    left.colorbar(im, ax=ax, label="surface height (m)", shrink=0.8)
    px, py = hull.points(0.0)
    ax.plot(np.append(px[0], px[0, 0]) % sea.domain_m, np.append(py[0], py[0, 0]) % sea.domain_m, "r.-", ms=6,
            label="hull: bow, sterns")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("ocean surface at t = 0", fontsize=10)
    ax.legend(loc="upper right", fontsize=8)
    _profile_axes(right, profile, title or "boat motion")
    _save(plt, fig, path)


def plot_replay(profile, replayed: dict, path) -> None:
    """Commanded against replayed roll, pitch and heave (paper Fig. 7 analogue)."""
    plt, fig, _ = _figure(figsize=(8.0, 5.5))
    fig.clf()
    axes = fig.subplots(3, 1, sharex=True)
    for a, key, label in zip(axes, ("roll_deg", "pitch_deg", "heave_m"), ("roll (deg)", "pitch (deg)", "heave (m)")):
        if profile is not None:
            a.plot(profile.t_s, getattr(profile, key), lw=2, color="tab:blue", label="commanded")
        a.plot(replayed["t_s"], replayed[key], lw=1, color="tab:red", label="replayed from the steps")
        a.set_ylabel(label)
        a.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc="upper right")
    if "max_error_deg" in replayed:
        axes[0].set_title(f"replay: max error {replayed['max_error_deg']:.4f} deg, RMS {replayed['rms_error_deg']:.4f} deg",
                          fontsize=10)
    axes[-1].set_xlabel("time (s)")
    fig.set_layout_engine("constrained")
    _save(plt, fig, path)


def plot_imu_comparison(result: dict, path) -> None:
    """Commanded against measured (IMU) roll and pitch after alignment (paper Fig. 7)."""
    plt, fig, _ = _figure(figsize=(8.0, 4.5))
    fig.clf()
    axes = fig.subplots(2, 1, sharex=True)
    for k, (a, axis) in enumerate(zip(axes, ("roll", "pitch"))):
        a.plot(result["t_s"], result["commanded"][:, k], color="tab:blue", lw=1.5, label="commanded")
        a.plot(result["t_s"], result["measured"][:, k], color="tab:red", lw=1, label="IMU, aligned")
        a.set_ylabel(f"{axis} (deg)")
        a.grid(alpha=0.3)
        a.set_title(f"{axis}: mean |error| {result['mean_abs_error_deg'][axis]:.2f} deg, "
                    f"SD {result['std_error_deg'][axis]:.2f} deg", fontsize=9)
    axes[0].legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel(f"time (s); IMU start offset {result['start_offset_s']:.1f} s")
    fig.set_layout_engine("constrained")
    _save(plt, fig, path)


def _draw_rig(ax, rig, corners_r, heights_r):
    """Rails, carriages, arms and platform of the rig at one pose, in metres."""
    from .design import rail_directions

    r = rig.r_m
    t = rail_directions() * r
    c = np.asarray(corners_r).reshape(3, 3) * r
    h = np.asarray(heights_r) * r
    lo, hi = rig.travel_m
    for i in range(3):
        ax.plot([t[i, 0]] * 2, [t[i, 1]] * 2, [lo, hi], color="0.5", lw=3)  # rail
        ax.scatter([t[i, 0]], [t[i, 1]], [h[i]], color="k", s=30)  # carriage
        ax.plot([t[i, 0], c[i, 0]], [t[i, 1], c[i, 1]], [h[i], c[i, 2]], color="tab:blue", lw=2)  # arm
    tri = np.vstack([c, c[:1]])
    ax.plot(tri[:, 0], tri[:, 1], tri[:, 2], color="tab:orange", lw=2)
    ax.plot_trisurf(c[:, 0], c[:, 1], c[:, 2], color="tab:orange", alpha=0.5)
    ax.set_xlim(-1.2 * r, 1.2 * r)
    ax.set_ylim(-1.2 * r, 1.2 * r)
    ax.set_zlim(lo, hi)
    ax.set_box_aspect((1, 1, (hi - lo) / (2.4 * r)))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")


def plot_rig(rig, corners_r, heights_r, path, title: str = "") -> None:
    """A 3-D picture of the rig at a pose: rails, carriages, arms, platform (paper Fig. 6b)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(5, 7))
    ax = fig.add_subplot(projection="3d")
    _draw_rig(ax, rig, corners_r, heights_r)
    ax.set_title(title, fontsize=9)
    _save(plt, fig, path)


def animate_rig(rig, corners_r, heights_r, t_s, path, fps: int = 10, max_frames: int = 150) -> None:
    """A GIF of the rig following a series of poses (corners (N, 9), heights (N, 3), unit of r)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation, PillowWriter

    every = max(1, int(np.ceil(len(t_s) / max_frames)))
    frames = range(0, len(t_s), every)
    fig = plt.figure(figsize=(4, 5.5))
    ax = fig.add_subplot(projection="3d")

    def draw(k):
        ax.clear()
        _draw_rig(ax, rig, corners_r[k], heights_r[k])
        ax.set_title(f"t = {t_s[k]:.1f} s", fontsize=9)

    import tempfile

    from .files import atomic_write, check_target

    check_target(path)
    anim = FuncAnimation(fig, draw, frames=frames)
    with tempfile.TemporaryDirectory(prefix="psr-gif-") as tmp:
        frames_file = Path(tmp) / "animation.gif"  # Pillow writes a path; the result lands atomically
        anim.save(frames_file, writer=PillowWriter(fps=max(1, fps // every)))
        plt.close(fig)
        atomic_write(path, frames_file.read_bytes())


def plot_forces(forces, motor, path) -> None:
    """Belt force and motor torque of each slider over time, the torque against what the
    motor has at that moment (its pull-out curve over the safety factor), and every tick's
    torque against speed on the curve."""
    plt, fig, _ = _figure(figsize=(8.0, 7.5))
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
        a.legend(fontsize=7, loc="best", ncol=3)
    fig.set_layout_engine("constrained")
    _save(plt, fig, path)


def plot_force_maps(sweep: Sweep, fmap, path, workspace=None) -> None:
    """Static belt force of each slider and the condition number of the input-output
    Jacobian over every pose on the physical branch, with the rig's workspace (where its
    constraints hold) outlined: where the kinematic-lock corners cost force."""
    plt, fig, _ = _figure(figsize=(11.0, 8.8))
    fig.clf()
    axes = fig.subplots(2, 2).ravel()
    v = fmap.solved & np.isfinite(fmap.condition)
    roll, pitch = sweep.roll_deg[v], sweep.pitch_deg[v]
    force = fmap.force_n[v]
    # the colour scale of the bulk: near kinematic lock the forces grow without bound
    lo, hi = (float(x) for x in np.nanpercentile(force, [2, 98]))
    for i in range(3):
        order = np.argsort(np.abs(force[:, i]))  # largest on top where the sheets overlap
        sc = axes[i].scatter(roll[order], pitch[order], c=force[order, i], s=2, cmap="magma", vmin=lo, vmax=hi,
                             rasterized=True)
        inside = np.nanmax(np.abs(fmap.force_n[fmap.valid][:, i]))
        _axes(axes[i], f"slider {i + 1}: static belt force, max {inside:.0f} N in the workspace")
        fig.colorbar(sc, ax=axes[i], label="force (N)", shrink=0.8, extend="both")
    cond = np.log10(fmap.condition[v])
    order = np.argsort(cond)
    sc = axes[3].scatter(roll[order], pitch[order], c=cond[order], s=2, cmap="viridis", rasterized=True)
    fig.colorbar(sc, ax=axes[3], label="log10 condition number of dx/dh", shrink=0.8)
    _axes(axes[3], f"input-output Jacobian: condition up to {fmap.max_condition:.3g} in the workspace")
    if workspace is not None:
        for a in axes:
            for part in getattr(workspace, "geoms", [workspace]):
                x, y = part.exterior.xy
                a.plot(x, y, "c-", lw=1.2)
        axes[0].plot([], [], "c-", lw=1.2, label="the rig's workspace")
        axes[0].legend(fontsize=8, loc="lower right")
    d = sweep.design
    fig.suptitle(f"static forces over the workspace, l = {d.l:g} r, d = {d.d:g} r, gamma = {d.gamma_deg:g} deg",
                 fontsize=11)
    _save(plt, fig, path)


def plot_sizing(workspace, envelopes, forces, path, title: str = "") -> None:
    """A sized rig (psr size, docs/sizing.md): left, the requirement's roll-pitch samples
    and their convex envelope inside the rig's workspace (``workspace``, a
    :class:`psr.workspace.Workspace`); right, the least torque margin of the three motors
    over time for each requirement profile (``forces``: (label, ProfileForces) pairs),
    against 1 (the pull-out curve over the safety factor)."""
    plt, fig, _ = _figure(figsize=(11.0, 4.8))
    fig.clf()
    left, right = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1, 1.4]})
    _draw_region(left, workspace.geometry, color="tab:blue", alpha=0.25, lw=0)
    colours = ("tab:red", "tab:orange", "tab:purple", "tab:brown", "tab:pink")
    for k, (label, roll, pitch) in enumerate(envelopes):
        c = colours[k % len(colours)]
        left.plot(roll, pitch, ".", ms=1.5, color=c, alpha=0.5)
        pts = shapely.MultiPoint(np.stack([roll, pitch], 1)).convex_hull
        if pts.geom_type == "Polygon":
            x, y = pts.exterior.xy
            left.plot(x, y, "-", color=c, lw=1.2, label=f"{label}: envelope")
    left.plot([], [], "s", color="tab:blue", alpha=0.25, label="the rig's workspace")
    _axes(left, "requirement in the workspace")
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
    _save(plt, fig, path)
