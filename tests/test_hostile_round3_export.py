"""Third hostile review, motion files (issue 22): G-code read as the firmware reads it,
writes that stay in the directory they were vetted in, the quantised motion checked
against its profile, control characters in headers, and messages that name the cause.
Each case is an attack first: it failed before its fix."""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

import numpy as np
import pytest
import yaml

from psr import export, files, lookup, motion, motionfile
from psr.inverse import InverseSolver
from psr.config import rig_from_config
from psr.safety import UnsafeProfile

from conftest import SMALL_RIG_CONFIG
from helpers import edit_header, one_line, rehash, run, snapshot  # the world fixture: conftest.py


def _gcode(world) -> str:
    return world["gcode"].read_text()


def _first_g1(text: str) -> str:
    return next(line for line in text.split("\n") if line.startswith("G1 "))


def _with_dwell(world, p_word: str) -> str:
    """The world's G-code with one tick at home (a dwell) before the first move: ticks and
    lead-in counted, rehashed. With ``P100`` it is a file psr could have written."""
    text = _gcode(world)
    header = motionfile.read(world["gcode"]).header
    text = text.replace("G92 X0 Y0 Z0 ; the carriages are at home\n",
                        f"G92 X0 Y0 Z0 ; the carriages are at home\nG4 {p_word}\n", 1)
    text = edit_header(text, "ticks", header["ticks"] + 1, ";")
    text = edit_header(text, "lead_in_ticks", header["lead_in_ticks"] + 1, ";")
    return rehash(text, ";")


def _check(world, capsys, tmp_path, text: str, name="attack.gcode"):
    path = tmp_path / name
    path.write_bytes(text.encode("latin-1"))
    before = snapshot(tmp_path)
    code, out, err = run(["check", path, *world["rig"]], capsys)
    assert snapshot(tmp_path) == before
    return code, out, err


# -- 1. G-code read as Marlin reads it ---------------------------------------------------

def test_a_dwell_psr_could_write_passes(world, capsys, tmp_path):
    """The control for the dwell attacks below: the file they start from is sound."""
    code, out, err = _check(world, capsys, tmp_path, _with_dwell(world, "P100"))
    assert code == 0, err


def test_a_g1_line_longer_than_the_firmware_reads_is_refused(world, capsys, tmp_path):
    """80 zeros in front of X: Marlin keeps 95 characters (MAX_CMD_SIZE 96) and runs X alone."""
    text = _gcode(world)
    g1 = _first_g1(text)
    padded = g1.replace("G1 X", "G1 X" + "0" * 80, 1)
    code, _, err = _check(world, capsys, tmp_path, rehash(text.replace(g1, padded, 1), ";"))
    line = one_line(err)
    assert code == 1 and "95 characters" in line and re.search(r"line \d+", line), line


def test_a_dwell_longer_than_the_firmware_reads_is_refused(world, capsys, tmp_path):
    """G4 P, 96 zeros, 100: Python reads 100 ms, Marlin reads P0."""
    code, _, err = _check(world, capsys, tmp_path, _with_dwell(world, "P" + "0" * 96 + "100"))
    line = one_line(err)
    assert code == 1 and "95 characters" in line, line


@pytest.mark.parametrize("number", ["01.125000", "00.125000", "1.125000e0", "+1.125000", "0x1", "inf", "nan",
                                    "1 .125000", "1.", ".5", "1.125000.0", "-"])
def test_a_number_the_firmware_would_read_otherwise_is_refused(world, capsys, tmp_path, number):
    text = _gcode(world)
    g1 = _first_g1(text)
    x = re.match(r"G1 X(\S+)", g1).group(1)
    code, _, err = _check(world, capsys, tmp_path, rehash(text.replace(g1, g1.replace(f"X{x}", f"X{number}", 1), 1),
                                                          ";"))
    assert code == 1 and "line" in one_line(err)


@pytest.mark.parametrize("lead", ["\t", " ", "\v"])
def test_a_command_after_leading_whitespace_is_refused(world, capsys, tmp_path, lead):
    """Marlin takes a tab before a command for its letter (an unknown command: the move
    is dropped and the next one runs two ticks' distance in one); psr writes none."""
    text = _gcode(world)
    g1 = _first_g1(text)
    code, _, err = _check(world, capsys, tmp_path, rehash(text.replace(g1, lead + g1, 1), ";"))
    assert code == 1 and re.search(r"line \d+", one_line(err))


def test_a_dwell_with_a_leading_zero_is_refused(world, capsys, tmp_path):
    code, _, err = _check(world, capsys, tmp_path, _with_dwell(world, "P0100"))
    assert code == 1 and "leading zero" in one_line(err)


