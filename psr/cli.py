"""``python -m psr``: the things a person does by hand.

Commands print a readable summary, or one JSON object with ``--json``. Errors are one
line on stderr, ``psr <command>: <message>``, never a traceback: an input that has no
answer (no home pose, no solution on the physical branch, a bad config or file) exits
with status 1, a usage error (an unknown or abbreviated option, an option value out of
its range) with 2, an interrupt with 130 (SIGTERM 143); anything unexpected exits 1 with
a line that names it and ``--debug`` prints the traceback too. Bare ``psr`` prints the
command list on stderr and exits 2. ``check``, ``replay`` and ``forces`` exit 1 when the
motion is unsafe or the motors too weak.
"""

from __future__ import annotations

import argparse
from pathlib import Path
import json
import math
import re
import sys

import numpy as np

from .design import Design
from .forward import forward

#: Numbers on the command line: plain decimals (``1_0``, ``0x10`` are refused).
_NUMBER = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?\Z")
_INTEGER = re.compile(r"[+-]?[0-9]+\Z")
_NEGATIVE = re.compile(r"-(?:(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?|inf|infinity|nan)\Z", re.I)
_WORDS = {"nan": math.nan, "+nan": math.nan, "-nan": math.nan, "inf": math.inf, "+inf": math.inf,
          "-inf": -math.inf, "infinity": math.inf, "+infinity": math.inf, "-infinity": -math.inf}


