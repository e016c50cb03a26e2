"""The study beyond its grid: a continuous optimum, the slider grid's discretisation
error, and Table II's sensitivity to its scoring polygon (issue 16).

Everything here scores designs with the study's own :func:`psr.study.score_design`, at
the study's slider grid and area rule (``study.area_rule``: ``"cells"``, the union of
the valid grid cells, first order in the grid step; ``"boundary"``, second order), so
a refined or extrapolated number is the study's number at another point or grid, never
a second model.

- :func:`psr.extrapolation.richardson`: the limit of areas on refined slider grids, the observed order of
  convergence and an error estimate for the limit.
- :func:`refine`: a bounded Nelder-Mead search from the grid's best designs, (l, d) for
  Table II and (l, d, gamma) for Table III, keeping the best point it has seen (so the
  result is never below its start), with every evaluation recorded.
- :func:`convergence`: the areas of chosen designs at several slider grids, each
  design's Richardson limit and error, and which consecutive ranks those separate.
- :func:`polygon_sensitivity`: Table II re-ranked under a seeded ensemble of scoring
  polygons whose vertices move by up to a few degrees.

Lengths are in units of r, angles in degrees, areas in square degrees.
"""

from __future__ import annotations

import dataclasses
import logging
import math
from dataclasses import dataclass, field

import numpy as np

from . import study as st
from .extrapolation import richardson
from .objective import design_scores
from .study import Study
from .workspace import scoring_polygon

log = logging.getLogger(__name__)

#: The leading order of the area's discretisation error under each area rule: the
#: union of valid cells drops the cells the constraint boundary cuts (error ~ h);
#: the boundary rule adds their valid parts (error ~ h^2).
ASSUMED_ORDER = {"cells": 1.0, "boundary": 2.0}
CONVERGENCE_COLUMNS = ["table", "l", "d", "gamma_deg", "heights", "area_deg2", "extrapolated_area_deg2",
                       "error_deg2", "rank", "paper_rank", "source", "order", "assumed_order", "pieces",
                       "best_gamma_deg", "best_area_deg2", "separated_from_next", "separated_from_first"]
OPTIMUM_COLUMNS = ["table", "l", "d", "gamma_deg", "area_deg2", "grid_l", "grid_d", "grid_gamma_deg",
                   "grid_area_deg2"]
PATH_COLUMNS = ["table", "start", "evaluation", "l", "d", "gamma_deg", "area_deg2", "feasible", "best"]
SENSITIVITY_COLUMNS = ["member", "l", "d", "nominal_rank", "rank", "area_deg2"]


# -- the settings ---------------------------------------------------------------------

@dataclass(frozen=True)
class Refine:
    """The ``refine:`` section: the optimiser, the convergence study and the polygon
    ensemble (:func:`psr.config.refine_from_dict` builds it from a config)."""

    starts: int = 5
    tolerance_steps: float = 0.02
    tolerance_deg2: float = 0.01
    max_evaluations: int = 200
    map_points: int = 21
    map_half_width_steps: float = 2.0
    convergence_heights: tuple[int, ...] = (100, 200, 400, 800)
    convergence_top: int = 10
    polygon_members: int = 8
    polygon_shift_deg: float = 2.0
    polygon_candidates: int = 40
    seed: int = 1


def with_grid(study: Study, heights: int) -> Study:
    """The study at ``heights`` slider heights per side (the same range and slider 1)."""
    return dataclasses.replace(study, grid=dataclasses.replace(study.grid, n=int(heights)))


# -- the objective --------------------------------------------------------------------

