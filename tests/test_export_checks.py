"""The checks the MuJoCo twin motivates (issue 27, item 3), measured on what a written
file commands: the lead-in and lead-out joined continuous in acceleration, the platform's
uncommanded motion (yaw, surge, sway) within limits, and a peak force that bounds a
smooth path through the written positions."""

import numpy as np
import pytest

from psr import export, motion, motionfile


@pytest.fixture(scope="module")
def boat():
    return motion.boat_profile(sea_state=4, duration_s=30, seed=2, n=32, domain_m=200)


@pytest.fixture(scope="module")
def boat_file(solver, boat, tmp_path_factory):
    out = tmp_path_factory.mktemp("checks") / "boat.steps.csv"
    export.export(solver, boat, out, source="boat.csv")
    return out


def _written_accel(path):
    """The file read back: its positions (m), the acceleration at every tick from their
    second differences (a[k] at tick k + 1) and the leads."""
    mf = motionfile.read(path)
    rig = motionfile.rig_from_header(mf.header)
    x = mf.pos / rig.steps_per_m
    return mf, rig, np.diff(x, 2, axis=0) * rig.tick_hz**2


def test_the_leads_join_the_profile_continuous_in_acceleration(boat_file):
    """The acceleration step across each join is no larger than the profile's own
    tick-to-tick step plus the quantisation (each position rounded to half a step: a
    third difference of roundings is at most 4 steps), where a lead at rest in
    acceleration steps by about 1 m/s^2 (the twin's 0.7 m/s^2)."""
    mf, rig, a = _written_accel(boat_file)
    da = np.abs(np.diff(a, axis=0))  # da[j]: a at tick j + 2 less a at tick j + 1
    n, li, lo = len(mf.pos), int(mf.header["lead_in_ticks"]), int(mf.header["lead_out_ticks"])
    m = n - lo  # the first tick of the lead-out
    quantum = 4 * rig.tick_hz**2 / rig.steps_per_m
    own = da[li:m - 3].max()  # steps whose accelerations read profile ticks alone
    for join in (li, m):
        # every step whose accelerations read a tick on either side, and one more each way
        step = da[join - 4:join + 1].max()
        assert step <= own + quantum, (join, step, own)
    assert own > 0  # a profile that moves


def test_the_leads_stay_within_the_limits(solver, boat):
    traj = export.trajectory(solver, boat)
    lim = solver.rig.limits
    lead = np.r_[0:traj.lead_in, len(traj.t_s) - traj.lead_out:len(traj.t_s)]
    assert np.abs(traj.velocity_mps[lead]).max() <= lim.speed_mps
    assert np.abs(traj.commanded.accel_mps2[lead]).max() <= lim.acceleration_mps2


# -- the uncommanded motion: yaw, surge and sway --------------------------------------------

UNCOMMANDED = {"yaw": ("yaw_deg", "deg"), "surge": ("surge_m", "m"), "sway": ("sway_m", "m")}


def _uncommanded(rig, poses) -> dict:
    """Yaw (deg), surge (y) and sway (x) (m) at every tick of a forward solution."""
    return {"yaw": poses["yaw_deg"], "surge": poses["center"][:, 1] * rig.r_m, "sway": poses["center"][:, 0] * rig.r_m}


def _tight(world, key, value):
    """The world's config with one limit set to ``value``."""
    import yaml

    from conftest import SMALL_RIG_CONFIG

    cfg = {**SMALL_RIG_CONFIG, "rig": {**SMALL_RIG_CONFIG["rig"], "limits": {key: float(value)}}}
    path = world["dir"] / f"tight_{key}.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return path


@pytest.mark.parametrize("name", list(UNCOMMANDED))
def test_uncommanded_motion_over_its_limit_is_refused_and_named(world, solver, name, tmp_path, capsys):
    """A limit at half the motion's own largest value: export refuses it, naming the first
    tick over it; `psr check` of the profile and of a file written under the default
    limits refuse it, with the check's figures in --json; the default limits pass it."""
    import json
    from dataclasses import replace

    from psr.cli import main
    from psr.inverse import InverseSolver
    from psr.rig import Limits

    key, unit = UNCOMMANDED[name]
    traj, report = export.plan(solver, world["profile"])
    assert report.ok and next(c for c in report.checks if c.name == name).ok  # the defaults pass it
    values = _uncommanded(solver.rig, traj.poses)[name]
    limit = 0.5 * np.abs(values).max()
    first = int(np.argmax(np.abs(values) > limit))
    rig = replace(solver.rig, limits=Limits(**{**solver.rig.limits.as_dict(), key: limit}))
    out = tmp_path / "x.steps.csv"
    with pytest.raises(export.UnsafeProfile) as info:
        export.export(InverseSolver(rig, solver.table), world["profile"], out)
    failing = [c for c in info.value.report.checks if not c.ok]
    assert [c.name for c in failing] == [name] and not out.exists()
    assert failing[0].first_tick == first and failing[0].first.startswith(f"tick {first} (t = ")
    assert failing[0].failing == int((np.abs(values) > limit).sum())
    # the independent checker, on a file written under the default limits
    v = motionfile.verify(world["steps"], rig)
    assert [c.name for c in v.report.checks if not c.ok] == [name]
    # psr check, the profile and the file, with the tight limit in the config
    cfg = _tight(world, key, limit)
    common = ["--config", str(cfg), "--table", str(world["table"])]
    for target in (world["prof"], world["steps"], world["gcode"]):
        assert main(["check", str(target), "--json", *common]) == 1
        got = json.loads(capsys.readouterr().out)
        check = next(c for c in got["checks"] if c["name"] == name)
        assert check["verdict"] == "fail" and check["unit"] == unit and check["slider"] is None
        assert check["first_tick"] == first and check["limit_value"] == [-limit, limit]
        assert abs(check["value"]) == pytest.approx(np.abs(values).max(), rel=1e-9)
        assert check["t_s"] == pytest.approx(check["tick"] / 10)
    assert main(["check", str(world["steps"]), *common]) == 1
    text = capsys.readouterr().out
    assert f"FAIL  {name}" in text and f"tick {first} " in text


