"""The falling cat: turning over in void with zero angular momentum.

The two-body cat (``locodyn.load("cat")``: front and rear halves joined by a universal waist,
'bend' about y then 'turn' about z) starts upside down (its back, the body z axis, pointing
down) and at zero momentum. Its waist runs the closed loop bend = a (1 − cos 2πt),
turn = a sin 2πt: it starts and ends straight, and the waist never leaves [0, 2a] × [−a, a].
Each cycle rolls the body by the geometric phase of the loop; the amplitude a is chosen with
``geometric_phase`` (the kinematic connection) so that ``cycles`` cycles make half a turn, then
the full dynamics is simulated to check it: the cat ends upright, its momentum still zero.

Run ``python examples/falling_cat.py``; ``main()`` returns the numbers it prints.
"""

from __future__ import annotations

import numpy as np

import locodyn as ld
import locodyn.gaits as gaits


def waist_loop(a, frequency=1.0):
    """bend = a − a cos(2π f t), turn = a sin(2π f t) (rad): a circle through the straight pose."""
    return gaits.sinusoid([a, a], frequency, [-np.pi / 2, 0.0], offset=[a, 0.0])


def roll_per_cycle(cat, a, steps=400):
    """Angle (rad) of the front half's net rotation after one cycle (geometric phase)."""
    return float(np.linalg.norm(ld.geometric_phase(cat, waist_loop(a), steps=steps).twist[3:]))


def plan_amplitude(cat, target, lo=0.05, hi=np.pi / 4, iterations=40):
    """Bisection on a ∈ [lo, hi] (rad) for a roll of ``target`` rad per cycle."""
    if roll_per_cycle(cat, hi) < target:
        raise ValueError(f"a roll of {target:.3f} rad per cycle needs more than a = {hi:.3f} rad; use more cycles")
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if roll_per_cycle(cat, mid) < target else (lo, mid)
    return 0.5 * (lo + hi)


def main(cycles=4, dt=0.0025, plot=False, verbose=True):
    """Plan the waist loop for half a turn in ``cycles`` cycles (1 s each), simulate it.

    Returns a dict: ``amplitude`` a (rad); ``roll_per_cycle`` (rad, geometric phase);
    ``up_start``, ``up_end``: the world z component of the front half's body z axis (its back):
    −1 upside down, +1 upright; ``turned`` the angle (rad) between the initial and final
    attitude of the front half; ``prediction_error`` max |g_sim(T) − g0 g_phase^cycles|;
    ``momentum_drift`` max |h_G| over the run (N s, N m s) and ``momentum_scale`` the momentum
    of the waist motion with the front half held.
    """
    cat = ld.load("cat", gravity=(0.0, 0.0, 0.0))
    a = plan_amplitude(cat, np.pi / cycles)
    loop = waist_loop(a)
    phase = ld.geometric_phase(cat, loop)
    # upside down: rotated by π about the world x axis; zero momentum: η = −𝒜(r) ṙ
    q0 = cat.neutral()
    q0[3:7] = (0.0, 1.0, 0.0, 0.0)
    r0, rd0, _ = loop(0.0)
    q0[7:] = r0
    v0 = np.concatenate([-ld.mechanical_connection(cat, r0) @ rd0, rd0])
    traj = ld.simulate(cat, q0, v0, duration=float(cycles), dt=dt, gait=loop)
    H0 = ld.frame_pose(cat, traj.q[0], "front")
    H1 = ld.frame_pose(cat, traj.q[-1], "front")
    predicted = H0 @ np.linalg.matrix_power(phase.displacement, cycles)
    h = ld.centroidal_momentum(cat, traj.q, traj.v)
    held = traj.v.copy()
    held[:, :6] = 0.0
    R = H0[:3, :3].T @ H1[:3, :3]
    out = {
        "amplitude": a,
        "roll_per_cycle": float(np.linalg.norm(phase.twist[3:])),
        "up_start": float(H0[2, 2]),
        "up_end": float(H1[2, 2]),
        "turned": float(np.arccos(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0))),
        "prediction_error": float(np.max(np.abs(H1 - predicted))),
        "momentum_drift": float(np.max(np.abs(h))),
        "momentum_scale": float(np.max(np.abs(ld.centroidal_momentum(cat, traj.q, held)))),
    }
    if verbose:
        print(f"waist loop amplitude a = {a:.4f} rad ({np.degrees(a):.2f} deg): the front half rolls "
              f"{np.degrees(out['roll_per_cycle']):.2f} deg per cycle (geometric phase, "
              f"axis {np.round(phase.twist[3:] / out['roll_per_cycle'], 3)})")
        print(f"after {cycles} cycles: turned by {np.degrees(out['turned']):.2f} deg; body z axis "
              f"from {out['up_start']:+.4f} to {out['up_end']:+.4f} along the world z axis")
        print(f"simulation vs geometric phase: {out['prediction_error']:.2e}; momentum drift "
              f"{out['momentum_drift']:.2e} (waist momentum {out['momentum_scale']:.2e})")
    if plot:
        import matplotlib.pyplot as plt

        up = [ld.frame_pose(cat, q, "front")[2, 2] for q in traj.q]
        plt.plot(traj.t, up)
        plt.xlabel("t (s)")
        plt.ylabel("front body z · world z")
        plt.show()
    return out


if __name__ == "__main__":
    main()