def objective(study: Study, table: str):
    """The study's own score of one design as a function of x, for the optimiser:
    Table II ``x = (l, d)`` -> the area inside the scoring polygon; Table III
    ``x = (l, d, gamma_deg)`` -> the ball-joint area at that (continuous) mounting angle.
    Returns ``(area_deg2, feasible)``: infeasible (no home pose, a workspace of more
    than one piece under Eqs. 14 and 16, or, Table III, a ball-joint workspace of more
    than one piece) has area NaN. The number is :func:`psr.study.score_design`'s
    (:func:`psr.objective.design_scores`: only the one area it needs)."""
    if table not in ("II", "III"):
        raise ValueError(f"table must be 'II' or 'III', got {table!r}")

    def score(x) -> tuple[float, bool]:
        gammas = (float(x[2]),) if table == "III" else ()
        return design_scores(study, table, float(x[0]), float(x[1]), gammas)[0]

    return score


def maximise(fn, x0, lower, upper, scale, xatol: float = 0.02, fatol: float = 0.01, maxfev: int = 200):
    """Maximise ``fn(x) -> (value, feasible)`` from ``x0`` within [lower, upper] by
    Nelder-Mead (scipy, with bounds) on the scaled variable u = (x - x0) / scale.

    The initial simplex is x0 and x0 + scale_i along each axis (toward the inside where
    that leaves the bounds): with ``scale`` a grid step, the search starts among the
    grid's neighbours and moves between them. An infeasible point counts as worse than
    any feasible one. ``xatol`` (in units of ``scale``) and ``fatol`` (of ``fn``) are
    scipy's stopping tolerances; ``maxfev`` bounds the evaluations.

    Returns ``(x_best, value_best, history)``: the best feasible point evaluated (x0's
    value if nothing beat it; NaN if nothing was feasible) and every evaluation as
    ``(x, value, feasible)`` in order.
    """
    from scipy.optimize import minimize

    x0, lower, upper, scale = (np.asarray(v, float) for v in (x0, lower, upper, scale))
    history, seen = [], {}

    def to_x(u):
        return np.clip(x0 + np.asarray(u, float) * scale, lower, upper)

    def cost(u):
        x = to_x(u)
        key = tuple(np.round(x, 12))
        if key not in seen:
            value, ok = fn(x)
            seen[key] = (value, ok)
            history.append((x, value, ok))
        value, ok = seen[key]
        # Feasible areas are >= 0, so -area <= 0 < 1: any infeasible point ranks last.
        return -value if ok else 1.0

    n = len(x0)
    simplex = np.zeros((n + 1, n))
    for i in range(n):
        step = 1.0 if x0[i] + scale[i] <= upper[i] else -1.0
        simplex[i + 1, i] = step
    bounds = list(zip((lower - x0) / scale, (upper - x0) / scale))
    minimize(cost, np.zeros(n), method="Nelder-Mead", bounds=bounds,
             options={"initial_simplex": simplex, "xatol": xatol, "fatol": fatol, "maxfev": maxfev})
    feasible = [(x, v) for x, v, ok in history if ok]
    if not feasible:
        return x0, math.nan, history
    x, v = max(feasible, key=lambda xv: xv[1])  # the first of equal values: x0 wins ties
    return x, v, history


@dataclass
class Refinement:
    """The continuous optimum of one table from several grid starts.

    ``start``/``start_area``: the grid's rank 1 (l, d[, gamma]) and its score; ``best``/
    ``best_area``: the best point any start reached (never below ``start_area``);
    ``path``: every evaluation, a DataFrame with :data:`PATH_COLUMNS`."""

    table: str
    start: tuple
    start_area: float
    best: tuple
    best_area: float
    path: object = field(repr=False)
    evaluations: int = 0


def design_bounds(study: Study, table: str):
    """(lower, upper, scale) of the search: the study's design ranges (and, Table III,
    its mounting-angle range), and one grid step of each as the scale."""
    def span(values):
        v = np.asarray(values, float)
        return v.min(), v.max(), (v[1] - v[0]) if len(v) > 1 else 0.025

    spans = [span(study.arm_lengths), span(study.platform_edges)]
    if table == "III":
        lo, hi, step = span(study.mounting_angles_deg)
        spans.append((lo, hi, step if len(study.mounting_angles_deg) > 1 else 1.0))
    lower, upper, scale = (np.array(c, float) for c in zip(*spans))
    return lower, upper, np.where(scale > 0, scale, 1.0)


