"""Hostile review, round five (the lead's part): runs of minutes that the run bound let
through (a sea of many wave modes, psr forces of a long profile) and seas steeper than
waves can be."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from psr import config as psr_config
from psr import motion
from psr.profile import BOAT_S_PER_SAMPLE, Profile, boat_s_per_sample, write_profile

ROOT = Path(__file__).resolve().parents[1]


def _psr(*args, cwd):
    return subprocess.run([sys.executable, "-m", "psr", "--quiet", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=120, env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"})


def test_the_boat_cost_grows_with_the_square_of_the_modes():
    assert boat_s_per_sample(128) == BOAT_S_PER_SAMPLE
    assert boat_s_per_sample(512) == pytest.approx(16 * BOAT_S_PER_SAMPLE)
    assert boat_s_per_sample(32) == BOAT_S_PER_SAMPLE  # never below the measured cost


def test_a_sea_of_many_modes_is_refused_before_it_starts(tmp_path):
    """--n 512 for 1300 s passed the bound as 28.6 s and ran for more than 10 minutes."""
    run = _psr("profile", "boat", "--n", "512", "--domain", "400", "--duration", "1300", "--out", "b.csv",
               "--config", str(ROOT / "config.yaml"), cwd=tmp_path)
    assert run.returncode == 2 and "512 x 512 wave modes" in run.stderr and "--duration" in run.stderr, run.stderr
    assert len(run.stderr.splitlines()) == 1 and not (tmp_path / "b.csv").exists()
    with pytest.raises(motion.ProfileError, match="512 x 512 wave modes"):
        motion.boat_profile(n=512, domain_m=400, duration_s=1300)


def test_a_config_with_a_sea_of_many_modes_is_refused_when_loaded():
    cfg = {"profiles": {"long": {"generator": "boat", "duration_s": 1300, "n": 512, "domain_m": 400}}}
    with pytest.raises(psr_config.ConfigError, match=r"profiles\.long\.duration_s: .*512 x 512 wave modes"):
        psr_config.validate(cfg)


def test_forces_of_a_profile_of_minutes_is_refused_naming_the_file(tmp_path, monkeypatch, capsys):
    """psr forces of 200,001 samples ran silently for minutes while check and export refused
    the same file: forces applies the same bound (with the estimate of before the series
    inverse was compiled, 1 ms a sample; at today's 20 us no profile psr holds is refused)."""
    from psr import cli

    monkeypatch.setattr("psr.profile.PLAN_S_PER_SAMPLE", 1e-3)
    n = 40_001
    t = np.arange(n) / 10.0
    write_profile(Profile(t, np.zeros(n), np.zeros(n), np.zeros(n), {"tick_hz": 10.0}), tmp_path / "long.csv")
    monkeypatch.chdir(tmp_path)
    assert cli.main(["forces", "long.csv", "--config", str(ROOT / "config.yaml")]) == 1
    err = capsys.readouterr().err
    assert "long.csv" in err and "at most" in err and len(err.splitlines()) == 1, err


@pytest.mark.parametrize("hs, tp", [(2, 0.5), (30, 3), (1, 0.2)])
def test_a_sea_steeper_than_waves_break_is_refused(hs, tp, tmp_path):
    run = _psr("profile", "boat", "--hs", str(hs), "--tp", str(tp), "--out", "b.csv",
               "--config", str(ROOT / "config.yaml"), cwd=tmp_path)
    assert run.returncode == 2 and "--tp" in run.stderr and "1/7" in run.stderr, run.stderr
    assert not (tmp_path / "b.csv").exists()


def test_every_sea_state_is_a_sea_waves_can_make():
    """The presets are real seas: none is refused as steeper than waves break."""
    from psr.waves import SEA_STATES, sea_state

    for code in SEA_STATES:
        p = sea_state(code)
        if p.get("significant_height_m") and p.get("peak_period_s"):
            wavelength = 9.81 * p["peak_period_s"] ** 2 / (2 * np.pi)
            assert p["significant_height_m"] / wavelength < 1 / 7, code
