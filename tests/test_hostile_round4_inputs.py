"""Hostile review, round 4 (/tmp/attack1/REPORT.md): the sea, the import and the sizing.

Each test is an attack the review made, kept as the proof of its fix."""

import math
import re

import numpy as np
import pytest
from scipy import integrate

from psr import files, profile, waves
from psr.profile import ProfileError


# -- 1. a Phillips sea the grid barely holds ----------------------------------------------

def _phillips_whole(wind_mps: float) -> float:
    """The Phillips spectrum's whole variance (unscaled, as waves.mode_variance's modes),
    by quadrature: (pi / 2) int exp(-1/(kL)^2) exp(-(k l)^2) k^-3 dk, with the cos^2
    spreading's half-plane integral pi / 2 (independent of psr's closed form)."""
    L = wind_mps**2 / waves.G
    small = L / 1000.0
    f = lambda lk: (lambda k: np.exp(-1.0 / (k * L) ** 2 - (k * small) ** 2) * k**-2)(math.exp(lk))  # noqa: E731
    lo, hi = math.log(0.01 / L), math.log(100.0 / small)
    return 0.5 * math.pi * integrate.quad(f, lo, hi, limit=400, points=[math.log(1 / L)])[0]


def _fraction_held(wind_mps, domain_m, n):
    _, _, v = waves.mode_variance("phillips", domain_m, n, 0.0, 1.0, None, wind_mps, 2.0, 3.3)
    return float(v.sum()) / _phillips_whole(wind_mps)


@pytest.mark.parametrize("wind, domain, n", [(100.0, 400.0, 128), (5.0, 400.0, 4)])
def test_a_phillips_sea_the_grid_barely_holds_is_refused(wind, domain, n):
    """The default grid holds 0.75 % of a 100 m/s wind's spectrum, n = 4 holds 4e-54 of a
    5 m/s wind's: both were scaled up to the Hs and accepted. Refused now, as JONSWAP's
    are, naming a grid that holds it (and that grid does hold 95 % of the Hs)."""
    assert _fraction_held(wind, domain, n) < 0.01  # the attack's premise
    with pytest.raises(waves.WaveError) as err:
        waves.sea("phillips", significant_height_m=1.0, wind_speed_mps=wind, domain_m=domain, n=n)
    text = str(err.value)
    assert "Phillips" in text and "simulate a" in text, text
    fit = re.search(r"simulate a ([0-9.]+) m domain with ([0-9]+) modes per side", text)
    assert math.sqrt(_fraction_held(wind, float(fit[1]), int(fit[2]))) == pytest.approx(1.0, abs=waves.HS_TOLERANCE)
    bad = waves.grid_problem("phillips", significant_height_m=1.0, peak_period_s=None, wind_speed_mps=wind,
                             domain_m=domain, n=n)
    assert bad is not None and bad[0] == "domain_m"


@pytest.mark.parametrize("wind", [0.5, 5.0, 10.8, 30.6, 100.0])
def test_the_grid_chosen_for_a_phillips_sea_holds_it(wind):
    """Left out, the grid is chosen to hold the Phillips spectrum within the Hs tolerance
    (the default where it does)."""
    domain, n = waves.choose_grid("phillips", significant_height_m=2.5, peak_period_s=None, wind_speed_mps=wind,
                                  min_domain_m=5.0)
    held = math.sqrt(_fraction_held(wind, domain, n))
    assert held == pytest.approx(1.0, abs=waves.HS_TOLERANCE), (domain, n, held)
    assert waves.grid_problem("phillips", significant_height_m=2.5, peak_period_s=None, wind_speed_mps=wind,
                              domain_m=domain, n=n, min_domain_m=5.0) is None


def test_the_default_phillips_profile_keeps_its_grid():
    """config.yaml's boat_state4 (Phillips, sea state 4: a 10.8 m/s wind) on 400 m x 128,
    which holds 99.4 % of its variance: its grid, and so its bytes, are unchanged."""
    p = waves.sea_state(4)
    assert _fraction_held(p["wind_speed_mps"], 400.0, 128) > 0.99
    assert waves.choose_grid("phillips", significant_height_m=p["significant_height_m"], peak_period_s=None,
                             wind_speed_mps=p["wind_speed_mps"], min_domain_m=5.0) == (400.0, 128)


