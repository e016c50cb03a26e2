"""The design explorer (psr.explorer, reports/explorer.html): its data from a tiny study,
its errors, and the page itself in a headless browser (skipped, saying what to install,
where there is none)."""

import json
import shutil

import numpy as np
import pandas as pd
import pytest
import shapely

import psr.config
from psr import explorer, files, plotting, study as st
from psr.plotting import EXPLORER_DIV

# A tiny study: 3 x 3 designs on a 24 x 24 slider grid, with the force column; plus the
# paper's Table III rank 1 (0.975, 1.15) and a design with no home pose (0.5, 0.5).
TINY = {
    "slider_grid": {"heights": 24},
    "designs": {"arm_length": {"start": 0.9, "stop": 1.0, "step": 0.05},
                "platform_edge": {"start": 1.1, "stop": 1.2, "step": 0.05}},
    "ball_joint": {"mounting_angle_deg": {"start": 28, "stop": 32, "step": 2}},
    "ranking": {"top": 3},
    "study_forces": {"payload_force_stride": 6},
}
EXTRA = ((0.975, 1.15), (0.5, 0.5))


@pytest.fixture(scope="module")
def tiny():
    study = psr.config.study_from_dict(TINY, "TINY")
    rows = [row for l in study.arm_lengths for row in st.sweep_rows(study, l)]
    rows += [st.score_design(study, l, d) for l, d in EXTRA]
    _, table = st.rank(pd.DataFrame(rows), study)
    return study, table


@pytest.fixture(scope="module")
def data(tiny):
    study, table = tiny
    return explorer.explorer_data(study, table)


def _index(table, l, d):
    return int(np.flatnonzero(np.isclose(table["l"], l) & np.isclose(table["d"], d))[0])


def test_every_design_has_its_record(tiny, data):
    study, table = tiny
    assert len(data["designs"]) == len(table) == 11
    for record, (_, row) in zip(data["designs"], table.iterrows()):
        assert (record["l"], record["d"]) == (row["l"], row["d"])
        assert record["polygon_area_deg2"] == pytest.approx(row["polygon_area_deg2"])
        assert record["payload_force_ratio"] == (None if np.isnan(row["payload_force_ratio"])
                                                 else pytest.approx(row["payload_force_ratio"]))
        assert record["rank_ii"] == (None if pd.isna(row["rank_ii"]) else int(row["rank_ii"]))
    assert data["force_column"]
    # every eligible design is ranked (issue 23), not only the first ranking.top
    eligible = [r for r in data["designs"] if r["status"] == "one_piece"]
    assert sorted(r["rank_ii"] for r in data["designs"] if r["rank_ii"]) == list(range(1, len(eligible) + 1))
    assert len(eligible) > study.top
    none = data["designs"][_index(table, 0.5, 0.5)]
    assert none["status"] == "no_home_pose" and none["ii"]["roll"] == [] and none["outline_heights"] is None


def test_an_outline_is_its_workspace(tiny, data):
    """The outline's area is the study's raw cell-rule area (Eqs. 14 and 16) on the same grid, to the
    simplification: a 0.25 deg tolerance on a boundary of some 250 deg moves at most
    about 0.25 * 250 deg^2, a few per cent of the ~2000 deg^2 here; 0.1 deg rounding less."""
    study, table = tiny
    checked = 0
    for record, (_, row) in zip(data["designs"], table.iterrows()):
        if record["status"] != "one_piece":
            continue
        xy = np.array([record["ii"]["roll"], record["ii"]["pitch"]], dtype=float).T
        rings = np.split(xy, np.flatnonzero(np.isnan(xy[:, 0])))
        area = shapely.Polygon(rings[0]).area - sum(shapely.Polygon(r[1:]).area for r in rings[1:])
        # the outline is the region of whole cells: the cell rule's area (the study ranks by the
        # boundary rule, which adds the cut cells' parts)
        assert area == pytest.approx(row["cells_area_deg2"], rel=0.04)
        if record["bj_area_deg2"] is not None:
            assert record["bj"]["roll"] and record["bj_gamma_deg"] in study.mounting_angles_deg
        assert record["outline_heights"] == study.grid.n
        checked += 1
    assert checked >= 5


