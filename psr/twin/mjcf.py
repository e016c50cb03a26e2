"""The MJCF model of a configured rig, from its geometry, masses and motors alone
(docs/twin.md, "How it is built").

The kinematic tree, in metres, world frame of docs/model.md (z up, rail 1 on +y):

- each slider a body on its rail with a slide joint along z whose value is the slider
  height (``ref`` = the home height, so ``qpos`` reads as psr's heights);
- the platform and payload one free body (the payload a body welded to the platform,
  the uniform box of its mass and principal moments, so the pair has exactly psr's
  inertia);
- each arm a body on a hinge at its platform corner, the hinge axis parallel to the
  opposite edge (Eq. 3); the ball joint at the slider is a ``connect`` equality (the
  loop closure), made stiff so that the twin's poses agree with psr.forward to rounding;
- each counterweight coupled to its carriage by adding its mass to the carriage and
  lifting twice its weight (``gravcomp``): an ideal cable over a pulley makes the pair
  one body of mass m_carriage + m_counterweight under the net weight
  (m_carriage - m_counterweight) g, which is psr.dynamics' model exactly, with no
  second body and no soft coupling constraint to add rounding;
- each motor a position actuator on its slide joint, gear = the belt efficiency, with
  the rotor's reflected inertia (times the efficiency) as the joint's armature: the
  actuator's force u is the motor torque T as a belt force, T 2 pi / p, and
  ``motor.torque_nm(F, a)`` of psr.dynamics is T for the belt force F it leaves. Its
  force limit is the pull-out curve's at standstill here; :mod:`psr.twin.simulate`
  sets it from the curve at the current speed each step;
- the rails, a top and a base ring of beams (the frame) and the carriages as collision
  geometry, the arms as capsules, the platform a triangular plate.
"""

from __future__ import annotations

import math

import numpy as np

from ..design import RAIL_ANGLES_DEG, rail_directions
from ..dynamics import Masses, metre_design
from ..rig import Rig

#: The first line of every MJCF psr writes (psr.files tells psr's MJCF from any other file by it).
MJCF_FORMAT = "psr-mjcf/1"

#: Sizes of the collision geometry that the config does not give, metres (the rig's
#: drawings would): rail section, its offset behind the ball joint, arm radius, carriage
#: half-sizes, platform thickness, clearance of the frame's rings beyond the travel.
RAIL_HALF_M = 0.02
RAIL_OFFSET_M = 0.045
ARM_RADIUS_M = 0.012
ARM_END_GAP_M = 0.03  # the capsule stops short of the joints (the hinge and ball housings)
CARRIAGE_HALF_M = (0.02, 0.05, 0.04)
PLATE_M = 0.01
FRAME_CLEARANCE_M = 0.1

#: The servo standing in for a stepper: its stiffness makes the full standstill force at
#: this fraction of one step, so a motor within its curve tracks to well under a step.
SERVO_STEP_FRACTION = 0.25
#: The loop closure and the servo: the constraint's time constant and the integrator's
#: step per servo period (omega dt at most this).
CONNECT_TIMECONST_STEPS = 2.0
OMEGA_DT = 0.4
MAX_TIMESTEP_S = 5e-4
MIN_TIMESTEP_S = 2e-5
TINY_KG = 1e-6  # a body MuJoCo moves needs a mass: a massless part gets this


def _f(x) -> str:
    """A number as MJCF text, to full precision (the twin agrees with psr to rounding)."""
    return " ".join(f"{float(v):.17g}" for v in np.ravel(x))


def payload_box_m(masses: Masses) -> tuple[float, float, float]:
    """Edge lengths (x', y', z') of the uniform box with the payload's mass and principal
    moments (a flat moment gives a box 5 mm thick), metres; the default 15 kg and
    (0.1625, 0.1625, 0.225) kg m^2 are the 0.3 x 0.3 x 0.2 m box of the config's comment."""
    m = masses.payload_kg
    ix, iy, iz = masses.payload_inertia_kgm2
    if m <= 0:
        return (0.0, 0.0, 0.0)
    return tuple(max(math.sqrt(max(6.0 * v / m, 0.0)), 0.005) for v in (iy + iz - ix, ix + iz - iy, ix + iy - iz))


