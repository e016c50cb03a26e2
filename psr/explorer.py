"""The design explorer (``reports/explorer.html``): every design of the study on its
(l, d) map, and, for the design under the pointer, its workspace outline in the
roll-pitch plane, its ranks, areas and force figure.

This module computes the page's data (:func:`explorer_data`: plain dicts and lists,
ready for JSON); the page itself is presentation's, :func:`psr.plotting.explorer_html`
(plotly), written by :func:`psr.plotting.write_explorer` (the front end,
workflow/scripts/design_explorer.py, calls both).

Outlines
--------
Every design with a home pose gets two outlines: its workspace under the study's
constraints (Eqs. 14 and 16: Table II's) and its ball-joint workspace at its best
mounting angle (Table III's), each simplified to ``SIMPLIFY_DEG`` (shapely's
``simplify``) and rounded to 0.1 degree. Solving all 1,681 designs on the study's
200 x 200 grid and taking the union of their cells takes about 140 CPU s on the
machine this was written on; on an ``OUTLINE_HEIGHTS`` x ``OUTLINE_HEIGHTS`` grid, 60 x
60, about 20. So the outlines are drawn from that coarser grid, except those of the
ranked designs (``rank_ii`` / ``rank_iii``) and the paper's Table II and III designs,
which are drawn from the study's own grid; the page says which grid each outline comes
from. The areas and ranks shown are always the study's (study.csv). Worker processes
(``processes``) take one arm length at a time.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np
import shapely

from . import workspace as ws
from .study import Study
from .design import MAX_LENGTH_R, Design

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["ExplorerError", "OUTLINE_HEIGHTS", "REQUIRED_COLUMNS", "SIMPLIFY_DEG", "check_table", "design_outlines",
           "explorer_data", "outline_xy", "read_study_table"]

#: Heights per slider of the grid the outlines are drawn from (the ranked and paper
#: designs: the study's grid).
OUTLINE_HEIGHTS = 60
#: The outlines' simplification tolerance, degrees.
SIMPLIFY_DEG = 0.25
#: The columns of study.csv the page needs; ``rank_ii``, ``rank_iii`` and
#: ``payload_force_ratio`` are shown where present.
REQUIRED_COLUMNS = ("l", "d", "has_home_pose", "pieces", "polygon_area_deg2", "bj_area_deg2", "bj_gamma_deg")
OPTIONAL_COLUMNS = ("rank_ii", "rank_iii", "payload_force_ratio")


#: The range of each numeric column (where given): its description and test.
_RANGES = {
    "pieces": ("a count of at most 1000000", lambda v: v <= 1e6),
    "bj_gamma_deg": ("a mounting angle in [0, 90] degrees", lambda v: (v >= 0) & (v <= 90)),
    "polygon_area_deg2": ("an area >= 0 (deg^2)", lambda v: v >= 0),
    "bj_area_deg2": ("an area >= 0 (deg^2)", lambda v: v >= 0),
    **{rank: ("a rank 1, 2, 3, ...", lambda v: (v >= 1) & (v == np.round(v)) & (v <= 1e6))
       for rank in ("rank_ii", "rank_iii")},
}


class ExplorerError(ValueError):
    """A study table the explorer cannot show; the message names the file and column."""


def read_study_table(path) -> pd.DataFrame:
    """The study's table (``reports/study.csv``), checked by :func:`check_table`."""
    import pandas as pd

    import csv

    import io
    import os

    from .files import MAX_TABLE_BYTES, FileError, read_regular

    try:
        # one read, of a regular file (a FIFO would block, a directory is no table)
        text = read_regular(path, MAX_TABLE_BYTES, "study table").decode("utf-8-sig")
        _check_fields(path, text)
        table = pd.read_csv(io.StringIO(text), index_col=False)
    except FileError as err:
        if not os.path.lexists(path):
            raise ExplorerError(f"{path}: no such file (the study's table: snakemake reports/study.csv)") from None
        raise ExplorerError(f"{path}: not a study table: {err}") from None
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError, csv.Error, OSError) as err:
        raise ExplorerError(f"{path}: not a study table: {str(err).strip()}") from None
    return check_table(table, str(path))


