"""The cells' images and the area engine on shapely: the union of the grid cells' images
(the path psr takes without a C compiler, and the region's geometry; the compiled engine
is ``psr/_geometry.c``, the method is in :mod:`psr.workspace`'s docstring).

What :mod:`psr.workspace` builds on (public): :class:`Cells`, the images of a grid's
cells (:func:`cell_images`, each cell's :func:`corner` values, :func:`cell_mask`); the
cells as polygons (:func:`cell_polygons`) and their exact union by parts
(:func:`cell_union`, the area inside a polygon :func:`area_inside`); the boundary rule's
valid parts of cut cells (:func:`valid_parts`, as polygons :func:`part_polygons`), its
cells (:func:`boundary_cells`) and areas (:func:`boundary_rule_areas`); the scoring
polygon (:func:`scoring_polygon`). Functions of the cells and masks they are given,
nothing else; the rest (the tiled union, GEOS's robustness fallbacks) is private.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import shapely

from . import compiled
from .constraints import WorkspaceError

#: Corner k = 0..3 of cell (i, j) is grid point (i + di, j + dj): counter-clockwise in grid order.
_CORNERS = ((0, 0), (1, 0), (1, 1), (0, 1))


@dataclass(frozen=True, eq=False)
class Cells:
    """The images of the cells of an (n, n) grid of (roll, pitch) points in degrees,
    computed once per sweep (:func:`cell_images`); cell (i, j) has corners (i, j),
    (i + 1, j), (i + 1, j + 1), (i, j + 1), counter-clockwise in grid order."""

    roll: np.ndarray  # (n, n) the grid's images
    pitch: np.ndarray
    area: np.ndarray  # (n-1, n-1) absolute image areas
    regular: np.ndarray  # (n-1, n-1) convex with the orientation of the sheet through home
    reversed: np.ndarray  # (n-1, n-1) convex with the other orientation
    lower: np.ndarray  # (2, n-1, n-1) bounding box: lowest roll, pitch
    upper: np.ndarray
    orientation: float  # +1 or -1: the sign of the signed area of the sheet through home

    @cached_property
    def x(self) -> np.ndarray:
        """(4, n-1, n-1) roll of corner k of each cell."""
        return np.stack([corner(self.roll, k) for k in range(4)])

    @cached_property
    def y(self) -> np.ndarray:
        """(4, n-1, n-1) pitch of corner k of each cell."""
        return np.stack([corner(self.pitch, k) for k in range(4)])

    @cached_property
    def kind(self) -> np.ndarray:
        """(n-1, n-1) int8: 1 regular, -1 reversed, 0 neither (the compiled area's input)."""
        return self.regular.astype(np.int8) - self.reversed.astype(np.int8)

    def quads(self, mask: np.ndarray) -> np.ndarray:
        """Corners of the masked cells, (k, 4, 2)."""
        i, j = np.nonzero(mask)
        return np.stack([np.stack([self.roll[i + di, j + dj], self.pitch[i + di, j + dj]], axis=-1)
                         for di, dj in _CORNERS], axis=1)


def corner(values: np.ndarray, k: int) -> np.ndarray:
    """The values of an (n, n) grid at corner k = 0..3 of every cell, (n-1, n-1)."""
    di, dj = _CORNERS[k]
    n = values.shape[0]
    return values[di: n - 1 + di, dj: n - 1 + dj]


def cell_mask(valid: np.ndarray) -> np.ndarray:
    """Cells whose four corners are valid, (n-1, n-1)."""
    return valid[:-1, :-1] & valid[1:, :-1] & valid[1:, 1:] & valid[:-1, 1:]


def cell_images(r: np.ndarray, p: np.ndarray, home: tuple[int, int]) -> Cells:
    """The images of the cells of a grid of (roll, pitch) points in degrees, ``r`` and
    ``p`` (n, n) each; the sheet's orientation is that of cell ``home`` (where it has an
    area). Compiled where a C compiler is there (``psr/_geometry.c``), else numpy."""
    i0, j0 = home
    lib = compiled.library()
    if lib is not None:
        n = r.shape[0]
        area = np.empty((n - 1, n - 1))
        kind = np.empty((n - 1, n - 1), np.int8)
        lower, upper = np.empty((2, n - 1, n - 1)), np.empty((2, n - 1, n - 1))
        orientation = lib.psr_cells(n, np.ascontiguousarray(r), np.ascontiguousarray(p), i0 * (n - 1) + j0,
                                    area, kind, lower, upper)
        return Cells(r, p, area, kind == 1, kind == -1, lower, upper, orientation)
    # Corners k = 0..3 of every cell, counter-clockwise in grid order; 2-D arrays
    # throughout (strided reductions over a corner axis cost ten times more).
    xs = [corner(r, k) for k in range(4)]
    ys = [corner(p, k) for k in range(4)]
    ex = [xs[(k + 1) % 4] - xs[k] for k in range(4)]
    ey = [ys[(k + 1) % 4] - ys[k] for k in range(4)]
    turns = [ex[k] * ey[(k + 1) % 4] - ey[k] * ex[(k + 1) % 4] for k in range(4)]
    signed = 0.5 * sum(xs[k] * ys[(k + 1) % 4] - xs[(k + 1) % 4] * ys[k] for k in range(4))
    home = signed[i0, j0]
    with np.errstate(invalid="ignore"):
        if np.isfinite(home) and home != 0:
            orientation = 1.0 if home > 0 else -1.0
        else:
            orientation = 1.0 if np.sum(signed > 0) >= np.sum(signed < 0) else -1.0
        regular = reversed_ = np.ones_like(signed, bool)
        for t in turns:
            regular = regular & (t * orientation > 0)
            reversed_ = reversed_ & (t * orientation < 0)
    x, y = np.stack(xs), np.stack(ys)
    lower = np.stack([x.min(axis=0), y.min(axis=0)])
    upper = np.stack([x.max(axis=0), y.max(axis=0)])
    return Cells(r, p, np.abs(signed), regular, reversed_, lower, upper, orientation)


def cell_polygons(cells: Cells, mask: np.ndarray) -> np.ndarray:
    """The images of the cells in ``mask`` ((n-1, n-1) bool) as an array of valid shapely
    polygons (their plain union is the reference the exact areas are tested against):
    regular cells as quadrilaterals, folded ones as the two triangles (p0, p1, p2) and
    (p0, p2, p3), since a twisted quadrilateral is not a valid polygon (the same two
    triangles make up a regular cell)."""
    regular = mask & cells.regular
    folded = cells.quads(mask & ~cells.regular)
    tri = np.concatenate([folded[:, [0, 1, 2]], folded[:, [0, 2, 3]]])
    x, y = tri[..., 0], tri[..., 1]
    doubled = np.abs(x[:, 0] * (y[:, 1] - y[:, 2]) + x[:, 1] * (y[:, 2] - y[:, 0]) + x[:, 2] * (y[:, 0] - y[:, 1]))
    tri = tri[doubled > 0]
    return np.concatenate([shapely.polygons(cells.quads(regular)), shapely.polygons(tri)])


def _tiled_union(cells: Cells, mask: np.ndarray):
    """Union of convex cells of one orientation.

    Where they tile the plane edge to edge, their coverage union is exact and far cheaper
    than a general union; it is then a valid geometry with the sum of their areas, and
    anything else means an overlap (a sheet that folds twice). Then the block is halved
    along its longer side in the grid and each half tried again, so that only the small
    blocks holding an overlap take the general union.
    """
    rows, cols = np.nonzero(mask)
    polys = shapely.polygons(cells.quads(mask))
    try:
        tiled = shapely.coverage_union_all(polys)
        if tiled.is_valid and math.isclose(tiled.area, cells.area[mask].sum(), rel_tol=1e-12):
            return tiled
    except shapely.errors.GEOSException:
        pass
    if len(polys) <= 64:
        return shapely.union_all(polys)
    halves = []
    if rows.max() - rows.min() >= cols.max() - cols.min():
        cut = (rows.min() + rows.max()) // 2
        split = np.zeros_like(mask)
        split[: cut + 1] = True
    else:
        cut = (cols.min() + cols.max()) // 2
        split = np.zeros_like(mask)
        split[:, : cut + 1] = True
    for half in (mask & split, mask & ~split):
        if half.any():
            halves.append(_tiled_union(cells, half))
    return _union_parts(halves)


def _intersection(a, b):
    """a n b; where GEOS finds the two "non-noded" (edges that cross within rounding),
    the same with both snapped to 1e-9 degrees."""
    try:
        return shapely.intersection(a, b)
    except shapely.errors.GEOSException:
        return shapely.intersection(a, b, grid_size=1e-9)


def _union_parts(parts):
    if len(parts) == 1:
        return parts[0]
    try:
        return shapely.union_all(parts)
    except shapely.errors.GEOSException:
        # Parts meet along shared edges that GEOS can find "non-noded"; snapping to 1e-9
        # degrees settles it, at twice the cost, so only where needed.
        return shapely.union_all(parts, grid_size=1e-9)


def cell_union(cells: Cells, mask: np.ndarray):
    """Exact union of the images of the cells in ``mask`` ((n-1, n-1) bool), a shapely
    geometry in degrees: convex cells by orientation and edge-connected group (a
    coverage union each, split where a pleat overlaps itself), twisted cells as triangles."""
    from scipy import ndimage  # only this path needs it (scipy's import is a fifth of a second)

    parts = []
    for convex in (mask & cells.regular, mask & cells.reversed):
        labels, count = ndimage.label(convex)
        parts += [_tiled_union(cells, labels == k) for k in range(1, count + 1)]
    twisted = mask & ~cells.regular & ~cells.reversed
    if twisted.any():
        parts.append(shapely.union_all(cell_polygons(cells, twisted)))
    return _union_parts(parts)


def _crossing(a, b, k):
    """The crossing of margin k on the edge (a, b) of a clipped polygon; vertices are
    (roll, pitch, margins). From the edge's ends in a fixed order, as psr/_geometry.c does."""
    if (b[0], b[1]) < (a[0], a[1]):
        a, b = b, a
    s = a[2][k] / (a[2][k] - b[2][k])
    m = [ma + s * (mb - ma) for ma, mb in zip(a[2], b[2])]
    m[k] = 0.0
    return (a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1]), m)


