"""The configuration: one loader, used by the Snakefile, every workflow script and every CLI command.

:func:`read_yaml` reads a YAML file with a strict loader (:mod:`psr.config.reading`:
duplicate keys refused; YAML 1.2 plain scalars only, so ``1_0``, ``0x10``, ``1:30`` or
``010`` are text, not numbers); :func:`validate` checks a mapping against
``psr/config.schema.yaml`` (linked from ``workflow/schemas/``), where every key has its
type, range, default and description and where a "number" is always finite, then runs
the checks JSON Schema cannot express (:func:`_cross_checks`). :func:`load` does both
for a file; :func:`load_merged` merges several files as Snakemake does (the Snakefile
hands it Snakemake's ``--configfile`` list and ``--config`` overrides). The model's
settings are built here from the validated mapping (:func:`study_from_dict`,
:func:`refine_from_dict`, :func:`rig_from_config`): this layer imports the model, the
model never imports it. Every error is one :class:`ConfigError` whose message names
the file and the key path: ``config.yaml: rig.limits.speed_mps: must be a finite number
> 0, got nan``. A workflow job's params are parts of the config the Snakefile validated:
its script passes ``validated=True``, and only the defaults are filled in
(:func:`with_defaults`, no jsonschema: a tenth of a second of each job's start).
"""

from __future__ import annotations

import copy
import math
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..validation import (NAME_MAX_CHARS, PROFILE_NAME, SAFE_NAME, SCHEMA_PATH, ConfigError, Invalid, check_value,  # noqa: F401
                         describe, finite, got, key_path, node, schema, schema_defaults, schema_error, show,
                         validator)
from ..workspace import Constraints, SliderGrid, WorkspaceError, scoring_polygon

from .reading import MAX_CONFIG_BYTES, StrictLoader, parse_yaml, read_yaml  # noqa: F401 (psr.config's reader)
from .top6 import table_iii

if TYPE_CHECKING:
    from ..refine import Refine
    from ..rig import Rig
    from ..robust import Tolerance
    from ..study import Study


#: A range (start, stop, step) gives at most this many values (one sweep job per arm length).
MAX_RANGE_VALUES = 1000
#: What a single grid, table or profile may need in memory.
MEMORY_BUDGET_BYTES = 8 * 2**30
#: Measured peak memory per point of a workspace sweep and of a lookup-table build, with margin.
SWEEP_BYTES_PER_POINT = 1000
TABLE_BYTES_PER_POINT = 500
#: The slowest slider speed a motion file must be able to express, one step per tick at least.
LOWEST_USEFUL_SPEED_MPS = 0.01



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
    from ..study import format_value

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


_DYNAMICS_KEYS = {"motor.pullout_curve": "rig.motors.torque_curve", "motor.safety_factor": "rig.limits.torque_safety_factor",
                  "motor.": "rig.motors.", "masses.": "rig.masses."}


def _check_masses_and_motor(rig: dict) -> None:
    from ..dynamics import DynamicsError, Masses
    from ..rig import motor_of

    for what, make in (("rig.masses", lambda: Masses(**rig["masses"])), ("rig.motors", lambda: motor_of(rig))):
        try:
            make()
        except DynamicsError as err:
            name = err.key or ""
            key = next((name.replace(a, b, 1) for a, b in _DYNAMICS_KEYS.items() if name.startswith(a)), what)
            raise Invalid(key, err.problem) from None


# -- rig lengths in metres or in units of r -------------------------------------------

@lru_cache(maxsize=None)
def _partners() -> dict:
    """The key path of each key of a length pair (:data:`psr.rig.LENGTH_PAIRS`), to its
    partner's name (for merging files)."""
    from ..rig import LENGTH_PAIRS

    return {(*pair[:-1], f"{pair[-1]}_{unit}"): f"{pair[-1]}_{other}"
            for pair in LENGTH_PAIRS for unit, other in (("m", "r"), ("r", "m"))}


def _section(cfg: dict, path: tuple) -> dict:
    out = cfg
    for part in path:
        out = out.setdefault(part, {})
    return out


