"""A Cosserat rod: reference geometry, material, reference strain and strain modes.

The rod's sections are labelled by the reference arc length X ∈ [0, L] (m). Its section frame
has x along the centreline tangent, (y, z) the section's principal axes. Per unit reference
length, in the (linear, angular) order of every twist and wrench of locodyn (strain components
of :mod:`locodyn.cosserat.strain`):

    mass and inertia density   𝓜(X) = ρ diag(A, A, A, I_y + I_z, I_y, I_z)      (kg/m, kg m)
    Hooke tensor               Σ(X) = diag(E A, κ G A, κ G A, G J, E I_y, E I_z)  (N, N m²)
    Kelvin–Voigt viscosity     Υ(X) = μ diag(3A, A, A, J, 3I_y, 3I_z)              (N s, N m² s)

with A the area, I_y, I_z the second moments, J the torsion constant of the section, κ the shear
factor and μ a material viscosity (Pa s; the bulk viscosity taken as 3μ, as Linn et al. and
Renda's GVS do). The stress Λ = Σ (ξ − ξ₀) + Υ ξ̇ (N, N m) is the wrench that the part beyond X
exerts on the part before it, in the section frame.
"""

from __future__ import annotations

import math

import numpy as np

from locodyn.cosserat.sections import Circular, Section
from locodyn.cosserat.strain import COMPONENTS, Legendre, StrainBasis

STRAIGHT = np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.0])  # ξ₀ of a straight, unstretched rod along x


def _positive(label, value, allow_zero=False):
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"Rod: {label} must be a number, found {value!r}") from None
    if not math.isfinite(x) or x < 0.0 or (x == 0.0 and not allow_zero):
        bound = "≥ 0" if allow_zero else "> 0"
        raise ValueError(f"Rod: {label} must be finite and {bound}, found {value!r}")
    return x


