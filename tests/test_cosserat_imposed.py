"""The macro-continuous algorithm (imposed strain) against independent oracles.

Oracles: a single rigid body built with ModelBuilder (its mass, CoM and inertia from the closed-form
geometry of a straight rod and of a constant-curvature arc, integrated by scipy's adaptive
quadrature) and locodyn's ABA (itself verified against Pinocchio) — the rigid limit ξ̇ = ξ̈ = 0;
a chain of N rigid cylinders with revolute joints driven by the same curvature wave, through
locodyn's recursive locomotion algorithm — the discrete limit as N grows; the statics of a
cantilever under its own weight (shear force and bending moment in closed form); and the
convergence order of the RKMK4 scheme along X against a fine-grid reference.
"""

import math

import numpy as np
import pytest
from scipy import integrate

import locodyn as ld
from locodyn.cosserat.gaits import ConstantStrain, TravellingWave
from locodyn.cosserat.imposed import imposed_dynamics
from locodyn.cosserat.loads import Gravity
from locodyn.cosserat.rod import Rod

#: the rigid limit: observed ≤ 3e-13 (straight, exact quadrature) and ≤ 2e-12 (arc, N = 1024:
#: the RK4 quadrature error of the trigonometric integrands, 1.5e-10 at N = 256, falling h⁴)
RIGID_TOL = 1e-10
#: spatial order of RKMK4 along X, least-squares slope over N = 16…128 against N = 1024:
#: observed 3.78 (head acceleration: pairwise 4.04, 3.55, 3.83, and 3.92 for 128 → 256, approaching
#: 4 from below), 4.01 (tip position), 4.07 (mid-length stress)
SPATIAL_ORDER_MIN = 3.7
#: discrete chain → rod: the link model is a midpoint discretisation of the strain (order 2);
#: observed orders 1.98, 2.00, 2.00 (head acceleration) and 1.97, 1.97, 2.00 (joint torques vs
#: bending moment) for N = 8 → 16 → 32 → 64
DISCRETE_ORDER_MIN = 1.8
#: the 64-link chain's head acceleration error relative to its size: observed 1.8e-4
DISCRETE_ERROR_64 = 1e-3
#: the cantilever's weight statics: the moments are quadratic in X, RK4 (Simpson) integrates
#: them exactly; observed 1e-15 relative
STATIC_TOL = 1e-12

L, RADIUS, RHO = 0.8, 0.03, 1100.0


def _rod(**kw):
    return Rod(L, radius=RADIUS, density=RHO, young=1e6, shear=4e5, **kw)


def _rigid_body_from_quadrature(kappa):
    """Mass, CoM and inertia about the CoM (head frame) of a circular rod bent into an arc of
    curvature κ about z (κ = 0: straight), by adaptive quadrature of the closed-form geometry."""
    A = math.pi * RADIUS**2
    I = math.pi * RADIUS**4 / 4.0

    def pose(X):
        if kappa == 0.0:
            return np.eye(3), np.array([X, 0.0, 0.0])
        c, s = math.cos(kappa * X), math.sin(kappa * X)
        R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        return R, np.array([s / kappa, (1.0 - c) / kappa, 0.0])

    def quad(f):
        return integrate.quad(f, 0.0, L, epsabs=1e-14, epsrel=1e-13, limit=200)[0]

    m = RHO * A * L
    com = np.array([quad(lambda X, i=i: RHO * A * pose(X)[1][i]) for i in range(3)]) / m
    J = RHO * np.diag([2.0 * I, I, I])
    Io = np.zeros((3, 3))
    for i in range(3):
        for j in range(3):
            def f(X, i=i, j=j):
                R, p = pose(X)
                return (R @ J @ R.T)[i, j] + RHO * A * ((p @ p) * (i == j) - p[i] * p[j])
            Io[i, j] = quad(f)
    Ic = Io - m * ((com @ com) * np.eye(3) - np.outer(com, com))
    return m, com, Ic


