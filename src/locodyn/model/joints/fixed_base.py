"""The fixed base: body 0 welded to the world, no coordinate (its integration rule does nothing)."""

import numpy as np
from numba import njit

from locodyn.model.joints.kind import JointKind

CODE = 0


@njit(cache=True, inline="always")
def transform(axis, q, iq, R, p):
    """g_joint = identity: R ← 1 (3, 3), p ← 0 (3,)."""
    for r in range(3):
        p[r] = 0.0
        for c in range(3):
            R[r, c] = 1.0 if r == c else 0.0


def _symbolic(axis, q, iq):
    import casadi as ca

    return ca.DM.eye(3), ca.DM.zeros(3, 1)


KIND = JointKind(CODE, "fixed_base", 0, 0, True, lambda axis: np.zeros((6, 0)), _symbolic,
                 neutral=lambda: np.zeros(0), random=lambda rng, lower, upper: np.zeros(0))
