"""The Snakemake workflow: lint, a dry run of the default study, and one small real run."""

import json
import re
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import yaml
from conftest import TINY, copy_workflow, planned_jobs, snakemake

from psr import Design
from psr import workspace as ws

ROOT = Path(__file__).resolve().parents[1]
#: The jobs of the study beyond its grid (workflow/rules/refine.smk), which read the sweep tables.
REFINE_JOBS = {"refine_designs": 1, "extrapolate_areas": 1, "perturb_polygon": 1, "plot_refinement": 1}
#: The robust designs (workflow/rules/robust.smk): the search from the sweep tables, then
#: with reports/optimum.csv the rows and maps; ranking.top, the tolerance and the rail radius.
ROBUST_JOBS = {"search_robust_designs": 1, "robust_designs": 1, "plot_robust_designs": 1}


def test_dry_run_of_the_default_study(tmp_path):
    jobs = planned_jobs(copy_workflow(tmp_path), "reports/top6.csv")
    assert jobs == {"sweep_designs": 41, "rank_designs": 1}


def test_lint_is_clean():
    run = snakemake(ROOT, "--lint", check=False)
    assert run.returncode == 0, run.stdout + run.stderr


def test_tiny_study_runs(tiny):
    top = pd.read_csv(tiny / "reports" / "top6.csv")
    assert list(top.columns) == ["table", "rank", "area_deg2", "l", "d", "gamma_deg",
                                 "paper_area_deg2", "paper_l", "paper_d", "paper_gamma_deg",
                                 "area_rule", "cells_area_deg2", "boundary_area_deg2"]
    assert set(top["area_rule"]) == {"boundary"} and (top["area_deg2"] == top["boundary_area_deg2"]).all()
    assert set(top["table"]) == {"II", "III"}
    study = pd.read_csv(tiny / "reports" / "study.csv")
    assert len(study) == 9
    for fig in ("study_area.png", "optimal_workspace.png", "interpolation_error.png", "fig3a_nominal_workspace.png"):
        assert (tiny / "reports" / "figures" / fig).stat().st_size > 1000
    assert all((tiny / "logs" / "sweep_designs" / f"l_{l}.log").exists() for l in ("0.9", "0.95", "1"))
    for name in ("validation", "boat"):
        for suffix in ("profile.csv", "steps.csv", "gcode", "safety.txt", "replay.png", "gif", "forces.png",
                       "sim.json", "sim.png"):
            assert (tiny / "reports" / "motion" / f"{name}.{suffix}").exists()
        assert (tiny / "reports" / "motion" / f"{name}.png").stat().st_size > 1000
        forces = pd.read_csv(tiny / "reports" / "motion" / f"{name}.forces.csv")
        profile = pd.read_csv(tiny / "reports" / "motion" / f"{name}.profile.csv", comment="#")
        assert len(forces) == len(profile) and forces.filter(like="margin_").min().min() > 1
    assert (tiny / "reports" / "figures" / "force_maps.png").stat().st_size > 1000
    # the design explorer: one page, plotly inlined (tests/test_explorer.py opens one in a browser)
    page = (tiny / "reports" / "explorer.html").read_text()
    assert "Plotly.newPlot" in page and "<script src=" not in page
    # The run ends with its answer (the Snakefile's onsuccess, psr/summary.py).
    summary = (tiny / "reports" / "summary.md").read_text()
    assert "Table II rank 1" in summary and "Table III rank 1" in summary
    assert "- boat: boat.gcode, boat.steps.csv — safe" in summary
    # The winner's score, computed again directly with the plain union.
    best = top[(top.table == "II") & (top["rank"] == 1)].iloc[0]
    s = ws.sweep(Design(best.l, best.d), ws.SliderGrid(n=50))
    v = s.valid(ws.Constraints())
    polygon = ws.scoring_polygon(yaml.safe_load((ROOT / "config.yaml").read_text())["scoring_polygon"])
    assert best.cells_area_deg2 == pytest.approx(ws.area(s, v, polygon, method="union"), rel=1e-9)
    assert best.area_deg2 == pytest.approx(ws.workspace_areas(s, ws.Constraints(), polygon)[1], rel=1e-9)  # %.10g


def _twin_renders() -> bool:
    """common.smk's probe: MuJoCo renders offscreen in a child process."""
    import os

    probe = "import mujoco; mujoco.Renderer(mujoco.MjModel.from_xml_string('<mujoco/>'), 8, 8)"
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    return subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True, timeout=60).returncode == 0