class Layout:
    """The rig's home pose in metres: what the model's bodies are placed by."""

    def __init__(self, rig: Rig):
        if rig.masses is None or rig.motor is None:
            raise ValueError("the twin needs the rig's masses and motors (rig.masses, rig.motors)")
        self.rig, self.masses, self.motor = rig, rig.masses, rig.motor
        self.design_m = metre_design(rig.design, rig.r_m)
        self.rails = rail_directions()
        self.home_m = rig.home_height_m
        corners = self.design_m.home_corners(self.home_m)  # world frame, sliders at home
        self.center = corners.mean(axis=0)
        self.corners_local = corners - self.center  # platform frame = world frame at home
        self.sliders = self.design_m.r * self.rails + np.array([0.0, 0.0, self.home_m])
        self.arms = self.sliders - corners  # corner to slider, length l
        self.hinge_axes = np.array([_unit(corners[(i + 1) % 3] - corners[(i + 2) % 3]) for i in range(3)])
        self.step_m = 1.0 / rig.steps_per_m
        self.efficiency = self.motor.efficiency
        p = self.motor.travel_per_rev_m
        self.newtons_per_nm = 2 * math.pi / p  # motor torque as a belt force (the pulley)
        self.armature_kg = self.efficiency * self.motor.rotor_inertia_kgm2 * self.newtons_per_nm**2
        self.stall_force_n = float(self.motor.pullout_curve[0][1]) * self.newtons_per_nm
        m = self.masses
        self.slider_kg = max(m.carriage_kg + m.counterweight_kg, TINY_KG)
        self.gravcomp = 2 * m.counterweight_kg / self.slider_kg
        # the servo: the full standstill force (through the gear) at a fraction of a step
        self.stiffness = self.efficiency * self.stall_force_n / (SERVO_STEP_FRACTION * self.step_m)
        moving = self.slider_kg + self.armature_kg + m.arm_kg / 2
        omega = math.sqrt(self.stiffness / moving)
        self.damping = 2 * math.sqrt(self.stiffness * moving)  # critical
        self.timestep_s = min(MAX_TIMESTEP_S, max(MIN_TIMESTEP_S, OMEGA_DT / omega))


def _unit(v):
    return np.asarray(v, float) / np.linalg.norm(v)


def _rod_inertia(mass: float, vec) -> np.ndarray:
    """A uniform thin rod along ``vec`` about its centre (psr.dynamics' arm), with a trace
    of spin inertia MuJoCo needs: fullinertia order xx yy zz xy xz yz."""
    length = float(np.linalg.norm(vec))
    u = _unit(vec)
    tensor = mass * length**2 / 12 * (np.eye(3) - np.outer(u, u)) + 1e-12 * np.eye(3)
    return np.array([tensor[0, 0], tensor[1, 1], tensor[2, 2], tensor[0, 1], tensor[0, 2], tensor[1, 2]])


