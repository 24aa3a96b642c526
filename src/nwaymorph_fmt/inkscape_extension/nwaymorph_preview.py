#!/usr/bin/env python3
"""Extensions > N-way Morph > Preview pose.

Runs ``nwaymorph pose`` on the embedded rig at (u, v) and puts the resulting drawing on the
locked "N-way preview" layer, replacing the previous preview.
"""

import re

import inkex
from lxml import etree

import nwaymorph_common as nwc

_SKIP = {"metadata", "namedview", "title", "desc", "script"}
_URL = re.compile(r"url\(#([^)]+)\)")


def _import(svg, layer, drawing, prefix):
    """Copy the drawing's elements into ``layer``, ids prefixed so they cannot clash."""
    for child in drawing:
        if not isinstance(child.tag, str) or etree.QName(child).localname in _SKIP:
            continue
        layer.append(child)
    copied = [el for el in layer.iter() if el is not layer and isinstance(el.tag, str)]
    ids = {el.get("id") for el in copied if el.get("id")}
    for el in copied:
        for key, value in el.attrib.items():
            if key == "id":
                el.set(key, prefix + value)
            elif "url(#" in value:
                el.set(key, _URL.sub(lambda m: f"url(#{prefix}{m.group(1)})" if m.group(1) in ids else m.group(0), value))
            elif key.endswith("href") and value.startswith("#") and value[1:] in ids:
                el.set(key, "#" + prefix + value[1:])


class NwaymorphPreview(inkex.EffectExtension):
    """Draw the rig's pose at (u, v) on the preview layer."""

    def add_arguments(self, pars):
        pars.add_argument("--u", type=float, default=0.0, help="pose-space u")
        pars.add_argument("--v", type=float, default=0.0, help="pose-space v")
        nwc.add_command_argument(pars)

    def effect(self):
        nwc.read_rig(self.svg)  # a clear message when there is no rig yet
        at = f"{nwc.format_number(self.options.u)},{nwc.format_number(self.options.v)}"
        command = nwc.find_command(self.options.nwaymorph)
        with nwc.TempFolder() as tmp:
            nwc.write_document(self.svg, tmp.path("drawing.svg"))
            nwc.run_nwaymorph(command, "pose", tmp.path("drawing.svg"), "--at", at, "-o", tmp.path("pose.svg"))
            try:
                drawing = inkex.load_svg(tmp.path("pose.svg")).getroot()
            except (OSError, etree.XMLSyntaxError) as err:
                raise inkex.AbortExtension(f"nwaymorph pose wrote an unreadable SVG: {err}") from None
        layer = nwc.replace_role_layer(self.svg, "preview", f"N-way preview ({at})", locked=True)
        _import(self.svg, layer, drawing, layer.get("id") + "-")


if __name__ == "__main__":
    NwaymorphPreview().run()
