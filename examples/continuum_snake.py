"""A continuum snake in lateral undulation on an anisotropic ground (resistive or Coulomb).

The snake is a Cosserat rod whose yaw curvature K_z(X, t) = A sin(2π(X/λ − f t)) is imposed
(``TravellingWave("bend_z", ...)``, started by a one-period ``Ramp``): a wave running head → tail.
The ground resists each section's sliding anisotropically, viscously — resistive force theory
(``ResistiveDrag``): f = −c_t (V·t) t − c_n (V − (V·t) t) per unit length, with a lateral
coefficient c_n larger than the tangential c_t (the scales: the body slides along itself more
easily than across). With ``ground="coulomb"`` the snake lies under gravity on a penalty ground
with a regularised anisotropic Coulomb friction instead (``GroundContact``: forward 0.11,
backward 0.14, lateral 0.20, milk snakes on cloth, Hu et al. 2009). The head's full SE(3)
motion is integrated (``simulate_imposed``). The snake moves head-first, against the wave.

Where friction dominates inertia (ρA·2πf ≪ c_t) the motion tends to the quasi-static resistive
force theory solution: the head twist that makes the total ground force and moment vanish at
each instant; ``tests/test_cosserat_locomotors.py`` checks the speed against that limit computed
independently.

Run ``python examples/continuum_snake.py`` to print the mean speed; ``main()`` returns it.
"""

from __future__ import annotations

import numpy as np

from locodyn.cosserat.gaits import Ramp, TravellingWave
from locodyn.cosserat.loads import GroundContact, Gravity, ResistiveDrag
from locodyn.cosserat.locomotion import simulate_imposed
from locodyn.cosserat.rod import Rod


#: milk snakes on cloth (Hu et al. 2009): forward, backward, lateral Coulomb coefficients
HU_FRICTION = (0.11, 0.14, 0.20)


def coulomb_ground(rod, stiffness=2e3, slip_velocity=0.01, friction=HU_FRICTION, g=9.81):
    """(loads, head pose): gravity and a critically damped penalty ground (per unit length) with
    the snake resting at its equilibrium penetration ρ A g / k."""
    rho_a = rod.density * float(rod.section.area(0.0))
    ground = GroundContact(stiffness, 2.0 * np.sqrt(stiffness * rho_a), *friction,
                           slip_velocity=slip_velocity)
    r = float(rod.section.radius)
    pose = (np.eye(3), np.array([0.0, 0.0, r - rho_a * g / stiffness]))
    return [Gravity((0.0, 0.0, -g)), ground], pose


def crawl(length=0.5, radius=0.01, density=400.0, amplitude=12.0, wavelength=0.5,
          frequency=1.0, c_t=5.0, c_n=50.0, cycles=1, dt=4e-3, intervals=24, ground="resistive"):
    """Ramp for one period, then ``cycles`` periods; returns (rod, gait, trajectory). The
    explicit RK4 step must resolve the drag's time constant ρA/c_n (2.5 ms by default), or on
    the Coulomb ground the regularised friction's ρA v_s/(μ ρ A g) (5 ms) and the penalty's
    period."""
    rod = Rod(length, radius=radius, density=density, young=1e6, poisson=0.45,
              modes={"bend_z": 0})
    period = 1.0 / frequency
    gait = Ramp(TravellingWave("bend_z", amplitude, wavelength, frequency), period)
    if ground == "resistive":
        loads, pose = [ResistiveDrag(c_t, c_n)], None
    elif ground == "coulomb":
        loads, pose = coulomb_ground(rod)
    else:
        raise ValueError(f"ground must be 'resistive' or 'coulomb', found {ground!r}")
    tr = simulate_imposed(rod, gait, (cycles + 1) * period, dt, head_pose=pose,
                          environment=loads, intervals=intervals,
                          record_every=max(1, int(round(period / dt / 50))))
    return rod, gait, tr


def mean_velocity(tr, period):
    """Mean world velocity (2,) of the body's centroid over the last whole period (m/s)."""
    centroid = tr.p.mean(axis=1)
    k0 = int(np.argmin(np.abs(tr.t - (tr.t[-1] - period))))
    return (centroid[-1, :2] - centroid[k0, :2]) / (tr.t[-1] - tr.t[k0])


def main(cycles=1, **kw):
    rod, gait, tr = crawl(cycles=cycles, **kw)
    period = 1.0 / kw.get("frequency", 1.0)
    U = mean_velocity(tr, period)
    axis = tr.p[-1, 0, :2] - tr.p[-1, -1, :2]
    out = {"velocity": U, "speed": float(np.linalg.norm(U)),
           "forward_speed": float(U @ axis / np.linalg.norm(axis)),
           "height_range": float(np.ptp(tr.p[:, :, 2]))}
    print(f"continuum snake: mean velocity ({U[0]:+.4f}, {U[1]:+.4f}) m/s, "
          f"{out['speed'] / rod.length:.3f} body lengths per second")
    return out


if __name__ == "__main__":
    main()
