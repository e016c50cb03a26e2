"""Forward kinematics: slider heights -> platform corners -> pose.

Three entry points, all evaluating the CasADi model of :mod:`psr.model`:

- :func:`solve_points`: Newton from a given guess at each of N points.
- :func:`solve_grid`: continuation over a grid of slider 2 and 3 heights (slider 1
  fixed), outward from the home pose, so that every solution is on the physical
  branch (docs/model.md, "The physical branch").
- :func:`forward`: one set of heights, by continuation along the straight line from
  the home pose; returns a :class:`Pose`.

The loops run compiled (:mod:`psr.compiled`); without a C compiler they run in numpy,
slower but with the same acceptance rules.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import compiled, model
from .constraints import holds_one
from .design import Design

#: Newton converges when every residual is below this, in units of r (squared lengths / r^2).
TOLERANCE = 1e-10
MAX_ITERATIONS = 25
#: Between two solutions of neighbouring heights, a move of a corner by more than this
#: (unit of r), besides the rigid lift by the sliders' mean rise, is a hop to another branch.
BRANCH_JUMP_R = 0.25


class NoSolution(ValueError):
    """No solution on the physical branch for the requested slider heights."""


@dataclass(frozen=True)
class PointSolution:
    """Solutions of :func:`solve_points`, N points.

    Attributes
    ----------
    corners : ndarray (N, 3, 3)
        Corner i of point k is ``corners[k, i]``; NaN where not converged.
    converged : ndarray of bool (N,)
    iterations : ndarray of int (N,)
        Newton steps taken.
    det_sign : ndarray of int (N,)
        Sign of det(d residual / d corners) at the solution, 0 where singular or failed.
    """

    corners: np.ndarray
    converged: np.ndarray
    iterations: np.ndarray
    det_sign: np.ndarray


@dataclass(frozen=True)
class GridSolution:
    """Solutions of :func:`solve_grid` on the grid ``h2 x h3`` with slider 1 at ``h1``.

    Attributes
    ----------
    h1 : float
    h2, h3 : ndarray (n2,), (n3,)
    corners : ndarray (n2, n3, 3, 3)
        NaN where there is no solution on the physical branch.
    solved : ndarray of bool (n2, n3)
    iterations : ndarray of int (n2, n3)
    """

    h1: float
    h2: np.ndarray
    h3: np.ndarray
    corners: np.ndarray
    solved: np.ndarray
    iterations: np.ndarray

    @property
    def heights(self) -> np.ndarray:
        """Slider heights at every grid point, shape (n2, n3, 3)."""
        g2, g3 = np.meshgrid(self.h2, self.h3, indexing="ij")
        return np.stack([np.full_like(g2, self.h1), g2, g3], axis=-1)


@dataclass(frozen=True)
class Pose:
    """The platform at one set of slider heights (lengths in the unit of r, angles in degrees)."""

    heights: np.ndarray
    corners: np.ndarray
    center: np.ndarray
    roll_deg: float
    pitch_deg: float
    yaw_deg: float
    hinge_deg: np.ndarray
    ball_joint_deg: np.ndarray
    arm_dot_rail: np.ndarray
    arm_dot_normal: np.ndarray
    arm_normal_cos: np.ndarray
    ball_joint_cos: np.ndarray

    def holds(self, eq16_threshold: float = 0.45) -> dict[str, bool]:
        """Whether Eqs. 14, 15 and 16 (with its threshold) hold at this pose, each on its own."""
        pose = {"arm_dot_rail": self.arm_dot_rail, "arm_dot_normal": self.arm_dot_normal,
                "arm_normal_cos": self.arm_normal_cos}
        return {name: bool(holds_one(pose, name, threshold))
                for name, threshold in (("eq14", 0), ("eq15", 0), ("eq16", eq16_threshold))}


def _as_heights(heights, name: str = "heights") -> np.ndarray:
    h = np.asarray(heights, dtype=float)
    if h.ndim == 1 and h.shape[0] == 3:
        h = h[None, :]
    if h.ndim != 2 or h.shape[1] != 3:
        raise ValueError(f"{name} must have shape (N, 3) (one height per slider), got {np.shape(heights)}")
    if not np.all(np.isfinite(h)):
        bad = np.argwhere(~np.isfinite(h))[0]
        raise ValueError(f"{name}[{bad[0]}, {bad[1]}] is not finite ({h[tuple(bad)]})")
    return np.ascontiguousarray(h)


def _as_guesses(guesses, n: int) -> np.ndarray:
    x = np.asarray(guesses, dtype=float)
    if x.shape in ((n, 3, 3), (n, 9)):
        x = x.reshape(n, 9)
    else:
        raise ValueError(f"guesses must have shape ({n}, 3, 3) or ({n}, 9), got {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError("guesses contain NaN or infinite values")
    return np.array(x, dtype=float, order="C")


def _newton_numpy(params, heights, x, tol, maxit):
    """Batched Newton in numpy on the CasADi residual and Jacobian (the fallback and the baseline)."""
    f = model.constraints_jacobian()
    n = len(heights)
    x = x.copy()
    converged = np.zeros(n, bool)
    iterations = np.zeros(n, np.int32)
    det_sign = np.zeros(n, np.int8)
    active = np.arange(n)
    for k in range(maxit + 1):
        if active.size == 0:
            break
        g, jac = f(x[active].T, heights[active].T, params)
        g = np.asarray(g).T
        jac = np.asarray(jac).reshape(9, active.size, 9).transpose(1, 0, 2)
        worst = np.max(np.abs(g), axis=1)
        done = worst <= tol
        if k == 0 and done.any():
            det_sign[active[done]] = np.sign(np.linalg.det(jac[done])).astype(np.int8)
        converged[active[done]] = True
        step = ~done & np.isfinite(worst)
        if k == maxit:
            break
        act, g, jac = active[step], g[step], jac[step]
        sign = np.sign(np.linalg.det(jac))
        ok = sign != 0
        act, g, jac = act[ok], g[ok], jac[ok]
        det_sign[act] = sign[ok].astype(np.int8)
        x[act] -= np.linalg.solve(jac, g[..., None])[..., 0]
        iterations[act] = k + 1
        active = act
    det_sign[~converged] = 0
    return x, converged, iterations, det_sign


def _solve_points_raw(design: Design, heights: np.ndarray, x: np.ndarray, use_compiled: bool = True):
    tol = TOLERANCE * design.r**2
    lib = compiled.library() if use_compiled else None
    if lib is None:
        return _newton_numpy(design.params, heights, x, tol, MAX_ITERATIONS)
    n = len(heights)
    converged = np.zeros(n, np.int8)
    iterations = np.zeros(n, np.int32)
    det_sign = np.zeros(n, np.int8)
    lib.psr_solve_points(design.params, n, heights, x, tol, MAX_ITERATIONS, converged, iterations, det_sign)
    return x, converged.astype(bool), iterations, det_sign


def solve_points(design: Design, heights, guesses, *, use_compiled: bool = True) -> PointSolution:
    """Newton's method with the exact Jacobian at each of N points.

    Parameters
    ----------
    design : Design
    heights : array_like (N, 3)
        Slider heights, in the unit of r.
    guesses : array_like (N, 3, 3) or (N, 9)
        Initial corners for each point.
    use_compiled : bool
        False forces the numpy path (for comparison).

    Returns
    -------
    PointSolution
        A point is converged where every residual is below ``TOLERANCE * r**2``;
        the corners of the others are NaN. No branch check is made here: the
        solution is the one Newton reaches from the guess.
    """
    h = _as_heights(heights)
    x = _as_guesses(guesses, len(h))
    x, converged, iterations, det_sign = _solve_points_raw(design, h, x, use_compiled)
    x[~converged] = np.nan
    return PointSolution(x.reshape(-1, 3, 3), converged, iterations, det_sign)


def _grid_axis(values, name: str) -> np.ndarray:
    v = np.ascontiguousarray(np.asarray(values, dtype=float))
    if v.ndim != 1 or v.size == 0:
        raise ValueError(f"{name} must be a non-empty 1-D array of slider heights, got shape {v.shape}")
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{name} contains NaN or infinite heights")
    if v.size > 1 and not np.all(np.diff(v) > 0):
        raise ValueError(f"{name} must be strictly increasing")
    return v


def _max_step(design: Design, h2: np.ndarray, h3: np.ndarray) -> float:
    # Between neighbouring grid points the corners move by a few height steps at most
    # (about 3.6 at the study's grid, near the edge of the workspace); a Newton solution
    # much farther than that from its parent jumped to another branch.
    spacing = max(np.max(np.diff(h2), initial=0.0), np.max(np.diff(h3), initial=0.0))
    return max(BRANCH_JUMP_R * design.r, 10.0 * spacing)


def solve_grid(design: Design, h2, h3, h1: float = 2.5, *, use_compiled: bool = True) -> GridSolution:
    """Forward kinematics on the grid ``h2 x h3`` of slider 2 and 3 heights, slider 1 at ``h1``.

    Continuation: the grid point nearest the home pose (h2 = h3 = h1) is solved from the
    home pose, then breadth-first outward, each point from a solved neighbour (with a
    linear predictor along the line). A solution is kept only where Newton converges,
    the corners moved at most a few grid steps from the neighbour's, and the sign of
    det(Jacobian) is the home pose's (a change of sign means the path crossed a
    singularity). Points not reached this way have no solution on the physical branch.
    The compiled loop gives up on a Newton call whose residual has not halved in 4 steps
    (points off the branch; ``psr/_continuation.c``) rather than run MAX_ITERATIONS.

    Parameters
    ----------
    design : Design
    h2, h3 : array_like (n2,), (n3,)
        Strictly increasing heights of sliders 2 and 3, in the unit of r.
    h1 : float
        Height of slider 1.

    Raises
    ------
    NoHomePose
        If the design has no home pose.
    """
    h2 = _grid_axis(h2, "h2")
    h3 = _grid_axis(h3, "h3")
    if not math.isfinite(h1):
        raise ValueError(f"h1 must be a finite height, got {h1}")
    home = design.home_corners(h1).ravel()  # raises NoHomePose
    i0, j0 = int(np.argmin(np.abs(h2 - h1))), int(np.argmin(np.abs(h3 - h1)))
    tol = TOLERANCE * design.r**2
    max_step = _max_step(design, h2, h3)
    n2, n3 = h2.size, h3.size
    lib = compiled.library() if use_compiled else None
    if lib is not None:
        x = np.empty((n2 * n3, 9))  # every row written by the C loop (NaN where not solved)
        solved = np.zeros(n2 * n3, np.int8)
        iterations = np.zeros(n2 * n3, np.int32)
        count = lib.psr_solve_grid(design.params, float(h1), h2, n2, h3, n3, i0, j0, home, tol,
                                   MAX_ITERATIONS, max_step, x, solved, iterations)
        if count == -2:
            raise MemoryError("psr: out of memory in the grid continuation")
        solved = solved.view(bool).reshape(n2, n3)
        if count < 0:
            x[:] = np.nan
        x = x.reshape(n2, n3, 3, 3)  # NaN where not solved (set by the C loop)
    else:
        x, solved, iterations = _grid_numpy(design, float(h1), h2, h3, i0, j0, home, tol, max_step)
        x = x.reshape(n2, n3, 3, 3)
        x[~solved] = np.nan
    return GridSolution(float(h1), h2, h3, x, solved, iterations.reshape(n2, n3))


_DIRECTIONS = ((1, 0), (-1, 0), (0, 1), (0, -1))


def _grid_numpy(design, h1, h2, h3, i0, j0, home, tol, max_step):
    """The continuation of :func:`solve_grid` in batched numpy, layer by layer outward."""
    n2, n3 = h2.size, h3.size
    x = np.full((n2, n3, 9), np.nan)
    solved = np.zeros((n2, n3), bool)
    iterations = np.zeros((n2, n3), np.int32)
    params = design.params

    def attempt(pi, pj, parent_i, parent_j):
        """Solve points (pi, pj) from their parents; mark the accepted ones."""
        qi, qj = 2 * parent_i - pi, 2 * parent_j - pj
        inside = (qi >= 0) & (qi < n2) & (qj >= 0) & (qj < n3)
        predict = np.zeros(pi.size, bool)
        predict[inside] = solved[qi[inside], qj[inside]]
        xp = x[parent_i, parent_j]
        guess = xp.copy()
        guess[predict] = 2 * xp[predict] - x[qi[predict], qj[predict]]
        heights = np.stack([np.full(pi.size, h1), h2[pi], h3[pj]], axis=1)
        sol, conv, its, sign = _newton_numpy(params, heights, guess, tol, MAX_ITERATIONS)
        ok = conv & (sign == seed_sign) & (np.max(np.abs(sol - xp), axis=1) <= max_step)
        x[pi[ok], pj[ok]] = sol[ok]
        solved[pi[ok], pj[ok]] = True
        iterations[pi[ok], pj[ok]] = its[ok]
        return int(ok.sum())

    sol, conv, its, sign = _newton_numpy(params, np.array([[h1, h2[i0], h3[j0]]]), home[None], tol, MAX_ITERATIONS)
    if not conv[0] or sign[0] == 0:
        return x.reshape(-1, 9), solved, iterations
    seed_sign = sign[0]
    x[i0, j0], solved[i0, j0], iterations[i0, j0] = sol[0], True, its[0]
    ii, jj = np.meshgrid(np.arange(n2), np.arange(n3), indexing="ij")
    dist = np.abs(ii - i0) + np.abs(jj - j0)

    def parents(pi, pj):
        parent_i, parent_j = np.full(pi.size, -1), np.full(pi.size, -1)
        for di, dj in _DIRECTIONS:
            ci, cj = pi - di, pj - dj
            ok = (parent_i < 0) & (ci >= 0) & (ci < n2) & (cj >= 0) & (cj < n3)
            ok[ok] = solved[ci[ok], cj[ok]]
            parent_i[ok], parent_j[ok] = ci[ok], cj[ok]
        has = parent_i >= 0
        return pi[has], pj[has], parent_i[has], parent_j[has]

    for k in range(1, int(dist.max()) + 1):
        pi, pj = np.nonzero(dist == k)
        pi, pj, parent_i, parent_j = parents(pi, pj)
        if pi.size:
            attempt(pi, pj, parent_i, parent_j)
    # Points reachable only around an obstacle: sweep until nothing more is solved.
    while True:
        pi, pj = np.nonzero(~solved)
        pi, pj, parent_i, parent_j = parents(pi, pj)
        if pi.size == 0 or attempt(pi, pj, parent_i, parent_j) == 0:
            break
    return x.reshape(-1, 9), solved, iterations


def evaluate_pose(design: Design, corners, heights) -> dict[str, np.ndarray]:
    """The model's pose outputs at N solutions.

    Parameters
    ----------
    corners : array_like (N, 3, 3) or (N, 9)
    heights : array_like (N, 3)

    Returns
    -------
    dict
        ``model.POSE_OUTPUTS`` names to arrays: ``center`` (N, 3), angles in degrees
        ``roll_deg``, ``pitch_deg``, ``yaw_deg`` (N,), ``hinge_deg``, ``ball_joint_deg``,
        ``arm_dot_rail``, ``arm_dot_normal``, ``arm_normal_cos`` (N, 3).
    """
    h = np.asarray(heights, dtype=float).reshape(-1, 3)
    x = np.asarray(corners, dtype=float).reshape(-1, 9)
    if len(x) != len(h):
        raise ValueError(f"{len(x)} sets of corners for {len(h)} sets of heights")
    result = {}
    for name, arr in zip(model.POSE_OUTPUTS, compiled.evaluate("pose", x, h, design.params)):
        result[name] = arr[:, 0] if arr.shape[1] == 1 else arr
    return result


def _home(design: Design, mean: float) -> tuple[np.ndarray, int]:
    """The home pose with every slider at ``mean``, by Newton from the design's home
    corners: its corners (1, 9) and the sign of det(Jacobian) there (0 if not converged)."""
    h = np.full((1, 3), mean)
    x, _, _, sign = _solve_points_raw(design, h, design.home_corners(mean).reshape(1, 9).copy())
    return x, int(sign[0])


def home_sign(design: Design, heights) -> int:
    """Sign of det(Jacobian) on the physical branch: that of the home pose at the mean of
    ``heights`` (3,). A solution with the other sign is on another branch."""
    return _home(design, float(np.mean(heights)))[1]


def rigid_lift(corners, rise) -> np.ndarray:
    """Corners (..., 9) lifted by ``rise``: heave moves the platform rigidly, so the corners
    at heights raised by a common ``rise`` start from these."""
    return corners + np.tile([0.0, 0.0, rise], 3)


def follow(design: Design, heights_r: np.ndarray, start_corners=None, sign=None) -> tuple[np.ndarray, np.ndarray]:
    """Corners along a series of slider heights (N, 3), each solved from the previous one,
    the first by continuation from the home pose (or ``start_corners``); and whether each
    stayed on the physical branch (N,). Where one did not, its corners are the fresh
    continuation's, or the previous ones where there is none. ``sign``: the sign of
    det(Jacobian) on the branch, if known (a series followed in parts keeps its first
    part's); by default the home pose's at the first heights."""
    n = len(heights_r)
    x = np.empty((n, 9))
    ok = np.ones(n, bool)
    try:
        x[0] = forward(design, heights_r[0]).corners.ravel() if start_corners is None else start_corners
    except ValueError:
        x[:] = np.nan
        ok[:] = False
        return x, ok
    sign = home_sign(design, heights_r[0]) if sign is None else sign
    lib = compiled.library()
    if lib is not None:
        # One compiled call runs the ticks until one is not kept (the same Newton, guess
        # and acceptance as the loop below, without a Python call per tick): a
        # million-tick file in seconds instead of minutes.
        h = np.ascontiguousarray(heights_r, dtype=float)
        k = 1
        while k < n:
            k = lib.psr_follow(design.params, k, n, h, x, TOLERANCE * design.r**2, MAX_ITERATIONS, sign,
                               BRANCH_JUMP_R)
            if k < n:
                ok[k] = False
                try:
                    x[k] = forward(design, heights_r[k]).corners.ravel()
                except ValueError:
                    x[k] = x[k - 1]
                k += 1
        return x, ok
    for k in range(1, n):
        guess = rigid_lift(x[k - 1], heights_r[k].mean() - heights_r[k - 1].mean())
        sol = solve_points(design, heights_r[k][None], guess[None])
        good = (sol.converged[0] and sol.det_sign[0] == sign
                and np.max(np.abs(sol.corners[0].ravel() - guess)) < BRANCH_JUMP_R)
        if good:
            x[k] = sol.corners[0].ravel()
        else:
            ok[k] = False
            try:
                x[k] = forward(design, heights_r[k]).corners.ravel()
            except ValueError:
                x[k] = x[k - 1]
    return x, ok


def forward(design: Design, heights, *, step: float = 0.05) -> Pose:
    """The pose at one set of slider heights, on the physical branch.

    Continues along the straight line of heights from the home pose (all sliders at
    the mean of ``heights``) to ``heights``, in steps of at most ``step * r`` (halved
    where a step fails), with the acceptance rules of :func:`solve_grid`.

    Raises
    ------
    NoHomePose
        If the design has no home pose.
    NoSolution
        If the line leaves the physical branch before it reaches ``heights``.
    """
    target = _as_heights(heights)[0]
    if len(np.asarray(heights).reshape(-1)) != 3:
        raise ValueError(f"forward takes one set of 3 heights, got shape {np.shape(heights)}")
    mean = float(target.mean())
    start = np.full(3, mean)
    x, sign0 = _home(design, mean)
    max_step = max(BRANCH_JUMP_R * design.r, 10.0 * step * design.r)
    span = float(np.max(np.abs(target - start)))
    s, ds = 0.0, min(1.0, step * design.r / span) if span > 0 else 1.0
    while s < 1.0:
        ds = min(ds, 1.0 - s)
        h = (start + (s + ds) * (target - start))[None]
        sol, conv, _, sign = _solve_points_raw(design, h, x.copy())
        if conv[0] and sign[0] == sign0 and np.max(np.abs(sol - x)) <= max_step:
            x, s = sol, s + ds
            ds *= 1.5
        else:
            ds /= 2
            if ds * span < 1e-6 * design.r:
                h_fail = start + s * (target - start)
                raise NoSolution(
                    f"no solution on the physical branch at heights {np.round(target, 6).tolist()}: "
                    f"the branch from the home pose ends near heights {np.round(h_fail, 4).tolist()}"
                )
    values = evaluate_pose(design, x, target[None])
    return Pose(heights=target, corners=x.reshape(3, 3),
                **{k: (float(v[0]) if v.ndim == 1 else v[0]) for k, v in values.items()})
