"""The checks the MuJoCo twin motivates (issue 27), measured on written motion files.

For each profile (the boat profile of tests/test_export_checks.py, the workflow-like
sea-state-4 boat profile of docs/forces.md, the validation profile), exported on the rig
of config.yaml (on a 400-increment lookup table, as the tests: the exact inverse does not
depend on it) and read back from the file:

1. The joins: the largest step of the acceleration (second differences of the written
   positions) from one tick to the next across the lead-in's and the lead-out's join,
   against the profile's own largest step; the leads' lengths.
2. The uncommanded motion: yaw, surge and sway ranges over the file.
3. The force bound: the largest belt force per slider as psr takes it (the torque check
   and `psr forces`) against a cubic spline through the written positions, its forces at
   ten points a tick.

    PYTHONPATH=$PWD .venv/bin/python benchmarks/bench_joins.py
"""

import sys
import tempfile
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline

from psr import dynamics, export, lookup, motion, motionfile, safety
from psr.config import rig_from_config
from psr.inverse import InverseSolver


def main() -> int:
    rig = rig_from_config({"rig": {"lookup_table": {"increments": 400}}})
    solver = InverseSolver(rig, lookup.build(rig))
    profiles = {
        "boat_profile(sea_state=4, duration_s=30, seed=2, n=32, domain_m=200)":
            motion.boat_profile(sea_state=4, duration_s=30, seed=2, n=32, domain_m=200),
        "boat_profile(sea_state=4, duration_s=120, seed=1)": motion.boat_profile(sea_state=4, duration_s=120, seed=1),
        "validation_profile(speed_deg_s=10)": motion.validation_profile(rig, speed_deg_s=10.0),
    }
    with tempfile.TemporaryDirectory() as tmp:
        for name, profile in profiles.items():
            out = Path(tmp) / "p.steps.csv"
            export.export(solver, profile, out)
            mf = motionfile.read(out)
            x = mf.pos / rig.steps_per_m
            da = np.abs(np.diff(np.diff(x, 2, axis=0) * rig.tick_hz**2, axis=0))
            n, li, lo = len(x), int(mf.header["lead_in_ticks"]), int(mf.header["lead_out_ticks"])
            m = n - lo
            print(name)
            print(f"  leads: {li} ticks in, {lo} out; acceleration step across the joins "
                  f"{da[li - 4:li + 1].max():.3f} (in), {da[m - 4:m + 1].max():.3f} (out) m/s^2 a tick, "
                  f"the profile's own {da[li:m - 3].max():.3f}")
            v = motionfile.verify(out, rig)
            pose = v.pose
            surge, sway = pose["center"][:, 1] * rig.r_m, pose["center"][:, 0] * rig.r_m
            print(f"  yaw {pose['yaw_deg'].min():.2f}..{pose['yaw_deg'].max():.2f} deg, "
                  f"surge {surge.min():.3f}..{surge.max():.3f} m, sway {sway.min():.3f}..{sway.max():.3f} m")
            cmd = safety.Commanded.from_positions(rig, mf.pos)
            corners, _ = safety.follow(rig.design, cmd.heights_m / rig.r_m)
            peak = np.abs(safety.commanded_forces(rig, cmd, corners).force_n).max(axis=0)
            spline = CubicSpline(cmd.t_s, cmd.heights_m, bc_type="clamped")
            t = np.linspace(0, cmd.t_s[-1], 10 * (n - 1) + 1)
            h = spline(t)
            dense, _ = safety.follow(rig.design, h / rig.r_m)
            smooth = np.abs(dynamics.slider_forces(rig.design, rig.r_m, rig.masses, h, spline(t, 1), spline(t, 2),
                                                   dense.reshape(-1, 3, 3))).max(axis=0)
            print("  peak force psr " + ", ".join(f"{f:.2f}" for f in peak) + " N; the spline's "
                  + ", ".join(f"{f:.2f}" for f in smooth) + " N; psr over it by "
                  + ", ".join(f"{100 * (p / s - 1):+.2f}" for p, s in zip(peak, smooth)) + " %")
    return 0


if __name__ == "__main__":
    sys.exit(main())