def test_a_hand_edited_file_over_the_yaw_limit_is_refused_by_check(world, capsys):
    """The header edited to claim a loose yaw limit and rehashed: `psr check` measures
    against the config's limit, not the file's claim, and refuses it."""
    import json

    from helpers import edit_header, rehash
    from psr.cli import main

    mf = motionfile.read(world["steps"])
    yaw = np.abs(motionfile.verify(world["steps"]).pose["yaw_deg"]).max()
    edited = world["dir"] / "edited.steps.csv"
    edited.write_text(rehash(edit_header(world["steps"].read_text(), "limits", {**mf.header["limits"], "yaw_deg": 90})))
    assert motionfile.verify(edited).ok  # against its own claim it passes
    cfg = _tight(world, "yaw_deg", 0.5 * yaw)
    assert main(["check", str(edited), "--json", "--config", str(cfg), "--table", str(world["table"])]) == 1
    got = json.loads(capsys.readouterr().out)
    assert [c["name"] for c in got["checks"] if c["verdict"] == "fail"] == ["yaw"]


def test_a_psr_steps_2_file_is_still_read(world):
    """A file of the format before the uncommanded-motion limits: read, checked against
    the defaults for them."""
    from helpers import edit_header, rehash

    mf = motionfile.read(world["steps"])
    assert mf.header["format"] == "psr-steps/3"
    old = {k: v for k, v in mf.header["limits"].items() if k not in ("yaw_deg", "surge_m", "sway_m")}
    text = rehash(edit_header(edit_header(world["steps"].read_text(), "format", "psr-steps/2"), "limits", old))
    path = world["dir"] / "old.steps.csv"
    path.write_text(text)
    v = motionfile.verify(path)
    assert v.ok and v.rig.limits.yaw_deg == 10.0
    np.testing.assert_array_equal(v.file.pos, mf.pos)
    # a /3 file must record them
    path.write_text(rehash(edit_header(world["steps"].read_text(), "limits", old)))
    with pytest.raises(motionfile.MotionFileError, match="'yaw_deg' is missing"):
        motionfile.read(path) and motionfile.verify(path)


# -- the peak force of a smooth path through the written positions ---------------------------

def test_the_peak_force_bounds_a_smooth_path_through_the_written_positions(solver, boat_file):
    """A cubic spline through the file's positions (at rest at both ends, as the file
    is), its forces at ten points a tick from the same model: psr's per-tick force, the
    one its torque check and `psr forces` take, is at least the spline's peak per slider."""
    from scipy.interpolate import CubicSpline

    from psr import dynamics, safety

    rig = solver.rig
    mf = motionfile.read(boat_file)
    cmd = safety.Commanded.from_positions(rig, mf.pos)
    corners, ok = safety.follow(rig.design, cmd.heights_m / rig.r_m)
    assert ok.all()
    peak = np.abs(safety.commanded_forces(rig, cmd, corners).force_n).max(axis=0)
    spline = CubicSpline(cmd.t_s, cmd.heights_m, bc_type="clamped")
    t = np.linspace(0, cmd.t_s[-1], 10 * (len(cmd.t_s) - 1) + 1)
    h = spline(t)
    dense, ok = safety.follow(rig.design, h / rig.r_m)
    assert ok.all()
    smooth = np.abs(dynamics.slider_forces(rig.design, rig.r_m, rig.masses, h, spline(t, 1), spline(t, 2),
                                           dense.reshape(-1, 3, 3))).max(axis=0)
    assert np.all(peak >= smooth), (peak, smooth, smooth / peak - 1)


def test_the_spline_rates_are_the_cubic_spline_s_extremes_and_local(monkeypatch):
    """psr.rates.spline_rates against scipy's cubic spline through the same positions (held
    at rest well beyond the ends), its extremes within half a tick of each tick sampled
    finely; and a motion measured in pieces gets the very figures of the whole."""
    from scipy.interpolate import CubicSpline

    from psr import rates

    rng = np.random.default_rng(1)
    x = np.cumsum(np.cumsum(rng.normal(size=(60, 3)), axis=0), axis=0) * 1e-3
    v, a = rates.spline_rates(x, 10.0)
    pad = 40
    held = np.concatenate([np.repeat(x[:1], pad, axis=0), x, np.repeat(x[-1:], pad, axis=0)])
    spline = CubicSpline((np.arange(len(held)) - pad) / 10.0, held)
    for k in range(len(x)):
        t = np.linspace(k - 0.5, k + 0.5, 401) / 10.0
        for d, got in ((1, v[k]), (2, a[k])):
            s = spline(t, d)
            want = s[np.argmax(np.abs(s), axis=0), np.arange(3)]
            # the truncated inverse (8 knots either side) and the sampling: 1e-4 of the largest
            np.testing.assert_allclose(got, want, atol=1e-4 * np.abs(s).max())
    long = np.cumsum(np.cumsum(rng.normal(size=(3000, 3)), axis=0), axis=0) * 1e-4
    whole = rates.spline_rates(long, 10.0)
    monkeypatch.setattr(rates, "SPLINE_BLOCK", 97)
    pieces = rates.spline_rates(long, 10.0)
    for w, p in zip(whole, pieces):
        np.testing.assert_array_equal(w, p)
