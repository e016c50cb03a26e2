"""The design that survives its build tolerance (psr/robust.py, issue 26): the
tolerance config, Eq. 14's clearance, the worst case over the tolerance box on a
synthetic cliff and on a tiny real study, the robust optimum against the nominal one,
re-measured at the box's corners by an independent area computation."""

import dataclasses
import math

import numpy as np
import pandas as pd
import pytest
import reference
import shapely

from psr import area, config, objective
from psr import refine as rf
from psr import robust as rb
from psr import robust_file as search_file
from psr import study as st
from psr import workspace as ws

# -- the config -----------------------------------------------------------------------


def test_tolerance_defaults_are_the_config_files():
    ours = config.tolerance_from_dict(config.read_yaml(config.SCHEMA_PATH.parents[1] / "config.yaml"))
    assert ours == rb.Tolerance() == config.tolerance_from_dict({})
    assert (ours.arm_length_mm, ours.platform_edge_mm, ours.mounting_angle_deg, ours.eq14_clearance_mm) == \
        (1.0, 1.0, 0.5, 0.0)


def test_tolerance_is_in_r_at_the_rail_radius():
    t = config.tolerance_from_dict({"rig": {"rail_radius_m": 0.5},
                                    "tolerance": {"arm_length_mm": 2, "platform_edge_mm": 1, "eq14_clearance_mm": 3}})
    assert t.half_widths("II") == pytest.approx([0.004, 0.002], rel=1e-12)
    assert t.half_widths("III") == pytest.approx([0.004, 0.002, 0.5], rel=1e-12)
    assert t.clearance_r == pytest.approx(0.006, rel=1e-12)


@pytest.mark.parametrize("section, key", [
    ({"arm_length_mm": -1}, "tolerance.arm_length_mm"),
    ({"platform_edge_mm": "a lot"}, "tolerance.platform_edge_mm"),
    ({"mounting_angle_deg": float("nan")}, "tolerance.mounting_angle_deg"),
    ({"eq14_clearance_mm": -0.1}, "tolerance.eq14_clearance_mm"),
    ({"arm_length": 1}, "tolerance"),
    # a box wider than the shortest arm of the study: l - tolerance would be <= 0
    ({"arm_length_mm": 999}, "tolerance.arm_length_mm"),
])
def test_bad_tolerance_names_the_key(section, key):
    with pytest.raises(config.ConfigError) as err:
        config.tolerance_from_dict({"tolerance": section}, "c.yaml")
    assert err.value.key == key and str(err.value).startswith(f"c.yaml: {key}: ")


# -- Eq. 14's clearance in the geometry layer -----------------------------------------

def test_zero_clearance_is_the_papers_rule(tiny_study):
    study, _ = tiny_study
    assert ws.Constraints(eq14_margin=0.0) == ws.Constraints()
    zero = rb.with_clearance(study, 0.0)
    for l, d in ((0.95, 1.1), (0.975, 1.125)):
        assert st.score_design(zero, l, d) == st.score_design(study, l, d)


@pytest.mark.parametrize("compiled_path", [True, False])
def test_clearance_shifts_eq14_by_exactly_the_margin(sweeps, monkeypatch, compiled_path):
    from psr import compiled

    if not compiled_path:
        monkeypatch.setattr(compiled, "library", lambda: None)
    s = sweeps["fig3b"]  # Eq. 14 bounds its workspace (the arm meets the platform's plane)
    plain, cleared = ws.Constraints(), ws.Constraints(eq14_margin=0.01)
    m0, m1 = ws.margins(s, plain), ws.margins(s, cleared)
    assert np.allclose(m1[:3], m0[:3] - 0.01, equal_nan=True, rtol=0, atol=1e-15)
    assert np.array_equal(m1[3:], m0[3:], equal_nan=True)
    v0, v1 = s.valid(plain), s.valid(cleared)
    assert not (v1 & ~v0).any() and (v0 & ~v1).any()  # fewer points: the clearance cuts
    with np.errstate(invalid="ignore"):
        assert np.array_equal(v1, v0 & np.all(s.arm_dot_rail >= 0.01, axis=-1))
    for rule in ws.AREA_RULES:
        assert ws.workspace_areas(s, cleared, rule=rule)[0] < ws.workspace_areas(s, plain, rule=rule)[0]


