"""The parameter study of paper Section V: score every design, rank Tables II and III.

One :func:`sweep_arm_length` call scores every platform edge for one arm length (one
Snakemake job, as the paper ran one supercomputer job per arm length); :func:`rank`
turns the concatenated tables into Tables II and III.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass
from functools import lru_cache

from typing import TYPE_CHECKING

import numpy as np

from . import workspace as ws
from .constraints import Constraints
from .design import Design
from .files import atomic_write
from .forward import solve_grid
from .workspace import SliderGrid

if TYPE_CHECKING:
    import pandas as pd

# pandas is imported where a table is made: a sweep job (one process per arm length)
# writes its rows without it, a tenth of a second sooner.

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Study:
    """The parameter study of paper Section V, as configured (:func:`psr.config.study_from_dict`
    builds it from a config)."""

    grid: SliderGrid
    arm_lengths: tuple[float, ...]
    platform_edges: tuple[float, ...]
    constraints: Constraints
    ball_joint_limit_deg: float
    mounting_angles_deg: tuple[float, ...]
    polygon: tuple[tuple[float, float], ...]
    top: int
    payload_force_stride: int = 0  # 0: no force column (study_forces.payload_force_stride)
    area_rule: str = "boundary"  # config key area: "cells" (the paper's) or "boundary" (psr.workspace.AREA_RULES)


def format_value(value: float) -> str:
    """A design value as it appears in file names and tables: ``0.825``, ``1``."""
    if not math.isfinite(value):
        raise ValueError(f"not a finite value: {value}")
    return f"{value:.6g}"


#: The paper's Table II: (area deg^2, l, d), ranks 1-6.
PAPER_TABLE_II = ((4551.9, 0.825, 1.325), (4547.1, 0.85, 1.3), (4543.1, 0.875, 1.275),
                  (4540.9, 0.9, 1.25), (4536.8, 0.925, 1.225), (4535.7, 1.05, 1.1))
#: The paper's Table III: (area deg^2, l, d, gamma deg), ranks 1-6.
PAPER_TABLE_III = ((2816.5, 0.975, 1.15, 30), (2813.9, 1.0, 1.075, 32), (2812.7, 1.0, 1.125, 30),
                   (2811.5, 0.95, 1.075, 34), (2809.2, 1.0, 1.05, 33), (2805.1, 1.0, 1.1, 31))

TOP_COLUMNS = ["table", "rank", "area_deg2", "l", "d", "gamma_deg",
               "paper_area_deg2", "paper_l", "paper_d", "paper_gamma_deg",
               # added with the boundary area (issue 16): which rule ranked, and both rules' areas
               "area_rule", "cells_area_deg2", "boundary_area_deg2"]


def ball_joint_columns(gamma_deg: float) -> tuple[str, str]:
    """Column names of the ball-joint area and pieces at one mounting angle."""
    g = format_value(gamma_deg)
    return f"bj_area_deg2_g{g}", f"bj_pieces_g{g}"


def rule_column(column: str, rule: str) -> str:
    """The column of an area column by one rule (``cells_polygon_area_deg2``): a row holds
    the study's rule's areas under the plain names and both rules' under these."""
    return f"{ws.check_rule(rule)}_{column}"


#: CPU seconds spent per stage of :func:`score_design` in this process (solver, pose,
#: areas, the rest), for the benchmarks; :func:`sweep_arm_length` logs them.
STAGE_CPU_S = {"solver": 0.0, "pose": 0.0, "areas": 0.0, "rest": 0.0, "forces": 0.0}


class _Stages:
    """Adds the CPU time between calls to ``STAGE_CPU_S[stage]``."""

    def __init__(self):
        self.t = time.process_time()

    def __call__(self, stage: str) -> None:
        t = time.process_time()
        STAGE_CPU_S[stage] += t - self.t
        self.t = t


