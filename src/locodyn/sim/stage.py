"""One evaluation of the hybrid dynamics at an integrator stage (Numba kernels).

At stage time t and flat state Y = (Θ (nv_base), r (nj), v (nv)) relative to the step's base
pose g_n (see :mod:`locodyn.sim.integrators`):

1. q = (g_n exp Θ, r), v = Y's velocity;
2. the imposed joints take r, ṙ, r̈ from the gait at t (exactly);
3. the passive joints get τ = τ₀ − k (r − r₀) − c ṙ (spring–damper plus a constant torque);
4. the external wrenches of the compiled force program, from the body poses and twists;
5. hybrid dynamics (:func:`locodyn.algorithms.locomotion.hybrid_kernel`): η̇, passive r̈,
   imposed τ and the joint wrenches; with no gait every joint is passive and this is the ABA;
6. dY = (dexp⁻¹_{−Θ} η, ṙ, v̇).

:func:`stage` runs all six in compiled code; the Python slow path calls the pieces one by one
and puts the user's callables (gait, τ, forces) in between.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from locodyn.algorithms.centroidal import kinetic_energy_kernel, potential_energy_kernel
from locodyn.algorithms.kinematics import body_twists, local_transforms, world_poses
from locodyn.algorithms.locomotion import hybrid_kernel
from locodyn.forces.evaluate import evaluate_forces
from locodyn.gaits.program import evaluate_program
from locodyn.sim.integrators import base_exp, dexp_inverse_apply


class System(NamedTuple):
    """Everything a stage reads, as flat arrays (a Numba named tuple).

    ints, reals, gravity: the packed model; added: its added inertias (nb, 36), or None for a
    model without (``Model.kernel_added``: the rollout then compiles without that code);
    base_type: its base joint code; nqb, nvb, nj: sizes of the base parts of q, v and the number
    of joints; imposed (nb,) bool per body;
    gait_ops, gait_params: the gait program ([0, 0] and () for none); gait_q, gait_v (n,): the q
    and v index of each gait output; force_ops, force_params: the force program ([0] for none);
    stiffness k, rest r₀, damping c, tau0 τ₀ (nj,) for the passive joints (zero on the imposed
    ones); integrated (nY,) bool: the components of Y that are integrated (not imposed).
    """

    ints: np.ndarray
    reals: np.ndarray
    gravity: np.ndarray
    added: np.ndarray | None
    base_type: int
    nqb: int
    nvb: int
    nj: int
    imposed: np.ndarray
    gait_ops: np.ndarray
    gait_params: np.ndarray
    gait_q: np.ndarray
    gait_v: np.ndarray
    force_ops: np.ndarray
    force_params: np.ndarray
    stiffness: np.ndarray
    rest: np.ndarray
    damping: np.ndarray
    tau0: np.ndarray
    integrated: np.ndarray


class Work(NamedTuple):
    """Scratch arrays of one stage: q (nq), v, qdd_in, tau_in, qdd, tau (nv), fext (nb, 6),
    wrenches (nb, 6), r, rd, rdd (n gait outputs)."""

    q: np.ndarray
    v: np.ndarray
    qdd_in: np.ndarray
    tau_in: np.ndarray
    qdd: np.ndarray
    tau: np.ndarray
    fext: np.ndarray
    wrenches: np.ndarray
    r: np.ndarray
    rd: np.ndarray
    rdd: np.ndarray


def make_work(nq, nv, nb, n_gait) -> Work:
    return Work(np.empty(nq), np.empty(nv), np.zeros(nv), np.zeros(nv), np.empty(nv), np.empty(nv),
                np.zeros((nb, 6)), np.zeros((nb, 6)), np.zeros(n_gait), np.zeros(n_gait), np.zeros(n_gait))


@njit(cache=True)
def assemble(sys, q_n, Y, q, v):
    """q = (g_n exp Θ, r), v = Y[nvb + nj:]."""
    base_exp(sys.base_type, q_n, Y[: sys.nvb], q)
    for j in range(sys.nj):
        q[sys.nqb + j] = Y[sys.nvb + j]
    off = sys.nvb + sys.nj
    for k in range(v.shape[0]):
        v[k] = Y[off + k]


@njit(cache=True)
def impose(sys, r, rd, rdd, q, v, qdd_in):
    """The imposed joints take r, ṙ, r̈ (one entry per gait output)."""
    for i in range(sys.gait_q.shape[0]):
        q[sys.gait_q[i]] = r[i]
        v[sys.gait_v[i]] = rd[i]
        qdd_in[sys.gait_v[i]] = rdd[i]


@njit(cache=True)
def passive_torques(sys, q, v, tau_in):
    """τ_j = τ₀_j − k_j (r_j − r₀_j) − c_j ṙ_j on every joint (zero parameters on imposed ones,
    whose entries the dynamics ignores)."""
    for j in range(sys.nj):
        iq = sys.nqb + j
        iv = sys.nvb + j
        tau_in[iv] = sys.tau0[j] - sys.stiffness[j] * (q[iq] - sys.rest[j]) - sys.damping[j] * v[iv]


@njit(cache=True)
def body_state(sys, q, v):
    """(W_R_B (nb, 3, 3), W_p_B (nb, 3), B_v_B (nb, 6)): body poses in the world, body twists in
    the body frames — the inputs of the force models."""
    P_R_B, P_p_B = local_transforms(sys.ints, sys.reals, q)
    W_R_B, W_p_B = world_poses(sys.ints, P_R_B, P_p_B)
    return W_R_B, W_p_B, body_twists(sys.ints, sys.reals, P_R_B, P_p_B, v)


@njit(cache=True)
def compiled_forces(sys, t, q, v, fext):
    """fext (nb, 6) = the compiled force program at (t, q, v)."""
    W_R_B, W_p_B, B_v_B = body_state(sys, q, v)
    evaluate_forces(sys.force_ops, sys.force_params, t, W_R_B, W_p_B, B_v_B, fext)


@njit(cache=True)
def dynamics(sys, Y, w, use_fext, dY):
    """Hybrid dynamics at (w.q, w.v) with w.qdd_in, w.tau_in (and w.fext when ``use_fext``), then
    dY = (dexp⁻¹_{−Θ} η, ṙ, v̇). Writes w.qdd, w.tau, w.wrenches."""
    fext = w.fext if use_fext else np.zeros((0, 6))
    hybrid_kernel(sys.ints, sys.reals, sys.gravity, w.q, w.v, w.qdd_in, w.tau_in, sys.imposed, fext,
                  w.qdd, w.tau, w.wrenches, sys.added)
    dexp_inverse_apply(sys.base_type, Y[: sys.nvb], w.v, dY)
    for j in range(sys.nj):
        dY[sys.nvb + j] = w.v[sys.nvb + j]
    off = sys.nvb + sys.nj
    for k in range(w.v.shape[0]):
        dY[off + k] = w.qdd[k]


@njit(cache=True)
def stage(sys, t, q_n, Y, w, dY):
    """dY at stage time t (s) and state Y relative to q_n, all in compiled code (steps 1–6)."""
    assemble(sys, q_n, Y, w.q, w.v)
    if sys.gait_q.shape[0] > 0:
        evaluate_program(sys.gait_ops, sys.gait_params, t, w.r, w.rd, w.rdd)
        impose(sys, w.r, w.rd, w.rdd, w.q, w.v, w.qdd_in)
    passive_torques(sys, w.q, w.v, w.tau_in)
    has_forces = sys.force_ops[0] > 0
    if has_forces:
        compiled_forces(sys, t, w.q, w.v, w.fext)
    dynamics(sys, Y, w, has_forces, dY)


@njit(cache=True)
def record(sys, k, w, Q, V, BASE_ACC, TAU, WRENCHES, KE, PE):
    """Row k of the outputs from the stage just evaluated at an output time."""
    nvb = sys.nvb
    Q[k] = w.q
    V[k] = w.v
    for r in range(nvb):
        BASE_ACC[k, r] = w.qdd[r]
    for j in range(sys.nj):
        TAU[k, j] = w.tau[nvb + j]
    WRENCHES[k] = w.wrenches
    KE[k] = kinetic_energy_kernel(sys.ints, sys.reals, w.q, w.v, sys.added)
    PE[k] = potential_energy_kernel(sys.ints, sys.reals, sys.gravity, w.q)


@njit(cache=True)
def restart(sys, w, Y):
    """Y = (0, r, v) from the assembled stage state w (imposed entries exact): the start of a
    step, whose base pose is w.q's."""
    for r in range(sys.nvb):
        Y[r] = 0.0
    for j in range(sys.nj):
        Y[sys.nvb + j] = w.q[sys.nqb + j]
    off = sys.nvb + sys.nj
    for k in range(w.v.shape[0]):
        Y[off + k] = w.v[k]
