"""``psr mjcf`` and ``psr simulate``: the MuJoCo twin of the configured rig (docs/twin.md).

MuJoCo is imported only when one of these runs (psr.twin), so ``psr --help`` and every
other command work without it; without it these exit 1 with the install hint."""

from __future__ import annotations

import sys

import numpy as np

from . import rigs
from .options import FORCE_HELP, add_command
from .output import print_json


def add_parsers(sub) -> None:
    """The subcommands mjcf and simulate, in that order."""
    p = add_command(sub, "mjcf", "write the MuJoCo model (MJCF) of the configured rig (view it: python -m "
                    "mujoco.viewer --mjcf rig.xml)", "psr mjcf --out rig.xml",
                    "psr mjcf --config config.yaml --out rig.xml --force")
    p.add_argument("--out", required=True, help="the MJCF file to write (an existing file psr did not write is "
                                                "refused: see --force)")
    p.add_argument("--force", action="store_true", help=FORCE_HELP)
    p.add_argument("--config", default="config.yaml", help="config with the rig: section (default config.yaml)")
    p.add_argument("--top6", default="reports/top6.csv",
                   help="the study's tables, for rig.design: table_iii (default reports/top6.csv)")
    p.set_defaults(run=run_mjcf)
    p = add_command(sub, "simulate", "run a steps or G-code file in the MuJoCo twin: tracking, lost steps, "
                    "uncommanded motion, contacts",
                    "psr simulate boat.steps.csv --profile boat.csv",
                    "psr simulate boat.gcode --json --video boat.gif")
    p.add_argument("file", help="a steps or G-code file psr wrote")
    p.add_argument("--profile", help="the profile to compare the twin's poses with (default: the file's own poses)")
    p.add_argument("--video", help="render the run offscreen to this .gif (or .mp4, with ffmpeg)")
    p.add_argument("--plot", help="write tracking error, uncommanded motion and forces to this PNG (or .pdf, .svg)")
    p.add_argument("--force", action="store_true", help=FORCE_HELP)
    p.add_argument("--json", action="store_true", help="print one JSON object (docs/twin.md lists its keys)")
    p.add_argument("--config", default=None, help="config with the rig: section (default config.yaml)")
    p.add_argument("--top6", default="reports/top6.csv",
                   help="the study's tables, for rig.design: table_iii (default reports/top6.csv)")
    p.set_defaults(run=run_simulate)


def run_mjcf(args) -> int:
    """``psr mjcf``: the configured rig's MJCF, written once MuJoCo has compiled it."""
    from ..twin import mjcf, mujoco_module

    mujoco_module()  # before any work: without MuJoCo, the install hint
    rig = rigs.load_rig(args)
    mjcf.write_mjcf(rig, args.out, inputs=rigs.inputs(args))
    d = rig.design
    print(f"{args.out}: the MuJoCo twin of the rig (r {rig.r_m:g} m, l {d.l * rig.r_m:.4g} m, d {d.d * rig.r_m:.4g} m, "
          f"payload {rig.masses.payload_kg:g} kg): 3 sliders on slide joints driven by their motors, arms on "
          f"hinges, ball joints as connect equalities; view it with: python -m mujoco.viewer --mjcf {args.out}")
    return 0


def _probe_writable(path) -> None:
    """FileError ``cannot write here`` unless a file can be made in the nearest existing
    directory of ``path`` (a temporary one, gone at once): a run of minutes must not end
    in a destination it cannot write."""
    import tempfile
    from pathlib import Path

    from ..files import FileError

    folder = Path(path).absolute().parent
    while not folder.exists() and folder.parent != folder:
        folder = folder.parent
    try:
        tempfile.TemporaryFile(dir=folder).close()
    except OSError as err:
        raise FileError(f"{path}: cannot write here: {err.strerror}") from None


def run_simulate(args) -> int:
    """``psr simulate``: the file run in the twin; exit 1 at lost steps or bodies touching."""
    from .. import motion
    from ..twin import mujoco_module, simulate

    mujoco_module()
    if args.video and args.video.lower().rsplit(".", 1)[-1] not in ("gif", "mp4"):
        from .options import UsageError

        raise UsageError(f"argument --video: {args.video!r}: a video is a .gif or an .mp4")
    for out in (args.video, args.plot):  # before the run, which can take minutes
        if out:
            _probe_writable(out)
    profile = motion.read_profile(args.profile) if args.profile else None
    rig = rigs.file_rig(args)
    sim = simulate.simulate(args.file, rig, profile, video=args.video, profile_name=args.profile,
                            note=lambda line: print(f"psr simulate: {line}", file=sys.stderr, flush=True))
    run = sim.run
    if run.video_note:
        print(f"psr simulate: warning: {run.video_note}", file=sys.stderr)
    if args.plot:
        from ..plotting import plot_simulation

        plot_simulation(sim, args.plot)
    failure = sim.failure()
    if args.json:
        print_json({**sim.as_json(), "ok": failure is None, "failure": failure})
    else:
        what = "its profile" if sim.against == "profile" else "the file's own poses"
        print(f"{args.file}: {len(run.t_s)} ticks in the twin ({run.t_s[-1]:.1f} s); against {what}: roll-pitch "
              f"error max {sim.max_pose_error_deg:.4f} deg, heave error max {sim.max_heave_error_m * 1e3:.3f} mm")
        print(f"uncommanded motion: yaw {run.yaw_deg.min():+.3f}..{run.yaw_deg.max():+.3f} deg, surge "
              f"{run.surge_m.min():+.4f}..{run.surge_m.max():+.4f} m, sway {run.sway_m.min():+.4f}..{run.sway_m.max():+.4f} m")
        err = np.max(np.abs(run.tracking_error_m), axis=0) / run.step_m
        for i in range(3):
            print(f"slider {i + 1}: tracking error max {err[i]:.3f} steps, lost steps {run.lost_steps[i]}, "
                  f"peak belt force {run.peak_force_n[i]:.1f} N")
        print(f"contacts: {len(run.contacts)}" + (f" (first: {', '.join(run.contacts[0]['bodies'])})" if run.contacts
                                                   else ""))
        print("safe in the twin" if failure is None else "NOT SAFE in the twin" if not sim.safe else
              "safe in the twin, but psr refuses the file (below)")
    if failure:
        print(f"psr simulate: {args.file}: {failure}", file=sys.stderr)
        return 1
    return 0
