"""Motion files: the steps and G-code files the rig runs, written and read back
(docs/export.md).

Both carry one header, ``key: <one line of JSON>`` (``#`` lines in a steps file, ``;``
comments in G-code), and a ``sha256`` over every byte of the file except its own line.
Reading a file verifies the hash, then the header's consistency with itself and with the
body; :func:`verify` then re-measures every safety check (:mod:`psr.safety`) on the
positions read back, from the file alone or against a configured rig. Nothing here opens
a path named inside a file, builds a lookup table or sets up IPOPT.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
import warnings
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from .design import Design
from .dynamics import DynamicsError, Masses, Motor
from .files import FileError, header_lines, parse_header, parse_header_line, read_regular
from .rig import Limits, Rig
from .safety import Check, SafetyReport, check_positions, explain_quantisation
from .workspace import Constraints

STEPS_FORMAT = "psr-steps/2"
STEPS_FORMAT_V1 = "psr-steps/1"
GCODE_FORMAT = "psr-gcode/2"
STEPS_COLUMNS = ("tick", "t_s", "steps_1", "steps_2", "steps_3", "pos_1", "pos_2", "pos_3")
GCODE_TITLE = "; psr motion file (G-code for Marlin-class boards): sliders on X, Y, Z"
MAX_FILE_BYTES = 256 * 2**20  # a 10-minute file at 100 Hz is about 3 MB
MAX_TICKS = 5_000_000
_HASH = re.compile(r"[0-9a-f]{64}\Z")


class MotionFileWarning(UserWarning):
    """A motion file read in an older format whose header its hash does not cover."""


class MotionFileError(ValueError):
    """A motion file that is malformed, altered, inconsistent or made for another rig;
    the message names the file and what is wrong (line, key, tick)."""


@dataclass
class MotionFile:
    """A motion file read back: its header, the commanded positions (N, 3) in steps from
    home, and whether its hash covered the header (``verified``)."""

    path: Path
    kind: str  # "steps" or "gcode"
    header: dict
    pos: np.ndarray
    verified: bool
    warnings: list[str] = field(default_factory=list)
    gcode_settings: dict = field(default_factory=dict)  # M92, M201, M203 ... of a G-code file


# -- the header --------------------------------------------------------------------------

def header_of(rig: Rig, lead_in: int, lead_out: int, ticks: int, report: SafetyReport, source) -> dict:
    """The header values of a motion file for ``rig`` (the format and hash are added by
    the writers). ``source`` is recorded as data only: no reader opens it. Refuses a file
    with no profile ticks between the lead-in and lead-out (the reader refuses it)."""
    if int(lead_in) + int(lead_out) >= int(ticks):
        raise MotionFileError(_no_profile_ticks(f"a motion file of {source or 'a profile'}", lead_in, lead_out, ticks))
    d = rig.design
    return {
        "tick_hz": rig.tick_hz, "steps_per_m": rig.steps_per_m, "home_height_m": rig.home_height_m, "r_m": rig.r_m,
        "l_r": d.l, "d_r": d.d, "gamma_deg": d.gamma_deg, "ball_joint_limit_deg": d.ball_joint_limit_deg,
        "eq14": rig.constraints.eq14, "eq16_threshold": rig.constraints.eq16,
        "rail_travel_m": list(rig.travel_m), "motor_direction": list(rig.direction),
        "limits": _file_limits(rig.limits), "source_profile": str(source or ""), "lead_in_ticks": int(lead_in),
        "lead_out_ticks": int(lead_out), "ticks": int(ticks),
        "checks": [f"{'PASS' if c.ok else 'FAIL'} {c.name}" for c in report.checks],
        **({"masses": _plain(asdict(rig.masses)), "motor": _plain(asdict(rig.motor))}
           if rig.masses is not None and rig.motor is not None else {}),
    }


def _no_profile_ticks(path, lead_in, lead_out, n) -> str:
    return (f"{path}: no profile ticks: lead_in_ticks {int(lead_in)} and lead_out_ticks {int(lead_out)} take all "
            f"{int(n)} ticks (psr's export writes at least one profile tick between them)")


#: Limits of the export's profile error check: the file cannot be checked against them
#: (no profile), and a psr-*/2 reader before them refuses a limits key it does not know.
PROFILE_LIMITS = ("pose_tolerance_deg", "heave_tolerance_m")


def _file_limits(limits: Limits) -> dict:
    return {k: v for k, v in limits.as_dict().items() if k not in PROFILE_LIMITS}


def _plain(value):
    """Tuples as lists, for JSON."""
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def _with_hash(lines: list[str], prefix: str, at: int) -> str:
    """The file's text with ``prefix sha256: ...`` inserted as line ``at``: the hash of
    every other byte of the file."""
    text = "".join(line + "\n" for line in lines)
    digest = hashlib.sha256(text.encode()).hexdigest()
    lines = lines[:at] + [f"{prefix} sha256: {digest}"] + lines[at:]
    return "".join(line + "\n" for line in lines)


def steps_text(rig: Rig, pos: np.ndarray, header: dict) -> str:
    """The steps file (``psr-steps/2``) of positions ``pos`` (N, 3) from home."""
    pos = np.asarray(pos, np.int64)
    steps = np.diff(pos, axis=0, prepend=np.zeros((1, 3), np.int64))
    head = header_lines({"format": STEPS_FORMAT, **header})
    body = [",".join(STEPS_COLUMNS)]
    # Python ints and floats, not numpy scalars: a million ticks format in seconds, not a minute
    t_s = (np.arange(len(pos)) / rig.tick_hz).tolist()
    body += [f"{k},{t:.6f},{s[0]},{s[1]},{s[2]},{p[0]},{p[1]},{p[2]}"
             for k, (t, s, p) in enumerate(zip(t_s, steps.tolist(), pos.tolist()))]
    return _with_hash(head + body, "#", len(head))


def gcode_tick_ms(tick_hz: float) -> int:
    """A tick in whole milliseconds, as ``G4 P`` takes it; refuses a tick rate whose tick
    is not a whole number of milliseconds (the dwells would drift)."""
    ms = 1000.0 / tick_hz
    if abs(ms - round(ms)) > 1e-9 * ms:
        raise MotionFileError(f"G-code needs a tick of whole milliseconds (G4 P); {tick_hz:g} Hz gives {ms:.4g} ms: "
                              "choose a tick rate that divides 1000 or export steps")
    return int(round(ms))


#: The most steps from home a G-code coordinate may be: Marlin reads it with strtof and
#: multiplies by steps per mm in 32-bit floats (24-bit significand), within a quarter
#: step up to here.
GCODE_MAX_STEPS = 2**21


def gcode_addressable(rig: Rig) -> None:
    """Refuses a rig whose every step G-code cannot name: positions are written with six
    decimals of a millimetre (within 0.01 step up to 20,000 steps per mm) and the
    firmware reads them as 32-bit floats (within the step up to :data:`GCODE_MAX_STEPS`
    from home)."""
    per_mm = rig.steps_per_m / 1000
    span = max(abs(end - rig.home_height_m) for end in rig.travel_m) * rig.steps_per_m
    if 0.5e-6 * per_mm > 0.01 or span > GCODE_MAX_STEPS:
        raise MotionFileError(
            f"G-code cannot name every step of this rig: at {rig.steps_per_m:,.0f} steps/m a step is "
            f"{1000 / rig.steps_per_m:.3g} mm and the rail travel reaches {span:,.0f} steps from home; G-code "
            f"positions have six decimals of a millimetre and the firmware reads them as 32-bit floats (to the "
            f"step within {GCODE_MAX_STEPS:,} steps, at most 20,000 steps per mm): export steps, or configure "
            "fewer steps per metre (rig.motors)")


def gcode_text(rig: Rig, pos: np.ndarray, header: dict) -> str:
    """Marlin G-code (``psr-gcode/2``): one ``G1`` per tick that lasts exactly one tick."""
    gcode_addressable(rig)
    lim = rig.limits
    per_mm = rig.steps_per_m / 1000
    dt_ms = gcode_tick_ms(rig.tick_hz)
    dt = dt_ms / 1000.0
    head = [GCODE_TITLE, "; positions in millimetres from home (step 0), one G1 per tick, F makes it last a tick"]
    head += header_lines({"format": GCODE_FORMAT, **header}, prefix=";")
    acc, feed = lim.acceleration_mps2 * 1000, lim.speed_mps * 1000
    lines = ["G21 ; millimetres", "G90 ; absolute positions",
             f"M92 X{per_mm:.12g} Y{per_mm:.12g} Z{per_mm:.12g} ; steps per mm",
             f"M201 X{acc:.12g} Y{acc:.12g} Z{acc:.12g} ; max acceleration, mm/s^2",
             f"M203 X{feed:.12g} Y{feed:.12g} Z{feed:.12g} ; max feed rate, mm/s",
             "G92 X0 Y0 Z0 ; the carriages are at home"]
    mm = np.asarray(pos, np.int64) / per_mm
    d = np.diff(mm, axis=0)
    # each tick's distance as np.linalg.norm of the tick's move gives it (the sum of the
    # squares in order, then the root; tested against it), for every tick at once, and
    # Python floats to format: a million ticks in seconds, not a minute
    dist = np.sqrt((d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]) + d[:, 2] * d[:, 2])
    feed = (dist / dt * 60).tolist()
    wait = f"G4 P{dt_ms}"
    lines += [wait if f == 0 else f"G1 X{x:.6f} Y{y:.6f} Z{z:.6f} F{f:.6f}"
              for (x, y, z), f in zip(mm[1:].tolist(), feed)]
    return _with_hash(head + lines, ";", len(head))


# -- reading back ------------------------------------------------------------------------

def _read_text(path: Path) -> str:
    try:
        data = read_regular(path, MAX_FILE_BYTES, "motion file")
    except FileError as err:
        raise MotionFileError(str(err)) from None
    try:
        return data.decode("ascii")
    except UnicodeDecodeError as err:
        raise MotionFileError(f"{path}: byte {err.start}: not an ASCII text file (psr writes ASCII only)") from None


def kind_of(path) -> str | None:
    """``"steps"`` or ``"gcode"`` for a psr motion file (by its content), else None
    (a file that cannot be read, a FIFO or a device included)."""
    try:
        head = read_regular(path, MAX_FILE_BYTES, "file", head=16384).decode("ascii", "replace")
    except FileError:
        return None
    return _kind_of_text(head)


_FORMAT_LINE = {"gcode": re.compile(r'^; *format: *"?psr-gcode/', re.M),
                "steps": re.compile(r'^# *format: *"?psr-steps/', re.M)}


def _kind_of_text(text: str) -> str | None:
    """The kind by the header's format line wherever it is among the first lines, or by
    the G-code's title: a file whose first line was edited is still told apart from a
    profile (and then refused for what it is)."""
    if text.startswith(GCODE_TITLE) or (text.startswith(";") and "psr motion file" in text.split("\n", 1)[0]):
        return "gcode"
    for kind, line in _FORMAT_LINE.items():
        if line.search(text):
            return kind
    for kind, body in _BODY_LINE.items():  # no format line at all: what the body looks like
        if body.search(text):
            return kind
    return None


_BODY_LINE = {"steps": re.compile(r"^tick,t_s,steps_1,", re.M), "gcode": re.compile(r"^(G1 X|G4 P|G21|G90|M92 )", re.M)}


def _split_hash(lines: list[str], prefix: str, path: Path) -> tuple[str | None, list[str]]:
    found = [k for k, line in enumerate(lines) if line.startswith(f"{prefix} sha256:")]
    if len(found) > 1:
        raise MotionFileError(f"{path}, line {found[1] + 1}: a second sha256 line")
    if not found:
        return None, lines
    k = found[0]
    after = next((line for line in lines[k + 1:] if line.strip()), prefix)  # a blank line hides nothing after it
    if not (k > 0 and lines[k - 1].startswith(prefix) and k + 1 < len(lines) and not after.startswith(prefix)):
        raise MotionFileError(f"{path}, line {k + 1}: the sha256 line is not where psr writes it "
                              "(the last line of the header)")
    value = lines[k][len(prefix) + len(" sha256:"):].strip().strip('"')
    return value, lines[:k] + lines[k + 1:]


def read(path) -> MotionFile:
    """Read a steps or G-code motion file and verify what it says about itself: the hash,
    the header's values and their consistency with the body. Raises
    :class:`MotionFileError` naming the first thing wrong; a ``psr-steps/1`` file (whose
    hash covers only the body) is read with a warning that its header is unverified."""
    path = Path(path)
    text = _read_text(path)
    if not text.endswith("\n"):
        raise MotionFileError(f"{path}: the last line is cut off (no newline at the end)")
    if "\r" in text:
        raise MotionFileError(f"{path}: carriage return inside the file (psr writes plain newlines)")
    bad = _CONTROL.search(text)
    if bad:  # raw ESC or NUL in a header reaches a terminal or a C string as it is
        raise MotionFileError(f"{path}, line {text.count(chr(10), 0, bad.start()) + 1}: a control character "
                              f"(byte 0x{ord(bad.group()):02x}): psr writes none (header values are JSON-escaped)")
    head_end = 0
    for _ in range(64):  # the format line is looked for in the first 64 lines (_kind_of_text)
        nl = text.find("\n", head_end)
        if nl < 0:
            break
        head_end = nl + 1
    kind = _kind_of_text(text[:head_end])
    if kind == "gcode":
        return _read_gcode(path, text[:-1].split("\n"))
    if kind is None and not text.startswith("#"):
        raise MotionFileError(f"{path}: not a psr motion file: no '# format: \"{STEPS_FORMAT}\"' or "
                              f"'; format: \"{GCODE_FORMAT}\"' header line")
    # A steps file is not split into a list of lines (a million ticks would take a
    # million strings): its body is read as bytes, block by block (_steps_body).
    return _read_steps(path, text)


_CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f]")  # a tab is left to the readers (a G-code word's space)


def _header(path, lines, prefix) -> tuple[dict, int]:
    try:
        header, k = parse_header(lines, prefix, str(path))
    except FileError as err:
        raise MotionFileError(str(err)) from None
    # psr-*/2 writes every value as JSON: text that is not is no value of ours (a /1
    # file wrote its strings bare)
    for n in range(k if header.get("format") in (STEPS_FORMAT, GCODE_FORMAT) else 0):
        item = parse_header_line(lines[n], prefix)
        if item is not None and item[0] in _KEYS_V2:  # another key is refused as not ours
            try:
                json.loads(lines[n].split(":", 1)[1], parse_constant=_no_constant)
            except (ValueError, RecursionError):
                raise MotionFileError(f"{path}, line {n + 1}: header key {item[0]!r}: its value is not "
                                      "JSON (psr writes one line of JSON per key)") from None
    return header, k


def _no_constant(name):
    raise ValueError(f"{name} is not JSON")


def _steps_lines(text: str) -> tuple[list[str], list[int], int]:
    """The header lines of a steps file (every leading line with ``#`` or blank), the
    offset at which each of them and the line after them starts, and the number of lines
    in the file."""
    head, offsets, at = [], [], 0
    while at < len(text):
        end = text.index("\n", at)
        line = text[at:end]
        if not (line.startswith("#") or not line.strip()):
            break
        head.append(line)
        offsets.append(at)
        at = end + 1
    offsets.append(at)
    return head, offsets, text.count("\n")


def _read_steps(path: Path, text: str) -> MotionFile:
    head, offsets, n_lines = _steps_lines(text)
    # A sha256 line anywhere (_split_hash's rules): only the header's last line may be one.
    found, at = [0] if text.startswith("# sha256:") else [], -1
    while len(found) < 2 and (at := text.find("\n# sha256:", at + 1)) >= 0:
        found.append(at + 1)
    if len(found) > 1:
        raise MotionFileError(f"{path}, line {text.count(chr(10), 0, found[1]) + 1}: a second sha256 line")
    digest, hash_at = None, None
    if found:
        k = text.count("\n", 0, found[0])
        # nothing of the header after it, a blank line between included
        if not (0 < k < len(head) and head[k - 1].startswith("#") and k + 1 < n_lines
                and not any(line.startswith("#") for line in head[k + 1:])):
            raise MotionFileError(f"{path}, line {k + 1}: the sha256 line is not where psr writes it "
                                  "(the last line of the header)")
        digest = head[k][len("# sha256:"):].strip().strip('"')
        hash_at = (offsets[k], offsets[k + 1])
        head = head[:k] + head[k + 1:]
    header, k = _header(path, head, "#")
    fmt = header.get("format")
    notes = []
    if fmt == STEPS_FORMAT:
        verified = True
        if digest is None:
            raise MotionFileError(f"{path}: no sha256 line: not a complete psr-steps/2 file")
        _require_v2(path, header)
        covered = [(0, hash_at[0]), (hash_at[1], len(text))]  # every byte but the hash line
    elif fmt == STEPS_FORMAT_V1:
        verified = False
        notes.append(f"{path}: a psr-steps/1 file: its hash covers the body only, the header is unverified")
        covered = [(offsets[-1], len(text))]  # the column row and the ticks
    else:
        raise MotionFileError(f"{path}: not a psr steps file (format {fmt!r}; expected {STEPS_FORMAT!r})")
    if digest is None or not _HASH.match(digest):
        raise MotionFileError(f"{path}: the sha256 line holds no SHA-256 ({digest!r})")
    data = memoryview(text.encode("ascii"))
    sha = hashlib.sha256()
    for a, b in covered:
        sha.update(data[a:b])
    if sha.hexdigest() != digest:
        raise MotionFileError(f"{path}: sha256 mismatch: the file was altered or cut after it was written")
    columns_at = offsets[-1]
    if columns_at >= len(text) or text[columns_at:text.index("\n", columns_at)] != ",".join(STEPS_COLUMNS):
        got = text[columns_at:text.index("\n", columns_at)] if columns_at < len(text) else "(nothing)"
        raise MotionFileError(f"{path}, line {len(offsets)}: expected the column row "
                              f"{','.join(STEPS_COLUMNS)!r}, got {got[:80]!r}")
    body_at = text.index("\n", columns_at) + 1
    del text
    n = n_lines - len(offsets)  # the ticks' lines: all but the header's, its hash line and the column row
    if n == 0:
        raise MotionFileError(f"{path}: no ticks after the column row")
    if n > MAX_TICKS:
        raise MotionFileError(f"{path}: {n} ticks, more than {MAX_TICKS}")
    first_line = len(offsets) + 1  # 1-based number of the first tick's line, with the hash line counted
    ticks, t_s, steps, pos = _steps_body(path, data[body_at:], n, first_line)
    del data
    rig = rig_from_header(header, path)
    if not np.array_equal(ticks, np.arange(n)):
        k = int(np.argmax(ticks != np.arange(n)))
        raise MotionFileError(f"{path}, line {first_line + k}: tick {ticks[k]}, expected {k}")
    del ticks
    t_expected = np.arange(n) / rig.tick_hz
    tol = 1e-6 if verified else 1e-4  # /1 wrote t_s with 4 decimals
    late = np.abs(t_s - t_expected) > tol
    if np.any(late):
        k = int(np.argmax(late))
        raise MotionFileError(f"{path}, line {first_line + k}: t_s {t_s[k]:g} s, but tick {k} at "
                              f"{rig.tick_hz:g} Hz is at {t_expected[k]:g} s")
    del t_s, t_expected, late
    for a in range(0, n, _BLOCK):  # the running sum block by block: no second (N, 3) array
        b = min(n, a + _BLOCK)
        carry = pos[a - 1] if a else np.zeros(3, np.int64)
        wrong = np.any(carry + np.cumsum(steps[a:b], axis=0) != pos[a:b], axis=1)
        if wrong.any():
            k = a + int(np.argmax(wrong))
            raise MotionFileError(f"{path}, line {first_line + k}: tick {k}: the steps do not add up to the positions")
    del steps
    _consistent(path, header, pos, verified)
    for note in notes:
        warnings.warn(note, MotionFileWarning, stacklevel=2)
    return MotionFile(path, "steps", header, pos, verified, notes)


#: Ticks read, summed and checked at a time: the memory a long file needs beyond its
#: positions stays a few tens of MB.
_BLOCK = 1 << 16

_DIGIT, _DOT, _MINUS, _COMMA, _NEWLINE = (np.uint8(ord(c)) for c in "0.-,\n")


def _steps_body(path, body: memoryview, n: int, first_line: int):
    """The ticks of a steps file's body (n lines, each ending in a newline): tick (N,),
    t_s (N,), steps and positions (N, 3) int64. Every cell is held to the rules of
    :func:`_steps_line` (the first line that breaks one raises its error), block by
    block of whole lines, in numpy; the numbers are parsed by pandas' C reader."""
    import io

    import pandas as pd

    raw = np.frombuffer(body, np.uint8)
    ends = np.flatnonzero(raw == _NEWLINE)
    ticks, t_s = np.empty(n, np.int64), np.empty(n)
    steps, pos = np.empty((n, 3), np.int64), np.empty((n, 3), np.int64)
    dtypes = {c: (float if c == 1 else np.int64) for c in range(8)}
    for a in range(0, n, _BLOCK):
        b = min(n, a + _BLOCK)
        lo, hi = (int(ends[a - 1]) + 1 if a else 0), int(ends[b - 1]) + 1
        if not _plain_cells(raw[lo:hi], b - a):  # some line breaks a rule: the first one says which
            lines = bytes(body[lo:hi]).decode("ascii").split("\n")
            for m, line in enumerate(lines[:b - a]):
                _steps_line(path, first_line + a + m, line)
            raise MotionFileError(f"{path}, line {first_line + a}: not the ticks psr writes")  # not reached
        cells = pd.read_csv(io.BytesIO(body[lo:hi]), header=None, names=range(8), dtype=dtypes, engine="c",
                            na_filter=False).to_numpy()
        ticks[a:b], t_s[a:b], steps[a:b], pos[a:b] = cells[:, 0], cells[:, 1], cells[:, 2:5], cells[:, 5:8]
    return ticks, t_s, steps, pos


def _plain_cells(raw: np.ndarray, lines: int) -> bool:
    """Whether ``lines`` tick lines (bytes, each ending in a newline) have 8 cells each,
    every one as :func:`_steps_line` requires: whole numbers without leading zeros (no
    octal, no -0) of at most 15 digits, t_s a time with 4 to 6 decimals."""
    digit = (raw >= _DIGIT) & (raw <= _DIGIT + 9)
    dot, minus = raw == _DOT, raw == _MINUS
    sep = (raw == _COMMA) | (raw == _NEWLINE)
    if not np.all(digit | dot | minus | sep):
        return False
    end = np.flatnonzero(sep)  # each cell ends at its comma or newline
    if len(end) != 8 * lines or not np.all(raw[end[7::8]] == _NEWLINE) \
            or np.count_nonzero(raw[end] == _NEWLINE) != lines:
        return False  # a line of other than 8 cells
    start = np.concatenate([[0], end[:-1] + 1])
    size = end - start
    # A '-' only first in a whole number's cell, followed by a digit 1-9 (no -0).
    at = np.flatnonzero(minus)
    cell = np.searchsorted(start, at, side="right") - 1  # the cell holding it (one inside the last cell too)
    if at.size and not (np.all(start[cell] == at) and np.all(cell % 8 != 1)
                        and np.all((raw[at + 1] > _DIGIT) & (raw[at + 1] <= _DIGIT + 9))):
        return False
    signed = np.zeros(len(start), bool)
    signed[cell] = True
    # One '.' per line, inside its t_s cell, with 1 to 10 digits before it and 4 to 6 after.
    dots = np.flatnonzero(dot)
    if len(dots) != lines or not np.array_equal(np.searchsorted(start, dots, side="right") - 1,
                                                np.arange(1, 8 * lines, 8)):
        return False  # each line's one point in its own t_s cell, not paired across lines
    integer = dots - start[1::8]
    fraction = end[1::8] - dots - 1
    if not np.all((integer >= 1) & (integer <= 10) & (fraction >= 4) & (fraction <= 6)):
        return False
    # Whole numbers of 1 to 15 digits; no leading zeros (no octal): a cell starting with 0
    # is 0 itself, a time's 0 is followed by its point.
    first = raw[start]
    whole = np.ones(len(start), bool)
    whole[1::8] = False
    digits = size - signed
    zero = first == _DIGIT
    return bool(np.all(((digits >= 1) & (digits <= 15) & (~zero | (size == 1)))[whole])
                and np.all(~zero[1::8] | (integer == 1)))


def _steps_line(path, number: int, line: str) -> None:
    """A tick line's rules, one cell at a time, raising for the first cell that breaks one."""
    cells = line.split(",")
    if len(cells) != 8:
        raise MotionFileError(f"{path}, line {number}: {len(cells)} cells, expected 8")
    for c, cell in enumerate(cells):
        if c == 1:
            if not re.fullmatch(r"(0|[1-9][0-9]{0,9})\.[0-9]{4,6}", cell):
                raise MotionFileError(f"{path}, line {number}, column t_s: {cell[:20]!r} is not a time")
        elif not re.fullmatch(r"0|-?[1-9][0-9]{0,14}", cell):  # no leading zeros: no octal
            raise MotionFileError(f"{path}, line {number}, column {STEPS_COLUMNS[c]}: "
                                  f"{cell[:20]!r} is not a whole number")


#: Keys a psr-steps/2 or psr-gcode/2 header must have beyond those of /1.
_REQUIRED_V2 = ("format", "eq14", "eq16_threshold", "source_profile", "masses", "motor")

_REQUIRED = {"tick_hz": "number", "steps_per_m": "number", "home_height_m": "number", "r_m": "number",
             "l_r": "number", "d_r": "number", "gamma_deg": "number", "ball_joint_limit_deg": "number",
             "rail_travel_m": "pair", "motor_direction": "list", "limits": "mapping", "lead_in_ticks": "count",
             "lead_out_ticks": "count", "ticks": "count", "checks": "list"}


#: Every key a psr-steps/2 or psr-gcode/2 header has: a file with another is not ours.
_KEYS_V2 = set(_REQUIRED_V2) | {"tick_hz", "steps_per_m", "home_height_m", "r_m", "l_r", "d_r", "gamma_deg",
                                "ball_joint_limit_deg", "rail_travel_m", "motor_direction", "limits",
                                "lead_in_ticks", "lead_out_ticks", "ticks", "checks"}


def _require_v2(path, header: dict) -> None:
    missing = [key for key in _REQUIRED_V2 if key not in header]
    if missing:
        raise MotionFileError(f"{path}: header key {missing[0]!r} is missing")
    unknown = sorted(set(header) - _KEYS_V2)
    if unknown:
        raise MotionFileError(f"{path}: header key {unknown[0]!r} is not one psr writes")


def _number(path, key, value) -> float:
    try:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise OverflowError
        return float(value)
    except OverflowError:  # a whole number too large for a float, or not finite
        shown = repr(value) if len(repr(value)) < 40 else repr(value)[:37] + "..."
        raise MotionFileError(f"{path}: header key {key!r}: must be a finite number, got {shown}") from None


def rig_from_header(header: dict, path="motion file") -> Rig:
    """The rig a motion file says it was made for, from its header alone."""
    for key, kind in _REQUIRED.items():
        if key not in header:
            raise MotionFileError(f"{path}: header key {key!r} is missing")
        value = header[key]
        if kind in ("number", "count"):
            _number(path, key, value)
        if kind == "count" and (value != int(value) or value < 0):
            raise MotionFileError(f"{path}: header key {key!r}: must be a whole number >= 0, got {value!r}")
        if kind == "pair" and not (isinstance(value, list) and len(value) == 2):
            raise MotionFileError(f"{path}: header key {key!r}: must be [low, high], got {value!r}")
        if kind == "list" and not isinstance(value, list):
            raise MotionFileError(f"{path}: header key {key!r}: must be a list, got {value!r}")
        if kind == "mapping" and not isinstance(value, dict):
            raise MotionFileError(f"{path}: header key {key!r}: must be a mapping, got {value!r}")
    for key in ("tick_hz", "steps_per_m", "r_m"):
        if header[key] <= 0:
            raise MotionFileError(f"{path}: header key {key!r}: must be > 0, got {header[key]!r}")
    travel = tuple(_number(path, "rail_travel_m", v) for v in header["rail_travel_m"])
    direction = header["motor_direction"]
    if len(direction) != 3 or any(v not in (1, -1) or isinstance(v, bool) for v in direction):
        raise MotionFileError(f"{path}: header key 'motor_direction': must be three of 1 or -1, got {direction!r}")
    eq14 = header.get("eq14", True)
    if not isinstance(eq14, bool):
        raise MotionFileError(f"{path}: header key 'eq14': must be true or false, got {eq14!r}")
    eq16 = header.get("eq16_threshold")
    if eq16 is not None:
        eq16 = _number(path, "eq16_threshold", eq16)
    try:
        limits = Limits(**header["limits"])
    except TypeError as err:
        raise MotionFileError(f"{path}: header key 'limits': {err}") from None
    except ValueError as err:
        raise MotionFileError(f"{path}: header key {err}") from None
    masses = motor = None
    if "masses" in header or "motor" in header:
        try:
            masses, motor = Masses(**header["masses"]), Motor(**header["motor"])
        except (KeyError, TypeError) as err:
            raise MotionFileError(f"{path}: header keys 'masses' and 'motor': {err}") from None
        except DynamicsError as err:
            raise MotionFileError(f"{path}: header: {err}") from None
    try:
        design = Design(l=header["l_r"], d=header["d_r"], gamma_deg=header["gamma_deg"],
                        ball_joint_limit_deg=header["ball_joint_limit_deg"])
        return Rig(design=design, r_m=float(header["r_m"]), travel_m=travel,
                   constraints=Constraints(eq14=eq14, eq16=eq16, ball_joint=True), tick_hz=float(header["tick_hz"]),
                   home_height_m=float(header["home_height_m"]), steps_per_m=float(header["steps_per_m"]),
                   direction=tuple(int(v) for v in direction), limits=limits, masses=masses, motor=motor)
    except ValueError as err:
        raise MotionFileError(f"{path}: header: {err}") from None


def _consistent(path, header: dict, pos: np.ndarray, verified: bool) -> None:
    n = len(pos)
    if header["ticks"] != n:
        raise MotionFileError(f"{path}: header says {header['ticks']} ticks, the body has {n}")
    lead_in, lead_out = int(header["lead_in_ticks"]), int(header["lead_out_ticks"])
    if lead_in < 1 or lead_in + lead_out > n:
        raise MotionFileError(f"{path}: header lead_in_ticks {lead_in} and lead_out_ticks {lead_out} do not fit "
                              f"{n} ticks (lead-in at least 1, both within the file)")
    if lead_in + lead_out == n:  # nothing to replay or compare: psr's export always writes the profile
        raise MotionFileError(_no_profile_ticks(path, lead_in, lead_out, n))
    if np.any(pos[0] != 0):
        raise MotionFileError(f"{path}: tick 0 is at {pos[0].tolist()} steps, not at home (0, 0, 0)")
    if np.any(pos[-1] != 0):
        raise MotionFileError(f"{path}: the last tick is at {pos[-1].tolist()} steps, not back at home")
    failed = [c for c in header["checks"] if not (isinstance(c, str) and c.startswith("PASS "))]
    if failed:
        raise MotionFileError(f"{path}: header key 'checks': {failed[0]!r}: psr never writes a file that fails a check")


#: The characters of a line a Marlin-class firmware reads: MAX_CMD_SIZE 96 less the
#: terminating NUL. It drops the rest of a longer line, so the checker refuses one
#: (a move padded past it would run without its later axes and feed).
FIRMWARE_LINE_CHARS = 95

# A number as psr writes it and as strtod/strtol (base 10) read it alike: no exponent,
# sign other than '-', hex, inf/nan, inner space or leading zero (a base-0 reader would
# take 0100 as octal).
_NUMBER = r"-?(?:0|[1-9][0-9]*)(?:\.[0-9]+)?"
_GCODE_WORD = re.compile(rf"([A-Z])({_NUMBER})\Z")
_GCODE_LINE = re.compile(rf"[A-Z0-9]+( [A-Z]{_NUMBER})*")  # single spaces, as psr writes


def _float32_step(mm: float, per_mm: float) -> int:
    """The step Marlin makes of a coordinate: it reads words with strtof and multiplies
    by steps per mm in 32-bit floats (about 7 significant digits)."""
    return int(np.rint(np.float32(mm) * np.float32(per_mm)))


def _words(path, number, text) -> tuple[str, dict]:
    if re.search(r"(?<![0-9.])-?0[0-9]", text):
        raise MotionFileError(f"{path}, line {number}: {text[:40]!r}: a number with a leading zero "
                              "(psr writes none; firmwares differ on what it means)")
    if not _GCODE_LINE.fullmatch(text):
        raise MotionFileError(f"{path}, line {number}: {text[:40]!r} is not a command psr writes "
                              "(only capital letters, digits, '.', '-' and single spaces)")
    parts = text.split(" ")
    command, words = parts[0], {}
    for part in parts[1:]:
        m = _GCODE_WORD.match(part)
        if not m or m.group(1) in words:
            raise MotionFileError(f"{path}, line {number}: {part[:20]!r} is not a plain G-code word")
        words[m.group(1)] = float(m.group(2))
    return command, words


#: The G-code psr writes: these settings, each once and in this order, before the first move.
_PREAMBLE = ("G21", "G90", "M92", "M201", "M203", "G92")


_MOVE = re.compile(rf"G1 X({_NUMBER}) Y({_NUMBER}) Z({_NUMBER}) F({_NUMBER})")


def _moves_at_once(lines: list[str], start: np.ndarray, per_mm: float, dt_ms: int, most: int):
    """The positions after each of ``lines`` ((N, 3) steps, as the line-by-line reader of
    _read_gcode finds them) where every line is a move as psr writes it and
    passes that reader's every check, all lines at once; else None, and that reader reads
    them (and names the line at fault). Accepts no line that reader refuses: the same
    words, the same arithmetic, and the timing within half its tolerance (the distances
    here may differ from its numpy norm in the last place)."""
    if len(lines) > most:
        return None
    wait = f"G4 P{dt_ms}"
    is_wait = np.fromiter((line == wait for line in lines), bool, len(lines))
    moves = [line for line, w in zip(lines, is_wait) if not w]
    if any(len(line) > FIRMWARE_LINE_CHARS or _MOVE.fullmatch(line) is None for line in moves):
        return None
    words = np.array(list(map(float, " ".join(moves).replace("G1 X", "").replace(" Y", " ").replace(" Z", " ")
                              .replace(" F", " ").split())), float).reshape(-1, 4)
    target = words[:, :3] * per_mm
    steps = np.rint(target).astype(np.int64)
    firmware = np.rint(words[:, :3].astype(np.float32) * np.float32(per_mm)).astype(np.int64)
    if np.any(np.abs(target - steps) > 0.01) or np.any(firmware != steps):
        return None
    # each line's position: the last move's steps (a wait holds it)
    pos = np.empty((len(lines) + 1, 3), np.int64)
    pos[0] = start
    pos[1:][~is_wait] = steps
    last = np.maximum.accumulate(np.where(np.concatenate([[True], ~is_wait]), np.arange(len(lines) + 1), 0))
    pos = pos[last]
    d = (steps - pos[:-1][~is_wait]) / per_mm
    dist = np.sqrt((d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]) + d[:, 2] * d[:, 2])
    feed, dt = words[:, 3], dt_ms / 1000.0
    if not (np.all(dist != 0) and np.all(feed > 0)):
        return None
    duration = dist / (feed / 60)
    if np.any(~(np.abs(duration - dt) <= 0.5 * (1e-6 * dt + 1e-6 * 60 / feed * dist))):
        return None
    return pos[1:]


