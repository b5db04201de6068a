"""A soft cantilever released from straight under gravity: locodyn's GVS against PyElastica.

PyElastica (explicit PositionVerlet) is run at three resolutions, 25, 50 and 100 elements at
dt = 4e-5, 2e-5, 1e-5 s (the steps its explicit scheme needs): its tip error is
first order in the element size (the observed ratio of successive differences is ≈ 2, checked
below), so Richardson's extrapolation 2·tip₁₀₀ − tip₅₀ estimates the converged tip, and
|tip₁₀₀ − tip₅₀| bounds the error of that estimate's ingredients. locodyn (15 GVS coordinates,
generalised-α at dt = 1 ms, 50× PyElastica's step) must lie within that bound of the
extrapolated tip along the whole 0.5 s trajectory: a large-deflection swing (w L³/EI = 6.3, the
tip falls by 0.8 L).

A rod clamped radially on a hub spun up about z (0 → 2 rad/s in 0.25 s by a smoothstep, then
held; no gravity): locodyn's simulate_attached (the hub a revolute joint driven by an implicit
PD law on the prescribed angle) against PyElastica with the clamp's node and element turned by
the prescribed angle, at 25 and 50 elements (first order: the ratio of successive changes is 2.09
with 100 elements, measured once; 18 s of PyElastica left out of the suite), locodyn within a
share of PyElastica's own 25 → 50-element change of their Richardson extrapolation.
"""

from __future__ import annotations

import numpy as np

import locodyn as ld
from elastica_rods import (ELASTICA_SHEAR_FACTOR, elastica_cantilever, elastica_spinning_hub,
                           spin_up)
from locodyn.cosserat import Legendre, Rod, simulate_attached
from locodyn.cosserat.dynamics import simulate_soft

L, RADIUS, DENSITY, YOUNG = 1.0, 0.025, 1000.0, 1e7
SHEAR = YOUNG / 3.0  # ν = 0.5
DURATION = 0.5
#: PyElastica's first-order convergence: |tip₅₀ − tip₂₅| / |tip₁₀₀ − tip₅₀| (observed 2.0)
RATIO_LOW, RATIO_HIGH = 1.6, 2.5
#: locodyn's distance to the extrapolated tip, as a share of PyElastica's own |tip₁₀₀ − tip₅₀|
#: (9.4e-3 m): observed 1.3e-3 m (0.14 of it) with these modes, 2.2e-3 m with Legendre(4) bending
#: and Legendre(2) stretch and shear — locodyn's own modal error, also below the bound
DISCRETISATION_SHARE = 1.0
#: the spun-up rod: locodyn's tip (15 coordinates, dt = 2 ms) against 2·tip₅₀ − tip₂₅ over 0.5 s
#: as a share of |tip₅₀ − tip₂₅| (1.27e-2 m): observed 7.8e-4 m (0.062; 2.3e-4 m from the
#: 100/50 extrapolation, whose own change is 6.1e-3 m); the hub angle's PD tracking error
#: (observed 7.2e-6 rad)
SPIN_SHARE = 0.2
SPIN_TRACKING_TOL = 1e-4


def test_cantilever_under_gravity_matches_pyelastica():
    runs = {n: elastica_cantilever(L, RADIUS, DENSITY, YOUNG, SHEAR, n, DURATION, dt)
            for n, dt in ((25, 4e-5), (50, 2e-5), (100, 1e-5))}
    t, tip25 = runs[25]
    tip50, tip100 = runs[50][1], runs[100][1]
    d1, d2 = np.abs(tip50 - tip25).max(), np.abs(tip100 - tip50).max()
    assert RATIO_LOW < d1 / d2 < RATIO_HIGH, (d1, d2)
    extrapolated = 2.0 * tip100 - tip50

    rod = Rod(L, radius=RADIUS, density=DENSITY, young=YOUNG, shear=SHEAR,
              shear_factor=ELASTICA_SHEAR_FACTOR,
              modes={"stretch": Legendre(3), "shear_z": Legendre(3), "bend_y": Legendre(6)})
    traj = simulate_soft(rod, DURATION, 1e-3, gravity=(0.0, 0.0, -9.81), intervals=8)
    assert np.allclose(traj.t, t)
    tip = traj.tip_position
    assert np.abs(tip - extrapolated).max() < DISCRETISATION_SHARE * d2
    assert np.abs(tip - tip100).max() < 2.0 * d2
    assert np.abs(tip[:, 1]).max() == 0.0 and tip[:, 2].min() < -0.5 * L  # planar, large swing


def test_rod_on_a_spinning_hub_matches_pyelastica():
    length, radius, hub, duration = 1.0, 0.025, 0.1, 0.5
    theta, omega, omega_dot = spin_up(2.0, 0.25)
    runs = {n: elastica_spinning_hub(length, radius, DENSITY, YOUNG, SHEAR, hub, theta, omega,
                                     n, duration, dt)
            for n, dt in ((25, 4e-5), (50, 2e-5))}
    t, tip25 = runs[25]
    tip50 = runs[50][1]
    change = np.abs(tip50 - tip25).max()
    extrapolated = 2.0 * tip50 - tip25

    b = ld.ModelBuilder("hub", base="fixed", gravity=(0.0, 0.0, 0.0))
    b.add_base("ground", mass=0.0)
    b.add_body("hub", parent="ground", joint="revolute", axis=(0, 0, 1), mass=1.0,
               inertia=np.eye(3))
    rod = Rod(length, radius=radius, density=DENSITY, young=YOUNG, shear=SHEAR,
              shear_factor=ELASTICA_SHEAR_FACTOR,
              modes={"stretch": Legendre(3), "shear_y": Legendre(3), "bend_z": Legendre(6)})
    # τ = I θ̈* + K (θ* − θ) + D (ω* − ω): the hub tracks the prescribed angle (implicit law)
    K, D = 1e6, 2e3
    tr = simulate_attached(b.build(), rod, duration, 2e-3, body="hub",
                           placement=(np.eye(3), np.array([hub, 0.0, 0.0])), output_every=5,
                           torques=lambda t, q, v: np.array([omega_dot(t) + K * (theta(t) - q[0])
                                                             + D * (omega(t) - v[0])]))
    assert np.allclose(tr.t, t)
    assert np.abs(tr.tree_q[:, 0] - [theta(s) for s in t]).max() < SPIN_TRACKING_TOL
    tip = tr.p[:, -1]
    assert np.abs(tip - extrapolated).max() < SPIN_SHARE * change
    # the rod lags behind the hub: the tip's angle trails the clamp's (observed up to 0.50 rad)
    lag = np.array([theta(s) for s in t]) - np.arctan2(tip[:, 1], tip[:, 0])
    assert lag.max() > 0.1 and np.abs(tip[:, 2]).max() == 0.0
