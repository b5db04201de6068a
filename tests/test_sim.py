"""Tests of locodyn.simulate and Trajectory: orders of the Lie-group integrators, imposed joints,
conservation laws, passive dynamics against Pinocchio and analytic solutions, I/O, errors.

Oracles: a fine-step reference for the convergence orders (measured with model.difference on
the group), the gait's own evaluation for the imposed joints, the centroidal momentum (void),
Pinocchio's aba integrated by an RK4 written here, the analytic damped oscillator, the energy
balance ∫ τᵀ q̇ dt = ΔE, finite differences of exp for the dexp⁻¹ convention.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import simpson

import locodyn as ld
from locodyn.gaits.laws import from_callable, sinusoid
from locodyn.lie import se2, se3
from locodyn.model.joints import FREE, PLANAR
from locodyn.sim.integrators import base_dexp_inverse
from pinocchio_bridge import PinocchioTwin

#: observed orders: RK4 (Munthe-Kaas) ≥ 3.8; explicit Euler on the group within this band
RK4_MIN_ORDER = 3.8
EULER_ORDER_BAND = (0.9, 1.1)
#: the momentum drift in void must fall at 4th order too (ratio 2^order per dt halving)
MOMENTUM_MIN_ORDER = 3.8
#: momentum drift at dt = 1e-3 s over 1 s, relative to |h| (measured 6e-11)
MOMENTUM_DRIFT_AT_1MS = 1e-9
#: central finite difference of exp (step 1e-6): truncation ~1e-12, roundoff ~1e-10
DEXP_FD_TOL = 1e-8
#: our RK4 on our ABA vs the test's RK4 on Pinocchio's aba, same steps (measured ~1e-13)
PINOCCHIO_TRAJECTORY_TOL = 1e-9
#: energy drift of a passive pendulum, RK4 at dt = 1e-3 s over 1 s, relative to its kinetic scale
PASSIVE_ENERGY_TOL = 1e-8
#: analytic damped oscillator vs RK4 at dt = 1e-3 s (measured ~1e-12)
OSCILLATOR_TOL = 1e-9
#: |∫ τᵀq̇ dt − ΔE| / ∫ |τᵀq̇| dt at dt = 5e-4 s, Simpson on the outputs (measured ≤ 3e-10)
ENERGY_BALANCE_TOL = 1e-8
#: global error of the adaptive scheme, in units of its tolerance (rtol = atol = tol)
ADAPTIVE_GLOBAL_FACTOR = 10.0
#: the slow (Python) path runs the same stage code as the compiled one
PATHS_AGREE_TOL = 1e-13


# --- shared systems ------------------------------------------------------------------------


@pytest.fixture(scope="module")
def cat():
    """The two-link cat in void, with a non-commuting base motion (spin about three axes) and a
    phase-shifted sinusoidal gait on its universal waist."""
    model = ld.load("cat", gravity=(0.0, 0.0, 0.0))
    gait = sinusoid([0.8, 0.8], [1.0, 1.0], [0.0, np.pi / 2], joint_names=("bend", "turn"))
    v0 = np.zeros(model.nv)
    v0[:6] = [0.2, -0.1, 0.3, 1.0, 2.0, 0.5]
    return model, gait, model.neutral(), v0


@pytest.fixture(scope="module")
def cat_reference(cat):
    model, gait, q0, v0 = cat
    return ld.simulate(model, q0, v0, duration=1.0, dt=1.0 / 2048, gait=gait)


def state_error(model, ref, tr):
    """‖(q_ref ⊖ q, v − v_ref)‖ at the final time, the configuration error on the group."""
    dq = model.difference(ref.q[-1], tr.q[-1])
    return float(np.sqrt(np.sum(dq**2) + np.sum((tr.v[-1] - ref.v[-1]) ** 2)))


def observed_orders(errors):
    errors = np.asarray(errors)
    return np.log2(errors[:-1] / errors[1:])


# --- Lie-group integrators -----------------------------------------------------------------


@pytest.mark.parametrize("base_type", [FREE, PLANAR])
def test_dexp_inverse_convention_by_finite_differences(base_type, rng):
    """Θ̇ = dexp⁻¹_{−Θ} η makes g exp(Θ(t)) move with body twist η: exp(Θ)⁻¹ d/dt exp(Θ) = η."""
    group, n = (se3, 6) if base_type == FREE else (se2, 3)
    for _ in range(5):
        theta = rng.normal(size=n) * 0.8
        eta = rng.normal(size=n)
        theta_dot = np.empty(n)
        base_dexp_inverse(base_type, theta, eta, theta_dot)
        eps = 1e-6
        Rp, pp = group.exp(theta + eps * theta_dot)
        Rm, pm = group.exp(theta - eps * theta_dot)
        # body velocity of exp(Θ(t)): log(exp(Θ−εΘ̇)⁻¹ exp(Θ+εΘ̇)) / 2ε
        Ri, pi = group.inverse(Rm, pm)
        R, p = group.compose(Ri, pi, Rp, pp)
        np.testing.assert_allclose(group.log(R, p) / (2 * eps), eta, atol=DEXP_FD_TOL)


def test_rkmk4_order_free_floating(cat, cat_reference):
    model, gait, q0, v0 = cat
    errors = [state_error(model, cat_reference, ld.simulate(model, q0, v0, duration=1.0, dt=dt, gait=gait))
              for dt in (1 / 16, 1 / 32, 1 / 64)]
    orders = observed_orders(errors)
    assert orders.min() >= RK4_MIN_ORDER, (errors, orders)


def test_euler_order_free_floating(cat, cat_reference):
    model, gait, q0, v0 = cat
    errors = [state_error(model, cat_reference,
                          ld.simulate(model, q0, v0, duration=1.0, dt=dt, gait=gait, integrator="euler"))
              for dt in (1 / 256, 1 / 512, 1 / 1024)]
    orders = observed_orders(errors)
    assert EULER_ORDER_BAND[0] <= orders.min() and orders.max() <= EULER_ORDER_BAND[1], (errors, orders)


def test_rkmk4_order_planar_base(random_model, rng):
    """The same order on SE(2): a random planar chain in zero gravity, spinning base, a gait."""
    model = random_model("planar", "chain", 4, 3, gravity=(0.0, 0.0, 0.0)).model
    nj = model.nv - model.nv_base
    gait = sinusoid(0.6, 1.3, np.arange(nj) * 0.7)
    q0 = model.neutral()
    v0 = np.zeros(model.nv)
    v0[:3] = [0.5, -0.3, 3.0]
    ref = ld.simulate(model, q0, v0, duration=1.0, dt=1 / 2048, gait=gait)
    errors = [state_error(model, ref, ld.simulate(model, q0, v0, duration=1.0, dt=dt, gait=gait))
              for dt in (1 / 16, 1 / 32, 1 / 64)]
    assert observed_orders(errors).min() >= RK4_MIN_ORDER, errors
    assert np.ptp(ref.q[:, 2]) > 2.0  # the base really turns


def test_adaptive_meets_its_tolerance(cat, cat_reference):
    model, gait, q0, v0 = cat
    errors = []
    for tol in (1e-6, 1e-9):
        tr = ld.simulate(model, q0, v0, duration=1.0, dt=0.05, gait=gait, integrator="adaptive", rtol=tol, atol=tol)
        err = state_error(model, cat_reference, tr)
        assert err <= ADAPTIVE_GLOBAL_FACTOR * tol, (tol, err, tr.stats)
        assert tr.stats["steps"] > 20  # it had to subdivide the 0.05 s output intervals
        np.testing.assert_allclose(tr.t, np.arange(21) * 0.05, rtol=0, atol=1e-15)
        errors.append(err)
    assert errors[1] < 1e-2 * errors[0]


def test_quaternion_continuous_over_several_turns(cat):
    model, gait, q0, _ = cat
    v0 = np.zeros(model.nv)
    v0[3:6] = [0.5, 0.3, 8.0]
    tr = ld.simulate(model, q0, v0, duration=2.0, dt=0.01, gait=gait)
    quat = tr.q[:, 3:7]
    np.testing.assert_allclose(np.linalg.norm(quat, axis=1), 1.0, atol=1e-14)
    assert np.all(np.sum(quat[1:] * quat[:-1], axis=1) > 0.0)
    assert quat[:, 0].min() < -0.5  # past a half turn: a matrix → quaternion path would have flipped


# --- hybrid dofs ---------------------------------------------------------------------------


@pytest.mark.parametrize("integrator", ["rk4", "adaptive"])
def test_imposed_joints_follow_the_gait_exactly(integrator):
    """A gait on two of the snake's joints, named in a non-model order; the others are passive."""
    model = ld.load("snake3d", n_links=5, gravity=(0.0, 0.0, 0.0))
    names = ("joint_2", "joint_1")
    gait = sinusoid([0.4, 0.7], [1.1, 0.6], [0.3, 0.0])
    tr = ld.simulate(model, model.neutral(), np.zeros(model.nv), duration=0.5, dt=0.01, gait=gait, imposed=names,
                     integrator=integrator)
    r, rd, _ = gait.sample(tr.t)
    iq = [model.joint_q_index(n) for n in names]
    iv = [model.joint_v_index(n) for n in names]
    np.testing.assert_array_equal(tr.q[:, iq], r)
    np.testing.assert_array_equal(tr.v[:, iv], rd)
    assert tr.imposed == names
    # the passive joints moved (reaction to the imposed ones), the base too
    passive = [model.joint_v_index(n) for n in ("joint_3", "joint_4")]
    assert np.abs(tr.v[:, passive]).max() > 1e-2
    assert np.abs(tr.v[:, :6]).max() > 1e-3


