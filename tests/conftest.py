"""Shared fixtures: paths to the committed test data and examples."""

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data"
EXAMPLES = ROOT / "examples"


@pytest.fixture
def square_path():
    return DATA / "rigs" / "valid" / "square.json"
