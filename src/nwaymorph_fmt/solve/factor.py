"""One sparse factorisation of a symmetric positive definite matrix, reused for many solves.

Backends, chosen by :data:`BACKEND` (``"auto"``: cholespy when it imports, else SuperLU):

``cholespy``
    A sparse Cholesky factorisation (BSD licence, self-contained manylinux wheels, no
    SuiteSparse). Measured here 2.4-3.2x faster per solve than SuperLU at 10k-100k unknowns
    (see docs/solver.md), which is what the 100k-triangle frame-rate target needs.
``splu``
    scipy's SuperLU told that the matrix is symmetric (minimum-degree ordering on
    ``A + A^T``, diagonal pivots): pure scipy, 1.5-2x faster per solve than SuperLU's
    defaults (``../shared/notes/algorithms.md`` §6).

scikit-sparse (CHOLMOD) is not used: it has no wheels and needs SuiteSparse headers from the
system package manager (and 0.5 does not build against Debian 12's SuiteSparse 5.12).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..errors import SolverError

__all__ = ["SpdFactor", "BACKEND", "available_backends"]

BACKEND = "auto"


def available_backends() -> list[str]:
    """Backends usable here, fastest first."""
    out = []
    try:
        import cholespy  # noqa: F401

        out.append("cholespy")
    except ImportError:  # pragma: no cover - cholespy is a dependency
        pass
    return out + ["splu"]


class SpdFactor:
    """A prefactored sparse SPD matrix.

    Parameters
    ----------
    matrix : (n, n) scipy.sparse matrix
        Symmetric positive definite.
    what : str
        Names the system in error messages.
    backend : {"auto", "cholespy", "splu"}, optional
        Default :data:`BACKEND`.

    Raises
    ------
    SolverError
        If the matrix has a non-positive diagonal entry, or solving a probe system shows it
        singular. (A matrix that is singular only by rounding may pass: callers make their
        systems SPD by construction, e.g. pinned vertices and connected meshes.)
    """

    def __init__(self, matrix, *, what="system", backend=None):
        K = sp.csc_matrix(matrix, dtype=np.float64)
        K.sum_duplicates()
        K.sort_indices()
        self.shape = K.shape
        backend = backend or BACKEND
        if backend == "auto":
            backend = available_backends()[0]
        self.backend = backend
        if K.shape[0] == 0 or np.any(K.diagonal() <= 0):
            raise SolverError(f"{what}: the matrix is not positive definite (empty or non-positive diagonal)")
        if backend == "cholespy":
            self._init_cholespy(K, what)
        elif backend == "splu":
            self._init_splu(K, what)
        else:
            raise SolverError(f"unknown sparse solver backend {backend!r} ({', '.join(available_backends())})")
        self._probe(K, what)

    def _probe(self, K, what):
        # a (numerically) singular matrix can factor without complaint; solving for a known
        # random vector exposes it: the null-space component comes back arbitrary
        r = np.random.default_rng(12345).uniform(0.5, 1.5, K.shape[0])
        x = self.solve(K @ r)
        if not np.all(np.isfinite(x)) or np.max(np.abs(x - r)) > 1e-4:
            raise SolverError(f"{what}: the matrix is singular or not positive definite")

    def _init_splu(self, K, what):
        try:
            self._lu = spla.splu(
                K, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                options={"SymmetricMode": True},
            )
        except RuntimeError as err:  # "Factor is exactly singular"
            raise SolverError(f"{what}: the matrix is singular ({err})") from None

    def _init_cholespy(self, K, what):
        from cholespy import CholeskySolverD, MatrixType

        # cholespy does not report a failed factorisation; see _probe
        try:
            self._chol = CholeskySolverD(K.shape[0], K.indptr.astype(np.int32), K.indices.astype(np.int32),
                                         np.ascontiguousarray(K.data), MatrixType.CSC)
        except (ValueError, RuntimeError) as err:  # "Matrix is not positive definite!"
            raise SolverError(f"{what}: {err}") from None

    def solve(self, rhs) -> np.ndarray:
        """Solve ``K x = rhs``.

        Parameters
        ----------
        rhs : (n,) or (n, k) float ndarray
            One or several right-hand sides (several share the same triangular sweeps).

        Returns
        -------
        ndarray, same shape as ``rhs``
        """
        b = np.ascontiguousarray(rhs, dtype=np.float64)
        if self.backend == "splu":
            return self._lu.solve(b)
        x = np.empty_like(b)
        self._chol.solve(b, x)
        return x
