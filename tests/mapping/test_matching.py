"""Boundary matching: start search, marker anchors, invertibility, turning-angle refinement."""

import numpy as np
import pytest

from nwaymorph_fmt.errors import MappingError
from nwaymorph_fmt.mapping.matching import (
    arc_length_parameters, best_start_offsets, match_outline, sample_closed,
)

from .shapes import star


def _flower(n, shift=0, scale=1.0, angle=0.0):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    r = 1 + 0.3 * np.cos(3 * t) + 0.1 * np.sin(5 * t)
    p = np.c_[r * np.cos(t), r * np.sin(t)]
    c, s = np.cos(angle), np.sin(angle)
    p = scale * p @ np.array([[c, s], [-s, c]]) + [5.0, -2.0]
    return np.roll(p, -shift, axis=0)


def test_arc_length_parameters_of_a_square():
    sq = np.array([[0, 0], [2, 0], [2, 1], [0, 1.0]])
    np.testing.assert_allclose(arc_length_parameters(sq), [0, 2 / 6, 3 / 6, 5 / 6, 1])
    np.testing.assert_allclose(sample_closed(sq, [0.25, 5 / 6 + 1 / 12]), [[1.5, 0], [0, 0.5]])


@pytest.mark.parametrize("shift", [0, 17, 101, 250])
def test_best_start_recovers_a_cyclic_shift_under_similarity(shift):
    ref = _flower(300)
    pts = _flower(300, shift=shift, scale=2.5, angle=0.3)
    # ref vertex 0 is pts vertex (300 - shift) % 300
    want = arc_length_parameters(pts)[(300 - shift) % 300]
    got = best_start_offsets(ref, pts)[0]
    assert abs(np.angle(np.exp(2j * np.pi * (got - want)))) / (2 * np.pi) <= 1 / 256


def test_markers_are_exact_anchors_and_the_map_inverts():
    ref, mr = star(5, 100, 40, 0.0, n=200)
    pts, mp = star(5, 80, 50, 0.7, n=260)
    m = match_outline(ref, pts, mr, mp)
    sr, sp = arc_length_parameters(ref)[mr], arc_length_parameters(pts)[mp]
    np.testing.assert_allclose(m.forward(sr), sp, atol=1e-12)
    s = np.linspace(0, 1, 97, endpoint=False)
    back = m.inverse(m.forward(s))
    assert np.max(np.abs(np.angle(np.exp(2j * np.pi * (back - s))))) < 1e-9
    assert np.all(np.diff(m.ref_knots) > 0) and np.all(np.diff(m.pose_knots) > 0)


def test_refinement_aligns_features_better_than_arc_length():
    # the second outline has arms of unequal length: arc length alone maps the tips of one
    # onto the flanks of the other, the turning-angle dynamic program realigns them
    ref, tips_r = star(5, 100, 40, 0.0, n=400)
    ang = np.pi * np.arange(10) / 5
    r = np.array([100.0, 40, 200, 40, 100, 40, 60, 40, 100, 40])      # arms of unequal length
    corners = np.c_[r * np.cos(ang), r * np.sin(ang)]
    from .shapes import _resample_polyline
    pts, idx = _resample_polyline(corners, 400)
    tips_p = idx[::2]
    # the first tips are marked, the others are left to the matching
    plain = match_outline(ref, pts, tips_r[:1], tips_p[:1], refine=False)
    refined = match_outline(ref, pts, tips_r[:1], tips_p[:1])
    sr = arc_length_parameters(ref)[tips_r]
    sp = arc_length_parameters(pts)[tips_p]

    def miss(m):
        return np.abs(np.angle(np.exp(2j * np.pi * (m.forward(sr) - sp)))).mean()

    assert miss(refined) < 0.5 * miss(plain)


def test_marker_errors():
    ref, mr = star(5, 100, 40, n=200)
    with pytest.raises(MappingError, match="markers"):
        match_outline(ref, ref, mr, mr[:2])
    with pytest.raises(MappingError) as info:
        match_outline(ref, ref, [0, 40, 80], [0, 80, 40])
    assert info.value.code == "MARKER_ORDER"
    with pytest.raises(MappingError) as info:
        match_outline(ref, ref, [0, 0], [0, 40])
    assert info.value.code == "MARKER_REPEATED"
