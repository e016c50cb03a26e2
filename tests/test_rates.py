"""The rates rule and the export's margin rule, each written once (psr.rates, psr.safety):
what the checks, the torque check's forces and sizing all measure with."""

import math

import numpy as np
import pytest

from psr import rates, safety

TICK_HZ = 10.0


@pytest.fixture
def heights():
    """A slider motion with speed and acceleration in every tick: (N, 3) metres."""
    t = np.arange(60) / TICK_HZ
    return np.stack([0.3 * np.sin(t), 0.2 * np.sin(2.1 * t + 0.4), 0.1 * t**2], axis=1) + 1.5


def test_the_smoothed_rates_are_fourth_order_and_exact_on_a_cubic():
    """Fourth-order central differences are exact on a cubic away from the held ends."""
    t = np.arange(40) / TICK_HZ
    x = (2 * t**3 - t**2 + 0.5 * t)[:, None]
    v, a = rates.central_differences(x, 1 / TICK_HZ)
    inner = slice(2, -2)
    np.testing.assert_allclose(v[inner, 0], (6 * t**2 - 2 * t + 0.5)[inner], rtol=0, atol=1e-9)
    np.testing.assert_allclose(a[inner, 0], (12 * t - 2)[inner], rtol=0, atol=1e-9)


def test_the_per_tick_rates_are_the_steps_as_the_controller_runs_them(heights):
    """Speed: each tick's move x rate; acceleration: the change to the next tick's speed
    x rate, at rest after the last tick (the file ends at home)."""
    moved = np.diff(heights, axis=0, prepend=heights[:1])
    speed, accel = rates.tick_rates(moved, TICK_HZ)
    assert np.array_equal(speed, moved * TICK_HZ)
    assert np.array_equal(accel[:-1], np.diff(speed, axis=0) * TICK_HZ)
    assert np.array_equal(accel[-1], -speed[-1] * TICK_HZ)


def test_slider_rates_are_the_per_tick_and_smoothed_rates_bit_for_bit(heights):
    """Sizing measured with its own copy: np.diff of the heights x rate, then of the speeds
    x rate, and central differences; the interior it reads is the same to the bit."""
    r = rates.slider_rates(heights, TICK_HZ)
    v_t = np.diff(heights, axis=0, prepend=heights[:1]) * TICK_HZ
    a_t = np.diff(v_t, axis=0, append=v_t[-1:]) * TICK_HZ
    v_s, a_s = rates.central_differences(heights, 1.0 / TICK_HZ)
    inner = slice(3, len(heights) - 3)
    for got, want in ((r.tick_speed, v_t), (r.tick_accel, a_t), (r.smooth_speed, v_s), (r.smooth_accel, a_s)):
        assert np.array_equal(got[inner], want[inner])


def test_the_checks_measure_the_worse_of_the_two(heights):
    r = rates.slider_rates(heights, TICK_HZ)
    for rule, tick, smooth in ((r.speed, r.tick_speed, r.smooth_speed), (r.accel, r.tick_accel, r.smooth_accel)):
        assert np.array_equal(np.abs(rule), np.maximum(np.abs(tick), np.abs(smooth)))
        assert np.all((rule == tick) | (rule == smooth))  # a measurement, with its sign
    assert safety.worse is rates.worse  # safety's name for it is the one rule


@pytest.mark.parametrize("eq16", [0.45, 0.9999, None])
def test_the_export_margin_rule(eq16):
    """The ball joint to its limit less its margin; each arm's angle to the platform at
    least asin(eq16) plus its margin, in degrees and as a threshold on the sine."""
    m = safety.export_margins(30.0, eq16, 1.0, 1.0)
    assert m.ball_joint_deg == 29.0
    if eq16 is None:
        assert m.eq16_floor_deg is None and m.eq16 is None
        return
    assert m.eq16_floor_deg == math.degrees(math.asin(eq16)) + 1.0
    assert m.eq16 == math.sin(min(math.pi / 2, math.asin(eq16) + math.radians(1.0)))
    if m.eq16_floor_deg < 90:  # the same angle both ways
        assert math.isclose(math.sin(math.radians(m.eq16_floor_deg)), m.eq16, rel_tol=1e-12)
    else:  # no arm stands beyond the platform's normal: the threshold stops at 1
        assert m.eq16 == 1.0
