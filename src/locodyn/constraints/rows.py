"""Constraint rows: the velocity form J_c(q) v = 0, its bias J̇_c v, and the position residuals.

For a free or planar base the first nv_base columns of J_c are A(q), the rest B(q): the talk's
A(r) η + B(r) ṙ = 0 (η the base twist in the base frame). The acceleration form is
J_c v̇ + J̇_c v = 0; J̇_c v is exact, from each body's spatial acceleration at v̇ = 0
(Featherstone eq. 5.7 differentiated: a_i = Ad⁻¹_{g_λi} a_λ + ν_i × S_i q̇_i, a_base = 0).

Rows by kind (u = v + ω × s the body-frame velocity of the body point s, ν = (v, ω) the body
twist in its frame, α_lin + α × s the body-frame bias of the point, W_R_B the body rotation):

* wheel / ring (body-frame directions e):  row e · u,            bias e · (a_lin + α × s);
* rolling wheel (world ℓ, f of the axle):  row (ℓ, f) · (v_centre + ρ t × ω), bias by the product rule;
* anchor (world directions D):             row Dᵀ W_R_B u,       bias Dᵀ W_R_B (ω × u + a_lin + α × s);
* loop points:                             row W_R_A u_A − W_R_B u_B, bias the same difference;
* loop align (world e_k = W_R_A e_k):      row e_k · (ω_A − ω_B)_W, bias (ω_A,W × e_k) · Δω_W + e_k · (W_R_A α_A − W_R_B α_B);
* coupling:                                row q̇_j − ratio q̇_m,  bias 0.

Units: rows in m/s (points) or rad/s (align, revolute couplings) per unit of v; bias in m/s², rad/s².
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from locodyn.algorithms._inputs import as_state
from locodyn.algorithms._spatial import motion_to_child
from locodyn.algorithms.jacobians import REFERENCES, jacobian_kernel
from locodyn.algorithms.kinematics import body_twists, local_transforms, world_poses
from locodyn.constraints.descriptions import bind
from locodyn.model.layout import N_REALS, REAL_FIELDS, VARIABLE_SUBSPACE
from locodyn.model.state_table import kernel_tables

_EYE = np.eye(3)


class Kinematics(NamedTuple):
    """World poses W_R_B (nb, 3, 3), W_p_B (nb, 3), body twists nu (nb, 6) and bias
    accelerations acc (nb, 6) at v̇ = 0, all in the body frames ((linear, angular)); v (nv,)."""

    W_R_B: np.ndarray
    W_p_B: np.ndarray
    nu: np.ndarray
    acc: np.ndarray
    v: np.ndarray


def _cross(a, b):
    """a × b of two 3-vectors, written out: np.cross costs ~25 µs per call on 3-vectors (measured),
    the most of a constraint_jacobian call."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def _cross_motion(a, b):
    """a × b for motions (linear, angular): (ω_a × v_b + v_a × ω_b, ω_a × ω_b)."""
    return np.concatenate([_cross(a[3:], b[:3]) + _cross(a[:3], b[3:]), _cross(a[3:], b[3:])])


def kinematics(model, q, v) -> Kinematics:
    """Poses, body twists and the bias accelerations (v̇ = 0) of every body, in NumPy over the
    compiled pose and twist kernels (on the state table for a model with Cosserat segments: their
    S(q) and bias Ṡ q̇)."""
    ints, reals = kernel_tables(model, q, v)
    arrays = model.arrays
    body_parent, joint_v_start, joint_nv = arrays["body_parent"], arrays["joint_v_start"], arrays["joint_nv"]
    lo, hi = REAL_FIELDS["motion_subspace"]
    motion_subspace = reals[:, lo:hi]
    variable = (arrays["body_flags"] & VARIABLE_SUBSPACE) != 0
    bias = reals[:, N_REALS:N_REALS + 6]  # the state table's joint_bias (read for those bodies only)
    P_R_B, P_p_B = local_transforms(ints, reals, q)
    W_R_B, W_p_B = world_poses(ints, P_R_B, P_p_B)
    nu = body_twists(ints, reals, P_R_B, P_p_B, v)
    acc = np.zeros_like(nu)
    tmp = np.empty(6)
    for i in range(1, model.nbodies):
        # a_i = Ad⁻¹_{g_λi} a_λ + ν_i × S_i q̇_i   (Featherstone eq. 5.7 with q̈ = 0)
        motion_to_child(P_R_B[i], P_p_B[i], acc[body_parent[i]], tmp)
        iv, nvi = joint_v_start[i], joint_nv[i]
        S = motion_subspace[i].reshape(6, 6)[:, :nvi]
        acc[i] = tmp + _cross_motion(nu[i], S @ v[iv:iv + nvi])
        if variable[i]:
            # + Ṡ_i q̇_i, a q-dependent S's own term (the state table's joint_bias)
            acc[i] += bias[i]
    return Kinematics(W_R_B, W_p_B, nu, acc, v)


