"""The study beyond its grid (psr/refine.py): Richardson extrapolation on synthetic
sequences, the optimiser on a synthetic objective and on a tiny real study, the
convergence table, the polygon ensemble, the refine config and the figures."""

import math

import numpy as np
import pandas as pd
import pytest

from psr import config, plotting
from psr import extrapolation, objective
from psr import refine as rf
from psr import study as st

#: The study's slider grids of the convergence study: 100 ... 800 heights over 5 r (the
#: steps do not halve exactly: 5/99, 5/199, 5/399, 5/799).
STEPS = np.array([5.0 / (n - 1) for n in (100, 200, 400, 800)])
PNG = b"\x89PNG\r\n\x1a\n"


# -- Richardson ------------------------------------------------------------------------

@pytest.mark.parametrize("p", [1.0, 2.0])
def test_richardson_recovers_limit_and_order(p):
    # A* + C h^p plus a higher-order term the model leaves out, D h^(p+1) with D h / C
    # about 0.017 at the middle grid: that shifts the observed order by about as much
    # (measured 0.018 at p = 1, 0.014 at p = 2, so 0.03 here); the limit is at least 20
    # times closer to A* than the finest area (measured 57 and 130 times), and the error
    # covers it without being larger than the finest grid's own error.
    limit, c, d = 2860.0, -3000.0, 2000.0
    a = limit + c * STEPS ** p + d * STEPS ** (p + 1)
    ex = extrapolation.richardson(a, STEPS, assumed_order=1.0)
    assert not ex.assumed and ex.status == "observed"
    assert ex.order == pytest.approx(p, abs=0.03)
    finest = abs(a[-1] - limit)
    assert abs(ex.limit - limit) < finest / 20
    assert abs(ex.limit - limit) <= ex.error < finest


def test_observed_order_with_uneven_steps():
    # the steps do not halve exactly; the order is solved for, not log2 of a ratio
    a = 10.0 + 3.0 * STEPS[1:] ** 1.5
    assert extrapolation.observed_order(a, STEPS[1:]) == pytest.approx(1.5, abs=1e-9)
    assert math.isnan(extrapolation.observed_order([1.0, 2.0, 1.5], STEPS[1:]))  # not monotone


@pytest.mark.parametrize("p, c, sigma, at_least", [
    # noise 2.7 % of the finest grid's change (18.8 deg^2 at p = 1): every draw covered
    (1.0, -3000.0, 0.5, 200),
    # 11 % and 53 % of it: measured 172 and 179 of 200 covered (86 %, 90 %)
    (1.0, -3000.0, 2.0, 160),
    (1.0, -3000.0, 10.0, 160),
    # p = 2, the finest change 0.047: noise 4 %, 11 % and 42 % of it (measured 198, 193, 189)
    (2.0, -400.0, 0.002, 190),
    (2.0, -400.0, 0.005, 180),
    (2.0, -400.0, 0.02, 175),
])
def test_richardson_error_covers_the_limit_with_noise(p, c, sigma, at_least):
    # 200 seeded draws: how often |limit - A*| <= error. The thresholds sit a few
    # binomial standard deviations (about 5 draws at 90 %) below the measured counts.
    limit = 4320.0
    covered = 0
    for seed in range(200):
        a = limit + c * STEPS ** p + np.random.default_rng(seed).normal(0.0, sigma, 4)
        ex = extrapolation.richardson(a, STEPS, assumed_order=p)
        covered += abs(ex.limit - limit) <= ex.error
    assert covered >= at_least


