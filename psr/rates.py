"""Slider speeds and accelerations from positions at a tick rate (docs/export.md).

Two measurements of the same motion, and the rule that joins them: per tick, as the
controller runs the ticks (the steps of a tick spread evenly over it, so the speed
changes between ticks), and smoothed, by the paper's fourth-order central differences.
The speed and acceleration checks (:mod:`psr.safety`), the forces of the torque check
(:func:`psr.safety.commanded_forces`) and sizing all measure with these functions, and
each takes, per tick and slider, the worse of the two (:func:`worse`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def central_differences(x: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """First and second derivatives by fourth-order central differences (the paper's
    method), along axis 0; the series is held at rest beyond its ends (it starts and ends
    at home)."""
    p = np.concatenate([x[:1], x[:1], x, x[-1:], x[-1:]])
    first = (-p[4:] + 8 * p[3:-1] - 8 * p[1:-3] + p[:-4]) / (12 * dt)
    second = (-p[4:] + 16 * p[3:-1] - 30 * p[2:-2] + 16 * p[1:-3] - p[:-4]) / (12 * dt**2)
    return first, second


def tick_rates(moved: np.ndarray, tick_hz: float) -> tuple[np.ndarray, np.ndarray]:
    """Speed and acceleration as the controller runs the ticks, (N, ...) each.

    ``moved[k]`` is the distance tick k moves (from the position after tick k - 1): its
    speed is ``moved[k] x tick_hz``, and the acceleration of tick k is the change to the
    next tick's speed x ``tick_hz``; the motion is at rest after its last tick.
    """
    speed = moved * tick_hz
    after = np.concatenate([speed[1:], np.zeros((1,) + speed.shape[1:])])
    return speed, (after - speed) * tick_hz


def worse(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Per entry, whichever of two signed measurements has the larger magnitude."""
    return np.where(np.abs(a) >= np.abs(b), a, b)


@dataclass
class Rates:
    """Per-tick and smoothed speeds and accelerations of one motion, (N, ...) each, in the
    unit of its positions per second (and per second squared)."""

    tick_speed: np.ndarray
    tick_accel: np.ndarray
    smooth_speed: np.ndarray
    smooth_accel: np.ndarray

    @property
    def speed(self) -> np.ndarray:
        """The speed the speed check measures: per tick or smoothed, whichever is larger."""
        return worse(self.tick_speed, self.smooth_speed)

    @property
    def accel(self) -> np.ndarray:
        """The acceleration the acceleration check measures: tick to tick or smoothed,
        whichever is larger."""
        return worse(self.tick_accel, self.smooth_accel)


def slider_rates(positions: np.ndarray, tick_hz: float, moved: np.ndarray | None = None) -> Rates:
    """Per-tick (:func:`tick_rates`) and smoothed (:func:`central_differences`) rates of
    positions sampled once a tick, along axis 0.

    Parameters
    ----------
    positions : ndarray (N, ...)
        Positions after every tick (e.g. slider heights, metres).
    tick_hz : float
        Ticks per second.
    moved : ndarray (N, ...), optional
        The distance each tick moves, where the caller has it exactly (whole steps over
        steps per metre); by default the differences of ``positions``, the first tick
        starting at rest where ``positions`` starts.
    """
    if moved is None:
        moved = np.diff(positions, axis=0, prepend=positions[:1])
    tick_speed, tick_accel = tick_rates(moved, tick_hz)
    smooth_speed, smooth_accel = central_differences(positions, 1.0 / tick_hz)
    return Rates(tick_speed, tick_accel, smooth_speed, smooth_accel)


#: Knots either side whose second differences set the spline's acceleration at a knot
#: (the exact inverse of the spline's tridiagonal system decays as 0.268 per knot: at 8,
#: the rest is below 1e-5 of it). A fixed reach keeps the measurement local: a file checked
#: block by block gets the same figures as all at once.
SPLINE_REACH = 8
_R = math.sqrt(3.0) - 2.0  # the decay: the root of z^2 + 4 z + 1 inside the unit circle
_G = _R ** np.abs(np.arange(-SPLINE_REACH, SPLINE_REACH + 1))
_G = _G / (6.0 * _G.sum())  # 6 x the weights add up to 1: a constant acceleration is kept
#: The part of the tick either side whose extremes each tick takes: half, so that every
#: instant is its nearest tick's (a whole tick would pair the speed of one neighbour with
#: the acceleration of the other: 15 % above the forces of a fast profile).
SPLINE_SPAN = 0.5


