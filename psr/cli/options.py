"""The command line's option types and option groups, each defined once.

A number on the command line is a plain decimal meeting a rule: the config's own rule
where the option sets a config key (a pointer into psr/config.schema.yaml, so the range
is stated once, in the schema), else one of the rules below. The option groups (the
design, the rig and its lookup table, the sea and the hull) are declared here once and
added by each command that takes them.
"""

from __future__ import annotations

import argparse
import math
import re
from dataclasses import dataclass

from .. import validation
from ..design import MAX_LENGTH_R

#: Numbers on the command line: plain decimals (``1_0``, ``0x10`` are refused).
NUMBER = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?\Z")
INTEGER = re.compile(r"[+-]?[0-9]+\Z")
_NEGATIVE = re.compile(r"-(?:(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?|inf|infinity|nan)\Z", re.I)
_WORDS = {"nan": math.nan, "+nan": math.nan, "-nan": math.nan, "inf": math.inf, "+inf": math.inf,
          "-inf": -math.inf, "infinity": math.inf, "+infinity": math.inf, "-infinity": -math.inf}


class UsageError(Exception):
    """A command line psr cannot run: exit status 2."""


class Parser(argparse.ArgumentParser):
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


class Formatter(argparse.RawDescriptionHelpFormatter):
    """Help as written: the epilog's examples keep their lines."""

    def __init__(self, prog, **kwargs):
        kwargs.setdefault("max_help_position", 32)
        super().__init__(prog, **kwargs)


def add_command(sub, name: str, summary: str, *examples: str, **kwargs) -> argparse.ArgumentParser:
    """A subcommand with its one-line description (``summary``) and its examples."""
    epilog = "example:\n" + "\n".join(f"  {e}" for e in examples)
    return sub.add_parser(name, help=summary, description=summary[0].upper() + summary[1:] + ".", epilog=epilog,
                          formatter_class=Formatter, **kwargs)


# -- numbers --------------------------------------------------------------------------

def option(rule, integer: bool = False):
    """An argparse type: a plain decimal number meeting ``rule`` (a schema pointer into
    psr/config.schema.yaml, or a rule mapping), with the rule in its message."""

    def parse(text: str):
        node = dict(validation.node(rule)) if isinstance(rule, str) else dict(rule)
        if isinstance(node.get("type"), list):  # null is for the config (a default); not an option value
            node["type"] = [t for t in node["type"] if t != "null"]
        t = text.strip()
        if (INTEGER if integer else NUMBER).match(t):
            value = int(t) if integer else float(t)
            if integer and not validation.finite(value):  # no float holds it: beyond every range
                raise argparse.ArgumentTypeError(f"must be {validation.describe(node)}, got {validation.show(value)}")
        elif not integer and t.lower() in _WORDS:
            value = _WORDS[t.lower()]
        else:
            raise argparse.ArgumentTypeError(f"must be {validation.describe(node)}, got {text!r}")
        problem = validation.check_value(rule, value) if isinstance(rule, str) else check_rule(rule, value)
        if problem:
            raise argparse.ArgumentTypeError(f"must be {validation.describe(node)}, got {validation.got(value)}")
        return value

    parse.__name__ = "integer" if integer else "number"
    return parse


def check_rule(rule: dict, value) -> str | None:
    """The problem of ``value`` under the bounds of ``rule`` (None: it meets them)."""
    ok = math.isfinite(value)
    if ok and "minimum" in rule:
        ok = value >= rule["minimum"]
    if ok and "exclusiveMinimum" in rule:
        ok = value > rule["exclusiveMinimum"]
    if ok and "maximum" in rule:
        ok = value <= rule["maximum"]
    if ok and "exclusiveMaximum" in rule:
        ok = value < rule["exclusiveMaximum"]
    return None if ok else f"must be {validation.describe(rule)}, got {validation.got(value)}"


def interval(rule) -> str:
    """The bounds of ``rule`` (a rule mapping or a schema pointer) as an interval: ``(0, 1000]``."""
    rule = validation.node(rule) if isinstance(rule, str) else rule
    lo = rule.get("minimum", rule.get("exclusiveMinimum"))
    hi = rule.get("maximum", rule.get("exclusiveMaximum"))
    return (f"{'(' if 'exclusiveMinimum' in rule else '['}{validation.show(lo)}, "
            f"{validation.show(hi)}{')' if 'exclusiveMaximum' in rule else ']'}")


