"""N-way mapping: drawn outlines of N poses to one compatible triangle mesh (paper §3.1).

Stages, one module each: :mod:`.matching` (boundary matching to the reference pose),
:mod:`.simplify` (compatible enclosing simplification), :mod:`.correspond` (both, for one part),
:mod:`.triangulate` (Stage I/II/III compatible triangulation), :mod:`.smooth` (compatible flips,
smoothing, refinement) and :mod:`.build` (:func:`build_rig`). ARAP deformation (paper §3.2)
lives in :mod:`.arap`.
"""

from .build import BuildOptions, BuildReport, PartReport, build_rig, build_rig_with_report

__all__ = ["BuildOptions", "BuildReport", "PartReport", "build_rig", "build_rig_with_report"]
