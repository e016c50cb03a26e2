"""The scale-free screen of a sizing (docs/sizing.md, steps 1-3): the candidate designs,
each design's angle screen and slider motion per unit r, and the bounds on the rail
radius r that the payload, the rail and the speed and acceleration limits set."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..design import Design, DesignError
from ..rates import central_differences, tick_rates
from ..safety import export_margins
from .requirement import Requirement, SizingError

#: Rail radius grid and search range, metres.
R_STEP_M = 0.005
R_MAX_M = 20.0
#: Rail travel rounded up to this, metres.
TRAVEL_STEP_M = 0.01
#: Lookup table of the screen (increments over 0..5 r): only the warm start and the
#: angle screen use it; every sized rig is confirmed by the exact inverse.
SCREEN_INCREMENTS = 400
#: The screen asks for this much headroom on speed, acceleration and torque (the
#: quantised steps of the verified plan differ a little from the screen's estimate).
SCREEN_SLACK = 0.98
#: The built prototype's design (the default without the study's ranking).
BUILT_DESIGN = (0.975, 1.15, 30.0)


@dataclass
class Failure:
    """A constraint no rig meets: what it needs, what it has, by how much it fails."""

    constraint: str
    text: str




# -- scale-free pieces ---------------------------------------------------------------------

def platform_edge_for(footprint_m) -> tuple[float, float]:
    """The smallest platform edge d (metres) whose triangle holds a ``length x width``
    rectangle centred on it, and the rectangle's turn for it (0: length along y', towards
    corner 1; 90: along x'). A point p lies inside the equilateral triangle of edge d
    about its centre when <p, -u_k> <= d / (2 sqrt 3) for each corner direction u_k."""
    length, width = footprint_m
    u = np.array([[math.cos(math.radians(a)), math.sin(math.radians(a))] for a in (90.0, -30.0, 210.0)])
    best = (math.inf, 0.0)
    for turn, (along_x, along_y) in ((0.0, (width, length)), (90.0, (length, width))):
        corners = np.array([[sx * along_x / 2, sy * along_y / 2] for sx in (-1, 1) for sy in (-1, 1)])
        need = 2 * math.sqrt(3) * float(np.max(corners @ (-u).T))
        if need < best[0] - 1e-12:
            best = (need, turn)
    return best


def screen_rates(x: np.ndarray, tick_hz: float) -> tuple[np.ndarray, np.ndarray]:
    """Smoothed (:func:`psr.rates.central_differences`) and per-tick
    (:func:`psr.rates.tick_rates`) speeds and accelerations of the series ``x`` (N, ...)
    at ``tick_hz``, as the speed and acceleration checks measure them, over the interior
    samples (the export's leads take the ends from and to rest within 80 % of the
    limits): speeds (2, M, ...) and accelerations (2, M, ...), smoothed first."""
    v_s, a_s = central_differences(x, 1.0 / tick_hz)
    v_t, a_t = tick_rates(np.diff(x, axis=0, prepend=x[:1]), tick_hz)
    inner = slice(3, max(3, len(x) - 3))
    return np.stack([v_s[inner], v_t[inner]]), np.stack([a_s[inner], a_t[inner]])


@dataclass
class Screen:
    """One candidate design against the requirement, scale-free: the angle screen and the
    slider motion per unit r (``T``) of every profile."""

    label: str
    design: Design
    table: object  # psr.lookup.LookupTable of the design with the export's margins
    angles_ok: bool
    angle_failure: str
    angle_scale: float  # the largest factor of roll and pitch that fits (1 if they do)
    T: list  # per profile (N, 3): slider height - mid-travel, per unit r, at heave 0
    heave: list  # per profile (N, 1), metres
    dT: list  # per profile: (2, M, 3) speeds, (2, M, 3) accelerations per unit r
    dheave: list
    d_min_m: float
    footprint_turn_deg: float
    bounds: object = None  # Bounds, once the margins are known
    r_m: float | None = None  # the smallest r meeting every bound (None: none does, or the angles fail)
    binding: list = field(default_factory=list)  # the bounds failing one grid step below r_m
    why_none: list = field(default_factory=list)  # the bounds failing at the smallest admissible r

    @property
    def r_footprint_m(self) -> float:
        """The smallest r whose platform (edge d r) holds the payload's footprint, metres."""
        return self.d_min_m / self.design.d

    def excursions_m(self, r: float) -> list[float]:
        """Largest distance of a slider from mid-travel, per profile, metres."""
        return [float(np.max(np.abs(r * T + h))) for T, h in zip(self.T, self.heave)]

    def speeds_mps(self, r: float) -> list[float]:
        """Largest slider speed at rail radius ``r``, per profile, m/s (per tick or smoothed)."""
        return [float(np.max(np.abs(r * d[0] + e[0]))) if d[0].size else 0.0 for d, e in zip(self.dT, self.dheave)]

    def accels_mps2(self, r: float) -> list[float]:
        """Largest slider acceleration at rail radius ``r``, per profile, m/s^2."""
        return [float(np.max(np.abs(r * d[1] + e[1]))) if d[1].size else 0.0 for d, e in zip(self.dT, self.dheave)]

    def excursion_m(self, r: float) -> float:
        """Largest distance of a slider from mid-travel over every profile, metres."""
        return max(self.excursions_m(r))

    def speed_mps(self, r: float) -> float:
        """Largest slider speed at rail radius ``r`` over every profile, m/s (per tick or smoothed)."""
        return max(self.speeds_mps(r))

    def accel_mps2(self, r: float) -> float:
        """Largest slider acceleration at rail radius ``r`` over every profile, m/s^2."""
        return max(self.accels_mps2(r))


