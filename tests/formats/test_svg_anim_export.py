"""Animated SVG exporter: SMIL structure rules, parsing, the static first frame in resvg, every
frame (SMIL evaluated per the spec, then drawn by resvg) against the closed-form rasteriser,
determinism and atomic writes."""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pytest
from lxml import etree

from nwaymorph_fmt.errors import ExportError
from nwaymorph_fmt.formats import registry
from nwaymorph_fmt.formats.svg_anim_export import (
    SvgAnimExporter,
    SvgAnimOptions,
    path_data,
    svg_document,
)

from .lottie_svg_clips import (
    shared_clip,
    shared_reference,
    textured_clip,
    vector_clip,
)
from .lottie_svg_players import resvg_rgba
from .lottie_svg_reference import compare
from .lottie_svg_smil import freeze, signature

SVG = "{http://www.w3.org/2000/svg}"
SIZE = (200, 200)
MAD, OFF = 6.0, 0.04


def _clip(kind):
    return shared_clip(kind)


@lru_cache(maxsize=None)
def _svg(kind, tolerance=None):
    return svg_document(_clip(kind), SvgAnimOptions(tolerance=tolerance))


def _reference(kind, f):
    return shared_reference(kind, f)


def _animations(data):
    root = etree.fromstring(data)
    return root, list(root.iter(SVG + "animate", SVG + "animateTransform"))


@pytest.mark.parametrize("kind", ["vector", "textured"])
@pytest.mark.parametrize("tolerance", [None, 0.25])
def test_smil_rules(kind, tolerance):
    clip = _clip(kind)
    root, anims = _animations(_svg(kind, tolerance))
    assert root.tag == SVG + "svg" and anims
    for a in anims:
        values = a.get("values").split(";")
        keys = [float(k) for k in a.get("keyTimes").split(";")]
        assert len(keys) == len(values) and keys[0] == 0.0
        assert all(0 <= x <= 1 for x in keys) and all(x < y for x, y in zip(keys, keys[1:]))
        if a.get("calcMode") == "linear":
            assert keys[-1] == 1.0
        assert len({signature(v) for v in values}) == 1 or a.get("attributeName") == "visibility"
        assert (a.get("repeatCount") == "indefinite") == clip.loop
        assert (a.get("fill") == "freeze") == (not clip.loop)
        assert " ;" not in a.get("values") and "; " not in a.get("keyTimes")
    d_anims = [a for a in anims if a.get("attributeName") == "d"]
    assert all(a.get("calcMode") == "linear" for a in d_anims)
    if kind == "vector":
        assert len(d_anims) == 2
        # the base attribute holds frame 0
        for a in d_anims:
            assert a.getparent().get("d") == a.get("values").split(";")[0]


def test_path_data_has_one_command_signature():
    a = path_data([np.zeros((4, 2)), np.ones((3, 2))])
    b = path_data([np.random.default_rng(1).normal(size=(4, 2)) * 100, np.full((3, 2), -0.0004)])
    assert signature(a) == signature(b) == "M# # L# # L# # L# # Z M# # L# # L# # Z"


@pytest.mark.parametrize("kind", ["vector", "textured"])
def test_first_frame_in_a_static_renderer(kind):
    # resvg ignores SMIL: it shows the base attributes, which are frame 0
    mad, off = compare(resvg_rgba(_svg(kind)), _reference(kind, 0))
    assert mad < MAD and off < OFF, (mad, off)


