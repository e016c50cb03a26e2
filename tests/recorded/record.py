"""Record psr's outputs on a fixed set of commands, to show that a restructuring of the
package (issue 24) changes no number: ``tests/test_recorded_outputs.py`` runs the same
commands and compares with ``tests/recorded/outputs.json``.

Only the interfaces that stay stable are used: the CLI (``psr.cli.main(argv)``, in
process), the files it writes and the Snakemake workflow. Every command runs in a fresh
temporary directory holding a copy of the project's ``config.yaml`` (the default
config), with its own lookup table (``--table lookup.npz``, built there by the first
command that needs it, so no table from a cache decides a number).

The commands (``COMMANDS``, in this order):

- ``forward --l 1 --d 1 --heights 2.5 2 2.5 --json``
- ``workspace --l 0.975 --d 1.15 --gamma 30 --n 41 --polygon=<config's polygon> --json``
- ``inverse --roll R --pitch P [--heave H] [--method interp] --json`` for four poses
- ``profile boat --sea-state 3 --duration 20 --n 32 --domain 200 --seed 1 --out boat.csv``
- ``export boat.csv --out boat.steps.csv --json`` and ``export boat.csv --out boat.gcode --json``
- ``check boat.csv --json``, ``check boat.steps.csv --json``, ``check boat.gcode --json``
- ``forces boat.csv --json``
- ``size --sea-state 3 --duration 20 --n 32 --domain 200 --payload-kg 15 --out sizing --json``
- the same with ``--seeds 1 --out sizing_one``: the sizing of one record, as ``size`` was
  before its default became 40 realisations (issue 26.5)

Recorded: each command's exit status and stdout (parsed when JSON), and the files
written: boat.csv, boat.steps.csv and boat.gcode as their header values and columns,
sizing/config.yaml parsed, sizing/sizing.md as text. The tiny study's reports/top6.csv
and reports/study.csv (``conftest.TINY``) are recorded as columns too.

Left out, as they legitimately vary or only restate the numbers: the temporary
directory's path (replaced by ``<tmp>``), the motion files' ``sha256`` header line (a
hash of the bytes: ``check`` of each file verifies it), the PNGs.

Usage: ``PYTHONPATH=$PWD python tests/recorded/record.py [--no-study] [--only=NAME,...]``
rewrites outputs.json (``--no-study`` keeps its recorded study, ``--only`` every command's
recording but those named).
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import os
import shutil
import sys
import tempfile
from pathlib import Path

import yaml

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
OUTPUTS = HERE / "outputs.json"
TABLE = ["--table", "lookup.npz"]
SEA = ["--sea-state", "3", "--duration", "20", "--n", "32", "--domain", "200", "--seed", "1"]

#: (name, argv, files written to record). Names are the keys of outputs.json.
COMMANDS = [
    ("forward", ["forward", "--l", "1", "--d", "1", "--heights", "2.5", "2", "2.5", "--json"], []),
    ("workspace", ["workspace", "--l", "0.975", "--d", "1.15", "--gamma", "30", "--n", "41", "POLYGON", "--json"],
     []),
    ("inverse_exact", ["inverse", "--roll", "10", "--pitch", "5", "--heave", "0.03", "--json", *TABLE], []),
    ("inverse_exact_tilted", ["inverse", "--roll", "-20", "--pitch", "15", "--json", *TABLE], []),
    ("inverse_interp", ["inverse", "--roll", "10", "--pitch", "5", "--method", "interp", "--json", *TABLE], []),
    ("inverse_interp_low", ["inverse", "--roll", "3", "--pitch", "-12", "--heave", "-0.1", "--method", "interp",
                            "--json", *TABLE], []),
    ("profile_boat", ["profile", "boat", *SEA, "--out", "boat.csv", *TABLE], ["boat.csv"]),
    ("export_steps", ["export", "boat.csv", "--out", "boat.steps.csv", "--json", *TABLE], ["boat.steps.csv"]),
    ("export_gcode", ["export", "boat.csv", "--out", "boat.gcode", "--json", *TABLE], ["boat.gcode"]),
    ("check_profile", ["check", "boat.csv", "--json", *TABLE], []),
    ("check_steps", ["check", "boat.steps.csv", "--json", *TABLE], []),
    ("check_gcode", ["check", "boat.gcode", "--json", *TABLE], []),
    ("forces", ["forces", "boat.csv", "--json", *TABLE], []),
    ("size", ["size", *SEA, "--payload-kg", "15", "--out", "sizing", "--json"],
     ["sizing/config.yaml", "sizing/sizing.md"]),
    # the sizing of one record (issue 26.5: the default became 40 realisations): the numbers
    # of "size" as recorded before it, the held-out realisations and their section added
    ("size_one_seed", ["size", *SEA, "--payload-kg", "15", "--seeds", "1", "--out", "sizing_one", "--json"],
     ["sizing_one/config.yaml", "sizing_one/sizing.md"]),
]


def _polygon() -> str:
    """The config's scoring polygon as the workspace command takes it."""
    vertices = yaml.safe_load((ROOT / "config.yaml").read_text())["scoring_polygon"]
    return "--polygon=" + " ".join(f"{roll},{pitch}" for roll, pitch in vertices)


