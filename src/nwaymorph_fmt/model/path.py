"""Animation paths: timed trajectories through the pose space."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Path", "PathKey", "INTERPOLATIONS", "EASINGS"]

INTERPOLATIONS = ("linear", "catmull_rom", "cubic_bezier")
EASINGS = ("linear", "hold", "ease_in", "ease_out", "ease_in_out")


@dataclass(slots=True)
class PathKey:
    """A key of a path.

    Attributes
    ----------
    time : float
        Seconds from the start of the path.
    point : tuple of 2 float
        ``(u, v)`` in the pose space.
    easing : str or tuple of 4 float
        Timing of the segment that starts at this key: a name from ``EASINGS`` or a CSS-style
        cubic Bézier ``(x1, y1, x2, y2)`` with x1, x2 in [0, 1].
    in_handle, out_handle : tuple of 2 float or None
        Absolute pose-space control points for ``cubic_bezier`` interpolation; ``None`` derives
        them from the neighbouring keys (Catmull-Rom tangents).
    """

    time: float
    point: tuple[float, float]
    easing: str | tuple[float, float, float, float] = "linear"
    in_handle: tuple[float, float] | None = None
    out_handle: tuple[float, float] | None = None
    extras: dict = field(default_factory=dict)
    unknown: dict = field(default_factory=dict, repr=False)

    def __post_init__(self):
        self.time = float(self.time)
        self.point = (float(self.point[0]), float(self.point[1]))


@dataclass(slots=True)
class Path:
    """A path through the pose space with timing.

    Attributes
    ----------
    id : str
    name : str
    fps : float
        Frame rate exporters sample the path at.
    loop : bool
        Whether the animation loops (players repeat it).
    interpolation : str
        One of ``INTERPOLATIONS``, how the point moves between keys.
    keys : list of PathKey
        In strictly increasing time.
    samples : (S, 3) float ndarray or None
        A recorded gesture as raw ``(t, u, v)`` samples; when present it is played back with
        its own timing instead of the keys.
    """

    id: str
    keys: list[PathKey] = field(default_factory=list)
    name: str = ""
    fps: float = 24.0
    loop: bool = False
    interpolation: str = "linear"
    samples: np.ndarray | None = None
    extras: dict = field(default_factory=dict)
    unknown: dict = field(default_factory=dict, repr=False)

    def __post_init__(self):
        if self.samples is not None:
            self.samples = np.asarray(self.samples, dtype=np.float64).reshape(-1, 3)
        if not self.name:
            self.name = self.id

    @property
    def duration(self) -> float:
        """Seconds from the first to the last key (or sample)."""
        if self.samples is not None and len(self.samples):
            return float(self.samples[-1, 0] - self.samples[0, 0])
        if not self.keys:
            return 0.0
        return self.keys[-1].time - self.keys[0].time
