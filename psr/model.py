"""The 3-PSR model, written once, symbolically, in CasADi.

Every numeric path of the project (forward solver, workspace, study, lookup table,
inverse query, replay) evaluates the Functions built here; no second copy of these
equations exists. Conventions: ``docs/model.md``.

Symbols
-------
corners : (9,)  c_1, c_2, c_3 stacked, in the unit of r
heights : (3,)  slider heights h_1, h_2, h_3, in the unit of r
params  : (5,)  r, l, d, gamma, ball-joint limit (radians)

The inverse dynamics (:func:`inverse_dynamics`, :func:`static_force`,
:func:`corner_kinematics`, :func:`corner_jacobian`; the method in :mod:`psr.dynamics`)
work in any one length unit (metres where :mod:`psr.dynamics` calls them) and take besides

velocity, acceleration : (3,)  slider speeds and accelerations
masses : (12,) ``psr.dynamics.Masses.vector``: payload_kg, payload_com_m (3),
         payload_inertia_kgm2 (3), platform_kg, arm_kg, carriage_kg, counterweight_kg,
         gravity_mps2
"""

from __future__ import annotations

import math
from functools import lru_cache

import casadi as ca

from .design import rail_directions

CYCLIC = ((1, 2), (2, 0), (0, 1))  # (j, k) for i = 0, 1, 2: the edge opposite corner i


def _symbols():
    corners = ca.SX.sym("corners", 9)
    heights = ca.SX.sym("heights", 3)
    params = ca.SX.sym("params", 5)
    return corners, heights, params


def _parts(corners, heights, params):
    """Corners c_i, sliders s_i, arms a_i = s_i - c_i, rail vectors t_i, as lists."""
    r = params[0]
    t = [ca.DM(row) for row in rail_directions()]
    c = [corners[3 * i : 3 * i + 3] for i in range(3)]
    s = [r * t[i] + ca.vertcat(0, 0, heights[i]) for i in range(3)]
    a = [s[i] - c[i] for i in range(3)]
    return c, s, a, t


def _residual(corners, heights, params):
    l, d = params[1], params[2]
    c, _, a, _ = _parts(corners, heights, params)
    arm = [ca.dot(a[i], a[i]) - l**2 for i in range(3)]  # Eq. 1
    edge = [ca.sumsqr(c[j] - c[k]) - d**2 for j, k in CYCLIC]  # Eq. 2
    hinge = [ca.dot(a[i], c[j] - c[k]) for i, (j, k) in enumerate(CYCLIC)]  # Eq. 3
    return ca.vertcat(*arm, *edge, *hinge)


def _ball_joint_cos(a, t, l, gamma):
    """cos of Eq. 11's angle, <a_i, b_i> / l, with the mounting axis b_i = sin(gamma) t_i +
    cos(gamma) z (docs/model.md, "Pose"). Smooth, unlike the angle at 0: what optimisers constrain."""
    return ca.vertcat(*[ca.dot(a[i], ca.sin(gamma) * t[i] + ca.cos(gamma) * ca.DM([0, 0, 1])) / l for i in range(3)])


def _ball_joint_deg(a, t, l, gamma):
    """Eq. 11, degrees."""
    return ca.acos(ca.fmin(1, ca.fmax(-1, _ball_joint_cos(a, t, l, gamma)))) * 180 / ca.pi


@lru_cache(maxsize=None)
def constraints() -> ca.Function:
    """``constraints(corners, heights, params) -> residual`` (9,): Eqs. 1-3, units r^2."""
    x, h, p = _symbols()
    return ca.Function("constraints", [x, h, p], [_residual(x, h, p)],
                       ["corners", "heights", "params"], ["residual"])


@lru_cache(maxsize=None)
def constraints_jacobian() -> ca.Function:
    """``constraints_jacobian(corners, heights, params) -> (residual, jacobian)``.

    The exact Jacobian d residual / d corners, (9, 9), by CasADi's algorithmic
    differentiation; what Newton's method in :mod:`psr.forward` steps with.
    """
    x, h, p = _symbols()
    g = _residual(x, h, p)
    # Dense, column-major: the compiled Newton step factorises it as it stands.
    return ca.Function("constraints_jacobian", [x, h, p], [g, ca.densify(ca.jacobian(g, x))],
                       ["corners", "heights", "params"], ["residual", "jacobian"])


