"""The soft continuum snake: ground friction and muscle torques on a free GVS rod.

Checks, each against an independent oracle or an invariant:

* the ground law (:mod:`locodyn.cosserat.contact`) against its closed form at chosen slip
  directions and tangent tilts, and against PyElastica's exact kinetic law away from zero slip;
* its generalised force Σ w Jᵀ f̄ is the virtual power of the force densities: Q·v equals
  Σ w F·v with the section velocities by central differences of the poses (not the twists);
* a straight rod sliding on the plane decelerates at μ g (forward, backward, lateral: the
  closed-form kinetic-friction motion v = v₀ − μ g t);
* the muscle couple field equals PyElastica's ``MuscleTorques`` junction couples (rebuilt from
  its element torques), and its weak form bends a rod to the curvature K_z = τ/EI (the sign:
  a positive couple on the distal element bends towards +K_z, as in PyElastica);
* the snake (``examples/soft_snake.py``) crawls forward, X = L end first, against the wave, and
  its momentum balances the impulse of gravity and the ground (the invariant of the crawl);
  its speed agrees with PyElastica's continuum snake on the same case (a recorded run, see
  ELASTICA_SPEED; the benchmark runs PyElastica live);
* its energy balances the works recorded (kinetic + elastic + gravity − muscle_work −
  ground_work, and − drag_work in a fluid), the residual falling at the integrator's order 2.
"""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

from locodyn.cosserat import Rod, gvs
from locodyn.cosserat.contact import (AnisotropicGround, ground_arrays, ground_force,
                                      ground_resultant, ground_wrench)
from locodyn.cosserat.dynamics import simulate_soft
from locodyn.cosserat.grid import GVSGrid
from locodyn.cosserat.muscles import MuscleTorques, muscle_forces
from locodyn.forces import ResistiveForceTheory
from locodyn.lie import se3

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
G = 9.80665

#: the ground law against its closed form (round-off of a few flops: observed ≤ 6e-15 of N)
LAW_TOL = 1e-12
#: against PyElastica's exact unit slip at |v| = 0.5 m/s, v_tol = 1e-4 m/s: the smoothing's
#: relative effect (v_tol/|v|)²/2 = 2e-8 (observed 2.0e-8)
ELASTICA_LAW_RTOL = 5e-8
#: Q·v against Σ w F·v with finite-difference velocities (step 1e-6: O(h²) ≈ 1e-12 of the
#: velocities, amplified by the friction slope μN/v_tol; observed 3.4e-12 relative)
POWER_RTOL = 1e-8
#: the sliding rod's velocity against v₀ − μ g t (generalised-α is exact for a constant force;
#: the smoothing's (v_tol/v)²/2 ≤ 3e-12 at v ≥ 0.4 m/s, v_tol = 1e-6; observed 3e-13 m/s)
SLIDE_TOL = 1e-9
#: the muscle couple against PyElastica's junction couples (same spline, same phase: round-off,
#: observed 2e-16 of the amplitude)
MUSCLE_TOL = 1e-12
#: the static curvature under the muscle stress against τ/EI (a degree-1 field on Legendre(3):
#: exact but for round-off; observed 4e-16 relative)
CURVATURE_RTOL = 1e-10
#: momentum change against the trapezoidal impulse of gravity + ground (the generalised-α
#: velocity update is second order: observed 1.4e-3 of the one-step impulse scale Σ|F| dt at
#: dt = 1e-2 s)
MOMENTUM_RTOL = 5e-3
#: PyElastica's continuum snake, this case, mean forward speed over the second period (m/s):
#: 27.13 mm/s at 50 elements / dt 1e-4 s, 27.40 at 100 elements / dt 5e-5 s (recorded with
#: benchmarks/cosserat.py's elastica_snake, installed PyElastica); their mean
ELASTICA_SPEED = 27.27e-3
#: our coarse test run (4 yaw modes, 4 intervals, dt = 1e-2 s, v_tol = 1e-3) against it: observed
#: 1.2 %; PyElastica's own change between its two resolutions is 1.0 %, our converged run (8
#: modes, 12 intervals, dt = 2.5e-3 s, v_tol = 1e-4: 27.135 mm/s) is 0.5 % from it
SPEED_RTOL = 3e-2
#: the snake's energy balance E − E(0) − W_muscles − W_ground (− W_drag) against the works'
#: scale, at dt = 4 ms over the first half period (generalised-α and the trapezoidal works are
#: second order: observed 6.3e-5 at 4 ms, 1.6e-5 at 2 ms; with the RFT drag 3.1e-5, 7.7e-6)
ENERGY_BALANCE_RTOL = 2e-4
#: its observed order between dt = 4 and 2 ms (observed 2.0)
ENERGY_ORDER_MIN = 1.8


