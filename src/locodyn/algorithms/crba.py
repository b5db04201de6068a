"""Composite rigid body algorithm: the joint-space inertia matrix M(q).

Featherstone (2008), Table 6.2: composite inertias I^c_i accumulated leaf to root, then each
column block F = I^c_i S_i projected on the support chain — here in world coordinates, where
both steps are sums and dot products (see :func:`crba_kernel`). With added inertias
(:meth:`locodyn.Model.with_added_inertia`), M is that of I_rigid + I_added: linear in the
inertias, it is the rigid CRBA plus the same fill on the added inertias' composites.
"""

import numpy as np
from numba import njit, prange, uint64

from locodyn.algorithms._inputs import (
    ADDED_CONFIG_SIGNATURE,
    CONFIG_SIGNATURE,
    CRBA_DATA_SIGNATURE,
    EITHER,
    F64,
    ND,
    FastCall,
    as_state,
    batch_chunks,
    batch_size,
    with_added,
)
from locodyn.algorithms._spatial import (
    CONTRACT,
    add_rigid_inertia_to_parent,
    inertia36_times,
    motion_to_parent_in_place,
    set_inertia36_in_parent,
    set_rigid_inertia_in_parent,
)
from locodyn.algorithms.kinematics import compose_poses_inline, local_transforms_inline
from locodyn.model.joints import REVOLUTE
from locodyn.model.layout import (
    ADDED_INERTIA,
    ADDED_INERTIA_BELOW,
    N_RIGID,
    body_flags,
    body_parent,
    has_added_inertia,
    joint_axis,
    joint_kind,
    joint_nq,
    joint_nv,
    joint_q_start,
    joint_v_start,
    motion_subspace,
    nbodies,
    rigid_inertia,
    run_start,
)
from locodyn.model.model import N_ADDED
from locodyn.model.state_table import each_state_kernel_data, state_kernel_data


@njit(cache=True)
def composite_rigid_inertias(ints, reals, P_R_B, P_p_B):
    """I^c (nb, 13): inertia of the subtree rooted at each body, in that body's frame, as the
    rigid-inertia rows [m, h (3), I_o (9)] of :mod:`locodyn.algorithms._spatial`.

    I^c_λ += X_iᵀ I^c_i X_i with X_i = Ad_{g_λ,i}⁻¹ (Featherstone eq. 6.19), by the
    parallel-axis theorem on (m, h, I_o).
    """
    nb = nbodies(ints)
    Ic = np.empty((nb, N_RIGID))
    for i in range(nb):
        for k in range(N_RIGID):
            Ic[i, k] = rigid_inertia(reals, i, k)
    for i in range(nb - 1, 0, -1):
        par = body_parent(ints, i)
        if par >= 0:
            add_rigid_inertia_to_parent(P_R_B[i], P_p_B[i], Ic[i], Ic[par])
    return Ic


@njit(cache=True)
def composite_added_inertias(ints, added, P_R_B, P_p_B):
    """A^c (nb, 36): the added inertias ``added`` (nb, 36) of each subtree, in that body's frame,
    as 6×6 row-major (zero for a body without one below it): A^c_λ += X_iᵀ A^c_i X_i
    (Featherstone eq. 6.19 with a general symmetric inertia)."""
    nb = nbodies(ints)
    Ac = np.zeros((nb, N_ADDED))
    out = np.empty((1, N_ADDED))
    T = np.empty((6, 6))
    for i in range(nb):
        if body_flags(ints, i) & ADDED_INERTIA:
            for k in range(N_ADDED):
                Ac[i, k] = added[i, k]
    for i in range(nb - 1, 0, -1):
        par = body_parent(ints, i)
        if par >= 0 and body_flags(ints, i) & ADDED_INERTIA_BELOW:
            set_inertia36_in_parent(P_R_B, P_p_B, i, Ac, i, 0, out, 0, T)
            for k in range(N_ADDED):
                Ac[par, k] += out[0, k]
    return Ac


@njit(cache=True)
def composite_inertias(ints, reals, P_R_B, P_p_B, added):
    """I^c (nb, 6, 6): the composite inertias of the subtrees, rigid + added, in the body frames
    ((linear, angular) ordering): those of :func:`composite_rigid_inertias` as spatial inertia
    matrices [[m 1, −h^], [h^, I_o]], plus :func:`composite_added_inertias` of ``added``
    (nb, 36), or None for a model without added inertia."""
    rows = composite_rigid_inertias(ints, reals, P_R_B, P_p_B)
    nb = nbodies(ints)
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
    if added is not None:
        Ac = composite_added_inertias(ints, added, P_R_B, P_p_B)
        for i in range(nb):
            for r in range(6):
                for c in range(6):
                    Ic[i, r, c] += Ac[i, 6 * r + c]
    return Ic


