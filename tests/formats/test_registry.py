"""The plugin registry: runtime registration, lookup by id and by file name."""

import pytest

import nwaymorph_fmt as nwm
from nwaymorph_fmt.formats import registry


class Dummy:
    id = "dummy-test"
    name = "Dummy"
    extensions = (".dummy", ".x.json")


def test_register_lookup_unregister():
    registry.register("exporters", Dummy)
    try:
        assert isinstance(registry.get("exporters", "dummy-test"), Dummy)
        assert registry.for_filename("exporters", "A.DUMMY").id == "dummy-test"
        assert any(i.id == "dummy-test" for i in registry.available("exporters"))
    finally:
        registry.unregister("exporters", "dummy-test")
    with pytest.raises(nwm.UnknownFormatError):
        registry.get("exporters", "dummy-test")


def test_unknown_extension():
    with pytest.raises(nwm.UnknownFormatError, match="pass --format"):
        registry.for_filename("exporters", "file.unknown-ext")


def test_bad_kind():
    with pytest.raises(ValueError):
        registry.get("widgets", "x")


def test_broken_entry_point_is_reported_not_raised(monkeypatch):
    class EP:
        name, value = "broken-test", "nowhere.module:Thing"

        def load(self):
            raise ModuleNotFoundError("No module named 'nowhere'")

    monkeypatch.setattr(registry, "_entry_points", lambda kind: {"broken-test": EP()})
    infos = registry.available("importers")
    assert [(i.id, bool(i.error)) for i in infos] == [("broken-test", True)]
    with pytest.raises(nwm.PluginError, match="nowhere"):
        registry.get("importers", "broken-test")
