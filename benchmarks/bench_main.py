"""The main job as a user runs it: `make report` (the workflow's default target, its HTML
report and the summary, the Makefile's own commands: plain ``snakemake`` with the
workflow profile's ``cores: 2``) from an empty results/ and reports/, in a temporary copy
of the project, with the compiled code cached (``$PSR_CACHE_DIR``, as after a first run).

Prints the machine, the wall time of each step, then per rule, summed over its jobs, the
wall seconds (from the ``benchmark:`` file every rule writes under ``logs/benchmarks/``)
and the CPU seconds, slowest first. The CPU column is exact: each job logs its own CPU
and its workers' at its end (``psr.joblog``: ``rule=... cpu_s=...``); Snakemake's own
``cpu_time`` samples a job every second for 30 s, then every 30 s, and misses a long
job's end (printed beside it as ``sampled``). Then the CPU of the whole job from the OS
(every process of it, reaped): the jobs', Snakemake's own process's (its scheduling and
its sampling of the jobs) and the rest (the report, the summary, the shells). The last
line is ``main_s=<s> study_s=<s>``: the whole job's wall time, and the wall time until
``reports/top6.csv`` existed (the study's share of the job).

    .venv/bin/python benchmarks/bench_main.py [--cores 2] [--keep DIR] [--markdown]

``--cores N`` runs ``snakemake --cores N`` (the profile's 2 by default, as ``make report``).
"""

from __future__ import annotations

import argparse
import csv
import os
import platform
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BENCHMARKS = Path("logs/benchmarks")
JOB_CPU = re.compile(r"psr\.joblog: rule=(\w+) cpu_s=([0-9.]+)")
# Snakemake's own process, run as `snakemake` would be, writing its CPU seconds (not its
# children's) to the file named by $PSR_BENCH_SELF_CPU when it exits.
SNAKEMAKE_SELF = ("import atexit, os, resource, sys\n"
                  "def own():\n"
                  "    r = resource.getrusage(resource.RUSAGE_SELF)\n"
                  "    open(os.environ['PSR_BENCH_SELF_CPU'], 'w').write(str(r.ru_utime + r.ru_stime))\n"
                  "atexit.register(own)\n"
                  "sys.argv[0] = 'snakemake'\n"
                  "from snakemake.cli import main\n"
                  "main()\n")


def machine() -> str:
    """The CPU model and core count, as lscpu reports them."""
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, check=True).stdout
        fields = dict(line.split(":", 1) for line in out.splitlines() if ":" in line)
        model = fields.get("Model name", platform.processor()).strip()
        cpus = fields.get("CPU(s)", str(os.cpu_count())).strip()
        return f"{model}, {cpus} CPUs"
    except (OSError, subprocess.CalledProcessError):
        return f"{platform.processor() or platform.machine()}, {os.cpu_count()} CPUs"


def copy_project(dest: Path) -> Path:
    """The tracked files of the project (no results, reports or logs), copied to ``dest``."""
    files = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True).stdout
    for name in files.decode().split("\0"):
        if not name:
            continue
        src = ROOT / name
        if not src.exists() or name.startswith(("results/", "reports/", "logs/")):
            continue
        target = dest / name
        target.parent.mkdir(parents=True, exist_ok=True)
        if src.is_symlink():
            target.symlink_to(os.readlink(src))
        else:
            shutil.copy2(src, target)
    return dest


def per_rule(project: Path) -> dict[str, dict[str, float]]:
    """Per rule: jobs and wall seconds summed over its benchmark files, Snakemake's sampled
    CPU seconds, and the exact CPU seconds its jobs logged (``psr.joblog``)."""
    out: dict[str, dict[str, float]] = defaultdict(lambda: {"jobs": 0, "s": 0.0, "sampled_cpu_s": 0.0, "cpu_s": 0.0})
    for path in sorted((project / BENCHMARKS).rglob("*.tsv")):
        rule = path.relative_to(project / BENCHMARKS).parts[0].removesuffix(".tsv")  # a rule without wildcards: one file
        with open(path, newline="") as f:
            for row in csv.DictReader(f, delimiter="\t"):
                out[rule]["jobs"] += 1
                out[rule]["s"] += float(row["s"])
                cpu = row.get("cpu_time", "NA")
                out[rule]["sampled_cpu_s"] += float(cpu) if cpu not in ("", "NA") else 0.0
    for path in (project / "logs").rglob("*.log"):
        for match in JOB_CPU.finditer(path.read_text(errors="replace")):
            out[match[1]]["cpu_s"] += float(match[2])
    return dict(out)


