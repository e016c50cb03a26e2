"""Workspace areas of one design: the fast exact path against the plain shapely union.

For the built design (l = 0.975, d = 1.15) on the paper's 200 x 200 grid, one core:
the areas with the ball-joint limit at all 26 mounting angles (20..45 deg), and the
Eq. 14 + 16 area raw and inside the scoring polygon, each by psr's fast path and by
the plain union of every cell image; all areas of the design as the study scores them
(cell images, Eq. 14 + 16 raw and in the polygon, 26 angles, from a fresh sweep); the
study's scoring of one design at 200 x 200 and 800 x 800 heights; then the largest
fast-vs-union difference over a spread of designs. The boundary rule: its Table II area
against the plain union of the same pieces, and both rules at 100-800 heights per side.

    .venv/bin/python benchmarks/bench_workspace.py
"""

import os

if hasattr(os, "sched_setaffinity"):
    os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})

import time  # noqa: E402

import numpy as np  # noqa: E402
from scipy import ndimage  # noqa: E402

from psr import Design, area  # noqa: E402
from psr import workspace as ws  # noqa: E402

POLYGON = ws.scoring_polygon([(-3.84, 54.0), (3.84, 54.0), (44.02, -29.71), (38.26, -38.0), (-38.26, -38.0),
                              (-44.02, -29.71)])
GAMMAS = np.arange(20, 46)


def timed(fn, repeat=5, clock=time.perf_counter):
    best, out = np.inf, None
    for _ in range(repeat):
        t = clock()
        out = fn()
        best = min(best, clock() - t)
    return best, out


