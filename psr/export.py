"""Rig export: a profile becomes the file the rig's controller runs (docs/export.md).

Profile -> slider heights at every tick (the inverse solver, warm-started along the
series) -> a lead-in from home and a lead-out back to it -> motor steps per tick,
rounded with the remainder carried (the position is rounded, never the step, so it
cannot drift) -> the commanded motion, quantised as the rig will run it, solved forward
-> every safety check -> only then a file. There is no way to write a file that fails a
check: change the limit in the config (the file records the limits it passed).
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .forward import evaluate_pose, forward, solve_points
from .inverse import OutOfReach
from .motion import Profile

STEPS_FORMAT = "psr-steps/1"
STEPS_COLUMNS = ("tick", "t_s", "steps_1", "steps_2", "steps_3", "pos_1", "pos_2", "pos_3")


class UnsafeProfile(ValueError):
    """A profile that fails a safety check; ``report`` has every check."""

    def __init__(self, report: "SafetyReport"):
        super().__init__(report.failure_text())
        self.report = report


@dataclass
class Check:
    name: str
    ok: bool
    summary: str  # the worst case, or why it passed
    first: str = ""  # the first failure


@dataclass
class SafetyReport:
    checks: list[Check] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return all(c.ok for c in self.checks)

    def text(self) -> str:
        lines = [f"{'PASS' if c.ok else 'FAIL'}  {c.name:16s} {c.summary}" + (f"; first {c.first}" if c.first else "")
                 for c in self.checks]
        return "\n".join(lines + [f"{'safe' if self.ok else 'UNSAFE'}: {sum(c.ok for c in self.checks)} of "
                                  f"{len(self.checks)} checks pass"])

    def failure_text(self) -> str:
        bad = [c for c in self.checks if not c.ok]
        return "unsafe motion, nothing written: " + "; ".join(f"{c.name}: first {c.first}; worst {c.summary}"
                                                               for c in bad)


@dataclass
class Trajectory:
    """Commanded slider motion at every tick, lead-in and lead-out included."""

    t_s: np.ndarray
    target_m: np.ndarray  # (N, 3) heights before quantisation
    pos: np.ndarray  # (N, 3) int, steps from home after each tick
    steps: np.ndarray  # (N, 3) int, steps made in each tick
    heights_m: np.ndarray  # (N, 3) commanded (quantised) heights
    velocity_mps: np.ndarray
    accel_mps2: np.ndarray
    lead_in: int
    lead_out: int
    poses: dict | None = None  # forward solution at the commanded heights
    branch_ok: np.ndarray | None = None


def central_differences(x: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """First and second derivatives by fourth-order central differences (the paper's
    method), along axis 0; the series is held at rest beyond its ends (it starts and ends
    at home)."""
    p = np.concatenate([x[:1], x[:1], x, x[-1:], x[-1:]])
    first = (-p[4:] + 8 * p[3:-1] - 8 * p[1:-3] + p[:-4]) / (12 * dt)
    second = (-p[4:] + 16 * p[3:-1] - 30 * p[2:-2] + 16 * p[1:-3] - p[:-4]) / (12 * dt**2)
    return first, second


def _lead(p0, v0, p1, v1, rig, tick_hz: float) -> np.ndarray:
    """A quintic move of the sliders from (p0, v0) to (p1, v1) (m, m/s), at rest in
    acceleration at both ends, over the fewest whole ticks that keep it within 80 % of the
    speed and acceleration limits. Excludes the start, includes the end."""
    lim = rig.limits
    vmax, amax = 0.8 * lim.speed_mps, 0.8 * lim.acceleration_mps2
    p0, v0, p1, v1 = (np.asarray(a, float) for a in (p0, v0, p1, v1))
    n = max(int(math.ceil(tick_hz)), 2)
    tau = np.linspace(0, 1, 201)[:, None]
    while True:
        T = n / tick_hz
        d = p1 - p0 - v0 * T
        dv = (v1 - v0) * T
        # quintic in tau with p(0)=p0, p'(0)=v0 T, p''(0)=0, p(1)=p1, p'(1)=v1 T, p''(1)=0
        c3, c4, c5 = 10 * d - 4 * dv, -15 * d + 7 * dv, 6 * d - 3 * dv
        vel = (v0 * T + 3 * c3 * tau**2 + 4 * c4 * tau**3 + 5 * c5 * tau**4) / T
        acc = (6 * c3 * tau + 12 * c4 * tau**2 + 20 * c5 * tau**3) / T**2
        if (np.abs(vel).max() <= max(vmax, np.abs(v0).max(), np.abs(v1).max()) and np.abs(acc).max() <= amax) \
                or n > 600 * tick_hz:
            break
        n = int(math.ceil(n * 1.25))
    t = (np.arange(1, n + 1) / n)[:, None]
    return p0 + v0 * T * t + c3 * t**3 + c4 * t**4 + c5 * t**5


def quantise(target_m: np.ndarray, home_m: float, steps_per_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Positions (steps from home) and steps per tick for target heights (N, 3).

    The position is rounded, and each tick's steps are the difference of rounded
    positions: the remainder is carried, so the steps add up to the rounded final
    position and the commanded position never drifts."""
    pos = np.rint((np.asarray(target_m) - home_m) * steps_per_m).astype(np.int64)
    return pos, np.diff(pos, axis=0, prepend=np.zeros((1, pos.shape[1]), np.int64))


