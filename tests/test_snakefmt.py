"""The Snakemake files are formatted as snakefmt formats them (pyproject.toml's
[tool.snakefmt]: line length 120, directives in the order written)."""

from pathlib import Path
import shutil
import subprocess
import sys

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _snakefmt():
    found = Path(sys.executable).with_name("snakefmt")
    return str(found) if found.exists() else shutil.which("snakefmt")


@pytest.mark.skipif(_snakefmt() is None, reason="snakefmt is not installed (pip install -e '.[test]')")
def test_snakemake_files_are_formatted():
    files = ["Snakefile", *sorted(str(p.relative_to(ROOT)) for p in (ROOT / "workflow" / "rules").glob("*.smk"))]
    run = subprocess.run([_snakefmt(), "--check", "--config", str(ROOT / "pyproject.toml"), *files], cwd=ROOT,
                         capture_output=True, text=True)
    assert run.returncode == 0, f"snakefmt --check failed (run snakefmt {' '.join(files)}):\n{run.stderr[-3000:]}"
