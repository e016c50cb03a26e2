import numpy as np

from psr import Design, plotting
from psr import workspace as ws

PNG = b"\x89PNG\r\n\x1a\n"


def test_figures_are_written(tmp_path):
    s = ws.sweep(Design(1.1, 1.15), ws.SliderGrid(n=60))
    valid = s.valid(ws.Constraints(eq15=True, eq16=None))
    region = ws.region(s, valid)
    plotting.plot_workspace_with_slider_curves(s, valid, region, tmp_path / "a.png")
    for q in ("yaw", "surge", "sway"):
        plotting.plot_coupling(s, valid, q, tmp_path / f"{q}.png", ws.scoring_polygon([(-40, -38), (40, -38), (0, 54)]))
    for name in ("a", "yaw", "surge", "sway"):
        assert (tmp_path / f"{name}.png").read_bytes()[:8] == PNG


def test_slider_curves_stay_in_the_workspace():
    s = ws.sweep(Design(1.0, 1.0), ws.SliderGrid(n=60))
    valid = s.valid(ws.Constraints(eq15=True, eq16=None))
    region = ws.region(s, valid)
    curves = plotting.slider_curves(s, valid)
    assert set(curves) == {"S1", "S2", "S3"}
    import shapely

    grown = region.geometry.buffer(1e-6)
    for lines in curves.values():
        for c in lines:
            pts = c[np.all(np.isfinite(c), axis=1)]
            assert len(pts) > 10
            assert shapely.contains_xy(grown, pts[:, 0], pts[:, 1]).all()


def test_rig_picture_and_animation(tmp_path, solver):
    from psr import plotting

    poses = solver.series(np.linspace(0, 10, 6), np.zeros(6), np.linspace(0, 0.3, 6))
    corners = np.array([p.corners_r.ravel() for p in poses])
    heights = np.array([p.heights_r for p in poses])
    plotting.plot_rig(solver.rig, corners[0], heights[0], tmp_path / "rig.png")
    plotting.animate_rig(solver.rig, corners, heights, np.arange(6) / 10, tmp_path / "rig.gif")
    assert (tmp_path / "rig.png").read_bytes()[:8] == PNG
    assert (tmp_path / "rig.gif").read_bytes()[:6] in (b"GIF89a", b"GIF87a")


# --- the figures a user meets first: the artists and the images themselves ---

import types  # noqa: E402

import pandas as pd  # noqa: E402
import pytest  # noqa: E402
import shapely  # noqa: E402


def _overlaps(a, b) -> bool:
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def _legend_clear_of_axes(fig):
    """Every legend of the figure, having checked it covers none of the data axes."""
    legends = list(fig.legends) + [a.get_legend() for a in fig.axes if a.get_legend() is not None]
    assert legends
    r = fig.canvas.get_renderer()
    for legend in legends:
        box = legend.get_window_extent(r)
        for ax in fig.axes:
            if ax.get_label() == "<colorbar>":
                continue
            assert not _overlaps(box, ax.get_window_extent(r)), (legend, ax)
    return legends


def _study_tables():
    ls = ds = np.round(np.arange(0.8, 1.21, 0.05), 3)
    ll, dd = np.meshgrid(ls, ds)
    table = pd.DataFrame({"l": ll.ravel(), "d": dd.ravel(), "has_home_pose": True, "pieces": 1,
                          "polygon_area_deg2": 4000 - 2000 * (ll.ravel() - 1) ** 2 - 3000 * (dd.ravel() - 1) ** 2,
                          "bj_area_deg2": 2500 - 1000 * (ll.ravel() - 1.1) ** 2})
    rows = []
    for name, cells in (("II", [(1.0, 1.0), (1.05, 1.0), (1.0, 1.05), (0.95, 1.0), (1.0, 0.95), (1.05, 1.05)]),
                        ("III", [(1.1, 1.0), (1.1, 1.05), (1.1, 0.95), (1.15, 1.0), (1.05, 1.0), (1.1, 1.1)])):
        for k, (l, d) in enumerate(cells):
            rows.append({"table": name, "rank": k + 1, "area_deg2": 4000 - k, "l": l, "d": d, "gamma_deg": 30.0,
                         "paper_area_deg2": 4100 - k, "paper_l": round(l + 0.05, 3), "paper_d": d,
                         "paper_gamma_deg": 30.0})
    return table, pd.DataFrame(rows)


