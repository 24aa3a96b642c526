"""Studio fixtures: a copy of the strip example in a temporary folder, a running server, a browser."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from nwaymorph_fmt.studio import StudioServer, StudioSession

ROOT = Path(__file__).resolve().parents[2]
STRIP = ROOT / "examples" / "strip" / "strip.json"
CHROMIUM = "/usr/bin/chromium"
# WebGL without a GPU: ANGLE on SwiftShader (software Vulkan), allowed explicitly (Chromium
# otherwise keeps the software fallback only while it is not deprecated; Playwright happens to
# add --enable-unsafe-swiftshader too). --disable-gpu does not turn WebGL off here (checked:
# the page still gets "ANGLE (Google, Vulkan 1.3.0 (SwiftShader Device ...))"); --use-gl=swiftshader does.
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run"]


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
def browser():
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        yield b
        b.close()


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
