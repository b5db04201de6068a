"""The internal wrench Λ(X) of a soft rod (all six components) from its distal part's balance.

Oracles: the free-body diagram of a cantilever under a tip force F and couple M (world frame),
Λ_world(X) = (F, M + (p_L − p(X)) × F), exact up to the solver's residual; with the rod's weight
w = ρ A g per unit length, Λ_world(X) = (F + w (L − X), M + (p_L − p) × F + ∫_X^L (p(s) − p) × w ds)
on a centreline rebuilt from the solution's strain by scipy's ODE solver and integrated by
scipy's adaptive quadrature (independent of the GVS kernels); in the free components Λ equals
the material stress Σ(ξ − ξ₀) to the GVS discretisation error: K q = Q is the Galerkin projection
∫ Φᵀ (Σ(ξ − ξ₀) − Λ) dX = 0, so the stress is Λ's (Σ-weighted L²) projection on the modes and the
gap falls as the Legendre truncation of a smooth field does (geometrically in the degree); a
tendon is internal (the section wrench is material + tendon). In dynamics: the clamp's Λ(0, t)
against the momentum rate of the whole rod, dμ/dt = weights − Λ(0) (μ by central differences);
a free rod's head carries nothing, Λ(0, t) = 0, in void and in water with every covered load.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import quad_vec, solve_ivp

from locodyn.cosserat import Elliptic, Legendre, Rod, section_added_mass
from locodyn.cosserat import gvs
from locodyn.cosserat.actuation import Tendon
from locodyn.cosserat.dynamics import NEWTON_TOL, simulate_soft
from locodyn.cosserat.grid import GVSGrid, TipBody
from locodyn.cosserat.statics import equilibrium
from locodyn.lie import so3
from locodyn.lie.se3 import force_to_parent

#: free-body diagram, tip loads only: exact up to Newton's residual (observed 9.2e-16 relative)
FREE_BODY_RTOL = 1e-10
#: with the weight, against the scipy centreline and quadrature (observed force 3.0e-15, couple
#: 8.2e-9 relative: the couple's lever arms carry the 4th-order Magnus error of the positions,
#: 1.6e-8 m at the tip, h = L/16)
WEIGHT_FORCE_RTOL = 1e-12
WEIGHT_COUPLE_RTOL = 1e-7
#: bending: the gap Λ − stress relative to max |stress| at Legendre(6) on 16 intervals (observed
#: 1.1e-2, 5.2e-3, 1.7e-3, 4.6e-4, 1.1e-4 at degrees 2 … 6: a factor 3.2 a degree, geometric);
#: the truncation of a smooth, non-polynomial moment field (the rod sags 0.42 L), the bound
#: ~3× the observed
BENDING_GAP_TOL = 3e-4
#: all six free at Legendre(6): each component's gap relative to its max |stress| (observed
#: ≤ 9.4e-4, stretch; from 2.9e-1 … 9.6e-3 at degree 2)
ALL_FREE_GAP_TOL = 2e-3
#: the gap must fall at least this much from degree 2 to 6 (observed 100× bending; 307, 76, 54,
#: 141, 100, 734× for the six free components): a gap that does not converge fails
GAP_DROP = 20.0

#: a tendon against a tip force (Legendre(4), stretch and two bendings free): stress +
#: actuation against Λ, relative to the larger of the two per component (observed ≤ 2.0e-4: the
#: truncation at degree 4, as in the bending test)
TENDON_GAP_TOL = 1e-3
#: a clamped rod released under gravity: the clamp's Λ(0, t) against the momentum rate
#: dμ/dt = external wrench − Λ(0) (central differences of μ, one-sided 2nd order at t = 0),
#: relative to max |Λ(0)|: both the generalised-α accelerations and the differences are
#: second-order in dt (observed 1.0e-4 at 1 ms, 2.6e-5 at 0.5 ms: ratio 3.94)
CLAMP_MOMENTUM_RTOL = 3e-4
CLAMP_ORDER = (3.5, 4.5)
#: a free rod in void: Λ(0, t) = −(the head rows of the residual), which Newton zeroes to
#: NEWTON_TOL × the scale of its terms (observed 4.8e-10 of max |Λ| = 0.13 N)
FREE_HEAD_RTOL = 100.0 * NEWTON_TOL
#: the same in water (added mass, buoyancy, Lighthill, a tip body and force, tumbling): Newton's
#: relative tolerance scales all the residual's terms, the fluid's inertia among them; observed
#: 4.5e-8, and with NEWTON_TOL lowered to 1e-12, 1e-13 it falls as 6.0e-10, 7.1e-11 (0.1 s
#: runs, 3.2e-8 at 1e-10): Newton's tolerance, no modelling gap
FREE_HEAD_WATER_RTOL = 2000.0 * NEWTON_TOL

L = 1.0
G = np.array([0.0, 0.0, -9.81])
F_TIP = np.array([0.0, 0.002, -0.01])
M_TIP = np.array([0.001, 0.0005, 0.0])
ALL = ("stretch", "shear_y", "shear_z", "torsion", "bend_y", "bend_z")


def _rod(degree, modes=("bend_y", "bend_z"), young=1e8):
    return Rod(L, radius=0.01, density=1000.0, young=young, poisson=0.5,
               modes={c: Legendre(degree) for c in modes})


def _world(eq):
    """Λ in the world frame: (R N, R C) (k, 3) × 2."""
    W = eq.internal_wrench
    return (np.einsum("kij,kj->ki", eq.rotations, W[:, :3]),
            np.einsum("kij,kj->ki", eq.rotations, W[:, 3:]))


def test_free_body_diagram_tip_loads():
    # a soft rod (α = |F| L²/EI = 1.3): the section turns, the locked axial force is large
    eq = equilibrium(_rod(4, young=1e6), tip_force=F_TIP, tip_torque=M_TIP, intervals=8)
    assert eq.internal_wrench.shape == (eq.X.shape[0], 6)
    N, C = _world(eq)
    C_ref = M_TIP + np.cross(eq.tip_position - eq.positions, F_TIP)
    scale = np.linalg.norm(M_TIP) + L * np.linalg.norm(F_TIP)
    assert np.abs(N - F_TIP).max() <= FREE_BODY_RTOL * np.linalg.norm(F_TIP)
    assert np.abs(C - C_ref).max() <= FREE_BODY_RTOL * scale
    # the locked components carry a reaction the material stress does not report
    assert np.abs(eq.stress[:, :4]).max() == 0.0
    assert np.abs(eq.internal_wrench[:, 0]).max() > 0.3 * np.linalg.norm(F_TIP)
    assert np.abs(eq.internal_wrench[:, 3]).max() > 0.1 * np.linalg.norm(M_TIP)


def _centreline(rod, q):
    """The centreline rebuilt from ξ(X) = ξ₀ + Φ(X) q by scipy's RK45 (dense output)."""

    def rhs(X, y):
        R = y[3:].reshape(3, 3)
        xi = rod.reference_strain(np.array([X]))[0] + rod.basis.evaluate(np.array([X]), L)[0] @ q
        return np.concatenate([R @ xi[:3], (R @ so3.hat(xi[3:])).reshape(-1)])

    y0 = np.concatenate([np.zeros(3), np.eye(3).reshape(-1)])
    sol = solve_ivp(rhs, (0.0, L), y0, rtol=1e-12, atol=1e-14, dense_output=True)
    return lambda X: sol.sol(X)[:3]


