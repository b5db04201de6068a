"""Articulated body algorithm: forward dynamics v̇ = M⁻¹ (τ − b − g + Σ Jᵀ f_ext), O(n).

Featherstone (2008), Table 7.1, for joints of any number of dofs (the free base is a 6-dof
joint to the world), with (linear, angular) ordering and every quantity in the base frame
(:mod:`locodyn.algorithms.articulated`).
"""

import numpy as np
from numba import njit, prange

from locodyn.algorithms._inputs import (
    ADDED_STATE_SIGNATURE,
    ARTICULATED_DATA_SIGNATURE,
    STATE_SIGNATURE,
    EITHER,
    EMPTY_FEXT,
    F64,
    ND,
    FastCall,
    as_fext,
    as_state,
    batch_chunks,
    batch_size,
    sizes_match,
    with_added,
)
from locodyn.algorithms.articulated import (
    articulated_data_kernel,
    articulated_into,
    articulated_kernel,
    articulated_workspace,
)
from locodyn.algorithms.singular import is_division_by_zero, singular_error
from locodyn.model.layout import has_added_inertia, nbodies
from locodyn.model.state_table import each_state_kernel_data, state_kernel_data


@njit(cache=True)
def aba_kernel(ints, reals, gravity, q, v, tau, fext, qdd, added):
    """Write v̇ (nv,) for one state into ``qdd``; ``fext`` (nb, 6) body-frame wrenches or an
    empty (0, 6) array; ``added`` the added inertias (nb, 36) or None (``Model.kernel_added``).
    Returns False (computing nothing) when the sizes do not fit the model, or ``added`` is None
    for a model that has some.

    The articulated-body kernel (:mod:`locodyn.algorithms.articulated`, in the base frame) with
    every joint passive.
    """
    if not (sizes_match(ints, q, v) and tau.shape[0] == v.shape[0] and qdd.shape[0] == v.shape[0]):
        return False
    if added is None and has_added_inertia(ints):
        return False
    passive = np.zeros(nbodies(ints), dtype=np.bool_)
    unused = np.empty((0, 6))
    articulated_kernel(ints, reals, gravity, q, v, tau, tau, passive, fext, qdd, tau, unused, False, added)
    return True


@njit(cache=True)
def aba_run(ints, reals, gravity, q, v, tau, fext, qdd, added, start, stop):
    """v̇[k] for the states k, start ≤ k < stop, on one scratch; ``fext`` (batch, nb, 6) or
    empty (0, 0, 6); ``added`` as for :func:`aba_kernel` (the caller checked it)."""
    R_all, rows, IA, rigid = articulated_workspace(nbodies(ints), v.shape[1], added is not None)
    passive = np.zeros(nbodies(ints), dtype=np.bool_)
    empty = np.zeros((0, 6))
    for k in range(start, stop):
        fk = fext[k] if fext.shape[0] > 0 else empty
        articulated_into(ints, reals, gravity, q[k], v[k], tau[k], tau[k], passive, fk, qdd[k], tau[k],
                         empty, False, R_all, rows, IA, rigid, added)


