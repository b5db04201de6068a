"""Articulated body algorithm: forward dynamics v̇ = M⁻¹ (τ − b − g + Σ Jᵀ f_ext), O(n).

Featherstone (2008), Table 7.1, for joints of any number of dofs (the free base is a 6-dof
joint to the world), in body frames with (linear, angular) ordering.
"""

import numpy as np
from numba import njit, prange

from locodyn.algorithms._inputs import as_fext, as_state, batch_size
from locodyn.algorithms.kinematics import joint_motion, local_transforms
from locodyn.lie import se3
from locodyn.model.model import I_IV, I_NV, I_PARENT, R_INERTIA, R_S


@njit(cache=True)
def aba_kernel(ints, reals, gravity, q, v, tau, fext):
    """v̇ (nv,) for one state; ``fext`` (nb, 6) body-frame wrenches or an empty (0, 6) array."""
    nb = ints.shape[0]
    P_R_B, P_p_B = local_transforms(ints, reals, q)
    nu = np.empty((nb, 6))
    c = np.empty((nb, 6))
    IA = np.empty((nb, 6, 6))
    pA = np.empty((nb, 6))
    # pass 1: ν_i = X_i ν_λ + S q̇,  c_i = ν_i × S q̇,  I^A_i = I_i,  p^A_i = ν_i ×* I_i ν_i − f_ext
    for i in range(nb):
        par = ints[i, I_PARENT]
        vJ = joint_motion(ints, reals, i, v)
        if par >= 0:
            nu[i] = se3.motion_to_child(P_R_B[i], P_p_B[i], nu[par]) + vJ
        else:
            nu[i] = vJ
        c[i] = se3.cross_motion(nu[i], vJ)
        IA[i] = reals[i, R_INERTIA : R_INERTIA + 36].reshape(6, 6)
        pA[i] = se3.cross_force(nu[i], IA[i] @ nu[i])
        if fext.shape[0] > 0:
            pA[i] -= fext[i]
    # pass 2 (leaves to root): U = I^A S, D = Sᵀ U, u = τ − Sᵀ p^A;
    #   I^a = I^A − U D⁻¹ Uᵀ, p^a = p^A + I^a c + U D⁻¹ u, accumulated into the parent (eq. 7.38–7.44)
    U = np.zeros((nb, 6, 6))
    Dinv = np.zeros((nb, 6, 6))
    u = np.zeros((nb, 6))
    for i in range(nb - 1, -1, -1):
        nvi = ints[i, I_NV]
        iv = ints[i, I_IV]
        S = reals[i, R_S : R_S + 36].reshape(6, 6)[:, :nvi]
        Ui = IA[i] @ S
        for k in range(nvi):
            u[i, k] = tau[iv + k] - S[:, k] @ pA[i]
        if nvi == 1:
            Dinv[i, 0, 0] = 1.0 / (S[:, 0] @ Ui[:, 0])
        elif nvi > 1:
            Dinv[i, :nvi, :nvi] = np.linalg.inv(S.T @ Ui)
        U[i, :, :nvi] = Ui
        par = ints[i, I_PARENT]
        if par >= 0:
            UDinv = Ui @ Dinv[i, :nvi, :nvi]
            Ia = IA[i] - UDinv @ Ui.T
            pa = pA[i] + Ia @ c[i] + UDinv @ u[i, :nvi]
            X = se3.adjoint_inverse(P_R_B[i], P_p_B[i])
            IA[par] += X.T @ Ia @ X
            pA[par] += se3.force_to_parent(P_R_B[i], P_p_B[i], pa)
    # pass 3 (root to leaves): a' = X a_λ + c,  q̈ = D⁻¹ (u − Uᵀ a'),  a = a' + S q̈ (eq. 7.45–7.47)
    acc = np.empty((nb, 6))
    a_world = np.zeros(6)
    a_world[:3] = -gravity
    qdd = np.empty(v.shape[0])
    for i in range(nb):
        par = ints[i, I_PARENT]
        a_p = acc[par] if par >= 0 else a_world
        a_i = se3.motion_to_child(P_R_B[i], P_p_B[i], a_p) + c[i]
        nvi = ints[i, I_NV]
        iv = ints[i, I_IV]
        if nvi > 0:
            Ui = U[i, :, :nvi]
            qdd_i = Dinv[i, :nvi, :nvi] @ (u[i, :nvi] - Ui.T @ a_i)
            qdd[iv : iv + nvi] = qdd_i
            S = reals[i, R_S : R_S + 36].reshape(6, 6)[:, :nvi]
            a_i = a_i + S @ qdd_i
        acc[i] = a_i
    return qdd


@njit(cache=True, parallel=True)
def aba_batch_kernel(ints, reals, gravity, q, v, tau, fext):
    out = np.empty(v.shape)
    empty = np.zeros((0, 6))
    for k in prange(q.shape[0]):
        fk = fext[k] if fext.shape[0] > 0 else empty
        out[k] = aba_kernel(ints, reals, gravity, q[k], v[k], tau[k], fk)
    return out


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
    q = as_state(model, "q", q, model.nq)
    batch = batch_size(q)
    v = as_state(model, "v", v, model.nv, batch)
    tau = as_state(model, "tau", tau, model.nv, batch)
    fext = as_fext(model, fext, batch)
    if batch is None:
        return aba_kernel(model.ints, model.reals, model.gravity, q, v, tau, fext)
    return aba_batch_kernel(model.ints, model.reals, model.gravity, q, v, tau, fext)
