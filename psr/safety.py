"""Safety checks on commanded motion: what a motion file makes the rig do (docs/export.md).

Every check here reads only the rig and the commanded positions, in whole steps from
home at every tick, exactly as the controller executes them. The export runs them on
the motion it is about to write, and the independent checker (:mod:`psr.motionfile`)
runs the same measurements again on the positions it reads back from a written file, so
a file that export writes passes the checker and a file export refuses fails it (but
for the export's profile error check, which needs the profile).
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field, fields

import numpy as np

from .dynamics import forces_over_profile
from .forward import evaluate_pose, follow, home_sign  # noqa: F401 (follow: re-exported, its home is psr.forward)
from .model import POSE_OUTPUTS
from .rates import SPLINE_REACH, central_differences, slider_rates, spline_rates, worse  # noqa: F401 (re-exported: home psr.rates)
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
    # (N, 3) the extremes within half a tick of the cubic spline through the positions
    # (psr.rates.spline_rates): what the forces take beside the two above
    spline_speed_mps: np.ndarray
    spline_accel_mps2: np.ndarray

    @classmethod
    def from_positions(cls, rig: Rig, pos) -> "Commanded":
        pos = np.asarray(pos, dtype=np.int64)
        if pos.ndim != 2 or pos.shape[1] != 3 or len(pos) < 1:
            raise ValueError(f"commanded positions must be (N, 3), got shape {pos.shape}")
        tick_hz, per_m = rig.tick_hz, rig.steps_per_m
        steps = np.diff(pos, axis=0, prepend=np.zeros((1, 3), np.int64))
        heights = rig.home_height_m + pos / per_m
        # The file starts at home, at rest: each tick moves its whole steps.
        r = slider_rates(heights, tick_hz, moved=steps / per_m)
        return cls(np.arange(len(pos)) / tick_hz, pos, steps, heights, r.tick_speed, r.tick_accel, r.smooth_speed,
                   r.smooth_accel, *spline_rates(heights, tick_hz))

    @property
    def speed_mps(self) -> np.ndarray:
        """(N, 3) the speed the speed check measures: per tick or smoothed, whichever is larger."""
        return worse(self.tick_speed_mps, self.smooth_speed_mps)

    @property
    def accel_mps2(self) -> np.ndarray:
        """(N, 3) the acceleration the acceleration check measures: tick to tick or
        smoothed, whichever is larger."""
        return worse(self.tick_accel_mps2, self.smooth_accel_mps2)

    @property
    def force_speed_mps(self) -> np.ndarray:
        """(N, 3) the speed the forces are taken at: :attr:`speed_mps` or the spline's
        extreme within half a tick, whichever is larger."""
        return worse(self.speed_mps, self.spline_speed_mps)

    @property
    def force_accel_mps2(self) -> np.ndarray:
        """(N, 3) the acceleration the forces are taken at: :attr:`accel_mps2` or the
        spline's extreme within half a tick, whichever is larger."""
        return worse(self.accel_mps2, self.spline_accel_mps2)


def _at(t, k) -> str:
    return f"tick {k} (t = {t:.2f} s {TIME_BASE})"