@njit(cache=True, parallel=True)
def aba_batch_kernel(ints, reals, gravity, q, v, tau, fext, qdd, added, chunks):
    """v̇ (batch, nv) for a batch of states, in parallel: ``chunks`` runs of consecutive states
    (:func:`aba_run`; the parallel body stays one call, which keeps its compilation short)."""
    batch = q.shape[0]
    chunks = min(batch, chunks)
    for c in prange(chunks):
        aba_run(ints, reals, gravity, q, v, tau, fext, qdd, added, c * batch // chunks, (c + 1) * batch // chunks)


_empty = np.empty  # bound once: the fast path is counted in 10 ns steps
_FAST = FastCall(aba_kernel, STATE_SIGNATURE)
_FAST_ADDED = FastCall(aba_kernel, ADDED_STATE_SIGNATURE)
_DATA = FastCall(articulated_data_kernel, ARTICULATED_DATA_SIGNATURE)
_DATA_ADDED = FastCall(articulated_data_kernel, with_added(ARTICULATED_DATA_SIGNATURE))


def aba(model, q, v, tau, fext=None, data=None) -> np.ndarray:
    """Forward dynamics by the articulated body algorithm, O(n).

    Each body's inertia is I_rigid + I_added (:meth:`~locodyn.Model.with_added_inertia`: a
    symmetric 6×6 in the body frame, (linear, angular) order, kg, kg m, kg m²), in its
    Newton–Euler (Kirchhoff) equations f = I a + ν ×* (I ν); gravity acts on the rigid mass only.

    Args:
        model: the Model.
        q: configuration (nq,); v: velocity (nv,) (base twist in the base frame).
        tau: generalized forces (nv,) (N, N m; a free base's first 6 entries are a wrench
            applied to the base, in the base frame).
        fext: optional external wrenches (nb, 6), (force, torque) per body in the body frame.
        data: optional :class:`locodyn.Data` of this model: v̇ goes into ``data.qdd`` (which is
            returned) on the Data's scratch, with no allocation for float64 inputs; a batched
            Data takes a batch.

    Returns:
        v̇ (nv,) — for a free base, η̇ in the base frame first. Batches (leading dimension on
        q, v, tau, fext) give (batch, nv).

    Raises:
        SingularModelError: M(q) is singular at the state (a joint whose articulated inertia
            along its motion is zero: a moving subtree without inertia); the message names the
            joint and the reason. A nearly singular state returns large values without an error.
    """
    if model.kernel_segments is not None:
        return _aba_on_state_table(model, q, v, tau, fext, data)
    if data is not None:
        return _aba_on_data(model, q, v, tau, fext, data)
    # fast path: one state as float64 vectors, sizes checked by the kernel (the try costs
    # nothing when nothing is raised)
    if (fext is None and type(q) is ND and type(v) is ND and type(tau) is ND and q.dtype is F64
            and v.dtype is F64 and tau.dtype is F64 and q.ndim == 1 and v.ndim == 1 and tau.ndim == 1):
        qdd = _empty(model.nv)
        ints, reals, gravity = model.kernel_data
        try:
            if _FAST.fn(ints, reals, gravity, q, v, tau, EMPTY_FEXT, qdd, None):
                return qdd
            # a model with added inertia (refused by the rigid-only specialisation above)
            added = model.kernel_added
            if added is not None and _FAST_ADDED.fn(ints, reals, gravity, q, v, tau, EMPTY_FEXT, qdd, added):
                return qdd
        except ZeroDivisionError:
            raise singular_error(model, "aba", q) from None
    q = as_state(model, "q", q, model.nq)
    batch = batch_size(q)
    v = as_state(model, "v", v, model.nv, batch)
    tau = as_state(model, "tau", tau, model.nv, batch)
    fext = as_fext(model, fext, batch)
    qdd = np.empty(v.shape)
    try:
        if batch is None:
            aba_kernel(*model.kernel_data, q, v, tau, fext, qdd, model.kernel_added)
        else:
            aba_batch_kernel(*model.kernel_data, q, v, tau, fext, qdd, model.kernel_added, batch_chunks())
    except (ZeroDivisionError, SystemError) as err:
        if not is_division_by_zero(err):
            raise
        raise singular_error(model, "aba", q) from None
    return qdd


def _aba_on_state_table(model, q, v, tau, fext, data):
    """:func:`aba` of a model with Cosserat segments: the kernel on the state table of (q, v)
    (:mod:`locodyn.model.state_table`), into ``data.qdd`` with a Data; a batch state by state
    (one table per state)."""
    batch = None if data is None else data.check(model, "aba")
    q = as_state(model, "q", q, model.nq, EITHER if data is None else batch)
    batch = batch_size(q)
    v = as_state(model, "v", v, model.nv, batch)
    tau = as_state(model, "tau", tau, model.nv, batch)
    fext = as_fext(model, fext, batch)
    added = model.kernel_added
    try:
        if batch is not None:
            qdd = np.empty(v.shape) if data is None else data.qdd
            for k, tables in each_state_kernel_data(model, q, v):
                aba_kernel(*tables, q[k], v[k], tau[k], fext[k] if fext.shape[0] > 0 else EMPTY_FEXT, qdd[k], added)
            return qdd
        if data is None:
            qdd = np.empty(model.nv)
            aba_kernel(*state_kernel_data(model, q, v), q, v, tau, fext, qdd, added)
            return qdd
        call = _DATA if added is None else _DATA_ADDED
        call.fn(*state_kernel_data(model, q, v, data.state_table), q, v, tau, tau, data.all_passive, fext, data.qdd,
                tau, EMPTY_FEXT, False, *data.articulated_scratch, added)
        return data.qdd
    except (ZeroDivisionError, SystemError) as err:
        if not is_division_by_zero(err):
            raise
        raise singular_error(model, "aba", q) from None


def _aba_on_data(model, q, v, tau, fext, data):
    """:func:`aba` into ``data.qdd`` on the Data's scratch."""
    batch = data.check(model, "aba")
    added = model.kernel_added
    call = _DATA if added is None else _DATA_ADDED
    # fast path: one state as float64 vectors, sizes checked by the kernel
    if (batch is None and fext is None and type(q) is ND and type(v) is ND and type(tau) is ND and q.dtype is F64
            and v.dtype is F64 and tau.dtype is F64 and q.ndim == 1 and v.ndim == 1 and tau.ndim == 1):
        try:
            # (outputs False: the τ and wrenches arguments, here tau and EMPTY_FEXT, are not written)
            if call.fn(*model.kernel_data, q, v, tau, tau, data.all_passive, EMPTY_FEXT, data.qdd, tau, EMPTY_FEXT,
                       False, *data.articulated_scratch, added):
                return data.qdd
        except ZeroDivisionError:
            raise singular_error(model, "aba", q) from None
    q = as_state(model, "q", q, model.nq, batch)
    v = as_state(model, "v", v, model.nv, batch)
    tau = as_state(model, "tau", tau, model.nv, batch)
    fext = as_fext(model, fext, batch)
    try:
        if batch is not None:
            aba_batch_kernel(*model.kernel_data, q, v, tau, fext, data.qdd, added, batch_chunks())
        else:
            call.fn(*model.kernel_data, q, v, tau, tau, data.all_passive, fext, data.qdd, tau, EMPTY_FEXT, False,
                    *data.articulated_scratch, added)
    except (ZeroDivisionError, SystemError) as err:
        if not is_division_by_zero(err):
            raise
        raise singular_error(model, "aba", q) from None
    return data.qdd
