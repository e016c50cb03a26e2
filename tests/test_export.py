"""Rig export: quantisation, safety checks, writers, replay."""

import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from psr import export, lookup, motion, motionfile
from psr.cli import main
from psr.inverse import InverseSolver
from psr.config import rig_from_config

from conftest import SMALL_RIG_CONFIG as CONFIG


@pytest.fixture(scope="module")
def validation(solver):
    return motion.validation_profile(solver.rig, speed_deg_s=10.0)


@pytest.fixture(scope="module")
def boat():
    return motion.boat_profile(sea_state=4, duration_s=30, seed=2, n=32, domain_m=200)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-2.0, 2.0), min_size=2, max_size=200), st.floats(0.0, 1.0),
       st.sampled_from([800.0, 8000.0, 12345.6]))
def test_steps_never_drift(path, home, steps_per_m):
    target = np.repeat(np.cumsum(path)[:, None] * 0.01 + home, 3, axis=1)
    pos, steps = export.quantise(target, home, steps_per_m)
    np.testing.assert_array_equal(np.cumsum(steps, axis=0), pos)
    np.testing.assert_array_equal(steps.sum(axis=0), np.rint((target[-1] - home) * steps_per_m))
    assert np.max(np.abs(pos / steps_per_m + home - target)) <= 0.5 / steps_per_m + 1e-12


@pytest.mark.parametrize("which", ["validation", "boat"])
def test_export_and_replay(solver, validation, boat, which, tmp_path):
    profile = validation if which == "validation" else boat
    out = tmp_path / "p.steps.csv"
    traj, report = export.export(solver, profile, out, source="p.csv")
    assert report.ok and out.exists()
    # starts and ends at home, at rest
    assert np.all(traj.pos[0] == 0) and np.all(traj.pos[-1] == 0)
    replayed = motionfile.replay(out, solver.rig, profile)
    # the quantisation of the steps, 0.125 mm at r = 0.40 m, is about 0.02 degrees
    assert replayed["max_error_deg"] < 0.05
    assert replayed["max_heave_error_m"] < 1e-3
    assert replayed["branch_ok"]


def test_one_tick_over_the_rail_margin_is_refused_and_named(solver, tmp_path):
    """Level, heave peaking 0.4 mm above the rail's upper margin at the middle sample only."""
    t = np.arange(101) / 10
    rig = solver.rig
    limit = rig.travel_m[1] - rig.limits.rail_margin_m - rig.mid_travel_r * rig.r_m  # heave at the margin
    heave = limit + 0.0004 - 0.1 * (t - 5.0) ** 2
    profile = motion.Profile(t, np.zeros_like(t), np.zeros_like(t), heave, {"tick_hz": 10.0})
    out = tmp_path / "x.steps.csv"
    with pytest.raises(export.UnsafeProfile) as info:
        export.export(solver, profile, out)
    traj = export.trajectory(solver, profile)
    tick = traj.lead_in + 50
    failing = [c for c in info.value.report.checks if not c.ok]
    assert [c.name for c in failing] == ["rail travel"]
    # the time named as what it is: the file's clock, lead-in included (profile time 5.00 s)
    assert failing[0].first.startswith(f"tick {tick} (t = {tick / 10:.2f} s file time), slider")
    assert (failing[0].first_tick, failing[0].first_slider) == (tick, 1) and failing[0].failing == 3
    assert f"({3} ticks x sliders fail)" in failing[0].summary  # the three sliders, that one tick
    assert not out.exists() and not list(tmp_path.iterdir())


@pytest.mark.parametrize("roll, match", [(np.nan, "roll_deg is nan"), (70.0, "out of reach")])
def test_unreachable_samples_are_refused(solver, tmp_path, roll, match):
    t = np.arange(30) / 10
    r = np.zeros(30)
    r[12] = roll
    profile = motion.Profile(t, r, np.zeros(30), np.zeros(30), {"tick_hz": 10.0})
    with pytest.raises(export.UnsafeProfile, match=match) as info:
        export.export(solver, profile, tmp_path / "x.csv")
    assert info.value.report.checks[0].name == "reachable" and "sample 12" in info.value.report.checks[0].first
    assert not (tmp_path / "x.csv").exists()


