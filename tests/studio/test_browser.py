"""The studio page in a real browser (Debian's chromium through Playwright).

The preview is compared with ``nwaymorph pose`` (the project's renderer) at the same point; a
recorded gesture is saved and checked with ``nwaymorph validate``; a page of another origin
cannot write.
"""

import base64
import io
import json
import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import numpy as np
import pytest
from PIL import Image

import nwaymorph_fmt as nwm
from nwaymorph_fmt.cli import main


def move_to(page, u, v, steps=1):
    """Move the mouse to pose-space point (u, v) and wait for the frame it asks for."""
    box = page.locator("#space").bounding_box()
    x, y = page.evaluate("([u, v]) => window.studio.toScreen(u, v)", [u, v])
    n = page.evaluate("() => window.studio.state.frameCount")
    page.mouse.move(box["x"] + x, box["y"] + y, steps=steps)
    page.wait_for_function("(n) => window.studio.state.frameCount > n && !window.studio.state.inflight"
                           " && !window.studio.state.want", arg=n)


def preview_pixels(page) -> np.ndarray:
    url = page.evaluate("() => document.getElementById('preview').toDataURL('image/png')")
    return np.asarray(Image.open(io.BytesIO(base64.b64decode(url.split(",", 1)[1]))).convert("RGBA"))


def coverage(rgba_on_white) -> np.ndarray:
    """Pixels that are not the white background."""
    return np.abs(rgba_on_white[..., :3].astype(int) - 255).sum(-1) > 60


def pose_png(rig_file, point, out):
    assert main(["pose", str(rig_file), "--at", f"{point[0]!r},{point[1]!r}", "-o", str(out)]) == 0
    im = np.asarray(Image.open(out).convert("RGBA")).astype(float)
    a = im[..., 3:] / 255.0
    return (im[..., :3] * a + 255 * (1 - a)).round().astype(np.uint8)  # composite on white like the page


def iou(a, b):
    return (a & b).sum() / max((a | b).sum(), 1)


@pytest.mark.parametrize("pose_id", ["up", "down"])
def test_preview_at_a_pose_point_matches_nwaymorph_pose(page, rig_file, tmp_path, pose_id):
    rig = nwm.load(rig_file)
    u, v = rig.pose(pose_id).position
    move_to(page, u, v)
    frame = page.evaluate("() => window.studio.state.frame")
    point = tuple(frame["point"])
    assert np.hypot(point[0] - u, point[1] - v) < 0.02  # within a pixel of the pose point
    # weights the page got are the solver's, and reproduce the pose there
    ref = nwm.Interpolator(rig).weights(point)
    assert frame["weights"] == pytest.approx(ref, abs=1e-12)
    assert frame["weights"][pose_id] > 0.97

    shown = preview_pixels(page)
    expected = pose_png(rig_file, point, tmp_path / "pose.png")
    assert shown.shape[:2] == expected.shape[:2]
    cover, truth = coverage(shown), coverage(expected)
    assert iou(cover, truth) > 0.99  # measured 0.998-0.999 (anti-aliasing differs at the edge)
    both = cover & truth
    assert np.abs(shown[both][:, :3].astype(int) - expected[both].astype(int)).mean() < 3  # measured 0.3-0.4
    # the comparison can fail: the other curl does not match
    other = "down" if pose_id == "up" else "up"
    wrong = coverage(pose_png(rig_file, rig.pose(other).position, tmp_path / "other.png"))
    assert iou(cover, wrong) < 0.6


def test_record_a_gesture_save_and_validate(page, rig_file):
    page.click("#record")
    move_to(page, 0.0, 0.0)
    page.mouse.down()
    route = [(-0.2, 0.1), (-0.5, 0.3), (-0.8, 0.2), (-0.6, -0.3), (0.3, -0.4), (0.8, 0.0)]
    for u, v in route:
        move_to(page, u, v, steps=3)
        page.wait_for_timeout(20)
    page.mouse.up()
    take = page.evaluate("() => window.studio.state.rig.paths.at(-1)")
    assert take["name"] == "Take 1" and len(take["samples"]) >= len(route)
    page.fill("#path-name", "Wiggle")
    page.press("#path-name", "Enter")
    page.click("#save")
    page.wait_for_function("() => document.getElementById('status').textContent.startsWith('saved')")
    assert (rig_file.parent / "strip.json.bak").exists()

    assert main(["validate", str(rig_file)]) == 0
    saved = nwm.load(rig_file)
    path = saved.paths[-1]
    assert [p.id for p in saved.paths] == ["sweep", "take-1"] and path.name == "Wiggle"
    t = path.samples[:, 0]
    assert t[0] == 0 and np.all(np.diff(t) > 0)
    assert 0.1 < t[-1] < 10  # real timing of the gesture
    # it went where the pointer went (every route point is close to some sample)
    for u, v in route:
        assert np.hypot(path.samples[:, 1] - u, path.samples[:, 2] - v).min() < 0.02
    assert [k.time for k in path.keys] == [0.0, pytest.approx(t[-1])]


