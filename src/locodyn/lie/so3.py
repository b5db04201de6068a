"""SO(3): rotations of R^3.

Every function is a Numba kernel (``njit(cache=True)``) on float64 arrays, so it can be
called from other kernels and from plain Python alike. Rotation matrices are (3, 3),
rotation vectors (axis * angle, rad) are (3,).
"""

import numpy as np
from numba import njit

#: Below this angle (rad) the series of J_l⁻¹ (kept to the θ⁴ term, truncation error
#: below 1e-18 relative) replaces its closed form, which is 0/0 at θ = 0.
SMALL_ANGLE = 1e-2

#: Below this angle (rad) :func:`trig_series` sums its Taylor series (``SERIES_TERMS`` terms,
#: truncation error below 1e-17 relative) instead of a closed form that cancels (θ − sin θ …).
SERIES_ANGLE = 2.0
SERIES_TERMS = 14

#: Above this angle (rad) :func:`log` reads the axis from the symmetric part of R: the
#: antisymmetric part, 2 sin θ a, loses the axis as θ → π (relative error ε / sin θ).
LOG_SYMMETRIC_ANGLE = 0.5 * np.pi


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
def trig_series(theta, m):
    """s_m(θ) = Σ_{n≥0} (−θ²)ⁿ / (2n + m)!, for m in 1..5 and any θ (rad), to a few ulp.

    s_1 = sin θ / θ,  s_2 = (1 − cos θ) / θ²,  s_3 = (θ − sin θ) / θ³,
    s_4 = (cos θ − 1 + θ²/2) / θ⁴,  s_5 = (sin θ − θ + θ³/6) / θ⁵:
    the coefficients of exp and of its tangent maps on SO(3), SE(3) and SE(2)
    (e.g. J_l = I + s_2 w^ + s_3 w^²). Even in θ.
    """
    t2 = theta * theta
    if abs(theta) < SERIES_ANGLE:
        # Σ (−θ²)ⁿ/(2n+m)!, each term from the previous one
        fact = 1.0
        for k in range(2, m + 1):
            fact *= k
        term = 1.0 / fact
        total = term
        for n in range(1, SERIES_TERMS):
            term *= -t2 / ((2 * n + m - 1) * (2 * n + m))
            total += term
        return total
    # s_1 exactly, s_2 = 2 sin²(θ/2)/θ² (no cancellation), then s_{m+2} = (1/m! − s_m)/θ²
    if m % 2 == 1:
        s, inv_fact, k = np.sin(theta) / theta, 1.0, 1
    else:
        h = np.sin(0.5 * theta)
        s, inv_fact, k = 2.0 * h * h / t2, 0.5, 2
    while k < m:
        s = (inv_fact - s) / t2
        inv_fact /= (k + 1) * (k + 2)
        k += 2
    return s


@njit(cache=True)
def axis_angle(axis, angle):
    """Rotation of ``angle`` rad about the unit ``axis`` (3,): Rodrigues' formula.

    R = I + sin(θ) a^ + (1 − cos θ) a^², valid for any θ when |a| = 1.
    """
    s = np.sin(angle)
    # 1 − cos θ = 2 sin²(θ/2), without the cancellation at small θ
    h = np.sin(0.5 * angle)
    c1 = 2.0 * h * h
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

    Accurate to a few ulp for every angle: near 0 through θ/sin θ = 1/s_1(θ), above
    ``LOG_SYMMETRIC_ANGLE`` with the axis read from the symmetric part of R. At θ = π
    exactly both ±π a are logarithms; the sign is then the one of the rounding in R.
    """
    tr = R[0, 0] + R[1, 1] + R[2, 2]
    cos_theta = min(1.0, max(-1.0, 0.5 * (tr - 1.0)))
    skew = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    # skew = 2 sin θ a, so θ = atan2(|skew|/2, cos θ) (accurate away from π)
    sin_theta = 0.5 * np.sqrt(skew[0] ** 2 + skew[1] ** 2 + skew[2] ** 2)
    theta = np.arctan2(sin_theta, cos_theta)
    if theta > LOG_SYMMETRIC_ANGLE:
        # (R + Rᵀ)/2 = cos θ I + (1 − cos θ) a aᵀ: axis from the largest diagonal, sign from skew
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
        # θ from sin θ = a · skew / 2 and cos θ, accurate up to π
        s = 0.5 * (a[0] * skew[0] + a[1] * skew[1] + a[2] * skew[2])
        theta = np.arctan2(s, cos_theta)
        return theta * a
    # w = θ a = θ/(2 sin θ) skew
    return (0.5 / trig_series(theta, 1)) * skew


@njit(cache=True)
def left_jacobian(w):
    """Left Jacobian J_l(w) (3, 3) of SO(3): exp(w + δ) ≈ exp(J_l δ) exp(w).

    J_l = I + (1 − cos θ)/θ² w^ + (θ − sin θ)/θ³ w^².
    """
    theta = np.sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
    W = hat(w)
    # J_l = Σ (w^)ᵏ/(k+1)! = I + s_2(θ) w^ + s_3(θ) w^²
    return np.eye(3) + trig_series(theta, 2) * W + trig_series(theta, 3) * (W @ W)


@njit(cache=True)
def left_jacobian_inverse(w):
    """Inverse of :func:`left_jacobian` (3, 3).

    J_l⁻¹ = I − w^/2 + (1 − (θ/2) cot(θ/2))/θ² w^², for θ = |w| < 2π.
    """
    theta2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2]
    theta = np.sqrt(theta2)
    W = hat(w)
    if theta < SMALL_ANGLE:
        # (1 − (θ/2) cot(θ/2))/θ² = 1/12 + θ²/720 + θ⁴/30240 + O(θ⁶)
        c = 1.0 / 12.0 + theta2 / 720.0 + theta2 * theta2 / 30240.0
    else:
        # cot(θ/2) from the half angle: (1 + cos θ)/sin θ loses its digits as θ → π
        half = 0.5 * theta
        c = (1.0 - half * np.cos(half) / np.sin(half)) / theta2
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
    # sin(θ/2)/θ = s_1(θ/2)/2
    k = 0.5 * trig_series(half, 1)
    return np.array([np.cos(half), k * w[0], k * w[1], k * w[2]])
