"""Studio fixtures: a copy of the strip example in a temporary folder, a running server, a browser.

TEMPORARY: ``standin_interpolator`` is a Shepard-weighted linear blend used only until the real
``nwaymorph_fmt.solve.Interpolator`` lands on main; it is never shipped in src.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from nwaymorph_fmt.model.style import blend_styles
from nwaymorph_fmt.solve.frame import Frame, PartFrame
from nwaymorph_fmt.studio import StudioServer, StudioSession

ROOT = Path(__file__).resolve().parents[2]
STRIP = ROOT / "examples" / "strip" / "strip.json"
CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run"]


class StandinInterpolator:
    """TEMPORARY stand-in: inverse-distance weights, linear vertex blend."""

    def __init__(self, rig, mode="rigid", shear_limiting=True):
        self.rig, self.mode, self.shear_limiting = rig, mode, shear_limiting
        self.positions = rig.positions

    def weight_array(self, points):
        q = np.asarray(points, dtype=float).reshape(-1, 2)
        d2 = ((q[:, None, :] - self.positions[None]) ** 2).sum(-1)
        w = 1.0 / np.maximum(d2, 1e-300)
        return w / w.sum(axis=1, keepdims=True)

    def frame(self, point):
        w = self.weight_array(point)[0]
        parts = {}
        for part in self.rig.parts:
            shapes = [part.shapes[p] for p in self.rig.pose_ids]
            verts = sum(wi * s.vertices for wi, s in zip(w, shapes))
            parts[part.id] = PartFrame(verts, blend_styles([s.style for s in shapes], w), w.copy())
        return Frame((float(point[0]), float(point[1])), w, parts)

    def frames(self, points):
        return [self.frame(p) for p in np.asarray(points, dtype=float).reshape(-1, 2)]


def standin_interpolator(rig, mode, shear_limiting):
    return StandinInterpolator(rig, mode, shear_limiting)


@pytest.fixture
def rig_file(tmp_path):
    """A private copy of examples/strip/strip.json (tests write to it)."""
    target = tmp_path / "strip.json"
    shutil.copyfile(STRIP, target)
    return target


@pytest.fixture
def session(rig_file):
    return StudioSession(rig_file, interpolator_factory=standin_interpolator)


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