def test_momentum_conserved_in_void_at_fourth_order(cat):
    """h_G (linear, angular about the CoM; world axes) from ld.centroidal_momentum of the outputs:
    constant in void, its numerical drift O(dt⁴)."""
    model, gait, q0, v0 = cat
    drifts = []
    for dt in (0.02, 0.01, 0.005, 1e-3):
        tr = ld.simulate(model, q0, v0, duration=1.0, dt=dt, gait=gait)
        h = ld.centroidal_momentum(model, tr.q, tr.v)
        drifts.append(np.abs(h - h[0]).max() / np.abs(h[0]).max())
    assert observed_orders(drifts[:3]).min() >= MOMENTUM_MIN_ORDER, drifts
    assert drifts[3] <= MOMENTUM_DRIFT_AT_1MS, drifts


def test_passive_pendulum_against_pinocchio_and_energy(random_model, rng):
    """gait=None, zero torque, gravity: a random 3-link chain (revolute and prismatic joints)."""
    case = random_model("fixed", "chain", 3, 11)
    model = case.model
    twin = PinocchioTwin(case.text, model)
    q0 = model.random_configuration(rng)
    v0 = rng.normal(size=model.nv)
    dt, duration = 1e-3, 1.0
    tr = ld.simulate(model, q0, v0, duration=duration, dt=dt)
    # independent: Pinocchio's aba, integrated by the classical RK4 (fixed base: q̇ = v)
    zero = np.zeros(model.nv)

    def f(x):
        return np.concatenate([x[model.nv:], twin.aba(x[: model.nv], x[model.nv:], zero)])

    x = np.concatenate([q0, v0])
    states = [x]
    for _ in range(tr.t.shape[0] - 1):
        k1 = f(x)
        k2 = f(x + 0.5 * dt * k1)
        k3 = f(x + 0.5 * dt * k2)
        k4 = f(x + dt * k3)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        states.append(x)
    states = np.array(states)
    np.testing.assert_allclose(tr.q, states[:, : model.nv], rtol=0, atol=PINOCCHIO_TRAJECTORY_TOL)
    np.testing.assert_allclose(tr.v, states[:, model.nv:], rtol=0, atol=PINOCCHIO_TRAJECTORY_TOL)
    # energy: T + U with Pinocchio's energies, conserved to the integrator's accuracy
    E = np.array([twin.kinetic_energy(q, v) + twin.potential_energy(q) for q, v in zip(tr.q, tr.v)])
    np.testing.assert_allclose(tr.energy, E, rtol=0, atol=1e-9 * np.abs(E).max())
    scale = tr.kinetic_energy.max()
    assert scale > 1.0  # it really swings
    assert np.abs(E - E[0]).max() <= PASSIVE_ENERGY_TOL * scale


