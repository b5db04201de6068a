"""locodyn: locomotion dynamics of bio-inspired mobile multibody systems.

Conventions: SI units; poses are body frames in the world; twists and wrenches are ordered
(linear, angular) and the base twist is expressed in the base frame; quaternions are (w, x, y, z).
"""

__version__ = "0.1.0"

from locodyn.algorithms import (
    aba,
    center_of_mass,
    centroidal_momentum,
    centroidal_momentum_matrix,
    crba,
    forward_kinematics,
    frame_jacobian,
    frame_pose,
    generalized_gravity,
    kinetic_energy,
    locomotion_dynamics,
    LocomotionResult,
    nonlinear_effects,
    potential_energy,
    rnea,
)
from locodyn.errors import ModelError
from locodyn.model import Model, ModelBuilder, load_urdf
from locodyn.model.builtin import available as available_models, load

__all__ = [
    "Model",
    "ModelBuilder",
    "ModelError",
    "__version__",
    "aba",
    "available_models",
    "center_of_mass",
    "centroidal_momentum",
    "centroidal_momentum_matrix",
    "crba",
    "forward_kinematics",
    "frame_jacobian",
    "frame_pose",
    "generalized_gravity",
    "kinetic_energy",
    "load",
    "load_urdf",
    "locomotion_dynamics",
    "LocomotionResult",
    "nonlinear_effects",
    "potential_energy",
    "rnea",
]
