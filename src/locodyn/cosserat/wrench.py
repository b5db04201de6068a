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

Statics (:func:`~locodyn.cosserat.statics.equilibrium`): f̄ the net weight (ρ − ρ_f) A (Rᵀg, 0),
f_L the dead tip load, the follower wrench and a tip body's weight. Dynamics
(:func:`record_wrenches`, for :func:`~locodyn.cosserat.dynamics.simulate_soft`): with the inertial
density from η̇ = J q̈ + J̇q̇ at the recorded accelerations (𝓜 + 𝓐 with an added mass), f_L also
with Lighthill's tail force and minus the tip body's inertial wrench; f̄ also with the
environment's densities (:func:`~locodyn.cosserat.contact.load_densities`, the residual's own
per-section kernels): the RFT and quadratic drags (−c_t V_x, −c_n V_⊥; −c |V| V, from the
section's twist), the ground's penalty and regularised friction at the centreline (from the
section's world pose and velocity: a force, no torque, as in the residual) and its velocity
damping −ν ρA η, evaluated at every node — the ends of the intervals too, where the residual's
quadrature (weight 0) never evaluates them.

The quadrature: the integrand W(s) = Ad*_{g(s)} f(s) is known at the grid's four nodes of each
interval (its ends and its two Gauss points, :class:`~locodyn.cosserat.grid.GVSGrid`); its cubic
interpolant on each interval is integrated exactly. Over a whole interval that is the model's own
2-point Gauss (mass) rule, the end values getting weight 0 (Gauss's rule integrates the cubic
interpolant exactly); from an interior node to the interval's end it is a 4th-order rule.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from locodyn.cosserat import gvs
from locodyn.cosserat.contact import P_ON, P_RFT, PARAMS, load_densities
from locodyn.cosserat.tail import T_ON, tail_wrench
from locodyn.lie.se3 import cross_force, force_to_parent, inverse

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
    out = np.empty((grid.X.shape[0], 6))
    _distal(np.ascontiguousarray(R, dtype=np.float64), np.ascontiguousarray(p, dtype=np.float64),
            np.ascontiguousarray(density, dtype=np.float64),
            np.ascontiguousarray(tip, dtype=np.float64), _WEIGHTS,
            grid.rod.length / grid.intervals, out)
    return out


@njit(cache=True)
def _distal(R, p, f, tip, weights, H, out):
    """out (S+1, 6) ← Λ from the densities f (S+1, 6) and the tip wrench (6,) (section frames),
    the poses R, p, the partial weights (3, 4) of the interval's cubic and its length H (m)."""
    S1 = R.shape[0]
    n_int = (S1 - 1) // 3
    # W(s) = Ad*_{g(s)} f(s): the densities in the world frame, about its origin
    W = np.empty((S1, 6))
    for k in range(S1):
        W[k] = force_to_parent(R[k], p[k], f[k])
    # + Ad*_{g(L)} f_L: ∫_X^L W ds accumulates onto the tip's world wrench, from X = L back
    total = np.zeros(6)
    total += force_to_parent(R[-1], p[-1], tip)
    acc = np.empty(6)
    for k in range(6):
        acc[k] = total[k]
    Ri, pi = inverse(R[S1 - 1], p[S1 - 1])
    out[S1 - 1] = force_to_parent(Ri, pi, acc)
    for i in range(n_int - 1, -1, -1):
        # ∫_{X_{3i+m}}^{X_{3i+3}} W ds = H Σ_j w_{mj} W_{3i+j} (the cubic on the interval's four
        # nodes; m = 0: the 2-point Gauss rule), + everything beyond X_{3i+3}
        for m in range(2, -1, -1):
            for c in range(6):
                s = 0.0
                for j in range(4):
                    s += weights[m, j] * W[3 * i + j, c]
                acc[c] = total[c] + H * s
            # Λ(X) = Ad*_{g(X)⁻¹} (…)
            Ri, pi = inverse(R[3 * i + m], p[3 * i + m])
            out[3 * i + m] = force_to_parent(Ri, pi, acc)
        for c in range(6):
            total[c] = acc[c]


@njit(cache=True)
def _records(q, v, acc, h, Phi_m, xi0_m, free, inertia, weight, Mb, gravity, tip_world,
             tip_body, tail, weights, H, head_R, head_p, params, line, radius, quad, out):
    """out (N, S+1, 6) ← Λ at each record i: q, v, acc (N, n), gravity (N, 3) and tip_world
    (N, 6) per record (a free rod's in its head frame), inertia and weight (S+1, 6, 6) the
    inertia (𝓜 + 𝓐) and net weight densities at the nodes, Mb (6, 6) the tip body's spatial
    inertia (zeros: none), tip_body (6,) the follower tip wrench, tail (on, m₁, m₂); the
    environment's densities (:func:`~locodyn.cosserat.contact.load_densities`) from params,
    line, radius (S+1,) and quad (S+1, 3) or (0, 3) of the ground and the drags, at the head's
    world pose head_R (N, 3, 3), head_p (N, 3) of each record (I, 0 for a clamped rod)."""
    S1 = inertia.shape[0]
    n = q.shape[1]
    R, p = np.empty((S1, 3, 3)), np.empty((S1, 3))
    J, eta, etadot = np.empty((S1, 6, n)), np.empty((S1, 6)), np.empty((S1, 6))
    f = np.empty((S1, 6))
    env = params[P_ON] != 0.0 or params[P_RFT] != 0.0 or quad.shape[0] > 0
    fe = np.empty((S1, 6))
    a = np.zeros(6)
    tip = np.empty(6)
    ft = np.zeros(6)
    for i in range(q.shape[0]):
        # η = J q̇ and J̇q̇ (the kernel's η̇ at q̈ = 0)
        gvs.forward(q[i], v[i], h, Phi_m, xi0_m, R, p, J, eta, etadot, free)
        for k in range(S1):
            # η̇ = J q̈ + J̇ q̇
            ed = etadot[k] + J[k] @ acc[i]
            etadot[k] = ed
            # f̄ − (𝓜η̇ − ad_ηᵀ𝓜η): the net weight 𝓜_w (Rᵀg, 0), −ad_ηᵀ h = ad*_η h
            a[:3] = R[k].T @ gravity[i]
            f[k] = weight[k] @ a - (inertia[k] @ ed + cross_force(eta[k], inertia[k] @ eta[k]))
        if env:
            # + f̄_env: the ground, damping and drags at every node, from its world pose and twist
            load_densities(head_R[i], head_p[i], R, p, eta, line, radius, params, quad, fe)
            f += fe
        RL = R[S1 - 1]
        # the tip: (R_Lᵀ F, R_Lᵀ τ) + W_tip + M_b (R_Lᵀ g, 0) − (M_b η̇_L − ad_ηᵀ M_b η_L)
        a[:3] = RL.T @ gravity[i]
        tip[:3] = RL.T @ tip_world[i, :3]
        tip[3:] = RL.T @ tip_world[i, 3:]
        tip += tip_body + Mb @ a - (Mb @ etadot[S1 - 1]
                                    + cross_force(eta[S1 - 1], Mb @ eta[S1 - 1]))
        if tail[T_ON] != 0.0:
            # + Lighthill's force on the tail section, from its velocity (section frame)
            tail_wrench(eta[S1 - 1, :3].copy(), tail, ft)
            tip += ft
        _distal(R, p, f, tip, weights, H, out[i])


def weight_density(grid):
    """(S+1, 6, 6) the net weight inertia density at the nodes: 𝓜(X) with the linear block
    (ρ − ρ_f) A (the densities of which ``grid.Mg`` is the weighted sample; no tip body)."""
    M = grid.rod.mass_density(grid.X)
    if grid.buoyancy is not None:
        area = np.asarray(grid.rod.section.area(grid.X), dtype=np.float64)
        for i in range(3):
            M[:, i, i] -= grid.buoyancy * area
    return M


def record_wrenches(grid, out_q, out_v, out_acc, inertia, gravity, tip_world, tip_body, tail,
                    head_R=None, head_p=None, loads=None):
    """Λ (N, S+1, 6) at each record of a run of
    :func:`~locodyn.cosserat.dynamics.simulate_soft`, from the balance of the distal part with
    its inertial wrench.

    Args:
        grid: the run's :class:`~locodyn.cosserat.grid.GVSGrid` (clamped or free).
        out_q, out_v, out_acc: (N, n) the recorded coordinates, rates and accelerations (a free
            grid: (0₆, q), (η₀, q̇), (η̇₀, q̈), the head's twist and acceleration in the head
            frame).
        inertia: (S+1, 6, 6) the inertia density 𝓜 (+ an added mass 𝓐) at the nodes, not
            weighted (kg/m, kg m, kg m²/m); a tip body is the grid's.
        gravity: (3,) world gravity (m/s²); tip_world (6,) the dead tip load (F, τ), world frame
            (N, N m); tip_body (6,) the follower tip wrench, tip frame.
        tail: (on, m₁, m₂) of :func:`~locodyn.cosserat.tail.tail_array` (Lighthill's force).
        head_R, head_p: (N, 3, 3), (N, 3) a free rod's head poses in the world (its gravity and
            dead tip load are turned into the head frame, as its residual does; the ground
            acts at the sections' world poses); None for a clamped rod (head_p None: 0).
        loads: (params (PARAMS,), ρA (S+1,), r (S+1,), quad (S+1, 3) or (0, 3)) of
            :func:`~locodyn.cosserat.contact.ground_arrays` and
            :func:`~locodyn.cosserat.contact.quadratic_arrays`: the ground, its velocity
            damping and the drags (RFT, quadratic), their densities f̄ evaluated at every node
            from its pose and twist; None: none.

    Returns:
        (N, S+1, 6) Λ = (N, C) (N, N m), section frames.
    """
    N = out_q.shape[0]
    g = np.broadcast_to(np.asarray(gravity, dtype=np.float64), (N, 3)).copy()
    tw = np.broadcast_to(np.asarray(tip_world, dtype=np.float64), (N, 6)).copy()
    if head_R is not None:
        # the head frame's gravity and dead tip load, R₀ᵀ g, (R₀ᵀ F, R₀ᵀ τ)
        g = np.einsum("nji,nj->ni", head_R, g)
        tw = np.concatenate([np.einsum("nji,nj->ni", head_R, tw[:, :3]),
                             np.einsum("nji,nj->ni", head_R, tw[:, 3:])], axis=1)
    hR = np.broadcast_to(np.eye(3), (N, 3, 3)) if head_R is None else head_R
    hp = np.zeros((N, 3)) if head_p is None else head_p
    S1 = grid.X.shape[0]
    if loads is None:
        loads = (np.zeros(PARAMS), np.zeros(S1), np.zeros(S1), np.zeros((0, 3)))
    params, line, radius, quad = (np.ascontiguousarray(x, dtype=np.float64) for x in loads)
    Mb = np.zeros((6, 6)) if grid.tip_body is None else grid.tip_body.spatial_inertia()
    out = np.empty((N, S1, 6))
    _records(np.ascontiguousarray(out_q), np.ascontiguousarray(out_v),
             np.ascontiguousarray(out_acc), grid.h, grid.Phi_m, grid.xi0_m, grid.free,
             np.ascontiguousarray(inertia), weight_density(grid), Mb, g, tw,
             np.asarray(tip_body, dtype=np.float64), np.asarray(tail, dtype=np.float64),
             _WEIGHTS, grid.rod.length / grid.intervals,
             np.ascontiguousarray(hR, dtype=np.float64), np.ascontiguousarray(hp, dtype=np.float64),
             params, line, radius, quad, out)
    return out


def static_density(grid, R, gravity):
    """f̄ (S+1, 6) of a soft rod at rest: the net weight (ρ − ρ_f) A (Rᵀg, 0) per unit length
    (N/m), section frames, at every node."""
    a = np.zeros((grid.X.shape[0], 6))
    # (Rᵀ g, 0) in each section frame
    a[:, :3] = np.einsum("kji,j->ki", R, gravity)
    return np.einsum("kij,kj->ki", weight_density(grid), a)


def static_tip(grid, R, tip_world, tip_body, gravity):
    """The tip's net static wrench (6,) in the tip frame: the dead load (R_Lᵀ F, R_Lᵀ τ), the
    follower wrench and a tip body's weight M_b (R_Lᵀ g, 0) (as in :func:`gvs.assemble`)."""
    RL = R[-1]
    out = np.concatenate([RL.T @ tip_world[:3], RL.T @ tip_world[3:]]) + tip_body
    if grid.tip_body is not None:
        out += grid.tip_body.spatial_inertia() @ np.concatenate([RL.T @ gravity, np.zeros(3)])
    return out


__all__ = ["distal_wrench", "record_wrenches", "static_density", "static_tip",
           "weight_density"]