def test_self_weight():
    rod = _rod(4)
    eq = equilibrium(rod, tip_force=F_TIP, tip_torque=M_TIP, gravity=G, intervals=16)
    N, C = _world(eq)
    w = 1000.0 * np.pi * 0.01 ** 2 * G  # ρ A g (N/m)
    p = _centreline(rod, eq.q)
    assert np.abs(p(L) - eq.tip_position).max() < 1e-7 * L  # the same shape (Magnus: 1.6e-8)
    N_ref = F_TIP + w * (L - eq.X)[:, None]
    C_ref = np.empty_like(C)
    for j, X in enumerate(eq.X):
        pj = p(X)
        arm = quad_vec(lambda s: np.cross(p(s) - pj, w), X, L, epsabs=1e-14, epsrel=1e-12)[0] \
            if X < L else np.zeros(3)
        C_ref[j] = M_TIP + np.cross(p(L) - pj, F_TIP) + arm
    scale_N = np.abs(N_ref).max()
    scale_C = np.abs(C_ref).max()
    assert np.abs(N - N_ref).max() <= WEIGHT_FORCE_RTOL * scale_N
    assert np.abs(C - C_ref).max() <= WEIGHT_COUPLE_RTOL * scale_C


def _gaps(modes, components):
    out = []
    for d in (2, 3, 4, 5, 6):
        eq = equilibrium(_rod(d, modes), tip_force=F_TIP, tip_torque=M_TIP, gravity=G,
                         intervals=16)
        W, s = eq.internal_wrench[:, components], eq.stress[:, components]
        out.append(np.abs(W - s).max(axis=0) / np.abs(s).max(axis=0))
    return np.array(out)


