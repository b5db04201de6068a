"""Cross-algorithm identities of the rigid-body algorithms on random trees (no external oracle,
except Pinocchio's Coriolis matrix for the skew symmetry of Ṁ − 2C).

Each identity holds exactly in exact arithmetic and relates two algorithms computed by
different recursions (or one algorithm and a finite difference of another):

* ABA(q, v, RNEA(q, v, a)) = a, with and without external wrenches;
* CRBA column i = RNEA(q, v, e_i) − RNEA(q, v, 0) (gravity on); M symmetric positive definite;
  T = ½ vᵀ M v;
* Ṁ − 2C skew-symmetric, for Pinocchio's Coriolis matrix C (computeCoriolisMatrix) and Ṁ the
  derivative of our CRBA along the motion, with C v = our nonlinear effects without gravity (and
  the check shown to fail for a wrong M or a wrong C); C v = b for the Christoffel C built from
  the derivatives of our M alone (= Pinocchio's C on a fixed base); vᵀ Ṁ v = 2 vᵀ b(q, v);
* power balance d(T + U)/dt = τᵀ v, and its integral along an RK4 trajectory (zero gravity),
  whose residual decreases at order 4;
* frame Jacobians = derivatives of frame poses along ``model.integrate(q, δ e_i)``;
* linear centroidal momentum = total mass × CoM velocity; momentum conserved in void;
* ``model.integrate`` / ``model.difference`` are inverse;
* every public function: a batch equals the loop of single calls (the ABA and locomotion kernels
  bit for bit), integer, float32 and list inputs give float64 outputs equal to the float64
  call, bad shapes raise ValueError naming the argument.

Derivatives along the configuration space use ``model.integrate(q, δ e_k)``: for a free or
planar base, e_k moves the base along the left-invariant field of the k-th body-frame twist
component (g ← g exp(δ e_k)), the coordinate direction for a joint.
"""

from __future__ import annotations

import numpy as np
import pytest

import locodyn as ld

#: exact float64 identities between two recursions (ABA∘RNEA, CRBA vs RNEA, T = ½ vᵀMv)
IDENTITY_RTOL = 1e-9
#: symmetry of M to rounding (a multi-dof base block Sᵀ I^c S is summed in two orders)
SYM_TOL = 1e-15
#: central-difference step and the agreement it allows (h² truncation + eps / h rounding)
FD_STEP = 1e-5
FD_RTOL = 1e-7
#: Ṁ and ∂_k M by Richardson-extrapolated central differences of crba at this step: the h⁴
#: truncation (~1e-12) and the eps·|M|/h rounding (~1e-13 |M|) both stay well under MDOT_RTOL
#: (measured: skew defect ≤ 8e-11 × max(1, |M|, |Ṁ|, |C|) over the cases below, five states each)
MDOT_STEP = 1e-3
MDOT_RTOL = 1e-9
#: integrate ∘ difference round trip
ROUND_TRIP_RTOL = 1e-12
#: batch against the loop of single calls (same kernel, run in parallel); the functions of
#: BIT_EXACT_BATCH must agree bit for bit instead
BATCH_RTOL = 1e-14
#: RK4 energy balance: estimated order over two step halvings, and residual at the finest step
RK4_MIN_ORDER = 3.6
RK4_RESIDUAL_RTOL = 1e-8

BASES = ("fixed", "free", "planar")
CASES = [(b, s, n, seed) for b in BASES for s, n, seed in (("chain", 8, 10), ("chain", 30, 11),
                                                           ("branched", 8, 12), ("branched", 30, 13))]
SMALL_CASES = [c for c in CASES if c[2] == 8]
NO_GRAVITY = (0.0, 0.0, 0.0)


def _ids(cases):
    return [f"{b}-{s}-{n}-s{seed}" for b, s, n, seed in cases]


@pytest.fixture(params=CASES, ids=_ids(CASES))
def model(request, random_model):
    return random_model(*request.param).model


@pytest.fixture(params=CASES, ids=_ids(CASES))
def case_no_gravity(request, random_model):
    """The random case (URDF text and model) in zero gravity."""
    return random_model(*request.param, gravity=NO_GRAVITY)


@pytest.fixture
def model_no_gravity(case_no_gravity):
    return case_no_gravity.model


def assert_close(actual, expected, what: str, rtol: float):
    """max|actual − expected| ≤ rtol · max(1, max|expected|); actual float64, same shape."""
    actual = np.asarray(actual)
    expected = np.asarray(expected, dtype=np.float64)
    assert actual.dtype == np.float64, f"{what}: dtype {actual.dtype}, expected float64"
    assert actual.shape == expected.shape, f"{what}: shape {actual.shape}, expected {expected.shape}"
    err = float(np.max(np.abs(actual - expected))) if actual.size else 0.0
    scale = max(1.0, float(np.max(np.abs(expected))) if expected.size else 0.0)
    assert err <= rtol * scale, f"{what}: max error {err:.3e} > {rtol:g} × {scale:.3e}"