def trajectory(solver, profile: Profile) -> Trajectory:
    """Slider heights for every sample of the profile (exact inverse along the series),
    with a lead-in from home and a lead-out back to it, and the motor steps."""
    rig = solver.rig
    tick_hz = rig.tick_hz
    if abs(profile.tick_hz - tick_hz) > 1e-9:
        raise ValueError(f"the profile is sampled at {profile.tick_hz:g} Hz, the rig ticks at {tick_hz:g} Hz")
    for name in ("roll_deg", "pitch_deg", "heave_m"):
        values = getattr(profile, name)
        if not np.all(np.isfinite(values)):
            k = int(np.argmax(~np.isfinite(values)))
            raise OutOfReach(f"sample {k} (t = {profile.t_s[k]:.2f} s): {name} is {values[k]}", sample=k)
    results = solver.series(profile.roll_deg, profile.pitch_deg, profile.heave_m)
    heights = np.array([r.heights_m for r in results])
    home = np.full(3, rig.home_height_m)
    rest = np.zeros(3)
    # Join the profile at its own speed at either end (a lead that stops there would
    # leave an acceleration spike).
    v_first = (heights[1] - heights[0]) * tick_hz if len(heights) > 1 else rest
    v_last = (heights[-1] - heights[-2]) * tick_hz if len(heights) > 1 else rest
    lead_in = _lead(home, rest, heights[0], v_first, rig, tick_hz)[:-1]
    lead_out = _lead(heights[-1], v_last, home, rest, rig, tick_hz)
    target = np.concatenate([home[None], lead_in, heights, lead_out])
    pos, steps = quantise(target, rig.home_height_m, rig.steps_per_m)
    commanded = home + pos / rig.steps_per_m
    v, a = central_differences(commanded, 1.0 / tick_hz)
    t = np.arange(len(target)) / tick_hz
    return Trajectory(t, target, pos, steps, commanded, v, a, 1 + len(lead_in), len(lead_out))


def follow(design, heights_r: np.ndarray, start_corners=None) -> tuple[np.ndarray, np.ndarray]:
    """Corners along a series of slider heights, each solved from the previous one, the
    first by continuation from the home pose; and whether each stayed on the physical branch."""
    n = len(heights_r)
    x = np.empty((n, 9))
    ok = np.ones(n, bool)
    x[0] = forward(design, heights_r[0]).corners.ravel() if start_corners is None else start_corners
    h0 = np.full(3, heights_r[0].mean())
    sign = solve_points(design, h0[None], design.home_corners(h0[0]).reshape(1, 9)).det_sign[0]
    for k in range(1, n):
        # guess: the previous corners, lifted by the sliders' mean rise (heave moves the
        # platform rigidly); a solution far from that hopped branch
        guess = x[k - 1] + np.tile([0.0, 0.0, heights_r[k].mean() - heights_r[k - 1].mean()], 3)
        sol = solve_points(design, heights_r[k][None], guess[None])
        good = sol.converged[0] and sol.det_sign[0] == sign and np.max(np.abs(sol.corners[0].ravel() - guess)) < 0.25
        if good:
            x[k] = sol.corners[0].ravel()
        else:
            ok[k] = False
            try:
                x[k] = forward(design, heights_r[k]).corners.ravel()
            except ValueError:
                x[k] = x[k - 1]
    return x, ok


