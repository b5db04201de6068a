"""simulate(..., constraints=...): the compiled constraint stage (locodyn.constraints.stage) against
closed forms and an independent integration of the multiplier dynamics.

Oracles: Freudenstein's position solution of the four-bar; the closed-form reduced equations of
the Chaplygin sleigh (u̇ = a ω², ω̇ = −m a u ω / (I + m a²)); the forward locomotion kinematics
of the 3-link wheeled snake (its kinematic connection integrated on SE(2)); SciPy's DOP853 on
:func:`locodyn.constrained_dynamics` (the KKT system on M(q), solved by SVD: another algorithm).
Invariants: the loop's drift, the energy balance (ideal constraints do no work), zero lateral slip.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import locodyn as ld
from locodyn.constraints import (
    Loop,
    builtin_constraints,
    constrained_dynamics,
    constraint_jacobian,
    constraint_residual,
    kinematic_connection,
)
from locodyn.model.builtin.constrained import four_bar_configuration, freudenstein_rocker_angle

#: RK4 at dt = 1e-3 on these smooth motions, against the tight DOP853 integration
TRAJECTORY_TOL = 1e-7
#: loop drift and energy balance of RK4 at dt = 1e-3 over 3 s of a crank turning three times
#: (measured 1.8e-9 m and 3.2e-10 J; the loop's work 2.9e-9 J)
DRIFT_TOL = 5e-9
ENERGY_TOL = 1e-8
#: with the projection after every step: the loop residual and J_c v over a 10 s run (the
#: projection's own tolerance is 1e-13; one step's drift after it is RK4's, ~1e-13 here)
PROJECTED_DRIFT_TOL = 1e-11
#: velocity-level rows (wheels) along the run: the integrator keeps J_c v = 0 to its accuracy
SLIP_TOL = 1e-10
#: two programs with the same constraints and different redundant rows
SAME_TOL = 1e-12
FOUR_BAR = dict(a=0.1, b=0.35, c=0.3, d=0.4)


def _closed_velocity(model, cs, q, rate):
    """v (nv,) in ker J_c(q), its first entry ``rate``."""
    n = np.linalg.svd(constraint_jacobian(model, cs, q)[0])[2][-1]
    return n * rate / n[0]


@pytest.fixture(scope="module")
def four_bar():
    model = ld.load("four_bar", gravity=(0.0, -9.81, 0.0))
    cs = builtin_constraints(model)
    q0 = four_bar_configuration(model, 0.4)
    v0 = _closed_velocity(model, cs, q0, 2.0)
    # a constant crank torque against a crank damper: the crank turns at up to 8 rad/s
    kw = dict(duration=3.0, dt=1e-3, tau=np.array([1.0, 0.0, 0.0]), damping={"crank": 0.15})
    return model, cs, q0, v0, kw, ld.simulate(model, q0, v0, constraints=cs, **kw)


def test_four_bar_rocker_follows_freudenstein(four_bar):
    model, cs, q0, v0, kw, tr = four_bar
    a, b, c, d = FOUR_BAR.values()
    theta = tr.q[:, 0]
    assert theta[-1] - theta[0] > 2 * np.pi, "the crank should turn through more than a revolution"
    B = ld.forward_kinematics(model, tr.q)[:, model.body_index("rocker"), :2, 3]
    phi = np.arctan2(B[:, 1], B[:, 0] - d)
    closed = freudenstein_rocker_angle(a, b, c, d, theta, branch=1)
    wrap = (phi - closed + np.pi) % (2 * np.pi) - np.pi
    assert np.max(np.abs(wrap)) < 10 * DRIFT_TOL / c, np.max(np.abs(wrap))
    drift = max(np.max(np.abs(constraint_residual(model, cs, q).phi)) for q in tr.q)
    assert drift < DRIFT_TOL, drift


def test_four_bar_energy_balance_and_no_constraint_work(four_bar):
    *_, tr = four_bar
    assert np.max(np.abs(tr.energy_residual())) < ENERGY_TOL
    # the loop's forces (counted with the external ones) do no work on the constrained motion
    assert np.max(np.abs(tr.external_work)) < ENERGY_TOL
    assert np.max(np.abs(tr.joint_work)) > 0.1, "the case exchanges no energy"
    assert tr.multipliers.shape == (len(tr), 3) and tr.constraint_rows[0] == "Loop(rocker, ground).x"


def test_four_bar_matches_the_multiplier_dynamics(four_bar):
    """Against SciPy's DOP853 on constrained_dynamics (KKT on M(q) by SVD) with the same torques."""
    model, cs, q0, v0, kw, tr = four_bar
    c = kw["damping"]["crank"]

    def f(t, y):
        q, v = y[:3], y[3:]
        tau = np.array([1.0 - c * v[0], 0.0, 0.0])
        return np.r_[v, constrained_dynamics(model, cs, q, v, tau).vdot]

    sol = solve_ivp(f, (0.0, 1.0), np.r_[q0, v0], method="DOP853", rtol=1e-12, atol=1e-12, t_eval=tr.t[:1001])
    assert sol.success
    np.testing.assert_allclose(tr.q[:1001], sol.y[:3].T, rtol=0, atol=TRAJECTORY_TOL)
    np.testing.assert_allclose(tr.v[:1001], sol.y[3:].T, rtol=0, atol=10 * TRAJECTORY_TOL)
    # the multipliers are the loop's force: the same as the KKT solve's
    lam = constrained_dynamics(model, cs, tr.q[500], tr.v[500], np.array([1.0 - c * tr.v[500, 0], 0, 0])).lam
    np.testing.assert_allclose(tr.multipliers[500], lam, rtol=0, atol=1e-9 * max(1.0, np.abs(lam).max()))


