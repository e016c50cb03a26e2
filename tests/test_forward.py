"""Forward kinematics: reference poses of the model (docs/model.md), invariants, branch tracking, bad input."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import reference
from psr import Design, NoHomePose, NoSolution, compiled, forward, model, solve_grid, solve_points
from psr.forward import TOLERANCE


# The reference poses are given to one decimal ("about"): half a unit of the last digit.
@pytest.mark.parametrize("heights, roll, pitch", [
    ((2.0, 2.5, 2.5), 0.0, -16.9),   # slider 1 lowered by 0.5 r
    ((2.5, 2.0, 2.5), 14.6, 8.6),    # slider 2 lowered by 0.5 r
])
def test_reference_poses(heights, roll, pitch):
    pose = forward(Design(1.0, 1.0), heights)
    assert pose.roll_deg == pytest.approx(roll, abs=0.05)
    assert pose.pitch_deg == pytest.approx(pitch, abs=0.05)


def test_home_pose():
    pose = forward(Design(0.9, 1.2), (1.0, 1.0, 1.0))
    assert max(abs(pose.roll_deg), abs(pose.pitch_deg), abs(pose.yaw_deg)) < 1e-9
    assert np.hypot(*pose.center[:2]) < 1e-12


def residual_of(design, corners, heights):
    return np.asarray(model.constraints()(corners.reshape(-1, 9).T, heights.reshape(-1, 3).T, design.params))


heights_near_home = st.tuples(*[st.floats(-0.6, 0.6) for _ in range(3)])


@settings(max_examples=40, deadline=None)
@given(offsets=heights_near_home, l=st.sampled_from([0.8, 1.0, 1.3]), d=st.sampled_from([0.6, 1.0, 1.4]))
def test_mirror_symmetry(offsets, l, d):
    """Swapping sliders 2 and 3 mirrors the platform in the y-z plane: roll and yaw change sign."""
    design = Design(l, d)
    h = 2.5 + np.array(offsets)
    try:
        a = forward(design, h)
    except NoSolution:
        with pytest.raises(NoSolution):
            forward(design, h[[0, 2, 1]])
        return
    b = forward(design, h[[0, 2, 1]])
    assert b.roll_deg == pytest.approx(-a.roll_deg, abs=1e-7)
    assert b.yaw_deg == pytest.approx(-a.yaw_deg, abs=1e-7)
    assert b.pitch_deg == pytest.approx(a.pitch_deg, abs=1e-7)
    assert np.max(np.abs(residual_of(design, a.corners, h))) <= TOLERANCE


@settings(max_examples=25, deadline=None)
@given(offsets=heights_near_home, factor=st.floats(0.1, 10.0))
def test_scale_invariance(offsets, factor):
    design = Design(0.975, 1.15)
    h = 2.5 + np.array(offsets)
    try:
        a = forward(design, h)
    except NoSolution:
        return
    b = forward(design.scaled(factor), h * factor)
    for k in ("roll_deg", "pitch_deg", "yaw_deg"):
        assert getattr(b, k) == pytest.approx(getattr(a, k), abs=1e-7)
    np.testing.assert_allclose(b.center, a.center * factor, atol=1e-8 * factor)


def test_pose_against_independent_computation():
    design = Design(1.1, 0.9, gamma_deg=35)
    h = np.array([2.3, 2.9, 2.6])
    pose = forward(design, h)
    assert np.max(np.abs(reference.residual(pose.corners, h, 1.0, 1.1, 0.9))) < 1e-9
    angles, center, beta = reference.pose(pose.corners, h, 1.0, 1.1, 35)
    np.testing.assert_allclose([pose.roll_deg, pose.pitch_deg, pose.yaw_deg], angles, atol=1e-9)
    np.testing.assert_allclose(pose.ball_joint_deg, beta, atol=1e-9)


GRID_DESIGNS = [(1.0, 1.0), (1.0, 0.6), (0.7, 0.6), (0.825, 1.325), (1.5, 0.5), (0.5, 1.5)]


@pytest.mark.parametrize("l, d", GRID_DESIGNS)
def test_grid_residual_and_continuity(l, d):
    design = Design(l, d)
    h = np.linspace(0, 5, 120)
    grid = solve_grid(design, h, h)
    assert grid.solved.sum() > 100
    res = residual_of(design, grid.corners[grid.solved], grid.heights[grid.solved])
    assert np.max(np.abs(res)) <= TOLERANCE
    assert np.all(np.isnan(grid.corners[~grid.solved]))
    # Branch continuity: neighbouring solutions differ by a few grid steps at most
    # (the largest seen is about 3.6 steps, at the edge of the workspace); a branch hop
    # moves a corner by a sizeable part of r.
    step = h[1] - h[0]
    for axis in (0, 1):
        jump = np.nanmax(np.abs(np.diff(grid.corners, axis=axis)))
        assert jump < 6 * step


@pytest.mark.parametrize("l, d", [(1.0, 1.0), (1.0, 0.6), (0.5, 1.5)])
def test_grid_branch_does_not_depend_on_resolution(l, d):
    """A coarse grid and a fine grid through the same points find the same solutions there."""
    design = Design(l, d)
    fine_h = np.linspace(0, 5, 161)
    fine = solve_grid(design, fine_h, fine_h)
    coarse = solve_grid(design, fine_h[::2], fine_h[::2])
    both = coarse.solved & fine.solved[::2, ::2]
    # Where the two disagree on solvability it is at the rim, within a coarse step of the edge.
    assert (coarse.solved ^ fine.solved[::2, ::2]).sum() <= 0.03 * both.sum()
    np.testing.assert_allclose(coarse.corners[both], fine.corners[::2, ::2][both], atol=1e-8)


@pytest.mark.skipif(compiled.library() is None, reason="no C compiler (or PSR_NO_COMPILE): both paths are numpy")
@pytest.mark.parametrize("l, d", [(1.0, 1.0), (1.0, 0.6)])
def test_compiled_and_numpy_paths_agree(l, d):
    design = Design(l, d)
    h = np.linspace(0, 5, 60)
    a = solve_grid(design, h, h)
    b = solve_grid(design, h, h, use_compiled=False)
    np.testing.assert_array_equal(a.solved, b.solved)
    np.testing.assert_allclose(a.corners[a.solved], b.corners[b.solved], atol=1e-8)


def test_grid_matches_single_point_forward():
    design = Design(1.0, 0.6)
    h = np.linspace(0, 5, 80)
    grid = solve_grid(design, h, h)
    rng = np.random.default_rng(5)
    idx = np.argwhere(grid.solved)
    for i, j in idx[rng.choice(len(idx), 10, replace=False)]:
        pose = forward(design, grid.heights[i, j])
        np.testing.assert_allclose(pose.corners, grid.corners[i, j], atol=1e-8)


def test_solve_points_reports_non_convergence():
    design = Design(1.0, 1.0)
    h = np.array([[2.5, 2.5, 2.5], [2.5, 0.0, 5.0]])  # the second is beyond any arm's reach
    sol = solve_points(design, h, np.repeat(design.home_corners(2.5)[None], 2, axis=0))
    assert sol.converged.tolist() == [True, False]
    assert np.all(np.isnan(sol.corners[1]))
    assert sol.iterations[0] == 0


def test_no_home_pose_grid():
    with pytest.raises(NoHomePose):
        solve_grid(Design(0.3, 1.0), [1.0, 2.0], [1.0, 2.0])


@pytest.mark.parametrize("heights, guesses, match", [
    (np.zeros((2, 2)), np.zeros((2, 9)), "shape"),
    (np.array([[1.0, np.nan, 2.0]]), np.zeros((1, 9)), "not finite"),
    (np.zeros((2, 3)), np.zeros((3, 9)), "guesses"),
])
def test_bad_input(heights, guesses, match):
    with pytest.raises(ValueError, match=match):
        solve_points(Design(1.0, 1.0), heights, guesses)


def test_bad_grid_input():
    with pytest.raises(ValueError, match="h2"):
        solve_grid(Design(1.0, 1.0), [], [1.0])
    with pytest.raises(ValueError, match="increasing"):
        solve_grid(Design(1.0, 1.0), [1.0, 0.5], [1.0])
    with pytest.raises(ValueError, match="not finite"):
        forward(Design(1.0, 1.0), [1.0, np.nan, 2.0])


def test_without_a_compiler_numpy_takes_over(monkeypatch):
    """No C compiler: one warning, then the numpy path, with the same answers."""
    from psr import compiled

    design = Design(1.0, 1.0)
    h = np.linspace(0, 5, 40)
    fast = solve_grid(design, h, h)
    monkeypatch.setattr(compiled, "compiler", lambda: None)
    compiled.library.cache_clear()
    try:
        with pytest.warns(RuntimeWarning, match="no C compiler"):
            fallback = solve_grid(design, h, h)
        pose = forward(design, (2.5, 2.0, 2.5))
    finally:
        compiled.library.cache_clear()
    np.testing.assert_array_equal(fallback.solved, fast.solved)
    np.testing.assert_allclose(fallback.corners[fallback.solved], fast.corners[fast.solved], atol=1e-8)
    assert pose.roll_deg == pytest.approx(14.6, abs=0.05)


def test_newton_step_uses_the_arm_rows_sparsity():
    """The compiled Newton step eliminates the arm rows first where CasADi's Jacobian has
    that sparsity (it has); the compiled and numpy paths agree above either way."""
    from psr import compiled

    assert compiled.arm_blocks()
    assert "#define PSR_ARM_BLOCKS 1" in compiled.source()


def test_grid_continuation_gives_up_early_off_the_branch():
    """Newton calls off the branch stop after a few steps instead of MAX_ITERATIONS."""
    from psr import compiled

    lib = compiled.library()
    if lib is None:
        pytest.skip("no compiler")
    design, h = Design(1.0, 1.0), np.linspace(0, 5, 60)
    counts = np.zeros(6, np.int64)
    lib.psr_stats(counts)
    grid = solve_grid(design, h, h)
    lib.psr_stats(counts)
    calls, failed, failed_steps = counts[0], counts[1], counts[5]
    assert calls >= grid.solved.sum() and failed > 0
    assert failed_steps < 10 * failed  # was MAX_ITERATIONS (25) steps each


def _with_cse(f):
    import casadi as ca

    xs = [ca.SX.sym(f.name_in(k), f.sparsity_in(k)) for k in range(f.n_in())]
    return ca.Function(f.name(), xs, f.call(xs), {"cse": True})


def test_compiled_study_functions_compute_each_subexpression_once():
    """The sweep's compiled Functions (the Newton system, the pose outputs) are generated
    from their common-subexpression-eliminated form: the sweep pose computed cos(limit)
    three times at every grid point (229 instructions, 196 without the repeats)."""
    generated = {f.name(): f for f in compiled.generated_functions()}
    for name in ("psr_newton_system", *model.POINTWISE):
        f = generated[name]
        assert f.n_instructions() == _with_cse(f).n_instructions(), name


def test_compiled_pose_and_newton_system_bit_for_bit_casadis():
    """Eliminating repeated subexpressions reorders nothing: at points about the home
    pose the compiled sweep pose equals CasADi's evaluation of the model's own Function
    bit for bit, and the compiled Newton solves what the numpy one on CasADi's residual
    and Jacobian solves (to 1e-12 r: their eliminations differ)."""
    rng = np.random.default_rng(25)
    design = Design(l=0.9, d=1.25)
    n = 400
    h = 2.5 + rng.uniform(-1.0, 1.0, (n, 3))
    x = np.tile(design.home_corners(2.5).ravel(), (n, 1)) + rng.normal(0, 0.05, (n, 9))
    x[:, 2::3] += (h.mean(axis=1) - 2.5)[:, None]
    fast = compiled.evaluate("sweep_pose", x, h, design.params)
    slow = compiled.evaluate("sweep_pose", x, h, design.params, use_compiled=False)
    for a, b in zip(fast, slow):
        np.testing.assert_array_equal(a, b)
    sol = solve_points(design, h, x)
    ref = solve_points(design, h, x, use_compiled=False)
    np.testing.assert_array_equal(sol.converged, ref.converged)
    np.testing.assert_allclose(sol.corners[sol.converged], ref.corners[ref.converged], rtol=0, atol=1e-12)
