"""The study configuration: loaded and validated once, against the schema Snakemake uses.

``psr/config.schema.yaml`` (linked from ``workflow/schemas/``) holds every key with its
default and description; :func:`study_from_dict` adds the checks JSON Schema cannot
express, and every error names the key at fault.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import jsonschema
import numpy as np
import yaml

from .workspace import Constraints, SliderGrid, WorkspaceError, scoring_polygon

SCHEMA_PATH = Path(__file__).with_name("config.schema.yaml")


class ConfigError(ValueError):
    """The configuration is invalid; the message names the key (and file)."""


@lru_cache(maxsize=None)
def schema() -> dict:
    return yaml.safe_load(SCHEMA_PATH.read_text())


def _with_defaults(validator_class):
    """A validator that fills in defaults of absent properties as it validates (as Snakemake's does)."""
    validate_properties = validator_class.VALIDATORS["properties"]

    def set_defaults(validator, properties, instance, schema_):
        if isinstance(instance, dict):
            for name, sub in properties.items():
                if "default" in sub and name not in instance:
                    instance[name] = copy.deepcopy(sub["default"])
        yield from validate_properties(validator, properties, instance, schema_)

    return jsonschema.validators.extend(validator_class, {"properties": set_defaults})


def _key(path) -> str:
    return ".".join(str(p) for p in path) or "(top level)"


def _values(cfg: dict, key: str, positive: bool = False, lo: float | None = None, hi: float | None = None):
    r = cfg
    for part in key.split("."):
        r = r[part]
    start, stop, step = float(r["start"]), float(r["stop"]), float(r["step"])
    if stop < start:
        raise ConfigError(f"config key '{key}': stop ({stop:g}) is below start ({start:g})")
    count = (stop - start) / step
    if abs(count - round(count)) > 1e-9 * max(1.0, count):
        raise ConfigError(f"config key '{key}.step': {step:g} does not divide the range {start:g}..{stop:g}")
    values = tuple(float(v) for v in np.round(start + step * np.arange(int(round(count)) + 1), 10))
    if positive and values[0] <= 0:
        raise ConfigError(f"config key '{key}.start': lengths must be positive, got {start:g}")
    if lo is not None and (values[0] < lo or values[-1] > hi):
        raise ConfigError(f"config key '{key}': values must lie in [{lo:g}, {hi:g}], got {start:g}..{stop:g}")
    return values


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


def validate(config: dict, source: str = "config") -> dict:
    """Validate ``config`` against the schema, filling defaults; returns the filled copy."""
    filled = copy.deepcopy(config) if config is not None else {}
    if not isinstance(filled, dict):
        raise ConfigError(f"{source}: the top level must be a mapping of keys, got {type(filled).__name__}")
    cls = _with_defaults(jsonschema.validators.validator_for(schema()))
    errors = sorted(cls(schema()).iter_errors(filled), key=lambda e: list(e.absolute_path))
    if errors:
        e = errors[0]
        raise ConfigError(f"{source}: config key '{_key(e.absolute_path)}': {e.message}")
    return filled


def study_from_dict(config: dict, source: str = "config") -> Study:
    """The :class:`Study` of a config mapping (as Snakemake's ``config``), validated."""
    cfg = validate(config, source)
    g = cfg["slider_grid"]
    try:
        grid = SliderGrid(h1=g["slider1_height"], lo=g["min_height"], hi=g["max_height"], n=g["heights"])
    except WorkspaceError as err:
        raise ConfigError(f"{source}: config key 'slider_grid': {err}") from None
    try:
        polygon = scoring_polygon(cfg["scoring_polygon"])
    except WorkspaceError as err:
        raise ConfigError(f"{source}: config key 'scoring_polygon': {err}") from None
    try:
        return Study(
            grid=grid,
            arm_lengths=_values(cfg, "designs.arm_length", positive=True),
            platform_edges=_values(cfg, "designs.platform_edge", positive=True),
            constraints=Constraints(eq14=cfg["constraints"]["eq14"], eq16=cfg["constraints"]["eq16_threshold"]),
            ball_joint_limit_deg=float(cfg["ball_joint"]["limit_deg"]),
            mounting_angles_deg=_values(cfg, "ball_joint.mounting_angle_deg", lo=0.0, hi=90.0),
            polygon=tuple(tuple(map(float, v)) for v in np.asarray(polygon.exterior.coords)[:-1]),
            top=int(cfg["ranking"]["top"]),
        )
    except ConfigError as err:
        raise ConfigError(f"{source}: {err}") from None


def load_study(path) -> Study:
    """Read a config.yaml and return its :class:`Study`; errors name the file and key or line."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as err:
        raise ConfigError(f"{path}: cannot read the config: {err.strerror}") from None
    try:
        config = yaml.safe_load(text)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f" line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise ConfigError(f"{path}:{where} not valid YAML: {getattr(err, 'problem', err)}") from None
    return study_from_dict(config, str(path))


def format_value(value: float) -> str:
    """A design value as it appears in file names and tables: ``0.825``, ``1``."""
    if not math.isfinite(value):
        raise ValueError(f"not a finite value: {value}")
    return f"{value:.6g}"
