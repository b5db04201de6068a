"""The SE(2) base step against closed-form planar motions.

Oracles, written out here without the library's exponential map:

* a rigid planar system in void (a random planar chain whose joints a constant gait holds
  still) moves as a free rigid body: its centre of mass (from Pinocchio) on a straight line at
  constant velocity, its heading at constant rate Ω. With the centre of mass at rest the base
  twist is constant and the base origin runs on a circle about it; every RKMK scheme is then
  exact up to rounding. With the centre of mass drifting the base twist rotates in the body
  frame, and RK4 follows the exact motion to its truncation error;
* ``model.integrate`` on a planar base: g exp(η t) as a rotation by Ω t about the instantaneous
  centre of rotation p + R(θ) ρ, ρ = (−V_y, V_x)/Ω (a straight line when Ω = 0), evaluated in
  extended precision (long double).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import locodyn as ld
from pinocchio_bridge import PinocchioTwin

#: constant base twist: every scheme is exact, rounding only (measured ≤ 7.1e-14 over 500 steps)
CIRCLE_TOL = 1e-12
#: the constant twist stays constant, its recorded derivative zero (measured ≤ 7e-16)
STILL_TWIST_TOL = 1e-13
#: drifting centre of mass, RK4 at dt = DRIFT_DT over DURATION: its truncation error (measured
#: 4.4e-9 m at dt = 5e-3 s, falling 16× per halving)
DRIFT_RK4_TOL = 1e-10
DRIFT_DT = 1e-3
#: model.integrate against the long-double oracle, relative to max(1, |ρ|) (measured ≤ 3.6e-15 over
#: 200 random steps per Ω)
INTEGRATE_TOL = 1e-13

#: the heading rate (rad/s) and the constant joint angles that make the chain one rigid body
OMEGA = 3.0
JOINT_ANGLES = (0.4, -0.7, 1.1)
DURATION, DT = 2.5, 5e-3


@pytest.fixture(scope="module")
def rigid(random_model):
    """(model, twin, q0, c_B): a random planar chain in void, its joints at JOINT_ANGLES, a base
    pose off the origin; c_B (2,) its centre of mass in the base frame (Pinocchio)."""
    case = random_model("planar", "chain", 4, 3, gravity=(0.0, 0.0, 0.0))
    model = case.model
    assert model.nv - model.nv_base == len(JOINT_ANGLES)
    twin = PinocchioTwin(case.text, model)
    q0 = np.concatenate([[0.7, -0.4, 2.5], JOINT_ANGLES])
    c_W = np.array(pin.centerOfMass(twin.pm, twin.pd, twin.q_to_pin(q0)))
    c_B = rot(q0[2]).T @ (c_W[:2] - q0[:2])
    assert np.linalg.norm(c_B) > 0.1  # the base origin is off the centre of mass: a real circle
    return model, twin, q0, c_B


def rot(theta):
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s], [s, c]])


def cross_z(omega, x):
    """(Ω ẑ) × x for a planar vector x (2,)."""
    return omega * np.array([-x[1], x[0]])


def simulate_rigid(model, q0, v_base, integrator, dt=DT):
    v0 = np.concatenate([v_base, np.zeros(len(JOINT_ANGLES))])
    gait = ld.gaits.constant(JOINT_ANGLES)
    kw = dict(rtol=1e-10, atol=1e-12) if integrator == "adaptive" else {}
    return ld.simulate(model, q0, v0, duration=DURATION, dt=dt, gait=gait, integrator=integrator, **kw)


@pytest.mark.parametrize("integrator", ["rk4", "euler", "adaptive"])
def test_constant_twist_runs_on_a_circle_about_the_centre_of_mass(rigid, integrator):
    """Centre of mass at rest: V = −Ω ẑ × c_B, the base origin at c_W − R(θ₀ + Ω t) c_B."""
    model, _, q0, c_B = rigid
    v_base = np.concatenate([-cross_z(OMEGA, c_B), [OMEGA]])
    tr = simulate_rigid(model, q0, v_base, integrator)
    t = tr.t
    theta = q0[2] + OMEGA * t
    c_W = q0[:2] + rot(q0[2]) @ c_B
    p = c_W - np.einsum("tij,j->ti", np.array([rot(a) for a in theta]), c_B)
    np.testing.assert_allclose(tr.q[:, 2], theta, rtol=0, atol=CIRCLE_TOL)
    np.testing.assert_allclose(tr.q[:, :2], p, rtol=0, atol=CIRCLE_TOL)
    np.testing.assert_allclose(tr.q[:, 3:], np.broadcast_to(JOINT_ANGLES, (len(t), 3)), rtol=0, atol=0)
    np.testing.assert_allclose(tr.v[:, :3], np.broadcast_to(v_base, (len(t), 3)), rtol=0, atol=STILL_TWIST_TOL)
    np.testing.assert_allclose(tr.base_acc, 0.0, rtol=0, atol=STILL_TWIST_TOL)
    assert OMEGA * DURATION > 2 * np.pi  # more than a full turn


def test_drifting_centre_of_mass_follows_the_free_rigid_motion(rigid):
    """Centre of mass at constant world velocity u, heading rate Ω: c_W(t) = c_W0 + u t,
    p(t) = c_W(t) − R(θ₀ + Ω t) c_B; the body twist η(t) = (R(θ)ᵀ u − Ω ẑ × c_B, Ω) turns."""
    model, twin, q0, c_B = rigid
    u = np.array([0.8, -0.5])
    v_base = np.concatenate([rot(q0[2]).T @ u - cross_z(OMEGA, c_B), [OMEGA]])
    tr = simulate_rigid(model, q0, v_base, "rk4", dt=DRIFT_DT)
    t = tr.t
    theta = q0[2] + OMEGA * t
    R = np.array([rot(a) for a in theta])
    c_W = q0[:2] + rot(q0[2]) @ c_B + t[:, None] * u
    p = c_W - np.einsum("tij,j->ti", R, c_B)
    np.testing.assert_allclose(tr.q[:, 2], theta, rtol=0, atol=DRIFT_RK4_TOL)
    np.testing.assert_allclose(tr.q[:, :2], p, rtol=0, atol=DRIFT_RK4_TOL)
    V = np.einsum("tji,j->ti", R, u) - cross_z(OMEGA, c_B)[None, :]
    np.testing.assert_allclose(tr.v[:, :2], V, rtol=0, atol=DRIFT_RK4_TOL)
    # the centre of mass of the simulated states, by Pinocchio, is on the line
    for k in range(0, len(t), 250):
        c = np.array(pin.centerOfMass(twin.pm, twin.pd, twin.q_to_pin(tr.q[k])))
        np.testing.assert_allclose(c[:2], c_W[k], rtol=0, atol=DRIFT_RK4_TOL)


def se2_step_long_double(q, v, dt):
    """The planar base moved by exp(η dt) in long double: a rotation by Ω dt about the
    instantaneous centre of rotation (straight line when Ω = 0); (x, y, θ) and |ρ|."""
    ld_ = np.longdouble
    x, y, th = (ld_(a) for a in q[:3])
    vx, vy, w = (ld_(a) for a in v[:3])
    h = ld_(dt)
    c, s = np.cos(th), np.sin(th)
    if w == 0:
        return np.array([x + h * (c * vx - s * vy), y + h * (s * vx + c * vy), th]), 0.0
    rx, ry = -vy / w, vx / w  # ρ in the base frame: V + Ω ẑ × ρ = 0
    cx, cy = x + c * rx - s * ry, y + s * rx + c * ry  # the centre, in the world
    th1 = th + w * h
    c1, s1 = np.cos(th1), np.sin(th1)
    out = np.array([cx - (c1 * rx - s1 * ry), cy - (s1 * rx + c1 * ry), th1])
    return out, float(np.hypot(rx, ry))


@pytest.mark.parametrize("omega", [0.0, 1e-4, 0.37, -2.0, np.pi, 11.0])
def test_model_integrate_planar_is_the_se2_exponential(random_model, rng, omega):
    """Random q (base off the origin), v with the given Ω, dt; the joints move by v dt."""
    model = random_model("planar", "branched", 6, 2).model
    assert model.nv > model.nv_base
    for _ in range(5):
        q = model.random_configuration(rng)
        q[:2] = rng.normal(size=2) * 3.0
        v = rng.normal(size=model.nv)
        v[2] = omega
        dt = float(rng.uniform(0.1, 1.5))
        want, rho = se2_step_long_double(q, v, dt)
        got = model.integrate(q, v, dt)
        err = np.abs(got[:3] - want.astype(np.float64)).max()
        assert err <= INTEGRATE_TOL * max(1.0, rho), (omega, err, rho)
        np.testing.assert_array_equal(got[3:], q[3:] + v[3:] * dt)
    # batched rows are the same steps
    Q = np.stack([model.random_configuration(rng) for _ in range(3)])
    V = rng.normal(size=(3, model.nv))
    V[:, 2] = omega
    batch = model.integrate(Q, V, 0.3)
    for k in range(3):
        want, rho = se2_step_long_double(Q[k], V[k], 0.3)
        assert np.abs(batch[k, :3] - want.astype(np.float64)).max() <= INTEGRATE_TOL * max(1.0, rho)
