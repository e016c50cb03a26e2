"""Third hostile review, inputs (issue 22, items 7, 8, 9, 11 and the messages): every
attack below was a silent wrong answer, a hang, a crash or a traceback before its fix.

In-process cases run ``psr.cli.main`` and assert one line ``psr <command>: ...`` on
stderr naming what is at fault, the exit status, and nothing written; the signal, cache
and compiler cases run a real process.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from psr import motion
from psr.cli import main

from conftest import SMALL_RIG_CONFIG

ROOT = Path(__file__).resolve().parents[1]
PYTHON = sys.executable
GOOD = "t_s,roll_deg,pitch_deg,heave_m\n" + "".join(f"{k / 10:g},{k % 3},0,0\n" for k in range(20))


@pytest.fixture(scope="module")
def shared(tmp_path_factory, solver):
    d = tmp_path_factory.mktemp("shared3")
    (d / "small.yaml").write_text(yaml.safe_dump(SMALL_RIG_CONFIG))
    solver.table.save(d / "table.npz")
    (d / "good.profile.csv").write_text(GOOD)
    return d


def listing(d: Path) -> dict:
    return {str(p): (p.stat().st_size, p.stat().st_mtime_ns) for p in d.rglob("*")}


def one_line(argv, capsys, status: int = 1) -> str:
    got = main([str(a) for a in argv])
    err = capsys.readouterr().err
    assert got == status, err
    assert len(err.splitlines()) == 1, err
    assert "Traceback" not in err and "internal error" not in err, err
    return err.strip()


def imported(src: Path, out: Path, shared, *extra) -> list[str]:
    return ["profile", "import", src, "--out", out, "--config", shared / "small.yaml", "--table",
            shared / "table.npz", *extra]


# -- item 7: profile import ---------------------------------------------------------

@pytest.mark.parametrize("units, header, scale", [
    ('{"roll": "rad"}', "t_s,roll,pitch_deg,heave_m", 180 / np.pi),
    ('{"t": "ms"}', "time,roll_deg,pitch_deg,heave_m", 1.0),
])
def test_an_imported_profile_is_read_back(units, header, scale, shared, tmp_path, capsys):
    """The source's '# units:' line described the source's columns; beside the written
    t_s / roll_deg it contradicted them, and psr refused its own file."""
    times = [0, 100, 200, 300] if "ms" in units else [0, 0.1, 0.2, 0.3]
    rows = "".join(f"{t},{0.01 * (k % 2)},0,0\n" for k, t in enumerate(times))
    src = tmp_path / "src.csv"
    src.write_text(f"# units: {units}\n{header}\n{rows}")
    assert main([str(a) for a in imported(src, tmp_path / "out.csv", shared)]) == 0, capsys.readouterr().err
    back = motion.read_profile(tmp_path / "out.csv")
    assert np.allclose(back.t_s, [0, 0.1, 0.2, 0.3])
    assert np.allclose(back.roll_deg, [0, 0.01 * scale, 0, 0.01 * scale])
    assert "units" not in back.meta and back.meta["source_units"] == yaml.safe_load(units)
    capsys.readouterr()
    assert main(["check", str(tmp_path / "out.csv"), "--config", str(shared / "small.yaml"), "--table",
                 str(shared / "table.npz")]) == 0, capsys.readouterr().err


def test_z_is_not_heave(tmp_path):
    """docs/motion.md names heave_m, heave_mm, heave_cm: a column z_m (an absolute height
    exported by some tool) is no alias, so heave is missing."""
    src = tmp_path / "z.csv"
    src.write_text("t_s,roll_deg,pitch_deg,z_m\n0,0,0,1.13\n0.1,0,0,1.14\n")
    with pytest.raises(motion.ProfileError, match="missing column for heave"):
        motion.import_profile(src)


def test_an_absolute_height_is_refused_as_heave(tmp_path):
    src = tmp_path / "abs.csv"
    src.write_text("t_s,roll_deg,pitch_deg,heave_m\n"
                   + "".join(f"{k / 10:g},0,0,{1.13 + 0.02 * np.sin(k):.4f}\n" for k in range(30)))
    with pytest.raises(motion.ProfileError, match=r"abs.csv: column 'heave_m'.*mean 1\.13 m.*relative"):
        motion.import_profile(src)


def test_a_heave_about_zero_is_kept(tmp_path):
    src = tmp_path / "rel.csv"
    src.write_text("t_s,roll_deg,pitch_deg,heave_m\n"
                   + "".join(f"{k / 10:g},0,0,{0.05 * np.sin(k):.4f}\n" for k in range(30)))
    p = motion.import_profile(src)
    assert np.allclose(p.heave_m, [round(0.05 * np.sin(k), 4) for k in range(30)])


def test_an_extra_column_is_kept(tmp_path):
    src = tmp_path / "rate.csv"
    src.write_text("t_s,roll_deg,pitch_deg,heave_m,roll_rate_deg_s\n0,0,0,0,1.5\n0.1,0.1,0,0,2.5\n")
    p = motion.import_profile(src)
    assert list(p.extra) == ["roll_rate_deg_s"] and np.allclose(p.extra["roll_rate_deg_s"], [1.5, 2.5])
    assert np.allclose(p.roll_deg, [0, 0.1])


def test_an_unknown_unit_is_still_named_when_the_quantity_is_missing(tmp_path):
    src = tmp_path / "deg.csv"
    src.write_text("t_s,roll_degrees,pitch_deg,heave_m\n0,0,0,0\n0.1,0,0,0\n")
    with pytest.raises(motion.ProfileError, match="missing column for roll.*'roll_degrees'.*unknown unit"):
        motion.import_profile(src)


def test_cr_only_line_ends_name_the_file_and_line(shared, tmp_path, capsys):
    src = tmp_path / "mac.csv"
    src.write_bytes(b"t_s,roll_deg,pitch_deg,heave_m\r0,0,0,0\r0.1,0,0,0\r")
    line = one_line(imported(src, tmp_path / "o.csv", shared), capsys)
    assert "mac.csv, line 1" in line and "carriage return" in line, line
    assert not (tmp_path / "o.csv").exists()
