"""The design that survives its build tolerance (issue 26): the worst case of a design's
score over its tolerance box, and the design that maximises it.

A built rig's arms, platform and ball-joint mounts come out within a tolerance of the
drawing: the design is anywhere in the box centre +- half-widths, (l, d) for Table II
and (l, d, gamma) for Table III (:meth:`Tolerance.half_widths`; the ``tolerance:``
section, in mm at ``rig.rail_radius_m``). The study's optima sit where Eq. 14 starts to
cut holes in the workspace, a cliff in the score, so the best nominal design can lose
a tenth of its area to a 1 mm error.

- The score is the study's own (:func:`psr.refine.objective`: Table II's area inside the
  scoring polygon, Table III's ball-joint area at a continuous gamma), with Eq. 14's
  clearance applied (:func:`with_clearance`: every arm at least ``eq14_clearance_mm``
  from the platform; 0 is the paper's rule and changes no number).
- The robust score (:func:`worst_case`, :func:`robust_score`) is the least score over
  the box. Across a cliff the score is not monotone, so the corners alone can miss the
  worst point: the box's centre, face centres and corners are sampled (9 points in
  (l, d), 15 in (l, d, gamma)), then the worst of them is refined by the bounded
  Nelder-Mead search psr.refine uses (:func:`psr.refine.maximise` on the negated score,
  within the box, the half-widths as its scale). Every evaluation is counted. A point of
  the box the study discards (no home pose, a workspace in pieces) makes the design's
  robust score infeasible: its box holds a design the study would not build.
- The robust optimum (:func:`robust_maximise`, :func:`robust_optimum`) maximises the
  robust score with the same search over the study's design ranges, from the grid's
  top designs by robust score (:func:`grid_scores`: only the first ``ranking.top`` of
  each table are scored, never the whole grid).

:func:`run_robust` makes ``reports/robust.csv`` (:data:`ROBUST_COLUMNS`) and the maps of
its figure; :func:`robust_design` is the entry point for one table (psr size).
Lengths are in units of r unless named ``_mm``, angles in degrees, areas in square degrees.
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import logging
import math
from dataclasses import dataclass, field

import numpy as np

from . import objective as ob
from . import refine as rf
from . import workspace as ws
from .design import Design
from .study import Study

log = logging.getLogger(__name__)

ROBUST_COLUMNS = ["table", "kind", "l", "d", "gamma_deg", "area_deg2", "robust_area_deg2", "worst_l", "worst_d",
                  "worst_gamma_deg", "eq14_margin_mm"]
MAP_COLUMNS = ["table", "l", "d", "gamma_deg", "area_deg2", "robust_area_deg2"]
#: The robust optimum's search stops when its simplex spans this fraction of a design-grid
#: step (0.05 of 0.025 r: 0.5 mm at r = 0.40 m, half the default tolerance; finer would
#: place the design more precisely than it can be built) and its worst cases agree to
#: this many deg^2.
XATOL_STEPS = 0.05
FATOL_DEG2 = 0.1


@dataclass(frozen=True)
class Tolerance:
    """The ``tolerance:`` section (:func:`psr.config.tolerance_from_dict`): half-widths of
    the build tolerance box in mm (the mounting angle in degrees) and Eq. 14's clearance in
    mm, all at ``rail_radius_m`` (the config's ``rig.rail_radius_m``), and the bounds of
    the search for the robust optimum."""

    arm_length_mm: float = 1.0
    platform_edge_mm: float = 1.0
    mounting_angle_deg: float = 0.5
    eq14_clearance_mm: float = 0.0
    #: the search (:func:`run_robust`): starts, robust scores per start, steps refining
    #: a box's worst sample, the figure's map points per side
    starts: int = 2
    max_evaluations: int = 60
    worst_case_evaluations: int = 20
    map_points: int = 7
    rail_radius_m: float = 0.40

    def to_r(self, mm: float) -> float:
        """A length in mm at this rail radius, in units of r."""
        return float(mm) / 1000.0 / self.rail_radius_m

    def to_mm(self, r: float) -> float:
        """A length in units of r, in mm at this rail radius."""
        return float(r) * self.rail_radius_m * 1000.0

    def half_widths(self, table: str) -> np.ndarray:
        """The box's half-widths: (l, d) in r for Table II, (l, d in r, gamma in deg) for III."""
        lengths = [self.to_r(self.arm_length_mm), self.to_r(self.platform_edge_mm)]
        return np.array(lengths + ([float(self.mounting_angle_deg)] if table == "III" else []), float)

    @property
    def clearance_r(self) -> float:
        """Eq. 14's clearance in units of r."""
        return self.to_r(self.eq14_clearance_mm)


def with_clearance(study: Study, clearance_r: float) -> Study:
    """The study with Eq. 14 asking ``clearance_r`` (units of r) of every arm (0: unchanged)."""
    return dataclasses.replace(study, constraints=dataclasses.replace(study.constraints, eq14_margin=clearance_r))


# -- the worst case over the box ------------------------------------------------------

def box_points(centre, half) -> np.ndarray:
    """The sample points of the box ``centre +- half``, shape (1 + 2n + 2^n, n): the
    centre, the face centres (axis by axis, - then +) and the corners."""
    centre, half = np.asarray(centre, float), np.asarray(half, float)
    n = len(centre)
    faces = [centre + s * half[i] * np.eye(n)[i] for i in range(n) for s in (-1.0, 1.0)]
    corners = [centre + np.array(signs) * half for signs in itertools.product((-1.0, 1.0), repeat=n)]
    return np.array([centre, *faces, *corners])


@dataclass
class WorstCase:
    """The least score found over a box: ``area`` at ``x`` (NaN, and ``feasible`` False,
    where the box holds a point the score discards, ``x`` that point), ``evaluations``
    distinct points scored, ``history`` every one as (x, value, feasible) in order."""

    area: float
    x: np.ndarray
    feasible: bool
    evaluations: int
    history: list = field(repr=False)


class _Infeasible(Exception):
    """A point of the box the score discards: the search ends there."""


def worst_case(fn, centre, half, xatol: float = 0.05, fatol: float = 0.01, maxfev: int = 20,
               many=None) -> WorstCase:
    """The least value of ``fn(x) -> (value, feasible)`` (values >= 0, areas) over the box
    ``centre +- half``.

    The box's centre, face centres and corners (:func:`box_points`) are scored first;
    then the worst of them is refined by :func:`psr.refine.maximise` on the negated score
    within the box (``half`` as its scale, so ``xatol`` is a fraction of the half-width;
    ``maxfev`` bounds its evaluations; 0 keeps the samples' worst). Axes of zero
    half-width stay at the centre. The first infeasible point ends the search: the
    result is infeasible there. ``many(points) -> [(value, feasible), ...]``, where given,
    scores the samples at once (the same values as ``fn``, fewer solves).
    """
    centre, half = np.asarray(centre, float), np.asarray(half, float)
    history, seen = [], {}

    def score(x):
        key = tuple(np.round(x, 12))
        if key not in seen:
            value, ok = fn(x)
            seen[key] = (float(value), bool(ok))
            history.append((np.array(x, float), float(value), bool(ok)))
        value, ok = seen[key]
        if not ok:
            raise _Infeasible(x)
        return value

    def result():
        ok = [(v, k) for k, (_, v, f) in enumerate(history) if f]
        v, k = min(ok)  # the first of equal values
        return WorstCase(v, history[k][0], True, len(history), history)

    samples = box_points(centre, half)
    if many is not None:
        for p, (value, ok) in zip(samples, many(samples)):
            seen[tuple(np.round(p, 12))] = (float(value), bool(ok))
            history.append((np.array(p, float), float(value), bool(ok)))
    try:
        for p in samples:
            score(p)
        active = half > 0
        if maxfev > 0 and active.any():
            worst = result().x

            def adversary(u):
                x = worst.copy()
                x[active] = u
                return -score(x), True

            rf.maximise(adversary, worst[active], (centre - half)[active], (centre + half)[active], half[active],
                        xatol, fatol, maxfev)
    except _Infeasible as bad:
        return WorstCase(math.nan, np.array(bad.args[0], float), False, len(history), history)
    return result()


@dataclass
class RobustScore:
    """One design's robust score: ``area`` its own score (the box's centre), ``robust_area``
    the least over its box at ``worst_x`` (NaN where the box holds a discarded design,
    ``feasible`` False), ``evaluations`` the scores it took."""

    x: tuple
    area: float
    robust_area: float
    worst_x: tuple
    feasible: bool
    evaluations: int


def robust_score(study: Study, table: str, x, tolerance: Tolerance, xatol: float = 0.05, fatol: float = 0.01,
                 maxfev: int = 20) -> RobustScore:
    """The robust score of design ``x`` ((l, d) for Table II, (l, d, gamma_deg) for III):
    :func:`worst_case` of the study's score with Eq. 14's clearance over ``tolerance``'s box."""
    cleared = with_clearance(study, tolerance.clearance_r)
    x = tuple(float(v) for v in x)
    fn, many = box_scores(cleared, table)
    w = worst_case(fn, x, tolerance.half_widths(table), xatol, fatol, maxfev, many=many)
    _, area, ok = w.history[0]
    return RobustScore(x, area if ok else math.nan, w.area, tuple(map(float, w.x)), w.feasible, w.evaluations)


def objective_many(study: Study, table: str):
    """:func:`psr.refine.objective` for many points at once: ``points`` (m, 2 or 3) ->
    ``[(area_deg2, feasible), ...]``, the same values. Table III's points that share
    (l, d) share one grid solve, every mounting angle scored in its one pass (the box's
    15 samples take 9 solves)."""
    return box_scores(study, table)[1]


def box_scores(study: Study, table: str):
    """``(fn, many)`` for :func:`worst_case`: :func:`psr.refine.objective` and
    :func:`objective_many`, the same values, sharing the solved grids of the box being
    searched (``many`` scores a box's samples first: it drops the last box's). Table III's
    later points at a sample's (l, d) then take no solve (a fifth of its solves)."""
    sweeps = {} if table == "III" else None

    def fn(x):
        if sweeps is not None and len(sweeps) > 64:  # fn alone, no box: no unbounded cache
            sweeps.clear()
        gammas = (float(x[2]),) if table == "III" else ()
        return ob.design_scores(study, table, float(x[0]), float(x[1]), gammas, sweeps)[0]

    def many(points):
        if sweeps is not None:
            sweeps.clear()
        groups = {}
        for k, p in enumerate(points):
            groups.setdefault((float(p[0]), float(p[1])), []).append(k)
        out = [None] * len(points)
        for (l, d), ks in groups.items():
            gammas = [float(points[k][2]) for k in ks] if table == "III" else ()
            for k, score in zip(ks, ob.design_scores(study, table, l, d, gammas, sweeps)):
                out[k] = score
        return out

    if table not in ("II", "III"):
        raise ValueError(f"table must be 'II' or 'III', got {table!r}")
    return fn, many


# -- the robust optimum ---------------------------------------------------------------

@dataclass
class RobustOptimum:
    """The design maximising the robust score: ``best`` with its nominal score ``area`` and
    its :class:`WorstCase` ``worst``; ``start`` where the search began; ``evaluations``
    robust scores, ``score_evaluations`` the scores inside them."""

    table: str
    start: tuple
    best: tuple
    area: float
    worst: WorstCase = field(repr=False)
    evaluations: int = 0
    score_evaluations: int = 0


def robust_maximise(fn, x0, lower, upper, scale, half, xatol: float = 0.02, fatol: float = 0.01, maxfev: int = 60,
                    inner_xatol: float = 0.05, inner_maxfev: int = 20, table: str = "", many=None) -> RobustOptimum:
    """Maximise the worst case of ``fn`` over the box ``x +- half`` (:func:`worst_case`)
    from ``x0`` within [lower, upper], by :func:`psr.refine.maximise` (``scale``, ``xatol``,
    ``fatol``, ``maxfev`` as there). A design whose box holds an infeasible point ranks
    below every other. The result is never below ``x0``'s worst case."""
    cases = {}

    def robust(x):
        w = worst_case(fn, x, half, inner_xatol, fatol, inner_maxfev, many)
        cases[tuple(np.round(x, 12))] = w
        return w.area, w.feasible

    x, _, history = rf.maximise(robust, x0, lower, upper, scale, xatol, fatol, maxfev)
    w = cases[tuple(np.round(x, 12))]
    area = w.history[0][1]
    return RobustOptimum(table, tuple(map(float, x0)), tuple(map(float, x)), area, w, len(history),
                         sum(c.evaluations for c in cases.values()))


def robust_optimum(study: Study, table: str, tolerance: Tolerance, starts, xatol: float = XATOL_STEPS,
                   fatol: float = FATOL_DEG2, maxfev: int = 60, inner_maxfev: int = 20) -> RobustOptimum:
    """The robust optimum of Table ``table`` from ``starts`` ((l, d[, gamma]) designs, the
    best by robust score first): :func:`robust_maximise` of the study's score with Eq. 14's
    clearance over ``tolerance``'s box, within the study's design ranges, the best of the
    starts (the first of equal worst cases)."""
    starts = [tuple(map(float, s)) for s in starts]
    if not starts:
        raise ValueError(f"Table {table}: no start designs for the robust optimum")
    return _best([_from_start(study, table, tolerance, x0, xatol, fatol, maxfev, inner_maxfev) for x0 in starts])


def _from_start(study, table, tolerance, x0, xatol, fatol, maxfev, inner_maxfev) -> RobustOptimum:
    """One start of :func:`robust_optimum`."""
    cleared = with_clearance(study, tolerance.clearance_r)
    fn, many = box_scores(cleared, table)
    lower, upper, scale = rf.design_bounds(study, table)
    x0 = np.clip(np.asarray(x0[:len(lower)], float), lower, upper)
    r = robust_maximise(fn, x0, lower, upper, scale, tolerance.half_widths(table), xatol, fatol, maxfev,
                        inner_maxfev=inner_maxfev, table=table, many=many)
    log.info("Table %s robust from %s: %s worst %.4f nominal %.4f (%d robust scores, %d scores)", table,
             [round(float(v), 5) for v in x0], [round(v, 5) for v in r.best], r.worst.area, r.area,
             r.evaluations, r.score_evaluations)
    return r


def _best(results: list[RobustOptimum]) -> RobustOptimum:
    """The best worst case of several starts' results, in start order (the first of equals;
    a feasible one before any infeasible)."""
    best = None
    for r in results:
        if best is None or (r.worst.feasible and not (best.worst.feasible and best.worst.area >= r.worst.area)):
            best = r
    return best


def grid_scores(study: Study, table: str, tolerance: Tolerance, top_table, maxfev: int = 20) -> list[RobustScore]:
    """The robust scores of ``top_table``'s designs of ``table`` (the study's first
    ``ranking.top``), best robust score first (infeasible last; ties by rank)."""
    return by_robust_score([robust_score(study, table, x, tolerance, maxfev=maxfev) for x in top_designs(top_table, table)])


def top_designs(top_table, table: str) -> np.ndarray:
    """``top_table``'s designs of ``table`` by rank: (l, d) or (l, d, gamma_deg) rows."""
    t = top_table[top_table["table"] == table].sort_values("rank")
    return t[["l", "d"] + (["gamma_deg"] if table == "III" else [])].to_numpy(float)


def by_robust_score(scores: list[RobustScore]) -> list[RobustScore]:
    """``scores`` best robust score first, infeasible last (a stable sort: ties keep their order)."""
    return sorted(scores, key=lambda s: -s.robust_area if s.feasible else math.inf)


def eq14_margin_mm(study: Study, table: str, x, tolerance: Tolerance) -> float:
    """The arm's smallest clearance from the platform, min_i <s_i - c_i, t_i>, over the
    design's workspace (every constraint in force, the clearance too; Table III the ball
    joint at its gamma), in mm at ``tolerance.rail_radius_m``: the clearance itself where
    Eq. 14 bounds the workspace, more where it does not (NaN: no workspace)."""
    g = float(x[2]) if table == "III" else 30.0
    design = Design(l=float(x[0]), d=float(x[1]), gamma_deg=g, ball_joint_limit_deg=study.ball_joint_limit_deg)
    if not design.has_home_pose:
        return math.nan
    sweep = ws.sweep(design, study.grid)
    c = dataclasses.replace(study.constraints, eq14_margin=tolerance.clearance_r, ball_joint=table == "III")
    valid = sweep.valid(c, g)
    return tolerance.to_mm(float(np.min(sweep.arm_dot_rail[valid]))) if valid.any() else math.nan


def robust_design(study: Study, tolerance: Tolerance, top_table, table: str = "III", starts: int | None = None,
                  maxfev: int | None = None, inner_maxfev: int | None = None) -> tuple[RobustOptimum,
                                                                                     list[RobustScore]]:
    """The robust optimum of one table from the study's top designs (``top_table``: rows
    table, rank, l, d, gamma_deg, as ``reports/top6.csv`` or :func:`psr.refine.ranked`):
    its first ``starts`` by robust score start the search (``starts``, ``maxfev``,
    ``inner_maxfev``: ``tolerance``'s where None, as :func:`run_robust`).
    Returns ``(optimum, grid)``: ``optimum.best`` the design, ``optimum.area`` its own
    score, ``optimum.worst`` its worst case (``.area``, ``.x``; ``.feasible``), ``grid`` the
    top designs' robust scores, best first."""
    starts = tolerance.starts if starts is None else starts
    maxfev = tolerance.max_evaluations if maxfev is None else maxfev
    inner = tolerance.worst_case_evaluations if inner_maxfev is None else inner_maxfev
    grid = grid_scores(study, table, tolerance, top_table, inner)
    if not grid:
        raise ValueError(f"Table {table}: no designs in the top table to start the robust optimum from")
    first = _feasible_starts(table, grid, tolerance, starts)
    return robust_optimum(study, table, tolerance, first, maxfev=maxfev, inner_maxfev=inner), grid


def _feasible_starts(table: str, grid: list, tolerance: Tolerance, starts: int) -> list:
    """The first ``starts`` feasible designs of ``grid`` (best robust score first); a
    ValueError naming the tolerance where none is: a search from a box the study discards
    would report a NaN "optimum"."""
    first = [s.x for s in grid if s.feasible][:starts]
    if not first:
        t = tolerance
        raise ValueError(f"Table {table}: none of the top {len(grid)} designs is feasible over its whole tolerance box "
                         f"(tolerance.arm_length_mm {t.arm_length_mm:g}, tolerance.platform_edge_mm "
                         f"{t.platform_edge_mm:g}, tolerance.mounting_angle_deg {t.mounting_angle_deg:g}, "
                         f"tolerance.eq14_clearance_mm {t.eq14_clearance_mm:g}): "
                         "no robust optimum; give a smaller tolerance or clearance")
    return first


# -- the workflow's step ----------------------------------------------------------------

def robust_map(study: Study, table: str, tolerance: Tolerance, points, half_width: float, n: int = 9,
               inner_maxfev: int = 20):
    """The nominal and robust scores on an ``n`` x ``n`` mesh of (l, d) spanning
    ``points`` ((l, d[, gamma]) designs; Table III at the first one's gamma) and
    ``half_width`` (r) beyond them: a DataFrame with :data:`MAP_COLUMNS`."""
    designs = map_designs(table, points, half_width, n)
    return _map_frame(table, designs, _scores(study, table, tolerance, designs, inner_maxfev))


def map_designs(table: str, points, half_width: float, n: int) -> list[tuple]:
    """The designs of :func:`robust_map`'s mesh, l-major."""
    pts = np.array([p[:2] for p in points], float)
    lo, hi = pts.min(axis=0) - half_width, pts.max(axis=0) + half_width
    g = float(points[0][2]) if table == "III" else math.nan
    return [(float(l), float(d), g) if table == "III" else (float(l), float(d))
            for l in np.linspace(lo[0], hi[0], n) for d in np.linspace(lo[1], hi[1], n)]


def _scores(study, table, tolerance, designs, inner_maxfev) -> list[RobustScore]:
    return [robust_score(study, table, x, tolerance, maxfev=inner_maxfev) for x in designs]


def _map_frame(table, designs, scores):
    import pandas as pd

    return pd.DataFrame([[table, x[0], x[1], x[2] if table == "III" else math.nan, s.area, s.robust_area]
                         for x, s in zip(designs, scores)], columns=MAP_COLUMNS)


def _pool(processes: int):
    """``(pool, map)``: forked workers where ``processes`` > 1 (a Snakemake script has no
    __main__ guard to rerun), else the builtin map."""
    import multiprocessing

    if processes > 1 and "fork" in multiprocessing.get_all_start_methods():
        from concurrent.futures import ProcessPoolExecutor

        pool = ProcessPoolExecutor(max_workers=processes, mp_context=multiprocessing.get_context("fork"))
        return pool, pool.map
    return None, map


@dataclass
class RobustSearch:
    """What :func:`robust_search` finds, per table: ``best`` the robust optimum (its
    :class:`WorstCase` without history), ``grid`` the top designs' robust scores (best
    first), ``margins`` the Eq. 14 clearance (mm) of ``best`` then of each grid design;
    the ``tolerance`` and ``inner_maxfev`` :func:`finish_robust` scores with too."""

    tolerance: Tolerance
    inner_maxfev: int
    best: dict
    grid: dict
    margins: dict


def robust_search(study: Study, tolerance: Tolerance, top_table, starts: int | None = None,
                  xatol: float = XATOL_STEPS, fatol: float = FATOL_DEG2, maxfev: int | None = None,
                  inner_maxfev: int | None = None, processes: int = 1) -> RobustSearch:
    """All of :func:`run_robust` that does not read ``reports/optimum.csv`` (so it can run
    beside the refinement): both tables' robust optima and ``top_table``'s designs by
    robust score, arguments as there; in worker processes, each job exactly as alone:
    every grid design of both tables, then every start (Table III's first: the longest)."""
    t = tolerance
    starts = t.starts if starts is None else starts
    maxfev = t.max_evaluations if maxfev is None else maxfev
    inner = t.worst_case_evaluations if inner_maxfev is None else inner_maxfev
    tables = ("II", "III")
    pool, mapper = _pool(processes)
    try:
        top = [(n, x) for n in tables for x in top_designs(top_table, n)]
        scored = list(mapper(functools.partial(robust_score, maxfev=inner), *zip(*[(study, n, x, t) for n, x in top])))
        grids = {n: by_robust_score([s for (m, _), s in zip(top, scored) if m == n]) for n in tables}
        jobs = [(n, x) for n in ("III", "II") for x in _feasible_starts(n, grids[n], t, starts)]
        done = list(mapper(_from_start, *zip(*[(study, n, t, x0, xatol, fatol, maxfev, inner) for n, x0 in jobs])))
        best = {n: _best([r for (m, _), r in zip(jobs, done) if m == n]) for n in tables}
        designs = [(n, x) for n in tables for x in [best[n].best, *[s.x for s in grids[n]]]]
        margins = list(mapper(eq14_margin_mm, *zip(*[(study, n, x, t) for n, x in designs])))
    finally:
        if pool is not None:
            pool.shutdown()
    for r in best.values():  # the search's path is logged, not kept
        r.worst = dataclasses.replace(r.worst, history=[])
    per = {n: [m for (k, _), m in zip(designs, margins) if k == n] for n in tables}
    return RobustSearch(t, inner, best, grids, per)


def finish_robust(study: Study, search: RobustSearch, optimum_table, map_points: int | None = None,
                  map_half_width: float = 0.025, processes: int = 1):
    """``reports/robust.csv`` and its figure's maps from ``search`` (:func:`robust_search`)
    and ``optimum_table`` (``reports/optimum.csv``): the nominal optima scored as the
    search scored its designs, the maps around both optima, the rows (arguments as in
    :func:`run_robust`); one job per nominal optimum and per row of each map."""
    import pandas as pd

    t, inner, tables = search.tolerance, search.inner_maxfev, ("II", "III")
    map_points = t.map_points if map_points is None else map_points
    nominal, designs = {}, {}
    for n in tables:
        o = optimum_table[optimum_table["table"] == n].iloc[0]
        nominal[n] = (float(o["l"]), float(o["d"])) + ((float(o["gamma_deg"]),) if n == "III" else ())
        half = max(map_half_width, 2 * float(np.max(t.half_widths(n)[:2])))
        designs[n] = map_designs(n, [search.best[n].best, nominal[n]], half, map_points)
    # one job per nominal optimum and per row of each map
    chunks = [(n, [nominal[n]]) for n in tables]
    chunks += [(n, designs[n][k:k + map_points]) for n in tables for k in range(0, len(designs[n]), map_points)]
    pool, mapper = _pool(processes)
    try:
        scored = list(mapper(_scores, *zip(*[(study, n, t, xs, inner) for n, xs in chunks])))
    finally:
        if pool is not None:
            pool.shutdown()
    rows, maps = [], []
    for n in tables:
        parts = [s for (m, _), s in zip(chunks, scored) if m == n]
        nom, mesh = parts[0][0], [s for part in parts[1:] for s in part]
        b, margin = search.best[n], search.margins[n]
        rows += [_row(n, "robust_optimum", b.best, b.area, b.worst, margin[0]),
                 _row(n, "nominal_optimum", nominal[n], nom.area, nom, eq14_margin_mm(study, n, nominal[n], t))]
        rows += [_row(n, "grid", s.x, s.area, s, m) for s, m in zip(search.grid[n], margin[1:])]
        maps.append(_map_frame(n, designs[n], mesh))
    return pd.DataFrame(rows, columns=ROBUST_COLUMNS), pd.concat(maps, ignore_index=True)


def run_robust(study: Study, tolerance: Tolerance, top_table, optimum_table, starts: int | None = None,
               xatol: float = XATOL_STEPS, fatol: float = FATOL_DEG2, maxfev: int | None = None,
               inner_maxfev: int | None = None,
               map_points: int | None = None, map_half_width: float = 0.025, processes: int = 1):
    """``reports/robust.csv`` (:data:`ROBUST_COLUMNS`) and the maps of its figure
    (:data:`MAP_COLUMNS`) for both tables: per table the robust optimum (from the first
    ``starts`` of ``top_table``'s designs by robust score), the nominal optimum of
    ``optimum_table`` (``reports/optimum.csv``) scored the same way, and ``top_table``'s
    designs (the study's first ``ranking.top``) by robust score.
    ``starts``, ``maxfev`` (robust scores per start), ``inner_maxfev`` (steps refining a
    box's worst sample) and ``map_points``: ``tolerance``'s where None; ``xatol``,
    ``fatol``: :func:`psr.refine.maximise`'s, in design-grid steps and deg^2 (:data:`XATOL_STEPS`).
    ``map_half_width`` (r): the maps reach this (at least two half-widths of the box)
    beyond the two optima. :func:`robust_search` then :func:`finish_robust` (the
    workflow runs them as two rules, the first beside the refinement); with
    ``processes`` > 1 the work runs in worker processes (fork) in three rounds, each job
    exactly as alone: both tables' grid designs, then every start of both tables, then
    the nominal optima and the maps' rows."""
    search = robust_search(study, tolerance, top_table, starts, xatol, fatol, maxfev, inner_maxfev, processes)
    return finish_robust(study, search, optimum_table, map_points, map_half_width, processes)


def _row(table, kind, x, area, worst: WorstCase | RobustScore, margin_mm):
    wx = worst.x if isinstance(worst, WorstCase) else worst.worst_x
    wa = worst.area if isinstance(worst, WorstCase) else worst.robust_area
    three = table == "III"
    return [table, kind, float(x[0]), float(x[1]), float(x[2]) if three else math.nan, area, wa, float(wx[0]),
            float(wx[1]), float(wx[2]) if three else math.nan, margin_mm]
