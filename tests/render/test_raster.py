"""The renderer against closed forms: coverage, texture reproduction, blending, seams."""

import io

import numpy as np
import pytest
from PIL import Image as PILImage

from nwaymorph_fmt.errors import ExportError
from nwaymorph_fmt.model import Image, Style, Texture, rig_from_meshes
from nwaymorph_fmt.render import Renderer, encode_png, fit_viewport, render_frame, save_png
from nwaymorph_fmt.render.samples import grid_mesh, grid_rig, linear_blend_frame, png_data_uri


def _square_rig(x0, y0, x1, y1, canvas=40, cells=1, style=None, part_id="body"):
    v, t = grid_mesh(cells, cells, x1 - x0, y1 - y0, (x0, y0))
    rig = rig_from_meshes(t, {"a": v, "b": v}, {"a": (0, 0), "b": (1, 0)}, part_id=part_id,
                          style=style or Style(fill=(1, 0, 0, 1)))
    rig.canvas.width = rig.canvas.height = canvas
    return rig


def _one(rig, **kw):
    return render_frame(rig, linear_blend_frame(rig, [1.0, 0.0]), **kw)


def test_filled_square_covers_exactly_its_pixels():
    img = _one(_square_rig(10, 12, 30, 25))
    inside = np.zeros((40, 40), bool)
    inside[12:25, 10:30] = True
    assert np.all(img[inside] == [255, 0, 0, 255])
    assert np.all(img[~inside][:, 3] == 0)


def test_half_pixel_edges_are_antialiased_to_half_coverage():
    img = _one(_square_rig(10.5, 10, 20.5, 20))
    edges = img[10:20, [10, 20], 3].astype(int)
    assert np.abs(edges - 128).max() <= 1  # skia's coverage is quantised: 127 or 128
    assert np.all(img[10:20, 11:20, 3] == 255)
    assert img[..., 3].astype(float).sum() / 255 == pytest.approx(100, abs=0.2)
    # supersampling keeps the coverage of an axis-aligned edge
    ss = _one(_square_rig(10.5, 10, 20.5, 20), supersample=4)
    assert abs(int(ss[15, 10, 3]) - 128) <= 1


def test_holes_are_left_empty():
    v, t = grid_mesh(3, 3, 30, 30, (5, 5))
    t = np.array([tri for tri in t if not (v[tri].mean(0) > 15).all() or not (v[tri].mean(0) < 25).all()])
    rig = rig_from_meshes(t, {"a": v, "b": v}, {"a": (0, 0), "b": (1, 0)}, style=Style(fill=(0, 0, 1, 1)))
    assert len(rig.parts[0].boundary) == 2
    rig.canvas.width = rig.canvas.height = 40
    img = _one(rig)
    assert np.all(img[16:24, 16:24, 3] == 0)
    assert np.all(img[6:14, 6:34, 3] == 255)


def test_draw_order_opacity_and_stroke():
    back = _square_rig(0, 0, 20, 20, style=Style(fill=(1, 0, 0, 1)), part_id="back")
    front = _square_rig(10, 10, 30, 30, style=Style(fill=(0, 1, 0, 1), opacity=0.5), part_id="front")
    back.parts.append(front.parts[0])
    back.parts[1].draw_order, back.parts[0].draw_order = 0, 1  # red on top of green
    img = _one(back)
    assert tuple(img[15, 15]) == (255, 0, 0, 255)
    assert tuple(img[25, 25]) == (0, 255, 0, 128)
    stroked = _one(_square_rig(10, 10, 30, 30, style=Style(fill=None, stroke=(0, 0, 0, 1), stroke_width=2)))
    assert stroked[20, 9, 3] == 255 and stroked[20, 10, 3] == 255  # 1 px each side of x = 10
    assert stroked[20, 8, 3] == 0 and stroked[20, 20, 3] == 0


