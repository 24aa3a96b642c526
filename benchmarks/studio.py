"""Studio latency: pointer move to new frame on screen, through a real browser, as JSON.

    python benchmarks/studio.py [--triangles 2000] [--moves 200] [--textured]

Builds a 4-pose rig of one part with about ``--triangles`` triangles (a disc, rotated, scaled
and bent per pose; poses at the corners of the unit square), serves it with the studio
(the real Interpolator) and drives Debian's chromium through Playwright: the mouse moves to
``--moves`` random points of the pose space, one at a time, and the page records, per move,
the time from the pointer event (``event.timeStamp``) to

- ``drawn``: the preview canvas redrawn with the new frame (fetch + JSON + solve + draw), and
- ``next_frame``: the animation frame after it, the one the compositor shows (adds the wait
  for the display's next vsync).

Baselines measured in the same run, for the ratios: ``solve`` (``Interpolator.frame`` in
Python), ``fetch`` (``GET /api/frame`` timed in the page: HTTP + solve + JSON, no drawing) and
``draw`` (redrawing a received frame, no request); for textured rigs also where a WebGL redraw
goes (``draw_breakdown``: JS preparation, GL upload + draw up to ``gl.finish``, compositing the GL
canvas into the 2D preview) and the same moves on the canvas-2D fallback (``?webgl=0``), with
the ratio of its ``drawn`` median to WebGL's. Target: ``drawn`` median and 95th
percentile under 16 ms for 2k triangles.
"""

from __future__ import annotations

import argparse
import json
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import deformed_poses, disc_mesh, machine  # noqa: E402

import nwaymorph_fmt as nwm  # noqa: E402
from nwaymorph_fmt.studio import StudioSession  # noqa: E402

CHROMIUM = "/usr/bin/chromium"
# WebGL on ANGLE + SwiftShader (software); --disable-gpu leaves WebGL on (tests/studio/conftest.py)
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
        "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run"]


