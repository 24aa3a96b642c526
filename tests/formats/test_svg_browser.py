"""Animated SVG in a real browser: headless Chromium (Debian package ``chromium``, driven by
PyPI ``playwright`` with ``executable_path``, no browser download) paused at frame times with
``pauseAnimations()`` / ``setCurrentTime(t)``, screenshots against the closed-form reference
and the project renderer.

This is the check that browsers interpolate our ``d`` values and compose the
``animateTransform`` chain (first ``replace``, then ``sum``) as intended.
"""

from __future__ import annotations

import io

import numpy as np
import pytest
from PIL import Image

from nwaymorph_fmt.formats.svg_anim_export import svg_document
from nwaymorph_fmt.render import render_frame

from .lottie_svg_clips import (
    shared_clip,
    shared_reference,
)
from .lottie_svg_reference import compare

SIZE = (200, 200)
MAD, OFF = 6.0, 0.04


@pytest.fixture(scope="module")
def page(chromium_browser):
    pg = chromium_browser.new_page(viewport={"width": SIZE[0], "height": SIZE[1]})
    yield pg
    pg.close()


def _clip(kind):
    return shared_clip(kind)


def _shot(page, t):
    state = page.evaluate(
        f"() => {{ const s = document.documentElement; s.pauseAnimations(); s.setCurrentTime({t!r});"
        " return [s.animationsPaused(), s.getCurrentTime()]; }")
    assert state[0] and abs(state[1] - t) < 1e-5  # float32 in Chromium
    page.wait_for_timeout(30)
    png = page.locator("svg").screenshot(omit_background=True)
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGBA"))


@pytest.mark.parametrize("kind", ["vector", "textured"])
def test_chromium_plays_the_frames(page, kind, tmp_path):
    clip = _clip(kind)
    path = tmp_path / f"{kind}.svg"
    path.write_bytes(svg_document(clip))
    page.goto(path.as_uri())
    for f in (0, len(clip.frames) // 2, len(clip.frames) - 1):
        # a hair after the frame time: discrete keys switch at their (rounded) key time
        img = _shot(page, f / clip.fps + 1e-4)
        assert img.shape[:2] == SIZE[::-1]
        mad, off = compare(img, shared_reference(kind, f))
        assert mad < MAD and off < OFF, (kind, f, mad, off)
        mad, off = compare(img, render_frame(clip.rig, clip.frames[f], size=SIZE))
        assert mad < MAD and off < OFF, ("renderer", kind, f, mad, off)


def test_chromium_loops_back_to_the_first_frame(page, tmp_path):
    clip = _clip("vector")
    path = tmp_path / "loop.svg"
    path.write_bytes(svg_document(clip))
    page.goto(path.as_uri())
    first = _shot(page, 1e-4)
    again = _shot(page, len(clip.frames) / clip.fps + 1e-4)  # one full period later
    assert compare(first, again)[1] < 0.001
    later = _shot(page, (len(clip.frames) - 1) / clip.fps + 1e-4)
    assert compare(first, later)[1] > OFF  # and it did move in between
