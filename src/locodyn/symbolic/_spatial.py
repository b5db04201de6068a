"""Spatial algebra on CasADi SX: the symbolic twin of :mod:`locodyn.lie` and of the joint
transforms of :mod:`locodyn.model.joints`.

Each function here transcribes, equation for equation, the Numba kernel of the same name
(``so3.cross``, ``so3.axis_angle``, ``so3.quat_to_matrix``, ``so3.trig_series``,
``joints.joint_transform``, ``se3.motion_to_child``, ``se3.force_to_parent``,
``se3.cross_motion``, ...), so that the
symbolic algorithms of this package read line by line like the numeric ones. Vectors are SX
columns — 3-vectors (3, 1), twists ν = (v, ω) and wrenches f = (F, τ) (6, 1), ordered
(linear, angular) — rotations are SX (3, 3). Constant model data enter as ``casadi.DM``, so
that CasADi folds the products by structural zeros and ones away.

:func:`body_data` unpacks ``model.ints`` / ``model.reals`` with the layout constants of
:mod:`locodyn.model.model` (and the added inertias, ``model.added_inertias``): the symbolic
algorithms read the same packed model data as the kernels. A Cosserat segment's g_joint(q),
S(q) and bias Ṡ q̇, which the kernels read from the state table, come from its twin
(:mod:`locodyn.symbolic.segment`), built once per body at the symbolic q.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from locodyn.lie.so3 import SERIES_ANGLE, SERIES_TERMS
from locodyn.model.joints import kind

if TYPE_CHECKING:
    from locodyn.symbolic.segment import SegmentAt


@dataclass(frozen=True)
class Body:
    """One row of the packed model arrays, as CasADi constants.

    parent (−1 for the base), jtype (joint code), iq, iv, nq, nv (slices of q and v);
    R_place (3, 3) DM and p_place (3, 1) DM: the joint frame in the parent frame; axis (3,)
    ndarray: unit joint axis in the body frame; S (6, nv) DM: motion subspace in the body
    frame; inertia (6, 6) DM: spatial inertia at the body origin (kg, kg m, kg m²), I_rigid +
    I_added — the rigid body's plus its added inertia (:meth:`locodyn.Model.with_added_inertia`),
    the sum the kernels use; added (6, 6) DM: the added inertia alone (body frame, (linear,
    angular) order), whose mass has no weight; has_added: whether it is nonzero; segment: a
    Cosserat segment's state at that q (:class:`locodyn.symbolic.segment.SegmentAt`: g_joint,
    S(q) and what its bias needs), None for the other kinds.
    """

    parent: int
    jtype: int
    iq: int
    iv: int
    nq: int
    nv: int
    R_place: ca.DM
    p_place: ca.DM
    axis: np.ndarray
    S: ca.DM | ca.SX
    inertia: ca.DM
    added: ca.DM
    has_added: bool
    segment: SegmentAt | None = None


def body_data(model, q) -> list[Body]:
    """The bodies of ``model`` in topological order, read from its named per-element arrays
    (``model.arrays``, :mod:`locodyn.model.layout`) and ``model.added_inertias``; a Cosserat
    segment's body at the symbolic (or numeric) configuration ``q`` (nq, 1) (its g_joint(q) and
    S(q), the twin of the state table's row, :mod:`locodyn.model.state_table`)."""
    from locodyn.symbolic.segment import segment_at  # here: segment.py builds on this module

    a = model.arrays
    segments = {seg.body: seg for seg in model.segments}
    out = []
    for i, added in enumerate(model.added_inertias):
        nvi = int(a["joint_nv"][i])
        at = segment_at(segments[i], q, int(a["joint_q_start"][i])) if i in segments else None
        out.append(Body(
            parent=int(a["body_parent"][i]), jtype=int(a["joint_kind"][i]), iq=int(a["joint_q_start"][i]),
            iv=int(a["joint_v_start"][i]), nq=int(a["joint_nq"][i]), nv=nvi,
            R_place=ca.DM(a["P_R_J"][i].reshape(3, 3)),
            p_place=ca.DM(a["P_p_J"][i]),
            axis=np.array(a["joint_axis"][i]),
            S=ca.DM(a["motion_subspace"][i].reshape(6, 6)[:, :nvi]) if at is None else at.S,
            inertia=ca.DM(a["spatial_inertia"][i].reshape(6, 6) + added),
            added=ca.DM(added),
            has_added=bool(np.any(added != 0.0)),
            segment=at,
        ))
    return out


# --- SO(3) -------------------------------------------------------------------------


def cross(a, b):
    """a × b (3, 1) of two 3-vectors (so3.cross)."""
    return ca.cross(a, b)


