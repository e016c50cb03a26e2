"""The requirement of a sizing (docs/sizing.md): what the rig must replicate, the payload
and the choices open to the sizing, read and checked from a ``sizing:`` entry of the
config or the CLI's options; and the motor catalogue it chooses from."""

from __future__ import annotations

import copy
from dataclasses import dataclass
from pathlib import Path

from .. import config as psr_config
from ..motion import Profile, ProfileError
from ..validation import Invalid, finite, node, schema, schema_error, validator

DEFAULT_FOOTPRINT_M = (0.2, 0.2)
DEFAULT_COM_HEIGHT_M = 0.10
#: Realisations of a sea the rig is sized to (``seeds``), and the further ones it is
#: checked against (``holdout_seeds``): the schema's defaults, read from it (docs/sizing.md,
#: "A sea state, not one sample of it").
DEFAULT_SEEDS = node("definitions/sizing_requirement/properties/seeds")["default"]
DEFAULT_HOLDOUT_SEEDS = node("definitions/sizing_requirement/properties/holdout_seeds")["default"]


class SizingError(ValueError):
    """A requirement, catalogue or base config psr cannot size a rig for; names the key or file."""


# -- the requirement -----------------------------------------------------------------------

@dataclass(frozen=True)
class CatalogueMotor:
    """One motor of a catalogue: its name, pull-out curve [(rev/s, N m)], rotor inertia,
    ranking value (smaller is chosen first) and, optionally, full steps per turn."""

    name: str
    torque_curve: tuple
    rotor_inertia_kgm2: float
    rank: float
    steps_per_rev: int | None = None


@dataclass(frozen=True)
class Catalogue:
    """A motor catalogue: its motors in ranking order, the ranking key, the pulleys it
    offers (None: the sizing's) and the file it came from."""

    motors: tuple[CatalogueMotor, ...]
    rank_by: str
    pulleys_m: tuple[float, ...] | None
    source: str


def _schema_check(pointer: str, value, where: str) -> None:
    """``value`` against the schema definition at ``pointer`` (refs resolved in the
    whole schema); raises :class:`SizingError` naming ``where`` and the key path."""
    root = {"$ref": f"#/{pointer}", "definitions": schema()["definitions"]}
    cls = type(validator())
    errors = sorted(cls(root).iter_errors(copy.deepcopy(value)), key=lambda e: list(map(str, e.absolute_path)))
    if errors:
        e = max((e for e in errors if list(e.absolute_path)[:1] == list(errors[0].absolute_path)[:1]),
                key=lambda e: len(e.absolute_path))
        key, problem, *_ = schema_error(e)
        key = key if key != "(top level)" else ""
        raise SizingError(f"{where}{': ' + key if key else ''}: {problem}")


def _not_plain_text(value) -> str | None:
    """Why a catalogue's text is refused (control, format or separator characters, or
    blank), or None; numbers and lists pass."""
    from ..quoting import not_plain

    if not isinstance(value, str):
        return None
    bad = not_plain(value)
    if bad:
        return f"{bad} in {value!r}: give plain text on one line"
    if not value.strip():
        return f"blank ({value!r}): give a name"
    return None


