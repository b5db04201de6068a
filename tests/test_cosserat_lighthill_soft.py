"""Lighthill's reactive tail force on a soft rod, free or clamped: simulate_soft(..., lighthill=ρ_f).

F = −u (m₁ w₁ n₁ + m₂ w₂ n₂) + ½ (m₁ w₁² + m₂ w₂²) t at the tail section X = L (t = −x, n₁ = y,
n₂ = z of the section, V its velocity, u = V·t, w_k = V·n_k, m₁, m₂ the strip added masses of
section_added_mass at X = L), its generalised force J(L)ᵀ (F, 0) in the implicit residual.
Checks:

* at a random state of an elliptic rod, the tail velocity is the finite difference of the tail
  pose, the wrench is locodyn.forces.LighthillTail's Python form (and the imposed-strain
  model's cosserat.LighthillTail) at that velocity, and Q·v is the wrench's power F·V;
* lighthill=0 (a number or a LighthillTail(0)) is the run without it, bit for bit;
* a muscle-driven swimmer in an ideal fluid (strip added mass, the wave running head to tail)
  swims against its wave, and faster with the tail force, which pushes it forwards on average;
* a flapping rod coasting in the fluid: kinetic (body + fluid) + elastic − lighthill_work is
  conserved at the integrator's order 2, and the total impulse changes by ∫ F dt;
* bad values are clear errors naming the argument;
* on a clamped rod: Q·q̇ is the wrench's power F·V at the tail (the velocity against differences
  of the tail pose); on the straight rod with uniform strain rates the force is the closed form
  at V = (ε̇ L, κ̇_z L²/2, −κ̇_y L²/2), pointing forwards and against the lateral velocity, and one
  short step loses dt F·V to the wake; kinetic + elastic − lighthill_work is conserved at the
  generalised-α's order 2; lighthill=0 is the run without it.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

import locodyn as ld
from locodyn.cosserat import Elliptic, Legendre, Rod, gvs, section_added_mass
from locodyn.cosserat.dynamics import simulate_soft
from locodyn.cosserat.grid import GVSGrid
from locodyn.cosserat.muscles import MuscleTorques
from locodyn.cosserat.tail import lighthill_state
from locodyn.lie import se3

NO_GRAVITY = (0.0, 0.0, 0.0)
WATER = 1000.0
#: the tail's velocity against central differences of its world pose (step 1e-6: O(step²)
#: truncation and round-off/step, observed 7.1e-11 relative; Q·v against F·V_fd 2.5e-11; on the
#: clamped rod 1.3e-10 and 4.4e-11)
VELOCITY_RTOL = 1e-8
#: the wrench against locodyn.forces.LighthillTail's Python form and the imposed model's at the
#: same velocity (observed 1.4e-16, 3.5e-17); Q·v against F·V (the same products in another
#: order: round-off, observed 7.7e-16; 7.8e-16 clamped); the clamped closed form at q = 0:
#: V 1.5e-16, F 3.7e-16
FORMULA_RTOL = 1e-12
#: the swimmer with the tail force against without: its speed ratio over periods 2–4 (observed
#: 3.59 at dt = 5 ms: 8.43e-5 and 3.03e-4 m per period, head first; the mean tail force
#: −3.7e-5 N along x, forwards: a thrust, which no drag balances in an ideal fluid)
SPEED_RATIO_MIN = 2.0
#: the coasting flapper's energy balance, |E − E(0) − W_L| / |W_L(end)|, ρ∞ = 1, at dt = 2.5 ms
#: (observed 2.4e-6; 9.6e-6 at 5 ms: ratio 4.00; the work is 5.1 % of the initial energy)
ENERGY_RTOL = 1e-5
ORDER_RATIO = (3.5, 4.5)
#: its impulse against P(0) + ∫ F_world dt (trapezoidal rule on the recorded steps), relative to
#: |∫ F dt| (observed 8.4e-7 at 2.5 ms, 3.4e-6 at 5 ms)
IMPULSE_RTOL = 5e-6
#: a clamped rod: the lighthill_work of one step of 1e-5 s against dt·F·V at its start (the
#: trapezoidal rule on a power that changes by O(dt); observed 1.8e-5)
CLAMPED_STEP_RTOL = 1e-3
#: the clamped flapper's energy balance |E − E(0) − W_L| / max |W_L| at dt = 1 ms (ρ∞ = 1:
#: generalised-α of order 2; observed 5.6e-5; 8.8e-4, 2.2e-4 at 4, 2 ms; max |W_L| is 10 % of
#: E(0)) and its observed orders (1.98, 2.00)
CLAMPED_ENERGY_RTOL = 1e-4
CLAMPED_ORDER_MIN = 1.8


def _elliptic(**extra):
    return Rod(1.0, section=Elliptic(0.02, 0.008), density=1000.0, young=1e7, shear=4e6,
               modes={"bend_z": Legendre(2), "bend_y": Legendre(2), "stretch": Legendre(1)},
               **extra)


def _tail_frame_model():
    # one body, the section frame; the tail frame at its origin with x = t = −e_x, y = n₁ = e_y,
    # z = n₂ = −e_z (a rotation; the force is even in each n_k)
    R = np.array([[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]])
    return SimpleNamespace(name="tail section", frame_names=["tail"], frame_bodies=[0],
                           frame_translations=[np.zeros(3)], frame_rotations=[R], nbodies=1)


def _tail_world(grid, head, q_ext):
    R, p, J, eta, etadot = grid.work()[:5]
    gvs.forward(q_ext, np.zeros(grid.n), grid.h, grid.Phi_m, grid.xi0_m, R, p, J, eta, etadot,
                True)
    R0, p0 = head
    return R0 @ R[-1], p0 + R0 @ p[-1]


def test_tail_force_is_lighthills_formula_and_its_virtual_power():
    rod = _elliptic()
    grid = GVSGrid(rod, 4, base="free")
    rng = np.random.default_rng(11)
    q = 0.4 * rng.standard_normal(grid.n - 6)
    qdot = rng.standard_normal(grid.n - 6)
    eta0 = rng.standard_normal(6)
    eta0[0] = -3.0  # the head moving forwards (−x): u > 0 at the tail, the theory's setting
    Q, f, V = lighthill_state(grid, WATER, eta0, q, qdot)
    # the tail's velocity (section frame) by central differences of its world pose along
    # (g₀ exp(ε η̂₀), q + ε q̇)
    head = (se3.exp(np.array([0.1, -0.2, 0.3, 0.4, 0.5, -0.6]))[0], np.array([1.0, 2.0, 3.0]))
    eps = 1e-6
    ends = []
    for s in (eps, -eps):
        Rs, ps = se3.exp(s * eta0)
        ends.append(_tail_world(grid, (head[0] @ Rs, head[1] + head[0] @ ps),
                                np.r_[np.zeros(6), q + s * qdot]))
    Rt, _ = _tail_world(grid, head, np.r_[np.zeros(6), q])
    V_fd = Rt.T @ (ends[0][1] - ends[1][1]) / (2.0 * eps)
    assert np.abs(V - V_fd).max() <= VELOCITY_RTOL * np.abs(V).max()
    assert -V[0] > 0.0  # the tail moves forwards
    # the wrench: locodyn.forces.LighthillTail's Python form on a body whose frame is the
    # tail section, semi-axes (a along n₁ = y, b along n₂), the imposed model's LighthillTail
    a, b = 0.02, 0.008
    ref = ld.forces.LighthillTail(WATER, semi_axes=(a, b)).wrenches(
        _tail_frame_model(), 0.0, None, np.r_[V, 0.0, 0.0, 0.0][None])[0]
    assert np.abs(f - ref).max() <= FORMULA_RTOL * np.abs(ref).max()
    imposed = ld.cosserat.LighthillTail(WATER).end_wrench("tip", None, None, None,
                                                        np.r_[V, 0.0, 0.0, 0.0], rod)
    assert np.abs(f - imposed).max() <= FORMULA_RTOL * np.abs(ref).max()
    # its masses are section_added_mass's at X = L
    m = section_added_mass(rod, WATER)(np.array([1.0]))[0]
    assert m[1, 1] == pytest.approx(WATER * math.pi * b * b, rel=1e-15)
    # the virtual power: Q·v = F·V = −½ u (m₁ w₁² + m₂ w₂²)
    v = np.r_[eta0, qdot]
    P = f[:3] @ V
    assert P == pytest.approx(-0.5 * -V[0] * (m[1, 1] * V[1] ** 2 + m[2, 2] * V[2] ** 2),
                              rel=FORMULA_RTOL)
    assert P < 0.0
    assert abs(Q @ v - P) <= FORMULA_RTOL * abs(P)
    assert abs(Q @ v - f[:3] @ V_fd) <= VELOCITY_RTOL * abs(P)


#: the runs of _free_case with the tail force on stop here (s, 5 steps): further on, this
#: violent case's Newton path is chaotic (its predictor residual 0.6–0.9 of the scale at every
#: step; 173 iterations at step 9 with the tail force on, the force scale up 2e4-fold), so that
#: a round-off change of the kinematics moves it past the 400-iteration cap
TAIL_ON_DURATION = 0.05


def _free_case(duration=0.1, **extra):
    rod = _elliptic()
    return simulate_soft(rod, duration, 0.01, gravity=(0.0, 0.0, -9.81), clamp=None, intervals=2,
                         qdot0=[0.5, 1.0, 0.0, 0.3, 0.2, 0.0, -0.4, 0.1],
                         head_twist=[-0.3, 0.2, 0.0, 0.0, 0.0, 0.3],
                         muscles=MuscleTorques(0.5, 1.0, 1e-3),
                         drag=ld.forces.ResistiveForceTheory(0.25, 0.5),
                         added_mass=section_added_mass(rod, WATER), **extra)


def test_lighthill_zero_density_is_bit_identical():
    base = _free_case()
    names = ["p", "R", "q", "qdot", "head_p", "head_R", "head_twist", "strain", "stress",
             "momentum"]
    for other in (_free_case(lighthill=None), _free_case(lighthill=0.0),
                  _free_case(lighthill=ld.cosserat.LighthillTail(0.0))):
        for name in names:
            np.testing.assert_array_equal(getattr(other, name), getattr(base, name))
        for name in base.energy:
            np.testing.assert_array_equal(other.energy[name], base.energy[name])
        assert set(other.energy) - set(base.energy) <= {"lighthill_work"}
        np.testing.assert_array_equal(other.energy.get("lighthill_work", 0.0), 0.0)
    assert base.stats == _free_case(lighthill=0.0).stats
    # the keyword is not ignored (over TAIL_ON_DURATION)
    moving = _free_case(TAIL_ON_DURATION, lighthill=WATER)
    assert np.abs(moving.p - _free_case(TAIL_ON_DURATION).p).max() > 1e-6
    assert moving.energy["lighthill_work"][-1] != 0.0


def _swimmer():
    # test_cosserat_added_mass's swimmer: the head at the origin, the rod along +x
    return Rod(1.0, radius=0.01, density=1000.0, young=1.3e9, shear=5e8,
               modes={"bend_z": Legendre(4)})


def _swim(lighthill, dt=5e-3):
    # the wave runs from the head (X = 0) to the tail: sin(2πt/T + 2πs), s = 1 − X/L, as two
    # standing couples (test_cosserat_drag's reversed wave; a wave length of 1e9: constant in s)
    k = 2.0 * math.pi
    muscles = (MuscleTorques(1.0, 1e9, lambda s: np.cos(k * s)),
               MuscleTorques(1.0, 1e9, lambda s: np.sin(k * s), phase_shift=0.5 * math.pi))
    rod = _swimmer()
    tr = ld.cosserat.simulate(rod, 4.0, dt, gravity=NO_GRAVITY, clamp=None, intervals=4,
                              muscles=muscles, added_mass=section_added_mass(rod, WATER),
                              lighthill=lighthill)
    w = GVSGrid(rod, 4, base="free").w
    com = np.einsum("k,tki->ti", w / w.sum(), tr.p)  # the rigid mass's centre (uniform rod)
    return com, tr


def test_swimmer_swims_faster_with_the_tail_force():
    dt = 5e-3
    one = int(round(1.0 / dt))
    speeds = {}
    for lighthill in (None, WATER):
        com, tr = _swim(lighthill, dt)
        # periods 2–4 (the first holds the muscles' ramp): head first, against the wave (−x)
        speeds[lighthill] = -(com[-1, 0] - com[one, 0]) / 3.0
        assert speeds[lighthill] > 0.0
        assert abs(com[-1, 1] - com[0, 1]) < 1e-2 * abs(com[-1, 0] - com[0, 0])  # straight
    assert speeds[WATER] > SPEED_RATIO_MIN * speeds[None]
    # the tail force's mean over periods 2–4 points forwards (−x, world): a thrust
    grid = GVSGrid(_swimmer(), 4, base="free")
    forces = []
    for i in range(one, tr.t.shape[0]):
        _, f, _ = lighthill_state(grid, WATER, tr.head_twist[i], tr.q[i], tr.qdot[i])
        forces.append(tr.R[i, -1] @ f[:3])
    mean = np.mean(forces, axis=0)
    assert mean[0] < 0.0
    assert abs(mean[1]) < 0.1 * abs(mean[0])
    # it does work on the fluid (the wake's energy): ≤ 0 and non-increasing after the ramp
    assert tr.energy["lighthill_work"][-1] < 0.0


def _flap(dt):
    # a soft elliptic rod coasting forwards (−x) in water while its bending modes flap
    rod = Rod(1.0, section=Elliptic(0.02, 0.008), density=1000.0, young=2e5, shear=8e4,
              modes={"bend_z": Legendre(2), "bend_y": Legendre(1)})
    # (0.5 s: the tail stays the trailing edge, u > 0.9 m/s; the ideal fluid's Munk moment would
    # later turn the rod broadside)
    tr = simulate_soft(rod, 0.5, dt, gravity=NO_GRAVITY, clamp=None, intervals=4, rho_inf=1.0,
                       head_twist=[-1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                       qdot0=[0.0, 0.0, 1.0, 0.0, 0.5], added_mass=section_added_mass(rod, WATER),
                       lighthill=WATER)
    e = tr.energy
    W = e["lighthill_work"]
    E = e["kinetic"] + e["elastic"]
    energy = np.abs(E - E[0] - W).max() / abs(W[-1])
    # the impulse: P(t) − P(0) = ∫ R_L F dt (world), the trapezoidal rule on the steps
    grid = GVSGrid(rod, 4, base="free")
    F = np.array([tr.R[i, -1] @ lighthill_state(grid, WATER, tr.head_twist[i], tr.q[i],
                                                tr.qdot[i])[1][:3] for i in range(tr.t.shape[0])])
    impulse = np.r_[np.zeros((1, 3)), np.cumsum(0.5 * dt * (F[1:] + F[:-1]), axis=0)]
    P = tr.momentum[:, :3] - tr.momentum[0, :3]
    momentum = np.abs(P - impulse).max() / np.abs(impulse).max()
    return energy, momentum, tr


def test_energy_and_impulse_balance_of_a_flapping_rod():
    coarse, _, _ = _flap(5e-3)
    fine, impulse, tr = _flap(2.5e-3)
    e = tr.energy
    W = e["lighthill_work"]
    assert abs(W[-1]) > 0.03 * (e["kinetic"][0] + e["elastic"][0])  # the tail takes energy
    assert np.all(np.diff(W) <= 1e-15)  # u > 0 throughout: the wake only takes energy
    assert fine < ENERGY_RTOL
    assert ORDER_RATIO[0] < coarse / fine < ORDER_RATIO[1]
    assert impulse < IMPULSE_RTOL


@pytest.mark.parametrize("bad, message", [
    (-1.0, r"simulate_soft: lighthill \(the fluid's density ρ_f, kg/m³\) must be ≥ 0, found -1"),
    (math.nan, r"simulate_soft: lighthill .* must be finite, found nan"),
    ("water", r"simulate_soft: lighthill .* must be a number, found 'water'"),
    (True, r"simulate_soft: lighthill must be the fluid's density ρ_f .* found True"),
])
def test_bad_lighthill_is_a_clear_error(bad, message):
    with pytest.raises(ValueError, match=message):
        simulate_soft(_swimmer(), 0.01, 0.01, clamp=None, lighthill=bad)


def test_the_rigid_bodies_lighthill_tail_with_its_defaults_is_its_density():
    """ld.forces.LighthillTail(ρ_f) (semi-axes from the geometry, frame "tail") means the rod's
    tail section: the same run as lighthill=ρ_f, bit for bit; with semi-axes or another frame,
    which a rod's section overrides, a clear error."""
    by_density = _free_case(TAIL_ON_DURATION, lighthill=WATER)
    rigid_form = _free_case(TAIL_ON_DURATION, lighthill=ld.forces.LighthillTail(WATER))
    for name in ("p", "R", "q", "qdot", "head_twist"):
        np.testing.assert_array_equal(getattr(rigid_form, name), getattr(by_density, name))
    np.testing.assert_array_equal(rigid_form.energy["lighthill_work"], by_density.energy["lighthill_work"])
    for bad in (ld.forces.LighthillTail(WATER, semi_axes=(0.01, 0.02)), ld.forces.LighthillTail(WATER, frame="fin")):
        with pytest.raises(ValueError, match=r"simulate_soft: lighthill is a locodyn.forces.LighthillTail .*"
                                             r"the tail section X = L gives both"):
            simulate_soft(_swimmer(), 0.01, 0.01, clamp=None, lighthill=bad)


