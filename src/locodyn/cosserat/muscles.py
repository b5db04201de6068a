"""Muscle torques: a travelling wave of internal bending couple along a soft rod (PyElastica's
``MuscleTorques`` law, Gazzola et al. 2018) as an actuation stress of the GVS equations.

PyElastica's law on a rod of N elements: at each interior node j = 1 … N−1 (arc length
X_j = j L/N from its first node) the couple τ_j e, e a fixed direction (the plane normal for a
snake), of magnitude

    τ(s, t) = min(1, t/t_ramp) · A(s) · sin(2π t/T − 2π s/λ + φ),   s = 1 − X/L

(s runs from the last node: PyElastica's reversed index, ``torque_mag[::-1]``; its crests move
towards s = 1, the first node X = 0: ``travel="head"``; ``travel="tail"`` takes
sin(2π t/T + 2π s/λ + φ), crests moving towards X = L), is added to the
distal element j and subtracted from the proximal element j − 1: an internal couple, the
distal part acting on the proximal part with −τ e. In the continuum that is an active stress

    Λ_a(X, t) = −τ(s(X), t) e_c        (section frame, N m; e_c the unit vector of the bending
                                        component, bend_z by default: e_z, the plane normal when
                                        the rod lies flat with its section z axis up)

added to the material stress Σ(ξ − ξ₀) + Υ ξ̇. Its generalised force is that of every internal
stress, ∫ Φᵀ Λ_a dX on the internal-force side of the GVS equations (as K q = ∫ Φᵀ Σ Φ q dX),
computed on the grid's fine Gauss rule; the end couples of the discrete law (the first and last
elements receive one side of a junction couple only) are the boundary terms of that weak form,
so the two are the same physics as N → ∞. One difference: PyElastica turns the fixed world
direction e into each element's frame, here e_c is the section's own axis — the same while the
sections stay upright (a snake on the ground; the tilt is reported by the example).

The amplitude A(s): a constant, a function of s ∈ [0, 1], or PyElastica's cubic B-spline of
coefficients β (``b_coeff``; knots: the control points linspace(0, 1, m − 2) with the end knots
repeated three times, scipy's BSpline, as PyElastica's ``_bspline``).
"""

from __future__ import annotations

import math

import numpy as np

from locodyn.cosserat._checks import finite_number
from locodyn.cosserat.strain import component_index


def bspline_amplitude(b_coeff):
    """A(s) of PyElastica's muscle B-spline: a function of s (k,) ∈ [0, 1] → (k,) (N m)."""
    from scipy.interpolate import BSpline

    c = np.asarray(b_coeff, dtype=np.float64)
    if c.ndim != 1 or c.shape[0] < 4 or not np.all(np.isfinite(c)):
        raise ValueError(f"MuscleTorques: b_coeff must be ≥ 4 finite coefficients (N m), found "
                         f"{b_coeff!r}")
    degree = 3
    points = np.linspace(0.0, 1.0, c.shape[0] - 2)
    knots = np.concatenate([np.full(degree, points[0]), points, np.full(degree, points[-1])])
    spline = BSpline(knots, c, degree, extrapolate=False)
    return lambda s: spline(np.clip(s, 0.0, 1.0))


