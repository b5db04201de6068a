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

    M(q)      = ∫ Jᵀ 𝓜 J dX                         (n, n) mass matrix (𝓜 + 𝓐 in a fluid)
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
with S = ∂Ω/∂q (6, n), T = dexp_{−Ω} = Σ (−ad_Ω)^k/(k+1)! (the body-frame tangent map,
:func:`locodyn.lie.se3.dexp` at −Ω, applied here in closed form, :func:`dexp_matrix_into`) and
ν = T Ω̇ the relative twist of the step,

    J₊ = Ad_{exp(−Ω)} J + T S ,   η₊ = Ad_{exp(−Ω)} η + ν ,
    η̇₊ = Ad_{exp(−Ω)} η̇ − ad_ν η₊ + (dT/dt) Ω̇ + T Ω̈ ,   Ω̈ = (√3 h²/6) ad_{ξ̇₁} ξ̇₂ (q̈ = 0)

where (dT/dt) Ω̇ is the upper block of f(B) [0; Ω̇], f(Z) = Σ Z^k/(k+1)!, B = [[Z, Ż], [0, Z]],
Z = −ad_Ω: the Fréchet derivative of the dexp series, summed (Horner) until its terms fall
below round-off (:data:`SERIES_TOL`).

A free head (``free=True``, :mod:`~locodyn.cosserat.free`): the coordinates are (0₆, q) with
rates (η₀, q̇), Φ carries six zero head columns first, J starts at [I₆, 0] and η at η₀ (the
head's twist); poses, gravity and tip loads are then in the head frame.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from locodyn.algorithms._spatial import motion_to_child
from locodyn.lie import so3

#: the dexp-derivative series f(B) = Σ B^k/(k+1)! is summed to the first k with
#: ‖B‖^k/k! below this (relative to 1): its truncation is then below round-off
SERIES_TOL = 1e-18
#: at most this many terms: enough for ‖Ω‖ ≤ 10 (a Magnus step turning by 10 rad is far outside
#: the range where the 4th-order step is accurate anyway; steps turn by ≲ 0.5 rad in practice)
SERIES_MAX_TERMS = 60

SQRT3 = math.sqrt(3.0)


@njit(cache=True)
def _series_terms(norm):
    """Number of terms N of Σ B^k/(k+1)! such that norm^N/N! < SERIES_TOL (Ż enters each term
    once, linearly: the bound is set by ‖Z‖ alone)."""
    term = 1.0
    k = 0
    while term > SERIES_TOL and k < SERIES_MAX_TERMS:
        k += 1
        term *= norm / k
    return k + 2


@njit(cache=True)
def _ad_add(a, b, scale, out):
    """out += scale · ad_a b = scale (ω_a × v_b + v_a × ω_b, ω_a × ω_b), in place."""
    out[0] += scale * (a[4] * b[2] - a[5] * b[1] + a[1] * b[5] - a[2] * b[4])
    out[1] += scale * (a[5] * b[0] - a[3] * b[2] + a[2] * b[3] - a[0] * b[5])
    out[2] += scale * (a[3] * b[1] - a[4] * b[0] + a[0] * b[4] - a[1] * b[3])
    out[3] += scale * (a[4] * b[5] - a[5] * b[4])
    out[4] += scale * (a[5] * b[3] - a[3] * b[5])
    out[5] += scale * (a[3] * b[4] - a[4] * b[3])


@njit(cache=True)
def _mm(A, B, out):
    """out = A B for small matrices (no BLAS call), A's zero entries skipped (a section's
    inertia is mostly zeros): each out[i, j] is the sum over k in increasing order of the
    nonzero products, the same value as the dense sum for finite B."""
    m = B.shape[1]
    for i in range(A.shape[0]):
        for j in range(m):
            out[i, j] = 0.0
        for k in range(A.shape[1]):
            a = A[i, k]
            if a == 0.0:
                continue
            for j in range(m):
                out[i, j] += a * B[k, j]


@njit(cache=True)
def _mv(A, x, out):
    """out = A x (no BLAS call), A's zero entries skipped as in :func:`_mm`."""
    for i in range(A.shape[0]):
        acc = 0.0
        for k in range(A.shape[1]):
            a = A[i, k]
            if a != 0.0:
                acc += a * x[k]
        out[i] = acc


@njit(cache=True)
def _exp_into(om, R, p):
    """(R, p) = exp(Ω̂) written into R (3, 3), p (3,): R = I + s₁ w^ + s₂ w^²,
    p = J_l v = v + s₂ w × v + s₃ w × (w × v), s_m of :func:`locodyn.lie.so3.trig_series`."""
    w0, w1, w2 = om[3], om[4], om[5]
    theta = math.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
    s1 = so3.trig_series(theta, 1)
    s2 = so3.trig_series(theta, 2)
    s3 = so3.trig_series(theta, 3)
    t2 = theta * theta
    # w^² = w wᵀ − θ² I
    R[0, 0] = 1.0 + s2 * (w0 * w0 - t2)
    R[1, 1] = 1.0 + s2 * (w1 * w1 - t2)
    R[2, 2] = 1.0 + s2 * (w2 * w2 - t2)
    R[0, 1] = -s1 * w2 + s2 * w0 * w1
    R[1, 0] = s1 * w2 + s2 * w0 * w1
    R[0, 2] = s1 * w1 + s2 * w0 * w2
    R[2, 0] = -s1 * w1 + s2 * w0 * w2
    R[1, 2] = -s1 * w0 + s2 * w1 * w2
    R[2, 1] = s1 * w0 + s2 * w1 * w2
    v0, v1, v2 = om[0], om[1], om[2]
    c0 = w1 * v2 - w2 * v1
    c1 = w2 * v0 - w0 * v2
    c2 = w0 * v1 - w1 * v0
    p[0] = v0 + s2 * c0 + s3 * (w1 * c2 - w2 * c1)
    p[1] = v1 + s2 * c1 + s3 * (w2 * c0 - w0 * c2)
    p[2] = v2 + s2 * c2 + s3 * (w0 * c1 - w1 * c0)


@njit(cache=True)
def _cross(a0, a1, a2, b0, b1, b2):
    """a × b of two 3-vectors given by their components (a tuple)."""
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(cache=True)
def dexp_matrix_into(om, T):
    """T (6, 6) ← dexp_{−Ω} = Σ_k (−ad_Ω)^k/(k+1)! in closed form (the body-frame tangent map
    of a Magnus step Ω = (v, ω), linear part first; dimensionless, m in the off-diagonal block).

    With ξ = −Ω = (ρ, φ), θ = |φ|, it is Barfoot's SE(3) left Jacobian of ξ (Barfoot & Furgale
    2014, :func:`locodyn.lie.se3.dexp` at −Ω), T = [[J_l(φ), Q(ρ, φ)], [0, J_l(φ)]]:

        J_l = I + s₂ φ^ + s₃ φ^²,
        Q = ½ ρ^ + s₃ (φ^ρ^ + ρ^φ^ + φ^ρ^φ^) + s₄ (φ^²ρ^ + ρ^φ^² − 3 φ^ρ^φ^)
            + (½ s₄ − 3/2 s₅) (φ^ρ^φ^² + φ^²ρ^φ^),

    s_m(θ) = Σ_n (−θ²)ⁿ/(2n + m)! of :func:`locodyn.lie.so3.trig_series` (its Taylor series
    below θ = 2 rad, the closed forms in sin θ, cos θ above: no cancellation as θ → 0). Written
    column by column with cross products (no temporaries)."""
    r0, r1, r2 = -om[0], -om[1], -om[2]
    f0, f1, f2 = -om[3], -om[4], -om[5]
    theta = math.sqrt(f0 * f0 + f1 * f1 + f2 * f2)
    s2 = so3.trig_series(theta, 2)
    s3 = so3.trig_series(theta, 3)
    s4 = so3.trig_series(theta, 4)
    s5 = so3.trig_series(theta, 5)
    c5 = 0.5 * s4 - 1.5 * s5
    for j in range(3):
        y0, y1, y2 = 0.0, 0.0, 0.0
        if j == 0:
            y0 = 1.0
        elif j == 1:
            y1 = 1.0
        else:
            y2 = 1.0
        # J_l y = y + s₂ φ × y + s₃ φ × (φ × y)
        py = _cross(f0, f1, f2, y0, y1, y2)
        ppy = _cross(f0, f1, f2, py[0], py[1], py[2])
        # the products of Q: ρy, φρy, ρφy, φρφy, φ²ρy, ρφ²y, φρφ²y, φ²ρφy
        ry = _cross(r0, r1, r2, y0, y1, y2)
        pry = _cross(f0, f1, f2, ry[0], ry[1], ry[2])
        rpy = _cross(r0, r1, r2, py[0], py[1], py[2])
        prpy = _cross(f0, f1, f2, rpy[0], rpy[1], rpy[2])
        ppry = _cross(f0, f1, f2, pry[0], pry[1], pry[2])
        rppy = _cross(r0, r1, r2, ppy[0], ppy[1], ppy[2])
        prppy = _cross(f0, f1, f2, rppy[0], rppy[1], rppy[2])
        pprpy = _cross(f0, f1, f2, prpy[0], prpy[1], prpy[2])
        yy = (y0, y1, y2)
        for i in range(3):
            jl = yy[i] + s2 * py[i] + s3 * ppy[i]
            T[i, j] = jl
            T[i + 3, j + 3] = jl
            T[i + 3, j] = 0.0
            T[i, j + 3] = (0.5 * ry[i] + s3 * (pry[i] + rpy[i] + prpy[i])
                           + s4 * (ppry[i] + rppy[i] - 3.0 * prpy[i])
                           + c5 * (prppy[i] + pprpy[i]))


@njit(cache=True)
def _dexp_apply(om, X, out, T, first=0):
    """out = dexp_{−Ω} X (6, m) on the columns j ≥ ``first`` (out's columns before it are not
    written: X's are zero there), T = dexp_{−Ω} in closed form (:func:`dexp_matrix_into`;
    T (6, 6) a work array it is left holding): out = [J_l x_v + Q x_ω; J_l x_ω]."""
    dexp_matrix_into(om, T)
    m = X.shape[1]
    for j in range(first, m):
        x0, x1, x2, x3, x4, x5 = X[0, j], X[1, j], X[2, j], X[3, j], X[4, j], X[5, j]
        for i in range(3):
            out[i, j] = (T[i, 0] * x0 + T[i, 1] * x1 + T[i, 2] * x2 + T[i, 3] * x3
                         + T[i, 4] * x4 + T[i, 5] * x5)
            out[i + 3, j] = T[i + 3, 3] * x3 + T[i + 3, 4] * x4 + T[i + 3, 5] * x5


@njit(cache=True)
def _dexp_rate_into(om, omd, bot, top, new_top, new_bot):
    """bot = ν = T Ω̇, top = (dT/dt) Ω̇ (see :func:`dexp_rate`); new_top, new_bot: work (6,)
    (unused: the Horner sums are held in scalars)."""
    norm = (math.sqrt(om[0] * om[0] + om[1] * om[1] + om[2] * om[2])
            + math.sqrt(om[3] * om[3] + om[4] * om[4] + om[5] * om[5]))
    N = _series_terms(norm)
    # Horner from k = N down to 0 with c_k = 1/(k+1)!: y = c_k x + B y, x = [0; Ω̇]
    c = 1.0
    for k in range(2, N + 2):
        c /= k
    a0, a1, a2, a3, a4, a5 = om[0], om[1], om[2], om[3], om[4], om[5]
    d0, d1, d2, d3, d4, d5 = omd[0], omd[1], omd[2], omd[3], omd[4], omd[5]
    t0 = t1 = t2 = t3 = t4 = t5 = 0.0
    b0, b1, b2, b3, b4, b5 = c * d0, c * d1, c * d2, c * d3, c * d4, c * d5
    for k in range(N - 1, -1, -1):
        c *= k + 2
        # top ← −ad_Ω top − ad_Ω̇ bot, bot ← c_k Ω̇ − ad_Ω bot (_ad_add's terms, in its order)
        u0 = (0.0 + -1.0 * (a4 * t2 - a5 * t1 + a1 * t5 - a2 * t4)) \
            + -1.0 * (d4 * b2 - d5 * b1 + d1 * b5 - d2 * b4)
        u1 = (0.0 + -1.0 * (a5 * t0 - a3 * t2 + a2 * t3 - a0 * t5)) \
            + -1.0 * (d5 * b0 - d3 * b2 + d2 * b3 - d0 * b5)
        u2 = (0.0 + -1.0 * (a3 * t1 - a4 * t0 + a0 * t4 - a1 * t3)) \
            + -1.0 * (d3 * b1 - d4 * b0 + d0 * b4 - d1 * b3)
        u3 = (0.0 + -1.0 * (a4 * t5 - a5 * t4)) + -1.0 * (d4 * b5 - d5 * b4)
        u4 = (0.0 + -1.0 * (a5 * t3 - a3 * t5)) + -1.0 * (d5 * b3 - d3 * b5)
        u5 = (0.0 + -1.0 * (a3 * t4 - a4 * t3)) + -1.0 * (d3 * b4 - d4 * b3)
        n0 = c * d0 + -1.0 * (a4 * b2 - a5 * b1 + a1 * b5 - a2 * b4)
        n1 = c * d1 + -1.0 * (a5 * b0 - a3 * b2 + a2 * b3 - a0 * b5)
        n2 = c * d2 + -1.0 * (a3 * b1 - a4 * b0 + a0 * b4 - a1 * b3)
        n3 = c * d3 + -1.0 * (a4 * b5 - a5 * b4)
        n4 = c * d4 + -1.0 * (a5 * b3 - a3 * b5)
        n5 = c * d5 + -1.0 * (a3 * b4 - a4 * b3)
        t0, t1, t2, t3, t4, t5 = u0, u1, u2, u3, u4, u5
        b0, b1, b2, b3, b4, b5 = n0, n1, n2, n3, n4, n5
    top[0], top[1], top[2], top[3], top[4], top[5] = t0, t1, t2, t3, t4, t5
    bot[0], bot[1], bot[2], bot[3], bot[4], bot[5] = b0, b1, b2, b3, b4, b5


@njit(cache=True)
def dexp_rate(om, omd):
    """(ν, (dT/dt) Ω̇) for T = dexp_{−Ω}: ν = T Ω̇ (6,) and the derivative of T along Ω̇
    applied to Ω̇ (6,), by the block series f([[Z, Ż], [0, Z]]) [0; Ω̇], Z = −ad_Ω, Ż = −ad_Ω̇."""
    nu, tdot = np.empty(6), np.empty(6)
    _dexp_rate_into(om, omd, nu, tdot, np.empty(6), np.empty(6))
    return nu, tdot


@njit(cache=True)
def forward(q, qdot, h, Phi_m, xi0_m, R, p, J, eta, etadot, free=False):
    """Section poses, Jacobians, twists and velocity-product accelerations at the S + 1 nodes.

    Args:
        q, qdot: (n,) GVS coordinates and rates. With a free base, q = (0₆, q_s) and
            q̇ = (η₀, q̇_s): η₀ the head's twist (head frame), Φ's first 6 columns zero.
        h: (S,) step lengths (m).
        Phi_m: (S, 2, 6, n) Φ at each step's two Gauss points; xi0_m: (S, 2, 6) ξ₀ there.
        R, p: (S+1, 3, 3), (S+1, 3) out: section frames in the base (= world) frame (m).
        J: (S+1, 6, n) out: body Jacobians (section frame; m, rad per unit of q̇).
        eta, etadot: (S+1, 6) out: η = J q̇ (m/s, rad/s) and J̇ q̇ (m/s², rad/s²).
        free: the base (X = 0) is a free head: poses are then in the head frame and J's first
            6 columns are the head's, J₀ = [I₆, 0], η(0) = η₀.
    """
    S = h.shape[0]
    n = q.shape[0]
    # a free head's 6 columns of Φ are zero: S = ∂Ω/∂q and dexp_{−Ω} S are zero there
    head = 6 if free else 0
    R[0] = np.eye(3)
    p[0] = 0.0
    J[0] = 0.0
    eta[0] = 0.0
    etadot[0] = 0.0
    if free:
        for i in range(6):
            J[0, i, i] = 1.0
            eta[0, i] = qdot[i]
    Sm = np.empty((6, n))
    TS = np.empty((6, n + 1))
    Y = np.empty((6, n + 1))
    xi1 = np.empty(6)
    xi2 = np.empty(6)
    dxi1 = np.empty(6)
    dxi2 = np.empty(6)
    om = np.empty(6)
    omd = np.empty(6)
    omdd = np.zeros(6)
    col1 = np.empty(6)
    col2 = np.empty(6)
    tmp = np.empty(6)
    R3 = np.empty((3, 3))
    Tm = np.empty((6, 6))
    Rs = np.empty((3, 3))
    ps = np.empty(3)
    nu, tdot, w1, w2 = np.empty(6), np.empty(6), np.empty(6), np.empty(6)
    for s in range(S):
        hs = h[s]
        c = SQRT3 * hs * hs / 12.0
        P1 = Phi_m[s, 0]
        P2 = Phi_m[s, 1]
        _mv(P1, q, xi1)
        _mv(P2, q, xi2)
        xi1 += xi0_m[s, 0]
        xi2 += xi0_m[s, 1]
        _mv(P1, qdot, dxi1)
        _mv(P2, qdot, dxi2)
        # Magnus: Ω = h/2 (ξ₁ + ξ₂) + (√3h²/12) ad_ξ₁ ξ₂ and S = ∂Ω/∂q
        for i in range(6):
            om[i] = 0.5 * hs * (xi1[i] + xi2[i])
        _ad_add(xi1, xi2, c, om)
        for j in range(head):
            for i in range(6):
                Sm[i, j] = 0.0
        for j in range(head, n):
            for i in range(6):
                col1[i] = P1[i, j]
                col2[i] = P2[i, j]
                Sm[i, j] = 0.5 * hs * (col1[i] + col2[i])
            tmp[:] = 0.0
            _ad_add(xi1, col2, c, tmp)
            _ad_add(xi2, col1, -c, tmp)
            for i in range(6):
                Sm[i, j] += tmp[i]
        _mv(Sm, qdot, omd)
        # Ω̈ = (√3h²/6) ad_ξ̇₁ ξ̇₂ (q̈ = 0)
        omdd[:] = 0.0
        _ad_add(dxi1, dxi2, 2.0 * c, omdd)
        # g₊ = g exp(Ω̂)
        _exp_into(om, Rs, ps)
        _mv(R[s], ps, tmp[:3])
        for i in range(3):
            p[s + 1, i] = p[s, i] + tmp[i]
        _mm(R[s], Rs, R3)
        R[s + 1] = R3
        # J₊ = Ad_{exp(−Ω)} J + dexp_{−Ω} S ;  η₊ = Ad η + ν ;
        # η̇₊ = Ad η̇ − ad_ν η₊ + Ṫ Ω̇ + T Ω̈   (T = dexp_{−Ω} in closed form, on [S | Ω̈])
        for i in range(6):
            for j in range(n):
                Y[i, j] = Sm[i, j]
            Y[i, n] = omdd[i]
        _dexp_apply(om, Y, TS, Tm, head)
        _dexp_rate_into(om, omd, nu, tdot, w1, w2)
        for j in range(head):
            for i in range(6):
                col1[i] = J[s, i, j]
            motion_to_child(Rs, ps, col1, col2)
            for i in range(6):
                J[s + 1, i, j] = col2[i]
        for j in range(head, n):
            for i in range(6):
                col1[i] = J[s, i, j]
            motion_to_child(Rs, ps, col1, col2)
            for i in range(6):
                J[s + 1, i, j] = col2[i] + TS[i, j]
        motion_to_child(Rs, ps, eta[s], tmp)
        for i in range(6):
            eta[s + 1, i] = tmp[i] + nu[i]
        motion_to_child(Rs, ps, etadot[s], tmp)
        tdot += tmp
        _ad_add(nu, eta[s + 1], -1.0, tdot)
        for i in range(6):
            etadot[s + 1, i] = tdot[i] + TS[i, n]


@njit(cache=True)
def assemble(q, qdot, h, Phi_m, xi0_m, Mw, Mg, gravity, tip_world, tip_body, R, p, J, eta,
             etadot, M, b, Q, free=False):
    """M(q), b(q, q̇) and the external generalised force Q(q) (gravity + tip loads).

    Args:
        q, qdot, h, Phi_m, xi0_m: as :func:`forward`.
        Mw: (S+1, 6, 6) quadrature-weighted inertia at the nodes: w_k 𝓜(Y_k) (kg, kg m²), plus
            a tip body's spatial inertia (about the tip section's origin, tip frame) at node S;
            with an added mass 𝓐 (an ideal fluid), w_k (𝓜 + 𝓐)(Y_k): it enters M and b only.
        Mg: (S+1, 6, 6) the same for the rigid inertia w_k 𝓜(Y_k) alone (+ the tip body): the
            weight (gravity Q and V; an added mass has no weight). ``Mw`` itself when there is
            no added mass.
        gravity: (3,) world gravity (m/s²).
        tip_world: (6,) dead tip load (F, τ) in the world frame (N, N m), τ about the tip point.
        tip_body: (6,) tip wrench in the tip section frame (N, N m).
        R, p, J, eta, etadot: work arrays of :func:`forward` (filled).
        M: (n, n), b: (n,), Q: (n,) out.
        free: a free head (see :func:`forward`); ``gravity`` and ``tip_world`` are then given in
            the head frame and V is relative to the head's origin.

    Returns:
        The gravity potential energy V = −gᵀ Σ_k (m_k p_k + R_k m_k c_k) (J).
    """
    forward(q, qdot, h, Phi_m, xi0_m, R, p, J, eta, etadot, free)
    n = q.shape[0]
    M[:, :] = 0.0
    b[:] = 0.0
    Q[:] = 0.0
    V = 0.0
    MJ = np.empty((6, n))
    f = np.empty(6)
    hk = np.empty(6)
    a = np.empty(6)
    for k in range(R.shape[0]):
        Mk = Mw[k]
        Gk = Mg[k]
        if Mk[0, 0] == 0.0 and Mk[3, 3] == 0.0:
            continue
        Jk = J[k]
        _mm(Mk, Jk, MJ)
        # M += Jᵀ (𝓜 + 𝓐) J  (𝓐 = 0 without an added mass)
        for i in range(n):
            for j in range(i, n):
                acc = 0.0
                for l in range(6):
                    acc += Jk[l, i] * MJ[l, j]
                M[i, j] += acc
        # f = 𝓜' η̇ − ad_ηᵀ 𝓜' η, 𝓜' = 𝓜 + 𝓐 (Kirchhoff's, for any symmetric 𝓜')
        # (−ad_ηᵀ h = ad*_η h = (ω × h_v, ω × h_ω + v × h_v))
        _mv(Mk, eta[k], hk)
        _mv(Mk, etadot[k], f)
        e = eta[k]
        f[0] += e[4] * hk[2] - e[5] * hk[1]
        f[1] += e[5] * hk[0] - e[3] * hk[2]
        f[2] += e[3] * hk[1] - e[4] * hk[0]
        f[3] += e[4] * hk[5] - e[5] * hk[4] + e[1] * hk[2] - e[2] * hk[1]
        f[4] += e[5] * hk[3] - e[3] * hk[5] + e[2] * hk[0] - e[0] * hk[2]
        f[5] += e[3] * hk[4] - e[4] * hk[3] + e[0] * hk[1] - e[1] * hk[0]
        Rk = R[k]
        for i in range(3):
            a[i] = Rk[0, i] * gravity[0] + Rk[1, i] * gravity[1] + Rk[2, i] * gravity[2]
            a[i + 3] = 0.0
        # the weight of the rigid inertia only (Mg): an added mass has none
        _mv(Gk, a, hk)
        # b += Jᵀ ((𝓜+𝓐) η̇ − ad_ηᵀ (𝓜+𝓐) η),  Q += Jᵀ 𝓜 (Rᵀ g, 0)
        for i in range(n):
            accb = 0.0
            accq = 0.0
            for l in range(6):
                accb += Jk[l, i] * f[l]
                accq += Jk[l, i] * hk[l]
            b[i] += accb
            Q[i] += accq
        # V −= gᵀ (m p + R m c), m c = vee of the block m c^
        mc0, mc1, mc2 = Gk[5, 1], Gk[3, 2], Gk[4, 0]
        for i in range(3):
            V -= gravity[i] * (Gk[0, 0] * p[k, i] + Rk[i, 0] * mc0 + Rk[i, 1] * mc1
                               + Rk[i, 2] * mc2)
    for i in range(n):
        for j in range(i):
            M[i, j] = M[j, i]
    S = R.shape[0] - 1
    # Q += J(L)ᵀ [(Rᵀ F, Rᵀ τ) + W_tip]
    RS = R[S]
    for i in range(3):
        a[i] = (RS[0, i] * tip_world[0] + RS[1, i] * tip_world[1] + RS[2, i] * tip_world[2]
                + tip_body[i])
        a[i + 3] = (RS[0, i] * tip_world[3] + RS[1, i] * tip_world[4] + RS[2, i] * tip_world[5]
                    + tip_body[i + 3])
    for i in range(n):
        acc = 0.0
        for l in range(6):
            acc += J[S, l, i] * a[l]
        Q[i] += acc
    return V


__all__ = ["SERIES_TOL", "assemble", "dexp_matrix_into", "dexp_rate", "forward"]
