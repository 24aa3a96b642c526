"""The exporter protocol every ``nwaymorph_fmt.exporters`` plugin implements.

An exporter is a class (instantiated once by the registry) or an instance with:

``id`` : str
    Lowercase slug, the ``--format`` value (``"spritesheet"``).
``name`` : str
    Human name.
``extensions`` : tuple of str
    Dotted extensions it claims for format inference from the output name (``(".gif",)``);
    empty for outputs that are not single files (a folder).
``media_type`` : str
    IANA media type of the main output.
``Options`` : dataclass type
    Every option with a default and a docstring; ``Options()`` must be valid.
``write(clip, out_path, options=None, *, progress=None) -> dict``
    Write ``clip`` (an :class:`~nwaymorph_fmt.anim.Clip`) to ``out_path`` atomically (nothing
    half-written, the previous output kept on failure), raising
    :class:`~nwaymorph_fmt.errors.ExportError` for impossible requests. ``progress``, when
    given, is called as ``progress(done, total)`` while frames are produced. Returns a summary
    ``{"format": id, "files": [{"path": str, "bytes": int}, ...], "frames": int, ...}``.

Generic options (``fps``, ``size``, ``tolerance``, ...) reach exporters through
:func:`make_options`, which fills only the fields an exporter's ``Options`` declares.
"""

from __future__ import annotations

import dataclasses
import inspect
from typing import Callable, Protocol, runtime_checkable

__all__ = ["Exporter", "Progress", "make_options", "accepts_progress", "file_entry"]

Progress = Callable[[int, int], None]


@runtime_checkable
class Exporter(Protocol):
    """What an exporter plugin provides (see the module docstring)."""

    id: str
    name: str
    extensions: tuple[str, ...]
    media_type: str
    Options: type

    def write(self, clip, out_path, options=None, *, progress: Progress | None = None) -> dict:
        """Write ``clip`` to ``out_path`` and return a summary of the files written."""


def make_options(exporter, values=None):
    """An ``exporter.Options`` with the entries of ``values`` that it declares.

    Parameters
    ----------
    exporter : Exporter
    values : dict, optional
        Option name -> value; ``None`` values are skipped (the option keeps its default).

    Returns
    -------
    options : exporter.Options instance
    ignored : list of str
        Names in ``values`` (with a non-``None`` value) that the exporter does not accept.
    """
    names = {f.name for f in dataclasses.fields(exporter.Options)}
    given = {k: v for k, v in (values or {}).items() if v is not None}
    accepted = {k: v for k, v in given.items() if k in names}
    return exporter.Options(**accepted), sorted(set(given) - names)


def accepts_progress(exporter) -> bool:
    """Whether ``exporter.write`` takes a ``progress`` keyword."""
    try:
        return "progress" in inspect.signature(exporter.write).parameters
    except (TypeError, ValueError):
        return False


def file_entry(path) -> dict:
    """The summary entry ``{"path": str, "bytes": int}`` of a written file."""
    import os

    return {"path": str(path), "bytes": os.path.getsize(path)}
