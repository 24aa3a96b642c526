"""Draw docs/pictures/mapping-lbend.png: one compatible mesh of an L-bend in five poses.

Usage: python docs/pictures/make_mapping_figure.py
"""

from __future__ import annotations

import io
import sys
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from nwaymorph_fmt.io.atomic import write_bytes_atomic  # noqa: E402
from nwaymorph_fmt.mapping import build_rig_with_report  # noqa: E402
from tests.mapping.shapes import bent_strip  # noqa: E402


def main():
    outlines, markers = {}, {}
    for i, angle in enumerate((0, 40, 80, 120, 160)):
        pts, mk = bent_strip(angle, n=200 + 6 * i)
        outlines[f"bend{angle}"], markers[f"bend{angle}"] = pts, mk
    positions = {p: (float(i), 0.0) for i, p in enumerate(outlines)}
    rig, report = build_rig_with_report(outlines, positions, markers, max_area=300.0)
    part = rig.parts[0]
    cell, pad = 300, 20
    img = Image.new("RGB", (cell * len(outlines), cell), "white")
    draw = ImageDraw.Draw(img)
    for k, (pid, shape) in enumerate(part.shapes.items()):
        v = shape.vertices
        lo, hi = v.min(axis=0), v.max(axis=0)
        s = (cell - 2 * pad) / max(hi - lo)
        xy = (v - lo) * s + pad + [k * cell, 0]
        for tri in part.triangles:
            draw.polygon([tuple(xy[j]) for j in tri], fill=(220, 232, 250), outline=(60, 90, 160))
        loop = part.boundary[0]
        draw.line([tuple(xy[j]) for j in np.r_[loop, loop[:1]]], fill=(0, 0, 0), width=2)
        for j in part.correspondence.markers[pid]:
            x, y = xy[j]
            draw.ellipse([x - 4, y - 4, x + 4, y + 4], fill=(200, 30, 30))
        draw.text((k * cell + 8, cell - 18), pid, fill=(0, 0, 0))
    buf = io.BytesIO()
    img.save(buf, format="PNG", optimize=True)
    out = Path(__file__).with_name("mapping-lbend.png")
    write_bytes_atomic(out, buf.getvalue())
    p = report.parts[0]
    print(f"{out}: {p.vertices} vertices, {p.triangles} triangles, {p.steiner} Steiner, "
          f"min angle {p.min_angle_deg:.1f} deg")


if __name__ == "__main__":
    main()