def inverse_equations_of(x, h, target, prm):
    """The exact inverse's twelve equations in the corners ``x`` (9) and heights ``h`` (3):
    Eqs. 1-3, then roll, pitch (radians, for conditioning) and the centre's height at
    ``target`` (roll deg, pitch deg, centre height r). ``prm`` symbolic or numbers."""
    pose_ = dict(zip(POSE_OUTPUTS, pose()(x, h, prm)))
    deg = math.pi / 180
    return ca.vertcat(constraints()(x, h, prm), (pose_["roll_deg"] - target[0]) * deg,
                      (pose_["pitch_deg"] - target[1]) * deg, pose_["center"][2] - target[2])


@lru_cache(maxsize=None)
def inverse_equations() -> ca.Function:
    """``inverse_equations(unknowns, target, params) -> (residual, jacobian)``: the exact
    inverse's twelve equations (:func:`inverse_equations_of`) in the unknowns (corners,
    then heights: 12) and their Jacobian (12, 12, dense), for the compiled series Newton
    (psr.inverse)."""
    x, h, p = _symbols()
    target = ca.SX.sym("target", 3)
    g = inverse_equations_of(x, h, target, p)
    v = ca.vertcat(x, h)
    return ca.Function("inverse_equations", [v, target, p], [g, ca.densify(ca.jacobian(g, v))],
                       ["unknowns", "target", "params"], ["residual", "jacobian"])


POSE_OUTPUTS = (
    "center", "roll_deg", "pitch_deg", "yaw_deg", "hinge_deg", "ball_joint_deg",
    "arm_dot_rail", "arm_dot_normal", "arm_normal_cos", "ball_joint_cos",
)


def _pose_outputs(x, h, prm) -> dict:
    """The expressions of :func:`pose`'s outputs, by name."""
    l, gamma = prm[1], prm[3]
    c, _, a, t = _parts(x, h, prm)
    center = (c[0] + c[1] + c[2]) / 3
    n = ca.cross(c[0] - c[2], c[0] - c[1])
    z_axis = n / ca.norm_2(n)
    y_axis = (c[0] - center) / ca.norm_2(c[0] - center)
    roll = ca.asin(z_axis[0])
    pitch = -ca.asin(z_axis[1] / ca.cos(roll))
    yaw = -ca.asin(y_axis[0] / ca.cos(roll))
    deg = 180 / ca.pi
    hinge = ca.vertcat(*[
        ca.acos(ca.dot(c[i] - center, a[i]) / (ca.norm_2(c[i] - center) * l)) * deg for i in range(3)
    ])
    arm_dot_normal = ca.vertcat(*[ca.dot(a[i], z_axis) for i in range(3)])
    outputs = [
        center, roll * deg, pitch * deg, yaw * deg, hinge, _ball_joint_deg(a, t, l, gamma),
        ca.vertcat(*[ca.dot(a[i], t[i]) for i in range(3)]), arm_dot_normal, arm_dot_normal / l,
        _ball_joint_cos(a, t, l, gamma),
    ]
    return dict(zip(POSE_OUTPUTS, outputs))