def read_catalogue(path) -> Catalogue:
    """A motor catalogue (YAML, ``docs/motors.example.yaml``): ``motors`` (each a
    ``name``, ``torque_curve`` [[rev/s, N m], ...], ``rotor_inertia_kgm2``, optionally
    ``steps_per_rev``, and a number for the ranking key), ``rank_by`` (default
    ``price``), optionally ``pulleys_m``. Errors name the file and the key."""
    from ..dynamics import DynamicsError, Motor

    try:
        doc = psr_config.read_yaml(path)
    except psr_config.ConfigError as err:
        raise SizingError(str(err).replace("cannot read the config", "cannot read the motor catalogue")) from None
    _schema_check("definitions/motor_catalogue", doc, str(path))
    for key in ("format", "rank_by"):
        problem = _not_plain_text(doc.get(key))
        if problem:
            raise SizingError(f"{path}: {key}: {problem}")
    rank_by = doc.get("rank_by", "price")
    motors, names = [], set()
    for k, m in enumerate(doc["motors"]):
        # a name reaches config.yaml, sizing.md and the terminal: plain text, one line
        for key, value in m.items():
            problem = _not_plain_text(value)
            if problem:
                raise SizingError(f"{path}: motors[{k}].{key}: {problem}")
        where = f"{path}: motors[{k}] ({m['name']})"
        if m["name"] in names:
            raise SizingError(f"{where}: name given twice")
        names.add(m["name"])
        rank = m.get(rank_by)
        if isinstance(rank, bool) or not isinstance(rank, (int, float)) or not finite(rank):
            raise SizingError(f"{where}: {rank_by} (the ranking key) must be a finite number, got {rank!r}")
        try:
            Motor(pullout_curve=m["torque_curve"], rotor_inertia_kgm2=m["rotor_inertia_kgm2"])
        except DynamicsError as err:
            # the catalogue's key for the curve the motor calls pullout_curve
            key = err.key.replace("motor.pullout_curve", "torque_curve", 1) if err.key else None
            raise SizingError(f"{where}: {key}: {err.problem}" if key else f"{where}: {err.problem}") from None
        motors.append(CatalogueMotor(m["name"], tuple(map(tuple, m["torque_curve"])), float(m["rotor_inertia_kgm2"]),
                                     float(rank), m.get("steps_per_rev")))
    motors.sort(key=lambda m: (m.rank, m.name))
    pulleys = tuple(float(p) for p in doc["pulleys_m"]) if "pulleys_m" in doc else None
    return Catalogue(tuple(motors), rank_by, pulleys, str(path))


@dataclass
class Requirement:
    """What the rig must replicate, with the payload and the choices open to the sizing.

    ``profiles`` are at the rig's tick rate; ``specs`` are their ``profiles:`` entries for
    the written config (a boat generator's parameters, or an import's source)."""

    name: str
    profiles: list[Profile]
    specs: list[dict]
    labels: list[str]
    payload_kg: float
    footprint_m: tuple[float, float] = DEFAULT_FOOTPRINT_M
    com_height_m: float = DEFAULT_COM_HEIGHT_M
    max_rail_m: float | None = None
    max_rail_r: float | None = None
    catalogue: Catalogue | None = None
    pulleys_m: tuple[float, ...] | None = None
    counterweight_kg: float | None = None
    balance_counterweights: bool = False
    speed_mps: float | None = None
    acceleration_mps2: float | None = None
    # the sea's realisations: profiles[:len(sea_seeds)] are the sea at these seeds (the
    # sizing's), holdout_seeds the further seeds the sized rig is checked against, and
    # sea_params the boat generator's parameters that make any of them
    sea_seeds: tuple[int, ...] = ()
    holdout_seeds: tuple[int, ...] = ()
    sea_params: dict | None = None

    @property
    def sources(self) -> list[str]:
        """What the rig must replicate, one line each: the sea once (with its seeds where
        there are several), then each profile file."""
        n = len(self.sea_seeds)
        if n <= 1:
            return list(self.labels)
        first = self.labels[0]
        sea = first[:first.rindex(", seed ")]
        return [f"{sea}, seeds {self.sea_seeds[0]}-{self.sea_seeds[-1]} ({n} realisations)", *self.labels[n:]]

    def sea_profile(self, seed: int, tick_hz: float) -> Profile:
        """The sea of this requirement at another ``seed`` (a held-out realisation)."""
        from .. import motion

        return motion.boat_profile(tick_hz=tick_hz, **{**self.sea_params, "seed": seed})


def sea_seeds(sea: dict, seeds: int, holdout: int) -> tuple[tuple[int, ...], tuple[int, ...]]:
    """The seeds of the ``seeds`` realisations a rig is sized to (the sea's ``seed``, 1 by
    default, and the next ones) and of the ``holdout`` realisations after them it is
    checked against: disjoint, consecutive."""
    from ..motion import BOAT_DEFAULTS

    first = int(sea.get("seed", BOAT_DEFAULTS["seed"]))
    return tuple(range(first, first + seeds)), tuple(range(first + seeds, first + seeds + holdout))


