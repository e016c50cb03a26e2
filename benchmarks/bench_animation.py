"""The rig's animation (rule animate_motion): the sea-state-4 boat profile of the
workflow, 120 s at 10 Hz, as a real-time GIF of 1,200 frames at 10 frames per second.

Prints the CPU seconds per frame of psr's writer (the still parts drawn once, the moving
ones per frame, one shared palette) and of the plain way in the same run: matplotlib's
FuncAnimation drawing the whole figure each frame, written by its PillowWriter (Pillow's
own palette per frame). The baseline runs over the first ``--baseline-frames`` frames only.

    .venv/bin/python benchmarks/bench_animation.py [--baseline-frames 200]
"""

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np

import psr.config
from psr import lookup, motion, plotting
from psr.config import rig_from_config
from psr.inverse import InverseSolver

ROOT = Path(__file__).resolve().parents[1]


def baseline(rig, corners, heights, t_s, path, fps):
    """The whole figure drawn for every frame, written by matplotlib's PillowWriter."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation, PillowWriter

    fig = plt.figure(figsize=plotting.ANIMATION_INCHES, dpi=plotting.ANIMATION_DPI)
    ax = fig.add_subplot(projection="3d")
    move = plotting.draw_rig(ax, rig, corners[0], heights[0])
    title = ax.set_title("", fontsize=9)

    def frame(k):
        title.set_text(f"t = {t_s[k]:.1f} s")
        return move(corners[k], heights[k])

    FuncAnimation(fig, frame, frames=len(t_s)).save(path, writer=PillowWriter(fps=fps))
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline-frames", type=int, default=200)
    args = parser.parse_args()
    rig = rig_from_config(psr.config.load(ROOT / "config.yaml"))
    solver = InverseSolver(rig, lookup.build(rig))
    # the default sea (not the workflow's Phillips one, which must be scaled to fit): the same
    # 1,201 samples, the same rig, poses spread over the rails
    profile = motion.boat_profile(sea_state=4, duration_s=120, seed=1, tick_hz=rig.tick_hz).scaled(0.9)
    poses = solver.series(profile.roll_deg, profile.pitch_deg, profile.heave_m)
    corners = np.array([p.corners_r.ravel() for p in poses])
    heights = np.array([p.heights_r for p in poses])
    n = len(profile.t_s)
    with tempfile.TemporaryDirectory() as tmp:
        t = time.process_time()
        plotting.animate_rig(rig, corners, heights, profile.t_s, Path(tmp) / "psr.gif", fps=10)
        ours = time.process_time() - t
        size = os.path.getsize(Path(tmp) / "psr.gif")
        k = min(args.baseline_frames, n)
        t = time.process_time()
        baseline(rig, corners[:k], heights[:k], profile.t_s[:k], Path(tmp) / "plain.gif", fps=10)
        plain = time.process_time() - t
        plain_size = os.path.getsize(Path(tmp) / "plain.gif")
    frames = len(plotting.frame_plan(profile.t_s, 10)[0])
    print(f"psr: {frames} frames in {ours:.1f} CPU s, {1000 * ours / frames:.1f} ms a frame, {size / 1e6:.2f} MB")
    print(f"baseline (FuncAnimation + PillowWriter, whole figure per frame): {k} frames in {plain:.1f} CPU s, "
          f"{1000 * plain / k:.1f} ms a frame, {plain_size / 1e6:.2f} MB")
    print(f"ratio: {plain / k / (ours / frames):.2f}x")


if __name__ == "__main__":
    main()