@njit(cache=True)
def crba_workspace(nb, nv, added):
    """The two scratch arrays of :func:`crba_into` for nb bodies and nv dofs: rotations
    (2 nb, 3, 3) and rows (3 nb + nv, 13) — with ``added`` True (the model has added inertias),
    rows (4 nb + nv + 6, 36), room for their composites and a 6×6 scratch (about 40 ns each to
    allocate here, so a batch allocates them once per chunk, not per configuration)."""
    extra, width = (nb + 6, N_ADDED) if added else (0, N_RIGID)
    return np.empty((2 * nb, 3, 3)), np.empty((3 * nb + nv + extra, width))


@njit(cache=True, fastmath=CONTRACT)
def crba_kernel(ints, reals, q, M, added):
    """Write M (nv, nv), symmetric positive definite, for one configuration into ``M``, with
    ``added`` the added inertias (nb, 36) or None (``Model.kernel_added``); returns False
    (computing nothing) when q or M do not fit the model, or ``added`` is None for a model that
    has some."""
    last = nbodies(ints) - 1
    if not (q.shape[0] == joint_q_start(ints, last) + joint_nq(ints, last)
            and M.shape[0] == joint_v_start(ints, last) + joint_nv(ints, last) == M.shape[1]):
        return False
    if added is None and has_added_inertia(ints):
        return False
    R_all, rows = crba_workspace(nbodies(ints), M.shape[0], added is not None)
    crba_into(ints, reals, q, M, R_all, rows, added)
    return True


@njit(cache=True, fastmath=CONTRACT)
def crba_data_kernel(ints, reals, q, M, R_all, rows, added):
    """:func:`crba_kernel` on the scratch of a :class:`locodyn.Data` (:func:`crba_workspace`'s
    arrays, sized for ``added``): no allocation. Returns False when the sizes do not fit."""
    last = nbodies(ints) - 1
    if not (q.shape[0] == joint_q_start(ints, last) + joint_nq(ints, last)
            and M.shape[0] == joint_v_start(ints, last) + joint_nv(ints, last) == M.shape[1]):
        return False
    if added is None and has_added_inertia(ints):
        return False
    crba_into(ints, reals, q, M, R_all, rows, added)
    return True


