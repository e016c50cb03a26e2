"""A motion file's header: the formats, the errors, the header's values and their checks.

Both formats carry one header, ``key: <one line of JSON>`` (``#`` lines in a steps file,
``;`` comments in G-code), and a ``sha256`` over every byte of the file except its own
line (:func:`with_hash`). The header says which rig the file was made for
(:func:`rig_from_header`) and how its ticks divide into lead-in, profile and lead-out.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from ..design import Design
from ..dynamics import DynamicsError, Masses, Motor
from ..files import FileError, parse_header, parse_header_line
from ..rig import Limits, Rig
from ..safety import SafetyReport
from ..workspace import Constraints


# /3 records the limits on the uncommanded motion (limits.yaw_deg, surge_m, sway_m): a /2
# reader refuses a limits key it does not know. A /2 file is read, its new limits the defaults.
STEPS_FORMAT = "psr-steps/3"
STEPS_FORMAT_V2 = "psr-steps/2"
STEPS_FORMAT_V1 = "psr-steps/1"
GCODE_FORMAT = "psr-gcode/3"
GCODE_FORMAT_V2 = "psr-gcode/2"
#: The limits a /3 header must record (a /2 file has none of them: they take their defaults).
LIMITS_V3 = ("yaw_deg", "surge_m", "sway_m")
STEPS_COLUMNS = ("tick", "t_s", "steps_1", "steps_2", "steps_3", "pos_1", "pos_2", "pos_3")
MAX_FILE_BYTES = 256 * 2**20  # a 10-minute file at 100 Hz is about 3 MB
MAX_TICKS = 5_000_000
#: Ticks formatted (and G-code lines parsed) at a time: a million-tick file is written
#: and read in bounded memory.
TEXT_BLOCK = 50_000
#: What a sha256 line must hold: a SHA-256 in lower-case hex.
HASH = re.compile(r"[0-9a-f]{64}\Z")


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


def with_hash(head: list[str], body: str, prefix: str) -> str:
    """The file of header lines ``head`` and ``body`` (text of whole lines) with
    ``prefix sha256: ...`` as the line after the header: the hash of every other byte of
    the file."""
    head_text = "".join(line + "\n" for line in head)
    digest = hashlib.sha256(head_text.encode())
    digest.update(body.encode())
    return f"{head_text}{prefix} sha256: {digest.hexdigest()}\n{body}"




def read_header(path, lines, prefix) -> tuple[dict, int]:
    """The header of a motion file's ``lines`` (``prefix`` ``#`` or ``;``, the sha256 line
    taken out) and the number of lines it takes; a psr-*/2 value that is not one line of
    JSON is refused (:class:`MotionFileError` naming the line and key)."""
    try:
        header, k = parse_header(lines, prefix, str(path))
    except FileError as err:
        raise MotionFileError(str(err)) from None
    # psr-*/2 writes every value as JSON: text that is not is no value of ours (a /1
    # file wrote its strings bare)
    for n in range(k if header.get("format") in (STEPS_FORMAT, GCODE_FORMAT, STEPS_FORMAT_V2, GCODE_FORMAT_V2)
                   else 0):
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



#: Keys a psr-steps/2 or psr-gcode/2 header (and /3) must have beyond those of /1.
_REQUIRED_V2 = ("format", "eq14", "eq16_threshold", "source_profile", "masses", "motor")

_REQUIRED = {"tick_hz": "number", "steps_per_m": "number", "home_height_m": "number", "r_m": "number",
             "l_r": "number", "d_r": "number", "gamma_deg": "number", "ball_joint_limit_deg": "number",
             "rail_travel_m": "pair", "motor_direction": "list", "limits": "mapping", "lead_in_ticks": "count",
             "lead_out_ticks": "count", "ticks": "count", "checks": "list"}


#: Every key a psr-steps/2 or psr-gcode/2 header has: a file with another is not ours.
_KEYS_V2 = set(_REQUIRED_V2) | {"tick_hz", "steps_per_m", "home_height_m", "r_m", "l_r", "d_r", "gamma_deg",
                                "ball_joint_limit_deg", "rail_travel_m", "motor_direction", "limits",
                                "lead_in_ticks", "lead_out_ticks", "ticks", "checks"}


def require_v2(path, header: dict) -> None:
    """Refuses a psr-*/2 header without every key /2 adds, or with a key psr does not write."""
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
    if header.get("format") in (STEPS_FORMAT, GCODE_FORMAT):
        missing = [key for key in LIMITS_V3 if key not in header["limits"]]
        if missing:
            raise MotionFileError(f"{path}: header key 'limits': {missing[0]!r} is missing ({header['format']} "
                                  "records it)")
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


def consistent(path, header: dict, pos: np.ndarray, verified: bool) -> None:
    """Refuses a file whose header does not fit its positions ``pos`` (N, 3): the tick
    count, the leads, home at both ends."""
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
