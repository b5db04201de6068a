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

from locodyn.algorithms.connection import _group_dexp_inverse, _group_exp, rkmk4
from locodyn.constraints.classify import RANK_TOL
from locodyn.constraints.rows import constraint_jacobian
from locodyn.errors import SingularModelError
from locodyn.lie import se2, so3
from locodyn.model.joints import require_euclidean_shape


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


def _split(model, followers):
    """(unknown velocity columns: the base then the followers, leader columns, leader joint
    indices, follower joint indices), followers given by name (model order kept)."""
    d = model.nv_base
    names = [] if followers is None else ([followers] if isinstance(followers, str) else list(followers))
    for name in names:
        if name not in model.joint_names:
            raise ValueError(f"followers: model {model.name!r} has no joint {name!r}; its joints are "
                             f"{list(model.joint_names)}")
    if len(set(names)) != len(names):
        raise ValueError(f"followers: a joint is named twice in {names}")
    F = [j for j, name in enumerate(model.joint_names) if name in names]
    L = [j for j in range(len(model.joint_names)) if j not in F]
    return list(range(d)) + [d + j for j in F], [d + j for j in L], L, F


def _connection_at(model, constraints, r, split=None):
    J, _ = constraint_jacobian(model, constraints, _shape_configuration(model, r))
    d = model.nv_base
    unknown, leaders = (list(range(d)), list(range(d, model.nv))) if split is None else split[:2]
    A, B = J[:, unknown], J[:, leaders]
    n = len(unknown)
    U, sigma, Vt = np.linalg.svd(A, full_matrices=False)
    rank = int(np.sum(sigma > RANK_TOL * sigma.max())) if sigma.size and sigma.max() > 0 else 0
    if rank < n:
        what = f"rank A = {rank} < dim G = {d}" if n == d else \
            f"rank [A B_F] = {rank} < dim G + followers = {n}"
        raise SingularModelError(
            f"kinematic_connection: the constraints do not fix the base twist of model {model.name!r} at the "
            f"configuration r = {np.array2string(np.asarray(r), precision=6)}: {what} "
            f"(singular values {np.array2string(sigma, precision=3)}; a singular configuration, or an "
            "under-constrained system: see locodyn.classify)")
    # 𝒜 = A⁺ B = V Σ⁻¹ Uᵀ B  (with followers: [A B_F]⁺ B_L)
    return (Vt.T / sigma) @ (U.T @ B)


def kinematic_connection(model, constraints, r, followers=None) -> np.ndarray:
    """The kinematic connection 𝒜(r) = A⁺ B of fully constrained constraints: η = −𝒜(r) ṙ.

    Over-constrained systems (more independent rows than dim G: a wheeled snake of more than three
    links) restrict the shape rates by compatibility conditions: some joints, the ``followers``,
    are then not driven but follow the others (the leaders), and (η, ṙ_F) = −𝒜(r) ṙ_L with
    𝒜 = [A B_F]⁺ B_L.

    Args:
        model: a Model with a free or planar base.
        constraints: a constraint or a sequence of them, with rank A = dim G at r (with followers:
            rank [A B_F] = dim G + their number).
        r: joint coordinates (nq − nq_base,), or a batch (batch, nq − nq_base).
        followers: None, or the names of the follower joints.

    Returns:
        𝒜 (nv_base, nv − nv_base) — rows (V, Ω) for a free base, (Vx, Vy, Ω) planar, in the base
        frame — or (batch, …) for a batch; with followers (nv_base + n_F, n_L): rows η then ṙ_F
        (followers in model order), columns the leaders in model order.

    Raises:
        SingularModelError: rank A < dim G at r (a singular configuration, or an under-constrained
            system); the message gives r and the singular values of A.
        ValueError: a fixed base, or r of the wrong shape.
    """
    require_euclidean_shape(model, "kinematic_connection")
    r = _check_r(model, r, "kinematic_connection")
    split = None if followers is None else _split(model, followers)
    if r.ndim == 1:
        return _connection_at(model, constraints, r, split)
    return np.stack([_connection_at(model, constraints, ri, split) for ri in r])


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


