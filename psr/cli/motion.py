"""``psr profile``, ``psr export``, ``psr check`` and ``psr replay``: make a motion
profile, check it and write the rig's motion file, check a profile or a written file,
verify a written file against its profile."""

from __future__ import annotations

import argparse
import sys

from . import rigs
from .options import (FORCE_HELP, SEA, TICK_HZ, TOLERANCE_DEG, TOLERANCE_HEAVE_M, LIMITS, UsageError,
                      add_command, interval, option, rig_arguments, sea_arguments)
from .output import print_json

#: --out names that are G-code: the format follows them when --format is not given.
GCODE_SUFFIXES = (".gcode", ".g", ".nc", ".gco", ".ngc", ".tap", ".gc", ".cnc")
#: psr profile boat's sea and hull options, in its help's order (--long-crested after --spread).
BOAT_SEA = ("--sea-state", "--spectrum", "--duration", "--seed", "--hs", "--tp", "--wind", "--direction", "--spread")
BOAT_HULL = ("--domain", "--n", "--length", "--beam", "--heading", "--speed")


def add_parsers(sub) -> None:
    """The subcommands profile, export, check and replay, in that order."""
    _add_profile(sub)
    p = add_command(sub, "export", "check a profile and write the rig's motion file (nothing when unsafe)",
                    "psr export boat.csv --out boat.steps.csv", "psr export boat.csv --format gcode --out boat.gcode")
    p.add_argument("profile", help="profile CSV (docs/motion.md)")
    p.add_argument("--out", required=True, help="motion file to write (nothing is written when unsafe)")
    p.add_argument("--format", choices=("steps", "gcode"), default=None,
                   help="steps: motor steps per tick; gcode: G-code (default: by --out's extension, gcode for "
                        f"{', '.join(GCODE_SUFFIXES)}, else steps; one that contradicts it is refused)")
    p.add_argument("--force", action="store_true", help=FORCE_HELP)
    p.add_argument("--json", action="store_true", help="print the safety report as one JSON object (docs/export.md)")
    rig_arguments(p)
    p.set_defaults(run=run_export)
    p = add_command(sub, "check", "the safety report of a profile, or of a written motion file (exit 1 when unsafe)",
                    "psr check boat.csv", "psr check boat.steps.csv --config config.yaml")
    p.add_argument("profile", help="a profile CSV, or a steps or G-code file psr wrote (checked from its bytes "
                                     "against the config's rig)")
    p.add_argument("--json", action="store_true", help="print the safety report as one JSON object (docs/export.md)")
    rig_arguments(p)
    p.set_defaults(run=run_check, config=None)
    _add_replay(sub)


def _add_profile(sub) -> None:
    p = add_command(sub, "profile", "make a motion profile (a CSV of time, roll, pitch, heave) for the configured rig",
                    "psr profile validation --out validation.csv",
                    "psr profile boat --sea-state 4 --spectrum phillips --fit scale --out boat.csv",
                    "psr profile import docs/examples/log.csv --resample --out imported.csv")
    gen = p.add_subparsers(dest="generator", required=True, title="generators",
                           help="'psr profile GENERATOR --help' for its options")
    common = argparse.ArgumentParser(add_help=False, allow_abbrev=False)
    common.add_argument("--out", required=True, help="the profile CSV to write (nothing is written on an error)")
    common.add_argument("--force", action="store_true", help=FORCE_HELP)
    common.add_argument("--tick-hz", type=option(TICK_HZ), default=None,
                        help=f"sample rate, Hz in {interval(TICK_HZ)} (default: the rig's tick rate)")
    common.add_argument("--fit", choices=("refuse", "scale"), default="refuse",
                        help="a profile the rig cannot follow: refuse (default) or scale it down uniformly to fit")
    rig_arguments(common)
    v = add_command(gen, "validation", "the workspace-validation path (paper Fig. 4)",
                    "psr profile validation --speed-deg-s 5 --out validation.csv", parents=[common])
    v.add_argument("--speed-deg-s", type=option("definitions/validation_profile/properties/speed_deg_s"),
                   default=5.0, help="speed along the path, deg/s (default 5)")
    b = add_command(gen, "boat", "boat motion on a simulated sea (paper Fig. 8)",
                    "psr profile boat --sea-state 4 --spectrum phillips --duration 120 --fit scale --out boat.csv",
                    "psr profile boat --hs 1.5 --tp 6 --long-crested --fit scale --out boat.csv", parents=[common])
    sea_arguments(b, BOAT_SEA)
    b.add_argument("--long-crested", action="store_true", help="all waves along --direction (no --spread)")
    sea_arguments(b, BOAT_HULL)
    i = add_command(gen, "import", "import a CSV of time, roll, pitch, heave",
                    "psr profile import docs/examples/log.csv --out imported.csv",
                    "psr profile import docs/examples/log.csv --resample --fit scale --out imported.csv",
                    parents=[common])
    i.add_argument("source", help="CSV with named columns and units (t_s, roll_deg, pitch_deg, heave_m, ...)")
    i.add_argument("--resample", action="store_true",
                   help="resample to the tick rate (default: the source's times must be on the tick grid)")
    p.set_defaults(run=run_profile)


