import argparse
import json
import subprocess
import sys

import pytest

from psr.cli import main


def test_forward_json(capsys):
    assert main(["forward", "--l", "1", "--d", "1", "--heights", "2.5", "2", "2.5", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("roll_deg", "pitch_deg", "yaw_deg", "center", "hinge_deg", "ball_joint_deg", "corners", "converged"):
        assert key in out
    assert out["roll_deg"] == pytest.approx(14.6, abs=0.05)
    assert len(out["corners"]) == 3 and all(len(c) == 3 for c in out["corners"])
    assert out["converged"] is True


@pytest.mark.parametrize("argv, status, message", [
    (["forward", "--l", "1", "--d", "1", "--heights", "2.5", "0", "5"], 1, "no solution"),
    (["forward", "--l", "0.3", "--d", "1", "--heights", "1", "1", "1"], 1, "no home pose"),
    (["forward", "--l", "-1", "--d", "1", "--heights", "1", "1", "1"], 2, "--l"),
])
def test_forward_errors(argv, status, message, capsys):
    assert main(argv) == status
    assert message in capsys.readouterr().err


def test_module_entry_point():
    run = subprocess.run([sys.executable, "-m", "psr", "forward", "--l", "1", "--d", "1", "--heights",
                          "2", "2.5", "2.5"], capture_output=True, text=True)
    assert run.returncode == 0
    assert "pitch" in run.stdout and "-16.9" in run.stdout


def test_workspace_json(capsys, tmp_path):
    plot = tmp_path / "w.png"
    argv = ["workspace", "--l", "0.975", "--d", "1.15", "--gamma", "30", "--n", "120", "--json", "--plot", str(plot),
            "--polygon", "-3.84,54 3.84,54 44.02,-29.71 38.26,-38 -38.26,-38 -44.02,-29.71"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("area_deg2", "pieces", "roll_range_deg", "pitch_range_deg", "max_abs_yaw_deg", "polygon_area_deg2"):
        assert key in out
    assert out["pieces"] == 1 and out["constraints"]["ball_joint"] is True
    assert out["roll_range_deg"][0] == pytest.approx(-out["roll_range_deg"][1])
    assert out["polygon_area_deg2"] <= out["area_deg2"] + 1e-9
    # the boundary rule beside the paper's (area_deg2, whole cells): at n = 120 within 0.2 % of
    # this design's converged ball-joint area, 2856.4 deg^2 (the boundary rule at n = 800)
    assert out["boundary_area_deg2"] == pytest.approx(2856.4, rel=2e-3) and out["area_deg2"] < 2800
    assert out["polygon_area_deg2"] < out["boundary_polygon_area_deg2"] <= out["boundary_area_deg2"]
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("argv, status, message", [
    (["workspace", "--l", "1", "--d", "1", "--eq16", "2"], 2, "--eq16"),
    (["workspace", "--l", "1", "--d", "1", "--n", "1"], 2, "--n"),
    (["workspace", "--l", "1", "--d", "1", "--polygon", "0,0 1,1 1,0 0,1"], 1, "polygon"),
])
def test_workspace_errors(argv, status, message, capsys):
    assert main(argv) == status
    assert message in capsys.readouterr().err


def test_version(capsys):
    from psr import __version__

    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"psr {__version__}"


def test_forward_names_the_centre_axes_as_the_workspace_does(capsys):
    """Surge is the centre's y and sway its x (docs/model.md, workspace.surge_sway); the
    forward command's centre line and the model's docstring said (surge, sway) for (x, y)."""
    import re

    from psr import model
    from psr.forward import forward
    from psr.design import Design

    assert main(["forward", "--l", "1", "--d", "1", "--heights", "2.2", "2.6", "2.4"]) == 0
    line = next(s for s in capsys.readouterr().out.splitlines() if s.startswith("centre"))
    names = re.search(r"\((.*)\)", line).group(1)
    labelled = dict(zip((n.strip() for n in names.split(":")[-1].split(",")), map(float, line.split()[1:4])))
    center = forward(Design(1.0, 1.0), [2.2, 2.6, 2.4]).center
    assert labelled["surge"] == pytest.approx(center[1], abs=1e-4) and abs(center[1]) > 1e-3
    assert labelled["sway"] == pytest.approx(center[0], abs=1e-4) and abs(center[0] - center[1]) > 1e-3
    assert labelled["heave"] == pytest.approx(center[2], abs=1e-4)
    assert "surge, sway, heave are its x, y, z" not in model.pose.__doc__
    assert "sway, surge, heave are its x, y, z" in model.pose.__doc__


def test_bare_psr_lists_the_commands(capsys):
    """Bare psr prints the command list on stderr with the usage status (README)."""
    assert main([]) == 2
    err = capsys.readouterr().err
    for name in ("forward", "workspace", "inverse", "profile", "export", "check", "replay", "forces",
                 "compare-imu", "size"):
        assert f"    {name} " in err
    assert main(["--quiet"]) == 2 and "commands:" in capsys.readouterr().err


@pytest.mark.parametrize("argv, option", [
    (["profile", "boat", "--sea", "4", "--out", "x.csv"], "--sea"),
    (["profile", "boat", "--sea-state", "4", "--o", "x.csv"], "--o"),
    (["forward", "--l", "1", "--d", "1", "--height", "2", "2", "2"], "--height"),
    (["inverse", "--rol", "1", "--pitch", "1"], "--rol"),
    (["--qui", "forward", "--l", "1", "--d", "1", "--heights", "2", "2", "2"], "--qui"),
])
def test_abbreviated_options_are_refused(argv, option, capsys, tmp_path, monkeypatch):
    """argparse took --sea for --sea-state silently; every parser now wants the whole name."""
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert option in err and len(err.strip().splitlines()) == 1
    assert not list(tmp_path.iterdir())


def test_every_parser_refuses_abbreviations():
    from psr.cli import build_parser

    parser = build_parser()
    todo, seen = [parser], 0
    while todo:
        p = todo.pop()
        assert p.allow_abbrev is False, p.prog
        seen += 1
        for action in p._actions:
            if isinstance(action, argparse._SubParsersAction):
                todo.extend(action.choices.values())
    assert seen >= 14  # psr, its 10 commands and profile's 3 generators


def _rig_files(solver, tmp_path):
    import yaml

    from conftest import SMALL_RIG_CONFIG

    cfg = tmp_path / "config.yaml"
    cfg.write_text(yaml.safe_dump(SMALL_RIG_CONFIG))
    table = tmp_path / "t.npz"
    solver.table.save(table)
    return ["--config", str(cfg), "--table", str(table)]


def _profile(tmp_path, name, rig=None):
    """A short profile the rig runs; with ``rig``, level with heave 0.4 mm past the rail's
    upper margin at t = 3 s (as tests/test_export.py's)."""
    import numpy as np

    from psr import motion

    t = np.arange(60) / 10
    if rig is None:
        profile = motion.Profile(t, 5 * np.sin(t), 3 * np.cos(0.7 * t), np.zeros_like(t), {"tick_hz": 10.0})
    else:
        limit = rig.travel_m[1] - rig.limits.rail_margin_m - rig.mid_travel_r * rig.r_m
        heave = limit + 0.0004 - 0.1 * (t - 3.0) ** 2
        profile = motion.Profile(t, np.zeros_like(t), np.zeros_like(t), heave, {"tick_hz": 10.0})
    path = tmp_path / name
    motion.write_profile(profile, path)
    return path


def _check_report(out, tick_hz=10.0):
    assert out["time_base"] == "file time" and out["tick_hz"] == tick_hz
    assert out["passed"] == sum(c["ok"] for c in out["checks"]) and out["total"] == len(out["checks"])
    assert out["ok"] == (out["passed"] == out["total"]) and out["verdict"] == ("safe" if out["ok"] else "unsafe")
    for c in out["checks"]:
        assert c["verdict"] == ("pass" if c["ok"] else "fail")
        for key in ("name", "value", "unit", "limit", "limit_value", "tick", "t_s", "profile_t_s", "slider",
                    "first_tick", "first_slider", "first_value", "failing"):
            assert key in c
        if c["tick"] is not None:
            assert c["t_s"] == pytest.approx(c["tick"] / tick_hz)
            assert c["profile_t_s"] == pytest.approx((c["tick"] - out["lead_in_ticks"]) / tick_hz)
            # the platform's pose checks have no slider (docs/export.md)
            assert f"tick {c['tick']}" in c["summary"]
            assert c["slider"] is None if c["name"] in ("yaw", "surge", "sway") else 1 <= c["slider"] <= 3


def test_check_export_replay_json(solver, tmp_path, capsys):
    """check, export and replay --json: the safety report as one object a script parses
    (docs/export.md): each check's name, verdict, figure, limit, tick and slider, the
    time base named; the same figures as the text report."""
    common = _rig_files(solver, tmp_path)
    prof = _profile(tmp_path, "p.csv")
    assert main(["check", str(prof), *common]) == 0
    text = capsys.readouterr().out.splitlines()
    assert main(["check", str(prof), "--json", *common]) == 0
    checked = json.loads(capsys.readouterr().out)
    _check_report(checked)
    assert checked["ok"] and checked["kind"] == "profile" and checked["lead_in_ticks"] >= 1
    assert [c["name"] for c in checked["checks"]] == [line[6:22].strip() for line in text[:-1]]
    speed = next(c for c in checked["checks"] if c["name"] == "speed")
    assert speed["limit_value"] == solver.rig.limits.speed_mps and abs(speed["value"]) <= speed["limit_value"]
    steps = tmp_path / "p.steps.csv"
    assert main(["export", str(prof), "--out", str(steps), "--json", *common]) == 0
    exported = json.loads(capsys.readouterr().out)
    _check_report(exported)
    assert exported["written"] and exported["out"] == str(steps) and steps.exists()
    assert [(c["name"], c["value"]) for c in exported["checks"]] == [(c["name"], c["value"]) for c in checked["checks"]]
    assert main(["check", str(steps), "--json", *common]) == 0
    read_back = json.loads(capsys.readouterr().out)
    _check_report(read_back)
    assert read_back["kind"] == "steps" and read_back["lead_in_ticks"] == exported["lead_in_ticks"]
    assert main(["replay", str(steps), "--profile", str(prof), "--json", *common]) == 0
    replayed = json.loads(capsys.readouterr().out)
    _check_report(replayed)
    assert replayed["ok"] and replayed["failure"] is None and replayed["max_error_deg"] < 0.05


def test_unsafe_json_and_one_time_base(solver, tmp_path, capsys):
    """An unsafe profile: check --json exits 1 with the report on stdout; export --json
    writes nothing; every time in the text report is named (file time)."""
    common = _rig_files(solver, tmp_path)
    prof = _profile(tmp_path, "high.csv", solver.rig)  # past the rail travel's margin
    assert main(["check", str(prof), "--json", *common]) == 1
    out = capsys.readouterr()
    report = json.loads(out.out)
    _check_report(report)
    assert not report["ok"] and report["first_failure"].startswith("rail travel")
    rail = next(c for c in report["checks"] if c["name"] == "rail travel")
    assert rail["verdict"] == "fail" and rail["failing"] > 0 and rail["first_tick"] <= rail["tick"]
    assert rail["value"] > rail["limit_value"][1] and len(rail["limit_value"]) == 2
    assert rail["first_profile_t_s"] == pytest.approx(3.0)  # the profile's own clock
    assert "unsafe" in out.err and len(out.err.strip().splitlines()) == 1
    assert main(["check", str(prof), *common]) == 1
    text = capsys.readouterr().out
    assert "s file time)" in text and " s)" not in text
    steps = tmp_path / "high.steps.csv"
    assert main(["export", str(prof), "--out", str(steps), "--json", *common]) == 1
    refused = json.loads(capsys.readouterr().out)
    assert refused["written"] is False and refused["first_failure"] == report["first_failure"]
    assert not steps.exists()


def test_forces_exits_1_when_the_motors_are_too_weak(solver, tmp_path, capsys):
    """psr forces said MOTORS TOO WEAK and exited 0; psr check exits 1 on a torque failure."""
    common = _rig_files(solver, tmp_path)
    prof = _profile(tmp_path, "p.csv")
    assert main(["forces", str(prof), *common]) == 0
    out = capsys.readouterr().out
    assert "motors hold it" in out and "s profile time)" in out
    assert main(["forces", str(prof), "--payload-kg", "150", *common]) == 1
    out = capsys.readouterr()
    assert "MOTORS TOO WEAK" in out.out and "motors too weak" in out.err and "profile time" in out.err
    assert main(["forces", str(prof), "--payload-kg", "150", "--json", *common]) == 1
    assert json.loads(capsys.readouterr().out)["ok"] is False


def test_model_errors_carry_their_key_as_data():
    """The config layer names the key at fault from the model error's fields (issue 24:
    it split the message at its first ': '); the messages are as they were."""
    from psr.dynamics import DynamicsError, Masses, Motor
    from psr.rig import LimitError, Limits

    with pytest.raises(DynamicsError) as err:
        Masses(payload_kg=-1)
    assert err.value.key == "masses.payload_kg" and err.value.problem.startswith("must be >= 0, got -1")
    assert str(err.value) == f"masses.payload_kg: {err.value.problem}"
    with pytest.raises(DynamicsError) as err:
        Motor(pullout_curve=[[0, 1]])
    assert err.value.key == "motor.pullout_curve" and err.value.problem.startswith("need at least two")
    with pytest.raises(LimitError) as err:
        Limits(speed_mps=0)
    assert (err.value.key, err.value.problem) == ("limits.speed_mps", "must be > 0, got 0")
    assert isinstance(err.value, ValueError) and str(err.value) == "limits.speed_mps: must be > 0, got 0"
    assert DynamicsError("the sweep is of another design").key is None  # not one parameter's: no key


def test_a_masses_error_names_the_config_key(tmp_path, capsys):
    """A problem only the model finds (the schema cannot: a body's principal moments) is
    one line naming the config's key, its message (which has a ': ' of its own) whole."""
    import yaml

    (tmp_path / "c.yaml").write_text(yaml.safe_dump({"rig": {"masses": {"payload_inertia_kgm2": [1, 1, 5]}}}))
    assert main(["inverse", "--roll", "0", "--pitch", "0", "--config", str(tmp_path / "c.yaml"),
                 "--table", str(tmp_path / "t.npz")]) == 1
    err = capsys.readouterr().err
    assert "rig.masses.payload_inertia_kgm2: principal moments" in err and "no body has them" in err
    assert len(err.strip().splitlines()) == 1 and not (tmp_path / "t.npz").exists()


@pytest.mark.parametrize("flag, value", [("--seed", "1.5"), ("--n", "7"), ("--sea-state", "10"), ("--domain", "0"),
                                         ("--spectrum", "calm")])
def test_the_sea_options_are_one_declaration(flag, value, capsys):
    """psr profile boat and psr size take a sea option by the same rule (declared once,
    its range the schema's)."""
    lines = []
    for argv in (["profile", "boat", "--out", "x.csv"], ["size", "--payload-kg", "1", "--out", "o"]):
        assert main([*argv, flag, value]) == 2
        lines.append(capsys.readouterr().err.split(": ", 1)[1])
    assert lines[0] == lines[1] and lines[0].startswith(f"argument {flag}: ")


def test_the_workspace_grid_default_is_the_slider_grids():
    """psr workspace's --n default is workspace.SliderGrid's (stated in the parser, which
    must not import shapely for every command)."""
    from psr.cli import build_parser
    from psr.constraints import EQ16_THRESHOLD
    from psr.workspace import SliderGrid

    args = build_parser().parse_args(["workspace", "--l", "1", "--d", "1"])
    assert args.n == SliderGrid.n and args.eq16 == EQ16_THRESHOLD
