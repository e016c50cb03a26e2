"""Figures. matplotlib (and plotly, for the design explorer's page) is imported inside
each function, so the core never needs it."""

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


#: The producer mark psr's JPEG and GIF carry as a comment, as matplotlib marks its PNG,
#: PDF and SVG: only a figure with it is replaced unasked (psr.files.written_kind).
JPEG_MARK = {"comment": b"Matplotlib, psr"}
GIF_MARK = {"comment": b"Matplotlib, psr"}


def _save(plt, fig, path):
    import io

    from .files import atomic_write, check_target

    check_target(path)
    buf = io.BytesIO()
    fmt = Path(path).suffix.lstrip(".").lower() or "png"
    fig.savefig(buf, dpi=130, format=fmt, **({"pil_kwargs": JPEG_MARK} if fmt in ("jpg", "jpeg") else {}))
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


def plot_workspace_with_slider_curves(sweep: Sweep, valid: np.ndarray, workspace: Workspace, path,
                                      boundary_area_deg2: float | None = None) -> None:
    """Paper Fig. 3a analogue: the workspace with the slider curves S1, S2, S3.

    The title gives ``boundary_area_deg2`` (deg^2), the boundary rule's area the study
    ranks by (:func:`psr.workspace.workspace_areas`), with the whole cells' area
    (``workspace.area_deg2``, the paper's rule) beside it; without it, the whole cells'."""
    plt, fig, ax = _figure()
    _draw_region(ax, workspace.geometry, color="0.85", label="workspace")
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
    _axes(ax, f"workspace, r = {d.r:g}, l = {d.l:g}, d = {d.d:g}, {workspace.pieces} piece(s)\n{area}")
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
    """Area over the (l, d) grid: Table II score and Table III score, top designs marked.

    Our top six are red rings labelled by rank (placed so that no two labels overlap);
    the paper's top six are white crosses edged in black, visible on every colour of the
    map; one legend below both panels, off the data.
    """
    plt, fig, axes = _figure(figsize=(11.0, 5.2))
    fig.clf()
    axes = fig.subplots(1, 2)
    ls, ds = np.sort(table["l"].unique()), np.sort(table["d"].unique())
    ok = table["has_home_pose"] & (table["pieces"] == 1)
    labels = []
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
        best = top[top["table"] == name].sort_values("rank")
        ax.plot(best["l"], best["d"], "o", mfc="none", mec="red", mew=1.5, ms=9, label="top six (rank)",
                gid="top six")
        paper = best[["paper_l", "paper_d"]].dropna()
        ax.plot(paper["paper_l"], paper["paper_d"], "X", mfc="white", mec="black", mew=0.8, ms=7,
                label="paper's top six", gid="paper's top six")
        labels.append((ax, best, paper))
        ax.set_xlabel("arm length l (r)")
        ax.set_ylabel("platform edge d (r)")
        ax.set_title(label, fontsize=10)
    handles, names = axes[0].get_legend_handles_labels()
    fig.legend(handles, names, loc="outside lower center", ncol=len(names), fontsize=8)
    fig.set_layout_engine("constrained")
    fig.canvas.draw()  # the layout, so that the labels are placed where they will be drawn
    for ax, best, paper in labels:
        if best.empty:
            continue
        points = np.vstack([best[["l", "d"]].to_numpy(float), paper.to_numpy(float)])
        _place_labels(ax, best[["l", "d"]].to_numpy(float), [str(int(k)) for k in best["rank"]], points,
                      marker_pt=9, color="red", fontsize=8)
    _save(plt, fig, path)


def _place_labels(ax, anchors, texts, markers, marker_pt=8.0, color="k", fontsize=8):
    """Annotate each anchor (data coordinates) with its text, joined to it by a leader
    line, at the nearest offset (looking away from the crowd first) where the label
    overlaps no label placed before and no marker (``markers``, data coordinates,
    ``marker_pt`` points across) and stays inside the axes. The labels do not take part
    in the layout: call after the figure has been drawn once. Returns the labels' boxes
    in display coordinates."""
    fig = ax.figure
    renderer = fig.canvas.get_renderer()
    scale = fig.dpi / 72.0
    half = marker_pt * scale / 2 + 1.0
    pts = ax.transData.transform(np.asarray(markers, float).reshape(-1, 2))
    boxes = [(x - half, y - half, x + half, y + half) for x, y in pts]
    frame = ax.get_window_extent(renderer)
    placed = []
    directions = [(1, 1), (-1, 1), (1, -1), (-1, -1), (1, 0), (-1, 0), (0, 1), (0, -1)]

    def overlaps(a, b):
        return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]

    def make(anchor, text, offset, leader):
        arrow = (dict(arrowstyle="-", color=color, lw=1.0, shrinkA=0, shrinkB=marker_pt / 2) if leader else None)
        ann = ax.annotate(text, anchor, xytext=offset, textcoords="offset points", color=color, fontsize=fontsize,
                          fontweight="bold", ha="center", va="center", annotation_clip=False, arrowprops=arrow,
                          bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.85))
        ann.set_in_layout(False)
        return ann

    radii = [marker_pt / 2 + fontsize * f for f in (1.8, 2.6, 3.5, 4.5, 6.0)]
    centre = pts.mean(axis=0)
    for anchor, text in zip(np.asarray(anchors, float).reshape(-1, 2), texts):
        ann = make(anchor, text, (0, 0), False)
        out = ax.transData.transform(anchor) - centre
        order = sorted(directions, key=lambda u: -(u[0] * out[0] + u[1] * out[1]) / np.hypot(*u))
        best = None
        for radius in radii:
            for dx, dy in order:
                offset = (dx * radius / np.hypot(dx, dy), dy * radius / np.hypot(dx, dy))
                ann.xyann = offset
                e = ann.get_window_extent(renderer)
                box = (e.x0, e.y0, e.x1, e.y1)
                inside = frame.x0 <= e.x0 and e.x1 <= frame.x1 and frame.y0 <= e.y0 and e.y1 <= frame.y1
                cost = (10 * sum(overlaps(box, b) for b in placed) + sum(overlaps(box, b) for b in boxes)
                        + (0 if inside else 5))
                if best is None or cost < best[0]:
                    best = (cost, offset, box, radius)
                if cost == 0:
                    break
            if best[0] == 0:
                break
        ann.remove()
        make(anchor, text, best[1], True)
        placed.append(best[2])
    return placed


