"""A soft rod clamped to a body of a rigid tree (locodyn.cosserat.simulate_attached).

Oracles: the rigid limit — at zero strain rate and the reference strain the rod is a rigid
cylinder, and the tree's rows of the coupled M and bias equal those of the Model with the
cylinder's analytic mass and inertia welded at the placement (the CRBA and RNEA, checked
against Pinocchio elsewhere), on a fixed, a free, a planar and a ball-jointed tree; a very stiff
rod's arm motion against that rigid model integrated by RK4 on ld.aba; the world-clamp limit —
a tree with no joint carries the rod exactly as simulate_soft(clamp="base") with the placement
mapped (the residual at one state to round-off, the trajectories to the Newton tolerance); the
rod's internal wrench at the clamp against the tree's inverse dynamics (rnea − τ = J_cᵀ Λ(0));
a viscous rod on a spinning hub settling on the rotating rod's equilibrium (scipy's
solve_bvp); invariants: the energy balance E − E(0) − ∫ τ·v dt in gravity, second order in dt,
and the spatial momentum of a free-base tree with its rod in void.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_bvp
from scipy.spatial.transform import Rotation

import locodyn as ld
from locodyn.cosserat import (AttachedRod, Legendre, MuscleTorques, Rod, TipBody, Tendon,
                              simulate_attached)
from locodyn.cosserat import simulate_soft
from locodyn.cosserat.grid import GVSGrid

#: the tree's rows of M and of the bias at zero strain against the rigid model with the
#: cylinder's analytic inertia (the 2-point Gauss rule integrates X² exactly: round-off,
#: observed ≤ 5.0e-16 relative)
RIGID_TOL = 1e-10
#: a stiff rod (E = 1e12 Pa) on the arm against the rigid model by RK4 on ld.aba at dt/8 (its
#: own error 6e-15 rad): max |Δq_t| over 0.5 s at dt = 0.5 ms (rad; observed 3.3e-6, and 1.3e-5
#: at 1 ms: the generalised-α time error — at E = 1e9 Pa the gap is 1.3e-4 at either dt, the
#: rod's compliance)
STIFF_TOL = 1e-5
#: its order between dt = 1 and 0.5 ms (observed 1.99)
STIFF_ORDER = 1.8
#: world clamp: the residual of a tree with no joint against the clamped rod's at one state,
#: with a tip body, a tendon and tip loads, relative to the scale of its terms (observed 5e-17)
CLAMP_TOL = 1e-12
#: the trajectories: different Newton iterates, each step converged to NEWTON_TOL of its terms'
#: scale (observed max |Δq| 4.3e-9 relative to max |q|, sections 1.1e-10 L, internal wrench
#: 7.2e-9 relative, energies ≤ 1.4e-10 of the energy scale; with a tendon, muscles and tip loads
#: 3.3e-9, 1.3e-10 L, 4.2e-9, ≤ 2.1e-10)
CLAMP_TRAJECTORY_TOL = 3e-8
#: energy balance max |E − E(0) − W_τ| / max |V_g| over 0.4 s at dt = 0.5 ms, ρ∞ = 1
#: (observed 1.6e-6; 2.9e-5 at 2 ms)
ENERGY_RTOL = 1e-5
#: its order between dt = 2, 1, 0.5 ms (generalised-α: 2; observed 2.14, 2.02)
ENERGY_ORDER = 1.8
#: the same through a ball joint over 0.3 s at dt = 1 ms (observed 7.1e-6; 2.9e-5 at 2 ms:
#: order 2.03)
BALL_ENERGY_RTOL = 3e-5
#: a free-base tree with its rod in void: max |μ(t) − μ(0)| / max |μ| over 0.3 s (observed
#: 8.2e-6 at dt = 2 ms, 3.3e-5 at 4 ms; generalised-α is not momentum-preserving: the drift
#: falls with dt)
MOMENTUM_RTOL = 3e-5
#: its order between dt = 4 and 2 ms (observed 1.98)
MOMENTUM_ORDER = 1.8

#: the rod's wrench at the clamp (RodTrajectory.internal_wrench at X = 0, the distal balance of
#: wrench.py) against the tree's inverse dynamics rnea(q, v, v̇) − τ = J_cᵀ Λ(0), relative
#: (observed 1.3e-14 at t = 0, ≤ 3.9e-10 after: the Newton tolerance of each step)
WRENCH_TOL = 1e-8

#: a viscous stretch-only rod on a hub spinning at 5 rad/s, after 0.4 s: the sections' radii
#: against scipy's solve_bvp of the rotating rod's equilibrium (m; observed 1.2e-8 over a
#: 7.3e-4 m stretch, Legendre(4)), and its axial force (observed 5.4e-9 relative)
SPIN_TOL = 1e-7
SPIN_FORCE_RTOL = 1e-7

L, RADIUS, RHO = 0.4, 0.02, 1000.0
PLACEMENT = (Rotation.from_rotvec([0.2, -0.4, 0.9]).as_matrix(), np.array([0.4, 0.03, 0.05]))


def _arm(base="fixed", ball=False, rod_body=False):
    """A 3-joint arm (revolute z, revolute y, prismatic x; or a ball joint second) on a fixed or
    free base; with ``rod_body`` the rod's cylinder welded to link_3 at PLACEMENT (link_3's
    inertia and the cylinder's combined by the parallel-axis rule)."""
    b = ld.ModelBuilder(f"arm_{base}", base=base)
    b.add_base("base", mass=3.0, com=(0.0, 0.0, 0.05), inertia=np.diag([0.02, 0.03, 0.04]))
    b.add_body("link_1", parent="base", joint="revolute", axis=(0, 0, 1), xyz=(0, 0, 0.1),
               mass=1.0, com=(0.25, 0, 0), inertia=np.diag([1e-3, 2e-2, 2e-2]))
    b.add_body("link_2", parent="link_1", joint="spherical" if ball else "revolute",
               axis=(0, 1, 0), xyz=(0.5, 0, 0), mass=0.5, com=(0.2, 0.01, 0),
               inertia=np.diag([3e-3, 1e-2, 1.2e-2]))
    mass, com, inertia = 0.3, np.array([0.1, 0.0, 0.0]), np.diag([1e-4, 1e-3, 1e-3])
    if rod_body:
        mass, com, inertia = _welded(mass, com, inertia)
    b.add_body("link_3", parent="link_2", joint="prismatic", axis=(1, 0, 0), xyz=(0.1, 0, 0),
               mass=mass, com=com, inertia=inertia)
    return b.build()


