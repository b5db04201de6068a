"""The internal wrench Λ(X, t) of a soft rod with the environment's distributed loads: the drags
(resistive force theory, quadratic, both) and the ground (penalty, regularised anisotropic
friction, velocity damping).

Oracles: a free rod's head carries nothing, Λ(0, t) = 0, the whole rod's Newton–Euler balance
closing only if every load enters the distal integrand as it enters the residual (the drag's
resultant, computed here from the sections' world velocities, and the weight the ground
carries are ≥ 1e6 times the bound: a missing load fails); a clamped rod's Λ(0, t) against the
momentum rate of the whole rod, dμ/dt = weights + drags − Λ(0), μ by central differences of
the sections' momenta and the drags from the textbook laws at the sections' world velocities
(second order in dt); closed forms: a straight rod carried sideways at a steady velocity V by a
cart, held against a uniform load f per unit length (RFT's −c_n V, the quadratic −c |V| V, the
friction −μ_l ρ A g V/√(V² + v_tol²) of a rod lying on the ground), carries N(X) = f (L − X)
and C(X) = f (L − X)²/2 at every node, the ends of the intervals included; the tree's inverse
dynamics, rnea − τ = J_cᵀ Λ(0), with the ground and both drags.
"""

from __future__ import annotations

import numpy as np
import pytest

import locodyn as ld
from locodyn.cosserat import (AnisotropicGround, Legendre, QuadraticDrag, Rod, simulate_attached,
                              simulate_soft)
from locodyn.cosserat import gvs
from locodyn.cosserat.actuation import Tendon
from locodyn.cosserat.dynamics import NEWTON_TOL
from locodyn.cosserat.grid import GVSGrid
from locodyn.forces import ResistiveForceTheory
from locodyn.lie.se3 import force_to_parent

#: a free rod in a fluid or on the ground: Λ(0, t) = −(the head rows of the residual), zeroed
#: by Newton to NEWTON_TOL × the scale of its terms (observed relative to max |Λ|: RFT 3.4e-9,
#: quadratic 1.6e-9, both 4.0e-9; on the ground with the RFT drag 3.0e-9)
FREE_HEAD_RTOL = 100.0 * NEWTON_TOL
#: the load left out would leave its resultant in Λ(0): the drag's (from the sections' world
#: velocities) and the weight the ground carries must exceed the bound on |Λ(0)| by this
#: factor (observed ≥ 1.5e9 for the drags, 1.2e8 for the ground)
LOAD_MATTERS = 1e6
#: a clamped rod released under gravity in a fluid (both drags): the clamp's Λ(0, t) against
#: dμ/dt − weights − drags, relative to max |Λ(0)|: the generalised-α accelerations and the
#: central differences are both second order in dt (observed 3.78e-4 at 1 ms, 9.46e-5 at
#: 0.5 ms: ratio 4.00), bounded at the finer step
CLAMP_MOMENTUM_RTOL = 2e-4
CLAMP_ORDER = (3.5, 4.5)
#: the drag's share of that balance: its resultant relative to max |Λ(0)| (observed 1.81)
DRAG_SHARE = 0.5
#: the steady sideways carry: Λ against f (L − X), f (L − X)²/2 relative to |f| L, |f| L²/2,
#: the other four components relative to |f| L (an exact, stationary state; observed ≤ 3.0e-15,
#: 5.3e-15 for the others on the ground: round-off)
STEADY_RTOL = 1e-12
#: rnea − τ = J_cᵀ Λ(0) relative to max |rnea − τ| (observed 6.3e-10, ground and both drags:
#: the recorded accelerations carry the Newton residual)
WRENCH_TOL = 1e-8

L, RADIUS, RHO = 1.0, 0.01, 1000.0
G = np.array([0.0, 0.0, -9.81])
RFT = ResistiveForceTheory(3.0, 6.0)
QUAD = QuadraticDrag(1000.0, 1.2, 0.05)
DRAGS = {"rft": RFT, "quadratic": QUAD, "both": (RFT, QUAD)}
#: (c_t, c_n) of RFT (N s/m²) and the quadratic drag's (c_x, c_y = c_z) of a circular section
#: (N s²/m³): ½ ρ_f C_f 2π r along the axis, ½ ρ_f C_d 2r across it
C_RFT = (3.0, 6.0)
C_QUAD = (0.5 * 1000.0 * 0.05 * 2.0 * np.pi * RADIUS, 0.5 * 1000.0 * 1.2 * 2.0 * RADIUS)


