"""Pose-space settings: how weights are computed and how they are shaped."""

from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["PoseSpace", "Domain", "WEIGHT_METHODS"]

WEIGHT_METHODS = ("biharmonic", "thin_plate_spline", "barycentric")


@dataclass(slots=True)
class Domain:
    """Axis-aligned rectangle of the pose space that is tessellated for the weights."""

    min: tuple[float, float]
    max: tuple[float, float]
    extras: dict = field(default_factory=dict)
    unknown: dict = field(default_factory=dict, repr=False)

    def __post_init__(self):
        self.min = (float(self.min[0]), float(self.min[1]))
        self.max = (float(self.max[0]), float(self.max[1]))


@dataclass(slots=True)
class PoseSpace:
    """Settings of the pose space shared by all parts.

    Attributes
    ----------
    method : str
        Weight method, one of ``WEIGHT_METHODS``; ``biharmonic`` (the paper's) by default.
    epsilon : float
        Weight of the Jacobian-norm regulariser of the biharmonic energy.
    tessellation : int
        Approximate vertex count of the pose-space mesh (biharmonic only).
    domain : Domain or None
        Tessellated region; ``None`` means the poses' bounding box grown by half its size
        (at least 1 unit) on every side.
    shear_limiting : bool
        Remap the weights that blend shears with a Hermite cubic (paper §4.2).
    texture_sharpness : float
        σ in [0, 1] of the texture-blend weights (0: texture weights = shape weights).
    """

    method: str = "biharmonic"
    epsilon: float = 1e-3
    tessellation: int = 1000
    domain: Domain | None = None
    shear_limiting: bool = True
    texture_sharpness: float = 0.5
    extras: dict = field(default_factory=dict)
    unknown: dict = field(default_factory=dict, repr=False)

    def resolved_domain(self, positions) -> Domain:
        """The domain, or the default one around ``positions`` (an (N, 2) array_like)."""
        if self.domain is not None:
            return self.domain
        import numpy as np

        p = np.asarray(positions, dtype=float).reshape(-1, 2)
        lo, hi = p.min(axis=0), p.max(axis=0)
        margin = np.maximum(0.5 * (hi - lo).max(initial=0.0), 1.0)
        return Domain(tuple(lo - margin), tuple(hi + margin))
