"""Viscous drag (resistive force theory) along a free soft rod: simulate_soft(..., drag=RFT).

Checks, each against an independent oracle or an invariant:

* the drag's generalised force Q = Σ w Jᵀ (Rᵀ F, 0) is the virtual power of its force density:
  Q·v equals ∫ F·v dX (:func:`contact.drag_power`) at a random state; with the ground in the
  same kernel the two generalised forces add;
* a straight rod translating decays as V₀ exp(−c t/ρA), c = c_n across and c_t along its axis,
  with the generalised-α's second order in dt;
* a straight rod spinning about the vertical through its midpoint decays as
  ω₀ exp(−t c_n L³/12 / I), I = ρA L³/12 + ρ I_z L, its midpoint at rest;
* a soft rod flapping: E(t) − E(0) = the recorded drag work (to the integrator's accuracy, which
  falls with dt), the work never increases (and does not depend on ``output_every``), and
  dP/dt = ∫ F dX (the resultant :func:`contact.ground_resultant` with the drag);
* muscles (a travelling wave) make the rod swim against the wave at low Reynolds number; the
  reversed wave reverses the speed; the net displacement per period scales with the amplitude²;
* drag=None is the run without the keyword, bit for bit; bad ``drag`` is a clear ValueError;
* a clamped cantilever vibrating in the viscous fluid: E(t) − E(0) = drag work, and its tip
  follows the first mode's damped oscillator (uniform lateral drag c_n is mass-proportional
  damping of Euler–Bernoulli: every mode decays at γ = c_n/2ρA), under- and overdamped, in void
  and with an added mass (γ = c_n/2(ρA + m_a)).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import locodyn as ld
from locodyn.cosserat import Legendre, Rod, gvs
from locodyn.cosserat.contact import (AnisotropicGround, drag_power, ground_arrays,
                                      ground_resultant, ground_wrench)
from locodyn.cosserat.dynamics import simulate_soft
from locodyn.cosserat.grid import GVSGrid
from locodyn.cosserat.muscles import MuscleTorques
from locodyn.lie import se3

L, RADIUS, DENSITY = 1.0, 0.01, 1000.0
LINE = DENSITY * math.pi * RADIUS**2  # ρA (kg/m)
CT, CN = 0.25, 0.5  # N s/m²
NO_GRAVITY = (0.0, 0.0, 0.0)

#: Q·v against ∫ F·v dX (round-off of a sum of ~30 terms: observed 2.2e-16 relative)
POWER_RTOL = 1e-12
#: translation against the exponentials at dt = 10 ms (observed 7.8e-6 of V₀ with ρ∞ = 1 and
#: 0.9; 1.2e-4 at 40 ms, 3.1e-5 at 20 ms)
TRANSLATION_TOL = 2e-5
#: the observed order of that error in dt (observed 2.000, 2.000 for ρ∞ = 1 and 0.9)
ORDER_LOW, ORDER_HIGH = 1.9, 2.1
#: the spin against the exponential, dt = 10 ms, 0.5 s, relative to ω₀ (observed 7.6e-6; 3.0e-5
#: at 20 ms: order 2.000; ω falls to 0.45 ω₀)
SPIN_TOL = 2e-5
#: the midpoint of the spinning rod stays at rest (round-off: observed ~1e-16 m)
REST_TOL = 1e-12
#: |E − E(0) − W| / |W(T)| of the flapping rod, ρ∞ = 1 (no numerical dissipation): the
#: generalised-α energy error and the trapezoidal work are both O(dt²); observed 3.3e-5 at
#: dt = 5 ms, 1.0e-5 at 2.5 ms (ratio 3.2, approaching 4)
ENERGY_TOL = 1e-4
ENERGY_RATIO = 2.5
#: dP/dt by central differences of the recorded momentum against ∫ F dX, relative to
#: max |∫F dX| (observed 5.4e-4 at dt = 2.5 ms, 6.8e-4 at 5 ms: the differences' error on the
#: first, fast-flapping steps; a wrong sign or factor in the resultant gives O(1))
MOMENTUM_RTOL = 2e-3
#: swimming: the reversed wave's speed against the forward one's (observed 1.1e-5 relative; the
#: uniform rod is symmetric under X → L − X, the phases differ only by the start)
REVERSE_RTOL = 1e-3
#: displacement per period at amplitude 2A over that at A against 4 (observed 3.998; the
#: lateral excursion is 0.35 % L at A = 1 N m, the speed 8.4e-5 L per period)
SQUARE_RTOL = 0.02


def _drag(ct=CT, cn=CN):
    return ld.forces.ResistiveForceTheory(ct, cn)


def _stiff_rod(modes):
    return Rod(L, radius=RADIUS, density=DENSITY, young=1e9, shear=4e8, modes=modes)


def test_generalised_force_is_the_virtual_power_of_the_density():
    rod = Rod(L, radius=RADIUS, density=DENSITY, young=1e7, shear=4e6,
              modes={"bend_z": Legendre(2), "bend_y": Legendre(1), "stretch": Legendre(1)})
    grid = GVSGrid(rod, 4, base="free")
    params, line, radius = ground_arrays(grid, None, _drag())
    rng = np.random.default_rng(3)
    q = np.r_[np.zeros(6), 0.3 * rng.standard_normal(grid.n - 6)]
    v = rng.standard_normal(grid.n)
    R, p, J, eta, etadot = grid.work()[:5]
    gvs.forward(q, v, grid.h, grid.Phi_m, grid.xi0_m, R, p, J, eta, etadot, True)
    Q = np.empty(grid.n)
    R0 = se3.exp(np.array([0.1, -0.2, 0.3, 0.4, 0.5, -0.6]))[0]
    ground_wrench(R0, np.array([1.0, 2.0, 3.0]), R, p, J, eta, grid.w, line, radius, params, Q)
    P = drag_power(eta, grid.w, params)
    assert P < 0.0
    assert abs(Q @ v - P) <= POWER_RTOL * abs(P)


def test_drag_and_ground_superpose_in_the_kernel():
    # one kernel, two laws: ground + drag = ground alone + drag alone (to round-off)
    rod = Rod(L, radius=RADIUS, density=DENSITY, young=1e7, shear=4e6,
              modes={"bend_z": Legendre(2), "bend_y": Legendre(1)})
    grid = GVSGrid(rod, 4, base="free")
    ground = AnisotropicGround(2e3, 1.0, mu_forward=0.3, mu_backward=0.5, mu_lateral=0.7,
                               slip_tol=1e-3, velocity_damping=0.1)
    rng = np.random.default_rng(5)
    q = np.r_[np.zeros(6), 0.2 * rng.standard_normal(grid.n - 6)]
    v = 0.1 * rng.standard_normal(grid.n)
    R, p, J, eta, etadot = grid.work()[:5]
    gvs.forward(q, v, grid.h, grid.Phi_m, grid.xi0_m, R, p, J, eta, etadot, True)
    R0, p0 = np.eye(3), np.array([0.0, 0.0, RADIUS - 1e-3 - 0.02])  # partly pressed in
    Qs = []
    for g, d in ((ground, _drag()), (ground, None), (None, _drag())):
        params, line, radius = ground_arrays(grid, g, d)
        Q = np.empty(grid.n)
        ground_wrench(R0, p0, R, p, J, eta, grid.w, line, radius, params, Q)
        Qs.append(Q)
    assert np.abs(Qs[1]).max() > 0.0 and np.abs(Qs[2]).max() > 0.0
    assert np.abs(Qs[0] - Qs[1] - Qs[2]).max() <= POWER_RTOL * np.abs(Qs[0]).max()


def _translate(dt, rho_inf):
    rod = _stiff_rod({"bend_z": Legendre(1)})
    tr = simulate_soft(rod, 1.0, dt, gravity=NO_GRAVITY, clamp=None, intervals=2, rho_inf=rho_inf,
                       head_twist=[0.1, 0.2, 0.0, 0.0, 0.0, 0.0], drag=_drag())
    exact = np.c_[0.1 * np.exp(-CT * tr.t / LINE), 0.2 * np.exp(-CN * tr.t / LINE)]
    return np.abs(tr.head_twist[:, :2] - exact).max() / 0.2, tr


@pytest.mark.parametrize("rho_inf", [1.0, 0.9])
def test_rigid_translation_decays_exponentially_at_second_order(rho_inf):
    errors = []
    for dt in (0.04, 0.02, 0.01):
        e, tr = _translate(dt, rho_inf)
        errors.append(e)
        assert np.abs(tr.head_twist[:, 2:]).max() < 1e-12  # stays a translation
        assert np.abs(tr.q).max() < 1e-12  # and straight
    assert errors[-1] <= TRANSLATION_TOL
    orders = np.log2(np.array(errors[:-1]) / errors[1:])
    assert np.all((orders >= ORDER_LOW) & (orders <= ORDER_HIGH)), orders


def test_rigid_spin_about_the_midpoint_decays_with_the_rft_torque():
    # torsion only (not excited by a spin about z of a circular section): a rigid rod
    rod = _stiff_rod({"torsion": Legendre(0)})
    inertia = LINE * L**3 / 12.0 + DENSITY * math.pi * RADIUS**4 / 4.0 * L
    w0 = 2.0
    errors = []
    for dt in (0.02, 0.01):
        # head velocity Ω × (head − midpoint) = ω e_z × (−L/2 e_x) = −ωL/2 e_y
        tr = simulate_soft(rod, 0.5, dt, gravity=NO_GRAVITY, clamp=None, intervals=2, rho_inf=1.0,
                           head_twist=[0.0, -w0 * L / 2, 0.0, 0.0, 0.0, w0], drag=_drag())
        exact = w0 * np.exp(-tr.t * CN * L**3 / 12.0 / inertia)
        errors.append(np.abs(tr.head_twist[:, 5] - exact).max() / w0)
        midpoint = 0.5 * (tr.p[:, 0] + tr.p[:, -1])
        assert np.abs(midpoint - [0.5 * L, 0.0, 0.0]).max() <= REST_TOL
    assert exact[-1] < 0.5 * w0  # a real decay
    assert errors[-1] <= SPIN_TOL
    order = math.log2(errors[0] / errors[1])
    assert ORDER_LOW <= order <= ORDER_HIGH, order


def _flap(dt, every=1):
    rod = Rod(L, radius=RADIUS, density=DENSITY, young=1e7, shear=4e6,
              modes={"bend_z": Legendre(3)})
    return rod, simulate_soft(rod, 1.0, dt, gravity=NO_GRAVITY, clamp=None, intervals=4,
                              rho_inf=1.0, qdot0=[0.0, 2.0, 0.0, 1.0], drag=_drag(0.15, 0.3),
                              output_every=every)


def test_flapping_rod_energy_balances_the_drag_work():
    errors = []
    for dt in (0.005, 0.0025):
        rod, tr = _flap(dt)
        E = tr.energy["kinetic"] + tr.energy["elastic"]
        W = tr.energy["drag_work"]
        assert W[0] == 0.0 and np.all(np.diff(W) < 0.0)  # the drag only dissipates
        assert -W[-1] > 0.5 * E[0]  # most of the energy is gone
        errors.append(np.abs(E - E[0] - W).max() / abs(W[-1]))
    assert errors[-1] <= ENERGY_TOL
    assert errors[0] / errors[1] >= ENERGY_RATIO

    # dP/dt = ∫ F dX (no gravity): central differences of the recorded momentum
    grid = GVSGrid(rod, 4, base="free")
    force = np.array([ground_resultant(grid, None, tr.head_R[i], tr.head_p[i], tr.q[i],
                                       tr.qdot[i], tr.head_twist[i], drag=_drag(0.15, 0.3))
                      for i in range(tr.t.shape[0])])
    dP = (tr.momentum[2:, :3] - tr.momentum[:-2, :3]) / (2.0 * dt)
    assert np.abs(dP - force[1:-1]).max() <= MOMENTUM_RTOL * np.abs(force).max()

    # the work is accumulated at every step, whatever is recorded
    _, sparse = _flap(dt, every=4)
    np.testing.assert_array_equal(sparse.energy["drag_work"], W[::4])


SWIM_PERIOD = 1.0
SWIM_DT = 0.01
SWIM_PERIODS = 4


def _swim(amplitude, reverse=False):
    # sperm number (c_n L⁴/(EI T))^(1/4) ≈ 1, ρA/c_n = 31 ms ≪ T: low Reynolds number
    rod = Rod(L, radius=RADIUS, density=DENSITY, young=1.3e9, shear=5e8,
              modes={"bend_z": Legendre(4)})
    k = 2.0 * math.pi
    if reverse:
        # sin(2πt/T + 2πs) = cos(2πs) sin(2πt/T) + sin(2πs) sin(2πt/T + π/2): two standing
        # couples (a wave length of 1e9: constant in s to 1e-8)
        muscles = (MuscleTorques(SWIM_PERIOD, 1e9, lambda s: amplitude * np.cos(k * s)),
                   MuscleTorques(SWIM_PERIOD, 1e9, lambda s: amplitude * np.sin(k * s),
                                 phase_shift=0.5 * math.pi))
    else:
        muscles = MuscleTorques(SWIM_PERIOD, 1.0, amplitude)
    tr = ld.cosserat.simulate(rod, SWIM_PERIODS * SWIM_PERIOD, SWIM_DT, gravity=NO_GRAVITY,
                              clamp=None, intervals=4, muscles=muscles,
                              drag=ld.forces.ResistiveForceTheory(5.0, 10.0))
    com = tr.p.mean(axis=1)  # the grid nodes' mean (a symmetric rule on a uniform rod)
    first = int(round(SWIM_PERIOD / SWIM_DT))  # after the ramp
    per_period = (com[-1] - com[first]) / (SWIM_PERIODS - 1)
    # the wave's direction along X: the phase of the curvature at each node over the last period
    last = tr.strain[-first - 1:-1, :, 5]
    t = tr.t[-first - 1:-1]
    phase = np.unwrap(np.angle(np.exp(-2j * math.pi * t / SWIM_PERIOD) @ last))
    # κ ∝ sin(ωt + φ(X)): a crest reaches larger φ first, so the wave runs towards −dφ/dX
    wave = -np.sign(np.polyfit(tr.X, phase, 1)[0])
    return per_period, wave, tr


def test_muscles_swim_against_the_wave_and_scale_with_amplitude_squared():
    d1, wave1, tr = _swim(1.0)
    d1r, wave1r, _ = _swim(1.0, reverse=True)
    d2, _, _ = _swim(2.0)
    # the head points along +x (the rod hardly turns): the wave's world direction is wave · e_x
    assert wave1 == -1.0 and wave1r == 1.0  # PyElastica's law runs towards X = 0
    assert d1[0] * wave1 < 0.0 and d1r[0] * wave1r < 0.0  # swims against the wave
    assert abs(d1[1]) < 1e-2 * abs(d1[0])  # straight ahead
    assert abs(d1r[0] + d1[0]) <= REVERSE_RTOL * abs(d1[0])
    assert abs(d2[0] / d1[0] - 4.0) <= SQUARE_RTOL * 4.0
    assert abs(d1[0]) > 1e-5 * L  # it moved (observed 8.4e-5 L per period)


def _free_case(**extra):
    rod = Rod(L, radius=RADIUS, density=DENSITY, young=1e7, shear=4e6,
              modes={"bend_z": Legendre(2), "bend_y": Legendre(1)})
    return simulate_soft(rod, 0.1, 0.01, clamp=None, intervals=2, qdot0=[0.5, 1.0, 0.0, 0.3, 0.2],
                         head_twist=[0.1, 0.2, 0.0, 0.0, 0.0, 0.3],
                         muscles=MuscleTorques(0.5, 1.0, 1e-3), **extra)


def test_drag_none_is_bit_identical():
    base, none = _free_case(), _free_case(drag=None)
    for name in ("p", "R", "q", "qdot", "head_twist", "momentum", "strain", "stress"):
        np.testing.assert_array_equal(getattr(none, name), getattr(base, name))
    assert set(none.energy) == set(base.energy) and "drag_work" not in none.energy
    for name in base.energy:
        np.testing.assert_array_equal(none.energy[name], base.energy[name])
    moving = _free_case(drag=_drag())
    assert np.abs(moving.p - base.p).max() > 1e-6  # the keyword is not ignored


@pytest.mark.parametrize("bad", ["water", 0.5, (CT, CN), ld.forces.ViscousDrag(1.0)])
def test_bad_drag_is_a_clear_error(bad):
    rod = _stiff_rod({"bend_z": Legendre(1)})
    with pytest.raises(ValueError, match=r"drag must be a locodyn\.forces\.ResistiveForceTheory"
                                         r".*found"):
        ld.cosserat.simulate(rod, 0.1, 0.01, clamp=None, drag=bad)


#: the clamped cantilever in drag, 3 periods at dt = T₁/200, ρ∞ = 1: |E − E(0) − W| / |W(T)|
#: (observed 2.5e-4; 9.9e-4 at T₁/100: order 2.0)
CLAMPED_BALANCE_TOL = 5e-4
CLAMPED_BALANCE_RATIO = 3.5
#: its tip against the first mode's damped oscillator, relative to the initial deflection:
#: underdamped ζ = 0.1 (observed 3.0e-4; 1.2e-3 at T₁/100: the integrator's O(dt²) phase),
#: overdamped ζ = 3 (observed 3.1e-5), with an added mass m_a = ρA, ζ = 0.1 (observed 3.0e-4)
UNDERDAMPED_TOL = 1e-3
OVERDAMPED_TOL = 1e-4


def _cantilever_in_drag(zeta, dt_per_period=200, added_mass=None):
    # the slender cantilever of test_cosserat_dynamics (Legendre(5) bending), released from its
    # first mode (tip 1e-4 m: linear), no gravity; c_n = 2 ζ ω₁ (ρA + m_a), c_t = c_n/2
    from scipy.linalg import eigh

    r = 0.005
    rod = Rod(L, radius=r, density=DENSITY, young=1e7, poisson=0.5,
              modes={"bend_z": Legendre(5)})
    line = DENSITY * math.pi * r * r
    grid = GVSGrid(rod, 8)
    zero = np.zeros(grid.n)
    M = grid.evaluate(zero, zero, np.zeros(3), np.zeros(6), np.zeros(6))[0].copy()
    w2, vectors = eigh(grid.K, M)
    mass = line
    if added_mass is not None:
        mass += added_mass(np.array([0.5]))[0, 1, 1]
    omega = math.sqrt(w2[0] * line / mass)  # the added mass is lateral: ω₁ √(ρA/(ρA + m_a))
    gamma = zeta * omega
    cn = 2.0 * gamma * mass
    T1 = 2.0 * math.pi / omega
    q0 = vectors[:, 0] / np.abs(vectors[:, 0]).max() * 1e-4
    tr = simulate_soft(rod, 3.0 * T1, T1 / dt_per_period, gravity=NO_GRAVITY, q0=q0,
                       rho_inf=1.0, drag=_drag(0.5 * cn, cn), added_mass=added_mass)
    y, t = tr.tip_position[:, 1], tr.t
    if zeta < 1.0:
        wd = math.sqrt(omega**2 - gamma**2)
        model = y[0] * np.exp(-gamma * t) * (np.cos(wd * t) + gamma / wd * np.sin(wd * t))
    else:
        root = math.sqrt(gamma**2 - omega**2)
        s1, s2 = -gamma + root, -gamma - root
        model = y[0] * (s2 * np.exp(s1 * t) - s1 * np.exp(s2 * t)) / (s2 - s1)
    return tr, np.abs(y - model).max() / abs(y[0])


def test_clamped_cantilever_in_drag_balances_energy_and_follows_its_first_mode():
    errors = []
    for steps in (100, 200):
        tr, mode = _cantilever_in_drag(0.1, steps)
        e = tr.energy
        E = e["kinetic"] + e["elastic"]
        W = e["drag_work"]
        errors.append(np.abs(E - E[0] - W).max() / abs(W[-1]))
        assert np.diff(W).max() <= 0.0 and W[-1] < -0.9 * E[0]  # it decays (98 %)
    assert errors[1] < CLAMPED_BALANCE_TOL
    assert errors[0] / errors[1] > CLAMPED_BALANCE_RATIO
    assert mode < UNDERDAMPED_TOL
    y = tr.tip_position[:, 1]
    assert np.count_nonzero(np.diff(np.sign(y))) >= 5  # underdamped: it oscillates
    over, mode = _cantilever_in_drag(3.0)
    assert mode < OVERDAMPED_TOL
    y = over.tip_position[:, 1]
    assert np.all(y > 0.0) and np.all(np.diff(y) <= 0.0)  # overdamped: a monotone creep back
    fluid, mode = _cantilever_in_drag(0.1, added_mass=ld.cosserat.section_added_mass(
        Rod(L, radius=0.005, density=DENSITY, young=1e7, poisson=0.5,
            modes={"bend_z": Legendre(5)}), 1000.0))
    assert mode < UNDERDAMPED_TOL


def test_clamped_drag_none_is_bit_identical():
    rod = _stiff_rod({"bend_z": Legendre(2), "bend_y": Legendre(1)})
    base = simulate_soft(rod, 0.1, 0.01, qdot0=[0.5, 1.0, 0.0, 0.3, 0.2])
    none = simulate_soft(rod, 0.1, 0.01, qdot0=[0.5, 1.0, 0.0, 0.3, 0.2], drag=None)
    for name in ("p", "R", "q", "qdot", "strain", "stress"):
        np.testing.assert_array_equal(getattr(none, name), getattr(base, name))
    assert set(none.energy) == set(base.energy) and "drag_work" not in none.energy
    moving = simulate_soft(rod, 0.1, 0.01, qdot0=[0.5, 1.0, 0.0, 0.3, 0.2], drag=_drag())
    assert np.abs(moving.p - base.p).max() > 1e-6 and "drag_work" in moving.energy