def test_study_area_markers_visible_legend_off_the_data_labels_apart(tmp_path, drawn):
    from matplotlib.colors import to_rgba

    table, top = _study_tables()
    plotting.plot_study_area(table, top, tmp_path / "area.png")
    assert (tmp_path / "area.png").read_bytes()[:8] == PNG
    fig = drawn[0]
    r = fig.canvas.get_renderer()
    (legend,) = _legend_clear_of_axes(fig)
    assert [t.get_text() for t in legend.get_texts()] == ["top six (rank)", "paper's top six"]
    panels = [a for a in fig.axes if a.get_label() != "<colorbar>"]
    assert len(panels) == 2
    for ax in panels:
        (im,) = ax.get_images()
        (paper,) = [line for line in ax.get_lines() if line.get_gid() == "paper's top six"]
        face, edge = np.array(to_rgba(paper.get_markerfacecolor())), np.array(to_rgba(paper.get_markeredgecolor()))
        # on every cell the paper's markers sit on, face or edge stands out from the map's colour
        ls, ds = np.sort(table["l"].unique()), np.sort(table["d"].unique())
        for x, y in zip(paper.get_xdata(), paper.get_ydata()):
            cell = np.array(im.to_rgba(im.get_array()[np.searchsorted(ds, y), np.searchsorted(ls, x)]))
            assert max(np.abs(face - cell)[:3].max(), np.abs(edge - cell)[:3].max()) > 0.5
        # and in the legend, from the legend's white
        background = np.array(to_rgba(legend.get_frame().get_facecolor()))
        handle = [h for h, t in zip(legend.legend_handles, legend.get_texts()) if t.get_text() == "paper's top six"][0]
        assert np.abs(np.array(to_rgba(handle.get_markeredgecolor())) - background)[:3].max() > 0.5
        # the data markers lie inside the axes, so clear of the legend
        markers = np.vstack([ax.transData.transform(np.c_[line.get_xdata(), line.get_ydata()])
                             for line in ax.get_lines() if line.get_marker() not in (None, "None", "")])
        assert len(markers) == 12
        box = legend.get_window_extent(r)
        assert not np.any((markers[:, 0] > box.x0) & (markers[:, 0] < box.x1) & (markers[:, 1] > box.y0)
                          & (markers[:, 1] < box.y1))
        # the rank labels: one per design, inside the axes, clear of one another and of every marker
        labels = [t for t in ax.texts if t.get_text()]
        assert sorted(t.get_text() for t in labels) == [str(k) for k in range(1, 7)]
        boxes = [t.get_window_extent(r) for t in labels]
        frame = ax.get_window_extent(r)
        for i, b in enumerate(boxes):
            assert frame.x0 <= b.x0 and b.x1 <= frame.x1 and frame.y0 <= b.y0 and b.y1 <= frame.y1
            assert not np.any((markers[:, 0] > b.x0) & (markers[:, 0] < b.x1) & (markers[:, 1] > b.y0)
                              & (markers[:, 1] < b.y1))
            for other in boxes[i + 1:]:
                assert not _overlaps(b, other)


def _square_workspace(half):
    from psr.workspace import Workspace

    g = shapely.box(-half, -half, half, half)
    return Workspace(g, g.area, 1, 0, (-half, half), (-half, half))


def test_optimal_workspaces_legend_gives_the_scores_as_ranked(tmp_path, drawn):
    polygon = [(-30.0, -30.0), (30.0, -30.0), (0.0, 30.0)]
    regions = {"II": (Design(0.825, 1.325), _square_workspace(35.0)),
               "III": (Design(0.975, 1.1, gamma_deg=32.0), _square_workspace(15.0))}
    inside = shapely.intersection(regions["II"][1].geometry, shapely.Polygon(polygon)).area
    assert inside < regions["II"][1].area_deg2
    path = np.array([[0.0, 0.0], [5.0, 5.0], [-5.0, 5.0]])
    plotting.plot_optimal_workspaces(regions, polygon, tmp_path / "a.png", validation_path=path)
    plotting.plot_optimal_workspaces(regions, polygon, tmp_path / "b.png", scores={"II": 4318.0, "III": 2786.4})
    for fig, (two, three) in zip(drawn, ((inside, 900.0), (4318.0, 2786.4))):
        (legend,) = _legend_clear_of_axes(fig)
        texts = [t.get_text() for t in legend.get_texts()]
        (ii,) = [t for t in texts if t.startswith("Table II ")]
        (iii,) = [t for t in texts if t.startswith("Table III ")]
        assert f": {two:.0f} deg$^2$ inside the polygon" in ii
        assert f"whole workspace {regions['II'][1].area_deg2:.0f} deg$^2$" in ii
        assert f": {three:.0f} deg$^2$ ball-joint area" in iii


