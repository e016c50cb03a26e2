"""Actuator forces (psr.dynamics) against independent references: the potential energy's
gradient along the constraint manifold, the power balance d(T + V)/dt = F . hdot, mirror
symmetry, scaling, and Pinocchio's rigid-body dynamics of the same mechanism.

The references here share nothing with psr.dynamics but the geometry: the constraint
residual and its Jacobians are written out again in numpy (Newton polishes every solution
to machine precision with them), the platform's angular velocity comes from the corner
velocities by a least-squares fit of a rigid motion (not from the rotation matrix), and
the energies are plain sums over bodies.
"""

import math
from dataclasses import replace

import numpy as np
import pytest

from psr import Design, forward
from psr import dynamics as dy
from psr.design import rail_directions
from psr.model import CYCLIC

R_M = 0.40
DESIGN = Design(0.975, 1.15)  # the prototype, units of r
METRIC = DESIGN.scaled(R_M)
T = rail_directions()
Z = np.array([0.0, 0.0, 1.0])
#: Every mass non-zero, the payload off-centre with unequal moments, so every term counts.
MASSES = dy.Masses(payload_kg=12.0, payload_com_m=(0.03, -0.05, 0.12), payload_inertia_kgm2=(0.20, 0.30, 0.25),
                   platform_kg=3.5, arm_kg=0.7, carriage_kg=1.8, counterweight_kg=4.0, gravity_mps2=9.81)


# -- the independent reference ---------------------------------------------------------------

def residual(design, x, h):
    c = x.reshape(3, 3)
    a = design.r * T + h[:, None] * Z - c
    arm = np.sum(a * a, axis=1) - design.l**2
    edge = [np.sum((c[j] - c[k]) ** 2) - design.d**2 for j, k in CYCLIC]
    hinge = [a[i] @ (c[j] - c[k]) for i, (j, k) in enumerate(CYCLIC)]
    return np.concatenate([arm, edge, hinge])


def jacobians(design, x, h):
    """d residual / d corners (9, 9) and d residual / d heights (9, 3), by hand."""
    c = x.reshape(3, 3)
    a = design.r * T + h[:, None] * Z - c
    jx, jh = np.zeros((9, 9)), np.zeros((9, 3))
    for i, (j, k) in enumerate(CYCLIC):
        jx[i, 3 * i:3 * i + 3] = -2 * a[i]
        jh[i, i] = 2 * a[i, 2]
        e = c[j] - c[k]
        jx[3 + i, 3 * j:3 * j + 3] = 2 * e
        jx[3 + i, 3 * k:3 * k + 3] = -2 * e
        jx[6 + i, 3 * i:3 * i + 3] = -e
        jx[6 + i, 3 * j:3 * j + 3] = a[i]
        jx[6 + i, 3 * k:3 * k + 3] = -a[i]
        jh[6 + i, i] = e[2]
    return jx, jh


def polish(design, x, h):
    """Newton on the numpy residual until it stops improving (machine precision)."""
    x = np.array(x, float).reshape(9)
    for _ in range(8):
        g = residual(design, x, h)
        if np.max(np.abs(g)) < 1e-15 * design.r**2:
            break
        x = x - np.linalg.solve(jacobians(design, x, h)[0], g)
    assert np.max(np.abs(residual(design, x, h))) < 1e-13 * design.r**2
    return x


def rotation(x):
    c = x.reshape(3, 3)
    p = c.mean(axis=0)
    n = np.cross(c[0] - c[2], c[0] - c[1])
    z = n / np.linalg.norm(n)
    y = (c[0] - p) / np.linalg.norm(c[0] - p)
    return np.stack([np.cross(y, z), y, z], axis=1)


def plate_inertia(design, m):
    return np.diag([m.platform_kg * design.d**2 / 24] * 2 + [m.platform_kg * design.d**2 / 12])


def potential(design, m, x, h):
    c = x.reshape(3, 3)
    p = c.mean(axis=0)
    z_load = p[2] + (rotation(x) @ np.array(m.payload_com_m))[2]
    arms = m.arm_kg * np.sum((h + c[:, 2]) / 2)
    return m.gravity_mps2 * (m.platform_kg * p[2] + m.payload_kg * z_load + arms
                             + (m.carriage_kg - m.counterweight_kg) * h.sum())