def _first_and_worst(name, excess, values, limit_text, traj, unit, fmt="{:.4g}"):
    """A check from per-tick, per-slider excess over a limit (> 0 fails)."""
    bad = excess > 0
    if not bad.any():
        k, i = np.unravel_index(np.argmax(np.where(np.isfinite(excess), excess, -np.inf)), excess.shape)
        return Check(name, True, f"closest {fmt.format(values[k, i])} {unit} (slider {i + 1}, tick {k}); "
                                 f"limit {limit_text}")
    ticks, sliders = np.nonzero(bad)
    k, i = ticks[0], sliders[0]
    first = (f"tick {k} (t = {traj.t_s[k]:.2f} s), slider {i + 1}: {fmt.format(values[k, i])} {unit}, "
             f"limit {limit_text}")
    wk, wi = np.unravel_index(np.argmax(np.where(bad, excess, -np.inf)), excess.shape)
    worst = (f"tick {wk} (t = {traj.t_s[wk]:.2f} s), slider {wi + 1}: {fmt.format(values[wk, wi])} {unit} "
             f"({int(bad.sum())} ticks x sliders fail)")
    return Check(name, False, worst, first)


def check(solver, traj: Trajectory) -> SafetyReport:
    """Every safety check on the commanded (quantised) motion. Nothing is written here."""
    rig, design = solver.rig, solver.rig.design
    lim = rig.limits
    heights_r = traj.heights_m / rig.r_m
    corners, branch = follow(design, heights_r)
    pose = evaluate_pose(design, corners, heights_r)
    traj.poses, traj.branch_ok = pose, branch
    report = SafetyReport()
    ones = np.ones((len(traj.t_s), 1))
    left = (~branch)[:, None] * ones
    report.checks.append(_first_and_worst("physical branch", left - 0.5, left, "0 (stays on it)", traj,
                                          "(1 = left the branch)", "{:.0f}"))
    limit = design.ball_joint_limit_deg - lim.ball_joint_margin_deg
    report.checks.append(_first_and_worst("ball joint", pose["ball_joint_deg"] - limit, pose["ball_joint_deg"],
                                          f"{limit:g} deg ({design.ball_joint_limit_deg:g} less "
                                          f"{lim.ball_joint_margin_deg:g} margin)", traj, "deg"))
    c = rig.constraints
    if c.eq16 is not None:
        angle = np.degrees(np.arcsin(np.clip(pose["arm_normal_cos"], -1, 1)))
        floor = math.degrees(math.asin(c.eq16)) + lim.eq16_margin_deg
        report.checks.append(_first_and_worst("Eq. 16", floor - angle, angle,
                                              f">= {floor:.2f} deg (asin {c.eq16:g} + {lim.eq16_margin_deg:g} margin)",
                                              traj, "deg"))
    if c.eq14:
        report.checks.append(_first_and_worst("Eq. 14", -pose["arm_dot_rail"], pose["arm_dot_rail"], ">= 0", traj, "r"))
    lo, hi = rig.travel_m[0] + lim.rail_margin_m, rig.travel_m[1] - lim.rail_margin_m
    h = traj.heights_m
    report.checks.append(_first_and_worst("rail travel", np.maximum(h - hi, lo - h), h,
                                          f"{lo:g}..{hi:g} m (travel less {lim.rail_margin_m:g} m margin)", traj, "m"))
    report.checks.append(_first_and_worst("speed", np.abs(traj.velocity_mps) - lim.speed_mps, traj.velocity_mps,
                                          f"{lim.speed_mps:g} m/s", traj, "m/s"))
    report.checks.append(_first_and_worst("acceleration", np.abs(traj.accel_mps2) - lim.acceleration_mps2,
                                          traj.accel_mps2, f"{lim.acceleration_mps2:g} m/s^2", traj, "m/s^2"))
    report.checks.append(_first_and_worst("steps per tick", np.abs(traj.steps) - lim.steps_per_tick, traj.steps,
                                          f"{lim.steps_per_tick}", traj, "steps", "{:.0f}"))
    report.checks.append(_spikes(traj, lim))
    return report


