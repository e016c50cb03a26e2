"""Safety checks on commanded motion: what a motion file makes the rig do (docs/export.md).

Every check here reads only the rig and the commanded positions, in whole steps from
home at every tick, exactly as the controller executes them. The export runs them on
the motion it is about to write, and the independent checker (:mod:`psr.motionfile`)
runs the same measurements again on the positions it reads back from a written file, so
a file that export writes passes the checker and a file export refuses fails it (but
for the export's profile error check, which needs the profile).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .forward import evaluate_pose, follow  # noqa: F401 (follow: re-exported, its home is psr.forward)
from .rig import Limits, Rig


class UnsafeProfile(ValueError):
    """Motion that fails a safety check; ``report`` has every check."""

    def __init__(self, report: "SafetyReport"):
        super().__init__(report.failure_text())
        self.report = report


#: The time base of every check's ``t``: the motion file's own clock, tick / tick rate from
#: its first tick (home), lead-in included; a profile's time is this less the lead-in.
TIME_BASE = "file time"


@dataclass
class Check:
    name: str
    ok: bool
    summary: str  # the worst case, or why it passed
    first: str = ""  # the first failure
    # The same as figures (None where the check has none): the worst failing tick's (or,
    # passing, the closest one's) measured value, its tick and slider (1-3), the limit
    # (text, and its number or [low, high] where it has one); the first failure's tick,
    # slider and value; how many ticks x sliders fail.
    value: float | None = None
    unit: str = ""
    tick: int | None = None
    slider: int | None = None
    limit: str = ""
    limit_value: float | list | None = None
    first_tick: int | None = None
    first_slider: int | None = None
    first_value: float | None = None
    failing: int | None = None

    def as_json(self, tick_hz: float | None = None, lead_in_ticks: int | None = None) -> dict:
        """This check as one JSON object (docs/export.md, "--json"): ``t_s`` in file time,
        ``profile_t_s`` in profile time (the file time less the lead-in, where known)."""
        def t(k):
            return None if k is None or not tick_hz else k / tick_hz

        def profile_t(k):
            return None if k is None or not tick_hz or lead_in_ticks is None else (k - lead_in_ticks) / tick_hz

        return {"name": self.name, "verdict": "pass" if self.ok else "fail", "ok": self.ok,
                "value": self.value, "unit": self.unit, "tick": self.tick, "t_s": t(self.tick),
                "profile_t_s": profile_t(self.tick), "slider": self.slider, "limit": self.limit,
                "limit_value": self.limit_value, "first_tick": self.first_tick, "first_t_s": t(self.first_tick),
                "first_profile_t_s": profile_t(self.first_tick), "first_slider": self.first_slider,
                "first_value": self.first_value, "failing": self.failing, "summary": self.summary,
                "first": self.first}


@dataclass
class SafetyReport:
    checks: list[Check] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return bool(self.checks) and all(c.ok for c in self.checks)

    def text(self) -> str:
        lines = [f"{'PASS' if c.ok else 'FAIL'}  {c.name:16s} {c.summary}" + (f"; first {c.first}" if c.first else "")
                 for c in self.checks]
        return "\n".join(lines + [f"{'safe' if self.ok else 'UNSAFE'}: {sum(c.ok for c in self.checks)} of "
                                  f"{len(self.checks)} checks pass"])

    def as_json(self, tick_hz: float | None = None, lead_in_ticks: int | None = None) -> dict:
        """The report as one JSON object: the verdict, the time base and every check
        (:meth:`Check.as_json`); ``tick_hz`` turns ticks into file time, and
        ``lead_in_ticks`` file time into profile time."""
        return {"ok": self.ok, "verdict": "safe" if self.ok else "unsafe", "time_base": TIME_BASE,
                "tick_hz": tick_hz, "lead_in_ticks": lead_in_ticks, "passed": sum(c.ok for c in self.checks),
                "total": len(self.checks), "first_failure": self.first_failure() or None,
                "checks": [c.as_json(tick_hz, lead_in_ticks) for c in self.checks]}

    def first_failure(self) -> str:
        bad = [c for c in self.checks if not c.ok]
        return f"{bad[0].name}: first {bad[0].first}" if bad else ""

    def failure_text(self) -> str:
        bad = [c for c in self.checks if not c.ok]
        return "unsafe motion, nothing written: " + "; ".join(f"{c.name}: first {c.first}; worst {c.summary}"
                                                               for c in bad)


@dataclass
class Commanded:
    """The motion a file commands: positions in whole steps from home after every tick
    (tick 0 is home), and what follows from them. Heights in metres."""

    t_s: np.ndarray  # (N,)
    pos: np.ndarray  # (N, 3) int
    steps: np.ndarray  # (N, 3) int, steps made in each tick (pos[k] - pos[k - 1])
    heights_m: np.ndarray  # (N, 3)
    tick_speed_mps: np.ndarray  # (N, 3) steps in the tick / steps per metre x tick rate
    tick_accel_mps2: np.ndarray  # (N, 3) second differences of the positions
    smooth_speed_mps: np.ndarray  # (N, 3) fourth-order central differences
    smooth_accel_mps2: np.ndarray

    @classmethod
    def from_positions(cls, rig: Rig, pos) -> "Commanded":
        pos = np.asarray(pos, dtype=np.int64)
        if pos.ndim != 2 or pos.shape[1] != 3 or len(pos) < 1:
            raise ValueError(f"commanded positions must be (N, 3), got shape {pos.shape}")
        tick_hz, per_m = rig.tick_hz, rig.steps_per_m
        steps = np.diff(pos, axis=0, prepend=np.zeros((1, 3), np.int64))
        heights = rig.home_height_m + pos / per_m
        # As the controller runs them: the steps of a tick spread evenly over the tick,
        # so the speed of tick k is its steps x rate and the speed changes between ticks.
        # The file starts and ends at rest.
        tick_speed = steps / per_m * tick_hz
        after = np.concatenate([tick_speed[1:], np.zeros((1, 3))])
        tick_accel = (after - tick_speed) * tick_hz
        smooth_v, smooth_a = central_differences(heights, 1.0 / tick_hz)
        return cls(np.arange(len(pos)) / tick_hz, pos, steps, heights, tick_speed, tick_accel, smooth_v, smooth_a)


def central_differences(x: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """First and second derivatives by fourth-order central differences (the paper's
    method), along axis 0; the series is held at rest beyond its ends (it starts and ends
    at home)."""
    p = np.concatenate([x[:1], x[:1], x, x[-1:], x[-1:]])
    first = (-p[4:] + 8 * p[3:-1] - 8 * p[1:-3] + p[:-4]) / (12 * dt)
    second = (-p[4:] + 16 * p[3:-1] - 30 * p[2:-2] + 16 * p[1:-3] - p[:-4]) / (12 * dt**2)
    return first, second


def _at(t_s, k) -> str:
    return f"tick {k} (t = {t_s[k]:.2f} s {TIME_BASE})"


def _first_and_worst(name, excess, values, limit_text, t_s, unit, fmt="{:.4g}", limit_value=None):
    """A check from per-tick, per-slider excess over a limit (> 0 fails; NaN fails)."""
    excess = np.where(np.isnan(excess), np.inf, excess)
    bad = excess > 0
    figures = {"unit": unit, "limit": limit_text, "limit_value": limit_value}
    if not bad.any():
        k, i = np.unravel_index(np.argmax(excess), excess.shape)
        return Check(name, True, f"closest {fmt.format(values[k, i])} {unit} (slider {i + 1}, tick {k}); "
                                 f"limit {limit_text}", value=float(values[k, i]), tick=int(k), slider=int(i) + 1,
                     failing=0, **figures)
    ticks, sliders = np.nonzero(bad)
    k, i = ticks[0], sliders[0]
    first = f"{_at(t_s, k)}, slider {i + 1}: {fmt.format(values[k, i])} {unit}, limit {limit_text}"
    wk, wi = np.unravel_index(np.argmax(np.where(bad, excess, -np.inf)), excess.shape)
    worst = (f"{_at(t_s, wk)}, slider {wi + 1}: {fmt.format(values[wk, wi])} {unit} "
             f"({int(bad.sum())} ticks x sliders fail)")
    return Check(name, False, worst, first, value=float(values[wk, wi]), tick=int(wk), slider=int(wi) + 1,
                 first_tick=int(k), first_slider=int(i) + 1, first_value=float(values[k, i]),
                 failing=int(bad.sum()), **figures)


def _worse(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Per entry, whichever of two signed measurements has the larger magnitude."""
    return np.where(np.abs(a) >= np.abs(b), a, b)


