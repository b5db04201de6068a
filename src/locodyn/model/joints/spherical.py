"""The spherical (ball) joint: a rotation of the body frame about the joint origin, q = a unit
quaternion (w, x, y, z) (4), v = ω (3, rad/s) the body's angular velocity relative to its
parent, in the body frame; S = (0, I₃) (6, 3). MJCF's ``ball`` joint (same quaternion order,
same rates); URDF has no such joint.

Its integration rule: q ⊕ ω dt = q ⊗ exp(ω dt) (normalised), the difference log(R₀ᵀ R₁). Its
coordinates are not Euclidean, so the parts of locodyn that treat the shape r as a vector of
Rⁿ (the group integrator, gaits, the connections) refuse a model with one
(:func:`locodyn.model.joints.require_euclidean_shape`)."""

import numpy as np
from numba import njit

from locodyn.lie import so3
from locodyn.model.joints.kind import JointKind

CODE = 5


@njit(cache=True, inline="always")
def transform(axis, q, iq, R, p):
    """g_joint(q) = (R of the quaternion q[iq:iq+4] (normalised here), 0); ``axis`` unused."""
    A = so3.quat_to_matrix(q[iq : iq + 4])
    for r in range(3):
        p[r] = 0.0
        for c in range(3):
            R[r, c] = A[r, c]


@njit(cache=True, inline="always")
def integrate(q, iq, v, iv, dt, out):
    """out[iq:iq+4] = q ⊗ exp(ω dt), normalised, for ω = v[iv:iv+3] (rad/s) and dt (s)."""
    quat = so3.quat_multiply(q[iq : iq + 4], so3.quat_exp(v[iv : iv + 3] * dt))
    out[iq : iq + 4] = quat / np.sqrt(np.sum(quat * quat))


@njit(cache=True, inline="always")
def difference(q0, q1, iq, iv, out):
    """out[iv:iv+3] = log(R₀ᵀ R₁) (rad), the body-frame rotation vector from q0 to q1."""
    R0 = so3.quat_to_matrix(q0[iq : iq + 4])
    R1 = so3.quat_to_matrix(q1[iq : iq + 4])
    out[iv : iv + 3] = so3.log(R0.T @ R1)


def _subspace(axis):
    """(ωx, ωy, ωz) in the body frame: the angular rows."""
    S = np.zeros((6, 3))
    S[3, 0] = S[4, 1] = S[5, 2] = 1.0
    return S


def _neutral():
    """The identity rotation (1, 0, 0, 0)."""
    return np.array([1.0, 0.0, 0.0, 0.0])


def _random(rng, lower, upper):
    """A rotation uniform on SO(3) (a normalised Gaussian quaternion); a ball joint has no
    limits here (``lower``/``upper`` unused)."""
    quat = rng.normal(size=4)
    return quat / np.linalg.norm(quat)


def _symbolic(axis, q, iq):
    import casadi as ca

    from locodyn.symbolic._spatial import quat_to_matrix

    return quat_to_matrix(q[iq : iq + 4]), ca.DM.zeros(3, 1)


KIND = JointKind(CODE, "spherical", 4, 3, False, _subspace, _symbolic, neutral=_neutral, random=_random,
                 mjcf="ball", rate_unit="rad")