def test_bending_matches_stress():
    gap = _gaps(("bend_y", "bend_z"), [4, 5]).max(axis=1)
    assert gap[-1] <= BENDING_GAP_TOL
    assert gap[0] >= GAP_DROP * gap[-1]
    assert np.all(gap[2:] < gap[:-2])  # falls over every two degrees


def test_all_six_free_match_stress():
    gap = _gaps(ALL, list(range(6)))
    assert np.all(gap[-1] <= ALL_FREE_GAP_TOL)
    assert np.all(gap[0] >= GAP_DROP * gap[-1])



def test_tendon_is_internal():
    # a tendon pulled against a tip force: Λ is still the free-body diagram of the tip force (the
    # tendon is cut with the section), and in the free components stress + actuation ≈ Λ
    rod = _rod(4, ("stretch", "bend_y", "bend_z"), young=1e6)
    tendon = Tendon((0.004, 0.003), 0.05)
    eq = equilibrium(rod, tip_force=F_TIP, tip_torque=M_TIP, actuators=[tendon], intervals=8)
    N, C = _world(eq)
    C_ref = M_TIP + np.cross(eq.tip_position - eq.positions, F_TIP)
    scale = np.linalg.norm(M_TIP) + L * np.linalg.norm(F_TIP)
    assert np.abs(N - F_TIP).max() <= FREE_BODY_RTOL * np.linalg.norm(F_TIP)
    assert np.abs(C - C_ref).max() <= FREE_BODY_RTOL * scale
    assert np.abs(eq.actuation).max() > np.abs(eq.internal_wrench).max()  # the tendon matters
    total = (eq.stress + eq.actuation)[:, [0, 4, 5]]
    gap = np.abs(eq.internal_wrench[:, [0, 4, 5]] - total).max(axis=0)
    scale = np.maximum(np.abs(eq.internal_wrench), np.abs(eq.actuation))[:, [0, 4, 5]].max(axis=0)
    assert np.all(gap <= TENDON_GAP_TOL * scale)
    # the tendon alone: no external load, Λ = 0 (round-off of the tendon's stress)
    eq = equilibrium(rod, actuators=[tendon], intervals=8)
    assert np.abs(eq.internal_wrench).max() == 0.0


def _momentum(rod, grid, traj, tip_body):
    """μ(t) (N, 6): the world momentum (P, H) about the origin, Σ w_k Ad*_{g_k} 𝓜 η_k + the tip
    body's, η = J q̇ from the recorded q, q̇."""
    S1, n = grid.X.shape[0], grid.n
    R, p = np.empty((S1, 3, 3)), np.empty((S1, 3))
    J, eta, etadot = np.empty((S1, 6, n)), np.empty((S1, 6)), np.empty((S1, 6))
    M = rod.mass_density(grid.X)
    Mb = tip_body.spatial_inertia()
    out = np.zeros((traj.t.shape[0], 6))
    for i in range(traj.t.shape[0]):
        gvs.forward(traj.q[i].copy(), traj.qdot[i].copy(), grid.h, grid.Phi_m, grid.xi0_m, R, p,
                    J, eta, etadot, False)
        for k in range(S1):
            out[i] += grid.w[k] * force_to_parent(R[k], p[k], M[k] @ eta[k])
        out[i] += force_to_parent(R[-1], p[-1], Mb @ eta[-1])
    return out


def _weights(rod, grid, traj, tip_body):
    """The external wrench (N, 6) on the rod: Σ w_k Ad*_{g_k} 𝓜 (Rᵀg, 0) + the tip body's."""
    M = rod.mass_density(grid.X)
    Mb = tip_body.spatial_inertia()
    out = np.zeros((traj.t.shape[0], 6))
    for i in range(traj.t.shape[0]):
        R, p = traj.R[i], traj.p[i]
        for k in range(grid.X.shape[0]):
            out[i] += grid.w[k] * force_to_parent(R[k], p[k], M[k] @ np.r_[R[k].T @ G, 0, 0, 0])
        out[i] += force_to_parent(R[-1], p[-1], Mb @ np.r_[R[-1].T @ G, 0, 0, 0])
    return out