def start_points(study: Study, table: str, starts) -> list[np.ndarray]:
    """The start designs of a search, clipped to the study's design ranges."""
    lower, upper, _ = design_bounds(study, table)
    return [np.clip(np.asarray(tuple(map(float, s))[:len(lower)], float), lower, upper) for s in starts]


def search_from(study: Study, table: str, x0, xatol: float = 0.02, fatol: float = 0.01, maxfev: int = 200):
    """One start's :func:`maximise` of the study's own score: ``(x_best, value_best,
    history)``. A function of its arguments alone, so starts can run in any process."""
    lower, upper, scale = design_bounds(study, table)
    return maximise(objective(study, table), x0, lower, upper, scale, xatol, fatol, maxfev)


def refine(study: Study, table: str, starts, xatol: float = 0.02, fatol: float = 0.01,
           maxfev: int = 200, searches=None) -> Refinement:
    """Refine Table ``table``'s optimum beyond the design grid.

    ``starts``: grid designs to start from, best first (rank 1 first): (l, d) for
    Table II, (l, d, gamma_deg) for Table III. Each start runs :func:`maximise` on the
    study's own score (:func:`objective`) within the study's design ranges. The rank-1
    start is scored again here, so the grid optimum and the refined one are the same
    score at two points: the result is never below it. ``searches``: the starts'
    :func:`search_from` results when they were run elsewhere (in worker processes), in
    the order of ``starts``.
    """
    import pandas as pd

    starts = [tuple(map(float, s)) for s in starts]
    if not starts:
        raise ValueError(f"Table {table}: no start designs to refine")
    points = start_points(study, table, starts)
    if searches is None:
        searches = [search_from(study, table, x0, xatol, fatol, maxfev) for x0 in points]
    rows, best, best_area, start_area = [], None, -math.inf, math.nan
    for k, (x0, (x, v, history)) in enumerate(zip(points, searches)):
        if k == 0:
            start_area = history[0][1]
            if not history[0][2]:
                raise ValueError(f"Table {table}: the rank-1 start {tuple(x0)} is not feasible at the study's grid")
        running = -math.inf
        for j, (xe, ve, ok) in enumerate(history):
            improved = ok and ve > running
            running = ve if improved else running
            rows.append({"table": table, "start": k, "evaluation": j, "l": xe[0], "d": xe[1],
                         "gamma_deg": xe[2] if len(xe) > 2 else math.nan, "area_deg2": ve, "feasible": ok,
                         "best": improved})
        if math.isfinite(v) and v > best_area:
            best, best_area = tuple(float(c) for c in x), float(v)
        log.info("Table %s start %d %s: %.4f -> %s %.4f (%d evaluations)", table, k, tuple(x0), history[0][1],
                 tuple(np.round(x, 5)), v, len(history))
    n = len(points[0])
    if not best_area >= start_area:  # cannot happen: the rank-1 start is among the points seen
        best, best_area = tuple(starts[0][:n]), start_area
    path = pd.DataFrame(rows, columns=PATH_COLUMNS)
    return Refinement(table, tuple(starts[0][:n]), float(start_area), best, best_area, path, len(rows))


def map_points(study: Study, table: str, centre, half_width, points: int = 21, include=()) -> list[tuple]:
    """The designs of :func:`objective_map`'s mesh, l-major."""
    lower, upper, _ = design_bounds(study, table)
    pts = np.array([centre[:2], *[p[:2] for p in include]], float)
    lo, hi = pts.min(axis=0) - half_width, pts.max(axis=0) + half_width
    ls = np.linspace(max(lower[0], lo[0]), min(upper[0], hi[0]), points)
    ds = np.linspace(max(lower[1], lo[1]), min(upper[1], hi[1]), points)
    g = float(centre[2]) if table == "III" else math.nan
    return [(float(l), float(d), g) if table == "III" else (float(l), float(d)) for l in ls for d in ds]


