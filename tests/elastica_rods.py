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


def spin_up(omega_max, ramp):
    """(θ(t), ω(t), ω̇(t)) of a hub spun up from rest to ``omega_max`` (rad/s) by a smoothstep
    ω = ω_max (3x² − 2x³), x = t/ramp (s), then held: θ = ∫ ω dt in closed form."""
    def omega(t):
        x = min(max(t / ramp, 0.0), 1.0)
        return omega_max * x * x * (3.0 - 2.0 * x)

    def omega_dot(t):
        x = min(max(t / ramp, 0.0), 1.0)
        return omega_max * 6.0 * x * (1.0 - x) / ramp

    def theta(t):
        # ∫₀ᵗ ω = ω_max ramp (x³ − x⁴/2) for t ≤ ramp, then + ω_max (t − ramp)
        x = min(t / ramp, 1.0)
        return omega_max * (ramp * (x ** 3 - 0.5 * x ** 4) + max(t - ramp, 0.0))
    return theta, omega, omega_dot


def elastica_spinning_hub(length, radius, density, young, shear, hub, theta, omega, n_elements,
                          duration, dt, every_s=1e-2):
    """Tip positions (N, 3) (m) at times (N,) (s), every ``every_s``, of a PyElastica rod along
    +x from (hub, 0, 0), its base node and first element turned about the world z axis by the
    prescribed θ(t) (rad), ω(t) (rad/s): a clamp on a hub spinning about z (no gravity)."""
    import elastica as ea

    def Rz(a):
        c, s = np.cos(a), np.sin(a)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])

    class Hub(ea.ConstraintBase):
        """Node 0 at R_z(θ) p₀, element 0's directors Q₀ R_z(θ)ᵀ (PyElastica's directors are
        the rows: world → local), their rates ω e_z × p and Q ω e_z."""

        def __init__(self, p0, Q0, **kwargs):
            super().__init__(**kwargs)
            self.p0, self.Q0 = np.array(p0).reshape(3), np.array(Q0).reshape(3, 3)

        def constrain_values(self, system, time):
            R = Rz(theta(time))
            system.position_collection[:, 0] = R @ self.p0
            system.director_collection[:, :, 0] = self.Q0 @ R.T

        def constrain_rates(self, system, time):
            R, w = Rz(theta(time)), np.array([0.0, 0.0, omega(time)])
            system.velocity_collection[:, 0] = np.cross(w, R @ self.p0)
            system.omega_collection[:, 0] = self.Q0 @ R.T @ w

    class Spinner(ea.BaseSystemCollection, ea.Constraints):
        pass

    sim = Spinner()
    rod = ea.CosseratRod.straight_rod(
        n_elements, np.array([hub, 0.0, 0.0]), np.array([1.0, 0.0, 0.0]),
        np.array([0.0, 0.0, 1.0]), length, radius, density, youngs_modulus=young,
        shear_modulus=shear)
    sim.append(rod)
    sim.constrain(rod).using(Hub, constrained_position_idx=(0,), constrained_director_idx=(0,))
    sim.finalize()
    stepper = ea.PositionVerlet()
    steps, every = int(round(duration / dt)), int(round(every_s / dt))
    t, tips = [0.0], [rod.position_collection[:, -1].copy()]
    time = np.float64(0.0)
    for k in range(1, steps + 1):
        time = stepper.step(sim, time, np.float64(dt))
        if k % every == 0:
            t.append(k * dt)
            tips.append(rod.position_collection[:, -1].copy())
    return np.array(t), np.array(tips)
