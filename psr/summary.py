"""The answer at the end of a workflow run: each table's rank 1 against the paper's, the
motion files written and their safety status, where the report is and whether it is
built from the outputs there now. The Snakefile's ``onsuccess:`` handler prints
:func:`text` and writes it to ``reports/summary.md`` (when :func:`in_run`, given the
run's outputs: the Snakefile reads them from Snakemake); ``make report`` prints it last,
after the report is built (``python -m psr.summary``)."""

from __future__ import annotations

import csv
import io
import os
from pathlib import Path
import sys

from .files import MAX_TABLE_BYTES, atomic_write, read_regular
from .quoting import one_line


def _design(row: dict, prefix: str = "") -> str:
    l, d, gamma = (row.get(prefix + k, "") for k in ("l", "d", "gamma_deg"))
    return f"l = {float(l):g}, d = {float(d):g}" + (f", gamma = {float(gamma):g} deg" if gamma not in ("", None) else "")


def table_lines(top6) -> list[str]:
    """Rank 1 of each table in ``top6`` (a top6.csv) against the paper's, one Markdown list
    item each."""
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


def motion_lines(motion_dir) -> list[str]:
    """Each profile's motion files in ``motion_dir`` (a folder) and its safety verdict, one
    Markdown list item each; text from disk on one line (:func:`psr.quoting.one_line`)."""
    lines = []
    for report in sorted(Path(motion_dir).glob("*.safety.txt")):
        name = report.name[: -len(".safety.txt")]
        files = [p.name for p in sorted(Path(motion_dir).glob(name + ".*"))
                 if p.name.endswith((".steps.csv", ".gcode"))]
        # file names and report lines are text from disk: one line each, nothing Markdown or a
        # terminal would act on (psr.quoting)
        shown = ", ".join(one_line(f) for f in files) or "no motion file"
        lines.append(f"- {one_line(name)}: {shown} — {one_line(_status(report))}")
    return lines


#: Files beside the outputs that are not outputs of the study (the report's own page, this
#: summary, the folder's tracked README).
NOT_OUTPUTS = ("report.html", "summary.md", "README.md")


def report_status(report, outputs) -> str:
    """The report line: where the report is and whether it was built after every output
    under ``outputs`` (a folder) last changed. A report older than one of them shows an
    earlier run, whatever its name says."""
    report, outputs = Path(report), Path(outputs)
    rebuild = f"make report, or snakemake --report {report}"
    if not report.is_file():
        return f"Report: not built yet ({rebuild})"
    files = [p for p in outputs.rglob("*") if p.is_file() and p.name not in NOT_OUTPUTS and p != report]
    newer = max(files, key=lambda p: p.stat().st_mtime, default=None)
    if newer is not None and newer.stat().st_mtime > report.stat().st_mtime:
        return f"Report: {report} is STALE: {newer} changed after it was built ({rebuild})"
    return f"Report: {report} (built from the outputs in {outputs}/ as they are now)"


def text(top6="reports/top6.csv", motion_dir="reports/motion", report="reports/report.html",
         outputs=None) -> str:
    """The summary as Markdown: a few lines a person reads at the end of a run.
    ``outputs`` is the folder of outputs the report must postdate (default: top6's)."""
    top6, motion_dir, report = Path(top6), Path(motion_dir), Path(report)
    out = ["# psr study summary", "", f"Tables II and III ({top6}):", *table_lines(top6), ""]
    motion = motion_lines(motion_dir) if motion_dir.is_dir() else []
    out += [f"Motion files ({motion_dir}/):", *motion] if motion else [f"Motion files: none in {motion_dir}/"]
    out += ["", report_status(report, top6.parent if outputs is None else outputs)]
    return "\n".join(out) + "\n"


def write(path="reports/summary.md", **kwargs) -> str:
    """Write :func:`text` to ``path`` and return it."""
    body = text(**kwargs)
    atomic_write(path, body)
    return body


#: Set by ``make report``, which prints the summary itself once the report is built, last.
AFTER_REPORT = "PSR_SUMMARY_AFTER_REPORT"


def in_run(outputs, target="reports/top6.csv") -> bool:
    """Whether a workflow run ends with the summary: its jobs' ``outputs`` (every output
    path in its DAG, made or found up to date) hold ``target``; with ``outputs`` None (the
    run could not list them), whether the file is there. False under ``make report``
    (:data:`AFTER_REPORT`): its summary comes after the report."""
    if os.environ.get(AFTER_REPORT, "") not in ("", "0"):
        return False
    if outputs is None:
        return Path(target).exists()
    return any(str(f) == target for f in outputs)


def main(argv=None) -> int:
    """``python -m psr.summary [REPORTS_DIR]``: print the summary and write summary.md."""
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) > 1 or argv[:1] in (["-h"], ["--help"]):
        print("usage: python -m psr.summary [REPORTS_DIR]  (default reports)", file=sys.stderr)
        return 2
    folder = Path(argv[0] if argv else "reports")
    top6 = folder / "top6.csv"
    if not top6.is_file():
        print(f"psr.summary: {top6}: not there: the study has not run (make report)", file=sys.stderr)
        return 1
    try:
        print(write(folder / "summary.md", top6=top6, motion_dir=folder / "motion", report=folder / "report.html"),
              end="")
    except (OSError, KeyError, ValueError) as e:
        print(f"psr.summary: {top6}: cannot summarise: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