@njit(cache=True, inline="always")
def crba_into(ints, reals, q, M, R_all, rows, added):
    """Write M (nv, nv) for one configuration q (nq,) that fits the model, using the scratch
    arrays of :func:`crba_workspace`; with ``added`` None, Numba compiles it without the
    added-inertia pass (the test is decided at compile time).

    The CRBA with every quantity in one frame, the base frame B0 (as Pinocchio does in the world
    frame): the joint columns S_b = Ad_{g_0,i} S_i and the composite inertias are expressed once
    there, where composing a subtree is a sum; then M_ji = S_b,jᵀ I^c_i S_b,i for j on the
    support of i (eq. 6.20–6.21, frame-invariant), a 6-term dot product per pair instead of a
    wrench carried joint by joint. The base frame rather than the world keeps the rounding
    independent of where the robot is.
    """
    nb = nbodies(ints)
    # the scratch carved by leading-axis slices, free views that stay C-contiguous (a reshape
    # is not free; a column slice is non-contiguous, every index into it 20 % dearer): local
    # and base-frame rotations; rows of composite inertias, local and base-frame positions (the
    # first 3 entries), joint columns (the first 6)
    P_R_B, R_b = R_all[:nb], R_all[nb:]
    Ic, P_p_B, p_b, Sb = rows[:nb], rows[nb : 2 * nb], rows[2 * nb : 3 * nb], rows[3 * nb :]
    local_transforms_inline(ints, reals, q, P_R_B, P_p_B)
    compose_poses_inline(ints, P_R_B, P_p_B, True, R_b, p_b)
    # S_b = Ad_{g_0,i} S_i (revolute: (p × R a, R a)); I^c_i = the body's inertia in B0, where
    # the root's S and inertia are its own (g_0,0 = identity, bit-identical)
    for i in range(nb):
        iv = joint_v_start(ints, i)
        root = body_parent(ints, i) < 0
        p0, p1, p2 = p_b[i, 0], p_b[i, 1], p_b[i, 2]
        if joint_kind(ints, i) == REVOLUTE and not root:
            x, y, z = joint_axis(reals, i, 0), joint_axis(reals, i, 1), joint_axis(reals, i, 2)
            w0 = R_b[i, 0, 0] * x + R_b[i, 0, 1] * y + R_b[i, 0, 2] * z
            w1 = R_b[i, 1, 0] * x + R_b[i, 1, 1] * y + R_b[i, 1, 2] * z
            w2 = R_b[i, 2, 0] * x + R_b[i, 2, 1] * y + R_b[i, 2, 2] * z
            Sb[iv, 0] = p1 * w2 - p2 * w1
            Sb[iv, 1] = p2 * w0 - p0 * w2
            Sb[iv, 2] = p0 * w1 - p1 * w0
            Sb[iv, 3], Sb[iv, 4], Sb[iv, 5] = w0, w1, w2
        else:
            for k in range(joint_nv(ints, i)):
                col = Sb[iv + k]
                for r in range(6):
                    col[r] = motion_subspace(reals, i, 6 * r + k)
                if not root:
                    motion_to_parent_in_place(R_b[i], p_b[i], col)
        if root:
            for k in range(N_RIGID):
                Ic[i, k] = rigid_inertia(reals, i, k)
        else:
            set_rigid_inertia_in_parent(R_b, p_b, i, reals, Ic, i)
    # I^c_λ += I^c_i, leaves to root (no change of frame)
    for i in range(nb - 1, 0, -1):
        par = body_parent(ints, i)
        for k in range(N_RIGID):
            Ic[par, k] += Ic[i, k]
    # M_ji = S_b,jᵀ (I^c_i S_b,i) over the support (eq. 6.21). Indices into M and S_b are
    # unsigned (uint64) there: Numba then skips the negative-index wraparound, a third of the
    # cost of these inner loops; nothing else is computed with them (uint64 with int64 is float)
    for i in range(nb):
        iv = joint_v_start(ints, i)
        nvi = joint_nv(ints, i)
        m, h0, h1, h2 = Ic[i, 0], Ic[i, 1], Ic[i, 2], Ic[i, 3]
        I00, I01, I02 = Ic[i, 4], Ic[i, 5], Ic[i, 6]
        I10, I11, I12 = Ic[i, 7], Ic[i, 8], Ic[i, 9]
        I20, I21, I22 = Ic[i, 10], Ic[i, 11], Ic[i, 12]
        for k in range(nvi):
            col = uint64(iv + k)
            # F = I^c_i S_b,col = (m v − h × ω, I_o ω + h × v)
            v0, v1, v2, w0, w1, w2 = Sb[col, 0], Sb[col, 1], Sb[col, 2], Sb[col, 3], Sb[col, 4], Sb[col, 5]
            f0 = m * v0 - (h1 * w2 - h2 * w1)
            f1 = m * v1 - (h2 * w0 - h0 * w2)
            f2 = m * v2 - (h0 * w1 - h1 * w0)
            f3 = I00 * w0 + I01 * w1 + I02 * w2 + (h1 * v2 - h2 * v1)
            f4 = I10 * w0 + I11 * w1 + I12 * w2 + (h2 * v0 - h0 * v2)
            f5 = I20 * w0 + I21 * w1 + I22 * w2 + (h0 * v1 - h1 * v0)
            # M_{col', col} = S_b,col'ᵀ F for the joint's own columns, then up its support
            for r in range(uint64(iv), col + uint64(1)):
                e = Sb[r, 0] * f0 + Sb[r, 1] * f1 + Sb[r, 2] * f2 + Sb[r, 3] * f3 + Sb[r, 4] * f4 + Sb[r, 5] * f5
                M[r, col] = e
                M[col, r] = e
            # the support, a run of consecutive bodies (one contiguous dof range) at a time; the
            # dofs between two runs (other branches) couple with none of the joint's: zeros, so
            # that each entry of M is written once (no clearing pass)
            hi = iv
            j = body_parent(ints, i)
            while j >= 0:
                start = run_start(ints, j)
                lo, top = joint_v_start(ints, start), joint_v_start(ints, j) + joint_nv(ints, j)
                for r in range(uint64(top), uint64(hi)):
                    M[r, col] = 0.0
                    M[col, r] = 0.0
                for r in range(uint64(lo), uint64(top)):
                    e = Sb[r, 0] * f0 + Sb[r, 1] * f1 + Sb[r, 2] * f2 + Sb[r, 3] * f3 + Sb[r, 4] * f4 + Sb[r, 5] * f5
                    M[r, col] = e
                    M[col, r] = e
                hi = lo
                j = body_parent(ints, start)
            for r in range(uint64(hi)):
                M[r, col] = 0.0
                M[col, r] = 0.0
    # added inertias: M += the same fill with the composites A^c_i of the added inertias alone
    # (M is linear in the bodies' inertias)
    if added is not None:
        add_added_inertia_fill(ints, added, R_all, rows, M)


