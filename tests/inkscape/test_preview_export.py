"""Preview pose and the Save As extensions, through the real `nwaymorph pose` and `nwaymorph export`."""

import json

import numpy as np
import pytest

from ._ext import NS, SVG_DATA, assert_aborts, layers, path_points, run_extension, validate_svg

import nwaymorph_add_path  # noqa: E402  (found through _ext's sys.path entry)
import nwaymorph_lottie  # noqa: E402
import nwaymorph_preview  # noqa: E402
import nwaymorph_svg_anim  # noqa: E402


RIGGED = SVG_DATA / "rigged.svg"
POSES = SVG_DATA / "poses.svg"
REST = [(0, 0), (100, 0), (100, 100), (0, 100)]
LEAN = [(0, 0), (150, 20), (140, 120), (-10, 90)]


def _preview_points(svg_bytes):
    layer = layers(svg_bytes)
    preview = [g for g in layer.values() if g.get(f"{{{NS}}}role") == "preview"]
    assert len(preview) == 1
    paths = list(preview[0].iter("{*}path"))
    assert len(paths) == 1  # one part
    return path_points(paths[0].get("d")), preview[0]


@pytest.mark.parametrize("at, expected", [(("0", "0"), REST), (("1", "0"), LEAN)])
def test_preview_at_a_pose_draws_that_pose(at, expected):
    # independent truth: N-way interpolation reproduces each base pose at its own position
    out, err, status = run_extension(nwaymorph_preview.NwaymorphPreview, RIGGED, f"--u={at[0]}", f"--v={at[1]}")
    assert status is None and err == ""
    points, layer = _preview_points(out)
    np.testing.assert_allclose(points, expected, atol=2e-3)
    assert layer.get("{http://sodipodi.sourceforge.net/DTD/sodipodi-0.dtd}insensitive") == "true"
    assert validate_svg(out).ok


def test_preview_replaces_the_previous_one(tmp_path):
    first, _, _ = run_extension(nwaymorph_preview.NwaymorphPreview, RIGGED, "--u=1", "--v=0")
    (tmp_path / "first.svg").write_bytes(first)
    second, _, status = run_extension(nwaymorph_preview.NwaymorphPreview, tmp_path / "first.svg", "--u=0", "--v=0")
    assert status is None
    points, layer = _preview_points(second)  # still exactly one preview layer
    np.testing.assert_allclose(points, REST, atol=2e-3)
    ids = [el.get("id") for el in layer.iter() if el.get("id")]
    assert len(ids) == len(set(ids)) and all(i.startswith("nwaymorph-preview") for i in ids)


def test_preview_without_a_rig_says_build_first():
    assert_aborts(nwaymorph_preview.NwaymorphPreview, POSES, "--u=0", "--v=0", says="Build rig from layers first")


def test_lottie_save_as_writes_the_rigs_first_path():
    out, err, status = run_extension(nwaymorph_lottie.NwaymorphLottie, RIGGED)
    assert status is None and err == ""
    lottie = json.loads(out)
    assert lottie["nm"] == "go" and lottie["fr"] == 24 and (lottie["w"], lottie["h"]) == (150, 120)
    assert lottie["op"] - lottie["ip"] == 25
    assert [layer["nm"] for layer in lottie["layers"]] == ["square"]


def test_lottie_of_a_path_made_by_add_path(tmp_path):
    added, _, _ = run_extension(nwaymorph_add_path.NwaymorphAddPath, RIGGED, "--id=walk", "--duration=1", "--fps=10")
    (tmp_path / "walk.svg").write_bytes(added)
    out, _, status = run_extension(nwaymorph_lottie.NwaymorphLottie, tmp_path / "walk.svg", "--path_id=walk")
    assert status is None
    lottie = json.loads(out)
    # the exporter's frame count includes both ends, as for the 1 s "go" path at 24 fps (25)
    assert lottie["nm"] == "walk" and lottie["fr"] == 10 and lottie["op"] - lottie["ip"] == 11


def test_animated_svg_save_as():
    out, _, status = run_extension(nwaymorph_svg_anim.NwaymorphSvgAnim, RIGGED)
    assert status is None
    assert out.startswith(b"<?xml") and b"<animate" in out


def test_save_as_names_the_paths_when_one_is_missing():
    assert_aborts(nwaymorph_svg_anim.NwaymorphSvgAnim, RIGGED, "--path_id=nope",
                  says="no animation path 'nope' (paths: go)")


def test_save_as_without_paths_explains_add_path(tmp_path):
    text = RIGGED.read_text(encoding="utf-8")
    start = text.index('"paths": [')
    end = text.index("\n", start)
    (tmp_path / "nopaths.svg").write_text(text[:start] + '"paths": [],' + text[end:], encoding="utf-8")
    assert_aborts(nwaymorph_lottie.NwaymorphLottie, tmp_path / "nopaths.svg", says="Add path")