def _rod(young=1e6, modes=None):
    modes = modes or {"stretch": Legendre(2), "bend_y": Legendre(3), "bend_z": Legendre(3)}
    return Rod(L, radius=RADIUS, density=RHO, young=young, poisson=0.5, modes=modes)


def _drag_density(drag, v, t):
    """The world drag force (3,) (N/m) of ``drag`` on a section of world velocity v and unit
    tangent t, by the textbook laws: RFT −c_t (v·t) t − c_n (v − (v·t) t); quadratic
    −c_x |v_t| v_t t − c_n |v_n| v_n (v_t = v·t, v_n = v − v_t t)."""
    vt = v @ t
    vn = v - vt * t
    out = np.zeros(3)
    for d in drag if isinstance(drag, tuple) else (drag,):
        if d is RFT:
            out += -C_RFT[0] * vt * t - C_RFT[1] * vn
        else:
            out += -C_QUAD[0] * abs(vt) * vt * t - C_QUAD[1] * np.linalg.norm(vn) * vn
    return out


def _drag_resultant(grid, traj, drag):
    """(N, 6) the drag's world wrench about the origin, Σ_k w_k (F_k, p_k × F_k), from the
    recorded sections' world poses and their velocities v = R V (V from η = J q̇)."""
    S1, n = grid.X.shape[0], grid.n
    R, p = np.empty((S1, 3, 3)), np.empty((S1, 3))
    J, eta, etadot = np.empty((S1, 6, n)), np.empty((S1, 6)), np.empty((S1, 6))
    out = np.zeros((traj.t.shape[0], 6))
    for i in range(traj.t.shape[0]):
        q = traj.q[i] if not grid.free else np.r_[np.zeros(6), traj.q[i]]
        v = traj.qdot[i] if not grid.free else np.r_[traj.head_twist[i], traj.qdot[i]]
        gvs.forward(q, v, grid.h, grid.Phi_m, grid.xi0_m, R, p, J, eta, etadot, grid.free)
        for k in range(S1):
            Rw, pw = traj.R[i, k], traj.p[i, k]
            F = _drag_density(drag, Rw @ eta[k, :3], Rw[:, 0])
            out[i] += grid.w[k] * np.r_[F, np.cross(pw, F)]
    return out


def _tendon():
    return Tendon((0.005, 0.002), lambda t: 0.5 * np.sin(20.0 * t) ** 2)


@pytest.mark.parametrize("name", list(DRAGS))
def test_free_rod_head_is_free_in_a_drag(name):
    # a tendon-driven free rod swimming in a fluid at rest, gravity off: the head's Λ(0) is
    # the whole rod's balance, the drag's resultant in it
    drag = DRAGS[name]
    rod = _rod()
    traj = simulate_soft(rod, 0.2, 1e-3, gravity=(0.0, 0.0, 0.0), clamp=None,
                         actuators=[_tendon()], drag=drag, head_twist=(0.2, 0.1, 0.0, 0.0, 0.3, 0.5))
    W = traj.internal_wrench
    assert W.shape == traj.stress.shape
    bound = FREE_HEAD_RTOL * np.abs(W).max()
    assert np.abs(W[:, 0]).max() <= bound
    drag_force = _drag_resultant(GVSGrid(rod, 8, base="free"), traj, drag)[:, :3]
    assert np.abs(drag_force).max() >= LOAD_MATTERS * bound


def test_free_rod_head_is_free_on_the_ground():
    # a crawling rod on the ground (penalty, anisotropic friction, velocity damping) with the RFT
    # drag, under gravity, lifted and tilted a little: contact made and lost along the rod
    rod = _rod()
    ground = AnisotropicGround(2e4, 20.0, mu_forward=0.2, mu_backward=0.4, mu_lateral=0.6,
                               slip_tol=1e-2, velocity_damping=0.5)
    head = (np.eye(3), np.array([0.0, 0.0, 0.95 * RADIUS]))
    traj = simulate_soft(rod, 0.2, 1e-3, gravity=G, clamp=None, actuators=[_tendon()],
                         ground=ground, drag=RFT, head=head,
                         head_twist=(0.1, 0.05, 0.0, 0.0, 0.0, 0.3))
    W = traj.internal_wrench
    bound = FREE_HEAD_RTOL * np.abs(W).max()
    assert np.abs(W[:, 0]).max() <= bound
    # the ground carries the rod: its normal force balances the weight ρ A g L on average
    weight = RHO * np.pi * RADIUS ** 2 * L * 9.81
    assert weight >= LOAD_MATTERS * bound
    assert np.abs(traj.p[:, :, 2] - RADIUS).max() < 0.1 * RADIUS  # it lies on the ground