# --- Lie algebra of the base, written here from the formulas (independent of locodyn.lie) -----


def _hat(w):
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def _vee(S):
    """ω (3,) of the skew part of a 3×3 matrix."""
    A = 0.5 * (S - S.T)
    return np.array([A[2, 1], A[0, 2], A[1, 0]])


#: base velocity components inside an se(3) twist (linear, angular): se(2) = (vx, vy, ωz)
_BASE_IN_SE3 = {"free": np.arange(6), "planar": np.array([0, 1, 5]), "fixed": np.zeros(0, dtype=int)}


def ad(model, x):
    """ad_x (nv, nv): the Lie bracket with x on the base block, ad_x = [[ω^, v^], [0, ω^]] for
    x = (v, ω) ordered (linear, angular); zero on the joints (which commute)."""
    nb = model.nv_base
    out = np.zeros((model.nv, model.nv))
    if nb:
        idx = _BASE_IN_SE3[model.base]
        x6 = np.zeros(6)
        x6[idx] = x[:nb]
        A = np.zeros((6, 6))
        A[:3, :3] = A[3:, 3:] = _hat(x6[3:])
        A[:3, 3:] = _hat(x6[:3])
        out[:nb, :nb] = A[np.ix_(idx, idx)]
    return out


def dexp_minus(model, xi, terms=16):
    """dexp_{−ξ} = Σ_k (−ad_ξ)^k / (k+1)! (nv, nv): q(t) = integrate(q0, ξ(t)) has velocity
    v = dexp_{−ξ} ξ̇ (right composition g0 exp(ξ) with body twists)."""
    A = -ad(model, xi)
    out = np.eye(model.nv)
    term = np.eye(model.nv)
    for k in range(1, terms):
        term = term @ A / (k + 1)
        out += term
    return out


def state(model, rng, scale=1.0):
    """(q, v, a, τ, f_ext): q from random_configuration, the rest normal with std ``scale``."""
    nv = model.nv
    return (model.random_configuration(rng), scale * rng.normal(size=nv), scale * rng.normal(size=nv),
            scale * rng.normal(size=nv), scale * rng.normal(size=(model.nbodies, 6)))


def central(f, x0, direction, h=FD_STEP):
    """(f(x0 ⊕ h d) − f(x0 ⊕ −h d)) / 2h for f of a configuration, along model.integrate."""
    return (f(x0(h * direction)) - f(x0(-h * direction))) / (2.0 * h)


def richardson(f, x0, direction, h=MDOT_STEP):
    """(4 D(h/2) − D(h)) / 3 with D(h) = :func:`central` at step h: the h² term of the central
    difference cancels, leaving an O(h⁴) truncation."""
    return (4.0 * central(f, x0, direction, 0.5 * h) - central(f, x0, direction, h)) / 3.0


def mass_matrix_rate(model, q, direction, crba=None):
    """d/dt M(integrate(q, t · direction)) at t = 0 (nv, nv), by :func:`richardson` on ``crba``
    (default ld.crba; a test passes a wrong one to show that the checks fail)."""
    crba = crba or (lambda qq: ld.crba(model, qq))
    return richardson(crba, lambda d: model.integrate(q, d), direction)


def mass_matrix_derivatives(model, q):
    """∂_k M (nv, nv, nv), k first: :func:`mass_matrix_rate` along each e_k."""
    return np.array([mass_matrix_rate(model, q, e) for e in np.eye(model.nv)])


# --- dynamics identities ------------------------------------------------------------------


def test_aba_inverts_rnea(model, rng):
    """ABA(q, v, RNEA(q, v, a, f), f) = a and RNEA(q, v, ABA(q, v, τ, f), f) = τ."""
    for _ in range(2):
        q, v, a, tau, fext = state(model, rng)
        for f in (None, fext):
            assert_close(ld.aba(model, q, v, ld.rnea(model, q, v, a, f), f), a, "aba(rnea(a))", IDENTITY_RTOL)
            assert_close(ld.rnea(model, q, v, ld.aba(model, q, v, tau, f), f), tau, "rnea(aba(tau))", IDENTITY_RTOL)


def test_crba_columns_are_rnea_differences(model, rng):
    """M e_i = RNEA(q, v, e_i) − RNEA(q, v, 0): τ is affine in v̇ with slope M (gravity on)."""
    q, v, *_ = state(model, rng)
    tau0 = ld.rnea(model, q, v, np.zeros(model.nv))
    cols = np.array([ld.rnea(model, q, v, e) - tau0 for e in np.eye(model.nv)]).T
    assert np.abs(ld.generalized_gravity(model, q)).max() > 0.0  # gravity does enter
    assert_close(ld.crba(model, q), cols, "crba vs rnea columns", IDENTITY_RTOL)


