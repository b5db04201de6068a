"""locodyn: locomotion dynamics of bio-inspired mobile multibody systems.

Conventions: SI units; poses are body frames in the world; twists and wrenches are ordered
(linear, angular) and the base twist is expressed in the base frame; quaternions are (w, x, y, z).
"""

__version__ = "0.1.0"

import os as _os

# Batched calls run Numba prange loops on its OpenMP layer. OpenMP threads that spin while they
# wait make a parallel batch slower than one thread as soon as another process holds a core
# (measured: 2.5x slower on this 2-core machine under load); passive waiting costs nothing
# measurable on a batch. A value the user set is kept.
_os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

from locodyn.algorithms import (
    GeometricPhase,
    aba,
    center_of_mass,
    centroidal_momentum,
    centroidal_momentum_matrix,
    crba,
    forward_kinematics,
    frame_jacobian,
    frame_pose,
    generalized_gravity,
    geometric_phase,
    kinetic_energy,
    locked_inertia,
    locomotion_dynamics,
    mechanical_connection,
    LocomotionResult,
    nonlinear_effects,
    potential_energy,
    rnea,
    viscous_connection,
)
from locodyn.constraints import (
    classify,
    constrained_dynamics,
    constraint_forces,
    constraint_jacobian,
    constraint_residual,
    forward_locomotion_kinematics,
    kinematic_connection,
    reduced_dynamics,
)
from locodyn.errors import ModelError, ModelWarning, SingularModelError, UnknownNameError
from locodyn.model import Geometry, Model, ModelBuilder, load_urdf
from locodyn.model.builtin import available as available_models, load
from locodyn.sim import Trajectory, simulate
from locodyn.engine import Data
from locodyn import constraints, cosserat, engine, fluid, forces, gaits  # noqa: E402  (subpackages: locodyn.gaits.sinusoid, ...)



def __getattr__(name):
    # the scenario layer imports pydantic and tomli_w, the viewer reads its page files: only when used
    if name == "Scenario":
        from locodyn.scenarios import Scenario

        return Scenario
    if name == "write_viewer":
        from locodyn.viewer import write_viewer

        return write_viewer
    raise AttributeError(f"module 'locodyn' has no attribute {name!r}")


__all__ = [
    "Data",
    "GeometricPhase",
    "Scenario",
    "Geometry",
    "Model",
    "ModelBuilder",
    "ModelError",
    "ModelWarning",
    "SingularModelError",
    "UnknownNameError",
    "Trajectory",
    "__version__",
    "constraints",
    "cosserat",
    "engine",
    "fluid",
    "forces",
    "gaits",
    "aba",
    "available_models",
    "center_of_mass",
    "centroidal_momentum",
    "centroidal_momentum_matrix",
    "classify",
    "constrained_dynamics",
    "constraint_forces",
    "constraint_jacobian",
    "constraint_residual",
    "crba",
    "forward_kinematics",
    "forward_locomotion_kinematics",
    "frame_jacobian",
    "frame_pose",
    "generalized_gravity",
    "geometric_phase",
    "kinematic_connection",
    "kinetic_energy",
    "load",
    "load_urdf",
    "locked_inertia",
    "locomotion_dynamics",
    "LocomotionResult",
    "mechanical_connection",
    "nonlinear_effects",
    "potential_energy",
    "reduced_dynamics",
    "rnea",
    "simulate",
    "viscous_connection",
    "write_viewer",
]