def _read_gcode(path: Path, lines: list[str]) -> MotionFile:
    digest, rest = _split_hash(lines, ";", path)
    header, k = _header(path, rest, ";")
    fmt = header.get("format")
    if fmt != GCODE_FORMAT:
        raise MotionFileError(f"{path}: not a psr G-code file (format {fmt!r}; expected {GCODE_FORMAT!r}; "
                              "G-code without a hash is not read: export it again)")
    if digest is None or not _HASH.match(digest):
        raise MotionFileError(f"{path}: no valid sha256 line: not a complete psr-gcode/2 file")
    if hashlib.sha256("".join(line + "\n" for line in rest).encode()).hexdigest() != digest:
        raise MotionFileError(f"{path}: sha256 mismatch: the file was altered or cut after it was written")
    _require_v2(path, header)
    if lines[0] != GCODE_TITLE:
        raise MotionFileError(f"{path}, line 1: {lines[0][:60]!r} is not the first line psr writes in G-code "
                              f"({GCODE_TITLE!r}): a psr-gcode/2 file whose first line was edited")
    rig = rig_from_header(header, path)
    per_mm = rig.steps_per_m / 1000
    try:
        dt_ms = gcode_tick_ms(rig.tick_hz)
    except MotionFileError as err:
        raise MotionFileError(f"{path}: {err}") from None
    dt = dt_ms / 1000.0
    settings: dict[str, dict] = {}
    positions = [np.zeros(3, np.int64)]
    tail = np.zeros((0, 3), np.int64)  # the moves read at once
    for number, raw in enumerate(rest[k:], start=k + 2):
        if len(settings) == len(_PREAMBLE) and raw.startswith(("G1 ", "G4 ")):
            moves = _moves_at_once(rest[number - 2:], positions[-1], per_mm, dt_ms, MAX_TICKS - len(positions))
            if moves is not None:  # every line from here is a move psr writes, each as the loop below reads it
                tail = moves
                break
        text = raw.split(";", 1)[0]
        if not text.strip():
            continue
        if text[0] in " \t":  # a firmware may take a tab for the command's letter and drop the move
            raise MotionFileError(f"{path}, line {number}: whitespace before the command (psr writes none)")
        text = text.rstrip(" ")  # psr writes one space before a comment
        if len(raw) > FIRMWARE_LINE_CHARS:
            raise MotionFileError(f"{path}, line {number}: {len(raw)} characters, more than the "
                                  f"{FIRMWARE_LINE_CHARS} characters a Marlin-class firmware reads of a line "
                                  "(MAX_CMD_SIZE 96): it would drop the rest")
        command, words = _words(path, number, text)
        if command in _PREAMBLE:
            expected = _PREAMBLE[len(settings)] if len(settings) < len(_PREAMBLE) else None
            if command != expected or len(positions) > 1:
                raise MotionFileError(f"{path}, line {number}: {text[:40]!r}: psr writes {', '.join(_PREAMBLE)} "
                                      "once each, in that order, before the first move")
            wanted = {"G21": set(), "G90": set(), "G92": {"X", "Y", "Z"}}.get(command, {"X", "Y", "Z"})
            if set(words) != wanted or (command == "G92" and any(words.values())):
                raise MotionFileError(f"{path}, line {number}: {text[:40]!r} is not the {command} psr writes")
            settings[command] = words
        elif command in ("G1", "G4"):
            if len(settings) < len(_PREAMBLE):
                raise MotionFileError(f"{path}, line {number}: a move before {_PREAMBLE[len(settings)]}")
            if command == "G4":
                if set(words) != {"P"} or words["P"] != dt_ms or not re.fullmatch(r"G4 +P[0-9]+", text):
                    raise MotionFileError(f"{path}, line {number}: {text!r}: a tick without motion is G4 P{dt_ms}")
                positions.append(positions[-1])
                continue
            if set(words) != {"X", "Y", "Z", "F"}:
                raise MotionFileError(f"{path}, line {number}: {text[:40]!r}: every move is G1 X Y Z F")
            target = np.array([words["X"], words["Y"], words["Z"]]) * per_mm
            steps = np.rint(target).astype(np.int64)
            if np.any(np.abs(target - steps) > 0.01):
                raise MotionFileError(f"{path}, line {number}: a position between whole steps ({text[:60]!r})")
            for i, a in enumerate("XYZ"):
                firmware = _float32_step(words[a], per_mm)
                if firmware != steps[i]:
                    raise MotionFileError(f"{path}, line {number}: {a}{words[a]:g} is step {steps[i]}, but the "
                                          f"firmware reads it in 32-bit floats as step {firmware}")
            dist = float(np.linalg.norm((steps - positions[-1]) / per_mm))
            if dist == 0 or not words["F"] > 0:
                raise MotionFileError(f"{path}, line {number}: a G1 without motion or feed ({text[:60]!r})")
            duration = dist / (words["F"] / 60)
            if abs(duration - dt) > 1e-6 * dt + 1e-6 * 60 / words["F"] * dist:
                raise MotionFileError(f"{path}, line {number}: this move lasts {duration * 1000:.4g} ms, a tick is "
                                      f"{dt * 1000:g} ms: the file's timing is not the rig's")
            positions.append(steps)
        else:
            raise MotionFileError(f"{path}, line {number}: {text[:40]!r} is not a command psr writes "
                                  "(G21, G90, M92, M201, M203, G92 X0 Y0 Z0, G1 X Y Z F, G4 P)")
        if len(positions) > MAX_TICKS:
            raise MotionFileError(f"{path}: more than {MAX_TICKS} ticks")
    if len(settings) < len(_PREAMBLE):
        raise MotionFileError(f"{path}: no {_PREAMBLE[len(settings)]} line")
    bad = [a for a in "XYZ" if abs(settings["M92"][a] - per_mm) > 1e-6 * per_mm]
    if bad:
        raise MotionFileError(f"{path}: M92 {bad[0]}{settings['M92'][bad[0]]:g} differs from the header's "
                              f"steps_per_m ({per_mm:g} per mm)")
    pos = np.concatenate([np.array(positions), tail])
    _consistent(path, header, pos, True)
    return MotionFile(path, "gcode", header, pos, True, [], gcode_settings=settings)


