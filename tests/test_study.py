"""The ranking logic on small hand-made inputs, and one real design row."""

import numpy as np
import pandas as pd
import pytest

from psr import study as st
from psr.config import study_from_dict

SMALL = study_from_dict({
    "slider_grid": {"heights": 60},
    "designs": {"arm_length": {"start": 0.9, "stop": 1.0, "step": 0.1},
                "platform_edge": {"start": 1.0, "stop": 1.2, "step": 0.1}},
    "ball_joint": {"mounting_angle_deg": {"start": 28, "stop": 32, "step": 2}},
    "ranking": {"top": 2},
})


def table(rows):
    """rows: (l, d, home, pieces, polygon area, [(bj area, bj pieces) per angle 28, 30, 32])."""
    out = []
    for l, d, home, pieces, poly, bj in rows:
        r = {"l": l, "d": d, "has_home_pose": home, "pieces": pieces, "area_deg2": poly + 100,
             "polygon_area_deg2": poly}
        for g, (a, p) in zip(SMALL.mounting_angles_deg, bj):
            ca, cp = st.ball_joint_columns(g)
            r[ca], r[cp] = a, p
        out.append(r)
    return pd.DataFrame(out)


def test_ranking_excludes_disjoint_and_homeless_designs():
    t = table([
        (0.9, 1.0, True, 1, 100.0, [(10, 1), (20, 1), (15, 1)]),
        (0.9, 1.1, True, 3, 900.0, [(90, 1), (90, 1), (90, 1)]),   # disjoint: out of both tables
        (0.9, 1.2, False, 0, 0.0, [(0, 0), (0, 0), (0, 0)]),
        (1.0, 1.0, True, 1, 300.0, [(50, 2), (40, 1), (5, 1)]),   # best one-piece angle is 30
        (1.0, 1.1, True, 1, 200.0, [(30, 1), (35, 1), (35, 1)]),   # tie: the smaller angle
        (1.0, 1.2, True, 1, 300.0, [(1, 1), (1, 1), (1, 1)]),      # ties 1.0/1.0 on area: smaller d first
    ])
    top, full = st.rank(t, SMALL)
    t2 = top[top.table == "II"]
    assert t2[["l", "d"]].values.tolist() == [[1.0, 1.0], [1.0, 1.2]]
    assert t2["area_deg2"].tolist() == [300.0, 300.0]
    t3 = top[top.table == "III"]
    assert t3[["l", "d", "gamma_deg"]].values.tolist() == [[1.0, 1.0, 30.0], [1.0, 1.1, 30.0]]
    assert t3["area_deg2"].tolist() == [40.0, 35.0]
    assert list(top.columns) == st.TOP_COLUMNS
    assert top.loc[0, "paper_l"] == 0.825 and top[top.table == "III"].iloc[0]["paper_gamma_deg"] == 30
    assert full.loc[(full.l == 0.9) & (full.d == 1.1), "rank_ii"].isna().all()
    assert len(full) == 6


def test_no_one_piece_ball_joint_workspace():
    t = table([(0.9, 1.0, True, 1, 100.0, [(10, 2), (20, 0), (15, 3)])])
    top, full = st.rank(t, SMALL)
    assert (top.table == "III").sum() == 0
    assert np.isnan(full.loc[0, "bj_gamma_deg"])


def test_score_design_matches_workspace_module():
    """A row's cell-rule areas are the plain union's; its boundary-rule areas are
    psr.workspace's (tests/test_boundary_area.py checks those), at least as large; the
    plain names carry the study's rule (boundary by default, cells on request)."""
    from dataclasses import replace

    from psr import Design
    from psr import workspace as ws

    row = st.score_design(SMALL, 1.0, 1.1)
    s = ws.sweep(Design(1.0, 1.1), SMALL.grid)
    v = s.valid(SMALL.constraints)
    polygon = ws.scoring_polygon(SMALL.polygon)
    cells, boundary = (lambda c: st.rule_column(c, "cells")), (lambda c: st.rule_column(c, "boundary"))
    assert row[cells("polygon_area_deg2")] == pytest.approx(ws.area(s, v, polygon, method="union"), rel=1e-9)
    assert row[cells("area_deg2")] == pytest.approx(ws.area(s, v, method="union"), rel=1e-9)
    ca, cp = st.ball_joint_columns(30)
    bj = ws.Constraints(ball_joint=True)
    assert row[cells(ca)] == pytest.approx(ws.area(s, s.valid(bj, 30), method="union"), rel=1e-9)
    assert row[cp] == 1
    want = ws.workspace_areas(s, SMALL.constraints, polygon)
    assert (row[boundary("area_deg2")], row[boundary("polygon_area_deg2")]) == pytest.approx(want, rel=1e-12)
    assert row[boundary(ca)] == pytest.approx(ws.workspace_areas(s, bj, gamma_deg=30)[0], rel=1e-12)
    for column in ("area_deg2", "polygon_area_deg2", ca):
        assert row[column] == row[boundary(column)] > row[cells(column)]
    by_cells = st.score_design(replace(SMALL, area_rule="cells"), 1.0, 1.1)
    for column in ("area_deg2", "polygon_area_deg2", ca):
        assert by_cells[column] == row[cells(column)]