def test_a_coarser_outline_grid_keeps_the_ranked_and_paper_designs_at_the_study_grid(tiny):
    study, table = tiny
    data = explorer.explorer_data(study, table, outline_heights=12, processes=2)
    assert data["outline_heights"] == 12 and data["study_heights"] == study.grid.n
    for k, record in enumerate(data["designs"]):
        if record["status"] == "no_home_pose":
            continue
        fine = (any(1 <= (record[c] or 0) <= study.top for c in ("rank_ii", "rank_iii"))
                or any(p["index"] == k for p in data["paper"]))
        assert record["outline_heights"] == (study.grid.n if fine else 12)
    # the paper's designs that are in the table are found there (0.975, 1.15 at least)
    marked = {(p["table"], p["rank"]): p["index"] for p in data["paper"] if p["index"] is not None}
    for name, rows in (("II", st.PAPER_TABLE_II), ("III", st.PAPER_TABLE_III)):
        for rank, (_, l, d, *_) in enumerate(rows, 1):
            inside = np.isclose(table["l"], l) & np.isclose(table["d"], d)
            assert marked.get((name, rank)) == (int(np.flatnonzero(inside)[0]) if inside.any() else None)
    assert marked[("III", 1)] == _index(table, 0.975, 1.15)


def test_worker_processes_give_the_same_data(tiny, data):
    study, table = tiny
    assert explorer.explorer_data(study, table, processes=2)["designs"] == data["designs"]


def test_a_table_missing_a_column_is_refused_by_name(tiny, tmp_path):
    _, table = tiny
    path = tmp_path / "study.csv"
    table.drop(columns=["bj_area_deg2"]).to_csv(path, index=False)
    with pytest.raises(explorer.ExplorerError, match=r"study\.csv: missing column\(s\) bj_area_deg2"):
        explorer.read_study_table(path)
    bad = table.copy()
    bad["pieces"] = bad["pieces"].astype(object)
    bad.loc[2, "pieces"] = "many"
    bad.to_csv(path, index=False)
    with pytest.raises(explorer.ExplorerError, match=r"study\.csv, row 4: column pieces must be a number"):
        explorer.read_study_table(path)
    bad = table.copy()
    bad.loc[1, "pieces"] = np.nan
    bad.to_csv(path, index=False)
    with pytest.raises(explorer.ExplorerError, match=r"row 3: column pieces must be a count"):
        explorer.read_study_table(path)
    bad = table.drop(columns=["payload_force_ratio"])
    bad.loc[0, "l"] = -1
    with pytest.raises(explorer.ExplorerError, match=r"mine, row 2: column l must be a positive length"):
        explorer.check_table(bad, "mine")
    with pytest.raises(explorer.ExplorerError, match="no such file"):
        explorer.read_study_table(tmp_path / "absent.csv")


@pytest.mark.parametrize("value", ["", "nan", "inf", "-inf"])
def test_a_score_that_is_not_a_number_is_refused(tiny, tmp_path, value):
    """Found by a hostile review: a one-piece design without a finite Table II score got
    as far as plotly's colour check (a multi-line ValueError)."""
    _, table = tiny
    bad = table.copy()
    bad["polygon_area_deg2"] = bad["polygon_area_deg2"].astype(object)
    bad.loc[1, "polygon_area_deg2"] = value
    path = tmp_path / "study.csv"
    bad.to_csv(path, index=False)
    with pytest.raises(explorer.ExplorerError, match=r"row 3: column polygon_area_deg2 must be a finite number"):
        explorer.read_study_table(path)


