"""SO(3): rotations of R^3.

Every function is a Numba kernel (``njit(cache=True)``) on float64 arrays, so it can be
called from other kernels and from plain Python alike. Rotation matrices are (3, 3),
rotation vectors (axis * angle, rad) are (3,).
"""

import numpy as np
from numba import njit

#: Below this angle (rad) the series expansions replace the closed forms (the series are
#: kept to the θ⁴ term, so their truncation error is below 1e-16 there).
SMALL_ANGLE = 1e-2


@njit(cache=True)
def hat(w):
    """Skew matrix w^ (3, 3) such that w^ x = w × x, for w of shape (3,)."""
    out = np.zeros((3, 3))
    out[0, 1] = -w[2]
    out[0, 2] = w[1]
    out[1, 0] = w[2]
    out[1, 2] = -w[0]
    out[2, 0] = -w[1]
    out[2, 1] = w[0]
    return out


@njit(cache=True)
def vee(W):
    """Inverse of :func:`hat`: the (3,) vector of a (3, 3) skew matrix."""
    return np.array([W[2, 1], W[0, 2], W[1, 0]])


@njit(cache=True)
def cross(a, b):
    """Cross product a × b of two (3,) vectors."""
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


@njit(cache=True)
def axis_angle(axis, angle):
    """Rotation of ``angle`` rad about the unit ``axis`` (3,): Rodrigues' formula.

    R = I + sin(θ) a^ + (1 − cos θ) a^², valid for any θ when |a| = 1.
    """
    s = np.sin(angle)
    c1 = 1.0 - np.cos(angle)
    x, y, z = axis[0], axis[1], axis[2]
    R = np.empty((3, 3))
    R[0, 0] = 1.0 - c1 * (y * y + z * z)
    R[0, 1] = -s * z + c1 * x * y
    R[0, 2] = s * y + c1 * x * z
    R[1, 0] = s * z + c1 * x * y
    R[1, 1] = 1.0 - c1 * (x * x + z * z)
    R[1, 2] = -s * x + c1 * y * z
    R[2, 0] = -s * y + c1 * x * z
    R[2, 1] = s * x + c1 * y * z
    R[2, 2] = 1.0 - c1 * (x * x + y * y)
    return R


@njit(cache=True)
def exp(w):
    """Exponential map so(3) → SO(3) of a rotation vector w (3,) (rad)."""
    theta = np.sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
    if theta < 1e-12:
        # R = I + w^ up to O(θ²) < 1e-24
        return np.eye(3) + hat(w)
    return axis_angle(w / theta, theta)


@njit(cache=True)
def log(R):
    """Logarithm SO(3) → so(3): the rotation vector (3,) with angle in [0, π].

    Numerically safe near 0 (series) and near π (axis read from the symmetric part).
    """
    tr = R[0, 0] + R[1, 1] + R[2, 2]
    cos_theta = min(1.0, max(-1.0, 0.5 * (tr - 1.0)))
    skew = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    # skew = 2 sin θ a, so θ = atan2(|skew|/2, cos θ) (accurate away from π)
    sin_theta = 0.5 * np.sqrt(skew[0] ** 2 + skew[1] ** 2 + skew[2] ** 2)
    theta = np.arctan2(sin_theta, cos_theta)
    if theta < SMALL_ANGLE:
        # θ/(2 sin θ) = 1/2 + θ²/12 + 7θ⁴/720 + O(θ⁶)
        t2 = theta * theta
        return (0.5 + t2 / 12.0 + 7.0 * t2 * t2 / 720.0) * skew
    if np.pi - theta < 1e-4:
        # near π: R ≈ 2 a aᵀ − I; take the largest diagonal for the axis, sign from skew
        k = 0
        if R[1, 1] > R[k, k]:
            k = 1
        if R[2, 2] > R[k, k]:
            k = 2
        a = np.empty(3)
        # column k of (R + Rᵀ)/2 − cos θ I equals (1 − cos θ) a a_k
        for j in range(3):
            a[j] = 0.5 * (R[j, k] + R[k, j])
        a[k] = R[k, k] - cos_theta
        nrm = np.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])
        a /= nrm
        # sign: skew = 2 sin θ a
        if a[0] * skew[0] + a[1] * skew[1] + a[2] * skew[2] < 0.0:
            a = -a
        # refine θ from sin θ = |skew|/2 and cos θ for accuracy near π
        s = 0.5 * (a[0] * skew[0] + a[1] * skew[1] + a[2] * skew[2])
        theta = np.arctan2(s, cos_theta)
        return theta * a
    return (theta / (2.0 * np.sin(theta))) * skew


@njit(cache=True)
def left_jacobian(w):
    """Left Jacobian J_l(w) (3, 3) of SO(3): exp(w + δ) ≈ exp(J_l δ) exp(w).

    J_l = I + (1 − cos θ)/θ² w^ + (θ − sin θ)/θ³ w^².
    """
    theta2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2]
    theta = np.sqrt(theta2)
    W = hat(w)
    if theta < SMALL_ANGLE:
        b = 0.5 - theta2 / 24.0 + theta2 * theta2 / 720.0
        c = 1.0 / 6.0 - theta2 / 120.0 + theta2 * theta2 / 5040.0
    else:
        b = (1.0 - np.cos(theta)) / theta2
        c = (theta - np.sin(theta)) / (theta2 * theta)
    return np.eye(3) + b * W + c * (W @ W)