def plot_optimal_workspaces(regions: dict, polygon_vertices, path, validation_path=None, scores=None) -> None:
    """Paper Fig. 4 analogue: the Table II optimum and the Table III (ball-joint) optimum.

    ``regions`` as from :func:`psr.study.optimal_workspaces`; ``validation_path`` an
    optional (N, 2) roll-pitch path drawn dashed. The legend gives each optimum's score
    as its table ranks it: Table II the area inside the scoring polygon, Table III the
    ball-joint area; ``scores`` (``{"II": deg2, "III": deg2}``, e.g. ``top6.csv``'s
    ``area_deg2`` of rank 1) gives them as ranked, else they are measured on the regions.
    The legend sits below the axes, off the data.
    """
    plt, fig, ax = _figure(figsize=(6.0, 6.4))
    styles = {"II": dict(color="tab:blue", alpha=0.35), "III": dict(color="tab:orange", alpha=0.6)}
    polygon = shapely.Polygon(polygon_vertices)
    scores = dict(scores or {})
    for table, (design, region) in regions.items():
        if table == "II":
            score = scores.get("II", shapely.intersection(region.geometry, polygon).area)
            label = (f"Table II optimum l = {design.l:g}, d = {design.d:g}: {score:.0f} deg$^2$ inside the polygon"
                     f"\n(whole workspace {region.area_deg2:.0f} deg$^2$)")
        else:
            score = scores.get("III", region.area_deg2)
            label = (f"Table III optimum l = {design.l:g}, d = {design.d:g}, gamma = {design.gamma_deg:g}: "
                     f"{score:.0f} deg$^2$ ball-joint area")
        _draw_region(ax, region.geometry, label=label, **styles[table])
    poly = np.asarray(list(polygon_vertices) + [polygon_vertices[0]])
    ax.plot(poly[:, 0], poly[:, 1], "k-", lw=1, label="scoring polygon")
    if validation_path is not None:
        ax.plot(validation_path[:, 0], validation_path[:, 1], "k--", lw=1, label="workspace validation path")
    _axes(ax, "optimal workspaces (paper Fig. 4)")
    fig.legend(loc="outside lower center", fontsize=7)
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
    """The validation path on the rig's workspace (paper Fig. 4); the legend below the axes."""
    plt, fig, ax = _figure(figsize=(6.0, 5.9))
    _draw_region(ax, region.geometry, color="tab:orange", alpha=0.4, label="ball-joint workspace")
    ax.plot(path_deg[:, 0], path_deg[:, 1], "k--", lw=1, label="validation path")
    _axes(ax, "workspace validation path" + (f" (level sets {', '.join(f'{p:.0%}' for p in levels)})" if levels else ""))
    fig.legend(loc="outside lower center", ncol=2, fontsize=8)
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


