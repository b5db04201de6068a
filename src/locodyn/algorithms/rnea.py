"""Recursive Newton–Euler algorithm: inverse dynamics τ = M(q) v̇ + b(q, v) + g(q) − Σ Jᵀ f_ext.

Featherstone (2008), Table 5.1, in body frames with (linear, angular) ordering; gravity enters
as a fictitious upward acceleration of the world, a_0 = (−g, 0) (Featherstone §5.3). With added
inertias (:meth:`locodyn.Model.with_added_inertia`), each body's Newton–Euler (Kirchhoff)
equation f = I a + ν ×* (I ν) takes I = I_rigid + I_added, the added mass without weight.
For a free base, the first six entries of τ are the wrench (force, torque) the base would need,
in the base frame; with the base acceleration of the locomotion problem, they vanish.
"""

import numpy as np
from numba import njit, prange

from locodyn.algorithms._inputs import (
    ADDED_STATE_SIGNATURE,
    RNEA_DATA_SIGNATURE,
    STATE_SIGNATURE,
    EITHER,
    EMPTY_FEXT,
    F64,
    ND,
    FastCall,
    as_fext,
    as_state,
    batch_chunks,
    batch_size,
    sizes_match,
    with_added,
)
from locodyn.algorithms._spatial import CONTRACT, cross_force, inertia36_times
from locodyn.algorithms.kinematics import joint_force, joint_motion, local_transforms_inline
from locodyn.model.joints import REVOLUTE
from locodyn.model.layout import (
    ADDED_INERTIA,
    VARIABLE_SUBSPACE,
    body_flags,
    body_parent,
    has_added_inertia,
    joint_axis,
    joint_bias,
    joint_kind,
    joint_v_start,
    nbodies,
    rigid_inertia,
)
from locodyn.model.state_table import each_state_kernel_data, state_kernel_data


@njit(cache=True)
def rnea_workspace(nb, na):
    """The two scratch arrays of :func:`rnea_into` for nb bodies, na of them with room for added
    inertias (nb if the model has some, else 0): rotations (nb, 3, 3), rows (4 nb + 2 + na, 6).
    About 40 ns each to allocate here: a batch allocates them once per chunk."""
    return np.empty((nb, 3, 3)), np.empty((4 * nb + 2 + na, 6))


@njit(cache=True, fastmath=CONTRACT)
def rnea_kernel(ints, reals, gravity, q, v, a, fext, tau, added):
    """Write τ (nv,) for one state into ``tau``; ``fext`` (nb, 6) body-frame wrenches or an
    empty (0, 6) array; ``added`` the added inertias (nb, 36) or None (``Model.kernel_added``).
    Returns False (and computes nothing) when q, v, a, tau do not fit the model, or ``added`` is
    None for a model that has some. (Results go into caller-owned arrays: returning a new array
    from a kernel costs about 1 µs of boxing per call.)"""
    if not (sizes_match(ints, q, v) and a.shape[0] == v.shape[0] and tau.shape[0] == v.shape[0]):
        return False
    if added is None:
        if has_added_inertia(ints):
            return False
        P_R_B, rows = rnea_workspace(nbodies(ints), 0)
    else:
        P_R_B, rows = rnea_workspace(nbodies(ints), nbodies(ints))
    rnea_into(ints, reals, gravity, q, v, a, fext, tau, P_R_B, rows, added)
    return True


@njit(cache=True, fastmath=CONTRACT)
def rnea_data_kernel(ints, reals, gravity, q, v, a, fext, tau, P_R_B, rows, added):
    """:func:`rnea_kernel` on the scratch of a :class:`locodyn.Data` (:func:`rnea_workspace`'s
    arrays, sized for ``added``): no allocation. Returns False when the sizes do not fit."""
    if not (sizes_match(ints, q, v) and a.shape[0] == v.shape[0] and tau.shape[0] == v.shape[0]):
        return False
    if added is None and has_added_inertia(ints):
        return False
    rnea_into(ints, reals, gravity, q, v, a, fext, tau, P_R_B, rows, added)
    return True