def test_cli_refuses_a_phillips_sea_off_its_grid(tmp_path, capsys):
    """r3_phillips_offgrid.sh: --wind 5 --n 4 --domain 400 made 200-400 m swell scaled to
    Hs 1 m and exited 0; a usage error now, one line naming --domain, nothing written."""
    from psr.cli import main

    argv = ["profile", "boat", "--spectrum", "phillips", "--wind", "5", "--hs", "1", "--n", "4", "--domain", "400",
            "--fit", "scale", "--out", str(tmp_path / "phil.csv")]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "argument --domain:" in err and "Phillips" in err, err
    assert list(tmp_path.iterdir()) == []


# -- 2. a key given twice in a header's JSON ----------------------------------------------

def test_a_key_given_twice_in_units_is_refused(tmp_path):
    """r9_units_dupkey.sh: "roll": "rad" then "roll": "deg": the last won (0.05 rad read as
    0.05 deg). Refused, naming the file, the line and the key."""
    src = tmp_path / "dup_units.csv"
    src.write_text('# units: {"t": "s", "roll": "rad", "pitch": "rad", "heave": "m", "roll": "deg"}\n'
                   "t,roll,pitch,heave\n" + "".join(f"{k / 10:.1f},0.05,0,0\n" for k in range(30)))
    with pytest.raises(ProfileError) as err:
        profile.import_profile(src, 10.0)
    text = str(err.value)
    assert f"{src}, line 1" in text and "'units'" in text and "'roll'" in text and "twice" in text, text


@pytest.mark.parametrize("value", ['{"a": 1, "a": 2}', '[{"x": {"b": 0, "b": 0}}]'])
def test_every_header_refuses_a_key_given_twice_in_its_json(value):
    with pytest.raises(files.FileError) as err:
        files.parse_header(["; format: \"psr-gcode/2\"", f"; limits: {value}", "G28"], ";", "m.gcode")
    assert "m.gcode, line 2" in str(err.value) and "'limits'" in str(err.value) and "twice" in str(err.value)


# -- 4. a 5000-digit header integer -------------------------------------------------------

def test_a_number_too_long_is_named_as_such(tmp_path):
    """'ticks: 9...9' (5000 digits) was reported as "its value is not JSON": it is JSON,
    with a number longer than Python reads. Named as that, with its line."""
    with pytest.raises(files.FileError) as err:
        files.parse_header(["; format: \"psr-gcode/2\"", "; ticks: " + "9" * 5000, "G28"], ";", "m.gcode")
    text = str(err.value)
    assert "m.gcode, line 2" in text and "'ticks'" in text and "5000 digits" in text and "not JSON" not in text
    src = tmp_path / "long.csv"
    src.write_text("# tick_hz: " + "1" * 5000 + "\nt_s,roll_deg,pitch_deg,heave_m\n0,0,0,0\n0.1,0,0,0\n")
    with pytest.raises(ProfileError, match=r"line 1: header key 'tick_hz'.*5000 digits"):
        profile.import_profile(src, 10.0)


# -- 6. an absolute height read as heave --------------------------------------------------

def _import(tmp_path, heave):
    src = tmp_path / "h.csv"
    t = np.arange(heave.size) / 10.0
    src.write_text("t_s,roll_deg,pitch_deg,heave_m\n" + "".join(f"{a:.1f},0,0,{h:.6f}\n" for a, h in zip(t, heave)))
    return src


def test_an_absolute_height_with_a_wide_swing_is_refused(tmp_path):
    """imp/a_abs2.csv: heave 0.6 +- 0.45 m passed as relative (mean 0.6 < swing 0.9): a
    silent +0.6 m lift. Its mean is further from 0 than half its swing: refused."""
    t = np.arange(600) / 10.0
    src = _import(tmp_path, 0.6 + 0.45 * np.sin(2 * np.pi * t / 6.0))  # ten whole waves: mean 0.6
    with pytest.raises(ProfileError, match=r"'heave_m' has mean 0.6 m, more than 5 cm and than 0.5 of its 0.9 m swing"):
        profile.import_profile(src, 10.0)


