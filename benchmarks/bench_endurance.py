"""Endurance files: ``psr check`` (the independent checker, every safety check) of steps
files of 100,000 and 1,000,000 ticks (2.8 and 28 hours at 10 Hz), each in a fresh
process: wall and CPU time and peak RSS, beside the baseline (the same process with psr
imported and its compiled library loaded, no file read). Then ``psr export`` of profiles
of 100,000 and 1,000,000 samples (read the profile, plan: the exact inverse along the
series and every check, write the steps file, psr export's default, or steps and G-code,
read each back and check it), each in a fresh process, and the same export of 100,000
samples by the Python series inverse (the path before the compiled one) as the baseline. Also the CPU time a sample of
generating and planning profiles costs, the figures behind psr.profile's run bound.

The long files are an ordinary export (600 s of sea state 4, scaled to fit) repeated
cycle after cycle: each cycle starts and ends at home, at rest, so the file is as valid
as the export. The long profiles are that sea faded in and out over 30 s at either end
of its 600 s, cycle after cycle (each cycle starts and ends level, at rest).

    .venv/bin/python benchmarks/bench_endurance.py          # about 4 minutes on an idle machine
    .venv/bin/python benchmarks/bench_endurance.py 4990000  # other tick counts (5,000,000 at most)
    .venv/bin/python benchmarks/bench_endurance.py --no-export  # the checks only
"""

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
TICKS = (100_000, 1_000_000)
#: The rig of config.yaml with the tests' coarser lookup table (it sets only the inverse's
#: warm start, and builds in seconds).
RIG = {"rig": {"lookup_table": {"increments": 400}}}

CHILD = r"""
import json, resource, sys, time
import pandas  # noqa: F401 (imported by the reader; part of the baseline)
import psr.config
from psr import compiled, motionfile
from psr.config import rig_from_config
rig = rig_from_config(psr.config.load(sys.argv[2]))
compiled.library()


def status(key):
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) / 1024 for line in f if line.startswith(key + ":"))


out = {"baseline_mb": status("VmRSS"), "startup_peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}
if sys.argv[1] != "-":
    with open("/proc/self/clear_refs", "w") as f:
        f.write("5")  # resets the peak (VmHWM) to the current RSS: the check's own peak, not the start-up's
    wall, cpu = time.perf_counter(), time.process_time()
    v = motionfile.verify(sys.argv[1], rig)
    out.update(ok=v.ok, ticks=len(v.file.pos), wall_s=time.perf_counter() - wall, cpu_s=time.process_time() - cpu,
               peak_mb=status("VmHWM"))
print(json.dumps(out))
"""


EXPORT_SAMPLES = (100_000, 1_000_000)

EXPORT_CHILD = r"""
import json, resource, sys, time
import pandas  # noqa: F401 (imported by the reader; part of the baseline)
import psr.config
from psr import compiled, export, inverse, lookup, motion
from psr.config import rig_from_config
rig = rig_from_config(psr.config.load(sys.argv[2]))
solver = inverse.InverseSolver(rig, lookup.load(sys.argv[3], rig))
compiled.library()
inverse.SeriesPath.use_compiled = sys.argv[4] == "compiled"


def status(key):
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) / 1024 for line in f if line.startswith(key + ":"))


out = {"baseline_mb": status("VmRSS")}
with open("/proc/self/clear_refs", "w") as f:
    f.write("5")
wall, cpu = time.perf_counter(), time.process_time()
profile = motion.read_profile(sys.argv[1])
formats = sys.argv[6].split(",")
traj, report = export.export(solver, profile, {f: sys.argv[5] + {"steps": ".steps.csv", "gcode": ".gcode"}[f] for f in formats})
out.update(ok=report.ok, samples=len(profile), ticks=len(traj.pos), wall_s=time.perf_counter() - wall,
           cpu_s=time.process_time() - cpu, peak_mb=status("VmHWM"))
print(json.dumps(out))
"""


