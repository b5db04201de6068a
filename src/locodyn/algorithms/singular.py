"""Why forward dynamics is singular at a state: the joint whose articulated inertia vanishes.

The articulated-body kernels divide by D_i = S_iᵀ I^A_i S_i, the inertia that joint i's motion
meets (Featherstone 2008, eq. 7.39); a moving subtree without inertia along that motion makes
it zero, and the kernel raises ZeroDivisionError. The public wrappers (``aba``,
``locomotion_dynamics``, ``simulate``) catch it and call :func:`singular_error`, which recomputes
here, in plain NumPy and only on that error path, the composite inertia I^c_i (the subtree
locked) and the articulated inertia I^A_i (the passive joints below free) of every joint at the
state, in the world frame, and names the joints where D_i vanishes, with the reason:

* S_iᵀ I^c_i S_i = 0: the subtree itself has no inertia along the joint's motion (massless
  bodies, a point mass on a revolute axis);
* S_iᵀ I^c_i S_i > 0 but S_iᵀ I^A_i S_i = 0: the passive joints below let the subtree's inertia
  move out of the way (a joint coaxial with one below it, a massless body between them).
"""

from __future__ import annotations

import numpy as np

from locodyn.errors import SingularModelError
from locodyn.lie import so3
from locodyn.model.builder import SINGULAR_TOL
from locodyn.model.joints import JOINT_TYPES, KINDS, motion_subspace
from locodyn.model.model import spatial_inertia

# SINGULAR_TOL (model.builder): a joint's articulated inertia along its motion at most
# SINGULAR_TOL times the whole model's (composite) inertia along that motion is zero — the
# kernels divided by rounding noise there. Multi-dof joints (the base) are tested on D scaled to
# a unit diagonal by the whole model's.

_TYPE_NAMES = {code: name for name, (code, _, _) in JOINT_TYPES.items()}


def _world_quantities(model, q):
    """Spatial inertias M_i (nb, 6, 6) (rigid + added) at the world origin and motion subspaces S_i (6, nv_i)
    in the world frame, (linear, angular) order: M_W = Ad⁻ᵀ M_B Ad⁻¹, S_W = Ad S_B with
    Ad = [[R, p^ R], [0, R]] for the body pose (R, p)."""
    from locodyn.algorithms.kinematics import forward_kinematics  # (the package imports this module)

    W_H_B = forward_kinematics(model, q)
    table = None
    if model.kernel_segments is not None:
        # joints whose S depends on q (Cosserat segments): S_i(q) from the state table of q
        from locodyn.model.layout import INT_FIELDS, REAL_FIELDS
        from locodyn.model.state_table import state_kernel_data

        ints, table, _ = state_kernel_data(model, q)
        lo, hi = REAL_FIELDS["motion_subspace"]
        nv_col = INT_FIELDS.index("joint_nv")
        segment_bodies = {seg.body for seg in model.segments}
    inertias, subspaces = [], []
    for i in range(model.nbodies):
        R, p = W_H_B[i, :3, :3], W_H_B[i, :3, 3]
        Ad = np.zeros((6, 6))
        Ad[:3, :3] = R
        Ad[:3, 3:] = so3.hat(p) @ R
        Ad[3:, 3:] = R
        Ad_inv = np.linalg.inv(Ad)
        # I_rigid + I_added, as the kernels use
        M_B = spatial_inertia(model.masses[i], model.coms[i], model.inertias[i]) + model.added_inertias[i]
        inertias.append(Ad_inv.T @ M_B @ Ad_inv)
        if table is not None and i in segment_bodies:
            S_B = table[i, lo:hi].reshape(6, 6)[:, : int(ints[i, nv_col])]
        else:
            S_B = motion_subspace(int(model.joint_types[i]), model.axes[i])
        subspaces.append(Ad @ S_B)
    return np.array(inertias), subspaces


def _vanishes(D, D_total) -> bool:
    """D (k, k) is zero at SINGULAR_TOL relative to D_total (k, k), the whole model's."""
    scale = np.sqrt(np.clip(np.diag(D_total), 0.0, None))
    if np.any(scale == 0.0):
        return True
    return float(np.linalg.eigvalsh(D / np.outer(scale, scale)).min()) <= SINGULAR_TOL