@njit(cache=True, inline="always")
def rnea_into(ints, reals, gravity, q, v, a, fext, tau, P_R_B, rows, added):
    """:func:`rnea_kernel` for a state that fits the model, on the scratch arrays of
    :func:`rnea_workspace`. With ``added`` None, Numba compiles it without the added-inertia
    pass (the test is decided at compile time)."""
    nb = nbodies(ints)
    # the scratch rows carved by leading-axis slices (free views that stay C-contiguous;
    # positions in the first 3 entries of their rows); the passes index the arrays directly, in
    # scalars: handing row views to small helpers made the backward pass about 6× slower
    # (Numba 0.68)
    P_p_B = rows[3 * nb + 2 :]
    nu, acc, f = rows[:nb], rows[nb : 2 * nb], rows[2 * nb : 3 * nb]
    vJ, aJ = rows[3 * nb], rows[3 * nb + 1]
    local_transforms_inline(ints, reals, q, P_R_B, P_p_B)
    has_fext = fext.shape[0] > 0
    # forward pass: ν_i = X_i ν_λ + S q̇,  a_i = X_i a_λ + S q̈ + ν_i × S q̇ (+ Ṡ q̇ for a q-dependent S),
    #               f_i = I_i a_i + ν_i ×* I_i ν_i − f_ext,i   (Featherstone eq. 5.7–5.9),
    # with X_i ν = Ad_{g_λ,i}⁻¹ ν = (Rᵀ (v − p × ω), Rᵀ ω) and a_0 = (−g, 0) for the root's parent
    for i in range(nb):
        par = body_parent(ints, i)
        iv = joint_v_start(ints, i)
        if joint_kind(ints, i) == REVOLUTE:
            # S = (0, a)
            x, y, z = joint_axis(reals, i, 0), joint_axis(reals, i, 1), joint_axis(reals, i, 2)
            j0 = j1 = j2 = 0.0
            j3, j4, j5 = x * v[iv], y * v[iv], z * v[iv]
            k0 = k1 = k2 = 0.0
            k3, k4, k5 = x * a[iv], y * a[iv], z * a[iv]
        else:
            joint_motion(ints, reals, i, v, vJ)
            joint_motion(ints, reals, i, a, aJ)
            j0, j1, j2, j3, j4, j5 = vJ[0], vJ[1], vJ[2], vJ[3], vJ[4], vJ[5]
            k0, k1, k2, k3, k4, k5 = aJ[0], aJ[1], aJ[2], aJ[3], aJ[4], aJ[5]
            if body_flags(ints, i) & VARIABLE_SUBSPACE:
                # S q̈ + Ṡ q̇: the bias of a q-dependent S, from the state table
                k0, k1, k2 = k0 + joint_bias(reals, i, 0), k1 + joint_bias(reals, i, 1), k2 + joint_bias(reals, i, 2)
                k3, k4, k5 = k3 + joint_bias(reals, i, 3), k4 + joint_bias(reals, i, 4), k5 + joint_bias(reals, i, 5)
        if par >= 0:
            u0, u1, u2, u3, u4, u5 = nu[par, 0], nu[par, 1], nu[par, 2], nu[par, 3], nu[par, 4], nu[par, 5]
            b0, b1, b2, b3, b4, b5 = acc[par, 0], acc[par, 1], acc[par, 2], acc[par, 3], acc[par, 4], acc[par, 5]
        else:
            u0 = u1 = u2 = u3 = u4 = u5 = 0.0
            b0, b1, b2 = -gravity[0], -gravity[1], -gravity[2]
            b3 = b4 = b5 = 0.0
        p0, p1, p2 = P_p_B[i, 0], P_p_B[i, 1], P_p_B[i, 2]
        R00, R01, R02 = P_R_B[i, 0, 0], P_R_B[i, 0, 1], P_R_B[i, 0, 2]
        R10, R11, R12 = P_R_B[i, 1, 0], P_R_B[i, 1, 1], P_R_B[i, 1, 2]
        R20, R21, R22 = P_R_B[i, 2, 0], P_R_B[i, 2, 1], P_R_B[i, 2, 2]
        # ν_i = X_i ν_λ + S q̇
        l0, l1, l2 = u0 - (p1 * u5 - p2 * u4), u1 - (p2 * u3 - p0 * u5), u2 - (p0 * u4 - p1 * u3)
        n0 = R00 * l0 + R10 * l1 + R20 * l2 + j0
        n1 = R01 * l0 + R11 * l1 + R21 * l2 + j1
        n2 = R02 * l0 + R12 * l1 + R22 * l2 + j2
        n3 = R00 * u3 + R10 * u4 + R20 * u5 + j3
        n4 = R01 * u3 + R11 * u4 + R21 * u5 + j4
        n5 = R02 * u3 + R12 * u4 + R22 * u5 + j5
        # a_i = X_i a_λ + S q̈ + ν_i × S q̇  (ad_ν vJ = (ω × vJ_lin + v × vJ_ang, ω × vJ_ang))
        l0, l1, l2 = b0 - (p1 * b5 - p2 * b4), b1 - (p2 * b3 - p0 * b5), b2 - (p0 * b4 - p1 * b3)
        e0 = R00 * l0 + R10 * l1 + R20 * l2 + k0 + (n4 * j2 - n5 * j1 + n1 * j5 - n2 * j4)
        e1 = R01 * l0 + R11 * l1 + R21 * l2 + k1 + (n5 * j0 - n3 * j2 + n2 * j3 - n0 * j5)
        e2 = R02 * l0 + R12 * l1 + R22 * l2 + k2 + (n3 * j1 - n4 * j0 + n0 * j4 - n1 * j3)
        e3 = R00 * b3 + R10 * b4 + R20 * b5 + k3 + (n4 * j5 - n5 * j4)
        e4 = R01 * b3 + R11 * b4 + R21 * b5 + k4 + (n5 * j3 - n3 * j5)
        e5 = R02 * b3 + R12 * b4 + R22 * b5 + k5 + (n3 * j4 - n4 * j3)
        nu[i, 0], nu[i, 1], nu[i, 2], nu[i, 3], nu[i, 4], nu[i, 5] = n0, n1, n2, n3, n4, n5
        acc[i, 0], acc[i, 1], acc[i, 2], acc[i, 3], acc[i, 4], acc[i, 5] = e0, e1, e2, e3, e4, e5
        # f_i = I a_i + ν_i ×* (I ν_i), I ν = (m v − h × ω, I_o ω + h × v) on the rigid row (m, h, I_o)
        m = rigid_inertia(reals, i, 0)
        h0, h1, h2 = rigid_inertia(reals, i, 1), rigid_inertia(reals, i, 2), rigid_inertia(reals, i, 3)
        I00, I01, I02 = rigid_inertia(reals, i, 4), rigid_inertia(reals, i, 5), rigid_inertia(reals, i, 6)
        I10, I11, I12 = rigid_inertia(reals, i, 7), rigid_inertia(reals, i, 8), rigid_inertia(reals, i, 9)
        I20, I21, I22 = rigid_inertia(reals, i, 10), rigid_inertia(reals, i, 11), rigid_inertia(reals, i, 12)
        g0 = m * n0 - (h1 * n5 - h2 * n4)
        g1 = m * n1 - (h2 * n3 - h0 * n5)
        g2 = m * n2 - (h0 * n4 - h1 * n3)
        g3 = I00 * n3 + I01 * n4 + I02 * n5 + (h1 * n2 - h2 * n1)
        g4 = I10 * n3 + I11 * n4 + I12 * n5 + (h2 * n0 - h0 * n2)
        g5 = I20 * n3 + I21 * n4 + I22 * n5 + (h0 * n1 - h1 * n0)
        # ad*_ν g = (ω × g_lin, ω × g_ang + v × g_lin)
        f[i, 0] = m * e0 - (h1 * e5 - h2 * e4) + (n4 * g2 - n5 * g1)
        f[i, 1] = m * e1 - (h2 * e3 - h0 * e5) + (n5 * g0 - n3 * g2)
        f[i, 2] = m * e2 - (h0 * e4 - h1 * e3) + (n3 * g1 - n4 * g0)
        f[i, 3] = I00 * e3 + I01 * e4 + I02 * e5 + (h1 * e2 - h2 * e1) + (n4 * g5 - n5 * g4 + n1 * g2 - n2 * g1)
        f[i, 4] = I10 * e3 + I11 * e4 + I12 * e5 + (h2 * e0 - h0 * e2) + (n5 * g3 - n3 * g5 + n2 * g0 - n0 * g2)
        f[i, 5] = I20 * e3 + I21 * e4 + I22 * e5 + (h0 * e1 - h1 * e0) + (n3 * g4 - n4 * g3 + n0 * g1 - n1 * g0)
        if has_fext:
            for r in range(6):
                f[i, r] -= fext[i, r]
    # added inertias: f_i += A_i (a_i + (g_i, 0)) + ν_i ×* (A_i ν_i)   (Kirchhoff, I = I_rigid + A_i)
    if added is not None:
        add_added_inertia_wrenches(ints, added, gravity, P_R_B, rows)
    # backward pass: τ_i = S_iᵀ f_i,  f_λ += X_iᵀ f_i = (R F, p × R F + R τ)   (eq. 5.10–5.11)
    for i in range(nb - 1, -1, -1):
        f0, f1, f2, f3, f4, f5 = f[i, 0], f[i, 1], f[i, 2], f[i, 3], f[i, 4], f[i, 5]
        if joint_kind(ints, i) == REVOLUTE:
            tau[joint_v_start(ints, i)] = joint_axis(reals, i, 0) * f3 + joint_axis(reals, i, 1) * f4 + joint_axis(reals, i, 2) * f5
        else:
            joint_force(ints, reals, i, f[i], tau)
        par = body_parent(ints, i)
        if par < 0:
            continue
        R00, R01, R02 = P_R_B[i, 0, 0], P_R_B[i, 0, 1], P_R_B[i, 0, 2]
        R10, R11, R12 = P_R_B[i, 1, 0], P_R_B[i, 1, 1], P_R_B[i, 1, 2]
        R20, R21, R22 = P_R_B[i, 2, 0], P_R_B[i, 2, 1], P_R_B[i, 2, 2]
        p0, p1, p2 = P_p_B[i, 0], P_p_B[i, 1], P_p_B[i, 2]
        F0 = R00 * f0 + R01 * f1 + R02 * f2
        F1 = R10 * f0 + R11 * f1 + R12 * f2
        F2 = R20 * f0 + R21 * f1 + R22 * f2
        f[par, 0] += F0
        f[par, 1] += F1
        f[par, 2] += F2
        f[par, 3] += p1 * F2 - p2 * F1 + R00 * f3 + R01 * f4 + R02 * f5
        f[par, 4] += p2 * F0 - p0 * F2 + R10 * f3 + R11 * f4 + R12 * f5
        f[par, 5] += p0 * F1 - p1 * F0 + R20 * f3 + R21 * f4 + R22 * f5