def scores_of(study: Study, table: str, designs) -> list[float]:
    """The study's score of each design (NaN where infeasible). A function of its
    arguments alone, so a mesh can be scored in pieces in any process."""
    fn = objective(study, table)
    return [fn(x)[0] for x in designs]


def objective_map(study: Study, table: str, centre, half_width, points: int = 21, include=(), scores=None):
    """The objective on a ``points`` x ``points`` mesh of (l, d) around ``centre``
    ((l, d) or (l, d, gamma); Table III at that gamma), ``half_width`` (units of r) to
    each side of the box holding ``centre`` and the (l, d) points of ``include`` (e.g.
    the grid optimum), clipped to the study's design ranges: a DataFrame l, d,
    gamma_deg, area_deg2 (NaN where infeasible). ``scores``: the mesh's
    :func:`scores_of` when they were computed elsewhere."""
    import pandas as pd

    designs = map_points(study, table, centre, half_width, points, include)
    if scores is None:
        scores = scores_of(study, table, designs)
    return pd.DataFrame([{"table": table, "l": x[0], "d": x[1], "gamma_deg": x[2] if len(x) > 2 else math.nan,
                          "area_deg2": a} for x, a in zip(designs, scores)])


def optimum_table(results):
    """``reports/optimum.csv``: one row per :class:`Refinement`, the continuous optimum
    beside the grid optimum it started from (:data:`OPTIMUM_COLUMNS`)."""
    import pandas as pd

    rows = []
    for r in results:
        g = r.best[2] if len(r.best) > 2 else math.nan
        g0 = r.start[2] if len(r.start) > 2 else math.nan
        rows.append([r.table, r.best[0], r.best[1], g, r.best_area, r.start[0], r.start[1], g0, r.start_area])
    return pd.DataFrame(rows, columns=OPTIMUM_COLUMNS)


def ranked(table, study: Study, top: int):
    """The study's Tables II and III to ``top`` ranks (:func:`psr.study.rank`), from the
    concatenated sweep tables (or ``reports/study.csv``)."""
    top_table, _ = st.rank(table, dataclasses.replace(study, top=int(top)))
    return top_table


def starts_of(top_table, table: str, count: int) -> list[tuple]:
    """The first ``count`` ranks of ``table`` as optimiser starts."""
    t = top_table[top_table["table"] == table].sort_values("rank").head(count)
    cols = ["l", "d"] + (["gamma_deg"] if table == "III" else [])
    return [tuple(map(float, r)) for r in t[cols].to_numpy()]


# -- discretisation error -------------------------------------------------------------

def convergence_designs(top_table, count: int = 10):
    """The designs of the convergence study: the first ``count`` ranks of each table and
    the paper's twelve (:data:`psr.study.PAPER_TABLE_II`, ``PAPER_TABLE_III``), one row
    per design and table: table, l, d, gamma_deg, rank (ours, or NaN), paper_rank (or NaN),
    source (``study``, ``paper`` or ``study+paper``)."""
    import pandas as pd

    rows = {}
    for _, r in top_table[top_table["rank"] <= count].iterrows():
        g = float(r["gamma_deg"]) if r["table"] == "III" else math.nan
        key = (r["table"], round(float(r["l"]), 9), round(float(r["d"]), 9), None if math.isnan(g) else round(g, 9))
        rows[key] = {"table": r["table"], "l": float(r["l"]), "d": float(r["d"]), "gamma_deg": g,
                     "rank": int(r["rank"]), "paper_rank": math.nan}
    paper = [("II", k + 1, l, d, None) for k, (_, l, d) in enumerate(st.PAPER_TABLE_II)]
    paper += [("III", k + 1, l, d, g) for k, (_, l, d, g) in enumerate(st.PAPER_TABLE_III)]
    for table, k, l, d, g in paper:
        key = (table, round(l, 9), round(d, 9), None if g is None else round(float(g), 9))
        row = rows.setdefault(key, {"table": table, "l": l, "d": d,
                                    "gamma_deg": math.nan if g is None else float(g), "rank": math.nan,
                                    "paper_rank": math.nan})
        row["paper_rank"] = k
    out = pd.DataFrame(list(rows.values()))
    out["source"] = np.where(out["rank"].notna() & out["paper_rank"].notna(), "study+paper",
                             np.where(out["rank"].notna(), "study", "paper"))
    return out.sort_values(["table", "rank", "paper_rank"]).reset_index(drop=True)


