#!/usr/bin/env python3
"""Extensions > N-way Morph > Add path.

The selected open path on the "Pose space" layer becomes an animation path of the embedded rig.
Inside that layer, user coordinates are pose-space (u, v) (see Build rig from layers), so the
path's points are read in the layer's coordinates. The pose moves along the path at constant
speed: arc length parametrises time, start at 0 s, end at the chosen duration, one key per frame.
"""

import bisect
import math

import inkex

import nwaymorph_common as nwc

SAMPLES_PER_SEGMENT = 64  # the flattened curve is within ~1e-4 of the Bézier for map-sized paths


def _cubic(p0, p1, p2, p3, t):
    s = 1.0 - t
    return tuple(s * s * s * a + 3 * s * s * t * b + 3 * s * t * t * c + t * t * t * d
                 for a, b, c, d in zip(p0, p1, p2, p3))


def polyline(superpath):
    """Dense points along one cubic subpath ``[[in, point, out], ...]``, as (u, v) tuples."""
    points = [tuple(superpath[0][1])]
    for a, b in zip(superpath, superpath[1:]):
        for k in range(1, SAMPLES_PER_SEGMENT + 1):
            points.append(_cubic(a[1], a[2], b[0], b[1], k / SAMPLES_PER_SEGMENT))
    return points


def arc_length_keys(points, duration, fps):
    """Keys ``(time, (u, v))`` at every frame, at constant speed along ``points``.

    Raises
    ------
    inkex.AbortExtension
        The path has zero length.
    """
    cumulative = [0.0]
    for (x0, y0), (x1, y1) in zip(points, points[1:]):
        cumulative.append(cumulative[-1] + math.hypot(x1 - x0, y1 - y0))
    total = cumulative[-1]
    if not total > 0:
        raise inkex.AbortExtension("the selected path has zero length")
    frames = int(math.floor(duration * fps + 1e-9))
    times = [k / fps for k in range(frames + 1)]
    if duration - times[-1] > 1e-9:
        times.append(duration)
    keys = []
    for t in times:
        s = total * min(t / duration, 1.0)
        i = min(max(bisect.bisect_right(cumulative, s) - 1, 0), len(points) - 2)
        span = cumulative[i + 1] - cumulative[i]
        f = (s - cumulative[i]) / span if span > 0 else 0.0
        (x0, y0), (x1, y1) = points[i], points[i + 1]
        keys.append((t, (x0 + f * (x1 - x0), y0 + f * (y1 - y0))))
    return keys


class NwaymorphAddPath(inkex.EffectExtension):
    """Turn the selected open path on the Pose space layer into a rig animation path."""

    def add_arguments(self, pars):
        pars.add_argument("--path_id", type=str, default="", help="animation path id; empty: the path's label or id")
        pars.add_argument("--duration", type=float, default=2.0, help="seconds from start to end")
        pars.add_argument("--fps", type=float, default=24.0, help="frames per second")
        pars.add_argument("--loop", type=inkex.Boolean, default=False, help="the animation loops")

    def selected_path(self):
        """The one selected shape, on the Pose space layer."""
        shapes = [el for el in self.svg.selection.values() if isinstance(el, inkex.ShapeElement)
                  and not isinstance(el, (inkex.Group, inkex.TextElement))]
        if len(shapes) != 1:
            raise inkex.AbortExtension("select exactly one open path drawn on the 'Pose space' layer")
        el = shapes[0]
        layer = nwc.layer_of(el)
        if layer is None or layer.get(nwc.ROLE) != "pose-space":
            raise inkex.AbortExtension("the path must be drawn on the 'Pose space' layer "
                                       "(Build rig from layers draws it beside the page)")
        return el, layer

    def effect(self):
        opts = self.options
        if not (opts.duration > 0 and opts.fps > 0):
            raise inkex.AbortExtension("duration and frames per second must be greater than 0")
        rig = nwc.read_rig(self.svg)
        el, layer = self.selected_path()
        path_id = nwc.check_id(opts.path_id.strip() or el.label or el.get("id"), "path name")
        to_pose_space = -layer.composed_transform() @ el.composed_transform()
        path = el.path.to_absolute()
        if any(seg.letter in "zZ" for seg in path):
            raise inkex.AbortExtension(f"path {el.get('id')!r} is closed: draw an open path from start to end")
        superpath = path.transform(to_pose_space).to_superpath()
        if len(superpath) != 1:
            raise inkex.AbortExtension(f"path {el.get('id')!r} has {len(superpath)} pieces: use one continuous path")
        keys = arc_length_keys(polyline(superpath[0]), opts.duration, opts.fps)
        entry = {
            "id": path_id,
            "name": path_id if opts.path_id.strip() else (el.label or path_id),
            "fps": opts.fps,
            "loop": bool(opts.loop),
            "interpolation": "linear",
            "keys": [{"time": round(t, 9), "point": [round(u, 6), round(v, 6)]} for t, (u, v) in keys],
        }
        paths = rig.setdefault("paths", [])
        for i, old in enumerate(paths):
            if isinstance(old, dict) and old.get("id") == path_id:
                paths[i] = entry
                break
        else:
            paths.append(entry)
        nwc.write_rig(self.svg, nwc.format_rig(rig))
        el.set(nwc.PATH_ATTR, path_id)


if __name__ == "__main__":
    NwaymorphAddPath().run()
