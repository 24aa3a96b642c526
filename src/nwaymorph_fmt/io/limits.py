"""Input limits with sensible defaults; each has its own error code when exceeded."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Limits", "DEFAULT_LIMITS"]


@dataclass(frozen=True, slots=True)
class Limits:
    """Upper bounds on what a reader accepts.

    Attributes
    ----------
    max_bytes : int
        Largest input file (code ``FILE_TOO_LARGE``). Default 256 MiB.
    max_depth : int
        Deepest nesting of JSON arrays/objects or XML elements (``DOCUMENT_TOO_DEEP``).
    max_vertices : int
        Most vertices in one part (``TOO_MANY_VERTICES``).
    max_image_pixels : int
        Largest decoded image, width x height (``IMAGE_TOO_LARGE``).
    max_objects : int
        Most entries in any one of the rig's lists of poses, parts, paths and images, and in
        a part's shapes (``TOO_MANY_OBJECTS``). Schema checks cost about a millisecond per
        object, so this bounds the time a file of many tiny objects can take.
    """

    max_bytes: int = 256 * 1024 * 1024
    max_depth: int = 64
    max_vertices: int = 2_000_000
    max_image_pixels: int = 64 * 1024 * 1024
    max_objects: int = 10_000


DEFAULT_LIMITS = Limits()
