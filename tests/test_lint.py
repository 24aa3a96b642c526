"""Pyflakes-level lint (undefined names, unused imports and variables) over the whole tree."""

import subprocess
import sys

from .conftest import ROOT


def test_no_pyflakes_errors():
    proc = subprocess.run([sys.executable, "-m", "ruff", "check", "--select", "F", "--output-format", "concise",
                           "src", "tests", "examples", "benchmarks", "docs"], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