class Rod:
    """A Cosserat rod of reference length L.

    Args:
        length: L (m), > 0.
        radius: the radius (m) of a circular section (a number or a function of X); or
        section: a :class:`~locodyn.cosserat.sections.Section` (Circular, Elliptic, Rectangular),
            also taken as the second positional argument (``Rod(L, Elliptic(a, b), ...)``).
        density: ρ (kg/m³), > 0.
        young: Young's modulus E (Pa), > 0.
        shear: the shear modulus G (Pa), > 0; or
        poisson: Poisson's ratio ν ∈ (−1, 0.5], G = E / (2(1 + ν)).
        shear_factor: Timoshenko's κ (> 0; 1 by default, 6(1+ν)/(7+6ν) ≈ 0.89 for a disc).
        viscosity: μ (Pa s, ≥ 0) of the Kelvin–Voigt damping; 0 for an elastic rod.
        reference_strain: ξ₀ (6,), or a function X ↦ (6,), of the stress-free rod; straight
            along x (1, 0, 0, 0, 0, 0) by default, a constant K_z makes an arc.
        modes: {strain component: Basis or Legendre degree} of the free components (the GVS
            coordinates); the others are locked at ξ₀. Default: all six with Legendre(2).
    """

    def __init__(self, length, radius=None, section=None, *, density, young, shear=None,
                 shear_factor=1.0, poisson=None, viscosity=0.0, reference_strain=None,
                 modes=None):
        self.length = _positive("length", length)
        if isinstance(radius, Section) and section is None:
            # Rod(L, Elliptic(...)): a section given where the radius goes, by position
            radius, section = None, radius
        if (radius is None) == (section is None):
            raise ValueError("Rod: give exactly one of radius (m) and section, found "
                             f"radius={radius!r}, section={section!r}")
        if section is None:
            section = Circular(radius)
        if not isinstance(section, Section):
            raise ValueError(f"Rod: section must be a Circular, Elliptic or Rectangular, found "
                             f"{section!r}")
        self.section = section
        self.density = _positive("density", density)
        self.young = _positive("young", young)
        if (shear is None) == (poisson is None):
            raise ValueError("Rod: give exactly one of shear (modulus G, Pa) and poisson (ν), "
                             f"found shear={shear!r}, poisson={poisson!r}")
        if poisson is not None:
            nu = float(poisson)
            if not (-1.0 < nu <= 0.5):
                raise ValueError(f"Rod: poisson must be in (-1, 0.5], found {poisson!r}")
            shear = self.young / (2.0 * (1.0 + nu))
        self.shear = _positive("shear", shear)
        self.shear_factor = _positive("shear_factor", shear_factor)
        self.viscosity = _positive("viscosity", viscosity, allow_zero=True)
        self._xi0 = self._reference(reference_strain)
        if modes is None:
            modes = {name: Legendre(2) for name in COMPONENTS}
        self.basis = StrainBasis(modes)
        # fail now, naming the dimension, rather than inside a simulation
        self.mass_density(np.linspace(0.0, self.length, 5))

    def _reference(self, value):
        if value is None:
            return STRAIGHT.copy()
        if callable(value):
            return value
        xi0 = np.asarray(value, dtype=np.float64)
        if xi0.shape != (6,) or not np.all(np.isfinite(xi0)):
            raise ValueError(f"Rod: reference_strain must be 6 finite numbers (stretch, shear_y, "
                             f"shear_z, torsion, bend_y, bend_z) or a function of X, found {value!r}")
        return xi0

    # --- fields along X -------------------------------------------------------------------

    def reference_strain(self, X):
        """ξ₀ at X (k,): (k, 6)."""
        X = np.atleast_1d(np.asarray(X, dtype=np.float64))
        if not callable(self._xi0):
            return np.tile(self._xi0, (X.shape[0], 1))
        out = np.array([np.asarray(self._xi0(x), dtype=np.float64) for x in X])
        if out.shape != (X.shape[0], 6) or not np.all(np.isfinite(out)):
            raise ValueError("Rod: reference_strain(X) must return 6 finite numbers, found "
                             f"{out[0] if out.ndim == 2 else out!r}")
        return out

    def _geometry(self, X):
        X = np.atleast_1d(np.asarray(X, dtype=np.float64))
        A = np.asarray(self.section.area(X), dtype=np.float64)
        Iy, Iz = (np.asarray(v, dtype=np.float64) for v in self.section.second_moments(X))
        J = np.asarray(self.section.torsion_constant(X), dtype=np.float64)
        return X, A, Iy, Iz, J

    @staticmethod
    def _diagonal(columns):
        columns = np.stack(columns, axis=-1)
        out = np.zeros(columns.shape + (6,))
        out[:, range(6), range(6)] = columns
        return out

    def mass_density(self, X):
        """𝓜(X) (k, 6, 6) (kg/m on the linear block, kg m on the angular block)."""
        _, A, Iy, Iz, _ = self._geometry(X)
        r = self.density
        return self._diagonal([r * A, r * A, r * A, r * (Iy + Iz), r * Iy, r * Iz])

    def hooke(self, X):
        """Σ(X) = diag(EA, κGA, κGA, GJ, EI_y, EI_z) (k, 6, 6) (N, N m²)."""
        _, A, Iy, Iz, J = self._geometry(X)
        E, G, k = self.young, self.shear, self.shear_factor
        return self._diagonal([E * A, k * G * A, k * G * A, G * J, E * Iy, E * Iz])

    def viscous(self, X):
        """Υ(X) = μ diag(3A, A, A, J, 3I_y, 3I_z) (k, 6, 6) (N s, N m² s)."""
        _, A, Iy, Iz, J = self._geometry(X)
        m = self.viscosity
        return self._diagonal([3 * m * A, m * A, m * A, m * J, 3 * m * Iy, 3 * m * Iz])

    def mass(self):
        """The rod's mass ∫ ρ A dX (kg), by 10-point Gauss quadrature on 8 pieces."""
        from locodyn.cosserat.strain import gauss_legendre

        X, w = gauss_legendre(8, self.length, points=10)
        return float(w @ (self.density * np.asarray(self.section.area(X))))

    def __repr__(self):
        return (f"Rod(length={self.length!r}, section={self.section!r}, density={self.density!r}, "
                f"young={self.young!r}, shear={self.shear!r}, modes={self.basis!r})")
