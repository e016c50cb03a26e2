"""Sizing a rig to a requirement: from a sea and a payload to a config.yaml you can build (docs/sizing.md).

A requirement is what the rig must replicate (a sea, as boat-profile parameters, and/or
profile files) with a payload (mass, footprint, height of its centre of mass), and
optionally a ceiling on the rail travel, a motor catalogue and pulleys. The sizing:

1. **Design ratios** l/r, d/r and gamma from the study's ranking (Table III of
   ``reports/top6.csv``, every rank) or, without it, the config's built design (said so).
2. **Angles.** The roll-pitch workspace in degrees is scale-free, so the requirement's
   roll and pitch decide whether a design works at all: every sample must lie inside the
   workspace with the export's ball-joint and Eq. 16 margins (a coarse lookup table of
   the design with those margins; the exact inverse decides in step 6).
3. **Radius.** The slider heights of a pose are ``mid + r T(roll, pitch) + heave``, with
   T scale-free (from the same table), so in metres the tilt's slider motion grows with r
   and the heave's does not. The payload footprint bounds r from below (the platform
   d r must hold it), and so does a rail proportion (``max_rail_r``); the rail ceiling in
   metres, the speed and the acceleration limits bound it from above. The smallest r on
   a 5 mm grid that meets every bound is chosen, naming the bound that set it.
4. **Rail travel** from the heave and the slider motion at that r plus the rail margin at
   both ends (rounded up to 1 cm); home sits above the low margin as in the config.
5. **Pulley and motor.** Belt forces along the commanded motion (:mod:`psr.dynamics`)
   do not depend on the motor; every catalogue motor with every pulley gives the torque
   margin at once. The cheapest motor (the catalogue's ranking key) with a pulley that
   passes is chosen, and its pulley with the largest margin.
6. **Verification.** The config is written out, loaded with :func:`psr.config.validate`
   and :func:`psr.config.rig_from_config`, and every requirement profile is planned on that
   rig (:func:`psr.export.plan`: every safety check, torque included). The rig is
   accepted exactly when every plan is ok; a rail travel the leads need more of is
   lengthened, a motor whose margin the quantised steps take away is replaced.

Where no rig meets the requirement, :class:`Sizing` has ``ok`` False and a failure per
constraint, naming what it needs, what it has and by how much it fails.
"""

from __future__ import annotations

import copy
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import config as psr_config
from .design import Design, DesignError
from .motion import Profile, ProfileError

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
TORQUE_TARGET = 1.03
DEFAULT_FOOTPRINT_M = (0.2, 0.2)
DEFAULT_COM_HEIGHT_M = 0.10
#: HTD 5M pulleys of 20 to 60 teeth: 0.1 to 0.3 m of belt per turn.
DEFAULT_PULLEYS_M = (0.10, 0.12, 0.15, 0.20, 0.25, 0.30)
#: The built prototype's design (the default without the study's ranking).
BUILT_DESIGN = (0.975, 1.15, 30.0)
MAX_ATTEMPTS = 12


class SizingError(ValueError):
    """A requirement, catalogue or base config psr cannot size a rig for; names the key or file."""


# -- the requirement -----------------------------------------------------------------------

@dataclass(frozen=True)
class CatalogueMotor:
    """One motor of a catalogue: its name, pull-out curve [(rev/s, N m)], rotor inertia,
    ranking value (smaller is chosen first) and, optionally, full steps per turn."""

    name: str
    torque_curve: tuple
    rotor_inertia_kgm2: float
    rank: float
    steps_per_rev: int | None = None


@dataclass(frozen=True)
class Catalogue:
    motors: tuple[CatalogueMotor, ...]
    rank_by: str
    pulleys_m: tuple[float, ...] | None
    source: str


def _schema_check(pointer: str, value, where: str) -> None:
    """``value`` against the schema definition at ``pointer`` (refs resolved in the
    whole schema); raises :class:`SizingError` naming ``where`` and the key path."""
    schema = psr_config.schema()
    root = {"$ref": f"#/{pointer}", "definitions": schema["definitions"]}
    cls = type(psr_config.validator())
    errors = sorted(cls(root).iter_errors(copy.deepcopy(value)), key=lambda e: list(map(str, e.absolute_path)))
    if errors:
        e = max((e for e in errors if list(e.absolute_path)[:1] == list(errors[0].absolute_path)[:1]),
                key=lambda e: len(e.absolute_path))
        key, problem, *_ = psr_config.schema_error(e)
        key = key if key != "(top level)" else ""
        raise SizingError(f"{where}{': ' + key if key else ''}: {problem}")


def _not_plain_text(value) -> str | None:
    """Why a catalogue's text is refused (control, format or separator characters, or
    blank), or None; numbers and lists pass."""
    from .quoting import not_plain

    if not isinstance(value, str):
        return None
    bad = not_plain(value)
    if bad:
        return f"{bad} in {value!r}: give plain text on one line"
    if not value.strip():
        return f"blank ({value!r}): give a name"
    return None


