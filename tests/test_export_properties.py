"""Property tests of the export's promise: every file it writes passes the independent
checker, every file it refuses would have failed it, and a profile fitted to the rig is
always exported."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from psr import export, motion, motionfile
from psr.inverse import InverseSolver
from psr.rig import Limits


def _profile(tick_hz, seconds, heave_m, roll_deg, period_s):
    t = np.arange(int(seconds * tick_hz) + 1) / tick_hz
    w = 2 * np.pi / period_s
    ramp = np.sin(np.pi * t / t[-1]) ** 2  # from level and still, back to level
    return motion.Profile(t, roll_deg * ramp * np.sin(w * t), 0.5 * roll_deg * ramp * np.cos(w * t),
                          heave_m * ramp * np.sin(w * t + 0.3), {"tick_hz": tick_hz})


def _gcode_can_name_the_steps(rig) -> bool:
    """Whether G-code can carry this rig's steps (export refuses it first otherwise)."""
    try:
        motionfile.gcode_addressable(rig)
    except motionfile.MotionFileError:
        return False
    return True


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(tick_hz=st.one_of(st.sampled_from([2.0, 4.0, 5.0, 10.0, 20.0, 25.0, 50.0, 100.0]), st.floats(2.0, 100.0)),
       log_steps_per_m=st.floats(math.log10(800), math.log10(800_000)),
       heave_m=st.floats(0.0, 0.9), roll_deg=st.floats(0.0, 15.0), period_s=st.floats(1.5, 6.0),
       speed_factor=st.floats(0.7, 1.4), accel_factor=st.floats(0.7, 1.4), steps_factor=st.floats(0.7, 1.5))
def test_export_and_the_independent_checker_agree(solver, tmp_path_factory, tick_hz, log_steps_per_m, heave_m,
                                                  roll_deg, period_s, speed_factor, accel_factor, steps_factor):
    steps_per_m = 10**log_steps_per_m
    w = 2 * np.pi / period_s
    need_speed = max(heave_m * w * 1.3, 0.05)  # about what the motion needs (roll adds some)
    need_accel = max(heave_m * w * w * 1.3, 0.2)
    limits = Limits(speed_mps=need_speed * speed_factor, acceleration_mps2=need_accel * accel_factor,
                    steps_per_tick=max(1, int(need_speed * steps_per_m / tick_hz * steps_factor)))
    rig = replace(solver.rig, tick_hz=tick_hz, steps_per_m=steps_per_m, limits=limits)
    rig_solver = InverseSolver(rig, solver.table)
    profile = _profile(tick_hz, 6.0, heave_m, roll_deg, period_s)
    out = tmp_path_factory.mktemp("prop") / "p.steps.csv"
    formats = {"steps": out}
    if abs(1000 / tick_hz - round(1000 / tick_hz)) < 1e-9 and _gcode_can_name_the_steps(rig):
        formats["gcode"] = out.with_suffix(".gcode")
    try:
        traj, report = export.export(rig_solver, profile, formats)
    except export.UnsafeProfile as err:
        assert not any(p.exists() for p in formats.values())
        traj = export.trajectory(rig_solver, profile) if err.report.checks[0].ok else None
        if traj is None:
            return  # unreachable: there is no motion to write
        # What export would have written, claiming every check passed: the checker refuses it.
        claimed = export.SafetyReport([export.Check(c.name, True, "") for c in err.report.checks])
        header = motionfile.header_of(rig, traj.lead_in, traj.lead_out, len(traj.t_s), claimed, "")
        forged = out.with_name("forged.steps.csv")
        forged.write_text(motionfile.steps_text(rig, traj.pos, header))
        v = motionfile.verify(forged, rig)
        # the profile error needs the profile: the checker reads the file alone
        failed = {c.name for c in err.report.checks if not c.ok} - {"profile error"}
        assert {c.name for c in v.report.checks if not c.ok} == failed
        assert v.ok == (not failed)
        return
    for path in formats.values():
        v = motionfile.verify(path, rig)
        assert v.ok, v.report.text()
        np.testing.assert_array_equal(v.file.pos, traj.pos)


@settings(max_examples=4, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(heave_m=st.floats(1.0, 3.0), roll_deg=st.floats(10.0, 60.0), period_s=st.floats(2.0, 5.0))
def test_a_fitted_profile_is_always_exported(solver, tmp_path_factory, heave_m, roll_deg, period_s):
    profile = _profile(10.0, 8.0, heave_m, roll_deg, period_s)
    try:
        fitted, factor = export.fit_to_rig(solver, profile, scale=True)
    except motion.ProfileError:
        pytest.skip("no scale fits")
    out = tmp_path_factory.mktemp("fit") / "f.steps.csv"
    export.export(solver, fitted, out)  # raises UnsafeProfile if fit and export disagreed
    assert motionfile.verify(out, solver.rig).ok
    if factor < 1:
        assert not export.plan(solver, profile.scaled(min(1.0, factor + 2e-3)))[1].ok
