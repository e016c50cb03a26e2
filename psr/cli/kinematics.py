"""``psr forward``, ``psr workspace`` and ``psr inverse``: one pose, one design's
workspace, the slider heights of one pose of the configured rig."""

from __future__ import annotations

import json
import math

import numpy as np

from ..constraints import EQ16_THRESHOLD
from ..design import Design
from ..forward import forward
from ..quoting import json_safe
from . import rigs
from .options import (ANGLE_DEG, EQ16, HEAVE_M, HEIGHT_R, FORCE_HELP, add_command, design_arguments, grid_heights,
                      interval, option, rig_arguments, threshold, vertices)


def add_parsers(sub) -> None:
    """The subcommands forward, workspace and inverse, in that order."""
    p = add_command(sub, "forward", "solve one pose from slider heights",
                    "psr forward --l 1 --d 1 --heights 2.5 2 2.5", "psr forward --l 1 --d 1 --heights 2.5 2 2.5 --json")
    design_arguments(p)
    p.add_argument("--heights", type=option(HEIGHT_R), nargs=3, required=True, metavar=("H1", "H2", "H3"),
                   help="slider heights, in the unit of r")
    p.add_argument("--eq16", type=option(EQ16), default=EQ16_THRESHOLD,
                   help=f"Eq. 16 threshold (default {EQ16_THRESHOLD:g})")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(run=run_forward)

    p = add_command(sub, "workspace", "the roll-pitch workspace of one design: area, pieces, ranges, coupling",
                    "psr workspace --l 0.975 --d 1.15 --gamma 30 --plot workspace.png",
                    "psr workspace --l 1 --d 1 --eq16 none --n 400 --json")
    design_arguments(p, gamma_help="given: the ball-joint limit is in force at this angle")
    p.add_argument("--eq16", type=threshold, default=EQ16_THRESHOLD,
                   help=f"Eq. 16 threshold, or 'none' (default {EQ16_THRESHOLD:g})")
    p.add_argument("--eq15", action="store_true", help="also require Eq. 15")
    p.add_argument("--no-eq14", action="store_true", help="do not require Eq. 14")
    # workspace.SliderGrid's n: stated here, as importing psr.workspace (and shapely) for every command's parser
    # would slow every command
    p.add_argument("--n", type=grid_heights, default=200, help="heights per slider (default 200)")
    p.add_argument("--polygon", type=vertices,
                   help="scoring polygon 'roll,pitch roll,pitch ...' (degrees); its area is reported too "
                        "(default: none)")
    p.add_argument("--plot", help="write the workspace with its slider curves to this PNG")
    p.add_argument("--force", action="store_true", help=FORCE_HELP)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(run=run_workspace)

    p = add_command(sub, "inverse", "slider heights for a desired roll, pitch and heave of the configured rig",
                    "psr inverse --roll 10 --pitch 5 --heave 0.03",
                    "psr inverse --roll 10 --pitch 5 --method interp --json")
    p.add_argument("--roll", type=option(ANGLE_DEG), required=True, help=f"roll, degrees in {interval(ANGLE_DEG)}")
    p.add_argument("--pitch", type=option(ANGLE_DEG), required=True,
                   help=f"pitch, degrees in {interval(ANGLE_DEG)}")
    p.add_argument("--heave", type=option(HEAVE_M), default=0.0,
                   help="metres above the mid-travel home pose (default 0)")
    p.add_argument("--method", choices=("exact", "interp"), default="exact",
                   help="exact (IPOPT, default) or interp (the paper's Eq. 17 on the lookup table)")
    rig_arguments(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(run=run_inverse)


def design_of(args) -> Design:
    """The design of the options :func:`psr.cli.options.design_arguments` added."""
    gamma = Design.gamma_deg if args.gamma is None else args.gamma
    return Design(l=args.l, d=args.d, r=args.r, gamma_deg=gamma, ball_joint_limit_deg=args.ball_joint_limit)


def run_forward(args) -> int:
    """``psr forward``: the pose of the heights, and which constraints hold."""
    design = design_of(args)
    pose = forward(design, args.heights)
    holds = pose.holds(args.eq16)
    if args.json:
        out = {
            "roll_deg": pose.roll_deg, "pitch_deg": pose.pitch_deg, "yaw_deg": pose.yaw_deg,
            "center": pose.center.tolist(), "hinge_deg": pose.hinge_deg.tolist(),
            "ball_joint_deg": pose.ball_joint_deg.tolist(), "corners": pose.corners.tolist(),
            "converged": True, "heights": pose.heights.tolist(), **holds,
        }
        print(json.dumps(json_safe(out)))
        return 0
    fmt = lambda v: " ".join(f"{x:9.4f}" for x in np.atleast_1d(v))  # noqa: E731
    print(f"design      r={design.r:g} l={design.l:g} d={design.d:g} gamma={design.gamma_deg:g} deg")
    print(f"heights     {fmt(pose.heights)}")
    print(f"roll        {pose.roll_deg:9.4f} deg")
    print(f"pitch       {pose.pitch_deg:9.4f} deg")
    print(f"yaw         {pose.yaw_deg:9.4f} deg")
    print(f"centre      {fmt(pose.center)}   (x, y, z: sway, surge, heave)")
    print(f"hinge       {fmt(pose.hinge_deg)} deg")
    print(f"ball joint  {fmt(pose.ball_joint_deg)} deg   (limit {design.ball_joint_limit_deg:g})")
    for name, label in (("eq14", "Eq. 14 (arms outside the platform)"), ("eq15", "Eq. 15 (arm not through platform)"),
                        ("eq16", f"Eq. 16 (<a, z'>/l >= {args.eq16:g})")):
        print(f"{label:38s} {'holds' if holds[name] else 'VIOLATED'}")
    return 0


def _workspace(args, design):
    """The workspace's report (the --json object), its sweep, validity, region and the
    boundary rule's areas."""
    from .. import workspace as ws

    grid = ws.SliderGrid(n=args.n)
    constraints = ws.Constraints(eq14=not args.no_eq14, eq15=args.eq15, eq16=args.eq16,
                                 ball_joint=args.gamma is not None)
    polygon = ws.scoring_polygon(args.polygon) if args.polygon else None
    sweep = ws.sweep(design, grid)
    valid = sweep.valid(constraints)
    region = ws.region(sweep, valid)
    out = {
        "area_deg2": region.area_deg2, "pieces": region.pieces, "holes": region.holes,
        "roll_range_deg": list(region.roll_range_deg), "pitch_range_deg": list(region.pitch_range_deg),
        **ws.coupling(sweep, valid),
        "constraints": {"eq14": constraints.eq14, "eq15": constraints.eq15, "eq16": constraints.eq16,
                        "ball_joint": constraints.ball_joint,
                        "gamma_deg": design.gamma_deg if constraints.ball_joint else None},
    }
    if polygon is not None:
        out["polygon_area_deg2"] = ws.area(sweep, valid, polygon)
    # area_deg2 is the region's (whole cells, the paper's rule); the boundary rule's beside it
    boundary = ws.workspace_areas(sweep, constraints, polygon)
    out["boundary_area_deg2"] = boundary[0]
    if polygon is not None:
        out["boundary_polygon_area_deg2"] = boundary[1]
    return out, sweep, valid, region, boundary


def run_workspace(args) -> int:
    """``psr workspace``: the area, pieces, ranges and coupling of one design's workspace."""
    design = design_of(args)
    out, sweep, valid, region, boundary = _workspace(args, design)
    if args.plot:
        from ..plotting import plot_workspace_with_slider_curves

        plot_workspace_with_slider_curves(sweep, valid, region, args.plot, boundary_area_deg2=boundary[0])
    if args.json:
        print(json.dumps(json_safe(out)))  # an empty workspace's ranges are null
        return 0
    span = lambda r: (f"{r[0]:.2f} .. {r[1]:.2f} deg" if all(map(math.isfinite, r))  # noqa: E731
                      else "none (no valid pose on this grid)")
    ball_joint = out["constraints"]["ball_joint"]
    grid = sweep.grid
    print(f"design      r={design.r:g} l={design.l:g} d={design.d:g}"
          + (f" gamma={design.gamma_deg:g} deg (ball-joint limit {design.ball_joint_limit_deg:g})"
             if ball_joint else ""))
    print(f"grid        slider 1 at {grid.h1:g}, sliders 2 and 3: {grid.n} heights in [{grid.lo:g}, {grid.hi:g}]")
    print(f"area        {region.area_deg2:.1f} deg^2 in {region.pieces} piece(s), {region.holes} hole(s) "
          f"(whole cells; with the cut cells' valid parts {boundary[0]:.1f})")
    if "polygon_area_deg2" in out:
        print(f"in polygon  {out['polygon_area_deg2']:.1f} deg^2 (with the cut cells' parts {boundary[1]:.1f})")
    print(f"roll        {span(region.roll_range_deg)}")
    print(f"pitch       {span(region.pitch_range_deg)}")
    print(f"max |yaw|   {out['max_abs_yaw_deg']:.2f} deg; max |surge| {out['max_abs_surge']:.3f} r, "
          f"max |sway| {out['max_abs_sway']:.3f} r")
    return 0


def run_inverse(args) -> int:
    """``psr inverse``: the slider heights of one roll, pitch and heave of the configured rig."""
    solver = rigs.solver(args)
    if args.method == "exact":
        result = solver.exact(args.roll, args.pitch, args.heave)
    else:
        result = solver.interpolated(args.roll, args.pitch, args.heave)
    if args.json:
        print(json.dumps(json_safe(result.as_json())))
        return 0
    rig = solver.rig
    print(f"rig         r={rig.r_m:g} m, l={rig.design.l * rig.r_m:g} m, d={rig.design.d * rig.r_m:g} m, "
          f"gamma={rig.design.gamma_deg:g} deg; rail travel {rig.travel_m[0]:g}..{rig.travel_m[1]:g} m")
    print(f"target      roll {args.roll:g} deg, pitch {args.pitch:g} deg, heave {args.heave:g} m  ({result.method})")
    print("heights     " + "  ".join(f"{h:.6f} m" for h in result.heights_m)
          + "   (" + " ".join(f"{h:.6f}" for h in result.heights_r) + " r)")
    print(f"pose        roll {result.roll_deg:.6f}, pitch {result.pitch_deg:.6f}, yaw {result.yaw_deg:.4f} deg")
    print("centre      " + " ".join(f"{c:.4f}" for c in result.center_m) + " m")
    return 0