def _fill_lengths(cfg: dict) -> None:
    """Exactly one key of each length pair; fill in the ones left out (metres where any
    of the rig's lengths is in metres, else units of r)."""
    from ..rig import LENGTH_PAIRS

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
    from ..design import Design, DesignError
    from ..rig import LimitError, Limits, length_keys, limits_in_metres, rig_lengths, steps_per_m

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
    from ..motion import check_boat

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


def check_import_sources(cfg: dict, source=None) -> None:
    """Every import profile's source: readable, well formed, at the rig's tick rate
    unless it opts in to ``resample``. Raises :class:`ConfigError` naming the profile."""
    from ..profile import ProfileError, import_profile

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
    from ..motion import check_boat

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
            from ..motion import BOAT_DEFAULTS
            from ..validation import node

            rules = node("definitions/sizing_requirement/properties")
            last = (sea.get("seed", BOAT_DEFAULTS["seed"]) + spec.get("seeds", rules["seeds"]["default"])
                    + spec.get("holdout_seeds", rules["holdout_seeds"]["default"]) - 1)
            if last > 4294967295:  # numpy's seeds: the last realisation's must be one too
                raise Invalid(f"{where}.seeds", f"the realisations run to seed {last} (seed + seeds + holdout_seeds - "
                                                "1), past 4294967295: start the sea at a smaller seed")
        else:
            for key in ("seeds", "holdout_seeds"):
                if key in spec:
                    raise Invalid(f"{where}.{key}", "only a sea has realisations: give sea: {sea_state: ...}")


def _check_refine(cfg: dict) -> None:
    heights = cfg["refine"]["convergence_heights"]
    if any(b <= a for a, b in zip(heights, heights[1:])):
        raise Invalid("refine.convergence_heights", f"must increase strictly (coarse to fine), got {heights}")
    problem = memory_problem(f"{heights[-1]} heights per slider", float(heights[-1]) * float(heights[-1]), SWEEP_BYTES_PER_POINT,
                             f"at most {max_grid_heights()} heights")
    if problem:
        raise Invalid("refine.convergence_heights", problem)


def _check_tolerance(cfg: dict) -> None:
    # the box must stay among real designs: l, d minus their half-widths above 0, the
    # mounting angle's within [0, 90] deg
    t, r = cfg["tolerance"], cfg["rig"]["rail_radius_m"]
    for key, design in (("arm_length_mm", "designs.arm_length"), ("platform_edge_mm", "designs.platform_edge")):
        half_r = t[key] / 1000.0 / r
        start = _section(cfg, tuple(design.split(".")))["start"]
        if half_r >= start:
            raise Invalid(f"tolerance.{key}", f"{t[key]:g} mm is {half_r:.6g} r at rig.rail_radius_m = {r:g} m, not "
                                              f"less than {design}.start = {start:g} r (a design minus it is no design)")
    angles = _range_values(cfg, "ball_joint.mounting_angle_deg", lo=0.0, hi=90.0)
    half = t["mounting_angle_deg"]
    if half and (min(angles) - half < 0.0 or max(angles) + half > 90.0):
        raise Invalid("tolerance.mounting_angle_deg", f"{half:g} deg takes the box of the mounting angles "
                                                      f"{min(angles):g}..{max(angles):g} deg "
                                                      "(ball_joint.mounting_angle_deg) outside 0..90 deg: no design")


def _cross_checks(cfg: dict) -> None:
    _check_study(cfg)
    _check_rig(cfg)
    _check_profiles(cfg)
    check_sizing(cfg)
    _check_refine(cfg)
    _check_tolerance(cfg)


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


def with_defaults(config: dict) -> dict:
    """What :func:`validate` returns for ``config``, made of parts of a mapping it has
    returned (a workflow job's params: the Snakefile validated the config), without
    checking again: the schema's defaults of absent keys, the rig's absent length pairs."""
    filled = schema_defaults(config)
    _fill_lengths(filled)
    return filled


def _filled(config: dict, source, validated: bool) -> dict:
    return with_defaults(config) if validated else validate(config, source)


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
            partner = _partners().get(path)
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


