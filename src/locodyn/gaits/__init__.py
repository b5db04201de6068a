"""Gaits: imposed shape motions r(t), with exact ṙ(t) and r̈(t), for locomotion dynamics.

A :class:`Gait` drives the n joints of a model (rad for revolute, m for prismatic joints; t in
s). ``gait(t)`` (= ``gait.evaluate(t)``) returns ``(r, rd, rdd)``, three (n,) float64 arrays.

Laws (all compiled: evaluated by one Numba kernel, :func:`evaluate_program`, which a
simulator calls inside its own compiled loop with ``gait.ops, gait.params``):

* :func:`constant` — r = r0;
* :func:`sinusoid` — r_i = offset_i + A_i sin(2π f_i t + φ_i), f in Hz;
* :func:`serpenoid` — travelling body wave r_i = (a0 + a1 s_i) sin(2π f t − 2π s_i/λ + φ) + c_i;
* :func:`ramp` — smooth (C², quintic) start-up r = σ(t) g(t);
* ``g1 + g2`` or :func:`sum_of` — sums;
* :func:`tabulated`, :func:`from_csv` — samples (e.g. from video tracking) interpolated by a C²
  cubic spline.

Slow path: :func:`from_callable` wraps a plain Python ``f(t) -> (r, ṙ, r̈)`` as a Gait with no
program (``gait.ops is None``); every evaluation is then a Python call. :func:`as_gait` accepts
either a Gait or such a callable. Invalid input raises :class:`GaitError` (a ValueError).

Example::

    import locodyn.gaits as gaits
    wave = gaits.serpenoid(positions=[0.1, 0.2, 0.3], wavelength=0.5, frequency=1.0, amplitude=0.2)
    gait = gaits.ramp(wave, duration=2.0) + gaits.constant([0.0, 0.05, 0.0])
    r, rd, rdd = gait(1.5)
"""

from locodyn.gaits.laws import constant, from_callable, ramp, serpenoid, sinusoid, sum_of
from locodyn.gaits.program import Gait, GaitError, as_gait, evaluate_program, sample_program
from locodyn.gaits.tabulated import from_csv, tabulated

__all__ = [
    "Gait",
    "GaitError",
    "as_gait",
    "constant",
    "evaluate_program",
    "from_callable",
    "from_csv",
    "ramp",
    "sample_program",
    "serpenoid",
    "sinusoid",
    "sum_of",
    "tabulated",
]