def kinetic(design, m, x, h, hd):
    jx, jh = jacobians(design, x, h)
    xd = -np.linalg.solve(jx, jh @ hd)
    c, v = x.reshape(3, 3), xd.reshape(3, 3)
    p, vp = c.mean(axis=0), v.mean(axis=0)
    rel, vrel = c - p, v - vp
    # the rigid motion's angular velocity: sum r x (w x r) = sum r x v
    geometric = sum(np.dot(r, r) * np.eye(3) - np.outer(r, r) for r in rel)
    w = np.linalg.solve(geometric, sum(np.cross(r, u) for r, u in zip(rel, vrel)))
    assert np.allclose(vrel, np.cross(w, rel), atol=1e-9 * max(1.0, np.abs(vrel).max()))  # rigid
    rot = rotation(x)
    com = rot @ np.array(m.payload_com_m)
    v_load = vp + np.cross(w, com)
    inertia = rot @ (plate_inertia(design, m) + np.diag(m.payload_inertia_kgm2)) @ rot.T
    ke = 0.5 * m.platform_kg * vp @ vp + 0.5 * m.payload_kg * v_load @ v_load + 0.5 * w @ inertia @ w
    vs = hd[:, None] * Z
    ke += m.arm_kg / 6 * np.sum(vs * vs + vs * v + v * v)
    ke += 0.5 * (m.carriage_kg + m.counterweight_kg) * hd @ hd
    return ke


# central differences, 6th order: weights for f(t + k delta), k = -3..3
FD6 = np.array([-1, 9, -45, 0, 45, -9, 1]) / 60.0


def solution(design, h, guess=None):
    """Corners at heights h (design units), polished, by continuation from home."""
    if guess is None:
        guess = forward(design, h).corners
    return polish(design, guess, h)


def workspace_poses(n=6, seed=3):
    """Heights (r) across the workspace where the prototype's constraints hold."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        h = 2.5 + rng.uniform(-0.9, 0.9, 3)
        try:
            pose = forward(DESIGN, h)
        except ValueError:
            continue
        if all(pose.holds(0.45).values()) and np.all(pose.ball_joint_deg < 30):
            out.append((h, pose.corners.ravel()))
    return out


# -- statics -------------------------------------------------------------------------------

@pytest.mark.parametrize("masses", [MASSES, dy.Masses()], ids=["off-centre", "default"])
def test_static_forces_are_the_gradient_of_the_potential_energy(masses):
    """At rest F_i = dV/dh_i along the manifold; the derivative by 6th-order central differences
    of V at polished forward solutions, step 1e-3 m: truncation ~ step^6 V^(7) ~ 1e-15 N, rounding
    ~ eps V / step ~ 1e-10 N against forces of tens of newtons."""
    step = 1e-3
    for h_r, x_r in workspace_poses():
        h, x = h_r * R_M, polish(METRIC, x_r * R_M, h_r * R_M)
        grad = np.zeros(3)
        for i in range(3):
            for k, w in zip(range(-3, 4), FD6):
                if w:
                    hk = h + k * step * np.eye(3)[i]
                    grad[i] += w * potential(METRIC, masses, polish(METRIC, x, hk), hk)
            grad[i] /= step
        force = dy.static_forces(DESIGN, R_M, masses, h, corners_r=x / R_M)[0]
        assert np.max(np.abs(force - grad)) <= 1e-6 * np.max(np.abs(force)), (h_r, force, grad)
        # and the full inverse dynamics at zero rates is the same
        zero = np.zeros((1, 3))
        assert np.allclose(dy.slider_forces(DESIGN, R_M, masses, h, zero, zero, x / R_M)[0], force, rtol=1e-12)


def test_static_forces_add_up_to_the_weight_at_any_pose():
    """Rails take only horizontal force: at rest the belts carry every weight less the counterweights'."""
    h = np.array([p[0] for p in workspace_poses()])
    x = np.array([p[1] for p in workspace_poses()])
    force = dy.static_forces(DESIGN, R_M, MASSES, h * R_M, corners_r=x)
    assert np.allclose(force.sum(axis=1), MASSES.static_sum_n, rtol=1e-10)


# -- dynamics ------------------------------------------------------------------------------