@lru_cache(maxsize=None)
def pose() -> ca.Function:
    """``pose(corners, heights, params) -> center, roll_deg, ..., arm_normal_cos``.

    Outputs (docs/model.md, "Pose"):

    - ``center`` (3,): platform centre p; sway, surge, heave are its x, y, z (surge is
      along y, the fore-aft axis: docs/model.md, :func:`psr.workspace.surge_sway`).
    - ``roll_deg``, ``pitch_deg``, ``yaw_deg``: Eqs. 7-9, degrees.
    - ``hinge_deg`` (3,): Eq. 10.  ``ball_joint_deg`` (3,): Eq. 11 at the design's gamma.
    - ``arm_dot_rail`` (3,): <s_i - c_i, t_i>, Eq. 14 holds where >= 0.
    - ``arm_dot_normal`` (3,): <s_i - c_i, z'>, Eq. 15 holds where >= 0.
    - ``arm_normal_cos`` (3,): <s_i - c_i, z'> / l, Eq. 16 holds where >= its threshold.
    - ``ball_joint_cos`` (3,): cos of the ball-joint angle, <s_i - c_i, b_i> / l.
    """
    x, h, prm = _symbols()
    outputs = _pose_outputs(x, h, prm)
    return ca.Function("pose", [x, h, prm], [outputs[k] for k in POSE_OUTPUTS], ["corners", "heights", "params"],
                       list(POSE_OUTPUTS))


@lru_cache(maxsize=None)
def ball_joint() -> ca.Function:
    """``ball_joint(corners, heights, params) -> ball_joint_deg`` (3,): Eq. 11 alone.

    Cheaper than :func:`pose` where only the mounting angle changes (the study scores
    26 mounting angles on one set of solutions).
    """
    x, h, prm = _symbols()
    _, _, a, t = _parts(x, h, prm)
    return ca.Function("ball_joint", [x, h, prm], [_ball_joint_deg(a, t, prm[1], prm[3])],
                       ["corners", "heights", "params"], ["ball_joint_deg"])


def _ball_joint_range(x, h, prm):
    """The expressions of :func:`ball_joint_range`'s outputs (gamma_min, gamma_max)."""
    l, limit = prm[1], prm[4]
    _, _, a, t = _parts(x, h, prm)
    lo, hi = -ca.inf, ca.inf
    for i in range(3):
        u, w = ca.dot(a[i], t[i]) / l, a[i][2] / l
        rho = ca.sqrt(u**2 + w**2)
        phi = ca.atan2(u, w)
        phi = ca.if_else(phi < -3 * ca.pi / 4, phi + 2 * ca.pi, phi)  # centre the branch cut away from [0, 90]
        ratio = ca.cos(limit) / rho
        alpha = ca.acos(ca.fmin(1, ratio))
        lo = ca.if_else(ratio > 1, ca.inf, ca.fmax(lo, phi - alpha))
        hi = ca.if_else(ratio > 1, -ca.inf, ca.fmin(hi, phi + alpha))
    return lo, hi


@lru_cache(maxsize=None)
def ball_joint_range() -> ca.Function:
    """``ball_joint_range(corners, heights, params) -> gamma_min, gamma_max`` (radians).

    The mounting angles gamma for which every ball joint is within its limit L: Eq. 11
    solved for gamma. With u_i = <a_i, t_i>/l and w_i = a_i,z/l, cos(beta_i) =
    u_i sin(gamma) + w_i cos(gamma) = rho_i cos(gamma - phi_i) (rho_i = |(u_i, w_i)|,
    phi_i = atan2(u_i, w_i)), so beta_i <= L exactly where |gamma - phi_i| <= alpha_i =
    acos(cos(L) / rho_i). For L < 90 degrees, alpha_i <= L, so the intervals need no
    wrapping for gamma in [0, 90] degrees. Where no gamma works, gamma_min > gamma_max.
    One evaluation scores every mounting angle of the study.
    """
    x, h, prm = _symbols()
    lo, hi = _ball_joint_range(x, h, prm)
    return ca.Function("ball_joint_range", [x, h, prm], [lo, hi], ["corners", "heights", "params"],
                       ["gamma_min", "gamma_max"])


#: What a workspace sweep reads at every grid point (:func:`sweep_pose`).
SWEEP_OUTPUTS = ("roll_deg", "pitch_deg", "arm_dot_rail", "arm_dot_normal", "arm_normal_cos", "gamma_min", "gamma_max",
                 "arm_dot_z")