@pytest.mark.parametrize("kappa,intervals", [(0.0, 4), (2.5, 1024)])
def test_rigid_limit_matches_one_body_aba(kappa, intervals):
    m, com, Ic = _rigid_body_from_quadrature(kappa)
    b = ld.ModelBuilder("lump", base="free", gravity=(0.0, 0.0, 0.0))
    b.add_base("body", mass=m, com=com, inertia=Ic)
    model = b.build()
    rng = np.random.default_rng(3)
    eta0 = rng.normal(size=6)
    wrench = rng.normal(size=6)
    q = model.neutral()
    expected = ld.aba(model, q, eta0, wrench)
    rod = _rod(reference_strain=[1.0, 0, 0, 0, 0, kappa])
    res = imposed_dynamics(rod, ConstantStrain(np.zeros(6)), 0.3, head_twist=eta0,
                           head_wrench=wrench, intervals=intervals)
    err = np.max(np.abs(res.head_acceleration - expected)) / np.max(np.abs(expected))
    assert err <= RIGID_TOL, err
    # a free rod: no stress beyond the ends, Λ(L) = 0 = f₊
    assert np.max(np.abs(res.tip_residual)) <= RIGID_TOL * np.max(np.abs(wrench))


def _wave():
    return TravellingWave("bend_z", amplitude=3.0, wavelength=0.6, frequency=1.3, phase=0.4)


def _observed_order(errors):
    """Orders between successive halvings of the step."""
    errors = np.asarray(errors)
    return np.log2(errors[:-1] / errors[1:])


def _fitted_order(N, errors):
    """The least-squares slope of log(error) against log(1/N)."""
    return -np.polyfit(np.log(N), np.log(errors), 1)[0]


