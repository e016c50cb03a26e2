"""Sizing a rig to a requirement (psr size, docs/sizing.md), the rig's lengths in units of r,
and the scale laws."""

import math
import re
import shutil
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml

from psr import config as psr_config
from psr import export, lookup, motion, motionfile, sizing
from psr import rig as psr_rig
from psr.cli import main
from psr.dynamics import Masses, Motor, static_forces
from psr.inverse import InverseSolver
from psr.config import rig_from_config

ROOT = Path(__file__).resolve().parents[1]
CATALOGUE = ROOT / "docs" / "motors.example.yaml"
SMALL = {"rig": {"lookup_table": {"increments": 300}}}
#: A short, coarse sea: 40 s of sea state 4 on 32 x 32 modes (a few tenths of a second to make).
SEA = {"sea_state": 4, "duration_s": 40, "seed": 2, "n": 32, "domain_m": 200}
METRES = {"rail_travel_m": [0.0, 3.0], "home_height_m": 0.10, "limits": {"rail_margin_m": 0.05}}


def raw_config() -> dict:
    return yaml.safe_load((ROOT / "config.yaml").read_text())


# -- lengths in units of r ---------------------------------------------------------------

def test_the_default_config_gives_the_prototype_exactly():
    rig = rig_from_config(psr_config.load(ROOT / "config.yaml"))
    assert rig == rig_from_config({}) == rig_from_config({"rig": METRES})
    assert rig.travel_m == (0.0, 3.0) and rig.home_height_m == 0.10 and rig.limits.rail_margin_m == 0.05
    assert "rail_travel_r" in raw_config()["rig"]  # the repository's config scales with r


@pytest.mark.parametrize("k", [0.5, 1.5, 2.0, 3.7])
def test_rail_radius_alone_sets_the_scale(k):
    cfg = raw_config()
    base = rig_from_config(cfg)
    cfg["rig"]["rail_radius_m"] = 0.40 * k
    rig = rig_from_config(cfg)
    assert rig.design == base.design  # l/r, d/r, gamma: scale-free
    np.testing.assert_allclose(rig.travel_m, np.multiply(base.travel_m, k), rtol=1e-11)
    assert rig.home_height_m == pytest.approx(base.home_height_m * k, rel=1e-11)
    assert rig.limits.rail_margin_m == pytest.approx(base.limits.rail_margin_m * k, rel=1e-11)
    assert rig.limits.speed_mps == base.limits.speed_mps  # measured in metres: not scaled
    assert rig.heave_reference_r == pytest.approx(base.heave_reference_r)


def test_a_config_in_metres_keeps_its_meaning():
    rig = rig_from_config({"rig": {"rail_radius_m": 0.8, "rail_travel_m": [0.0, 3.0]}})
    assert rig.travel_m == (0.0, 3.0) and rig.home_height_m == 0.10 and rig.limits.rail_margin_m == 0.05
    rig = rig_from_config({"rig": {"rail_radius_m": 0.8}})  # nothing in metres: units of r
    assert rig.travel_m == (0.0, 6.0) and rig.home_height_m == 0.2 and rig.limits.rail_margin_m == 0.1


@pytest.mark.parametrize("rig, key", [
    ({"rail_travel_m": [0, 3], "rail_travel_r": [0, 7.5]}, "rig.rail_travel_r: give rig.rail_travel_m"),
    ({"home_height_m": 0.1, "home_height_r": 0.25}, "rig.home_height_r"),
    ({"limits": {"rail_margin_m": 0.05, "rail_margin_r": 0.125}}, "rig.limits.rail_margin_r"),
    ({"home_height_r": 7.45}, "rig.home_height_r: 2.98 m (7.45 r) is outside"),
    ({"rail_travel_r": [2, 1]}, "rig.rail_travel_r: the low end"),
    ({"rail_travel_r": [0, 0.2]}, "rig.limits.rail_margin_r: 0.05 m (0.125 r) from both ends"),
    ({"limits": {"rail_margin_r": -1}}, "rig.limits.rail_margin_r: must be"),
])
def test_lengths_in_r_are_refused_by_their_key(rig, key):
    with pytest.raises(psr_config.ConfigError, match=key.replace(".", r"\.").replace("(", r"\(").replace(")", r"\)")):
        psr_config.validate({"rig": rig})


def test_a_later_file_replaces_the_other_unit(tmp_path):
    extra = tmp_path / "metres.yaml"
    extra.write_text("rig:\n  rail_travel_m: [0.0, 2.0]\n  home_height_m: 0.2\n")
    cfg = psr_config.load_merged([ROOT / "config.yaml", extra])
    assert "rail_travel_r" not in cfg["rig"] and "home_height_r" not in cfg["rig"]
    rig = rig_from_config(cfg)
    assert rig.travel_m == (0.0, 2.0) and rig.home_height_m == 0.2 and rig.limits.rail_margin_m == 0.05
    assert psr_config.validate(cfg) == cfg  # a filled config validates as it is


# -- the scale laws ----------------------------------------------------------------------

@pytest.fixture(scope="module")
def unit_table():
    """One lookup table serves every scale: it is in units of r."""
    return lookup.build(rig_from_config(SMALL))


@pytest.mark.parametrize("k", [0.5, 2.5])
def test_scale_laws_of_the_kinematics(unit_table, k):
    """Same design at r and k r: every angle equal; the heights of a pose and the rail
    travel scale by k when the heave does; the tilt's slider motion (and speed) by k."""
    r0 = 0.40
    small = rig_from_config(SMALL)
    big = rig_from_config({"rig": {**SMALL["rig"], "rail_radius_m": r0 * k}})
    a, b = InverseSolver(small, unit_table), InverseSolver(big, unit_table)
    for roll, pitch, heave in ((0.0, 0.0, 0.0), (12.0, -7.0, 0.3), (-20.0, 15.0, -0.5)):
        x = a.exact(roll, pitch, heave)
        y = b.exact(roll, pitch, heave * k)
        np.testing.assert_allclose(y.heights_m, k * x.heights_m, rtol=1e-9)
        assert (y.roll_deg, y.pitch_deg, y.yaw_deg) == pytest.approx((x.roll_deg, x.pitch_deg, x.yaw_deg), abs=1e-7)
    # a heave in metres is the same slider motion at any r: a tilt's grows with r
    tilt = [s.exact(10.0, 5.0, 0.2).heights_m - s.exact(0.0, 0.0, 0.2).heights_m for s in (a, b)]
    heave = [s.exact(0.0, 0.0, 0.2).heights_m - s.exact(0.0, 0.0, 0.0).heights_m for s in (a, b)]
    np.testing.assert_allclose(tilt[1], k * tilt[0], rtol=1e-8)
    np.testing.assert_allclose(heave[1], heave[0], rtol=1e-8)


