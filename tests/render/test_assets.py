"""Image assets: data URIs, relative files, and refusals."""

import os

import numpy as np
import pytest

from nwaymorph_fmt.errors import ExportError, LimitError, RigFormatError, UnsafeInputError
from nwaymorph_fmt.model import Image
from nwaymorph_fmt.render import decode_image, encode_png, render_frame
from nwaymorph_fmt.render.samples import grid_rig, linear_blend_frame, png_data_uri

PIXELS = np.arange(2 * 3 * 4, dtype=np.uint8).reshape(2, 3, 4) * 10


def test_base64_data_uri():
    np.testing.assert_array_equal(decode_image(Image("a", png_data_uri(PIXELS), 3, 2)), PIXELS)


def test_relative_file_inside_the_rig_folder(tmp_path):
    (tmp_path / "tex").mkdir()
    (tmp_path / "tex" / "a b.png").write_bytes(encode_png(PIXELS))
    np.testing.assert_array_equal(decode_image(Image("a", "tex/a b.png", 3, 2), tmp_path), PIXELS)


@pytest.mark.parametrize("uri", ["/etc/passwd", "../secret.png", "tex/../../x.png", "http://example.com/a.png",
                                 "file:///etc/passwd", "C:\\x.png"])
def test_unsafe_references_are_refused(tmp_path, uri):
    with pytest.raises(UnsafeInputError):
        decode_image(Image("a", uri, 1, 1), tmp_path, pointer="/assets/0")


def test_symlink_out_of_the_folder_is_refused(tmp_path):
    outside = tmp_path / "outside.png"
    outside.write_bytes(encode_png(PIXELS))
    (tmp_path / "rig").mkdir()
    os.symlink(outside, tmp_path / "rig" / "link.png")
    with pytest.raises(UnsafeInputError):
        decode_image(Image("a", "link.png", 3, 2), tmp_path / "rig")


def test_bad_data_and_limits(tmp_path):
    with pytest.raises(RigFormatError) as info:
        decode_image(Image("a", "data:image/png;base64,@@@", 1, 1), pointer="/assets/2")
    assert info.value.pointer == "/assets/2"
    with pytest.raises(RigFormatError):
        decode_image(Image("a", "data:image/png;base64," + "QUJD", 1, 1))  # not an image
    truncated = png_data_uri(PIXELS)[:60]
    with pytest.raises(RigFormatError):
        decode_image(Image("a", truncated + "=" * (-len(truncated) % 4), 3, 2))
    with pytest.raises(RigFormatError):
        decode_image(Image("a", "missing.png", 1, 1), tmp_path)
    with pytest.raises(LimitError):
        decode_image(Image("a", png_data_uri(PIXELS), 3, 2), max_pixels=5)


def test_unknown_image_id_is_located():
    rig = grid_rig(textured=True)
    rig.parts[0].shapes["bent"].texture.image = "nope"
    with pytest.raises(ExportError) as info:
        render_frame(rig, linear_blend_frame(rig, [1, 0]))
    assert info.value.pointer == "/parts/0/shapes/bent/texture"