def mjcf_text(rig: Rig) -> str:
    """The MJCF of ``rig`` (a :class:`psr.rig.Rig` with masses and motors), as XML text
    that ``mujoco.MjModel.from_xml_string`` / ``from_xml_path`` loads."""
    g = Layout(rig)
    m, d = g.masses, g.design_m
    lo, hi = rig.travel_m
    top = hi + FRAME_CLEARANCE_M
    base = lo - d.l - FRAME_CLEARANCE_M  # below the lowest a corner can hang
    out = [f"<!-- format: {MJCF_FORMAT}; the MuJoCo twin of a psr rig: r {rig.r_m:g} m, l {d.l:g} m, "
           f"d {d.d:g} m, gamma {d.gamma_deg:g} deg (docs/twin.md) -->",
           '<mujoco model="psr-rig">',
           '  <compiler angle="radian" autolimits="true"/>',
           # filterparent off: the payload is welded to the platform, the arms' parent, and
           # MuJoCo's parent filter would hide every payload-arm contact; the pairs that
           # touch by construction are excluded one by one instead (<contact> below)
           f'  <option timestep="{_f(g.timestep_s)}" integrator="implicitfast" gravity="0 0 {_f(-m.gravity_mps2)}">',
           '    <flag filterparent="disable"/>',
           '  </option>',
           '  <visual><global offwidth="640" offheight="480"/></visual>',
           "  <asset>",
           '    <texture name="grid" type="2d" builtin="checker" rgb1="0.25 0.3 0.35" rgb2="0.2 0.25 0.3" '
           'width="256" height="256"/>',
           '    <material name="grid" texture="grid" texrepeat="8 8"/>',
           f'    <mesh name="plate" vertex="{_f(np.vstack([g.corners_local, g.corners_local - [0, 0, PLATE_M]]))}"/>',
           "  </asset>",
           "  <default>",
           '    <geom contype="1" conaffinity="1" rgba="0.6 0.6 0.65 1"/>',
           f'    <equality solref="{_f(CONNECT_TIMECONST_STEPS * g.timestep_s)} 1" solimp="0.9999 0.9999 0.001 0.5 2"/>',
           "  </default>",
           "  <worldbody>",
           '    <light pos="0 0 4" dir="0 0 -1" directional="true"/>',
           f'    <geom name="floor" type="plane" pos="0 0 {_f(base - 0.05)}" size="2 2 0.1" material="grid" '
           'contype="0" conaffinity="0"/>',
           f'    <camera name="side" pos="{_f([3 * d.r, -3 * d.r, g.center[2] + 2 * d.r])}" '
           'mode="targetbody" target="platform"/>']
    behind = d.r + RAIL_OFFSET_M
    for i in range(3):  # the frame: rings of beams joining the rails' ends
        a, b = behind * g.rails[i], behind * g.rails[(i + 1) % 3]
        for name, z in (("top", top), ("base", base)):
            out.append(f'    <geom name="frame_{name}_{i + 1}{(i + 1) % 3 + 1}" type="capsule" size="{_f(RAIL_HALF_M)}" '
                       f'fromto="{_f([*a[:2], z, *b[:2], z])}"/>')
    for i in range(3):
        angle = math.radians(RAIL_ANGLES_DEG[i])
        out += [f'    <body name="rail_{i + 1}" pos="{_f(d.r * g.rails[i])}" euler="0 0 {_f(angle)}">',
                f'      <geom name="rail_{i + 1}" type="box" pos="{_f([RAIL_OFFSET_M, 0, (top + base) / 2])}" '
                f'size="{_f([RAIL_HALF_M, RAIL_HALF_M, (top - base) / 2])}"/>',
                f'      <body name="slider_{i + 1}" pos="0 0 {_f(g.home_m)}" gravcomp="{_f(g.gravcomp)}">',
                f'        <joint name="slider_{i + 1}" type="slide" axis="0 0 1" ref="{_f(g.home_m)}" '
                f'range="{_f([lo, hi])}" armature="{_f(g.armature_kg)}"/>',
                f'        <inertial pos="0 0 0" mass="{_f(g.slider_kg)}" diaginertia="1e-4 1e-4 1e-4"/>',
                f'        <geom name="carriage_{i + 1}" type="box" pos="{_f([CARRIAGE_HALF_M[0] + 0.005, 0, 0])}" '
                f'size="{_f(CARRIAGE_HALF_M)}" rgba="0.8 0.5 0.2 1"/>',
                f'        <site name="ball_{i + 1}" pos="0 0 0" size="0.015"/>',
                "      </body>",
                "    </body>"]
    inertia = m.platform_kg * d.d**2 * np.array([1 / 24, 1 / 24, 1 / 12])
    out += [f'    <body name="platform" pos="{_f(g.center)}">',
            '      <freejoint name="platform"/>',
            f'      <inertial pos="0 0 0" mass="{_f(max(m.platform_kg, TINY_KG))}" '
            f'diaginertia="{_f(np.maximum(inertia, 1e-9))}"/>',
            '      <geom name="platform" type="mesh" mesh="plate" rgba="0.3 0.5 0.8 1"/>']
    for i in range(3):
        out.append(f'      <site name="corner_{i + 1}" pos="{_f(g.corners_local[i])}" size="0.01"/>')
    if m.payload_kg > 0:
        box = np.array(payload_box_m(m)) / 2
        out += [f'      <body name="payload" pos="{_f(m.payload_com_m)}">',
                f'        <inertial pos="0 0 0" mass="{_f(m.payload_kg)}" '
                f'diaginertia="{_f(np.maximum(m.payload_inertia_kgm2, 1e-9))}"/>',
                f'        <geom name="payload" type="box" size="{_f(box)}" rgba="0.2 0.7 0.3 0.9"/>',
                "      </body>"]
    for i in range(3):
        arm = g.arms[i]
        u = _unit(arm)
        out += [f'      <body name="arm_{i + 1}" pos="{_f(g.corners_local[i])}">',
                f'        <joint name="hinge_{i + 1}" type="hinge" axis="{_f(g.hinge_axes[i])}"/>',
                f'        <inertial pos="{_f(arm / 2)}" mass="{_f(max(m.arm_kg, TINY_KG))}" '
                f'fullinertia="{_f(_rod_inertia(max(m.arm_kg, TINY_KG), arm))}"/>',
                f'        <geom name="arm_{i + 1}" type="capsule" size="{_f(ARM_RADIUS_M)}" '
                f'fromto="{_f([*(ARM_END_GAP_M * u), *(arm - ARM_END_GAP_M * u)])}" rgba="0.7 0.7 0.7 1"/>',
                "      </body>"]
    out += ["    </body>", "  </worldbody>", "  <contact>"]
    for i in range(3):  # parts that touch by construction: the ball joint's, the hinge's, the carriage on its rail
        out.append(f'    <exclude body1="arm_{i + 1}" body2="slider_{i + 1}"/>')
        out.append(f'    <exclude body1="arm_{i + 1}" body2="platform"/>')
        out.append(f'    <exclude body1="rail_{i + 1}" body2="slider_{i + 1}"/>')
    out += ["  </contact>", "  <equality>"]
    for i in range(3):  # the ball joints: the arm's end held at the slider's joint centre
        out.append(f'    <connect name="ball_{i + 1}" body1="arm_{i + 1}" body2="slider_{i + 1}" '
                   f'anchor="{_f(g.arms[i])}"/>')
    out += ["  </equality>", "  <actuator>"]
    kp = g.stiffness / g.efficiency**2  # the actuator's length is gear x the joint's height
    kv = g.damping / g.efficiency**2
    for i in range(3):
        out.append(f'    <position name="motor_{i + 1}" joint="slider_{i + 1}" gear="{_f(g.efficiency)}" '
                   f'kp="{_f(kp)}" kv="{_f(kv)}" forcelimited="true" '
                   f'forcerange="{_f([-g.stall_force_n, g.stall_force_n])}"/>')
    out += ["  </actuator>", "</mujoco>", ""]
    return "\n".join(out)


def build_model(rig: Rig):
    """The compiled ``mujoco.MjModel`` of ``rig`` (:func:`mjcf_text`)."""
    from . import TwinError, mujoco_module

    mujoco = mujoco_module()
    try:
        return mujoco.MjModel.from_xml_string(mjcf_text(rig))
    except ValueError as err:  # MuJoCo's compiler error: a rig it cannot build
        raise TwinError(f"MuJoCo refused the rig's model: {err}") from None


def write_mjcf(rig: Rig, path, inputs=()) -> None:
    """Write the MJCF of ``rig`` to ``path`` atomically (psr.files), after MuJoCo has
    compiled it: a file MuJoCo would refuse is never written."""
    from .. import files

    text = mjcf_text(rig)
    build_model(rig)
    files.atomic_write(path, text, inputs=inputs)
