"""The configuration: one loader, used by the Snakefile, every workflow script and every CLI command.

:func:`read_yaml` reads a YAML file with a strict loader (duplicate keys refused; YAML
1.2 plain scalars only, so ``1_0``, ``0x10``, ``1:30`` or ``010`` are text, not
numbers); :func:`validate` checks a mapping against ``psr/config.schema.yaml`` (linked
from ``workflow/schemas/``), where every key has its type, range, default and
description and where a "number" is always finite, then runs the checks JSON Schema
cannot express (:func:`_cross_checks`). :func:`load` does both for a file;
:func:`load_merged` merges several files as Snakemake does (the Snakefile's
:func:`snakemake_config`). Every error is one :class:`ConfigError` whose message names
the file and the key path: ``config.yaml: rig.limits.speed_mps: must be a finite number
> 0, got nan``.
"""

from __future__ import annotations

import copy
import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from .validation import (NAME_MAX_CHARS, PROFILE_NAME, SAFE_NAME, SCHEMA_PATH, ConfigError, Invalid, check_value,  # noqa: F401
                         describe, finite, got, key_path, node, schema, schema_error, show, validator)
from .workspace import Constraints, SliderGrid, WorkspaceError, scoring_polygon


#: A range (start, stop, step) gives at most this many values (one sweep job per arm length).
MAX_RANGE_VALUES = 1000
#: What a single grid, table or profile may need in memory.
MEMORY_BUDGET_BYTES = 8 * 2**30
#: Measured peak memory per point of a workspace sweep and of a lookup-table build, with margin.
SWEEP_BYTES_PER_POINT = 1000
TABLE_BYTES_PER_POINT = 500
#: The slowest slider speed a motion file must be able to express, one step per tick at least.
LOWEST_USEFUL_SPEED_MPS = 0.01
#: A profile (generated, imported or resampled) has at most this many samples.
MAX_PROFILE_SAMPLES = 1_000_000
#: A config file larger than this is refused unread.
MAX_CONFIG_BYTES = 1 << 20



# -- reading YAML ---------------------------------------------------------------------

class _Resolver(yaml.resolver.BaseResolver):
    """YAML 1.2 core-schema plain scalars, decimal only."""


_Resolver.add_implicit_resolver("tag:yaml.org,2002:bool", re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"),
                                list("tTfF"))
_Resolver.add_implicit_resolver("tag:yaml.org,2002:int", re.compile(r"^[-+]?(?:0|[1-9][0-9]*)$"),
                                list("-+0123456789"))
