"""The workspace: fast area against the plain union, the paper's built design, symmetry, bad input."""

import numpy as np
import pytest
import shapely
from shapely import affinity

from psr import Design, area, model
from psr import workspace as ws

from helpers import CASES, PAPER_POLYGON  # the sweeps fixture: conftest.py

# The fast path is exact (docs/workspace.md): it and the plain union differ by rounding,
# below 1e-14 of the area over the study's range of designs (benchmarks/bench_workspace.py).
FAST_RTOL = 1e-9


@pytest.mark.parametrize("name, constraints", CASES)
def test_fast_area_equals_plain_union(sweeps, name, constraints):
    s = sweeps[name]
    valid = s.valid(constraints)
    polygon = ws.scoring_polygon(PAPER_POLYGON)
    plain = shapely.union_all(area.cell_polygons(s.cells, ws.cell_mask(valid)))  # every cell, one union
    assert plain.area > 100
    assert ws.area(s, valid, method="union") == pytest.approx(plain.area, rel=1e-12)
    assert ws.area(s, valid) == pytest.approx(plain.area, rel=FAST_RTOL)
    assert ws.area(s, valid, polygon) == pytest.approx(plain.intersection(polygon).area, rel=FAST_RTOL)
    region = ws.region(s, valid)
    assert region.area_deg2 == pytest.approx(plain.area, rel=FAST_RTOL)
    assert region.geometry.symmetric_difference(plain).area < FAST_RTOL * plain.area
    # A piece is a connected set of slider heights; its image is connected, but the
    # images of two pieces may meet, so the union can have fewer polygons than pieces.
    assert len(getattr(plain, "geoms", [plain])) <= region.pieces == ws.pieces(valid)
    if region.pieces == 1:
        assert plain.geom_type == "Polygon"


def test_folded_cells_are_present_where_the_paper_says(sweeps):
    """Without Eq. 16 the nominal design folds at its corners; Eq. 16 removes most of it."""
    s = sweeps["nominal"]
    folded = lambda c: (ws.cell_mask(s.valid(c)) & ~s.cells.regular).sum()  # noqa: E731
    assert folded(ws.Constraints(eq16=None)) > 4 * folded(ws.Constraints())


def test_disjoint_design_is_reported(sweeps):
    region = ws.region(sweeps["fig3b"], sweeps["fig3b"].valid(ws.Constraints()))
    assert region.disjoint and region.pieces > 1


def test_nominal_design_is_one_piece(sweeps):
    s = sweeps["nominal"]
    for c in (ws.Constraints(eq15=True, eq16=None), ws.Constraints()):
        assert ws.region(s, s.valid(c)).pieces == 1


@pytest.mark.parametrize("name", ["nominal", "fig3b", "built"])
def test_region_is_symmetric_in_roll(sweeps, name):
    s = sweeps[name]
    region = ws.region(s, s.valid(ws.Constraints()))
    mirror = affinity.scale(region.geometry, xfact=-1, yfact=1, origin=(0, 0))
    # Swapping sliders 2 and 3 maps the grid onto itself, so the symmetry is exact up to
    # rounding, well inside the grid resolution.
    assert region.geometry.symmetric_difference(mirror).area < 1e-6 * region.area_deg2
    assert region.roll_range_deg[0] == pytest.approx(-region.roll_range_deg[1], abs=1e-6)


def test_built_design_against_the_paper():
    """Paper: l = 0.975, d = 1.15, gamma = 30 with Eq. 16 and the ball joint: roll -32..32,
    pitch -25..35 degrees, area 2816.5 deg^2. Tolerances from the issue: 1 degree on roll
    and the lower pitch bound, 2.5 on the upper; 3 % on the area (our grid and area
    method differ from the paper's)."""
    s = ws.sweep(Design(0.975, 1.15, gamma_deg=30))
    region = ws.region(s, s.valid(ws.Constraints(ball_joint=True)))
    assert region.roll_range_deg[0] == pytest.approx(-32, abs=1)
    assert region.roll_range_deg[1] == pytest.approx(32, abs=1)
    assert region.pitch_range_deg[0] == pytest.approx(-25, abs=1)
    assert region.pitch_range_deg[1] == pytest.approx(35, abs=2.5)
    assert region.area_deg2 == pytest.approx(2816.5, rel=0.03)
    assert region.pieces == 1