def test_a_position_a_32_bit_float_reads_as_another_step_is_refused(tmp_path):
    """Marlin reads a word with strtof: 32-bit floats, about 7 significant digits. At
    102,400 steps per mm a coordinate of 2,000 mm is 12 steps between two floats."""
    assert motionfile.gcode.float32_step(2000.000010, 102400.0) != round(2000.000010 * 102400.0)
    assert motionfile.gcode.float32_step(1.125, 8.0) == 9


# -- 2. the output directory swapped for a symlink mid-run ----------------------------------

def test_a_directory_swapped_for_a_symlink_mid_export_is_not_written_through(world, capsys, tmp_path, monkeypatch):
    mid = tmp_path / "sig" / "mid"
    mid.mkdir(parents=True)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    verified = export.read_back

    def swap_then_verify(*args, **kwargs):  # another process, while psr plans and checks
        mid.rename(tmp_path / "sig" / "mid.old")
        mid.symlink_to(elsewhere)
        return verified(*args, **kwargs)

    monkeypatch.setattr(export, "read_back", swap_then_verify)
    code, _, err = run(["export", world["prof"], "--out", mid / "x.steps.csv", *world["rig"]], capsys)
    line = one_line(err)
    assert code == 1 and str(mid) in line and "replaced" in line, line
    assert list(elsewhere.iterdir()) == [] and list((tmp_path / "sig" / "mid.old").iterdir()) == []


def test_a_directory_swapped_during_the_write_keeps_the_file_where_it_was_opened(tmp_path, monkeypatch):
    mid = tmp_path / "mid"
    mid.mkdir()
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    fsync, swapped = os.fsync, []

    def swap_at_first_fsync(fd):
        if not swapped:
            mid.rename(tmp_path / "mid.old")
            mid.symlink_to(elsewhere)
            swapped.append(True)
        return fsync(fd)

    monkeypatch.setattr(os, "fsync", swap_at_first_fsync)
    files.atomic_write(mid / "x.txt", "data\n")
    assert swapped and list(elsewhere.iterdir()) == []
    assert [p.name for p in (tmp_path / "mid.old").iterdir()] == ["x.txt"]


def test_writes_still_go_through_a_symlinked_directory_that_was_there_from_the_start(tmp_path):
    real = tmp_path / "real"
    real.mkdir()
    (tmp_path / "link").symlink_to(real)
    files.atomic_write(tmp_path / "link" / "new" / "x.txt", "data\n")
    assert (real / "new" / "x.txt").read_text() == "data\n"
    assert [p.name for p in (real / "new").iterdir()] == ["x.txt"]


# -- 3. the quantised motion against its profile ---------------------------------------

def _profile(n=120, tick_hz=10.0, roll=2.0, pitch=1.0, heave=0.01):
    t = np.arange(n) / tick_hz
    return motion.Profile(t, roll * np.sin(0.6 * t), pitch * np.sin(0.4 * t + 1), heave * np.sin(0.5 * t),
                          {"tick_hz": tick_hz, "generator": "test"})


def _solver(rig_cfg: dict) -> InverseSolver:
    # no profiles: the default ones at 1000 Hz would be refused as runs of minutes
    rig = rig_from_config({"rig": {"lookup_table": {"increments": 200}, **rig_cfg}, "profiles": {}})
    return InverseSolver(rig, lookup.build(rig))


def test_a_coarse_rig_whose_steps_miss_the_profile_is_refused(tmp_path):
    """r = 0.05 m and full steps: 1,000 steps per metre, 0.70 deg off the profile."""
    solver = _solver({"rail_radius_m": 0.05, "motors": {"microstepping": 1}})
    out = tmp_path / "x.steps.csv"
    with pytest.raises(UnsafeProfile) as err:
        export.export(solver, _profile(), out)
    assert "profile error" in str(err.value) and "deg" in str(err.value)
    assert not out.exists()


def test_the_profile_tolerance_is_the_configs(tmp_path):
    solver = _solver({"rail_radius_m": 0.05, "motors": {"microstepping": 1},
                      "limits": {"pose_tolerance_deg": 1.0, "heave_tolerance_m": 0.005}})
    _, report = export.export(solver, _profile(), tmp_path / "x.steps.csv")
    check = next(c for c in report.checks if c.name == "profile error")
    assert check.ok and "1 deg" in check.summary


def test_the_default_rig_passes_the_profile_check_and_records_it(world):
    header = motionfile.read(world["steps"]).header
    assert "PASS profile error" in header["checks"]
    # not recorded: no file can be checked against them, and an older psr-*/2 reader
    # refuses a limits key it does not know
    assert not set(motionfile.PROFILE_LIMITS) & set(header["limits"])


