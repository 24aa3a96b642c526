"""The documentation stays true: its examples validate and its tables name every schema member."""

import json
import re

import nwaymorph_fmt as nwm
from nwaymorph_fmt.validate import schema

from ..conftest import ROOT

FORMAT = (ROOT / "docs" / "format.md").read_text()


def test_format_example_is_a_valid_rig():
    block = re.search(r"```json\n(.*?)```", FORMAT, re.S).group(1)
    report = nwm.validate(json.loads(block))
    assert report.ok and not report.issues, report.issues


def test_every_schema_member_is_documented():
    names = set()

    def walk(node):
        if isinstance(node, dict):
            names.update(node.get("properties", {}))
            for v in node.values():
                walk(v)
        elif isinstance(node, list):
            for v in node:
                walk(v)

    walk(schema())
    missing = sorted(n for n in names if f"`{n}`" not in FORMAT)
    assert not missing