def test_validation_path_legend_off_the_data(tmp_path, drawn):
    t = np.linspace(0, 2 * np.pi, 50)
    plotting.plot_validation_path(_square_workspace(20.0), np.c_[15 * np.cos(t), 15 * np.sin(t)],
                                  tmp_path / "v.png", levels=[0.25, 0.5])
    (legend,) = _legend_clear_of_axes(drawn[0])
    assert [t.get_text() for t in legend.get_texts()] == ["ball-joint workspace", "validation path"]


def _replayed(n=200, bump=0.0):
    t = np.arange(n) / 10
    profile = types.SimpleNamespace(t_s=t, roll_deg=5 * np.sin(t), pitch_deg=3 * np.cos(t), heave_m=0.1 * np.sin(t / 2))
    roll = profile.roll_deg + 0.01 * np.sin(7 * t) + bump * (t > 15)
    pitch = profile.pitch_deg + 0.01 * np.cos(5 * t)
    err = np.hypot(roll - profile.roll_deg, pitch - profile.pitch_deg)
    replayed = {"t_s": t, "roll_deg": roll, "pitch_deg": pitch, "heave_m": profile.heave_m + 1e-5,
                "max_error_deg": float(err.max()), "rms_error_deg": float(np.sqrt(np.mean(err ** 2))),
                "max_heave_error_m": 1e-5}
    return profile, replayed, err


def test_replay_shows_its_error_against_the_tolerance(tmp_path, drawn):
    profile, replayed, err = _replayed(bump=0.1)
    plotting.plot_replay(profile, replayed, tmp_path / "r.png")
    fig = drawn[0]
    (legend,) = _legend_clear_of_axes(fig)
    assert len(fig.axes) == 4
    error_axes = fig.axes[3]
    lines = {line.get_label(): line for line in error_axes.get_lines()}
    np.testing.assert_allclose(lines["roll-pitch error"].get_ydata(), err)
    np.testing.assert_allclose(lines["tolerance 0.05 deg"].get_ydata(), 0.05)
    assert error_axes.get_ylim()[1] >= err.max()
    assert "over the tolerance from t = 15.10 s" in error_axes.get_title()
    assert {"commanded", "replayed from the steps", "roll-pitch error", "tolerance 0.05 deg"} == {
        t.get_text() for t in legend.get_texts()}
    # within the tolerance, the tolerance line stays in view; no profile: no error panel
    profile, replayed, _ = _replayed()
    plotting.plot_replay(profile, replayed, tmp_path / "r2.png", tolerance_deg=0.05)
    assert drawn[1].axes[3].get_ylim()[1] > 0.05
    assert "within the tolerance" in drawn[1].axes[3].get_title()
    plain = {k: replayed[k] for k in ("t_s", "roll_deg", "pitch_deg", "heave_m")}
    plotting.plot_replay(None, plain, tmp_path / "r3.png")
    assert len(drawn[2].axes) == 3
    _legend_clear_of_axes(drawn[2])


def test_animation_past_its_frame_limit_slows_its_rate_not_its_time(tmp_path, solver):
    from PIL import Image

    poses = solver.series(np.linspace(0, 10, 4), np.zeros(4), np.linspace(0, 0.3, 4))
    corners = np.array([p.corners_r.ravel() for p in poses])
    heights = np.array([p.heights_r for p in poses])
    n = 23  # 2.2 s at 10 Hz
    pick = np.arange(n) % 4
    plotting.animate_rig(solver.rig, corners[pick], heights[pick], np.arange(n) / 10, tmp_path / "rig.gif",
                         fps=10, max_frames=4)
    with Image.open(tmp_path / "rig.gif") as im:
        assert im.n_frames == 4
        durations = []
        for k in range(im.n_frames):
            im.seek(k)
            durations.append(im.info["duration"])
    assert sum(durations) == 2200
    assert all(d in (500, 600) for d in durations)


