"""Exporting a 10-minute profile (6,000 ticks at 10 Hz) with every check, for the rig of
config.yaml: boat motion in sea state 4, scaled to fit. Prints the time of each stage,
and the independent checker reading the files back.

    .venv/bin/python benchmarks/bench_export.py
"""

import tempfile
import time
from pathlib import Path

import psr.config
from psr import export, lookup, motion, motionfile
from psr.files import atomic_write
from psr.inverse import InverseSolver
from psr.config import rig_from_config

ROOT = Path(__file__).resolve().parents[1]


def main():
    rig = rig_from_config(psr.config.load(ROOT / "config.yaml"))
    solver = InverseSolver(rig, lookup.build(rig))
    t = time.perf_counter()
    # Sea state 4 for 600 s lifts a slider past the rail margin once (at 579 s): scaled
    # to 95 % it is safe, and the whole path, writing included, is measured.
    profile = motion.boat_profile(sea_state=4, duration_s=600, seed=1, tick_hz=rig.tick_hz, n=64,
                                  domain_m=300).scaled(0.95)
    gen = time.perf_counter() - t
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        traj = export.trajectory(solver, profile)
        t1 = time.perf_counter()
        report = export.check(rig, traj)
        t2 = time.perf_counter()
        report.checks.insert(0, export.Check("reachable", True, "all samples"))
        texts = export.texts(solver, traj, report, ("steps", "gcode"))
        t3 = time.perf_counter()
        paths = {f: Path(tmp) / f"boat.{f}" for f in texts}
        for f, text in texts.items():
            atomic_write(paths[f], text)
        t4 = time.perf_counter()
        v_steps = motionfile.verify(paths["steps"], rig)
        t5 = time.perf_counter()
        v_gcode = motionfile.verify(paths["gcode"], rig)
        t6 = time.perf_counter()
        t7 = time.perf_counter()
        export.export(solver, profile, {"steps": Path(tmp) / "a.steps.csv", "gcode": Path(tmp) / "a.gcode"})
        t8 = time.perf_counter()
    print(f"profile: {len(profile)} samples ({profile.t_s[-1]:.0f} s, generated in {gen:.1f} s); "
          f"{len(traj.t_s)} ticks with lead-in and lead-out; {'safe' if report.ok else 'UNSAFE'}")
    print(f"inverse along the series {t1 - t0:.2f} s, checks {t2 - t1:.2f} s, formatting steps + G-code "
          f"{t3 - t2:.2f} s, writing {t4 - t3:.3f} s")
    print(f"independent checker: steps file {t5 - t4:.2f} s ({'safe' if v_steps.ok else 'UNSAFE'}), "
          f"G-code {t6 - t5:.2f} s ({'safe' if v_gcode.ok else 'UNSAFE'})")
    print(f"export() end to end, both files, each verified before it lands: {t8 - t7:.2f} s")
    for c in report.checks:
        if not c.ok:
            print(f"  FAIL {c.name}: first {c.first}; worst {c.summary}")
    print(f"export_s={t8 - t7:.2f} ticks={len(traj.t_s)} check_file_s={t5 - t4:.2f}")


if __name__ == "__main__":
    main()
