"""Articulated body algorithm: forward dynamics v̇ = M⁻¹ (τ − b − g + Σ Jᵀ f_ext), O(n).

Featherstone (2008), Table 7.1, for joints of any number of dofs (the free base is a 6-dof
joint to the world), with (linear, angular) ordering and every quantity in the base frame.
"""

import numpy as np
from numba import njit, prange

from locodyn.algorithms._inputs import EMPTY_FEXT, F64, ND, as_fext, as_state, batch_size, sizes_match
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
def aba_kernel(ints, reals, gravity, q, v, tau, fext, qdd):
    """Write v̇ (nv,) for one state into ``qdd``; ``fext`` (nb, 6) body-frame wrenches or an
    empty (0, 6) array. Returns False (computing nothing) when the sizes do not fit the model.

    Computed with every spatial quantity in one frame, the base frame (Featherstone §7.3; Pinocchio
    does the same in the world frame): the articulated inertias of a subtree then add up with no
    change of frame, and the joint columns are S_w = Ad_{g_0,i} S_i with Ṡ_w = ν_i × S_w. The base
    frame rather than the world keeps the rounding independent of where the robot is, and leaves
    the base's own inertia and subspace exact.
    """
    if not (sizes_match(ints, q, v) and tau.shape[0] == v.shape[0] and qdd.shape[0] == v.shape[0]):
        return False
    nb = ints.shape[0]
    nv = v.shape[0]
    P_R_B, P_p_B = local_transforms(ints, reals, q)
    # poses in the base frame (the base at the identity), gravity g_0 = R_0ᵀ g in it
    g0 = P_R_B[0].T @ gravity
    P_R_B[0] = np.eye(3)
    P_p_B[0] = 0.0
    B0_R_B, B0_p_B = world_poses(ints, P_R_B, P_p_B)
    Sw = np.empty((nv, 6))  # joint columns in the base frame, one row per dof
    nu = np.empty((nb, 6))
    c = np.zeros((nb, 6))
    IA = np.zeros((nb, 6, 6))
    pA = np.zeros((nb, 6))
    tmp = np.zeros((4, 6))
    Sk, vJ, h, fw = tmp[0], tmp[1], tmp[2], tmp[3]
    rigid = np.zeros(N_RIGID)
    has_fext = fext.shape[0] > 0
    # pass 1: S_w = Ad S, ν_i = ν_λ + S_w q̇, c_i = ν_i × S_w q̇, I^A_i = I_i,
    #         p^A_i = ν_i ×* I_i ν_i − f_ext,i, all in the base frame   (eq. 7.34–7.37)
    for i in range(nb):
        iv = ints[i, I_IV]
        nvi = ints[i, I_NV]
        vJ[:] = 0.0
        for k in range(nvi):
            for r in range(6):
                Sk[r] = reals[i, R_S + 6 * r + k]
            motion_to_parent(B0_R_B[i], B0_p_B[i], Sk, Sw[iv + k])
            for r in range(6):
                vJ[r] += Sw[iv + k, r] * v[iv + k]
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
            fw[:] = 0.0
            add_force_to_parent(B0_R_B[i], B0_p_B[i], fext[i], fw)
            for r in range(6):
                pA[i, r] -= fw[r]
    # pass 2 (leaves to root): U = I^A S_w, D = S_wᵀ U, u = τ − S_wᵀ p^A;
    #   I^A_λ += I^A − U D⁻¹ Uᵀ,  p^A_λ += p^A + I^a c + U D⁻¹ u   (eq. 7.38–7.44, no change of frame)
    U = np.zeros((nb, 6, 6))
    Dinv = np.zeros((nb, 6, 6))
    u = np.zeros((nb, 6))
    D = np.empty((6, 6))
    UDinv = np.empty((6, 6))
    for i in range(nb - 1, -1, -1):
        nvi = ints[i, I_NV]
        iv = ints[i, I_IV]
        for k in range(nvi):
            for r in range(6):
                s = 0.0
                for col in range(6):
                    s += IA[i, r, col] * Sw[iv + k, col]
                U[i, k, r] = s
            s = tau[iv + k]
            for r in range(6):
                s -= Sw[iv + k, r] * pA[i, r]
            u[i, k] = s
        if nvi == 1:
            d = 0.0
            for r in range(6):
                d += Sw[iv, r] * U[i, 0, r]
            Dinv[i, 0, 0] = 1.0 / d
        elif nvi > 1:
            for k in range(nvi):
                for kk in range(nvi):
                    s = 0.0
                    for r in range(6):
                        s += Sw[iv + kk, r] * U[i, k, r]
                    D[kk, k] = s
            spd_inverse(D, nvi, Dinv[i])
        par = ints[i, I_PARENT]
        if par < 0:
            continue
        for k in range(nvi):
            for r in range(6):
                s = 0.0
                for kk in range(nvi):
                    s += U[i, kk, r] * Dinv[i, kk, k]
                UDinv[k, r] = s
        # I^a = I^A − U D⁻¹ Uᵀ, added to the parent; p^a = p^A + I^a c + U D⁻¹ u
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
    # pass 3 (root to leaves): a' = a_λ + c,  q̈ = D⁻¹ (u − Uᵀ a'),  a = a' + S_w q̈ (eq. 7.45–7.47)
    acc = np.empty((nb, 6))
    rhs = np.empty(6)
    for i in range(nb):
        par = ints[i, I_PARENT]
        for r in range(6):
            a_par = acc[par, r] if par >= 0 else (-g0[r] if r < 3 else 0.0)
            acc[i, r] = a_par + c[i, r]
        nvi = ints[i, I_NV]
        iv = ints[i, I_IV]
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
                acc[i, r] += Sw[iv + k, r] * qdd[iv + k]
    return True


