"""Static equilibria of GVS rods against beam theory, the exact elastica and exact arcs.

Oracles: Timoshenko's cantilever with shear, δ = P L³/(3 E I) + P L/(κ G A); the elastica of a
cantilever under a dead tip load by elliptic integrals (and Bisshopp & Drucker's 1945 table, to
its four printed digits); a pure tip couple bends the rod into a circular arc of curvature M/EI;
a tendon at offset d under tension T makes a constant-strain arc, Γ_x = 1 − T/EA, K = T d/EI;
a tip mass and the rod's weight, δ = m g L³/(3EI) + ρ A g L⁴/(8EI) in the small-load limit.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.special import ellipe, ellipeinc, ellipk, ellipkinc

from locodyn.cosserat import COMPONENTS, Legendre, Rod
from locodyn.cosserat.actuation import Tendon, actuation_force
from locodyn.cosserat.grid import GVSGrid, TipBody
from locodyn.cosserat.statics import equilibrium
from numdiff import central_difference

#: the shear stress at the first node against the tip load P: Γ_z is constant in X and the
#: section there barely turns (the load's tilt ~θ²/2 ≈ 1e-9; observed 3.3e-10)
CLAMP_SHEAR_RTOL = 1e-7
#: the elliptic-integral elastica against Bisshopp & Drucker's 4 printed digits (observed 4.7e-5)
TABLE_ROUNDING = 5e-5
#: a load in the x–z plane keeps the rod in it (exactly: y stays round-off, observed 0)
PLANAR_TOL = 1e-14
#: Newton's converged residual ‖K q − Q(q)‖ (N m per unit q; observed ≤ 2e-17)
RESIDUAL_BOUND = 1e-10
#: Timoshenko's tip deflection (observed 9.3e-8 relative, the geometric nonlinearity at δ/L = 3e-4
#: being ~1e-7); the brief's bound
TIMOSHENKO_RTOL = 1e-4
#: the shear term's share of δ must exceed this, or the test would not see shear (observed 0.019)
SHEAR_SHARE = 1e-2
#: tip position / L against the exact elastica with bend_y on Legendre(6), 16 intervals (observed
#: ≤ 6.4e-8 over α = 1, 2, 3, 5, 10: the mode truncation of a curvature that is not a
#: polynomial in X)
ELASTICA_TOL = 5e-7
#: Bisshopp & Drucker's table is printed to 4 digits: half a unit of the last digit, and the model
#: (observed ≤ 4.7e-5, the table's rounding)
ELASTICA_TABLE_TOL = 5e-5 + ELASTICA_TOL
#: exact arcs (a constant strain is in every basis and Magnus is exact for it; observed 2e-16)
ARC_TOL = 1e-10
#: tendon arc and its constant internal stress (observed 4e-16 m, 5e-14 N)
TENDON_TOL = 1e-9
#: the tendons' analytic ∂f/∂q and f = ∂(Σ T ℓ)/∂q against central differences (step 1e-6;
#: observed 2.9e-10 relative)
TENDON_JACOBIAN_TOL = 1e-7
#: tip mass + self weight against Euler–Bernoulli, an unshearable inextensible rod at δ/L = 2e-4
#: (observed 3.4e-8: the geometric nonlinearity ~ (δ/L)²)
TIP_MASS_RTOL = 1e-6

# Bisshopp & Drucker (1945), Q. Appl. Math. 3, table 1: α = P L²/EI → (x_tip/L, δ_v/L)
BISSHOPP_DRUCKER = {1.0: (0.9436, 0.3017), 2.0: (0.8394, 0.4935), 3.0: (0.7456, 0.6033),
                    5.0: (0.6124, 0.7138), 10.0: (0.4450, 0.8106)}


def elastica(alpha):
    """(x_tip/L, δ_v/L) of an inextensible cantilever under a dead tip load P ⟂ the clamp axis,
    α = P L²/EI: θ0 (tip slope) from √α = K(k) − F(φ₁, k), k² = (1 + sin θ0)/2,
    sin φ₁ = 1/(√2 k); x/L = √(2 sin θ0/α), δ/L = 1 − (2/√α)(E(k) − E(φ₁, k))."""
    def phi1(m):
        return math.asin(1.0 / math.sqrt(2.0 * m))

    def f(t0):
        m = 0.5 * (1.0 + math.sin(t0))
        return ellipk(m) - ellipkinc(phi1(m), m) - math.sqrt(alpha)

    t0 = brentq(f, 1e-12, 0.5 * math.pi - 1e-12, xtol=1e-15)
    m = 0.5 * (1.0 + math.sin(t0))
    x = math.sqrt(2.0 * math.sin(t0) / alpha)
    y = 1.0 - 2.0 / math.sqrt(alpha) * (ellipe(m) - ellipeinc(phi1(m), m))
    return x, y


def test_timoshenko_cantilever_with_shear():
    L, r, E, nu = 1.0, 0.1, 1e7, 0.3
    rod = Rod(L, radius=r, density=1000.0, young=E, poisson=nu, shear_factor=1.0,
              modes={"stretch": Legendre(1), "shear_z": Legendre(1), "bend_y": Legendre(2)})
    A, I = math.pi * r**2, math.pi * r**4 / 4.0
    EI, kGA = E * I, rod.shear_factor * rod.shear * A
    P = 3e-4 * 3.0 * EI / L**2  # δ/L ≈ 3e-4: the elastica's correction ~ α² ≈ 1e-6
    bending, shear = P * L**3 / (3.0 * EI), P * L / kGA
    eq = equilibrium(rod, tip_force=(0.0, 0.0, -P), intervals=4)
    delta = -eq.tip_position[2]
    assert shear / (bending + shear) > SHEAR_SHARE
    assert abs(delta / (bending + shear) - 1.0) < TIMOSHENKO_RTOL
    assert abs(delta / bending - 1.0) > 10 * TIMOSHENKO_RTOL  # Euler–Bernoulli alone is off
    # the clamp carries the whole load: shear force P and moment P L at X = 0 (sections at Gauss
    # nodes: the stress is linear in X for this load, so extrapolate from the first two nodes)
    assert abs(eq.stress[1, 2] / P + 1.0) < CLAMP_SHEAR_RTOL


def test_elliptic_elastica_matches_table():
    for alpha, (x, y) in BISSHOPP_DRUCKER.items():
        xe, ye = elastica(alpha)
        assert abs(xe - x) < TABLE_ROUNDING and abs(ye - y) < TABLE_ROUNDING


@pytest.mark.parametrize("alpha", sorted(BISSHOPP_DRUCKER))
def test_large_tip_load_elastica(alpha):
    L, r, E = 1.0, 0.01, 1e6
    EI = E * math.pi * r**4 / 4.0
    rod = Rod(L, radius=r, density=1000.0, young=E, poisson=0.5, modes={"bend_y": Legendre(6)})
    eq = equilibrium(rod, tip_force=(0.0, 0.0, -alpha * EI / L**2), intervals=16)
    x, y = elastica(alpha)
    tip = eq.tip_position / L
    assert abs(tip[0] - x) < ELASTICA_TOL and abs(-tip[2] - y) < ELASTICA_TOL
    assert abs(tip[1]) < PLANAR_TOL
    xt, yt = BISSHOPP_DRUCKER[alpha]
    assert abs(tip[0] - xt) < ELASTICA_TABLE_TOL and abs(-tip[2] - yt) < ELASTICA_TABLE_TOL
    assert eq.residual < RESIDUAL_BOUND


@pytest.mark.parametrize("follower", [False, True])
@pytest.mark.parametrize("modes", [{"bend_z": Legendre(0)},
                                   {name: Legendre(2) for name in COMPONENTS}])
def test_pure_tip_moment_is_a_circular_arc(modes, follower):
    L, r, E = 1.0, 0.02, 1e6
    EI = E * math.pi * r**4 / 4.0
    rod = Rod(L, radius=r, density=1000.0, young=E, poisson=0.5, modes=modes)
    k = 1.5 * math.pi / L  # three quarters of a turn
    planar = len(modes) == 1
    # in 3D the arc loses stability past M L / EI = π (the check finds it, warns, goes on): the
    # arc is still the equilibrium reached, flagged unstable; planar it stays stable
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        if follower:  # a couple about the tip frame's z: the same as the dead couple about world z
            eq = equilibrium(rod, tip_wrench=(0.0, 0.0, 0.0, 0.0, 0.0, k * EI), intervals=4)
        else:
            eq = equilibrium(rod, tip_torque=(0.0, 0.0, k * EI), intervals=4)
    assert eq.stable == planar and bool(caught) != planar, [str(w.message) for w in caught]
    X = eq.X
    arc = np.stack([np.sin(k * X) / k, (1.0 - np.cos(k * X)) / k, 0.0 * X], axis=1)
    assert np.abs(eq.positions - arc).max() < ARC_TOL
    c, s = np.cos(k * X), np.sin(k * X)
    Rz = np.zeros((X.size, 3, 3))
    Rz[:, 0, 0], Rz[:, 0, 1], Rz[:, 1, 0], Rz[:, 1, 1], Rz[:, 2, 2] = c, -s, s, c, 1.0
    assert np.abs(eq.rotations - Rz).max() < ARC_TOL
    assert np.abs(eq.stress[:, 5] - k * EI).max() < ARC_TOL * k * EI


def test_tendon_bends_a_constant_curvature_arc():
    L, r, E = 1.0, 0.02, 1e6
    A, I = math.pi * r**2, math.pi * r**4 / 4.0
    rod = Rod(L, radius=r, density=1000.0, young=E, poisson=0.5,
              modes={name: Legendre(1) for name in COMPONENTS})
    d, T = 0.01, 2.0
    eq = equilibrium(rod, actuators=[Tendon((0.0, d), T)], intervals=4)
    # a cable along +z offset: K_y = −T d/EI (bends toward +z), Γ_x = 1 − T/EA
    gx, ky = 1.0 - T / (E * A), -T * d / (E * I)
    X = eq.X
    arc = np.stack([gx * np.sin(-ky * X) / -ky, 0.0 * X, gx * (1.0 - np.cos(ky * X)) / -ky], axis=1)
    assert np.abs(eq.positions - arc).max() < TENDON_TOL
    assert np.abs(eq.strain - [gx, 0, 0, 0, ky, 0]).max() < TENDON_TOL
    # the material stress is constant and balances Renda's Λ_a = T (t_c, d × t_c), t_c = x
    expected = np.array([-T, 0.0, 0.0, 0.0, -T * d, 0.0])
    assert np.abs(eq.stress - expected).max() < TENDON_TOL
    assert np.abs(eq.stress + eq.actuation).max() < TENDON_TOL
    assert eq.tip_position[2] > 0.05 * L  # it did bend


def test_tendon_force_jacobian_against_differences():
    rod = Rod(1.0, radius=0.02, density=1000.0, young=1e6, poisson=0.5,
              modes={name: Legendre(2) for name in COMPONENTS})
    grid = GVSGrid(rod, 4)
    tendons = [Tendon((0.012, -0.004), 3.0), Tendon((-0.01, 0.008), 1.5)]
    q = 0.3 * np.random.default_rng(5).standard_normal(grid.n)
    f, Jm = actuation_force(grid, tendons, q, 0.0, jacobian=True)
    numeric = central_difference(lambda x: actuation_force(grid, tendons, x, 0.0)[0], q, 1e-6)
    assert np.abs(Jm - numeric).max() < TENDON_JACOBIAN_TOL * np.abs(Jm).max()
    # the force is the gradient of the potential Σ T ℓ_cable
    xi = lambda x: grid.xi0_q + grid.Phi_q @ x  # noqa: E731
    energy = lambda x: sum(t.tension * t.length(xi(x), grid.wq) for t in tendons)  # noqa: E731
    gradient = central_difference(lambda x: np.array([energy(x)]), q, 1e-6)[0]
    assert np.abs(f - gradient).max() < TENDON_JACOBIAN_TOL * np.abs(f).max()


def test_tip_mass_and_weight_small_deflection():
    L, r, E, rho, m = 1.0, 0.02, 2e11, 1000.0, 1.0
    A, I = math.pi * r**2, math.pi * r**4 / 4.0
    g = 9.81
    delta = m * g * L**3 / (3 * E * I) + rho * A * g * L**4 / (8 * E * I)
    rod = Rod(L, radius=r, density=rho, young=E, poisson=0.3, modes={"bend_y": Legendre(4)})
    eq = equilibrium(rod, gravity=(0.0, 0.0, -g), tip_body=TipBody(m), intervals=8)
    assert 1e-5 < delta / L < 1e-3
    assert abs(-eq.tip_position[2] / delta - 1.0) < TIP_MASS_RTOL


def test_bad_inputs_name_the_argument():
    rod = Rod(1.0, radius=0.01, density=1000.0, young=1e6, poisson=0.5,
              modes={"bend_y": Legendre(2)})
    cases = [
        (dict(tip_force=(1.0, 2.0)), "tip_force"),
        (dict(tip_torque=(np.nan, 0, 0)), "tip_torque"),
        (dict(gravity="down"), "gravity"),
        (dict(clamp="tip"), "clamp"),
        (dict(intervals=0), "intervals"),
        (dict(q0=np.zeros(5)), "q0"),
        (dict(actuators=["cable"]), "actuators"),
        (dict(increments=0), "increments"),
        (dict(tip_body="lead"), "tip_body"),
    ]
    for kwargs, word in cases:
        with pytest.raises(ValueError, match=word):
            equilibrium(rod, **kwargs)
    with pytest.raises(ValueError, match="rod"):
        equilibrium("rod")
    with pytest.raises(ValueError, match="offset"):
        Tendon((0.0, 0.0), 1.0)
    with pytest.raises(ValueError, match="tension"):
        Tendon((0.01, 0.0), -1.0)
    with pytest.raises(ValueError, match="mass"):
        TipBody(0.0)


def test_a_large_load_in_one_increment_finds_the_stable_shape():
    """A soft arm under its weight and a tip load (w L³/EI ≈ 4.9): Newton from the straight rod
    in one increment reaches a folded shape (a saddle of the energy, tip curled back above the
    clamp); the stability check rejects it and load stepping finds the hanging shape — the same
    as twenty increments, and the shape a damped simulation settles on."""
    from locodyn.cosserat import Rod, equilibrium

    arm = Rod(0.5, radius=0.01, density=1000.0, young=1e6, poisson=0.5, modes={"bend_y": 3, "bend_z": 3})
    # 0.045 N: Newton's single increment reaches the saddle under relative changes of the load
    # from 1e-12 to 1e-6 (2 or 3 increments then); at 0.05 N it was a knife edge, landing on the
    # saddle or directly on the hanging shape with a 1e-12 change of the load or of the
    # kinematics' round-off
    loads = dict(tip_force=(0, 0, -0.045), gravity=(0, 0, -9.81))
    one = equilibrium(arm, increments=1, **loads)
    many = equilibrium(arm, increments=20, **loads)
    np.testing.assert_allclose(one.positions, many.positions, rtol=0, atol=1e-10)
    assert one.tip_position[2] < -0.4 and one.tip_position[0] > 0.0, one.tip_position
    assert one.increments > 1, "the single increment should have been rejected"