def long_profile(sea, samples: int):
    """``sea`` faded in and out over 30 s at either end, cycle after cycle: ``samples`` samples."""
    from psr import motion

    m = len(sea) - 1
    fade = np.minimum(1, np.minimum(np.arange(m + 1), m - np.arange(m + 1)) / (30 * sea.tick_hz))
    w = np.sin(0.5 * np.pi * fade) ** 2
    reps = -(-samples // m) + 1
    cols = [np.concatenate([np.tile((getattr(sea, c) * w)[:-1], reps), [0.0]])[:samples]
            for c in ("roll_deg", "pitch_deg", "heave_m")]
    return motion.Profile(np.arange(samples) / sea.tick_hz, *cols, {"tick_hz": sea.tick_hz})


def child(path, config, script=None, args=()) -> dict:
    run = subprocess.run([sys.executable, "-c", script or CHILD, str(path), str(config), *map(str, args)],
                         capture_output=True, text=True, cwd=ROOT, env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"})
    if run.returncode:
        raise SystemExit(run.stderr)
    return json.loads(run.stdout.strip().splitlines()[-1])


def main():
    import yaml

    from psr import export, lookup, motion, motionfile, profile
    from psr.inverse import InverseSolver
    from psr.config import rig_from_config

    rig = rig_from_config(RIG)
    solver = InverseSolver(rig, lookup.build(rig))
    t = time.process_time()
    sea = motion.boat_profile(sea_state=4, duration_s=600, seed=1, tick_hz=rig.tick_hz, n=128, domain_m=400)
    boat_s = (time.process_time() - t) / len(sea)
    sea = motion.boat_profile(sea_state=4, duration_s=600, seed=1, tick_hz=rig.tick_hz, n=64, domain_m=300).scaled(0.9)
    t = time.process_time()
    traj, report = export.plan(solver, sea)
    plan_s = (time.process_time() - t) / len(sea)
    assert report.ok, report.failure_text()
    print(f"CPU a sample: boat sea surface (128 x 128 modes) {boat_s * 1e3:.2f} ms, plan (inverse along the series "
          f"and every check) {plan_s * 1e6:.1f} us; psr.profile has {profile.BOAT_S_PER_SAMPLE * 1e3:g} ms and "
          f"{profile.PLAN_S_PER_SAMPLE * 1e6:g} us")
    header = motionfile.header_of(rig, traj.lead_in, traj.lead_out, len(traj.t_s), report, "bench_endurance")
    with tempfile.TemporaryDirectory() as tmp:
        config = Path(tmp) / "config.yaml"
        config.write_text(yaml.safe_dump(RIG))
        base = child("-", config)
        print(f"baseline (psr imported, compiled library loaded): RSS {base['baseline_mb']:.0f} MB "
              f"(peak while starting {base['startup_peak_mb']:.0f} MB)")
        for ticks in [int(a) for a in sys.argv[1:] if not a.startswith("-")] or TICKS:
            cycles = round((ticks - 1) / (len(traj.pos) - 1))
            pos = np.concatenate([np.tile(traj.pos[:-1], (cycles, 1)), np.zeros((1, 3), np.int64)])
            path = Path(tmp) / f"endurance{ticks}.steps.csv"
            t = time.perf_counter()
            path.write_text(motionfile.steps_text(rig, pos, dict(header, ticks=len(pos))))
            written = time.perf_counter() - t
            r = child(path, config)
            hours, mb = r["ticks"] / rig.tick_hz / 3600, path.stat().st_size / 1e6
            print(f"{r['ticks']:>9,} ticks ({hours:.1f} h, {mb:.0f} MB): "
                  f"check {r['wall_s']:.1f} s wall, {r['cpu_s']:.1f} s CPU, peak RSS {r['peak_mb']:.0f} MB "
                  f"({r['peak_mb'] - r['baseline_mb']:.0f} MB over the baseline), {'safe' if r['ok'] else 'UNSAFE'}; "
                  f"writing the text {written:.1f} s")
            path.unlink()
        if "--no-export" in sys.argv:
            return
        table = Path(tmp) / "table.npz"
        solver.table.save(table)
        for samples in EXPORT_SAMPLES:
            prof = Path(tmp) / f"long{samples}.profile.csv"
            motion.write_profile(long_profile(sea, samples), prof)
            runs = [("compiled", "steps"), ("compiled", "steps,gcode")]
            if samples <= 100_000:
                runs.append(("python", "steps"))
            for how, formats in runs:
                r = child(prof, config, EXPORT_CHILD, (table, how, Path(tmp) / f"out{samples}", formats))
                hours = r["samples"] / rig.tick_hz / 3600
                print(f"export {r['samples']:>9,} samples ({hours:.1f} h, {r['ticks']:,} ticks) to {formats}, {how} "
                      f"series inverse: "
                      f"{r['wall_s']:.1f} s wall, {r['cpu_s']:.1f} s CPU ({r['cpu_s'] / r['samples'] * 1e6:.0f} us a "
                      f"sample), peak RSS {r['peak_mb']:.0f} MB ({r['peak_mb'] - r['baseline_mb']:.0f} MB over the "
                      f"{r['baseline_mb']:.0f} MB baseline), {'safe' if r['ok'] else 'UNSAFE'}")
            prof.unlink()


if __name__ == "__main__":
    main()
