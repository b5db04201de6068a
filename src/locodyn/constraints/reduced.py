"""Reduced locomotion dynamics in ker A: the base motion under constraints with the gait imposed.

The reference talk ("projection of the unconstrained dynamics in Ker(A)"): the constraints
A η + B ṙ = 0 are solved by η = H(r) η_r + J(r) ṙ, J = −A⁺B, H spanning ker A; the Poincaré
equations of the base, 𝕄 η̇ + m r̈ + h_b = Aᵀλ (the base rows of M v̇ + h = J_cᵀλ, with
h_b = the base rows of rnea(q, v, 0, fext)), projected on ker A (Hᵀ Aᵀ = 0) lose the multipliers:

    η̇ = η̇_p + H z,   η̇_p = −A⁺ (B r̈ + J̇_c v)            (the acceleration form of the constraints)
    (Hᵀ 𝕄 H) z = −Hᵀ (𝕄 η̇_p + m r̈ + h_b)                 (𝕄_r η̇_r = F_r)

It covers the talk's three sub-cases: pure kinematic (rank A = dim G: H is empty, the wheeled
snake), mixed (the snakeboard), pure dynamic (no constraint: H = 1, the free locomotion dynamics).
Passive joints (``passive=``, driven by torques) join the base among the unknowns: with
u = (η, r_p) and the imposed joints a, A_u u̇ + B_a ṙ_a = 0 and the u rows of M v̇ + h = Sᵀτ + J_cᵀλ
reduce the same way (𝕄 → M_uu, m r̈ → M_ua r̈_a, h_b → h_u − τ_u).
The state integrated is η itself (η_r = Hᵀ η): H from an SVD is not a smooth function of r, so
no Ḣ is ever formed; the constraint holds at acceleration level.

Units and frames: η, η̇ in the base frame ((V, Ω) or (Vx, Vy, Ω)), m/s², rad/s².
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from locodyn.algorithms.crba import crba
from locodyn.algorithms.rnea import rnea
from locodyn.constraints.classify import RANK_TOL
from locodyn.constraints.rows import constraint_jacobian
from locodyn.model.joints import require_euclidean_shape


class ReducedDynamics(NamedTuple):
    """The base acceleration of the reduced dynamics at one state.

    Attributes:
        base_acc: η̇ (nv_base,) in the base frame.
        H: (nu, k) orthonormal basis of ker A_u, nu = nv_base + the passive joints (k = 0: pure
            kinematic).
        reduced_inertia: 𝕄_r = Hᵀ 𝕄_uu H (k, k).
        constraint_residual: max |A η + B ṙ| at the state (its admissibility).
        joint_acc: r̈ (nv − nv_base,) of every joint: the imposed ones as given, the passive ones
            found.
    """

    base_acc: np.ndarray
    H: np.ndarray
    reduced_inertia: np.ndarray
    constraint_residual: float
    joint_acc: np.ndarray | None = None


def _passive_columns(model, passive):
    """Velocity indices of the ``passive`` joints (names), checked."""
    names = [passive] if isinstance(passive, str) else list(passive)
    out = []
    for name in names:
        if name not in model.joint_names:
            raise ValueError(f"passive: model {model.name!r} has no joint {name!r}; its joints are "
                             f"{list(model.joint_names)}")
        out.append(model.nv_base + model.joint_names.index(name))
    if len(set(out)) != len(out):
        raise ValueError(f"passive: a joint is named twice in {names}")
    return out


def reduced_dynamics(model, constraints, q, v, joint_acc, fext=None, passive=(), tau=None) -> ReducedDynamics:
    """η̇ of a free or planar base under ``constraints``, the joints imposed or passive.

    Args:
        model: a Model with a free or planar base.
        constraints: a constraint or a sequence of them (rows on the base and joints).
        q: configuration (nq,). v: velocity (nv,) satisfying J_c v = 0.
        joint_acc: r̈ (nv − nv_base,) of every joint (rad/s², m/s²), in joint order; the entries
            of passive joints are ignored.
        fext: optional external wrenches (nb, 6), body frame at the body origin.
        passive: names of joints whose motion is not imposed: their accelerations are unknowns
            with the base's, driven by ``tau`` (the unknown coordinates u = (η, r_p)).
        tau: (len(passive),) torques (N m) or forces (N) on the passive joints, in the order of
            ``passive``; zero by default.

    Returns:
        :class:`ReducedDynamics` (base_acc, H, reduced_inertia, constraint_residual, joint_acc).
    """
    require_euclidean_shape(model, "reduced_dynamics")
    if model.base == "fixed":
        raise ValueError(f"reduced_dynamics: model {model.name!r} has a fixed base: nothing to reduce")
    d = model.nv_base
    rdd = np.asarray(joint_acc, dtype=np.float64)
    if rdd.shape != (model.nv - d,):
        raise ValueError(f"joint_acc: expected shape ({model.nv - d},), found {rdd.shape}")
    cols = _passive_columns(model, passive)
    tau_p = np.zeros(len(cols)) if tau is None else np.asarray(tau, dtype=np.float64).reshape(-1)
    if tau_p.shape != (len(cols),) or not np.all(np.isfinite(tau_p)):
        raise ValueError(f"tau: expected {len(cols)} finite torques, one per passive joint, found "
                         f"{np.asarray(tau).tolist()!r}")
    # the unknown coordinates u = (η, r_p) and the imposed ones a
    unknown = np.zeros(model.nv, dtype=bool)
    unknown[:d] = True
    unknown[cols] = True
    acc = np.zeros(model.nv)
    acc[d:] = rdd
    acc[cols] = 0.0
    J, Jdv = constraint_jacobian(model, constraints, q, v)
    v = np.asarray(v, dtype=np.float64)
    A, B = J[:, unknown], J[:, ~unknown]
    nu = int(unknown.sum())
    # A_u = U Σ Vᵀ: A_u⁺ = V Σ⁻¹ Uᵀ on the rank, ker A_u = the remaining columns of V
    if A.shape[0]:
        U, sigma, Vt = np.linalg.svd(A, full_matrices=True)
        rank = int(np.sum(sigma > RANK_TOL * sigma.max())) if sigma.max() > 0 else 0
    else:
        U, sigma, Vt, rank = np.zeros((0, 0)), np.zeros(0), np.eye(nu), 0
    H = Vt[rank:].T
    # u̇_p = −A_u⁺ (B r̈_a + J̇_c v)
    u_p = -(Vt[:rank].T / sigma[:rank]) @ (U[:, :rank].T @ (B @ acc[~unknown] + Jdv)) if rank else np.zeros(nu)
    M = crba(model, q)
    # 𝕄 u̇_p + m r̈_a + h_u − τ_u: the unknown rows of rnea(q, v, (u̇_p, r̈_a), fext) less the passive torques
    acc[unknown] = u_p
    residual_force = rnea(model, q, v, acc, fext)[unknown]
    residual_force[d:] -= tau_p[np.argsort(cols)] if cols else 0.0
    # (Hᵀ 𝕄_uu H) z = −Hᵀ (𝕄 u̇_p + m r̈_a + h_u − τ_u)
    Mr = H.T @ M[np.ix_(unknown, unknown)] @ H
    z = np.linalg.solve(Mr, -H.T @ residual_force) if H.shape[1] else np.zeros(0)
    acc[unknown] = u_p + H @ z
    return ReducedDynamics(acc[:d].copy(), H, Mr, float(np.max(np.abs(J @ v))) if J.size else 0.0, acc[d:].copy())


__all__ = ["ReducedDynamics", "reduced_dynamics"]
