"""The kinematic connection and forward locomotion kinematics of a fully constrained system.

When rank A(r) = dim G (:func:`locodyn.classify`: ``fully`` or ``over``), the constraints
A(r) η + B(r) ṙ = 0 fix the base twist from the shape rates alone (the reference talk, case 1;
Ostrowski & Burdick 1998; Kelly & Murray 1995):

    η = −𝒜(r) ṙ,    𝒜(r) = A⁺(r) B(r)   (A⁺ = (AᵀA)⁻¹Aᵀ: the exact left inverse at full rank),

the *principal kinematic connection*, with the shapes and signs of
:func:`locodyn.mechanical_connection`. The base pose follows from the gait alone by the
reconstruction equation ġ = g (−𝒜(r) ṙ)^, integrated on the group with the RKMK4 scheme of
:func:`locodyn.geometric_phase` (forward locomotion *kinematics*: no inertia enters).

Frames and units: η = (V, Ω) the base twist in the base frame (m/s, rad/s), (Vx, Vy, Ω) for a
planar base; 𝒜 (dim G, nv − nv_base) in m/rad, 1, …. Constraints in body frames (wheels, rings,
loops, couplings, and full 3-row anchors) give an 𝒜 independent of the base pose; an anchor along
some world directions only does not: it is evaluated with the base at the identity.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from locodyn.algorithms.connection import rkmk4
from locodyn.constraints.classify import RANK_TOL
from locodyn.constraints.rows import constraint_jacobian
from locodyn.errors import SingularModelError
from locodyn.lie import se2, so3


def _shape_configuration(model, r) -> np.ndarray:
    """q (nq,) with the base at the identity and the joints at r (nq − nq_base,)."""
    q = model.neutral()
    q[model.nq_base:] = r
    return q


def _check_r(model, r, where):
    if model.base == "fixed":
        raise ValueError(f"{where}: model {model.name!r} has a fixed base: no kinematic connection")
    nj = model.nq - model.nq_base
    r = np.asarray(r, dtype=np.float64)
    if r.ndim not in (1, 2) or r.shape[-1] != nj:
        raise ValueError(f"{where}: r: expected the joint coordinates, shape ({nj},) or (batch, {nj}) for model "
                         f"{model.name!r}, found {r.shape}")
    return r


def _connection_at(model, constraints, r):
    J, _ = constraint_jacobian(model, constraints, _shape_configuration(model, r))
    d = model.nv_base
    A, B = J[:, :d], J[:, d:]
    U, sigma, Vt = np.linalg.svd(A, full_matrices=False)
    rank = int(np.sum(sigma > RANK_TOL * sigma.max())) if sigma.size and sigma.max() > 0 else 0
    if rank < d:
        raise SingularModelError(
            f"kinematic_connection: the constraints do not fix the base twist of model {model.name!r} at the "
            f"configuration r = {np.array2string(np.asarray(r), precision=6)}: rank A = {rank} < dim G = {d} "
            f"(singular values {np.array2string(sigma, precision=3)}; a singular configuration, or an "
            "under-constrained system: see locodyn.classify)")
    # 𝒜 = A⁺ B = V Σ⁻¹ Uᵀ B
    return (Vt.T / sigma) @ (U.T @ B)


def kinematic_connection(model, constraints, r) -> np.ndarray:
    """The kinematic connection 𝒜(r) = A⁺ B of fully constrained constraints: η = −𝒜(r) ṙ.

    Args:
        model: a Model with a free or planar base.
        constraints: a constraint or a sequence of them, with rank A = dim G at r.
        r: joint coordinates (nq − nq_base,), or a batch (batch, nq − nq_base).

    Returns:
        𝒜 (nv_base, nv − nv_base) — rows (V, Ω) for a free base, (Vx, Vy, Ω) planar, in the base
        frame — or (batch, …) for a batch.

    Raises:
        SingularModelError: rank A < dim G at r (a singular configuration, or an under-constrained
            system); the message gives r and the singular values of A.
        ValueError: a fixed base, or r of the wrong shape.
    """
    r = _check_r(model, r, "kinematic_connection")
    if r.ndim == 1:
        return _connection_at(model, constraints, r)
    return np.stack([_connection_at(model, constraints, ri) for ri in r])


def _refuse_crossing(model, constraints, r, times):
    """SingularModelError when the shape path crosses the singular set between two nodes.

    With as many rows as dim G (A square), det A changes sign across a rank drop; a node that
    falls exactly on the set is caught by :func:`kinematic_connection` itself. (With more rows
    than dim G only the nodes are checked.)
    """
    d = model.nv_base
    sign = None
    for k, rk in enumerate(r):
        A = constraint_jacobian(model, constraints, _shape_configuration(model, rk))[0][:, :d]
        if A.shape[0] != d:
            return
        s = np.sign(np.linalg.det(A))
        if sign is not None and s != sign and s != 0.0:
            raise SingularModelError(
                f"forward_locomotion_kinematics: the gait crosses a singular configuration of model "
                f"{model.name!r} (det A changes sign) between t = {times[k - 1]:.6g} s, "
                f"r = {np.array2string(r[k - 1], precision=6)} and t = {times[k]:.6g} s, "
                f"r = {np.array2string(rk, precision=6)}: the kinematic connection is unbounded there "
                "(see locodyn.classify)")
        sign = s if s != 0.0 else sign


class LocomotionKinematics(NamedTuple):
    """The base motion a gait produces through fully constraining constraints.

    Attributes:
        times: (N + 1,) s.
        q: (N + 1, nq) configurations: the base pose from g0 · g(t), the joints from the gait.
        v: (N + 1, nv): η = −𝒜(r) ṙ in the base frame, then the gait's ṙ.
    """

    times: np.ndarray
    q: np.ndarray
    v: np.ndarray


def _gait_samples(model, gait, times):
    """r, ṙ (K, n) in model joint order at ``times`` (s): the gait must drive every joint."""
    nj = model.nq - model.nq_base
    r, rd, _ = gait.sample(times)
    if gait.joint_names is None:
        if gait.n != nj:
            raise ValueError(f"forward_locomotion_kinematics: the gait drives {gait.n} joints, model "
                             f"{model.name!r} has {nj}")
        return r, rd
    missing = sorted(set(model.joint_names) - set(gait.joint_names))
    if missing:
        raise ValueError(f"forward_locomotion_kinematics: the gait must drive every joint of model "
                         f"{model.name!r}; missing {missing}")
    order = [gait.joint_names.index(name) for name in model.joint_names]
    return r[:, order], rd[:, order]


def forward_locomotion_kinematics(model, constraints, gait, duration, steps=1000,
                                  base=None) -> LocomotionKinematics:
    """Integrate the base motion from the gait alone: ġ = g ξ^, ξ = −𝒜(r(t)) ṙ(t).

    RKMK4 on SE(3) (SE(2) for a planar base) with ``steps`` steps over [0, duration], each step
    g_{k+1} = g_k exp(Θ) (Munthe-Kaas 1998; the scheme of :func:`locodyn.geometric_phase`),
    global error O(steps⁻⁴).

    Args:
        model: a Model with a free or planar base.
        constraints: fully constraining constraints (rank A = dim G along the motion).
        gait: a :class:`locodyn.gaits.Gait` driving every joint (named joints matched to the
            model's, unnamed in model order), with its exact ṙ.
        duration: T > 0 (s). steps: a positive integer.
        base: the base pose at t = 0 as q[:nq_base] ((x, y, θ) planar, (p, quaternion wxyz)
            free); None: the identity.

    Returns:
        :class:`LocomotionKinematics` (times, q, v) at the N + 1 step ends.

    Raises:
        SingularModelError: the motion reaches a configuration where rank A < dim G, or (A
            square) crosses one between two nodes; the message gives the times and shapes.
    """
    if model.base == "fixed":
        raise ValueError(f"forward_locomotion_kinematics: model {model.name!r} has a fixed base")
    if not (isinstance(steps, (int, np.integer)) and steps >= 1):
        raise ValueError(f"forward_locomotion_kinematics: steps must be a positive integer, found {steps!r}")
    if not float(duration) > 0.0:
        raise ValueError(f"forward_locomotion_kinematics: duration must be positive, found {duration!r}")
    T, N = float(duration), int(steps)
    h = T / N
    nodes = np.linspace(0.0, T, 2 * N + 1)
    r, rd = _gait_samples(model, gait, nodes)
    _refuse_crossing(model, constraints, r, nodes)
    # ξ(t) = −𝒜(r(t)) ṙ(t) at the RKMK4 nodes t = 0, h/2, h, …
    xi = -np.einsum("kaj,kj->ka", kinematic_connection(model, constraints, r), rd)
    qb0 = model.neutral()[:model.nq_base] if base is None else np.asarray(base, dtype=np.float64)
    if qb0.shape != (model.nq_base,):
        raise ValueError(f"forward_locomotion_kinematics: base must have shape ({model.nq_base},), found {qb0.shape}")
    q = np.empty((N + 1, model.nq))
    v = np.empty((N + 1, model.nv))
    q[:, model.nq_base:] = r[::2]
    v[:, :model.nv_base] = xi[::2]
    v[:, model.nv_base:] = rd[::2]
    if model.base == "planar":
        R, p, theta = se2.rotation(qb0[2]), qb0[:2].copy(), float(qb0[2])
    else:
        R, p = so3.quat_to_matrix(qb0[3:7] / np.linalg.norm(qb0[3:7])), qb0[:3].copy()
    q[0, :model.nq_base] = qb0
    for k in range(N):
        # g_{k+1} = g_k · (one RKMK4 step over the nodes t_k, t_k + h/2, t_k + h)
        dR, dp = rkmk4(np.ascontiguousarray(xi[2 * k:2 * k + 3]), h)
        p = p + R @ dp
        R = R @ dR
        if model.base == "planar":
            theta += float(np.arctan2(dR[1, 0], dR[0, 0]))
            q[k + 1, :3] = (p[0], p[1], theta)
        else:
            q[k + 1, :3] = p
            q[k + 1, 3:7] = so3.matrix_to_quat(R)
    return LocomotionKinematics(nodes[::2].copy(), q, v)


__all__ = ["LocomotionKinematics", "forward_locomotion_kinematics", "kinematic_connection"]
