#!/usr/bin/env python3
"""File > Save As > N-way rig animation (animated SVG): ``nwaymorph export --format svg``."""

import nwaymorph_common as nwc


class NwaymorphSvgAnim(nwc.RigExport):
    """Save an animation path of the embedded rig as an SVG animated with SMIL."""

    export_format = "svg"
    suffix = ".svg"


if __name__ == "__main__":
    NwaymorphSvgAnim().run()