def test_spatial_order_is_four():
    rod = _rod()
    gait = _wave() + TravellingWave("bend_y", 1.0, 1.1, -0.7)
    eta0 = np.array([0.2, -0.1, 0.05, 0.3, -0.2, 0.6])
    kw = dict(head_twist=eta0, head_wrench=[0.1, 0, 0, 0, 0, 0.02])
    ref = imposed_dynamics(rod, gait, 0.37, intervals=1024, **kw)
    acc_err, tip_err, stress_err = [], [], []
    for N in (16, 32, 64, 128):
        r = imposed_dynamics(rod, gait, 0.37, intervals=N, **kw)
        acc_err.append(np.max(np.abs(r.head_acceleration - ref.head_acceleration)))
        tip_err.append(np.max(np.abs(r.p[-1] - ref.p[-1])))
        stress_err.append(np.max(np.abs(r.stress[N // 2] - ref.stress[ref.X.size // 2])))
    for name, errs in (("head acceleration", acc_err), ("tip position", tip_err),
                       ("mid stress", stress_err)):
        order = _fitted_order((16, 32, 64, 128), errs)
        assert order >= SPATIAL_ORDER_MIN, (name, errs, order)


def _chain(n):
    """n rigid cylinders of pitch ℓ = L/n, the rod's radius and density, joined by revolute
    joints about z at X_j = j ℓ (j = 1 … n−1), and link 0 hinged at X = 0 on a massless base
    frame, the rod's head frame: the curvature of [0, ℓ/2] is lumped there (without that joint
    link 0 would stay aligned with the head and the chain would be off by O(ℓ))."""
    ell = L / n
    m = RHO * math.pi * RADIUS**2 * ell
    Ic = np.diag([0.5 * m * RADIUS**2, m * (RADIUS**2 / 4 + ell**2 / 12),
                  m * (RADIUS**2 / 4 + ell**2 / 12)])
    b = ld.ModelBuilder(f"chain{n}", base="free", gravity=(0.0, 0.0, 0.0))
    b.add_base("head", mass=0.0)
    parent, xyz = "head", (0.0, 0.0, 0.0)
    for j in range(n):
        b.add_body(f"link{j}", parent=parent, joint="revolute", axis=(0, 0, 1),
                   xyz=xyz, mass=m, com=(ell / 2, 0, 0), inertia=Ic)
        parent, xyz = f"link{j}", (ell, 0.0, 0.0)
    return b.build()


def _wave_joint_angles(n, t, A=3.0, lam=0.6, f=1.3, phi=0.4):
    """q_j = ∫ K_z over [X_j − ℓ/2, X_j + ℓ/2] ∩ [0, L] (X_j = j ℓ, j = 0 … n−1), in closed
    form, and its exact rates."""
    ell = L / n
    Xj = ell * np.arange(n)
    k, w = 2 * math.pi / lam, 2 * math.pi * f
    # ∫ A sin(kX − ωt + φ) dX = −(A/k) cos(kX − ωt + φ)
    lo = k * np.maximum(Xj - ell / 2, 0.0) - w * t + phi
    hi = k * (Xj + ell / 2) - w * t + phi
    q = -(A / k) * (np.cos(hi) - np.cos(lo))
    qd = -(A / k) * w * (np.sin(hi) - np.sin(lo))
    qdd = (A / k) * w * w * (np.cos(hi) - np.cos(lo))
    return Xj, q, qd, qdd


def test_discrete_chain_converges_to_rod():
    t = 0.21
    eta0 = np.array([0.3, -0.1, 0.0, 0.0, 0.0, 0.4])
    rod = _rod()
    ref = imposed_dynamics(rod, _wave(), t, head_twist=eta0, intervals=256)
    acc_err, tau_err = [], []
    for n in (8, 16, 32, 64):
        model = _chain(n)
        Xj, qj, qd, qdd = _wave_joint_angles(n, t)
        q = model.neutral()
        q[7:] = qj
        v = np.concatenate([eta0, qd])
        res = ld.locomotion_dynamics(model, q, v, qdd)
        acc_err.append(np.max(np.abs(res.base_acc - ref.head_acceleration)))
        # the joint torque (parent on child) is minus the stress's bending moment C_z(X_j)
        node = np.round(Xj / L * 256).astype(int)
        tau_err.append(np.max(np.abs(res.tau + ref.stress[node, 5])))
    scale_acc = np.max(np.abs(ref.head_acceleration))
    assert acc_err[-1] <= DISCRETE_ERROR_64 * scale_acc, acc_err
    for name, errs in (("head acceleration", acc_err), ("joint torque", tau_err)):
        order = _observed_order(errs)
        assert np.all(order >= DISCRETE_ORDER_MIN), (name, errs, order)


def test_cantilever_weight_statics_by_anchorage():
    g = 9.81
    rod = _rod()
    res = imposed_dynamics(rod, ConstantStrain(np.zeros(6)), 0.0, loads=[Gravity((0, 0, -g))],
                           anchor=0.0, intervals=8)
    w = RHO * math.pi * RADIUS**2 * g
    X = res.X
    # weight statics of a clamped beam along x: N_z = −w (L − X), C_y = w (L − X)² / 2 (X > 0)
    expected_N = -w * (L - X[1:])
    expected_C = w * (L - X[1:]) ** 2 / 2
    scale = w * L
    assert np.max(np.abs(res.stress[1:, 2] - expected_N)) <= STATIC_TOL * scale
    assert np.max(np.abs(res.stress[1:, 4] - expected_C)) <= STATIC_TOL * scale * L
    # the clamp carries the weight: force w L up, moment −w L²/2 about y
    assert abs(res.contact[2] - w * L) <= STATIC_TOL * scale
    assert abs(res.contact[4] + w * L**2 / 2) <= STATIC_TOL * scale * L
    np.testing.assert_array_equal(res.head_twist, 0.0)
    assert np.max(np.abs(res.tip_residual)) <= STATIC_TOL * scale


@pytest.mark.parametrize("kwargs,needle", [
    (dict(intervals=0), "intervals"),
    (dict(head_twist=[1, 2]), "head_twist"),
    (dict(head_wrench=np.ones(5)), "head_wrench"),
    (dict(head_inertia=np.ones((3, 3))), "head_inertia"),
    (dict(head_pose=(np.ones((3, 3)), np.zeros(3))), "head_pose"),
    (dict(anchor=0.1234), "anchorage"),
])
def test_bad_inputs_name_the_argument(kwargs, needle):
    with pytest.raises(ValueError, match=needle):
        imposed_dynamics(_rod(), _wave(), 0.0, **kwargs)


def test_bad_gait_and_law_arguments():
    with pytest.raises(ValueError, match="gait"):
        imposed_dynamics(_rod(), "wave", 0.0)
    with pytest.raises(ValueError, match="wavelength"):
        TravellingWave("bend_z", 1.0, 0.0, 1.0)
    with pytest.raises(ValueError, match="unknown strain component"):
        TravellingWave("bend_x", 1.0, 1.0, 1.0)
    with pytest.raises(ValueError, match="amplitude"):
        TravellingWave("bend_z", lambda X: X[:2], 1.0, 1.0).evaluate(np.linspace(0, 1, 5), 0.0)