def _number(text: str):
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def _columns(lines: list[str]) -> dict:
    """A CSV body: its column names in order, and column -> list of values (numbers
    where they parse)."""
    rows = list(csv.reader(lines))
    header, body = rows[0], rows[1:]
    assert all(len(row) == len(header) for row in body)
    return {"column_names": header,
            "columns": {name: [_number(row[i]) for row in body] for i, name in enumerate(header)}}


def _header(lines: list[str], mark: str) -> tuple[dict, list[str]]:
    """'# key: <JSON>' comment lines as a dict; the other comment lines as text."""
    values, text = {}, []
    for line in lines:
        body = line[len(mark):].strip()
        key, sep, value = body.partition(": ")
        if key == "sha256":
            continue  # a hash of the bytes; check_* verifies it
        try:
            if not sep or " " in key:
                raise ValueError
            values[key] = json.loads(value)
        except ValueError:
            text.append(body)
    return values, text


def read_profile_like(path: Path) -> dict:
    """A profile or steps CSV: its '#' header and its columns."""
    lines = path.read_text().splitlines()
    comments = [line for line in lines if line.startswith("#")]
    header, text = _header(comments, "#")
    return {"header": header, "header_text": text,
            **_columns([line for line in lines if line and not line.startswith("#")])}


def read_gcode(path: Path) -> dict:
    """A G-code file: its ';' header, the set-up lines as text, the G1 moves as columns."""
    lines = path.read_text().splitlines()
    header, text = _header([line for line in lines if line.startswith(";")], ";")
    moves, setup = {"X": [], "Y": [], "Z": [], "F": []}, []
    for line in lines:
        if line.startswith("G1 "):
            words = line.split(";")[0].split()[1:]
            assert sorted(w[0] for w in words) == sorted(moves), line
            for w in words:
                moves[w[0]].append(float(w[1:]))
        elif line and not line.startswith(";"):
            setup.append(line)
    return {"header": header, "header_text": text, "setup": setup, "moves": moves}


def read_written(path: Path):
    if path.suffix == ".gcode":
        return read_gcode(path)
    if path.suffix == ".csv":
        return read_profile_like(path)
    if path.suffix == ".yaml":
        return yaml.safe_load(path.read_text())
    return path.read_text()


def _strip(value, tmp: str):
    """The temporary directory's path out of every string."""
    if isinstance(value, str):
        return value.replace(tmp, "<tmp>")
    if isinstance(value, list):
        return [_strip(v, tmp) for v in value]
    if isinstance(value, dict):
        return {k: _strip(v, tmp) for k, v in value.items()}
    return value


def run_command(argv: list[str]) -> tuple[int, str, str]:
    """psr's CLI in process, in the current directory: (status, stdout, stderr)."""
    from psr import cli

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = cli.main([*argv, "--quiet"])
    return status, out.getvalue(), err.getvalue()


def produce_cli(work: Path) -> dict:
    """Run COMMANDS in ``work`` (an empty directory): name -> what it printed and wrote."""
    work = Path(work)
    shutil.copy(ROOT / "config.yaml", work / "config.yaml")
    tmp = str(work.resolve())
    outputs = {}
    with contextlib.chdir(work):
        for name, argv, files in COMMANDS:
            argv = [_polygon() if a == "POLYGON" else a for a in argv]
            status, out, err = run_command(argv)
            try:
                stdout = json.loads(out)
            except ValueError:
                stdout = out
            record = {"argv": argv, "status": status, "stdout": stdout, "stderr": err}
            record["files"] = {f: read_written(work / f) for f in files}
            outputs[name] = _strip(record, tmp)
    return outputs


def produce_study(top6_csv: str, study_csv: str) -> dict:
    """The tiny study's tables (their text, as read right after the run) as columns."""
    return {"reports/top6.csv": _columns(top6_csv.splitlines()),
            "reports/study.csv": _columns(study_csv.splitlines())}


def run_study() -> dict:
    sys.path.insert(0, str(ROOT / "tests"))
    from conftest import run_tiny_study

    with tempfile.TemporaryDirectory(prefix="psr-record-study-") as tmp:
        study = run_tiny_study(Path(tmp))
        return produce_study(study.top6_csv, study.study_csv)


def main(argv: list[str]) -> int:
    keep_study = "--no-study" in argv
    only = next((a.split("=", 1)[1].split(",") for a in argv if a.startswith("--only=")), None)
    with tempfile.TemporaryDirectory(prefix="psr-record-") as tmp:
        outputs = {"cli": produce_cli(Path(tmp))}
    if only is not None:  # re-record these commands only; every other keeps its recording
        old = json.loads(OUTPUTS.read_text())["cli"]
        outputs["cli"] = {name: outputs["cli"][name] if name in only else old[name] for name in outputs["cli"]}
    outputs["study"] = json.loads(OUTPUTS.read_text())["study"] if keep_study else run_study()
    OUTPUTS.write_text(json.dumps(outputs, indent=1) + "\n")
    print(f"wrote {OUTPUTS.relative_to(ROOT)}: {len(outputs['cli'])} commands, "
          f"{len(outputs['study'])} study tables")
    return 0


if __name__ == "__main__":
    os.environ.setdefault("PSR_QUIET", "1")
    sys.exit(main(sys.argv[1:]))
