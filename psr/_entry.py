"""The ``psr`` command's first moments: ``python -m psr`` and the ``psr`` script.

Both import the package first, and the package imports numpy and CasADi (about a
second). A Ctrl-C meanwhile printed Python's KeyboardInterrupt traceback, so the
package installs :func:`install` before anything heavy when it is being started as the
command (:func:`started_as_command`); :func:`psr.cli.main` then takes over the signals.
"""

import os
import signal
import sys


def _before_main(signum, frame):
    """Ctrl-C while the libraries load: nothing has been done, so exit at once. Not
    sys.exit: its SystemExit, raised inside numpy's C import, came out as an ImportError
    and its traceback."""
    try:
        sys.stdout.flush()  # (after a command, in the moment before console() ignores signals)
    except Exception:  # noqa: BLE001 - a closed pipe: nothing to keep
        pass
    try:
        sys.stderr.write("psr: interrupted: nothing written\n")
        sys.stderr.flush()
    finally:
        os._exit(128 + signum)


def install() -> None:
    """SIGINT and SIGTERM exit at once, in one line, with 128 + the signal number."""
    signal.signal(signal.SIGINT, _before_main)
    signal.signal(signal.SIGTERM, _before_main)


def started_as_command() -> bool:
    """Whether this process is ``python -m psr ...`` or the ``psr`` script (not a program
    that imports psr: its Ctrl-C stays its own)."""
    argv = getattr(sys, "orig_argv", [])
    for k, word in enumerate(argv[1:-1], start=1):
        if word == "-m":
            return argv[k + 1] == "psr"
    return bool(sys.argv) and os.path.basename(sys.argv[0]) in ("psr", "psr.exe")


def console() -> None:
    """The ``psr`` command (``python -m psr`` is the same)."""
    install()
    from .cli import main

    status = main()
    # A signal after the command has finished must not turn its status into an interruption.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    sys.exit(status)
