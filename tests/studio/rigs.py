"""Rigs for the studio tests built from the strip example."""

from __future__ import annotations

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


def _png(pose_id, width, height) -> bytes:
    a, b = _COLOURS[pose_id]
    x = np.arange(width)[None, :, None]
    stripes = ((x // 12) % 2).astype(bool)
    rgb = np.where(stripes, np.array(a, np.uint8), np.array(b, np.uint8)) * np.ones((height, 1, 1), np.uint8)
    buf = io.BytesIO()
    PILImage.fromarray(rgb.astype(np.uint8), "RGB").save(buf, format="PNG")
    return buf.getvalue()


def textured_strip(folder):
    """The strip with one texture per pose, no fill; "straight" as a data: URI, the others as files.

    Returns the path of the saved rig in ``folder``.
    """
    rig = nwm.load(STRIP)
    part = rig.parts[0]
    rest = part.shapes["straight"].vertices
    lo = rest.min(axis=0) - 8
    w, h = (np.ceil(rest.max(axis=0) - lo) + 8).astype(int)
    for pose_id, shape in part.shapes.items():
        data = _png(pose_id, w, h)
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
