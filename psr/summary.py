"""The answer at the end of a workflow run: each table's rank 1 against the paper's, the
motion files written and their safety status, where the report is. The Snakefile's
``onsuccess:`` handler prints :func:`text` and writes it to ``reports/summary.md``."""

from __future__ import annotations

import csv
import io
from pathlib import Path

from .files import MAX_TABLE_BYTES, atomic_write, read_regular


def _design(row: dict, prefix: str = "") -> str:
    l, d, gamma = (row.get(prefix + k, "") for k in ("l", "d", "gamma_deg"))
    return f"l = {float(l):g}, d = {float(d):g}" + (f", gamma = {float(gamma):g} deg" if gamma not in ("", None) else "")


def _tables(top6: Path) -> list[str]:
    text = read_regular(top6, MAX_TABLE_BYTES, "top6 table").decode("utf-8-sig")
    rows = [r for r in csv.DictReader(io.StringIO(text, newline="")) if r.get("rank") == "1"]
    lines = []
    for row in rows:
        ours, paper = float(row["area_deg2"]), float(row["paper_area_deg2"])
        same = _design(row) == _design(row, "paper_")
        rule = row.get("area_rule")  # None in a top6.csv from before the boundary area
        if rule == "boundary" and row.get("cells_area_deg2"):
            rule = f" (boundary area; {float(row['cells_area_deg2']):.1f} by whole cells)"
        else:
            rule = f" ({rule} area)" if rule else ""
        lines.append(f"- Table {row['table']} rank 1: {_design(row)}, {ours:.1f} deg^2{rule}; "
                     f"paper {_design(row, 'paper_')}, {paper:.1f} deg^2 ({100 * (ours - paper) / paper:+.1f} %"
                     f"{', the same design' if same else ''})")
    return lines


def _status(path: Path) -> str:
    """The verdict line of a safety report (``safe: ...`` / ``UNSAFE: ...``), or the
    first failing check."""
    text = read_regular(path, MAX_TABLE_BYTES, "safety report").decode("utf-8", "replace")
    lines = [line.strip() for line in text.splitlines() if line.strip()]
    verdict = next((line for line in lines if line.lower().startswith(("safe", "unsafe"))), None)
    if verdict:
        return verdict
    failed = next((line for line in lines if line.startswith("FAIL")), None)
    return failed or "no verdict in the report"


def _motion(motion_dir: Path) -> list[str]:
    lines = []
    for report in sorted(motion_dir.glob("*.safety.txt")):
        name = report.name[: -len(".safety.txt")]
        files = [p.name for p in sorted(motion_dir.glob(name + ".*"))
                 if p.name.endswith((".steps.csv", ".gcode"))]
        lines.append(f"- {name}: {', '.join(files) or 'no motion file'} — {_status(report)}")
    return lines


def text(top6="reports/top6.csv", motion_dir="reports/motion", report="reports/report.html") -> str:
    """The summary as Markdown: a few lines a person reads at the end of a run."""
    top6, motion_dir, report = Path(top6), Path(motion_dir), Path(report)
    out = ["# psr study summary", "", f"Tables II and III ({top6}):", *_tables(top6), ""]
    motion = _motion(motion_dir) if motion_dir.is_dir() else []
    out += [f"Motion files ({motion_dir}/):", *motion] if motion else [f"Motion files: none in {motion_dir}/"]
    out += ["", f"Report: {report}" if report.exists() else
            f"Report: not built yet (snakemake --report {report})"]
    return "\n".join(out) + "\n"


def write(path="reports/summary.md", **kwargs) -> str:
    """Write :func:`text` to ``path`` and return it."""
    body = text(**kwargs)
    atomic_write(path, body)
    return body


def in_run(workflow, target="reports/top6.csv") -> bool:
    """Whether the Snakemake run ``workflow`` had ``target`` in its DAG (made it, or found
    it up to date); with no DAG to ask, whether the file is there."""
    try:
        return any(str(f) == target for job in workflow.dag.jobs for f in job.output)
    except Exception:  # noqa: BLE001 - Snakemake's internals differ between versions
        return Path(target).exists()