@pytest.mark.parametrize("k", [0.5, 3.0])
def test_scale_laws_of_the_forces(unit_table, k):
    """At fixed masses (the payload's centre and inertia scaled with the rig) the static
    belt forces are equal at r and k r; the static torque scales with the pulley alone."""
    rig = rig_from_config(SMALL)
    pose = InverseSolver(rig, unit_table).exact(15.0, -10.0, 0.0)
    m = Masses(payload_com_m=(0.02, -0.01, 0.10))
    mk = replace(m, payload_com_m=tuple(k * c for c in m.payload_com_m),
                 payload_inertia_kgm2=tuple(k * k * i for i in m.payload_inertia_kgm2))
    f = static_forces(rig.design, rig.r_m, m, pose.heights_m[None], pose.corners_r[None])
    fk = static_forces(rig.design, k * rig.r_m, mk, k * pose.heights_m[None], pose.corners_r[None])
    np.testing.assert_allclose(fk, f, rtol=1e-9)
    torque = [Motor(travel_per_rev_m=p).torque_nm(f, np.zeros_like(f)) for p in (0.1, 0.1 * k)]
    np.testing.assert_allclose(torque[1], k * torque[0], rtol=1e-12)


def test_platform_edge_for_a_footprint():
    d, turn = sizing.platform_edge_for((0.2, 0.2))
    # a centred square of side s touches the two slanted edges: d = s sqrt3 (1 + sqrt3) / 2
    assert d == pytest.approx(0.2 * math.sqrt(3) * (1 + math.sqrt(3)) / 2) and turn == 0.0
    d_long, turn_long = sizing.platform_edge_for((0.5, 0.1))
    d_wide, turn_wide = sizing.platform_edge_for((0.1, 0.5))
    assert d_long == pytest.approx(d_wide) and {turn_long, turn_wide} == {0.0, 90.0}


# -- the catalogue -----------------------------------------------------------------------

def test_the_example_catalogue():
    cat = sizing.read_catalogue(CATALOGUE)
    assert 2 <= len(cat.motors) <= 4 and all(m.name.startswith("EXAMPLE") for m in cat.motors)
    assert [m.rank for m in cat.motors] == sorted(m.rank for m in cat.motors) and cat.rank_by == "price"
    assert "NOT any" in CATALOGUE.read_text() and "EXAMPLE" in CATALOGUE.read_text()


@pytest.mark.parametrize("text, expect", [
    ("motors: []\n", "motors: must be a list of 1 to 1000 items, got a list of 0"),
    ("motors: [{name: a, torque_curve: [[0, 1], [1, 1]], rotor_inertia_kgm2: 0}]\n", "price (the ranking key)"),
    ("motors: [{name: a, torque_curve: [[1, 1], [0, 1]], rotor_inertia_kgm2: 0, price: 1}]\n", "speeds must start"),
    ("motors: [{name: a, torque_curve: [[0, 1], [1, 1]], rotor_inertia_kgm2: -1, price: 1}]\n", "rotor_inertia_kgm2"),
    ("rank_by: cost\nmotors: [{name: a, torque_curve: [[0, 1], [1, 1]], rotor_inertia_kgm2: 0, price: 1}]\n",
     "cost (the ranking key)"),
    ("motorz: []\n", "unknown key 'motorz'"),
])
def test_a_bad_catalogue_names_the_key(tmp_path, text, expect):
    path = tmp_path / "cat.yaml"
    path.write_text(text)
    with pytest.raises(sizing.SizingError, match=re.escape(expect)):
        sizing.read_catalogue(path)





# -- sizing, end to end ------------------------------------------------------------------

@pytest.fixture(scope="module")
def sized(tmp_path_factory):
    base = psr_config.load(ROOT / "config.yaml")
    # one record (as these tests were written for): the sea state's realisations have their own tests below
    spec = {"sea": SEA, "payload_kg": 15, "motors": str(CATALOGUE), "seeds": 1, "holdout_seeds": 0}
    req = sizing.requirement_from_spec(spec, base["rig"]["tick_hz"], name="ss4")
    result = sizing.size(base, req, top6=None, increments=300)
    out = tmp_path_factory.mktemp("sized")
    paths = sizing.write_outputs(result, out)
    return base, spec, result, paths


def test_sizing_names_every_binding_constraint(sized):
    _, _, result, paths = sized
    assert result.ok, result.failure_line()
    what = {d.what: d for d in result.decisions}
    assert {"l/r, d/r, gamma", "rail radius r", "rail travel", "frame height", "motor", "pulley (travel per turn)"} <= set(what)
    assert what["rail radius r"].binding == "platform footprint"  # 0.2 x 0.2 m needs d >= 0.473 m
    assert result.r_m == pytest.approx(0.415) and result.chosen.design.l == 0.975  # no ranking: the built design
    assert what["rail travel"].binding == "heave" and what["motor"].binding in ("torque", "speed")
    assert "no study ranking" in result.design_source
    for p in paths.values():
        assert p.exists() and p.stat().st_size > 0
    text = paths["report"].read_text()
    assert "binding constraint" in text and "sizing.png" in text and "PASS  torque" in text