def _add_replay(sub) -> None:
    from ..validation import node

    p = add_command(sub, "replay", "verify a steps or G-code file, re-run every check, solve its poses forward",
                    "psr replay boat.steps.csv --profile boat.csv",
                    "psr replay boat.gcode --profile boat.csv --plot replay.png")
    p.add_argument("file", help="a steps or G-code file psr wrote")
    p.add_argument("--profile",
                   help="the profile to compare with (never read from the file itself; default: no comparison)")
    p.add_argument("--tolerance-deg", type=option(TOLERANCE_DEG), default=None,
                   help="largest roll-pitch error against --profile, degrees (default: the config's "
                        f"rig.limits.pose_tolerance_deg, {node(LIMITS + 'pose_tolerance_deg')['default']:g})")
    p.add_argument("--tolerance-heave-m", type=option(TOLERANCE_HEAVE_M), default=None,
                   help="largest heave error against --profile, METRES (default: the config's "
                        f"rig.limits.heave_tolerance_m, {node(LIMITS + 'heave_tolerance_m')['default']:g})")
    p.add_argument("--plot", help="write commanded against replayed to this PNG (or .pdf, .svg, .jpg)")
    p.add_argument("--force", action="store_true", help=FORCE_HELP)
    p.add_argument("--json", action="store_true",
                   help="print the safety report and the replay's errors as one JSON object (docs/export.md)")
    rig_arguments(p)
    p.set_defaults(run=run_replay, config=None)


# -- psr profile ----------------------------------------------------------------------

def boat_spec(args) -> dict:
    """The boat generator's parameters the options give (``spread`` always: None is
    long-crested)."""
    spec = {o.key: getattr(args, o.dest) for o in SEA.values()}
    if args.long_crested:
        spec["spread"] = None
    return {k: v for k, v in spec.items() if v is not None or k == "spread"}


def check_sea(spec: dict, tick_hz: float, where: str, flags) -> None:
    """The sea's cross checks (the config's: samples, hull in the domain, what the
    spectrum needs), as usage errors naming the option of ``flags`` that sets the key at
    fault (the key itself where no option sets it)."""
    from .. import motion
    from ..validation import Invalid

    try:
        motion.check_boat(spec, tick_hz, where)
    except Invalid as bad:
        name = bad.key.split(".")[-1]
        option_of = {SEA[f].key: f for f in flags}
        raise UsageError(f"argument {option_of.get(name, name)}: {bad.problem}") from None


def profile_name(out) -> None:
    """A profile is never written under a motion file's name: a .gcode or .steps.csv that
    is a profile would be taken for what can drive the rig."""
    from pathlib import Path

    name = Path(out).name.lower()
    suffix = next((s for s in (".steps.csv", *GCODE_SUFFIXES) if name.endswith(s)), None)
    if suffix is not None:
        raise UsageError(f"argument --out: {out}: a {suffix} file is a motion file, not a profile: "
                         "name the profile .csv")