def _welded(mass, com, inertia):
    """(m, c, I_c) of a body (link_3's frame) with the rod's cylinder welded at PLACEMENT."""
    R, p = PLACEMENT
    m_r, I_r = _cylinder()
    c_r = p + R @ np.array([L / 2, 0.0, 0.0])
    m = mass + m_r
    c = (mass * com + m_r * c_r) / m

    def shifted(m_i, c_i, I_i):
        # I about c = I_i + m_i (|d|² 1 − d dᵀ), d = c_i − c
        d = c_i - c
        return I_i + m_i * (d @ d * np.eye(3) - np.outer(d, d))
    return m, c, shifted(mass, com, inertia) + shifted(m_r, c_r, R @ I_r @ R.T)


def _cylinder():
    """The rod's analytic mass (kg) and inertia about its centre (kg m²), axis along x."""
    m = RHO * np.pi * RADIUS ** 2 * L
    lateral = m * (3 * RADIUS ** 2 + L ** 2) / 12
    return m, np.diag([0.5 * m * RADIUS ** 2, lateral, lateral])


def _rod(young=1e6, modes=None):
    modes = modes or {"stretch": Legendre(1), "bend_y": Legendre(2), "bend_z": Legendre(2),
                      "torsion": Legendre(1)}
    return Rod(L, radius=RADIUS, density=RHO, young=young, poisson=0.5, modes=modes)


@pytest.mark.parametrize("base, ball", [("fixed", False), ("free", False), ("planar", False),
                                        ("fixed", True)])
def test_rigid_limit_mass_matrix_and_bias_equal_the_rigid_model(base, ball):
    model = _arm(base, ball)
    rigid = _arm(base, ball, rod_body=True)
    attached = AttachedRod(model, _rod(), "link_3", PLACEMENT)
    rng = np.random.default_rng(3)
    q = model.random_configuration(rng)
    v = rng.normal(size=model.nv)
    zero = np.zeros(attached.n)
    M = attached.mass_matrix(q, zero)
    h = attached.bias(q, v, zero, zero)
    M_rigid = ld.crba(rigid, q)
    h_rigid = ld.rnea(rigid, q, v, np.zeros(rigid.nv))
    nv = model.nv
    assert np.abs(M[:nv, :nv] - M_rigid).max() < RIGID_TOL * np.abs(M_rigid).max()
    assert np.abs(h[:nv] - h_rigid).max() < RIGID_TOL * np.abs(h_rigid).max()
    # M symmetric positive definite; the residual is M v̇ + h at any v̇ (it is linear in v̇)
    assert np.abs(M - M.T).max() < RIGID_TOL * np.abs(M).max()
    assert np.linalg.eigvalsh(M).min() > 0.0