def read_catalogue(path) -> Catalogue:
    """A motor catalogue (YAML, ``docs/motors.example.yaml``): ``motors`` (each a
    ``name``, ``torque_curve`` [[rev/s, N m], ...], ``rotor_inertia_kgm2``, optionally
    ``steps_per_rev``, and a number for the ranking key), ``rank_by`` (default
    ``price``), optionally ``pulleys_m``. Errors name the file and the key."""
    from .dynamics import DynamicsError, Motor

    try:
        doc = psr_config.read_yaml(path)
    except psr_config.ConfigError as err:
        raise SizingError(str(err).replace("cannot read the config", "cannot read the motor catalogue")) from None
    _schema_check("definitions/motor_catalogue", doc, str(path))
    for key in ("format", "rank_by"):
        problem = _not_plain_text(doc.get(key))
        if problem:
            raise SizingError(f"{path}: {key}: {problem}")
    rank_by = doc.get("rank_by", "price")
    motors, names = [], set()
    for k, m in enumerate(doc["motors"]):
        # a name reaches config.yaml, sizing.md and the terminal: plain text, one line
        for key, value in m.items():
            problem = _not_plain_text(value)
            if problem:
                raise SizingError(f"{path}: motors[{k}].{key}: {problem}")
        where = f"{path}: motors[{k}] ({m['name']})"
        if m["name"] in names:
            raise SizingError(f"{where}: name given twice")
        names.add(m["name"])
        rank = m.get(rank_by)
        if isinstance(rank, bool) or not isinstance(rank, (int, float)) or not math.isfinite(rank):
            raise SizingError(f"{where}: {rank_by} (the ranking key) must be a finite number, got {rank!r}")
        try:
            Motor(pullout_curve=m["torque_curve"], rotor_inertia_kgm2=m["rotor_inertia_kgm2"])
        except DynamicsError as err:
            raise SizingError(f"{where}: {str(err).replace('motor.pullout_curve', 'torque_curve')}") from None
        motors.append(CatalogueMotor(m["name"], tuple(map(tuple, m["torque_curve"])), float(m["rotor_inertia_kgm2"]),
                                     float(rank), m.get("steps_per_rev")))
    motors.sort(key=lambda m: (m.rank, m.name))
    pulleys = tuple(float(p) for p in doc["pulleys_m"]) if "pulleys_m" in doc else None
    return Catalogue(tuple(motors), rank_by, pulleys, str(path))


@dataclass
class Requirement:
    """What the rig must replicate, with the payload and the choices open to the sizing.

    ``profiles`` are at the rig's tick rate; ``specs`` are their ``profiles:`` entries for
    the written config (a boat generator's parameters, or an import's source)."""

    name: str
    profiles: list[Profile]
    specs: list[dict]
    labels: list[str]
    payload_kg: float
    footprint_m: tuple[float, float] = DEFAULT_FOOTPRINT_M
    com_height_m: float = DEFAULT_COM_HEIGHT_M
    max_rail_m: float | None = None
    max_rail_r: float | None = None
    catalogue: Catalogue | None = None
    pulleys_m: tuple[float, ...] | None = None
    counterweight_kg: float | None = None
    balance_counterweights: bool = False
    speed_mps: float | None = None
    acceleration_mps2: float | None = None


def check_requirement(spec: dict, tick_hz: float, where: str = "sizing") -> dict:
    """A requirement mapping (``definitions/sizing_requirement``) checked as the config's
    ``sizing:`` entries are; returns it. Raises :class:`SizingError` naming the key."""
    _schema_check("definitions/sizing_requirement", spec, where)
    try:
        psr_config.check_sizing({"rig": {"tick_hz": tick_hz}, "sizing": {"x": spec}})
    except psr_config.Invalid as bad:
        raise SizingError(f"{where}: {bad.key.split('.', 2)[-1] if bad.key.count('.') >= 2 else ''}: "
                          f"{bad.problem}".replace(": : ", ": ")) from None
    return spec


def requirement_from_spec(spec: dict, tick_hz: float, name: str = "requirement", where: str = "sizing",
                          base_dir: str | Path | None = None, options: dict | None = None) -> Requirement:
    """The :class:`Requirement` of a ``sizing:`` entry (or the CLI's options as one):
    its sea and profile files made into profiles at ``tick_hz``, its catalogue read.
    Errors name ``where`` and the key, or ``options[key]`` (the CLI's option) where given."""
    options = options or {}
    from . import motion

    check_requirement(spec, tick_hz, where)
    catalogue = None  # read first: the sea takes longer to make
    if "motors" in spec:
        try:
            catalogue = read_catalogue(spec["motors"] if base_dir is None else Path(base_dir) / spec["motors"])
        except SizingError as err:
            raise SizingError(f"{options.get('motors', f'{where}.motors')}: {err}") from None
    profiles, specs, labels = [], [], []
    sea = spec.get("sea")
    if sea is not None:
        params = {k: v for k, v in sea.items() if k not in ("generator", "fit")}
        try:
            profiles.append(motion.boat_profile(tick_hz=tick_hz, **params))
        except (ProfileError, ValueError) as err:
            raise SizingError(f"{options.get('sea', f'{where}.sea')}: {err}") from None
        specs.append({"generator": "boat", **params})
        p = profiles[-1].meta
        labels.append(f"boat, sea state {p['sea_state']}, Hs {p['significant_height_m']:g} m, "
                      f"{p['duration_s']:g} s, seed {p['seed']}" if p["sea_state"] is not None else
                      f"boat, {p['spectrum']} Hs {p['significant_height_m']:g} m, {p['duration_s']:g} s, "
                      f"seed {p['seed']}")
    for k, source in enumerate(spec.get("profiles", [])):
        path = Path(source) if base_dir is None or Path(source).is_absolute() else Path(base_dir) / source
        try:
            profiles.append(motion.import_profile(path, tick_hz))
        except (ProfileError, OSError) as err:
            raise SizingError(f"{options.get('profiles', f'{where}.profiles[{k}]')}: {err}") from None
        specs.append({"generator": "import", "source": str(source)})
        labels.append(f"profile {source}")
    return Requirement(
        name=name, profiles=profiles, specs=specs, labels=labels, payload_kg=float(spec["payload_kg"]),
        footprint_m=tuple(map(float, spec.get("payload_footprint_m", DEFAULT_FOOTPRINT_M))),
        com_height_m=float(spec.get("payload_com_height_m", DEFAULT_COM_HEIGHT_M)),
        max_rail_m=spec.get("max_rail_m"), max_rail_r=spec.get("max_rail_r"), catalogue=catalogue,
        pulleys_m=tuple(map(float, spec["pulleys_m"])) if "pulleys_m" in spec else None,
        counterweight_kg=spec.get("counterweight_kg"),
        balance_counterweights=bool(spec.get("balance_counterweights", False)), speed_mps=spec.get("speed_mps"),
        acceleration_mps2=spec.get("acceleration_mps2"))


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