def test_richardson_degenerate_sequences():
    # not monotone: the assumed order, an error at least the spread of the finest three
    a = [4300.0, 4310.0, 4309.0, 4309.6]
    ex = extrapolation.richardson(a, STEPS, assumed_order=2.0)
    assert ex.assumed and ex.used_order == 2.0 and ex.status == "assumed"
    assert ex.error >= max(a[1:]) - min(a[1:])
    # an observed order far from 1 or 2 (here about 6): not trusted
    a = 100.0 + 5.0 * STEPS ** 6
    ex = extrapolation.richardson(a, STEPS, assumed_order=1.0)
    assert ex.assumed and ex.order > extrapolation.ORDER_RANGE[1] and ex.error >= 3 * abs(a[-1] - ex.limit)
    # converged
    ex = extrapolation.richardson([5.0, 7.0, 7.0, 7.0], STEPS)
    assert ex.limit == 7.0 and ex.error == 0.0 and ex.status == "converged"
    # three grids: the model is unchecked, the error is the whole correction
    a = 10.0 + 3.0 * STEPS[1:]
    ex = extrapolation.richardson(a, STEPS[1:])
    assert ex.limit == pytest.approx(10.0) and ex.error == pytest.approx(abs(a[-1] - ex.limit))
    for bad in (([1.0, 2.0], STEPS[:2]), ([1.0, 2.0, 3.0], STEPS[::-1][:3]), ([1.0, np.nan, 2.0], STEPS[:3])):
        with pytest.raises(ValueError):
            extrapolation.richardson(*bad)


# -- the optimiser ---------------------------------------------------------------------

def _bowl(centre, widths, peak=4000.0, feasible=lambda x: True):
    def fn(x):
        x = np.asarray(x, float)
        if not feasible(x):
            return math.nan, False
        return peak - float(np.sum(((x - centre) / widths) ** 2)), True
    return fn


def test_maximise_finds_a_smooth_optimum():
    # the optimum between grid points, in scaled units (0.3, -0.4, 0.6) from the start:
    # xatol 1e-3 of a step; found to 0.01 of a step (Nelder-Mead's stopping size is not
    # an error bound, ten times it is ample on a quadratic)
    centre = np.array([0.8325, 1.315, 30.6])
    scale = np.array([0.025, 0.025, 1.0])
    fn = _bowl(centre, np.array([0.05, 0.08, 2.0]))
    x, v, history = rf.maximise(fn, [0.825, 1.325, 30.0], [0.5, 0.5, 20], [1.5, 1.5, 45], scale, xatol=1e-3,
                                fatol=1e-9, maxfev=400)
    assert np.all(np.abs((x - centre) / scale) < 0.01)
    assert v == pytest.approx(4000.0, abs=1e-3)
    assert np.allclose(history[0][0], [0.825, 1.325, 30.0])  # the start is evaluated first


def test_maximise_respects_bounds_and_feasibility():
    # the bowl's centre lies beyond l + d <= 2.15 and above the upper bound of d
    fn = _bowl(np.array([0.9, 1.6]), np.array([0.05, 0.05]), feasible=lambda x: x[0] + x[1] <= 2.15)
    x, v, history = rf.maximise(fn, [0.8, 1.3], [0.5, 0.5], [1.5, 1.4], [0.025, 0.025], xatol=1e-4, maxfev=400)
    assert x[0] + x[1] <= 2.15 + 1e-12 and x[1] <= 1.4
    assert all(0.5 <= h[0][0] <= 1.5 and 0.5 <= h[0][1] <= 1.4 for h in history)
    assert any(not ok for _, _, ok in history)  # it met the infeasible side and stayed off it
    # on the constraint, toward the centre: within 1e-3 of l + d = 2.15
    assert x[0] + x[1] == pytest.approx(2.15, abs=1e-3)


def test_refined_is_never_below_the_grid_optimum(tiny_study):
    study, table = tiny_study
    top = rf.ranked(table, study, 3)
    for name, column in (("II", "polygon_area_deg2"), ("III", "bj_area_deg2")):
        starts = rf.starts_of(top, name, 2)
        r = rf.refine(study, name, starts, xatol=0.05, maxfev=40)
        first = top[(top["table"] == name) & (top["rank"] == 1)].iloc[0]
        # the grid optimum is rescored at the same grid: the same number to 1e-9
        assert r.start_area == pytest.approx(float(first["area_deg2"]), rel=1e-9)
        assert r.best_area >= r.start_area
        lower, upper, _ = rf.design_bounds(study, name)
        assert np.all(np.asarray(r.best) >= lower - 1e-12) and np.all(np.asarray(r.best) <= upper + 1e-12)
        # the best point is a recorded, feasible evaluation whose score it reports
        best = r.path[r.path["feasible"] & np.isclose(r.path["area_deg2"], r.best_area, rtol=0, atol=1e-9)]
        assert len(best) >= 1 and list(r.path.columns) == rf.PATH_COLUMNS
        again = rf.objective(study, name)(r.best)
        assert again[1] and again[0] == pytest.approx(r.best_area, rel=1e-12)
    table_iii = rf.optimum_table([r])
    assert list(table_iii.columns) == rf.OPTIMUM_COLUMNS and table_iii["gamma_deg"].notna().all()