def cpu_of_children() -> float:
    """CPU seconds of every process this one has reaped (Snakemake, its jobs and theirs)."""
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return children.ru_utime + children.ru_stime


def run(step: str, cmd: list[str], cwd: Path, env: dict) -> float:
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode:
        sys.exit(f"{step} failed (exit {proc.returncode}):\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}")
    print(f"{step:<28} {wall:8.1f} s")
    return wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cores", type=int, default=2)
    parser.add_argument("--keep", type=Path, help="copy the run's reports/, results/ and logs/ here")
    parser.add_argument("--markdown", action="store_true", help="print the per-rule table as Markdown too")
    args = parser.parse_args()
    bindir = Path(sys.executable).parent
    env = dict(os.environ, PATH=f"{bindir}{os.pathsep}{os.environ.get('PATH', '')}", PSR_SUMMARY_AFTER_REPORT="1")
    print(f"machine: {machine()}; load before: {os.getloadavg()[0]:.2f}; cores: {args.cores}")
    with tempfile.TemporaryDirectory(prefix="psr-main-") as tmp:
        project = copy_project(Path(tmp))
        t0 = time.time()
        walls = {
            "snakemake (default target)": run("snakemake (default target)",
                                              [sys.executable, "-c", SNAKEMAKE_SELF, "--cores", str(args.cores)],
                                              project, {**env, "PSR_BENCH_SELF_CPU": str(Path(tmp) / "self_cpu")}),
            "snakemake --report": run("snakemake --report",
                                      [str(bindir / "snakemake"), "--report", "reports/report.html"], project, env),
            "psr.summary": run("psr.summary", [sys.executable, "-m", "psr.summary"], project, env),
        }
        main_s = sum(walls.values())
        cpu_all = cpu_of_children()
        snakemake_cpu = float((Path(tmp) / "self_cpu").read_text())
        study_s = (project / "reports/top6.csv").stat().st_mtime - t0
        rules = per_rule(project)
        if args.keep:
            for sub in ("reports", "results", "logs"):
                if (project / sub).exists():
                    shutil.copytree(project / sub, args.keep / sub, dirs_exist_ok=True)
    print(f"load after: {os.getloadavg()[0]:.2f}")
    if not rules:
        print("no benchmark files: the rules write none (logs/benchmarks/)")
    rows = sorted(rules.items(), key=lambda kv: -kv[1]["cpu_s"])
    print(f"{'rule':<28} {'jobs':>5} {'wall s':>8} {'CPU s':>8} {'sampled':>8}")
    for rule, r in rows:
        print(f"{rule:<28} {r['jobs']:>5} {r['s']:>8.1f} {r['cpu_s']:>8.1f} {r['sampled_cpu_s']:>8.1f}")
    jobs_cpu = sum(r["cpu_s"] for r in rules.values())
    print(f"{'all rules':<28} {sum(r['jobs'] for r in rules.values()):>5} "
          f"{sum(r['s'] for r in rules.values()):>8.1f} {jobs_cpu:>8.1f} "
          f"{sum(r['sampled_cpu_s'] for r in rules.values()):>8.1f}")
    others = cpu_all - jobs_cpu - snakemake_cpu
    print(f"CPU of the whole job (every process, from the OS): {cpu_all:.1f} s, "
          f"{cpu_all / main_s:.2f} of {args.cores} cores on average: the jobs {jobs_cpu:.1f}, Snakemake's "
          f"own process (the run) {snakemake_cpu:.1f}, the rest {others:.1f} (the report, the summary, "
          "the shells Snakemake starts its jobs in)")
    if args.markdown:
        print("\n| rule | jobs | wall s | CPU s |\n|---|---:|---:|---:|")
        for rule, r in rows:
            print(f"| `{rule}` | {r['jobs']:.0f} | {r['s']:.1f} | {r['cpu_s']:.1f} |")
        print(f"| Snakemake's own process | | | {snakemake_cpu:.1f} |")
        print(f"| the rest (the report, the summary, the jobs' shells) | | | {others:.1f} |")
    print(f"main_s={main_s:.1f} study_s={study_s:.1f}")


if __name__ == "__main__":
    main()
