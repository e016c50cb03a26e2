"""Plain helpers and constants the test modules share (fixtures live in conftest.py).

Not a test module: a test module never imports another (tools/architecture.py).
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

from psr import workspace as ws
from psr.cli import main

# -- the workspace (tests/test_workspace.py, tests/test_boundary_area.py) ---------------

#: The paper's scoring polygon (Fig. 3b), (roll, pitch) degrees.
PAPER_POLYGON = [(-3.84, 54.0), (3.84, 54.0), (44.02, -29.71), (38.26, -38.0), (-38.26, -38.0), (-44.02, -29.71)]
#: The slider grid of conftest.py's ``sweeps`` (100 heights a side keeps them fast).
COARSE = ws.SliderGrid(n=100)

#: (design name in ``sweeps``, constraints): workspaces of every shape the area must handle.
CASES = [
    ("nominal", ws.Constraints(eq16=None)),                       # folded corners (kinematic lock)
    ("nominal", ws.Constraints()),
    ("built", ws.Constraints(ball_joint=True)),
    ("fig3b", ws.Constraints()),                                  # disjoint
    ("fig3b", ws.Constraints(eq15=True, eq16=None)),              # holes
    ("small platform", ws.Constraints(eq14=False, eq16=None)),
    ("big platform", ws.Constraints(eq16=None)),
]


# -- hostile inputs to the export (tests/test_hostile_*.py; the world fixture: conftest.py)

def snapshot(folder: Path) -> dict:
    """Every file below ``folder`` with its bytes (symlinks as their target text)."""
    out = {}
    for p in sorted(folder.rglob("*")):
        if p.is_symlink():
            out[str(p)] = ("link", os.readlink(p))
        elif p.is_file():
            out[str(p)] = p.read_bytes()
    return out


def run(argv, capsys) -> tuple[int, str, str]:
    code = main([str(a) for a in argv])
    cap = capsys.readouterr()
    return code, cap.out, cap.err


def one_line(err: str) -> str:
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1, f"expected one line on stderr, got {err!r}"
    assert "Traceback" not in err
    return lines[0]


def rehash(text: str, prefix: str = "#") -> str:
    """A file's text with its sha256 line recomputed: what an attacker can always do."""
    lines = text[:-1].split("\n")
    k = next(i for i, line in enumerate(lines) if line.startswith(f"{prefix} sha256:"))
    rest = lines[:k] + lines[k + 1:]
    digest = hashlib.sha256("".join(line + "\n" for line in rest).encode()).hexdigest()
    return "\n".join(rest[:k] + [f"{prefix} sha256: {digest}"] + rest[k:]) + "\n"


def edit_header(text: str, key: str, value, prefix: str = "#") -> str:
    out = []
    for line in text.split("\n"):
        if line.startswith(f"{prefix} {key}:"):
            line = f"{prefix} {key}: {json.dumps(value)}"
        out.append(line)
    return "\n".join(out)
