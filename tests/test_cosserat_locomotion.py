"""Locomotion in time of a rod with an imposed strain, and the gait laws.

Oracles: physical invariants — the world momentum of a free rod in void is constant, its linear
momentum grows as m g t under gravity, an anchored rod's contact wrench is the rate of its
momentum (central differences of the recorded momentum); the RKMK4 time order against a
fine-step reference; the gaits' exact rates against Richardson-extrapolated central differences.
"""

import math

import numpy as np
import pytest

from locodyn.cosserat.anchorage import Alternating, Fixed
from locodyn.cosserat.gaits import (ConstantStrain, Ramp, StandingWave, TravellingWave,
                                    UserStrain, peristaltic_wave)
from locodyn.cosserat.loads import Gravity
from locodyn.cosserat.locomotion import simulate_imposed
from locodyn.cosserat.rod import Rod

#: Richardson-extrapolated central differences (step 1e-3 s) of smooth laws: truncation
#: ~h⁴ ω⁶ A/30, rounding ~1e-16/h² ≈ 1e-10; observed ≤ 2.9e-9 relative (the ramped 2 Hz wave's
#: acceleration, where ω⁶ is largest), ≤ 2.6e-10 for the others
GAIT_RATE_TOL = 1e-8
#: momentum drift in void over 2 periods (N = 48, dt = 0.01 s): observed 1.9e-5 relative to
#: max |P|. The rate of the discrete momentum equals the discrete balance up to the RKMK4
#: spatial error (∝ h⁴) and the RK4 time error (∝ dt⁴): over 1 s at dt = 0.005 the absolute
#: drift is 2.2e-6, 1.5e-7, 1.9e-7 for N = 48, 96, 192 (then the time error dominates)
MOMENTUM_DRIFT_TOL = 5e-5
#: RKMK4 in time: the head-position error's pairwise orders for dt = 0.04 → 0.02 → 0.01
#: against dt = 0.0025: observed 4.02, 4.01
TIME_ORDER_MIN = 3.7
#: linear momentum under gravity, P(t) − P(0) − m g t, relative to m g t: the rate of the
#: discrete momentum matches the discrete balance up to the RKMK4 spatial error (h⁴), plus the
#: RK4 time error; observed 2.1e-6 (N = 24) and 1.1e-7 (N = 48, dt = 0.01 s)
#: relative to m |g| t
GRAVITY_MOMENTUM_TOL = 1e-6
#: an anchored rod: the contact wrench against the 4th-order central difference of the
#: momentum (dt = 2e-3 s); observed 8.6e-6 for N = 24 and 5.2e-7 for N = 48 (the spatial error,
#: ∝ h⁴; the difference's own error is below: 7.9e-6 at dt = 4e-3, N = 24)
CONTACT_RATE_TOL = 5e-6

#: the energy balance dE/dt = −∫ Λ·ξ̇ dX in void (4th-order central difference of E at
#: dt = 2e-3 s against the Simpson quadrature of the stress power on the nodes): observed
#: 1.4e-3 (N = 16), 6.5e-5 (N = 32) relative to max |P| — the stress field's spatial error
ENERGY_BALANCE_TOL = 3e-4

L, RADIUS, RHO = 0.8, 0.03, 1100.0


def _rod():
    return Rod(L, radius=RADIUS, density=RHO, young=1e6, shear=4e5)


def _wave():
    return TravellingWave("bend_z", 5.0, 0.6, 1.0) + TravellingWave("bend_y", 1.5, 0.9, -1.4, 0.3)


@pytest.mark.parametrize("gait", [
    _wave(),
    Ramp(TravellingWave("bend_z", lambda X: 2.0 + 3.0 * X / L, 0.5, 2.0), duration=0.7, start=0.1),
    peristaltic_wave(0.2, 0.4, 1.5, 0.7),
    StandingWave("bend_y", lambda X: -np.cos(2 * np.pi * X / L), 0.8, -np.pi / 2, mean=1.0),
    ConstantStrain({"bend_y": lambda X: np.sin(X)}),
])
def test_gait_rates_are_exact_time_derivatives(gait):
    X = np.linspace(0.0, L, 17)
    t, h = 0.43, 1e-3

    def central(f, k):
        return (f(t + h)[k] - f(t - h)[k]) / (2 * h)

    def rich(k):
        f = lambda s: gait.evaluate(X, s)  # noqa: E731
        d1 = (f(t + h)[k] - f(t - h)[k]) / (2 * h)
        d2 = (f(t + 2 * h)[k] - f(t - 2 * h)[k]) / (4 * h)
        return (4 * d1 - d2) / 3

    x, xd, xdd = gait.evaluate(X, t)
    scale = max(1.0, np.max(np.abs(xd)), np.max(np.abs(xdd)))
    assert np.max(np.abs(rich(0) - xd)) <= GAIT_RATE_TOL * scale
    assert np.max(np.abs(rich(1) - xdd)) <= GAIT_RATE_TOL * scale
    # locked components stay at zero deviation
    moved = set(gait.components)
    for i in set(range(6)) - moved:
        assert np.all(x[:, i] == 0.0) and np.all(xd[:, i] == 0.0) and np.all(xdd[:, i] == 0.0)


def test_momentum_is_conserved_in_void():
    tr = simulate_imposed(_rod(), _wave(), 2.0, 0.01, head_twist=[0.1, 0, 0, 0, 0, 0.2],
                          intervals=48, record_every=10)
    P = tr.momentum
    drift = np.max(np.abs(P - P[0])) / np.max(np.abs(P))
    assert drift <= MOMENTUM_DRIFT_TOL, drift
    # the body did move: the invariant is not trivially met by a body at rest
    assert np.linalg.norm(tr.head_p[-1] - tr.head_p[0]) > 0.05


