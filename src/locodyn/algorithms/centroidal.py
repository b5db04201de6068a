"""Centre of mass, centroidal momentum, kinetic and potential energy.

Added inertias (:meth:`locodyn.Model.with_added_inertia`): the kinetic energy includes them,
T = ½ Σ ν_iᵀ (I_rigid,i + I_added,i) ν_i = ½ vᵀ M v, the energy the dynamics conserves in void.
The centre of mass, the centroidal momentum (and its matrix) and the potential energy are those
of the rigid bodies only: an added mass has no position and no weight. The momentum of body +
added inertia is the base rows of M v, μ = 𝕄 η + m ṙ (:func:`locodyn.locked_inertia`).
"""

import numpy as np
from numba import njit, prange

from locodyn.algorithms._inputs import as_state, batch_size
from locodyn.algorithms._spatial import add_force_to_parent, inertia36_times, rigid_inertia_apply
from locodyn.algorithms.crba import composite_rigid_inertias
from locodyn.algorithms.kinematics import body_twists, local_transforms, world_poses
from locodyn.model.layout import (
    ADDED_INERTIA,
    N_RIGID,
    body_com,
    body_flags,
    body_mass,
    joint_nv,
    joint_v_start,
    motion_subspace,
    nbodies,
    rigid_inertia_row,
)
from locodyn.model.state_table import each_state_kernel_data, state_kernel_data


@njit(cache=True)
def _com(ints, reals, W_R_B, W_p_B):
    """c (3,) = Σ m_i (W_R_i c_i + W_p_i) / Σ m_i (m, world frame), from the world poses."""
    c = np.zeros(3)
    mass = 0.0
    for i in range(nbodies(ints)):
        m = body_mass(reals, i)
        for r in range(3):
            c[r] += m * (W_R_B[i, r, 0] * body_com(reals, i, 0) + W_R_B[i, r, 1] * body_com(reals, i, 1)
                         + W_R_B[i, r, 2] * body_com(reals, i, 2) + W_p_B[i, r])
        mass += m
    return c / mass


@njit(cache=True)
def com_kernel(ints, reals, q):
    """Centre of mass (3,) in the world (m)."""
    P_R_B, P_p_B = local_transforms(ints, reals, q)
    W_R_B, W_p_B = world_poses(ints, P_R_B, P_p_B)
    return _com(ints, reals, W_R_B, W_p_B)


@njit(cache=True)
def centroidal_kernel(ints, reals, q, v, nv):
    """(h_G (6,), A_G (6, nv)): centroidal momentum (linear, angular about the CoM, world axes)
    and its matrix, h_G = A_G v, of the rigid bodies (added inertias left out).

    Column block of joint i: the momentum I^c_i S_i of the subtree it moves, carried to the
    world (Ad_{g_W,i}⁻ᵀ) and shifted to the CoM: σ_G = σ_O − c × p (Orin & Goswami 2008).
    """
    P_R_B, P_p_B = local_transforms(ints, reals, q)
    W_R_B, W_p_B = world_poses(ints, P_R_B, P_p_B)
    Ic = composite_rigid_inertias(ints, reals, P_R_B, P_p_B)
    c = _com(ints, reals, W_R_B, W_p_B)
    A = np.zeros((6, nv))
    tmp = np.empty((3, 6))
    Sk, f, h = tmp[0], tmp[1], tmp[2]
    for i in range(nbodies(ints)):
        iv = joint_v_start(ints, i)
        for k in range(joint_nv(ints, i)):
            for r in range(6):
                Sk[r] = motion_subspace(reals, i, 6 * r + k)
            rigid_inertia_apply(Ic[i], Sk, f)
            h[:] = 0.0
            add_force_to_parent(W_R_B[i], W_p_B[i], f, h)
            # σ_G = σ_O − c × p
            h[3] -= c[1] * h[2] - c[2] * h[1]
            h[4] -= c[2] * h[0] - c[0] * h[2]
            h[5] -= c[0] * h[1] - c[1] * h[0]
            A[:, iv + k] = h
    hG = np.zeros(6)
    for r in range(6):
        for j in range(nv):
            hG[r] += A[r, j] * v[j]
    return hG, A


