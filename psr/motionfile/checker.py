"""Reading a motion file of either format, and the independent checker: every safety
check (:mod:`psr.safety`) re-measured on the positions read back (:func:`verify`), and
the poses it commands against its profile (:func:`replay`).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..files import GCODE_TITLE, FileError, read_regular
from ..profile import Profile, ProfileError, check_timing
from ..rig import Rig
from ..safety import Check, SafetyReport, check_positions, explain_quantisation, positions_digest
from .gcode import gcode_checks, read_gcode
from .header import GCODE_FORMAT, MAX_FILE_BYTES, STEPS_FORMAT, MotionFile, MotionFileError, rig_from_header
from .steps import read_steps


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
        return read_gcode(path, text[:-1].split("\n"))
    if kind is None and not text.startswith("#"):
        raise MotionFileError(f"{path}: not a psr motion file: no '# format: \"{STEPS_FORMAT}\"' or "
                              f"'; format: \"{GCODE_FORMAT}\"' header line")
    # A steps file is not split into a list of lines (a million ticks would take a
    # million strings): its body is read as bytes, block by block (_steps_body).
    return read_steps(path, text)


_CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f]")  # a tab is left to the readers (a G-code word's space)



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


def verify(path, rig: Rig | None = None, checked=None) -> Verification:
    """Re-measure every safety check of a written motion file from the file alone.

    With ``rig`` (the configured rig), the file must have been made for it (same design,
    scale, travel, home, motors and tick rate) and is checked against its limits;
    without, against the limits in the file's header. Raises :class:`MotionFileError`
    for a file that is malformed, altered, inconsistent or made for another rig; an
    unsafe file gives a report that is not ``ok``.

    ``checked`` (the export's read-back, with ``rig``): the
    :func:`psr.safety.positions_digest` of the positions (N, 3) and rig psr has just
    checked by :func:`psr.safety.check_positions`, taken when it checked them, and that
    check's checks. A file that reads back to exactly those positions, verified against
    that same rig, gets those checks (the same function of the same ticks and rig, not
    measured twice) and no poses (``pose`` and ``branch_ok`` None); any other file, or
    another rig, is measured in full.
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
    if rig is not None and checked is not None and isinstance(checked[0], str) \
            and positions_digest(mf.pos, rig) == checked[0]:
        report, pose, branch = SafetyReport([replace(c) for c in checked[1]]), None, None
    else:
        report, pose, branch = check_positions(against, mf.pos)  # block by block: bounded memory
    if rig is None and own.masses is None:
        report.checks.append(Check("torque", False, "not measured: the file records no masses or motor",
                                   "the whole file (check it against your config: --config)"))
    report.checks = [Check("file", True, ("sha256 over the whole file; header consistent with the body"
                                          if mf.verified else "UNVERIFIED header (older format); body hash ok"))] \
        + report.checks + (gcode_checks(mf, against) if mf.kind == "gcode" else [])
    return Verification(mf, against, explain_quantisation(against, report), pose, branch)


def replay(path, rig: Rig | None = None, profile=None, tolerance_deg: float | None = None,
           tolerance_heave_m: float | None = None, profile_name=None) -> dict:
    """Verify a motion file (:func:`verify`), and give the poses it commands over the
    profile's ticks (lead-in and lead-out left out); with ``profile``, the error against it.

    The profile must be sampled at the file's tick rate, on its tick grid (the export's
    rule, :func:`check_rate`). ``tolerance_deg`` (roll-pitch, degrees) and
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


def check_rate(profile: Profile, tick_hz: float, where: str = "the profile", by: str = "the rig ticks at") -> None:
    """The profile sampled at ``tick_hz`` (to 1e-9 of it) with its times on that tick
    grid; else :class:`ProfileError` naming ``where`` and both rates. The export's rule,
    and its replay's: sample ``k`` is tick ``k`` of the motion only at the same rate."""
    if abs(profile.tick_hz - tick_hz) > 1e-9 * tick_hz:
        raise ProfileError(f"{where} is sampled at {profile.tick_hz:g} Hz, {by} {tick_hz:g} Hz")
    check_timing(profile.t_s, tick_hz, where, expected_by=by)
