"""Real Lottie players (rlottie, ThorVG) and SVG renderers, as functions returning RGBA arrays."""

from __future__ import annotations

import numpy as np

__all__ = ["unpremultiply", "rlottie_frame", "thorvg_frame", "lottie_frames", "resvg_rgba"]


def unpremultiply(rgba) -> np.ndarray:
    """Straight-alpha uint8 RGBA of a premultiplied uint8 image."""
    f = rgba.astype(np.float64)
    a = f[..., 3:]
    rgb = np.where(a > 0, f[..., :3] * 255.0 / np.maximum(a, 1.0), 0.0)
    return np.concatenate([np.clip(np.round(rgb), 0, 255), a], axis=-1).astype(np.uint8)


def rlottie_frame(data: bytes, frame: int, size) -> np.ndarray:
    """Frame ``frame`` of a Lottie document rendered by rlottie, (H, W, 4) uint8 straight RGBA.

    Both players hand back premultiplied pixels (rlottie's ARGB32 premultiplied buffer, ThorVG's
    ABGR8888), which the Pillow conversions label RGBA as they are: undo the premultiplication.
    """
    from rlottie_python import LottieAnimation

    with LottieAnimation.from_data(data.decode("utf-8")) as anim:
        img = anim.render_pillow_frame(frame_num=frame, width=size[0], height=size[1])
    return unpremultiply(np.asarray(img.convert("RGBA")))


def thorvg_frame(data: bytes, frame: int, size) -> np.ndarray:
    """Frame ``frame`` rendered by ThorVG's software canvas, (H, W, 4) uint8 straight RGBA."""
    return lottie_frames(data, [frame], size, player="thorvg")[0]


def lottie_frames(data: bytes, frames, size, player="thorvg"):
    """Several frames from one loaded animation (ThorVG) or one per call (rlottie)."""
    if player == "rlottie":
        return [rlottie_frame(data, f, size) for f in frames]
    import thorvg_python as tvg

    engine = tvg.Engine()
    try:
        out = []
        for f in frames:
            canvas = tvg.SwCanvas(engine)
            canvas.set_target(size[0], size[1])
            anim = tvg.LottieAnimation(engine)
            pic = anim.get_picture()
            pic.load_data(data, "lottie+json", None, True)
            pic.set_size(size[0], size[1])
            canvas.add(pic)
            anim.set_frame(float(f))
            canvas.update()
            canvas.draw(True)
            canvas.sync()
            out.append(unpremultiply(np.asarray(canvas.get_pillow("RGBA"))))
        return out
    finally:
        engine.term()


def resvg_rgba(svg: bytes) -> np.ndarray:
    """Static rendering of an SVG by resvg (ignores SMIL: shows the base attributes)."""
    import io

    import resvg_py
    from PIL import Image

    png = bytes(resvg_py.svg_to_bytes(svg_string=svg.decode("utf-8")))
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGBA"))
