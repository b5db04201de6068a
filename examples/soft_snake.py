"""A soft continuum snake crawling on an anisotropic ground, driven by muscle torques (GVS).

PyElastica's continuum-snake case (``examples/ContinuumSnakeCase``, Gazzola et al. 2018; Zhang
et al. 2021) on locodyn's free soft rod: a rod of L = 0.35 m, r = 0.011 L, ρ = 1000 kg/m³,
E = 1 MPa, G = E/1.5, lying on the plane z = 0 under gravity, with PyElastica's muscle law (a
travelling wave of yaw couple τ = A(s) sin(2π(t/T − s/λ)), T = 2 s, λ = 1 body length, its B-spline
amplitude β = (3.4, 3.3, 4.2, 2.6, 3.6, 3.5) mN m, ramped up over one period) and its
anisotropic kinetic friction (μ_f = L/(T² g Fr), Fr = 0.1; μ_b = 1.5 μ_f, μ_l = 2 μ_f) plus its
velocity damping ν = 2e-3 1/s. The rod's yaw curvature is its only strain (``bend_z`` on
Legendre polynomials), its head (X = 0) is free on SE(3) and the ground is a stiff penalty
(k = 2000 N/m², critically damped). The wave runs from X = L towards X = 0 and the snake crawls
towards +x, its X = L end first (PyElastica's "head").

Run ``python examples/soft_snake.py``; ``main()`` returns the numbers it prints. The benchmark
(``benchmarks/cosserat.py``) runs PyElastica on the same case.
"""

from __future__ import annotations

import math

import numpy as np

from locodyn.cosserat import Legendre, Rod
from locodyn.cosserat.contact import AnisotropicGround
from locodyn.cosserat.dynamics import simulate_soft
from locodyn.cosserat.muscles import MuscleTorques

GRAVITY = 9.80665
LENGTH = 0.35
RADIUS = 0.011 * LENGTH
DENSITY = 1000.0
YOUNG = 1e6
PERIOD = 2.0
WAVE_LENGTH = 1.0
B_COEFF = (3.4e-3, 3.3e-3, 4.2e-3, 2.6e-3, 3.6e-3, 3.5e-3)
FROUDE = 0.1
DAMPING = 2e-3
GROUND_STIFFNESS = 2e3


def snake_case(degree=6, slip_tol=1e-4, stiffness=GROUND_STIFFNESS):
    """(rod, muscles, ground, head) of the case: the head pose (R, p) rests at the penalty
    equilibrium height r − ρAg/k."""
    rod = Rod(LENGTH, radius=RADIUS, density=DENSITY, young=YOUNG, shear=YOUNG / 1.5,
              modes={"bend_z": Legendre(degree)})
    line = DENSITY * math.pi * RADIUS**2
    mu = LENGTH / (PERIOD**2 * GRAVITY * FROUDE)
    ground = AnisotropicGround(stiffness, 2.0 * math.sqrt(stiffness * line), mu_forward=mu,
                           mu_backward=1.5 * mu, mu_lateral=2.0 * mu, slip_tol=slip_tol,
                           velocity_damping=DAMPING)
    muscles = MuscleTorques(PERIOD, WAVE_LENGTH, b_coeff=B_COEFF)
    head = (np.eye(3), np.array([0.0, 0.0, RADIUS - line * GRAVITY / stiffness]))
    return rod, muscles, ground, head


def centre_of_mass(traj):
    """(N, 3) the centre of mass of the sections (uniform rod: their quadrature mean) (m)."""
    # the grid's mass quadrature: nodes 3i+1, 3i+2 (the Gauss points) weigh H/2
    X = traj.X
    S = X.shape[0] - 1
    weights = np.zeros(S + 1)
    H = X[3] - X[0]
    weights[1:-1:3] = 0.5 * H
    weights[2:-1:3] = 0.5 * H
    return np.einsum("k,tki->ti", weights, traj.p) / weights.sum()


def period_velocities(t, com, period=PERIOD):
    """(periods, 3) the centre of mass's mean velocity over each whole period (m/s)."""
    out = []
    for k in range(int(round(t[-1] / period))):
        i0 = int(np.argmin(np.abs(t - k * period)))
        i1 = int(np.argmin(np.abs(t - (k + 1) * period)))
        out.append((com[i1] - com[i0]) / (t[i1] - t[i0]))
    return np.array(out)


def main(periods=4, dt=5e-3, degree=6, intervals=8, slip_tol=1e-4, verbose=True):
    """Crawl ``periods`` periods at step ``dt`` s with ``degree`` + 1 yaw modes.

    Returns a dict: ``t`` (N,) s, ``com`` (N, 3) m, ``velocities`` (periods, 3) the mean
    velocity of each period (m/s), ``forward`` the last period's mean forward speed (m/s),
    ``lateral`` its lateral drift (m/s), ``tilt`` the largest tilt of a section's z axis from
    the vertical (rad), ``lowest``/``highest`` section heights (m), ``wall_s``, ``stats``.
    """
    import time

    rod, muscles, ground, head = snake_case(degree, slip_tol)
    every = max(1, int(round(0.02 / dt)))
    t0 = time.perf_counter()
    traj = simulate_soft(rod, periods * PERIOD, dt, gravity=(0.0, 0.0, -GRAVITY), clamp=None,
                         head=head, muscles=muscles, ground=ground, intervals=intervals,
                         rho_inf=0.5, output_every=every)
    wall = time.perf_counter() - t0
    com = centre_of_mass(traj)
    v = period_velocities(traj.t, com)
    tilt = float(np.arccos(np.clip(traj.R[:, :, 2, 2], -1.0, 1.0)).max())
    out = {"t": traj.t, "com": com, "velocities": v, "forward": float(v[-1, 0]),
           "lateral": float(v[-1, 1]), "tilt": tilt, "lowest": float(traj.p[:, :, 2].min()),
           "highest": float(traj.p[:, :, 2].max()), "wall_s": wall, "stats": traj.stats}
    if verbose:
        for k, vk in enumerate(v):
            print(f"period {k + 1}: mean velocity ({vk[0] * 1e3:+.3f}, {vk[1] * 1e3:+.3f}) mm/s")
        print(f"sections' tilt ≤ {tilt:.1e} rad, heights in [{out['lowest'] * 1e3:.3f}, "
              f"{out['highest'] * 1e3:.3f}] mm; {wall:.1f} s wall, "
              f"{traj.stats['newton_iterations'] / traj.stats['steps']:.1f} Newton it/step")
    return out


if __name__ == "__main__":
    main()
