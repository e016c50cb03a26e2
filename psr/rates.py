"""Slider speeds and accelerations from positions at a tick rate (docs/export.md).

Two measurements of the same motion, and the rule that joins them: per tick, as the
controller runs the ticks (the steps of a tick spread evenly over it, so the speed
changes between ticks), and smoothed, by the paper's fourth-order central differences.
The speed and acceleration checks (:mod:`psr.safety`), the forces of the torque check
(:func:`psr.safety.commanded_forces`) and sizing all measure with these functions, and
each takes, per tick and slider, the worse of the two (:func:`worse`).
"""

from __future__ import annotations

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
