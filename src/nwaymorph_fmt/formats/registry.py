"""Importer and exporter plugins, found through entry points and loaded lazily.

Two entry-point groups, ``nwaymorph_fmt.importers`` and ``nwaymorph_fmt.exporters``; each entry
point names an object (a class or an instance) with at least:

- ``id``: lowercase slug (``"lottie"``), the ``--format`` value;
- ``name``: a human name;
- ``extensions``: dotted file extensions it handles (``(".json",)``).

The built-in formats register through the same groups in the project's ``pyproject.toml``.
A plugin that fails to import is recorded, listed by ``nwaymorph plugins`` with the reason, and
raises :class:`~nwaymorph_fmt.errors.PluginError` only when it is asked for.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib.metadata import entry_points
from pathlib import PurePath

from ..errors import PluginError, UnknownFormatError

__all__ = ["GROUPS", "PluginInfo", "available", "get", "for_filename", "register", "unregister"]

GROUPS = {"importers": "nwaymorph_fmt.importers", "exporters": "nwaymorph_fmt.exporters"}

# kind -> id -> plugin object, filled lazily from entry points or by register()
_loaded: dict[str, dict[str, object]] = {"importers": {}, "exporters": {}}
_failed: dict[str, dict[str, str]] = {"importers": {}, "exporters": {}}
_registered: dict[str, dict[str, object]] = {"importers": {}, "exporters": {}}


@dataclass(frozen=True, slots=True)
class PluginInfo:
    """What ``nwaymorph plugins`` shows for one plugin."""

    kind: str
    id: str
    name: str
    extensions: tuple[str, ...]
    origin: str
    error: str | None = None


def _check_kind(kind):
    if kind not in GROUPS:
        raise ValueError(f"plugin kind must be one of {sorted(GROUPS)}, not {kind!r}")


def _entry_points(kind):
    return {ep.name: ep for ep in entry_points(group=GROUPS[kind])}


def _instantiate(obj):
    return obj() if isinstance(obj, type) else obj


def get(kind: str, plugin_id: str):
    """The plugin ``plugin_id`` of ``kind`` (``"importers"`` or ``"exporters"``).

    Raises
    ------
    UnknownFormatError
        If no such plugin is installed.
    PluginError
        If it is installed but failed to load (the message says why).
    """
    _check_kind(kind)
    if plugin_id in _registered[kind]:
        return _registered[kind][plugin_id]
    if plugin_id in _loaded[kind]:
        return _loaded[kind][plugin_id]
    eps = _entry_points(kind)
    if plugin_id not in eps:
        known = ", ".join(sorted(set(eps) | set(_registered[kind]))) or "none"
        raise UnknownFormatError(f"no {kind[:-1]} named {plugin_id!r} (available: {known})")
    try:
        plugin = _instantiate(eps[plugin_id].load())
    except Exception as exc:  # a broken plugin must not break the others
        reason = f"{type(exc).__name__}: {exc}"
        _failed[kind][plugin_id] = reason
        raise PluginError(f"{kind[:-1]} {plugin_id!r} failed to load: {reason}") from exc
    _loaded[kind][plugin_id] = plugin
    return plugin


def available(kind: str) -> list[PluginInfo]:
    """Every plugin of ``kind``, loading each to learn its name and extensions."""
    _check_kind(kind)
    infos = []
    ids = sorted(set(_entry_points(kind)) | set(_registered[kind]))
    for pid in ids:
        origin = "registered" if pid in _registered[kind] else _entry_points(kind)[pid].value
        try:
            p = get(kind, pid)
        except PluginError:
            infos.append(PluginInfo(kind, pid, pid, (), origin, _failed[kind].get(pid)))
            continue
        infos.append(PluginInfo(kind, pid, getattr(p, "name", pid), tuple(getattr(p, "extensions", ())), origin))
    return infos


def for_filename(kind: str, filename) -> object:
    """The plugin of ``kind`` whose extensions match ``filename`` (longest suffix wins).

    Raises
    ------
    UnknownFormatError
        If none matches, or several match equally (the message lists them; pass a format id).
    """
    name = PurePath(str(filename)).name.lower()
    best, best_len, ties = None, 0, []
    for info in available(kind):
        if info.error:
            continue
        for ext in info.extensions:
            if name.endswith(ext.lower()):
                if len(ext) > best_len:
                    best, best_len, ties = info.id, len(ext), [info.id]
                elif len(ext) == best_len and info.id not in ties:
                    ties.append(info.id)
    if best is None:
        raise UnknownFormatError(f"no {kind[:-1]} handles {PurePath(str(filename)).name!r}; pass --format")
    if len(ties) > 1:
        raise UnknownFormatError(
            f"{PurePath(str(filename)).name!r} could be {' or '.join(sorted(ties))}; pass --format"
        )
    return get(kind, best)


def register(kind: str, plugin) -> None:
    """Register a plugin at run time (tests, scripts); it takes precedence over entry points."""
    _check_kind(kind)
    plugin = _instantiate(plugin)
    _registered[kind][plugin.id] = plugin


def unregister(kind: str, plugin_id: str) -> None:
    """Remove a plugin registered with :func:`register` (entry points are untouched)."""
    _check_kind(kind)
    _registered[kind].pop(plugin_id, None)
