"""One evaluation of the hybrid dynamics at an integrator stage (Numba kernels).

At stage time t and flat state Y = (Θ (nv_base), r (nj), v (nv), W (2), z (nz)) relative to the
step's base pose g_n (see :mod:`locodyn.sim.integrators`) — r's entries of a spherical joint
are its chart's Θ_j (3) relative to the step's q_j,n, at the joint's rate indices —, W = (work of the joint torques, work
of the external forces) (J) carried along for the energy balance, z the force models' own state
(LuGre's bristles; :mod:`locodyn.forces.base`):

1. q = (g_n exp Θ, r, q_j,n ⊗ exp Θ_j), v and z = Y's;
2. the imposed joints take r, ṙ, r̈ from the gait at t (exactly);
3. the passive joints get τ = τ₀ − k (r − r₀) − c ṙ (spring–damper plus a constant torque);
4. kinematics: the joints' local transforms, once (into the Work), read by the two stages below
   (for a model with Cosserat segments, the state table of (q, v) first: their g(q), S(q), Ṡ q̇);
5. forces: the body poses in the world and the body twists from them, then the compiled force
   program's wrenches, contact rows, potential energy and its state's rate ż;
6. hybrid dynamics (:func:`locodyn.algorithms.locomotion.hybrid_into`) from the same local
   transforms: η̇, passive r̈, imposed τ and the joint wrenches; with no gait every joint is
   passive and this is the ABA; with ideal constraints (wheels, anchors, loops, couplings), their
   multipliers on top of it (:mod:`locodyn.constraints.stage`), the constraint forces added to
   the external wrenches;
7. dY = (dexp⁻¹_{−Θ} η, ṙ (dexp⁻¹_{−Θ_j} ω_j for a spherical joint), v̇, P, ż), with the powers P = (Σ_j τ_j ṙ_j, Σ_i f_iᵀ ν_i): the joint
   torques' (imposed and applied) and the external wrenches' on the body twists.

With them, E(t) − E(0) = W_joints(t) + W_external(t) for the mechanical energy E = T + U of the
model's own gravity — to the integrator's accuracy, for any force model (a spring's or a
contact's elastic energy, a damper's or friction's dissipation all are external work).

:func:`stage` runs all six in compiled code; the slow path for the user's Python callables
(gait, τ, forces) runs the same function's code with its gait, torque and force sub-stages
rebound to Python functions that call them (:func:`rebind`).
"""

from __future__ import annotations

import types
from typing import NamedTuple

import numpy as np
from numba import njit

from locodyn.algorithms.centroidal import kinetic_energy_of_twists, potential_energy_of_poses
from locodyn.algorithms.kinematics import body_twists_into, compose_poses_into, local_transforms_into
from locodyn.algorithms.locomotion import hybrid_into, hybrid_scratch
from locodyn.constraints.program import C_RATIO, COUPLING, K_A, K_B, K_IVJ, K_IVM, K_KIND
from locodyn.constraints.stage import (
    add_row_force,
    bias_accelerations_into,
    residuals,
    row_biases,
    row_values,
    solve_multipliers,
)
from locodyn.forces.base import CONTACT_WIDTH
from locodyn.forces.evaluate import evaluate_forces
from locodyn.gaits.program import evaluate_program
from locodyn.model.state_table import STATE_SCRATCH, refresh_state_table
from locodyn.sim.integrators import base_dexp_inverse, base_exp, joint_dexp_inverse, joint_exp


