"""Composite rigid body algorithm: the joint-space inertia matrix M(q).

Featherstone (2008), Table 6.2: composite inertias I^c_i accumulated leaf to root, then each
column block F = I^c_i S_i carried up the support chain.
"""

import numpy as np
from numba import njit, prange

from locodyn.algorithms._inputs import F64, ND, as_state, batch_size
from locodyn.algorithms.kinematics import local_transforms
from locodyn.algorithms._spatial import add_rigid_inertia_to_parent, rigid_inertia_apply
from locodyn.model.joints import REVOLUTE
from locodyn.model.model import I_IV, I_NV, I_PARENT, I_TYPE, N_RIGID, R_AXIS, R_RIGID, R_S


@njit(cache=True)
def composite_rigid_inertias(ints, reals, P_R_B, P_p_B):
    """I^c (nb, 13): inertia of the subtree rooted at each body, in that body's frame, as the
    rigid-inertia rows [m, h (3), I_o (9)] of :mod:`locodyn.algorithms._spatial`.

    I^c_λ += X_iᵀ I^c_i X_i with X_i = Ad_{g_λ,i}⁻¹ (Featherstone eq. 6.19), by the
    parallel-axis theorem on (m, h, I_o).
    """
    nb = ints.shape[0]
    Ic = np.empty((nb, N_RIGID))
    for i in range(nb):
        for k in range(N_RIGID):
            Ic[i, k] = reals[i, R_RIGID + k]
    for i in range(nb - 1, 0, -1):
        par = ints[i, I_PARENT]
        if par >= 0:
            add_rigid_inertia_to_parent(P_R_B[i], P_p_B[i], Ic[i], Ic[par])
    return Ic


@njit(cache=True)
def composite_inertias(ints, reals, P_R_B, P_p_B):
    """I^c (nb, 6, 6): the composite inertias of :func:`composite_rigid_inertias` as spatial
    inertia matrices [[m 1, −h^], [h^, I_o]] ((linear, angular) ordering, body frames)."""
    rows = composite_rigid_inertias(ints, reals, P_R_B, P_p_B)
    nb = ints.shape[0]
    Ic = np.zeros((nb, 6, 6))
    for i in range(nb):
        m, h0, h1, h2 = rows[i, 0], rows[i, 1], rows[i, 2], rows[i, 3]
        for r in range(3):
            Ic[i, r, r] = m
            for c in range(3):
                Ic[i, 3 + r, 3 + c] = rows[i, 4 + 3 * r + c]
        # h^ in the lower-left block, −h^ in the upper-right
        Ic[i, 4, 0], Ic[i, 5, 0], Ic[i, 3, 1] = h2, -h1, -h2
        Ic[i, 5, 1], Ic[i, 3, 2], Ic[i, 4, 2] = h0, h1, -h0
        for r in range(3):
            for c in range(3):
                Ic[i, r, 3 + c] = Ic[i, 3 + c, r]
    return Ic


@njit(cache=True)
def crba_kernel(ints, reals, q, M):
    """Write M (nv, nv), symmetric positive definite, for one configuration into ``M``."""
    nb = ints.shape[0]
    P_R_B, P_p_B = local_transforms(ints, reals, q)
    Ic = composite_rigid_inertias(ints, reals, P_R_B, P_p_B)
    M[:, :] = 0.0
    F = np.empty((6, 6))  # F[k] = the k-th column I^c_i S_i,k as a wrench
    G = np.empty(6)
    Sk = np.empty(6)
    for i in range(nb):
        nvi = ints[i, I_NV]
        iv = ints[i, I_IV]
        # F = I^c_i S_i;  M_ii = S_iᵀ F   (eq. 6.20)
        for k in range(nvi):
            for r in range(6):
                Sk[r] = reals[i, R_S + 6 * r + k]
            rigid_inertia_apply(Ic[i], Sk, F[k])
            for kk in range(nvi):
                s = 0.0
                for r in range(6):
                    s += reals[i, R_S + 6 * r + kk] * F[k, r]
                M[iv + kk, iv + k] = s
        # M_ji = S_jᵀ X…ᵀ F for every ancestor j, and M_ij = M_jiᵀ   (eq. 6.21); the column is
        # carried in scalars (the inner loop of an O(n²) walk)
        for k in range(nvi):
            f0, f1, f2, f3, f4, f5 = F[k, 0], F[k, 1], F[k, 2], F[k, 3], F[k, 4], F[k, 5]
            col = iv + k
            j = i
            while ints[j, I_PARENT] >= 0:
                # f ← Ad_{g_λ,j}⁻ᵀ f = (R F, p × R F + R τ)
                R = P_R_B[j]
                p0, p1, p2 = P_p_B[j, 0], P_p_B[j, 1], P_p_B[j, 2]
                F0 = R[0, 0] * f0 + R[0, 1] * f1 + R[0, 2] * f2
                F1 = R[1, 0] * f0 + R[1, 1] * f1 + R[1, 2] * f2
                F2 = R[2, 0] * f0 + R[2, 1] * f1 + R[2, 2] * f2
                T0 = p1 * F2 - p2 * F1 + R[0, 0] * f3 + R[0, 1] * f4 + R[0, 2] * f5
                T1 = p2 * F0 - p0 * F2 + R[1, 0] * f3 + R[1, 1] * f4 + R[1, 2] * f5
                T2 = p0 * F1 - p1 * F0 + R[2, 0] * f3 + R[2, 1] * f4 + R[2, 2] * f5
                f0, f1, f2, f3, f4, f5 = F0, F1, F2, T0, T1, T2
                j = ints[j, I_PARENT]
                jv = ints[j, I_IV]
                if ints[j, I_TYPE] == REVOLUTE:
                    m = reals[j, R_AXIS] * f3 + reals[j, R_AXIS + 1] * f4 + reals[j, R_AXIS + 2] * f5
                    M[jv, col] = m
                    M[col, jv] = m
                    continue
                G[0], G[1], G[2], G[3], G[4], G[5] = f0, f1, f2, f3, f4, f5
                for kk in range(ints[j, I_NV]):
                    m = 0.0
                    for r in range(6):
                        m += reals[j, R_S + 6 * r + kk] * G[r]
                    M[jv + kk, col] = m
                    M[col, jv + kk] = m


@njit(cache=True, parallel=True)
def crba_batch_kernel(ints, reals, q, M):
    """M (batch, nv, nv) for a batch of configurations, in parallel."""
    for k in prange(q.shape[0]):
        crba_kernel(ints, reals, q[k], M[k])


def crba(model, q) -> np.ndarray:
    """The joint-space inertia matrix M(q) (nv, nv), full and symmetric (kg, kg m, kg m²).

    For a free base, the top-left 6×6 block is the locked (composite) inertia of the whole
    system in the base frame (𝕄 of the reference talk). ``q`` may be a batch (batch, nq),
    giving (batch, nv, nv).
    """
    if type(q) is ND and q.dtype is F64 and q.ndim == 1 and q.shape[0] == model.nq:
        M = np.empty((model.nv, model.nv))
        crba_kernel(*model.kernel_data[:2], q, M)
        return M
    q = as_state(model, "q", q, model.nq)
    M = np.empty(q.shape[:-1] + (model.nv, model.nv))
    if batch_size(q) is None:
        crba_kernel(*model.kernel_data[:2], q, M)
    else:
        crba_batch_kernel(*model.kernel_data[:2], q, M)
    return M