def test_config_change_reruns_exactly_the_affected_jobs(tiny):
    assert planned_jobs(tiny, "--configfile", "tiny.yaml") == {}
    changed = dict(TINY, ranking={"top": 3})
    (tiny / "top3.yaml").write_text(yaml.safe_dump(changed))
    assert planned_jobs(tiny, "--configfile", "top3.yaml") == {"rank_designs": 1, "plot_study": 1,
                                                               "design_explorer": 1, **ROBUST_JOBS}
    changed = dict(TINY, constraints={"eq16_threshold": 0.5})
    (tiny / "eq16.yaml").write_text(yaml.safe_dump(changed))
    # Eq. 16 bounds the rig's workspace too: the lookup table and its accuracy follow.
    # Snakemake merges a --configfile's mappings into config.yaml's: the default
    # boat_state4 profile stays beside TINY's two.
    # the twin's clips of the two boat files where MuJoCo renders offscreen (common.smk)
    clips = {"render_twin_clip": 2} if _twin_renders() else {}
    rig_jobs = {"build_lookup_table": 1, "plot_interpolation_error": 1, "make_profile": 3, "export_motion": 3,
                "animate_motion": 3, "compute_forces": 3, "simulate_motion": 3, **clips}
    assert planned_jobs(tiny, "--configfile", "eq16.yaml") == {"sweep_designs": 3, "rank_designs": 1,
                                                               "plot_study": 1, "plot_force_maps": 1,
                                                               "design_explorer": 1, **rig_jobs, **REFINE_JOBS,
                                                               **ROBUST_JOBS}
    changed = dict(TINY, area="cells")  # the sweeps hold both rules' areas, but rank by one
    (tiny / "cells.yaml").write_text(yaml.safe_dump(changed))
    assert planned_jobs(tiny, "--configfile", "cells.yaml") == {"sweep_designs": 3, "rank_designs": 1,
                                                                "plot_study": 1, "design_explorer": 1,
                                                                **REFINE_JOBS, **ROBUST_JOBS}
    changed = dict(TINY, rig={"lookup_table": {"increments": 150}})
    (tiny / "rig.yaml").write_text(yaml.safe_dump(changed))
    assert planned_jobs(tiny, "--configfile", "rig.yaml") == {**rig_jobs, "plot_study": 1}  # not the force maps
    changed = dict(TINY, rig=dict(TINY["rig"], rail_radius_m=0.5))  # the table is in units of r: not rebuilt
    (tiny / "scale.yaml").write_text(yaml.safe_dump(changed))
    jobs = planned_jobs(tiny, "--configfile", "scale.yaml")
    assert "build_lookup_table" not in jobs and jobs["make_profile"] == 3 and jobs["export_motion"] == 3
    changed = dict(TINY, profiles=dict(TINY["profiles"], boat=dict(TINY["profiles"]["boat"], seed=2)))
    (tiny / "seed.yaml").write_text(yaml.safe_dump(changed))
    assert planned_jobs(tiny, "--configfile", "seed.yaml") == {"make_profile": 1, "export_motion": 1,
                                                                "animate_motion": 1, "compute_forces": 1,
                                                                "simulate_motion": 1,
                                                                **({"render_twin_clip": 1} if clips else {})}


def test_bad_config_fails_before_any_job(tmp_path):
    work = copy_workflow(tmp_path)
    (work / "bad.yaml").write_text(yaml.safe_dump({"designs": {"arm_length": {"start": 0.5, "stop": 1.5, "step": 0.3}}}))
    run = snakemake(work, "-n", "--configfile", "bad.yaml", check=False)
    assert run.returncode != 0
    assert "designs.arm_length.step" in run.stdout + run.stderr
    (work / "bad.yaml").write_text(yaml.safe_dump({"slider_grid": {"heights": -4}}))
    run = snakemake(work, "-n", "--configfile", "bad.yaml", check=False)
    assert run.returncode != 0 and "heights" in run.stdout + run.stderr
    assert not (work / "results").exists()



def test_the_force_column_adds_its_figure(tmp_path):
    work = copy_workflow(tmp_path)
    (work / "forces.yaml").write_text(yaml.safe_dump({"study_forces": {"payload_force_stride": 4}}))
    assert "plot_study_force" not in planned_jobs(work)
    jobs = planned_jobs(work, "--configfile", "forces.yaml")
    assert jobs["plot_study_force"] == 1 and jobs["sweep_designs"] == 41