def test_mass_matrix_symmetric_positive_definite(model, rng):
    q, v, *_ = state(model, rng)
    M = ld.crba(model, q)
    assert_close(M, M.T, "M symmetric", SYM_TOL)
    np.linalg.cholesky(0.5 * (M + M.T))  # raises LinAlgError unless positive definite
    assert np.linalg.eigvalsh(0.5 * (M + M.T)).min() > 0.0


def test_kinetic_energy_is_half_v_M_v(model, rng):
    q, v, *_ = state(model, rng)
    T = ld.kinetic_energy(model, q, v)
    assert isinstance(T, float) and T > 0.0
    assert_close(T, 0.5 * v @ ld.crba(model, q) @ v, "kinetic energy", IDENTITY_RTOL)


def christoffel_coriolis(model, q, v, dM):
    """C(q, v) (nv, nv) of Hamel's equations from the derivatives ∂_k M (``dM``).

    For the quasi-velocities v (body-frame base twist, joint rates) the equations read
    d/dt(M v) − ad_vᵀ (M v) − ½ (vᵀ ∂_k M v)_k = τ, with ∂_k the derivative along
    integrate(q, δ e_k). So C = C_Γ − K(M v): C_Γ,ij = ½ Σ_k (∂_k M_ij + ∂_j M_ik − ∂_i M_jk) v_k
    (the Christoffel construction) and K(p) w = ad_wᵀ p (zero for a fixed base).

    Ṁ − 2C is skew for this C whatever M is (both terms are built from the same ∂_k M): only
    C v = b is a check, and it is made below; the skew symmetry is checked with Pinocchio's C.
    """
    C_gamma = 0.5 * (np.einsum("kij,k->ij", dM, v) + np.einsum("jik,k->ij", dM, v)
                     - np.einsum("ijk,k->ij", dM, v))
    p = ld.crba(model, q) @ v
    K = np.array([ad(model, e).T @ p for e in np.eye(model.nv)]).T
    return C_gamma - K


def pinocchio_twin(case):
    """The Pinocchio twin of a random case (tests/pinocchio_bridge.py); the tests that need it
    are skipped without Pinocchio, the rest of this module does not need it."""
    pytest.importorskip("pinocchio")
    from pinocchio_bridge import PinocchioTwin

    return PinocchioTwin(case.text, case.model)


def pinocchio_coriolis(twin, q, v):
    """Pinocchio's C(q, v) (computeCoriolisMatrix), rows and columns in our v order.

    Pinocchio's quaternion is (x, y, z, w) and a planar q is (x, y, cos θ, sin θ); its free-flyer
    and planar velocities are in the base (local) frame like ours: the bridge maps q and permutes
    v by joint name, nothing else. Its C satisfies C v = b(q, v) and Ṁ = C + Cᵀ along
    integrate(q, v t)."""
    import pinocchio as pin

    Cp = pin.computeCoriolisMatrix(twin.pm, twin.pd, twin.q_to_pin(q), twin.v_to_pin(v))
    return twin.matrix_from_pin(Cp).copy()


def skew_defect(Mdot, C):
    """max |N + Nᵀ| for N = Ṁ − 2C: zero iff Ṁ − 2C is skew-symmetric."""
    N = Mdot - 2.0 * C
    return float(np.abs(N + N.T).max())


def test_coriolis_skew_symmetry(case_no_gravity, rng):
    """Ṁ − 2C is skew, with C = Pinocchio's computeCoriolisMatrix (an independent C) and Ṁ the
    extrapolated central difference of our crba along q(t) = integrate(q, v t); and C v = our
    nonlinear_effects (zero gravity).

    Not vacuous: the same check fails, by orders of magnitude, for a wrong M (our M scaled by
    1 + 0.01 q_last, a configuration-dependent error) and for a wrong C (Pinocchio's plus a
    symmetric perturbation of relative size 1e-6); and N = Ṁ − 2C itself is far from zero."""
    model = case_no_gravity.model
    twin = pinocchio_twin(case_no_gravity)
    q, v, *_ = state(model, rng)
    C = pinocchio_coriolis(twin, q, v)
    assert_close(C @ v, ld.nonlinear_effects(model, q, v), "Pinocchio's C v vs nonlinear_effects", IDENTITY_RTOL)
    M = ld.crba(model, q)
    Mdot = mass_matrix_rate(model, q, v)
    scale = max(1.0, np.abs(M).max(), np.abs(Mdot).max(), np.abs(C).max())
    tol = MDOT_RTOL * scale
    defect = skew_defect(Mdot, C)
    assert defect <= tol, f"Mdot - 2C not skew: max |N + Nᵀ| = {defect:.3e} > {tol:.3e}"
    assert np.abs(Mdot - 2.0 * C).max() > 1e-3 * scale  # N itself is not zero
    # a wrong M and a wrong C fail the same check
    wrong_M = mass_matrix_rate(model, q, v, crba=lambda qq: ld.crba(model, qq) * (1.0 + 0.01 * qq[-1]))
    E = rng.normal(size=C.shape)
    wrong_C = C + 1e-6 * scale * (E + E.T)
    for what, defect in (("wrong M", skew_defect(wrong_M, C)), ("wrong C", skew_defect(Mdot, wrong_C))):
        assert defect > 1e3 * tol, f"{what}: the skew check does not catch it ({defect:.3e})"