def valid_parts(cells: Cells, margin: np.ndarray, cut: np.ndarray) -> list[np.ndarray]:
    """The valid parts of the cut cells, each a (k, 2) array of (roll, pitch) vertices,
    counter-clockwise: on each triangle (p0 p1 p2), (p0 p2 p3) of a cell, the image clipped
    by every margin taken linear on it (the method of psr/_geometry.c's valid_part, written
    again here for the path without a compiler and as the tests' second implementation)."""
    parts = []
    for i, j in zip(*np.nonzero(cut)):
        corners = [(i + di, j + dj) for di, dj in _CORNERS]
        verts = [(float(cells.roll[p]), float(cells.pitch[p]), [float(v) for v in margin[(slice(None), *p)]])
                 for p in corners]
        for tri in ((0, 1, 2), (0, 2, 3)):
            poly = [verts[t] for t in tri]
            for k in range(margin.shape[0]):
                if all(v[2][k] >= 0 for v in poly):
                    continue
                clipped = []
                for e, a in enumerate(poly):
                    b = poly[(e + 1) % len(poly)]
                    if a[2][k] >= 0:
                        clipped.append(a)
                    if (a[2][k] >= 0) != (b[2][k] >= 0):
                        clipped.append(_crossing(a, b, k))
                poly = clipped
                if not poly:
                    break
            if len(poly) < 3:
                continue
            xy = np.array([(v[0], v[1]) for v in poly])
            twice = np.sum(xy[:, 0] * np.roll(xy[:, 1], -1) - np.roll(xy[:, 0], -1) * xy[:, 1])
            if twice != 0:
                parts.append(xy if twice > 0 else xy[::-1])
    return parts