class System(NamedTuple):
    """Everything a stage reads, as flat arrays (a Numba named tuple).

    ints, reals, gravity: the packed model; for a model with Cosserat segment joints, ``reals``
    is its state table (:mod:`locodyn.model.state_table`) at the stage being evaluated, rewritten
    by :func:`kinematics_stage` from ``segments``; added: its added inertias (nb, 36), or None for
    a model without (``Model.kernel_added``: the rollout then compiles without that code);
    base_type: its base joint code; nqb, nvb, nj: sizes of the base parts of q, v and the number
    of joints; imposed (nb,) bool per body;
    gait_ops, gait_params: the gait program ([0, 0] and () for none); gait_q, gait_v (n,): the q
    and v index of each gait output; force_ops, force_params: the force program ([0] for none);
    stiffness k, rest r₀, damping c, tau0 τ₀ (nj,) for the passive joints (zero on the imposed
    ones); integrated (nY,) bool: the components of Y that are integrated (not imposed);
    con_ints, con_reals: the constraint rows (:mod:`locodyn.constraints.program`, (0, …) for
    none); stabilization: Baumgarte's rate α (1/s) for their drift (0: none); projection:
    whether the rollout projects each step's end onto the constraints
    (:mod:`locodyn.sim.projection`); r_q (nj,) int64: the q index of the coordinate whose rate is
    joint rate j (Y[nvb + j] carries it), −1 for the rates of a joint stepped in a chart;
    charts (n, 4) int64: (kind code, q index, v index, nv) of each such joint (a spherical
    joint: Θ ∈ R³ at Y[iv:iv+3], :func:`locodyn.model.joints.chart_joints`; (0, 4) for none);
    segments: None for a model without Cosserat segments (the stages then compile without the
    state table's code), else (the model's own real table, ``Model.kernel_segments``' bodies and
    parameter rows).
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
    con_ints: np.ndarray
    con_reals: np.ndarray
    stabilization: float
    projection: bool
    r_q: np.ndarray
    charts: np.ndarray
    segments: tuple | None


#: entries of Y after (Θ, r, v): the works (J) of the joint torques and of the external forces
NZ = 2
Z_JOINTS, Z_EXTERNAL = 0, 1


class Work(NamedTuple):
    """Scratch arrays of one stage — the simulator's data workspace, preallocated once per run:
    q (nq), v, qdd_in, tau_in, qdd, tau (nv), fext (nb, 6), wrenches (nb, 6), r, rd, rdd (n gait
    outputs); the body kinematics P_R_B, W_R_B (nb, 3, 3), P_p_B, W_p_B (nb, 3), B_v_B (nb, 6)
    (local and world poses, body twists); the force program's contact rows contacts
    (ncontacts, CONTACT_WIDTH) and potential energy (1,) (J); power (NZ,) (W); and scratch: the
    articulated solve's arrays (:func:`~locodyn.algorithms.locomotion.hybrid_scratch`), an empty
    no_fext (0, 6), h (6,), q_old (nq); the force models' state z and its rate dz (nz,); the
    constraint stage's scratch (m constraint rows): responses c_G, c_T (m, nv) (v̇ and τ),
    c_W (m, nb, 6) (joint wrenches), c_A, c_L (m, m), c_rhs,
    c_val, c_lam (the multipliers), c_phi (m,), c_order (m,) int64, twists and bias accelerations
    c_nu, c_acc (nb, 6), a unit wrench c_fext (nb, 6), c_tau (nv), zeros c_zero_v (nv) and
    c_zero_g (3); the state table's scratch s_scratch (STATE_SCRATCH,). With them a step
    allocates nothing."""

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
    P_R_B: np.ndarray
    P_p_B: np.ndarray
    W_R_B: np.ndarray
    W_p_B: np.ndarray
    B_v_B: np.ndarray
    contacts: np.ndarray
    energy: np.ndarray
    power: np.ndarray
    scratch: tuple
    no_fext: np.ndarray
    h: np.ndarray
    q_old: np.ndarray
    z: np.ndarray
    dz: np.ndarray
    c_G: np.ndarray
    c_T: np.ndarray
    c_W: np.ndarray
    c_A: np.ndarray
    c_L: np.ndarray
    c_rhs: np.ndarray
    c_val: np.ndarray
    c_lam: np.ndarray
    c_phi: np.ndarray
    c_order: np.ndarray
    c_nu: np.ndarray
    c_acc: np.ndarray
    c_fext: np.ndarray
    c_tau: np.ndarray
    c_zero_v: np.ndarray
    c_zero_g: np.ndarray
    s_scratch: np.ndarray


def make_work(nq, nv, nb, n_gait, ncontacts=0, added=False, nstate=0, nrows=0) -> Work:
    """The Work of a model with nq, nv, nb bodies, n_gait imposed joints, ncontacts contact rows,
    nstate entries of force-model state, nrows constraint rows; ``added``: whether it has added
    inertias (the articulated scratch is larger)."""
    m = nrows
    return Work(np.empty(nq), np.empty(nv), np.zeros(nv), np.zeros(nv), np.empty(nv), np.empty(nv),
                np.zeros((nb, 6)), np.zeros((nb, 6)), np.zeros(n_gait), np.zeros(n_gait), np.zeros(n_gait),
                np.zeros((nb, 3, 3)), np.zeros((nb, 3)), np.zeros((nb, 3, 3)), np.zeros((nb, 3)), np.zeros((nb, 6)),
                np.zeros((ncontacts, CONTACT_WIDTH)), np.zeros(1), np.zeros(NZ), hybrid_scratch(nb, nv, added),
                np.zeros((0, 6)), np.zeros(6), np.zeros(nq), np.zeros(nstate), np.zeros(nstate),
                np.zeros((m, nv)), np.zeros((m, nv)), np.zeros((m, nb, 6)), np.zeros((m, m)), np.zeros((m, m)),
                np.zeros(m), np.zeros(m), np.zeros(m),
                np.zeros(m), np.zeros(m, dtype=np.int64), np.zeros((nb, 6)), np.zeros((nb, 6)), np.zeros((nb, 6)),
                np.zeros(nv), np.zeros(nv), np.zeros(3), np.zeros(STATE_SCRATCH))


@njit(cache=True, inline="always")
def assemble(sys, q_n, Y, q, v, charts):
    """q = (g_n exp Θ, r, q_j,n ⊗ exp Θ_j per chart joint j), v = Y[nvb + nj:]. ``charts``: None
    for a model without chart joints (the test is decided at compile time), else sys.charts."""
    base_exp(sys.base_type, q_n, Y[: sys.nvb], q)
    if charts is None:
        for j in range(sys.nj):
            q[sys.nqb + j] = Y[sys.nvb + j]
    else:
        for j in range(sys.nj):
            iq = sys.r_q[j]
            if iq >= 0:
                q[iq] = Y[sys.nvb + j]
        # the joints stepped in a chart: q_j = q_j,n ⊕ Θ_j (Θ_j at the joint's rate indices)
        for c in range(charts.shape[0]):
            joint_exp(charts[c, 0], q_n, charts[c, 1], Y, charts[c, 2], q)
    off = sys.nvb + sys.nj
    for k in range(v.shape[0]):
        v[k] = Y[off + k]


@njit(cache=True, inline="always")
def impose(sys, r, rd, rdd, q, v, qdd_in):
    """The imposed joints take r, ṙ, r̈ (one entry per gait output)."""
    for i in range(sys.gait_q.shape[0]):
        q[sys.gait_q[i]] = r[i]
        v[sys.gait_v[i]] = rd[i]
        qdd_in[sys.gait_v[i]] = rdd[i]


@njit(cache=True, inline="always")
def passive_torques(sys, q, v, tau_in):
    """τ_j = τ₀_j − k_j (r_j − r₀_j) − c_j ṙ_j on every joint rate (zero parameters on imposed
    ones, whose entries the dynamics ignores); τ = τ₀ − c ω on a chart joint's rates (no spring:
    simulate refuses k ≠ 0 there)."""
    for j in range(sys.nj):
        iq = sys.r_q[j]
        iv = sys.nvb + j
        if iq >= 0:
            tau_in[iv] = sys.tau0[j] - sys.stiffness[j] * (q[iq] - sys.rest[j]) - sys.damping[j] * v[iv]
        else:
            tau_in[iv] = sys.tau0[j] - sys.damping[j] * v[iv]


@njit(cache=True, inline="always")
def kinematics_stage(sys, w):
    """Step 4: w.P_R_B (nb, 3, 3), w.P_p_B (nb, 3), the joints' local transforms at w.q (body i
    in its parent's frame, the base in the world), computed once per stage and read by the force
    models' body state and by the articulated solve; for a model with Cosserat segments, first
    the state table sys.reals of (w.q, w.v) (their g_joint(q), S(q), Ṡ q̇)."""
    refresh_state_table(sys.ints, sys.segments, w.q, w.v, sys.reals, w.s_scratch)
    local_transforms_into(sys.ints, sys.reals, w.q, w.P_R_B, w.P_p_B)


@njit(cache=True, inline="always")
def body_state(sys, w):
    """w.W_R_B (nb, 3, 3), w.W_p_B (nb, 3), w.B_v_B (nb, 6) at (w.q, w.v), from the local
    transforms of :func:`kinematics_stage`: body poses in the world, body twists in the body
    frames — what every force model reads."""
    compose_poses_into(sys.ints, w.P_R_B, w.P_p_B, False, w.W_R_B, w.W_p_B)
    body_twists_into(sys.ints, sys.reals, w.P_R_B, w.P_p_B, w.v, w.B_v_B)


@njit(cache=True, inline="always")
def compiled_forces(sys, t, w):
    """w.fext (nb, 6), w.contacts, w.energy = the compiled force program at (t, w.q, w.v) (the
    local transforms of :func:`kinematics_stage` already computed)."""
    body_state(sys, w)
    evaluate_forces(sys.force_ops, sys.force_params, t, w.W_R_B, w.W_p_B, w.B_v_B, w.fext, w.contacts, w.energy,
                    w.z, w.dz)


@njit(cache=True, inline="always")
def articulated_stage(sys, w, use_fext):
    """Step 6: hybrid dynamics at (w.q, w.v) from the local transforms w.P_R_B, w.P_p_B, with
    w.qdd_in on the imposed joints (``sys.imposed``), w.tau_in on the passive ones and w.fext
    when ``use_fext``: writes w.qdd, w.tau, w.wrenches."""
    fext = w.fext if use_fext else w.no_fext
    hybrid_into(sys.ints, sys.reals, sys.gravity, w.P_R_B, w.P_p_B, w.v, w.qdd_in, w.tau_in, sys.imposed, fext, w.qdd,
                w.tau, w.wrenches, w.scratch, sys.added)


@njit(cache=True, inline="always")
def constraint_stage(sys, w, use_fext):
    """Step 6 with m > 0 constraint rows (:mod:`locodyn.constraints.stage`, steps 1–4 there):
    the hybrid solve with the multipliers λ (w.c_lam) of J_c v̇ + J̇_c v = −2α J_c v − α² φ; the
    constraint forces are added to w.fext (with the force models' wrenches when ``use_fext``,
    else alone: the world poses and twists are then computed here). Writes w.qdd, w.tau,
    w.wrenches."""
    ci, cr = sys.con_ints, sys.con_reals
    m = ci.shape[0]
    if not use_fext:
        body_state(sys, w)
        for i in range(w.fext.shape[0]):
            for r in range(6):
                w.fext[i, r] = 0.0
    # 1. v̇₀: the hybrid solve without the constraint forces
    hybrid_into(sys.ints, sys.reals, sys.gravity, w.P_R_B, w.P_p_B, w.v, w.qdd_in, w.tau_in, sys.imposed, w.fext,
                w.qdd, w.tau, w.wrenches, w.scratch, sys.added)
    # rhs = −J̇_c v − J_c v̇₀ (− 2α J_c v − α² φ)
    bias_accelerations_into(sys.ints, sys.reals, w.P_R_B, w.P_p_B, w.B_v_B, w.v, w.c_acc)
    row_biases(ci, cr, w.W_R_B, w.B_v_B, w.c_acc, w.c_rhs)
    body_twists_into(sys.ints, sys.reals, w.P_R_B, w.P_p_B, w.qdd, w.c_nu)
    row_values(ci, cr, w.W_R_B, w.c_nu, w.qdd, w.c_val)
    for k in range(m):
        w.c_rhs[k] = -w.c_rhs[k] - w.c_val[k]
    alpha = sys.stabilization
    if alpha > 0.0:
        row_values(ci, cr, w.W_R_B, w.B_v_B, w.v, w.c_val)
        residuals(ci, cr, w.W_R_B, w.W_p_B, w.q, w.c_phi)
        for k in range(m):
            w.c_rhs[k] -= 2.0 * alpha * w.c_val[k] + alpha * alpha * w.c_phi[k]
    # 2. G_k = H J_kᵀ: the response to row k's unit dual force alone (v = 0, no gravity, q̈ = 0 on
    #    the imposed joints), with its τ and joint wrenches (T_k, W_k), and A = J_c G (column k = J_c G_k);
    #    Cosserat segments: on the state table at (q, 0) (the same S(q), no bias Ṡ q̇), restored after
    refresh_state_table(sys.ints, sys.segments, w.q, w.c_zero_v, sys.reals, w.s_scratch)
    for k in range(m):
        for i in range(w.c_fext.shape[0]):
            for r in range(6):
                w.c_fext[i, r] = 0.0
        for r in range(w.c_tau.shape[0]):
            w.c_tau[r] = 0.0
        add_row_force(ci, cr, k, 1.0, w.W_R_B, w.c_fext, w.c_tau)
        hybrid_into(sys.ints, sys.reals, w.c_zero_g, w.P_R_B, w.P_p_B, w.c_zero_v, w.c_zero_v, w.c_tau, sys.imposed,
                    w.c_fext, w.c_G[k], w.c_T[k], w.c_W[k], w.scratch, sys.added)
        body_twists_into(sys.ints, sys.reals, w.P_R_B, w.P_p_B, w.c_G[k], w.c_nu)
        row_values(ci, cr, w.W_R_B, w.c_nu, w.c_G[k], w.c_val)
        for r in range(m):
            w.c_A[r, k] = w.c_val[r]
    refresh_state_table(sys.ints, sys.segments, w.q, w.v, sys.reals, w.s_scratch)
    # 3. (J_c H J_cᵀ) λ = rhs, symmetrised against rounding; dependent rows get λ = 0
    for r in range(m):
        for c in range(r):
            a = 0.5 * (w.c_A[r, c] + w.c_A[c, r])
            w.c_A[r, c] = a
            w.c_A[c, r] = a
    solve_multipliers(w.c_A, w.c_rhs, w.c_lam, w.c_L, w.c_order)
    # 4. the solution with the constraint forces, by linearity in them: v̇ = v̇₀ + Σ λ_k G_k,
    #    τ = τ₀ + Σ λ_k T_k, wrenches W₀ + Σ λ_k W_k; the forces join the external wrenches
    for k in range(m):
        lam = w.c_lam[k]
        add_row_force(ci, cr, k, lam, w.W_R_B, w.fext, w.tau_in)
        for r in range(w.qdd.shape[0]):
            w.qdd[r] += lam * w.c_G[k, r]
            w.tau[r] += lam * w.c_T[k, r]
        for i in range(w.wrenches.shape[0]):
            for r in range(6):
                w.wrenches[i, r] += lam * w.c_W[k, i, r]
    # an imposed joint's actuator gives its τ less the coupling's generalized force on it
    for k in range(m):
        if ci[k, K_KIND] == COUPLING:
            if sys.imposed[ci[k, K_A]]:
                w.tau[ci[k, K_IVJ]] -= w.c_lam[k]
            if sys.imposed[ci[k, K_B]]:
                w.tau[ci[k, K_IVM]] += w.c_lam[k] * cr[k, C_RATIO]


@njit(cache=True, inline="always")
def dynamics(sys, Y, w, use_fext, dY, charts):
    """Steps 6–7 without constraints: :func:`articulated_stage`, then :func:`derivatives`."""
    articulated_stage(sys, w, use_fext)
    derivatives(sys, Y, w, use_fext, dY, charts)


@njit(cache=True, inline="always")
def derivatives(sys, Y, w, use_fext, dY, charts):
    """Step 7: dY = (dexp⁻¹_{−Θ} η, ṙ, v̇, P, ż) from the solve's w.qdd, w.tau (the body twists
    in w.B_v_B and the force models' ż in w.dz when ``use_fext``). Writes w.power."""
    base_dexp_inverse(sys.base_type, Y[: sys.nvb], w.v, dY)
    for j in range(sys.nj):
        dY[sys.nvb + j] = w.v[sys.nvb + j]
    if charts is not None:
        # a chart joint's Θ̇_j = dexp⁻¹_{−Θ_j} ω_j
        for c in range(charts.shape[0]):
            joint_dexp_inverse(charts[c, 0], Y, w.v, charts[c, 2], dY)
    off = sys.nvb + sys.nj
    for k in range(w.v.shape[0]):
        dY[off + k] = w.qdd[k]
    # P_joints = Σ_j τ_j ṙ_j,  P_external = Σ_i f_iᵀ ν_i
    p_joints = 0.0
    for j in range(sys.nvb, w.v.shape[0]):
        p_joints += w.tau[j] * w.v[j]
    p_external = 0.0
    if use_fext:
        for i in range(w.fext.shape[0]):
            for r in range(6):
                p_external += w.fext[i, r] * w.B_v_B[i, r]
    w.power[Z_JOINTS] = p_joints
    w.power[Z_EXTERNAL] = p_external
    off += w.v.shape[0]
    dY[off + Z_JOINTS] = p_joints
    dY[off + Z_EXTERNAL] = p_external
    # ż of the force models' own state
    for k in range(w.dz.shape[0]):
        dY[off + NZ + k] = w.dz[k]