def test_rig_ticks_are_few_and_apart(tmp_path, solver, drawn):
    pose = solver.series(np.array([10.0]), np.array([-5.0]), np.array([0.2]))[0]
    plotting.plot_rig(solver.rig, pose.corners_r.ravel(), pose.heights_r, tmp_path / "rig.png")
    fig = drawn[0]
    (ax,) = fig.axes
    r = fig.canvas.get_renderer()
    boxes = []
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        lo, hi = sorted(axis.get_view_interval())
        labels = [t for t, v in zip(axis.get_ticklabels(), axis.get_ticklocs())
                  if t.get_text() and t.get_visible() and lo - 1e-9 <= v <= hi + 1e-9]  # the drawn ones
        assert 2 <= len(labels) <= 4
        assert all(t.get_fontsize() <= 7 for t in labels)
        boxes += [t.get_window_extent(r) for t in labels]
    for i, b in enumerate(boxes):
        for other in boxes[i + 1:]:
            assert not _overlaps(b, other)


# --- figures that show what they say (issue 23, item 11) ---


def test_force_map_colours_the_workspace_alone_on_linear_scales(tmp_path, drawn):
    from matplotlib.colors import LogNorm

    from psr import dynamics
    from psr.config import rig_from_config

    rig = rig_from_config({})
    sweep = ws.sweep(rig.design, ws.SliderGrid(n=60))
    fmap = dynamics.force_map(rig.design, rig.r_m, rig.masses, constraints=rig.constraints, sweep=sweep)
    inside = fmap.valid & np.isfinite(fmap.condition)
    outside = fmap.solved & np.isfinite(fmap.condition) & ~fmap.valid
    assert inside.sum() > 100 and outside.sum() > 100  # a map with both, as the rig's has
    region = ws.region(sweep, fmap.valid)
    plotting.plot_force_maps(sweep, fmap, tmp_path / "f.png", region.geometry)
    fig = drawn[0]
    panels = [a for a in fig.axes if a.get_label() != "<colorbar>"]
    assert len(panels) == 4
    force = fmap.force_n[inside]
    for i, ax in enumerate(panels[:3]):
        (coloured,) = [c for c in ax.collections if c.get_array() is not None]
        # only the workspace's poses carry colour, and the scale is theirs: all three sliders'
        # least and largest force (one scale, so that the panels compare)
        assert len(coloured.get_array()) == inside.sum()
        np.testing.assert_allclose(sorted(coloured.get_array()), np.sort(force[:, i]))
        assert coloured.get_clim() == pytest.approx((force.min(), force.max()))
        assert not isinstance(coloured.norm, LogNorm)
        # the title's figures are the scale's ends and this slider's own extremes
        assert f"{force[:, i].min():.0f} .. {force[:, i].max():.0f} N" in ax.get_title()
    (coloured,) = [c for c in panels[3].collections if c.get_array() is not None]
    cond = fmap.condition[inside]
    assert len(coloured.get_array()) == inside.sum()
    assert coloured.get_clim() == pytest.approx((cond.min(), cond.max()))
    assert not isinstance(coloured.norm, LogNorm) and fmap.max_condition == pytest.approx(cond.max())
    assert f"up to {fmap.max_condition:.3g}" in panels[3].get_title()
    labels = [a.get_ylabel() for a in fig.axes if a.get_label() == "<colorbar>"]
    assert len(labels) == 4 and not any("log" in t for t in labels)
    # outside the workspace the branch is drawn in one neutral colour, no scale
    for ax in panels:
        grey = [c for c in ax.collections if c.get_array() is None and len(c.get_offsets()) == outside.sum()]
        assert len(grey) == 1 and len({tuple(np.round(f, 6)) for f in grey[0].get_facecolors()}) == 1


def _gif_durations(path):
    from PIL import Image

    with Image.open(path) as im:
        out = []
        for k in range(im.n_frames):
            im.seek(k)
            out.append(im.info["duration"])
    return out