def _textured_square(images, n=16, offset=0):
    v, t = grid_mesh(4, 4, n, n, (offset, offset))
    rig = rig_from_meshes(t, {"a": v, "b": v}, {"a": (0, 0), "b": (1, 0)})
    rig.canvas.width = rig.canvas.height = n + 2 * offset
    for (pid, shape), img in zip(rig.parts[0].shapes.items(), images):
        rig.assets.append(Image(id=f"i{pid}", uri=png_data_uri(img), width=n, height=n))
        shape.texture = Texture(f"i{pid}", v - offset)
    return rig


def test_textured_quad_reproduces_its_texture():
    rng = np.random.default_rng(1)
    tex = rng.integers(0, 256, (16, 16, 4), dtype=np.uint8)
    tex[..., 3] = 255
    rig = _textured_square([tex, tex])
    np.testing.assert_array_equal(_one(rig), tex)


def test_two_textures_half_and_half_give_the_average():
    rng = np.random.default_rng(2)
    a = rng.integers(0, 256, (16, 16, 4), dtype=np.uint8)
    b = rng.integers(0, 256, (16, 16, 4), dtype=np.uint8)
    a[..., 3] = b[..., 3] = 255
    rig = _textured_square([a, b])
    img = render_frame(rig, linear_blend_frame(rig, [0.5, 0.5]))
    expected = (a.astype(float) + b.astype(float)) / 2
    assert np.abs(img.astype(float) - expected).max() <= 1.0
    # weights 0.3 / 0.7, and texture weights independent of shape weights
    img = render_frame(rig, linear_blend_frame(rig, [1.0, 0.0], texture_weights=[0.3, 0.7]))
    assert np.abs(img.astype(float) - (0.3 * a + 0.7 * b)).max() <= 1.0


def test_no_seams_interior_of_a_bent_textured_mesh_is_opaque():
    rig = grid_rig(cells=24, size=64.0, textured=True, bend=0.6)
    for w in ([1, 0], [0.37, 0.63], [0.5, 0.5]):
        img = render_frame(rig, linear_blend_frame(rig, w), scale=1.7, supersample=1)
        alpha = img[..., 3]
        covered = alpha > 0
        # erode the covered region by 2 px: what remains is the interior, with many triangle edges
        interior = covered.copy()
        for dy in range(-2, 3):
            for dx in range(-2, 3):
                interior &= np.roll(np.roll(covered, dy, 0), dx, 1)
        assert interior.sum() > 5000
        assert np.all(alpha[interior] == 255)


def test_background_viewport_and_fit():
    rig = _square_rig(0, 0, 40, 40, canvas=40)
    img = _one(rig, size=(80, 40), background=(0, 0, 1, 1))
    assert img.shape == (40, 80, 4)
    assert tuple(img[20, 10]) == (0, 0, 255, 255) and tuple(img[20, 40]) == (255, 0, 0, 255)
    vp = fit_viewport((100, 50), size=(50, 50))
    assert vp.scale == 0.5 and vp.offset == (0.0, 12.5)
    assert fit_viewport((10, 10), scale=2.5).width == 25
    with pytest.raises(ExportError):
        fit_viewport((10, 10), size=(0, 4))
    with pytest.raises(ExportError):
        Renderer(rig, supersample=0)


def test_png_round_trip_is_deterministic(tmp_path):
    img = render_frame(*(lambda r: (r, linear_blend_frame(r, [0.4, 0.6])))(grid_rig(textured=True)))
    assert encode_png(img) == encode_png(img.copy())
    save_png(tmp_path / "a.png", img)
    back = np.asarray(PILImage.open(io.BytesIO((tmp_path / "a.png").read_bytes())))
    np.testing.assert_array_equal(back, img)