def _momentum(rod, grid, traj):
    """μ(t) (N, 6): the world momentum (P, H) about the origin, Σ w_k Ad*_{g_k} 𝓜 η_k."""
    S1, n = grid.X.shape[0], grid.n
    R, p = np.empty((S1, 3, 3)), np.empty((S1, 3))
    J, eta, etadot = np.empty((S1, 6, n)), np.empty((S1, 6)), np.empty((S1, 6))
    M = rod.mass_density(grid.X)
    out = np.zeros((traj.t.shape[0], 6))
    for i in range(traj.t.shape[0]):
        gvs.forward(traj.q[i].copy(), traj.qdot[i].copy(), grid.h, grid.Phi_m, grid.xi0_m, R, p,
                    J, eta, etadot, False)
        for k in range(S1):
            out[i] += grid.w[k] * force_to_parent(R[k], p[k], M[k] @ eta[k])
    return out


def _weights(rod, grid, traj):
    """The weight's world wrench (N, 6): Σ w_k (m_k g, p_k × m_k g), m_k = ρ A."""
    m = RHO * np.pi * RADIUS ** 2
    return np.stack([np.sum(grid.w[:, None] * np.c_[np.tile(m * G, (grid.X.shape[0], 1)),
                                                    np.cross(p, m * G)], axis=0)
                     for p in traj.p])


def _clamp_gap(dt):
    rod = _rod()
    q0 = np.zeros(rod.basis.size)
    q0[3], q0[7] = 1.0, -0.6  # bent in both planes: it whips through the fluid
    drag = (RFT, QUAD)
    traj = simulate_soft(rod, 0.1, dt, gravity=G, intervals=8, rho_inf=1.0, q0=q0, drag=drag)
    grid = GVSGrid(rod, 8)
    mu = _momentum(rod, grid, traj)
    rate = np.empty_like(mu)
    # dμ/dt: central differences, one-sided (−3μ₀ + 4μ₁ − μ₂)/2h at t = 0
    rate[1:-1] = (mu[2:] - mu[:-2]) / (2.0 * dt)
    rate[0] = (-3.0 * mu[0] + 4.0 * mu[1] - mu[2]) / (2.0 * dt)
    lam0 = traj.internal_wrench[:, 0]  # the clamp section is the world frame
    drags = _drag_resultant(grid, traj, drag)
    # dμ/dt = weights + drags − Λ(0) (the clamp exerts −Λ(0) on the rod)
    gap = rate - (_weights(rod, grid, traj) + drags - lam0)
    return np.abs(gap[:-1]).max() / np.abs(lam0).max(), np.abs(drags).max() / np.abs(lam0).max()


def test_clamped_rod_in_a_fluid_momentum_rate():
    coarse, drag_share = _clamp_gap(1e-3)
    fine, _ = _clamp_gap(5e-4)
    assert fine <= CLAMP_MOMENTUM_RTOL
    assert CLAMP_ORDER[0] <= coarse / fine <= CLAMP_ORDER[1]
    # the drag is a large part of the balance: left out, the gap would be of order 1
    assert drag_share >= DRAG_SHARE


def _cart():
    """A cart on a prismatic y joint (the rod's carrier, moving sideways)."""
    b = ld.ModelBuilder("cart", base="fixed")
    b.add_base("rail", mass=0.0)
    b.add_body("cart", parent="rail", joint="prismatic", axis=(0, 1, 0), mass=1.0,
               inertia=np.diag([1e-2, 1e-2, 1e-2]))
    return b.build()


V_CART = 0.3
GROUND = AnisotropicGround(2e4, 20.0, mu_forward=0.2, mu_backward=0.4, mu_lateral=0.6,
                           slip_tol=1e-2)
#: the uniform lateral load per unit length f (N/m, world y) of each steady carry at V_CART
LINE_WEIGHT = RHO * np.pi * RADIUS ** 2 * 9.81
STEADY = {
    "rft": (dict(drag=RFT), -C_RFT[1] * V_CART),
    "quadratic": (dict(drag=QUAD), -C_QUAD[1] * V_CART * V_CART),
    "both": (dict(drag=(RFT, QUAD)), -C_RFT[1] * V_CART - C_QUAD[1] * V_CART * V_CART),
    # on the ground the penalty's normal force ρ A g at the penetration δ = ρ A g/k balances
    # the weight; the friction is lateral (v_a = 0), regularised at the section's speed
    "ground": (dict(ground=GROUND, gravity=G),
               -0.6 * LINE_WEIGHT * V_CART / np.hypot(V_CART, 1e-2)),
}


