"""Comparing the rig's measured motion (an IMU log) with the commanded profile (paper
Section VII: 1.2 degrees mean error, 2.8-3.1 degrees standard deviation)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .files import read_regular
from .profile import (MAX_ANGLE_DEG, MAX_FILE_BYTES, MAX_TIME_S, Profile, ProfileError, check_samples, column,
                      floor_or_inf, read_table)

#: Alignment needs at least this many overlapping samples (profile ticks).
MIN_SAMPLES = 10


def read_imu(path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Time (s), roll and pitch (deg) of an IMU log: a CSV with named columns and units
    as a profile's (``t_s``/``time_ms``, ``roll_deg``/``roll_rad``, ``pitch_*``)."""
    path = Path(path)
    # named as the IMU log it is (read_table's own refusals call any file "the profile")
    read_regular(path, MAX_FILE_BYTES, "IMU log", head=0)
    size = path.stat().st_size
    if size > MAX_FILE_BYTES:
        raise ProfileError(f"{path}: {size:,} bytes is too large for an IMU log (at most {MAX_FILE_BYTES:,})")
    meta, header, rows = read_table(path)
    units = meta.get("units") if isinstance(meta.get("units"), dict) else {}
    data = np.array([v for _, v in rows])
    cols = {q: column(header, q, units, path) for q in ("t", "roll", "pitch")}
    t, roll, pitch = (data[:, i] * f for i, f in (cols["t"], cols["roll"], cols["pitch"]))
    if np.any(np.diff(t) <= 0):
        k = int(np.argmax(np.diff(t) <= 0)) + 1
        raise ProfileError(f"{path}, line {rows[k][0]}: times must increase")
    if len(t) < MIN_SAMPLES:
        raise ProfileError(f"{path}: {len(t)} samples are too few to align with a profile; at least {MIN_SAMPLES}")
    for name, values, bound in (("time", t, MAX_TIME_S), ("roll", roll, MAX_ANGLE_DEG), ("pitch", pitch, MAX_ANGLE_DEG)):
        out = np.nonzero(~(np.abs(values) <= bound))[0]
        if out.size:
            k = int(out[0])
            raise ProfileError(f"{path}, line {rows[k][0]}: {name} {values[k]:g} is beyond any motion "
                               f"(|{name}| at most {bound:g})")
    if np.ptp(roll) == 0 and np.ptp(pitch) == 0:
        raise ProfileError(f"{path}: the IMU log does not move (roll and pitch constant): nothing to align")
    return t, roll, pitch


def compare(profile: Profile, t_s, roll_deg, pitch_deg, max_lag_s: float = 20.0,
            offset_window_s: float = 1.0, profile_name=None, imu_name=None) -> dict:
    """Align an IMU record with the profile and measure the error per axis.

    The start-time offset is the lag that maximises the cross-correlation of both axes
    (IMU resampled to the profile's ticks; lags within ``max_lag_s``); the
    initial-orientation offset is the mean difference over the first ``offset_window_s``
    of the overlap (how the IMU sat on the platform at rest), as the paper adjusted for
    both. Returns the lag, the offsets, and per axis the mean absolute error and the
    standard deviation of the error (degrees), with the aligned series. ``profile_name``
    and ``imu_name`` (the files) name them in a refusal.
    """
    if not (math.isfinite(max_lag_s) and max_lag_s >= 0):
        raise ProfileError(f"the largest start-time offset must be a finite number >= 0 s, got {max_lag_s!r}")
    if not (math.isfinite(offset_window_s) and offset_window_s > 0):
        raise ProfileError(f"the offset window must be a finite number > 0 s, got {offset_window_s!r}")
    dt = 1.0 / profile.tick_hz
    the_profile = (f"{profile_name}: " if profile_name else "") + "the commanded profile (--profile)"
    the_log = f"{imu_name}: the IMU log" if imu_name else "the IMU log"
    t = np.asarray(t_s, float) - float(t_s[0])
    if len(t) < MIN_SAMPLES or not np.all(np.isfinite(t)):
        raise ProfileError(f"{the_log} has {len(t)} samples: too few to align; at least {MIN_SAMPLES}")
    n_grid = check_samples(floor_or_inf(t[-1] / dt + 0.5) + 1,
                           f"the IMU log's {t[-1]:g} s at the profile's {profile.tick_hz:g} Hz")
    grid = np.arange(n_grid) * dt
    if len(grid) < MIN_SAMPLES or len(profile) < MIN_SAMPLES:
        which = (f"{the_log} spans {len(grid)} profile ticks ({t[-1]:g} s)" if len(grid) < MIN_SAMPLES
                 else f"{the_profile} has {len(profile)} samples")
        raise ProfileError(f"{which}: too few to align; at least {MIN_SAMPLES} ({MIN_SAMPLES * dt:g} s at "
                           f"{profile.tick_hz:g} Hz)")
    imu = np.stack([np.interp(grid, t, roll_deg), np.interp(grid, t, pitch_deg)], axis=1)
    cmd = np.stack([profile.roll_deg, profile.pitch_deg], axis=1)
    if np.ptp(cmd[:, 0]) == 0 and np.ptp(cmd[:, 1]) == 0:  # no correlation to find (it would read 0.000)
        raise ProfileError(f"{the_profile} does not move (roll and pitch constant): "
                           "nothing to align the IMU log with")
    # lags beyond the records' lengths leave fewer than MIN_SAMPLES in common: never searched
    max_lag = min(int(round(max_lag_s / dt)), len(cmd) + len(imu))
    best, best_score = 0, -np.inf
    for lag in range(-max_lag, max_lag + 1):  # IMU sample j matches profile tick j - lag
        lo_p, lo_i = max(0, -lag), max(0, lag)
        n = min(len(cmd) - lo_p, len(imu) - lo_i)
        if n < MIN_SAMPLES:
            continue
        c, m = cmd[lo_p:lo_p + n], imu[lo_i:lo_i + n]
        c = c - c.mean(axis=0)
        m = m - m.mean(axis=0)
        score = float(np.sum(c * m) / np.sqrt(np.sum(c * c) * np.sum(m * m) + 1e-30))
        if score > best_score:
            best, best_score = lag, score
    lo_p, lo_i = max(0, -best), max(0, best)
    n = min(len(cmd) - lo_p, len(imu) - lo_i)
    c, m = cmd[lo_p:lo_p + n], imu[lo_i:lo_i + n]
    w = max(1, int(round(offset_window_s / dt)))
    offset = (m[:w] - c[:w]).mean(axis=0)
    err = m - offset - c
    return {
        "start_offset_s": best * dt, "correlation": best_score,
        "orientation_offset_deg": {"roll": float(offset[0]), "pitch": float(offset[1])},
        "mean_abs_error_deg": {"roll": float(np.mean(np.abs(err[:, 0]))), "pitch": float(np.mean(np.abs(err[:, 1])))},
        "std_error_deg": {"roll": float(np.std(err[:, 0])), "pitch": float(np.std(err[:, 1]))},
        "t_s": profile.t_s[lo_p:lo_p + n], "commanded": c, "measured": m - offset,
    }
