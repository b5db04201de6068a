"""A rigid head with a soft tail swimming in water: a muscle wave, Morison drag and Lighthill.

A free rigid head (an ellipsoid of semi-axes 5 × 2 × 2 cm, neutrally buoyant: ρ = 1000 kg/m³,
gravity off) carries at its rear a soft tail (GVS rod, L = 0.2 m, radius 1 cm, E = 1 MPa,
Kelvin–Voigt viscosity, yaw bending on Legendre polynomials) clamped along −x of the head, so
that the tail's X = 0 is at the head and X = L behind it. A travelling wave of yaw couple
(PyElastica's :class:`MuscleTorques`, travelling towards the tail, T = 0.5 s, λ = one tail
length) bends the tail, and the water (ρ_f = 1000 kg/m³) acts on the tail only
(``simulate_attached``'s loads act on the rod, not on the rigid head) by:

* its quadratic (Morison) drag, C_d = 1.0 across, C_f = 0.01 along (``drag=``);
* its strip added mass ρ_f π r² across (``added_mass=section_added_mass(...)``);
* Lighthill's reactive force at the trailing edge (``lighthill=``), the thrust of
  elongated-body theory.

The wave runs backwards, the swimmer forwards (+x), reaching a periodic regime in which the
tail's thrust balances its own drag (the head has no drag here: a simplification of this
example, not of the library). The script prints the mean forward speed of each period and the
energy balance kinetic (with the fluid's added mass) + elastic − muscle work − drag work −
Lighthill work, constant to the integrator's accuracy (ρ∞ = 1: no numerical dissipation).

Run ``python examples/soft_tail_swimmer.py``; ``main()`` returns the numbers it prints.
"""

from __future__ import annotations

import time

import numpy as np

import locodyn as ld
from locodyn.cosserat import (Legendre, LighthillTail, MuscleTorques, QuadraticDrag, Rod,
                              simulate_attached)
from locodyn.cosserat.added_mass import section_added_mass

WATER = 1000.0
HEAD = np.array([0.05, 0.02, 0.02])  # semi-axes (m)
PERIOD = 0.5
AMPLITUDE = 0.05  # the muscle couple (N m)


def head():
    """The free rigid head: a neutrally buoyant ellipsoid, its long axis along x."""
    a, b, c = HEAD
    mass = WATER * 4.0 / 3.0 * np.pi * a * b * c
    inertia = mass / 5.0 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])
    builder = ld.ModelBuilder("swimmer_head", base="free", gravity=(0.0, 0.0, 0.0))
    builder.add_base("head", mass=mass, inertia=inertia)
    return builder.build()


def tail():
    """The soft tail: yaw bending (about the section's z axis) only."""
    return Rod(0.2, radius=0.01, density=WATER, young=1e6, poisson=0.5,
               modes={"bend_z": Legendre(3)})


def main(periods=4, dt=5e-3, verbose=True):
    """Swim ``periods`` periods at step ``dt`` s.

    Returns a dict: ``trajectory`` (the RodTrajectory), ``velocities`` (periods, 3) the head's
    mean velocity over each period (world, m/s), ``speed`` the last period's forward speed
    (m/s), ``energy`` (N,) kinetic + elastic (J), ``work`` (N,) muscle + drag + Lighthill work
    (J), ``balance`` max |E − E(0) − W| (J), ``wall_s``.
    """
    rod = tail()
    # the tail leaves the head's rear along its −x: R = rotation by π about z
    placement = (np.diag([-1.0, -1.0, 1.0]), np.array([-HEAD[0], 0.0, 0.0]))
    muscles = MuscleTorques(PERIOD, 1.0, AMPLITUDE, travel="tail")
    t0 = time.perf_counter()
    tr = simulate_attached(head(), rod, periods * PERIOD, dt, body="head", placement=placement,
                           gravity=np.zeros(3), muscles=muscles,
                           drag=QuadraticDrag(WATER, 1.0, 0.01),
                           added_mass=section_added_mass(rod, WATER),
                           lighthill=LighthillTail(WATER), rho_inf=1.0)
    wall = time.perf_counter() - t0
    per = int(round(PERIOD / dt))
    x = tr.tree_q[:, :3]
    v = np.array([(x[(k + 1) * per] - x[k * per]) / PERIOD for k in range(periods)])
    e = tr.energy
    E = e["kinetic"] + e["elastic"]
    W = e["muscle_work"] + e["drag_work"] + e["lighthill_work"]
    out = {"trajectory": tr, "velocities": v, "speed": float(v[-1, 0]), "energy": E, "work": W,
           "balance": float(np.abs(E - E[0] - W).max()), "wall_s": wall}
    if verbose:
        for k, vk in enumerate(v):
            print(f"period {k + 1}: head's mean velocity ({vk[0] * 1e3:+.2f}, {vk[1] * 1e3:+.2f}, "
                  f"{vk[2] * 1e3:+.2f}) mm/s")
        print(f"swims forwards at {out['speed'] * 1e3:.2f} mm/s "
              f"({out['speed'] * PERIOD / 0.3:.3f} body lengths per period); {wall:.1f} s wall")
        print(f"energy balance: max |E − E(0) − W| = {out['balance']:.2e} J (muscle work "
              f"{e['muscle_work'][-1] * 1e3:.3f} mJ, drag work {e['drag_work'][-1] * 1e3:.3f} mJ, "
              f"Lighthill work {e['lighthill_work'][-1] * 1e3:.3f} mJ)")
    return out


if __name__ == "__main__":
    main()
