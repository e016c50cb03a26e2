"""Motion profiles: what the rig is asked to do (paper Section VII).

A profile is a time series of roll, pitch (degrees) and heave (metres) at the rig's
tick rate, with its provenance. One file format for all of them (docs/motion.md): CSV,
``# key: value`` metadata lines first, then the columns ``t_s,roll_deg,pitch_deg,heave_m``
(more columns may follow).
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .files import KEY, atomic_write, header_lines

FORMAT = "psr-profile/1"
COLUMNS = ("t_s", "roll_deg", "pitch_deg", "heave_m")


class ProfileError(ValueError):
    """A malformed profile file or invalid profile parameters; names file, line and column."""


@dataclass
class Profile:
    """A motion profile. ``meta`` holds the provenance (generator, parameters, seed, ...)."""

    t_s: np.ndarray
    roll_deg: np.ndarray
    pitch_deg: np.ndarray
    heave_m: np.ndarray
    meta: dict = field(default_factory=dict)
    extra: dict = field(default_factory=dict)  # further columns, name -> array

    def __post_init__(self):
        n = len(self.t_s)
        for name in COLUMNS[1:]:
            if len(getattr(self, name)) != n:
                raise ProfileError(f"profile column {name} has {len(getattr(self, name))} samples, t_s has {n}")

    def __len__(self):
        return len(self.t_s)

    @property
    def tick_hz(self) -> float:
        return float(self.meta.get("tick_hz", 10.0))

    def scaled(self, factor: float) -> "Profile":
        """Roll, pitch and heave multiplied by ``factor`` (about level and heave 0)."""
        meta = dict(self.meta, scaled_by=factor)
        return Profile(self.t_s.copy(), self.roll_deg * factor, self.pitch_deg * factor, self.heave_m * factor,
                       meta, dict(self.extra))


def write_profile(profile: Profile, path, inputs=()) -> None:
    """Write ``profile`` atomically (:func:`psr.files.atomic_write`): a failed write
    leaves nothing behind. Header values are one line of JSON each, so no text in the
    provenance can reach the file as anything but data."""
    meta = {"format": FORMAT, **profile.meta}
    lines = header_lines(meta)
    names = list(COLUMNS) + list(profile.extra)
    for name in names:
        if not KEY.match(name):
            raise ProfileError(f"profile column name {name!r} is not a plain name ([A-Za-z_][A-Za-z0-9_]*)")
    lines.append(",".join(names))
    cols = [profile.t_s, profile.roll_deg, profile.pitch_deg, profile.heave_m, *profile.extra.values()]
    lines += [",".join(f"{v:.10g}" for v in row) for row in zip(*cols)]
    atomic_write(path, "\n".join(lines) + "\n", inputs=inputs)


# Column names accepted on import, with the factor to the profile's unit.
_UNITS = {
    "t": {"s": 1.0, "ms": 1e-3, "min": 60.0},
    "roll": {"deg": 1.0, "rad": 180.0 / math.pi},
    "pitch": {"deg": 1.0, "rad": 180.0 / math.pi},
    "heave": {"m": 1.0, "cm": 1e-2, "mm": 1e-3},
}
_ALIASES = {"t": ("t", "time"), "roll": ("roll",), "pitch": ("pitch",), "heave": ("heave", "z")}


def _parse(path: Path):
    """Header lines, column names and numeric rows of a profile-like CSV, with line numbers."""
    try:
        text = path.read_text()
    except OSError as err:
        raise ProfileError(f"{path}: cannot read: {err.strerror}") from None
    except UnicodeDecodeError:
        raise ProfileError(f"{path}: not a text file") from None
    meta, lines = {}, text.splitlines()
    k = 0
    while k < len(lines) and (lines[k].startswith("#") or not lines[k].strip()):
        line = lines[k].lstrip("#").strip()
        if ":" in line:
            key, value = line.split(":", 1)
            value = value.strip()
            try:
                meta[key.strip()] = json.loads(value)
            except json.JSONDecodeError:
                meta[key.strip()] = value
        k += 1
    if k == len(lines):
        raise ProfileError(f"{path}: no header row of column names")
    header = [c.strip() for c in next(csv.reader([lines[k]]))]
    rows = []
    for number, line in enumerate(lines[k + 1:], start=k + 2):
        if not line.strip():
            continue
        cells = next(csv.reader([line]))
        if len(cells) != len(header):
            raise ProfileError(f"{path}, line {number}: {len(cells)} cells for {len(header)} columns")
        values = []
        for name, cell in zip(header, cells):
            try:
                v = float(cell)
            except ValueError:
                raise ProfileError(f"{path}, line {number}, column {name!r}: {cell.strip()!r} is not a number") from None
            if not math.isfinite(v):
                raise ProfileError(f"{path}, line {number}, column {name!r}: {cell.strip()!r} is not a finite number")
            values.append(v)
        rows.append((number, values))
    if not rows:
        raise ProfileError(f"{path}: no samples")
    return meta, header, rows


def _column(header, quantity, meta_units, path):
    """Index and unit factor of ``quantity``'s column, from its name (``roll_rad``) or a
    ``# units:`` header line (``# units: {"roll": "rad"}``)."""
    for idx, name in enumerate(header):
        low = name.lower()
        for alias in _ALIASES[quantity]:
            if low == alias or low.startswith(alias + "_"):
                unit = low[len(alias) + 1:] if low != alias else meta_units.get(quantity)
                if unit is None:
                    raise ProfileError(f"{path}: column {name!r} states no unit: name it "
                                       f"{quantity}_{'|'.join(_UNITS[quantity])} or give '# units:'")
                if unit not in _UNITS[quantity]:
                    raise ProfileError(f"{path}: column {name!r}: unknown unit {unit!r} "
                                       f"(one of {', '.join(_UNITS[quantity])})")
                return idx, _UNITS[quantity][unit]
    raise ProfileError(f"{path}: missing column for {quantity} (one of "
                       f"{', '.join(a + '_' + u for a in _ALIASES[quantity][:1] for u in _UNITS[quantity])})")


