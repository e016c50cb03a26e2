"""Inverse queries: desired roll, pitch and heave -> slider heights, exactly (IPOPT) or by
the paper's interpolation of the lookup table.

The exact query solves, in CasADi, for the nine corner coordinates and three slider
heights: the nine constraint equations of :mod:`psr.model` plus roll, pitch and the
centre's height equal to their targets (twelve equations in twelve unknowns), with the
physical constraints (Eq. 14, Eq. 16, the ball-joint limit, the rail travel) as
inequalities, by IPOPT through ``nlpsol``, warm-started from the interpolated table entry
(for a series, from the previous sample). Every answer is checked by the forward solver
on the physical branch. A pose out of reach raises :class:`OutOfReach` naming the
constraint that stops it; there is never a silent nearest point.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from . import lookup as lookup_mod
from . import model
from .constraints import holds
from .signals import note_interrupt
from .forward import BRANCH_JUMP_R, NoSolution, evaluate_pose, forward, home_sign, rigid_lift, solve_points
from .rig import Rig

#: Forward check: the forward solution at the answer's heights must give these.
ANGLE_TOLERANCE_DEG = 1e-6
HEAVE_TOLERANCE_R = 1e-9
#: The interpolation is refused where its own pose misses the target by more than this
#: (plus two table spacings) or by more than INTERP_TOLERANCE_M in heave: Eq. 17 on a
#: table of this rig is far closer (docs/inverse.md).
INTERP_TOLERANCE_DEG = 0.25
INTERP_TOLERANCE_M = 0.01


class OutOfReach(ValueError):
    """A desired pose the rig cannot reach; the message names the pose and what stops it."""

    def __init__(self, message: str, sample: int | None = None):
        super().__init__(message)
        self.sample = sample


@dataclass(frozen=True)
class InverseResult:
    """Slider heights for one pose. Lengths in units of r unless named ``_m``."""

    heights_r: np.ndarray
    corners_r: np.ndarray
    roll_deg: float
    pitch_deg: float
    yaw_deg: float
    center_r: np.ndarray
    method: str
    r_m: float

    @property
    def heights_m(self) -> np.ndarray:
        return self.heights_r * self.r_m

    @property
    def center_m(self) -> np.ndarray:
        return self.center_r * self.r_m

    def as_json(self) -> dict:
        return {"heights_m": self.heights_m.tolist(), "heights_r": self.heights_r.tolist(),
                "roll_deg": self.roll_deg, "pitch_deg": self.pitch_deg, "yaw_deg": self.yaw_deg,
                "center_m": self.center_m.tolist(), "method": self.method}


def _pose_name(roll_deg, pitch_deg, heave_m) -> str:
    return f"roll {roll_deg:.4g} deg, pitch {pitch_deg:.4g} deg, heave {heave_m:.4g} m"


class PoseProblem:
    """The NLP of one rig: the twelve equations (nine constraint equations, roll, pitch and
    the centre's height at their targets) in the corners and heights, with the physical
    constraints and the rail travel as bounds; solved by IPOPT (:meth:`solve`), by Newton
    on the equations alone (:meth:`newton`), and what stops a pose (:meth:`why`)."""

    def __init__(self, rig: Rig):
        self.rig = rig
        d, c = rig.design, rig.constraints
        x = ca.SX.sym("corners", 9)
        h = ca.SX.sym("heights", 3)
        target = ca.SX.sym("target", 3)  # roll (deg), pitch (deg), centre height (r)
        prm = ca.DM(d.params)
        pose = dict(zip(model.POSE_OUTPUTS, model.pose()(x, h, prm)))
        equations = model.inverse_equations_of(x, h, target, prm)
        inequalities, lower = [], []
        if c.eq14:
            inequalities.append(pose["arm_dot_rail"])
            lower += [0.0] * 3
        if c.eq16 is not None:
            inequalities.append(pose["arm_normal_cos"])
            lower += [c.eq16] * 3
        if c.ball_joint:
            inequalities.append(pose["ball_joint_cos"])  # cos(beta) >= cos(limit), smooth
            lower += [math.cos(math.radians(d.ball_joint_limit_deg))] * 3
        g = ca.vertcat(equations, *inequalities)
        self._lbg = np.concatenate([np.zeros(12), lower])
        self._ubg = np.concatenate([np.zeros(12), np.full(len(lower), np.inf)])
        lo, hi = rig.travel_r
        self._lbx = np.concatenate([np.full(9, -np.inf), np.full(3, lo)])
        self._ubx = np.concatenate([np.full(9, np.inf), np.full(3, hi)])
        v = ca.vertcat(x, h)
        opts = {"ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": False, "ipopt.tol": 1e-12,
                "ipopt.constr_viol_tol": 1e-12, "ipopt.max_iter": 100, "ipopt.mu_init": 1e-6,
                "ipopt.warm_start_init_point": "yes", "ipopt.bound_push": 1e-9, "ipopt.bound_frac": 1e-9,
                # the problem is small and already well scaled (radians, units of r):
                # IPOPT's scaling passes cost a sixth of each solve
                "ipopt.nlp_scaling_method": "none", "ipopt.linear_system_scaling": "none",
                "ipopt.mumps_scaling": 0, "ipopt.mumps_permuting_scaling": 0,
                "error_on_fail": False}
        #: the CasADi nlpsol Function (IPOPT)
        self.nlp = ca.nlpsol("inverse", "ipopt", {"x": v, "p": target, "f": 0, "g": g}, opts)
        # The twelve equations alone, for Newton polishing and for naming what stops a pose.
        self._equations = ca.Function("inverse_equations", [v, target], [equations, ca.jacobian(equations, v)])

    def solve(self, v0, target, name) -> np.ndarray:
        """IPOPT from ``v0`` (corners and heights, 12) to ``target`` (roll, pitch, centre
        height), polished by Newton to rounding; raises :class:`OutOfReach` naming what stops it."""
        sol = self.nlp(x0=v0, p=target, lbg=self._lbg, ubg=self._ubg, lbx=self._lbx, ubx=self._ubx)
        stats = self.nlp.stats()
        if stats.get("return_status") == "User_Requested_Stop":
            note_interrupt()  # IPOPT caught a Ctrl-C with its own handler: it is the user's
        if not stats["success"]:
            raise OutOfReach(self.why(v0, target, name))
        v = np.asarray(sol["x"]).ravel()
        if np.max(np.abs(np.asarray(sol["g"]).ravel()[:12])) > 1e-13:
            v, ok = self.newton(v, target, 3)  # polish to rounding
            if not ok:
                raise OutOfReach(self.why(v0, target, name))
        return v

    def newton(self, v, target, iterations=20):
        """Newton's method on the twelve equations alone from ``v``: the solution and
        whether it converged."""
        for _ in range(iterations):
            f, jac = self._equations(v, target)
            f = np.asarray(f).ravel()
            if np.max(np.abs(f)) < 1e-13:
                return v, True
            try:
                v = v - np.linalg.solve(np.asarray(jac), f)
            except np.linalg.LinAlgError:
                return v, False
        f = np.asarray(self._equations(v, target)[0]).ravel()
        return v, bool(np.max(np.abs(f)) < 1e-11)

    def why(self, v0, target, name) -> str:
        """What stops the pose: the constraint violated where the equations alone are solved."""
        v, ok = self.newton(v0.copy(), target, 50)
        if not ok:
            return f"{name} is out of reach: the arms cannot take the platform to this orientation and height"
        x, h = v[:9], v[9:]
        lo, hi = self.rig.travel_m
        worst = []
        for i in range(3):
            if not (self.rig.travel_r[0] - 1e-12 <= h[i] <= self.rig.travel_r[1] + 1e-12):
                worst.append(f"slider {i + 1} at {h[i] * self.rig.r_m:.3f} m, outside the rail travel {lo:g}..{hi:g} m")
        pose = dict(zip(model.POSE_OUTPUTS, model.pose()(x, h, self.rig.design.params)))
        c, d = self.rig.constraints, self.rig.design
        for i in range(3):
            if c.ball_joint and float(pose["ball_joint_deg"][i]) > d.ball_joint_limit_deg:
                worst.append(f"ball joint {i + 1} at {float(pose['ball_joint_deg'][i]):.2f} deg "
                             f"(limit {d.ball_joint_limit_deg:g})")
            if c.eq16 is not None and float(pose["arm_normal_cos"][i]) < c.eq16:
                worst.append(f"Eq. 16 at arm {i + 1}: {float(pose['arm_normal_cos'][i]):.3f} < {c.eq16:g} "
                             "(hinge near kinematic lock)")
            if c.eq14 and float(pose["arm_dot_rail"][i]) < 0:
                worst.append(f"Eq. 14 at arm {i + 1}: the arm reaches inside the platform")
        if not worst:
            return f"{name} is out of reach on the physical branch"
        return f"{name} is out of reach: " + "; ".join(worst)


class _TableStart:
    """Where a query starts from: the lookup table's entry for the pose, lifted to its
    heave; and, off the table's workspace, what stops the pose there."""

    def __init__(self, rig: Rig, table: lookup_mod.LookupTable, problem: PoseProblem):
        self.rig = rig
        self.table = table
        self.problem = problem

    def start(self, roll_deg, pitch_deg, heave_m):
        """Heights and corners (unit of r) from the lookup table for a pose: Eq. 17's heights
        and the nearest entry's corners, both lifted to the target heave (heave moves the
        platform rigidly). Raises :class:`OutOfReach` for a pose off the table's workspace."""
        try:
            out = self.table.interpolate(roll_deg, pitch_deg)
        except lookup_mod.OutOfTable as err:
            raise OutOfReach(f"{_pose_name(roll_deg, pitch_deg, heave_m)} is out of reach: {err}") from None
        if self.table.beyond(out["nearest_distance_deg"])[0] > 0:
            raise self.outside(roll_deg, pitch_deg, heave_m)
        shift = float(self.rig.heave_to_z_r(heave_m)) - out["center_z"][0]
        return out["heights"][0] + shift, rigid_lift(self.table.corners[out["nearest"][0]], shift)

    def outside(self, roll_deg, pitch_deg, heave_m) -> OutOfReach:
        """The error for a pose off the table's workspace."""
        name = _pose_name(roll_deg, pitch_deg, heave_m)
        rows, dist = self.table.nearest(roll_deg, pitch_deg)
        k = rows[0]
        # Name the constraint that bounds the workspace nearest the pose: solve the
        # equations from the nearest table point and see what fails there.
        z = float(self.rig.heave_to_z_r(heave_m))
        shift = z - self.table.center_z[k]
        v0 = np.concatenate([rigid_lift(self.table.corners[k], shift), self.table.heights[k] + shift])
        why = self.problem.why(v0, np.array([roll_deg, pitch_deg, z]), name)
        return OutOfReach(f"{why} (the nearest reachable pose is {dist[0]:.1f} deg away)")


class SeriesPath:
    """A time series of poses: Newton from sample to sample, one check of the whole series
    on the physical branch, IPOPT (the solver's :meth:`InverseSolver.exact`) where that fails."""

    def __init__(self, solver: "InverseSolver"):
        self.solver = solver

    @property
    def rig(self) -> Rig:
        return self.solver.rig

    def series(self, roll_deg, pitch_deg, heave_m, method: str = "exact") -> list[InverseResult]:
        """:meth:`InverseSolver.series`."""
        solver = self.solver
        roll, pitch, heave = (np.atleast_1d(np.asarray(a, float)) for a in (roll_deg, pitch_deg, heave_m))
        if method == "exact":
            return self._results(*self.solve(roll, pitch, heave))
        out = []
        for k, (r, p, hv) in enumerate(zip(roll, pitch, heave)):
            try:
                out.append(solver.interpolated(float(r), float(p), float(hv)))
            except OutOfReach as err:
                raise OutOfReach(f"sample {k}: {err}", sample=k) from None
        return out

    def solve(self, roll, pitch, heave, keep_pose: bool = True) -> tuple[np.ndarray, dict | None]:
        """The exact series: the unknowns (N, 12: corners, heights) and the forward
        solver's poses of the series (:meth:`InverseSolver.series`; None without
        ``keep_pose``, which checks the series a block at a time in bounded memory)."""
        solver = self.solver
        z = self.rig.heave_to_z_r(heave)
        n = len(roll)
        v = np.empty((n, 12))
        trusted = np.zeros(n, bool)  # solved by exact(), which did its own checks

        def by_ipopt(k):
            warm = self._as_result(v[k - 1]) if k > 0 else None
            try:
                res = solver.exact(float(roll[k]), float(pitch[k]), float(heave[k]), warm=warm)
            except OutOfReach as err:
                raise OutOfReach(f"sample {k}: {err}", sample=k) from None
            v[k] = np.concatenate([res.corners_r.ravel(), res.heights_r])
            trusted[k] = True

        targets = np.ascontiguousarray(np.stack([roll, pitch, np.where(np.isfinite(heave), z, np.nan)], axis=1))
        newton = self._newton_compiled(targets, v) if self.use_compiled else None
        if newton is None:
            def newton(k):  # the samples from k on, each by Newton from the one before: the first not solved
                for k in range(k, n):
                    if not np.all(np.isfinite([roll[k], pitch[k], heave[k]])):
                        return k
                    rise = z[k] - z[k - 1]  # heave lifts the platform rigidly: start from there
                    guess = np.concatenate([rigid_lift(v[k - 1, :9], rise), v[k - 1, 9:] + rise])
                    vk, ok = solver._problem.newton(guess, np.array([roll[k], pitch[k], z[k]]), 8)
                    if not ok:
                        return k
                    v[k] = vk
                return n

        start = 0
        while True:
            k = start
            while k < n:
                if k > 0:
                    k = newton(k)
                    if k == n:
                        break
                by_ipopt(k)  # the first sample, one not finite, or one Newton does not reach
                k += 1
            bad, pose = self.first_failure(v, roll, pitch, z, trusted, keep_pose)
            if bad is None:
                return v, pose
            by_ipopt(bad)  # reaches it within the constraints, or raises naming what stops it
            start = bad + 1

    #: Newton along the series compiled (psr_inverse_series) where psr's library is built;
    #: False: the Python loop (the same steps; tests compare the two).
    use_compiled = True
    #: Samples a compiled call runs at most.
    BLOCK = 65_536

    def _newton_compiled(self, targets, v):
        """The compiled Newton along the series on ``v`` in place, as a function of the
        first sample to solve returning the first sample not solved; None without the library."""
        from . import compiled

        lib = compiled.library()
        if lib is None:
            return None
        params = np.ascontiguousarray(self.rig.design.params, dtype=float)
        n = len(v)

        def newton(k):
            while k < n:  # in blocks: Ctrl-C is seen between them (a million samples take seconds)
                end = min(n, k + self.BLOCK)
                j = int(lib.psr_inverse_series(params, k, end, targets, v, 8))
                if j < end:
                    return j
                k = end
            return n

        return newton

    def _as_result(self, vk) -> InverseResult:
        return InverseResult(vk[9:], vk[:9].reshape(3, 3), math.nan, math.nan, math.nan, np.zeros(3), "exact",
                             self.rig.r_m)

    #: Samples the forward check takes at a time where the poses are not kept.
    CHECK_BLOCK = 100_000

    def first_failure(self, v, roll, pitch, z, trusted, keep_pose: bool = True):
        """First untrusted sample whose solution breaks a constraint, leaves the physical
        branch or misses its target by more than the forward check allows (None if none
        does), and the forward solver's poses of the series (None without ``keep_pose``:
        then the series is checked a block at a time, each with the sample before it for
        the jump between them, and nothing of a block is kept)."""
        design = self.rig.design
        sign = home_sign(design, v[0, 9:])
        if keep_pose:
            ok, pose = self._forward_check(v, roll, pitch, z, sign, True)
            bad = np.nonzero(~ok & ~trusted)[0]
            return (int(bad[0]) if bad.size else None), pose
        for a in range(0, len(v), self.CHECK_BLOCK):
            lo, b = max(0, a - 1), min(len(v), a + self.CHECK_BLOCK)
            ok, _ = self._forward_check(v[lo:b], roll[lo:b], pitch[lo:b], z[lo:b], sign, lo == 0)
            bad = np.nonzero(~ok[a - lo:] & ~trusted[a:b])[0]
            if bad.size:
                return a + int(bad[0]), None
        return None, None

    def _forward_check(self, v, roll, pitch, z, sign, first: bool):
        """Per sample of ``v`` (the first sample of the series where ``first``; else its
        first row only leads into the second): whether the forward solver confirms it, and
        the poses."""
        design, c = self.rig.design, self.rig.constraints
        heights, corners = v[:, 9:], v[:, :9]
        # forward check: the forward solver's solution at these heights, continued along
        # the series from the home pose's branch
        sol = solve_points(design, heights, corners)
        ok = sol.converged & (sol.det_sign == sign)
        if first:
            home = forward(design, heights[0])
            ok[0] &= np.allclose(home.corners.ravel(), sol.corners[0].ravel(), atol=1e-8)
        x = np.where(ok[:, None], sol.corners.reshape(-1, 9), corners)
        pose = evaluate_pose(design, x, heights)
        ok &= np.abs(pose["roll_deg"] - roll) <= ANGLE_TOLERANCE_DEG
        ok &= np.abs(pose["pitch_deg"] - pitch) <= ANGLE_TOLERANCE_DEG
        ok &= np.abs(pose["center"][:, 2] - z) <= HEAVE_TOLERANCE_R
        lo, hi = self.rig.travel_r
        ok &= np.all((heights >= lo) & (heights <= hi), axis=1)
        ok &= holds(pose, c, design.ball_joint_limit_deg)
        # A jump between samples, besides the rigid lift by the sliders' mean rise, is a branch hop.
        shape = np.diff(x, axis=0)
        shape[:, [2, 5, 8]] -= np.diff(heights.mean(axis=1))[:, None]
        ok[1:] &= np.max(np.abs(shape), axis=1, initial=0.0) <= BRANCH_JUMP_R
        return ok, pose

    def _results(self, v, pose) -> list[InverseResult]:
        return [InverseResult(v[k, 9:], v[k, :9].reshape(3, 3), float(pose["roll_deg"][k]),
                              float(pose["pitch_deg"][k]), float(pose["yaw_deg"][k]), pose["center"][k], "exact",
                              self.rig.r_m) for k in range(len(v))]


class InverseSolver:
    """Exact and interpolated inverse queries for one rig: the NLP (:class:`PoseProblem`),
    the table start (:class:`_TableStart`) and the series path (:class:`SeriesPath`),
    with the forward check of every answer."""

    def __init__(self, rig: Rig, table: lookup_mod.LookupTable):
        self.rig = rig
        self.table = table
        self._problem = PoseProblem(rig)
        self._start = _TableStart(rig, table, self._problem)
        self._series = SeriesPath(self)

    @property
    def _nlp(self):
        """The CasADi nlpsol Function of the exact query (IPOPT)."""
        return self._problem.nlp

    @_nlp.setter
    def _nlp(self, function) -> None:
        self._problem.nlp = function

    def _check(self, heights, target, name, corners_guess=None) -> tuple[np.ndarray, dict]:
        """The forward solver's pose at ``heights`` on the physical branch, compared with the target."""
        if corners_guess is not None:
            sol = solve_points(self.rig.design, heights[None], corners_guess[None])
            corners = sol.corners[0] if sol.converged[0] else None
        else:
            corners = None
        if corners is None:
            try:
                corners = forward(self.rig.design, heights).corners
            except NoSolution:
                raise OutOfReach(f"{name}: the slider heights found are not on the physical branch") from None
        pose = {k: v[0] for k, v in evaluate_pose(self.rig.design, corners.reshape(1, 9), heights[None]).items()}
        roll, pitch, z = float(pose["roll_deg"]), float(pose["pitch_deg"]), float(pose["center"][2])
        if abs(roll - target[0]) > ANGLE_TOLERANCE_DEG or abs(pitch - target[1]) > ANGLE_TOLERANCE_DEG \
                or abs(z - target[2]) > HEAVE_TOLERANCE_R:
            raise OutOfReach(f"{name}: the forward check found roll {roll:.7f}, pitch {pitch:.7f}, centre {z:.10f} r "
                             "(not on the physical branch)")
        return corners, pose

    def _result(self, heights, corners, pose, method) -> InverseResult:
        return InverseResult(heights_r=np.asarray(heights, float), corners_r=np.asarray(corners).reshape(3, 3),
                             roll_deg=float(pose["roll_deg"]), pitch_deg=float(pose["pitch_deg"]),
                             yaw_deg=float(pose["yaw_deg"]), center_r=np.asarray(pose["center"]).ravel(),
                             method=method, r_m=self.rig.r_m)

    def _validate(self, roll_deg, pitch_deg, heave_m):
        for label, value in (("roll", roll_deg), ("pitch", pitch_deg), ("heave", heave_m)):
            if not math.isfinite(value):
                raise OutOfReach(f"{label} must be a finite number, got {value}")

    # -- queries -------------------------------------------------------------------
    def interpolated(self, roll_deg: float, pitch_deg: float, heave_m: float = 0.0) -> InverseResult:
        """The paper's method: Eq. 17 on the lookup table, heave by a common slider offset.

        Refuses what the exact inverse refuses (it is asked first), and heights whose own
        pose breaks a constraint or the rail travel: the interpolation is never a way
        past a limit."""
        self.exact(roll_deg, pitch_deg, heave_m)
        name = _pose_name(roll_deg, pitch_deg, heave_m)
        heights, guess = self._start.start(roll_deg, pitch_deg, heave_m)
        lo, hi = self.rig.travel_r
        for i in range(3):
            if not lo <= heights[i] <= hi:
                raise OutOfReach(f"{name} is out of reach: slider {i + 1} at {heights[i] * self.rig.r_m:.3f} m, "
                                 f"outside the rail travel {self.rig.travel_m[0]:g}..{self.rig.travel_m[1]:g} m")
        sol = solve_points(self.rig.design, heights[None], guess.reshape(1, 9))
        try:
            corners = sol.corners[0] if sol.converged[0] else forward(self.rig.design, heights).corners
        except NoSolution:
            raise OutOfReach(f"{name}: the interpolated heights are not on the physical branch") from None
        pose = {k: v[0] for k, v in evaluate_pose(self.rig.design, corners.reshape(1, 9), heights[None]).items()}
        miss = math.hypot(float(pose["roll_deg"]) - roll_deg, float(pose["pitch_deg"]) - pitch_deg)
        miss_m = abs(float(self.rig.z_r_to_heave(pose["center"][2])) - heave_m)
        if miss > INTERP_TOLERANCE_DEG + 2 * self.table.resolution_deg or miss_m > INTERP_TOLERANCE_M:
            raise OutOfReach(f"{name}: the interpolated heights give roll {float(pose['roll_deg']):.4f}, pitch "
                             f"{float(pose['pitch_deg']):.4f} deg ({miss:.3g} deg off) and heave off by "
                             f"{miss_m * 1e3:.3g} mm: the lookup table is not this rig's (rebuild it), or use "
                             "--method exact")
        c, d = self.rig.constraints, self.rig.design
        if not holds({k: np.asarray(v)[None] for k, v in pose.items()}, c, d.ball_joint_limit_deg)[0]:
            worst = float(np.max(pose["ball_joint_deg"]))
            raise OutOfReach(f"{name}: the interpolated heights break a constraint (ball joint {worst:.2f} deg, "
                             f"limit {d.ball_joint_limit_deg:g}; or Eq. 14/16) although the exact pose is within "
                             "them: use --method exact")
        return self._result(heights, corners, pose, "interp")

    def exact(self, roll_deg: float, pitch_deg: float, heave_m: float = 0.0,
              warm: InverseResult | None = None) -> InverseResult:
        """Solve exactly (IPOPT), warm-started from ``warm`` or the interpolated table entry."""
        self._validate(roll_deg, pitch_deg, heave_m)
        name = _pose_name(roll_deg, pitch_deg, heave_m)
        z = float(self.rig.heave_to_z_r(heave_m))
        target = np.array([roll_deg, pitch_deg, z])
        if warm is None:
            heights0, corners0 = self._start.start(roll_deg, pitch_deg, heave_m)
        else:
            heights0, corners0 = warm.heights_r, warm.corners_r.ravel()
        v0 = np.concatenate([corners0, heights0])
        v = self._problem.solve(v0, target, name)
        heights = v[9:]
        corners, pose = self._check(heights, target, name, corners_guess=v[:9] if warm is not None else None)
        return self._result(heights, corners, pose, "exact")

    def series(self, roll_deg, pitch_deg, heave_m, method: str = "exact") -> list[InverseResult]:
        """A time series of poses, each warm-started from the previous; the first sample
        that cannot be reached raises :class:`OutOfReach` with its index.

        Exact: IPOPT for the first sample; then, each sample from the previous one,
        Newton's method on the same twelve equations (a few tenths of a millisecond where
        IPOPT takes about two). The whole series is then checked at once: inequalities,
        rail travel, and the forward solver on the physical branch; a sample that fails
        goes to IPOPT, which either reaches it within the constraints or names what stops it.
        """
        return self._series.series(roll_deg, pitch_deg, heave_m, method)

    def series_heights_m(self, roll_deg, pitch_deg, heave_m) -> np.ndarray:
        """The slider heights (N, 3, metres) of the exact :meth:`series`, without a result
        object a sample (a million samples make a million of them)."""
        roll, pitch, heave = (np.atleast_1d(np.asarray(a, float)) for a in (roll_deg, pitch_deg, heave_m))
        v, _ = self._series.solve(roll, pitch, heave, keep_pose=False)
        return v[:, 9:] * self.rig.r_m