def _derivatives(x: np.ndarray, tick_hz: float) -> tuple[np.ndarray, np.ndarray]:
    """Per-tick and smoothed (fourth-order central) first and second differences, as the
    speed and acceleration checks measure them, over the interior samples (the export's
    leads take the ends from and to rest within 80 % of the limits): (2, M, ...) each."""
    from .safety import central_differences

    v_s, a_s = central_differences(x, 1.0 / tick_hz)
    v_t = np.diff(x, axis=0, prepend=x[:1]) * tick_hz
    a_t = np.diff(v_t, axis=0, append=v_t[-1:]) * tick_hz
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
    bounds: object = None  # _Bounds, once the margins are known
    r_m: float | None = None  # the smallest r meeting every bound (None: none does, or the angles fail)
    binding: list = field(default_factory=list)  # the bounds failing one grid step below r_m
    why_none: list = field(default_factory=list)  # the bounds failing at the smallest admissible r

    @property
    def r_footprint_m(self) -> float:
        return self.d_min_m / self.design.d

    def excursion_m(self, r: float) -> float:
        """Largest distance of a slider from mid-travel over every profile, metres."""
        return max(float(np.max(np.abs(r * T + h))) for T, h in zip(self.T, self.heave))

    def speed_mps(self, r: float) -> float:
        return max(float(np.max(np.abs(r * d[0] + e[0]))) if d[0].size else 0.0
                   for d, e in zip(self.dT, self.dheave))

    def accel_mps2(self, r: float) -> float:
        return max(float(np.max(np.abs(r * d[1] + e[1]))) if d[1].size else 0.0
                   for d, e in zip(self.dT, self.dheave))


def _unit_rig(design: Design, constraints, increments: int):
    from .rig import Rig

    return Rig(design=design, r_m=1.0, travel_m=(0.0, 10.0), constraints=constraints, lookup_increments=increments,
               home_height_m=0.5)


def _margined(design: Design, base_rig: dict, cfg: dict):
    """The design and constraints with the export's margins taken off (ball joint, Eq. 16)."""
    from .workspace import Constraints

    lim = base_rig["limits"]
    c = cfg["constraints"]
    limit = design.ball_joint_limit_deg - lim["ball_joint_margin_deg"]
    eq16 = c["eq16_threshold"]
    if eq16 is not None:
        eq16 = math.sin(min(math.pi / 2, math.asin(eq16) + math.radians(lim["eq16_margin_deg"])))
    tight = Design(l=design.l, d=design.d, gamma_deg=design.gamma_deg, ball_joint_limit_deg=max(limit, 1e-6))
    return tight, Constraints(eq14=c["eq14"], eq16=eq16, ball_joint=True)


def screen(label: str, design: Design, req: Requirement, cfg: dict, increments: int = SCREEN_INCREMENTS) -> Screen:
    """The scale-free part of sizing ``design`` for ``req`` (see the module docstring)."""
    from . import lookup

    tick = cfg["rig"]["tick_hz"]
    tight, constraints = _margined(design, cfg["rig"], cfg)
    table = lookup.build(_unit_rig(tight, constraints, increments))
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
        dT.append(_derivatives(t, tick))
        dheave.append(_derivatives(p.heave_m[:, None], tick))
    d_min, turn = platform_edge_for(req.footprint_m)
    return Screen(label, design, table, not failure, failure, scale, T, heave, dT, dheave, d_min, turn)


# -- the choices ---------------------------------------------------------------------------

@dataclass
class Decision:
    """One sized quantity, its value, and the constraint that set it."""

    what: str
    value: str
    binding: str
    why: str


@dataclass
class Failure:
    """A constraint no rig meets: what it needs, what it has, by how much it fails."""

    constraint: str
    text: str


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

    def failure_line(self) -> str:
        return "no rig meets the requirement: " + "; ".join(f"{f.constraint}: {f.text}" for f in self.failures)

    def as_json(self) -> dict:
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
                                   for r in self.reports]})
        return out


def candidate_designs(cfg: dict, top6) -> tuple[list[tuple[str, Design]], str]:
    """The designs to try, best first, and where they come from: every Table III rank of
    the study's ``top6`` table where it exists, else the config's built design."""
    import pandas as pd

    limit = cfg["rig"]["ball_joint_limit_deg"]
    path = Path(top6) if top6 is not None else None
    if path is not None and os.path.lexists(path):
        from .files import FileError, read_csv_table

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


