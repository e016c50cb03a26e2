"""Motion profiles: the file format, import, the validation path, fitting to the rig."""

import numpy as np
import pytest
import shapely

from psr import export, motion
from psr import workspace as ws
from psr.cli import main

from conftest import SMALL_RIG_CONFIG as CONFIG


@pytest.fixture(scope="module")
def rig_workspace(solver):
    s = ws.sweep(solver.rig.design)
    return ws.region(s, s.valid(solver.rig.constraints))


def test_profile_round_trip(tmp_path):
    t = np.arange(50) / 10
    p = motion.Profile(t, np.sin(t), np.cos(t), 0.1 * t, {"generator": "test", "seed": 3, "levels": [0.5]},
                       {"extra_col": t**2})
    path = tmp_path / "p.csv"
    motion.write_profile(p, path)
    q = motion.read_profile(path)
    for name in motion.COLUMNS:
        np.testing.assert_allclose(getattr(q, name), getattr(p, name), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(q.extra["extra_col"], t**2, rtol=1e-9)
    assert q.meta["seed"] == 3 and q.meta["levels"] == [0.5] and q.meta["format"] == motion.FORMAT
    assert path.read_text().splitlines()[q.meta.__len__()].startswith("t_s,roll_deg,pitch_deg,heave_m")


def write(tmp_path, text, name="in.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize("text, match", [
    ("t_s,roll_deg,pitch_deg\n0,1,2\n", r"missing column for heave"),
    ("t_s,roll_deg,pitch_deg,heave_m\n0,1,2,0\n0.1,1,abc,0\n", r"line 3, column 'pitch_deg': 'abc' is not a number"),
    ("t_s,roll_deg,pitch_deg,heave_m\n0,1,2,0\n0.1,nan,2,0\n", r"line 3, column 'roll_deg': 'nan' is not a finite"),
    ("t_s,roll_deg,pitch_deg,heave_m\n0,1,2,0\n0.2,1,2,0\n0.1,1,2,0\n", r"line 4, column 't_s': time 0.1 s goes back"),
    ("t_s,roll_deg,pitch_deg,heave_m\n0,1,2,0\n0,1,2,0\n", r"line 3, column 't_s': time 0 s is repeated"),
    ("time,roll,pitch,heave\n0,1,2,0\n", r"column 'time' states no unit"),
    ("t_s,roll_grad,pitch_deg,heave_m\n0,1,2,0\n", r"unknown unit 'grad'"),
    ("t_s,roll_deg,pitch_deg,heave_m\n0,1,2\n", r"line 2: 3 cells for 4 columns"),
    ("# only: comments\n", r"no header row"),
    ("t_s,roll_deg,pitch_deg,heave_m\n", r"no samples"),
])
def test_bad_csv_names_file_line_and_column(tmp_path, text, match):
    path = write(tmp_path, text)
    with pytest.raises(motion.ProfileError, match=str(path).replace(".", r"\.") + ".*" + match):
        motion.import_profile(path)


def test_import_converts_units_and_resamples(tmp_path):
    rows = "\n".join(f"{k * 250},{np.radians(k):.12f},{k},{k * 10}" for k in range(9))
    path = write(tmp_path, "time_ms,roll_rad,pitch_deg,heave_mm\n" + rows + "\n")
    p = motion.import_profile(path, tick_hz=10, resample=True)
    assert len(p) == 21 and p.t_s[-1] == pytest.approx(2.0)
    # linear in time: roll 1 deg per 0.25 s, heave 10 mm per 0.25 s
    np.testing.assert_allclose(p.roll_deg, 4 * p.t_s, atol=1e-9)
    np.testing.assert_allclose(p.heave_m, 0.04 * p.t_s, atol=1e-12)
    assert p.meta["generator"] == "import" and p.meta["tick_hz"] == 10


def test_import_units_in_the_header(tmp_path):
    path = write(tmp_path, '# units: {"t": "s", "roll": "deg", "pitch": "deg", "heave": "m"}\n'
                           "time,roll,pitch,heave\n0,1,2,0.05\n1,2,3,0.05\n")
    p = motion.import_profile(path, tick_hz=2, resample=True)
    np.testing.assert_allclose(p.roll_deg, [1, 1.5, 2])


def test_level_sets_are_nested_inside_the_workspace(rig_workspace):
    rings = [shapely.Polygon(r) for r in motion.level_sets(rig_workspace.geometry)]
    for inner, outer in zip(rings, rings[1:]):
        assert outer.contains(inner)
    assert rig_workspace.geometry.contains(rings[-1])
    assert rings[-1].area / rig_workspace.area_deg2 == pytest.approx(0.81, rel=0.05)  # 90 % of the size