@lru_cache(maxsize=None)
def sweep_pose() -> ca.Function:
    """``sweep_pose(corners, heights, params) -> roll_deg, ..., gamma_min, gamma_max``.

    The outputs of :func:`pose` and :func:`ball_joint_range` that a workspace sweep
    reads (``SWEEP_OUTPUTS``), the same expressions, so the same values: the other
    five pose outputs are not computed. ``arm_dot_z`` (3,), <s_i - c_i, z>, with
    ``arm_dot_rail`` gives the ball-joint cosine at any mounting angle (Eq. 11:
    (<a_i, t_i> sin(gamma) + <a_i, z> cos(gamma)) / l), a margin smooth in the heights
    for the boundary area (:mod:`psr.workspace`).
    """
    return _sweep_function("sweep_pose", SWEEP_OUTPUTS)


def _sweep_function(name: str, outputs_: tuple[str, ...]) -> ca.Function:
    x, h, prm = _symbols()
    outputs = _pose_outputs(x, h, prm)
    outputs["gamma_min"], outputs["gamma_max"] = _ball_joint_range(x, h, prm)
    _, _, a, _ = _parts(x, h, prm)
    outputs["arm_dot_z"] = ca.vertcat(*[a[i][2] for i in range(3)])
    return ca.Function(name, [x, h, prm], [outputs[k] for k in outputs_], ["corners", "heights", "params"],
                       list(outputs_))


#: :func:`sweep_pose`'s outputs in two parts: what every workspace score reads, and the
#: ball joint's, which only the mounting angles' scores read.
LEAN_OUTPUTS, BALL_JOINT_OUTPUTS = SWEEP_OUTPUTS[:5], SWEEP_OUTPUTS[5:]


@lru_cache(maxsize=None)
def sweep_lean_pose() -> ca.Function:
    """``sweep_lean_pose(corners, heights, params) -> roll_deg, ..., arm_normal_cos``:
    :func:`sweep_pose` without the ball joint (``LEAN_OUTPUTS``), the same expressions:
    what Eqs. 14-16 and the workspace's image read: 102 of sweep_pose's 196 instructions
    and 4 of its 14 square roots and trigonometric calls, as compiled (each subexpression
    once). Table II's score reads no more."""
    return _sweep_function("sweep_lean_pose", LEAN_OUTPUTS)


@lru_cache(maxsize=None)
def sweep_ball_joint() -> ca.Function:
    """``sweep_ball_joint(corners, heights, params) -> gamma_min, gamma_max, arm_dot_z``:
    the rest of :func:`sweep_pose` (``BALL_JOINT_OUTPUTS``), the same expressions, so the
    same values: what the mounting angles' scores read."""
    return _sweep_function("sweep_ball_joint", BALL_JOINT_OUTPUTS)


#: The model Functions evaluated point by point over whole grids (compiled where possible).
POINTWISE = ("pose", "ball_joint", "ball_joint_range", "sweep_pose", "sweep_lean_pose", "sweep_ball_joint")


# -- inverse dynamics (psr.dynamics evaluates these; docs/forces.md) ---------------------

def _rotation(c):
    """Platform frame R = [x' y' z'] (columns, world components) from the corners
    (docs/model.md): z' the normal of (c1 - c3) x (c1 - c2), y' towards corner 1."""
    center = (c[0] + c[1] + c[2]) / 3
    n = ca.cross(c[0] - c[2], c[0] - c[1])
    z = n / ca.norm_2(n)
    y = (c[0] - center) / ca.norm_2(c[0] - center)
    return ca.horzcat(ca.cross(y, z), y, z), center