def _rk4_rigid(model, q, v, torque, dt, steps):
    """RK4 on q̇ = v, v̇ = aba(q, v, τ(t)) of a fixed-base Model with one-dof joints."""
    out = [q.copy()]
    t = 0.0
    for _ in range(steps):
        def f(t, q, v):
            return v, ld.aba(model, q, v, torque(t))
        k1 = f(t, q, v)
        k2 = f(t + dt / 2, q + dt / 2 * k1[0], v + dt / 2 * k1[1])
        k3 = f(t + dt / 2, q + dt / 2 * k2[0], v + dt / 2 * k2[1])
        k4 = f(t + dt, q + dt * k3[0], v + dt * k3[1])
        q = q + dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        v = v + dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        t += dt
        out.append(q.copy())
    return np.array(out)


def test_a_stiff_rod_moves_the_arm_as_the_rigid_body():
    model = _arm()
    rigid = _arm(rod_body=True)
    modes = {"bend_y": Legendre(1), "bend_z": Legendre(1)}
    q0, v0 = np.array([0.3, -0.4, 0.05]), np.array([1.0, -0.5, 0.1])

    def torque(t):
        return np.array([0.4 * np.sin(6 * t), 0.3 * np.cos(4 * t), 0.2 * np.sin(3 * t)])

    dt, duration = 1e-3, 0.5
    ref = _rk4_rigid(rigid, q0, v0, torque, dt / 8, int(round(duration / dt)) * 8)[::8]
    gaps = []
    for h in (dt, dt / 2):
        tr = simulate_attached(model, _rod(1e12, modes), duration, h, body="link_3",
                               placement=PLACEMENT, q0=q0, v0=v0, rho_inf=0.5,
                               torques=lambda t, q, v: torque(t), output_every=round(dt / h))
        gaps.append(np.abs(tr.tree_q - ref).max())
    assert gaps[1] < STIFF_TOL
    # the gap is the integrator's: second order in dt
    assert np.log2(gaps[0] / gaps[1]) > STIFF_ORDER, gaps


def _stand():
    """A fixed tree with no joint: the rod is clamped to the world at PLACEMENT."""
    b = ld.ModelBuilder("stand", base="fixed")
    b.add_base("support", mass=2.0)
    return b.build()


TIP = TipBody(0.05, np.diag([1e-5, 2e-5, 2e-5]), [0.01, 0.0, 0.005])
#: dead tip loads (world frame) and a follower wrench (tip frame)
TIP_FORCE, TIP_TORQUE = np.array([0.1, -0.2, 0.05]), np.array([0.0, 0.01, -0.02])
TIP_WRENCH = np.array([0.05, 0.0, 0.1, 0.01, 0.0, 0.0])


def test_world_clamp_residual_is_the_clamped_rods():
    rod = _rod(2e5)
    attached = AttachedRod(_stand(), rod, "support", PLACEMENT, tip_body=TIP,
                           actuators=[Tendon((0.01, 0.0), 0.7)], tip_force=TIP_FORCE,
                           tip_torque=TIP_TORQUE, tip_wrench=TIP_WRENCH)
    rng = np.random.default_rng(5)
    q, qdot, qdd = (0.3 * rng.normal(size=attached.n) for _ in range(3))
    r, scale, _ = attached.residual(np.zeros(0), np.zeros(0), q, qdot, qdd, np.zeros(0),
                                    np.array([0.7]))
    # the clamped rod's r = M q̈ + b + K q + D q̇ + A − Q with gravity in the clamp frame
    from locodyn.cosserat.actuation import actuation_force

    grid = GVSGrid(rod, 8, TIP, base="clamped")
    R = PLACEMENT[0]
    M, b, Q, _ = grid.evaluate(q, qdot, R.T @ np.array([0, 0, -9.81]),
                               np.r_[R.T @ TIP_FORCE, R.T @ TIP_TORQUE], TIP_WRENCH)
    A, _ = actuation_force(grid, [Tendon((0.01, 0.0), 0.7)], q, 0.0)
    expected = M @ qdd + b + grid.K @ q + grid.D @ qdot + A - Q
    assert np.abs(r - expected).max() < CLAMP_TOL * scale


