"""``psr size``: size a rig for a sea and a payload (psr.sizing), from the options or
from a requirement of the config's ``sizing:`` section."""

from __future__ import annotations

import json
import sys

from ..quoting import json_safe
from ..validation import PROFILE_NAME, SAFE_NAME
from .motion import check_sea
from .options import SEA, SIZE, UsageError, add_command, option, sea_arguments

#: psr size's sea options, in its help's order.
SIZE_SEA = ("--sea-state", "--spectrum", "--hs", "--tp", "--wind", "--duration", "--seed", "--n", "--domain")
#: psr size's options and the requirement key each sets.
SIZE_OPTIONS = {"payload_kg": "--payload-kg", "payload_footprint_m": "--footprint",
                "payload_com_height_m": "--com-height", "max_rail_m": "--max-rail-m", "max_rail_r": "--max-rail-r",
                "motors": "--motors", "pulleys_m": "--pulleys", "counterweight_kg": "--counterweight-kg",
                "speed_mps": "--speed-mps", "acceleration_mps2": "--acceleration-mps2", "seeds": "--seeds",
                "holdout_seeds": "--holdout-seeds"}


def add_parsers(sub) -> None:
    """The subcommand size."""
    p = add_command(sub, "size", "size a rig for a sea and a payload: a config.yaml you can build, and a report",
                    "psr size --sea-state 4 --payload-kg 15 --speed-mps 2 --motors docs/motors.example.yaml "
                    "--out reports/sizing/ss4_15kg",
                    "psr size --sea-state 5 --payload-kg 10 --speed-mps 3 --motors docs/motors.example.yaml "
                    "--out reports/sizing/ss5_10kg_fast",
                    "psr size --config docs/examples/sizing.yaml --requirement ss5_40kg --out reports/sizing/ss5_40kg")
    p.epilog += ("\n\nA sea is sized to --seeds N realisations of it (--seed and the next seeds; default 40) and\n"
                 "checked against --holdout-seeds M more (default 10). The rig runs every one of the N, so an\n"
                 "unseen realisation exceeds any one of rail travel, speed, acceleration and torque with\n"
                 "probability 1/(N + 1) (2.4 % at 40); sizing.md gives the margin kept on each held-out one\n"
                 "(docs/sizing.md, \"A sea state, not one sample of it\").")
    sea_arguments(p, SIZE_SEA, sizing=True)
    p.add_argument("--profile", action="append", help="a profile CSV the rig must run too (repeat for more)")
    p.add_argument("--requirement", help="NAME: the requirement of the config's sizing.NAME (options add to it)")
    p.add_argument("--payload-kg", type=option(SIZE + "payload_kg"), help="payload mass, kg")
    p.add_argument("--footprint", type=option(SIZE + "payload_footprint_m/items"), nargs=2,
                   metavar=("LENGTH", "WIDTH"), help="payload base, m, centred on the platform (default 0.2 0.2)")
    p.add_argument("--com-height", type=option(SIZE + "payload_com_height_m"),
                   help="payload centre of mass above the platform, m (default 0.10)")
    p.add_argument("--max-rail-m", type=option(SIZE + "max_rail_m"), help="ceiling on the rail travel, m")
    p.add_argument("--max-rail-r", type=option(SIZE + "max_rail_r"),
                   help="ceiling on the rail travel in units of r (a frame proportion; the prototype's is 7.5)")
    p.add_argument("--motors", help="motor catalogue YAML (docs/motors.example.yaml; default: the config's motor)")
    p.add_argument("--pulleys", type=option(SIZE + "pulleys_m/items"), nargs="+", metavar="M",
                   help="belt travel per motor turn to choose from, m (default 0.1 0.12 0.15 0.2 0.25 0.3)")
    p.add_argument("--counterweight-kg", type=option(SIZE + "counterweight_kg"),
                   help="each slider's counterweight, kg (default: the config's)")
    p.add_argument("--balance-counterweights", action="store_true",
                   help="counterweights that balance the weight at home instead")
    p.add_argument("--speed-mps", type=option(SIZE + "speed_mps"), help="slider speed limit (default: the config's)")
    p.add_argument("--acceleration-mps2", type=option(SIZE + "acceleration_mps2"),
                   help="slider acceleration limit (default: the config's)")
    p.add_argument("--seeds", type=option(SIZE + "seeds", integer=True), metavar="N",
                   help="realisations of the sea to size to, at --seed and the next seeds: the rig runs every one, "
                        "so an unseen realisation exceeds each of rail travel, speed, acceleration and torque with "
                        "probability 1/(N + 1) (default 40: 2.4 %%; 1: the one record of --seed)")
    p.add_argument("--holdout-seeds", type=option(SIZE + "holdout_seeds", integer=True), metavar="M",
                   help="further realisations (the seeds after the sizing's) the sized rig is checked against and "
                        "sizing.md reports the margin on (default 10; 0: none)")
    p.add_argument("--name", help="the requirement's name, in the written config's profiles (default requirement)")
    p.add_argument("--out", required=True, help="directory for config.yaml, sizing.md, sizing.png, sizing.json "
                                                "(an existing one is refused: see --force)")
    p.add_argument("--force", action="store_true",
                   help="replace the files of an earlier sizing in --out (default: refuse, exit 1, write nothing)")
    p.add_argument("--config", default="config.yaml",
                   help="the base config: margins, limits, masses (default config.yaml)")
    p.add_argument("--top6", default="reports/top6.csv", help="the study's ranking (default reports/top6.csv)")
    p.add_argument("--robust", default="reports/robust.csv",
                   help="the workflow's robust designs: where this file exists, the design ratios are Table III's "
                        "robust optimum's, and sizing.md states its worst case over the build tolerance "
                        "(default reports/robust.csv; see docs/study.md)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(run=run_size)


def _named(args, cfg: dict) -> tuple[str, dict]:
    """The requirement's name and the config's ``sizing.NAME`` it starts from (empty: none)."""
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
    return name, spec


def size_spec(args, cfg: dict) -> tuple[str, dict]:
    """The requirement of ``psr size`` (its name and its ``sizing:`` entry): the config's
    ``sizing.NAME`` (``--requirement``), with any option given on top, or the options alone."""
    name, spec = _named(args, cfg)
    sea = {SEA[f].key: getattr(args, SEA[f].dest) for f in SIZE_SEA if getattr(args, SEA[f].dest) is not None}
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
    if "sea" not in spec:
        for key in ("seeds", "holdout_seeds"):
            if key in spec:
                raise UsageError(f"argument {SIZE_OPTIONS[key]}: only a sea has realisations: give --sea-state")
    if "sea" in spec:
        check_sea(spec["sea"], cfg["rig"]["tick_hz"], "sea", SIZE_SEA)
    return name, spec


#: CPU per realisation of a 120 s sea, made and planned (the help's first example: 40 + 10
#: realisations, 73 s of CPU on this project's machine), for the estimate a long sizing
#: prints first.
REALISATION_CPU_S_PER_120_S = 1.5


def _announce_realisations(n: int, m: int, duration: float) -> None:
    """One line on stderr before a sizing estimated at more than a minute of CPU (``n``
    realisations sized to, ``m`` held out, ``duration`` s each): psr size draws no
    progress bar, and its default is 50 realisations of the sea."""
    cost_s = (n + m) * duration / 120.0 * REALISATION_CPU_S_PER_120_S
    if cost_s > 60.0:
        print(f"psr size: {n + m} realisations of the sea ({n} sized to, {m} held out, {duration:g} s each) to make "
              f"and plan: about {cost_s / 60:.0f} min of CPU (Ctrl-C stops it, nothing written)", file=sys.stderr,
              flush=True)


def run_size(args) -> int:
    """``psr size``: the sized rig's config.yaml, its report and figure in ``--out``."""
    from pathlib import Path

    from .. import config, sizing

    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise sizing.SizingError(f"--out {args.out}: exists and is not a directory")
    if not args.force:  # before any work: an earlier sizing's config.yaml is not replaced unasked
        sizing.refuse_existing(out, "--out")
    cfg = config.load(args.config, check_sources=False)
    name, spec = size_spec(args, cfg)
    sizing.candidate_designs(cfg, args.top6, args.robust)  # a bad ranking is refused before the sea is made
    req = sizing.requirement_from_spec(spec, cfg["rig"]["tick_hz"], name=name,
                                       where=f"sizing.{args.requirement}" if args.requirement else "psr size",
                                       options={"motors": "argument --motors", "profiles": "argument --profile",
                                                "sea": "the sea of --sea-state",
                                                "seeds": "arguments --seed, --seeds, --holdout-seeds"}
                                       if not args.requirement else None, announce=_announce_realisations)
    result = sizing.size(cfg, req, top6=args.top6, source=args.config, robust=args.robust)
    if not result.ok:
        print(sizing.report_markdown(result, figure=None))
        raise sizing.SizingError(result.failure_line())
    inputs = tuple(p for p in (args.config, args.top6, args.robust, args.motors, *(args.profile or ())) if p)
    paths = sizing.write_outputs(result, out, inputs=inputs, force=args.force)
    if args.json:
        print(json.dumps(json_safe(result.as_json())))
        return 0
    print(sizing.summary(result))
    print("wrote " + ", ".join(str(p) for p in paths.values()))
    return 0
