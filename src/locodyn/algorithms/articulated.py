"""Articulated-body recursions in the base frame: ABA and hybrid (locomotion) dynamics.

One kernel serves both. Every joint is either *imposed* (q̈ known: the subtree it carries is
locked onto its parent) or *passive* (τ known: the subtree is articulated, Featherstone's ABA
projection); ABA is the case with no imposed joint, and the locomotion algorithm of Boyer & Khalil
(IEEE TRA 1998) the case of a passive base (τ = 0) under imposed joints (Featherstone §9.2).

Every spatial quantity is expressed in one frame, the base frame, as Pinocchio does in the world
frame: the (articulated) inertias of a subtree then add up with no change of frame, the joint
columns are S_b = Ad_{g_0,i} S_i with Ṡ_b = ν_i × S_b, and the rounding does not depend on where
the robot is in the world (the base's own inertia and subspace stay exact).
"""

import numpy as np
from numba import njit

from locodyn.algorithms._spatial import (
    add_cross_force,
    add_cross_motion,
    add_force_to_parent,
    add_rigid_inertia_to_parent,
    motion_to_parent,
    rigid_inertia_apply,
    spd_inverse,
)
from locodyn.algorithms.kinematics import local_transforms, world_poses
from locodyn.model.model import I_IV, I_NV, I_PARENT, N_RIGID, R_RIGID, R_S