@njit(cache=True)
def kinetic_energy_kernel(ints, reals, q, v, added):
    """T = ½ Σ ν_iᵀ I_i ν_i (J), I_i = I_rigid + I_added in the body frame; ``added`` the added
    inertias (nb, 36) or None for a model without (``Model.kernel_added``)."""
    P_R_B, P_p_B = local_transforms(ints, reals, q)
    nu = body_twists(ints, reals, P_R_B, P_p_B, v)
    return kinetic_energy_of_twists(ints, reals, nu, added, np.empty(6))


@njit(cache=True)
def kinetic_energy_of_twists(ints, reals, nu, added, h):
    """T = ½ Σ ν_iᵀ I_i ν_i (J) from the body twists nu (nb, 6) in the body frames; h (6,) is
    scratch (no allocation)."""
    T = 0.0
    for i in range(nbodies(ints)):
        rigid_inertia_apply(rigid_inertia_row(reals, i), nu[i], h)
        for r in range(6):
            T += 0.5 * nu[i, r] * h[r]
    if added is None:
        return T
    for i in range(nbodies(ints)):
        if body_flags(ints, i) & ADDED_INERTIA:
            # + ½ νᵀ A ν
            n0, n1, n2, n3, n4, n5 = nu[i, 0], nu[i, 1], nu[i, 2], nu[i, 3], nu[i, 4], nu[i, 5]
            a0, a1, a2, a3, a4, a5 = inertia36_times(added, i, 0, n0, n1, n2, n3, n4, n5)
            T += 0.5 * (n0 * a0 + n1 * a1 + n2 * a2 + n3 * a3 + n4 * a4 + n5 * a5)
    return T


@njit(cache=True)
def potential_energy_kernel(ints, reals, gravity, q):
    """U = −Σ m_i g · c_i (J), c_i the world position of body i's CoM."""
    P_R_B, P_p_B = local_transforms(ints, reals, q)
    W_R_B, W_p_B = world_poses(ints, P_R_B, P_p_B)
    return potential_energy_of_poses(ints, reals, gravity, W_R_B, W_p_B)


@njit(cache=True)
def potential_energy_of_poses(ints, reals, gravity, W_R_B, W_p_B):
    """U = −Σ m_i g · c_i (J) from the body poses in the world (no allocation)."""
    U = 0.0
    for i in range(nbodies(ints)):
        m = body_mass(reals, i)
        for r in range(3):
            U -= m * gravity[r] * (W_R_B[i, r, 0] * body_com(reals, i, 0) + W_R_B[i, r, 1] * body_com(reals, i, 1)
                                   + W_R_B[i, r, 2] * body_com(reals, i, 2) + W_p_B[i, r])
    return U


@njit(cache=True, parallel=True)
def _com_batch(ints, reals, q):
    out = np.empty((q.shape[0], 3))
    for k in prange(q.shape[0]):
        out[k] = com_kernel(ints, reals, q[k])
    return out


@njit(cache=True, parallel=True)
def _centroidal_batch(ints, reals, q, v, nv):
    h = np.empty((q.shape[0], 6))
    A = np.empty((q.shape[0], 6, nv))
    for k in prange(q.shape[0]):
        h[k], A[k] = centroidal_kernel(ints, reals, q[k], v[k], nv)
    return h, A


@njit(cache=True, parallel=True)
def _kinetic_batch(ints, reals, q, v, added):
    out = np.empty(q.shape[0])
    for k in prange(q.shape[0]):
        out[k] = kinetic_energy_kernel(ints, reals, q[k], v[k], added)
    return out


@njit(cache=True, parallel=True)
def _potential_batch(ints, reals, gravity, q):
    out = np.empty(q.shape[0])
    for k in prange(q.shape[0]):
        out[k] = potential_energy_kernel(ints, reals, gravity, q[k])
    return out


