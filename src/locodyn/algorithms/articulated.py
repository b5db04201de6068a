"""Articulated-body recursions in the base frame: ABA and hybrid (locomotion) dynamics.

One kernel serves both. Every joint is either *imposed* (q̈ known: the subtree it carries is
locked onto its parent) or *passive* (τ known: the subtree is articulated, Featherstone's ABA
projection); ABA is the case with no imposed joint, and the locomotion algorithm of Boyer & Khalil
(IEEE TRA 1998) the case of a passive base (τ = 0) under imposed joints (Featherstone §9.2).

Every spatial quantity is expressed in one frame, the base frame, as Pinocchio does in the world
frame: the (articulated) inertias of a subtree then add up with no change of frame, the joint
columns are S_b = Ad_{g_0,i} S_i with Ṡ_b = ν_i × S_b, and the rounding does not depend on where
the robot is in the world (the base's own inertia and subspace stay exact).

Each body's inertia is I_rigid + I_added (:meth:`locodyn.Model.with_added_inertia`, a symmetric
6×6 in the body frame, (linear, angular) order): the body's Newton–Euler (Kirchhoff) equations
f = I a + ν ×* (I ν) hold for any constant body-frame inertia, so the added one enters I^A and
p^A like the rigid one, as a plain 6×6 (A_0 = Ad⁻ᵀ A Ad⁻¹ in the base frame), for the bodies
flagged ADDED_INERTIA only. Gravity enters as the fictitious acceleration (−g_0, 0) of the root;
the added mass has no weight, so its bias p^A gets A_0 (g_0, 0) back.
"""

import numpy as np
from numba import njit

from locodyn.algorithms._spatial import (
    add_force_to_parent,
    cholesky_into,
    cholesky_solve_in_place,
    cross_force,
    inertia36_times,
    motion_to_parent_in_place,
    set_inertia36_in_parent,
    set_rigid_inertia_in_parent,
    spd_inverse_into,
)
from locodyn.algorithms._inputs import sizes_match
from locodyn.algorithms.kinematics import compose_poses_into, local_transforms_into
from locodyn.model.joints import FREE, REVOLUTE
from locodyn.model.layout import (
    ADDED_INERTIA,
    N_RIGID,
    VARIABLE_SUBSPACE,
    body_flags,
    body_parent,
    has_added_inertia,
    has_variable_subspace,
    joint_axis,
    joint_bias,
    joint_kind,
    joint_nv,
    joint_v_start,
    motion_subspace,
    nbodies,
)
from locodyn.model.model import N_ADDED


@njit(cache=True)
def articulated_workspace(nb, nv, added):
    """The scratch arrays of :func:`articulated_into` for nb bodies and nv dofs: rotations
    (2 nb, 3, 3), rows (6 nb + 4 nv + 27, 6), articulated inertias (nb, 6, 6), one rigid-inertia
    row (1, 13) — with ``added`` True (the model has added inertias), rows (6 nb + 4 nv + 33, 6)
    and two inertia rows (2, 36): a rigid inertia (the first 13 entries of row 0) and an added
    one in the base frame (row 1, 6×6 row-major). About 40 ns each to allocate here: a batch
    allocates them once per chunk."""
    if added:
        return (np.empty((2 * nb, 3, 3)), np.empty((6 * nb + 4 * nv + 33, 6)), np.empty((nb, 6, 6)),
                np.empty((2, N_ADDED)))
    return np.empty((2 * nb, 3, 3)), np.empty((6 * nb + 4 * nv + 27, 6)), np.empty((nb, 6, 6)), np.empty((1, N_RIGID))