def test_spike_is_found(solver):
    t = np.arange(100) / 10
    heave = 0.2 * np.sin(t)
    heave[40] += 0.05  # 400 steps up and down again in one tick
    _, report = export.plan(solver, motion.Profile(t, np.zeros(100), np.zeros(100), heave, {"tick_hz": 10.0}))
    spike = next(c for c in report.checks if c.name == "spike")
    assert not spike.ok and re.match(r"tick \d+ ", spike.first)


def test_gcode_parses_and_matches_the_steps(solver, validation, tmp_path):
    steps_file, gcode_file = tmp_path / "v.steps.csv", tmp_path / "v.gcode"
    export.export(solver, validation, steps_file)
    export.export(solver, validation, gcode_file, fmt="gcode")
    read = motionfile.read(steps_file)
    header, data = read.header, np.concatenate([np.zeros((len(read.pos), 5)), read.pos], axis=1)
    known = {"G1", "G4", "G21", "G90", "G92", "M92", "M201", "M203"}
    moves = []
    for line in gcode_file.read_text().splitlines():
        code = line.split(";")[0].split()
        if not code:
            continue
        assert code[0] in known, line
        words = {w[0]: float(w[1:]) for w in code[1:]}  # every word a letter and a number
        if code[0] == "G1":
            moves.append([words["X"], words["Y"], words["Z"]])
            assert words["F"] > 0
        elif code[0] == "G4":
            moves.append(moves[-1] if moves else [0.0, 0.0, 0.0])
    per_mm = header["steps_per_m"] / 1000
    np.testing.assert_allclose(np.array(moves), data[1:, 5:8] / per_mm, atol=1e-4)


def test_tampered_steps_file_is_refused(solver, validation, tmp_path):
    path = tmp_path / "v.steps.csv"
    export.export(solver, validation, path)
    text = path.read_text().splitlines()
    text[-3] = text[-3][:-1] + ("8" if text[-3].endswith("9") else "9")  # a digit other than the one there
    path.write_text("\n".join(text) + "\n")
    with pytest.raises(ValueError, match="sha256"):
        motionfile.read(path)


def test_cli_export_check_replay(tmp_path, capsys, validation):
    import yaml

    cfg = tmp_path / "config.yaml"
    cfg.write_text(yaml.safe_dump(CONFIG))
    common = ["--config", str(cfg), "--table", str(tmp_path / "t.npz")]
    prof = tmp_path / "v.profile.csv"
    motion.write_profile(validation, prof)
    assert main(["check", str(prof), *common]) == 0
    # the eleventh to thirteenth: yaw, surge, sway; then torque; the fifteenth: profile error
    assert "safe: 15 of 15" in capsys.readouterr().out
    assert main(["export", str(prof), "--out", str(tmp_path / "v.steps.csv"), *common]) == 0
    assert main(["replay", str(tmp_path / "v.steps.csv"), "--profile", str(prof), "--plot", str(tmp_path / "r.png"),
                 *common]) == 0
    assert "roll-pitch error max 0.0" in capsys.readouterr().out
    bad = motion.Profile(validation.t_s, validation.roll_deg * 3, validation.pitch_deg, validation.heave_m,
                         dict(validation.meta))
    motion.write_profile(bad, tmp_path / "bad.csv")
    assert main(["check", str(tmp_path / "bad.csv"), *common]) == 1
    assert main(["export", str(tmp_path / "bad.csv"), "--out", str(tmp_path / "bad.steps.csv"), *common]) == 1
    assert "nothing written" in capsys.readouterr().err
    assert not (tmp_path / "bad.steps.csv").exists()
