"""The free base: body 0 on SE(3), q = (p (3, m, world), unit quaternion (w, x, y, z) (4)),
v = (V, Ω) (6): the base twist in the base frame (m/s, rad/s).

Its integration rule lives here: :func:`integrate` / :func:`difference` (g ← g exp(η dt) and
log(g₀⁻¹ g₁), for :meth:`locodyn.Model.integrate` / ``difference``), and the pair the group
integrator steps with, :func:`exp_step` (g_n exp Θ) and :func:`dexp_inverse` (Θ̇ = dexp⁻¹_{−Θ} η,
:mod:`locodyn.sim.integrators`)."""

import numpy as np
from numba import njit

from locodyn.lie import se3, so3
from locodyn.model.joints.kind import JointKind

CODE = 1


@njit(cache=True, inline="always")
def transform(axis, q, iq, R, p):
    """g_joint(q) = (R of the quaternion q[iq+3:iq+7] (normalised here), p = q[iq:iq+3])."""
    A = so3.quat_to_matrix(q[iq + 3 : iq + 7])
    for r in range(3):
        p[r] = q[iq + r]
        for c in range(3):
            R[r, c] = A[r, c]


@njit(cache=True, inline="always")
def integrate(q, iq, v, iv, dt, out):
    """out[iq:iq+7] = g exp(η dt) for g = q[iq:iq+7], η = v[iv:iv+6] (s: dt)."""
    # p ← p + R J_l(Ω dt) V dt, quaternion ← quaternion ⊗ exp(Ω dt)
    R = so3.quat_to_matrix(q[iq + 3 : iq + 7])
    _, dp = se3.exp(v[iv : iv + 6] * dt)
    out[iq : iq + 3] = q[iq : iq + 3] + R @ dp
    quat = so3.quat_multiply(q[iq + 3 : iq + 7], so3.quat_exp(v[iv + 3 : iv + 6] * dt))
    out[iq + 3 : iq + 7] = quat / np.sqrt(np.sum(quat * quat))


@njit(cache=True, inline="always")
def difference(q0, q1, iq, iv, out):
    """out[iv:iv+6] = log(g₀⁻¹ g₁) on SE(3), the twist (base frame of g₀) from q0 to q1."""
    R0 = so3.quat_to_matrix(q0[iq + 3 : iq + 7])
    R1 = so3.quat_to_matrix(q1[iq + 3 : iq + 7])
    out[iv : iv + 6] = se3.log(R0.T @ R1, R0.T @ (q1[iq : iq + 3] - q0[iq : iq + 3]))


@njit(cache=True, inline="always")
def _cross(a0, a1, a2, b0, b1, b2):
    """a × b of two 3-vectors given by their components (a tuple: no allocation)."""
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(cache=True, inline="always")
def exp_step(q_n, theta, q):
    """q[:7] = g_n exp(Θ) for g_n = q_n[:7], Θ = theta[:6] (base frame at t_n), in scalars (no
    allocation): quaternion ← quat_n ⊗ exp(Θ_ω) (normalised; a continuous path, no sign flips),
    p ← p_n + R_n J_l(Θ_ω) Θ_v."""
    v0, v1, v2, w0, w1, w2 = theta[0], theta[1], theta[2], theta[3], theta[4], theta[5]
    angle = np.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
    # J_l(ω) v = v + s_2 ω × v + s_3 ω × (ω × v)
    s2, s3 = so3.trig_series(angle, 2), so3.trig_series(angle, 3)
    x0, x1, x2 = _cross(w0, w1, w2, v0, v1, v2)
    y0, y1, y2 = _cross(w0, w1, w2, x0, x1, x2)
    d0, d1, d2 = v0 + s2 * x0 + s3 * y0, v1 + s2 * x1 + s3 * y1, v2 + s2 * x2 + s3 * y2
    # R_n of the unit quaternion (a, b, c, d) = q_n[3:7] / |q_n[3:7]|
    qa, qb, qc, qd = q_n[3], q_n[4], q_n[5], q_n[6]
    n = np.sqrt(qa * qa + qb * qb + qc * qc + qd * qd)
    qa, qb, qc, qd = qa / n, qb / n, qc / n, qd / n
    # p = p_n + R_n d
    q[0] = q_n[0] + (1.0 - 2.0 * (qc * qc + qd * qd)) * d0 + 2.0 * (qb * qc - qa * qd) * d1 \
        + 2.0 * (qb * qd + qa * qc) * d2
    q[1] = q_n[1] + 2.0 * (qb * qc + qa * qd) * d0 + (1.0 - 2.0 * (qb * qb + qd * qd)) * d1 \
        + 2.0 * (qc * qd - qa * qb) * d2
    q[2] = q_n[2] + 2.0 * (qb * qd - qa * qc) * d0 + 2.0 * (qc * qd + qa * qb) * d1 \
        + (1.0 - 2.0 * (qb * qb + qc * qc)) * d2
    # quat = quat_n ⊗ (cos(θ/2), sin(θ/2) ω/θ), sin(θ/2)/θ = s_1(θ/2)/2
    half = 0.5 * angle
    ea, k = np.cos(half), 0.5 * so3.trig_series(half, 1)
    eb, ec, ed = k * w0, k * w1, k * w2
    a = q_n[3] * ea - q_n[4] * eb - q_n[5] * ec - q_n[6] * ed
    b = q_n[3] * eb + q_n[4] * ea + q_n[5] * ed - q_n[6] * ec
    c = q_n[3] * ec - q_n[4] * ed + q_n[5] * ea + q_n[6] * eb
    d = q_n[3] * ed + q_n[4] * ec - q_n[5] * eb + q_n[6] * ea
    m = np.sqrt(a * a + b * b + c * c + d * d)
    q[3], q[4], q[5], q[6] = a / m, b / m, c / m, d / m