def test_r_key_records_then_simplify_play_and_pause(page):
    move_to(page, -1.0, 0.0)
    page.keyboard.down("r")
    for u in np.linspace(-1.0, 1.0, 9)[1:]:
        move_to(page, float(u), 0.3 * np.sin(3 * u))
        page.wait_for_timeout(15)
    page.keyboard.up("r")
    take = page.evaluate("() => window.studio.state.rig.paths.at(-1)")
    assert len(take["samples"]) >= 8
    page.fill("#tolerance", "10")  # the whole gesture lies within 10 units of its chord
    page.click("#simplify")
    page.wait_for_function("() => document.getElementById('status').textContent.startsWith('simplified')")
    take = page.evaluate("() => window.studio.state.rig.paths.at(-1)")
    first, last = take["samples"][0], take["samples"][-1]
    assert take["keys"] == [{"time": 0, "point": first[1:]}, {"time": last[0], "point": last[1:]}]
    # Space plays the selected take from its start; the preview follows it; Space pauses
    page.mouse.move(5, 5)  # leave the pose space so pointer moves do not interrupt
    page.keyboard.press("Space")
    page.wait_for_function("() => window.studio.state.play.on")
    page.wait_for_timeout(150)
    page.keyboard.press("Space")
    play = page.evaluate("() => window.studio.state.play")
    assert not play["on"] and play["t"] > 0.05
    # scrubbing to the end shows the last sample's point
    end = take["samples"][-1]
    page.evaluate(f"() => {{ const s = document.getElementById('scrub'); s.value = {end[0]}; "
                  "s.dispatchEvent(new Event('input')); }")
    page.wait_for_function(f"() => Math.abs(window.studio.state.frame.point[0] - {end[1]}) < 1e-9")


def test_drag_a_pose_recomputes_weights_and_saves(page, rig_file):
    move_to(page, 1.0, 0.0)
    page.mouse.down()
    box = page.locator("#space").bounding_box()
    x, y = page.evaluate("() => window.studio.toScreen(1.0, 0.5)")
    page.mouse.move(box["x"] + x, box["y"] + y, steps=4)  # the drag moves the pose, not the preview
    page.mouse.up()
    page.wait_for_function("() => document.getElementById('status').textContent.startsWith('moved')")
    pos = page.evaluate("() => window.studio.state.rig.poses[2].position")
    assert pos == pytest.approx([1.0, 0.5], abs=0.02)
    move_to(page, *pos)
    assert page.evaluate("() => window.studio.state.frame.weights.down") == pytest.approx(1.0, abs=1e-9)
    page.click("#save")
    page.wait_for_function("() => document.getElementById('status').textContent.startsWith('saved')")
    assert nwm.load(rig_file).pose("down").position == pytest.approx(tuple(pos))


class _OtherOrigin(BaseHTTPRequestHandler):
    def do_GET(self):  # noqa: N802
        body = b"<!doctype html><title>elsewhere</title>"
        self.send_response(200)
        self.send_header("Content-Type", "text/html")
        self.send_header("Content-Length", str(len(body)))
        self.end_headers()
        self.wfile.write(body)

    def log_message(self, *args):
        pass