# -- the study ------------------------------------------------------------------------

def study_from_dict(config: dict, source: str = "config", *, validated: bool = False) -> Study:
    """The :class:`psr.study.Study` of a config mapping (as Snakemake's ``config``), validated
    (``validated``: made of parts of a validated one, a workflow job's params, see :func:`with_defaults`)."""
    from ..study import Study

    cfg = _filled(config, source, validated)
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
    """Read a config.yaml and return its :class:`psr.study.Study`; errors name the file and key or line."""
    return study_from_dict(load(path, check_sources=False), str(path))


# -- the study beyond its grid (psr/refine.py) ----------------------------------------

def refine_from_dict(config: dict, source: str = "config", *, validated: bool = False) -> Refine:
    """The :class:`psr.refine.Refine` settings of a config mapping, validated (errors name the key;
    ``validated`` as for :func:`study_from_dict`)."""
    from ..refine import Refine

    r = _filled(config, source, validated)["refine"]
    return Refine(**{**r, "convergence_heights": tuple(int(n) for n in r["convergence_heights"])})


# -- the build tolerance (psr/robust.py) ---------------------------------------------

def tolerance_from_dict(config: dict, source: str = "config", *, validated: bool = False) -> Tolerance:
    """The :class:`psr.robust.Tolerance` of a config mapping, validated (errors name the
    key; ``validated`` as for :func:`study_from_dict`): the ``tolerance:`` section at the
    config's ``rig.rail_radius_m``."""
    from ..robust import Tolerance

    cfg = _filled(config, source, validated)
    t = cfg["tolerance"]
    widths = ("arm_length_mm", "platform_edge_mm", "mounting_angle_deg", "eq14_clearance_mm")
    return Tolerance(**{k: float(v) if k in widths else int(v) for k, v in t.items()},
                     rail_radius_m=float(cfg["rig"]["rail_radius_m"]))


# -- the rig --------------------------------------------------------------------------

def rig_from_config(config: dict, source: str = "config", top6: str | Path = "reports/top6.csv", *,
                    validated: bool = False) -> Rig:
    """The :class:`psr.rig.Rig` of a config mapping, validated by :func:`validate` (every
    error names the key; ``validated`` as for :func:`study_from_dict`). With ``rig.design:
    table_iii`` the design is rank 1 of Table III in ``top6`` (made by the study)."""
    from ..design import Design
    from ..dynamics import Masses
    from ..rig import (CONFIG_KEYS, Limits, Rig, RigError, limits_in_metres, motor_of, rig_constraints, rig_lengths,
                      steps_per_m)

    cfg = _filled(config, source, validated)
    rig = cfg["rig"]
    l, d, gamma = rig["arm_length_r"], rig["platform_edge_r"], rig["mounting_angle_deg"]
    if rig["design"] == "table_iii":
        l, d, gamma = table_iii(top6, source)
    try:
        design = Design(l=l, d=d, gamma_deg=gamma, ball_joint_limit_deg=rig["ball_joint_limit_deg"])
    except ValueError as err:
        raise ConfigError(f"{source}: rig.design: {err}", key="rig.design") from None
    if not design.has_home_pose:
        raise ConfigError(f"{source}: rig.design: the design l={l:g}, d={d:g} has no home pose", key="rig.design")
    c = cfg["constraints"]
    lengths = rig_lengths(rig)  # in metres, whether given in metres or in units of r
    try:
        return Rig(design=design, r_m=float(rig["rail_radius_m"]), travel_m=lengths["rail_travel_m"],
                   constraints=rig_constraints(c),
                   lookup_increments=int(rig["lookup_table"]["increments"]), tick_hz=float(rig["tick_hz"]),
                   home_height_m=lengths["home_height_m"], steps_per_m=steps_per_m(rig["motors"]),
                   direction=tuple(rig["motors"]["direction"]), limits=Limits(**limits_in_metres(rig)),
                   masses=Masses(**rig["masses"]), motor=motor_of(rig))
    except RigError as err:
        key = CONFIG_KEYS[err.field]
        raise ConfigError(f"{source}: {key}: {err.problem}", key=key) from None