class MuscleTorques:
    """A travelling wave of muscle couple along the rod (PyElastica's ``MuscleTorques``).

    Args:
        period: T (s), > 0.
        wave_length: λ (> 0) in units of the normalised arc length s (PyElastica's
            ``wave_number = 2π/λ``).
        amplitude: A (N m): a number or a function s (k,) ↦ (k,); or
        b_coeff: PyElastica's B-spline coefficients of A(s) (N m) (``with_spline=True``).
        phase_shift: φ (rad).
        ramp_up_time: t_ramp (s, > 0; T by default): the amplitude grows linearly until then.
        component: the strain component whose couple is actuated ("bend_z" by default: yaw
            for a rod lying flat with its section z axis up; "bend_y", "torsion" allowed).
        travel: "head" (PyElastica's law: the wave's crests move towards X = 0 at λL/T m/s) or
            "tail" (towards X = L).
    """

    #: the wave directions and the sign of s in the phase 2π (t/T ∓ s/λ)
    TRAVEL = {"head": -1.0, "tail": 1.0}

    def __init__(self, period, wave_length, amplitude=None, *, b_coeff=None, phase_shift=0.0,
                 ramp_up_time=None, component="bend_z", travel="head"):
        self.period = finite_number("MuscleTorques: period (s)", period, True)
        self.wave_length = finite_number("MuscleTorques: wave_length", wave_length, True)
        self.phase_shift = finite_number("MuscleTorques: phase_shift (rad)", phase_shift)
        self.ramp_up_time = self.period if ramp_up_time is None else finite_number(
            "MuscleTorques: ramp_up_time (s)", ramp_up_time, True)
        if (amplitude is None) == (b_coeff is None):
            raise ValueError(f"MuscleTorques: give exactly one of amplitude and b_coeff, found "
                             f"amplitude={amplitude!r}, b_coeff={b_coeff!r}")
        if b_coeff is not None:
            self.amplitude = bspline_amplitude(b_coeff)
        elif callable(amplitude):
            self.amplitude = amplitude
        else:
            a = finite_number("MuscleTorques: amplitude (N m)", amplitude)
            self.amplitude = lambda s: np.full(np.shape(s), a)
        index = component_index(component, "component")
        if index < 3:
            raise ValueError(f"MuscleTorques: component must be a couple (torsion, bend_y, "
                             f"bend_z), found {component!r}")
        self.component, self.index = component, index
        if travel not in self.TRAVEL:
            raise ValueError(f"MuscleTorques: travel must be one of {list(self.TRAVEL)}, found {travel!r}")
        self.travel = travel

    def torque(self, X, length, t):
        """τ (k,) (N m) at arc lengths X (k,) (m) of a rod of length L (m) at time t (s)."""
        return self.torques(X, length, np.array([float(t)]))[0]

    def torques(self, X, length, times):
        """τ (N, k) (N m) at arc lengths X (k,) (m) of a rod of length L (m) at the times (N,)
        (s): :meth:`torque` at each time, the amplitude A(s) evaluated once."""
        s = 1.0 - np.asarray(X, dtype=np.float64) / length
        t = np.asarray(times, dtype=np.float64)[:, None]
        # τ = min(1, t/t_ramp) A(s) sin(2π t/T ∓ 2π s/λ + φ), − for travel="head", + for "tail"
        ramp = np.minimum(1.0, t / self.ramp_up_time)
        A = np.asarray(self.amplitude(s), dtype=np.float64)
        if A.shape != s.shape or not np.all(np.isfinite(A)):
            raise ValueError(f"MuscleTorques: amplitude(s) must return {s.shape} finite values "
                             f"(N m), found {A!r}")
        sign = self.TRAVEL[self.travel]
        return ramp * A * np.sin(2.0 * math.pi * (t / self.period + sign * s / self.wave_length)
                                 + self.phase_shift)

    def stress(self, X, length, t):
        """Λ_a (k, 6) (section frame, N m): −τ on the actuated component."""
        return self.stresses(X, length, np.array([float(t)]))[0]

    def stresses(self, X, length, times):
        """Λ_a (N, k, 6) (section frame, N m) at the times (N,) (s): −τ on the actuated
        component (the one law of :meth:`stress` and :func:`muscle_forces`)."""
        tau = self.torques(X, length, times)
        out = np.zeros(tau.shape + (6,))
        out[:, :, self.index] = -tau
        return out

    def __repr__(self):
        return (f"MuscleTorques(period={self.period!r}, wave_length={self.wave_length!r}, "
                f"phase_shift={self.phase_shift!r}, ramp_up_time={self.ramp_up_time!r}, "
                f"component={self.component!r}, travel={self.travel!r})")


def check_muscles(muscles):
    """A tuple of :class:`MuscleTorques` (one object or an iterable), or a ValueError."""
    if muscles is None:
        return ()
    if isinstance(muscles, MuscleTorques):
        return (muscles,)
    out = tuple(muscles)
    for m in out:
        if not isinstance(m, MuscleTorques):
            raise ValueError(f"muscles must be MuscleTorques objects, found {m!r}")
    return out


def muscle_forces(grid, muscles, times):
    """(N, n) generalised forces ∫ Φᵀ Λ_a dX of the muscles at the times (N,) (s), on the
    grid's fine Gauss rule (internal-force side: added to K q)."""
    times = np.asarray(times, dtype=np.float64)
    out = np.zeros((times.shape[0], grid.n))
    L = grid.rod.length
    for m in muscles:
        # ∫ Φᵀ Λ_a dX = Σ_k w_k Φ_kᵀ Λ_a(X_k), Λ_a the muscles' stress (one law:
        # MuscleTorques.stresses, all the times at once)
        out += np.einsum("knc,tkc->tn", grid.PwT_q, m.stresses(grid.Xq, L, times))
    return out


__all__ = ["MuscleTorques", "bspline_amplitude", "check_muscles", "muscle_forces"]
