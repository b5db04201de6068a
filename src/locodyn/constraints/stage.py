"""The compiled constraint stage of the simulator: ideal constraints J_c(q) v = 0 by their
multipliers, on top of the articulated (hybrid) solve.

With the rows of :mod:`locodyn.constraints.program`, at each integrator stage:

1. the unconstrained hybrid solve gives v̇₀ (gait-imposed joints keep their r̈);
2. each row k's dual force (a unit multiplier) applied alone, with v = 0 and no gravity, gives
   the response G_k = H J_kᵀ (H the hybrid inverse inertia: zero on imposed joints);
3. the multipliers solve (J_c G) λ = −J̇_c v − J_c v̇₀ − 2α J_c v − α² φ (Baumgarte with rate α,
   1/s; α = 0: the exact index-1 form J_c v̇ + J̇_c v = 0), J_c G = J_c H J_cᵀ symmetric positive
   semi-definite, by a Cholesky factorisation with diagonal pivoting: dependent rows (a redundant
   wheel, a planar loop closed in 3D) get zero multipliers, never a singular solve;
4. by linearity in the constraint forces, v̇ = v̇₀ + Σ λ_k G_k, and the same for the imposed
   joints' τ and the joint wrenches (each response solve gives its own); the forces Σ λ_k (dual
   force k) join the external wrenches.

Every function reads the stage's kinematics (world poses W_R_B, W_p_B and body twists; the body
frame's bias acceleration at v̇ = 0 for J̇_c v) and allocates nothing.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from locodyn.algorithms._spatial import cholesky_solve_in_place
from locodyn.constraints.program import (
    ANGULAR,
    C_D,
    C_OFFSET,
    C_RATIO,
    C_SA,
    C_SB,
    C_TARGET,
    COUPLING,
    FRAME_BODY,
    K_A,
    K_B,
    K_FRAME,
    K_HOLO,
    K_IQJ,
    K_IQM,
    K_IVJ,
    K_IVM,
    K_KIND,
    LINEAR,
    ROLLING,
    ROLLING_LATERAL,
)
from locodyn.forces.base import add_point_force
from locodyn.model.layout import (
    VARIABLE_SUBSPACE,
    body_flags,
    body_parent,
    has_variable_subspace,
    joint_bias,
    joint_nv,
    joint_v_start,
    motion_subspace,
    nbodies,
)

#: a pivot of J_c H J_cᵀ below this fraction of its largest diagonal marks a dependent row
PIVOT_TOL = 1e-12


@njit(cache=True, inline="always")
def _direction(ci, cr, k, W_R_B):
    """The row's unit direction in world axes: d, or R_A d for a body-frame direction."""
    d0, d1, d2 = cr[k, C_D], cr[k, C_D + 1], cr[k, C_D + 2]
    if ci[k, K_FRAME] == FRAME_BODY:
        R = W_R_B[ci[k, K_A]]
        return (R[0, 0] * d0 + R[0, 1] * d1 + R[0, 2] * d2, R[1, 0] * d0 + R[1, 1] * d1 + R[1, 2] * d2,
                R[2, 0] * d0 + R[2, 1] * d1 + R[2, 2] * d2)
    return d0, d1, d2


@njit(cache=True, inline="always")
def _point_motion(W_R_B, nu, i, s0, s1, s2):
    """(v_p, ω) world axes of point s (body frame) of body i under the body twists nu (nb, 6):
    v_p = R (V + Ω × s), ω = R Ω."""
    R = W_R_B[i]
    V0, V1, V2, O0, O1, O2 = nu[i, 0], nu[i, 1], nu[i, 2], nu[i, 3], nu[i, 4], nu[i, 5]
    b0, b1, b2 = V0 + O1 * s2 - O2 * s1, V1 + O2 * s0 - O0 * s2, V2 + O0 * s1 - O1 * s0
    return (R[0, 0] * b0 + R[0, 1] * b1 + R[0, 2] * b2, R[1, 0] * b0 + R[1, 1] * b1 + R[1, 2] * b2,
            R[2, 0] * b0 + R[2, 1] * b1 + R[2, 2] * b2, R[0, 0] * O0 + R[0, 1] * O1 + R[0, 2] * O2,
            R[1, 0] * O0 + R[1, 1] * O1 + R[1, 2] * O2, R[2, 0] * O0 + R[2, 1] * O1 + R[2, 2] * O2)


