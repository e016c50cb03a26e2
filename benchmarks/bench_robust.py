"""The robust designs (psr/robust.py), timed beside the plain refinement in the same run.

From a run's sweep tables (``--sweeps``, default results/sweep): the plain refinement
of both tables (psr.refine.run_optimum, reports/optimum.csv, ``--processes`` worker
processes), then the robust designs from that optimum (psr.robust.run_robust, the
``tolerance:`` section's search, the same processes): their wall times, the scores they
took, and per table the nominal and the robust optimum with their worst cases.

    .venv/bin/python benchmarks/bench_robust.py [--config config.yaml] [--sweeps results/sweep] [--processes 2]

The last line is ``refine_s=<s> robust_s=<s>``.
"""

import argparse
import os
import platform
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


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

    t = time.perf_counter()
    optimum, path, _ = rf.run_optimum(study, settings, table, processes=args.processes)
    refine_s = time.perf_counter() - t
    print(f"plain refinement (both tables, maps included): {refine_s:.1f} s, {len(path)} scores")

    top = rf.ranked(table, study, study.top)
    t = time.perf_counter()
    robust, maps = rb.run_robust(study, tolerance, top, optimum, processes=args.processes)
    robust_s = time.perf_counter() - t
    print(f"robust designs (both tables, {study.top} grid designs each, {len(maps)} map points): {robust_s:.1f} s")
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
    print(f"refine_s={refine_s:.1f} robust_s={robust_s:.1f}")


if __name__ == "__main__":
    main()