@njit(cache=True, inline="always")
def gait_stage(sys, t, w):
    """Step 2: the gait program's r, ṙ, r̈ at t imposed on w.q, w.v, w.qdd_in."""
    if sys.gait_q.shape[0] > 0:
        evaluate_program(sys.gait_ops, sys.gait_params, t, w.r, w.rd, w.rdd)
        impose(sys, w.r, w.rd, w.rdd, w.q, w.v, w.qdd_in)


@njit(cache=True, inline="always")
def torque_stage(sys, t, w):
    """Step 3: the passive joints' torques w.tau_in."""
    passive_torques(sys, w.q, w.v, w.tau_in)


@njit(cache=True, inline="always")
def force_stage(sys, t, w):
    """Step 5: the compiled force program into w.fext (and its contacts, potential); returns
    whether there are external wrenches."""
    if sys.force_ops[0] > 0:
        compiled_forces(sys, t, w)
        return True
    return False


@njit(cache=True, inline="always")
def inputs_stage(sys, t, q_n, Y, w, forces, charts):
    """Steps 1–5 at stage time t (s) and state Y relative to q_n: the state assembled, the gait
    imposed, the passive torques, the kinematics and the force models (``forces`` None: compiled
    without the force program's code, the test decided at compile time). Returns whether there
    are external wrenches."""
    assemble(sys, q_n, Y, w.q, w.v, charts)
    off = Y.shape[0] - w.z.shape[0]
    for k in range(w.z.shape[0]):
        w.z[k] = Y[off + k]
    gait_stage(sys, t, w)
    torque_stage(sys, t, w)
    kinematics_stage(sys, w)
    return False if forces is None else force_stage(sys, t, w)