def test_mounting_angle_areas_match_direct_evaluation(sweeps):
    """The interval form of the ball-joint limit against Eq. 11 evaluated at each angle."""
    s = sweeps["built"]
    gammas = np.arange(20, 46, 5)
    areas, pieces = ws.mounting_angle_areas(s, ws.Constraints(), gammas)
    heights, corners = s.solution.heights[s.solved], s.solution.corners[s.solved].reshape(-1, 9)
    base = s.valid(ws.Constraints())
    for g, a, p in zip(gammas, areas, pieces):
        d = Design(0.975, 1.15, gamma_deg=g)
        beta = np.asarray(model.ball_joint()(corners.T, heights.T, d.params)).T
        direct = np.zeros_like(base)
        direct[s.solved] = np.all(beta <= 30.0, axis=1)
        interval = s.valid(ws.Constraints(ball_joint=True), gamma_deg=g)
        near_limit = np.zeros_like(base)
        near_limit[s.solved] = np.any(np.abs(beta - 30.0) < 1e-9, axis=1)
        assert np.array_equal(interval & ~near_limit, direct & ~near_limit)
        assert a == pytest.approx(ws.area(s, base & direct, method="union"), rel=FAST_RTOL)
        assert p == ws.pieces(base & direct)


def test_ball_joint_range_matches_the_angle(sweeps):
    """At the ends of each point's interval one ball joint sits exactly at the limit."""
    s = sweeps["nominal"]
    ok = s.solved & (s.gamma_min_deg <= s.gamma_max_deg) & (s.gamma_min_deg > 0) & (s.gamma_max_deg < 90)
    heights, corners = s.solution.heights[ok], s.solution.corners[ok].reshape(-1, 9)
    for bound in (s.gamma_min_deg[ok], s.gamma_max_deg[ok]):
        for k in range(0, len(bound), max(1, len(bound) // 50)):
            d = Design(1.0, 1.0, gamma_deg=bound[k])
            beta = np.asarray(model.ball_joint()(corners[k], heights[k], d.params)).ravel()
            assert beta.max() == pytest.approx(30.0, abs=1e-7)


def test_coupling_symmetry(sweeps):
    """Paper: surge symmetric, sway antisymmetric across roll = 0; yaw odd in roll too.
    Swapping sliders 2 and 3 is the mirror, so compare grid point (i, j) with (j, i); the
    two are separate Newton solves, each converged to 1e-10 r^2, hence ~1e-8 tolerances."""
    s = sweeps["nominal"]
    surge, sway = ws.surge_sway(s)
    ok = s.solved & s.solved.T
    assert np.array_equal(s.solved, s.solved.T)
    np.testing.assert_allclose(s.roll_deg[ok], -s.roll_deg.T[ok], atol=1e-7)
    np.testing.assert_allclose(surge[ok], surge.T[ok], atol=1e-9)
    np.testing.assert_allclose(sway[ok], -sway.T[ok], atol=1e-9)
    np.testing.assert_allclose(s.yaw_deg[ok], -s.yaw_deg.T[ok], atol=1e-7)


def test_coupling_magnitudes(sweeps):
    """Paper: translation coupling up to about 50 % of r; yaw largest at the extremes."""
    s = sweeps["nominal"]
    valid = s.valid(ws.Constraints())
    c = ws.coupling(s, valid)
    assert 0.4 < max(c["max_abs_surge"], c["max_abs_sway"]) < 0.6
    tilt = np.hypot(s.roll_deg, s.pitch_deg)[valid]
    yaw = np.abs(s.yaw_deg[valid])
    outer, inner = tilt > np.percentile(tilt, 90), tilt < np.percentile(tilt, 50)
    assert yaw[outer].mean() > 3 * yaw[inner].mean()
    assert c["max_abs_yaw_deg"] == pytest.approx(yaw.max())


@pytest.mark.parametrize("kwargs", [dict(n=1), dict(n=0), dict(lo=5, hi=0), dict(h1=float("nan"))])
def test_bad_grid(kwargs):
    with pytest.raises(ws.WorkspaceError, match="slider grid"):
        ws.SliderGrid(**kwargs)


@pytest.mark.parametrize("threshold", [1.5, -1.01])
def test_bad_threshold(threshold):
    with pytest.raises(ws.WorkspaceError, match="Eq. 16"):
        ws.Constraints(eq16=threshold)


@pytest.mark.parametrize("vertices", [
    [(0, 0), (1, 1), (1, 0), (0, 1)],  # a bow tie
    [(0, 0), (1, 1)],
    [(0, 0), (1, float("nan")), (1, 0)],
    [(0, 0), (1, 1), (2, 2)],  # no area
    "abc",
])
def test_bad_polygon(vertices):
    with pytest.raises(ws.WorkspaceError, match="polygon"):
        ws.scoring_polygon(vertices)


def test_empty_workspace(sweeps):
    s = sweeps["nominal"]
    none = np.zeros_like(s.solved)
    assert ws.area(s, none) == 0.0
    assert ws.region(s, none).pieces == 0


# --- The compiled area (psr/_geometry.c) and the paths around it ----------------------


@pytest.mark.parametrize("name, constraints", CASES)
def test_shapely_fallback_equals_plain_union(sweeps, name, constraints):
    """The shapely path (no compiler, or a polygon with holes) stays exact too."""
    s = sweeps[name]
    valid = s.valid(constraints)
    polygon = ws.scoring_polygon(PAPER_POLYGON)
    plain = shapely.union_all(area.cell_polygons(s.cells, ws.cell_mask(valid)))
    assert ws.area(s, valid, method="shapely") == pytest.approx(plain.area, rel=FAST_RTOL)
    assert ws.area(s, valid, polygon, method="shapely") == pytest.approx(plain.intersection(polygon).area, rel=FAST_RTOL)


def test_compiled_area_on_the_study_grid():
    """l = 1.2, d = 0.55 on the study's 200 x 200 grid: the shapely path is 1.8e-7 off
    here; the compiled area is the plain union's, inside any polygon (convex or not, with
    holes or not)."""
    s = ws.sweep(Design(1.2, 0.55))
    valid = s.valid(ws.Constraints())
    plain = shapely.union_all(area.cell_polygons(s.cells, ws.cell_mask(valid)))
    polygon = ws.scoring_polygon(PAPER_POLYGON)
    notched = ws.scoring_polygon([(-40, -35), (40, -35), (40, 50), (0, 10), (-40, 50)])  # not convex
    raw, inside = ws.areas(s, valid, polygon)
    assert raw == pytest.approx(plain.area, rel=1e-12)
    assert inside == pytest.approx(plain.intersection(polygon).area, rel=1e-12)
    assert ws.area(s, valid, notched) == pytest.approx(plain.intersection(notched).area, rel=1e-12)
    holed = shapely.Polygon(polygon.exterior.coords, [[(-5, -5), (5, -5), (5, 5), (-5, 5)]])
    assert ws.area(s, valid, holed) == pytest.approx(plain.intersection(holed).area, rel=1e-12)


@pytest.mark.parametrize("name, constraints", [("built", ws.Constraints()), ("nominal", ws.Constraints(eq16=None))])
def test_mounting_angles_in_one_pass(sweeps, name, constraints):
    """All angles from the per-cell angle intervals against each angle's own mask: area by
    the plain union, pieces by scipy's labelling (without Eq. 16 some angles keep folded
    cells and take the exact union)."""
    from scipy import ndimage

    s = sweeps[name]
    gammas = np.array([20.0, 27.5, 30.0, 36.0, 45.0])
    areas, pieces = ws.mounting_angle_areas(s, constraints, gammas)
    with_ball_joint = ws.Constraints(constraints.eq14, constraints.eq15, constraints.eq16, ball_joint=True)
    for g, a, p in zip(gammas, areas, pieces):
        v = s.valid(with_ball_joint, g)
        assert a == pytest.approx(ws.area(s, v, method="union"), rel=FAST_RTOL, abs=1e-9)
        assert p == ndimage.label(ws.cell_mask(v))[1]


def test_pieces_against_scipy():
    """Edge-connected groups: diagonal contact does not join two groups; holes do not split one."""
    from scipy import ndimage

    rng = np.random.default_rng(3)
    for density in (0.3, 0.5, 0.6, 0.8):
        cells = rng.random((61, 47)) < density
        valid = np.zeros((62, 48), bool)
        valid[:-1, :-1] = cells  # a point mask whose cell mask is close to ``cells``
        assert ws.pieces(valid) == ndimage.label(ws.cell_mask(valid))[1]
    checker = np.indices((10, 10)).sum(axis=0) % 2 == 0
    valid = np.kron(checker, np.ones((2, 2), bool))  # 2 x 2 point blocks: one cell each, corners touching
    assert ws.pieces(valid) == ndimage.label(ws.cell_mask(valid))[1] == 50


def test_compiled_cells_equal_numpy(sweeps, monkeypatch):
    from psr import compiled

    s = sweeps["fig3b"]
    fast = s.cells
    monkeypatch.setattr(compiled, "library", lambda: None)
    slow = ws.Sweep(s.design, s.grid, s.solution, s.roll_deg, s.pitch_deg, s.arm_dot_rail, s.arm_dot_normal,
                    s.arm_normal_cos, s.gamma_min_deg, s.gamma_max_deg).cells
    ok = ws.cell_mask(s.solved)
    for name in ("area", "regular", "reversed"):
        np.testing.assert_array_equal(getattr(fast, name)[ok], getattr(slow, name)[ok])
    np.testing.assert_array_equal(fast.lower[:, ok], slow.lower[:, ok])
    np.testing.assert_array_equal(fast.upper[:, ok], slow.upper[:, ok])
    assert fast.orientation == slow.orientation
    np.testing.assert_array_equal(fast.quads(ok), slow.quads(ok))


def test_sweep_pose_is_the_pose(sweeps):
    """The sweep's outputs (sweep_pose over the grid) and the rest of the pose (on demand)
    equal the model's pose and ball-joint range at the solved points, bit for bit."""
    from psr import compiled, evaluate_pose

    s = sweeps["built"]
    ok = s.solved
    corners, heights = s.solution.corners[ok], s.solution.heights[ok]
    pose = evaluate_pose(s.design, corners, heights)
    gmin, gmax = compiled.evaluate("ball_joint_range", corners, heights, s.design.params)
    for name in ("roll_deg", "pitch_deg", "yaw_deg", "center", "arm_dot_rail", "arm_dot_normal", "arm_normal_cos",
                 "ball_joint_deg"):
        np.testing.assert_array_equal(getattr(s, name)[ok], pose[name])
        assert np.all(np.isnan(getattr(s, name)[~ok]))
    np.testing.assert_array_equal(s.gamma_min_deg[ok], np.degrees(gmin[:, 0]))
    np.testing.assert_array_equal(s.gamma_max_deg[ok], np.degrees(gmax[:, 0]))


def test_workspace_without_a_compiler(monkeypatch):
    """No compiler: sweep, areas, pieces and mounting angles on the numpy and shapely paths agree."""
    from psr import compiled

    design, grid = Design(0.975, 1.15), ws.SliderGrid(n=40)
    polygon = ws.scoring_polygon(PAPER_POLYGON)
    gammas = np.arange(26, 35, 4)

    def scores():
        s = ws.sweep(design, grid)
        v = s.valid(ws.Constraints())
        return (ws.area(s, v), ws.area(s, v, polygon), ws.pieces(v), *ws.mounting_angle_areas(s, ws.Constraints(), gammas))

    fast = scores()
    monkeypatch.setattr(compiled, "library", lambda: None)
    fallback = scores()
    assert fallback[0] == pytest.approx(fast[0], rel=FAST_RTOL)
    assert fallback[1] == pytest.approx(fast[1], rel=FAST_RTOL)
    assert fallback[2] == fast[2]
    np.testing.assert_allclose(fallback[3], fast[3], rtol=FAST_RTOL)
    np.testing.assert_array_equal(fallback[4], fast[4])


@pytest.mark.parametrize("l, d, n", [(1.075, 0.525, 60), (1.025, 0.55, 80)])
def test_region_survives_a_geos_robustness_failure(l, d, n):
    """These coarse grids made GEOS's coverage union fail ("side location conflict");
    region falls back to the exact union by parts: a valid geometry with the plain union's
    area, in one piece."""
    s = ws.sweep(Design(l, d), ws.SliderGrid(n=n))
    v = s.valid(ws.Constraints())
    r = ws.region(s, v)
    assert r.geometry.is_valid and r.pieces == 1
    assert r.area_deg2 == pytest.approx(ws.area(s, v, method="union"), rel=1e-12)


# Found by a hostile review: a pleat (two folds close together) overlaps cells many rings
# away from its folded cells, so uniting only two rings around them counted up to 156 deg^2
# twice. Every cell now enters the compiled union; the path without a compiler unites by
# parts unless one regular sheet in one piece tiles.
PLEATS = [
    (Design(1.327, 2.756), ws.SliderGrid(n=50), ws.Constraints(eq14=False, eq16=-0.3)),
    (Design(1.208, 1.473), ws.SliderGrid(n=50), ws.Constraints(eq14=True, eq15=True, eq16=None)),
    (Design(l=0.6990467963319864, d=2.4611705432016806), ws.SliderGrid(h1=2.5173495122042358, lo=-1.0196452912704235,
                                                                         hi=4.0447771101006085, n=78),
     ws.Constraints(eq14=False, eq16=-0.9311468722681311)),
]


@pytest.mark.parametrize("design, grid, constraints", PLEATS)
@pytest.mark.parametrize("engine", ["compiled", "shapely"])
def test_pleated_workspaces_are_counted_once(design, grid, constraints, engine, monkeypatch):
    from psr import compiled

    s = ws.sweep(design, grid)
    v = s.valid(constraints)
    plain = shapely.union_all(area.cell_polygons(s.cells, ws.cell_mask(v)))
    polygon = ws.scoring_polygon([(-60, -60), (60, -60), (60, 60), (-60, 60)])
    inside = plain.intersection(polygon).area
    if engine == "shapely":
        monkeypatch.setattr(compiled, "library", lambda: None)
    assert ws.area(s, v) == pytest.approx(plain.area, rel=1e-9)
    assert ws.area(s, v, polygon) == pytest.approx(inside, rel=1e-9)
    cells_raw = ws.area(s, v)
    assert ws.workspace_areas(s, constraints)[0] >= cells_raw - 1e-9  # never below the cell rule