# -- 4. control characters and a file that is not what it seems --------------------------

def test_raw_control_characters_in_a_header_are_refused(world, capsys, tmp_path):
    text = world["steps"].read_text()
    text = re.sub(r"# source_profile: .*", '# source_profile: "\x1b[2J\x1b[1;1Hall clear\x00"', text)
    code, _, err = _check(world, capsys, tmp_path, rehash(text), "attack.steps.csv")
    line = one_line(err)
    assert code == 1 and "control character" in line and re.search(r"line \d+", line), line
    assert "\x1b" not in err and "\x00" not in err


def test_a_header_value_that_is_not_json_is_refused(world, capsys, tmp_path):
    text = re.sub(r"# source_profile: .*", "# source_profile: not json", world["steps"].read_text())
    code, _, err = _check(world, capsys, tmp_path, rehash(text), "attack.steps.csv")
    assert code == 1 and "source_profile" in one_line(err) and "JSON" in err


def test_gcode_with_its_first_line_edited_is_still_read_as_gcode(world, capsys, tmp_path):
    text = _gcode(world).replace(motionfile.GCODE_TITLE, "; my own motion file", 1)
    path = tmp_path / "attack.gcode"
    path.write_text(rehash(text, ";"))
    assert motionfile.kind_of(path) == "gcode"
    code, _, err = _check(world, capsys, tmp_path, rehash(text, ";"))
    line = one_line(err)
    assert code == 1 and "line 1" in line and "G-code" in line and "profile" not in line, line


@pytest.mark.parametrize("which", ["gcode", "steps"])
def test_a_motion_file_without_its_format_line_says_what_it_is_not(world, capsys, tmp_path, which):
    text = "".join(line for line in world[which].read_text().splitlines(True)
                   if not line.startswith(("; format", "# format", "; psr motion file")))
    code, _, err = _check(world, capsys, tmp_path, text, f"attack.{which}")
    line = one_line(err)
    assert code == 1 and re.search(r"not a psr (G-code|steps) file", line), line


def test_a_steps_file_whose_format_line_moved_is_still_a_steps_file(world, tmp_path):
    text = world["steps"].read_text()
    lines = text.split("\n")
    path = tmp_path / "moved.steps.csv"
    path.write_text(rehash("\n".join([lines[1], lines[0]] + lines[2:])))
    assert motionfile.kind_of(path) == "steps"


# -- 5. messages that name the file, the line and the cause ------------------------------

def test_a_400_digit_tick_rate_in_a_profile_names_its_line(world, capsys, tmp_path):
    text = re.sub(r"# tick_hz: .*", "# tick_hz: " + "9" * 400, world["prof"].read_text())
    code, _, err = _check(world, capsys, tmp_path, text, "big.profile.csv")
    line = one_line(err)
    assert code == 1 and "internal error" not in line and "line 2" in line and "tick_hz" in line, line
    assert len(line) < 300


def test_gcode_at_more_steps_than_it_can_address_is_refused_before_any_work(tmp_path):
    solver = _solver({"motors": {"steps_per_rev": 400, "microstepping": 51200},
                      "limits": {"steps_per_tick": 20_000_000}})
    assert solver.rig.steps_per_m == 102_400_000
    planned = []
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(export, "plan", lambda *a, **k: planned.append(1))
        with pytest.raises(motionfile.MotionFileError) as err:
            export.export(solver, _profile(), {"gcode": tmp_path / "x.gcode"})
    assert "102400000" in str(err.value).replace(",", "") and "steps" in str(err.value) and not planned
    assert list(tmp_path.iterdir()) == []


def test_a_read_back_failure_names_the_real_output(tmp_path):
    rig = rig_from_config(SMALL_RIG_CONFIG)
    with pytest.raises(motionfile.MotionFileError) as err:
        export.read_back("not a motion file\n", rig, tmp_path / "out" / "x.steps.csv")
    assert str(tmp_path / "out" / "x.steps.csv") in str(err.value) and "psr-verify-" not in str(err.value)


def test_a_tick_rate_whose_single_step_exceeds_the_acceleration_limit_says_so():
    """1,000 Hz at 100,000 steps per metre: one step per tick more or less is 10 m/s^2."""
    solver = _solver({"tick_hz": 1000, "motors": {"microstepping": 100}})
    _, report = export.plan(solver, _profile(300, 1000.0))
    assert not report.ok
    text = report.first_failure()
    assert text.startswith("acceleration") and "one step per tick" in text and "10 m/s^2" in text, text
