"""``nwaymorph studio``: explore a rig's pose space and record animation paths in the browser.

:class:`StudioSession` is the JSON API without HTTP; :class:`StudioServer` serves it and the
page (``static/``) on 127.0.0.1. See ``docs/studio.md``.
"""

from .api import ApiError, StudioSession, frame_to_json
from .server import StudioServer
from .simplify import clean_samples, simplify_samples

__all__ = ["ApiError", "StudioSession", "StudioServer", "frame_to_json", "clean_samples", "simplify_samples"]