def _body_terms():
    """``body_terms(corners, corner_velocity, corner_acceleration, heights, velocity,
    acceleration, params, masses) -> q_corners (9), q_heights (3)``.

    The generalised force of inertia and gravity (sum over bodies of (m a - m g) . dp/dq +
    (I alpha + w x I w) . dtheta/dq) on the corners and on the heights, for independent
    corner velocities and accelerations.
    """
    x, xd, xdd = ca.SX.sym("corners", 9), ca.SX.sym("corner_velocity", 9), ca.SX.sym("corner_acceleration", 9)
    h, hd, hdd = ca.SX.sym("heights", 3), ca.SX.sym("velocity", 3), ca.SX.sym("acceleration", 3)
    prm, m = ca.SX.sym("params", 5), ca.SX.sym("masses", 12)
    d = prm[2]
    m_load, com, inertia_load = m[0], m[1:4], m[4:7]
    m_plate, m_arm, m_car, m_cw, g = m[7], m[8], m[9], m[10], m[11]
    up = ca.DM([0, 0, 1])
    state, rate = ca.vertcat(x, xd), ca.vertcat(xd, xdd)

    def d_dt(expr):  # time derivative of an expression of (x, xd)
        return ca.jtimes(expr, state, rate)

    c = [x[3 * i: 3 * i + 3] for i in range(3)]
    rot, center = _rotation(c)
    # Translation: plate at the centre, payload at its offset; both as (m a - m g).
    v_center = ca.jtimes(center, x, xd)
    f_center = m_plate * (d_dt(v_center) + g * up)
    p_load = center + rot @ com
    v_load = ca.jtimes(p_load, x, xd)
    f_load = m_load * (d_dt(v_load) + g * up)
    # Rotation, body frame: w = vee(R^T Rdot), alpha = dw/dt, M = I alpha + w x I w.
    skew = rot.T @ ca.jtimes(rot, x, xd)
    w = ca.vertcat(skew[2, 1], skew[0, 2], skew[1, 0])
    alpha = d_dt(w)
    inertia = ca.diag(ca.vertcat(m_plate * d**2 / 24, m_plate * d**2 / 24, m_plate * d**2 / 12) + inertia_load)
    moment = inertia @ alpha + ca.cross(w, inertia @ w)
    # Each term's velocity is linear in xd: its Jacobian transposed times its force.
    q_x = (ca.jtimes(v_center, xd, f_center, True) + ca.jtimes(v_load, xd, f_load, True)
           + ca.jtimes(w, xd, moment, True))
    # Arms: uniform thin rods, endpoint accelerations a_s (slider, vertical) and a_c (corner):
    # virtual work m [(a_s/3 + a_c/6 + g z/2) . ds + (a_s/6 + a_c/3 + g z/2) . dc].
    q_h = []
    arm_x = []
    for i in range(3):
        a_s = hdd[i] * up
        a_c = xdd[3 * i: 3 * i + 3]
        f_s = m_arm * (a_s / 3 + a_c / 6 + g * up / 2)
        f_c = m_arm * (a_s / 6 + a_c / 3 + g * up / 2)
        arm_x.append(f_c)
        # carriage (m (a + g)) and counterweight (height C - h: m (a - g)) on the same coordinate
        q_h.append(f_s[2] + m_car * (hdd[i] + g) + m_cw * (hdd[i] - g))
    q_x = q_x + ca.vertcat(*arm_x)
    return ca.Function("body_terms", [x, xd, xdd, h, hd, hdd, prm, m], [q_x, ca.vertcat(*q_h)],
                       ["corners", "corner_velocity", "corner_acceleration", "heights", "velocity",
                        "acceleration", "params", "masses"], ["q_corners", "q_heights"])


def _dynamics_symbols():
    x, h = ca.SX.sym("corners", 9), ca.SX.sym("heights", 3)
    hd, hdd = ca.SX.sym("velocity", 3), ca.SX.sym("acceleration", 3)
    return x, h, hd, hdd, ca.SX.sym("params", 5), ca.SX.sym("masses", 12)


def _jacobians(x, h, prm):
    """Phi_x, Phi_h and a sparse QR of Phi_x (shared by every solve with it)."""
    phi = constraints()(x, h, prm)
    phi_x, phi_h = ca.jacobian(phi, x), ca.jacobian(phi, h)
    qr = ca.qr_sparse(phi_x)
    return phi, phi_x, phi_h, qr


def _solve(qr, rhs, transposed: bool = False):
    return ca.qr_solve(rhs, *qr, transposed)


