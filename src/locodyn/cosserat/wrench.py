"""The internal wrench of a soft rod from the Newton–Euler balance of its distal part.

The material stress Σ(ξ − ξ₀) of a GVS rod is zero in the components the rod locks (an
inextensible, unshearable rod still carries an axial and a shear force). The *internal wrench*
Λ(X) = (N, C) (N, N m, section frame of X) — the wrench the part beyond X exerts on the part
before it, all six components — follows instead from the balance of the distal part [X, L]: it
receives the external load density f̄ (gravity with buoyancy, …), the tip loads and −Λ(X) from
the proximal part, so that

    Λ(X) = Ad*_{g(X)⁻¹} [ ∫_X^L Ad*_{g(s)} (f̄ − (𝓜η̇ − ad_ηᵀ𝓜η))(s) ds + Ad*_{g(L)} f_L ]

with Ad*_g f = (R F, p × R F + R τ) a section-frame wrench carried to the world frame about its
origin (:func:`locodyn.lie.se3.force_to_parent`) and f_L the tip wrench in the tip frame (the
tip loads minus the tip body's inertial wrench). Internal actuation (tendons, muscles) does not
enter: a cut at X cuts the tendons too, so Λ is the *total* section wrench, material + actuation
(in the free components Λ ≈ stress + actuation, to the GVS discretisation error).

The quadrature: the integrand W(s) = Ad*_{g(s)} f(s) is known at the grid's four nodes of each
interval (its ends and its two Gauss points, :class:`~locodyn.cosserat.grid.GVSGrid`); its cubic
interpolant on each interval is integrated exactly. Over a whole interval that is the model's own
2-point Gauss (mass) rule, the end values getting weight 0 (Gauss's rule integrates the cubic
interpolant exactly); from an interior node to the interval's end it is a 4th-order rule.
"""

from __future__ import annotations

import math

import numpy as np

from locodyn.lie.se3 import force_to_parent, inverse

_G = 0.5 - math.sqrt(3.0) / 6.0  # the first 2-point Gauss node on [0, 1]


def _partial_weights():
    """(3, 4): ∫_{t_m}^1 ℓ_j(t) dt for the Lagrange basis ℓ_j on t = (0, g, 1 − g, 1), m = 0, 1,
    2 (the rows: from each of an interval's first three nodes to its end, per unit length)."""
    t = np.array([0.0, _G, 1.0 - _G, 1.0])
    out = np.empty((3, 4))
    for j in range(4):
        c = np.zeros(4)
        c[j] = 1.0
        P = np.polynomial.Polynomial.fit(t, c, 3, domain=[0.0, 1.0], window=[0.0, 1.0])
        I = P.integ()
        for m in range(3):
            out[m, j] = I(1.0) - I(t[m])
    return out


_WEIGHTS = _partial_weights()


def distal_wrench(grid, R, p, density, tip):
    """Λ(X) (S+1, 6) at the grid nodes from the balance of the distal part [X, L].

    Args:
        grid: the :class:`~locodyn.cosserat.grid.GVSGrid` (its ``X``: nodes 3i, 3i+1, 3i+2 of
            interval i are its start and its two Gauss points).
        R, p: (S+1, 3, 3), (S+1, 3) the sections' poses (world, or the head frame of a free rod:
            Λ is in the section frames either way).
        density: (S+1, 6) the net wrench density f̄ − (𝓜η̇ − ad_ηᵀ𝓜η) at the nodes, section
            frames (N/m, N m/m).
        tip: (6,) the net wrench on the tip section, tip frame (N, N m).

    Returns:
        (S+1, 6) Λ = (N, C) (N, N m), section frames; Λ(L) = ``tip``.
    """
    S1 = grid.X.shape[0]
    n_int = grid.intervals
    H = grid.rod.length / n_int
    # W(s) = Ad*_{g(s)} f(s): the densities in the world frame, about its origin
    W = np.empty((S1, 6))
    for k in range(S1):
        W[k] = force_to_parent(R[k], p[k], np.ascontiguousarray(density[k]))
    # ∫ over interval i (the cubic interpolant's exact integral = the 2-point Gauss rule),
    # ∫_{X_{3i+m}}^{X_{3i+3}} W ds = H Σ_j w_{mj} W_{3i+j}
    blocks = np.stack([W[3 * i:3 * i + 4] for i in range(n_int)])  # (intervals, 4, 6)
    partial = H * np.einsum("mj,ijc->imc", _WEIGHTS, blocks)  # (intervals, 3, 6)
    # ∫_X^L W = the partial integral to the interval's end + the whole intervals beyond
    whole = partial[:, 0]
    beyond = np.concatenate([np.cumsum(whole[::-1], axis=0)[::-1][1:], np.zeros((1, 6))])
    total = np.empty((S1, 6))
    total[:-1] = (partial + beyond[:, None, :]).reshape(-1, 6)
    total[-1] = 0.0
    # + Ad*_{g(L)} f_L, then Λ(X) = Ad*_{g(X)⁻¹} (…)
    total += force_to_parent(R[-1], p[-1], np.ascontiguousarray(tip, dtype=np.float64))
    out = np.empty((S1, 6))
    for k in range(S1):
        Ri, pi = inverse(R[k], p[k])
        out[k] = force_to_parent(Ri, pi, total[k])
    return out


def static_density(grid, R, gravity):
    """f̄ (S+1, 6) of a soft rod at rest: the net weight (ρ − ρ_f) A (Rᵀg, 0) per unit length
    (N/m), section frames, at every node (the densities of which ``grid.Mg`` is the weighted
    sample at the Gauss nodes)."""
    M = grid.rod.mass_density(grid.X)
    if grid.buoyancy is not None:
        area = np.asarray(grid.rod.section.area(grid.X), dtype=np.float64)
        for i in range(3):
            M[:, i, i] -= grid.buoyancy * area
    a = np.zeros((grid.X.shape[0], 6))
    # (Rᵀ g, 0) in each section frame
    a[:, :3] = np.einsum("kji,j->ki", R, gravity)
    return np.einsum("kij,kj->ki", M, a)


def static_tip(grid, R, tip_world, tip_body, gravity):
    """The tip's net static wrench (6,) in the tip frame: the dead load (R_Lᵀ F, R_Lᵀ τ), the
    follower wrench and a tip body's weight M_b (R_Lᵀ g, 0) (as in :func:`gvs.assemble`)."""
    RL = R[-1]
    out = np.concatenate([RL.T @ tip_world[:3], RL.T @ tip_world[3:]]) + tip_body
    if grid.tip_body is not None:
        out += grid.tip_body.spatial_inertia() @ np.concatenate([RL.T @ gravity, np.zeros(3)])
    return out


__all__ = ["distal_wrench", "static_density", "static_tip"]
