"""Per-pose drawing style of a part: fill, stroke, stroke width, opacity."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Style", "blend_styles"]

Color = tuple[float, float, float, float]


@dataclass(slots=True)
class Style:
    """How a part is drawn in one pose.

    Colours are ``(r, g, b, a)`` tuples with components in [0, 1] (straight, not premultiplied
    alpha); ``None`` means "not drawn" (no fill, no stroke).

    Attributes
    ----------
    fill : tuple of 4 float or None
        Fill colour.
    stroke : tuple of 4 float or None
        Stroke colour.
    stroke_width : float
        Stroke width in canvas units (SVG user units).
    opacity : float
        Opacity of the whole part, in [0, 1].
    extras : dict
        Application data kept verbatim.
    """

    fill: Color | None = (0.0, 0.0, 0.0, 1.0)
    stroke: Color | None = None
    stroke_width: float = 1.0
    opacity: float = 1.0
    extras: dict = field(default_factory=dict)
    unknown: dict = field(default_factory=dict, repr=False)


def blend_styles(styles: list[Style], weights) -> Style:
    """Blend styles with weights (which should sum to 1).

    A colour that is ``None`` in some styles blends as transparent (its RGB taken from the
    styles that have it), and stays ``None`` only if it is ``None`` in every style.

    Parameters
    ----------
    styles : list of Style, length N
    weights : (N,) array_like
        Blend weights, normally the shear-limited pose weights.

    Returns
    -------
    Style
        Colours and opacity clipped to [0, 1], stroke width clipped at 0.
    """
    w = np.asarray(weights, dtype=float)
    out = Style(
        fill=_blend_color([s.fill for s in styles], w),
        stroke=_blend_color([s.stroke for s in styles], w),
        stroke_width=max(0.0, float(np.dot(w, [s.stroke_width for s in styles]))),
        opacity=float(np.clip(np.dot(w, [s.opacity for s in styles]), 0.0, 1.0)),
    )
    return out


def _blend_color(colors, w):
    present = [c for c in colors if c is not None]
    if not present:
        return None
    fallback_rgb = present[0][:3]
    rows = np.array([(c if c is not None else (*fallback_rgb, 0.0)) for c in colors], dtype=float)
    return tuple(float(x) for x in np.clip(w @ rows, 0.0, 1.0))