# --- a clamped rod (simulate_soft(..., clamp="base", lighthill=ρ_f)): the same tail force


def _clamped_tail_world(grid, q):
    # the tail section's world pose of a clamped rod (the base frame is the world)
    R, p, J, eta, etadot = grid.work()[:5]
    gvs.forward(q, np.zeros(grid.n), grid.h, grid.Phi_m, grid.xi0_m, R, p, J, eta, etadot, False)
    return R[-1].copy(), p[-1].copy()


def test_clamped_tail_force_virtual_power():
    grid = GVSGrid(_elliptic(), 4)
    rng = np.random.default_rng(5)
    q = 0.4 * rng.standard_normal(grid.n)
    qdot = rng.standard_normal(grid.n)
    Q, f, V = lighthill_state(grid, WATER, None, q, qdot)
    # the tail's velocity by central differences of its world pose along q + ε q̇
    eps = 1e-6
    Rt, _ = _clamped_tail_world(grid, q)
    _, pp = _clamped_tail_world(grid, q + eps * qdot)
    _, pm = _clamped_tail_world(grid, q - eps * qdot)
    V_fd = Rt.T @ (pp - pm) / (2.0 * eps)
    err_V = np.abs(V - V_fd).max() / np.abs(V).max()
    assert err_V <= VELOCITY_RTOL, err_V
    # Q·q̇ = F·V (the wrench's power at the tail), and against the differenced velocity
    P = f[:3] @ V
    assert abs(P) > 1e-3  # a state where the force does work
    err_P = abs(Q @ qdot - P) / abs(P)
    assert err_P <= FORMULA_RTOL, err_P
    assert abs(Q @ qdot - f[:3] @ V_fd) <= VELOCITY_RTOL * abs(P)
    # the clamped grid has no head twist
    with pytest.raises(ValueError, match=r"lighthill_state: a clamped grid has no head twist"):
        lighthill_state(grid, WATER, np.zeros(6), q, qdot)


