"""Locomotion dynamics: imposed joint motions → net motion of the reference body and torques.

The recursive Newton–Euler locomotion algorithm of Boyer & Khalil (IEEE TRA 1998; Khalil,
Gallot & Boyer, IEEE TRO 2007), in the form of Featherstone's hybrid dynamics (2008, §9.2):

1. forward pass — body twists ν_i and the velocity-product accelerations c_i, with the base
   acceleration still unknown;
2. backward pass — the inertia of each body and of what it carries, accumulated leaf to root:
   through an *imposed* joint (q̈ known) the subtree is carried rigidly (the locked, composite
   inertia I^A_λ += I^A, bias p^A_λ += p^A + I^A (c + S q̈), all in the base frame); through a
   *passive* joint (τ known: zero, a spring–damper or a user law) it is articulated (ABA
   projection);
3. the reference body's Newton–Euler (Poincaré) equations  I^A_0 η̇ + p^A_0 = 0  give η̇;
4. forward pass — body accelerations, passive q̈, and the wrenches f_i = I^A_i a_i + p^A_i
   transmitted by each joint, whose projections S_iᵀ f_i are the imposed joints' torques.

O(n), and it never forms M(q). The base is itself a passive joint with zero torque (a free or
planar base); on a fixed base the algorithm reduces to hybrid inverse/forward dynamics. The
kernel is shared with ABA: :mod:`locodyn.algorithms.articulated`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from locodyn.algorithms._inputs import (
    ARTICULATED_DATA_SIGNATURE,
    EMPTY_FEXT,
    FastCall,
    as_fext,
    as_state,
    batch_size,
    with_added,
)
from locodyn.algorithms.articulated import (
    articulated_data_kernel,
    articulated_kernel,
    articulated_solve_called,
    articulated_workspace,
)
from locodyn.algorithms.singular import is_division_by_zero, singular_error
from locodyn.model.state_table import each_state_kernel_data, state_kernel_data


@njit(cache=True)
def hybrid_kernel(ints, reals, gravity, q, v, qdd_in, tau_in, imposed, fext, qdd, tau, wrenches, added):
    """Hybrid dynamics for one state.

    ``imposed`` (nb,) bool: body i's joint has a known acceleration qdd_in[iv:iv+nv_i]; else its
    generalized force tau_in[iv:iv+nv_i] is known (the base of a free/planar model is passive with
    τ = 0). Writes v̇ (nv,) into ``qdd`` (imposed entries copied), τ (nv,) into ``tau`` (passive
    entries copied), and the joint wrenches (nb, 6) — what the parent exerts on body i, in body i's
    frame, (force, torque) — into ``wrenches``. ``added``: the model's added inertias (nb, 36),
    or None for a model without (``Model.kernel_added``). The passes are those of the module
    docstring, computed by :func:`locodyn.algorithms.articulated.articulated_kernel`.
    """
    articulated_kernel(ints, reals, gravity, q, v, qdd_in, tau_in, imposed, fext, qdd, tau, wrenches, True, added)


@njit(cache=True)
def hybrid_into(ints, reals, gravity, P_R_B, P_p_B, v, qdd_in, tau_in, imposed, fext, qdd, tau, wrenches, scratch,
                added):
    """:func:`hybrid_kernel` from the joints' local transforms P_R_B (nb, 3, 3), P_p_B (nb, 3)
    of the state, computed once by the caller (the stage's kinematics), on preallocated scratch
    (``scratch`` = :func:`hybrid_scratch`'s arrays): no allocation, for the simulator's stages."""
    R_all, rows, IA, rigid = scratch
    articulated_solve_called(ints, reals, gravity, P_R_B, P_p_B, v, qdd_in, tau_in, imposed, fext, qdd, tau, wrenches, True,
                      R_all, rows, IA, rigid, added)


def hybrid_scratch(nb, nv, added):
    """The scratch arrays of :func:`hybrid_into` for nb bodies, nv dofs, with or without added
    inertia (:func:`locodyn.algorithms.articulated.articulated_workspace`)."""
    return articulated_workspace(nb, nv, added)


@njit(cache=True, parallel=True)
def hybrid_batch_kernel(ints, reals, gravity, q, v, qdd_in, tau_in, imposed, fext, qdd, tau, wrenches, added):
    """:func:`hybrid_kernel` over a batch (leading dimension), in parallel."""
    empty = np.zeros((0, 6))
    for k in prange(q.shape[0]):
        fk = fext[k] if fext.shape[0] > 0 else empty
        hybrid_kernel(ints, reals, gravity, q[k], v[k], qdd_in[k], tau_in[k], imposed, fk, qdd[k], tau[k],
                      wrenches[k], added)


#: the articulated kernel on a Data, through the signature aba's data= path uses (one compile)
_DATA = FastCall(articulated_data_kernel, ARTICULATED_DATA_SIGNATURE)
_DATA_ADDED = FastCall(articulated_data_kernel, with_added(ARTICULATED_DATA_SIGNATURE))


@dataclass(frozen=True)
class LocomotionResult:
    """What :func:`locomotion_dynamics` computes (a leading batch dimension when batched).

    Attributes:
        base_acc: η̇, derivative of the base twist in the base frame: (6,) (linear m/s², angular
            rad/s²) for a free base, (3,) (Vx', Vy', Ω') for a planar base, (0,) for a fixed base.
        joint_acc: q̈ of every joint (nv − nv_base,): the imposed values, and the computed
            accelerations of the passive joints.
        tau: generalized forces of every joint (nv − nv_base,) (N m or N): the torques the imposed
            joints need, and the given torques of the passive joints.
        wrenches: (nb, 6) wrench (force N, torque N m) that each body's parent exerts on it through
            its joint, in the body's frame; zero for a free base (nothing holds it).
        acceleration: the full v̇ (nv,) = [base_acc, joint_acc].
    """

    base_acc: np.ndarray
    joint_acc: np.ndarray
    tau: np.ndarray
    wrenches: np.ndarray
    acceleration: np.ndarray


def _imposed_mask(model, passive) -> np.ndarray:
    """(nb,) bool: True for the joints whose motion is imposed; the base is never imposed."""
    mask = np.ones(model.nbodies, dtype=np.bool_)
    mask[0] = model.base == "fixed"
    for name in passive or ():
        if name not in model.joint_names:
            raise ValueError(f"passive: model {model.name!r} has no joint {name!r}; joints: {list(model.joint_names)}")
        mask[model.joint_names.index(name) + 1] = False
    return mask


def locomotion_dynamics(model, q, v, joint_acc, fext=None, passive=None, passive_tau=None,
                        data=None) -> LocomotionResult:
    """Forward locomotion dynamics and inverse torque dynamics, by the recursive Newton–Euler
    locomotion algorithm (Boyer & Khalil), O(n).

    Knowing the joint motions (q, q̇, q̈ of the imposed joints), compute the net acceleration of
    the reference body and the joint torques.

    Args:
        model: the Model (free or planar base for locomotion; fixed works too). Each body's
            inertia is I_rigid + I_added (:meth:`~locodyn.Model.with_added_inertia`: a symmetric
            6×6 in the body frame, (linear, angular) order, kg, kg m, kg m²) — a body in a fluid,
            with its added mass, which has no weight.
        q: configuration (nq,); v: velocity (nv,) (base twist in the base frame).
        joint_acc: q̈ of the joints (nv − nv_base,), in joint order; entries of passive joints
            are ignored.
        fext: optional external wrenches (nb, 6), (force, torque) per body in the body frame.
        passive: names of the passive joints (their torque is given, their acceleration computed).
        passive_tau: torques of the joints (nv − nv_base,); only the passive joints' entries are
            read (default zero). Spring–damper and user laws are evaluated by the caller (see
            :mod:`locodyn.sim`) and passed here.
        data: optional :class:`locodyn.Data` of this model (one state): the inputs go into
            ``data.qdd_in``, ``data.tau_in`` and the results into ``data.qdd``, ``data.tau``,
            ``data.wrenches``, on the Data's scratch — the result's arrays are views of them,
            overwritten by the next call on that Data.

    Returns:
        LocomotionResult (batched when q has a leading batch dimension).

    Raises:
        SingularModelError: the passive part is singular at the state (the base or a passive
            joint meets no inertia along its motion: a subtree without inertia); the message
            names the joint and the reason.
    """
    if data is not None:
        return _locomotion_on_data(model, q, v, joint_acc, fext, passive, passive_tau, data)
    q = as_state(model, "q", q, model.nq)
    batch = batch_size(q)
    v = as_state(model, "v", v, model.nv, batch)
    nj = model.nv - model.nv_base
    joint_acc = as_state(model, "joint_acc", joint_acc, nj, batch)
    fext = as_fext(model, fext, batch)
    imposed = _imposed_mask(model, passive)
    lead = q.shape[:-1]
    qdd_in = np.zeros(lead + (model.nv,))
    qdd_in[..., model.nv_base:] = joint_acc
    tau_in = np.zeros(lead + (model.nv,))
    if passive_tau is not None:
        tau_in[..., model.nv_base:] = as_state(model, "passive_tau", passive_tau, nj, batch)
    qdd = np.empty(lead + (model.nv,))
    tau = np.empty(lead + (model.nv,))
    wrenches = np.empty(lead + (model.nbodies, 6))
    added = model.kernel_added
    try:
        if model.kernel_segments is not None and batch is not None:
            # Cosserat segments: the kernel on each state's table (locodyn.model.state_table)
            for k, tables in each_state_kernel_data(model, q, v):
                hybrid_kernel(*tables, q[k], v[k], qdd_in[k], tau_in[k], imposed,
                              fext[k] if fext.shape[0] > 0 else EMPTY_FEXT, qdd[k], tau[k], wrenches[k], added)
        elif batch is None:
            tables = model.kernel_data if model.kernel_segments is None else state_kernel_data(model, q, v)
            hybrid_kernel(*tables, q, v, qdd_in, tau_in, imposed, fext, qdd, tau, wrenches, added)
        else:
            hybrid_batch_kernel(*model.kernel_data, q, v, qdd_in, tau_in, imposed, fext, qdd, tau, wrenches, added)
    except (ZeroDivisionError, SystemError) as err:
        if not is_division_by_zero(err):
            raise
        raise singular_error(model, "locomotion_dynamics", q, imposed) from None
    nvb = model.nv_base
    return LocomotionResult(base_acc=qdd[..., :nvb], joint_acc=qdd[..., nvb:], tau=tau[..., nvb:],
                            wrenches=wrenches, acceleration=qdd)


def _locomotion_on_data(model, q, v, joint_acc, fext, passive, passive_tau, data) -> LocomotionResult:
    """:func:`locomotion_dynamics` for one state on a Data's arrays and scratch."""
    if data.check(model, "locomotion_dynamics") is not None:
        raise ValueError("locomotion_dynamics: data= takes a one-state Data (Data(model)), found a batched one")
    q = as_state(model, "q", q, model.nq, None)
    v = as_state(model, "v", v, model.nv, None)
    nvb, nj = model.nv_base, model.nv - model.nv_base
    imposed = data.imposed_mask(passive, _imposed_mask)
    data.qdd_in[:nvb] = 0.0
    data.qdd_in[nvb:] = as_state(model, "joint_acc", joint_acc, nj, None)
    data.tau_in[:] = 0.0
    if passive_tau is not None:
        data.tau_in[nvb:] = as_state(model, "passive_tau", passive_tau, nj, None)
    try:
        added = model.kernel_added
        call = _DATA if added is None else _DATA_ADDED
        tables = (model.kernel_data if model.kernel_segments is None
                  else state_kernel_data(model, q, v, data.state_table))
        call.fn(*tables, q, v, data.qdd_in, data.tau_in, imposed, as_fext(model, fext, None), data.qdd,
                data.tau, data.wrenches, True, *data.articulated_scratch, added)
    except (ZeroDivisionError, SystemError) as err:
        if not is_division_by_zero(err):
            raise
        raise singular_error(model, "locomotion_dynamics", q, imposed) from None
    return LocomotionResult(base_acc=data.qdd[:nvb], joint_acc=data.qdd[nvb:], tau=data.tau[nvb:],
                            wrenches=data.wrenches, acceleration=data.qdd)