class _Worst:
    """A check of per-tick, per-slider excess over a limit (> 0 fails; NaN fails),
    gathered block by block of ticks: the first failure, the worst one and their count,
    or the closest approach; the same ticks and text as over the whole file at once
    (ties go to the earliest tick, then the lowest slider)."""

    def __init__(self, name, limit_text, unit, fmt="{:.4g}", limit_value=None, per_slider=True):
        self.name, self.limit_text, self.unit, self.fmt = name, limit_text, unit, fmt
        self.limit_value = limit_value
        self.per_slider = per_slider  # False: a figure of the platform's pose, (N, 1), no slider
        self.bad = 0
        self.first = self.worst = self.closest = None  # (excess, (tick, slider index, text, t, value))

    def add(self, excess, values, t_s, offset):
        excess = np.where(np.isnan(excess), np.inf, excess)
        bad = excess > 0

        def at(k, i):
            return k + offset, i, self.fmt.format(values[k, i]), t_s[k], float(values[k, i])

        if not bad.any():
            if not self.bad:
                k, i = np.unravel_index(np.argmax(excess), excess.shape)
                if self.closest is None or excess[k, i] > self.closest[0]:
                    self.closest = (excess[k, i], at(k, i))
            return
        ticks, sliders = np.nonzero(bad)
        if self.first is None:
            self.first = (None, at(ticks[0], sliders[0]))
        wk, wi = np.unravel_index(np.argmax(np.where(bad, excess, -np.inf)), excess.shape)
        if self.worst is None or excess[wk, wi] > self.worst[0]:
            self.worst = (excess[wk, wi], at(wk, wi))
        self.bad += int(bad.sum())

    def check(self) -> Check:
        figures = {"unit": self.unit, "limit": self.limit_text, "limit_value": self.limit_value}

        def slider(i):
            return int(i) + 1 if self.per_slider else None

        def where(i, lead):  # the slider, in the text
            return (f"{lead}slider {i + 1}" if self.per_slider else "")

        if not self.bad:
            k, i, text, _, value = self.closest[1]
            return Check(self.name, True, f"closest {text} {self.unit} ({where(i, '')}{', ' * self.per_slider}"
                                          f"tick {k}); limit {self.limit_text}", value=value, tick=int(k),
                         slider=slider(i), failing=0, **figures)
        count = "ticks x sliders" if self.per_slider else "ticks"
        k0, i0, text, t, first_value = self.first[1]
        first = f"{_at(t, k0)}{where(i0, ', ')}: {text} {self.unit}, limit {self.limit_text}"
        k, i, text, t, value = self.worst[1]
        worst = f"{_at(t, k)}{where(i, ', ')}: {text} {self.unit} ({self.bad} {count} fail)"
        return Check(self.name, False, worst, first, value=value, tick=int(k), slider=slider(i),
                     first_tick=int(k0), first_slider=slider(i0), first_value=first_value, failing=self.bad,
                     **figures)


#: Ticks checked at a time: the memory a check needs stays bounded (about 100 MB) however
#: long the file; every result is the one over the whole file at once.
BLOCK = 1 << 16
#: A file of at most this many ticks gets every forward output back (``pose``); a longer
#: one only POSE_LONG (the poses a replay reports), to keep its memory bounded.
POSE_ALL_TICKS = 1 << 18
POSE_LONG = ("center", "roll_deg", "pitch_deg", "yaw_deg")
#: Ticks either side of a block its checks read: the smoothed derivatives two, the spike
#: check's neighbours' level six, the cubic spline's extremes SPLINE_REACH + 2 (the widest).
BLOCK_MARGIN = max(8, SPLINE_REACH + 2)


@dataclass(frozen=True)
class Margined:
    """The export's limits on the pose (:func:`export_margins`)."""

    ball_joint_deg: float  # the ball-joint limit less its margin, degrees
    eq16_floor_deg: float | None  # the least angle of each arm to the platform (Eq. 16), degrees
    eq16: float | None  # the same floor as Eq. 16's threshold on its sine (at most 1)


def export_margins(ball_joint_limit_deg: float, eq16: float | None, ball_joint_margin_deg: float,
                   eq16_margin_deg: float) -> Margined:
    """The export's margin rule: the ball joint may turn to its limit less
    ``ball_joint_margin_deg``; each arm must stand ``eq16_margin_deg`` further from the
    platform than Eq. 16's threshold ``eq16`` (a sine; None: no Eq. 16) allows.

    Returns the margined ball-joint limit (degrees), the Eq. 16 floor in degrees
    (asin(eq16) + margin; None without Eq. 16) and as a threshold (sin of the floor, at
    most 1), each as the checks and sizing compare with it.
    """
    limit = ball_joint_limit_deg - ball_joint_margin_deg
    if eq16 is None:
        return Margined(limit, None, None)
    return Margined(limit, math.degrees(math.asin(eq16)) + eq16_margin_deg,
                    math.sin(min(math.pi / 2, math.asin(eq16) + math.radians(eq16_margin_deg))))


def _part(cmd: "Commanded", lo: int, hi: int) -> "Commanded":
    return Commanded(*(getattr(cmd, f.name)[lo:hi] for f in fields(Commanded)))


def positions_digest(pos, rig: Rig) -> str:
    """A fingerprint of positions (N, 3) in whole steps checked against ``rig``: the
    sha256 of the rig (its repr: design, scale, travel, limits, masses, motor) and of the
    positions' type, shape and values. What the export's read-back compares a file with:
    the positions as they were checked, and the rig they were checked against (a copy of
    the array kept by reference would change with a writer that changed it in place)."""
    pos = np.ascontiguousarray(pos)  # not converted: positions of another type never match
    digest = hashlib.sha256(f"{rig!r}\n{pos.dtype.str} {pos.shape}\n".encode())
    digest.update(pos)  # the array's own buffer: no copy of a million ticks' bytes
    return digest.hexdigest()