@njit(cache=True, inline="always")
def _rolling_frame(ci, cr, k, W_R_B):
    """A rolling wheel's contact frame (world): t (towards the ground, in the wheel's plane), the
    row direction d (ℓ for the lateral row, f for the rolling one), e = R axle, n, and |w_t|,
    |w_f|: t = w_t/|w_t|, w_t = n − (n·e) e; f = w_f/|w_f|, w_f = e × n; ℓ = n × f."""
    R = W_R_B[ci[k, K_A]]
    a0, a1, a2 = cr[k, C_D], cr[k, C_D + 1], cr[k, C_D + 2]
    e0 = R[0, 0] * a0 + R[0, 1] * a1 + R[0, 2] * a2
    e1 = R[1, 0] * a0 + R[1, 1] * a1 + R[1, 2] * a2
    e2 = R[2, 0] * a0 + R[2, 1] * a1 + R[2, 2] * a2
    n0, n1, n2 = cr[k, C_SB], cr[k, C_SB + 1], cr[k, C_SB + 2]
    ne = n0 * e0 + n1 * e1 + n2 * e2
    w0, w1, w2 = n0 - ne * e0, n1 - ne * e1, n2 - ne * e2
    nt = np.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
    t0, t1, t2 = w0 / nt, w1 / nt, w2 / nt
    g0, g1, g2 = e1 * n2 - e2 * n1, e2 * n0 - e0 * n2, e0 * n1 - e1 * n0
    nf = np.sqrt(g0 * g0 + g1 * g1 + g2 * g2)
    f0, f1, f2 = g0 / nf, g1 / nf, g2 / nf
    if ci[k, K_FRAME] == ROLLING_LATERAL:
        d0, d1, d2 = n1 * f2 - n2 * f1, n2 * f0 - n0 * f2, n0 * f1 - n1 * f0
    else:
        d0, d1, d2 = f0, f1, f2
    return t0, t1, t2, d0, d1, d2, e0, e1, e2, n0, n1, n2, nt, nf, f0, f1, f2


@njit(cache=True)
def row_values(ci, cr, W_R_B, nu, x, out):
    """out[k] = J_k x for the generalized vector x (nv,) whose body twists are nu (nb, 6)
    (:func:`locodyn.algorithms.kinematics.body_twists_into` of x): with x = v, the rows' values."""
    for k in range(ci.shape[0]):
        kind = ci[k, K_KIND]
        if kind == COUPLING:
            # q̇_j − ratio q̇_m
            out[k] = x[ci[k, K_IVJ]] - cr[k, C_RATIO] * x[ci[k, K_IVM]]
            continue
        if kind == ROLLING:
            # d · v_C, v_C = v_centre + ρ t × ω (world)
            t0, t1, t2, d0, d1, d2, e0, e1, e2, n0, n1, n2, nt, nf, f0, f1, f2 = _rolling_frame(ci, cr, k, W_R_B)
            v0, v1, v2, w0, w1, w2 = _point_motion(W_R_B, nu, ci[k, K_A], cr[k, C_SA], cr[k, C_SA + 1],
                                                   cr[k, C_SA + 2])
            rho = cr[k, C_TARGET]
            out[k] = (d0 * (v0 + rho * (t1 * w2 - t2 * w1)) + d1 * (v1 + rho * (t2 * w0 - t0 * w2))
                      + d2 * (v2 + rho * (t0 * w1 - t1 * w0)))
            continue
        d0, d1, d2 = _direction(ci, cr, k, W_R_B)
        a, b = ci[k, K_A], ci[k, K_B]
        va0, va1, va2, wa0, wa1, wa2 = _point_motion(W_R_B, nu, a, cr[k, C_SA], cr[k, C_SA + 1], cr[k, C_SA + 2])
        if b >= 0:
            vb0, vb1, vb2, wb0, wb1, wb2 = _point_motion(W_R_B, nu, b, cr[k, C_SB], cr[k, C_SB + 1], cr[k, C_SB + 2])
            va0, va1, va2, wa0, wa1, wa2 = va0 - vb0, va1 - vb1, va2 - vb2, wa0 - wb0, wa1 - wb1, wa2 - wb2
        # d · (v_A − v_B)  or  d · (ω_A − ω_B)
        out[k] = d0 * va0 + d1 * va1 + d2 * va2 if kind == LINEAR else d0 * wa0 + d1 * wa1 + d2 * wa2


