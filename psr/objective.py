"""The study's score of one design as the optimisers read it (psr.refine, psr.robust):
:func:`psr.study.score_design`'s numbers, only the one each search reads.

A sweep row holds every area of both area rules at every mounting angle, for the tables
and the explorer; a search asks one number per point (Table II the area inside the
scoring polygon, Table III the ball-joint area at one angle) thousands of times.
Lengths are in units of r, angles in degrees, areas in square degrees.
"""

from __future__ import annotations

import math
from functools import lru_cache

from . import workspace as ws
from .design import Design
from .forward import solve_grid
from .study import Study
from .workspace import scoring_polygon


def design_scores(study: Study, table: str, l: float, d: float, gammas_deg=(), sweeps: dict | None = None
                  ) -> list[tuple[float, bool]]:
    """The scores of design (l, d) the optimiser reads, ``[(area_deg2, feasible), ...]``:
    Table II one, the area inside the scoring polygon; Table III one per mounting angle of
    ``gammas_deg``, the ball-joint area. The same numbers as :func:`psr.study.score_design`
    (its functions on its inputs: ``tests/test_refine.py`` holds them equal), without the
    areas the score does not read: the other area rule, Table III's polygon area, any area
    of a workspace in pieces (infeasible whatever its area), and for Table II the ball
    joint's pose outputs (:func:`psr.workspace.sweep` evaluates them on first use): 1.28
    times faster for either table (``benchmarks/bench_robust.py``, 2026-12-18, wall at
    load 1-2). ``sweeps``: a dict kept between calls, (l, d) ->
    the design's solved grid (None: no home pose or a workspace in pieces), so that
    another mounting angle of a design seen takes no second solve."""
    key = (float(l), float(d))
    if sweeps is not None and key in sweeps:
        sweep = sweeps[key]
    else:
        sweep = _one_piece_sweep(study, l, d, ball_joint=table == "III")
        if sweeps is not None:
            sweeps[key] = sweep
    if sweep is None:
        return [(math.nan, False)] * (len(gammas_deg) if table == "III" else 1)
    if table == "II":
        polygon = _polygon(tuple(map(tuple, study.polygon)))
        return [(float(ws.workspace_areas(sweep, study.constraints, polygon, rule=study.area_rule)[1]), True)]
    cells_bj, boundary_bj, pieces = ws.mounting_angle_scores(sweep, study.constraints, tuple(gammas_deg))
    areas = cells_bj if study.area_rule == "cells" else boundary_bj
    return [(float(a), True) if int(p) == 1 else (math.nan, False) for a, p in zip(areas, pieces)]


def _one_piece_sweep(study: Study, l: float, d: float, ball_joint: bool):
    """The design's sweep at the study's grid, as :func:`psr.study.score_design` solves
    it (``ball_joint``: its fields evaluated with the rest, for Table III); None where it
    has no home pose or its workspace (Eqs. 14 and 16) is not one piece."""
    design = Design(l=l, d=d, ball_joint_limit_deg=study.ball_joint_limit_deg)
    if not design.has_home_pose:
        return None
    h = study.grid.heights
    sweep = ws.sweep(design, study.grid, solution=solve_grid(design, h, h, study.grid.h1), ball_joint=ball_joint)
    return sweep if ws.pieces(sweep.valid(study.constraints)) == 1 else None


@lru_cache(maxsize=8)
def _polygon(vertices):
    return scoring_polygon(vertices)
