"""Where the extension lives, and helpers shared by the Inkscape extension tests."""

import json
import os
import re
import sys
from pathlib import Path

from lxml import etree

ROOT = Path(__file__).resolve().parents[2]
EXT_DIR = ROOT / "src" / "nwaymorph_fmt" / "inkscape_extension"
DATA = Path(__file__).resolve().parent / "data"
SVG_DATA = DATA / "svg"
NS = "urn:nwaymorph:rig:1"
INKSCAPE_NS = "http://www.inkscape.org/namespaces/inkscape"
SVG_NS = "http://www.w3.org/2000/svg"

# the extension's scripts import their shared module the way Inkscape runs them: from their folder
if str(EXT_DIR) not in sys.path:
    sys.path.insert(0, str(EXT_DIR))

# the project's golden switch drives inkex's own (tests/inkscape goldens are inkex refs)
if os.environ.get("NWAYMORPH_UPDATE_GOLDEN") == "1":
    os.environ["EXPORT_COMPARE"] = "3"


class DataDirMixin:
    """For inkex TestCases: data in tests/inkscape/data; references may be missing while being made."""

    @classmethod
    def datadir(cls):
        return str(DATA)

    @classmethod
    def data_file(cls, filename, *parts, check_exists=True):
        return super().data_file(filename, *parts, check_exists=check_exists and filename != "refs")


def nwaymorph_bin():
    """The nwaymorph console script of the Python running the tests."""
    path = Path(sys.executable).parent / "nwaymorph"
    assert path.is_file(), f"{path} missing: install the project (pip install -e .)"
    return str(path)


def embedded_rig(svg_bytes):
    """The JSON of the rig embedded in an SVG document (bytes), as a dict."""
    root = etree.fromstring(svg_bytes)
    found = list(root.iter(f"{{{NS}}}rig"))
    assert len(found) == 1, f"{len(found)} embedded rigs"
    return json.loads(found[0].text)


def layers(svg_bytes):
    """{label: element} of the document's layers."""
    root = etree.fromstring(svg_bytes)
    return {g.get(f"{{{INKSCAPE_NS}}}label"): g for g in root.iter(f"{{{SVG_NS}}}g")
            if g.get(f"{{{INKSCAPE_NS}}}groupmode") == "layer"}


def path_points(d):
    """The (x, y) points of an absolute M/L/Z path as written by nwaymorph pose and the mesh layer."""
    numbers = [float(x) for x in re.findall(r"-?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?", d)]
    return list(zip(numbers[0::2], numbers[1::2]))


def validate_svg(svg_bytes):
    """``nwm.validate`` report of an SVG document given as bytes (through a temporary file)."""
    import tempfile

    from nwaymorph_fmt.validate import validate

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "document.svg"
        path.write_bytes(svg_bytes)
        return validate(path)


def run_extension(cls, *args):
    """Run extension class ``cls`` on ``args`` (the document first) as Inkscape does.

    Returns (output bytes, stderr text, exit status); the exit status is ``None`` when the
    extension finished, else inkex's abort status.
    """
    import contextlib
    import io

    out, err = io.BytesIO(), io.StringIO()
    status = None
    saved = os.environ.get("DOCUMENT_PATH")
    os.environ["DOCUMENT_PATH"] = str(args[0])  # as Inkscape sets it: the document's own file
    with contextlib.redirect_stderr(err):
        try:
            cls().run([str(a) for a in args], output=out)
        except SystemExit as stop:
            status = stop.code
        finally:
            if saved is None:
                os.environ.pop("DOCUMENT_PATH", None)
            else:
                os.environ["DOCUMENT_PATH"] = saved
    return out.getvalue(), err.getvalue(), status


def assert_aborts(cls, *args, says):
    """``cls`` on ``args`` stops with one line on stderr containing ``says``, and no traceback."""
    out, err, status = run_extension(cls, *args)
    assert status not in (None, 0), f"expected an abort, got output {out[:200]!r}"
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in err, err
    assert says in lines[0], lines[0]
    return lines[0]