def check_requirement(spec: dict, tick_hz: float, where: str = "sizing", options: dict | None = None) -> dict:
    """A requirement mapping (``definitions/sizing_requirement``) checked as the config's
    ``sizing:`` entries are; returns it. Raises :class:`SizingError` naming the key, or
    ``options[key]`` (the CLI's option) where given."""
    _schema_check("definitions/sizing_requirement", spec, where)
    try:
        psr_config.check_sizing({"rig": {"tick_hz": tick_hz}, "sizing": {"x": spec}})
    except Invalid as bad:
        key = bad.key.split('.', 2)[-1] if bad.key.count('.') >= 2 else ''
        if options and key in options:  # the option the user typed, not a config key
            raise SizingError(f"{options[key]}: {bad.problem}") from None
        raise SizingError(f"{where}: {key}: {bad.problem}".replace(": : ", ": ")) from None
    return spec


def requirement_from_spec(spec: dict, tick_hz: float, name: str = "requirement", where: str = "sizing",
                          base_dir: str | Path | None = None, options: dict | None = None,
                          announce=None) -> Requirement:
    """The :class:`Requirement` of a ``sizing:`` entry (or the CLI's options as one):
    its sea and profile files made into profiles at ``tick_hz``, its catalogue read.
    Errors name ``where`` and the key, or ``options[key]`` (the CLI's option) where given.
    ``announce``, if given, is called with (seeds, holdout seeds, duration_s) of the sea
    once the spec and catalogue are checked, before its realisations are made."""
    options = options or {}
    from .. import motion

    check_requirement(spec, tick_hz, where, options)
    catalogue = None  # read first: the sea takes longer to make
    if "motors" in spec:
        try:
            catalogue = read_catalogue(spec["motors"] if base_dir is None else Path(base_dir) / spec["motors"])
        except SizingError as err:
            raise SizingError(f"{options.get('motors', f'{where}.motors')}: {err}") from None
    profiles, specs, labels = [], [], []
    sea = spec.get("sea")
    seeds, holdout, params = (), (), None
    if sea is not None:
        params = {k: v for k, v in sea.items() if k not in ("generator", "fit")}
        seeds, holdout = sea_seeds(params, spec.get("seeds", DEFAULT_SEEDS),
                                   spec.get("holdout_seeds", DEFAULT_HOLDOUT_SEEDS))
        if announce is not None:
            announce(len(seeds), len(holdout), float(params.get("duration_s", motion.BOAT_DURATION_S)))
        for seed in seeds:  # the first is the sea as given: its seed, or the default's
            try:
                profiles.append(motion.boat_profile(tick_hz=tick_hz, **(params if seed == seeds[0] else
                                                                        {**params, "seed": seed})))
            except (ProfileError, ValueError) as err:
                raise SizingError(f"{options.get('sea', f'{where}.sea')}: {err}") from None
            p = profiles[-1].meta
            labels.append(f"boat, sea state {p['sea_state']}, Hs {p['significant_height_m']:g} m, "
                          f"{p['duration_s']:g} s, seed {p['seed']}" if p["sea_state"] is not None else
                          f"boat, {p['spectrum']} Hs {p['significant_height_m']:g} m, {p['duration_s']:g} s, "
                          f"seed {p['seed']}")
        specs.append({"generator": "boat", **params})  # the written config's profile: the sea as given
    for k, source in enumerate(spec.get("profiles", [])):
        path = Path(source) if base_dir is None or Path(source).is_absolute() else Path(base_dir) / source
        try:
            profiles.append(motion.import_profile(path, tick_hz))
        except (ProfileError, OSError) as err:
            raise SizingError(f"{options.get('profiles', f'{where}.profiles[{k}]')}: {err}") from None
        specs.append({"generator": "import", "source": str(source)})
        labels.append(f"profile {source}")
    return Requirement(
        name=name, profiles=profiles, specs=specs, labels=labels, payload_kg=float(spec["payload_kg"]),
        footprint_m=tuple(map(float, spec.get("payload_footprint_m", DEFAULT_FOOTPRINT_M))),
        com_height_m=float(spec.get("payload_com_height_m", DEFAULT_COM_HEIGHT_M)),
        max_rail_m=spec.get("max_rail_m"), max_rail_r=spec.get("max_rail_r"), catalogue=catalogue,
        pulleys_m=tuple(map(float, spec["pulleys_m"])) if "pulleys_m" in spec else None,
        counterweight_kg=spec.get("counterweight_kg"),
        balance_counterweights=bool(spec.get("balance_counterweights", False)), speed_mps=spec.get("speed_mps"),
        acceleration_mps2=spec.get("acceleration_mps2"), sea_seeds=seeds, holdout_seeds=holdout, sea_params=params)

