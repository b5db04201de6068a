"""Cosserat rods: continuous mobile multibody systems (the talk's part III).

Rigid bodies become cross-sections, joint coordinates the strain field ξ(X), inter-body wrenches
the stress field Λ(X). :class:`Rod` holds the geometry, material and strain modes;
:mod:`~locodyn.cosserat.strain` the components, the locomotion-mode table and the mode bases.
"""

from locodyn.cosserat.rod import STRAIGHT, Rod
from locodyn.cosserat.trajectory import RodTrajectory
from locodyn.cosserat.sections import Circular, Elliptic, Rectangular, Section
from locodyn.cosserat.strain import (
    COMPONENTS,
    LOCOMOTION_MODES,
    Basis,
    Functions,
    Legendre,
    PiecewiseConstant,
    PiecewiseLinear,
    StrainBasis,
    gauss_legendre,
)

__all__ = [
    "COMPONENTS", "LOCOMOTION_MODES", "STRAIGHT", "Basis", "Circular", "Elliptic", "Functions",
    "Legendre", "PiecewiseConstant", "PiecewiseLinear", "Rectangular", "Rod", "RodTrajectory", "Section",
    "StrainBasis", "gauss_legendre",
]