@pytest.mark.parametrize("actuated", [False, True])
def test_world_clamp_trajectory_is_simulate_softs(actuated):
    rod = _rod(2e5)
    R, p = PLACEMENT
    q0 = np.zeros(rod.basis.size)
    q0[3] = 0.5  # a bend
    # a tendon pulled in time, a muscle wave and tip loads (their works and energies recorded)
    drive = dict(actuators=[Tendon((0.0, 0.01), lambda t: 2.0 * t)],
                 muscles=MuscleTorques(0.2, 1.0, 2e-3, ramp_up_time=0.1),
                 tip_wrench=TIP_WRENCH) if actuated else {}
    world = dict(tip_force=TIP_FORCE, tip_torque=TIP_TORQUE) if actuated else {}
    clamp = dict(tip_force=R.T @ TIP_FORCE, tip_torque=R.T @ TIP_TORQUE) if actuated else {}
    a = simulate_attached(_stand(), rod, 0.3, 2e-3, body="support", placement=PLACEMENT,
                          rod_q0=q0, tip_body=TIP, **drive, **world)
    c = simulate_soft(rod, 0.3, 2e-3, gravity=R.T @ np.array([0, 0, -9.81]), clamp="base",
                      q0=q0, tip_body=TIP, **drive, **clamp)
    assert np.abs(a.q - c.q).max() < CLAMP_TRAJECTORY_TOL * np.abs(c.q).max()
    # the sections: p_world = p + R p_clamp
    assert np.abs(a.p - (p + c.p @ R.T)).max() < CLAMP_TRAJECTORY_TOL * L
    np.testing.assert_allclose(a.head_p, np.broadcast_to(p, a.head_p.shape), atol=0, rtol=0)
    # the internal wrench (the clamp's motion as a free head's at rest) and the energies
    assert np.abs(a.internal_wrench - c.internal_wrench).max() \
        < CLAMP_TRAJECTORY_TOL * np.abs(c.internal_wrench).max()
    scale = np.abs(c.energy["elastic"]).max() + np.abs(c.energy["kinetic"]).max()
    for name in ("elastic", "kinetic") + (("tendon", "muscle_work") if actuated else ()):
        assert np.abs(a.energy[name] - c.energy[name]).max() < CLAMP_TRAJECTORY_TOL * scale, name
    if actuated:
        # −Fᵀ p_L in the world and in the clamp frame differ by the constant −Fᵀ p
        gap = a.energy["load"] - c.energy["load"]
        assert np.abs(gap + TIP_FORCE @ p).max() < CLAMP_TRAJECTORY_TOL * scale


def _energy_error(dt):
    model = _arm()
    tr = simulate_attached(model, _rod(), 0.4, dt, body="link_3", placement=PLACEMENT,
                           q0=[0.3, -0.4, 0.05], v0=[1.0, -0.5, 0.1], rho_inf=1.0,
                           torques=lambda t, q, v: np.array([0.4 * np.sin(6 * t),
                                                             0.3 * np.cos(4 * t), 0.0]))
    e = tr.energy
    E = e["kinetic"] + e["gravity"] + e["elastic"] - e["torque_work"]
    return np.abs(E - E[0]).max() / np.abs(e["gravity"]).max()


def test_energy_balance_is_second_order_in_dt():
    errors = [_energy_error(dt) for dt in (2e-3, 1e-3, 5e-4)]
    assert errors[-1] < ENERGY_RTOL
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert orders.min() > ENERGY_ORDER, (errors, orders)


def test_energy_balance_through_a_ball_joint_is_second_order_in_dt():
    # the ball joint's quaternion steps on SO(3) (Model.integrate), its rates in the body frame
    model = _arm("fixed", ball=True)
    q0 = model.neutral()
    q0[0] = 0.3
    errors = []
    for dt in (2e-3, 1e-3):
        tr = simulate_attached(model, _rod(), 0.3, dt, body="link_3", placement=PLACEMENT,
                               q0=q0, v0=[1.0, 0.5, -0.8, 1.2, 0.1], rho_inf=1.0,
                               torques=lambda t, q, v: np.array([0.4 * np.sin(6 * t), 0.1, -0.1,
                                                                 0.2 * np.cos(4 * t), 0.0]))
        e = tr.energy
        E = e["kinetic"] + e["gravity"] + e["elastic"] - e["torque_work"]
        errors.append(np.abs(E - E[0]).max() / np.abs(e["gravity"]).max())
        # the quaternion stays a unit one
        assert np.abs(np.linalg.norm(tr.tree_q[:, 1:5], axis=1) - 1.0).max() < RIGID_TOL
    assert errors[-1] < BALL_ENERGY_RTOL
    assert np.log2(errors[0] / errors[1]) > ENERGY_ORDER, errors