def test_validation_profile(solver, rig_workspace):
    p = motion.validation_profile(solver.rig, speed_deg_s=5.0, tick_hz=10.0)
    path = np.stack([p.roll_deg, p.pitch_deg], 1)
    steps = np.hypot(*np.diff(path, axis=0).T)
    assert steps.max() <= 0.5 + 1e-9  # 5 deg/s at 10 Hz: one continuous path
    assert np.allclose(path[0], 0) and np.allclose(path[-1], 0)
    assert np.all(p.heave_m == 0)
    assert shapely.contains_xy(rig_workspace.geometry, path[:, 0], path[:, 1]).all()
    assert export.plan(solver, p)[1].ok
    assert p.meta["generator"] == "validation" and p.meta["levels"] == [0.25, 0.5, 0.75, 0.9]


def test_boat_profile_is_deterministic():
    kw = dict(sea_state=4, duration_s=20, seed=5, n=32, domain_m=200)
    a, b = motion.boat_profile(**kw), motion.boat_profile(**kw)
    np.testing.assert_array_equal(a.roll_deg, b.roll_deg)
    assert a.meta["seed"] == 5 and a.meta["significant_height_m"] == 2.5


def test_fit_refuses_and_names_first_and_worst(solver):
    t = np.arange(100) / 10
    roll = np.where((t > 3) & (t < 5), 50.0, 5.0)
    p = motion.Profile(t, roll, np.zeros(100), np.zeros(100), {"tick_hz": 10})
    with pytest.raises(motion.ProfileError, match=r"reachable: first sample 31 \(t = 3\.10 s profile time\)"):
        export.fit_to_rig(solver, p)
    heave = motion.Profile(t, np.zeros(100), np.zeros(100), np.where(t > 8, 2.0, 0.0), {"tick_hz": 10})
    with pytest.raises(motion.ProfileError, match=r"sample 81 .*rail travel"):
        export.fit_to_rig(solver, heave)


def test_fit_scales_when_asked(solver):
    t = np.arange(200) / 10
    p = motion.Profile(t, 60 * np.sin(t), 10 * np.cos(t), 3.0 * np.sin(0.5 * t), {"tick_hz": 10})
    fitted, factor = export.fit_to_rig(solver, p, scale=True)
    assert 0 < factor < 1 and fitted.meta["scaled_by"] == factor
    assert export.plan(solver, fitted)[1].ok
    assert not export.plan(solver, p.scaled(factor + 0.01))[1].ok
    np.testing.assert_allclose(fitted.roll_deg, factor * p.roll_deg)


def test_cli_profiles(tmp_path, capsys):
    import yaml

    cfg = tmp_path / "config.yaml"
    cfg.write_text(yaml.safe_dump(CONFIG))
    common = ["--config", str(cfg), "--table", str(tmp_path / "t.npz")]
    out = tmp_path / "v.csv"
    assert main(["profile", "validation", "--out", str(out), *common]) == 0
    assert motion.read_profile(out).meta["generator"] == "validation"
    out = tmp_path / "b.csv"
    assert main(["profile", "boat", "--sea-state", "4", "--duration", "20", "--seed", "1", "--n", "32",
                 "--domain", "200", "--out", str(out), *common]) == 0
    assert len(motion.read_profile(out)) == 201
    src = write(tmp_path, "t_s,roll_deg,pitch_deg,heave_m\n0,0,0,0\n1,70,0,0\n", "big.csv")
    assert main(["profile", "import", str(src), "--out", str(tmp_path / "i.csv"), *common]) == 1
    assert "resample" in capsys.readouterr().err  # 1 Hz samples for a 10 Hz rig
    assert main(["profile", "import", str(src), "--resample", "--out", str(tmp_path / "i.csv"), *common]) == 1
    assert "out of the rig's reach" in capsys.readouterr().err
    assert not (tmp_path / "i.csv").exists()
    assert main(["profile", "import", str(src), "--resample", "--out", str(tmp_path / "i.csv"), "--fit", "scale",
                 *common]) == 0
    assert "scaled by" in capsys.readouterr().out
    assert main(["profile", "boat", "--sea-state", "11", "--out", str(tmp_path / "x.csv"), *common]) == 2
    assert "--sea-state: must be an integer in [0, 9]" in capsys.readouterr().err
