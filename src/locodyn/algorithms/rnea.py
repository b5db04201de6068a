"""Recursive Newton–Euler algorithm: inverse dynamics τ = M(q) v̇ + b(q, v) + g(q) − Σ Jᵀ f_ext.

Featherstone (2008), Table 5.1, in body frames with (linear, angular) ordering; gravity enters
as a fictitious upward acceleration of the world, a_0 = (−g, 0) (Featherstone §5.3).
For a free base, the first six entries of τ are the wrench (force, torque) the base would need,
in the base frame; with the base acceleration of the locomotion problem, they vanish.
"""

import numpy as np
from numba import njit, prange

from locodyn.algorithms._inputs import (
    STATE_SIGNATURE,
    EMPTY_FEXT,
    F64,
    ND,
    FastCall,
    as_fext,
    as_state,
    batch_size,
    sizes_match,
)
from locodyn.algorithms._spatial import (
    add_cross_force,
    add_cross_motion,
    add_force_to_parent,
    motion_to_child,
    rigid_inertia_apply,
)
from locodyn.algorithms.kinematics import joint_force, joint_motion, local_transforms_into
from locodyn.model.model import I_PARENT, N_RIGID, R_RIGID


@njit(cache=True)
def rnea_kernel(ints, reals, gravity, q, v, a, fext, tau):
    """Write τ (nv,) for one state into ``tau``; ``fext`` (nb, 6) body-frame wrenches or an
    empty (0, 6) array. Returns False (and computes nothing) when q, v, a, tau do not fit the
    model. (Results go into caller-owned arrays: returning a new array from a kernel costs
    about 1 µs of boxing per call.)"""
    if not (sizes_match(ints, q, v) and a.shape[0] == v.shape[0] and tau.shape[0] == v.shape[0]):
        return False
    nb = ints.shape[0]
    # two allocations (about 40 ns each here), carved by leading-axis slices (free views)
    P_R_B = np.empty((nb, 3, 3))
    rows = np.empty((4 * nb + 4, 6))
    P_p_B = rows[3 * nb + 4 :, :3]
    nu, acc, f = rows[:nb], rows[nb : 2 * nb], rows[2 * nb : 3 * nb]
    a_world, vJ, aJ, h = rows[3 * nb], rows[3 * nb + 1], rows[3 * nb + 2], rows[3 * nb + 3]
    local_transforms_into(ints, reals, q, P_R_B, P_p_B)
    for r in range(3):
        a_world[r] = -gravity[r]
        a_world[3 + r] = 0.0
    has_fext = fext.shape[0] > 0
    # forward pass: ν_i = X_i ν_λ + S q̇,  a_i = X_i a_λ + S q̈ + ν_i × S q̇,
    #               f_i = I_i a_i + ν_i ×* I_i ν_i − f_ext,i   (Featherstone eq. 5.7–5.9)
    for i in range(nb):
        par = ints[i, I_PARENT]
        joint_motion(ints, reals, i, v, vJ)
        joint_motion(ints, reals, i, a, aJ)
        if par >= 0:
            motion_to_child(P_R_B[i], P_p_B[i], nu[par], nu[i])
            motion_to_child(P_R_B[i], P_p_B[i], acc[par], acc[i])
        else:
            nu[i, :] = 0.0
            motion_to_child(P_R_B[i], P_p_B[i], a_world, acc[i])
        for r in range(6):
            nu[i, r] += vJ[r]
            acc[i, r] += aJ[r]
        add_cross_motion(nu[i], vJ, acc[i])
        inertia = reals[i, R_RIGID : R_RIGID + N_RIGID]
        rigid_inertia_apply(inertia, acc[i], f[i])
        rigid_inertia_apply(inertia, nu[i], h)
        add_cross_force(nu[i], h, f[i])
        if has_fext:
            for r in range(6):
                f[i, r] -= fext[i, r]
    # backward pass: τ_i = S_iᵀ f_i,  f_λ += X_iᵀ f_i   (Featherstone eq. 5.10–5.11)
    for i in range(nb - 1, -1, -1):
        joint_force(ints, reals, i, f[i], tau)
        par = ints[i, I_PARENT]
        if par >= 0:
            add_force_to_parent(P_R_B[i], P_p_B[i], f[i], f[par])
    return True


@njit(cache=True, parallel=True)
def rnea_batch_kernel(ints, reals, gravity, q, v, a, fext, tau):
    """τ (batch, nv) for a batch of states, in parallel; ``fext`` (batch, nb, 6) or (0, 0, 6)."""
    empty = np.zeros((0, 6))
    for k in prange(q.shape[0]):
        fk = fext[k] if fext.shape[0] > 0 else empty
        rnea_kernel(ints, reals, gravity, q[k], v[k], a[k], fk, tau[k])


_FAST = FastCall(rnea_kernel, STATE_SIGNATURE)


def rnea(model, q, v, a, fext=None) -> np.ndarray:
    """Inverse dynamics by the recursive Newton–Euler algorithm, O(n).

    Args:
        model: the Model.
        q: configuration (nq,) — see :class:`~locodyn.model.model.Model` for the layout.
        v: velocity (nv,); the base twist is in the base frame, (linear, angular).
        a: acceleration v̇ (nv,); for a free base, η̇ in the base frame.
        fext: optional external wrenches (nb, 6), one per body, (force N, torque N m) in the
            body frame, applied at the body origin.

    Returns:
        τ (nv,) generalized forces (N, N m; for a free base the first 6 are the base wrench in
        the base frame). With a leading batch dimension on q, v, a (and fext), τ is (batch, nv).
    """
    # fast path: one state as float64 vectors, sizes checked by the kernel (Python costs ~0.1 µs
    # per attribute test here, so this path makes the fewest)
    if (fext is None and type(q) is ND and type(v) is ND and type(a) is ND and q.dtype is F64
            and v.dtype is F64 and a.dtype is F64 and q.ndim == 1 and v.ndim == 1 and a.ndim == 1):
        tau = np.empty(model.nv)
        if _FAST.fn(*model.kernel_data, q, v, a, EMPTY_FEXT, tau):
            return tau
    q = as_state(model, "q", q, model.nq)
    batch = batch_size(q)
    v = as_state(model, "v", v, model.nv, batch)
    a = as_state(model, "a", a, model.nv, batch)
    fext = as_fext(model, fext, batch)
    tau = np.empty(v.shape)
    if batch is None:
        rnea_kernel(*model.kernel_data, q, v, a, fext, tau)
    else:
        rnea_batch_kernel(*model.kernel_data, q, v, a, fext, tau)
    return tau


def nonlinear_effects(model, q, v) -> np.ndarray:
    """b(q, v) + g(q) (nv,) = rnea(q, v, 0): Coriolis, centrifugal and gravity terms (N, N m)."""
    q = as_state(model, "q", q, model.nq)
    return rnea(model, q, v, np.zeros(np.shape(v)))


def generalized_gravity(model, q) -> np.ndarray:
    """g(q) (nv,) = rnea(q, 0, 0): the generalized gravity forces (N, N m)."""
    q = as_state(model, "q", q, model.nq)
    zeros = np.zeros(q.shape[:-1] + (model.nv,))
    return rnea(model, q, zeros, zeros)