def _momentum_drift(dt):
    model = _arm("free")
    v0 = np.array([0.1, -0.2, 0.05, 0.3, -0.2, 0.5, 1.0, -0.5, 0.1])
    tr = simulate_attached(model, _rod(), 0.3, dt, body="link_3", placement=PLACEMENT,
                           v0=v0, gravity=np.zeros(3), rho_inf=0.9,
                           torques=lambda t, q, v: np.r_[np.zeros(6), -2.0 * v[6:] ])
    mu = tr.momentum
    return np.abs(mu - mu[0]).max() / np.abs(mu).max()


def test_the_trajectory_records_the_tree_and_saves_it(tmp_path):
    model = _arm()
    tr = simulate_attached(model, _rod(), 0.02, 2e-3, body="link_3", placement=PLACEMENT,
                           q0=[0.3, -0.4, 0.05], torques=[0.1, 0.2, 0.3], output_every=5)
    assert tr.tree_q.shape == (3, 3) and tr.tree_v.shape == (3, 3) and tr.p.shape[0] == 3
    np.testing.assert_array_equal(tr.tree_torque, np.tile([0.1, 0.2, 0.3], (3, 1)))
    # the X = 0 section is the clamp frame: link_3's pose composed with the placement
    H = ld.frame_pose(model, tr.tree_q[-1], "link_3")
    assert np.abs(tr.p[-1, 0] - (H[:3, 3] + H[:3, :3] @ PLACEMENT[1])).max() < RIGID_TOL
    assert np.abs(tr.R[-1, 0] - H[:3, :3] @ PLACEMENT[0]).max() < RIGID_TOL
    tr.save(tmp_path / "attached.npz")
    back = type(tr).load(tmp_path / "attached.npz")
    np.testing.assert_array_equal(back.tree_q, tr.tree_q)
    np.testing.assert_array_equal(back.energy["torque_work"], tr.energy["torque_work"])


def test_momentum_of_a_free_tree_with_its_rod_is_conserved_in_void():
    drifts = [_momentum_drift(dt) for dt in (4e-3, 2e-3)]
    assert drifts[-1] < MOMENTUM_RTOL
    assert np.log2(drifts[0] / drifts[1]) > MOMENTUM_ORDER, drifts


def test_the_rods_wrench_at_the_clamp_is_the_trees_inverse_dynamics():
    # a free base: J_cᵀ (9, 6) has full column rank, so all six components are checked
    model = _arm("free")
    R, p = PLACEMENT
    v0 = np.array([0.1, -0.2, 0.05, 0.3, -0.2, 0.5, 1.0, -0.5, 0.1])
    tr = simulate_attached(model, _rod(), 0.05, 2e-3, body="link_3", placement=PLACEMENT,
                           v0=v0, tip_body=TIP, output_every=5,
                           torques=lambda t, q, v: np.r_[np.zeros(6), 0.3, -0.2, 0.1])
    Lam0 = tr.internal_wrench[:, 0]
    for i in range(tr.t.shape[0]):
        q, v, a = tr.tree_q[i], tr.tree_v[i], tr.tree_acceleration[i]
        lhs = ld.rnea(model, q, v, a) - tr.tree_torque[i]
        # J_c = Ad_{g_bc}⁻¹ J_b, (Ad⁻¹ J)_v = Rᵀ (J_v − p × J_ω), (Ad⁻¹ J)_ω = Rᵀ J_ω
        J_b = ld.frame_jacobian(model, q, "link_3", "body")
        J_c = np.vstack([R.T @ (J_b[:3] - np.cross(p, J_b[3:].T).T), R.T @ J_b[3:]])
        assert np.abs(lhs - J_c.T @ Lam0[i]).max() < WRENCH_TOL * np.abs(lhs).max()
        # and the clamp's acceleration is the body frame's: η̇₀ = J_c v̇ + J̇_c v
        assert np.abs(tr.head_twist[i] - J_c @ v).max() < RIGID_TOL


