"""The rig of ``rig.design: table_iii``: rank 1 of Table III in the study's top6 table."""

from __future__ import annotations

import math
import os

from ..validation import ConfigError


def table_iii(top6, source) -> tuple[float, float, float]:
    """Rank 1 of Table III in the study's ``top6`` table: (l, d, gamma)."""
    import pandas as pd

    if top6 is None:
        raise ConfigError(f"{source}: rig.design is table_iii, but no top6 table was given", key="rig.design")
    from ..files import FileError, read_csv_table

    try:
        top = read_csv_table(top6, "top6 table")
    except FileError as err:
        if os.path.lexists(top6):  # there, but a directory, a FIFO, unreadable: say which
            raise ConfigError(f"{err}; config key rig.design is table_iii", key="rig.design") from None
        raise ConfigError(f"{source}: rig.design is table_iii, but {top6} is missing: "
                          "run `snakemake -j2 reports/top6.csv` first", key="rig.design") from None
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError):
        raise ConfigError(f"{top6}: not the study's top6 table (not a CSV); config key rig.design is table_iii",
                          key="rig.design") from None
    missing = {"table", "rank", "l", "d", "gamma_deg"} - set(top.columns)
    if missing:
        raise ConfigError(f"{top6}: not the study's top6 table (no column {', '.join(sorted(missing))}); "
                          "config key rig.design is table_iii", key="rig.design")
    first = top[(top["table"] == "III") & (top["rank"] == 1)]
    if first.empty:
        raise ConfigError(f"{top6}: no Table III rank 1 (config key rig.design is table_iii)", key="rig.design")
    if len(first) > 1:  # which one the rig is built to would be a guess
        raise ConfigError(f"{top6}: {len(first)} rows are Table III rank 1 (lines "
                          f"{', '.join(str(int(i) + 2) for i in first.index)}): not the study's top6 table; "
                          "config key rig.design is table_iii", key="rig.design")
    try:
        values = tuple(float(first.iloc[0][k]) for k in ("l", "d", "gamma_deg"))
    except (TypeError, ValueError):
        values = (math.nan,) * 3
    if not all(math.isfinite(v) for v in values):
        raise ConfigError(f"{top6}: Table III rank 1 has no finite l, d, gamma_deg", key="rig.design")
    return values