def _gcode_checks(mf: MotionFile, rig: Rig) -> list[Check]:
    """The firmware's own caps, M201 and M203, no looser than ``rig``'s limits; every
    move's per-axis feed within M203 and every change of feed between moves (and from
    and to rest) within M201."""
    settings, pos = mf.gcode_settings, mf.pos
    lim = rig.limits
    for command, cap in (("M201", lim.acceleration_mps2 * 1000), ("M203", lim.speed_mps * 1000)):
        above = [a for a in "XYZ" if settings[command][a] > cap * (1 + 1e-9)]
        if above:
            a = above[0]
            raise MotionFileError(f"{mf.path}: {command} {a}{settings[command][a]:g} is above the rig's limit "
                                  f"({cap:g}): the firmware would allow what the rig must not do")
    dt = 1.0 / rig.tick_hz
    m203 = np.array([settings["M203"][a] for a in "XYZ"])
    m201 = np.array([settings["M201"][a] for a in "XYZ"])
    per_mm = rig.steps_per_m / 1000
    speed = np.diff(pos, axis=0, prepend=pos[:1]) / per_mm / dt  # mm/s per axis, per tick
    after = np.concatenate([speed[1:], np.zeros((1, 3))])
    accel = np.abs(after - speed) / dt
    t = np.arange(len(pos)) * dt
    out = []
    for name, values, limit, unit in (("G-code feed", np.abs(speed), m203, "mm/s"),
                                      ("G-code accel", accel, m201, "mm/s^2")):
        excess = values - limit
        bad = np.argwhere(excess > 1e-9 * limit)
        if bad.size:
            k, i = bad[0]
            out.append(Check(name, False, f"{len(bad)} ticks x axes over {name.split()[1]} limit",
                             f"tick {k} (t = {t[k]:.2f} s file time), axis {'XYZ'[i]}: {values[k, i]:.6g} {unit}, "
                             f"limit {limit[i]:g} (M{'203' if 'feed' in name else '201'})"))
        else:
            k, i = np.unravel_index(np.argmax(values - limit), values.shape)
            out.append(Check(name, True, f"closest {values[k, i]:.6g} {unit} (axis {'XYZ'[i]}, tick {k}); "
                                         f"limit {limit[i]:g}"))
    return out


