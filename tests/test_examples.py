"""Every documented example runs as written: each ``psr ...`` line of every ``--help``
epilog and of README.md's code blocks, in that order, in one fresh copy of the project
after a tiny study.

Running them all takes minutes (a 10-minute boat sea, lookup tables, sizing), more than
the suite can spend, so ``test_example_runs_as_written`` runs only with
``PSR_RUN_EXAMPLES=1`` (``.ci/run`` sets it). The fast test below, always on, checks
that every file an example reads is one the repository ships or an earlier example
writes.
"""

import argparse
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from psr import cli
from conftest import TINY, copy_workflow, snakemake

ROOT = Path(__file__).resolve().parents[1]
RUN = os.environ.get("PSR_RUN_EXAMPLES", "") not in ("", "0")

def help_examples() -> list[str]:
    """The ``psr ...`` lines of every epilog, top-level first, then each command's in
    the order ``psr --help`` lists them."""
    found = []

    def walk(parser):
        found.extend(line.strip() for line in (parser.epilog or "").splitlines() if line.startswith("  psr "))
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for sub in action.choices.values():
                    walk(sub)

    walk(cli.build_parser())
    return found


def commands() -> set[str]:
    parser = cli.build_parser()
    return set(next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices)


def readme_examples(text: str | None = None) -> list[str]:
    """The ``psr COMMAND ...`` lines of README.md's fenced code blocks (not the error
    messages it quotes, ``psr inverse: ...``; a trailing ``# comment`` is the shell's)."""
    text = (ROOT / "README.md").read_text() if text is None else text
    names, found = commands(), []
    for block in re.findall(r"^```[a-z]*\n(.*?)^```", text, flags=re.S | re.M):
        for line in block.splitlines():
            words = line.split()
            if words[:1] == ["psr"] and len(words) > 1 and words[1] in names:
                found.append(line.split(" #")[0].strip())
    return found


EXAMPLES = help_examples() + readme_examples()

#: The options whose value is a file the command reads; the positional arguments of
#: these commands are files it reads too.
READS = {"--profile", "--imu", "--motors", "--config", "--top6"}
WRITES = {"--out", "--plot", "--video"}
READS_POSITIONAL = {"export", "check", "replay", "forces", "import", "simulate"}


def files_of(example: str) -> tuple[list[str], list[str]]:
    """(files read, files written) by one example, from its words."""
    words = shlex.split(example)[1:]
    reads, writes = [], []
    positional_reads = bool(READS_POSITIONAL & set(words[:2]))
    i = 0
    while i < len(words):
        w = words[i]
        if w in READS or w in WRITES:
            (reads if w in READS else writes).append(words[i + 1])
            i += 2
            continue
        if positional_reads and not w.startswith("-") and w not in READS_POSITIONAL and w != "profile" \
                and (i == 0 or not words[i - 1].startswith("--")):
            reads.append(w)
        i += 1
    return reads, writes


def test_the_examples_are_found():
    assert EXAMPLES[0] == "psr forward --l 1 --d 1 --heights 2.5 2 2.5"
    assert len(help_examples()) >= 30 and len(readme_examples()) >= 5
    assert files_of("psr replay boat.gcode --profile boat.csv --plot replay.png") == (
        ["boat.gcode", "boat.csv"], ["replay.png"])
    assert files_of("psr profile import docs/examples/log.csv --out x.csv") == (["docs/examples/log.csv"], ["x.csv"])
    assert readme_examples("```sh\npsr check a.csv   # the file\nmake test\n```\n```\npsr check: a.csv: bad\n```\n") == [
        "psr check a.csv"]


def test_every_file_an_example_reads_is_shipped_or_written_before():
    """The first --help example once wrote no boat.csv (it needed --fit scale), and
    log.csv and imu_log.csv existed nowhere."""
    written = {"config.yaml", "reports/top6.csv"}  # the project's config; the tiny study's table
    for example in EXAMPLES:
        reads, writes = files_of(example)
        for path in reads:
            assert path in written or (ROOT / path).is_file(), f"{example!r} reads {path}: neither shipped nor written"
        written.update(writes)


@pytest.fixture(scope="module")
def project(tmp_path_factory):
    """A fresh copy of the project after a tiny study: its reports/top6.csv, and the
    project's own config.yaml for every example (the tiny config only for the study)."""
    work = copy_workflow(tmp_path_factory.mktemp("examples"))
    shutil.copytree(ROOT / "docs", work / "docs")
    (work / "tiny.yaml").write_text(yaml.safe_dump(TINY))
    snakemake(work, "-j2", "reports/top6.csv", "--configfile", "tiny.yaml")
    return work


@pytest.mark.skipif(not RUN, reason="minutes long: PSR_RUN_EXAMPLES=1 runs it (.ci/run does)")
@pytest.mark.parametrize("example", EXAMPLES)
def test_example_runs_as_written(project, example):
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}",
               PYTHONPATH=str(ROOT), PSR_QUIET="1")
    run = subprocess.run(shlex.split(example), cwd=project, env=env, capture_output=True, text=True)
    assert run.returncode == 0, f"{example}\nexit {run.returncode}\n{run.stdout[-2000:]}\n{run.stderr[-2000:]}"


def test_the_shipped_logs_are_what_their_readme_says():
    """docs/examples/README.md: log.csv on the 10 Hz tick grid, imu_log.csv at 25 Hz with
    the rig's motion arriving 3 s late (make_examples.py writes both)."""
    import numpy as np

    from psr import imu
    from psr.profile import read_profile

    log = read_profile(ROOT / "docs" / "examples" / "log.csv", tick_hz=10.0)
    assert len(log.t_s) == 601 and log.t_s[-1] == pytest.approx(60.0)
    t, roll, pitch = imu.read_imu(ROOT / "docs" / "examples" / "imu_log.csv")
    assert np.diff(t) == pytest.approx(0.04)
    still = t < 3.0  # before the rig moves: the mounting offset plus 0.1 deg of noise
    assert np.mean(roll[still]) == pytest.approx(0.4, abs=0.05) and np.std(roll[still]) < 0.15
    assert np.ptp(roll[t > 10.0]) > 20  # then the validation path's +-28.7 deg of roll
