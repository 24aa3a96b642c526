"""Easing curves against closed forms and an independent root finder."""

import numpy as np
import pytest
from scipy.optimize import brentq

from nwaymorph_fmt.anim import NAMED_BEZIERS, cubic_bezier_easing, ease
from nwaymorph_fmt.errors import ExportError


def _de_casteljau(t, p0, p1, p2, p3):
    a, b, c = p0 + t * (p1 - p0), p1 + t * (p2 - p1), p2 + t * (p3 - p2)
    d, e = a + t * (b - a), b + t * (c - b)
    return d + t * (e - d)


@pytest.mark.parametrize("curve", [(0.42, 0.0, 1.0, 1.0), (0.0, 0.0, 0.58, 1.0), (0.25, 0.1, 0.25, 1.0),
                                   (0.68, -0.55, 0.265, 1.55), (1.0, 0.0, 0.0, 1.0), (0.0, 1.0, 1.0, 0.0)])
def test_bezier_easing_matches_parametric_curve(curve):
    x1, y1, x2, y2 = curve
    t = np.linspace(0.0, 1.0, 101)
    xs = _de_casteljau(t, 0.0, x1, x2, 1.0)
    ys = _de_casteljau(t, 0.0, y1, y2, 1.0)
    np.testing.assert_allclose(cubic_bezier_easing(xs, *curve), ys, atol=1e-9)


def test_named_easings_against_brentq():
    s = np.linspace(0.0, 1.0, 37)
    for name, (x1, y1, x2, y2) in NAMED_BEZIERS.items():
        expected = []
        for si in s:
            t = brentq(lambda t: _de_casteljau(t, 0.0, x1, x2, 1.0) - si, 0.0, 1.0, xtol=1e-15)
            expected.append(_de_casteljau(t, 0.0, y1, y2, 1.0))
        np.testing.assert_allclose(ease(s, name), expected, atol=1e-10)


def test_linear_identity_and_hold_step():
    s = np.linspace(0, 1, 11)
    np.testing.assert_array_equal(ease(s, "linear"), s)
    np.testing.assert_allclose(cubic_bezier_easing(s, 1 / 3, 1 / 3, 2 / 3, 2 / 3), s, atol=1e-12)
    np.testing.assert_array_equal(ease(s, "hold"), np.r_[np.zeros(10), 1.0])


def test_ease_in_out_is_point_symmetric_and_monotone():
    s = np.linspace(0, 1, 201)
    e = ease(s, "ease_in_out")
    np.testing.assert_allclose(e + e[::-1], 1.0, atol=1e-10)
    assert np.all(np.diff(e) >= 0)
    assert e[0] == 0.0 and abs(e[-1] - 1.0) < 1e-12


@pytest.mark.parametrize("bad", ["bounce", (1.5, 0, 0, 1), (0, 0, 1), ("a", 0, 0, 1), (0, float("nan"), 1, 1)])
def test_invalid_easing_is_an_export_error(bad):
    with pytest.raises(ExportError):
        ease([0.5], bad)
