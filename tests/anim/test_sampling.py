"""Path sampling: timing, interpolation and gestures against closed forms."""

import numpy as np
import pytest

from nwaymorph_fmt.anim import (
    catmull_rom_tangents, frame_times, sample_gesture, sample_keys, sample_path, segment_controls,
)
from nwaymorph_fmt.errors import ExportError
from nwaymorph_fmt.model import Path, PathKey


def _catmull_rom_matrix(p0, p1, p2, p3, t):
    """The textbook uniform Catmull-Rom segment between p1 and p2."""
    t = t[:, None]
    return 0.5 * ((2 * p1) + (-p0 + p2) * t + (2 * p0 - 5 * p1 + 4 * p2 - p3) * t**2
                  + (-p0 + 3 * p1 - 3 * p2 + p3) * t**3)


def test_frame_counts():
    assert len(frame_times(2.0, 24)) == 49
    assert len(frame_times(2.0, 24, loop=True)) == 48
    assert len(frame_times(0.0, 24)) == 1
    np.testing.assert_allclose(frame_times(1.0, 4), [0, 0.25, 0.5, 0.75, 1.0])
    with pytest.raises(ExportError):
        frame_times(1.0, 0)


def test_linear_keys_hit_points_and_midpoints():
    pts = sample_keys([0, 1, 3], [[0, 0], [1, 0], [1, 4]], [0, 0.5, 1, 2, 3, 5, -1])
    np.testing.assert_allclose(pts, [[0, 0], [0.5, 0], [1, 0], [1, 2], [1, 4], [1, 4], [0, 0]])


def test_catmull_rom_interior_segment_matches_textbook_form():
    p = np.array([[0, 0], [1, 2], [3, 3], [4, 0], [6, 1]], float)
    s = np.linspace(0, 1, 9)
    got = sample_keys(np.arange(5), p, 1 + s, interpolation="catmull_rom")
    np.testing.assert_allclose(got, _catmull_rom_matrix(p[0], p[1], p[2], p[3], s), atol=1e-12)


def test_catmull_rom_evenly_spaced_collinear_keys_move_uniformly():
    p = np.array([[0, 0], [1, 1], [2, 2], [3, 3]], float)
    t = np.linspace(0, 3, 31)
    np.testing.assert_allclose(sample_keys(np.arange(4), p, t, interpolation="catmull_rom"),
                               np.stack([t, t], 1), atol=1e-12)


def test_cubic_bezier_defaults_equal_catmull_rom_and_handles_are_used():
    p = np.array([[0, 0], [2, 1], [3, -1]], float)
    t = np.linspace(0, 2, 21)
    np.testing.assert_allclose(sample_keys([0, 1, 2], p, t, interpolation="cubic_bezier"),
                               sample_keys([0, 1, 2], p, t, interpolation="catmull_rom"))
    out = [(0, 3), None, None]
    inn = [None, (2, 4), None]
    mid = sample_keys([0, 1, 2], p, [0.5], interpolation="cubic_bezier", in_handles=inn, out_handles=out)
    np.testing.assert_allclose(mid[0], (p[0] + 3 * np.array([0, 3]) + 3 * np.array([2, 4]) + p[1]) / 8)


def test_closed_loop_tangents_wrap():
    p = np.array([[0, 0], [1, 0], [1, 1], [0, 0]], float)
    m = catmull_rom_tangents(p, closed=True)
    np.testing.assert_allclose(m[0], 0.5 * (p[1] - p[2]))
    np.testing.assert_allclose(m[0], m[-1])
    assert segment_controls(p, "catmull_rom", closed=True).shape == (3, 4, 2)


def test_per_key_easing_times_the_segment():
    keys = [PathKey(0, (0, 0), easing="ease_in_out"), PathKey(1, (2, 0), easing="hold"), PathKey(2, (2, 6))]
    path = Path("p", keys=keys, fps=4)
    times, pts = sample_path(path)
    np.testing.assert_allclose(times, np.arange(9) / 4)
    assert pts[2, 0] == pytest.approx(1.0)  # ease_in_out is symmetric: half time, half way
    assert pts[1, 0] < 0.5  # and slow at the start
    np.testing.assert_allclose(pts[4:8], [[2, 0]] * 4)  # hold until the next key
    np.testing.assert_allclose(pts[8], [2, 6])
    css = Path("c", keys=[PathKey(0, (0, 0), easing=(0.42, 0, 0.58, 1)), PathKey(1, (2, 0))], fps=4)
    np.testing.assert_allclose(sample_path(css)[1][:5], pts[:5])


def test_path_starting_later_is_timed_from_its_first_key():
    path = Path("p", keys=[PathKey(2, (0, 0)), PathKey(3, (1, 0))], fps=2)
    times, pts = sample_path(path)
    np.testing.assert_allclose(times, [0, 0.5, 1])
    np.testing.assert_allclose(pts[:, 0], [0, 0.5, 1])


def test_gesture_plays_with_its_own_timing():
    samples = np.array([[10.0, 0, 0], [10.5, 1, 0], [12.0, 1, 3]])
    np.testing.assert_allclose(sample_gesture(samples, [0, 0.25, 0.5, 1.25, 2, 9]),
                               [[0, 0], [0.5, 0], [1, 0], [1, 1.5], [1, 3], [1, 3]])
    path = Path("g", keys=[PathKey(0, (5, 5)), PathKey(1, (6, 6))], fps=2, samples=samples)
    times, pts = sample_path(path)
    np.testing.assert_allclose(times, [0, 0.5, 1, 1.5, 2])
    np.testing.assert_allclose(pts, [[0, 0], [1, 0], [1, 1], [1, 2], [1, 3]])
    with pytest.raises(ExportError):
        sample_gesture([[1, 0, 0], [0, 1, 1]], [0])


def test_bad_keys_are_located_errors():
    path = Path("p", keys=[PathKey(0, (0, 0)), PathKey(0, (1, 0))])
    with pytest.raises(ExportError) as info:
        sample_path(path, pointer="/paths/3")
    assert info.value.pointer == "/paths/3"
    with pytest.raises(ExportError):
        sample_path(Path("empty"))
    with pytest.raises(ExportError):
        sample_path(Path("p", keys=[PathKey(0, (0, 0)), PathKey(1, (1, 0))], interpolation="spline"))


from hypothesis import given, settings, strategies as st  # noqa: E402

_coord = st.floats(-100, 100, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(_coord, _coord), min_size=2, max_size=7),
       st.lists(st.floats(0.05, 3.0), min_size=7, max_size=7),
       st.sampled_from(["linear", "catmull_rom", "cubic_bezier"]))
def test_keys_are_hit_and_catmull_rom_is_c1(points, gaps, interpolation):
    p = np.array(points)
    times = np.concatenate([[0.0], np.cumsum(gaps[: len(p) - 1])])
    got = sample_keys(times, p, times, interpolation=interpolation, easings=["ease_in_out"] * len(p))
    np.testing.assert_allclose(got, p, atol=1e-9)
    if interpolation == "linear":
        return
    ctrl = segment_controls(p, interpolation)
    # the control points around each interior key are mirror images (a C1 join in the segment parameter)
    np.testing.assert_allclose(p[1:-1] - ctrl[:-1, 2], ctrl[1:, 1] - p[1:-1], atol=1e-9)