def test_a_rod_on_a_spinning_hub_settles_on_the_stretched_equilibrium():
    # a hub of 1e6 kg m² about z spinning at 5 rad/s carries a viscous stretch-only rod along its
    # radius; in the rotating frame the rod settles where N' = −ρA ω² x, x' = 1 + N/EA,
    # x(0) = r_h, N(L) = 0 (the centrifugal load through J̇_c v of the clamp)
    young, omega, hub = 1e6, 5.0, 0.1
    b = ld.ModelBuilder("hub", base="fixed", gravity=(0.0, 0.0, 0.0))
    b.add_base("ground", mass=0.0)
    b.add_body("hub", parent="ground", joint="revolute", axis=(0, 0, 1), mass=10.0,
               inertia=np.diag([1e6, 1e6, 1e6]))
    rod = Rod(L, radius=RADIUS, density=RHO, young=young, poisson=0.5, viscosity=3e3,
              modes={"stretch": Legendre(4)})
    tr = simulate_attached(b.build(), rod, 0.4, 2e-3, body="hub",
                           placement=(np.eye(3), np.array([hub, 0.0, 0.0])), v0=[omega],
                           output_every=10)
    A = np.pi * RADIUS ** 2
    w = tr.tree_v[-1, 0]

    def f(X, y):
        return np.vstack([1.0 + y[1] / (young * A), -RHO * A * w ** 2 * y[0]])
    X = np.linspace(0.0, L, 50)
    sol = solve_bvp(f, lambda ya, yb: np.array([ya[0] - hub, yb[1]]), X,
                    np.vstack([hub + X, np.zeros_like(X)]), tol=1e-12)
    assert sol.status == 0
    x, N = sol.sol(tr.X)
    # the sections' distance to the axis, and the axial force Λ_x (the internal wrench)
    assert np.abs(np.linalg.norm(tr.p[-1, :, :2], axis=1) - x).max() < SPIN_TOL
    assert np.abs(tr.internal_wrench[-1, :, 0] - N).max() < SPIN_FORCE_RTOL * np.abs(N).max()
    assert np.abs(tr.p[:, :, 2]).max() == 0.0


def test_bad_input_is_named():
    model, rod = _arm(), _rod()
    with pytest.raises(ld.UnknownNameError, match=r"no body 'link_9'.*'link_3'"):
        simulate_attached(model, rod, 0.1, 1e-3, body="link_9")
    with pytest.raises(ValueError, match=r"placement: R must be a rotation"):
        AttachedRod(model, rod, "link_3", (2 * np.eye(3), np.zeros(3)))
    with pytest.raises(ValueError, match=r"placement must be \(R \(3, 3\)"):
        AttachedRod(model, rod, "link_3", (np.eye(3), np.zeros(2)))
    with pytest.raises(ValueError, match=r"q0 must be 3 finite numbers \(the size of q of the "
                                         r"model 'arm_fixed'\), found shape \(2,\)"):
        simulate_attached(model, rod, 0.1, 1e-3, body="link_3", q0=[0.0, 1.0])
    with pytest.raises(ValueError, match=r"rod_q0 must be 10 finite numbers \(the size of the "
                                         r"rod's strain modes\)"):
        simulate_attached(model, rod, 0.1, 1e-3, body="link_3", rod_q0=np.zeros(3))
    with pytest.raises(ValueError, match=r"torques\(t, q, v\) must return 3 finite numbers"):
        simulate_attached(model, rod, 0.1, 1e-3, body="link_3", torques=lambda t, q, v: [0.0])
    with pytest.raises(ValueError, match=r"torques must be None, 3 finite numbers"):
        simulate_attached(model, rod, 0.1, 1e-3, body="link_3", torques="strong")
    with pytest.raises(ValueError, match=r"model must be a locodyn.Model"):
        simulate_attached(rod, rod, 0.1, 1e-3, body="link_3")
    with pytest.raises(ValueError, match=r"rho_inf must be in \[0, 1\]"):
        simulate_attached(model, rod, 0.1, 1e-3, body="link_3", rho_inf=2.0)
    with pytest.raises(ValueError, match=r"body must be the name of a body of model 'arm_fixed'"):
        AttachedRod(model, rod, 3)
    with pytest.raises(ValueError, match=r"tip_body must be a TipBody or None"):
        AttachedRod(model, rod, "link_3", tip_body=1.0)
    with pytest.raises(ValueError, match=r"output_every must be an integer ≥ 1"):
        simulate_attached(model, rod, 0.1, 1e-3, body="link_3", output_every=0)
    with pytest.raises(ValueError, match=r"v of the model 'arm_fixed'"):
        AttachedRod(model, rod, "link_3").bias(None, np.zeros(2), None, None)