def check_commanded(rig: Rig, cmd: Commanded) -> tuple[SafetyReport, dict, np.ndarray]:
    """Every safety check on commanded motion; returns the report, the forward poses at
    every tick and whether each tick stayed on the physical branch. Writes nothing."""
    if not isinstance(rig.limits, Limits):
        raise TypeError("rig.limits must be a psr.rig.Limits")
    lim = Limits(**rig.limits.as_dict())  # re-validated: every limit finite and in range
    design, c, t = rig.design, rig.constraints, cmd.t_s
    heights_r = cmd.heights_m / rig.r_m
    corners, branch = follow(design, heights_r)
    pose = evaluate_pose(design, np.nan_to_num(corners), heights_r)
    report = SafetyReport()
    left = (~branch)[:, None] * np.ones((len(t), 1))
    report.checks.append(_first_and_worst("physical branch", left - 0.5, left, "0 (stays on it)", t,
                                          "(1 = left the branch)", "{:.0f}"))
    limit = design.ball_joint_limit_deg - lim.ball_joint_margin_deg
    report.checks.append(_first_and_worst("ball joint", pose["ball_joint_deg"] - limit, pose["ball_joint_deg"],
                                          f"{limit:g} deg ({design.ball_joint_limit_deg:g} less "
                                          f"{lim.ball_joint_margin_deg:g} margin)", t, "deg", limit_value=limit))
    if c.eq16 is not None:
        angle = np.degrees(np.arcsin(np.clip(pose["arm_normal_cos"], -1, 1)))
        floor = math.degrees(math.asin(c.eq16)) + lim.eq16_margin_deg
        report.checks.append(_first_and_worst("Eq. 16", floor - angle, angle,
                                              f">= {floor:.2f} deg (asin {c.eq16:g} + {lim.eq16_margin_deg:g} margin)",
                                              t, "deg", limit_value=floor))
    if c.eq14:
        report.checks.append(_first_and_worst("Eq. 14", -pose["arm_dot_rail"], pose["arm_dot_rail"], ">= 0", t, "r",
                                              limit_value=0.0))
    lo, hi = rig.travel_m[0] + lim.rail_margin_m, rig.travel_m[1] - lim.rail_margin_m
    h = cmd.heights_m
    report.checks.append(_first_and_worst("rail travel", np.maximum(h - hi, lo - h), h,
                                          f"{lo:g}..{hi:g} m (travel less {lim.rail_margin_m:g} m margin)", t, "m",
                                          limit_value=[lo, hi]))
    # Speed and acceleration: as the controller runs the ticks, and as the smoothed
    # derivatives of the paper's method; each check fails on the worse of the two.
    speed = _worse(cmd.tick_speed_mps, cmd.smooth_speed_mps)
    report.checks.append(_first_and_worst("speed", np.abs(speed) - lim.speed_mps, speed,
                                          f"{lim.speed_mps:g} m/s (per tick and smoothed)", t, "m/s",
                                          limit_value=lim.speed_mps))
    accel = _worse(cmd.tick_accel_mps2, cmd.smooth_accel_mps2)
    report.checks.append(_first_and_worst("acceleration", np.abs(accel) - lim.acceleration_mps2, accel,
                                          f"{lim.acceleration_mps2:g} m/s^2 (tick to tick and smoothed)", t, "m/s^2",
                                          limit_value=lim.acceleration_mps2))
    report.checks.append(_first_and_worst("steps per tick", np.abs(cmd.steps) - lim.steps_per_tick, cmd.steps,
                                          f"{lim.steps_per_tick:g}", t, "steps", "{:.0f}",
                                          limit_value=lim.steps_per_tick))
    report.checks.append(_spikes(cmd, lim))
    if rig.masses is not None and rig.motor is not None:
        report.checks.append(_torque(rig, cmd, corners, branch))
    return report, pose, branch


