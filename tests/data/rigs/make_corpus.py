"""Regenerate the rig corpus: valid/*.json and broken/*.json with broken/EXPECTED.json.

``python tests/data/rigs/make_corpus.py``. Each broken file is the valid two-pose square with one
deliberate fault; EXPECTED.json maps the file name to the issue code and JSON pointer the
validator must report (and whether the file is unreadable, exit 2, rather than invalid, exit 1).
The files are committed; this script documents how they were made.
"""

import copy
import json
from pathlib import Path

import nwaymorph_fmt as nwm

HERE = Path(__file__).parent


def square_rig():
    tris = [[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]]
    a = [[0, 0], [100, 0], [100, 100], [0, 100], [50, 50]]
    b = [[0, 0], [150, 20], [140, 120], [-10, 90], [70, 55]]
    rig = nwm.rig_from_meshes(tris, {"rest": a, "lean": b}, {"rest": (0, 0), "lean": (1, 0)}, part_id="square")
    rig.parts[0].steiner = [4]
    rig.paths.append(nwm.Path("go", [nwm.PathKey(0, (0, 0)), nwm.PathKey(1, (1, 0), "ease_in_out")]))
    return rig


def mutate(doc, fn):
    d = copy.deepcopy(doc)
    fn(d)
    return json.dumps(d, indent=1)


def set_(path, value):
    def fn(d):
        node = d
        for k in path[:-1]:
            node = node[k]
        node[path[-1]] = value
    return fn


