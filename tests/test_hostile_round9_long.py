"""Hostile review, round 9: the long-file export (issue 22, item 10). Each test is an
attack that broke the branch it was written against, kept so that it stays fixed."""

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
