"""`nwaymorph build`: inputs to a validated rig file, summary, notes, --embed, errors.

The mesh comes from ``nwaymorph_fmt.mapping.build_rig``. These tests check the command's own
work (importing, wiring the drawing into the rig, writing, reporting), so they run against a
stand-in ``build_rig`` that meshes drawings whose poses have equally many outline points by
triangulating the reference outline (``triangle``, no Steiner points) and reusing the triangles.
"""

from pathlib import Path

import numpy as np
import pytest
import triangle as tr
from lxml import etree

import nwaymorph_fmt as nwm
from nwaymorph_fmt import mapping
from nwaymorph_fmt.cli import main
from nwaymorph_fmt.cli.build import rig_summary
from nwaymorph_fmt.model import rig_from_meshes

DATA = Path(__file__).parent.parent / "data"
INK = "http://www.inkscape.org/namespaces/inkscape"


def hexagon(centre, radius, phase=0.0):
    t = phase + np.arange(6) * np.pi / 3
    return np.c_[centre[0] + radius * np.cos(t), centre[1] + radius * np.sin(t)]


def svg_with_layers(path, hidden=True):
    layers = []
    for k, (c, r, ph) in enumerate([((50, 50), 30, 0.0), ((55, 50), 25, 0.2), ((50, 45), 32, -0.1)]):
        pts = " ".join(f"{x:.4f},{y:.4f}" for x, y in hexagon(c, r, ph))
        layers.append(f'<g inkscape:groupmode="layer" inkscape:label="P{k}" id="layer{k}">'
                      f'<polygon id="hex{k}" points="{pts}" fill="#336699"/></g>')
    if hidden:
        layers.append('<g inkscape:groupmode="layer" inkscape:label="ghost" id="layer9" style="display:none">'
                      '<rect width="3" height="3"/></g>')
    path.write_text(f'<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="{INK}" width="100" height="100" '
                    f'viewBox="0 0 100 100">{"".join(layers)}</svg>')
    return path


def stand_in_build_rig(outlines, positions, markers=None, *, reference=None, part_ids=None, styles=None,
                       tolerance=None, max_area=None, holes=None):
    ref = np.asarray(outlines[reference], dtype=float)
    n = len(ref)
    if any(len(o) != n for o in outlines.values()):
        raise mapping_error("stand-in needs equal outline lengths")
    seg = np.c_[np.arange(n), (np.arange(n) + 1) % n]
    mesh = tr.triangulate({"vertices": ref, "segments": seg}, "pQ")
    tri = mesh["triangles"]
    u, v = ref[tri[:, 1]] - ref[tri[:, 0]], ref[tri[:, 2]] - ref[tri[:, 0]]
    area = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
    tri = np.where((area < 0)[:, None], tri[:, ::-1], tri)
    rig = rig_from_meshes(tri, {p: np.asarray(o, float) for p, o in outlines.items()}, positions,
                          part_id=part_ids[0], reference_pose=reference)
    stand_in_build_rig.calls.append({"markers": markers, "tolerance": tolerance, "max_area": max_area})
    return rig


def mapping_error(msg):
    return nwm.MappingError(msg)


@pytest.fixture
def stand_in(monkeypatch):
    stand_in_build_rig.calls = []
    monkeypatch.setattr(mapping, "build_rig", stand_in_build_rig, raising=False)
    return stand_in_build_rig


def test_build_svg_layers_to_json(tmp_path, stand_in, capsys):
    src = svg_with_layers(tmp_path / "hex.svg")
    out = tmp_path / "hex.json"
    assert main(["build", str(src), "-o", str(out), "--tolerance", "0.5", "--max-area", "40"]) == 0
    captured = capsys.readouterr()
    assert "hidden layer 'ghost' skipped" in captured.err
    rig = nwm.load(out)  # load validates
    assert [p.name for p in rig.poses] == ["P0", "P1", "P2"]
    assert [p.source.layer for p in rig.poses] == ["layer0", "layer1", "layer2"]
    assert rig.positions.tolist() == [[0, 0], [1, 0], [-1, 0]]  # default layout: others on the unit circle
    part = rig.parts[0]
    assert part.shapes["P1"].source == "hex1"
    assert part.shapes["P0"].style.fill == pytest.approx((0x33 / 255, 0x66 / 255, 0x99 / 255, 1.0))
    assert stand_in.calls == [{"markers": None, "tolerance": 0.5, "max_area": 40.0}]
    s = rig_summary(rig)
    assert s["poses"] == 3 and s["parts"] == 1 and s["vertices"] == 6 and s["triangles"] == 4
    assert f"3 poses, 1 parts, 6 vertices, 4 triangles, 0 Steiner points, smallest angle {s['min_angle']:.1f} deg" \
        in captured.out