def test_the_screen_holds_the_margins_the_safety_checks_hold(sized):
    """One margin rule (issue 24.4): the screen's tightened design is the ball-joint limit
    and the Eq. 16 floor that the verified plan's checks quote, from safety's one function."""
    from psr import safety

    _, _, result, _ = sized
    rig = result.rig
    lim = rig.limits
    m = safety.export_margins(rig.design.ball_joint_limit_deg, rig.constraints.eq16,
                              lim.ball_joint_margin_deg, lim.eq16_margin_deg)
    checks = {c.name: c for c in result.reports[0].checks}
    assert (checks["ball joint"].limit_value, checks["Eq. 16"].limit_value) == (m.ball_joint_deg, m.eq16_floor_deg)
    tight, constraints = sizing.margined(result.chosen.design, result.config)
    assert tight.ball_joint_limit_deg == m.ball_joint_deg and constraints.eq16 == m.eq16


def test_the_screen_measures_per_tick_rates_as_the_controller_runs_them(sized):
    """One per-tick rate rule (issue 24.4): rates.tick_rates gives a motion file's
    per-tick speed and acceleration exactly, and the screen's rates are its interior."""
    from psr import rates, safety

    _, _, result, _ = sized
    rig = result.rig
    pos = np.cumsum(np.random.default_rng(3).integers(-40, 41, (50, 3)), axis=0)
    cmd = safety.Commanded.from_positions(rig, pos)
    speed, accel = rates.tick_rates(cmd.steps / rig.steps_per_m, rig.tick_hz)
    assert np.array_equal(speed, cmd.tick_speed_mps) and np.array_equal(accel, cmd.tick_accel_mps2)
    x = cmd.heights_m
    (v_s, v_t), (a_s, a_t) = sizing.screen_rates(x, rig.tick_hz)
    speed, accel = rates.tick_rates(np.diff(x, axis=0, prepend=x[:1]), rig.tick_hz)
    smooth_v, smooth_a = rates.central_differences(x, 1.0 / rig.tick_hz)
    inner = slice(3, len(x) - 3)  # the export's leads take the ends
    assert np.array_equal(v_t, speed[inner]) and np.array_equal(a_t, accel[inner])
    assert np.array_equal(v_s, smooth_v[inner]) and np.array_equal(a_s, smooth_a[inner])


def test_the_written_config_runs_the_requirement_end_to_end(sized, tmp_path):
    """The config psr size writes: the requirement's profile is generated from it,
    checked and exported against it, and passes every check, torque included."""
    _, _, result, paths = sized
    cfg = psr_config.load(paths["config"])
    rig = rig_from_config(cfg, str(paths["config"]))
    assert rig == result.rig and rig.r_m == result.r_m and rig.travel_m == (0.0, result.travel_m)
    assert rig.motor.travel_per_rev_m == result.pulley_m and list(cfg["profiles"]) == ["ss4"]
    solver = InverseSolver(rig, lookup.build(replace(rig, lookup_increments=300)))
    profile = motion.profile_from_spec("ss4", cfg["profiles"]["ss4"], rig)
    profile, factor = export.fit_to_rig(solver, profile)  # refuses anything the rig cannot run
    assert factor == 1.0
    steps = tmp_path / "ss4.steps.csv"
    _, report = export.export(solver, profile, steps)
    assert report.ok and {c.name for c in report.checks} >= {"torque", "rail travel", "speed", "ball joint"}
    v = motionfile.verify(steps, rig)
    assert v.ok and any(c.name == "torque" and c.ok for c in v.report.checks)


def test_a_lower_rail_ceiling_fails_by_how_much(sized):
    base, spec, result, _ = sized
    ceiling = round(result.travel_m - 0.03, 2)
    req = sizing.requirement_from_spec({**spec, "max_rail_m": ceiling}, 10.0, name="ss4")
    low = sizing.size(base, req, top6=None, increments=300)
    assert not low.ok and low.failures[0].constraint == "heave (rail ceiling)"
    assert f"the ceiling is {ceiling:g} m: short by" in low.failures[0].text
    assert "no rig meets the requirement: heave (rail ceiling)" in low.failure_line()


def test_angles_no_rig_reaches_fail_at_any_scale(tmp_path):
    src = tmp_path / "steep.csv"
    t = np.arange(101) / 10
    src.write_text("t_s,roll_deg,pitch_deg,heave_m\n" + "".join(
        f"{a:g},{40 * math.sin(a):.6f},0,0\n" for a in t))
    req = sizing.requirement_from_spec({"profiles": [str(src)], "payload_kg": 10}, 10.0)
    out = sizing.size(psr_config.load(ROOT / "config.yaml"), req, top6=None, increments=300)
    assert not out.ok and out.failures[0].constraint == "workspace angle"
    scale = float(re.search(r"fit scaled to ([0-9.]+), at any r", out.failures[0].text).group(1))
    assert 0.6 < scale < 0.8  # about 28 of the 40 degrees fit, with the margins


def test_no_motor_strong_enough():
    base = psr_config.load(ROOT / "config.yaml")
    req = sizing.requirement_from_spec({"sea": SEA, "payload_kg": 150, "counterweight_kg": 0, "seeds": 1}, 10.0)
    out = sizing.size(base, req, top6=None, increments=300)
    assert not out.ok and out.failures[0].constraint == "torque"
    assert "short by" in out.failures[0].text and "least margin of 0." in out.failures[0].text


def test_the_ranking_gives_the_designs(tmp_path):
    top6 = tmp_path / "top6.csv"
    top6.write_text("table,rank,area_deg2,l,d,gamma_deg,paper_area_deg2,paper_l,paper_d,paper_gamma_deg\n"
                    "III,1,2786.5,0.975,1.1,32,,,,\nIII,2,2783.9,0.975,1.125,31,,,,\nII,1,4318,0.825,1.325,,,,,\n")
    designs, source = sizing.candidate_designs(psr_config.validate({}), top6)
    assert [(d.l, d.d, d.gamma_deg) for _, d in designs] == [(0.975, 1.1, 32.0), (0.975, 1.125, 31.0)]
    assert "Table III ranks 1-2" in source
    top6.write_text("nonsense\n")
    with pytest.raises(sizing.SizingError, match="not the study's top6 table"):
        sizing.candidate_designs(psr_config.validate({}), top6)


