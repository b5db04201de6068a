"""Tests of locodyn.forces: Gravity and ViscousDrag, their compiled and Python forms, and their
effect in simulations.

Oracles: the model's own gravity in the articulated body algorithm (Featherstone's −g base
acceleration, already checked against Pinocchio) for the Gravity wrench; the quadratic form
−Σ νᵀ C ν written here from the drag law for its power, and the energy balance of a simulated
passive system; the analytic motion of a ball in a viscous fluid under gravity (exponential
approach to the terminal velocity, exponential spin-down).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import simpson

import locodyn as ld
from locodyn.forces import BoundForces, Gravity, ViscousDrag, bind_forces, evaluate_forces
from locodyn.gaits.laws import sinusoid
from locodyn.lie import so3

#: gravity as an external wrench vs the model's gravity in ABA (relative to max |v̇|)
GRAVITY_TOL = 1e-12
#: compiled and Python forms of the same model (same formulas, different code)
FORMS_AGREE_TOL = 1e-13
#: power identity Σ νᵀ f = −Σ νᵀ C ν (relative to its size)
POWER_TOL = 1e-12
#: ΔE vs ∫ P dt by Simpson (RK4, dt = 1e-3 s), relative to ∫ |P| dt (measured ~1e-11)
DISSIPATION_TOL = 1e-8
#: ball in a fluid: RK4 at dt = 1e-3 s against the analytic motion (measured 7e-12 on positions,
#: 4e-15 on Ω; positions and world velocities are checked at 10 × this)
BALL_TOL = 1e-10
#: simulations through the compiled and the Python force paths
PATHS_AGREE_TOL = 1e-12

G = np.array([1.0, -2.0, -9.81])


def body_twists(model, q, v):
    """B_v_B (nb, 6) from the body Jacobians (an independent route to the twists)."""
    return np.array([ld.frame_jacobian(model, q, name, "body") @ v for name in model.body_names])


def random_state(model, rng):
    return model.random_configuration(rng), rng.normal(size=model.nv)


@pytest.mark.parametrize("base", ["free", "planar", "fixed"])
def test_gravity_wrench_equals_model_gravity(random_model, rng, base):
    """aba(model with g, q, v, τ) = aba(model with 0, q, v, τ, fext = Gravity(g))."""
    with_g = random_model(base, "branched", 6, 5, gravity=G).model
    zero_g = random_model(base, "branched", 6, 5, gravity=(0.0, 0.0, 0.0)).model
    bound = bind_forces(zero_g, Gravity(G))
    for _ in range(5):
        q, v = random_state(zero_g, rng)
        tau = rng.normal(size=zero_g.nv)
        fext = bound(0.0, ld.forward_kinematics(zero_g, q), body_twists(zero_g, q, v))
        expected = ld.aba(with_g, q, v, tau)
        got = ld.aba(zero_g, q, v, tau, fext=fext)
        np.testing.assert_allclose(got, expected, rtol=0, atol=GRAVITY_TOL * max(1.0, np.abs(expected).max()))
        assert np.abs(fext).max() > 1.0


def test_gravity_force_model_in_simulate_equals_model_gravity():
    """The cat falling with the model's gravity, and with zero model gravity plus Gravity(g)."""
    with_g = ld.load("cat", gravity=tuple(G))
    zero_g = ld.load("cat", gravity=(0.0, 0.0, 0.0))
    gait = sinusoid([0.5, 0.3], 1.5, [0.0, 1.0])
    v0 = np.r_[0.3, 0.0, 1.0, 0.2, -0.4, 0.1, 0.0, 0.0]
    a = ld.simulate(with_g, with_g.neutral(), v0, duration=0.5, dt=0.01, gait=gait)
    b = ld.simulate(zero_g, zero_g.neutral(), v0, duration=0.5, dt=0.01, gait=gait, forces=Gravity(G))
    np.testing.assert_allclose(b.q, a.q, rtol=0, atol=PATHS_AGREE_TOL * 10)
    np.testing.assert_allclose(b.v, a.v, rtol=0, atol=PATHS_AGREE_TOL * 10)
    np.testing.assert_allclose(b.tau, a.tau, rtol=0, atol=PATHS_AGREE_TOL * 10)
    assert np.ptp(a.q[:, 2]) > 0.5  # it really fell