class Trajectory:
    """h(t) = h0 + sum_k A_k sin(w_k t + phi_k) per slider (metres): smooth, analytic rates."""

    def __init__(self, seed):
        rng = np.random.default_rng(seed)
        self.h0 = R_M * (2.5 + rng.uniform(-0.3, 0.3, 3))
        self.amp = rng.uniform(0.02, 0.06, (3, 3))
        self.omega = rng.uniform(1.0, 4.0, (3, 3))
        self.phase = rng.uniform(0, 2 * np.pi, (3, 3))

    def __call__(self, t):
        arg = self.omega * t + self.phase
        h = self.h0 + np.sum(self.amp * np.sin(arg), axis=1)
        v = np.sum(self.amp * self.omega * np.cos(arg), axis=1)
        a = -np.sum(self.amp * self.omega**2 * np.sin(arg), axis=1)
        return h, v, a


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_power_balance_on_smooth_trajectories(seed):
    """F . hdot = d(T + V)/dt. T and V from the reference above; the derivative by 6th-order
    central differences in time, step 2e-3 s, of T + V at polished solutions: with rates up to
    4 rad/s the truncation error is ~ step^6 w^7 E / 140 ~ 1e-12 W, rounding ~ eps E / step
    ~ 1e-11 W, against powers of several watts: 1e-6 relative is reached with room to spare."""
    traj = Trajectory(seed)
    step = 2e-3
    x = forward(METRIC, traj(0.0)[0]).corners.ravel()
    for t in np.linspace(0.0, 3.0, 7):
        h, v, a = traj(t)
        x = solution(METRIC, h, x)
        energy = []
        for k in range(-3, 4):
            hk, vk, _ = traj(t + k * step)
            xk = polish(METRIC, x, hk)
            energy.append(kinetic(METRIC, MASSES, xk, hk, vk) + potential(METRIC, MASSES, xk, hk))
        d_energy = FD6 @ np.array(energy) / step
        force = dy.slider_forces(DESIGN, R_M, MASSES, h, v, a, x / R_M)[0]
        power = force @ v
        scale = np.sum(np.abs(force * v))
        assert abs(power - d_energy) <= 1e-6 * scale, (t, power, d_energy)


def test_corner_kinematics_are_the_time_derivatives_of_the_corners():
    """The module's corner velocity and acceleration against differences of polished solutions."""
    traj = Trajectory(5)
    step = 2e-3
    h, v, a = traj(0.7)
    x = solution(METRIC, h)
    xs = np.array([polish(METRIC, x, traj(0.7 + k * step)[0]) for k in range(-3, 4)])
    xd, xdd = dy.corner_kinematics()(x, h, v, a, METRIC.params)
    d2 = np.array([2, -27, 270, -490, 270, -27, 2]) / 180.0
    assert np.allclose(np.asarray(xd).ravel(), FD6 @ xs / step, rtol=0, atol=1e-9)
    assert np.allclose(np.asarray(xdd).ravel(), d2 @ xs / step**2, rtol=0, atol=1e-5)


def mass_matrix(design, m, x, h):
    """M(h) of T = hdot^T M hdot / 2, by polarisation of the reference kinetic energy (exact)."""
    e = np.eye(3)
    t1 = [kinetic(design, m, x, h, e[i]) for i in range(3)]
    mm = np.diag(2.0 * np.array(t1))
    for i in range(3):
        for j in range(i + 1, 3):
            mm[i, j] = mm[j, i] = kinetic(design, m, x, h, e[i] + e[j]) - t1[i] - t1[j]
    return mm


@pytest.mark.parametrize("seed", [0, 4])
def test_lagrange_equations_of_the_reduced_energy(seed):
    """Component by component, F = d/dt dT/dhdot - dT/dh + dV/dh with T(h, hdot) and V(h) the
    reference energies on the manifold: dT/dhdot = M(h) hdot exactly, the d/dt and d/dh by
    6th-order central differences (steps 2e-3 s, 1e-3 m; errors ~1e-10 N as above). Unlike the
    power balance this sees terms that do no work, such as the gyroscopic w x I w. Compared on
    the dynamic part F - F_static (several newtons), to 1e-6 of it."""
    traj = Trajectory(seed)
    dt, dh = 2e-3, 1e-3
    for t in (0.4, 1.9):
        h, v, a = traj(t)
        x = solution(METRIC, h)
        momentum = []
        for k in range(-3, 4):
            hk, vk, _ = traj(t + k * dt)
            momentum.append(mass_matrix(METRIC, MASSES, polish(METRIC, x, hk), hk) @ vk)
        ref = FD6 @ np.array(momentum) / dt
        for i in range(3):
            for k, w in zip(range(-3, 4), FD6):
                if w:
                    hk = h + k * dh * np.eye(3)[i]
                    xk = polish(METRIC, x, hk)
                    ref[i] += w * (potential(METRIC, MASSES, xk, hk) - kinetic(METRIC, MASSES, xk, hk, v)) / dh
        force = dy.slider_forces(DESIGN, R_M, MASSES, h, v, a, x / R_M)[0]
        dynamic = force - dy.static_forces(DESIGN, R_M, MASSES, h, corners_r=x / R_M)[0]
        assert np.max(np.abs(dynamic)) > 1.0  # the check has something to check
        assert np.max(np.abs(force - ref)) <= 1e-6 * np.max(np.abs(dynamic)), (t, force, ref)


