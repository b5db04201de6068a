"""An inchworm (looper caterpillar) walking by pitch bending with an alternating anchorage.

The caterpillar is a Cosserat rod whose pitch curvature is imposed as an arch
K_y(X, t) = −κ cos(2πX/L) · (1 − cos 2πft)/2 (``StandingWave``): straight at t = 0, a symmetric
Ω-shaped arch at t = T/2 (the ends stay level and tangent to the ground, since ∫₀^L cos = 0),
straight again at t = T. During the first half period the head's prolegs hold (``Alternating``:
head anchored) and the arching pulls the tail forward; during the second half the tail holds and
the straightening pushes the head forward.

Analytic step: the arch's tangent angle is β(X) = −a sin(2πX/L), a = κL/(2π), so its chord is
∫₀^L cos β dX = L J₀(a) (J₀ the Bessel function) and each cycle moves the whole body by
L (1 − J₀(a)) head-first, with no net rotation or lift.

Run ``python examples/inchworm.py`` to print the step per cycle against the formula; ``main()``
returns the numbers it prints.
"""

from __future__ import annotations

import math

import numpy as np

from locodyn.cosserat.anchorage import Alternating
from locodyn.cosserat.gaits import StandingWave
from locodyn.cosserat.loads import Gravity
from locodyn.cosserat.locomotion import simulate_imposed
from locodyn.cosserat.rod import Rod


def walk(length=0.04, radius=0.0015, arch=1.2, frequency=0.5, intervals=32, cycles=2,
         steps_per_cycle=64):
    """Simulate ``cycles`` periods; ``arch`` is a = κL/(2π) (rad), the arch's largest tangent
    angle (below J₀'s first zero 2.405, where the chord would vanish and the body cross
    itself). Returns (rod, trajectory)."""
    rod = Rod(length, radius=radius, density=1050.0, young=1e5, poisson=0.45,
              modes={"bend_y": 0})
    kappa = 2.0 * math.pi * arch / length
    # K_y = −(κ/2) cos(2πX/L) (1 + sin(2πft − π/2))
    gait = StandingWave("bend_y", lambda X: -0.5 * kappa * np.cos(2.0 * math.pi * X / length),
                        frequency, phase=-0.5 * math.pi, mean=1.0)
    period = 1.0 / frequency
    tr = simulate_imposed(rod, gait, cycles * period, period / steps_per_cycle,
                          environment=[Gravity((0.0, 0.0, -9.81))],
                          anchorages=Alternating(0.0, length, period), intervals=intervals)
    return rod, tr


def predicted_step(length, arch):
    """L (1 − J₀(a)) (m), J₀ by its power series (converged to round-off for a ≤ 5)."""
    j0 = sum((-1) ** k * (arch / 2.0) ** (2 * k) / math.factorial(k) ** 2 for k in range(40))
    return length * (1.0 - j0)


def main(length=0.04, arch=1.2, cycles=2, **kw):
    rod, tr = walk(length=length, arch=arch, cycles=cycles, **kw)
    step = -(tr.head_p[-1, 0] - tr.head_p[0, 0]) / cycles
    expected = predicted_step(length, arch)
    half = int(np.argmin(np.abs(tr.t - 0.5 * tr.t[-1] / cycles)))
    out = {"step_per_cycle": step, "predicted": expected,
           "lift": float(np.max(np.abs(tr.head_p[:, 2]))),
           "tip_rotation": float(np.max(np.abs(tr.R[-1, -1] - np.eye(3)))),
           "arch_height": float(np.max(tr.p[half, :, 2])),
           "weight": rod.mass() * 9.81}
    print(f"inchworm: {step * 1e3:.4f} mm per cycle head-first (analytic L(1 − J₀(a)) = "
          f"{expected * 1e3:.4f} mm), arch height {out['arch_height'] * 1e3:.2f} mm")
    return out


if __name__ == "__main__":
    main()