@njit(cache=True)
def articulated_kernel(ints, reals, gravity, q, v, qdd_in, tau_in, imposed, fext, qdd, tau, wrenches, outputs):
    """Hybrid dynamics of one state, in the base frame.

    Args:
        imposed: (nb,) bool — body i's joint has the known acceleration qdd_in[iv:iv+nv_i]; else
            its generalized force tau_in[iv:iv+nv_i] is known.
        fext: (nb, 6) body-frame wrenches (force, torque) at the body origins, or empty (0, 6).
        qdd: (nv,) out — v̇ (imposed entries copied).
        outputs: when True, also write τ (nv,) into ``tau`` (passive entries copied) and the joint
            wrenches (nb, 6) — what the parent exerts on body i, in body i's frame — into ``wrenches``.
    """
    nb = ints.shape[0]
    nv = v.shape[0]
    P_R_B, P_p_B = local_transforms(ints, reals, q)
    # poses in the base frame (the base at the identity), gravity g_0 = R_0ᵀ g in it
    g0 = P_R_B[0].T @ gravity
    P_R_B[0] = np.eye(3)
    P_p_B[0] = 0.0
    B0_R_B, B0_p_B = world_poses(ints, P_R_B, P_p_B)
    Sb = np.empty((nv, 6))  # joint columns in the base frame, one row per dof
    nu = np.empty((nb, 6))
    c = np.zeros((nb, 6))
    IA = np.zeros((nb, 6, 6))
    pA = np.zeros((nb, 6))
    tmp = np.zeros((4, 6))
    Sk, vJ, h, fb = tmp[0], tmp[1], tmp[2], tmp[3]
    rigid = np.zeros(N_RIGID)
    has_fext = fext.shape[0] > 0
    # pass 1: S_b = Ad S, ν_i = ν_λ + S_b q̇, c_i = ν_i × S_b q̇, I^A_i = I_i,
    #         p^A_i = ν_i ×* I_i ν_i − f_ext,i   (Featherstone eq. 7.34–7.37)
    for i in range(nb):
        iv = ints[i, I_IV]
        nvi = ints[i, I_NV]
        vJ[:] = 0.0
        for k in range(nvi):
            for r in range(6):
                Sk[r] = reals[i, R_S + 6 * r + k]
            motion_to_parent(B0_R_B[i], B0_p_B[i], Sk, Sb[iv + k])
            for r in range(6):
                vJ[r] += Sb[iv + k, r] * v[iv + k]
        par = ints[i, I_PARENT]
        for r in range(6):
            nu[i, r] = vJ[r] + (nu[par, r] if par >= 0 else 0.0)
        add_cross_motion(nu[i], vJ, c[i])
        # the body's inertia in the base frame, as the 6×6 [[m 1, −h^], [h^, I_o]]
        rigid[:] = 0.0
        add_rigid_inertia_to_parent(B0_R_B[i], B0_p_B[i], reals[i, R_RIGID : R_RIGID + N_RIGID], rigid)
        m, h0, h1, h2 = rigid[0], rigid[1], rigid[2], rigid[3]
        for r in range(3):
            IA[i, r, r] = m
            for col in range(3):
                IA[i, 3 + r, 3 + col] = rigid[4 + 3 * r + col]
        IA[i, 4, 0], IA[i, 5, 0], IA[i, 3, 1] = h2, -h1, -h2
        IA[i, 5, 1], IA[i, 3, 2], IA[i, 4, 2] = h0, h1, -h0
        for r in range(3):
            for col in range(3):
                IA[i, r, 3 + col] = IA[i, 3 + col, r]
        rigid_inertia_apply(rigid, nu[i], h)
        add_cross_force(nu[i], h, pA[i])
        if has_fext:
            fb[:] = 0.0
            add_force_to_parent(B0_R_B[i], B0_p_B[i], fext[i], fb)
            for r in range(6):
                pA[i, r] -= fb[r]
    # pass 2 (leaves to root), no change of frame between a body and its parent:
    #   imposed: I^A_λ += I^A,  p^A_λ += p^A + I^A (c + S_b q̈)                  (locked subtree)
    #   passive: U = I^A S_b, D = S_bᵀ U, u = τ − S_bᵀ p^A,
    #            I^A_λ += I^A − U D⁻¹ Uᵀ,  p^A_λ += p^A + I^a c + U D⁻¹ u        (eq. 7.38–7.44)
    U = np.zeros((nb, 6, 6))
    Dinv = np.zeros((nb, 6, 6))
    u = np.zeros((nb, 6))
    D = np.empty((6, 6))
    UDinv = np.empty((6, 6))
    for i in range(nb - 1, -1, -1):
        nvi = ints[i, I_NV]
        iv = ints[i, I_IV]
        par = ints[i, I_PARENT]
        if imposed[i]:
            if par < 0:
                continue
            for r in range(6):
                vJ[r] = c[i, r]
                for k in range(nvi):
                    vJ[r] += Sb[iv + k, r] * qdd_in[iv + k]
            for r in range(6):
                s = pA[i, r]
                for col in range(6):
                    IA[par, r, col] += IA[i, r, col]
                    s += IA[i, r, col] * vJ[col]
                pA[par, r] += s
            continue
        for k in range(nvi):
            for r in range(6):
                s = 0.0
                for col in range(6):
                    s += IA[i, r, col] * Sb[iv + k, col]
                U[i, k, r] = s
            s = tau_in[iv + k]
            for r in range(6):
                s -= Sb[iv + k, r] * pA[i, r]
            u[i, k] = s
        if nvi == 1:
            d = 0.0
            for r in range(6):
                d += Sb[iv, r] * U[i, 0, r]
            Dinv[i, 0, 0] = 1.0 / d
        elif nvi > 1:
            for k in range(nvi):
                for kk in range(nvi):
                    s = 0.0
                    for r in range(6):
                        s += Sb[iv + kk, r] * U[i, k, r]
                    D[kk, k] = s
            spd_inverse(D, nvi, Dinv[i])
        if par < 0:
            continue
        for k in range(nvi):
            for r in range(6):
                s = 0.0
                for kk in range(nvi):
                    s += U[i, kk, r] * Dinv[i, kk, k]
                UDinv[k, r] = s
        for r in range(6):
            s = pA[i, r]
            for k in range(nvi):
                s += UDinv[k, r] * u[i, k]
            for col in range(6):
                a_rc = IA[i, r, col]
                for k in range(nvi):
                    a_rc -= UDinv[k, r] * U[i, k, col]
                IA[par, r, col] += a_rc
                s += a_rc * c[i, col]
            pA[par, r] += s
    # pass 3 (root to leaves): a' = a_λ + c; passive: q̈ = D⁻¹ (u − Uᵀ a'); imposed: q̈ given;
    #   a = a' + S_b q̈;  f_i = I^A_i a_i + p^A_i;  τ_i = S_bᵀ f_i   (eq. 7.45–7.47; §9.2)
    acc = np.empty((nb, 6))
    rhs = np.empty(6)
    for i in range(nb):
        par = ints[i, I_PARENT]
        for r in range(6):
            a_par = acc[par, r] if par >= 0 else (-g0[r] if r < 3 else 0.0)
            acc[i, r] = a_par + c[i, r]
        nvi = ints[i, I_NV]
        iv = ints[i, I_IV]
        if imposed[i]:
            for k in range(nvi):
                qdd[iv + k] = qdd_in[iv + k]
        else:
            for k in range(nvi):
                s = u[i, k]
                for r in range(6):
                    s -= U[i, k, r] * acc[i, r]
                rhs[k] = s
            for k in range(nvi):
                s = 0.0
                for kk in range(nvi):
                    s += Dinv[i, k, kk] * rhs[kk]
                qdd[iv + k] = s
        for k in range(nvi):
            for r in range(6):
                acc[i, r] += Sb[iv + k, r] * qdd[iv + k]
        if not outputs:
            continue
        # f_i = I^A_i a_i + p^A_i (base frame), then in body i's frame: (Rᵀ F, Rᵀ (τ − p × F))
        for r in range(6):
            s = pA[i, r]
            for col in range(6):
                s += IA[i, r, col] * acc[i, col]
            fb[r] = s
        if imposed[i]:
            for k in range(nvi):
                s = 0.0
                for r in range(6):
                    s += Sb[iv + k, r] * fb[r]
                tau[iv + k] = s
        else:
            for k in range(nvi):
                tau[iv + k] = tau_in[iv + k]
        R = B0_R_B[i]
        p0, p1, p2 = B0_p_B[i, 0], B0_p_B[i, 1], B0_p_B[i, 2]
        t0 = fb[3] - (p1 * fb[2] - p2 * fb[1])
        t1 = fb[4] - (p2 * fb[0] - p0 * fb[2])
        t2 = fb[5] - (p0 * fb[1] - p1 * fb[0])
        for r in range(3):
            wrenches[i, r] = R[0, r] * fb[0] + R[1, r] * fb[1] + R[2, r] * fb[2]
            wrenches[i, 3 + r] = R[0, r] * t0 + R[1, r] * t1 + R[2, r] * t2
