"""``python -m psr``: the things a person does by hand.

Commands print a readable summary, or one JSON object with ``--json``. Errors are one
line on stderr, ``psr <command>: <message>``, never a traceback: an input that has no
answer (no home pose, no solution on the physical branch, a bad config or file) exits
with status 1, a usage error (an unknown or abbreviated option, an option value out of
its range) with 2, an interrupt with 130 (SIGTERM 143); anything unexpected exits 1 with
a line that names it and ``--debug`` prints the traceback too. Bare ``psr`` prints the
command list on stderr and exits 2. ``check``, ``replay`` and ``forces`` exit 1 when the
motion is unsafe or the motors too weak; ``simulate`` when the twin loses steps or its
bodies touch (``mjcf`` and ``simulate`` need MuJoCo: the ``sim`` extra).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from . import forces, kinematics, motion, size, twin
from .options import Formatter, Parser, UsageError
from .output import JSON_COMMANDS, PLOT_FORMATS, printed_json, target_kinds
from .rigs import WORKFLOW_TABLE, cached_table_path, inputs

__all__ = ["JSON_COMMANDS", "PLOT_FORMATS", "WORKFLOW_TABLE", "UsageError", "build_parser", "cached_table_path",
           "main"]

#: The one example of the top-level help (the subcommands have theirs).
_EXAMPLES = """examples:
  psr forward --l 1 --d 1 --heights 2.5 2 2.5
  psr profile boat --sea-state 4 --spectrum phillips --fit scale --out boat.csv
  psr export boat.csv --out boat.steps.csv
  psr replay boat.steps.csv --profile boat.csv

'psr COMMAND --help' for a command's options; 'python -m psr ...' is the same program.
How the package is built, layer by layer, and what each module owns: docs/architecture.md."""


def _commands(parser: argparse.ArgumentParser):
    """The parsers that run a command: each subcommand's, each generator's in place of
    the command that has generators."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                inner = list(_commands(sub))
                yield from inner or [sub]


def build_parser() -> argparse.ArgumentParser:
    """The ``psr`` command line: every command's options (the modules of :mod:`psr.cli`
    declare them beside the command's run)."""
    from .. import __version__

    parser = Parser(prog="psr", description="psr (or python -m psr): the things a person does by hand with a "
                    "3-PSR rig: poses, workspaces, motion profiles, motion files, sizing.",
                    epilog=_EXAMPLES, formatter_class=Formatter)
    parser.add_argument("--version", action="version", version=f"psr {__version__}")
    parser.add_argument("--debug", action="store_true", help="on an error, print the traceback too")
    parser.add_argument("--quiet", action="store_true",
                        help="no progress bar (one is drawn only when stderr is a terminal)")
    sub = parser.add_subparsers(dest="command", required=True, title="commands",
                                help="'psr COMMAND --help' for its options")
    for module in (kinematics, motion, forces, size, twin):
        module.add_parsers(sub)
    # --debug after the command too (python -m psr forward ... --debug)
    for cmd in _commands(parser):
        cmd.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                         help="on an error, print the traceback too")
        cmd.add_argument("--quiet", action="store_true", default=argparse.SUPPRESS,
                         help="no progress bar (one is drawn only when stderr is a terminal)")
    return parser


def _one_line(text: str) -> str:
    return "; ".join(part.strip() for part in str(text).splitlines() if part.strip()) or "(no message)"


def _describe(err: BaseException) -> str:
    """The one line for a psr error, an OSError or a ValueError from a library."""
    if isinstance(err, OSError) and err.strerror:
        name = err.filename if err.filename is not None else ""
        return f"{name}: {err.strerror}" if name != "" else err.strerror
    return _one_line(err)


def _command(argv) -> str:
    """The command named on a command line (for messages before parsing succeeds)."""
    names = ("forward", "workspace", "inverse", "profile", "export", "check", "replay", "forces", "compare-imu",
             "size", "mjcf", "simulate")
    for word in argv:
        if word in names:
            return word
    return ""


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """A warning (the compiled cache's, a library's) as one line of psr's, not Python's
    two with a file name and a source line."""
    text = _one_line(message)
    print(f"psr: warning: {text[5:] if text.startswith('psr: ') else text}", file=sys.stderr)


