"""Projection of a state onto the constraint manifold: the drift removal that Baumgarte terms only damp.

Position (holonomic rows, φ(q) = 0 of :func:`locodyn.constraint_residual`): Gauss–Newton steps
on the group, q ← q ⊕ δv with δv = −J_h⁺ φ (J_h the holonomic rows of J_c, dφ/dt = J_h v), the
minimum-norm correction. Velocity (every row): the kinetic-metric projection

    v' = argmin ½ (v' − v)ᵀ M (v' − v)  subject to  J_c v' = 0,   v' = v + M⁻¹ J_cᵀ λ,

the admissible velocity nearest to v in kinetic energy (solved as the multiplier problem of
:func:`locodyn.constrained_dynamics`, rank-revealing).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from locodyn.algorithms.crba import crba
from locodyn.constraints.dynamics import DEPENDENT_ROW_TOL, solve_multipliers
from locodyn.constraints.rows import constraint_jacobian, constraint_residual
from locodyn.errors import SingularModelError

#: Gauss–Newton stops when max |φ| ≤ PROJECTION_TOL (m, rad)
PROJECTION_TOL = 1e-13
#: and gives up after this many steps
PROJECTION_MAX_STEPS = 30


class Projected(NamedTuple):
    """A state on the constraint manifold.

    Attributes:
        q: (nq,) with max |φ(q)| ≤ PROJECTION_TOL. v: (nv,) with J_c(q) v = 0 (or None).
        steps: the Gauss–Newton steps taken. residual: max |φ(q)| at the end.
    """

    q: np.ndarray
    v: np.ndarray | None
    steps: int
    residual: float


def project(model, constraints, q, v=None) -> Projected:
    """Project q onto φ(q) = 0 and v onto J_c(q) v = 0 (module docstring).

    Args:
        model: the Model. constraints: a constraint or a sequence of them.
        q: configuration (nq,). v: velocity (nv,), or None (positions only).

    Returns:
        :class:`Projected` (q, v, steps, residual).

    Raises:
        SingularModelError: Gauss–Newton did not reach PROJECTION_TOL in PROJECTION_MAX_STEPS
            (q too far from the manifold, or no closed configuration nearby).
    """
    q = np.array(q, dtype=np.float64)
    steps = 0
    while True:
        res = constraint_residual(model, constraints, q)
        err = float(np.max(np.abs(res.phi))) if res.phi.size else 0.0
        if err <= PROJECTION_TOL:
            break
        if steps == PROJECTION_MAX_STEPS:
            raise SingularModelError(f"project: model {model.name!r}: the position residual is still {err:.3g} after "
                                     f"{steps} Gauss–Newton steps (tolerance {PROJECTION_TOL:g}): no closed "
                                     "configuration near q")
        Jh = constraint_jacobian(model, constraints, q)[0][res.rows]
        # δv = −J_h⁺ φ (minimum norm), q ← q ⊕ δv
        dv = -np.linalg.lstsq(Jh, res.phi, rcond=DEPENDENT_ROW_TOL)[0]
        q = model.integrate(q, dv, 1.0)
        steps += 1
    if v is None:
        return Projected(q, None, steps, err)
    v = np.asarray(v, dtype=np.float64)
    J, _ = constraint_jacobian(model, constraints, q)
    M = crba(model, q)
    # v' = v + M⁻¹ Jᵀ λ with J v' = 0: the multiplier problem M v' = M v + Jᵀ λ
    v_new = solve_multipliers(M, M @ v, J, np.zeros(J.shape[0]))[0]
    return Projected(q, v_new, steps, err)


__all__ = ["PROJECTION_MAX_STEPS", "PROJECTION_TOL", "Projected", "project"]
