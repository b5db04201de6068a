"""An earthworm crawling by a peristaltic wave of stretching, anchored by its contracted segments.

The worm is a Cosserat rod (``locodyn.cosserat.Rod``) whose stretch Γ_x = 1 + ε sin(2π(X/λ − f t)
+ φ) is imposed (``peristaltic_wave``): a wave running head → tail (+X). At every instant the most
contracted section (least stretch, ``MostContracted``) presses its setae into the soil and is
held fixed; the head's motion then follows from the strain alone (the macro-continuous
algorithm's forward kinematics, ``simulate_imposed``), and its inverse dynamics gives the
anchorage force and the stress along the body.

Analytic displacement per cycle: the head moves with ẋ₀ = −∫₀^{X_a} ∂Γ/∂t dX; with the anchor at
the exact stretch minimum this averages to −ελf, i.e. ελ per cycle head-first. With the anchor
at the grid node nearest the minimum (spacing h), the node lags the minimum uniformly in
[−h/2, h/2] and the average is ελ sinc(πh/λ) (sinc x = sin x / x) — the example's phase φ puts
the switches between nodes on the time steps, so the RK4 step never straddles one.

``anchorage="segments"`` anchors every contracted segment at once (``ContractedSegments``: the
least-stretch node of each run of contracted nodes, one per wavelength): the anchors are one
wavelength apart, their head twists agree, and the same displacement follows, while the weight
is shared between the segments (the minimum-norm distribution of the statically indeterminate
contact forces).

Run ``python examples/earthworm.py`` to print the displacement per cycle against both formulas.
``main()`` returns the numbers it prints.
"""

from __future__ import annotations

import math

import numpy as np

from locodyn.cosserat.anchorage import ContractedSegments, MostContracted
from locodyn.cosserat.gaits import peristaltic_wave
from locodyn.cosserat.loads import Gravity
from locodyn.cosserat.locomotion import simulate_imposed
from locodyn.cosserat.rod import Rod


def crawl(length=0.1, radius=0.003, strain=0.2, waves=2, frequency=1.0, intervals=64, cycles=2,
          substeps=4, anchorage="most"):
    """Simulate ``cycles`` periods; returns (rod, trajectory, λ, h). ``waves`` wavelengths fit the
    body; the time step is the anchor's switching interval h/(λf) over ``substeps``;
    ``anchorage``: ``"most"`` (the most contracted node) or ``"segments"`` (every contracted
    segment at once)."""
    if anchorage not in ("most", "segments"):
        raise ValueError(f"anchorage must be 'most' or 'segments', found {anchorage!r}")
    rod = Rod(length, radius=radius, density=1050.0, young=5e4, poisson=0.45,
              modes={"stretch": 0})
    lam = length / waves
    h = length / intervals
    # the stretch minimum θ = −π/2 crosses the node midpoints (j + ½)h at t = j h/(λ f)
    phase = -math.pi * h / lam
    gait = peristaltic_wave(strain, lam, frequency, phase)
    switch = h / (lam * frequency)
    tr = simulate_imposed(rod, gait, cycles / frequency, switch / substeps,
                          environment=[Gravity((0.0, 0.0, -9.81))],
                          anchorages=MostContracted() if anchorage == "most"
                          else ContractedSegments(), intervals=intervals,
                          record_every=substeps)
    return rod, tr, lam, h


def predicted_step(strain, lam, h):
    """(continuous ελ, with the node anchorage ελ sinc(πh/λ)) (m)."""
    x = math.pi * h / lam
    return strain * lam, strain * lam * math.sin(x) / x


def main(strain=0.2, cycles=2, intervals=64, **kw):
    rod, tr, lam, h = crawl(strain=strain, cycles=cycles, intervals=intervals, **kw)
    per_cycle = -(tr.head_p[-1, 0] - tr.head_p[0, 0]) / cycles
    continuous, nodal = predicted_step(strain, lam, h)
    weight = rod.mass() * 9.81
    out = {"step_per_cycle": per_cycle, "continuous": continuous, "nodal": nodal,
           "lateral_drift": float(np.max(np.abs(tr.head_p[:, 1:]))),
           # the anchored segments together carry the weight (records with an anchor)
           "contact_vertical": float(max(abs(c[a >= 0, 2].sum() - weight)
                                         for a, c in zip(tr.anchors, tr.contacts) if (a >= 0).any())) / weight,
           "anchors": [int((a >= 0).sum()) for a in tr.anchors],
           "weight": weight}
    print(f"earthworm: {per_cycle * 1e3:.4f} mm per cycle head-first "
          f"(analytic ελ = {continuous * 1e3:.4f} mm, with a node anchorage "
          f"ελ sinc(πh/λ) = {nodal * 1e3:.4f} mm), up to {max(out['anchors'])} segment(s) "
          f"anchored at once")
    return out


if __name__ == "__main__":
    main()
    main(anchorage="segments")
