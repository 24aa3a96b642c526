"""Pose-space weights: partition of unity, one-hot at the poses, degenerate layouts, errors."""

import numpy as np
import pytest

from nwaymorph_fmt.errors import DegenerateGeometryError, SolverError
from nwaymorph_fmt.solve.weights import (
    BarycentricWeights, BiharmonicWeights, ThinPlateSplineWeights, TriangleLocator, make_weight_function,
    sanitize_points,
)

POSES = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.2], [0.4, 0.6], [2.0, 0.3]])
DOMAIN = ((-1.0, -1.0), (3.0, 2.5))
RNG = np.random.default_rng(7)
QUERIES = RNG.uniform(-3, 5, size=(2000, 2))  # inside and far outside the domain

LAYOUTS = {
    "one": POSES[:1],
    "two": POSES[:2],
    "collinear": np.array([[0.0, 0.0], [1.0, 1.0], [2.5, 2.5], [-1.0, -1.0]]) * 0.5,
    "general": POSES,
}


def _make(method, p):
    return make_weight_function(method, p, domain=DOMAIN, tessellation=600, epsilon=1e-3)


@pytest.mark.parametrize("method", ["biharmonic", "thin_plate_spline", "barycentric"])
@pytest.mark.parametrize("layout", list(LAYOUTS))
def test_partition_of_unity_and_one_hot(method, layout):
    p = LAYOUTS[layout]
    f = _make(method, p)
    w = f(QUERIES)
    assert w.shape == (len(QUERIES), len(p))
    assert np.all(np.isfinite(w))
    assert np.max(np.abs(w.sum(axis=1) - 1.0)) < 1e-9
    assert np.max(np.abs(f(p) - np.eye(len(p)))) < 1e-9


def test_biharmonic_pose_points_are_mesh_vertices_and_mesh_is_even():
    f = BiharmonicWeights(POSES, DOMAIN, 1000)
    assert np.array_equal(f.mesh_points[: len(POSES)], POSES)
    assert 700 < len(f.mesh_points) < 1400  # about the requested vertex count
    e = f.mesh_points[f.mesh_triangles]
    lengths = np.linalg.norm(e - np.roll(e, 1, axis=1), axis=-1)
    assert lengths.max() / np.median(lengths) < 4  # evenly sized triangles


def test_biharmonic_tends_to_barycentric_for_three_poses_and_tiny_epsilon():
    # barycentric coordinates are linear: zero gradient jumps, so as ε -> 0 the minimiser
    # inside the poses' triangle is exactly the barycentric coordinates (independent truth)
    p = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    f = BiharmonicWeights(p, DOMAIN, 1500, epsilon=1e-8)
    bary = RNG.dirichlet([1, 1, 1], size=300)
    assert np.max(np.abs(f(bary @ p) - bary)) < 1e-4


def test_biharmonic_lookup_is_barycentric_on_its_mesh():
    f = BiharmonicWeights(POSES, DOMAIN, 400)
    pts, tri = f.mesh_points, f.mesh_triangles
    k = RNG.integers(0, len(tri), 200)
    b = RNG.dirichlet([1, 1, 1], size=200)
    q = np.einsum("mk,mkd->md", b, pts[tri[k]])
    expected = np.einsum("mk,mkn->mn", b, f.vertex_weights[tri[k]])
    assert np.max(np.abs(f(q) - expected)) < 1e-12
    assert np.max(np.abs(f(pts) - f.vertex_weights)) < 1e-12


def test_biharmonic_clamps_outside_the_domain():
    f = BiharmonicWeights(POSES, DOMAIN, 400)
    far = np.array([[-50.0, 0.3], [10.0, 40.0], [1.0, -7.0]])
    assert np.allclose(f(far), f(np.clip(far, DOMAIN[0], DOMAIN[1])), atol=1e-14)


