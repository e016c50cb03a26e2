"""The rig: a design at a physical scale, its rail travel, and the heave reference.

Heave is the height of the platform centre above its height in the home pose with
every slider at mid-travel (docs/inverse.md). The kinematics work in units of the rail
radius r; this module converts to metres, and reads a validated ``rig:`` section's
lengths (each given in metres or in units of r) and motors in the rig's units
(:func:`rig_lengths`, :func:`limits_in_metres`, :func:`steps_per_m`): the config layer
(:func:`psr.config.rig_from_config`) builds a :class:`Rig` with them.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import asdict, dataclass, fields, replace

import numpy as np

from .constraints import EQ16_THRESHOLD, Constraints
from .design import Design
from .dynamics import Masses, Motor
from .validation import finite


class RigError(ValueError):
    """A :class:`Rig` value out of its domain; ``field`` names it (the config layer
    says which config key set it)."""

    def __init__(self, field: str, problem: str):
        super().__init__(f"Rig.{field}: {problem}")
        self.field, self.problem = field, problem


#: The config key that sets each Rig field (for the config layer's messages).
CONFIG_KEYS = {"r_m": "rig.rail_radius_m", "tick_hz": "rig.tick_hz", "steps_per_m": "rig.motors",
               "lookup_increments": "rig.lookup_table.increments", "direction": "rig.motors.direction",
               "travel_m": "rig.rail_travel_m", "home_height_m": "rig.home_height_m"}


class LimitError(ValueError):
    """A limit of :class:`Limits` out of its range: ``key`` names it (``limits.speed_mps``),
    ``problem`` says what is wrong; the message is ``"<key>: <problem>"``."""

    def __init__(self, key: str, problem: str):
        super().__init__(f"{key}: {problem}")
        self.key, self.problem = key, problem


@dataclass(frozen=True)
class Limits:
    """What every motion file is checked against (docs/export.md). Every value is a
    finite number: rates and counts above zero, margins at least zero, the spike factor
    above one; anything else is refused here, so no caller can disable a check by
    passing NaN, infinity or a negative margin."""

    speed_mps: float = 1.5
    acceleration_mps2: float = 6.0
    steps_per_tick: int = 2000
    rail_margin_m: float = 0.05
    ball_joint_margin_deg: float = 1.0
    eq16_margin_deg: float = 1.0
    spike_factor: float = 4.0
    spike_floor_steps: int = 50
    torque_safety_factor: float = 1.5  # the motors' pull-out curve is divided by this
    # the platform's uncommanded motion, either way from zero (the home pose's)
    yaw_deg: float = 10.0
    surge_m: float = 0.5
    sway_m: float = 0.5
    # the commanded (whole-step) motion against the profile it came from (export only)
    pose_tolerance_deg: float = 0.05
    heave_tolerance_m: float = 0.001

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise LimitError(f"limits.{f.name}", f"must be a number, got {value!r}")
            if isinstance(value, int) and abs(value) > 2**53:
                raise LimitError(f"limits.{f.name}", f"must be a finite number, got an integer of {len(str(value))} digits")
            if not math.isfinite(value):
                raise LimitError(f"limits.{f.name}", f"must be a finite number, got {value!r}")
            if f.name.endswith("_margin_m") or f.name.endswith("_margin_deg"):
                if value < 0:
                    raise LimitError(f"limits.{f.name}", f"must be >= 0, got {value!r}")
            elif f.name == "spike_factor":
                if value <= 1:
                    raise LimitError(f"limits.{f.name}", f"must be > 1, got {value!r}")
            elif f.name == "torque_safety_factor":
                if value < 1:
                    raise LimitError(f"limits.{f.name}", f"must be >= 1, got {value!r}")
            elif value <= 0:
                raise LimitError(f"limits.{f.name}", f"must be > 0, got {value!r}")
            if f.type == "int" and value != int(value):
                raise LimitError(f"limits.{f.name}", f"must be a whole number, got {value!r}")

    def as_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class Rig:
    """A built rig.

    Attributes
    ----------
    design : Design
        In units of r (``design.r == 1``).
    r_m : float
        The rail radius in metres.
    travel_m : tuple[float, float]
        Lowest and highest usable slider height, metres.
    constraints : Constraints
        The physical constraints every commanded pose must satisfy (Eqs. 14, 16 and
        the ball-joint limit).
    lookup_increments : int
        Height increments per slider of the lookup table over 0..5 r.
    tick_hz : float
        The controller's clock: motion profiles are sampled at this rate.
    """

    design: Design
    r_m: float
    travel_m: tuple[float, float]
    constraints: Constraints
    lookup_increments: int = 1000
    tick_hz: float = 10.0
    home_height_m: float = 0.10
    steps_per_m: float = 8000.0
    direction: tuple[int, int, int] = (1, 1, 1)
    limits: Limits = Limits()
    masses: Masses | None = None  # with a motor: the torque check runs (docs/forces.md)
    motor: Motor | None = None

    def __post_init__(self) -> None:
        # The config layer (psr.config) refuses all of this naming the config key; a Rig
        # built in code is held to the same rules, naming its own field, so no caller gets
        # a rig that fails later (a NaN radius inside CasADi, a file that never moves).
        if not isinstance(self.limits, Limits):
            object.__setattr__(self, "limits", Limits(**self.limits))
        if self.motor is not None and self.motor.safety_factor != self.limits.torque_safety_factor:
            # one home for the rule: the limits' safety factor is the motor's
            object.__setattr__(self, "motor", replace(self.motor, safety_factor=self.limits.torque_safety_factor))
        for name in ("r_m", "tick_hz", "steps_per_m"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, numbers.Real) or not finite(value) or value <= 0:
                raise RigError(name, f"must be a finite number > 0, got {value!r}")
        if not isinstance(self.lookup_increments, numbers.Integral) or isinstance(self.lookup_increments, bool) \
                or self.lookup_increments < 10:
            raise RigError("lookup_increments", f"must be an integer >= 10, got {self.lookup_increments!r}")
        if len(self.direction) != 3 or any(d not in (1, -1) for d in self.direction):
            raise RigError("direction", f"must be three signs (1 or -1), got {self.direction!r}")
        lo, hi = self.travel_m
        if not (finite(lo) and finite(hi) and hi > lo):
            raise RigError("travel_m", f"need two finite heights, low < high, got {self.travel_m}")
        if self.design.r != 1.0:
            raise ValueError("Rig.design is in units of r (r = 1); the scale is r_m")
        margin = self.limits.rail_margin_m
        if not (finite(self.home_height_m) and lo + margin <= self.home_height_m <= hi - margin):
            raise RigError("home_height_m", f"{self.home_height_m:g} m is outside the rail travel {lo:g}..{hi:g} m "
                                            f"less its margin {margin:g} m")

    @property
    def travel_r(self) -> tuple[float, float]:
        return (self.travel_m[0] / self.r_m, self.travel_m[1] / self.r_m)

    @property
    def mid_travel_r(self) -> float:
        return 0.5 * (self.travel_r[0] + self.travel_r[1])

    @property
    def heave_reference_r(self) -> float:
        """Height of the platform centre (unit of r) in the home pose at mid-travel: heave 0."""
        return float(self.design.home_corners(self.mid_travel_r)[:, 2].mean())

    def heave_to_z_r(self, heave_m) -> np.ndarray:
        return np.asarray(heave_m, dtype=float) / self.r_m + self.heave_reference_r

    def z_r_to_heave(self, z_r) -> np.ndarray:
        return (np.asarray(z_r, dtype=float) - self.heave_reference_r) * self.r_m


#: The loosest Eq. 16 threshold a rig is held to: the built rig's (docs/export.md).
RIG_EQ16_FLOOR = EQ16_THRESHOLD


def rig_constraints(constraints: dict) -> Constraints:
    """The constraints a rig's motion is held to, from the config's ``constraints:``:
    the study may drop Eq. 14 or loosen Eq. 16 to explore, a rig never does: arms
    inside the platform collide, and past Eq. 16 the hinges near kinematic lock. So
    Eq. 14 always, Eq. 16 at the config's threshold or the built rig's 0.45, whichever
    is stricter, and the ball-joint limit."""
    return Constraints(eq14=True, eq16=max(float(constraints["eq16_threshold"]), RIG_EQ16_FLOOR), ball_joint=True)


def motor_of(rig: dict):
    """The :class:`psr.dynamics.Motor` of a validated ``rig:`` section."""
    m = rig["motors"]
    return Motor(travel_per_rev_m=m["travel_per_rev_m"], pullout_curve=m["torque_curve"],
                 rotor_inertia_kgm2=m["rotor_inertia_kgm2"], efficiency=m["efficiency"],
                 safety_factor=rig["limits"]["torque_safety_factor"])


# -- the rig's lengths in metres or in units of r (a validated rig: section, as plain dicts) --

#: Rig lengths that may be given in metres (``<stem>_m``) or in units of r (``<stem>_r``),
#: exactly one of each pair: the section's key path and the stem, with the default in
#: metres (where the rig's lengths are in metres) and in units of r (else). Both defaults
#: give the prototype's rig at r = 0.40 m.
LENGTH_PAIRS = {
    ("rig", "rail_travel"): ([0.0, 3.0], [0.0, 7.5]),
    ("rig", "home_height"): (0.10, 0.25),
    ("rig", "limits", "rail_margin"): (0.05, 0.125),
}


def to_metres(value_r, r_m: float):
    """A length (or a list of them) in units of r as metres, to 12 significant digits (so
    that 7.5 r at r = 0.40 m is 3.0 m, not 3.0000000000000004)."""
    if isinstance(value_r, (list, tuple)):
        return [to_metres(v, r_m) for v in value_r]
    return float(f"{float(value_r) * float(r_m):.12g}")


def length_keys(rig: dict) -> dict[str, str]:
    """For a filled ``rig:`` section: each length stem (``rail_travel``, ``home_height``,
    ``rail_margin``) to the dotted key it is given by (``rig.rail_travel_r``, ...)."""
    out = {}
    for (*path, stem) in LENGTH_PAIRS:
        section = rig if path == ["rig"] else rig.get("limits", {})
        where = ".".join(path)
        unit = "r" if f"{stem}_r" in section else "m"
        out[stem] = f"{where}.{stem}_{unit}"
    return out


def rig_lengths(rig: dict) -> dict:
    """The rail travel, home height and rail margin of a filled ``rig:`` section in
    metres, whichever unit each was given in: ``rail_travel_m`` (lo, hi),
    ``home_height_m``, ``rail_margin_m``."""
    r = rig["rail_radius_m"]
    limits = rig.get("limits", {})

    def get(section, stem):
        if f"{stem}_r" in section:
            return to_metres(section[f"{stem}_r"], r)
        return section[f"{stem}_m"]

    lo, hi = get(rig, "rail_travel")
    return {"rail_travel_m": (float(lo), float(hi)), "home_height_m": float(get(rig, "home_height")),
            "rail_margin_m": float(get(limits, "rail_margin"))}


def limits_in_metres(rig: dict) -> dict:
    """The ``limits:`` of a filled ``rig:`` section as :class:`Limits` takes them
    (the rail margin in metres)."""
    limits = {k: v for k, v in rig["limits"].items() if k != "rail_margin_r"}
    limits["rail_margin_m"] = rig_lengths(rig)["rail_margin_m"]
    return limits


def steps_per_m(motors: dict) -> float:
    """Motor steps per metre of slider travel of a ``motors:`` section."""
    return motors["steps_per_rev"] * motors["microstepping"] / motors["travel_per_rev_m"]