def test_christoffel_coriolis_reproduces_nonlinear_effects(case_no_gravity, rng):
    """C v = nonlinear_effects (zero gravity) for the C of :func:`christoffel_coriolis`, built from
    the derivatives of our crba alone: b(q, v) of the RNEA is the Coriolis term of M(q). On a
    fixed base this C is Pinocchio's computeCoriolisMatrix entry by entry (the Christoffel
    symbols of the first kind); on a moving base the two differ by a matrix D with D v = 0."""
    model = case_no_gravity.model
    q, v, *_ = state(model, rng)
    C = christoffel_coriolis(model, q, v, mass_matrix_derivatives(model, q))
    assert_close(C @ v, ld.nonlinear_effects(model, q, v), "Christoffel C v vs nonlinear_effects", MDOT_RTOL)
    if model.base == "fixed":
        C_pin = pinocchio_coriolis(pinocchio_twin(case_no_gravity), q, v)
        assert_close(C, C_pin, "Christoffel C vs Pinocchio's C", MDOT_RTOL)


def test_energy_identity_v_Mdot_v(model_no_gravity, rng):
    """vᵀ (Ṁ − 2C) v = 0 for any C with C v = b: vᵀ Ṁ v = 2 vᵀ b(q, v), for random v."""
    model = model_no_gravity
    q = model.random_configuration(rng)
    for _ in range(3):
        v = rng.normal(size=model.nv)
        Mdot = central(lambda qq: ld.crba(model, qq), lambda d: model.integrate(q, d), v)
        lhs = v @ Mdot @ v
        assert_close(lhs, 2.0 * v @ ld.nonlinear_effects(model, q, v), "v Mdot v vs 2 v b",
                     FD_RTOL * max(1.0, np.abs(Mdot).max() * v @ v))


def test_power_balance(model, rng):
    """d(T + U)/dt = τᵀ v along the forward dynamics (gravity on, no external wrench):
    central difference of T + U along (integrate(q, v s), v + v̇ s)."""
    q, v, _, tau, _ = state(model, rng)
    a = ld.aba(model, q, v, tau)

    def energy(s):
        qs, vs = model.integrate(q, v, s), v + a * s
        return ld.kinetic_energy(model, qs, vs) + ld.potential_energy(model, qs)

    dE = (energy(FD_STEP) - energy(-FD_STEP)) / (2.0 * FD_STEP)
    scale = max(abs(tau @ v), float(np.abs(ld.crba(model, q) @ a @ v)))
    assert_close(dE, tau @ v, "dE/dt vs tau v", FD_RTOL * max(1.0, scale))


def _rk4_energy_residual(model, q, v, tau_of_t, T, n):
    """|T_kin(end) − T_kin(0) − ∫ τᵀ v dt| after n RK4 steps of the forward dynamics (ABA).

    Each step works in the chart q = integrate(q_n, ξ), ξ(0) = 0, where ξ̇ = dexp_{−ξ}⁻¹ v on
    the base and ξ̇ = v on the joints; the work W is integrated as a third state (Ẇ = τᵀ v).
    """

    def rhs(q0, xi, vel, t):
        qq = model.integrate(q0, xi)
        tau = tau_of_t(t)
        return np.linalg.solve(dexp_minus(model, xi), vel), ld.aba(model, qq, vel, tau), tau @ vel

    dt, t, work, E0 = T / n, 0.0, 0.0, ld.kinetic_energy(model, q, v)
    for _ in range(n):
        z = np.zeros(model.nv)
        k1 = rhs(q, z, v, t)
        k2 = rhs(q, z + 0.5 * dt * k1[0], v + 0.5 * dt * k1[1], t + 0.5 * dt)
        k3 = rhs(q, z + 0.5 * dt * k2[0], v + 0.5 * dt * k2[1], t + 0.5 * dt)
        k4 = rhs(q, z + dt * k3[0], v + dt * k3[1], t + dt)
        # y ← y + dt/6 (k1 + 2 k2 + 2 k3 + k4)
        xi, dv, dw = (dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]) for j in range(3))
        q, v, work, t = model.integrate(q, xi), v + dv, work + dw, t + dt
    return abs(ld.kinetic_energy(model, q, v) - E0 - work), E0 + abs(work)