def test_textured_edges_are_antialiased_like_vector_edges():
    tex = np.zeros((10, 10, 4), np.uint8)
    tex[...] = (20, 200, 90, 255)
    v, t = grid_mesh(2, 2, 10, 10, (10.5, 10))
    rig = rig_from_meshes(t, {"a": v, "b": v}, {"a": (0, 0), "b": (1, 0)})
    rig.canvas.width = rig.canvas.height = 32
    rig.assets.append(Image(id="t", uri=png_data_uri(tex), width=10, height=10))
    for shape in rig.parts[0].shapes.values():
        shape.texture = Texture("t", v - (10.5, 10))
    img = _one(rig)
    edges = img[10:20, [10, 20], 3].astype(int)
    assert np.abs(edges - 128).max() <= 1
    assert np.all(img[10:20, 11:20, 3] == 255) and np.all(img[10:20, 10:21, :3] == (20, 200, 90))
    assert np.all(img[:, :10, 3] == 0) and np.all(img[:, 21:, 3] == 0) and np.all(img[20:, :, 3] == 0)


def test_skirt_continues_the_boundary_triangles_affinely():
    from nwaymorph_fmt.render.raster import boundary_edges, skirt

    v, t = grid_mesh(2, 1, 4, 2)
    rig = rig_from_meshes(t, {"a": v}, {"a": (0, 0)})
    edges = boundary_edges(t, rig.parts[0].boundary)
    assert len(edges) == 6
    pts, tris, bary = skirt(v, edges, 0.5)
    corners = v[np.repeat(edges, 2, axis=0)]
    np.testing.assert_allclose(np.einsum("pk,pkd->pd", bary, corners), pts, atol=1e-12)
    # every new point is 0.5 outside the 4 x 2 rectangle
    outside = np.maximum.reduce([-pts[:, 0], pts[:, 0] - 4, -pts[:, 1], pts[:, 1] - 2])
    np.testing.assert_allclose(outside, 0.5)
    assert tris.max() == len(v) + len(pts) - 1


def test_meshes_beyond_16_bit_indices_render_the_same(monkeypatch):
    import nwaymorph_fmt.render.raster as raster

    rig = grid_rig(cells=12, size=32.0, textured=True, bend=0.4)
    frame = linear_blend_frame(rig, [0.4, 0.6])
    indexed = render_frame(rig, frame, scale=2)
    monkeypatch.setattr(raster, "_MAX_INDEXED_VERTICES", 10)  # force the unindexed path
    np.testing.assert_array_equal(render_frame(rig, frame, scale=2), indexed)


def test_uv_count_mismatch_is_located():
    rig = grid_rig(textured=True)
    rig.parts[0].shapes["bent"].texture.uv = rig.parts[0].shapes["bent"].texture.uv[:-1]
    with pytest.raises(ExportError) as info:
        Renderer(rig)
    assert info.value.pointer == "/parts/0/shapes/bent/texture/uv"


@pytest.mark.parametrize("out", [23, 37])
def test_minified_textures_are_filtered_not_aliased(out):
    """A 1-texel checkerboard drawn about 5.6x or 3.5x smaller must come out as its average grey,
    as a box filter over each pixel's footprint gives; bilinear sampling alone aliases into
    moiré."""
    n = 128
    yy, xx = np.mgrid[0:n, 0:n]
    tex = np.zeros((n, n, 4), np.uint8)
    tex[..., :3] = (((xx + yy) % 2) * 255)[..., None]
    tex[..., 3] = 255
    rig = _textured_square([tex, tex], n=n)
    img = render_frame(rig, linear_blend_frame(rig, [1.0, 0.0]), size=(out, out)).astype(float)
    inner = img[1:-1, 1:-1, :3]
    assert abs(inner.mean() - 127.5) < 4
    assert inner.std() < 6


def test_full_size_textures_keep_every_texel():
    rng = np.random.default_rng(4)
    tex = rng.integers(0, 256, (64, 64, 4), dtype=np.uint8)
    tex[..., 3] = 255
    rig = _textured_square([tex, tex], n=64)
    np.testing.assert_array_equal(render_frame(rig, linear_blend_frame(rig, [1.0, 0.0])), tex)
