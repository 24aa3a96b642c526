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


def test_nearly_symmetric_parts_are_not_matched_upside_down():
    """A lens (a mouth, an eye) fits itself turned half way round almost as well; drawn in one
    frame, it must keep its orientation, or the in-betweens spin."""
    t = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    lens = np.c_[60 * np.cos(t), 10 * np.sin(t) + 2 * np.cos(t) ** 2]
    smile = lens + np.c_[np.zeros(40), -8 * np.cos(t) ** 2]
    for shift in (0, 7, 20, 33):
        pts = np.roll(smile, -shift, axis=0)
        want = arc_length_parameters(pts)[(40 - shift) % 40]
        got = best_start_offsets(lens, pts)[0]
        assert abs(np.angle(np.exp(2j * np.pi * (got - want)))) / (2 * np.pi) <= 1 / 64


def test_a_clearly_rotated_part_is_still_matched_rotated():
    t = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    r = 1 + 0.5 * np.cos(t) + 0.2 * np.sin(2 * t)  # no rotational symmetry
    ref = np.c_[r * np.cos(t), r * np.sin(t)]
    pts = ref @ np.array([[0.0, 1.0], [-1.0, 0.0]])  # turned by 90 degrees, same vertex order
    got = best_start_offsets(ref, pts)[0]
    assert abs(np.angle(np.exp(2j * np.pi * got))) / (2 * np.pi) <= 1 / 128


@pytest.mark.parametrize("gen,n", [("character", 6), ("bird", 7)])
def test_unmarked_matching_lands_near_the_true_features(gen, n):
    from . import shapes

    make = getattr(shapes, gen)
    ref, ref_marks = make(0)
    rp = arc_length_parameters(ref)
    errors = []
    for i in range(1, n):
        pts, marks = make(i)
        pp = arc_length_parameters(pts)
        m = match_outline(ref, pts)
        for a, b in zip(ref_marks, marks):
            errors.append(abs(np.angle(np.exp(2j * np.pi * (m.forward(rp[a]) - pp[b])))) / (2 * np.pi))
    assert np.mean(errors) < 0.08  # was 0.23 (character) and 0.11 (bird) before the orientation prior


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
