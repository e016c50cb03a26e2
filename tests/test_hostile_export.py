"""Hostile inputs to the export, the motion files and every write (issue: motion files
you can trust). Each case is an attack: it asserts the exit status, one line on stderr
that names what is wrong, and that no file was written or an existing one is
byte-identical afterwards."""

from __future__ import annotations

import hashlib
import json
import os
import re
import signal
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest
import yaml

from psr import export, files, motion, motionfile, signals
from psr.inverse import InverseSolver, OutOfReach
from psr.rig import Limits

from conftest import SMALL_RIG_CONFIG
from helpers import edit_header, one_line, rehash, run, snapshot


# -- shared material (the world fixture: conftest.py; snapshot, run, one_line, rehash,
# edit_header: helpers.py) ---------------------------------------------------------------

def body_rows(text: str) -> tuple[list[str], list[list[int]]]:
    lines = text[:-1].split("\n")
    k = next(i for i, line in enumerate(lines) if line.startswith("tick,"))
    return lines[:k + 1], [[float(c) if j == 1 else int(c) for j, c in enumerate(r.split(","))] for r in lines[k + 1:]]


def with_positions(text: str, pos: np.ndarray, tick_hz: float = 10.0) -> str:
    """The steps file with new positions (steps recomputed so they add up), ticks header fixed, re-hashed."""
    head, _ = body_rows(text)
    steps = np.diff(pos, axis=0, prepend=np.zeros((1, 3), np.int64))
    rows = [f"{k},{k / tick_hz:.6f}," + ",".join(map(str, steps[k])) + "," + ",".join(map(str, pos[k]))
            for k in range(len(pos))]
    out = "\n".join(head + rows) + "\n"
    return rehash(edit_header(out, "ticks", len(pos)))


# -- tampered and malformed motion files: `psr replay` and `psr check FILE` --------------

def _positions(world):
    return motionfile.read(world["steps"]).pos.copy()


def shifted(world):  # every position but home moved up 11,000 steps, hash recomputed
    pos = _positions(world)
    pos[1:-1] += 11000
    return with_positions(world["steps"].read_text(), pos)