def plot_replay(profile, replayed: dict, path, tolerance_deg: float = 0.05) -> None:
    """Commanded against replayed roll, pitch and heave (paper Fig. 7 analogue) and, with
    a profile, a fourth panel of the roll-pitch error over time against the tolerance.
    One legend below the panels, off the data."""
    plt, fig, _ = _figure(figsize=(8.0, 7.0 if profile is not None else 5.8))
    fig.clf()
    rows = 4 if profile is not None else 3
    axes = fig.subplots(rows, 1, sharex=True, height_ratios=[1, 1, 1, 0.9][:rows])
    for a, key, label in zip(axes, ("roll_deg", "pitch_deg", "heave_m"), ("roll (deg)", "pitch (deg)", "heave (m)")):
        if profile is not None:
            a.plot(profile.t_s, getattr(profile, key), lw=2, color="tab:blue", label="commanded")
        a.plot(replayed["t_s"], replayed[key], lw=1, color="tab:red", label="replayed from the steps")
        a.set_ylabel(label)
        a.grid(alpha=0.3)
    if profile is not None:
        t = np.asarray(replayed["t_s"], float)
        err = np.hypot(np.asarray(replayed["roll_deg"]) - profile.roll_deg,
                       np.asarray(replayed["pitch_deg"]) - profile.pitch_deg)
        e = axes[3]
        e.plot(t, err, lw=1, color="k", label="roll-pitch error")
        e.axhline(tolerance_deg, color="tab:red", ls="--", lw=1.2, label=f"tolerance {tolerance_deg:g} deg")
        e.set_ylim(0, max(1.15 * tolerance_deg, 1.05 * float(np.nanmax(err, initial=0.0))))
        e.set_ylabel("error (deg)")
        e.grid(alpha=0.3)
        over = np.nonzero(~(err <= tolerance_deg))[0]
        e.set_title(f"roll-pitch error: max {np.nanmax(err, initial=0.0):.4f} deg, "
                    f"RMS {np.sqrt(np.nanmean(err ** 2)):.4f} deg"
                    + (f"; over the tolerance from t = {t[over[0]]:.2f} s" if over.size else ", within the tolerance"),
                    fontsize=9)
    if "max_error_deg" in replayed:
        title = (f"replay: max error {replayed['max_error_deg']:.4f} deg, RMS {replayed['rms_error_deg']:.4f} deg"
                 + (f", heave {replayed['max_heave_error_m'] * 1e3:.2f} mm" if "max_heave_error_m" in replayed else ""))
    else:
        title = f"replay of {len(replayed['t_s'])} profile ticks (no profile to compare with)"
    fig.suptitle(title, fontsize=10)
    handles, names = [], []
    for a in axes:
        for h, n in zip(*a.get_legend_handles_labels()):
            if n not in names:
                handles.append(h)
                names.append(n)
    fig.legend(handles, names, loc="outside lower center", ncol=len(names), fontsize=8)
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
    """Rails, carriages, arms and platform of the rig at one pose, in metres. Returns a
    function ``move(corners_r, heights_r)`` that puts the same artists at another pose
    (an animation's frames then cost a draw, not a new picture)."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    from .design import rail_directions

    r = rig.r_m
    t = rail_directions() * r
    lo, hi = rig.travel_m
    for i in range(3):
        ax.plot([t[i, 0]] * 2, [t[i, 1]] * 2, [lo, hi], color="0.5", lw=3)  # rail
    # no depth shading: it took half of an animation frame's drawing
    carriages = ax.scatter(t[:, 0], t[:, 1], np.zeros(3), color="k", s=30, depthshade=False)
    arms = [ax.plot([], [], [], color="tab:blue", lw=2)[0] for _ in range(3)]
    edge = ax.plot([], [], [], color="tab:orange", lw=2)[0]
    face = Poly3DCollection([np.zeros((3, 3))], facecolor="tab:orange", edgecolor="none", alpha=0.5)
    ax.add_collection3d(face)

    def move(corners_r, heights_r):
        """Put the pose's artists at (corners_r, heights_r); returns them, lines first,
        then the collections as Axes3D orders them (farthest first)."""
        c = np.asarray(corners_r, float).reshape(3, 3) * r
        h = np.asarray(heights_r, float) * r
        carriages._offsets3d = (t[:, 0], t[:, 1], h)
        for i, arm in enumerate(arms):
            arm.set_data_3d([t[i, 0], c[i, 0]], [t[i, 1], c[i, 1]], [h[i], c[i, 2]])
        tri = np.vstack([c, c[:1]])
        edge.set_data_3d(tri[:, 0], tri[:, 1], tri[:, 2])
        face.set_verts([c])
        return [*arms, edge, carriages, face]

    move(corners_r, heights_r)
    ax.set_xlim(-1.2 * r, 1.2 * r)
    ax.set_ylim(-1.2 * r, 1.2 * r)
    ax.set_zlim(lo, hi)
    ax.set_box_aspect((1, 1, (hi - lo) / (2.4 * r)))
    from matplotlib.ticker import MaxNLocator

    # few, small tick labels: the 3-D axes are narrow; y drops its lowest, which would
    # meet x's highest at the corner the default view puts in front
    ax.xaxis.set_major_locator(MaxNLocator(3))
    y = MaxNLocator(3).tick_values(-1.2 * r, 1.2 * r)
    ax.set_yticks(y[(y > -1.2 * r) & (y <= 1.2 * r)][1:])
    ax.zaxis.set_major_locator(MaxNLocator(3))
    ax.tick_params(labelsize=7, pad=1)
    ax.set_xlabel("x (m)", fontsize=8, labelpad=2)
    ax.set_ylabel("y (m)", fontsize=8, labelpad=2)
    ax.set_zlabel("z (m)", fontsize=8, labelpad=2)
    return move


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


#: The longest GIF, in frames, before its frame rate drops (Pillow holds every frame,
#: about 0.2 MB each at the animation's 400 x 550 pixels, until it writes the file).
MAX_GIF_FRAMES = 1500


def _frame_plan(t_s, fps: float = 10.0, max_frames: int | None = MAX_GIF_FRAMES, min_frame_s: float = 0.02):
    """The samples a real-time GIF shows and each frame's duration in milliseconds.

    Frames come at ``fps`` of profile time; frame j shows the first sample at or after
    its time, for the profile time up to the next frame's sample (the last one up to the
    final sample), so each frame appears when its sample's time has passed since the
    start and the durations add up to the profile's duration ``t_s[-1] - t_s[0]`` (to the
    GIF's 10 ms). A profile sampled more slowly than ``fps`` gets a frame per sample. The
    rate drops to keep at most ``max_frames`` frames (None: no limit), and to keep frames
    at least ``min_frame_s`` long (viewers slow shorter ones down).
    """
    if not float(fps) > 0 or (max_frames is not None and not max_frames >= 1):
        raise ValueError(f"an animation needs fps > 0 and max_frames >= 1, got fps={fps!r}, max_frames={max_frames!r}")
    t = np.asarray(t_s, float)
    total = float(t[-1] - t[0]) if len(t) > 1 else 0.0
    if len(t) < 2 or not total > 0:
        return np.array([0]), np.array([100])
    rate = min(float(fps), 1.0 / min_frame_s)
    if max_frames is not None and total * rate > max_frames:
        rate = max_frames / total
    count = max(1, int(np.ceil(total * rate - 1e-9)))
    elapsed = t - t[0]
    # a sample within rounding of a frame's time is that frame's (t = k / 10 is not exact)
    first = np.searchsorted(elapsed, np.arange(count) / rate - 1e-9 * max(total, 1.0))
    bounds = np.unique(np.append(first, len(t) - 1))
    cs = np.round(elapsed[bounds] * 100).astype(int)  # centiseconds, the GIF's unit
    keep = np.append(np.diff(cs) > 0, True)  # a frame that would last 0 cs is none
    bounds, cs = bounds[keep], cs[keep]
    if len(bounds) < 2:
        return np.array([0]), np.array([max(10, int(round(total * 100)) * 10)])
    return bounds[:-1], np.diff(cs) * 10


def animate_rig(rig, corners_r, heights_r, t_s, path, fps: float = 10, max_frames: int | None = MAX_GIF_FRAMES) -> None:
    """A GIF of the rig following a series of poses (corners (N, 9), heights (N, 3), unit
    of r) at times ``t_s`` (N, seconds).

    The GIF plays in real time at ``fps`` frames per second of profile time: each frame
    shows the pose at its own time and the GIF lasts as long as the profile
    (``t_s[-1] - t_s[0]``, to the GIF's 10 ms); past ``max_frames`` frames the rate drops
    (:func:`_frame_plan`).
    """
    import itertools
    import tempfile

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from PIL import Image

    from .files import atomic_write, check_target

    check_target(path)
    frames, durations_ms = _frame_plan(t_s, fps, max_frames)
    fig = plt.figure(figsize=(4, 5.5), dpi=100)
    ax = fig.add_subplot(projection="3d")
    k0 = frames[0]
    move = _draw_rig(ax, rig, corners_r[k0], heights_r[k0])
    title = ax.set_title(f"t = {t_s[k0]:.1f} s", fontsize=9)  # placed by the full draw below
    # the axes, panes, ticks and rails are drawn once; each frame restores them and draws
    # only what moves (a full 3-D draw per frame took 4-5 times as long)
    moving = [*move(corners_r[k0], heights_r[k0]), title]
    for a in moving:
        a.set_animated(True)
    canvas = fig.canvas
    canvas.draw()
    background = canvas.copy_from_bbox(fig.bbox)
    renderer = canvas.get_renderer()

    def render(k):
        *lines, carriages, face = move(corners_r[k], heights_r[k])
        title.set_text(f"t = {t_s[k]:.1f} s")
        canvas.restore_region(background)
        for a in lines:
            a.draw(renderer)
        # the collections farthest first, as Axes3D.draw sorts them
        for a in sorted((carriages, face), key=lambda a: a.do_3d_projection(), reverse=True):
            a.draw(renderer)
        title.draw(renderer)
        return Image.frombuffer("RGBA", canvas.get_width_height(), canvas.buffer_rgba()).copy()

    try:
        with tempfile.TemporaryDirectory(prefix="psr-gif-") as tmp:
            frames_file = Path(tmp) / "animation.gif"  # Pillow writes a path; the result lands atomically
            # the frames are drawn as Pillow takes them: never all of them in RGBA at once
            render(k0).save(frames_file, save_all=True, append_images=map(render, itertools.islice(frames, 1, None)),
                            duration=[int(d) for d in durations_ms], loop=0, **GIF_MARK)
            atomic_write(path, frames_file.read_bytes())
    finally:
        plt.close(fig)


def plot_forces(forces, motor, path) -> None:
    """Belt force and motor torque of each slider over time, the torque against what the
    motor has at that moment (its pull-out curve over the safety factor), and every tick's
    torque against speed on the curve. Each panel's legend sits beside it, off the data."""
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
        # beside the axes: inside, "best" still covered the force curves
        a.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False, markerscale=3)
    fig.set_layout_engine("constrained")
    _save(plt, fig, path)