class UsageError(Exception):
    """A command line psr cannot run: exit status 2."""


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line (``psr <command>: ...``), not usage text and
    an exit; and an option is spelled out (``--sea 4`` is no ``--sea-state 4``)."""

    def __init__(self, *args, **kwargs):
        kwargs["allow_abbrev"] = False
        super().__init__(*args, **kwargs)
        # argparse takes '-inf', '-nan' and '-1e-3' for options (its pattern knows only
        # -1 and -1.5): '--heights -inf 2 2.5' said "expected 3 arguments" instead of
        # "not finite". No psr option looks like a number, so every such word is a value.
        self._negative_number_matcher = _NEGATIVE

    def error(self, message):
        raise UsageError(message)


def _option(rule, integer: bool = False):
    """An argparse type: a plain decimal number meeting ``rule`` (a schema pointer into
    psr/config.schema.yaml, or a rule mapping), with the rule in its message."""
    from . import config

    def parse(text: str):
        node = dict(config.node(rule)) if isinstance(rule, str) else dict(rule)
        if isinstance(node.get("type"), list):  # null is for the config (a default); not an option value
            node["type"] = [t for t in node["type"] if t != "null"]
        t = text.strip()
        if (_INTEGER if integer else _NUMBER).match(t):
            value = int(t) if integer else float(t)
            if integer and not config.finite(value):  # no float holds it: beyond every range
                raise argparse.ArgumentTypeError(f"must be {config.describe(node)}, got {config.show(value)}")
        elif not integer and t.lower() in _WORDS:
            value = _WORDS[t.lower()]
        else:
            raise argparse.ArgumentTypeError(f"must be {config.describe(node)}, got {text!r}")
        problem = config.check_value(rule, value) if isinstance(rule, str) else _check_rule(rule, value)
        if problem:
            raise argparse.ArgumentTypeError(f"must be {config.describe(node)}, got {config.got(value)}")
        return value

    parse.__name__ = "integer" if integer else "number"
    return parse


def _check_rule(rule: dict, value) -> str | None:
    from . import config

    ok = math.isfinite(value)
    if ok and "minimum" in rule:
        ok = value >= rule["minimum"]
    if ok and "exclusiveMinimum" in rule:
        ok = value > rule["exclusiveMinimum"]
    if ok and "maximum" in rule:
        ok = value <= rule["maximum"]
    if ok and "exclusiveMaximum" in rule:
        ok = value < rule["exclusiveMaximum"]
    return None if ok else f"must be {config.describe(rule)}, got {config.got(value)}"


def _rule(kind: str = "number", **bounds) -> dict:
    return {"type": kind, **bounds}


LENGTH_R = _rule(exclusiveMinimum=0, maximum=1000)
HEIGHT_R = _rule(minimum=-1000, maximum=1000)
ANGLE_DEG = _rule(minimum=-90, maximum=90)
GAMMA_DEG = _rule(minimum=0, maximum=90)
LIMIT_DEG = _rule(exclusiveMinimum=0, exclusiveMaximum=90)
EQ16 = _rule(minimum=-1, maximum=1)
HEAVE_M = _rule(minimum=-100, maximum=100)
LAG_S = _rule(minimum=0, maximum=3600)
TOLERANCE_DEG = _rule(exclusiveMinimum=0, maximum=1)  # as the config's (schema): wider, any sea replays "safe"
TOLERANCE_HEAVE_M = _rule(exclusiveMinimum=0, maximum=0.05)
PAYLOAD_KG = "definitions/sizing_requirement/properties/payload_kg"  # the schema's rule (at most 10 t)
FORCE_HELP = ("replace an existing file psr did not write (default: only a file psr wrote of that kind is "
              "replaced; any other is refused, exit 1, nothing written)")
BOAT = "definitions/boat_profile/properties/"


def _json(obj):
    """``obj`` with every non-finite float as null (JSON has no NaN), arrays as lists."""
    if isinstance(obj, np.ndarray):
        return _json(obj.tolist())
    if isinstance(obj, dict):
        return {k: _json(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_json(v) for v in obj]
    if isinstance(obj, (float, np.floating)):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


#: The commands whose --json promises one JSON object on stdout, a refusal included
#: (docs/export.md): ``{"ok": false, "error": ...}`` when they print none of their own.
JSON_COMMANDS = ("check", "export", "replay", "forces")
_printed_json = []  # the objects main's run printed: a refusal after its report prints no second


def _print_json(obj) -> None:
    print(json.dumps(_json(obj)))
    _printed_json.append(True)


def _design_arguments(parser: argparse.ArgumentParser, gamma_help: str = "default 30") -> None:
    parser.add_argument("--l", type=_option(LENGTH_R), required=True, help="arm length, in the unit of r")
    parser.add_argument("--d", type=_option(LENGTH_R), required=True, help="platform edge, in the unit of r")
    parser.add_argument("--r", type=_option(LENGTH_R), default=1.0, help="rail radius (default 1)")
    parser.add_argument("--gamma", type=_option(GAMMA_DEG), default=None,
                        help=f"ball-joint mounting angle, degrees ({gamma_help})")
    parser.add_argument("--ball-joint-limit", type=_option(LIMIT_DEG), default=30.0,
                        help="ball-joint limit, degrees (default 30)")


def _design(args) -> Design:
    gamma = 30.0 if args.gamma is None else args.gamma
    return Design(l=args.l, d=args.d, r=args.r, gamma_deg=gamma, ball_joint_limit_deg=args.ball_joint_limit)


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
        print(json.dumps(_json(out)))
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


def _threshold(text: str) -> float | None:
    return None if text.strip().lower() == "none" else _option(EQ16)(text)


_threshold.__name__ = "threshold"


def _vertices(text: str) -> list[tuple[float, float]]:
    try:
        pairs = [pair.split(",") for pair in text.split()]
        if any(len(p) != 2 or not all(_NUMBER.match(v.strip()) for v in p) for p in pairs):
            raise ValueError
        vertices = [tuple(float(v) for v in p) for p in pairs]
        if not all(abs(v) <= 180 for p in vertices for v in p):
            raise ValueError
        return vertices
    except ValueError:
        raise argparse.ArgumentTypeError(f"polygon must be 'roll,pitch roll,pitch ...' of numbers in [-180, 180] "
                                         f"degrees, got {text!r}") from None


def _grid_heights(text: str) -> int:
    from .config import max_grid_heights

    return _option(_rule("integer", minimum=10, maximum=max_grid_heights()), integer=True)(text)


_grid_heights.__name__ = "integer"


def _cmd_workspace(args) -> int:
    from . import workspace as ws

    design = _design(args)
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
    if args.plot:
        from .plotting import plot_workspace_with_slider_curves

        plot_workspace_with_slider_curves(sweep, valid, region, args.plot, boundary_area_deg2=boundary[0])
    if args.json:
        print(json.dumps(_json(out)))  # an empty workspace's ranges are null
        return 0
    span = lambda r: (f"{r[0]:.2f} .. {r[1]:.2f} deg" if all(map(math.isfinite, r))  # noqa: E731
                      else "none (no valid pose on this grid)")
    print(f"design      r={design.r:g} l={design.l:g} d={design.d:g}"
          + (f" gamma={design.gamma_deg:g} deg (ball-joint limit {design.ball_joint_limit_deg:g})"
             if constraints.ball_joint else ""))
    print(f"grid        slider 1 at {grid.h1:g}, sliders 2 and 3: {grid.n} heights in [{grid.lo:g}, {grid.hi:g}]")
    print(f"area        {region.area_deg2:.1f} deg^2 in {region.pieces} piece(s), {region.holes} hole(s) "
          f"(whole cells; with the cut cells' valid parts {boundary[0]:.1f})")
    if polygon is not None:
        print(f"in polygon  {out['polygon_area_deg2']:.1f} deg^2 (with the cut cells' parts {boundary[1]:.1f})")
    print(f"roll        {span(region.roll_range_deg)}")
    print(f"pitch       {span(region.pitch_range_deg)}")
    print(f"max |yaw|   {out['max_abs_yaw_deg']:.2f} deg; max |surge| {out['max_abs_surge']:.3f} r, "
          f"max |sway| {out['max_abs_sway']:.3f} r")
    return 0


def _load_rig(args):
    """The rig of ``--config``, through psr's one config loader (every error names the
    file and key)."""
    from . import config
    from .config import rig_from_config

    cfg = config.load(args.config, check_sources=False)
    return rig_from_config(cfg, args.config, top6=args.top6)


#: The workflow's lookup table (workflow/rules/path.smk): read when it was made for the
#: command's rig, never written by a command without ``--table``.
WORKFLOW_TABLE = "results/lookup_table.npz"


def _table_cache():
    """The directory of the commands' own lookup tables, one per design and grid
    (``$PSR_CACHE_DIR/lookup``, default ``~/.cache/psr/lookup``), or None where it is not
    private to this user: a table planted there would steer the inverse queries."""
    import os
    import stat

    from .compiled import cache_dir
    from .files import untrusted

    try:
        root = cache_dir()
        path = root / "lookup"
        path.mkdir(mode=0o700, parents=True, exist_ok=True)
        for where in (root, path):
            st = os.stat(where, follow_symlinks=False)
            if not stat.S_ISDIR(st.st_mode) or untrusted(st, str(where)):
                return None
    except (OSError, RuntimeError, KeyError):  # no home directory, or no way to create it
        return None
    return path


def cached_table_path(rig):
    """Where the commands keep the lookup table of ``rig``'s design and grid (None: no
    private cache directory). The name is a digest of what the table depends on."""
    import hashlib

    from . import lookup

    folder = _table_cache()
    if folder is None:
        return None
    key = hashlib.sha256(json.dumps(lookup.table_meta(rig), sort_keys=True).encode()).hexdigest()[:16]
    return folder / f"table_{key}.npz"


def _table(args, rig):
    """The lookup table of ``rig``. With ``--table``: that file, built there if missing or
    made for another design. Without: the workflow's table if it was made for this rig
    (read, never written: another design's stays for the workflow), else the commands'
    own table of this design in the cache directory, built there the first time."""
    from . import lookup

    if args.table is not None:
        others = tuple(p for p in _inputs(args) if p is not args.table)  # the table may be rebuilt in its place
        return lookup.load_or_build(args.table, rig, inputs=others)
    if lookup.is_table(WORKFLOW_TABLE):
        try:
            return lookup.load(WORKFLOW_TABLE, rig)
        except ValueError:  # another design's (or unreadable): the workflow's to rebuild
            pass
    path = cached_table_path(rig)
    if path is None:
        print(f"psr {args.command}: the cache directory is not private to you (PSR_CACHE_DIR): the lookup "
              "table is built for this command only; name a file with --table to keep it", file=sys.stderr)
        return lookup.build(rig)
    return _cached_table(args, path, rig)


def _cached_table(args, path, rig):
    """The table of ``rig`` at ``path`` in the private cache: one that is a symbolic link
    or writable by others is not trusted (built for this command only, the file left to
    its owner); one that is damaged (not a whole psr table: cut off, or not ours) is psr's
    own file and is rebuilt in its place, atomically, with a one-line warning."""
    import os
    import stat

    from . import lookup
    from .files import untrusted

    try:
        st = os.lstat(path)
    except FileNotFoundError:
        st = None
    if st is not None:
        why = ("is a symbolic link" if stat.S_ISLNK(st.st_mode) else
               "is not a regular file" if not stat.S_ISREG(st.st_mode) else untrusted(st, "it"))
        if why:
            print(f"psr {args.command}: warning: {path}: {why}: not used (a table planted there would steer the "
                  "inverse queries); the lookup table is built for this command only: delete it to let psr keep "
                  "its own", file=sys.stderr)
            return lookup.build(rig)
        if not lookup.is_table(path):
            print(f"psr {args.command}: warning: {path}: psr's cached lookup table is damaged (not a whole psr "
                  "lookup table): rebuilt", file=sys.stderr)
            try:
                os.unlink(path)  # the cache's own file: replaced (the new one written atomically)
            except FileNotFoundError:  # another psr command got there first
                pass
    return lookup.load_or_build(path, rig, inputs=_inputs(args))


def _solver(args, rig=None):
    from .inverse import InverseSolver

    rig = rig or _load_rig(args)
    return InverseSolver(rig, _table(args, rig))


def _cmd_inverse(args) -> int:
    solver = _solver(args)
    if args.method == "exact":
        result = solver.exact(args.roll, args.pitch, args.heave)
    else:
        result = solver.interpolated(args.roll, args.pitch, args.heave)
    if args.json:
        print(json.dumps(_json(result.as_json())))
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


def _rig_arguments(p) -> None:
    p.add_argument("--config", default="config.yaml", help="config with the rig: section (default config.yaml)")
    p.add_argument("--table", default=None,
                   help="lookup table file, built there if missing or made for another design (default: the "
                        "workflow's results/lookup_table.npz when made for this rig, which is never written, else "
                        "this design's table in $PSR_CACHE_DIR/lookup, default ~/.cache/psr/lookup)")
    p.add_argument("--top6", default="reports/top6.csv",
                   help="the study's tables, for rig.design: table_iii (default reports/top6.csv)")


#: The boat generator's options and the parameter (and schema rule) each sets: the
#: duration, then :class:`psr.motion.BoatSpec`'s parameters in its order. Each option's
#: value is ``args.<option without "--", "-" as "_">``.
BOAT_OPTIONS = {"duration_s": "--duration", "sea_state": "--sea-state", "spectrum": "--spectrum", "seed": "--seed",
                "significant_height_m": "--hs", "peak_period_s": "--tp", "wind_speed_mps": "--wind",
                "direction_deg": "--direction", "spread": "--spread", "domain_m": "--domain", "n": "--n",
                "length_m": "--length", "beam_m": "--beam", "heading_deg": "--heading", "speed_mps": "--speed"}


#: The sea's grid options' help: left out, the grid is chosen for the sea (waves.choose_grid).
GRID_HELP = {"domain_m": "simulated sea, m square (default: 400 m, or larger when the sea's peak wavelength "
                         "needs it)",
             "n": "modes per side (default: 128, or more when --domain is given and the sea needs them)"}


def _boat_spec(args) -> dict:
    spec = {name: getattr(args, option[2:].replace("-", "_")) for name, option in BOAT_OPTIONS.items()}
    if args.long_crested:
        spec["spread"] = None
    return {k: v for k, v in spec.items() if v is not None or k == "spread"}


def _check_boat_options(spec: dict, tick_hz: float) -> None:
    """The boat options' cross checks (the config's: samples, hull in the domain, what
    the spectrum needs), as usage errors naming the option."""
    from . import config, motion

    try:
        motion.check_boat(spec, tick_hz, "options")
    except config.Invalid as bad:
        name = bad.key.split(".")[-1]
        raise UsageError(f"argument {BOAT_OPTIONS.get(name, name)}: {bad.problem}") from None


def _cmd_profile(args) -> int:
    from . import export, motion
    from .files import check_target

    _profile_name(args.out)
    check_target(args.out, _inputs(args))

    rig = _load_rig(args)
    tick = rig.tick_hz if args.tick_hz is None else args.tick_hz
    # Everything the options and inputs decide is checked, and the profile made, before
    # the lookup table is loaded (or built).
    if args.generator == "boat":
        spec = _boat_spec(args)
        _check_boat_options(dict(spec, fit=args.fit), tick)
        profile = motion.boat_profile(tick_hz=tick, **spec)
    elif args.generator == "import":
        profile = motion.import_profile(args.source, tick, resample=args.resample)
    else:
        profile = motion.validation_profile(rig, speed_deg_s=args.speed_deg_s, tick_hz=tick)
    solver = _solver(args, rig)
    profile, factor = export.fit_to_rig(solver, profile, scale=args.fit == "scale")
    motion.write_profile(profile, args.out, inputs=_inputs(args))
    note = f", scaled by {factor:.3f} to fit the rig" if factor != 1.0 else ""
    print(f"{args.out}: {len(profile)} samples at {tick:g} Hz ({profile.t_s[-1]:.1f} s){note}; "
          f"roll {profile.roll_deg.min():.2f}..{profile.roll_deg.max():.2f} deg, "
          f"pitch {profile.pitch_deg.min():.2f}..{profile.pitch_deg.max():.2f} deg, "
          f"heave {profile.heave_m.min():.3f}..{profile.heave_m.max():.3f} m")
    return 0


def _inputs(args) -> tuple:
    """The files a command reads: none of them may be one of its outputs."""
    names = ("profile", "file", "config", "table", "top6", "source", "imu")
    found = tuple(getattr(args, n) for n in names if getattr(args, n, None))
    if hasattr(args, "table") and args.table is None:
        found += (WORKFLOW_TABLE,)  # read when it fits the rig: never an output either
    return found


#: --out names that are G-code: the format follows them when --format is not given.
GCODE_SUFFIXES = (".gcode", ".g", ".nc", ".gco", ".ngc", ".tap", ".gc", ".cnc")


def _profile_name(out) -> None:
    """A profile is never written under a motion file's name: a .gcode or .steps.csv that
    is a profile would be taken for what can drive the rig."""
    from pathlib import Path

    name = Path(out).name.lower()
    suffix = next((s for s in (".steps.csv", *GCODE_SUFFIXES) if name.endswith(s)), None)
    if suffix is not None:
        raise UsageError(f"argument --out: {out}: a {suffix} file is a motion file, not a profile: "
                         "name the profile .csv")


def _motion_format(out, fmt: str | None) -> str:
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


#: The kinds of file (psr.files.KIND_NAMES) each command's outputs may replace unasked.
OUTPUT_KINDS = {("profile", "out"): ("profile",), ("export", "out"): ("steps", "gcode"), "plot": ("figure",)}


def _target_kinds(args, name: str) -> tuple:
    return OUTPUT_KINDS.get((args.command, name)) or OUTPUT_KINDS.get(name)


def _cmd_export(args) -> int:
    from . import export, motion
    from .files import check_target

    args.format = _motion_format(args.out, args.format)
    check_target(args.out, _inputs(args))  # before any work: a bad target fails at once
    profile = motion.read_profile(args.profile)
    _long_profile(args.profile, profile)
    solver = _solver(args)
    tick = solver.rig.tick_hz
    try:
        traj, report = export.export(solver, profile, args.out, args.format, source=args.profile,
                                     inputs=_inputs(args))
    except export.UnsafeProfile as err:
        # the whole report on stdout; the handler's one line on stderr
        if args.json:
            _print_json({"profile": args.profile, "out": None, "written": False, "format": args.format,
                         **err.report.as_json(tick, _lead_in(solver, profile))})
        else:
            print(err.report.text())
        raise
    if args.json:
        _print_json({"profile": args.profile, "out": args.out, "written": True, "format": args.format,
                     "ticks": len(traj.t_s), "lead_out_ticks": traj.lead_out,
                     **report.as_json(tick, traj.lead_in)})
        return 0
    print(report.text())
    print(f"{args.out}: {len(traj.t_s)} ticks ({traj.lead_in} lead-in, {traj.lead_out} lead-out) at "
          f"{tick:g} Hz, {args.format}")
    return 0


def _lead_in(solver, profile) -> int | None:
    """The lead-in ticks of the profile's trajectory (file time to profile time), or None."""
    from . import export

    try:
        return export.trajectory(solver, profile).lead_in
    except ValueError:  # a sample out of reach: the report's times are the profile's own
        return None