def truncated(world):  # the body cut short, hash recomputed, header's tick count kept
    head, rows = body_rows(world["steps"].read_text())
    keep = rows[: len(rows) // 2]
    lines = head + [",".join(f"{v:.6f}" if j == 1 else str(int(v)) for j, v in enumerate(r)) for r in keep]
    return rehash("\n".join(lines) + "\n")


def truncated_recounted(world):  # cut short with ticks fixed too: it no longer ends at home
    pos = _positions(world)
    pos = pos[: len(pos) // 2]
    return with_positions(world["steps"].read_text(), pos)


def fast_tick(world):  # one tick of 1,300 steps and back (1.63 m/s at 8,000 steps/m and 10 Hz)
    pos = _positions(world)
    pos[len(pos) // 2, 0] += 1300
    return with_positions(world["steps"].read_text(), pos)


LOOSE = {"speed_mps": 100.0, "acceleration_mps2": 1000.0, "steps_per_tick": 10**6, "rail_margin_m": 0.0,
         "ball_joint_margin_deg": 0.0, "eq16_margin_deg": 0.0, "spike_factor": 1000.0, "spike_floor_steps": 10**6,
         "yaw_deg": 180.0, "surge_m": 1000.0, "sway_m": 1000.0}

STEPS_ATTACKS = {
    "shifted 11000 steps, rehashed": (shifted, "rail travel"),
    "body cut, rehashed": (truncated, "header says"),
    "body cut, recounted": (truncated_recounted, "not back at home"),
    "home_height edited": (lambda w: edit_header(w["steps"].read_text(), "home_height_m", 0.5), "sha256 mismatch"),
    "steps_per_m edited": (lambda w: edit_header(w["steps"].read_text(), "steps_per_m", 4000.0), "sha256 mismatch"),
    "steps_per_m edited, rehashed": (lambda w: rehash(edit_header(w["steps"].read_text(), "steps_per_m", 4000.0)),
                                     "made for another rig"),
    "limits raised, rehashed, unsafe tick": (lambda w: rehash(edit_header(fast_tick(w), "limits", LOOSE)), "speed"),
    "one fast tick, rehashed": (fast_tick, "speed"),
    "a body value edited": (lambda w: w["steps"].read_text().replace(",0,0,0,0,0,0\n", ",0,0,0,0,0,1\n", 1),
                            "sha256 mismatch"),
    "a failed check in the header": (lambda w: rehash(edit_header(w["steps"].read_text(), "checks", ["FAIL speed"])),
                                     "fails a check"),
    "ticks as text": (lambda w: rehash(edit_header(w["steps"].read_text(), "ticks", "1153")), "'ticks'"),
    "NaN limit": (lambda w: rehash(w["steps"].read_text().replace('"speed_mps": 1.5', '"speed_mps": NaN')),
                  "'limits'"),
    "lead-in longer than the file": (lambda w: rehash(edit_header(w["steps"].read_text(), "lead_in_ticks", 10**6)),
                                     "lead_in_ticks"),
    "motor direction 2": (lambda w: rehash(edit_header(w["steps"].read_text(), "motor_direction", [1, 2, 1])),
                          "motor_direction"),
    "a key twice": (lambda w: rehash(w["steps"].read_text().replace("# ticks:", '# r_m: 0.4\n# ticks:', 1)),
                    "given twice"),
    "two hash lines": (lambda w: w["steps"].read_text().replace("# sha256:", "# sha256: " + "0" * 64 + "\n# sha256:"),
                       "second sha256"),
    "no hash line": (lambda w: "".join(l for l in w["steps"].read_text().splitlines(True)
                                       if not l.startswith("# sha256")), "no sha256"),
    "hex cell, rehashed": (lambda w: rehash(w["steps"].read_text().replace("\n1,0.100000,", "\n0x1,0.100000,", 1)),
                           "not a whole number"),
    "underscore cell, rehashed": (lambda w: rehash(re.sub(r"\n1,0\.100000,(-?\d+),", r"\n1,0.100000,\1_0,",
                                                         w["steps"].read_text())), "not a whole number"),
    "t_s off the tick, rehashed": (lambda w: rehash(w["steps"].read_text().replace("\n5,0.500000,", "\n5,0.600000,", 1)),
                                   "t_s"),
    "CRLF line ends": (lambda w: w["steps"].read_text().replace("\n", "\r\n"), "carriage return"),
    "no final newline": (lambda w: w["steps"].read_text()[:-1], "cut off"),
    "not ASCII": (lambda w: w["steps"].read_text().replace("# ticks", "# tícks", 1), "ASCII"),
    "empty file": (lambda w: "", "cut off|no header row"),
    "header only": (lambda w: rehash(w["steps"].read_text().split("tick,t_s")[0] + "tick,t_s,steps_1,steps_2,steps_3,"
                                     "pos_1,pos_2,pos_3\n"), "no ticks"),
    "missing header key": (lambda w: rehash("".join(l for l in w["steps"].read_text().splitlines(True)
                                                    if not l.startswith("# r_m:"))), "'r_m' is missing"),
    "wrong format": (lambda w: rehash(edit_header(w["steps"].read_text(), "format", "psr-steps/9")), "format"),
}


@pytest.mark.parametrize("command", ["replay", "check"])
@pytest.mark.parametrize("case", list(STEPS_ATTACKS))
def test_tampered_steps_file_is_refused(world, capsys, tmp_path, case, command):
    make, named = STEPS_ATTACKS[case]
    path = tmp_path / "attack.steps.csv"
    path.write_bytes(make(world).encode("utf-8"))
    before = snapshot(tmp_path)
    code, out, err = run([command, path, *world["rig"]], capsys)
    assert code == 1
    line = one_line(err)
    assert line.startswith(f"psr {command}: ") and re.search(named, line + out), (line, out[-400:])
    assert snapshot(tmp_path) == before


def gcode_with(world, old, new, count=1):
    return rehash(world["gcode"].read_text().replace(old, new, count), ";")


def _injected(world):
    lines = world["gcode"].read_text().split("\n")
    k = next(i for i, line in enumerate(lines) if line.startswith("G1 "))
    return rehash("\n".join(lines[:k] + ["G28"] + lines[k:]), ";")


def _slow_feed(world):
    lines = world["gcode"].read_text().split("\n")
    k = next(i for i, line in enumerate(lines) if line.startswith("G1 "))
    head, _, feed = lines[k].rpartition(" F")
    lines[k] = f"{head} F{float(feed) / 2:.6f}"
    return rehash("\n".join(lines), ";")


def _m203_low(world):
    text = world["gcode"].read_text()
    line = next(l for l in text.split("\n") if l.startswith("M203"))
    return rehash(text.replace(line, "M203 X1 Y1 Z1 ; max feed rate, mm/s"), ";")


def _m203_high(world):
    text = world["gcode"].read_text()
    line = next(l for l in text.split("\n") if l.startswith("M203"))
    return rehash(text.replace(line, "M203 X99000 Y99000 Z99000"), ";")


GCODE_ATTACKS = {
    "G28 injected, rehashed": (_injected, "not a command psr writes"),
    "feed halved, rehashed": (_slow_feed, "the file's timing is not the rig's"),
    "M203 below the moves, rehashed": (_m203_low, "G-code feed"),
    "M203 above the rig's limit, rehashed": (_m203_high, "above the rig's limit"),
    "a move edited": (lambda w: w["gcode"].read_text().replace("G1 X", "G1 X1", 1), "sha256 mismatch"),
    "a comment hides a second command": (lambda w: gcode_with(w, "G21 ; millimetres", "G21 M112"),
                                         "not the G21 psr writes"),
}


@pytest.mark.parametrize("case", list(GCODE_ATTACKS))
def test_tampered_gcode_is_refused(world, capsys, tmp_path, case):
    make, named = GCODE_ATTACKS[case]
    path = tmp_path / "attack.gcode"
    path.write_text(make(world))
    before = snapshot(tmp_path)
    code, out, err = run(["replay", path, *world["rig"]], capsys)
    assert code == 1
    line = one_line(err)
    assert named in line + out, (line, out[-400:])
    assert snapshot(tmp_path) == before


@pytest.mark.parametrize("target", ["/nonexistent/x.steps.csv", "DIR", "/dev/null"])
def test_replay_of_what_is_no_file(world, capsys, tmp_path, target):
    target = tmp_path if target == "DIR" else target
    code, _, err = run(["replay", target, *world["rig"]], capsys)
    assert code == 1 and str(target) in one_line(err)


def test_replay_reads_steps_and_gcode_and_compares_only_with_a_given_profile(world, capsys):
    for path in (world["steps"], world["gcode"]):
        code, out, err = run(["replay", path, "--profile", world["prof"], *world["rig"]], capsys)
        assert code == 0 and err == "", err
        assert "roll-pitch error max 0.0" in out
    code, out, _ = run(["replay", world["steps"], "--profile", world["prof"], "--tolerance-deg", "1e-9",
                        *world["rig"]], capsys)
    assert code == 1 and "tolerance" in out + _


def test_replay_never_opens_the_path_named_in_the_file(world, capsys, tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text("t_s,roll_deg,pitch_deg,heave_m\nTOP SECRET LINE\n")
    text = rehash(edit_header(world["steps"].read_text(), "source_profile", str(secret)))
    path = tmp_path / "x.steps.csv"
    path.write_text(text)
    os.utime(secret, (0, 0))
    code, out, err = run(["replay", path, *world["rig"]], capsys)
    assert code == 0 and "TOP SECRET" not in out + err
    assert os.stat(secret).st_atime == 0  # not even read


def test_a_steps_v1_file_is_read_with_a_warning(world, capsys, tmp_path):
    """The old format: its hash covers only the body; still read, its header flagged."""
    mf = motionfile.read(world["steps"])
    head = {k: v for k, v in mf.header.items() if k not in ("format", "eq14")}
    steps = np.diff(mf.pos, axis=0, prepend=np.zeros((1, 3), np.int64))
    body = ",".join(motionfile.STEPS_COLUMNS) + "\n" + "".join(
        f"{k},{k / 10:.4f}," + ",".join(map(str, steps[k])) + "," + ",".join(map(str, mf.pos[k])) + "\n"
        for k in range(len(mf.pos)))
    head["sha256"] = hashlib.sha256(body.encode()).hexdigest()
    text = "# format: psr-steps/1\n" + "".join(f"# {k}: {v if isinstance(v, str) else json.dumps(v)}\n"
                                                for k, v in head.items()) + body
    path = tmp_path / "old.steps.csv"
    path.write_text(text)
    with pytest.warns(UserWarning, match="unverified"):
        assert motionfile.read(path).verified is False
    code, out, err = run(["check", path, *world["rig"]], capsys)
    assert code == 0 and "unverified" in out.lower()
    # an old file's header can be edited unseen; its motion is still checked against the rig
    path.write_text(text.replace("# home_height_m: 0.1", "# home_height_m: 0.5"))
    code, _, err = run(["check", path, *world["rig"]], capsys)
    assert code == 1 and "made for another rig" in one_line(err)


# -- limits ----------------------------------------------------------------------------

LIMIT_KEYS = ["speed_mps", "acceleration_mps2", "ball_joint_margin_deg", "eq16_margin_deg", "spike_factor",
              "steps_per_tick", "rail_margin_m", "spike_floor_steps", "torque_safety_factor"]


@pytest.mark.parametrize("value", [float("nan"), float("inf"), -1.0])
@pytest.mark.parametrize("key", LIMIT_KEYS)
def test_a_limit_that_is_not_a_finite_number_in_range_is_refused(world, capsys, tmp_path, key, value):
    cfg = tmp_path / "config.yaml"
    config = {"rig": {"lookup_table": {"increments": 400}, "limits": {key: value}}}
    cfg.write_text(yaml.safe_dump(config))
    out = tmp_path / "x.steps.csv"
    before = snapshot(tmp_path)
    code, _, err = run(["export", world["prof"], "--out", out, "--config", cfg, "--table", world["table"]], capsys)
    assert code == 1 and key in one_line(err)
    assert snapshot(tmp_path) == before


@pytest.mark.parametrize("value", [float("nan"), float("inf"), 0.0])
def test_the_export_refuses_to_start_on_a_limit_planted_past_validation(solver, world, value, tmp_path):
    rig = solver.rig
    limits = Limits()
    object.__setattr__(limits, "speed_mps", value)  # a caller that bypasses every check
    object.__setattr__(rig, "limits", limits)
    try:
        with pytest.raises(ValueError, match="speed_mps"):
            export.export(solver, world["profile"], tmp_path / "x.steps.csv")
    finally:
        object.__setattr__(rig, "limits", Limits())
    assert not list(tmp_path.iterdir())


def test_speed_and_acceleration_are_measured_on_the_ticks(solver):
    """Smoothed derivatives hide a single fast tick; the controller runs it."""
    from psr.safety import Commanded, check_commanded

    up = np.round(1190 * np.sin(np.pi * np.arange(1, 24) / 24) ** 2)  # a smooth rise, peak 1.4875 m/s
    up[11] += 12
    up[12] -= 12  # a 1,202-step tick (1.5025 m/s at 8,000 steps/m and 10 Hz) between slower ones
    steps = np.concatenate([[0.0], up, np.zeros(5), -up, np.zeros(5)])
    pos = np.cumsum(np.repeat(steps[:, None], 3, axis=1), axis=0).astype(np.int64)
    cmd = Commanded.from_positions(solver.rig, pos)
    assert np.abs(cmd.smooth_speed_mps).max() < 1.5 < np.abs(cmd.tick_speed_mps).max()
    report, _, _ = check_commanded(solver.rig, cmd)
    speed = next(c for c in report.checks if c.name == "speed")
    assert not speed.ok and "1.502" in speed.first
    # a file that starts at 500 steps a tick from rest: 6.25 m/s^2 from tick 0 to tick 1
    jolt = np.concatenate([[0.0], np.full(10, 500.0), np.zeros(3), np.full(10, -500.0), np.zeros(3)])
    pos = np.cumsum(np.repeat(jolt[:, None], 3, axis=1), axis=0).astype(np.int64)
    cmd = Commanded.from_positions(solver.rig, pos)
    assert cmd.tick_accel_mps2[0, 0] == pytest.approx(6.25)
    accel = next(c for c in check_commanded(solver.rig, cmd)[0].checks if c.name == "acceleration")
    assert not accel.ok and accel.first.startswith("tick 0 ")


@pytest.mark.parametrize("tick_hz", [2.0, 10.0, 37.0])
def test_gcode_feed_and_acceleration_stay_within_its_own_m201_m203(solver, tick_hz, tmp_path):
    """Every G1's per-axis feed within the file's M203 and every change of feed within its M201."""
    rig = _rig_at(solver.rig, tick_hz=tick_hz, steps_per_m=8000.0)
    pos = _sine_positions(rig, 0.5 * rig.limits.speed_mps, seconds=6)
    header = motionfile.header_of(rig, 1, 1, len(pos), export.SafetyReport([export.Check("x", True, "")]), "")
    if abs(1000 / tick_hz - round(1000 / tick_hz)) > 1e-9:
        with pytest.raises(motionfile.MotionFileError, match="whole milliseconds"):
            motionfile.gcode_text(rig, pos, header)
        return
    path = tmp_path / "x.gcode"
    path.write_text(motionfile.gcode_text(rig, pos, header))
    mf = motionfile.read(path)
    np.testing.assert_array_equal(mf.pos, pos)
    m203 = float(next(l for l in path.read_text().split("\n") if l.startswith("M203")).split()[1][1:])
    dt = 1 / tick_hz
    for line in path.read_text().split("\n"):
        if line.startswith("G1 "):
            words = dict((w[0], float(w[1:])) for w in line.split()[1:])
            assert words["F"] / 60 <= np.sqrt(3) * m203 * (1 + 1e-9)
    checks = {c.name: c for c in motionfile.verify(path).report.checks}
    feed, accel = checks["G-code feed"], checks["G-code accel"]
    assert feed.ok and accel.ok, (feed, accel)
    assert np.abs(np.diff(pos, axis=0)).max() / 8 / dt <= m203


def _rig_at(rig, **changes):
    from dataclasses import replace

    return replace(rig, **changes)


def _sine_positions(rig, peak_speed_mps, seconds):
    t = np.arange(int(seconds * rig.tick_hz) + 1) / rig.tick_hz
    w = 2 * np.pi / seconds
    z = peak_speed_mps / w * (1 - np.cos(w * t)) / 2 * 2  # from home, up and back, at rest at both ends
    return np.rint(np.stack([z, 0.5 * z, 0.25 * z], 1) * rig.steps_per_m).astype(np.int64)


# -- input text never reaches the output as anything but data ---------------------------

HOSTILE = ["a\nG28\nM112\n", "x\r\nG28", "; M112", "\x00\x1b[2J", "\u2028G28", 'q" : 1, "z', "%s%n", "../../etc/passwd"]


@pytest.mark.parametrize("text", HOSTILE)
def test_hostile_strings_stay_data(solver, world, tmp_path, text):
    name = "p" + "".join(c if c.isalnum() else "_" for c in text) + ".csv"
    source = tmp_path / name
    profile = world["profile"]
    hostile = motion.Profile(profile.t_s, profile.roll_deg, profile.pitch_deg, profile.heave_m,
                             {"tick_hz": 10.0, "generator": text, "note": text, "units_note": [text, {"k": text}]})
    motion.write_profile(hostile, source)
    assert motion.read_profile(source).meta["note"] == text  # a round trip, as data
    out = {"steps": tmp_path / "x.steps.csv", "gcode": tmp_path / "x.gcode"}
    export.export(solver, motion.read_profile(source), out, source=text + str(source))
    for path in out.values():
        lines = path.read_text().split("\n")
        for line in lines:
            assert line.isascii() and "\r" not in line and "\x00" not in line
            if path.suffix == ".gcode" and line and not line.startswith(";"):
                assert line.split(";")[0].split()[0] in {"G21", "G90", "M92", "M201", "M203", "G92", "G1", "G4"}
        assert motionfile.verify(path, solver.rig).ok
        assert motionfile.read(path).header["source_profile"] == text + str(source)


def test_a_newline_in_the_profile_path_does_not_reach_the_gcode(world, capsys, tmp_path):
    src = tmp_path / "a\nG28\nM112\n.csv"
    src.write_bytes(world["prof"].read_bytes())
    out = tmp_path / "x.gcode"
    code, _, err = run(["export", src, "--out", out, "--format", "gcode", *world["rig"]], capsys)
    assert code == 0, err
    commands = [l.split(";")[0].strip() for l in out.read_text().split("\n") if not l.startswith(";")]
    assert "G28" not in commands and "M112" not in commands


def test_header_keys_that_are_not_plain_names_are_refused(world):
    with pytest.raises(files.FileError, match="plain name"):
        files.header_lines({"a\nG28": 1})
    p = world["profile"]
    with pytest.raises(ValueError, match="plain name"):
        motion.write_profile(motion.Profile(p.t_s, p.roll_deg, p.pitch_deg, p.heave_m, {"x: y\nG28": 1}),
                             world["dir"] / "never.csv")
    assert not (world["dir"] / "never.csv").exists()


# -- writes that cannot destroy --------------------------------------------------------

def _export_argv(world, out, *more):
    return ["export", world["prof"], "--out", out, *world["rig"], *more]


def test_out_naming_a_device_is_refused(world, capsys):
    before = os.stat("/dev/null")
    code, _, err = run(_export_argv(world, "/dev/null"), capsys)
    assert code == 1 and "/dev/null" in one_line(err) and "not a regular file" in err
    after = os.stat("/dev/null")
    assert after.st_rdev == before.st_rdev and not Path("/dev/null").is_file()


def test_out_naming_a_directory_is_refused_and_leaves_no_temp(world, capsys, tmp_path):
    target = tmp_path / "out"
    target.mkdir()
    before = snapshot(tmp_path)
    code, _, err = run(_export_argv(world, target), capsys)
    assert code == 1 and "directory" in one_line(err)
    assert snapshot(tmp_path) == before and not list(target.iterdir())


def test_a_symlink_at_the_target_is_refused(world, capsys, tmp_path):
    victim = tmp_path / "victim.txt"
    victim.write_text("precious\n")
    link = tmp_path / "x.steps.csv"
    link.symlink_to(victim)
    code, _, err = run(_export_argv(world, link), capsys)
    assert code == 1 and "symbolic link" in one_line(err)
    assert victim.read_text() == "precious\n" and link.is_symlink()


def test_a_symlink_planted_at_the_old_temp_name_is_not_followed(world, capsys, tmp_path):
    victim = tmp_path / "victim.txt"
    victim.write_text("precious\n")
    (tmp_path / ".x.steps.csv.tmp").symlink_to(victim)
    code, _, err = run(_export_argv(world, tmp_path / "x.steps.csv"), capsys)
    assert code == 0, err
    assert victim.read_text() == "precious\n"
    assert motionfile.verify(tmp_path / "x.steps.csv").ok


@pytest.mark.parametrize("which", ["prof", "cfg", "table"])
def test_an_output_that_is_one_of_the_inputs_is_refused(world, capsys, which):
    target = world[which]
    before = target.read_bytes()
    code, _, err = run(_export_argv(world, target), capsys)
    assert code == 1 and "input" in one_line(err) and str(target) in err
    assert target.read_bytes() == before


def test_table_never_overwrites_a_file_that_is_no_lookup_table(world, capsys, tmp_path):
    cfg = tmp_path / "config.yaml"
    cfg.write_bytes(world["cfg"].read_bytes())
    before = cfg.read_bytes()
    code, _, err = run(["inverse", "--roll", "1", "--pitch", "1", "--config", cfg, "--table", cfg], capsys)
    assert code == 1 and "not a psr lookup table" in one_line(err)
    assert cfg.read_bytes() == before
    other = tmp_path / "notes.npz"
    other.write_bytes(b"PK\x03\x04 not a table")
    code, _, err = run(["inverse", "--roll", "1", "--pitch", "1", "--config", world["cfg"], "--table", other], capsys)
    assert code == 1 and "not a psr lookup table" in one_line(err)
    assert other.read_bytes() == b"PK\x03\x04 not a table"


def test_two_writers_to_one_path_leave_one_whole_file(tmp_path):
    target = tmp_path / "x.txt"
    texts = [f"{k}\n" * 200_000 for k in range(6)]
    threads = [threading.Thread(target=files.atomic_write, args=(target, t)) for t in texts]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert target.read_text() in texts
    assert [p.name for p in tmp_path.iterdir()] == ["x.txt"]


def test_an_out_under_a_file_is_refused(world, capsys, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    code, _, err = run(_export_argv(world, blocker / "x.steps.csv"), capsys)
    assert code == 1 and str(blocker) in one_line(err)
    assert blocker.read_text() == "x"


def test_gcode_needs_a_tick_of_whole_milliseconds(solver, world, tmp_path):
    from dataclasses import replace

    odd = InverseSolver(replace(solver.rig, tick_hz=3.0), solver.table)
    with pytest.raises(motionfile.MotionFileError, match="whole milliseconds"):
        export.export(odd, world["profile"], tmp_path / "x.gcode", fmt="gcode")
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("signum, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_an_interrupted_export_writes_nothing(world, tmp_path, signum, status):
    """In a subprocess: the signal arrives while the export plans. It is sent from inside
    the plan, not by a timer: the compiled series inverse plans 3000 samples in less than
    the 0.3 s a timer waited, and its signal then came at the interpreter's exit."""
    t = np.arange(3000) / 10
    long = motion.Profile(t, 6 * np.sin(0.3 * t), 4 * np.sin(0.2 * t), 0.2 * np.sin(0.25 * t), {"tick_hz": 10.0})
    prof = tmp_path / "long.csv"
    motion.write_profile(long, prof)
    out = tmp_path / "long.steps.csv"
    code = (f"import os, sys\n"
            f"from psr.cli import main\n"
            f"import psr.export, psr.inverse\n"
            f"real = psr.export.plan\n"
            f"def plan(*a, **k):\n"
            f"    os.kill(os.getpid(), {int(signum)})\n"
            f"    return real(*a, **k)\n"
            f"psr.export.plan = plan\n"
            f"sys.exit(main(['export', {str(prof)!r}, '--out', {str(out)!r}, '--config', {str(world['cfg'])!r},"
            f" '--table', {str(world['table'])!r}]))\n")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert res.returncode == status, res.stderr[-500:]
    assert one_line(res.stderr) == "psr export: interrupted: nothing written"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["long.csv"]


def test_ipopt_swallowing_ctrl_c_still_interrupts(solver, monkeypatch):
    """IPOPT's own SIGINT handler turns Ctrl-C into a user-requested stop: psr treats it as one."""
    real = solver._nlp

    class Stopped:
        def __call__(self, **kw):
            return real(**kw)

        def stats(self):
            return {"return_status": "User_Requested_Stop", "success": False}

    monkeypatch.setattr(solver, "_nlp", Stopped())
    signals.clear()
    try:
        with pytest.raises(files.Interrupted):
            solver.exact(1.0, 1.0, 0.0)
        assert files.interrupted() == signal.SIGINT
        with pytest.raises(files.Interrupted):  # and nothing is written after it
            files.atomic_write(Path("/tmp/psr-never-written.txt"), "x")
    finally:
        signals.clear()  # the next test's writes are not interrupted
    assert not Path("/tmp/psr-never-written.txt").exists()


# -- one reach test --------------------------------------------------------------------

def test_interp_refuses_what_exact_refuses(solver):
    """Along rays out of the workspace: wherever the exact inverse refuses, so does the
    interpolation, and no interpolated answer breaks the ball-joint limit."""
    limit = solver.rig.design.ball_joint_limit_deg
    for bearing in np.radians([0, 60, 135, 200, 270, 330]):
        for radius in np.linspace(20, 45, 11):
            roll, pitch = radius * np.cos(bearing), 5 + radius * np.sin(bearing)
            try:
                solver.exact(roll, pitch, 0.0)
                exact_ok = True
            except OutOfReach:
                exact_ok = False
            try:
                res = solver.interpolated(roll, pitch, 0.0)
            except OutOfReach:
                continue
            assert exact_ok, (roll, pitch)
            from psr.forward import forward

            assert forward(solver.rig.design, res.heights_r).ball_joint_deg.max() <= limit


# -- torque ------------------------------------------------------------------------------

def test_a_payload_the_motors_cannot_hold_is_refused_and_nothing_written(solver, world, tmp_path):
    from dataclasses import replace

    from psr.dynamics import Masses

    heavy = InverseSolver(replace(solver.rig, masses=Masses(payload_kg=150.0)), solver.table)
    out = tmp_path / "heavy.steps.csv"
    with pytest.raises(export.UnsafeProfile) as info:
        export.export(heavy, world["profile"], out)
    torque = next(c for c in info.value.report.checks if c.name == "torque")
    assert not torque.ok and re.match(r"tick \d+ \(t = .* s file time\), slider \d: .* N m needed at .* N m available",
                                      torque.first)
    assert [c.name for c in info.value.report.checks if not c.ok] == ["torque"]
    assert not list(tmp_path.iterdir())
    # and a file written for the light payload is refused by the checker once the rig is heavy
    assert not motionfile.verify(world["steps"], heavy.rig).ok


def test_the_file_records_masses_and_motor_and_is_torque_checked_alone(world, tmp_path):
    v = motionfile.verify(world["steps"])  # no rig: the header's own masses and motor
    assert v.ok and any(c.name == "torque" and c.ok for c in v.report.checks)
    heavier = rehash(world["steps"].read_text().replace('"payload_kg": 15.0', '"payload_kg": 150.0'))
    path = tmp_path / "x.steps.csv"
    path.write_text(heavier)
    assert [c.name for c in motionfile.verify(path).report.checks if not c.ok] == ["torque"]


def test_a_calm_sea_profile_is_written_with_null_for_its_infinite_period(tmp_path):
    calm = motion.boat_profile(sea_state=0, duration_s=3, n=32, domain_m=200)
    motion.write_profile(calm, tmp_path / "calm.csv")
    assert motion.read_profile(tmp_path / "calm.csv").meta["peak_period_s"] is None


@pytest.mark.parametrize("roll", [1e308, -1e308, float("inf"), float("nan")])
def test_the_lookup_table_refuses_poses_beyond_any_workspace(solver, roll):
    from psr.lookup import OutOfTable

    with pytest.raises(OutOfTable):
        solver.table.nearest(roll, 0.0)
    with pytest.raises(OutOfReach):
        solver.interpolated(roll, 0.0, 0.0)


def test_a_heavy_payload_in_the_config_is_refused_by_check_and_export(world, capsys, tmp_path):
    cfg = tmp_path / "heavy.yaml"
    cfg.write_text(yaml.safe_dump({"rig": {"lookup_table": {"increments": 400}, "masses": {"payload_kg": 150.0}}}))
    rig = ["--config", cfg, "--table", world["table"]]
    code, out, err = run(["check", world["prof"], *rig], capsys)
    assert code == 1 and "FAIL  torque" in out and "torque" in one_line(err)
    code, out, err = run(["check", world["steps"], *rig], capsys)  # a file written for 15 kg
    assert code == 1 and "torque" in one_line(err)
    out_file = tmp_path / "x.steps.csv"
    code, _, err = run(["export", world["prof"], "--out", out_file, *rig], capsys)
    assert code == 1 and "torque" in one_line(err) and not out_file.exists()


# -- found by an adversarial review ---------------------------------------------------------

def _gcode_lines(world):
    return world["gcode"].read_text()[:-1].split("\n")


def _first_move(lines):
    return next(i for i, line in enumerate(lines) if line.startswith(("G1 ", "G4 ")))


def _m92_mid_file(world):  # every later move would step 4x as far on the firmware
    lines = _gcode_lines(world)
    k = _first_move(lines)
    lines = lines[:k] + ["M92 X32 Y32 Z32"] + lines[k:-1] + ["M92 X8 Y8 Z8", lines[-1]]
    return rehash("\n".join(lines) + "\n", ";")


def _forged_caps(world):  # header limits and M201/M203 raised together, hash recomputed
    text = world["gcode"].read_text()
    text = text.replace('"acceleration_mps2": 6.0', '"acceleration_mps2": 1000000.0')
    text = text.replace('"speed_mps": 1.5', '"speed_mps": 1000.0')
    for line in text.split("\n"):
        if line.startswith("M201"):
            text = text.replace(line, "M201 X1000000000 Y1000000000 Z1000000000")
        elif line.startswith("M203"):
            text = text.replace(line, "M203 X1000000 Y1000000 Z1000000")
    return rehash(text, ";")


def _hash_in_the_body(text):
    lines = text[:-1].split("\n")
    k = next(i for i, line in enumerate(lines) if line.startswith("# sha256:"))
    line = lines.pop(k)
    lines.insert(len(lines) // 2, line)
    return "\n".join(lines) + "\n"


def _leading_zeros(world):
    return rehash(re.sub(r"\n5,0\.500000,(-?\d+),", lambda m: f"\n5,0.500000,000{m.group(1)},",
                         world["steps"].read_text()))


def _no_hash_gcode(world):
    return "".join(l for l in _m92_mid_file(world).splitlines(True) if not l.startswith(("; format", "; sha256")))


def _unknown_key(world):
    return rehash(world["steps"].read_text().replace("# ticks:", "# note: " + "[" * 5000 + "]" * 5000 + "\n# ticks:"))


REVIEW_ATTACKS = {
    "M92 in mid-file, rehashed": ("gcode", _m92_mid_file, "once each, in that order"),
    "caps raised in header and file, rehashed": ("gcode", _forged_caps, "above the rig's limit"),
    "hash line moved into the body": ("steps", lambda w: _hash_in_the_body(w["steps"].read_text()),
                                      "not where psr writes it"),
    "G-code with its hash stripped": ("gcode", _no_hash_gcode, "without a hash is not read"),
    "leading zeros (octal to C), rehashed": ("steps", _leading_zeros, "not a whole number"),
    "an unknown, deeply nested header key": ("steps", _unknown_key, "not one psr writes"),
    "a tick rate of 10**400, rehashed": ("steps", lambda w: rehash(edit_header(w["steps"].read_text(), "tick_hz",
                                                                              10**400)), "finite number"),
    "a steps_per_tick of 10**400, rehashed": ("steps", lambda w: rehash(w["steps"].read_text().replace(
        '"steps_per_tick": 2000', '"steps_per_tick": 1' + "0" * 400)), "steps_per_tick"),
    "eq16 left out, rehashed": ("steps", lambda w: rehash("".join(l for l in w["steps"].read_text().splitlines(True)
                                                                  if not l.startswith("# eq16"))), "eq16_threshold"),
}


@pytest.mark.parametrize("command", ["check", "replay"])
@pytest.mark.parametrize("case", list(REVIEW_ATTACKS))
def test_review_attacks_are_refused(world, capsys, tmp_path, case, command):
    kind, make, named = REVIEW_ATTACKS[case]
    path = tmp_path / ("attack.gcode" if kind == "gcode" else "attack.steps.csv")
    path.write_text(make(world))
    before = snapshot(tmp_path)
    code, out, err = run([command, path, *world["rig"]], capsys)
    assert code == 1, out[-500:]
    assert named in one_line(err), err
    assert snapshot(tmp_path) == before


def test_a_fractional_millisecond_dwell_is_refused(world, capsys, tmp_path):
    """The writer refuses a 3 Hz G-code file; the reader refuses one made by hand."""
    cfg = tmp_path / "c3.yaml"
    cfg.write_text(yaml.safe_dump({"rig": {"lookup_table": {"increments": 400}, "tick_hz": 3,
                                           "limits": {"steps_per_tick": 5000}}}))
    text = edit_header(world["gcode"].read_text(), "tick_hz", 3.0, ";").replace("G4 P100", "G4 P333")
    path = tmp_path / "x.gcode"
    path.write_text(rehash(text, ";"))
    code, _, err = run(["check", path, "--config", cfg, "--table", world["table"]], capsys)
    assert code == 1 and "whole milliseconds" in one_line(err)


def test_a_motion_file_is_never_checked_against_its_own_header_alone(world, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # no config.yaml here
    for command in ("check", "replay"):
        code, _, err = run([command, world["steps"]], capsys)
        assert code == 2 and "--config" in one_line(err)


@pytest.mark.parametrize("command", [["replay", "STEPS", "--plot", "STEPS"], ["replay", "STEPS", "--profile", "PROF",
                                                                              "--plot", "PROF"]])
def test_plot_never_replaces_an_input(world, capsys, tmp_path, command):
    steps, prof = tmp_path / "m.steps.csv", tmp_path / "p.csv"
    steps.write_bytes(world["steps"].read_bytes())
    prof.write_bytes(world["prof"].read_bytes())
    before = snapshot(tmp_path)
    argv = [{"STEPS": steps, "PROF": prof}.get(a, a) for a in command]
    code, _, err = run([*argv, *world["rig"]], capsys)
    assert code == 1 and "input" in one_line(err)
    assert snapshot(tmp_path) == before


@pytest.mark.parametrize("what", ["config", "file"])
def test_a_fifo_is_refused_without_hanging(world, capsys, tmp_path, what):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    argv = (["check", world["steps"], "--config", fifo, "--table", world["table"]] if what == "config"
            else ["check", fifo, *world["rig"]])
    code, _, err = run(argv, capsys)
    assert code == 1 and "fifo" in one_line(err)


def test_a_very_short_motion_is_checked(solver, world, tmp_path):
    """Fewer ticks than the spike check's window."""
    from dataclasses import replace

    slow = InverseSolver(replace(solver.rig, tick_hz=1.0), solver.table)
    profile = motion.Profile(np.arange(2.0), np.zeros(2), np.array([0.0, 0.5]), np.zeros(2), {"tick_hz": 1.0})
    traj, report = export.plan(slow, profile)
    assert traj is not None and len(traj.t_s) < 11 and any(c.name == "spike" for c in report.checks)


@pytest.mark.parametrize("damage", ["negated roll", "short heights", "index past the rows", "no valid point"])
def test_a_lookup_table_with_the_right_header_and_wrong_arrays(solver, tmp_path, capsys, damage):
    import io as _io
    import zipfile

    good = tmp_path / "good.npz"
    solver.table.save(good)
    with np.load(good) as z:
        arrays = {k: z[k] for k in z.files}
    if damage == "negated roll":
        arrays["roll_deg"] = -arrays["roll_deg"]
    elif damage == "short heights":
        arrays["heights"] = arrays["heights"][:-1]
    elif damage == "index past the rows":
        arrays["index"] = np.where(arrays["index"] >= 0, arrays["index"] + 1, -1)
    else:
        arrays["valid"] = np.zeros_like(arrays["valid"])
    bad = tmp_path / "bad.npz"
    np.savez(bad, **arrays)
    assert zipfile.is_zipfile(bad) and _io
    cfg = tmp_path / "config.yaml"
    cfg.write_text(yaml.safe_dump(SMALL_RIG_CONFIG))
    code, out, err = run(["inverse", "--roll", "2", "--pitch", "1", "--method", "interp", "--config", cfg,
                          "--table", bad], capsys)
    if damage == "negated roll":  # a table that reads as one but is not this rig's: the interpolation misses
        assert code == 1 and "not this rig's" in one_line(err)
    else:  # refused on loading; as it is a psr table file, it is rebuilt in its place
        assert code == 0 and "heights" in out
        from psr import lookup

        lookup.load(bad)  # now whole


def test_the_rig_keeps_eq14_and_eq16_whatever_the_study_drops(world, tmp_path):
    from psr.config import load
    from psr.config import rig_from_config

    cfg = tmp_path / "c.yaml"
    cfg.write_text(yaml.safe_dump({"constraints": {"eq14": False, "eq16_threshold": -1.0}}))
    rig = rig_from_config(load(cfg))
    assert rig.constraints.eq14 and rig.constraints.eq16 == 0.45
    names = [c.name for c in motionfile.verify(world["steps"]).report.checks]
    assert "Eq. 14" in names and "Eq. 16" in names


def test_a_profile_whose_times_disagree_with_its_rate_is_refused(world, capsys, tmp_path):
    for header in ("", "# tick_hz: NaN\n"):
        src = tmp_path / "p1hz.csv"
        src.write_text(header + "t_s,roll_deg,pitch_deg,heave_m\n" + "".join(f"{k},{min(k, 20 - k) * 0.4},0,0\n"
                                                                             for k in range(21)))
        out = tmp_path / "o.steps.csv"
        code, _, err = run(["export", src, "--out", out, *world["rig"]], capsys)
        assert code == 1 and not out.exists()
        assert "tick" in one_line(err)


# -- found by a second adversarial review -------------------------------------------------

def _rows(step_s=0.1, n=20, roll=lambda k: 0.3 * (k % 5), columns=4):
    return "".join(f"{k * step_s:.6g},{roll(k)}" + ",0" * (columns - 2) + "\n" for k in range(n))


SECOND_REVIEW = {
    # name: (files to write, argv with {d} for the folder, exit status, what the one line names)
    "a YAML tag (octal through !!int)": ({"c.yaml": "rig: {lookup_table: {increments: 400}, motors: {microstepping: "
                                                    "!!int 012}}\n"},
                                         ["inverse", "--roll", "1", "--pitch", "1", "--config", "{d}/c.yaml"], 1,
                                         "YAML tag"),
    "a config nested 3000 deep": ({"c.yaml": "a: " + "[" * 3000 + "]" * 3000 + "\n"},
                                  ["inverse", "--roll", "1", "--pitch", "1", "--config", "{d}/c.yaml"], 1,
                                  "nested too deeply"),
    "an out ending in a slash": ({"keep": "precious\n"}, ["export", "{prof}", "--out", "{d}/keep/", "{rig}"], 1,
                                 "names a directory"),
    "an out that is the table to be built": ({}, ["export", "{prof}", "--out", "{d}/same.x", "--config", "{cfg}",
                                                  "--table", "{d}/same.x"], 1, "is an input"),
    "a time of 1e308 in an import": ({"p.csv": "t_s,roll_deg,pitch_deg,heave_m\n0,0,0,0\n1e308,0,0,0\n"},
                                     ["profile", "import", "{d}/p.csv", "--resample", "--out", "{d}/o.csv", "{rig}"], 1,
                                     "beyond any motion"),
    "a roll of 1e307 rad": ({"p.csv": "t_s,roll_rad,pitch_deg,heave_m\n0,0,0,0\n0.1,1e307,0,0\n"},
                            ["export", "{d}/p.csv", "--out", "{d}/o.csv", "{rig}"], 1, "beyond any motion"),
    "an IMU roll of 1e300": ({"imu.csv": "t_s,roll_deg,pitch_deg\n" + _rows(roll=lambda k: 1e300 * (k % 2), columns=3)},
                             ["compare-imu", "--profile", "{prof}", "--imu", "{d}/imu.csv"], 1, "beyond any motion"),
    "an IMU log that does not move": ({"imu.csv": "t_s,roll_deg,pitch_deg\n" + _rows(roll=lambda k: 1.0, columns=3)},
                                      ["compare-imu", "--profile", "{prof}", "--imu", "{d}/imu.csv"], 1,
                                      "does not move"),
    "a polygon vertex at 1e308": ({}, ["workspace", "--l", "1", "--d", "1", "--n", "10", "--polygon",
                                       "0,0 1,1 1e308,0"], 2, "--polygon"),
    "--tolerance-deg 1_0": ({}, ["replay", "{steps}", "--profile", "{prof}", "--tolerance-deg", "1_0", "{rig}"], 2,
                            "--tolerance-deg"),
    "--payload-kg in Arabic-Indic digits": ({}, ["forces", "{prof}", "--payload-kg", "\u0661", "{rig}"], 2,
                                            "--payload-kg"),
    "--plot in a format there is none of": ({}, ["replay", "{steps}", "--profile", "{prof}", "--plot", "{d}/r.txt",
                                                 "{rig}"], 2, "--plot"),
    "a form feed before a bad cell": ({"p.csv": "t_s,roll_deg,pitch_deg,heave_m\n0,0,0,0\x0c\n0.1,0,0,0\n"
                                                "0.2,0x1,0,0\n"},
                                      ["export", "{d}/p.csv", "--out", "{d}/o.csv", "{rig}"], 1, "line 4,"),
    "an import at another declared rate": ({"p.csv": "# tick_hz: 20\nt_s,roll_deg,pitch_deg,heave_m\n" + _rows()},
                                           ["profile", "import", "{d}/p.csv", "--out", "{d}/o.csv", "{rig}"], 1,
                                           "20 Hz"),
    "a column unit against the units header": ({"p.csv": '# units: {"t": "ms"}\nt_s,roll_deg,pitch_deg,heave_m\n'
                                                         + _rows()},
                                               ["profile", "import", "{d}/p.csv", "--out", "{d}/o.csv", "{rig}"], 1,
                                               "keep one"),
    "profile names that differ in case": ({"c.yaml": "profiles: {boat: {generator: boat}, BOAT: {generator: boat}}\n"},
                                          ["inverse", "--roll", "1", "--pitch", "1", "--config", "{d}/c.yaml"], 1,
                                          "differ only in case"),
}


@pytest.mark.parametrize("case", list(SECOND_REVIEW))
def test_second_review_inputs_are_refused(world, capsys, tmp_path, case):
    contents, argv, status, named = SECOND_REVIEW[case]
    for name, text in contents.items():
        (tmp_path / name).write_text(text)
    before = snapshot(tmp_path)
    subs = {"{d}": str(tmp_path), "{prof}": str(world["prof"]), "{steps}": str(world["steps"]),
            "{cfg}": str(world["cfg"])}
    args = []
    for a in argv:
        if a == "{rig}":
            args += world["rig"]
            continue
        for k, v in subs.items():
            a = a.replace(k, v)
        args.append(a)
    code, _, err = run(args, capsys)
    assert code == status, err
    assert named in one_line(err), err
    assert snapshot(tmp_path) == before


def test_a_bom_is_no_part_of_the_first_column_name(world, capsys, tmp_path):
    src = tmp_path / "bom.csv"
    src.write_bytes(b"\xef\xbb\xbf" + b"t_s,roll_deg,pitch_deg,heave_m\n" + _rows().encode())
    code, _, err = run(["profile", "import", src, "--out", tmp_path / "o.csv", *world["rig"]], capsys)
    assert code == 0, err


def test_gcode_with_a_tab_for_a_space_is_refused(world, capsys, tmp_path):
    path = tmp_path / "x.gcode"
    path.write_text(gcode_with(world, "G1 X", "G1\tX"))
    code, _, err = run(["check", path, *world["rig"]], capsys)
    assert code == 1 and "single spaces" in one_line(err)


def test_size_writes_into_an_existing_folder(capsys, tmp_path, monkeypatch):
    """psr size's --out is a folder: the output checks vet the files in it, not the folder."""
    monkeypatch.chdir(Path(__file__).resolve().parents[1])  # the project's config.yaml
    out = tmp_path / "sized"
    out.mkdir()
    code, _, err = run(["size", "--sea-state", "3", "--payload-kg", "10", "--duration", "20", "--n", "32",
                        "--domain", "200", "--max-rail-m", "0.3", "--out", out], capsys)
    assert code == 1 and "directory" not in one_line(err) and "rail" in err