def test_a_page_of_another_origin_cannot_write(browser, server, session, rig_file):
    lines = []
    server.log = lines.append
    other = ThreadingHTTPServer(("127.0.0.1", 0), _OtherOrigin)
    threading.Thread(target=other.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True).start()
    before = rig_file.read_bytes()
    ctx = browser.new_context()
    try:
        pg = ctx.new_page()
        pg.goto(f"http://127.0.0.1:{other.server_address[1]}/")
        out = pg.evaluate("""async (url) => {
            const out = [];
            const body = JSON.stringify({positions: {up: [-1.5, 0.5]}});
            try {   // a "simple" request: no preflight, the browser sends it with Origin
                const r = await fetch(url + "api/poses", {method: "POST", mode: "no-cors",
                                      headers: {"Content-Type": "text/plain"}, body});
                out.push("sent:" + r.type);
            } catch (e) { out.push("blocked"); }
            try {
                const r = await fetch(url + "api/rig", {method: "PUT", headers: {"Content-Type": "application/json"},
                                      body: JSON.stringify(%s)});
                out.push(r.status);
            } catch (e) { out.push("blocked"); }
            return out;
        }""" % json.dumps(session.rig_document()), server.url)
    finally:
        ctx.close()
        other.shutdown()
        other.server_close()
    assert out[1] == "blocked"  # the preflight is not granted
    assert rig_file.read_bytes() == before
    assert session.rig.pose("up").position == (-1.0, 0.0)
    # the simple POST reached the server, which refused it itself
    posts = [ln for ln in lines if '"POST /api/poses' in ln]
    assert posts and all('" 403 ' in ln for ln in posts)
    assert not any('"PUT /api/rig' in ln and '" 200 ' in ln for ln in lines)


def shown_at(browser, rig_file, point, query="", before_draw="() => null"):
    """Open the studio on ``rig_file`` (page URL + ``query``), move to ``point``, run the script
    ``before_draw`` and redraw: the renderer the page chose, the frame's exact point and the
    preview's pixels."""
    from nwaymorph_fmt.studio import StudioServer, StudioSession

    srv = StudioServer(StudioSession(rig_file)).start()
    ctx = browser.new_context(viewport={"width": 1280, "height": 900})
    errors = []
    try:
        page = ctx.new_page()
        page.on("pageerror", lambda exc: errors.append(str(exc)))
        page.goto(srv.url + query)
        page.evaluate("() => window.studio.ready")
        move_to(page, *point)
        page.wait_for_function("() => Object.values(window.studio.state.images).every((im) => im.ready)")
        page.evaluate(before_draw)
        page.evaluate("() => window.studio.drawPreview()")
        at = tuple(page.evaluate("() => window.studio.state.frame.point"))
        renderer = page.evaluate("() => window.studio.renderer")
        shown = preview_pixels(page)
    finally:
        ctx.close()
        srv.stop()
    assert not errors, errors
    return renderer, at, shown


def compare(shown, expected):
    """Coverage IoU and mean colour difference (out of 255) where both cover."""
    cover, truth = coverage(shown), coverage(expected)
    both = cover & truth
    if not both.any():
        return iou(cover, truth), float("inf")
    return iou(cover, truth), np.abs(shown[both][:, :3].astype(int) - expected[both].astype(int)).mean()


# WebGL 2 through SwiftShader (the flags in conftest.py), WebGL 1 (?webgl=1) and the canvas-2D
# fallback (?webgl=0)
RENDERERS = [("", "webgl2"), ("?webgl=1", "webgl"), ("?webgl=0", "canvas2d")]
RENDERER_IDS = ["webgl2", "webgl1", "canvas2d"]


@pytest.mark.parametrize("query,renderer", RENDERERS, ids=RENDERER_IDS)
@pytest.mark.parametrize("point,resolution", [((0.0, 0.0), 1), ((-1.0, 0.0), 1), ((-0.5, 0.0), 1), ((0.3, 0.4), 1),
                                              ((-0.5, 0.0), 3)])  # 3: images stored at 3x their declared size
def test_textured_preview_matches_nwaymorph_pose(browser, tmp_path, point, resolution, query, renderer):
    from .rigs import textured_strip

    rig_file = textured_strip(tmp_path, resolution)
    used, at, shown = shown_at(browser, rig_file, point, query)
    assert used == renderer
    overlap, diff = compare(shown, pose_png(rig_file, at, tmp_path / "pose.png"))
    print(f"{renderer} {point} x{resolution}: IoU {overlap:.4f}, mean difference {diff:.2f}")
    assert overlap > 0.99  # measured 0.998-1.0 (every renderer)
    assert diff < 4  # measured 0.26-1.6 (canvas 2D)
    if renderer != "canvas2d":
        assert diff < 1  # measured 0.03 at the rest pose, 0.39-0.41 elsewhere (WebGL 1 and 2)
    # the comparison can fail: another point of the pose space does not match
    wrong_overlap, wrong_diff = compare(shown, pose_png(rig_file, (1.0, 0.0), tmp_path / "other.png"))
    assert wrong_overlap < 0.9 or wrong_diff > 10


