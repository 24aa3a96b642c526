"""Rigs for the studio tests built from the strip example."""

from __future__ import annotations

import copy
import io

import numpy as np
from PIL import Image as PILImage

import nwaymorph_fmt as nwm
from nwaymorph_fmt.io.assets import data_uri
from nwaymorph_fmt.model import Image, Texture

from .conftest import STRIP

# per pose: two saturated colours of a stripe pattern (far from the white page background)
_COLOURS = {"straight": ((200, 30, 30), (240, 160, 0)), "up": ((20, 60, 200), (0, 170, 170)),
            "down": ((20, 140, 40), (120, 20, 160))}


def _png(pose_id, width, height, k=1) -> bytes:
    a, b = _COLOURS[pose_id]
    width, height = k * width, k * height
    x = np.arange(width)[None, :, None]
    stripes = ((x // (12 * k)) % 2).astype(bool)
    rgb = np.where(stripes, np.array(a, np.uint8), np.array(b, np.uint8)) * np.ones((height, 1, 1), np.uint8)
    buf = io.BytesIO()
    PILImage.fromarray(rgb.astype(np.uint8), "RGB").save(buf, format="PNG")
    return buf.getvalue()


def textured_strip(folder, resolution=1):
    """The strip with one texture per pose, no fill; "straight" as a data: URI, the others as files.
    ``resolution`` > 1 stores the images at that many pixels per declared pixel (the textures
    are then minified on screen).

    Returns the path of the saved rig in ``folder``.
    """
    rig = nwm.load(STRIP)
    part = rig.parts[0]
    rest = part.shapes["straight"].vertices
    lo = rest.min(axis=0) - 8
    w, h = (np.ceil(rest.max(axis=0) - lo) + 8).astype(int)
    for pose_id, shape in part.shapes.items():
        data = _png(pose_id, w, h, resolution)
        if pose_id == "straight":
            uri = data_uri(data)
        else:
            uri = f"tex_{pose_id}.png"
            (folder / uri).write_bytes(data)
        rig.assets.append(Image(id=f"tex-{pose_id}", uri=uri, width=int(w), height=int(h)))
        shape.texture = Texture(f"tex-{pose_id}", rest - lo)
        shape.style.fill = None
    out = folder / "textured.json"
    nwm.save(rig, out)
    return out


def mixed_strip(folder, *, reverse=False):
    """The textured strip between two vector copies of it: a fill below (draw order 0) and a
    translucent fill with a stroke above (draw order 2), both shifted so they overlap it partly.
    ``reverse`` flips the draw order (for a test that the order is what is compared).

    Returns the path of the saved rig in ``folder`` (created if needed).
    """
    folder.mkdir(parents=True, exist_ok=True)
    rig = nwm.load(textured_strip(folder))
    strip = rig.parts[0]
    strip.draw_order = 1
    looks = [("below", (-40.0, 30.0), nwm.Style(fill=(0.1, 0.5, 0.9, 1.0)), 0),
             ("above", (45.0, -25.0), nwm.Style(fill=(0.95, 0.85, 0.1, 1.0), stroke=(0.1, 0.1, 0.1, 1.0),
                                                 stroke_width=3.0, opacity=0.7), 2)]
    for name, shift, style, order in looks:
        part = copy.deepcopy(strip)
        part.id, part.name, part.draw_order = name, name, order
        for shape in part.shapes.values():
            shape.vertices = shape.vertices + np.array(shift)
            shape.texture = None
            shape.style = copy.deepcopy(style)
        rig.parts.append(part)
    if reverse:
        for part in rig.parts:
            part.draw_order = 2 - part.draw_order
    out = folder / "mixed.json"
    nwm.save(rig, out)
    return out
