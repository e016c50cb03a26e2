"""``psr forces`` and ``psr compare-imu``: the belt forces and motor torques of a
profile on the configured rig, and an IMU log against the commanded profile."""

from __future__ import annotations

import json
import sys

import numpy as np

from ..quoting import json_safe
from . import rigs
from .motion import long_profile
from .options import FORCE_HELP, LAG_S, PAYLOAD_KG, add_command, interval, option, rig_arguments
from .output import print_json


def add_parsers(sub) -> None:
    """The subcommands forces and compare-imu, in that order."""
    p = add_command(sub, "forces", "belt forces and motor torques of a profile on the configured rig",
                    "psr forces boat.csv", "psr forces boat.csv --payload-kg 20 --plot forces.png")
    p.add_argument("profile", help="profile CSV (docs/motion.md)")
    p.add_argument("--payload-kg", type=option(PAYLOAD_KG), default=None,
                   help="payload mass instead of the config's, kg (default: the config's)")
    p.add_argument("--plot", help="write force and torque over time against the motor's curve to this PNG")
    p.add_argument("--force", action="store_true", help=FORCE_HELP)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    rig_arguments(p)
    p.set_defaults(run=run_forces)
    p = add_command(sub, "compare-imu", "align an IMU log with the commanded profile and measure the error",
                    "psr compare-imu --profile validation.csv --imu docs/examples/imu_log.csv",
                    "psr compare-imu --profile validation.csv --imu docs/examples/imu_log.csv --max-lag 5 "
                    "--plot imu.png")
    p.add_argument("--profile", required=True, help="the commanded profile")
    p.add_argument("--imu", required=True, help="IMU log CSV: time, roll, pitch with units in the column names")
    p.add_argument("--max-lag", type=option(LAG_S), default=20.0,
                   help=f"largest start-time offset searched, s in {interval(LAG_S)} (default 20)")
    p.add_argument("--plot", help="write commanded against measured to this PNG")
    p.add_argument("--force", action="store_true", help=FORCE_HELP)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(run=run_compare_imu)


def run_forces(args) -> int:
    """``psr forces``: forces and torques along the profile; exit 1 when the motors are too weak."""
    from dataclasses import replace

    from .. import export, motion
    from ..inverse import InverseSolver

    profile = motion.read_profile(args.profile)
    long_profile(args.profile, profile)  # the forces come from the plan: its run bound
    solver = rigs.solver(args)
    if args.payload_kg is not None:
        rig = replace(solver.rig, masses=replace(solver.rig.masses, payload_kg=args.payload_kg))
        solver = InverseSolver(rig, solver.table)
    f = export.forces(solver, profile)
    if args.plot:
        from ..plotting import plot_forces

        plot_forces(f, solver.rig.motor, args.plot)
    if args.json:
        print_json({"t_s": f.t_s, "force_N": f.force_n, "torque_Nm": f.torque_nm, "peak_force_N": f.peak_force_n,
                    "peak_torque_Nm": f.peak_torque_nm, "min_torque_margin": f.min_margin,
                    "peak_power_W": f.peak_power_w, "ok": bool(f.ok), "time_base": f.time_base})
    else:
        m = solver.rig.masses
        print(f"{args.profile}: {len(f.t_s)} samples; payload {m.payload_kg:g} kg, counterweights "
              f"{m.counterweight_kg:g} kg; motor safety factor {solver.rig.motor.safety_factor:g}")
        print(f.summary())
        print(("motors hold it: " if f.ok else "MOTORS TOO WEAK: ")
              + f"least margin {float(np.min(f.min_margin)):.2f} (available / required torque)")
    if not f.ok:  # as psr check: a script must not take too weak motors for a pass
        k = int(np.argmin(np.min(f.margin, axis=1)))
        i = int(np.argmin(f.margin[k]))
        print(f"psr forces: {args.profile}: motors too weak: least margin {float(f.margin[k, i]):.2f} at "
              f"t = {f.t_s[k]:.1f} s {f.time_base}, slider {i + 1}", file=sys.stderr)
        return 1
    return 0


def run_compare_imu(args) -> int:
    """``psr compare-imu``: the IMU log aligned with the profile, and the error."""
    from .. import imu, motion

    profile = motion.read_profile(args.profile)
    t, roll, pitch = imu.read_imu(args.imu)
    out = imu.compare(profile, t, roll, pitch, max_lag_s=args.max_lag, profile_name=args.profile, imu_name=args.imu)
    if args.plot:
        from ..plotting import plot_imu_comparison

        plot_imu_comparison(out, args.plot)
    if args.json:
        print(json.dumps(json_safe({k: v for k, v in out.items() if not isinstance(v, np.ndarray)})))
        return 0
    print(f"start-time offset {out['start_offset_s']:.2f} s (correlation {out['correlation']:.3f}); initial "
          f"orientation offset roll {out['orientation_offset_deg']['roll']:.2f}, pitch "
          f"{out['orientation_offset_deg']['pitch']:.2f} deg")
    for axis in ("roll", "pitch"):
        print(f"{axis:5s} mean |error| {out['mean_abs_error_deg'][axis]:.2f} deg, SD {out['std_error_deg'][axis]:.2f} deg")
    return 0