def rule(kind: str = "number", **bounds) -> dict:
    """A rule mapping of the schema's form, for an option that sets no config key."""
    return {"type": kind, **bounds}


LENGTH_R = rule(exclusiveMinimum=0, maximum=MAX_LENGTH_R)
HEIGHT_R = rule(minimum=-MAX_LENGTH_R, maximum=MAX_LENGTH_R)
ANGLE_DEG = rule(minimum=-90, maximum=90)
GAMMA_DEG = rule(minimum=0, maximum=90)
LIMIT_DEG = rule(exclusiveMinimum=0, exclusiveMaximum=90)
EQ16 = rule(minimum=-1, maximum=1)
HEAVE_M = rule(minimum=-100, maximum=100)
LAG_S = rule(minimum=0, maximum=3600)
TOLERANCE_DEG = rule(exclusiveMinimum=0, maximum=1)  # as the config's (schema): wider, any sea replays "safe"
TOLERANCE_HEAVE_M = rule(exclusiveMinimum=0, maximum=0.05)
#: The schema's rules the options share with the config.
TICK_HZ = "properties/rig/properties/tick_hz"
LIMITS = "properties/rig/properties/limits/properties/"
BOAT = "definitions/boat_profile/properties/"
SIZE = "definitions/sizing_requirement/properties/"
PAYLOAD_KG = SIZE + "payload_kg"  # the schema's rule (at most 10 t)
FORCE_HELP = ("replace an existing file psr did not write (default: only a file psr wrote of that kind is "
              "replaced; any other is refused, exit 1, nothing written)")


def threshold(text: str) -> float | None:
    """The Eq. 16 threshold, or ``none`` (the constraint left out)."""
    return None if text.strip().lower() == "none" else option(EQ16)(text)


def vertices(text: str) -> list[tuple[float, float]]:
    """A polygon ``'roll,pitch roll,pitch ...'`` in degrees."""
    try:
        pairs = [pair.split(",") for pair in text.split()]
        if any(len(p) != 2 or not all(NUMBER.match(v.strip()) for v in p) for p in pairs):
            raise ValueError
        found = [tuple(float(v) for v in p) for p in pairs]
        if not all(abs(v) <= 180 for p in found for v in p):
            raise ValueError
        return found
    except ValueError:
        raise argparse.ArgumentTypeError(f"polygon must be 'roll,pitch roll,pitch ...' of numbers in [-180, 180] "
                                         f"degrees, got {text!r}") from None


def grid_heights(text: str) -> int:
    """The heights per slider of a workspace grid (at most the config's bound)."""
    from ..config import max_grid_heights

    return option(rule("integer", minimum=10, maximum=max_grid_heights()), integer=True)(text)


threshold.__name__ = "threshold"
grid_heights.__name__ = "integer"


# -- option groups --------------------------------------------------------------------

def design_arguments(parser: argparse.ArgumentParser, gamma_help: str | None = None) -> None:
    """The design's options (in units of r and degrees; the defaults are :class:`psr.design.Design`'s)."""
    from ..design import Design

    parser.add_argument("--l", type=option(LENGTH_R), required=True, help="arm length, in the unit of r")
    parser.add_argument("--d", type=option(LENGTH_R), required=True, help="platform edge, in the unit of r")
    parser.add_argument("--r", type=option(LENGTH_R), default=Design.r, help=f"rail radius (default {Design.r:g})")
    parser.add_argument("--gamma", type=option(GAMMA_DEG), default=None,
                        help=f"ball-joint mounting angle, degrees ({gamma_help or f'default {Design.gamma_deg:g}'})")
    parser.add_argument("--ball-joint-limit", type=option(LIMIT_DEG), default=Design.ball_joint_limit_deg,
                        help=f"ball-joint limit, degrees (default {Design.ball_joint_limit_deg:g})")


