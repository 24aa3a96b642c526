"""Per-key easing: named timing curves and CSS ``cubic-bezier(x1, y1, x2, y2)``.

An easing maps the normalised time ``s`` in [0, 1] of a path segment to the progress ``e`` in
[0, 1] along it. A CSS cubic Bézier easing is the curve ``B(t) = (x(t), y(t))`` with control
points ``(0, 0), (x1, y1), (x2, y2), (1, 1)``; ``e = y(t)`` where ``t`` solves ``x(t) = s``
(W3C CSS Easing Functions Level 1, section 3.3). With ``x1, x2`` in [0, 1], ``x(t)`` is
monotone, so that ``t`` is unique; it is found by Newton steps guarded by bisection.

The named easings are the CSS keywords: ``ease_in`` = ``cubic-bezier(0.42, 0, 1, 1)``,
``ease_out`` = ``(0, 0, 0.58, 1)``, ``ease_in_out`` = ``(0.42, 0, 0.58, 1)``; ``linear`` is the
identity and ``hold`` stays at 0 until the segment ends (a step at ``s = 1``).
"""

from __future__ import annotations

import numpy as np

from ..errors import ExportError
from ..model.path import EASINGS

__all__ = ["NAMED_BEZIERS", "cubic_bezier_easing", "ease", "check_easing"]

NAMED_BEZIERS = {
    "ease_in": (0.42, 0.0, 1.0, 1.0),
    "ease_out": (0.0, 0.0, 0.58, 1.0),
    "ease_in_out": (0.42, 0.0, 0.58, 1.0),
}


def _bezier_1d(t, p1, p2):
    """One coordinate of the cubic Bézier with end points 0 and 1 and controls p1, p2."""
    mt = 1.0 - t
    return 3.0 * mt * mt * t * p1 + 3.0 * mt * t * t * p2 + t * t * t


def _bezier_1d_derivative(t, p1, p2):
    mt = 1.0 - t
    return 3.0 * mt * mt * p1 + 6.0 * mt * t * (p2 - p1) + 3.0 * t * t * (1.0 - p2)


def cubic_bezier_easing(s, x1, y1, x2, y2):
    """Evaluate the CSS easing ``cubic-bezier(x1, y1, x2, y2)`` at normalised times ``s``.

    Parameters
    ----------
    s : (K,) float array_like
        Normalised segment times; values outside [0, 1] are clipped.
    x1, y1, x2, y2 : float
        Control points; ``x1`` and ``x2`` must lie in [0, 1] (``y`` may overshoot).

    Returns
    -------
    (K,) float ndarray
        ``y(t)`` where ``x(t) = s``, accurate to about 1e-12.

    Raises
    ------
    ExportError
        If ``x1`` or ``x2`` is outside [0, 1] or a value is not finite.

    Notes
    -----
    ``x(t)`` is a monotone cubic when its control abscissae lie in [0, 1], so a bracketing
    bisection always converges; Newton steps are taken while they stay inside the bracket,
    which makes the usual case converge in a handful of iterations.
    """
    check_easing((x1, y1, x2, y2))
    s = np.clip(np.asarray(s, dtype=np.float64), 0.0, 1.0)
    lo = np.zeros_like(s)
    hi = np.ones_like(s)
    t = s.copy()  # x(t) ~ t is a good first guess
    for _ in range(60):
        x = _bezier_1d(t, x1, x2) - s
        # keep the bracket [lo, hi] around the root of the increasing function x(t) - s
        lo = np.where(x < 0.0, t, lo)
        hi = np.where(x > 0.0, t, hi)
        d = _bezier_1d_derivative(t, x1, x2)
        with np.errstate(divide="ignore", invalid="ignore"):
            newton = t - x / d
        ok = np.isfinite(newton) & (newton > lo) & (newton < hi)
        t_next = np.where(ok, newton, 0.5 * (lo + hi))
        t_next = np.where(x == 0.0, t, t_next)
        if np.all(np.abs(t_next - t) < 1e-14):
            t = t_next
            break
        t = t_next
    return _bezier_1d(t, y1, y2)


def check_easing(easing, *, where=None):
    """Raise :class:`ExportError` unless ``easing`` is a name of ``EASINGS`` or a valid 4-tuple."""
    if isinstance(easing, str):
        if easing not in EASINGS:
            raise ExportError(f"unknown easing {easing!r} (expected one of {', '.join(EASINGS)} "
                              "or a cubic-bezier 4-tuple)", pointer=where)
        return
    try:
        values = [float(v) for v in easing]
    except (TypeError, ValueError):
        raise ExportError(f"easing must be a name or 4 numbers, not {easing!r}", pointer=where) from None
    if len(values) != 4 or not all(np.isfinite(values)):
        raise ExportError(f"a cubic-bezier easing needs 4 finite numbers, not {easing!r}", pointer=where)
    if not (0.0 <= values[0] <= 1.0 and 0.0 <= values[2] <= 1.0):
        raise ExportError(f"cubic-bezier x1 and x2 must lie in [0, 1], got {easing!r}", pointer=where)


def ease(s, easing):
    """Apply an easing to normalised segment times.

    Parameters
    ----------
    s : (K,) float array_like
        Normalised times in [0, 1] (clipped).
    easing : str or tuple of 4 float
        A name of ``EASINGS`` or a CSS cubic Bézier ``(x1, y1, x2, y2)``.

    Returns
    -------
    (K,) float ndarray
        Progress along the segment (0 at its start key, 1 at its end key).

    Raises
    ------
    ExportError
        For an unknown name or an invalid tuple.
    """
    check_easing(easing)
    s = np.clip(np.asarray(s, dtype=np.float64), 0.0, 1.0)
    if isinstance(easing, str):
        if easing == "linear":
            return s.copy()
        if easing == "hold":
            return np.where(s >= 1.0, 1.0, 0.0)
        return cubic_bezier_easing(s, *NAMED_BEZIERS[easing])
    return cubic_bezier_easing(s, *(float(v) for v in easing))