def _clamp_gap(dt):
    rod = Rod(L, radius=0.01, density=1000.0, young=1e6, poisson=0.5,
              modes={"stretch": Legendre(2), "bend_y": Legendre(3), "bend_z": Legendre(3)})
    body = TipBody(0.02, np.diag([1e-6, 2e-6, 2e-6]), offset=(0.01, 0.0, 0.005))
    traj = simulate_soft(rod, 0.1, dt, gravity=G, intervals=8, rho_inf=1.0, tip_body=body)
    grid = GVSGrid(rod, 8, body)
    mu = _momentum(rod, grid, traj, body)
    rate = np.empty_like(mu)
    # dμ/dt: central differences, one-sided (−3μ₀ + 4μ₁ − μ₂)/2h at t = 0
    rate[1:-1] = (mu[2:] - mu[:-2]) / (2.0 * dt)
    rate[0] = (-3.0 * mu[0] + 4.0 * mu[1] - mu[2]) / (2.0 * dt)
    lam0 = traj.internal_wrench[:, 0]  # the clamp section is the world frame
    # dμ/dt = weights − Λ(0) (the clamp exerts −Λ(0) on the rod)
    gap = rate - (_weights(rod, grid, traj, body) - lam0)
    return np.abs(gap[:-1]).max() / np.abs(lam0).max(), traj


def test_clamped_release_momentum_rate():
    coarse, traj = _clamp_gap(1e-3)
    fine, _ = _clamp_gap(5e-4)
    assert traj.internal_wrench.shape == traj.stress.shape
    assert not traj.qdot[0].any()  # at rest at t = 0
    assert coarse <= CLAMP_MOMENTUM_RTOL
    assert CLAMP_ORDER[0] <= coarse / fine <= CLAMP_ORDER[1]


def test_free_rod_head_is_free():
    rod = Rod(L, radius=0.01, density=1000.0, young=1e6, poisson=0.5,
              modes={"stretch": Legendre(2), "bend_y": Legendre(3), "bend_z": Legendre(3)})
    tendon = Tendon((0.005, 0.0), lambda t: 0.5 * np.sin(20.0 * t) ** 2)
    traj = simulate_soft(rod, 0.2, 1e-3, gravity=(0.0, 0.0, 0.0), clamp=None,
                         actuators=[tendon])
    W = traj.internal_wrench
    assert W.shape == traj.stress.shape
    assert np.abs(W[:, 0]).max() <= FREE_HEAD_RTOL * np.abs(W).max()
    assert np.abs(W).max() > 1e-2  # the rod is driven: its inner sections carry a wrench


def test_free_rod_head_is_free_in_water():
    # every load the recording covers at once: gravity with buoyancy, the strip added mass,
    # Lighthill's tail force, a dead tip force, an offset tip body; tilted head, moving: the
    # head's Λ(0) is the residual's head rows, zero only if each load enters Λ as it enters r
    rod = Rod(L, section=Elliptic(0.012, 0.006), density=1000.0, young=1e6, poisson=0.5,
              modes={"stretch": Legendre(1), "bend_y": Legendre(3), "bend_z": Legendre(3)})
    tendon = Tendon((0.004, 0.002), lambda t: 0.5 * np.sin(20.0 * t) ** 2)
    head = (so3.exp(np.array([0.2, -0.3, 0.4])), np.zeros(3))
    traj = simulate_soft(rod, 0.2, 1e-3, gravity=(0.0, 0.0, -9.81), clamp=None,
                         actuators=[tendon], added_mass=section_added_mass(rod, 1000.0),
                         buoyancy=700.0, lighthill=1000.0, tip_force=(0.01, 0.0, 0.02),
                         tip_body=TipBody(0.01, offset=(0.005, 0.0, 0.0)), head=head,
                         head_twist=(0.3, 0.1, 0.0, 0.0, 0.5, 1.0))
    W = traj.internal_wrench
    assert np.abs(W[:, 0]).max() <= FREE_HEAD_WATER_RTOL * np.abs(W).max()
    assert np.abs(W).max() > 1e-2