def _check_fields(path, text: str) -> None:
    """Every line of a CSV file (``text``, read from ``path``) with as many fields as its
    header: pandas would take a longer row's first fields for an index and shift the
    rest, and pad a shorter one."""
    import csv
    import io

    with io.StringIO(text, newline="") as f:
        rows = csv.reader(f)
        header = next(rows, None)
        if header is not None and len(set(header)) < len(header):
            twice = sorted({h for h in header if header.count(h) > 1})
            raise ExplorerError(f"{path}, line 1: column(s) {', '.join(twice)} named twice")
        for row in rows:
            if row and header is not None and len(row) != len(header):
                raise ExplorerError(f"{path}, line {rows.line_num}: {len(row)} fields where the header has "
                                    f"{len(header)}")


def check_table(table: pd.DataFrame, source: str = "study table") -> pd.DataFrame:
    """``table`` with its columns checked and typed: every required column present, l and
    d finite and positive, ``has_home_pose`` true/false, ``pieces`` a count, the rest
    numbers (empty: NaN).
    Raises :class:`ExplorerError` naming ``source`` and the column."""
    import pandas as pd

    missing = [c for c in REQUIRED_COLUMNS if c not in table.columns]
    if missing:
        raise ExplorerError(f"{source}: missing column(s) {', '.join(missing)} (a study table made by "
                            "rank_designs has them)")
    if table.empty:
        raise ExplorerError(f"{source}: no designs (the table has no rows)")
    out = pd.DataFrame(index=table.index)
    for column in REQUIRED_COLUMNS + tuple(c for c in OPTIONAL_COLUMNS if c in table.columns):
        if column == "has_home_pose":
            values = table[column].map({True: True, False: False, "True": True, "False": False,
                                        "true": True, "false": False})
            if values.isna().any():
                row = int(np.flatnonzero(values.isna())[0])
                raise ExplorerError(f"{source}, row {row + 2}: column has_home_pose must be True or False, "
                                    f"got {table[column].iloc[row]!r}")
            out[column] = values.astype(bool)
            continue
        values = pd.to_numeric(table[column], errors="coerce")
        bad = values.isna() & table[column].notna()
        if bad.any():
            row = int(np.flatnonzero(bad)[0])
            raise ExplorerError(f"{source}, row {row + 2}: column {column} must be a number, "
                                f"got {table[column].iloc[row]!r}")
        if column == "pieces" and not (np.isfinite(values) & (values >= 0) & (values == np.round(values))).all():
            row = int(np.flatnonzero(~(np.isfinite(values) & (values >= 0) & (values == np.round(values))))[0])
            raise ExplorerError(f"{source}, row {row + 2}: column pieces must be a count (0, 1, 2, ...), "
                                f"got {table[column].iloc[row]!r}")
        if column in ("l", "d") and not (np.isfinite(values) & (values > 0) & (values <= MAX_LENGTH_R)).all():
            row = int(np.flatnonzero(~(np.isfinite(values) & (values > 0) & (values <= MAX_LENGTH_R)))[0])
            raise ExplorerError(f"{source}, row {row + 2}: column {column} must be a positive length (r) of at most "
                                f"{MAX_LENGTH_R:g}, got {table[column].iloc[row]!r}")
        # a number where given (empty: NaN, as the study writes a missing value), never infinite;
        # the Table II score is always given
        wrong = np.isinf(values) | (values.isna() if column == "polygon_area_deg2" else False)
        if wrong.any():
            row = int(np.flatnonzero(wrong)[0])
            raise ExplorerError(f"{source}, row {row + 2}: column {column} must be a finite number, "
                                f"got {table[column].iloc[row]!r}")
        # and within what the study can write: the page would draw a mounting angle of
        # 1000 deg, and show rank 2.7 as 2
        rule, ok = _RANGES.get(column, (None, None))
        if rule is not None:
            bad = values.notna() & ~ok(values)
            if bad.any():
                row = int(np.flatnonzero(bad)[0])
                raise ExplorerError(f"{source}, row {row + 2}: column {column} must be {rule}, "
                                    f"got {table[column].iloc[row]!r}")
        out[column] = values.astype(float)
    if out.duplicated(["l", "d"]).any():
        row = int(np.flatnonzero(out.duplicated(["l", "d"]))[0])
        raise ExplorerError(f"{source}, row {row + 2}: design l={out['l'].iloc[row]:g}, d={out['d'].iloc[row]:g} "
                            "is given twice")
    return out.reset_index(drop=True)