# -- the independent checker -------------------------------------------------------------

_GEOMETRY = ("tick_hz", "steps_per_m", "home_height_m", "r_m", "l_r", "d_r", "gamma_deg", "ball_joint_limit_deg",
             "eq14", "eq16_threshold", "rail_travel_m", "motor_direction")


def _geometry(rig: Rig) -> dict:
    d = rig.design
    return {"tick_hz": rig.tick_hz, "steps_per_m": rig.steps_per_m, "home_height_m": rig.home_height_m,
            "r_m": rig.r_m, "l_r": d.l, "d_r": d.d, "gamma_deg": d.gamma_deg,
            "ball_joint_limit_deg": d.ball_joint_limit_deg, "eq14": rig.constraints.eq14,
            "eq16_threshold": rig.constraints.eq16, "rail_travel_m": list(rig.travel_m),
            "motor_direction": list(rig.direction)}


def _same(a, b) -> bool:
    if isinstance(a, (list, tuple)):
        return isinstance(b, (list, tuple)) and len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    if isinstance(a, bool) or isinstance(b, bool) or a is None or b is None:
        return a == b
    return abs(float(a) - float(b)) <= 1e-12 * max(1.0, abs(float(a)))


@dataclass
class Verification:
    """A motion file checked from its bytes alone: the file, the rig it was checked
    against, the safety report, and the forward poses at every tick."""

    file: MotionFile
    rig: Rig
    report: SafetyReport
    pose: dict
    branch_ok: np.ndarray

    @property
    def ok(self) -> bool:
        return self.report.ok