def read_profile(path) -> Profile:
    """Read a profile file; a malformed one raises :class:`ProfileError` naming file, line and column."""
    path = Path(path)
    meta, header, rows = _parse(path)
    units = meta.get("units") if isinstance(meta.get("units"), dict) else {}
    idx = {q: _column(header, q, units, path) for q in ("t", "roll", "pitch", "heave")}
    data = np.array([v for _, v in rows])
    numbers = [n for n, _ in rows]
    t = data[:, idx["t"][0]] * idx["t"][1]
    steps = np.diff(t)
    if np.any(steps == 0):
        k = int(np.argmax(steps == 0)) + 1
        raise ProfileError(f"{path}, line {numbers[k]}, column {header[idx['t'][0]]!r}: time {t[k]:g} s is repeated")
    if np.any(steps < 0):
        k = int(np.argmax(steps < 0)) + 1
        raise ProfileError(f"{path}, line {numbers[k]}, column {header[idx['t'][0]]!r}: time {t[k]:g} s goes back "
                           f"(after {t[k - 1]:g} s): times must increase")
    used = {i for i, _ in idx.values()}
    extra = {name: data[:, i] for i, name in enumerate(header) if i not in used}
    return Profile(t, data[:, idx["roll"][0]] * idx["roll"][1], data[:, idx["pitch"][0]] * idx["pitch"][1],
                   data[:, idx["heave"][0]] * idx["heave"][1], meta, extra)


def resample(profile: Profile, tick_hz: float) -> Profile:
    """The profile at ``tick_hz`` from its first sample, by linear interpolation."""
    if not (math.isfinite(tick_hz) and tick_hz > 0):
        raise ProfileError(f"tick rate must be positive, got {tick_hz!r}")
    n = int(math.floor((profile.t_s[-1] - profile.t_s[0]) * tick_hz + 1e-9)) + 1
    t = profile.t_s[0] + np.arange(n) / tick_hz
    interp = lambda v: np.interp(t, profile.t_s, v)  # noqa: E731
    return Profile(t - t[0], interp(profile.roll_deg), interp(profile.pitch_deg), interp(profile.heave_m),
                   dict(profile.meta, tick_hz=tick_hz), {k: interp(v) for k, v in profile.extra.items()})


def import_profile(path, tick_hz: float = 10.0) -> Profile:
    """A user's own CSV (named columns with units), resampled to the tick rate."""
    raw = read_profile(path)
    out = resample(raw, tick_hz)
    out.meta = {"generator": "import", "source": str(path), "tick_hz": tick_hz,
                "source_samples": len(raw), **{k: v for k, v in raw.meta.items() if k not in ("format", "tick_hz")}}
    return out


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
    n = int(math.floor(s[-1] / speed * tick_hz)) + 1
    at = np.minimum(np.arange(n) * speed / tick_hz, s[-1])
    if at[-1] < s[-1]:
        at = np.append(at, s[-1])
    return np.stack([np.interp(at, s, points[:, 0]), np.interp(at, s, points[:, 1])], axis=1)


