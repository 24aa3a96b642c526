"""Sampling a path through the pose space into timed points.

A :class:`~nwaymorph_fmt.model.path.Path` is either a list of keys (time, point, easing,
optional Bézier handles) or a recorded gesture (raw ``(t, u, v)`` samples). Sampling it at a
frame rate gives the frame times and the pose-space point of each frame; the solver turns
those points into frames.

Between two keys the point follows a cubic Bézier segment ``P0 = p_i``, ``P1``, ``P2``,
``P3 = p_(i+1)``, evaluated at the eased segment progress ``e = ease_i(s)``, where
``s = (t - t_i) / (t_(i+1) - t_i)``:

- ``linear``: the straight segment (``P1``, ``P2`` at thirds);
- ``catmull_rom``: ``P1 = p_i + m_i / 3``, ``P2 = p_(i+1) - m_(i+1) / 3`` with the uniform
  Catmull-Rom tangents ``m_i = (p_(i+1) - p_(i-1)) / 2`` (one-sided ``p_1 - p_0`` at open ends,
  wrapped around when a looping path ends where it starts), which is the Catmull-Rom spline
  written as Bézier segments;
- ``cubic_bezier``: ``P1`` = key i's ``out_handle`` and ``P2`` = key (i+1)'s ``in_handle``, each
  defaulting to the Catmull-Rom control point above.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ExportError
from ..model.path import INTERPOLATIONS
from .easing import check_easing, ease

__all__ = [
    "catmull_rom_tangents",
    "segment_controls",
    "evaluate_segments",
    "frame_times",
    "sample_keys",
    "sample_gesture",
    "sample_path",
]


def catmull_rom_tangents(points, *, closed=False):
    """Uniform Catmull-Rom tangents of a key sequence, per unit of segment parameter.

    Parameters
    ----------
    points : (K, 2) float array_like
        Key points, K >= 1.
    closed : bool
        The sequence is a loop whose last point repeats the first (K >= 3): the end
        tangents wrap around (``(p_1 - p_(K-2)) / 2`` at both ends).

    Returns
    -------
    (K, 2) float ndarray
        ``m_i = (p_(i+1) - p_(i-1)) / 2`` inside; ``p_1 - p_0`` and ``p_(K-1) - p_(K-2)`` at
        open ends (which keeps evenly spaced collinear keys on a uniform straight line);
        zeros for a single key.
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    m = np.zeros_like(p)
    if len(p) < 2:
        return m
    m[1:-1] = 0.5 * (p[2:] - p[:-2])
    if closed and len(p) >= 3:
        m[0] = m[-1] = 0.5 * (p[1] - p[-2])
    else:
        m[0] = p[1] - p[0]
        m[-1] = p[-1] - p[-2]
    return m


def segment_controls(points, interpolation="linear", *, in_handles=None, out_handles=None, closed=False):
    """Bézier control points of every segment between consecutive keys.

    Parameters
    ----------
    points : (K, 2) float array_like
        Key points, K >= 2.
    interpolation : {"linear", "catmull_rom", "cubic_bezier"}
    in_handles, out_handles : sequence of K (u, v) or None, optional
        Absolute handles per key for ``cubic_bezier``; ``None`` entries use the Catmull-Rom
        control point. Ignored by the other interpolations.
    closed : bool
        Wrap the Catmull-Rom tangents (see :func:`catmull_rom_tangents`).

    Returns
    -------
    (K - 1, 4, 2) float ndarray
        ``P0, P1, P2, P3`` of each segment.

    Raises
    ------
    ExportError
        For an unknown interpolation or handle lists of the wrong length.
    """
    if interpolation not in INTERPOLATIONS:
        raise ExportError(f"unknown interpolation {interpolation!r} (expected one of {', '.join(INTERPOLATIONS)})")
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    k = len(p)
    ctrl = np.empty((max(k - 1, 0), 4, 2))
    ctrl[:, 0], ctrl[:, 3] = p[:-1], p[1:]
    if interpolation == "linear":
        ctrl[:, 1] = p[:-1] + (p[1:] - p[:-1]) / 3.0
        ctrl[:, 2] = p[:-1] + 2.0 * (p[1:] - p[:-1]) / 3.0
        return ctrl
    m = catmull_rom_tangents(p, closed=closed)
    ctrl[:, 1] = p[:-1] + m[:-1] / 3.0
    ctrl[:, 2] = p[1:] - m[1:] / 3.0
    if interpolation == "cubic_bezier":
        for name, handles, row, keys in (("out", out_handles, 1, range(k - 1)), ("in", in_handles, 2, range(1, k))):
            if handles is None:
                continue
            if len(handles) != k:
                raise ExportError(f"{name}_handles has {len(handles)} entries for {k} keys")
            for seg, key in enumerate(keys):
                if handles[key] is not None:
                    ctrl[seg, row] = np.asarray(handles[key], dtype=np.float64).reshape(2)
    return ctrl