# -- the worst case over the box ------------------------------------------------------

def cliff(line=0.3, drop=1000.0, tilt=(10.0, 5.0)):
    """A score that grows gently with x and drops by ``drop`` past x[0] + x[1] = ``line``
    (a cliff across the box, as Eq. 14's holes are across (l, d))."""
    def fn(x):
        x = np.asarray(x, float)
        base = 2000.0 + tilt[0] * x[0] + tilt[1] * x[1]
        return (base - (drop if x[0] + x[1] > line else 0.0) + 50 * (x[0] + x[1] - line) ** 2), True
    return fn


def test_box_points_are_corners_faces_and_centre():
    p2 = rb.box_points(np.array([1.0, 2.0]), np.array([0.1, 0.2]))
    p3 = rb.box_points(np.array([1.0, 2.0, 30.0]), np.array([0.1, 0.2, 0.5]))
    assert len(p2) == 9 and len(p3) == 15 and np.allclose(p2[0], [1, 2]) and np.allclose(p3[0], [1, 2, 30])
    for p, n in ((p2, 2), (p3, 3)):
        off = np.abs(p - p[0]) / ([0.1, 0.2, 0.5][:n])
        assert np.allclose(off[(off > 0).sum(axis=1) == n], 1.0)  # the 2^n corners
        assert ((off > 0).sum(axis=1) == n).sum() == 2 ** n and ((off > 0).sum(axis=1) == 1).sum() == 2 * n
        assert len({tuple(q) for q in np.round(p, 9)}) == len(p)


def test_worst_case_finds_a_cliff_inside_the_box_not_at_a_corner():
    # the cliff's worst point: the smallest score is just past the line, where the
    # quadratic (50 (s - line)^2) has not grown back; every corner and face centre is
    # either before the line or far enough past it to score more
    fn = cliff(line=0.05)
    centre, half = np.array([0.0, 0.0]), np.array([0.1, 0.1])
    samples = [fn(p)[0] for p in rb.box_points(centre, half)]
    w = rb.worst_case(fn, centre, half, maxfev=60)
    assert w.feasible and w.area < min(samples) - 0.01
    assert w.x[0] + w.x[1] == pytest.approx(0.05, abs=2e-3)  # on the cliff's edge, inside the box
    assert np.all(np.abs(w.x - centre) <= half + 1e-12) and not np.allclose(np.abs(w.x - centre), half)
    assert w.evaluations == len(w.history) and 9 < w.evaluations <= 9 + 60
    assert w.area == pytest.approx(min(v for _, v, _ in w.history))


def test_worst_case_of_an_infeasible_point_is_infeasible():
    def fn(x):
        return (1.0, True) if x[0] < 0.05 else (math.nan, False)
    w = rb.worst_case(fn, np.zeros(2), np.array([0.1, 0.1]))
    assert not w.feasible and math.isnan(w.area) and w.x[0] >= 0.05


def test_robust_optimum_stays_a_tolerance_away_from_the_cliff():
    # the nominal score rises toward the cliff at x0 + x1 = 0.3 and falls off it: the
    # nominal optimum is on its edge; the robust optimum keeps its whole box on the
    # high side, so at least the box's reach (0.02 + 0.02 along x0 + x1) from it
    fn = cliff(line=0.3, tilt=(100.0, 100.0))
    half = np.array([0.02, 0.02])
    r = rb.robust_maximise(fn, [0.1, 0.1], [0.0, 0.0], [0.5, 0.5], [0.025, 0.025], half, xatol=0.01, maxfev=80,
                           inner_maxfev=30)
    nominal, _, _ = rf.maximise(fn, [0.1, 0.1], [0.0, 0.0], [0.5, 0.5], [0.025, 0.025], xatol=0.01, maxfev=80)
    s = r.best[0] + r.best[1]
    assert s <= 0.3 - 0.04 + 1e-9 and s >= 0.3 - 0.04 - 0.01  # a tolerance away, not further than needed
    assert nominal[0] + nominal[1] > 0.3 - 0.01  # the nominal one sits on the edge
    assert r.worst.area > rb.worst_case(fn, np.asarray(nominal), half).area + 500


# -- the real study -------------------------------------------------------------------

