"""psr size for one requirement, end to end as a user runs it (docs/sizing.md).

The paper's case (sea state 4, 120 s, its default 40 realisations and 10 held out, at
2 m/s; 15 kg on the default 0.2 x 0.2 m footprint; the example motor catalogue) with the study's results present (reports/top6.csv: six
Table III designs screened) and without them (the built design alone). Each run is a
fresh ``python -m psr size`` process (imports, the sea, lookup tables, the screen, the
drive choice, the verified plan, the four files), timed from outside, best and worst of
``--repeat`` runs. Targets: under 30 s with the results, under 3 minutes without, on 2 cores.

    .venv/bin/python benchmarks/bench_sizing.py [--repeat 3] [--top6 reports/top6.csv]
"""

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def run(top6: str, out: Path) -> tuple[float, dict]:
    # 2 m/s: over the default 40 realisations of sea state 4 the sliders need 1.89 m/s (docs/sizing.md)
    argv = [sys.executable, "-m", "psr", "size", "--sea-state", "4", "--payload-kg", "15", "--speed-mps", "2",
            "--motors", str(ROOT / "docs" / "motors.example.yaml"), "--config", str(ROOT / "config.yaml"),
            "--top6", top6, "--name", "paper_ss4", "--out", str(out), "--json"]
    start = time.perf_counter()
    done = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True,
                          env=dict(os.environ, PYTHONPATH=str(ROOT)))
    elapsed = time.perf_counter() - start
    if done.returncode != 0:
        raise SystemExit(f"psr size failed: {done.stderr}")
    return elapsed, json.loads(done.stdout)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--top6", default=str(ROOT / "reports" / "top6.csv"))
    args = parser.parse_args()
    print(f"{platform.machine()}, {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}, python {platform.python_version()}")
    cases = [("with the study's results", args.top6), ("without them", str(ROOT / "no-such-top6.csv"))]
    if not Path(args.top6).exists():
        print(f"({args.top6} is missing: run `snakemake -j2 reports/top6.csv` for the first case)")
        cases = cases[1:]
    with tempfile.TemporaryDirectory() as tmp:
        for n, (label, top6) in enumerate(cases):
            times = []
            for k in range(args.repeat):  # a folder per run: psr size replaces none without --force
                elapsed, out = run(top6, Path(tmp) / f"case{n}_{k}")
                times.append(elapsed)
            print(f"{label:26s} {min(times):6.1f} s best, {max(times):6.1f} s worst of {len(times)}: r = "
                  f"{out['rail_radius_m']:.3f} m, l/r {out['arm_length_r']:g}, d/r {out['platform_edge_r']:g}, "
                  f"gamma {out['mounting_angle_deg']:g}, rail 0..{out['rail_travel_m'][1]:.2f} m, "
                  f"{out['motor']} on {out['travel_per_rev_m']:g} m/turn, least margin {out['min_torque_margin']:.2f}")


if __name__ == "__main__":
    main()
