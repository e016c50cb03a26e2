"""The summary at the end of a workflow run (psr/summary.py, the Snakefile's onsuccess)."""

from pathlib import Path

from psr import summary

ROOT = Path(__file__).resolve().parents[1]

TOP6 = """table,rank,area_deg2,l,d,gamma_deg,paper_area_deg2,paper_l,paper_d,paper_gamma_deg
II,1,4318.007191,0.825,1.325,,4551.9,0.825,1.325,
II,2,4317.959269,0.85,1.3,,4547.1,0.85,1.3,
III,1,2786.452783,0.975,1.1,32,2816.5,0.975,1.15,30
"""


def _reports(tmp_path, safety=("safe: 11 of 11 checks pass",)):
    (tmp_path / "top6.csv").write_text(TOP6)
    motion = tmp_path / "motion"
    motion.mkdir()
    for k, verdict in enumerate(safety):
        name = f"p{k}"
        (motion / f"{name}.safety.txt").write_text(f"PASS  file             sha256\n{verdict}\nreplay: max error 0.01 deg\n")
        (motion / f"{name}.steps.csv").write_text("")
        (motion / f"{name}.gcode").write_text("")
    return dict(top6=tmp_path / "top6.csv", motion_dir=motion, report=tmp_path / "report.html")


def test_rank_one_of_each_table_against_the_paper(tmp_path):
    out = summary.text(**_reports(tmp_path))
    assert ("Table II rank 1: l = 0.825, d = 1.325, 4318.0 deg^2; paper l = 0.825, d = 1.325, 4551.9 deg^2 "
            "(-5.1 %, the same design)") in out
    assert ("Table III rank 1: l = 0.975, d = 1.1, gamma = 32 deg, 2786.5 deg^2; paper l = 0.975, d = 1.15, "
            "gamma = 30 deg, 2816.5 deg^2 (-1.1 %)") in out
    assert "rank 2" not in out


def test_both_area_rules_are_named(tmp_path):
    """A top6.csv with the boundary area's columns says which rule ranked and gives the
    whole cells' area beside it."""
    paths = _reports(tmp_path)
    paths["top6"].write_text(
        "table,rank,area_deg2,l,d,gamma_deg,paper_area_deg2,paper_l,paper_d,paper_gamma_deg,area_rule,"
        "cells_area_deg2,boundary_area_deg2\n"
        "III,1,2864.678245,0.975,1.1,32,2816.5,0.975,1.15,30,boundary,2786.452783,2864.678245\n")
    out = summary.text(**paths)
    assert ("Table III rank 1: l = 0.975, d = 1.1, gamma = 32 deg, 2864.7 deg^2 (boundary area; 2786.5 by whole "
            "cells); paper l = 0.975, d = 1.15, gamma = 30 deg, 2816.5 deg^2 (+1.7 %)") in out


def test_motion_files_and_their_safety(tmp_path):
    paths = _reports(tmp_path, safety=("safe: 11 of 11 checks pass", "UNSAFE: 10 of 11 checks pass"))
    out = summary.text(**paths)
    assert "- p0: p0.gcode, p0.steps.csv — safe: 11 of 11 checks pass" in out
    assert "- p1: p1.gcode, p1.steps.csv — UNSAFE: 10 of 11 checks pass" in out
    assert "Report: not built yet" in out
    paths["report"].write_text("<html/>")
    assert f"Report: {paths['report']}" in summary.text(**paths)


def test_no_motion_files(tmp_path):
    paths = _reports(tmp_path)
    paths["motion_dir"] = tmp_path / "none"
    assert "Motion files: none" in summary.text(**paths)


def test_write(tmp_path):
    paths = _reports(tmp_path)
    body = summary.write(tmp_path / "summary.md", **paths)
    assert (tmp_path / "summary.md").read_text() == body and body.startswith("# psr study summary")


def test_in_run():
    """The run's outputs (the Snakefile lists its DAG's) decide; with none listed, the file."""
    assert summary.in_run(["reports/top6.csv", "reports/study.csv"])
    assert not summary.in_run(["reports/other.csv"])
    assert not summary.in_run([])