def run_profile(args) -> int:
    """``psr profile GENERATOR``: a profile the configured rig can follow (or scaled to it)."""
    from .. import export, motion
    from ..files import check_target

    profile_name(args.out)
    check_target(args.out, rigs.inputs(args))

    rig = rigs.load_rig(args)
    tick = rig.tick_hz if args.tick_hz is None else args.tick_hz
    # Everything the options and inputs decide is checked, and the profile made, before
    # the lookup table is loaded (or built).
    if args.generator == "boat":
        spec = boat_spec(args)
        check_sea(dict(spec, fit=args.fit), tick, "options", SEA)
        profile = motion.boat_profile(tick_hz=tick, **spec)
    elif args.generator == "import":
        profile = motion.import_profile(args.source, tick, resample=args.resample)
    else:
        profile = motion.validation_profile(rig, speed_deg_s=args.speed_deg_s, tick_hz=tick)
    solver = rigs.solver(args, rig)
    profile, factor = export.fit_to_rig(solver, profile, scale=args.fit == "scale")
    motion.write_profile(profile, args.out, inputs=rigs.inputs(args))
    note = f", scaled by {factor:.3f} to fit the rig" if factor != 1.0 else ""
    print(f"{args.out}: {len(profile)} samples at {tick:g} Hz ({profile.t_s[-1]:.1f} s){note}; "
          f"roll {profile.roll_deg.min():.2f}..{profile.roll_deg.max():.2f} deg, "
          f"pitch {profile.pitch_deg.min():.2f}..{profile.pitch_deg.max():.2f} deg, "
          f"heave {profile.heave_m.min():.3f}..{profile.heave_m.max():.3f} m")
    return 0


# -- psr export and psr check ---------------------------------------------------------

def motion_format(out, fmt: str | None) -> str:
    """The export's format: ``fmt``, or by the extension of ``out``. A steps file named
    as G-code would be put on the board's card; G-code named .csv read as a table."""
    from pathlib import Path

    suffix = Path(out).suffix.lower()
    if fmt is None:
        return "gcode" if suffix in GCODE_SUFFIXES else "steps"
    if (fmt == "steps" and suffix in GCODE_SUFFIXES) or (fmt == "gcode" and suffix == ".csv"):
        raise UsageError(f"argument --format: {fmt} contradicts --out {out} (a {suffix} file is "
                         f"{'G-code' if suffix in GCODE_SUFFIXES else 'a table'}): name the file for its format, "
                         "or leave --format out to follow the name")
    return fmt


def long_profile(path, profile) -> None:
    """The plan's run bound (docs/motion.md, "Bounds") naming the file, before the lookup
    table is loaded."""
    from ..profile import PLAN_S_PER_SAMPLE, check_run

    check_run(len(profile), PLAN_S_PER_SAMPLE, profile.tick_hz, "plan and check", f"{path}: the profile is",
              "split it into shorter profiles")


def unsafe(command, path, report) -> int:
    """The one line of an unsafe motion on stderr; exit status 1."""
    print(f"psr {command}: {path}: unsafe: {report.first_failure()}", file=sys.stderr)
    return 1


def _lead_in(solver, profile) -> int | None:
    """The lead-in ticks of the profile's trajectory (file time to profile time), or None."""
    from .. import export

    try:
        return export.trajectory(solver, profile).lead_in
    except ValueError:  # a sample out of reach: the report's times are the profile's own
        return None