def validation_path(boundary, speed_deg_s: float = 5.0, tick_hz: float = 10.0, levels=LEVELS) -> np.ndarray:
    """One continuous roll-pitch path: out from the home pose to the innermost level set,
    round each level set in turn (stepping out to the next at the same bearing), and back
    to the home pose; at ``speed_deg_s`` along the path. Shape (N, 2), degrees."""
    if not (math.isfinite(speed_deg_s) and speed_deg_s > 0):
        raise ProfileError(f"validation path speed must be positive (deg/s), got {speed_deg_s!r}")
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


def boat_sea_and_hull(*, sea_state: int | None = 4, spectrum: str = "jonswap", seed: int = 1,
                      significant_height_m: float | None = None, peak_period_s: float | None = None,
                      wind_speed_mps: float | None = None, direction_deg: float = 0.0, spread: float | None = 2.0,
                      domain_m: float = 400.0, n: int = 128, length_m: float = 5.0, beam_m: float = 2.0,
                      heading_deg: float = 0.0, speed_mps: float = 1.0):
    """The sea and hull of a boat profile, and the parameters that made them (its provenance).
    A sea-state code fills in the spectrum's parameters not given explicitly."""
    from . import waves

    preset = waves.sea_state(sea_state) if sea_state is not None else {}
    hs = significant_height_m if significant_height_m is not None else preset.get("significant_height_m")
    tp = peak_period_s if peak_period_s is not None else preset.get("peak_period_s")
    wind = wind_speed_mps if wind_speed_mps is not None else preset.get("wind_speed_mps")
    sea = waves.sea(spectrum, domain_m=domain_m, n=n, seed=seed, direction_deg=direction_deg,
                    significant_height_m=hs, peak_period_s=tp, wind_speed_mps=wind, spread=spread)
    # The hull starts in the middle of the (periodic) domain.
    hull = waves.Hull(length_m=length_m, beam_m=beam_m, heading_deg=heading_deg, speed_mps=speed_mps,
                      start_m=(domain_m / 2, domain_m / 2))
    params = {"seed": seed, "sea_state": sea_state, "spectrum": spectrum, "significant_height_m": hs,
              "peak_period_s": tp, "wind_speed_mps": wind, "direction_deg": direction_deg, "spread": spread,
              "domain_m": domain_m, "n": n, "length_m": length_m, "beam_m": beam_m, "heading_deg": heading_deg,
              "speed_mps": speed_mps}
    return sea, hull, params


BOAT_PARAMETERS = ("sea_state", "spectrum", "seed", "significant_height_m", "peak_period_s", "wind_speed_mps",
                   "direction_deg", "spread", "domain_m", "n", "length_m", "beam_m", "heading_deg", "speed_mps")


def boat_profile(*, duration_s: float = 120.0, tick_hz: float = 10.0, **sea_and_hull) -> Profile:
    """Boat motion on a simulated sea (paper Fig. 8); parameters of :func:`boat_sea_and_hull`.
    Deterministic for a seed."""
    from . import waves

    if not (math.isfinite(duration_s) and duration_s > 0):
        raise ProfileError(f"duration must be positive seconds, got {duration_s!r}")
    sea, hull, params = boat_sea_and_hull(**sea_and_hull)
    t = np.arange(int(math.floor(duration_s * tick_hz)) + 1) / tick_hz
    m = waves.boat_motion(sea, hull, t)
    meta = {"generator": "boat", "tick_hz": tick_hz, "duration_s": duration_s, **params}
    return Profile(t, m["roll_deg"], m["pitch_deg"], m["heave_m"], meta)


def profile_from_spec(name: str, spec: dict, rig) -> Profile:
    """The profile that a ``profiles:`` entry of the config describes (before fitting)."""
    spec = dict(spec)
    generator = spec.pop("generator")
    spec.pop("fit", None)
    where = f"config key 'profiles.{name}'"
    allowed = {"validation": {"speed_deg_s"}, "boat": {"duration_s", *BOAT_PARAMETERS},
               "import": {"source"}}[generator]
    unknown = set(spec) - allowed
    if unknown:
        raise ProfileError(f"{where}: unknown key(s) {', '.join(sorted(unknown))} for generator {generator} "
                           f"(known: {', '.join(sorted(allowed))})")
    try:
        if generator == "validation":
            return validation_profile(rig, tick_hz=rig.tick_hz, **spec)
        if generator == "boat":
            return boat_profile(tick_hz=rig.tick_hz, **spec)
        if "source" not in spec:
            raise ProfileError(f"{where}: an import needs 'source', the CSV to import")
        return import_profile(spec["source"], rig.tick_hz)
    except TypeError as err:
        raise ProfileError(f"{where}: {err}") from None
