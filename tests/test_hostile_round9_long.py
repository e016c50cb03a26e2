"""Hostile review, round 9: the long-file export (issue 22, item 10). Each test is an
attack that broke the branch it was written against, kept so that it stays fixed."""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from psr import export
from psr.profile import Profile


def _gentle(n=120, tick_hz=None):
    """A slow roll of ``n`` samples at the rig's tick rate: safe by a wide margin."""
    t = np.arange(n) / tick_hz
    return Profile(t, 2.0 * np.sin(2 * np.pi * 0.2 * t), np.zeros(n), np.zeros(n), meta={"tick_hz": tick_hz})


def test_read_back_catches_a_writer_that_moves_the_checked_positions(solver, tmp_path, monkeypatch):
    """The read-back exists to catch a writer bug. It now reuses the plan's checks when
    the file holds "the positions the plan checked", compared with the trajectory's own
    array: a writer that changes that array in place (a spike, written faithfully) made
    the file and the array agree, and the unsafe file passed on the plan's checks of the
    positions as they were."""
    steps_text = export.FORMATS["steps"]

    def buggy(rig, pos, header):
        pos[len(pos) // 2] += 40  # a jump of 40 steps and back: the spike check's to fail
        return steps_text(rig, pos, header)

    monkeypatch.setitem(export.FORMATS, "steps", buggy)
    out = tmp_path / "m.steps.csv"
    with pytest.raises(export.UnsafeProfile):
        export.export(solver, _gentle(tick_hz=solver.rig.tick_hz), out)
    assert not out.exists()


def test_a_short_profile_is_read_without_pandas(tmp_path):
    """pandas' C reader is for long bodies; importing it to read a profile of ten lines
    made `psr check` of a short profile 0.2-0.3 s slower and 32 MB larger (peak RSS,
    /usr/bin/time) than before. The values are Python's float()'s either way."""
    import subprocess
    import sys

    path = tmp_path / "p.csv"
    path.write_text("# tick_hz: 10\nt_s,roll_deg,pitch_deg,heave_m\n"
                    + "".join(f"{k / 10:g},{k * 0.1:.17g},-0,1e-5\n" for k in range(10)))
    code = ("import sys; from psr import profile; p = profile.read_profile(sys.argv[1]); "
            "print('pandas' in sys.modules, p.roll_deg[3].hex(), str(p.pitch_deg[0]))")
    out = subprocess.run([sys.executable, "-c", code, str(path)], capture_output=True, text=True, check=True,
                         env={**__import__("os").environ, "PYTHONPATH": str(Path(__file__).parents[1])})
    assert out.stdout.split() == ["False", float(f"{3 * 0.1:.17g}").hex(), "-0.0"]


def test_positions_digest_tells_apart_what_array_equal_does(solver):
    """The read-back's fingerprint of the checked positions and rig: equal only for the
    same whole steps and rig; positions of another type (a reader that gave floats) never
    match, as truncating them to whole steps could."""
    from psr.safety import positions_digest

    rig = solver.rig
    pos = np.array([[0, 0, 0], [3, -2, 7], [5, 1, 9]], np.int64)
    digest = positions_digest(pos, rig)
    assert digest == positions_digest(pos.copy(), rig)
    moved = pos.copy()
    moved[1, 2] += 1
    for other in (pos + 0.25, pos.astype(np.int32), pos[:, ::-1], pos.reshape(9, 1), moved):
        assert positions_digest(other, rig) != digest
    assert positions_digest(pos, replace(rig, tick_hz=20.0)) != digest


def test_read_back_against_another_rig_measures_again(solver, tmp_path):
    """The plan's checks are of the positions against the plan's rig: a read-back asked
    for another rig (the same geometry, stricter limits) took them all the same, and a
    file that rig must not run passed its read-back."""
    rig = solver.rig
    traj, report = export.plan(solver, _gentle(tick_hz=rig.tick_hz), commanded=False)
    assert report.ok
    text = export.texts(solver, traj, report)["steps"]
    strict = replace(rig, limits=replace(rig.limits, speed_mps=0.001))
    with pytest.raises(export.UnsafeProfile, match="speed"):
        export.read_back(text, strict, tmp_path / "m.steps.csv", checked=(traj.checked_digest, traj.checks))
    with pytest.raises(export.UnsafeProfile, match="speed"):  # the positions themselves, as the API allows
        export.read_back(text, strict, tmp_path / "m.steps.csv", checked=(traj.pos, traj.checks))
    export.read_back(text, rig, tmp_path / "m.steps.csv", checked=(traj.checked_digest, traj.checks))
