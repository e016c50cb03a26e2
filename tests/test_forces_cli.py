"""`psr forces`: belt forces and motor torques of a profile, its JSON keys, and the
torque margin against the configured motor."""

import json

import numpy as np
import yaml

from psr import export, motion
from psr.cli import main

from conftest import SMALL_RIG_CONFIG


def test_forces_json_and_plot(solver, tmp_path, capsys):
    cfg = tmp_path / "config.yaml"
    cfg.write_text(yaml.safe_dump(SMALL_RIG_CONFIG))
    table = tmp_path / "t.npz"
    solver.table.save(table)
    t = np.arange(80) / 10
    profile = motion.Profile(t, 6 * np.sin(t), 3 * np.cos(0.7 * t), 0.4 * np.sin(0.9 * t), {"tick_hz": 10.0})
    prof = tmp_path / "p.csv"
    motion.write_profile(profile, prof)
    common = ["--config", str(cfg), "--table", str(table)]
    assert main(["forces", str(prof), "--json", "--plot", str(tmp_path / "f.png"), *common]) == 0
    out = json.loads(capsys.readouterr().out)
    assert list(out) == ["t_s", "force_N", "torque_Nm", "peak_force_N", "peak_torque_Nm", "min_torque_margin",
                         "peak_power_W", "ok", "time_base"]
    assert out["ok"] is True and out["time_base"] == "profile time"
    assert len(out["t_s"]) == len(profile) and np.shape(out["force_N"]) == (len(profile), 3)
    # the same numbers as the library's, and the torque is the force through the pulley
    # of the profile as the command reads it: the file's rounding moves the lead-out's
    # join (its acceleration, matched), and a position there may round to the next step
    f = export.forces(solver, motion.read_profile(prof))
    np.testing.assert_allclose(out["force_N"], f.force_n)
    np.testing.assert_allclose(np.max(np.abs(out["torque_Nm"]), axis=0), np.abs(out["peak_torque_Nm"]))
    assert min(out["min_torque_margin"]) > 1  # the default motor holds the paper's 15 kg
    assert (tmp_path / "f.png").stat().st_size > 10_000
    assert main(["forces", str(prof), "--json", "--payload-kg", "150", *common]) == 1  # too weak: as check
    heavy = json.loads(capsys.readouterr().out)
    assert min(heavy["min_torque_margin"]) < 1
    assert np.all(np.abs(heavy["peak_force_N"]) > np.abs(out["peak_force_N"]))
    assert main(["forces", str(prof), "--payload-kg", "nan", *common]) == 2  # a usage error
    assert "--payload-kg" in capsys.readouterr().err
