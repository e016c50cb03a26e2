"""The robust search's file, ``results/robust/robust_search.json``: between the rules
search_robust_designs (:func:`psr.robust.robust_search`) and robust_designs
(:func:`psr.robust.finish_robust`)."""

from __future__ import annotations

import dataclasses

import numpy as np

from .robust import RobustOptimum, RobustScore, RobustSearch, Tolerance, WorstCase

#: The format of the file :func:`write_search` writes and :func:`read_search` reads.
SEARCH_FORMAT = "psr-robust-search/1"


def write_search(search: RobustSearch, path) -> None:
    """``search`` as JSON (:data:`SEARCH_FORMAT`), atomically: every number as Python
    writes a float, so it reads back exactly (NaN as NaN)."""
    import json

    from .files import atomic_write

    def score(s: RobustScore):
        return {"x": list(s.x), "area": s.area, "robust_area": s.robust_area, "worst_x": list(s.worst_x),
                "feasible": s.feasible, "evaluations": s.evaluations}

    def optimum(r: RobustOptimum):
        w = r.worst
        return {"start": list(r.start), "best": list(r.best), "area": r.area, "evaluations": r.evaluations,
                "score_evaluations": r.score_evaluations,
                "worst": {"area": w.area, "x": [float(v) for v in w.x], "feasible": w.feasible,
                          "evaluations": w.evaluations}}

    doc = {"format": SEARCH_FORMAT, "tolerance": dataclasses.asdict(search.tolerance),
           "inner_maxfev": search.inner_maxfev,
           "tables": {n: {"robust_optimum": optimum(search.best[n]), "grid": [score(s) for s in search.grid[n]],
                          "eq14_margin_mm": search.margins[n]} for n in search.best}}
    atomic_write(path, json.dumps(doc, indent=1) + "\n")


def read_search(path, tolerance: Tolerance | None = None) -> RobustSearch:
    """The :class:`RobustSearch` :func:`write_search` wrote to ``path``. ValueError, naming
    the file, for another format or, where ``tolerance`` is given, a search made with
    another tolerance (the rows would mix two boxes)."""
    import json
    from pathlib import Path

    try:
        doc = json.loads(Path(path).read_text())
        if doc.get("format") != SEARCH_FORMAT:
            raise ValueError(f"not a {SEARCH_FORMAT} file (format {doc.get('format')!r})")
        t = Tolerance(**doc["tolerance"])
        best, grid = {}, {}
        for n, d in doc["tables"].items():
            o, w = d["robust_optimum"], d["robust_optimum"]["worst"]
            worst = WorstCase(w["area"], np.array(w["x"], float), w["feasible"], w["evaluations"], [])
            best[n] = RobustOptimum(n, tuple(o["start"]), tuple(o["best"]), o["area"], worst, o["evaluations"],
                                    o["score_evaluations"])
            grid[n] = [RobustScore(tuple(s["x"]), s["area"], s["robust_area"], tuple(s["worst_x"]), s["feasible"],
                                   s["evaluations"]) for s in d["grid"]]
        search = RobustSearch(t, int(doc["inner_maxfev"]), best, grid,
                              {n: list(d["eq14_margin_mm"]) for n, d in doc["tables"].items()})
    except (OSError, ValueError, KeyError, TypeError, AttributeError) as e:
        raise ValueError(f"{path}: cannot read the robust search: {e}") from None
    if tolerance is not None and t != tolerance:
        raise ValueError(f"{path}: the robust search was made with another tolerance ({t}, not {tolerance}): "
                         "run it again")
    return search
