"""Added (virtual) mass per unit length along a soft rod in an ideal fluid (strip theory).

A rod moving in an ideal fluid at rest carries the fluid's kinetic energy with it: per unit
length, in the section frame ((linear, angular) order, like the rigid 𝓜), a symmetric positive
semi-definite 𝓐(X) (6, 6) (blocks kg/m, kg m/m, kg m²/m) with T_fluid = ½ ∫ ηᵀ 𝓐 η dX. The
soft-rod dynamics (:func:`~locodyn.cosserat.dynamics.simulate_soft`, ``added_mass=``) then uses
𝓜 + 𝓐 in the mass matrix and in the Kirchhoff bias (Jᵀ(𝓜' η̇ − ad_ηᵀ 𝓜' η), valid for any
symmetric 𝓜'), the rigid 𝓜 alone in the weight and the mass records.

:func:`section_added_mass` is the strip-theory 𝓐 of the rod's own sections (each section an
infinite cylinder of that section moving in its own plane; no axial added mass), that of
:func:`locodyn.fluid.section_added_mass` turned to the rod's frames (its link runs along z, the
rod's centreline along the section's x): for an ellipse of semi-axes a along y and b along z
(:class:`~locodyn.cosserat.sections.Elliptic`),

    𝓐 = C_a ρ_f π diag(0, b², a², (a² − b²)²/8, 0, 0)

(motion along y meets the width 2b across it, along z the width 2a; the roll term is the
ellipse's, 0 for a circle of radius r: diag(0, r², r², 0, 0, 0)). A rectangle (width w along y,
height h along z) is given the added mass of the ellipse of semi-axes (w/2, h/2), as
:func:`~locodyn.cosserat.loads.semi_axes` does for the imposed-strain model: exact for a thin
plate (h → 0: ρ_f π (w/2)² across it), an underestimate for a thick one (a square's tabulated
coefficient is about 1.5 times its inscribed circle's).
"""

from __future__ import annotations

import math

import numpy as np

from locodyn.cosserat._checks import finite_number

#: symmetry of an added mass: |A − Aᵀ| ≤ SYMMETRY_RTOL · max |A| (round-off of a user's matrix)
SYMMETRY_RTOL = 1e-12
#: positive semi-definiteness: the smallest eigenvalue ≥ −PSD_RTOL · max |A|
PSD_RTOL = 1e-12


def section_added_mass(rod, fluid_density, coefficient=1.0):
    """The strip-theory added mass per unit length of ``rod``'s sections in a fluid of density
    ``fluid_density`` (kg/m³), scaled by the added-mass coefficient C_a = ``coefficient`` (≥ 0;
    1 for potential flow): a callable X (k,) (m) -> (k, 6, 6) 𝓐(X) in the section frame (kg/m on
    the linear block, kg m on the angular block), for ``simulate_soft(..., added_mass=...)``.

    Circular section of radius r: C_a ρ_f π r² on y and z, 0 along x (axial) and in roll.
    Elliptic (a along y, b along z): C_a ρ_f π (b² on y, a² on z, roll (a² − b²)²/8).
    Rectangular (w along y, h along z): the ellipse of semi-axes (w/2, h/2) (see the module).
    """
    from locodyn.cosserat.rod import Rod
    from locodyn.cosserat.sections import Circular, Elliptic, Rectangular

    if not isinstance(rod, Rod):
        raise ValueError(f"section_added_mass: rod must be a locodyn.cosserat.Rod, found {rod!r}")
    rho = finite_number("section_added_mass: fluid_density (kg/m³)", fluid_density)
    ca = finite_number("section_added_mass: coefficient", coefficient)
    if rho < 0.0:
        raise ValueError(f"section_added_mass: fluid_density (kg/m³) must be ≥ 0, found "
                         f"{fluid_density!r}")
    if ca < 0.0:
        raise ValueError(f"section_added_mass: coefficient must be ≥ 0, found {coefficient!r}")
    section = rod.section
    if not isinstance(section, (Circular, Elliptic, Rectangular)):
        raise ValueError(f"section_added_mass: the rod's section must be Circular, Elliptic or "
                         f"Rectangular, found {section!r}; pass added_mass as a (6, 6) matrix or "
                         f"a function of X instead")
    scale = ca * rho * math.pi

    def density(X):
        from locodyn.cosserat.loads import semi_axes

        a, b = semi_axes(rod, X)  # semi-axes along y and z (m)
        out = np.zeros((a.shape[0], 6, 6))
        # 𝓐 = C_a ρ_f π diag(0, b², a², (a² − b²)²/8, 0, 0)  (strip theory, section frame)
        out[:, 1, 1] = scale * b * b
        out[:, 2, 2] = scale * a * a
        out[:, 3, 3] = scale * (a * a - b * b) ** 2 / 8.0
        return out

    density.__doc__ = (f"strip-theory added mass of {section!r} in a fluid of density "
                       f"{rho:g} kg/m³, C_a = {ca:g}: X (k,) -> (k, 6, 6)")
    return density


def _check_matrix(label, A, where):
    """A (6, 6) or (k, 6, 6) finite, symmetric, positive semi-definite, else a ValueError."""
    if not np.all(np.isfinite(A)):
        raise ValueError(f"{label} must be finite, found non-finite entries{where}")
    top = max(np.abs(A).max(), np.finfo(float).tiny)
    asym = np.abs(A - np.swapaxes(A, -1, -2)).max()
    if asym > SYMMETRY_RTOL * top:
        raise ValueError(f"{label} must be symmetric, found |A − Aᵀ| = {asym:.3g}{where}")
    low = np.linalg.eigvalsh(0.5 * (A + np.swapaxes(A, -1, -2))).min()
    if low < -PSD_RTOL * top:
        raise ValueError(f"{label} must be positive semi-definite, found the eigenvalue "
                         f"{low:.3g}{where}")


def added_mass_density(added_mass, X, label="simulate_soft: added_mass"):
    """𝓐 at the arc lengths X (k,) as a (k, 6, 6) float array, checked: ``added_mass`` is a
    (6, 6) matrix (constant along X) or a callable X (k,) -> (k, 6, 6); symmetric, positive
    semi-definite, finite (a ValueError naming ``label`` otherwise)."""
    X = np.asarray(X, dtype=np.float64)
    expected = ("a symmetric positive semi-definite (6, 6) matrix per unit length (section frame, "
                "(linear, angular): kg/m, kg m/m, kg m²/m) or a function X (k,) -> (k, 6, 6)")
    if callable(added_mass):
        try:
            out = np.asarray(added_mass(X.copy()), dtype=np.float64)
        except (TypeError, ValueError) as error:
            raise ValueError(f"{label}: the function must return (k, 6, 6) numbers, it raised "
                             f"{error!r}") from None
        if out.shape != (X.shape[0], 6, 6):
            raise ValueError(f"{label} must be {expected}: the function returned the shape "
                             f"{out.shape} for X of shape {X.shape}")
        _check_matrix(label, out, f" (the function's value at {X.shape[0]} arc lengths)")
        return np.ascontiguousarray(out)
    try:
        A = np.asarray(added_mass, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{label} must be {expected}, found {added_mass!r}") from None
    if A.shape != (6, 6):
        raise ValueError(f"{label} must be {expected}, found the shape {A.shape}")
    _check_matrix(label, A, "")
    return np.ascontiguousarray(np.broadcast_to(A, (X.shape[0], 6, 6)))


__all__ = ["added_mass_density", "section_added_mass"]
