"""Hostile review round 2 of the export (/tmp/attack2), fixed in round 5: the steps
reader's block check at a block's last cell, a file with no profile ticks, the commands'
own lookup-table cache (a damaged or untrusted file), the hash line as the header's last,
``--json`` on a refusal, and an over-long import named. Each case is an attack first: it
failed before its fix."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from psr import cli, lookup, motionfile

from helpers import one_line, rehash, run  # the world fixture: conftest.py


def _lines(world):
    return world["steps"].read_text()[:-1].split("\n")


def _write(path, lines) -> str:
    path.write_text(rehash("\n".join(lines) + "\n"))
    return str(path)


# -- 3. a '-' inside a block's last cell --------------------------------------------------

@pytest.mark.parametrize("cell", ["1-1", "0-", "-0-1"])
def test_minus_inside_the_last_cell_is_refused_in_one_line(world, capsys, tmp_path, cell):
    """r2 #3: '1-1' in pos_3 of the last line gave 'internal error: IndexError'."""
    lines = _lines(world)
    last = lines[-1].split(",")
    lines[-1] = ",".join(last[:7] + [cell])
    path = _write(tmp_path / "m.steps.csv", lines)
    code, out, err = run(["check", path, *world["rig"]], capsys)
    line = one_line(err)
    assert code == 1 and "internal error" not in line, line
    assert f"line {len(lines)}, column pos_3" in line and "not a whole number" in line, line


# -- 4. a file with no profile ticks ------------------------------------------------------

def _one_tick(world, tmp_path):
    lines = _lines(world)
    k = next(i for i, line in enumerate(lines) if line.startswith("tick,"))
    head = [f"# lead_in_ticks: 1" if l.startswith("# lead_in_ticks:") else
            "# lead_out_ticks: 0" if l.startswith("# lead_out_ticks:") else
            "# ticks: 1" if l.startswith("# ticks:") else l for l in lines[:k + 1]]
    return _write(tmp_path / "t1.steps.csv", head + [lines[k + 1]])


@pytest.mark.parametrize("command", ["check", "replay"])
def test_a_file_with_no_profile_ticks_is_refused(world, capsys, tmp_path, command):
    """r2 #4: one tick (lead-in 1, lead-out 0): check called it safe, replay raised IndexError."""
    path = _one_tick(world, tmp_path)
    code, out, err = run([command, path, *world["rig"]], capsys)
    line = one_line(err)
    assert code == 1 and "internal error" not in line, line
    assert "no profile ticks" in line and "t1.steps.csv" in line, line


def test_the_writer_refuses_a_file_with_no_profile_ticks(solver):
    from psr.safety import SafetyReport

    with pytest.raises(ValueError, match="no profile ticks"):
        motionfile.header_of(solver.rig, 1, 0, 1, SafetyReport([]), "p.csv")


# -- 6, 7. the commands' cached lookup table ----------------------------------------------

@pytest.fixture
def cache(world, solver, tmp_path, monkeypatch):
    """A private cache with the world's table where the commands look for it; builds
    counted (and made instant: the world's table)."""
    monkeypatch.chdir(tmp_path)  # no workflow table here
    monkeypatch.setenv("PSR_CACHE_DIR", str(tmp_path / "cache"))
    os.makedirs(tmp_path / "cache", mode=0o700)
    builds = []
    monkeypatch.setattr(lookup, "build", lambda rig: builds.append(rig) or solver.table)
    path = cli.cached_table_path(solver.rig)
    solver.table.save(path)
    os.chmod(path, 0o600)
    return {"path": path, "builds": builds, "argv": ["inverse", "--roll", "1", "--pitch", "1", "--heave", "0",
                                                       "--config", str(world["cfg"])]}


def test_a_truncated_cached_table_is_rebuilt_with_a_warning(cache, capsys):
    """r2 #6: a cut cache file blocked every command with 'name a new --table file'."""
    path = cache["path"]
    path.write_bytes(path.read_bytes()[:1000])
    code, out, err = run(cache["argv"], capsys)
    assert code == 0, err
    line = one_line(err)
    assert str(path) in line and "rebuilt" in line and "--table" not in line, line
    assert len(cache["builds"]) == 1 and lookup.is_table(path)
    code, out, err = run(cache["argv"], capsys)  # and kept: no second build
    assert code == 0 and err == "" and len(cache["builds"]) == 1, err


def test_a_cached_table_writable_by_others_is_not_used(cache, capsys):
    """r2 #7: a mode-666 table in the private cache was used without a word."""
    path = cache["path"]
    os.chmod(path, 0o666)
    code, out, err = run(cache["argv"], capsys)
    assert code == 0, err
    line = one_line(err)
    assert str(path) in line and "writable by" in line and "delete it" in line, line
    assert len(cache["builds"]) == 1  # built privately, the file left for its owner
    assert oct(os.stat(path).st_mode & 0o777) == "0o666"


