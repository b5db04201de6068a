"""A list of force models bound to one Model: the compiled program and its Python twin."""

from __future__ import annotations

import numpy as np

from locodyn.algorithms.kinematics import body_twists, forward_kinematics, local_transforms
from locodyn.forces.base import CONTACT_WIDTH, ForceModel
from locodyn.forces.evaluate import evaluate_forces
from locodyn.model.state_table import kernel_tables


class BoundForces:
    """Force models bound to a Model: the program ``(ops, params)`` evaluated by
    :func:`~locodyn.forces.evaluate.evaluate_forces`, and the Python form as ``__call__``.

    Attributes:
        model: the Model; models: the tuple of ForceModel; ops (int64), params (float64);
        ncontacts: rows of the program's contact table (contact points of all its models);
        nstate: entries of the program's state vector (the models' own state, e.g. LuGre's
            bristles), zero at the start of a simulation.
    """

    def __init__(self, model, models, ops, params, ncontacts, nstate=0):
        self.model = model
        self.models = tuple(models)
        self.ops = ops
        self.params = params
        self.ncontacts = ncontacts
        self.nstate = nstate

    def __call__(self, t, W_H_B, B_v_B) -> np.ndarray:
        """Σ of the models' wrenches (nb, 6) (Python form), body frames, at the body origins."""
        out = np.zeros((self.model.nbodies, 6))
        for m in self.models:
            out += m.wrenches(self.model, float(t), np.asarray(W_H_B), np.asarray(B_v_B))
        return out

    def potential_energy(self, t, W_H_B) -> float:
        """Σ of the models' potential energies (J) (Python form)."""
        return float(sum(m.potential_energy(self.model, float(t), np.asarray(W_H_B)) for m in self.models))

    def evaluate(self, t, W_H_B, B_v_B, state=None):
        """The compiled program at (t, W_H_B (nb, 4, 4), B_v_B (nb, 6)) and the models' state
        (nstate,) (zero if None): (wrenches (nb, 6), contact table (ncontacts, CONTACT_WIDTH),
        potential energy J, the state's rate (nstate,))."""
        W_H_B = np.asarray(W_H_B, dtype=np.float64)
        out = np.empty((self.model.nbodies, 6))
        contacts = np.zeros((self.ncontacts, CONTACT_WIDTH))
        energy = np.zeros(1)
        state = self._state(state)
        rate = np.zeros(self.nstate)
        evaluate_forces(self.ops, self.params, float(t), np.ascontiguousarray(W_H_B[:, :3, :3]),
                        np.ascontiguousarray(W_H_B[:, :3, 3]), np.ascontiguousarray(B_v_B, dtype=np.float64),
                        out, contacts, energy, state, rate)
        return out, contacts, float(energy[0]), rate

    def _state(self, state) -> np.ndarray:
        if state is None:
            return np.zeros(self.nstate)
        z = np.ascontiguousarray(state, dtype=np.float64)
        if z.shape != (self.nstate,):
            raise ValueError(f"state: expected the force models' state, shape ({self.nstate},), found {z.shape}")
        return z

    def at(self, q, v, t=0.0, state=None) -> np.ndarray:
        """The wrenches (nb, 6) at the state (q (nq,), v (nv,)), time t (s) and force-model state
        (nstate,) (zero if None), from the compiled program: the ``fext`` of
        :func:`locodyn.locomotion_dynamics`, :func:`locodyn.aba`, :func:`locodyn.rnea` for these
        force models (body frames, at the body origins)."""
        model = self.model
        q = np.asarray(q, dtype=np.float64)
        v = np.asarray(v, dtype=np.float64)
        if q.shape != (model.nq,) or v.shape != (model.nv,):
            raise ValueError(f"BoundForces.at: expected q ({model.nq},) and v ({model.nv},) for model "
                             f"{model.name!r}, found {q.shape} and {v.shape}")
        # (a model with Cosserat segments: on its state table at (q, v))
        ints, reals = kernel_tables(model, q, v)
        P_R_B, P_p_B = local_transforms(ints, reals, q)
        return self.compiled(t, forward_kinematics(model, q), body_twists(ints, reals, P_R_B, P_p_B, v), state)

    def compiled(self, t, W_H_B, B_v_B, state=None) -> np.ndarray:
        """The wrenches (nb, 6) from the compiled program (see :meth:`evaluate`)."""
        return self.evaluate(t, W_H_B, B_v_B, state)[0]

    def __repr__(self):
        return f"BoundForces({self.model.name!r}, {list(self.models)})"


def bind_forces(model, models) -> BoundForces:
    """The program of ``models`` (ForceModel instances, or one) for ``model``: their
    instructions concatenated, each contact model given its rows of the contact table."""
    if isinstance(models, ForceModel):
        models = (models,)
    table, chunks, offset, rows, states = [], [], 0, 0, [0]
    for m in models:
        if not isinstance(m, ForceModel):
            raise TypeError(f"forces: expected a ForceModel, found {type(m).__name__}")
        code, params, ncontacts, nstate = m.instruction(model)
        params = np.ascontiguousarray(params, dtype=np.float64).reshape(-1)
        table.append((code, offset, ncontacts, rows))
        chunks.append(params)
        offset += params.shape[0]
        rows += ncontacts
        states.append(states[-1] + nstate)
    ops = np.array([len(table)] + [x for row in table for x in row] + states, dtype=np.int64)
    params = np.concatenate(chunks) if chunks else np.zeros(0)
    return BoundForces(model, models, ops, params, rows, states[-1])