def unit_rig(design: Design, constraints, increments: int):
    """A rig of ``design`` at r = 1 m with travel 0..10 m (every scale-free pose in reach),
    for a lookup table of ``increments``."""
    from ..rig import Rig

    return Rig(design=design, r_m=1.0, travel_m=(0.0, 10.0), constraints=constraints, lookup_increments=increments,
               home_height_m=0.5)


def margined(design: Design, cfg: dict):
    """The design and constraints of the screen: ``design`` with its ball-joint limit and
    the Eq. 16 threshold tightened to the limits the safety checks hold a motion to
    (:func:`psr.safety.export_margins` with the export's margins of ``cfg``'s rig)."""
    from ..workspace import Constraints

    lim = cfg["rig"]["limits"]
    c = cfg["constraints"]
    m = export_margins(design.ball_joint_limit_deg, c["eq16_threshold"], lim["ball_joint_margin_deg"],
                       lim["eq16_margin_deg"])
    tight = Design(l=design.l, d=design.d, gamma_deg=design.gamma_deg, ball_joint_limit_deg=max(m.ball_joint_deg, 1e-6))
    return tight, Constraints(eq14=c["eq14"], eq16=m.eq16, ball_joint=True)


def screen(label: str, design: Design, req: Requirement, cfg: dict, increments: int = SCREEN_INCREMENTS) -> Screen:
    """The scale-free part of sizing ``design`` for ``req`` (see the module docstring)."""
    from .. import lookup

    tick = cfg["rig"]["tick_hz"]
    tight, constraints = margined(design, cfg)
    table = lookup.build(unit_rig(tight, constraints, increments))
    hang = float(design.home_corners(0.0)[:, 2].mean())  # centre below the sliders at home (< 0)

    def outside(roll, pitch):
        _, dist = table.nearest(roll, pitch)
        return table.beyond(dist) > 0

    failure, scale = "", 1.0
    for p, name in zip(req.profiles, req.labels):
        bad = outside(p.roll_deg, p.pitch_deg)
        if bad.any():
            k = int(np.argmax(bad))
            lo, hi = 0.0, 1.0
            for _ in range(14):
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if not outside(mid * p.roll_deg, mid * p.pitch_deg).any() else (lo, mid)
            if lo < scale:
                scale = lo
                failure = (f"{name}: sample {k} (t = {p.t_s[k]:.1f} s) at roll {p.roll_deg[k]:.1f}, pitch "
                           f"{p.pitch_deg[k]:.1f} deg is outside the workspace of l/r = {design.l:g}, d/r = "
                           f"{design.d:g}, gamma = {design.gamma_deg:g} with the ball-joint and Eq. 16 margins "
                           f"({int(bad.sum())} samples); its roll and pitch fit scaled to {lo:.3f}, at any r")
    T, heave, dT, dheave = [], [], [], []
    for p in req.profiles:
        if failure:
            break
        out = table.interpolate(p.roll_deg, p.pitch_deg)
        t = out["heights"] - out["center_z"][:, None] + hang
        T.append(t)
        heave.append(p.heave_m[:, None])
        dT.append(screen_rates(t, tick))
        dheave.append(screen_rates(p.heave_m[:, None], tick))
    d_min, turn = platform_edge_for(req.footprint_m)
    return Screen(label, design, table, not failure, failure, scale, T, heave, dT, dheave, d_min, turn)