def _curvature():
    """``constraint_curvature(corners, heights, corner_velocity, velocity, params) -> gamma``:
    d2 Phi / dt2 at zero accelerations (Phi is quadratic, so this is exact and constant in q)."""
    x, h, prm = ca.SX.sym("corners", 9), ca.SX.sym("heights", 3), ca.SX.sym("params", 5)
    xd, hd = ca.SX.sym("corner_velocity", 9), ca.SX.sym("velocity", 3)
    q, qd = ca.vertcat(x, h), ca.vertcat(xd, hd)
    phi = constraints()(x, h, prm)
    gamma = ca.jtimes(ca.jtimes(phi, q, qd), q, qd)
    return ca.Function("constraint_curvature", [x, h, xd, hd, prm], [gamma],
                       ["corners", "heights", "corner_velocity", "velocity", "params"], ["gamma"])


@lru_cache(maxsize=None)
def corner_kinematics() -> ca.Function:
    """``corner_kinematics(corners, heights, velocity, acceleration, params) ->
    corner_velocity, corner_acceleration`` (9,), (9,): the exact corner rates for slider
    rates, from Phi_x xdot = -Phi_h hdot and Phi_x xddot = -Phi_h hddot - d2Phi/dt2."""
    x, h, hd, hdd, prm, _ = _dynamics_symbols()
    _, _, phi_h, qr = _jacobians(x, h, prm)
    xd = -_solve(qr, phi_h @ hd)
    gamma = _curvature()(x, h, xd, hd, prm)
    xdd = -_solve(qr, phi_h @ hdd + gamma)
    return ca.Function("corner_kinematics", [x, h, hd, hdd, prm], [xd, xdd],
                       ["corners", "heights", "velocity", "acceleration", "params"],
                       ["corner_velocity", "corner_acceleration"])


def _force(x, h, hd, hdd, prm, m):
    _, _, phi_h, qr = _jacobians(x, h, prm)
    xd = -_solve(qr, phi_h @ hd)
    gamma = _curvature()(x, h, xd, hd, prm)
    xdd = -_solve(qr, phi_h @ hdd + gamma)
    q_x, q_h = _body_terms()(x, xd, xdd, h, hd, hdd, prm, m)
    # F = Q_h + (dx/dh)^T Q_x = Q_h - Phi_h^T Phi_x^-T Q_x
    return q_h - phi_h.T @ _solve(qr, q_x, True)


@lru_cache(maxsize=None)
def inverse_dynamics() -> ca.Function:
    """``inverse_dynamics(corners, heights, velocity, acceleration, params, masses) -> force``
    (3,): the belt force on each slider, newtons, upward positive (inputs in SI units)."""
    x, h, hd, hdd, prm, m = _dynamics_symbols()
    return ca.Function("inverse_dynamics", [x, h, hd, hdd, prm, m], [_force(x, h, hd, hdd, prm, m)],
                       ["corners", "heights", "velocity", "acceleration", "params", "masses"], ["force"])


@lru_cache(maxsize=None)
def static_force() -> ca.Function:
    """``static_force(corners, heights, params, masses) -> force`` (3,): the belt forces at
    rest (gravity alone), newtons; :func:`inverse_dynamics` at zero rates, simplified."""
    x, h, _, _, prm, m = _dynamics_symbols()
    zero = ca.DM.zeros(3)
    return ca.Function("static_force", [x, h, prm, m], [_force(x, h, zero, zero, prm, m)],
                       ["corners", "heights", "params", "masses"], ["force"])


@lru_cache(maxsize=None)
def corner_jacobian() -> ca.Function:
    """``corner_jacobian(corners, heights, params) -> jacobian`` (9, 3): dx/dh = -Phi_x^-1 Phi_h,
    the input-output Jacobian from slider heights to corner coordinates (dimensionless)."""
    x, h, _, _, prm, _ = _dynamics_symbols()
    _, _, phi_h, qr = _jacobians(x, h, prm)
    return ca.Function("corner_jacobian", [x, h, prm], [ca.densify(-_solve(qr, ca.densify(phi_h)))],
                       ["corners", "heights", "params"], ["jacobian"])
