"""The spherical (ball) joint: a rotation of the body frame about the joint origin, q = a unit
quaternion (w, x, y, z) (4), v = ω (3, rad/s) the body's angular velocity relative to its
parent, in the body frame; S = (0, I₃) (6, 3). MJCF's ``ball`` joint (same quaternion order,
same rates); URDF has no such joint.

Its integration rule: q ⊕ ω dt = q ⊗ exp(ω dt) (normalised), the difference log(R₀ᵀ R₁); and
the chart the group integrator steps it in (:mod:`locodyn.sim.integrators`), as it steps the
base: within a step from q_n, q = q_n ⊗ exp(Θ) with Θ ∈ so(3) ≅ R³ the state's entries at the
joint's three rate indices, Θ̇ = dexp⁻¹_{−Θ} ω (:func:`exp_step`, :func:`dexp_inverse`). Its
coordinates are not Euclidean, so the parts of locodyn that treat the shape r as a vector of
Rⁿ (gaits, the connections, reduced dynamics) refuse a model with one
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


@njit(cache=True, inline="always")
def exp_step(q_n, iq, theta, i, q):
    """q[iq:iq+4] = q_n[iq:iq+4] ⊗ exp(Θ), normalised, for Θ = theta[i:i+3] (rad, the body frame
    at the step start), in scalars (no allocation); the chart of :mod:`locodyn.sim.integrators`
    (a continuous path from q_n: no sign flips)."""
    w0, w1, w2 = theta[i], theta[i + 1], theta[i + 2]
    # exp(Θ) = (cos(θ/2), sin(θ/2) Θ/θ), sin(θ/2)/θ = s_1(θ/2)/2
    half = 0.5 * np.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
    ea, k = np.cos(half), 0.5 * so3.trig_series(half, 1)
    eb, ec, ed = k * w0, k * w1, k * w2
    qa, qb, qc, qd = q_n[iq], q_n[iq + 1], q_n[iq + 2], q_n[iq + 3]
    # the Hamilton product q_n ⊗ exp(Θ)
    a = qa * ea - qb * eb - qc * ec - qd * ed
    b = qa * eb + qb * ea + qc * ed - qd * ec
    c = qa * ec - qb * ed + qc * ea + qd * eb
    d = qa * ed + qb * ec - qc * eb + qd * ea
    m = np.sqrt(a * a + b * b + c * c + d * d)
    q[iq], q[iq + 1], q[iq + 2], q[iq + 3] = a / m, b / m, c / m, d / m


@njit(cache=True, inline="always")
def dexp_inverse(theta, omega, i, out):
    """out[i:i+3] = Θ̇ = dexp⁻¹_{−Θ} ω (rad/s) for Θ = theta[i:i+3], ω = omega[i:i+3], in scalars:
    the chart's rate (:mod:`locodyn.sim.integrators`; the rotation block of
    :func:`locodyn.model.joints.free.dexp_inverse`).

    With x = −Θ: dexp⁻¹_x ω = ω − ½ x × ω + c x × (x × ω), c = (1 − (θ/2) cot(θ/2))/θ²
    (Iserles et al. 2000; Barfoot's J⁻¹), regular for |Θ| < 2π.
    """
    w0, w1, w2 = -theta[i], -theta[i + 1], -theta[i + 2]
    t2 = w0 * w0 + w1 * w1 + w2 * w2
    angle = np.sqrt(t2)
    if angle < so3.SMALL_ANGLE:
        # (1 − (θ/2) cot(θ/2))/θ² = 1/12 + θ²/720 + θ⁴/30240 + O(θ⁶)
        cj = 1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0
    else:
        half = 0.5 * angle
        cj = (1.0 - half * np.cos(half) / np.sin(half)) / t2
    o0, o1, o2 = omega[i], omega[i + 1], omega[i + 2]
    # x × ω and x × (x × ω)
    x0, x1, x2 = w1 * o2 - w2 * o1, w2 * o0 - w0 * o2, w0 * o1 - w1 * o0
    y0, y1, y2 = w1 * x2 - w2 * x1, w2 * x0 - w0 * x2, w0 * x1 - w1 * x0
    out[i], out[i + 1], out[i + 2] = o0 - 0.5 * x0 + cj * y0, o1 - 0.5 * x1 + cj * y1, o2 - 0.5 * x2 + cj * y2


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
