"""Rig export: a profile becomes the file the rig's controller runs (docs/export.md).

Profile -> slider heights at every tick (the inverse solver, warm-started along the
series) -> a lead-in from home and a lead-out back to it -> motor steps per tick,
rounded with the remainder carried (the position is rounded, never the step, so it
cannot drift) -> the commanded motion, quantised as the rig will run it, solved forward
-> every safety check (:mod:`psr.safety`) -> only then a file (:mod:`psr.motionfile`).
There is no way to write a file that fails a check: change the limit in the config (the
file records the limits it passed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from . import motionfile
from .files import atomic_write, check_target, forget
from .inverse import OutOfReach
from .profile import PLAN_S_PER_SAMPLE, Profile, ProfileError, check_run
from .rates import central_differences
from .rig import Limits
from .safety import (Check, Commanded, SafetyReport, UnsafeProfile, check_commanded, check_positions,
                     explain_quantisation, follow, positions_digest)

__all__ = ["Check", "SafetyReport", "Trajectory", "UnsafeProfile", "central_differences", "check", "export",
           "fit_to_rig", "follow", "plan", "quantise", "trajectory"]

FORMATS = {"steps": motionfile.steps_text, "gcode": motionfile.gcode_text}


@dataclass
class Trajectory:
    """Commanded slider motion at every tick, lead-in and lead-out included."""

    t_s: np.ndarray
    target_m: np.ndarray  # (N, 3) heights before quantisation
    pos: np.ndarray  # (N, 3) int, steps from home after each tick
    steps: np.ndarray  # (N, 3) int, steps made in each tick
    heights_m: np.ndarray  # (N, 3) commanded (quantised) heights
    velocity_mps: np.ndarray  # smoothed (fourth-order central differences)
    accel_mps2: np.ndarray
    lead_in: int
    lead_out: int
    commanded: Commanded | None = None
    poses: dict | None = None  # forward solution at the commanded heights
    branch_ok: np.ndarray | None = None
    # the safety checks of ``pos`` as psr.safety measured them (before the plan's own
    # reachable and profile-error checks): the read-back's, where the file holds ``pos``
    checks: list | None = None
    # positions_digest of ``pos`` and the rig when they were checked: what the read-back
    # compares the file and its rig with, not ``pos`` itself (a writer could change it in place)
    checked_digest: str | None = None


#: The leads' jerk is at most 80 % of the acceleration limit per this many seconds: from
#: rest to 80 % of the limit in no less than this (2.4 m/s^3 at the default 6 m/s^2).
LEAD_JERK_S = 2.0
#: ... if a lead that long keeps it so: a longer one is not lengthened for its jerk (a
#: small acceleration limit would ask for minutes of lead).
LEAD_GENTLE_S = 10.0
#: The quintic's coefficients (tau^0 .. tau^5) from its ends: the inverse of the map from
#: them to the position and its first two derivatives at tau = 0, then at tau = 1.
_QUINTIC = np.linalg.inv(np.array([[math.perm(n, k) * (1.0 if tau == 1 or n == k else 0.0) for n in range(6)]
                                   for tau in (0, 1) for k in range(3)]))


def _lead(start, end, limits: Limits, tick_hz: float, travel_m, spread_m) -> np.ndarray:
    """A quintic move of the sliders between two states, each the position, speed and
    acceleration of the three sliders (a (3, 3) array: m, m/s, m/s^2): the written
    acceleration joins the profile without a step. Over the fewest whole ticks that keep
    it within 80 % of the speed and acceleration limits (the ends' own, where larger),
    its jerk within 80 % of the acceleration limit per LEAD_JERK_S, and inside: each
    slider within ``travel_m`` (low, high: the rail less its margin), each difference of
    two sliders' heights within ``spread_m`` (low, high: the profile's own, home's 0
    included; the differences set the tilt). Where no move of at most LEAD_GENTLE_S is
    that gentle (a profile that starts fast close to the rail's end), the jerk is let go
    first; where none stays inside (a jagged profile's end: its acceleration, matched,
    would carry the lead away), the lead joins at rest in acceleration (the profile's
    own step there); then the limits go (the move least over them: the safety checks
    decide). Excludes the start, includes the end."""
    vmax, amax = 0.8 * limits.speed_mps, 0.8 * limits.acceleration_mps2
    start, end = np.asarray(start, float), np.asarray(end, float)
    tau = np.linspace(0, 1, 201)[:, None]
    powers = np.arange(6)
    # the k-th derivative of each power of tau, on tau
    d = [tau ** np.clip(powers - k, 0, None) * np.array([math.perm(p, k) for p in powers], float)
         for k in (1, 2, 3)]
    bound = [max(vmax, np.abs(start[1]).max(), np.abs(end[1]).max()),
             max(amax, np.abs(start[2]).max(), np.abs(end[2]).max()), amax / LEAD_JERK_S]
    lo, hi = min(travel_m[0], start[0].min(), end[0].min()), max(travel_m[1], start[0].max(), end[0].max())
    at_rest = [start.copy(), end.copy()]
    at_rest[0][2] = at_rest[1][2] = 0.0  # the join at rest in acceleration
    best = None  # (rank, how far over the speed and acceleration bounds, n, coefficients)
    for first, last in ((start, end), at_rest):
        n = max(int(math.ceil(tick_hz)), 2)
        while n <= 600 * tick_hz:
            T = n / tick_hz
            scale = (T ** np.arange(3))[:, None]  # d/dtau = T d/dt
            c = _QUINTIC @ np.concatenate([first * scale, last * scale])  # (6, 3)
            speed, accel, jerk = (np.abs(dk @ c).max() / T ** (k + 1) / b
                                  for k, (dk, b) in enumerate(zip(d, bound)))
            path = (tau ** powers) @ c
            spread = path - np.roll(path, 1, axis=1)
            outside = max(0.0, lo - path.min(), path.max() - hi, spread_m[0] - spread.min(),
                          spread.max() - spread_m[1])  # metres
            fits = speed <= 1 and accel <= 1
            matched = first is start
            # the first of: all within; all but the jerk; all but the acceleration matched;
            # the speed and acceleration only, least outside; else the move least over them
            rank = (0 if jerk <= 1 and T <= LEAD_GENTLE_S else 1) if fits and not outside and matched else \
                2 if fits and not outside else 3 if fits else 4
            over = outside if rank == 3 else 0.0 if fits else max(speed, accel)
            if best is None or rank < best[0] or (rank == best[0] and over < 0.99 * best[1]):  # 1 %: no
                best = (rank, over, n, c)  # minutes of lead for a hair less
            if rank == 0 or (best[0] < 4 and T > LEAD_GENTLE_S):
                break
            n = int(math.ceil(n * 1.25))
        if best[0] <= 1:
            break
    n, c = best[2:]
    t = (np.arange(1, n + 1) / n)[:, None]
    return (t ** powers) @ c


def _end_state(heights: np.ndarray, tick_hz: float, at_end: bool) -> np.ndarray:
    """Position, speed and acceleration (a (3, 3) array) of the profile at its first (or
    last) sample: those there of the parabola through its first (last) three samples,
    whose second difference is the profile's own next to the join."""
    k = min(3, len(heights))
    h = heights[len(heights) - k:] if at_end else heights[:k]
    t = (np.arange(k) - (k - 1 if at_end else 0)) / tick_hz  # time from the sample joined
    state = np.zeros((3, 3))
    fit = np.polynomial.polynomial.polyfit(t, h, k - 1) if k > 1 else h[:1]
    for d in range(fit.shape[0]):
        state[d] = math.factorial(d) * fit[d]
    return state


def quantise(target_m: np.ndarray, home_m: float, steps_per_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Positions (steps from home) and steps per tick for target heights (N, 3).

    The position is rounded, and each tick's steps are the difference of rounded
    positions: the remainder is carried, so the steps add up to the rounded final
    position and the commanded position never drifts."""
    pos = np.rint((np.asarray(target_m) - home_m) * steps_per_m).astype(np.int64)
    return pos, np.diff(pos, axis=0, prepend=np.zeros((1, pos.shape[1]), np.int64))


def trajectory(solver, profile: Profile, commanded: bool = True) -> Trajectory:
    """Slider heights for every sample of the profile (exact inverse along the series),
    with a lead-in from home and a lead-out back to it, and the motor steps. Without
    ``commanded`` the commanded motion (its heights, rates and the Commanded they come
    from) is left out: the checks then build it a block at a time (the export of a
    million samples in bounded memory)."""
    rig = solver.rig
    tick_hz = rig.tick_hz
    motionfile.check_rate(profile, tick_hz)
    for name in ("roll_deg", "pitch_deg", "heave_m"):
        values = getattr(profile, name)
        if not np.all(np.isfinite(values)):
            k = int(np.argmax(~np.isfinite(values)))
            raise OutOfReach(f"sample {k} (t = {profile.t_s[k]:.2f} s profile time): {name} is {values[k]}", sample=k)
    heights = solver.series_heights_m(profile.roll_deg, profile.pitch_deg, profile.heave_m)
    home = np.full(3, rig.home_height_m)
    at_home = np.concatenate([home[None], np.zeros((2, 3))])  # at rest
    # Join the profile at its own speed and acceleration at either end: a lead at
    # rest in acceleration there steps the acceleration by about 1 m/s^2 (issue 27).
    rail = (rig.travel_m[0] + rig.limits.rail_margin_m, rig.travel_m[1] - rig.limits.rail_margin_m)
    spread = heights - np.roll(heights, 1, axis=1)
    spread = (min(0.0, spread.min()), max(0.0, spread.max()))
    lead_in = _lead(at_home, _end_state(heights, tick_hz, False), rig.limits, tick_hz, rail, spread)[:-1]
    lead_out = _lead(_end_state(heights, tick_hz, True), at_home, rig.limits, tick_hz, rail, spread)
    target = np.concatenate([home[None], lead_in, heights, lead_out])
    pos, steps = quantise(target, rig.home_height_m, rig.steps_per_m)
    if not commanded:
        return Trajectory(np.arange(len(pos)) / tick_hz, target, pos, steps, None, None, None, 1 + len(lead_in),
                          len(lead_out))
    cmd = Commanded.from_positions(rig, pos)
    return Trajectory(cmd.t_s, target, pos, steps, cmd.heights_m, cmd.smooth_speed_mps, cmd.smooth_accel_mps2,
                      1 + len(lead_in), len(lead_out), cmd)


def check(rig, traj: Trajectory) -> SafetyReport:
    """Every safety check on the commanded (quantised) motion (:func:`psr.safety.check_commanded`).
    Takes the rig (an object with a ``rig`` attribute, such as an inverse solver, is
    accepted too). Nothing is written here."""
    rig = getattr(rig, "rig", rig)
    if traj.commanded is None:  # block by block from the positions: the same figures (tests/test_long_runs.py)
        report, traj.poses, traj.branch_ok = check_positions(rig, traj.pos)
    else:
        report, traj.poses, traj.branch_ok = check_commanded(rig, traj.commanded)
    traj.checks = [replace(c) for c in report.checks]
    traj.checked_digest = positions_digest(traj.pos, rig)
    return explain_quantisation(rig, report)


def plan(solver, profile: Profile, phase=None, commanded: bool = True) -> tuple[Trajectory | None, SafetyReport]:
    """The trajectory and its safety report; an unreachable sample fails the report's
    first check instead of raising. The one test of whether the rig can run a profile:
    ``psr check``, the export and fitting a profile to the rig all decide by it.
    ``phase``, if given, is called with "plan" and "check" as each begins (a progress bar).
    Without ``commanded`` the trajectory keeps no commanded motion (:func:`trajectory`):
    the same report, in bounded memory."""
    phase = phase or (lambda name: None)
    Limits(**solver.rig.limits.as_dict())  # refuses to start on a limit that is not finite and in range
    check_run(len(profile), PLAN_S_PER_SAMPLE, solver.rig.tick_hz, "plan and check", "the profile is",
              "split it into shorter profiles")  # before minutes of inverse solutions
    phase("plan")
    try:
        traj = trajectory(solver, profile, commanded)
    except OutOfReach as err:
        k = err.sample
        where = f"sample {k} (t = {profile.t_s[k]:.2f} s profile time)" if k is not None else "a sample"
        return None, SafetyReport([Check("reachable", False, str(err), where)])
    phase("check")
    report = check(solver.rig, traj)
    report.checks.insert(0, Check("reachable", True, f"all {len(profile)} samples, exact inverse within the constraints"))
    report.checks.append(profile_error(solver.rig, traj, profile))
    return traj, report


def profile_error(rig, traj: Trajectory, profile: Profile) -> Check:
    """The commanded motion (whole steps, solved forward) against the profile at every
    sample: the roll-pitch error within ``limits.pose_tolerance_deg`` and the heave
    error within ``limits.heave_tolerance_m``. Coarse steps (a small rig at full steps)
    miss the profile while every other check passes; only this one sees it."""
    lim = rig.limits
    a, b = traj.lead_in, len(traj.t_s) - traj.lead_out
    pose = traj.poses
    if pose is None or traj.branch_ok is None or not traj.branch_ok[a:b].all():
        return Check("profile error", False, "not measured off the physical branch", "the physical branch check")
    err = np.hypot(pose["roll_deg"][a:b] - profile.roll_deg, pose["pitch_deg"][a:b] - profile.pitch_deg)
    heave = np.abs(rig.z_r_to_heave(pose["center"][a:b, 2]) - profile.heave_m)
    limit = (f"{lim.pose_tolerance_deg:g} deg roll-pitch, {lim.heave_tolerance_m * 1e3:g} mm heave "
             "(limits.pose_tolerance_deg, heave_tolerance_m)")
    k, j = int(np.argmax(err)), int(np.argmax(heave))
    worst = (f"{err[k]:.4f} deg roll-pitch (sample {k}, t = {profile.t_s[k]:.2f} s profile time), "
             f"{heave[j] * 1e3:.3f} mm heave "
             f"(sample {j}); limit {limit}")
    bad = ~((err <= lim.pose_tolerance_deg) & (heave <= lim.heave_tolerance_m))
    if not bad.any():
        return Check("profile error", True, f"largest {worst}")
    n = int(np.argmax(bad))
    first = (f"sample {n} (t = {profile.t_s[n]:.2f} s profile time, tick {a + n}): {err[n]:.4f} deg roll-pitch, "
             f"{heave[n] * 1e3:.3f} mm heave off the profile; limit {limit}; the steps are too coarse for the "
             f"profile at {rig.steps_per_m:g} steps/m")
    return Check("profile error", False, f"{worst} ({int(bad.sum())} samples fail)", first)


def forces(solver, profile: Profile):
    """Belt forces, motor torques and margins at every sample of a profile, as the rig
    would run it (the commanded motion of :func:`trajectory`, without lead-in and lead-out);
    a :class:`psr.dynamics.ProfileForces` with ``t_s`` from the profile's first sample.
    Raises :class:`OutOfReach` for a sample out of reach."""
    from .safety import commanded_forces

    rig = solver.rig
    if rig.masses is None or rig.motor is None:
        raise ValueError("the rig has no masses and motor: configure rig.masses and rig.motors")
    traj = trajectory(solver, profile)
    corners, _ = follow(rig.design, traj.heights_m / rig.r_m)
    f = commanded_forces(rig, traj.commanded, corners)
    a, b = traj.lead_in, len(traj.t_s) - traj.lead_out
    return replace(f, t_s=np.arange(b - a) / rig.tick_hz, force_n=f.force_n[a:b], torque_nm=f.torque_nm[a:b],
                   speed_rev_s=f.speed_rev_s[a:b], available_nm=f.available_nm[a:b], margin=f.margin[a:b],
                   power_w=f.power_w[a:b], time_base="profile time")


def fit_to_rig(solver, profile: Profile, scale: bool = False) -> tuple[Profile, float]:
    """The profile if the rig can run it (:func:`plan`: every check passes); else, with
    ``scale``, the profile scaled down uniformly by the largest factor (to 0.1 %) whose
    plan passes, with the factor. Without ``scale`` a profile the rig cannot run raises
    :class:`ProfileError` naming the checks that fail, first and worst."""
    from . import progress

    _, report = plan(solver, profile)
    if report.ok:
        return profile, 1.0
    if not scale:
        raise ProfileError("the profile is out of the rig's reach or limits: " + report.failure_text().split(": ", 1)[1]
                           + " (scale it down with --fit scale, or fit: scale in the config)")
    # 10 more plans: refused here, before they start, where they would run for minutes
    check_run(10 * len(profile), PLAN_S_PER_SAMPLE, solver.rig.tick_hz, "plan and check (10 plans of "
              f"{len(profile):,} samples to fit the scale)", "scaling the profile to fit is",
              "scale it yourself or fit a shorter profile")
    lo, hi = 0.0, 1.0
    with progress.phases("fitting the profile to the rig", 10) as bar:  # 10 halvings to 0.1 %
        while hi - lo > 1e-3:
            mid = 0.5 * (lo + hi)
            bar.phase(f"trying scale {mid:.3f}")
            if plan(solver, profile.scaled(mid))[1].ok:
                lo = mid
            else:
                hi = mid
    if lo == 0.0:
        raise ProfileError("no scale factor lets the rig run the profile: " + report.failure_text().split(": ", 1)[1])
    return profile.scaled(lo), lo


def texts(solver, traj: Trajectory, report: SafetyReport, formats=("steps",), source=None) -> dict[str, str]:
    """The motion files of a checked trajectory, by format; refuses an unsafe report."""
    if not report.ok:
        raise UnsafeProfile(report)
    rig = solver.rig
    header = motionfile.header_of(rig, traj.lead_in, traj.lead_out, len(traj.t_s), report, source)
    unknown = [f for f in formats if f not in FORMATS]
    if unknown:
        raise ValueError(f"unknown motion file format {unknown[0]!r} (one of {', '.join(FORMATS)})")
    return {f: FORMATS[f](rig, traj.pos, header) for f in formats}


def export(solver, profile: Profile, out, fmt: str = "steps", source=None, inputs=()) -> tuple[Trajectory, SafetyReport]:
    """Plan, check, and only if every check passes, write ``out`` (atomically).

    ``out`` is one path for ``fmt``, or a mapping of format to path (several formats in
    one call). ``inputs`` are the command's input files: none of them may be a target.
    Every target is vetted before any work, and every file is verified by the
    independent checker (:func:`psr.motionfile.verify`) before it replaces its target.
    The trajectory returned keeps what the file holds: its times, positions, steps and
    leads; the rest (``target_m``, ``heights_m``, ``velocity_mps``, ``accel_mps2``,
    ``commanded``, ``poses``, ``branch_ok``) is None (:func:`plan` keeps it all).

    Raises
    ------
    UnsafeProfile
        If any check fails; nothing is written.
    """
    targets = dict(out) if isinstance(out, dict) else {fmt: out}
    for f, path in targets.items():
        if f not in FORMATS:
            raise ValueError(f"unknown motion file format {f!r} (one of {', '.join(FORMATS)})")
        check_target(path, inputs)
    if "gcode" in targets:  # before any work: what G-code cannot carry is refused first
        motionfile.gcode_tick_ms(solver.rig.tick_hz)
        motionfile.gcode_addressable(solver.rig)
    from . import progress

    try:
        with progress.phases(f"export {len(profile)} samples", 4) as bar:
            # the commanded motion a block at a time: a million samples in bounded memory
            traj, report = plan(solver, profile, phase=bar.phase, commanded=False)
            if not report.ok:
                raise UnsafeProfile(report)
            # what the checks needed beyond the file's own ticks (the forward solution,
            # the unrounded targets), all done: freed before the texts and the read-back
            # (benchmarks/bench_endurance.py)
            traj.poses = traj.branch_ok = traj.target_m = None
            written = texts(solver, traj, report, tuple(targets), source)
            bar.phase("verify")
            for f, text in written.items():
                read_back(text, solver.rig, targets[f], checked=(traj.checked_digest, traj.checks))
            bar.phase("write")
            for f, text in written.items():
                atomic_write(targets[f], text, inputs=inputs)
    except BaseException:
        forget(targets.values())
        raise
    return traj, report


def read_back(text: str, rig, target, checked=None) -> None:
    """Read a motion file's ``text`` back as the checker would (:func:`psr.motionfile.verify`
    against ``rig``), before it may replace ``target``: raises MotionFileError naming
    ``target`` where it cannot be read back, UnsafeProfile where it reads back unsafe.
    ``checked`` (:func:`psr.safety.positions_digest` of the positions and rig, checks):
    what the plan measured; a file that reads back to exactly those positions, checked
    against that rig, keeps those checks; any other is measured again in full."""
    import tempfile

    with tempfile.TemporaryDirectory(prefix="psr-verify-") as tmp:
        path = Path(tmp) / Path(target).name
        path.write_text(text)
        try:
            v = motionfile.verify(path, rig, checked)
        except motionfile.MotionFileError as err:  # named as the output it is, not the scratch copy
            raise motionfile.MotionFileError(
                f"{target}: the file psr was about to write fails its own read-back, nothing written (a bug in "
                f"psr: please report it): {str(err).replace(str(path), str(target))}") from None
    if not v.ok:  # the export's own checks passed: a difference here is a bug in psr
        raise UnsafeProfile(v.report)
