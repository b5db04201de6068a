"""Articulated body algorithm: forward dynamics v̇ = M⁻¹ (τ − b − g + Σ Jᵀ f_ext), O(n).

Featherstone (2008), Table 7.1, for joints of any number of dofs (the free base is a 6-dof
joint to the world), in body frames with (linear, angular) ordering.
"""

import numpy as np
from numba import njit, prange

from locodyn.algorithms._inputs import EMPTY_FEXT, F64, ND, as_fext, as_state, batch_size, sizes_match
from locodyn.algorithms._spatial import (
    add_congruence_to_parent,
    add_cross_force,
    add_cross_motion,
    add_force_to_parent,
    mat6_vec,
    motion_to_child,
    spd_inverse,
)
from locodyn.algorithms.kinematics import joint_motion, local_transforms
from locodyn.model.model import I_IV, I_NV, I_PARENT, R_INERTIA, R_S


@njit(cache=True)
def aba_kernel(ints, reals, gravity, q, v, tau, fext, qdd):
    """Write v̇ (nv,) for one state into ``qdd``; ``fext`` (nb, 6) body-frame wrenches or an
    empty (0, 6) array. Returns False (computing nothing) when the sizes do not fit the model."""
    if not (sizes_match(ints, q, v) and tau.shape[0] == v.shape[0] and qdd.shape[0] == v.shape[0]):
        return False
    nb = ints.shape[0]
    P_R_B, P_p_B = local_transforms(ints, reals, q)
    nu = np.zeros((nb, 6))
    c = np.zeros((nb, 6))
    IA = np.empty((nb, 6, 6))
    pA = np.zeros((nb, 6))
    vJ = np.empty(6)
    h = np.empty(6)
    has_fext = fext.shape[0] > 0
    # pass 1: ν_i = X_i ν_λ + S q̇,  c_i = ν_i × S q̇,  I^A_i = I_i,  p^A_i = ν_i ×* I_i ν_i − f_ext
    for i in range(nb):
        par = ints[i, I_PARENT]
        joint_motion(ints, reals, i, v, vJ)
        if par >= 0:
            motion_to_child(P_R_B[i], P_p_B[i], nu[par], nu[i])
        for r in range(6):
            nu[i, r] += vJ[r]
        add_cross_motion(nu[i], vJ, c[i])
        for r in range(6):
            for col in range(6):
                IA[i, r, col] = reals[i, R_INERTIA + 6 * r + col]
        mat6_vec(IA[i], nu[i], h)
        add_cross_force(nu[i], h, pA[i])
        if has_fext:
            for r in range(6):
                pA[i, r] -= fext[i, r]
    # pass 2 (leaves to root): U = I^A S, D = Sᵀ U, u = τ − Sᵀ p^A;
    #   I^a = I^A − U D⁻¹ Uᵀ, p^a = p^A + I^a c + U D⁻¹ u, carried to the parent (eq. 7.38–7.44)
    U = np.zeros((nb, 6, 6))  # U[i, k] = I^A_i S_i,k
    Dinv = np.zeros((nb, 6, 6))
    u = np.zeros((nb, 6))
    UDinv = np.empty((6, 6))
    Ia = np.empty((6, 6))
    pa = np.empty(6)
    work = np.empty((6, 6))
    for i in range(nb - 1, -1, -1):
        nvi = ints[i, I_NV]
        iv = ints[i, I_IV]
        for k in range(nvi):
            for r in range(6):
                s = 0.0
                for col in range(6):
                    s += IA[i, r, col] * reals[i, R_S + 6 * col + k]
                U[i, k, r] = s
            s = tau[iv + k]
            for r in range(6):
                s -= reals[i, R_S + 6 * r + k] * pA[i, r]
            u[i, k] = s
        if nvi == 1:
            d = 0.0
            for r in range(6):
                d += reals[i, R_S + 6 * r] * U[i, 0, r]
            Dinv[i, 0, 0] = 1.0 / d
        elif nvi > 1:
            D = np.empty((6, 6))
            for k in range(nvi):
                for kk in range(nvi):
                    s = 0.0
                    for r in range(6):
                        s += reals[i, R_S + 6 * r + kk] * U[i, k, r]
                    D[kk, k] = s
            spd_inverse(D, nvi, Dinv[i])
        par = ints[i, I_PARENT]
        if par < 0:
            continue
        # UDinv[k] = Σ_kk U[kk] Dinv[kk, k]
        for k in range(nvi):
            for r in range(6):
                s = 0.0
                for kk in range(nvi):
                    s += U[i, kk, r] * Dinv[i, kk, k]
                UDinv[k, r] = s
        for r in range(6):
            for col in range(6):
                s = IA[i, r, col]
                for k in range(nvi):
                    s -= UDinv[k, r] * U[i, k, col]
                Ia[r, col] = s
        mat6_vec(Ia, c[i], pa)
        for r in range(6):
            s = pA[i, r] + pa[r]
            for k in range(nvi):
                s += UDinv[k, r] * u[i, k]
            pa[r] = s
        add_congruence_to_parent(P_R_B[i], P_p_B[i], Ia, IA[par], work)
        add_force_to_parent(P_R_B[i], P_p_B[i], pa, pA[par])
    # pass 3 (root to leaves): a' = X a_λ + c,  q̈ = D⁻¹ (u − Uᵀ a'),  a = a' + S q̈ (eq. 7.45–7.47)
    acc = np.empty((nb, 6))
    a_world = np.zeros(6)
    a_world[:3] = -gravity
    rhs = np.empty(6)
    for i in range(nb):
        par = ints[i, I_PARENT]
        if par >= 0:
            motion_to_child(P_R_B[i], P_p_B[i], acc[par], acc[i])
        else:
            motion_to_child(P_R_B[i], P_p_B[i], a_world, acc[i])
        for r in range(6):
            acc[i, r] += c[i, r]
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
                acc[i, r] += reals[i, R_S + 6 * r + k] * qdd[iv + k]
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