def check_positions(rig: Rig, pos, block: int | None = None) -> tuple[SafetyReport, dict, np.ndarray]:
    """:func:`check_commanded` of the motion that positions ``pos`` (N, 3) (whole steps
    from home, tick 0 home) command, without building it whole: block by block, each
    block's commanded motion from the positions around it."""
    pos = np.asarray(pos, dtype=np.int64)
    if pos.ndim != 2 or pos.shape[1] != 3 or len(pos) < 1:
        raise ValueError(f"commanded positions must be (N, 3), got shape {pos.shape}")
    n, tick_hz = len(pos), rig.tick_hz

    def part(lo, hi):
        lo, hi = max(0, lo), min(n, hi)
        a, b = max(0, lo - BLOCK_MARGIN), min(n, hi + BLOCK_MARGIN)
        c = Commanded.from_positions(rig, pos[a:b])
        if a > 0:  # the first tick's steps are from the tick before, not from home
            c.steps[0] = pos[a] - pos[a - 1]
        c = _part(c, lo - a, hi - a)
        c.t_s = np.arange(lo, hi) / tick_hz
        return c

    return _check(rig, n, part, block)


def check_commanded(rig: Rig, cmd: "Commanded", block: int | None = None) -> tuple[SafetyReport, dict, np.ndarray]:
    """Every safety check on commanded motion; returns the report, the forward poses at
    every tick (all outputs up to POSE_ALL_TICKS ticks, else POSE_LONG) and whether each
    tick stayed on the physical branch. Writes nothing. Runs block by block of ``block``
    ticks (default BLOCK), with the same results as over the whole motion at once."""
    return _check(rig, len(cmd.t_s), lambda lo, hi: _part(cmd, max(lo, 0), min(hi, len(cmd.t_s))), block)


