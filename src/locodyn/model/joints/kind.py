"""What a joint kind is: one record per kind, gathering everything kind-specific in one place.

The compiled parts of a kind cannot sit in a record a kernel reads (Numba dispatches on the
code, :mod:`locodyn.model.joints`), so each kind's module defines them by name: ``transform``
(g_joint(q)), ``integrate`` / ``difference`` (q ⊕ v dt and its inverse, for
:meth:`locodyn.Model.integrate`), and for the base kinds ``exp_step`` / ``dexp_inverse`` (the
group integrator's chart, :mod:`locodyn.sim.integrators`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable


@dataclass(frozen=True)
class JointKind:
    """A joint kind: its configuration space, motion subspace and transform, and its names.

    Attributes:
        code: the kind code the packed model stores (``joint_kind``, :mod:`locodyn.model.layout`).
        name: the builder's name (``ModelBuilder.add_body(joint=...)``, ``locodyn info``).
        nq, nv: its numbers of coordinates and of rates (0 for the Cosserat segment, whose k is
            per joint: the model's ``joint_nq`` / ``joint_nv``).
        base: True for the kinds that attach the base to the world (free, planar, fixed_base).
        subspace: ``subspace(axis (3,)) -> S (6, nv)``, the motion subspace in the body frame
            ((linear, angular) rows), constant in q — for every kind but the Cosserat segment,
            whose S(q) its module computes per state (:mod:`locodyn.model.state_table`).
        symbolic_transform: ``(axis, q, iq) -> (R (3, 3), p (3, 1))`` on CasADi expressions, the
            same g_joint(q) as the kind's compiled ``transform`` (for the symbolic twin).
        urdf, mjcf: its element type in URDF / MJCF, or None where it has none (the bases).
        rate_unit: "rad", "m" or "" (a multi-dof base): the unit of a one-dof joint's coordinate,
            for messages (the inertia it meets is in kg m² or kg).
        neutral: ``neutral() -> q (nq,)``, the kind's neutral configuration (identity pose, 0).
        random: ``random(rng, lower, upper) -> q (nq,)``, a random configuration: uniform in the
            joint's limits for a joint, the base's own law for a base (its limits are unused).
        variable_subspace: True for a kind whose S depends on q (the Cosserat segment): its
            size is per joint, its S(q), transform and bias come from its module through the
            state table (:mod:`locodyn.model.state_table`), not from ``subspace`` /
            ``symbolic_transform`` / the compiled dispatches, which it has not.
    """

    code: int
    name: str
    nq: int
    nv: int
    base: bool
    subspace: Callable
    symbolic_transform: Callable
    urdf: str | None = None
    mjcf: str | None = None
    rate_unit: str = ""
    neutral: Callable | None = None
    random: Callable | None = None
    variable_subspace: bool = False
