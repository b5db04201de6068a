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
from locodyn.cosserat.macro import imposed_dynamics
from locodyn.cosserat.loads import Gravity
from locodyn.cosserat.rod import Rod
from cosserat_waves import wave_joint_angles

#: the rigid limit: observed < 1e-13 (straight, with and without end bodies: exact quadrature)
#: and 5.9e-13 (arc, N = 1024: the RK4 quadrature error of the trigonometric integrands,
#: 1.5e-10 at N = 256, falling as h⁴)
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
#: them exactly; observed ≤ 3e-16 relative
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


def test_rigid_limit_with_head_and_tip_bodies():
    from locodyn.model.model import spatial_inertia

    m, com, Ic = _rigid_body_from_quadrature(0.0)
    mh, ch, Ih = 0.3, np.array([-0.02, 0.01, 0.0]), np.diag([1e-4, 2e-4, 3e-4])
    mt, ct, It = 0.2, np.array([0.03, 0.0, -0.01]), np.diag([2e-4, 1e-4, 1e-4])
    tip_origin = np.array([L, 0.0, 0.0])
    # one rigid body: total mass, CoM and inertia about it (parallel axes)
    parts = [(m, com, Ic), (mh, ch, Ih), (mt, tip_origin + ct, It)]
    M = sum(p[0] for p in parts)
    C = sum(p[0] * p[1] for p in parts) / M
    I = sum(p[2] + p[0] * ((p[1] - C) @ (p[1] - C) * np.eye(3) - np.outer(p[1] - C, p[1] - C))
            for p in parts)
    b = ld.ModelBuilder("lump", base="free", gravity=(0.0, 0.0, 0.0))
    b.add_base("body", mass=M, com=C, inertia=I)
    model = b.build()
    rng = np.random.default_rng(5)
    eta0, head_w, tip_w = rng.normal(size=6), rng.normal(size=6), rng.normal(size=6)
    # the tip wrench acts in the tip frame at X = L: carried to the head frame
    tip_in_head = np.concatenate([tip_w[:3], np.cross(tip_origin, tip_w[:3]) + tip_w[3:]])
    expected = ld.aba(model, model.neutral(), eta0, head_w + tip_in_head)
    res = imposed_dynamics(_rod(), ConstantStrain(np.zeros(6)), 0.0, head_twist=eta0,
                           head_inertia=spatial_inertia(mh, ch, Ih),
                           tip_inertia=spatial_inertia(mt, ct, It), head_wrench=head_w,
                           tip_wrench=tip_w, intervals=4)
    err = np.max(np.abs(res.head_acceleration - expected)) / np.max(np.abs(expected))
    assert err <= RIGID_TOL, err
    assert np.max(np.abs(res.tip_residual)) <= RIGID_TOL * np.max(np.abs(tip_w))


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


def test_discrete_chain_converges_to_rod():
    t = 0.21
    eta0 = np.array([0.3, -0.1, 0.0, 0.0, 0.0, 0.4])
    rod = _rod()
    ref = imposed_dynamics(rod, _wave(), t, head_twist=eta0, intervals=256)
    acc_err, tau_err = [], []
    for n in (8, 16, 32, 64):
        model = _chain(n)
        Xj, qj, qd, qdd = wave_joint_angles(n, t, L)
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
    # weight statics of a clamped beam along x: N_z = −w (L − X), C_y = w (L − X)² / 2 (at the
    # anchored node X = 0 the stress is the limit from the rod's side: the clamp's reaction)
    expected_N = -w * (L - X)
    expected_C = w * (L - X) ** 2 / 2
    scale = w * L
    assert np.max(np.abs(res.stress[:, 2] - expected_N)) <= STATIC_TOL * scale
    assert np.max(np.abs(res.stress[:, 4] - expected_C)) <= STATIC_TOL * scale * L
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
    (dict(t="soon"), "t must"),
    (dict(tip_wrench=[np.nan] * 6), "tip_wrench"),
    (dict(tip_inertia=np.arange(36.0).reshape(6, 6)), "tip_inertia"),
])
def test_bad_inputs_name_the_argument(kwargs, needle):
    kwargs = dict(kwargs)
    t = kwargs.pop("t", 0.0)
    with pytest.raises(ValueError, match=needle):
        imposed_dynamics(_rod(), _wave(), t, **kwargs)


def test_bad_gait_and_law_arguments():
    with pytest.raises(ValueError, match="gait"):
        imposed_dynamics(_rod(), "wave", 0.0)
    with pytest.raises(ValueError, match="wavelength"):
        TravellingWave("bend_z", 1.0, 0.0, 1.0)
    with pytest.raises(ValueError, match="unknown strain component"):
        TravellingWave("bend_x", 1.0, 1.0, 1.0)
    with pytest.raises(ValueError, match="amplitude"):
        TravellingWave("bend_z", lambda X: X[:2], 1.0, 1.0).evaluate(np.linspace(0, 1, 5), 0.0)


# --- the environment along X -------------------------------------------------------------------