def evaluate_segments(controls, segment, e):
    """Points on Bézier segments.

    Parameters
    ----------
    controls : (S, 4, 2) float ndarray
        Segment control points (from :func:`segment_controls`).
    segment : (F,) int array_like
        Segment index of each sample.
    e : (F,) float array_like
        Bézier parameter in [0, 1] of each sample.

    Returns
    -------
    (F, 2) float ndarray
    """
    c = np.asarray(controls, dtype=np.float64)[np.asarray(segment, dtype=np.int64)]
    t = np.asarray(e, dtype=np.float64)[:, None]
    mt = 1.0 - t
    return mt**3 * c[:, 0] + 3.0 * mt**2 * t * c[:, 1] + 3.0 * mt * t**2 * c[:, 2] + t**3 * c[:, 3]


def frame_times(duration, fps, *, loop=False):
    """Frame times ``f / fps`` from 0 covering a path of ``duration`` seconds.

    Parameters
    ----------
    duration : float
        Seconds, >= 0.
    fps : float
        Frames per second, > 0.
    loop : bool
        A looping path omits its end time (the player wraps to frame 0, which shows the
        same point): ``round(duration * fps)`` frames. An open path includes every frame up to
        the end: ``floor(duration * fps) + 1`` frames.

    Returns
    -------
    (F,) float ndarray
        At least one frame.

    Raises
    ------
    ExportError
        If ``fps`` is not positive or ``duration`` is negative or not finite.
    """
    fps, duration = float(fps), float(duration)
    if not (math.isfinite(fps) and fps > 0.0):
        raise ExportError(f"fps must be a positive number, not {fps!r}")
    if not (math.isfinite(duration) and duration >= 0.0):
        raise ExportError(f"path duration must be finite and >= 0, not {duration!r}")
    if loop:
        count = max(1, int(round(duration * fps)))
    else:
        count = int(math.floor(duration * fps + 1e-9)) + 1
    return np.arange(count, dtype=np.float64) / fps


