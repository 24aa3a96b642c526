"""Hand-built image files for the hostile-image tests: every PNG colour type and bit depth, broken
chunks, lying headers. PNGs are written chunk by chunk (zlib + crc32), so no encoder hides
anything."""

import io
import struct
import zlib

import numpy as np
from PIL import Image

__all__ = ["disc_mask", "png_chunks", "raw_png", "MODES", "BROKEN"]


def disc_mask(size=48, radius=15):
    yy, xx = np.mgrid[0:size, 0:size]
    return (xx - size / 2 + 0.5) ** 2 + (yy - size / 2 + 0.5) ** 2 < radius ** 2


def png_chunks(*chunks):
    out = b"\x89PNG\r\n\x1a\n"
    for kind, data in chunks:
        out += struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    return out


def raw_png(width, height, depth, color_type, rows: bytes, extra=()):
    """A PNG whose IHDR says what we like and whose IDAT holds ``rows`` (filter bytes included)."""
    ihdr = struct.pack(">IIBBBBB", width, height, depth, color_type, 0, 0, 0)
    return png_chunks((b"IHDR", ihdr), *extra, (b"IDAT", zlib.compress(rows)), (b"IEND", b""))


def _rows(pixels):
    return b"".join(b"\x00" + row.tobytes() for row in pixels)


def _pillow(img, fmt="PNG", **kw):
    buf = io.BytesIO()
    img.save(buf, format=fmt, **kw)
    return buf.getvalue()


def _modes():
    m = disc_mask()
    n = len(m)
    a8, a16 = (m * 255).astype(np.uint8), (m * 65535).astype(">u2")
    zero8, zero16 = np.zeros_like(a8), np.zeros_like(a16)
    return {
        "rgba8": raw_png(n, n, 8, 6, _rows(np.dstack([a8, zero8, zero8, a8]))),
        "rgba16": raw_png(n, n, 16, 6, _rows(np.dstack([a16, zero16, zero16, a16]))),
        "la8": raw_png(n, n, 8, 4, _rows(np.dstack([a8, a8]))),
        "la16": raw_png(n, n, 16, 4, _rows(np.dstack([a16, a16]))),
        "grey8_trns": raw_png(n, n, 8, 0, _rows(a8), [(b"tRNS", b"\x00\x00")]),
        "grey16_trns": raw_png(n, n, 16, 0, _rows(a16), [(b"tRNS", b"\x00\x00")]),
        "rgb8_trns": raw_png(n, n, 8, 2, _rows(np.dstack([a8, a8, a8])), [(b"tRNS", b"\x00\x00" * 3)]),
        "palette_trns": raw_png(n, n, 8, 3, _rows(m.astype(np.uint8)),
                                [(b"PLTE", b"\x00\x00\x00\xff\x00\x00"), (b"tRNS", b"\x00\xff")]),
        "grey1_trns": _pillow(Image.fromarray(m).convert("1"), transparency=0),
        "gif_trns": _pillow(Image.fromarray(m.astype(np.uint8) * 255).convert("P"), "GIF", transparency=0),
        "webp_rgba": _pillow(Image.fromarray(np.dstack([a8, a8, a8, a8]), "RGBA"), "WEBP", lossless=True),
    }


MODES = _modes()
_GOOD = MODES["la8"]
BROKEN = {
    # name: (bytes, code)
    "grey16_no_alpha": (raw_png(48, 48, 16, 0, _rows((disc_mask() * 65535).astype(">u2"))), "NO_ALPHA"),
    "cmyk_jpeg": (_pillow(Image.new("CMYK", (8, 8)), "JPEG"), "NO_ALPHA"),
    "float_tiff": (_pillow(Image.fromarray(disc_mask().astype(np.float32)), "TIFF"), "NO_ALPHA"),
    "fully_transparent": (raw_png(8, 8, 8, 4, b"\x00" + b"\x00" * 16 * 8 * 1 + b"".join(b"\x00" + b"\x00" * 16
                                                                                          for _ in range(7))),
                          "EMPTY_IMAGE"),
    "huge_dimensions": (raw_png(100_000, 100_000, 8, 6, b"\x00" * 16), "IMAGE_TOO_LARGE"),
    "max_dimensions": (raw_png(2 ** 31 - 1, 2 ** 31 - 1, 8, 6, b"\x00" * 16), "IMAGE_TOO_LARGE"),
    "bomb_5000x7000": (raw_png(5000, 7000, 8, 6, b"\x00" * (5000 * 4 + 1) * 7000), "IMAGE_TOO_LARGE"),
    "zero_dimensions": (raw_png(0, 0, 8, 6, b""), "NOT_IMAGE"),
    "bad_color_type": (raw_png(8, 8, 8, 7, b"\x00" * 100), "NOT_IMAGE"),
    "bad_bit_depth": (raw_png(8, 8, 3, 6, b"\x00" * 100), "NOT_IMAGE"),
    "truncated_idat": (raw_png(48, 48, 8, 6, b"\x00" * 10), "CORRUPT_IMAGE"),
    "truncated_half": (_GOOD[: len(_GOOD) // 2], "CORRUPT_IMAGE"),
    "truncated_header": (_GOOD[:20], "CORRUPT_IMAGE"),
    "bad_ihdr_crc": (_GOOD[:29] + bytes([_GOOD[29] ^ 0xFF]) + _GOOD[30:], "NOT_IMAGE"),
    "palette_missing": (raw_png(8, 8, 8, 3, b"\x00" * 72), "NO_ALPHA"),
    "not_an_image": (b"GIF89a" + b"\x00" * 40, "NOT_IMAGE"),
    "empty_file": (b"", "NOT_IMAGE"),
    # found by benchmarks/fuzz.py: Pillow raised IndexError on an empty iCCP chunk
    "empty_iccp_chunk": (png_chunks((b"IHDR", _GOOD[16:29]), (b"IDAT", zlib.compress(b"\x00" * 100)), (b"iCCP", b""),
                                    (b"IEND", b"")), "CORRUPT_IMAGE"),
}