@njit(cache=True, parallel=True)
def aba_batch_kernel(ints, reals, gravity, q, v, tau, fext, qdd):
    """v̇ (batch, nv) for a batch of states, in parallel."""
    empty = np.zeros((0, 6))
    for k in prange(q.shape[0]):
        fk = fext[k] if fext.shape[0] > 0 else empty
        aba_kernel(ints, reals, gravity, q[k], v[k], tau[k], fk, qdd[k])


def aba(model, q, v, tau, fext=None) -> np.ndarray:
    """Forward dynamics by the articulated body algorithm, O(n).

    Args:
        model: the Model.
        q: configuration (nq,); v: velocity (nv,) (base twist in the base frame).
        tau: generalized forces (nv,) (N, N m; a free base's first 6 entries are a wrench
            applied to the base, in the base frame).
        fext: optional external wrenches (nb, 6), (force, torque) per body in the body frame.

    Returns:
        v̇ (nv,) — for a free base, η̇ in the base frame first. Batches (leading dimension on
        q, v, tau, fext) give (batch, nv).
    """
    # fast path: one state as float64 vectors, sizes checked by the kernel
    if (fext is None and type(q) is ND and type(v) is ND and type(tau) is ND and q.dtype is F64
            and v.dtype is F64 and tau.dtype is F64 and q.ndim == 1 and v.ndim == 1 and tau.ndim == 1):
        qdd = np.empty(model.nv)
        if aba_kernel(*model.kernel_data, q, v, tau, EMPTY_FEXT, qdd):
            return qdd
    q = as_state(model, "q", q, model.nq)
    batch = batch_size(q)
    v = as_state(model, "v", v, model.nv, batch)
    tau = as_state(model, "tau", tau, model.nv, batch)
    fext = as_fext(model, fext, batch)
    qdd = np.empty(v.shape)
    if batch is None:
        aba_kernel(*model.kernel_data, q, v, tau, fext, qdd)
    else:
        aba_batch_kernel(*model.kernel_data, q, v, tau, fext, qdd)
    return qdd