def robust_candidate(cfg: dict, robust) -> tuple[list[tuple[str, Design]], str] | None:
    """Table III's robust optimum from the workflow's ``robust`` table
    (``reports/robust.csv``, :mod:`psr.robust`) as the one design to size, and where it
    comes from with what it keeps in the worst case of the build box; None where there is
    no such file. The box is the config's ``tolerance:``, in millimetres at its
    ``rig.rail_radius_m``: a sized rig with a larger radius has a smaller box (in r)
    inside it, so the stated worst case is a lower bound there."""
    import math

    import pandas as pd

    path = Path(robust) if robust is not None else None
    if path is None or not os.path.lexists(path):
        return None
    from ..files import FileError, read_csv_table

    try:
        table = read_csv_table(path, "robust designs")
        rows = table[(table["table"].astype(str) == "III") & (table["kind"] == "robust_optimum")]
        if rows.empty:
            raise LookupError("no Table III robust optimum")
        r = rows.iloc[0]
        l, d, g, area, worst = (float(r[k]) for k in ("l", "d", "gamma_deg", "area_deg2", "robust_area_deg2"))
        if not all(map(math.isfinite, (l, d, g, area, worst))):
            raise ValueError("a value of its Table III robust optimum is not a number")
        design = Design(l=l, d=d, gamma_deg=g, ball_joint_limit_deg=cfg["rig"]["ball_joint_limit_deg"])
    except FileError as err:
        raise SizingError(str(err)) from None
    except KeyError as err:
        raise SizingError(f"{path}: not psr's robust designs (no column {err})") from None
    except LookupError as err:  # a table of robust designs without the row psr size needs
        raise SizingError(f"{path}: {err}") from None
    except (ValueError, TypeError, pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError,
            DesignError) as err:
        raise SizingError(f"{path}: not psr's robust designs ({err})") from None
    tol = cfg["tolerance"]  # the validated config's: the schema holds the defaults
    box = (f"+-{tol['arm_length_mm']:g} mm on l, +-{tol['platform_edge_mm']:g} mm on d, "
           f"+-{tol['mounting_angle_deg']:g} deg on gamma at r = {cfg['rig']['rail_radius_m']:g} m")
    return ([("Table III robust optimum", design)],
            f"Table III's robust optimum ({path}: l/r = {l:g}, d/r = {d:g}, gamma = {g:g}; {area:.1f} deg^2 "
            f"nominally, {worst:.1f} deg^2 in the worst case of its build box, {box}; at a larger r the box is "
            "smaller and the worst case no worse)")


def candidate_designs(cfg: dict, top6, robust=None) -> tuple[list[tuple[str, Design]], str]:
    """The designs to try, best first, and where they come from: Table III's robust
    optimum of the workflow's ``robust`` table where it exists (:func:`robust_candidate`),
    else every Table III rank of the study's ``top6`` table where it exists, else the
    config's built design."""
    import pandas as pd

    chosen = robust_candidate(cfg, robust)
    if chosen is not None:
        return chosen
    limit = cfg["rig"]["ball_joint_limit_deg"]
    path = Path(top6) if top6 is not None else None
    if path is not None and os.path.lexists(path):
        from ..files import FileError, read_csv_table

        try:
            top = read_csv_table(path, "top6 table")
        except FileError as err:
            raise SizingError(str(err)) from None
        except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as err:
            raise SizingError(f"{path}: not the study's top6 table ({err})") from None
        try:
            rows = top[top["table"] == "III"].sort_values("rank")
            out = [(f"Table III rank {int(r['rank'])}", Design(l=float(r["l"]), d=float(r["d"]),
                                                               gamma_deg=float(r["gamma_deg"]),
                                                               ball_joint_limit_deg=limit))
                   for _, r in rows.iterrows()]
        except (KeyError, ValueError, TypeError, pd.errors.ParserError, pd.errors.EmptyDataError,
                UnicodeDecodeError, DesignError) as err:
            raise SizingError(f"{path}: not the study's top6 table ({err})") from None
        if not out:
            raise SizingError(f"{path}: no Table III designs")
        return out, f"the study's ranking ({path}, Table III ranks 1-{len(out)})"
    rig = cfg["rig"]
    if rig["design"] == "built":
        l, d, g = rig["arm_length_r"], rig["platform_edge_r"], rig["mounting_angle_deg"]
        what = "the config's built design"
    else:
        l, d, g = BUILT_DESIGN
        what = "the built prototype's design"
    return ([("built design", Design(l=l, d=d, gamma_deg=g, ball_joint_limit_deg=limit))],
            f"{what} (l/r = {l:g}, d/r = {d:g}, gamma = {g:g}): no study ranking at {top6} "
            "(run `snakemake -j2 reports/top6.csv` to choose from it)")


