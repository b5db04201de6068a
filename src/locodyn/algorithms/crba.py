"""Composite rigid body algorithm: the joint-space inertia matrix M(q).

Featherstone (2008), Table 6.2: composite inertias I^c_i accumulated leaf to root, then each
column block F = I^c_i S_i carried up the support chain.
"""

import numpy as np
from numba import njit, prange

from locodyn.algorithms._inputs import as_state, batch_size
from locodyn.algorithms.kinematics import local_transforms
from locodyn.lie import se3
from locodyn.model.model import I_IV, I_NV, I_PARENT, R_INERTIA, R_S


@njit(cache=True)
def composite_inertias(ints, reals, P_R_B, P_p_B):
    """I^c (nb, 6, 6): inertia of the subtree rooted at each body, in that body's frame.

    I^c_λ += X_iᵀ I^c_i X_i with X_i = Ad_{g_λ,i}⁻¹ (Featherstone eq. 6.19).
    """
    nb = ints.shape[0]
    Ic = np.empty((nb, 6, 6))
    for i in range(nb):
        Ic[i] = reals[i, R_INERTIA : R_INERTIA + 36].reshape(6, 6)
    for i in range(nb - 1, 0, -1):
        par = ints[i, I_PARENT]
        if par >= 0:
            X = se3.adjoint_inverse(P_R_B[i], P_p_B[i])
            Ic[par] += X.T @ Ic[i] @ X
    return Ic


@njit(cache=True)
def crba_kernel(ints, reals, q, nv):
    """M (nv, nv), symmetric positive definite, for one configuration."""
    nb = ints.shape[0]
    P_R_B, P_p_B = local_transforms(ints, reals, q)
    Ic = composite_inertias(ints, reals, P_R_B, P_p_B)
    M = np.zeros((nv, nv))
    for i in range(nb):
        nvi = ints[i, I_NV]
        if nvi == 0:
            continue
        iv = ints[i, I_IV]
        S = reals[i, R_S : R_S + 36].reshape(6, 6)[:, :nvi]
        # F = I^c_i S_i;  M_ii = S_iᵀ F   (eq. 6.20)
        F = Ic[i] @ S
        M[iv : iv + nvi, iv : iv + nvi] = S.T @ F
        # M_ji = S_jᵀ X…ᵀ F for every ancestor j   (eq. 6.21)
        j = i
        while ints[j, I_PARENT] >= 0:
            for c in range(nvi):
                F[:, c] = se3.force_to_parent(P_R_B[j], P_p_B[j], F[:, c])
            j = ints[j, I_PARENT]
            nvj = ints[j, I_NV]
            if nvj > 0:
                jv = ints[j, I_IV]
                Sj = reals[j, R_S : R_S + 36].reshape(6, 6)[:, :nvj]
                block = Sj.T @ F
                M[jv : jv + nvj, iv : iv + nvi] = block
                M[iv : iv + nvi, jv : jv + nvj] = block.T
    return M


@njit(cache=True, parallel=True)
def crba_batch_kernel(ints, reals, q, nv):
    out = np.empty((q.shape[0], nv, nv))
    for k in prange(q.shape[0]):
        out[k] = crba_kernel(ints, reals, q[k], nv)
    return out


def crba(model, q) -> np.ndarray:
    """The joint-space inertia matrix M(q) (nv, nv), full and symmetric (kg, kg m, kg m²).

    For a free base, the top-left 6×6 block is the locked (composite) inertia of the whole
    system in the base frame (𝕄 of the reference talk). ``q`` may be a batch (batch, nq),
    giving (batch, nv, nv).
    """
    q = as_state(model, "q", q, model.nq)
    if batch_size(q) is None:
        return crba_kernel(model.ints, model.reals, q, model.nv)
    return crba_batch_kernel(model.ints, model.reals, q, model.nv)