@pytest.mark.parametrize("hz, fps, frame_ms", [(10, 10, 100), (20, 10, 100), (50, 25, 40), (5, 10, 200)])
def test_frame_plan_follows_the_profile_time(hz, fps, frame_ms):
    t = 3.0 + np.arange(int(12.3 * hz) + 1) / hz  # 12.3 s (12.2 at 5 Hz), not starting at 0
    frames, ms = plotting.frame_plan(t, fps)
    total = round((t[-1] - t[0]) * 1000)
    assert ms.sum() == total
    # frame j shows the sample at the frame's own time in the GIF, to the GIF's 10 ms
    starts = np.concatenate([[0], np.cumsum(ms)[:-1]])
    np.testing.assert_allclose((t[frames] - t[0]) * 1000, starts, atol=5)
    assert np.all(ms[:-1] == frame_ms) and 0 < ms[-1] <= frame_ms
    assert len(frames) == int(np.ceil(total / frame_ms))


def test_frame_plan_caps_the_frames_and_keeps_the_duration():
    t = np.arange(6001) / 10  # ten minutes at 10 Hz
    frames, ms = plotting.frame_plan(t, 10, max_frames=1500)
    assert len(frames) <= 1500 and ms.sum() == 600_000 and np.all(ms == 400)
    frames, ms = plotting.frame_plan(np.arange(101) / 100, 100)  # no frame under 20 ms (viewers slow those)
    assert len(frames) == 50 and np.all(ms == 20) and ms.sum() == 1000
    for fps, cap in ((0, 10), (float("nan"), 10), (10, 0)):
        with pytest.raises(ValueError, match="fps > 0 and max_frames >= 1"):
            plotting.frame_plan(t, fps, max_frames=cap)


def test_animation_plays_in_real_time_at_its_frame_rate(tmp_path, solver):
    poses = solver.series(np.linspace(0, 10, 4), np.zeros(4), np.linspace(0, 0.3, 4))
    corners = np.array([p.corners_r.ravel() for p in poses])
    heights = np.array([p.heights_r for p in poses])
    n = 24  # 2.3 s at 10 Hz
    pick = np.arange(n) % 4
    plotting.animate_rig(solver.rig, corners[pick], heights[pick], np.arange(n) / 10, tmp_path / "rig.gif", fps=10)
    durations = _gif_durations(tmp_path / "rig.gif")
    assert len(durations) == 23 and set(durations) == {100} and sum(durations) == 2300


def test_force_legends_clear_of_the_data(tmp_path, drawn):
    n = 400
    t = np.arange(n) / 10
    wave = np.sin(np.c_[t, t + 2, t + 4] / 3)
    forces = types.SimpleNamespace(t_s=t, force_n=60 * wave, torque_nm=2 * wave, available_nm=4.7 + 0 * wave,
                                   speed_rev_s=0.1 * np.cos(np.c_[t, t + 2, t + 4] / 3), min_margin=np.array([2.0]))
    motor = types.SimpleNamespace(pullout_curve=[[0, 7.0], [5, 4.3], [25, 0.4]], safety_factor=1.5)
    plotting.plot_forces(forces, motor, tmp_path / "forces.png")
    legends = _legend_clear_of_axes(drawn[0])
    names = {t.get_text() for legend in legends for t in legend.get_texts()}
    assert {"slider 1", "slider 3 needs", "slider 3 has", "pull-out curve", "/ 1.5"} <= names


def test_cli_workspace_title_gives_the_ranked_area(tmp_path, capsys, drawn):
    import json

    from psr.cli import main

    assert main(["workspace", "--l", "0.975", "--d", "1.15", "--gamma", "30", "--n", "60", "--json",
                 "--plot", str(tmp_path / "w.png")]) == 0
    out = json.loads(capsys.readouterr().out)
    assert abs(out["boundary_area_deg2"] - out["area_deg2"]) > 10  # the two rules differ here
    title = drawn[0].axes[0].get_title()
    assert f"{out['boundary_area_deg2']:.0f} deg$^2$ (boundary rule" in title
    assert f"whole cells {out['area_deg2']:.0f} deg$^2$" in title