TOL = rb.Tolerance(arm_length_mm=4.0, platform_edge_mm=4.0, mounting_angle_deg=0.5, eq14_clearance_mm=2.0,
                   rail_radius_m=0.40)


def test_robust_score_is_the_worst_of_the_box(tiny_study):
    study, _ = tiny_study
    for table, x in (("II", (0.975, 1.125)), ("III", (0.975, 1.125, 30.0))):
        r = rb.robust_score(study, table, x, TOL, maxfev=10)
        fn = rf.objective(rb.with_clearance(study, TOL.clearance_r), table)
        assert r.area == pytest.approx(fn(x)[0], rel=1e-12)
        corners = [fn(p)[0] for p in rb.box_points(np.asarray(x), TOL.half_widths(table))]
        assert r.feasible and r.robust_area <= min(corners) + 1e-9 and r.robust_area < r.area
        assert fn(r.worst_x)[0] == pytest.approx(r.robust_area, rel=1e-12)
        assert r.evaluations >= len(corners)


def independent_area(study, table, x, clearance_r):
    """The study's score of design ``x`` by the boundary rule, recomputed without psr's
    constraint margins or its compiled area: the margins from tests/reference.py's numpy
    restatement of the model at psr's solved corners, the whole cells' and cut cells'
    valid parts united by plain shapely (as tests/test_boundary_area.py checks the rule)."""
    from psr.design import Design

    l, d = float(x[0]), float(x[1])
    g = float(x[2]) if table == "III" else 30.0
    s = ws.sweep(Design(l=l, d=d, gamma_deg=g, ball_joint_limit_deg=study.ball_joint_limit_deg), study.grid)
    sol = s.solution
    n = s.solved.shape[0]
    k = 12 if table == "III" else 6
    margin = np.full((k, n, n), np.nan)
    cos_limit = math.cos(math.radians(study.ball_joint_limit_deg))
    for i, j in zip(*np.nonzero(s.solved)):
        h = sol.heights[i, j]
        c = sol.corners[i, j].reshape(3, 3)
        arm = reference.sliders(h) - c
        z = np.cross(c[0] - c[2], c[0] - c[1])
        z /= np.linalg.norm(z)
        margin[0:3, i, j] = [np.dot(arm[a], reference.T[a]) - clearance_r for a in range(3)]
        margin[3:6, i, j] = [np.dot(arm[a], z) / l - study.constraints.eq16 for a in range(3)]
        if table == "III":
            beta = reference.pose(c, h, 1.0, l, g)[2]
            margin[6:9, i, j] = np.cos(np.radians(beta)) - cos_limit
            margin[9:12, i, j] = margin[6:9, i, j]
    whole, cut = ws.boundary_cells(s.cells, margin)
    parts = area.part_polygons(area.valid_parts(s.cells, margin, cut))
    pieces = np.concatenate([area.cell_polygons(s.cells, whole), parts])
    try:
        union = shapely.union_all(pieces)
    except shapely.errors.GEOSException:
        # GEOS cannot node some folded unions exactly: each piece made valid and snapped to
        # 1e-6 deg, an area change of order 1e-6 deg times the outline's length (1e-3 deg^2),
        # far below the 0.3 % compared
        union = shapely.union_all(shapely.make_valid(pieces), grid_size=1e-6)
    if table == "III":
        return float(union.area)
    return float(union.intersection(ws.scoring_polygon(study.polygon)).area)


@pytest.fixture(scope="module")
def robust_run(tiny_study):
    study, table = tiny_study
    top = rf.ranked(table, study, 3)
    out = {}
    for name in ("II", "III"):
        nominal = rf.refine(study, name, rf.starts_of(top, name, 1), xatol=0.05, maxfev=20)
        robust, _ = rb.robust_design(study, TOL, top, name, starts=1, maxfev=20, inner_maxfev=6)
        out[name] = (nominal, robust)
    return study, out


@pytest.mark.parametrize("table", ["II", "III"])
def test_robust_optimum_worst_case_holds_at_the_corners_independently(robust_run, table):
    # psr's claimed worst case is the least score it found in the box: at every corner
    # an independent computation must find at least that (to 0.3 %, the bar)
    study, out = robust_run
    r = out[table][1]
    claimed = r.worst.area
    for p in rb.box_points(np.asarray(r.best), TOL.half_widths(table))[-2 ** len(r.best):]:
        assert independent_area(study, table, p, TOL.clearance_r) >= claimed * (1 - 0.003)


