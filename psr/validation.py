"""Validation primitives, the bottom of psr's layers: it imports nothing from psr.

One error type, :class:`ConfigError`, carries the key path at fault as data (``key``),
with :class:`Invalid` for a check that has not yet been told which file it reads; the
schema (``psr/config.schema.yaml``) and its lookup by JSON pointer (:func:`node`,
:func:`check_value`); one way to say what a rule accepts (:func:`describe`) and what a
value is (:func:`show`, :func:`got`); one test of finiteness (:func:`finite`). The config
layer (:mod:`psr.config`), the model's generators and the command line all use these, so
a value breaking a rule reads the same wherever it is given.
"""

from __future__ import annotations

import copy
import math
import re
from functools import lru_cache
from pathlib import Path

import numpy as np
import yaml

SCHEMA_PATH = Path(__file__).with_name("config.schema.yaml")
#: libyaml's safe loader where PyYAML has it: the same mapping in a tenth of the time
#: (8 ms, not 80, in each of the study's 41 sweep jobs and every command).
SCHEMA_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

#: A name that becomes part of file names (profiles, sizing requirements): safe
#: characters, and short enough that ``<name>.profile.csv`` and its siblings stay within
#: the 255 bytes a file name may have (250 letters passed, then Snakemake failed).
NAME_MAX_CHARS = 100
PROFILE_NAME = re.compile(rf"[A-Za-z0-9_-]{{1,{NAME_MAX_CHARS}}}")
SAFE_NAME = f"letters, digits, _ and - only, at most {NAME_MAX_CHARS} of them"


class ConfigError(ValueError):
    """The configuration is invalid; the message names the file and the key path.

    ``key`` is the dotted key path at fault ("" for the file as a whole), ``problem`` the
    message without file and key."""

    def __init__(self, message: str, key: str = "", source: str = "", problem: str = ""):
        super().__init__(message)
        self.key, self.source, self.problem = key, source, problem or message


class Invalid(ConfigError):
    """A check failed at ``key``, before the file that set it is known: the config layer
    re-raises it as a :class:`ConfigError` naming the file (or the file that set
    ``lookup``), a command line as a usage error naming the option."""

    def __init__(self, key: str, problem: str, lookup: str | None = None):
        super().__init__(f"{key}: {problem}", key=key, problem=problem)
        self.lookup = lookup


# -- the schema -----------------------------------------------------------------------

@lru_cache(maxsize=None)
def schema() -> dict:
    return yaml.load(SCHEMA_PATH.read_text(), Loader=SCHEMA_LOADER)


def finite(x) -> bool:
    try:
        return math.isfinite(x)
    except OverflowError:  # an int too large for a float
        return False


