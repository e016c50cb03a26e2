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
