"""Regenerate svg/rigged.svg: svg/poses.svg with tests/data/rigs/valid/square.json embedded.

Run from anywhere with inkex installed: ``python tests/inkscape/data/make_rigged.py``. The rig's
poses get ``source.layer`` (the layers of poses.svg), the layers their positions, and a
"Pose space" layer (as Build rig from layers draws it) holds an open path ``walk``.
"""

import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[2]
sys.path.insert(0, str(ROOT / "src" / "nwaymorph_fmt" / "inkscape_extension"))

import inkex  # noqa: E402
from lxml import etree  # noqa: E402

import nwaymorph_common as nwc  # noqa: E402

svg = inkex.load_svg(str(HERE / "svg" / "poses.svg")).getroot()
rig = json.loads((ROOT / "tests" / "data" / "rigs" / "valid" / "square.json").read_text())
for pose in rig["poses"]:
    pose["source"] = {"layer": pose["id"]}
    nwc.set_position(svg.getElementById(pose["id"]), *pose["position"])
nwc.write_rig(svg, nwc.format_rig(rig))
layer = nwc.draw_pose_space(svg, rig)
walk = etree.SubElement(layer, "{http://www.w3.org/2000/svg}path")
walk.set("id", "walk")
walk.set("{http://www.inkscape.org/namespaces/inkscape}label", "walk")
walk.set("style", "fill:none;stroke:#000000;stroke-width:0.02")
walk.set("d", "M 0,0 C 0.25,-0.5 0.75,-0.5 1,0")
(HERE / "svg" / "rigged.svg").write_bytes(etree.tostring(svg.getroottree(), xml_declaration=True, encoding="UTF-8"))