def outline_xy(geometry, tolerance_deg: float = SIMPLIFY_DEG, decimals: int = 1) -> tuple[list, list]:
    """The rings of a roll-pitch region (every piece's exterior and holes), simplified to
    ``tolerance_deg`` and rounded to ``decimals``: (roll, pitch) lists in degrees, rings
    separated by None (a break in a plotted line). Empty lists for an empty region.

    Pieces and holes smaller than ``tolerance_deg`` squared are left out: slivers of the
    folded corners that no drawing at that tolerance can show."""
    xs: list = []
    ys: list = []
    if geometry is None or geometry.is_empty:
        return xs, ys
    simple = shapely.simplify(geometry, tolerance_deg, preserve_topology=True)
    smallest = tolerance_deg**2
    for part in getattr(simple, "geoms", [simple]):
        if not isinstance(part, shapely.Polygon) or part.is_empty or part.area < smallest:
            continue
        for ring in (part.exterior, *part.interiors):
            if ring is not part.exterior and shapely.Polygon(ring).area < smallest:
                continue
            c = np.round(np.asarray(ring.coords), decimals)
            if xs:
                xs.append(None)
                ys.append(None)
            xs.extend(c[:, 0].tolist())
            ys.extend(c[:, 1].tolist())
    return xs, ys


def design_outlines(study: Study, l: float, d: float, gamma_deg: float | None, grid: ws.SliderGrid,
                    tolerance_deg: float = SIMPLIFY_DEG) -> dict:
    """One design's outlines on ``grid``: ``{"ii": (roll, pitch), "bj": (roll, pitch)}``
    (:func:`outline_xy`): the workspace under the study's constraints (Eqs. 14 and 16)
    and, where ``gamma_deg`` is given, the ball-joint workspace at that mounting angle
    (Table III's). Empty lists where the design has no home pose."""
    design = Design(l=l, d=d, ball_joint_limit_deg=study.ball_joint_limit_deg)
    empty = ([], [])
    if not design.has_home_pose:
        return {"ii": empty, "bj": empty}
    sweep = ws.sweep(design, grid)
    # ws.region settles GEOS's robustness failures on nearly degenerate folds itself
    out = {"ii": outline_xy(ws.region(sweep, sweep.valid(study.constraints)).geometry, tolerance_deg), "bj": empty}
    if gamma_deg is not None and math.isfinite(gamma_deg):
        with_bj = replace(study.constraints, ball_joint=True)
        out["bj"] = outline_xy(ws.region(sweep, sweep.valid(with_bj, gamma_deg)).geometry, tolerance_deg)
    return out


def _number(value):
    """A JSON number, or None for NaN / missing."""
    if value is None:
        return None
    value = float(value)
    return value if math.isfinite(value) else None


def _rank(row, column: str) -> int | None:
    value = _number(row[column]) if column in row.index else None
    return None if value is None else int(value)


def _status(row) -> str:
    if not row["has_home_pose"]:
        return "no_home_pose"
    if row["pieces"] == 0:
        return "no_workspace"
    return "disjoint" if row["pieces"] > 1 else "one_piece"


def _paper_designs(table: pd.DataFrame) -> list[dict]:
    from .study import PAPER_TABLE_II, PAPER_TABLE_III

    l, d = table["l"].to_numpy(), table["d"].to_numpy()
    out = []
    for name, rows in (("II", PAPER_TABLE_II), ("III", PAPER_TABLE_III)):
        for rank, r in enumerate(rows, 1):
            match = np.flatnonzero(np.isclose(l, r[1], atol=1e-9) & np.isclose(d, r[2], atol=1e-9))
            out.append({"table": name, "rank": rank, "area_deg2": r[0], "l": r[1], "d": r[2],
                        "gamma_deg": r[3] if len(r) > 3 else None,
                        "index": int(match[0]) if match.size else None})
    return out


def _outlines_of(study: Study, jobs: list) -> list[dict]:
    return [design_outlines(study, l, d, gamma, grid) for _, l, d, gamma, grid in jobs]


def _all_outlines(study: Study, jobs: list, processes: int) -> list[dict]:
    """:func:`design_outlines` of every job ``(k, l, d, gamma, grid)``, in order; over
    ``processes`` worker processes by arm length (each worker one arm length at a time)."""
    import multiprocessing

    if processes <= 1 or len(jobs) < 2 or "fork" not in multiprocessing.get_all_start_methods():
        return _outlines_of(study, jobs)
    from concurrent.futures import ProcessPoolExecutor

    by_l: dict[float, list] = {}
    for job in jobs:
        by_l.setdefault(job[1], []).append(job)
    groups = list(by_l.values())
    # fork: spawn and forkserver would run the caller's main module again in each worker
    # (a Snakemake script has no __main__ guard); the workers only read the study and call
    # the compiled library and shapely, and the parent starts no threads of its own.
    with ProcessPoolExecutor(max_workers=processes, mp_context=multiprocessing.get_context("fork")) as pool:
        results = list(pool.map(_outlines_of, [study] * len(groups), groups))
    out: dict = {}
    for group, result in zip(groups, results):
        for job, outline in zip(group, result):
            out[job[0]] = outline
    return [out[job[0]] for job in jobs]


