"""Set pose-space position and Add path on a small rigged document: goldens plus checks of the rig.

The goldens (data/refs/*.svg) are inkex comparison references; float noise is normalised by
inkex's CompareNumericFuzzy. Regenerate with NWAYMORPH_UPDATE_GOLDEN=1 (or EXPORT_COMPARE=3).
"""

import math
import os

import pytest
from inkex.tester import ComparisonMixin, TestCase
from inkex.tester.filters import CompareNumericFuzzy

from ._ext import DATA, NS, DataDirMixin, assert_aborts, embedded_rig, layers, run_extension, validate_svg

import nwaymorph_add_path  # noqa: E402  (found through _ext's sys.path entry)
import nwaymorph_position  # noqa: E402
import nwaymorph_preview  # noqa: E402


class PositionGolden(DataDirMixin, ComparisonMixin, TestCase):
    effect_class = nwaymorph_position.NwaymorphPosition
    compare_file = "svg/rigged.svg"
    compare_filters = [CompareNumericFuzzy()]
    comparisons_cmpfile_dict = {
        ("--u=0.5", "--v=1"): "position__current_layer.svg",
        ("--id=rest-square", "--u=-1", "--v=0.25"): "position__selected_object.svg",
    }


class AddPathGolden(DataDirMixin, ComparisonMixin, TestCase):
    effect_class = nwaymorph_add_path.NwaymorphAddPath
    compare_file = "svg/rigged.svg"
    compare_filters = [CompareNumericFuzzy()]
    comparisons_cmpfile_dict = {
        ("--id=walk", "--duration=1", "--fps=4"): "add_path__walk.svg",
        ("--id=walk", "--path_id=go", "--duration=0.5", "--fps=10", "--loop=true"): "add_path__replace_go.svg",
    }


class PositionChecks(DataDirMixin, TestCase):
    effect_class = nwaymorph_position.NwaymorphPosition

    def test_layer_attribute_and_rig_agree_and_validate(self):
        effect = self.assertEffect("svg", "rigged.svg", args=["--u=0.5", "--v=1"])
        out = effect.test_output.getvalue()
        assert layers(out)["lean"].get(f"{{{NS}}}position") == "0.5,1"
        rig = embedded_rig(out)
        assert {p["id"]: p["position"] for p in rig["poses"]} == {"rest": [0.0, 0.0], "lean": [0.5, 1.0]}
        assert validate_svg(out).ok

    def test_pose_map_follows(self):
        effect = self.assertEffect("svg", "rigged.svg", args=["--u=2", "--v=-1"])
        space = layers(effect.test_output.getvalue())["Pose space"]
        dots = sorted((float(c.get("cx")), float(c.get("cy"))) for c in space.iter("{*}circle"))
        assert dots == [(0.0, 0.0), (2.0, -1.0)]
        assert space.find("{*}path").get("id") == "walk"  # the user's path survives the redraw