def _explorer_data():
    outline = {"roll": [-10.0, 10.0, 0.0, -10.0], "pitch": [-10.0, -10.0, 10.0, -10.0]}
    designs = []
    for k, (l, d) in enumerate([(l, d) for l in (0.9, 0.95, 1.0) for d in (1.1, 1.15, 1.2)]):
        designs.append({"l": l, "d": d, "status": "one_piece", "pieces": 1, "polygon_area_deg2": 3000.0 + k,
                        "bj_area_deg2": 2000.0 + k, "bj_gamma_deg": 30.0, "rank_ii": 9 - k if k >= 6 else None,
                        "rank_iii": 9 - k if k >= 6 else None, "payload_force_ratio": 0.5, "outline_heights": 24,
                        "ii": outline, "bj": outline})
    paper = [{"table": t, "rank": 1, "l": 1.0, "d": 1.2, "area_deg2": 2816.5, "index": 8} for t in ("II", "III")]
    return {"designs": designs, "paper": paper, "polygon": [[-40, -38], [40, -38], [0, 54], [-40, -38]],
            "study_heights": 24, "outline_heights": 24, "simplify_deg": 0.25, "force_column": True,
            "ball_joint_limit_deg": 25.0}


def test_explorer_ranks_are_drawn_above_the_paper_marks_off_them_with_a_halo():
    fig, traces, _ = plotting.explorer_figure(_explorer_data())
    for table in ("II", "III"):
        paper, ranks = fig.data[traces[f"paper_{table}"]], fig.data[traces[f"ranks_{table}"]]
        assert traces[f"ranks_{table}"] > traces[f"paper_{table}"]  # later traces draw on top
        # the label sits beyond a marker as large as the paper's (plotly offsets text by its
        # trace's marker), the marker itself invisible; and a white halo keeps it legible
        assert "markers" in ranks.mode and "text" in ranks.mode
        assert ranks.marker.size >= paper.marker.size and ranks.marker.opacity == 0
        assert ranks.hoverinfo == "skip"
        assert "white" in ranks.textfont.shadow
        # the legend keeps a text trace's "Aa" for them, not the invisible marker
        entry = fig.data[traces[f"ranks_{table}_legend"]]
        assert ranks.showlegend is False and entry.mode == "text" and entry.name == ranks.name


def test_every_figure_of_the_plotting_modules_is_the_packages():
    """``from psr.plotting import plot_x`` works for every figure and constant of the
    package's modules (common's helpers are theirs, not the package's)."""
    import importlib
    import inspect
    import pkgutil

    checked = 0
    for info in pkgutil.iter_modules(plotting.__path__):
        if info.name == "common":
            continue
        module = importlib.import_module(f"psr.plotting.{info.name}")
        for name, value in vars(module).items():
            defined_here = inspect.isfunction(value) and value.__module__ == module.__name__
            if name.startswith("_") or not (defined_here or name.isupper()):
                continue
            assert name in plotting.__all__ and getattr(plotting, name) is value, f"{info.name}.{name}"
            checked += 1
    assert set(plotting.__all__) <= set(dir(plotting)) and checked >= 25