def singular_joints(model, q, imposed=None) -> list:
    """[(joint label, reason)]: the joints whose articulated inertia along their motion vanishes
    at configuration q (nq,), the joints with ``imposed[i]`` True (nb,) being locked (their motion
    given, as in ``locomotion_dynamics``); empty if forward dynamics is regular there. Plain
    NumPy, for the error path only."""
    nb = model.nbodies
    imposed = np.zeros(nb, dtype=bool) if imposed is None else np.asarray(imposed, dtype=bool)
    M, S = _world_quantities(model, q)
    composite = M.copy()
    for i in range(nb - 1, 0, -1):
        composite[model.parents[i]] += composite[i]
    total = composite[0]
    articulated = M.copy()
    found = []
    # leaves to root: I^A_λ += I^A_i (imposed) or I^A_i − U D⁺ Uᵀ, U = I^A_i S_i (passive)
    for i in range(nb - 1, -1, -1):
        par = int(model.parents[i])
        Si = S[i]
        if imposed[i] or Si.shape[1] == 0:
            if par >= 0:
                articulated[par] += articulated[i]
            continue
        U = articulated[i] @ Si
        D = Si.T @ U
        D_total = Si.T @ total @ Si
        if _vanishes(D, D_total):
            found.append((_label(model, i), _reason(model, i, D, Si.T @ composite[i] @ Si, D_total)))
        if par >= 0:
            articulated[par] += articulated[i] - U @ np.linalg.pinv(D) @ U.T
    return found


def _label(model, i) -> str:
    if i == 0:
        return f"the {model.base} base (body {model.body_names[0]!r})"
    return f"joint {model.joint_names[i - 1]!r} ({_TYPE_NAMES[int(model.joint_types[i])]})"


def _reason(model, i, D, D_composite, D_total) -> str:
    carried = [model.body_names[k] for k in range(i, model.nbodies) if _below(model.parents, k, i)]
    mass = float(sum(model.masses[model.body_names.index(b)] for b in carried))
    if D.shape == (1, 1):
        unit = "kg" if KINDS[int(model.joint_types[i])].rate_unit == "m" else "kg m²"
        value, comp = f"{float(D[0, 0]):.3g} {unit}", f"{float(D_composite[0, 0]):.3g} {unit}"
        along = "along its motion"
    else:
        # the directions of the joint's motion that meet no inertia (D scaled to a unit diagonal)
        scale = np.sqrt(np.clip(np.diag(D_total), 0.0, None))
        safe = np.where(scale > 0.0, scale, 1.0)
        w, V = np.linalg.eigh(D / np.outer(safe, safe))
        null = int(np.sum(w <= SINGULAR_TOL))
        twist = V[:, 0] / safe
        twist = twist / np.abs(twist).max()
        value, comp = f"smallest scaled eigenvalue {w[0]:.3g}", "positive definite"
        along = (f"along {null} of its {D.shape[0]} directions of motion (one: the joint velocity, in v order, "
                 f"{'(' + ', '.join(f'{x:.3g}' for x in twist) + ')'})")
    if _vanishes(D_composite, D_total):
        return f"the bodies it moves, {carried} ({mass:.6g} kg), have no inertia {along} (Sᵀ I^c S: {value})"
    return (f"its articulated inertia is zero {along} (Sᵀ I^A S: {value}) although the bodies it moves, "
            f"{carried}, have some (Sᵀ I^c S: {comp}): the passive joints below let them move out of the way "
            f"(a joint parallel to one below it, a massless body between them?)")


def _below(parents, k: int, i: int) -> bool:
    while k > i:
        k = int(parents[k])
    return k == i


def singular_error(model, function: str, q, imposed=None, fallback: bool = True, state: str = "this state"):
    """The SingularModelError to raise when ``function``'s kernel divided by zero at q (nq,) or
    the batch q (batch, nq) (imposed: (nb,) bool, the locked joints, or None). When no joint is
    singular there: a SingularModelError that says so if ``fallback``, else None (the caller
    re-raises the original error, which Python code of the user's may have raised). ``state``
    names the single state q in the message."""
    q = np.asarray(q, dtype=np.float64)
    states = [(None, q)] if q.ndim == 1 else list(enumerate(q))
    for k, qk in states:
        if not np.all(np.isfinite(qk)):
            continue
        found = singular_joints(model, qk, imposed)
        if found:
            at = f"at {state}" if k is None else f"at state {k} of the batch"
            causes = "; ".join(f"{label}: {reason}" for label, reason in found)
            return SingularModelError(
                f"{function}: forward dynamics of model {model.name!r} is singular {at}: {causes}. Give those "
                f"bodies a mass and inertia, make the joint fixed, or impose its motion "
                f"(locomotion_dynamics, a gait in simulate)")
    if not fallback:
        return None
    return SingularModelError(
        f"{function}: forward dynamics of model {model.name!r} divided by zero, but no joint's articulated inertia "
        f"vanishes at the tolerance {SINGULAR_TOL:g} at the state given (a singularity by rounding, or one met "
        f"later in a rollout)")


def is_division_by_zero(err: BaseException) -> bool:
    """A ZeroDivisionError of a kernel, or the SystemError a parallel (batch) kernel raises with
    it as its cause."""
    return isinstance(err, ZeroDivisionError) or (
        isinstance(err, SystemError) and isinstance(err.__cause__ or err.__context__, ZeroDivisionError))


__all__ = ["SINGULAR_TOL", "is_division_by_zero", "singular_error", "singular_joints"]
