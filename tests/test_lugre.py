"""LuGre friction (ld.forces.LuGre, a Ground friction with state of its own) against closed forms
and an independent integration of the reduced equations.

The test body is a puck: a planar base (x, y, θ) with a sphere held at a fixed depth δ in the
ground, so that the normal force N = k δ is constant and the contact is exactly the 1-D LuGre
system m v̇ = F − N (σ0 z + σ1 ż) − σ2 v, ż = v − σ0 |v| z / g(v) of Canudas de Wit et al.
(1995); a gravity component along x is the applied force F = m g_x.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

import locodyn as ld
from locodyn.forces import Ground, LuGre, bind_forces

MASS, RADIUS = 1.0, 0.05
STIFFNESS, DEPTH = 1.0e4, 1.0e-3
NORMAL = STIFFNESS * DEPTH  # N = k δ = 10 N
FRICTION = LuGre(static=0.6, kinetic=0.3, stiffness=100.0, damping=6.0, viscous=2.0, stribeck_velocity=1.0)
#: the adaptive integrator's tolerances for these runs, and what they give on the state
RTOL, ATOL = 1e-10, 1e-12
STATE_TOL = 1e-7
#: an equilibrium reached by an exponential decay of rate ≥ 20 /s over the run: exact to rounding
EQUILIBRIUM_TOL = 1e-9
#: compiled form against the Python form (differently ordered sums)
FORMS_TOL = 1e-12


def puck(push):
    """The puck, pushed along x by the gravity component g_x = push / MASS (m/s²)."""
    b = ld.ModelBuilder("puck", base="planar", gravity=(push / MASS, 0.0, -9.81))
    b.add_base("puck", mass=MASS, inertia=0.4 * MASS * RADIUS ** 2 * np.eye(3))
    b.add_geometry("puck", "sphere", radius=RADIUS)
    return b.build()


def ground(friction=FRICTION):
    # the sphere's lowest point at z = −r: the plane at −r + δ holds it δ deep
    return Ground(STIFFNESS, 0.0, friction, height=-RADIUS + DEPTH)


def run(push, v0, duration):
    model = puck(push)
    v = np.zeros(model.nv)
    v[0] = v0
    return ld.simulate(model, model.neutral(), v, duration=duration, dt=0.05, forces=[ground()],
                       integrator="adaptive", rtol=RTOL, atol=ATOL)


def test_sliding_matches_the_reduced_lugre_equations():
    """Launched at 1 m/s with no push, the puck slows and stops: x, v and the bristle z equal an
    independent stiff integration (SciPy's Radau) of the 1-D equations."""
    f = FRICTION
    tr = run(0.0, 1.0, 2.0)

    def rhs(t, y):
        x, v, z = y
        g = f.kinetic + (f.static - f.kinetic) * np.exp(-((v / f.stribeck_velocity) ** 2))
        zd = v - f.stiffness * abs(v) * z / g
        return [v, -(NORMAL * (f.stiffness * z + f.damping * zd) + f.viscous * v) / MASS, zd]

    ref = solve_ivp(rhs, (0.0, 2.0), [0.0, 1.0, 0.0], method="Radau", t_eval=tr.t, rtol=1e-12, atol=1e-14)
    assert ref.success
    np.testing.assert_allclose(tr.q[:, 0], ref.y[0], rtol=0, atol=STATE_TOL)
    np.testing.assert_allclose(tr.v[:, 0], ref.y[1], rtol=0, atol=STATE_TOL)
    np.testing.assert_allclose(tr.force_state[:, 0], ref.y[2], rtol=0, atol=STATE_TOL)
    assert abs(tr.v[-1, 0]) < 1e-3, "the case does not stop"
    # it slid (3.8 cm), and stopped short of where a Coulomb μ_c alone would have let it go
    assert 0.01 < tr.q[-1, 0] < 1.0 / (2 * f.kinetic * NORMAL / MASS)


def test_steady_sliding_follows_the_stribeck_curve():
    """Pushed with F = 6.5 N > μ_s N, the puck reaches the speed v* of the steady LuGre friction,
    N g(v*) + σ2 v* = F (the Stribeck curve; its only root above its hump)."""
    push = 6.5
    tr = run(push, 0.0, 24.0)  # the approach has a time constant of about 1.5 s
    v_star = brentq(lambda s: FRICTION.steady_friction(NORMAL, s) - push, 1.0, 3.0)
    assert abs(tr.v[-1, 0] - v_star) < EQUILIBRIUM_TOL * max(1.0, v_star), (tr.v[-1, 0], v_star)
    # steady bristle deflection z = g(v*) / σ0
    g = (FRICTION.steady_friction(NORMAL, v_star) - FRICTION.viscous * v_star) / NORMAL
    assert abs(tr.force_state[-1, 0] - g / FRICTION.stiffness) < EQUILIBRIUM_TOL


def test_stiction_holds_a_load_below_breakaway():
    """Pushed with F = 4 N < μ_s N = 6 N (but above μ_c N = 3 N), the puck does not creep: it
    comes to rest with the bristles carrying the load, σ0 z N = F, where a regularised Coulomb
    law would slide."""
    push = 4.0
    tr = run(push, 0.0, 3.0)
    assert abs(tr.v[-1, 0]) < EQUILIBRIUM_TOL
    assert abs(tr.force_state[-1, 0] - push / (FRICTION.stiffness * NORMAL)) < EQUILIBRIUM_TOL
    assert tr.q[-1, 0] < 2 * push / (FRICTION.stiffness * NORMAL)  # pre-sliding only: millimetres
    coulomb = ld.simulate(puck(push), puck(push).neutral(), np.zeros(3), duration=3.0, dt=0.05,
                          forces=[ground(0.45)], integrator="adaptive", rtol=RTOL, atol=ATOL)
    assert coulomb.v[-1, 0] > 1e-4, "the regularised Coulomb puck should creep"


def test_energy_balance_and_dissipation():
    tr = run(0.0, 1.0, 2.0)
    assert np.max(np.abs(tr.energy_residual())) < 1e-8
    lost = tr.dissipated_energy()
    assert np.all(np.diff(lost) > -1e-9), "the friction gave energy back"
    assert lost[-1] > 0.4, "the puck's ½ m v² = 0.5 J was not dissipated"


def test_compiled_form_equals_python_form(rng):
    """A snake on LuGre ground at random bristle states: wrenches, potential and ż of the
    compiled program, through a Data and ld.engine, equal the Python form."""
    model = ld.load("snake_ground", n_links=4)
    g = Ground(2000.0, 10.0, FRICTION)
    data = ld.Data(model, forces=[g])
    q = model.neutral()
    q[2] = 0.008
    q[3:7] = np.cos(0.025), 0.0, np.sin(0.025), 0.0  # pitched 0.05 rad: the tail lifts off
    q[7:] = rng.normal(scale=0.3, size=model.nv - 6)
    data.q[:] = q
    data.v[:] = rng.normal(scale=0.2, size=model.nv)
    data.force_state[:] = rng.normal(scale=1e-3, size=data.force_state.shape)
    ld.engine.kinematics(model, data)
    ld.engine.forces(model, data, 0.0)
    H = ld.forward_kinematics(model, q)
    z = data.force_state.copy()
    np.testing.assert_allclose(data.fext, g.wrenches(model, 0.0, H, data.B_v_B, z), rtol=0, atol=FORMS_TOL)
    np.testing.assert_allclose(data.energy[0], g.potential_energy(model, 0.0, H, z), rtol=FORMS_TOL)
    np.testing.assert_allclose(data.force_state_rate, g.state_rate(model, 0.0, H, data.B_v_B, z), rtol=0,
                               atol=FORMS_TOL)
    touching = data.contacts[:, 5] > 0.0
    assert touching.any() and not touching.all(), "the case needs points in and out of contact"
    # out of contact the bristles relax at −z / T
    rate = data.force_state_rate.reshape(-1, 3)
    np.testing.assert_allclose(rate[~touching], -z.reshape(-1, 3)[~touching] / FRICTION.release_time,
                               rtol=FORMS_TOL)
    assert bind_forces(model, [g]).nstate == data.force_state.shape[0] == 3 * data.contacts.shape[0]


def test_force_state_is_saved_and_loaded(tmp_path):
    tr = run(0.0, 1.0, 0.2)
    tr.save(tmp_path / "t.npz")
    back = ld.Trajectory.load(tmp_path / "t.npz")
    np.testing.assert_array_equal(back.force_state, tr.force_state)


@pytest.mark.parametrize("kwargs, message", [
    (dict(static=0.3, kinetic=0.5, stiffness=1.0), "kinetic .* must not exceed static"),
    (dict(static=0.6, kinetic=0.0, stiffness=1.0), "LuGre: kinetic"),
    (dict(static=0.6, kinetic=0.3, stiffness=-1.0), "LuGre: stiffness"),
    (dict(static=0.6, kinetic=0.3, stiffness=1.0, damping=-1.0), "LuGre: damping"),
    (dict(static=0.6, kinetic=0.3, stiffness=1.0, stribeck_velocity=0.0), "LuGre: stribeck_velocity"),
    (dict(static=0.6, kinetic=0.3, stiffness=1.0, release_time=float("nan")), "LuGre: release_time"),
])
def test_bad_parameters_are_named(kwargs, message):
    with pytest.raises(ValueError, match=message):
        LuGre(**kwargs)


def test_bad_state_shape_is_named():
    model = puck(0.0)
    bound = bind_forces(model, [ground()])
    with pytest.raises(ValueError, match=r"state: expected the force models' state, shape \(3,\)"):
        bound.at(model.neutral(), np.zeros(3), 0.0, state=np.zeros(2))
