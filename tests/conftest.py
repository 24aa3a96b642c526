"""Shared fixtures: paths to the committed test data and examples."""

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data"
EXAMPLES = ROOT / "examples"


@pytest.fixture
def square_path():
    return DATA / "rigs" / "valid" / "square.json"


@pytest.fixture(scope="session")
def chromium_browser():
    """One headless Chromium for the whole run, shared by every browser test module.

    Playwright's sync API runs one instance per thread at a time: a second ``sync_playwright()``
    while another module's is still open fails, so modules take pages from this one.
    """
    from .browser import chromium

    with chromium() as browser:
        yield browser
