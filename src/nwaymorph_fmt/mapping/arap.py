"""As-rigid-as-possible shape manipulation (Igarashi, Moscovich, Hughes, SIGGRAPH 2005).

Deform a triangle mesh by moving a few handle vertices; used to make a new pose from a base
pose (paper §3.2). Two closed-form quadratic steps, each a linear system whose matrix depends
only on the rest mesh and which vertices are handles, so both are factored once per handle set
and a new drag of the handles costs four back-substitutions plus a per-triangle fit:

1. **Similarity step.** For each triangle and each of its three corner orderings ``(a, b, c)``
   the rest mesh gives local coordinates ``(x, y)`` with
   ``c = a + x (b - a) + y R90 (b - a)``; minimise the squared violation of these relations
   over the free vertices. Rotations and uniform scalings cost nothing, so this step rotates
   but also stretches.
2. **Scale adjustment.** Fit to each step-1 triangle the closest rotated copy of its rest
   triangle (least-squares similarity, scale then removed), then solve for vertices whose
   edges match those rotated rest edges: ``Σ_τ Σ_edges ‖(v_j − v_k) − R_τ (r_j − r_k)‖²``
   (x and y separate, one matrix).

References
----------
T. Igarashi, T. Moscovich, J. F. Hughes, "As-rigid-as-possible shape manipulation",
ACM Transactions on Graphics 24(3), 2005.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..errors import MappingError
from ..solve.factor import SpdFactor
from ..solve.operators import check_positive_areas

__all__ = ["ArapDeformer", "arap_deform"]

_ORDERINGS = ((0, 1, 2), (1, 2, 0), (2, 0, 1))


class ArapDeformer:
    """Igarashi two-step ARAP deformation, prefactored for one set of handle vertices.

    Parameters
    ----------
    vertices : (V, 2) float array_like
        Rest (base pose) positions.
    triangles : (T, 3) int array_like
        Positively oriented in ``vertices``.
    handles : (H,) int array_like
        Indices of the handle vertices, distinct, at least two.

    Raises
    ------
    MappingError
        Fewer than two handles, repeated or out-of-range indices.
    DegenerateGeometryError
        Inverted, zero-area or non-finite rest triangles.

    Examples
    --------
    >>> deformer = ArapDeformer(rest, triangles, [0, 7, 12])      # doctest: +SKIP
    >>> new_vertices = deformer(np.array([[0, 0], [5, 1], [9, 4]]))  # doctest: +SKIP
    """

    def __init__(self, vertices, triangles, handles):
        rest = np.asarray(vertices, dtype=np.float64).reshape(-1, 2)
        tri = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
        h = np.asarray(handles, dtype=np.int64).reshape(-1)
        V = len(rest)
        if len(tri) == 0 or tri.min() < 0 or tri.max() >= V:
            raise MappingError(f"triangle indices must be in [0, {V})")
        bad = h[(h < 0) | (h >= V)]
        if len(bad):
            raise MappingError(f"handle vertex {int(bad[0])} is out of range (the mesh has {V} vertices)")
        if len(np.unique(h)) != len(h):
            raise MappingError("a handle vertex is listed twice")
        if len(h) < 2:
            raise MappingError("ARAP deformation needs at least two handle vertices "
                               "(one handle leaves rotation and scale undetermined)")
        check_positive_areas(rest, tri, what="base pose")
        self.rest, self.triangles, self.handles = rest, tri, h
        self.free = np.setdiff1d(np.arange(V), h)
        self._setup_similarity()
        self._setup_scale()

    # -- step 1 ---------------------------------------------------------------------------

    def _setup_similarity(self):
        rest, tri = self.rest, self.triangles
        V = len(rest)
        rows, cols, vals = [], [], []
        r = 0
        for oa, ob, oc in _ORDERINGS:
            a, b, c = tri[:, oa], tri[:, ob], tri[:, oc]
            e = rest[b] - rest[a]
            d = rest[c] - rest[a]
            n2 = np.einsum("ij,ij->i", e, e)
            x = np.einsum("ij,ij->i", d, e) / n2
            y = (e[:, 0] * d[:, 1] - e[:, 1] * d[:, 0]) / n2  # d . R90 e, R90 (u, v) = (-v, u)
            one = np.ones_like(x)
            T = len(tri)
            # e_x = c_x - a_x - x (b_x - a_x) + y (b_y - a_y)
            # e_y = c_y - a_y - x (b_y - a_y) - y (b_x - a_x)
            for comp, terms in (
                (0, ((a, 0, x - 1), (a, 1, -y), (b, 0, -x), (b, 1, y), (c, 0, one))),
                (1, ((a, 0, y), (a, 1, x - 1), (b, 0, -y), (b, 1, -x), (c, 1, one))),
            ):
                for vert, k, coef in terms:
                    rows.append(r + np.arange(T))
                    cols.append(2 * vert + k)
                    vals.append(coef)
                r += T
        E = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                          shape=(r, 2 * V))
        G = (E.T @ E).tocsc()
        self._dof_free = np.stack([2 * self.free, 2 * self.free + 1], axis=1).reshape(-1)
        self._dof_handle = np.stack([2 * self.handles, 2 * self.handles + 1], axis=1).reshape(-1)
        G_f = G[self._dof_free]
        self._G1_fh = G_f[:, self._dof_handle].tocsr()
        self._G1 = SpdFactor(G_f[:, self._dof_free], what="ARAP similarity step")

    def similarity_step(self, targets) -> np.ndarray:
        """Step 1 only (the similarity-invariant deformation); arguments as :meth:`__call__`."""
        q = self._sanitize_targets(targets)
        out = np.empty_like(self.rest)
        out[self.handles] = q
        out[self.free] = self._G1.solve(-(self._G1_fh @ q.reshape(-1))).reshape(-1, 2)
        return out

    # -- step 2 ---------------------------------------------------------------------------

    def _setup_scale(self):
        tri = self.triangles
        V, T = len(self.rest), len(tri)
        # one row per (triangle, edge): v_j - v_k
        j = np.concatenate([tri[:, 1], tri[:, 2], tri[:, 0]])
        k = np.concatenate([tri[:, 0], tri[:, 1], tri[:, 2]])
        rows = np.arange(3 * T)
        D = sp.csr_matrix((np.concatenate([np.ones(3 * T), -np.ones(3 * T)]),
                           (np.concatenate([rows, rows]), np.concatenate([j, k]))), shape=(3 * T, V))
        self._rest_edges = self.rest[j] - self.rest[k]  # (3T, 2)
        H = (D.T @ D).tocsc()
        self._Dt_free = D.T.tocsr()[self.free]
        H_f = H[self.free]
        self._H_fh = H_f[:, self.handles].tocsr()
        self._H = SpdFactor(H_f[:, self.free], what="ARAP scale-adjustment step")

    def _fitted_rotations(self, step1) -> np.ndarray:
        """Per-triangle rotation angle of the best similarity fit of the rest triangle."""
        P = self.rest[self.triangles]
        Q = step1[self.triangles]
        P = P - P.mean(axis=1, keepdims=True)
        Q = Q - Q.mean(axis=1, keepdims=True)
        dot = np.einsum("tki,tki->t", P, Q)
        cross = np.einsum("tk,tk->t", P[..., 0], Q[..., 1]) - np.einsum("tk,tk->t", P[..., 1], Q[..., 0])
        return np.arctan2(cross, dot)

    def __call__(self, targets) -> np.ndarray:
        """Deform: both steps.

        Parameters
        ----------
        targets : (H, 2) float array_like
            Handle positions, in the order of ``handles``.

        Returns
        -------
        (V, 2) float ndarray
            Handles exactly at ``targets``.

        Raises
        ------
        MappingError
            Wrong shape or non-finite targets.
        """
        q = self._sanitize_targets(targets)
        step1 = self.similarity_step(q)
        theta = np.tile(self._fitted_rotations(step1), 3)
        c, s = np.cos(theta), np.sin(theta)
        e = self._rest_edges
        rotated = np.stack([c * e[:, 0] - s * e[:, 1], s * e[:, 0] + c * e[:, 1]], axis=1)
        rhs = self._Dt_free @ rotated - self._H_fh @ q
        out = np.empty_like(self.rest)
        out[self.handles] = q
        out[self.free] = self._H.solve(rhs)
        return out

    def _sanitize_targets(self, targets):
        q = np.asarray(targets, dtype=np.float64)
        if q.shape != (len(self.handles), 2):
            raise MappingError(f"handle targets must have shape ({len(self.handles)}, 2), got {q.shape}")
        if not np.all(np.isfinite(q)):
            raise MappingError("handle targets must be finite")
        return q


def arap_deform(vertices, triangles, handles) -> np.ndarray:
    """One-shot ARAP deformation.

    Parameters
    ----------
    vertices : (V, 2) float array_like
        Rest positions.
    triangles : (T, 3) int array_like
    handles : dict of int to (x, y)
        Target position of each handle vertex.

    Returns
    -------
    (V, 2) float ndarray

    Raises
    ------
    MappingError, DegenerateGeometryError
        See :class:`ArapDeformer`.
    """
    idx = [int(i) for i in handles]
    return ArapDeformer(vertices, triangles, idx)([handles[i] for i in handles])
