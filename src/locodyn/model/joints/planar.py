"""The planar base: body 0 on SE(2) in the world x–y plane, q = (x, y (m), θ (rad)), v = (Vx,
Vy, Ω) in the base frame.

Its integration rule lives here: :func:`integrate` / :func:`difference` (g ← g exp(η dt) and
log(g₀⁻¹ g₁) on SE(2)), and the group integrator's pair :func:`exp_step` and
:func:`dexp_inverse` (:mod:`locodyn.sim.integrators`)."""

import numpy as np
from numba import njit

from locodyn.lie import se2, so3
from locodyn.model.joints.kind import JointKind

CODE = 2


@njit(cache=True, inline="always")
def transform(axis, q, iq, R, p):
    """g_joint(q) = (R_z(θ), (x, y, 0)) for q[iq:iq+3] = (x, y, θ)."""
    c, s = np.cos(q[iq + 2]), np.sin(q[iq + 2])
    for r in range(3):
        for k in range(3):
            R[r, k] = 1.0 if r == k else 0.0
    R[0, 0] = c
    R[0, 1] = -s
    R[1, 0] = s
    R[1, 1] = c
    p[0] = q[iq]
    p[1] = q[iq + 1]
    p[2] = 0.0


@njit(cache=True, inline="always")
def integrate(q, iq, v, iv, dt, out):
    """out[iq:iq+3] = g exp(η dt) on SE(2) for g = q[iq:iq+3], η = v[iv:iv+3] (s: dt)."""
    # p ← p + R(θ) V(Ω dt) V dt, θ ← θ + Ω dt (unwrapped)
    _, dp = se2.exp(v[iv : iv + 3] * dt)
    R = se2.rotation(q[iq + 2])
    out[iq : iq + 2] = q[iq : iq + 2] + R @ dp
    out[iq + 2] = q[iq + 2] + v[iv + 2] * dt


@njit(cache=True, inline="always")
def difference(q0, q1, iq, iv, out):
    """out[iv:iv+3] = log(g₀⁻¹ g₁) on SE(2), the twist (frame of g₀) from q0 to q1."""
    R0 = se2.rotation(q0[iq + 2])
    out[iv : iv + 3] = se2.log(se2.rotation(q1[iq + 2] - q0[iq + 2]), R0.T @ (q1[iq : iq + 2] - q0[iq : iq + 2]))


@njit(cache=True, inline="always")
def exp_step(q_n, theta, q):
    """q[:3] = g_n exp(Θ) on SE(2) for g_n = q_n[:3], Θ = theta[:3], in scalars:
    θ ← θ_n + Θ_ω (unwrapped), p ← p_n + R(θ_n) V(Θ_ω) Θ_v."""
    # p = p_n + R(θ_n) (s_1(ω) I + ω s_2(ω) J) v
    w = theta[2]
    a, b = so3.trig_series(w, 1), w * so3.trig_series(w, 2)
    d0, d1 = a * theta[0] - b * theta[1], b * theta[0] + a * theta[1]
    c, s = np.cos(q_n[2]), np.sin(q_n[2])
    q[0] = q_n[0] + c * d0 - s * d1
    q[1] = q_n[1] + s * d0 + c * d1
    q[2] = q_n[2] + theta[2]


@njit(cache=True, inline="always")
def dexp_inverse(theta, eta, out):
    """out[:3] = Θ̇ = dexp⁻¹_{−Θ} η on SE(2): [[V⁻¹, −V⁻¹ u], [0, 1]]
    (:func:`locodyn.lie.se2.dexp_inverse`), in scalars."""
    # ξ = −Θ: V⁻¹ = a I − b J, u = c v − s_2 J v (J v = (−v_y, v_x)), out = (V⁻¹ (η_v − u η_ω), η_ω)
    v0, v1, w = -theta[0], -theta[1], -theta[2]
    s2 = so3.trig_series(w, 2)
    a, b = so3.trig_series(w, 1) / (2.0 * s2), 0.5 * w
    c = w * so3.trig_series(w, 3)
    u0, u1 = c * v0 + s2 * v1, c * v1 - s2 * v0
    g0, g1 = eta[0] - u0 * eta[2], eta[1] - u1 * eta[2]
    out[0] = a * g0 + b * g1
    out[1] = -b * g0 + a * g1
    out[2] = eta[2]


def _neutral():
    """The identity pose (0, 0, 0)."""
    return np.zeros(3)


def _random(rng, lower, upper):
    """(x, y) uniform in [−1, 1]² m, θ uniform in [−π, π] rad (a base has no limits)."""
    q = np.empty(3)
    q[:2] = rng.uniform(-1.0, 1.0, 2)
    q[2] = rng.uniform(-np.pi, np.pi)
    return q


def _subspace(axis):
    """(vx, vy, ωz) in the body frame."""
    S = np.zeros((6, 3))
    S[0, 0] = S[1, 1] = S[5, 2] = 1.0
    return S


def _symbolic(axis, q, iq):
    import casadi as ca

    c, s = ca.cos(q[iq + 2]), ca.sin(q[iq + 2])
    R = ca.vertcat(ca.horzcat(c, -s, 0.0), ca.horzcat(s, c, 0.0), ca.horzcat(0.0, 0.0, 1.0))
    return R, ca.vertcat(q[iq], q[iq + 1], 0.0)


KIND = JointKind(CODE, "planar", 3, 3, True, _subspace, _symbolic, neutral=_neutral, random=_random)
