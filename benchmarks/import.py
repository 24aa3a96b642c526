"""Time the importers on generated drawings and print medians as JSON.

    python benchmarks/import.py [--layers 8] [--curves 40] [--image 1024] [--repeat 5]

SVG: an Inkscape-style document with ``--layers`` layers, each holding one closed path of
``--curves`` cubic Béziers (a wobbly star) inside a transformed group. Baseline: svgelements
parsing the same file (``SVG.parse``, which composes transforms but does not flatten). Bitmap:
a ``--image`` square RGBA PNG of a blob with a hole. Baseline: decoding the PNG with Pillow.
Ratios are importer / baseline, medians over repeats, measured in the same run.
"""

import argparse
import io
import json
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
import svgelements as se
from PIL import Image

from nwaymorph_fmt.formats.bitmap_import import BitmapImportOptions, read_bitmap
from nwaymorph_fmt.formats.svg_import import SvgImportOptions, read_svg


def star_path(n_curves, phase):
    t = np.linspace(0, 2 * np.pi, n_curves + 1)[:-1] + phase
    r = 300 + 60 * np.sin(5 * t + phase)
    pts = np.c_[500 + r * np.cos(t), 500 + r * np.sin(t)]
    tangent = np.roll(pts, -1, axis=0) - np.roll(pts, 1, axis=0)
    parts = [f"M {pts[0, 0]:.3f},{pts[0, 1]:.3f}"]
    for k in range(n_curves):
        a, b = pts[k], pts[(k + 1) % n_curves]
        c1, c2 = a + tangent[k] / 6, b - tangent[(k + 1) % n_curves] / 6
        parts.append(f"C {c1[0]:.3f},{c1[1]:.3f} {c2[0]:.3f},{c2[1]:.3f} {b[0]:.3f},{b[1]:.3f}")
    return " ".join(parts) + " Z"


def make_svg(layers, curves):
    body = "".join(
        f'<g inkscape:groupmode="layer" inkscape:label="pose{k}" id="layer{k}">'
        f'<g transform="rotate({3 * k} 500 500) scale(0.9)"><path id="p{k}" nwaymorph:part="body" '
        f'd="{star_path(curves, 0.1 * k)}" style="fill:#c84;stroke:#222;stroke-width:2"/></g></g>'
        for k in range(layers))
    return ('<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" '
            f'xmlns:nwaymorph="urn:nwaymorph:rig:1" width="1000" height="1000" viewBox="0 0 1000 1000">{body}</svg>')


def make_png(size):
    y, x = np.mgrid[0:size, 0:size] / size
    r = np.hypot(x - 0.5, y - 0.5)
    wobble = 0.35 + 0.05 * np.sin(7 * np.arctan2(y - 0.5, x - 0.5))
    alpha = np.clip((wobble - r) * size, 0, 1) * np.clip((r - 0.12) * size, 0, 1)
    rgba = np.zeros((size, size, 4), np.uint8)
    rgba[..., 0] = 200
    rgba[..., 3] = np.round(alpha * 255)
    buf = io.BytesIO()
    Image.fromarray(rgba, "RGBA").save(buf, format="PNG")
    return buf.getvalue()


def median_time(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--layers", type=int, default=8)
    ap.add_argument("--curves", type=int, default=40)
    ap.add_argument("--image", type=int, default=1024)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        svg = Path(tmp) / "layers.svg"
        svg.write_text(make_svg(args.layers, args.curves))
        png = Path(tmp) / "blob.png"
        png.write_bytes(make_png(args.image))
        drawing = read_svg(svg, SvgImportOptions(tolerance=0.25))
        points = sum(len(p.parts[0].outline) for p in drawing.poses)
        t_svg = median_time(lambda: read_svg(svg, SvgImportOptions(tolerance=0.25)), args.repeat)
        t_se = median_time(lambda: list(se.SVG.parse(str(svg)).elements()), args.repeat)
        bitmap = read_bitmap(png, BitmapImportOptions(tolerance=0.5))
        part = bitmap.poses[0].parts[0]
        t_bmp = median_time(lambda: read_bitmap(png, BitmapImportOptions(tolerance=0.5)), args.repeat)
        t_pil = median_time(lambda: Image.open(png).convert("RGBA").load(), args.repeat)
    print(json.dumps({
        "svg": {"layers": args.layers, "curves_per_layer": args.curves, "outline_points": points,
                "import_s": round(t_svg, 4), "svgelements_parse_s": round(t_se, 4),
                "ratio": round(t_svg / t_se, 2)},
        "bitmap": {"pixels": args.image ** 2, "outline_points": len(part.outline),
                   "holes": len(part.holes), "import_s": round(t_bmp, 4), "pillow_decode_s": round(t_pil, 4),
                   "ratio": round(t_bmp / t_pil, 2)},
        "repeat": args.repeat,
    }, indent=2))


if __name__ == "__main__":
    main()