def _one_hinge():
    """A rod on a vertical hinge (no gravity torque), I_axis = I_zz + m d² = 0.1 kg m²."""
    b = ld.ModelBuilder("hinge", base="fixed")
    b.add_base("support", mass=0.0)
    b.add_body("rod", parent="support", joint_name="hinge", axis=(0, 0, 1), mass=1.0, com=(0.3, 0.0, 0.0),
               inertia=np.diag([0.001, 0.01, 0.01]))
    return b.build(), 0.1


@pytest.mark.parametrize("law", ["rest", "tau_array", "tau_callable"])
def test_spring_damper_decays_as_the_damped_oscillator(law):
    """I θ̈ = −k (θ − θ₀) − c θ̇; the rest angle given directly, or as a constant torque k θ₀
    (array: compiled path; callable: slow path)."""
    model, inertia = _one_hinge()
    k, c, rest = 4.0, 0.2, 0.1
    kw = dict(stiffness={"hinge": k}, damping=c)
    if law == "rest":
        kw["rest"] = rest
    elif law == "tau_array":
        kw["tau"] = [k * rest]
    else:
        kw["tau"] = lambda t, q, v: np.array([k * rest])
    tr = ld.simulate(model, [0.6], [-0.5], duration=3.0, dt=1e-3, **kw)
    # x = θ − θ₀: x = e^{−αt} (A cos βt + B sin βt),  α = c / 2I,  β = √(k/I − α²)
    alpha = c / (2 * inertia)
    beta = np.sqrt(k / inertia - alpha**2)
    A, B = 0.6 - rest, (-0.5 + alpha * (0.6 - rest)) / beta
    t = tr.t
    x = np.exp(-alpha * t) * (A * np.cos(beta * t) + B * np.sin(beta * t))
    xd = np.exp(-alpha * t) * ((B * beta - alpha * A) * np.cos(beta * t) - (A * beta + alpha * B) * np.sin(beta * t))
    np.testing.assert_allclose(tr.q[:, 0], rest + x, rtol=0, atol=OSCILLATOR_TOL)
    np.testing.assert_allclose(tr.v[:, 0], xd, rtol=0, atol=OSCILLATOR_TOL)
    # the recorded torque is the applied law
    np.testing.assert_allclose(tr.tau[:, 0], -k * x - c * xd, rtol=0, atol=10 * OSCILLATOR_TOL)


