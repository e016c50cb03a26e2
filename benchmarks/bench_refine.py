"""The study beyond its grid (psr/refine.py), timed against the grid study in the same run.

Baseline: the plain grid evaluation, every design of config.yaml's study scored once at
its slider grid (1,681 designs, ``--cores`` processes, as the sweep jobs do), its
evaluation count and wall time. Then, on one core each: both refinements (Table II in
(l, d), Table III in (l, d, gamma), ``refine.starts`` starts each), the objective maps of
the optimum figure, the convergence study (``refine.convergence_top`` ranks of each
table and the paper's twelve at ``refine.convergence_heights``, every mounting angle at
every grid) and the polygon ensemble. Targets (issue 16): both refinements under 60 s,
the convergence study under 3 minutes, on 2 cores.

    .venv/bin/python benchmarks/bench_refine.py [--config config.yaml] [--cores 2] [--sweeps results/sweep]

``--sweeps DIR`` reuses a run's sweep tables instead of scoring the grid again (then the
baseline is not timed). The last line is
``grid_s=<s> refine_s=<s> optimum_s=<s> convergence_s=<s> sensitivity_s=<s>`` (``optimum_s``: the
rule refine_designs' work, ``run_optimum`` on ``--cores`` processes, timed beside one process).
"""

import argparse
import os
import platform
import sys
import time
from multiprocessing import Pool
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def _sweep(args):
    from psr import study as st

    study, l = args
    return st.sweep_rows(study, l)


