"""Round 6 attacks (/tmp/attack3/REPORT.md F3, F4, F6, F10): the Phillips sea's steepness,
options with no effect on the spectrum, the fit's run bound, config tolerances, start times."""
import numpy as np
import pytest
import yaml

from psr import config, motion
from psr.cli import main
from psr.profile import Profile, ProfileError, read_profile, write_profile
from psr.validation import Invalid


def _bad(spec, tick=10.0):
    with pytest.raises(Invalid) as err:
        motion.check_boat(spec, tick, "p")
    return err.value


def test_a_phillips_sea_steeper_than_its_wind_waves_is_refused():
    """F3: sea state 4's 2.5 m on a 0.5 m/s wind's 0.16 m waves was generated (69 s)."""
    bad = _bad({"generator": "boat", "sea_state": 4, "spectrum": "phillips", "wind_speed_mps": 0.5, "fit": "scale"})
    assert bad.key == "p.wind_speed_mps" and "1/7" in bad.problem


def test_the_default_phillips_sea_state_4_is_accepted():
    motion.check_boat({"generator": "boat", "sea_state": 4, "spectrum": "phillips", "duration_s": 120, "seed": 1,
                       "fit": "scale"}, 10.0, "p")


@pytest.mark.parametrize("spec, key", [
    ({"spectrum": "phillips", "significant_height_m": 0.5, "peak_period_s": 1.0}, "p.peak_period_s"),
    ({"spectrum": "jonswap", "sea_state": 4, "wind_speed_mps": 5.0}, "p.wind_speed_mps"),
    ({"spectrum": "pierson-moskowitz", "sea_state": 4, "wind_speed_mps": 5.0}, "p.wind_speed_mps"),
])
def test_an_option_the_spectrum_does_not_use_is_refused(spec, key):
    """F3: --tp with phillips was ignored, yet recorded in the header as peak_period_s."""
    bad = _bad({"generator": "boat", **spec})
    assert bad.key == key and "no effect" in bad.problem


def test_the_cli_names_the_option_with_no_effect(capsys, tmp_path):
    rc = main(["profile", "boat", "--spectrum", "phillips", "--hs", "0.5", "--tp", "1",
               "--out", str(tmp_path / "p.csv")])
    err = capsys.readouterr().err
    assert rc == 2 and "--tp" in err and "Traceback" not in err and not (tmp_path / "p.csv").exists()


def test_the_fits_plans_count_in_the_bound_before_any_sea_is_made():
    """F4: --fit scale's 10 plans were refused only after the sea was made. 2200 s at
    10 Hz is within the generator's bound alone, beyond it with the fit's 10 plans."""
    spec = {"generator": "boat", "sea_state": 4, "duration_s": 2200.0}
    motion.check_boat(spec, 10.0, "p")
    bad = _bad(dict(spec, fit="scale"))
    assert bad.key == "p.duration_s" and "fit" in bad.problem


def test_the_cli_refuses_the_fits_run_before_any_work(capsys, tmp_path, monkeypatch):
    def boom(*a, **k):
        raise AssertionError("the sea was made")
    monkeypatch.setattr(motion, "boat_profile", boom)
    rc = main(["profile", "boat", "--sea-state", "4", "--duration", "2200", "--fit", "scale",
               "--out", str(tmp_path / "p.csv")])
    err = capsys.readouterr().err
    assert rc == 2 and "--duration" in err and "Traceback" not in err


@pytest.mark.parametrize("key", ["pose_tolerance_deg", "heave_tolerance_m"])
def test_config_tolerances_have_a_maximum(tmp_path, key):
    """F6: 1e9 made any replay against another sea 'safe'."""
    cfg = yaml.safe_load(open("config.yaml"))
    cfg["rig"]["limits"][key] = 1e9
    path = tmp_path / "big.yaml"
    path.write_text(yaml.safe_dump(cfg))
    with pytest.raises(config.ConfigError) as err:
        config.load(path)
    assert key in str(err.value)


@pytest.mark.parametrize("option", ["--tolerance-deg", "--tolerance-heave-m"])
def test_cli_tolerances_cap_as_the_config(capsys, option):
    rc = main(["replay", "x.steps.csv", option, "5"])
    assert rc == 2 and option in capsys.readouterr().err


def _profile(tmp_path, t0):
    t = t0 + np.arange(11) / 10.0
    p = Profile(t, np.zeros(11), np.zeros(11), np.zeros(11), {"generator": "test", "tick_hz": 10.0})
    path = tmp_path / f"p{t0:g}.csv"
    write_profile(p, path)
    return path


@pytest.mark.parametrize("t0", [0.05, 10.0, -5.0])
def test_a_profile_must_start_at_zero(tmp_path, t0):
    """F10: profiles shifted by half a tick, +10 s or -5 s were replayed and exported."""
    path = _profile(tmp_path, t0)
    with pytest.raises(ProfileError) as err:
        read_profile(path, 10.0)
    assert str(path) in str(err.value) and "t = 0" in str(err.value)


def test_a_profile_from_zero_is_read(tmp_path):
    assert read_profile(_profile(tmp_path, 0.0), 10.0).t_s[0] == 0.0