def axis_angle(axis, angle):
    """Rodrigues' R = I + sin θ a^ + (1 − cos θ) a^² (3, 3) for a constant unit ``axis`` (3,)
    and a symbolic angle θ (rad) (so3.axis_angle)."""
    K = ca.DM(np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]]))
    return ca.DM.eye(3) + ca.sin(angle) * K + (1.0 - ca.cos(angle)) * ca.mtimes(K, K)


def quat_to_matrix(quat):
    """R (3, 3) of a quaternion (w, x, y, z) (4, 1), normalised first as so3.quat_to_matrix
    does: the map is then defined (and differentiable) off the unit sphere too."""
    n = ca.sqrt(quat[0] ** 2 + quat[1] ** 2 + quat[2] ** 2 + quat[3] ** 2)
    w, x, y, z = quat[0] / n, quat[1] / n, quat[2] / n, quat[3] / n
    return ca.vertcat(
        ca.horzcat(1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)),
        ca.horzcat(2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)),
        ca.horzcat(2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)),
    )


def trig_series(t, m):
    """s_m(θ) = Σ_{n≥0} (−θ²)ⁿ / (2n + m)! (so3.trig_series) as an expression of t = θ² ≥ 0
    (rad²), m ≥ 1: s_1 = sin θ / θ, s_2 = (1 − cos θ) / θ², s_3 = (θ − sin θ) / θ³, …

    Below θ = SERIES_ANGLE the series (SERIES_TERMS terms, as the kernel; here in Horner form),
    above it the kernel's closed form; ``casadi.if_else`` picks one. Each branch is fed an
    argument clamped into its own range (the series t, the closed form max(t, SERIES_ANGLE²)),
    so that neither the branch not taken nor its derivatives is ever 0/0 or ∞ (a reverse-mode
    derivative multiplies the unused branch's partials by zero: 0 · ∞ would be NaN). Smooth in
    t, so smooth in ω for t = ω·ω: values and derivatives of every order are regular at θ = 0.
    """
    series_range = t < SERIES_ANGLE * SERIES_ANGLE
    # series: Σ_{n<N} cₙ tⁿ, cₙ = (−1)ⁿ / (2n + m)!, by Horner on the clamped t (0 beyond the switch)
    ts = ca.if_else(series_range, t, 0.0)
    coefficients, fact = [], 1.0
    for k in range(2, m + 1):
        fact *= k
    c = 1.0 / fact
    for n in range(SERIES_TERMS):
        coefficients.append(c)
        c *= -1.0 / ((2 * n + m + 1) * (2 * n + m + 2))
    series = coefficients[-1]
    for c in reversed(coefficients[:-1]):
        series = series * ts + c
    # closed form on t ≥ SERIES_ANGLE²: s_1 = sin θ/θ or s_2 = 2 sin²(θ/2)/θ², then s_{k+2} = (1/k! − s_k)/θ²
    tc = ca.if_else(series_range, SERIES_ANGLE * SERIES_ANGLE, t)
    theta = ca.sqrt(tc)
    if m % 2 == 1:
        s, inv_fact, k = ca.sin(theta) / theta, 1.0, 1
    else:
        h = ca.sin(0.5 * theta)
        s, inv_fact, k = 2.0 * h * h / tc, 0.5, 2
    while k < m:
        s = (inv_fact - s) / tc
        inv_fact /= (k + 1) * (k + 2)
        k += 2
    return ca.if_else(series_range, series, s)


# --- joints ------------------------------------------------------------------------


def joint_transform(body: Body, q):
    """g_joint(q) = (R (3, 3), p (3, 1)): the body frame in its joint frame — the
    ``symbolic_transform`` of the joint kind's module (:mod:`locodyn.model.joints`), the twin of
    its compiled ``transform``. FREE reads q[iq:iq+7] = (p (m), quaternion w x y z); PLANAR
    q[iq:iq+3] = (x, y (m), θ (rad)); REVOLUTE / PRISMATIC q[iq] (rad / m) along the constant
    unit axis; a Cosserat segment exp(ℓ ξ(q)^), built by :func:`body_data` at its q (``q`` is
    not read again)."""
    if body.segment is not None:
        return body.segment.R, body.segment.p
    return kind(body.jtype).symbolic_transform(body.axis, q, body.iq)


def joint_motion(body: Body, qd):
    """S_i q̇_i (6, 1): the joint twist of the body in its frame, for rates ``qd`` (nv, 1)."""
    if body.nv == 0:
        return ca.DM.zeros(6, 1)
    return ca.mtimes(body.S, qd[body.iv : body.iv + body.nv])


def joint_bias(body: Body, qd):
    """Ṡ_i q̇_i (6, 1) for the rates ``qd`` (nv, 1) of a joint whose S depends on q (a Cosserat
    segment, at the q of :func:`body_data`), the state table's ``joint_bias``; None for the
    other kinds (constant S: no bias)."""
    if body.segment is None:
        return None
    return body.segment.bias(qd[body.iv : body.iv + body.nv])


# --- SE(3) operators on vectors (se3.*) --------------------------------------------