def _tables(model, where, q):
    """The kernel data of one state q: the model's, or for a model with Cosserat segments its
    state table at q (these kernels read S(q) and the transforms only)."""
    if model.kernel_segments is None:
        return model.kernel_data
    return state_kernel_data(model, q)


def center_of_mass(model, q) -> np.ndarray:
    """Position of the centre of mass (3,) in the world (m) of the rigid masses (an added inertia
    has no position); (batch, 3) for a batch of q."""
    q = as_state(model, "q", q, model.nq)
    if batch_size(q) is None:
        return com_kernel(*_tables(model, "center_of_mass", q)[:2], q)
    if model.kernel_segments is not None:
        return np.array([com_kernel(*tables[:2], q[k]) for k, tables in each_state_kernel_data(model, q)])
    return _com_batch(*model.kernel_data[:2], q)


def centroidal_momentum(model, q, v) -> np.ndarray:
    """Centroidal momentum h_G (6,): linear momentum (kg m/s) and angular momentum about the
    centre of mass (kg m²/s), in world axes, of the rigid bodies only (added inertias left out:
    the momentum of body + added inertia is μ = 𝕄 η + m ṙ of :func:`locodyn.locked_inertia`,
    the base rows of M v); (batch, 6) for a batch."""
    return centroidal_momentum_matrix(model, q, v)[0]


def centroidal_momentum_matrix(model, q, v=None):
    """(h_G, A_G): the centroidal momentum (6,) and its matrix A_G (6, nv) with h_G = A_G v
    (world axes, angular part about the CoM), of the rigid bodies only (see
    :func:`centroidal_momentum`). With ``v=None``, h_G is zero. Batches: (batch, 6),
    (batch, 6, nv)."""
    q = as_state(model, "q", q, model.nq)
    batch = batch_size(q)
    v = np.zeros(q.shape[:-1] + (model.nv,)) if v is None else as_state(model, "v", v, model.nv, batch)
    if batch is None:
        return centroidal_kernel(*_tables(model, "centroidal_momentum_matrix", q)[:2], q, v, model.nv)
    if model.kernel_segments is not None:
        pairs = [centroidal_kernel(*tables[:2], q[k], v[k], model.nv) for k, tables in each_state_kernel_data(model, q)]
        return np.array([h for h, _ in pairs]), np.array([A for _, A in pairs])
    return _centroidal_batch(*model.kernel_data[:2], q, v, model.nv)


def kinetic_energy(model, q, v):
    """Kinetic energy T = ½ vᵀ M(q) v (J), computed body by body in O(n): T = ½ Σ ν_iᵀ (I_rigid,i +
    I_added,i) ν_i, with the added inertias (body frame, (linear, angular) order, kg, kg m, kg m²;
    :meth:`~locodyn.Model.with_added_inertia`); (batch,) for a batch."""
    q = as_state(model, "q", q, model.nq)
    batch = batch_size(q)
    v = as_state(model, "v", v, model.nv, batch)
    if batch is None:
        return kinetic_energy_kernel(*_tables(model, "kinetic_energy", q)[:2], q, v, model.kernel_added)
    if model.kernel_segments is not None:
        return np.array([kinetic_energy_kernel(*tables[:2], q[k], v[k], model.kernel_added)
                         for k, tables in each_state_kernel_data(model, q)])
    return _kinetic_batch(*model.kernel_data[:2], q, v, model.kernel_added)


def potential_energy(model, q):
    """Gravitational potential energy U = −Σ m_i g · c_i (J) of the rigid masses (an added
    inertia has no weight), zero at the world origin; (batch,) for a batch."""
    q = as_state(model, "q", q, model.nq)
    if batch_size(q) is None:
        return potential_energy_kernel(*_tables(model, "potential_energy", q), q)
    if model.kernel_segments is not None:
        return np.array([potential_energy_kernel(*tables, q[k]) for k, tables in each_state_kernel_data(model, q)])
    return _potential_batch(*model.kernel_data, q)
