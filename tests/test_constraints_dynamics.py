"""Constrained dynamics (multipliers) against closed forms and invariants:

* the Chaplygin sleigh (built-in) integrated with SciPy against the closed-form reduced equations
  u̇ = a ω², ω̇ = −m a u ω / (I + m a²) (Neimark & Fufaev 1972; Bloch 2003 §1.7), integrated
  separately; its energy is conserved, its lateral slip stays zero, and its multiplier is the
  lateral force m (a ω̇ + u ω) of Newton's law for the CoM;
* the four-bar (built-in) driven by a crank torque under gravity: the rocker angle against
  Freudenstein's equation, the loop drift, the crank power against dE/dt (pointwise, by central
  differences) and the integrated work against E(t) − E(0);
* dependent rows (a duplicated loop) give the same v̇ and split multipliers (minimum norm);
  constraint_forces inverts constrained_dynamics; Baumgarte stabilisation removes drift.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import locodyn as ld
from locodyn.constraints import Wheel, constrained_dynamics, constraint_forces, constraint_jacobian, constraint_residual
from locodyn.constraints.builtin import builtin_constraints
from locodyn.model.builtin.constrained import four_bar_configuration, freudenstein_rocker_angle

#: DOP853 tolerances of every integration here
RTOL, ATOL = 1e-12, 1e-12
#: two integrations of the same motion (different equations) at RTOL, ATOL
TRAJECTORY_TOL = 1e-9
#: energy, lateral slip and multiplier identities along an integration at RTOL, ATOL
INVARIANT_TOL = 1e-10
#: the loop's position drift over the run (the issue's bound)
DRIFT_TOL = 1e-8
#: float64 identities at one state
EXACT_TOL = 1e-12
#: pointwise dE/dt by central differences of step 1e-6: truncation O(h²) ≈ 1e-12, rounding ≈ 1e-10
POWER_TOL = 1e-7


def _planar_qdot(q, v):
    """q̇ of a planar base: (ẋ, ẏ) = R(θ) (Vx, Vy), θ̇ = Ω, joints ṙ."""
    c, s = np.cos(q[2]), np.sin(q[2])
    return np.r_[c * v[0] - s * v[1], s * v[0] + c * v[1], v[2:]]


# --- Chaplygin sleigh ---------------------------------------------------------------------


@pytest.fixture(scope="module")
def sleigh():
    model = ld.load("chaplygin_sleigh", mass=2.0, length=0.5, width=0.3, blade_offset=0.12)
    return model, builtin_constraints(model)


def test_sleigh_matches_the_reduced_equations(sleigh):
    model, cs = sleigh
    m, a = 2.0, 0.12
    I = m * (0.5**2 + 0.3**2) / 12.0
    u0, w0, T = 0.3, 2.0, 3.0

    def full(t, y):
        q, v = y[:3], y[3:]
        return np.r_[_planar_qdot(q, v), constrained_dynamics(model, cs, q, v).vdot]

    def reduced(t, y):
        u, w = y
        return [a * w * w, -m * a * u * w / (I + m * a * a)]

    times = np.linspace(0.0, T, 61)
    y0 = np.r_[0.1, -0.3, 0.7, u0, 0.0, w0]
    sol = solve_ivp(full, (0, T), y0, method="DOP853", rtol=RTOL, atol=ATOL, t_eval=times)
    ref = solve_ivp(reduced, (0, T), [u0, w0], method="DOP853", rtol=RTOL, atol=ATOL, t_eval=times)
    q, v = sol.y[:3].T, sol.y[3:].T
    err = np.max(np.abs(v[:, [0, 2]] - ref.y.T))
    assert err < TRAJECTORY_TOL, err
    # the motion is not trivial: ω decays by more than half, u grows
    assert abs(v[-1, 2]) < 0.5 * w0 and v[-1, 0] > u0
    # no lateral slip at the blade, energy conserved
    assert np.max(np.abs(v[:, 1])) < INVARIANT_TOL
    E = np.array([ld.kinetic_energy(model, qk, vk) for qk, vk in zip(q, v)])
    assert np.max(np.abs(E - E[0])) / E[0] < INVARIANT_TOL
    # the reduced model's energy ½ (m u² + (I + m a²) ω²) is the same
    assert abs(E[0] - 0.5 * (m * u0**2 + (I + m * a * a) * w0**2)) < EXACT_TOL
    # the multiplier is the lateral force on the blade: m (a ω̇ + u ω)
    for qk, vk in zip(q[::10], v[::10]):
        out = constrained_dynamics(model, cs, qk, vk)
        u, w = vk[0], vk[2]
        assert abs(out.lam[0] - m * (a * out.vdot[2] + u * w)) < INVARIANT_TOL


# --- four-bar -----------------------------------------------------------------------------


@pytest.fixture(scope="module")
def four_bar():
    model = ld.load("four_bar", gravity=(0.0, -9.81, 0.0))
    return model, builtin_constraints(model)


def _closed_velocity(model, cs, q, crank_rate):
    """v (3,) in ker J_c with the crank at ``crank_rate``."""
    J, _ = constraint_jacobian(model, cs, q)
    n = np.linalg.svd(J)[2][-1]
    return n * crank_rate / n[0]


def _torque(t, v=None):
    """The crank torque (N m): a speed servo towards 6 rad/s plus a ripple, 0 on the other joints."""
    rate = 6.0 if v is None else v[0]
    return np.array([0.5 * (6.0 - rate) + 0.1 * np.sin(3.0 * t), 0.0, 0.0])


def _energy(model, q, v):
    return ld.kinetic_energy(model, q, v) + ld.potential_energy(model, q)


@pytest.fixture(scope="module")
def four_bar_run(four_bar):
    model, cs = four_bar
    q0 = four_bar_configuration(model, 0.4)
    v0 = _closed_velocity(model, cs, q0, 2.0)

    def f(t, y):
        q, v = y[:3], y[3:6]
        tau = _torque(t, v)
        return np.r_[v, constrained_dynamics(model, cs, q, v, tau).vdot, tau @ v]

    T = 2.0
    times = np.linspace(0.0, T, 201)
    sol = solve_ivp(f, (0, T), np.r_[q0, v0, 0.0], method="DOP853", rtol=RTOL, atol=ATOL, t_eval=times)
    assert sol.success
    return times, sol.y.T


def test_four_bar_rocker_follows_freudenstein(four_bar, four_bar_run):
    model, _ = four_bar
    times, y = four_bar_run
    a, b, c, d = 0.1, 0.35, 0.3, 0.4
    K1, K2, K3 = d / a, d / c, (a * a - b * b + c * c + d * d) / (2 * a * c)
    W_H_B = ld.forward_kinematics(model, y[:, :3])
    B = W_H_B[:, model.body_index("rocker"), :2, 3]
    theta = y[:, 0]
    phi = np.arctan2(B[:, 1], B[:, 0] - d)
    # K1 cos φ − K2 cos θ + K3 = cos(θ − φ)
    eq = K1 * np.cos(phi) - K2 * np.cos(theta) + K3 - np.cos(theta - phi)
    assert np.max(np.abs(eq)) < DRIFT_TOL * K1 / c, np.max(np.abs(eq))
    # and the explicit solution on the branch of the start
    closed = freudenstein_rocker_angle(a, b, c, d, theta, branch=1)
    wrap = (phi - closed + np.pi) % (2 * np.pi) - np.pi
    assert np.max(np.abs(wrap)) < DRIFT_TOL / c * 10, np.max(np.abs(wrap))
    # the crank turns through more than a revolution (a crank-rocker)
    assert theta[-1] - theta[0] > 2 * np.pi


def test_four_bar_loop_drift_and_power(four_bar, four_bar_run):
    model, cs = four_bar
    times, y = four_bar_run
    drift = max(np.max(np.abs(constraint_residual(model, cs, yk[:3]).phi)) for yk in y)
    assert drift < DRIFT_TOL, drift
    # E(t) − E(0) = W(t) = ∫ τ θ̇ dt (the loop's forces do no work)
    E = np.array([_energy(model, yk[:3], yk[3:6]) for yk in y])
    scale = np.max(np.abs(E - E[0])) + 1.0
    gap = np.max(np.abs(E - E[0] - y[:, 6])) / scale
    assert gap < INVARIANT_TOL * 10, gap
    # pointwise: dE/dt (central differences along q̇ = v, v̇) = τ θ̇
    h = 1e-6
    worst = 0.0
    for t, yk in zip(times[::20], y[::20]):
        q, v = yk[:3], yk[3:6]
        vdot = constrained_dynamics(model, cs, q, v, _torque(t, v)).vdot
        dE = (_energy(model, q + h * v, v + h * vdot) - _energy(model, q - h * v, v - h * vdot)) / (2 * h)
        worst = max(worst, abs(dE - _torque(t, v) @ v) / (1.0 + abs(_torque(t, v) @ v)))
    assert worst < POWER_TOL, worst


def test_dependent_rows_give_the_same_motion_and_split_multipliers(four_bar):
    model, cs = four_bar
    q = four_bar_configuration(model, 1.1)
    v = _closed_velocity(model, cs, q, -1.5)
    one = constrained_dynamics(model, cs, q, v, _torque(0.3))
    two = constrained_dynamics(model, cs + cs, q, v, _torque(0.3))
    assert one.rank == 2 and two.rank == 2
    assert np.max(np.abs(one.vdot - two.vdot)) < EXACT_TOL * 100
    # the minimum-norm multipliers share the load equally; the zero out-of-plane row carries none
    assert np.max(np.abs(two.lam - np.r_[one.lam, one.lam] / 2)) < EXACT_TOL * 100
    assert abs(one.lam[2]) < EXACT_TOL and one.residual < EXACT_TOL


def test_constraint_forces_invert_the_dynamics(four_bar, sleigh, rng):
    model, cs = four_bar
    q = four_bar_configuration(model, -0.8)
    v = _closed_velocity(model, cs, q, 1.3)
    tau = _torque(1.0)
    fwd = constrained_dynamics(model, cs, q, v, tau)
    inv = constraint_forces(model, cs, q, v, fwd.vdot, actuated=["crank"])
    assert np.max(np.abs(inv.tau - tau)) < 1e-10 and np.max(np.abs(inv.lam - fwd.lam)) < 1e-10
    assert inv.residual < 1e-10
    # the sleigh: nothing actuated, the blade force balances the motion
    model, cs = sleigh
    q, v = rng.normal(size=3), np.array([0.4, 0.0, -1.1])
    fwd = constrained_dynamics(model, cs, q, v)
    inv = constraint_forces(model, cs, q, v, fwd.vdot, actuated=[])
    assert abs(inv.lam[0] - fwd.lam[0]) < EXACT_TOL and inv.residual < EXACT_TOL


def test_baumgarte_pulls_a_perturbed_loop_back(four_bar):
    model, cs = four_bar
    q0 = four_bar_configuration(model, 0.4) + np.array([0.0, 2e-3, -1e-3])
    v0 = _closed_velocity(model, cs, q0, 1.0)
    phi0 = np.max(np.abs(constraint_residual(model, cs, q0).phi))

    def run(baumgarte):
        def f(t, y):
            return np.r_[y[3:], constrained_dynamics(model, cs, y[:3], y[3:], _torque(t, y[3:]), baumgarte=baumgarte).vdot]
        sol = solve_ivp(f, (0, 1.0), np.r_[q0, v0], method="DOP853", rtol=1e-10, atol=1e-10)
        return np.max(np.abs(constraint_residual(model, cs, sol.y[:3, -1]).phi))

    assert run(None) > 0.5 * phi0
    assert run((20.0, 20.0)) < 1e-3 * phi0
    with pytest.raises(ValueError, match="baumgarte"):
        constrained_dynamics(model, cs, q0, v0, baumgarte=(1.0,))
    with pytest.raises(ValueError, match=r"tau: expected \(3,\)"):
        constrained_dynamics(model, cs, q0, v0, tau=np.zeros(2))


def test_a_free_base_with_a_wheel_keeps_its_rows(rng):
    # a 3D case: a free body with a knife edge and gravity; J_c v stays zero along the motion
    b = ld.ModelBuilder("skate", base="free")
    b.add_base("board", mass=1.5, com=(0.1, 0.0, 0.05), inertia=np.diag([0.01, 0.03, 0.035]))
    model = b.build()
    cs = [Wheel("board", (0.0, 0.0, 0.0), (0.0, 1.0, 0.0)), Wheel("board", (0.3, 0.0, 0.0), (0.0, 0.0, 1.0))]
    q = model.neutral()
    J, _ = constraint_jacobian(model, cs, q)
    v = np.linalg.svd(J)[2][2:].T @ rng.normal(size=4)
    out = constrained_dynamics(model, cs, q, v)
    _, Jdv = constraint_jacobian(model, cs, q, v)
    assert np.max(np.abs(J @ out.vdot + Jdv)) < EXACT_TOL * 10
    # M v̇ + h = J_cᵀ λ
    lhs = ld.crba(model, q) @ out.vdot + ld.nonlinear_effects(model, q, v)
    assert np.max(np.abs(lhs - J.T @ out.lam)) < EXACT_TOL * 10


def test_projection_closes_the_loop_and_removes_the_velocity_error(four_bar, rng):
    from locodyn.constraints import project

    model, cs = four_bar
    q = four_bar_configuration(model, 0.9) + rng.normal(scale=1e-2, size=3)
    v = rng.normal(size=3)
    out = project(model, cs, q, v)
    assert out.residual < 1e-13 and 0 < out.steps < 10
    J, _ = constraint_jacobian(model, cs, out.q)
    assert np.max(np.abs(J @ out.v)) < EXACT_TOL
    # the closed configuration satisfies Freudenstein's equation (the crank moved a little too)
    a, b, c, d = 0.1, 0.35, 0.3, 0.4
    B = ld.forward_kinematics(model, out.q)[model.body_index("rocker"), :2, 3]
    phi, theta = np.arctan2(B[1], B[0] - d), out.q[0]
    eq = d / a * np.cos(phi) - d / c * np.cos(theta) + (a * a - b * b + c * c + d * d) / (2 * a * c) - np.cos(theta - phi)
    assert abs(eq) < 1e-11, eq
    # v' − v is M-orthogonal to the admissible velocities (the kinetic-energy-nearest projection)
    n = np.linalg.svd(J)[2][-1]
    assert abs(n @ ld.crba(model, out.q) @ (out.v - v)) < EXACT_TOL
    # an admissible state is left alone
    again = project(model, cs, out.q, out.v)
    assert again.steps == 0 and np.max(np.abs(again.v - out.v)) < EXACT_TOL


def test_weighted_distribution_of_redundant_contact_forces(rng):
    """A 5-link wheeled snake has five wheels for three base dofs: the base rows alone leave two
    multipliers free. Every joint actuated, the forces that produce the motion form an affine
    family λ₀ + N y; the weighted distribution is its minimiser of Σ w λ² (closed form
    y = −(Nᵀ W N)⁻¹ Nᵀ W λ₀), the default its minimum norm."""
    from locodyn.constraints import builtin_constraints

    model = ld.load("wheeled_snake", n_links=5)
    cs = builtin_constraints(model)
    q = np.r_[0.1, -0.2, 0.3, rng.uniform(-0.5, 0.5, size=4)]
    J = constraint_jacobian(model, cs, q)[0]
    n = np.linalg.svd(J)[2][5:]
    v = n.T @ rng.normal(size=n.shape[0])
    vdot = rng.normal(size=model.nv)
    w = np.array([1.0, 4.0, 0.5, 2.0, 8.0])
    plain = constraint_forces(model, cs, q, v, vdot)
    weighted = constraint_forces(model, cs, q, v, vdot, weights=w)
    # both produce the motion on the unactuated (base) rows
    assert plain.residual < 1e-10 and weighted.residual < 1e-10
    Jb = J[:, :3].T
    N = np.linalg.svd(Jb)[2][3:].T  # the multipliers the base rows do not see
    assert N.shape == (5, 2)
    y = -np.linalg.solve(N.T @ (w[:, None] * N), N.T @ (w * plain.lam))
    np.testing.assert_allclose(weighted.lam, plain.lam + N @ y, rtol=0, atol=1e-10 * np.abs(plain.lam).max())
    assert np.abs(weighted.lam - plain.lam).max() > 1e-3, "the weights should move the distribution"
    # the default is the minimum norm: orthogonal to the free directions
    assert np.abs(N.T @ plain.lam).max() < 1e-10 * np.abs(plain.lam).max()
    with pytest.raises(ValueError, match="weights: expected 5 finite weights > 0"):
        constraint_forces(model, cs, q, v, vdot, weights=[1.0, -1.0, 1.0, 1.0, 1.0])