def plot_force_maps(sweep: Sweep, fmap, path, workspace=None) -> None:
    """Static belt force of each slider and the condition number of the input-output
    Jacobian over the rig's workspace (``fmap.valid``), outlined, on the physical branch
    drawn in grey around it: where the kinematic-lock corners cost force.

    Colour is spent on the workspace alone: the three force panels share one linear scale,
    the workspace's least to largest force of any slider (outside it the forces grow
    without bound towards kinematic lock); the condition number's scale is linear too,
    its least to largest in the workspace, the largest the title's figure.
    """
    plt, fig, _ = _figure(figsize=(11.0, 8.8))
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
        _axes(axes[i], f"slider {i + 1}: static belt force, {span} in the workspace")
        fig.colorbar(sc, ax=axes[i], label="force (N)", shrink=0.8)
    cond = fmap.condition[inside]
    order = np.argsort(cond)
    branch(axes[3])
    sc = axes[3].scatter(roll[order], pitch[order], c=cond[order], s=5, cmap="viridis", rasterized=True)
    fig.colorbar(sc, ax=axes[3], label="condition number of dx/dh", shrink=0.8)
    _axes(axes[3], f"input-output Jacobian: condition up to {fmap.max_condition:.3g} in the workspace")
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


def plot_study_force(table, top, path) -> None:
    """Every design's Table II area against its largest static belt force per unit
    payload weight over its scored workspace (``payload_force_ratio``), with the study's
    and the paper's Table II and III designs marked."""
    plt, fig, ax = _figure(figsize=(7.5, 5.4))
    ok = table["has_home_pose"] & (table["pieces"] == 1) & table["payload_force_ratio"].notna()
    t = table[ok]
    sc = ax.scatter(t["payload_force_ratio"], t["polygon_area_deg2"], c=t["l"], s=8, cmap="viridis",
                    rasterized=True)
    fig.colorbar(sc, ax=ax, label="arm length l (r)", shrink=0.85)
    marks = (("II", "l", "d", "o", "tab:red", "Table II top (ours)"),
             ("II", "paper_l", "paper_d", "s", "black", "Table II (paper)"),
             ("III", "paper_l", "paper_d", "D", "tab:orange", "Table III (paper's l, d)"))
    for name, lc, dc, marker, colour, label in marks:
        rows = top[top["table"] == name][[lc, dc]].dropna()
        hit = t.merge(rows, left_on=["l", "d"], right_on=[lc, dc])
        ax.plot(hit["payload_force_ratio"], hit["polygon_area_deg2"], marker, mfc="none", mec=colour, ms=9, mew=1.5,
                ls="none", label=label)
    ax.set_xlabel("largest static belt force / payload weight over the scored workspace")
    ax.set_ylabel("Table II area inside the polygon (deg$^2$)")
    ax.grid(alpha=0.3)
    ax.set_title("the study by area and by force", fontsize=10)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=3, fontsize=8, frameon=False)
    _save(plt, fig, path)


# --- the study beyond its grid (psr/refine.py) ---

