"""The macro-continuous algorithm's driver: the static program of a rod, one call at an instant.

:class:`ImposedProgram` tabulates a rod's fields (𝓜, ξ₀, added inertia densities of the loads)
once on the RKMK4 grid of :mod:`locodyn.cosserat.imposed`, with the rigid head, tip and interior
bodies (:class:`AttachedBody`); :func:`evaluate` runs the kernels at one time — the forward sweep,
the loads, the head's Newton–Euler equation (or the anchorages' kinematics, their contacts split
by :func:`distribute_contacts`), the stress field — and returns an :class:`ImposedResult`;
:func:`imposed_dynamics` is the one-call form. The equations are in
:mod:`locodyn.cosserat.imposed`'s docstring.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from locodyn.cosserat._checks import finite_number
from locodyn.cosserat.imposed import (
    RK4_C,
    forward_sweep,
    load_integral,
    node_motion,
    point_bodies,
    stress_at_nodes,
)
from locodyn.lie import se3


def _matrix6(label, value):
    if value is None:
        return np.zeros((6, 6))
    A = np.asarray(value, dtype=np.float64)
    if A.shape != (6, 6) or not np.all(np.isfinite(A)) or np.max(np.abs(A - A.T)) > 1e-9 * max(
            1.0, float(np.max(np.abs(A)))):
        raise ValueError(f"{label} must be a finite symmetric 6×6 spatial inertia ((linear, "
                         f"angular) order, kg, kg m, kg m²), found {np.shape(value)} {value!r}")
    return A


def _vector6(label, value):
    if value is None:
        return np.zeros(6)
    v = np.asarray(value, dtype=np.float64)
    if v.shape != (6,) or not np.all(np.isfinite(v)):
        raise ValueError(f"{label} must be 6 finite numbers (linear, angular), found {value!r}")
    return v


def _pose(value, label="head_pose"):
    if value is None:
        return np.eye(3), np.zeros(3)
    try:
        R, p = value
        R = np.asarray(R, dtype=np.float64)
        p = np.asarray(p, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{label} must be (R (3, 3), p (3,)), found {value!r}") from None
    if R.shape != (3, 3) or p.shape != (3,) or not (np.all(np.isfinite(R)) and np.all(np.isfinite(p))):
        raise ValueError(f"{label} must be (R (3, 3), p (3,)) finite, found shapes "
                         f"{R.shape}, {p.shape}")
    if np.max(np.abs(R.T @ R - np.eye(3))) > 1e-9 or np.linalg.det(R) < 0.0:
        raise ValueError(f"{label}: R must be a rotation matrix (RᵀR = I, det R = 1)")
    return R, p


class AttachedBody:
    """A rigid body fixed to the rod's section at X (m), an interior grid node 0 < X < L (a
    battery pack, a segment's electronics).

    Args:
        X: the section's reference arc length (m).
        inertia: (6, 6) spatial inertia of the body in its own frame ((linear, angular) order,
            kg, kg m, kg m²), e.g. ``locodyn.model.model.spatial_inertia(m, com, I_com)``.
        offset: optional pose (R (3, 3), p (3,)) of the body frame in the section frame at X
            (m); identity by default (the body frame is the section frame).

    Attributes ``section_inertia`` (6, 6): the inertia carried to the section frame,
    Ad_{o⁻¹}ᵀ M Ad_{o⁻¹}; ``wrench_to_section`` (6, 6): Ad_{o⁻¹}ᵀ, which carries a wrench in
    the body frame to the section frame.
    """

    def __init__(self, X, inertia, offset=None):
        try:
            self.X = float(X)
        except (TypeError, ValueError):
            raise ValueError(f"AttachedBody: X must be a number (m), found {X!r}") from None
        if not np.isfinite(self.X):
            raise ValueError(f"AttachedBody: X must be finite (m), found {X!r}")
        self.inertia = _matrix6("AttachedBody: inertia", inertia)
        R_o, p_o = _pose(offset, "AttachedBody: offset")
        self.offset = (R_o, p_o)
        A = se3.adjoint_inverse(R_o, p_o)
        self.wrench_to_section = A.T
        self.section_inertia = A.T @ self.inertia @ A

    def __repr__(self):
        return f"AttachedBody(X={self.X!r})"


class ImposedProgram:
    """The static tables of the algorithm for one rod, grid and environment.

    Args:
        rod: the :class:`~locodyn.cosserat.rod.Rod` (its 𝓜(X) and ξ₀(X)).
        intervals: N ≥ 1 equal intervals of length h = L/N along X.
        head_inertia: optional 6×6 spatial inertia of a rigid head body (head frame at X = 0;
            (linear, angular) order, kg, kg m, kg m²).
        tip_inertia: the same for a rigid tip body (tip section frame at X = L).
        loads: a sequence of :mod:`locodyn.cosserat.loads` models (added inertia densities are
            tabulated here, distributed forces evaluated at each call).
        bodies: a sequence of :class:`AttachedBody`, rigid bodies at interior grid nodes.
    """

    def __init__(self, rod, intervals=32, head_inertia=None, tip_inertia=None, loads=(),
                 bodies=()):
        from locodyn.cosserat.rod import Rod

        if not isinstance(rod, Rod):
            raise ValueError(f"rod must be a locodyn.cosserat.Rod, found {rod!r}")
        if isinstance(intervals, bool) or not isinstance(intervals, (int, np.integer)) or intervals < 1:
            raise ValueError(f"intervals must be an integer ≥ 1, found {intervals!r}")
        self.rod = rod
        self.N = int(intervals)
        self.h = rod.length / self.N
        self.X = np.linspace(0.0, rod.length, self.N + 1)
        self.grid = np.linspace(0.0, rod.length, 2 * self.N + 1)
        self.stage_X = (self.X[:-1, None] + self.h * RK4_C[None, :])
        # node quadrature of a smooth field: composite Simpson, 3/8 on an odd tail (order 4)
        self.node_weights = _piecewise_weights(self.N, self.h)
        self.xi0 = rod.reference_strain(self.grid)
        self.M_rigid = rod.mass_density(self.grid)
        self.loads = tuple(loads)
        for load in self.loads:
            if not hasattr(load, "distributed"):
                raise ValueError(f"loads: each load must be a locodyn.cosserat.loads model, "
                                 f"found {load!r}")
        self.M = self.M_rigid.copy()
        for load in self.loads:
            extra = load.inertia_density(self.grid, rod)
            if extra is not None:
                self.M += extra
        self.head_inertia = _matrix6("head_inertia", head_inertia)
        self.tip_inertia = _matrix6("tip_inertia", tip_inertia)
        self.bodies = tuple(bodies)
        for body in self.bodies:
            if not isinstance(body, AttachedBody):
                raise ValueError(f"bodies: each must be a locodyn.cosserat AttachedBody, found "
                                 f"{body!r}")
        self.body_nodes = np.array([self.node_index(body.X, "bodies") for body in self.bodies],
                                   dtype=np.int64)
        for body, n in zip(self.bodies, self.body_nodes):
            if not 0 < n < self.N:
                raise ValueError(f"bodies: X = {body.X!r} m must be an interior node (0 < X < L "
                                 f"= {self.rod.length!r} m); use head_inertia / tip_inertia for "
                                 f"the ends")
        k = len(self.bodies)
        self.body_inertia = np.array([b.section_inertia for b in self.bodies]).reshape(k, 6, 6)
        N = self.N
        self._R = np.empty((N + 1, 3, 3))
        self._p = np.empty((N + 1, 3))
        self._a = np.empty((N + 1, 6))
        self._b = np.empty((N + 1, 6))
        self._Mc = np.empty((N + 1, 6, 6))
        self._Bc = np.empty((N + 1, 6))
        self._Pc = np.empty((N + 1, 6))
        self._Ec = np.empty(N + 1)
        self._Fc = np.zeros((N + 1, 6))
        self._sR = np.empty((N, 4, 3, 3))
        self._sp = np.empty((N, 4, 3))
        self._seta = np.empty((N, 4, 6))
        self._bM = np.empty((k, 6, 6))
        self._bB = np.empty((k, 6))
        self._bP = np.empty((k, 6))
        self._bE = np.empty(k)
        self._beta = np.empty((k, 6))

    def node_index(self, X, label="anchorage"):
        """The node n with X_n = X (ValueError if X is not a node of the grid)."""
        n = int(round(float(X) / self.h))
        if not (0 <= n <= self.N) or abs(n * self.h - float(X)) > 1e-9 * self.rod.length:
            raise ValueError(f"{label}: X = {X!r} m must be a node j·L/N of the grid "
                             f"(L = {self.rod.length!r} m, N = {self.N} intervals)")
        return n


@dataclass
class ImposedResult:
    """One evaluation of the macro-continuous algorithm. Frames: 'section' is the section frame
    at X (x along the tangent); world quantities are about the world origin. SI units.

    Attributes:
        X: (N+1,) nodes (m).
        head_acceleration: (6,) η̇₀, head frame (m/s², rad/s²).
        head_twist: (6,) η₀, head frame (m/s, rad/s) (given, or from the anchorage).
        R, p: (N+1, 3, 3), (N+1, 3) section poses in the world (m).
        twist, acceleration: (N+1, 6) η(X), η̇(X), section frame.
        strain, strain_rate: (N+1, 6) ξ(X), ξ̇(X), section frame.
        stress: (N+1, 6) Λ(X) = (N, C) (N, N m), section frame: the wrench the part beyond X
            exerts on the part before; the torque C is what the muscles must produce. Λ jumps
            by −(contact) across an anchored node X_a; there it is the limit X → X_a⁺.
        momentum: (6,) (P, H) of head + rod + attached + tip bodies in the world, about its origin
            (kg m/s, kg m²/s); with an added mass load, the fluid's impulse is included.
        locked_inertia: (6, 6) 𝕄(L) + head, attached and tip inertias in the head frame.
        tip_residual: (6,) Λ(L) − f₊ (N, N m), zero up to rounding: the check of the solve.
        kinetic_energy: ½ ∫ ηᵀ𝓜η dX + the end and attached bodies' (J), added mass included.
        actuation_power: −∫₀^L Λ · ξ̇ dX (W), the power the imposed strain (the muscles) puts
            into the body: d(kinetic energy)/dt = actuation_power + the external loads' power
            (∫ f̄·η dX and the end wrenches'). Integrated on the nodes piecewise between the
            nodes where Λ jumps (anchors, attached bodies), with Λ's one-sided limits there:
            composite Simpson on each piece, its last three intervals by Simpson's 3/8 rule
            when their number is odd (order 4), the trapezoid on a one-interval piece.
        contact: (6,) the anchorage wrench on the rod at X_a (section frame, N, N m), or None;
            with several anchors, the first (least X) anchor's.
        anchor: the anchored node index, or None; with several anchors, the first one.
        anchors: (k,) tuple of the anchored node indices, increasing (empty: none).
        contacts: (k, 6) the contact wrench on the rod at each anchor (its section frame, N,
            N m): the weighted minimum-norm distribution of the total (see :func:`evaluate`).
        body_wrenches: (k_b, 6) for each attached body, the jump Λ(X_b⁺) − Λ(X_b⁻) (section
            frame, N, N m): its inertial wrench M_b η̇_b − ad_{η_b}ᵀ M_b η_b minus the external
            wrenches on it. Λ at the node X_b is the limit X → X_b⁺.
    """

    X: np.ndarray
    head_acceleration: np.ndarray
    head_twist: np.ndarray
    R: np.ndarray
    p: np.ndarray
    twist: np.ndarray
    acceleration: np.ndarray
    strain: np.ndarray
    strain_rate: np.ndarray
    stress: np.ndarray
    momentum: np.ndarray
    locked_inertia: np.ndarray
    tip_residual: np.ndarray
    kinetic_energy: float = 0.0
    actuation_power: float = 0.0
    contact: np.ndarray | None = None
    anchor: int | None = None
    anchors: tuple = ()
    contacts: np.ndarray | None = None
    body_wrenches: np.ndarray | None = None


def _strain_tables(program, gait, t):
    from locodyn.cosserat.gaits import StrainGait

    if not isinstance(gait, StrainGait):
        raise ValueError(f"gait must be a locodyn.cosserat gait (TravellingWave, ConstantStrain, "
                         f"Ramp, SumOfGaits, UserStrain), found {gait!r}")
    d, dd, ddd = gait.evaluate(program.grid, t)
    return program.xi0 + d, dd, ddd


def _sweep(program, xi, xid, xidd, eta0):
    forward_sweep(program.h, xi, xid, xidd, program.M, eta0, program._R, program._p, program._a,
                  program._b, program._Mc, program._Bc, program._Pc, program._Ec, program._sR,
                  program._sp, program._seta)


def _end_wrench(program, which, inertia, R, p, eta):
    total = np.zeros(6)
    for load in program.loads:
        w = load.end_wrench(which, inertia, R, p, eta, program.rod)
        if w is not None:
            total += w
    return total


#: consistency of several anchored sections: the head twists (accelerations) they imply must
#: agree to this fraction of the largest |a(X)| (|b(X)|) along the rod. A strain that moves the
#: anchors rigidly relative to each other gives a(X_i) = a(X_j) up to round-off (observed
#: ≤ 1e-15 relative for a stretching wave with anchors one wavelength apart); an inconsistent
#: set misses by O(1)
ANCHOR_CONSISTENCY_TOL = 1e-9


def _anchor_nodes(anchor):
    """None / a node / a sequence of nodes → an increasing tuple of distinct nodes."""
    if anchor is None:
        return ()
    if isinstance(anchor, (int, np.integer)):
        return (int(anchor),)
    return tuple(sorted({int(n) for n in anchor}))


def _check_consistent(program, nodes, table, what):
    """Raise when the head twists / accelerations −table[n] implied by the anchors differ."""
    ref = table[nodes[0]]
    scale = float(np.max(np.abs(table)))
    for n in nodes[1:]:
        mismatch = float(np.max(np.abs(table[n] - ref)))
        if mismatch > ANCHOR_CONSISTENCY_TOL * scale:
            X = program.X
            raise ValueError(
                f"anchorages: the anchored sections X = {X[nodes[0]]:.6g} m and X = {X[n]:.6g} m "
                f"imply different head {what}s (max difference {mismatch:.3e}, "
                f"{mismatch / scale:.3e} of the largest along the rod; tolerance "
                f"{ANCHOR_CONSISTENCY_TOL:.0e}): the imposed strain does not move them rigidly "
                f"relative to each other (anchored nodes {list(nodes)})")


def _contact_weights(weights, k):
    """(k, 6) positive weights from None, (k,) or (k, 6)."""
    if weights is None:
        return np.ones((k, 6))
    w = np.asarray(weights, dtype=np.float64)
    if w.shape == (k,):
        w = np.repeat(w[:, None], 6, axis=1)
    if w.shape != (k, 6) or not np.all(np.isfinite(w) & (w > 0.0)):
        raise ValueError(f"anchor_weights: expected {k} finite weights > 0 (one per anchored "
                         f"section) or ({k}, 6) (one per wrench component), found "
                         f"{np.asarray(weights).tolist()!r}")
    return w


def distribute_contacts(T, residual, weights):
    """The minimum-norm contact wrenches F_a (k, 6) with Σ_a T_a F_a = residual.

    Args:
        T: (k, 6, 6) T_a = Ad_{g_a⁻¹}ᵀ, which carries a wrench in anchor a's section frame to the
            head frame; residual: (6,) the total contact wrench needed (head frame, N, N m);
        weights: (k, 6) positive w_a: the distribution minimises Σ_a Σ_i w_ai F_ai² (a heavier
            weight, less force), as ``locodyn.constraint_forces(weights=)``.
    """
    # min Σ wF² s.t. Σ T_a F_a = r:  F_a = W_a⁻¹ T_aᵀ μ,  (Σ_a T_a W_a⁻¹ T_aᵀ) μ = r
    Winv = 1.0 / weights
    S = np.einsum("aij,aj,akj->ik", T, Winv, T)
    mu = np.linalg.solve(S, residual)
    return Winv * np.einsum("aji,j->ai", T, mu)


@lru_cache(maxsize=256)
def _piecewise_weights(m, h):
    """Order-4 weights (m+1,) on m ≥ 1 equal intervals: composite Simpson, the last three
    intervals by Simpson's 3/8 rule for an odd m ≥ 3, the trapezoid for m = 1 (cached, read-only)."""
    w = np.zeros(m + 1)
    if m == 1:
        w[:] = 0.5 * h
    else:
        even = m if m % 2 == 0 else m - 3
        # Simpson h/3 (1, 4, 1) on each pair of intervals
        w[1:even:2] += 4.0 * h / 3.0
        w[0:even:2] += h / 3.0
        w[2:even + 1:2] += h / 3.0
        if even < m:
            # Simpson's 3/8: 3h/8 (1, 3, 3, 1)
            w[even:] += (3.0 * h / 8.0) * np.array([1.0, 3.0, 3.0, 1.0])
    w.setflags(write=False)
    return w


def _piecewise_power(program, stress, rate, jump):
    """−∫ Λ·ξ̇ dX (W) from the node values (N+1, 6) (Λ at a jump node is Λ(X⁺)), the jumps
    {node: Λ(X⁺) − Λ(X⁻)}: each piece between jump nodes by :func:`_piecewise_weights`."""
    N, h = program.N, program.h
    density = -np.einsum("nk,nk->n", stress, rate)
    if not jump or list(jump) == [0]:
        return float(program.node_weights @ density)
    cuts = sorted(n for n in jump if 0 < n < N)
    total = 0.0
    start = 0
    for end in cuts + [N]:
        d = density[start:end + 1].copy()
        if end in jump:
            # the piece ends at X_end⁻: Λ(X⁻) = Λ(X⁺) − jump
            d[-1] = -float((stress[end] - jump[end]) @ rate[end])
        total += _piecewise_weights(end - start, h) @ d
        start = end
    return float(total)


def evaluate(program, gait, t, head_pose, head_twist, head_wrench=None, tip_wrench=None,
             anchor=None, body_wrenches=None, anchor_weights=None):
    """The macro-continuous algorithm at time t on a built :class:`ImposedProgram`.

    Args:
        gait: the imposed strain law; head_pose (R, p) world; head_twist η₀ (6,) head frame —
            ignored (computed) when ``anchor`` is given.
        head_wrench, tip_wrench: external wrenches (6,) on the head (head frame, at its origin)
            and on the tip (tip section frame), besides the loads.
        anchor: a node index n_a, or a sequence of node indices, whose sections are held fixed
            (η(X_a) = 0, η̇(X_a) = 0), or None. Several anchors must be kinematically consistent
            (they imply the same η₀ and η̇₀, to :data:`ANCHOR_CONSISTENCY_TOL`; else ValueError);
            their contact wrenches are then statically indeterminate and the result gives the
            weighted minimum-norm distribution (:func:`distribute_contacts`).
        body_wrenches: (k_b, 6) external wrenches on the attached bodies (each in its body
            frame, at its origin; N, N m), besides the loads; zero by default.
        anchor_weights: None, (k,) or (k, 6) positive weights of the contact distribution, one
            per anchored section (increasing X) or per wrench component of each (section frame).
    """
    R_h, p_h = head_pose
    xi, xid, xidd = _strain_tables(program, gait, t)
    F_h = _vector6("head_wrench", head_wrench)
    F_t = _vector6("tip_wrench", tip_wrench)
    nodes = _anchor_nodes(anchor)
    kb = program.body_nodes.shape[0]
    if body_wrenches is None:
        F_b = np.zeros((kb, 6))
    else:
        F_b = np.asarray(body_wrenches, dtype=np.float64)
        if F_b.shape != (kb, 6) or not np.all(np.isfinite(F_b)):
            raise ValueError(f"body_wrenches must be ({kb}, 6) finite (one wrench per attached "
                             f"body, body frame), found shape {np.shape(body_wrenches)}")
    if nodes:
        # forward locomotion kinematics: η(X_a) = Ad_{g⁻¹}(η₀ + a(X_a)) = 0 ⇒ η₀ = −a(X_a);
        # a does not depend on η₀, a first sweep with any η₀ gives it
        _sweep(program, xi, xid, xidd, np.zeros(6))
        if len(nodes) > 1:
            _check_consistent(program, nodes, program._a, "twist")
        eta0 = -program._a[nodes[0]].copy()
    else:
        eta0 = _vector6("head_twist", head_twist)
    _sweep(program, xi, xid, xidd, eta0)
    N = program.N
    R, p, a, b = program._R, program._p, program._a, program._b
    if len(nodes) > 1:
        _check_consistent(program, nodes, b, "acceleration")
    # world poses of the stages, then f̄ (section frame) there
    fbar = np.zeros((N, 4, 6))
    if program.loads:
        sRw = np.einsum("ij,nkjl->nkil", R_h, program._sR)
        spw = p_h + np.einsum("ij,nkj->nki", R_h, program._sp)
    for load in program.loads:
        f = load.distributed(program.stage_X.reshape(-1), sRw.reshape(-1, 3, 3),
                             spw.reshape(-1, 3), program._seta.reshape(-1, 6), program.rod)
        if f is not None:
            fbar += np.asarray(f).reshape(N, 4, 6)
    load_integral(program.h, program._sR, program._sp, fbar, program._Fc)
    Mh, Mt = program.head_inertia, program.tip_inertia
    A_L = se3.adjoint_inverse(R[N], p[N])
    eta_L = A_L @ (eta0 + a[N])
    Rw_L, pw_L = R_h @ R[N], p_h + R_h @ p[N]
    F_h = F_h + _end_wrench(program, "head", Mh, R_h, p_h, eta0)
    F_t = F_t + _end_wrench(program, "tip", Mt, Rw_L, pw_L, eta_L)
    # attached bodies: point inertias A_bᵀ M_b A_b at X_b, their bias and momentum
    bn = program.body_nodes
    F_bs = np.zeros((kb, 6))
    T_b = np.zeros((kb, 6, 6))
    body_M, body_B, body_F = 0.0, 0.0, 0.0
    if kb:
        point_bodies(R, p, eta0, a, b, bn, program.body_inertia, program._bM, program._bB,
                     program._bP, program._bE, program._beta)
        for i, body in enumerate(program.bodies):
            n = bn[i]
            # the external wrench in the section frame: the user's (body frame) and the loads'
            F_bs[i] = body.wrench_to_section @ F_b[i] + _end_wrench(
                program, "body", body.section_inertia, R_h @ R[n], p_h + R_h @ p[n],
                program._beta[i])
            # T_b = Ad_{g_b⁻¹}ᵀ carries a section-frame wrench at X_b to the head frame
            T_b[i] = se3.adjoint_inverse(R[n], p[n]).T
        body_M = program._bM.sum(axis=0)
        body_B = program._bB.sum(axis=0)
        body_F = np.einsum("bij,bj->i", T_b, F_bs)
    # total Newton–Euler in the head frame: 𝕄_tot η̇₀ + bias = F_h + Ad_{g_L⁻¹}ᵀ F_t + 𝔽(L)
    #   + Σ_b T_b F_b, with 𝕄_tot, bias including the bodies' point terms
    M_tot = Mh + program._Mc[N] + A_L.T @ Mt @ A_L + body_M
    bias_h = -se3.coad(eta0) @ (Mh @ eta0)
    bias_t = -se3.coad(eta_L) @ (Mt @ eta_L)
    bias = bias_h + program._Bc[N] + A_L.T @ (Mt @ (A_L @ b[N]) + bias_t) + body_B
    external = F_h + A_L.T @ F_t + program._Fc[N] + body_F
    Fc = program._Fc.copy()
    contacts = np.zeros((0, 6))
    if not nodes:
        head_acc = np.linalg.solve(M_tot, external - bias)
    else:
        # the anchored sections do not accelerate: η̇(X_a) = Ad_{g⁻¹}(η̇₀ + b(X_a)) = 0
        head_acc = -b[nodes[0]].copy()
        # the contact wrenches on the rod balance the total equation: Σ_a T_a F_a = residual
        residual = M_tot @ head_acc + bias - external
        T_a = np.array([se3.adjoint_inverse(R[n], p[n]).T for n in nodes])
        if len(nodes) == 1:
            contacts = se3.coadjoint(R[nodes[0]], p[nodes[0]]) @ residual
            contacts = contacts[None]
        else:
            contacts = distribute_contacts(T_a, residual,
                                           _contact_weights(anchor_weights, len(nodes)))
        # Λ jumps by −F_a across X_a: carried as a load concentrated at the node
        for n, T, F in zip(nodes, T_a, contacts):
            Fc[n:] += T @ F
    # each body's balance M_b η̇_b − ad_ηᵀ M_b η_b = F_b + Λ(X_b⁺) − Λ(X_b⁻): Λ jumps by its
    # inertial wrench minus its external one (head frame: T_b(…) = 𝕄_b η̇₀ + 𝔹_b − T_b F_b)
    jumps = np.empty((kb, 6))
    for i in range(kb):
        n = bn[i]
        w_head = program._bM[i] @ head_acc + program._bB[i] - T_b[i] @ F_bs[i]
        Fc[n:] -= w_head
        jumps[i] = se3.coadjoint(R[n], p[n]) @ w_head
    # Λ(0) = −f₋ with the head's balance: Λ(0) = Mh η̇₀ − ad_η₀ᵀ Mh η₀ − F_h
    lam0 = Mh @ head_acc + bias_h - F_h
    stress = np.empty((N + 1, 6))
    stress_at_nodes(R, p, program._Mc, program._Bc, Fc, lam0, head_acc, stress)
    # tip check: f₊ = F_t − (Mt η̇_L − ad_η_Lᵀ Mt η_L)
    acc_L = A_L @ (head_acc + b[N])
    tip_residual = stress[N] - (F_t - Mt @ acc_L - bias_t)
    # sections in the world, their twists and accelerations (section frame)
    Rw = np.einsum("ij,njk->nik", R_h, R)
    pw = p_h + p @ R_h.T
    twist = np.empty((N + 1, 6))
    acc = np.empty((N + 1, 6))
    node_motion(R, p, eta0, a, head_acc, b, twist, acc)
    # momentum of head + rod + bodies + tip in the head frame, then in the world
    h_head = Mh @ eta0 + program._Pc[N] + A_L.T @ (Mt @ eta_L)
    kinetic = program._Ec[N] + 0.5 * (eta0 @ Mh @ eta0 + eta_L @ Mt @ eta_L)
    if kb:
        h_head = h_head + program._bP.sum(axis=0)
        kinetic += program._bE.sum()
    momentum = se3.force_to_parent(R_h, p_h, h_head)
    # P = −∫ Λ·ξ̇ dX on the nodes, piecewise between the jumps Λ(X⁺) − Λ(X⁻) of Λ
    jump = {}
    for n, F in zip(nodes, contacts):
        jump[n] = jump.get(n, 0.0) - F
    for n, W in zip(bn, jumps):
        jump[int(n)] = jump.get(int(n), 0.0) + W
    power = _piecewise_power(program, stress, xid[::2], jump)
    return ImposedResult(X=program.X, head_acceleration=head_acc, head_twist=eta0, R=Rw, p=pw,
                         twist=twist, acceleration=acc, strain=xi[::2].copy(),
                         strain_rate=xid[::2].copy(), stress=stress, momentum=momentum,
                         locked_inertia=M_tot, tip_residual=tip_residual,
                         kinetic_energy=float(kinetic), actuation_power=float(power),
                         contact=contacts[0].copy() if nodes else None,
                         anchor=nodes[0] if nodes else None, anchors=nodes,
                         contacts=contacts, body_wrenches=jumps)


def imposed_dynamics(rod, gait, t=0.0, head_pose=None, head_twist=None, *, head_inertia=None,
                     tip_inertia=None, head_wrench=None, tip_wrench=None, loads=(), anchor=None,
                     intervals=32, bodies=(), body_wrenches=None, anchor_weights=None):
    """Forward locomotion dynamics and inverse (stress) dynamics of a rod with an imposed strain.

    The macro-continuous algorithm (Boyer, Porez & Khalil 2006): forward RKMK4 integration along
    X of the section poses, twists and accelerations (affine in the head acceleration η̇₀), the
    head-frame integrals of the locked inertia and of the bias (not a backward recursion: see the
    module docstring), the head acceleration from the total Newton–Euler equation, then the
    stress Λ(X) with Λ(0) = −f₋.

    Args:
        rod: the :class:`~locodyn.cosserat.rod.Rod`.
        gait: a strain gait (:mod:`locodyn.cosserat.gaits`): ξ = ξ₀ + δξ on the controlled
            components, exact ξ̇, ξ̈.
        t: time (s).
        head_pose: (R (3, 3), p (3,)) of the X = 0 section in the world (identity by default).
        head_twist: η₀ (6,) in the head frame (m/s, rad/s), zero by default.
        head_inertia: optional rigid head body (6×6 spatial inertia, head frame).
        tip_inertia: optional rigid tip body (6×6 spatial inertia, tip section frame).
        head_wrench: external wrench (6,) (N, N m) on the head (head frame).
        tip_wrench: external wrench (6,) (N, N m) on the tip (tip section frame).
        loads: environment models of :mod:`locodyn.cosserat.loads` (gravity, drag, added mass,
            Lighthill, ground friction).
        anchor: X_a (m), a grid node held fixed (kinematic contact), or a sequence of such
            nodes held at once: η₀ and η̇₀ then follow from the strain, and the result's
            ``contacts`` (k, 6) are the anchorage wrenches (``contact``: the first one's). Several
            anchors must be moved rigidly relative to each other by the strain (else ValueError
            naming them); their statically indeterminate wrenches are the minimum-norm
            distribution, Σ_a w_a |F_a|² least (each F_a in its section frame, N, N m).
        intervals: N, the number of RKMK4 intervals along X (spatial order 4).
        bodies: :class:`AttachedBody` rigid bodies at interior grid nodes X_b (point inertias in
            the head-frame integrals; Λ jumps at X_b by the body's inertial minus external
            wrench, see ``ImposedResult.body_wrenches``).
        body_wrenches: (len(bodies), 6) external wrenches on them (body frame, N, N m).
        anchor_weights: None, (k,) or (k, 6) positive weights w_a of the contact distribution
            (anchors in increasing X).

    Returns:
        :class:`ImposedResult`.
    """
    t = finite_number("t", t)
    program = ImposedProgram(rod, intervals, head_inertia, tip_inertia, loads, bodies)
    if anchor is None:
        node = None
    elif np.ndim(anchor) == 0:
        node = program.node_index(anchor)
    else:
        node = tuple(program.node_index(X, "anchorage") for X in anchor)
        if not node:
            raise ValueError("anchorage: an empty sequence of anchored sections (give None for "
                             "no anchorage)")
    return evaluate(program, gait, t, _pose(head_pose), head_twist, head_wrench, tip_wrench,
                    node, body_wrenches, anchor_weights)


__all__ = ["ANCHOR_CONSISTENCY_TOL", "AttachedBody", "ImposedProgram", "ImposedResult",
           "distribute_contacts", "evaluate", "imposed_dynamics"]
