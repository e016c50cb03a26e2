"""The drive and the written rig of a sizing (docs/sizing.md, step 5): the torque margin
of every catalogue motor on every pulley along the commanded motion, the choice among
them, and the ``rig:`` section and config of the sized rig."""

from __future__ import annotations

import copy

import numpy as np

from .. import config as psr_config
from ..safety import commanded_forces, follow
from .requirement import Catalogue, CatalogueMotor, Requirement
from .screening import BUILT_DESIGN, Screen

#: The least torque margin the screen asks of a drive (the check asks 1).
TORQUE_TARGET = 1.03
#: HTD 5M pulleys of 20 to 60 teeth: 0.1 to 0.3 m of belt per turn.
DEFAULT_PULLEYS_M = (0.10, 0.12, 0.15, 0.20, 0.25, 0.30)


def _box_inertia(mass: float, footprint_m, turn_deg: float, height_m: float) -> list[float]:
    """Principal moments of a uniform box on the platform (x', y', z'): ``footprint``
    length x width turned by ``turn_deg`` (0 or 90) and ``height_m`` tall."""
    length, width = footprint_m
    a, b = (width, length) if turn_deg == 0 else (length, width)  # along x', along y'
    c = height_m
    return [mass / 12 * (b * b + c * c), mass / 12 * (a * a + c * c), mass / 12 * (a * a + b * b)]


def rig_section(base: dict, s: Screen, req: Requirement, r: float, travel: float, home: float, margin: float,
                 motor: CatalogueMotor, pulley: float, limits: dict) -> dict:
    """The ``rig:`` section of the sized rig (lengths in metres): ``base``'s rig with the
    design of ``s`` at rail radius ``r``, rail travel 0..``travel``, ``home``, the rail margin
    ``margin`` (m), ``motor`` on ``pulley`` (m/turn), ``limits`` (metres) and the payload's
    masses, the platform's and arms' scaled with the rig."""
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


def sized_config(base: dict, rig: dict, req: Requirement) -> dict:
    """The sized config: ``base`` with the ``rig:`` section ``rig`` and ``req``'s profiles
    (named after the requirement), without a ``sizing:`` section."""
    cfg = {k: copy.deepcopy(v) for k, v in base.items() if k not in ("sizing", "rig", "profiles")}
    cfg["rig"] = rig
    names = [req.name] if len(req.specs) == 1 else [f"{req.name}_{k + 1}" for k in range(len(req.specs))]
    cfg["profiles"] = {n: dict(spec) for n, spec in zip(names, req.specs)}
    return cfg


def drive_margins(rig, req_profiles_traj, catalogue: Catalogue, pulleys, base_rig: dict, limits: dict):
    """Torque margin of every motor with every pulley along the commanded motion: belt
    forces do not depend on the motor, so one force computation serves them all.
    Returns [(motor, pulley, least margin or None, reason)] in the catalogue's order."""
    from ..dynamics import Motor, torque_margin

    forces, vel, acc = [], [], []
    for traj in req_profiles_traj:
        corners, _ = follow(rig.design, traj.heights_m / rig.r_m)
        f = commanded_forces(rig, traj.commanded, corners)
        forces.append(f.force_n)
        vel.append(traj.commanded.speed_mps)  # the speed and acceleration the checks measure
        acc.append(traj.commanded.accel_mps2)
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
                out.append((m, p, None, f"speed: {limits['speed_mps']:g} m/s is "
                                        f"{per_m * limits['speed_mps'] / tick:.0f} steps per tick, over "
                                        f"rig.limits.steps_per_tick {limits['steps_per_tick']}"))
                continue
            motor = Motor(travel_per_rev_m=p, pullout_curve=m.torque_curve, rotor_inertia_kgm2=m.rotor_inertia_kgm2,
                          efficiency=base_rig["motors"]["efficiency"], safety_factor=limits["torque_safety_factor"])
            with np.errstate(divide="ignore", invalid="ignore"):
                ratio = torque_margin(F, v, a, motor)
            # the figures the reason quotes, at the least margin
            need = np.abs(motor.torque_nm(F, a))
            speed = motor.speed_rev_s(v)
            have = motor.available_torque_nm(speed)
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


def pick(drives, excluded) -> tuple | None:
    """The cheapest motor with a pulley whose margin passes, with that motor's pulley of
    the largest margin: (motor, pulley, margin, reason) of :func:`drive_margins`'s
    ``drives``, none of ``excluded`` (motor name, pulley); None if none passes."""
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


def config_motor(base_rig: dict) -> Catalogue:
    """The catalogue of one motor, the config's (``rig.motors``): the sizing without a catalogue."""
    m = base_rig["motors"]
    motor = CatalogueMotor("the config's motor (rig.motors)", tuple(map(tuple, m["torque_curve"])),
                           float(m["rotor_inertia_kgm2"]), 0.0, int(m["steps_per_rev"]))
    return Catalogue((motor,), "price", None, "the config")