def commanded_forces(rig: Rig, cmd: Commanded, corners):
    """Belt forces, motor torques and margins of commanded motion (:mod:`psr.dynamics`,
    from the same CasADi model), at the speeds and accelerations the speed and
    acceleration checks measure: per tick or smoothed, whichever is larger."""
    from .dynamics import forces_over_profile

    return forces_over_profile(rig.design, rig.r_m, rig.masses, rig.motor, cmd.heights_m, rig.tick_hz,
                               corners_r=np.asarray(corners).reshape(-1, 3, 3),
                               velocity_mps=_worse(cmd.tick_speed_mps, cmd.smooth_speed_mps),
                               accel_mps2=_worse(cmd.tick_accel_mps2, cmd.smooth_accel_mps2))


def _torque(rig: Rig, cmd: Commanded, corners, branch) -> Check:
    """Every tick's required motor torque at its speed within the pull-out curve divided
    by the safety factor."""
    t = cmd.t_s
    if not branch.all():  # no pose, no forces: the branch check has failed already
        k = int(np.argmax(~branch))
        return Check("torque", False, "not measured off the physical branch", _at(t, k), first_tick=k)
    f = commanded_forces(rig, cmd, corners)
    required, available = np.abs(f.torque_nm), f.available_nm
    excess = np.where(np.isfinite(required), required - available, np.inf)

    def at(k, i):
        return (f"{_at(t, k)}, slider {i + 1}: {required[k, i]:.3g} N m needed at "
                f"{f.speed_rev_s[k, i]:+.3g} rev/s, {available[k, i]:.3g} N m available "
                f"(curve / {rig.motor.safety_factor:g})")

    bad = excess > 0
    # the figure is the margin (available / required torque); the limit is 1
    figures = {"unit": "margin (available / required torque)", "limit": f">= 1 (the curve / {rig.motor.safety_factor:g})",
               "limit_value": 1.0}
    if not bad.any():
        k, i = np.unravel_index(np.argmin(f.margin), f.margin.shape)
        return Check("torque", True, f"least margin {f.margin[k, i]:.3g}: " + at(k, i), value=float(f.margin[k, i]),
                     tick=int(k), slider=int(i) + 1, failing=0, **figures)
    ticks, sliders = np.nonzero(bad)
    k, i = np.unravel_index(np.argmin(np.where(bad, f.margin, np.inf)), bad.shape)
    k0, i0 = int(ticks[0]), int(sliders[0])
    return Check("torque", False, at(k, i) + f" ({int(bad.sum())} ticks x sliders fail)", at(k0, i0),
                 value=float(f.margin[k, i]), tick=int(k), slider=int(i) + 1, first_tick=k0, first_slider=i0 + 1,
                 first_value=float(f.margin[k0, i0]), failing=int(bad.sum()), **figures)