@pytest.mark.parametrize("kind", ["vector", "textured"])
@pytest.mark.parametrize("tolerance", [None, 0.25])
def test_every_sampled_frame_matches_reference(kind, tolerance):
    clip = _clip(kind)
    data = _svg(kind, tolerance)
    for f in (len(clip.frames) // 2, len(clip.frames) - 1):
        img = resvg_rgba(freeze(data, f / clip.fps + 1e-4))
        mad, off = compare(img, _reference(kind, f))
        assert mad < MAD and off < OFF, (f, mad, off)


def test_frames_differ_so_the_comparison_can_fail():
    clip = _clip("vector")
    mad, off = compare(resvg_rgba(freeze(_svg("vector"), 0.0)), _reference("vector", len(clip.frames) - 1))
    assert off > OFF


def test_flipbook_mode(monkeypatch):
    import nwaymorph_fmt.render as render

    clip = _clip("vector")

    def fake_render(rig, frame, size):
        i = clip.frames.index(frame)
        img = np.zeros((size[1], size[0], 4), np.uint8)
        img[..., 0] = 10 * i
        img[..., 3] = 255
        return img

    monkeypatch.setattr(render, "render_frame", fake_render, raising=False)
    data = svg_document(clip, {"mode": "frames"})
    root, anims = _animations(data)
    assert len(root.findall(SVG + "image")) == len(clip.frames)
    for f in (0, 3, len(clip.frames) - 1):
        img = resvg_rgba(freeze(data, f / clip.fps + 1e-4))
        assert abs(int(img[100, 100, 0]) - 10 * f) <= 1 and img[100, 100, 3] == 255


def test_deterministic_and_atomic(tmp_path):
    out = tmp_path / "a.svg"
    SvgAnimExporter().write(_clip("textured"), out)
    first = out.read_bytes()
    assert SvgAnimExporter().write(textured_clip(), out)["bytes"] == len(first)
    assert out.read_bytes() == first
    bad = textured_clip()
    bad.frames[2].parts["skin"].vertices[:] = np.inf
    with pytest.raises(ExportError):
        SvgAnimExporter().write(bad, out)
    assert out.read_bytes() == first and [p.name for p in tmp_path.iterdir()] == ["a.svg"]


def test_reduction_reports_bytes_saved(tmp_path):
    clip = vector_clip(frames=48, fps=24.0)
    report = SvgAnimExporter().write(clip, tmp_path / "r.svg", {"tolerance": 0.25})
    assert report["bytes_saved"] > 0 and report["bytes_exact"] - report["bytes"] == report["bytes_saved"]


def test_bad_options():
    with pytest.raises(ExportError):
        SvgAnimOptions(grow=-1)
    with pytest.raises(ExportError, match="unknown option"):
        svg_document(_clip("vector"), {"fps": 3})


def test_registered_through_entry_points():
    exporter = registry.get("exporters", "svg")
    assert isinstance(exporter, SvgAnimExporter)
    assert registry.for_filename("exporters", "walk.svg").id == "svg"


def test_size_scales_through_viewbox():
    data = svg_document(_clip("vector"), {"size": (100, 100)})
    root = etree.fromstring(data)
    assert (root.get("width"), root.get("height"), root.get("viewBox")) == ("100", "100", "0 0 200 200")
    small = resvg_rgba(data)
    assert small.shape == (100, 100, 4)
    full = resvg_rgba(_svg("vector")).astype(float)
    halved = full.reshape(100, 2, 100, 2, 4).mean(axis=(1, 3))
    assert np.abs(halved[..., 3] - small[..., 3]).mean() < 4
    with pytest.raises(ExportError):
        SvgAnimOptions(size=(0, 10))


@pytest.mark.parametrize("kind", ["vector", "textured"])
@pytest.mark.parametrize("size, scale", [((300, 150), None), ((120, 160), None), (None, 0.5)])
def test_size_and_scale_place_the_canvas_like_the_renderer(kind, size, scale):
    from nwaymorph_fmt.render import render_frame

    clip = _clip(kind)
    img = resvg_rgba(svg_document(clip, {"size": size, "scale": scale}))
    ref = render_frame(clip.rig, clip.frames[0], size=size, scale=scale)
    assert img.shape == ref.shape
    mad, off = compare(img, ref)
    assert mad < MAD and off < OFF, (mad, off)