def _file_rig(args):
    """The rig a motion file is checked against: the config's (the file must have been
    made for it). There is always one: a header can claim any rig."""
    from pathlib import Path

    if args.config is None and not Path("config.yaml").exists():
        # a file checked against its own header alone proves nothing about the rig
        raise UsageError("no config.yaml here: a motion file is checked against your rig; name its config "
                         "with --config")
    if args.config is None:
        args.config = "config.yaml"
    return _load_rig(args)


def _cmd_check(args) -> int:
    from . import motionfile

    if motionfile.kind_of(args.profile):
        v = motionfile.verify(args.profile, _file_rig(args))
        if args.json:
            _print_json({"file": args.profile, "kind": v.file.kind, "warnings": list(v.file.warnings),
                         **v.report.as_json(v.rig.tick_hz, int(v.file.header["lead_in_ticks"]))})
        else:
            for note in v.file.warnings:
                print(f"warning: {note}")
            print(v.report.text())
        return 0 if v.ok else _unsafe("check", args.profile, v.report)
    from . import export, motion

    profile = motion.read_profile(args.profile)
    _long_profile(args.profile, profile)
    if args.config is None:
        args.config = "config.yaml"
    solver = _solver(args)
    traj, report = export.plan(solver, profile)
    if args.json:
        _print_json({"file": args.profile, "kind": "profile", "warnings": [],
                     **report.as_json(solver.rig.tick_hz, traj.lead_in if traj is not None else None)})
    else:
        print(report.text())
    return 0 if report.ok else _unsafe("check", args.profile, report)


