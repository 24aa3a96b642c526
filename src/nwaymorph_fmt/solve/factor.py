"""One sparse factorisation of a symmetric positive definite matrix, reused for many solves.

The default backend is scipy's SuperLU told that the matrix is symmetric (minimum-degree
ordering on ``A + A^T``, diagonal pivots): pure scipy, and in the measurements of
``../shared/notes/algorithms.md`` §6 1.5-2x faster per solve than SuperLU's defaults.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..errors import SolverError

__all__ = ["SpdFactor"]


class SpdFactor:
    """A prefactored sparse SPD matrix.

    Parameters
    ----------
    matrix : (n, n) scipy.sparse matrix
        Symmetric positive definite.
    what : str
        Names the system in error messages.

    Raises
    ------
    SolverError
        If the matrix is singular (the factorisation breaks down).
    """

    def __init__(self, matrix, *, what="system"):
        K = sp.csc_matrix(matrix, dtype=np.float64)
        self.shape = K.shape
        try:
            self._lu = spla.splu(
                K, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                options={"SymmetricMode": True},
            )
        except RuntimeError as err:  # "Factor is exactly singular"
            raise SolverError(f"{what}: the matrix is singular ({err})") from None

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
        return self._lu.solve(np.asarray(rhs, dtype=np.float64))
