"""The self-intersection test in bounded memory: batches and axis choice agree with brute force."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from nwaymorph_fmt.errors import LimitError
from nwaymorph_fmt.formats import _outline
from nwaymorph_fmt.formats._outline import clean_loop, first_crossing


def brute_force_crossing(loop):
    """Whether any two non-adjacent edges of the closed polygon share a point (exact orientations)."""
    p = np.asarray(loop, dtype=float)
    n = len(p)

    def orient(a, b, c):
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])

    def on(a, b, c):
        return min(a[0], b[0]) <= c[0] <= max(a[0], b[0]) and min(a[1], b[1]) <= c[1] <= max(a[1], b[1])

    for i in range(n):
        for j in range(i + 1, n):
            if j == i + 1 or (i == 0 and j == n - 1):
                continue
            a, b, c, d = p[i], p[(i + 1) % n], p[j], p[(j + 1) % n]
            d1, d2, d3, d4 = orient(c, d, a), orient(c, d, b), orient(a, b, c), orient(a, b, d)
            if (d1 * d2 < 0 and d3 * d4 < 0) or (d1 == 0 and on(c, d, a)) or (d2 == 0 and on(c, d, b)) \
                    or (d3 == 0 and on(a, b, c)) or (d4 == 0 and on(a, b, d)):
                return True
    return False


points = st.lists(st.tuples(st.integers(0, 12), st.integers(0, 12)), min_size=3, max_size=14)


@settings(max_examples=300, deadline=None)
@given(points)
def test_batched_sweep_agrees_with_brute_force(pts):
    loop = np.array(pts, dtype=float)
    expected = brute_force_crossing(loop)
    old = _outline._CHUNK_PAIRS
    try:
        _outline._CHUNK_PAIRS = 3  # many tiny batches
        assert (first_crossing([loop]) is not None) == expected
    finally:
        _outline._CHUNK_PAIRS = old
    assert (first_crossing([loop]) is not None) == expected


def test_parallel_long_edges_use_another_axis_and_stay_small():
    # 20 000 long horizontal edges all overlap on x; on y they do not
    n = 20_000
    zig = np.c_[(np.arange(n) % 2) * 1000.0, np.arange(n) * 0.01]
    a, b = zig, np.roll(zig, -1, axis=0)
    total, _, _ = _outline._candidates(a, b)
    assert total < 10 * n


def test_pair_budget_is_a_limit_error():
    t = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    star = np.c_[np.cos(t), np.sin(t)] * np.where(np.arange(400) % 2, 1.0, 0.01)[:, None]
    with pytest.raises(LimitError) as info:
        first_crossing([star], max_pairs=1000)
    assert info.value.code == "OUTLINE_TOO_COMPLEX"
    assert first_crossing([star]) is None


def test_clean_loop_drops_near_duplicates_in_order():
    p = np.array([[0, 0], [0, 0.0005], [0, 0.001], [1, 0], [1, 1], [0.0004, 0]], dtype=float)
    assert clean_loop(p, 0.0009).tolist() == [[0, 0], [0, 0.001], [1, 0], [1, 1]]
    big = np.c_[np.arange(10.0), np.zeros(10)]
    assert clean_loop(big, 0.5).shape == (10, 2)
