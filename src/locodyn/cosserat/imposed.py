"""The macro-continuous locomotion algorithm (Boyer, Porez & Khalil 2006): its Numba kernels
(the driver, :func:`locodyn.cosserat.macro.imposed_dynamics`, is in :mod:`locodyn.cosserat.macro`).

A rod with an imposed strain field ξ(X), ξ̇(X), ξ̈(X) and a head (the X = 0 section) with pose
g₀ and twist η₀. With g(X) the pose of section X in the **head frame** (g(0) = identity), the
section kinematics g′ = g ξ̂, η′ = −ad_ξ η + ξ̇, η̇′ = −ad_ξ η̇ − ad_ξ̇ η + ξ̈ have the closed forms

    η(X) = Ad_{g⁻¹} (η₀ + a(X)),    a(X) = ∫₀^X Ad_g ξ̇ ds
    η̇(X) = Ad_{g⁻¹} (η̇₀ + b(X)),   b(X) = ∫₀^X Ad_g (ξ̈ − ad_ξ̇ η) ds

(differentiate: (Ad_{g⁻¹})′ = −ad_ξ Ad_{g⁻¹}), so η̇ is affine in the unknown η̇₀. The balance
of the sections 𝓜η̇ − ad_ηᵀ𝓜η = f̄ + Λ′ − ad_ξᵀΛ, carried to the head frame
((Ad_{g⁻¹}ᵀΛ)′ = Ad_{g⁻¹}ᵀ(Λ′ − ad_ξᵀΛ)), integrates to

    Ad_{g⁻¹}ᵀ Λ(X) = Λ(0) + 𝕄(X) η̇₀ + 𝔹(X) − 𝔽(X)
    𝕄(X) = ∫₀^X Ad_{g⁻¹}ᵀ 𝓜 Ad_{g⁻¹} ds,   𝔹(X) = ∫₀^X Ad_{g⁻¹}ᵀ (𝓜 Ad_{g⁻¹} b − ad_ηᵀ 𝓜 η) ds,
    𝔽(X) = ∫₀^X Ad_{g⁻¹}ᵀ f̄ ds.

These head-frame integrals replace the backward recursion of composite inertias and biases of
the discrete algorithm (they are the same quantities: 𝕄(L) is the rod's locked inertia in the
head frame). :func:`forward_sweep` integrates g (on SE(3)), a, b, 𝕄, 𝔹 and the momentum
ℙ(X) = ∫ Ad_{g⁻¹}ᵀ 𝓜 η ds in one pass along X by the 4th-order Runge–Kutta–Munthe-Kaas scheme
(RKMK4, Munthe-Kaas 1998): on [X_n, X_n + h], g = g_n exp(Θ̂) with Θ′ = dexp⁻¹_{−Θ} ξ (its
Bernoulli series ξ + ½[Θ, ξ] + [Θ, [Θ, ξ]]/12, enough for order 4: Munthe-Kaas 1999), and the
flat integrals by the same classical RK4 tableau, their integrands evaluated at the four stage
states. The stage states (poses, twists) are returned so that state-dependent loads f̄ can be
evaluated on them afterwards (f̄ does not feed back into the sweep), and 𝔽 then accumulated
with the same weights: the whole scheme is the RKMK4 method on the augmented system, order 4.

The fields are tabulated once on the 2N + 1 points X_j = j h/2 (nodes and interval midpoints,
the RK4 stage abscissae c = 0, ½, ½, 1).

Rigid bodies attached to interior nodes X_b (:class:`~locodyn.cosserat.macro.AttachedBody`, spatial inertia M_b in the
section frame) are point inertias in the same integrals — 𝕄 += A_bᵀ M_b A_b, 𝔹 +=
A_bᵀ(M_b A_b b(X_b) − ad_{η_b}ᵀ M_b η_b), ℙ += A_bᵀ M_b η_b with A_b = Ad_{g_b⁻¹} — and their
external wrenches concentrated loads at X_b (:func:`point_bodies`); Λ jumps there by the body's
inertial minus external wrench. Anchored nodes (one or several) fix η₀ = −a(X_a) and
η̇₀ = −b(X_a); their contact wrenches close the total balance and make Λ jump by −F_a.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from locodyn.algorithms._spatial import motion_to_child, motion_to_parent

#: RK4 (Kutta 1901) tableau: stage abscissae, couplings a_{i,i−1}, weights
RK4_C = np.array([0.0, 0.5, 0.5, 1.0])
RK4_A = np.array([0.0, 0.5, 0.5, 1.0])
RK4_B = np.array([1.0, 2.0, 2.0, 1.0]) / 6.0
#: offset of each stage in the half-step grid (X_n + c_i h = X_{2n + offset})
STAGE_OFFSET = np.array([0, 1, 1, 2])


@njit(cache=True)
def _matvec6(M, v, out):
    """out = M v for M (6, 6), v (6,) (plain loops: no BLAS call on tiny arrays)."""
    for i in range(6):
        acc = 0.0
        for k in range(6):
            acc += M[i, k] * v[k]
        out[i] = acc


@njit(cache=True)
def _congruence(A, M, tmp, out):
    """out = Aᵀ M A for (6, 6) arrays, by loops (tmp: (6, 6) scratch)."""
    for i in range(6):
        for j in range(6):
            acc = 0.0
            for k in range(6):
                acc += M[i, k] * A[k, j]
            tmp[i, j] = acc
    for i in range(6):
        for j in range(6):
            acc = 0.0
            for k in range(6):
                acc += A[k, i] * tmp[k, j]
            out[i, j] = acc


#: below this rotation angle (rad) the exponential's coefficients use their Taylor series
#: (truncation ~θ⁶/5040 < 1e-26 there, far below round-off)
SMALL_ANGLE = 1e-4


@njit(cache=True)
def _exp_into(theta, Re, pe):
    """(Re, pe) = exp(Θ̂) for Θ = (v, ω): Re = I + A ω̂ + B ω̂², pe = (I + B ω̂ + C ω̂²) v with
    A = sin θ/θ, B = (1 − cos θ)/θ², C = (θ − sin θ)/θ³, θ = |ω| (plain loops, no allocation)."""
    w0, w1, w2 = theta[3], theta[4], theta[5]
    t2 = w0 * w0 + w1 * w1 + w2 * w2
    if t2 < SMALL_ANGLE * SMALL_ANGLE:
        A = 1.0 - t2 / 6.0 + t2 * t2 / 120.0
        B = 0.5 - t2 / 24.0 + t2 * t2 / 720.0
        C = 1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0
    else:
        t = np.sqrt(t2)
        s, c = np.sin(t), np.cos(t)
        A = s / t
        B = (1.0 - c) / t2
        C = (t - s) / (t2 * t)
    # ω̂² = ω ωᵀ − θ² I
    W = ((0.0, -w2, w1), (w2, 0.0, -w0), (-w1, w0, 0.0))
    w = (w0, w1, w2)
    for r in range(3):
        acc = 0.0
        for k in range(3):
            W2 = w[r] * w[k] - (t2 if r == k else 0.0)
            Re[r, k] = (1.0 if r == k else 0.0) + A * W[r][k] + B * W2
            acc += ((1.0 if r == k else 0.0) + B * W[r][k] + C * W2) * theta[k]
        pe[r] = acc


@njit(cache=True)
def _compose_into(Rn, pn, Re, pe, R, p):
    """(R, p) = (Rn, pn)(Re, pe): R = Rn Re, p = pn + Rn pe."""
    for r in range(3):
        acc = pn[r]
        for k in range(3):
            acc += Rn[r, k] * pe[k]
            v = 0.0
            for m in range(3):
                v += Rn[r, m] * Re[m, k]
            R[r, k] = v
        p[r] = acc


@njit(cache=True)
def _force_to_parent(R, p, f, out):
    """out = Ad_{g⁻¹}ᵀ f = (R F, p × R F + R τ)."""
    for r in range(3):
        out[r] = R[r, 0] * f[0] + R[r, 1] * f[1] + R[r, 2] * f[2]
        out[3 + r] = R[r, 0] * f[3] + R[r, 1] * f[4] + R[r, 2] * f[5]
    out[3] += p[1] * out[2] - p[2] * out[1]
    out[4] += p[2] * out[0] - p[0] * out[2]
    out[5] += p[0] * out[1] - p[1] * out[0]


@njit(cache=True)
def _cross_motion(a, b, out):
    """out = ad_a b = (ω_a × v_b + v_a × ω_b, ω_a × ω_b)."""
    out[0] = a[4] * b[2] - a[5] * b[1] + a[1] * b[5] - a[2] * b[4]
    out[1] = a[5] * b[0] - a[3] * b[2] + a[2] * b[3] - a[0] * b[5]
    out[2] = a[3] * b[1] - a[4] * b[0] + a[0] * b[4] - a[1] * b[3]
    out[3] = a[4] * b[5] - a[5] * b[4]
    out[4] = a[5] * b[3] - a[3] * b[5]
    out[5] = a[3] * b[4] - a[4] * b[3]


@njit(cache=True)
def _cross_force(a, f, out):
    """out = ad*_a f = −ad_aᵀ f = (ω × F, ω × τ + v × F)."""
    out[0] = a[4] * f[2] - a[5] * f[1]
    out[1] = a[5] * f[0] - a[3] * f[2]
    out[2] = a[3] * f[1] - a[4] * f[0]
    out[3] = a[4] * f[5] - a[5] * f[4] + a[1] * f[2] - a[2] * f[1]
    out[4] = a[5] * f[3] - a[3] * f[5] + a[2] * f[0] - a[0] * f[2]
    out[5] = a[3] * f[4] - a[4] * f[3] + a[0] * f[1] - a[1] * f[0]


@njit(cache=True)
def _adjoint_inverse_into(R, p, A):
    """A = Ad_{g⁻¹} = [[Rᵀ, −Rᵀ p̂], [0, Rᵀ]]."""
    P = ((0.0, -p[2], p[1]), (p[2], 0.0, -p[0]), (-p[1], p[0], 0.0))
    for r in range(3):
        for k in range(3):
            A[r, k] = R[k, r]
            A[3 + r, 3 + k] = R[k, r]
            A[3 + r, k] = 0.0
            v = 0.0
            for m in range(3):
                v += R[m, r] * P[m][k]
            A[r, 3 + k] = -v


@njit(cache=True)
def forward_sweep(h, xi, xid, xidd, M, eta0, R, p, a, b, Mc, Bc, Pc, Ec, sR, sp, seta):
    """One RKMK4 sweep along X of the head-frame kinematics and integrals.

    Args:
        h: interval length (m); N = R.shape[0] − 1 intervals.
        xi, xid, xidd: (2N+1, 6) ξ, ξ̇, ξ̈ at X_j = j h/2 (section frame; —, rad/m and rates).
        M: (2N+1, 6, 6) inertia density 𝓜 at the same points (kg/m, kg m), added mass included.
        eta0: (6,) head twist η₀ (head frame; m/s, rad/s).

    Outputs (written in place), at the N + 1 nodes X_n = n h:
        R (N+1, 3, 3), p (N+1, 3): g(X_n), section n in the head frame (m).
        a, b (N+1, 6): the twist and acceleration integrals of the module docstring.
        Mc (N+1, 6, 6), Bc (N+1, 6), Pc (N+1, 6): 𝕄, 𝔹, ℙ cumulated from X = 0.
        Ec (N+1,): the kinetic energy ∫₀^X ½ ηᵀ 𝓜 η ds (J).
        sR (N, 4, 3, 3), sp (N, 4, 3), seta (N, 4, 6): head-frame pose and section-frame twist
            of the four RK stages of each interval.
    """
    N = R.shape[0] - 1
    R[0] = np.eye(3)
    p[0] = 0.0
    a[0] = 0.0
    b[0] = 0.0
    Mc[0] = 0.0
    Bc[0] = 0.0
    Pc[0] = 0.0
    Ec[0] = 0.0
    KE = np.zeros(4)
    KT = np.zeros((4, 6))
    Ka = np.zeros((4, 6))
    Kb = np.zeros((4, 6))
    KM = np.zeros((4, 6, 6))
    KB = np.zeros((4, 6))
    KP = np.zeros((4, 6))
    theta = np.zeros(6)
    ai = np.zeros(6)
    bi = np.zeros(6)
    u = np.zeros(6)
    c1 = np.zeros(6)
    c2 = np.zeros(6)
    Meta = np.zeros(6)
    Mb = np.zeros(6)
    eta = np.zeros(6)
    tmp = np.zeros((6, 6))
    Ai = np.zeros((6, 6))
    Re = np.zeros((3, 3))
    pe = np.zeros(3)
    for n in range(N):
        for i in range(4):
            # stage values: Θ_i = h a_{i,i−1} K_{i−1}, flat_i = flat_n + h a_{i,i−1} K_{i−1}
            c = h * RK4_A[i]
            for k in range(6):
                if i == 0:
                    theta[k] = 0.0
                    ai[k] = a[n, k]
                    bi[k] = b[n, k]
                else:
                    theta[k] = c * KT[i - 1, k]
                    ai[k] = a[n, k] + c * Ka[i - 1, k]
                    bi[k] = b[n, k] + c * Kb[i - 1, k]
            # g_i = g_n exp(Θ̂_i)
            _exp_into(theta, Re, pe)
            Ri = sR[n, i]
            pi = sp[n, i]
            _compose_into(R[n], p[n], Re, pe, Ri, pi)
            j = 2 * n + STAGE_OFFSET[i]
            # η = Ad_{g⁻¹}(η₀ + a)
            for k in range(6):
                u[k] = eta0[k] + ai[k]
            motion_to_child(Ri, pi, u, eta)
            seta[n, i] = eta
            # Θ′ = dexp⁻¹_{−Θ} ξ ≈ ξ + ½ [Θ, ξ] + (1/12) [Θ, [Θ, ξ]]  (g′ = g ξ̂ with
            # g = g_n exp Θ̂; the Bernoulli series truncated after degree p − 2 = 2 keeps order 4)
            _cross_motion(theta, xi[j], c1)
            _cross_motion(theta, c1, c2)
            for k in range(6):
                KT[i, k] = xi[j, k] + 0.5 * c1[k] + c2[k] / 12.0
            # a′ = Ad_g ξ̇,   b′ = Ad_g (ξ̈ − ad_ξ̇ η)
            motion_to_parent(Ri, pi, xid[j], Ka[i])
            _cross_motion(xid[j], eta, c1)
            for k in range(6):
                u[k] = xidd[j, k] - c1[k]
            motion_to_parent(Ri, pi, u, Kb[i])
            # 𝕄′ = Ad_{g⁻¹}ᵀ 𝓜 Ad_{g⁻¹},  𝔹′ = Ad_{g⁻¹}ᵀ(𝓜 Ad_{g⁻¹} b − ad_ηᵀ 𝓜 η),  ℙ′ = Ad_{g⁻¹}ᵀ 𝓜 η
            _adjoint_inverse_into(Ri, pi, Ai)
            _congruence(Ai, M[j], tmp, KM[i])
            _matvec6(M[j], eta, Meta)
            motion_to_child(Ri, pi, bi, u)
            _matvec6(M[j], u, Mb)
            # ad_ηᵀ 𝓜η = −ad*_η 𝓜η
            _cross_force(eta, Meta, c1)
            for k in range(6):
                u[k] = Mb[k] + c1[k]
            _force_to_parent(Ri, pi, u, KB[i])
            _force_to_parent(Ri, pi, Meta, KP[i])
            # E′ = ½ ηᵀ 𝓜 η
            KE[i] = 0.5 * (eta[0] * Meta[0] + eta[1] * Meta[1] + eta[2] * Meta[2]
                           + eta[3] * Meta[3] + eta[4] * Meta[4] + eta[5] * Meta[5])
        # y_{n+1} = y_n + h Σ b_i K_i;  g_{n+1} = g_n exp(h Σ b_i K^Θ_i)
        for k in range(6):
            theta[k] = 0.0
            a[n + 1, k] = a[n, k]
            b[n + 1, k] = b[n, k]
            Bc[n + 1, k] = Bc[n, k]
            Pc[n + 1, k] = Pc[n, k]
            for m in range(6):
                Mc[n + 1, k, m] = Mc[n, k, m]
        Ec[n + 1] = Ec[n]
        for i in range(4):
            w = h * RK4_B[i]
            Ec[n + 1] += w * KE[i]
            for k in range(6):
                theta[k] += w * KT[i, k]
                a[n + 1, k] += w * Ka[i, k]
                b[n + 1, k] += w * Kb[i, k]
                Bc[n + 1, k] += w * KB[i, k]
                Pc[n + 1, k] += w * KP[i, k]
                for m in range(6):
                    Mc[n + 1, k, m] += w * KM[i, k, m]
        _exp_into(theta, Re, pe)
        _compose_into(R[n], p[n], Re, pe, R[n + 1], p[n + 1])


@njit(cache=True)
def load_integral(h, sR, sp, fbar, Fc):
    """𝔽 at the nodes (N+1, 6): the RK4-weighted sum of Ad_{g⁻¹}ᵀ f̄ over the stages.

    Args:
        h: interval length (m); sR (N, 4, 3, 3), sp (N, 4, 3): stage poses in the head frame;
        fbar (N, 4, 6): f̄ at the stages, section frame (N/m, N m/m).
        Fc (N+1, 6): output.
    """
    N = sR.shape[0]
    Fc[0] = 0.0
    out = np.zeros(6)
    for n in range(N):
        Fc[n + 1] = Fc[n]
        for i in range(4):
            # 𝔽′ = Ad_{g⁻¹}ᵀ f̄
            _force_to_parent(sR[n, i], sp[n, i], fbar[n, i], out)
            for k in range(6):
                Fc[n + 1, k] += h * RK4_B[i] * out[k]


@njit(cache=True)
def node_motion(R, p, eta0, a, head_acc, b, twist, acc):
    """η(X_n) = Ad_{g⁻¹}(η₀ + a), η̇(X_n) = Ad_{g⁻¹}(η̇₀ + b) (N+1, 6), section frame."""
    u = np.zeros(6)
    for n in range(R.shape[0]):
        for k in range(6):
            u[k] = eta0[k] + a[n, k]
        motion_to_child(R[n], p[n], u, twist[n])
        for k in range(6):
            u[k] = head_acc[k] + b[n, k]
        motion_to_child(R[n], p[n], u, acc[n])


@njit(cache=True)
def stress_at_nodes(R, p, Mc, Bc, Fc, lam0, head_acc, out):
    """Λ(X_n) (N+1, 6) = Ad_gᵀ (Λ(0) + 𝕄 η̇₀ + 𝔹 − 𝔽), section frame (N, N m)."""
    W = np.zeros(6)
    for n in range(R.shape[0]):
        for k in range(6):
            acc = lam0[k] + Bc[n, k] - Fc[n, k]
            for m in range(6):
                acc += Mc[n, k, m] * head_acc[m]
            W[k] = acc
        # Λ = Ad_gᵀ W = (Rᵀ F, Rᵀ (τ − p × F))  (W = Ad_{g⁻¹}ᵀ Λ, the stress in the head frame)
        q0, q1, q2 = p[n, 0], p[n, 1], p[n, 2]
        t0 = W[3] - (q1 * W[2] - q2 * W[1])
        t1 = W[4] - (q2 * W[0] - q0 * W[2])
        t2 = W[5] - (q0 * W[1] - q1 * W[0])
        for r in range(3):
            out[n, r] = R[n, 0, r] * W[0] + R[n, 1, r] * W[1] + R[n, 2, r] * W[2]
            out[n, 3 + r] = R[n, 0, r] * t0 + R[n, 1, r] * t1 + R[n, 2, r] * t2


@njit(cache=True)
def point_bodies(R, p, eta0, a, b, nodes, Mb, Mh, Bh, Ph, Eb, twist):
    """The head-frame terms of rigid bodies attached to the grid nodes ``nodes`` (k,).

    Args:
        R (N+1, 3, 3), p (N+1, 3): g(X_n) in the head frame; eta0 (6,) η₀; a, b (N+1, 6): the
            twist and acceleration integrals of :func:`forward_sweep`.
        nodes (k,): the node n_b of each body; Mb (k, 6, 6): its spatial inertia in the section
            frame at X_b (kg, kg m, kg m²).

    Outputs (written in place), with A_b = Ad_{g_b⁻¹} and η_b = A_b (η₀ + a(X_b)):
        Mh (k, 6, 6): A_bᵀ M_b A_b;  Bh (k, 6): A_bᵀ (M_b A_b b(X_b) − ad_{η_b}ᵀ M_b η_b);
        Ph (k, 6): A_bᵀ M_b η_b (head frame);  Eb (k,): ½ η_bᵀ M_b η_b (J);
        twist (k, 6): η_b (section frame).
    """
    u = np.zeros(6)
    eta = np.zeros(6)
    Meta = np.zeros(6)
    Mbb = np.zeros(6)
    c1 = np.zeros(6)
    A = np.zeros((6, 6))
    tmp = np.zeros((6, 6))
    for i in range(nodes.shape[0]):
        n = nodes[i]
        # η_b = Ad_{g_b⁻¹}(η₀ + a(X_b))
        for k in range(6):
            u[k] = eta0[k] + a[n, k]
        motion_to_child(R[n], p[n], u, eta)
        twist[i] = eta
        # the point inertia in the head frame: A_bᵀ M_b A_b
        _adjoint_inverse_into(R[n], p[n], A)
        _congruence(A, Mb[i], tmp, Mh[i])
        # bias: A_bᵀ (M_b A_b b − ad_ηᵀ M_b η), ad_ηᵀ M η = −ad*_η M η
        _matvec6(Mb[i], eta, Meta)
        motion_to_child(R[n], p[n], b[n], u)
        _matvec6(Mb[i], u, Mbb)
        _cross_force(eta, Meta, c1)
        for k in range(6):
            u[k] = Mbb[k] + c1[k]
        _force_to_parent(R[n], p[n], u, Bh[i])
        _force_to_parent(R[n], p[n], Meta, Ph[i])
        Eb[i] = 0.5 * (eta[0] * Meta[0] + eta[1] * Meta[1] + eta[2] * Meta[2]
                       + eta[3] * Meta[3] + eta[4] * Meta[4] + eta[5] * Meta[5])


__all__ = ["forward_sweep", "load_integral", "node_motion", "point_bodies", "stress_at_nodes"]