# -- symmetry and scale ----------------------------------------------------------------------

def test_mirrored_poses_give_mirrored_forces():
    """Swapping sliders 2 and 3 mirrors the mechanism in the y-z plane (docs/model.md); with a
    payload symmetric in that plane (centre of mass at x' = 0) the forces swap too, inertia included."""
    masses = dy.Masses(payload_com_m=(0.0, 0.04, 0.12), payload_inertia_kgm2=(0.2, 0.3, 0.25))
    swap = [0, 2, 1]
    traj = Trajectory(7)
    for t in (0.0, 0.8, 2.1):
        h, v, a = traj(t)
        f = dy.slider_forces(DESIGN, R_M, masses, h[None], v[None], a[None])[0]
        g = dy.slider_forces(DESIGN, R_M, masses, h[swap][None], v[swap][None], a[swap][None])[0]
        assert np.allclose(g, f[swap], rtol=1e-9, atol=1e-9 * np.abs(f).max())
    # an off-plane centre of mass breaks the symmetry
    off = dy.Masses(payload_com_m=(0.05, 0.0, 0.1))
    h = np.array([1.0, 0.9, 1.1])
    f = dy.static_forces(DESIGN, R_M, off, h[None])[0]
    g = dy.static_forces(DESIGN, R_M, off, h[swap][None])[0]
    assert not np.allclose(g, f[swap], rtol=1e-3)


def test_home_pose_shares_the_load_equally():
    """At the home pose, centred payload: three equal forces. With massless arms and no
    counterweights they add up to the weight of payload, platform and the three carriages
    (each carriage hangs on its own belt)."""
    masses = dy.Masses(payload_com_m=(0.0, 0.0, 0.2), arm_kg=0.0, counterweight_kg=0.0)
    h = np.full((1, 3), 0.9)
    x = DESIGN.home_corners(0.9 / R_M).reshape(1, 9)
    f = dy.static_forces(DESIGN, R_M, masses, h, x)[0]
    assert np.allclose(f, f[0], rtol=1e-12)
    weight = masses.gravity_mps2 * (masses.payload_kg + masses.platform_kg + 3 * masses.carriage_kg)
    assert math.isclose(f.sum(), weight, rel_tol=1e-12)
    # carriages alone: each belt carries its own
    only = dy.Masses(payload_kg=0, payload_inertia_kgm2=(0, 0, 0), platform_kg=0, arm_kg=0, counterweight_kg=0)
    assert np.allclose(dy.static_forces(DESIGN, R_M, only, h, x)[0], only.carriage_kg * only.gravity_mps2)
    # counterweights balancing carriages and a third of the rest leave nothing at rest
    rest = masses.payload_kg + masses.platform_kg
    balanced = dy.Masses(payload_com_m=(0, 0, 0.2), arm_kg=0.0, counterweight_kg=masses.carriage_kg + rest / 3)
    assert np.allclose(dy.static_forces(DESIGN, R_M, balanced, h, x), 0, atol=1e-10)
    # a heave is shared equally as well, with the inertia of everything on it
    a = np.full((1, 3), 2.0)
    fd = dy.slider_forces(DESIGN, R_M, masses, h, np.zeros((1, 3)), a, x)[0]
    assert math.isclose(fd.sum(), weight * (1 + 2.0 / masses.gravity_mps2), rel_tol=1e-12)


