"""Gesture cleaning and time-parametrised simplification, against closed forms and invariants."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from nwaymorph_fmt.errors import NwaymorphError
from nwaymorph_fmt.studio import clean_samples, simplify_samples


def polyline_gesture(corners, times, per_segment=20):
    """Constant speed on each segment between corners reached at the given times."""
    rows = []
    for k in range(len(corners) - 1):
        for f in np.linspace(0, 1, per_segment, endpoint=False):
            t = times[k] + f * (times[k + 1] - times[k])
            p = np.asarray(corners[k]) + f * (np.asarray(corners[k + 1]) - corners[k])
            rows.append([t, *p])
    rows.append([times[-1], *corners[-1]])
    return np.array(rows)


def test_piecewise_linear_gesture_simplifies_to_its_corners():
    corners = [(0, 0), (1, 0), (1, 1), (-0.5, 0.25)]
    times = [0.0, 0.5, 1.7, 2.0]
    s = polyline_gesture(corners, times)
    keep = simplify_samples(s, 1e-9)
    np.testing.assert_allclose(s[keep], np.column_stack([times, corners]), atol=1e-12)


def test_pause_is_kept_as_a_key_even_on_a_straight_line():
    # along one straight line, but waiting half a second in the middle: a spatial-only
    # simplification would drop the pause and change the timing
    s = np.array([[0, 0, 0], [0.5, 0.5, 0], [1.0, 0.5, 0], [1.5, 1.0, 0]], dtype=float)
    assert simplify_samples(s, 1e-6).tolist() == [0, 1, 2, 3]
    moving = np.array([[0, 0, 0], [0.5, 0.5, 0], [1.0, 1.0, 0]], dtype=float)
    assert simplify_samples(moving, 1e-6).tolist() == [0, 2]


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.floats(0.001, 0.2), st.floats(-2, 2), st.floats(-2, 2)), min_size=2, max_size=60),
       st.floats(0.0, 0.5))
def test_keys_reproduce_every_sample_within_tolerance(rows, tol):
    dt = np.array([r[0] for r in rows])
    s = np.column_stack([np.cumsum(dt), [r[1] for r in rows], [r[2] for r in rows]])
    keep = simplify_samples(s, tol)
    assert keep[0] == 0 and keep[-1] == len(s) - 1 and np.all(np.diff(keep) > 0)
    played = np.column_stack([np.interp(s[:, 0], s[keep, 0], s[keep, c]) for c in (1, 2)])
    assert np.hypot(*(played - s[:, 1:]).T).max() <= tol + 1e-9


def test_clean_samples_starts_at_zero_and_drops_repeated_times():
    s = clean_samples([[10.0, 0, 0], [10.0, 1, 1], [10.2, 2, 2], [10.1, 3, 3], [10.5, 4, 4]])
    assert s[:, 0].tolist() == pytest.approx([0.0, 0.2, 0.5])
    assert s[:, 1].tolist() == [0, 2, 4]


@pytest.mark.parametrize("bad", [[], [[0, 1]], [[0, 1, float("nan")]], "abc", [[0, "x", 1]]])
def test_bad_samples_are_located_errors(bad):
    with pytest.raises(NwaymorphError) as exc:
        clean_samples(bad)
    assert exc.value.code == "BAD_SAMPLES"


def test_bad_tolerance_and_unsorted_times():
    s = np.array([[0, 0, 0], [1, 1, 1], [2, 0, 0]], dtype=float)
    for tol in (-1, float("inf")):
        with pytest.raises(NwaymorphError, match="tolerance"):
            simplify_samples(s, tol)
    with pytest.raises(NwaymorphError, match="increase"):
        simplify_samples(s[::-1], 0.1)