def test_four_bar_in_a_viscous_fluid_matches_the_multiplier_dynamics(four_bar):
    """Constraints and a force model together (the rollout's constrained stage with the force
    program): the four-bar with ViscousDrag on its links against SciPy's DOP853 on
    constrained_dynamics with the drag's wrenches (ViscousDrag.wrenches, the Python law) as
    fext. The drag takes a visible share of the energy, so a stage that dropped it would miss."""
    model, cs, q0, v0, kw, _ = four_bar
    drag = ld.forces.ViscousDrag(linear=0.8, angular=0.05)
    tr = ld.simulate(model, q0, v0, constraints=cs, forces=[drag], **dict(kw, duration=1.0))
    c = kw["damping"]["crank"]

    from locodyn.algorithms.kinematics import body_twists, local_transforms

    ints, reals = model.kernel_tree

    def f(t, y):
        q, v = y[:3], y[3:]
        B_v_B = body_twists(ints, reals, *local_transforms(ints, reals, q), v)
        fext = drag.wrenches(model, t, ld.forward_kinematics(model, q), B_v_B)
        tau = np.array([1.0 - c * v[0], 0.0, 0.0])
        return np.r_[v, constrained_dynamics(model, cs, q, v, tau, fext=fext).vdot]

    sol = solve_ivp(f, (0.0, 1.0), np.r_[q0, v0], method="DOP853", rtol=1e-12, atol=1e-12, t_eval=tr.t)
    assert sol.success
    np.testing.assert_allclose(tr.q, sol.y[:3].T, rtol=0, atol=TRAJECTORY_TOL)
    np.testing.assert_allclose(tr.v, sol.y[3:].T, rtol=0, atol=10 * TRAJECTORY_TOL)
    assert -tr.external_work[-1] > 0.05 * tr.joint_work[-1] > 0.0  # the drag mattered
    assert abs(tr.energy_residual()).max() < ENERGY_TOL


def test_dependent_rows_give_the_same_motion(four_bar):
    """The loop given twice: its rows are dependent (and the z row of a planar loop is zero): the
    pivoted solve gives them zero multipliers and the same motion."""
    model, cs, q0, v0, kw, tr = four_bar
    twice = ld.simulate(model, q0, v0, constraints=list(cs) + list(cs), **{**kw, "duration": 0.5})
    np.testing.assert_allclose(twice.q, tr.q[:501], rtol=0, atol=SAME_TOL)
    # the force is the same: the duplicate rows carry the other's share or nothing
    np.testing.assert_allclose(twice.multipliers[:, :3] + twice.multipliers[:, 3:], tr.multipliers[:501],
                               rtol=0, atol=SAME_TOL * max(1.0, np.abs(tr.multipliers).max()))