def main():
    rig = square_rig()
    text = nwm.dumps(rig)
    (HERE / "valid" / "square.json").write_text(text)
    doc = json.loads(text)
    S = ["parts", 0, "shapes"]
    cases = {
        # name: (text, code, pointer, unreadable)
        "not_json.json": ("this is not json\n", "JSON_SYNTAX", "", True),
        "truncated.json": (text[: len(text) // 2], "JSON_SYNTAX", "", True),
        "top_level_array.json": ("[1, 2, 3]\n", "TYPE_MISMATCH", "", False),
        "nan_literal.json": (text.replace('"position": [1.0,0.0]', '"position": [NaN,0.0]'),
                             "NON_FINITE_NUMBER", "/poses/1/position/0", False),
        "huge_number.json": (text.replace('"stroke_width": 1.0', '"stroke_width": 1e400', 1),
                             "NON_FINITE_NUMBER", "/parts/0/shapes/rest/style/stroke_width", False),
        "duplicate_key.json": (text.replace('"id": "rest",', '"id": "rest", "id": "rest2",', 1),
                               "DUPLICATE_KEY", "/poses/0/id", False),
        "deep_nesting.json": ('{"asset": {"format": "nwaymorph-rig", "version": "1.0"}, "extras": '
                              + "[" * 5000 + "]" * 5000 + "}", "DOCUMENT_TOO_DEEP", "", True),
        "major_version.json": (mutate(doc, set_(["asset", "version"], "2.0")), "UNKNOWN_MAJOR_VERSION", "/asset/version", False),
        "wrong_format.json": (mutate(doc, set_(["asset", "format"], "spine")), "VALUE_NOT_ALLOWED", "/asset/format", False),
        "missing_parts.json": (mutate(doc, lambda d: d.pop("parts")), "MISSING_PROPERTY", "", False),
        "wrong_type_position.json": (mutate(doc, set_(["poses", 0, "position"], "0,0")), "TYPE_MISMATCH", "/poses/0/position", False),
        "vertex_as_string.json": (mutate(doc, set_([*S, "lean", "vertices", 2, 1], "120")), "TYPE_MISMATCH",
                                  "/parts/0/shapes/lean/vertices/2/1", False),
        "vertex_as_bool.json": (mutate(doc, set_([*S, "lean", "vertices", 3, 0], True)), "TYPE_MISMATCH",
                                "/parts/0/shapes/lean/vertices/3/0", False),
        "bad_enum.json": (mutate(doc, set_(["pose_space", "method"], "rbf")), "VALUE_NOT_ALLOWED", "/pose_space/method", False),
        "color_out_of_range.json": (mutate(doc, set_([*S, "rest", "style", "fill"], [2, 0, 0, 1])), "VALUE_OUT_OF_RANGE",
                                    "/parts/0/shapes/rest/style/fill/0", False),
        "bad_id.json": (mutate(doc, set_(["paths", 0, "id"], "a/b")), "INVALID_ID", "/paths/0/id", False),
        "duplicate_pose_id.json": (mutate(doc, set_(["poses", 1, "id"], "rest")), "DUPLICATE_ID", "/poses/1/id", False),
        "missing_shape.json": (mutate(doc, lambda d: d["parts"][0]["shapes"].pop("lean")), "MISSING_SHAPE", "/parts/0/shapes", False),
        "shape_unknown_pose.json": (mutate(doc, lambda d: d["parts"][0]["shapes"].update(ghost=d["parts"][0]["shapes"]["rest"])),
                                    "UNRESOLVED_REFERENCE", "/parts/0/shapes/ghost", False),
        "vertex_count.json": (mutate(doc, lambda d: d["parts"][0]["shapes"]["lean"]["vertices"].pop()),
                              "VERTEX_COUNT_MISMATCH", "/parts/0/shapes/lean/vertices", False),
        "index_out_of_range.json": (mutate(doc, set_(["parts", 0, "triangles", 2, 1], 9)), "TRIANGLE_INDEX_OUT_OF_RANGE",
                                    "/parts/0/triangles/2", False),
        "degenerate_triangle.json": (mutate(doc, set_(["parts", 0, "triangles", 1], [1, 1, 4])), "TRIANGLE_DEGENERATE",
                                     "/parts/0/triangles/1", False),
        "duplicate_triangle.json": (mutate(doc, lambda d: d["parts"][0]["triangles"].append([1, 4, 0])),
                                    "TRIANGLE_DUPLICATE", "/parts/0/triangles/4", False),
        "non_manifold.json": (mutate(doc, lambda d: d["parts"][0]["triangles"].append([0, 1, 2])), "NON_MANIFOLD_EDGE",
                              "/parts/0/triangles/0", False),
        "boundary_reversed.json": (mutate(doc, set_(["parts", 0, "boundary", 0], [3, 2, 1, 0])), "BOUNDARY_MISMATCH",
                                   "/parts/0/boundary/0/0", False),
        "boundary_incomplete.json": (mutate(doc, set_(["parts", 0, "boundary", 0], [0, 1, 2])), "BOUNDARY_MISMATCH",
                                     "/parts/0/boundary/0/2", False),
        "inverted_triangle.json": (mutate(doc, set_([*S, "lean", "vertices", 4], [200, 55])), "TRIANGLE_INVERTED",
                                   "/parts/0/triangles/1", False),
        "coincident_poses.json": (mutate(doc, set_(["poses", 1, "position"], [0, 0])), "POSE_POSITIONS_COINCIDENT",
                                  "/poses/1/position", False),
        "keys_not_increasing.json": (mutate(doc, set_(["paths", 0, "keys", 1, "time"], 0)), "PATH_KEYS_NOT_INCREASING",
                                     "/paths/0/keys/1/time", False),
        "unknown_reference_pose.json": (mutate(doc, set_(["parts", 0, "correspondence", "reference_pose"], "nope")),
                                        "UNRESOLVED_REFERENCE", "/parts/0/correspondence/reference_pose", False),
        "marker_out_of_range.json": (mutate(doc, set_(["parts", 0, "correspondence", "markers"], {"rest": [0, 7], "lean": [0, 1]})),
                                     "MARKER_INDEX_OUT_OF_RANGE", "/parts/0/correspondence/markers/rest/1", False),
        "unsafe_uri_absolute.json": (mutate(doc, lambda d: _texture(d, "/etc/passwd")), "UNSAFE_ASSET_URI", "/images/0/uri", False),
        "unsafe_uri_escape.json": (mutate(doc, lambda d: _texture(d, "../secret.png")), "UNSAFE_ASSET_URI", "/images/0/uri", False),
        "unsafe_uri_http.json": (mutate(doc, lambda d: _texture(d, "https://example.com/a.png")), "UNSAFE_ASSET_URI",
                                 "/images/0/uri", False),
        "bad_data_uri.json": (mutate(doc, lambda d: _texture(d, "data:image/png;base64,@@@@")), "INVALID_DATA_URI",
                              "/images/0/uri", False),
        "texture_unknown_image.json": (mutate(doc, lambda d: (_texture(d, "tex.png"), d["images"][0].update(id="other"))),
                                       "UNRESOLVED_REFERENCE", "/parts/0/shapes/rest/texture/image", False),
    }
    expected = {}
    for name, (body, code, pointer, unreadable) in cases.items():
        (HERE / "broken" / name).write_text(body)
        expected[name] = {"code": code, "pointer": pointer, "unreadable": unreadable}
    (HERE / "broken" / "EXPECTED.json").write_text(json.dumps(expected, indent=2, sort_keys=True) + "\n")
    print(f"wrote {len(cases)} broken rigs")


def _texture(d, uri):
    d["images"] = [{"id": "tex", "uri": uri, "media_type": "image/png", "width": 100, "height": 100}]
    d["parts"][0]["shapes"]["rest"]["texture"] = {"image": "tex", "uv": d["parts"][0]["shapes"]["rest"]["vertices"]}


if __name__ == "__main__":
    main()
