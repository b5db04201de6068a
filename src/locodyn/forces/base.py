"""External wrench models: the common interface and the op-code layout of a force program.

A force model maps the time t (s), the body poses and the body twists to one external wrench
per body, in the body frame at the body origin, ordered (force N, torque N m): the ``fext``
(nb, 6) of the dynamics algorithms. It has two forms that compute the same numbers:

* a **compiled form**, one instruction of an op-code program evaluated by the Numba kernel
  :func:`locodyn.forces.evaluate.evaluate_forces` inside a rollout (no Python call);
* a **Python form**, :meth:`ForceModel.wrenches`, in plain NumPy (the reference).

Most models need the model's data (the weight needs the masses, a contact the geometry), so a
list of force models is turned into numbers for one model by
:func:`locodyn.forces.bind_forces` (module :mod:`locodyn.forces.bound`).

Program layout (:mod:`locodyn.program_layout`): ``ops`` (int64) = ``[K, (code, offset, arg0,
arg1) × K, s_0, …, s_K]``; ``params`` (float64) holds each instruction's numbers from its
``offset``. ``arg0`` is the number of contact rows the instruction writes (0 for a model without
contact points) and ``arg1`` its first row in the program's contact table; instruction k's own
state (below) is entries s_k … s_{k+1} − 1 of the program's state vector, s_K their number: all
set by ``bind_forces``. The codes are listed in :mod:`locodyn.forces.evaluate`; a new model is a
module of its own (code, kernel, class) plus one branch there.

State of its own: a model may carry state z that the integrator carries with q and v (the
bristle deflections of a LuGre friction contact). Its kernel reads its entries of ``state`` and
writes their time derivatives ż into the same entries of ``rate``; z starts at zero at the
start of a simulation and is recorded (``Trajectory.force_state``).

What a kernel sees (the force stage of :mod:`locodyn.sim.stage`): t; the body poses W_R_B
(nb, 3, 3), W_p_B (nb, 3) and twists B_v_B (nb, 6), computed once per integrator stage and
shared by every model, and its state; it *adds* its wrenches to ``out`` (nb, 6), its
conservative potential energy (J) to ``energy[0]``, writes its contact rows
(:data:`CONTACT_WIDTH` numbers each) into ``contacts`` and its state's rate into ``rate``. The power a model exchanges needs no code of its own: the stage computes
P = Σ_i f_iᵀ ν_i of the total external wrenches, and the integrator carries its work.
"""

from __future__ import annotations

import numpy as np
from numba import njit

# ops = [K, (code, offset, arg0 = contact rows, arg1 = first contact row) × K, state offsets (K + 1)]
HEADER = 1

#: a contact row (world frame): point x (3, m), normal force N n (3, N), friction force (3, N),
#: tangential slip velocity of the body's material point at x (3, m/s)
CONTACT_WIDTH = 12
C_POINT, C_NORMAL, C_FRICTION, C_SLIP = 0, 3, 6, 9


class ForceModel:
    """Base class of the compiled external wrench models (gravity, drag, ground, fluid).

    Subclasses define :meth:`instruction` (the compiled form) and :meth:`wrenches` (the Python
    form); both return body-frame wrenches at the body origins, (force, torque). A model with
    a potential (gravity, contact springs) also defines :meth:`potential_energy`.
    """

    def instruction(self, model) -> tuple[int, np.ndarray, int, int]:
        """(code, params (float64), number of contact rows, number of state entries) of this
        model's instruction (0 and 0 for a model without contact points or state)."""
        raise NotImplementedError

    def wrenches(self, model, t, W_H_B, B_v_B) -> np.ndarray:
        """The wrenches (nb, 6) on the bodies of ``model`` at time t (s), for the body poses
        W_H_B (nb, 4, 4) in the world and the body twists B_v_B (nb, 6) (linear m/s, angular
        rad/s) in the body frames; each wrench (N, N m) in its body frame at the body origin."""
        raise NotImplementedError

    def potential_energy(self, model, t, W_H_B) -> float:
        """The potential energy (J) of the conservative part of the model at the poses W_H_B
        (0 for a purely dissipative model)."""
        return 0.0


@njit(cache=True, inline="always")
def add_point_force(out, i, x0, x1, x2, f0, f1, f2):
    """out[i] += (f, x × f): the wrench at body i's origin of the force f (N) applied at the
    point x (m), both in body i's frame — how every kernel adds a force."""
    out[i, 0] += f0
    out[i, 1] += f1
    out[i, 2] += f2
    out[i, 3] += x1 * f2 - x2 * f1
    out[i, 4] += x2 * f0 - x0 * f2
    out[i, 5] += x0 * f1 - x1 * f0


def com_table(model) -> np.ndarray:
    """(nb, 4): per body its mass m (kg) and CoM c (3,) (m, body frame), the data the
    CoM-attached models read."""
    return np.column_stack([model.masses, model.coms]).astype(np.float64)


def as_vector3(label, value) -> np.ndarray:
    """``value`` as a finite (3,) float64 array, else a ValueError naming ``label``."""
    a = np.asarray(value, dtype=np.float64)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{label} must be 3 finite numbers, found {value!r}")
    return a


def as_nonnegative(label, value) -> float:
    """``value`` as a finite float ≥ 0, else a ValueError naming ``label``."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{label} must be a finite number ≥ 0, found {value!r}") from None
    if not np.isfinite(x) or x < 0.0:
        raise ValueError(f"{label} must be a finite number ≥ 0, found {value!r}")
    return x


def as_positive(label, value) -> float:
    """``value`` as a finite float > 0, else a ValueError naming ``label``."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{label} must be a finite number > 0, found {value!r}") from None
    if not np.isfinite(x) or x <= 0.0:
        raise ValueError(f"{label} must be a finite number > 0, found {value!r}")
    return x