def test_scaling_every_length():
    """Lengths x k at fixed masses (centre of mass x k, moments of inertia x k^2): static forces
    are unchanged, static torques scale with the pulley, and the dynamic part of the force at
    rates x k (same times, so the motion is the same in units of r) scales by k."""
    k = 2.5
    traj = Trajectory(9)
    masses = MASSES
    big = replace(masses, payload_com_m=k * np.array(masses.payload_com_m),
                  payload_inertia_kgm2=k**2 * np.array(masses.payload_inertia_kgm2))
    h, v, a = (np.array(u)[None] for u in traj(1.3))
    x = forward(DESIGN, h[0] / R_M).corners.reshape(1, 9)
    s1 = dy.static_forces(DESIGN, R_M, masses, h, x)
    sk = dy.static_forces(DESIGN, k * R_M, big, k * h, x)
    assert np.allclose(sk, s1, rtol=1e-10)
    # the same design given in another unit is the same rig
    assert np.allclose(dy.static_forces(DESIGN.scaled(3.0), R_M, masses, h, 3 * x), s1, rtol=1e-10)
    d1 = dy.slider_forces(DESIGN, R_M, masses, h, v, a, x) - s1
    dk = dy.slider_forces(DESIGN, k * R_M, big, k * h, k * v, k * a, x) - sk
    assert np.allclose(dk, k * d1, rtol=1e-9)
    motor = dy.Motor(rotor_inertia_kgm2=0.0)
    zero = np.zeros_like(s1)
    t1 = dy.motor_torques(s1, zero, motor)
    assert np.allclose(dy.motor_torques(sk, zero, motor), t1)
    bigger = dy.Motor(travel_per_rev_m=k * motor.travel_per_rev_m, rotor_inertia_kgm2=0.0)
    assert np.allclose(dy.motor_torques(sk, zero, bigger), k * t1)


# -- motors ----------------------------------------------------------------------------------

def test_motor_model():
    motor = dy.Motor()
    p, eta = motor.travel_per_rev_m, motor.efficiency
    f, a = np.array([[100.0, -50.0, 0.0]]), np.array([[0.0, 0.0, 3.0]])
    expected = f * p / (2 * np.pi) / eta + motor.rotor_inertia_kgm2 * 2 * np.pi / p * a
    assert np.allclose(dy.motor_torques(f, a, motor), expected)
    assert np.allclose(motor.speed_rev_s([0.5, -1.0]), [2.5, -5.0])
    curve = np.array(motor.pullout_curve)
    # linear between the table's points, symmetric in direction, divided by the safety factor
    mid = 0.5 * (curve[3, 0] + curve[4, 0])
    assert math.isclose(float(motor.available_torque_nm(-mid)),
                        0.5 * (curve[3, 1] + curve[4, 1]) / motor.safety_factor)
    assert motor.available_torque_nm(curve[-1, 0] + 1) == 0  # beyond the curve: nothing known
    margin = dy.torque_margin(f, np.zeros((1, 3)), np.zeros((1, 3)), motor)
    assert math.isclose(margin[0, 0], curve[0, 1] / motor.safety_factor / abs(expected[0, 0]))
    assert margin[0, 2] == np.inf
    for bad in ({"efficiency": 0}, {"efficiency": 1.2}, {"safety_factor": 0.5}, {"travel_per_rev_m": -1},
                {"rotor_inertia_kgm2": math.nan}, {"pullout_curve": [[1, 2], [2, 1]]},
                {"pullout_curve": [[0, 2], [0, 1]]}, {"pullout_curve": [[0, 2], [1, -1]]}, {"pullout_curve": [[0, 1]]}):
        with pytest.raises(dy.DynamicsError):
            dy.Motor(**bad)


def test_heavy_payload_exceeds_the_default_motor():
    """The paper's 15 kg holds at home with margin; 150 kg does not (margin below 1) even at rest."""
    h = np.full((1, 3), 1.0)
    x = DESIGN.home_corners(1.0 / R_M).reshape(1, 9)
    zero = np.zeros((1, 3))
    light = dy.static_forces(DESIGN, R_M, dy.Masses(), h, x)
    assert np.all(dy.torque_margin(light, zero, zero) > 1)
    heavy = dy.static_forces(DESIGN, R_M, dy.Masses(payload_kg=150.0), h, x)
    margin = dy.torque_margin(heavy, zero, zero)
    assert np.all(margin < 1), margin


def test_masses_are_validated():
    assert dy.Masses().vector.shape == (12,)
    for bad in ({"payload_kg": -1}, {"arm_kg": math.nan}, {"gravity_mps2": 0}, {"counterweight_kg": math.inf},
                {"payload_com_m": (0, 0)}, {"payload_com_m": (0, math.nan, 0)}, {"platform_kg": "heavy"},
                {"payload_inertia_kgm2": (0.1, 0.1, -0.1)}, {"payload_inertia_kgm2": (0.1, 0.1, 0.3)},
                {"carriage_kg": True}):
        with pytest.raises(dy.DynamicsError):
            dy.Masses(**bad)
    assert dy.Masses(payload_com_m=(-0.1, 0.2, -0.3)).payload_com_m == (-0.1, 0.2, -0.3)


