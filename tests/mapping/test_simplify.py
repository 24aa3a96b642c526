"""Compatible enclosing simplification."""

import numpy as np

from nwaymorph_fmt.mapping.simplify import simplify_compatible

from .checks import distance_to_polygon, inside_or_on


def _run(originals, tol, locked=None):
    n = len(originals[0])
    pos = np.stack([np.asarray(o, float) for o in originals])
    par = np.tile(np.arange(n, dtype=float), (len(originals), 1))
    lk = np.zeros(n, bool) if locked is None else locked
    return simplify_compatible(originals, pos, par, lk, tol)


def test_dense_circle_is_enclosed_within_tolerance():
    t = np.linspace(0, 2 * np.pi, 800, endpoint=False)
    c = np.c_[100 * np.cos(t), 100 * np.sin(t)]
    res = _run([c], 0.5)
    poly = res.positions[0]
    assert len(poly) < 120
    assert inside_or_on(c, poly).all()
    assert distance_to_polygon(c, poly).max() <= 0.5 + 1e-9
    # an enclosing polygon of the circle has every vertex outside or on it
    assert np.all(np.hypot(*poly.T) >= 100 - 1e-9)


def test_collinear_points_go_corners_stay():
    corners = np.array([[0, 0], [100, 0], [100, 60], [0, 60.0]])
    pts = np.vstack([c + f * (corners[(k + 1) % 4] - c) for k, c in enumerate(corners)
                     for f in np.linspace(0, 1, 25, endpoint=False)])
    res = _run([pts], 0.01)
    assert len(res.kept) == 4
    assert sorted(map(tuple, res.positions[0].round(9))) == sorted(map(tuple, corners))


def test_joint_simplification_keeps_what_any_outline_needs():
    # outline B has a bump where A is flat: the vertices of the bump must survive in both
    n = 200
    x = np.linspace(0, 100, n // 2, endpoint=False)
    top_a = np.c_[x, np.zeros_like(x)]
    top_b = np.c_[x, -20 * np.exp(-((x - 50) / 8) ** 2)]
    bottom = np.c_[100 - x, np.full_like(x, 40.0)]
    a = np.vstack([top_a, bottom])
    b = np.vstack([top_b, bottom])
    res = _run([a, b], 0.5)
    for orig, poly in zip((a, b), res.positions):
        assert inside_or_on(orig, poly).all()
        assert distance_to_polygon(orig, poly).max() <= 0.5 + 1e-9
    alone = _run([a], 0.5)
    assert len(alone.kept) < len(res.kept)


def test_locked_vertices_survive_unmoved():
    t = np.linspace(0, 2 * np.pi, 300, endpoint=False)
    c = np.c_[50 * np.cos(t), 50 * np.sin(t)]
    locked = np.zeros(300, bool)
    locked[[7, 100, 222]] = True
    res = _run([c], 1.0, locked)
    for k in (7, 100, 222):
        j = int(np.flatnonzero(res.kept == k)[0])
        np.testing.assert_array_equal(res.positions[0, j], c[k])