def test_chaplygin_sleigh_matches_the_reduced_equations():
    m, a, length, width = 2.0, 0.12, 0.5, 0.3
    model = ld.load("chaplygin_sleigh", mass=m, length=length, width=width, blade_offset=a)
    cs = builtin_constraints(model)
    I = m * (length ** 2 + width ** 2) / 12.0
    u0, w0, T = 0.3, 2.0, 3.0
    tr = ld.simulate(model, np.array([0.1, -0.3, 0.7]), np.array([u0, 0.0, w0]), duration=T, dt=1e-3,
                     constraints=cs)
    ref = solve_ivp(lambda t, y: [a * y[1] ** 2, -m * a * y[0] * y[1] / (I + m * a * a)], (0, T), [u0, w0],
                    method="DOP853", rtol=1e-12, atol=1e-12, t_eval=tr.t)
    np.testing.assert_allclose(tr.v[:, [0, 2]], ref.y.T, rtol=0, atol=TRAJECTORY_TOL)
    assert abs(tr.v[-1, 2]) < 0.5 * w0 and tr.v[-1, 0] > u0, "the case should turn its spin into speed"
    assert np.max(np.abs(tr.v[:, 1])) < SLIP_TOL
    E = tr.kinetic_energy
    assert np.max(np.abs(E - E[0])) < ENERGY_TOL * E[0]
    # the blade's lateral force m (a ω̇ + u ω) is the multiplier
    wdot = -m * a * tr.v[:, 0] * tr.v[:, 2] / (I + m * a * a)
    np.testing.assert_allclose(tr.multipliers[:, 0], m * (a * wdot + tr.v[:, 0] * tr.v[:, 2]), rtol=0,
                               atol=1e-8)


def test_wheeled_snake_simulated_equals_its_kinematics():
    """The 3-link wheeled snake under a gait away from r₁ = r₂: the constrained dynamics and the
    forward locomotion kinematics give the same base motion; no wheel slips sideways."""
    model = ld.load("wheeled_snake")
    cs = builtin_constraints(model)
    gait = ld.gaits.sinusoid([0.25, 0.25], [0.5, 0.5], [0.0, np.pi / 2], [0.35, -0.35])
    r0, rd0, _ = gait.evaluate(0.0)
    q0, v0 = model.neutral(), np.zeros(model.nv)
    q0[3:], v0[3:] = r0, rd0
    v0[:3] = -kinematic_connection(model, cs, r0) @ rd0
    T = 4.0
    tr = ld.simulate(model, q0, v0, duration=T, dt=1e-3, gait=gait, constraints=cs)
    kin = ld.forward_locomotion_kinematics(model, cs, gait, T, steps=4000)
    np.testing.assert_allclose(tr.q, kin.q, rtol=0, atol=1e-6)
    slip = max(np.max(np.abs(constraint_jacobian(model, cs, q)[0] @ v)) for q, v in zip(tr.q[::50], tr.v[::50]))
    assert slip < SLIP_TOL, slip
    assert np.hypot(*(tr.q[-1, :2] - tr.q[0, :2])) > 0.05, "the snake hardly moves"
    assert np.all(np.isfinite(tr.multipliers)) and np.abs(tr.tau).max() > 0.0


def test_stabilization_pulls_the_drift_back():
    """A coarse step drifts off the loop; Baumgarte's term (α = 20 /s) keeps it much closer."""
    model = ld.load("four_bar", gravity=(0.0, -9.81, 0.0))
    cs = builtin_constraints(model)
    q0 = four_bar_configuration(model, 0.4)
    v0 = _closed_velocity(model, cs, q0, 2.0)
    kw = dict(duration=3.0, dt=2e-2, tau=np.array([1.0, 0.0, 0.0]), damping={"crank": 0.15}, constraints=cs,
              projection=False)
    drift = [max(np.max(np.abs(constraint_residual(model, cs, q).phi))
                 for q in ld.simulate(model, q0, v0, stabilization=alpha, **kw).q) for alpha in (0.0, 20.0)]
    assert drift[1] < 0.1 * drift[0], drift