@njit(cache=True, inline="always")
def _q_row(terms, c1, c2, c3, r):
    """Row r of Q z from the products (V z, WV z, VW z, WVW z, WWV z, VWW z, WVWW z, WWVW z)."""
    vz, wvz, vwz, wvwz, wwvz, vwwz, wvwwz, wwvwz = terms
    return (0.5 * vz[r] + c1 * (wvz[r] + vwz[r] + wvwz[r]) + c2 * (wwvz[r] + vwwz[r] - 3.0 * wvwz[r])
            + c3 * (wvwwz[r] + wwvwz[r]))


@njit(cache=True, inline="always")
def dexp_inverse(theta, eta, out):
    """out[:6] = Θ̇ = dexp⁻¹_{−Θ} η (:mod:`locodyn.sim.integrators`), in scalars.

    ξ = (v, ω) = −Θ: dexp⁻¹_ξ = [[J⁻¹, −J⁻¹ Q J⁻¹], [0, J⁻¹]] (:func:`locodyn.lie.se3.dexp_inverse`)
    with J⁻¹ x = x − ½ ω × x + c ω × (ω × x) and Q Barfoot's block (:func:`locodyn.lie.se3._q_matrix`).
    """
    v0, v1, v2, w0, w1, w2 = -theta[0], -theta[1], -theta[2], -theta[3], -theta[4], -theta[5]
    t2 = w0 * w0 + w1 * w1 + w2 * w2
    angle = np.sqrt(t2)
    if angle < so3.SMALL_ANGLE:
        # (1 − (θ/2) cot(θ/2))/θ² = 1/12 + θ²/720 + θ⁴/30240 + O(θ⁶)
        cj = 1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0
    else:
        half = 0.5 * angle
        cj = (1.0 - half * np.cos(half) / np.sin(half)) / t2
    # z = J⁻¹ η_ω
    x0, x1, x2 = _cross(w0, w1, w2, eta[3], eta[4], eta[5])
    y0, y1, y2 = _cross(w0, w1, w2, x0, x1, x2)
    z0, z1, z2 = eta[3] - 0.5 * x0 + cj * y0, eta[4] - 0.5 * x1 + cj * y1, eta[5] - 0.5 * x2 + cj * y2
    # y = Q z = ½ V z + c1 (WV + VW + WVW) z + c2 (WWV + VWW − 3 WVW) z + c3 (WVWW + WWVW) z
    s4 = so3.trig_series(angle, 4)
    c1, c2, c3 = so3.trig_series(angle, 3), s4, 0.5 * s4 - 1.5 * so3.trig_series(angle, 5)
    vz = _cross(v0, v1, v2, z0, z1, z2)
    wz = _cross(w0, w1, w2, z0, z1, z2)
    wvz = _cross(w0, w1, w2, vz[0], vz[1], vz[2])
    vwz = _cross(v0, v1, v2, wz[0], wz[1], wz[2])
    wvwz = _cross(w0, w1, w2, vwz[0], vwz[1], vwz[2])
    wwvz = _cross(w0, w1, w2, wvz[0], wvz[1], wvz[2])
    wwz = _cross(w0, w1, w2, wz[0], wz[1], wz[2])
    vwwz = _cross(v0, v1, v2, wwz[0], wwz[1], wwz[2])
    wvwwz = _cross(w0, w1, w2, vwwz[0], vwwz[1], vwwz[2])
    wwvwz = _cross(w0, w1, w2, wvwz[0], wvwz[1], wvwz[2])
    terms = (vz, wvz, vwz, wvwz, wwvz, vwwz, wvwwz, wwvwz)
    g0 = eta[0] - _q_row(terms, c1, c2, c3, 0)
    g1 = eta[1] - _q_row(terms, c1, c2, c3, 1)
    g2 = eta[2] - _q_row(terms, c1, c2, c3, 2)
    # out_v = J⁻¹ (η_v − Q z),  out_ω = z
    x0, x1, x2 = _cross(w0, w1, w2, g0, g1, g2)
    y0, y1, y2 = _cross(w0, w1, w2, x0, x1, x2)
    out[0], out[1], out[2] = g0 - 0.5 * x0 + cj * y0, g1 - 0.5 * x1 + cj * y1, g2 - 0.5 * x2 + cj * y2
    out[3], out[4], out[5] = z0, z1, z2


def _neutral():
    """The identity pose: origin, quaternion (1, 0, 0, 0)."""
    return np.array([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0])


def _random(rng, lower, upper):
    """Position uniform in [−1, 1]³ m, orientation uniform on SO(3) (a normalised Gaussian
    quaternion); ``lower``/``upper`` are unused (a base has no limits)."""
    q = np.empty(7)
    q[:3] = rng.uniform(-1.0, 1.0, 3)
    quat = rng.normal(size=4)
    q[3:7] = quat / np.linalg.norm(quat)
    return q


def _symbolic(axis, q, iq):
    from locodyn.symbolic._spatial import quat_to_matrix

    return quat_to_matrix(q[iq + 3 : iq + 7]), q[iq : iq + 3]


KIND = JointKind(CODE, "free", 7, 6, True, lambda axis: np.eye(6), _symbolic, neutral=_neutral, random=_random)
