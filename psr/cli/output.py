"""What the commands print and write: one JSON object, the kinds of file an output may
replace, the figure formats."""

from __future__ import annotations

import json

from ..quoting import json_safe

#: The commands whose --json promises one JSON object on stdout, a refusal included
#: (docs/export.md): ``{"ok": false, "error": ...}`` when they print none of their own.
JSON_COMMANDS = ("check", "export", "replay", "forces", "simulate")
_printed_json = []  # the objects the commands printed: a refusal after a report prints no second


def print_json(obj) -> None:
    """Print ``obj`` as one JSON object (non-finite numbers as null), counted."""
    print(json.dumps(json_safe(obj)))
    _printed_json.append(True)


def printed_json() -> int:
    """How many objects :func:`print_json` has printed in this process."""
    return len(_printed_json)


#: The kinds of file (psr.files.KIND_NAMES) each command's outputs may replace unasked.
OUTPUT_KINDS = {("profile", "out"): ("profile",), ("export", "out"): ("steps", "gcode"), ("mjcf", "out"): ("mjcf",),
                "plot": ("figure",), "video": ("figure",)}
PLOT_FORMATS = ("png", "pdf", "svg", "jpg", "jpeg")


def target_kinds(args, name: str) -> tuple:
    """The kinds of psr file option ``--name`` of ``args.command`` may replace."""
    return OUTPUT_KINDS.get((args.command, name)) or OUTPUT_KINDS.get(name)