def point_jacobian(model, q, body, point) -> np.ndarray:
    """J (6, nv): rows 0-2 the world velocity of the body point (m/s per unit of v), rows 3-5 the
    body's angular velocity in world axes (:func:`locodyn.frame_jacobian`'s "world_aligned")."""
    J = np.empty((6, model.nv))
    jacobian_kernel(*kernel_tables(model, q), q, int(body), _EYE, np.asarray(point, dtype=np.float64),
                    REFERENCES["world_aligned"], J)
    return J


def _point_bias(kin, body, s):
    """(u, a): the body-frame velocity u = v + ω × s of the point and its bias a_lin + α × s."""
    nu, acc = kin.nu[body], kin.acc[body]
    return nu[:3] + _cross(nu[3:], s), acc[:3] + _cross(acc[3:], s)


def _world_point_bias(kin, body, s):
    """World bias acceleration of the body point at v̇ = 0: W_R_B (ω × u + a_lin + α × s)."""
    u, a = _point_bias(kin, body, s)
    return kin.W_R_B[body] @ (_cross(kin.nu[body, 3:], u) + a)


#: a rolling wheel whose axle is within this (sin of the angle) of the ground normal lies flat
FLAT_WHEEL_TOL = 1e-9


def _hat(w):
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def _rolling_rows(model, q, kin, b, R):
    """The 2 rows (lateral ℓ, rolling f) of a rolling wheel and their bias (or None without kin).

    v_C = v_centre + ρ t × ω (world): ℓ · v_C, f · v_C with t, f, ℓ functions of e = R axle.
    """
    d = b.data
    i, n, rho = b.bodies[0], d["normal"], d["radius"]
    e = R @ d["axle"]
    # t = (n − (n·e) e)/|…| (in the wheel plane, towards n), f = e × n/|…|, ℓ = n × f
    w_t, w_f = n - (n @ e) * e, _cross(e, n)
    nt, nf = float(np.linalg.norm(w_t)), float(np.linalg.norm(w_f))
    if nt < FLAT_WHEEL_TOL:
        from locodyn.errors import ModelError

        raise ModelError(f"Wheel(body={b.constraint.body!r}, rolling={b.constraint.rolling!r}): the axle is normal "
                         "to the ground plane at this configuration (the wheel lies flat): no contact point")
    t, f = w_t / nt, w_f / nf
    ell = _cross(n, f)
    Jp = point_jacobian(model, q, i, d["point"])
    # v_C = J_centre v + ρ t^ J_ω v
    Jc = Jp[:3] + rho * _hat(t) @ Jp[3:]
    rows = np.array([ell @ Jc, f @ Jc])
    if kin is None:
        return rows, None
    w, alpha = R @ kin.nu[i, 3:], R @ kin.acc[i, 3:]
    vC = Jc @ kin.v
    # ė = ω × e;  ṫ = (1 − t tᵀ) ẇ_t/|w_t|, ẇ_t = −(n·ė) e − (n·e) ė;  ḟ = (1 − f fᵀ)(ė × n)/|w_f|;  ℓ̇ = n × ḟ
    de = _cross(w, e)
    dw_t = -(n @ de) * e - (n @ e) * de
    dt = (dw_t - (t @ dw_t) * t) / nt
    dw_f = _cross(de, n)
    df = (dw_f - (f @ dw_f) * f) / nf
    dell = _cross(n, df)
    # d/dt (d_k · v_C) at v̇ = 0 = ḋ_k · v_C + d_k · (a_centre + ρ ṫ × ω + ρ t × α)
    aC = _world_point_bias(kin, i, d["point"]) + rho * (_cross(dt, w) + _cross(t, alpha))
    return rows, np.array([dell @ vC + ell @ aC, df @ vC + f @ aC])


def _state(model, q, v):
    """One configuration q (nq,) and velocity v (nv,) or None, checked (ValueError naming them)."""
    q = as_state(model, "q", q, model.nq, None)
    return q, (None if v is None else as_state(model, "v", v, model.nv, None))