def test_tiny_study_refines(tiny):
    """The study beyond its grid in the default run: its tables, with the columns the
    issue names first, and its figures."""
    optimum = pd.read_csv(tiny / "reports" / "optimum.csv")
    assert list(optimum.columns) == ["table", "l", "d", "gamma_deg", "area_deg2", "grid_l", "grid_d",
                                     "grid_gamma_deg", "grid_area_deg2"]
    assert list(optimum["table"]) == ["II", "III"]
    assert (optimum["area_deg2"] >= optimum["grid_area_deg2"]).all()
    top = pd.read_csv(tiny / "reports" / "top6.csv")
    for _, r in optimum.iterrows():  # it started from the grid's rank 1, as ranked
        first = top[(top["table"] == r["table"]) & (top["rank"] == 1)].iloc[0]
        assert (r["grid_l"], r["grid_d"]) == (first["l"], first["d"])
        assert r["grid_area_deg2"] == pytest.approx(first["area_deg2"], rel=1e-9)
    conv = pd.read_csv(tiny / "reports" / "convergence.csv")
    assert list(conv.columns[:8]) == ["table", "l", "d", "gamma_deg", "heights", "area_deg2",
                                      "extrapolated_area_deg2", "error_deg2"]
    assert sorted(conv["heights"].unique()) == [20, 30, 40]
    # two ranks per table and the paper's twelve (some are both), three grids each
    designs = conv.drop_duplicates(["table", "l", "d", "gamma_deg"])
    assert len(conv) == 3 * len(designs) and (designs["paper_rank"].notna()).sum() == 12
    sens = pd.read_csv(tiny / "reports" / "polygon_sensitivity.csv")
    assert sorted(sens["member"].unique()) == [0, 1, 2] and sens["nominal_rank"].max() == 4
    for fig in ("optimum.png", "convergence.png", "polygon_sensitivity.png"):
        assert (tiny / "reports" / "figures" / fig).stat().st_size > 1000


def test_refinement_reruns_only_when_its_designs_or_grids_change(tiny):
    refine_rules = set(REFINE_JOBS)
    changed = dict(TINY, rig=dict(TINY["rig"], limits={"speed_mps": 1.2}))
    (tiny / "speed.yaml").write_text(yaml.safe_dump(changed))
    assert not refine_rules & set(planned_jobs(tiny, "--configfile", "speed.yaml"))
    changed = dict(TINY, refine=dict(TINY["refine"], convergence_heights=[20, 30, 50]))
    (tiny / "heights.yaml").write_text(yaml.safe_dump(changed))
    assert planned_jobs(tiny, "--configfile", "heights.yaml") == {"extrapolate_areas": 1, "plot_refinement": 1}
    changed = dict(TINY, refine=dict(TINY["refine"], polygon_members=3))
    (tiny / "members.yaml").write_text(yaml.safe_dump(changed))
    assert planned_jobs(tiny, "--configfile", "members.yaml") == {"perturb_polygon": 1, "plot_refinement": 1}
    # the number of slider heights of the study sets its sweeps (and so the designs), not
    # the convergence study's grids: the convergence rule reruns for the new sweep tables
    changed = dict(TINY, slider_grid={"heights": 40})
    (tiny / "grid.yaml").write_text(yaml.safe_dump(changed))
    jobs = planned_jobs(tiny, "--configfile", "grid.yaml")
    assert jobs["sweep_designs"] == 3 and refine_rules <= set(jobs)


def test_tiny_study_makes_robust_designs(tiny):
    """The robust designs in the default run: reports/robust.csv with the issue's columns,
    per table one robust and one nominal optimum (reports/optimum.csv's) and the grid's
    ranking.top designs, and the figure."""
    robust = pd.read_csv(tiny / "reports" / "robust.csv")
    assert list(robust.columns) == ["table", "kind", "l", "d", "gamma_deg", "area_deg2", "robust_area_deg2",
                                    "worst_l", "worst_d", "worst_gamma_deg", "eq14_margin_mm"]
    optimum = pd.read_csv(tiny / "reports" / "optimum.csv")
    for table in ("II", "III"):
        t = robust[robust["table"] == table]
        assert list(t["kind"]) == ["robust_optimum", "nominal_optimum"] + ["grid"] * 6  # ranking.top: 6
        nominal, best = t[t["kind"] == "nominal_optimum"].iloc[0], t[t["kind"] == "robust_optimum"].iloc[0]
        o = optimum[optimum["table"] == table].iloc[0]
        assert (nominal["l"], nominal["d"]) == pytest.approx((o["l"], o["d"]), rel=1e-9)
        assert nominal["area_deg2"] == pytest.approx(o["area_deg2"], rel=1e-9)  # no clearance: the same score
        assert best["robust_area_deg2"] >= t[t["kind"] == "grid"]["robust_area_deg2"].max()
    assert (tiny / "reports" / "figures" / "robust.png").stat().st_size > 1000
    logs = tiny / "logs"
    for rule in ("search_robust_designs", "robust_designs"):
        assert (logs / f"{rule}.log").exists() and (logs / "benchmarks" / f"{rule}.tsv").exists()


