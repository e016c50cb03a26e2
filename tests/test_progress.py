"""Progress bars: on a terminal only, never under --quiet, PSR_QUIET or in a workflow
job, and never in captured output."""

import io
import os
import subprocess
import sys

import pytest

from psr import cli, progress


class _Terminal(io.StringIO):
    def isatty(self):
        return True


@pytest.fixture(autouse=True)
def _restore_quiet():
    """Each test starts with bars on (as a process does) and leaves them as it found them."""
    was = progress.is_quiet()
    progress.set_quiet(False)
    yield
    progress.set_quiet(was)


def _terminal(monkeypatch):
    """stderr as a terminal, not quiet (in the test's body: pytest's capture sets
    sys.stderr again between a fixture and the test)."""
    monkeypatch.delenv("PSR_QUIET", raising=False)
    progress.set_quiet(False)
    tty = _Terminal()
    monkeypatch.setattr(sys, "stderr", tty)
    return tty


def _run():
    with progress.phases("work", 3) as bar:
        for name in ("one", "two", "three"):
            bar.phase(name)


def test_a_bar_on_a_terminal(monkeypatch):
    terminal = _terminal(monkeypatch)
    assert progress.enabled()
    _run()
    assert "work" in terminal.getvalue() and "three" in terminal.getvalue()


def test_no_bar_when_quiet(monkeypatch):
    terminal = _terminal(monkeypatch)
    progress.set_quiet()
    _run()
    assert terminal.getvalue() == ""
    progress.set_quiet(False)
    monkeypatch.setenv("PSR_QUIET", "1")
    _run()
    assert terminal.getvalue() == ""


def test_no_bar_in_a_workflow_job(tmp_path):
    """A workflow script's entry (psr.joblog.start) turns the bars off: the job's output
    goes to its log. Outside a job, the same stderr would have one."""
    script = ("import io, sys, psr.joblog, psr.progress\n"
              "class Terminal(io.StringIO):\n"
              "    def isatty(self): return True\n"
              "print(psr.progress.enabled(Terminal()))\n"
              f"psr.joblog.start([{str(tmp_path / 'job.log')!r}], 'export_motion')\n"
              "print(psr.progress.enabled(Terminal()), psr.progress.is_quiet())\n")
    env = {k: v for k, v in os.environ.items() if k != "PSR_QUIET"}
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=env)
    assert run.returncode == 0, run.stderr
    assert run.stdout.split() == ["True", "False", "True"]


def test_no_bar_in_captured_output(capsys, monkeypatch):
    assert not progress.enabled()
    _run()
    captured = capsys.readouterr()
    assert captured.err == "" and captured.out == ""


def test_quiet_flag_anywhere(monkeypatch, capsys):
    assert cli.main(["--quiet", "forward", "--l", "1", "--d", "1", "--heights", "2.5", "2", "2.5", "--json"]) == 0
    assert progress.is_quiet()
    assert cli.main(["forward", "--l", "1", "--d", "1", "--heights", "2.5", "2", "2.5", "--json"]) == 0
    assert not progress.is_quiet()
    assert cli.main(["forward", "--l", "1", "--d", "1", "--heights", "2.5", "2", "2.5", "--quiet"]) == 0
    assert progress.is_quiet()
    progress.set_quiet(False)
    assert capsys.readouterr().err == ""


def test_an_error_inside_closes_the_bar(monkeypatch):
    terminal = _terminal(monkeypatch)
    with pytest.raises(RuntimeError):
        with progress.phases("work", 2) as bar:
            bar.phase("one")
            raise RuntimeError("stop")
    assert "work" in terminal.getvalue()


# -- the boat profile's sea (psr.motion.boat_profile) ----------------------------------

# A short, coarse sea: 301 samples are three blocks of the surface's sum (waves.SURFACE_BLOCK).
SMALL_SEA = {"duration_s": 30, "n": 32, "domain_m": 200, "sea_state": 3}


def test_a_bar_follows_the_sea_generation(monkeypatch):
    from psr import motion, waves

    terminal = _terminal(monkeypatch)
    drawn = motion.boat_profile(**SMALL_SEA)
    text = terminal.getvalue()
    blocks = waves.surface_blocks(len(drawn))
    assert blocks == 3
    assert f"boat profile {len(drawn)} samples" in text and "sea spectrum" in text
    assert f"sea surface {blocks}/{blocks}" in text
    # the bar changes nothing: the same profile with no bar drawn
    progress.set_quiet()
    terminal.seek(0)
    terminal.truncate()
    quiet = motion.boat_profile(**SMALL_SEA)
    progress.set_quiet(False)
    assert terminal.getvalue() == ""
    for column in ("t_s", "roll_deg", "pitch_deg", "heave_m"):
        assert (getattr(drawn, column) == getattr(quiet, column)).all()


def test_no_sea_bar_when_quiet_or_captured(monkeypatch, capsys):
    from psr import motion

    terminal = _terminal(monkeypatch)
    progress.set_quiet()  # as in a workflow job (psr.joblog.start)
    motion.boat_profile(**SMALL_SEA)
    assert terminal.getvalue() == ""
    monkeypatch.undo()
    progress.set_quiet(False)
    motion.boat_profile(**SMALL_SEA)
    assert capsys.readouterr().err == ""


def test_surface_blocks_are_reported_in_order():
    from psr import waves

    sea = waves.sea("jonswap", n=32, domain_m=100, significant_height_m=1.0, peak_period_s=6.0)  # a grid that holds it
    seen = []
    t = [0.1 * k for k in range(2 * waves.SURFACE_BLOCK + 1)]
    waves.surface_at(sea, [[0.0]] * len(t), [[0.0]] * len(t), t, on_block=lambda k, n: seen.append((k, n)))
    assert seen == [(1, 3), (2, 3), (3, 3)]
