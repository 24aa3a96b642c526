"""Small generated rigs and reference frames for examples, benchmarks and tests.

:func:`grid_rig` builds a square grid part (vector or textured) with a rest pose and a bent
pose; :func:`linear_blend_frame` makes a :class:`~nwaymorph_fmt.solve.frame.Frame` by blending
the pose shapes linearly (not the rigid N-way interpolation: a solver-free reference for
previews and rendering tests).
"""

from __future__ import annotations

import base64

import numpy as np

from ..model import Image, Path, PathKey, Style, Texture, rig_from_meshes
from ..model.style import blend_styles
from ..solve.frame import Frame, PartFrame
from .raster import encode_png

__all__ = ["grid_mesh", "checker_image", "png_data_uri", "grid_rig", "linear_blend_frame", "TwoPoseBlend"]


def grid_mesh(cells_x, cells_y, width, height, origin=(0.0, 0.0)):
    """A regular grid of ``cells_x * cells_y`` squares, each split into two triangles.

    Returns
    -------
    vertices : ((cells_x + 1) * (cells_y + 1), 2) float ndarray
    triangles : (2 * cells_x * cells_y, 3) int64 ndarray
        Positive signed area in y-down coordinates.
    """
    xs = np.linspace(0.0, width, cells_x + 1) + origin[0]
    ys = np.linspace(0.0, height, cells_y + 1) + origin[1]
    gx, gy = np.meshgrid(xs, ys)
    vertices = np.stack([gx.ravel(), gy.ravel()], axis=1)
    idx = np.arange((cells_x + 1) * (cells_y + 1)).reshape(cells_y + 1, cells_x + 1)
    a, b = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel()
    c, d = idx[1:, 1:].ravel(), idx[1:, :-1].ravel()
    # (b - a) x (c - a) > 0 with y down: a top-left, b top-right, c bottom-right
    triangles = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)]).astype(np.int64)
    return vertices, triangles


def checker_image(width, height, cell, color_a, color_b):
    """An RGBA checkerboard, (height, width, 4) uint8; colours are 4-tuples of 0..255."""
    yy, xx = np.mgrid[0:height, 0:width]
    odd = ((xx // cell) + (yy // cell)) % 2 == 1
    return np.where(odd[..., None], np.array(color_b, np.uint8), np.array(color_a, np.uint8)).astype(np.uint8)


def png_data_uri(rgba) -> str:
    """A ``data:image/png;base64,...`` URI of an RGBA array."""
    return "data:image/png;base64," + base64.b64encode(encode_png(rgba)).decode("ascii")


def grid_rig(cells=8, size=64.0, *, textured=False, bend=0.25, texture_size=None, fps=24.0, duration=1.0,
             loop=False):
    """A one-part grid rig with poses ``rest`` at (0, 0) and ``bent`` at (1, 0) and a path ``sweep``.

    Parameters
    ----------
    cells : int
        Grid cells per side (``2 * cells**2`` triangles).
    size : float
        Side of the square in canvas units; the canvas is ``2 * size`` square, the grid at
        ``size / 2``.
    textured : bool
        Give each pose a checker texture (different colours per pose) over the grid.
    bend : float
        How far the ``bent`` pose shears the grid, as a fraction of ``size``.
    texture_size : int, optional
        Texture side in pixels (default ``size``).
    fps, duration, loop
        Of the path ``sweep`` from the rest pose to the bent pose.

    Returns
    -------
    Rig
    """
    origin = (size / 2, size / 2)
    rest, triangles = grid_mesh(cells, cells, size, size, origin)
    t = (rest[:, 1] - origin[1]) / size
    bent = rest.copy()
    bent[:, 0] += bend * size * t * t
    styles = {"rest": Style(fill=(0.9, 0.3, 0.1, 1.0)), "bent": Style(fill=(0.1, 0.3, 0.9, 1.0))}
    rig = rig_from_meshes(triangles, {"rest": rest, "bent": bent}, {"rest": (0.0, 0.0), "bent": (1.0, 0.0)})
    rig.canvas.width = rig.canvas.height = 2.0 * size
    part = rig.parts[0]
    for pid, shape in part.shapes.items():
        shape.style = styles[pid]
    if textured:
        n = int(texture_size or size)
        colors = {"rest": ((240, 200, 40, 255), (30, 30, 30, 255)), "bent": ((40, 160, 240, 255), (250, 250, 250, 255))}
        for pid, shape in part.shapes.items():
            img = checker_image(n, n, max(1, n // 8), *colors[pid])
            rig.assets.append(Image(id=f"tex_{pid}", uri=png_data_uri(img), width=n, height=n))
            shape.texture = Texture(image=f"tex_{pid}", uv=(rest - origin) * (n / size))
    rig.paths.append(Path("sweep", keys=[PathKey(0.0, (0.0, 0.0), easing="ease_in_out"), PathKey(duration, (1.0, 0.0))],
                          fps=fps, loop=loop))
    return rig


def linear_blend_frame(rig, weights, texture_weights=None, point=(0.0, 0.0)) -> Frame:
    """A frame whose vertices and styles are the ``weights``-blend of the pose shapes.

    Parameters
    ----------
    rig : Rig
    weights : (N,) float array_like
        Per pose, in rig pose order.
    texture_weights : (N,) float array_like, optional
        Default ``weights``.
    point : (u, v)
        Recorded in the frame.

    Returns
    -------
    Frame
    """
    w = np.asarray(weights, dtype=np.float64)
    tw = w if texture_weights is None else np.asarray(texture_weights, dtype=np.float64)
    parts = {}
    for part in rig.parts:
        shapes = [part.shapes[p.id] for p in rig.poses]
        vertices = np.einsum("n,nvk->vk", w, np.stack([s.vertices for s in shapes]))
        parts[part.id] = PartFrame(vertices=vertices, style=blend_styles([s.style for s in shapes], w),
                                   texture_weights=tw.copy())
    return Frame(point=(float(point[0]), float(point[1])), weights=w.copy(), parts=parts)


class TwoPoseBlend:
    """A solver-free stand-in for ``Interpolator`` on two-pose rigs (previews, tests).

    ``frames(points)`` projects each point on the segment from pose 0 to pose 1 and returns
    :func:`linear_blend_frame` with the weights ``(1 - s, s)``, ``s`` clipped to [0, 1].

    Raises
    ------
    ExportError
        If the rig does not have exactly two poses at distinct positions.
    """

    def __init__(self, rig):
        from ..errors import ExportError

        p = rig.positions
        if len(p) != 2 or np.allclose(p[0], p[1]):
            raise ExportError("TwoPoseBlend needs a rig with two poses at distinct positions")
        self.rig, self._a, self._d = rig, p[0], p[1] - p[0]

    def frames(self, points):
        """One frame per (u, v) row of ``points`` ((F, 2) array_like)."""
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        s = np.clip((pts - self._a) @ self._d / (self._d @ self._d), 0.0, 1.0)
        return [linear_blend_frame(self.rig, [1.0 - si, si], point=tuple(pt)) for si, pt in zip(s, pts)]
