"""Export speed figures, printed as JSON (medians over repeats; ratios against baselines measured here).

Cases:
- spritesheet: 64 frames at 256x256 of a 2048-triangle textured two-pose grid rig (target < 3 s),
  end to end (bake with the real Interpolator, render, trim, pack, encode, write). Baselines in
  the same run: the PNG encode of an untrimmed 64-frame atlas (the floor any exporter pays) and
  the solve alone.
- lottie (when a ``lottie`` exporter is installed): 240 frames of a 2048-triangle vector rig
  (target < 1 s) and the file size with ``tolerance=0.25`` against the exact bake.

Usage: python benchmarks/export.py [--repeats N]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import nwaymorph_fmt as nwm
from nwaymorph_fmt.errors import UnknownFormatError
from nwaymorph_fmt.formats import registry
from nwaymorph_fmt.render import Renderer, encode_png
from nwaymorph_fmt.render.samples import grid_rig


def _median_seconds(fn, repeats):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def spritesheet_case(repeats, folder):
    # 64 frames: a 64/24 s open path has floor(64 / 24 * 24) + 1 = 65 frames, so use 63/24 s
    rig = grid_rig(cells=32, size=128.0, textured=True, bend=0.5, fps=24.0, duration=63 / 24)
    triangles = len(rig.parts[0].triangles)
    out = Path(folder) / "sheet.png"
    interp = nwm.Interpolator(rig)
    clip = nwm.bake(rig, "sweep", interpolator=interp)
    frames = len(clip.frames)

    def full():
        nwm.export(rig, "sweep", out, size=(256, 256))

    def solve_only():
        nwm.bake(rig, "sweep", interpolator=interp)

    renderer = Renderer(rig, size=(256, 256))
    images = [renderer.render(f) for f in clip.frames]
    atlas = np.concatenate(images, axis=1)

    def render_only():
        for f in clip.frames:
            renderer.render(f)

    def encode_floor():
        encode_png(atlas)

    total = _median_seconds(full, repeats)
    solve = _median_seconds(solve_only, repeats)
    render = _median_seconds(render_only, repeats)
    encode = _median_seconds(encode_floor, repeats)
    return {
        "case": "spritesheet 256x256 textured", "frames": frames, "triangles": triangles,
        "median_s": round(total, 4), "target_s": 3.0, "ratio_to_target": round(total / 3.0, 3),
        "render_median_s": round(render, 4), "render_ms_per_frame": round(1000 * render / frames, 3),
        "solve_median_s": round(solve, 4), "baseline_png_encode_s": round(encode, 4),
        "ratio_to_png_encode": round(total / encode, 2), "ratio_to_solve": round(total / solve, 2),
        "atlas_bytes": out.stat().st_size,
    }


def lottie_case(repeats, folder):
    try:
        registry.get("exporters", "lottie")
    except UnknownFormatError:
        return {"case": "lottie 240 frames vector", "skipped": "no lottie exporter installed"}
    rig = grid_rig(cells=32, size=128.0, textured=False, bend=0.5, fps=24.0, duration=239 / 24)
    exact, reduced = Path(folder) / "exact.json", Path(folder) / "reduced.json"
    total = _median_seconds(lambda: nwm.export(rig, "sweep", exact), repeats)
    nwm.export(rig, "sweep", reduced, tolerance=0.25)
    return {
        "case": "lottie 240 frames vector", "frames": len(nwm.bake(rig, "sweep").frames),
        "triangles": len(rig.parts[0].triangles), "median_s": round(total, 4), "target_s": 1.0,
        "ratio_to_target": round(total / 1.0, 3), "bytes_exact": exact.stat().st_size,
        "bytes_tolerance_0.25": reduced.stat().st_size,
        "size_ratio": round(reduced.stat().st_size / exact.stat().st_size, 3),
    }


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as folder:
        results = [spritesheet_case(args.repeats, folder), lottie_case(args.repeats, folder)]
    json.dump({"benchmark": "export", "repeats": args.repeats, "results": results}, sys.stdout, indent=2)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
