"""The revolute joint: a rotation q (rad) about a constant unit axis a of the body frame;
S = (0, a). (URDF continuous joints are revolute joints without limits.)"""

import numpy as np
from numba import njit

from locodyn.lie import so3
from locodyn.model.joints import euclidean
from locodyn.model.joints.euclidean import difference, integrate  # noqa: F401 — its integration rule
from locodyn.model.joints.kind import JointKind

CODE = 3


@njit(cache=True, inline="always")
def transform(axis, q, iq, R, p):
    """g_joint(q) = (Rodrigues' R = 1 + sin q a^ + (1 − cos q) a^², 0). The kinematics kernels
    write this case out in scalars themselves (``locodyn.algorithms.kinematics``)."""
    A = so3.axis_angle(axis, q[iq])
    for r in range(3):
        p[r] = 0.0
        for c in range(3):
            R[r, c] = A[r, c]


def _subspace(axis):
    S = np.zeros((6, 1))
    S[3:, 0] = axis
    return S


def _symbolic(axis, q, iq):
    import casadi as ca

    from locodyn.symbolic._spatial import axis_angle

    return axis_angle(axis, q[iq]), ca.DM.zeros(3, 1)


KIND = JointKind(CODE, "revolute", 1, 1, False, _subspace, _symbolic, neutral=euclidean.neutral,
                 random=euclidean.random, urdf="revolute", mjcf="hinge", rate_unit="rad")