def _interrupted(start: int) -> str:
    from .. import files

    done = files.written[start:]
    return "interrupted: " + ("nothing written" if not done else "after writing " + ", ".join(map(str, done)))


def _vet_outputs(args) -> None:
    """Before any work: no output may replace an input, nor a file psr did not write
    (unless ``--force``); a figure is of a format psr writes."""
    from .. import files

    command = args.command
    for name in ("out", "plot", "video"):  # before any work: no output may replace an input
        if getattr(args, name, None) == "":  # '--plot ""' wrote nothing and exited 0
            raise UsageError(f"argument --{name}: an empty file name")
        if name == "out" and command == "size":
            continue  # a folder of outputs: psr size vets each file it writes there
        if getattr(args, name, None):
            # the one vetting of every output: an existing file psr did not write is not replaced unasked
            files.check_target(getattr(args, name), inputs(args), kinds=target_kinds(args, name),
                               force=getattr(args, "force", False))
    if getattr(args, "plot", None):
        suffix = Path(args.plot).suffix.lower().lstrip(".")
        if suffix not in PLOT_FORMATS:
            raise UsageError(f"argument --plot: {args.plot!r}: a figure is one of "
                             f"{', '.join('.' + f for f in PLOT_FORMATS)}")


def main(argv: list[str] | None = None) -> int:
    """Run one command; returns the exit status. Errors are one line on stderr (see the
    module docstring); ``--debug`` adds the traceback."""
    import warnings

    from .. import files
    from ..motionfile import MotionFileWarning

    argv = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in argv
    command = _command(argv)
    start = len(files.written)
    files.new_command()
    previous = files.catch_signals()

    printed = printed_json()

    def fail(status: int, message: str, err: BaseException | None = None) -> int:
        if debug and err is not None:
            import traceback

            traceback.print_exception(err, file=sys.stderr)
        line = _one_line(message)
        if command in JSON_COMMANDS and "--json" in argv and printed_json() == printed and status != 141:
            try:  # a script parsing stdout gets the refusal too (stderr's line, without the command)
                print(json.dumps({"ok": False, "error": line}))
            except OSError:
                pass
        print(f"psr{' ' + command if command else ''}: {line}", file=sys.stderr)
        return status

    try:
        if not [a for a in argv if a not in ("--debug", "--quiet")]:
            # bare psr: the commands, on stderr, and the usage error's status
            print(build_parser().format_help(), file=sys.stderr, end="")
            return 2
        args = build_parser().parse_args(argv)
        command = args.command
        from .. import progress

        progress.set_quiet(getattr(args, "quiet", False))
        _vet_outputs(args)
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            # the commands print these themselves; and numpy's floating-point warnings are
            # noise on stderr: every input is range-checked, every result checked for NaN
            warnings.simplefilter("ignore", MotionFileWarning)
            warnings.showwarning = _show_warning
            return args.run(args)
    except SystemExit as err:  # --help
        return err.code if isinstance(err.code, int) else 0
    except UsageError as err:
        return fail(2, str(err), err)
    except files.Interrupted as err:
        return fail(err.exit_status, _interrupted(start), err)
    except KeyboardInterrupt as err:
        return fail(130, _interrupted(start), err)
    except BrokenPipeError:  # the reader went away (| head): nothing to say
        return 141
    except MemoryError as err:
        return fail(1, "out of memory: the input asks for more than this machine has"
                       + (f" ({_one_line(err)})" if str(err) else ""), err)
    except RecursionError as err:
        return fail(1, f"internal error: RecursionError: {err}; run with --debug for the traceback", err)
    except (ValueError, OSError) as err:  # every psr error is a ValueError (test_inputs checks)
        if files.interrupted():  # a library turned the interrupt into an error of its own
            return fail(128 + files.interrupted(), _interrupted(start), err)
        return fail(1, _describe(err), err)
    except Exception as err:  # noqa: BLE001
        if files.interrupted():
            return fail(128 + files.interrupted(), _interrupted(start), err)
        return fail(1, f"internal error: {type(err).__name__}: {_one_line(err)}; "
                       "run with --debug for the traceback", err)
    finally:
        files.restore_signals(previous)