@pytest.mark.parametrize("case", SMALL_CASES, ids=_ids(SMALL_CASES))
def test_energy_balance_rk4_converges_at_order_4(case, random_model, rng):
    """Zero gravity, τ(t) = τ0 + τ1 cos 3t on every dof: T(t) − T(0) = ∫ τᵀ v dt along the ABA
    trajectory, up to an RK4 error that falls 16× per halving of the step."""
    model = random_model(*case, gravity=NO_GRAVITY).model
    q, v = model.random_configuration(rng), 0.3 * rng.normal(size=model.nv)
    tau0, tau1 = 0.2 * rng.normal(size=model.nv), 0.2 * rng.normal(size=model.nv)
    residuals = [_rk4_energy_residual(model, q, v, lambda t: tau0 + tau1 * np.cos(3.0 * t), 0.2, n)
                 for n in (10, 20, 40)]
    errs = [r for r, _ in residuals]
    scale = residuals[-1][1]
    order = 0.5 * np.log2(errs[0] / errs[2])
    assert order >= RK4_MIN_ORDER, f"energy residuals {errs} fall at order {order:.2f}"
    assert errs[2] <= RK4_RESIDUAL_RTOL * scale, f"residual {errs[2]:.3e} vs energy scale {scale:.3e}"


# --- kinematics --------------------------------------------------------------------------


@pytest.mark.parametrize("reference", ["body", "world", "world_aligned"])
def test_jacobian_is_pose_derivative(model, rng, reference):
    """J[:, i] = the twist of d/dδ frame_pose(integrate(q, δ e_i)): body: (Rᵀ ṗ, (Rᵀ Ṙ)^∨);
    world: (ṗ − ω × p, (Ṙ Rᵀ)^∨); world_aligned: (ṗ, (Ṙ Rᵀ)^∨). Every frame, merged links too."""
    q = model.random_configuration(rng)
    E = np.eye(model.nv)
    Q = np.array([model.integrate(q, s * FD_STEP * E[i]) for s in (1.0, -1.0) for i in range(model.nv)])
    for name in model.frame_names:
        H = ld.frame_pose(model, q, name)
        HH = ld.frame_pose(model, Q, name)
        dH = (HH[: model.nv] - HH[model.nv :]) / (2.0 * FD_STEP)  # (nv, 4, 4)
        R, p = H[:3, :3], H[:3, 3]
        J = np.empty((6, model.nv))
        for i in range(model.nv):
            dR, dp = dH[i, :3, :3], dH[i, :3, 3]
            w_world = _vee(dR @ R.T)
            if reference == "body":
                J[:, i] = np.concatenate([R.T @ dp, _vee(R.T @ dR)])
            elif reference == "world":
                J[:, i] = np.concatenate([dp - np.cross(w_world, p), w_world])
            else:
                J[:, i] = np.concatenate([dp, w_world])
        assert_close(ld.frame_jacobian(model, q, name, reference), J, f"J {name} {reference}", FD_RTOL)


# --- centroidal quantities -----------------------------------------------------------------


def test_linear_momentum_is_mass_times_com_velocity(model, rng):
    """h_G[:3] = m ċ (FD of center_of_mass along integrate(q, v t)), and h_G = A_G v."""
    q, v, *_ = state(model, rng)
    h, A = ld.centroidal_momentum_matrix(model, q, v)
    assert_close(h, A @ v, "h = A v", IDENTITY_RTOL)
    assert_close(ld.centroidal_momentum(model, q, v), h, "centroidal_momentum", IDENTITY_RTOL)
    cdot = (ld.center_of_mass(model, model.integrate(q, v, FD_STEP))
            - ld.center_of_mass(model, model.integrate(q, v, -FD_STEP))) / (2.0 * FD_STEP)
    assert_close(h[:3], model.total_mass * cdot, "linear momentum", FD_RTOL)


@pytest.mark.parametrize("gravity", [NO_GRAVITY, (0.0, 0.0, -9.81)], ids=["void", "gravity"])
@pytest.mark.parametrize("base", ["free", "planar"])
def test_centroidal_momentum_rate(base, gravity, random_model, rng):
    """Unactuated base, random joint torques: ḣ_G = (m g, 0) (in void: momentum conserved).
    Planar base: only the in-plane components (h_x, h_y, L_z) obey it (the plane reacts)."""
    model = random_model(base, "branched", 30, 13, gravity=gravity).model
    q, v, _, tau, _ = state(model, rng)
    tau[: model.nv_base] = 0.0
    a = ld.aba(model, q, v, tau)
    # ḣ = ∂h/∂q · v + A_G v̇
    dh_q = (ld.centroidal_momentum(model, model.integrate(q, v, FD_STEP), v)
            - ld.centroidal_momentum(model, model.integrate(q, v, -FD_STEP), v)) / (2.0 * FD_STEP)
    dh_v = ld.centroidal_momentum_matrix(model, q)[1] @ a
    expected = np.concatenate([model.total_mass * np.asarray(gravity), np.zeros(3)])
    rows = np.arange(6) if base == "free" else np.array([0, 1, 5])
    scale = max(1.0, np.abs(dh_v).max())
    assert np.abs(dh_v[rows] - expected[rows]).max() > 1e3 * FD_RTOL  # both terms matter
    assert_close((dh_q + dh_v)[rows], expected[rows], "centroidal momentum rate", FD_RTOL * scale)