def test_projection_keeps_the_loop_closed_over_ten_seconds():
    """The issue's bound: a 10 s four-bar run at dt = 1 ms stays on its loop to 1e-8 m. The case
    of benchmarks/constraints.py (3 N m against 0.5 N m s: ~6 rad/s): without the projection the
    index-1 form drifts past that bound; with it the loop stays closed to round-off."""
    model = ld.load("four_bar", gravity=(0.0, -9.81, 0.0))
    cs = builtin_constraints(model)
    q0 = four_bar_configuration(model, 0.4)
    v0 = _closed_velocity(model, cs, q0, 2.0)
    kw = dict(duration=10.0, dt=1e-3, tau=np.array([3.0, 0.0, 0.0]), damping={"crank": 0.5}, constraints=cs)
    runs = {flag: ld.simulate(model, q0, v0, projection=flag, **kw) for flag in (False, True)}
    drift = {flag: max(np.max(np.abs(constraint_residual(model, cs, q).phi)) for q in tr.q[::10])
             for flag, tr in runs.items()}
    slip = max(np.max(np.abs(constraint_jacobian(model, cs, q)[0] @ v))
               for q, v in zip(runs[True].q[::10], runs[True].v[::10]))
    assert drift[True] < PROJECTED_DRIFT_TOL and slip < PROJECTED_DRIFT_TOL, (drift, slip)
    assert drift[False] > 1e-8, drift  # non-vacuity: the run without projection does drift
    # the projection moves the state by the one-step drift only: the motions agree to RK4's accuracy
    np.testing.assert_allclose(runs[True].q, runs[False].q, rtol=0, atol=10 * drift[False])
    # nor the energy balance (RK4's own residual at this speed: 7e-8 J of 0.33 J of joint work)
    residual = {flag: np.max(np.abs(tr.energy_residual())) for flag, tr in runs.items()}
    assert residual[True] < 1.1 * residual[False] + ENERGY_TOL, residual


def test_an_inconsistent_start_is_refused():
    model = ld.load("four_bar")
    cs = builtin_constraints(model)
    q0 = four_bar_configuration(model, 0.4)
    q0[2] += 0.01
    with pytest.raises(ValueError, match=r"row 'Loop\(rocker, ground\)\.[xy]' has φ\(q\) = .* locodyn.constraints.project"):
        ld.simulate(model, q0, np.zeros(3), duration=0.1, dt=0.01, constraints=cs)
    with pytest.raises(ValueError, match="stabilization"):
        ld.simulate(model, four_bar_configuration(model, 0.4), np.zeros(3), duration=0.1, dt=0.01, constraints=cs,
                    stabilization=-1.0)
    with pytest.raises(ValueError, match="projection must be True or False"):
        ld.simulate(model, four_bar_configuration(model, 0.4), np.zeros(3), duration=0.1, dt=0.01, constraints=cs,
                    projection="yes")
    wheel = ld.constraints.Wheel("crank", (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), rolling="crank", radius=0.05)
    with pytest.raises(ld.ModelError, match="the wheel lies flat"):
        ld.simulate(model, four_bar_configuration(model, 0.4), np.zeros(3), duration=0.1, dt=0.01,
                    constraints=[wheel])


def test_pivoted_multiplier_solve_against_numpy(rng):
    """solve_multipliers on J Jᵀ with dependent rows: A λ = rhs holds and the force Jᵀ λ equals
    that of NumPy's minimum-norm solution (the pseudo-inverse), although λ itself differs."""
    from locodyn.constraints.stage import solve_multipliers

    for m, rank in ((1, 1), (4, 4), (6, 3), (9, 5)):
        J = rng.normal(size=(rank, 7))
        J = np.vstack([J, rng.normal(size=(m - rank, rank)) @ J])[rng.permutation(m)]
        A, rhs = J @ J.T, J @ rng.normal(size=7)
        lam, L, order = np.zeros(m), np.zeros((m, m)), np.zeros(m, dtype=np.int64)
        assert solve_multipliers(A, rhs, lam, L, order) == rank
        scale = np.abs(rhs).max()
        np.testing.assert_allclose(A @ lam, rhs, rtol=0, atol=1e-10 * scale)
        np.testing.assert_allclose(J.T @ lam, J.T @ (np.linalg.pinv(A) @ rhs), rtol=0, atol=1e-10 * scale)


