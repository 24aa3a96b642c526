"""``python -m nwaymorph_fmt`` is the ``nwaymorph`` command."""

import sys

from .cli import main

sys.exit(main())