def explorer_data(study: Study, table: pd.DataFrame, outline_heights: int = OUTLINE_HEIGHTS,
                  source: str = "study table", log=None, processes: int = 1) -> dict:
    """The explorer page's data: one record per design of ``table`` (study.csv's rows,
    checked by :func:`check_table`) with its status, areas (deg^2), best mounting angle
    (deg), ranks, force ratio and outlines (:func:`design_outlines`); the paper's Table II
    and III designs; the scoring polygon; and the grids the outlines were drawn from.

    Outlines come from an ``outline_heights`` x ``outline_heights`` slider grid (the
    study's own where it is coarser), those of the ranked and the paper's designs from
    the study's grid. ``log``: a function called with one line of timing at the end.
    ``processes``: worker processes for the outlines (by arm length; 1: in this process).
    """
    table = check_table(table, source)
    if isinstance(outline_heights, bool) or not isinstance(outline_heights, (int, np.integer)) or outline_heights < 2:
        raise ExplorerError(f"outline_heights must be an integer >= 2, got {outline_heights!r}")
    if isinstance(processes, bool) or not isinstance(processes, (int, np.integer)) or processes < 1:
        raise ExplorerError(f"processes must be an integer >= 1, got {processes!r}")
    started = time.perf_counter()
    fine = study.grid
    coarse = replace(fine, n=min(int(outline_heights), fine.n))
    paper = _paper_designs(table)
    at_study_grid = {p["index"] for p in paper if p["index"] is not None}
    for column in ("rank_ii", "rank_iii"):
        if column in table.columns:
            # study.csv ranks every eligible design; the fine outlines are the top ranks'
            ranks = np.array([_rank(row, column) or 0 for _, row in table.iterrows()])
            at_study_grid |= set(np.flatnonzero((ranks >= 1) & (ranks <= study.top)).tolist())
    has_force = "payload_force_ratio" in table.columns
    jobs = [(k, float(row["l"]), float(row["d"]), _number(row["bj_gamma_deg"]),
             fine if k in at_study_grid else coarse) for k, row in table.iterrows()]
    outlines = _all_outlines(study, jobs, processes)
    designs = []
    for k, row in table.iterrows():
        status = _status(row)
        gamma = _number(row["bj_gamma_deg"])
        grid = jobs[k][4]
        designs.append({
            "l": float(row["l"]), "d": float(row["d"]), "status": status, "pieces": int(row["pieces"]),
            "polygon_area_deg2": _number(row["polygon_area_deg2"]), "bj_area_deg2": _number(row["bj_area_deg2"]),
            "bj_gamma_deg": gamma,
            "rank_ii": _rank(row, "rank_ii"), "rank_iii": _rank(row, "rank_iii"),
            "payload_force_ratio": _number(row["payload_force_ratio"]) if has_force else None,
            "outline_heights": grid.n if status != "no_home_pose" else None,
            "ii": {"roll": outlines[k]["ii"][0], "pitch": outlines[k]["ii"][1]},
            "bj": {"roll": outlines[k]["bj"][0], "pitch": outlines[k]["bj"][1]},
        })
    elapsed = time.perf_counter() - started
    if log is not None:
        log(f"explorer: {len(designs)} designs' outlines in {elapsed:.1f} s on {processes} process(es) "
            f"({len(at_study_grid)} on the study's {fine.n} x {fine.n} grid, the rest on {coarse.n} x {coarse.n})")
    polygon = [list(v) for v in study.polygon]
    return {"designs": designs, "paper": paper, "polygon": [*polygon, polygon[0]],
            "study_heights": fine.n, "top": study.top, "outline_heights": coarse.n, "simplify_deg": SIMPLIFY_DEG,
            "force_column": has_force, "ball_joint_limit_deg": study.ball_joint_limit_deg,
            "build_s": round(elapsed, 1)}

