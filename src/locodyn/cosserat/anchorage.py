"""Kinematic contacts of a rod with imposed strain: sections held fixed on a schedule.

An anchored section X_a does not move: η(X_a) = 0 and η̇(X_a) = 0 (a 6-DoF clamp: position and
orientation, like the setae of an earthworm's contracted segment or an inchworm's prolegs). Then
the head's motion follows from the strain alone — the talk's "locomotion entirely ruled by
kinematics of contact and controlled strains": with a(X) = ∫₀^X Ad_g ξ̇ ds and
b(X) = ∫₀^X Ad_g (ξ̈ − ad_ξ̇ η) ds (:mod:`locodyn.cosserat.imposed`),

    η₀ = −a(X_a),   η̇₀ = −b(X_a),

and the inverse dynamics gives the contact wrench and the stress. Several sections may be
anchored at once (an earthworm's contracted segments): they must then imply the same η₀ and
η̇₀ — the strain moves them rigidly relative to each other, e.g. a travelling stretching wave
with the anchors one wavelength apart — and their contact wrenches, statically indeterminate,
are the (weighted) minimum-norm distribution of the total (:func:`locodyn.cosserat.macro.
evaluate`). Between contact phases nothing is anchored and the head moves by its dynamics.
Anchored sections are grid nodes j L/N of the algorithm.

Schedules (``section(t, X, strain)`` → X_a (m), a sequence of them, or None, given the time t
(s), the grid nodes X (N+1,) (m) and the strain there (N+1, 6)): :class:`Fixed` (one section
or a fixed list), :class:`Alternating` (the inchworm's head / tail), :class:`MostContracted`
(an earthworm: the node of least stretch) and :class:`ContractedSegments` (every contracted
segment of a peristaltic wave, each by its node of least stretch).
"""

from __future__ import annotations

import numpy as np

from locodyn.cosserat._checks import finite_number


class Anchorage:
    """A schedule of anchored sections: ``section(t, X, strain)`` returns X_a (m), a sequence
    of such sections anchored together, or None (nothing anchored)."""

    def section(self, t, X, strain):  # pragma: no cover - interface
        raise NotImplementedError


class Fixed(Anchorage):
    """The section X_a (m) anchored at all times (``X = 0``: a clamped head), or a fixed list
    of sections (a sequence of X_a, m) anchored together."""

    def __init__(self, X):
        if np.ndim(X) == 0:
            self.X = finite_number("Fixed: X", X)
        else:
            self.X = tuple(finite_number("Fixed: X", x) for x in X)
            if not self.X:
                raise ValueError("Fixed: X must be a section (m) or a non-empty sequence of "
                                 "them, found an empty sequence")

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


#: two stretches closer than this (relative) are a tie, broken towards the smaller X: at the
#: instants when a wave's minimum is midway between two nodes, their sampled stretches differ by
#: round-off only (~1e-16), and every segment must break its tie the same way for the anchors to
#: stay a whole number of wavelengths apart
TIE_TOL = 1e-12


class ContractedSegments(Anchorage):
    """Every contracted segment anchored at once: the maximal runs of consecutive nodes whose
    stretch Γ_x is below ``threshold`` (default 1: shorter than at rest), each anchored at its
    node of least stretch (the first one on a tie, within :data:`TIE_TOL`). A run whose least-stretch node is an end
    of the rod (X = 0 or L) is skipped: its true minimum may lie beyond the body, and the end
    node would not move rigidly with the others. None when no run qualifies.

    With a travelling stretching wave whose wavelength is a whole number of grid intervals, the
    anchors are one wavelength apart and kinematically consistent (the stretch integrates to
    the same length over each wavelength)."""

    def __init__(self, threshold=1.0):
        self.threshold = finite_number("ContractedSegments: threshold", threshold)

    def section(self, t, X, strain):
        stretch = strain[:, 0]
        low = stretch < self.threshold
        last = stretch.shape[0] - 1
        out = []
        n = 0
        while n <= last:
            if not low[n]:
                n += 1
                continue
            start = n
            while n <= last and low[n]:
                n += 1
            run = stretch[start:n]
            least = float(np.min(run))
            j = start + int(np.argmax(run <= least + TIE_TOL * max(1.0, abs(least))))
            if 0 < j < last:
                out.append(float(X[j]))
        return tuple(out) if out else None

    def __repr__(self):
        return f"ContractedSegments(threshold={self.threshold!r})"


__all__ = ["Alternating", "Anchorage", "ContractedSegments", "Fixed", "MostContracted"]