@njit(cache=True)
def left_jacobian_inverse(w):
    """Inverse of :func:`left_jacobian` (3, 3).

    J_l⁻¹ = I − w^/2 + (1/θ² − (1 + cos θ)/(2 θ sin θ)) w^².
    """
    theta2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2]
    theta = np.sqrt(theta2)
    W = hat(w)
    if theta < SMALL_ANGLE:
        c = 1.0 / 12.0 + theta2 / 720.0 + theta2 * theta2 / 30240.0
    else:
        c = 1.0 / theta2 - (1.0 + np.cos(theta)) / (2.0 * theta * np.sin(theta))
    return np.eye(3) - 0.5 * W + c * (W @ W)


@njit(cache=True)
def quat_to_matrix(quat):
    """Rotation matrix (3, 3) of a quaternion (w, x, y, z) (normalised here)."""
    n = np.sqrt(quat[0] ** 2 + quat[1] ** 2 + quat[2] ** 2 + quat[3] ** 2)
    w, x, y, z = quat[0] / n, quat[1] / n, quat[2] / n, quat[3] / n
    R = np.empty((3, 3))
    R[0, 0] = 1.0 - 2.0 * (y * y + z * z)
    R[0, 1] = 2.0 * (x * y - w * z)
    R[0, 2] = 2.0 * (x * z + w * y)
    R[1, 0] = 2.0 * (x * y + w * z)
    R[1, 1] = 1.0 - 2.0 * (x * x + z * z)
    R[1, 2] = 2.0 * (y * z - w * x)
    R[2, 0] = 2.0 * (x * z - w * y)
    R[2, 1] = 2.0 * (y * z + w * x)
    R[2, 2] = 1.0 - 2.0 * (x * x + y * y)
    return R


@njit(cache=True)
def matrix_to_quat(R):
    """Unit quaternion (w, x, y, z) with w ≥ 0 of a rotation matrix (3, 3) (Shepperd's method)."""
    q = np.empty(4)
    tr = R[0, 0] + R[1, 1] + R[2, 2]
    if tr > 0.0:
        s = 2.0 * np.sqrt(1.0 + tr)
        q[0] = 0.25 * s
        q[1] = (R[2, 1] - R[1, 2]) / s
        q[2] = (R[0, 2] - R[2, 0]) / s
        q[3] = (R[1, 0] - R[0, 1]) / s
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        s = 2.0 * np.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        q[0] = (R[2, 1] - R[1, 2]) / s
        q[1] = 0.25 * s
        q[2] = (R[0, 1] + R[1, 0]) / s
        q[3] = (R[0, 2] + R[2, 0]) / s
    elif R[1, 1] > R[2, 2]:
        s = 2.0 * np.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2])
        q[0] = (R[0, 2] - R[2, 0]) / s
        q[1] = (R[0, 1] + R[1, 0]) / s
        q[2] = 0.25 * s
        q[3] = (R[1, 2] + R[2, 1]) / s
    else:
        s = 2.0 * np.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1])
        q[0] = (R[1, 0] - R[0, 1]) / s
        q[1] = (R[0, 2] + R[2, 0]) / s
        q[2] = (R[1, 2] + R[2, 1]) / s
        q[3] = 0.25 * s
    if q[0] < 0.0:
        q = -q
    return q / np.sqrt(q[0] ** 2 + q[1] ** 2 + q[2] ** 2 + q[3] ** 2)


@njit(cache=True)
def rpy_to_matrix(roll, pitch, yaw):
    """URDF convention: R = Rz(yaw) · Ry(pitch) · Rx(roll) (fixed axes x, y, z), angles in rad."""
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    R = np.empty((3, 3))
    R[0, 0] = cy * cp
    R[0, 1] = cy * sp * sr - sy * cr
    R[0, 2] = cy * sp * cr + sy * sr
    R[1, 0] = sy * cp
    R[1, 1] = sy * sp * sr + cy * cr
    R[1, 2] = sy * sp * cr - cy * sr
    R[2, 0] = -sp
    R[2, 1] = cp * sr
    R[2, 2] = cp * cr
    return R


@njit(cache=True)
def quat_multiply(a, b):
    """Hamilton product a ⊗ b of quaternions (w, x, y, z) (4,)."""
    return np.array(
        [
            a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
            a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
            a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
            a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
        ]
    )


@njit(cache=True)
def quat_exp(w):
    """Unit quaternion (w, x, y, z) of the rotation vector w (3,): (cos θ/2, sin(θ/2) w/θ)."""
    theta = np.sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
    half = 0.5 * theta
    # sin(θ/2)/θ = 1/2 − θ²/48 + θ⁴/3840 − …
    if theta < SMALL_ANGLE:
        k = 0.5 - theta * theta / 48.0 + theta**4 / 3840.0
    else:
        k = np.sin(half) / theta
    return np.array([np.cos(half), k * w[0], k * w[1], k * w[2]])