def score_grids(study: Study, designs, heights) -> dict:
    """``score_design`` of every (l, d) of ``designs`` at each slider grid of ``heights``
    per side (by the study's area rule alone), every study mounting angle and every
    design's own gamma scored:
    ``{(heights, l, d): row}``. One grid solve per design and grid serves both tables."""
    gammas = set(float(g) for g in study.mounting_angles_deg)
    gammas |= {float(g) for g in designs["gamma_deg"] if math.isfinite(g)}
    out = {}
    pairs = sorted({(float(l), float(d)) for l, d in zip(designs["l"], designs["d"])})
    for n in heights:
        s = dataclasses.replace(with_grid(study, n), mounting_angles_deg=tuple(sorted(gammas)))
        for l, d in pairs:
            out[(int(n), l, d)] = st.score_design(s, l, d, every_rule=False)  # convergence reads the study's rule
    return out


def convergence(study: Study, designs, heights, scores: dict | None = None):
    """The convergence table (``reports/convergence.csv``, :data:`CONVERGENCE_COLUMNS`):
    per design of ``designs`` (:func:`convergence_designs`) and slider grid of
    ``heights`` per side, the design's score at that grid (Table II inside the polygon,
    Table III the ball-joint area at its gamma, with its pieces), its Richardson limit and
    error over all grids (:func:`richardson`, the study's area rule's assumed order),
    the best mounting angle at that grid (where it moves), and whether its limit is
    separated from the next rank's and from rank 1's by more than the two errors summed
    (the errors of neighbouring designs share their cause, so they are added, not
    combined in quadrature)."""
    import pandas as pd

    heights = sorted(int(n) for n in heights)
    from .validation import check_value

    # the config's rule for code callers too: on 2-4 heights no cell is whole, and the
    # "converged" area was 0 +- 0
    for n in heights:
        problem = check_value("properties/refine/properties/convergence_heights/items", n)
        if problem:
            raise ValueError(f"convergence heights: each {problem}")
    scores = score_grids(study, designs, heights) if scores is None else scores
    steps = [with_grid(study, n).grid.step for n in heights]
    q = ASSUMED_ORDER[study.area_rule]
    angles = [float(g) for g in study.mounting_angles_deg]
    rows, limits = [], []
    for _, dsg in designs.iterrows():
        l, d, g = float(dsg["l"]), float(dsg["d"]), float(dsg["gamma_deg"])
        per = []
        for n in heights:
            row = scores[(n, l, d)]
            if dsg["table"] == "II":
                area, pieces, best_g, best_a = float(row["polygon_area_deg2"]), int(row["pieces"]), math.nan, math.nan
            else:
                a, p = st.ball_joint_columns(g)
                area, pieces = float(row[a]), int(row[p])
                ok = [(float(row[st.ball_joint_columns(x)[0]]), -x) for x in angles
                      if row[st.ball_joint_columns(x)[1]] == 1]
                best_a, best_g = (max(ok)[0], -max(ok)[1]) if ok else (math.nan, math.nan)
            per.append((n, area, pieces, best_g, best_a))
        ex = richardson([p[1] for p in per], steps, q)
        limits.append(ex)
        for n, area, pieces, best_g, best_a in per:
            rows.append({"table": dsg["table"], "l": l, "d": d, "gamma_deg": g, "heights": n, "area_deg2": area,
                         "extrapolated_area_deg2": ex.limit, "error_deg2": ex.error, "rank": dsg["rank"],
                         "paper_rank": dsg["paper_rank"], "source": dsg["source"], "order": ex.order,
                         "assumed_order": ex.assumed, "pieces": pieces, "best_gamma_deg": best_g,
                         "best_area_deg2": best_a})
    out = pd.DataFrame(rows)
    out["rank"] = out["rank"].astype("Int64")
    out["paper_rank"] = out["paper_rank"].astype("Int64")
    sep = separations(out)
    nxt = {(t, k): s for t, k, s in zip(sep["table"], sep["rank"], sep["separated_from_next"])}
    first = {(t, k): s for t, k, s in zip(sep["table"], sep["rank"], sep["separated_from_first"])}
    keys = list(zip(out["table"], out["rank"]))
    out["separated_from_next"] = [None if pd.isna(k) else nxt.get((t, k)) for t, k in keys]
    out["separated_from_first"] = [None if pd.isna(k) else first.get((t, k)) for t, k in keys]
    return out[CONVERGENCE_COLUMNS]


