"""Geometric Variable Strain (GVS) kernels: a soft rod's kinematics and dynamics terms.

The strain of a rod with GVS coordinates q (n,) is ξ(X) = ξ₀(X) + Φ(X) q. With the base (X = 0)
clamped at the world frame (the straight reference centreline along +x), this module computes
recursively along X, never by finite differences:

    poses        g′ = g ξ̂                          (4th-order Magnus, 2 Gauss points a step)
    Jacobian     J′ = −ad_ξ J + Φ                   (η = J q̇, the section twist, section frame)
    twist        η′ = −ad_ξ η + ξ̇
    acceleration η̇′ = −ad_ξ η̇ − ad_ξ̇ η + ξ̈          (with q̈ = 0: the velocity product J̇ q̇)

each as the *exact* derivative of the discrete pose map (the Magnus step below), so that the
generalised forces are the exact gradients of the discrete energies, and then

    M(q)      = ∫ Jᵀ 𝓜 J dX                         (n, n) mass matrix
    b(q, q̇)   = ∫ Jᵀ (𝓜 η̇ − ad_ηᵀ 𝓜 η) dX           (n,) Coriolis / centrifugal bias
    Q_g(q)    = ∫ Jᵀ 𝓜 (Rᵀ g, 0) dX                  (n,) gravity
    Q_tip(q)  = J(L)ᵀ [(R_Lᵀ F, R_Lᵀ τ) + W_tip]      (n,) a dead tip load (F, τ) given in the
                                                       world and a wrench W_tip in the tip frame

by the quadrature of :class:`GVSGrid`. The elastic and viscous terms K q, D q̇ (K = ∫ΦᵀΣΦ,
D = ∫ΦᵀΥΦ) do not depend on the kinematics; the grid holds them.

The grid (static arrays built once in Python): L is cut into ``intervals`` equal pieces; each
piece carries the two Gauss–Legendre points of order 4 (the mass quadrature: nodes G₁, G₂,
weights h/2), so the kinematic nodes are 0 = Y₀ < … < Y_S = L with, in each piece, the steps
[X_a, G₁], [G₁, G₂], [G₂, X_b]. A step of length h from Y to Y + h is the 4th-order Magnus
(Munthe-Kaas) update with ξ at its own two Gauss points Y + (1/2 ∓ √3/6) h:

    Ω = (h/2)(ξ₁ + ξ₂) + (√3 h²/12) ad_{ξ₁} ξ₂ ,   g(Y + h) = g(Y) exp(Ω̂)

(the sign of the commutator is that of the right-invariant equation g′ = g ξ̂). Its derivatives:
with S = ∂Ω/∂q (6, n), T = dexp_{−Ω} (the body-frame tangent map, :func:`locodyn.lie.se3.dexp`)
and ν = T Ω̇ the relative twist of the step,

    J₊ = Ad_{exp(−Ω)} J + T S ,   η₊ = Ad_{exp(−Ω)} η + ν ,
    η̇₊ = Ad_{exp(−Ω)} η̇ − ad_ν η₊ + (dT/dt) Ω̇ + T Ω̈ ,   Ω̈ = (√3 h²/6) ad_{ξ̇₁} ξ̇₂ (q̈ = 0)

where (dT/dt) Ω̇ is the upper block of f(B) [0; Ω̇], f(Z) = Σ Z^k/(k+1)!, B = [[Z, Ż], [0, Z]],
Z = −ad_Ω: the Fréchet derivative of the dexp series, summed (Horner) until its terms fall
below round-off (:data:`SERIES_TOL`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from locodyn.lie import se3, so3

#: the dexp-derivative series f(B) = Σ B^k/(k+1)! is summed to the first k with
#: ‖B‖^k/k! below this (relative to 1): its truncation is then below round-off
SERIES_TOL = 1e-18
#: at most this many terms (‖B‖ ≤ 4 needs 35; a step turning by more than 4 rad is refused by
#: :class:`GVSGrid` users through :data:`MAX_STEP_ANGLE`)
SERIES_MAX_TERMS = 60
#: the largest rotation (rad) of one Magnus step for which the 4th-order step is trusted
MAX_STEP_ANGLE = 2.0

SQRT3 = math.sqrt(3.0)


@njit(cache=True)
def _series_terms(norm):
    """Number of terms N of Σ B^k/(k+1)! such that norm^N/N! < SERIES_TOL."""
    term = 1.0
    k = 0
    while term > SERIES_TOL and k < SERIES_MAX_TERMS:
        k += 1
        term *= norm / k
    return k + 1


@njit(cache=True)
def dexp_rate(om, omd):
    """(ν, (dT/dt) Ω̇) for T = dexp_{−Ω}: ν = T Ω̇ (6,) and the derivative of T along Ω̇
    applied to Ω̇ (6,), by the block series f([[Z, Ż], [0, Z]]) [0; Ω̇], Z = −ad_Ω, Ż = −ad_Ω̇."""
    norm = math.sqrt(np.sum(om * om)) + math.sqrt(np.sum(omd * omd))
    N = _series_terms(norm)
    # c_k = 1/(k+1)! for k = 0 … N
    c = np.empty(N + 1)
    c[0] = 1.0
    for k in range(1, N + 1):
        c[k] = c[k - 1] / (k + 1)
    # Horner: y = c_N x; y = c_k x + B y, x = [0; Ω̇]
    top = np.zeros(6)
    bot = c[N] * omd
    for k in range(N - 1, -1, -1):
        new_top = -(se3.cross_motion(om, top) + se3.cross_motion(omd, bot))
        new_bot = c[k] * omd - se3.cross_motion(om, bot)
        top = new_top
        bot = new_bot
    return bot, top


@njit(cache=True)
def forward(q, qdot, h, Phi_m, xi0_m, R, p, J, eta, etadot):
    """Section poses, Jacobians, twists and velocity-product accelerations at the S + 1 nodes.

    Args:
        q, qdot: (n,) GVS coordinates and rates.
        h: (S,) step lengths (m).
        Phi_m: (S, 2, 6, n) Φ at each step's two Gauss points; xi0_m: (S, 2, 6) ξ₀ there.
        R, p: (S+1, 3, 3), (S+1, 3) out: section frames in the base (= world) frame (m).
        J: (S+1, 6, n) out: body Jacobians (section frame; m, rad per unit of q̇).
        eta, etadot: (S+1, 6) out: η = J q̇ (m/s, rad/s) and J̇ q̇ (m/s², rad/s²).
    """
    S = h.shape[0]
    n = q.shape[0]
    R[0] = np.eye(3)
    p[0] = 0.0
    J[0] = 0.0
    eta[0] = 0.0
    etadot[0] = 0.0
    Sm = np.empty((6, n))
    for s in range(S):
        hs = h[s]
        c = SQRT3 * hs * hs / 12.0
        P1 = Phi_m[s, 0]
        P2 = Phi_m[s, 1]
        xi1 = xi0_m[s, 0] + P1 @ q
        xi2 = xi0_m[s, 1] + P2 @ q
        dxi1 = P1 @ qdot
        dxi2 = P2 @ qdot
        # Magnus: Ω = h/2 (ξ₁ + ξ₂) + (√3h²/12) ad_ξ₁ ξ₂ and its q-derivative S
        om = 0.5 * hs * (xi1 + xi2) + c * se3.cross_motion(xi1, xi2)
        ad1 = se3.ad(xi1)
        ad2 = se3.ad(xi2)
        Sm[:, :] = 0.5 * hs * (P1 + P2) + c * (ad1 @ P2 - ad2 @ P1)
        omd = Sm @ qdot
        omdd = 2.0 * c * se3.cross_motion(dxi1, dxi2)
        # g₊ = g exp(Ω̂)
        Rs, ps = se3.exp(om)
        p[s + 1] = p[s] + R[s] @ ps
        R[s + 1] = R[s] @ Rs
        # J₊ = Ad_{exp(−Ω)} J + dexp_{−Ω} S
        T = se3.dexp(-om)
        Ai = se3.adjoint_inverse(Rs, ps)
        J[s + 1] = Ai @ J[s] + T @ Sm
        # η₊ = Ad η + ν ;  η̇₊ = Ad η̇ − ad_ν η₊ + Ṫ Ω̇ + T Ω̈
        nu, tdot = dexp_rate(om, omd)
        eta[s + 1] = Ai @ eta[s] + nu
        etadot[s + 1] = (Ai @ etadot[s] - se3.cross_motion(nu, eta[s + 1]) + tdot
                         + T @ omdd)


@njit(cache=True)
def assemble(q, qdot, h, Phi_m, xi0_m, Mw, gravity, tip_world, tip_body, R, p, J, eta, etadot,
             M, b, Q):
    """M(q), b(q, q̇) and the external generalised force Q(q) (gravity + tip loads).

    Args:
        q, qdot, h, Phi_m, xi0_m: as :func:`forward`.
        Mw: (S+1, 6, 6) quadrature-weighted inertia at the nodes: w_k 𝓜(Y_k) (kg, kg m²), plus
            a tip body's spatial inertia (about the tip section's origin, tip frame) at node S.
        gravity: (3,) world gravity (m/s²).
        tip_world: (6,) dead tip load (F, τ) in the world frame (N, N m), τ about the tip point.
        tip_body: (6,) tip wrench in the tip section frame (N, N m).
        R, p, J, eta, etadot: work arrays of :func:`forward` (filled).
        M: (n, n), b: (n,), Q: (n,) out.

    Returns:
        The gravity potential energy V = −gᵀ Σ_k (m_k p_k + R_k m_k c_k) (J).
    """
    forward(q, qdot, h, Phi_m, xi0_m, R, p, J, eta, etadot)
    M[:, :] = 0.0
    b[:] = 0.0
    Q[:] = 0.0
    V = 0.0
    fg = np.zeros(6)
    for k in range(R.shape[0]):
        Mk = Mw[k]
        if Mk[0, 0] == 0.0 and Mk[3, 3] == 0.0:
            continue
        Jk = J[k]
        # M += Jᵀ 𝓜 J
        M += Jk.T @ (Mk @ Jk)
        # b += Jᵀ (𝓜 η̇ − ad_ηᵀ 𝓜 η)   (−ad_ηᵀ f = ad*_η f)
        hk = Mk @ eta[k]
        b += Jk.T @ (Mk @ etadot[k] + se3.cross_force(eta[k], hk))
        # Q += Jᵀ 𝓜 (Rᵀ g, 0)
        fg[:3] = R[k].T @ gravity
        Q += Jk.T @ (Mk @ fg)
        mc = np.array([Mk[5, 1], Mk[3, 2], Mk[4, 0]])  # m c from the block m c^
        V -= gravity @ (Mk[0, 0] * p[k] + R[k] @ mc)
    S = R.shape[0] - 1
    # Q += J(L)ᵀ [(Rᵀ F, Rᵀ τ) + W_tip]
    w = np.empty(6)
    w[:3] = R[S].T @ tip_world[:3]
    w[3:] = R[S].T @ tip_world[3:]
    Q += J[S].T @ (w + tip_body)
    return V


__all__ = ["MAX_STEP_ANGLE", "SERIES_TOL", "assemble", "dexp_rate", "forward"]