def plot_optimum(maps: dict, paths, optimum, grid_l, grid_d, path) -> None:
    """The objective around each table's continuous optimum: a contour of the score in
    l and d (Table III at the optimum's gamma), the design grid's points, each start's
    path (its successive best points) and the grid and continuous optima.

    ``maps``: ``{"II": DataFrame, "III": DataFrame}`` of :func:`psr.refine.objective_map`;
    ``paths``: the evaluations (:data:`psr.refine.PATH_COLUMNS`); ``optimum``: the rows
    of ``reports/optimum.csv``; ``grid_l``, ``grid_d``: the design grid's values (units of r).
    """
    plt, fig, _ = _figure(figsize=(11.0, 5.4))
    fig.clf()
    tables = [t for t in ("II", "III") if t in maps]
    axes = np.atleast_1d(fig.subplots(1, len(tables)))
    grid_l, grid_d = np.asarray(grid_l, float), np.asarray(grid_d, float)
    for ax, table in zip(axes, tables):
        m = maps[table]
        ls, ds = np.sort(m["l"].unique()), np.sort(m["d"].unique())
        z = m.pivot(index="d", columns="l", values="area_deg2").reindex(index=ds, columns=ls).to_numpy(float)
        # the colours resolve the top 2 % of the scores (the optimum's neighbourhood); lower is the lowest colour
        top = np.nanmax(z)
        cs = ax.contourf(ls, ds, np.ma.masked_invalid(z), levels=np.linspace(0.98 * top, top, 15), cmap="viridis",
                         extend="min")
        fig.colorbar(cs, ax=ax, label="area (deg$^2$)", shrink=0.85)
        tol = 1e-9  # design values from a range carry rounding: 1.1 may be 1.1000000000000005
        gl, gd = np.meshgrid(grid_l[(grid_l >= ls[0] - tol) & (grid_l <= ls[-1] + tol)],
                             grid_d[(grid_d >= ds[0] - tol) & (grid_d <= ds[-1] + tol)])
        ax.plot(gl.ravel(), gd.ravel(), ".", color="0.2", ms=3, label="design grid", gid="design grid")
        p = paths[(paths["table"] == table) & paths["best"].astype(bool)]
        for k, (_, run) in enumerate(p.groupby("start")):
            ax.plot(run["l"], run["d"], "-", color="tab:red", lw=0.9, marker="o", ms=2.5,
                    label="optimiser paths (best so far)" if k == 0 else None, gid="path")
        o = optimum[optimum["table"] == table].iloc[0]
        ax.plot([o["grid_l"]], [o["grid_d"]], "s", mfc="none", mec="black", mew=1.5, ms=9,
                label="grid optimum", gid="grid optimum")
        ax.plot([o["l"]], [o["d"]], "*", color="white", mec="black", ms=14, label="continuous optimum",
                gid="continuous optimum")
        ax.set_xlim(ls[0], ls[-1])
        ax.set_ylim(ds[0], ds[-1])
        ax.set_xlabel("arm length l (r)")
        ax.set_ylabel("platform edge d (r)")
        title = (f"Table II: area inside the polygon\n{o['area_deg2']:.1f} at l = {o['l']:.4f}, d = {o['d']:.4f} "
                 f"(grid {o['grid_area_deg2']:.1f})" if table == "II" else
                 f"Table III: ball-joint area at gamma = {o['gamma_deg']:.2f}\n{o['area_deg2']:.1f} at "
                 f"l = {o['l']:.4f}, d = {o['d']:.4f} (grid {o['grid_area_deg2']:.1f})")
        ax.set_title(title, fontsize=9)
    handles, names = axes[0].get_legend_handles_labels()
    fig.legend(handles, names, loc="outside lower center", ncol=len(names), fontsize=8)
    fig.set_layout_engine("constrained")
    _save(plt, fig, path)


def plot_convergence(conv, path, span_r: float = 5.0) -> None:
    """Area against the slider grid's step h per design (``reports/convergence.csv``):
    one panel per table, our ranks coloured in order, the paper's designs dashed grey,
    each design's Richardson limit with its error bar at h = 0 (a first-order sequence is
    a straight line toward it); ``span_r`` is the slider range (max - min height, units
    of r), h = span_r / (heights - 1). The vertical scale is set by our ranks; a paper design
    wholly below it says so in the legend."""
    import pandas as pd

    plt, fig, _ = _figure(figsize=(12.0, 5.6))
    fig.clf()
    tables = [t for t in ("II", "III") if (conv["table"] == t).any()]
    axes = np.atleast_1d(fig.subplots(1, len(tables)))
    cmap = plt.get_cmap("plasma")
    for ax, table in zip(axes, tables):
        t = conv[conv["table"] == table].copy()
        heights = np.sort(t["heights"].unique())
        step = {int(n): span_r / (n - 1) for n in heights}
        t["h"] = [step[int(n)] for n in t["heights"]]
        keys = t.drop_duplicates(["l", "d", "gamma_deg"])
        ours = t[t["rank"].notna()]
        ranks = keys["rank"].dropna()
        top = float(ranks.max()) if len(ranks) else 1.0
        if len(ours):
            lo = float(ours["area_deg2"].min())
            hi = float((ours["extrapolated_area_deg2"] + ours["error_deg2"]).max())
            pad = 0.05 * max(hi - lo, 1.0)
            ylim = (lo - pad, hi + pad)
        else:
            ylim = None
        width = max(step.values())
        for j, (_, k) in enumerate(keys.iterrows()):
            same_gamma = t["gamma_deg"].isna() if pd.isna(k["gamma_deg"]) else t["gamma_deg"] == k["gamma_deg"]
            rows = t[(t["l"] == k["l"]) & (t["d"] == k["d"]) & same_gamma].sort_values("heights")
            name = f"{k['l']:g}, {k['d']:g}" + ("" if table == "II" else f", {k['gamma_deg']:g}")
            if not pd.isna(k["rank"]):
                colour, style = cmap(0.85 * (float(k["rank"]) - 1) / max(top - 1, 1)), "-"
                label = f"rank {int(k['rank'])}: {name}" + (" (paper's too)" if k["source"] == "study+paper" else "")
            else:
                colour, style = "0.5", "--"
                label = f"paper {int(k['paper_rank'])}: {name}"
            if ylim is not None and (rows["area_deg2"].max() < ylim[0]):
                label += f" (below: {rows['area_deg2'].min():.0f}..{k['extrapolated_area_deg2']:.0f})"
            ax.plot(rows["h"], rows["area_deg2"], style, marker="o", ms=3, color=colour, lw=1, label=label)
            x0 = -0.02 * width * (1 + j % 8)
            ax.errorbar([x0], [k["extrapolated_area_deg2"]], yerr=[k["error_deg2"]], fmt="_", color=colour, lw=1,
                        capsize=2)
        ax.axvline(0.0, color="0.6", lw=0.8)
        if ylim is not None:
            ax.set_ylim(*ylim)
        ax.set_xlim(-0.2 * width, 1.05 * width)
        ax.set_xlabel("slider grid step h (r); limits left of h = 0")
        ax.set_ylabel("area inside the polygon (deg$^2$)" if table == "II" else "ball-joint area (deg$^2$)")
        ax.set_title(f"Table {table}: area against the slider grid, Richardson limit +/- error", fontsize=9)
        ax.grid(alpha=0.3)
        twin = ax.secondary_xaxis("top")
        twin.set_xticks([step[int(n)] for n in heights], [str(int(n)) for n in heights], fontsize=7)
        twin.set_xlabel("heights per side", fontsize=8)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=6, frameon=False)
    fig.set_layout_engine("constrained")
    _save(plt, fig, path)


