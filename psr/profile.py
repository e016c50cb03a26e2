"""The profile: what the rig is asked to do, and its one file format (docs/motion.md).

A profile is a time series of roll, pitch (degrees) and heave (metres) at the rig's
tick rate, with its provenance. CSV: ``# key: value`` header lines first (psr.files'
format: one line of JSON each), then the columns ``t_s,roll_deg,pitch_deg,heave_m``
(more columns may follow). Imports read any CSV of named columns with units in their
names. The generators are in :mod:`psr.motion`.
"""

from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .files import KEY, FileError, atomic_write, header_lines, parse_header, parse_header_line, read_regular
from .plain_numbers import PLAIN_BLOCK, exact_float_options, plain_body  # noqa: F401 (re-exported)
from .quoting import json_safe
from .validation import finite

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


def write_profile(profile: Profile, path, inputs=()) -> None:
    """Write ``profile`` atomically (:func:`psr.files.atomic_write`): a failed write
    leaves nothing behind. Header values are one line of JSON each, so no text in the
    provenance can reach the file as anything but data."""
    meta = {"format": FORMAT, **json_safe(profile.meta)}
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
# Only the names docs/motion.md gives: ``z`` is no alias of heave (a tool's ``z_m`` is
# usually an absolute height, which read as heave would lift the platform by it).
_ALIASES = {"t": ("t", "time"), "roll": ("roll",), "pitch": ("pitch",), "heave": ("heave",)}

#: A plain decimal number: no underscores, no hex, no words (``nan``, ``inf``).
_PLAIN_NUMBER = r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?"
_PLAIN = re.compile(_PLAIN_NUMBER + r"\Z")
#: Sample times must lie on the tick grid to within this fraction of a tick.
TIME_TOLERANCE = 1e-3
#: Values no motion has: beyond them a file is refused (they would only overflow).
MAX_TIME_S = 1e7
MAX_ANGLE_DEG = 360.0
MAX_HEAVE_M = 1000.0
#: An imported heave is relative to the home height: one whose mean lies further from 0
#: than both this and :data:`HEAVE_OFFSET_FRACTION` of its own peak-to-peak swing is an
#: absolute height (refused). A relative record's mean sits near 0 (a sea's heave about
#: its mean level: within a tenth of its swing over a record of a few waves); 0.6 +- 0.45 m
#: (mean 0.6, more than half its 0.9 m swing) is a height with a 0.6 m offset in it.
HEAVE_OFFSET_M = 0.05
HEAVE_OFFSET_FRACTION = 0.5
#: A profile-like file larger than this is refused unread.
MAX_FILE_BYTES = 512 * 2**20


#: A profile (generated, imported or resampled) has at most this many samples.
MAX_PROFILE_SAMPLES = 1_000_000
#: The fastest tick rate, Hz: a rate lies in (0, MAX_TICK_HZ] (the schema's ``rig.tick_hz``).
MAX_TICK_HZ = 1000.0
#: That range as messages give it.
TICK_RANGE = f"(0, {MAX_TICK_HZ:g}] Hz"


def check_tick_hz(tick_hz, what: str = "tick rate") -> float:
    """``tick_hz`` as a float, if a finite rate in (0, MAX_TICK_HZ] Hz (the schema's ``rig.tick_hz``)."""
    if isinstance(tick_hz, bool) or not isinstance(tick_hz, (int, float, np.floating, np.integer)) \
            or not finite(tick_hz) or not 0 < tick_hz <= MAX_TICK_HZ:
        raise ProfileError(f"{what} must be a finite number in {TICK_RANGE}, got {tick_hz!r}")
    return float(tick_hz)


def floor_or_inf(x: float) -> float:
    """``math.floor`` of a sample count that may have overflowed to infinity (or be NaN),
    which :func:`check_samples` then refuses instead of an OverflowError."""
    return math.floor(x) if math.isfinite(x) else math.inf


def check_samples(n: float, what: str) -> int:
    """Refuse a profile of more than MAX_PROFILE_SAMPLES samples before allocating it."""
    most = MAX_PROFILE_SAMPLES
    if not n <= most:
        shown = f"{n:,.0f}" if math.isfinite(n) else "too many"
        raise ProfileError(f"{what} is {shown} samples; at most {most:,}")
    return int(n)


