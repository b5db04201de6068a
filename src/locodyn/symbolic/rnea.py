"""Symbolic recursive Newton–Euler algorithm: the CasADi twin of :mod:`locodyn.algorithms.rnea`.

τ = M(q) v̇ + b(q, v) + g(q) − Σ Jᵀ f_ext, Featherstone (2008) Table 5.1, in body frames with
(linear, angular) ordering; gravity enters as the world acceleration a_0 = (−g, 0) (§5.3).
The recursion is that of ``rnea_kernel``, pass for pass, on the same packed model data.
"""

from __future__ import annotations

import casadi as ca

from locodyn.symbolic import _spatial as sp
from locodyn.symbolic.kinematics import local_transforms, state_symbol


def fext_symbol(model):
    """The symbolic external wrenches (nb, 6): row i = (force N, torque N m) on body i, in
    body i's frame at its origin — the layout of the numeric ``fext`` argument."""
    return ca.SX.sym("fext", model.nbodies, 6)


def rnea_expr(model, q, v, a, fext=None):
    """τ (nv, 1) as an SX expression of q (nq, 1), v (nv, 1), a (nv, 1) and optional
    ``fext`` (nb, 6); symbols or numbers (DM) may be mixed."""
    bodies = sp.body_data(model, q)
    nb = len(bodies)
    P_R_B, P_p_B = local_transforms(bodies, q)
    nu, acc, f = [None] * nb, [None] * nb, [None] * nb
    a_world = ca.DM([*(-model.gravity), 0.0, 0.0, 0.0])
    nu_world = ca.DM.zeros(6, 1)
    # added inertias: A_i (g_i, 0), the weight their mass does not have
    weightless = sp.added_weight_correction(bodies, P_R_B, model.gravity)
    # forward pass: ν_i = X_i ν_λ + S q̇,  a_i = X_i a_λ + S q̈ + ν_i × S q̇ (+ Ṡ q̇ for a q-dependent S),
    #               f_i = I_i a_i + ν_i ×* I_i ν_i − f_ext,i   (Featherstone eq. 5.7–5.9),
    #               I_i = I_rigid + I_added, plus A_i (g_i, 0) for an added inertia A_i (no weight)
    for i, b in enumerate(bodies):
        nu_p = nu[b.parent] if b.parent >= 0 else nu_world
        a_p = acc[b.parent] if b.parent >= 0 else a_world
        vJ = sp.joint_motion(b, v)
        nu[i] = sp.motion_to_child(P_R_B[i], P_p_B[i], nu_p) + vJ
        acc[i] = (sp.motion_to_child(P_R_B[i], P_p_B[i], a_p) + sp.joint_motion(b, a)
                  + sp.cross_motion(nu[i], vJ))
        bias = sp.joint_bias(b, v)
        if bias is not None:
            acc[i] = acc[i] + bias
        f[i] = ca.mtimes(b.inertia, acc[i]) + sp.cross_force(nu[i], ca.mtimes(b.inertia, nu[i]))
        if weightless[i] is not None:
            f[i] = f[i] + weightless[i]
        if fext is not None:
            f[i] = f[i] - fext[i, :].T
    # backward pass: τ_i = S_iᵀ f_i,  f_λ += X_iᵀ f_i   (Featherstone eq. 5.10–5.11)
    tau = [None] * nb
    for i in range(nb - 1, -1, -1):
        b = bodies[i]
        tau[i] = ca.mtimes(b.S.T, f[i])
        if b.parent >= 0:
            f[b.parent] = f[b.parent] + sp.force_to_parent(P_R_B[i], P_p_B[i], f[i])
    # bodies are numbered in q/v order, so τ is the concatenation of the joint blocks
    return ca.vertcat(*[tau[i] for i, b in enumerate(bodies) if b.nv > 0]) if model.nv else ca.SX(0, 1)


def rnea(model, fext: bool = False) -> ca.Function:
    """CasADi Function of inverse dynamics ``(q, v, a[, fext]) → tau``, equal to :func:`locodyn.rnea`.

    Inputs: ``q`` (nq) — free base: p (3, m, world), quaternion (w, x, y, z) (normalised inside,
    as the numeric core does), joints; planar: x, y (m), θ (rad), joints; ``v`` (nv) — base twist
    (linear, angular) in the base frame, joint rates; ``a`` (nv) = v̇; with ``fext=True`` also
    ``fext`` (nb, 6): one body-frame wrench (force, torque) per body, row i for body i.
    Output ``tau`` (nv): generalized forces (N, N m; for a free base the first 6 are the base
    wrench in the base frame). Each body's inertia is I_rigid + I_added
    (:meth:`~locodyn.Model.with_added_inertia`: body frame, (linear, angular) order, kg, kg m,
    kg m²); gravity acts on the rigid mass only.
    """
    q = state_symbol("q", model.nq)
    v = state_symbol("v", model.nv)
    a = state_symbol("a", model.nv)
    if fext:
        fe = fext_symbol(model)
        return ca.Function("rnea", [q, v, a, fe], [rnea_expr(model, q, v, a, fe)],
                           ["q", "v", "a", "fext"], ["tau"])
    return ca.Function("rnea", [q, v, a], [rnea_expr(model, q, v, a)], ["q", "v", "a"], ["tau"])


def nonlinear_effects(model) -> ca.Function:
    """CasADi Function ``(q, v) → nle`` (nv): b(q, v) + g(q) = rnea(q, v, 0), Coriolis,
    centrifugal and gravity terms (N, N m); equal to :func:`locodyn.nonlinear_effects`."""
    q = state_symbol("q", model.nq)
    v = state_symbol("v", model.nv)
    nle = rnea_expr(model, q, v, ca.DM.zeros(model.nv, 1))
    return ca.Function("nonlinear_effects", [q, v], [nle], ["q", "v"], ["nle"])


def generalized_gravity(model) -> ca.Function:
    """CasADi Function ``q → g`` (nv): the generalized gravity forces g(q) = rnea(q, 0, 0)
    (N, N m); equal to :func:`locodyn.generalized_gravity`."""
    q = state_symbol("q", model.nq)
    zeros = ca.DM.zeros(model.nv, 1)
    return ca.Function("generalized_gravity", [q], [rnea_expr(model, q, zeros, zeros)], ["q"], ["g"])
