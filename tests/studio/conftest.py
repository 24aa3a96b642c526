"""Studio fixtures: a copy of the strip example in a temporary folder, a running server, a browser."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from nwaymorph_fmt.studio import StudioServer, StudioSession

ROOT = Path(__file__).resolve().parents[2]
STRIP = ROOT / "examples" / "strip" / "strip.json"


@pytest.fixture
def rig_file(tmp_path):
    """A private copy of examples/strip/strip.json (tests write to it)."""
    target = tmp_path / "strip.json"
    shutil.copyfile(STRIP, target)
    return target


@pytest.fixture
def session(rig_file):
    return StudioSession(rig_file)


@pytest.fixture
def server(session):
    srv = StudioServer(session, 0, max_body=4 * 1024 * 1024).start()
    yield srv
    srv.stop()


@pytest.fixture(scope="session")
def browser(chromium_browser):
    return chromium_browser


@pytest.fixture
def page(browser, server):
    ctx = browser.new_context(viewport={"width": 1280, "height": 900})
    pg = ctx.new_page()
    errors = []
    pg.on("pageerror", lambda exc: errors.append(str(exc)))
    pg.goto(server.url)
    pg.evaluate("() => window.studio.ready")
    yield pg
    ctx.close()
    assert not errors, errors