#: Ticks measured at a time: the temporaries stay bounded however long the motion (each
#: tick's figures read SPLINE_REACH + 2 ticks either side, so the pieces join exactly).
SPLINE_BLOCK = 8192


def spline_rates(positions: np.ndarray, tick_hz: float) -> tuple[np.ndarray, np.ndarray]:
    """The extreme speed and acceleration, per tick, of the cubic spline through positions
    sampled once a tick (held at rest beyond the ends), along axis 0: at tick k the signed
    value of largest magnitude within half a tick either side. A smooth path through the
    same positions moves between the ticks too: the forces are bounded by its extremes,
    not only by difference estimates at the ticks (issue 27: by up to 0.75 %).

    Returns (speed, acceleration), (N, ...) each, in the unit of the positions per second
    (and per second squared).
    """
    x = np.asarray(positions, dtype=float)
    n, reach = len(x), SPLINE_REACH + 2
    if n <= SPLINE_BLOCK:
        return _spline_rates(x, tick_hz)
    v, a = np.empty_like(x), np.empty_like(x)
    for lo in range(0, n, SPLINE_BLOCK):
        hi = min(n, lo + SPLINE_BLOCK)
        start = max(0, lo - reach)  # a piece held at rest beyond its ends only at the motion's own
        pv, pa = _spline_rates(x[start:min(n, hi + reach)], tick_hz)
        v[lo:hi], a[lo:hi] = pv[lo - start:hi - start], pa[lo - start:hi - start]
    return v, a


def _spline_rates(x: np.ndarray, tick_hz: float) -> tuple[np.ndarray, np.ndarray]:
    h = 1.0 / tick_hz
    pad = SPLINE_REACH + 2
    p = np.concatenate([np.repeat(x[:1], pad, axis=0), x, np.repeat(x[-1:], pad, axis=0)])
    d2 = p[2:] - 2 * p[1:-1] + p[:-2]  # d2[i]: the second difference at knot i + 1 of p
    n = len(x)
    # the spline's acceleration at knots pad - 1 .. pad + n of p (ticks -1 .. n)
    m = sum(_G[j] * d2[j:j + n + 2] for j in range(2 * SPLINE_REACH + 1)) * 6.0 / h**2
    slope = (p[pad:pad + n + 1] - p[pad - 1:pad + n]) / h  # each interval from tick k - 1 to k, k = 0 .. n

    def speed(left, right, k, tau):  # the speed at tau (0..1) of the interval between knots left, right
        return slope[k] - h * (2 * left + right) / 6 + left * tau * h + (right - left) * tau**2 * h / 2

    def vertex(left, right, lo, hi):  # where the speed turns, within [lo, hi] of the interval
        with np.errstate(divide="ignore", invalid="ignore"):
            tau = np.where(left != right, left / (left - right), lo)
        return np.clip(np.nan_to_num(tau, nan=lo), lo, hi)

    before, at, after = m[:-2], m[1:-1], m[2:]  # at ticks k - 1, k, k + 1
    into, out = np.arange(n), np.arange(1, n + 1)  # the intervals ending, and starting, at tick k
    w = SPLINE_SPAN
    speeds = [speed(before, at, into, 1 - w), speed(before, at, into, vertex(before, at, 1 - w, 1.0)),
              speed(at, after, out, 0.0), speed(at, after, out, vertex(at, after, 0.0, w)),
              speed(at, after, out, w)]
    accels = [(1 - w) * at + w * before, at, (1 - w) * at + w * after]
    v, a = speeds[0], accels[0]
    for s in speeds[1:]:
        v = worse(v, s)
    for s in accels[1:]:
        a = worse(a, s)
    return v, a