def _spikes(traj: Trajectory, lim) -> Check:
    """A tick whose step count jumps far beyond its neighbours': the jump from their mean
    against their local level (mean |steps| over five ticks either side)."""
    s = traj.steps.astype(float)
    p = np.concatenate([s[:1], s, s[-1:]])
    jump = np.abs(s - 0.5 * (p[:-2] + p[2:]))
    kernel = np.ones(11)
    kernel[5] = 0
    level = np.stack([np.convolve(np.abs(s[:, i]), kernel / 10, mode="same") for i in range(3)], axis=1)
    allowed = np.maximum(lim.spike_factor * level, lim.spike_floor_steps)
    return _first_and_worst("spike", jump - allowed, jump, f"{lim.spike_factor:g} x the neighbours' level, "
                            f"at least {lim.spike_floor_steps} steps", traj, "steps jump", "{:.0f}")


def plan(solver, profile: Profile) -> tuple[Trajectory, SafetyReport]:
    """The trajectory and its safety report; an unreachable sample fails the report's
    first check instead of raising."""
    try:
        traj = trajectory(solver, profile)
    except OutOfReach as err:
        k = err.sample
        where = f"sample {k} (t = {profile.t_s[k]:.2f} s)" if k is not None else "a sample"
        return None, SafetyReport([Check("reachable", False, str(err), where)])
    report = check(solver, traj)
    report.checks.insert(0, Check("reachable", True, f"all {len(profile)} samples, exact inverse within the constraints"))
    return traj, report


# -- writers -----------------------------------------------------------------------------

def _header(solver, traj, report, source) -> dict:
    rig = solver.rig
    return {
        "tick_hz": rig.tick_hz, "steps_per_m": rig.steps_per_m, "home_height_m": rig.home_height_m, "r_m": rig.r_m,
        "l_r": rig.design.l, "d_r": rig.design.d, "gamma_deg": rig.design.gamma_deg,
        "ball_joint_limit_deg": rig.design.ball_joint_limit_deg, "eq16_threshold": rig.constraints.eq16,
        "rail_travel_m": list(rig.travel_m), "motor_direction": list(rig.direction),
        "limits": rig.limits.as_dict(), "source_profile": str(source), "lead_in_ticks": traj.lead_in,
        "lead_out_ticks": traj.lead_out, "ticks": len(traj.t_s),
        "checks": [f"{'PASS' if c.ok else 'FAIL'} {c.name}" for c in report.checks],
    }


def _atomic_write(path, text: str) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text)
    tmp.replace(path)


def steps_text(solver, traj, report, source) -> str:
    body = [",".join(STEPS_COLUMNS)]
    for k in range(len(traj.t_s)):
        body.append(f"{k},{traj.t_s[k]:.4f}," + ",".join(str(int(v)) for v in traj.steps[k]) + ","
                    + ",".join(str(int(v)) for v in traj.pos[k]))
    body_text = "\n".join(body) + "\n"
    header = {"format": STEPS_FORMAT, **_header(solver, traj, report, source),
              "sha256": hashlib.sha256(body_text.encode()).hexdigest()}
    return "".join(f"# {k}: {json.dumps(v) if not isinstance(v, str) else v}\n" for k, v in header.items()) + body_text


def gcode_text(solver, traj, report, source) -> str:
    rig = solver.rig
    lim = rig.limits
    per_mm = rig.steps_per_m / 1000
    lines = [f"; psr motion file (G-code for Marlin-class boards): sliders on X, Y, Z"]
    lines += [f"; {k}: {json.dumps(v) if not isinstance(v, str) else v}" for k, v in _header(solver, traj, report, source).items()]
    lines += ["; positions: millimetres from home (step 0); one G1 per tick, F makes it last one tick",
              "G21 ; millimetres", "G90 ; absolute positions",
              f"M92 X{per_mm:.6g} Y{per_mm:.6g} Z{per_mm:.6g} ; steps per mm",
              f"M201 X{lim.acceleration_mps2 * 1000:.6g} Y{lim.acceleration_mps2 * 1000:.6g} "
              f"Z{lim.acceleration_mps2 * 1000:.6g} ; max acceleration, mm/s^2",
              f"M203 X{lim.speed_mps * 1000:.6g} Y{lim.speed_mps * 1000:.6g} Z{lim.speed_mps * 1000:.6g} "
              "; max feed rate, mm/s",
              "G92 X0 Y0 Z0 ; the carriages are at home"]
    mm = traj.pos / per_mm
    dt = 1.0 / rig.tick_hz
    prev = np.zeros(3)
    for k in range(1, len(mm)):
        dist = float(np.linalg.norm(mm[k] - prev))
        if dist == 0:
            lines.append(f"G4 P{dt * 1000:.0f}")
        else:
            lines.append(f"G1 X{mm[k, 0]:.4f} Y{mm[k, 1]:.4f} Z{mm[k, 2]:.4f} F{dist / dt * 60:.3f}")
        prev = mm[k]
    return "\n".join(lines) + "\n"


