"""Image asset references: which URIs are safe, and reading their bytes.

A rig may embed an image as a ``data:`` URI (base64) or refer to a file relative to the rig's
folder. Absolute paths, ``..`` segments, backslashes, any URL scheme other than ``data:``, and
symlinks that leave the rig's folder are refused: a rig is never a way to read other files or
to reach the network.
"""

from __future__ import annotations

import base64
import binascii
import re
from pathlib import Path

from ..errors import RigFormatError, UnsafeInputError

__all__ = ["check_uri", "image_bytes", "data_uri", "MEDIA_TYPES"]

MEDIA_TYPES = {"image/png": b"\x89PNG\r\n\x1a\n", "image/jpeg": b"\xff\xd8\xff"}
_SCHEME = re.compile(r"^[A-Za-z][A-Za-z0-9+.-]*:")
_B64 = re.compile(r"[A-Za-z0-9+/]*={0,2}")
_DATA = re.compile(r"^data:([\w.+-]+/[\w.+-]+)((?:;[\w.+-]+=[\w.+-]+)*);base64,(.*)$", re.S)


def check_uri(uri: str, media_type: str | None = None) -> tuple[str, str] | None:
    """Check an image URI; ``None`` if it is acceptable, else ``(code, message)``.

    Codes: ``UNSAFE_ASSET_URI`` (absolute, escaping, or a URL), ``INVALID_DATA_URI`` (a ``data:``
    URI that is not base64 of the stated image type).
    """
    if uri.startswith("data:"):
        m = _DATA.match(uri)
        if not m:
            return "INVALID_DATA_URI", "a data: URI must be 'data:<media type>;base64,<data>'"
        mtype, payload = m.group(1).lower(), m.group(3)
        if mtype not in MEDIA_TYPES:
            return "INVALID_DATA_URI", f"media type {mtype!r} is not one of {sorted(MEDIA_TYPES)}"
        if media_type is not None and mtype != media_type:
            return "INVALID_DATA_URI", f"data: URI says {mtype!r} but media_type is {media_type!r}"
        if len(payload) % 4 or not _B64.fullmatch(payload):
            return "INVALID_DATA_URI", "the data: URI's base64 payload is broken"
        head = base64.b64decode(payload[:64])
        if not head.startswith(MEDIA_TYPES[mtype]):
            return "INVALID_DATA_URI", f"the data: URI's bytes are not a {mtype} image"
        return None
    if _SCHEME.match(uri) and not re.match(r"^[A-Za-z]:[\\/]", uri):
        return "UNSAFE_ASSET_URI", f"URL scheme {uri.split(':', 1)[0]!r} is not allowed (only data: URIs and relative files)"
    if uri.startswith(("/", "\\")) or re.match(r"^[A-Za-z]:", uri):
        return "UNSAFE_ASSET_URI", "absolute paths are not allowed; use a path relative to the rig file"
    if "\\" in uri:
        return "UNSAFE_ASSET_URI", "backslashes are not allowed in asset paths; use '/'"
    if any(seg == ".." for seg in uri.split("/")):
        return "UNSAFE_ASSET_URI", "'..' segments are not allowed; keep assets in the rig's folder"
    return None


def image_bytes(uri: str, base_dir=None, *, source=None, pointer=None, max_bytes=256 * 1024 * 1024) -> bytes:
    """The bytes of an image asset.

    Parameters
    ----------
    uri : str
        A ``data:`` URI or a relative path.
    base_dir : path-like, optional
        Folder the rig was loaded from; relative references are resolved against it and must
        stay inside it (symlinks included).

    Raises
    ------
    UnsafeInputError, RigFormatError
        Located at ``source``/``pointer``.
    """
    problem = check_uri(uri)
    if problem:
        raise UnsafeInputError(problem[1], source=source, pointer=pointer, code=problem[0])
    if uri.startswith("data:"):
        payload = _DATA.match(uri).group(3)
        try:
            return base64.b64decode(payload, validate=True)
        except (binascii.Error, ValueError):
            raise RigFormatError("broken base64 in data: URI", source=source, pointer=pointer,
                                 code="INVALID_DATA_URI") from None
    if base_dir is None:
        raise RigFormatError(f"relative image {uri!r} needs the rig's folder; load the rig from a file",
                             source=source, pointer=pointer, code="ASSET_NOT_FOUND")
    base = Path(base_dir).resolve()
    target = (base / uri).resolve()
    if base != target and base not in target.parents:
        raise UnsafeInputError(f"{uri!r} leaves the rig's folder (through a symlink?)", source=source,
                               pointer=pointer, code="UNSAFE_ASSET_URI")
    try:
        if target.stat().st_size > max_bytes:
            raise RigFormatError(f"image {uri!r} is over the size limit", source=source, pointer=pointer,
                                 code="FILE_TOO_LARGE")
        return target.read_bytes()
    except OSError as exc:
        raise RigFormatError(f"cannot read image {uri!r}: {exc.strerror or exc}", source=source,
                             pointer=pointer, code="ASSET_NOT_FOUND") from None


def data_uri(data: bytes, media_type: str = "image/png") -> str:
    """A base64 ``data:`` URI for ``data``."""
    return f"data:{media_type};base64," + base64.b64encode(data).decode("ascii")
