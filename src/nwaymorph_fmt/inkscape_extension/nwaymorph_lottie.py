#!/usr/bin/env python3
"""File > Save As > N-way rig animation (Lottie): ``nwaymorph export --format lottie``."""

import nwaymorph_common as nwc


class NwaymorphLottie(nwc.RigExport):
    """Save an animation path of the embedded rig as Lottie JSON."""

    export_format = "lottie"
    suffix = ".json"


if __name__ == "__main__":
    NwaymorphLottie().run()
