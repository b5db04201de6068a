"""Strain parametrisation of a Cosserat rod: components, locomotion modes and mode bases.

The strain ξ(X) = (Γ, K) (6,) of a section is the twist per unit reference length of the section
frame along X, ordered (linear, angular) like every twist of locodyn:

    index  name      meaning                              unit
    0      stretch   Γ_x, 1 for an inextensible rod       —
    1      shear_y   Γ_y, transverse shear along y        —
    2      shear_z   Γ_z, transverse shear along z        —
    3      torsion   K_x, twist rate                      rad/m
    4      bend_y    K_y, curvature about y (pitch)       rad/m
    5      bend_z    K_z, curvature about z (yaw)         rad/m

Each component of a rod is **free** (a basis of modes expands it, the coordinates q are dynamic
unknowns of the soft-rod model), **controlled** (an imposed strain law gives it, the
macro-continuous algorithm) or **locked** at the reference strain ξ₀(X). The Geometric Variable
Strain (GVS) discretisation is ξ(X, t) = ξ₀(X) + Φ(X) q(t) with Φ (6, n) stacking the free
components' bases. :data:`LOCOMOTION_MODES` is the talk's table of which components a locomotor
controls.
"""

from __future__ import annotations

import numpy as np
from numpy.polynomial import legendre

COMPONENTS = ("stretch", "shear_y", "shear_z", "torsion", "bend_y", "bend_z")

# the talk's table of locomotion modes (part III): the strain components each locomotor controls
LOCOMOTION_MODES = {
    "earthworm": ("stretch",),  # peristaltic stretching
    "inchworm": ("bend_y",),  # pitch bending
    "snake_2d": ("bend_z",),  # yaw bending (lateral undulation)
    "snake_3d": ("bend_y", "bend_z"),  # pitch and yaw bending
    "snake_scales": ("bend_y", "bend_z", "shear_y", "shear_z"),  # + transverse shear (scales)
}


def component_index(name, where="component"):
    """The index (0–5) of a strain component name of :data:`COMPONENTS`."""
    try:
        return COMPONENTS.index(name)
    except ValueError:
        raise ValueError(f"{where}: unknown strain component {name!r}, expected one of "
                         f"{', '.join(COMPONENTS)}") from None


class Basis:
    """Mode shapes φ_i(X), i < size, of one strain component on [0, L]."""

    size: int

    def evaluate(self, X, length):
        """(k, size) values of the modes at X (k,) (m) on a rod of reference length L (m)."""
        raise NotImplementedError


class Legendre(Basis):
    """Shifted Legendre polynomials P_i(2X/L − 1), i = 0 … degree (degree + 1 modes): smooth
    strains, the GVS default. P_0 = 1 is the constant strain."""

    def __init__(self, degree):
        if isinstance(degree, bool) or not isinstance(degree, (int, np.integer)) or degree < 0:
            raise ValueError(f"Legendre: degree must be an integer ≥ 0, found {degree!r}")
        self.degree = int(degree)
        self.size = self.degree + 1

    def evaluate(self, X, length):
        s = 2.0 * np.asarray(X, dtype=np.float64) / length - 1.0
        return legendre.legvander(s, self.degree)

    def __repr__(self):
        return f"Legendre({self.degree})"


class PiecewiseConstant(Basis):
    """Indicators of ``pieces`` equal pieces [iL/n, (i+1)L/n) (the last one closed): a strain
    constant on each piece — the rod as a chain of constant-curvature arcs."""

    def __init__(self, pieces):
        if isinstance(pieces, bool) or not isinstance(pieces, (int, np.integer)) or pieces < 1:
            raise ValueError(f"PiecewiseConstant: pieces must be an integer ≥ 1, found {pieces!r}")
        self.size = int(pieces)

    def evaluate(self, X, length):
        X = np.asarray(X, dtype=np.float64)
        piece = np.clip(np.floor(X / length * self.size).astype(np.int64), 0, self.size - 1)
        out = np.zeros((X.shape[0], self.size))
        out[np.arange(X.shape[0]), piece] = 1.0
        return out

    def __repr__(self):
        return f"PiecewiseConstant({self.size})"