from locodyn.cosserat.loads import (AddedMass, GroundContact, LighthillTail,  # noqa: E402
                                    QuadraticDrag, ResistiveDrag)
from locodyn.cosserat.sections import Elliptic  # noqa: E402

#: loads whose integrands are polynomials of degree ≤ 3 in X on a straight rod: RK4 (Simpson)
#: integrates them exactly; observed < 1e-14 relative
LOAD_TOL = 1e-12


def _straight_body():
    m, com, Ic = _rigid_body_from_quadrature(0.0)
    b = ld.ModelBuilder("lump", base="free", gravity=(0.0, 0.0, 0.0))
    b.add_base("body", mass=m, com=com, inertia=Ic)
    return b.build()


def test_resistive_and_quadratic_drag_match_closed_form_wrenches():
    c_t, c_n, rho_f, c_d, c_f = 3.0, 11.0, 1000.0, 0.9, 0.02
    eta0 = np.array([-0.4, 0.3, 0.0, 0.0, 0.0, 0.7])
    Vx, Vy, Om = eta0[0], eta0[1], eta0[5]
    # RFT on a straight rod, V(X) = (Vx, Vy + Ω X): F = ∫ f, τ_z = ∫ X f_y
    F_rft = np.array([-c_t * Vx * L, -c_n * (Vy * L + Om * L**2 / 2), 0, 0, 0,
                      -c_n * (Vy * L**2 / 2 + Om * L**3 / 3)])
    model = _straight_body()
    expected = ld.aba(model, model.neutral(), eta0, F_rft)
    res = imposed_dynamics(_rod(), ConstantStrain(np.zeros(6)), 0.0, head_twist=eta0,
                           loads=[ResistiveDrag(c_t, c_n)], intervals=4)
    assert np.max(np.abs(res.head_acceleration - expected)) <= LOAD_TOL * np.max(np.abs(expected))
    # quadratic strip drag of a translating rod: f_y = −½ρ C_d (2r)|V_y|V_y, f_x = −½ρ C_f 2πr|V_x|V_x
    eta1 = np.array([-0.4, 0.3, 0.0, 0.0, 0.0, 0.0])
    F_q = np.zeros(6)
    F_q[0] = -0.5 * rho_f * c_f * 2 * math.pi * RADIUS * abs(Vx) * Vx * L
    F_q[1] = -0.5 * rho_f * c_d * 2 * RADIUS * abs(Vy) * Vy * L
    F_q[5] = F_q[1] * L / 2  # uniform along the rod: its moment about the head
    expected = ld.aba(model, model.neutral(), eta1, F_q)
    res = imposed_dynamics(_rod(), ConstantStrain(np.zeros(6)), 0.0, head_twist=eta1,
                           loads=[QuadraticDrag(rho_f, c_d, c_f)], intervals=4)
    assert np.max(np.abs(res.head_acceleration - expected)) <= LOAD_TOL * np.max(np.abs(expected))


def test_added_mass_enters_the_inertia_per_direction():
    a, b, rho_f = 0.02, 0.01, 1000.0
    rod = Rod(L, section=Elliptic(a, b), density=RHO, young=1e6, shear=4e5)
    A, Iy, Iz = math.pi * a * b, math.pi * a * b**3 / 4, math.pi * a**3 * b / 4
    m = RHO * A * L
    added = {0: 0.0, 1: rho_f * math.pi * b**2 * L, 2: rho_f * math.pi * a**2 * L}
    roll = RHO * (Iy + Iz) * L + rho_f * math.pi * (a**2 - b**2) ** 2 / 8 * L
    for axis, extra in added.items():
        w = np.zeros(6)
        w[axis] = 2.0
        res = imposed_dynamics(rod, ConstantStrain(np.zeros(6)), 0.0, head_wrench=w,
                               loads=[AddedMass(rho_f)], intervals=4)
        # a force at the head also spins the rod: compare the CoM acceleration a + α × c
        acc = res.head_acceleration
        com_acc = acc[:3] + np.cross(acc[3:], [L / 2, 0.0, 0.0])
        assert abs(com_acc[axis] - 2.0 / (m + extra)) <= LOAD_TOL * 2.0 / m
    w = np.array([0, 0, 0, 0.3, 0, 0])
    res = imposed_dynamics(rod, ConstantStrain(np.zeros(6)), 0.0, head_wrench=w,
                           loads=[AddedMass(rho_f)], intervals=4)
    assert abs(res.head_acceleration[3] - 0.3 / roll) <= LOAD_TOL * 0.3 / roll