def test_in_run_without_a_list_of_outputs_asks_the_file(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv(summary.AFTER_REPORT, raising=False)
    assert not summary.in_run(None)
    (tmp_path / "reports").mkdir()
    (tmp_path / "reports" / "top6.csv").write_text(TOP6)
    assert summary.in_run(None)


def test_the_workflow_profile_applies_by_itself():
    """Snakemake looks for profiles/default next to the (root) Snakefile: the link there
    is the workflow's profile."""
    link = ROOT / "profiles" / "default"
    assert link.is_symlink() and link.resolve() == (ROOT / "workflow" / "profiles" / "default").resolve()
    text = (link / "config.yaml").read_text()
    assert "printshellcmds" not in text.replace("# No printshellcmds", "")


def test_a_report_older_than_an_output_is_stale(tmp_path):
    """The summary once called any report.html current: after a config change reran the
    ranking, it still named the earlier run's report."""
    import os

    paths = _reports(tmp_path)
    paths["report"].write_text("<html/>")
    t = paths["report"].stat().st_mtime
    os.utime(paths["top6"], (t - 10, t - 10))
    for p in paths["motion_dir"].iterdir():
        os.utime(p, (t - 10, t - 10))
    assert "(built from the outputs in" in summary.text(**paths)
    os.utime(paths["top6"], (t + 10, t + 10))  # the ranking ran again after the report
    out = summary.text(**paths)
    assert f"Report: {paths['report']} is STALE: {paths['top6']} changed after it was built" in out
    assert "built from the outputs" not in out


def test_make_report_prints_the_summary_last():
    """make report: the workflow's summary waits (PSR_SUMMARY_AFTER_REPORT), the report
    is built, and psr.summary's line is the recipe's last."""
    recipe = (ROOT / "Makefile").read_text().split("\nreport:", 1)[1].split("\n\n", 1)[0]
    commands = [line.strip().lstrip("@") for line in recipe.splitlines()[1:] if line.startswith("\t")]
    assert commands[0].startswith(f"{summary.AFTER_REPORT}=1 ") and commands[0].endswith("snakemake")
    assert any("snakemake --report reports/report.html" in c for c in commands)
    assert commands[-1] == "$(BIN)/python -m psr.summary"


def test_in_run_waits_under_make_report(monkeypatch):
    monkeypatch.setenv(summary.AFTER_REPORT, "1")
    assert not summary.in_run(["reports/top6.csv"])


def test_module_refuses_a_missing_study_in_one_line(tmp_path):
    import subprocess
    import sys

    run = subprocess.run([sys.executable, "-m", "psr.summary", str(tmp_path)], capture_output=True, text=True,
                         cwd=ROOT)
    assert run.returncode == 1 and run.stdout == ""
    assert run.stderr.strip().splitlines() == [f"psr.summary: {tmp_path / 'top6.csv'}: not there: the study has "
                                               "not run (make report)"]


def test_a_small_study_prints_little_and_ends_with_its_answer(tmp_path):
    """Through the workflow profile, a 4-job study prints its jobs' progress and the
    summary (once ~100 lines); a config change that reranks makes a report built before
    it stale, and the summary says so."""
    import os
    import shutil
    import subprocess
    import sys

    import yaml
    from conftest import TINY, copy_workflow

    work = copy_workflow(tmp_path)
    (work / "profiles").mkdir()
    (work / "profiles" / "default").symlink_to(ROOT / "workflow" / "profiles" / "default")
    (work / "tiny.yaml").write_text(yaml.safe_dump(TINY))
    (work / "top3.yaml").write_text(yaml.safe_dump(dict(TINY, ranking={"top": 3})))
    snakemake = str(Path(sys.executable).with_name("snakemake"))
    env = {k: v for k, v in os.environ.items() if k != summary.AFTER_REPORT}
    env["PYTHONUNBUFFERED"] = "1"

    def run(*args):
        # one stream, unbuffered: the lines in the order a terminal shows them
        out = subprocess.run([snakemake, "reports/top6.csv", *args], cwd=work, env=env, text=True,
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
        assert out.returncode == 0, out.stdout[-3000:]
        return out.stdout.splitlines()

    lines = run("--configfile", "tiny.yaml")
    assert len(lines) <= 50, "\n".join(lines)
    assert not any(line.strip().startswith(("input:", "output:", "reason:", "host:")) for line in lines)
    assert sum("steps (" in line and "done" in line for line in lines) == 4
    report = [n for n, line in enumerate(lines) if line.startswith("Report: ")]
    assert report and lines[report[-1]].startswith("Report: not built yet")
    assert len(lines) - report[-1] <= 3  # then only Snakemake's log path and elapsed time
    (work / "reports" / "report.html").write_text("<html/>")  # a report of this run
    assert "(built from the outputs in reports/ as they are now)" in subprocess.run(
        [sys.executable, "-m", "psr.summary"], cwd=work, capture_output=True, text=True, check=True,
        env=dict(env, PYTHONPATH=str(ROOT))).stdout
    lines = run("--configfile", "top3.yaml")  # reranks: top6.csv is newer than the report
    assert any(line.startswith("Report: reports/report.html is STALE: reports/") for line in lines), "\n".join(lines)
    shutil.rmtree(work / ".snakemake", ignore_errors=True)


def _results_tables():
    import importlib.util

    spec = importlib.util.spec_from_file_location("results_tables", ROOT / "tools" / "results_tables.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_results_tables_come_from_the_run(tmp_path, capsys):
    """docs/results.md's tables are generated; --check fails on a figure typed by hand."""
    rt = _results_tables()
    (tmp_path / "top6.csv").write_text(
        "table,rank,area_deg2,l,d,gamma_deg,paper_area_deg2,paper_l,paper_d,paper_gamma_deg,area_rule,"
        "cells_area_deg2,boundary_area_deg2\n"
        "II,1,4320.057483,0.8,1.35,,4551.9,0.825,1.325,,boundary,4315.729966,4320.057483\n")
    (tmp_path / "conv.csv").write_text(
        "table,l,d,gamma_deg,heights,area_deg2,extrapolated_area_deg2,error_deg2\n"
        "II,0.8,1.35,,200,4320.057483,4320.122171,0.005488505852\n"
        "II,0.825,1.325,,200,4319.154301,4319.202992,0.01562929874\n")
    table = rt.tables(tmp_path / "top6.csv", tmp_path / "conv.csv")
    assert "| 1 | 0.8, 1.35 | 4320.1 | 4315.7 | 4320.12 +/- 0.01 | 0.825, 1.325 | 4551.9 | 4319.20 +/- 0.02 |" in table
    doc = tmp_path / "results.md"
    doc.write_text(f"text\n{rt.BEGIN}\n{table}{rt.END}\nmore\n")
    args = ["--top6", str(tmp_path / "top6.csv"), "--convergence", str(tmp_path / "conv.csv"), "--doc", str(doc)]
    assert rt.main([*args, "--check"]) == 0
    doc.write_text(doc.read_text().replace("4320.12 +/- 0.01", "4320.13 +/- 0.01"))
    assert rt.main([*args, "--check"]) == 1
    assert "table line 3 differs" in capsys.readouterr().err
    assert rt.main([*args, "--write"]) == 0 and rt.main([*args, "--check"]) == 0
    assert doc.read_text().startswith("text\n") and doc.read_text().endswith(f"{rt.END}\nmore\n")


def test_docs_results_match_this_checkouts_study():
    """After a study in this checkout (make report), docs/results.md must match it."""
    import pytest

    if not all((ROOT / "reports" / f).is_file() for f in ("top6.csv", "convergence.csv", "study.csv")):
        pytest.skip("no study in this checkout (make report)")
    if len((ROOT / "reports" / "study.csv").read_text().splitlines()) != 1 + 1681:
        pytest.skip("reports/ holds another config's study, not the default's 1,681 designs")
    rt = _results_tables()
    assert rt.in_doc(ROOT / "docs" / "results.md") == rt.tables(ROOT / "reports" / "top6.csv",
                                                                 ROOT / "reports" / "convergence.csv")


def test_text_from_disk_is_shown_on_one_line(tmp_path):
    """A safety report's verdict line or a motion file's name holding control characters
    or line separators stays on its own line of the summary (psr.quoting.one_line)."""
    motion = tmp_path / "motion"
    motion.mkdir()
    (motion / "p0.safety.txt").write_text("safe: 12 of 12 checks pass\x1b[2J\u2028# injected\n")
    (motion / "p0.\u2028.gcode").write_text("")
    lines = summary.motion_lines(motion)
    assert len(lines) == 1 and "\x1b" not in lines[0] and "\u2028" not in lines[0]
    assert "\\x1b" in lines[0].lower() and "\\u2028" in lines[0].lower()
