"""SMIL semantics for tests: the static SVG an animated one shows at time t.

Follows SVG Animations: each animation's simple duration ``dur``; ``repeatCount="indefinite"``
repeats it, ``fill="freeze"`` keeps the last value; ``calcMode="discrete"`` shows the value of
the last key time <= t, ``linear`` interpolates every number between two values (which needs
the same command/number structure in both); ``animateTransform`` with ``additive="replace"``
replaces the base ``transform``, each following ``additive="sum"`` one is appended.
Together with a static renderer (resvg) this checks what a browser would draw at t.
"""

from __future__ import annotations

import re

from lxml import etree

__all__ = ["freeze", "signature", "NUMBER"]

NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
HEX = re.compile(r"#[0-9a-fA-F]{6}\b")
SVG = "{http://www.w3.org/2000/svg}"


def signature(value: str) -> str:
    """The value with every number (and ``#rrggbb`` colour) replaced by ``#``: the command
    letters and separators that must agree between values for browsers to interpolate."""
    return NUMBER.sub("#", HEX.sub("#", value))


def _hex_to_rgb(v):
    return [int(v[i:i + 2], 16) for i in (1, 3, 5)]


def _lerp(a: str, b: str, s: float) -> str:
    if a.startswith("#") and b.startswith("#"):
        ca, cb = _hex_to_rgb(a), _hex_to_rgb(b)
        return "#" + "".join(f"{round((1 - s) * x + s * y):02x}" for x, y in zip(ca, cb))
    if signature(a) != signature(b):
        raise ValueError(f"cannot interpolate {a!r} and {b!r}: different structure")
    nb = iter(float(x) for x in NUMBER.findall(b))
    return NUMBER.sub(lambda m: repr((1 - s) * float(m.group()) + s * next(nb)), a)


def value_at(anim, t: float) -> str:
    dur = float(anim.get("dur").rstrip("s"))
    values = anim.get("values").split(";")
    keys = [float(k) for k in anim.get("keyTimes").split(";")]
    if anim.get("repeatCount") == "indefinite":
        tau = (t % dur) / dur
    else:
        tau = min(t / dur, 1.0)
    i = max(j for j, k in enumerate(keys) if k <= tau + 1e-12)
    if anim.get("calcMode") == "discrete" or i == len(keys) - 1:
        return values[i]
    s = (tau - keys[i]) / (keys[i + 1] - keys[i])
    return values[i] if s <= 1e-12 else _lerp(values[i], values[i + 1], s)


def freeze(svg: bytes, t: float) -> bytes:
    """The static SVG that ``svg`` shows at ``t`` seconds."""
    root = etree.fromstring(svg)
    chains = {}
    for anim in list(root.iter(SVG + "animate", SVG + "animateTransform")):
        parent = anim.getparent()
        value = value_at(anim, t)
        if anim.tag == SVG + "animate":
            parent.set(anim.get("attributeName"), value)
        else:
            item = f"{anim.get('type')}({value})"
            if anim.get("additive", "replace") == "replace":
                chains[parent] = [item]
            else:
                chains.setdefault(parent, [parent.get("transform", "")]).append(item)
        parent.remove(anim)
    for el, items in chains.items():
        el.set("transform", " ".join(i for i in items if i))
    return etree.tostring(root)