def test_ragged_rows_and_absurd_lengths_are_refused(tiny, tmp_path):
    """A row with more fields than the header (pandas took its first fields for an index
    and shifted the rest) or fewer (padded), and a length no float survives squaring."""
    _, table = tiny
    path = tmp_path / "study.csv"
    header = ",".join(table.columns[:7])
    for row, fields in (("1,1,True,1,1,1,30,5,5", 9), ("1,1,True", 3)):
        path.write_text(f"{header}\n{row}\n")
        with pytest.raises(explorer.ExplorerError, match=rf"study\.csv, line 2: {fields} fields where the header has 7"):
            explorer.read_study_table(path)
    bad = table.copy()
    bad.loc[0, "l"] = 1e300
    with pytest.raises(explorer.ExplorerError, match=r"row 2: column l must be a positive length \(r\) of at most 1000"):
        explorer.check_table(bad, "mine")
    # a second review: a header naming a column twice (pandas renamed the later one), a
    # field beyond the csv module's limit, a folder
    path.write_text("l,d,bj_area_deg2,bj_area_deg2\n1,1,2,3\n")
    with pytest.raises(explorer.ExplorerError, match=r"line 1: column\(s\) bj_area_deg2 named twice"):
        explorer.read_study_table(path)
    path.write_text("l,d\n" + "1" * 200_000 + ",1\n")
    with pytest.raises(explorer.ExplorerError, match="not a study table"):
        explorer.read_study_table(path)
    with pytest.raises(explorer.ExplorerError, match="not a study table"):
        explorer.read_study_table(tmp_path)


def test_the_page_is_one_offline_file_written_atomically(data, tmp_path):
    path = tmp_path / "explorer.html"
    size = plotting.write_explorer(path, data)
    html = path.read_text()
    assert size == path.stat().st_size
    assert "<script src=" not in html  # plotly.js inlined: no network, no server
    assert f'id="{EXPLORER_DIV}"' in html and "Plotly.newPlot" in html
    assert list(tmp_path.iterdir()) == [path]  # no temporary file left
    (tmp_path / "dir.html").mkdir()
    with pytest.raises(files.FileError, match="directory"):
        plotting.write_explorer(tmp_path / "dir.html", data)


# -- in a headless browser --------------------------------------------------------------


def _chromium() -> str:
    path = shutil.which("chromium") or shutil.which("chromium-browser")
    if path is None:
        pytest.skip("no headless browser for the explorer page: install Debian's chromium "
                    "(apt-get install chromium; .ci/run does) to run this test")
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        pytest.skip("playwright is not installed: pip install -e '.[test]' (it drives the system's chromium)")
    return path


@pytest.fixture(scope="module")
def browser():
    path = _chromium()
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=path, headless=True, args=["--no-sandbox"])
        yield b
        b.close()


def _open(browser, path):
    page = browser.new_page(viewport={"width": 1300, "height": 900})
    page.set_default_timeout(5000)  # a page that fails, fails fast
    errors = []
    page.on("console", lambda msg: errors.append(msg.text) if msg.type == "error" else None)
    page.on("pageerror", lambda err: errors.append(str(err)))
    page.goto(path.as_uri())
    page.wait_for_function(f"document.getElementById('{EXPLORER_DIV}') && "
                           f"document.getElementById('{EXPLORER_DIV}')._fullLayout !== undefined")
    return page, errors


def _position(page, k):
    """The page coordinates of design k's marker on the map."""
    return page.evaluate("""(k) => {
        const gd = document.getElementById(PSR.div), o = PSR.designs[k], r = gd.getBoundingClientRect();
        const xa = gd._fullLayout.xaxis, ya = gd._fullLayout.yaxis;
        return [r.left + xa._offset + xa.l2p(o.l), r.top + ya._offset + ya.l2p(o.d)];
    }""", k)


def _point_at(page, k, click=False):
    """Move the mouse to design k's marker (and click it); wait until the page shows it.
    Plotly takes one hover per 50 ms (its HOVERMINTIME) and drops the moves between: the
    pointer rests a little first, as a hand's would."""
    page.wait_for_timeout(120)
    x, y = _position(page, k)
    if click:
        page.mouse.click(x, y)
    else:
        page.mouse.move(x, y)
    page.wait_for_function(f"document.getElementById(PSR.div).getAttribute('data-selected') === '{k}'")


def _shown(page):
    return page.evaluate("""() => {
        const gd = document.getElementById(PSR.div);
        return {selected: gd.getAttribute('data-selected'), roll: gd.data[PSR.traces.outline_ii].x,
                pitch: gd.data[PSR.traces.outline_ii].y, info: document.getElementById('psr-design').innerText};
    }""")


