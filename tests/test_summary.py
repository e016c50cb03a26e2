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
    class Job:
        output = ["reports/top6.csv", "reports/study.csv"]

    class Dag:
        jobs = [Job()]

    class Workflow:
        dag = Dag()

    assert summary.in_run(Workflow())
    Job.output = ["reports/other.csv"]
    assert not summary.in_run(Workflow())


def test_the_workflow_profile_applies_by_itself():
    """Snakemake looks for profiles/default next to the (root) Snakefile: the link there
    is the workflow's profile."""
    link = ROOT / "profiles" / "default"
    assert link.is_symlink() and link.resolve() == (ROOT / "workflow" / "profiles" / "default").resolve()
    text = (link / "config.yaml").read_text()
    assert "printshellcmds" not in text.replace("# No printshellcmds", "")