def export(solver, profile: Profile, out, fmt: str = "steps", source=None) -> tuple[Trajectory, SafetyReport]:
    """Plan, check, and only if every check passes, write ``out`` (atomically).

    Raises
    ------
    UnsafeProfile
        If any check fails; nothing is written.
    """
    traj, report = plan(solver, profile)
    if not report.ok:
        raise UnsafeProfile(report)
    text = {"steps": steps_text, "gcode": gcode_text}[fmt](solver, traj, report, source or "")
    _atomic_write(Path(out), text)
    return traj, report


# -- reading back ------------------------------------------------------------------------

def read_steps(path) -> tuple[dict, np.ndarray]:
    """Header and body (N, 8 ints, t_s as float) of a steps file; refuses a body whose sha256
    differs from its header's."""
    path = Path(path)
    text = path.read_text()
    lines = text.splitlines(keepends=True)
    header, k = {}, 0
    while k < len(lines) and lines[k].startswith("#"):
        key, value = lines[k][1:].split(":", 1)
        try:
            header[key.strip()] = json.loads(value.strip())
        except json.JSONDecodeError:
            header[key.strip()] = value.strip()
        k += 1
    if header.get("format") != STEPS_FORMAT:
        raise ValueError(f"{path}: not a psr steps file (format {header.get('format')!r})")
    body = "".join(lines[k:])
    if hashlib.sha256(body.encode()).hexdigest() != header.get("sha256"):
        raise ValueError(f"{path}: the body's sha256 differs from the header's: the file was altered or cut")
    rows = [line.split(",") for line in body.splitlines()[1:]]
    data = np.array([[float(v) for v in r] for r in rows])
    return header, data


def replay(solver, path, profile: Profile | None = None) -> dict:
    """Integrate a steps file back to heights, solve forward, compare with the profile.

    Returns dict with the replayed ``t_s, roll_deg, pitch_deg, heave_m`` over the
    profile's ticks, and ``max_error_deg``, ``rms_error_deg``, ``max_heave_error_m``.
    """
    header, data = read_steps(path)
    rig = solver.rig
    steps, pos = data[:, 2:5].astype(np.int64), data[:, 5:8].astype(np.int64)
    integrated = np.cumsum(steps, axis=0)
    if not np.array_equal(integrated, pos):
        k = int(np.argmax(np.any(integrated != pos, axis=1)))
        raise ValueError(f"{path}: tick {k}: the steps do not add up to the positions")
    heights_r = (header["home_height_m"] + integrated / header["steps_per_m"]) / header["r_m"]
    corners, ok = follow(rig.design, heights_r)
    pose = evaluate_pose(rig.design, corners, heights_r)
    a, b = header["lead_in_ticks"], len(data) - header["lead_out_ticks"]
    out = {"t_s": data[a:b, 1] - data[a, 1], "roll_deg": pose["roll_deg"][a:b], "pitch_deg": pose["pitch_deg"][a:b],
           "heave_m": rig.z_r_to_heave(pose["center"][a:b, 2]), "branch_ok": bool(ok.all())}
    if profile is not None:
        if len(profile) != b - a:
            raise ValueError(f"{path}: {b - a} profile ticks, the profile has {len(profile)} samples")
        err = np.hypot(out["roll_deg"] - profile.roll_deg, out["pitch_deg"] - profile.pitch_deg)
        out.update(max_error_deg=float(err.max()), rms_error_deg=float(np.sqrt(np.mean(err**2))),
                   max_heave_error_m=float(np.max(np.abs(out["heave_m"] - profile.heave_m))))
    return out