# --- configuration space ------------------------------------------------------------------


def test_integrate_difference_round_trip(model, rng):
    """difference(q0, integrate(q0, v)) = v (|Ω| < π) and integrate(q0, difference(q0, q1)) = q1
    (a free base's quaternion up to sign)."""
    for _ in range(3):
        q0, q1 = model.random_configuration(rng), model.random_configuration(rng)
        v = rng.uniform(-1.0, 1.0, model.nv)
        assert_close(model.difference(q0, model.integrate(q0, v)), v, "difference(integrate)", ROUND_TRIP_RTOL)
        q1_back = model.integrate(q0, model.difference(q0, q1))
        if model.base == "free" and q1_back[3:7] @ q1[3:7] < 0.0:
            q1_back[3:7] *= -1.0
        if model.base == "planar":
            q1_back[2] = q1[2] + np.angle(np.exp(1j * (q1_back[2] - q1[2])))
        assert_close(q1_back, q1, "integrate(difference)", ROUND_TRIP_RTOL)
        assert_close(model.difference(q0, q0), np.zeros(model.nv), "difference(q, q)", ROUND_TRIP_RTOL)


# --- every public function: batches, dtypes, argument checks -------------------------------

#: name → f(model, q, v, a, tau, fext, frame) for every public function of a state; a batch is
#: a leading dimension on each of q, v, a, tau, fext
PUBLIC = {
    "rnea": lambda m, q, v, a, tau, f, fr: ld.rnea(m, q, v, a),
    "rnea_fext": lambda m, q, v, a, tau, f, fr: ld.rnea(m, q, v, a, f),
    "nonlinear_effects": lambda m, q, v, a, tau, f, fr: ld.nonlinear_effects(m, q, v),
    "generalized_gravity": lambda m, q, v, a, tau, f, fr: ld.generalized_gravity(m, q),
    "crba": lambda m, q, v, a, tau, f, fr: ld.crba(m, q),
    "aba": lambda m, q, v, a, tau, f, fr: ld.aba(m, q, v, tau),
    "aba_fext": lambda m, q, v, a, tau, f, fr: ld.aba(m, q, v, tau, f),
    "forward_kinematics": lambda m, q, v, a, tau, f, fr: ld.forward_kinematics(m, q),
    "frame_pose": lambda m, q, v, a, tau, f, fr: ld.frame_pose(m, q, fr),
    "frame_jacobian_body": lambda m, q, v, a, tau, f, fr: ld.frame_jacobian(m, q, fr, "body"),
    "frame_jacobian_world": lambda m, q, v, a, tau, f, fr: ld.frame_jacobian(m, q, fr, "world"),
    "frame_jacobian_world_aligned": lambda m, q, v, a, tau, f, fr: ld.frame_jacobian(m, q, fr, "world_aligned"),
    "center_of_mass": lambda m, q, v, a, tau, f, fr: ld.center_of_mass(m, q),
    "centroidal_momentum": lambda m, q, v, a, tau, f, fr: ld.centroidal_momentum(m, q, v),
    "centroidal_momentum_matrix_h": lambda m, q, v, a, tau, f, fr: ld.centroidal_momentum_matrix(m, q, v)[0],
    "centroidal_momentum_matrix_A": lambda m, q, v, a, tau, f, fr: ld.centroidal_momentum_matrix(m, q, v)[1],
    "centroidal_momentum_matrix_A_no_v": lambda m, q, v, a, tau, f, fr: ld.centroidal_momentum_matrix(m, q)[1],
    "kinetic_energy": lambda m, q, v, a, tau, f, fr: ld.kinetic_energy(m, q, v),
    "potential_energy": lambda m, q, v, a, tau, f, fr: ld.potential_energy(m, q),
    "integrate": lambda m, q, v, a, tau, f, fr: m.integrate(q, v, 0.3),
    "difference": lambda m, q, v, a, tau, f, fr: m.difference(q, m.integrate(q, a, 0.5)),
    "locomotion_dynamics": lambda m, q, v, a, tau, f, fr: _locomotion(m, q, v, a, tau, f),
}
#: the README's promise: the ABA kernels (and the locomotion kernel, the same articulated
#: recursion) are compiled without FMA contraction, so that a batch equals the loop bit for bit
BIT_EXACT_BATCH = {"aba", "aba_fext", "locomotion_dynamics"}
BATCH = 5


