"""Bodies of plain numbers (a profile as psr writes it: comma-separated decimal numbers,
a line a sample) read at once into arrays, each cell exactly as Python's ``float()``
reads it; anything else is left to the line-by-line readers, which name the line."""

from __future__ import annotations

import re

import numpy as np

#: What a body of plain numbers is made of: over these characters alone, Python's float()
#: accepts exactly the cells psr.profile's plain pattern does (no spaces, underscores, words or quotes).
_NOT_PLAIN = re.compile(r"[^0-9.,+\-eE\n]")


#: Lines of a plain body read at a time (a block's cells, never the whole body's); a body
#: of at most 4 x PLAIN_BLOCK cells (one block of a four-column profile) is read without pandas.
PLAIN_BLOCK = 1 << 16


def plain_body(text: str, columns: int, most: int):
    """The values (N, columns) of a body ``text`` (its lines without the last newline)
    read all at once where every line is ``columns`` plain, finite numbers and there are
    at most ``most``: what the line-by-line reader of read_table reads of them (each cell
    as Python's float() reads it); else None (and that reader reads them, naming the line
    at fault)."""
    if not text or text.count("\n") + 1 > most or _NOT_PLAIN.search(text):
        return None
    raw = np.frombuffer(text.encode("ascii"), np.uint8)
    ends = np.append(np.flatnonzero(raw == ord("\n")), len(raw))  # where each line ends
    before = np.searchsorted(np.flatnonzero(raw == ord(",")), ends)  # the commas before each end
    if np.any(np.diff(before, prepend=0) != columns - 1):
        return None  # a line with other than ``columns`` cells
    starts = np.concatenate([[0], ends[:-1] + 1])
    if np.any(starts == ends):
        return None  # an empty line: the line-by-line reader skips it
    values = np.empty((len(ends), columns))
    step = PLAIN_BLOCK
    if len(ends) * columns <= 4 * step:  # a short body: its cells' strings through float() itself
        # (numpy converts a str by it), without importing pandas (0.3 s and 32 MB for ten lines)
        try:
            values[:] = np.array(text.replace("\n", ",").split(","), dtype=float).reshape(len(ends), columns)
        except ValueError:  # an empty cell, or one such as '1e' or '+-1'
            return None
        return values if np.all(np.isfinite(values)) else None
    import io

    import pandas as pd

    exact = exact_float_options()
    for a in range(0, len(ends), step):
        b = min(len(ends), a + step)
        try:  # each cell as Python's float() reads it (tests/test_long_runs.py holds the two equal)
            values[a:b] = pd.read_csv(io.StringIO(text[int(starts[a]):int(ends[b - 1])]), header=None,
                                      names=range(columns), dtype=float, engine="c", na_filter=False,
                                      **exact).to_numpy()
        except ValueError:  # an empty cell, or one such as '1e' or '+-1'
            return None
    return values if np.all(np.isfinite(values)) else None


def exact_float_options() -> dict:
    """The options of pandas.read_csv under which its C reader gives every number as
    Python's float() does (correctly rounded): pandas 3.1 and later always do (their
    one converter, fast_float); before, only the round-trip converter does."""
    import pandas as pd

    try:
        version = tuple(int(part) for part in pd.__version__.split(".")[:2])
    except ValueError:  # a version string psr cannot read: ask for the exact converter by name
        version = (0, 0)
    return {} if version >= (3, 1) else {"float_precision": "round_trip"}
