"""The ocean simulator and the boat on it."""

import numpy as np
import pytest
from scipy.signal import welch

from psr import waves


def long_record(sea, seconds=1200.0, points=6):
    """Elevation at several points of the domain over a long record, 4 Hz."""
    t = np.arange(0, seconds, 0.25)
    xs = np.linspace(0, sea.domain_m / 2, points)
    return waves.surface_at(sea, np.tile(xs, (t.size, 1)), np.tile(xs[::-1], (t.size, 1)), t)


@pytest.mark.parametrize("spread", [2.0, None])
@pytest.mark.parametrize("spectrum", ["jonswap", "pierson-moskowitz", "phillips"])
def test_significant_height_from_the_variance(spectrum, spread):
    """Hs = 4 sigma of the surface within 5 % over a long record (sampling variability
    of a 20-minute record at 6 points is about 2 %; the grid's shortest waves, 1.8 rad/s,
    cut about 1 % of the spectrum's tail); short- and long-crested."""
    p = waves.sea_state(4)
    sea = waves.sea(spectrum, domain_m=600, n=64, seed=3, spread=spread, **{k: p[k] for k in p})
    eta = long_record(sea)
    assert 4 * eta.std() == pytest.approx(p["significant_height_m"], rel=0.05)


def test_peak_period():
    """JONSWAP's peak: the record's spectral peak within 10 % of Tp (Welch bins of 1/512 Hz)."""
    sea = waves.sea("jonswap", domain_m=600, n=64, seed=4, significant_height_m=2.0, peak_period_s=9.0)
    eta = long_record(sea)
    f, power = welch(eta, fs=4, nperseg=2048, axis=0)
    assert 1 / f[np.argmax(power.mean(axis=1))] == pytest.approx(9.0, rel=0.10)


def test_fft_grid_and_point_sum_agree():
    sea = waves.sea("jonswap", domain_m=200, n=32, seed=5, significant_height_m=1.0, peak_period_s=6.0)
    x, y, eta = waves.surface_grid(sea, 12.5)
    pts = [(3, 7), (0, 0), (31, 16)]
    direct = waves.surface_at(sea, [[x[i] for i, _ in pts]], [[y[j] for _, j in pts]], [12.5])[0]
    np.testing.assert_allclose(direct, [eta[j, i] for i, j in pts], atol=1e-9)


def test_flat_sea_gives_no_motion():
    sea = waves.sea("jonswap", significant_height_m=0.0, peak_period_s=8.0, domain_m=200, n=32)
    m = waves.boat_motion(sea, waves.Hull(), np.arange(0, 30, 0.1))
    for k in ("roll_deg", "pitch_deg", "heave_m"):
        assert np.max(np.abs(m[k])) < 1e-12


@pytest.mark.parametrize("heading", [0.0, 90.0, 180.0])
def test_long_crested_waves_along_the_heading_give_no_roll(heading):
    sea = waves.sea("jonswap", significant_height_m=2.0, peak_period_s=8.0, domain_m=300, n=64, spread=None,
                    direction_deg=heading, seed=2)
    m = waves.boat_motion(sea, waves.Hull(heading_deg=heading, speed_mps=2.0), np.arange(0, 60, 0.1))
    assert np.max(np.abs(m["roll_deg"])) < 1e-9
    assert np.max(np.abs(m["pitch_deg"])) > 1.0


def test_beam_sea_rolls_the_boat():
    """Waves from the side roll the boat. It pitches a little too: the bow is on the
    centre line, the sterns a half beam out, so the surface's curvature across the
    waves tilts the plane through them."""
    sea = waves.sea("jonswap", significant_height_m=2.0, peak_period_s=8.0, domain_m=300, n=64, spread=None,
                    direction_deg=90.0, seed=2)
    m = waves.boat_motion(sea, waves.Hull(heading_deg=0.0, speed_mps=0.0), np.arange(0, 60, 0.1))
    assert np.max(np.abs(m["roll_deg"])) > 1.0
    assert np.max(np.abs(m["pitch_deg"])) < 0.05 * np.max(np.abs(m["roll_deg"]))


def test_boat_pitch_sign():
    """A surface rising toward the bow gives positive pitch, like raising slider 1."""
    sea = waves.Sea(np.array([2 * np.pi / 100]), np.array([0.0]), np.array([1.0 + 0j]), 100.0, 4)
    hull = waves.Hull(heading_deg=0.0, speed_mps=0.0, start_m=(-25.0 + 1.0, 0.0), length_m=2.0, beam_m=1.0)
    m = waves.boat_motion(sea, hull, [0.0])  # at x = -24 m the wave cos(k x) rises toward +x, the bow
    assert m["pitch_deg"][0] > 0


def test_deterministic_for_a_seed():
    a = waves.sea("jonswap", significant_height_m=2.0, peak_period_s=8.0, domain_m=200, n=32, seed=9)
    b = waves.sea("jonswap", significant_height_m=2.0, peak_period_s=8.0, domain_m=200, n=32, seed=9)
    c = waves.sea("jonswap", significant_height_m=2.0, peak_period_s=8.0, domain_m=200, n=32, seed=10)
    np.testing.assert_array_equal(a.amplitude, b.amplitude)
    assert not np.allclose(a.amplitude, c.amplitude)


def test_sea_state_presets():
    assert waves.sea_state(4)["significant_height_m"] == 2.5
    assert 5 <= waves.sea_state(4)["peak_period_s"] <= 15
    with pytest.raises(waves.WaveError, match="sea-state code 12"):
        waves.sea_state(12)


def test_hull_larger_than_the_domain():
    sea = waves.sea("jonswap", significant_height_m=1.0, peak_period_s=6.0, domain_m=50, n=16)
    with pytest.raises(waves.WaveError, match="larger than the simulated domain"):
        waves.boat_motion(sea, waves.Hull(length_m=80.0), [0.0])


@pytest.mark.parametrize("kwargs, match", [
    (dict(spectrum="tsunami"), "unknown spectrum"),
    (dict(spectrum="jonswap"), "significant wave height"),
    (dict(spectrum="phillips", significant_height_m=1.0), "wind speed"),
    (dict(spectrum="jonswap", significant_height_m=1, peak_period_s=5, n=7), "resolution"),
])
def test_bad_sea(kwargs, match):
    with pytest.raises(waves.WaveError, match=match):
        waves.sea(**kwargs)
