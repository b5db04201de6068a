"""External wrench models: the common interface, the op-code layout and the binding to a model.

A force model maps the time t (s), the body poses and the body twists to one external wrench
per body, in the body frame at the body origin, ordered (force N, torque N m): the ``fext``
(nb, 6) of the dynamics algorithms. It has two forms that compute the same numbers:

* a **compiled form**, one or more instructions of an op-code program evaluated by the Numba
  kernel :func:`locodyn.forces.evaluate.evaluate_forces` inside a rollout (no Python call);
* a **Python form**, :meth:`ForceModel.wrenches`, in plain NumPy (the reference, and what a
  bound model's ``__call__`` runs).

Most models need the model's inertial data (the weight needs the masses), so a force model is
turned into numbers by :meth:`ForceModel.bind` (or :func:`bind_forces` for a list): the result,
a :class:`BoundForces`, holds the program ``(ops, params)`` and is callable as
``f(t, W_H_B, B_v_B) -> (nb, 6)`` — the same signature as a plain Python force callable, which
the simulator also accepts (its slow path).

Program layout (as for gait programs): ``ops`` (int64) = ``[K, (code, offset, arg0, arg1) × K]``,
each instruction adding its wrenches to the output; ``params`` (float64) holds each
instruction's numbers from its ``offset``. The codes are listed in
:mod:`locodyn.forces.evaluate`; a new model adds a code, a kernel and a branch there.
"""

from __future__ import annotations

import numpy as np

# ops = [K, (code, offset, arg0, arg1) × K]
HEADER, OP_WIDTH = 1, 4
O_CODE, O_OFFSET, O_ARG0, O_ARG1 = range(4)


class ForceModel:
    """Base class of the compiled external wrench models (gravity, drag, ground, fluid).

    Subclasses define :meth:`instruction` (the compiled form) and :meth:`wrenches` (the Python
    form); both return body-frame wrenches at the body origins, (force, torque).
    """

    def instruction(self, model) -> tuple[int, np.ndarray, int, int]:
        """(code, params (float64), arg0, arg1) of this model's instruction for ``model``."""
        raise NotImplementedError

    def wrenches(self, model, t, W_H_B, B_v_B) -> np.ndarray:
        """The wrenches (nb, 6) on the bodies of ``model`` at time t (s), for the body poses
        W_H_B (nb, 4, 4) in the world and the body twists B_v_B (nb, 6) (linear m/s, angular
        rad/s) in the body frames; each wrench (N, N m) in its body frame at the body origin."""
        raise NotImplementedError

    def bind(self, model) -> BoundForces:
        """This model for ``model``: a :class:`BoundForces` (program and callable)."""
        return bind_forces(model, (self,))


class BoundForces:
    """A list of force models bound to a Model: the program ``(ops, params)`` evaluated by
    :func:`~locodyn.forces.evaluate.evaluate_forces`, and the Python form as ``__call__``.

    Attributes:
        model: the Model; models: the tuple of ForceModel; ops (int64), params (float64).
    """

    def __init__(self, model, models, ops, params):
        self.model = model
        self.models = tuple(models)
        self.ops = ops
        self.params = params

    def __call__(self, t, W_H_B, B_v_B) -> np.ndarray:
        """Σ of the models' wrenches (nb, 6) (Python form), body frames, at the body origins."""
        out = np.zeros((self.model.nbodies, 6))
        for m in self.models:
            out += m.wrenches(self.model, float(t), np.asarray(W_H_B), np.asarray(B_v_B))
        return out

    def compiled(self, t, W_H_B, B_v_B) -> np.ndarray:
        """The same wrenches (nb, 6) from the compiled program."""
        from locodyn.forces.evaluate import evaluate_forces

        W_H_B = np.asarray(W_H_B, dtype=np.float64)
        out = np.empty((self.model.nbodies, 6))
        evaluate_forces(self.ops, self.params, float(t), np.ascontiguousarray(W_H_B[:, :3, :3]),
                        np.ascontiguousarray(W_H_B[:, :3, 3]), np.ascontiguousarray(B_v_B, dtype=np.float64),
                        out)
        return out

    def __repr__(self):
        return f"BoundForces({self.model.name!r}, {list(self.models)})"


def bind_forces(model, models) -> BoundForces:
    """Concatenate the instructions of ``models`` (ForceModel instances) for ``model``."""
    table, chunks, offset = [], [], 0
    for m in models:
        if not isinstance(m, ForceModel):
            raise TypeError(f"forces: expected a ForceModel, found {type(m).__name__}")
        code, params, arg0, arg1 = m.instruction(model)
        params = np.ascontiguousarray(params, dtype=np.float64).reshape(-1)
        table.append((code, offset, arg0, arg1))
        chunks.append(params)
        offset += params.shape[0]
    ops = np.array([len(table)] + [x for row in table for x in row], dtype=np.int64)
    params = np.concatenate(chunks) if chunks else np.zeros(0)
    return BoundForces(model, models, ops, params)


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