def test_each_wheel_force_is_recorded(tmp_path):
    """Trajectory.constraint_forces: each wheel's lateral force, from the multipliers, against the
    multipliers themselves (a wheel's single row: its force is λ along the axle, R e) and against
    contact_forces at one state; saved and loaded with the trajectory."""
    model = ld.load("wheeled_snake")
    cs = builtin_constraints(model)
    gait = ld.gaits.sinusoid([0.25, 0.25], [0.5, 0.5], [0.0, np.pi / 2], [0.35, -0.35])
    r0, rd0, _ = gait.evaluate(0.0)
    q0, v0 = np.zeros(model.nq), np.zeros(model.nv)
    q0[3:], v0[3:] = r0, rd0
    v0[:3] = -kinematic_connection(model, cs, r0) @ rd0
    tr = ld.simulate(model, q0, v0, duration=0.5, dt=1e-2, gait=gait, constraints=cs)
    assert [c.constraint for c in tr.constraint_forces] == [label.rsplit(".", 1)[0] for label in tr.constraint_rows]
    W_H_B = ld.forward_kinematics(model, tr.q)
    for k, force in enumerate(tr.constraint_forces):
        axle = cs[k].axle / np.linalg.norm(cs[k].axle)
        R = W_H_B[:, model.body_index(force.body), :3, :3]
        np.testing.assert_allclose(force.world, tr.multipliers[:, k:k + 1] * (R @ axle), rtol=0, atol=1e-12)
        np.testing.assert_allclose(np.einsum("nji,nj->ni", R, force.world), force.body_frame, rtol=0, atol=1e-12)
    one = ld.constraints.contact_forces(model, cs, tr.q[20], tr.multipliers[20])
    for single, history in zip(one, tr.constraint_forces):
        np.testing.assert_allclose(history.world[20], single.world, rtol=0, atol=1e-14)
        np.testing.assert_allclose(history.point[20], single.point, rtol=0, atol=1e-14)
    assert np.abs(tr.multipliers).max() > 0.0
    tr.save(tmp_path / "run.npz")
    back = ld.Trajectory.load(tmp_path / "run.npz")
    assert [c.constraint for c in back.constraint_forces] == [c.constraint for c in tr.constraint_forces]
    np.testing.assert_array_equal(back.constraint_forces[1].point, tr.constraint_forces[1].point)


def test_five_link_wheeled_snake_followers():
    """Five links, five wheels: over-constrained (rank 3 of 5 rows on the base), so only two
    joints can be driven; the other two follow by the compatibility conditions. The dynamics
    with the followers passive (their inertia and the constraints' multipliers decide nothing
    the kinematics does not) against the forward locomotion kinematics with followers."""
    model = ld.load("wheeled_snake", n_links=5)
    cs = builtin_constraints(model)
    leaders, followers = ["joint_1", "joint_2"], ["joint_3", "joint_4"]
    gait = ld.gaits.sinusoid([0.3, 0.3], [0.5, 0.5], [0.0, np.pi / 2], [0.3, -0.3], joint_names=leaders)
    rF0 = np.array([0.2, -0.1])
    T = 3.0
    kin = ld.forward_locomotion_kinematics(model, cs, gait, T, steps=3000, followers=followers, followers0=rF0)
    q0, v0 = kin.q[0], kin.v[0]
    tr = ld.simulate(model, q0, v0, duration=T, dt=1e-3, gait=gait, constraints=cs)
    # the 1e-6 (measured 8.6e-11: two RK4 integrations at 1 ms of the same motion)
    np.testing.assert_allclose(tr.q, kin.q, rtol=0, atol=1e-6)
    slip = max(np.max(np.abs(constraint_jacobian(model, cs, q)[0] @ v)) for q, v in zip(kin.q[::50], kin.v[::50]))
    assert slip < SLIP_TOL, slip
    assert np.ptp(kin.q[:, 5]) > 0.05 and np.hypot(*(kin.q[-1, :2] - kin.q[0, :2])) > 0.05, "nothing moves"
    # the extended connection at the start: (η, ṙ_F) = −𝒜 ṙ_L
    A = ld.kinematic_connection(model, cs, q0[3:], followers=followers)
    assert A.shape == (5, 2)
    np.testing.assert_allclose(-A @ v0[3:5], np.r_[v0[:3], v0[5:]], rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match="followers: model 'wheeled_snake' has no joint 'joint_9'"):
        ld.kinematic_connection(model, cs, q0[3:], followers=["joint_9"])
    with pytest.raises(ValueError, match="followers0 must be 2 finite values"):
        ld.forward_locomotion_kinematics(model, cs, gait, T, followers=followers, followers0=[0.0])