def _gait_samples(model, gait, times, leaders=None):
    """r, ṙ (K, n) at ``times`` (s) of the joints ``leaders`` (indices; default every joint), in
    model order: the gait must drive each of them."""
    names = list(model.joint_names) if leaders is None else [model.joint_names[j] for j in leaders]
    r, rd, _ = gait.sample(times)
    if gait.joint_names is None:
        if gait.n != len(names):
            raise ValueError(f"forward_locomotion_kinematics: the gait drives {gait.n} joints, model "
                             f"{model.name!r} has {len(names)} {'leaders' if leaders is not None else 'joints'}")
        return r, rd
    missing = [name for name in names if name not in gait.joint_names]
    if missing:
        raise ValueError(f"forward_locomotion_kinematics: the gait must drive every "
                         f"{'leader' if leaders is not None else 'joint'} of model {model.name!r}; missing {missing}")
    order = [gait.joint_names.index(name) for name in names]
    return r[:, order], rd[:, order]


def forward_locomotion_kinematics(model, constraints, gait, duration, steps=1000, base=None,
                                  followers=None, followers0=None) -> LocomotionKinematics:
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
        followers: None, or the names of joints the gait does not drive, which follow the
            others through the compatibility conditions of an over-constrained system
            (:func:`kinematic_connection`); the gait then drives the other joints (the leaders).
        followers0: the followers' values at t = 0 (rad or m; default 0), in model order.

    Returns:
        :class:`LocomotionKinematics` (times, q, v) at the N + 1 step ends.

    Raises:
        SingularModelError: the motion reaches a configuration where rank A < dim G, or (A
            square) crosses one between two nodes; the message gives the times and shapes.
    """
    require_euclidean_shape(model, "forward_locomotion_kinematics")
    if model.base == "fixed":
        raise ValueError(f"forward_locomotion_kinematics: model {model.name!r} has a fixed base")
    if not (isinstance(steps, (int, np.integer)) and steps >= 1):
        raise ValueError(f"forward_locomotion_kinematics: steps must be a positive integer, found {steps!r}")
    if not float(duration) > 0.0:
        raise ValueError(f"forward_locomotion_kinematics: duration must be positive, found {duration!r}")
    T, N = float(duration), int(steps)
    h = T / N
    nodes = np.linspace(0.0, T, 2 * N + 1)
    if followers is not None:
        return _with_followers(model, constraints, gait, nodes, h, base, followers, followers0)
    r, rd = _gait_samples(model, gait, nodes)
    _refuse_crossing(model, constraints, r, nodes)
    # ξ(t) = −𝒜(r(t)) ṙ(t) at the RKMK4 nodes t = 0, h/2, h, …
    xi = -np.einsum("kaj,kj->ka", kinematic_connection(model, constraints, r), rd)
    qb0 = _base0(model, base)
    q = np.empty((N + 1, model.nq))
    v = np.empty((N + 1, model.nv))
    q[:, model.nq_base:] = r[::2]
    v[:, :model.nv_base] = xi[::2]
    v[:, model.nv_base:] = rd[::2]
    pose = _Pose(model, qb0)
    q[0, :model.nq_base] = qb0
    for k in range(N):
        # g_{k+1} = g_k · (one RKMK4 step over the nodes t_k, t_k + h/2, t_k + h)
        q[k + 1, :model.nq_base] = pose.step(*rkmk4(np.ascontiguousarray(xi[2 * k:2 * k + 3]), h))
    return LocomotionKinematics(nodes[::2].copy(), q, v)


def _base0(model, base):
    qb0 = model.neutral()[:model.nq_base] if base is None else np.asarray(base, dtype=np.float64)
    if qb0.shape != (model.nq_base,):
        raise ValueError(f"forward_locomotion_kinematics: base must have shape ({model.nq_base},), found {qb0.shape}")
    return qb0


class _Pose:
    """The base pose g along the integration, advanced by g ← g · (dR, dp); q[:nq_base] out."""

    def __init__(self, model, qb0):
        self.planar = model.base == "planar"
        if self.planar:
            self.R, self.p, self.theta = se2.rotation(qb0[2]), qb0[:2].copy(), float(qb0[2])
        else:
            self.R, self.p = so3.quat_to_matrix(qb0[3:7] / np.linalg.norm(qb0[3:7])), qb0[:3].copy()

    def step(self, dR, dp):
        self.p = self.p + self.R @ dp
        self.R = self.R @ dR
        if self.planar:
            # θ unwrapped: the increments' angles added up
            self.theta += float(np.arctan2(dR[1, 0], dR[0, 0]))
            return np.array([self.p[0], self.p[1], self.theta])
        return np.r_[self.p, so3.matrix_to_quat(self.R)]


def _with_followers(model, constraints, gait, nodes, h, base, followers, followers0):
    """forward_locomotion_kinematics with follower joints: the state (g, r_F), ξ and ṙ_F from
    (η, ṙ_F) = −𝒜(r_L(t), r_F) ṙ_L(t); RK4 on r_F and RKMK4 on g with the same stages."""
    split = _split(model, followers)
    L, F = split[2], split[3]
    d, nF = model.nv_base, len(F)
    rL, rdL = _gait_samples(model, gait, nodes, leaders=L)
    rF = np.zeros(nF) if followers0 is None else np.asarray(followers0, dtype=np.float64).reshape(-1)
    if rF.shape != (nF,) or not np.all(np.isfinite(rF)):
        raise ValueError(f"forward_locomotion_kinematics: followers0 must be {nF} finite values (the followers "
                         f"{[model.joint_names[j] for j in F]}), found {followers0!r}")
    N = (nodes.shape[0] - 1) // 2
    nj = len(model.joint_names)

    def rates(k, rF):
        """(ξ (d,), ṙ_F (nF,), r (nj,), ṙ (nj,)) at node k with the followers at rF."""
        r = np.empty(nj)
        r[L], r[F] = rL[k], rF
        w = -_connection_at(model, constraints, r, split) @ rdL[k]
        rd = np.empty(nj)
        rd[L], rd[F] = rdL[k], w[d:]
        return w[:d], w[d:], r, rd

    q = np.empty((N + 1, model.nq))
    v = np.empty((N + 1, model.nv))
    qb0 = _base0(model, base)
    pose = _Pose(model, qb0)
    q[0, :model.nq_base] = qb0
    for k in range(N + 1):
        x1, f1, r, rd = rates(2 * k, rF)
        q[k, model.nq_base:], v[k, :d], v[k, d:] = r, x1, rd
        if k == N:
            break
        # RK4 on r_F: stages at t, t + h/2 (twice), t + h; the base twist ξ at the same stages
        x2, f2, *_ = rates(2 * k + 1, rF + 0.5 * h * f1)
        x3, f3, *_ = rates(2 * k + 1, rF + 0.5 * h * f2)
        x4, f4, *_ = rates(2 * k + 2, rF + h * f3)
        # RKMK4 on g: k1 = ξ1, k2 = dexp⁻¹_{−h k1/2} ξ2, k3 = dexp⁻¹_{−h k2/2} ξ3, k4 = dexp⁻¹_{−h k3} ξ4
        k1 = x1
        k2 = _group_dexp_inverse(-0.5 * h * k1) @ x2
        k3 = _group_dexp_inverse(-0.5 * h * k2) @ x3
        k4 = _group_dexp_inverse(-h * k3) @ x4
        q[k + 1, :model.nq_base] = pose.step(*_group_exp(h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)))
        rF = rF + h / 6.0 * (f1 + 2.0 * f2 + 2.0 * f3 + f4)
    return LocomotionKinematics(nodes[::2].copy(), q, v)


__all__ = ["LocomotionKinematics", "forward_locomotion_kinematics", "kinematic_connection"]
