"""Continuous gait laws: imposed strain fields ξ_d(X, t) with exact ξ̇_d and ξ̈_d.

A strain gait gives the *deviation* δξ(X, t) of the controlled strain components from the rod's
reference strain ξ₀(X), and its exact time derivatives (no finite differences):

    ξ_d(X, t) = ξ₀(X) + δξ(X, t),   ξ̇_d = ∂δξ/∂t,   ξ̈_d = ∂²δξ/∂t²

in the section frame, (stretch, shear_y, shear_z, torsion, bend_y, bend_z) order of
:data:`locodyn.cosserat.strain.COMPONENTS` (—, —, —, rad/m, rad/m, rad/m). The components a gait
does not name stay locked at ξ₀. :meth:`StrainGait.evaluate` is vectorised over an X grid (m) at
one time t (s) and returns three (k, 6) arrays.

Laws: :class:`TravellingWave` (A(X) sin(2π(X/λ − f t) + φ) on one component: a curvature wave
of a snake or an eel with an amplitude envelope, a peristaltic stretching wave of an earthworm),
:class:`StandingWave` (a shape A(X) oscillating in time: an inchworm's arch),
:class:`ConstantStrain` (a pre-curved or pre-stretched rod), :class:`Ramp` (a quintic smoothstep
start-up, the :mod:`locodyn.gaits` ramp), :class:`SumOfGaits` (also ``a + b``) and
:class:`UserStrain` (user functions for δξ, its rate and its acceleration).
"""

from __future__ import annotations

import math

import numpy as np

from locodyn.cosserat._checks import finite_number
from locodyn.cosserat.strain import component_index
from locodyn.gaits.program import smoothstep




def _grid(X):
    X = np.atleast_1d(np.asarray(X, dtype=np.float64))
    if X.ndim != 1 or not np.all(np.isfinite(X)):
        raise ValueError(f"X must be a 1-D array of finite arc lengths (m), found shape {X.shape}")
    return X


class StrainGait:
    """An imposed strain law: ``evaluate(X, t)`` → (δξ, ξ̇, ξ̈), each (k, 6), section frame."""

    def evaluate(self, X, t):  # pragma: no cover - interface
        raise NotImplementedError

    def __add__(self, other):
        return SumOfGaits(self, other)

    @property
    def components(self):
        """The indices (sorted tuple) of the strain components this gait moves."""
        raise NotImplementedError


class TravellingWave(StrainGait):
    """δξ_c(X, t) = A(X) sin(2π(X/λ − f t) + φ) on one strain component c.

    Args:
        component: a name of :data:`~locodyn.cosserat.strain.COMPONENTS` (``"bend_z"`` for a
            lateral undulation, ``"bend_y"`` pitch, ``"stretch"`` a peristaltic wave).
        amplitude: A (rad/m for a curvature, — for a stretch or shear): a number, or a
            vectorised function X (m, (k,) array) ↦ A(X) ((k,) array) — an envelope, e.g.
            growing towards the tail for an eel.
        wavelength: λ (m), > 0; the wave travels towards +X (head to tail) for f > 0.
        frequency: f (Hz), any sign (0 gives a standing shape).
        phase: φ (rad).
    """

    def __init__(self, component, amplitude, wavelength, frequency, phase=0.0):
        self.index = component_index(component, "TravellingWave")
        self.component = component
        if callable(amplitude):
            self.amplitude = amplitude
        else:
            a = finite_number("TravellingWave: amplitude", amplitude)
            self.amplitude = a
        self.wavelength = finite_number("TravellingWave: wavelength", wavelength, positive=True)
        self.frequency = finite_number("TravellingWave: frequency", frequency)
        self.phase = finite_number("TravellingWave: phase", phase)

    @property
    def components(self):
        return (self.index,)

    def _envelope(self, X):
        if not callable(self.amplitude):
            return np.full(X.shape, self.amplitude)
        A = np.asarray(self.amplitude(X), dtype=np.float64)
        if A.shape != X.shape or not np.all(np.isfinite(A)):
            raise ValueError(f"TravellingWave: amplitude(X) must return {X.shape[0]} finite "
                             f"values for X of shape {X.shape}, found shape {A.shape}")
        return A

    def evaluate(self, X, t):
        X = _grid(X)
        t = finite_number("t", t)
        A = self._envelope(X)
        w = 2.0 * math.pi * self.frequency
        # θ = 2π(X/λ − f t) + φ;  ∂θ/∂t = −ω
        theta = 2.0 * math.pi * X / self.wavelength - w * t + self.phase
        s, c = np.sin(theta), np.cos(theta)
        out = np.zeros((3, X.shape[0], 6))
        # δξ = A sin θ,  δξ̇ = −ω A cos θ,  δξ̈ = −ω² A sin θ
        out[0, :, self.index] = A * s
        out[1, :, self.index] = -w * A * c
        out[2, :, self.index] = -w * w * A * s
        return out[0], out[1], out[2]

    def __repr__(self):
        return (f"TravellingWave({self.component!r}, amplitude={self.amplitude!r}, "
                f"wavelength={self.wavelength!r}, frequency={self.frequency!r}, "
                f"phase={self.phase!r})")


