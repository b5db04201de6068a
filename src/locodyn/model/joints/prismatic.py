"""The prismatic joint: a translation q (m) along a constant unit axis a of the body frame;
S = (a, 0)."""

import numpy as np
from numba import njit

from locodyn.model.joints import euclidean
from locodyn.model.joints.euclidean import difference, integrate  # noqa: F401 — its integration rule
from locodyn.model.joints.kind import JointKind

CODE = 4


@njit(cache=True, inline="always")
def transform(axis, q, iq, R, p):
    """g_joint(q) = (1, a q)."""
    for r in range(3):
        p[r] = axis[r] * q[iq]
        for c in range(3):
            R[r, c] = 1.0 if r == c else 0.0


def _subspace(axis):
    S = np.zeros((6, 1))
    S[:3, 0] = axis
    return S


def _symbolic(axis, q, iq):
    import casadi as ca

    return ca.DM.eye(3), ca.DM(axis) * q[iq]


KIND = JointKind(CODE, "prismatic", 1, 1, False, _subspace, _symbolic, neutral=euclidean.neutral,
                 random=euclidean.random, urdf="prismatic", mjcf="slide", rate_unit="m")
