"""A soft filament swimming at low Reynolds number: muscle torques and resistive force theory.

A free soft rod (GVS, yaw curvature on Legendre polynomials) of L = 0.2 m, r = 2 mm,
ρ = 1000 kg/m³, E = 0.37 GPa in a fluid of viscosity μ = 10 Pa s (a heavy silicone oil), gravity
off (neutrally buoyant). The fluid acts by Gray & Hancock's resistive force theory
(``drag=ld.forces.ResistiveForceTheory(c_t, c_n)``) with Lighthill's coefficients for a
filament of radius r, c_n = 4πμ/(ln(2q/r) + 1/2), c_t = 2πμ/(ln(2q/r) − 1/2), q = 0.09 L
(about 37 and 26 N s/m²). PyElastica's muscle law (:class:`MuscleTorques`: a travelling wave
of yaw couple τ = A sin(2π(t/T − s/λ)), T = 1 s, λ = 1 body length, ramped up over a period)
bends it. The numbers that make it a low-Reynolds-number swimmer: the inertial time
ρA/c_n ≈ 0.3 ms ≪ T, the Reynolds number on the diameter ρ (L/T) 2r/μ ≈ 0.08, the sperm number
L (c_n 2π/T / EI)^(1/4) ≈ 3 (the elastic and viscous forces balance over a body length).

The wave runs from X = L towards X = 0 (towards −x: the rod lies along +x from its head at the
origin) and the filament swims the other way, towards +x. At low Reynolds number its inertia is
negligible, so over a period the muscles' work equals the fluid's dissipation, the recorded
``energy["drag_work"]``.

Run ``python examples/soft_swimmer.py``; ``main()`` returns the numbers it prints.
"""

from __future__ import annotations

import math

import numpy as np

import locodyn as ld
from locodyn.cosserat import Legendre, Rod
from locodyn.cosserat.grid import GVSGrid
from locodyn.cosserat.muscles import MuscleTorques, muscle_forces

LENGTH = 0.2
RADIUS = 2e-3
DENSITY = 1000.0
YOUNG = 3.7e8
VISCOSITY = 10.0
PERIOD = 1.0
WAVE_LENGTH = 1.0
AMPLITUDE = 0.05


def rft_coefficients(viscosity=VISCOSITY, length=LENGTH, radius=RADIUS):
    """(c_t, c_n) (N s/m²): Lighthill's resistive coefficients of a filament, q = 0.09 L."""
    log = math.log(2.0 * 0.09 * length / radius)
    return 2.0 * math.pi * viscosity / (log - 0.5), 4.0 * math.pi * viscosity / (log + 0.5)


def swimmer_case(degree=4, amplitude=AMPLITUDE):
    """(rod, muscles, drag) of the case."""
    rod = Rod(LENGTH, radius=RADIUS, density=DENSITY, young=YOUNG, poisson=0.5,
              modes={"bend_z": Legendre(degree)})
    muscles = MuscleTorques(PERIOD, WAVE_LENGTH, amplitude)
    drag = ld.forces.ResistiveForceTheory(*rft_coefficients())
    return rod, muscles, drag


def main(periods=4, dt=1e-2, degree=4, intervals=4, amplitude=AMPLITUDE, verbose=True):
    """Swim ``periods`` periods at step ``dt`` s with ``degree`` + 1 yaw modes.

    Returns a dict: ``t`` (N,) s, ``com`` (N, 3) the grid nodes' mean position (m),
    ``velocities`` (periods, 3) the mean velocity of each period (m/s), ``speed`` the last
    period's (m/s), ``speed_per_period`` that over L/T (body lengths per period), ``lateral``
    the largest lateral excursion of the tail (X = L) over the last period from its mean (m),
    ``drag_work`` (N,) J, ``power`` the mean dissipated power over the last period (W, ≥ 0),
    ``muscle_work`` (N,) J the muscles' work (the trapezoidal rule on their power −A_m·v at the
    steps, A_m their generalised force), ``energy`` (N,) kinetic + elastic (J), ``reynolds``,
    ``sperm_number``, ``inertial_time`` (s), ``wall_s``, ``stats``.
    """
    import time

    rod, muscles, drag = swimmer_case(degree, amplitude)
    t0 = time.perf_counter()
    traj = ld.cosserat.simulate(rod, periods * PERIOD, dt, gravity=(0.0, 0.0, 0.0), clamp=None,
                                muscles=muscles, drag=drag, intervals=intervals)
    wall = time.perf_counter() - t0
    com = traj.p.mean(axis=1)
    per = int(round(PERIOD / dt))
    v = np.array([(com[(k + 1) * per] - com[k * per]) / PERIOD for k in range(periods)])
    tail = traj.p[-per - 1:, -1, 1]
    W = traj.energy["drag_work"]
    power = -(W[-1] - W[-per - 1]) / PERIOD
    # the muscles' power −A_m·v (A_m on the internal-force side of the equations, as K q)
    grid = GVSGrid(rod, intervals, base="free")
    A_m = muscle_forces(grid, (muscles,), traj.t)
    P_m = -np.einsum("ti,ti->t", A_m, np.c_[traj.head_twist, traj.qdot])
    W_m = np.r_[0.0, np.cumsum(0.5 * np.diff(traj.t) * (P_m[1:] + P_m[:-1]))]
    c_t, c_n = drag.c_t, drag.c_n
    EI = YOUNG * math.pi * RADIUS**4 / 4.0
    out = {"t": traj.t, "com": com, "velocities": v, "speed": float(v[-1, 0]),
           "speed_per_period": float(v[-1, 0] * PERIOD / LENGTH),
           "lateral": float(np.abs(tail - tail.mean()).max()), "drag_work": W,
           "power": float(power), "muscle_work": W_m,
           "energy": traj.energy["kinetic"] + traj.energy["elastic"],
           "reynolds": DENSITY * (LENGTH / PERIOD) * 2.0 * RADIUS / VISCOSITY,
           "sperm_number": LENGTH * (c_n * 2.0 * math.pi / PERIOD / EI) ** 0.25,
           "inertial_time": DENSITY * math.pi * RADIUS**2 / c_n,
           "wall_s": wall, "stats": traj.stats}
    if verbose:
        print(f"c_t = {c_t:.2f}, c_n = {c_n:.2f} N s/m²; Re = {out['reynolds']:.3f}, sperm number "
              f"{out['sperm_number']:.2f}, ρA/c_n = {out['inertial_time'] * 1e3:.2f} ms")
        for k, vk in enumerate(v):
            print(f"period {k + 1}: mean velocity ({vk[0] * 1e3:+.4f}, {vk[1] * 1e3:+.4f}) mm/s")
        print(f"swims {out['speed_per_period'] * 1e3:.3f}e-3 body lengths per period towards +x "
              f"(against the wave), tail excursion {out['lateral'] * 1e3:.2f} mm, dissipated "
              f"power {out['power'] * 1e3:.4f} mW; {wall:.1f} s wall")
        E = out["energy"]
        print(f"energy balance: E − E(0) − muscle work − drag work = "
              f"{np.abs(E - E[0] - W_m - W).max():.2e} J (muscle work {W_m[-1] * 1e3:.3f} mJ, "
              f"drag work {W[-1] * 1e3:.3f} mJ)")
    return out


if __name__ == "__main__":
    main()
