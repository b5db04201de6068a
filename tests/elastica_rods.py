"""PyElastica twins of locodyn's soft-rod tests: a cantilever clamped at its base under gravity.

PyElastica (test and benchmark oracle only) discretises the rod into n elements and integrates
with the explicit PositionVerlet scheme; its shear factor is fixed at 27/28 (Kaneko, ν = 0.5), so
the locodyn twin is built with ``shear_factor=ELASTICA_SHEAR_FACTOR``.
"""

from __future__ import annotations

import numpy as np

#: PyElastica 1.0's α_c in the shear matrix diag(α_c G A, α_c G A, E A)
ELASTICA_SHEAR_FACTOR = 27.0 / 28.0


def elastica_cantilever(length, radius, density, young, shear, n_elements, duration, dt,
                        gravity=(0.0, 0.0, -9.81), every=None):
    """Tip positions (N, 3) (m) at times (N,) (s) of a PyElastica cantilever along +x, clamped at
    its base (``OneEndFixedBC``), released from straight under ``GravityForces``; recorded every
    ``every`` steps (default: 1 ms)."""
    import elastica as ea

    class Cantilever(ea.BaseSystemCollection, ea.Constraints, ea.Forcing):
        pass

    sim = Cantilever()
    rod = ea.CosseratRod.straight_rod(
        n_elements, np.zeros(3), np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0]), length,
        radius, density, youngs_modulus=young, shear_modulus=shear)
    sim.append(rod)
    sim.constrain(rod).using(ea.OneEndFixedBC, constrained_position_idx=(0,),
                             constrained_director_idx=(0,))
    sim.add_forcing_to(rod).using(ea.GravityForces, acc_gravity=np.asarray(gravity, float))
    sim.finalize()
    stepper = ea.PositionVerlet()
    steps = int(round(duration / dt))
    every = every or max(1, int(round(1e-3 / dt)))
    t, tips = [0.0], [rod.position_collection[:, -1].copy()]
    time = np.float64(0.0)
    for k in range(1, steps + 1):
        time = stepper.step(sim, time, np.float64(dt))
        if k % every == 0:
            t.append(k * dt)
            tips.append(rod.position_collection[:, -1].copy())
    return np.array(t), np.array(tips)
