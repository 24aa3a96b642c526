"""Rendering frames to pixels with skia: vector parts and blended textured meshes."""

from .assets import decode_image
from .raster import (
    Renderer, Viewport, encode_png, fit_viewport, render_frame, save_png, to_straight_rgba8, write_frame_png,
)

__all__ = ["decode_image", "Renderer", "Viewport", "encode_png", "fit_viewport", "render_frame",
           "save_png", "to_straight_rgba8", "write_frame_png"]
