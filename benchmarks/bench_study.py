"""The whole default study, as a user runs it: `snakemake -j2 reports/top6.csv` from an
empty results/ (a copy of the workflow in a temporary folder, so the repository's own
results are untouched).

Prints the job count, the wall time, the Table II/III tops and the paper checks; the CPU
seconds of each stage summed over the designs (solver, pose, areas, the rest, from the
sweep jobs' logs); the wall time over half the solver's CPU time (how far the whole is
from its kinematics alone on 2 cores); and, with ``--reference DIR`` (a copy of an
earlier run's reports/top6.csv and results/sweep/), whether every table equals it to
1e-9 relative. Then, in the same run, the kinematics alone: every design's grid solved
(psr's compiled continuation, no pose, no areas, no files) in ``--cores`` processes, one
arm length at a time, and the study's wall time over that one (issue 25 asks at most
1.1). The last line is ``study_s=<s> solver_cpu_s=<s> areas_cpu_s=<s> kinematics_s=<s>``.

    .venv/bin/python benchmarks/bench_study.py [--cores 2] [--reference DIR] [--keep DIR] [--no-kinematics]
"""

import argparse
import io
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
STAGES = ("solver", "pose", "areas", "rest")


def check(top_csv: str) -> None:
    """The issue's criteria against the paper's Tables II and III."""
    import pandas as pd

    top = pd.read_csv(io.StringIO(top_csv))
    t2, t3 = top[top.table == "II"], top[top.table == "III"]
    r2, r3 = t2.iloc[0], t3.iloc[0]
    checks = {
        "Table II: all on l + d = 2.15 +- 0.025": bool((abs(t2.l + t2.d - 2.15) <= 0.025 + 1e-9).all()),
        "Table II: rank 1 l within 0.05 of 0.825": abs(r2.l - 0.825) <= 0.05 + 1e-9,
        "Table II: areas within 10 % of the paper's": bool((abs(t2.area_deg2 / t2.paper_area_deg2 - 1) <= 0.10).all()),
        "Table III: rank 1 l in [0.95, 1.0], d in [1.05, 1.175], gamma in [29, 34]":
            0.95 <= r3.l <= 1.0 and 1.05 <= r3.d <= 1.175 and 29 <= r3.gamma_deg <= 34,
        "Table III: rank 1 area within 3 % of 2816.5": abs(r3.area_deg2 / 2816.5 - 1) <= 0.03,
    }
    for name, ok in checks.items():
        print(f"{'PASS' if ok else 'FAIL'}  {name}")


def stage_cpu(logs: Path) -> dict[str, float]:
    """CPU seconds per stage summed over the sweep jobs' logs (psr.study.sweep_rows writes them)."""
    total = dict.fromkeys(STAGES, 0.0)
    for log in sorted(logs.glob("*.log")):
        for line in log.read_text().splitlines():
            if "stage_cpu_s" in line:
                for key, value in re.findall(r"(\w+)=([0-9.eE+-]+)", line):
                    if key in total:
                        total[key] += float(value)
    return total


def same_tables(pairs, rtol: float = 1e-9) -> bool:
    """Each table equal to its reference: same rows in the same order, other columns
    exactly, floats to ``rtol`` relative. Prints what differs."""
    import numpy as np
    import pandas as pd

    ok = True
    for ref_path, new_path in pairs:
        if not new_path.exists():
            print(f"DIFF  {new_path.name}: missing")
            ok = False
            continue
        a, b = pd.read_csv(ref_path), pd.read_csv(new_path)
        if list(a.columns) != list(b.columns) or len(a) != len(b):
            print(f"DIFF  {new_path.name}: columns or rows differ")
            ok = False
            continue
        for c in a.columns:
            x, y = a[c].to_numpy(), b[c].to_numpy()
            if a[c].dtype.kind == "f" or b[c].dtype.kind == "f":
                x, y = x.astype(float), y.astype(float)
                with np.errstate(invalid="ignore", divide="ignore"):
                    rel = np.abs(x - y) / np.abs(x)
                bad = (np.isnan(x) != np.isnan(y)) | (~np.isnan(x) & (x != y) & ~(rel <= rtol))
            else:
                bad = x != y
            if bad.any():
                ok = False
                worst = np.nanmax(rel[bad]) if a[c].dtype.kind == "f" else float("nan")
                print(f"DIFF  {new_path.name} {c}: {int(bad.sum())} rows (largest relative difference {worst:.2e})")
    return ok