_Resolver.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^(?:[-+]?(?:\.[0-9]+|(?:0|[1-9][0-9]*)(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?"
               r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$"),
    list("-+0123456789."))
_Resolver.add_implicit_resolver("tag:yaml.org,2002:null", re.compile(r"^(?:~|null|Null|NULL|)$"),
                                ["~", "n", "N", ""])


class _Constructor(yaml.constructor.SafeConstructor):
    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    raise yaml.constructor.ConstructorError(
                        None, None, "merge keys (<<) are not supported: write the keys out", key_node.start_mark)
                key = self.construct_object(key_node, deep=True)
                try:
                    first = seen.get(key)
                except TypeError:
                    raise yaml.constructor.ConstructorError(None, None, f"unhashable key {key!r}",
                                                            key_node.start_mark) from None
                if first is not None:
                    raise yaml.constructor.ConstructorError(
                        None, None, f"key {key!r} given twice (first on line {first.line + 1})", key_node.start_mark)
                seen[key] = key_node.start_mark
        return super().construct_mapping(node, deep=deep)


class StrictLoader(yaml.reader.Reader, yaml.scanner.Scanner, yaml.parser.Parser, yaml.composer.Composer,
                   _Constructor, _Resolver):
    """A safe YAML loader that refuses duplicate keys and reads numbers as YAML 1.2 does."""

    def __init__(self, stream):
        yaml.reader.Reader.__init__(self, stream)
        yaml.scanner.Scanner.__init__(self)
        yaml.parser.Parser.__init__(self)
        yaml.composer.Composer.__init__(self)
        _Constructor.__init__(self)
        _Resolver.__init__(self)


def parse_yaml(text: str, source: str = "config"):
    """The YAML document in ``text``; a syntax error names the line and column."""
    try:
        for token in yaml.scan(text):
            if isinstance(token, yaml.TagToken):  # !!int 012 would be octal: no tags, the plain value only
                line, column = token.start_mark.line + 1, token.start_mark.column + 1
                raise ConfigError(f"{source}: line {line}, column {column}: a YAML tag ({token.value[1]}) is not "
                                  "allowed in a config: write the plain value", source=source, problem="YAML tag")
        return yaml.load(text, Loader=StrictLoader)  # noqa: S506 (StrictLoader is safe)
    except RecursionError:
        raise ConfigError(f"{source}: nested too deeply to be a config", source=source, problem="too deep") from None
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f" line {mark.line + 1}, column {mark.column + 1}:" if mark else ""
        problem = getattr(err, "problem", None) or str(err)
        context = getattr(err, "context", None)
        problem = " ".join(f"{problem}{f' ({context})' if context else ''}".split())
        raise ConfigError(f"{source}:{where} not valid YAML: {problem}", source=source, problem=problem) from None


def read_yaml(path):
    """The YAML document of the file at ``path`` (psr's strict loader); an unreadable
    file or a syntax error raises :class:`ConfigError` naming the file (and line)."""
    from .files import FileError, read_regular

    path = Path(path)
    try:
        text = read_regular(path, MAX_CONFIG_BYTES, "config").decode("utf-8")
    except UnicodeDecodeError:
        raise ConfigError(f"{path}: not a text file (UTF-8)", source=str(path)) from None
    except FileError as err:
        raise ConfigError(str(err), source=str(path)) from None
    return parse_yaml(text, str(path))


# -- cross-field checks ---------------------------------------------------------------

def _range_values(cfg: dict, key: str, positive: bool = False, lo: float | None = None,
                  hi: float | None = None) -> tuple[float, ...]:
    r = cfg
    for part in key.split("."):
        r = r[part]
    start, stop, step = float(r["start"]), float(r["stop"]), float(r["step"])
    if stop < start:
        raise Invalid(key, f"stop ({stop:g}) is below start ({start:g})")
    count = (stop - start) / step
    if not count + 1 <= MAX_RANGE_VALUES:
        raise Invalid(f"{key}.step", f"{step:g} gives {count + 1:,.0f} values from {start:g} to {stop:g}; "
                                  f"at most {MAX_RANGE_VALUES}")
    if abs(count - round(count)) > 1e-9 * max(1.0, count):
        raise Invalid(f"{key}.step", f"{step:g} does not divide the range {start:g}..{stop:g}")
    values = tuple(float(v) for v in np.round(start + step * np.arange(int(round(count)) + 1), 10))
    # each value names its files and jobs (format_value: 6 significant digits) and is read
    # back from that name: two values one name, or a name that is not its value, would
    # score designs other than those asked for
    names = [format_value(v) for v in values]
    for v, name in zip(values, names):
        if abs(float(name) - v) > 1e-9 * max(1.0, abs(v)):
            raise Invalid(key, f"{v!r} cannot be named in 6 significant digits ({name}): the study's files name "
                            "each value so; use fewer digits")
    if len(set(names)) < len(names):
        raise Invalid(f"{key}.step", f"{step:g} gives values that share a name in 6 significant digits")
    if positive and values[0] <= 0:
        raise Invalid(f"{key}.start", f"lengths must be positive, got {start:g}")
    if lo is not None and (values[0] < lo or values[-1] > hi):
        raise Invalid(key, f"values must lie in [{lo:g}, {hi:g}], got {start:g}..{stop:g}")
    return values


def _size(nbytes: float) -> str:
    if not math.isfinite(nbytes):
        return "more than any machine has"
    for unit, scale in (("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20)):
        if nbytes >= scale:
            return f"{nbytes / scale:.3g} {unit}"
    return f"{nbytes / 2**10:.3g} KiB"


def memory_problem(what: str, points: float, bytes_per_point: float, most: str) -> str | None:
    """Why ``what`` (``points`` of ``bytes_per_point``) does not fit the memory budget, or None."""
    need = points * bytes_per_point
    if need <= MEMORY_BUDGET_BYTES:
        return None
    return (f"{what} would need about {_size(need)} of memory ({points:.3g} points); the budget is "
            f"{_size(MEMORY_BUDGET_BYTES)}: {most}")


def max_grid_heights() -> int:
    """The largest slider grid (heights per slider) a workspace sweep may use."""
    return int(math.isqrt(MEMORY_BUDGET_BYTES // SWEEP_BYTES_PER_POINT))


def max_table_increments() -> int:
    return int(math.isqrt(MEMORY_BUDGET_BYTES // TABLE_BYTES_PER_POINT)) - 1


def _check_study(cfg: dict) -> None:
    g = cfg["slider_grid"]
    n = g["heights"]
    problem = memory_problem(f"{n} heights per slider", float(n) * float(n), SWEEP_BYTES_PER_POINT,
                             f"at most {max_grid_heights()} heights")
    if problem:
        raise Invalid("slider_grid.heights", problem)
    try:
        SliderGrid(h1=g["slider1_height"], lo=g["min_height"], hi=g["max_height"], n=n)
    except WorkspaceError as err:
        raise Invalid("slider_grid", str(err)) from None
    try:
        scoring_polygon(cfg["scoring_polygon"])
    except WorkspaceError as err:
        raise Invalid("scoring_polygon", str(err)) from None
    _range_values(cfg, "designs.arm_length", positive=True)
    _range_values(cfg, "designs.platform_edge", positive=True)
    _range_values(cfg, "ball_joint.mounting_angle_deg", lo=0.0, hi=90.0)


def steps_per_m(motors: dict) -> float:
    return motors["steps_per_rev"] * motors["microstepping"] / motors["travel_per_rev_m"]


_DYNAMICS_KEYS = {"motor.pullout_curve": "rig.motors.torque_curve", "motor.safety_factor": "rig.limits.torque_safety_factor",
                  "motor.": "rig.motors.", "masses.": "rig.masses."}


def _check_masses_and_motor(rig: dict) -> None:
    from .dynamics import DynamicsError, Masses
    from .rig import motor_of

    for what, make in (("rig.masses", lambda: Masses(**rig["masses"])), ("rig.motors", lambda: motor_of(rig))):
        try:
            make()
        except DynamicsError as err:
            name = err.key or ""
            key = next((name.replace(a, b, 1) for a, b in _DYNAMICS_KEYS.items() if name.startswith(a)), what)
            raise Invalid(key, err.problem) from None


# -- rig lengths in metres or in units of r -------------------------------------------

#: Rig lengths that may be given in metres (``<stem>_m``) or in units of r (``<stem>_r``),
#: exactly one of each pair: the section's key path and the stem, with the default in
#: metres (where the rig's lengths are in metres) and in units of r (else). Both defaults
#: give the prototype's rig at r = 0.40 m.
LENGTH_PAIRS = {
    ("rig", "rail_travel"): ([0.0, 3.0], [0.0, 7.5]),
    ("rig", "home_height"): (0.10, 0.25),
    ("rig", "limits", "rail_margin"): (0.05, 0.125),
}
#: The key path of each key of a length pair, to its partner's name (for merging files).
_PARTNERS = {(*pair[:-1], f"{pair[-1]}_{unit}"): f"{pair[-1]}_{other}"
             for pair in LENGTH_PAIRS for unit, other in (("m", "r"), ("r", "m"))}


def _section(cfg: dict, path: tuple) -> dict:
    out = cfg
    for part in path:
        out = out.setdefault(part, {})
    return out


def to_metres(value_r, r_m: float):
    """A length (or a list of them) in units of r as metres, to 12 significant digits (so
    that 7.5 r at r = 0.40 m is 3.0 m, not 3.0000000000000004)."""
    if isinstance(value_r, (list, tuple)):
        return [to_metres(v, r_m) for v in value_r]
    return float(f"{float(value_r) * float(r_m):.12g}")


def length_keys(rig: dict) -> dict[str, str]:
    """For a filled ``rig:`` section: each length stem (``rail_travel``, ``home_height``,
    ``rail_margin``) to the dotted key it is given by (``rig.rail_travel_r``, ...)."""
    out = {}
    for (*path, stem) in LENGTH_PAIRS:
        section = rig if path == ["rig"] else rig.get("limits", {})
        where = ".".join(path)
        unit = "r" if f"{stem}_r" in section else "m"
        out[stem] = f"{where}.{stem}_{unit}"
    return out


def rig_lengths(rig: dict) -> dict:
    """The rail travel, home height and rail margin of a filled ``rig:`` section in
    metres, whichever unit each was given in: ``rail_travel_m`` (lo, hi),
    ``home_height_m``, ``rail_margin_m``."""
    r = rig["rail_radius_m"]
    limits = rig.get("limits", {})

    def get(section, stem):
        if f"{stem}_r" in section:
            return to_metres(section[f"{stem}_r"], r)
        return section[f"{stem}_m"]

    lo, hi = get(rig, "rail_travel")
    return {"rail_travel_m": (float(lo), float(hi)), "home_height_m": float(get(rig, "home_height")),
            "rail_margin_m": float(get(limits, "rail_margin"))}


def limits_in_metres(rig: dict) -> dict:
    """The ``limits:`` of a filled ``rig:`` section as :class:`psr.rig.Limits` takes them
    (the rail margin in metres)."""
    limits = {k: v for k, v in rig["limits"].items() if k != "rail_margin_r"}
    limits["rail_margin_m"] = rig_lengths(rig)["rail_margin_m"]
    return limits


def _fill_lengths(cfg: dict) -> None:
    """Exactly one key of each length pair; fill in the ones left out (metres where any
    of the rig's lengths is in metres, else units of r)."""
    sections = {pair: _section(cfg, pair[:-1]) for pair in LENGTH_PAIRS}
    for pair, section in sections.items():
        stem, where = pair[-1], ".".join(pair[:-1])
        if f"{stem}_m" in section and f"{stem}_r" in section:
            raise Invalid(f"{where}.{stem}_r", f"give {where}.{stem}_m (metres) or {where}.{stem}_r (units of r), "
                                            "not both")
    metres = any(f"{pair[-1]}_m" in section for pair, section in sections.items())
    for pair, section in sections.items():
        stem = pair[-1]
        if f"{stem}_m" not in section and f"{stem}_r" not in section:
            default_m, default_r = LENGTH_PAIRS[pair]
            section[f"{stem}_{'m' if metres else 'r'}"] = copy.deepcopy(default_m if metres else default_r)


def _in_r(value_m: float, r_m: float) -> str:
    return f"{value_m / r_m:.4g} r"


def _check_rig(cfg: dict) -> None:
    from .design import Design, DesignError
    from .rig import LimitError, Limits

    rig = cfg["rig"]
    _fill_lengths(cfg)
    keys = length_keys(rig)
    lengths = rig_lengths(rig)
    r = rig["rail_radius_m"]
    try:
        limits = Limits(**limits_in_metres(rig))
    except LimitError as err:
        key = keys["rail_margin"][len("rig."):] if err.key == "limits.rail_margin_m" else err.key
        raise Invalid(f"rig.{key}", err.problem) from None
    _check_masses_and_motor(rig)
    lo, hi = lengths["rail_travel_m"]
    in_r = {k: v.endswith("_r") for k, v in keys.items()}
    if not lo < hi:
        given = rig.get("rail_travel_r", rig.get("rail_travel_m"))
        raise Invalid(keys["rail_travel"], f"the low end must be below the high end, got [{show(given[0])}, {show(given[1])}]")
    travel = f"{show(lo)}..{show(hi)} m" + (f" ({lo / r:.4g}..{_in_r(hi, r)})" if in_r["rail_travel"] else "")
    margin = limits.rail_margin_m
    margin_text = f"{margin:g} m" + (f" ({_in_r(margin, r)})" if in_r["rail_margin"] else "")
    if not hi - lo > 2 * margin:
        raise Invalid(keys["rail_margin"], f"{margin_text} from both ends leaves nothing of the rail travel {travel}")
    home = lengths["home_height_m"]
    if not lo + margin <= home <= hi - margin:
        home_text = f"{home:g} m" + (f" ({_in_r(home, r)})" if in_r["home_height"] else "")
        raise Invalid(keys["home_height"], f"{home_text} is outside the rail travel {travel} less its "
                                        f"margin {margin_text} ({lo + margin:g}..{hi - margin:g} m)")
    increments = rig["lookup_table"]["increments"]
    problem = memory_problem(f"a lookup table of {increments} increments per slider", float(increments + 1) * float(increments + 1),
                             TABLE_BYTES_PER_POINT, f"at most {max_table_increments()} increments")
    if problem:
        raise Invalid("rig.lookup_table.increments", problem)
    if rig["design"] == "built":
        try:
            design = Design(l=rig["arm_length_r"], d=rig["platform_edge_r"], gamma_deg=rig["mounting_angle_deg"],
                            ball_joint_limit_deg=rig["ball_joint_limit_deg"])
        except DesignError as err:
            raise Invalid("rig", str(err)) from None
        if not design.has_home_pose:
            gap = abs(1 - design.circumradius)
            raise Invalid("rig.arm_length_r", f"the design l={design.l:g}, d={design.d:g} has no home pose: the arm is "
                                           f"shorter than the gap {gap:g} r between rail and platform corner")
    motors, tick = rig["motors"], rig["tick_hz"]
    per_m = steps_per_m(motors)
    formula = (f"{motors['steps_per_rev']} steps/rev x {motors['microstepping']} microsteps / "
               f"{motors['travel_per_rev_m']:g} m/rev = {per_m:.4g} steps/m")
    slow = per_m * LOWEST_USEFUL_SPEED_MPS / tick
    if slow < 1:
        raise Invalid("rig.motors", f"{formula}: at {LOWEST_USEFUL_SPEED_MPS:g} m/s (the slowest useful slider speed) "
                                 f"a tick at {tick:g} Hz moves {slow:.3g} steps; a motion file needs at least 1 "
                                 f"(more steps per metre or a lower rig.tick_hz)")
    fast = per_m * limits.speed_mps / tick
    if fast > limits.steps_per_tick:
        raise Invalid("rig.limits.steps_per_tick", f"{limits.steps_per_tick} steps per tick are fewer than "
                                                f"rig.limits.speed_mps {limits.speed_mps:g} m/s needs at {tick:g} Hz "
                                                f"({formula}: {fast:.4g} steps per tick)")


def _check_profiles(cfg: dict) -> None:
    tick = cfg["rig"]["tick_hz"]
    folded = {}
    for name, spec in cfg["profiles"].items():
        where = f"profiles.{name}"
        if not isinstance(name, str) or not PROFILE_NAME.fullmatch(name):
            raise Invalid("profiles", f"name {name!r} is not a safe file name ({SAFE_NAME})",
                       ("profiles", str(name)))
        if name.lower() in folded:  # their files would collide where case does not count (macOS, Windows)
            raise Invalid("profiles", f"names {folded[name.lower()]!r} and {name!r} differ only in case",
                       ("profiles", name))
        folded[name.lower()] = name
        gen = spec["generator"]
        if gen == "boat":
            check_boat(spec, tick, where)
        if gen == "validation":
            pass  # speed_deg_s's range is the schema's; the path's length is known only with the workspace


def check_boat(spec: dict, tick_hz: float, where: str = "profile") -> None:
    """The cross-parameter checks of a boat profile (raises :class:`Invalid`; see :func:`boat_problem`)."""
    from .motion import BOAT_DEFAULTS, BOAT_DURATION_S
    from .profile import floor_or_inf
    from .waves import (BREAKING_STEEPNESS, SEA_STATES, WaveError, choose_grid, grid_problem, peak_wavelength_m,
                        sea_state)

    duration = spec.get("duration_s", BOAT_DURATION_S)
    samples = floor_or_inf(duration * tick_hz) + 1
    if samples > MAX_PROFILE_SAMPLES:
        raise Invalid(f"{where}.duration_s", f"{duration:g} s at {tick_hz:g} Hz is {samples:,} samples; at most "
                                          f"{MAX_PROFILE_SAMPLES:,} ({MAX_PROFILE_SAMPLES / tick_hz:g} s)")
    domain = spec.get("domain_m")  # None: chosen for the sea below, holding the hull where any grid can
    for key in ("length_m", "beam_m"):
        length = spec.get(key, BOAT_DEFAULTS[key])
        if domain is not None and length > domain:
            raise Invalid(f"{where}.{key}", f"the hull's {length:g} m is larger than the simulated "
                                         f"sea's domain_m {domain:g} m")
    code = spec.get("sea_state", BOAT_DEFAULTS["sea_state"])
    preset = sea_state(code) if code in SEA_STATES else {}
    spectrum = spec.get("spectrum", BOAT_DEFAULTS["spectrum"])
    need = ("significant_height_m", "wind_speed_mps") if spectrum == "phillips" else (
        "significant_height_m", "peak_period_s")
    for key in need:
        if spec.get(key, preset.get(key)) is None:
            raise Invalid(f"{where}.{key}", f"the {spectrum} spectrum needs {key} (or a sea_state)")
    if spectrum == "phillips" and not spec.get("wind_speed_mps", preset.get("wind_speed_mps")) > 0:
        raise Invalid(f"{where}.wind_speed_mps", "the Phillips spectrum needs a wind above 0 m/s (sea state 0 has none)")
    if "spread" in spec and spec["spread"] is None and spec.get("direction_deg", BOAT_DEFAULTS["direction_deg"]) % 90 != 0:
        raise Invalid(f"{where}.direction_deg", f"long-crested waves (spread: null) need a direction along a grid axis "
                                             f"(0, 90, 180 or 270 degrees), got {spec['direction_deg']:g}")
    # What the spectrum does not use would be recorded in the header as if it had shaped the sea
    unused = "peak_period_s" if spectrum == "phillips" else "wind_speed_mps"
    if spec.get(unused) is not None:
        uses = "its peak is the wind's (wind_speed_mps)" if spectrum == "phillips" else \
            "its peak is the peak period's (peak_period_s)"
        raise Invalid(f"{where}.{unused}", f"no effect on the {spectrum} spectrum: {uses}")
    hs, tp = (spec.get(key, preset.get(key)) for key in ("significant_height_m", "peak_period_s"))
    wind = spec.get("wind_speed_mps", preset.get("wind_speed_mps"))
    peak = wind if spectrum == "phillips" else tp
    if hs and peak:
        # Waves break steeper than H/L = 1/7 (Michell): a sea higher than that for its peak
        # wavelength does not exist, and the linear sea psr sums would be nonsense.
        wavelength = peak_wavelength_m(spectrum, peak_period_s=tp, wind_speed_mps=wind)
        if hs / wavelength > BREAKING_STEEPNESS:
            # the least Tp (or wind) whose wavelength holds hs: both grow as its square
            least = peak * math.sqrt(hs / wavelength / BREAKING_STEEPNESS)
            key, sea, fix = (("wind_speed_mps", f"on a {wind:g} m/s wind", f"a wind of at least {least:.3g} m/s")
                             if spectrum == "phillips" else
                             ("peak_period_s", f"at Tp {tp:g} s", f"a Tp of at least {least:.3g} s"))
            raise Invalid(f"{where}.{key}", f"Hs {hs:g} m {sea} is {hs / wavelength:.2g} of its {wavelength:.3g} m "
                                         f"peak wavelength: waves break beyond 1/7 ({fix})")
    # The grid must hold the spectrum (a domain longer than its long waves, modes finer
    # than its short ones): else the sea's significant height is not the one asked for.
    # One not given is chosen to hold it (as the profile will choose it); one given is kept.
    sea = {key: spec.get(key, preset.get(key)) for key in ("significant_height_m", "peak_period_s", "wind_speed_mps")}
    shape = {key: spec.get(key, BOAT_DEFAULTS[key]) for key in ("direction_deg", "spread")}
    hull_m = max(spec.get(key, BOAT_DEFAULTS[key]) for key in ("length_m", "beam_m"))
    try:
        domain, n = choose_grid(spectrum, **sea, **shape, domain_m=spec.get("domain_m"), n=spec.get("n"),
                                min_domain_m=hull_m)
        bad = grid_problem(spectrum, **sea, **shape, domain_m=domain, n=n, min_domain_m=hull_m)
    except WaveError as err:
        raise Invalid(where, str(err)) from None
    if hull_m > domain:  # the domain chosen (the default, where none holds the sea and the hull)
        key = max(("length_m", "beam_m"), key=lambda k: spec.get(k, BOAT_DEFAULTS[k]))
        raise Invalid(f"{where}.{key}", f"the hull's {hull_m:g} m is larger than the simulated sea's domain_m "
                                     f"{domain:g} m: give a domain_m that holds it")
    if bad:
        raise Invalid(f"{where}.{bad[0]}", bad[1])
    from .profile import PLAN_S_PER_SAMPLE, boat_s_per_sample, run_problem

    # fit: scale plans the profile 10 more times (export.fit_to_rig): counted here, before the sea is made
    plans, what = (11, "generate and fit to the rig (1 + 10 plans to scale it)") if spec.get("fit") == "scale" \
        else (1, "generate and fit to the rig")
    long_run = run_problem(samples, boat_s_per_sample(n) + plans * PLAN_S_PER_SAMPLE, tick_hz, what)
    if long_run:  # refused before a sea is made: it would run for minutes (its cost grows as n^2)
        raise Invalid(f"{where}.duration_s", f"{duration:g} s at {tick_hz:g} Hz on {n} x {n} wave modes is {long_run}")


def check_import_sources(cfg: dict, source=None) -> None:
    """Every import profile's source: readable, well formed, at the rig's tick rate
    unless it opts in to ``resample``. Raises :class:`ConfigError` naming the profile."""
    from .profile import ProfileError, import_profile

    for name, spec in cfg["profiles"].items():
        if spec["generator"] != "import":
            continue
        try:
            import_profile(spec["source"], cfg["rig"]["tick_hz"], resample=bool(spec.get("resample", False)))
        except (ProfileError, OSError) as err:
            key = f"profiles.{name}.source"
            raise _error(source, key, str(err)) from None


def check_sizing(cfg: dict) -> None:
    """Each sizing requirement: a sea or profiles to replicate, a sea the boat generator can make."""
    tick = cfg["rig"]["tick_hz"]
    for name, spec in cfg.get("sizing", {}).items():
        where = f"sizing.{name}"
        if "sea" not in spec and "profiles" not in spec:
            raise Invalid(where, "give the sea to replicate (sea: {sea_state: ...}) or profiles (a list of CSVs), or both")
        sea = spec.get("sea")
        if sea is not None:
            for key in ("generator", "fit"):
                if key in sea:
                    raise Invalid(f"{where}.sea.{key}", "a requirement is the sea itself: it is never scaled to fit, "
                                                     "and its generator is the boat's")
            check_boat(sea, tick, f"{where}.sea")


def _check_refine(cfg: dict) -> None:
    heights = cfg["refine"]["convergence_heights"]
    if any(b <= a for a, b in zip(heights, heights[1:])):
        raise Invalid("refine.convergence_heights", f"must increase strictly (coarse to fine), got {heights}")
    problem = memory_problem(f"{heights[-1]} heights per slider", float(heights[-1]) * float(heights[-1]), SWEEP_BYTES_PER_POINT,
                             f"at most {max_grid_heights()} heights")
    if problem:
        raise Invalid("refine.convergence_heights", problem)


def _cross_checks(cfg: dict) -> None:
    _check_study(cfg)
    _check_rig(cfg)
    _check_profiles(cfg)
    check_sizing(cfg)
    _check_refine(cfg)


# -- validation -----------------------------------------------------------------------

def _source_of(source, key: str) -> str:
    if callable(source):
        return source(key)
    return source or "config"


def _error(source, key: str, problem: str, lookup: str | None = None) -> ConfigError:
    src = _source_of(source, lookup or key)
    return ConfigError(f"{src}: {key}: {problem}", key=key, source=src, problem=problem)


def validate(config, source="config") -> dict:
    """``config`` checked against the schema and psr's cross-field rules, with the
    defaults filled in; returns the filled copy. ``source`` names the file in messages
    (or is a function of the key path giving the file that set it)."""
    if config is None:
        config = {}
    if not isinstance(config, dict):
        src = _source_of(source, "")
        raise ConfigError(f"{src}: the top level must be a mapping of keys, got {type(config).__name__}", source=src)
    filled = copy.deepcopy(config)
    errors = sorted(validator().iter_errors(filled), key=lambda e: (list(map(str, e.absolute_path)), e.validator))
    if errors:
        # the deepest error of the first key at fault: "rig.limits.speed_mps", not "rig"
        first = errors[0]
        same = [e for e in errors if list(e.absolute_path)[:len(first.absolute_path)] == list(first.absolute_path)]
        e = max(same, key=lambda e: len(e.absolute_path))
        key, problem, *lookup = schema_error(e)
        raise _error(source, key, problem, *lookup)
    try:
        _cross_checks(filled)
    except Invalid as bad:
        raise _error(source, bad.key, bad.problem, bad.lookup) from None
    return filled


def load(path, check_sources: bool = True) -> dict:
    """Read and validate the config file at ``path``: the filled mapping. With
    ``check_sources``, import profiles' source files are read and checked too."""
    cfg = validate(read_yaml(path), str(path))
    if check_sources:
        check_import_sources(cfg, str(path))
    return cfg


def _merge(into: dict, new: dict, source: str, origin: dict, prefix=(), own: set | None = None) -> dict:
    """Snakemake's ``update_config``: mappings merged key by key, anything else replaced;
    ``origin`` records which source set each key path.

    A length given in the other unit by an earlier source (``rail_travel_r`` where this
    one sets ``rail_travel_m``) is replaced. Both keys of a pair in one source are kept,
    so that validation refuses them ("not both") as :func:`load` does for a single file:
    one rule for the CLI and the workflow."""
    own = set() if own is None else own  # the key paths this source set
    for key, value in new.items():
        path = (*prefix, str(key))
        if isinstance(value, dict):
            sub = into.get(key)
            into[key] = _merge(sub if isinstance(sub, dict) else {}, value, source, origin, path, own)
            origin.setdefault(path, (source, len(origin)))
        else:
            into[key] = value
            own.add(path)
            for k in [k for k in origin if k[:len(path)] == path]:
                del origin[k]
            origin[path] = (source, len(origin) + 1)
            partner = _PARTNERS.get(path)
            if partner is not None and partner in into and (*prefix, partner) not in own:
                del into[partner]  # a length in the other unit, from an earlier source: replaced
                origin.pop((*prefix, partner), None)
    return into


def load_merged(files=(), overrides: dict | None = None, check_sources: bool = True) -> dict:
    """The config of several files merged in order (later keys win, mappings merged
    key by key, as Snakemake merges ``configfile`` and ``--configfile``), then the
    ``--config`` ``overrides``, validated; errors name the file that set the key."""
    merged, origin = {}, {}
    for path in files:
        doc = read_yaml(path)
        if doc is None:
            continue
        if not isinstance(doc, dict):
            raise ConfigError(f"{path}: the top level must be a mapping of keys, got {type(doc).__name__}",
                              source=str(path))
        _merge(merged, doc, str(path), origin)
    if overrides:
        _merge(merged, copy.deepcopy(dict(overrides)), "--config", origin)
    default = str(files[-1]) if files else "config"

    def source_of(key) -> str:
        """The file that last set ``key`` or anything under it (else its nearest parent)."""
        parts = tuple(key) if isinstance(key, tuple) else tuple(key.split(".")) if key else ()
        under = [v for k, v in origin.items() if k[:len(parts)] == parts and len(k) > len(parts)]
        if parts and under:
            return max(under, key=lambda v: v[1])[0]
        while parts:
            if parts in origin:
                return origin[parts][0]
            parts = parts[:-1]
        return default

    cfg = validate(merged, source_of)
    if check_sources:
        check_import_sources(cfg, source_of)
    return cfg


def snakemake_config(workflow, config: dict, default: str = "config.yaml") -> dict:
    """For the Snakefile: ``default`` (the workflow's config file, unless Snakemake was
    told to replace it) and every ``--configfile`` read by psr's loader, merged with the
    ``--config`` overrides and validated; ``config`` is replaced by the result in place.
    A bad config exits the Snakemake process with one line naming file and key."""
    import sys

    settings = getattr(workflow, "config_settings", None)
    extra = [Path(p) for p in getattr(settings, "configfiles", None) or ()]
    overrides = dict(getattr(settings, "config", None) or {})
    replace = bool(getattr(settings, "replace_workflow_config", False))
    files = ([] if replace or (extra and not Path(default).exists()) else [Path(default)]) + extra
    try:
        cfg = load_merged(files, overrides)
    except ConfigError as err:
        sys.exit(f"psr: {err}")
    config.clear()
    config.update(cfg)
    return config


# -- the study ------------------------------------------------------------------------

@dataclass(frozen=True)
class Study:
    """The parameter study of paper Section V, as configured."""

    grid: SliderGrid
    arm_lengths: tuple[float, ...]
    platform_edges: tuple[float, ...]
    constraints: Constraints
    ball_joint_limit_deg: float
    mounting_angles_deg: tuple[float, ...]
    polygon: tuple[tuple[float, float], ...]
    top: int
    payload_force_stride: int = 0  # 0: no force column (study_forces.payload_force_stride)
    area_rule: str = "boundary"  # config key area: "cells" (the paper's) or "boundary" (psr.workspace.AREA_RULES)


def study_from_dict(config: dict, source: str = "config") -> Study:
    """The :class:`Study` of a config mapping (as Snakemake's ``config``), validated."""
    cfg = validate(config, source)
    g = cfg["slider_grid"]
    polygon = scoring_polygon(cfg["scoring_polygon"])
    return Study(
        grid=SliderGrid(h1=g["slider1_height"], lo=g["min_height"], hi=g["max_height"], n=g["heights"]),
        arm_lengths=_range_values(cfg, "designs.arm_length", positive=True),
        platform_edges=_range_values(cfg, "designs.platform_edge", positive=True),
        constraints=Constraints(eq14=cfg["constraints"]["eq14"], eq16=cfg["constraints"]["eq16_threshold"]),
        ball_joint_limit_deg=float(cfg["ball_joint"]["limit_deg"]),
        mounting_angles_deg=_range_values(cfg, "ball_joint.mounting_angle_deg", lo=0.0, hi=90.0),
        polygon=tuple(tuple(map(float, v)) for v in np.asarray(polygon.exterior.coords)[:-1]),
        top=int(cfg["ranking"]["top"]),
        payload_force_stride=int(cfg["study_forces"]["payload_force_stride"]),
        area_rule=cfg["area"],
    )


def load_study(path) -> Study:
    """Read a config.yaml and return its :class:`Study`; errors name the file and key or line."""
    return study_from_dict(load(path, check_sources=False), str(path))


def format_value(value: float) -> str:
    """A design value as it appears in file names and tables: ``0.825``, ``1``."""
    if not math.isfinite(value):
        raise ValueError(f"not a finite value: {value}")
    return f"{value:.6g}"


# -- the study beyond its grid (psr/refine.py) ----------------------------------------

@dataclass(frozen=True)
class Refine:
    """The ``refine:`` section: the optimiser, the convergence study and the polygon ensemble."""

    starts: int = 5
    tolerance_steps: float = 0.02
    tolerance_deg2: float = 0.01
    max_evaluations: int = 200
    map_points: int = 21
    map_half_width_steps: float = 2.0
    convergence_heights: tuple[int, ...] = (100, 200, 400, 800)
    convergence_top: int = 10
    polygon_members: int = 8
    polygon_shift_deg: float = 2.0
    polygon_candidates: int = 40
    seed: int = 1


def refine_from_dict(config: dict, source: str = "config") -> Refine:
    """The :class:`Refine` settings of a config mapping, validated (errors name the key)."""
    r = validate(config, source)["refine"]
    return Refine(**{**r, "convergence_heights": tuple(int(n) for n in r["convergence_heights"])})