#: One run of a generator, of a profile's fit to the rig or of an export may take this
#: long (CPU seconds, estimated from the samples): a longer one is refused before it
#: starts, naming the option that sets its length (docs/motion.md, "Bounds").
MAX_RUN_S = 30.0
#: CPU seconds per sample, measured by benchmarks/bench_endurance.py: the plan (the
#: exact inverse along the series, compiled, and every safety check: psr check, export,
#: and the fit of every profile psr makes; 8-11 us measured, 1 ms before the compiled
#: series), and the boat generator's sea surface under the hull at its default 128 x 128
#: modes. At 20 us a plan of MAX_PROFILE_SAMPLES is within MAX_RUN_S.
PLAN_S_PER_SAMPLE = 2.0e-5
BOAT_S_PER_SAMPLE = 1.2e-3
#: The modes per side BOAT_S_PER_SAMPLE was measured at.
BOAT_MODES_MEASURED = 128


def boat_s_per_sample(n_modes: int) -> float:
    """The boat generator's CPU seconds a sample on a grid of ``n_modes`` x ``n_modes``
    modes: the surface under the hull sums every mode at every sample, so the cost grows
    as n^2 (512 modes per side cost 16 times 128's); never below the measured one."""
    return BOAT_S_PER_SAMPLE * max(1.0, (n_modes / BOAT_MODES_MEASURED) ** 2)


def _minutes(seconds: float) -> str:
    return f"{seconds:.0f} s" if seconds < 120 else f"{seconds / 60:.0f} min" if seconds < 7200 \
        else f"{seconds / 3600:.1f} h"


def run_problem(n: float, per_sample_s: float, tick_hz: float, what: str) -> str | None:
    """Why a run over ``n`` samples at ``per_sample_s`` each (generating, fitting,
    exporting) is refused before it starts, or None: its estimate above MAX_RUN_S. The
    text gives the estimate and the most samples (and seconds at ``tick_hz``) allowed."""
    if not n * per_sample_s > MAX_RUN_S:
        return None
    most = int(MAX_RUN_S / per_sample_s)
    return (f"{n:,.0f} samples, about {_minutes(n * per_sample_s)} to {what} "
            f"({per_sample_s * 1e3:.2g} ms a sample); psr runs at most {MAX_RUN_S:g} s of that: "
            f"{most:,} samples ({(most - 1) / tick_hz:,.0f} s at {tick_hz:g} Hz)")


def check_run(n: float, per_sample_s: float, tick_hz: float, what: str, where: str, fix: str) -> None:
    """:func:`run_problem` as a :class:`ProfileError`: ``where`` names the input, ``fix``
    the option to change."""
    problem = run_problem(n, per_sample_s, tick_hz, what)
    if problem:
        raise ProfileError(f"{where} {problem}: {fix}")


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
    """The ``# key: value`` lines at the top (:func:`psr.files.parse_header`): meta,
    index of the first line after them. A key given twice, or a value psr reads of the
    wrong kind, is refused naming its line."""
    try:
        meta, k = parse_header(lines, "#", str(path))
    except FileError as err:
        raise ProfileError(str(err)) from None
    lines_of = {}
    for n in range(k):
        item = parse_header_line(lines[n], "#")
        if item is not None:
            lines_of[item[0]] = n + 1
    for key, value in meta.items():
        where = f"{path}, line {lines_of[key]}: header key {key!r}"
        if key == "tick_hz":
            # validation.finite: math.isfinite of a 400-digit integer overflows
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not finite(value) \
                    or not 0 < value <= MAX_TICK_HZ:
                shown = repr(value) if len(repr(value)) < 40 else repr(value)[:37] + "..."
                raise ProfileError(f"{where} must be a finite number in {TICK_RANGE}, got {shown}")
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
    return meta, k


