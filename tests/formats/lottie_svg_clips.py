"""Test clips built directly from Frame objects, with closed-form geometry, as
:class:`nwaymorph_fmt.anim.Clip` (``solved`` re-solves them with the project's solver)."""

from __future__ import annotations

import base64
import io
from functools import lru_cache

import numpy as np
from PIL import Image as PILImage

from nwaymorph_fmt.anim import Clip
from nwaymorph_fmt.model import (
    Canvas,
    Image,
    Part,
    Pose,
    Rig,
    Shape,
    Style,
    Texture,
    boundary_loops,
)
from nwaymorph_fmt.solve.frame import Frame, PartFrame

__all__ = ["Clip", "grid_mesh", "vector_clip", "textured_clip", "texture_images", "rotation", "solved", "shared_clip",
           "shared_reference"]


def rotation(theta):
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s], [s, c]])


def grid_mesh(n, lo, hi, hole=False):
    """An n x n cell grid over [lo, hi]^2 (optionally without its middle cells); positive triangles."""
    xs = np.linspace(lo, hi, n + 1)
    verts = np.array([(x, y) for y in xs for x in xs], dtype=float)
    tris = []
    mid = range(n // 3, n - n // 3) if hole else range(0)
    for j in range(n):
        for i in range(n):
            if i in mid and j in mid:
                continue
            a, b, c, d = j * (n + 1) + i, j * (n + 1) + i + 1, (j + 1) * (n + 1) + i, (j + 1) * (n + 1) + i + 1
            tris += [(a, c, b), (b, c, d)]  # (c - a) x (b - a) ordering gives positive area y-down
    tris = np.array(tris, dtype=np.int64)
    e1 = verts[tris[:, 1]] - verts[tris[:, 0]]
    e2 = verts[tris[:, 2]] - verts[tris[:, 0]]
    cross = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    tris[cross < 0] = tris[cross < 0][:, [0, 2, 1]]
    used = np.unique(tris)
    remap = -np.ones(len(verts), dtype=np.int64)
    remap[used] = np.arange(len(used))
    return verts[used], remap[tris]


def _lerp_color(a, b, s):
    return tuple(float(x) for x in (1 - s) * np.asarray(a) + s * np.asarray(b))


def vector_clip(frames=12, fps=12.0, loop=True, size=200):
    """Two vector parts: a square morphing into a rotated rectangle (bottom), a ring on top.

    The bottom part's fill goes red -> blue, stroke width 2 -> 5, opacity 1 -> 0.8; the ring is
    translated and has a hole.
    """
    sq_v, sq_t = grid_mesh(3, 50.0, 130.0)
    ring_v, ring_t = grid_mesh(3, 0.0, 60.0, hole=True)
    s = np.linspace(0.0, 1.0, frames)
    poses = [Pose("a", position=(0, 0)), Pose("b", position=(1, 0))]
    red = Style(fill=(0.9, 0.1, 0.1, 1.0), stroke=(0, 0, 0, 1), stroke_width=2.0, opacity=1.0)
    blue = Style(fill=(0.1, 0.2, 0.9, 1.0), stroke=(0, 0, 0, 1), stroke_width=5.0, opacity=0.8)
    green = Style(fill=(0.1, 0.7, 0.2, 0.9), stroke=None)
    c = np.array([90.0, 90.0])

    def square(k):
        m = rotation(0.6 * k) @ np.diag([1.0 + 0.3 * k, 1.0 - 0.4 * k])
        return (sq_v - c) @ m.T + c + np.array([10.0, 5.0]) * k

    def ring(k):
        return ring_v + np.array([100.0 - 60 * k, 110.0 - 20 * k])

    sq = Part("square", triangles=sq_t, shapes={"a": Shape(square(0), red), "b": Shape(square(1), blue)},
              draw_order=0, boundary=boundary_loops(sq_t))
    rg = Part("ring", triangles=ring_t, shapes={"a": Shape(ring(0), green), "b": Shape(ring(1), green)},
              draw_order=1, boundary=boundary_loops(ring_t))
    rig = Rig(poses=poses, parts=[rg, sq], canvas=Canvas(size, size))  # list order != draw order
    out = []
    for k in s:
        st = Style(fill=_lerp_color(red.fill, blue.fill, k), stroke=(0.0, 0.0, 0.0, 1.0),
                   stroke_width=2.0 + 3.0 * k, opacity=1.0 - 0.2 * k)
        w = np.array([1 - k, k])
        out.append(Frame((float(k), 0.0), w, {
            "ring": PartFrame(ring(k), Style(fill=green.fill), w),
            "square": PartFrame(square(k), st, w),
        }))
    times = np.arange(frames) / fps
    return Clip(rig, "morph", fps, loop, times, np.stack([s, np.zeros_like(s)], axis=1), out)


def texture_images(size=64):
    """Two smooth RGB test textures (opaque), as (H, W, 4) uint8 arrays."""
    y, x = np.mgrid[0:size, 0:size] / (size - 1)
    a = np.stack([255 * x, 255 * y, 160 + 0 * x, 255 + 0 * x], axis=-1)
    b = np.stack([255 * (1 - y), 80 + 100 * x, 255 * y, 255 + 0 * x], axis=-1)
    return [np.round(a).astype(np.uint8), np.round(b).astype(np.uint8)]


def _data_uri(rgba):
    buf = io.BytesIO()
    PILImage.fromarray(rgba, "RGBA").save(buf, format="PNG")
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode("ascii")


def textured_clip(frames=6, fps=6.0, n=3, size=200, tex=64):
    """One textured part (n x n grid, 2 poses with their own textures) bending and rotating.

    Texture weights go from (1, 0) to (0, 1); the rest uv is the grid scaled to the texture.
    """
    verts, tris = grid_mesh(n, 0.0, 1.0)
    uv = verts * (tex - 1)
    images = texture_images(tex)
    assets = [Image(f"tex{i}", _data_uri(img), tex, tex) for i, img in enumerate(images)]
    s = np.linspace(0.0, 1.0, frames)

    def warp(k):
        p = verts * 110.0
        p = p + np.stack([12.0 * k * np.sin(np.pi * verts[:, 1]), 0 * p[:, 0]], axis=1)
        return (p - 55.0) @ rotation(0.5 * k).T + np.array([100.0, 100.0])

    shapes = {"a": Shape(warp(0), texture=Texture("tex0", uv)), "b": Shape(warp(1), texture=Texture("tex1", uv))}
    part = Part("skin", triangles=tris, shapes=shapes, boundary=boundary_loops(tris))
    rig = Rig(poses=[Pose("a", position=(0, 0)), Pose("b", position=(1, 0))], parts=[part],
              canvas=Canvas(size, size), assets=assets)
    out = [Frame((float(k), 0.0), np.array([1 - k, k]),
                 {"skin": PartFrame(warp(k), Style(fill=None), np.array([1 - k, k]))}) for k in s]
    return Clip(rig, "bend", fps, False, np.arange(frames) / fps, np.stack([s, 0 * s], axis=1), out)


def solved(clip):
    """The same clip with frames from the project's solver (``Interpolator``) at its points."""
    from nwaymorph_fmt.solve.interpolator import Interpolator

    frames = Interpolator(clip.rig).frames(clip.points)
    return Clip(clip.rig, clip.path_id, clip.fps, clip.loop, clip.times, clip.points, frames)


@lru_cache(maxsize=None)
def shared_clip(kind):
    """The default ``vector`` or ``textured`` clip, built once per test run (never mutate it)."""
    return {"vector": vector_clip, "textured": textured_clip}[kind]()


@lru_cache(maxsize=None)
def shared_reference(kind, f):
    """Closed-form reference image of frame ``f`` of ``shared_clip(kind)`` at 200 x 200, cached."""
    from .lottie_svg_reference import reference_frame

    tex = {f"tex{i}": im for i, im in enumerate(texture_images())}
    return reference_frame(shared_clip(kind), f, (200, 200), ss=3, textures=tex)
