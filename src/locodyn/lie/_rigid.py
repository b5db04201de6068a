"""Group operations shared by SE(2) and SE(3): a pose g = (R (d, d), p (d,)), d = 2 or 3.

The formulas do not depend on the dimension; :mod:`locodyn.lie.se2` and :mod:`locodyn.lie.se3`
re-export them.
"""

import numpy as np
from numba import njit


@njit(cache=True)
def compose(R_ab, p_ab, R_bc, p_bc):
    """g_ac = g_ab · g_bc, returned as (R_ac (d, d), p_ac (d,))."""
    return R_ab @ R_bc, p_ab + R_ab @ p_bc


@njit(cache=True)
def inverse(R, p):
    """g⁻¹ = (Rᵀ, −Rᵀ p), as (R (d, d), p (d,))."""
    Rt = R.T.copy()
    return Rt, -(Rt @ p)


@njit(cache=True)
def act(R, p, x):
    """Action on a point x (d,) (m): g · x = R x + p."""
    return R @ x + p


@njit(cache=True)
def to_homogeneous(R, p):
    """The (d + 1, d + 1) homogeneous matrix [[R, p], [0, 1]] of g."""
    d = R.shape[0]
    H = np.eye(d + 1)
    H[:d, :d] = R
    H[:d, d] = p
    return H
