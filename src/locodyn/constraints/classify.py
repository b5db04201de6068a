"""Rank classes of A(r) η + B(r) ṙ = 0 (the reference talk, "second case: contacts as ideal
kinematic constraints"; Boyer & Ali, TRO 2011).

With A (m, d) the base columns of J_c and d = dim G (6 on SE(3), 3 on SE(2)):

* ``fully`` constrained, rank A = d: η = −𝒜(r) ṙ, 𝒜 = A⁺ B (the kinematic connection), and every
  ṙ is admissible;
* ``over`` constrained, rank A = d and the rows of A that depend on the others carry conditions on
  ṙ: C ṙ = 0 with C = Nᵀ B, N an orthonormal basis of the left kernel of A (the compatibility
  conditions, the talk's partition (2));
* ``under`` constrained, rank A < d: η = H η_r − A⁺ B ṙ with H (d, d − rank A) spanning ker A, the
  net motions with the shape locked (η_r needs the dynamics).

A configuration is *singular* when rank A there is below the generic rank (the largest rank found
at the configuration and at ``GENERIC_SAMPLES`` random joint configurations, base kept): for the
three-link wheeled snake, where the three axle lines meet in one point.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from locodyn.constraints.rows import constraint_jacobian

#: a singular value σ of A counts towards its rank when σ > RANK_TOL · σ_max
RANK_TOL = 1e-9
#: random joint configurations (fixed seed) sampled for the generic rank of A
GENERIC_SAMPLES = 8
#: seed of those samples: classify is deterministic
GENERIC_SEED = 20111


def _rank(sigma, scale=None) -> int:
    if sigma.size == 0:
        return 0
    top = sigma.max() if scale is None else scale
    return int(np.sum(sigma > RANK_TOL * top)) if top > 0.0 else 0


@dataclass(frozen=True)
class Classification:
    """The rank class of the constraints at one configuration.

    Attributes:
        kind: ``"fully"``, ``"over"`` or ``"under"`` (module docstring).
        rank: rank of A at q. dim: dim G (6, 3, or 0 for a fixed base).
        generic_rank: rank of A away from singular configurations.
        singular: rank < generic_rank (a rank drop at q).
        sigma: singular values of A (min(m, dim),), largest first.
        rows: m, the number of constraint rows; independent_rows: rank of J_c.
        H: (dim, dim − rank) orthonormal basis of ker A (base twists allowed with ṙ = 0).
        shape_map: −A⁺ B (dim, nv − dim): η = H η_r + shape_map ṙ solves the constraints
            (η = −𝒜 ṙ when fully constrained).
        compatibility: C (k, nv − dim), orthonormal rows: the admissible shape rates satisfy
            C ṙ = 0 (k = 0 when every ṙ is admissible).
    """

    kind: str
    rank: int
    dim: int
    generic_rank: int
    singular: bool
    sigma: np.ndarray
    rows: int
    independent_rows: int
    H: np.ndarray
    shape_map: np.ndarray
    compatibility: np.ndarray


def _base_rank(model, constraints, q) -> int:
    J, _ = constraint_jacobian(model, constraints, q)
    return _rank(np.linalg.svd(J[:, :model.nv_base], compute_uv=False))


def classify(model, constraints, q) -> Classification:
    """Classify the constraints at configuration q (nq,) by the rank of A against dim G.

    Args:
        model: the Model. constraints: a constraint or a sequence of them.
        q: configuration (nq,).

    Returns:
        :class:`Classification` (kind, rank, generic rank and singularity, ker A basis H,
        shape map −A⁺B, compatibility conditions C), with rank decisions at RANK_TOL.
    """
    J, _ = constraint_jacobian(model, constraints, q)
    d = model.nv_base
    A, B = J[:, :d], J[:, d:]
    m = J.shape[0]
    # A = U Σ Vᵀ: rank, ker A = span of the last columns of V, left kernel = last columns of U
    U, sigma, Vt = np.linalg.svd(A, full_matrices=True) if m and d else (np.eye(m), np.zeros(0), np.eye(d))
    rank = _rank(sigma)
    H = Vt[rank:].T.copy()
    # η = −A⁺ B ṙ, A⁺ = V Σ⁻¹ Uᵀ on the rank columns
    shape_map = -(Vt[:rank].T / sigma[:rank]) @ (U[:, :rank].T @ B)
    # C = Nᵀ B, N the left kernel of A: the row space of Nᵀ B, orthonormal
    NB = U[:, rank:].T @ B
    if NB.size:
        _, s_nb, Vt_nb = np.linalg.svd(NB, full_matrices=False)
        scale = max(s_nb.max(), np.abs(B).max(), np.abs(A).max() if A.size else 0.0)
        compatibility = Vt_nb[:_rank(s_nb, scale)].copy()
    else:
        compatibility = np.zeros((0, B.shape[1]))
    generic = rank
    if model.nv > d and d > 0:
        rng = np.random.default_rng(GENERIC_SEED)
        for _ in range(GENERIC_SAMPLES):
            qs = model.random_configuration(rng)
            qs[:model.nq_base] = q[:model.nq_base]
            generic = max(generic, _base_rank(model, constraints, qs))
    if rank < d:
        kind = "under"
    elif compatibility.shape[0] > 0:
        kind = "over"
    else:
        kind = "fully"
    independent = _rank(np.linalg.svd(J, compute_uv=False)) if J.size else 0
    return Classification(kind, rank, d, generic, rank < generic, sigma, m, independent, H, shape_map, compatibility)


__all__ = ["Classification", "GENERIC_SAMPLES", "RANK_TOL", "classify"]