ROBUST_CSV = ("table,kind,l,d,gamma_deg,area_deg2,robust_area_deg2,worst_l,worst_d,worst_gamma_deg,eq14_margin_mm\n"
              "II,robust_optimum,0.837,1.323,,4333.05,4325.86,0.835,1.320,,1.09\n"
              "III,nominal_optimum,1.085,1.066,29.79,2878.45,2629.2,1.0875,1.0685,29.29,0.01\n"
              "III,robust_optimum,1.0,1.113,30.47,2854.6,2793.6,1.0025,1.1105,29.97,2.5\n"
              "III,grid,0.975,1.1,32,2864.7,2790.1,0.9775,1.1025,31.5,1.8\n")


def test_the_robust_optimum_gives_the_design(tmp_path):
    """With the workflow's robust designs (reports/robust.csv) the sized rig takes Table
    III's robust optimum, and says what it keeps in the worst case of its build box."""
    robust, top6 = tmp_path / "robust.csv", tmp_path / "top6.csv"
    robust.write_text(ROBUST_CSV)
    top6.write_text("table,rank,area_deg2,l,d,gamma_deg,paper_area_deg2,paper_l,paper_d,paper_gamma_deg\n"
                    "III,1,2786.5,0.975,1.1,32,,,,\n")
    cfg = psr_config.validate({})
    designs, source = sizing.candidate_designs(cfg, top6, robust=robust)
    assert [(d.l, d.d, d.gamma_deg) for _, d in designs] == [(1.0, 1.113, 30.47)]
    assert "robust optimum" in source and str(robust) in source
    assert "2793.6" in source and "2854.6" in source and "1 mm" in source and "0.5 deg" in source
    # absent: the ranking, as before
    designs, source = sizing.candidate_designs(cfg, top6, robust=tmp_path / "none.csv")
    assert [(d.l, d.d) for _, d in designs] == [(0.975, 1.1)] and "robust optimum" not in source


@pytest.mark.parametrize("text, expect", [
    ("nonsense\n", "not psr's robust designs"),
    (ROBUST_CSV.replace("III,robust_optimum", "III,grid"), "no Table III robust optimum"),
    (ROBUST_CSV.replace("1.0,1.113,30.47", "1.0,nan,30.47"), "not psr's robust designs"),
])
def test_a_bad_robust_table_is_refused_in_one_line(tmp_path, text, expect):
    robust = tmp_path / "robust.csv"
    robust.write_text(text)
    with pytest.raises(sizing.SizingError, match=expect) as err:
        sizing.candidate_designs(psr_config.validate({}), None, robust=robust)
    assert str(err.value).count(str(robust)) == 1 and "\n" not in str(err.value)


@pytest.mark.parametrize("kind, expect", [("directory", "it is a directory"), ("fifo", "not a regular file")])
def test_a_robust_path_that_is_no_file_is_refused_not_read(tmp_path, kind, expect):
    """A directory or a FIFO named by --robust: one line, and no read that blocks."""
    import os

    robust = tmp_path / "robust"
    robust.mkdir() if kind == "directory" else os.mkfifo(robust)
    with pytest.raises(sizing.SizingError, match=expect):
        sizing.candidate_designs(psr_config.validate({}), None, robust=robust)


def test_psr_size_says_the_worst_case_it_was_sized_with(tmp_path):
    robust = tmp_path / "robust.csv"
    robust.write_text(ROBUST_CSV)
    out = tmp_path / "sized"
    argv = ["size", "--sea-state", "3", "--payload-kg", "5", "--motors", str(CATALOGUE), "--seeds", "1",
            "--holdout-seeds", "0", "--duration", "20", "--robust", str(robust), "--top6", str(tmp_path / "no.csv"),
            "--out", str(out)]
    assert main(argv) == 0
    text = (out / "sizing.md").read_text()
    assert "robust optimum" in text and "2793.6" in text
    written = yaml.safe_load((out / "config.yaml").read_text())["rig"]
    assert (written["arm_length_r"], written["platform_edge_r"], written["mounting_angle_deg"]) == (1.0, 1.113, 30.47)


# -- the CLI and the workflow ------------------------------------------------------------