def verify(path, rig: Rig | None = None) -> Verification:
    """Re-measure every safety check of a written motion file from the file alone.

    With ``rig`` (the configured rig), the file must have been made for it (same design,
    scale, travel, home, motors and tick rate) and is checked against its limits;
    without, against the limits in the file's header. Raises :class:`MotionFileError`
    for a file that is malformed, altered, inconsistent or made for another rig; an
    unsafe file gives a report that is not ``ok``.
    """
    mf = read(path)
    own = rig_from_header(mf.header, mf.path)
    if rig is not None:
        theirs, ours = _geometry(own), _geometry(rig)
        for key in _GEOMETRY:
            if not _same(ours[key], theirs[key]):
                raise MotionFileError(f"{mf.path}: made for another rig: header {key} is {theirs[key]!r}, "
                                      f"the config's rig has {ours[key]!r}")
    against = rig if rig is not None else own
    report, pose, branch = check_positions(against, mf.pos)  # block by block: bounded memory
    if rig is None and own.masses is None:
        report.checks.append(Check("torque", False, "not measured: the file records no masses or motor",
                                   "the whole file (check it against your config: --config)"))
    report.checks = [Check("file", True, ("sha256 over the whole file; header consistent with the body"
                                          if mf.verified else "UNVERIFIED header (older format); body hash ok"))] \
        + report.checks + (_gcode_checks(mf, against) if mf.kind == "gcode" else [])
    return Verification(mf, against, explain_quantisation(against, report), pose, branch)