class _Bounds:
    """Every bound on r for one screened design, at the configured margins."""

    def __init__(self, s: Screen, req: Requirement, margin, speed: float, accel: float):
        self.s, self.req, self.margin, self.speed, self.accel = s, req, margin, speed, accel

    def margin_m(self, r: float) -> float:
        unit, value = self.margin
        return math.ceil((value * r if unit == "r" else value) * 1000 - 1e-9) / 1000

    def travel_needed_m(self, r: float) -> float:
        return 2 * (self.margin_m(r) + self.s.excursion_m(r))

    def travel_m(self, r: float) -> float:
        return math.ceil(self.travel_needed_m(r) / TRAVEL_STEP_M - 1e-9) * TRAVEL_STEP_M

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
                               f"at r = {r:.3f} m the heave and tilt need {need:.2f} m of rail travel "
                               f"(2 x {self.margin_m(r):.3g} m margin included), the ceiling is "
                               f"{self.req.max_rail_m:g} m: short by {need - self.req.max_rail_m:.3f} m"))
        v = self.s.speed_mps(r)
        if v > SCREEN_SLACK * self.speed:
            heave_v = self.s.speed_mps(0.0)
            out.append(Failure("speed", f"at r = {r:.3f} m the sliders need {v:.2f} m/s (the heave alone "
                                        f"{heave_v:.2f} m/s), the limit is {self.speed:g} m/s (the screen keeps "
                                        f"{100 * (1 - SCREEN_SLACK):.0f} % in hand): over by "
                                        f"{v - SCREEN_SLACK * self.speed:.2f} m/s"))
        a = self.s.accel_mps2(r)
        if a > SCREEN_SLACK * self.accel:
            out.append(Failure("acceleration", f"at r = {r:.3f} m the sliders need {a:.2f} m/s^2, the limit is "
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


def _box_inertia(mass: float, footprint_m, turn_deg: float, height_m: float) -> list[float]:
    """Principal moments of a uniform box on the platform (x', y', z'): ``footprint``
    length x width turned by ``turn_deg`` (0 or 90) and ``height_m`` tall."""
    length, width = footprint_m
    a, b = (width, length) if turn_deg == 0 else (length, width)  # along x', along y'
    c = height_m
    return [mass / 12 * (b * b + c * c), mass / 12 * (a * a + c * c), mass / 12 * (a * a + b * b)]


def _rig_section(base: dict, s: Screen, req: Requirement, r: float, travel: float, home: float, margin: float,
                 motor: CatalogueMotor, pulley: float, limits: dict) -> dict:
    """The ``rig:`` section of the sized rig (lengths in metres)."""
    rig = copy.deepcopy(base["rig"])
    for key in ("rail_travel_r", "home_height_r", "rail_travel_m", "home_height_m"):
        rig.pop(key, None)
    d0, l0, r0 = rig["platform_edge_r"], rig["arm_length_r"], rig["rail_radius_m"]
    if rig["design"] != "built":
        l0, d0, _ = BUILT_DESIGN
    m = rig["masses"]
    scale_area = (s.design.d * r / (d0 * r0)) ** 2
    scale_length = s.design.l * r / (l0 * r0)
    com = 2 * req.com_height_m if req.com_height_m > 0 else 0.01
    rig.update({"design": "built", "rail_radius_m": r, "arm_length_r": s.design.l, "platform_edge_r": s.design.d,
                "mounting_angle_deg": s.design.gamma_deg, "rail_travel_m": [0.0, travel], "home_height_m": home})
    rig["limits"] = {k: v for k, v in limits.items() if k not in ("rail_margin_r", "rail_margin_m")}
    rig["limits"]["rail_margin_m"] = margin
    rig["motors"].update({"travel_per_rev_m": pulley, "torque_curve": [list(p) for p in motor.torque_curve],
                          "rotor_inertia_kgm2": motor.rotor_inertia_kgm2})
    if motor.steps_per_rev is not None:
        rig["motors"]["steps_per_rev"] = int(motor.steps_per_rev)
    platform = float(f"{m['platform_kg'] * scale_area:.4g}")
    arm = float(f"{m['arm_kg'] * scale_length:.4g}")
    counterweight = m["counterweight_kg"] if req.counterweight_kg is None else req.counterweight_kg
    if req.balance_counterweights:
        counterweight = float(f"{(req.payload_kg + platform + 3 * arm) / 3 + m['carriage_kg']:.4g}")
    rig["masses"] = {
        "payload_kg": req.payload_kg, "payload_com_m": [0.0, 0.0, req.com_height_m],
        "payload_inertia_kgm2": [float(f"{v:.6g}") for v in _box_inertia(req.payload_kg, req.footprint_m,
                                                                           s.footprint_turn_deg, com)],
        "platform_kg": platform, "arm_kg": arm, "carriage_kg": m["carriage_kg"], "counterweight_kg": counterweight,
        "gravity_mps2": m["gravity_mps2"]}
    return rig


def _sized_config(base: dict, rig: dict, req: Requirement) -> dict:
    cfg = {k: copy.deepcopy(v) for k, v in base.items() if k not in ("sizing", "rig", "profiles")}
    cfg["rig"] = rig
    names = [req.name] if len(req.specs) == 1 else [f"{req.name}_{k + 1}" for k in range(len(req.specs))]
    cfg["profiles"] = {n: dict(spec) for n, spec in zip(names, req.specs)}
    return cfg


def _drive_margins(rig, req_profiles_traj, catalogue: Catalogue, pulleys, base_rig: dict, limits: dict):
    """Torque margin of every motor with every pulley along the commanded motion: belt
    forces do not depend on the motor, so one force computation serves them all.
    Returns [(motor, pulley, least margin or None, reason)] in the catalogue's order."""
    from .dynamics import Motor
    from .safety import worse, commanded_forces, follow

    forces, vel, acc = [], [], []
    for traj in req_profiles_traj:
        corners, _ = follow(rig.design, traj.heights_m / rig.r_m)
        f = commanded_forces(rig, traj.commanded, corners)
        forces.append(f.force_n)
        vel.append(worse(traj.commanded.tick_speed_mps, traj.commanded.smooth_speed_mps))
        acc.append(worse(traj.commanded.tick_accel_mps2, traj.commanded.smooth_accel_mps2))
    F, v, a = (np.concatenate(x) for x in (forces, vel, acc))
    tick = base_rig["tick_hz"]
    out = []
    for m in catalogue.motors:
        spr = m.steps_per_rev or base_rig["motors"]["steps_per_rev"]
        for p in pulleys:
            per_m = spr * base_rig["motors"]["microstepping"] / p
            if per_m * psr_config.LOWEST_USEFUL_SPEED_MPS / tick < 1:
                out.append((m, p, None, f"steps: {per_m:.4g} steps/m give less than a step per tick at "
                                        f"{psr_config.LOWEST_USEFUL_SPEED_MPS:g} m/s"))
                continue
            if per_m * limits["speed_mps"] / tick > limits["steps_per_tick"]:
                out.append((m, p, None, f"speed: {limits['speed_mps']:g} m/s is {per_m * limits['speed_mps'] / tick:.0f} "
                                        f"steps per tick, over rig.limits.steps_per_tick {limits['steps_per_tick']}"))
                continue
            motor = Motor(travel_per_rev_m=p, pullout_curve=m.torque_curve, rotor_inertia_kgm2=m.rotor_inertia_kgm2,
                          efficiency=base_rig["motors"]["efficiency"], safety_factor=limits["torque_safety_factor"])
            need = np.abs(motor.torque_nm(F, a))
            speed = motor.speed_rev_s(v)
            have = motor.available_torque_nm(speed)
            with np.errstate(divide="ignore", invalid="ignore"):
                ratio = np.where(need > 0, have / np.where(need > 0, need, 1.0), np.inf)
            k = np.unravel_index(np.argmin(ratio), ratio.shape)
            worst = float(ratio[k])
            if have[k] == 0 and abs(speed[k]) > m.torque_curve[-1][0]:
                reason = (f"speed: {abs(speed[k]):.1f} rev/s is past the end of the curve "
                          f"({m.torque_curve[-1][0]:g} rev/s)")
            else:
                reason = (f"torque: {need[k]:.2f} N m needed at {abs(speed[k]):.1f} rev/s, {have[k]:.2f} N m "
                          f"available (curve / {limits['torque_safety_factor']:g})")
            out.append((m, p, worst, reason))
    return out


def _pick(drives, excluded) -> tuple | None:
    """The cheapest motor with a pulley whose margin passes, with that motor's pulley of
    the largest margin."""
    by_motor = {}
    for m, p, margin, reason in drives:
        if (m.name, p) in excluded or margin is None or margin < TORQUE_TARGET:
            continue
        by_motor.setdefault(m.name, []).append((margin, p, m, reason))
    for m, *_ in drives:  # catalogue order: the ranking
        if m.name in by_motor:
            margin, p, motor, reason = max(by_motor[m.name], key=lambda x: (x[0], -x[1]))
            return motor, p, margin, reason
    return None


def plan_failure(reports) -> Failure:
    """The refusal of a sized rig whose plan fails: the first failing check of the first
    failing plan, in report order, as both its label and its text (the label was the
    alphabetically first failing check while the text quoted this one)."""
    bad = next(rep for rep in reports if not rep.ok)
    first = next(c for c in bad.checks if not c.ok)
    return Failure(first.name, "the plan of the sized rig fails: " + bad.first_failure())


def _config_motor(base_rig: dict) -> Catalogue:
    m = base_rig["motors"]
    motor = CatalogueMotor("the config's motor (rig.motors)", tuple(map(tuple, m["torque_curve"])),
                           float(m["rotor_inertia_kgm2"]), 0.0, int(m["steps_per_rev"]))
    return Catalogue((motor,), "price", None, "the config")


def size(base: dict, req: Requirement, top6="reports/top6.csv", increments: int = SCREEN_INCREMENTS,
         source: str = "config") -> Sizing:
    """Size the smallest rig that replicates ``req`` with the margins of the ``base``
    config (a mapping, validated here). See the module docstring for the method."""
    from . import export, lookup
    from .inverse import InverseSolver
    from . import rig as psr_rig
    from .config import rig_from_config
    from .safety import follow

    base = psr_config.validate(base, source)
    rig0 = base["rig"]
    if not req.profiles:
        raise SizingError(f"requirement {req.name}: nothing to replicate (no sea, no profiles)")
    limits = psr_rig.limits_in_metres(rig0)
    if req.speed_mps is not None:
        limits["speed_mps"] = float(req.speed_mps)
    if req.acceleration_mps2 is not None:
        limits["acceleration_mps2"] = float(req.acceleration_mps2)
    keys = psr_rig.length_keys(rig0)
    lengths = psr_rig.rig_lengths(rig0)
    r0 = rig0["rail_radius_m"]
    margin = (("r", rig0["limits"]["rail_margin_r"]) if keys["rail_margin"].endswith("_r")
              else ("m", lengths["rail_margin_m"]))
    above = lengths["home_height_m"] - lengths["rail_travel_m"][0] - lengths["rail_margin_m"]
    home_above = ("r", above / r0) if keys["home_height"].endswith("_r") else ("m", above)
    out = Sizing(req, False)
    designs, out.design_source = candidate_designs(base, top6)
    out.notes.append(f"design ratios from {out.design_source}")
    out.notes.append(f"the screen uses coarse lookup tables ({increments} increments over 0..5 r) for the angles and "
                     "the slider motion; the exact inverse (IPOPT, warm-started from the table) decides the verified plan")

    # 1-3: angles, then the smallest r of each design
    best = None
    for label, design in designs:
        s = screen(label, design, req, base, increments)
        out.screens.append(s)
        s.bounds = _Bounds(s, req, margin, limits["speed_mps"], limits["acceleration_mps2"])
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
        return out
    s = out.chosen = best
    r = s.r_m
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
        fp = req.footprint_m
        why = (f"a {fp[0]:g} x {fp[1]:g} m payload centred on the platform (turned {best.footprint_turn_deg:g} deg) "
               f"needs d >= {best.d_min_m:.3f} m: r >= {best.d_min_m:.3f} / {d.d:g} = {best.r_footprint_m:.4f} m, "
               f"rounded up to {R_STEP_M * 1000:g} mm")
    out.decisions.append(Decision("rail radius r", f"{r:.3f} m", binding, why))

    # 4: rail travel, home
    b = s.bounds
    m_m = b.margin_m(r)  # to the millimetre, up
    travel = b.travel_m(r)
    home_off = home_above[1] * r if home_above[0] == "r" else home_above[1]
    home = round(m_m + home_off, 3)
    # home sits above the low margin as in the base config, and below the high one: a calm
    # sea's heave needs less rail than that (the rail is set by home then, not by the sea)
    travel_home = round(math.ceil((home + m_m) / TRAVEL_STEP_M - 1e-9) * TRAVEL_STEP_M, 6)
    home_sets_travel = travel_home > travel + 1e-9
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
                return out

    # 5-6: drive, then verify on the written config's rig
    pulleys = req.pulleys_m or (req.catalogue.pulleys_m if req.catalogue and req.catalogue.pulleys_m else None) \
        or DEFAULT_PULLEYS_M
    catalogue = req.catalogue or _config_motor(rig0)
    if req.catalogue is None:
        out.notes.append("no motor catalogue: the config's motor (rig.motors.torque_curve) with the pulleys "
                         f"{', '.join(f'{p:g}' for p in pulleys)} m/turn")
    from .workspace import Constraints

    # the design's own table (without the margins): the warm start of the exact inverse
    real = lookup.build(_unit_rig(d, Constraints(eq14=base["constraints"]["eq14"],
                                                 eq16=base["constraints"]["eq16_threshold"], ball_joint=True),
                                  increments))
    excluded, drives, pick = set(), None, None
    travel_grown = 0
    for attempt in range(MAX_ATTEMPTS):
        if pick is None:
            # forces along the commanded motion with the first motor and pulley (the torque
            # margins of every other drive follow from the same forces)
            m0 = catalogue.motors[0]
            p0 = pulleys[len(pulleys) // 2] if drives is None else pulleys[0]
            cfg = _sized_config(base, _rig_section(base, s, req, r, travel, home, m_m, m0, p0, limits), req)
            try:
                rig = rig_from_config(cfg, f"sized rig for {req.name}")
            except psr_config.ConfigError as err:
                p0 = next((p for p in pulleys if p != p0), p0)
                cfg = _sized_config(base, _rig_section(base, s, req, r, travel, home, m_m, m0, p0, limits), req)
                try:
                    rig = rig_from_config(cfg, f"sized rig for {req.name}")
                except psr_config.ConfigError:
                    out.failures.append(Failure("config", str(err)))
                    return out
            solver = InverseSolver(rig, real)
            trajs = []
            for prof in req.profiles:
                try:
                    trajs.append(export.trajectory(solver, prof))
                except ValueError as err:  # OutOfReach: the exact inverse refuses what the screen let through
                    out.failures.append(Failure("reachable", f"{err}"))
                    return out
            drives = _drive_margins(rig, trajs, catalogue, pulleys, rig0, limits)
            pick = _pick(drives, excluded)
            if pick is None:
                ok = [x for x in drives if x[2] is not None]
                if ok:
                    m, p, margin, reason = max(ok, key=lambda x: x[2])
                    out.failures.append(Failure("torque", f"no motor of {catalogue.source} is strong enough: the "
                                                          f"best, {m.name} on {p:g} m/turn, has a least margin of "
                                                          f"{margin:.2f} (needs {TORQUE_TARGET:g} in the screen, 1 "
                                                          f"in the check): {reason}; short by "
                                                          f"{100 * (1 - margin / TORQUE_TARGET):.0f} % of torque"))
                else:
                    out.failures.append(Failure("speed", "no pulley gives the steps the controller can issue: "
                                                         + drives[0][3]))
                out.drives = drives
                return out
        motor, pulley, margin, reason = pick
        cfg = _sized_config(base, _rig_section(base, s, req, r, travel, home, m_m, motor, pulley, limits), req)
        cfg = psr_config.validate(cfg, f"sized rig for {req.name}")
        rig = rig_from_config(cfg, f"sized rig for {req.name}")
        solver = InverseSolver(rig, real)
        plans = [export.plan(solver, prof) for prof in req.profiles]
        failing = {c.name for _, rep in plans for c in rep.checks if not c.ok}
        if not failing:
            break
        if failing == {"rail travel"} and travel_grown < 10:
            travel = round(travel + TRAVEL_STEP_M, 6)
            travel_grown += 1
            continue
        if "torque" in failing and failing <= {"torque", "rail travel"}:
            excluded.add((motor.name, pulley))
            pick = _pick(drives, excluded)
            if "rail travel" in failing:
                travel = round(travel + TRAVEL_STEP_M, 6)
            if pick is None:
                out.failures.append(Failure("torque", f"{motor.name} on {pulley:g} m/turn passed the screen "
                                                      "but not the check on the quantised steps, and no other "
                                                      "drive passes: " + next(rep.first_failure() for _, rep in plans
                                                                             if not rep.ok)))
                out.drives = drives
                return out
            continue
        out.failures.append(plan_failure([rep for _, rep in plans]))
        out.reports = [rep for _, rep in plans]
        return out
    else:
        out.failures.append(Failure("verification", f"no verified rig after {MAX_ATTEMPTS} attempts"))
        return out

    # the verified rig
    from .safety import commanded_forces

    out.ok, out.config, out.rig, out.drives = True, cfg, rig, drives
    out.r_m, out.travel_m, out.home_height_m, out.rail_margin_m = r, travel, home, m_m
    out.motor, out.pulley_m = motor, pulley
    out.reports = [rep for _, rep in plans]
    lowest = 0.0
    for traj, _ in plans:
        corners, _ok = follow(rig.design, traj.heights_m / rig.r_m)
        out.forces.append(commanded_forces(rig, traj.commanded, corners))
        lowest = min(lowest, float(np.min(corners.reshape(-1, 3, 3)[:, :, 2])) * rig.r_m)
    out.frame_height_m = float(f"{travel - lowest:.3f}")
    E = s.excursion_m(r)
    heave = max(float(np.max(np.abs(h))) for h in s.heave)
    out.decisions.append(Decision(
        "rail travel", f"0..{travel:.2f} m", "home height" if home_sets_travel else "heave",
        (f"{why_home}; " if home_sets_travel else "")
        + f"the sliders move up to {E:.3f} m from mid-travel (heave up to {heave:.3f} m, the rest tilt at r = "
        f"{r:.3f} m), plus the rail margin {m_m:g} m at both ends, rounded up to {TRAVEL_STEP_M * 100:g} cm"
        + (f" and lengthened by {travel_grown} cm for the leads from and to home" if travel_grown else "")))
    out.decisions.append(Decision(
        "frame height", f"{out.frame_height_m:.2f} m", "heave",
        f"rail top above the platform's lowest corner over the requirement ({-lowest:.3f} m below the rails' "
        "low end); carriages, end stops and the payload's own height come on top"))
    cheaper = [x for x in drives if x[0].rank < motor.rank or (x[0].rank == motor.rank and x[0].name < motor.name)]
    cheaper_names = sorted({x[0].name for x in cheaper})
    if cheaper_names:
        best_cheaper = {n: max((x for x in cheaper if x[0].name == n), key=lambda x: x[2] if x[2] is not None else -1)
                        for n in cheaper_names}
        why = "cheaper motors fail: " + "; ".join(
            f"{n} at best {x[2]:.2f} on {x[1]:g} m/turn ({x[3]})" if x[2] is not None else f"{n}: {x[3]}"
            for n, x in best_cheaper.items())
        binding = "torque" if any(x[2] is not None for x in best_cheaper.values()) else "speed"
    elif req.catalogue is None:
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
        f"the largest torque margin of this motor's pulleys ({margin:.2f} in the screen); " + (others or "no other")))
    out.decisions.append(Decision("home height", f"{home:g} m", "rail margin",
                                  f"{home_off:.3g} m above the low margin, as the base config's"))
    return out


# -- the outputs ---------------------------------------------------------------------------

def config_text(result: Sizing) -> str:
    """The sized rig's config.yaml: every key written out, lengths of the rig in metres."""
    import yaml

    from .quoting import yaml_comment

    req = result.requirement
    d = result.chosen.design
    head = [
        f"# psr size: a rig for requirement {req.name!r}: " + "; ".join(req.labels),
        f"# payload {req.payload_kg:g} kg on a {req.footprint_m[0]:g} x {req.footprint_m[1]:g} m footprint, centre "
        f"of mass {req.com_height_m:g} m up. Sized: r = {result.r_m:.3f} m, l/r = {d.l:g}, d/r = {d.d:g}, "
        f"gamma = {d.gamma_deg:g},",
        f"# rail travel 0..{result.travel_m:.2f} m, {result.pulley_m:g} m per motor turn, motor {result.motor.name}. "
        "Report: sizing.md next to this file.",
        "# Every key is psr's (psr/config.schema.yaml); the rig's lengths are in metres as built. The masses other",
        "# than the payload are the base config's scaled with the rig (platform with its area, arms with their",
        "# length): measure them on the rig you build, then `psr check` every profile again.",
    ]
    # names and paths are the user's text: no line break of theirs may end a comment
    head = [yaml_comment(line) for line in head] + [""]
    body = yaml.safe_dump({k: v for k, v in result.config.items() if k != "sizing"}, sort_keys=False, default_flow_style=None, width=100)
    return "\n".join(head) + body


def report_markdown(result: Sizing, figure: str | None = "sizing.png") -> str:
    """The report ``sizing.md``; every text from outside psr (names, paths, reasons
    quoting them) passes :func:`psr.quoting.markdown_cell`, code blocks
    :func:`psr.quoting.markdown_code_block`."""
    from .quoting import markdown_cell as q
    from .quoting import markdown_code_block

    req = result.requirement
    lines = [f"# Sizing: {q(req.name)}", "", "## Requirement", ""]
    lines += [f"- {q(label)}" for label in req.labels]
    lines += [f"- payload {req.payload_kg:g} kg, footprint {req.footprint_m[0]:g} x {req.footprint_m[1]:g} m, "
              f"centre of mass {req.com_height_m:g} m above the platform",
              f"- rail ceiling: {req.max_rail_m:g} m" if req.max_rail_m else "- rail ceiling: none",
              f"- rail proportion: at most {req.max_rail_r:g} r" if req.max_rail_r else "- rail proportion: none",
              f"- motors: {q(req.catalogue.source)}" if req.catalogue else "- motors: the config's", ""]
    for p, label in zip(req.profiles, req.labels):
        lines.append(f"  - {q(label)}: roll {p.roll_deg.min():.1f}..{p.roll_deg.max():.1f} deg, pitch "
                     f"{p.pitch_deg.min():.1f}..{p.pitch_deg.max():.1f} deg, heave {p.heave_m.min():.2f}.."
                     f"{p.heave_m.max():.2f} m")
    lines += ["", "## Result", ""]
    if result.ok:
        lines += ["| quantity | value | binding constraint | why |", "| --- | --- | --- | --- |"]
        lines += [f"| {q(d.what)} | {q(d.value)} | {q(d.binding)} | {q(d.why)} |" for d in result.decisions]
    else:
        lines += ["**No rig meets the requirement.**", ""]
        lines += [f"- **{q(f.constraint)}**: {q(f.text)}" for f in result.failures]
    lines += ["", "## Designs tried", "", "| design | l/r | d/r | gamma | angles | smallest r (m) |",
              "| --- | --- | --- | --- | --- | --- |"]
    for s in result.screens:
        angles = "fit" if s.angles_ok else f"fail (fit scaled to {s.angle_scale:.3f})"
        r = getattr(s, "r_m", None)
        lines.append(f"| {q(s.label)} | {s.design.l:g} | {s.design.d:g} | {s.design.gamma_deg:g} | {angles} | "
                     f"{'-' if r is None else f'{r:.3f}'} |")
    if result.drives:
        lines += ["", "## Drives (screen: least torque margin over the requirement)", "",
                  "| motor | pulley (m/turn) | margin | limited by |", "| --- | --- | --- | --- |"]
        for m, p, margin, reason in result.drives:
            lines.append(f"| {q(m.name)} | {p:g} | {'-' if margin is None else f'{margin:.2f}'} | {q(reason)} |")
    if result.reports:
        lines += ["", "## Safety checks of the sized rig (psr.export.plan)", ""]
        for label, rep in zip(req.labels, result.reports):
            lines += [f"{q(label)}:", "", markdown_code_block(rep.text()), ""]
    if result.ok and figure:
        lines += ["", f"![the requirement's roll-pitch envelope in the rig's workspace; torque margin]({figure})", ""]
    lines += ["## Notes", ""] + [f"- {q(n)}" for n in result.notes]
    if result.ok:
        lines.append("- masses other than the payload: the base config's, the platform scaled with its area and the "
                     "arms with their length; carriage and counterweight as configured (measure them)")
    return "\n".join(lines) + "\n"


#: The files psr size writes into its folder, by role.
OUTPUT_FILES = (("config", "config.yaml"), ("report", "sizing.md"), ("figure", "sizing.png"),
                ("json", "sizing.json"))


def existing_outputs(out_dir) -> list[Path]:
    """The files of :data:`OUTPUT_FILES` that already exist (or are links) in ``out_dir``."""
    out = Path(out_dir)
    return [out / n for _, n in OUTPUT_FILES if (out / n).exists() or (out / n).is_symlink()]


def refuse_existing(out_dir, option: str = "out_dir") -> None:
    """Raise :class:`SizingError` naming the first output that exists in ``out_dir``:
    a sizing replaces another's config.yaml only when asked (``--force``)."""
    there = existing_outputs(out_dir)
    if there:
        raise SizingError(f"{there[0]}: exists ({option} {out_dir} holds an earlier sizing); "
                          "give --force to replace it, or another --out")


def write_outputs(result: Sizing, out_dir, inputs=(), force: bool = False) -> dict[str, Path]:
    """Write ``config.yaml``, ``sizing.md``, ``sizing.png`` and ``sizing.json`` of a
    successful sizing into ``out_dir`` (each atomically); returns the paths. An existing
    one is refused unless ``force``; every text is made before the first file is written."""
    from . import workspace as ws
    from .files import atomic_write, check_target
    from .plotting import plot_sizing
    from .quoting import plot_text

    if not result.ok:
        raise SizingError(result.failure_line())
    out = Path(out_dir)
    paths = {k: out / n for k, n in OUTPUT_FILES}
    if not force:
        refuse_existing(out)
    for p in paths.values():
        if out.exists():
            check_target(p, inputs)
    text = config_text(result)
    # the written config must load and give the rig that was sized
    from .config import rig_from_config

    again = rig_from_config(psr_config.validate(psr_config.parse_yaml(text, str(paths["config"])),
                                                str(paths["config"])))
    if again != result.rig:
        raise SizingError("the written config does not give the sized rig (a bug in psr)")
    report = report_markdown(result, paths["figure"].name)
    as_json = json.dumps(result.as_json(), indent=1) + "\n"
    d = result.chosen.design
    s = ws.sweep(Design(l=d.l, d=d.d, gamma_deg=d.gamma_deg, ball_joint_limit_deg=d.ball_joint_limit_deg))
    region = ws.region(s, s.valid(result.rig.constraints))
    out.mkdir(parents=True, exist_ok=True)
    for p in paths.values():
        check_target(p, inputs)
    labels = [plot_text(lab) for lab in result.requirement.labels]
    # the figure first: it is the one that can still fail (matplotlib), before any text is in place
    plot_sizing(region, [(lab, p.roll_deg, p.pitch_deg) for lab, p in zip(labels, result.requirement.profiles)],
                list(zip(labels, result.forces)), paths["figure"],
                title=plot_text(f"{result.requirement.name}: r = {result.r_m:.3f} m, l/r = {d.l:g}, d/r = {d.d:g}, "
                                f"gamma = {d.gamma_deg:g}; {result.motor.name} on {result.pulley_m:g} m/turn"))
    atomic_write(paths["config"], text, inputs=inputs)
    atomic_write(paths["report"], report, inputs=inputs)
    atomic_write(paths["json"], as_json, inputs=inputs)
    return paths


def summary(result: Sizing) -> str:
    """A few lines for the terminal (a path's control characters escaped: no terminal escapes)."""
    from .quoting import one_line

    if not result.ok:
        return result.failure_line()
    lines = [one_line(f"{d.what:26s} {d.value:22s} [{d.binding}] {d.why}") for d in result.decisions]
    lines.append(f"every safety check passes on {len(result.reports)} profile(s), least torque margin "
                 f"{min(float(np.min(f.margin)) for f in result.forces):.2f}")
    return "\n".join(lines)
