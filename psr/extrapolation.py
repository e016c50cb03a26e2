"""Richardson extrapolation: the limit of a sequence of areas on successively finer
slider grids, the observed order of convergence and an error estimate for the limit
(:func:`richardson`). :mod:`psr.refine` uses it for the study's discretisation error;
it is plain numerics (areas and grid steps), knowing nothing of designs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: An observed order outside this range means the sequence is not in its asymptotic
#: range (or is noise): :func:`richardson` then assumes the rule's order.
ORDER_RANGE = (0.5, 3.0)


@dataclass(frozen=True)
class Extrapolation:
    """The limit of a converging sequence of areas.

    ``limit`` and ``error`` in the areas' unit; ``order`` the order observed on the
    three finest grids (NaN where none could be), ``used_order`` the one the limit was
    computed with; ``assumed`` is True where the observed order was not usable and the
    rule's assumed order was taken; ``status`` says which case applied.
    """

    limit: float
    error: float
    order: float
    used_order: float
    assumed: bool
    status: str


def observed_order(areas, steps, lo: float = 1e-3, hi: float = 20.0) -> float:
    """The order p with which three areas (coarse to fine, at grid steps ``steps``)
    fit A(h) = A* + C h^p exactly; NaN where the differences change sign or vanish
    (no such fit) or p falls outside [lo, hi]. Steps need not halve exactly."""
    from scipy.optimize import brentq

    a, h = np.asarray(areas, float), np.asarray(steps, float)
    h = h / h[0]  # the fit does not depend on the steps' scale; h^p of tiny steps would underflow
    d1, d2 = a[1] - a[0], a[2] - a[1]
    if d1 == 0 or d2 == 0 or np.sign(d1) != np.sign(d2):
        return math.nan
    ratio = d1 / d2

    def f(p):
        with np.errstate(all="ignore"):
            return (h[0] ** p - h[1] ** p) / (h[1] ** p - h[2] ** p) - ratio

    f_lo, f_hi = f(lo), f(hi)
    if not (math.isfinite(f_lo) and math.isfinite(f_hi)) or f_lo * f_hi > 0:
        return math.nan
    return float(brentq(f, lo, hi, xtol=1e-12))


def _limit(a_coarse: float, a_fine: float, h_coarse: float, h_fine: float, p: float) -> float:
    """A* of A(h) = A* + C h^p through two points."""
    c = (a_coarse - a_fine) / (h_coarse ** p - h_fine ** p)
    return a_fine - c * h_fine ** p


def richardson(areas, steps, assumed_order: float = 1.0, order_range=ORDER_RANGE) -> Extrapolation:
    """Richardson extrapolation of areas on successively finer slider grids.

    Parameters
    ----------
    areas : sequence of float, length >= 3
        The areas (deg^2), coarse to fine, e.g. at 100, 200, 400 and 800 heights per side.
    steps : sequence of float, same length
        The grid steps h (``SliderGrid.step``, units of r), strictly decreasing.
    assumed_order : float
        The order to assume where the observed one is unusable (:data:`ASSUMED_ORDER`).
    order_range : (float, float)
        Observed orders outside it are not trusted.

    Returns
    -------
    Extrapolation

    Notes
    -----
    The model is A(h) = A* + C h^p. The order p is observed on the three finest grids
    and the limit taken through the two finest with it. The error estimate for the
    limit:

    - observed p in ``order_range`` and a fourth, coarser grid whose triple (the three
      coarsest) also has an observed order in range: the larger of (a) the change in the
      limit when the finest grid is dropped and the three coarsest are used instead
      (with their own observed order): the higher-order terms the model leaves out,
      which shrink as the grid is refined, so this bounds the finer estimate's error as
      long as the sequence is in its asymptotic range; and (b) a quarter of the
      correction |A_finest - A*|: the safety factor 1.25 of Roache's grid convergence
      index for a three-grid study with an observed order, i.e. the limit is trusted to
      25 % of the distance it moved the finest area. (a) alone can be small by chance
      (two estimates agreeing), (b) alone ignores a model that does not fit: the larger
      is the error.
    - the same, but the three coarsest have no usable order (the coarsest grid is not in
      the asymptotic range): (a) with the finest triple's order, and the whole correction
      in place of its quarter.
    - observed p in range, only three grids: the correction |A_finest - A*| itself
      (nothing checks the model).
    - no usable observed order (a non-monotone sequence, vanishing differences, or p
      outside ``order_range``): the assumed order through the two finest, and an error of
      the larger of three times the correction (Roache's factor for two grids) and the
      spread of the three finest areas (the size of the noise).
    - the three finest areas equal: converged, error 0.

    With four grids or more, the error is at least the noise term: the model fitted to
    every grid by least squares at the order used, the distance of its limit from the
    one above plus three times the standard deviation of its residual. Areas on a grid
    of cells carry an irregular part (cells enter and leave the valid set one by one)
    that the two- and three-grid formulas amplify but cannot see; on synthetic
    sequences with noise of 10-50 % of the finest grid's change, the error covers the
    true limit in 85-95 % of draws (tests/test_refine.py), without it in 70-80 %.
    """
    a, h = np.asarray(areas, float), np.asarray(steps, float)
    if a.ndim != 1 or len(a) < 3 or h.shape != a.shape:
        raise ValueError(f"richardson needs at least three areas and as many steps, got {a.shape} and {h.shape}")
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(h)) and np.all(h > 0)):
        raise ValueError("richardson needs finite areas and positive finite steps")
    if not np.all(np.diff(h) < 0):
        raise ValueError(f"richardson needs strictly decreasing steps (coarse to fine), got {h.tolist()}")
    if not (math.isfinite(float(assumed_order)) and float(assumed_order) > 0):
        raise ValueError(f"richardson needs a positive assumed order, got {assumed_order!r}")
    if not (0 < order_range[0] < order_range[1] < math.inf):
        raise ValueError(f"richardson needs an order range 0 < lo < hi, got {order_range!r}")
    fine = a[-3:]
    spread = float(fine.max() - fine.min())
    if spread <= 1e-12 * max(1.0, float(np.abs(fine).max())):
        return Extrapolation(float(a[-1]), 0.0, math.nan, math.nan, False, "converged")
    p = observed_order(fine, h[-3:])
    lo, hi = order_range
    if math.isfinite(p) and lo <= p <= hi:
        limit = _limit(a[-2], a[-1], h[-2], h[-1], p)
        correction = abs(a[-1] - limit)
        if len(a) == 3:
            return Extrapolation(limit, correction, p, p, False, "observed, unchecked")
        pc = observed_order(a[-4:-1], h[-4:-1])
        confirmed = math.isfinite(pc) and lo <= pc <= hi
        coarse = _limit(a[-3], a[-2], h[-3], h[-2], pc if confirmed else p)
        error = max(abs(limit - coarse), (0.25 if confirmed else 1.0) * correction, _noise(a, h, p, limit))
        status = "observed" if confirmed else "observed, coarse grids outside the asymptotic range"
        return Extrapolation(limit, error, p, p, False, status)
    q = float(assumed_order)
    limit = _limit(a[-2], a[-1], h[-2], h[-1], q)
    error = max(3.0 * abs(a[-1] - limit), spread, _noise(a, h, q, limit) if len(a) > 3 else 0.0)
    return Extrapolation(limit, error, p, q, True, "assumed")


def _noise(a: np.ndarray, h: np.ndarray, p: float, limit: float) -> float:
    """The noise term of :func:`richardson`'s error: A = A* + C h^p fitted to every grid
    by least squares (p fixed), the distance of its A* from ``limit`` plus three times
    its residual's standard deviation (len(a) - 2 degrees of freedom)."""
    x = np.c_[np.ones(len(a)), h ** p]
    coef = np.linalg.lstsq(x, a, rcond=None)[0]
    s = math.sqrt(float(np.sum((a - x @ coef) ** 2)) / (len(a) - 2))
    return abs(float(coef[0]) - limit) + 3.0 * s
