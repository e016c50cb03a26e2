"""IMU comparison: a synthetic IMU log with a known start offset, mounting offset and noise."""

import json

import numpy as np
import pytest

from psr import imu, motion
from psr.cli import main


@pytest.fixture(scope="module")
def profile():
    t = np.arange(0, 60, 0.1)
    return motion.Profile(t, 12 * np.sin(0.7 * t) + 3 * np.sin(2.1 * t), 8 * np.cos(0.45 * t) * np.sin(0.2 * t),
                          np.zeros_like(t), {"tick_hz": 10.0})


def synthetic_log(profile, lead_s, offsets, noise, seed=0):
    rng = np.random.default_rng(seed)
    t = np.arange(0, profile.t_s[-1] + lead_s, 0.02)  # a 50 Hz IMU started lead_s early
    tp = t - lead_s
    roll = np.interp(tp, profile.t_s, profile.roll_deg) + offsets[0] + rng.normal(0, noise, t.size)
    pitch = np.interp(tp, profile.t_s, profile.pitch_deg) + offsets[1] + rng.normal(0, noise, t.size)
    return t, roll, pitch


def test_alignment_recovers_offsets(profile):
    out = imu.compare(profile, *synthetic_log(profile, 4.3, (1.5, -0.8), 0.3))
    assert out["start_offset_s"] == pytest.approx(4.3, abs=0.1)  # to one tick
    assert out["orientation_offset_deg"]["roll"] == pytest.approx(1.5, abs=0.2)
    assert out["orientation_offset_deg"]["pitch"] == pytest.approx(-0.8, abs=0.2)
    # what is left is the noise: mean |N(0, 0.3)| = 0.24, SD 0.3 (the 10 Hz resampling averages a little)
    for axis in ("roll", "pitch"):
        assert out["std_error_deg"][axis] == pytest.approx(0.3, rel=0.5)
        assert out["mean_abs_error_deg"][axis] < 0.5


def test_cli_compare_imu(profile, tmp_path, capsys):
    t, roll, pitch = synthetic_log(profile, 2.0, (0.5, 0.5), 0.1)
    log = tmp_path / "imu.csv"
    log.write_text("time_s,roll_rad,pitch_deg\n" + "\n".join(
        f"{a:.3f},{np.radians(b):.8f},{c:.6f}" for a, b, c in zip(t, roll, pitch)) + "\n")
    prof = tmp_path / "p.csv"
    motion.write_profile(profile, prof)
    assert main(["compare-imu", "--profile", str(prof), "--imu", str(log), "--json",
                 "--plot", str(tmp_path / "c.png")]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["start_offset_s"] == pytest.approx(2.0, abs=0.1)
    assert (tmp_path / "c.png").stat().st_size > 1000
    log.write_text("time_s,roll,pitch_deg\n0,1,2\n")
    assert main(["compare-imu", "--profile", str(prof), "--imu", str(log)]) == 1
    assert "states no unit" in capsys.readouterr().err
