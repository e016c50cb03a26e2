"""The whole default study, as a user runs it: `snakemake -j2 reports/top6.csv` from an
empty results/ (a copy of the workflow in a temporary folder, so the repository's own
results are untouched). Prints the job count, the wall time and the Table II/III tops.

    .venv/bin/python benchmarks/bench_study.py
"""

import io
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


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


def main():
    snakemake = Path(sys.executable).with_name("snakemake")
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        for name in ("Snakefile", "config.yaml"):
            shutil.copy(ROOT / name, work / name)
        shutil.copytree(ROOT / "workflow", work / "workflow", symlinks=False)
        dry = subprocess.run([str(snakemake), "-n", "-j2", "reports/top6.csv"], cwd=work, capture_output=True,
                             text=True, check=True)
        jobs = next((line.split()[1] for line in dry.stdout.splitlines() if line.strip().startswith("total")), "?")
        t = time.perf_counter()
        subprocess.run([str(snakemake), "-j2", "reports/top6.csv"], cwd=work, check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        wall = time.perf_counter() - t
        top = (work / "reports" / "top6.csv").read_text()
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores; snakemake -j2 reports/top6.csv, {jobs} jobs")
    print(top.rstrip())
    check(top)
    print(f"study_s={wall:.1f} jobs={jobs}")


if __name__ == "__main__":
    main()