def _uniform_strain_rod():
    # one constant mode per component: on the straight rod (q = 0) the tail's velocity is
    # V = (ε̇ L, κ̇_z L²/2, −κ̇_y L²/2) (the rates ε̇ of Γ_x, κ̇_y, κ̇_z uniform in X)
    return Rod(1.0, section=Elliptic(0.02, 0.008), density=1000.0, young=1e7, shear=4e6,
               modes={"stretch": Legendre(0), "bend_y": Legendre(0), "bend_z": Legendre(0)})


def test_clamped_tail_force_against_the_closed_form():
    rod = _uniform_strain_rod()
    assert rod.basis.names == ("stretch[0]", "bend_y[0]", "bend_z[0]")
    L, a, b = 1.0, 0.02, 0.008
    # the tail contracting towards the head (u > 0, the theory's setting) and swinging
    rate = np.array([-0.2, 0.6, 1.5])
    V_closed = np.array([rate[0] * L, rate[2] * L**2 / 2.0, -rate[1] * L**2 / 2.0])
    grid = GVSGrid(rod, 4)
    Q, f, V = lighthill_state(grid, WATER, None, np.zeros(3), rate)
    assert np.abs(V - V_closed).max() <= FORMULA_RTOL * np.abs(V_closed).max()
    # F = −u (m₁ w₁ e_y + m₂ w₂ e_z) − ½ (m₁ w₁² + m₂ w₂²) e_x, m₁ = ρ_f π b², m₂ = ρ_f π a²
    u, w1, w2 = -V_closed[0], V_closed[1], V_closed[2]
    m1, m2 = WATER * math.pi * b * b, WATER * math.pi * a * a
    F = np.array([-0.5 * (m1 * w1**2 + m2 * w2**2), -u * m1 * w1, -u * m2 * w2])
    assert np.abs(f[:3] - F).max() <= FORMULA_RTOL * np.abs(F).max()
    np.testing.assert_array_equal(f[3:], 0.0)
    # the direction: forwards (towards the head, −x) and against the lateral velocity
    assert u > 0.0 and f[0] < 0.0
    assert f[1] * V[1] < 0.0 and f[2] * V[2] < 0.0
    # in the integrator: one short step from that state loses dt·F·V (< 0) to the wake
    dt = 1e-5
    run = dict(gravity=NO_GRAVITY, intervals=4, rho_inf=1.0, qdot0=rate)
    wet = simulate_soft(rod, dt, dt, lighthill=WATER, **run)
    dry = simulate_soft(rod, dt, dt, **run)
    P = F @ V_closed
    W = wet.energy["lighthill_work"][1]
    assert P < 0.0 and abs(W - dt * P) <= CLAMPED_STEP_RTOL * abs(dt * P), (W, dt * P)
    E = {k: tr.energy["kinetic"][1] + tr.energy["elastic"][1] for k, tr in (("wet", wet),
                                                                           ("dry", dry))}
    assert E["wet"] < E["dry"]