def test_a_cached_table_that_is_a_symlink_is_not_used(cache, capsys, tmp_path):
    path = cache["path"]
    planted = tmp_path / "pub.npz"
    os.replace(path, planted)
    os.symlink(planted, path)
    code, out, err = run(cache["argv"], capsys)
    assert code == 0, err
    line = one_line(err)
    assert str(path) in line and "symbolic link" in line, line
    assert len(cache["builds"]) == 1 and path.is_symlink()


def test_a_sound_cached_table_is_used_silently(cache, capsys):
    code, out, err = run(cache["argv"], capsys)
    assert code == 0 and err == "" and cache["builds"] == [], err


# -- 8. nothing of the header after the hash line ----------------------------------------

def test_a_header_line_after_a_blank_after_the_hash_is_refused(world, tmp_path):
    """r2 #8: '# sha256: ...', a blank line, '# lead_in_ticks: 28' was read as valid."""
    lines = _lines(world)
    k = next(i for i, line in enumerate(lines) if line.startswith("# sha256:"))
    moved = next(i for i, line in enumerate(lines) if line.startswith("# lead_in_ticks:"))
    edited = lines[:moved] + lines[moved + 1:k + 1] + ["", lines[moved]] + lines[k + 1:]
    path = tmp_path / "after.steps.csv"
    path.write_text(rehash("\n".join(edited) + "\n"))
    with pytest.raises(motionfile.MotionFileError, match="the sha256 line is not where psr writes it"):
        motionfile.read(path)


def test_a_gcode_header_line_after_a_blank_after_the_hash_is_refused(world, tmp_path):
    lines = world["gcode"].read_text()[:-1].split("\n")
    k = next(i for i, line in enumerate(lines) if line.startswith("; sha256:"))
    moved = next(i for i, line in enumerate(lines) if line.startswith("; lead_in_ticks:"))
    edited = lines[:moved] + lines[moved + 1:k + 1] + ["", lines[moved]] + lines[k + 1:]
    path = tmp_path / "after.gcode"
    path.write_text(rehash("\n".join(edited) + "\n", ";"))
    with pytest.raises(motionfile.MotionFileError, match="the sha256 line is not where psr writes it"):
        motionfile.read(path)


# -- 9. --json: one JSON object on stdout, a refusal included ----------------------------

@pytest.mark.parametrize("command", ["check", "replay"])
def test_json_refusal_is_one_object_on_stdout(world, capsys, tmp_path, command):
    """r2 #9: a refused file left stdout empty under --json."""
    lines = _lines(world)
    lines[-2] = lines[-2].replace(",", ",0", 1)  # a leading zero in the tick
    path = _write(tmp_path / "bad.steps.csv", lines)
    code, out, err = run([command, path, "--json", *world["rig"]], capsys)
    line = one_line(err)
    assert code == 1
    got = json.loads(out)
    assert got["ok"] is False and got["error"] in line and "bad.steps.csv" in got["error"], (out, line)


def test_json_refusal_of_export(world, capsys, tmp_path):
    bad = tmp_path / "bad.profile.csv"
    bad.write_text("t_s,roll_deg,pitch_deg,heave_m\n0,0,0,0\n0.1,x,0,0\n")
    code, out, err = run(["export", bad, "--out", tmp_path / "o.steps.csv", "--json", *world["rig"]], capsys)
    line = one_line(err)
    got = json.loads(out)
    assert code == 1 and got == {"ok": False, "error": got["error"]} and "bad.profile.csv" in got["error"], line


def test_forces_json_has_no_nan(world, capsys, monkeypatch):
    """forces --json wrote a bare json.dumps: a NaN margin printed NaN (not JSON)."""
    from psr import export

    real = export.forces

    def with_nan(solver, profile):
        f = real(solver, profile)
        object.__setattr__(f, "peak_power_w", np.full(3, np.nan))  # frozen: as a failed solve would leave it
        return f

    monkeypatch.setattr(export, "forces", with_nan)
    code, out, err = run(["forces", world["prof"], "--json", *world["rig"]], capsys)
    json.loads(out, parse_constant=lambda name: pytest.fail(f"{name} in the JSON"))
    assert json.loads(out)["peak_power_W"] == [None, None, None]


# -- 10. an over-long import names its file -----------------------------------------------

def test_an_over_long_import_names_the_file(world, capsys, tmp_path, monkeypatch):
    """r2 #10: 'the profile is 200,001 samples ...' named no file. With the plan's estimate
    of before (1 ms a sample): at today's 20 us no import psr holds is refused."""
    monkeypatch.setattr("psr.profile.PLAN_S_PER_SAMPLE", 1e-3)
    src = tmp_path / "long_source.csv"
    n = 40_001
    t = np.arange(n) / 10
    src.write_text("t_s,roll_deg,pitch_deg,heave_m\n" + "".join(f"{x:.1f},0,0,0\n" for x in t))
    code, out, err = run(["profile", "import", src, "--out", tmp_path / "o.csv", *world["rig"]], capsys)
    line = one_line(err)
    assert code == 1 and "long_source.csv" in line and "40,001 samples" in line, line