@pytest.mark.parametrize("which", ["arm7_hybrid", "cat_falling"])
def test_energy_balance_of_the_imposed_torques(which):
    """∫ Σ_imposed τ q̇ dt (Simpson on the outputs) = ΔE under gravity; passive joints carry zero
    torque and do no work."""
    if which == "arm7_hybrid":
        model = ld.load("arm7")
        names = model.joint_names[:4]
        gait = sinusoid([0.5, 0.4, 0.3, 0.6], [0.5, 0.7, 0.9, 0.4], [0.0, 1.0, 2.0, 3.0], joint_names=names)
        q0, v0 = model.neutral() + 0.1, np.zeros(model.nv)
    else:
        model = ld.load("cat")
        names = ("bend", "turn")
        gait = sinusoid([1.0, 1.0], [2.0, 2.0], [0.0, np.pi / 2], offset=[0.2, 0.0], joint_names=names)
        q0, v0 = model.neutral(), np.r_[0.1, 0.0, 2.0, 0.5, 1.0, 0.0, 0.0, 0.0]
    tr = ld.simulate(model, q0, v0, duration=1.0, dt=5e-4, gait=gait)
    idx = [model.joint_names.index(n) for n in names]
    power = np.sum(tr.tau[:, idx] * tr.v[:, model.nv_base + np.array(idx)], axis=1)
    work = simpson(power, x=tr.t)
    gross = simpson(np.abs(power), x=tr.t)
    dE = tr.energy[-1] - tr.energy[0]
    assert gross > 0.1  # the gait does real work (J)
    assert abs(work - dE) <= ENERGY_BALANCE_TOL * gross, (work, dE, gross)


def test_python_callables_take_the_slow_path_with_the_same_result(cat):
    """A gait wrapped as a Python callable, and a callable τ, give the compiled path's numbers."""
    model, gait, q0, v0 = cat
    slow_gait = from_callable(gait.evaluate, 2, joint_names=("bend", "turn"))
    for integrator in ("rk4", "adaptive"):
        fast = ld.simulate(model, q0, v0, duration=0.3, dt=0.01, gait=gait, integrator=integrator)
        slow = ld.simulate(model, q0, v0, duration=0.3, dt=0.01, gait=slow_gait, integrator=integrator,
                           tau=lambda t, q, v: np.zeros(2))
        for name in ("q", "v", "base_acc", "tau", "wrenches", "kinetic_energy"):
            np.testing.assert_allclose(getattr(slow, name), getattr(fast, name), rtol=0, atol=PATHS_AGREE_TOL)
        assert slow.stats == fast.stats


# --- Trajectory I/O ------------------------------------------------------------------------