@pytest.mark.parametrize("kwargs", [{"payload_kg": 10**400}, {"payload_com_m": (0, -10**400, 0)}])
def test_an_integer_no_float_holds_is_not_finite(kwargs):
    """A mass of 10^400 (an int float() cannot take) is named as not finite, not an OverflowError."""
    with pytest.raises(dy.DynamicsError, match=r"^masses\.payload_\w+(\[1\])?: must be finite, got "):
        dy.Masses(**kwargs)


# -- profile and maps ------------------------------------------------------------------------

def test_forces_over_profile():
    traj = Trajectory(11)
    tick_hz = 50.0
    t = np.arange(300) / tick_hz
    rows = [traj(tk) for tk in t]
    h = np.array([r[0] for r in rows])
    v = np.array([r[1] for r in rows])
    a = np.array([r[2] for r in rows])
    motor = dy.Motor()
    out = dy.forces_over_profile(DESIGN, R_M, dy.Masses(), motor, h, tick_hz, velocity_mps=v, accel_mps2=a)
    force = dy.slider_forces(DESIGN, R_M, dy.Masses(), h, v, a)
    assert np.allclose(out.force_n, force)
    assert np.allclose(out.torque_nm, dy.motor_torques(force, a, motor))
    assert np.allclose(out.margin, dy.torque_margin(force, v, a, motor))
    k = out.peak_torque_tick
    cols = np.arange(3)
    assert np.allclose(np.abs(out.peak_torque_nm), np.abs(out.torque_nm).max(axis=0))
    assert np.allclose(out.speed_at_peak_torque_rev_s, v[k, cols] / motor.travel_per_rev_m)
    assert np.allclose(out.min_margin, out.margin.min(axis=0))
    assert np.allclose(out.peak_power_w, np.abs(force * v).max(axis=0))
    assert out.ok == bool(np.all(out.margin >= 1))
    assert "slider 3" in out.summary()
    # the export's differences of the heights by default: close to the analytic rates
    fd = dy.forces_over_profile(DESIGN, R_M, dy.Masses(), motor, h, tick_hz)
    inner = slice(5, -5)
    assert np.allclose(fd.force_n[inner], force[inner], rtol=1e-3)