@pytest.mark.parametrize("name", list(STEADY))
def test_steady_sideways_carry_matches_the_closed_form(name):
    # a rod rigid in bending (stretch mode only) along x, carried along y at V by a cart whose
    # joint force f L balances the load: a steady state, Λ the uniform load's statics
    loads, f = STEADY[name]
    rod = _rod(modes={"stretch": Legendre(1)})
    height = RADIUS - LINE_WEIGHT / GROUND.stiffness if "ground" in loads else 0.5
    kwargs = dict(gravity=np.zeros(3))
    kwargs.update(loads)
    tr = simulate_attached(_cart(), rod, 0.02, 1e-3, body="cart",
                           placement=(np.eye(3), np.array([0.0, 0.0, height])), v0=[V_CART],
                           torques=[-f * L], intervals=4, **kwargs)
    assert np.abs(tr.tree_v - V_CART).max() < STEADY_RTOL * V_CART  # steady
    W = tr.internal_wrench
    X = tr.X
    N_ref = f * (L - X)
    C_ref = 0.5 * f * (L - X) ** 2
    # the sections keep the world orientation: Λ's frame is the world's
    assert np.abs(tr.R - np.eye(3)).max() < STEADY_RTOL
    assert np.abs(W[:, :, 1] - N_ref).max() <= STEADY_RTOL * abs(f) * L
    assert np.abs(W[:, :, 5] - C_ref).max() <= STEADY_RTOL * abs(f) * L * L / 2.0
    # nothing else: no axial or vertical force, no torsion (the friction acts at the centreline)
    # and no bending about y
    others = W[:, :, [0, 2, 3, 4]]
    assert np.abs(others).max() <= STEADY_RTOL * abs(f) * L


def test_the_rods_wrench_at_the_clamp_is_the_trees_inverse_dynamics_with_ground_and_drag():
    # a cart (prismatic x) with a turret (revolute z) pulls a rod over the ground through a
    # viscous fluid (the model's gravity, on the tree and the rod): rnea(q, v, v̇) − τ = J_cᵀ Λ(0)
    b = ld.ModelBuilder("cart", base="fixed")
    b.add_base("rail", mass=0.0)
    b.add_body("cart", parent="rail", joint="prismatic", axis=(1, 0, 0), mass=1.0,
               inertia=np.diag([1e-2, 1e-2, 1e-2]))
    b.add_body("turret", parent="cart", joint="revolute", axis=(0, 0, 1), mass=0.2,
               inertia=np.diag([1e-3, 1e-3, 1e-3]))
    model = b.build()
    rod = Rod(0.4, radius=0.02, density=RHO, young=5e5, poisson=0.5,
              modes={"stretch": Legendre(1), "bend_y": Legendre(2), "bend_z": Legendre(2),
                     "torsion": Legendre(1)})
    ground = AnisotropicGround(2e4, 20.0, mu_forward=0.2, mu_backward=0.4, mu_lateral=0.6,
                               slip_tol=1e-2, velocity_damping=0.3)
    R, p = np.eye(3), np.array([0.0, 0.0, 0.02])
    tr = simulate_attached(model, rod, 0.1, 1e-3, body="turret", placement=(R, p),
                           ground=ground, drag=(RFT, QUAD), output_every=10,
                           torques=lambda t, q, v: np.array([-3.0 * np.sin(8 * t),
                                                             0.3 * np.cos(5 * t)]))
    Lam0 = tr.internal_wrench[:, 0]
    gaps, scale = [], 0.0
    for i in range(tr.t.shape[0]):
        q, v, a = tr.tree_q[i], tr.tree_v[i], tr.tree_acceleration[i]
        lhs = ld.rnea(model, q, v, a) - tr.tree_torque[i]
        # J_c = Ad_{g_bc}⁻¹ J_b, (Ad⁻¹ J)_v = Rᵀ (J_v − p × J_ω), (Ad⁻¹ J)_ω = Rᵀ J_ω
        J_b = ld.frame_jacobian(model, q, "turret", "body")
        J_c = np.vstack([R.T @ (J_b[:3] - np.cross(p, J_b[3:].T).T), R.T @ J_b[3:]])
        gaps.append(np.abs(lhs - J_c.T @ Lam0[i]).max())
        scale = max(scale, np.abs(lhs).max())
    assert max(gaps) < WRENCH_TOL * scale
    assert tr.energy["ground_work"][-1] < 0.0 and tr.energy["drag_work"][-1] < 0.0