def score_design(study: Study, l: float, d: float, every_rule: bool = True) -> dict:
    """Scores of one design: home pose, pieces, raw area and area inside the scoring
    polygon (the study's constraints: Eqs. 14 and 16), and the ball-joint area and
    pieces at every mounting angle. The areas under the plain names are by the study's
    area rule; each rule's are under :func:`rule_column` names as well (both come from
    one solve; pieces are counted on whole cells by either rule). ``every_rule`` False:
    the study's rule's :func:`rule_column` names only (the same numbers; the other rule's
    exact unions are not computed)."""
    stage = _Stages()
    design = Design(l=l, d=d, ball_joint_limit_deg=study.ball_joint_limit_deg)
    row = {"l": l, "d": d, "has_home_pose": design.has_home_pose}
    angles = study.mounting_angles_deg
    rule = study.area_rule
    rules = ws.AREA_RULES if every_rule else (ws.check_rule(rule),)
    if not design.has_home_pose:
        row.update(pieces=0, area_deg2=0.0, polygon_area_deg2=0.0)
        for g in angles:
            a, p = ball_joint_columns(g)
            row[a], row[p] = 0.0, 0
        for r in rules:
            row.update({rule_column("area_deg2", r): 0.0, rule_column("polygon_area_deg2", r): 0.0})
            row.update({rule_column(ball_joint_columns(g)[0], r): 0.0 for g in angles})
        if study.payload_force_stride:
            row["payload_force_ratio"] = math.nan
        stage("rest")
        return row
    h = study.grid.heights
    solution = solve_grid(design, h, h, study.grid.h1)
    stage("solver")
    sweep = ws.sweep(design, study.grid, solution=solution, ball_joint=True)  # every mounting angle is scored
    stage("pose")
    valid = sweep.valid(study.constraints)
    polygon = _polygon(tuple(map(tuple, study.polygon)))
    n_pieces = ws.pieces(valid)
    stage("rest")
    by_rule = {r: ws.workspace_areas(sweep, study.constraints, polygon, rule=r) for r in rules}
    cells_bj, boundary_bj, pieces = ws.mounting_angle_scores(sweep, study.constraints, angles)
    bj = {"cells": cells_bj, "boundary": boundary_bj}
    stage("areas")
    raw, inside = by_rule[rule]
    row.update(pieces=n_pieces, area_deg2=raw, polygon_area_deg2=inside)
    for k, g in enumerate(angles):
        a, p = ball_joint_columns(g)
        row[a], row[p] = float(bj[rule][k]), int(pieces[k])
    for r in rules:
        row.update({rule_column("area_deg2", r): by_rule[r][0], rule_column("polygon_area_deg2", r): by_rule[r][1]})
        row.update({rule_column(ball_joint_columns(g)[0], r): float(bj[r][k]) for k, g in enumerate(angles)})
    stage("rest")
    if study.payload_force_stride:
        row["payload_force_ratio"] = payload_force_ratio(sweep, valid & ws.inside(sweep, polygon),
                                                         study.payload_force_stride)
        stage("forces")
    return row


def polygon_areas(study: Study, l: float, d: float, polygons) -> list[float]:
    """:func:`score_design`'s ``polygon_area_deg2`` of design (l, d) under each scoring
    polygon of ``polygons`` (vertex sequences) in turn, from one solve of its grid: the
    same functions on the same inputs, so each the number one score_design per polygon
    gives (``tests/test_refine.py``), for a ninth of the polygon ensemble's solves."""
    design = Design(l=l, d=d, ball_joint_limit_deg=study.ball_joint_limit_deg)
    if not design.has_home_pose:
        return [0.0] * len(polygons)
    h = study.grid.heights
    sweep = ws.sweep(design, study.grid, solution=solve_grid(design, h, h, study.grid.h1))
    return [float(ws.workspace_areas(sweep, study.constraints, _polygon(tuple(map(tuple, vertices))),
                                     rule=study.area_rule)[1]) for vertices in polygons]