def main():
    import pandas as pd

    from psr import config
    from psr import refine as rf
    from psr import study as st

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", type=Path, default=ROOT / "config.yaml")
    parser.add_argument("--cores", type=int, default=2)
    parser.add_argument("--sweeps", type=Path, help="a folder of sweep tables l_<l>.csv to reuse")
    args = parser.parse_args()
    cfg = config.load(args.config, check_sources=False)
    study, settings = config.study_from_dict(cfg, str(args.config)), config.refine_from_dict(cfg, str(args.config))
    print(f"area rule: {study.area_rule}; slider grid {study.grid.n}; "
          f"{len(study.arm_lengths)} x {len(study.platform_edges)} designs, {len(study.mounting_angles_deg)} angles")

    grid_s = float("nan")
    if args.sweeps:
        table = st.read_sweep_tables(sorted(args.sweeps.glob("l_*.csv")))
        print(f"grid: {len(table)} designs read from {args.sweeps} (not timed)")
    else:
        t = time.perf_counter()
        with Pool(args.cores) as pool:
            rows = [r for part in pool.map(_sweep, [(study, l) for l in study.arm_lengths]) for r in part]
        grid_s = time.perf_counter() - t
        table = pd.DataFrame(rows)
        print(f"grid (baseline): {len(table)} evaluations in {grid_s:.1f} s on {args.cores} processes "
              f"({grid_s * args.cores / len(table) * 1e3:.1f} ms per evaluation and core)")

    top = rf.ranked(table, study, max(settings.starts, settings.convergence_top))
    t = time.perf_counter()
    results = [rf.refine(study, name, rf.starts_of(top, name, settings.starts), settings.tolerance_steps,
                         settings.tolerance_deg2, settings.max_evaluations) for name in ("II", "III")]
    refine_s = time.perf_counter() - t
    for r in results:
        gain = r.best_area - r.start_area
        print(f"Table {r.table}: grid {tuple(round(x, 4) for x in r.start)} {r.start_area:.2f} -> "
              f"{tuple(round(x, 4) for x in r.best)} {r.best_area:.2f} deg^2 (+{gain:.2f}, "
              f"{100 * gain / r.start_area:+.2f} %), {r.evaluations} evaluations")
    evaluations = sum(r.evaluations for r in results)
    print(f"both refinements: {refine_s:.1f} s, {evaluations} evaluations on 1 core "
          f"({refine_s / evaluations * 1e3:.1f} ms each; target < 60 s)")

    optima = pd.DataFrame([{"table": r.table, "l": r.best[0], "d": r.best[1],
                            "gamma_deg": r.best[2] if len(r.best) > 2 else float("nan"), "rank": 1,
                            "paper_rank": float("nan"), "source": "optimum"} for r in results])
    for _, o in rf.convergence(study, optima, settings.convergence_heights).drop_duplicates("table").iterrows():
        print(f"Table {o['table']} continuous optimum on finer slider grids: Richardson limit "
              f"{o['extrapolated_area_deg2']:.2f} +- {o['error_deg2']:.2g} deg^2 (order {o['order']:.2f})")

    t = time.perf_counter()
    for r in results:
        _, _, scale = rf.design_bounds(study, r.table)
        rf.objective_map(study, r.table, r.best, settings.map_half_width_steps * float(max(scale[:2])),
                         settings.map_points, include=[r.start])
    map_s = time.perf_counter() - t
    print(f"objective maps (figure): {2 * settings.map_points ** 2} evaluations in {map_s:.1f} s")

    # the workflow's rule: both refinements and their maps, on --cores worker processes,
    # against the same on one (baseline, same run); the tables must be the same bit for bit
    timed = {}
    for processes in (args.cores, 1):
        t = time.perf_counter()
        timed[processes] = (rf.run_optimum(study, settings, table, processes=processes), time.perf_counter() - t)
    same = all(a.equals(b) for a, b in zip(timed[args.cores][0], timed[1][0]))
    optimum_s = timed[args.cores][1]
    print(f"run_optimum (rule refine_designs): {optimum_s:.1f} s on {args.cores} processes, {timed[1][1]:.1f} s on "
          f"one ({timed[1][1] / optimum_s:.2f}x); tables {'identical' if same else 'DIFFERENT'}")

    designs = rf.convergence_designs(top, settings.convergence_top)
    t = time.perf_counter()
    conv = rf.convergence(study, designs, settings.convergence_heights)
    convergence_s = time.perf_counter() - t
    pairs = len(designs.drop_duplicates(["l", "d"]))
    print(f"convergence: {len(designs)} designs ({pairs} distinct (l, d)) x grids {settings.convergence_heights}, "
          f"{len(study.mounting_angles_deg)} angles each: {convergence_s:.1f} s on 1 core (target < 180 s)")
    for by in ("rank", "paper_rank"):
        sep = rf.separations(conv, by)
        for name, s in sep.groupby("table"):
            nxt = s["separated_from_next"].dropna()
            first = s["separated_from_first"].dropna()
            print(f"  Table {name} by {by}: {int(nxt.sum())} of {len(nxt)} consecutive pairs separated; "
                  f"rank 1 separated from {int(first.sum())} of {len(first)}; errors "
                  f"{s['error_deg2'].min():.3g}..{s['error_deg2'].max():.3g} deg^2")

    t = time.perf_counter()
    sens, _ = rf.run_sensitivity(study, settings, table)
    sensitivity_s = time.perf_counter() - t
    surv = rf.survivors(sens)
    print(f"polygon ensemble: {settings.polygon_members} members x {settings.polygon_candidates} designs in "
          f"{sensitivity_s:.1f} s; of ranks 1-6, hold their rank in every member: "
          f"{list(surv.loc[surv['holds_rank'], 'nominal_rank'])}, stay in the top 6: "
          f"{list(surv.loc[surv['stays_in_top'], 'nominal_rank'])}; the deepest nominal rank in a member's top 6: "
          f"{rf.deepest_entrant(sens)} of {settings.polygon_candidates} re-scored")
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores (load average {load:.1f} after the run)")
    print(f"grid_s={grid_s:.1f} refine_s={refine_s:.1f} optimum_s={optimum_s:.1f} convergence_s={convergence_s:.1f} "
          f"sensitivity_s={sensitivity_s:.1f}")


if __name__ == "__main__":
    main()