def _is_number(_checker, x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and finite(x)


def _is_integer(_checker, x) -> bool:
    # an integer no float can hold (2^1024 and up) is refused as a number is: otherwise it
    # would pass as an integer while jsonschema skips its minimum and maximum, which apply
    # to numbers only
    return isinstance(x, int) and not isinstance(x, bool) and finite(x)


def _with_defaults(validator_class):
    """A validator that fills in defaults of absent properties as it validates (as
    Snakemake's does) and whose numbers are finite."""
    import jsonschema

    validate_properties = validator_class.VALIDATORS["properties"]

    def set_defaults(validator, properties, instance, schema_):
        if isinstance(instance, dict):
            for name, sub in properties.items():
                if "default" in sub and name not in instance:
                    instance[name] = copy.deepcopy(sub["default"])
        yield from validate_properties(validator, properties, instance, schema_)

    checker = validator_class.TYPE_CHECKER.redefine_many({"number": _is_number, "integer": _is_integer})
    return jsonschema.validators.extend(validator_class, {"properties": set_defaults}, type_checker=checker)


@lru_cache(maxsize=None)
def validator():
    # jsonschema is imported here, not with this module: a workflow job, whose config
    # the Snakefile validated, fills in defaults without it (schema_defaults), and its
    # import is a tenth of a second in each of the main job's 66 processes
    import jsonschema

    cls = _with_defaults(jsonschema.validators.validator_for(schema()))
    return cls(schema())


def schema_defaults(config: dict) -> dict:
    """A copy of ``config`` with the schema's default filled in for every absent key,
    where :func:`validator` fills them, checking nothing: for a mapping made of parts of
    one the validator has filled already (a workflow job's params), the validator's
    result without the validator."""
    filled = copy.deepcopy(config)
    _fill_defaults(filled, schema())
    return filled


def _fill_defaults(instance, rule: dict) -> None:
    """The defaults ``rule`` and its subschemas give ``instance``, in place; the keywords
    through which the schema reaches an object: properties (with their default),
    additionalProperties, items, allOf with if/then on constants, and local $refs (whose
    siblings apply too, as in JSON Schema 2020-12)."""
    if isinstance(instance, dict):
        properties = rule.get("properties", {})
        for name, sub in properties.items():
            if "default" in sub and name not in instance:
                instance[name] = copy.deepcopy(sub["default"])
            if name in instance:
                _fill_defaults(instance[name], sub)
        extra = rule.get("additionalProperties")
        if isinstance(extra, dict):
            for name in [k for k in instance if k not in properties]:
                _fill_defaults(instance[name], extra)
    if isinstance(instance, list) and isinstance(rule.get("items"), dict):
        for item in instance:
            _fill_defaults(item, rule["items"])
    for part in rule.get("allOf", ()):
        if "if" not in part or _holds(instance, part["if"]):
            _fill_defaults(instance, part.get("then", part))
    if "$ref" in rule:
        _fill_defaults(instance, node(rule["$ref"].removeprefix("#")))


def _holds(instance, condition: dict) -> bool:
    """An ``if`` of the schema's kind, {properties: {key: {const: value}}}: true unless a
    key present has another value (JSON Schema: properties constrain present keys only)."""
    if set(condition) != {"properties"} or any(set(c) != {"const"} for c in condition["properties"].values()):
        raise ValueError(f"schema_defaults: an if it cannot read: {condition}")  # the schema grew: extend this
    if not isinstance(instance, dict):
        return True
    return all(instance[k] == c["const"] for k, c in condition["properties"].items() if k in instance)


def node(pointer: str) -> dict:
    """The schema node at a JSON pointer such as ``definitions/boat_profile/properties/n``."""
    out = schema()
    for part in pointer.strip("/").split("/"):
        out = out[part]
    return out


@lru_cache(maxsize=None)
def _node_validator(pointer: str):
    return type(validator())(node(pointer))


def check_value(pointer: str, value) -> str | None:
    """Why ``value`` breaks the schema rule at ``pointer`` (``must be a finite number >
    0, got nan``), or None: the CLI's options and the generators' parameters are held to
    the config's rules."""
    if isinstance(value, np.generic):
        value = value.item()
    if any(True for _ in _node_validator(pointer).iter_errors(value)):
        return f"must be {describe(node(pointer))}, got {got(value, node(pointer))}"
    return None


def show(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        if abs(v) < 10**20:
            return str(v)
        return f"{v:.6g}" if finite(v) else f"an integer of {len(str(abs(v)))} digits"
    if isinstance(v, float):
        return f"{v:.6g}"
    return repr(v)


def describe(rule: dict) -> str:
    """What a schema node accepts, in words: ``a finite number > 0``, ``an integer in [0, 9]``."""
    if "enum" in rule:
        return "one of " + ", ".join(show(v) if not isinstance(v, str) else v for v in rule["enum"])
    if "const" in rule:
        return show(rule["const"]) if not isinstance(rule["const"], str) else rule["const"]
    types = rule.get("type", [])
    types = [types] if isinstance(types, str) else list(types)
    null = "null" in types
    types = [t for t in types if t != "null"]
    words = {"number": "a finite number", "integer": "an integer", "boolean": "true or false",
             "string": "a text", "array": "a list", "object": "a mapping"}
    text = " or ".join(words.get(t, t) for t in types) or "a value"
    if "multipleOf" in rule and rule["multipleOf"] == 2 and types == ["integer"]:
        text = "an even integer"
    lo = rule.get("minimum", rule.get("exclusiveMinimum"))
    hi = rule.get("maximum", rule.get("exclusiveMaximum"))
    lo_open, hi_open = "exclusiveMinimum" in rule, "exclusiveMaximum" in rule
    if lo is not None and hi is not None:
        text += f" in {'(' if lo_open else '['}{show(lo)}, {show(hi)}{')' if hi_open else ']'}"
    elif lo is not None:
        text += f" {'>' if lo_open else '>='} {show(lo)}"
    elif hi is not None:
        text += f" {'<' if hi_open else '<='} {show(hi)}"
    if types == ["array"]:
        n_min, n_max = rule.get("minItems"), rule.get("maxItems")
        if n_min is not None and n_min == n_max:
            text = f"a list of {n_min} items"
        elif n_min is not None and n_max is not None:
            text = f"a list of {n_min} to {n_max} items"
        elif n_min is not None:
            text = f"a list of at least {n_min} items"
    if null:
        text += " or null"
    return text


def got(value, rule: dict | None = None) -> str:
    """``value`` as a refusal shows it: a float that six digits would show as a value the
    rule admits (180.0001 as 180, 5.0 as the integer 5) is shown in full."""
    if isinstance(value, float) and finite(value):
        types = (rule or {}).get("type", [])
        if float(show(value)) != value or (value.is_integer() and "integer" in types):
            return repr(value)
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return f"a list of {len(value)}"
    if isinstance(value, str):
        return repr(value) if len(value) < 60 else repr(value[:57] + "...")
    if value is None:
        return "null"
    return show(value)


def key_path(path) -> str:
    return ".".join(str(p) for p in path)


def schema_error(e) -> tuple[str, str] | tuple[str, str, str]:
    """(key path, problem[, the key path whose file to name]) of a jsonschema error, in psr's words."""
    path = list(e.absolute_path)
    kind = e.validator
    if kind == "additionalProperties":
        allowed = sorted(e.schema.get("properties", {}))
        extra = sorted(set(e.instance) - set(allowed)) if isinstance(e.instance, dict) else []
        name = extra[0] if extra else "?"
        import difflib

        close = difflib.get_close_matches(str(name), allowed, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else (f" (known: {', '.join(allowed)})" if allowed else "")
        return key_path(path) or "(top level)", f"unknown key {name!r}{hint}", tuple(map(str, [*path, name]))
    if kind == "required":
        return key_path(path) or "(top level)", f"missing key {e.message.split(' is a required')[0]}"
    if kind == "propertyNames" or (kind == "pattern" and "propertyNames" in list(e.schema_path)):
        return key_path(path) or "(top level)", (f"name {got(e.instance)} is not a safe file name "
                                             f"({SAFE_NAME})"), tuple(map(str, [*path, e.instance]))
    if kind in ("type", "minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum", "enum", "const",
                "multipleOf", "minItems", "maxItems", "minLength"):
        return key_path(path) or "(top level)", f"must be {describe(e.schema)}, got {got(e.instance, e.schema)}"
    return key_path(path) or "(top level)", " ".join(e.message.split())


