"""Progress bars: on a terminal only, never under --quiet, PSR_QUIET or Snakemake, and
never in captured output."""

import io
import sys

import pytest

from psr import cli, progress


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def _terminal(monkeypatch):
    """stderr as a terminal, outside Snakemake, not quiet (in the test's body: pytest's
    capture sets sys.stderr again between a fixture and the test)."""
    monkeypatch.delitem(sys.modules, "snakemake", raising=False)
    monkeypatch.delenv("PSR_QUIET", raising=False)
    monkeypatch.setattr(progress, "_quiet", False)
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


def test_no_bar_under_snakemake(monkeypatch):
    terminal = _terminal(monkeypatch)
    monkeypatch.setitem(sys.modules, "snakemake", object())
    _run()
    assert terminal.getvalue() == ""


def test_no_bar_in_captured_output(capsys, monkeypatch):
    monkeypatch.setattr(progress, "_quiet", False)
    monkeypatch.delitem(sys.modules, "snakemake", raising=False)
    assert not progress.enabled()
    _run()
    captured = capsys.readouterr()
    assert captured.err == "" and captured.out == ""


def test_quiet_flag_anywhere(monkeypatch, capsys):
    monkeypatch.setattr(progress, "_quiet", False)
    assert cli.main(["--quiet", "forward", "--l", "1", "--d", "1", "--heights", "2.5", "2", "2.5", "--json"]) == 0
    assert progress._quiet
    assert cli.main(["forward", "--l", "1", "--d", "1", "--heights", "2.5", "2", "2.5", "--json"]) == 0
    assert not progress._quiet
    assert cli.main(["forward", "--l", "1", "--d", "1", "--heights", "2.5", "2", "2.5", "--quiet"]) == 0
    assert progress._quiet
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


def test_no_sea_bar_under_snakemake_or_captured(monkeypatch, capsys):
    from psr import motion

    terminal = _terminal(monkeypatch)
    monkeypatch.setitem(sys.modules, "snakemake", object())
    motion.boat_profile(**SMALL_SEA)
    assert terminal.getvalue() == ""
    monkeypatch.undo()
    monkeypatch.setattr(progress, "_quiet", False)
    monkeypatch.delitem(sys.modules, "snakemake", raising=False)
    motion.boat_profile(**SMALL_SEA)
    assert capsys.readouterr().err == ""


def test_surface_blocks_are_reported_in_order():
    from psr import waves

    sea = waves.sea("jonswap", n=32, domain_m=100, significant_height_m=1.0, peak_period_s=6.0)  # a grid that holds it
    seen = []
    t = [0.1 * k for k in range(2 * waves.SURFACE_BLOCK + 1)]
    waves.surface_at(sea, [[0.0]] * len(t), [[0.0]] * len(t), t, on_block=lambda k, n: seen.append((k, n)))
    assert seen == [(1, 3), (2, 3), (3, 3)]