def test_more_poses_than_texture_slots_add_up_in_passes(browser, tmp_path):
    from .rigs import textured_strip

    rig_file = textured_strip(tmp_path)
    one_slot = "() => { window.studio.state.gl.slots = 1; }"  # as if the GPU had one texture unit
    used, at, shown = shown_at(browser, rig_file, (0.3, 0.4), before_draw=one_slot)
    assert used == "webgl2"
    overlap, diff = compare(shown, pose_png(rig_file, at, tmp_path / "pose.png"))
    print(f"one slot: IoU {overlap:.4f}, mean difference {diff:.2f}")
    assert overlap > 0.99 and diff < 1  # measured 0.9990, 0.54: two 8-bit passes (up weighs < 0) instead of one sum


def test_a_lost_webgl_context_falls_back_to_canvas_2d(browser, tmp_path):
    from .rigs import textured_strip

    rig_file = textured_strip(tmp_path)
    lose = """() => { if (window.studio.renderer !== "webgl2") throw new Error(window.studio.renderer);
                      window.studio.state.gl.gl.getExtension("WEBGL_lose_context").loseContext(); }"""
    used, at, shown = shown_at(browser, rig_file, (-0.5, 0.0), before_draw=lose)
    assert used == "canvas2d"  # it was webgl2 until the context was lost
    overlap, diff = compare(shown, pose_png(rig_file, at, tmp_path / "pose.png"))
    assert overlap > 0.99 and diff < 4  # measured 0.9992, 1.28 (canvas 2D's figures at this point)


@pytest.mark.parametrize("query,renderer", RENDERERS, ids=RENDERER_IDS)
def test_mixed_rig_keeps_the_draw_order(browser, tmp_path, query, renderer):
    from .rigs import mixed_strip

    rig_file = mixed_strip(tmp_path)
    used, at, shown = shown_at(browser, rig_file, (-0.5, 0.2), query)
    assert used == renderer
    expected = pose_png(rig_file, at, tmp_path / "pose.png")
    overlap, diff = compare(shown, expected)
    print(f"mixed {renderer}: IoU {overlap:.4f}, mean difference {diff:.2f}")
    assert overlap > 0.99  # measured 0.9985
    assert diff < 4  # measured 1.2 (WebGL), 1.4 (canvas 2D): the vector parts' edges and stroke
    # the order matters: with the parts' order reversed the picture differs where they overlap
    reversed_file = mixed_strip(tmp_path / "rev", reverse=True)
    _, rdiff = compare(shown, pose_png(reversed_file, at, tmp_path / "rev.png"))
    assert rdiff > 3 * max(diff, 1)


def test_export_a_path_from_the_page(page, rig_file):
    page.select_option("#exporter", "svg")
    assert page.input_value("#export-name") == "sweep.svg"
    page.click("#export")
    page.wait_for_function("() => document.getElementById('status').textContent.startsWith('exported')")
    assert "72 frames" in page.inner_text("#status")
    assert (rig_file.parent / "sweep.svg").read_text().lstrip().startswith("<")


def test_mode_and_shear_toggles_reach_the_solver(page, rig_file):
    rig = nwm.load(rig_file)
    move_to(page, -0.5, 0.3)
    point = tuple(page.evaluate("() => window.studio.state.frame.point"))
    for mode, shear in (("linear", True), ("linear", False), ("rigid", False)):
        n = page.evaluate("() => window.studio.state.frameCount")
        if page.evaluate("() => document.getElementById('mode').value") != mode:
            page.select_option("#mode", mode)
        else:
            page.click("#shear")
        page.wait_for_function("(n) => window.studio.state.frameCount > n && !window.studio.state.want", arg=n)
        frame = page.evaluate("() => window.studio.state.frame")
        assert (frame["mode"], frame["shear_limiting"]) == (mode, shear)
        ref = nwm.Interpolator(rig, mode=mode, shear_limiting=shear).frame(point).parts["strip"].vertices
        np.testing.assert_allclose(frame["parts"][0]["vertices"], ref, rtol=0, atol=6e-4)  # 3 decimals
    rigid = nwm.Interpolator(rig, mode="rigid").frame(point).parts["strip"].vertices
    linear = nwm.Interpolator(rig, mode="linear").frame(point).parts["strip"].vertices
    assert np.abs(rigid - linear).max() > 5  # the toggle makes a visible difference
