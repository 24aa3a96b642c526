"""Small helpers the example scripts use to write their source drawings as Inkscape SVG.

Each example draws its poses as Inkscape layers (one layer per pose, one closed path per part),
with our namespaced attributes so the drawing survives "Optimized SVG" saves:
``nwaymorph:pose``, ``nwaymorph:position`` on layers and ``nwaymorph:part`` on paths.
"""

from __future__ import annotations

from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

__all__ = ["arm_outline", "smooth_closed_path", "polygon_path", "write_layers_svg", "hex_color", "ellipse", "polar_shape"]


def smooth_closed_path(points, tension=1.0) -> str:
    """SVG path data of a closed Catmull-Rom spline through ``points`` ((n, 2) array_like)."""
    p = np.asarray(points, dtype=float)
    n = len(p)
    prev, nxt, nxt2 = np.roll(p, 1, axis=0), np.roll(p, -1, axis=0), np.roll(p, -2, axis=0)
    c1 = p + (nxt - prev) * tension / 6.0
    c2 = nxt - (nxt2 - p) * tension / 6.0
    parts = [f"M {p[0, 0]:.2f},{p[0, 1]:.2f}"]
    for i in range(n):
        parts.append(f"C {c1[i, 0]:.2f},{c1[i, 1]:.2f} {c2[i, 0]:.2f},{c2[i, 1]:.2f} {nxt[i, 0]:.2f},{nxt[i, 1]:.2f}")
    return " ".join(parts) + " Z"


def polygon_path(points) -> str:
    """SVG path data of a closed polygon."""
    p = np.asarray(points, dtype=float)
    return "M " + " L ".join(f"{x:.2f},{y:.2f}" for x, y in p) + " Z"


def ellipse(cx, cy, rx, ry, n=24, rotation=0.0):
    """(n, 2) points on an ellipse, clockwise on screen (y down)."""
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    x, y = rx * np.cos(t), ry * np.sin(t)
    c, s = np.cos(rotation), np.sin(rotation)
    return np.stack([cx + c * x - s * y, cy + s * x + c * y], axis=1)


def polar_shape(cx, cy, radius_fn, n=48):
    """(n, 2) points at angle t and radius ``radius_fn(t)`` around (cx, cy)."""
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    r = radius_fn(t)
    return np.stack([cx + r * np.cos(t), cy + r * np.sin(t)], axis=1)


def hex_color(rgb) -> str:
    return "#" + "".join(f"{int(round(c * 255)):02x}" for c in rgb)


def write_layers_svg(path, width, height, layers, title="") -> None:
    """Write an Inkscape SVG with one layer per pose.

    Parameters
    ----------
    layers : list of dict
        ``{"id", "label", "position": (u, v), "hidden": bool, "parts": [(part_id, d, style_dict), ...]}``.
    """
    out = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape"'
        f' xmlns:sodipodi="http://sodipodi.sourceforge.net/DTD/sodipodi-0.dtd"'
        f' xmlns:nwaymorph="urn:nwaymorph:rig:1" width="{width}" height="{height}" viewBox="0 0 {width} {height}">',
    ]
    if title:
        out.append(f"  <title>{title}</title>")
    for layer in layers:
        style = ' style="display:none"' if layer.get("hidden") else ""
        u, v = layer["position"]
        out.append(f'  <g inkscape:groupmode="layer" inkscape:label={quoteattr(layer["label"])} id="{layer["id"]}"'
                   f' nwaymorph:pose="{layer["id"]}" nwaymorph:position="{u:g},{v:g}"{style}>')
        for part_id, d, st in layer["parts"]:
            css = ";".join(f"{k}:{v}" for k, v in st.items())
            out.append(f'    <path id="{layer["id"]}-{part_id}" nwaymorph:part="{part_id}" style="{css}" d="{d}"/>')
        out.append("  </g>")
    out.append("</svg>")
    Path(path).write_text("\n".join(out) + "\n")


def arm_outline(shoulder, shoulder_angle, elbow_angle, wrist_angle, n=12, lengths=(130.0, 115.0, 45.0)):
    """(m, 2) closed outline of an upper arm, forearm and mitten hand hanging from ``shoulder``.

    Angles in radians (y down: negative turns upwards on screen), each relative to the previous bone.
    """
    SHOULDER = np.asarray(shoulder, dtype=float)
    upper, fore, hand = lengths
    a1 = shoulder_angle
    a2 = a1 + elbow_angle
    a3 = a2 + wrist_angle
    elbow = SHOULDER + upper * np.array([np.cos(a1), np.sin(a1)])
    wrist = elbow + fore * np.array([np.cos(a2), np.sin(a2)])
    tip = wrist + hand * np.array([np.cos(a3), np.sin(a3)])

    def side(p, q, w0, w1, sign):
        t = np.linspace(0, 1, n, endpoint=False)[:, None]
        d = (q - p) / np.linalg.norm(q - p)
        nrm = np.array([-d[1], d[0]]) * sign
        return p + (q - p) * t + nrm * (w0 + (w1 - w0) * t)

    left = np.concatenate([side(SHOULDER, elbow, 26, 20, 1), side(elbow, wrist, 20, 15, 1), side(wrist, tip, 20, 18, 1)])
    right = np.concatenate([side(SHOULDER, elbow, 26, 20, -1), side(elbow, wrist, 20, 15, -1), side(wrist, tip, 20, 18, -1)])
    d = (tip - wrist) / np.linalg.norm(tip - wrist)
    cap = [tip + 18 * np.array([np.cos(b), np.sin(b)]) for b in np.arctan2(d[1], d[0]) + np.linspace(np.pi / 2, -np.pi / 2, 7)[1:-1]]
    d0 = (elbow - SHOULDER) / np.linalg.norm(elbow - SHOULDER)
    base = [SHOULDER + 26 * np.array([np.cos(b), np.sin(b)]) for b in np.arctan2(d0[1], d0[0]) + np.linspace(-np.pi / 2, -3 * np.pi / 2, 7)[1:-1]]
    return np.concatenate([left, np.array(cap), right[::-1], np.array(base)])
