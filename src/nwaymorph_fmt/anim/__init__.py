"""Animation: paths through the pose space sampled into timed points and baked into clips."""

from .clip import Clip, bake, frame_durations
from .easing import NAMED_BEZIERS, cubic_bezier_easing, ease
from .sampling import (
    catmull_rom_tangents, evaluate_segments, frame_times, sample_gesture, sample_keys, sample_path,
    segment_controls,
)

__all__ = [
    "Clip", "bake", "frame_durations", "NAMED_BEZIERS", "cubic_bezier_easing", "ease",
    "catmull_rom_tangents", "evaluate_segments", "frame_times", "sample_gesture", "sample_keys",
    "sample_path", "segment_controls",
]
