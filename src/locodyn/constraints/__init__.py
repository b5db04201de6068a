"""Ideal kinematic constraints: wheels, rings, anchorages, loop closures, couplings
(``docs/constraints.md``)."""

from locodyn.constraints.descriptions import Anchor, Coupling, Loop, Ring, Wheel, row_labels
from locodyn.constraints.rows import Residual, constraint_jacobian, constraint_residual

__all__ = ["Anchor", "Coupling", "Loop", "Residual", "Ring", "Wheel", "constraint_jacobian",
           "constraint_residual", "row_labels"]
