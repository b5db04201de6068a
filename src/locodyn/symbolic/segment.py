"""The Cosserat segment joint on CasADi SX: the twin of
:func:`locodyn.model.joints.cosserat_segment.write_state`.

For a segment of parameters ℓ, ξ₀, B (:class:`~locodyn.model.joints.cosserat_segment.Segment`)
at a symbolic configuration q (k,) and X = ℓ ξ₀ + ℓ B q = (v, ω), θ = |ω| (rad):

* g_joint(q) = exp_SE(3)(X^) = (1 + s₁ ω^ + s₂ ω^², (1 + s₂ ω^ + s₃ ω^²) v);
* S(q) = T(X) ℓ B, T(X) = dexp_{−X} = Σ_{n≤4} a_n(θ) ad_Xⁿ (Renda et al. 2018, eq. 12, the odd
  coefficients with their sign changed: the module docstring of ``cosserat_segment``);
* the bias Ṡ q̇ = (d/dt T(X)) Ẋ at fixed q̇, Ẋ = Z = ℓ B q̇, in the closed form of the kernel.

The s_m are :func:`locodyn.symbolic._spatial.trig_series` of t = θ² = ω·ω, a polynomial of q:
no square root of t enters below the series' switch, so every expression here and its
derivatives of every order are regular at θ = 0 (a straight, untwisted segment). The
equations are the kernel's line for line (same coefficients, same series, same switch), so the
twin's values agree with the state table to rounding.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from locodyn.symbolic import _spatial as sp


@dataclass(frozen=True)
class SegmentAt:
    """One segment at a configuration: X (6, 1) SX, the twist exponent ℓ ξ(q) ((linear,
    angular): m, rad); R (3, 3), p (3, 1) (m): g_joint(q), the tip (body frame) in the segment's
    start (joint frame); S (6, k): S(q) in the body frame; LB (6, k) DM: ℓ B; ``a`` [5] the
    coefficients a_n(θ) of T(X) (a₀ = 1), ``b`` [5] their rate factors b_n = a_n'(θ)/θ (b₀ = 0)."""

    X: ca.SX
    R: ca.SX
    p: ca.SX
    S: ca.SX
    LB: ca.DM
    a: list
    b: list

    def bias(self, qd):
        """Ṡ q̇ (6, 1) in the body frame (m/s², rad/s²) for the joint's rates ``qd`` (k, 1):
        ``write_state``'s bias."""
        X, a, b = self.X, self.a, self.b
        # Z = Ẋ = ℓ B q̇;  ȧ_n = b_n (ω · ω̇)
        Z = ca.mtimes(self.LB, qd)
        rate = ca.dot(X[3:6], Z[3:6])
        # w_n = ad_Xⁿ Z, u_m = ad_Z w_m (ad_Z Z = 0)
        w = [Z]
        for _ in range(4):
            w.append(sp.cross_motion(X, w[-1]))
        u = [None] + [sp.cross_motion(Z, w[m]) for m in range(1, 4)]
        x1 = sp.cross_motion(X, u[1])
        x2 = sp.cross_motion(X, u[2])
        x11 = sp.cross_motion(X, x1)
        # Ṡ q̇ = Σ_n b_n (ω·ω̇) w_n + a₂ u₁ + a₃ (u₂ + ad_X u₁) + a₄ (u₃ + ad_X u₂ + ad_X² u₁)
        total = b[1] * rate * w[1]
        for n in range(2, 5):
            total = total + b[n] * rate * w[n]
        return total + a[2] * u[1] + a[3] * (u[2] + x1) + a[4] * (u[3] + x2 + x11)


def tangent_coefficients(t):
    """(a [5], b [5], s [8]): a_n of T(X) = Σ_{n≤4} a_n ad_Xⁿ and b_n = a_n'(θ)/θ as expressions
    of t = θ² (rad²), the twin of ``cosserat_segment.tangent_coefficients``, and the s_m(θ) they
    are made of (s[1] … s[7]; s[0] None), which exp and J_l share."""
    s = [None] + [sp.trig_series(t, m) for m in range(1, 8)]
    # Renda et al. (2018) eq. 12 with ad → −ad, in the s_m of trig_series
    a = [ca.SX(1.0), -(4.0 * s[2] - s[1]) / 2.0, (5.0 * s[3] - s[2]) / 2.0, -(s[3] - 2.0 * s[4]) / 2.0,
         (s[4] - 3.0 * s[5]) / 2.0]
    # d_m = s_m'(θ)/θ = m s_{m+2} − s_{m+1}
    d = [None] + [m * s[m + 2] - s[m + 1] for m in range(1, 6)]
    b = [ca.SX(0.0), -(4.0 * d[2] - d[1]) / 2.0, (5.0 * d[3] - d[2]) / 2.0, -(d[3] - 2.0 * d[4]) / 2.0,
         (d[4] - 3.0 * d[5]) / 2.0]
    return a, b, s


def segment_at(segment, q, iq) -> SegmentAt:
    """The segment ``segment`` (a :class:`~locodyn.model.joints.cosserat_segment.Segment`) at
    its coordinates q[iq:iq+k] (strains: 1/m for bend and torsion, dimensionless for stretch and
    shear) of the configuration ``q`` (nq, 1), SX or DM."""
    k = segment.k
    LB = ca.DM(segment.length * np.asarray(segment.basis, dtype=np.float64))
    # X = ℓ ξ₀ + ℓ B q
    X = ca.DM(segment.length * np.asarray(segment.reference_strain, dtype=np.float64)) + ca.mtimes(
        LB, q[iq : iq + k])
    v, w = X[0:3], X[3:6]
    t = ca.dot(w, w)
    a, b, s = tangent_coefficients(t)
    # exp ω^ = 1 + s₁ ω^ + s₂ ω^²,  p = J_l(ω) v = (1 + s₂ ω^ + s₃ ω^²) v  (Barfoot)
    W = sp.hat(w)
    W2 = ca.mtimes(W, W)
    R = ca.DM.eye(3) + s[1] * W + s[2] * W2
    p = v + s[2] * ca.mtimes(W, v) + s[3] * ca.mtimes(W2, v)
    # S = T(X) ℓB = Σ_n a_n ad_Xⁿ ℓB, column by column
    cols = []
    for c in range(k):
        y = LB[:, c]
        col = y
        for n in range(1, 5):
            y = sp.cross_motion(X, y)
            col = col + a[n] * y
        cols.append(col)
    return SegmentAt(X=X, R=R, p=p, S=ca.horzcat(*cols), LB=LB, a=a, b=b)
