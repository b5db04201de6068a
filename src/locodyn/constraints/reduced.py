"""Reduced locomotion dynamics in ker A: the base motion under constraints with the gait imposed.

The reference talk ("projection of the unconstrained dynamics in Ker(A)"): the constraints
A η + B ṙ = 0 are solved by η = H(r) η_r + J(r) ṙ, J = −A⁺B, H spanning ker A; the Poincaré
equations of the base, 𝕄 η̇ + m r̈ + h_b = Aᵀλ (the base rows of M v̇ + h = J_cᵀλ, with
h_b = the base rows of rnea(q, v, 0, fext)), projected on ker A (Hᵀ Aᵀ = 0) lose the multipliers:

    η̇ = η̇_p + H z,   η̇_p = −A⁺ (B r̈ + J̇_c v)            (the acceleration form of the constraints)
    (Hᵀ 𝕄 H) z = −Hᵀ (𝕄 η̇_p + m r̈ + h_b)                 (𝕄_r η̇_r = F_r)

It covers the talk's three sub-cases: pure kinematic (rank A = dim G: H is empty, the wheeled
snake), mixed (the snakeboard), pure dynamic (no constraint: H = 1, the free locomotion dynamics).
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


class ReducedDynamics(NamedTuple):
    """The base acceleration of the reduced dynamics at one state.

    Attributes:
        base_acc: η̇ (nv_base,) in the base frame.
        H: (nv_base, k) orthonormal basis of ker A (k = 0: pure kinematic).
        reduced_inertia: 𝕄_r = Hᵀ 𝕄 H (k, k).
        constraint_residual: max |A η + B ṙ| at the state (its admissibility).
    """

    base_acc: np.ndarray
    H: np.ndarray
    reduced_inertia: np.ndarray
    constraint_residual: float


def reduced_dynamics(model, constraints, q, v, joint_acc, fext=None) -> ReducedDynamics:
    """η̇ of a free or planar base under ``constraints`` with every joint's motion imposed.

    Args:
        model: a Model with a free or planar base.
        constraints: a constraint or a sequence of them (rows on the base and joints).
        q: configuration (nq,). v: velocity (nv,) satisfying J_c v = 0.
        joint_acc: r̈ (nv − nv_base,) of every joint (rad/s², m/s²), in joint order.
        fext: optional external wrenches (nb, 6), body frame at the body origin.

    Returns:
        :class:`ReducedDynamics` (base_acc, H, reduced_inertia, constraint_residual).
    """
    if model.base == "fixed":
        raise ValueError(f"reduced_dynamics: model {model.name!r} has a fixed base: nothing to reduce")
    d = model.nv_base
    rdd = np.asarray(joint_acc, dtype=np.float64)
    if rdd.shape != (model.nv - d,):
        raise ValueError(f"joint_acc: expected shape ({model.nv - d},), found {rdd.shape}")
    J, Jdv = constraint_jacobian(model, constraints, q, v)
    v = np.asarray(v, dtype=np.float64)
    A, B = J[:, :d], J[:, d:]
    # A = U Σ Vᵀ: A⁺ = V Σ⁻¹ Uᵀ on the rank, ker A = the remaining columns of V
    if A.shape[0]:
        U, sigma, Vt = np.linalg.svd(A, full_matrices=True)
        rank = int(np.sum(sigma > RANK_TOL * sigma.max())) if sigma.max() > 0 else 0
    else:
        U, sigma, Vt, rank = np.zeros((0, 0)), np.zeros(0), np.eye(d), 0
    H = Vt[rank:].T
    # η̇_p = −A⁺ (B r̈ + J̇_c v)
    eta_p = -(Vt[:rank].T / sigma[:rank]) @ (U[:, :rank].T @ (B @ rdd + Jdv)) if rank else np.zeros(d)
    M = crba(model, q)
    acc = np.zeros(model.nv)
    acc[d:] = rdd
    # 𝕄 η̇_p + m r̈ + h_b: the base rows of rnea(q, v, (η̇_p, r̈), fext)
    acc[:d] = eta_p
    residual_force = rnea(model, q, v, acc, fext)[:d]
    # (Hᵀ 𝕄 H) z = −Hᵀ (𝕄 η̇_p + m r̈ + h_b)
    Mr = H.T @ M[:d, :d] @ H
    z = np.linalg.solve(Mr, -H.T @ residual_force) if H.shape[1] else np.zeros(0)
    return ReducedDynamics(eta_p + H @ z, H, Mr, float(np.max(np.abs(J @ v))) if J.size else 0.0)


__all__ = ["ReducedDynamics", "reduced_dynamics"]
