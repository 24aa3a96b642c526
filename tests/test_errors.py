"""The error hierarchy: located messages and builtin bases."""

import pytest

import nwaymorph_fmt as nwm


def test_location_formats():
    assert str(nwm.RigFormatError("bad", source="a.json", pointer="/parts/0")) == "a.json:/parts/0: bad"
    assert str(nwm.ParseError("bad", source="a.svg", line=3, column=7)) == "a.svg:3:7: bad"
    assert str(nwm.SolverError("bad")) == "bad"
    assert str(nwm.RigFormatError("bad", source="a.json", pointer="")) == "a.json:: bad"


def test_builtin_bases():
    assert issubclass(nwm.RigFormatError, ValueError)
    assert issubclass(nwm.UnknownFormatError, LookupError)
    assert issubclass(nwm.SolverError, ArithmeticError)
    for name in nwm.errors.__all__:
        assert issubclass(getattr(nwm, name), nwm.NwaymorphError)


def test_located_fills_only_missing_parts():
    err = nwm.RigFormatError("x", pointer="/a").located(source="f.json", pointer="/b")
    assert (err.source, err.pointer) == ("f.json", "/a")


def test_schema_error_keeps_issues(tmp_path):
    f = tmp_path / "r.json"
    f.write_text('{"asset": {"format": "nwaymorph-rig", "version": "1.0"}, "poses": [], "parts": []}')
    with pytest.raises(nwm.SchemaError) as info:
        nwm.load(f)
    assert len(info.value.issues) == 2 and info.value.pointer in ("/poses", "/parts")