def test_force_map_matches_pointwise_forces():
    from psr.workspace import Constraints, SliderGrid

    grid = SliderGrid(n=31)
    fmap = dy.force_map(DESIGN, R_M, MASSES, grid, constraints=Constraints(eq14=True, eq16=0.45, ball_joint=True))
    assert fmap.force_n.shape == (31, 31, 3) and fmap.valid.sum() > 20
    assert np.all(fmap.valid <= fmap.solved)
    assert np.all(np.isnan(fmap.force_n[~fmap.solved]))
    i, j = np.argwhere(fmap.valid)[len(np.argwhere(fmap.valid)) // 2]
    h = np.array([fmap.h1, fmap.h2[i], fmap.h3[j]])
    pose = forward(DESIGN, h)
    f = dy.static_forces(DESIGN, R_M, MASSES, h[None] * R_M, pose.corners[None])[0]
    assert np.allclose(fmap.force_n[i, j], f, rtol=1e-8)
    assert np.allclose(np.nansum(fmap.force_n, axis=-1)[fmap.solved], MASSES.static_sum_n, rtol=1e-9)
    assert math.isclose(fmap.max_force_n, np.abs(fmap.force_n[fmap.valid]).max())
    # payload alone, per unit payload weight: 1/3 at home with a payload on the axis
    home = dy.payload_force_ratio(DESIGN, R_M, dy.Masses(), np.full((1, 3), 2.5), DESIGN.home_corners(2.5)[None])
    assert math.isclose(home[0], 1 / 3, rel_tol=1e-12)
    assert fmap.max_payload_ratio >= 1 / 3
    assert np.all(fmap.condition[fmap.solved] >= 1)


# -- Pinocchio ---------------------------------------------------------------------------------

def pinocchio_rig(pin, design, m):
    """The mechanism as a Pinocchio tree cut at the three ball joints: the platform a free
    flyer; at each corner a revolute joint (the hinge, axis parallel to the opposite edge) to
    its arm; each carriage on a prismatic joint from the ground; each counterweight on its own
    prismatic joint. Loops closed by constraints: arm tip = ball joint on the carriage (3 each)
    and counterweight height = -carriage height (1 each)."""
    model = pin.Model()
    model.gravity = pin.Motion(np.array([0, 0, -m.gravity_mps2]), np.zeros(3))
    rho = design.d / math.sqrt(3)
    plate = pin.Inertia(m.platform_kg, np.zeros(3), plate_inertia(design, m))
    load = pin.Inertia(m.payload_kg, np.array(m.payload_com_m), np.diag(m.payload_inertia_kgm2))
    platform = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "platform")
    model.appendBodyToJoint(platform, plate + load, pin.SE3.Identity())
    hinges, tips, balls, sliders, weights = [], [], [], [], []
    for i, (j, k) in enumerate(CYCLIC):
        axis = T[j] - T[k]
        axis /= np.linalg.norm(axis)  # the opposite edge's direction, platform frame
        frame = np.stack([axis, T[i], np.cross(axis, T[i])], axis=1)  # x the hinge axis, y outward
        hinge = model.addJoint(platform, pin.JointModelRX(), pin.SE3(frame, rho * T[i]), f"hinge{i}")
        # the arm along the joint's y axis: a thin rod, no inertia about its own axis
        l, ma = design.l, m.arm_kg
        model.appendBodyToJoint(hinge, pin.Inertia(ma, np.array([0, l / 2, 0]),
                                                   np.diag([ma * l**2 / 12, 0, ma * l**2 / 12])), pin.SE3.Identity())
        tips.append(model.addFrame(pin.Frame(f"tip{i}", hinge, pin.SE3(np.eye(3), np.array([0, l, 0])),
                                             pin.FrameType.OP_FRAME)))
        hinges.append((hinge, frame))
    for i in range(3):
        slider = model.addJoint(0, pin.JointModelPZ(), pin.SE3(np.eye(3), design.r * T[i]), f"slider{i}")
        model.appendBodyToJoint(slider, pin.Inertia(m.carriage_kg, np.zeros(3), np.zeros((3, 3))), pin.SE3.Identity())
        balls.append(model.addFrame(pin.Frame(f"ball{i}", slider, pin.SE3.Identity(), pin.FrameType.OP_FRAME)))
        sliders.append(slider)
    for i in range(3):
        weight = model.addJoint(0, pin.JointModelPZ(), pin.SE3(np.eye(3), 2 * design.r * T[i]), f"weight{i}")
        model.appendBodyToJoint(weight, pin.Inertia(m.counterweight_kg, np.zeros(3), np.zeros((3, 3))),
                                pin.SE3.Identity())
        weights.append(weight)
    return model, hinges, tips, balls, sliders, weights


def pinocchio_forces(pin, design, m, x, h, hd, hdd):
    """Slider forces by Pinocchio: the tree's RNEA at the closed-loop state, mapped onto the
    slider coordinates through the loop constraints (virtual work: F = G^T tau, v = G hdot)."""
    model, hinges, tips, balls, sliders, weights = pinocchio_rig(pin, design, m)
    data = model.createData()
    c = x.reshape(3, 3)
    rot = rotation(x)
    q = pin.neutral(model)
    q[:7] = np.concatenate([c.mean(axis=0), pin.Quaternion(rot).coeffs()])
    for i, (hinge, frame) in enumerate(hinges):
        arm = rot.T @ (design.r * T[i] + h[i] * Z - c[i])  # corner to slider, platform frame
        local = frame.T @ arm
        assert abs(local[0]) < 1e-9 * design.l  # the arm is square to the hinge axis (Eq. 3)
        q[model.joints[hinge].idx_q] = math.atan2(local[2], local[1])
    for i in range(3):
        q[model.joints[sliders[i]].idx_q] = h[i]
        q[model.joints[weights[i]].idx_q] = -h[i]
    ind = [model.joints[s].idx_v for s in sliders]
    dep = [k for k in range(model.nv) if k not in ind]

    def constraint_rows(v, a):
        """Constraint Jacobian (12, nv) and the drift J' v at (q, v, a = 0)."""
        pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        rows, drift = [], []
        world = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        for tip, ball in zip(tips, balls):
            gap = data.oMf[tip].translation - data.oMf[ball].translation
            assert np.max(np.abs(gap)) < 1e-9 * design.l  # the loop is closed at this state
            rows.append(pin.getFrameJacobian(model, data, tip, world)[:3]
                        - pin.getFrameJacobian(model, data, ball, world)[:3])
            drift.append(pin.getFrameClassicalAcceleration(model, data, tip, world).linear
                         - pin.getFrameClassicalAcceleration(model, data, ball, world).linear)
        for s, w in zip(sliders, weights):
            row = np.zeros((1, model.nv))
            row[0, model.joints[s].idx_v] = row[0, model.joints[w].idx_v] = 1.0
            rows.append(row)
            drift.append(np.zeros(1))
        return np.vstack(rows), np.concatenate(drift)

    jc, _ = constraint_rows(np.zeros(model.nv), None)
    g = np.zeros((model.nv, 3))
    g[ind] = np.eye(3)
    g[dep] = -np.linalg.solve(jc[:, dep], jc[:, ind])
    v = g @ hd
    jc, drift = constraint_rows(v, None)
    a = np.zeros(model.nv)
    a[ind] = hdd
    a[dep] = np.linalg.solve(jc[:, dep], -jc[:, ind] @ hdd - drift)
    tau = pin.rnea(model, data, q, v, a)
    return g.T @ tau


