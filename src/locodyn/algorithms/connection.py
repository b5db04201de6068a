"""Free-floating locomotion: the locked inertia, the mechanical connection, the geometric phase.

In void (no gravity, no external wrench) the total momentum of the system is conserved. Written
in the base frame, at the base origin, it is the base rows of M(q) v (the reference talk, part
"conservation law", and its Lagrangian l = ½ (ηᵀ, ṙᵀ) [[𝕄, m], [mᵀ, M_r]] (η, ṙ)):

    μ = 𝕄(r) η + m(r) ṙ,

with 𝕄 (6, 6) the *locked inertia* — the inertia of the whole system frozen in its shape r —
and m (6, n) the coupling of the shape rates. Starting at zero momentum, μ stays zero, so

    η = −𝒜(r) ṙ,    𝒜(r) = 𝕄⁻¹(r) m(r)           (mechanical connection, Marsden; Montgomery)

and the base pose follows by reconstruction, ġ = g η^. 𝕄 and m do not depend on g (left
invariance), so they are computed with the base at the identity. A closed loop in shape space
gives a net displacement on G, the *geometric phase* (Hatton & Choset 2011): zero for a one-dof
reciprocal gait (scallop theorem), and for a small loop ≈ area × the curvature of 𝒜.

Added inertias (:meth:`locodyn.Model.with_added_inertia`: symmetric 6×6 per body, body frame,
(linear, angular) order) are part of 𝕄 and m: every body's inertia is I_rigid + I_added, so μ is
the momentum of the bodies and of their added (fluid) inertia together, conserved in void.

Frames and units: η = (V, Ω) is the base twist in the base frame (m/s, rad/s), ordered
(linear, angular); for a planar base η = (Vx, Vy, Ω) and 𝕄, m, 𝒜 keep the base's three rows.
𝕄 is in kg, kg m, kg m² by block, m in kg m or kg m² per joint unit, 𝒜 in m/rad, 1 (rad/rad), ….
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit, prange

from locodyn.algorithms._spatial import add_force_to_parent, spd_inverse
from locodyn.algorithms.crba import composite_inertias
from locodyn.algorithms.kinematics import local_transforms
from locodyn.gaits.program import GaitError
from locodyn.lie import se2, se3
from locodyn.model.joints import require_euclidean_shape
from locodyn.model.layout import (
    body_parent,
    joint_nv,
    joint_v_start,
    motion_subspace,
    nbodies,
)
from locodyn.model.state_table import each_state_kernel_data, state_kernel_data

#: a gait loop must return to its start after one period, to this tolerance (× (1 + max |r|))
LOOP_CLOSURE_TOL = 1e-8
#: step (in s ∈ [0, 1]) of the five-point differences that give dr/ds for a callable loop
PATH_FD_STEP = 1e-3


# --- kernels --------------------------------------------------------------------------


@njit(cache=True)
def locked_inertia_kernel(ints, reals, q, ML, mc, added):
    """Write 𝕄 (nvb, nvb) into ``ML`` and m (nvb, nv − nvb) into ``mc`` for one configuration;
    ``added`` the added inertias (nb, 36) or None (``Model.kernel_added``).

    O(n): composite inertias I^c_i (leaf to root), base-relative poses g_0i (root to leaf), then
    each joint column F = I^c_i S_i carried to the base frame in one step; M is never formed.
    """
    nb = nbodies(ints)
    P_R_B, P_p_B = local_transforms(ints, reals, q)
    Ic = composite_inertias(ints, reals, P_R_B, P_p_B, added)
    nvb = joint_nv(ints, 0)
    # g_0i = g_0λ g_λi, with g_00 = identity (the base pose never enters)
    B_R = np.empty((nb, 3, 3))
    B_p = np.zeros((nb, 3))
    for r in range(3):
        for c in range(3):
            B_R[0, r, c] = 1.0 if r == c else 0.0
    for i in range(1, nb):
        par = body_parent(ints, i)
        for r in range(3):
            a0, a1, a2 = B_R[par, r, 0], B_R[par, r, 1], B_R[par, r, 2]
            for c in range(3):
                B_R[i, r, c] = a0 * P_R_B[i, 0, c] + a1 * P_R_B[i, 1, c] + a2 * P_R_B[i, 2, c]
            B_p[i, r] = B_p[par, r] + a0 * P_p_B[i, 0] + a1 * P_p_B[i, 1] + a2 * P_p_B[i, 2]
    # 𝕄 = S_0ᵀ I^c_0 S_0  (the whole tree's composite inertia, in the base frame)
    for a in range(nvb):
        for b in range(nvb):
            s = 0.0
            for r in range(6):
                for c in range(6):
                    s += motion_subspace(reals, 0, 6 * r + a) * Ic[0, r, c] * motion_subspace(reals, 0, 6 * c + b)
            ML[a, b] = s
    # m[:, j] = S_0ᵀ Ad_{g_0i⁻¹}ᵀ I^c_i S_i,k  (Featherstone eq. 6.21 with the chain collapsed)
    F = np.empty(6)
    f0 = np.empty(6)
    for i in range(1, nb):
        iv = joint_v_start(ints, i)
        for k in range(joint_nv(ints, i)):
            for r in range(6):
                s = 0.0
                for c in range(6):
                    s += Ic[i, r, c] * motion_subspace(reals, i, 6 * c + k)
                F[r] = s
                f0[r] = 0.0
            add_force_to_parent(B_R[i], B_p[i], F, f0)
            for a in range(nvb):
                s = 0.0
                for r in range(6):
                    s += motion_subspace(reals, 0, 6 * r + a) * f0[r]
                mc[a, iv + k - nvb] = s


@njit(cache=True)
def connection_kernel(ints, reals, q, A, added):
    """Write 𝒜 = 𝕄⁻¹ m (nvb, nv − nvb) into ``A`` for one configuration (𝕄 by Cholesky)."""
    nvb = joint_nv(ints, 0)
    ML = np.empty((6, 6))
    mc = np.empty((nvb, A.shape[1]))
    locked_inertia_kernel(ints, reals, q, ML, mc, added)
    Minv = np.empty((6, 6))
    spd_inverse(ML, nvb, Minv)
    for a in range(nvb):
        for j in range(A.shape[1]):
            s = 0.0
            for b in range(nvb):
                s += Minv[a, b] * mc[b, j]
            A[a, j] = s


@njit(cache=True, parallel=True)
def _locked_batch(ints, reals, q, ML, mc, added):
    for k in prange(q.shape[0]):
        locked_inertia_kernel(ints, reals, q[k], ML[k], mc[k], added)


@njit(cache=True, parallel=True)
def _connection_batch(ints, reals, q, A, added):
    for k in prange(q.shape[0]):
        connection_kernel(ints, reals, q[k], A[k], added)


@njit(cache=True)
def _group_exp(xi):
    """exp on SE(3) for a (6,) twist, on SE(2) for a (3,) twist: (R (d, d), p (d,))."""
    if xi.shape[0] == 6:
        return se3.exp(xi)
    return se2.exp(xi)


@njit(cache=True)
def _group_dexp_inverse(xi):
    """dexp⁻¹ on SE(3) for a (6,) twist, on SE(2) for a (3,) twist."""
    if xi.shape[0] == 6:
        return se3.dexp_inverse(xi)
    return se2.dexp_inverse(xi)


@njit(cache=True)
def rkmk4(xi, h):
    """g(T) (R (d, d), p (d,)) of ġ = g ξ^ from g(0) = identity, by RKMK4 (Munthe-Kaas 1998), on
    SE(3) for ``xi`` (2 N + 1, 6) and on SE(2) for ``xi`` (2 N + 1, 3).

    ``xi``: the body twist at t = 0, h/2, h, …, N h. Each step writes g_{k+1} = g_k exp(Θ),
    Θ̇ = dexp⁻¹_{−Θ} ξ (right trivialisation of dexp), by RK4 on Θ.
    """
    d = 3 if xi.shape[1] == 6 else 2
    R = np.eye(d)
    p = np.zeros(d)
    for k in range((xi.shape[0] - 1) // 2):
        x0, x1, x2 = xi[2 * k], xi[2 * k + 1], xi[2 * k + 2]
        # k1 = ξ(t), k2 = dexp⁻¹_{−h k1/2} ξ(t + h/2), k3 = dexp⁻¹_{−h k2/2} ξ(t + h/2),
        # k4 = dexp⁻¹_{−h k3} ξ(t + h);  Θ = h (k1 + 2 k2 + 2 k3 + k4) / 6
        k1 = x0.copy()
        k2 = _group_dexp_inverse(-0.5 * h * k1) @ x1
        k3 = _group_dexp_inverse(-0.5 * h * k2) @ x1
        k4 = _group_dexp_inverse(-h * k3) @ x2
        dR, dp = _group_exp(h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4))
        p = p + R @ dp
        R = R @ dR
    return R, p


# --- public functions -----------------------------------------------------------------


def _shape_configurations(model, r) -> np.ndarray:
    """q (…, nq) with the base at the identity and the joints at r (…, nq − nq_base)."""
    if model.base == "fixed":
        raise ValueError(f"model {model.name!r} has a fixed base: it has no locked inertia or connection")
    nj = model.nq - model.nq_base
    r = np.asarray(r, dtype=np.float64)
    if r.ndim not in (1, 2) or r.shape[-1] != nj:
        raise ValueError(f"r: expected the joint coordinates, shape ({nj},) or (batch, {nj}) for model "
                         f"{model.name!r}, found {r.shape}")
    q = np.zeros(r.shape[:-1] + (model.nq,))
    if model.base == "free":
        q[..., 3] = 1.0
    q[..., model.nq_base:] = r
    return q


def locked_inertia(model, r):
    """The locked inertia 𝕄(r) and the shape coupling m(r), the base rows of M(q).

    The system's momentum at the base origin, in the base frame, is μ = 𝕄 η + m ṙ (linear N s,
    angular N m s), for η the base twist in the base frame. Independent of the base pose g.
    Each body's inertia is I_rigid + I_added (:meth:`~locodyn.Model.with_added_inertia`, body
    frame, (linear, angular) order, kg, kg m, kg m²): μ is the momentum of body + added inertia.

    Args:
        model: a Model with a free or planar base.
        r: joint coordinates (nq − nq_base,) (rad or m), or a batch (batch, nq − nq_base).

    Returns:
        (𝕄, m): 𝕄 (6, 6) symmetric positive definite — (3, 3) for a planar base, rows and
        columns (Vx, Vy, Ω) — and m (6, nv − nv_base) (3, … planar); a leading batch dimension
        when r is batched.
    """
    require_euclidean_shape(model, "locked_inertia")
    q = _shape_configurations(model, r)
    nvb, nj = model.nv_base, model.nv - model.nv_base
    ML = np.empty(q.shape[:-1] + (6, 6))
    mc = np.empty(q.shape[:-1] + (nvb, nj))
    added = model.kernel_added
    if model.kernel_segments is not None:
        # Cosserat segments: the kernel on the state table of q (S(q), no bias), state by state
        if q.ndim == 1:
            locked_inertia_kernel(*state_kernel_data(model, q)[:2], q, ML, mc, added)
        else:
            for k, tables in each_state_kernel_data(model, q):
                locked_inertia_kernel(*tables[:2], q[k], ML[k], mc[k], added)
    elif q.ndim == 1:
        locked_inertia_kernel(*model.kernel_data[:2], q, ML, mc, added)
    else:
        _locked_batch(*model.kernel_data[:2], q, ML, mc, added)
    return np.ascontiguousarray(ML[..., :nvb, :nvb]), mc


def mechanical_connection(model, r) -> np.ndarray:
    """The mechanical connection 𝒜(r) = 𝕄⁻¹(r) m(r): at zero momentum, η = −𝒜(r) ṙ.

    η = (V, Ω) is the base twist in the base frame (m/s, rad/s); ṙ the joint rates. Computed in
    O(n) from the composite inertias (:func:`locked_inertia`, rigid + added inertias), never
    forming M.

    Args:
        model: a Model with a free or planar base.
        r: joint coordinates (nq − nq_base,), or a batch (batch, nq − nq_base).

    Returns:
        𝒜 (6, nv − nv_base) for a free base, (3, nv − nv_base) (rows Vx, Vy, Ω) for a planar
        base; (batch, …) for a batch.
    """
    require_euclidean_shape(model, "mechanical_connection")
    q = _shape_configurations(model, r)
    A = np.empty(q.shape[:-1] + (model.nv_base, model.nv - model.nv_base))
    added = model.kernel_added
    if model.kernel_segments is not None:
        # Cosserat segments: the kernel on the state table of q (S(q), no bias), state by state
        if q.ndim == 1:
            connection_kernel(*state_kernel_data(model, q)[:2], q, A, added)
        else:
            for k, tables in each_state_kernel_data(model, q):
                connection_kernel(*tables[:2], q[k], A[k], added)
    elif q.ndim == 1:
        connection_kernel(*model.kernel_data[:2], q, A, added)
    else:
        _connection_batch(*model.kernel_data[:2], q, A, added)
    return A


class GeometricPhase(NamedTuple):
    """Net displacement of the base over one gait cycle, from g(0) = identity.

    Attributes:
        displacement: g(T) (4, 4) homogeneous matrix on SE(3) — (3, 3) on SE(2) for a planar
            base — of the base frame at the end of the cycle in the base frame at its start (m).
        twist: its logarithm (6,) (V, Ω) — (3,) (Vx, Vy, Ω) planar — with exp(twist) = g(T)
            (m, rad; rotation angle in [0, π]).
    """

    displacement: np.ndarray
    twist: np.ndarray


def _gait_period(gait) -> float:
    """The period (s) of a periodic gait (:meth:`locodyn.gaits.Gait.period`), or the ValueError
    that asks for ``period=``."""
    try:
        return gait.period()
    except GaitError as err:
        raise ValueError(f"geometric_phase: {err}; pass period=") from None


def _sample_gait(model, gait, times):
    """r, ṙ (K, n) in model joint order at ``times`` (s) for a locodyn Gait."""
    nj = model.nq - model.nq_base
    r, rd, _ = gait.sample(times)
    if gait.joint_names is None:
        if gait.n != nj:
            raise ValueError(f"geometric_phase: the gait drives {gait.n} joints, model {model.name!r} has {nj}")
        return r, rd
    missing = sorted(set(model.joint_names) - set(gait.joint_names))
    extra = sorted(set(gait.joint_names) - set(model.joint_names))
    if missing or extra:
        raise ValueError(f"geometric_phase: the gait must drive every joint of model {model.name!r}; "
                         f"missing {missing}, unknown {extra}")
    order = [gait.joint_names.index(name) for name in model.joint_names]
    return r[:, order], rd[:, order]


def _sample_path(model, path, s):
    """r, dr/ds (K, n) of a callable path s ↦ r(s) on [0, 1]: five-point differences of step
    δ = PATH_FD_STEP (error O(δ⁴)), central inside [2δ, 1 − 2δ], one-sided near the ends."""
    nj = model.nq - model.nq_base
    d = PATH_FD_STEP

    def at(x):
        v = np.asarray(path(float(x)), dtype=np.float64).reshape(-1)
        if v.shape != (nj,):
            raise ValueError(f"geometric_phase: the path returns shape {v.shape}, expected ({nj},)")
        return v

    r = np.empty((s.shape[0], nj))
    rd = np.empty((s.shape[0], nj))
    for k, x in enumerate(s):
        r[k] = at(x)
        if 2 * d <= x <= 1.0 - 2 * d:
            # (f(−2δ) − 8 f(−δ) + 8 f(δ) − f(2δ)) / 12δ
            rd[k] = (at(x - 2 * d) - 8 * at(x - d) + 8 * at(x + d) - at(x + 2 * d)) / (12 * d)
        else:
            # one-sided: ±(−25 f0 + 48 f1 − 36 f2 + 16 f3 − 3 f4) / 12δ, inward
            e = d if x < 0.5 else -d
            f = [r[k]] + [at(x + j * e) for j in range(1, 5)]
            rd[k] = (-25 * f[0] + 48 * f[1] - 36 * f[2] + 16 * f[3] - 3 * f[4]) / (12 * e)
    return r, rd


def geometric_phase(model, gait_loop, *, period=None, steps=2000, drag=None) -> GeometricPhase:
    """Net displacement of the base after one cycle of a closed shape loop, at zero momentum
    (or, with ``drag``, at zero Reynolds number).

    Integrates the reconstruction equation ġ = g (−𝒜(r(t)) ṙ(t))^ from g(0) = identity over one
    cycle with ``steps`` RKMK4 steps on SE(3) (SE(2) for a planar base) — the path-ordered
    exponential of the mechanical connection (:func:`mechanical_connection`), or of the viscous
    connection 𝒜_v = 𝕂⁻¹ 𝔹 of ``drag`` (:func:`locodyn.viscous_connection`). The result depends
    only on the loop in shape space (not on its timing) and is left invariant: starting from g0,
    the base ends at g0 · g(T).

    Args:
        model: a Model with a free or planar base (no gravity or external force is assumed;
            the model's own gravity is not read); its added inertias are part of the
            connection (:func:`mechanical_connection`).
        gait_loop: a :class:`locodyn.gaits.Gait` driving every joint (named joints are matched
            to the model's, unnamed ones taken in model order), integrated over t ∈ [0, T]
            with its exact ṙ; or a callable ``s -> r(s)`` (nq − nq_base,) on s ∈ [0, 1],
            integrated in s with dr/ds from five-point finite differences (step PATH_FD_STEP,
            truncation O(δ⁴)).
        period: T (s) for a gait; by default 1/frequency of its sinusoid / serpenoid terms or
            the span of its periodic spline. Ignored for a callable path.
        steps: number of RKMK4 steps over the cycle (global error O(steps⁻⁴)).
        drag: None (free floating in void: the mechanical connection), or a force model linear
            in the twists — :class:`~locodyn.forces.ResistiveForceTheory`,
            :class:`~locodyn.forces.ViscousDrag` or a sequence of them — for swimming at zero
            Reynolds number (the viscous connection; the model's inertia is then not read).

    Returns:
        :class:`GeometricPhase` (displacement (4, 4) or (3, 3), twist (6,) or (3,)).

    Raises:
        ValueError: fixed base; ``steps`` not a positive integer; a period not positive; a gait
            whose period cannot be inferred (a callable gait, a ramp, a clamped spline, no
            periodic term, periods that do not all divide the longest) and no ``period``; a
            gait that does not drive every joint; a path of the wrong shape; a ``gait_loop``
            neither a Gait nor a callable; or a loop that does not close
            (max |r(T) − r(0)| > LOOP_CLOSURE_TOL (1 + max |r|)).
    """
    if model.base == "fixed":
        raise ValueError(f"model {model.name!r} has a fixed base: no geometric phase")
    integral = isinstance(steps, (int, np.integer)) or (isinstance(steps, (float, np.floating))
                                                        and float(steps).is_integer())
    if not (integral and steps >= 1):
        raise ValueError(f"geometric_phase: steps must be a positive integer, found {steps!r}")
    steps = int(steps)
    if hasattr(gait_loop, "evaluate"):
        T = float(period) if period is not None else _gait_period(gait_loop)
        if not T > 0.0:
            raise ValueError(f"geometric_phase: period must be positive, found {T}")
        times = np.linspace(0.0, T, 2 * steps + 1)
        r, rd = _sample_gait(model, gait_loop, times)
    elif callable(gait_loop):
        T = 1.0
        r, rd = _sample_path(model, gait_loop, np.linspace(0.0, 1.0, 2 * steps + 1))
    else:
        raise ValueError("geometric_phase: gait_loop must be a locodyn Gait or a callable s -> r(s), found "
                         f"{type(gait_loop).__name__}")
    gap = np.max(np.abs(r[-1] - r[0]))
    if gap > LOOP_CLOSURE_TOL * (1.0 + np.max(np.abs(r))):
        if hasattr(gait_loop, "evaluate"):
            raise ValueError(f"geometric_phase: the shape loop does not close: |r(T) − r(0)| = {gap:.3g} "
                             f"(T = {T} s); pass the gait's period")
        raise ValueError(f"geometric_phase: the shape loop does not close: |r(1) − r(0)| = {gap:.3g}; a path "
                         "s -> r(s) must return to r(0) at s = 1")
    # ξ(t) = −𝒜(r(t)) ṙ(t) at the RKMK4 nodes t = 0, h/2, h, …
    if drag is None:
        A = mechanical_connection(model, r)
    else:
        from locodyn.algorithms.viscous import viscous_connection  # viscous imports this module

        A = viscous_connection(model, r, drag)
    xi = -np.einsum("kaj,kj->ka", A, rd)
    h = T / steps
    if model.base == "free":
        R, p = rkmk4(np.ascontiguousarray(xi), h)
        return GeometricPhase(se3.to_homogeneous(R, p), se3.log(R, p))
    R, p = rkmk4(np.ascontiguousarray(xi), h)
    return GeometricPhase(se2.to_homogeneous(R, p), se2.log(R, p))


__all__ = ["GeometricPhase", "geometric_phase", "locked_inertia", "mechanical_connection"]