def _spikes(cmd: Commanded, lim: Limits) -> Check:
    """A tick whose step count jumps far beyond its neighbours': the jump from their mean
    against their local level (mean |steps| over five ticks either side)."""
    s = cmd.steps.astype(float)
    p = np.concatenate([s[:1], s, s[-1:]])
    jump = np.abs(s - 0.5 * (p[:-2] + p[2:]))
    kernel = np.ones(11)
    kernel[5] = 0
    # "full" and centred: "same" would return the kernel's length for a file shorter than it
    level = np.stack([np.convolve(np.abs(s[:, i]), kernel / 10, mode="full")[5:5 + len(s)] for i in range(3)],
                     axis=1)
    allowed = np.maximum(lim.spike_factor * level, lim.spike_floor_steps)
    return _first_and_worst("spike", jump - allowed, jump, f"{lim.spike_factor:g} x the neighbours' level, "
                            f"at least {lim.spike_floor_steps:g} steps", cmd.t_s, "steps jump", "{:.0f}")


def explain_quantisation(rig: Rig, report: SafetyReport) -> SafetyReport:
    """Name the step size as the cause of a failed acceleration check where it is one: a
    tick of one step more or less than the last is tick rate^2 / steps per metre, and
    above the limit no motion that moves can pass (the report's numbers stay as they are)."""
    one_step = rig.tick_hz**2 / rig.steps_per_m
    for check in report.checks:
        if check.name == "acceleration" and not check.ok and one_step > rig.limits.acceleration_mps2:
            check.first += (f"; one step per tick more or less is already {one_step:.4g} m/s^2 at {rig.tick_hz:g} "
                            f"Hz and {rig.steps_per_m:g} steps/m: the quantisation alone exceeds the limit (a lower "
                            "tick rate or more steps per metre)")
    return report