def test_objective_refuses_an_unknown_table(tiny_study):
    with pytest.raises(ValueError, match="table"):
        rf.objective(tiny_study[0], "IV")


#: Designs of every kind at the tiny study's 40 x 40 grid (found by scoring them): no home
#: pose, a home pose and no workspace, 11 pieces, 2 pieces, one piece with some mounting
#: angles in pieces, Table III's optimum.
KINDS = ((0.5, 0.5), (0.6, 0.8), (0.7, 1.5), (1.5, 1.1), (1.0, 0.5), (0.975, 1.125))


def _whole_pose_sweep(design, grid, *, solution=None, ball_joint=True):
    """A sweep as before issue 25's split: sweep_pose's eight outputs over the whole grid at once."""
    from psr import workspace as ws

    h = grid.heights
    sol = ws.solve_grid(design, h, h, grid.h1) if solution is None else solution
    pose = ws.grid_outputs("sweep_pose", sol, design.params)
    gmin, gmax = np.degrees(pose.pop("gamma_min")), np.degrees(pose.pop("gamma_max"))
    return ws.Sweep(design=design, grid=grid, solution=sol, gamma_min_deg=gmin, gamma_max_deg=gmax, **pose)


@pytest.mark.parametrize("rule", ["boundary", "cells"])
@pytest.mark.parametrize("pose", ["lean", "whole"])
def test_design_scores_are_score_designs_numbers(tiny_study, rule, pose, monkeypatch):
    # the optimiser's lean score skips the areas it does not read (and Table II the ball
    # joint's outputs, Table III them away from the workspace): what it returns must be
    # score_design's row, feasibility and area, bit for bit, for every kind of design and
    # both rules; "whole": score_design on the whole grid's sweep_pose, as before the split
    import dataclasses

    from psr import workspace as ws

    gammas = (20.0, 30.0, 30.47066875, 40.0, 45.0)
    study = dataclasses.replace(tiny_study[0], area_rule=rule, mounting_angles_deg=gammas)
    seen = set()
    for l, d in KINDS:
        with monkeypatch.context() as m:
            if pose == "whole":
                m.setattr(ws, "sweep", _whole_pose_sweep)
            row = st.score_design(study, l, d)
        one = bool(row["has_home_pose"]) and row["pieces"] == 1
        want = {"II": [(float(row["polygon_area_deg2"]) if one else math.nan, one)], "III": []}
        for g in gammas:
            a, p = st.ball_joint_columns(g)
            ok = one and row[p] == 1
            want["III"].append((float(row[a]) if ok else math.nan, ok))
        for table, gs in (("II", ()), ("III", gammas)):
            got = objective.design_scores(study, table, l, d, gs)
            assert [ok for _, ok in got] == [ok for _, ok in want[table]]
            for (v, ok), (w, _) in zip(got, want[table]):
                assert (v == w) if ok else math.isnan(v)
                seen.add(ok)
        for g, w in zip(gammas, want["III"]):  # one angle at a time, as the optimiser asks
            v, ok = rf.objective(study, "III")((l, d, g))
            assert ok == w[1] and ((v == w[0]) if ok else math.isnan(v))
    assert seen == {True, False}


# -- convergence -----------------------------------------------------------------------

def test_convergence_table(tiny_study):
    study, table = tiny_study
    designs = rf.convergence_designs(rf.ranked(table, study, 2), 2)
    # two ranks per table and the paper's twelve, the paper's Table III rank 1
    # (0.975, 1.15, 30) ranked by us too
    assert set(designs["source"]) <= {"study", "paper", "study+paper"}
    assert (designs["paper_rank"].notna()).sum() == 12 and (designs["rank"].notna()).sum() == 4
    few = designs[(designs["source"] != "paper") | (designs["paper_rank"] == 1)]
    conv = rf.convergence(study, few, (20, 30, 40))
    assert list(conv.columns) == rf.CONVERGENCE_COLUMNS
    assert len(conv) == 3 * len(few) and sorted(conv["heights"].unique()) == [20, 30, 40]
    per = conv.groupby(["table", "l", "d", "gamma_deg"], dropna=False)
    assert (per["extrapolated_area_deg2"].nunique() == 1).all() and (per["error_deg2"].min() >= 0).all()
    # each row's area is the study's score at that grid
    r = conv[(conv["table"] == "II") & (conv["heights"] == 30)].iloc[0]
    row = st.score_design(rf.with_grid(study, 30), r["l"], r["d"])
    assert r["area_deg2"] == pytest.approx(row["polygon_area_deg2"], rel=1e-12)
    iii = conv[conv["table"] == "III"]
    assert iii["best_gamma_deg"].between(29, 31).all()