def test_tolerance_change_reruns_only_the_robust_designs(tiny):
    for name, tolerance in (("box", {"arm_length_mm": 2.0}), ("clearance", {"eq14_clearance_mm": 1.0}),
                            ("search", {"max_evaluations": 5})):
        (tiny / f"{name}.yaml").write_text(yaml.safe_dump(dict(TINY, tolerance={**TINY["tolerance"], **tolerance})))
        assert planned_jobs(tiny, "--configfile", f"{name}.yaml") == ROBUST_JOBS
    # the optimiser's settings reach it through reports/optimum.csv
    (tiny / "starts.yaml").write_text(yaml.safe_dump(dict(TINY, refine=dict(TINY["refine"], starts=1))))
    # (the search does not read it: it is not rerun)
    assert planned_jobs(tiny, "--configfile", "starts.yaml") == {"refine_designs": 1, "plot_refinement": 1,
                                                                  "robust_designs": 1, "plot_robust_designs": 1}


@pytest.mark.parametrize("rig, refused", [
    ({"rail_travel_m": [0.0, 3.0], "rail_travel_r": [0.0, 7.5]}, True),
    ({"home_height_r": 0.25, "home_height_m": 0.10}, True),
    ({"rail_travel_m": [0.0, 2.8], "home_height_m": 0.12}, False),  # replaces config.yaml's units of r
])
def test_the_cli_and_the_workflow_refuse_the_same_configs(tmp_path, rig, refused, capsys):
    """One rule for a length in both units within one file: refused by the CLI and by
    the workflow alike (the workflow dropped whichever key came first)."""
    import argparse

    from psr import cli

    work = copy_workflow(tmp_path)
    (work / "units.yaml").write_text(yaml.safe_dump({"rig": rig}))
    run = snakemake(work, "results/lookup_table.npz", "-n", "--configfile", "units.yaml", check=False)
    status = cli.main(["inverse", "--roll", "0", "--pitch", "0", "--config", str(work / "units.yaml"),
                       "--table", str(tmp_path / "t.npz")]) if refused else None
    if refused:
        assert run.returncode != 0 and "not both" in run.stdout + run.stderr
        assert status == 1 and "not both" in capsys.readouterr().err
        assert not (tmp_path / "t.npz").exists()
    else:
        assert run.returncode == 0, run.stdout + run.stderr
        cli.rigs.load_rig(argparse.Namespace(config=str(work / "units.yaml"), top6="reports/top6.csv"))


SMALL_TABLE = {"rig": {"lookup_table": {"increments": 200}}}


def test_the_cli_leaves_the_workflow_table_alone(tmp_path, monkeypatch, capsys):
    """Issue 23: psr inverse --config other.yaml (another arm length) rebuilt the
    workflow's results/lookup_table.npz for its design; the next snakemake run failed in
    make_profile. Now the command keeps that design's table in the cache directory, reads
    the workflow's where it fits, and never writes it."""
    from psr import cli, lookup

    work = tmp_path / "work"
    work.mkdir()
    copy_workflow(work)
    (work / "small.yaml").write_text(yaml.safe_dump(SMALL_TABLE))
    (work / "other.yaml").write_text(yaml.safe_dump({"rig": {**SMALL_TABLE["rig"], "arm_length_r": 1.0}}))
    snakemake(work, "results/lookup_table.npz", "-j2", "--configfile", "small.yaml")
    table = work / "results" / "lookup_table.npz"
    before = (table.read_bytes(), table.stat().st_mtime_ns)
    cache = tmp_path / "cache"
    monkeypatch.setenv("PSR_CACHE_DIR", str(cache))
    monkeypatch.chdir(work)
    argv = ["inverse", "--roll", "5", "--pitch", "3", "--json"]
    assert cli.main([*argv, "--config", "other.yaml"]) == 0
    other = json.loads(capsys.readouterr().out)
    assert len(list((cache / "lookup").glob("*.npz"))) == 1  # the other design's own table
    # the workflow's design: its table is read, no second table built
    assert cli.main([*argv, "--config", "small.yaml"]) == 0
    mine = json.loads(capsys.readouterr().out)
    assert len(list((cache / "lookup").glob("*.npz"))) == 1
    assert other.keys() == mine.keys()
    # the other design again: its cached table, not rebuilt
    cached = next((cache / "lookup").glob("*.npz"))
    assert lookup.load(cached).meta["l_r"] == 1.0 and lookup.load(table).meta["l_r"] == 0.975
    stamp = cached.stat().st_mtime_ns
    assert cli.main([*argv, "--config", "other.yaml"]) == 0 and cached.stat().st_mtime_ns == stamp
    assert (table.read_bytes(), table.stat().st_mtime_ns) == before
    assert planned_jobs(work, "results/lookup_table.npz", "--configfile", "small.yaml") == {}
    snakemake(work, "-n", "--configfile", "small.yaml")  # green


