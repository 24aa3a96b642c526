"""Hostile and unusual images, for the bitmap importer and the rig's texture decoder."""

import os

import numpy as np
import pytest

import nwaymorph_fmt as nwm
from nwaymorph_fmt.errors import LimitError, NwaymorphError, RigFormatError, UnsafeInputError
from nwaymorph_fmt.formats.bitmap_import import BitmapImportOptions, read_bitmap
from nwaymorph_fmt.io.assets import data_uri, image_bytes
from nwaymorph_fmt.model import Image
from nwaymorph_fmt.render import decode_image

from .images import BROKEN, MODES, disc_mask

REFERENCE = read_bitmap(MODES["rgba8"]).poses[0].parts[0].outline


@pytest.mark.parametrize("mode", sorted(MODES))
def test_every_alpha_mode_gives_the_same_outline(mode):
    part = read_bitmap(MODES[mode]).poses[0].parts[0]
    np.testing.assert_allclose(part.outline, REFERENCE)
    assert part.texture.image.media_type == "image/png"


@pytest.mark.parametrize("mode", ["rgba16", "la16", "grey16_trns", "palette_trns", "grey1_trns"])
def test_texture_decoder_reads_every_png_mode_with_alpha_from_the_mask(mode):
    rgba = decode_image(Image("a", data_uri(MODES[mode]), 48, 48))
    assert rgba.shape == (48, 48, 4) and rgba.dtype == np.uint8
    np.testing.assert_array_equal(rgba[..., 3] > 127, disc_mask())


@pytest.mark.parametrize("case", sorted(BROKEN))
def test_broken_image_is_refused_with_its_code(case):
    data, code = BROKEN[case]
    with pytest.raises(NwaymorphError) as info:
        read_bitmap(data)
    assert info.value.code == code, str(info.value)
    assert info.value.source == "<bytes>"
    assert isinstance(info.value, LimitError) == code.endswith("_TOO_LARGE")


@pytest.mark.parametrize("case", ["huge_dimensions", "max_dimensions", "truncated_idat", "bad_ihdr_crc",
                                  "zero_dimensions", "empty_file"])
def test_texture_decoder_refuses_broken_images(case):
    with pytest.raises(RigFormatError) as info:
        decode_image(Image("a", "data:image/png;base64,iVBORw0KGgo=", 1, 1) if case == "empty_file"
                     else Image("a", data_uri(BROKEN[case][0]), 1, 1), pointer="/assets/0")
    assert info.value.pointer == "/assets/0"
    if case in ("huge_dimensions", "max_dimensions"):
        assert info.value.code == "IMAGE_TOO_LARGE"


def test_pixel_limit_is_an_option_in_both_places():
    with pytest.raises(LimitError):
        read_bitmap(MODES["la8"], BitmapImportOptions(max_pixels=1000))
    with pytest.raises(LimitError):
        decode_image(Image("a", data_uri(MODES["la8"]), 48, 48), max_pixels=1000)


def test_raised_pixel_limit_decodes_the_big_image():
    with pytest.raises(NwaymorphError) as info:
        read_bitmap(BROKEN["bomb_5000x7000"][0], BitmapImportOptions(max_pixels=40_000_000))
    assert info.value.code == "EMPTY_IMAGE"  # decoded: every pixel is transparent


# ------------------------------------------------------------------ asset references


def test_symlinked_folder_leaving_the_rig_folder_is_refused(tmp_path):
    outside, rig_dir = tmp_path / "outside", tmp_path / "rig"
    outside.mkdir()
    rig_dir.mkdir()
    (outside / "a.png").write_bytes(MODES["rgba8"])
    os.symlink(outside, rig_dir / "textures")
    with pytest.raises(UnsafeInputError) as info:
        image_bytes("textures/a.png", rig_dir, pointer="/assets/0")
    assert info.value.code == "UNSAFE_ASSET_URI" and info.value.pointer == "/assets/0"


def test_symlink_inside_the_rig_folder_is_fine(tmp_path):
    (tmp_path / "real.png").write_bytes(MODES["rgba8"])
    os.symlink(tmp_path / "real.png", tmp_path / "alias.png")
    assert image_bytes("alias.png", tmp_path) == MODES["rgba8"]


def test_symlinked_rig_file_resolves_assets_from_its_real_folder(tmp_path, square_path):
    real, elsewhere = tmp_path / "real", tmp_path / "elsewhere"
    real.mkdir()
    elsewhere.mkdir()
    (real / "square.json").write_bytes(square_path.read_bytes())
    os.symlink(real / "square.json", elsewhere / "link.json")
    assert nwm.load(elsewhere / "link.json").base_dir == str(real)


@pytest.mark.parametrize("uri, words", [
    ("data:image/jpeg;base64," + data_uri(MODES["rgba8"]).split(",", 1)[1], "not a image/jpeg"),
    ("data:image/svg+xml;base64,PHN2Zz4=", "media type"),
    ("data:text/html;base64,PGgxPg==", "media type"),
    ("data:image/png;base64,iVBORw0KGgo", "base64"),
    ("data:image/png;base64,iVBO!!!!", "base64"),
    ("data:image/png,rawbytes", "data:<media type>;base64"),
])
def test_data_uri_with_wrong_type_or_broken_base64_is_refused_by_validation(uri, words, square_path, tmp_path):
    import json

    doc = json.loads(square_path.read_text())
    media = "image/jpeg" if uri.startswith("data:image/jpeg") else "image/png"  # so only the bytes disagree
    doc["images"] = [{"id": "img", "uri": uri, "width": 48, "height": 48, "media_type": media}]
    report = nwm.validate(doc)
    bad = [i for i in report.errors if i.code == "INVALID_DATA_URI"]
    assert bad and bad[0].pointer == "/images/0/uri" and words in bad[0].message, report.errors


def test_largest_component_is_found_among_many():
    from scipy import ndimage

    from nwaymorph_fmt.formats.bitmap_import import alpha_outlines

    rng = np.random.default_rng(5)
    alpha = (rng.random((300, 300)) > 0.6).astype(float)  # thousands of specks
    alpha[100:160, 40:200] = 1.0  # one clear largest blob (joined with specks touching it)
    labels, count = ndimage.label(alpha >= 0.5)
    sizes = ndimage.sum(alpha >= 0.5, labels, index=np.arange(1, count + 1))
    outline, _, dropped = alpha_outlines(alpha, 0.0)
    assert dropped == count - 1
    lo, hi = outline.min(axis=0), outline.max(axis=0)
    mask = labels == int(np.argmax(sizes)) + 1
    rows, cols = np.nonzero(mask)
    assert np.allclose(lo, [cols.min(), rows.min()], atol=1) and np.allclose(hi, [cols.max() + 1, rows.max() + 1], atol=1)
