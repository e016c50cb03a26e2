"""The roll-pitch workspace of one design (paper Section IV).

A sweep solves the slider grid once (:func:`sweep`); which constraints are in force is
a :class:`Constraints` value applied to it; the workspace is the union of the images,
in the roll-pitch plane, of the grid cells whose four corners are valid.

Exact area without the plain union
-----------------------------------
The map from slider heights to (roll, pitch) folds over itself near the corners of
the workspace (the kinematic-lock regions), so the area is that of the union of the
cell images, not their sum. A cell is "regular" where its image is a convex
quadrilateral with the orientation of the sheet through the home pose; the others
("folded": reversed, twisted or degenerate) enter as their two triangles. Compiled
(``psr/_geometry.c``), the union of every valid cell is exact by the boundary formula:
the parts of the cells' edges inside no other cell, integrated. An edge two neighbouring
cells share cancels, so the work follows the workspace's outline and its folds, not its
cells (1.1-1.5 ms for 40,000 cells). No cell is assumed to overlap nothing: uniting
only the folded cells and two rings around them, and summing the rest, missed a pleat
(two folds close together) whose sheets overlap many rings away, 156 deg^2 too much on
a design outside the study. Inside a scoring polygon, the polygon's edges inside the
union are added (where one runs along edges neighbours share, the point just inside the
polygon beside it decides). All mounting angles are scored in one pass over the cells:
a cell is valid at the angles between the largest gamma_min and the smallest gamma_max
of its corners; where every valid cell is regular their areas add up, where not that
angle takes the exact union. Without a compiler shapely does the same: one regular
sheet in one piece is summed, anything else united by parts. The tests and
``benchmarks/bench_workspace.py`` compare both with the plain union of every cell, on
folded, pleated, disjoint and holed designs.

Two area rules
--------------
Whole cells only (``cells``, the paper's) drop the strip of cells the constraint
boundary cuts: first order in the grid step. ``boundary`` (:func:`workspace_areas`, the
study's default) adds their valid parts: each constraint as a smooth margin
(:func:`margins`), each cut cell's two triangles clipped by the margins taken linear on
them, the parts united with the whole cells in the same exact union (second order;
docs/workspace.md, "Two area rules").
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np
import shapely

from . import compiled, model
from .area import (Cells, area_inside, boundary_cells, boundary_rule_areas, cell_images, cell_mask,  # noqa: F401
                   cell_polygons, cell_union, corner, scoring_polygon)  # (re-exported: the last two lived here)
from .constraints import Constraints, WorkspaceError, holds  # noqa: F401 (re-exported)
from .design import Design
from .forward import GridSolution, solve_grid


@dataclass(frozen=True)
class SliderGrid:
    """Slider 1 at ``h1``; sliders 2 and 3 each at ``n`` heights from ``lo`` to ``hi`` (unit of r)."""

    h1: float = 2.5
    lo: float = 0.0
    hi: float = 5.0
    n: int = 200

    def __post_init__(self) -> None:
        for name in ("h1", "lo", "hi"):
            if not math.isfinite(float(getattr(self, name))):
                raise WorkspaceError(f"slider grid {name!r} must be finite, got {getattr(self, name)!r}")
        if not isinstance(self.n, (int, np.integer)) or self.n < 2:
            raise WorkspaceError(f"slider grid 'n' must be an integer >= 2 (an empty grid has no cells), got {self.n!r}")
        if not self.hi > self.lo:
            raise WorkspaceError(f"slider grid needs 'lo' < 'hi', got lo={self.lo!r}, hi={self.hi!r}")
        with np.errstate(over="ignore", invalid="ignore"):
            h = np.linspace(float(self.lo), float(self.hi), int(self.n))
        if not (np.all(np.isfinite(h)) and np.all(np.diff(h) > 0)):
            raise WorkspaceError(f"slider grid from lo={self.lo!r} to hi={self.hi!r} in {self.n} heights does not give "
                                 "distinct finite heights (the span or the step is beyond a float)")

    @property
    def heights(self) -> np.ndarray:
        """The heights of sliders 2 and 3, shape (n,)."""
        return np.linspace(self.lo, self.hi, self.n)

    @property
    def step(self) -> float:
        return (self.hi - self.lo) / (self.n - 1)


@dataclass(frozen=True)
class Workspace:
    """A workspace region in the roll-pitch plane (degrees)."""

    geometry: shapely.Geometry
    area_deg2: float
    pieces: int
    holes: int
    roll_range_deg: tuple[float, float]
    pitch_range_deg: tuple[float, float]

    @property
    def disjoint(self) -> bool:
        return self.pieces > 1


class _OnFirstUse:
    """A ball-joint field of :class:`Sweep` (``model.sweep_ball_joint``'s): evaluated over the
    whole grid when first read where the constructor was not given it (None)."""

    def __set_name__(self, owner, name):
        self.name = name

    def __get__(self, sweep, owner=None):
        if sweep is None:
            return None  # the dataclass field's default
        if sweep.__dict__.get(self.name) is None:
            sweep._evaluate_ball_joint()
        return sweep.__dict__[self.name]

    def __set__(self, sweep, value):  # only the dataclass's __init__: a frozen Sweep refuses the rest
        sweep.__dict__[self.name] = value


_BALL_JOINT_FIELDS = ("gamma_min_deg", "gamma_max_deg", "arm_dot_z")


@dataclass(frozen=True, eq=False)
class Sweep:
    """Poses of one design over one slider grid, NaN where there is no solution.

    Arrays are indexed [i, j] for slider 2 at ``grid.heights[i]`` and slider 3 at
    ``grid.heights[j]``. Angles in degrees, lengths in the unit of r.
    """

    design: Design
    grid: SliderGrid
    solution: GridSolution
    roll_deg: np.ndarray
    pitch_deg: np.ndarray
    arm_dot_rail: np.ndarray  # (n, n, 3)
    arm_dot_normal: np.ndarray
    arm_normal_cos: np.ndarray
    # The ball joint's (None: evaluated when first read): the mounting angles for which every
    # ball joint is within its limit; arm_dot_z (n, n, 3), <s_i - c_i, z>, for its margins.
    gamma_min_deg: np.ndarray | None = _OnFirstUse()
    gamma_max_deg: np.ndarray | None = _OnFirstUse()
    arm_dot_z: np.ndarray | None = _OnFirstUse()
    _cache: dict = field(default_factory=dict, repr=False)

    def _evaluate_ball_joint(self) -> None:
        out = grid_outputs("sweep_ball_joint", self.solution, self.design.params)
        values = (np.degrees(out["gamma_min"]), np.degrees(out["gamma_max"]), out["arm_dot_z"])
        for name, value in zip(_BALL_JOINT_FIELDS, values):
            if self.__dict__.get(name) is None:
                self.__dict__[name] = value

    @property
    def solved(self) -> np.ndarray:
        return self.solution.solved

    @cached_property
    def _pose(self) -> dict:
        # The rest of the pose, evaluated the first time it is asked for (the study reads
        # none of it).
        return grid_outputs("pose", self.solution, self.design.params)

    @property
    def yaw_deg(self) -> np.ndarray:
        return self._pose["yaw_deg"]

    @property
    def center(self) -> np.ndarray:
        """Platform centre, (n, n, 3)."""
        return self._pose["center"]

    @property
    def ball_joint_deg(self) -> np.ndarray:
        """Ball-joint angles at the design's mounting angle, (n, n, 3)."""
        return self._pose["ball_joint_deg"]

    def valid(self, constraints: Constraints, gamma_deg: float | None = None) -> np.ndarray:
        """Grid points where the constraints in force hold, (n, n) bool."""
        # the ball joint by its interval of mounting angles, so that any angle can be asked
        others = constraints.without_ball_joint()
        key = ("valid", others)
        if key not in self._cache:  # a study asks for the same constraints more than once
            pose = {"arm_dot_rail": self.arm_dot_rail, "arm_dot_normal": self.arm_dot_normal,
                    "arm_normal_cos": self.arm_normal_cos}
            self._cache[key] = self.solved & holds(pose, others, self.design.ball_joint_limit_deg)
        ok = self._cache[key].copy()
        if constraints.ball_joint:
            g = self.design.gamma_deg if gamma_deg is None else float(gamma_deg)
            with np.errstate(invalid="ignore"):
                ok &= (self.gamma_min_deg <= g) & (g <= self.gamma_max_deg)
        return ok

    @cached_property
    def cells(self) -> Cells:
        # The orientation of the sheet through the home pose (the cell at the grid point
        # nearest it): the map is regular there, and the workspace is that sheet.
        h = self.grid.heights
        i0 = min(int(np.argmin(np.abs(h - self.grid.h1))), len(h) - 2)
        return cell_images(self.roll_deg, self.pitch_deg, (i0, i0))


def grid_outputs(name: str, solution: GridSolution, params: np.ndarray, *,
                 where: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """The model Function ``name`` at every point of a grid solution, by output name:
    arrays (n2, n3) or (n2, n3, width), NaN where there is no solution (and, given
    ``where`` (n2, n3) bool, NaN where it is False: only the points asked for are evaluated).

    Compiled, straight from the solution's corners into one array per output; without
    a compiler, CasADi at the solved points.
    """
    fn = getattr(model, name)()
    names = [fn.name_out(k) for k in range(fn.n_out())]
    widths = [fn.nnz_out(k) for k in range(fn.n_out())]
    n2, n3 = solution.solved.shape
    at = solution.solved if where is None else solution.solved & where
    lib = compiled.library()
    if lib is not None:
        out = np.empty(n2 * n3 * sum(widths))
        corners = np.ascontiguousarray(solution.corners, dtype=float).reshape(-1, 9)
        solved = np.ascontiguousarray(at, dtype=np.int8).reshape(-1)
        if getattr(lib, f"psr_grid_{name}")(n2, n3, corners, solved, solution.h1, solution.h2, solution.h3,
                                            np.ascontiguousarray(params, dtype=float), out):
            raise RuntimeError(f"psr: evaluating {name} failed")
        blocks = np.split(out, n2 * n3 * np.cumsum(widths)[:-1])
        values = [b.reshape(n2, n3, w) for b, w in zip(blocks, widths)]
    else:
        ok = at
        values = []
        for v, w in zip(compiled.evaluate(name, solution.corners[ok], solution.heights[ok], params), widths):
            full = np.full((n2, n3, w), np.nan)
            full[ok] = v
            values.append(full)
    return {k: (v[..., 0] if w == 1 else v) for k, v, w in zip(names, values, widths)}


def sweep(design: Design, grid: SliderGrid = SliderGrid(), *, solution: GridSolution | None = None,
          ball_joint: bool = False) -> Sweep:
    """Solve the grid for ``design`` and evaluate the pose at every solved point.

    ``solution``: the grid already solved (``solve_grid(design, h, h, grid.h1)``, h =
    ``grid.heights``). ``ball_joint``: the ball joint's fields now, in one pass with the
    rest (``sweep_pose``: cheaper for a caller that scores mounting angles), else on first use.

    Raises
    ------
    NoHomePose
        If the design has no home pose.
    """
    h = grid.heights
    sol = solve_grid(design, h, h, grid.h1) if solution is None else solution
    pose = grid_outputs("sweep_pose" if ball_joint else "sweep_lean_pose", sol, design.params)
    bj = {f"{k}_deg": np.degrees(pose.pop(k)) for k in ("gamma_min", "gamma_max") if k in pose}
    return Sweep(design=design, grid=grid, solution=sol, **pose, **bj)


def inside(sweep: Sweep, polygon: shapely.Polygon) -> np.ndarray:
    """Where each grid point's (roll, pitch) lies inside ``polygon`` (False off the branch)."""
    return _inside(sweep, polygon)


def _inside(sweep: Sweep, polygon: shapely.Polygon) -> np.ndarray:
    key = ("inside", polygon.wkb)
    if key not in sweep._cache:
        with np.errstate(invalid="ignore"):
            pts = np.nan_to_num(np.stack([sweep.roll_deg, sweep.pitch_deg], -1), nan=1e9)
        sweep._cache[key] = shapely.contains_xy(polygon, pts[..., 0], pts[..., 1])
    return sweep._cache[key]


def _rings(polygon) -> list[tuple[np.ndarray, np.ndarray, int]] | None:
    """A polygonal region as simple rings, counter-clockwise, each with its sign: the
    area inside it is the sum of sign times the area inside each ring (outlines +1, holes
    -1). None where it is not a Polygon or MultiPolygon."""
    if polygon.geom_type == "Polygon":
        parts = [polygon]
    elif polygon.geom_type == "MultiPolygon":
        parts = list(polygon.geoms)
    else:
        return None
    rings = []
    for part in parts:
        for ring, sign in [(part.exterior, 1)] + [(hole, -1) for hole in part.interiors]:
            xy = np.asarray(ring.coords, dtype=float)[:-1]
            x, y = xy[:, 0], xy[:, 1]
            if np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) < 0:
                x, y = x[::-1], y[::-1]
            rings.append((np.ascontiguousarray(x), np.ascontiguousarray(y), sign))
    return rings


_NO_MARGINS = np.zeros(1)  # the cell rule: no margins, no cut cells


def areas(sweep: Sweep, valid: np.ndarray, polygon: shapely.Polygon | None = None) -> tuple[float, float]:
    """(area, area inside ``polygon``) in square degrees, as :func:`area` gives them, in
    one pass where compiled (the second is 0 where ``polygon`` is None)."""
    lib = compiled.library()
    rings = _rings(polygon) if polygon is not None else []
    if lib is None or rings is None:
        return area(sweep, valid), (area(sweep, valid, polygon) if polygon is not None else 0.0)
    cells = sweep.cells
    bool_mask = cell_mask(valid)
    # Every cell enters the boundary-formula union (the "fold" set is all of them): the
    # edges neighbours share cancel, so the work follows the workspace's outline and the
    # folds, and no cell is assumed to overlap nothing (a pleat, two folds close together,
    # overlaps cells many rings from its folded cells: 156 deg^2 too much when only two
    # rings around the folds were united).
    mask = fold = bool_mask.view(np.int8)
    roll, pitch = np.ascontiguousarray(cells.roll), np.ascontiguousarray(cells.pitch)
    raw, inside = None, 0.0
    for qx, qy, sign in rings or [(np.zeros(0), np.zeros(0), 0)]:
        out = np.zeros(2)
        if lib.psr_mask_area(roll.shape[0], roll, pitch, cells.orientation, cells.kind, cells.area, cells.lower,
                             cells.upper, mask, fold, len(qx), qx, qy, 0, _NO_MARGINS, np.zeros_like(mask), out):
            raise MemoryError("psr: out of memory in the workspace area")
        raw = float(out[0])
        inside += sign * float(out[1])
    return raw, inside


def area(sweep: Sweep, valid: np.ndarray, polygon: shapely.Polygon | None = None, method: str = "fast") -> float:
    """Area in square degrees of the workspace of the valid points, inside ``polygon`` if given.

    ``method="fast"``: the exact area of ``psr/_geometry.c`` (compiled; without a
    compiler, the shapely path ``"shapely"``).
    ``method="union"`` takes the plain shapely union of every cell image (slow; the
    reference the others are tested against).
    """
    mask = cell_mask(valid)
    cells = sweep.cells
    if method == "union":
        geom = shapely.union_all(cell_polygons(cells, mask))
        return float(geom.area) if polygon is None else area_inside(geom, polygon)
    if method not in ("fast", "shapely"):
        raise ValueError(f"method must be 'fast', 'shapely' or 'union', got {method!r}")
    if method == "fast" and compiled.library() is not None and (polygon is None or _rings(polygon) is not None):
        raw, inside = areas(sweep, valid, polygon)
        return raw if polygon is None else inside
    # Without a compiler: one regular sheet in one piece tiles the plane (its cells' areas
    # add up); anything else, and the area inside a polygon, from the exact union by parts.
    if polygon is None and not (mask & ~cells.regular).any() and pieces(valid) == 1:
        return float(cells.area[mask].sum())
    geom = cell_union(cells, mask)
    return float(geom.area) if polygon is None else area_inside(geom, polygon)


#: How a workspace's area is measured (config key ``area``, docs/workspace.md): ``cells``,
#: the union of the images of the grid cells whose four corners are valid (the paper's
#: rule; it drops the cells the constraint boundary cuts, so it converges at first order
#: in the slider grid), or ``boundary``, which adds the valid parts of those cells
#: (marching squares on the constraint margins; second order).
AREA_RULES = ("cells", "boundary")


def check_rule(rule: str) -> str:
    if rule not in AREA_RULES:
        raise WorkspaceError(f"area rule must be one of {', '.join(AREA_RULES)}, got {rule!r}")
    return rule


def margins(sweep: Sweep, constraints: Constraints, gamma_deg: float | None = None) -> np.ndarray:
    """Each constraint in force as a margin at every grid point, (K, n, n): smooth in the
    slider heights, >= 0 exactly where it holds, NaN off the branch. Arm by arm, in this
    order: Eq. 14 <a_i, t_i> minus its clearance (``eq14_margin``); Eq. 15 <a_i, z'>;
    Eq. 16 <a_i, z'>/l minus its threshold; the ball joint cos(beta_i) - cos(limit) at
    mounting angle ``gamma_deg`` (the design's where None). The same tests as :meth:`Sweep.valid` (the ball joint there by its interval of
    angles, the same inequality). A view of a point-major (n, n, K) array, the layout the
    compiled area reads."""
    return np.moveaxis(_point_margins(sweep, constraints, gamma_deg), -1, 0)


def _point_margins(sweep: Sweep, constraints: Constraints, gamma_deg: float | None = None,
                   arm_dot_z: np.ndarray | None = None) -> np.ndarray:
    """:func:`margins` as (n, n, K), C-contiguous; the ball-joint-free ones cached on the
    sweep. ``arm_dot_z``: the sweep's where None (:func:`mounting_angle_scores` gives its own)."""
    key = ("margins", constraints.without_ball_joint())
    if key not in sweep._cache:
        c, lib = constraints, compiled.library()
        k0 = 3 * (bool(c.eq14) + bool(c.eq15) + (c.eq16 is not None))
        if lib is not None:  # one pass, no temporaries: the study asks this of every design
            base = np.empty((*sweep.solved.shape, k0))
            lib.psr_base_margins(sweep.solved.size, c.eq14, c.eq15, c.eq16 is not None,
                                 0.0 if c.eq16 is None else c.eq16, np.ascontiguousarray(sweep.arm_dot_rail),
                                 np.ascontiguousarray(sweep.arm_dot_normal), np.ascontiguousarray(sweep.arm_normal_cos),
                                 np.ascontiguousarray(sweep.solved).view(np.int8), base)
        else:
            parts = []
            if c.eq14:
                parts.append(sweep.arm_dot_rail)
            if c.eq15:
                parts.append(sweep.arm_dot_normal)
            if c.eq16 is not None:
                parts.append(sweep.arm_normal_cos - c.eq16)
            base = np.concatenate(parts, axis=-1) if parts else np.zeros((*sweep.solved.shape, 0))
            np.copyto(base, np.nan, where=~sweep.solved[..., None])
        if c.eq14 and c.eq14_margin:
            base[..., :3] -= c.eq14_margin  # Eq. 14's clearance: the margin's zero moves by it (NaN stays NaN)
        base.flags.writeable = False  # shared by every later call
        sweep._cache[key] = base
    base = sweep._cache[key]
    if not constraints.ball_joint:
        return base
    g = math.radians(sweep.design.gamma_deg if gamma_deg is None else float(gamma_deg))
    l, cos_limit = sweep.design.l, math.cos(math.radians(sweep.design.ball_joint_limit_deg))
    w = sweep.arm_dot_z if arm_dot_z is None else arm_dot_z
    ball = (sweep.arm_dot_rail * math.sin(g) + w * math.cos(g)) / l - cos_limit
    np.copyto(ball, np.nan, where=~sweep.solved[..., None])
    return np.concatenate([base, ball], axis=-1)


def workspace_areas(sweep: Sweep, constraints: Constraints, polygon: shapely.Polygon | None = None, *,
                    gamma_deg: float | None = None, rule: str = "boundary") -> tuple[float, float]:
    """(area, area inside ``polygon``) in square degrees of the workspace where
    ``constraints`` hold (the ball joint at ``gamma_deg``), by ``rule`` (:data:`AREA_RULES`):
    ``cells`` as :func:`areas`; ``boundary`` as :func:`boundary_areas`. The second is 0
    where ``polygon`` is None."""
    if check_rule(rule) == "cells":
        return areas(sweep, sweep.valid(constraints, gamma_deg), polygon)
    return boundary_areas(sweep.cells, margins(sweep, constraints, gamma_deg), polygon)


def boundary_areas(cells: Cells, margin: np.ndarray, polygon: shapely.Polygon | None = None) -> tuple[float, float]:
    """(area, area inside ``polygon``) of the boundary rule: the union of the whole cells'
    images and the cut cells' valid parts (``margin`` (K, n, n), :func:`margins`), exact
    as :func:`areas` is for whole cells (every cell and part in one boundary-formula union)."""
    margin = np.asarray(margin, dtype=float)
    if margin.ndim != 3 or margin.shape[1:] != cells.roll.shape or len(margin) > 12:
        raise WorkspaceError(f"margins must be (K <= 12, {cells.roll.shape[0]}, {cells.roll.shape[1]}) for this grid, "
                             f"got {margin.shape}")
    lib = compiled.library()
    rings = _rings(polygon) if polygon is not None else []
    if lib is None or rings is None:
        whole, cut = boundary_cells(cells, margin)
        return boundary_rule_areas(cells, margin, whole, cut, polygon)
    k, n = len(margin), cells.roll.shape[0]
    flat = np.ascontiguousarray(np.moveaxis(margin, 0, -1)).reshape(-1) if k else np.zeros(1)  # point-major
    whole, cut = np.empty((2, n - 1, n - 1), np.int8)
    if lib.psr_boundary_cells(n, k, flat, np.ascontiguousarray(cells.roll), np.ascontiguousarray(cells.pitch),
                              whole, cut):
        raise MemoryError("psr: out of memory in the workspace area")
    whole, cut = whole.view(bool), cut.view(bool)
    fold = whole | cut  # every cell and part in the union, as in areas()
    roll, pitch = np.ascontiguousarray(cells.roll), np.ascontiguousarray(cells.pitch)
    args = (cells.orientation, cells.kind, cells.area, cells.lower, cells.upper, whole.view(np.int8),
            fold.view(np.int8))
    raw, inside = 0.0, 0.0
    for qx, qy, sign in rings or [(np.zeros(0), np.zeros(0), 0)]:
        out = np.zeros(2)
        if lib.psr_mask_area(roll.shape[0], roll, pitch, *args, len(qx), qx, qy, k, flat, cut.view(np.int8), out):
            raise MemoryError("psr: out of memory in the workspace area")
        raw = float(out[0])
        inside += sign * float(out[1])
    return raw, inside


def mounting_angle_scores(sweep: Sweep, constraints: Constraints, gammas_deg) -> tuple[np.ndarray, np.ndarray,
                                                                                       np.ndarray]:
    """(cell-rule areas, boundary-rule areas, pieces) with the ball-joint limit at each
    mounting angle, ``constraints`` giving the others, both rules in one pass (one solve
    of the grid serves every angle: each point's valid mounting angles are an interval,
    :func:`psr.model.ball_joint_range`).
    At an angle whose workspace is in several pieces of regular cells the areas are the
    pieces' sums (more than the union where their images overlap; the study ranks only
    one-piece angles)."""
    base_constraints = constraints.without_ball_joint()
    gammas = np.ascontiguousarray(np.asarray(gammas_deg, dtype=float).reshape(-1))
    lib = compiled.library()
    with_bj = replace(base_constraints, ball_joint=True)
    if lib is None:
        valids = [sweep.valid(with_bj, g) for g in gammas]
        return (np.array([area(sweep, v) for v in valids], dtype=float),
                np.array([workspace_areas(sweep, with_bj, gamma_deg=g)[0] for g in gammas], dtype=float),
                np.array([pieces(v) for v in valids], dtype=np.int64))
    # A cell is valid at gamma where each corner is: gamma within [the largest of its
    # corners' gamma_min, the smallest gamma_max]. One pass scores every angle by both
    # rules; where a valid cell is not regular the angle takes the exact union.
    base = sweep.valid(base_constraints)
    cells = sweep.cells
    gamma_min_deg, gamma_max_deg, arm_dot_z = _ball_joint_near(sweep, base, base_constraints)
    lo = np.maximum.reduce([corner(gamma_min_deg, k) for k in range(4)])
    hi = np.minimum.reduce([corner(gamma_max_deg, k) for k in range(4)])
    lo[~cell_mask(base)] = np.nan
    base_margin = _point_margins(sweep, base_constraints)
    k0 = base_margin.shape[-1]
    flat = base_margin.reshape(-1) if k0 else np.zeros(1)
    u, w = np.ascontiguousarray(sweep.arm_dot_rail), np.ascontiguousarray(arm_dot_z)
    n = sweep.roll_deg.shape[0]
    cells_areas, boundary = np.zeros(len(gammas)), np.zeros(len(gammas))
    counts, irregular = np.zeros(len(gammas), np.int64), np.zeros(len(gammas), np.int64)
    with np.errstate(invalid="ignore"):
        gmin = np.ascontiguousarray(np.where(np.isnan(gamma_min_deg), np.inf, gamma_min_deg))
        gmax = np.ascontiguousarray(np.where(np.isnan(gamma_max_deg), -np.inf, gamma_max_deg))
    status = lib.psr_boundary_interval_scores(
        n, np.ascontiguousarray(cells.roll), np.ascontiguousarray(cells.pitch), lo, np.ascontiguousarray(hi),
        cells.area, cells.kind, np.ascontiguousarray(base).view(np.int8), gmin, gmax, k0, flat, u, w,
        sweep.design.l, math.cos(math.radians(sweep.design.ball_joint_limit_deg)), len(gammas), gammas, cells_areas, boundary,
        counts, irregular)
    if status:
        raise MemoryError("psr: out of memory scoring the mounting angles")
    for k in np.nonzero(irregular)[0]:
        # a fold or a cell of the other orientation among them: the exact union. (Regular
        # cells in several pieces are summed: where two pieces' images overlap, that is
        # more than their union; such an angle is never ranked, Table III needs one piece.)
        # (sweep.valid and workspace_areas at g, on the values near the workspace: the same)
        with np.errstate(invalid="ignore"):
            cells_areas[k] = area(sweep, base & (gamma_min_deg <= gammas[k]) & (gammas[k] <= gamma_max_deg))
        ball_margins = np.moveaxis(_point_margins(sweep, with_bj, gammas[k], arm_dot_z), -1, 0)
        boundary[k] = boundary_areas(cells, ball_margins)[0]
    return cells_areas, boundary, counts


def _ball_joint_near(sweep: Sweep, base: np.ndarray, base_constraints: Constraints):
    """(gamma_min_deg, gamma_max_deg, arm_dot_z) where :func:`mounting_angle_scores` reads
    them: the sweep's own where already evaluated, else sweep_ball_joint only at the solved
    corners of the cells with a corner in ``base`` (NaN elsewhere; cached per constraints).
    A cell with no corner in base is neither whole nor cut whatever its corners' values, so
    every number read is the whole grid's, bit for bit (docs/workspace.md, "The pose")."""
    if all(sweep.__dict__.get(name) is not None for name in _BALL_JOINT_FIELDS):
        return sweep.gamma_min_deg, sweep.gamma_max_deg, sweep.arm_dot_z
    key = ("ball joint near", base_constraints)
    if key not in sweep._cache:
        touched, near = base[:-1, :-1] | base[1:, :-1] | base[1:, 1:] | base[:-1, 1:], np.zeros_like(base)
        for di, dj in ((0, 0), (1, 0), (1, 1), (0, 1)):  # the corners of the touched cells
            near[di:di + touched.shape[0], dj:dj + touched.shape[1]] |= touched
        out = grid_outputs("sweep_ball_joint", sweep.solution, sweep.design.params, where=near)
        sweep._cache[key] = (np.degrees(out["gamma_min"]), np.degrees(out["gamma_max"]), out["arm_dot_z"])
    return sweep._cache[key]


def pieces(valid: np.ndarray) -> int:
    """Number of pieces of the workspace of the valid points.

    A piece is an edge-connected group of valid grid cells: a set of slider heights the
    rig can move through without leaving the constraints. Two groups are two pieces even
    where their roll-pitch images overlap, since the sliders cannot pass from one to the
    other (docs/workspace.md).
    """
    mask = cell_mask(valid)
    lib = compiled.library()
    if lib is not None:
        count = int(lib.psr_pieces(mask.shape[0], mask.shape[1], np.ascontiguousarray(mask).view(np.int8)))
        if count < 0:
            raise MemoryError("psr: out of memory counting the workspace's pieces")
        return count
    from scipy import ndimage

    return int(ndimage.label(mask)[1])


def region(sweep: Sweep, valid: np.ndarray) -> Workspace:
    """The workspace of the valid points as a shapely geometry with its area, pieces and extents."""
    cells = sweep.cells
    mask = cell_mask(valid)
    if not mask.any():
        return Workspace(shapely.Polygon(), 0.0, 0, 0, (math.nan, math.nan), (math.nan, math.nan))
    # The exact union by parts (psr.area.cell_union): each edge-connected group of convex
    # cells of one orientation by a coverage union, checked against its cells' areas
    # (a pleat that overlaps itself is split until it is not), the twisted cells' triangles
    # by a general union, snapped where GEOS finds the parts' shared edges non-noded.
    geom = cell_union(cells, mask)
    if not geom.is_valid:
        geom = shapely.make_valid(geom)
    parts = list(getattr(geom, "geoms", [geom]))
    x0, y0, x1, y1 = geom.bounds
    return Workspace(geom, float(geom.area), pieces(valid), sum(len(p.interiors) for p in parts),
                     (x0, x1), (y0, y1))


def mounting_angle_areas(sweep: Sweep, constraints: Constraints, gammas_deg) -> tuple[np.ndarray, np.ndarray]:
    """Workspace area (deg^2, the cell rule) and pieces with the ball-joint limit at each
    mounting angle: :func:`mounting_angle_scores` without the boundary rule's areas."""
    cells_areas, _, counts = mounting_angle_scores(sweep, constraints, gammas_deg)
    return cells_areas, counts


def surge_sway(sweep: Sweep) -> tuple[np.ndarray, np.ndarray]:
    """Surge and sway of the platform centre at every grid point, in the unit of r.

    Surge is along y (toward rail 1: the platform pitches about x and rolls about y, so
    y is the boat's fore-aft axis), sway along x. The paper's own statement, surge
    symmetric and sway antisymmetric across roll = 0, holds in this reading; see
    docs/workspace.md.
    """
    return sweep.center[..., 1], sweep.center[..., 0]


def coupling(sweep: Sweep, valid: np.ndarray) -> dict[str, float]:
    """Largest |yaw| (deg), |surge| and |sway| (unit of r, see :func:`surge_sway`) over the valid points."""
    if not valid.any():
        return {"max_abs_yaw_deg": math.nan, "max_abs_surge": math.nan, "max_abs_sway": math.nan}
    surge, sway = (a[valid] for a in surge_sway(sweep))
    return {
        "max_abs_yaw_deg": float(np.max(np.abs(sweep.yaw_deg[valid]))),
        "max_abs_surge": float(np.max(np.abs(surge))),
        "max_abs_sway": float(np.max(np.abs(sway))),
    }
