"""What the solver hands to animation, rendering and exporters: one interpolated frame."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..model.style import Style

__all__ = ["Frame", "PartFrame"]


@dataclass(slots=True)
class PartFrame:
    """One part at one pose-space point.

    Attributes
    ----------
    vertices : (V, 2) float ndarray
        Interpolated vertex positions in canvas units.
    style : Style
        Blended style (shear-limited weights).
    texture_weights : (N,) float ndarray
        Sharpened texture-blend weights w'' per pose, in rig pose order, summing to 1; exporters
        and the renderer blend each pose's texture (sampled at its own ``uv``) with these.
    """

    vertices: np.ndarray
    style: Style
    texture_weights: np.ndarray


@dataclass(slots=True)
class Frame:
    """All parts at one pose-space point.

    Attributes
    ----------
    point : tuple of 2 float
        The ``(u, v)`` queried.
    weights : (N,) float ndarray
        Raw pose weights in rig pose order (sum to 1).
    parts : dict of str to PartFrame
        Keyed by part id, in the rig's part order.
    """

    point: tuple[float, float]
    weights: np.ndarray
    parts: dict[str, PartFrame] = field(default_factory=dict)
