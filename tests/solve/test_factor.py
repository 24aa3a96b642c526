"""The SPD factorisation backends agree and refuse singular systems."""

import numpy as np
import pytest
import scipy.sparse as sp

from nwaymorph_fmt.errors import SolverError
from nwaymorph_fmt.solve.factor import SpdFactor, available_backends
from nwaymorph_fmt.solve.operators import gradient_operator

from .meshes import blob


def _laplacian():
    v, t = blob(400)
    G = gradient_operator(v, t)
    return (G.T @ G).tocsc()[1:, 1:]


@pytest.mark.parametrize("backend", ["cholespy", "splu"])
def test_backends_solve_multi_rhs(backend):
    assert backend in available_backends()
    K = _laplacian()
    b = np.random.default_rng(1).normal(size=(K.shape[0], 5))
    f = SpdFactor(K, backend=backend)
    x = f.solve(b)
    assert np.max(np.abs(K @ x - b)) < 1e-8
    assert np.allclose(f.solve(b[:, 0]), x[:, 0])


@pytest.mark.parametrize("backend", ["cholespy", "splu"])
def test_singular_or_indefinite_matrix_is_refused(backend):
    K = _laplacian().tolil()
    K[3, :] = 0.0
    K[:, 3] = 0.0  # an unknown no equation sees
    with pytest.raises(SolverError):
        SpdFactor(K, backend=backend)
    with pytest.raises(SolverError):
        SpdFactor(sp.diags([1.0, -2.0, 3.0]), backend=backend)
    # structurally regular but singular: a rank-deficient 2x2 block
    with pytest.raises(SolverError):
        SpdFactor(sp.csc_matrix(np.array([[1.0, 1.0], [1.0, 1.0]])), backend=backend)


def test_unknown_backend():
    with pytest.raises(SolverError):
        SpdFactor(sp.identity(3), backend="magic")