def test_npz_round_trip_and_csv(cat, tmp_path):
    model, gait, q0, v0 = cat
    tr = ld.simulate(model, q0, v0, duration=0.1, dt=0.01, gait=gait)
    assert isinstance(tr, ld.Trajectory)
    n = len(tr)
    assert n == 11 and tr.q.shape == (n, 9) and tr.v.shape == (n, 8) and tr.base_acc.shape == (n, 6)
    assert tr.tau.shape == (n, 2) and tr.wrenches.shape == (n, 3, 6) and tr.kinetic_energy.shape == (n,)
    tr.save(tmp_path / "cat.npz")
    back = ld.Trajectory.load(tmp_path / "cat.npz")
    for name in ("t", "q", "v", "base_acc", "tau", "wrenches", "kinetic_energy", "potential_energy"):
        np.testing.assert_array_equal(getattr(back, name), getattr(tr, name))
    assert (back.joint_names, back.imposed, back.model_name, back.base, back.integrator, back.stats) == \
        (("bend", "turn"), ("bend", "turn"), "cat", "free", "rk4", tr.stats)
    tr.to_csv(tmp_path / "cat.csv")
    header = (tmp_path / "cat.csv").read_text().splitlines()[0].split(",")
    assert header == ["t", "x", "y", "z", "qw", "qx", "qy", "qz", "bend", "turn",
                      "vx", "vy", "vz", "wx", "wy", "wz", "bend_rate", "turn_rate",
                      "dvx", "dvy", "dvz", "dwx", "dwy", "dwz", "tau_bend", "tau_turn",
                      "kinetic_energy", "potential_energy"]
    table = np.loadtxt(tmp_path / "cat.csv", delimiter=",", skiprows=1)
    np.testing.assert_array_equal(table[:, 1:10], tr.q)
    np.testing.assert_array_equal(table[:, -2], tr.kinetic_energy)


def test_output_grid_ends_at_duration(cat):
    model, gait, q0, v0 = cat
    tr = ld.simulate(model, q0, v0, duration=0.105, dt=0.01, gait=gait)
    assert tr.t.shape == (12,) and tr.t[-1] == 0.105 and tr.t[-2] == pytest.approx(0.1, abs=1e-15)


# --- argument errors -----------------------------------------------------------------------


@pytest.mark.parametrize("kwargs, error, match", [
    (dict(q0=np.zeros(9)), ValueError, "q0: the base quaternion"),
    (dict(q0=np.zeros(4)), ValueError, r"q0: expected shape \(9,\)"),
    (dict(v0=np.zeros(3)), ValueError, r"v0: expected shape \(8,\)"),
    (dict(duration=-1.0), ValueError, "duration must be"),
    (dict(dt=0.0), ValueError, "dt must be"),
    (dict(dt=2.0), ValueError, "must not exceed duration"),
    (dict(integrator="rk45"), ValueError, "integrator must be one of"),
    (dict(rtol=1e-6), ValueError, "rtol and atol apply to integrator='adaptive'"),
    (dict(integrator="adaptive", atol=-1.0), ValueError, "atol must be"),
    (dict(imposed=("bend",)), ValueError, "imposed: names the joints a gait drives, but gait is None"),
    (dict(gait=sinusoid(0.1, 1.0, joint_names=("tail",))), ValueError, "imposed: model 'cat' has no joint 'tail'"),
    (dict(gait=sinusoid([0.1] * 3, 1.0)), ValueError, "gait: drives 3 joints"),
    (dict(gait=sinusoid(0.1, 1.0), imposed=("bend", "turn")), ValueError, "imposed: 2 joint names for a gait of 1"),
    (dict(gait=sinusoid(0.1, 1.0, joint_names=("bend",)), imposed=("turn",)), ValueError, "differs from the gait"),
    (dict(gait=3.0), ValueError, "gait: expected a Gait"),
    (dict(stiffness=[1.0, 2.0, 3.0]), ValueError, r"stiffness: expected a scalar, \(2,\)"),
    (dict(damping={"knee": 1.0}), ValueError, "damping: model 'cat' has no joint 'knee'"),
    (dict(gait=sinusoid(0.1, 1.0, joint_names=("bend",)), stiffness={"bend": 1.0}), ValueError,
     "stiffness: joint 'bend' is imposed"),
    (dict(tau=[1.0]), ValueError, r"tau: expected shape \(2,\)"),
    (dict(forces=[3.0]), TypeError, "forces: expected ForceModel"),
    (dict(tau=lambda t, q, v: np.zeros(5)), ValueError, r"tau\(t, q, v\) at t = 0.0 returned shape \(5,\)"),
    (dict(forces=lambda t, H, V: np.zeros(3)), ValueError, r"returned shape \(3,\), expected \(3, 6\)"),
])
def test_bad_arguments_are_named(cat, kwargs, error, match):
    model, _, q0, v0 = cat
    args = dict(q0=q0, v0=v0, duration=1.0, dt=0.1)
    args.update(kwargs)
    with pytest.raises(error, match=match):
        ld.simulate(model, args.pop("q0"), args.pop("v0"), **args)


def test_bad_model_is_named():
    with pytest.raises(TypeError, match="model: expected a locodyn Model"):
        ld.simulate("cat", np.zeros(9), np.zeros(8), duration=1.0, dt=0.1)
