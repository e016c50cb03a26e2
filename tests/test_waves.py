"""The ocean simulator and the boat on it."""

import re

import numpy as np
import pytest
from scipy.signal import welch

from psr import motion, waves
from psr.validation import Invalid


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
    sea = waves.sea("jonswap", significant_height_m=1.0, peak_period_s=3.0, domain_m=50, n=32)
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


# The schema's range of the sea (psr/config.schema.yaml, definitions/boat_profile): Tp in
# (0, 60] s, Hs in [0, 30] m, domain_m in [1, 100000], n even in [4, 512]; the default hull.
SCHEMA_TP = [0.001, 0.3, 1.0, 4.0, 7.93, 15.0, 20.0, 30.0, 60.0]
SCHEMA_GRIDS = [(1.0, 128), (400.0, 128), (400.0, 4), (100000.0, 512)]
HULL_M = 5.0


def _made_or_refused(spectrum, hs, tp, domain, n, spread):
    """The sea on this grid, else the grid its refusal names (None: it names none)."""
    kw = dict(significant_height_m=hs, peak_period_s=tp, spread=spread, seed=1, min_domain_m=HULL_M)
    try:
        return waves.sea(spectrum, domain_m=domain, n=n, **kw), None
    except waves.WaveError as err:
        message = str(err)
    assert f"Tp {tp:g} s" in message and "off (at most 5%)" in message, message
    fit = waves.sea_grid(spectrum, tp, n=n, spread=spread, min_domain_m=HULL_M)
    if fit is None:
        assert "no domain of 5 to 100000 m" in message, message
        return None, message
    assert f"simulate a {fit[0]:g} m domain with {fit[1]} modes per side" in message, message
    return waves.sea(spectrum, domain_m=fit[0], n=fit[1], **kw), message


@pytest.mark.parametrize("spread", [2.0, None])
@pytest.mark.parametrize("spectrum", ["jonswap", "pierson-moskowitz"])
@pytest.mark.parametrize("tp", SCHEMA_TP)
def test_significant_height_across_the_schema(spectrum, tp, spread):
    """The sea psr makes has the Hs asked for within 5 % (4 sqrt(m0) of its modes: the
    surface's variance over the domain and, over time, under the hull) on every grid of
    the schema's range, or is refused naming a grid that has; only waves too short for any
    grid holding the hull have none. Hs 30 m at Tp 60 s gave 2.90 m, Tp 0.001 s a flat
    sea, Pierson-Moskowitz Tp 30 s 4.58 m of 10 on the default 400 m grid."""
    hs = 30.0 if tp >= 15 else 2.5
    for domain, n in SCHEMA_GRIDS:
        sea, refused = _made_or_refused(spectrum, hs, tp, domain, n, spread)
        if sea is None:
            # 48 peak wavelengths on 5 m with 512 modes is the finest grid sea_grid tries
            assert 48 * 9.81 * tp**2 / (2 * np.pi) < HULL_M, refused
            continue
        assert sea.significant_height_m == pytest.approx(hs, rel=waves.HS_TOLERANCE)


def test_significant_height_is_linear_in_hs():
    """The schema's ends of Hs: the same grid holds any height (the spectrum scales as Hs^2)."""
    seas = [waves.sea("jonswap", significant_height_m=hs, peak_period_s=7.93, domain_m=400, n=128, seed=1)
            for hs in (0.01, 30.0)]
    assert seas[1].significant_height_m / seas[0].significant_height_m == pytest.approx(3000, rel=1e-12)
    assert seas[0].significant_height_m == pytest.approx(0.01, rel=waves.HS_TOLERANCE)


@pytest.mark.parametrize("spectrum, hs, tp, grid", [
    ("jonswap", 2.5, 7.93, (400, 128)),  # sea state 4 on the default grid
    ("jonswap", 2.0, 20.0, None),  # swell: the grid its refusal on 400 m names
    ("pierson-moskowitz", 30.0, 60.0, None),
])
def test_surface_under_the_hull_has_the_significant_height(spectrum, hs, tp, grid):
    """4 sigma of the surface under the moving hull over a long record is the requested Hs
    within 5 %. Long-crested waves along the heading: every mode has its own encounter
    frequency, so the record's variance converges to m0 (5000 samples 1.3 Tp apart, nearly
    independent: sampling error about 1 % in Hs)."""
    if grid is None:
        with pytest.raises(waves.WaveError, match="simulate a"):
            waves.sea(spectrum, significant_height_m=hs, peak_period_s=tp, domain_m=400, n=128, spread=None)
        grid = waves.sea_grid(spectrum, tp, n=128, spread=None, min_domain_m=HULL_M)
    sea = waves.sea(spectrum, significant_height_m=hs, peak_period_s=tp, domain_m=grid[0], n=grid[1], spread=None,
                    seed=7)
    hull = waves.Hull(speed_mps=1.0, start_m=(grid[0] / 2, grid[0] / 2))
    m = waves.boat_motion(sea, hull, np.arange(5000) * 1.3 * tp)
    assert 4 * m["surface_m"].std() == pytest.approx(hs, rel=waves.HS_TOLERANCE)


