"""The prefactored least-squares vertex solve of rigid interpolation (paper §4.2, Alexa 2000).

Given per-triangle target maps ``A(τ)`` (2×2), find vertices ``V`` minimising
``Σ_τ area_τ ‖J_τ(V) − A(τ)‖²_F`` where ``J_τ`` is the Jacobian of the map from the reference
triangle to the solved one. Each coordinate row of ``J`` is the P1 gradient of that
coordinate, so with the gradient operator ``G`` (2T×V) and area weights ``W`` the normal
equations are ``(Gᵀ W G) x = Gᵀ W a_x`` and the same matrix for ``y``: it depends on the
reference mesh only and is factored once. The energy does not see translations, so vertex 0
is pinned at the origin (making the matrix SPD) and the result is translated afterwards so
that its area-weighted centroid lands where the caller asks.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..errors import DegenerateGeometryError, IncompatibleTriangulationError
from .factor import SpdFactor
from .operators import check_positive_areas, gradient_operator

__all__ = ["RigidSolver", "rotation_shear_targets", "solve_rigid"]


def rotation_shear_targets(angles, shears) -> np.ndarray:
    """Target maps ``A = R(α) S`` from angles and symmetric shears.

    Parameters
    ----------
    angles : (T,) or (T, F) float ndarray
        Rotation angle per triangle (and frame).
    shears : (3, T) or (3, T, F) float ndarray
        ``(S00, S01, S11)`` per triangle (and frame).

    Returns
    -------
    (4, T) or (4, T, F) float ndarray
        ``(A00, A01, A10, A11)``.
    """
    c, s = np.cos(angles), np.sin(angles)
    s00, s01, s11 = shears[0], shears[1], shears[2]
    return np.stack([c * s00 - s * s01, c * s01 - s * s11, s * s00 + c * s01, s * s01 + c * s11])


class RigidSolver:
    """Factor the rigid-interpolation system of one mesh once; solve many frames.

    Parameters
    ----------
    reference : (V, 2) float array_like
        Reference-pose vertices (the rest shape every target map starts from).
    triangles : (T, 3) int array_like
        Positively oriented, non-degenerate in ``reference``.

    Raises
    ------
    DegenerateGeometryError
        If the reference has inverted, zero-area or non-finite triangles.
    IncompatibleTriangulationError
        If triangle indices are out of range.

    Attributes
    ----------
    areas : (T,) float ndarray
        Reference triangle areas.
    centroid_weights : (V,) float ndarray
        ``m`` with ``m @ V`` = area-weighted centroid of a mesh ``V`` (reference areas, so the
        centroid is linear in the vertices and each pose's centroid is reproduced exactly).
    """

    def __init__(self, reference, triangles):
        ref = np.asarray(reference, dtype=np.float64).reshape(-1, 2)
        tri = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
        V = len(ref)
        if len(tri) == 0 or tri.min() < 0 or tri.max() >= V:
            raise IncompatibleTriangulationError(
                f"triangle indices must be in [0, {V}) and there must be at least one triangle")
        self.areas = check_positive_areas(ref, tri, what="reference pose")
        self.reference = ref
        self.triangles = tri
        self.vertex_count = V
        G = gradient_operator(ref, tri)
        W = sp.diags(np.concatenate([self.areas, self.areas]))
        GtW = (G.T @ W).tocsr()
        K = (GtW @ G).tocsc()
        self._check_connected(K)
        # pin vertex 0: drop its row and column (SPD on a connected mesh)
        self._rhs_op = GtW[1:].tocsr()  # (V-1, 2T): gradient targets -> right-hand side
        self._factor = SpdFactor(K[1:, 1:], what="rigid interpolation system")
        m = np.zeros(V)
        np.add.at(m, tri.reshape(-1), np.repeat(self.areas / 3.0, 3))
        self.centroid_weights = m / m.sum()

    def _check_connected(self, K):
        # an unconnected vertex (in no triangle) or a second component makes K_ff singular;
        # say so plainly instead of letting the factorisation fail
        from scipy.sparse.csgraph import connected_components

        n, _ = connected_components(K, directed=False)
        if n != 1:
            raise DegenerateGeometryError(
                f"the mesh has {n} connected pieces (or unused vertices); a part must be one "
                "connected mesh")

    def solve(self, targets, centroids) -> np.ndarray:
        """Vertices realising per-triangle target maps as closely as possible.

        Parameters
        ----------
        targets : (4, T) or (4, T, F) float ndarray
            ``(A00, A01, A10, A11)`` per triangle (and frame), see
            :func:`rotation_shear_targets`.
        centroids : (2,) or (F, 2) float ndarray
            Where each frame's area-weighted centroid goes.

        Returns
        -------
        (V, 2) or (F, V, 2) float ndarray
        """
        single = targets.ndim == 2
        if single:
            targets = targets[:, :, None]
        T, F = targets.shape[1:]
        g = np.empty((2 * T, 2 * F))
        # gradient targets of x are (A00, A01), of y (A10, A11): columns [x frames | y frames]
        g[:T, :F], g[T:, :F], g[:T, F:], g[T:, F:] = targets
        return self._finish(g, centroids, single)

    def solve_blend(self, angles, shears, centroids, out=None) -> np.ndarray:
        """Like :meth:`solve` with targets ``R(α) S`` built in place (the per-frame fast path).

        Parameters
        ----------
        angles : (T, F) float ndarray
        shears : (3, T, F) float ndarray
            ``(S00, S01, S11)``.
        centroids : (F, 2) float ndarray
        out : (F, V, 2) float ndarray, optional
            Written in place (a slice of a larger batch, say) and returned.

        Returns
        -------
        (F, V, 2) float ndarray
        """
        T, F = angles.shape
        c, s = np.cos(angles), np.sin(angles)
        s00, s01, s11 = shears
        g = np.empty((2 * T, 2 * F))
        tmp = np.empty((T, F))
        # A = R(α) S: A00 = c s00 - s s01, A01 = c s01 - s s11, A10 = s s00 + c s01,
        # A11 = s s01 + c s11, written straight into the right-hand-side layout
        np.multiply(c, s00, out=g[:T, :F]); np.multiply(s, s01, out=tmp); g[:T, :F] -= tmp  # noqa: E702
        np.multiply(c, s01, out=g[T:, :F]); np.multiply(s, s11, out=tmp); g[T:, :F] -= tmp  # noqa: E702
        np.multiply(s, s00, out=g[:T, F:]); np.multiply(c, s01, out=tmp); g[:T, F:] += tmp  # noqa: E702
        np.multiply(s, s01, out=g[T:, F:]); np.multiply(c, s11, out=tmp); g[T:, F:] += tmp  # noqa: E702
        return self._finish(g, centroids, False, out)

    def _finish(self, g, centroids, single, out=None):
        F = g.shape[1] // 2
        sol = self._factor.solve(self._rhs_op @ g)  # (V-1, 2F): columns [x frames | y frames]
        # translation: vertex 0 sits at the origin, so the centroid is m[1:] @ sol
        shift = np.asarray(centroids, dtype=np.float64).reshape(F, 2) - (self.centroid_weights[1:] @ sol).reshape(2, F).T
        if out is None:
            out = np.empty((F, self.vertex_count, 2))
        out[:, 0] = shift
        np.add(sol.reshape(-1, 2, F).transpose(2, 0, 1), shift[:, None, :], out=out[:, 1:])
        return out[0] if single else out


def solve_rigid(reference, triangles, targets, centroid) -> np.ndarray:
    """One-shot :class:`RigidSolver` (factor and solve one frame).

    Parameters
    ----------
    reference : (V, 2) float array_like
    triangles : (T, 3) int array_like
    targets : (4, T) float ndarray
    centroid : (2,) float array_like

    Returns
    -------
    (V, 2) float ndarray
    """
    return RigidSolver(reference, triangles).solve(np.asarray(targets, dtype=np.float64), centroid)
