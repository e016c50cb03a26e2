"""Figures of the parameter study (psr.study) and of the study beyond its grid
(psr.refine): the area maps of Tables II and III, the optimal workspaces (paper Fig. 4),
area against force, the continuous optima, grid convergence and the scoring polygon's
ensemble."""

from __future__ import annotations

import numpy as np
import shapely

from . import common
from .common import draw_region, new_figure, roll_pitch_axes


def plot_study_area(table, top, path) -> None:
    """Area over the (l, d) grid: Table II score and Table III score, top designs marked.

    Our top six are red rings labelled by rank (placed so that no two labels overlap);
    the paper's top six are white crosses edged in black, visible on every colour of the
    map; one legend below both panels, off the data.
    """
    plt, fig, axes = new_figure(figsize=(11.0, 5.2))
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
    common.save_figure(plt, fig, path)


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
    plt, fig, ax = new_figure(figsize=(6.0, 6.4))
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
        draw_region(ax, region.geometry, label=label, **styles[table])
    poly = np.asarray(list(polygon_vertices) + [polygon_vertices[0]])
    ax.plot(poly[:, 0], poly[:, 1], "k-", lw=1, label="scoring polygon")
    if validation_path is not None:
        ax.plot(validation_path[:, 0], validation_path[:, 1], "k--", lw=1, label="workspace validation path")
    roll_pitch_axes(ax, "optimal workspaces (paper Fig. 4)")
    fig.legend(loc="outside lower center", fontsize=7)
    common.save_figure(plt, fig, path)


def plot_study_force(table, top, path) -> None:
    """Every design's Table II area against its largest static belt force per unit
    payload weight over its scored workspace (``payload_force_ratio``), with the study's
    and the paper's Table II and III designs marked."""
    plt, fig, ax = new_figure(figsize=(7.5, 5.4))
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
    common.save_figure(plt, fig, path)


# --- the study beyond its grid (psr/refine.py) ---

def plot_optimum(maps: dict, paths, optimum, grid_l, grid_d, path) -> None:
    """The objective around each table's continuous optimum: a contour of the score in
    l and d (Table III at the optimum's gamma), the design grid's points, each start's
    path (its successive best points) and the grid and continuous optima.

    ``maps``: ``{"II": DataFrame, "III": DataFrame}`` of :func:`psr.refine.objective_map`;
    ``paths``: the evaluations (:data:`psr.refine.PATH_COLUMNS`); ``optimum``: the rows
    of ``reports/optimum.csv``; ``grid_l``, ``grid_d``: the design grid's values (units of r).
    """
    plt, fig, _ = new_figure(figsize=(11.0, 5.4))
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
    common.save_figure(plt, fig, path)


def plot_convergence(conv, path, span_r: float = 5.0) -> None:
    """Area against the slider grid's step h per design (``reports/convergence.csv``):
    one panel per table, our ranks coloured in order, the paper's designs dashed grey,
    each design's Richardson limit with its error bar at h = 0 (a first-order sequence is
    a straight line toward it); ``span_r`` is the slider range (max - min height, units
    of r), h = span_r / (heights - 1). The vertical scale is set by our ranks; a paper design
    wholly below it says so in the legend."""
    import pandas as pd

    plt, fig, _ = new_figure(figsize=(12.0, 5.6))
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
    common.save_figure(plt, fig, path)


def plot_polygon_sensitivity(sensitivity, vertices, path, top: int = 10) -> None:
    """Table II under the scoring-polygon ensemble: left, the polygons (the study's
    bold); right, each member's rank of the nominal first ``top`` designs (ranks that
    hold lie on the diagonal)."""
    plt, fig, _ = new_figure(figsize=(11.0, 5.0))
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
    roll_pitch_axes(left, f"scoring polygons: the study's and {vertices['member'].max()} members")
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
    common.save_figure(plt, fig, path)
