"""Added (virtual) mass of an ideal fluid along a soft rod: simulate_soft(..., added_mass=...).

Checks, each against an independent oracle or an invariant:

* a clamped cantilever's first bending frequency in a fluid is the vacuum one times
  1/√(1 + m_a/ρA) (Euler–Bernoulli with a lateral added mass per length), the vacuum one
  Euler–Bernoulli's;
* an added mass (ρ'/ρ − 1) 𝓜 is the rod of density ρ' (gravity zero), clamped and free;
* a free rod coasting in an ideal fluid conserves the kinetic energy of body + fluid and the
  total impulse;
* a swimmer driven by muscles from rest: its total impulse stays zero, and it swims forward with
  the (anisotropic) added mass where in void its centre of mass stays put;
* added_mass=None (and a zero matrix) is the run without the keyword, bit for bit; bad inputs
  are clear errors naming the argument.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import eigh

import locodyn as ld
from locodyn.cosserat import Legendre, Rod, section_added_mass
from locodyn.cosserat.dynamics import simulate_soft
from locodyn.cosserat.grid import GVSGrid
from locodyn.cosserat.muscles import MuscleTorques

NO_GRAVITY = (0.0, 0.0, 0.0)
WATER = 1000.0  # kg/m³

#: the vacuum frequency against Euler–Bernoulli (β₁L = 1.875104…), measured from the zero
#: crossings of the simulated tip (observed −1.5e-5: the sections' rotary inertia that EB leaves
#: out, ≈ −β₁² r_g²/2L², and the period measurement)
EB_RTOL = 5e-5
#: ω_fluid/ω_vacuum against 1/√(1 + m_a/ρA) = 1/√2 (observed 7.2e-6: the rotary inertia's
#: share, −β₁² r_g²/2L² ≈ −1.1e-5 in void, halves in the fluid, the added mass having no rotary
#: part for a circle; a wrong lateral axis or factor gives O(1))
FLUID_RATIO_RTOL = 1e-4
#: 𝓜 + (ρ'/ρ − 1)𝓜 against 𝓜(ρ'): the same inertia to round-off (observed 0.0 m)
EQUIVALENCE_TOL = 1e-12
#: a free rod coasting in the fluid, ρ∞ = 1, dt = 2 ms: |E − E(0)| / max kinetic, E the kinetic
#: energy of body + fluid plus the elastic one (observed 8.6e-7; 3.4e-6 at 4 ms: order 2.0)
COAST_ENERGY_RTOL = 3e-6
#: its total impulse (P, H), relative to |(P, H)(0)| (observed 4.5e-7; 1.8e-6 at 4 ms)
COAST_MOMENTUM_RTOL = 2e-6
#: the swimmer's total impulse from rest, relative to the momentum scale √(2 T_max m), at
#: dt = 5 ms (observed 1.7e-5 for P, 4.2e-7 for H; 1.4e-4 and 2.8e-6 at 10 ms: the Lie-group
#: generalised-α is not momentum-preserving, its error falls with dt)
SWIM_IMPULSE_RTOL = 5e-5
#: that error falls by at least this from 10 ms to 5 ms (observed 8.4)
SWIM_IMPULSE_FALL = 2.5
#: in void the centre of mass of the same swimmer stays put, up to the same integrator error
#: (observed 2.1e-7 m over 4 s at 5 ms); in the fluid it swims 8.4e-5 m per period
VOID_DRIFT_TOL = 1e-6
SWIM_MIN_PER_PERIOD = 5e-5
#: a straight rod falling broadside in the fluid: the impulse m g t, the energy with the rigid
#: weight's potential and the fall z = ½ g t² m/(m + m_a L) (generalised-α is exact for a
#: constant acceleration: round-off, observed 1.4e-15, 2.4e-15 and 1.3e-14 relative)
FALL_RTOL = 1e-12


def _slender():
    L, r, E, rho = 1.0, 0.005, 1e7, 1000.0
    rod = Rod(L, radius=r, density=rho, young=E, poisson=0.5, modes={"bend_z": Legendre(5)})
    A, I = math.pi * r * r, math.pi * r**4 / 4.0
    return rod, math.sqrt(E * I / (rho * A * L**4)), rho * A


def _period(rod, q0, T1, added_mass):
    # small free vibration (tip 1e-4 m), no gravity, no damping, ρ∞ = 1: the period from the
    # zero crossings of the tip's lateral deflection, the trapezoidal rule's elongation
    # (ωh)²/12 taken out
    dt = T1 / 200.0
    tr = simulate_soft(rod, 8.0 * T1, dt, gravity=NO_GRAVITY, q0=q0, rho_inf=1.0,
                       added_mass=added_mass)
    y, t = tr.tip_position[:, 1], tr.t
    i = np.flatnonzero((y[:-1] > 0.0) & (y[1:] <= 0.0))
    crossings = t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i])
    assert len(crossings) >= 4
    period = np.diff(crossings).mean()
    return period / (1.0 + (2.0 * math.pi / period * dt) ** 2 / 12.0)


def test_cantilever_frequency_in_a_fluid():
    rod, scale, line = _slender()
    grid = GVSGrid(rod, 8)
    zero = np.zeros(grid.n)
    M = grid.evaluate(zero, zero, np.zeros(3), np.zeros(6), np.zeros(6))[0].copy()
    w2, vectors = eigh(grid.K, M)
    T1 = 2.0 * math.pi / math.sqrt(w2[0])
    q0 = vectors[:, 0] / np.abs(vectors[:, 0]).max() * 1e-4
    added = section_added_mass(rod, WATER)
    m_a = added(np.array([0.5]))[0, 1, 1]
    assert m_a == pytest.approx(WATER * math.pi * 0.005**2, rel=1e-15)
    vacuum = 2.0 * math.pi / _period(rod, q0, T1, None)
    fluid = 2.0 * math.pi / _period(rod, q0, T1, added)
    assert abs(vacuum / (1.875104068711961**2 * scale) - 1.0) < EB_RTOL
    assert abs(fluid / vacuum * math.sqrt(1.0 + m_a / line) - 1.0) < FLUID_RATIO_RTOL


def _rod(density):
    return Rod(1.0, radius=0.025, density=density, young=1e7, poisson=0.5,
               modes={"stretch": Legendre(0), "bend_y": Legendre(3), "bend_z": Legendre(1)})


@pytest.mark.parametrize("clamp", ["base", None])
def test_added_mass_proportional_to_the_inertia_is_a_denser_rod(clamp):
    light, heavy = _rod(1000.0), _rod(1700.0)
    extra = dict(gravity=NO_GRAVITY, clamp=clamp, q0=[0.001, 0.3, 0.1, -0.2, 0.05, 0.4, 0.1],
                 qdot0=[0.0, 1.0, 2.0, 0.0, 1.0, -1.0, 0.5], rho_inf=0.9)
    if clamp is None:
        extra["head_twist"] = [0.1, 0.2, 0.0, 0.3, 0.0, 0.5]
    # 𝓐 = (ρ'/ρ − 1) 𝓜(X): 𝓜 + 𝓐 = 𝓜(ρ'), rotational block included
    a = simulate_soft(light, 0.3, 2e-3, added_mass=lambda X: 0.7 * light.mass_density(X),
                      **extra)
    b = simulate_soft(heavy, 0.3, 2e-3, **extra)
    assert np.abs(a.p - b.p).max() < EQUIVALENCE_TOL
    assert np.abs(a.q - b.q).max() < EQUIVALENCE_TOL
    kin = b.energy["kinetic"]
    assert np.abs(a.energy["kinetic"] - kin).max() < EQUIVALENCE_TOL * kin.max()
    if clamp is None:
        mom = b.momentum
        assert np.abs(a.momentum - mom).max() < EQUIVALENCE_TOL * np.abs(mom).max()
    void = simulate_soft(light, 0.3, 2e-3, **extra)
    assert np.abs(void.p - b.p).max() > 1e-3  # the added mass is not ignored


def test_free_rod_coasting_in_an_ideal_fluid_conserves_energy_and_impulse():
    rod = Rod(1.0, radius=0.01, density=1000.0, young=1e7, shear=4e6,
              modes={"bend_z": Legendre(2), "bend_y": Legendre(1)})
    tr = simulate_soft(rod, 0.4, 2e-3, gravity=NO_GRAVITY, clamp=None, intervals=4,
                       qdot0=[0.5, 1.0, 0.0, 0.3, 0.2], head_twist=[0.1, 0.2, 0.0, 0.0, 0.0, 0.3],
                       rho_inf=1.0, added_mass=section_added_mass(rod, WATER))
    e = tr.energy
    E = e["kinetic"] + e["elastic"]
    assert np.abs(E - E[0]).max() < COAST_ENERGY_RTOL * e["kinetic"].max()
    mom = tr.momentum
    assert np.abs(mom - mom[0]).max() < COAST_MOMENTUM_RTOL * np.abs(mom[0]).max()
    assert np.abs(tr.q).max() > 0.01  # it deformed


def _swimmer():
    # PyElastica's muscle law, a wave running towards X = 0 (test_cosserat_drag): the head at
    # the origin, the rod along +x
    return Rod(1.0, radius=0.01, density=1000.0, young=1.3e9, shear=5e8,
               modes={"bend_z": Legendre(4)})


def _swim(dt, added_mass):
    rod = _swimmer()
    tr = ld.cosserat.simulate(rod, 4.0, dt, gravity=NO_GRAVITY, clamp=None, intervals=4,
                              muscles=MuscleTorques(1.0, 1.0, 1.0), added_mass=added_mass)
    w = GVSGrid(rod, 4, base="free").w
    com = np.einsum("k,tki->ti", w / w.sum(), tr.p)  # the rigid mass's centre (uniform rod)
    impulse = np.abs(tr.momentum).max(axis=0)
    scale = math.sqrt(2.0 * tr.energy["kinetic"].max() * rod.mass())
    return com, impulse / scale, tr


def test_swimmer_in_an_ideal_fluid_keeps_zero_impulse_and_swims():
    fluid = section_added_mass(_swimmer(), WATER)
    com, impulse, tr = _swim(5e-3, fluid)
    _, coarse, _ = _swim(1e-2, fluid)
    # the impulse theorem: the muscles' couples are internal, the total impulse of body + fluid
    # stays at its initial zero
    assert impulse.max() < SWIM_IMPULSE_RTOL
    assert coarse[:3].max() / impulse[:3].max() > SWIM_IMPULSE_FALL
    # in void the centre of mass cannot move ...
    void, _, _ = _swim(5e-3, None)
    assert np.abs(void - void[0]).max() < VOID_DRIFT_TOL
    # ... in the fluid it swims against the wave (towards +x), the lateral added mass pushing
    per_period = (com[-1, 0] - com[int(round(1.0 / 5e-3)), 0]) / 3.0
    assert per_period > SWIM_MIN_PER_PERIOD
    assert abs(com[-1, 1] - com[0, 1]) < 1e-2 * abs(com[-1, 0] - com[0, 0])  # straight ahead


def _free_case(**extra):
    rod = Rod(1.0, radius=0.01, density=1000.0, young=1e7, shear=4e6,
              modes={"bend_z": Legendre(2), "bend_y": Legendre(1)})
    return simulate_soft(rod, 0.1, 0.01, clamp=None, intervals=2, qdot0=[0.5, 1.0, 0.0, 0.3, 0.2],
                         head_twist=[0.1, 0.2, 0.0, 0.0, 0.0, 0.3],
                         muscles=MuscleTorques(0.5, 1.0, 1e-3),
                         drag=ld.forces.ResistiveForceTheory(0.25, 0.5), **extra)


def _clamped_case(**extra):
    return simulate_soft(_rod(1000.0), 0.1, 2e-3, **extra)


@pytest.mark.parametrize("case", [_free_case, _clamped_case])
def test_added_mass_none_is_bit_identical(case):
    base = case()
    names = ["p", "R", "q", "qdot", "head_p", "head_twist", "strain", "stress"]
    if case is _free_case:
        names.append("momentum")
    for other in (case(added_mass=None), case(added_mass=np.zeros((6, 6)))):
        for name in names:
            np.testing.assert_array_equal(getattr(other, name), getattr(base, name))
        assert set(other.energy) == set(base.energy)
        for name in base.energy:
            np.testing.assert_array_equal(other.energy[name], base.energy[name])
    # a lateral added mass of 1/3 the rod's line density (ρA = 0.31 kg/m in _free_case)
    moving = case(added_mass=np.diag([0.0, 0.1, 0.1, 0.0, 0.0, 0.0]))
    assert np.abs(moving.p - base.p).max() > 1e-6  # the keyword is not ignored


def test_weight_and_mass_records_use_the_rigid_mass():
    # a free rod falling in the fluid: P(t) = P₀ + m g t with the rigid m (no weight on the
    # added mass) while the impulse's lateral rows carry the fluid's share
    rod = _rod(1000.0)
    g = np.array([0.0, 0.0, -9.81])
    tr = simulate_soft(rod, 0.1, 1e-3, gravity=g, clamp=None,
                       added_mass=section_added_mass(rod, WATER))
    # the rod falls broadside (its axis along x): the total impulse grows as m g t exactly
    np.testing.assert_allclose(tr.momentum[:, 2], rod.mass() * g[2] * tr.t, rtol=FALL_RTOL)
    # gravity's potential is that of the rigid mass: E = kinetic (body + fluid) + V conserved
    E = tr.energy["kinetic"] + tr.energy["gravity"] + tr.energy["elastic"]
    assert np.abs(E - E[0]).max() < FALL_RTOL * np.abs(tr.energy["gravity"]).max()
    # and the fall is slower than free fall: m g = (m + m_a L) z̈ for a straight rod
    z = tr.head_p[-1, 2]
    m_a = WATER * math.pi * 0.025**2
    free_fall = 0.5 * g[2] * tr.t[-1] ** 2
    assert z == pytest.approx(free_fall * rod.mass() / (rod.mass() + m_a * rod.length),
                                 rel=FALL_RTOL)


def _bad(**extra):
    simulate_soft(_rod(1000.0), 0.01, 0.01, **extra)


@pytest.mark.parametrize("bad, message", [
    (np.ones((3, 3)), r"added_mass must be a symmetric positive semi-definite \(6, 6\) matrix.*"
                      r"found the shape \(3, 3\)"),
    (np.triu(np.ones((6, 6))), r"added_mass must be symmetric, found \|A − Aᵀ\| = 1"),
    (-np.eye(6), r"added_mass must be positive semi-definite, found the eigenvalue -1"),
    (np.full((6, 6), np.nan), r"added_mass must be finite, found non-finite"),
    ("water", r"added_mass must be a symmetric positive semi-definite .* found 'water'"),
    (lambda X: np.zeros((6, 6)), r"added_mass must be .*the function returned the shape "
                                 r"\(6, 6\) for X of shape \(\d+,\)"),
    (lambda X: -np.broadcast_to(np.eye(6), (X.shape[0], 6, 6)),
     r"added_mass must be positive semi-definite.*the function's value"),
])
def test_bad_added_mass_is_a_clear_error(bad, message):
    with pytest.raises(ValueError, match=message):
        _bad(added_mass=bad)


def test_section_added_mass_of_each_section_and_its_errors():
    X = np.array([0.0, 0.5, 1.0])
    a, b = 0.03, 0.01
    ellipse = Rod(1.0, section=ld.cosserat.Elliptic(a, b), density=1000.0, young=1e7,
                  poisson=0.5, modes={"bend_z": Legendre(1)})
    A = section_added_mass(ellipse, WATER, coefficient=0.8)(X)
    # y motion meets the width 2b across it, z motion the width 2a (the ellipse's a is along y)
    expected = 0.8 * WATER * math.pi * np.diag([0.0, b * b, a * a, (a * a - b * b) ** 2 / 8.0,
                                                 0.0, 0.0])
    np.testing.assert_allclose(A, np.broadcast_to(expected, (3, 6, 6)), rtol=1e-14, atol=0.0)
    plate = Rod(1.0, section=ld.cosserat.Rectangular(0.04, 0.02), density=1000.0, young=1e7,
                poisson=0.5, modes={"bend_z": Legendre(1)})
    P = section_added_mass(plate, WATER)(X)  # the ellipse of semi-axes (w/2, h/2)
    assert P[0, 1, 1] == pytest.approx(WATER * math.pi * 0.01**2, rel=1e-14)
    assert P[0, 2, 2] == pytest.approx(WATER * math.pi * 0.02**2, rel=1e-14)
    with pytest.raises(ValueError, match=r"fluid_density \(kg/m³\) must be ≥ 0, found -1"):
        section_added_mass(ellipse, -1.0)
    with pytest.raises(ValueError, match=r"coefficient must be finite, found nan"):
        section_added_mass(ellipse, WATER, coefficient=float("nan"))
    with pytest.raises(ValueError, match=r"rod must be a locodyn\.cosserat\.Rod, found 3"):
        section_added_mass(3, WATER)