def part_polygons(parts: list[np.ndarray]) -> np.ndarray:
    """Valid parts (:func:`valid_parts`: (k, 2) vertex arrays of any length) as an array
    of shapely polygons."""
    out = np.empty(len(parts), dtype=object)
    out[:] = [shapely.Polygon(p) for p in parts]
    return out


def _robust_union(polygons: np.ndarray):
    """The union of ``polygons``; where GEOS meets a robustness failure, the same snapped to
    1e-9 degrees, then made valid piece by piece."""
    try:
        return shapely.union_all(polygons)
    except shapely.errors.GEOSException:
        pass
    try:
        return shapely.union_all(polygons, grid_size=1e-9)
    except shapely.errors.GEOSException:
        return shapely.union_all(shapely.make_valid(polygons), grid_size=1e-9)


def scoring_polygon(vertices) -> shapely.Polygon:
    """A valid simple polygon from (roll, pitch) vertices in degrees, e.g. the paper's Fig. 3b."""
    try:
        v = np.asarray(vertices, dtype=float)
    except (TypeError, ValueError):
        raise WorkspaceError(f"scoring polygon vertices must be (roll, pitch) number pairs, got {vertices!r}") from None
    if v.ndim != 2 or v.shape[1] != 2 or len(v) < 3:
        raise WorkspaceError(f"scoring polygon needs at least 3 (roll, pitch) vertices, got shape {v.shape}")
    if not np.all(np.isfinite(v)):
        raise WorkspaceError("scoring polygon has a non-finite vertex")
    poly = shapely.Polygon(v)
    if not poly.is_valid or not poly.exterior.is_simple or poly.area <= 0:
        raise WorkspaceError(f"scoring polygon is not a valid simple polygon: {shapely.is_valid_reason(poly)}")
    return poly