def test_design_without_home_pose_scores_zero():
    row = st.score_design(SMALL, 0.2, 1.0)
    assert row["has_home_pose"] is False and row["pieces"] == 0 and row["polygon_area_deg2"] == 0


def test_sweep_tables_must_agree(tmp_path):
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    pd.DataFrame({"l": [1], "d": [1]}).to_csv(a, index=False)
    pd.DataFrame({"l": [1], "x": [1]}).to_csv(b, index=False)
    with pytest.raises(ValueError, match="columns differ"):
        st.read_sweep_tables([a, b])


def near_optimum(arm, edge, angles):
    return study_from_dict({
        "designs": {"arm_length": arm, "platform_edge": edge},
        "ball_joint": {"mounting_angle_deg": angles},
    })


def test_table_ii_near_the_papers_optimum():
    """The paper's study at full resolution, over the designs around its Table II optimum:
    rank 1 within 0.05 of the paper's l (0.825) and on l + d = 2.15 +- 0.025; area within
    10 % of 4551.9 deg^2 (our scoring polygon stands in for the paper's)."""
    s = near_optimum({"start": 0.775, "stop": 0.875, "step": 0.05}, {"start": 1.275, "stop": 1.375, "step": 0.05},
                     {"start": 30, "stop": 30, "step": 1})
    rows = [st.score_design(s, l, d) for l in s.arm_lengths for d in s.platform_edges]
    top, _ = st.rank(pd.DataFrame(rows), s)
    first = top[top.table == "II"].iloc[0]
    assert first.l == pytest.approx(0.825, abs=0.05)
    assert first.l + first.d == pytest.approx(2.15, abs=0.025)
    assert first.area_deg2 == pytest.approx(4551.9, rel=0.10)


def test_table_iii_near_the_papers_optimum():
    """Around the paper's Table III optimum (l = 0.975, d = 1.15, gamma = 30, 2816.5 deg^2):
    rank 1 with l in [0.95, 1.0], d in [1.05, 1.175], gamma in [29, 34], area within 3 %."""
    s = near_optimum({"start": 0.95, "stop": 1.0, "step": 0.025}, {"start": 1.075, "stop": 1.175, "step": 0.025},
                     {"start": 27, "stop": 35, "step": 1})
    rows = [st.score_design(s, l, d) for l in s.arm_lengths for d in s.platform_edges]
    top, _ = st.rank(pd.DataFrame(rows), s)
    first = top[top.table == "III"].iloc[0]
    assert 0.95 <= first.l <= 1.0 and 1.05 <= first.d <= 1.175 and 29 <= first.gamma_deg <= 34
    assert first.area_deg2 == pytest.approx(2816.5, rel=0.03)


def test_sweep_rows_are_written_as_pandas_writes_them(tmp_path):
    """Sweep jobs write their rows without pandas: the bytes of write_csv, with a design
    without a home pose among them."""
    study = study_from_dict({"slider_grid": {"heights": 30},
                             "designs": {"arm_length": {"start": 0.5, "stop": 0.5, "step": 0.1},
                                         "platform_edge": {"start": 0.5, "stop": 1.5, "step": 0.5}}})
    rows = st.sweep_rows(study, 0.5)
    assert not all(r["has_home_pose"] for r in rows) and any(r["has_home_pose"] for r in rows)
    st.write_rows_csv(rows, tmp_path / "rows.csv")
    st.write_csv(pd.DataFrame(rows), tmp_path / "pandas.csv")
    assert (tmp_path / "rows.csv").read_bytes() == (tmp_path / "pandas.csv").read_bytes()
    assert list(st.sweep_arm_length(study, 0.5).columns) == list(rows[0])


