"""GVS kinematics and dynamics of a clamped soft rod against independent oracles and invariants.

Oracles: central differences of the pose map (the Jacobian J and the velocity product J̇q̇), a
product of many matrix exponentials (scipy) for the Magnus integration and its order 4,
Euler–Bernoulli's first two cantilever frequencies, the trapezoidal rule's known period
elongation (ωh)²/12; invariants: energy with zero viscosity, energy decay with viscosity, the
integrator's order 2, stability at 100× the explicit limit.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import eigh, expm

import locodyn as ld
import locodyn.cosserat as cs
from locodyn.cosserat import COMPONENTS, Legendre, Rod
from locodyn.cosserat import gvs
from locodyn.cosserat.dynamics import alpha_parameters, simulate_soft
from locodyn.cosserat.grid import GVSGrid, TipBody
from locodyn.cosserat.statics import equilibrium
from locodyn.lie import se3
from numdiff import central_difference

#: J and J̇ q̇ against central differences (step 1e-6: truncation ~1e-12, rounding ~1e-10;
#: observed 1.1e-10 and 1.9e-10)
JACOBIAN_TOL = 1e-8
#: Magnus: observed orders 3.98 … 4.02 between 2, 4, 8 intervals
MAGNUS_ORDER = 3.8
#: first frequency vs Euler–Bernoulli (β₁L = 1.875104…), Legendre(5) bending: observed −1.04e-5,
#: the rotary inertia of the sections that EB leaves out (≈ −β₁² r_g²/2L² = −1.1e-5 here)
FREQUENCY_RTOL = 3e-5
#: second frequency (observed −1.0e-4, rotary inertia ≈ −β₂² r_g²/2L² ≈ −6.9e-5 + modes)
FREQUENCY2_RTOL = 3e-4
#: the simulated period against T₁ (1 + (ω₁h)²/12), the trapezoidal rule's elongation
#: (observed 5e-9 relative, amplitude 1e-4 m: nonlinearity ~1e-8)
PERIOD_RTOL = 1e-7
#: |E(t) − E(0)| / max |V_g| with zero viscosity at dt = 1 ms, ρ∞ = 1 (observed 9.7e-7; the
#: energy error of the trapezoidal rule is O(h²) and bounded, not a drift)
ENERGY_RTOL = 1e-5
#: observed time-convergence order of the tip position (generalised-α is second order;
#: observed 1.98, 2.01, 2.07 — the last one inflated by the reference's own error, 1/16 of it)
ORDER_LOW, ORDER_HIGH = 1.9, 2.15
#: stability at dt = 100 × the explicit step (20 ms): total energy above its initial value by at
#: most this share of |V_g| (observed 6.6e-5), tip within STABLE_TIP_TOL (m) of a 1 ms run
#: (observed 1.9e-2 m over a 0.85 m sag: the 20 ms step's phase error on ω₁ = 4.4 rad/s)
STABLE_ENERGY_RTOL = 1e-3
STABLE_TIP_TOL = 5e-2
#: a damped rod's tip after 6 s against equilibrium()'s (m) (damping ratio ζ = 3μω₁/2E ≈ 0.66 on
#: the first mode: e^{−ζω₁t} ≈ 4e-8 of the 0.6 m release offset; observed 4.4e-8 m)
SETTLE_TOL = 1e-6
#: its kinetic energy then, relative to |V_g| (observed 1.4e-15)
SETTLED_KINETIC = 1e-9
#: free head, straight rod: the analytic cylinder inertia, Euler's equations and the weight
#: (the 2-point Gauss rule integrates X² exactly: round-off, observed 2e-16)
RIGID_TOL = 1e-12
#: free head, constant-strain curved rod against a 40-point Gauss rule on scipy's exp: the grid's
#: order-4 mass rule at 16 intervals (observed 6.9e-7 at 8, 4.3e-8 at 16 relative: order 4.0)
CURVED_TOL = 1e-7
#: a free rod's world momentum in void over 0.3 s at dt = 1 ms, relative (observed 1.7e-5: the
#: Lie-group generalised-α's O(h²) error, 6.6e-5 at 2 ms)
FREE_MOMENTUM_RTOL = 5e-5
#: its energy with a constant tendon tension, no viscosity, ρ∞ = 1, dt = 1 ms, relative to the
#: largest kinetic energy (observed 7.8e-6; 3.5e-5 at 2 ms)
FREE_ENERGY_RTOL = 5e-5
#: P(t) − P₀ − m g t of a falling, spinning rod at dt = 2 ms relative to m g t (observed 2.7e-7)
FREE_FALL_RTOL = 1e-6
#: the observed order of those errors (2 for generalised-α; observed 1.9–2.0)
FREE_ORDER = 1.8
#: energy may rise by round-off only in the viscous run (observed increase 0)
DECAY_SLACK = 1e-10


def _rod(modes=None, **kwargs):
    params = dict(density=1000.0, young=1e7, poisson=0.5)
    params.update(kwargs)
    return Rod(1.0, radius=0.025,
               modes=modes or {"stretch": Legendre(0), "bend_y": Legendre(3)}, **params)


def _kinematics(grid, q, qdot):
    R, p, J, eta, etadot = (a.copy() for a in grid.work()[:5])
    gvs.forward(q, qdot, grid.h, grid.Phi_m, grid.xi0_m, R, p, J, eta, etadot)
    return R, p, J, eta, etadot


def _homogeneous(R, p):
    G = np.eye(4)
    G[:3, :3], G[:3, 3] = R, p
    return G


def test_jacobian_and_velocity_product_against_differences():
    modes = {"stretch": Legendre(1), "shear_y": Legendre(0), "torsion": Legendre(1),
             "bend_y": Legendre(2), "bend_z": Legendre(2)}
    grid = GVSGrid(_rod(modes), intervals=4)
    rng = np.random.default_rng(3)
    q = 0.8 * rng.standard_normal(grid.n)
    qdot = rng.standard_normal(grid.n)
    R, p, J, eta, etadot = _kinematics(grid, q, qdot)
    zero = np.zeros(grid.n)
    for k in (4, 7, grid.X.size - 1):
        Gi = np.linalg.inv(_homogeneous(R[k], p[k]))

        def pose(x, k=k):
            Rx, px = _kinematics(grid, x, zero)[:2]
            return _homogeneous(Rx[k], px[k])

        dG = central_difference(pose, q, 1e-6).reshape(4, 4, grid.n)
        body = np.stack([se3.vee(Gi @ dG[:, :, i]) for i in range(grid.n)], axis=1)
        assert np.abs(body - J[k]).max() < JACOBIAN_TOL
        assert np.abs(eta[k] - J[k] @ qdot).max() < JACOBIAN_TOL
        # J̇ q̇ = d/ds η(q + s q̇, q̇) at s = 0
        ds = central_difference(lambda s, k=k: _kinematics(grid, q + s[0] * qdot, qdot)[3][k],
                                np.zeros(1), 1e-6)[:, 0]
        assert np.abs(ds - etadot[k]).max() < JACOBIAN_TOL
    assert np.abs(etadot).max() > 0.1  # not vacuous


def test_magnus_integration_is_fourth_order():
    modes = {"stretch": Legendre(1), "torsion": Legendre(1), "bend_y": Legendre(2),
             "bend_z": Legendre(2)}
    rod = _rod(modes)
    q = np.array([0.1, -0.05, 0.9, 0.3, 0.2, -0.8, 0.4, -0.3, 1.1, 0.2, -0.2])[:rod.basis.size]
    # reference: a product of 4000 exponentials of ξ at midpoints (second order, error ~1e-8),
    # each by locodyn.lie.se3.exp (closed form, verified against scipy's expm in test_lie)
    N = 4000
    X = (np.arange(N) + 0.5) / N
    xi = rod.reference_strain(X) + rod.basis.evaluate(X, 1.0) @ q
    G = np.eye(4)
    for k in range(N):
        Rk, pk = se3.exp(xi[k] / N)
        G = G @ _homogeneous(Rk, pk)
    errors = []
    for intervals in (2, 4, 8):
        grid = GVSGrid(rod, intervals)
        p = _kinematics(grid, q, np.zeros(grid.n))[1]
        errors.append(np.linalg.norm(p[-1] - G[:3, 3]))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(orders > MAGNUS_ORDER), (errors, orders)


def _slender():
    L, r, E, rho = 1.0, 0.005, 1e7, 1000.0
    rod = Rod(L, radius=r, density=rho, young=E, poisson=0.5, modes={"bend_z": Legendre(5)})
    A, I = math.pi * r * r, math.pi * r**4 / 4.0
    return rod, math.sqrt(E * I / (rho * A * L**4))


def test_cantilever_frequencies_euler_bernoulli():
    rod, scale = _slender()
    grid = GVSGrid(rod, 8)
    zero = np.zeros(grid.n)
    M = grid.evaluate(zero, zero, np.zeros(3), np.zeros(6), np.zeros(6))[0].copy()
    omega = np.sqrt(eigh(grid.K, M, eigvals_only=True))
    beta1, beta2 = 1.875104068711961, 4.694091132974175
    assert abs(omega[0] / (beta1**2 * scale) - 1.0) < FREQUENCY_RTOL
    assert abs(omega[1] / (beta2**2 * scale) - 1.0) < FREQUENCY2_RTOL


def test_free_oscillation_period():
    rod, _ = _slender()
    grid = GVSGrid(rod, 8)
    zero = np.zeros(grid.n)
    M = grid.evaluate(zero, zero, np.zeros(3), np.zeros(6), np.zeros(6))[0].copy()
    w2, vectors = eigh(grid.K, M)
    omega = math.sqrt(w2[0])
    q0 = vectors[:, 0] / np.abs(vectors[:, 0]).max() * 1e-4
    T1 = 2.0 * math.pi / omega
    dt = T1 / 200.0
    traj = simulate_soft(rod, 5 * T1, dt, gravity=(0.0, 0.0, 0.0), q0=q0, rho_inf=1.0)
    y, t = traj.tip_position[:, 1], traj.t
    i = np.flatnonzero((y[:-1] > 0.0) & (y[1:] <= 0.0))
    crossings = t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i])
    period = np.diff(crossings).mean()
    assert len(crossings) >= 4
    assert abs(period / (T1 * (1.0 + (omega * dt) ** 2 / 12.0)) - 1.0) < PERIOD_RTOL


def _total(traj):
    e = traj.energy
    return e["kinetic"] + e["elastic"] + e["gravity"]


def test_energy_is_conserved_without_viscosity():
    traj = simulate_soft(_rod(), 1.0, 1e-3, rho_inf=1.0, output_every=5)
    E = _total(traj)
    scale = np.abs(traj.energy["gravity"]).max()
    assert np.abs(E - E[0]).max() < ENERGY_RTOL * scale
    assert traj.energy["kinetic"].max() > 0.1 * scale  # it moved: energy was exchanged


def test_viscous_energy_never_increases():
    traj = simulate_soft(_rod(viscosity=2e4), 1.0, 2e-3, rho_inf=1.0)
    E = _total(traj)
    scale = np.abs(traj.energy["gravity"]).max()
    assert np.diff(E).max() <= DECAY_SLACK * scale
    assert E[-1] < E[0] - 0.02 * scale  # it did dissipate (observed 0.049 of |V_g|)


def test_time_convergence_order():
    # two bending modes (ω ≤ 43 rad/s): every mode is resolved at these steps, so the error is
    # in its asymptotic regime (a 4-mode basis has ω₄ = 347 rad/s, whose phase error
    # (ω h)² ω t/12 is O(1) at h = 1 ms); the error is the largest over a common 8 ms grid
    rod = _rod({"bend_y": Legendre(1)})
    steps = (8e-3, 4e-3, 2e-3, 1e-3, 0.25e-3)
    tips = [simulate_soft(rod, 0.4, dt, rho_inf=0.8, output_every=round(8e-3 / dt)).tip_position
            for dt in steps]
    errors = [np.abs(tip - tips[-1]).max() for tip in tips[:-1]]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((orders > ORDER_LOW) & (orders < ORDER_HIGH)), (errors, orders)


def test_stable_far_beyond_the_explicit_limit():
    # all six strains free: the axial and shear waves set the explicit step of a 50-element
    # rod, dt ≈ (L/50) √(ρ/E); 100× that is 20 ms here
    rod = _rod({name: Legendre(2) for name in COMPONENTS})
    dt_explicit = (rod.length / 50) * math.sqrt(rod.density / rod.young)
    dt = 100 * dt_explicit
    traj = simulate_soft(rod, 2.0, dt)
    fine = simulate_soft(rod, 2.0, dt / 20, output_every=20)
    E = _total(traj)
    scale = np.abs(traj.energy["gravity"]).max()
    assert np.all(np.isfinite(traj.p))
    # bounded: no energy is created beyond the scheme's O(h²) error (observed 6.6e-5 of |V_g|)
    assert E.max() <= E[0] + STABLE_ENERGY_RTOL * scale
    # the slow bending motion is still right: tip within STABLE_TIP_TOL of the 1 ms run
    assert np.abs(traj.tip_position - fine.tip_position).max() < STABLE_TIP_TOL
    assert traj.tip_position[:, 2].min() < -0.1  # it sagged


def test_tip_body_adds_its_inertia():
    rod = _rod({"bend_y": Legendre(3)})
    m = 0.3
    grid = GVSGrid(rod, 4, TipBody(m, inertia=np.diag([1e-4, 2e-4, 3e-4]), offset=(0.02, 0, 0)))
    bare = GVSGrid(rod, 4)
    rng = np.random.default_rng(1)
    q, v = 0.3 * rng.standard_normal(grid.n), rng.standard_normal(grid.n)
    M = grid.evaluate(q, v, np.zeros(3), np.zeros(6), np.zeros(6))[0].copy()
    M0 = bare.evaluate(q, v, np.zeros(3), np.zeros(6), np.zeros(6))[0].copy()
    J = _kinematics(bare, q, v)[2][-1]
    assert np.abs(M - M0 - J.T @ TipBody(m, np.diag([1e-4, 2e-4, 3e-4]), (0.02, 0, 0))
                  .spatial_inertia() @ J).max() < RIGID_TOL * np.abs(M).max()


def test_bad_inputs_name_the_argument():
    rod = _rod()
    cases = [
        (dict(duration=0.0), "duration"),
        (dict(dt=-1.0), "dt"),
        (dict(gravity=(0, 0)), "gravity"),
        (dict(q0=np.zeros(2)), "q0"),
        (dict(qdot0=[np.inf] * 5), "qdot0"),
        (dict(rho_inf=1.5), "rho_inf"),
        (dict(output_every=0), "output_every"),
        (dict(clamp="free"), "clamp"),
        (dict(actuators=[1.0]), "actuators"),
        (dict(clamp=None, head=(np.eye(2), np.zeros(3))), "head"),
        (dict(clamp=None, head=(2.0 * np.eye(3), np.zeros(3))), "head"),
        (dict(clamp=None, head_twist=[1.0, 2.0]), "head_twist"),
    ]
    for kwargs, word in cases:
        args = dict(duration=0.01, dt=1e-3)
        args.update(kwargs)
        with pytest.raises(ValueError, match=word):
            simulate_soft(rod, **args)
    with pytest.raises(ValueError, match="rho_inf"):
        alpha_parameters(-0.1)


def test_damped_rod_settles_on_the_static_shape():
    # a dead tip load, a tip body's weight and gravity: the viscous motion ends where the
    # static Newton solution is (two different solvers of the same residual)
    rod = _rod({"stretch": Legendre(1), "shear_z": Legendre(1), "bend_y": Legendre(3),
                "bend_z": Legendre(2)}, viscosity=1e6)
    loads = dict(tip_force=(0.0, 0.3, -0.5), tip_torque=(0.02, 0.0, 0.0),
                 tip_body=TipBody(0.05, offset=(0.01, 0.0, 0.0)))
    static = equilibrium(rod, gravity=(0.0, 0.0, -9.81), **loads)
    traj = simulate_soft(rod, 6.0, 5e-3, gravity=(0.0, 0.0, -9.81), output_every=100, **loads)
    assert np.linalg.norm(traj.tip_position[-1] - static.tip_position) < SETTLE_TOL
    assert np.linalg.norm(traj.tip_position[0] - static.tip_position) > 0.1
    assert traj.energy["kinetic"][-1] < SETTLED_KINETIC * np.abs(traj.energy["gravity"]).max()


def _spatial_inertia(m, c, Ic):
    """[[m I, −m c^], [m c^, I_c − m c^ c^]] (6, 6) about a frame whose origin is −c from the
    centre of mass."""
    C = np.array([[0.0, -c[2], c[1]], [c[2], 0.0, -c[0]], [-c[1], c[0], 0.0]])
    out = np.zeros((6, 6))
    out[:3, :3] = m * np.eye(3)
    out[:3, 3:] = -m * C
    out[3:, :3] = m * C
    out[3:, 3:] = Ic - m * C @ C
    return out


def test_free_head_rigid_limit_straight_cylinder():
    # q = 0: the head block of M is the spatial inertia of a cylinder about its end (analytic);
    # with q̇ = 0 the head rows are Euler's rigid-body equations, and the weight acts at L/2
    L, r, rho = 1.0, 0.025, 1000.0
    rod = _rod({"bend_y": Legendre(2), "bend_z": Legendre(2)})
    grid = GVSGrid(rod, 4, base="free")
    m = rho * math.pi * r * r * L
    Ic = np.diag([m * r * r / 2, m * r * r / 4 + m * L * L / 12, m * r * r / 4 + m * L * L / 12])
    I0 = _spatial_inertia(m, np.array([L / 2, 0.0, 0.0]), Ic)
    eta0 = np.array([0.3, -0.2, 0.5, 1.1, -0.7, 0.4])
    qdot = np.r_[eta0, np.zeros(grid.n - 6)]
    g = np.array([0.0, 0.0, -9.81])
    M, b, Q, V = grid.evaluate(np.zeros(grid.n), qdot, g, np.zeros(6), np.zeros(6))
    assert np.abs(M[:6, :6] - I0).max() < RIGID_TOL * np.abs(I0).max()
    # b₀ = −ad_η₀ᵀ (I₀ η₀)
    euler = -se3.coad(eta0) @ (I0 @ eta0)
    assert np.abs(b[:6] - euler).max() < RIGID_TOL * np.abs(euler).max()
    weight = np.r_[m * g, np.cross([L / 2, 0.0, 0.0], m * g)]
    assert np.abs(Q[:6] - weight).max() < RIGID_TOL * np.abs(weight).max()
    assert abs(V - (-m * g @ [L / 2, 0.0, 0.0])) < RIGID_TOL * m * 9.81 * L


def test_free_head_inertia_of_a_curved_rod():
    # constant strain (a helix piece): M_head = ∫ Ad_{g(X)⁻¹}ᵀ 𝓜 Ad_{g(X)⁻¹} dX with
    # g(X) = exp(X ξ̂) from scipy and a 40-point Gauss rule — an independent quadrature
    rod = _rod({name: Legendre(0) for name in COMPONENTS})
    xi = np.array([1.05, 0.02, -0.03, 0.8, 1.5, -2.0])
    q = np.r_[np.zeros(6), xi - rod.reference_strain(0.0)[0]]
    nodes, weights = np.polynomial.legendre.leggauss(40)
    X, w = 0.5 * (nodes + 1.0), 0.5 * weights
    Mdens = rod.mass_density(X)
    ref = np.zeros((6, 6))
    for k in range(X.size):
        G = expm(se3.hat(X[k] * xi))
        A = se3.adjoint_inverse(G[:3, :3].copy(), G[:3, 3].copy())
        ref += w[k] * A.T @ Mdens[k] @ A
    errors = []
    for intervals in (8, 16):
        grid = GVSGrid(rod, intervals, base="free")
        M = grid.evaluate(q, np.zeros(grid.n), np.zeros(3), np.zeros(6), np.zeros(6))[0]
        errors.append(np.abs(M[:6, :6] - ref).max() / np.abs(ref).max())
    assert errors[1] < CURVED_TOL and errors[0] / errors[1] > 2**MAGNUS_ORDER, errors


def test_free_head_velocity_product_against_differences():
    grid = GVSGrid(_rod({"stretch": Legendre(1), "bend_y": Legendre(2), "bend_z": Legendre(1)}),
                   4, base="free")
    rng = np.random.default_rng(8)
    q = np.r_[np.zeros(6), 0.7 * rng.standard_normal(grid.n - 6)]
    qdot = rng.standard_normal(grid.n)
    R, p, J, eta, etadot = _kinematics_free(grid, q, qdot)
    move = np.r_[np.zeros(6), qdot[6:]]  # the shape moves, the head's twist is a rate
    for k in (5, grid.X.size - 1):
        assert np.abs(eta[k] - J[k] @ qdot).max() < JACOBIAN_TOL
        ds = central_difference(
            lambda s, k=k: _kinematics_free(grid, q + s[0] * move, qdot)[3][k], np.zeros(1),
            1e-6)[:, 0]
        assert np.abs(ds - etadot[k]).max() < JACOBIAN_TOL
    with pytest.raises(ValueError, match="base"):
        GVSGrid(_rod(), 4, base="floating")


def _kinematics_free(grid, q, qdot):
    R, p, J, eta, etadot = (a.copy() for a in grid.work()[:5])
    gvs.forward(q, qdot, grid.h, grid.Phi_m, grid.xi0_m, R, p, J, eta, etadot, True)
    return R, p, J, eta, etadot


def _free_rod(**kwargs):
    return _rod({"stretch": Legendre(1), "shear_y": Legendre(0), "shear_z": Legendre(0),
                 "torsion": Legendre(1), "bend_y": Legendre(2), "bend_z": Legendre(2)}, **kwargs)


def _tumbling(dt, actuators):
    rod = _free_rod()
    twist = np.array([0.2, -0.1, 0.3, 0.5, 1.0, -0.7])
    c, s = math.cos(0.4), math.sin(0.4)
    head = (np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]), np.array([0.3, -0.2, 1.0]))
    return simulate_soft(rod, 0.3, dt, gravity=(0.0, 0.0, 0.0), clamp=None, actuators=actuators,
                         head=head, head_twist=twist, rho_inf=1.0, output_every=round(0.01 / dt))


def test_free_rod_in_void_conserves_momentum_and_energy():
    # two tendons pulled by tension pulses (internal forces) on a tumbling rod: the momentum
    # (P, H) about the world origin stays at its initial value, up to the Lie-group
    # generalised-α's O(h²) error (the scheme is not momentum-preserving): its error must fall
    # at order 2; with a constant tension and no viscosity the energy kinetic + elastic +
    # T ℓ_cable likewise
    from locodyn.cosserat.actuation import Tendon

    pulse = Tendon((0.01, 0.005), lambda t: 20.0 * math.sin(math.pi * t / 0.15) ** 2)
    steady = Tendon((-0.008, 0.01), 10.0)
    momentum, energy = [], []
    for dt in (2e-3, 1e-3):
        traj = _tumbling(dt, [pulse, steady])
        mom = traj.momentum
        momentum.append(np.abs(mom - mom[0]).max() / np.abs(mom[0]).max())
        e = _tumbling(dt, [steady]).energy
        E = e["kinetic"] + e["elastic"] + e["tendon"]
        energy.append(np.abs(E - E[0]).max() / e["kinetic"].max())
    assert momentum[1] < FREE_MOMENTUM_RTOL and energy[1] < FREE_ENERGY_RTOL
    assert momentum[0] / momentum[1] > 2**FREE_ORDER and energy[0] / energy[1] > 2**FREE_ORDER
    assert np.abs(traj.q).max() > 0.05  # it deformed
    assert np.linalg.norm(traj.head_p[-1] - traj.head_p[0]) > 0.1  # it moved


def test_free_rod_falls_with_its_weight():
    # gravity only: P(t) = P₀ + m g t, up to the O(h²) error; the head is the X = 0 section
    rod = _free_rod()
    m = rod.mass()
    errors = []
    for dt in (4e-3, 2e-3):
        traj = simulate_soft(rod, 0.3, dt, gravity=(0.0, 0.0, -9.81), clamp=None,
                             head_twist=[0.0, 0.0, 0.0, 0.0, 0.0, 2.0],
                             output_every=round(0.01 / dt))
        P = traj.momentum[:, :3]
        expected = P[0] + m * np.outer(traj.t, [0.0, 0.0, -9.81])
        errors.append(np.abs(P - expected).max() / (m * 9.81 * traj.t[-1]))
    assert errors[1] < FREE_FALL_RTOL and errors[0] / errors[1] > 2**FREE_ORDER
    assert np.abs(traj.p[:, 0] - traj.head_p).max() == 0.0  # the same numbers
    assert np.abs(traj.R[:, 0] - traj.head_R).max() == 0.0


def test_simulate_dispatches_on_the_gait():
    """ld.cosserat.simulate: without a gait the soft-rod integrator (equal to simulate_soft), with
    one the imposed-strain locomotion (equal to simulate_imposed); anything else is refused."""
    rod = cs.Rod(0.5, radius=0.01, density=1000.0, young=1e6, poisson=0.5, modes={"bend_z": 2})
    soft = cs.simulate(rod, 0.02, 1e-3, gravity=(0.0, -9.81, 0.0))
    np.testing.assert_array_equal(soft.p, cs.simulate_soft(rod, 0.02, 1e-3, gravity=(0.0, -9.81, 0.0)).p)
    gait = cs.TravellingWave("bend_z", 2.0, 0.5, 1.0)
    imposed = cs.simulate(rod, 0.02, 1e-3, gait=gait, intervals=8)
    np.testing.assert_array_equal(imposed.p, cs.simulate_imposed(rod, gait, 0.02, 1e-3, intervals=8).p)
    with pytest.raises(ValueError, match="gait must be a locodyn.cosserat strain gait"):
        cs.simulate(rod, 0.02, 1e-3, gait=ld.gaits.sinusoid(0.1, 1.0))