def _joints(model, x):
    """The joint entries x[..., nv_base:] of a v-sized argument, in the type it came in (array or
    nested list)."""
    if isinstance(x, list):
        return np.asarray(x)[..., model.nv_base:].tolist()
    return x[..., model.nv_base:]


def _locomotion(model, q, v, a, tau, f):
    """locomotion_dynamics with every other joint passive (torques from tau), the others imposed
    (accelerations from a), external wrenches f: [v̇, τ, the wrenches flattened] (…, nv + nj + 6 nb)."""
    res = ld.locomotion_dynamics(model, q, v, _joints(model, a), fext=f, passive=model.joint_names[::2],
                                 passive_tau=_joints(model, tau))
    lead = res.acceleration.shape[:-1]
    return np.concatenate([res.acceleration, res.tau, res.wrenches.reshape(lead + (-1,))], axis=-1)


def _last_frame(model):
    """A frame on the deepest body (the last one of greatest depth; a merged link when it has
    one, else its own frame): its pose and Jacobian depend on many joints, so on q (the last
    frame name may sit on a fixed base's body 0, or on a prismatic joint hung on it)."""
    depth = np.zeros(model.nbodies, dtype=int)
    for i in range(1, model.nbodies):
        depth[i] = depth[model.parents[i]] + 1
    deepest = int(np.flatnonzero(depth == depth.max())[-1])
    return [n for n, b in zip(model.frame_names, model.frame_bodies) if b == deepest][-1]


@pytest.mark.parametrize("name", sorted(PUBLIC))
@pytest.mark.parametrize("case", SMALL_CASES[::2] + CASES[1::4] + CASES[3::4],
                         ids=_ids(SMALL_CASES[::2] + CASES[1::4] + CASES[3::4]))
def test_batch_equals_loop(case, name, random_model, rng):
    """f(batch)[k] = f(item k): bit for bit for BIT_EXACT_BATCH, else to BATCH_RTOL (the same
    kernel runs under prange)."""
    model = random_model(*case).model
    items = [state(model, rng) for _ in range(BATCH)]
    stacked = [np.stack([it[j] for it in items]) for j in range(5)]
    fr = _last_frame(model)
    fn = PUBLIC[name]
    batch = fn(model, *stacked, fr)
    loop = np.stack([np.asarray(fn(model, *it, fr)) for it in items])
    assert batch.shape == loop.shape, f"{name}: batch shape {batch.shape}, loop {loop.shape}"
    assert batch.dtype == np.float64, f"{name}: batch dtype {batch.dtype}"
    if name in BIT_EXACT_BATCH:
        diff = np.argwhere(batch != loop)
        assert diff.size == 0, (f"{name}: batch differs from the loop at {len(diff)} entries, e.g. {tuple(diff[0])}, "
                                f"by up to {np.abs(batch - loop).max():.3e}")
    else:
        assert_close(batch, loop, name, BATCH_RTOL)
    assert np.abs(loop - loop[0]).max() > 0.0  # the items differ


def integer_state(model, rng):
    """(q, v, a, τ, f_ext) with integer values (int64): joints in −2 … 2 (rad or m), a free
    base's position in −3 … 3 with a unit quaternion of integer entries (±1 on one axis), a
    planar base's (x, y, θ) in −3 … 3; v, a, τ, f_ext in −3 … 3."""
    q = np.zeros(model.nq, dtype=np.int64)
    q[model.nq_base:] = rng.integers(-2, 3, size=model.nq - model.nq_base)
    if model.base == "free":
        q[:3] = rng.integers(-3, 4, size=3)
        q[3 + rng.integers(0, 4)] = rng.choice([-1, 1])
    elif model.base == "planar":
        q[:3] = rng.integers(-3, 4, size=3)
    return (q, *(rng.integers(-3, 4, size=n) for n in (model.nv, model.nv, model.nv)),
            rng.integers(-3, 4, size=(model.nbodies, 6)))


#: input kinds: (name, the state's values in float64, the conversion to the input passed)
INPUT_KINDS = [
    ("int64", "integer", lambda x: x),
    ("int32", "integer", lambda x: x.astype(np.int32)),
    ("float32", "float32", lambda x: x.astype(np.float32)),
    ("list of int", "integer", lambda x: x.tolist()),
    ("list of float", "float64", lambda x: x.tolist()),
]


def _states_of_kind(model, rng, values):
    """Two states (q, v, a, τ, f_ext) of the given values: "integer" (int64 arrays), "float32"
    (float32 arrays) or "float64"."""
    if values == "integer":
        return [integer_state(model, rng) for _ in range(2)]
    cast = np.float32 if values == "float32" else np.float64
    return [tuple(x.astype(cast) for x in state(model, rng)) for _ in range(2)]