@pytest.mark.parametrize("seed", range(6))
def test_real_relative_heave_records_pass(tmp_path, seed):
    """A boat's heave over 30 s (a short record: its mean drifts furthest from 0), the
    home-relative heave psr's own sea makes, and a small swell with a 3 cm bias, pass."""
    from psr.motion import boat_sea_and_hull

    sea, hull, _ = boat_sea_and_hull(seed=seed, spectrum="jonswap")
    t = np.arange(301) / 10.0
    heave = waves.boat_motion(sea, hull, t)["heave_m"]
    assert profile.import_profile(_import(tmp_path, heave), 10.0).heave_m.size == t.size
    small = 0.03 + 0.02 * np.sin(2 * np.pi * t / 6.0)
    assert profile.import_profile(_import(tmp_path, small), 10.0).heave_m.size == t.size


# -- 3. psr size's refusal labelled with another check than it quotes --------------------

def test_a_sized_rig_refusal_names_the_check_it_quotes():
    """r12_size_label.sh: "profile error: the plan of the sized rig fails: rail travel: first
    tick 497 ...": labelled with the alphabetically first failing check (sorted(failing)[0])
    but quoting the first in report order. Label and text are now the same check."""
    from psr.safety import Check, SafetyReport
    from psr.sizing import Sizing, plan_failure

    passing = SafetyReport([Check("rail travel", True, "ok"), Check("profile error", True, "ok")])
    failing = SafetyReport([Check("speed", True, "ok"),
                            Check("rail travel", False, "worst 0.0512 m", first="tick 497, slider 1: 0.0512 m"),
                            Check("profile error", False, "worst 0.6 deg", first="tick 12: 0.6 deg")])
    failure = plan_failure([passing, failing])
    assert failure.constraint == "rail travel"
    assert failure.text == "the plan of the sized rig fails: rail travel: first tick 497, slider 1: 0.0512 m"
    result = Sizing(requirement=None, ok=False)
    result.failures.append(failure)
    assert result.failure_line().startswith("no rig meets the requirement: rail travel: the plan of the sized "
                                            "rig fails: rail travel: first tick 497")


# -- 5. payload_kg: 1e308 -----------------------------------------------------------------

@pytest.mark.parametrize("key, value", [("payload_kg", 1e308), ("payload_kg", 10001), ("counterweight_kg", 1e6),
                                        ("arm_kg", 1e5), ("gravity_mps2", 1e3),
                                        ("payload_inertia_kgm2", [1e300, 1e300, 1e300])])
def test_physical_keys_have_sensible_maxima(key, value):
    """payload_kg: 1e308 passed the config and then failed every tick as "nan N m needed":
    refused at load, naming the key."""
    from psr import config

    with pytest.raises(config.ConfigError, match=rf"rig\.masses\.{key}"):
        config.validate({"rig": {"masses": {key: value}}}, "c.yaml")
    config.validate({"rig": {"masses": {"payload_kg": 10000}}}, "c.yaml")  # 10 t: a real (large) rig


def test_the_torque_check_names_a_force_that_is_not_finite():
    """Past the config (the Python API takes any finite mass), forces that overflow are
    refused with their reason, not as "nan N m needed"."""
    import dataclasses

    from conftest import SMALL_RIG_CONFIG
    from psr import safety
    from psr.dynamics import Masses
    from psr.config import rig_from_config

    rig = dataclasses.replace(rig_from_config(SMALL_RIG_CONFIG), masses=Masses(payload_kg=1e308))
    pos = np.zeros((20, 3), int)
    pos[:, 0] = np.arange(20) * 5
    report, *_ = safety.check_positions(rig, pos)
    torque = next(c for c in report.checks if c.name == "torque")
    assert not torque.ok and "nan" not in torque.first and "nan" not in torque.summary
    assert "not a finite number" in torque.first and "rig.masses" in torque.first, torque.first
