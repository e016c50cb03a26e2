"""Inverse queries: round trips with the forward solver, the interpolation, out-of-reach poses."""

import json

import numpy as np
import pytest
import yaml

from psr import forward
from psr import lookup
from psr.cli import main
from psr.inverse import InverseSolver, OutOfReach
from psr.config import rig_from_config

from conftest import SMALL_RIG_CONFIG as CONFIG


def reachable_samples(solver, n, seed):
    """Random table points well inside the rig's workspace, with random heave."""
    t = solver.table
    rng = np.random.default_rng(seed)
    rows = np.nonzero(t.valid)[0]
    inner = rows[np.hypot(t.roll_deg[rows], t.pitch_deg[rows] - 5) < 18]
    pick = rng.choice(inner, n, replace=False)
    return t.roll_deg[pick], t.pitch_deg[pick], rng.uniform(-0.8, 0.8, n)


def test_inverse_then_forward_gives_the_pose(solver):
    rig = solver.rig
    for roll, pitch, heave in zip(*reachable_samples(solver, 15, 1)):
        result = solver.exact(roll, pitch, heave)
        pose = forward(rig.design, result.heights_r)  # independent: continuation from home
        assert pose.roll_deg == pytest.approx(roll, abs=1e-6)
        assert pose.pitch_deg == pytest.approx(pitch, abs=1e-6)
        assert pose.center[2] == pytest.approx(float(rig.heave_to_z_r(heave)), abs=1e-9)
        assert result.heights_m == pytest.approx(result.heights_r * 0.40)


def test_forward_then_inverse_gives_the_heights(solver):
    rig = solver.rig
    rng = np.random.default_rng(2)
    checked = 0
    while checked < 12:
        h = rig.mid_travel_r + rng.uniform(-0.35, 0.35, 3)
        pose = forward(rig.design, h)
        if pose.ball_joint_deg.max() > 29 or pose.arm_normal_cos.min() < 0.5:
            continue  # keep clear of the boundary, where IPOPT's bounds are active
        heave = float(rig.z_r_to_heave(pose.center[2]))
        result = solver.exact(pose.roll_deg, pose.pitch_deg, heave)
        np.testing.assert_allclose(result.heights_r, h, atol=1e-7)
        checked += 1


def test_series_warm_start_matches_cold(solver):
    t = np.linspace(0, 10, 60)
    roll, pitch, heave = 15 * np.sin(t), 10 * np.cos(0.7 * t), 0.4 * np.sin(1.3 * t)
    warm = solver.series(roll, pitch, heave)
    for k in (0, 17, 59):
        cold = solver.exact(roll[k], pitch[k], heave[k])
        np.testing.assert_allclose(warm[k].heights_r, cold.heights_r, atol=1e-9)


def test_interpolation_beats_the_nearest_table_point(solver):
    t = solver.table
    rng = np.random.default_rng(3)
    rows = rng.choice(np.nonzero(t.valid)[0], 400, replace=False)
    roll = t.roll_deg[rows] + rng.uniform(-0.1, 0.1, 400)
    pitch = t.pitch_deg[rows] + rng.uniform(-0.1, 0.1, 400)
    interp, kept = [], []
    for k, (r, p) in enumerate(zip(roll, pitch)):
        try:
            interp.append(solver.interpolated(r, p))
            kept.append(k)
        except OutOfReach:  # jittered just past the workspace's edge: refused, as the exact inverse does
            pass
    assert len(kept) >= 360
    roll, pitch = roll[kept], pitch[kept]
    out = t.interpolate(roll, pitch)
    err = np.hypot([x.roll_deg - r for x, r in zip(interp, roll)], [x.pitch_deg - p for x, p in zip(interp, pitch)])
    assert np.mean(err) < 0.3 * np.mean(out["nearest_distance_deg"])


def test_interpolated_heave(solver):
    result = solver.interpolated(5.0, 3.0, 0.25)
    assert float(solver.rig.z_r_to_heave(result.center_r[2])) == pytest.approx(0.25, abs=2e-3)


@pytest.mark.parametrize("pose, message", [
    ((60.0, 0.0, 0.0), "out of reach"),
    ((0.0, 0.0, 5.0), "rail travel"),
    ((0.0, 0.0, -2.0), "rail travel"),
    ((float("nan"), 0.0, 0.0), "finite"),
    ((0.0, float("inf"), 0.0), "finite"),
])
@pytest.mark.parametrize("method", ["exact", "interp"])
def test_out_of_reach(solver, pose, message, method):
    fn = solver.exact if method == "exact" else solver.interpolated
    with pytest.raises(OutOfReach, match=message):
        fn(*pose)