def test_refusal_names_the_reason_and_a_grid():
    with pytest.raises(waves.WaveError) as err:
        waves.sea("jonswap", significant_height_m=30, peak_period_s=60, domain_m=400, n=128)
    assert "(peak wavelength 5,621 m) on a 400 m domain" in str(err.value)
    assert "has Hs 2.9 m, 90% off" in str(err.value)
    assert "simulate a 23000 m domain with 128 modes per side" in str(err.value)


def test_phillips_on_a_grid_that_holds_none_of_it():
    """A Phillips sea is scaled to the height asked for; a grid with no energy on it was
    scaled to a flat sea (and one with little, to another sea: tests/test_hostile_round4_inputs.py)."""
    with pytest.raises(waves.WaveError, match="holds 0 of the variance of the Phillips spectrum .* raise the wind speed"):
        waves.sea("phillips", significant_height_m=2.5, wind_speed_mps=0.01, domain_m=400, n=128)


@pytest.mark.parametrize("spec, key", [
    ({"significant_height_m": 30, "peak_period_s": 60, "sea_state": None, "domain_m": 400}, "domain_m"),
    ({"significant_height_m": 1, "peak_period_s": 0.001, "sea_state": None}, "peak_period_s"),
    ({"spectrum": "phillips", "wind_speed_mps": 0.01}, "wind_speed_mps"),
    ({"domain_m": 1}, "domain_m"),
])
def test_config_refuses_a_sea_its_grid_cannot_hold(spec, key):
    """A config (and psr profile boat / psr size, through the same check) is refused at load,
    naming the parameter to change, before any sea is made."""
    with pytest.raises(Invalid) as bad:
        motion.check_boat({"length_m": 0.5, "beam_m": 0.5, **spec}, 10.0, "profiles.b")
    assert bad.value.key == f"profiles.b.{key}"


@pytest.mark.parametrize("hs, tp", [(2.5, 7.93), (0.5, 3.0), (10.0, 30.0), (30.0, 60.0)])
@pytest.mark.parametrize("spectrum", ["jonswap", "pierson-moskowitz"])
def test_frequency_spectrum_matches_wavespectra(spectrum, hs, tp):
    """S(f) against wavespectra's (its spectra scaled to 4 sqrt(m0) = Hs by integration;
    wavespectra has no Phillips spectrum). Pierson-Moskowitz: the same closed form, within
    1e-3 (wavespectra integrates m0 over the finite frequency grid). JONSWAP: psr uses
    Goda's normalisation 1 - 0.287 ln gamma, whose m0 is 0.24 % above Hs^2 / 16 at
    gamma 3.3, so within 3e-3."""
    wf = pytest.importorskip("wavespectra.construct.frequency",
                             reason="wavespectra (pip install wavespectra, in the test extra) is not installed")
    f = np.linspace(0.0005, 10 / tp, 40000)
    if spectrum == "jonswap":
        ref = np.asarray(wf.jonswap(f, 1 / tp, gamma=3.3, hs=hs))
    else:
        ref = np.asarray(wf.pierson_moskowitz(f, 1 / tp, hs=hs))
    mine = waves.frequency_spectrum(spectrum, f, hs, tp)
    carried = ref > 1e-6 * ref.max()
    np.testing.assert_allclose(mine[carried], ref[carried], rtol=3e-3 if spectrum == "jonswap" else 1e-3)
    assert np.all(mine[~carried] <= 1e-5 * ref.max())


