"""A slender eel swimming by a travelling curvature wave, with Lighthill's reactive tail force.

The eel is a neutrally buoyant Cosserat rod of elliptic section, taller than wide (semi-axes a
along y, b along z), whose yaw curvature K_z(X, t) = A(X) sin(2π(X/λ − f t)) is imposed with an
amplitude growing towards the tail, A(X) = A₀ (0.2 + 0.8 X/L) (anguilliform swimming), started
by a one-period ``Ramp``. The water acts through strip-theory added mass (``AddedMass``: ρπb²
across y — part of the inertia, never a lagged force), Lighthill's reactive force of the slice
of fluid leaving the caudal section (``LighthillTail``, the thrust) and a quadratic strip drag
(``QuadraticDrag``). The eel swims head-first, against its wave.

Run ``python examples/slender_eel.py`` to print the mean speed; ``main()`` returns it.
"""

from __future__ import annotations

import numpy as np

from locodyn.cosserat.gaits import Ramp, TravellingWave
from locodyn.cosserat.loads import AddedMass, LighthillTail, QuadraticDrag
from locodyn.cosserat.locomotion import simulate_imposed
from locodyn.cosserat.rod import Rod
from locodyn.cosserat.sections import Elliptic

WATER = 1000.0


def swim(length=0.5, a=0.01, b=0.025, amplitude=8.0, wavelength=0.4, frequency=1.0,
         cycles=2, dt=0.01, intervals=16, lighthill=True, drag=(0.5, 0.01)):
    """Ramp for one period, then ``cycles`` periods; returns (rod, trajectory). ``drag``:
    (normal, tangential) coefficients of the quadratic strip drag, or None for a purely
    reactive fluid (added mass and Lighthill's tail force only)."""
    rod = Rod(length, section=Elliptic(a, b), density=WATER, young=1e6, poisson=0.45,
              modes={"bend_z": 0})
    period = 1.0 / frequency
    law = gait(length, amplitude, wavelength, frequency)
    env = [AddedMass(WATER)]
    if drag is not None:
        env.append(QuadraticDrag(WATER, *drag))
    if lighthill:
        env.append(LighthillTail(WATER))
    tr = simulate_imposed(rod, law, (cycles + 1) * period, dt, environment=env,
                          intervals=intervals, record_every=max(1, int(round(period / dt / 25))))
    return rod, tr


def mean_velocity(tr, period):
    """Mean world velocity (2,) of the sections' centroid over the last period (m/s)."""
    c = tr.p.mean(axis=1)
    k0 = int(np.argmin(np.abs(tr.t - (tr.t[-1] - period))))
    return (c[-1, :2] - c[k0, :2]) / (tr.t[-1] - tr.t[k0])


def gait(length=0.5, amplitude=8.0, wavelength=0.4, frequency=1.0):
    """The example's curvature law (the one :func:`swim` imposes)."""
    envelope = lambda X: amplitude * (0.2 + 0.8 * np.asarray(X) / length)  # noqa: E731
    return Ramp(TravellingWave("bend_z", envelope, wavelength, frequency), 1.0 / frequency)


def main(cycles=2, **kw):
    rod, tr = swim(cycles=cycles, **kw)
    U = mean_velocity(tr, 1.0 / kw.get("frequency", 1.0))
    # head-wards axis of the body, averaged over the last record: head minus tail
    axis = tr.p[-1, 0, :2] - tr.p[-1, -1, :2]
    axis /= np.linalg.norm(axis)
    out = {"velocity": U, "forward_speed": float(U @ axis),
           "out_of_plane": float(np.max(np.abs(tr.p[:, :, 2])))}
    print(f"slender eel: {out['forward_speed']:.4f} m/s forward "
          f"({out['forward_speed'] / rod.length:.3f} body lengths per second)")
    return out


if __name__ == "__main__":
    main()
