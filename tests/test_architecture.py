"""The package's structure (docs/architecture.md), counted by tools/architecture.py: layers
that never import upward, no cycle, no private name across modules, no module over 600
lines or function over 100, no Snakemake in the library, no test importing another."""

import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))

import architecture  # noqa: E402
import pytest  # noqa: E402


@pytest.fixture(scope="module")
def report():
    """The count of the repository as it is (about 2 s: every file parsed once)."""
    return architecture.check(ROOT)


def test_the_package_keeps_its_layers(report):
    assert not report.violations, "\n".join(f"{kind}: {text}" for kind, text in report.violations)


def test_every_module_is_in_a_layer_and_the_model_never_reads_the_config(report):
    config = architecture.layer_of("config")
    for name, deps in report.edges.items():
        assert architecture.layer_of(name) is not None, name
        if architecture.layer_of(name) < config:
            assert not any(d == "config" or d.startswith("config.") for d in deps), (name, deps)


def _write(root: Path, files: dict[str, str]) -> None:
    for rel, text in files.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text))


def test_the_count_finds_each_kind_of_violation(tmp_path):
    """A package built to break every rule once: the count names each break."""
    long_body = "\n".join(f"    x{i} = {i}" for i in range(101))
    _write(tmp_path, {
        "psr/__init__.py": "",
        "psr/validation.py": "from . import config\n",            # upward: bottom imports config
        "psr/config.py": "from .validation import _hidden\n",     # private name, and a cycle
        "psr/design.py": f"def big():\n{long_body}\n",            # a function over 100 lines
        "psr/forward.py": "import snakemake\n" + "\n" * 600,      # Snakemake; over 600 lines
        "psr/workspace.py": "from . import design\ndesign._secret\n",
        "psr/stray.py": "",                                       # in no layer
        "tests/test_a.py": "from test_b import fixture\n",
        "tests/test_b.py": "from psr import design\ndesign._x = 1\n",
    })
    report = architecture.check(tmp_path)
    text = "\n".join(f"{kind}: {t}" for kind, t in report.violations)
    kinds = {kind for kind, _ in report.violations}
    assert kinds == {"upward", "private", "cycle", "function size", "module size", "snakemake", "layer",
                     "test import"}, text
    assert "validation (validation) imports config (config)" in text
    assert "imports private validation._hidden" in text
    assert "uses private design._secret" in text
    assert "uses private psr.design._x" in text
    assert "big() 102 lines" in text
    assert "import cycle: config -> validation" in text


def test_type_checking_imports_are_no_edge(tmp_path):
    _write(tmp_path, {
        "psr/__init__.py": "",
        "psr/validation.py": """\
            from typing import TYPE_CHECKING
            if TYPE_CHECKING:
                from . import config
            """,
        "psr/config.py": "from . import validation\n",
    })
    assert architecture.check(tmp_path).violations == []