def test_forces_match_pinocchio():
    pin = pytest.importorskip("pinocchio", reason="Pinocchio (pip install pin) is not installed: "
                                                  "the cross-check against its rigid-body dynamics is skipped")
    for seed in (0, 1, 2):
        traj = Trajectory(20 + seed)
        for t in (0.3, 1.7):
            h, v, a = traj(t)
            x = solution(METRIC, h)
            ours = dy.slider_forces(DESIGN, R_M, MASSES, h[None], v[None], a[None], x[None] / R_M)[0]
            theirs = pinocchio_forces(pin, METRIC, MASSES, x, h, v, a)
            static = dy.static_forces(DESIGN, R_M, MASSES, h[None], x[None] / R_M)[0]
            assert np.max(np.abs(ours - theirs)) <= 1e-6 * np.max(np.abs(ours)), (ours, theirs)
            # the dynamic part alone agrees as closely
            dyn = ours - static
            assert np.max(np.abs(ours - theirs)) <= 1e-6 * np.max(np.abs(dyn)), (dyn, theirs - static)


def test_bad_input_is_refused():
    from psr.forward import NoSolution

    h = np.full((2, 3), 1.0)
    with pytest.raises(dy.DynamicsError, match="velocity_mps has 1 rows"):
        dy.slider_forces(DESIGN, R_M, MASSES, h, np.zeros((1, 3)), np.zeros((2, 3)))
    with pytest.raises(dy.DynamicsError, match="not finite"):
        dy.static_forces(DESIGN, R_M, MASSES, [[1.0, np.nan, 1.0]])
    with pytest.raises(dy.DynamicsError, match="r_m"):
        dy.static_forces(DESIGN, 0.0, MASSES, h)
    with pytest.raises(dy.DynamicsError, match="Masses"):
        dy.static_forces(DESIGN, R_M, {"payload_kg": 1}, h)
    with pytest.raises(NoSolution):  # out of reach: no silent nearest pose
        dy.static_forces(DESIGN, R_M, MASSES, [[1.0, 1.0, 1.0], [1.0, 0.0, 2.0]])


def test_the_compiled_forces_and_inverse_system_are_the_models_without_repeats():
    """The compiled belt forces and the series inverse's system are generated without
    repeated subexpressions (CasADi's cse): at random points each evaluates to the model's
    own Function bit for bit (CasADi's virtual machine, both ways); the forces with a fifth
    fewer operations."""
    import casadi as ca

    from psr import compiled, model

    generated = compiled.generated_functions()  # the Newton system, the inverse system, ..., the forces
    forces, inverse = generated[-1], generated[1]
    assert forces.name() == "inverse_dynamics" and inverse.name() == "psr_inverse_system"
    assert forces.n_instructions() < 0.85 * model.inverse_dynamics().n_instructions()
    rng = np.random.default_rng(3)
    for plain, lean, transposed in ((model.inverse_dynamics(), forces, False),
                                    (model.inverse_equations(), inverse, True)):
        for _ in range(20):
            args = [ca.DM(rng.normal(0.5, 0.3, plain.sparsity_in(k).shape)) for k in range(plain.n_in())]
            want, got = plain.call(args), lean.call(args)
            if transposed:  # the system is [g, J^T], as psr_inverse_series's LU reads it
                got = [got[0], got[1].T]
            for a, b in zip(want, got):
                np.testing.assert_array_equal(np.array(ca.densify(a)), np.array(ca.densify(b)))