@pytest.mark.parametrize("argv", [
    ["profile", "boat", "--hs", "30", "--tp", "60", "--domain", "400", "--out", "{d}/boat.csv"],
    ["size", "--hs", "30", "--tp", "60", "--domain", "400", "--payload-kg", "10", "--out", "{d}/rig"],
])
def test_cli_refuses_a_sea_its_grid_cannot_hold(argv, tmp_path, capsys):
    """psr size sized a rig for +-1.2 m from the 2.90 m sea it made of Hs 30 m at Tp 60 s on
    400 m and labelled it Hs 30 m: on a --domain the user gives, a usage error naming --domain
    and the grid to give, one line, nothing written (left out, the grid is chosen)."""
    from psr.cli import main

    assert main([a.replace("{d}", str(tmp_path)) for a in argv]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "argument --domain:" in err and "simulate a 23000 m domain" in err, err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("wind", [0.01, 1.0, 10.8, 100.0])
@pytest.mark.parametrize("domain, n", [(5.0, 128), (400.0, 128), (100000.0, 64)])
def test_phillips_height_across_the_schema(wind, domain, n):
    """The Phillips sea (the schema's winds, above 0 to 100 m/s) is scaled to its Hs on the
    modes the grid holds: exact where the grid holds the spectrum within the Hs tolerance,
    or refused, naming a grid that holds it (the sea is made on that one), or, where none
    does, the wind speed."""
    try:
        sea = waves.sea("phillips", significant_height_m=2.5, wind_speed_mps=wind, domain_m=domain, n=n, seed=1)
    except waves.WaveError as err:
        fit = re.search(r"simulate a ([0-9.]+) m domain with ([0-9]+) modes per side", str(err))
        if fit is None:
            assert "the wind speed" in str(err)
            # the wind's waves (U^2 / g: 10 um at 0.01 m/s) far shorter than the grid's shortest
            assert wind**2 / waves.G < 0.1 * 2 * domain / n
            return
        sea = waves.sea("phillips", significant_height_m=2.5, wind_speed_mps=wind, domain_m=float(fit[1]),
                        n=int(fit[2]), seed=1)
    assert sea.significant_height_m == pytest.approx(2.5, rel=1e-9)


# -- the grid chosen from the spectrum where the user gives none ------------------------

HULL = 5.0  # the default hull's length: the smallest domain a grid may have


@pytest.mark.parametrize("code", [0, 2, 3, 4, 5])
def test_omitted_grid_is_the_default_where_it_holds(code):
    """Sea states the default 400 m x 128 grid holds keep it: their profiles are unchanged."""
    p = waves.sea_state(code)
    assert waves.choose_grid("jonswap", significant_height_m=p["significant_height_m"],
                             peak_period_s=p["peak_period_s"], min_domain_m=HULL) == (400.0, 128)


@pytest.mark.parametrize("hs, tp", [(waves.sea_state(c)["significant_height_m"], waves.sea_state(c)["peak_period_s"])
                                    for c in (1, 6, 7, 8, 9)] + [(2.0, 15.0), (2.0, 20.0), (30.0, 60.0)])
@pytest.mark.parametrize("spectrum", ["jonswap", "pierson-moskowitz"])
def test_omitted_grid_holds_the_sea(spectrum, hs, tp):
    """Where the default grid cannot hold the sea (refused before: JONSWAP's states 1, 6-9,
    a 15-20 s swell), the grid chosen is the one the refusal named; where it can, the
    default; and the sea made on it is the Hs asked for."""
    default_holds = waves.grid_problem(spectrum, significant_height_m=hs, peak_period_s=tp, domain_m=400.0, n=128,
                                       min_domain_m=HULL) is None
    assert not (default_holds and spectrum == "jonswap")  # (Pierson-Moskowitz's broader peak: state 6 held)
    domain, n = waves.choose_grid(spectrum, significant_height_m=hs, peak_period_s=tp, min_domain_m=HULL)
    assert (domain, n) == ((400.0, 128) if default_holds else waves.sea_grid(spectrum, tp, n=128, min_domain_m=HULL))
    sea = waves.sea(spectrum, significant_height_m=hs, peak_period_s=tp, domain_m=domain, n=n, min_domain_m=HULL)
    assert sea.significant_height_m == pytest.approx(hs, rel=waves.HS_TOLERANCE)


def test_a_grid_given_is_kept():
    """A domain or modes per side the user gives is used exactly: given both, the grid is
    theirs (and refused if it cannot hold the sea); given one, only the other is chosen."""
    p = waves.sea_state(7)
    sea7 = dict(significant_height_m=p["significant_height_m"], peak_period_s=p["peak_period_s"], min_domain_m=HULL)
    assert waves.choose_grid("jonswap", domain_m=400, n=128, **sea7) == (400, 128)
    assert waves.choose_grid("jonswap", n=256, **sea7) == (waves.sea_grid("jonswap", p["peak_period_s"], n=256,
                                                                          max_n=256, min_domain_m=HULL)[0], 256)
    assert waves.choose_grid("jonswap", domain_m=1500, **sea7) == (1500, 128)
    # a domain too short for the peak at any modes per side: left to the refusal, naming --domain
    assert waves.choose_grid("jonswap", domain_m=400, **sea7) == (400, 128)
    # the default grid, were it short for the hull, is not the one chosen
    assert waves.choose_grid("jonswap", significant_height_m=2.5, peak_period_s=waves.sea_state(4)["peak_period_s"],
                             min_domain_m=450.0)[0] >= 450.0


def test_chosen_grid_costs_at_most_256_modes_per_side():
    """A profile's cost grows as n^2: unasked, psr takes up to 256 modes per side (a 50 m hull
    on a 1 s sea), no more; a sea that needs 512 (a 300 m hull on a 2 s sea) is refused,
    naming that grid, for the user to give."""
    tp1 = dict(significant_height_m=0.1, peak_period_s=1.0, min_domain_m=50.0)
    assert waves.choose_grid("jonswap", **tp1) == (50.0, 256) == waves.sea_grid("jonswap", 1.0, min_domain_m=50.0)
    assert waves.choose_grid("jonswap", domain_m=50.0, **tp1) == (50.0, 256)
    assert waves.choose_grid("jonswap", n=128, **tp1) == (400.0, 128)  # n given: kept, and refused
    assert waves.sea_grid("jonswap", 2.0, min_domain_m=300.0) == (300.0, 512)
    with pytest.raises(Invalid) as bad:
        motion.check_boat({"sea_state": None, "significant_height_m": 0.5, "peak_period_s": 2.0, "length_m": 300.0},
                          10.0, "profiles.b")
    assert bad.value.key == "profiles.b.domain_m" and "simulate a 300 m domain with 512 modes" in bad.value.problem
    motion.check_boat({"sea_state": None, "significant_height_m": 0.5, "peak_period_s": 2.0, "length_m": 300.0,
                       "domain_m": 300, "n": 512}, 10.0, "profiles.b")


def test_config_and_profile_choose_the_grid(tmp_path):
    """A boat profile with no domain_m / n takes the grid that holds its sea, and says so in
    its header; one that sets them is held to them."""
    from psr import motion

    motion.check_boat({"sea_state": 7}, 10.0, "profiles.b")  # refused before: 400 m cannot hold it
    with pytest.raises(Invalid) as bad:
        motion.check_boat({"sea_state": 7, "domain_m": 400}, 10.0, "profiles.b")
    assert bad.value.key == "profiles.b.domain_m" and "simulate a 1500 m domain" in bad.value.problem
    profile = motion.boat_profile(sea_state=7, duration_s=2.0)
    assert (profile.meta["domain_m"], profile.meta["n"]) == (1500.0, 128)
    motion.write_profile(profile, tmp_path / "p.csv")
    header = (tmp_path / "p.csv").read_text()
    assert "# domain_m: 1500.0\n# n: 128\n" in header
    sea, hull, params = motion.boat_sea_and_hull(sea_state=9)
    assert (sea.domain_m, sea.n, params["domain_m"]) == (3200.0, 128, 3200.0)
    assert hull.start_m == (1600.0, 1600.0)  # mid-domain, the chosen one


def test_omitted_grid_leaves_the_default_profile_unchanged(tmp_path):
    """The default boat_state4 profile of config.yaml is byte for byte the one made on the
    400 m x 128 grid it always had."""
    from pathlib import Path

    import yaml

    from psr import motion

    spec = dict(yaml.safe_load((Path(__file__).parents[1] / "config.yaml").read_text())["profiles"]["boat_state4"])
    assert "domain_m" not in spec and "n" not in spec
    spec = {k: v for k, v in spec.items() if k not in ("generator", "fit")}
    motion.write_profile(motion.boat_profile(**spec), tmp_path / "auto.csv")
    motion.write_profile(motion.boat_profile(**spec, domain_m=400.0, n=128), tmp_path / "given.csv")
    assert (tmp_path / "auto.csv").read_bytes() == (tmp_path / "given.csv").read_bytes()


@pytest.fixture(scope="module")
def small_rig(solver, tmp_path_factory):
    """The coarse rig's config and lookup table, as files for the CLI."""
    import yaml
    from conftest import SMALL_RIG_CONFIG

    d = tmp_path_factory.mktemp("rig")
    (d / "config.yaml").write_text(yaml.safe_dump(SMALL_RIG_CONFIG))
    solver.table.save(d / "t.npz")
    return ["--config", str(d / "config.yaml"), "--table", str(d / "t.npz")]


def test_cli_profile_boat_chooses_the_grid(small_rig, tmp_path, capsys):
    """psr profile boat --sea-state 7 was refused on the 400 m default: now made on the grid
    that holds it, named in its header; --sea-state 4's file is the 400 m x 128 one; an
    explicit --domain that cannot hold the sea is still refused."""
    from psr.cli import main

    def run(*argv):
        return main(["profile", "boat", *argv, "--fit", "scale", *small_rig])

    assert run("--sea-state", "7", "--duration", "5", "--out", str(tmp_path / "s7.csv")) == 0
    assert "# domain_m: 1500.0\n# n: 128\n" in (tmp_path / "s7.csv").read_text()
    assert run("--sea-state", "4", "--duration", "20", "--out", str(tmp_path / "auto.csv")) == 0
    assert run("--sea-state", "4", "--duration", "20", "--domain", "400", "--n", "128",
               "--out", str(tmp_path / "given.csv")) == 0
    assert (tmp_path / "auto.csv").read_bytes() == (tmp_path / "given.csv").read_bytes()
    capsys.readouterr()
    assert run("--sea-state", "7", "--domain", "400", "--out", str(tmp_path / "no.csv")) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "argument --domain:" in err and "simulate a 1500 m domain" in err, err
    assert not (tmp_path / "no.csv").exists()


def test_cli_size_chooses_the_grid(tmp_path, capsys, monkeypatch):
    """psr size --sea-state 6 was refused on the 400 m default: now sized on the grid that
    holds the sea."""
    import json
    from pathlib import Path

    from psr.cli import main

    monkeypatch.chdir(Path(__file__).parents[1])
    # one record (--seeds 1): the grid is the point here; 40 realisations of sea state 6 need 2.94 m/s
    assert main(["size", "--sea-state", "6", "--duration", "10", "--payload-kg", "15", "--seeds", "1", "--top6",
                 str(tmp_path / "none.csv"), "--out", str(tmp_path / "rig"), "--json"]) == 0, capsys.readouterr().err
    assert json.loads(capsys.readouterr().out)["ok"] is True
    assert json.loads((tmp_path / "rig" / "sizing.json").read_text())["ok"] is True


@pytest.mark.parametrize("command", [("profile", "boat"), ("size",)])
def test_help_says_how_the_grid_is_chosen(command, capsys):
    from psr.cli import main

    assert main([*command, "--help"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "--domain DOMAIN simulated sea, m square (default: 400 m, or larger when the sea's peak wavelength " \
           "needs it" in out, out
    assert "--n N modes per side (default: 128, or more when --domain is given" in out


@pytest.mark.parametrize("call", [
    lambda: waves.sea("jonswap", significant_height_m=10**400, peak_period_s=5.0),
    lambda: waves.frequency_spectrum("jonswap", [0.1], 1.0, 10**400),
])
def test_an_integer_no_float_holds_is_a_wave_error(call):
    """A sea parameter of 400 digits raised an OverflowError (a traceback) where any other
    non-finite value is one WaveError naming the parameter: one finiteness test
    (psr.validation.finite) for both."""
    with pytest.raises(waves.WaveError, match=r"must be a finite number .*, got 1000000"):
        call()


def test_a_sea_no_grid_holds_names_the_parameter_and_which_way():
    """Waves longer than any grid of at most MAX_DOMAIN_M holds: the Phillips sea says to
    lower its wind, the others name their peak period; one rule of words for both."""
    key, why = waves.grid_problem("phillips", significant_height_m=1.0, peak_period_s=None, wind_speed_mps=300.0,
                                  domain_m=400.0, n=128)
    assert key == "wind_speed_mps"
    assert why.endswith("no domain of 1 to 100000 m with at most 512 modes per side holds waves this long: "
                        "lower the wind speed")
    key, why = waves.grid_problem("jonswap", significant_height_m=1.0, peak_period_s=200.0, domain_m=400.0, n=128)
    assert key == "peak_period_s" and why.endswith("at most 512 modes per side holds waves this long")
