"""What each workflow job pays before it computes: its script's imports, its log and its config.

Every rule's job is a fresh Python process running ``workflow/scripts/<rule>.py``. This
runs, in a fresh process after Snakemake's own preamble imports, each script's top-level
statements up to its first computation: the imports, ``psr.joblog.start`` and the
conversion of its params (``psr.config.*_from_dict``, ``rig_from_config``) on the params
the workflow's helpers (workflow/rules/common.smk) give it for config.yaml. It measures
their CPU (``time.process_time``, best of ``--repeat``) and names the heavy libraries they
load. With ``--old DIR`` the same runs alternate with the scripts and psr of another
checkout (e.g. /work/main: PYTHONPATH and scripts from DIR), and the total over the
default target's jobs (``snakemake -n --forceall``, counted once) is printed for both.

    python benchmarks/bench_job_start.py [--old /work/main] [--repeat 5] [--markdown]

Not measured: the interpreter's own start and Snakemake's preamble (the same for old and
new), anything a script imports after its first computation.
"""

from __future__ import annotations

import argparse
import ast
import json
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
HEAVY = ("casadi", "jsonschema", "matplotlib", "pandas", "scipy", "shapely", "yaml", "plotly", "mujoco", "PIL")
#: A statement that converts the job's params: the end of its start.
CONVERSION = re.compile(r"_from_dict\(|rig_from_config\(")

PROBE = r"""
import json, sys, time, types
import snakemake.script, snakemake.logging, snakemake.iocontainers  # the preamble's: not psr's

class Box(types.SimpleNamespace):
    def __getattr__(self, name):  # params and inputs a start does not read
        return {}

source, params, rule, log = sys.argv[1], json.loads(sys.argv[2]), sys.argv[3], sys.argv[4]
snakemake = types.SimpleNamespace(params=Box(**params), input=Box(top6=[]), output=Box(), log=[log], rule=rule,
                                  wildcards=Box(l="0.975", name="validation"))
t = time.process_time()
exec(compile(source, "start", "exec"), {"snakemake": snakemake})
cpu = time.process_time() - t
loaded = sorted({m.split(".")[0] for m in sys.modules} & set(sys.argv[5].split(",")))
print(f"{cpu:.4f} {','.join(loaded) or '-'}")
"""


def script_start(path: Path) -> str:
    """The script's top-level statements up to its first conversion of params (or, without
    one, its imports and its log's start), as source."""
    body = ast.parse(path.read_text()).body
    segments = [ast.get_source_segment(path.read_text(), node) for node in body]
    last = max((i for i, text in enumerate(segments) if CONVERSION.search(text)), default=None)
    if last is None:
        return "\n".join(t for t, node in zip(segments, body)
                         if isinstance(node, (ast.Import, ast.ImportFrom)) or "joblog.start(" in t)
    first = min(i for i, text in enumerate(segments) if CONVERSION.search(text))
    # statements before the first conversion (its imports, the log, the wildcards), and
    # the conversions directly after it
    end = first
    while end + 1 < len(segments) and CONVERSION.search(segments[end + 1]):
        end += 1
    return "\n".join(segments[:end + 1])


def rule_params(config: dict) -> dict[str, dict]:
    """Each rule's params as the workflow computes them for ``config`` (the helper calls of
    its params: block, e.g. ``rig=rig_settings()``; other params are left out)."""
    text = (ROOT / "workflow" / "rules" / "common.smk").read_text()
    text = re.sub(r"^wildcard_constraints:\n(    .*\n)+", "", text, flags=re.MULTILINE)  # Snakemake's, not Python
    scope = {"config": config, "expand": None}
    exec(compile(text, "common.smk", "exec"), scope)  # noqa: S102 - the workflow's own helpers
    out = {}
    for smk in sorted((ROOT / "workflow" / "rules").glob("*.smk")):
        for block in re.split(r"^rule ", smk.read_text(), flags=re.MULTILINE)[1:]:
            name = block.split(":", 1)[0].strip()
            params = re.search(r"^    params:\n((?:        .*\n)+)", block, flags=re.MULTILINE)
            calls = re.findall(r"^        (\w+)=(\w+)\(\),", params.group(1), flags=re.MULTILINE) if params else []
            out[name] = {key: scope[helper]() for key, helper in calls}
    return out


def probe(root: Path, rule: str, params: dict, log: Path) -> tuple[float, str]:
    source = script_start(root / "workflow" / "scripts" / f"{rule}.py")
    out = subprocess.run([sys.executable, "-c", PROBE, source, json.dumps(params), rule, str(log), ",".join(HEAVY)],
                         check=True, capture_output=True, text=True, cwd=root,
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
    import psr.config  # the config as the Snakefile validates it, and each rule's params of it

    params = rule_params(psr.config.load(ROOT / "config.yaml", check_sources=False))
    log = Path(tempfile.mkdtemp()) / "job.log"
    roots = {"new": ROOT} | ({"old": args.old.resolve()} if args.old else {})
    rows, totals = [], {k: 0.0 for k in roots}
    for rule, jobs in sorted(counts.items(), key=lambda kv: -kv[1]):
        best, loaded = {k: float("inf") for k in roots}, {}
        for _ in range(args.repeat):
            for name, root in roots.items():  # alternate: the machine's load hits both alike
                cpu, mods = probe(root, rule, params.get(rule, {}), log)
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
