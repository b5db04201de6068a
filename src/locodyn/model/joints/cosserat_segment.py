"""The Cosserat segment: a rod segment of piecewise-constant strain (PCS) as a joint whose motion
subspace depends on q (Renda et al. 2018, "Discrete Cosserat approach for multisection soft
manipulator dynamics", IEEE T-RO; SoRoSim's PCS).

A segment of reference length ℓ (m) carries a strain ξ = ξ₀ + B q ∈ se(3), constant along it, in
the code's (linear, angular) order (stretch, shear y, shear z, torsion, bend y, bend z; 1/m for
the angular rows, dimensionless for the linear ones); ξ₀ (6,) is the reference strain ((1, 0, 0,
0, 0, 0): straight along the body x axis) and B (6, k) selects the k strain components that the
joint's coordinates q (k,) control. With X = ℓ ξ (the segment's twist exponent):

* g_joint(q) = exp_SE(3)(X^), the tip frame (the body frame) in the segment's start frame (the
  joint frame): (R, p) = (exp ω^, J_l(ω) v) for X = (v, ω);
* the body-frame joint twist ν_J = S(q) q̇ with S(q) = T(X) ℓ B, T(X) = dexp_{−X} =
  Σ_n (−ad_X)ⁿ / (n + 1)! the right-trivialised tangent of exp (g⁻¹ ġ = T(X) Ẋ);
* the bias Ṡ q̇ = (d/dt T(X)) Ẋ at fixed q̇, Ẋ = ℓ B q̇ (:func:`write_state`).

ad_X on se(3) satisfies ad⁵ + 2θ² ad³ + θ⁴ ad = 0 (θ = |ω|), so T(X) = Σ_{n≤4} a_n(θ) ad_Xⁿ with
the coefficients of Renda et al. (2018, eq. 12, for dexp_{+X}; here the odd ones change sign),
written with :func:`locodyn.lie.so3.trig_series` s_m (no cancellation at small θ):

    a₁ = −(4 s₂ − s₁)/2,  a₂ = (5 s₃ − s₂)/2,  a₃ = −(s₃ − 2 s₄)/2,  a₄ = (s₄ − 3 s₅)/2,

and their derivatives by s_m'(θ)/θ = m s_{m+2} − s_{m+1} (exact; b_n = a_n'/θ below).

Coordinates are Euclidean (q ⊕ q̇ dt = q + q̇ dt: :mod:`locodyn.model.joints.euclidean`), neutral
q = 0. The kernels see a segment through the model's **state table** (:mod:`locodyn.model.layout`,
:func:`locodyn.model.state_table.state_kernel_data`): per state, its row holds the placement
times g_joint(q) as the joint's placement, S(q) as its subspace and Ṡ q̇ as its bias, and the
compiled ``joint_transform`` dispatch gives this kind the identity; the simulator rewrites that
table at every integrator stage (:func:`locodyn.sim.stage.kinematics_stage`). On that table the
rigid algorithms take a segment, one state or a batch (state by state): rnea, crba, aba, the
nonlinear effects and gravity, the kinematics and Jacobians, the centroidal quantities and
energies, locomotion_dynamics (imposed or passive segments), the locked inertia and the
mechanical and viscous connections; the parts that do not take it refuse it naming the joint
(:func:`locodyn.model.state_table.require_constant_subspace`). The symbolic twin builds the same
g_joint(q), S(q) and Ṡ q̇ as CasADi expressions from the :class:`Segment`
(:mod:`locodyn.symbolic.segment`, read by ``symbolic._spatial.body_data``), with the s_m as
series in θ² below the same switch, regular with their derivatives at θ = 0. The segment has no
URDF or MJCF element.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from locodyn.lie import so3
from locodyn.model.joints import euclidean
from locodyn.model.joints.kind import JointKind

CODE = 6

#: the strain components in the code's (linear, angular) order, the names of the builder's ``strains``
STRAIN_NAMES = ("stretch", "shear_y", "shear_z", "torsion", "bend_y", "bend_z")
#: the reference strain ξ₀ by default: the straight, unstretched segment along the body x axis
STRAIGHT = (1.0, 0.0, 0.0, 0.0, 0.0, 0.0)
#: columns of a segment's parameter row (the model's ``kernel_segments``): ℓ ξ₀ (6), then ℓ B
#: (6 × 6 row-major, first k columns used)
N_PARAMS = 42


@dataclass(frozen=True, eq=False)
class Segment:
    """The parameters of one segment joint: ``body`` its body index, ``length`` ℓ (m),
    ``reference_strain`` ξ₀ (6,) and ``basis`` B (6, k) (see the module docstring)."""

    body: int
    length: float
    reference_strain: np.ndarray
    basis: np.ndarray

    @property
    def k(self) -> int:
        """The number of coordinates (and rates) of the joint."""
        return int(self.basis.shape[1])

    def params(self) -> np.ndarray:
        """Its parameter row (N_PARAMS,): ℓ ξ₀, then ℓ B as 6 × 6 row-major (first k columns)."""
        row = np.zeros(N_PARAMS)
        row[:6] = self.length * self.reference_strain
        LB = np.zeros((6, 6))
        LB[:, : self.k] = self.length * self.basis
        row[6:] = LB.reshape(36)
        return row


def basis_matrix(strains, where: str) -> np.ndarray:
    """B (6, k) float64 from a tuple of strain names (:data:`STRAIN_NAMES`) or a (6, k) array,
    checked: 1 ≤ k ≤ 6, finite, of full column rank. ModelError naming ``where`` otherwise."""
    from locodyn.errors import ModelError

    if isinstance(strains, str):
        strains = (strains,)
    if isinstance(strains, (tuple, list)) and all(isinstance(s, str) for s in strains):
        unknown = [s for s in strains if s not in STRAIN_NAMES]
        if unknown:
            raise ModelError(f"{where}: strains: unknown strain name(s) {unknown}; expected names among "
                             f"{list(STRAIN_NAMES)}")
        if not strains or len(set(strains)) != len(strains):
            raise ModelError(f"{where}: strains must name 1 to 6 distinct components of {list(STRAIN_NAMES)}, "
                             f"found {list(strains)}")
        B = np.zeros((6, len(strains)))
        for c, s in enumerate(strains):
            B[STRAIN_NAMES.index(s), c] = 1.0
        return B
    try:
        B = np.array(strains, dtype=np.float64)
    except (TypeError, ValueError):
        raise ModelError(f"{where}: strains must be strain names {list(STRAIN_NAMES)} or a (6, k) matrix, "
                         f"found {strains!r}") from None
    if B.ndim != 2 or B.shape[0] != 6 or not 1 <= B.shape[1] <= 6:
        raise ModelError(f"{where}: strains as a matrix must have shape (6, k) with 1 ≤ k ≤ 6 (rows stretch, "
                         f"shear_y, shear_z, torsion, bend_y, bend_z), found shape {B.shape}")
    if not np.all(np.isfinite(B)):
        raise ModelError(f"{where}: strains: the matrix B must be finite, found {B.tolist()}")
    rank = np.linalg.matrix_rank(B)
    if rank < B.shape[1]:
        raise ModelError(f"{where}: strains: B (6, {B.shape[1]}) must have full column rank {B.shape[1]}, "
                         f"found rank {rank} (its columns are dependent)")
    return B


@njit(cache=True, inline="always")
def _ad(x, y, out):
    """out = ad_x y = (ω × v_y + v × ω_y, ω × ω_y) for x = (v, ω), y (6,) ((linear, angular))."""
    v0, v1, v2, w0, w1, w2 = x[0], x[1], x[2], x[3], x[4], x[5]
    a0, a1, a2, b0, b1, b2 = y[0], y[1], y[2], y[3], y[4], y[5]
    out[0] = w1 * a2 - w2 * a1 + v1 * b2 - v2 * b1
    out[1] = w2 * a0 - w0 * a2 + v2 * b0 - v0 * b2
    out[2] = w0 * a1 - w1 * a0 + v0 * b1 - v1 * b0
    out[3] = w1 * b2 - w2 * b1
    out[4] = w2 * b0 - w0 * b2
    out[5] = w0 * b1 - w1 * b0


#: length of the scratch of :func:`write_state` (float64): X, Z, y, t (6 each), w (5 × 6), u
#: (4 × 6), three ad products (6 each), the trig series s (8), the coefficients a, b (5 each)
N_SCRATCH = 4 * 6 + 30 + 24 + 18 + 8 + 10


@njit(cache=True)
def tangent_coefficients_into(theta, s, a, b):
    """a (5,), b (5,): T(X) = Σ_{n≤4} a_n ad_Xⁿ (a₀ = 1) for θ = |ω| (rad) of X = (v, ω), and
    b_n = a_n'(θ)/θ (b₀ = 0), the factors of their rates: ȧ_n = b_n (ω · ω̇). Regular at θ = 0.
    ``s`` (8,) scratch: s_m = trig_series(θ, m)."""
    for m in range(1, 8):
        s[m] = so3.trig_series(theta, m)
    # Renda et al. (2018) eq. 12 with ad → −ad, in the s_m of trig_series
    a[0] = 1.0
    a[1] = -(4.0 * s[2] - s[1]) / 2.0
    a[2] = (5.0 * s[3] - s[2]) / 2.0
    a[3] = -(s[3] - 2.0 * s[4]) / 2.0
    a[4] = (s[4] - 3.0 * s[5]) / 2.0
    # d_m = s_m'(θ)/θ = m s_{m+2} − s_{m+1}, and b_n the same combinations of the d_m
    d1, d2, d3 = s[3] - s[2], 2.0 * s[4] - s[3], 3.0 * s[5] - s[4]
    d4, d5 = 4.0 * s[6] - s[5], 5.0 * s[7] - s[6]
    b[0] = 0.0
    b[1] = -(4.0 * d2 - d1) / 2.0
    b[2] = (5.0 * d3 - d2) / 2.0
    b[3] = -(d3 - 2.0 * d4) / 2.0
    b[4] = (d4 - 3.0 * d5) / 2.0


def tangent_coefficients(theta):
    """(a (5,), b (5,)) of :func:`tangent_coefficients_into`, allocated (for checks and tests)."""
    a, b = np.empty(5), np.empty(5)
    tangent_coefficients_into(float(theta), np.empty(8), a, b)
    return a, b


@njit(cache=True)
def transform_of(X, R, p):
    """(R (3, 3), p (3,)) = exp_SE(3)(X^) for the twist X = ℓ ξ (6,): R = exp ω^, p = J_l(ω) v,
    J_l = 1 + s₂ ω^ + s₃ ω^² (Barfoot); no allocation."""
    w0, w1, w2 = X[3], X[4], X[5]
    tt = w0 * w0 + w1 * w1 + w2 * w2
    theta = np.sqrt(tt)
    s1, s2, s3 = so3.trig_series(theta, 1), so3.trig_series(theta, 2), so3.trig_series(theta, 3)
    # exp ω^ = 1 + s₁ ω^ + s₂ ω^²,  J_l = 1 + s₂ ω^ + s₃ ω^²,  ω^² = ω ωᵀ − θ² 1
    W0 = (0.0, -w2, w1)
    W1 = (w2, 0.0, -w0)
    W2 = (-w1, w0, 0.0)
    om = (w0, w1, w2)
    for r in range(3):
        Wr = W0 if r == 0 else (W1 if r == 1 else W2)
        acc = 0.0
        for c in range(3):
            e = 1.0 if r == c else 0.0
            sq = om[r] * om[c] - tt * e
            R[r, c] = e + s1 * Wr[c] + s2 * sq
            acc += (e + s2 * Wr[c] + s3 * sq) * X[c]
        p[r] = acc


@njit(cache=True)
def write_state(params, q, iq, v, iv, k, R, p, S, bias, scratch):
    """One segment at one state, from its parameter row ``params`` (N_PARAMS,) (:meth:`Segment.params`),
    its coordinates q[iq:iq+k] and rates v[iv:iv+k]: g_joint = (R (3, 3), p (3,)) (m), S (6, 6)
    (first k columns: S(q) = T(X) ℓ B) and ``bias`` (6,) = Ṡ q̇ in the body frame (m/s², rad/s²):
    the joint's own term of the velocity-product acceleration c = ν × S q̇ + Ṡ q̇. ``scratch``
    (N_SCRATCH,) float64: no allocation (the simulator calls it at every stage)."""
    X, Z, y, t = scratch[0:6], scratch[6:12], scratch[12:18], scratch[18:24]
    w = scratch[24:54].reshape((5, 6))
    u = scratch[54:78].reshape((4, 6))
    x1, x2, x11 = scratch[78:84], scratch[84:90], scratch[90:96]
    s, a, b = scratch[96:104], scratch[104:109], scratch[109:114]
    # X = ℓ ξ₀ + ℓ B q,  Z = Ẋ = ℓ B q̇
    for r in range(6):
        x = params[r]
        z = 0.0
        for c in range(k):
            x += params[6 + 6 * r + c] * q[iq + c]
            z += params[6 + 6 * r + c] * v[iv + c]
        X[r] = x
        Z[r] = z
    transform_of(X, R, p)
    theta = np.sqrt(X[3] * X[3] + X[4] * X[4] + X[5] * X[5])
    tangent_coefficients_into(theta, s, a, b)
    # S_c = T(X) (ℓ B)_c = Σ_n a_n ad_Xⁿ (ℓ B)_c
    for c in range(k):
        for r in range(6):
            y[r] = params[6 + 6 * r + c]
            S[r, c] = y[r]
        for n in range(1, 5):
            _ad(X, y, t)
            for r in range(6):
                y[r] = t[r]
                S[r, c] += a[n] * y[r]
    # Ṡ q̇ = Σ_n [ȧ_n adₓⁿ Z + a_n Σ_{j<n} adₓʲ ad_Z adₓⁿ⁻¹⁻ʲ Z],  ȧ_n = b_n (ω · ω̇), ad_Z Z = 0:
    #      = Σ_n b_n (ω·ω̇) w_n + a₂ u₁ + a₃ (u₂ + adₓ u₁) + a₄ (u₃ + adₓ u₂ + adₓ² u₁),
    # with w_n = adₓⁿ Z and u_m = ad_Z w_m
    rate = X[3] * Z[3] + X[4] * Z[4] + X[5] * Z[5]
    for r in range(6):
        w[0, r] = Z[r]
    for n in range(1, 5):
        _ad(X, w[n - 1], w[n])
    for m in range(1, 4):
        _ad(Z, w[m], u[m])
    _ad(X, u[1], x1)
    _ad(X, u[2], x2)
    _ad(X, x1, x11)
    for r in range(6):
        acc = 0.0
        for n in range(1, 5):
            acc += b[n] * rate * w[n, r]
        bias[r] = acc + a[2] * u[1, r] + a[3] * (u[2, r] + x1[r]) + a[4] * (u[3, r] + x2[r] + x11[r])


@njit(cache=True, inline="always")
def transform(axis, q, iq, R, p):
    """The compiled dispatch's g_joint for this kind: the identity. The state table already holds
    the segment's placement times exp(ℓ ξ^) as its placement (:func:`write_state`), so the
    kinematics kernels must not apply it again; ``axis`` unused."""
    for r in range(3):
        p[r] = 0.0
        for c in range(3):
            R[r, c] = 1.0 if r == c else 0.0


def _subspace(axis):
    raise NotImplementedError("a Cosserat segment's S depends on q: Segment and write_state compute it")


def _symbolic(axis, q, iq):
    raise NotImplementedError("a Cosserat segment's g_joint depends on its Segment (ℓ, ξ₀, B), not on an axis: "
                              "the twin builds it with locodyn.symbolic.segment.segment_at (body_data)")


def _random(rng, lower, upper):
    """q (k,) uniform in [lower, upper] (the joint's limits, (k,) each, in the units of the strains)."""
    return rng.uniform(lower, upper)


#: nq = nv = 0 here: a segment's count k is per joint (the model's ``joint_nq`` / ``joint_nv``);
#: its neutral configuration is q = 0 (k,), the reference strain (:meth:`locodyn.Model.neutral`)
KIND = JointKind(CODE, "cosserat_segment", 0, 0, False, _subspace, _symbolic, neutral=euclidean.neutral,
                 random=_random, rate_unit="", variable_subspace=True)