def test_lighthill_tail_matches_the_discrete_force_model():
    from locodyn.forces import LighthillTail as DiscreteLighthill

    a, b, rho_f = 0.02, 0.01, 1000.0
    rod = Rod(L, section=Elliptic(a, b), density=RHO, young=1e6, shear=4e5)
    # one body whose frame is the tip section; the discrete model's tail frame points forward
    # (−x of the section) with n₁ = −y, n₂ = z: a half turn about z
    builder = ld.ModelBuilder("tail", base="free", gravity=(0.0, 0.0, 0.0))
    builder.add_base("tip", mass=1.0, inertia=np.eye(3))
    builder.add_frame("tail", body="tip", rotation=np.diag([-1.0, -1.0, 1.0]))
    model = builder.build()
    eta = np.array([-0.7, 0.4, -0.2, 0.1, 0.3, -0.5])
    H = np.eye(4)[None]
    expected = DiscreteLighthill(rho_f, semi_axes=(a, b)).wrenches(model, 0.0, H, eta[None])[0]
    got = LighthillTail(rho_f).end_wrench("tip", np.zeros((6, 6)), np.eye(3), np.zeros(3), eta, rod)
    np.testing.assert_allclose(got, expected, rtol=1e-14, atol=1e-14 * np.max(np.abs(expected)))
    assert LighthillTail(rho_f).end_wrench("head", None, None, None, eta, rod) is None


@pytest.mark.parametrize("velocity,mu_index", [((-0.5, 0, 0), 0), ((0.5, 0, 0), 1), ((0, 0.5, 0), 2)])
def test_ground_contact_carries_the_weight_and_slides_with_coulomb(velocity, mu_index):
    g, k = 9.81, 1e5
    mu = (0.11, 0.14, 0.2)
    w = RHO * math.pi * RADIUS**2 * g
    ground = GroundContact(k, 10.0, *mu, slip_velocity=1e-3)
    # resting on the plane with the penetration that carries the weight: N = k δ = ρ A g
    pose = (np.eye(3), np.array([0.0, 0.0, RADIUS - w / k]))
    rest = imposed_dynamics(_rod(), ConstantStrain(np.zeros(6)), 0.0, head_pose=pose,
                            loads=[Gravity((0, 0, -g)), ground], intervals=4)
    assert np.max(np.abs(rest.head_acceleration)) <= LOAD_TOL * g
    # sliding at |v| ≫ v_s: the friction decelerates the rod by μ g |v| / sqrt(|v|² + v_s²)
    eta = np.concatenate([velocity, np.zeros(3)])
    res = imposed_dynamics(_rod(), ConstantStrain(np.zeros(6)), 0.0, head_pose=pose,
                           head_twist=eta, loads=[Gravity((0, 0, -g)), ground], intervals=4)
    speed = np.linalg.norm(velocity)
    expected = -mu[mu_index] * g * np.asarray(velocity) / math.sqrt(speed**2 + 1e-6)
    np.testing.assert_allclose(res.head_acceleration[:3], expected, rtol=0,
                               atol=LOAD_TOL * g)
    np.testing.assert_allclose(res.head_acceleration[3:], 0.0, atol=LOAD_TOL * g / L)
    # sinking at v_z: the damping c pushes back, c |v_z| / (ρ A) upwards
    sink = imposed_dynamics(_rod(), ConstantStrain(np.zeros(6)), 0.0, head_pose=pose,
                            head_twist=[0, 0, -0.1, 0, 0, 0], loads=[Gravity((0, 0, -g)), ground],
                            intervals=4)
    up = 10.0 * 0.1 / (RHO * math.pi * RADIUS**2)
    assert abs(sink.head_acceleration[2] - up) <= LOAD_TOL * up


def test_user_distributed_load_equals_the_same_gravity():
    from locodyn.cosserat.loads import DistributedLoad

    g = np.array([0.3, -1.0, -9.81])
    w = RHO * math.pi * RADIUS**2

    def weight(X, R, p, eta):
        f = np.zeros((X.shape[0], 6))
        f[:, :3] = w * np.einsum("kji,j->ki", R, g)
        return f

    kw = dict(head_twist=[0.1, 0, 0, 0, 0.2, 0.3], intervals=8)
    a = imposed_dynamics(_rod(), _wave(), 0.1, loads=[DistributedLoad(weight)], **kw)
    b = imposed_dynamics(_rod(), _wave(), 0.1, loads=[Gravity(g)], **kw)
    # the same weight given by hand (Gravity itself is checked by the momentum growth m g t)
    np.testing.assert_allclose(a.head_acceleration, b.head_acceleration, rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match="DistributedLoad"):
        imposed_dynamics(_rod(), _wave(), 0.1, loads=[DistributedLoad(lambda *a: np.zeros(3))])


def test_bad_load_arguments():
    with pytest.raises(ValueError, match="c_n"):
        ResistiveDrag(1.0, -2.0)
    with pytest.raises(ValueError, match="density"):
        AddedMass(float("nan"))
    with pytest.raises(ValueError, match="slip_velocity"):
        GroundContact(1e4, 1.0, 0.1, 0.1, 0.1, slip_velocity=0.0)
    with pytest.raises(ValueError, match="g"):
        Gravity((0, 0))
    with pytest.raises(ValueError, match="loads"):
        imposed_dynamics(_rod(), _wave(), 0.0, loads=["water"])