def _check(rig: Rig, n: int, part, block: int | None) -> tuple[SafetyReport, dict, np.ndarray]:
    block = BLOCK if block is None else int(block)
    if not isinstance(rig.limits, Limits):
        raise TypeError("rig.limits must be a psr.rig.Limits")
    lim = Limits(**rig.limits.as_dict())  # re-validated: every limit finite and in range
    design, c = rig.design, rig.constraints
    margined = export_margins(design.ball_joint_limit_deg, c.eq16, lim.ball_joint_margin_deg, lim.eq16_margin_deg)
    limit, floor = margined.ball_joint_deg, margined.eq16_floor_deg
    lo_m, hi_m = rig.travel_m[0] + lim.rail_margin_m, rig.travel_m[1] - lim.rail_margin_m
    checks = [_Worst("physical branch", "0 (stays on it)", "(1 = left the branch)", "{:.0f}"),
              _Worst("ball joint", f"{limit:g} deg ({design.ball_joint_limit_deg:g} less "
                                   f"{lim.ball_joint_margin_deg:g} margin)", "deg", limit_value=limit)]
    if floor is not None:
        checks.append(_Worst("Eq. 16", f">= {floor:.2f} deg (asin {c.eq16:g} + {lim.eq16_margin_deg:g} margin)", "deg",
                             limit_value=floor))
    if c.eq14:
        checks.append(_Worst("Eq. 14", ">= 0", "r", limit_value=0.0))
    # Speed and acceleration: as the controller runs the ticks, and as the smoothed
    # derivatives of the paper's method; each check fails on the worse of the two.
    checks += [_Worst("rail travel", f"{lo_m:g}..{hi_m:g} m (travel less {lim.rail_margin_m:g} m margin)", "m",
                      limit_value=[lo_m, hi_m]),
               _Worst("speed", f"{lim.speed_mps:g} m/s (per tick and smoothed)", "m/s", limit_value=lim.speed_mps),
               _Worst("acceleration", f"{lim.acceleration_mps2:g} m/s^2 (tick to tick and smoothed)", "m/s^2",
                      limit_value=lim.acceleration_mps2),
               _Worst("steps per tick", f"{lim.steps_per_tick:g}", "steps", "{:.0f}", limit_value=lim.steps_per_tick),
               _Worst("spike", f"{lim.spike_factor:g} x the neighbours' level, "
                               f"at least {lim.spike_floor_steps:g} steps",
                      "steps jump", "{:.0f}")]
    # The platform's uncommanded motion (the 3-PSR commands roll, pitch and heave; yaw,
    # surge and sway follow from them), from the forward solution at the commanded heights.
    checks += [_Worst(name, f"{bound:g} {unit} either way (limits.{key})", unit, limit_value=[-bound, bound],
                      per_slider=False)
               for name, key, bound, unit in (("yaw", "yaw_deg", lim.yaw_deg, "deg"),
                                              ("surge", "surge_m", lim.surge_m, "m"),
                                              ("sway", "sway_m", lim.sway_m, "m"))]
    torque = _Torque(rig) if rig.masses is not None and rig.motor is not None else None
    branch = np.ones(n, bool)
    keep = model_outputs() if n <= POSE_ALL_TICKS else POSE_LONG
    poses = {key: [] for key in keep}
    corners = sign = prev_h = None
    for a in range(0, n, block):
        b = min(n, a + block)
        wide = part(a - BLOCK_MARGIN, b + BLOCK_MARGIN)  # the spike check reads the neighbours' steps
        inner = max(0, a - BLOCK_MARGIN)  # where wide starts
        cmd = _part(wide, a - inner, b - inner)
        t = cmd.t_s
        heights_r = cmd.heights_m / rig.r_m
        if a and not branch[0]:  # no pose at the first tick: none anywhere (follow's rule)
            corners_b = np.full((b - a, 9), np.nan)
            branch[a:b] = False
        elif corners is None:
            corners_b, branch[a:b] = follow(design, heights_r)
        else:  # carried on from the block before, on its branch (the sign of its first tick)
            corners_b, ok = follow(design, np.concatenate([prev_h[None], heights_r]), start_corners=corners,
                                   sign=sign)
            corners_b, branch[a:b] = corners_b[1:], ok[1:]
        if sign is None:
            sign = home_sign(design, heights_r[0])
        corners, prev_h = corners_b[-1].copy(), heights_r[-1]
        pose = evaluate_pose(design, np.nan_to_num(corners_b), heights_r)
        for key in keep:
            poses[key].append(pose[key])
        left = (~branch[a:b])[:, None] * np.ones((b - a, 1))
        values = [(left - 0.5, left), (pose["ball_joint_deg"] - limit, pose["ball_joint_deg"])]
        if floor is not None:
            angle = np.degrees(np.arcsin(np.clip(pose["arm_normal_cos"], -1, 1)))
            values.append((floor - angle, angle))
        if c.eq14:
            values.append((-pose["arm_dot_rail"], pose["arm_dot_rail"]))
        h = cmd.heights_m
        speed, accel = cmd.speed_mps, cmd.accel_mps2
        jump, allowed = _spike_excess(wide.steps, lim)
        jump, allowed = jump[a - inner:b - inner], allowed[a - inner:b - inner]
        values += [(np.maximum(h - hi_m, lo_m - h), h), (np.abs(speed) - lim.speed_mps, speed),
                   (np.abs(accel) - lim.acceleration_mps2, accel),
                   (np.abs(cmd.steps) - lim.steps_per_tick, cmd.steps), (jump - allowed, jump)]
        surge, sway = pose["center"][:, 1:2] * rig.r_m, pose["center"][:, 0:1] * rig.r_m  # y and x, metres
        yaw = pose["yaw_deg"][:, None]
        values += [(np.abs(yaw) - lim.yaw_deg, yaw), (np.abs(surge) - lim.surge_m, surge),
                   (np.abs(sway) - lim.sway_m, sway)]
        for check, (excess, value) in zip(checks, values):
            check.add(excess, value, t, a)
        if torque is not None:
            torque.add(cmd, corners_b, branch[a:b], a)
    report = SafetyReport([w.check() for w in checks] + ([torque.check()] if torque is not None else []))
    return report, {key: np.concatenate(v) for key, v in poses.items()}, branch


def model_outputs() -> tuple:
    return POSE_OUTPUTS


def commanded_forces(rig: Rig, cmd: Commanded, corners):
    """Belt forces, motor torques and margins of commanded motion (:mod:`psr.dynamics`,
    from the same CasADi model) at every tick's pose, at the largest of three speeds and
    accelerations: per tick, smoothed (the speed and acceleration checks measure these
    two) and the extremes within half a tick of the cubic spline through the positions,
    so that the peak bounds a smooth path through them, with SMOOTH_PATH_MARGIN for the
    pose's own change within half a tick (docs/forces.md)."""
    return forces_over_profile(rig.design, rig.r_m, rig.masses, rig.motor, cmd.heights_m, rig.tick_hz,
                               corners_r=np.asarray(corners).reshape(-1, 3, 3), velocity_mps=cmd.force_speed_mps,
                               accel_mps2=cmd.force_accel_mps2, force_margin=SMOOTH_PATH_MARGIN)


#: The forces are taken at each tick's pose with the spline's extreme speed and
#: acceleration within half a tick either side; the pose moves within that half tick too.
#: This margin covers it: a cubic spline through the sea-state-4 test file's positions
#: (tests/test_export_checks.py) peaks 0.03 % above the forces without it.
SMOOTH_PATH_MARGIN = 0.005


