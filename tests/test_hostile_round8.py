"""Hostile review of round 8's new surfaces: the MuJoCo twin (psr simulate, psr mjcf),
the new checks (yaw, surge, sway), sizing to a sea state (psr size --seeds). Each test
is a case that came out wrong on the integration branch."""

import copy
import importlib.util
import json
import os
import subprocess
import sys

import pytest
import yaml

from psr.cli import main
from psr.motionfile.header import with_hash
from psr.twin import INSTALL_HINT
from psr.twin.simulate import NO_GL

from conftest import ROOT, SMALL_RIG_CONFIG

needs_mujoco = pytest.mark.skipif(importlib.util.find_spec("mujoco") is None, reason=INSTALL_HINT)


@pytest.fixture(scope="module")
def boat(solver, tmp_path_factory):
    """tests/test_twin.py's file: a config, its lookup table, and a sea-state-4 boat
    profile of 5 s exported to steps (121 ticks with the lead-in and lead-out)."""
    d = tmp_path_factory.mktemp("round8")
    cfg, table, prof, steps = d / "config.yaml", d / "table.npz", d / "boat.csv", d / "boat.steps.csv"
    cfg.write_text(yaml.safe_dump(SMALL_RIG_CONFIG))
    solver.table.save(table)
    rig = ["--config", str(cfg), "--table", str(table)]
    assert main(["profile", "boat", "--sea-state", "4", "--spectrum", "phillips", "--fit", "scale", "--duration", "5",
                 "--n", "32", "--quiet", "--out", str(prof), *rig]) == 0
    assert main(["export", str(prof), "--quiet", "--out", str(steps), *rig]) == 0
    return {"dir": d, "cfg": cfg, "profile": prof, "steps": steps}


def _config(tmp_path, **limits) -> str:
    cfg = copy.deepcopy(SMALL_RIG_CONFIG)
    cfg["rig"]["limits"] = limits
    path = tmp_path / "config.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return str(path)


def _padded(src, dst, extra: int):
    """``src`` with ``extra`` ticks at rest at home appended to its lead-out, rehashed:
    a valid, safe file as long as wanted (docs/export.md: the hash is not a signature)."""
    lines = src.read_text().split("\n")[:-1]
    k = next(i for i, line in enumerate(lines) if line.startswith("# sha256:"))
    head, body = lines[:k], lines[k + 1:]
    hz = json.loads(next(line for line in head if line.startswith("# tick_hz:")).split(":", 1)[1])
    n = len(body) - 1
    body += [f"{t},{t / hz:.6f},0,0,0,0,0,0" for t in range(n, n + extra)]
    for i, line in enumerate(head):
        key, value = line[2:].split(":", 1)
        if key == "ticks":
            head[i] = f"# ticks: {n + extra}"
        elif key == "lead_out_ticks":
            head[i] = f"# lead_out_ticks: {json.loads(value) + extra}"
    dst.write_text(with_hash(head, "\n".join(body) + "\n", "#"))
    return dst


@needs_mujoco
def test_simulate_refuses_a_file_psr_check_refuses_on_the_configured_rig(boat, tmp_path, capsys):
    """The boat file sways 17 mm; with rig.limits.sway_m 1 mm psr check and psr replay
    refuse it (exit 1, naming limits.sway_m), but psr simulate, which reads the file
    "with psr's reader and checker" (docs/twin.md), said "safe in the twin", exit 0:
    the checker's verdict was computed and dropped."""
    tight = _config(tmp_path, sway_m=0.001)
    assert main(["check", str(boat["steps"]), "--config", tight]) == 1
    capsys.readouterr()
    assert main(["simulate", str(boat["steps"]), "--config", tight, "--json"]) == 1
    captured = capsys.readouterr()
    out = json.loads(captured.out)
    assert out["ok"] is False and "limits.sway_m" in out["failure"]
    err = captured.err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"psr simulate: {boat['steps']}: ") and "limits.sway_m" in err[0]


def _psr(*args, **env):
    return subprocess.run([sys.executable, "-m", "psr", *args], capture_output=True, text=True, cwd=ROOT,
                          timeout=120, env={**os.environ, "PYTHONPATH": str(ROOT), **env})


@needs_mujoco
def test_a_bogus_mujoco_gl_is_one_line_naming_it_not_an_internal_error(boat, tmp_path):
    """MUJOCO_GL=bogus: MuJoCo's import raises RuntimeError, which psr printed as an
    "internal error ... run with --debug" (a psr bug, to the user), not naming the fix."""
    for args in (["mjcf", "--config", str(boat["cfg"]), "--out", str(tmp_path / "rig.xml")],
                 ["simulate", str(boat["steps"]), "--config", str(boat["cfg"])]):
        run = _psr(*args, MUJOCO_GL="bogus")
        assert run.returncode == 1, run.stderr
        err = run.stderr.strip().splitlines()
        assert len(err) == 1 and "internal error" not in err[0], err
        assert "MUJOCO_GL" in err[0] and "bogus" in err[0] and "egl" in err[0] and "osmesa" in err[0]
    assert not (tmp_path / "rig.xml").exists()