@njit(cache=True)
def add_added_inertias(ints, added, B0_R_B, B0_p_B, nu, g00, g01, g02, IA, pA, A0, T):
    """I^A_i += A_0,i and p^A_i += ν_i ×* (A_0,i ν_i) + A_0,i (g_0, 0) for each body i with an
    added inertia A_i (added[i] (36,), 6×6 row-major, body frame), A_0,i = Ad⁻ᵀ A_i Ad⁻¹ its expression in
    the base frame B0 (the body at (B0_R_B[i], B0_p_B[i])), ν_i the body's twist in B0 and g_0 =
    (g00, g01, g02) the gravity in B0.

    Pass 1 of :func:`articulated_into` with I = I_rigid + A, by linearity in I: I^A_i = I_i and
    p^A_i = ν_i ×* (I_i ν_i) − f_ext,i take the added inertia's part. The accelerations of the
    kernel hold the fictitious root acceleration (−g_0, 0); the added mass has no weight, so its
    bias gets A_0,i (g_0, 0) back. Scratch: ``A0`` (≥ 2, 36), whose row 1 receives A_0,i (6×6
    row-major), and ``T`` (≥ 6, 6). A pass of its own, after the rigid pass 1, which it leaves as
    it was; a rigid-only model (``added`` None) compiles without it.
    """
    for i in range(nbodies(ints)):
        if not body_flags(ints, i) & ADDED_INERTIA:
            continue
        set_inertia36_in_parent(B0_R_B, B0_p_B, i, added, i, 0, A0, 1, T)
        for r in range(6):
            for c in range(6):
                IA[i, r, c] += A0[1, 6 * r + c]
        n0, n1, n2, n3, n4, n5 = nu[i, 0], nu[i, 1], nu[i, 2], nu[i, 3], nu[i, 4], nu[i, 5]
        # y = A_0 ν,  z = A_0 (g_0, 0),  p^A += ν ×* y + z
        y0, y1, y2, y3, y4, y5 = inertia36_times(A0, 1, 0, n0, n1, n2, n3, n4, n5)
        z0, z1, z2, z3, z4, z5 = inertia36_times(A0, 1, 0, g00, g01, g02, 0.0, 0.0, 0.0)
        x0, x1, x2, x3, x4, x5 = cross_force(n0, n1, n2, n3, n4, n5, y0, y1, y2, y3, y4, y5)
        pA[i, 0] += x0 + z0
        pA[i, 1] += x1 + z1
        pA[i, 2] += x2 + z2
        pA[i, 3] += x3 + z3
        pA[i, 4] += x4 + z4
        pA[i, 5] += x5 + z5


@njit(cache=True)
def add_joint_biases(ints, reals, B0_R_B, B0_p_B, c, scratch):
    """c_i += Ad_{g_0,i} (Ṡ_i q̇_i) for each body i flagged VARIABLE_SUBSPACE (a joint whose S
    depends on q): its bias from the state table (``joint_bias``, body frame), in the base frame B0
    (the body at (B0_R_B[i], B0_p_B[i])); ``scratch`` (6,). Called, not inlined, by
    :func:`articulated_solve`, for the models that have such joints only (one root-flag test per
    call for the others; their aba times measured unchanged, docs/architecture.md)."""
    for i in range(nbodies(ints)):
        if body_flags(ints, i) & VARIABLE_SUBSPACE:
            for r in range(6):
                scratch[r] = joint_bias(reals, i, r)
            motion_to_parent_in_place(B0_R_B[i], B0_p_B[i], scratch)
            for r in range(6):
                c[i, r] += scratch[r]


@njit(cache=True)
def articulated_kernel(ints, reals, gravity, q, v, qdd_in, tau_in, imposed, fext, qdd, tau, wrenches, outputs, added):
    """Hybrid dynamics of one state, in the base frame.

    Args:
        imposed: (nb,) bool — body i's joint has the known acceleration qdd_in[iv:iv+nv_i]; else
            its generalized force tau_in[iv:iv+nv_i] is known.
        fext: (nb, 6) body-frame wrenches (force, torque) at the body origins, or empty (0, 6).
        qdd: (nv,) out — v̇ (imposed entries copied).
        outputs: when True, also write τ (nv,) into ``tau`` (passive entries copied) and the joint
            wrenches (nb, 6) — what the parent exerts on body i, in body i's frame — into ``wrenches``.
        added: the added inertias (nb, 36) (``Model.kernel_added``), or None for a model without
            added inertia (compiled without that code); the caller passes the model's.
    """
    R_all, rows, IA, rigid = articulated_workspace(nbodies(ints), v.shape[0], added is not None)
    articulated_into(ints, reals, gravity, q, v, qdd_in, tau_in, imposed, fext, qdd, tau, wrenches, outputs,
                     R_all, rows, IA, rigid, added)


