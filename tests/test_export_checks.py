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