@pytest.mark.parametrize("argv, expect", [
    (["--payload-kg", "nan", "--sea-state", "4"], "argument --payload-kg: must be a finite number in [0, 10000]"),
    (["--sea-state", "4"], "argument --payload-kg: required"),
    (["--payload-kg", "10"], "argument --sea-state: give the sea"),
    (["--payload-kg", "10", "--sea-state", "4", "--footprint", "0.2", "-1"], "argument --footprint"),
    (["--payload-kg", "10", "--sea-state", "4", "--max-rail-m", "0"], "argument --max-rail-m"),
    (["--payload-kg", "10", "--sea-state", "4", "--pulleys", "0.1", "inf"], "argument --pulleys"),
    (["--payload-kg", "10", "--sea-state", "4", "--duration", "1e9"], "argument --duration"),
    (["--payload-kg", "10", "--sea-state", "4", "--motors", "nope.yaml"], "argument --motors: nope.yaml"),
    (["--payload-kg", "10", "--requirement", "nope"], "argument --requirement: no sizing.nope"),
    (["--payload-kg", "10", "--sea-state", "4", "--name", "../x"], "argument --name"),
    (["--payload-kg", "10", "--sea-state", "4", "--seeds", "0"], "argument --seeds: must be an integer in [1, 200]"),
    (["--payload-kg", "10", "--sea-state", "4", "--holdout-seeds", "1.5"], "argument --holdout-seeds: must be"),
    (["--payload-kg", "10", "--profile", "x.csv", "--seeds", "3"], "argument --seeds: only a sea has realisations"),
    (["--payload-kg", "10", "--sea-state", "4", "--seed", "4294967290"], "seeds: the realisations run to seed"),
])
def test_size_refuses_bad_options_in_one_line(argv, expect, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    shutil.copy(ROOT / "config.yaml", tmp_path / "config.yaml")
    status = main(["size", *argv, "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.splitlines()
    assert status in (1, 2) and len(err) == 1 and err[0].startswith("psr size: ") and expect in err[0], err
    assert not (tmp_path / "out").exists()


def test_size_on_the_command_line(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(ROOT)
    argv = ["size", "--sea-state", "4", "--duration", "30", "--n", "32", "--domain", "200", "--payload-kg", "15",
            "--seeds", "1", "--holdout-seeds", "2", "--top6", str(tmp_path / "none.csv")]
    assert main([*argv, "--max-rail-m", "1.5", "--out", str(tmp_path / "low")]) == 1
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and "no rig meets the requirement: heave (rail ceiling)" in err[0] and "short by" in err[0]
    assert not (tmp_path / "low").exists()
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "config.yaml").write_text("mine: 1\n")  # an earlier sizing, or the user's own
    assert main([*argv, "--out", str(tmp_path / "out"), "--json"]) == 1
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and f"{tmp_path / 'out' / 'config.yaml'}: exists" in err[0] and "--force" in err[0], err
    assert [p.name for p in (tmp_path / "out").iterdir()] == ["config.yaml"]
    assert (tmp_path / "out" / "config.yaml").read_text() == "mine: 1\n"
    assert main([*argv, "--out", str(tmp_path / "out"), "--json", "--force"]) == 0
    import json

    out = json.loads(capsys.readouterr().out)
    assert out["ok"] and out["rail_radius_m"] == pytest.approx(0.415) and out["min_torque_margin"] >= 1
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["config.yaml", "sizing.json", "sizing.md",
                                                                    "sizing.png"]


def test_the_workflow_sizes_only_what_the_config_asks(tmp_path):
    for name in ("Snakefile", "config.yaml"):
        shutil.copy(ROOT / name, tmp_path / name)
    shutil.copytree(ROOT / "workflow", tmp_path / "workflow")
    snakemake = str(Path(sys.executable).with_name("snakemake"))

    def jobs(*args):
        run = subprocess.run([snakemake, "-n", "-j1", *args], cwd=tmp_path, capture_output=True, text=True)
        assert run.returncode == 0, run.stdout + run.stderr
        return run.stdout

    assert "size_rig" not in jobs()  # no sizing: section, no sizing
    (tmp_path / "sizing.yaml").write_text(yaml.safe_dump(
        {"sizing": {"ss5": {"sea": {"sea_state": 5}, "payload_kg": 40, "motors": "docs/motors.example.yaml"}}}))
    (tmp_path / "docs").mkdir()
    shutil.copy(CATALOGUE, tmp_path / "docs" / "motors.example.yaml")
    planned = jobs("size", "--configfile", "sizing.yaml")
    assert "reports/sizing/ss5/config.yaml" in planned and "size_rig" in planned


# -- text psr writes (psr/quoting.py) ----------------------------------------------------

HOSTILE = ["EVIL\nsizing: {x: {payload_kg: 1}}\n#", "a \"quoted\" 'name'", "pipe | cell", "back`tick ``` fence",
           "# heading", "---", "=1+2", "+1", "-1", "@SUM(A1)", "\ttab", "nul\x00", "bell\x07", "cr\rx", "nel\x85x",
           "ls\u2028x", "ps\u2029x", "rtl\u202eevil", "\ufeffbom", "esc\x1b[31m", "<script>alert(1)</script>",
           "*bold* _it_ [link](http://x) ![img](x) &amp;", "1. list", "back\\slash\\", "  spaced  ", "comma, here",
           "ünïcødé 日本 😀", "$x^2$", "~~gone~~"]


@pytest.mark.parametrize("text", HOSTILE)
def test_yaml_text_reads_back_as_data(text):
    from psr import quoting

    scalar = quoting.yaml_scalar(text)
    assert "\n" not in scalar and "\r" not in scalar
    assert yaml.safe_load(f"key: {scalar}\n") == {"key": text}
    assert yaml.safe_load(f"{scalar}: 1\n") == {text: 1}  # as a key too
    assert yaml.safe_load(f"a: [{scalar}, 2]\n") == {"a": [text, 2]}  # in flow context
    assert yaml.safe_load(f"# {quoting.yaml_comment(text)}\nx: 1\n") == {"x": 1}  # a comment stays one
    assert yaml.safe_load(f"# {quoting.yaml_scalar(text)}\nx: 1\n") == {"x": 1}


def _markdown(text: str):
    from markdown_it import MarkdownIt

    return MarkdownIt("commonmark").enable("table").parse(text)


def _inline_types(tokens) -> set:
    return {t.type for t in tokens} | {c.type for t in tokens for c in (t.children or [])}


@pytest.mark.parametrize("text", HOSTILE)
def test_markdown_text_stays_in_its_cell(text):
    from psr import quoting

    cell = quoting.markdown_cell(text)
    tokens = _markdown(f"| a | b |\n| --- | --- |\n| {cell} | z |\n\n- motors: {cell}\n\n{cell}\n")
    kinds = _inline_types(tokens)
    assert [t.type for t in tokens].count("td_open") == 2  # one body row of two cells: no | leaked
    cells = [tokens[k + 1] for k, t in enumerate(tokens) if t.type == "td_open"]
    assert cells[1].content == "z"
    assert not kinds & {"html_inline", "html_block", "heading_open", "hr", "code_inline", "fence", "code_block",
                        "link_open", "image", "em_open", "strong_open", "s_open", "ordered_list_open",
                        "softbreak", "hardbreak"}, kinds
    shown = "".join(c.content for c in cells[0].children if c.type == "text")
    assert shown == quoting.one_line(text).strip(" ")  # what the text held, visible
    assert [t.type for t in tokens].count("bullet_list_open") == 1


@pytest.mark.parametrize("text", HOSTILE)
def test_csv_text_is_one_field_and_never_a_formula(text):
    import csv
    import io

    from psr import quoting

    field = quoting.csv_field(text)
    rows = list(csv.reader(io.StringIO(f"{field},next\n")))
    assert len(rows) == 1 and len(rows[0]) == 2 and rows[0][1] == "next"
    assert not rows[0][0].startswith(("=", "+", "-", "@", "\t", "\r"))
    lead = "'" if text.startswith(("=", "+", "-", "@", "\t", "\r")) else ""
    assert rows[0][0] == quoting.one_line(lead + text)


def test_plain_text_is_written_as_it_is():
    from psr import quoting

    for text in ("EXAMPLE-34-8.5Nm", "boat, sea state 4, Hs 1.88 m, 120 s, seed 1", "ünïcødé 日本"):
        assert quoting.yaml_comment(text) == text
        assert quoting.csv_field(text) == (f'"{text}"' if "," in text else text)
    assert quoting.markdown_cell("EXAMPLE-34-8.5Nm") == "EXAMPLE-34-8.5Nm"
    with pytest.raises(quoting.QuotingError, match="unknown target"):
        quoting.quote("x", "html")


@pytest.mark.parametrize("name, expect", [
    ('"EVIL\\nsizing: {x: {payload_kg: 1}}\\n#"', "motors[0].name: U+000A (a control character)"),
    ('"rtl\\u202Eevil"', "motors[0].name: U+202E (a format character)"),
    ('"   "', "motors[0].name: blank"),
])
def test_a_catalogue_name_that_is_not_plain_text_is_refused(tmp_path, name, expect):
    path = tmp_path / "cat.yaml"
    path.write_text(f"motors: [{{name: {name}, torque_curve: [[0, 1], [1, 1]], rotor_inertia_kgm2: 0, price: 1}}]\n")
    with pytest.raises(sizing.SizingError, match=re.escape(f"{path}: {expect}")):
        sizing.read_catalogue(path)
    path.write_text("motors: [{name: a, torque_curve: [[0, 1], [1, 1]], rotor_inertia_kgm2: 0, price: 1, "
                    "supplier: \"x\\ny\"}]\n")
    with pytest.raises(sizing.SizingError, match=re.escape(f"{path}: motors[0].supplier: U+000A")):
        sizing.read_catalogue(path)


def test_hostile_names_reach_the_written_files_as_data(sized, tmp_path):
    """A motor named to inject a sizing: section, and a profile path with every kind of
    markup: the config.yaml reads back with the sized keys only, the report's tables keep
    their columns, and no heading, HTML or fence comes from the text."""
    _, _, result, _ = sized
    evil = "EVIL\nsizing: {x: {payload_kg: 1}}\n#| `x` <b>"
    hostile = replace(result, motor=replace(result.motor, name=evil),
                      requirement=replace(result.requirement, labels=[f"profile a|b\n# H\n```\n{evil}"],
                                          catalogue=replace(result.requirement.catalogue, source="c\n---\n|x|")))
    hostile.decisions = [replace(d, value=evil) if d.what == "motor" else d for d in result.decisions]
    text = sizing.config_text(hostile)
    cfg = yaml.safe_load(text)
    assert "sizing" not in cfg and set(cfg) == set(yaml.safe_load(sizing.config_text(result)))
    assert all(line.startswith("#") for line in text.split("\n")[:6])
    md = sizing.report_markdown(hostile)
    plain = sizing.report_markdown(result)
    tokens, clean = _markdown(md), _markdown(plain)
    count = lambda toks, kind: [t.type for t in toks].count(kind)  # noqa: E731
    for kind in ("heading_open", "table_open", "tr_open", "td_open", "fence", "hr", "bullet_list_open"):
        assert count(tokens, kind) == count(clean, kind), kind
    assert "html_inline" not in _inline_types(tokens) and "html_block" not in _inline_types(tokens)
    assert len(sizing.summary(hostile).splitlines()) == len(sizing.summary(result).splitlines())  # the terminal's


#: A calm sea whose heave and tilt need less rail than home does (sea state 1, on a grid that
#: holds it, needs 0.18 m: more than home's 0.16 m, so it is given by Hs and Tp).
CALM = {"significant_height_m": 0.02, "peak_period_s": 4, "duration_s": 40, "seed": 2}


def test_a_calm_sea_gets_a_rail_that_holds_home():
    """A 2 cm sea needs less rail than home and its margins do: the rail is set by home
    (it used to fail on rig.home_height_m, naming no reason), and a ceiling below that
    says so."""
    base = psr_config.load(ROOT / "config.yaml")
    req = sizing.requirement_from_spec({"sea": CALM, "payload_kg": 10, "seeds": 1, "holdout_seeds": 0}, 10.0,
                                       name="calm")
    out = sizing.size(base, req, top6=None, increments=300)
    assert out.ok, out.failure_line()
    travel = {d.what: d for d in out.decisions}["rail travel"]
    assert travel.binding == "home height" and "below the high margin" in travel.why
    assert out.travel_m >= out.home_height_m + out.rail_margin_m - 1e-9
    assert all(rep.ok for rep in out.reports)
    low = sizing.size(base, replace(req, max_rail_m=round(out.travel_m - 0.02, 2)), top6=None, increments=300)
    assert not low.ok and low.failures[0].constraint == "home height" and "short by" in low.failures[0].text
    assert "rig.home_height" not in low.failure_line()


@pytest.mark.filterwarnings("ignore:All-NaN slice")  # the figure's margin plot of an all-infinite margin
def test_sizing_json_is_strict_json_where_a_margin_is_infinite(sized, tmp_path):
    """A motor that needs no torque has an infinite margin: sizing.json says null, as
    --json does (quoting.json_safe), never Python's non-JSON 'Infinity'."""
    import copy
    import json

    _, _, result, _ = sized
    idle = copy.copy(result)
    idle.forces = [replace(f, margin=np.full_like(f.margin, np.inf)) for f in result.forces]
    paths = sizing.write_outputs(idle, tmp_path)

    def refuse(name):
        raise ValueError(f"not JSON: {name}")

    doc = json.loads(paths["json"].read_text(), parse_constant=refuse)
    assert doc["min_torque_margin"] is None and doc["ok"] is True


def test_write_outputs_replaces_an_earlier_sizing_only_when_forced(sized, tmp_path):
    _, _, result, _ = sized
    (tmp_path / "sizing.md").write_text("notes of mine\n")
    with pytest.raises(sizing.SizingError, match=re.escape(f"{tmp_path / 'sizing.md'}: exists")):
        sizing.write_outputs(result, tmp_path)
    assert [p.name for p in tmp_path.iterdir()] == ["sizing.md"]
    paths = sizing.write_outputs(result, tmp_path, force=True)
    assert "binding constraint" in paths["report"].read_text()


# -- the documented examples -------------------------------------------------------------

def _size_examples() -> list[tuple[str, str]]:
    """Every ``psr size`` command line of --help, the README and docs/sizing.md: (where, line)."""
    import argparse

    from psr import cli

    parser = cli.build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices["size"]
    examples = sub.epilog.split("\n\n")[0]  # the examples; a note follows a blank line
    out = [("psr size --help", line.strip()) for line in examples.splitlines()[1:]]
    for name in ("README.md", "docs/sizing.md"):
        text = (ROOT / name).read_text()
        blocks = re.findall(r"```sh\n(.*?)```", text, re.S)
        for block in blocks:
            out += [(name, " ".join(c.split())) for c in block.replace("\\\n", " ").splitlines()
                    if c.strip().startswith("psr size")]
        inline = re.sub(r"```.*?```", "", text, flags=re.S)
        out += [(name, " ".join(c.split())) for c in re.findall(r"`(psr size [^`]*)`", inline)
                if "..." not in c]
    return out


def test_every_documented_size_example_is_runnable_as_written():
    """Each example parses (--out included: docs/sizing.md's paper case had none), names
    files the repository has, and a requirement its config holds (the --help example named
    a sizing: section config.yaml does not have); no two different ones write the same
    folder (a second would be refused without --force). With
    PSR_EXAMPLES=1 each requirement is screened too (some rig must meet it: the README's
    sea state 5 example failed on the config's 1.5 m/s): 29 s at load 9.6 on 2 cores, a sea
    of 120 s at 128 x 128 modes each, when each was one record; 327 s at load 5-9 since
    most are 40 realisations of it. The full runs and their times are in docs/sizing.md."""
    import os
    import shlex

    from psr import cli

    examples = _size_examples()
    assert {w for w, _ in examples} == {"psr size --help", "README.md", "docs/sizing.md"}
    outs, screened = [], {}
    for where, line in examples:
        words = shlex.split(line)
        args = cli.build_parser().parse_args(words[1:])
        outs.append((args.out, " ".join(words)))
        for path in (args.motors, args.config, *(args.profile or ())):
            if path:
                assert (ROOT / path).is_file(), (where, line, path)
        cfg = psr_config.load(ROOT / args.config, check_sources=False)
        name, spec = cli.size.size_spec(args, cfg)  # --requirement NAME must be in that config
        key = repr(sorted(spec.items()))
        if os.environ.get("PSR_EXAMPLES") == "1" and key not in screened:
            req = sizing.requirement_from_spec(spec, cfg["rig"]["tick_hz"], name=name, base_dir=ROOT)
            limits = psr_rig.limits_in_metres(cfg["rig"])
            (label, design), = sizing.candidate_designs(cfg, None)[0]  # a fresh clone: no ranking
            s = sizing.screen(label, design, req, cfg, 200)
            bounds = sizing.Bounds(s, req, ("r", cfg["rig"]["limits"]["rail_margin_r"]),
                                    req.speed_mps or limits["speed_mps"],
                                    req.acceleration_mps2 or limits["acceleration_mps2"])
            screened[key] = s.angles_ok and bounds.smallest_r()[0] is not None
            assert screened[key], (where, line, bounds.smallest_r()[2])
    folders = {out for out, _ in outs}
    assert len(folders) == len(set(outs)), sorted(set(outs))


def test_size_refuses_a_catalogue_that_injects_a_section(tmp_path, capsys, monkeypatch):
    """The attack of issue 22.6 on the command line: one line naming the file and the key,
    exit 1, nothing written."""
    monkeypatch.chdir(tmp_path)
    shutil.copy(ROOT / "config.yaml", tmp_path / "config.yaml")
    evil = yaml.safe_load(CATALOGUE.read_text())
    evil["motors"][-1]["name"] = "EVIL\nsizing: {x: {payload_kg: 1, sea: {sea_state: 9}}}\n#"
    (tmp_path / "evil.yaml").write_text(yaml.safe_dump(evil))
    status = main(["size", "--sea-state", "4", "--payload-kg", "15", "--motors", "evil.yaml", "--out", "out"])
    err = capsys.readouterr().err.splitlines()
    assert status == 1 and len(err) == 1, err
    assert "evil.yaml: motors[3].name: U+000A (a control character)" in err[0]
    assert not (tmp_path / "out").exists()


# -- a sea state, not one sample of it (issue 26.5) ----------------------------------------

#: 20 s of sea state 3 on 32 x 32 modes (the recorded sea): a realisation in hundredths of
#: a second, and its maxima vary from seed to seed as a 120 s record's do.
TINY_SEA = {"sea_state": 3, "duration_s": 20, "n": 32, "domain_m": 200}


@pytest.fixture(scope="module")
def sea_sized(tmp_path_factory):
    """The tiny sea sized to one realisation (seed 1, as before, 10 held out) and to the
    default set of realisations (40 held out), each written out."""
    base = psr_config.load(ROOT / "config.yaml")
    out = {}
    for name, extra in (("one", {"seeds": 1}), ("default", {"holdout_seeds": 40})):
        req = sizing.requirement_from_spec({"sea": TINY_SEA, "payload_kg": 15, **extra}, 10.0, name=name)
        result = sizing.size(base, req, top6=None, increments=300)
        assert result.ok, result.failure_line()
        out[name] = (result, sizing.write_outputs(result, tmp_path_factory.mktemp(name)))
    return out


def _plans_on_written_rig(paths, seeds):
    """Each seed of the tiny sea planned on the rig of the written config.yaml, as psr
    check and export plan it: {seed: report}."""
    cfg = psr_config.load(paths["config"])
    rig = rig_from_config(cfg, str(paths["config"]))
    solver = InverseSolver(rig, lookup.build(replace(rig, lookup_increments=300)))
    return {s: export.plan(solver, motion.boat_profile(tick_hz=rig.tick_hz, **{**TINY_SEA, "seed": s}))[1]
            for s in seeds}


def test_a_rig_sized_to_one_record_misses_the_sea_state(sea_sized):
    """The attack: sized to seed 1 alone, the rig refuses other realisations of the same
    sea (as sea state 5 with --seed 7 needed a slider below the sized rail); the held-out
    check of psr size says so, and names the seeds."""
    result, paths = sea_sized["one"]
    seas = result.seas
    assert [r.seed for r in seas.sized] == [1] and [r.seed for r in seas.held_out] == list(range(2, 12))
    failing = [r.seed for r in seas.held_out if not r.ok]
    plans = _plans_on_written_rig(paths, range(2, 12))
    assert failing == [s for s, rep in plans.items() if not rep.ok] and failing  # the same verdicts, and some fail
    worst, _, _ = seas.worst_held_out()
    assert not worst.ok and worst.seed == failing[0]
    text = paths["report"].read_text()
    assert f"{len(failing)} of 10 held-out realisations do not fit" in text


def test_a_rig_sized_to_the_sea_state_fits_unseen_realisations(sea_sized):
    """Sized to the default 40 realisations (seeds 1-40), the rig is checked against 40
    realisations it was not sized to (seeds 41-80): psr size's verdict on each is the plan's
    on the written config's rig, every one that fits has its demands within the rig, and
    no more fail than the rule allows. The rule: an unseen realisation exceeds the largest
    of N in any of the four quantities with probability at most 4/(N + 1); the count of 40
    is binomial, above 11 with probability under 0.1 % (sized to seed 1 alone, 5 of 10
    fail: the test above)."""
    from scipy.stats import binom

    result, paths = sea_sized["default"]
    seas = result.seas
    n = len(seas.sized)
    assert [r.seed for r in seas.sized] == list(range(1, 41))
    held = [r.seed for r in seas.held_out]
    assert held == list(range(41, 81)) and not set(held) & {r.seed for r in seas.sized}
    plans = _plans_on_written_rig(paths, held)
    assert [r.ok for r in seas.held_out] == [plans[s].ok for s in held]
    fit = [r for r in seas.held_out if r.ok]
    assert len(held) - len(fit) <= binom.ppf(0.999, len(held), 4 / (n + 1))
    for r in seas.sized + fit:
        assert r.ok and all(0 <= r.in_hand(k) <= 1 for k, _, _ in sizing.QUANTITIES), (r.seed, r.demand)
    for key, _, _ in sizing.QUANTITIES:
        stats = seas.statistics(key)
        assert stats["largest"] == max(r.demand[key][0] for r in seas.sized) <= stats["capacity"]
        assert stats["mean"] < stats["largest"]
    assert seas.exceedance == pytest.approx(1 / 41)
    # one record (seed 1) asks less of the rail than the sea state does
    one = sea_sized["one"][0]
    assert one.travel_m < result.travel_m
    as_json = result.as_json()["sea_state"]
    assert as_json["holdout"]["failing"] == [r.seed for r in seas.held_out if not r.ok]
    assert as_json["holdout"]["worst"]["seed"] in held


def test_one_seed_is_the_sizing_of_one_record(sea_sized, tmp_path):
    """--seeds 1 sizes to the sea as given, as psr size did before: the same rig as a
    requirement of that one profile file (no realisations)."""
    result, _ = sea_sized["one"]
    base = psr_config.load(ROOT / "config.yaml")
    p = motion.boat_profile(tick_hz=10.0, **TINY_SEA)
    path = tmp_path / "seed1.csv"
    motion.write_profile(p, path)
    req = sizing.requirement_from_spec({"profiles": [str(path)], "payload_kg": 15}, 10.0, name="file")
    again = sizing.size(base, req, top6=None, increments=300)
    assert again.seas is None and again.ok
    assert (again.r_m, again.travel_m, again.motor, again.pulley_m) == (result.r_m, result.travel_m, result.motor,
                                                                        result.pulley_m)


@pytest.mark.parametrize("extra, expect", [
    ({"seeds": 0}, "seeds: must be"),
    ({"seeds": 201}, "seeds: must be"),
    ({"holdout_seeds": -1}, "holdout_seeds: must be"),
    ({"seeds": 2.5}, "seeds: must be"),
])
def test_bad_seed_counts_are_refused_by_their_key(extra, expect):
    with pytest.raises(sizing.SizingError, match=expect):
        sizing.requirement_from_spec({"sea": TINY_SEA, "payload_kg": 15, **extra}, 10.0)


def test_seeds_without_a_sea_are_refused(tmp_path):
    with pytest.raises(sizing.SizingError, match="seeds: only a sea has realisations"):
        sizing.requirement_from_spec({"profiles": ["x.csv"], "payload_kg": 15, "seeds": 3}, 10.0)


def test_a_speed_limit_only_a_coarse_pulley_steps_is_sized():
    """3 m/s is more steps per tick than the controller issues on the middle pulley (0.2 m:
    2,400) and on the finest; the drive screen took those two only and refused the
    requirement ("config: ... 2400 steps per tick"), where 0.25 and 0.3 m step it."""
    base = psr_config.load(ROOT / "config.yaml")
    req = sizing.requirement_from_spec({"sea": TINY_SEA, "payload_kg": 15, "speed_mps": 3.0, "seeds": 1,
                                        "holdout_seeds": 0}, 10.0)
    result = sizing.size(base, req, top6=None, increments=300)
    assert result.ok, result.failure_line()
    assert result.pulley_m >= 0.25 and result.seas.held_out == []


def test_a_bound_the_sea_state_breaks_names_the_realisation_that_breaks_it():
    base = psr_config.load(ROOT / "config.yaml")
    req = sizing.requirement_from_spec({"sea": TINY_SEA, "payload_kg": 15, "seeds": 10, "max_rail_m": 1.0}, 10.0)
    result = sizing.size(base, req, top6=None, increments=300)
    assert not result.ok and result.failures[0].constraint == "heave (rail ceiling)"
    seed = int(re.search(r"rail travel \(seed (\d+) of 1-10\)", result.failures[0].text).group(1))
    heave = [float(np.max(np.abs(p.heave_m))) for p in req.profiles]  # the heave sets the rail here
    assert seed == 1 + int(np.argmax(heave))
