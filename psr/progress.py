"""Progress bars for the operations that take more than a couple of seconds (building a
lookup table, exporting a long profile, fitting a profile to the rig, generating a boat
profile's sea).

A bar is drawn on stderr only when stderr is a terminal: never under ``psr --quiet``
(:func:`set_quiet`), never with ``PSR_QUIET`` set in the environment, never inside a
workflow job (its output goes to its log: :func:`psr.joblog.start` sets quiet), and
never when output is captured (tests, pipes, files). Drawn or not, a bar changes nothing
else: the same work, the same output on stdout. The bar is tqdm's, cleared when it ends
(``leave=False``).
"""

from __future__ import annotations

from contextlib import contextmanager
import os
import sys

_quiet = False


def set_quiet(quiet: bool = True) -> None:
    """``psr --quiet``: no progress bar in this process."""
    global _quiet
    _quiet = bool(quiet)


def is_quiet() -> bool:
    """Whether :func:`set_quiet` turned the bars off in this process."""
    return _quiet


def enabled(stream=None) -> bool:
    """Whether a bar would be drawn on ``stream`` (default stderr)."""
    if _quiet or os.environ.get("PSR_QUIET", "") not in ("", "0"):
        return False
    stream = sys.stderr if stream is None else stream
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError, OSError):  # closed or not a file
        return False


class _Silent:
    """A bar that draws nothing (what :func:`phases` yields when no bar is shown)."""

    def phase(self, name: str) -> None:
        pass


class _Phases:
    def __init__(self, bar, description: str):
        self._bar = bar
        self._description = description
        self._started = False

    def phase(self, name: str) -> None:
        """Start the next phase (the one before it is done)."""
        if self._started:
            self._bar.update(1)
        self._started = True
        self._bar.set_description_str(f"{self._description}: {name}", refresh=True)


@contextmanager
def phases(description: str, total: int):
    """A bar of ``total`` phases; call ``.phase(name)`` as each begins::

        with progress.phases("export", 4) as bar:
            bar.phase("plan"); ...
    """
    if not enabled():
        yield _Silent()
        return
    from tqdm import tqdm

    bar = tqdm(total=total, desc=description, file=sys.stderr, leave=False,
               bar_format="{desc}  {n_fmt}/{total_fmt} |{bar:20}| {elapsed}")
    try:
        yield _Phases(bar, description)
        bar.update(bar.total - bar.n)
    finally:
        bar.close()