@njit(cache=True)
def add_added_inertia_wrenches(ints, added, gravity, P_R_B, rows):
    """f_i += A_i (a_i + (g_i, 0)) + ν_i ×* (A_i ν_i) for each body i with an added inertia A_i
    (added[i] (36,), 6×6 row-major, body frame): Kirchhoff's equations with I = I_rigid + A_i, f_i being the
    rigid part, linear in I. a_i + (g_i, 0) is the body's true acceleration (a_i holds the
    fictitious world acceleration a_0 = (−g, 0)): the added mass has no weight. ``P_R_B`` and
    ``rows`` are the scratch of :func:`rnea_into` after its forward pass (twists ν, accelerations
    a and wrenches f in its first 3 nb rows); rows 4 nb + 2 … 5 nb + 1 receive g_i = R_W,iᵀ g,
    the gravity in each body frame (first 3 entries).

    A pass of its own after the rigid forward pass of :func:`rnea_into`, which it leaves as it
    was; a rigid-only model (``added`` None) compiles without it.
    """
    nb = nbodies(ints)
    nu, acc, f, grav = rows[:nb], rows[nb : 2 * nb], rows[2 * nb : 3 * nb], rows[4 * nb + 2 :]
    for i in range(nb):
        # g_i = R_λ,iᵀ g_λ, from g in the world for the root
        par = body_parent(ints, i)
        if par >= 0:
            w0, w1, w2 = grav[par, 0], grav[par, 1], grav[par, 2]
        else:
            w0, w1, w2 = gravity[0], gravity[1], gravity[2]
        g0 = P_R_B[i, 0, 0] * w0 + P_R_B[i, 1, 0] * w1 + P_R_B[i, 2, 0] * w2
        g1 = P_R_B[i, 0, 1] * w0 + P_R_B[i, 1, 1] * w1 + P_R_B[i, 2, 1] * w2
        g2 = P_R_B[i, 0, 2] * w0 + P_R_B[i, 1, 2] * w1 + P_R_B[i, 2, 2] * w2
        grav[i, 0], grav[i, 1], grav[i, 2] = g0, g1, g2
        if not body_flags(ints, i) & ADDED_INERTIA:
            continue
        n0, n1, n2, n3, n4, n5 = nu[i, 0], nu[i, 1], nu[i, 2], nu[i, 3], nu[i, 4], nu[i, 5]
        # y = A ν,  z = A (a + (g_i, 0)),  f += z + ν ×* y
        y0, y1, y2, y3, y4, y5 = inertia36_times(added, i, 0, n0, n1, n2, n3, n4, n5)
        z0, z1, z2, z3, z4, z5 = inertia36_times(added, i, 0, acc[i, 0] + g0, acc[i, 1] + g1, acc[i, 2] + g2,
                                                 acc[i, 3], acc[i, 4], acc[i, 5])
        x0, x1, x2, x3, x4, x5 = cross_force(n0, n1, n2, n3, n4, n5, y0, y1, y2, y3, y4, y5)
        f[i, 0] += z0 + x0
        f[i, 1] += z1 + x1
        f[i, 2] += z2 + x2
        f[i, 3] += z3 + x3
        f[i, 4] += z4 + x4
        f[i, 5] += z5 + x5