def _load(name):
    spec = importlib.util.spec_from_file_location(f"example_{name}", EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _rot(axis, angle):
    w = np.zeros(3)
    w[axis] = angle
    R, _ = se3.exp(np.r_[np.zeros(3), w])
    return R


K_N, C_N, MU_F, MU_B, MU_L, V_TOL = 2e3, 3.0, 0.3, 0.45, 0.6, 1e-4


def _ground(tol=V_TOL, nu=0.0):
    return AnisotropicGround(K_N, C_N, mu_forward=MU_F, mu_backward=MU_B, mu_lateral=MU_L,
                         slip_tol=tol, velocity_damping=nu)


@pytest.mark.parametrize("theta", [0.0, math.pi, 0.5 * math.pi, -0.5 * math.pi,
                                   math.atan2(4.0, 3.0), 2.5])
@pytest.mark.parametrize("yaw, pitch", [(0.0, 0.0), (0.7, 0.0), (-1.1, 0.4)])
def test_ground_law_closed_form(theta, yaw, pitch):
    r, delta, vz, s = 0.004, 3e-4, -0.02, 0.5
    params = _ground().params()
    # tangent (cos β cos ψ, cos β sin ψ, −sin β): a = (cos ψ, sin ψ, 0), b = a × e_z
    Rw = _rot(2, yaw) @ _rot(1, pitch)
    x = np.array([0.1, -0.2, r - delta])
    v = np.array([s * math.cos(yaw + theta), s * math.sin(yaw + theta), vz])
    F = np.empty(3)
    N = ground_force(x, Rw, v, r, params, F)
    a = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    b = np.array([math.sin(yaw), -math.cos(yaw), 0.0])
    va, vb = s * math.cos(theta), -s * math.sin(theta)
    N_exp = K_N * delta - C_N * vz
    mu_a = 0.5 * (MU_F + MU_B) + 0.5 * (MU_F - MU_B) * math.tanh(va / V_TOL)
    root = math.sqrt(s * s + V_TOL**2)
    F_exp = N_exp * np.array([0.0, 0.0, 1.0]) - N_exp * (mu_a * va * a + MU_L * vb * b) / root
    assert abs(N - N_exp) <= LAW_TOL * N_exp
    assert np.abs(F - F_exp).max() <= LAW_TOL * N_exp
    # PyElastica's exact kinetic law: u = w/|w|, μ_a = μ_f (v_a > 0) or μ_b (v_a < 0)
    mu_el = MU_F if va > 1e-12 else (MU_B if va < -1e-12 else 0.5 * (MU_F + MU_B))
    F_el = N_exp * np.array([0.0, 0.0, 1.0]) - N_exp * (mu_el * va * a + MU_L * vb * b) / s
    assert np.abs(F - F_el).max() <= ELASTICA_LAW_RTOL * N_exp * MU_L


def test_ground_law_off_the_plane_and_lifting():
    params = _ground().params()
    F = np.empty(3)
    # above the plane (x_z > r): no force; pulling away fast (k δ − c v_z < 0): none either
    assert ground_force(np.array([0.0, 0.0, 0.0041]), np.eye(3), np.array([1.0, 0, 0]), 0.004,
                        params, F) == 0.0 and not np.any(F)
    assert ground_force(np.array([0.0, 0.0, 0.0039]), np.eye(3), np.array([1.0, 0, 1.0]), 0.004,
                        params, F) == 0.0 and not np.any(F)


def test_ground_generalised_force_is_the_virtual_power():
    rod = Rod(0.4, radius=0.005, density=1000.0, young=1e6, poisson=0.5,
              modes={"stretch": 1, "bend_y": 1, "bend_z": 2})
    grid = GVSGrid(rod, 4, base="free")
    rng = np.random.default_rng(3)
    q = np.r_[np.zeros(6), 0.02 * rng.standard_normal(grid.n - 6)]
    qd = np.r_[rng.standard_normal(6) * [0.3, 0.3, 0.01, 0.05, 0.05, 0.5],
               0.3 * rng.standard_normal(grid.n - 6)]
    # the head tilted down: part of the rod in contact
    R0 = _rot(1, 0.01) @ _rot(2, 0.3)
    p0 = np.array([0.0, 0.0, 0.006])
    ground = _ground(tol=1e-2, nu=0.0)
    params, line, radius = ground_arrays(grid, ground)
    R, p, J, eta, etadot = grid.work()[:5]
    gvs.forward(q, qd, grid.h, grid.Phi_m, grid.xi0_m, R, p, J, eta, etadot, True)
    Q = np.empty(grid.n)
    ground_wrench(R0, p0, R, p, J, eta, grid.w, line, radius, params, Q)

    def world(t):
        # the head g₀ exp(t η̂₀), the strain q + t q̇: sections' world positions and rotations
        Rs, ps = se3.exp(t * qd[:6])
        Rh, ph = R0 @ Rs, p0 + R0 @ ps
        Rk, pk = grid.poses(q + t * np.r_[np.zeros(6), qd[6:]])
        return Rh @ Rk, ph + pk @ Rh.T
    h = 1e-6
    Rw, x = world(0.0)
    v = (world(h)[1] - world(-h)[1]) / (2.0 * h)
    F = np.empty(3)
    power, scale = 0.0, 0.0
    contacts = 0
    for k in range(x.shape[0]):
        if grid.w[k] == 0.0:
            continue
        N = ground_force(x[k], Rw[k], v[k], radius[k], params, F)
        contacts += N > 0.0
        power += grid.w[k] * F @ v[k]
        scale += grid.w[k] * np.linalg.norm(F) * np.linalg.norm(v[k])
    assert 0 < contacts < 2 * grid.intervals  # some sections touch, some do not
    assert abs(Q @ qd - power) <= POWER_RTOL * scale


@pytest.mark.parametrize("direction, mu", [(0.0, MU_F), (math.pi, MU_B), (0.5 * math.pi, MU_L)])
def test_sliding_rod_decelerates_at_mu_g(direction, mu):
    r, rho = 0.005, 1000.0
    rod = Rod(0.3, radius=r, density=rho, young=1e6, poisson=0.5, modes={"bend_z": 1})
    line = rho * math.pi * r * r
    v0, T, dt = 1.0, 0.1, 1e-2
    head = (np.eye(3), np.array([0.0, 0.0, r - line * G / K_N]))
    u = np.array([math.cos(direction), math.sin(direction), 0.0])
    tr = simulate_soft(rod, T, dt, gravity=(0.0, 0.0, -G), clamp=None, head=head,
                       head_twist=np.r_[v0 * u, np.zeros(3)], ground=_ground(tol=1e-6),
                       intervals=2)
    # v(t) = v₀ − μ g t along the slip, x(t) = v₀ t − μ g t²/2
    speed = v0 - mu * G * tr.t
    assert np.abs(tr.head_twist[:, :3] - speed[:, None] * u).max() <= SLIDE_TOL
    disp = (v0 * tr.t - 0.5 * mu * G * tr.t**2)[:, None] * u
    assert np.abs(tr.head_p - head[1] - disp).max() <= SLIDE_TOL * T


def test_muscle_couple_is_pyelastica_junction_couple():
    ea = pytest.importorskip("elastica")
    L, n, period, lam = 0.35, 20, 2.0, 0.8
    b = np.array([3.4e-3, 3.3e-3, 4.2e-3, 2.6e-3, 3.6e-3, 3.5e-3])
    rod = ea.CosseratRod.straight_rod(n, np.zeros(3), np.array([1.0, 0.0, 0.0]),
                                      np.array([0.0, 0.0, 1.0]), L, 0.004, 1000.0,
                                      youngs_modulus=1e6, shear_modulus=1e6 / 1.5)
    law = ea.MuscleTorques(base_length=L, b_coeff=b, period=period,
                           wave_number=2.0 * np.pi / lam, phase_shift=0.3,
                           rest_lengths=rod.rest_lengths, ramp_up_time=1.5,
                           direction=np.array([0.0, 0.0, 1.0]), with_spline=True)
    ours = MuscleTorques(period, lam, b_coeff=b, phase_shift=0.3, ramp_up_time=1.5)
    for t in (0.4, 1.9, 3.3):
        rod.external_torques[:] = 0.0
        law.apply_torques(rod, np.float64(t))
        # element j gets τ_j − τ_{j+1} about its d1 = e_z: rebuild τ_j from the tail
        T = rod.external_torques[0]
        tau = np.zeros(n + 1)
        for j in range(n - 1, 0, -1):
            tau[j] = T[j] + tau[j + 1]
        assert abs(T[0] + tau[1]) <= MUSCLE_TOL * np.abs(b).max()
        X = np.arange(1, n) * L / n
        assert np.abs(ours.torque(X, L, t) - tau[1:n]).max() <= MUSCLE_TOL * np.abs(b).max()


@pytest.mark.parametrize("travel, towards", [("head", -1.0), ("tail", 1.0)])
def test_muscle_wave_travels_the_way_it_says(travel, towards):
    """After the ramp, τ(X, t + δ) = τ(X − c δ, t) with c = ±λL/T: the crests move towards X = 0
    for travel="head" (PyElastica's law) and towards X = L for "tail", at λL/T m/s."""
    L, period, lam, delta = 0.35, 2.0, 0.8, 0.13
    m = MuscleTorques(period, lam, 2e-3, phase_shift=0.4, ramp_up_time=0.5, travel=travel)
    X = np.linspace(0.1, 0.25, 7)
    shift = towards * lam * L * delta / period
    later, earlier = m.torque(X, L, 1.1 + delta), m.torque(X - shift, L, 1.1)
    assert np.abs(later - earlier).max() <= MUSCLE_TOL * 2e-3
    assert np.abs(later - m.torque(X, L, 1.1)).max() > 1e3 * MUSCLE_TOL * 2e-3  # it does move


def test_muscle_stress_bends_to_tau_over_EI():
    L, r, E = 0.35, 0.004, 1e6
    rod = Rod(L, radius=r, density=1000.0, young=E, shear=E / 1.5, modes={"bend_z": 3})
    grid = GVSGrid(rod, 4)
    # τ(s) = A(s) sin(2π(t/T − s/λ)) with λ → ∞ and t = T/4: τ = A(s) = a₀ + a₁ s, s = 1 − X/L
    a0, a1 = 2e-3, -1.5e-3
    m = MuscleTorques(1.0, 1e12, lambda s: a0 + a1 * s, ramp_up_time=1e-3)
    f = muscle_forces(grid, [m], [0.25])[0]
    # statics: K q + ∫ Φᵀ Λ_a dX = 0
    q = np.linalg.solve(grid.K, -f)
    EI = E * math.pi * r**4 / 4.0
    kz = grid.strain(q)[:, 5]
    expected = (a0 + a1 * (1.0 - grid.X / L)) / EI
    assert np.abs(kz - expected).max() <= CURVATURE_RTOL * np.abs(expected).max()


def test_soft_snake_crawls_forward_and_balances_momentum():
    ex = _load("soft_snake")
    out = ex.main(periods=2, dt=1e-2, degree=4, intervals=4, slip_tol=1e-3, verbose=False)
    v = out["velocities"]
    # forward (+x: the X = L end first, the wave runs towards X = 0), little lateral drift
    assert v[-1, 0] > 0.0 and abs(v[-1, 1]) < 0.1 * v[-1, 0]
    assert abs(v[-1, 0] - ELASTICA_SPEED) <= SPEED_RTOL * ELASTICA_SPEED
    # flat on the ground: the sections stay upright and at the penalty height
    assert out["tilt"] < 1e-8 and out["lowest"] > 0.0

    # momentum balance over one period, every step recorded: P(t) − P(0) = ∫ (m g + F_ground)
    rod, muscles, ground, head = ex.snake_case(4, 1e-3)
    dt = 1e-2
    tr = simulate_soft(rod, ex.PERIOD, dt, gravity=(0.0, 0.0, -G), clamp=None, head=head,
                       muscles=muscles, ground=ground, intervals=4, rho_inf=0.5)
    grid = GVSGrid(rod, 4, base="free")
    mass = rod.mass()
    force = np.array([ground_resultant(grid, ground, tr.head_R[i], tr.head_p[i], tr.q[i],
                                       tr.qdot[i], tr.head_twist[i])
                      for i in range(tr.t.shape[0])]) + mass * np.array([0.0, 0.0, -G])
    impulse = np.concatenate([np.zeros((1, 3)), np.cumsum(0.5 * dt * (force[1:] + force[:-1]),
                                                          axis=0)])
    dP = tr.momentum[:, :3] - tr.momentum[0, :3]
    scale = np.abs(force[:, :2]).sum(axis=0).max() * dt
    assert np.abs(dP[:, :2] - impulse[:, :2]).max() <= MOMENTUM_RTOL * scale


@pytest.mark.parametrize("drag", [None, ResistiveForceTheory(c_t=5.0, c_n=10.0)])
def test_soft_snake_energy_balances_the_muscles_and_the_ground(drag):
    # E(t) − E(0) = W_muscles + W_ground (+ W_drag): every load's work recorded apart
    ex = _load("soft_snake")
    rod, muscles, ground, head = ex.snake_case(4, 1e-3)
    errors, scale = [], 0.0
    for dt in (4e-3, 2e-3):
        tr = simulate_soft(rod, 0.5, dt, gravity=(0.0, 0.0, -G), clamp=None, head=head,
                           muscles=muscles, ground=ground, drag=drag, intervals=4, rho_inf=0.5,
                           output_every=int(round(0.02 / dt)))
        e = tr.energy
        works = e["muscle_work"] + e["ground_work"] + (0.0 if drag is None else e["drag_work"])
        balance = e["kinetic"] + e["elastic"] + e["gravity"] - works
        errors.append(np.abs(balance - balance[0]).max())
        # the ground takes a share of the muscles' work (observed 23 %, 15 % in the fluid), the
        # drag too where there is one (12 %)
        W_m = np.abs(e["muscle_work"]).max()
        assert np.abs(e["ground_work"]).max() > 0.1 * W_m
        assert drag is None or np.abs(e["drag_work"]).max() > 0.05 * W_m
        scale = max(np.abs(e["muscle_work"]).max(), np.abs(e["ground_work"]).max())
    assert errors[0] <= ENERGY_BALANCE_RTOL * scale
    assert math.log2(errors[0] / errors[1]) >= ENERGY_ORDER_MIN


@pytest.mark.parametrize("make, word", [
    (lambda: AnisotropicGround(-1.0, mu_forward=0.1, mu_backward=0.1, mu_lateral=0.1), "stiffness"),
    (lambda: AnisotropicGround(1e3, mu_forward=-0.1, mu_backward=0.1, mu_lateral=0.1),
     "mu_forward"),
    (lambda: AnisotropicGround(1e3, mu_forward=0.1, mu_backward=0.1, mu_lateral=0.1, slip_tol=0.0),
     "slip_tol"),
    (lambda: MuscleTorques(0.0, 1.0, 1e-3), "period"),
    (lambda: MuscleTorques(1.0, 1.0), "amplitude"),
    (lambda: MuscleTorques(1.0, 1.0, 1e-3, component="stretch"), "component"),
    (lambda: MuscleTorques(1.0, 1.0, b_coeff=[1.0, 2.0]), "b_coeff"),
    (lambda: MuscleTorques(1.0, 1.0, 1e-3, travel="up"), "travel"),
])
def test_bad_snake_inputs_name_the_argument(make, word):
    with pytest.raises(ValueError, match=word):
        make()


def test_the_ground_needs_a_free_rod():
    # muscles act on clamped rods too (tests/test_cosserat_clamped_muscles.py); the ground not
    rod = Rod(0.3, radius=0.005, density=1000.0, young=1e6, poisson=0.5, modes={"bend_z": 1})
    simulate_soft(rod, 0.01, 1e-3, muscles=MuscleTorques(1.0, 1.0, 1e-3))
    with pytest.raises(ValueError, match="clamp"):
        simulate_soft(rod, 0.01, 1e-3, ground=_ground())
    with pytest.raises(ValueError, match="ground"):
        simulate_soft(rod, 0.01, 1e-3, clamp=None, ground="plane")
