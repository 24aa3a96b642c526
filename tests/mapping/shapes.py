"""Test outlines that differ a lot between poses, with known correspondence.

Every generator returns ``(points, markers)``: an ``(n, 2)`` outline (y down, any orientation)
and the indices of feature points that correspond across poses (star tips, strip corners).
"""

from __future__ import annotations

import numpy as np

__all__ = ["star", "bent_strip", "curled_strip", "character", "bird"]


def _resample_polyline(corners, n):
    """``n`` points along a closed polyline by arc length; also the indices of its corners."""
    c = np.asarray(corners, dtype=np.float64)
    seg = np.hypot(*(np.roll(c, -1, axis=0) - c).T)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    # give each corner its own sample so markers hit corners exactly
    per = np.maximum(1, np.round(n * seg / cum[-1]).astype(int))
    pts, idx = [], []
    for k in range(len(c)):
        idx.append(len(pts))
        for f in np.arange(per[k]) / per[k]:
            pts.append(c[k] + f * (c[(k + 1) % len(c)] - c[k]))
    return np.array(pts), idx


def star(tips=5, outer=100.0, inner=40.0, rotation=0.0, center=(0.0, 0.0), n=200):
    """A star polygon with straight edges; markers at the tips."""
    ang = rotation + np.pi * np.arange(2 * tips) / tips
    r = np.where(np.arange(2 * tips) % 2 == 0, outer, inner)
    corners = np.c_[center[0] + r * np.cos(ang), center[1] + r * np.sin(ang)]
    pts, idx = _resample_polyline(corners, n)
    return pts, idx[::2]


def _thick(centre, width):
    """Outline of a strip of ``width`` around a centre polyline (offset both sides)."""
    d = np.gradient(centre, axis=0)
    d /= np.hypot(d[:, 0], d[:, 1])[:, None]
    nrm = np.c_[-d[:, 1], d[:, 0]]
    left = centre + 0.5 * width * nrm
    right = centre - 0.5 * width * nrm
    pts = np.vstack([left, right[::-1]])
    m = len(centre)
    # corners: both ends of both sides
    return pts, [0, m - 1, m, 2 * m - 1]


def bent_strip(angle_deg, length=200.0, width=40.0, radius=40.0, n=200, origin=(0.0, 0.0)):
    """An L-bend: two straight arms joined by a circular arc turning ``angle_deg``."""
    theta = np.radians(angle_deg)
    k = n // 2
    arc_len = radius * theta
    total = 2 * length + arc_len
    s = np.linspace(0.0, total, k)
    pts = []
    for si in s:
        if si <= length:
            pts.append((si, 0.0))
        elif si <= length + arc_len:
            a = (si - length) / radius
            pts.append((length + radius * np.sin(a), radius * (1 - np.cos(a))))
        else:
            rest = si - length - arc_len
            end = (length + radius * np.sin(theta), radius * (1 - np.cos(theta)))
            pts.append((end[0] + rest * np.cos(theta), end[1] + rest * np.sin(theta)))
    centre = np.array(pts) + np.asarray(origin)
    return _thick(centre, width)


def curled_strip(turn, length=400.0, width=30.0, n=240, origin=(0.0, 0.0), wiggle=0.0):
    """A snake-like strip whose centre line turns by ``turn`` radians in total (curvature
    constant, plus ``wiggle`` times a sine wave for an S-curve)."""
    k = n // 2
    s = np.linspace(0.0, length, k)
    kappa = turn / length + wiggle * np.sin(2 * np.pi * s / length) * 2 * np.pi / length
    heading = np.concatenate([[0.0], np.cumsum(0.5 * (kappa[1:] + kappa[:-1]) * np.diff(s))])
    step = np.diff(s, prepend=0.0)
    x = np.cumsum(step * np.cos(heading))
    y = np.cumsum(step * np.sin(heading))
    return _thick(np.c_[x, y] + np.asarray(origin), width)


def _radial(bumps, n, center, scale, rng, wobble):
    """A star-shaped outline r(t) = 1 + sum of Gaussian bumps, with hand-drawn wobble."""
    t = np.sort(np.mod(np.linspace(0, 2 * np.pi, n, endpoint=False)
                       + rng.uniform(-0.3, 0.3, n) * (2 * np.pi / n), 2 * np.pi))
    r = np.ones_like(t)
    for ang, height, w in bumps:
        d = np.angle(np.exp(1j * (t - ang)))
        r += height * np.exp(-0.5 * (d / w) ** 2)
    phase = rng.uniform(0, 2 * np.pi, 3)
    r *= 1 + wobble * (np.sin(7 * t + phase[0]) + 0.5 * np.sin(13 * t + phase[1])
                       + 0.25 * np.sin(23 * t + phase[2]))
    pts = np.c_[center[0] + scale * r * np.cos(t), center[1] + scale * r * np.sin(t)]
    marks = [int(np.argmin(np.abs(np.angle(np.exp(1j * (t - b[0])))))) for b in bumps]
    return pts, marks


def character(pose, n=300, center=(0.0, 0.0), seed=0):
    """A gingerbread-like figure (head, two arms, two legs, y down) in pose ``pose`` (0..):
    the arms swing and the legs spread; markers at head, hands and feet."""
    rng = np.random.default_rng(seed + 17 * pose)
    swing = [0.0, 0.5, -0.4, 0.9, -0.8, 0.3, 0.6, -0.2][pose % 8]
    spread = [0.0, 0.15, 0.3, -0.1, 0.2, 0.35, 0.05, 0.25][pose % 8]
    up = -np.pi / 2                                   # y down: the head is at negative y
    bumps = [
        (up, 1.2, 0.35),                              # head
        (up + 1.4 + swing, 1.4, 0.16),                # arm
        (up - 1.4 + swing, 1.4, 0.16),                # other arm
        (np.pi / 2 - 0.45 - spread, 1.6, 0.18),       # leg
        (np.pi / 2 + 0.45 + spread, 1.6, 0.18),       # other leg
    ]
    return _radial(bumps, n, center, 40.0, rng, 0.01)


def bird(pose, n=260, center=(0.0, 0.0), seed=5):
    """A bird-like outline (beak, two wings, tail) flapping its wings with ``pose``."""
    rng = np.random.default_rng(seed + 31 * pose)
    flap = [0.0, 0.6, 1.1, -0.5, 0.3, 0.9, -0.2, 0.45][pose % 8]
    bumps = [
        (0.0, 0.9, 0.12),                             # beak
        (-np.pi / 2 - flap, 2.0, 0.2),                # wing
        (np.pi / 2 + flap * 0.8, 1.6, 0.22),          # other wing
        (np.pi, 1.1, 0.3),                            # tail
    ]
    return _radial(bumps, n, center, 35.0, rng, 0.015)