def separations(conv, by: str = "rank"):
    """Per table and rank (``by``: ``rank``, ours, or ``paper_rank``), the design's
    limit and error, and whether its limit differs from the next rank's, and from rank
    1's, by more than the sum of the two errors: a DataFrame table, rank, l, d,
    gamma_deg, limit_deg2, error_deg2, next_difference_deg2, separated_from_next,
    separated_from_first (the last rank's separated_from_next is None)."""
    import pandas as pd

    designs = conv.dropna(subset=[by]).drop_duplicates(["table", by])
    rows = []
    for table, t in designs.groupby("table"):
        t = t.sort_values(by)
        lim, err = t["extrapolated_area_deg2"].to_numpy(float), t["error_deg2"].to_numpy(float)
        for i, (_, r) in enumerate(t.iterrows()):
            nd = lim[i] - lim[i + 1] if i + 1 < len(t) else math.nan
            rows.append({"table": table, "rank": int(r[by]), "l": r["l"], "d": r["d"], "gamma_deg": r["gamma_deg"],
                         "limit_deg2": lim[i], "error_deg2": err[i], "next_difference_deg2": nd,
                         "separated_from_next": (bool(abs(nd) > err[i] + err[i + 1]) if i + 1 < len(t) else None),
                         "separated_from_first": (bool(abs(lim[0] - lim[i]) > err[0] + err[i]) if i else None)})
    return pd.DataFrame(rows, columns=["table", "rank", "l", "d", "gamma_deg", "limit_deg2", "error_deg2",
                                       "next_difference_deg2", "separated_from_next", "separated_from_first"])


# -- the scoring polygon --------------------------------------------------------------

def polygon_ensemble(vertices, members: int, shift_deg: float, seed: int) -> list[tuple]:
    """``members`` scoring polygons, each vertex of ``vertices`` moved by a random
    vector of length up to ``shift_deg`` degrees (uniform over the disc, independently
    per vertex and member; numpy's default generator seeded with ``seed``). A draw that
    would make the polygon cross itself is drawn again, a thousand times per member at
    most (a thin polygon of many vertices under a large shift could otherwise draw for
    ever): then ValueError, naming the key."""
    rng = np.random.default_rng(seed)
    v = np.asarray(vertices, float)
    out = []
    draws = 0
    while len(out) < members:
        draws += 1
        if draws > 1000 * members:
            raise ValueError(f"refine.polygon_shift_deg: moving the scoring polygon's vertices by up to {shift_deg:g} "
                             f"deg gave only {len(out)} of {members} valid polygons in {draws - 1} draws (the others "
                             "cross themselves): use a smaller shift")
        r = shift_deg * np.sqrt(rng.random(len(v)))
        a = 2 * np.pi * rng.random(len(v))
        moved = v + np.c_[r * np.cos(a), r * np.sin(a)]
        try:
            scoring_polygon(moved)
        except Exception:  # noqa: BLE001 (an invalid polygon: draw again)
            continue
        out.append(tuple(map(tuple, moved)))
    return out


