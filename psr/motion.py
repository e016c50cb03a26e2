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
import re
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
        """The sample rate: the ``tick_hz`` of its metadata, else the rate its times show
        (:func:`read_profile` has checked that they agree), else 10 Hz."""
        if "tick_hz" in self.meta:
            return float(self.meta["tick_hz"])
        if len(self.t_s) > 1 and self.t_s[-1] > self.t_s[0]:
            return float((len(self.t_s) - 1) / (self.t_s[-1] - self.t_s[0]))
        return 10.0

    def scaled(self, factor: float) -> "Profile":
        """Roll, pitch and heave multiplied by ``factor`` (about level and heave 0)."""
        meta = dict(self.meta, scaled_by=factor)
        return Profile(self.t_s.copy(), self.roll_deg * factor, self.pitch_deg * factor, self.heave_m * factor,
                       meta, dict(self.extra))


def _finite_or_none(value):
    """Provenance with every non-finite number as null (JSON has no NaN or infinity: a
    calm sea's peak period is infinite)."""
    if isinstance(value, dict):
        return {k: _finite_or_none(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite_or_none(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def write_profile(profile: Profile, path, inputs=()) -> None:
    """Write ``profile`` atomically (:func:`psr.files.atomic_write`): a failed write
    leaves nothing behind. Header values are one line of JSON each, so no text in the
    provenance can reach the file as anything but data."""
    meta = {"format": FORMAT, **_finite_or_none(profile.meta)}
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

#: A plain decimal number: no underscores, no hex, no words (``nan``, ``inf``).
_PLAIN = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?\Z")
#: Sample times must lie on the tick grid to within this fraction of a tick.
TIME_TOLERANCE = 1e-3
#: A profile-like file larger than this is refused unread.
MAX_FILE_BYTES = 512 * 2**20


def _max_samples() -> int:
    from .config import MAX_PROFILE_SAMPLES

    return MAX_PROFILE_SAMPLES


def check_tick_hz(tick_hz, what: str = "tick rate") -> float:
    """``tick_hz`` as a float, if a finite rate in (0, 1000] Hz (the schema's ``rig.tick_hz``)."""
    if isinstance(tick_hz, bool) or not isinstance(tick_hz, (int, float, np.floating, np.integer)) \
            or not math.isfinite(tick_hz) or not 0 < tick_hz <= 1000:
        raise ProfileError(f"{what} must be a finite number in (0, 1000] Hz, got {tick_hz!r}")
    return float(tick_hz)


def check_samples(n: float, what: str) -> int:
    """Refuse a profile of more than MAX_PROFILE_SAMPLES samples before allocating it."""
    most = _max_samples()
    if not n <= most:
        raise ProfileError(f"{what} is {n:,.0f} samples; at most {most:,}")
    return int(n)


def _number(cell: str, where: str) -> float:
    text = cell.strip()
    if _PLAIN.match(text):
        v = float(text)
        if not math.isfinite(v):
            raise ProfileError(f"{where}: {text!r} is not a finite number")
        return v
    try:
        v = float(text)
    except ValueError:
        raise ProfileError(f"{where}: {text!r} is not a number") from None
    if not math.isfinite(v):
        raise ProfileError(f"{where}: {text!r} is not a finite number")
    raise ProfileError(f"{where}: {text!r} is not a plain decimal number (digits, '.', 'e' only)")


def _header(path: Path, lines: list[str]) -> tuple[dict, int]:
    """The ``# key: value`` lines at the top (psr.files' format): meta, index of the
    first line after them. A key given twice, or a value psr reads of the wrong kind, is
    refused naming its line."""
    from .files import parse_header_line

    meta, k = {}, 0
    while k < len(lines) and (lines[k].startswith("#") or not lines[k].strip()):
        item = parse_header_line(lines[k], "#")
        if item is not None:
            key, value = item
            where = f"{path}, line {k + 1}: header key {key!r}"
            if key in meta:
                raise ProfileError(f"{where} is given twice")
            if key == "tick_hz":
                if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
                        or not 0 < value <= 1000:
                    raise ProfileError(f"{where} must be a finite number in (0, 1000] Hz, got {value!r}")
            elif key == "units":
                if not isinstance(value, dict) or not all(isinstance(u, str) for u in value.values()):
                    raise ProfileError(f"{where} must be a JSON mapping of quantity to unit "
                                       f'(e.g. {{"t": "s", "roll": "deg"}}), got {value!r}')
                unknown = set(value) - set(_UNITS)
                if unknown:
                    raise ProfileError(f"{where}: unknown quantity {sorted(unknown)[0]!r} "
                                       f"(one of {', '.join(_UNITS)})")
            elif key == "format" and not isinstance(value, str):
                raise ProfileError(f"{where} must be a text, got {value!r}")
            meta[key] = value
        k += 1
    return meta, k


def _parse(path: Path):
    """Header lines, column names and numeric rows of a profile-like CSV, with line numbers."""
    try:
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            raise ProfileError(f"{path}: {size:,} bytes is too large (at most {MAX_FILE_BYTES:,})")
        text = path.read_text(encoding="utf-8")
    except IsADirectoryError:
        raise ProfileError(f"{path}: cannot read: it is a directory") from None
    except OSError as err:
        raise ProfileError(f"{path}: cannot read: {err.strerror}") from None
    except UnicodeDecodeError:
        raise ProfileError(f"{path}: not a text file (UTF-8)") from None
    lines = text.splitlines()
    meta, k = _header(path, lines)
    if k == len(lines):
        raise ProfileError(f"{path}: no header row of column names")
    header = [c.strip() for c in next(csv.reader([lines[k]]))]
    seen = {}
    for col, name in enumerate(header, start=1):
        if not name:
            raise ProfileError(f"{path}, line {k + 1}, column {col}: the column has no name")
        if name.lower() in seen:
            raise ProfileError(f"{path}, line {k + 1}, column {col}: column name {name!r} is given twice "
                               f"(first as column {seen[name.lower()]})")
        seen[name.lower()] = col
    rows, most = [], _max_samples()
    for number, line in enumerate(lines[k + 1:], start=k + 2):
        if not line.strip():
            continue
        cells = next(csv.reader([line]))
        if len(cells) != len(header):
            raise ProfileError(f"{path}, line {number}: {len(cells)} cells for {len(header)} columns")
        rows.append((number, [_number(cell, f"{path}, line {number}, column {name!r}")
                              for name, cell in zip(header, cells)]))
        if len(rows) > most:
            raise ProfileError(f"{path}: more than {most:,} samples")
    if not rows:
        raise ProfileError(f"{path}: no samples")
    return meta, header, rows


def _column(header, quantity, meta_units, path):
    """Index and unit factor of ``quantity``'s column, from its name (``roll_rad``) or a
    ``# units:`` header line (``# units: {"roll": "rad"}``). Two columns for one
    quantity are refused."""
    found = []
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
                found.append((idx, _UNITS[quantity][unit], name))
                break
    if len(found) > 1:
        raise ProfileError(f"{path}: columns {found[0][2]!r} (column {found[0][0] + 1}) and {found[1][2]!r} "
                           f"(column {found[1][0] + 1}) both give {quantity}: keep one")
    if found:
        return found[0][:2]
    raise ProfileError(f"{path}: missing column for {quantity} (one of "
                       f"{', '.join(a + '_' + u for a in _ALIASES[quantity][:1] for u in _UNITS[quantity])})")


def _read(path) -> tuple[Profile, list[int], str]:
    """A profile-like CSV as it is: times strictly increasing, nothing else about them
    checked. Returns the profile, the file's line number of each sample and the time
    column's name."""
    path = Path(path)
    meta, header, rows = _parse(path)
    units = meta.get("units") if isinstance(meta.get("units"), dict) else {}
    idx = {q: _column(header, q, units, path) for q in ("t", "roll", "pitch", "heave")}
    data = np.array([v for _, v in rows])
    numbers = [n for n, _ in rows]
    t = data[:, idx["t"][0]] * idx["t"][1]
    tname = header[idx["t"][0]]
    steps = np.diff(t)
    if np.any(steps == 0):
        k = int(np.argmax(steps == 0)) + 1
        raise ProfileError(f"{path}, line {numbers[k]}, column {tname!r}: time {t[k]:g} s is repeated")
    if np.any(steps < 0):
        k = int(np.argmax(steps < 0)) + 1
        raise ProfileError(f"{path}, line {numbers[k]}, column {tname!r}: time {t[k]:g} s goes back "
                           f"(after {t[k - 1]:g} s): times must increase")
    used = {i for i, _ in idx.values()}
    extra = {name: data[:, i] for i, name in enumerate(header) if i not in used}
    profile = Profile(t, data[:, idx["roll"][0]] * idx["roll"][1], data[:, idx["pitch"][0]] * idx["pitch"][1],
                      data[:, idx["heave"][0]] * idx["heave"][1], meta, extra)
    return profile, numbers, tname


def _rate_found(t: np.ndarray) -> str:
    if len(t) < 2:
        return "a single sample"
    step = float(np.median(np.diff(t)))
    spread = float(np.max(np.diff(t)) - np.min(np.diff(t)))
    even = "" if spread <= TIME_TOLERANCE * step else f", unevenly ({np.min(np.diff(t)):g} to {np.max(np.diff(t)):g} s)"
    return f"{1.0 / step:.6g} Hz (samples {step:g} s apart{even})"


def check_timing(t: np.ndarray, tick_hz: float, where: str = "profile", numbers=None, tname: str = "t_s",
                 expected_by: str = "the rig ticks at") -> None:
    """Sample times on the ``tick_hz`` grid from the first sample, to within
    TIME_TOLERANCE of a tick; else :class:`ProfileError` naming the line and the rate
    found."""
    t = np.asarray(t, float)
    if len(t) < 2:
        return
    k = np.arange(len(t))
    off = np.abs(t - (t[0] + k / tick_hz)) * tick_hz
    if np.all(off <= TIME_TOLERANCE):
        return
    bad = int(np.argmax(off > TIME_TOLERANCE))
    line = f", line {numbers[bad]}, column {tname!r}" if numbers is not None else f", sample {bad}"
    raise ProfileError(f"{where}{line}: time {t[bad]:g} s is off the {tick_hz:g} Hz tick grid "
                       f"(expected {t[0] + bad / tick_hz:g} s): the profile is at {_rate_found(t)}, "
                       f"{expected_by} {tick_hz:g} Hz; resample it (psr profile import --resample)")


def read_profile(path, tick_hz: float | None = None) -> Profile:
    """Read a profile file; a malformed one raises :class:`ProfileError` naming file, line and column.

    The samples must be evenly spaced at the file's ``# tick_hz`` (or, without one, at
    the rate their times show) and, where ``tick_hz`` is given, at that rate."""
    profile, numbers, tname = _read(path)
    header = profile.meta.get("tick_hz")
    if tick_hz is not None:
        tick_hz = check_tick_hz(tick_hz)
        if header is not None and abs(header - tick_hz) > 1e-9 * tick_hz:
            raise ProfileError(f"{path}: the header's tick_hz is {header:g} Hz, the rig ticks at {tick_hz:g} Hz")
    rate = tick_hz or header
    by = "the rig ticks at" if tick_hz else "its '# tick_hz' header says"
    if rate is None:
        by = "evenly spaced would be"
        if len(profile) < 2:
            raise ProfileError(f"{path}: a single sample and no '# tick_hz' header: no tick rate")
        rate = (len(profile) - 1) / (profile.t_s[-1] - profile.t_s[0])
        if not 0 < rate <= 1000:
            raise ProfileError(f"{path}: the profile is at {_rate_found(profile.t_s)}: a tick rate must lie in "
                               "(0, 1000] Hz")
    check_timing(profile.t_s, rate, str(path), numbers, tname, by)
    return profile


def resample(profile: Profile, tick_hz: float, where: str = "the profile") -> Profile:
    """The profile at ``tick_hz`` from its first sample, by linear interpolation."""
    tick_hz = check_tick_hz(tick_hz)
    span = float(profile.t_s[-1] - profile.t_s[0])
    n = check_samples(math.floor(span * tick_hz + 1e-9) + 1,
                      f"{where}: resampled at {tick_hz:g} Hz, its {span:g} s")
    t = profile.t_s[0] + np.arange(n) / tick_hz
    interp = lambda v: np.interp(t, profile.t_s, v)  # noqa: E731
    return Profile(t - t[0], interp(profile.roll_deg), interp(profile.pitch_deg), interp(profile.heave_m),
                   dict(profile.meta, tick_hz=tick_hz), {k: interp(v) for k, v in profile.extra.items()})


_resample = resample


def import_profile(path, tick_hz: float = 10.0, resample: bool = False) -> Profile:
    """A user's own CSV (named columns with units) as a profile at ``tick_hz``: its times
    must lie on that tick grid (to TIME_TOLERANCE of a tick), else it is refused naming
    the rate found; ``resample`` opts in to linear resampling to the tick rate. Times
    start at 0."""
    tick_hz = check_tick_hz(tick_hz)
    raw, numbers, tname = _read(path)
    if resample:
        out = _resample(raw, tick_hz, str(path))
    else:
        check_timing(raw.t_s, tick_hz, str(path), numbers, tname)
        out = Profile(raw.t_s - raw.t_s[0], raw.roll_deg, raw.pitch_deg, raw.heave_m, dict(raw.meta), raw.extra)
    out.meta = {"generator": "import", "source": str(path), "tick_hz": tick_hz, "resampled": bool(resample),
                "source_samples": len(raw),
                **{k: v for k, v in raw.meta.items() if k not in ("format", "tick_hz", "generator", "source")}}
    return out


def _check_parameter(generator: str, name: str, value) -> None:
    """A generator's parameter against its rule in the config schema
    (``definitions/<generator>/properties/<name>``): the same ranges for the config and
    for code; raises :class:`ProfileError` naming the parameter and its range."""
    from .config import check_value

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
    n = check_samples(math.floor(s[-1] / speed * tick_hz) + 1,
                      f"the validation path ({s[-1]:.0f} deg long) at {speed:g} deg/s and {tick_hz:g} Hz")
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


def boat_sea_and_hull(*, sea_state: int | None = 4, spectrum: str = "jonswap", seed: int = 1,
                      significant_height_m: float | None = None, peak_period_s: float | None = None,
                      wind_speed_mps: float | None = None, direction_deg: float = 0.0, spread: float | None = 2.0,
                      domain_m: float = 400.0, n: int = 128, length_m: float = 5.0, beam_m: float = 2.0,
                      heading_deg: float = 0.0, speed_mps: float = 1.0):
    """The sea and hull of a boat profile, and the parameters that made them (its provenance).
    A sea-state code fills in the spectrum's parameters not given explicitly."""
    from . import waves

    for name, value in (("sea_state", sea_state), ("spectrum", spectrum), ("seed", seed),
                        ("significant_height_m", significant_height_m), ("peak_period_s", peak_period_s),
                        ("wind_speed_mps", wind_speed_mps), ("direction_deg", direction_deg), ("spread", spread),
                        ("domain_m", domain_m), ("n", n), ("length_m", length_m), ("beam_m", beam_m),
                        ("heading_deg", heading_deg), ("speed_mps", speed_mps)):
        if value is not None or name in ("sea_state", "spread"):
            _check_parameter("boat_profile", name, value)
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

    _check_parameter("boat_profile", "duration_s", duration_s)
    tick_hz = check_tick_hz(tick_hz)
    n = check_samples(math.floor(duration_s * tick_hz) + 1, f"{duration_s:g} s at {tick_hz:g} Hz")
    sea, hull, params = boat_sea_and_hull(**sea_and_hull)
    t = np.arange(n) / tick_hz
    m = waves.boat_motion(sea, hull, t)
    meta = {"generator": "boat", "tick_hz": tick_hz, "duration_s": duration_s, **params}
    return Profile(t, m["roll_deg"], m["pitch_deg"], m["heave_m"], meta)


def profile_from_spec(name: str, spec: dict, rig) -> Profile:
    """The profile that a ``profiles:`` entry of the config describes (before fitting).
    The entry is held to the config schema's rules for its generator (the config loader
    has checked them already; a caller in code gets the same errors)."""
    from .config import _Bad, check_boat, check_value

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
        except _Bad as bad:
            raise ProfileError(f"{bad.key}: {bad.problem}") from None
        return boat_profile(tick_hz=rig.tick_hz, **spec)
    if "source" not in spec:
        raise ProfileError(f"{where}: an import needs 'source', the CSV to import")
    return import_profile(spec["source"], rig.tick_hz, resample=bool(spec.get("resample", False)))