def read_table(path: Path, arrays: bool = False, plain: bool = True):
    """Header, column names and numeric rows of a profile-like CSV (a profile, an import,
    an IMU log): ``(meta, columns, [(line number, values), ...])``; with ``arrays``,
    ``(meta, columns, line numbers (N,), values (N, columns))``, without a list a row.

    Lines of plain numbers (as psr writes them) are read all at once (:func:`plain_body`)
    or by one match and a split, a tenth of the time of the cell-by-cell reader that
    reads every other line; ``plain=False`` reads every line cell by cell (the same
    values or the same refusal: a test compares the two)."""
    path = Path(path)
    try:
        text = read_regular(path, MAX_FILE_BYTES, "profile").decode("utf-8-sig")  # a BOM is not a column name
    except FileError as err:
        raise ProfileError(str(err)) from None
    except UnicodeDecodeError:
        raise ProfileError(f"{path}: not a text file (UTF-8)") from None
    fast = _plain_file(path, text, arrays) if plain else None
    if fast is not None:
        return fast
    # lines end at a newline only (CRLF too): splitlines() would also break at form feeds
    # and U+2028, and every line number after one would be wrong
    lines = [line[:-1] if line.endswith("\r") else line for line in text.split("\n")]
    if lines and lines[-1] == "":
        lines.pop()
    for number, line in enumerate(lines, start=1):
        if "\r" in line:  # CR-only line ends (old Mac): the whole file would be one line
            raise ProfileError(f"{path}, line {number}: a carriage return inside the line (CR-only line ends?): "
                               "save the file with LF or CRLF line ends")
    meta, k = _header(path, lines)
    if k == len(lines):
        raise ProfileError(f"{path}: no header row of column names")
    header = _column_names(path, k + 1, lines[k])
    rows, most = [], MAX_PROFILE_SAMPLES
    # A line of plain numbers, as psr writes them, is read by one match and a split: the
    # cells, values and checks of the reader below (which reads every other line, and
    # names what is wrong), a tenth of its time
    row = _plain_row(len(header)) if plain else re.compile(r"(?!)")  # (?!): matches no line
    for number, line in enumerate(lines[k + 1:], start=k + 2):
        if row.match(line):
            values = list(map(float, line.split(",")))
            if all(map(math.isfinite, values)):
                rows.append((number, values))
                if len(rows) > most:
                    raise ProfileError(f"{path}: more than {most:,} samples")
                continue
        if not line.strip():
            continue
        cells = _cells(path, number, line)
        if len(cells) != len(header):
            raise ProfileError(f"{path}, line {number}: {len(cells)} cells for {len(header)} columns")
        rows.append((number, [_number(cell, f"{path}, line {number}, column {name!r}")
                              for name, cell in zip(header, cells)]))
        if len(rows) > most:
            raise ProfileError(f"{path}: more than {most:,} samples")
    if not rows:
        raise ProfileError(f"{path}: no samples")
    if arrays:
        return meta, header, np.array([n for n, _ in rows]), np.array([v for _, v in rows])
    return meta, header, rows


def _column_names(path, number: int, line: str) -> list[str]:
    """The column row (line ``number``): named columns, no name twice (in any case)."""
    header = [c.strip() for c in _cells(path, number, line)]
    seen = {}
    for col, name in enumerate(header, start=1):
        if not name:
            raise ProfileError(f"{path}, line {number}, column {col}: the column has no name")
        if name.lower() in seen:
            raise ProfileError(f"{path}, line {number}, column {col}: column name {name!r} is given twice "
                               f"(first as column {seen[name.lower()]})")
        seen[name.lower()] = col
    return header


def _plain_file(path, text: str, arrays: bool):
    """:func:`read_table` of a file whose body is plain numbers, as psr writes them,
    without a Python string a line or a float a cell (a million samples in about 100 MB,
    not 700); None for any other file (CR in it, a body that is not plain), which the
    line-by-line reader then reads, naming the line at fault."""
    if "\r" in text:
        return None
    head, at = [], 0  # the header lines and the column row, the body left as one text
    while at < len(text):
        end = text.find("\n", at)
        end = len(text) if end < 0 else end
        head.append(text[at:end])
        at = end + 1
        if not (head[-1].startswith("#") or not head[-1].strip()):
            break
    meta, k = _header(path, head)
    if k != len(head) - 1 or at >= len(text):
        return None
    header = _column_names(path, k + 1, head[k])
    body = plain_body(text[at:-1] if text.endswith("\n") else text[at:], len(header), MAX_PROFILE_SAMPLES)
    if body is None:
        return None
    numbers = np.arange(k + 2, k + 2 + len(body))
    if arrays:
        return meta, header, numbers, body
    return meta, header, list(zip(numbers.tolist(), body.tolist()))


