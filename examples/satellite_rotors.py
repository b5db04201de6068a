"""Reorient a satellite in void by cycling two of its reaction wheels.

The satellite (``locodyn.load("satellite")``: a box hub with three disc rotors about its x, y, z
axes) floats with zero momentum. Its rotors are axisymmetric, so the mechanical connection 𝒜 is
constant and turning one rotor by Δ turns the hub by exp(−𝒜 e_k Δ): back and forth, nothing is
gained (scallop theorem). Turning rotor x, then y, then x back, then y back is a closed loop in
shape space, and because rotations do not commute the hub ends rotated by
e^{ξx Δ} e^{ξy Δ} e^{−ξx Δ} e^{−ξy Δ}, ξ = −𝒜 e_k (a commutator: second order in Δ).

Run ``python examples/satellite_rotors.py``; ``main()`` returns the numbers it prints.
"""

from __future__ import annotations

import numpy as np

import locodyn as ld
import locodyn.gaits as gaits


def four_stroke(delta, stroke=1.0, cycles=1):
    """Rotor x by +Δ, y by +Δ, x by −Δ, y by −Δ (rad), each stroke a C² ramp of ``stroke`` s."""
    strokes = []
    for c in range(cycles):
        for k, (joint, sign) in enumerate(((0, 1.0), (1, 1.0), (0, -1.0), (1, -1.0))):
            step = np.zeros(3)
            step[joint] = sign * delta
            strokes.append(gaits.ramp(gaits.constant(step), stroke, start=(4 * c + k) * stroke))
    return gaits.sum_of(strokes)


def rotation_angle(R):
    """The angle (rad) of a rotation matrix R (3, 3)."""
    return float(np.arccos(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)))


def main(delta=4.0 * np.pi, stroke=1.0, cycles=3, dt=0.01, plot=False, verbose=True):
    """Cycle the rotors ``cycles`` times (Δ rad per stroke) and compare the simulated hub
    attitude with the geometric phase of one cycle.

    Returns a dict: ``connection`` (6, 3) 𝒜; ``angle_per_cycle`` (rad) predicted by
    ``geometric_phase``; ``angles`` (cycles,) simulated hub rotation after each cycle (rad);
    ``prediction_error`` max |g_sim − g_phase^k| over the cycles; ``momentum_drift`` max |h_G|
    (N s, N m s) over the run, and ``momentum_scale`` the momentum of the rotors alone.
    """
    sat = ld.load("satellite", gravity=(0.0, 0.0, 0.0))
    A = ld.mechanical_connection(sat, np.zeros(3))
    phase = ld.geometric_phase(sat, four_stroke(delta, stroke), period=4.0 * stroke)
    # rotors at rest, hub at rest: zero momentum
    traj = ld.simulate(sat, sat.neutral(), np.zeros(sat.nv), duration=4.0 * stroke * cycles, dt=dt,
                    gait=four_stroke(delta, stroke, cycles))
    per_cycle = int(round(4.0 * stroke / dt))
    angles, error = [], 0.0
    for k in range(1, cycles + 1):
        H = ld.frame_pose(sat, traj.q[k * per_cycle], "hub")
        angles.append(rotation_angle(H[:3, :3]))
        error = max(error, float(np.max(np.abs(H - np.linalg.matrix_power(phase.displacement, k)))))
    h = ld.centroidal_momentum(sat, traj.q, traj.v)
    locked = traj.v.copy()
    locked[:, :6] = 0.0
    out = {
        "connection": A,
        "angle_per_cycle": rotation_angle(phase.displacement[:3, :3]),
        "angles": np.array(angles),
        "prediction_error": error,
        "momentum_drift": float(np.max(np.abs(h))),
        "momentum_scale": float(np.max(np.abs(ld.centroidal_momentum(sat, traj.q, locked)))),
    }
    if verbose:
        print("mechanical connection A (rows V, Omega; columns rotor_x, rotor_y, rotor_z):")
        print(np.array2string(A, precision=4, suppress_small=True))
        print(f"one rotor turned by {delta:.3f} rad turns the hub by "
              f"{np.degrees(np.linalg.norm(A[3:, 0]) * delta):.3f} deg, undone when it turns back")
        print(f"four-stroke cycle: net hub rotation {np.degrees(out['angle_per_cycle']):.4f} deg per cycle "
              f"(geometric phase, axis {np.round(phase.twist[3:] / np.linalg.norm(phase.twist[3:]), 3)})")
        for k, a in enumerate(angles, 1):
            print(f"  simulated after cycle {k}: {np.degrees(a):.4f} deg")
        print(f"simulation vs geometric phase: {error:.2e}; momentum drift {out['momentum_drift']:.2e} "
              f"(rotor momentum {out['momentum_scale']:.2e})")
    if plot:
        import matplotlib.pyplot as plt

        R = np.array([ld.frame_pose(sat, q, "hub")[:3, :3] for q in traj.q])
        plt.plot(traj.t, np.degrees([rotation_angle(Rk) for Rk in R]))
        plt.xlabel("t (s)")
        plt.ylabel("hub rotation (deg)")
        plt.show()
    return out


if __name__ == "__main__":
    main()
