"""Actuator forces: what each slider's belt must pull, and whether its motor can (docs/forces.md).

Inverse dynamics written once, symbolically, in CasADi on the constraint equations of
:mod:`psr.model`, by virtual work with the slider heights h as generalised coordinates
and the nine corner coordinates x as dependent ones:

    F = Q_h + (dx/dh)^T Q_x,    dx/dh = -Phi_x^-1 Phi_h,

where Q = sum over bodies of (m a - m g) . dp/dq + (I alpha + w x I w) . dtheta/dq is
the generalised force of inertia and gravity on q = (x, h). Corner velocities are
xdot = (dx/dh) hdot; accelerations solve the constraints' second time derivative,
Phi_x xddot = -Phi_h hddot - gamma, gamma = d2Phi/dt2 at zero accelerations; every
derivative is CasADi's algorithmic differentiation (no finite differences in this module).

Bodies: payload and platform as one rigid body (the platform a uniform triangular plate,
the payload at an offset in the platform frame of ``docs/model.md``), each arm a thin
rod, each carriage a point mass, each counterweight a point mass moving opposite its
carriage on an ideal cable. Rails are frictionless; the belt force is vertical, upward.

The CasADi Functions (:func:`psr.model.inverse_dynamics` and its kin) work in any one
length unit (metres here, the design scaled to ``r_m``); masses in kg, times in s.

Symbols
-------
corners : (9,)  c_1, c_2, c_3 stacked, metres
heights, velocity, acceleration : (3,)  slider heights (m), speeds (m/s), accelerations (m/s^2)
params : (5,)  the model's parameters (``Design.params``) of the design in metres
masses : (12,) ``Masses.vector``: payload_kg, payload_com_m (3), payload_inertia_kgm2 (3),
         platform_kg, arm_kg, carriage_kg, counterweight_kg, gravity_mps2
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import casadi as ca
import numpy as np

from .design import Design
from .forward import follow, forward
from .model import corner_jacobian, corner_kinematics, inverse_dynamics, static_force  # noqa: F401 (their home)
from .rates import central_differences
from .validation import finite


class DynamicsError(ValueError):
    """Invalid masses, motor data or trajectory: ``key`` the parameter at fault
    (``masses.payload_kg``; None if no one is), ``problem`` the message without it."""

    def __init__(self, problem: str, key: str | None = None):
        super().__init__(f"{key}: {problem}" if key else problem)
        self.key, self.problem = key, problem


def _finite(name: str, value, *, positive: bool = False, signed: bool = False) -> float:
    """``value`` as a finite float: > 0 where ``positive``, any sign where ``signed``,
    else >= 0; DynamicsError naming ``name``."""
    if isinstance(value, bool):
        raise DynamicsError(f"must be a number, got {value!r}", key=name)
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise DynamicsError(f"must be a number, got {value!r}", key=name) from None
    except OverflowError:  # an int no float holds: not finite
        number = value
    if not finite(number):
        raise DynamicsError(f"must be finite, got {value!r}", key=name)
    value = number
    if positive and value <= 0:
        raise DynamicsError(f"must be > 0, got {value!r}", key=name)
    if value < 0 and not signed:
        raise DynamicsError(f"must be >= 0, got {value!r}", key=name)
    return value


def _vector3(name: str, value, *, signed: bool) -> tuple[float, float, float]:
    try:
        items = list(value)
    except TypeError:
        items = None
    if items is None or len(items) != 3:
        raise DynamicsError(f"must be three numbers, got {value!r}", key=name)
    return tuple(_finite(f"{name}[{k}]", v, signed=signed) for k, v in enumerate(items))


@dataclass(frozen=True)
class Masses:
    """The moving masses of a rig. The defaults are examples (the paper's 15 kg payload and
    plausible values for a rig of the prototype's size, r = 0.40 m): **measure on your rig**.

    Parameters
    ----------
    payload_kg : float
        Payload mass. Default 15 (the paper's "enough to carry a 15 kg payload").
    payload_com_m : 3 floats
        Payload centre of mass from the platform centre, platform frame (x', y', z' of
        ``docs/model.md``: z' the platform normal, y' towards corner 1), metres. The
        only signed value. Default (0, 0, 0.10): centred, 10 cm above the plate.
    payload_inertia_kgm2 : 3 floats
        Principal moments of inertia of the payload about its centre of mass, about the
        platform axes x', y', z', kg m^2. Default (0.1625, 0.1625, 0.225): a uniform
        15 kg box 0.3 x 0.3 x 0.2 m.
    platform_kg : float
        Platform mass, a uniform equilateral triangular plate of edge d in the corners'
        plane. Default 3 (about 10 mm of aluminium at d = 0.46 m, with the hinges).
    arm_kg : float
        Mass of each arm, a uniform thin rod from slider to corner. Default 0.6.
    carriage_kg : float
        Mass of each slider's carriage (plate, bearings, ball joint, belt clamp). Default 2.
    counterweight_kg : float
        Mass of each slider's counterweight, which moves opposite its carriage. Default 6.
    gravity_mps2 : float
        Gravitational acceleration, > 0. Default 9.81.

    Every value is finite and non-negative (gravity > 0, the centre of mass any sign);
    the principal moments must satisfy the triangle inequality, as a real body's do.
    """

    payload_kg: float = 15.0
    payload_com_m: tuple[float, float, float] = (0.0, 0.0, 0.10)
    payload_inertia_kgm2: tuple[float, float, float] = (0.1625, 0.1625, 0.225)
    platform_kg: float = 3.0
    arm_kg: float = 0.6
    carriage_kg: float = 2.0
    counterweight_kg: float = 6.0
    gravity_mps2: float = 9.81

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "payload_com_m":
                value = _vector3(f"masses.{f.name}", value, signed=True)
            elif f.name == "payload_inertia_kgm2":
                value = _vector3(f"masses.{f.name}", value, signed=False)
                a, b, c = sorted(value)
                if c > a + b + 1e-12 * max(c, 1e-300):
                    raise DynamicsError(f"principal moments {value} break the triangle inequality (the largest "
                                        "exceeds the sum of the others): no body has them", key=f"masses.{f.name}")
            else:
                value = _finite(f"masses.{f.name}", value, positive=f.name == "gravity_mps2")
            object.__setattr__(self, f.name, value)

    @property
    def vector(self) -> np.ndarray:
        """The values in the order of the CasADi Functions' ``masses`` input, shape (12,)."""
        return np.array([self.payload_kg, *self.payload_com_m, *self.payload_inertia_kgm2, self.platform_kg,
                         self.arm_kg, self.carriage_kg, self.counterweight_kg, self.gravity_mps2])

    @property
    def payload_weight_n(self) -> float:
        return self.payload_kg * self.gravity_mps2

    @property
    def static_sum_n(self) -> float:
        """Sum of the three belt forces at rest, at any pose: the weight of payload, platform,
        arms and carriages less the counterweights' (the rails take only horizontal force)."""
        return self.gravity_mps2 * (self.payload_kg + self.platform_kg
                                    + 3 * (self.arm_kg + self.carriage_kg - self.counterweight_kg))


def metre_design(design: Design, r_m: float) -> Design:
    """``design`` scaled so that its rail radius is ``r_m`` metres (every length in metres)."""
    r_m = _finite("r_m", r_m, positive=True)
    return design.scaled(r_m / design.r)


def _rows(name: str, values, n: int | None = None, width: int = 3) -> np.ndarray:
    a = np.asarray(values, dtype=float)
    if a.ndim == 1 and a.shape[0] == width:
        a = a[None, :]
    if a.ndim == 3 and a.shape[1:] == (3, 3) and width == 9:
        a = a.reshape(len(a), 9)
    if a.ndim != 2 or a.shape[1] != width:
        raise DynamicsError(f"{name} must have shape (N, {width})" + (" or (N, 3, 3)" if width == 9 else "")
                            + f", got {np.shape(values)}")
    if n is not None and len(a) != n:
        raise DynamicsError(f"{name} has {len(a)} rows, the heights {n}")
    if not np.all(np.isfinite(a)):
        k, i = np.argwhere(~np.isfinite(a))[0]
        raise DynamicsError(f"{name}[{k}, {i}] is not finite ({a[k, i]})")
    return np.ascontiguousarray(a)


def solve_corners(design: Design, heights_r) -> np.ndarray:
    """Corners (N, 9), unit of the design, along a series of slider heights (unit of the
    design), each from the previous one on the physical branch (as the export does);
    raises NoSolution where a point has no solution on it."""
    h = _rows("heights", heights_r)
    corners, ok = follow(design, h)
    # where follow lost the branch it fell back to a fresh continuation, and to the previous
    # corners if that failed too: redo those points so that a failure raises
    for k in np.nonzero(~ok)[0]:
        corners[k] = forward(design, h[k]).corners.ravel()  # raises NoSolution
    return corners


def _evaluate(fn: ca.Function, *columns) -> np.ndarray:
    """Evaluate ``fn`` at N points: per-point inputs as (N, k) arrays, shared ones as 1-D."""
    n = max(len(c) for c in columns if np.ndim(c) == 2)
    rows, cols = fn.size_out(0)
    if n == 0:
        return np.zeros((0, rows) if cols == 1 else (0, rows, cols))
    from .compiled import evaluate_map

    compiled = evaluate_map(fn, columns)  # the same expressions, compiled (the torque check's forces)
    if compiled is not None:
        return compiled if cols == 1 else compiled.reshape(n, cols, rows).transpose(0, 2, 1)
    args = [np.asarray(c, float).T if np.ndim(c) == 2 else np.asarray(c, float) for c in columns]
    out = np.asarray(fn.map(n, "serial")(*args)).reshape(rows, n, cols).transpose(1, 0, 2)
    return out[:, :, 0] if cols == 1 else out


def _prepare(design, r_m, masses, heights_m, corners_r):
    if not isinstance(masses, Masses):
        raise DynamicsError(f"masses must be a Masses, got {type(masses).__name__}")
    metric = metre_design(design, r_m)
    scale = metric.r / design.r  # metres per unit of the design
    h = _rows("heights_m", heights_m)
    if corners_r is None:
        corners_r = solve_corners(design, h / scale)
    x = _rows("corners_r", corners_r, len(h), width=9) * scale
    return metric, h, x


def slider_forces(design: Design, r_m: float, masses: Masses, heights_m, velocity_mps, accel_mps2,
                  corners_r=None) -> np.ndarray:
    """Belt force on each slider, newtons, along a motion (inverse dynamics).

    Parameters
    ----------
    design : Design
        The design in any unit (a :class:`~psr.rig.Rig`'s is in units of r).
    r_m : float
        Its rail radius in metres: every length of the design is scaled by ``r_m / design.r``.
    masses : Masses
    heights_m, velocity_mps, accel_mps2 : array_like (N, 3)
        Slider heights (m), speeds (m/s) and accelerations (m/s^2), upward positive.
    corners_r : array_like (N, 3, 3) or (N, 9), optional
        The forward solution at the heights, in the design's unit (what :func:`psr.forward`
        and :func:`psr.safety.follow` return). Solved along the series when omitted.

    Returns
    -------
    ndarray (N, 3)
        The force each belt applies to its carriage, upward positive, newtons: gravity,
        the inertia of every body and the counterweights' pull included.
    """
    metric, h, x = _prepare(design, r_m, masses, heights_m, corners_r)
    v = _rows("velocity_mps", velocity_mps, len(h))
    a = _rows("accel_mps2", accel_mps2, len(h))
    return _evaluate(inverse_dynamics(), x, h, v, a, metric.params, masses.vector)


def static_forces(design: Design, r_m: float, masses: Masses, heights_m, corners_r=None) -> np.ndarray:
    """Belt forces at rest (gravity alone), newtons, (N, 3); arguments as :func:`slider_forces`."""
    metric, h, x = _prepare(design, r_m, masses, heights_m, corners_r)
    return _evaluate(static_force(), x, h, metric.params, masses.vector)


def corner_jacobians(design: Design, heights, corners) -> np.ndarray:
    """dx/dh at N points, (N, 9, 3), dimensionless; heights (N, 3) and corners in the design's unit."""
    h = _rows("heights", heights)
    x = _rows("corners", corners, len(h), width=9)
    return _evaluate(corner_jacobian(), x, h, design.params)


def jacobian_condition(design: Design, heights, corners) -> np.ndarray:
    """Condition number sigma_max / sigma_min of dx/dh (corner coordinates per slider height)
    at N points, (N,), dimensionless and independent of scale: about 1.5 at the home pose
    of the prototype, growing without bound towards a singularity (inf where dx/dh loses
    rank; NaN where Phi_x is singular and dx/dh does not exist)."""
    s = np.linalg.svd(corner_jacobians(design, heights, corners), compute_uv=False)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(s[:, -1] > 0, s[:, 0] / s[:, -1], np.inf)


# -- motors --------------------------------------------------------------------------------

#: An EXAMPLE pull-out curve, [rev/s, N m], shaped like a NEMA 34 stepper of 8.5 N m holding
#: torque on a 48-70 V driver: about 80 % of holding torque at standstill, flat to about
#: 2 rev/s, then falling roughly as 1/speed. Replace it by the manufacturer's curve for
#: your motor at your driver's voltage and current.
NEMA34_8_5NM_EXAMPLE = ((0.0, 7.0), (1.0, 6.8), (2.0, 6.3), (3.0, 5.6), (5.0, 4.3), (7.5, 3.1),
                        (10.0, 2.3), (15.0, 1.4), (20.0, 0.8), (25.0, 0.4))


@dataclass(frozen=True)
class Motor:
    """A slider's drive: motor, belt and pulley. Values are examples: read yours off the
    data sheets and measure the travel.

    Parameters
    ----------
    travel_per_rev_m : float
        Carriage travel per motor revolution, metres (the config's
        ``rig.motors.travel_per_rev_m``; gearing included). Default 0.2.
    pullout_curve : sequence of (rev/s, N m)
        Pull-out torque against speed, speeds strictly increasing from 0, interpolated
        linearly; beyond the last speed the motor is taken to have no torque (the curve
        says nothing there). Default :data:`NEMA34_8_5NM_EXAMPLE`, an example only.
    rotor_inertia_kgm2 : float
        Rotor inertia plus whatever turns with it (pulley, gear), kg m^2. Default 2.9e-4
        (an 8.5 N m NEMA 34 rotor, about 2,900 g cm^2).
    efficiency : float
        Belt and gear efficiency in (0, 1]: the motor supplies F p / (2 pi) / efficiency.
        Applied in both directions (conservative while braking). Default 0.9.
    safety_factor : float
        The torque available is the curve divided by this (>= 1): a stepper that runs out
        of torque loses steps, and the open-loop controller never knows. Default 1.5.
    """

    travel_per_rev_m: float = 0.2
    pullout_curve: tuple = NEMA34_8_5NM_EXAMPLE
    rotor_inertia_kgm2: float = 2.9e-4
    efficiency: float = 0.9
    safety_factor: float = 1.5

    def __post_init__(self) -> None:
        object.__setattr__(self, "travel_per_rev_m", _finite("motor.travel_per_rev_m", self.travel_per_rev_m,
                                                             positive=True))
        object.__setattr__(self, "rotor_inertia_kgm2", _finite("motor.rotor_inertia_kgm2", self.rotor_inertia_kgm2))
        eff = _finite("motor.efficiency", self.efficiency, positive=True)
        if eff > 1:
            raise DynamicsError(f"must lie in (0, 1], got {self.efficiency!r}", key="motor.efficiency")
        object.__setattr__(self, "efficiency", eff)
        sf = _finite("motor.safety_factor", self.safety_factor, positive=True)
        if sf < 1:
            raise DynamicsError(f"must be >= 1, got {self.safety_factor!r}", key="motor.safety_factor")
        object.__setattr__(self, "safety_factor", sf)
        try:
            curve = np.array(self.pullout_curve, dtype=float)
        except (TypeError, ValueError):
            raise DynamicsError(f"must be [[rev/s, N m], ...], got {self.pullout_curve!r}",
                                key="motor.pullout_curve") from None
        if curve.ndim != 2 or curve.shape[1] != 2 or len(curve) < 2:
            raise DynamicsError(f"need at least two [rev/s, N m] pairs, got shape {curve.shape}",
                                key="motor.pullout_curve")
        if not np.all(np.isfinite(curve)):
            raise DynamicsError("every speed and torque must be finite", key="motor.pullout_curve")
        if curve[0, 0] != 0 or not np.all(np.diff(curve[:, 0]) > 0):
            raise DynamicsError("speeds must start at 0 rev/s and strictly increase", key="motor.pullout_curve")
        if np.any(curve[:, 1] < 0):
            raise DynamicsError("torques must be >= 0", key="motor.pullout_curve")
        object.__setattr__(self, "pullout_curve", tuple(map(tuple, curve.tolist())))

    def speed_rev_s(self, velocity_mps) -> np.ndarray:
        """Motor speed, rev/s (signed as the carriage's velocity): v / travel_per_rev."""
        return np.asarray(velocity_mps, dtype=float) / self.travel_per_rev_m

    def available_torque_nm(self, speed_rev_s) -> np.ndarray:
        """Pull-out torque at |speed| divided by the safety factor, N m; 0 beyond the curve."""
        curve = np.asarray(self.pullout_curve)
        speed = np.abs(np.asarray(speed_rev_s, dtype=float))
        torque = np.interp(speed, curve[:, 0], curve[:, 1])
        return np.where(speed <= curve[-1, 0], torque, 0.0) / self.safety_factor

    def torque_nm(self, force_n, accel_mps2) -> np.ndarray:
        """Motor torque for a belt force and carriage acceleration, N m (signed as the force):
        F p / (2 pi) / efficiency + J_rotor (2 pi / p) a."""
        p = self.travel_per_rev_m
        return (np.asarray(force_n, dtype=float) * p / (2 * math.pi) / self.efficiency
                + self.rotor_inertia_kgm2 * (2 * math.pi / p) * np.asarray(accel_mps2, dtype=float))


def motor_torques(force_n, accel_mps2, motor: Motor = Motor()) -> np.ndarray:
    """Torque each motor must give, N m, (N, 3), signed (positive lifts its carriage).

    Parameters
    ----------
    force_n : array_like (N, 3)
        Belt forces (:func:`slider_forces`), newtons.
    accel_mps2 : array_like (N, 3)
        Carriage accelerations, m/s^2 (the rotor's own inertia).
    motor : Motor
    """
    return motor.torque_nm(force_n, accel_mps2)


def torque_margin(force_n, velocity_mps, accel_mps2, motor: Motor = Motor()) -> np.ndarray:
    """Available over required torque per tick and slider, (N, 3): below 1 the motor cannot
    (with its safety factor); inf where no torque is needed."""
    return _margin(motor.torque_nm(force_n, accel_mps2), motor.available_torque_nm(motor.speed_rev_s(velocity_mps)))


def _margin(torque_nm, available_nm) -> np.ndarray:
    required = np.abs(torque_nm)
    return np.where(required > 0, available_nm / np.where(required > 0, required, 1.0), np.inf)


# -- a whole profile -----------------------------------------------------------------------

@dataclass(frozen=True)
class ProfileForces:
    """Forces and torques along a motion, N ticks (from :func:`forces_over_profile`).

    Per-tick arrays are (N, 3), one column per slider; summaries are (3,), one per slider.
    """

    t_s: np.ndarray
    force_n: np.ndarray
    torque_nm: np.ndarray
    speed_rev_s: np.ndarray
    available_nm: np.ndarray
    margin: np.ndarray
    power_w: np.ndarray  # mechanical power at the belt, F v (negative: the load drives the motor)
    # what t_s counts from: "file time" (the motion's first tick, lead-in included) or
    # "profile time" (the profile's first sample: psr.export.forces)
    time_base: str = "file time"
    peak_force_n: np.ndarray = field(init=False)
    peak_torque_nm: np.ndarray = field(init=False)
    peak_torque_tick: np.ndarray = field(init=False)
    speed_at_peak_torque_rev_s: np.ndarray = field(init=False)
    min_margin: np.ndarray = field(init=False)
    min_margin_tick: np.ndarray = field(init=False)
    peak_power_w: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        cols = np.arange(3)
        k_force = np.argmax(np.abs(self.force_n), axis=0)
        k_torque = np.argmax(np.abs(self.torque_nm), axis=0)
        k_margin = np.argmin(self.margin, axis=0)
        for name, value in (("peak_force_n", self.force_n[k_force, cols]),
                            ("peak_torque_nm", self.torque_nm[k_torque, cols]), ("peak_torque_tick", k_torque),
                            ("speed_at_peak_torque_rev_s", self.speed_rev_s[k_torque, cols]),
                            ("min_margin", self.margin[k_margin, cols]), ("min_margin_tick", k_margin),
                            ("peak_power_w", np.max(np.abs(self.power_w), axis=0))):
            object.__setattr__(self, name, value)

    @property
    def ok(self) -> bool:
        """Whether every motor has its safety factor at every tick (margin >= 1)."""
        return bool(np.all(self.margin >= 1))

    def table(self):
        """Per tick: ``t_s``, then per slider ``force_N``, ``torque_Nm``, ``speed_rev_s``,
        ``available_Nm`` and ``margin`` (columns suffixed ``_1`` to ``_3``), as a DataFrame."""
        import pandas as pd

        cols = {"t_s": self.t_s}
        for name, values in (("force_N", self.force_n), ("torque_Nm", self.torque_nm),
                             ("speed_rev_s", self.speed_rev_s), ("available_Nm", self.available_nm),
                             ("margin", self.margin)):
            for i in range(3):
                cols[f"{name}_{i + 1}"] = values[:, i]
        return pd.DataFrame(cols)

    def summary(self) -> str:
        lines = []
        for i in range(3):
            lines.append(f"slider {i + 1}: peak force {self.peak_force_n[i]:8.1f} N, peak torque "
                         f"{self.peak_torque_nm[i]:6.2f} N m at {self.speed_at_peak_torque_rev_s[i]:+6.2f} rev/s "
                         f"(t = {self.t_s[self.peak_torque_tick[i]]:.1f} s {self.time_base}), min margin "
                         f"{self.min_margin[i]:5.2f} (t = {self.t_s[self.min_margin_tick[i]]:.1f} s {self.time_base}), "
                         f"peak power {self.peak_power_w[i]:7.1f} W")
        return "\n".join(lines)


def forces_over_profile(design: Design, r_m: float, masses: Masses, motor: Motor, heights_m, tick_hz: float,
                        corners_r=None, velocity_mps=None, accel_mps2=None, force_margin: float = 0.0) -> ProfileForces:
    """Forces, torques and margins along slider heights sampled at a tick rate.

    Parameters
    ----------
    design, r_m, masses : as :func:`slider_forces`
    motor : Motor
    heights_m : array_like (N, 3)
        Slider heights at every tick, metres (e.g. ``psr.export.Trajectory.heights_m``).
    tick_hz : float
        Ticks per second.
    corners_r : array_like (N, 3, 3), optional
        The forward solution at the heights (unit of the design); solved when omitted.
    velocity_mps, accel_mps2 : array_like (N, 3), optional
        Slider rates; by default the export's fourth-order central differences of the
        heights (held at rest beyond the ends), as ``psr.export.Trajectory`` has them.
    force_margin : float, optional
        Every force taken this fraction larger (>= 0) before its torque: the margin for a
        smooth path between the ticks (docs/forces.md).

    Returns
    -------
    ProfileForces
        Force, torque, speed, available torque, margin and power at every tick, and per
        slider the peak force, the peak torque with its tick and speed, the smallest
        margin with its tick, and the peak mechanical power.
    """
    tick_hz = _finite("tick_hz", tick_hz, positive=True)
    h = _rows("heights_m", heights_m)
    if velocity_mps is None or accel_mps2 is None:
        v_fd, a_fd = central_differences(h, 1.0 / tick_hz)
        velocity_mps = v_fd if velocity_mps is None else velocity_mps
        accel_mps2 = a_fd if accel_mps2 is None else accel_mps2
    v, a = _rows("velocity_mps", velocity_mps, len(h)), _rows("accel_mps2", accel_mps2, len(h))
    force_margin = _finite("force_margin", force_margin)  # >= 0
    force = slider_forces(design, r_m, masses, h, v, a, corners_r) * (1.0 + force_margin)
    speed = motor.speed_rev_s(v)
    torque, available = motor.torque_nm(force, a), motor.available_torque_nm(speed)
    return ProfileForces(t_s=np.arange(len(h)) / tick_hz, force_n=force, torque_nm=torque, speed_rev_s=speed,
                         available_nm=available, margin=_margin(torque, available), power_w=force * v)


# -- workspace force maps ------------------------------------------------------------------

def payload_only(masses: Masses) -> Masses:
    """``masses`` with everything but the payload (and gravity) set to zero."""
    return Masses(payload_kg=masses.payload_kg, payload_com_m=masses.payload_com_m,
                  payload_inertia_kgm2=masses.payload_inertia_kgm2, platform_kg=0.0, arm_kg=0.0,
                  carriage_kg=0.0, counterweight_kg=0.0, gravity_mps2=masses.gravity_mps2)


def payload_force_ratio(design: Design, r_m: float, masses: Masses, heights_r, corners_r) -> np.ndarray:
    """Largest static belt force per unit payload weight at N points, (N,), dimensionless:
    max_i |F_i| / (m g) with the payload alone (at its centre of mass; 1/3 at the home pose
    with a payload on the platform's axis). Heights and corners in the design's unit."""
    if masses.payload_kg <= 0:
        raise DynamicsError("payload_force_ratio needs a payload (masses.payload_kg > 0)")
    scale = metre_design(design, r_m).r / design.r
    h = _rows("heights_r", heights_r)
    force = static_forces(design, r_m, payload_only(masses), h * scale, corners_r)
    return np.max(np.abs(force), axis=1) / masses.payload_weight_n


@dataclass(frozen=True)
class ForceMap:
    """Static belt forces over a slider grid of one design (from :func:`force_map`).

    Grid arrays are (n2, n3[, 3]) over sliders 2 and 3 with slider 1 at ``h1`` (unit of
    r, as :class:`psr.workspace.SliderGrid`); NaN where there is no solution on the
    physical branch.
    """

    h1: float
    h2: np.ndarray
    h3: np.ndarray
    force_n: np.ndarray  # (n2, n3, 3) at rest, with every mass
    payload_ratio: np.ndarray  # (n2, n3) max_i |F_i| / payload weight, the payload alone
    condition: np.ndarray  # (n2, n3) condition number of dx/dh
    solved: np.ndarray
    valid: np.ndarray  # where the constraints given to force_map hold (solved, if none given)

    @property
    def max_force_n(self) -> float:
        """Largest static |belt force| over the valid points, newtons (NaN if none)."""
        f = np.abs(self.force_n[self.valid])
        return float(f.max()) if f.size else math.nan

    @property
    def max_payload_ratio(self) -> float:
        """Largest static belt force per unit payload weight over the valid points (NaN if none)."""
        f = self.payload_ratio[self.valid]
        return float(f.max()) if f.size else math.nan

    @property
    def max_condition(self) -> float:
        f = self.condition[self.valid]
        return float(f.max()) if f.size else math.nan


def force_map(design: Design, r_m: float, masses: Masses = Masses(), grid=None, constraints=None,
              sweep=None) -> ForceMap:
    """Static belt forces, payload force ratio and Jacobian condition over a slider grid.

    Parameters
    ----------
    design : Design
        In units of r (``design.r`` the grid's unit).
    r_m : float
        Rail radius in metres.
    masses : Masses
    grid : psr.workspace.SliderGrid, optional
        Default: the study's 200 x 200 grid.
    constraints : psr.workspace.Constraints, optional
        Where given, ``valid`` marks the points where they hold (the ball joint at the
        design's mounting angle); otherwise every solved point is valid.
    sweep : psr.workspace.Sweep, optional
        A sweep of ``design`` already made (it is made here otherwise).
    """
    from . import workspace

    if sweep is None:
        sweep = workspace.sweep(design, grid if grid is not None else workspace.SliderGrid())
    elif sweep.design != design:
        raise DynamicsError("the sweep is of another design")
    sol = sweep.solution
    solved = sol.solved
    heights, corners = sol.heights[solved], sol.corners[solved].reshape(-1, 9)
    scale = metre_design(design, r_m).r / design.r

    def grid_of(values):
        out = np.full(solved.shape + values.shape[1:], np.nan)
        out[solved] = values
        return out

    force = static_forces(design, r_m, masses, heights * scale, corners)
    ratio = (payload_force_ratio(design, r_m, masses, heights, corners) if masses.payload_kg > 0
             else np.full(len(heights), np.nan))
    cond = jacobian_condition(design, heights, corners)
    valid = solved.copy() if constraints is None else sweep.valid(constraints) & solved
    return ForceMap(h1=sol.h1, h2=sol.h2, h3=sol.h3, force_n=grid_of(force), payload_ratio=grid_of(ratio),
                    condition=grid_of(cond), solved=solved, valid=valid)
