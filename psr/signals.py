"""SIGINT and SIGTERM during a command: turned into :class:`Interrupted`, and remembered.

A library that swallows the exception (IPOPT has its own handler; CasADi may wrap it in
another error) cannot make an interrupted command write its file: :func:`psr.files.atomic_write`
asks :func:`interrupted` before every rename.
"""

from __future__ import annotations

import signal

_signal_seen: int | None = None


class Interrupted(KeyboardInterrupt):
    """SIGINT or SIGTERM arrived; ``exit_status`` is 128 + the signal number."""

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum

    @property
    def exit_status(self) -> int:
        return 128 + self.signum


def _on_signal(signum, frame):
    global _signal_seen
    _signal_seen = signum
    raise Interrupted(signum)


def catch_signals() -> dict:
    """Turn SIGINT and SIGTERM into :class:`Interrupted` and remember that they came:
    a library that swallows the exception (IPOPT has its own handler; CasADi may wrap
    it in another error) cannot make an interrupted command write its file. Returns the
    handlers it replaced (for :func:`restore_signals`); outside the main thread, where
    Python delivers no signals, it does nothing."""
    import threading

    global _signal_seen
    _signal_seen = None
    if threading.current_thread() is not threading.main_thread():
        return {}
    return {signum: signal.signal(signum, _on_signal) for signum in (signal.SIGINT, signal.SIGTERM)}


def restore_signals(previous: dict) -> None:
    for signum, handler in previous.items():
        signal.signal(signum, handler)


def clear() -> None:
    """Forget a signal seen (as :func:`catch_signals` does when a command starts)."""
    global _signal_seen
    _signal_seen = None


def interrupted() -> int | None:
    """The signal that interrupted this process since :func:`catch_signals`, if any."""
    return _signal_seen


def note_interrupt(signum: int = signal.SIGINT) -> None:
    """Record an interrupt seen by another library (IPOPT's user-requested stop) and raise it."""
    global _signal_seen
    _signal_seen = signum
    raise Interrupted(signum)