@njit(cache=True, inline="always")
def stage(sys, t, q_n, Y, w, dY, forces, charts):
    """dY at stage time t (s) and state Y relative to q_n (steps 1–7) of a system without
    constraints. ``forces``: None for a system without force models — Numba then compiles the
    stage without the force program's code (the test is decided at compile time) — else
    ``sys.force_ops``; ``charts`` None for a model without joints stepped in a chart
    (spherical), else ``sys.charts``. The slow path runs this same code with its sub-stages
    rebound to Python functions (:func:`rebind`)."""
    use_fext = inputs_stage(sys, t, q_n, Y, w, forces, charts)
    dynamics(sys, Y, w, use_fext, dY, charts)


@njit(cache=True, inline="always")
def constrained_stage(sys, t, q_n, Y, w, dY, forces, charts):
    """:func:`stage` of a system with constraint rows: steps 1–5, then the constraint stage,
    whose constraint forces count as external wrenches. A function of its own, so that a
    rollout without constraints does not inline its code at all (the rollout chooses between
    the two at compile time, before Numba inlines either)."""
    use_fext = inputs_stage(sys, t, q_n, Y, w, forces, charts)
    constraint_stage(sys, w, use_fext)
    derivatives(sys, Y, w, True, dY, charts)


def rebind(kernel, name, **functions):
    """The Python code of the Numba kernel ``kernel`` as a plain function called ``name``, whose
    global names in ``functions`` call the given functions instead: one source for the compiled
    rollout and for the slow path that calls the user's Python callables."""
    py = kernel.py_func
    scope = dict(py.__globals__)
    scope.update(functions)
    return types.FunctionType(py.__code__, scope, name, py.__defaults__, py.__closure__)


