"""The robust designs (psr/robust.py), timed beside the plain refinement in the same run.

From a run's sweep tables (``--sweeps``, default results/sweep): first one score, the
sweep's (psr.study.score_design, every area of both rules) against the optimiser's
(psr.objective.design_scores, the one area it reads), ms each on the box samples of the
top design of each table, one process; then the plain refinement of both tables
(psr.refine.run_optimum, reports/optimum.csv, ``--processes`` worker processes), then the
robust designs from that optimum as the workflow's two rules run them (psr.robust.
robust_search, which does not need the optimum, then psr.robust.finish_robust, the same
processes): wall and CPU seconds (this process and its reaped workers), and per table
the nominal and the robust optimum with their worst cases.

    .venv/bin/python benchmarks/bench_robust.py [--config config.yaml] [--sweeps results/sweep] [--processes 2]

The last line is ``refine_s=<s> robust_s=<s> search_s=<s> finish_s=<s>`` (wall; robust_s
the sum of the other two).
"""

import argparse
import dataclasses
import os
import platform
import resource
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def cpu_s() -> float:
    """CPU seconds of this process and of its workers that have ended."""
    a, b = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return a.ru_utime + a.ru_stime + b.ru_utime + b.ru_stime


def one_score(study, tolerance, top):
    """ms per design of the sweep's score and of the optimiser's, on the box samples of
    each table's rank 1 (the same designs, alternately, so the load is shared)."""
    from psr import objective as ob
    from psr import robust as rb
    from psr import study as st

    for name in ("II", "III"):
        first = top[(top["table"] == name) & (top["rank"] == 1)].iloc[0]
        x = [float(first["l"]), float(first["d"])] + ([float(first["gamma_deg"])] if name == "III" else [])
        points = rb.box_points(x, tolerance.half_widths(name))
        full, lean = 0.0, 0.0
        for p in points:
            gammas = (float(p[2]),) if name == "III" else ()
            s = dataclasses.replace(study, mounting_angles_deg=gammas)
            t = time.perf_counter()
            st.score_design(s, float(p[0]), float(p[1]))
            full += time.perf_counter() - t
            t = time.perf_counter()
            ob.design_scores(study, name, float(p[0]), float(p[1]), gammas)
            lean += time.perf_counter() - t
        n = len(points)
        print(f"one score, Table {name} ({n} designs): score_design {1e3 * full / n:.1f} ms, "
              f"design_scores {1e3 * lean / n:.1f} ms ({full / lean:.2f}x)")


def main():
    from psr import config
    from psr import refine as rf
    from psr import robust as rb
    from psr import study as st

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", type=Path, default=ROOT / "config.yaml")
    parser.add_argument("--sweeps", type=Path, default=ROOT / "results" / "sweep")
    parser.add_argument("--processes", type=int, default=2)
    args = parser.parse_args()
    cfg = config.load(args.config, check_sources=False)
    study = config.study_from_dict(cfg, str(args.config))
    settings, tolerance = config.refine_from_dict(cfg, str(args.config)), config.tolerance_from_dict(cfg)
    table = st.read_sweep_tables(sorted(args.sweeps.glob("l_*.csv")))
    print(f"{len(table)} designs read from {args.sweeps}; slider grid {study.grid.n}; tolerance {tolerance}")

    top = rf.ranked(table, study, study.top)
    one_score(study, tolerance, top)
    t, c = time.perf_counter(), cpu_s()
    optimum, path, _ = rf.run_optimum(study, settings, table, processes=args.processes)
    refine_s = time.perf_counter() - t
    print(f"plain refinement (both tables, maps included): {refine_s:.1f} s, {cpu_s() - c:.1f} CPU s, "
          f"{len(path)} scores")

    t, c = time.perf_counter(), cpu_s()
    search = rb.robust_search(study, tolerance, top, processes=args.processes)
    search_s = time.perf_counter() - t
    scores = sum(b.score_evaluations for b in search.best.values())
    print(f"robust search (both tables, {study.top} grid designs each; rule search_robust_designs): {search_s:.1f} s, "
          f"{cpu_s() - c:.1f} CPU s; the winning starts took {scores} scores")
    t, c = time.perf_counter(), cpu_s()
    robust, maps = rb.finish_robust(study, search, optimum, processes=args.processes)
    finish_s = time.perf_counter() - t
    robust_s = search_s + finish_s
    print(f"robust finish (nominal optima, {len(maps)} map points; rule robust_designs): {finish_s:.1f} s, "
          f"{cpu_s() - c:.1f} CPU s")
    for name in ("II", "III"):
        r = robust[robust["table"] == name].set_index("kind")
        for kind in ("nominal_optimum", "robust_optimum"):
            o = r.loc[kind]
            g = f", gamma {o['gamma_deg']:.3f}" if name == "III" else ""
            print(f"  Table {name} {kind}: l {o['l']:.4f}, d {o['d']:.4f}{g}: {o['area_deg2']:.1f} deg^2, worst "
                  f"{o['robust_area_deg2']:.1f} ({100 * (o['robust_area_deg2'] / o['area_deg2'] - 1):+.1f} %), "
                  f"Eq. 14 clearance {o['eq14_margin_mm']:.3f} mm")
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores (load average {load:.1f} after the run)")
    print(f"refine_s={refine_s:.1f} robust_s={robust_s:.1f} search_s={search_s:.1f} finish_s={finish_s:.1f}")


if __name__ == "__main__":
    main()
