"""Adding a pose to a rig by ARAP deformation of another pose (paper §3.2)."""

from __future__ import annotations

import copy

import numpy as np

from ..errors import MappingError, NwaymorphError
from ..model import Deformation, Pose, Rig, Shape
from .arap import ArapDeformer

__all__ = ["add_deformed_pose"]


def add_deformed_pose(rig: Rig, base: str, handles: dict, new_pose: str, position, *, name: str = "",
                      source=None) -> Rig:
    """Add pose ``new_pose`` to ``rig`` (in place): every part deformed from pose ``base``.

    Parameters
    ----------
    rig : Rig
    base : str
        Pose the deformation starts from.
    handles : dict of str to dict of int to (x, y)
        Per part id, target positions of handle vertices (at least two per deformed part).
        Parts not listed keep the base pose's shape.
    new_pose : str
        Id of the new pose (must not exist yet).
    position : (u, v)
        The new pose's pose-space point.
    name : str, optional
    source : str, optional
        Where ``handles`` came from, for error locations.

    Returns
    -------
    Rig
        ``rig`` itself, with the pose appended and the handles recorded in each deformed
        part's ``correspondence.deformations``.

    Raises
    ------
    MappingError
        Unknown base pose or part, existing pose id, handle vertex out of range.
    NwaymorphError
        The deformed pose cannot be interpolated (a triangle inverted, coincident pose
        points); the rig is then left unchanged.
    """
    from ..solve.interpolator import Interpolator
    from ..solve.weights import sanitize_positions

    if base not in rig.pose_ids:
        raise MappingError(f"the rig has no pose {base!r} (poses: {', '.join(rig.pose_ids)})", pointer="/poses")
    if new_pose in rig.pose_ids:
        raise MappingError(f"the rig already has a pose {new_pose!r}", pointer="/poses")
    part_ids = [p.id for p in rig.parts]
    for pid in handles:
        if pid not in part_ids:
            raise MappingError(f"the rig has no part {pid!r}", source=source, pointer=f"/parts/{pid}")
    sanitize_positions(np.concatenate([rig.positions, [position]]))
    new_shapes, deformations = {}, {}
    for part in rig.parts:
        src = part.shapes[base]
        shape = Shape(src.vertices.copy(), style=copy.deepcopy(src.style), texture=copy.deepcopy(src.texture),
                      source=src.source)
        if part.id in handles:
            h = handles[part.id]
            n = len(src.vertices)
            bad = [v for v in h if not 0 <= v < n]
            if bad:
                raise MappingError(f"part {part.id!r} has {n} vertices; handle vertex {bad[0]} does not exist",
                                   source=source, pointer=f"/parts/{part.id}")
            idx = sorted(h)
            try:
                shape.vertices = ArapDeformer(src.vertices, part.triangles, idx)([h[i] for i in idx])
            except NwaymorphError as err:
                raise err.located(source=source, pointer=f"/parts/{part.id}") from None
            deformations[part.id] = Deformation(base=base, handles=dict(h))
        new_shapes[part.id] = shape
    trial = copy.copy(rig)
    trial.poses = [*rig.poses, Pose(id=new_pose, name=name, position=tuple(position))]
    trial.parts = []
    for part in rig.parts:
        p = copy.copy(part)
        p.shapes = {**part.shapes, new_pose: new_shapes[part.id]}
        trial.parts.append(p)
    try:
        Interpolator(trial)  # the new pose must be usable before the rig changes
    except NwaymorphError as err:
        raise NwaymorphError(f"the deformed pose cannot be interpolated: {err.message}", source=source,
                             pointer=err.pointer, code=err.code) from None
    rig.poses.append(trial.poses[-1])
    for part in rig.parts:
        part.shapes[new_pose] = new_shapes[part.id]
        if part.id in deformations:
            part.correspondence.deformations[new_pose] = deformations[part.id]
    return rig
