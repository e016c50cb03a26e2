"""The G-code format (``psr-gcode/3``; ``psr-gcode/2`` read) for Marlin-class boards: written, and read back
as the firmware would read it (32-bit floats, its line length, its caps M201 and M203).
"""

from __future__ import annotations

import hashlib
import re
from pathlib import Path

import numpy as np

from ..files import GCODE_TITLE, header_lines
from ..rig import Rig
from ..safety import Check
from .header import (GCODE_FORMAT, GCODE_FORMAT_V2, HASH, MAX_TICKS, TEXT_BLOCK, MotionFile, MotionFileError,
                     consistent, read_header, require_v2, rig_from_header, with_hash)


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
    """Marlin G-code (``psr-gcode/3``): one ``G1`` per tick that lasts exactly one tick."""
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
    feed = dist / dt * 60
    wait = f"G4 P{dt_ms}"
    body = ["".join(line + "\n" for line in lines)]
    for a in range(0, len(feed), TEXT_BLOCK):  # a block of ticks at a time: no Python float a tick held whole
        body.append("".join(wait + "\n" if f == 0 else f"G1 X{x:.6f} Y{y:.6f} Z{z:.6f} F{f:.6f}\n"
                            for (x, y, z), f in zip(mm[1 + a:1 + a + TEXT_BLOCK].tolist(),
                                                    feed[a:a + TEXT_BLOCK].tolist())))
    return with_hash(head, "".join(body), ";")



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




#: Ticks the G-code checks measure at a time: a million-tick file in bounded memory.
CHECK_BLOCK = 1 << 16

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


def float32_step(mm: float, per_mm: float) -> int:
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


def moves_at_once(lines: list[str], start: np.ndarray, per_mm: float, dt_ms: int, most: int):
    """The positions after each of ``lines`` ((N, 3) steps, as the line-by-line reader of
    read_gcode finds them) where every line is a move as psr writes it and
    passes that reader's every check, all lines at once; else None, and that reader reads
    them (and names the line at fault). Accepts no line that reader refuses: the same
    words, the same arithmetic, and the timing within half its tolerance (the distances
    here may differ from its numpy norm in the last place). Reads a block of TEXT_BLOCK
    lines at a time, each from the position the block before ends at: a million-tick
    file's temporaries are a block's."""
    if len(lines) > most:
        return None
    wait = f"G4 P{dt_ms}"
    out = np.empty((len(lines), 3), np.int64)
    at = np.asarray(start, np.int64)
    for a in range(0, len(lines), TEXT_BLOCK):
        block = _moves_block(lines[a:a + TEXT_BLOCK], at, per_mm, dt_ms, wait)
        if block is None:
            return None
        out[a:a + len(block)] = block
        at = block[-1]
    return out


def _moves_block(lines: list[str], start: np.ndarray, per_mm: float, dt_ms: int, wait: str):
    is_wait = np.fromiter((line == wait for line in lines), bool, len(lines))
    moves = [line for line, w in zip(lines, is_wait) if not w]
    if any(len(line) > FIRMWARE_LINE_CHARS or _MOVE.fullmatch(line) is None for line in moves):
        return None
    text = " ".join(moves).replace("G1 X", "").replace(" Y", " ").replace(" Z", " ").replace(" F", " ")
    words = np.array(list(map(float, text.split())), float).reshape(-1, 4)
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


def read_gcode(path: Path, lines: list[str]) -> MotionFile:
    """A G-code file's ``lines`` (without their newlines) read and verified as the
    firmware would read them (:func:`psr.motionfile.read`)."""
    digest, rest = _split_hash(lines, ";", path)
    header, k = read_header(path, rest, ";")
    fmt = header.get("format")
    if fmt not in (GCODE_FORMAT, GCODE_FORMAT_V2):
        raise MotionFileError(f"{path}: not a psr G-code file (format {fmt!r}; expected {GCODE_FORMAT!r}; "
                              "G-code without a hash is not read: export it again)")
    if digest is None or not HASH.match(digest):
        raise MotionFileError(f"{path}: no valid sha256 line: not a complete {fmt} file")
    hashed = hashlib.sha256()
    for a in range(0, len(rest), TEXT_BLOCK):  # a block of lines at a time, not a second copy of the file
        hashed.update("".join(line + "\n" for line in rest[a:a + TEXT_BLOCK]).encode())
    if hashed.hexdigest() != digest:
        raise MotionFileError(f"{path}: sha256 mismatch: the file was altered or cut after it was written")
    require_v2(path, header)
    if lines[0] != GCODE_TITLE:
        raise MotionFileError(f"{path}, line 1: {lines[0][:60]!r} is not the first line psr writes in G-code "
                              f"({GCODE_TITLE!r}): a psr-gcode file whose first line was edited")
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
            moves = moves_at_once(rest[number - 2:], positions[-1], per_mm, dt_ms, MAX_TICKS - len(positions))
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
                firmware = float32_step(words[a], per_mm)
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
    consistent(path, header, pos, True)
    return MotionFile(path, "gcode", header, pos, True, [], gcode_settings=settings)


def gcode_checks(mf: MotionFile, rig: Rig) -> list[Check]:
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
    n = len(pos)
    # per check: ticks x axes over the limit, the first of them (tick, axis, value), and
    # the closest case (value - limit, tick, axis, value: the first where several are as
    # close), a block of ticks at a time (each with the tick before it and the tick after)
    found = {name: [0, None, (-np.inf, 0, 0, 0.0)] for name in ("G-code feed", "G-code accel")}
    for a in range(0, n, CHECK_BLOCK):
        b = min(n, a + CHECK_BLOCK)
        p = pos[max(0, a - 1):min(n, b + 1)]
        lo = a - max(0, a - 1)  # 1 where the block has its tick before
        speed = np.diff(p, axis=0, prepend=p[:1]) / per_mm / dt  # mm/s per axis, per tick (tick 0 at rest)
        after = np.concatenate([speed[1:], np.zeros((1, 3))])  # at rest after the last tick
        accel = np.abs(after - speed) / dt
        for name, values, limit in (("G-code feed", np.abs(speed)[lo:lo + b - a], m203),
                                    ("G-code accel", accel[lo:lo + b - a], m201)):
            f = found[name]
            excess = values - limit
            bad = np.argwhere(excess > 1e-9 * limit)
            if bad.size:
                if f[1] is None:
                    k, i = bad[0]
                    f[1] = (a + int(k), int(i), values[k, i])
                f[0] += len(bad)
            k, i = np.unravel_index(np.argmax(excess), excess.shape)
            if excess[k, i] > f[2][0]:
                f[2] = (excess[k, i], a + int(k), int(i), values[k, i])
    out = []
    for name, limit, unit in (("G-code feed", m203, "mm/s"), ("G-code accel", m201, "mm/s^2")):
        count, first, (_, k, i, value) = found[name]
        if count:
            k, i, value = first
            out.append(Check(name, False, f"{count} ticks x axes over {name.split()[1]} limit",
                             f"tick {k} (t = {k * dt:.2f} s file time), axis {'XYZ'[i]}: {value:.6g} {unit}, "
                             f"limit {limit[i]:g} (M{'203' if 'feed' in name else '201'})"))
        else:
            out.append(Check(name, True, f"closest {value:.6g} {unit} (axis {'XYZ'[i]}, tick {k}); "
                                         f"limit {limit[i]:g}"))
    return out
