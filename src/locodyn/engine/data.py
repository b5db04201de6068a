"""Data: a preallocated workspace of named arrays for one state of a Model (or a batch of them),
in the spirit of MuJoCo's mjData and Pinocchio's Data.

The Model stays static and immutable; a Data holds everything that changes with the state: the
inputs and outputs of the algorithms, the body kinematics computed once per stage and shared by
the force models and the articulated solve, the force models' contact rows, and each algorithm's
scratch. Make one per model (and per thread); the algorithms write into it, so a Data is not
shared by two calls running at once.
"""

from __future__ import annotations

import numpy as np

from locodyn.algorithms.crba import crba_workspace
from locodyn.algorithms.rnea import rnea_workspace
from locodyn.model.model import Model


class Data:
    """The workspace of one state of ``model`` (``batch=None``) or of a batch of ``batch`` states.

    One-state fields (float64 arrays, written in place — hold a copy to keep a value; SI units,
    twists and wrenches (linear, angular), poses of body frames):

    * inputs: ``q`` (nq,), ``v`` (nv,) (base twist in the base frame); ``qdd_in`` (nv,) the
      accelerations of the imposed joints and ``tau_in`` (nv,) the generalized forces of the
      passive ones (N, N m), for :func:`locodyn.engine.articulated`;
    * kinematics (:func:`locodyn.engine.kinematics`): ``P_R_B`` (nb, 3, 3), ``P_p_B`` (nb, 3)
      each body in its parent's frame (the base in the world); ``W_R_B`` (nb, 3, 3), ``W_p_B``
      (nb, 3) (m) each body in the world; ``B_v_B`` (nb, 6) each body's twist in its own frame;
    * forces (:func:`locodyn.engine.forces`): ``fext`` (nb, 6) external wrenches in the body
      frames at the body origins; ``contacts`` (n contact rows, CONTACT_WIDTH) the contact table
      of the force models (:mod:`locodyn.forces.base`); ``energy`` (1,) their potential energy (J);
      ``force_state`` (nz,) the force models' own state (input: LuGre's bristle deflections) and
      ``force_state_rate`` (nz,) its time derivative;
    * outputs: ``qdd`` (nv,) v̇ (aba, locomotion_dynamics, articulated); ``tau`` (nv,) τ (rnea,
      and the imposed joints' torques of locomotion_dynamics / articulated); ``wrenches`` (nb, 6)
      what each body's parent exerts on it, in its frame; ``M`` (nv, nv) the mass matrix (crba).

    A batched Data (``batch=B``) holds only the outputs, with a leading dimension B: ``tau``,
    ``qdd`` (B, nv), ``M`` (B, nv, nv); rnea, crba and aba then take a batch of B states (their
    parallel kernels allocate one scratch per chunk of states, not per state).

    Args:
        model: the Model.
        batch: None for one state, or the number of states B ≥ 1.
        forces: the compiled force models (``ld.forces.*`` instances) that
            :func:`locodyn.engine.forces` evaluates (one state only).
        imposed: names of the joints whose acceleration :func:`locodyn.engine.articulated`
            takes from ``qdd_in`` (the others are passive, with ``tau_in``), or ``"all"``: every
            joint (the locomotion problem). Default: none (forward dynamics, the ABA).
    """

    def __init__(self, model, *, batch=None, forces=(), imposed=()):
        if not isinstance(model, Model):
            raise TypeError(f"Data: expected a locodyn Model, found {type(model).__name__}")
        if batch is not None and (isinstance(batch, bool) or not isinstance(batch, (int, np.integer)) or batch < 1):
            raise ValueError(f"Data: batch must be None (one state) or an integer ≥ 1, found {batch!r}")
        self.model = model
        self.batch = None if batch is None else int(batch)
        nv, nb = model.nv, model.nbodies
        added = model.kernel_added is not None
        # a model with Cosserat segments: the state table the algorithms write per state
        # (locodyn.model.state_table), None otherwise
        self.state_table = None if model.kernel_segments is None else np.array(model.reals)
        if self.batch is not None:
            if forces or (imposed is not None and len(imposed)):
                raise ValueError("Data: forces= and imposed= belong to a one-state Data (batch=None)")
            B = self.batch
            self.tau, self.qdd = np.zeros((B, nv)), np.zeros((B, nv))
            self.M = np.zeros((B, nv, nv))
            return
        # the simulator's stage workspace and system (no gait), whose compiled stages the
        # functions of locodyn.engine run on this Data
        from locodyn.sim.simulate import _forces, _system
        from locodyn.sim.stage import make_work

        bound, python = _forces(model, forces)
        if python:
            raise TypeError(f"Data: forces must be compiled force models (locodyn.forces.*), found the callable "
                            f"{python[0]!r}; Python callables go to simulate(forces=...)")
        is_imposed = _imposed_joints(model, imposed)
        nj = model.nv - model.nv_base
        zeros = np.zeros(nj)
        self.forces = bound
        self.system = _system(model, None, (), is_imposed, bound, zeros, zeros, zeros, zeros)
        self.work = make_work(model.nq, nv, nb, 0, bound.ncontacts, added, bound.nstate)
        w = self.work
        self.q, self.v, self.qdd_in, self.tau_in, self.qdd, self.tau = w.q, w.v, w.qdd_in, w.tau_in, w.qdd, w.tau
        self.q[:] = model.neutral()
        self.v[:] = 0.0
        self.fext, self.wrenches, self.contacts, self.energy = w.fext, w.wrenches, w.contacts, w.energy
        self.force_state, self.force_state_rate = w.z, w.dz
        self.P_R_B, self.P_p_B, self.W_R_B, self.W_p_B, self.B_v_B = w.P_R_B, w.P_p_B, w.W_R_B, w.W_p_B, w.B_v_B
        self.M = np.zeros((nv, nv))
        # each algorithm's scratch: rnea's, crba's, the articulated solve's (the stage's own)
        self.rnea_scratch = rnea_workspace(nb, nb if added else 0)
        self.crba_scratch = crba_workspace(nb, nv, added)
        self.articulated_scratch = w.scratch
        self.all_passive = np.zeros(nb, dtype=np.bool_)

        self._masks = {}

    def check(self, model, who: str):
        """The Data's batch size (None for one state), after checking that it belongs to
        ``model``; ``who`` names the calling function in the error."""
        if model is not self.model:
            raise ValueError(f"{who}: data was made for model {self.model.name!r}, not for the model "
                             f"{model.name!r} given; make one with locodyn.Data(model)")
        return self.batch

    def imposed_mask(self, passive, build):
        """The (nb,) imposed-joint mask for the ``passive`` joint names, built once by
        ``build(model, passive)`` and kept (locomotion_dynamics on a Data)."""
        key = tuple(passive or ())
        mask = self._masks.get(key)
        if mask is None:
            mask = self._masks[key] = build(self.model, passive)
        return mask

    def __repr__(self):
        what = "one state" if self.batch is None else f"batch of {self.batch}"
        return f"Data({self.model.name!r}, {what})"


def _imposed_joints(model, imposed) -> np.ndarray:
    """(nv − nv_base,) bool per joint rate: the rates of the joints named in ``imposed`` (or all
    for ``"all"``) — one per one-dof joint, three per spherical joint."""
    from locodyn.model.joints import joint_rate_slots

    nj = model.nv - model.nv_base
    if isinstance(imposed, str) and imposed == "all":
        return np.ones(nj, dtype=np.bool_)
    if isinstance(imposed, str):
        imposed = (imposed,)
    mask = np.zeros(nj, dtype=np.bool_)
    slots = joint_rate_slots(model)
    for name in imposed or ():
        if name not in slots:
            raise ValueError(f"Data: imposed names a joint {name!r} that model {model.name!r} does not have; "
                             f"joints: {list(model.joint_names)}, or 'all'")
        mask[slots[name].start:slots[name].stop] = True
    return mask
