"""An independent closed-form rasteriser for the test clips (numpy only, supersampled).

Fills use the nonzero winding rule at sample points, strokes the distance to the outline
(round joins), textured parts a per-sample barycentric lookup and bilinear texture fetch,
blended with the texture weights. Parts are composited with "over" in draw order and part
opacity applied to the part as a group.
"""

from __future__ import annotations

import numpy as np

__all__ = ["sample_points", "winding_coverage", "stroke_coverage", "reference_frame", "over_white", "compare"]


def sample_points(size, ss):
    """(H*ss*W*ss, 2) sample positions, ss x ss per pixel, row-major pixels."""
    w, h = size
    off = (np.arange(ss) + 0.5) / ss
    xs = (np.arange(w)[:, None] + off[None, :]).reshape(-1)
    ys = (np.arange(h)[:, None] + off[None, :]).reshape(-1)
    gx, gy = np.meshgrid(xs, ys)
    return np.stack([gx.reshape(-1), gy.reshape(-1)], axis=1)


def _pixels(values, size, ss):
    w, h = size
    return values.reshape(h, ss, w, ss, *values.shape[1:]).mean(axis=(1, 3))


def winding_coverage(loops, size, ss=4):
    """(H, W) coverage in [0, 1] of closed polygons under the nonzero rule."""
    pts = sample_points(size, ss)
    wind = np.zeros(len(pts), dtype=np.int64)
    for loop in loops:
        a = np.asarray(loop, dtype=float)
        b = np.roll(a, -1, axis=0)
        for (x0, y0), (x1, y1) in zip(a, b):
            left = (x1 - x0) * (pts[:, 1] - y0) - (pts[:, 0] - x0) * (y1 - y0)
            up = (y0 <= pts[:, 1]) & (pts[:, 1] < y1)
            down = (y1 <= pts[:, 1]) & (pts[:, 1] < y0)
            wind += (up & (left > 0)).astype(np.int64) - (down & (left < 0)).astype(np.int64)
    return _pixels((wind != 0).astype(float), size, ss)


def stroke_coverage(loops, width, size, ss=4):
    """(H, W) coverage of a stroke of ``width`` centred on closed polygons (round joins)."""
    pts = sample_points(size, ss)
    best = np.full(len(pts), np.inf)
    for loop in loops:
        a = np.asarray(loop, dtype=float)
        b = np.roll(a, -1, axis=0)
        for p, q in zip(a, b):
            d = q - p
            t = np.clip(((pts - p) @ d) / max(d @ d, 1e-12), 0.0, 1.0)
            best = np.minimum(best, np.linalg.norm(pts - (p + t[:, None] * d), axis=1))
    return _pixels((best <= width / 2).astype(float), size, ss)


def _over(dst, rgb, alpha):
    """Premultiplied dst (H, W, 4) under colour ``rgb`` with per-pixel ``alpha``."""
    src = np.concatenate([np.asarray(rgb, dtype=float) * alpha[..., None], alpha[..., None]], axis=-1)
    return src + dst * (1.0 - alpha[..., None])


def _textured(rig, part, pf, size, ss, textures):
    """Premultiplied (H, W, 4) of a textured part."""
    pts = sample_points(size, ss)
    v = np.asarray(pf.vertices)
    tri = part.triangles
    a, b, c = v[tri[:, 0]], v[tri[:, 1]], v[tri[:, 2]]
    out = np.zeros((len(pts), 4))
    found = np.zeros(len(pts), dtype=bool)
    for t in range(len(tri)):
        e1, e2 = b[t] - a[t], c[t] - a[t]
        det = e1[0] * e2[1] - e1[1] * e2[0]
        r = pts - a[t]
        l1 = (r[:, 0] * e2[1] - r[:, 1] * e2[0]) / det
        l2 = (e1[0] * r[:, 1] - e1[1] * r[:, 0]) / det
        inside = (l1 >= 0) & (l2 >= 0) & (l1 + l2 <= 1) & ~found
        if not inside.any():
            continue
        found |= inside
        color = np.zeros((inside.sum(), 4))
        for k, pid in enumerate(rig.pose_ids):
            wk = pf.texture_weights[k]
            if wk <= 0:
                continue
            uv = part.shapes[pid].texture.uv[tri[t]]
            p = uv[0] + l1[inside, None] * (uv[1] - uv[0]) + l2[inside, None] * (uv[2] - uv[0])
            color += wk * _bilinear(textures[part.shapes[pid].texture.image], p)
        out[inside] = color
    return _pixels(out, size, ss)


def _bilinear(img, p):
    """Premultiplied RGBA in [0, 1] of ``img`` (H, W, 4 uint8) at pixel positions ``p`` (texel centres at +0.5)."""
    h, w = img.shape[:2]
    f = img.astype(float) / 255.0
    f = np.concatenate([f[..., :3] * f[..., 3:], f[..., 3:]], axis=-1)
    x = np.clip(p[:, 0] - 0.5, 0, w - 1)
    y = np.clip(p[:, 1] - 0.5, 0, h - 1)
    x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
    x1, y1 = np.minimum(x0 + 1, w - 1), np.minimum(y0 + 1, h - 1)
    fx, fy = (x - x0)[:, None], (y - y0)[:, None]
    return ((1 - fx) * (1 - fy) * f[y0, x0] + fx * (1 - fy) * f[y0, x1]
            + (1 - fx) * fy * f[y1, x0] + fx * fy * f[y1, x1])


def reference_frame(clip, index, size, ss=4, textures=None):
    """Premultiplied (H, W, 4) float image of frame ``index`` of a test clip."""
    rig = clip.rig
    frame = clip.frames[index]
    w, h = size
    img = np.zeros((h, w, 4))
    for part in rig.parts_in_draw_order():
        pf = frame.parts[part.id]
        layer = np.zeros((h, w, 4))
        if any(s.texture is not None for s in part.shapes.values()):
            layer = _textured(rig, part, pf, size, ss, textures)
        else:
            loops = [np.asarray(pf.vertices)[loop] for loop in part.boundary]
            st = pf.style
            if st.fill is not None:
                layer = _over(layer, st.fill[:3], winding_coverage(loops, size, ss) * st.fill[3])
            if st.stroke is not None:
                layer = _over(layer, st.stroke[:3], stroke_coverage(loops, st.stroke_width, size, ss) * st.stroke[3])
        layer = layer * pf.style.opacity
        img = layer + img * (1.0 - layer[..., 3:])
    return img


def over_white(rgba):
    """(H, W, 3) float in [0, 255]: a straight uint8 RGBA image (or premultiplied float in [0, 1]) over white."""
    if rgba.dtype == np.uint8:
        f = rgba.astype(float) / 255.0
        pre = np.concatenate([f[..., :3] * f[..., 3:], f[..., 3:]], axis=-1)
    else:
        pre = rgba
    return 255.0 * (pre[..., :3] + (1.0 - pre[..., 3:]))


def compare(a, b):
    """(mean absolute difference, fraction of pixels off by more than 32) of two over-white images."""
    d = np.abs(over_white(a) - over_white(b))
    return float(d.mean()), float((d.max(axis=-1) > 32).mean())
