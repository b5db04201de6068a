"""Symbolic articulated body algorithm: the CasADi twin of :mod:`locodyn.algorithms.aba`.

v̇ = M⁻¹ (τ − b − g + Σ Jᵀ f_ext), Featherstone (2008) Table 7.1, the three passes of
``aba_kernel`` on the same packed model data. The joint inertia D_i = S_iᵀ I^A_i S_i is
inverted by a scalar division for 1-dof joints; for multi-dof joints (the free base's 6×6,
the planar base's 3×3) D_i⁻¹ x is an explicit symbolic LDLᵀ solve (:func:`_spatial.solve_spd`),
which needs no pivoting since D_i is symmetric positive definite, and no square root.
"""

from __future__ import annotations

import casadi as ca

from locodyn.symbolic import _spatial as sp
from locodyn.symbolic.kinematics import local_transforms, state_symbol
from locodyn.symbolic.rnea import fext_symbol


def _dinv_times(D, x):
    """D⁻¹ x for the joint inertia D (n, n): a division for n = 1, an LDLᵀ solve otherwise."""
    if D.shape[0] == 1:
        return x / D[0, 0]
    return sp.solve_spd(D, x)


def aba_expr(model, q, v, tau, fext=None):
    """v̇ (nv, 1) as an SX expression of q (nq, 1), v (nv, 1), tau (nv, 1) and optional
    ``fext`` (nb, 6)."""
    bodies = sp.body_data(model, q)
    nb = len(bodies)
    P_R_B, P_p_B = local_transforms(bodies, q)
    nu, c, IA, pA = [None] * nb, [None] * nb, [None] * nb, [None] * nb
    # added inertias: A_i (g_i, 0), the weight their mass does not have
    weightless = sp.added_weight_correction(bodies, P_R_B, model.gravity)
    # pass 1: ν_i = X_i ν_λ + S q̇,  c_i = ν_i × S q̇ (+ Ṡ q̇ for a q-dependent S),  I^A_i = I_i,
    #         p^A_i = ν_i ×* I_i ν_i − f_ext,
    #         I_i = I_rigid + I_added, p^A_i += A_i (g_i, 0) for an added inertia A_i (no weight)
    for i, b in enumerate(bodies):
        vJ = sp.joint_motion(b, v)
        if b.parent >= 0:
            nu[i] = sp.motion_to_child(P_R_B[i], P_p_B[i], nu[b.parent]) + vJ
        else:
            nu[i] = vJ
        c[i] = sp.cross_motion(nu[i], vJ)
        bias = sp.joint_bias(b, v)
        if bias is not None:
            c[i] = c[i] + bias
        IA[i] = b.inertia
        pA[i] = sp.cross_force(nu[i], ca.mtimes(IA[i], nu[i]))
        if weightless[i] is not None:
            pA[i] = pA[i] + weightless[i]
        if fext is not None:
            pA[i] = pA[i] - fext[i, :].T
    # pass 2 (leaves to root): U = I^A S, D = Sᵀ U, u = τ − Sᵀ p^A;
    #   I^a = I^A − U D⁻¹ Uᵀ, p^a = p^A + I^a c + U D⁻¹ u, accumulated into the parent (eq. 7.38–7.44)
    U, D, u = [None] * nb, [None] * nb, [None] * nb
    for i in range(nb - 1, -1, -1):
        b = bodies[i]
        if b.nv > 0:
            U[i] = ca.mtimes(IA[i], b.S)
            u[i] = tau[b.iv : b.iv + b.nv] - ca.mtimes(b.S.T, pA[i])
            D[i] = ca.mtimes(b.S.T, U[i])
        if b.parent >= 0:
            if b.nv > 0:
                UDinv = _dinv_times(D[i], U[i].T).T  # U D⁻¹ (D symmetric)
                Ia = IA[i] - ca.mtimes(UDinv, U[i].T)
                pa = pA[i] + ca.mtimes(Ia, c[i]) + ca.mtimes(UDinv, u[i])
            else:
                Ia, pa = IA[i], pA[i] + ca.mtimes(IA[i], c[i])
            X = sp.adjoint_inverse(P_R_B[i], P_p_B[i])
            IA[b.parent] = IA[b.parent] + ca.mtimes([X.T, Ia, X])
            pA[b.parent] = pA[b.parent] + sp.force_to_parent(P_R_B[i], P_p_B[i], pa)
    # pass 3 (root to leaves): a' = X a_λ + c,  q̈ = D⁻¹ (u − Uᵀ a'),  a = a' + S q̈ (eq. 7.45–7.47)
    acc = [None] * nb
    a_world = ca.DM([*(-model.gravity), 0.0, 0.0, 0.0])
    qdd = [None] * nb
    for i, b in enumerate(bodies):
        a_p = acc[b.parent] if b.parent >= 0 else a_world
        a_i = sp.motion_to_child(P_R_B[i], P_p_B[i], a_p) + c[i]
        if b.nv > 0:
            qdd[i] = _dinv_times(D[i], u[i] - ca.mtimes(U[i].T, a_i))
            a_i = a_i + ca.mtimes(b.S, qdd[i])
        acc[i] = a_i
    # bodies are numbered in v order, so v̇ is the concatenation of the joint blocks
    return ca.vertcat(*[qdd[i] for i, b in enumerate(bodies) if b.nv > 0]) if model.nv else ca.SX(0, 1)


def aba(model, fext: bool = False) -> ca.Function:
    """CasADi Function of forward dynamics ``(q, v, tau[, fext]) → a``, equal to :func:`locodyn.aba`.

    Inputs: ``q`` (nq) (free base: p, quaternion w x y z — normalised inside — then joints);
    ``v`` (nv) (base twist in the base frame, (linear, angular), then joint rates); ``tau`` (nv)
    generalized forces (N, N m; a free base's first 6 are a base wrench in the base frame);
    with ``fext=True`` also ``fext`` (nb, 6), row i the (force, torque) on body i in its frame.
    Output ``a`` (nv) = v̇ (for a free base, η̇ in the base frame first). Each body's inertia
    is I_rigid + I_added (:meth:`~locodyn.Model.with_added_inertia`: body frame, (linear, angular)
    order, kg, kg m, kg m²); gravity acts on the rigid mass only.
    """
    q = state_symbol("q", model.nq)
    v = state_symbol("v", model.nv)
    tau = state_symbol("tau", model.nv)
    if fext:
        fe = fext_symbol(model)
        return ca.Function("aba", [q, v, tau, fe], [aba_expr(model, q, v, tau, fe)],
                           ["q", "v", "tau", "fext"], ["a"])
    return ca.Function("aba", [q, v, tau], [aba_expr(model, q, v, tau)], ["q", "v", "tau"], ["a"])
