"""A 3D snake rolling in void: rotation about its own axis at zero momentum.

The snake (``locodyn.load("snake3d", gravity=(0, 0, 0))``: a chain of cylinders along x whose
joints turn alternately about yaw (z) and pitch (y)) runs the rolling gait: every yaw joint
a sin(2π f t), every pitch joint a cos(2π f t), 90° out of phase and in phase along the body.
The body bends into an arc whose plane turns about the body axis; with no external force the
total angular momentum stays zero, so the body counter-rotates, and after each cycle it has
rolled about its axis by a net angle — the geometric phase of the loop in shape space.

Run ``python examples/snake_rolling_void.py``; ``main()`` returns the numbers it prints.
"""

from __future__ import annotations

import numpy as np

import locodyn as ld
import locodyn.gaits as gaits


def rolling_gait(snake, amplitude, frequency):
    """yaw joints: a sin(2π f t); pitch joints: a cos(2π f t) (rad), in model joint order."""
    phases = [np.pi / 2 if abs(snake.axes[i + 1][1]) > 0.5 else 0.0 for i in range(snake.nv - 6)]
    return gaits.sinusoid(amplitude, frequency, phases, joint_names=snake.joint_names)


def signed_angle(R, axis):
    """The angle (rad, in (−π, π]) of a rotation R (3, 3) about the unit ``axis`` (3,), for R a
    rotation about that axis: sin θ = ½ vee(R − Rᵀ) · axis, cos θ = (tr R − 1) / 2."""
    s = 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]) @ axis
    return float(np.arctan2(s, 0.5 * (np.trace(R) - 1.0)))


def main(n_links=10, amplitude=0.3, frequency=1.0, cycles=3, dt=0.0025, plot=False, verbose=True):
    """Simulate ``cycles`` cycles of the rolling gait from zero momentum.

    The body axis is the chord from the tail tip to the head tip at the start of a cycle (in
    the head frame); by symmetry the net displacement of a cycle is a rotation about it, through
    the centre of mass.

    Returns a dict: ``roll_per_cycle`` (rad) the net rotation per cycle about the body axis
    (geometric phase; right-hand rule about the tail-to-head direction); ``axis_alignment``
    |cos| of the angle between the rotation axis and the body axis; ``com_shift`` (m) how far
    the displacement moves the centre of mass; ``simulated_rolls`` (cycles,) the simulated
    accumulated roll after each cycle (rad); ``prediction_error`` max |g_sim(kT) − g_phase^k|;
    ``momentum_drift`` max |h_G| (N s, N m s) over the run and ``momentum_scale`` the momentum of
    the joint motion with the head held.
    """
    snake = ld.load("snake3d", n_links=n_links, gravity=(0.0, 0.0, 0.0))
    gait = rolling_gait(snake, amplitude, frequency)
    phase = ld.geometric_phase(snake, gait)
    q0 = snake.neutral()
    r0, rd0, _ = gait(0.0)
    q0[7:] = r0
    # body axis (tail tip → head tip, head at the base origin) and CoM, in the head frame
    tail = ld.frame_pose(snake, q0, "tail")[:3, 3]
    axis = -tail / np.linalg.norm(tail)
    com = ld.center_of_mass(snake, q0)
    G = phase.displacement
    w = phase.twist[3:]
    v0 = np.concatenate([-ld.mechanical_connection(snake, r0) @ rd0, rd0])
    period = 1.0 / frequency
    traj = ld.simulate(snake, q0, v0, duration=cycles * period, dt=dt, gait=gait)
    per_cycle = int(round(period / dt))
    rolls, error = [], 0.0
    for k in range(1, cycles + 1):
        H = ld.frame_pose(snake, traj.q[k * per_cycle], "head")
        rolls.append(signed_angle(H[:3, :3], axis))
        error = max(error, float(np.max(np.abs(H - np.linalg.matrix_power(G, k)))))
    h = ld.centroidal_momentum(snake, traj.q, traj.v)
    held = traj.v.copy()
    held[:, :6] = 0.0
    out = {
        "roll_per_cycle": float(w @ axis),
        "axis_alignment": float(abs(w @ axis) / np.linalg.norm(w)),
        "com_shift": float(np.linalg.norm(G[:3, :3] @ com + G[:3, 3] - com)),
        "simulated_rolls": np.unwrap(np.array(rolls)),
        "prediction_error": error,
        "momentum_drift": float(np.max(np.abs(h))),
        "momentum_scale": float(np.max(np.abs(ld.centroidal_momentum(snake, traj.q, held)))),
    }
    if verbose:
        print(f"snake of {n_links} links, rolling gait a = {amplitude} rad at {frequency} Hz, in void")
        print(f"net rotation about the body axis: {np.degrees(out['roll_per_cycle']):.3f} deg per cycle "
              f"(geometric phase; |cos| to the axis {out['axis_alignment']:.12f}, "
              f"centre of mass moved by {out['com_shift']:.1e} m)")
        print("simulated roll after each cycle (deg):", np.array2string(np.degrees(out["simulated_rolls"]),
                                                                      precision=3))
        print(f"simulation vs geometric phase: {error:.2e}; momentum drift {out['momentum_drift']:.2e} "
              f"(joint momentum {out['momentum_scale']:.2e})")
    if plot:
        import matplotlib.pyplot as plt

        # the rotation of the head projected on the body axis (a pure roll at the cycle ends only)
        roll = np.unwrap([signed_angle(ld.frame_pose(snake, q, "head")[:3, :3], axis) for q in traj.q])
        plt.plot(traj.t, np.degrees(roll))
        plt.xlabel("t (s)")
        plt.ylabel("head rotation about the body axis (deg)")
        plt.show()
    return out


if __name__ == "__main__":
    main()
