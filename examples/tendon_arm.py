"""A tendon-driven soft arm: three cables pulled in turn steer its tip around (GVS + Renda).

A soft arm (0.5 m, radius 2 cm, E = 1 MPa, neutrally buoyant: no net gravity) is clamped at its
base and carries three tendons at 1.5 cm from its axis, 120° apart, anchored at the tip. Each is
pulled in turn by a smooth tension pulse (0 → T_max → 0); a tendon's tension bends the arm
towards its side, Renda's cable stress Λ_a = T (t_c, d × t_c). The tip path is a three-lobed
curve around the axis. Finally the first tendon is held at T_max long enough for the
Kelvin–Voigt viscosity to let the arm settle on the static shape, which for a tendon alone is the
constant-curvature arc κ = T d/EI, shortened by Γ_x = 1 − T/EA (the stress is constant).

Run ``python examples/tendon_arm.py``; ``main()`` returns the numbers it prints.
"""

from __future__ import annotations

import math

import numpy as np

from locodyn.cosserat import COMPONENTS, Legendre, Rod
from locodyn.cosserat.actuation import Tendon
from locodyn.cosserat.dynamics import simulate_soft
from locodyn.cosserat.statics import equilibrium

LENGTH, RADIUS, YOUNG, OFFSET = 0.5, 0.02, 1e6, 0.015
AZIMUTHS = np.radians([90.0, 210.0, 330.0])  # tendon positions in the section's (y, z) plane


def smooth_pulse(t, start, rise, hold):
    """0 before ``start``, a C¹ rise over ``rise`` s to 1, ``hold`` s at 1, a C¹ fall back to 0."""
    def s(x):
        x = min(max(x, 0.0), 1.0)
        return x * x * (3.0 - 2.0 * x)
    return s((t - start) / rise) * (1.0 - s((t - start - rise - hold) / rise))


def tendons(t_max, pulse, rise, hold_last):
    """The three tendons: tendon i pulsed from t = i·pulse; tendon 0 pulled again at the end and
    held ``hold_last`` s."""
    hold = pulse - 2.0 * rise
    out = []
    for i, a in enumerate(AZIMUTHS):
        d = (OFFSET * math.cos(a), OFFSET * math.sin(a))

        def tension(t, i=i):
            T = smooth_pulse(t, i * pulse, rise, hold)
            if i == 0:
                T += smooth_pulse(t, 3 * pulse, rise, hold_last + 10.0)
            return t_max * T
        out.append(Tendon(d, tension))
    return out


def main(t_max=5.0, pulse=2.0, rise=0.5, hold_last=3.0, dt=5e-3, plot=False, verbose=True):
    """Pulse the tendons in turn, then hold tendon 0. Returns a dict: ``t`` (N,), ``tip`` (N, 3)
    (m), ``phases`` the three times (s) of peak tension of each tendon, ``tip_at_peaks`` (3, 3),
    ``final_tip`` (3,), ``arc_tip`` (3,) the analytic arc's tip under tendon 0 alone,
    ``static_tip`` (3,) ``equilibrium``'s, ``energy`` (N,) kinetic + elastic (J)."""
    rod = Rod(LENGTH, radius=RADIUS, density=1000.0, young=YOUNG, poisson=0.5, viscosity=1e5,
              modes={name: Legendre(2) for name in COMPONENTS})
    cables = tendons(t_max, pulse, rise, hold_last)
    duration = 3 * pulse + rise + hold_last
    traj = simulate_soft(rod, duration, dt, gravity=(0.0, 0.0, 0.0), actuators=cables)
    tip = traj.tip_position
    peaks = np.array([i * pulse + 0.5 * pulse for i in range(3)])
    at_peaks = np.array([tip[int(round(tp / dt))] for tp in peaks])
    # the analytic arc of tendon 0 alone: K = T d/EI about the axis ⟂ d, Γ_x = 1 − T/EA
    A, I = math.pi * RADIUS**2, math.pi * RADIUS**4 / 4.0
    kappa, stretch = t_max * OFFSET / (YOUNG * I), 1.0 - t_max / (YOUNG * A)
    direction = np.array([0.0, math.cos(AZIMUTHS[0]), math.sin(AZIMUTHS[0])])
    theta = kappa * LENGTH
    arc_tip = stretch / kappa * (np.array([math.sin(theta), 0.0, 0.0])
                                 + (1.0 - math.cos(theta)) * direction)
    static = equilibrium(rod, actuators=[Tendon(cables[0].offset[1:], t_max)])
    energy = traj.energy["kinetic"] + traj.energy["elastic"]
    out = {"t": traj.t, "tip": tip, "phases": peaks, "tip_at_peaks": at_peaks,
           "final_tip": tip[-1], "arc_tip": arc_tip, "static_tip": static.tip_position,
           "energy": energy, "tendon_energy": traj.energy["tendon"]}
    if verbose:
        for i, (tp, p) in enumerate(zip(peaks, at_peaks)):
            az = math.degrees(math.atan2(p[2], p[1]))
            print(f"tendon {i} (at {math.degrees(AZIMUTHS[i]):.0f}°) peak at t = {tp:.2f} s: "
                  f"tip {np.round(p, 4)} m, towards {az:.1f}°")
        print(f"tendon 0 held at {t_max:g} N: final tip {np.round(tip[-1], 5)} m, analytic arc "
              f"{np.round(arc_tip, 5)} m (difference {np.linalg.norm(tip[-1] - arc_tip):.2e} m)")
    if plot:
        import matplotlib.pyplot as plt

        plt.plot(tip[:, 1], tip[:, 2])
        plt.plot(at_peaks[:, 1], at_peaks[:, 2], "o")
        plt.gca().set_aspect("equal")
        plt.xlabel("tip y (m)")
        plt.ylabel("tip z (m)")
        plt.title("tip path seen along the arm's axis")
        plt.show()
    return out


if __name__ == "__main__":
    main(plot=True)