class StandingWave(TravellingWave):
    """δξ_c(X, t) = A(X) (mean + sin(2π f t + φ)) on one strain component c: a shape A(X)
    oscillating in time — the inchworm's arch (mean = 1, φ = −π/2: A(X)(1 − cos 2πft), from
    the reference shape at t = 0 to 2A at t = 1/(2f)).

    Args as :class:`TravellingWave`, without the wavelength; ``mean`` (—) offsets the sine.
    """

    def __init__(self, component, amplitude, frequency, phase=0.0, mean=0.0):
        super().__init__(component, amplitude, 1.0, frequency, phase)
        self.mean = finite_number("StandingWave: mean", mean)

    def evaluate(self, X, t):
        X = _grid(X)
        t = finite_number("t", t)
        A = self._envelope(X)
        w = 2.0 * math.pi * self.frequency
        theta = w * t + self.phase
        out = np.zeros((3, X.shape[0], 6))
        # δξ = A (m + sin θ),  δξ̇ = ω A cos θ,  δξ̈ = −ω² A sin θ,  θ = ωt + φ
        out[0, :, self.index] = A * (self.mean + math.sin(theta))
        out[1, :, self.index] = w * A * math.cos(theta)
        out[2, :, self.index] = -w * w * A * math.sin(theta)
        return out[0], out[1], out[2]

    def __repr__(self):
        return (f"StandingWave({self.component!r}, amplitude={self.amplitude!r}, "
                f"frequency={self.frequency!r}, phase={self.phase!r}, mean={self.mean!r})")


def peristaltic_wave(amplitude, wavelength, frequency, phase=0.0):
    """A stretching wave Γ_x − 1 = ε sin(2π(X/λ − f t) + φ) (earthworm): ε = ``amplitude`` ∈
    (−1, 1) (the relative elongation, a stretch 1 + ε must stay positive)."""
    eps = finite_number("peristaltic_wave: amplitude", amplitude)
    if not abs(eps) < 1.0:
        raise ValueError(f"peristaltic_wave: amplitude must be in (-1, 1) (a positive stretch "
                         f"1 ± amplitude), found {amplitude!r}")
    return TravellingWave("stretch", eps, wavelength, frequency, phase)


class ConstantStrain(StrainGait):
    """δξ(X) constant in time: a pre-curved or pre-stretched shape (rates zero).

    Args:
        strain: (6,) deviation from ξ₀, or {component name: value or vectorised function
            X ((k,) array, m) ↦ (k,) values}.
    """

    def __init__(self, strain):
        self.values = {}
        if isinstance(strain, dict):
            for name, value in strain.items():
                i = component_index(name, "ConstantStrain")
                self.values[i] = value if callable(value) else finite_number(
                    f"ConstantStrain: strain[{name!r}]", value)
        else:
            arr = np.asarray(strain, dtype=np.float64)
            if arr.shape != (6,) or not np.all(np.isfinite(arr)):
                raise ValueError("ConstantStrain: strain must be 6 finite numbers or a dict "
                                 f"{{component: value}}, found {strain!r}")
            self.values = {i: float(arr[i]) for i in range(6) if arr[i] != 0.0}

    @property
    def components(self):
        return tuple(sorted(self.values))

    def evaluate(self, X, t):
        X = _grid(X)
        finite_number("t", t)
        d = np.zeros((X.shape[0], 6))
        for i, v in self.values.items():
            d[:, i] = np.asarray(v(X), dtype=np.float64) if callable(v) else v
        if not np.all(np.isfinite(d)):
            raise ValueError("ConstantStrain: a strain function returned non-finite values")
        return d, np.zeros_like(d), np.zeros_like(d)

    def __repr__(self):
        return f"ConstantStrain({self.values!r})"


