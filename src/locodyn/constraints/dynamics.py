"""Constrained dynamics at one state, and the constraint forces of a known motion.

Forward (Lagrange multipliers; Featherstone 2008, §8.1; Udwadia & Kalaba 1992):

    M(q) v̇ + h(q, v) = Sᵀ τ + J_cᵀ λ,     J_c v̇ = −J̇_c v − γ,

h = b + g − Σ J_iᵀ f_ext,i (the RNEA at v̇ = 0), γ the Baumgarte stabilisation
2 α J_c v + β² φ (φ the position residual of the holonomic rows, 0 elsewhere). With
M = L Lᵀ and K = L⁻¹ J_cᵀ (nv, m), the operational inertia is Λ⁻¹ = J_c M⁻¹ J_cᵀ = Kᵀ K; it is
inverted through the SVD of K, keeping the singular values above DEPENDENT_ROW_TOL σ_max: for
dependent rows (a planar loop's out-of-plane row, a redundant wheel) λ is the minimum-norm
multiplier and v̇ is still unique; no singular matrix is ever solved. Joints driven by a gait
(``imposed``: q̈ known) move to the right-hand side — the hybrid dynamics of the locomotion
algorithm — and their torques follow from their rows.

Inverse (the motion known): the unactuated rows of M v̇ + h = Sᵀ τ + J_cᵀ λ give J_uᵀ λ =
(M v̇ + h)_u, solved for the minimum-norm λ (the over-constrained case's distribution); the
actuated rows then give τ.

Units: v̇ in m/s², rad/s²; λ in N per m/s row (a force along the row's direction) or N m per
rad/s row; τ in N or N m.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from locodyn.algorithms.crba import crba
from locodyn.algorithms.rnea import rnea
from locodyn.constraints.rows import constraint_jacobian, constraint_residual

#: rows whose singular value in K = L⁻¹ J_cᵀ is ≤ DEPENDENT_ROW_TOL · σ_max are dependent
DEPENDENT_ROW_TOL = 1e-10


class ConstrainedDynamics(NamedTuple):
    """Forward dynamics under ideal constraints at one state.

    Attributes:
        vdot: (nv,) v̇ (η̇ in the base frame first).
        lam: (m,) multipliers, one per row of :func:`locodyn.constraint_jacobian` (minimum norm).
        tau: (nv,) the generalized forces: those given, and on imposed joints the torques the
            imposed accelerations need.
        rank: the number of independent rows used.
        residual: max |J_c v̇ + J̇_c v + γ|: zero to rounding unless the rows are inconsistent.
    """

    vdot: np.ndarray
    lam: np.ndarray
    tau: np.ndarray
    rank: int
    residual: float


def generalized_force(model, tau) -> np.ndarray:
    """Sᵀτ (nv,) from τ: None (zero), (nv,) generalized forces, or (nv − nv_base,) joint torques
    with the base unactuated."""
    if tau is None:
        return np.zeros(model.nv)
    tau = np.asarray(tau, dtype=np.float64)
    nj = model.nv - model.nv_base
    if tau.shape == (model.nv,):
        return tau.copy()
    if tau.shape == (nj,):
        out = np.zeros(model.nv)
        out[model.nv_base:] = tau
        return out
    raise ValueError(f"tau: expected ({nj},) joint torques or ({model.nv},) generalized forces for model "
                     f"{model.name!r}, found shape {tau.shape}")


def _stabilisation(model, constraints, q, v, J, baumgarte):
    """γ = 2 α J_c v + β² φ (Baumgarte 1972), φ on the holonomic rows."""
    gamma = np.zeros(J.shape[0])
    if baumgarte is None:
        return gamma
    try:
        alpha, beta = (float(x) for x in baumgarte)
    except (TypeError, ValueError):
        raise ValueError(f"baumgarte: expected (alpha, beta) in 1/s, found {baumgarte!r}") from None
    if not (alpha >= 0.0 and beta >= 0.0):
        raise ValueError(f"baumgarte: alpha and beta must be ≥ 0, found ({alpha}, {beta})")
    gamma += 2.0 * alpha * (J @ v)
    res = constraint_residual(model, constraints, q)
    gamma[res.rows] += beta * beta * res.phi
    return gamma


def _imposed(model, imposed):
    """(v indices (k,), accelerations (k,)) of the imposed joints {name: q̈ (rad/s², m/s²)}."""
    if imposed is None:
        return np.zeros(0, dtype=np.int64), np.zeros(0)
    if not isinstance(imposed, dict):
        raise TypeError(f"imposed: expected a dict {{joint name: acceleration}}, found {type(imposed).__name__}")
    idx, acc = [], []
    for name, a in imposed.items():
        if name not in model.joint_names:
            raise ValueError(f"imposed: {name!r} is not a joint of model {model.name!r}; joints: "
                             f"{list(model.joint_names)}")
        idx.append(model.joint_v_index(name))
        acc.append(float(a))
    return np.array(idx, dtype=np.int64), np.array(acc)


def solve_multipliers(M, f, J, rhs):
    """x and λ of M x = f + Jᵀλ, J x = rhs, rank-revealing: (x, λ, rank, residual).

    M = L Lᵀ, K = L⁻¹ Jᵀ = W Σ Uᵀ; (J M⁻¹ Jᵀ)⁺ = U Σ⁻² Uᵀ on σ > DEPENDENT_ROW_TOL σ_max.
    """
    L = np.linalg.cholesky(M)
    # x₀ = M⁻¹ f (unconstrained)
    x0 = np.linalg.solve(L.T, np.linalg.solve(L, f))
    if J.shape[0] == 0:
        return x0, np.zeros(0), 0, 0.0
    K = np.linalg.solve(L, J.T)
    _, sigma, Ut = np.linalg.svd(K, full_matrices=False)
    rank = int(np.sum(sigma > DEPENDENT_ROW_TOL * sigma.max())) if sigma.max() > 0 else 0
    U = Ut[:rank].T
    # λ = (J M⁻¹ Jᵀ)⁺ (rhs − J x₀)
    lam = U @ ((U.T @ (rhs - J @ x0)) / sigma[:rank] ** 2)
    # x = x₀ + M⁻¹ Jᵀ λ
    x = x0 + np.linalg.solve(L.T, K @ lam)
    return x, lam, rank, float(np.max(np.abs(J @ x - rhs)))


def constrained_dynamics(model, constraints, q, v, tau=None, fext=None, baumgarte=None,
                         imposed=None) -> ConstrainedDynamics:
    """v̇ and the multipliers λ of M v̇ + h = Sᵀτ + J_cᵀλ, J_c v̇ = −J̇_c v − γ.

    Args:
        model: the Model. constraints: a constraint or a sequence of them.
        q: configuration (nq,). v: velocity (nv,) (base twist in the base frame).
        tau: None, (nv − nv_base,) joint torques (base unactuated) or (nv,) generalized forces
            (N, N m); ignored on imposed joints.
        fext: optional external wrenches (nb, 6), body frame at the body origin (as for rnea).
        baumgarte: None (no stabilisation: J_c v̇ = −J̇_c v exactly), or (α, β) in 1/s: the
            velocity error decays with 2α, the position error of the holonomic rows with β².
        imposed: None, or {joint name: q̈} the accelerations of joints driven by a gait (the
            hybrid dynamics): their torques are returned in ``tau``.

    Returns:
        :class:`ConstrainedDynamics` (vdot (nv,), lam (m,), tau (nv,), rank, residual).
    """
    J, Jdv = constraint_jacobian(model, constraints, q, v)
    v = np.asarray(v, dtype=np.float64)
    M = crba(model, q)
    tau = generalized_force(model, tau)
    ii, ai = _imposed(model, imposed)
    free = np.ones(model.nv, dtype=bool)
    free[ii] = False
    tau[ii] = 0.0
    # f = Sᵀτ − h,  h = rnea(q, v, 0, fext)
    f = tau - rnea(model, q, v, np.zeros(model.nv), fext)
    rhs = -Jdv - _stabilisation(model, constraints, q, v, J, baumgarte)
    # the imposed accelerations move to the right: M_ff x = f_f − M_fi a_i, J_f x = rhs − J_i a_i
    x, lam, rank, residual = solve_multipliers(M[np.ix_(free, free)], f[free] - M[np.ix_(free, ~free)] @ ai,
                                               J[:, free], rhs - J[:, ~free] @ ai)
    vdot = np.empty(model.nv)
    vdot[free], vdot[ii] = x, ai
    # τ_i = (M v̇ − f − Jᵀλ)_i on the imposed joints
    tau[ii] = (M @ vdot - f - J.T @ lam)[ii]
    return ConstrainedDynamics(vdot, lam, tau, rank, residual)


class ConstraintForces(NamedTuple):
    """The constraint forces and actuation of a known motion.

    Attributes:
        lam: (m,) multipliers (minimum norm among those that balance the unactuated rows).
        tau: (nv,) generalized forces of the actuated dofs (0 on the others).
        residual: max |J_uᵀ λ − (M v̇ + h)_u|: zero unless the motion is not admissible.
    """

    lam: np.ndarray
    tau: np.ndarray
    residual: float


def constraint_forces(model, constraints, q, v, vdot, fext=None, actuated=None, weights=None) -> ConstraintForces:
    """Inverse constrained dynamics: λ and τ with M v̇ + h = Sᵀτ + J_cᵀλ for a known motion.

    Args:
        model: as :func:`constrained_dynamics`.
        constraints: as :func:`constrained_dynamics`.
        q: as :func:`constrained_dynamics`.
        v: as :func:`constrained_dynamics`.
        vdot: (nv,) v̇.
        fext: as :func:`constrained_dynamics`.
        actuated: joint names that carry a torque; None: every joint (the base never does).
        weights: None (the minimum-norm multipliers), or (m,) positive weights w_k: where the
            motion leaves the multipliers undetermined (over-constrained: more contacts than
            needed, e.g. the wheels of a long wheeled snake), the distribution minimising
            Σ_k w_k λ_k² among those that produce the motion (a heavier weight, less force).

    Returns:
        :class:`ConstraintForces` (lam (m,), tau (nv,), residual).
    """
    J, _ = constraint_jacobian(model, constraints, q)
    vdot = np.asarray(vdot, dtype=np.float64)
    if vdot.shape != (model.nv,):
        raise ValueError(f"vdot: expected shape ({model.nv},), found {vdot.shape}")
    # M v̇ + h (the RNEA with v̇)
    need = rnea(model, q, v, vdot, fext)
    act = np.zeros(model.nv, dtype=bool)
    names = model.joint_names if actuated is None else actuated
    for name in names:
        if name not in model.joint_names:
            raise ValueError(f"actuated: {name!r} is not a joint of model {model.name!r}; joints: "
                             f"{list(model.joint_names)}")
        act[model.joint_v_index(name)] = True
    scale = np.ones(J.shape[0])
    if weights is not None:
        w = np.asarray(weights, dtype=np.float64)
        if w.shape != (J.shape[0],) or not np.all(np.isfinite(w) & (w > 0.0)):
            raise ValueError(f"weights: expected {J.shape[0]} finite weights > 0, one per constraint row, found "
                             f"{np.asarray(weights).tolist()!r}")
        scale = 1.0 / np.sqrt(w)
    # J_uᵀ λ = (M v̇ + h)_u, minimum Σ w λ²: λ = W^{-1/2} μ with μ of minimum norm
    Ju = J[:, ~act].T
    lam = scale * np.linalg.lstsq(Ju * scale, need[~act], rcond=DEPENDENT_ROW_TOL)[0] if Ju.size \
        else np.zeros(J.shape[0])
    tau = np.zeros(model.nv)
    # τ_a = (M v̇ + h − J_cᵀ λ)_a
    tau[act] = (need - J.T @ lam)[act]
    residual = float(np.max(np.abs(Ju @ lam - need[~act]))) if Ju.size else 0.0
    return ConstraintForces(lam, tau, residual)


__all__ = ["ConstrainedDynamics", "ConstraintForces", "DEPENDENT_ROW_TOL", "constrained_dynamics",
           "constraint_forces", "generalized_force", "solve_multipliers"]
