"""Fourth hostile review (/tmp/attack1), replay and output files: replay judges heave and
the tick rate against the config's limits; an existing file psr did not write is never
replaced unasked (--force); the motion file's format follows the --out extension; the
IMU comparison's messages name the file at fault. Each case is an attack first: it
failed before its fix."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest
import yaml

from psr import motion, motionfile

from conftest import SMALL_RIG_CONFIG
from helpers import one_line, run  # the world fixture: conftest.py


def _profile_like(world, path, *, heave_shift=0.0, tick_hz=None):
    """The world's profile with its heave shifted, or relabelled to another tick rate
    (same samples, times rescaled so the file is consistent with itself)."""
    p = world["profile"]
    rate = tick_hz or p.tick_hz
    t = np.arange(len(p)) / rate
    motion.write_profile(motion.Profile(t, p.roll_deg, p.pitch_deg, p.heave_m + heave_shift,
                                        {"tick_hz": rate, "generator": "test"}), path)
    return path


# -- 1. replay judges heave, against the config's limits -------------------------------

def test_replay_fails_on_a_heave_error(world, capsys, tmp_path):
    """r1: heave +0.3 m everywhere; replay printed 'heave error max 300 mm' and exited 0."""
    prof = _profile_like(world, tmp_path / "heave.csv", heave_shift=0.3)
    code, out, err = run(["replay", world["steps"], "--profile", prof, *world["rig"]], capsys)
    line = one_line(err)
    assert code == 1, out
    assert "heave" in line and "sample 0" in line and "tick" in line and "mm" in line, line
    # an explicit, larger heave tolerance lets a smaller shift pass (the override is honoured;
    # at most 0.05 m, the config's maximum: round 6 F6)
    prof = _profile_like(world, tmp_path / "heave2.csv", heave_shift=0.03)
    code, out, err = run(["replay", world["steps"], "--profile", prof, *world["rig"]], capsys)
    assert code == 1, out
    code, out, err = run(["replay", world["steps"], "--profile", prof, "--tolerance-heave-m", "0.05",
                          *world["rig"]], capsys)
    assert code == 0, err


def test_replay_json_reports_both_tolerances(world, capsys, tmp_path):
    prof = _profile_like(world, tmp_path / "heave.csv", heave_shift=0.3)
    code, out, _ = run(["replay", world["steps"], "--profile", prof, "--json", *world["rig"]], capsys)
    got = json.loads(out)
    assert code == 1 and got["ok"] is False and "heave" in got["failure"]
    assert got["tolerance_deg"] == 0.05 and got["tolerance_heave_m"] == 0.001  # the config's defaults
    assert got["max_heave_error_m"] > 0.29


def test_replay_tolerances_default_to_the_configs_limits(world, capsys, tmp_path):
    """A config whose pose tolerance is tighter than the quantisation: replay fails
    without --tolerance-deg (it used its own 0.05 deg), passes with a looser override."""
    cfg = tmp_path / "tight.yaml"
    tight = {"rig": {**SMALL_RIG_CONFIG["rig"], "limits": {"pose_tolerance_deg": 1e-7, "heave_tolerance_m": 1e-9}}}
    cfg.write_text(yaml.safe_dump(tight))
    rig = ["--config", cfg, "--table", world["table"]]
    code, out, err = run(["replay", world["steps"], "--profile", world["prof"], "--json", *rig], capsys)
    got = json.loads(out)
    assert code == 1 and got["tolerance_deg"] == 1e-7 and got["tolerance_heave_m"] == 1e-9, got
    code, _, err = run(["replay", world["steps"], "--profile", world["prof"], "--tolerance-deg", "0.05",
                        "--tolerance-heave-m", "0.001", *rig], capsys)
    assert code == 0, err


# -- 2. replay checks the tick rate ------------------------------------------------------

def test_replay_refuses_a_profile_at_another_rate(world, capsys, tmp_path):
    """r8: a 20 Hz profile of the same sample count was compared with the 10 Hz file."""
    prof = _profile_like(world, tmp_path / "p20.csv", tick_hz=20.0)
    code, out, err = run(["replay", world["steps"], "--profile", prof, *world["rig"]], capsys)
    line = one_line(err)
    assert code == 1 and "20 Hz" in line and "10 Hz" in line and str(prof) in line, line


def test_replay_library_refuses_another_rate(world, tmp_path):
    p = world["profile"]
    other = motion.Profile(np.arange(len(p)) / 20.0, p.roll_deg, p.pitch_deg, p.heave_m, {"tick_hz": 20.0})
    with pytest.raises(ValueError, match="20 Hz"):
        motionfile.replay(world["steps"], None, other)


# -- 3. an existing file psr did not write is not replaced unasked --------------------------

def _notes(tmp_path, name):
    path = tmp_path / name
    path.write_text("my lab notes\n")
    return path


@pytest.mark.parametrize("name", ["notes.txt", "other.yaml", "p.steps.csv"])
def test_export_refuses_to_replace_a_file_psr_did_not_write(world, capsys, tmp_path, name):
    """r4: 'psr export v.csv --out config.yaml' replaced the config."""
    target = _notes(tmp_path, name)
    code, _, err = run(["export", world["prof"], "--out", target, *world["rig"]], capsys)
    line = one_line(err)
    assert code == 1 and str(target) in line and "--force" in line, line
    assert target.read_text() == "my lab notes\n"
    code, _, err = run(["export", world["prof"], "--out", target, "--force", *world["rig"]], capsys)
    assert code == 0, err
    assert motionfile.kind_of(target) == "steps"


def test_export_replaces_a_motion_file_psr_wrote(world, capsys, tmp_path):
    target = tmp_path / "again.steps.csv"
    target.write_bytes(world["steps"].read_bytes())
    code, _, err = run(["export", world["prof"], "--out", target, *world["rig"]], capsys)
    assert code == 0, err


def test_export_refuses_to_replace_a_profile(world, capsys, tmp_path):
    """A profile is psr's, but not a motion file: the export must not replace it."""
    target = tmp_path / "kept.csv"
    target.write_bytes(world["prof"].read_bytes())
    code, _, err = run(["export", world["prof"], "--out", target, *world["rig"]], capsys)
    assert code == 1 and "--force" in one_line(err)
    assert target.read_bytes() == world["prof"].read_bytes()