def rig_arguments(parser: argparse.ArgumentParser) -> None:
    """The configured rig's options: its config, its lookup table, the study's tables."""
    parser.add_argument("--config", default="config.yaml",
                        help="config with the rig: section (default config.yaml)")
    parser.add_argument("--table", default=None,
                        help="lookup table file, built there if missing or made for another design (default: the "
                             "workflow's results/lookup_table.npz when made for this rig, which is never written, "
                             "else this design's table in $PSR_CACHE_DIR/lookup, default ~/.cache/psr/lookup)")
    parser.add_argument("--top6", default="reports/top6.csv",
                        help="the study's tables, for rig.design: table_iii (default reports/top6.csv)")


SPECTRA = ("jonswap", "pierson-moskowitz", "phillips")


@dataclass(frozen=True)
class SeaOption:
    """One option of the sea or the hull: its flag, the boat parameter it sets (and the
    schema rule of that parameter), its help in ``psr profile boat`` and, where it
    differs, in ``psr size`` (``{default}`` is the boat's default)."""

    flag: str
    key: str
    help: str
    sizing_help: str | None = None
    integer: bool = False

    @property
    def dest(self) -> str:
        return self.flag[2:].replace("-", "_")


#: The boat generator's options: the duration, then :class:`psr.motion.BoatSpec`'s
#: parameters in its order.
SEA_OPTIONS = (
    SeaOption("--duration", "duration_s", "seconds (default {default:g})",
              "seconds of the sea to replicate (default {default:g})"),
    SeaOption("--sea-state", "sea_state", "Douglas / WMO code 0..9 (default {default:g})",
              "Douglas / WMO code 0..9 of the sea to replicate", integer=True),
    SeaOption("--spectrum", "spectrum", "ocean wave spectrum (default {default}; the paper used phillips)",
              "ocean wave spectrum (default {default})"),
    SeaOption("--seed", "seed", "seed of the random wave phases: the same seed, the same sea (default {default:g})",
              "random phases (default {default:g})", integer=True),
    SeaOption("--hs", "significant_height_m", "significant wave height, m (default: from the sea state)"),
    SeaOption("--tp", "peak_period_s", "peak period, s (default: from the sea state)"),
    SeaOption("--wind", "wind_speed_mps", "wind speed, m/s, for the Phillips spectrum (default: from the sea state)"),
    SeaOption("--direction", "direction_deg", "wave direction, deg from +x (default {default:g})"),
    SeaOption("--spread", "spread", "s of the cos^2s directional spreading (default {default:g})"),
    # left out, the grid is chosen for the sea (waves.choose_grid)
    SeaOption("--domain", "domain_m", "simulated sea, m square (default: 400 m, or larger when the sea's peak "
              "wavelength needs it; the profile's header names the grid used)",
              "simulated sea, m square (default: 400 m, or larger when the sea's peak wavelength needs it)"),
    SeaOption("--n", "n", "modes per side (default: 128, or more when --domain is given and the sea needs them)",
              integer=True),
    SeaOption("--length", "length_m", "hull length, m (default {default:g})"),
    SeaOption("--beam", "beam_m", "hull beam, m (default {default:g})"),
    SeaOption("--heading", "heading_deg", "heading, deg from +x (default {default:g})"),
    SeaOption("--speed", "speed_mps", "boat speed, m/s (default {default:g})"),
)
SEA = {o.flag: o for o in SEA_OPTIONS}


def boat_defaults() -> dict:
    """The boat's defaults (they live in :class:`psr.motion.BoatSpec`), the duration's too."""
    from ..motion import BOAT_DEFAULTS, BOAT_DURATION_S

    return {"duration_s": BOAT_DURATION_S, **BOAT_DEFAULTS}


def sea_arguments(parser: argparse.ArgumentParser, flags, sizing: bool = False) -> None:
    """The sea options ``flags``, in that order: with the boat's defaults, or (``sizing``)
    with none, the requirement's own defaults applying."""
    defaults = boat_defaults()
    for flag in flags:
        o = SEA[flag]
        text = (o.sizing_help or o.help) if sizing else o.help
        default = None if sizing else defaults[o.key]
        kind = {"choices": SPECTRA} if o.key == "spectrum" else {"type": option(BOAT + o.key, integer=o.integer)}
        parser.add_argument(flag, default=default, help=text.format(default=defaults[o.key]), **kind)