@njit(cache=True)
def articulated_data_kernel(ints, reals, gravity, q, v, qdd_in, tau_in, imposed, fext, qdd, tau, wrenches, outputs,
                            R_all, rows, IA, rigid, added):
    """:func:`articulated_kernel` on the scratch of a :class:`locodyn.Data`
    (:func:`articulated_workspace`'s arrays, sized for ``added``): no allocation. One kernel for
    aba (no joint imposed, ``outputs`` False) and locomotion_dynamics on a Data, called through
    one signature (``_inputs.ARTICULATED_DATA_SIGNATURE``) so that it compiles once. Returns
    False (computing nothing) when the sizes do not fit the model."""
    if not (sizes_match(ints, q, v) and qdd_in.shape[0] == v.shape[0] and tau_in.shape[0] == v.shape[0]
            and qdd.shape[0] == v.shape[0] and tau.shape[0] == v.shape[0]):
        return False
    if added is None and has_added_inertia(ints):
        return False
    articulated_into(ints, reals, gravity, q, v, qdd_in, tau_in, imposed, fext, qdd, tau, wrenches, outputs, R_all,
                     rows, IA, rigid, added)
    return True


@njit(cache=True, inline="always")
def articulated_into(ints, reals, gravity, q, v, qdd_in, tau_in, imposed, fext, qdd, tau, wrenches, outputs,
                     R_all, rows, IA, rigid, added):
    """:func:`articulated_kernel` on the scratch arrays of :func:`articulated_workspace`: the
    joints' local transforms of q into the scratch, then :func:`articulated_solve`."""
    nb = nbodies(ints)
    P_R_B, P_p_B = R_all[:nb], rows[4 * nb : 5 * nb]
    local_transforms_into(ints, reals, q, P_R_B, P_p_B)
    articulated_solve(ints, reals, gravity, P_R_B, P_p_B, v, qdd_in, tau_in, imposed, fext, qdd, tau, wrenches,
                      outputs, R_all, rows, IA, rigid, added)