def _refused_then_forced(argv, target, capsys):
    """``argv`` refuses to replace the lab notes at ``target`` (exit 1, naming it and
    --force, the notes untouched), then replaces them with --force."""
    code, _, err = run(argv, capsys)
    line = one_line(err)
    assert code == 1 and str(target) in line and "--force" in line, line
    assert target.read_text() == "my lab notes\n"
    code, _, err = run(argv + ["--force"], capsys)
    assert code == 0, err


def test_profile_refuses_to_replace_a_file_psr_did_not_write(world, capsys, tmp_path):
    target = _notes(tmp_path, "notes2.txt")
    src = tmp_path / "log.csv"
    src.write_text("t_s,roll_deg,pitch_deg,heave_m\n" + "".join(f"{k / 10},{k % 3},0,0\n" for k in range(20)))
    argv = ["profile", "import", src, "--out", target, *world["rig"]]
    _refused_then_forced(argv, target, capsys)
    # a profile psr wrote is replaced without --force
    code, _, err = run(argv, capsys)
    assert code == 0, err


def test_plot_refuses_to_replace_what_is_no_figure(world, capsys, tmp_path):
    target = _notes(tmp_path, "replay.png")
    argv = ["replay", world["steps"], "--profile", world["prof"], "--plot", target, *world["rig"]]
    _refused_then_forced(argv, target, capsys)
    assert target.read_bytes().startswith(b"\x89PNG")
    code, _, err = run(argv, capsys)  # a PNG is replaced unasked
    assert code == 0, err


# -- 4. the format follows the extension ------------------------------------------------------

def test_out_gcode_without_format_writes_gcode(world, capsys, tmp_path):
    """r11: --out ext.gcode wrote a steps file under that name."""
    for name in ("ext.gcode", "ext.nc", "ext.g", "ext.gco"):
        target = tmp_path / name
        code, out, err = run(["export", world["prof"], "--out", target, *world["rig"]], capsys)
        assert code == 0, err
        assert motionfile.kind_of(target) == "gcode", name
    target = tmp_path / "ext.steps.csv"
    assert run(["export", world["prof"], "--out", target, *world["rig"]], capsys)[0] == 0
    assert motionfile.kind_of(target) == "steps"


@pytest.mark.parametrize("fmt,name", [("steps", "x.gcode"), ("gcode", "x.steps.csv")])
def test_a_format_that_contradicts_the_extension_is_refused(world, capsys, tmp_path, fmt, name):
    target = tmp_path / name
    code, _, err = run(["export", world["prof"], "--format", fmt, "--out", target, *world["rig"]], capsys)
    line = one_line(err)
    assert code == 2 and "--format" in line and name in line, line
    assert not target.exists()