def payload_force_ratio(sweep, scored: np.ndarray, stride: int = 1) -> float:
    """The largest static belt force per unit payload weight over the scored grid points
    (every ``stride``-th height of each slider), the payload alone at the platform centre
    (:func:`psr.dynamics.payload_force_ratio`): dimensionless, scale-free. NaN where no
    point is scored."""
    from .dynamics import Masses
    from .dynamics import payload_force_ratio as ratio

    take = np.zeros_like(scored)
    take[::stride, ::stride] = True
    take &= scored
    if not take.any():
        return math.nan
    sol = sweep.solution
    payload = Masses(payload_kg=1.0, payload_com_m=(0.0, 0.0, 0.0), payload_inertia_kgm2=(0.0, 0.0, 0.0))
    return float(np.max(ratio(sweep.design, 1.0, payload, sol.heights[take], sol.corners[take].reshape(-1, 9))))


@lru_cache(maxsize=8)
def _polygon(vertices) -> "ws.shapely.Polygon":
    return ws.scoring_polygon(vertices)


def sweep_rows(study: Study, l: float) -> list[dict]:
    """Scores of every design with arm length ``l`` over the study's platform edges, one
    dict per design (the rows of :func:`sweep_arm_length`)."""
    rows = []
    before = dict(STAGE_CPU_S)
    for d in study.platform_edges:
        rows.append(score_design(study, l, d))
        log.info("l=%s d=%s area=%.1f polygon=%.1f pieces=%d", format_value(l), format_value(d),
                 rows[-1]["area_deg2"], rows[-1]["polygon_area_deg2"], rows[-1]["pieces"])
    log.info("stage_cpu_s %s", " ".join(f"{k}={STAGE_CPU_S[k] - before[k]:.4f}" for k in STAGE_CPU_S))
    return rows


def sweep_arm_length(study: Study, l: float) -> pd.DataFrame:
    """Scores of every design with arm length ``l`` over the study's platform edges."""
    import pandas as pd

    return pd.DataFrame(sweep_rows(study, l))


def write_rows_csv(rows: list[dict], path) -> None:
    """Write score rows as :func:`write_csv` writes their DataFrame, byte for byte (floats
    as ``%.10g``, NaN empty), without pandas; atomically."""
    columns = list(rows[0]) if rows else []
    floats = {c for c in columns if any(isinstance(r[c], (float, np.floating)) for r in rows)}

    def cell(value, column):
        if column in floats:
            value = float(value)
            return "" if math.isnan(value) else "%.10g" % value
        return str(value)

    lines = [",".join(columns)] + [",".join(cell(r[c], c) for c in columns) for r in rows]
    atomic_write(path, "".join(line + "\n" for line in lines))


def best_mounting_angles(table: pd.DataFrame, study: Study) -> pd.DataFrame:
    """Per design, the mounting angle with the largest one-piece ball-joint workspace.

    Adds ``bj_gamma_deg`` (NaN where no angle gives a one-piece workspace) and
    ``bj_area_deg2``. Ties go to the smaller angle.
    """
    out = table.copy()
    areas = np.column_stack([table[ball_joint_columns(g)[0]].to_numpy(float) for g in study.mounting_angles_deg])
    pieces = np.column_stack([table[ball_joint_columns(g)[1]].to_numpy(int) for g in study.mounting_angles_deg])
    areas = np.where(pieces == 1, areas, -np.inf)
    best = np.argmax(areas, axis=1)
    best_area = areas[np.arange(len(table)), best]
    ok = np.isfinite(best_area)
    out["bj_gamma_deg"] = np.where(ok, np.asarray(study.mounting_angles_deg)[best], np.nan)
    out["bj_area_deg2"] = np.where(ok, best_area, np.nan)
    return out


