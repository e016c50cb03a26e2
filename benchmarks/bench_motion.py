"""The motion and twin rules of the main job, each forced alone on a kept study (issue 25).

In a project whose study, lookup table and motion files are made (``snakemake -j2
reports/top6.csv results/lookup_table.npz`` and the rules below once), each rule is rerun
by itself, ``snakemake -j1 --forcerun RULE`` of its outputs for the default config's two
profiles. Prints, per rule: its jobs' wall seconds (summed from their ``benchmark:``
files), and the CPU seconds of the whole Snakemake run (its own and its jobs', from the
kernel's accounting of the finished children) less that of a Snakemake run with nothing
to do, measured first; with the load average at each rule's end. With ``--reference DIR``
it also says which files of reports/motion/ differ byte for byte from DIR's.

    .venv/bin/python benchmarks/bench_motion.py [--project DIR] [--rules r1 r2 ...] [--reference DIR]
    .venv/bin/python benchmarks/bench_motion.py --shadow-maps   (the twin clip's frame, two shadow maps)
"""

from __future__ import annotations

import argparse
import filecmp
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
M = "reports/motion"
PROFILES = ("validation", "boat_state4")
TARGETS = {
    "make_profile": [f"{M}/{n}.profile.csv" for n in PROFILES],
    "export_motion": [f"{M}/{n}.steps.csv" for n in PROFILES],
    "animate_motion": [f"{M}/{n}.gif" for n in PROFILES],
    "compute_forces": [f"{M}/{n}.forces.csv" for n in PROFILES],
    "simulate_motion": [f"{M}/{n}.sim.json" for n in PROFILES],
    "render_twin_clip": [f"{M}/boat_state4.twin.gif"],
}


def snakemake(project: Path, args) -> tuple[float, float]:
    """(wall s, CPU s) of one Snakemake run in ``project`` and every process it waited for."""
    exe = Path(sys.executable).with_name("snakemake")
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    run = subprocess.run([str(exe), "-j1", "-q", *args], cwd=project, capture_output=True, text=True,
                         env={**os.environ, "PYTHONPATH": str(project)})
    wall = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if run.returncode:
        sys.exit(f"bench_motion: snakemake {' '.join(args)} failed:\n{run.stderr[-2000:]}")
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def jobs_wall_s(project: Path, rule: str) -> float:
    total = 0.0
    for tsv in (project / "logs" / "benchmarks" / rule).glob("*.tsv"):
        total += float(tsv.read_text().splitlines()[-1].split("\t")[0])
    return total


def shadow_maps(project: Path, frames: int = 20) -> None:
    """The twin clip's frame (its rig at home, the side camera) rendered at MuJoCo's
    default shadow map and at the clip's (psr.twin.simulate.VIDEO_SHADOW_SIZE): ms a
    frame (best of ``frames``, wall) and the share of pixels that differ."""
    import numpy as np

    import psr.config
    from psr.twin import mujoco_module, simulate
    from psr.twin.mjcf import build_model

    cfg = psr.config.load_merged([project / "config.yaml"])
    rig = psr.config.rig_from_config({k: cfg[k] for k in ("rig", "constraints")}, "config.yaml",
                                     top6=project / "reports" / "top6.csv")
    mujoco = mujoco_module()
    images = {}
    for size in (4096, simulate.VIDEO_SHADOW_SIZE):
        model = build_model(rig)
        model.vis.quality.shadowsize = size
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        renderer = mujoco.Renderer(model, simulate.VIDEO_SIZE[1], simulate.VIDEO_SIZE[0])
        best = float("inf")
        for _ in range(frames):
            t = time.perf_counter()
            renderer.update_scene(data, camera="side")
            images[size] = renderer.render().astype(int)
            best = min(best, time.perf_counter() - t)
        renderer.close()
        print(f"shadow map {size}: {best * 1e3:.1f} ms a frame")
    a, b = images.values()
    print(f"pixels that differ: {np.mean(np.any(a != b, axis=2)) * 100:.2f} %")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--project", type=Path, default=ROOT)
    ap.add_argument("--rules", nargs="+", default=list(TARGETS), choices=list(TARGETS))
    ap.add_argument("--reference", type=Path, help="a reports/motion/ to compare the outputs with, byte for byte")
    ap.add_argument("--shadow-maps", action="store_true", help="only time the twin clip's frame at two shadow maps")
    args = ap.parse_args(argv)
    project = args.project.resolve()
    if args.shadow_maps:
        shadow_maps(project)
        return 0
    _, idle_cpu = snakemake(project, ["--", TARGETS["make_profile"][0]])  # nothing to do: Snakemake's own cost
    print(f"{project}: Snakemake with nothing to do {idle_cpu:.2f} CPU s (subtracted below)")
    print("| rule | jobs | wall s (jobs) | CPU s (jobs) | load |")
    print("| --- | --- | --- | --- | --- |")
    for rule in args.rules:
        _, cpu = snakemake(project, ["--forcerun", rule, "--", *TARGETS[rule]])
        print(f"| {rule} | {len(TARGETS[rule])} | {jobs_wall_s(project, rule):.1f} | {cpu - idle_cpu:.1f} "
              f"| {os.getloadavg()[0]:.1f} |", flush=True)
    if args.reference:
        ours = project / M
        names = sorted(p.name for p in args.reference.iterdir() if p.is_file())
        differ = [n for n in names if not (ours / n).is_file() or not filecmp.cmp(ours / n, args.reference / n,
                                                                                   shallow=False)]
        print(f"byte for byte as {args.reference}: {len(names) - len(differ)} of {len(names)} files; "
              f"differ: {', '.join(differ) or 'none'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
