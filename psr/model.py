"""The 3-PSR model, written once, symbolically, in CasADi.

Every numeric path of the project (forward solver, workspace, study, lookup table,
inverse query, replay) evaluates the Functions built here; no second copy of these
equations exists. Conventions: ``docs/model.md``.

Symbols
-------
corners : (9,)  c_1, c_2, c_3 stacked, in the unit of r
heights : (3,)  slider heights h_1, h_2, h_3, in the unit of r
params  : (5,)  r, l, d, gamma, ball-joint limit (radians)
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
    x, h, prm = _symbols()
    outputs = _pose_outputs(x, h, prm)
    outputs["gamma_min"], outputs["gamma_max"] = _ball_joint_range(x, h, prm)
    _, _, a, _ = _parts(x, h, prm)
    outputs["arm_dot_z"] = ca.vertcat(*[a[i][2] for i in range(3)])
    return ca.Function("sweep_pose", [x, h, prm], [outputs[k] for k in SWEEP_OUTPUTS],
                       ["corners", "heights", "params"], list(SWEEP_OUTPUTS))


#: The model Functions evaluated point by point over whole grids (compiled where possible).
POINTWISE = ("pose", "ball_joint", "ball_joint_range", "sweep_pose")
