"""A part: one separately meshed piece of the character with one shared triangle topology."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .style import Style

__all__ = ["Part", "Shape", "Texture", "Correspondence", "Deformation", "CORRESPONDENCE_METHODS"]

CORRESPONDENCE_METHODS = ("compatible_triangulation", "deformation", "imported")


@dataclass(slots=True)
class Texture:
    """A pose's texture: an image asset and per-vertex texture coordinates in its pixels.

    Attributes
    ----------
    image : str
        Id of an :class:`~nwaymorph_fmt.model.asset.Image` in ``rig.assets``.
    uv : (V, 2) float ndarray
        Pixel coordinates (x right, y down) of each mesh vertex in the image.
    """

    image: str
    uv: np.ndarray
    extras: dict = field(default_factory=dict)
    unknown: dict = field(default_factory=dict, repr=False)

    def __post_init__(self):
        self.uv = np.asarray(self.uv, dtype=np.float64).reshape(-1, 2)


@dataclass(slots=True)
class Shape:
    """A part as drawn in one pose.

    Attributes
    ----------
    vertices : (V, 2) float ndarray
        Vertex positions in canvas units; vertex ``i`` corresponds across all poses.
    style : Style
    texture : Texture or None
    source : str or None
        Id of the SVG element (path) this shape was built from.
    """

    vertices: np.ndarray
    style: Style = field(default_factory=Style)
    texture: Texture | None = None
    source: str | None = None
    extras: dict = field(default_factory=dict)
    unknown: dict = field(default_factory=dict, repr=False)

    def __post_init__(self):
        self.vertices = np.asarray(self.vertices, dtype=np.float64).reshape(-1, 2)


@dataclass(slots=True)
class Deformation:
    """How a pose was made by ARAP deformation of another: the base pose and the handles.

    Attributes
    ----------
    base : str
        Pose id the deformation started from.
    handles : dict of int to (x, y)
        Target position of each handle vertex.
    """

    base: str
    handles: dict[int, tuple[float, float]] = field(default_factory=dict)
    extras: dict = field(default_factory=dict)
    unknown: dict = field(default_factory=dict, repr=False)


@dataclass(slots=True)
class Correspondence:
    """The inputs that put a part's poses in correspondence, kept so the mesh can be rebuilt.

    Attributes
    ----------
    method : str
        One of ``CORRESPONDENCE_METHODS``.
    reference_pose : str or None
        Pose whose boundary the others were matched to (B0 in the paper), and the rest shape
        of the rigid interpolation. ``None`` means the rig's first pose.
    markers : dict of str to list of int
        Per pose, boundary vertex indices of the user's markers, in corresponding order.
    deformations : dict of str to Deformation
        Per pose made by deformation, its base pose and handles.
    options : dict
        Build options used (tolerance, maximum triangle area, ...).
    """

    method: str = "imported"
    reference_pose: str | None = None
    markers: dict[str, list[int]] = field(default_factory=dict)
    deformations: dict[str, Deformation] = field(default_factory=dict)
    options: dict = field(default_factory=dict)
    extras: dict = field(default_factory=dict)
    unknown: dict = field(default_factory=dict, repr=False)


@dataclass(slots=True)
class Part:
    """A separately meshed piece of the character.

    Attributes
    ----------
    id : str
    name : str
    draw_order : int
        Parts are drawn in increasing ``draw_order`` (later on top); ties keep list order.
    triangles : (T, 3) int ndarray
        Vertex index triples, shared by every pose. Each triangle has positive signed area
        ``((b - a) x (c - a)) / 2`` in every pose (in the stored y-down coordinates).
    boundary : list of (L,) int ndarray
        Boundary loops; the first is the outer one. Every loop edge ``a -> b`` is an edge
        ``a -> b`` of exactly one triangle (so the outer loop has positive signed area, holes
        negative).
    steiner : (S,) int ndarray
        Vertices that are not on any input outline (Steiner and interior vertices).
    shapes : dict of str to Shape
        The part in each pose, keyed by pose id; every shape has the same vertex count.
    correspondence : Correspondence
    """

    id: str
    triangles: np.ndarray
    shapes: dict[str, Shape]
    name: str = ""
    draw_order: int = 0
    boundary: list[np.ndarray] = field(default_factory=list)
    steiner: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    correspondence: Correspondence = field(default_factory=Correspondence)
    extras: dict = field(default_factory=dict)
    unknown: dict = field(default_factory=dict, repr=False)

    def __post_init__(self):
        self.triangles = np.asarray(self.triangles, dtype=np.int64).reshape(-1, 3)
        self.boundary = [np.asarray(loop, dtype=np.int64).reshape(-1) for loop in self.boundary]
        self.steiner = np.asarray(self.steiner, dtype=np.int64).reshape(-1)
        if not self.name:
            self.name = self.id

    @property
    def vertex_count(self) -> int:
        """Number of mesh vertices (from the first shape; 0 without shapes)."""
        for shape in self.shapes.values():
            return len(shape.vertices)
        return 0

    def reference_pose_id(self, rig_pose_ids) -> str:
        """The reference pose id: the correspondence's, else the first of ``rig_pose_ids``."""
        return self.correspondence.reference_pose or next(iter(rig_pose_ids))
