"""Baking a path into a clip with one batched solve."""

import numpy as np
import pytest

from nwaymorph_fmt.anim import bake, frame_durations
from nwaymorph_fmt.errors import ExportError
from nwaymorph_fmt.render.samples import TwoPoseBlend, grid_rig


class _CountingInterpolator(TwoPoseBlend):
    """TwoPoseBlend that records each batch it is asked for."""

    def __init__(self, rig):
        super().__init__(rig)
        self.calls = []

    def frames(self, points):
        self.calls.append(np.array(points))
        return super().frames(points)


def test_bake_samples_once_and_keeps_timing():
    rig = grid_rig(fps=10, duration=1.0)
    interp = _CountingInterpolator(rig)
    clip = bake(rig, "sweep", interpolator=interp)
    assert len(interp.calls) == 1 and len(clip.frames) == 11
    np.testing.assert_allclose(clip.times, np.arange(11) / 10)
    np.testing.assert_allclose(clip.points[[0, 5, 10]], [[0, 0], [0.5, 0], [1, 0]], atol=1e-12)
    assert clip.frames[0].point == (0.0, 0.0) and clip.duration == pytest.approx(1.1)
    assert bake(rig, "sweep", fps=4, interpolator=interp).fps == 4.0


def test_frame_durations_add_up():
    d = frame_durations(24, 24)
    assert d.sum() == 1000 and set(d) <= {41, 42}
    assert list(frame_durations(3, 30, 100)) == [3, 4, 3]


def test_unknown_path_is_an_export_error():
    rig = grid_rig()
    with pytest.raises(ExportError) as info:
        bake(rig, "nope", interpolator=_CountingInterpolator(rig))
    assert "sweep" in str(info.value)


def test_bake_with_the_real_solver_matches_single_frames():
    import nwaymorph_fmt as nwm

    rig = grid_rig(cells=4, size=16.0, fps=6, duration=0.5)
    clip = bake(rig, "sweep")
    interp = nwm.Interpolator(rig)
    assert len(clip.frames) == 4
    for point, frame in zip(clip.points, clip.frames):
        single = interp.frame(point)
        np.testing.assert_allclose(frame.parts["body"].vertices, single.parts["body"].vertices, atol=1e-9)
        np.testing.assert_allclose(frame.weights, single.weights, atol=1e-12)
    # the start pose is reproduced
    np.testing.assert_allclose(clip.frames[0].parts["body"].vertices, rig.parts[0].shapes["rest"].vertices, atol=1e-6)