@njit(cache=True, inline="always")
def _copy_row_2d(src, dst):
    """dst (n, m) ← src (n, m)."""
    for i in range(src.shape[0]):
        for r in range(src.shape[1]):
            dst[i, r] = src[i, r]


@njit(cache=True, no_cfunc_wrapper=True)  # called from Python and the rollout only
def record(sys, k, w, Y, Q, V, BASE_ACC, TAU, WRENCHES, KE, PE, WORK, POWER, EXT_PE, CONTACTS, FSTATE, MULT):
    """Row k of the outputs from the stage just evaluated at an output time, at the state Y."""
    nvb = sys.nvb
    off = nvb + sys.nj + w.v.shape[0]
    for r in range(NZ):
        WORK[k, r] = Y[off + r]
        POWER[k, r] = w.power[r]
    EXT_PE[k] = w.energy[0]
    # row copies element by element (an array assignment would compile Numba's shape-mismatch
    # error message: about 4 s of first-run compile time)
    _copy_row_2d(w.contacts, CONTACTS[k])
    _copy_row_2d(w.wrenches, WRENCHES[k])
    for r in range(w.z.shape[0]):
        FSTATE[k, r] = w.z[r]
    for r in range(w.c_lam.shape[0]):
        MULT[k, r] = w.c_lam[r]
    for r in range(w.q.shape[0]):
        Q[k, r] = w.q[r]
    for r in range(w.v.shape[0]):
        V[k, r] = w.v[r]
    for r in range(nvb):
        BASE_ACC[k, r] = w.qdd[r]
    for j in range(sys.nj):
        TAU[k, j] = w.tau[nvb + j]
    # T = ½ Σ νᵀ I ν and U = −Σ m g · c from the stage's kinematics of (w.q, w.v) (the world
    # poses and twists too when no force model asked for them)
    if sys.force_ops[0] == 0:
        body_state(sys, w)
    KE[k] = kinetic_energy_of_twists(sys.ints, sys.reals, w.B_v_B, sys.added, w.h)
    PE[k] = potential_energy_of_poses(sys.ints, sys.reals, sys.gravity, w.W_R_B, w.W_p_B)


@njit(cache=True, inline="always")
def restart(sys, w, Y, charts):
    """Y = (0, r, v) from the assembled stage state w (imposed entries exact): the start of a
    step, whose base pose (and chart joints' q_j,n: their Θ_j = 0) is w.q's."""
    for r in range(sys.nvb):
        Y[r] = 0.0
    if charts is None:
        for j in range(sys.nj):
            Y[sys.nvb + j] = w.q[sys.nqb + j]
    else:
        for j in range(sys.nj):
            iq = sys.r_q[j]
            Y[sys.nvb + j] = w.q[iq] if iq >= 0 else 0.0
    off = sys.nvb + sys.nj
    for k in range(w.v.shape[0]):
        Y[off + k] = w.v[k]