def test_ball_joint_limit_is_named(solver):
    """Just past the ball-joint boundary: the error names the joint and its angle."""
    t = solver.table
    rows = np.nonzero(t.valid)[0]
    k = rows[np.argmax(t.pitch_deg[rows])]  # the top corner of the ball-joint workspace
    with pytest.raises(OutOfReach, match=r"ball joint \d at 3\d\.\d\d deg"):
        solver.exact(t.roll_deg[k], t.pitch_deg[k] + 0.5, 0.0)


def test_series_names_the_first_failing_sample(solver):
    roll = np.array([0.0, 5.0, 10.0, 70.0, 80.0])
    with pytest.raises(OutOfReach, match="sample 3") as info:
        solver.series(roll, np.zeros(5), np.zeros(5))
    assert info.value.sample == 3


def test_table_round_trip(solver, tmp_path):
    path = tmp_path / "t.npz"
    solver.table.save(path)
    again = lookup.load(path, solver.rig)
    np.testing.assert_array_equal(again.roll_deg, solver.table.roll_deg)
    other = rig_from_config({"rig": {"arm_length_r": 1.0, "lookup_table": {"increments": 400}}})
    with pytest.raises(ValueError, match="another design"):
        lookup.load(path, other)


def test_table_read_in_place_equals_numpys_and_refuses_a_flipped_byte(solver, tmp_path):
    """lookup.load reads the .npz's stored arrays in place of its bytes: every array as
    np.load gives it (values, dtype, shape, writable), and a byte changed in a member's
    data is refused by its CRC, as np.load's zipfile refuses it."""
    import zipfile

    path = tmp_path / "t.npz"
    solver.table.save(path)
    again = lookup.load(path)
    with np.load(path) as z:
        for name in ("index", "heights", "roll_deg", "pitch_deg", "yaw_deg", "center_z", "corners", "valid"):
            mine, numpys = getattr(again, name), z[name]
            assert mine.dtype == numpys.dtype and mine.shape == numpys.shape and np.array_equal(mine, numpys), name
            assert mine.flags.writeable and mine.flags.c_contiguous, name
    data = bytearray(path.read_bytes())
    info = zipfile.ZipFile(path).getinfo("roll_deg.npy")
    data[info.header_offset + 30 + len("roll_deg.npy") + 200] ^= 0x40  # inside the array's data
    bad = tmp_path / "bad.npz"
    bad.write_bytes(bytes(data))
    with pytest.raises(ValueError, match="not a psr lookup table"):
        lookup.load(bad)
    with pytest.raises(zipfile.BadZipFile):  # numpy's own reader refuses it too
        np.load(bad)["roll_deg"]


def test_table_iii_rig(tmp_path):
    top = tmp_path / "top6.csv"
    top.write_text("table,rank,area_deg2,l,d,gamma_deg\nIII,1,2786.5,0.975,1.1,32\n")
    rig = rig_from_config({"rig": {"design": "table_iii"}}, top6=top)
    assert (rig.design.l, rig.design.d, rig.design.gamma_deg) == (0.975, 1.1, 32.0)
    with pytest.raises(ValueError, match=r"rig\.design.*missing\.csv is missing: run `snakemake"):
        rig_from_config({"rig": {"design": "table_iii"}}, top6=tmp_path / "missing.csv")


def test_cli_inverse(tmp_path, capsys):
    cfg = tmp_path / "config.yaml"
    cfg.write_text(yaml.safe_dump(CONFIG))
    args = ["--config", str(cfg), "--table", str(tmp_path / "t.npz")]
    assert main(["inverse", "--roll", "10", "--pitch", "5", "--heave", "0.3", "--json", *args]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) >= {"heights_m", "heights_r", "roll_deg", "pitch_deg", "yaw_deg", "center_m", "method"}
    assert out["roll_deg"] == pytest.approx(10, abs=1e-6) and out["method"] == "exact"
    assert main(["inverse", "--roll", "10", "--pitch", "5", "--method", "interp", "--json", *args]) == 0
    assert json.loads(capsys.readouterr().out)["method"] == "interp"
    assert main(["inverse", "--roll", "60", "--pitch", "0", *args]) == 1
    assert "out of reach" in capsys.readouterr().err
