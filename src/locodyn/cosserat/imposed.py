"""Numba kernels of the macro-continuous locomotion algorithm (Boyer, Porez & Khalil 2006).

A rod with an imposed strain field ξ(X), ξ̇(X), ξ̈(X) and a head (the X = 0 section) with pose
g₀ and twist η₀. With g(X) the pose of section X in the **head frame** (g(0) = identity), the
section kinematics g′ = g ξ̂, η′ = −ad_ξ η + ξ̇, η̇′ = −ad_ξ η̇ − ad_ξ̇ η + ξ̈ have the closed forms

    η(X) = Ad_{g⁻¹} (η₀ + a(X)),    a(X) = ∫₀^X Ad_g ξ̇ ds
    η̇(X) = Ad_{g⁻¹} (η̇₀ + b(X)),   b(X) = ∫₀^X Ad_g (ξ̈ − ad_ξ̇ η) ds

(differentiate: (Ad_{g⁻¹})′ = −ad_ξ Ad_{g⁻¹}), so η̇ is affine in the unknown η̇₀. The balance
of the sections 𝓜η̇ − ad_ηᵀ𝓜η = f̄ + Λ′ − ad_ξᵀΛ, carried to the head frame
((Ad_{g⁻¹}ᵀΛ)′ = Ad_{g⁻¹}ᵀ(Λ′ − ad_ξᵀΛ)), integrates to

    Ad_{g⁻¹}ᵀ Λ(X) = Λ(0) + 𝕄(X) η̇₀ + 𝔹(X) − 𝔽(X)
    𝕄(X) = ∫₀^X Ad_{g⁻¹}ᵀ 𝓜 Ad_{g⁻¹} ds,   𝔹(X) = ∫₀^X Ad_{g⁻¹}ᵀ (𝓜 Ad_{g⁻¹} b − ad_ηᵀ 𝓜 η) ds,
    𝔽(X) = ∫₀^X Ad_{g⁻¹}ᵀ f̄ ds.

These head-frame integrals replace the backward recursion of composite inertias and biases of
the discrete algorithm (they are the same quantities: 𝕄(L) is the rod's locked inertia in the
head frame). :func:`forward_sweep` integrates g (on SE(3)), a, b, 𝕄, 𝔹 and the momentum
ℙ(X) = ∫ Ad_{g⁻¹}ᵀ 𝓜 η ds in one pass along X by the 4th-order Runge–Kutta–Munthe-Kaas scheme
(RKMK4, Munthe-Kaas 1998): on [X_n, X_n + h], g = g_n exp(Θ̂) with Θ′ = dexp⁻¹_{−Θ} ξ (its
Bernoulli series ξ + ½[Θ, ξ] + [Θ, [Θ, ξ]]/12, enough for order 4: Munthe-Kaas 1999), and the
flat integrals by the same classical RK4 tableau, their integrands evaluated at the four stage
states. The stage states (poses, twists) are returned so that state-dependent loads f̄ can be
evaluated on them afterwards (f̄ does not feed back into the sweep), and 𝔽 then accumulated
with the same weights: the whole scheme is the RKMK4 method on the augmented system, order 4.

The fields are tabulated once on the 2N + 1 points X_j = j h/2 (nodes and interval midpoints,
the RK4 stage abscissae c = 0, ½, ½, 1).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from locodyn.lie import se3

#: RK4 (Kutta 1901) tableau: stage abscissae, couplings a_{i,i−1}, weights
RK4_C = np.array([0.0, 0.5, 0.5, 1.0])
RK4_A = np.array([0.0, 0.5, 0.5, 1.0])
RK4_B = np.array([1.0, 2.0, 2.0, 1.0]) / 6.0
#: offset of each stage in the half-step grid (X_n + c_i h = X_{2n + offset})
STAGE_OFFSET = np.array([0, 1, 1, 2])


@njit(cache=True)
def _matvec6(M, v, out):
    """out = M v for M (6, 6), v (6,) (plain loops: no BLAS call on tiny arrays)."""
    for i in range(6):
        acc = 0.0
        for k in range(6):
            acc += M[i, k] * v[k]
        out[i] = acc


@njit(cache=True)
def _congruence(A, M, tmp, out):
    """out = Aᵀ M A for (6, 6) arrays, by loops (tmp: (6, 6) scratch)."""
    for i in range(6):
        for j in range(6):
            acc = 0.0
            for k in range(6):
                acc += M[i, k] * A[k, j]
            tmp[i, j] = acc
    for i in range(6):
        for j in range(6):
            acc = 0.0
            for k in range(6):
                acc += A[k, i] * tmp[k, j]
            out[i, j] = acc


@njit(cache=True)
def _compose_exp(Rn, pn, theta):
    """g_n exp(Θ̂): (R, p)."""
    Re, pe = se3.exp(theta)
    return Rn @ Re, pn + Rn @ pe


@njit(cache=True)
def forward_sweep(h, xi, xid, xidd, M, eta0, R, p, a, b, Mc, Bc, Pc, sR, sp, seta):
    """One RKMK4 sweep along X of the head-frame kinematics and integrals.

    Args:
        h: interval length (m); N = R.shape[0] − 1 intervals.
        xi, xid, xidd: (2N+1, 6) ξ, ξ̇, ξ̈ at X_j = j h/2 (section frame; —, rad/m and rates).
        M: (2N+1, 6, 6) inertia density 𝓜 at the same points (kg/m, kg m), added mass included.
        eta0: (6,) head twist η₀ (head frame; m/s, rad/s).

    Outputs (written in place), at the N + 1 nodes X_n = n h:
        R (N+1, 3, 3), p (N+1, 3): g(X_n), section n in the head frame (m).
        a, b (N+1, 6): the twist and acceleration integrals of the module docstring.
        Mc (N+1, 6, 6), Bc (N+1, 6), Pc (N+1, 6): 𝕄, 𝔹, ℙ cumulated from X = 0.
        sR (N, 4, 3, 3), sp (N, 4, 3), seta (N, 4, 6): head-frame pose and section-frame twist
            of the four RK stages of each interval.
    """
    N = R.shape[0] - 1
    R[0] = np.eye(3)
    p[0] = 0.0
    a[0] = 0.0
    b[0] = 0.0
    Mc[0] = 0.0
    Bc[0] = 0.0
    Pc[0] = 0.0
    KT = np.zeros((4, 6))
    Ka = np.zeros((4, 6))
    Kb = np.zeros((4, 6))
    KM = np.zeros((4, 6, 6))
    KB = np.zeros((4, 6))
    KP = np.zeros((4, 6))
    theta = np.zeros(6)
    ai = np.zeros(6)
    bi = np.zeros(6)
    Meta = np.zeros(6)
    Mb = np.zeros(6)
    tmp = np.zeros((6, 6))
    for n in range(N):
        for i in range(4):
            # stage values: Θ_i = h a_{i,i−1} K_{i−1}, flat_i = flat_n + h a_{i,i−1} K_{i−1}
            if i == 0:
                theta[:] = 0.0
                ai[:] = a[n]
                bi[:] = b[n]
            else:
                c = h * RK4_A[i]
                theta[:] = c * KT[i - 1]
                ai[:] = a[n] + c * Ka[i - 1]
                bi[:] = b[n] + c * Kb[i - 1]
            Ri, pi = _compose_exp(R[n], p[n], theta)
            j = 2 * n + STAGE_OFFSET[i]
            # η = Ad_{g⁻¹}(η₀ + a)
            eta = se3.motion_to_child(Ri, pi, eta0 + ai)
            sR[n, i] = Ri
            sp[n, i] = pi
            seta[n, i] = eta
            # Θ′ = dexp⁻¹_{−Θ} ξ ≈ ξ + ½ [Θ, ξ] + (1/12) [Θ, [Θ, ξ]]  (g′ = g ξ̂ with
            # g = g_n exp Θ̂; the Bernoulli series truncated after degree p − 2 = 2 keeps order 4)
            c1 = se3.cross_motion(theta, xi[j])
            KT[i] = xi[j] + 0.5 * c1 + se3.cross_motion(theta, c1) / 12.0
            # a′ = Ad_g ξ̇,   b′ = Ad_g (ξ̈ − ad_ξ̇ η)
            Ka[i] = se3.motion_to_parent(Ri, pi, xid[j])
            Kb[i] = se3.motion_to_parent(Ri, pi, xidd[j] - se3.cross_motion(xid[j], eta))
            # 𝕄′ = Ad_{g⁻¹}ᵀ 𝓜 Ad_{g⁻¹},  𝔹′ = Ad_{g⁻¹}ᵀ(𝓜 Ad_{g⁻¹} b − ad_ηᵀ 𝓜 η),  ℙ′ = Ad_{g⁻¹}ᵀ 𝓜 η
            Ai = se3.adjoint_inverse(Ri, pi)
            _congruence(Ai, M[j], tmp, KM[i])
            _matvec6(M[j], eta, Meta)
            _matvec6(M[j], se3.motion_to_child(Ri, pi, bi), Mb)
            # ad_ηᵀ 𝓜η = −ad*_η 𝓜η
            KB[i] = se3.force_to_parent(Ri, pi, Mb + se3.cross_force(eta, Meta))
            KP[i] = se3.force_to_parent(Ri, pi, Meta)
        # y_{n+1} = y_n + h Σ b_i K_i;  g_{n+1} = g_n exp(h Σ b_i K^Θ_i)
        theta[:] = 0.0
        a[n + 1] = a[n]
        b[n + 1] = b[n]
        Mc[n + 1] = Mc[n]
        Bc[n + 1] = Bc[n]
        Pc[n + 1] = Pc[n]
        for i in range(4):
            w = h * RK4_B[i]
            theta += w * KT[i]
            a[n + 1] += w * Ka[i]
            b[n + 1] += w * Kb[i]
            Mc[n + 1] += w * KM[i]
            Bc[n + 1] += w * KB[i]
            Pc[n + 1] += w * KP[i]
        Rn, pn = _compose_exp(R[n], p[n], theta)
        R[n + 1] = Rn
        p[n + 1] = pn


@njit(cache=True)
def load_integral(h, sR, sp, fbar, Fc):
    """𝔽 at the nodes (N+1, 6): the RK4-weighted sum of Ad_{g⁻¹}ᵀ f̄ over the stages.

    Args:
        h: interval length (m); sR (N, 4, 3, 3), sp (N, 4, 3): stage poses in the head frame;
        fbar (N, 4, 6): f̄ at the stages, section frame (N/m, N m/m).
        Fc (N+1, 6): output.
    """
    N = sR.shape[0]
    Fc[0] = 0.0
    for n in range(N):
        Fc[n + 1] = Fc[n]
        for i in range(4):
            # 𝔽′ = Ad_{g⁻¹}ᵀ f̄
            Fc[n + 1] += h * RK4_B[i] * se3.force_to_parent(sR[n, i], sp[n, i], fbar[n, i])


@njit(cache=True)
def node_motion(R, p, eta0, a, head_acc, b, twist, acc):
    """η(X_n) = Ad_{g⁻¹}(η₀ + a), η̇(X_n) = Ad_{g⁻¹}(η̇₀ + b) (N+1, 6), section frame."""
    for n in range(R.shape[0]):
        twist[n] = se3.motion_to_child(R[n], p[n], eta0 + a[n])
        acc[n] = se3.motion_to_child(R[n], p[n], head_acc + b[n])


@njit(cache=True)
def stress_at_nodes(R, p, Mc, Bc, Fc, lam0, head_acc, out):
    """Λ(X_n) (N+1, 6) = Ad_gᵀ (Λ(0) + 𝕄 η̇₀ + 𝔹 − 𝔽), section frame (N, N m)."""
    for n in range(R.shape[0]):
        W = lam0 + Mc[n] @ head_acc + Bc[n] - Fc[n]
        # Λ = Ad_gᵀ W  (W = Ad_{g⁻¹}ᵀ Λ is the stress carried to the head frame)
        out[n] = se3.coadjoint(R[n], p[n]) @ W


__all__ = ["forward_sweep", "load_integral", "node_motion", "stress_at_nodes"]


# --- the Python driver: static program, one call of the algorithm ---------------------------

from dataclasses import dataclass  # noqa: E402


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


def _pose(value):
    if value is None:
        return np.eye(3), np.zeros(3)
    try:
        R, p = value
        R = np.asarray(R, dtype=np.float64)
        p = np.asarray(p, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"head_pose must be (R (3, 3), p (3,)), found {value!r}") from None
    if R.shape != (3, 3) or p.shape != (3,) or not (np.all(np.isfinite(R)) and np.all(np.isfinite(p))):
        raise ValueError(f"head_pose must be (R (3, 3), p (3,)) finite, found shapes "
                         f"{R.shape}, {p.shape}")
    if np.max(np.abs(R.T @ R - np.eye(3))) > 1e-9 or np.linalg.det(R) < 0.0:
        raise ValueError("head_pose: R must be a rotation matrix (RᵀR = I, det R = 1)")
    return R, p


class ImposedProgram:
    """The static tables of the algorithm for one rod, grid and environment.

    Args:
        rod: the :class:`~locodyn.cosserat.rod.Rod` (its 𝓜(X) and ξ₀(X)).
        intervals: N ≥ 1 equal intervals of length h = L/N along X.
        head_inertia, tip_inertia: optional 6×6 spatial inertias (head frame at X = 0, tip
            section frame at X = L; (linear, angular) order, kg, kg m, kg m²) of rigid end bodies.
        loads: a sequence of :mod:`locodyn.cosserat.loads` models (added inertia densities are
            tabulated here, distributed forces evaluated at each call).
    """

    def __init__(self, rod, intervals=32, head_inertia=None, tip_inertia=None, loads=()):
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
        N = self.N
        self._R = np.empty((N + 1, 3, 3))
        self._p = np.empty((N + 1, 3))
        self._a = np.empty((N + 1, 6))
        self._b = np.empty((N + 1, 6))
        self._Mc = np.empty((N + 1, 6, 6))
        self._Bc = np.empty((N + 1, 6))
        self._Pc = np.empty((N + 1, 6))
        self._Fc = np.zeros((N + 1, 6))
        self._sR = np.empty((N, 4, 3, 3))
        self._sp = np.empty((N, 4, 3))
        self._seta = np.empty((N, 4, 6))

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
            exerts on the part before; the torque C is what the muscles must produce.
        momentum: (6,) (P, H) of head + rod + tip body in the world, about its origin
            (kg m/s, kg m²/s); with an added mass load, the fluid's impulse is included.
        locked_inertia: (6, 6) 𝕄(L) + head + tip inertias in the head frame.
        tip_residual: (6,) Λ(L) − f₊ (N, N m), zero up to rounding: the check of the solve.
        contact: (6,) the anchorage wrench on the rod at X_a (section frame, N, N m), or None.
        anchor: the anchored node index, or None.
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
    contact: np.ndarray | None = None
    anchor: int | None = None


def _strain_tables(program, gait, t):
    from locodyn.cosserat.gaits import StrainGait

    if not isinstance(gait, StrainGait):
        raise ValueError(f"gait must be a locodyn.cosserat gait (TravellingWave, ConstantStrain, "
                         f"Ramp, SumOfGaits, UserStrain), found {gait!r}")
    d, dd, ddd = gait.evaluate(program.grid, t)
    return program.xi0 + d, dd, ddd


def _world_twist_sweep(program, xi, xid, xidd, eta0):
    forward_sweep(program.h, xi, xid, xidd, program.M, eta0, program._R, program._p, program._a,
                  program._b, program._Mc, program._Bc, program._Pc, program._sR, program._sp,
                  program._seta)


def _end_wrench(program, which, inertia, R, p, eta):
    total = np.zeros(6)
    for load in program.loads:
        w = load.end_wrench(which, inertia, R, p, eta, program.rod)
        if w is not None:
            total += w
    return total


def evaluate(program, gait, t, head_pose, head_twist, head_wrench=None, tip_wrench=None,
             anchor=None):
    """The macro-continuous algorithm at time t on a built :class:`ImposedProgram`.

    Args:
        gait: the imposed strain law; head_pose (R, p) world; head_twist η₀ (6,) head frame —
            ignored (computed) when ``anchor`` is given.
        head_wrench, tip_wrench: external wrenches (6,) on the head (head frame, at its origin)
            and on the tip (tip section frame), besides the loads.
        anchor: a node index n_a whose section is held fixed (η(X_a) = 0, η̇(X_a) = 0), or None.
    """
    R_h, p_h = head_pose
    xi, xid, xidd = _strain_tables(program, gait, t)
    F_h = _vector6("head_wrench", head_wrench)
    F_t = _vector6("tip_wrench", tip_wrench)
    if anchor is not None:
        # forward locomotion kinematics: η(X_a) = Ad_{g⁻¹}(η₀ + a(X_a)) = 0 ⇒ η₀ = −a(X_a);
        # a does not depend on η₀, a first sweep with any η₀ gives it
        _world_twist_sweep(program, xi, xid, xidd, np.zeros(6))
        eta0 = -program._a[anchor].copy()
    else:
        eta0 = _vector6("head_twist", head_twist)
    _world_twist_sweep(program, xi, xid, xidd, eta0)
    N = program.N
    R, p, a, b = program._R, program._p, program._a, program._b
    # world poses of the stages, then f̄ (section frame) there
    sRw = np.einsum("ij,nkjl->nkil", R_h, program._sR)
    spw = p_h + np.einsum("ij,nkj->nki", R_h, program._sp)
    fbar = np.zeros((N, 4, 6))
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
    # total Newton–Euler in the head frame: 𝕄_tot η̇₀ + bias = F_h + Ad_{g_L⁻¹}ᵀ F_t + 𝔽(L)
    M_tot = Mh + program._Mc[N] + A_L.T @ Mt @ A_L
    bias_h = -se3.coad(eta0) @ (Mh @ eta0)
    bias_t = -se3.coad(eta_L) @ (Mt @ eta_L)
    bias = bias_h + program._Bc[N] + A_L.T @ (Mt @ (A_L @ b[N]) + bias_t)
    external = F_h + A_L.T @ F_t + program._Fc[N]
    contact = None
    Fc = program._Fc
    if anchor is None:
        head_acc = np.linalg.solve(M_tot, external - bias)
    else:
        # the anchored section does not accelerate: η̇(X_a) = Ad_{g⁻¹}(η̇₀ + b(X_a)) = 0
        head_acc = -b[anchor].copy()
        # the contact wrench on the rod balances the total equation: Ad_{g_a⁻¹}ᵀ F_a = residual
        residual = M_tot @ head_acc + bias - external
        contact = se3.coadjoint(R[anchor], p[anchor]) @ residual
        # Λ jumps by −F_a across X_a: carried as a load concentrated at the node
        Fc = Fc.copy()
        Fc[anchor:] += residual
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
    # momentum of head + rod + tip in the head frame, then in the world
    h_head = Mh @ eta0 + program._Pc[N] + A_L.T @ (Mt @ eta_L)
    momentum = se3.force_to_parent(R_h, p_h, h_head)
    return ImposedResult(X=program.X, head_acceleration=head_acc, head_twist=eta0, R=Rw, p=pw,
                         twist=twist, acceleration=acc, strain=xi[::2].copy(),
                         strain_rate=xid[::2].copy(), stress=stress, momentum=momentum,
                         locked_inertia=M_tot, tip_residual=tip_residual, contact=contact,
                         anchor=anchor)


def imposed_dynamics(rod, gait, t=0.0, head_pose=None, head_twist=None, *, head_inertia=None,
                     tip_inertia=None, head_wrench=None, tip_wrench=None, loads=(), anchor=None,
                     intervals=32):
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
        head_inertia, tip_inertia: optional rigid end bodies (6×6 spatial inertias, head frame /
            tip section frame).
        head_wrench, tip_wrench: external wrenches (6,) (N, N m) on the head (head frame) and the
            tip (tip section frame).
        loads: environment models of :mod:`locodyn.cosserat.loads` (gravity, drag, added mass,
            Lighthill, ground friction).
        anchor: X_a (m), a grid node held fixed (kinematic contact): η₀ and η̇₀ then follow from
            the strain, and the result's ``contact`` is the anchorage wrench.
        intervals: N, the number of RKMK4 intervals along X (spatial order 4).

    Returns:
        :class:`ImposedResult`.
    """
    from locodyn.cosserat.gaits import _finite

    t = _finite("t", t)
    program = ImposedProgram(rod, intervals, head_inertia, tip_inertia, loads)
    node = None if anchor is None else program.node_index(anchor)
    return evaluate(program, gait, t, _pose(head_pose), head_twist, head_wrench, tip_wrench,
                    node)


__all__ += ["ImposedProgram", "ImposedResult", "evaluate", "imposed_dynamics"]