def constraint_jacobian(model, constraints, q, v=None):
    """The constraint rows J_c (m, nv) of J_c(q) v = 0, and their bias J̇_c v (m,).

    Args:
        model: the Model.
        constraints: a constraint (:class:`~locodyn.constraints.Wheel`, ``Ring``, ``Anchor``,
            ``Loop``, ``Coupling``) or a sequence of them; rows in that order
            (:func:`~locodyn.constraints.row_labels`).
        q: configuration (nq,). v: velocity (nv,) (base twist in the base frame), or None.

    Returns:
        (J_c, J̇_c v): J_c (m, nv); for a free (planar) base its first 6 (3) columns are A, the
        rest B. J̇_c v (m,) the exact bias of the acceleration form J_c v̇ + J̇_c v = 0 (m/s², rad/s²),
        None when v is None.
    """
    q, v = _state(model, q, v)
    bound = bind(model, constraints)
    m = sum(b.rows for b in bound)
    J = np.zeros((m, model.nv))
    Jdv = None if v is None else np.zeros(m)
    kin = None if v is None else kinematics(model, q, v)
    W_R_B = kin.W_R_B if kin is not None else world_poses(model.kernel_data[0],
                                                          *local_transforms(*kernel_tables(model, q), q))[0]
    for b in bound:
        rows = slice(b.start, b.start + b.rows)
        d = b.data
        if b.kind in ("wheel", "ring"):
            i = b.bodies[0]
            # e · u,  u = W_R_Bᵀ (world point velocity)
            J[rows] = d["E"] @ W_R_B[i].T @ point_jacobian(model, q, i, d["point"])[:3]
            if kin is not None:
                Jdv[rows] = d["E"] @ _point_bias(kin, i, d["point"])[1]
        elif b.kind == "rolling":
            J[rows], bias = _rolling_rows(model, q, kin, b, W_R_B[b.bodies[0]])
            if kin is not None:
                Jdv[rows] = bias
        elif b.kind == "anchor":
            i = b.bodies[0]
            # Dᵀ (world point velocity)
            J[rows] = d["D"] @ point_jacobian(model, q, i, d["point"])[:3]
            if kin is not None:
                Jdv[rows] = d["D"] @ _world_point_bias(kin, i, d["point"])
        elif b.kind == "loop":
            ia, ib = b.bodies
            Ja = point_jacobian(model, q, ia, d["point_a"])
            Jb = point_jacobian(model, q, ib, d["point_b"])
            # v_A − v_B (world)
            J[b.start:b.start + 3] = Ja[:3] - Jb[:3]
            if kin is not None:
                Jdv[b.start:b.start + 3] = (_world_point_bias(kin, ia, d["point_a"])
                                            - _world_point_bias(kin, ib, d["point_b"]))
            if b.rows == 5:
                # e_k · (ω_A − ω_B), e_k = W_R_A e_k (world)
                E = d["E"] @ W_R_B[ia].T
                J[b.start + 3:b.start + 5] = E @ (Ja[3:] - Jb[3:])
                if kin is not None:
                    wa, wb = W_R_B[ia] @ kin.nu[ia, 3:], W_R_B[ib] @ kin.nu[ib, 3:]
                    dalpha = W_R_B[ia] @ kin.acc[ia, 3:] - W_R_B[ib] @ kin.acc[ib, 3:]
                    # d/dt (e_k · Δω) = (ω_A × e_k) · Δω + e_k · Δω̇
                    Jdv[b.start + 3:b.start + 5] = np.array([_cross(wa, e) for e in E]) @ (wa - wb) + E @ dalpha
        else:
            # q̇_j − ratio q̇_m
            J[b.start, d["joint"]] = 1.0
            J[b.start, d["master"]] -= b.constraint.ratio
            if kin is not None:
                Jdv[b.start] = 0.0
    return J, Jdv


class Residual(NamedTuple):
    """Position residuals φ(q) of the holonomic rows of J_c.

    Attributes:
        phi: (k,) residuals (m for points, 1 for align rows, rad or m for couplings).
        rows: (k,) their row indices in J_c: d/dt φ = J_c[rows] v (align rows: at alignment).
    """

    phi: np.ndarray
    rows: np.ndarray


def constraint_residual(model, constraints, q) -> Residual:
    """The position-level residuals of the holonomic constraints at q, for drift measurement
    and stabilisation: loop points W_p_A − W_p_B (world, m); loop align (R_A e₂ · R_B a,
    −R_A e₁ · R_B a) (zero when the axes are aligned; their rates are the align rows at
    alignment); anchors with a ``world`` position Dᵀ (W_p − world) (m); couplings
    q_j − ratio q_m − offset. Wheels, rings and anchors without ``world`` are velocity-level
    only and have no residual.

    Returns:
        :class:`Residual` (phi (k,), rows (k,) into the rows of :func:`constraint_jacobian`).
    """
    q, _ = _state(model, q, None)
    W_R_B, W_p_B = world_poses(model.kernel_data[0], *local_transforms(*kernel_tables(model, q), q))
    phi, rows = [], []

    def point(i, s):
        return W_p_B[i] + W_R_B[i] @ s

    for b in bind(model, constraints):
        d = b.data
        if b.kind == "anchor" and d["world"] is not None:
            phi += list(d["D"] @ (point(b.bodies[0], d["point"]) - d["world"]))
            rows += list(range(b.start, b.start + b.rows))
        elif b.kind == "loop":
            ia, ib = b.bodies
            phi += list(point(ia, d["point_a"]) - point(ib, d["point_b"]))
            rows += list(range(b.start, b.start + 3))
            if b.rows == 5:
                e1, e2 = W_R_B[ia] @ d["E"][0], W_R_B[ia] @ d["E"][1]
                ab = W_R_B[ib] @ d["align"]
                phi += [e2 @ ab, -(e1 @ ab)]
                rows += [b.start + 3, b.start + 4]
        elif b.kind == "coupling":
            c = b.constraint
            qj = q[model.joint_q_index(c.joint)]
            qm = q[model.joint_q_index(c.master)]
            phi.append(qj - c.ratio * qm - c.offset)
            rows.append(b.start)
    return Residual(np.array(phi, dtype=np.float64), np.array(rows, dtype=np.int64))


__all__ = ["Kinematics", "Residual", "constraint_jacobian", "constraint_residual", "kinematics", "point_jacobian"]