def test_separations_add_the_errors():
    rows = []
    for k, (limit, error) in enumerate([(100.0, 1.0), (97.0, 1.0), (96.5, 0.4), (90.0, 0.1)], start=1):
        rows.append({"table": "II", "rank": k, "paper_rank": pd.NA, "l": 1.0, "d": float(k), "gamma_deg": np.nan,
                     "extrapolated_area_deg2": limit, "error_deg2": error})
    sep = rf.separations(pd.DataFrame(rows))
    # 3 > 1 + 1; 0.5 < 1 + 0.4; 6.5 > 0.4 + 0.1; last: no next
    assert sep["separated_from_next"].tolist() == [True, False, True, None]
    assert sep["separated_from_first"].tolist() == [None, True, True, True]


# -- the scoring polygon ---------------------------------------------------------------

def test_polygon_ensemble_is_seeded_and_bounded(tiny_study):
    study = tiny_study[0]
    a = rf.polygon_ensemble(study.polygon, 5, 2.0, seed=3)
    assert a == rf.polygon_ensemble(study.polygon, 5, 2.0, seed=3) != rf.polygon_ensemble(study.polygon, 5, 2.0, 4)
    for member in a:
        moved = np.hypot(*(np.asarray(member) - np.asarray(study.polygon)).T)
        assert moved.max() <= 2.0 and moved.max() > 0.1


def test_polygon_sensitivity(tiny_study):
    study, table = tiny_study
    cand = rf.ranked(table, study, 3)
    cand = cand[cand["table"] == "II"].sort_values("rank")[["l", "d"]].to_numpy()
    sens, vertices = rf.polygon_sensitivity(study, cand, members=2, shift_deg=3.0, seed=1)
    assert list(sens.columns) == rf.SENSITIVITY_COLUMNS and len(sens) == 3 * len(cand)
    nominal = sens[sens["member"] == 0]
    assert nominal["rank"].tolist() == nominal["nominal_rank"].tolist() == [1, 2, 3]  # the study's own ranking
    for _, m in sens.groupby("member"):
        assert sorted(m["rank"]) == [1, 2, 3]
    assert sorted(vertices["member"].unique()) == [0, 1, 2]
    survive = rf.survivors(sens, top=2)
    assert list(survive["nominal_rank"]) == [1, 2] and survive["worst_rank"].ge(survive["best_rank"]).all()
    assert 2 <= rf.deepest_entrant(sens, top=2) <= 3


@pytest.mark.parametrize("rule", ["boundary", "cells"])
def test_polygon_areas_are_score_designs_under_each_polygon(tiny_study, rule):
    # the ensemble solves each design once for all its polygons: each area must be the
    # polygon_area_deg2 of score_design under that polygon, to the last bit, for every
    # kind of design (no home pose, in pieces, one piece) and both area rules
    import dataclasses

    study = dataclasses.replace(tiny_study[0], area_rule=rule, mounting_angles_deg=())
    polygons = [study.polygon, *rf.polygon_ensemble(study.polygon, 3, 4.0, seed=2)]
    moved = 0  # designs whose area the polygons move: a mix-up of polygons would show there
    for l, d in KINDS:
        got = st.polygon_areas(study, l, d, polygons)
        want = [float(st.score_design(dataclasses.replace(study, polygon=p), l, d)["polygon_area_deg2"])
                for p in polygons]
        assert got == want
        moved += len(set(want)) > 1
    assert moved >= 2


