"""Composite rigid body algorithm: the joint-space inertia matrix M(q).

Featherstone (2008), Table 6.2: composite inertias I^c_i accumulated leaf to root, then each
column block F = I^c_i S_i projected on the support chain — here in world coordinates, where
both steps are sums and dot products (see :func:`crba_kernel`).
"""

import numpy as np
from numba import njit, prange

from locodyn.algorithms._inputs import CONFIG_SIGNATURE, F64, ND, FastCall, as_state, batch_size
from locodyn.algorithms._spatial import add_rigid_inertia_to_parent, motion_to_parent, rigid_inertia_apply
from locodyn.algorithms.kinematics import local_transforms, world_poses
from locodyn.model.model import I_IV, I_NV, I_PARENT, N_RIGID, R_RIGID, R_S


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
    """Write M (nv, nv), symmetric positive definite, for one configuration into ``M``.

    The CRBA in world coordinates (as Pinocchio does): the motion subspaces Ad_{g_W,i} S_i and the
    composite inertias are expressed once in the world frame, where composing a subtree is a sum;
    then M_ji = (Ad_{g_W,j} S_j)ᵀ I^c_i (Ad_{g_W,i} S_i) for j on the support of i (eq. 6.20–6.21,
    frame-invariant), a 6-term dot product per pair instead of a wrench carried joint by joint.
    """
    nb = ints.shape[0]
    P_R_B, P_p_B = local_transforms(ints, reals, q)
    W_R_B, W_p_B = world_poses(ints, P_R_B, P_p_B)
    nv = M.shape[0]
    M[:, :] = 0.0  # entries of joints on different branches stay zero
    # world-frame motion subspace columns: J[:, iv + k] = Ad_{g_W,i} S_i,k
    J = np.empty((nv, 6))
    Sk = np.empty(6)
    for i in range(nb):
        iv = ints[i, I_IV]
        for k in range(ints[i, I_NV]):
            for r in range(6):
                Sk[r] = reals[i, R_S + 6 * r + k]
            motion_to_parent(W_R_B[i], W_p_B[i], Sk, J[iv + k])
    # world-frame composite inertias: I^c_i = Σ over the subtree of the bodies' world inertias
    Ic = np.zeros((nb, N_RIGID))
    for i in range(nb):
        add_rigid_inertia_to_parent(W_R_B[i], W_p_B[i], reals[i, R_RIGID : R_RIGID + N_RIGID], Ic[i])
    for i in range(nb - 1, 0, -1):
        par = ints[i, I_PARENT]
        if par >= 0:
            for k in range(N_RIGID):
                Ic[par, k] += Ic[i, k]
    F = np.empty(6)
    for i in range(nb):
        iv = ints[i, I_IV]
        nvi = ints[i, I_NV]
        for k in range(nvi):
            col = iv + k
            # F = I^c_i J_col; M_{col', col} = J_col'ᵀ F for the joint's own columns and its support
            rigid_inertia_apply(Ic[i], J[col], F)
            for kk in range(nvi):
                m = 0.0
                for r in range(6):
                    m += J[iv + kk, r] * F[r]
                M[iv + kk, col] = m
            j = ints[i, I_PARENT]
            while j >= 0:
                jv = ints[j, I_IV]
                for kk in range(ints[j, I_NV]):
                    Jr = J[jv + kk]
                    m = Jr[0] * F[0] + Jr[1] * F[1] + Jr[2] * F[2] + Jr[3] * F[3] + Jr[4] * F[4] + Jr[5] * F[5]
                    M[jv + kk, col] = m
                    M[col, jv + kk] = m
                j = ints[j, I_PARENT]


@njit(cache=True, parallel=True)
def crba_batch_kernel(ints, reals, q, M):
    """M (batch, nv, nv) for a batch of configurations, in parallel."""
    for k in prange(q.shape[0]):
        crba_kernel(ints, reals, q[k], M[k])


_FAST = FastCall(crba_kernel, CONFIG_SIGNATURE)


def crba(model, q) -> np.ndarray:
    """The joint-space inertia matrix M(q) (nv, nv), full and symmetric (kg, kg m, kg m²).

    For a free base, the top-left 6×6 block is the locked (composite) inertia of the whole
    system in the base frame (𝕄 of the reference talk). ``q`` may be a batch (batch, nq),
    giving (batch, nv, nv).
    """
    if type(q) is ND and q.dtype is F64 and q.ndim == 1 and q.shape[0] == model.nq:
        M = np.empty((model.nv, model.nv))
        _FAST.fn(*model.kernel_data[:2], q, M)
        return M
    q = as_state(model, "q", q, model.nq)
    M = np.empty(q.shape[:-1] + (model.nv, model.nv))
    if batch_size(q) is None:
        crba_kernel(*model.kernel_data[:2], q, M)
    else:
        crba_batch_kernel(*model.kernel_data[:2], q, M)
    return M