def _plain_row(columns: int) -> re.Pattern:
    """A line of ``columns`` plain numbers, comma-separated, without spaces or quotes."""
    return re.compile(",".join([_PLAIN_NUMBER] * columns) + r"\Z")


def _cells(path, number: int, line: str) -> list[str]:
    try:
        return next(csv.reader([line]))
    except csv.Error as err:
        raise ProfileError(f"{path}, line {number}: not a CSV line ({err})") from None


def column(header, quantity, meta_units, path):
    """Index and unit factor of ``quantity``'s column, from its name (``roll_rad``) or a
    ``# units:`` header line (``# units: {"roll": "rad"}``). Two columns for one
    quantity are refused."""
    found, unknown = [], []
    for idx, name in enumerate(header):
        low = name.lower()
        for alias in _ALIASES[quantity]:
            if low == alias or low.startswith(alias + "_"):
                unit = low[len(alias) + 1:] if low != alias else meta_units.get(quantity)
                if low != alias and unit not in _UNITS[quantity]:
                    # roll_rate_deg_s is another column (kept as extra), not roll in unit 'rate_deg_s'
                    unknown.append((name, unit))
                    continue
                if low != alias and quantity in meta_units and meta_units[quantity] != unit:
                    raise ProfileError(f"{path}: column {name!r} says {unit!r}, the '# units:' header says "
                                       f"{meta_units[quantity]!r} for {quantity}: keep one")
                if unit is None:
                    names = [f"'{quantity}_{u}'" for u in _UNITS[quantity]]
                    raise ProfileError(f"{path}: column {name!r} states no unit: name it "
                                       f"{', '.join(names[:-1])} or {names[-1]}, or give a '# units:' "
                                       f"header line (# units: {{\"{quantity}\": \"{next(iter(_UNITS[quantity]))}\"}})")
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
    near = (f"; column {unknown[0][0]!r} has an unknown unit {unknown[0][1]!r} (kept as another column)"
            if unknown else "")
    raise ProfileError(f"{path}: missing column for {quantity} (one of "
                       f"{', '.join(a + '_' + u for a in _ALIASES[quantity][:1] for u in _UNITS[quantity])}){near}")


def _read(path) -> tuple[Profile, list[int], str, str]:
    """A profile-like CSV as it is: times strictly increasing, nothing else about them
    checked. Returns the profile, the file's line number of each sample and the time
    and heave columns' names."""
    path = Path(path)
    meta, header, numbers, data = read_table(path, arrays=True)
    units = meta.get("units") if isinstance(meta.get("units"), dict) else {}
    if meta.get("format") == FORMAT:
        # psr's own columns carry their units; a '# units:' line in one is an import's
        # source's, copied by psr before it kept it as source_units: not these columns'
        units = {}
    idx = {q: column(header, q, units, path) for q in ("t", "roll", "pitch", "heave")}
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
    for name, values, bound, unit in (("time", t, MAX_TIME_S, "s"), ("roll", profile.roll_deg, MAX_ANGLE_DEG, "deg"),
                                      ("pitch", profile.pitch_deg, MAX_ANGLE_DEG, "deg"),
                                      ("heave", profile.heave_m, MAX_HEAVE_M, "m")):
        out = np.nonzero(~(np.abs(values) <= bound))[0]
        if out.size:
            k = int(out[0])
            raise ProfileError(f"{path}, line {numbers[k]}: {name} {values[k]:g} {unit} is beyond any motion "
                               f"(|{name}| at most {bound:g} {unit})")
    return profile, numbers, tname, header[idx["heave"][0]]


def _rate_found(t: np.ndarray) -> str:
    if len(t) < 2:
        return "a single sample"
    step = float(np.median(np.diff(t)))
    spread = float(np.max(np.diff(t)) - np.min(np.diff(t)))
    even = "" if spread <= TIME_TOLERANCE * step else f", unevenly ({np.min(np.diff(t)):g} to {np.max(np.diff(t)):g} s)"
    return f"{1.0 / step:.6g} Hz (samples {step:g} s apart{even})"