def test_compiled_and_python_forms_agree(random_model, rng):
    model = random_model("free", "branched", 7, 2).model
    models = [Gravity(G), ViscousDrag(linear=0.7, angular=0.3)]
    bound = bind_forces(model, models)
    assert isinstance(bound, BoundForces) and bound.ops[0] == 2
    for _ in range(5):
        q, v = random_state(model, rng)
        W_H_B = ld.forward_kinematics(model, q)
        twists = rng.normal(size=(model.nbodies, 6))
        python = bound(0.3, W_H_B, twists)
        np.testing.assert_allclose(bound.compiled(0.3, W_H_B, twists), python, rtol=0, atol=FORMS_AGREE_TOL)
        # the program sums its instructions
        parts = sum(bind_forces(model, m).compiled(0.3, W_H_B, twists) for m in models)
        np.testing.assert_allclose(parts, python, rtol=0, atol=FORMS_AGREE_TOL)


def test_empty_program_writes_zeros():
    out = np.full((3, 6), np.nan)
    energy = np.full(1, np.nan)
    evaluate_forces(np.zeros(1, dtype=np.int64), np.zeros(0), 0.0, np.zeros((3, 3, 3)), np.zeros((3, 3)),
                    np.zeros((3, 6)), out, np.zeros((0, 12)), energy, np.zeros(0), np.zeros(0))
    np.testing.assert_array_equal(out, 0.0)
    np.testing.assert_array_equal(energy, 0.0)


def drag_matrix(cl, ca, c):
    """C (6, 6) with f = −C ν for the drag law F = −c_l (V + Ω × c) at c, τ_c = −c_a Ω."""
    C = so3.hat(np.asarray(c, dtype=np.float64))
    M = np.zeros((6, 6))
    M[:3, :3] = cl * np.eye(3)
    M[:3, 3:] = -cl * C
    M[3:, :3] = cl * C
    M[3:, 3:] = ca * np.eye(3) - cl * C @ C
    return M


def test_drag_power_is_the_quadratic_form(random_model, rng):
    model = random_model("free", "chain", 5, 8).model
    cl, ca = 0.9, 0.25
    bound = bind_forces(model, ViscousDrag(linear=cl, angular=ca))
    q, v = random_state(model, rng)
    nu = body_twists(model, q, v)
    f = bound.compiled(0.0, ld.forward_kinematics(model, q), nu)
    for i in range(model.nbodies):
        Ci = drag_matrix(cl, ca, model.coms[i])
        np.testing.assert_allclose(f[i], -Ci @ nu[i], rtol=0, atol=POWER_TOL * max(1.0, np.abs(f[i]).max()))
        assert np.linalg.eigvalsh(Ci).min() >= -1e-15
    power = np.sum(nu * f)
    # −Σ (c_l |v_c|² + c_a |Ω|²), v_c = V + Ω × c the CoM velocity
    vc = nu[:, :3] + np.cross(nu[:, 3:], model.coms)
    np.testing.assert_allclose(power, -(cl * np.sum(vc**2) + ca * np.sum(nu[:, 3:] ** 2)), rtol=POWER_TOL)
    assert power < 0.0


def test_drag_dissipates_energy_at_the_rate_of_the_quadratic_form(random_model, rng):
    """Passive system in void with drag: E(t) − E(0) = −∫ Σ νᵀ C ν dt, E non-increasing."""
    model = random_model("free", "chain", 4, 9, gravity=(0.0, 0.0, 0.0)).model
    cl, ca = 0.8, 0.2
    q0, v0 = random_state(model, rng)
    tr = ld.simulate(model, q0, v0, duration=1.0, dt=1e-3, forces=[ViscousDrag(linear=cl, angular=ca)])
    Cs = [drag_matrix(cl, ca, c) for c in model.coms]
    power = np.array([-sum(n @ C @ n for n, C in zip(body_twists(model, q, v), Cs)) for q, v in zip(tr.q, tr.v)])
    dissipated = simpson(power, x=tr.t)
    dE = tr.energy[-1] - tr.energy[0]
    assert -dissipated > 0.05 * tr.energy[0]  # a real loss
    assert abs(dE - dissipated) <= DISSIPATION_TOL * simpson(np.abs(power), x=tr.t), (dE, dissipated)
    assert np.all(np.diff(tr.energy) <= 1e-12 * tr.energy[0])


