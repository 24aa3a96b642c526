"""Decoding image assets (texture sources) into RGBA pixel arrays.

An :class:`~nwaymorph_fmt.model.asset.Image` refers to its pixels by a ``data:`` URI (RFC 2397,
base64 or percent-encoded) or by a file name relative to the rig file's folder. Absolute paths,
``..`` escapes, other URI schemes and oversized images are refused, so a rig cannot make the
renderer read arbitrary files or exhaust memory.

This is the renderer's own small resolver; when ``nwaymorph_fmt.io`` provides asset resolution
the renderer should use that instead.
"""

from __future__ import annotations

import base64
import binascii
import io
import urllib.parse
from pathlib import Path, PurePosixPath, PureWindowsPath

import numpy as np

from ..errors import LimitError, RigFormatError, UnsafeInputError

__all__ = ["MAX_IMAGE_PIXELS", "image_bytes", "decode_image"]

MAX_IMAGE_PIXELS = 64 * 1024 * 1024


def _data_uri_bytes(uri, where):
    header, sep, payload = uri[5:].partition(",")
    if not sep:
        raise RigFormatError("malformed data: URI (no comma)", pointer=where)
    if header.split(";")[-1].strip().lower() == "base64":
        try:
            return base64.b64decode("".join(payload.split()), validate=True)
        except (binascii.Error, ValueError) as exc:
            raise RigFormatError(f"data: URI is not valid base64 ({exc})", pointer=where) from None
    return urllib.parse.unquote_to_bytes(payload)


def _relative_file(uri, base_dir, where):
    parsed = urllib.parse.urlsplit(uri)
    if parsed.scheme or parsed.netloc:
        raise UnsafeInputError(f"image URI scheme {parsed.scheme or 'network'!r} is not allowed "
                               "(use a data: URI or a relative file)", pointer=where)
    rel = urllib.parse.unquote(parsed.path)
    if not rel or PurePosixPath(rel).is_absolute() or PureWindowsPath(rel).is_absolute() or PureWindowsPath(rel).drive:
        raise UnsafeInputError(f"image file {rel!r} must be relative to the rig file", pointer=where)
    if ".." in PurePosixPath(rel.replace("\\", "/")).parts:
        raise UnsafeInputError(f"image file {rel!r} escapes the rig's folder", pointer=where)
    if base_dir is None:
        raise RigFormatError(f"image file {rel!r} is relative but the rig has no folder to resolve it against",
                             pointer=where)
    base = Path(base_dir).resolve()
    target = (base / rel).resolve()
    if base != target and base not in target.parents:  # a symlink pointing out of the folder
        raise UnsafeInputError(f"image file {rel!r} resolves outside the rig's folder", pointer=where)
    try:
        return target.read_bytes()
    except OSError as exc:
        raise RigFormatError(f"cannot read image file {rel!r}: {exc.strerror or exc}", pointer=where) from None


def image_bytes(image, base_dir=None, *, pointer=None) -> bytes:
    """The encoded bytes (PNG, JPEG) of an image asset.

    Parameters
    ----------
    image : Image
    base_dir : str or os.PathLike, optional
        Folder of the rig file, for relative file references.
    pointer : str, optional
        JSON pointer of the asset, to locate errors.

    Raises
    ------
    UnsafeInputError
        For absolute paths, ``..`` escapes, symlinks out of ``base_dir`` and URI schemes other
        than ``data:``.
    RigFormatError
        For malformed data URIs and unreadable files.
    """
    uri = image.uri.strip()
    if uri[:5].lower() == "data:":
        return _data_uri_bytes(uri, pointer)
    return _relative_file(uri, base_dir, pointer)


def decode_image(image, base_dir=None, *, pointer=None, max_pixels=MAX_IMAGE_PIXELS) -> np.ndarray:
    """Decode an image asset to straight-alpha RGBA pixels.

    Parameters
    ----------
    image : Image
    base_dir : str or os.PathLike, optional
        See :func:`image_bytes`.
    pointer : str, optional
    max_pixels : int
        Larger images are refused before they are decoded.

    Returns
    -------
    (H, W, 4) uint8 ndarray
        Row 0 is the top; texture coordinates ``(x, y)`` address column x, row y.

    Raises
    ------
    LimitError
        If the image has more than ``max_pixels`` pixels.
    RigFormatError
        If the bytes are not a decodable image, plus the errors of :func:`image_bytes`.
    """
    from PIL import Image as PILImage

    data = image_bytes(image, base_dir, pointer=pointer)
    try:
        with PILImage.open(io.BytesIO(data)) as im:
            if im.width * im.height > max_pixels:
                raise LimitError(f"image is {im.width}x{im.height}, more than {max_pixels} pixels", pointer=pointer)
            rgba = np.asarray(im.convert("RGBA"), dtype=np.uint8)
    except LimitError:
        raise
    except (OSError, ValueError, PILImage.DecompressionBombError) as exc:
        raise RigFormatError(f"cannot decode image {image.id!r}: {exc}", pointer=pointer) from None
    return rgba