@needs_mujoco
def test_no_display_for_glfw_is_one_warning_line(boat, tmp_path):
    """MUJOCO_GL=glfw without a display: GLFW's own two errors came out as two more
    'psr: warning:' lines before the documented one (docs/twin.md: "on one warning line")."""
    video = tmp_path / "boat.gif"
    env = {k: v for k, v in os.environ.items() if k != "DISPLAY"}
    run = subprocess.run([sys.executable, "-m", "psr", "simulate", str(boat["steps"]), "--config", str(boat["cfg"]),
                          "--video", str(video)], capture_output=True, text=True, cwd=ROOT, timeout=120,
                         env={**env, "PYTHONPATH": str(ROOT), "MUJOCO_GL": "glfw"})
    if video.exists():
        pytest.skip("GLFW renders here")
    assert run.returncode == 0, run.stderr
    assert run.stderr.strip().splitlines() == [f"psr simulate: warning: {NO_GL}"]


@needs_mujoco
def test_a_long_file_says_what_the_twin_will_cost_before_it_runs(boat, tmp_path, monkeypatch, capsys):
    """A 20,121-tick file (33 minutes at 10 Hz; psr reads up to 5,000,000 ticks) passes
    psr check in seconds, then psr simulate ran for about 5 minutes of CPU (16 ms a tick,
    docs/twin.md) with nothing on the screen: no estimate, no progress. It must say, before
    the run, how many ticks and about how long. (With the compiled loop, about 2.6 ms a
    tick, 20,121 ticks are under the minute that is announced: 60,121 ticks are not.)"""
    from psr.twin import simulate

    long = _padded(boat["steps"], tmp_path / "long.steps.csv", 60_000)
    seen = {}

    def stop(*args, **kwargs):
        seen["err"] = capsys.readouterr().err
        raise KeyboardInterrupt

    monkeypatch.setattr(simulate, "run_positions", stop)
    capsys.readouterr()
    assert main(["simulate", str(long), "--config", str(boat["cfg"])]) != 0
    note = seen["err"].strip().splitlines()
    assert len(note) == 1 and "60121 ticks" in note[0] and "min" in note[0], note