def _solve_arm_length(args) -> int:
    """The grids of every design with one arm length, solved and nothing else: the number
    of designs with a home pose."""
    from psr.design import Design
    from psr.forward import solve_grid

    study, l = args
    h = study.grid.heights
    solved = 0
    for d in study.platform_edges:
        design = Design(l=l, d=d, ball_joint_limit_deg=study.ball_joint_limit_deg)
        if design.has_home_pose:
            solve_grid(design, h, h, study.grid.h1)
            solved += 1
    return solved


def kinematics_sweep(config: Path, cores: int) -> tuple[float, int]:
    """(wall s, designs solved): the study's grids solved alone, arm lengths over ``cores``
    fresh processes (each imports psr and finds the compiled library once)."""
    import multiprocessing

    import psr.config

    study = psr.config.load_study(config)
    t = time.perf_counter()
    with multiprocessing.get_context("spawn").Pool(cores) as pool:
        solved = sum(pool.map(_solve_arm_length, [(study, l) for l in study.arm_lengths], chunksize=1))
    return time.perf_counter() - t, solved


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cores", type=int, default=2)
    parser.add_argument("--reference", type=Path, help="folder with top6.csv and sweep/*.csv of an earlier run")
    parser.add_argument("--keep", type=Path, help="copy the run's reports/ and results/ here")
    parser.add_argument("--no-kinematics", action="store_true", help="skip the kinematics-only sweep")
    args = parser.parse_args()
    snakemake = Path(sys.executable).with_name("snakemake")
    jflag = f"-j{args.cores}"
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        for name in ("Snakefile", "config.yaml"):
            shutil.copy(ROOT / name, work / name)
        shutil.copytree(ROOT / "workflow", work / "workflow", symlinks=False)
        dry = subprocess.run([str(snakemake), "-n", jflag, "reports/top6.csv"], cwd=work, capture_output=True,
                             text=True, check=True)
        jobs = next((line.split()[1] for line in dry.stdout.splitlines() if line.strip().startswith("total")), "?")
        t = time.perf_counter()
        subprocess.run([str(snakemake), jflag, "reports/top6.csv"], cwd=work, check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        wall = time.perf_counter() - t
        top = (work / "reports" / "top6.csv").read_text()
        stages = stage_cpu(work / "logs" / "sweep_designs")
        same = None
        if args.reference:
            sweeps = [(p, work / "results" / "sweep" / p.name) for p in sorted((args.reference / "sweep").glob("*.csv"))]
            same = (same_tables([(args.reference / "top6.csv", work / "reports" / "top6.csv")]), same_tables(sweeps))
        if args.keep:
            for sub in ("reports", "results", "logs"):
                shutil.copytree(work / sub, args.keep / sub, dirs_exist_ok=True)
        kinematics = None if args.no_kinematics else kinematics_sweep(work / "config.yaml", args.cores)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores (load average {load:.1f} after the run); "
          f"snakemake {jflag} reports/top6.csv, {jobs} jobs")
    print(top.rstrip())
    check(top)
    compute = sum(stages.values())
    print("CPU s per stage, summed over the designs: " + ", ".join(f"{k} {stages[k]:.1f}" for k in STAGES)
          + f"; total {compute:.1f} (best possible on {args.cores} cores: {compute / args.cores:.1f} s)")
    if stages["solver"] > 0:
        print(f"study wall / (solver CPU / {args.cores}): {wall / (stages['solver'] / args.cores):.2f}")
    if same is not None:
        print(f"equal to {args.reference} to 1e-9: top6.csv {'yes' if same[0] else 'NO'}, "
              f"results/sweep/*.csv {'yes' if same[1] else 'NO (DIFF lines above)'}")
    if kinematics is not None:
        print(f"kinematics alone ({kinematics[1]} designs' grids solved on {args.cores} processes, no pose, areas "
              f"or files): {kinematics[0]:.1f} s; study wall / kinematics wall: {wall / kinematics[0]:.2f}")
    print(f"study_s={wall:.1f} solver_cpu_s={stages['solver']:.1f} areas_cpu_s={stages['areas']:.1f}"
          + (f" kinematics_s={kinematics[0]:.1f}" if kinematics is not None else ""))


if __name__ == "__main__":
    main()
