"""The CasADi model against an independent numpy restatement of docs/model.md (tests/reference.py)."""

import numpy as np
import pytest

import reference
from psr import Design, model, solve_points


def random_pose(rng, design):
    """A solved pose near home, from random heights."""
    h = 2.5 + rng.uniform(-0.4, 0.4, 3)
    sol = solve_points(design, h[None], design.home_corners(h.mean())[None])
    assert sol.converged[0]
    return sol.corners[0], h


@pytest.mark.parametrize("l, d", [(1.0, 1.0), (0.825, 1.325), (1.2, 0.6)])
def test_residual_matches_reference(l, d):
    rng = np.random.default_rng(1)
    design = Design(l, d)
    for _ in range(5):
        c = rng.normal(size=(3, 3))
        h = rng.uniform(0, 5, 3)
        ours = np.asarray(model.constraints()(c.ravel(), h, design.params)).ravel()
        np.testing.assert_allclose(ours, reference.residual(c, h, 1.0, l, d), rtol=1e-12, atol=1e-12)


def test_jacobian_matches_finite_differences():
    rng = np.random.default_rng(2)
    design = Design(1.1, 0.9)
    f = model.constraints()
    for _ in range(5):
        x = rng.normal(size=9)
        h = rng.uniform(0, 5, 3)
        _, jac = model.constraints_jacobian()(x, h, design.params)
        jac = np.asarray(jac)
        eps = 1e-6  # central differences of a quadratic: exact up to rounding, ~1e-10
        fd = np.empty((9, 9))
        for k in range(9):
            e = np.zeros(9)
            e[k] = eps
            fd[:, k] = (np.asarray(f(x + e, h, design.params)).ravel()
                        - np.asarray(f(x - e, h, design.params)).ravel()) / (2 * eps)
        np.testing.assert_allclose(jac, fd, atol=1e-8)


@pytest.mark.parametrize("l, d, gamma", [(1.0, 1.0, 30.0), (0.975, 1.15, 25.0), (1.3, 0.7, 40.0)])
def test_pose_matches_reference(l, d, gamma):
    rng = np.random.default_rng(3)
    design = Design(l, d, gamma_deg=gamma)
    for _ in range(5):
        c, h = random_pose(rng, design)
        out = dict(zip(model.POSE_OUTPUTS, model.pose()(c.ravel(), h, design.params)))
        angles, center, beta = reference.pose(c, h, 1.0, l, gamma)
        np.testing.assert_allclose([float(out[k]) for k in ("roll_deg", "pitch_deg", "yaw_deg")], angles,
                                   atol=1e-9)
        np.testing.assert_allclose(np.asarray(out["center"]).ravel(), center, atol=1e-12)
        np.testing.assert_allclose(np.asarray(out["ball_joint_deg"]).ravel(), beta, atol=1e-9)
        bj = np.asarray(model.ball_joint()(c.ravel(), h, design.params)).ravel()
        np.testing.assert_allclose(bj, beta, atol=1e-9)


def test_home_pose_is_a_solution_with_zero_angles():
    design = Design(1.0, 1.0)
    c = design.home_corners(2.5)
    h = np.full(3, 2.5)
    assert np.max(np.abs(np.asarray(model.constraints()(c.ravel(), h, design.params)))) < 1e-14
    out = dict(zip(model.POSE_OUTPUTS, model.pose()(c.ravel(), h, design.params)))
    for k in ("roll_deg", "pitch_deg", "yaw_deg"):
        assert abs(float(out[k])) < 1e-12
    center = np.asarray(out["center"]).ravel()
    assert np.hypot(center[0], center[1]) < 1e-14
    assert center[2] < 2.5  # the platform hangs below the sliders