class Bounds:
    """Every bound on r for one screened design ``s`` of ``req``: the rail margin
    ``margin`` (``("r", value)`` or ``("m", value)``), the speed and acceleration limits
    (m/s, m/s^2)."""

    def __init__(self, s: Screen, req: Requirement, margin, speed: float, accel: float):
        self.s, self.req, self.margin, self.speed, self.accel = s, req, margin, speed, accel

    def margin_m(self, r: float) -> float:
        """The rail margin at rail radius ``r``, metres, rounded up to the millimetre."""
        unit, value = self.margin
        return math.ceil((value * r if unit == "r" else value) * 1000 - 1e-9) / 1000

    def travel_needed_m(self, r: float) -> float:
        """The rail travel the sliders' excursion and both margins need at ``r``, metres."""
        return 2 * (self.margin_m(r) + self.s.excursion_m(r))

    def travel_m(self, r: float) -> float:
        """:meth:`travel_needed_m` rounded up to :data:`TRAVEL_STEP_M`."""
        return math.ceil(self.travel_needed_m(r) / TRAVEL_STEP_M - 1e-9) * TRAVEL_STEP_M

    def _which(self, values: list[float]) -> str:
        """Which of the sea's realisations sets a largest value: " (seed K)", where the
        requirement has several (empty otherwise)."""
        seeds = self.req.sea_seeds
        if len(seeds) <= 1:
            return ""
        k = int(np.argmax(values))
        return f" (seed {seeds[k]} of {seeds[0]}-{seeds[-1]})" if k < len(seeds) else f" ({self.req.labels[k]})"

    def failing(self, r: float) -> list[Failure]:
        """The bounds r breaks, each with what it needs and has."""
        out = []
        if r < self.s.r_footprint_m - 1e-12:
            fp = self.req.footprint_m
            out.append(Failure("platform footprint", f"a {fp[0]:g} x {fp[1]:g} m payload needs d >= "
                                                     f"{self.s.d_min_m:.3f} m, r >= {self.s.r_footprint_m:.3f} m"))
        need = self.travel_m(r)
        if self.req.max_rail_r is not None and need > self.req.max_rail_r * r + 1e-9:
            out.append(Failure("heave (rail proportion)",
                               f"at r = {r:.3f} m the heave and tilt need {need:.2f} m = {need / r:.2f} r of rail "
                               f"travel, more than max_rail_r {self.req.max_rail_r:g} r ({self.req.max_rail_r * r:.2f} "
                               f"m; short by {need - self.req.max_rail_r * r:.3f} m)"))
        if self.req.max_rail_m is not None and need > self.req.max_rail_m + 1e-9:
            out.append(Failure("heave (rail ceiling)",
                               f"at r = {r:.3f} m the heave and tilt need {need:.2f} m of rail travel"
                               f"{self._which(self.s.excursions_m(r))} "
                               f"(2 x {self.margin_m(r):.3g} m margin included), the ceiling is "
                               f"{self.req.max_rail_m:g} m: short by {need - self.req.max_rail_m:.3f} m"))
        v = self.s.speed_mps(r)
        if v > SCREEN_SLACK * self.speed:
            heave_v = self.s.speed_mps(0.0)
            out.append(Failure("speed", f"at r = {r:.3f} m the sliders need {v:.2f} m/s"
                                        f"{self._which(self.s.speeds_mps(r))} (the heave alone "
                                        f"{heave_v:.2f} m/s), the limit is {self.speed:g} m/s (the screen keeps "
                                        f"{100 * (1 - SCREEN_SLACK):.0f} % in hand): over by "
                                        f"{v - SCREEN_SLACK * self.speed:.2f} m/s"))
        a = self.s.accel_mps2(r)
        if a > SCREEN_SLACK * self.accel:
            out.append(Failure("acceleration", f"at r = {r:.3f} m the sliders need {a:.2f} m/s^2"
                                               f"{self._which(self.s.accels_mps2(r))}, the limit is "
                                               f"{self.accel:g} m/s^2: over by {a - SCREEN_SLACK * self.accel:.2f}"))
        return out

    def smallest_r(self) -> tuple[float | None, list[Failure], list[Failure]]:
        """The smallest r on the grid meeting every bound (None if none up to R_MAX_M),
        the bounds failing one grid step below it (what set it), and those failing at the
        smallest admissible r (why none, if none)."""
        k0 = max(1, math.ceil(self.s.r_footprint_m / R_STEP_M - 1e-9))
        first = self.failing(k0 * R_STEP_M)
        if not first:
            return k0 * R_STEP_M, [], []
        for k in range(k0 + 1, int(R_MAX_M / R_STEP_M) + 1):
            if not self.failing(k * R_STEP_M):
                return k * R_STEP_M, self.failing((k - 1) * R_STEP_M), first
        return None, [], first