def test_rig_summary_smallest_angle_matches_a_closed_form():
    # right isosceles triangle: 45 degrees; an equilateral one in the second pose: 60
    tri = [[0, 1, 2]]
    rig = rig_from_meshes(tri, {"a": [[0, 0], [1, 0], [0, 1]], "b": [[0, 0], [1, 0], [0.5, np.sqrt(3) / 2]]},
                          {"a": (0, 0), "b": (1, 0)})
    assert rig_summary(rig)["min_angle"] == pytest.approx(45.0)


def test_reference_option_and_markers_reach_the_mapping(tmp_path, stand_in):
    doc = (DATA / "svg" / "labels.svg").read_text()
    src = tmp_path / "labels.svg"
    src.write_text(doc)
    # one part per layer so the stand-in can mesh it: keep the torso polygons only, with markers
    tree = etree.parse(str(src))
    for el in tree.iter("{http://www.w3.org/2000/svg}ellipse"):
        el.getparent().remove(el)
    for layer, (x, y) in zip(tree.getroot().iter("{http://www.w3.org/2000/svg}g"), [(40, 35), (42, 35)]):
        if layer.get(f"{{{INK}}}groupmode") == "layer":
            etree.SubElement(layer, "{http://www.w3.org/2000/svg}circle",
                             {"{urn:nwaymorph:rig:1}marker": "shoulder", "cx": str(x), "cy": str(y), "r": "1"})
    tree.write(str(src))
    out = tmp_path / "labels.json"
    assert main(["build", str(src), "-o", str(out), "--reference", "closed"]) == 0
    rig = nwm.load(out)
    assert rig.parts[0].correspondence.reference_pose == "closed"
    assert rig.pose("closed").position == (0.0, 0.0)
    assert stand_in.calls[0]["markers"] == {"open": [0], "closed": [0]}


def test_build_one_image_keeps_the_texture(tmp_path, stand_in):
    out = tmp_path / "disc.json"
    assert main(["build", str(DATA / "images" / "disc.png"), "-o", str(out)]) == 0
    rig = nwm.load(out)
    shape = rig.parts[0].shapes["disc"]
    assert rig.assets[0].uri.startswith("data:image/png;base64,")
    assert shape.texture.image == rig.assets[0].id
    assert np.allclose(shape.texture.uv, shape.vertices)  # the canvas is the image's pixel grid


def test_embed_writes_the_rig_into_a_copy_of_the_svg(tmp_path, stand_in):
    src = svg_with_layers(tmp_path / "hex.svg")
    before = src.read_bytes()
    out = tmp_path / "hex-rig.svg"
    assert main(["build", str(src), "-o", str(out), "--embed"]) == 0
    assert src.read_bytes() == before
    root = etree.parse(str(out)).getroot()
    assert [g.get("id") for g in root.iter("{http://www.w3.org/2000/svg}g")][:3] == ["layer0", "layer1", "layer2"]
    assert nwm.load(out).pose_ids == ["P0", "P1", "P2"]


@pytest.mark.parametrize("argv_tail, words", [
    (["--embed"], "ending in .svg"),
    (["--tolerance", "0"], "--tolerance must be > 0"),
    (["--reference", "nope"], "no pose 'nope'"),
])
def test_bad_options_exit_2_and_write_nothing(tmp_path, stand_in, capsys, argv_tail, words):
    src = svg_with_layers(tmp_path / "hex.svg")
    out = tmp_path / "hex.json"
    assert main(["build", str(src), "-o", str(out), *argv_tail]) == 2
    err = capsys.readouterr().err
    assert words in err and "Traceback" not in err
    assert not out.exists()


def test_bad_drawing_exits_2_with_location_and_writes_nothing(tmp_path, stand_in, capsys):
    out = tmp_path / "x.json"
    bad = DATA / "svg" / "bad" / "open_path.svg"
    assert main(["build", str(bad), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"{bad}:3: layer 'Pose 1', element stroke7: open path" in err
    assert not out.exists()