@njit(cache=True)
def add_added_inertia_fill(ints, added, R_all, rows, M):
    """M_ji += S_b,jᵀ A^c_i S_b,i for j on the support of i (eq. 6.20–6.21), A^c_i the composite
    of the added inertias ``added`` (nb, 36) of body i's subtree in the base frame B0 — the CRBA
    of the added inertias alone, M being linear in the bodies' inertias (I = I_rigid + I_added).

    ``R_all`` and ``rows`` (36 wide) are the scratch of :func:`crba_into` after its fill, holding
    the poses (R_b, p_b) and the joint columns S_b in B0; its last nb + 6 rows receive the
    composites A^c (6×6 row-major) and a 6×6 scratch. Only the bodies flagged
    ADDED_INERTIA_BELOW (an added inertia in their subtree) take part. A pass of its own after
    the rigid CRBA, which it leaves as it was; a rigid-only model (``added`` None) compiles
    without it.
    """
    nb = nbodies(ints)
    nv = M.shape[0]
    R_b, p_b, Sb = R_all[nb:], rows[2 * nb : 3 * nb], rows[3 * nb : 3 * nb + nv]
    Ac, T = rows[3 * nb + nv : 4 * nb + nv], rows[4 * nb + nv :]
    # A^c_i = A_i in B0: Ad⁻ᵀ A Ad⁻¹ (the root's own, g_0,0 = identity; zero for a body without one)
    for i in range(nb):
        flags = body_flags(ints, i)
        if not flags & ADDED_INERTIA_BELOW:
            continue
        if not flags & ADDED_INERTIA:
            for k in range(N_ADDED):
                Ac[i, k] = 0.0
        elif body_parent(ints, i) < 0:
            for k in range(N_ADDED):
                Ac[i, k] = added[i, k]
        else:
            set_inertia36_in_parent(R_b, p_b, i, added, i, 0, Ac, i, T)
    # A^c_λ += A^c_i, leaves to root (no change of frame)
    for i in range(nb - 1, 0, -1):
        if body_flags(ints, i) & ADDED_INERTIA_BELOW:
            par = body_parent(ints, i)
            for k in range(N_ADDED):
                Ac[par, k] += Ac[i, k]
    # M_ji += S_b,jᵀ (A^c_i S_b,i), j = i's own dofs and up its support (one run at a time)
    for i in range(nb):
        if not body_flags(ints, i) & ADDED_INERTIA_BELOW:
            continue
        iv = joint_v_start(ints, i)
        for k in range(joint_nv(ints, i)):
            col = iv + k
            f0, f1, f2, f3, f4, f5 = inertia36_times(Ac, i, 0, Sb[col, 0], Sb[col, 1], Sb[col, 2], Sb[col, 3],
                                                     Sb[col, 4], Sb[col, 5])
            for r in range(iv, col + 1):
                e = Sb[r, 0] * f0 + Sb[r, 1] * f1 + Sb[r, 2] * f2 + Sb[r, 3] * f3 + Sb[r, 4] * f4 + Sb[r, 5] * f5
                M[r, col] += e
                if r != col:
                    M[col, r] += e
            j = body_parent(ints, i)
            while j >= 0:
                start = run_start(ints, j)
                for r in range(joint_v_start(ints, start), joint_v_start(ints, j) + joint_nv(ints, j)):
                    e = Sb[r, 0] * f0 + Sb[r, 1] * f1 + Sb[r, 2] * f2 + Sb[r, 3] * f3 + Sb[r, 4] * f4 + Sb[r, 5] * f5
                    M[r, col] += e
                    M[col, r] += e
                j = body_parent(ints, start)


@njit(cache=True, fastmath=CONTRACT)
def crba_run(ints, reals, q, M, added, start, stop):
    """M[k] for the configurations q[k], start ≤ k < stop, on one scratch; ``added`` as for
    :func:`crba_kernel` (the caller checked it)."""
    R_all, rows = crba_workspace(nbodies(ints), M.shape[1], added is not None)
    for k in range(start, stop):
        crba_into(ints, reals, q[k], M[k], R_all, rows, added)