def _long_profile(path, profile) -> None:
    """The plan's run bound (docs/motion.md, "Bounds") naming the file, before the lookup
    table is loaded."""
    from .profile import PLAN_S_PER_SAMPLE, check_run

    check_run(len(profile), PLAN_S_PER_SAMPLE, profile.tick_hz, "plan and check", f"{path}: the profile is",
              "split it into shorter profiles")


def _unsafe(command, path, report) -> int:
    print(f"psr {command}: {path}: unsafe: {report.first_failure()}", file=sys.stderr)
    return 1


def _cmd_replay(args) -> int:
    from . import motion, motionfile

    profile = motion.read_profile(args.profile) if args.profile else None
    # the tolerances default to the config's limits (the export's profile error check)
    out = motionfile.replay(args.file, _file_rig(args), profile, tolerance_deg=args.tolerance_deg,
                            tolerance_heave_m=args.tolerance_heave_m, profile_name=str(args.profile))
    v = out["verification"]
    if not args.json:
        for note in v.file.warnings:
            print(f"warning: {note}")
        print(v.report.text())
    if args.plot:
        from .plotting import plot_replay

        plot_replay(profile, out, args.plot, tolerance_deg=out["tolerance_deg"])
    failure = (v.report.first_failure() or ("left the physical branch" if not out["branch_ok"] else "")
               or out["first_error"])
    if args.json:
        replayed = {k: out.get(k) for k in ("branch_ok", "max_error_deg", "rms_error_deg", "max_heave_error_m",
                                            "first_error")}
        _print_json({"file": args.file, "kind": v.file.kind, "profile": args.profile,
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


def _cmd_forces(args) -> int:
    from dataclasses import replace

    from . import export, motion
    from .inverse import InverseSolver

    profile = motion.read_profile(args.profile)
    _long_profile(args.profile, profile)  # the forces come from the plan: its run bound
    solver = _solver(args)
    if args.payload_kg is not None:
        rig = replace(solver.rig, masses=replace(solver.rig.masses, payload_kg=args.payload_kg))
        solver = InverseSolver(rig, solver.table)
    f = export.forces(solver, profile)
    if args.plot:
        from .plotting import plot_forces

        plot_forces(f, solver.rig.motor, args.plot)
    if args.json:
        _print_json({"t_s": f.t_s, "force_N": f.force_n, "torque_Nm": f.torque_nm, "peak_force_N": f.peak_force_n,
                     "peak_torque_Nm": f.peak_torque_nm, "min_torque_margin": f.min_margin,
                     "peak_power_W": f.peak_power_w, "ok": bool(f.ok), "time_base": f.time_base})
    else:
        m = solver.rig.masses
        print(f"{args.profile}: {len(f.t_s)} samples; payload {m.payload_kg:g} kg, counterweights "
              f"{m.counterweight_kg:g} kg; motor safety factor {solver.rig.motor.safety_factor:g}")
        print(f.summary())
        print(("motors hold it: " if f.ok else "MOTORS TOO WEAK: ")
              + f"least margin {float(np.min(f.min_margin)):.2f} (available / required torque)")
    if not f.ok:  # as psr check: a script must not take too weak motors for a pass
        k = int(np.argmin(np.min(f.margin, axis=1)))
        i = int(np.argmin(f.margin[k]))
        print(f"psr forces: {args.profile}: motors too weak: least margin {float(f.margin[k, i]):.2f} at "
              f"t = {f.t_s[k]:.1f} s {f.time_base}, slider {i + 1}", file=sys.stderr)
        return 1
    return 0


def _cmd_compare_imu(args) -> int:
    from . import imu, motion

    profile = motion.read_profile(args.profile)
    t, roll, pitch = imu.read_imu(args.imu)
    out = imu.compare(profile, t, roll, pitch, max_lag_s=args.max_lag, profile_name=args.profile, imu_name=args.imu)
    if args.plot:
        from .plotting import plot_imu_comparison

        plot_imu_comparison(out, args.plot)
    if args.json:
        print(json.dumps(_json({k: v for k, v in out.items() if not isinstance(v, np.ndarray)})))
        return 0
    print(f"start-time offset {out['start_offset_s']:.2f} s (correlation {out['correlation']:.3f}); initial "
          f"orientation offset roll {out['orientation_offset_deg']['roll']:.2f}, pitch "
          f"{out['orientation_offset_deg']['pitch']:.2f} deg")
    for axis in ("roll", "pitch"):
        print(f"{axis:5s} mean |error| {out['mean_abs_error_deg'][axis]:.2f} deg, SD {out['std_error_deg'][axis]:.2f} deg")
    return 0


PLOT_FORMATS = ("png", "pdf", "svg", "jpg", "jpeg")


def console() -> None:
    """The ``psr`` command (``python -m psr`` is the same): :func:`psr._entry.console`
    (scripts installed before the entry point moved there still call this)."""
    from ._entry import console

    console()


SIZE = "definitions/sizing_requirement/properties/"
#: psr size's options and the requirement key each sets.
SIZE_OPTIONS = {"payload_kg": "--payload-kg", "payload_footprint_m": "--footprint",
                "payload_com_height_m": "--com-height", "max_rail_m": "--max-rail-m", "max_rail_r": "--max-rail-r",
                "motors": "--motors", "pulleys_m": "--pulleys", "counterweight_kg": "--counterweight-kg",
                "speed_mps": "--speed-mps", "acceleration_mps2": "--acceleration-mps2"}
SIZE_SEA_OPTIONS = {"sea_state": "sea_state", "spectrum": "spectrum", "hs": "significant_height_m",
                    "tp": "peak_period_s", "wind": "wind_speed_mps", "duration": "duration_s", "seed": "seed",
                    "n": "n", "domain": "domain_m"}


def _size_spec(args, cfg: dict) -> tuple[str, dict]:
    """The requirement of ``psr size``: the config's ``sizing.NAME`` (``--requirement``),
    with any option given on top, or the options alone."""
    from .config import PROFILE_NAME, SAFE_NAME

    spec, name = {}, args.name
    if args.requirement is not None:
        known = cfg.get("sizing", {})
        if args.requirement not in known:
            raise UsageError(f"argument --requirement: no sizing.{args.requirement} in {args.config} (known: "
                             f"{', '.join(known) or 'none'})")
        spec, name = dict(known[args.requirement]), args.name or args.requirement
    name = name or "requirement"
    if not PROFILE_NAME.fullmatch(name):
        raise UsageError(f"argument --name: {name!r} is not a safe file name ({SAFE_NAME})")
    sea = {key: getattr(args, opt) for opt, key in SIZE_SEA_OPTIONS.items() if getattr(args, opt) is not None}
    if sea:
        spec["sea"] = {**spec.get("sea", {}), **sea}
    if "sea" in spec and "sea_state" not in spec["sea"] and "significant_height_m" not in spec["sea"]:
        raise UsageError("argument --sea-state: give the sea state (or --hs and --tp) of the sea to replicate")
    if args.profile:
        spec["profiles"] = list(args.profile)
    for key, opt in SIZE_OPTIONS.items():
        value = getattr(args, opt.lstrip("-").replace("-", "_"))
        if value is not None:
            spec[key] = list(value) if isinstance(value, (list, tuple)) else value
    if args.balance_counterweights:
        spec["balance_counterweights"] = True
    if "payload_kg" not in spec:
        raise UsageError("argument --payload-kg: required (or --requirement NAME of the config's sizing: section)")
    if "sea" not in spec and "profiles" not in spec:
        raise UsageError("argument --sea-state: give the sea to replicate (--sea-state N, or --hs and --tp) "
                         "or --profile FILE")
    if "sea" in spec:
        opts = {"duration_s": "--duration", "significant_height_m": "--hs", "peak_period_s": "--tp",
                "wind_speed_mps": "--wind", "domain_m": "--domain", "n": "--n", "sea_state": "--sea-state"}
        from . import config, motion

        try:
            motion.check_boat(spec["sea"], cfg["rig"]["tick_hz"], "sea")
        except config.Invalid as bad:
            key = bad.key.split(".")[-1]
            raise UsageError(f"argument {opts.get(key, key)}: {bad.problem}") from None
    return name, spec


def _cmd_size(args) -> int:
    from pathlib import Path

    from . import config, sizing

    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise sizing.SizingError(f"--out {args.out}: exists and is not a directory")
    if not args.force:  # before any work: an earlier sizing's config.yaml is not replaced unasked
        sizing.refuse_existing(out, "--out")
    cfg = config.load(args.config, check_sources=False)
    name, spec = _size_spec(args, cfg)
    req = sizing.requirement_from_spec(spec, cfg["rig"]["tick_hz"], name=name,
                                       where=f"sizing.{args.requirement}" if args.requirement else "psr size",
                                       options={"motors": "argument --motors", "profiles": "argument --profile",
                                               "sea": "the sea of --sea-state"} if not args.requirement else None)
    result = sizing.size(cfg, req, top6=args.top6, source=args.config)
    if not result.ok:
        print(sizing.report_markdown(result, figure=None))
        raise sizing.SizingError(result.failure_line())
    inputs = tuple(p for p in (args.config, args.top6, args.motors, *(args.profile or ())) if p)
    paths = sizing.write_outputs(result, out, inputs=inputs, force=args.force)
    if args.json:
        print(json.dumps(_json(result.as_json())))
        return 0
    print(sizing.summary(result))
    print("wrote " + ", ".join(str(p) for p in paths.values()))
    return 0


class _Formatter(argparse.RawDescriptionHelpFormatter):
    """Help as written: the epilog's examples keep their lines."""

    def __init__(self, prog, **kwargs):
        kwargs.setdefault("max_help_position", 32)
        super().__init__(prog, **kwargs)


def _add(sub, name: str, summary: str, *examples: str, **kwargs) -> argparse.ArgumentParser:
    """A subcommand with its one-line description (``summary``) and its examples."""
    epilog = "example:\n" + "\n".join(f"  {e}" for e in examples)
    return sub.add_parser(name, help=summary, description=summary[0].upper() + summary[1:] + ".", epilog=epilog,
                          formatter_class=_Formatter, **kwargs)


#: The one example of the top-level help (the subcommands have theirs).
_EXAMPLES = """examples:
  psr forward --l 1 --d 1 --heights 2.5 2 2.5
  psr profile boat --sea-state 4 --spectrum phillips --fit scale --out boat.csv
  psr export boat.csv --out boat.steps.csv
  psr replay boat.steps.csv --profile boat.csv

'psr COMMAND --help' for a command's options; 'python -m psr ...' is the same program."""


def build_parser() -> argparse.ArgumentParser:
    from . import __version__

    parser = _Parser(prog="psr", description="psr (or python -m psr): the things a person does by hand with a "
                     "3-PSR rig: poses, workspaces, motion profiles, motion files, sizing.",
                     epilog=_EXAMPLES, formatter_class=_Formatter)
    parser.add_argument("--version", action="version", version=f"psr {__version__}")
    parser.add_argument("--debug", action="store_true", help="on an error, print the traceback too")
    parser.add_argument("--quiet", action="store_true",
                        help="no progress bar (one is drawn only when stderr is a terminal)")
    sub = parser.add_subparsers(dest="command", required=True, title="commands",
                                help="'psr COMMAND --help' for its options")
    p = _add(sub, "forward", "solve one pose from slider heights", "psr forward --l 1 --d 1 --heights 2.5 2 2.5",
             "psr forward --l 1 --d 1 --heights 2.5 2 2.5 --json")
    _design_arguments(p)
    p.add_argument("--heights", type=_option(HEIGHT_R), nargs=3, required=True, metavar=("H1", "H2", "H3"),
                   help="slider heights, in the unit of r")
    p.add_argument("--eq16", type=_option(EQ16), default=0.45, help="Eq. 16 threshold (default 0.45)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(run=_cmd_forward)

    p = _add(sub, "workspace", "the roll-pitch workspace of one design: area, pieces, ranges, coupling",
             "psr workspace --l 0.975 --d 1.15 --gamma 30 --plot workspace.png",
             "psr workspace --l 1 --d 1 --eq16 none --n 400 --json")
    _design_arguments(p, gamma_help="given: the ball-joint limit is in force at this angle")
    p.add_argument("--eq16", type=_threshold, default=0.45, help="Eq. 16 threshold, or 'none' (default 0.45)")
    p.add_argument("--eq15", action="store_true", help="also require Eq. 15")
    p.add_argument("--no-eq14", action="store_true", help="do not require Eq. 14")
    p.add_argument("--n", type=_grid_heights, default=200, help="heights per slider (default 200)")
    p.add_argument("--polygon", type=_vertices,
                   help="scoring polygon 'roll,pitch roll,pitch ...' (degrees); its area is reported too "
                        "(default: none)")
    p.add_argument("--plot", help="write the workspace with its slider curves to this PNG")
    p.add_argument("--force", action="store_true", help=FORCE_HELP)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(run=_cmd_workspace)

    p = _add(sub, "inverse", "slider heights for a desired roll, pitch and heave of the configured rig",
             "psr inverse --roll 10 --pitch 5 --heave 0.03", "psr inverse --roll 10 --pitch 5 --method interp --json")
    p.add_argument("--roll", type=_option(ANGLE_DEG), required=True, help="roll, degrees in [-90, 90]")
    p.add_argument("--pitch", type=_option(ANGLE_DEG), required=True, help="pitch, degrees in [-90, 90]")
    p.add_argument("--heave", type=_option(HEAVE_M), default=0.0,
                   help="metres above the mid-travel home pose (default 0)")
    p.add_argument("--method", choices=("exact", "interp"), default="exact",
                   help="exact (IPOPT, default) or interp (the paper's Eq. 17 on the lookup table)")
    _rig_arguments(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(run=_cmd_inverse)

    p = _add(sub, "profile", "make a motion profile (a CSV of time, roll, pitch, heave) for the configured rig",
             "psr profile validation --out validation.csv",
             "psr profile boat --sea-state 4 --spectrum phillips --fit scale --out boat.csv",
             "psr profile import docs/examples/log.csv --resample --out imported.csv")
    gen = p.add_subparsers(dest="generator", required=True, title="generators",
                           help="'psr profile GENERATOR --help' for its options")
    common = argparse.ArgumentParser(add_help=False, allow_abbrev=False)
    common.add_argument("--out", required=True, help="the profile CSV to write (nothing is written on an error)")
    common.add_argument("--force", action="store_true", help=FORCE_HELP)
    common.add_argument("--tick-hz", type=_option("properties/rig/properties/tick_hz"), default=None,
                        help="sample rate, Hz in (0, 1000] (default: the rig's tick rate)")
    common.add_argument("--fit", choices=("refuse", "scale"), default="refuse",
                        help="a profile the rig cannot follow: refuse (default) or scale it down uniformly to fit")
    _rig_arguments(common)
    v = _add(gen, "validation", "the workspace-validation path (paper Fig. 4)",
             "psr profile validation --speed-deg-s 5 --out validation.csv", parents=[common])
    v.add_argument("--speed-deg-s", type=_option("definitions/validation_profile/properties/speed_deg_s"),
                   default=5.0, help="speed along the path, deg/s (default 5)")
    b = _add(gen, "boat", "boat motion on a simulated sea (paper Fig. 8)",
             "psr profile boat --sea-state 4 --spectrum phillips --duration 120 --fit scale --out boat.csv",
             "psr profile boat --hs 1.5 --tp 6 --long-crested --fit scale --out boat.csv", parents=[common])
    from .motion import BOAT_DEFAULTS as D, BOAT_DURATION_S  # the boat's defaults live in BoatSpec

    b.add_argument("--sea-state", type=_option(BOAT + "sea_state", integer=True), default=D["sea_state"],
                   help=f"Douglas / WMO code 0..9 (default {D['sea_state']:g})")
    b.add_argument("--spectrum", choices=("jonswap", "pierson-moskowitz", "phillips"), default=D["spectrum"],
                   help=f"ocean wave spectrum (default {D['spectrum']}; the paper used phillips)")
    b.add_argument("--duration", type=_option(BOAT + "duration_s"), default=BOAT_DURATION_S,
                   help=f"seconds (default {BOAT_DURATION_S:g})")
    b.add_argument("--seed", type=_option(BOAT + "seed", integer=True), default=D["seed"],
                   help=f"seed of the random wave phases: the same seed, the same sea (default {D['seed']:g})")
    b.add_argument("--hs", type=_option(BOAT + "significant_height_m"),
                   help="significant wave height, m (default: from the sea state)")
    b.add_argument("--tp", type=_option(BOAT + "peak_period_s"), help="peak period, s (default: from the sea state)")
    b.add_argument("--wind", type=_option(BOAT + "wind_speed_mps"),
                   help="wind speed, m/s, for the Phillips spectrum (default: from the sea state)")
    b.add_argument("--direction", type=_option(BOAT + "direction_deg"), default=D["direction_deg"],
                   help=f"wave direction, deg from +x (default {D['direction_deg']:g})")
    b.add_argument("--spread", type=_option(BOAT + "spread"), default=D["spread"],
                   help=f"s of the cos^2s directional spreading (default {D['spread']:g})")
    b.add_argument("--long-crested", action="store_true", help="all waves along --direction (no --spread)")
    b.add_argument("--domain", type=_option(BOAT + "domain_m"), default=D["domain_m"],
                   help=GRID_HELP["domain_m"][:-1] + "; the profile's header names the grid used)")
    b.add_argument("--n", type=_option(BOAT + "n", integer=True), default=D["n"], help=GRID_HELP["n"])
    b.add_argument("--length", type=_option(BOAT + "length_m"), default=D["length_m"],
                   help=f"hull length, m (default {D['length_m']:g})")
    b.add_argument("--beam", type=_option(BOAT + "beam_m"), default=D["beam_m"],
                   help=f"hull beam, m (default {D['beam_m']:g})")
    b.add_argument("--heading", type=_option(BOAT + "heading_deg"), default=D["heading_deg"],
                   help=f"heading, deg from +x (default {D['heading_deg']:g})")
    b.add_argument("--speed", type=_option(BOAT + "speed_mps"), default=D["speed_mps"],
                   help=f"boat speed, m/s (default {D['speed_mps']:g})")
    i = _add(gen, "import", "import a CSV of time, roll, pitch, heave",
             "psr profile import docs/examples/log.csv --out imported.csv",
             "psr profile import docs/examples/log.csv --resample --fit scale --out imported.csv", parents=[common])
    i.add_argument("source", help="CSV with named columns and units (t_s, roll_deg, pitch_deg, heave_m, ...)")
    i.add_argument("--resample", action="store_true",
                   help="resample to the tick rate (default: the source's times must be on the tick grid)")
    p.set_defaults(run=_cmd_profile)

    p = _add(sub, "export", "check a profile and write the rig's motion file (nothing when unsafe)",
             "psr export boat.csv --out boat.steps.csv", "psr export boat.csv --format gcode --out boat.gcode")
    p.add_argument("profile", help="profile CSV (docs/motion.md)")
    p.add_argument("--out", required=True, help="motion file to write (nothing is written when unsafe)")
    p.add_argument("--format", choices=("steps", "gcode"), default=None,
                   help="steps: motor steps per tick; gcode: G-code (default: by --out's extension, gcode for "
                        f"{', '.join(GCODE_SUFFIXES)}, else steps; one that contradicts it is refused)")
    p.add_argument("--force", action="store_true", help=FORCE_HELP)
    p.add_argument("--json", action="store_true", help="print the safety report as one JSON object (docs/export.md)")
    _rig_arguments(p)
    p.set_defaults(run=_cmd_export)
    p = _add(sub, "check", "the safety report of a profile, or of a written motion file (exit 1 when unsafe)",
             "psr check boat.csv", "psr check boat.steps.csv --config config.yaml")
    p.add_argument("profile", help="a profile CSV, or a steps or G-code file psr wrote (checked from its bytes "
                                     "against the config's rig)")
    p.add_argument("--json", action="store_true", help="print the safety report as one JSON object (docs/export.md)")
    _rig_arguments(p)
    p.set_defaults(run=_cmd_check, config=None)
    p = _add(sub, "replay", "verify a steps or G-code file, re-run every check, solve its poses forward",
             "psr replay boat.steps.csv --profile boat.csv", "psr replay boat.gcode --profile boat.csv --plot replay.png")
    p.add_argument("file", help="a steps or G-code file psr wrote")
    p.add_argument("--profile",
                   help="the profile to compare with (never read from the file itself; default: no comparison)")
    p.add_argument("--tolerance-deg", type=_option(TOLERANCE_DEG), default=None,
                   help="largest roll-pitch error against --profile, degrees (default: the config's "
                        "rig.limits.pose_tolerance_deg, 0.05)")
    p.add_argument("--tolerance-heave-m", type=_option(TOLERANCE_HEAVE_M), default=None,
                   help="largest heave error against --profile, METRES (default: the config's "
                        "rig.limits.heave_tolerance_m, 0.001)")
    p.add_argument("--plot", help="write commanded against replayed to this PNG (or .pdf, .svg, .jpg)")
    p.add_argument("--force", action="store_true", help=FORCE_HELP)
    p.add_argument("--json", action="store_true",
                   help="print the safety report and the replay's errors as one JSON object (docs/export.md)")
    _rig_arguments(p)
    p.set_defaults(run=_cmd_replay, config=None)
    p = _add(sub, "forces", "belt forces and motor torques of a profile on the configured rig",
             "psr forces boat.csv", "psr forces boat.csv --payload-kg 20 --plot forces.png")
    p.add_argument("profile", help="profile CSV (docs/motion.md)")
    p.add_argument("--payload-kg", type=_option(PAYLOAD_KG), default=None,
                   help="payload mass instead of the config's, kg (default: the config's)")
    p.add_argument("--plot", help="write force and torque over time against the motor's curve to this PNG")
    p.add_argument("--force", action="store_true", help=FORCE_HELP)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    _rig_arguments(p)
    p.set_defaults(run=_cmd_forces)
    p = _add(sub, "compare-imu", "align an IMU log with the commanded profile and measure the error",
             "psr compare-imu --profile validation.csv --imu docs/examples/imu_log.csv",
             "psr compare-imu --profile validation.csv --imu docs/examples/imu_log.csv --max-lag 5 --plot imu.png")
    p.add_argument("--profile", required=True, help="the commanded profile")
    p.add_argument("--imu", required=True, help="IMU log CSV: time, roll, pitch with units in the column names")
    p.add_argument("--max-lag", type=_option(LAG_S), default=20.0,
                   help="largest start-time offset searched, s in [0, 3600] (default 20)")
    p.add_argument("--plot", help="write commanded against measured to this PNG")
    p.add_argument("--force", action="store_true", help=FORCE_HELP)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(run=_cmd_compare_imu)
    p = _add(sub, "size", "size a rig for a sea and a payload: a config.yaml you can build, and a report",
             "psr size --sea-state 4 --payload-kg 15 --motors docs/motors.example.yaml --out reports/sizing/ss4_15kg",
             "psr size --sea-state 5 --payload-kg 40 --footprint 0.4 0.4 --speed-mps 2 --balance-counterweights "
             "--motors docs/motors.example.yaml --out reports/sizing/ss5_40kg_fast",
             "psr size --config docs/examples/sizing.yaml --requirement ss5_40kg --out reports/sizing/ss5_40kg")
    p.add_argument("--sea-state", type=_option(BOAT + "sea_state", integer=True), default=None,
                   help="Douglas / WMO code 0..9 of the sea to replicate")
    p.add_argument("--spectrum", choices=("jonswap", "pierson-moskowitz", "phillips"), default=None,
                   help="ocean wave spectrum (default jonswap)")
    p.add_argument("--hs", type=_option(BOAT + "significant_height_m"),
                   help="significant wave height, m (default: from the sea state)")
    p.add_argument("--tp", type=_option(BOAT + "peak_period_s"), help="peak period, s (default: from the sea state)")
    p.add_argument("--wind", type=_option(BOAT + "wind_speed_mps"),
                   help="wind speed, m/s, for the Phillips spectrum (default: from the sea state)")
    p.add_argument("--duration", type=_option(BOAT + "duration_s"), default=None,
                   help="seconds of the sea to replicate (default 120)")
    p.add_argument("--seed", type=_option(BOAT + "seed", integer=True), default=None, help="random phases (default 1)")
    p.add_argument("--n", type=_option(BOAT + "n", integer=True), default=None, help=GRID_HELP["n"])
    p.add_argument("--domain", type=_option(BOAT + "domain_m"), default=None, help=GRID_HELP["domain_m"])
    p.add_argument("--profile", action="append", help="a profile CSV the rig must run too (repeat for more)")
    p.add_argument("--requirement", help="NAME: the requirement of the config's sizing.NAME (options add to it)")
    p.add_argument("--payload-kg", type=_option(SIZE + "payload_kg"), help="payload mass, kg")
    p.add_argument("--footprint", type=_option(SIZE + "payload_footprint_m/items"), nargs=2,
                   metavar=("LENGTH", "WIDTH"), help="payload base, m, centred on the platform (default 0.2 0.2)")
    p.add_argument("--com-height", type=_option(SIZE + "payload_com_height_m"),
                   help="payload centre of mass above the platform, m (default 0.10)")
    p.add_argument("--max-rail-m", type=_option(SIZE + "max_rail_m"), help="ceiling on the rail travel, m")
    p.add_argument("--max-rail-r", type=_option(SIZE + "max_rail_r"),
                   help="ceiling on the rail travel in units of r (a frame proportion; the prototype's is 7.5)")
    p.add_argument("--motors", help="motor catalogue YAML (docs/motors.example.yaml; default: the config's motor)")
    p.add_argument("--pulleys", type=_option(SIZE + "pulleys_m/items"), nargs="+", metavar="M",
                   help="belt travel per motor turn to choose from, m (default 0.1 0.12 0.15 0.2 0.25 0.3)")
    p.add_argument("--counterweight-kg", type=_option(SIZE + "counterweight_kg"),
                   help="each slider's counterweight, kg (default: the config's)")
    p.add_argument("--balance-counterweights", action="store_true",
                   help="counterweights that balance the weight at home instead")
    p.add_argument("--speed-mps", type=_option(SIZE + "speed_mps"), help="slider speed limit (default: the config's)")
    p.add_argument("--acceleration-mps2", type=_option(SIZE + "acceleration_mps2"),
                   help="slider acceleration limit (default: the config's)")
    p.add_argument("--name", help="the requirement's name, in the written config's profiles (default requirement)")
    p.add_argument("--out", required=True, help="directory for config.yaml, sizing.md, sizing.png, sizing.json "
                                                "(an existing one is refused: see --force)")
    p.add_argument("--force", action="store_true",
                   help="replace the files of an earlier sizing in --out (default: refuse, exit 1, write nothing)")
    p.add_argument("--config", default="config.yaml", help="the base config: margins, limits, masses (default config.yaml)")
    p.add_argument("--top6", default="reports/top6.csv", help="the study's ranking (default reports/top6.csv)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(run=_cmd_size)
    # --debug after the command too (python -m psr forward ... --debug)
    for name, cmd in [*sub.choices.items(), *gen.choices.items()]:
        if name != "profile":
            cmd.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                             help="on an error, print the traceback too")
            cmd.add_argument("--quiet", action="store_true", default=argparse.SUPPRESS,
                             help="no progress bar (one is drawn only when stderr is a terminal)")
    return parser


def _one_line(text: str) -> str:
    return "; ".join(part.strip() for part in str(text).splitlines() if part.strip()) or "(no message)"


def _describe(err: BaseException) -> str:
    """The one line for a psr error, an OSError or a ValueError from a library."""
    if isinstance(err, OSError) and err.strerror:
        name = err.filename if err.filename is not None else ""
        return f"{name}: {err.strerror}" if name != "" else err.strerror
    return _one_line(err)


def _command(argv) -> str:
    """The command named on a command line (for messages before parsing succeeds)."""
    names = ("forward", "workspace", "inverse", "profile", "export", "check", "replay", "forces", "compare-imu",
             "size")
    for word in argv:
        if word in names:
            return word
    return ""


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """A warning (the compiled cache's, a library's) as one line of psr's, not Python's
    two with a file name and a source line."""
    text = _one_line(message)
    print(f"psr: warning: {text[5:] if text.startswith('psr: ') else text}", file=sys.stderr)


def _interrupted(start: int) -> str:
    from . import files

    done = files.written[start:]
    return "interrupted: " + ("nothing written" if not done else "after writing " + ", ".join(map(str, done)))


def main(argv: list[str] | None = None) -> int:
    """Run one command; returns the exit status. Errors are one line on stderr (see the
    module docstring); ``--debug`` adds the traceback."""
    import warnings

    from . import files
    from .motionfile import MotionFileWarning

    argv = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in argv
    command = _command(argv)
    start = len(files.written)
    files.new_command()
    previous = files.catch_signals()

    printed = len(_printed_json)

    def fail(status: int, message: str, err: BaseException | None = None) -> int:
        if debug and err is not None:
            import traceback

            traceback.print_exception(err, file=sys.stderr)
        line = _one_line(message)
        if command in JSON_COMMANDS and "--json" in argv and len(_printed_json) == printed and status != 141:
            try:  # a script parsing stdout gets the refusal too (stderr's line, without the command)
                print(json.dumps({"ok": False, "error": line}))
            except OSError:
                pass
        print(f"psr{' ' + command if command else ''}: {line}", file=sys.stderr)
        return status

    try:
        if not [a for a in argv if a not in ("--debug", "--quiet")]:
            # bare psr: the commands, on stderr, and the usage error's status
            print(build_parser().format_help(), file=sys.stderr, end="")
            return 2
        args = build_parser().parse_args(argv)
        command = args.command
        from . import progress

        progress.set_quiet(getattr(args, "quiet", False))
        for name in ("out", "plot"):  # before any work: no output may replace an input
            if getattr(args, name, None) == "":  # '--plot ""' wrote nothing and exited 0
                raise UsageError(f"argument --{name}: an empty file name")
            if name == "out" and command == "size":
                continue  # a folder of outputs: psr size vets each file it writes there
            if getattr(args, name, None):
                # the one vetting of every output: an existing file psr did not write is not replaced unasked
                files.check_target(getattr(args, name), _inputs(args), kinds=_target_kinds(args, name),
                                   force=getattr(args, "force", False))
        if getattr(args, "plot", None):
            suffix = Path(args.plot).suffix.lower().lstrip(".")
            if suffix not in PLOT_FORMATS:
                raise UsageError(f"argument --plot: {args.plot!r}: a figure is one of "
                                 f"{', '.join('.' + f for f in PLOT_FORMATS)}")
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            # the commands print these themselves; and numpy's floating-point warnings are
            # noise on stderr: every input is range-checked, every result checked for NaN
            warnings.simplefilter("ignore", MotionFileWarning)
            warnings.showwarning = _show_warning
            return args.run(args)
    except SystemExit as err:  # --help
        return err.code if isinstance(err.code, int) else 0
    except UsageError as err:
        return fail(2, str(err), err)
    except files.Interrupted as err:
        return fail(err.exit_status, _interrupted(start), err)
    except KeyboardInterrupt as err:
        return fail(130, _interrupted(start), err)
    except BrokenPipeError:  # the reader went away (| head): nothing to say
        return 141
    except MemoryError as err:
        return fail(1, "out of memory: the input asks for more than this machine has"
                       + (f" ({_one_line(err)})" if str(err) else ""), err)
    except RecursionError as err:
        return fail(1, f"internal error: RecursionError: {err}; run with --debug for the traceback", err)
    except (ValueError, OSError) as err:  # every psr error is a ValueError (test_inputs checks)
        if files.interrupted():  # a library turned the interrupt into an error of its own
            return fail(128 + files.interrupted(), _interrupted(start), err)
        return fail(1, _describe(err), err)
    except Exception as err:  # noqa: BLE001
        if files.interrupted():
            return fail(128 + files.interrupted(), _interrupted(start), err)
        return fail(1, f"internal error: {type(err).__name__}: {_one_line(err)}; "
                       "run with --debug for the traceback", err)
    finally:
        files.restore_signals(previous)
