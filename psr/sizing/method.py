"""The method of a sizing (docs/sizing.md): :func:`size` takes its steps in order, the
angle and radius screen of every candidate design (:mod:`psr.sizing.screening`), the rail
travel and home, the drive (:mod:`psr.sizing.drive`), and the verification of the
written config's rig by every safety check; :class:`Sizing` is its result."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from .. import config as psr_config
from .. import rig as psr_rig
from ..safety import commanded_forces, follow
from .drive import DEFAULT_PULLEYS_M, TORQUE_TARGET, config_motor, drive_margins, pick, rig_section, sized_config
from .requirement import Catalogue, CatalogueMotor, Requirement, SizingError
from .seas import Realisation, SeaState, hold_out
from .screening import (R_STEP_M, SCREEN_INCREMENTS, TRAVEL_STEP_M, Bounds, Failure, Screen, candidate_designs, screen,
                     unit_rig)

#: Plans of the sized rig tried before the sizing gives up (each lengthens the rail or
#: replaces a drive).
MAX_ATTEMPTS = 12


@dataclass
class Decision:
    """One sized quantity, its value, and the constraint that set it."""

    what: str
    value: str
    binding: str
    why: str


@dataclass
class Sizing:
    """The result of :func:`size`."""

    requirement: Requirement
    ok: bool
    decisions: list[Decision] = field(default_factory=list)
    failures: list[Failure] = field(default_factory=list)
    design_source: str = ""
    screens: list[Screen] = field(default_factory=list)
    chosen: Screen | None = None
    r_m: float | None = None
    travel_m: float | None = None
    home_height_m: float | None = None
    rail_margin_m: float | None = None
    frame_height_m: float | None = None
    motor: CatalogueMotor | None = None
    pulley_m: float | None = None
    drives: list = field(default_factory=list)  # (motor, pulley, margin, reason) of every candidate
    config: dict | None = None
    rig: object = None
    reports: list = field(default_factory=list)
    forces: list = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    seas: SeaState | None = None  # the sea's realisations, sized to and held out (a sea only)

    def failure_line(self) -> str:
        """The one line that says why no rig meets the requirement."""
        return "no rig meets the requirement: " + "; ".join(f"{f.constraint}: {f.text}" for f in self.failures)

    def as_json(self) -> dict:
        """The result as ``psr size --json`` prints it and ``sizing.json`` holds it."""
        out = {"name": self.requirement.name, "ok": self.ok, "design_source": self.design_source,
               "decisions": [vars(d) for d in self.decisions], "failures": [vars(f) for f in self.failures],
               "notes": self.notes}
        if self.ok:
            d = self.chosen.design
            out.update({"rail_radius_m": self.r_m, "arm_length_r": d.l, "platform_edge_r": d.d,
                        "mounting_angle_deg": d.gamma_deg, "rail_travel_m": [0.0, self.travel_m],
                        "home_height_m": self.home_height_m, "rail_margin_m": self.rail_margin_m,
                        "frame_height_m": self.frame_height_m, "travel_per_rev_m": self.pulley_m,
                        "motor": self.motor.name,
                        "min_torque_margin": min(float(np.min(f.margin)) for f in self.forces),
                        "checks": [[{"name": c.name, "ok": c.ok, "summary": c.summary} for c in r.checks]
                                   for r in self.reports],
                        "sea_state": None if self.seas is None else self.seas.as_json()})
        return out



def plan_failure(reports) -> Failure:
    """The refusal of a sized rig whose plan fails: the first failing check of the first
    failing plan, in report order, as both its label and its text (the label was the
    alphabetically first failing check while the text quoted this one)."""
    bad = next(rep for rep in reports if not rep.ok)
    first = next(c for c in bad.checks if not c.ok)
    return Failure(first.name, "the plan of the sized rig fails: " + bad.first_failure())



def size(base: dict, req: Requirement, top6="reports/top6.csv", increments: int = SCREEN_INCREMENTS,
         source: str = "config", robust=None) -> Sizing:
    """Size the smallest rig that replicates ``req`` with the margins of the ``base``
    config (a mapping, validated here). See the package docstring for the method.
    ``robust``: the workflow's robust designs (reports/robust.csv): where the file exists,
    the design ratios are Table III's robust optimum's (:func:`robust_candidate`)."""
    base = psr_config.validate(base, source)
    if not req.profiles:
        raise SizingError(f"requirement {req.name}: nothing to replicate (no sea, no profiles)")
    limits = _limits(base["rig"], req)
    margin, home_above = _margins(base["rig"])
    out = Sizing(req, False)
    designs, out.design_source = candidate_designs(base, top6, robust)
    out.notes.append(f"design ratios from {out.design_source}")
    out.notes.append(f"the screen uses coarse lookup tables ({increments} increments over 0..5 r) for the angles and "
                     "the slider motion; the exact inverse (IPOPT, warm-started from the table) decides the verified "
                     "plan")
    best = _smallest_radius(out, designs, base, increments, margin, limits)
    if best is None:
        return out
    _decide_design_and_radius(out, best)
    rail = _rail_travel(out, best, home_above)
    if rail is None:
        return out
    verified = _verify(out, base, best, rail, limits, increments)
    if verified is not None:
        _accept(out, best, rail, verified)
        if req.sea_seeds:
            _sea_state(out, base, verified, increments)
    return out


def _sea_state(out: Sizing, base: dict, v: _Verified, increments: int) -> None:
    """Step 7: the sea's realisations the rig was sized to, with what each asks of it, and
    the held-out ones planned on it (:mod:`psr.sizing.seas`)."""
    from ..inverse import InverseSolver

    req = out.requirement
    sized = [Realisation.of(seed, v.rig, traj, rep, forces)
             for seed, (traj, rep), forces in zip(req.sea_seeds, v.plans, out.forces)]

    def screened(profile):  # the screen of one held-out realisation, for one out of reach
        one = replace(req, profiles=[profile], labels=[f"seed {profile.meta.get('seed')}"])
        return screen(out.chosen.label, out.chosen.design, one, base, increments)

    out.seas = SeaState(sized, hold_out(req, InverseSolver(v.rig, v.real), v.rig.tick_hz, screened))


def _limits(rig0: dict, req: Requirement) -> dict:
    """The base rig's limits in metres, with the requirement's speed and acceleration."""
    limits = psr_rig.limits_in_metres(rig0)
    if req.speed_mps is not None:
        limits["speed_mps"] = float(req.speed_mps)
    if req.acceleration_mps2 is not None:
        limits["acceleration_mps2"] = float(req.acceleration_mps2)
    return limits


def _margins(rig0: dict) -> tuple[tuple[str, float], tuple[str, float]]:
    """The base rig's rail margin and its home's height above the low margin, each
    ``("r", value)`` where the base config gives it in units of r (it scales with the
    rig), else ``("m", value)``."""
    keys = psr_rig.length_keys(rig0)
    lengths = psr_rig.rig_lengths(rig0)
    r0 = rig0["rail_radius_m"]
    margin = (("r", rig0["limits"]["rail_margin_r"]) if keys["rail_margin"].endswith("_r")
              else ("m", lengths["rail_margin_m"]))
    above = lengths["home_height_m"] - lengths["rail_travel_m"][0] - lengths["rail_margin_m"]
    home_above = ("r", above / r0) if keys["home_height"].endswith("_r") else ("m", above)
    return margin, home_above


def _smallest_radius(out: Sizing, designs, base: dict, increments: int, margin, limits: dict) -> Screen | None:
    """Steps 1-3: every design screened and its smallest r; the design of the smallest
    r, or None with ``out.failures`` saying why none fits."""
    req = out.requirement
    best = None
    for label, design in designs:
        s = screen(label, design, req, base, increments)
        out.screens.append(s)
        s.bounds = Bounds(s, req, margin, limits["speed_mps"], limits["acceleration_mps2"])
        if not s.angles_ok:
            continue
        s.r_m, s.binding, s.why_none = s.bounds.smallest_r()
        if s.r_m is not None and (best is None or s.r_m < best.r_m - 1e-12):
            best = s
    if best is None:
        fits = [s for s in out.screens if s.angles_ok]  # why none: at the smallest r any of them allows
        first_ok = min(fits, key=lambda s: s.r_footprint_m) if fits else None
        if first_ok is None:
            worst = max(out.screens, key=lambda s: s.angle_scale)
            out.failures.append(Failure("workspace angle", worst.angle_failure))
        else:
            out.failures.extend(first_ok.why_none)
    return best


def _decide_design_and_radius(out: Sizing, best: Screen) -> None:
    """The decisions of steps 1-3: the design ratios and the rail radius, with what set them."""
    out.chosen = best
    r = best.r_m
    failed_angles = [x.label for x in out.screens if not x.angles_ok]
    if len(out.screens) == 1:
        why = out.design_source
        binding = "default design"
    elif best is out.screens[0]:
        why, binding = f"{best.label}: the best of the ranking fits, at the smallest r of the {len(out.screens)}", \
            "study ranking"
    else:
        binding = "workspace angle" if failed_angles else "platform footprint"
        why = (f"{best.label} gives the smallest r ({r:.3f} m" + (f"; {', '.join(failed_angles)} miss the angles"
                                                                  if failed_angles else "; a larger d/r holds the "
                                                                  "payload at a smaller r") + ")")
    d = best.design
    out.decisions.append(Decision("l/r, d/r, gamma", f"{d.l:g}, {d.d:g}, {d.gamma_deg:g} deg", binding, why))
    if best.binding:
        binding = best.binding[0].constraint
        why = "one grid step (5 mm) smaller: " + "; ".join(f.text for f in best.binding)
    else:
        binding = "platform footprint"
        fp = out.requirement.footprint_m
        why = (f"a {fp[0]:g} x {fp[1]:g} m payload centred on the platform (turned {best.footprint_turn_deg:g} deg) "
               f"needs d >= {best.d_min_m:.3f} m: r >= {best.d_min_m:.3f} / {d.d:g} = {best.r_footprint_m:.4f} m, "
               f"rounded up to {R_STEP_M * 1000:g} mm")
    out.decisions.append(Decision("rail radius r", f"{r:.3f} m", binding, why))


@dataclass
class _Rail:
    """Step 4's choice: the rail travel 0..``travel`` (m), home, the rail margin (m), home's
    height above the low margin, and whether home (not the sea) set the travel, and why."""

    travel: float
    home: float
    margin_m: float
    home_off: float
    home_sets_travel: bool
    why_home: str = ""


def _rail_travel(out: Sizing, s: Screen, home_above) -> _Rail | None:
    """Step 4: the rail travel and home at the chosen r; None with ``out.failures``
    saying why where home needs more rail than a ceiling allows."""
    req = out.requirement
    r = s.r_m
    b = s.bounds
    m_m = b.margin_m(r)  # to the millimetre, up
    travel = b.travel_m(r)
    home_off = home_above[1] * r if home_above[0] == "r" else home_above[1]
    home = round(m_m + home_off, 3)
    # home sits above the low margin as in the base config, and below the high one: a calm
    # sea's heave needs less rail than that (the rail is set by home then, not by the sea)
    travel_home = round(math.ceil((home + m_m) / TRAVEL_STEP_M - 1e-9) * TRAVEL_STEP_M, 6)
    home_sets_travel = travel_home > travel + 1e-9
    why_home = ""
    if home_sets_travel:
        travel = travel_home
        why_home = (f"home at {home:g} m ({home_off:.3g} m above the low margin {m_m:g} m, as the base config's) "
                    f"below the high margin needs {travel:.2f} m of rail travel, more than the sea's heave and "
                    f"tilt ({b.travel_m(r):.2f} m with both margins)")
        ceilings = [(req.max_rail_m, f"the ceiling max_rail_m is {req.max_rail_m:g} m")] if req.max_rail_m else []
        if req.max_rail_r:
            ceilings.append((req.max_rail_r * r, f"max_rail_r {req.max_rail_r:g} r is {req.max_rail_r * r:.2f} m"))
        for ceiling, what in ceilings:
            if travel > ceiling + 1e-9:
                out.failures.append(Failure("home height", f"at r = {r:.3f} m {why_home}; {what}: short by "
                                                           f"{travel - ceiling:.3f} m"))
                return None
    return _Rail(travel, home, m_m, home_off, home_sets_travel, why_home)


@dataclass
class _Verified:
    """Step 6's result: the verified rig's config, rig and plans, its drive (with the
    screen's margin), every drive screened, and the rail travel the leads lengthened."""

    cfg: dict
    rig: object
    plans: list
    motor: CatalogueMotor
    pulley: float
    margin: float
    drives: list
    travel: float
    travel_grown: int
    catalogue: Catalogue
    real: object  # the design's lookup table: the exact inverse's warm start


def _verify(out: Sizing, base: dict, s: Screen, rail: _Rail, limits: dict, increments: int) -> _Verified | None:
    """Steps 5-6: the drives screened along the commanded motion, then the cheapest that
    passes planned on the written config's rig until every check passes; None with
    ``out.failures`` saying why where no drive or no rig passes."""
    from .. import lookup
    from ..workspace import Constraints

    req = out.requirement
    pulleys = req.pulleys_m or (req.catalogue.pulleys_m if req.catalogue and req.catalogue.pulleys_m else None) \
        or DEFAULT_PULLEYS_M
    catalogue = req.catalogue or config_motor(base["rig"])
    if req.catalogue is None:
        out.notes.append("no motor catalogue: the config's motor (rig.motors.torque_curve) with the pulleys "
                         f"{', '.join(f'{p:g}' for p in pulleys)} m/turn")
    # the design's own table (without the margins): the warm start of the exact inverse
    real = lookup.build(unit_rig(s.design, Constraints(eq14=base["constraints"]["eq14"],
                                                       eq16=base["constraints"]["eq16_threshold"], ball_joint=True),
                                 increments))
    drives = _screen_drives(out, base, s, rail, limits, catalogue, pulleys, real)
    if drives is None:
        return None
    return _plan_until_verified(out, base, s, rail, limits, catalogue, drives, real)


def _config(base: dict, s: Screen, req: Requirement, rail: _Rail, travel: float, motor: CatalogueMotor,
            pulley: float, limits: dict) -> dict:
    """The config of the rig of ``s`` at its r with rail travel 0..``travel``, ``rail``'s
    home and margin, ``motor`` on ``pulley``."""
    return sized_config(base, rig_section(base, s, req, s.r_m, travel, rail.home, rail.margin_m, motor, pulley, limits),
                        req)


def _screen_drives(out: Sizing, base: dict, s: Screen, rail: _Rail, limits: dict, catalogue: Catalogue, pulleys,
                   real) -> list | None:
    """Step 5: the torque margin of every drive, from the forces along the commanded
    motion with the first motor and a middle pulley (every other drive's margin follows
    from the same forces); None with ``out.failures`` saying why where none passes."""
    from .. import export
    from ..inverse import InverseSolver
    from ..config import rig_from_config

    req = out.requirement
    m0 = catalogue.motors[0]
    p0 = pulleys[len(pulleys) // 2]
    # the forces hardly depend on the pulley (only through the steps): any the controller
    # can step serves. The middle one, then the first other one (as before), then the rest
    # from the coarsest: a high speed limit needs a coarse pulley, which was never tried
    others = [p for p in pulleys if p != p0]
    rig, first_err = None, None
    for p in dict.fromkeys([p0, *others[:1], *sorted(others, reverse=True)]):
        cfg = _config(base, s, req, rail, rail.travel, m0, p, limits)
        try:
            rig = rig_from_config(cfg, f"sized rig for {req.name}")
            break
        except psr_config.ConfigError as err:
            first_err = first_err or err
    if rig is None:
        out.failures.append(Failure("config", str(first_err)))
        return None
    solver = InverseSolver(rig, real)
    trajs = []
    for prof in req.profiles:
        try:
            trajs.append(export.trajectory(solver, prof))
        except ValueError as err:  # OutOfReach: the exact inverse refuses what the screen let through
            out.failures.append(Failure("reachable", f"{err}"))
            return None
    drives = drive_margins(rig, trajs, catalogue, pulleys, base["rig"], limits)
    if pick(drives, set()) is None:
        out.failures.append(_no_drive(drives, catalogue))
        out.drives = drives
        return None
    return drives


def _no_drive(drives, catalogue: Catalogue) -> Failure:
    """Why no drive passes the screen: the strongest one's shortfall, or the steps."""
    ok = [x for x in drives if x[2] is not None]
    if not ok:
        return Failure("speed", "no pulley gives the steps the controller can issue: " + drives[0][3])
    m, p, margin, reason = max(ok, key=lambda x: x[2])
    return Failure("torque", f"no motor of {catalogue.source} is strong enough: the best, {m.name} on {p:g} m/turn, "
                             f"has a least margin of {margin:.2f} (needs {TORQUE_TARGET:g} in the screen, 1 in the "
                             f"check): {reason}; short by {100 * (1 - margin / TORQUE_TARGET):.0f} % of torque")


def _plan_until_verified(out: Sizing, base: dict, s: Screen, rail: _Rail, limits: dict, catalogue: Catalogue,
                         drives: list, real) -> _Verified | None:
    """Step 6: the config of the cheapest passing drive written out, loaded and every
    requirement profile planned on its rig (every safety check, torque included); a rail
    travel the leads need more of is lengthened, a drive whose margin the quantised steps
    take away is replaced. None with ``out.failures`` saying why where no rig passes."""
    from .. import export
    from ..inverse import InverseSolver
    from ..config import rig_from_config

    req = out.requirement
    travel, travel_grown, excluded = rail.travel, 0, set()
    chosen = pick(drives, excluded)
    for _ in range(MAX_ATTEMPTS):
        motor, pulley, margin, _reason = chosen
        cfg = _config(base, s, req, rail, travel, motor, pulley, limits)
        cfg = psr_config.validate(cfg, f"sized rig for {req.name}")
        rig = rig_from_config(cfg, f"sized rig for {req.name}")
        solver = InverseSolver(rig, real)
        plans = [export.plan(solver, prof) for prof in req.profiles]
        failing = {c.name for _, rep in plans for c in rep.checks if not c.ok}
        if not failing:
            return _Verified(cfg, rig, plans, motor, pulley, margin, drives, travel, travel_grown, catalogue, real)
        # a sample out of reach on a rail the screen's coarse table sized a little short is
        # the same shortfall as a slider past the margin (more realisations make it likelier)
        if "rail travel" in failing and failing <= {"rail travel", "reachable"} and travel_grown < 50:
            # a centimetre at a time, or at once what the worst slider overshoots: the middle of
            # the rail rises by half of what it grows (a realisation of a large sea can be
            # centimetres past the screen's estimate, ten attempts did not reach it)
            steps = max(1, math.ceil(2 * _rail_excess(plans) / TRAVEL_STEP_M - 1e-9))
            travel = round(travel + steps * TRAVEL_STEP_M, 6)
            travel_grown += steps
            continue
        if "torque" in failing and failing <= {"torque", "rail travel"}:
            excluded.add((motor.name, pulley))
            chosen = pick(drives, excluded)
            if "rail travel" in failing:
                travel = round(travel + TRAVEL_STEP_M, 6)
            if chosen is None:
                out.failures.append(Failure("torque", f"{motor.name} on {pulley:g} m/turn passed the screen "
                                                      "but not the check on the quantised steps, and no other "
                                                      "drive passes: " + next(rep.first_failure() for _, rep in plans
                                                                             if not rep.ok)))
                out.drives = drives
                return None
            continue
        out.failures.append(plan_failure([rep for _, rep in plans]))
        out.reports = [rep for _, rep in plans]
        return None
    out.failures.append(Failure("verification", f"no verified rig after {MAX_ATTEMPTS} attempts"))
    return None


def _rail_excess(plans) -> float:
    """How far the worst commanded slider of ``plans`` goes past the rail less its margin, m."""
    worst = 0.0
    for _, rep in plans:
        for c in rep.checks:
            if c.name == "rail travel" and not c.ok and c.value is not None and c.limit_value:
                lo, hi = c.limit_value
                worst = max(worst, lo - c.value, c.value - hi)
    return worst


def _accept(out: Sizing, s: Screen, rail: _Rail, v: _Verified) -> None:
    """The verified rig into ``out``, with the decisions of steps 4-6."""
    r = s.r_m
    out.ok, out.config, out.rig, out.drives = True, v.cfg, v.rig, v.drives
    out.r_m, out.travel_m, out.home_height_m, out.rail_margin_m = r, v.travel, rail.home, rail.margin_m
    out.motor, out.pulley_m = v.motor, v.pulley
    out.reports = [rep for _, rep in v.plans]
    lowest = 0.0
    for traj, _ in v.plans:
        corners, _ok = follow(v.rig.design, traj.heights_m / v.rig.r_m)
        out.forces.append(commanded_forces(v.rig, traj.commanded, corners))
        lowest = min(lowest, float(np.min(corners.reshape(-1, 3, 3)[:, :, 2])) * v.rig.r_m)
    out.frame_height_m = float(f"{v.travel - lowest:.3f}")
    E = s.excursion_m(r)
    heave = max(float(np.max(np.abs(h))) for h in s.heave)
    m_m = rail.margin_m
    out.decisions.append(Decision(
        "rail travel", f"0..{v.travel:.2f} m", "home height" if rail.home_sets_travel else "heave",
        (f"{rail.why_home}; " if rail.home_sets_travel else "")
        + f"the sliders move up to {E:.3f} m from mid-travel (heave up to {heave:.3f} m, the rest tilt at r = "
        f"{r:.3f} m), plus the rail margin {m_m:g} m at both ends, rounded up to {TRAVEL_STEP_M * 100:g} cm"
        + (f" and lengthened by {v.travel_grown} cm for the leads from and to home" if v.travel_grown else "")))
    out.decisions.append(Decision(
        "frame height", f"{out.frame_height_m:.2f} m", "heave",
        f"rail top above the platform's lowest corner over the requirement ({-lowest:.3f} m below the rails' "
        "low end); carriages, end stops and the payload's own height come on top"))
    _decide_drive(out, v)
    out.decisions.append(Decision("home height", f"{rail.home:g} m", "rail margin",
                                  f"{rail.home_off:.3g} m above the low margin, as the base config's"))


def _decide_drive(out: Sizing, v: _Verified) -> None:
    """The decisions of step 5: the motor and its pulley, with what set them."""
    motor, pulley, drives, catalogue = v.motor, v.pulley, v.drives, v.catalogue
    cheaper = [x for x in drives if x[0].rank < motor.rank or (x[0].rank == motor.rank and x[0].name < motor.name)]
    cheaper_names = sorted({x[0].name for x in cheaper})
    if cheaper_names:
        best_cheaper = {n: max((x for x in cheaper if x[0].name == n), key=lambda x: x[2] if x[2] is not None else -1)
                        for n in cheaper_names}
        why = "cheaper motors fail: " + "; ".join(
            f"{n} at best {x[2]:.2f} on {x[1]:g} m/turn ({x[3]})" if x[2] is not None else f"{n}: {x[3]}"
            for n, x in best_cheaper.items())
        binding = "torque" if any(x[2] is not None for x in best_cheaper.values()) else "speed"
    elif out.requirement.catalogue is None:
        why, binding = "no catalogue: the config's motor, which passes", "torque"
    else:
        why, binding = (f"the first of {catalogue.source} by {catalogue.rank_by}, and it passes", "torque")
    least = min(float(np.min(f.margin)) for f in out.forces)
    out.decisions.append(Decision("motor", motor.name, binding, why + f"; least torque margin {least:.2f} in the "
                                                                      "verified plan"))
    mine = [x for x in drives if x[0].name == motor.name and x[1] != pulley]
    others = "; ".join(f"{x[1]:g} m: " + (f"margin {x[2]:.2f} ({x[3]})" if x[2] is not None else x[3]) for x in mine)
    slower = [x for x in mine if x[1] < pulley and (x[2] is None or x[2] < TORQUE_TARGET)]
    out.decisions.append(Decision(
        "pulley (travel per turn)", f"{pulley:g} m", "speed" if slower and all(
            x[2] is None or x[3].startswith("speed") for x in slower) else "torque",
        f"the largest torque margin of this motor's pulleys ({v.margin:.2f} in the screen); " + (others or "no other")))
