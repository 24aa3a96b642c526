"""Regenerate the PNG fixtures of this folder: ``python make_images.py``.

Shapes are rendered with exact-ish coverage (8 x 8 supersampling per pixel), so the half-alpha
contour of each is known in closed form (circle radii below, in pixels, centre (32, 32)).
"""

import struct
import zlib
from pathlib import Path

import numpy as np
from PIL import Image

HERE = Path(__file__).parent
SIZE, SS = 64, 8


def coverage(inside):
    """(SIZE, SIZE) alpha in [0, 1]: the fraction of each pixel where ``inside(x, y)`` holds."""
    s = (np.arange(SIZE * SS) + 0.5) / SS
    x, y = np.meshgrid(s, s)
    return inside(x, y).reshape(SIZE, SS, SIZE, SS).mean(axis=(1, 3))


def save(name, alpha, rgb=(200, 120, 40)):
    rgba = np.zeros((SIZE, SIZE, 4), np.uint8)
    rgba[..., :3] = rgb
    rgba[..., 3] = np.round(alpha * 255).astype(np.uint8)
    Image.fromarray(rgba, "RGBA").save(HERE / name)


def png_chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def main():
    r = lambda x, y: np.hypot(x - 32, y - 32)  # noqa: E731
    save("disc.png", coverage(lambda x, y: r(x, y) <= 20))                       # radius 20
    save("ring.png", coverage(lambda x, y: (r(x, y) <= 24) & (r(x, y) >= 10)))   # radii 24 and 10
    save("two_blobs.png", coverage(lambda x, y: (r(x, y) <= 18) | (np.hypot(x - 58, y - 6) <= 4)))
    Image.new("RGB", (16, 16), (255, 0, 0)).save(HERE / "opaque.png")
    Image.new("RGBA", (16, 16), (0, 0, 0, 0)).save(HERE / "empty.png")
    data = (HERE / "disc.png").read_bytes()
    (HERE / "truncated.png").write_bytes(data[: len(data) // 2])
    # a 60000 x 60000 RGBA image header with a tiny (invalid) body: refused before decoding
    ihdr = struct.pack(">IIBBBBB", 60000, 60000, 8, 6, 0, 0, 0)
    bomb = b"\x89PNG\r\n\x1a\n" + png_chunk(b"IHDR", ihdr) + png_chunk(b"IDAT", zlib.compress(b"\0" * 64)) \
        + png_chunk(b"IEND", b"")
    (HERE / "bomb.png").write_bytes(bomb)


if __name__ == "__main__":
    main()