def test_size_seed_past_the_last_names_the_option_once(tmp_path, monkeypatch, capsys):
    """--seed 4294967295 --seeds 2: refused, but as 'psr size: psr size: seeds: ... give a
    smaller sea.seed': the prefix twice, and a config key for a command-line option."""
    monkeypatch.chdir(tmp_path)
    cfg = tmp_path / "config.yaml"
    cfg.write_text(yaml.safe_dump(SMALL_RIG_CONFIG))
    capsys.readouterr()
    assert main(["size", "--sea-state", "4", "--payload-kg", "15", "--speed-mps", "2", "--motors",
                 str(ROOT / "docs" / "motors.example.yaml"), "--config", str(cfg), "--seed", "4294967295",
                 "--seeds", "2", "--holdout-seeds", "1", "--out", "sized", "--quiet"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].count("psr size") == 1 and "--seed" in err[0], err
    assert not (tmp_path / "sized").exists()


# -- the robust design (psr/robust.py, tolerance:) --------------------------------------

ROBUST_STUDY = {"slider_grid": {"heights": 40},
                "designs": {"arm_length": {"start": 0.95, "stop": 1.0, "step": 0.025},
                            "platform_edge": {"start": 1.1, "stop": 1.15, "step": 0.025}},
                "ball_joint": {"mounting_angle_deg": {"start": 29, "stop": 31, "step": 1}}}


def test_a_mounting_angle_box_past_0_deg_is_refused_naming_the_key():
    """Mounting angles from 0 deg with tolerance.mounting_angle_deg 5: the box reaches
    gamma = -5 deg, no design (DesignError). _check_tolerance's comment keeps the angle
    within [0, 90] deg, but only l and d were checked: the config loaded, and the robust
    optimum of Table III came out NaN, its worst point at gamma -3 deg."""
    from psr import config

    cfg = {**ROBUST_STUDY, "ball_joint": {"mounting_angle_deg": {"start": 0, "stop": 2, "step": 1}},
           "tolerance": {"mounting_angle_deg": 5}}
    with pytest.raises(config.ConfigError) as err:
        config.tolerance_from_dict(cfg, "c.yaml")
    assert err.value.key == "tolerance.mounting_angle_deg"
    cfg["ball_joint"]["mounting_angle_deg"] = {"start": 86, "stop": 88, "step": 1}
    with pytest.raises(config.ConfigError) as err:
        config.tolerance_from_dict(cfg, "c.yaml")
    assert err.value.key == "tolerance.mounting_angle_deg"


@pytest.fixture(scope="module")
def robust_top():
    import pandas as pd

    from psr import config, refine, study as st

    study = config.study_from_dict(ROBUST_STUDY)
    table = pd.DataFrame([row for l in study.arm_lengths for row in st.sweep_rows(study, l)])
    return study, refine.ranked(table, study, 2)


@pytest.mark.parametrize("table", ["II", "III"])
def test_a_clearance_no_design_survives_is_refused_not_a_nan_optimum(robust_top, table):
    """tolerance.eq14_clearance_mm 40: no top design keeps a home pose with its arms 40 mm
    clear of the platform; robust_design (and run_robust: reports/robust.csv) returned a
    "robust optimum" of NaN area searched from an infeasible start, without a word."""
    from psr import robust

    study, top = robust_top
    with pytest.raises(ValueError, match="tolerance.eq14_clearance_mm") as err:
        robust.robust_design(study, robust.Tolerance(eq14_clearance_mm=40.0), top, table, starts=1, maxfev=4,
                             inner_maxfev=2)
    assert "\n" not in str(err.value) and f"Table {table}" in str(err.value)


@needs_mujoco
def test_simulate_against_a_profile_the_file_does_not_follow_fails_as_replay_does(boat, tmp_path, capsys):
    """--profile another sea's 5 s (seed 2): psr replay --profile exits 1 (2.1 deg at the
    first sample against its 0.05 deg tolerance); psr simulate printed "against its
    profile: roll-pitch error max 8.47 deg ... safe in the twin", exit 0."""
    other = tmp_path / "other.csv"
    assert main(["profile", "boat", "--sea-state", "4", "--spectrum", "phillips", "--fit", "scale", "--duration", "5",
                 "--n", "32", "--seed", "2", "--quiet", "--out", str(other), "--config", str(boat["cfg"]),
                 "--table", str(boat["dir"] / "table.npz")]) == 0
    assert main(["replay", str(boat["steps"]), "--profile", str(other), "--config", str(boat["cfg"])]) == 1
    capsys.readouterr()
    assert main(["simulate", str(boat["steps"]), "--profile", str(other), "--config", str(boat["cfg"])]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "roll-pitch error" in err[0] and "tolerance 0.05 deg" in err[0], err


@pytest.mark.parametrize("section, value, shown", [
    ({"rig": {"limits": {"yaw_deg": 180.0001}}}, 180.0001, "got 180.0001"),  # was "(0, 180], got 180"
    ({"sizing": {"r1": {"payload_kg": 15, "sea": {"sea_state": 4}, "seeds": 5.0}}}, 5.0, "got 5.0"),  # was "got 5"
])
def test_a_refused_value_is_shown_as_it_was_given(section, value, shown):
    """The new keys' refusals printed the value at 6 digits: 'must be a finite number in
    (0, 180], got 180' for 180.0001, 'must be an integer in [1, 200], got 5' for 5.0: the
    line names a value the rule admits."""
    from psr import config

    with pytest.raises(config.ConfigError) as err:
        config.validate(section, "c.yaml")
    assert str(err.value).endswith(shown), str(err.value)


def test_psr_size_says_how_many_realisations_before_minutes_of_work(tmp_path, monkeypatch, capsys):
    """--seeds 200 --holdout-seeds 200 (both within their rules): 400 realisations of a
    120 s sea, each made and planned (about 1.5 s of CPU each: the help's first example,
    40 + 10, took 73 s), about ten minutes with nothing on the screen off a terminal
    (psr size draws no progress bar). It must say so before the sea is made."""
    from psr import motion

    monkeypatch.chdir(tmp_path)
    cfg = tmp_path / "config.yaml"
    cfg.write_text(yaml.safe_dump(SMALL_RIG_CONFIG))
    seen = {}

    def stop(*args, **kwargs):
        seen["err"] = capsys.readouterr().err
        raise KeyboardInterrupt

    monkeypatch.setattr(motion, "boat_profile", stop)  # the first realisation
    capsys.readouterr()
    motors = str(ROOT / "docs" / "motors.example.yaml")
    assert main(["size", "--sea-state", "4", "--payload-kg", "15", "--motors", motors, "--config", str(cfg),
                 "--seeds", "200", "--holdout-seeds", "200", "--out", "sized", "--quiet"]) != 0
    note = seen["err"].strip().splitlines()
    assert len(note) == 1 and "400 realisations" in note[0] and "min" in note[0], note
    assert not (tmp_path / "sized").exists()


@needs_mujoco
@pytest.mark.parametrize("option, name", [("--video", "x.gif"), ("--plot", "x.png")])
def test_an_output_that_cannot_be_written_is_refused_before_the_run(boat, monkeypatch, capsys, option, name):
    """--video /proc/x.gif (or --plot): psr simulate ran the whole file, then said
    '/proc/x.gif: cannot write here' (5 minutes of CPU for a 20,121-tick file, hours for
    a long one). The destination must be tried before the run."""
    from psr.twin import simulate

    ran = []
    monkeypatch.setattr(simulate, "run_positions", lambda *a, **k: ran.append(1) or pytest.fail("ran the twin"))
    capsys.readouterr()
    assert main(["simulate", str(boat["steps"]), "--config", str(boat["cfg"]), option, f"/proc/{name}"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert not ran and len(err) == 1 and err[0].startswith(f"psr simulate: /proc/{name}: cannot write here"), err