@njit(cache=True, parallel=True)
def crba_batch_kernel(ints, reals, q, M, added, chunks):
    """M (batch, nv, nv) for a batch of configurations, in parallel: ``chunks`` runs of
    consecutive configurations (:func:`crba_run`; the parallel body stays one call, which keeps
    its compilation short)."""
    batch = q.shape[0]
    chunks = min(batch, chunks)
    for c in prange(chunks):
        crba_run(ints, reals, q, M, added, c * batch // chunks, (c + 1) * batch // chunks)


_empty = np.empty  # bound once: the fast path is counted in 10 ns steps
_FAST = FastCall(crba_kernel, CONFIG_SIGNATURE)
_FAST_ADDED = FastCall(crba_kernel, ADDED_CONFIG_SIGNATURE)
_DATA = FastCall(crba_data_kernel, CRBA_DATA_SIGNATURE)
_DATA_ADDED = FastCall(crba_data_kernel, with_added(CRBA_DATA_SIGNATURE))


def crba(model, q, data=None) -> np.ndarray:
    """The joint-space inertia matrix M(q) (nv, nv), full and symmetric (kg, kg m, kg m²).

    For a free base, the top-left 6×6 block is the locked (composite) inertia of the whole
    system in the base frame (𝕄 of the reference talk). ``q`` may be a batch (batch, nq),
    giving (batch, nv, nv). Each body's inertia is I_rigid + I_added
    (:meth:`~locodyn.Model.with_added_inertia`: a symmetric 6×6 in the body frame, (linear,
    angular) order, kg, kg m, kg m²), so that ½ vᵀ M v is the kinetic energy of both.

    With ``data`` (a :class:`locodyn.Data` of this model), M goes into ``data.M`` (returned),
    on the Data's scratch: no allocation for a float64 q; a batched Data takes a batch of q.
    """
    if model.kernel_segments is not None:
        return _crba_on_state_table(model, q, data)
    if data is not None:
        return _crba_on_data(model, q, data)
    # fast path: one configuration as a float64 vector, its size checked by the kernel (each
    # Python step costs here: the shape is prebuilt, the pair unpacked without a star call)
    if type(q) is ND and q.dtype is F64 and q.ndim == 1:
        M = _empty(model.matrix_shape)
        ints, reals = model.kernel_tree
        if _FAST.fn(ints, reals, q, M, None):
            return M
        # a model with added inertia (refused by the rigid-only specialisation above)
        added = model.kernel_added
        if added is not None and _FAST_ADDED.fn(ints, reals, q, M, added):
            return M
    q = as_state(model, "q", q, model.nq)
    M = np.empty(q.shape[:-1] + (model.nv, model.nv))
    if batch_size(q) is None:
        crba_kernel(*model.kernel_tree, q, M, model.kernel_added)
    else:
        crba_batch_kernel(*model.kernel_tree, q, M, model.kernel_added, batch_chunks())
    return M


def _crba_on_state_table(model, q, data):
    """:func:`crba` of a model with Cosserat segments: the kernel on the state table of q
    (:mod:`locodyn.model.state_table`; M needs S(q), not its bias), into ``data.M`` with a Data; a
    batch state by state (one table per state)."""
    batch = None if data is None else data.check(model, "crba")
    q = as_state(model, "q", q, model.nq, EITHER if data is None else batch)
    added = model.kernel_added
    if batch_size(q) is not None:
        M = np.empty((q.shape[0], model.nv, model.nv)) if data is None else data.M
        for k, tables in each_state_kernel_data(model, q):
            crba_kernel(*tables[:2], q[k], M[k], added)
        return M
    if data is None:
        M = np.empty((model.nv, model.nv))
        crba_kernel(*state_kernel_data(model, q)[:2], q, M, added)
        return M
    call = _DATA if added is None else _DATA_ADDED
    call.fn(*state_kernel_data(model, q, None, data.state_table)[:2], q, data.M, *data.crba_scratch, added)
    return data.M


def _crba_on_data(model, q, data):
    """:func:`crba` into ``data.M`` on the Data's scratch."""
    batch = data.check(model, "crba")
    added = model.kernel_added
    call = _DATA if added is None else _DATA_ADDED
    # fast path: one float64 configuration, its size checked by the kernel
    if batch is None and type(q) is ND and q.dtype is F64 and q.ndim == 1:
        if call.fn(*model.kernel_tree, q, data.M, *data.crba_scratch, added):
            return data.M
    q = as_state(model, "q", q, model.nq, batch)
    if batch is not None:
        crba_batch_kernel(*model.kernel_tree, q, data.M, model.kernel_added, batch_chunks())
        return data.M
    call.fn(*model.kernel_tree, q, data.M, *data.crba_scratch, added)
    return data.M
