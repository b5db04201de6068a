"""Recursive Newton–Euler algorithm: inverse dynamics τ = M(q) v̇ + b(q, v) + g(q) − Σ Jᵀ f_ext.

Featherstone (2008), Table 5.1, in body frames with (linear, angular) ordering; gravity enters
as a fictitious upward acceleration of the world, a_0 = (−g, 0) (Featherstone §5.3).
For a free base, the first six entries of τ are the wrench (force, torque) the base would need,
in the base frame; with the base acceleration of the locomotion problem, they vanish.
"""

import numpy as np
from numba import njit, prange

from locodyn.algorithms._inputs import as_fext, as_state, batch_size
from locodyn.algorithms.kinematics import joint_motion, local_transforms
from locodyn.lie import se3
from locodyn.model.model import I_IV, I_NV, I_PARENT, R_INERTIA, R_S


@njit(cache=True)
def rnea_kernel(ints, reals, gravity, q, v, a, fext):
    """τ (nv,) for one state; ``fext`` (nb, 6) body-frame wrenches or an empty (0, 6) array."""
    nb = ints.shape[0]
    P_R_B, P_p_B = local_transforms(ints, reals, q)
    nu = np.empty((nb, 6))
    acc = np.empty((nb, 6))
    f = np.empty((nb, 6))
    a_world = np.zeros(6)
    a_world[:3] = -gravity
    nu_world = np.zeros(6)
    # forward pass: ν_i = X_i ν_λ + S q̇,  a_i = X_i a_λ + S q̈ + ν_i × S q̇,
    #               f_i = I_i a_i + ν_i ×* I_i ν_i − f_ext,i   (Featherstone eq. 5.7–5.9)
    for i in range(nb):
        par = ints[i, I_PARENT]
        nu_p = nu[par] if par >= 0 else nu_world
        a_p = acc[par] if par >= 0 else a_world
        vJ = joint_motion(ints, reals, i, v)
        nu[i] = se3.motion_to_child(P_R_B[i], P_p_B[i], nu_p) + vJ
        acc[i] = (
            se3.motion_to_child(P_R_B[i], P_p_B[i], a_p)
            + joint_motion(ints, reals, i, a)
            + se3.cross_motion(nu[i], vJ)
        )
        inertia = reals[i, R_INERTIA : R_INERTIA + 36].reshape(6, 6)
        f[i] = inertia @ acc[i] + se3.cross_force(nu[i], inertia @ nu[i])
        if fext.shape[0] > 0:
            f[i] -= fext[i]
    # backward pass: τ_i = S_iᵀ f_i,  f_λ += X_iᵀ f_i   (Featherstone eq. 5.10–5.11)
    tau = np.empty(v.shape[0])
    for i in range(nb - 1, -1, -1):
        iv = ints[i, I_IV]
        S = reals[i, R_S : R_S + 36].reshape(6, 6)
        for k in range(ints[i, I_NV]):
            tau[iv + k] = S[:, k] @ f[i]
        par = ints[i, I_PARENT]
        if par >= 0:
            f[par] += se3.force_to_parent(P_R_B[i], P_p_B[i], f[i])
    return tau


@njit(cache=True, parallel=True)
def rnea_batch_kernel(ints, reals, gravity, q, v, a, fext):
    """τ (batch, nv) for a batch of states, in parallel; ``fext`` (batch, nb, 6) or (0, 0, 6)."""
    out = np.empty(v.shape)
    empty = np.zeros((0, 6))
    for k in prange(q.shape[0]):
        fk = fext[k] if fext.shape[0] > 0 else empty
        out[k] = rnea_kernel(ints, reals, gravity, q[k], v[k], a[k], fk)
    return out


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
    q = as_state(model, "q", q, model.nq)
    batch = batch_size(q)
    v = as_state(model, "v", v, model.nv, batch)
    a = as_state(model, "a", a, model.nv, batch)
    fext = as_fext(model, fext, batch)
    if batch is None:
        return rnea_kernel(model.ints, model.reals, model.gravity, q, v, a, fext)
    return rnea_batch_kernel(model.ints, model.reals, model.gravity, q, v, a, fext)


def nonlinear_effects(model, q, v) -> np.ndarray:
    """b(q, v) + g(q) (nv,) = rnea(q, v, 0): Coriolis, centrifugal and gravity terms (N, N m)."""
    q = as_state(model, "q", q, model.nq)
    return rnea(model, q, v, np.zeros(np.shape(v)))


def generalized_gravity(model, q) -> np.ndarray:
    """g(q) (nv,) = rnea(q, 0, 0): the generalized gravity forces (N, N m)."""
    q = as_state(model, "q", q, model.nq)
    zeros = np.zeros(q.shape[:-1] + (model.nv,))
    return rnea(model, q, zeros, zeros)