def plot_polygon_sensitivity(sensitivity, vertices, path, top: int = 10) -> None:
    """Table II under the scoring-polygon ensemble: left, the polygons (the study's
    bold); right, each member's rank of the nominal first ``top`` designs (ranks that
    hold lie on the diagonal)."""
    plt, fig, _ = _figure(figsize=(11.0, 5.0))
    fig.clf()
    left, right = fig.subplots(1, 2)
    top = int(min(top, sensitivity["nominal_rank"].max()))
    for m, v in vertices.groupby("member"):
        xy = v.sort_values("vertex")[["roll_deg", "pitch_deg"]].to_numpy(float)
        xy = np.vstack([xy, xy[:1]])
        if m == 0:
            left.plot(xy[:, 0], xy[:, 1], "k-", lw=2, label="the study's polygon", gid="nominal")
        else:
            left.plot(xy[:, 0], xy[:, 1], "-", color="tab:blue", lw=0.7, alpha=0.7,
                      label="ensemble" if m == 1 else None, gid="member")
    _axes(left, f"scoring polygons: the study's and {vertices['member'].max()} members")
    left.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2, fontsize=8, frameon=False)
    s = sensitivity[(sensitivity["nominal_rank"] <= top) & (sensitivity["member"] > 0)]
    members = s["member"].max() if len(s) else 1
    jitter = 0.25 * (s["member"] - (members + 1) / 2) / max(members, 1)
    right.plot(s["nominal_rank"] + jitter, s["rank"], "o", ms=4, color="tab:blue", alpha=0.7, ls="none",
               label="rank under a member", gid="ranks")
    right.plot([0.5, top + 0.5], [0.5, top + 0.5], "k:", lw=1, label="rank held")
    right.set_xticks(range(1, top + 1))
    names = (sensitivity[(sensitivity["member"] == 0) & (sensitivity["nominal_rank"] <= top)]
             .sort_values("nominal_rank"))
    right.set_xticklabels([f"{k}\n{l:g}\n{d:g}" for k, l, d in zip(names["nominal_rank"], names["l"], names["d"])],
                          fontsize=7)
    right.set_xlabel("rank with the study's polygon (l, d below)")
    right.set_ylabel("rank with the member's polygon")
    right.invert_yaxis()
    right.grid(alpha=0.3)
    right.set_title("Table II's ranks under the ensemble", fontsize=10)
    right.legend(loc="upper center", bbox_to_anchor=(0.5, -0.22), ncol=2, fontsize=8, frameon=False)
    fig.set_layout_engine("constrained")
    _save(plt, fig, path)


# -- the design explorer's page (psr.explorer) -------------------------------------------

#: The id of the explorer page's plot (its plotly graph div).
EXPLORER_DIV = "psr-explorer"

_EXPLORER_STATUS = {"one_piece": "one-piece workspace", "disjoint": "disjoint workspace ({pieces} pieces): discarded",
                    "no_workspace": "no workspace under the constraints", "no_home_pose": "no home pose: no workspace"}

