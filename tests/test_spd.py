"""The small dense SPD helpers of the kernels (Cholesky factor, solve, inverse; n ≤ 6) against
NumPy's LAPACK, on random SPD matrices of every size the joints use."""

import numpy as np
import pytest
from numba import njit

from locodyn.algorithms._spatial import cholesky_into, cholesky_solve_in_place, spd_inverse_into

#: relative agreement with LAPACK on well-conditioned matrices (condition number below ~1e3)
RTOL = 1e-12


@njit
def _factor(A, n):
    L = np.zeros((6, 6))
    cholesky_into(A, n, L)
    return L


@njit
def _solve(A, n, b):
    L = np.zeros((6, 6))
    cholesky_into(A, n, L)
    x = b.copy()
    cholesky_solve_in_place(L, n, x)
    return x


def _spd(rng, n):
    """A random SPD matrix (6, 6) whose leading n × n block is the one used."""
    A = np.zeros((6, 6))
    B = rng.normal(size=(n, n))
    A[:n, :n] = B @ B.T + n * np.eye(n)
    return A


@pytest.mark.parametrize("n", [1, 2, 3, 6])
def test_cholesky_factor_solve_and_inverse_match_lapack(rng, n):
    A = _spd(rng, n)
    b = np.zeros(6)
    b[:n] = rng.normal(size=n)
    L = _factor(A, n)
    assert np.allclose(L[:n, :n], np.linalg.cholesky(A[:n, :n]), rtol=RTOL, atol=RTOL)
    x = _solve(A, n, b)
    assert np.allclose(x[:n], np.linalg.solve(A[:n, :n], b[:n]), rtol=RTOL, atol=RTOL)
    inv = np.zeros((6, 6))
    spd_inverse_into(A, n, inv, np.zeros((12, 6)))
    assert np.allclose(inv[:n, :n], np.linalg.inv(A[:n, :n]), rtol=RTOL, atol=RTOL)