def _clamped_flap(dt, lighthill=WATER):
    # a soft elliptic cantilever in water, stretching and bending (its tail moves along and
    # across itself), ρ∞ = 1, no gravity
    rod = Rod(1.0, section=Elliptic(0.02, 0.008), density=1000.0, young=2e5, shear=8e4,
              modes={"stretch": Legendre(1), "bend_z": Legendre(2), "bend_y": Legendre(1)})
    return simulate_soft(rod, 0.5, dt, gravity=NO_GRAVITY, intervals=4, rho_inf=1.0,
                         qdot0=[-0.3, 0.1, 1.0, 0.3, 1.0, 0.0, 0.5],
                         added_mass=section_added_mass(rod, WATER), lighthill=lighthill)


def test_clamped_energy_balance_converges_at_order_two():
    errors = []
    for dt in (4e-3, 2e-3, 1e-3):
        tr = _clamped_flap(dt)
        e = tr.energy
        W = e["lighthill_work"]
        E = e["kinetic"] + e["elastic"]
        assert np.abs(W).max() > 0.05 * E[0]  # the tail force's work is not negligible
        errors.append(np.abs(E - E[0] - W).max() / np.abs(W).max())
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert errors[-1] <= CLAMPED_ENERGY_RTOL, errors
    assert np.all(orders >= CLAMPED_ORDER_MIN), (errors, orders)


def test_clamped_lighthill_zero_density_is_bit_identical():
    base = _clamped_flap(5e-3, None)
    for other in (_clamped_flap(5e-3, 0.0), _clamped_flap(5e-3, ld.cosserat.LighthillTail(0.0))):
        for name in ("p", "R", "q", "qdot", "strain", "stress"):
            np.testing.assert_array_equal(getattr(other, name), getattr(base, name))
        for name in base.energy:
            np.testing.assert_array_equal(other.energy[name], base.energy[name])
        np.testing.assert_array_equal(other.energy["lighthill_work"], 0.0)
    assert np.abs(_clamped_flap(5e-3).p - base.p).max() > 1e-6  # the keyword is not ignored