def test_ball_in_a_viscous_fluid_under_gravity():
    """One free body (CoM at its origin, isotropic inertia I), zero model gravity, Gravity(g) and
    drag: m ẇ = m g − c_l w in the world (w the velocity), I Ω̇ = −c_a Ω (Ω's direction fixed)."""
    m, inertia, cl, ca = 2.0, 0.08, 1.5, 0.05
    b = ld.ModelBuilder("ball", base="free", gravity=(0.0, 0.0, 0.0))
    b.add_base("ball", mass=m, inertia=inertia * np.eye(3))
    model = b.build()
    q0 = np.r_[0.1, 0.2, 3.0, so3.quat_exp(np.array([0.3, -0.2, 0.5]))]
    V0, W0 = np.array([1.0, -0.5, 2.0]), np.array([0.4, 3.0, -1.0])
    tr = ld.simulate(model, q0, np.r_[V0, W0], duration=2.0, dt=1e-3,
                     forces=[Gravity(G), ViscousDrag(linear=cl, angular=ca)])
    t = tr.t[:, None]
    R0 = so3.quat_to_matrix(q0[3:])
    # world velocity → terminal velocity m g / c_l with time constant m / c_l
    w_inf, tau_v = m * G / cl, m / cl
    w0 = R0 @ V0
    decay = np.exp(-t / tau_v)
    w = w_inf + (w0 - w_inf) * decay
    p = q0[:3] + w_inf * t + (w0 - w_inf) * tau_v * (1.0 - decay)
    # spin-down: Ω(t) = Ω0 e^{−t/τ_ω}, R(t) = R0 exp(Ω0^ τ_ω (1 − e^{−t/τ_ω}))
    tau_w = inertia / ca
    Omega = W0 * np.exp(-t / tau_w)
    angle = tau_w * (1.0 - np.exp(-tr.t / tau_w))
    R = np.array([R0 @ so3.exp(W0 * a) for a in angle])
    Rq = np.array([so3.quat_to_matrix(x) for x in tr.q[:, 3:7]])
    np.testing.assert_allclose(tr.q[:, :3], p, rtol=0, atol=BALL_TOL * 10)
    np.testing.assert_allclose(Rq, R, rtol=0, atol=BALL_TOL)
    np.testing.assert_allclose(np.einsum("nij,nj->ni", Rq, tr.v[:, :3]), w, rtol=0, atol=BALL_TOL * 10)
    np.testing.assert_allclose(tr.v[:, 3:], Omega, rtol=0, atol=BALL_TOL)
    assert np.abs(w[-1] - w_inf).max() < 0.5 * np.abs(w0 - w_inf).max()  # well on the way to terminal


def test_python_force_callables_agree_with_compiled_models(random_model, rng):
    model = random_model("free", "chain", 4, 4, gravity=(0.0, 0.0, 0.0)).model
    q0, v0 = random_state(model, rng)
    models = [Gravity(G), ViscousDrag(linear=0.5, angular=0.1)]
    python_drag = bind_forces(model, models[1])  # a BoundForces is a Python callable f(t, W_H_B, B_v_B)

    def drag_callable(t, W_H_B, B_v_B):
        return python_drag(t, W_H_B, B_v_B)

    runs = [ld.simulate(model, q0, v0, duration=0.2, dt=0.01, forces=models),
            ld.simulate(model, q0, v0, duration=0.2, dt=0.01, forces=bind_forces(model, models)),
            ld.simulate(model, q0, v0, duration=0.2, dt=0.01, forces=[models[0], drag_callable])]
    for other in runs[1:]:
        np.testing.assert_allclose(other.q, runs[0].q, rtol=0, atol=PATHS_AGREE_TOL)
        np.testing.assert_allclose(other.v, runs[0].v, rtol=0, atol=PATHS_AGREE_TOL)


@pytest.mark.parametrize("make, error, match", [
    (lambda: Gravity(g=(0.0, -9.81)), ValueError, "Gravity: g must be 3 finite numbers"),
    (lambda: Gravity(g=(0.0, 0.0, np.nan)), ValueError, "Gravity: g must be 3 finite numbers"),
    (lambda: ViscousDrag(linear=-1.0), ValueError, "ViscousDrag: linear must be a finite number ≥ 0"),
    (lambda: ViscousDrag(angular="x"), ValueError, "ViscousDrag: angular must be"),
    (lambda: bind_forces(ld.load("cat"), [lambda t, H, V: 0]), TypeError, "forces: expected a ForceModel"),
])
def test_bad_force_arguments_are_named(make, error, match):
    with pytest.raises(error, match=match):
        make()


def test_forces_bound_to_another_model_are_refused():
    cat, other = ld.load("cat"), ld.load("cat")
    with pytest.raises(ValueError, match="bound to another model"):
        ld.simulate(cat, cat.neutral(), np.zeros(cat.nv), duration=0.1, dt=0.05, forces=bind_forces(other, Gravity()))
