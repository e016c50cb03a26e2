"""The steps format (``psr-steps/3``; ``psr-steps/2`` read, ``psr-steps/1`` read with a warning): written,
and read back block by block of ticks in bounded memory.
"""

from __future__ import annotations

import hashlib
import math
import re
import warnings
from pathlib import Path

import numpy as np

from ..files import header_lines
from ..rig import Rig
from .header import (HASH, MAX_TICKS, STEPS_COLUMNS, STEPS_FORMAT, STEPS_FORMAT_V1, STEPS_FORMAT_V2, TEXT_BLOCK,
                     MotionFile, MotionFileError, MotionFileWarning, consistent, read_header, require_v2,
                     rig_from_header, with_hash)


def steps_text(rig: Rig, pos: np.ndarray, header: dict) -> str:
    """The steps file (``psr-steps/3``) of positions ``pos`` (N, 3) from home."""
    pos = np.asarray(pos, np.int64)
    steps = np.diff(pos, axis=0, prepend=np.zeros((1, 3), np.int64))
    head = header_lines({"format": STEPS_FORMAT, **header})
    body = [",".join(STEPS_COLUMNS) + "\n"]
    body += [steps_rows(pos[a:a + TEXT_BLOCK], steps[a:a + TEXT_BLOCK], a, rig.tick_hz)
             for a in range(0, len(pos), TEXT_BLOCK)]
    return with_hash(head, "".join(body), "#")


def steps_rows(pos: np.ndarray, steps: np.ndarray, first: int, tick_hz: float) -> str:
    """The body lines ``tick,t_s,steps1..3,pos1..3`` of ticks ``first``, ``first + 1``, ...
    (``t_s`` = tick / tick_hz to 6 decimals, as ``f"{t:.6f}"`` writes it), formatted in one
    C-level operation per block rather than one Python f-string per tick."""
    k = np.arange(first, first + len(pos), dtype=np.int64)
    tick_us = 1e6 / tick_hz
    # Where a tick is a whole number of microseconds, t_s is that integer written with six
    # decimals: the same digits as rounding k / tick_hz (its error, below 1e-7 s up to 1e9 s,
    # is far from the 5e-7 s that would change the sixth decimal), and integers format fast.
    # (a rate below about 1e-302 Hz makes tick_us infinite: no integer, the float path)
    if math.isfinite(tick_us) and tick_us == round(tick_us) and (first + len(pos)) * tick_us < 1e15:
        us = k * int(round(tick_us))
        cols = np.column_stack([k, us // 1_000_000, us % 1_000_000, steps, pos])
        row = "%d,%d.%06d,%d,%d,%d,%d,%d,%d\n"
    else:
        cols = np.empty((len(pos), 8), object)
        cols[:, 0], cols[:, 1] = k.tolist(), (k / tick_hz).tolist()
        cols[:, 2:5], cols[:, 5:] = steps.tolist(), pos.tolist()
        row = "%d,%.6f,%d,%d,%d,%d,%d,%d\n"
    return (row * len(pos)) % tuple(cols.ravel().tolist())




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


def read_steps(path: Path, text: str) -> MotionFile:
    """A steps file's whole ``text`` read and verified (:func:`psr.motionfile.read`)."""
    head, offsets, n_lines = _steps_lines(text)
    # A sha256 line anywhere (the G-code reader's rules): only the header's last line may be one.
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
    header, k = read_header(path, head, "#")
    fmt = header.get("format")
    notes = []
    if fmt in (STEPS_FORMAT, STEPS_FORMAT_V2):
        verified = True
        if digest is None:
            raise MotionFileError(f"{path}: no sha256 line: not a complete {fmt} file")
        require_v2(path, header)
        covered = [(0, hash_at[0]), (hash_at[1], len(text))]  # every byte but the hash line
    elif fmt == STEPS_FORMAT_V1:
        verified = False
        notes.append(f"{path}: a psr-steps/1 file: its hash covers the body only, the header is unverified")
        covered = [(offsets[-1], len(text))]  # the column row and the ticks
    else:
        raise MotionFileError(f"{path}: not a psr steps file (format {fmt!r}; expected {STEPS_FORMAT!r})")
    if digest is None or not HASH.match(digest):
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
    for a in range(0, n, BLOCK):  # the running sum block by block: no second (N, 3) array
        b = min(n, a + BLOCK)
        carry = pos[a - 1] if a else np.zeros(3, np.int64)
        wrong = np.any(carry + np.cumsum(steps[a:b], axis=0) != pos[a:b], axis=1)
        if wrong.any():
            k = a + int(np.argmax(wrong))
            raise MotionFileError(f"{path}, line {first_line + k}: tick {k}: the steps do not add up to the positions")
    del steps
    consistent(path, header, pos, verified)
    for note in notes:
        warnings.warn(note, MotionFileWarning, stacklevel=2)
    return MotionFile(path, "steps", header, pos, verified, notes)


#: Ticks read, summed and checked at a time: the memory a long file needs beyond its
#: positions stays a few tens of MB.
BLOCK = 1 << 16

_DIGIT, _DOT, _MINUS, _COMMA, _NEWLINE = (np.uint8(ord(c)) for c in "0.-,\n")


def _steps_body(path, body: memoryview, n: int, first_line: int):
    """The ticks of a steps file's body (n lines, each ending in a newline): tick (N,),
    t_s (N,), steps and positions (N, 3) int64. Every cell is held to the rules of
    :func:`steps_line` (the first line that breaks one raises its error), block by
    block of whole lines, in numpy; the numbers are parsed by pandas' C reader."""
    import io

    import pandas as pd

    raw = np.frombuffer(body, np.uint8)
    # the line ends, 8 MB of the body at a time: no comparison of the whole body at once
    chunk = 1 << 23
    ends = np.concatenate([np.flatnonzero(raw[i:i + chunk] == _NEWLINE) + i for i in range(0, len(raw), chunk)]
                          or [np.zeros(0, np.int64)])
    ticks, t_s = np.empty(n, np.int64), np.empty(n)
    steps, pos = np.empty((n, 3), np.int64), np.empty((n, 3), np.int64)
    dtypes = {c: (float if c == 1 else np.int64) for c in range(8)}
    for a in range(0, n, BLOCK):
        b = min(n, a + BLOCK)
        lo, hi = (int(ends[a - 1]) + 1 if a else 0), int(ends[b - 1]) + 1
        if not _plain_cells(raw[lo:hi], b - a):  # some line breaks a rule: the first one says which
            lines = bytes(body[lo:hi]).decode("ascii").split("\n")
            for m, line in enumerate(lines[:b - a]):
                steps_line(path, first_line + a + m, line)
            raise MotionFileError(f"{path}, line {first_line + a}: not the ticks psr writes")  # not reached
        cells = pd.read_csv(io.BytesIO(body[lo:hi]), header=None, names=range(8), dtype=dtypes, engine="c",
                            na_filter=False).to_numpy()
        ticks[a:b], t_s[a:b], steps[a:b], pos[a:b] = cells[:, 0], cells[:, 1], cells[:, 2:5], cells[:, 5:8]
    return ticks, t_s, steps, pos


def _plain_cells(raw: np.ndarray, lines: int) -> bool:
    """Whether ``lines`` tick lines (bytes, each ending in a newline) have 8 cells each,
    every one as :func:`steps_line` requires: whole numbers without leading zeros (no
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


def steps_line(path, number: int, line: str) -> None:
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