def test_biharmonic_levels_off_where_tps_grows_linearly():
    p = np.array([[0.0, 0.0], [1.0, 0.0]])
    f = BiharmonicWeights(p, ((-10, -10), (11, 10)), 2000)
    x = np.arange(2.0, 11.0)
    w = f(np.stack([x, np.zeros_like(x)], axis=1))[:, 1]
    steps = np.diff(w)
    assert np.all(np.diff(steps) < 0)  # growth slows down away from the data
    tps = ThinPlateSplineWeights(p)(np.array([[10.0, 0.0]]))[0, 1]
    assert tps == pytest.approx(10.0)  # a 1D TPS with two points extrapolates linearly
    assert w[-1] < 0.7 * tps


def test_tps_and_biharmonic_look_alike_near_the_data():
    inside = RNG.uniform(0, 1, size=(400, 2))
    a = BiharmonicWeights(POSES, DOMAIN, 2000)(inside)
    b = ThinPlateSplineWeights(POSES)(inside)
    assert np.corrcoef(a.ravel(), b.ravel())[0, 1] > 0.9


def test_barycentric_outside_hull_uses_nearest_hull_point():
    p = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    f = BarycentricWeights(p)
    assert np.allclose(f(np.array([[0.5, -3.0]])), [[0.5, 0.5, 0.0]], atol=1e-6)
    assert np.allclose(f(np.array([[-2.0, -2.0]])), [[1.0, 0.0, 0.0]], atol=1e-6)
    w = f(QUERIES)
    assert w.min() >= 0.0


def test_barycentric_collinear_is_piecewise_linear_and_clamped():
    p = np.array([[2.0, 0.0], [0.0, 0.0], [1.0, 0.0]])
    f = BarycentricWeights(p)
    assert np.allclose(f(np.array([[0.25, 5.0]])), [[0.0, 0.75, 0.25]])
    assert np.allclose(f(np.array([[9.0, 0.0]])), [[1.0, 0.0, 0.0]])


def test_coincident_poses_are_a_located_error():
    p = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.0]])
    for method in ("biharmonic", "thin_plate_spline", "barycentric"):
        with pytest.raises(DegenerateGeometryError) as info:
            _make(method, p)
        assert info.value.pointer == "/poses/2/position"
        assert info.value.elements == [1, 2]


def test_bad_inputs_raise_located_errors():
    with pytest.raises(DegenerateGeometryError):
        sanitize_points([np.nan, 0.0])
    with pytest.raises(SolverError):
        sanitize_points(np.zeros((3, 3)))
    with pytest.raises(SolverError) as info:
        BiharmonicWeights(POSES, ((0, 0), (1, 1)))  # poses outside
    assert info.value.pointer == "/pose_space/domain"
    with pytest.raises(SolverError) as info:
        make_weight_function("gaussian", POSES)
    assert info.value.pointer == "/pose_space/method"
    with pytest.raises(SolverError):
        BiharmonicWeights(POSES, DOMAIN, epsilon=0.0)
    with pytest.raises(DegenerateGeometryError):
        BarycentricWeights([[0.0, np.inf]])


def test_locator_on_a_single_triangle_and_square():
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    loc = TriangleLocator(pts, np.array([[0, 1, 2], [0, 2, 3]]))
    tri, bary = loc.locate(np.array([[0.9, 0.1], [0.1, 0.9], [2.0, 2.0]]))
    assert tri.tolist() == [0, 1, 0] or tri.tolist() == [0, 1, 1]
    assert np.allclose(bary.sum(1), 1)
    assert np.allclose(np.einsum("mk,mkd->md", bary, pts[loc.triangles[tri]]), [[0.9, 0.1], [0.1, 0.9], [1, 1]])


def test_single_point_fast_path_matches_the_vectorised_lookup():
    f = BiharmonicWeights(POSES, DOMAIN, 500)
    q = QUERIES[:300]
    batch = f(q)
    singles = np.concatenate([f(q[k:k + 1]) for k in range(len(q))])
    assert np.max(np.abs(batch - singles)) < 1e-12