@pytest.mark.parametrize("table", ["II", "III"])
def test_robust_optimum_beats_the_nominal_optimum_in_the_worst_case(robust_run, table):
    study, out = robust_run
    nominal, robust = out[table]
    worst_of_nominal = rb.robust_score(study, table, nominal.best, TOL, maxfev=6)
    assert robust.worst.feasible
    if worst_of_nominal.feasible:  # else its box holds a design the study discards: worse than any area
        assert robust.worst.area >= worst_of_nominal.robust_area
        assert robust.worst.area > worst_of_nominal.robust_area or robust.best == pytest.approx(nominal.best)


@pytest.fixture(scope="module")
def robust_tables(tiny_study):
    """run_robust on the tiny study, two grid designs per table, a short search, 3 x 3 maps."""
    study, table = tiny_study
    top = rf.ranked(table, study, 2)
    optimum = pd.DataFrame([["II", 0.97, 1.12, math.nan, 0.0, 0.975, 1.125, math.nan, 0.0],
                            ["III", 0.97, 1.12, 30.2, 0.0, 0.975, 1.125, 30.0, 0.0]], columns=rf.OPTIMUM_COLUMNS)
    return rb.run_robust(study, TOL, top, optimum, starts=1, xatol=0.1, maxfev=6, inner_maxfev=4, map_points=3)


def test_robust_table_has_the_columns_and_rows(robust_tables):
    out, maps = robust_tables
    assert list(out.columns) == rb.ROBUST_COLUMNS
    for name in ("II", "III"):
        t = out[out["table"] == name]
        assert list(t["kind"]) == ["robust_optimum", "nominal_optimum"] + ["grid"] * 2
        scored = t[t["robust_area_deg2"].notna()]  # NaN: the box holds a design the study discards
        assert len(scored) >= 2 and (scored["robust_area_deg2"] < scored["area_deg2"]).all()
        assert t["gamma_deg"].notna().all() == (name == "III")
        grid = t[t["kind"] == "grid"]["robust_area_deg2"].to_numpy()
        ok = grid[~np.isnan(grid)]
        assert list(ok) == sorted(ok, reverse=True) and not np.isnan(grid[:len(ok)]).any()  # best first, NaN last
    nom = out[(out["table"] == "II") & (out["kind"] == "nominal_optimum")].iloc[0]
    assert (nom["l"], nom["d"]) == (0.97, 1.12)
    assert set(maps["table"]) == {"II", "III"} and {"area_deg2", "robust_area_deg2"} <= set(maps.columns)


def test_robust_figure_draws_both_scores_the_optima_and_their_boxes(robust_tables, tmp_path, drawn):
    from psr import plotting

    out, maps = robust_tables
    path = tmp_path / "robust.png"
    plotting.plot_robust(maps, out, {t: TOL.half_widths(t) for t in ("II", "III")}, path)
    assert path.read_bytes().startswith(b"\x89PNG\r\n\x1a\n")
    (fig,) = drawn
    panels = [a for a in fig.axes if a.get_xlabel()]
    assert len(panels) == 4
    for ax in panels:
        gids = {a.get_gid() for a in [*ax.patches, *ax.lines]}
        assert {"box robust_optimum", "box nominal_optimum", "robust_optimum", "nominal_optimum"} <= gids
        box = next(p for p in ax.patches if p.get_gid() == "box robust_optimum")
        assert box.get_width() == pytest.approx(2 * TOL.half_widths("II")[0])


def test_many_points_at_once_are_the_objectives_values(tiny_study):
    # Table III's samples share a grid solve per (l, d): the same values as one at a time
    study, _ = tiny_study
    cleared = rb.with_clearance(study, TOL.clearance_r)
    for table, x in (("II", (0.97, 1.12)), ("III", (0.97, 1.12, 30.2))):
        points = rb.box_points(np.asarray(x), TOL.half_widths(table))
        fn = rf.objective(cleared, table)
        for (v, ok), p in zip(rb.objective_many(cleared, table)(points), points):
            want = fn(p)
            assert ok == want[1] and (v == pytest.approx(want[0], rel=1e-12) or (math.isnan(v) and not ok))