@njit(cache=True, fastmath=CONTRACT)
def rnea_run(ints, reals, gravity, q, v, a, fext, tau, added, start, stop):
    """τ[k] for the states k, start ≤ k < stop, on one scratch; ``fext`` (batch, nb, 6) or
    empty (0, 0, 6); ``added`` as for :func:`rnea_kernel` (the caller checked it)."""
    P_R_B, rows = rnea_workspace(nbodies(ints), 0 if added is None else nbodies(ints))
    empty = np.zeros((0, 6))
    for k in range(start, stop):
        fk = fext[k] if fext.shape[0] > 0 else empty
        rnea_into(ints, reals, gravity, q[k], v[k], a[k], fk, tau[k], P_R_B, rows, added)


@njit(cache=True, parallel=True)
def rnea_batch_kernel(ints, reals, gravity, q, v, a, fext, tau, added, chunks):
    """τ (batch, nv) for a batch of states, in parallel: ``chunks`` runs of consecutive states
    (:func:`rnea_run`; the parallel body stays one call, which keeps its compilation short)."""
    batch = q.shape[0]
    chunks = min(batch, chunks)
    for c in prange(chunks):
        rnea_run(ints, reals, gravity, q, v, a, fext, tau, added, c * batch // chunks, (c + 1) * batch // chunks)


_empty = np.empty  # bound once: the fast path is counted in 10 ns steps
_FAST = FastCall(rnea_kernel, STATE_SIGNATURE)
_FAST_ADDED = FastCall(rnea_kernel, ADDED_STATE_SIGNATURE)
_DATA = FastCall(rnea_data_kernel, RNEA_DATA_SIGNATURE)
_DATA_ADDED = FastCall(rnea_data_kernel, with_added(RNEA_DATA_SIGNATURE))


def rnea(model, q, v, a, fext=None, data=None) -> np.ndarray:
    """Inverse dynamics by the recursive Newton–Euler algorithm, O(n).

    Each body's inertia is I_rigid + I_added (:meth:`~locodyn.Model.with_added_inertia`: a
    symmetric 6×6 in the body frame, (linear, angular) order, kg, kg m, kg m²), in its
    Newton–Euler (Kirchhoff) equations f = I a + ν ×* (I ν); gravity acts on the rigid mass only.

    Args:
        model: the Model.
        q: configuration (nq,) — see :class:`~locodyn.model.model.Model` for the layout.
        v: velocity (nv,); the base twist is in the base frame, (linear, angular).
        a: acceleration v̇ (nv,); for a free base, η̇ in the base frame.
        fext: optional external wrenches (nb, 6), one per body, (force N, torque N m) in the
            body frame, applied at the body origin.
        data: optional :class:`locodyn.Data` of this model: τ goes into ``data.tau`` (which is
            returned) on the Data's scratch, with no allocation for float64 inputs; a batched
            Data (``Data(model, batch=B)``) takes a batch of B states.

    Returns:
        τ (nv,) generalized forces (N, N m; for a free base the first 6 are the base wrench in
        the base frame). With a leading batch dimension on q, v, a (and fext), τ is (batch, nv).
    """
    if model.kernel_segments is not None:
        return _rnea_on_state_table(model, q, v, a, fext, data)
    if data is not None:
        return _rnea_on_data(model, q, v, a, fext, data)
    # fast path: one state as float64 vectors, sizes checked by the kernel (Python costs ~0.1 µs
    # per attribute test here, so this path makes the fewest)
    if (fext is None and type(q) is ND and type(v) is ND and type(a) is ND and q.dtype is F64
            and v.dtype is F64 and a.dtype is F64 and q.ndim == 1 and v.ndim == 1 and a.ndim == 1):
        tau = _empty(model.nv)
        ints, reals, gravity = model.kernel_data
        if _FAST.fn(ints, reals, gravity, q, v, a, EMPTY_FEXT, tau, None):
            return tau
        # a model with added inertia (refused by the rigid-only specialisation above)
        added = model.kernel_added
        if added is not None and _FAST_ADDED.fn(ints, reals, gravity, q, v, a, EMPTY_FEXT, tau, added):
            return tau
    q = as_state(model, "q", q, model.nq)
    batch = batch_size(q)
    v = as_state(model, "v", v, model.nv, batch)
    a = as_state(model, "a", a, model.nv, batch)
    fext = as_fext(model, fext, batch)
    tau = np.empty(v.shape)
    if batch is None:
        rnea_kernel(*model.kernel_data, q, v, a, fext, tau, model.kernel_added)
    else:
        rnea_batch_kernel(*model.kernel_data, q, v, a, fext, tau, model.kernel_added, batch_chunks())
    return tau


def _rnea_on_state_table(model, q, v, a, fext, data):
    """:func:`rnea` of a model with Cosserat segments: the kernel on the state table of (q, v)
    (:mod:`locodyn.model.state_table`), into ``data.tau`` with a Data; a batch state by state
    (one table per state)."""
    batch = None if data is None else data.check(model, "rnea")
    q = as_state(model, "q", q, model.nq, EITHER if data is None else batch)
    batch = batch_size(q)
    v = as_state(model, "v", v, model.nv, batch)
    a = as_state(model, "a", a, model.nv, batch)
    fext = as_fext(model, fext, batch)
    added = model.kernel_added
    if batch is not None:
        tau = np.empty(v.shape) if data is None else data.tau
        for k, tables in each_state_kernel_data(model, q, v):
            rnea_kernel(*tables, q[k], v[k], a[k], fext[k] if fext.shape[0] > 0 else EMPTY_FEXT, tau[k], added)
        return tau
    if data is None:
        tau = np.empty(model.nv)
        rnea_kernel(*state_kernel_data(model, q, v), q, v, a, fext, tau, added)
        return tau
    call = _DATA if added is None else _DATA_ADDED
    call.fn(*state_kernel_data(model, q, v, data.state_table), q, v, a, fext, data.tau, *data.rnea_scratch, added)
    return data.tau


def _rnea_on_data(model, q, v, a, fext, data):
    """:func:`rnea` into ``data.tau`` on the Data's scratch."""
    batch = data.check(model, "rnea")
    # fast path: one state as float64 vectors, sizes checked by the kernel
    if (batch is None and fext is None and type(q) is ND and type(v) is ND and type(a) is ND and q.dtype is F64
            and v.dtype is F64 and a.dtype is F64 and q.ndim == 1 and v.ndim == 1 and a.ndim == 1):
        added = model.kernel_added
        call = _DATA if added is None else _DATA_ADDED
        if call.fn(*model.kernel_data, q, v, a, EMPTY_FEXT, data.tau, *data.rnea_scratch, added):
            return data.tau
    q = as_state(model, "q", q, model.nq, batch)
    v = as_state(model, "v", v, model.nv, batch)
    a = as_state(model, "a", a, model.nv, batch)
    fext = as_fext(model, fext, batch)
    if batch is not None:
        rnea_batch_kernel(*model.kernel_data, q, v, a, fext, data.tau, model.kernel_added, batch_chunks())
        return data.tau
    ints, reals, gravity = model.kernel_data
    added = model.kernel_added
    call = _DATA if added is None else _DATA_ADDED
    call.fn(ints, reals, gravity, q, v, a, fext, data.tau, *data.rnea_scratch, added)
    return data.tau


def nonlinear_effects(model, q, v) -> np.ndarray:
    """b(q, v) + g(q) (nv,) = rnea(q, v, 0): Coriolis, centrifugal and gravity terms (N, N m), with
    each body's inertia I_rigid + I_added (the added inertia's Kirchhoff bias ν ×* (I_added ν),
    no weight)."""
    q = as_state(model, "q", q, model.nq)
    return rnea(model, q, v, np.zeros(np.shape(v)))


def generalized_gravity(model, q) -> np.ndarray:
    """g(q) (nv,) = rnea(q, 0, 0): the generalized gravity forces (N, N m), of the rigid masses
    only (an added inertia has no weight)."""
    q = as_state(model, "q", q, model.nq)
    zeros = np.zeros(q.shape[:-1] + (model.nv,))
    return rnea(model, q, zeros, zeros)