@pytest.mark.parametrize("rule", ["boundary", "cells"])
def test_a_score_by_the_studys_rule_alone_is_the_full_rows(tiny_study, rule):
    # the convergence study reads only the study's own rule: its lean row must hold the
    # full row's numbers to the last bit under every key it has, and lack the other rule's
    import dataclasses

    study = dataclasses.replace(tiny_study[0], area_rule=rule, mounting_angles_deg=(20.0, 30.0, 40.0))
    other = "cells" if rule == "boundary" else "boundary"
    for l, d in KINDS:
        full, lean = st.score_design(study, l, d), st.score_design(study, l, d, every_rule=False)
        assert {k: full[k] for k in lean} == lean
        assert set(full) - set(lean) == {k for k in full if k.startswith(other + "_")} != set()


# -- config ----------------------------------------------------------------------------

@pytest.mark.parametrize("refine, key", [
    ({"convergence_heights": [100, 100, 400]}, "refine.convergence_heights"),
    ({"convergence_heights": [100, 200]}, "refine.convergence_heights"),
    ({"convergence_heights": [100, 200, 99999]}, "refine.convergence_heights"),
    ({"polygon_shift_deg": -1}, "refine.polygon_shift_deg"),
    ({"starts": 0}, "refine.starts"),
    ({"seeds": 1}, "refine"),
])
def test_bad_refine_config_names_the_key(refine, key):
    with pytest.raises(config.ConfigError) as err:
        config.refine_from_dict({"refine": refine}, "c.yaml")
    assert err.value.key == key and str(err.value).startswith(f"c.yaml: {key}: ")


def test_refine_defaults_are_the_config_files():
    ours = config.refine_from_dict(config.read_yaml(config.SCHEMA_PATH.parents[1] / "config.yaml"))
    assert ours == rf.Refine() == config.refine_from_dict({})


# -- figures ---------------------------------------------------------------------------

def _panels(fig):
    return [a for a in fig.axes if a.get_label() != "<colorbar>" and a.get_xlabel()]


def test_optimum_figure_marks_grid_path_and_optima(tmp_path, drawn):
    ls = ds = np.linspace(0.9, 1.1, 7)
    maps, paths = {}, []
    for table in ("II", "III"):
        ll, dd = np.meshgrid(ls, ds)
        maps[table] = pd.DataFrame({"table": table, "l": ll.ravel(), "d": dd.ravel(), "gamma_deg": 30.0,
                                    "area_deg2": 4000 - 1e4 * ((ll - 1.01) ** 2 + (dd - 0.99) ** 2).ravel()})
        paths.append(pd.DataFrame({"table": table, "start": 0, "evaluation": range(3), "l": [1.0, 1.005, 1.01],
                                   "d": [1.0, 0.995, 0.99], "gamma_deg": 30.0, "area_deg2": [3999.0, 3999.5, 4000.0],
                                   "feasible": True, "best": True}))
    optimum = pd.DataFrame([["II", 1.01, 0.99, np.nan, 4000.0, 1.0, 1.0, np.nan, 3999.0],
                            ["III", 1.01, 0.99, 30.0, 4000.0, 1.0, 1.0, 30.0, 3999.0]], columns=rf.OPTIMUM_COLUMNS)
    plotting.plot_optimum(maps, pd.concat(paths), optimum, np.arange(0.5, 1.51, 0.025), np.arange(0.5, 1.51, 0.025),
                          tmp_path / "o.png")
    assert (tmp_path / "o.png").read_bytes()[:8] == PNG
    fig = drawn[0]
    panels = _panels(fig)
    assert len(panels) == 2
    for ax in panels:
        gids = {line.get_gid(): line for line in ax.get_lines()}
        assert {"design grid", "path", "grid optimum", "continuous optimum"} <= set(gids)
        assert list(gids["continuous optimum"].get_xdata()) == [1.01]
        assert len(gids["design grid"].get_xdata()) == 81  # the 9 x 9 design-grid points inside the map
    (legend,) = fig.legends
    assert [t.get_text() for t in legend.get_texts()] == ["design grid", "optimiser paths (best so far)",
                                                          "grid optimum", "continuous optimum"]