# -- 5. compare-imu names the file at fault ----------------------------------------------

def test_compare_imu_names_the_imu_log(world, capsys, tmp_path):
    """r10: '--imu DIR' said 'cannot read the profile'."""
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    for target in (tmp_path, fifo):
        code, _, err = run(["compare-imu", "--profile", world["prof"], "--imu", target], capsys)
        line = one_line(err)
        assert code == 1 and "IMU log" in line and "profile" not in line and str(target) in line, line


def test_compare_imu_names_a_motionless_profile(world, capsys, tmp_path):
    still = tmp_path / "still.csv"
    t = np.arange(50) / 10
    motion.write_profile(motion.Profile(t, 0 * t, 0 * t, 0 * t, {"tick_hz": 10.0}), still)
    log = tmp_path / "imu.csv"
    log.write_text("t_s,roll_deg,pitch_deg\n" + "".join(f"{k / 10},{np.sin(k / 5):.4f},0\n" for k in range(50)))
    code, _, err = run(["compare-imu", "--profile", still, "--imu", log], capsys)
    line = one_line(err)
    assert code == 1 and str(still) in line and "does not move" in line, line


def test_force_never_replaces_an_input_or_a_symlink(world, capsys, tmp_path):
    """--force lifts only the psr-wrote-it rule: an input, a symlink stay refused."""
    copy = tmp_path / "in.csv"
    copy.write_bytes(world["prof"].read_bytes())
    code, _, err = run(["export", copy, "--out", copy, "--force", *world["rig"]], capsys)
    assert code == 1 and "input" in one_line(err)
    link = tmp_path / "link.steps.csv"
    link.symlink_to(_notes(tmp_path, "target.txt"))
    code, _, err = run(["export", world["prof"], "--out", link, "--force", *world["rig"]], capsys)
    assert code == 1 and "symbolic link" in one_line(err)
    assert (tmp_path / "target.txt").read_text() == "my lab notes\n"


@pytest.mark.parametrize("head,kind", [
    # a figure is psr's by matplotlib's producer mark, not by its magic bytes alone (round 6, F2)
    (b"\x89PNG\r\n\x1a\n....", None), (b"GIF89a...", None), (b"%PDF-1.4\n", None),
    (b"\xff\xd8\xff\xe0", None), (b'<?xml version="1.0"?>\n<svg xmlns="x">', None),
    (b"\x89PNG\r\n\x1a\n....:tEXtSoftware\x00Matplotlib version3", "figure"),
    (b"GIF89a....!\xfe\x0fMatplotlib, psr\x00", "figure"), (b"%PDF-1.4\n/Producer (Matplotlib pdf", "figure"),
    (b"\xff\xd8\xff\xe0\x00\x10JFIF\xff\xfe\x00\x11Matplotlib, psr", "figure"),
    (b'<?xml version="1.0"?>\n<svg xmlns="x">\n<dc:title>Matplotlib v3.11', "figure"),
    (b'# format: "psr-profile/1"\nt_s,roll_deg\n', "profile"), (b'# format: "psr-steps/2"\n', "steps"),
    (b"; psr motion file (G-code for Marlin-class boards): sliders on X, Y, Z\n", "gcode"),
    (b"PASS  file             sha256\n", "report"),
    (b"my lab notes\n", None), (b"rig:\n  tick_hz: 10\n", None), (b"", None), (b"G21\nG90\nG1 X1\n", None),
    (b"<html><body>svg</body></html>", None)])
def test_written_kind(tmp_path, head, kind):
    """What psr recognises as its own: by format or title line, or a figure's producer mark;
    another tool's G-code or a page that mentions svg is not."""
    from psr import files

    path = tmp_path / "f"
    path.write_bytes(head)
    assert files.written_kind(path) == kind


def test_replay_library_refuses_sample_times_off_the_files_grid(world):
    """The header says 10 Hz but the times are 20 Hz apart: the times decide too."""
    p = world["profile"]
    off = motion.Profile(np.arange(len(p)) / 20.0, p.roll_deg, p.pitch_deg, p.heave_m, {"tick_hz": 10.0})
    with pytest.raises(ValueError, match="tick grid"):
        motionfile.replay(world["steps"], None, off)