def main():
    design = Design(0.975, 1.15)
    t_sweep, s = timed(lambda: ws.sweep(design), 5)
    print(f"sweep (solve 200 x 200 grid + poses): {t_sweep * 1e3:.1f} ms")
    base = ws.Constraints()
    # the pose's parts (docs/workspace.md, "The pose"): the lean pose, the ball joint over the
    # whole grid, and near the workspace only (what mounting_angle_scores evaluates)
    near = ndimage.binary_dilation(s.valid(base), np.ones((3, 3), bool)) & s.solved
    times = [timed(lambda f=name, k=k: ws.grid_outputs(f, s.solution, design.params, where=k), 20, time.process_time)[0]
             for name, k in (("sweep_pose", None), ("sweep_lean_pose", None), ("sweep_ball_joint", None),
                             ("sweep_ball_joint", near))]
    print("pose, CPU ms: sweep_pose {:.2f}, sweep_lean_pose {:.2f}, sweep_ball_joint {:.2f} (whole grid), "
          "{:.2f} near the workspace ({} of {} solved points)".format(*(1e3 * t for t in times), near.sum(),
                                                                      s.solved.sum()))
    t_fast, (areas, _) = timed(lambda: ws.mounting_angle_areas(s, base, GAMMAS), 10)

    def plain():
        return [ws.area(s, s.valid(ws.Constraints(ball_joint=True), g), method="union") for g in GAMMAS]

    t_union, union = timed(plain, 1)
    err = np.max(np.abs(np.array(areas) - union) / np.maximum(union, 1e-9))
    print(f"26 mounting angles (one pass, both rules; the cell rule's areas here): fast {t_fast * 1e3:.1f} ms, "
          f"plain union {t_union * 1e3:.0f} ms ({t_union / t_fast:.0f}x), largest relative difference {err:.1e}")
    print(f"  best mounting angle {GAMMAS[np.argmax(areas)]} deg: {max(areas):.1f} deg^2")
    v = s.valid(base)

    def all_areas():
        fresh = ws.Sweep(s.design, s.grid, s.solution, s.roll_deg, s.pitch_deg, s.arm_dot_rail, s.arm_dot_normal,
                         s.arm_normal_cos, s.gamma_min_deg, s.gamma_max_deg, s.arm_dot_z)  # no cell images yet
        fresh_valid = fresh.valid(base)
        return ws.areas(fresh, fresh_valid, POLYGON), ws.mounting_angle_areas(fresh, base, GAMMAS)

    t_all, _ = timed(all_areas, 20)
    print(f"all areas of the design (cell images, Eq. 14 + 16 raw and in the polygon, 26 angles): {t_all * 1e3:.1f} ms")
    for label, poly in (("raw", None), ("in polygon", POLYGON)):
        s._cache.clear()
        tf, a = timed(lambda p=poly: (s._cache.clear(), ws.area(s, v, p))[1], 3)
        tu, b = timed(lambda p=poly: ws.area(s, v, p, method="union"), 1)
        print(f"Eq. 14 + 16 area {label}: fast {tf * 1e3:.1f} ms, plain union {tu * 1e3:.0f} ms, "
              f"{a:.2f} vs {b:.2f} deg^2")
    # The boundary rule (docs/workspace.md): its cost beside the cell rule's, its baseline the
    # plain union of the same pieces, and how both rules converge in the slider grid.
    tb, (braw, binside) = timed(lambda: ws.workspace_areas(s, base, POLYGON), 5)
    margin = ws.margins(s, base)
    whole, cut = ws.boundary_cells(s.cells, margin)

    def plain_boundary():
        parts = area.part_polygons(area.valid_parts(s.cells, margin, cut))
        union = ws.shapely.union_all(np.concatenate([area.cell_polygons(s.cells, whole), parts]))
        return union.intersection(POLYGON).area

    tpb, pb = timed(plain_boundary, 1)
    print(f"Eq. 14 + 16 boundary area in polygon: fast {tb * 1e3:.1f} ms, plain union of the same pieces "
          f"{tpb * 1e3:.0f} ms, {binside:.4f} vs {pb:.4f} deg^2 ({cut.sum()} cut cells)")
    bj = ws.Constraints(ball_joint=True)
    print("built design, ball joint at 30 deg, by heights per side: whole cells / boundary rule (deg^2)")
    for n in (100, 200, 400, 800):
        sn = ws.sweep(Design(0.975, 1.15, gamma_deg=30), ws.SliderGrid(n=n))
        print(f"  {n:4d}: {ws.workspace_areas(sn, bj, rule='cells')[0]:9.2f} / {ws.workspace_areas(sn, bj)[0]:9.3f}")
    import psr.config
    import psr.study

    per_grid = {}
    for n in (200, 800):
        study = psr.config.study_from_dict({"slider_grid": {"heights": n}}, "bench")
        psr.study.score_design(study, 0.975, 1.15)  # first touch of the larger arrays outside the timing
        per_grid[n], _ = timed(lambda st=study: psr.study.score_design(st, 0.975, 1.15), 7 if n == 200 else 3,
                               clock=time.process_time)
        print(f"scoring the design at {n} x {n} heights (solve, pose, areas, pieces): {per_grid[n] * 1e3:.0f} ms CPU")
    print(f"  800 x 800 over 200 x 200: {per_grid[800] / per_grid[200]:.1f}x for 16x the grid points")
    worst = 0.0
    for l in np.linspace(0.6, 1.5, 5):
        for d in np.linspace(0.6, 1.5, 5):
            design = Design(l, d)
            if not design.has_home_pose:
                continue
            s = ws.sweep(design, ws.SliderGrid(n=100))
            for c in (ws.Constraints(), ws.Constraints(eq16=None), ws.Constraints(ball_joint=True)):
                vv = s.valid(c)
                u = ws.area(s, vv, method="union")
                if u > 0:
                    worst = max(worst, abs(ws.area(s, vv) - u) / u)
    print(f"fast vs union over 25 designs x 3 constraint sets (100 x 100 grids): largest relative difference {worst:.1e}")
    print(f"workspace_26_angles_ms={t_fast * 1e3:.1f} all_areas_ms={t_all * 1e3:.1f} baseline_ms={t_union * 1e3:.0f} "
          f"scale_800_over_200={per_grid[800] / per_grid[200]:.1f}")


if __name__ == "__main__":
    main()
