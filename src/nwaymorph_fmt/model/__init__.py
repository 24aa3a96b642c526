"""The rig as plain data: dataclasses with numpy arrays, no I/O."""

from .asset import FORMAT_NAME, FORMAT_VERSION, AssetInfo, Canvas, Image
from .part import CORRESPONDENCE_METHODS, Correspondence, Deformation, Part, Shape, Texture
from .path import EASINGS, INTERPOLATIONS, Path, PathKey
from .pose import Pose, PoseSource
from .pose_space import WEIGHT_METHODS, Domain, PoseSpace
from .rig import Rig, boundary_loops, rig_from_meshes
from .style import Style, blend_styles

__all__ = [
    "FORMAT_NAME", "FORMAT_VERSION", "AssetInfo", "Canvas", "Image",
    "CORRESPONDENCE_METHODS", "Correspondence", "Deformation", "Part", "Shape", "Texture",
    "EASINGS", "INTERPOLATIONS", "Path", "PathKey", "Pose", "PoseSource",
    "WEIGHT_METHODS", "Domain", "PoseSpace", "Rig", "boundary_loops", "rig_from_meshes",
    "Style", "blend_styles",
]
