"""Symbolic composite rigid body algorithm: the CasADi twin of :mod:`locodyn.algorithms.crba`.

Featherstone (2008), Table 6.2: composite inertias I^c_i accumulated leaf to root, then each
column block F = I^c_i S_i carried up the support chain — the passes of ``crba_kernel``.
"""

from __future__ import annotations

import casadi as ca

from locodyn.symbolic import _spatial as sp
from locodyn.symbolic.kinematics import local_transforms, state_symbol


def composite_inertias(bodies, P_R_B, P_p_B):
    """I^c [(6, 6)]: inertia of the subtree rooted at each body, in that body's frame.

    I^c_λ += X_iᵀ I^c_i X_i with X_i = Ad_{g_λ,i}⁻¹ (Featherstone eq. 6.19).
    """
    Ic = [b.inertia for b in bodies]
    for i in range(len(bodies) - 1, 0, -1):
        par = bodies[i].parent
        if par >= 0:
            X = sp.adjoint_inverse(P_R_B[i], P_p_B[i])
            Ic[par] = Ic[par] + ca.mtimes([X.T, Ic[i], X])
    return Ic


def crba_expr(model, q):
    """M (nv, nv) as an SX expression of q (nq, 1); entries coupling two dofs on different
    branches (neither supports the other) are structural zeros."""
    bodies = sp.body_data(model, q)
    P_R_B, P_p_B = local_transforms(bodies, q)
    Ic = composite_inertias(bodies, P_R_B, P_p_B)
    M = ca.SX(model.nv, model.nv)
    for i, b in enumerate(bodies):
        if b.nv == 0:
            continue
        iv, nvi = b.iv, b.nv
        # F = I^c_i S_i;  M_ii = S_iᵀ F   (eq. 6.20)
        F = ca.mtimes(Ic[i], b.S)
        M[iv : iv + nvi, iv : iv + nvi] = ca.mtimes(b.S.T, F)
        # M_ji = S_jᵀ X…ᵀ F for every ancestor j   (eq. 6.21)
        j = i
        while bodies[j].parent >= 0:
            F = ca.horzcat(*[sp.force_to_parent(P_R_B[j], P_p_B[j], F[:, c]) for c in range(nvi)])
            j = bodies[j].parent
            bj = bodies[j]
            if bj.nv > 0:
                block = ca.mtimes(bj.S.T, F)
                M[bj.iv : bj.iv + bj.nv, iv : iv + nvi] = block
                M[iv : iv + nvi, bj.iv : bj.iv + bj.nv] = block.T
    return M


def crba(model) -> ca.Function:
    """CasADi Function ``q → M`` (nv, nv): the joint-space inertia matrix (kg, kg m, kg m²),
    full and symmetric, equal to :func:`locodyn.crba`.

    ``q`` (nq) follows the model's layout (free base: p, quaternion w x y z — normalised inside —
    then joints). For a free base the top-left 6×6 block is the locked inertia of the whole
    system in the base frame. Each body's inertia is I_rigid + I_added
    (:meth:`~locodyn.Model.with_added_inertia`: body frame, (linear, angular) order, kg, kg m,
    kg m²).
    """
    q = state_symbol("q", model.nq)
    return ca.Function("crba", [q], [crba_expr(model, q)], ["q"], ["M"])