def _rolling_cart(rho=0.2, com=(0.1, 0.05, 0.0)):
    """A planar chassis, its CoM off the wheel, on one wheel at (0, 0, ρ) spinning about the
    chassis y axis: a rolling wheel (lateral and rolling rows) — the chassis turns about the
    contact and rolls, two dofs (θ and the spin φ)."""
    b = ld.ModelBuilder("cart", base="planar", gravity=(0, 0, -9.81))
    b.add_base("chassis", mass=3.0, com=com, inertia=np.diag([0.02, 0.03, 0.04]))
    b.add_body("wheel", parent="chassis", joint_name="spin", axis=(0, 1, 0), xyz=(0, 0, rho), mass=0.5,
               inertia=np.diag([0.002, 0.004, 0.002]))
    return b.build(), [ld.constraints.Wheel("wheel", (0, 0, 0), (0, 1, 0), rolling="spin", radius=rho)]


def test_rolling_wheel_simulated():
    """Rolling wheels in the compiled stage: against DOP853 on constrained_dynamics (KKT by SVD on
    the Python rows) for a cart turning about its wheel, against the closed form φ̈ = τ/(mρ² + I_w)
    for straight rolling; no slip, energy balance, the traction force recorded."""
    rho = 0.2
    model, cs = _rolling_cart(rho)
    q0 = np.array([0.3, -0.2, 0.9, 0.4])
    v0 = np.array([rho * 1.7, 0.0, 1.2, 1.7])  # rolls at 1.7 rad/s while turning at 1.2 rad/s
    tau, T = 0.3, 2.0
    tr = ld.simulate(model, q0, v0, duration=T, dt=1e-3, tau=np.array([tau]), constraints=cs)

    def f(t, y):
        q, v = y[:4], y[4:]
        c, s = np.cos(q[2]), np.sin(q[2])
        qd = np.r_[c * v[0] - s * v[1], s * v[0] + c * v[1], v[2], v[3]]
        return np.r_[qd, constrained_dynamics(model, cs, q, v, [tau]).vdot]

    ref = solve_ivp(f, (0, T), np.r_[q0, v0], method="DOP853", rtol=1e-12, atol=1e-12, t_eval=tr.t[::10])
    np.testing.assert_allclose(tr.q[::10], ref.y[:4].T, rtol=0, atol=TRAJECTORY_TOL)
    np.testing.assert_allclose(tr.v[::10], ref.y[4:].T, rtol=0, atol=10 * TRAJECTORY_TOL)
    slip = max(np.max(np.abs(constraint_jacobian(model, cs, q)[0] @ v)) for q, v in zip(tr.q[::20], tr.v[::20]))
    assert slip < SLIP_TOL, slip
    assert np.max(np.abs(tr.energy_residual())) < ENERGY_TOL
    assert np.ptp(tr.q[:, 2]) > 0.5, "the cart should turn"
    # the wheel's force: λ_ℓ ℓ + λ_f f at the contact, as contact_forces gives it at a state
    one = ld.constraints.contact_forces(model, cs, tr.q[700], tr.multipliers[700])[0]
    np.testing.assert_allclose(tr.constraint_forces[0].world[700], one.world, rtol=0, atol=1e-12)
    np.testing.assert_allclose(tr.constraint_forces[0].point[700, 2], 0.0, atol=1e-12)  # C on the ground

    # straight rolling, CoM over the wheel: x = ρ φ with φ̈ = τ / (m ρ² + I_w)
    model, cs = _rolling_cart(rho, com=(0.0, 0.0, 0.0))
    v0 = np.array([rho * 1.7, 0.0, 0.0, 1.7])
    tr = ld.simulate(model, q0, v0, duration=T, dt=1e-3, tau=np.array([tau]), constraints=cs)
    phidd = tau / (3.5 * rho**2 + 0.004)
    np.testing.assert_allclose(tr.q[:, 3], 0.4 + 1.7 * tr.t + 0.5 * phidd * tr.t**2, rtol=0, atol=1e-10)
    np.testing.assert_allclose(tr.multipliers[:, 1], 3.5 * rho * phidd, rtol=0, atol=1e-9)