@njit(cache=True)
def bias_accelerations_into(ints, reals, P_R_B, P_p_B, nu, v, acc):
    """acc (nb, 6): each body's spatial acceleration in its own frame at v̇ = 0,
    a_i = Ad⁻¹_{g_λi} a_λ + ν_i × S_i q̇_i (Featherstone eq. 5.7 with q̈ = 0), a_root = ν_0 × S_0 q̇_0
    (the root's parent, the world, does not move; no gravity); + Ṡ_i q̇_i for a joint whose S
    depends on q (``reals`` then the state table, its ``joint_bias``)."""
    variable = has_variable_subspace(ints)
    for i in range(nbodies(ints)):
        par = body_parent(ints, i)
        if par >= 0:
            # Ad⁻¹ a_λ = (Rᵀ (a_v − p × a_ω), Rᵀ a_ω)
            R = P_R_B[i]
            p0, p1, p2 = P_p_B[i, 0], P_p_B[i, 1], P_p_B[i, 2]
            l0 = acc[par, 0] - (p1 * acc[par, 5] - p2 * acc[par, 4])
            l1 = acc[par, 1] - (p2 * acc[par, 3] - p0 * acc[par, 5])
            l2 = acc[par, 2] - (p0 * acc[par, 4] - p1 * acc[par, 3])
            for r in range(3):
                acc[i, r] = R[0, r] * l0 + R[1, r] * l1 + R[2, r] * l2
                acc[i, 3 + r] = R[0, r] * acc[par, 3] + R[1, r] * acc[par, 4] + R[2, r] * acc[par, 5]
        else:
            for r in range(6):
                acc[i, r] = 0.0
        # + ν_i × vJ,  vJ = S_i q̇_i (body frame)
        iv, nvi = joint_v_start(ints, i), joint_nv(ints, i)
        j0 = j1 = j2 = j3 = j4 = j5 = 0.0
        for c in range(nvi):
            qd = v[iv + c]
            j0 += motion_subspace(reals, i, c) * qd
            j1 += motion_subspace(reals, i, 6 + c) * qd
            j2 += motion_subspace(reals, i, 12 + c) * qd
            j3 += motion_subspace(reals, i, 18 + c) * qd
            j4 += motion_subspace(reals, i, 24 + c) * qd
            j5 += motion_subspace(reals, i, 30 + c) * qd
        n0, n1, n2, n3, n4, n5 = nu[i, 0], nu[i, 1], nu[i, 2], nu[i, 3], nu[i, 4], nu[i, 5]
        acc[i, 0] += n4 * j2 - n5 * j1 + n1 * j5 - n2 * j4
        acc[i, 1] += n5 * j0 - n3 * j2 + n2 * j3 - n0 * j5
        acc[i, 2] += n3 * j1 - n4 * j0 + n0 * j4 - n1 * j3
        acc[i, 3] += n4 * j5 - n5 * j4
        acc[i, 4] += n5 * j3 - n3 * j5
        acc[i, 5] += n3 * j4 - n4 * j3
        if variable and body_flags(ints, i) & VARIABLE_SUBSPACE:
            for r in range(6):
                acc[i, r] += joint_bias(reals, i, r)


@njit(cache=True, inline="always")
def _point_bias(W_R_B, nu, acc, i, s0, s1, s2):
    """(a_p, α) world axes at v̇ = 0 of point s of body i: a_p = R (a_v + α_B × s + Ω × (V + Ω × s)),
    α = R α_B (the bias accelerations acc of :func:`bias_accelerations_into`)."""
    R = W_R_B[i]
    V0, V1, V2, O0, O1, O2 = nu[i, 0], nu[i, 1], nu[i, 2], nu[i, 3], nu[i, 4], nu[i, 5]
    A0, A1, A2, B0, B1, B2 = acc[i, 0], acc[i, 1], acc[i, 2], acc[i, 3], acc[i, 4], acc[i, 5]
    u0, u1, u2 = V0 + O1 * s2 - O2 * s1, V1 + O2 * s0 - O0 * s2, V2 + O0 * s1 - O1 * s0
    b0 = A0 + B1 * s2 - B2 * s1 + O1 * u2 - O2 * u1
    b1 = A1 + B2 * s0 - B0 * s2 + O2 * u0 - O0 * u2
    b2 = A2 + B0 * s1 - B1 * s0 + O0 * u1 - O1 * u0
    return (R[0, 0] * b0 + R[0, 1] * b1 + R[0, 2] * b2, R[1, 0] * b0 + R[1, 1] * b1 + R[1, 2] * b2,
            R[2, 0] * b0 + R[2, 1] * b1 + R[2, 2] * b2, R[0, 0] * B0 + R[0, 1] * B1 + R[0, 2] * B2,
            R[1, 0] * B0 + R[1, 1] * B1 + R[1, 2] * B2, R[2, 0] * B0 + R[2, 1] * B1 + R[2, 2] * B2)


