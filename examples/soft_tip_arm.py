"""A rigid two-joint arm holding a soft tip link: the arm moves, the tip swings and settles.

A shoulder and an elbow (revolute joints about y, links 0.4 m and 0.3 m) carry a soft rod of
0.3 m (radius 1 cm, E = 10 MPa, Kelvin–Voigt viscosity) clamped at the end of the forearm, its
centreline along the forearm. A PD law τ = K (q* − q) − D v drives the joints from the arm
stretched out to a raised pose; the tip lags, swings and settles under gravity. At rest the rod's
shape relative to its clamp is the static shape of a rod clamped in a gravity field turned into
the clamp frame, R_cᵀ g — what :func:`locodyn.cosserat.equilibrium` computes independently,
which the script prints against the simulated one.

Run ``python examples/soft_tip_arm.py``; ``main()`` returns the numbers it prints.
"""

from __future__ import annotations

import numpy as np

import locodyn as ld
from locodyn.cosserat import Legendre, Rod, equilibrium, simulate_attached

GRAVITY = np.array([0.0, 0.0, -9.81])
TARGET = np.array([-0.5, -0.4])  # shoulder, elbow (rad): both links raised
GAINS = (40.0, 8.0)  # K (N m/rad), D (N m s/rad)


def arm():
    """The two-link arm (fixed base): shoulder and elbow about y, links along x."""
    b = ld.ModelBuilder("two_link_arm", base="fixed", gravity=GRAVITY)
    b.add_base("stand", mass=0.0)
    b.add_body("upper_arm", parent="stand", joint="revolute", axis=(0, 1, 0), mass=1.0,
               com=(0.2, 0.0, 0.0), inertia=np.diag([1e-3, 1.4e-2, 1.4e-2]))
    b.add_body("forearm", parent="upper_arm", joint="revolute", axis=(0, 1, 0),
               xyz=(0.4, 0.0, 0.0), mass=0.6, com=(0.15, 0.0, 0.0),
               inertia=np.diag([5e-4, 5e-3, 5e-3]))
    return b.build()


def tip():
    """The soft tip: bending about both axes, torsion, stretch."""
    return Rod(0.3, radius=0.01, density=1000.0, young=1e7, poisson=0.5, viscosity=2e5,
               modes={"stretch": Legendre(1), "bend_y": Legendre(3), "bend_z": Legendre(3),
                      "torsion": Legendre(1)})


def main(duration=2.5, dt=5e-3):
    model, rod = arm(), tip()
    K, D = GAINS
    tr = simulate_attached(model, rod, duration, dt, body="forearm",
                           placement=(np.eye(3), np.array([0.3, 0.0, 0.0])),
                           torques=lambda t, q, v: K * (TARGET - q) - D * v, output_every=10)
    # the static shape in the final clamp frame: gravity turned into it
    R_c, p_c = tr.head_R[-1], tr.head_p[-1]
    static = equilibrium(rod, gravity=R_c.T @ GRAVITY, increments=4)
    tip_static = p_c + R_c @ static.positions[-1]
    offset = float(np.linalg.norm(tr.p[-1, -1] - tip_static))
    rise = float(tr.p[-1, -1, 2] - tr.p[0, -1, 2])
    print(f"joints at rest: {np.degrees(tr.tree_q[-1]).round(2)} deg "
          f"(target {np.degrees(TARGET).round(2)}: the PD law's gravity sag)")
    print(f"the tip rises by {rise:.3f} m; kinetic energy at the end "
          f"{tr.energy['kinetic'][-1]:.2e} J")
    print(f"tip at rest vs equilibrium() in the clamp frame: {offset:.2e} m "
          f"(sag {np.linalg.norm(static.positions[-1] - [rod.length, 0, 0]):.3f} m)")
    return {"trajectory": tr, "static_tip": tip_static, "offset": offset, "rise": rise}


if __name__ == "__main__":
    main()
