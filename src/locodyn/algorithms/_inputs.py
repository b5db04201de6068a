"""Argument checks shared by the public algorithm functions (shapes, dtype, batches)."""

import numpy as np
from numba import njit

from locodyn.model.model import I_IQ, I_IV, I_NQ, I_NV

ND = np.ndarray
F64 = np.dtype(np.float64)
_F64 = F64
EMPTY_FEXT = np.zeros((0, 6))
EMPTY_FEXT_BATCH = np.zeros((0, 0, 6))


def as_state(model, name: str, x, size: int, batch: int | None = None) -> np.ndarray:
    """``x`` as a contiguous float64 array of shape (size,) or (batch, size).

    Raises ValueError naming the argument, the expected shape and the shape found.
    """
    # fast path: already a float64 array of the right shape (the per-call cost matters here)
    if type(x) is np.ndarray and x.dtype is _F64:
        shape = x.shape
        if len(shape) == 1 and batch is None and shape[0] == size:
            return x
        if len(shape) == 2 and shape[1] == size and (batch is None or shape[0] == batch):
            return x
    arr = np.ascontiguousarray(x, dtype=np.float64)
    if arr.ndim == 1 and arr.shape[0] == size and batch is None:
        return arr
    if arr.ndim == 2 and arr.shape[1] == size and (batch is None or arr.shape[0] == batch):
        return arr
    want = f"({size},) or (batch, {size})" if batch is None else f"({batch}, {size})"
    raise ValueError(f"{name}: expected shape {want} for model {model.name!r}, found {arr.shape}")


def batch_size(q: np.ndarray) -> int | None:
    """None for a single state (q.ndim == 1), else the leading dimension."""
    return None if q.ndim == 1 else q.shape[0]


def as_fext(model, fext, batch: int | None):
    """External wrenches (nb, 6) or (batch, nb, 6) in the body frames, or the empty array."""
    if fext is None:
        return EMPTY_FEXT if batch is None else EMPTY_FEXT_BATCH
    arr = np.ascontiguousarray(fext, dtype=np.float64)
    want = (model.nbodies, 6) if batch is None else (batch, model.nbodies, 6)
    if arr.shape != want:
        raise ValueError(
            f"fext: expected one (linear, angular) wrench per body, shape {want} for model "
            f"{model.name!r}, found {arr.shape}"
        )
    return arr


@njit(cache=True, inline="always")
def sizes_match(ints, q, v):
    """True when q (nq,) and v (nv,) fit the model of the packed ``ints`` (the kernels' own
    guard on the fast path, which skips the Python-side shape checks)."""
    last = ints.shape[0] - 1
    return q.shape[0] == ints[last, I_IQ] + ints[last, I_NQ] and v.shape[0] == ints[last, I_IV] + ints[last, I_NV]