@njit(cache=True, inline="always")
def _rolling_bias(ci, cr, k, W_R_B, nu, acc):
    """(J̇_c v)_k of a rolling row: d/dt (d · v_C) at v̇ = 0 = ḋ · v_C + d · (a_centre + ρ ṫ × ω
    + ρ t × α), with ė = ω × e, ṫ = (1 − t tᵀ) ẇ_t / |w_t|, ẇ_t = −(n·ė) e − (n·e) ė,
    ḟ = (1 − f fᵀ)(ė × n) / |w_f|, ℓ̇ = n × ḟ (all world)."""
    t0, t1, t2, d0, d1, d2, e0, e1, e2, n0, n1, n2, nt, nf, f0, f1, f2 = _rolling_frame(ci, cr, k, W_R_B)
    i = ci[k, K_A]
    s0, s1, s2 = cr[k, C_SA], cr[k, C_SA + 1], cr[k, C_SA + 2]
    rho = cr[k, C_TARGET]
    v0, v1, v2, w0, w1, w2 = _point_motion(W_R_B, nu, i, s0, s1, s2)
    a0, a1, a2, b0, b1, b2 = _point_bias(W_R_B, nu, acc, i, s0, s1, s2)
    # v_C = v_centre + ρ t × ω
    c0 = v0 + rho * (t1 * w2 - t2 * w1)
    c1 = v1 + rho * (t2 * w0 - t0 * w2)
    c2 = v2 + rho * (t0 * w1 - t1 * w0)
    # ė = ω × e
    de0, de1, de2 = w1 * e2 - w2 * e1, w2 * e0 - w0 * e2, w0 * e1 - w1 * e0
    nde = n0 * de0 + n1 * de1 + n2 * de2
    ne = n0 * e0 + n1 * e1 + n2 * e2
    # ṫ
    u0, u1, u2 = -nde * e0 - ne * de0, -nde * e1 - ne * de1, -nde * e2 - ne * de2
    tu = t0 * u0 + t1 * u1 + t2 * u2
    dt0, dt1, dt2 = (u0 - tu * t0) / nt, (u1 - tu * t1) / nt, (u2 - tu * t2) / nt
    # ḟ
    g0, g1, g2 = de1 * n2 - de2 * n1, de2 * n0 - de0 * n2, de0 * n1 - de1 * n0
    fg = f0 * g0 + f1 * g1 + f2 * g2
    df0, df1, df2 = (g0 - fg * f0) / nf, (g1 - fg * f1) / nf, (g2 - fg * f2) / nf
    if ci[k, K_FRAME] == ROLLING_LATERAL:
        dd0, dd1, dd2 = n1 * df2 - n2 * df1, n2 * df0 - n0 * df2, n0 * df1 - n1 * df0
    else:
        dd0, dd1, dd2 = df0, df1, df2
    # a_C = a_centre + ρ (ṫ × ω + t × α)
    x0 = a0 + rho * (dt1 * w2 - dt2 * w1 + t1 * b2 - t2 * b1)
    x1 = a1 + rho * (dt2 * w0 - dt0 * w2 + t2 * b0 - t0 * b2)
    x2 = a2 + rho * (dt0 * w1 - dt1 * w0 + t0 * b1 - t1 * b0)
    return dd0 * c0 + dd1 * c1 + dd2 * c2 + d0 * x0 + d1 * x1 + d2 * x2


