"""``python -m psr``: the things a person does by hand.

Commands print a readable summary, or one JSON object with ``--json``; an input that
has no answer (no home pose, no solution on the physical branch, an invalid design)
prints the reason on stderr and exits with status 1.
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from .design import Design, DesignError, NoHomePose
from .forward import NoSolution, forward


def _design_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--l", type=float, required=True, help="arm length, in the unit of r")
    parser.add_argument("--d", type=float, required=True, help="platform edge, in the unit of r")
    parser.add_argument("--r", type=float, default=1.0, help="rail radius (default 1)")
    parser.add_argument("--gamma", type=float, default=30.0, help="ball-joint mounting angle, degrees (default 30)")
    parser.add_argument("--ball-joint-limit", type=float, default=30.0,
                        help="ball-joint limit, degrees (default 30)")


def _design(args) -> Design:
    return Design(l=args.l, d=args.d, r=args.r, gamma_deg=args.gamma, ball_joint_limit_deg=args.ball_joint_limit)


def _cmd_forward(args) -> int:
    design = _design(args)
    pose = forward(design, args.heights)
    holds = pose.holds(args.eq16)
    if args.json:
        out = {
            "roll_deg": pose.roll_deg, "pitch_deg": pose.pitch_deg, "yaw_deg": pose.yaw_deg,
            "center": pose.center.tolist(), "hinge_deg": pose.hinge_deg.tolist(),
            "ball_joint_deg": pose.ball_joint_deg.tolist(), "corners": pose.corners.tolist(),
            "converged": True, "heights": pose.heights.tolist(), **holds,
        }
        print(json.dumps(out))
        return 0
    fmt = lambda v: " ".join(f"{x:9.4f}" for x in np.atleast_1d(v))  # noqa: E731
    print(f"design      r={design.r:g} l={design.l:g} d={design.d:g} gamma={design.gamma_deg:g} deg")
    print(f"heights     {fmt(pose.heights)}")
    print(f"roll        {pose.roll_deg:9.4f} deg")
    print(f"pitch       {pose.pitch_deg:9.4f} deg")
    print(f"yaw         {pose.yaw_deg:9.4f} deg")
    print(f"centre      {fmt(pose.center)}   (surge, sway, heave)")
    print(f"hinge       {fmt(pose.hinge_deg)} deg")
    print(f"ball joint  {fmt(pose.ball_joint_deg)} deg   (limit {design.ball_joint_limit_deg:g})")
    for name, label in (("eq14", "Eq. 14 (arms outside the platform)"), ("eq15", "Eq. 15 (arm not through platform)"),
                        ("eq16", f"Eq. 16 (<a, z'>/l >= {args.eq16:g})")):
        print(f"{label:38s} {'holds' if holds[name] else 'VIOLATED'}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m psr", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("forward", help="solve one pose from slider heights")
    _design_arguments(p)
    p.add_argument("--heights", type=float, nargs=3, required=True, metavar=("H1", "H2", "H3"),
                   help="slider heights, in the unit of r")
    p.add_argument("--eq16", type=float, default=0.45, help="Eq. 16 threshold (default 0.45)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(run=_cmd_forward)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.run(args)
    except (DesignError, NoHomePose, NoSolution, ValueError) as err:
        print(f"psr {args.command}: {err}", file=sys.stderr)
        return 1