def run_export(args) -> int:
    """``psr export``: the profile checked, the motion file written (nothing when unsafe)."""
    from .. import export, motion
    from ..files import check_target

    args.format = motion_format(args.out, args.format)
    check_target(args.out, rigs.inputs(args))  # before any work: a bad target fails at once
    profile = motion.read_profile(args.profile)
    long_profile(args.profile, profile)
    solver = rigs.solver(args)
    tick = solver.rig.tick_hz
    try:
        traj, report = export.export(solver, profile, args.out, args.format, source=args.profile,
                                     inputs=rigs.inputs(args))
    except export.UnsafeProfile as err:
        # the whole report on stdout; the handler's one line on stderr
        if args.json:
            print_json({"profile": args.profile, "out": None, "written": False, "format": args.format,
                        **err.report.as_json(tick, _lead_in(solver, profile))})
        else:
            print(err.report.text())
        raise
    if args.json:
        print_json({"profile": args.profile, "out": args.out, "written": True, "format": args.format,
                    "ticks": len(traj.t_s), "lead_out_ticks": traj.lead_out,
                    **report.as_json(tick, traj.lead_in)})
        return 0
    print(report.text())
    print(f"{args.out}: {len(traj.t_s)} ticks ({traj.lead_in} lead-in, {traj.lead_out} lead-out) at "
          f"{tick:g} Hz, {args.format}")
    return 0


def run_check(args) -> int:
    """``psr check``: the safety report of a profile or of a written motion file."""
    from .. import motionfile

    if motionfile.kind_of(args.profile):
        v = motionfile.verify(args.profile, rigs.file_rig(args))
        if args.json:
            print_json({"file": args.profile, "kind": v.file.kind, "warnings": list(v.file.warnings),
                        **v.report.as_json(v.rig.tick_hz, int(v.file.header["lead_in_ticks"]))})
        else:
            for note in v.file.warnings:
                print(f"warning: {note}")
            print(v.report.text())
        return 0 if v.ok else unsafe("check", args.profile, v.report)
    from .. import export, motion

    profile = motion.read_profile(args.profile)
    long_profile(args.profile, profile)
    if args.config is None:
        args.config = "config.yaml"
    solver = rigs.solver(args)
    traj, report = export.plan(solver, profile)
    if args.json:
        print_json({"file": args.profile, "kind": "profile", "warnings": [],
                    **report.as_json(solver.rig.tick_hz, traj.lead_in if traj is not None else None)})
    else:
        print(report.text())
    return 0 if report.ok else unsafe("check", args.profile, report)


# -- psr replay -----------------------------------------------------------------------

def run_replay(args) -> int:
    """``psr replay``: a written file verified, every check re-run, its poses solved forward."""
    from .. import motion, motionfile

    profile = motion.read_profile(args.profile) if args.profile else None
    # the tolerances default to the config's limits (the export's profile error check)
    out = motionfile.replay(args.file, rigs.file_rig(args), profile, tolerance_deg=args.tolerance_deg,
                            tolerance_heave_m=args.tolerance_heave_m, profile_name=str(args.profile))
    v = out["verification"]
    if not args.json:
        for note in v.file.warnings:
            print(f"warning: {note}")
        print(v.report.text())
    if args.plot:
        from ..plotting import plot_replay

        plot_replay(profile, out, args.plot, tolerance_deg=out["tolerance_deg"])
    failure = (v.report.first_failure() or ("left the physical branch" if not out["branch_ok"] else "")
               or out["first_error"])
    if args.json:
        replayed = {k: out.get(k) for k in ("branch_ok", "max_error_deg", "rms_error_deg", "max_heave_error_m",
                                            "first_error")}
        print_json({"file": args.file, "kind": v.file.kind, "profile": args.profile,
                    "warnings": list(v.file.warnings), "replayed_ticks": len(out["t_s"]),
                    "tolerance_deg": out["tolerance_deg"], "tolerance_heave_m": out["tolerance_heave_m"],
                    **replayed,
                    **v.report.as_json(v.rig.tick_hz, int(v.file.header["lead_in_ticks"])),
                    "ok": not failure, "failure": failure or None})
    elif profile is None:
        print(f"{args.file}: replayed {len(out['t_s'])} profile ticks ({v.file.kind}); no --profile to compare with")
    else:
        print(f"{args.file} against {args.profile}: roll-pitch error max {out['max_error_deg']:.4f} deg, "
              f"RMS {out['rms_error_deg']:.4f} deg; heave error max {out['max_heave_error_m'] * 1e3:.2f} mm")
    if failure:
        print(f"psr replay: {args.file}: {failure}", file=sys.stderr)
        return 1
    return 0