class PiecewiseLinear(Basis):
    """Hat functions on ``nodes`` equally spaced nodes X_i = iL/(nodes − 1), endpoints included: a
    strain continuous and linear between nodes."""

    def __init__(self, nodes):
        if isinstance(nodes, bool) or not isinstance(nodes, (int, np.integer)) or nodes < 2:
            raise ValueError(f"PiecewiseLinear: nodes must be an integer ≥ 2, found {nodes!r}")
        self.size = int(nodes)

    def evaluate(self, X, length):
        s = np.asarray(X, dtype=np.float64) / length * (self.size - 1)
        centres = np.arange(self.size, dtype=np.float64)
        return np.maximum(0.0, 1.0 - np.abs(s[:, None] - centres[None, :]))

    def __repr__(self):
        return f"PiecewiseLinear({self.size})"


class Functions(Basis):
    """User mode shapes: functions X (m) ↦ φ_i(X), each taking and returning floats."""

    def __init__(self, *functions):
        if not functions or not all(callable(f) for f in functions):
            raise ValueError("Functions: expected one or more callables X -> value, found "
                             f"{functions!r}")
        self.functions = functions
        self.size = len(functions)

    def evaluate(self, X, length):
        X = np.asarray(X, dtype=np.float64)
        out = np.empty((X.shape[0], self.size))
        for i, f in enumerate(self.functions):
            out[:, i] = np.vectorize(f, otypes=[np.float64])(X)
        if not np.all(np.isfinite(out)):
            i, j = np.argwhere(~np.isfinite(out))[0]
            raise ValueError(f"Functions: mode {j} is not finite at X = {X[i]!r} m")
        return out

    def __repr__(self):
        return f"Functions({', '.join(getattr(f, '__name__', '?') for f in self.functions)})"


class StrainBasis:
    """Φ(X) (6, n): the free components of a rod and the basis of each.

    Args:
        modes: {component name: :class:`Basis`} — e.g. ``{"bend_z": Legendre(3)}``; the
            components left out are locked at the reference strain. An int as a value is read as
            ``Legendre(value)``.
    """

    def __init__(self, modes):
        if not isinstance(modes, dict) or not modes:
            raise ValueError("modes must be a non-empty dict {strain component: Basis}, found "
                             f"{modes!r}")
        entries = []
        for name, basis in modes.items():
            index = component_index(name, "modes")
            if isinstance(basis, (int, np.integer)) and not isinstance(basis, bool):
                basis = Legendre(basis)
            if not isinstance(basis, Basis):
                raise ValueError(f"modes[{name!r}] must be a Basis (Legendre, PiecewiseConstant, "
                                 f"PiecewiseLinear, Functions) or a degree, found {basis!r}")
            entries.append((index, name, basis))
        entries.sort()
        self.entries = tuple(entries)
        self.free = tuple(name for _, name, _ in entries)
        self.size = sum(basis.size for _, _, basis in entries)
        self.names = tuple(f"{name}[{i}]" for _, name, basis in entries for i in range(basis.size))

    def evaluate(self, X, length):
        """Φ at X (k,) (m): (k, 6, n)."""
        X = np.atleast_1d(np.asarray(X, dtype=np.float64))
        Phi = np.zeros((X.shape[0], 6, self.size))
        column = 0
        for index, _, basis in self.entries:
            Phi[:, index, column:column + basis.size] = basis.evaluate(X, length)
            column += basis.size
        return Phi

    def __repr__(self):
        inner = ", ".join(f"{name!r}: {basis!r}" for _, name, basis in self.entries)
        return f"StrainBasis({{{inner}}})"


def gauss_legendre(intervals, length, points=2):
    """Composite Gauss–Legendre quadrature on [0, L]: ``intervals`` equal pieces, ``points`` nodes
    each. Returns (X (k,), w (k,)) with k = intervals·points; exact for polynomials of degree
    2·points − 1 on each piece."""
    nodes, weights = legendre.leggauss(points)
    h = length / intervals
    starts = np.arange(intervals) * h
    X = (starts[:, None] + 0.5 * h * (nodes[None, :] + 1.0)).reshape(-1)
    w = np.tile(0.5 * h * weights, intervals)
    return X, w


__all__ = [
    "COMPONENTS", "LOCOMOTION_MODES", "Basis", "Functions", "Legendre", "PiecewiseConstant",
    "PiecewiseLinear", "StrainBasis", "component_index", "gauss_legendre",
]