def test_a_stale_table_fails_its_job_saying_how_to_rebuild(tmp_path, monkeypatch):
    """A table of another design in the workflow's place (an older psr's CLI wrote one
    there): the job fails with one line, in its log file as on the terminal, that says
    how to rebuild the table; following it makes the job."""
    from psr import lookup
    from psr.config import rig_from_config

    work = tmp_path / "work"
    work.mkdir()
    copy_workflow(work)
    short = {"generator": "boat", "sea_state": 3, "duration_s": 5, "n": 16, "domain_m": 100}
    (work / "small.yaml").write_text(yaml.safe_dump({**SMALL_TABLE, "profiles": {"short": short}}))
    other = rig_from_config({"rig": {**SMALL_TABLE["rig"], "arm_length_r": 1.0}})
    table = work / "results" / "lookup_table.npz"
    table.parent.mkdir()
    lookup.build(other).save(table)
    target = "reports/motion/short.profile.csv"
    run = snakemake(work, target, "-j1", "--configfile", "small.yaml", check=False)
    log = (work / "logs" / "make_profile" / "short.log").read_text()
    hint = "rebuild it with 'snakemake -j2 --forcerun build_lookup_table'"
    assert run.returncode != 0 and hint in log and "made for another design" in log
    assert hint in run.stderr and "Traceback (most recent call last)" not in run.stdout + run.stderr
    assert not (work / target).exists()
    snakemake(work, target, "-j2", "--configfile", "small.yaml", "--forcerun", "build_lookup_table")
    assert (work / target).exists()


@pytest.mark.parametrize("error, traceback", [
    ("ValueError('profile.csv: line 3: roll_deg is not a number')", False),   # a psr error: one line
    ("KeyError('speed_mps')", True),                                          # unexpected: and its traceback
])
def test_a_failing_script_writes_its_error_to_its_log(tmp_path, error, traceback):
    """The scripts' common entry (psr.joblog.start): the error that ends a job is in the
    rule's log file (it stayed empty; the traceback went to the terminal only)."""
    log = tmp_path / "logs" / "rule.log"
    script = (f"import types, logging, psr.joblog\n"
              f"psr.joblog.start([{str(log)!r}], 'make_profile')\n"
              f"logging.info('started')\n"
              f"raise {error}\n")
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=tmp_path)
    text = log.read_text()
    assert run.returncode == 1 and "started" in text
    line = run.stderr.strip().splitlines()
    assert len(line) == 1 and line[0].startswith("psr: make_profile: ")
    if traceback:
        assert "internal error: KeyError: 'speed_mps'" in text and "Traceback (most recent call last)" in text
        assert 'line 4, in <module>' in text and f"traceback in {log}" in line[0]
    else:
        assert "psr: make_profile: profile.csv: line 3: roll_deg is not a number" in text
        assert "Traceback" not in text + run.stderr


def test_every_rule_that_runs_a_job_writes_its_benchmark():
    """Each job's wall and CPU time lands in logs/benchmarks/<rule>/ (benchmarks/bench_main.py
    sums them by rule): every rule with a script has a benchmark: file under its own name."""
    root = Path(__file__).resolve().parents[1]
    text = "\n".join(p.read_text() for p in [root / "Snakefile", *sorted((root / "workflow/rules").glob("*.smk"))])
    rules = re.findall(r"^rule (\w+):\n(.*?)(?=^rule |\Z)", text, re.S | re.M)
    assert len(rules) >= 18
    for name, body in rules:
        if "script:" in body or "shell:" in body:
            m = re.search(r'benchmark:\n\s+"([^"]+)"', body)
            assert m, f"rule {name} has no benchmark: file"
            assert m.group(1).startswith((f"logs/benchmarks/{name}/", f"logs/benchmarks/{name}.tsv")), (name, m.group(1))
