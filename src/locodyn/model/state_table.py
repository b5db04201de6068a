"""The state table: the packed model's real table written for one state, for the joints whose
motion subspace depends on q (a Cosserat segment, :mod:`locodyn.model.joints.cosserat_segment`).

The kernels read a joint's placement, subspace and bias through :mod:`locodyn.model.layout`'s
accessors. For a model with such joints, each state gets a copy of ``model.reals`` whose row of
each such body i holds

* P_R_J, P_p_J = placement_i · g_joint,i(q): the joint's own transform folded into its placement
  (the compiled ``joint_transform`` gives the kind the identity);
* motion_subspace = S_i(q) (6, k);
* joint_bias = Ṡ_i q̇ (6,), the body-frame term the kernels add to c_i = ν_i × S_i q̇ (Featherstone
  eq. 5.8 with a q-dependent S), for the bodies flagged VARIABLE_SUBSPACE.

Every kernel that reads only S and the transforms (kinematics, Jacobians, CRBA, the locked
inertia) is then exact at that state as it is; the RNEA and the articulated solve (aba,
locomotion_dynamics) add the bias. One per-state step for every algorithm, and the model's other
rows copied as they are (their results bit-identical to a model without segments). A batch of
states (q of shape (B, nq)) runs state by state (:func:`each_state_kernel_data`): one table,
rewritten per state, and the one-state kernel on it, so that each state's result is bit for bit
its one-state call's; the parallel batch kernels of the models without segments are not used
(nor changed) for them.
"""

import numpy as np
from numba import njit, types
from numba.extending import overload

from locodyn.model.joints.cosserat_segment import N_SCRATCH, write_state
from locodyn.model.layout import _BIAS, REAL_FIELDS, P_R_J, P_p_J, joint_nv, joint_q_start, joint_v_start

_S0 = REAL_FIELDS["motion_subspace"][0]
_ROT0 = REAL_FIELDS["P_R_J"][0]
_POS0 = REAL_FIELDS["P_p_J"][0]


#: length of :func:`write_state_table`'s scratch (float64): g_joint (9 + 3), S (36), the bias
#: (6), then :func:`~locodyn.model.joints.cosserat_segment.write_state`'s own
STATE_SCRATCH = 9 + 3 + 36 + 6 + N_SCRATCH


@njit(cache=True)
def write_state_table(ints, reals, bodies, params, q, v, out, scratch):
    """out (nb, N_STATE_REALS) = the state table of (q (nq,), v (nv,)) from the model's table
    ``reals`` and its segments (``bodies`` (ns,) int64, ``params`` (ns, N_PARAMS):
    ``Model.kernel_segments``). ``out`` may not be ``reals``; ``scratch`` (STATE_SCRATCH,)
    float64: no allocation."""
    nb, nc = reals.shape
    for i in range(nb):
        for c in range(nc):
            out[i, c] = reals[i, c]
    Rg = scratch[0:9].reshape((3, 3))
    pg = scratch[9:12]
    S = scratch[12:48].reshape((6, 6))
    bias = scratch[48:54]
    work = scratch[54:]
    for s in range(bodies.shape[0]):
        i = bodies[s]
        k = joint_nv(ints, i)
        write_state(params[s], q, joint_q_start(ints, i), v, joint_v_start(ints, i), k, Rg, pg, S, bias, work)
        # placement · g_joint: R = R_place R_g, p = p_place + R_place p_g
        for r in range(3):
            a0, a1, a2 = P_R_J(reals, i, 3 * r), P_R_J(reals, i, 3 * r + 1), P_R_J(reals, i, 3 * r + 2)
            for c in range(3):
                out[i, _ROT0 + 3 * r + c] = a0 * Rg[0, c] + a1 * Rg[1, c] + a2 * Rg[2, c]
            out[i, _POS0 + r] = P_p_J(reals, i, r) + a0 * pg[0] + a1 * pg[1] + a2 * pg[2]
        for r in range(6):
            for c in range(6):
                out[i, _S0 + 6 * r + c] = S[r, c] if c < k else 0.0
            out[i, _BIAS + r] = bias[r]