def polygon_sensitivity(study: Study, candidates, members: int, shift_deg: float, seed: int):
    """Table II re-ranked under each polygon of :func:`polygon_ensemble`.

    ``candidates``: the designs to re-score, (l, d) rows in their nominal Table II
    order (e.g. the first 40 ranks): eligibility (home pose, one piece) does not depend
    on the polygon, only the score does, so a design far below the top cannot enter it
    unless the ensemble moves areas by more than the gap (the caller states how many).
    Returns ``(table, vertices)``: ``table`` with :data:`SENSITIVITY_COLUMNS`, one row per
    member (0 = the study's own polygon) and candidate, ``rank`` its rank among the
    candidates under that member's polygon; ``vertices`` member, vertex, roll_deg,
    pitch_deg."""
    import pandas as pd

    polygons = [tuple(map(tuple, study.polygon))] + polygon_ensemble(study.polygon, members, shift_deg, seed)
    rows = []
    cand = [(float(l), float(d)) for l, d in candidates]
    by_design = [st.polygon_areas(study, l, d, polygons) for l, d in cand]  # one solve per design
    for m in range(len(polygons)):
        areas = [a[m] for a in by_design]
        order = sorted(range(len(cand)), key=lambda i: (-areas[i], cand[i]))
        rank = {i: k + 1 for k, i in enumerate(order)}
        for i, (l, d) in enumerate(cand):
            rows.append({"member": m, "l": l, "d": d, "nominal_rank": i + 1, "rank": rank[i], "area_deg2": areas[i]})
    vertices = pd.DataFrame([{"member": m, "vertex": k, "roll_deg": x, "pitch_deg": y}
                             for m, poly in enumerate(polygons) for k, (x, y) in enumerate(poly)])
    return pd.DataFrame(rows, columns=SENSITIVITY_COLUMNS), vertices


def survivors(sensitivity, top: int = 6):
    """Per nominal rank 1..``top``: its design, its worst and best rank over the members,
    whether it holds its rank in every member and whether it stays in the top ``top``
    in every member (a DataFrame)."""
    import pandas as pd

    rows = []
    for k in range(1, top + 1):
        t = sensitivity[sensitivity["nominal_rank"] == k]
        if t.empty:
            continue
        rows.append({"nominal_rank": k, "l": t["l"].iloc[0], "d": t["d"].iloc[0], "best_rank": int(t["rank"].min()),
                     "worst_rank": int(t["rank"].max()), "holds_rank": bool((t["rank"] == k).all()),
                     "stays_in_top": bool((t["rank"] <= top).all())})
    return pd.DataFrame(rows)


# -- the workflow's steps (thin scripts call these; so does the benchmark) ------------