def test_stage_times_add_up():
    before = dict(st.STAGE_CPU_S)
    st.score_design(SMALL, 1.0, 1.1)
    spent = {k: st.STAGE_CPU_S[k] - before[k] for k in before}
    assert set(spent) == {"solver", "pose", "areas", "rest", "forces"}  # forces: the optional force column
    assert all(v >= 0 for v in spent.values()) and spent["solver"] > 0 and spent["forces"] == 0  # not asked for


def test_the_optional_force_column():
    """The largest static belt force per unit payload weight over the scored workspace:
    equal to the force map's over the same points, at least the home pose's third, a
    stride that never exceeds it, and no column unless asked for."""
    import numpy as np

    from psr import dynamics
    from psr import workspace as ws
    from psr.config import study_from_dict
    from psr.design import Design
    from psr.study import score_design

    base = {"slider_grid": {"heights": 80}}
    assert "payload_force_ratio" not in score_design(study_from_dict(base), 0.975, 1.15)
    every = study_from_dict({**base, "study_forces": {"payload_force_stride": 1}})
    row = score_design(every, 0.975, 1.15)
    design = Design(l=0.975, d=1.15)
    sweep = ws.sweep(design, every.grid)
    scored = sweep.valid(every.constraints) & ws.inside(sweep, ws.scoring_polygon(every.polygon))
    payload = dynamics.Masses(payload_kg=2.0, payload_com_m=(0, 0, 0), payload_inertia_kgm2=(0, 0, 0), platform_kg=0,
                              arm_kg=0, carriage_kg=0, counterweight_kg=0)
    fmap = dynamics.force_map(design, 0.4, payload, sweep=sweep)
    assert row["payload_force_ratio"] == pytest.approx(np.nanmax(fmap.payload_ratio[scored]), rel=1e-9)
    assert row["payload_force_ratio"] > 1 / 3
    coarse = score_design(study_from_dict({**base, "study_forces": {"payload_force_stride": 3}}), 0.975, 1.15)
    assert row["payload_force_ratio"] * 0.95 < coarse["payload_force_ratio"] <= row["payload_force_ratio"]


def test_every_eligible_design_is_ranked_top_keeps_ranking_top():
    """study.csv ranks every eligible design (issue 23: only ranking.top had ranks);
    top6.csv is still the first ranking.top of each table, in the same order."""
    t = table([
        (0.9, 1.0, True, 1, 100.0, [(10, 1), (20, 1), (15, 1)]),
        (0.9, 1.1, True, 3, 900.0, [(90, 1), (90, 1), (90, 1)]),   # disjoint: no rank
        (0.9, 1.2, False, 0, 0.0, [(0, 0), (0, 0), (0, 0)]),       # no home pose: no rank
        (1.0, 1.0, True, 1, 300.0, [(50, 2), (40, 1), (5, 1)]),
        (1.0, 1.1, True, 1, 200.0, [(30, 1), (35, 1), (35, 1)]),
        (1.0, 1.2, True, 1, 250.0, [(1, 2), (1, 3), (1, 0)]),      # no one-piece ball-joint area
    ])
    top, full = st.rank(t, SMALL)
    at = lambda l, d, c: full.loc[(full.l == l) & (full.d == d), c].iloc[0]  # noqa: E731
    assert [at(l, d, "rank_ii") for l, d in ((1.0, 1.0), (1.0, 1.2), (1.0, 1.1), (0.9, 1.0))] == [1, 2, 3, 4]
    assert [at(l, d, "rank_iii") for l, d in ((1.0, 1.0), (1.0, 1.1), (0.9, 1.0))] == [1, 2, 3]
    assert pd.isna(at(1.0, 1.2, "rank_iii")) and pd.isna(at(0.9, 1.1, "rank_ii")) and pd.isna(at(0.9, 1.2, "rank_ii"))
    assert full["rank_ii"].notna().sum() == 4 and full["rank_iii"].notna().sum() == 3
    assert len(top[top.table == "II"]) == SMALL.top and len(top[top.table == "III"]) == SMALL.top
    assert top[top.table == "II"][["l", "d"]].values.tolist() == [[1.0, 1.0], [1.0, 1.2]]
    assert top[top.table == "III"][["l", "d"]].values.tolist() == [[1.0, 1.0], [1.0, 1.1]]