def check_timing(t: np.ndarray, tick_hz: float, where: str = "profile", numbers=None, tname: str = "t_s",
                 expected_by: str = "the rig ticks at", from_zero: bool = False) -> None:
    """Sample times on the ``tick_hz`` grid from the first sample, to within
    TIME_TOLERANCE of a tick; else :class:`ProfileError` naming the line and the rate
    found. With ``from_zero`` (a profile psr reads to run) the first sample must be at
    t = 0 too: replay and export match sample k to tick k, so a shifted start would be
    silently dropped."""
    t = np.asarray(t, float)
    if from_zero and len(t) and abs(t[0]) * tick_hz > TIME_TOLERANCE:
        line = f", line {numbers[0]}, column {tname!r}" if numbers is not None else ", sample 0"
        raise ProfileError(f"{where}{line}: the first sample is at {t[0]:g} s, a profile starts at t = 0 "
                           "(psr profile import starts a record's times at 0)")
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
    profile, numbers, tname, _ = _read(path)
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
        if not 0 < rate <= MAX_TICK_HZ:
            raise ProfileError(f"{path}: the profile is at {_rate_found(profile.t_s)}: a tick rate must lie in "
                               f"{TICK_RANGE}")
    check_timing(profile.t_s, rate, str(path), numbers, tname, by, from_zero=True)
    return profile


def resample(profile: Profile, tick_hz: float, where: str = "the profile") -> Profile:
    """The profile at ``tick_hz`` from its first sample, by linear interpolation."""
    tick_hz = check_tick_hz(tick_hz)
    span = float(profile.t_s[-1] - profile.t_s[0])
    n = check_samples(floor_or_inf(span * tick_hz + 1e-9) + 1,
                      f"{where}: resampled at {tick_hz:g} Hz, its {span:g} s")
    check_run(n, PLAN_S_PER_SAMPLE, tick_hz, "fit to the rig",
              f"{where}: resampled at {tick_hz:g} Hz, its {span:g} s are",
              "resample a shorter span or at a lower tick rate")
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
    raw, numbers, tname, hname = _read(path)
    _check_relative_heave(raw, path, hname)
    declared = raw.meta.get("tick_hz")
    if declared is not None and not resample and abs(declared - tick_hz) > 1e-9 * tick_hz:
        raise ProfileError(f"{path}: its '# tick_hz' header says {declared:g} Hz, the rig ticks at {tick_hz:g} Hz; "
                           "resample it (--resample)")
    if resample:
        out = _resample(raw, tick_hz, str(path))
    else:
        check_timing(raw.t_s, tick_hz, str(path), numbers, tname)
        check_run(len(raw), PLAN_S_PER_SAMPLE, tick_hz, "fit to the rig", f"{path}: the profile is",
                  "split it into shorter profiles")  # the fit's own bound, naming the file
        out = Profile(raw.t_s - raw.t_s[0], raw.roll_deg, raw.pitch_deg, raw.heave_m, dict(raw.meta), raw.extra)
    # the source's '# units:' described its columns; the written ones are t_s, roll_deg,
    # ... and a units line beside them would contradict them (psr refused its own file)
    kept = {("source_units" if k == "units" else k): v for k, v in raw.meta.items()
            if k not in ("format", "tick_hz", "generator", "source")}
    out.meta = {"generator": "import", "source": str(path), "tick_hz": tick_hz, "resampled": bool(resample),
                "source_samples": len(raw), **kept}
    return out


def _check_relative_heave(profile: Profile, path, name: str) -> None:
    """Refuse a heave column that is an absolute height (its mean further from 0 than
    HEAVE_OFFSET_M and than HEAVE_OFFSET_FRACTION of its swing): heave is relative to
    the home height."""
    h = profile.heave_m
    mean, swing = float(np.mean(h)), float(np.ptp(h))
    if abs(mean) > max(HEAVE_OFFSET_M, HEAVE_OFFSET_FRACTION * swing):
        raise ProfileError(f"{path}: column {name!r} has mean {mean:.3g} m, more than {HEAVE_OFFSET_M * 100:g} cm "
                           f"and than {HEAVE_OFFSET_FRACTION:g} of its {swing:.3g} m swing from 0: an absolute "
                           "height, not heave; heave is relative to the rig's home height: "
                           "subtract that height (or the column's mean) first")
