"""Independent checks of a built rig against the outlines it was built from.

Plain numpy re-implementations (cross products, ray casting, point-segment distances), so the
tests do not trust the library's own geometry kernels.
"""

from __future__ import annotations

import numpy as np

__all__ = ["signed_areas", "inside_or_on", "distance_to_polygon", "check_part"]


def signed_areas(vertices, triangles):
    """(b - a) x (c - a) for every triangle."""
    a, b, c = (vertices[triangles[:, k]] for k in range(3))
    return (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])


def distance_to_polygon(points, polygon):
    """Distance of each point to the polygon's boundary."""
    best = np.full(len(points), np.inf)
    for k in range(len(polygon)):
        a, b = polygon[k], polygon[(k + 1) % len(polygon)]
        d = b - a
        t = np.clip(((points - a) @ d) / max(d @ d, 1e-300), 0, 1)
        best = np.minimum(best, np.hypot(*(points - a - t[:, None] * d).T))
    return best


def _ray_inside(points, polygon):
    x, y = points[:, 0:1], points[:, 1:2]
    p, q = polygon, np.roll(polygon, -1, axis=0)
    straddle = (p[None, :, 1] > y) != (q[None, :, 1] > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        xc = p[None, :, 0] + (y - p[None, :, 1]) * (q[None, :, 0] - p[None, :, 0]) / (q[None, :, 1] - p[None, :, 1])
    return (np.count_nonzero(straddle & (x < xc), axis=1) % 2) == 1


def inside_or_on(points, polygon, eps=1e-7):
    """Points strictly inside, or within ``eps`` of the boundary."""
    return _ray_inside(points, polygon) | (distance_to_polygon(points, polygon) <= eps)


def check_part(part, originals, tolerance, markers=None):
    """Assert the invariants of a built part against its input outlines.

    Parameters
    ----------
    part : Part
    originals : dict of str to (n, 2) ndarray
        The input outline of this part per pose.
    tolerance : float
    markers : dict of str to list of int, optional
        Input marker indices per pose.
    """
    tri = part.triangles
    counts = {len(s.vertices) for s in part.shapes.values()}
    assert len(counts) == 1, "poses disagree on the vertex count"
    v_count = counts.pop()
    assert tri.min() >= 0 and tri.max() < v_count
    # one topology: a triangulated disk (V - E + T = 1), each edge in one or two triangles
    edges = np.sort(np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]]), axis=1)
    uniq, mult = np.unique(edges, axis=0, return_counts=True)
    assert mult.max() <= 2
    assert v_count - len(uniq) + len(tri) == 1
    assert len(np.unique(tri)) == v_count, "a vertex is in no triangle"
    assert len(part.boundary) == 1
    loop = part.boundary[0]
    # the loop follows the triangles' edge direction
    directed = {tuple(e) for e in np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]]).tolist()}
    for a, b in zip(loop.tolist(), np.roll(loop, -1).tolist()):
        assert (a, b) in directed
    assert not np.isin(part.steiner, loop).any()
    assert len(part.steiner) + len(loop) == v_count
    for pid, shape in part.shapes.items():
        v = shape.vertices
        assert np.all(np.isfinite(v))
        area = signed_areas(v, tri)
        assert (area > 0).all(), f"pose {pid}: {(area <= 0).sum()} inverted or flat triangles"
        outline = v[loop]
        pts = np.asarray(originals[pid], dtype=np.float64)
        assert inside_or_on(pts, outline).all(), f"pose {pid}: an input point is outside"
        assert distance_to_polygon(pts, outline).max() <= tolerance + 1e-9, f"pose {pid}: too far"
    if markers:
        final = part.correspondence.markers
        ids = list(part.shapes)
        assert all(final[p] == final[ids[0]] for p in ids)
        for pid in ids:
            got = part.shapes[pid].vertices[final[pid]]
            want = np.asarray(originals[pid], dtype=np.float64)[markers[pid]]
            np.testing.assert_allclose(got, want, atol=1e-9)
            assert np.isin(final[pid], loop).all()