class Ramp(StrainGait):
    """σ(t) δξ(X, t) with σ the quintic smoothstep from 0 at ``start`` to 1 at start + duration
    (C², so ξ̈ stays bounded): a smooth start-up from the reference shape."""

    def __init__(self, gait, duration, start=0.0):
        if not isinstance(gait, StrainGait):
            raise ValueError(f"Ramp: gait must be a StrainGait, found {gait!r}")
        self.gait = gait
        self.duration = finite_number("Ramp: duration", duration, positive=True)
        self.start = finite_number("Ramp: start", start)

    @property
    def components(self):
        return self.gait.components

    def evaluate(self, X, t):
        g0, g1, g2 = self.gait.evaluate(X, t)
        s0, s1, s2 = smoothstep(self.start, self.duration, float(t))
        # (σ g)' = σ' g + σ g',  (σ g)'' = σ'' g + 2σ' g' + σ g''
        return s0 * g0, s1 * g0 + s0 * g1, s2 * g0 + 2.0 * s1 * g1 + s0 * g2

    def __repr__(self):
        return f"Ramp({self.gait!r}, duration={self.duration!r}, start={self.start!r})"


class SumOfGaits(StrainGait):
    """The sum of strain gaits (deviations, rates and accelerations add)."""

    def __init__(self, *gaits):
        if not gaits or not all(isinstance(g, StrainGait) for g in gaits):
            raise ValueError(f"SumOfGaits: expected one or more StrainGait, found {gaits!r}")
        self.gaits = gaits

    @property
    def components(self):
        return tuple(sorted({i for g in self.gaits for i in g.components}))

    def evaluate(self, X, t):
        parts = [g.evaluate(X, t) for g in self.gaits]
        return tuple(sum(p[k] for p in parts) for k in range(3))

    def __repr__(self):
        return f"SumOfGaits({', '.join(map(repr, self.gaits))})"


class UserStrain(StrainGait):
    """A user law: ``strain(X, t)``, ``rate(X, t)``, ``acceleration(X, t)`` each map X (k,) (m)
    and t (s) to (k, 6) — δξ and its exact first and second time derivatives. The caller is
    responsible for their consistency."""

    def __init__(self, strain, rate, acceleration, components=tuple(range(6))):
        for label, f in (("strain", strain), ("rate", rate), ("acceleration", acceleration)):
            if not callable(f):
                raise ValueError(f"UserStrain: {label} must be a function (X, t) -> (k, 6), "
                                 f"found {f!r}")
        self.functions = (strain, rate, acceleration)
        try:
            comps = tuple(sorted({int(c) for c in components}))
        except (TypeError, ValueError):
            comps = ()
        if not comps or comps[0] < 0 or comps[-1] > 5:
            raise ValueError(f"UserStrain: components must be indices 0–5 of the strain "
                             f"components it moves, found {components!r}")
        self._components = comps

    @property
    def components(self):
        return self._components

    def evaluate(self, X, t):
        X = _grid(X)
        t = finite_number("t", t)
        out = []
        for label, f in zip(("strain", "rate", "acceleration"), self.functions):
            v = np.asarray(f(X, t), dtype=np.float64)
            if v.shape != (X.shape[0], 6) or not np.all(np.isfinite(v)):
                raise ValueError(f"UserStrain: {label}(X, t) must return a finite "
                                 f"({X.shape[0]}, 6) array, found shape {v.shape}")
            out.append(v)
        return tuple(out)


__all__ = ["ConstantStrain", "Ramp", "StandingWave", "StrainGait", "SumOfGaits", "TravellingWave",
           "UserStrain", "peristaltic_wave"]