def run_optimum(study: Study, settings, sweep_table, processes: int = 1):
    """Both refinements from the sweep tables: ``(optimum, path, maps)``, the
    ``reports/optimum.csv`` table, every evaluation (:data:`PATH_COLUMNS`) and the
    objective maps around each optimum (:func:`objective_map`), concatenated.
    ``settings`` a :class:`Refine`.

    With ``processes`` > 1 the work is shared by that many worker processes: first every
    start of both tables (each start's search is the same as alone: its own evaluations
    in its own order), then the two maps' meshes in pieces. The tables are then the
    same, bit for bit, as one process makes them."""
    import multiprocessing

    import pandas as pd

    top = ranked(sweep_table, study, settings.starts)
    tables = ("II", "III")
    starts = {t: starts_of(top, t, settings.starts) for t in tables}
    tol = (settings.tolerance_steps, settings.tolerance_deg2, settings.max_evaluations)
    if processes > 1 and "fork" in multiprocessing.get_all_start_methods():
        from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

        # fork, as psr.explorer's workers: a Snakemake script has no __main__ guard to rerun
        with ProcessPoolExecutor(max_workers=processes, mp_context=multiprocessing.get_context("fork")) as pool:
            # Table III's searches first: they are the longest
            pending = {t: [pool.submit(search_from, study, t, x0, *tol) for x0 in start_points(study, t, starts[t])]
                       for t in reversed(tables)}
            # a table's map is queued as soon as its own starts are done, behind the other
            # table's starts: no worker waits for the slowest start of both tables
            done, pieces = {}, {}
            while len(done) < len(tables):
                wait([f for t in tables for f in pending[t] if not f.done()], return_when=FIRST_COMPLETED)
                for t in tables:
                    if t not in done and all(f.done() for f in pending[t]):
                        r = done[t] = refine(study, t, starts[t], *tol, searches=[f.result() for f in pending[t]])
                        mesh = map_points(study, t, r.best, _map_half_width(study, settings, t), settings.map_points,
                                          include=[r.start])
                        pieces[t] = [pool.submit(scores_of, study, t, part) for part in _pieces(mesh, 4 * processes)]
            results = [done[t] for t in tables]
            scores = [[a for f in pieces[t] for a in f.result()] for t in tables]
    else:
        results = [refine(study, t, starts[t], *tol) for t in tables]
        scores = [None] * len(results)
    maps = [objective_map(study, r.table, r.best, _map_half_width(study, settings, r.table), settings.map_points,
                          include=[r.start], scores=sc) for r, sc in zip(results, scores)]
    paths = pd.concat([r.path for r in results], ignore_index=True)
    return optimum_table(results), paths, pd.concat(maps, ignore_index=True)


def _map_half_width(study: Study, settings, table: str) -> float:
    """The objective map's half-width: ``settings.map_half_width_steps`` design-grid steps."""
    _, _, scale = design_bounds(study, table)
    return settings.map_half_width_steps * float(max(scale[0], scale[1]))


def _pieces(items: list, count: int) -> list[list]:
    """``items`` in at most ``count`` consecutive pieces of nearly equal length."""
    bounds = np.linspace(0, len(items), min(count, len(items)) + 1).round().astype(int)
    return [items[a:b] for a, b in zip(bounds[:-1], bounds[1:]) if b > a]


def run_convergence(study: Study, settings, sweep_table):
    """The convergence table of the first ``settings.convergence_top`` ranks of each
    table and the paper's twelve, at ``settings.convergence_heights``."""
    designs = convergence_designs(ranked(sweep_table, study, settings.convergence_top), settings.convergence_top)
    return convergence(study, designs, settings.convergence_heights)


def run_sensitivity(study: Study, settings, sweep_table):
    """:func:`polygon_sensitivity` of Table II's first ``settings.polygon_candidates``
    designs: ``(table, vertices)``."""
    top = ranked(sweep_table, study, settings.polygon_candidates)
    cand = top[top["table"] == "II"].sort_values("rank")[["l", "d"]].to_numpy(float)
    return polygon_sensitivity(study, cand, settings.polygon_members, settings.polygon_shift_deg, settings.seed)


def deepest_entrant(sensitivity, top: int = 6) -> int:
    """The deepest nominal rank that enters any member's first ``top`` ranks: far above
    the number of candidates re-scored, the candidates were enough."""
    t = sensitivity[sensitivity["rank"] <= top]
    return int(t["nominal_rank"].max()) if len(t) else 0
