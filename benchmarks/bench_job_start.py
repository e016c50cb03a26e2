"""What each workflow job pays before it computes: the CPU of its script's imports.

Every rule's job is a fresh Python process running ``workflow/scripts/<rule>.py``. This
runs each script's module-level imports (and, for ``sweep_designs``, its first step,
``psr.config.study_from_dict`` on the workflow's config) in a fresh process, measures
their CPU (``time.process_time``, best of ``--repeat``) and names the heavy libraries
they load. With ``--old DIR`` the same runs alternate with the code in DIR (another
checkout, put first on PYTHONPATH), and the total over the default target's jobs
(``snakemake -n --forceall``, counted once) is printed for both.

    python benchmarks/bench_job_start.py [--old /work/main] [--repeat 5] [--markdown]

Not measured here: the interpreter's own start and Snakemake's script preamble (the same
for old and new), and anything a script imports after its first computation.
"""

from __future__ import annotations

import argparse
import ast
import json
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
HEAVY = ("casadi", "jsonschema", "matplotlib", "pandas", "scipy", "shapely", "yaml", "plotly", "mujoco")

PROBE = r"""
import sys, time, json
import snakemake.script, snakemake.logging, snakemake.iocontainers  # the preamble's: not psr's
study = json.loads(sys.argv[2])
t = time.process_time()
exec(compile(sys.argv[1], "imports", "exec"))
if study is not None:
    import psr.config
    psr.config.study_from_dict(study, "the workflow's config")
cpu = time.process_time() - t
loaded = sorted({m.split(".")[0] for m in sys.modules} & set(sys.argv[3].split(",")))
print(f"{cpu:.4f} {','.join(loaded) or '-'}")
"""


def script_imports(path: Path) -> str:
    """The script's module-level import statements, as source."""
    tree = ast.parse(path.read_text())
    return "\n".join(ast.unparse(node) for node in tree.body if isinstance(node, (ast.Import, ast.ImportFrom)))


def probe(root: Path, rule: str, study: dict | None) -> tuple[float, str]:
    imports = script_imports(ROOT / "workflow" / "scripts" / f"{rule}.py")
    out = subprocess.run([sys.executable, "-c", PROBE, imports, json.dumps(study), ",".join(HEAVY)], check=True,
                         capture_output=True, text=True, cwd=root,
                         env={"PYTHONPATH": str(root), "PATH": "/usr/bin:/bin", "HOME": str(Path.home())}).stdout.split()
    return float(out[0]), out[1]


def job_counts() -> dict[str, int]:
    """Jobs per rule of the default target, from Snakemake's dry run."""
    snakemake = Path(sys.executable).with_name("snakemake")
    out = subprocess.run([str(snakemake), "-n", "--forceall", "--quiet", "rules"], cwd=ROOT, capture_output=True,
                         text=True, check=True).stdout
    counts = {}
    for line in out.splitlines():
        m = re.fullmatch(r"\s*(\w+)\s+(\d+)\s*", line)
        if m and m.group(1) not in ("all", "total"):
            counts.setdefault(m.group(1), int(m.group(2)))
    return counts


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--old", type=Path, help="another checkout to measure alternately (e.g. /work/main)")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--markdown", action="store_true")
    args = ap.parse_args()
    counts = job_counts()
    sys.path.insert(0, str(ROOT))
    import psr.config  # the sweep job's params, as the Snakefile hands them over: the validated config's sections

    cfg = psr.config.load(ROOT / "config.yaml", check_sources=False)
    study = {k: cfg[k] for k in ("slider_grid", "constraints", "ball_joint", "area", "scoring_polygon", "study_forces")}
    study["designs"] = {"platform_edge": cfg["designs"]["platform_edge"]}
    roots = {"new": ROOT} | ({"old": args.old.resolve()} if args.old else {})
    rows, totals = [], {k: 0.0 for k in roots}
    for rule, jobs in sorted(counts.items(), key=lambda kv: -kv[1]):
        best, loaded = {k: float("inf") for k in roots}, {}
        for _ in range(args.repeat):
            for name, root in roots.items():  # alternate: the machine's load hits both alike
                cpu, mods = probe(root, rule, study if rule == "sweep_designs" else None)
                best[name], loaded[name] = min(best[name], cpu), mods
        for name in roots:
            totals[name] += jobs * best[name]
        rows.append((rule, jobs, best, loaded))
    names = list(roots)
    if args.markdown:
        print("| rule | jobs | " + " | ".join(f"start CPU s {n} | loads {n}" for n in names) + " |")
        print("| --- | --- | " + " | ".join("--- | ---" for _ in names) + " |")
        for rule, jobs, best, loaded in rows:
            print(f"| {rule} | {jobs} | " + " | ".join(f"{best[n]:.3f} | {loaded[n]}" for n in names) + " |")
    else:
        for rule, jobs, best, loaded in rows:
            print(f"{rule:26s} jobs={jobs:2d} " + " ".join(f"{n}_s={best[n]:.3f} {n}_loads={loaded[n]}" for n in names))
    print(f"jobs={sum(counts.values())} " + " ".join(f"total_{n}_s={totals[n]:.2f}" for n in names))


if __name__ == "__main__":
    main()
