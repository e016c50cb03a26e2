"""Inverse queries for the rig of config.yaml, one core: the lookup table's build, the exact
(IPOPT) inverse along a 600-sample trajectory through the workspace, warm-started from
the previous sample, against the same cold-started from the table; and the paper's
interpolation on the same samples, in batch and one by one. Errors are measured by the
forward solver.

    .venv/bin/python benchmarks/bench_inverse.py
"""

import os

if hasattr(os, "sched_setaffinity"):
    os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})

import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

import psr.config  # noqa: E402
from psr import lookup  # noqa: E402
from psr.forward import evaluate_pose, solve_points  # noqa: E402
from psr.inverse import InverseSolver  # noqa: E402
from psr.config import rig_from_config  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def main():
    rig = rig_from_config(psr.config.load(ROOT / "config.yaml"))
    t = time.perf_counter()
    table = lookup.build(rig)
    build_s = time.perf_counter() - t
    print(f"lookup table: {rig.lookup_increments} increments, {len(table.heights):,} solved points "
          f"({table.valid.sum():,} in the workspace), built in {build_s:.2f} s")
    solver = InverseSolver(rig, table)
    # 60 s at 10 Hz through the ball-joint workspace, with heave
    s = np.linspace(0, 60, 600)
    roll = 20 * np.sin(2 * np.pi * s / 20)
    pitch = 12 * np.sin(2 * np.pi * s / 13) + 3
    heave = 0.5 * np.sin(2 * np.pi * s / 8)
    solver.series(roll[:3], pitch[:3], heave[:3])  # warm up
    # IPOPT on every sample, each warm-started from the previous sample's answer
    t = time.perf_counter()
    prev = None
    for r, p, h in zip(roll, pitch, heave):
        prev = solver.exact(r, p, h, warm=prev)
    warm_ms = (time.perf_counter() - t) / len(s) * 1e3
    # the series path: IPOPT for the first sample, Newton on the same equations after,
    # the whole series checked at once (what the export uses)
    t = time.perf_counter()
    exact = solver.series(roll, pitch, heave)
    series_ms = (time.perf_counter() - t) / len(s) * 1e3
    t = time.perf_counter()
    for k in range(0, 600, 6):
        solver.exact(roll[k], pitch[k], heave[k])
    cold_ms = (time.perf_counter() - t) / 100 * 1e3
    e_angle = max(max(abs(x.roll_deg - r), abs(x.pitch_deg - p)) for x, r, p in zip(exact, roll, pitch))
    e_heave = max(abs(float(rig.z_r_to_heave(x.center_r[2])) - h) for x, h in zip(exact, heave))
    t = time.perf_counter()
    for _ in range(20):
        out = table.interpolate(roll, pitch)
    batch_us = (time.perf_counter() - t) / 20 / len(s) * 1e6
    t = time.perf_counter()
    singles = [solver.interpolated(r, p, h) for r, p, h in zip(roll, pitch, heave)]
    single_us = (time.perf_counter() - t) / len(s) * 1e6
    sol = solve_points(rig.design, out["heights"], table.corners[out["nearest"]])
    pose = evaluate_pose(rig.design, sol.corners, out["heights"])
    e_interp = np.hypot(pose["roll_deg"] - roll, pose["pitch_deg"] - pitch)
    e_heave_interp = max(abs(float(rig.z_r_to_heave(x.center_r[2])) - h) for x, h in zip(singles, heave))
    print(f"exact (IPOPT) warm-started from the previous sample: {warm_ms:.2f} ms/query; cold from the table: "
          f"{cold_ms:.2f} ms/query; series (IPOPT first, then Newton, checked together): {series_ms:.2f} ms/query; "
          f"worst error {e_angle:.1e} deg, heave {e_heave:.1e} m")
    print(f"interpolation (Eq. 17): {batch_us:.1f} us/query in batch, {single_us:.0f} us one by one (with the "
          f"forward check); error mean {e_interp.mean():.4f}, 95 % {np.percentile(e_interp, 95):.4f}, "
          f"max {e_interp.max():.4f} deg; heave max {e_heave_interp * 1e3:.1f} mm; nearest table point "
          f"mean {out['nearest_distance_deg'].mean():.4f} deg")
    print(f"exact_warm_ms={warm_ms:.2f} series_ms={series_ms:.2f} interp_batch_us={batch_us:.1f} "
          f"lookup_build_s={build_s:.2f}")


if __name__ == "__main__":
    main()