@njit(cache=True, inline="always")
def articulated_solve(ints, reals, gravity, P_R_B, P_p_B, v, qdd_in, tau_in, imposed, fext, qdd, tau, wrenches,
                      outputs, R_all, rows, IA, rigid, added):
    """The hybrid dynamics of :func:`articulated_kernel` from the joints' local transforms
    P_R_B (nb, 3, 3), P_p_B (nb, 3) of the state (the pose of body i in its parent's frame, the
    base's in the world: :func:`locodyn.algorithms.kinematics.local_transforms_into`), computed
    once by the caller and shared — the simulator's stage hands it those of its Data. Scratch:
    :func:`articulated_workspace` (its local-transform slots unused here). With ``added`` None,
    Numba compiles it without the added-inertia pass (decided at compile time)."""
    nb = nbodies(ints)
    nv = v.shape[0]
    # the scratch carved by leading-axis slices (free views that stay C-contiguous): base-frame
    # rotations; rows of twists, bias accelerations, bias forces, accelerations, base-frame
    # positions (the first 3 entries); rows 4 nb … 5 nb hold the local positions of
    # :func:`articulated_into`
    B0_R_B = R_all[nb:]
    nu, c, pA, acc = rows[:nb], rows[nb : 2 * nb], rows[2 * nb : 3 * nb], rows[3 * nb : 4 * nb]
    B0_p_B = rows[5 * nb : 6 * nb]
    o = 6 * nb
    # one row per dof: S_b, U = I^A S_b, the rows of D⁻¹; u (nv,) in the first column of the last block
    Sb, U, Dinv = rows[o : o + nv], rows[o + nv : o + 2 * nv], rows[o + 2 * nv : o + 3 * nv]
    u = rows[o + 3 * nv : o + 4 * nv, 0]
    o += 4 * nv
    D, UDinv = rows[o : o + 6], rows[o + 6 : o + 12]
    vJ, h, fb = rows[o + 12], rows[o + 13], rows[o + 14]  # rows o + 15 … o + 26: Cholesky scratch
    # with added inertias, rows o + 27 … o + 32: the 6×6 scratch of their change of frame
    # poses in the base frame (the base at the identity), gravity g_0 = R_0ᵀ g in it
    R0 = P_R_B[0]
    g00 = R0[0, 0] * gravity[0] + R0[1, 0] * gravity[1] + R0[2, 0] * gravity[2]
    g01 = R0[0, 1] * gravity[0] + R0[1, 1] * gravity[1] + R0[2, 1] * gravity[2]
    g02 = R0[0, 2] * gravity[0] + R0[1, 2] * gravity[1] + R0[2, 2] * gravity[2]
    compose_poses_into(ints, P_R_B, P_p_B, True, B0_R_B, B0_p_B)
    has_fext = fext.shape[0] > 0
    # pass 1: S_b = Ad S (revolute: (p × R a, R a)), ν_i = ν_λ + S_b q̇, c_i = ν_i × S_b q̇,
    #         I^A_i = I_i, p^A_i = ν_i ×* I_i ν_i − f_ext,i   (Featherstone eq. 7.34–7.37),
    #         here with the rigid inertias; the added ones follow (:func:`add_added_inertias`)
    for i in range(nb):
        iv = joint_v_start(ints, i)
        nvi = joint_nv(ints, i)
        if joint_kind(ints, i) == REVOLUTE:
            x, y, z = joint_axis(reals, i, 0), joint_axis(reals, i, 1), joint_axis(reals, i, 2)
            w0 = B0_R_B[i, 0, 0] * x + B0_R_B[i, 0, 1] * y + B0_R_B[i, 0, 2] * z
            w1 = B0_R_B[i, 1, 0] * x + B0_R_B[i, 1, 1] * y + B0_R_B[i, 1, 2] * z
            w2 = B0_R_B[i, 2, 0] * x + B0_R_B[i, 2, 1] * y + B0_R_B[i, 2, 2] * z
            p0, p1, p2 = B0_p_B[i, 0], B0_p_B[i, 1], B0_p_B[i, 2]
            Sb[iv, 0] = p1 * w2 - p2 * w1
            Sb[iv, 1] = p2 * w0 - p0 * w2
            Sb[iv, 2] = p0 * w1 - p1 * w0
            Sb[iv, 3], Sb[iv, 4], Sb[iv, 5] = w0, w1, w2
            qd = v[iv]
            j0, j1, j2, j3, j4, j5 = Sb[iv, 0] * qd, Sb[iv, 1] * qd, Sb[iv, 2] * qd, w0 * qd, w1 * qd, w2 * qd
        else:
            vJ[:] = 0.0
            for k in range(nvi):
                col = Sb[iv + k]
                for r in range(6):
                    col[r] = motion_subspace(reals, i, 6 * r + k)
                motion_to_parent_in_place(B0_R_B[i], B0_p_B[i], col)
                for r in range(6):
                    vJ[r] += col[r] * v[iv + k]
            j0, j1, j2, j3, j4, j5 = vJ[0], vJ[1], vJ[2], vJ[3], vJ[4], vJ[5]
        par = body_parent(ints, i)
        if par >= 0:
            n0, n1, n2 = nu[par, 0] + j0, nu[par, 1] + j1, nu[par, 2] + j2
            n3, n4, n5 = nu[par, 3] + j3, nu[par, 4] + j4, nu[par, 5] + j5
        else:
            n0, n1, n2, n3, n4, n5 = j0, j1, j2, j3, j4, j5
        nu[i, 0], nu[i, 1], nu[i, 2], nu[i, 3], nu[i, 4], nu[i, 5] = n0, n1, n2, n3, n4, n5
        # c = ν × S_b q̇ = (ω × vJ_lin + v × vJ_ang, ω × vJ_ang)
        c[i, 0] = n4 * j2 - n5 * j1 + n1 * j5 - n2 * j4
        c[i, 1] = n5 * j0 - n3 * j2 + n2 * j3 - n0 * j5
        c[i, 2] = n3 * j1 - n4 * j0 + n0 * j4 - n1 * j3
        c[i, 3] = n4 * j5 - n5 * j4
        c[i, 4] = n5 * j3 - n3 * j5
        c[i, 5] = n3 * j4 - n4 * j3
        # the body's inertia in the base frame (m, h, I_o), then as the 6×6 [[m 1, −h^], [h^, I_o]]
        set_rigid_inertia_in_parent(B0_R_B, B0_p_B, i, reals, rigid, 0)
        m, h0, h1, h2 = rigid[0, 0], rigid[0, 1], rigid[0, 2], rigid[0, 3]
        I00, I01, I02 = rigid[0, 4], rigid[0, 5], rigid[0, 6]
        I10, I11, I12 = rigid[0, 7], rigid[0, 8], rigid[0, 9]
        I20, I21, I22 = rigid[0, 10], rigid[0, 11], rigid[0, 12]
        for r in range(3):
            for col in range(3):
                IA[i, r, col] = m if r == col else 0.0
        IA[i, 3, 3], IA[i, 3, 4], IA[i, 3, 5] = I00, I01, I02
        IA[i, 4, 3], IA[i, 4, 4], IA[i, 4, 5] = I10, I11, I12
        IA[i, 5, 3], IA[i, 5, 4], IA[i, 5, 5] = I20, I21, I22
        IA[i, 3, 0], IA[i, 4, 0], IA[i, 5, 0] = 0.0, h2, -h1
        IA[i, 3, 1], IA[i, 4, 1], IA[i, 5, 1] = -h2, 0.0, h0
        IA[i, 3, 2], IA[i, 4, 2], IA[i, 5, 2] = h1, -h0, 0.0
        IA[i, 0, 3], IA[i, 0, 4], IA[i, 0, 5] = 0.0, h2, -h1
        IA[i, 1, 3], IA[i, 1, 4], IA[i, 1, 5] = -h2, 0.0, h0
        IA[i, 2, 3], IA[i, 2, 4], IA[i, 2, 5] = h1, -h0, 0.0
        # p^A = ν ×* (I ν), I ν = (m v − h × ω, I_o ω + h × v), ad*_ν g = (ω × g_lin, ω × g_ang + v × g_lin)
        g0 = m * n0 - (h1 * n5 - h2 * n4)
        g1 = m * n1 - (h2 * n3 - h0 * n5)
        g2 = m * n2 - (h0 * n4 - h1 * n3)
        g3 = I00 * n3 + I01 * n4 + I02 * n5 + (h1 * n2 - h2 * n1)
        g4 = I10 * n3 + I11 * n4 + I12 * n5 + (h2 * n0 - h0 * n2)
        g5 = I20 * n3 + I21 * n4 + I22 * n5 + (h0 * n1 - h1 * n0)
        pA[i, 0] = n4 * g2 - n5 * g1
        pA[i, 1] = n5 * g0 - n3 * g2
        pA[i, 2] = n3 * g1 - n4 * g0
        pA[i, 3] = n4 * g5 - n5 * g4 + n1 * g2 - n2 * g1
        pA[i, 4] = n5 * g3 - n3 * g5 + n2 * g0 - n0 * g2
        pA[i, 5] = n3 * g4 - n4 * g3 + n0 * g1 - n1 * g0
        if has_fext:
            fb[:] = 0.0
            add_force_to_parent(B0_R_B[i], B0_p_B[i], fext[i], fb)
            for r in range(6):
                pA[i, r] -= fb[r]
    # added inertias: I^A_i += A_0,i,  p^A_i += ν_i ×* (A_0,i ν_i) + A_0,i (g_0, 0)   (I = I_rigid + I_added)
    if added is not None:
        add_added_inertias(ints, added, B0_R_B, B0_p_B, nu, g00, g01, g02, IA, pA, rigid, rows[o + 27 :])
    # joints whose S depends on q: c_i += Ad_{g_0,i} (Ṡ_i q̇_i), the state table's body-frame bias
    # (a pass of its own, one test per call for the other models; c is read from pass 2 on)
    if has_variable_subspace(ints):
        add_joint_biases(ints, reals, B0_R_B, B0_p_B, c, h)
    # pass 2 (leaves to root), no change of frame between a body and its parent:
    #   imposed: I^A_λ += I^A,  p^A_λ += p^A + I^A (c + S_b q̈)                  (locked subtree)
    #   passive: U = I^A S_b, D = S_bᵀ U, u = τ − S_bᵀ p^A,
    #            I^A_λ += I^A − U D⁻¹ Uᵀ,  p^A_λ += p^A + I^a c + U D⁻¹ u        (eq. 7.38–7.44)
    for i in range(nb - 1, -1, -1):
        nvi = joint_nv(ints, i)
        iv = joint_v_start(ints, i)
        par = body_parent(ints, i)
        if imposed[i]:
            if par < 0:
                continue
            for r in range(6):
                vJ[r] = c[i, r]
                for k in range(nvi):
                    vJ[r] += Sb[iv + k, r] * qdd_in[iv + k]
            for r in range(6):
                s = pA[i, r]
                for col in range(6):
                    IA[par, r, col] += IA[i, r, col]
                    s += IA[i, r, col] * vJ[col]
                pA[par, r] += s
            continue
        if nvi == 1:
            # one dof (revolute, prismatic): D = S_bᵀ U a scalar, I^a = I^A − U Uᵀ / D
            for r in range(6):
                U[iv, r] = (IA[i, r, 0] * Sb[iv, 0] + IA[i, r, 1] * Sb[iv, 1] + IA[i, r, 2] * Sb[iv, 2]
                            + IA[i, r, 3] * Sb[iv, 3] + IA[i, r, 4] * Sb[iv, 4] + IA[i, r, 5] * Sb[iv, 5])
            d = (Sb[iv, 0] * U[iv, 0] + Sb[iv, 1] * U[iv, 1] + Sb[iv, 2] * U[iv, 2]
                 + Sb[iv, 3] * U[iv, 3] + Sb[iv, 4] * U[iv, 4] + Sb[iv, 5] * U[iv, 5])
            ui = tau_in[iv] - (Sb[iv, 0] * pA[i, 0] + Sb[iv, 1] * pA[i, 1] + Sb[iv, 2] * pA[i, 2]
                               + Sb[iv, 3] * pA[i, 3] + Sb[iv, 4] * pA[i, 4] + Sb[iv, 5] * pA[i, 5])
            dinv = 1.0 / d
            Dinv[iv, 0] = dinv
            u[iv] = ui
            if par < 0:
                continue
            for r in range(6):
                kr = U[iv, r] * dinv
                acc_r = pA[i, r] + kr * ui
                for col in range(6):
                    a_rc = IA[i, r, col] - kr * U[iv, col]
                    IA[par, r, col] += a_rc
                    acc_r += a_rc * c[i, col]
                pA[par, r] += acc_r
            continue
        if par < 0 and joint_kind(ints, i) == FREE:
            # a free root (S_b = 1): D = I^A_0 and u = τ − p^A; factor D = L Lᵀ (Cholesky) into
            # the D rows, solved in pass 3 — no U, no inverse (the base is the last body here)
            cholesky_into(IA[i], 6, D)
            for k in range(6):
                u[iv + k] = tau_in[iv + k] - pA[i, k]
            continue
        for k in range(nvi):
            for r in range(6):
                U[iv + k, r] = (IA[i, r, 0] * Sb[iv + k, 0] + IA[i, r, 1] * Sb[iv + k, 1] + IA[i, r, 2] * Sb[iv + k, 2]
                                + IA[i, r, 3] * Sb[iv + k, 3] + IA[i, r, 4] * Sb[iv + k, 4] + IA[i, r, 5] * Sb[iv + k, 5])
            s = tau_in[iv + k]
            for r in range(6):
                s -= Sb[iv + k, r] * pA[i, r]
            u[iv + k] = s
        if nvi > 1:
            for k in range(nvi):
                for kk in range(nvi):
                    s = 0.0
                    for r in range(6):
                        s += Sb[iv + kk, r] * U[iv + k, r]
                    D[kk, k] = s
            spd_inverse_into(D, nvi, Dinv[iv : iv + nvi], rows[o + 15 :])
        if par < 0:
            continue
        for k in range(nvi):
            for r in range(6):
                s = 0.0
                for kk in range(nvi):
                    s += U[iv + kk, r] * Dinv[iv + kk, k]
                UDinv[k, r] = s
        for r in range(6):
            s = pA[i, r]
            for k in range(nvi):
                s += UDinv[k, r] * u[iv + k]
            for col in range(6):
                a_rc = IA[i, r, col]
                for k in range(nvi):
                    a_rc -= UDinv[k, r] * U[iv + k, col]
                IA[par, r, col] += a_rc
                s += a_rc * c[i, col]
            pA[par, r] += s
    # pass 3 (root to leaves): a' = a_λ + c; passive: q̈ = D⁻¹ (u − Uᵀ a'); imposed: q̈ given;
    #   a = a' + S_b q̈;  f_i = I^A_i a_i + p^A_i;  τ_i = S_bᵀ f_i   (eq. 7.45–7.47; §9.2)
    for i in range(nb):
        par = body_parent(ints, i)
        if par >= 0:
            for r in range(6):
                acc[i, r] = acc[par, r] + c[i, r]
        else:
            acc[i, 0] = c[i, 0] - g00
            acc[i, 1] = c[i, 1] - g01
            acc[i, 2] = c[i, 2] - g02
            for r in range(3, 6):
                acc[i, r] = c[i, r]
        nvi = joint_nv(ints, i)
        iv = joint_v_start(ints, i)
        if imposed[i]:
            for k in range(nvi):
                qdd[iv + k] = qdd_in[iv + k]
        elif par < 0 and joint_kind(ints, i) == FREE:
            # free root: a_0 = (I^A_0)⁻¹ u by the factor L of pass 2 (L y = u, Lᵀ a_0 = y), and
            # q̈ = a_0 − a' (the same as D⁻¹ (u − Uᵀ a') with U = D = I^A_0)
            for k in range(6):
                h[k] = u[iv + k]
            cholesky_solve_in_place(D, 6, h)
            for k in range(6):
                qdd[iv + k] = h[k] - acc[i, k]
        else:
            for k in range(nvi):
                s = u[iv + k]
                for r in range(6):
                    s -= U[iv + k, r] * acc[i, r]
                h[k] = s
            for k in range(nvi):
                s = 0.0
                for kk in range(nvi):
                    s += Dinv[iv + k, kk] * h[kk]
                qdd[iv + k] = s
        for k in range(nvi):
            for r in range(6):
                acc[i, r] += Sb[iv + k, r] * qdd[iv + k]
        if not outputs:
            continue
        # f_i = I^A_i a_i + p^A_i (base frame), then in body i's frame: (Rᵀ F, Rᵀ (τ − p × F))
        for r in range(6):
            s = pA[i, r]
            for col in range(6):
                s += IA[i, r, col] * acc[i, col]
            fb[r] = s
        if imposed[i]:
            for k in range(nvi):
                s = 0.0
                for r in range(6):
                    s += Sb[iv + k, r] * fb[r]
                tau[iv + k] = s
        else:
            for k in range(nvi):
                tau[iv + k] = tau_in[iv + k]
        R = B0_R_B[i]
        p0, p1, p2 = B0_p_B[i, 0], B0_p_B[i, 1], B0_p_B[i, 2]
        t0 = fb[3] - (p1 * fb[2] - p2 * fb[1])
        t1 = fb[4] - (p2 * fb[0] - p0 * fb[2])
        t2 = fb[5] - (p0 * fb[1] - p1 * fb[0])
        for r in range(3):
            wrenches[i, r] = R[0, r] * fb[0] + R[1, r] * fb[1] + R[2, r] * fb[2]
            wrenches[i, 3 + r] = R[0, r] * t0 + R[1, r] * t1 + R[2, r] * t2


#: :func:`articulated_solve` as a function of its own, called rather than inlined: the
#: simulator's stage reaches it through :func:`locodyn.algorithms.locomotion.hybrid_into`.
#: Inlined there at Numba's IR level it made a first simulate compile 3.4 s longer (its
#: heaviest kernel: 12.9 s against 9.5 s on the project's 2-core machine) for a rollout 5 %
#: faster; ABA's kernels keep the inlined form.
articulated_solve_called = njit(cache=True)(articulated_solve.py_func)
