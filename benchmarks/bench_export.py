"""Exporting a 10-minute profile (6,000 ticks at 10 Hz) with every check, for the rig of
config.yaml: boat motion in sea state 4. Prints the time of each stage.

    .venv/bin/python benchmarks/bench_export.py
"""

import tempfile
import time
from pathlib import Path

import psr.config
from psr import export, lookup, motion
from psr.inverse import InverseSolver
from psr.rig import rig_from_config

ROOT = Path(__file__).resolve().parents[1]


def main():
    rig = rig_from_config(psr.config.load(ROOT / "config.yaml"))
    solver = InverseSolver(rig, lookup.build(rig))
    t = time.perf_counter()
    profile = motion.boat_profile(sea_state=4, duration_s=600, seed=1, tick_hz=rig.tick_hz, n=64, domain_m=300)
    gen = time.perf_counter() - t
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        traj = export.trajectory(solver, profile)
        t1 = time.perf_counter()
        report = export.check(solver, traj)
        t2 = time.perf_counter()
        report.checks.insert(0, export.Check("reachable", True, "all samples"))
        path = Path(tmp) / "boat.steps.csv"
        export._atomic_write(path, export.steps_text(solver, traj, report, "boat"))
        export._atomic_write(Path(tmp) / "boat.gcode", export.gcode_text(solver, traj, report, "boat"))
        t3 = time.perf_counter()
        replayed = export.replay(solver, path, profile)
        t4 = time.perf_counter()
    print(f"profile: {len(profile)} samples ({profile.t_s[-1]:.0f} s, generated in {gen:.1f} s); "
          f"{len(traj.t_s)} ticks with lead-in and lead-out; {'safe' if report.ok else 'UNSAFE'}")
    print(f"inverse along the series {t1 - t0:.2f} s, checks {t2 - t1:.2f} s, writing steps + G-code {t3 - t2:.2f} s; "
          f"replay {t4 - t3:.2f} s (max error {replayed['max_error_deg']:.4f} deg)")
    for c in report.checks:
        if not c.ok:
            print(f"  FAIL {c.name}: first {c.first}; worst {c.summary}")
    print(f"export_s={t3 - t0:.2f} ticks={len(traj.t_s)}")


if __name__ == "__main__":
    main()