def replay(path, rig: Rig | None = None, profile=None, tolerance_deg: float | None = None,
           tolerance_heave_m: float | None = None, profile_name=None) -> dict:
    """Verify a motion file (:func:`verify`), and give the poses it commands over the
    profile's ticks (lead-in and lead-out left out); with ``profile``, the error against it.

    The profile must be sampled at the file's tick rate, on its tick grid (the export's
    rule, :func:`psr.export.check_rate`). ``tolerance_deg`` (roll-pitch, degrees) and
    ``tolerance_heave_m`` (metres) default to the rig's ``limits.pose_tolerance_deg``
    and ``limits.heave_tolerance_m``: the export's own profile error check.

    Returns dict with ``verification``, ``t_s, roll_deg, pitch_deg, heave_m``,
    ``branch_ok``, ``tolerance_deg``, ``tolerance_heave_m``, and with a profile
    ``max_error_deg``, ``rms_error_deg``, ``max_heave_error_m``, ``first_error`` (None,
    or the first tick over either tolerance).
    """
    v = verify(path, rig)
    header, r = v.file.header, v.rig
    if tolerance_deg is None:
        tolerance_deg = r.limits.pose_tolerance_deg
    if tolerance_heave_m is None:
        tolerance_heave_m = r.limits.heave_tolerance_m
    for name, value in (("--tolerance-deg", tolerance_deg), ("--tolerance-heave-m", tolerance_heave_m)):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    a, b = int(header["lead_in_ticks"]), len(v.file.pos) - int(header["lead_out_ticks"])
    t = np.arange(len(v.file.pos)) / r.tick_hz
    out = {"verification": v, "t_s": t[a:b] - t[a], "roll_deg": v.pose["roll_deg"][a:b],
           "pitch_deg": v.pose["pitch_deg"][a:b], "heave_m": r.z_r_to_heave(v.pose["center"][a:b, 2]),
           "branch_ok": bool(v.branch_ok.all()), "first_error": None,
           "tolerance_deg": float(tolerance_deg), "tolerance_heave_m": float(tolerance_heave_m)}
    if profile is not None:
        from .export import check_rate

        # sample k is tick a + k only at the same rate: the export refuses another rate, so does its replay
        check_rate(profile, r.tick_hz, f"{profile_name}: the profile" if profile_name else "the profile",
                   f"{path} ticks at")
        if len(profile) != b - a:
            raise MotionFileError(f"{path}: {b - a} profile ticks, the profile has {len(profile)} samples")
        err = np.hypot(out["roll_deg"] - profile.roll_deg, out["pitch_deg"] - profile.pitch_deg)
        heave = np.abs(out["heave_m"] - profile.heave_m)
        out.update(max_error_deg=float(np.max(err)), rms_error_deg=float(np.sqrt(np.mean(err**2))),
                   max_heave_error_m=float(np.max(heave)))
        over = np.nonzero(~((err <= tolerance_deg) & (heave <= tolerance_heave_m)))[0]
        if over.size:
            k = int(over[0])
            out["first_error"] = (f"tick {a + k} (profile sample {k}, t = {profile.t_s[k]:.2f} s profile time): "
                                  f"roll-pitch error {err[k]:.4f} deg, tolerance {tolerance_deg:g} deg; "
                                  f"heave error {heave[k] * 1e3:.3f} mm, tolerance {tolerance_heave_m * 1e3:g} mm")
    return out