def refresh_state_table(ints, segments, q, v, table, scratch) -> None:
    """table ← the state table of (q (nq,), v (nv,)) for a model with Cosserat segments, whose
    ``segments`` = (the model's real table (nb, N_STATE_REALS), its segment bodies (ns,) int64,
    their parameter rows (ns, N_PARAMS)); nothing for ``segments`` None (a model without). In
    compiled code the choice is made at compile time, from the argument's type (an overload), so
    that the kernels of models without segments contain none of it. ``scratch``
    (STATE_SCRATCH,)."""
    if segments is not None:
        write_state_table(ints, segments[0], segments[1], segments[2], q, v, table, scratch)


@overload(refresh_state_table, inline="always")
def _refresh_state_table(ints, segments, q, v, table, scratch):
    if isinstance(segments, types.NoneType):
        return lambda ints, segments, q, v, table, scratch: None

    def refresh(ints, segments, q, v, table, scratch):
        write_state_table(ints, segments[0], segments[1], segments[2], q, v, table, scratch)
    return refresh


def state_kernel_data(model, q, v=None, out=None) -> tuple:
    """(ints, the state table, gravity) of ``model`` at q (nq,) and v (nv,) (zero when None: the
    kinematics and the CRBA need no bias), for the kernels in place of ``model.kernel_data``;
    ``out`` a preallocated table (``model.reals``'s shape, e.g. a Data's) or None to allocate."""
    ints, reals, gravity = model.kernel_data
    bodies, params = model.kernel_segments
    if out is None:
        out = np.empty_like(reals)
    if v is None:
        v = np.zeros(model.nv)
    write_state_table(ints, reals, bodies, params, q, v, out, np.empty(STATE_SCRATCH))
    return ints, out, gravity


def kernel_tables(model, q, v=None) -> tuple:
    """(ints, reals) for the kernels at q (nq,) (and v (nv,), for the bias Ṡ q̇): the model's own
    tables for a model without Cosserat segments (no copy), else its state table
    (:func:`state_kernel_data`, allocated)."""
    if model.kernel_segments is None:
        return model.kernel_data[:2]
    return state_kernel_data(model, q, v)[:2]


def each_state_kernel_data(model, q, v=None):
    """For a batch of states q (B, nq) (and v (B, nv), or None for zero rates): yields (k, (ints,
    the state table of state k, gravity)) for k = 0 … B − 1, one state after the other, the
    table written into one buffer (valid until the next step). The batched forms of the
    algorithms on a model with Cosserat segments run their one-state kernel on each: results bit
    for bit those of one call per state."""
    ints, reals, gravity = model.kernel_data
    bodies, params = model.kernel_segments
    table = np.empty_like(reals)
    scratch = np.empty(STATE_SCRATCH)
    zero = np.zeros(model.nv)
    for k in range(q.shape[0]):
        write_state_table(ints, reals, bodies, params, q[k], zero if v is None else v[k], table, scratch)
        yield k, (ints, table, gravity)


def require_constant_subspace(model, where: str) -> None:
    """Raise NotImplementedError when ``model`` has joints whose motion subspace depends on q (a
    Cosserat segment) and ``where`` (a function's name) does not take them yet; the message names
    the joints and what takes them."""
    segments = getattr(model, "segments", ())
    if not segments:
        return
    names = [model.joint_names[seg.body - 1] for seg in segments]
    raise NotImplementedError(
        f"{where}: model {model.name!r} has Cosserat segment joints {names}, whose motion subspace depends on q; "
        f"{where} does not support them yet. forward_kinematics, frame_pose, frame_jacobian, body twists, rnea, "
        f"nonlinear_effects, generalized_gravity, crba, aba, the centroidal quantities and energies, "
        f"locomotion_dynamics, locked_inertia, mechanical_connection, locked_damping, viscous_connection (one "
        f"state or a batch), simulate, the constraints, the engine stages, verify and the symbolic twin "
        f"(locodyn.symbolic) take them.")