def build_rig(triangles, textured, folder):
    v, t = disc_mesh(triangles)
    poses = deformed_poses(v, 4)
    shift = -np.min([p.min(axis=0) for p in poses], axis=0) + 20
    verts = {f"p{k}": p + shift for k, p in enumerate(poses)}
    corners = {"p0": (0, 0), "p1": (1, 0), "p2": (1, 1), "p3": (0, 1)}
    style = nwm.Style(fill=(0.8, 0.4, 0.2, 1.0), stroke=(0.1, 0.1, 0.1, 1.0), stroke_width=1.5)
    rig = nwm.rig_from_meshes(t, verts, corners, style=style)
    if textured:
        from PIL import Image as PILImage

        from nwaymorph_fmt.model import Image, Texture

        rest = verts["p0"]
        lo, hi = rest.min(axis=0), rest.max(axis=0)
        size = int(np.ceil((hi - lo).max())) + 1
        for k, (pid, shape) in enumerate(rig.parts[0].shapes.items()):
            yy, xx = np.mgrid[0:size, 0:size]
            rgb = np.stack([(xx * 255 // size), (yy * 255 // size), np.full_like(xx, 60 * k)], -1).astype(np.uint8)
            PILImage.fromarray(rgb, "RGB").save(folder / f"tex{k}.png")
            rig.assets.append(Image(id=f"tex{k}", uri=f"tex{k}.png", width=size, height=size))
            shape.texture = Texture(f"tex{k}", rest - lo)
    path = folder / "bench.json"
    nwm.save(rig, path)
    return path, len(t)


def stats(ms):
    a = np.asarray(ms, dtype=float)
    return {"median_ms": round(float(np.median(a)), 3), "p95_ms": round(float(np.percentile(a, 95)), 3),
            "n": int(len(a))}


_FETCH = """async (pts) => {
    const out = [];
    for (const [u, v] of pts) {
        const t0 = performance.now();
        await (await fetch(`/api/frame?u=${u}&v=${v}&mode=rigid&shear=1&precision=3`)).json();
        out.push(performance.now() - t0);
    }
    return out; }"""

_DRAW = """() => { const out = [];
    for (let i = 0; i < 100; i++) { const t0 = performance.now(); window.studio.drawPreview();
                                   out.push(performance.now() - t0); }
    return out; }"""

# where a WebGL redraw goes: JS preparation (skirt, buffers), GL upload + draw (gl.finish), and
# drawing the GL canvas into the 2D preview inside the outline clip (the readback)
_PROFILE = """() => { const gl = window.studio.state.gl, out = {prepare: [], gl: [], composite: []};
    gl.profile = true;
    for (let i = 0; i < 100; i++) { window.studio.drawPreview(); if (gl.timing) for (const k in out) out[k].push(gl.timing[k]); }
    gl.profile = false;
    return out; }"""


def measure(browser, url, pts, textured, query=""):
    """Latencies of one page: pointer moves, then the fetch and draw baselines."""
    page = browser.new_page(viewport={"width": 1280, "height": 900})
    page.goto(url + query)
    page.evaluate("() => window.studio.ready")
    if textured:
        page.wait_for_function("() => Object.values(window.studio.state.images).length > 0 && "
                               "Object.values(window.studio.state.images).every((im) => im.ready)")
    box = page.locator("#space").bounding_box()
    page.evaluate("() => { window.studio.state.latencies = []; window.studio.state.painted = []; }")
    for u, v in pts:
        x, y = page.evaluate("([u, v]) => window.studio.toScreen(u, v)", [float(u), float(v)])
        n = page.evaluate("() => window.studio.state.painted.length")
        page.mouse.move(box["x"] + x, box["y"] + y)
        page.wait_for_function("(n) => window.studio.state.painted.length > n", arg=n)
    out = {"renderer": page.evaluate("() => window.studio.renderer"),
           "preview_px": page.evaluate("() => [document.getElementById('preview').width, "
                                       "document.getElementById('preview').height]"),
           "drawn": stats(page.evaluate("() => window.studio.state.latencies")),
           "next_frame": stats(page.evaluate("() => window.studio.state.painted")),
           "fetch": stats(page.evaluate(_FETCH, pts[:100].tolist())),
           "draw": stats(page.evaluate(_DRAW))}
    if textured and out["renderer"] != "canvas2d":
        out["draw_breakdown"] = {k: stats(v) for k, v in page.evaluate(_PROFILE).items()}
    page.close()
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--triangles", type=int, default=2000)
    ap.add_argument("--moves", type=int, default=200)
    ap.add_argument("--textured", action="store_true", help="give every pose a texture (image per pose)")
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()

    from playwright.sync_api import sync_playwright

    rng = np.random.default_rng(args.seed)
    with tempfile.TemporaryDirectory() as tmp:
        rig_path, tri_count = build_rig(args.triangles, args.textured, Path(tmp))
        session = StudioSession(rig_path)
        interp, _ = session.interpolator("rigid", None)  # built once, as on the page's first frame
        pts = rng.uniform(-0.2, 1.2, size=(args.moves, 2))
        solve = []
        for p in pts[:50]:
            t0 = time.perf_counter()
            interp.frame(p)
            solve.append(1000 * (time.perf_counter() - t0))
        # the server runs as users run it: `nwaymorph studio` in its own process (in this one it
        # would share the GIL with Playwright's client and wait on thread switches)
        server = subprocess.Popen([sys.executable, "-m", "nwaymorph_fmt", "studio", str(rig_path), "--no-browser"],
                                  stdout=subprocess.PIPE, text=True)
        try:
            url = server.stdout.readline().split(" at ")[1].split()[0]
            with sync_playwright() as pw:
                browser = pw.chromium.launch(executable_path=CHROMIUM, args=ARGS)
                page = measure(browser, url, pts, args.textured)
                # the same moves with WebGL off: the canvas-2D drawing, as the baseline
                fallback = measure(browser, url, pts, args.textured, "?webgl=0") if args.textured else None
                browser.close()
        finally:
            server.send_signal(signal.SIGINT)
            server.wait(timeout=10)
    drawn_median = page["drawn"]["median_ms"]
    result = {
        "benchmark": "studio pointer-to-frame latency",
        "triangles": tri_count, "poses": 4, "textured": args.textured, "moves": args.moves,
        "renderer": page["renderer"], "preview_px": page["preview_px"],
        "drawn": page["drawn"], "next_frame": page["next_frame"],
        "baselines": {"solve": stats(solve), "fetch": page["fetch"], "draw": page["draw"]},
        "ratios": {
            "drawn_over_solve": round(drawn_median / float(np.median(solve)), 2),
            "drawn_over_fetch": round(drawn_median / page["fetch"]["median_ms"], 2),
        },
        "target_ms": 16.0,
        "meets_target": bool(page["drawn"]["p95_ms"] < 16.0),
        "machine": machine(),
    }
    if "draw_breakdown" in page:
        result["baselines"]["draw_breakdown"] = page["draw_breakdown"]
    if fallback is not None:
        result["baselines"]["canvas2d"] = {k: fallback[k] for k in ("renderer", "drawn", "next_frame", "draw")}
        result["ratios"]["canvas2d_drawn_over_drawn"] = round(fallback["drawn"]["median_ms"] / drawn_median, 2)
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
