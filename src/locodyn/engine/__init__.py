"""The engine's workspace and stages: :class:`Data` (named arrays for one state of a Model, or a
batch) and the stage functions of the simulator's step, callable one by one on it.

    data = ld.Data(model, forces=[ld.forces.Ground(...)])
    data.q[:], data.v[:] = q, v
    ld.engine.kinematics(model, data)   # local and world poses, body twists
    ld.engine.forces(model, data, t)    # external wrenches, contact rows, potential energy
    ld.engine.articulated(model, data)  # v̇, τ, joint wrenches (hybrid dynamics)

The public algorithms take ``data=`` as well (``rnea``, ``crba``, ``aba``,
``locomotion_dynamics``): results go into the Data's arrays, on its scratch, with no allocation.
"""

from locodyn.engine.data import Data
from locodyn.engine.stages import articulated, forces, kinematics

__all__ = ["Data", "articulated", "forces", "kinematics"]
