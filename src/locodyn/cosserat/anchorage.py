"""Kinematic contacts of a rod with imposed strain: sections held fixed on a schedule.

An anchored section X_a does not move: η(X_a) = 0 and η̇(X_a) = 0 (a 6-DoF clamp: position and
orientation, like the setae of an earthworm's contracted segment or an inchworm's prolegs). Then
the head's motion follows from the strain alone — the talk's "locomotion entirely ruled by
kinematics of contact and controlled strains": with a(X) = ∫₀^X Ad_g ξ̇ ds and
b(X) = ∫₀^X Ad_g (ξ̈ − ad_ξ̇ η) ds (:mod:`locodyn.cosserat.imposed`),

    η₀ = −a(X_a),   η̇₀ = −b(X_a),

and the inverse dynamics gives the contact wrench and the stress. One section is anchored at a
time (two clamps at once make the contact forces statically indeterminate); between contact
phases nothing is anchored and the head moves by its dynamics. Anchored sections are grid nodes
j L/N of the algorithm.

Schedules (``section(t, X, strain)`` → X_a (m) or None, given the time t (s), the grid nodes X
(N+1,) (m) and the strain there (N+1, 6)): :class:`Fixed`, :class:`Alternating` (the
inchworm's head / tail) and :class:`MostContracted` (an earthworm: the node of least stretch).
"""

from __future__ import annotations

import numpy as np

from locodyn.cosserat._checks import finite_number


class Anchorage:
    """A schedule of anchored sections."""

    def section(self, t, X, strain):  # pragma: no cover - interface
        raise NotImplementedError


class Fixed(Anchorage):
    """The section X_a (m) anchored at all times (``X = 0``: a clamped head)."""

    def __init__(self, X):
        self.X = finite_number("Fixed: X", X)

    def section(self, t, X, strain):
        return self.X

    def __repr__(self):
        return f"Fixed({self.X!r})"


class Alternating(Anchorage):
    """``first`` anchored during the first half of each period [start + kT, start + (k+½)T),
    ``second`` during the second half: the inchworm's head and tail."""

    def __init__(self, first, second, period, start=0.0):
        self.first = finite_number("Alternating: first", first)
        self.second = finite_number("Alternating: second", second)
        self.period = finite_number("Alternating: period", period, positive=True)
        self.start = finite_number("Alternating: start", start)

    def section(self, t, X, strain):
        phase = ((t - self.start) / self.period) % 1.0
        return self.first if phase < 0.5 else self.second

    def __repr__(self):
        return (f"Alternating({self.first!r}, {self.second!r}, period={self.period!r}, "
                f"start={self.start!r})")


class MostContracted(Anchorage):
    """The node of least stretch Γ_x (the first one on a tie): an earthworm's contracted,
    swollen segment pressing its setae into the soil."""

    def section(self, t, X, strain):
        return float(X[int(np.argmin(strain[:, 0]))])

    def __repr__(self):
        return "MostContracted()"


__all__ = ["Alternating", "Anchorage", "Fixed", "MostContracted"]