def sample_keys(key_times, key_points, times, *, easings=None, interpolation="linear",
                in_handles=None, out_handles=None, closed=False):
    """Pose-space points of keyed motion at the given times.

    Parameters
    ----------
    key_times : (K,) float array_like
        Strictly increasing key times (seconds).
    key_points : (K, 2) float array_like
    times : (F,) float array_like
        Query times; before the first key the first point is held, after the last the last.
    easings : sequence of K easings, optional
        Easing of the segment starting at each key (the last is unused); default linear.
    interpolation, in_handles, out_handles, closed
        See :func:`segment_controls`.

    Returns
    -------
    (F, 2) float ndarray

    Raises
    ------
    ExportError
        If the key times are not strictly increasing, lengths disagree, or an easing is invalid.
    """
    kt = np.asarray(key_times, dtype=np.float64).reshape(-1)
    kp = np.asarray(key_points, dtype=np.float64).reshape(-1, 2)
    t = np.asarray(times, dtype=np.float64).reshape(-1)
    if len(kt) != len(kp) or len(kt) == 0:
        raise ExportError(f"need one point per key time, got {len(kt)} times and {len(kp)} points")
    if not np.all(np.isfinite(kt)) or not np.all(np.isfinite(kp)):
        raise ExportError("key times and points must be finite")
    if np.any(np.diff(kt) <= 0.0):
        bad = int(np.argmax(np.diff(kt) <= 0.0)) + 1
        raise ExportError(f"key times must increase strictly (key {bad} is at {kt[bad]} after {kt[bad - 1]})")
    if len(kt) == 1:
        return np.repeat(kp, len(t), axis=0)
    easings = list(easings) if easings is not None else ["linear"] * len(kt)
    if len(easings) != len(kt):
        raise ExportError(f"need one easing per key, got {len(easings)} for {len(kt)} keys")
    for e in easings:
        check_easing(e)
    ctrl = segment_controls(kp, interpolation, in_handles=in_handles, out_handles=out_handles, closed=closed)
    tc = np.clip(t, kt[0], kt[-1])
    seg = np.clip(np.searchsorted(kt, tc, side="right") - 1, 0, len(kt) - 2)
    s = (tc - kt[seg]) / (kt[seg + 1] - kt[seg])
    progress = np.empty_like(s)
    for i in np.unique(seg):
        sel = seg == i
        progress[sel] = ease(s[sel], easings[i])
    return evaluate_segments(ctrl, seg, progress)


def sample_gesture(samples, times):
    """A recorded gesture played back with its own timing.

    Parameters
    ----------
    samples : (S, 3) float array_like
        ``(t, u, v)`` rows with non-decreasing ``t``; times are taken relative to the first.
    times : (F,) float array_like
        Query times from the gesture's start; linear between samples, held outside.

    Returns
    -------
    (F, 2) float ndarray

    Raises
    ------
    ExportError
        If there are no samples, a value is not finite or time goes backwards.
    """
    s = np.asarray(samples, dtype=np.float64).reshape(-1, 3)
    if len(s) == 0:
        raise ExportError("a gesture needs at least one sample")
    if not np.all(np.isfinite(s)):
        raise ExportError("gesture samples must be finite")
    if np.any(np.diff(s[:, 0]) < 0.0):
        bad = int(np.argmax(np.diff(s[:, 0]) < 0.0)) + 1
        raise ExportError(f"gesture sample {bad} goes back in time ({s[bad, 0]} after {s[bad - 1, 0]})")
    ts = s[:, 0] - s[0, 0]
    t = np.asarray(times, dtype=np.float64).reshape(-1)
    return np.stack([np.interp(t, ts, s[:, 1]), np.interp(t, ts, s[:, 2])], axis=1)


def sample_path(path, fps=None, *, pointer=None):
    """Frame times and pose-space points of a path.

    Parameters
    ----------
    path : Path
        Keys or recorded samples (samples win when both are present).
    fps : float, optional
        Frame rate; default ``path.fps``.
    pointer : str, optional
        JSON pointer of the path in its rig document, used to locate errors.

    Returns
    -------
    times : (F,) float ndarray
        Seconds from the path's start, ``f / fps``.
    points : (F, 2) float ndarray
        The pose-space point of each frame.

    Raises
    ------
    ExportError
        For a path with neither keys nor samples, invalid timing, easing or interpolation.
    """
    try:
        rate = path.fps if fps is None else fps
        if path.samples is not None and len(path.samples):
            times = frame_times(path.duration, rate, loop=path.loop)
            return times, sample_gesture(path.samples, times)
        if not path.keys:
            raise ExportError(f"path {path.id!r} has neither keys nor samples")
        keys = path.keys
        times = frame_times(path.duration, rate, loop=path.loop)
        points = np.array([k.point for k in keys], dtype=np.float64)
        closed = path.loop and len(keys) >= 3 and np.allclose(points[0], points[-1])
        pts = sample_keys(
            [k.time for k in keys], points, times + keys[0].time,
            easings=[k.easing for k in keys], interpolation=path.interpolation,
            in_handles=[k.in_handle for k in keys], out_handles=[k.out_handle for k in keys],
            closed=closed,
        )
        return times, pts
    except ExportError as err:
        raise err.located(pointer=pointer) from None
