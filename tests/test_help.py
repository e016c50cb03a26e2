"""The command line documents itself: every subcommand's --help has a description, an
example spelled ``psr ...``, help on every argument and every default shown."""

import argparse
import subprocess
import sys

import pytest

from psr import cli

COMMANDS = [("forward",), ("workspace",), ("inverse",), ("profile",), ("profile", "validation"),
            ("profile", "boat"), ("profile", "import"), ("export",), ("check",), ("replay",), ("forces",),
            ("size",), ("compare-imu",), ("mjcf",), ("simulate",)]


def _subparser(path):
    parser = cli.build_parser()
    for name in path:
        action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
        parser = action.choices[name]
    return parser


def test_every_command_is_covered():
    parser = cli.build_parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    assert {p[0] for p in COMMANDS} == set(action.choices)
    gen = next(a for a in action.choices["profile"]._actions if isinstance(a, argparse._SubParsersAction))
    assert {p[1] for p in COMMANDS if len(p) > 1} == set(gen.choices)


@pytest.mark.parametrize("path", COMMANDS, ids=" ".join)
def test_help_documents_every_argument(path, capsys):
    assert cli.main([*path, "--help"]) == 0
    out = capsys.readouterr().out
    parser = _subparser(path)
    assert parser.description and len(parser.description.strip().splitlines()) == 1
    assert parser.description in out.replace("\n", " ") or parser.description.split()[0] in out
    assert "example:" in parser.epilog and f"  psr {' '.join(path)} " in parser.epilog
    for action in parser._actions:
        if isinstance(action, argparse._HelpAction):
            continue
        name = "/".join(action.option_strings) or action.dest
        assert action.help and action.help.strip(), f"psr {' '.join(path)}: {name} has no help"
        shown = action.option_strings and action.default not in (None, False, argparse.SUPPRESS)
        if shown:
            assert "default" in action.help, f"psr {' '.join(path)}: {name} does not show its default"
            assert str(action.default).rstrip("0").rstrip(".") in action.help, (name, action.default, action.help)


def test_top_level_help_has_examples(capsys):
    assert cli.main(["--help"]) == 0
    out = capsys.readouterr().out
    assert "--quiet" in out and "psr forward" in out and "python -m psr" in out


def test_examples_parse():
    """Every example in the epilogs is a command line the parser accepts (the block of
    lines under "example:", up to a blank line; a note may follow it)."""
    for path in COMMANDS:
        block = _subparser(path).epilog.split("\n\n")[0]
        for line in block.splitlines()[1:]:
            words = line.split()
            assert words[0] == "psr"
            cli.build_parser().parse_args(words[1:])


def test_help_through_the_module(tmp_path):
    out = subprocess.run([sys.executable, "-m", "psr", "profile", "boat", "--help"], capture_output=True, text=True,
                         cwd=tmp_path, check=True).stdout
    assert "default jonswap" in out and "psr profile boat" in out