class AddPathChecks(DataDirMixin, TestCase):
    effect_class = nwaymorph_add_path.NwaymorphAddPath

    def test_keys_at_constant_speed_along_the_curve(self):
        effect = self.assertEffect("svg", "rigged.svg", args=["--id=walk", "--duration=2", "--fps=12"])
        out = effect.test_output.getvalue()
        assert validate_svg(out).ok
        walk = [p for p in embedded_rig(out)["paths"] if p["id"] == "walk"][0]
        times = [k["time"] for k in walk["keys"]]
        points = [k["point"] for k in walk["keys"]]
        assert times[0] == 0 and times[-1] == 2 and len(times) == 25
        assert all(b > a for a, b in zip(times, times[1:]))
        # independent truth: the Bézier M0,0 C.25,-.5 .75,-.5 1,0 starts at 0,0, ends at 1,0 and
        # by symmetry passes its arc-length midpoint at t=1/2, the apex (0.5, -0.375)
        assert points[0] == [0, 0] and points[-1] == [1, 0]
        assert points[len(points) // 2] == pytest.approx([0.5, -0.375], abs=1e-6)
        steps = [math.dist(a, b) for a, b in zip(points, points[1:])]
        assert max(steps) / min(steps) < 1.01  # equal arc length per frame, so chords nearly equal
        assert walk["fps"] == 12 and walk["interpolation"] == "linear"

    def test_a_last_partial_frame_still_ends_at_the_duration(self):
        effect = self.assertEffect("svg", "rigged.svg", args=["--id=walk", "--duration=1", "--fps=2.5"])
        walk = [p for p in embedded_rig(effect.test_output.getvalue())["paths"] if p["id"] == "walk"][0]
        assert [k["time"] for k in walk["keys"]] == [0, 0.4, 0.8, 1]
        assert walk["keys"][-1]["point"] == [1, 0]

    def test_the_paths_own_transform_and_the_layers_are_undone(self):
        # a path moved by one unit (its transform) and a layer scaled differently give the same
        # pose-space keys as drawing the moved path in pose-space units
        text = (DATA / "svg" / "rigged.svg").read_text(encoding="utf-8")
        text = text.replace('<path id="walk"', '<path id="walk" transform="translate(1,0.5)"')
        text = text.replace("matrix(25 0 0 25 190 25)", "matrix(40 0 0 40 10 -7)")
        moved = os.path.join(self.tempdir, "moved.svg")
        with open(moved, "w", encoding="utf-8") as fh:
            fh.write(text)
        effect = self.assertEffect(moved, args=["--id=walk", "--duration=1", "--fps=2"])
        walk = [p for p in embedded_rig(effect.test_output.getvalue())["paths"] if p["id"] == "walk"][0]
        assert [k["point"] for k in walk["keys"]] == [[1, 0.5], pytest.approx([1.5, 0.125], abs=1e-6), [2, 0.5]]


class PreviewGolden(DataDirMixin, ComparisonMixin, TestCase):
    # at a pose's own point the preview is exactly that pose, so the golden does not depend on
    # solver round-off
    effect_class = nwaymorph_preview.NwaymorphPreview
    compare_file = "svg/rigged.svg"
    compare_filters = [CompareNumericFuzzy()]
    comparisons_cmpfile_dict = {
        ("--u=0", "--v=0"): "preview__rest.svg",
        ("--u=1", "--v=0"): "preview__lean.svg",
    }


RIGGED = DATA / "svg" / "rigged.svg"


def test_a_selected_layer_itself_is_the_target():
    out, _, status = run_extension(nwaymorph_position.NwaymorphPosition, RIGGED, "--id=rest", "--u=3", "--v=3")
    assert status is None and layers(out)["rest"].get(f"{{{NS}}}position") == "3,3"


@pytest.mark.parametrize("args, says", [
    (("--id=rest-square", "--id=lean-square"), "spans several layers"),
    (("--id=walk",), "drawn by N-way Morph, not a pose"),
])
def test_position_refuses_an_ambiguous_or_wrong_layer(args, says):
    assert_aborts(nwaymorph_position.NwaymorphPosition, RIGGED, *args, "--u=3", "--v=3", says=says)


@pytest.mark.parametrize("args, edit, says", [
    (("--id=rest-square",), None, "must be drawn on the 'Pose space' layer"),
    (("--id=walk",), ('d="M 0,0 C 0.25,-0.5 0.75,-0.5 1,0"', 'd="M 0,0 L 1,0 L 1,1 Z"'), "is closed"),
    (("--id=walk",), ('d="M 0,0 C 0.25,-0.5 0.75,-0.5 1,0"', 'd="M 0,0 L 1,0 M 2,2 L 3,3"'), "has 2 pieces"),
    (("--id=walk", "--path_id=a/b"), None, "is not a valid id"),
    ((), None, "select exactly one open path"),
])
def test_add_path_refusals(tmp_path, args, edit, says):
    doc = RIGGED
    if edit:
        doc = tmp_path / "edited.svg"
        doc.write_text(RIGGED.read_text(encoding="utf-8").replace(*edit), encoding="utf-8")
    assert_aborts(nwaymorph_add_path.NwaymorphAddPath, doc, *args, says=says)
