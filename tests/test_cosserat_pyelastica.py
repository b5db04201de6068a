"""A soft cantilever released from straight under gravity: locodyn's GVS against PyElastica.

PyElastica (explicit PositionVerlet) is run at three resolutions, 25, 50 and 100 elements at
dt = 4e-5, 2e-5, 1e-5 s (the steps its explicit scheme needs): its tip error is
first order in the element size (the observed ratio of successive differences is ≈ 2, checked
below), so Richardson's extrapolation 2·tip₁₀₀ − tip₅₀ estimates the converged tip, and
|tip₁₀₀ − tip₅₀| bounds the error of that estimate's ingredients. locodyn (15 GVS coordinates,
generalised-α at dt = 1 ms, 50× PyElastica's step) must lie within that bound of the
extrapolated tip along the whole 0.5 s trajectory: a large-deflection swing (w L³/EI = 6.3, the
tip falls by 0.8 L).
"""

from __future__ import annotations

import numpy as np

from elastica_rods import ELASTICA_SHEAR_FACTOR, elastica_cantilever
from locodyn.cosserat import Legendre, Rod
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
