"""Hostile review of the long-run export (round 7): the block-formatted steps body,
the plain profile reader, the series check in blocks. Each test is a case that came
out differently from the per-tick / line-by-line code it replaced (main)."""

import numpy as np
import pytest

from psr import motionfile


@pytest.mark.parametrize("tick_hz", [5e-324, 1e-310])
def test_the_block_formatted_rows_take_a_rate_whose_tick_has_no_finite_microseconds(tick_hz):
    """A rate so slow that 1e6 / tick_hz overflows to infinity (a subnormal rate, which
    psr.profile's (0, 1000] Hz range admits): the per-tick format wrote its rows (t_s
    'inf' after tick 0); the block format's integer-microsecond test rounded infinity
    and raised OverflowError out of steps_text."""
    pos = np.array([[0, 0, 0], [1, 2, 3], [0, 0, 0]], np.int64)
    steps = np.diff(pos, axis=0, prepend=np.zeros((1, 3), np.int64))
    want = "".join(f"{k},{k / tick_hz:.6f},{s[0]},{s[1]},{s[2]},{p[0]},{p[1]},{p[2]}\n"
                   for k, (s, p) in enumerate(zip(steps.tolist(), pos.tolist())))
    assert motionfile.steps.steps_rows(pos, steps, 0, tick_hz) == want