@njit(cache=True)
def row_biases(ci, cr, W_R_B, nu, acc, out):
    """out[k] = (J̇_c v)_k, the rows' acceleration at v̇ = 0: d · (a_A − a_B) (+ ḋ · (v_A − v_B)
    for a body-frame d, ḋ = ω_A × d); couplings 0."""
    for k in range(ci.shape[0]):
        kind = ci[k, K_KIND]
        if kind == COUPLING:
            out[k] = 0.0
            continue
        if kind == ROLLING:
            out[k] = _rolling_bias(ci, cr, k, W_R_B, nu, acc)
            continue
        d0, d1, d2 = _direction(ci, cr, k, W_R_B)
        a, b = ci[k, K_A], ci[k, K_B]
        sa0, sa1, sa2 = cr[k, C_SA], cr[k, C_SA + 1], cr[k, C_SA + 2]
        va0, va1, va2, wa0, wa1, wa2 = _point_motion(W_R_B, nu, a, sa0, sa1, sa2)
        aa0, aa1, aa2, xa0, xa1, xa2 = _point_bias(W_R_B, nu, acc, a, sa0, sa1, sa2)
        ov0, ov1, ov2, ow0, ow1, ow2 = wa0, wa1, wa2, wa0, wa1, wa2  # ω_A, for ḋ
        if b >= 0:
            sb0, sb1, sb2 = cr[k, C_SB], cr[k, C_SB + 1], cr[k, C_SB + 2]
            vb0, vb1, vb2, wb0, wb1, wb2 = _point_motion(W_R_B, nu, b, sb0, sb1, sb2)
            ab0, ab1, ab2, xb0, xb1, xb2 = _point_bias(W_R_B, nu, acc, b, sb0, sb1, sb2)
            va0, va1, va2, wa0, wa1, wa2 = va0 - vb0, va1 - vb1, va2 - vb2, wa0 - wb0, wa1 - wb1, wa2 - wb2
            aa0, aa1, aa2, xa0, xa1, xa2 = aa0 - ab0, aa1 - ab1, aa2 - ab2, xa0 - xb0, xa1 - xb1, xa2 - xb2
        if kind == LINEAR:
            s = d0 * aa0 + d1 * aa1 + d2 * aa2
            r0, r1, r2 = va0, va1, va2
        else:
            s = d0 * xa0 + d1 * xa1 + d2 * xa2
            r0, r1, r2 = wa0, wa1, wa2
        if ci[k, K_FRAME] == FRAME_BODY:
            # ḋ = ω_A × d
            e0, e1, e2 = ov1 * d2 - ov2 * d1, ov2 * d0 - ov0 * d2, ov0 * d1 - ov1 * d0
            s += e0 * r0 + e1 * r1 + e2 * r2
        out[k] = s


@njit(cache=True)
def residuals(ci, cr, W_R_B, W_p_B, q, out):
    """out[k] = φ_k for the holonomic rows (program module), 0 for the others."""
    for k in range(ci.shape[0]):
        out[k] = 0.0
        if ci[k, K_HOLO] == 0:
            continue
        if ci[k, K_KIND] == COUPLING:
            out[k] = q[ci[k, K_IQJ]] - cr[k, C_RATIO] * q[ci[k, K_IQM]] - cr[k, C_OFFSET]
            continue
        d0, d1, d2 = _direction(ci, cr, k, W_R_B)
        s = -cr[k, C_TARGET]
        for side in range(2):
            i = ci[k, K_A] if side == 0 else ci[k, K_B]
            if i < 0:
                continue
            c = C_SA if side == 0 else C_SB
            R = W_R_B[i]
            x0, x1, x2 = cr[k, c], cr[k, c + 1], cr[k, c + 2]
            p0 = W_p_B[i, 0] + R[0, 0] * x0 + R[0, 1] * x1 + R[0, 2] * x2
            p1 = W_p_B[i, 1] + R[1, 0] * x0 + R[1, 1] * x1 + R[1, 2] * x2
            p2 = W_p_B[i, 2] + R[2, 0] * x0 + R[2, 1] * x1 + R[2, 2] * x2
            sign = 1.0 if side == 0 else -1.0
            s += sign * (d0 * p0 + d1 * p1 + d2 * p2)
        out[k] = s