class _Torque:
    """Every tick's required motor torque at its speed within the pull-out curve divided
    by the safety factor, gathered block by block (as :class:`_Worst`); not measured
    once a tick has left the physical branch."""

    def __init__(self, rig: Rig):
        self.rig = rig
        self.off_branch = None  # (tick, t)
        self.bad = 0
        self.first = self.worst = self.least = None  # (margin, text)

    def add(self, cmd: "Commanded", corners, branch, offset):
        if self.off_branch is not None:
            return
        t = cmd.t_s
        if not branch.all():  # no pose, no forces: the branch check has failed already
            k = int(np.argmax(~branch))
            self.off_branch = (k + offset, t[k])
            return
        f = commanded_forces(self.rig, cmd, corners)
        required, available = np.abs(f.torque_nm), f.available_nm
        excess = np.where(np.isfinite(required), required - available, np.inf)

        def at(k, i):
            if not np.isfinite(required[k, i]):  # overflowed: masses or motor figures no rig has
                return (f"{_at(t[k], k + offset)}, slider {i + 1}: the torque needed is not a finite number "
                        "(the forces overflow: check rig.masses and rig.motors for a figure no rig has)")
            return (f"{_at(t[k], k + offset)}, slider {i + 1}: {required[k, i]:.3g} N m needed at "
                    f"{f.speed_rev_s[k, i]:+.3g} rev/s, {available[k, i]:.3g} N m available "
                    f"(curve / {self.rig.motor.safety_factor:g})")

        def less(new, old):  # np.argmin's order: the first NaN, else the least
            return old is None or (not np.isnan(old[0]) and (np.isnan(new) or new < old[0]))

        def where(k, i):  # tick, slider (1-3), margin
            return int(k) + offset, int(i) + 1, float(f.margin[k, i])

        bad = excess > 0
        if not bad.any():
            if not self.bad:
                k, i = np.unravel_index(np.argmin(f.margin), f.margin.shape)
                if less(f.margin[k, i], self.least):
                    self.least = (f.margin[k, i], at(k, i), where(k, i))
            return
        ticks, sliders = np.nonzero(bad)
        if self.first is None:
            self.first = (None, at(ticks[0], sliders[0]), where(ticks[0], sliders[0]))
        k, i = np.unravel_index(np.argmin(np.where(bad, f.margin, np.inf)), bad.shape)
        if less(f.margin[k, i], self.worst):
            self.worst = (f.margin[k, i], at(k, i), where(k, i))
        self.bad += int(bad.sum())

    def check(self) -> Check:
        if self.off_branch is not None:
            k, t = self.off_branch
            return Check("torque", False, "not measured off the physical branch", _at(t, k), first_tick=k)
        # the figure is the margin (available / required torque); the limit is 1
        figures = {"unit": "margin (available / required torque)",
                   "limit": f">= 1 (the curve / {self.rig.motor.safety_factor:g})", "limit_value": 1.0}
        if not self.bad:
            tick, slider, margin = self.least[2]
            return Check("torque", True, f"least margin {self.least[0]:.3g}: " + self.least[1], value=margin,
                         tick=tick, slider=slider, failing=0, **figures)
        tick, slider, margin = self.worst[2]
        first_tick, first_slider, first_margin = self.first[2]
        return Check("torque", False, self.worst[1] + f" ({self.bad} ticks x sliders fail)", self.first[1],
                     value=margin, tick=tick, slider=slider, first_tick=first_tick, first_slider=first_slider,
                     first_value=first_margin, failing=self.bad, **figures)


def _spike_excess(steps: np.ndarray, lim: Limits) -> tuple[np.ndarray, np.ndarray]:
    """Each tick's jump in step count from its neighbours' mean, and the jump allowed:
    the spike factor times their local level (mean |steps| over five ticks either side),
    at least the floor. (N, 3) each."""
    s = steps.astype(float)
    p = np.concatenate([s[:1], s, s[-1:]])
    jump = np.abs(s - 0.5 * (p[:-2] + p[2:]))
    kernel = np.ones(11)
    kernel[5] = 0
    # "full" and centred: "same" would return the kernel's length for a file shorter than it
    level = np.stack([np.convolve(np.abs(s[:, i]), kernel / 10, mode="full")[5:5 + len(s)] for i in range(3)],
                     axis=1)
    return jump, np.maximum(lim.spike_factor * level, lim.spike_floor_steps)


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
