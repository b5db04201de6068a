"""A soft cantilever sagging and oscillating under its own weight (Geometric Variable Strain).

A silicone-like rod (1 m, radius 2.5 cm, ρ = 1000 kg/m³, E = 10 MPa, ν = 0.5, a Kelvin–Voigt
viscosity μ = 0.3 MPa s: damping ratio ≈ 3μω₁/2E ≈ 0.2) is clamped horizontally at X = 0 and
released from straight: its weight (w L³/EI = 6.3) makes it swing down far beyond the
small-deflection regime, overshoot its static sag and oscillate about it while the viscosity
damps the motion. ``locodyn.cosserat.equilibrium`` gives the static shape it settles to;
``simulate_soft`` integrates the GVS dynamics (15 coordinates: stretch, shear and bending on
Legendre polynomials) by the implicit generalised-α method at dt = 2 ms, 100 times the step
PyElastica's explicit scheme takes on a 50-element rod of this material (2e-5 s).

Run ``python examples/soft_cantilever.py``; ``main()`` returns the numbers it prints.
"""

from __future__ import annotations

import numpy as np

from locodyn.cosserat import Legendre, Rod
from locodyn.cosserat.dynamics import simulate_soft
from locodyn.cosserat.grid import GVSGrid
from locodyn.cosserat.statics import equilibrium


def make_rod(viscosity=3e5, bending=6):
    """The soft rod: stretch and shear_z on Legendre(3), bend_y on Legendre(``bending``)."""
    return Rod(1.0, radius=0.025, density=1000.0, young=1e7, poisson=0.5, viscosity=viscosity,
               modes={"stretch": Legendre(3), "shear_z": Legendre(3),
                      "bend_y": Legendre(bending)})


def static_energy(rod, q, gravity):
    """½ qᵀKq + V_g(q) (J) on the grid ``simulate_soft`` uses (8 intervals)."""
    grid = GVSGrid(rod, 8)
    V = grid.evaluate(q, np.zeros(grid.n), np.asarray(gravity, float), np.zeros(6), np.zeros(6))[3]
    return float(0.5 * q @ grid.K @ q + V)


def main(duration=4.0, dt=2e-3, viscosity=3e5, plot=False, verbose=True):
    """Release the cantilever from straight, simulate ``duration`` s at step ``dt`` s.

    Returns a dict: ``t`` (N,) s, ``tip`` (N, 3) m, ``static_tip`` (3,) the equilibrium tip,
    ``energy`` (N,) total mechanical energy (J), ``lowest`` the lowest tip height (m),
    ``first_period`` the time between the first two tip minima (s), ``final_offset`` the
    distance of the last tip from the static tip (m), ``static_energy`` the total potential
    ½ qᵀKq + V_g of the static shape (J, the minimum E(t) tends to), ``steps`` and
    ``iterations``.
    """
    rod = make_rod(viscosity)
    gravity = (0.0, 0.0, -9.81)
    static = equilibrium(rod, gravity=gravity)
    traj = simulate_soft(rod, duration, dt, gravity=gravity)
    tip = traj.tip_position
    energy = traj.energy["kinetic"] + traj.energy["elastic"] + traj.energy["gravity"]
    z = tip[:, 2]
    minima = np.flatnonzero((z[1:-1] < z[:-2]) & (z[1:-1] <= z[2:])) + 1
    out = {
        "t": traj.t, "tip": tip, "static_tip": static.tip_position, "energy": energy,
        "lowest": float(z.min()),
        "first_period": float(traj.t[minima[1]] - traj.t[minima[0]]) if len(minima) > 1 else None,
        "final_offset": float(np.linalg.norm(tip[-1] - static.tip_position)),
        "static_energy": static_energy(rod, static.q, gravity),
        "steps": traj.stats["steps"], "iterations": traj.stats["newton_iterations"],
    }
    if verbose:
        s = static.tip_position
        print(f"static sag: tip at x = {s[0]:.4f} m, z = {s[2]:.4f} m "
              f"({static.iterations} Newton iterations)")
        print(f"released from straight: lowest tip z = {out['lowest']:.4f} m (overshoot "
              f"{s[2] - out['lowest']:.4f} m), period of the swing ≈ {out['first_period']:.3f} s")
        print(f"after {duration:g} s: tip {np.round(tip[-1], 4)} m, {out['final_offset']:.2e} m "
              f"from the static tip; energy {energy[0]:.3f} -> {energy[-1]:.3f} J")
        print(f"{out['steps']} steps of {dt * 1e3:g} ms, {out['iterations']} Newton iterations")
    if plot:
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(1, 2, figsize=(10, 4))
        for i in range(0, len(traj.t), max(1, len(traj.t) // 12)):
            ax[0].plot(traj.p[i, :, 0], traj.p[i, :, 2], color="0.6", lw=0.8)
        ax[0].plot(static.positions[:, 0], static.positions[:, 2], "k", lw=2, label="static")
        ax[0].set_aspect("equal")
        ax[0].set_xlabel("x (m)")
        ax[0].set_ylabel("z (m)")
        ax[0].legend()
        ax[1].plot(traj.t, z, label="tip z")
        ax[1].axhline(s[2], color="k", ls="--", label="static")
        ax[1].set_xlabel("t (s)")
        ax[1].legend()
        plt.show()
    return out


if __name__ == "__main__":
    main(plot=True)