def _full_draw(rig, corners_r, heights_r, title):
    """One frame drawn the plain way: a new figure, the whole scene drawn, as RGB."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=plotting.ANIMATION_INCHES, dpi=plotting.ANIMATION_DPI)
    ax = fig.add_subplot(projection="3d")
    plotting.draw_rig(ax, rig, corners_r, heights_r)
    ax.set_title(title, fontsize=9)
    fig.canvas.draw()
    rgb = np.asarray(fig.canvas.buffer_rgba())[..., :3].astype(float)
    plt.close(fig)
    return rgb


def _blurred(rgb, width: int = 5):
    """A box blur along both axes: glyphs rasterised by another library, a pixel apart,
    blur to nearly the same picture; other digits do not."""
    kernel = np.ones(width) / width
    for axis in (0, 1):
        rgb = np.apply_along_axis(lambda v: np.convolve(v, kernel, mode="same"), axis, rgb)
    return rgb


def test_each_animation_frame_shows_its_pose_as_a_full_draw_does(tmp_path, solver):
    """The animation draws only what moves and writes a shared palette: each frame must
    still be the picture of its own pose (and its time), as a whole new figure draws it."""
    from PIL import Image

    poses = solver.series(np.array([0.0, 10.0, -8.0, 4.0]), np.array([0.0, -6.0, 9.0, 3.0]),
                          np.array([0.0, 0.3, -0.4, 0.1]))
    corners = np.array([p.corners_r.ravel() for p in poses])
    heights = np.array([p.heights_r for p in poses])
    t = np.array([0.0, 1.0, 12.3, 107.5])
    plotting.animate_rig(solver.rig, corners, heights, t, tmp_path / "rig.gif", fps=1)
    with Image.open(tmp_path / "rig.gif") as im:
        shown = []
        for k in range(im.n_frames):
            im.seek(k)
            shown.append(np.asarray(im.convert("RGB"), float))
    assert len(shown) == 3  # frames at 0, 1 and 12.3 s (the last sample ends the GIF)
    def moved(a, b):
        """The share of pixels that differ by more than a GIF palette's rounding (a few
        grey levels per channel): where the rig or the time is drawn elsewhere."""
        return float((np.abs(a - b).sum(axis=-1) > 48).mean())

    for k, frame in enumerate(shown):
        wanted = [_full_draw(solver.rig, corners[j], heights[j], f"t = {t[j]:.1f} s") for j in range(4)]
        diffs = [moved(frame, w) for w in wanted]
        assert diffs[k] < 2e-3, diffs  # its own pose: a few hundred edge and glyph pixels at most
        assert min(d for j, d in enumerate(diffs) if j != k) > 4e-3, diffs  # another pose: twice that
        # the time in the title: the frame's title strip against its own time and another
        strip = slice(95, 125)  # the title's rows
        other_time = _full_draw(solver.rig, corners[k], heights[k], f"t = {t[k] + 55.5:.1f} s")
        own, other = (np.abs(_blurred(frame[strip]) - _blurred(w[strip])).mean() for w in (wanted[k], other_time))
        assert own < 0.8 * other, (own, other)  # the same glyphs from another rasteriser: closer than other digits


def test_a_frame_looked_up_against_its_background_is_the_whole_frame_looked_up():
    """animate_rig looks up only the pixels a frame changes from its background
    (Palette.image's like): the same palette indices as the whole frame's lookup, for
    changed pixels in the palette, off it (nearest entry) and changed in alpha only."""
    from PIL import Image

    from psr.plotting.motion import Palette

    rng = np.random.default_rng(3)
    base = np.full((40, 30, 4), 255, np.uint8)
    base[:20, :, :3] = (200, 10, 10)
    background = Image.fromarray(base, "RGBA")
    palette = Palette([background])
    frame = base.copy()
    frame[5:9, 3:25, :3] = (200, 10, 10)[::-1]  # a colour off the palette: its nearest entry
    frame[30:35, 0:5, :3] = (200, 10, 10)  # one in it
    frame[rng.integers(0, 40, 50), rng.integers(0, 30, 50), :3] = rng.integers(0, 256, (50, 3))
    frame[0, 0, 3] = 7  # alpha only
    image = Image.fromarray(frame, "RGBA")
    whole = np.asarray(palette.image(image))
    against = np.asarray(palette.image(image, like=palette.like(background)))
    assert whole.shape == (40, 30) and np.array_equal(against, whole)
    assert np.array_equal(np.asarray(palette.image(background, like=palette.like(background))),
                          np.asarray(palette.image(background)))


def test_the_carriages_marker_extents_hold_its_curve():
    """draw_rig's scatter marker reports its control points' box as its extents (cheap):
    it must hold the curve's exact extents, so Collection.draw decides as before."""
    from matplotlib.markers import MarkerStyle
    from matplotlib.path import Path
    from matplotlib.transforms import Affine2D

    from psr.plotting.motion import marker_path

    circle = MarkerStyle("o").get_path()
    fast = marker_path(circle)
    assert np.array_equal(fast.vertices, circle.vertices) and np.array_equal(fast.codes, circle.codes)
    for transform in (None, Affine2D().scale(5.477 * 100 / 72), Affine2D().rotate_deg(30).scale(3, 7).translate(4, -2)):
        exact, box = Path.get_extents(circle, transform), fast.get_extents(transform)
        assert box.x0 <= exact.x0 + 1e-12 and box.y0 <= exact.y0 + 1e-12
        assert box.x1 >= exact.x1 - 1e-12 and box.y1 >= exact.y1 - 1e-12
        assert box.width <= 1.5 * exact.width  # a box about the curve, not the figure