def motion_to_child(R, p, nu):
    """Ad_{g⁻¹} ν = (Rᵀ (v − p × ω), Rᵀ ω) (6, 1) for g = (R, p) the child in the parent."""
    w = nu[3:6]
    lin = nu[0:3] - cross(p, w)
    return ca.vertcat(ca.mtimes(R.T, lin), ca.mtimes(R.T, w))


def motion_to_parent(R, p, nu):
    """Ad_g ν = (R v + p × R ω, R ω) (6, 1): a child-frame twist in the parent frame."""
    Rw = ca.mtimes(R, nu[3:6])
    return ca.vertcat(ca.mtimes(R, nu[0:3]) + cross(p, Rw), Rw)


def force_to_parent(R, p, f):
    """Ad_{g⁻¹}ᵀ f = (R F, p × R F + R τ) (6, 1): a child-frame wrench in the parent frame."""
    RF = ca.mtimes(R, f[0:3])
    return ca.vertcat(RF, cross(p, RF) + ca.mtimes(R, f[3:6]))


def cross_motion(a, b):
    """ad_a b = (ω_a × v_b + v_a × ω_b, ω_a × ω_b) (6, 1) for twists a, b."""
    return ca.vertcat(cross(a[3:6], b[0:3]) + cross(a[0:3], b[3:6]), cross(a[3:6], b[3:6]))


def cross_force(a, f):
    """ad*_a f = (ω × F, ω × τ + v × F) (6, 1) for a twist a and a wrench f."""
    return ca.vertcat(cross(a[3:6], f[0:3]), cross(a[3:6], f[3:6]) + cross(a[0:3], f[0:3]))


def hat(w):
    """w^ (3, 3) with w^ x = w × x."""
    z = 0.0
    return ca.vertcat(ca.horzcat(z, -w[2], w[1]), ca.horzcat(w[2], z, -w[0]), ca.horzcat(-w[1], w[0], z))


def adjoint_inverse(R, p):
    """Ad_{g⁻¹} (6, 6) = [[Rᵀ, −Rᵀ p^], [0, Rᵀ]] (se3.adjoint_inverse)."""
    Rt = R.T
    top = ca.horzcat(Rt, -ca.mtimes(Rt, hat(p)))
    return ca.vertcat(top, ca.horzcat(ca.SX(3, 3), Rt))


def added_weight_correction(bodies, P_R_B, gravity):
    """[(6, 1) or None]: A_i (g_i, 0) for each body with an added inertia A_i, g_i = R_W,iᵀ g the
    gravity (m/s²) in its frame (R_W,i = R_W,λ R_λ,i from the local rotations P_R_B). The
    recursions enter gravity as the fictitious acceleration (−g, 0) of the world; the added mass
    has no weight, so its wrench A_i a_i takes this back. All None for a rigid-only model."""
    if not any(b.has_added for b in bodies):
        return [None] * len(bodies)
    g = ca.DM(np.asarray(gravity, dtype=np.float64))
    out, W_R_B = [], []
    for i, b in enumerate(bodies):
        W_R_B.append(P_R_B[i] if b.parent < 0 else ca.mtimes(W_R_B[b.parent], P_R_B[i]))
        if not b.has_added:
            out.append(None)
            continue
        g_i = ca.mtimes(W_R_B[i].T, g)
        out.append(ca.mtimes(b.added, ca.vertcat(g_i, ca.DM.zeros(3, 1))))
    return out


# --- linear algebra -----------------------------------------------------------------


def solve_spd(A, B):
    """X = A⁻¹ B for a symmetric positive definite SX ``A`` (n, n) and ``B`` (n, m), by an
    explicit LDLᵀ factorisation (no square roots, no pivoting: A is an articulated inertia).

    A = L D Lᵀ with d_k = A_kk − Σ_j L_kj² d_j, L_ik = (A_ik − Σ_j L_ij L_kj d_j) / d_k (j < k);
    then L y = B, z = y / d, Lᵀ X = z.
    """
    n = A.shape[0]
    L = [[None] * n for _ in range(n)]
    d = [None] * n
    for k in range(n):
        d[k] = A[k, k] - sum((L[k][j] * L[k][j] * d[j] for j in range(k)), ca.SX(0))
        for i in range(k + 1, n):
            L[i][k] = (A[i, k] - sum((L[i][j] * L[k][j] * d[j] for j in range(k)), ca.SX(0))) / d[k]
    y = [None] * n
    for i in range(n):
        y[i] = B[i, :] - sum((L[i][j] * y[j] for j in range(i)), ca.SX.zeros(1, B.shape[1]))
    x = [None] * n
    for i in range(n - 1, -1, -1):
        x[i] = y[i] / d[i] - sum((L[j][i] * x[j] for j in range(i + 1, n)), ca.SX.zeros(1, B.shape[1]))
    return ca.vertcat(*x)
