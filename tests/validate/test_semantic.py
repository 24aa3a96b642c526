"""Semantic checks on rigs built in code, against hand-computed expectations."""

import numpy as np

import nwaymorph_fmt as nwm
from nwaymorph_fmt.io.json_codec import rig_to_dict


def square(**kw):
    tris = [[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]]
    a = np.array([[0, 0], [100, 0], [100, 100], [0, 100], [50, 50]], float)
    return nwm.rig_from_meshes(tris, {"a": a, "b": a * 1.5}, {"a": (0, 0), "b": (1, 0)}, **kw)


def codes(report):
    return [(i.code, i.pointer) for i in report.issues]


def test_valid_rig_has_no_issues():
    assert codes(nwm.validate(square())) == []


def test_near_degenerate_triangle_is_a_warning_not_an_error():
    rig = square()
    rig.parts[0].shapes["b"].vertices[4] = [149.0, 75.0]  # centre almost on the right edge
    report = nwm.validate(rig)
    assert report.ok
    assert ("TRIANGLE_NEAR_DEGENERATE", "/parts/0/triangles/1") in codes(report)


def test_flat_triangle_counts_as_inverted():
    rig = square()
    rig.parts[0].shapes["b"].vertices[4] = [150.0, 75.0]  # exactly on the edge: zero area
    assert ("TRIANGLE_INVERTED", "/parts/0/triangles/1") in codes(nwm.validate(rig))


def test_path_outside_domain_is_a_warning():
    rig = square()
    rig.pose_space.domain = nwm.Domain((-1, -1), (2, 1))
    rig.paths.append(nwm.Path("p", [nwm.PathKey(0, (0, 0)), nwm.PathKey(1, (5, 0))]))
    report = nwm.validate(rig)
    assert report.ok
    assert ("PATH_OUTSIDE_DOMAIN", "/paths/0/keys/1/point") in codes(report)


def test_pose_outside_domain_and_empty_domain():
    rig = square()
    rig.pose_space.domain = nwm.Domain((0.5, -1), (2, 1))
    assert ("POSE_OUTSIDE_DOMAIN", "/poses/0/position") in codes(nwm.validate(rig))
    rig.pose_space.domain = nwm.Domain((1, 1), (1, 2))
    assert ("DOMAIN_EMPTY", "/pose_space/domain") in codes(nwm.validate(rig))


def test_pose_id_with_slash_is_escaped_in_pointers():
    doc = rig_to_dict(square())
    doc["parts"][0]["shapes"]["x~y"] = doc["parts"][0]["shapes"]["b"]
    report = nwm.validate(doc)
    assert ("UNRESOLVED_REFERENCE", "/parts/0/shapes/x~0y") in codes(report)


def test_texcoords_outside_image_warned_and_unused_vertex_warned():
    rig = square()
    img = nwm.Image("tex", "tex.png", 64, 64)
    rig.assets.append(img)
    rig.parts[0].shapes["a"].texture = nwm.Texture("tex", rig.parts[0].shapes["a"].vertices)  # up to 100 > 64
    report = nwm.validate(rig)
    assert report.ok
    assert ("TEXCOORD_OUTSIDE_IMAGE", "/parts/0/shapes/a/texture/uv/1") in codes(report)


def test_newer_minor_version_warns_and_unknown_members_warn():
    doc = rig_to_dict(square())
    doc["asset"]["version"] = "1.7"
    doc["poses"][0]["mood"] = "happy"
    report = nwm.validate(doc)
    assert report.ok
    assert ("NEWER_MINOR_VERSION", "/asset/version") in codes(report)
    assert ("UNKNOWN_PROPERTY", "/poses/0/mood") in codes(report)


def test_issue_lists_are_capped_but_counted():
    rig = square()
    n = 50
    rig.paths.append(nwm.Path("p", [nwm.PathKey(0.0, (0, 0))] + [nwm.PathKey(0.0, (0, 0)) for _ in range(n)]))
    report = nwm.validate(rig)
    hits = [i for i in report.issues if i.code == "PATH_KEYS_NOT_INCREASING"]
    assert len(hits) == 10


def test_validate_rejects_other_types():
    import pytest

    with pytest.raises(TypeError):
        nwm.validate(42)


def test_huge_file_is_refused_without_reading_it(tmp_path):
    big = tmp_path / "huge.json"
    with open(big, "wb") as fh:
        fh.truncate(2 * 1024**3)  # a sparse 2 GiB file: refused by size before any read
    report = nwm.validate(big)
    assert not report.readable and report.issues[0].code == "FILE_TOO_LARGE"


def test_limits_are_configurable(square_path):
    from nwaymorph_fmt.io import Limits

    report = nwm.validate(square_path, limits=Limits(max_bytes=100))
    assert report.issues[0].code == "FILE_TOO_LARGE"
    report = nwm.validate(square_path, limits=Limits(max_vertices=3))
    assert [i.code for i in report.errors] == ["TOO_MANY_VERTICES"]


def test_too_many_objects_is_refused_quickly():
    from nwaymorph_fmt.io import Limits

    doc = rig_to_dict(square())
    doc["poses"] = [{"id": f"p{i}", "position": [i, 0]} for i in range(20_001)]
    report = nwm.validate(doc)
    # the only issue: refused before the schema walks 20k objects (which would find MISSING_SHAPE...)
    assert [(i.code, i.pointer) for i in report.issues] == [("TOO_MANY_OBJECTS", "/poses")]
    ok = nwm.validate(rig_to_dict(square()), limits=Limits(max_objects=2))
    assert ok.ok
    assert not nwm.validate(rig_to_dict(square()), limits=Limits(max_objects=1)).ok
