"""N-way compatible triangulation, with property tests on random star-shaped polygons."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from nwaymorph_fmt.errors import MappingError
from nwaymorph_fmt.mapping.smooth import flip_edges, improve_mesh, smooth_vertices, boundary_mask
from nwaymorph_fmt.mapping.triangulate import triangulate_compatible

from .checks import signed_areas


def _check(tri, m):
    n, v, _ = tri.vertices.shape
    assert v == m + tri.steiner
    # a triangulated polygon with M outline and S interior vertices has M + 2S - 2 triangles
    assert len(tri.triangles) == m + 2 * tri.steiner - 2
    for p in range(n):
        assert (signed_areas(tri.vertices[p], tri.triangles) > 0).all()
    np.testing.assert_array_equal(np.sort(np.unique(tri.triangles)), np.arange(v))


@st.composite
def star_shaped_polygons(draw):
    m = draw(st.integers(5, 24))
    n = draw(st.integers(2, 4))
    seed = draw(st.integers(0, 10_000))
    rng = np.random.default_rng(seed)
    polys = []
    for _ in range(n):
        gaps = rng.uniform(0.2, 1.0, m)
        ang = 2 * np.pi * np.cumsum(gaps) / gaps.sum()       # increasing, less than pi apart
        r = rng.uniform(0.3, 1.0, m)
        polys.append(np.c_[r * np.cos(ang), r * np.sin(ang)] * 100)
    return np.stack(polys)


@settings(max_examples=40, deadline=None)
@given(star_shaped_polygons())
def test_random_star_shaped_polygons_triangulate_compatibly(polys):
    tri = triangulate_compatible(polys)
    _check(tri, polys.shape[1])
    v, t, _ = improve_mesh(tri.vertices, tri.triangles, max_area=800.0)
    for p in range(len(v)):
        assert (signed_areas(v[p], t) > 0).all()
    np.testing.assert_array_equal(v[:, :polys.shape[1]], polys)     # outline never moves


def test_needs_a_steiner_point_when_no_diagonal_is_common():
    # a hexagon whose only valid diagonals differ between the two poses
    a = np.array([[0, 0], [4, 0], [4, 1], [2, 0.5], [4, 3], [0, 3.0]])
    b = np.array([[0, 0], [4, 0], [4, 3], [2, 2.5], [0, 3], [0, 1.0]])[[0, 1, 2, 3, 4, 5]]
    tri = triangulate_compatible(np.stack([a, b]))
    _check(tri, 6)


def test_rejects_bad_shapes():
    with pytest.raises(MappingError):
        triangulate_compatible(np.zeros((2, 2, 2)))
    sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]])
    with pytest.raises(MappingError, match="positively oriented"):
        triangulate_compatible(np.stack([sq, sq[::-1]]))


def test_flips_and_smoothing_never_invert_and_keep_the_boundary():
    t = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    a = np.c_[np.cos(t), np.sin(t)] * 100
    b = np.c_[np.cos(t) * 150, np.sin(t) * 60 + 10 * np.cos(3 * t)]
    tri = triangulate_compatible(np.stack([a, b]))
    v, tr, stats = improve_mesh(tri.vertices, tri.triangles, max_area=300.0)
    assert stats["refined"] > 0 and stats["flips"] > 0
    for p in range(2):
        assert (signed_areas(v[p], tr) > 0).all()
    interior = ~boundary_mask(tr, v.shape[1])
    v2 = smooth_vertices(v, tr, interior, 5)
    np.testing.assert_array_equal(v2[:, ~interior], v[:, ~interior])
    t2, _ = flip_edges(v2, tr)
    for p in range(2):
        assert (signed_areas(v2[p], t2) > 0).all()


def test_kernel_point_is_the_chebyshev_centre():
    from nwaymorph_fmt.mapping.triangulate import _kernel_point
    sq = np.array([[0, 0], [4, 0], [4, 2], [0, 2.0]])
    np.testing.assert_allclose(_kernel_point(sq)[1], 1.0, atol=1e-9)
    # a comb with two deep notches has an empty kernel
    comb = np.array([[0, 0], [5, 0], [5, 4], [4, 4], [4, 1], [1, 1], [1, 4], [0, 4.0]])
    assert _kernel_point(comb) is None
