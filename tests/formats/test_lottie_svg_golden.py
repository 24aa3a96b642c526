"""Goldens of a small vector clip's Lottie and SVG exports, to see every change of the output.

Numbers are normalised to 2 decimals before comparing (float noise from numpy or the solver
must not fail the test); ``NWAYMORPH_UPDATE_GOLDEN=1`` rewrites the files. A mismatch shows a
unified diff.
"""

from __future__ import annotations

import difflib
import json
import os
import re
from pathlib import Path

from lxml import etree

from nwaymorph_fmt.formats.lottie_export import lottie_document
from nwaymorph_fmt.formats.svg_anim_export import svg_document

from .lottie_svg_clips import vector_clip

GOLDEN = Path(__file__).resolve().parent.parent / "golden"
_NUM = re.compile(r"-?\d+\.\d+")


def _round(obj):
    if isinstance(obj, float):
        return round(obj, 2) + 0.0
    if isinstance(obj, list):
        return [_round(x) for x in obj]
    if isinstance(obj, dict):
        return {k: _round(v) for k, v in obj.items()}
    return obj


def _fuzzy_text(text):
    return _NUM.sub(lambda m: f"{float(m.group()):.2f}", text)


def _check(path: Path, text: str):
    if os.environ.get("NWAYMORPH_UPDATE_GOLDEN") == "1":
        path.write_text(text, encoding="utf-8")
    expected = path.read_text(encoding="utf-8")
    if text != expected:
        diff = "".join(difflib.unified_diff(expected.splitlines(True), text.splitlines(True),
                                            str(path), "current export", n=2))
        raise AssertionError(f"export differs from {path.name} (NWAYMORPH_UPDATE_GOLDEN=1 rewrites):\n{diff[:6000]}")


def _clip():
    return vector_clip(frames=4, fps=4.0)


def test_lottie_golden():
    doc, _ = lottie_document(_clip(), {"tolerance": 0.5})
    _check(GOLDEN / "lottie" / "morph.json", json.dumps(_round(doc), indent=1) + "\n")


def test_svg_golden():
    root = etree.fromstring(svg_document(_clip(), {"tolerance": 0.5}))
    etree.indent(root, space=" ")
    _check(GOLDEN / "svg" / "morph.svg", _fuzzy_text(etree.tostring(root, encoding="unicode")) + "\n")
