#!/usr/bin/env python3
"""Extensions > N-way Morph > Set pose-space position.

Stores (u, v) as ``nwaymorph:position="u,v"`` on the pose layer that holds the selection (else
the current layer). If the document already has a rig, the pose's position in the embedded rig
is updated too (and the pose-space map redrawn), so previews and exports use it at once.
"""

import inkex

import nwaymorph_common as nwc


def _same_pose(pose, layer):
    source = pose.get("source") or {}
    label = layer.get("{http://www.inkscape.org/namespaces/inkscape}label")
    if source.get("layer") is not None:
        return source.get("layer") == layer.get("id")
    return pose.get("id") in (label, layer.get("id"))


class NwaymorphPosition(inkex.EffectExtension):
    """Set the pose-space position of the selected (or current) pose layer."""

    def add_arguments(self, pars):
        pars.add_argument("--u", type=float, default=0.0, help="pose-space u")
        pars.add_argument("--v", type=float, default=0.0, help="pose-space v")

    def target_layer(self):
        """The one pose layer of the selection, else the current layer."""
        if len(self.svg.selection):
            layers = {}
            for el in self.svg.selection.values():
                layer = nwc.layer_of(el)
                if layer is None:
                    raise inkex.AbortExtension(f"{el.get('id')} is not on a layer: select a pose layer "
                                               "or an object on it")
                layers[layer.get("id")] = layer
            if len(layers) > 1:
                raise inkex.AbortExtension("the selection spans several layers: select objects of one pose layer")
            layer = next(iter(layers.values()))
        else:
            current = self.svg.namedview.get("{http://www.inkscape.org/namespaces/inkscape}current-layer")
            el = self.svg.getElementById(current) if current else None
            layer = nwc.layer_of(el) if el is not None else None
            if layer is None:
                raise inkex.AbortExtension("no layer selected: select a pose layer (or an object on it) first")
        if layer.get(nwc.ROLE) is not None:
            raise inkex.AbortExtension(f"layer {layer.get('id')!r} is drawn by N-way Morph, not a pose")
        return layer

    def effect(self):
        u, v = self.options.u, self.options.v
        layer = self.target_layer()
        rig = nwc.read_rig(self.svg, required=False)
        if rig is not None:
            poses = rig.get("poses", [])
            mine = [p for p in poses if _same_pose(p, layer)]
            for other in poses:
                if other not in mine and [float(c) for c in other.get("position", ())] == [u, v]:
                    raise inkex.AbortExtension(f"pose {other.get('id')!r} is already at ({nwc.format_number(u)}, "
                                               f"{nwc.format_number(v)}); two poses cannot share a point")
            for pose in mine:
                pose["position"] = [u, v]
            if mine:
                nwc.write_rig(self.svg, nwc.format_rig(rig))
                if nwc.role_layer(self.svg, "pose-space") is not None:
                    nwc.draw_pose_space(self.svg, rig)
        nwc.set_position(layer, u, v)


if __name__ == "__main__":
    NwaymorphPosition().run()
