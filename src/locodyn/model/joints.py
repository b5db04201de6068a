"""Joint types: their configuration spaces, motion subspaces and transforms.

Each body i is attached to its parent by one joint. The base (body 0) is attached to the
world by a FREE (SE(3)), PLANAR (SE(2) in the world x–y plane) or FIXED_BASE joint; every
other body by a REVOLUTE or PRISMATIC joint (URDF fixed joints are merged away, URDF
continuous joints are revolute).

The body frame is the joint frame after the motion: g_parent,i = placement_i · g_joint(q_i),
and the motion subspace S_i (6, nv_i) is constant in the body frame (velocity ν_J = S_i q̇_i,
ordered (linear, angular)). Joint transforms and subspaces are Numba kernels.
"""

import numpy as np
from numba import njit

from locodyn.lie import so3

FIXED_BASE = 0
FREE = 1
PLANAR = 2
REVOLUTE = 3
PRISMATIC = 4

#: name → (type code, nq, nv)
JOINT_TYPES = {
    "fixed_base": (FIXED_BASE, 0, 0),
    "free": (FREE, 7, 6),
    "planar": (PLANAR, 3, 3),
    "revolute": (REVOLUTE, 1, 1),
    "prismatic": (PRISMATIC, 1, 1),
}
BASE_TYPES = {"fixed": "fixed_base", "free": "free", "planar": "planar"}


def motion_subspace(jtype, axis):
    """S (6, nv) of a joint in its body frame, for ``jtype`` a code of this module."""
    axis = np.asarray(axis, dtype=np.float64)
    if jtype == FIXED_BASE:
        return np.zeros((6, 0))
    if jtype == FREE:
        return np.eye(6)
    if jtype == PLANAR:
        S = np.zeros((6, 3))
        S[0, 0] = S[1, 1] = S[5, 2] = 1.0  # (vx, vy, ωz) in the body frame
        return S
    S = np.zeros((6, 1))
    if jtype == REVOLUTE:
        S[3:, 0] = axis
    elif jtype == PRISMATIC:
        S[:3, 0] = axis
    else:
        raise ValueError(f"unknown joint type code {jtype}")
    return S


@njit(cache=True, inline="always")
def _copy_rotation(A, R):
    """R (3, 3) ← A (3, 3)."""
    for r in range(3):
        for c in range(3):
            R[r, c] = A[r, c]


@njit(cache=True, inline="always")
def joint_transform(jtype, axis, q, iq, R, p):
    """Write g_joint(q) = (R (3, 3), p (3,)), the body frame in its joint frame, into R and p.

    FREE reads q[iq:iq+7] = (p, quaternion w x y z, normalised here); PLANAR q[iq:iq+3] =
    (x, y, θ); REVOLUTE / PRISMATIC q[iq] (rad / m) along the unit ``axis`` (3,).
    """
    # element by element, never R[:, :] = …: an array assignment compiles Numba's shape-mismatch
    # error message (about 4 s of first-run compile time for the kernels that inline this one)
    p[0] = p[1] = p[2] = 0.0
    if jtype == REVOLUTE:
        # Rodrigues (the kinematics kernels write this case out in scalars themselves)
        _copy_rotation(so3.axis_angle(axis, q[iq]), R)
        return
    for r in range(3):
        for c in range(3):
            R[r, c] = 1.0 if r == c else 0.0
    if jtype == PRISMATIC:
        for r in range(3):
            p[r] = axis[r] * q[iq]
    elif jtype == FREE:
        _copy_rotation(so3.quat_to_matrix(q[iq + 3 : iq + 7]), R)
        for r in range(3):
            p[r] = q[iq + r]
    elif jtype == PLANAR:
        c, s = np.cos(q[iq + 2]), np.sin(q[iq + 2])
        R[0, 0] = c
        R[0, 1] = -s
        R[1, 0] = s
        R[1, 1] = c
        p[0] = q[iq]
        p[1] = q[iq + 1]