def rank(table: pd.DataFrame, study: Study) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Tables II and III from the concatenated sweep tables.

    Returns (top, study_table). A design enters the ranking only with a home pose and a
    one-piece workspace (Eqs. 14 and 16): disjoint designs are discarded, as in the
    paper. Table II ranks by the area inside the scoring polygon; Table III by the
    largest one-piece ball-joint area over the mounting angles, both by the study's area
    rule; ``study_table`` has every eligible design's ranks (``rank_ii``, ``rank_iii``;
    empty for the others), ``top`` the first ``study.top`` of each table with their areas
    by both rules. Ties go to the smaller l, then the smaller d.
    """
    import pandas as pd

    full = best_mounting_angles(table, study).sort_values(["l", "d"]).reset_index(drop=True)
    eligible = full["has_home_pose"] & (full["pieces"] == 1)
    key = ["l", "d"]
    # every eligible design has its ranks in study.csv; top6.csv is the first ranking.top
    t2 = full[eligible].sort_values(["polygon_area_deg2", *key], ascending=[False, True, True])
    t3 = full[eligible & full["bj_area_deg2"].notna()]
    t3 = t3.sort_values(["bj_area_deg2", *key], ascending=[False, True, True])
    full["rank_ii"] = pd.Series(dtype="Int64")
    full["rank_iii"] = pd.Series(dtype="Int64")
    full.loc[t2.index, "rank_ii"] = np.arange(1, len(t2) + 1)
    full.loc[t3.index, "rank_iii"] = np.arange(1, len(t3) + 1)
    t2, t3 = t2.head(study.top), t3.head(study.top)

    def both(r, column):
        return [float(r.get(rule_column(column, rule), np.nan)) for rule in ws.AREA_RULES]

    rows = []
    for k, (_, r) in enumerate(t2.iterrows()):
        paper = PAPER_TABLE_II[k] if k < len(PAPER_TABLE_II) else (np.nan,) * 3
        rows.append(["II", k + 1, r["polygon_area_deg2"], r["l"], r["d"], np.nan, *paper, np.nan,
                     study.area_rule, *both(r, "polygon_area_deg2")])
    for k, (_, r) in enumerate(t3.iterrows()):
        paper = PAPER_TABLE_III[k] if k < len(PAPER_TABLE_III) else (np.nan,) * 4
        rows.append(["III", k + 1, r["bj_area_deg2"], r["l"], r["d"], r["bj_gamma_deg"], *paper,
                     study.area_rule, *both(r, ball_joint_columns(r["bj_gamma_deg"])[0])])
    top = pd.DataFrame(rows, columns=TOP_COLUMNS)
    return top, full


def read_sweep_tables(paths) -> pd.DataFrame:
    """Concatenate sweep tables, refusing a table whose columns differ from the first."""
    import pandas as pd

    from .files import read_csv_table

    tables = [read_csv_table(p, "sweep table") for p in paths]
    if not tables:
        raise ValueError("no sweep tables to rank")
    columns = list(tables[0].columns)
    for p, t in zip(paths, tables):
        if list(t.columns) != columns:
            raise ValueError(f"{p}: columns differ from {paths[0]} (was it made with another config?)")
    return pd.concat(tables, ignore_index=True)


def write_csv(table: pd.DataFrame, path) -> None:
    """Write a table atomically (:func:`psr.files.atomic_write`): a failed write leaves no
    partial file behind."""
    atomic_write(path, table.to_csv(index=False, float_format="%.10g"))


def optimal_workspaces(study: Study, top: pd.DataFrame) -> dict:
    """The workspaces of the rank-1 designs of Tables II and III (paper Fig. 4).

    Returns ``{"II": (design, Workspace), "III": (design, Workspace)}`` for the tables
    that have a rank 1; the Table III design carries its best mounting angle.
    """
    out = {}
    for table, ball_joint in (("II", False), ("III", True)):
        first = top[(top["table"] == table) & (top["rank"] == 1)]
        if first.empty:
            continue
        r = first.iloc[0]
        gamma = float(r["gamma_deg"]) if ball_joint else 30.0
        design = Design(l=float(r["l"]), d=float(r["d"]), gamma_deg=gamma,
                        ball_joint_limit_deg=study.ball_joint_limit_deg)
        sweep = ws.sweep(design, study.grid)
        c = study.constraints
        valid = sweep.valid(ws.Constraints(c.eq14, c.eq15, c.eq16, ball_joint=ball_joint))
        out[table] = (design, ws.region(sweep, valid))
    return out