def test_the_page_renders_and_follows_the_pointer(browser, tiny, data, tmp_path):
    _, table = tiny
    path = tmp_path / "explorer.html"
    plotting.write_explorer(path, data)
    page, errors = _open(browser, path)
    assert page.evaluate("document.getElementById(PSR.div).data.length") == len(
        page.evaluate("PSR.traces")) >= 10
    shown = _shown(page)
    first = int(shown["selected"])
    assert data["designs"][first]["rank_ii"] == 1 and "rank 1" in shown["info"]
    assert shown["roll"] == data["designs"][first]["ii"]["roll"]
    # hover over another one-piece design: its outline and its figures replace the first's
    k = next(k for k, o in enumerate(data["designs"]) if o["status"] == "one_piece" and k != first)
    _point_at(page, k)
    shown = _shown(page)
    assert shown["roll"] == data["designs"][k]["ii"]["roll"] != data["designs"][first]["ii"]["roll"]
    assert shown["pitch"] == data["designs"][k]["ii"]["pitch"]
    record = data["designs"][k]
    assert f"l = {record['l']:g} r, d = {record['d']:g} r" in shown["info"]
    assert f"{record['payload_force_ratio']:.3f}" in shown["info"]
    assert page.evaluate("document.getElementById(PSR.div).layout.annotations[1].text").startswith(
        f"the workspace of l = {record['l']:g}, d = {record['d']:g}")
    # click the design with no home pose: no outline, and it says so
    none = _index(table, 0.5, 0.5)
    _point_at(page, none, click=True)
    shown = _shown(page)
    assert shown["roll"] == [None] and "no home pose" in shown["info"] and "deg²" not in shown["info"]
    # the paper's Table III rank 1 is marked and its own design says so
    paper = _index(table, 0.975, 1.15)
    _point_at(page, paper, click=True)
    assert "Table III rank 1" in _shown(page)["info"]
    # the Table III button shows the Table III map instead of Table II's
    visible = "() => { const gd = document.getElementById(PSR.div), T = PSR.traces; " \
              "return [gd.data[T.table_ii].visible, gd.data[T.table_iii].visible]; }"
    assert page.evaluate(visible) == [True, False]
    page.get_by_text("Table III: ball-joint area").click()
    page.wait_for_function(f"document.getElementById(PSR.div).data[PSR.traces.table_iii].visible === true")
    assert page.evaluate(visible) == [False, True]
    ranks = page.evaluate("() => { const gd = document.getElementById(PSR.div), T = PSR.traces; "
                          "return [gd.data[T.ranks_II].visible, gd.data[T.ranks_III].text]; }")
    # the map labels the first ranking.top of the table (every eligible design has a rank)
    assert ranks[0] is False and sorted(ranks[1]) == sorted(str(o["rank_iii"]) for o in data["designs"]
                                                            if o["rank_iii"] is not None and o["rank_iii"] <= data["top"])
    assert errors == []
    page.close()


def test_without_the_force_column_the_page_says_not_computed(browser, tiny, tmp_path):
    study, table = tiny
    data = explorer.explorer_data(study, table.drop(columns=["payload_force_ratio"]))
    assert not data["force_column"]
    path = tmp_path / "explorer.html"
    plotting.write_explorer(path, data)
    page, errors = _open(browser, path)
    assert "payload force ratio\tnot computed" in _shown(page)["info"]
    assert errors == [] and json.loads(json.dumps(page.evaluate("PSR.force_column"))) is False
    page.close()


def test_an_outline_where_the_region_union_fails():
    """psr.workspace.region raised a GEOS TopologyException on l = 1.075, d = 0.525 at 60 x
    60 (seen while building the default study's page); it now settles it itself, and the
    outline is the plain union of the valid cells, the area by definition (method="union")."""
    from dataclasses import replace

    from psr import workspace as ws
    from psr.design import Design

    study = psr.config.study_from_dict({}, "defaults")
    sweep = ws.sweep(Design(1.075, 0.525), replace(study.grid, n=60))
    valid = sweep.valid(study.constraints)
    geometry = ws.region(sweep, valid).geometry
    assert geometry.area == pytest.approx(ws.area(sweep, valid, method="union"), rel=1e-6)
    assert explorer.outline_xy(geometry)[0]
    # the explorer's outline of that design is drawn from this region
    outlines = explorer.design_outlines(study, 1.075, 0.525, None, replace(study.grid, n=60))
    assert outlines["ii"] == explorer.outline_xy(geometry) and outlines["bj"] == ([], [])