@pytest.mark.parametrize("name", sorted(PUBLIC))
@pytest.mark.parametrize("case", SMALL_CASES, ids=_ids(SMALL_CASES))
def test_outputs_are_float64(case, name, random_model, rng):
    """int64, int32, float32 and list inputs (of integers and of floats), one state and a batch of
    two: the output is float64 and equals, bit for bit, the call on float64 arrays of the same
    values (the inputs are converted exactly, before the kernel runs)."""
    model = random_model(*case).model
    fr = _last_frame(model)
    fn = PUBLIC[name]
    for kind, values, convert in INPUT_KINDS:
        items = _states_of_kind(model, rng, values)
        for label, args in (("single", items[0]), ("batch", [np.stack(x) for x in zip(*items)])):
            expected = np.asarray(fn(model, *(np.asarray(x, dtype=np.float64) for x in args), fr))
            assert expected.dtype == np.float64
            out = np.asarray(fn(model, *(convert(np.asarray(x)) for x in args), fr))
            what = f"{name}({kind}, {label})"
            assert out.dtype == np.float64, f"{what}: dtype {out.dtype}"
            assert out.shape == expected.shape, f"{what}: shape {out.shape}, expected {expected.shape}"
            assert np.array_equal(out, expected), \
                f"{what}: differs from the float64 call by {np.abs(out - expected).max():.3e}"
        if values == "integer":
            assert np.abs(expected).max() > 0.0  # the integer states do move the result


def _bad_calls(model):
    """(argument name, call) pairs, each with one argument of a wrong shape."""
    q, v = model.neutral(), np.zeros(model.nv)
    f = np.zeros((model.nbodies, 6))
    qb, vb = np.stack([q] * 3), np.stack([v] * 3)
    short_q, short_v = np.zeros(model.nq + 1), np.zeros(model.nv + 1)
    fr = _last_frame(model)
    return [
        ("q", lambda: ld.rnea(model, short_q, v, v)),
        ("v", lambda: ld.rnea(model, q, short_v, v)),
        ("a", lambda: ld.rnea(model, q, v, short_v)),
        ("fext", lambda: ld.rnea(model, q, v, v, f[:-1])),
        ("fext", lambda: ld.rnea(model, qb, vb, vb, f)),  # a batch needs (batch, nb, 6)
        ("v", lambda: ld.rnea(model, qb, vb[:2], vb)),  # batch sizes differ
        ("a", lambda: ld.rnea(model, qb, vb, v)),  # a single a for a batch
        ("q", lambda: ld.rnea(model, q[None, None], v, v)),
        ("v", lambda: ld.nonlinear_effects(model, q, short_v)),
        ("q", lambda: ld.generalized_gravity(model, short_q)),
        ("q", lambda: ld.crba(model, short_q)),
        ("tau", lambda: ld.aba(model, q, v, short_v)),
        ("tau", lambda: ld.aba(model, qb, vb, vb[:2])),
        ("fext", lambda: ld.aba(model, q, v, v, f[:, :3])),
        ("q", lambda: ld.forward_kinematics(model, short_q)),
        ("q", lambda: ld.frame_pose(model, short_q, fr)),
        ("q", lambda: ld.frame_jacobian(model, short_q, fr)),
        ("reference", lambda: ld.frame_jacobian(model, q, fr, "local")),
        ("q", lambda: ld.center_of_mass(model, short_q)),
        ("v", lambda: ld.centroidal_momentum(model, q, short_v)),
        ("v", lambda: ld.centroidal_momentum_matrix(model, qb, vb[:1])),
        ("v", lambda: ld.kinetic_energy(model, q, short_v)),
        ("q", lambda: ld.potential_energy(model, short_q)),
    ]


@pytest.mark.parametrize("base", BASES)
def test_bad_shapes_raise_value_error_naming_the_argument(base, random_model):
    model = random_model(base, "branched", 8, 12).model
    for arg, call in _bad_calls(model):
        with pytest.raises(ValueError, match=rf"^{arg}\b"):
            call()


@pytest.mark.parametrize("base", BASES)
def test_integrate_difference_bad_shapes(base, random_model):
    model = random_model(base, "branched", 8, 12).model
    q, v = model.neutral(), np.zeros(model.nv)
    qb, vb = np.stack([q] * 3), np.stack([v] * 3)
    calls = [
        ("q", lambda: model.integrate(q[:-1], v)),
        ("v", lambda: model.integrate(q, np.zeros(model.nv + 1))),
        ("v", lambda: model.integrate(qb, vb[:2])),
        ("v", lambda: model.integrate(qb, v)),
        ("v", lambda: model.integrate(q, v[:1])),  # a fixed base broadcasts it silently
        ("q1", lambda: model.difference(q, q[:-1])),
        ("q1", lambda: model.difference(qb, qb[:2])),
    ]
    for arg, call in calls:
        with pytest.raises(ValueError, match=rf"^{arg}\b"):
            call()