def test_worker_processes_give_the_same_tables(tiny_study, robust_tables):
    # the three rounds in two worker processes: every job exactly as alone
    study, table = tiny_study
    top = rf.ranked(table, study, 2)
    optimum = pd.DataFrame([["II", 0.97, 1.12, math.nan, 0.0, 0.975, 1.125, math.nan, 0.0],
                            ["III", 0.97, 1.12, 30.2, 0.0, 0.975, 1.125, 30.0, 0.0]], columns=rf.OPTIMUM_COLUMNS)
    out, maps = rb.run_robust(study, TOL, top, optimum, starts=1, xatol=0.1, maxfev=6, inner_maxfev=4, map_points=3,
                              processes=2)
    pd.testing.assert_frame_equal(out, robust_tables[0])
    pd.testing.assert_frame_equal(maps, robust_tables[1])


def test_the_search_and_its_finish_through_the_file_give_run_robusts_tables(tiny_study, robust_tables, tmp_path):
    # the workflow's two rules: the search (no reports/optimum.csv) to JSON, then the
    # finish from the file read back: the same tables as one run_robust, to the bit
    study, table = tiny_study
    top = rf.ranked(table, study, 2)
    optimum = pd.DataFrame([["II", 0.97, 1.12, math.nan, 0.0, 0.975, 1.125, math.nan, 0.0],
                            ["III", 0.97, 1.12, 30.2, 0.0, 0.975, 1.125, 30.0, 0.0]], columns=rf.OPTIMUM_COLUMNS)
    search = rb.robust_search(study, TOL, top, starts=1, xatol=0.1, maxfev=6, inner_maxfev=4)
    search_file.write_search(search, tmp_path / "search.json")
    again = search_file.read_search(tmp_path / "search.json", TOL)
    assert again.best["III"].best == search.best["III"].best and again.margins == search.margins
    out, maps = rb.finish_robust(study, again, optimum, map_points=3)
    pd.testing.assert_frame_equal(out, robust_tables[0], check_exact=True)
    pd.testing.assert_frame_equal(maps, robust_tables[1], check_exact=True)


def test_a_search_of_another_tolerance_or_no_search_is_refused_naming_the_file(tiny_study, tmp_path):
    study, table = tiny_study
    search = rb.robust_search(study, TOL, rf.ranked(table, study, 2), starts=1, xatol=0.1, maxfev=3, inner_maxfev=2)
    path = tmp_path / "search.json"
    search_file.write_search(search, path)
    with pytest.raises(ValueError, match=r"search\.json: .*another tolerance"):
        search_file.read_search(path, dataclasses.replace(TOL, arm_length_mm=2.0))
    for text in ("", "{}", '{"format": "psr-robust-search/1"}', "[1, 2]"):
        path.write_text(text)
        with pytest.raises(ValueError, match=r"search\.json: cannot read the robust search"):
            search_file.read_search(path, TOL)


def test_box_scores_share_a_solve_per_design_and_give_the_objectives_values(tiny_study, monkeypatch):
    # Table III's later points at a box sample's (l, d) reuse its solve: the values are a
    # fresh evaluation's, and the solves are the distinct (l, d) of the box's points
    study, _ = tiny_study
    cleared = rb.with_clearance(study, TOL.clearance_r)
    x, half = np.array([0.97, 1.12, 30.2]), TOL.half_widths("III")
    solves = []
    real = objective.solve_grid
    monkeypatch.setattr(objective, "solve_grid", lambda *a, **k: solves.append(a[0]) or real(*a, **k))
    fn, many = rb.box_scores(cleared, "III")
    w = rb.worst_case(fn, x, half, maxfev=8, many=many)
    monkeypatch.setattr(objective, "solve_grid", real)
    fresh = rf.objective(cleared, "III")
    for p, value, ok in w.history:
        want = fresh(p)
        assert ok == want[1] and (value == pytest.approx(want[0], rel=1e-12) if ok else math.isnan(value))
    distinct = {(float(p[0]), float(p[1])) for p, _, _ in w.history}
    assert len(solves) == len(distinct) < len(w.history)
