"""Motion profiles for the rig (paper Section VII): the workspace-validation path,
boat motion on a simulated sea, and profiles described by the config. The profile and
its file format are :mod:`psr.profile` (re-exported here, where psr has always had them).
The boat's rules beyond the schema (:func:`check_boat`) live beside :class:`BoatSpec`:
the config layer, the command line and :func:`profile_from_spec` all run them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import numpy as np

from .profile import (COLUMNS, FORMAT, MAX_PROFILE_SAMPLES, MAX_RUN_S, PLAN_S_PER_SAMPLE, Profile, ProfileError,
                      boat_s_per_sample, check_run, check_samples, check_tick_hz, check_timing, floor_or_inf,
                      import_profile, read_profile, resample, run_problem, write_profile)
from .validation import Invalid, check_value

__all__ = ["COLUMNS", "FORMAT", "LEVELS", "BOAT_PARAMETERS", "BoatSpec", "Profile", "ProfileError", "boat_profile",
           "boat_sea_and_hull", "check_boat", "check_samples", "check_tick_hz", "check_timing", "import_profile",
           "level_sets", "profile_from_spec", "read_profile", "resample", "validation_path", "validation_profile",
           "write_profile"]


def _check_parameter(generator: str, name: str, value) -> None:
    """A generator's parameter against its rule in the config schema
    (``definitions/<generator>/properties/<name>``): the same ranges for the config and
    for code; raises :class:`ProfileError` naming the parameter and its range."""
    problem = check_value(f"definitions/{generator}/properties/{name}", value)
    if problem:
        raise ProfileError(f"{name}: {problem}")


# -- the workspace validation path --------------------------------------------------

LEVELS = (0.25, 0.50, 0.75, 0.90)


def level_sets(boundary, levels=LEVELS, centre=(0.0, 0.0)) -> list[np.ndarray]:
    """The workspace boundary drawn in toward ``centre`` (the home pose) to each level.

    The p level set is the boundary scaled by p about the centre: every point of the
    boundary b moves to c + p (b - c), so 90 % runs close inside the boundary and 25 %
    near the home pose. Returns closed (m, 2) roll-pitch rings, innermost first.
    """
    ring = _smooth_ring(np.asarray(boundary.exterior.coords))
    c = np.asarray(centre, float)
    return [c + p * (ring - c) for p in sorted(levels)]


def _smooth_ring(ring: np.ndarray, spacing_deg: float = 0.2, window_deg: float = 3.0) -> np.ndarray:
    """The boundary resampled every ``spacing_deg`` along its length and averaged over
    ``window_deg``: the union of grid-cell images has a saw-tooth edge, which a path that
    follows it would turn into slider-acceleration spikes. Closed (m, 2)."""
    seg = np.hypot(*np.diff(ring, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    n = max(16, int(s[-1] / spacing_deg))
    at = np.linspace(0, s[-1], n, endpoint=False)
    pts = np.stack([np.interp(at, s, ring[:, 0]), np.interp(at, s, ring[:, 1])], axis=1)
    half = max(1, int(window_deg / spacing_deg / 2))
    kernel = np.ones(2 * half + 1) / (2 * half + 1)
    wrapped = np.concatenate([pts[-half:], pts, pts[:half]])
    smooth = np.stack([np.convolve(wrapped[:, k], kernel, mode="valid") for k in range(2)], axis=1)
    return np.concatenate([smooth, smooth[:1]])


def _resample_path(points: np.ndarray, speed: float, tick_hz: float) -> np.ndarray:
    seg = np.hypot(*np.diff(points, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    where = f"the validation path ({s[-1]:.0f} deg long) at {speed:g} deg/s and {tick_hz:g} Hz"
    n = check_samples(floor_or_inf(s[-1] / speed * tick_hz) + 1, where)
    slowest = s[-1] * tick_hz * PLAN_S_PER_SAMPLE / MAX_RUN_S
    check_run(n, PLAN_S_PER_SAMPLE, tick_hz, "fit to the rig", where + " is",
              f"speed_deg_s (--speed-deg-s) at least {math.ceil(slowest * 100) / 100:g}")
    at = np.minimum(np.arange(n) * speed / tick_hz, s[-1])
    if at[-1] < s[-1]:
        at = np.append(at, s[-1])
    return np.stack([np.interp(at, s, points[:, 0]), np.interp(at, s, points[:, 1])], axis=1)


def validation_path(boundary, speed_deg_s: float = 5.0, tick_hz: float = 10.0, levels=LEVELS) -> np.ndarray:
    """One continuous roll-pitch path: out from the home pose to the innermost level set,
    round each level set in turn (stepping out to the next at the same bearing), and back
    to the home pose; at ``speed_deg_s`` along the path. Shape (N, 2), degrees."""
    _check_parameter("validation_profile", "speed_deg_s", speed_deg_s)
    tick_hz = check_tick_hz(tick_hz)
    rings = level_sets(boundary, levels)
    # Start every ring at the point on the +pitch axis side nearest bearing 0 (straight up).
    start = [int(np.argmax(r[:-1, 1] - 1e3 * np.abs(r[:-1, 0]))) for r in rings]
    pieces = [np.zeros((1, 2))]
    for r, k in zip(rings, start):
        loop = np.concatenate([r[k:-1], r[:k + 1]])
        pieces.append(loop)
    pieces.append(np.zeros((1, 2)))
    return _resample_path(np.concatenate(pieces), speed_deg_s, tick_hz)


def validation_profile(rig, speed_deg_s: float = 5.0, tick_hz: float = 10.0, grid=None) -> Profile:
    """The workspace-validation profile of the rig (paper Fig. 4, dashed): no heave."""
    from . import workspace as ws

    _check_parameter("validation_profile", "speed_deg_s", speed_deg_s)
    tick_hz = check_tick_hz(tick_hz)
    grid = grid or ws.SliderGrid()
    s = ws.sweep(rig.design, grid)
    region = ws.region(s, s.valid(rig.constraints))
    if region.pieces != 1:
        raise ProfileError(f"the rig's workspace is in {region.pieces} pieces: no single validation path")
    path = validation_path(region.geometry, speed_deg_s, tick_hz)
    t = np.arange(len(path)) / tick_hz
    meta = {"generator": "validation", "tick_hz": tick_hz, "speed_deg_s": speed_deg_s, "levels": list(LEVELS),
            "l_r": rig.design.l, "d_r": rig.design.d, "gamma_deg": rig.design.gamma_deg, "r_m": rig.r_m}
    return Profile(t, path[:, 0], path[:, 1], np.zeros(len(t)), meta)


@dataclass(frozen=True)
class BoatSpec:
    """The boat generator's sea and hull parameters, with their defaults (the config's
    ``profiles:`` entries with ``generator: boat`` and ``psr profile boat``'s options set
    them by these names). Each is held to its rule in the config schema on construction;
    a sea-state code fills in the spectrum's parameters left None, and a grid left None
    (``domain_m``, ``n``) is chosen for the sea: 400 m x 128 where that holds it, else
    larger (:func:`psr.waves.choose_grid`, :func:`boat_sea_and_hull`)."""

    sea_state: int | None = 4
    spectrum: str = "jonswap"
    seed: int = 1
    significant_height_m: float | None = None
    peak_period_s: float | None = None
    wind_speed_mps: float | None = None
    direction_deg: float = 0.0
    spread: float | None = 2.0  # None: long-crested
    domain_m: float | None = None  # None: chosen for the sea (waves.choose_grid)
    n: int | None = None
    length_m: float = 5.0
    beam_m: float = 2.0
    heading_deg: float = 0.0
    speed_mps: float = 1.0

    def __post_init__(self) -> None:
        for name in BOAT_PARAMETERS:
            value = getattr(self, name)
            if value is not None or name in ("sea_state", "spread"):
                _check_parameter("boat_profile", name, value)

    def as_dict(self) -> dict:
        return {name: getattr(self, name) for name in BOAT_PARAMETERS}


#: The boat generator's parameters by name, in :class:`BoatSpec`'s order, and their defaults.
BOAT_PARAMETERS = tuple(f.name for f in fields(BoatSpec))
BOAT_DEFAULTS = {f.name: f.default for f in fields(BoatSpec)}
#: A boat profile's duration unless given, seconds.
BOAT_DURATION_S = 120.0


def check_boat(spec: dict, tick_hz: float, where: str = "profile") -> None:
    """The cross-parameter checks of a boat profile's ``spec`` (a config's ``profiles:``
    entry or a sizing requirement's sea) at ``tick_hz``, the rules the schema cannot
    express: raises :class:`psr.validation.Invalid` naming the key under ``where``."""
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
    # fit: scale plans the profile 10 more times (export.fit_to_rig): counted here, before the sea is made
    plans, what = (11, "generate and fit to the rig (1 + 10 plans to scale it)") if spec.get("fit") == "scale" \
        else (1, "generate and fit to the rig")
    long_run = run_problem(samples, boat_s_per_sample(n) + plans * PLAN_S_PER_SAMPLE, tick_hz, what)
    if long_run:  # refused before a sea is made: it would run for minutes (its cost grows as n^2)
        raise Invalid(f"{where}.duration_s", f"{duration:g} s at {tick_hz:g} Hz on {n} x {n} wave modes is {long_run}")


def _boat_grid(spec: BoatSpec | None = None, /, **parameters):
    """The spec, the sea's Hs, Tp and wind (a sea-state code fills in those not given)
    and the grid (domain_m, n) the sea is simulated on (:func:`psr.waves.choose_grid`)."""
    from . import waves

    spec = BoatSpec(**parameters) if spec is None else replace(spec, **parameters)
    preset = waves.sea_state(spec.sea_state) if spec.sea_state is not None else {}
    hs = spec.significant_height_m if spec.significant_height_m is not None else preset.get("significant_height_m")
    tp = spec.peak_period_s if spec.peak_period_s is not None else preset.get("peak_period_s")
    wind = spec.wind_speed_mps if spec.wind_speed_mps is not None else preset.get("wind_speed_mps")
    domain, n = waves.choose_grid(spec.spectrum, significant_height_m=hs, peak_period_s=tp, wind_speed_mps=wind,
                                  domain_m=spec.domain_m, n=spec.n, direction_deg=spec.direction_deg,
                                  spread=spec.spread, min_domain_m=max(spec.length_m, spec.beam_m))
    return spec, hs, tp, wind, domain, n


def boat_sea_and_hull(spec: BoatSpec | None = None, /, **parameters):
    """The sea and hull of a boat profile, and the parameters that made them (its provenance),
    from ``spec`` and/or :class:`BoatSpec`'s parameters by keyword. A sea-state code fills in
    the spectrum's parameters not given explicitly; the grid not given is chosen for the sea
    (:func:`psr.waves.choose_grid`), and the provenance names the grid used."""
    from . import waves

    spec, hs, tp, wind, domain, n = _boat_grid(spec, **parameters)
    hull_m = max(spec.length_m, spec.beam_m)  # a grid chosen or suggested holds the hull
    sea = waves.sea(spec.spectrum, domain_m=domain, n=n, seed=spec.seed, direction_deg=spec.direction_deg,
                    significant_height_m=hs, peak_period_s=tp, wind_speed_mps=wind, spread=spec.spread,
                    min_domain_m=hull_m)
    # The hull starts in the middle of the (periodic) domain.
    hull = waves.Hull(length_m=spec.length_m, beam_m=spec.beam_m, heading_deg=spec.heading_deg,
                      speed_mps=spec.speed_mps, start_m=(domain / 2, domain / 2))
    params = {"seed": spec.seed, **spec.as_dict()}  # the seed first, as the provenance has always had it
    params.update(significant_height_m=hs, peak_period_s=tp, wind_speed_mps=wind, domain_m=domain, n=n)
    return sea, hull, params


def boat_profile(spec: BoatSpec | None = None, /, *, duration_s: float = BOAT_DURATION_S, tick_hz: float = 10.0,
                 **sea_and_hull) -> Profile:
    """Boat motion on a simulated sea (paper Fig. 8): ``spec`` and/or :class:`BoatSpec`'s
    parameters by keyword (:func:`boat_sea_and_hull`). Deterministic for a seed.

    A progress bar (:mod:`psr.progress`: on a terminal only) follows the sea's synthesis
    and the surface's sum under the hull, block by block of
    :data:`psr.waves.SURFACE_BLOCK` samples."""
    from . import progress, waves

    _check_parameter("boat_profile", "duration_s", duration_s)
    tick_hz = check_tick_hz(tick_hz)
    n = check_samples(floor_or_inf(duration_s * tick_hz) + 1, f"{duration_s:g} s at {tick_hz:g} Hz")
    modes = _boat_grid(spec, **sea_and_hull)[5]  # the sea's cost grows with its modes
    check_run(n, boat_s_per_sample(modes) + PLAN_S_PER_SAMPLE, tick_hz, "generate and fit to the rig",
              f"duration_s: {duration_s:g} s at {tick_hz:g} Hz on {modes} x {modes} wave modes is",
              "shorten duration_s (--duration) or use fewer modes (--n)")
    blocks = waves.surface_blocks(n)
    with progress.phases(f"boat profile {n} samples", 1 + blocks) as bar:
        bar.phase("sea spectrum")
        sea, hull, params = boat_sea_and_hull(spec, **sea_and_hull)
        t = np.arange(n) / tick_hz
        m = waves.boat_motion(sea, hull, t, on_block=lambda k, total: bar.phase(f"sea surface {k}/{total}"))
    meta = {"generator": "boat", "tick_hz": tick_hz, "duration_s": duration_s, **params}
    return Profile(t, m["roll_deg"], m["pitch_deg"], m["heave_m"], meta)


def profile_from_spec(name: str, spec: dict, rig) -> Profile:
    """The profile that a ``profiles:`` entry of the config describes (before fitting).
    The entry is held to the config schema's rules for its generator (the config loader
    has checked them already; a caller in code gets the same errors)."""
    spec = dict(spec)
    generator = spec.pop("generator", None)
    spec.pop("fit", None)
    where = f"profiles.{name}"
    allowed = {"validation": {"speed_deg_s"}, "boat": {"duration_s", *BOAT_PARAMETERS},
               "import": {"source", "resample"}}.get(generator)
    if allowed is None:
        raise ProfileError(f"{where}.generator: must be one of validation, boat, import, got {generator!r}")
    unknown = set(spec) - allowed
    if unknown:
        raise ProfileError(f"{where}: unknown key(s) {', '.join(sorted(unknown))} for generator {generator} "
                           f"(known: {', '.join(sorted(allowed))})")
    for key, value in spec.items():
        problem = check_value(f"definitions/{generator}_profile/properties/{key}", value)
        if problem:
            raise ProfileError(f"{where}.{key}: {problem}")
    if generator == "validation":
        return validation_profile(rig, tick_hz=rig.tick_hz, **spec)
    if generator == "boat":
        try:
            check_boat(spec, rig.tick_hz, where)
        except Invalid as bad:
            raise ProfileError(f"{bad.key}: {bad.problem}") from None
        return boat_profile(tick_hz=rig.tick_hz, **spec)
    if "source" not in spec:
        raise ProfileError(f"{where}: an import needs 'source', the CSV to import")
    return import_profile(spec["source"], rig.tick_hz, resample=bool(spec.get("resample", False)))