def test_kinetic_energy_rate_is_the_stress_power():
    dt = 2e-3
    tr = simulate_imposed(_rod(), _wave(), 0.5, dt, head_twist=[0.1, 0, 0, 0, 0, 0.2],
                          intervals=32)
    E, P = tr.energy["kinetic"], tr.energy["actuation_power"]
    # dE/dt = (−E_{n+2} + 8 E_{n+1} − 8 E_{n−1} + E_{n−2}) / (12 dt)
    rate = (-E[4:] + 8 * E[3:-1] - 8 * E[1:-3] + E[:-4]) / (12 * dt)
    err = np.max(np.abs(rate - P[2:-2])) / np.max(np.abs(P))
    assert err <= ENERGY_BALANCE_TOL, err
    # the muscles do work both ways over a cycle: the check is not on a vanishing power
    assert P.max() > 0.1 * np.abs(P).max() and P.min() < -0.1 * np.abs(P).max()


def test_time_order_is_four():
    rod, gait = _rod(), _wave()
    kw = dict(head_twist=[0.1, 0, 0, 0, 0, 0.2], intervals=16)
    ref = simulate_imposed(rod, gait, 1.0, 0.0025, **kw)
    errs = []
    for dt in (0.04, 0.02, 0.01):
        tr = simulate_imposed(rod, gait, 1.0, dt, **kw)
        assert tr.t[-1] == pytest.approx(1.0)
        errs.append(np.max(np.abs(tr.head_p[-1] - ref.head_p[-1])))
    order = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(order >= TIME_ORDER_MIN), (errs, order)


def test_linear_momentum_grows_with_weight():
    g = np.array([0.0, -3.0, -9.81])
    head = np.diag([0.2, 0.2, 0.2, 1e-4, 2e-4, 2e-4])
    rod = _rod()
    tr = simulate_imposed(rod, _wave(), 0.5, 0.01, head_inertia=head,
                          environment=[Gravity(g)], intervals=48, record_every=5)
    m = rod.mass() + head[0, 0]
    expected = tr.momentum[0, :3] + m * g * (tr.t - tr.t[0])[:, None]
    err = np.max(np.abs(tr.momentum[:, :3] - expected)) / (m * np.linalg.norm(g) * tr.t[-1])
    assert err <= GRAVITY_MOMENTUM_TOL, err


def test_anchored_rod_contact_is_the_momentum_rate():
    dt = 2e-3
    tr = simulate_imposed(_rod(), _wave(), 0.3, dt, anchorages=Fixed(0.0), intervals=48)
    # the head is held: it does not move
    np.testing.assert_allclose(tr.head_p, 0.0, atol=1e-14)
    np.testing.assert_allclose(tr.head_twist, 0.0, atol=1e-14)
    # contact on the rod at the head (head frame = world here) = dP/dt (void)
    P = tr.momentum
    # dP/dt = (−P_{n+2} + 8 P_{n+1} − 8 P_{n−1} + P_{n−2}) / (12 dt)
    rate = (-P[4:] + 8 * P[3:-1] - 8 * P[1:-3] + P[:-4]) / (12 * dt)
    contact = tr.contact[2:-2]
    err = np.max(np.abs(contact - rate)) / np.max(np.abs(rate))
    assert err <= CONTACT_RATE_TOL, err


def test_alternating_anchorage_switches_between_head_and_tail():
    tr = simulate_imposed(_rod(), _wave(), 1.0, 0.05, anchorages=Alternating(0.0, L, 1.0),
                          intervals=8)
    N = tr.X.size - 1
    assert set(tr.anchor[tr.t < 0.5].tolist()) == {0}
    assert set(tr.anchor[(tr.t >= 0.5) & (tr.t < 1.0)].tolist()) == {N}


@pytest.mark.parametrize("kwargs,needle", [
    (dict(duration=0.0), "duration"),
    (dict(dt=-1.0), "dt"),
    (dict(record_every=0), "record_every"),
    (dict(anchorages="head"), "anchorages"),
    (dict(method="rk45"), "method"),
    (dict(anchorages=Fixed(0.1234)), "anchorages"),
    (dict(head_wrench=lambda t: np.zeros(4)), "head_wrench"),
])
def test_bad_simulation_inputs_name_the_argument(kwargs, needle):
    args = dict(duration=0.1, dt=0.05)
    args.update(kwargs)
    duration, dt = args.pop("duration"), args.pop("dt")
    with pytest.raises(ValueError, match=needle):
        simulate_imposed(_rod(), _wave(), duration, dt, intervals=8, **args)


def test_user_strain_is_checked():
    bad = UserStrain(lambda X, t: np.zeros((X.size, 5)), lambda X, t: 0, lambda X, t: 0)
    with pytest.raises(ValueError, match="strain"):
        bad.evaluate(np.linspace(0, 1, 3), 0.0)
    with pytest.raises(ValueError, match="rate"):
        UserStrain(lambda X, t: 0, None, lambda X, t: 0)
    with pytest.raises(ValueError, match="amplitude"):
        peristaltic_wave(1.5, 1.0, 1.0)
    with pytest.raises(ValueError, match="components"):
        UserStrain(lambda X, t: 0, lambda X, t: 0, lambda X, t: 0, components=(6,))
