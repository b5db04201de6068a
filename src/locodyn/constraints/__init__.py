"""Ideal kinematic constraints: wheels, rings, anchorages, loop closures, couplings; their rank
classes, the kinematic connection, and the constrained dynamics (``docs/constraints.md``)."""

from locodyn.constraints.builtin import builtin_constraints
from locodyn.constraints.classify import Classification, classify
from locodyn.constraints.connection import LocomotionKinematics, forward_locomotion_kinematics, kinematic_connection
from locodyn.constraints.descriptions import Anchor, Coupling, Loop, Ring, Wheel, row_labels
from locodyn.constraints.dynamics import ConstrainedDynamics, ConstraintForces, constrained_dynamics, constraint_forces
from locodyn.constraints.forces import ContactForce, contact_force_history, contact_forces
from locodyn.constraints.projection import Projected, project
from locodyn.constraints.reduced import ReducedDynamics, reduced_dynamics
from locodyn.constraints.rows import Residual, constraint_jacobian, constraint_residual

__all__ = ["Anchor", "Classification", "ContactForce", "ConstrainedDynamics", "ConstraintForces", "Coupling",
           "LocomotionKinematics", "Loop", "Projected", "ReducedDynamics", "Residual", "Ring", "Wheel", "builtin_constraints", "classify", "constrained_dynamics", "contact_force_history", "contact_forces",
           "constraint_forces", "constraint_jacobian", "constraint_residual", "forward_locomotion_kinematics",
           "kinematic_connection", "project", "reduced_dynamics", "row_labels"]