def test_convergence_and_sensitivity_figures(tmp_path, drawn):
    rows = []
    for table, designs in (("II", [(1, 0.8, 1.3), (2, 0.85, 1.3), (pd.NA, 1.05, 1.1)]),
                           ("III", [(1, 0.975, 1.1), (pd.NA, 0.975, 1.15)])):
        for k, l, d in designs:
            for n in (100, 200, 400):
                rows.append({"table": table, "l": l, "d": d, "gamma_deg": np.nan if table == "II" else 30.0,
                             "heights": n, "area_deg2": 4000 - 1e4 / n, "extrapolated_area_deg2": 4000.0,
                             "error_deg2": 2.0, "rank": k, "paper_rank": 1 if pd.isna(k) else pd.NA,
                             "source": "paper" if pd.isna(k) else "study"})
    plotting.plot_convergence(pd.DataFrame(rows), tmp_path / "c.png")
    panels = _panels(drawn[0])
    assert len(panels) == 2
    assert [len(ax.get_legend().get_texts()) for ax in panels] == [3, 2]
    sens = pd.DataFrame({"member": np.repeat([0, 1, 2], 3), "l": np.tile([0.8, 0.85, 0.9], 3), "d": 1.3,
                         "nominal_rank": np.tile([1, 2, 3], 3), "rank": [1, 2, 3, 2, 1, 3, 1, 3, 2],
                         "area_deg2": 4000.0})
    square = [(-30, -30), (30, -30), (30, 30), (-30, 30)]
    vertices = pd.DataFrame([{"member": m, "vertex": k, "roll_deg": x + m, "pitch_deg": y}
                             for m in range(3) for k, (x, y) in enumerate(square)])
    plotting.plot_polygon_sensitivity(sens, vertices, tmp_path / "s.png", top=3)
    left, right = _panels(drawn[1])
    assert [line.get_gid() for line in left.get_lines()] == ["nominal", "member", "member"]
    (ranks,) = [line for line in right.get_lines() if line.get_gid() == "ranks"]
    assert sorted(ranks.get_ydata()) == [1, 1, 2, 2, 3, 3]  # the two members' ranks


def test_an_ensemble_that_cannot_be_drawn_is_refused_not_drawn_for_ever():
    """A thin zigzag polygon of many vertices: any shift of 30 deg makes it cross itself.
    The ensemble gives up after its bounded number of draws, naming the key."""
    x = np.linspace(-40, 40, 200)
    zigzag = [(xi, 0.5 * (k % 2)) for k, xi in enumerate(x)] + [(40, -1.0), (-40, -1.0)]
    with pytest.raises(ValueError, match="refine.polygon_shift_deg"):
        rf.polygon_ensemble(zigzag, 2, 30.0, seed=1)


def test_richardson_survives_steps_of_any_scale_and_refuses_nonsense_orders():
    """Steps of 1e-300 underflowed h^p (scipy then gave up on a NaN); an assumed order of
    0 or NaN, or a reversed order range, gave NaN or infinite limits."""
    h = np.array([4e-300, 2e-300, 1e-300, 0.5e-300])
    e = extrapolation.richardson(10.0 - h / 1e-300, h)
    assert e.limit == pytest.approx(10.0, rel=1e-12) and e.order == pytest.approx(1.0, abs=1e-6)
    for bad in (0.0, -1.0, math.nan):
        with pytest.raises(ValueError, match="positive assumed order"):
            extrapolation.richardson([1.0, 2.0, 1.5, 1.7], [4, 3, 2, 1], assumed_order=bad)
    with pytest.raises(ValueError, match="order range"):
        extrapolation.richardson([1.0, 2.0, 1.5, 1.7], [4, 3, 2, 1], order_range=(3.0, 0.5))


def test_both_tables_side_by_side_are_the_tables_one_after_the_other(tiny_study):
    """run_optimum over two worker processes (the workflow's threads: 2) gives the same
    optimum, path and maps, bit for bit, as one process."""
    study, table = tiny_study
    settings = config.refine_from_dict({"refine": {"starts": 2, "max_evaluations": 30, "map_points": 5}})
    one = rf.run_optimum(study, settings, table, processes=1)
    two = rf.run_optimum(study, settings, table, processes=2)
    for a, b in zip(one, two):
        pd.testing.assert_frame_equal(a, b, check_exact=True)
    assert set(one[0]["table"]) == {"II", "III"} and len(one[1]) > 0 and len(one[2]) == 2 * 5 * 5