def area_inside(geom, polygon) -> float:
    """Area (deg^2) of ``geom`` inside ``polygon`` (shapely geometries), settling GEOS's
    robustness failures."""
    try:
        return float(_intersection(geom, polygon).area)
    except shapely.errors.GEOSException:
        return float(shapely.intersection(shapely.make_valid(geom), shapely.make_valid(polygon), grid_size=1e-9).area)


def boundary_cells(cells: Cells, margin: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(whole, cut) cell masks of the boundary rule: whole where every margin holds at the
    four corners (the cell rule's cells), cut where one to three corners are valid and
    every margin is a number at all four (the cut cells' valid parts are interpolated).
    A grid point whose image is not a number (off the branch) is never valid."""
    on_branch = np.isfinite(cells.roll) & np.isfinite(cells.pitch)
    with np.errstate(invalid="ignore"):
        ok = on_branch & np.all(margin >= 0, axis=0)
    finite = on_branch & np.all(np.isfinite(margin), axis=0)
    whole = cell_mask(ok)
    some = ok[:-1, :-1] | ok[1:, :-1] | ok[1:, 1:] | ok[:-1, 1:]
    return whole, some & cell_mask(finite) & ~whole


def boundary_rule_areas(cells: Cells, margin: np.ndarray, whole: np.ndarray, cut: np.ndarray,
                        polygon) -> tuple[float, float]:
    """(area, area inside ``polygon``) in deg^2 of the boundary rule without a compiler:
    the cells in ``whole`` and the valid parts of those in ``cut`` ((n-1, n-1) bool each;
    ``margin`` (K, n, n) as :func:`psr.workspace.margins`), on shapely. The whole area is
    summed where every cell is regular and they form one piece (they tile), else their
    union; the area inside the polygon always from the union (a cell-by-cell clip
    mishandles cells along the polygon's edges)."""
    from scipy import ndimage

    parts = part_polygons(valid_parts(cells, margin, cut))
    both = whole | cut
    tiles = not (both & ~cells.regular).any() and ndimage.label(both)[1] <= 1
    geom = None if tiles and polygon is None else _robust_union(np.concatenate([cell_polygons(cells, whole), parts]))
    raw = float(cells.area[whole].sum() + shapely.area(parts).sum()) if tiles else float(geom.area)
    return raw, (area_inside(geom, polygon) if polygon is not None else 0.0)
