"""External wrench models: a function of time, body poses and body twists returning one wrench
per body (body frame, at the body origin, (force N, torque N m)).

``Gravity``, ``ViscousDrag``, ``QuadraticDrag`` (Morison drag on slender links),
``ResistiveForceTheory`` (slender bodies at low Reynolds number), ``LighthillTail`` (the
reactive force of the fluid leaving a swimmer's tail, Lighthill 1971) and ``Ground`` (compliant
contact with isotropic or anisotropic Coulomb friction, or LuGre friction with a state of its
own: stiction and the Stribeck effect) each have a compiled form (an instruction
of a program run by :func:`evaluate_forces` inside the simulator's compiled loop) and a Python
form. The two linear drag laws also give their damping matrices (``damping_matrices(model)``,
f_i = −C_i ν_i), which :func:`locodyn.viscous_connection` reads. Pass them to
:func:`locodyn.simulate` (``forces=[...]``), or bind them to a model with :func:`bind_forces` to
get a callable ``f(t, W_H_B, B_v_B) -> (nb, 6)`` (and ``.evaluate`` for the contact table and
the potential energy). Plain Python callables of that signature are accepted by
:func:`locodyn.simulate` as well (its slow path).
"""

from locodyn.forces.base import ForceModel
from locodyn.forces.bound import BoundForces, bind_forces
from locodyn.forces.drag import ViscousDrag
from locodyn.forces.evaluate import evaluate_forces
from locodyn.forces.gravity import Gravity
from locodyn.forces.ground import AnisotropicFriction, Ground
from locodyn.forces.lighthill import LighthillTail
from locodyn.forces.lugre import LuGre
from locodyn.forces.quadratic_drag import QuadraticDrag
from locodyn.forces.resistive import ResistiveForceTheory

__all__ = ["AnisotropicFriction", "BoundForces", "ForceModel", "Gravity", "Ground", "LighthillTail", "LuGre",
           "QuadraticDrag", "ResistiveForceTheory", "ViscousDrag", "bind_forces", "evaluate_forces"]