_EXPLORER_PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>psr design explorer</title>
<style>
body {{ font-family: sans-serif; margin: 1em 2em; color: #222; }}
h1 {{ font-size: 1.3em; margin-bottom: 0.2em; }}
p.note {{ font-size: 0.9em; color: #444; max-width: 70em; }}
#psr-design {{ font-size: 0.95em; border: 1px solid #ccc; border-radius: 4px; padding: 0.6em 1em; max-width: 70em; }}
#psr-design td {{ padding: 0.1em 1em 0.1em 0; vertical-align: top; }}
#psr-design td:first-child {{ color: #555; }}
</style>
</head>
<body>
<h1>psr design explorer: the 3-PSR parameter study (Talke et al. 2019, Tables II and III)</h1>
<p class="note">Each square is one design (arm length l, platform edge d, in units of the rail radius r),
coloured by its Table II score (the workspace area inside the scoring polygon, Eqs. 14 and 16) or, with the
buttons, by its Table III score (the one-piece ball-joint workspace at the best mounting angle). Crosses are
disjoint designs (discarded, as in the paper); small grey circles have no home pose or no workspace. The
paper's Table II designs are black circles, its Table III designs black diamonds; red numbers are this study's
ranks in the table shown. Hover over a design (or
click it) to see its workspace outline in the roll-pitch plane and its scores below. {grids}</p>
<script>var PSR = {data};</script>
{plot}
<div id="psr-design"></div>
</body>
</html>
"""

_EXPLORER_SCRIPT = """
(function () {
  // after the whole page is parsed: the panel of figures comes after the plot
  if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', start);
  else start();
  function start() {
  var gd = document.getElementById(PSR.div);
  var info = document.getElementById('psr-design');
  var T = PSR.traces;
  function num(v, digits, unit) { return v === null ? null : v.toFixed(digits) + (unit || ''); }
  function row(name, text) { return '<tr><td>' + name + '</td><td>' + text + '</td></tr>'; }
  function describe(k) {
    var o = PSR.designs[k];
    var html = '<b>l = ' + o.l + ' r, d = ' + o.d + ' r</b>: ' + PSR.status[o.status].replace('{pieces}', o.pieces);
    var t = '';
    var scored = o.status !== 'no_home_pose';
    var ii = o.rank_ii !== null ? 'rank ' + o.rank_ii : 'not ranked';
    t += row('Table II', ii + (scored && o.polygon_area_deg2 !== null ? '; area inside the scoring polygon '
         + num(o.polygon_area_deg2, 1, ' deg\u00b2') : ''));
    var iii = o.rank_iii !== null ? 'rank ' + o.rank_iii : 'not ranked';
    if (o.bj_area_deg2 !== null) {
      iii += '; ball-joint area ' + num(o.bj_area_deg2, 1, ' deg\u00b2') + ' at mounting angle \u03b3 = '
             + o.bj_gamma_deg + '\u00b0';
    } else if (scored) {
      iii += '; no one-piece ball-joint workspace at any mounting angle';
    }
    t += row('Table III', iii);
    var force;
    if (!PSR.force_column) force = 'not computed (study_forces.payload_force_stride is 0)';
    else if (o.payload_force_ratio === null) force = 'none (no scored grid point)';
    else force = num(o.payload_force_ratio, 3, '') + ' (largest static belt force per unit payload weight)';
    t += row('payload force ratio', force);
    var marks = PSR.paper.filter(function (p) { return p.index === k; });
    if (marks.length) {
      t += row('in the paper', marks.map(function (p) {
        return 'Table ' + p.table + ' rank ' + p.rank + ' (' + p.area_deg2 + ' deg\u00b2)'; }).join(', '));
    }
    if (o.outline_heights !== null) {
      t += row('outline', 'from a ' + o.outline_heights + ' \u00d7 ' + o.outline_heights + ' slider grid'
               + (o.outline_heights === PSR.study_heights ? ' (the study\u2019s)' : ' (the study\u2019s is '
               + PSR.study_heights + ' \u00d7 ' + PSR.study_heights + ')') + ', simplified to '
               + PSR.simplify_deg + '\u00b0');
    }
    return html + '<table>' + t + '</table>';
  }
  function title(o) { return 'the workspace of l = ' + o.l + ', d = ' + o.d + ' in the roll-pitch plane'; }
  function show(k) {
    if (typeof k !== 'number' || k < 0 || k >= PSR.designs.length) return;
    if (gd.getAttribute('data-selected') === String(k)) return;
    var o = PSR.designs[k];
    gd.setAttribute('data-selected', String(k));
    info.innerHTML = describe(k);
    // [null] for no outline: the trace keeps its legend entry, so the plot does not jump
    function line(v) { return v.length ? v : [null]; }
    Plotly.update(gd, {x: [line(o.ii.roll), line(o.bj.roll), [o.l]], y: [line(o.ii.pitch), line(o.bj.pitch), [o.d]]},
                  {'annotations[1].text': title(o)}, [T.outline_ii, T.outline_bj, T.selected]);
  }
  function pick(ev) {
    if (!ev || !ev.points || !ev.points.length) return;
    show(ev.points[0].customdata);
  }
  gd.on('plotly_hover', pick);
  gd.on('plotly_click', pick);
  gd.setAttribute('data-selected', String(PSR.initial));
  info.innerHTML = describe(PSR.initial);
  }
})();
"""


def explorer_html(data: dict) -> str:
    """The design explorer's page for :func:`psr.explorer.explorer_data`'s ``data``: one
    self-contained HTML file (plotly.js inlined: it works offline, with no server).

    The left panel is the (l, d) map of every design, coloured by its Table II or (a
    button) Table III score; the right panel the roll-pitch outline of the design under
    the pointer (or clicked), with the scoring polygon; below, its ranks, areas and
    force figure.
    """
    import json

    fig, traces, initial = _explorer_figure(data)
    page_data = dict(data, traces=traces, initial=initial, div=EXPLORER_DIV, status=_EXPLORER_STATUS)
    payload = json.dumps(page_data, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")
    plot = fig.to_html(full_html=False, include_plotlyjs=True, div_id=EXPLORER_DIV, post_script=_EXPLORER_SCRIPT,
                       config={"displaylogo": False, "responsive": True})
    study_n, outline_n = data["study_heights"], data["outline_heights"]
    if outline_n < study_n:
        grids = (f"Outlines come from a {outline_n} × {outline_n} slider grid (the study's is {study_n} × {study_n}), "
                 f"those of the ranked designs and the paper's from the study's grid; all are simplified to "
                 f"{data['simplify_deg']:g}°. Areas and ranks are the study's (reports/study.csv).")
    else:
        grids = (f"Outlines come from the study's {study_n} × {study_n} slider grid, simplified to "
                 f"{data['simplify_deg']:g}°. Areas and ranks are the study's (reports/study.csv).")
    return _EXPLORER_PAGE.format(data=payload, plot=plot, grids=grids)


def _explorer_figure(data: dict):
    """The explorer's plotly figure, the index of each named trace, and the design shown
    first (:func:`explorer_html`)."""
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    designs = data["designs"]
    if not designs:
        raise ValueError("the explorer needs at least one design")

    def where(test):
        return [k for k, o in enumerate(designs) if test(o)]

    def hover(label, score):
        return ("l = %{x} r, d = %{y} r<br>" + label + (": %{marker.color:.1f} deg²" if score else "")
                + "<extra></extra>")

    initial = next((k for k, o in enumerate(designs) if o["rank_ii"] == 1),
                   next((k for k, o in enumerate(designs) if o["status"] == "one_piece"), 0))
    first = designs[initial]
    fig = make_subplots(rows=1, cols=2, column_widths=[0.5, 0.5], horizontal_spacing=0.14,
                        subplot_titles=("designs (hover over or click one)",
                                        f"the workspace of l = {first['l']:g}, d = {first['d']:g} "
                                        "in the roll-pitch plane"))
    traces, views = {}, []

    def add(name, trace, view, col):
        traces[name] = len(views)
        views.append(view)
        fig.add_trace(trace, row=1, col=col)

    def designs_trace(keys, name, **marker):
        return go.Scatter(x=[designs[k]["l"] for k in keys], y=[designs[k]["d"] for k in keys], mode="markers",
                          customdata=keys, name=name, marker=marker)

    ok = where(lambda o: o.get("status") == "one_piece")
    scored_bj = [k for k in ok if designs[k]["bj_area_deg2"] is not None]
    colorbar = {"x": 0.43, "len": 0.85, "thickness": 12}
    add("table_ii", designs_trace(ok, "Table II score", symbol="square", size=9, colorscale="Viridis",
                                  color=[designs[k]["polygon_area_deg2"] for k in ok],
                                  colorbar=dict(colorbar, title={"text": "Table II<br>deg²"})), "II", 1)
    fig.data[-1].hovertemplate = hover("area inside the scoring polygon", True)
    add("table_iii", designs_trace(scored_bj, "Table III score", symbol="square", size=9, colorscale="Viridis",
                                   color=[designs[k]["bj_area_deg2"] for k in scored_bj],
                                   colorbar=dict(colorbar, title={"text": "Table III<br>deg²"})), "III", 1)
    fig.data[-1].hovertemplate = hover("ball-joint area, best γ", True)
    no_bj = [k for k in ok if designs[k]["bj_area_deg2"] is None]
    add("no_ball_joint", designs_trace(no_bj, "no one-piece ball-joint workspace", symbol="square-open", size=8,
                                       color="#999"), "III", 1)
    fig.data[-1].hovertemplate = hover("no one-piece ball-joint workspace", False)
    add("disjoint", designs_trace(where(lambda o: o["status"] == "disjoint"), "disjoint (discarded)",
                                  symbol="x-thin", size=7, line={"width": 1.5, "color": "#777"}, color="#777"),
        "both", 1)
    fig.data[-1].hovertemplate = hover("disjoint workspace: discarded", False)
    add("no_workspace", designs_trace(where(lambda o: o["status"] in ("no_home_pose", "no_workspace")),
                                      "no home pose / no workspace", symbol="circle", size=4, color="#bbb"),
        "both", 1)
    fig.data[-1].hovertemplate = hover("no home pose or no workspace", False)
    paper_size = 13
    for table, symbol in (("II", "circle-open"), ("III", "diamond-open")):
        marks = [p for p in data["paper"] if p["table"] == table]
        add(f"paper_{table}", go.Scatter(
            x=[p["l"] for p in marks], y=[p["d"] for p in marks], mode="markers", name=f"paper's Table {table}",
            customdata=[-1 if p["index"] is None else p["index"] for p in marks],
            text=[f"paper's Table {table} rank {p['rank']}: {p['area_deg2']} deg²" for p in marks],
            hovertemplate="l = %{x} r, d = %{y} r<br>%{text}<extra></extra>",
            marker={"symbol": symbol, "size": paper_size, "color": "black", "line": {"width": 2}}), "both", 1)
    for table, column in (("II", "rank_ii"), ("III", "rank_iii")):
        # every eligible design has its ranks; the map labels the first ranking.top
        ranked = where(lambda o: o[column] is not None and o[column] <= data.get("top", o[column]))
        # above the paper's marks (a later trace), and off them: plotly sets text beside its
        # trace's marker, here an invisible one as large as the paper's; a white halo keeps
        # a label legible where it crosses a neighbour's square or mark
        add(f"ranks_{table}", go.Scatter(
            x=[designs[k]["l"] for k in ranked], y=[designs[k]["d"] for k in ranked], mode="markers+text",
            text=[str(designs[k][column]) for k in ranked], textposition="top right",
            marker={"size": paper_size + 2, "opacity": 0, "color": "red"},
            textfont={"color": "red", "size": 13, "weight": "bold",
                      "shadow": "0 0 2px white, 0 0 2px white, 0 0 3px white"},
            name=f"this study's Table {table} ranks", hoverinfo="skip", showlegend=False), table, 1)
        # its legend entry, a red "Aa" as a text trace's (the invisible marker's would be a blot)
        add(f"ranks_{table}_legend", go.Scatter(
            x=[None], y=[None], mode="text", text=[""], textfont={"color": "red", "size": 13, "weight": "bold"},
            name=f"this study's Table {table} ranks", hoverinfo="skip"), table, 1)
    add("selected", go.Scatter(x=[first["l"]], y=[first["d"]], mode="markers", name="shown on the right",
                               hoverinfo="skip", marker={"symbol": "circle-open", "size": 17, "color": "red",
                                                         "line": {"width": 3}}), "both", 1)
    polygon = np.asarray(data["polygon"], float)
    add("polygon", go.Scatter(x=polygon[:, 0], y=polygon[:, 1], mode="lines", name="scoring polygon (Table II)",
                              line={"dash": "dash", "color": "#555", "width": 1}, hoverinfo="skip"), "both", 2)
    def line(values):
        return values or [None]  # the JS's line(): an empty trace would lose its legend entry

    add("outline_ii", go.Scatter(x=line(first["ii"]["roll"]), y=line(first["ii"]["pitch"]), mode="lines",
                                 name="workspace, Eqs. 14 and 16", line={"color": "#1f77b4", "width": 2},
                                 hovertemplate="roll %{x:.1f}°, pitch %{y:.1f}°<extra>Eqs. 14, 16</extra>"), "both", 2)
    add("outline_bj", go.Scatter(x=line(first["bj"]["roll"]), y=line(first["bj"]["pitch"]), mode="lines",
                                 name=f"with the ball joints (≤ {data['ball_joint_limit_deg']:g}°) at the best γ",
                                 line={"color": "#ff7f0e", "width": 2},
                                 hovertemplate="roll %{x:.1f}°, pitch %{y:.1f}°<extra>ball joints</extra>"), "both", 2)
    add("home", go.Scatter(x=[0], y=[0], mode="markers", name="home pose", hoverinfo="skip",
                           marker={"symbol": "cross-thin", "size": 10, "line": {"width": 2, "color": "black"}}),
        "both", 2)

    def visible(table):
        return [v in ("both", table) for v in views]

    for k, v in enumerate(views):
        fig.data[k].visible = v in ("both", "II")
    fig.update_layout(
        height=620, hovermode="closest", margin={"t": 90, "l": 60, "r": 30, "b": 40}, plot_bgcolor="white",
        legend={"orientation": "h", "y": -0.12, "x": 0.5, "xanchor": "center", "font": {"size": 11}},
        updatemenus=[{"type": "buttons", "direction": "right", "x": 0.0, "xanchor": "left", "y": 1.16,
                      "yanchor": "top", "showactive": True, "buttons": [
                          {"label": "Table II: area inside the polygon", "method": "restyle",
                           "args": [{"visible": visible("II")}]},
                          {"label": "Table III: ball-joint area", "method": "restyle",
                           "args": [{"visible": visible("III")}]}]}])
    grid_style = {"showgrid": True, "gridcolor": "#eee", "zeroline": False, "linecolor": "#999", "mirror": True}
    fig.update_xaxes(title_text="arm length l (r)", row=1, col=1, **grid_style)
    fig.update_yaxes(title_text="platform edge d (r)", row=1, col=1, **grid_style)
    fig.update_xaxes(title_text="roll (deg)", row=1, col=2, **grid_style)
    fig.update_yaxes(title_text="pitch (deg)", row=1, col=2, scaleanchor="x2", scaleratio=1, **grid_style)
    return fig, traces, initial
