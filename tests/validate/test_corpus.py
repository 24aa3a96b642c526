"""Every deliberately broken rig gives its expected code at its expected pointer."""

import json

import pytest

import nwaymorph_fmt as nwm
from nwaymorph_fmt.cli import main

from ..conftest import DATA

BROKEN = DATA / "rigs" / "broken"
EXPECTED = json.loads((BROKEN / "EXPECTED.json").read_text())


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_broken_rig_reports_code_at_pointer(name):
    exp = EXPECTED[name]
    report = nwm.validate(BROKEN / name)
    found = [(i.code, i.pointer) for i in report.errors]
    assert (exp["code"], exp["pointer"]) in found, found
    assert not report.ok
    assert report.readable is not exp["unreadable"]


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_broken_rig_cli_exit_code(name, capsys):
    code = main(["validate", str(BROKEN / name)])
    out = capsys.readouterr().out
    assert code == (2 if EXPECTED[name]["unreadable"] else 1)
    exp = EXPECTED[name]
    assert f"{BROKEN / name}:{exp['pointer']}: error {exp['code']} " in out


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_broken_rig_load_raises_located_error(name):
    with pytest.raises(nwm.RigFormatError) as info:
        nwm.load(BROKEN / name)
    err = info.value
    assert err.source == str(BROKEN / name)
    assert str(err).startswith(str(BROKEN / name) + ":")


def test_every_code_is_documented():
    from nwaymorph_fmt.validate import CODES

    doc = (DATA.parent.parent / "docs" / "validation.md").read_text()
    missing = [c for c in CODES if f"`{c}`" not in doc]
    assert not missing


def test_corpus_codes_are_known():
    from nwaymorph_fmt.validate import CODES

    assert {e["code"] for e in EXPECTED.values()} <= set(CODES)
