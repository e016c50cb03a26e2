"""The boundary area (config ``area: boundary``): second-order convergence on shapes of
known area, agreement with the plain union of the same pieces, both rules in one pass,
and the paper's designs converging where the cell union does not."""

import math

import numpy as np
import pytest
import shapely

from psr import Design, area, compiled
from psr import workspace as ws

from helpers import CASES, PAPER_POLYGON  # the sweeps fixture: conftest.py

# Exact to rounding, as the cell rule's fast area is (tests/test_workspace.py).
FAST_RTOL = 1e-9


def identity_cells(n, half=1.0):
    """A grid mapped to the plane by the identity: roll = x[i], pitch = y[j] on [-half, half]^2."""
    x = np.linspace(-half, half, n)
    roll, pitch = np.meshgrid(x, x, indexing="ij")
    return area.cell_images(np.ascontiguousarray(roll), np.ascontiguousarray(pitch), (n // 2, n // 2)), roll, pitch


def cap_area(radius, a):
    """Area of the disk of ``radius`` about 0 with x <= a (|a| < radius)."""
    return math.pi * radius**2 - (radius**2 * math.acos(a / radius) - a * math.sqrt(radius**2 - a**2))


@pytest.fixture(params=["compiled", "shapely"])
def engine(request, monkeypatch):
    if request.param == "shapely":
        monkeypatch.setattr(compiled, "library", lambda: None)
    elif compiled.library() is None:
        pytest.skip("no C compiler: the compiled area is not built")
    return request.param


def test_disk_converges_at_second_order(engine):
    """Disk of radius 0.8: the boundary rule's error falls four-fold per halving of the
    step (order > 1.8), the cell rule's two-fold; the boundary rule stays within the
    chord bound (the cell rule is off by over 1 % at 161 points per side)."""
    radius, exact = 0.8, math.pi * 0.8**2
    errors = {"cells": [], "boundary": []}
    for n in (41, 81, 161):
        cells, roll, pitch = identity_cells(n)
        margin = (radius**2 - roll**2 - pitch**2)[None]
        errors["boundary"].append(exact - ws.boundary_areas(cells, margin)[0])
        assert abs(errors["boundary"][-1]) < chord_bound(2 * math.pi * radius, radius, 2.0 / (n - 1))
        whole = ws.cell_mask(margin[0] >= 0)
        errors["cells"].append(exact - cells.area[whole].sum())
    b, c = np.abs(errors["boundary"]), np.abs(errors["cells"])
    assert np.all(np.log2(b[:-1] / b[1:]) > 1.8), b
    assert np.all(np.log2(c[:-1] / c[1:]) < 1.3), c
    assert c[-1] / exact > 1e-2


def chord_bound(arc, radius, h):
    """The most the boundary rule can be off on a curved boundary of length ``arc`` and
    ``radius``: a chord across a cell (at most h sqrt 2 long) cuts off h^2 / (4 radius)
    of area per unit length of it, at most (linear interpolation's error); straight
    boundaries are exact."""
    return arc * h**2 / (4 * radius)


@pytest.mark.parametrize("a", [0.3, -0.5])
def test_two_margins_and_a_polygon_give_the_cap(engine, a):
    """The disk cut by x <= a as a second margin, and the disk inside the polygon x <= a:
    both the circular cap's area, within the chord bound of its arc."""
    radius, n = 0.8, 161
    cells, roll, pitch = identity_cells(n)
    exact, h = cap_area(radius, a), 2.0 / (n - 1)
    arc = 2 * radius * (math.pi - math.acos(a / radius))
    two = np.stack([radius**2 - roll**2 - pitch**2, a - roll])
    assert abs(ws.boundary_areas(cells, two)[0] - exact) < chord_bound(arc, radius, h)
    half_plane = shapely.box(-2.0, -2.0, a, 2.0)
    raw, inside = ws.boundary_areas(cells, two[:1], half_plane)
    assert abs(raw - math.pi * radius**2) < chord_bound(2 * math.pi * radius, radius, h)
    assert abs(inside - exact) < chord_bound(arc, radius, h)


def test_a_margin_that_holds_everywhere_changes_nothing(engine):
    """No cut cells: the boundary rule is the cell rule, to rounding."""
    cells, roll, pitch = identity_cells(31)
    margin = np.ones((1, *roll.shape))
    assert ws.boundary_areas(cells, margin)[0] == pytest.approx(4.0, rel=1e-12)
    margin[0, 10:20, 10:20] = np.nan  # off the branch: those points and their cells are out
    hole = 11 * 11 * (2.0 / 30) ** 2  # the 11 x 11 cells touching the 10 x 10 block of points
    assert ws.boundary_areas(cells, margin)[0] == pytest.approx(4.0 - hole, rel=1e-12)


@pytest.mark.parametrize("name, constraints", CASES)
def test_boundary_area_equals_the_plain_union_of_its_pieces(sweeps, name, constraints):
    """On folded, disjoint and holed workspaces, the compiled boundary area is the plain
    shapely union of the whole cells and the cut cells' valid parts (computed by the
    second implementation, psr.area.valid_parts), inside the scoring polygon too; it is
    never below the cell rule's area. Where no constraint crosses a cell (the workspace
    ends where the branch does) it is the cell rule's."""
    s = sweeps[name]
    margin = ws.margins(s, constraints)
    whole, cut = ws.boundary_cells(s.cells, margin)
    parts = area.part_polygons(area.valid_parts(s.cells, margin, cut))
    plain = shapely.union_all(np.concatenate([area.cell_polygons(s.cells, whole), parts]))
    polygon = ws.scoring_polygon(PAPER_POLYGON)
    raw, inside = ws.workspace_areas(s, constraints, polygon)
    assert raw == pytest.approx(plain.area, rel=FAST_RTOL)
    assert inside == pytest.approx(plain.intersection(polygon).area, rel=FAST_RTOL)
    cells_raw, cells_inside = ws.workspace_areas(s, constraints, polygon, rule="cells")
    if cut.any():
        assert raw > cells_raw and inside >= cells_inside
    else:  # only the edge of the branch bounds it (no constraint cuts a cell): the cell rule
        assert (raw, inside) == pytest.approx((cells_raw, cells_inside), rel=FAST_RTOL)


def test_shapely_path_equals_compiled(sweeps, monkeypatch):
    """The path without a compiler gives the compiled boundary areas."""
    s = sweeps["built"]
    polygon = ws.scoring_polygon(PAPER_POLYGON)
    cases = [ws.Constraints(), ws.Constraints(ball_joint=True)]
    fast = [ws.workspace_areas(s, c, polygon) for c in cases]
    monkeypatch.setattr(compiled, "library", lambda: None)
    for c, want in zip(cases, fast):
        assert ws.workspace_areas(s, c, polygon) == pytest.approx(want, rel=FAST_RTOL)


def test_mounting_angle_pass_equals_one_angle_at_a_time(sweeps):
    """The study's one pass over the mounting angles gives, per angle, each rule's area as
    scored on its own (the folded angles through the exact union)."""
    s = sweeps["built"]
    gammas = [20.0, 27.5, 30.0, 33.0, 45.0]
    cells, boundary, pieces = ws.mounting_angle_scores(s, ws.Constraints(), gammas)
    bj = ws.Constraints(ball_joint=True)
    for g, c, b, p in zip(gammas, cells, boundary, pieces):
        assert c == pytest.approx(ws.area(s, s.valid(bj, g)), rel=FAST_RTOL)
        assert b == pytest.approx(ws.workspace_areas(s, bj, gamma_deg=g)[0], rel=FAST_RTOL)
        assert p == ws.pieces(s.valid(bj, g))
        assert b >= c
    cells_only, pieces_only = ws.mounting_angle_areas(s, ws.Constraints(), gammas)
    np.testing.assert_allclose(cells_only, cells, rtol=FAST_RTOL)
    np.testing.assert_array_equal(pieces_only, pieces)


@pytest.fixture(scope="module")
def paper_convergence():
    """Areas of three of the paper's designs at 100-800 heights per side, both rules:
    Table III's (0.975, 1.15, 30) and (1.0, 1.075, 32) with the ball joint, Table II's
    (0.825, 1.325) inside the scoring polygon."""
    polygon = ws.scoring_polygon(PAPER_POLYGON)
    cases = {"iii_1": (Design(0.975, 1.15, gamma_deg=30), ws.Constraints(ball_joint=True), None),
             "iii_2": (Design(1.0, 1.075, gamma_deg=32), ws.Constraints(ball_joint=True), None),
             "ii_1": (Design(0.825, 1.325), ws.Constraints(), polygon)}
    out = {}
    for name, (design, constraints, poly) in cases.items():
        rows = []
        for n in (100, 200, 400, 800):
            s = ws.sweep(design, ws.SliderGrid(n=n))
            pick = 0 if poly is None else 1
            rows.append((ws.workspace_areas(s, constraints, poly, rule="cells")[pick],
                         ws.workspace_areas(s, constraints, poly)[pick]))
        out[name] = np.array(rows)
    return out


@pytest.mark.parametrize("name", ["iii_1", "iii_2", "ii_1"])
def test_paper_designs_at_200_are_within_0p2_percent_of_the_converged_area(paper_convergence, name):
    """At 200 heights per side the boundary area is within 0.2 % of the cell union's
    first-order Richardson limit 2 A(800) - A(400), an independent estimate of the
    converged area (the cell union at 200 is 2-3 % below it with the ball joint)."""
    cells, boundary = paper_convergence[name].T
    limit = 2 * cells[3] - cells[2]
    assert abs(boundary[1] - limit) / limit < 2e-3
    # and the boundary sequence itself settles at second order
    steps = np.abs(np.diff(boundary))
    assert np.log2(steps[0] / steps[1]) > 1.5


def test_issue_16_cell_union_numbers(paper_convergence):
    """The cell union reproduces issue 16's independent measurement for (0.975, 1.15, 30):
    2682.0, 2776.3, 2814.6, 2835.8 deg^2 at 100-800 heights per side."""
    np.testing.assert_allclose(paper_convergence["iii_1"][:, 0], [2682.0, 2776.3, 2814.6, 2835.8], atol=0.05)


def unit_grid(n):
    """The identity map on the integer grid 0..n-1: cell (i, j) is the unit square at (i, j)."""
    x = np.arange(float(n))
    roll, pitch = np.meshgrid(x, x, indexing="ij")
    return area.cell_images(np.ascontiguousarray(roll), np.ascontiguousarray(pitch), (n // 2 - 1, n // 2 - 1)), roll


@pytest.mark.parametrize("polygon, want", [
    (shapely.box(0, 0, 5, 5), 25.0),   # the polygon is the workspace's outline
    (shapely.box(0, 1, 5, 2), 5.0),    # a strip along grid lines, its ends on the outline
    (shapely.box(1, 1, 4, 2), 3.0),    # along edges neighbours share only
])
def test_a_polygon_along_the_outline_counts_once(engine, polygon, want):
    """Found by a second hostile review: a polygon edge lying on the union's own outline
    was counted by the outline and by the polygon, doubling the area inside."""
    cells, _ = unit_grid(6)
    raw, inside = ws.boundary_areas(cells, np.ones((1, 6, 6)), polygon)
    assert (raw, inside) == pytest.approx((25.0, want), rel=1e-12)


def test_the_union_of_regular_parts_is_their_sum():
    """Found by a second hostile review: two crossings close together made a sliver of a
    fan chunk lying along its neighbour within rounding; the union lost up to 0.018 deg^2.
    Where no cell is folded and the workspace is one piece the union is the plain sum of
    the whole cells and the valid parts (the second implementation's)."""
    checked = 0
    for l, d, g in [(0.7999999999999999, 1.0999999999999999, 24.0), (0.6, 1.3, 30.0), (0.975, 1.15, 24.0),
                    (0.9, 1.2, 28.0), (1.05, 1.05, 33.0), (0.85, 1.3, 26.0)]:
        s = ws.sweep(Design(l, d, gamma_deg=30), ws.SliderGrid(n=41))
        bj = ws.Constraints(ball_joint=True)
        margin = ws.margins(s, bj, gamma_deg=g)
        whole, cut = ws.boundary_cells(s.cells, margin)
        if ((whole | cut) & ~s.cells.regular).any() or ws.pieces(s.valid(bj, g)) != 1:
            continue
        exact = s.cells.area[whole].sum() + sum(shapely.Polygon(p).area for p in area.valid_parts(s.cells, margin, cut))
        assert ws.workspace_areas(s, bj, gamma_deg=g)[0] == pytest.approx(exact, rel=1e-12)
        checked += 1
    assert checked >= 3


def test_margins_of_another_grid_are_refused(engine):
    """The compiled area read a (3, 2, 2) margin array as a 300 x 300 grid's."""
    cells, _ = unit_grid(6)
    with pytest.raises(ws.WorkspaceError, match=r"margins must be \(K <= 12, 6, 6\)"):
        ws.boundary_areas(cells, np.ones((3, 2, 2)))