@njit(cache=True)
def add_row_force(ci, cr, k, lam, W_R_B, fext, tau):
    """fext (nb, 6) and tau (nv,) += λ × row k's dual force: the force λ d at s_A on body A and
    −λ d at s_B on body B (as body-frame wrenches at the body origins: (Rᵀ f, s × Rᵀ f)), the
    torque λ d on A and −λ d on B, or λ on joint j and −λ ratio on joint m."""
    kind = ci[k, K_KIND]
    if kind == COUPLING:
        tau[ci[k, K_IVJ]] += lam
        tau[ci[k, K_IVM]] -= lam * cr[k, C_RATIO]
        return
    if kind == ROLLING:
        # the force λ d at the contact C = centre − ρ t: body frame Rᵀ (λ d) at s − ρ Rᵀ t
        t0, t1, t2, d0, d1, d2, e0, e1, e2, n0, n1, n2, nt, nf, f0, f1, f2 = _rolling_frame(ci, cr, k, W_R_B)
        i = ci[k, K_A]
        R = W_R_B[i]
        rho = cr[k, C_TARGET]
        s0 = cr[k, C_SA] - rho * (R[0, 0] * t0 + R[1, 0] * t1 + R[2, 0] * t2)
        s1 = cr[k, C_SA + 1] - rho * (R[0, 1] * t0 + R[1, 1] * t1 + R[2, 1] * t2)
        s2 = cr[k, C_SA + 2] - rho * (R[0, 2] * t0 + R[1, 2] * t1 + R[2, 2] * t2)
        add_point_force(fext, i, s0, s1, s2, lam * (R[0, 0] * d0 + R[1, 0] * d1 + R[2, 0] * d2),
                        lam * (R[0, 1] * d0 + R[1, 1] * d1 + R[2, 1] * d2),
                        lam * (R[0, 2] * d0 + R[1, 2] * d1 + R[2, 2] * d2))
        return
    d0, d1, d2 = _direction(ci, cr, k, W_R_B)
    for side in range(2):
        i = ci[k, K_A] if side == 0 else ci[k, K_B]
        if i < 0:
            continue
        c = C_SA if side == 0 else C_SB
        g = lam if side == 0 else -lam
        R = W_R_B[i]
        # the world vector g d in body i's frame
        f0 = g * (R[0, 0] * d0 + R[1, 0] * d1 + R[2, 0] * d2)
        f1 = g * (R[0, 1] * d0 + R[1, 1] * d1 + R[2, 1] * d2)
        f2 = g * (R[0, 2] * d0 + R[1, 2] * d1 + R[2, 2] * d2)
        if kind == ANGULAR:
            fext[i, 3] += f0
            fext[i, 4] += f1
            fext[i, 5] += f2
        else:
            add_point_force(fext, i, cr[k, c], cr[k, c + 1], cr[k, c + 2], f0, f1, f2)


@njit(cache=True)
def solve_multipliers(A, rhs, lam, L, order):
    """λ (m,) with A λ = rhs, A (m, m) symmetric positive semi-definite, by Cholesky with
    diagonal pivoting (the largest remaining diagonal first); a pivot below PIVOT_TOL × the
    largest diagonal ends the factorisation — the remaining rows are dependent on the others and
    get λ = 0 (a basic solution: the constraint force Σ λ_k J_kᵀ is the same for any solution).
    Scratch: L (m, m), order (m,) int64. Returns the numerical rank."""
    m = A.shape[0]
    for r in range(m):
        order[r] = r
        lam[r] = 0.0
        for c in range(m):
            L[r, c] = A[r, c]
    big = 0.0
    for r in range(m):
        big = max(big, A[r, r])
    rank = 0
    for j in range(m):
        # pivot: the largest remaining diagonal (rows and columns j … m−1 of the permuted A)
        p, best = j, L[j, j]
        for r in range(j + 1, m):
            if L[r, r] > best:
                p, best = r, L[r, r]
        if not best > PIVOT_TOL * big:
            break
        if p != j:
            for c in range(m):
                L[j, c], L[p, c] = L[p, c], L[j, c]
            for r in range(m):
                L[r, j], L[r, p] = L[r, p], L[r, j]
            order[j], order[p] = order[p], order[j]
        # L_jj = sqrt(a_jj), L_rj = a_rj / L_jj, a_rc −= L_rj L_cj (right-looking Cholesky)
        d = np.sqrt(L[j, j])
        L[j, j] = d
        for r in range(j + 1, m):
            L[r, j] /= d
        for r in range(j + 1, m):
            for c in range(j + 1, r + 1):
                L[r, c] -= L[r, j] * L[c, j]
                L[c, r] = L[r, c]
        rank += 1
    # L Lᵀ y = (P rhs)[:rank] on the rank × rank leading block, then λ[order[j]] = y_j (0 beyond the
    # rank), staged on L's diagonal (no longer needed)
    for j in range(rank):
        lam[j] = rhs[order[j]]
    cholesky_solve_in_place(L, rank, lam)
    for j in range(m):
        L[j, j] = lam[j] if j < rank else 0.0
    for j in range(m):
        lam[order[j]] = L[j, j]
    return rank
