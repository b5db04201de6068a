"""Rigid bodies attached to interior sections of a rod with an imposed strain.

Oracles: one rigid body built with ModelBuilder — the straight rod's closed-form mass, CoM and
inertia combined here with the attached bodies' by the parallel-axis theorem — and locodyn's
ABA (itself verified against Pinocchio): the rigid limit ξ̇ = ξ̈ = 0; chains of N rigid
cylinders driven by the same curvature wave, each attached body split between the two links
that meet at its section, through ModelBuilder and locodyn's recursive locomotion algorithm —
the discrete limit as N grows; the world momentum's conservation in void; and each body's
Newton–Euler balance: the stress's jump at X_b (a one-sided cubic extrapolation of the field
from the nodes before X_b) against M_b η̇_b − ad_{η_b}ᵀ M_b η_b − F_b computed here from the
section's twist and acceleration.
"""

import math

import numpy as np
import pytest
from scipy import integrate

import locodyn as ld
from locodyn.cosserat.gaits import ConstantStrain, TravellingWave
from locodyn.cosserat.macro import AttachedBody, imposed_dynamics
from locodyn.cosserat.loads import Gravity
from locodyn.cosserat.locomotion import simulate_imposed
from locodyn.cosserat.rod import Rod
from locodyn.lie import se3, so3
from locodyn.model.model import spatial_inertia
from cosserat_waves import wave_joint_angles

#: the rigid limit with two offset interior bodies, with and without gravity: a straight rod's
#: integrands are polynomials (RK4 exact), observed 2e-16 relative; on an arc (κ = 2.5 /m,
#: N = 1024, the bodies' sections turned by 0.5 and 1 rad) the RK4 quadrature error of the
#: trigonometric integrands, observed 5.6e-13 (5.9e-13 without the bodies)
RIGID_TOL = 1e-10
#: discrete chain → rod, the link model a midpoint discretisation of the strain (order 2), the
#: bodies split half–half between the links meeting at X_b (the average of the two links'
#: orientations is the section's to O(ℓ²)): observed pairwise orders 2.06, 2.02, 2.00 (head
#: acceleration) and 1.99, 1.99, 1.99 (joint torques vs bending moment) for N = 8 → 16 → 32 → 64
DISCRETE_ORDER_MIN = 1.8
#: the 64-link chain's head acceleration error relative to its size: observed 5.1e-4 (the
#: bodies change the head acceleration by 1.37 m/s² or rad/s² out of 6.4)
DISCRETE_ERROR_64 = 1e-3
#: momentum drift in void with the bodies (N = 48, dt = 0.01 s, 2 periods) relative to max |P|:
#: observed 1.6e-5, the RKMK4 errors in X (∝ h⁴) and t (∝ dt⁴) as without bodies (1.9e-5)
MOMENTUM_DRIFT_TOL = 5e-5
#: Λ(X_b⁻) by cubic extrapolation from the four nodes before X_b (error ∝ h⁴ Λ⁗): the jump
#: against the body's balance observed 5.5e-3, 3.5e-4, 2.5e-5 relative for N = 32, 64, 128
JUMP_TOL = 1e-4
#: dE/dt (4th-order central difference, dt = 2e-3 s) = −∫ Λ·ξ̇ dX in void with the bodies, the
#: power integrated piecewise between the jumps at X_b with Λ's one-sided limits: observed
#: 1.4e-3 (N = 20), 2.4e-5 (N = 40), 6.8e-6 (N = 60: pieces of 15, 15 and 30 intervals, the
#: odd ones closed by Simpson's 3/8 rule) and 1.8e-6 (N = 80) relative to max |P|; one Simpson
#: rule across the jumps gave 6.4e-3 (N = 40) and 3.2e-3 (N = 80), first order; the bound
#: leaves a factor 4 over N = 60 and is 200 times below the single rule's error
ENERGY_BALANCE_TOL = 3e-5
#: the result's body_wrenches against the balance computed here: observed ≤ 2.1e-15 relative
EXACT_TOL = 1e-12
#: a clamped rod with a body under gravity: integrands of degree ≤ 2 in X, RK4 (Simpson) exact;
#: observed ≤ 3.5e-16 relative
STATIC_TOL = 1e-12

L, RADIUS, RHO = 0.8, 0.03, 1100.0

#: (X_b, mass, CoM in the body frame, inertia about the CoM in the body frame, offset (R, p) of
#: the body frame in the section frame at X_b); X_b = L/4 and L/2 are joints of every chain
SPECS = [
    (0.2, 0.15, np.array([0.01, 0.0, 0.005]), np.diag([1e-4, 2e-4, 1.5e-4]),
     (so3.exp(np.array([0.3, -0.2, 0.5])), np.array([0.0, 0.02, -0.01]))),
    (0.4, 0.25, np.array([0.0, 0.01, 0.0]), np.diag([3e-4, 1e-4, 2e-4]),
     (np.eye(3), np.zeros(3))),
]


def _rod():
    return Rod(L, radius=RADIUS, density=RHO, young=1e6, shear=4e5)


def _bodies():
    return [AttachedBody(X, spatial_inertia(m, c, I), offset=o) for X, m, c, I, o in SPECS]


def _lumped_model():
    """The straight rod and its bodies as one rigid body of the head frame (parallel axes)."""
    A, Ia = math.pi * RADIUS**2, math.pi * RADIUS**4 / 4
    m = RHO * A * L
    Ic = RHO * np.diag([2 * Ia * L, Ia * L + A * L**3 / 12, Ia * L + A * L**3 / 12])
    parts = [(m, np.array([L / 2, 0.0, 0.0]), Ic)]
    for X, mb, c, I, (Ro, po) in SPECS:
        parts.append((mb, np.array([X, 0.0, 0.0]) + po + Ro @ c, Ro @ I @ Ro.T))
    M = sum(p[0] for p in parts)
    C = sum(p[0] * p[1] for p in parts) / M
    I = sum(p[2] + p[0] * ((p[1] - C) @ (p[1] - C) * np.eye(3) - np.outer(p[1] - C, p[1] - C))
            for p in parts)
    b = ld.ModelBuilder("lump", base="free", gravity=(0.0, 0.0, 0.0))
    b.add_base("body", mass=M, com=C, inertia=I)
    return b.build()


def _lumped_weight(g):
    """The weight of the rod and its bodies as a wrench about the head (head frame = world)."""
    A = math.pi * RADIUS**2
    parts = [(RHO * A * L, np.array([L / 2, 0.0, 0.0]))]
    parts += [(mb, np.array([X, 0.0, 0.0]) + po + Ro @ c) for X, mb, c, _, (Ro, po) in SPECS]
    return sum(np.concatenate([m * g, np.cross(c, m * g)]) for m, c in parts)


@pytest.mark.parametrize("gravity", [None, np.array([0.5, -2.0, -9.81])])
def test_rigid_limit_with_interior_bodies_matches_one_body_aba(gravity):
    model = _lumped_model()
    rng = np.random.default_rng(7)
    eta0, head_w, body_w = rng.normal(size=6), rng.normal(size=6), rng.normal(size=(2, 6))
    # each body's wrench (body frame, at its origin) carried to the head frame by hand
    total = head_w.copy()
    for (X, _, _, _, (Ro, po)), F in zip(SPECS, body_w):
        f, origin = Ro @ F[:3], np.array([X, 0.0, 0.0]) + po
        total += np.concatenate([f, np.cross(origin, f) + Ro @ F[3:]])
    loads = []
    if gravity is not None:
        total += _lumped_weight(gravity)
        loads = [Gravity(gravity)]
    expected = ld.aba(model, model.neutral(), eta0, total)
    res = imposed_dynamics(_rod(), ConstantStrain(np.zeros(6)), 0.0, head_twist=eta0,
                           head_wrench=head_w, bodies=_bodies(), body_wrenches=body_w,
                           loads=loads, intervals=4)
    err = np.max(np.abs(res.head_acceleration - expected)) / np.max(np.abs(expected))
    assert err <= RIGID_TOL, err
    # nothing beyond the tip: Λ(L) = 0, whatever the bodies carried
    assert np.max(np.abs(res.tip_residual)) <= RIGID_TOL * np.max(np.abs(total))


def _arc_pose(kappa, X):
    """The section X of a rod bent into an arc of curvature κ about z (head frame)."""
    c, s = math.cos(kappa * X), math.sin(kappa * X)
    return (np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]),
            np.array([s / kappa, (1.0 - c) / kappa, 0.0]))


def test_rigid_limit_on_an_arc_with_interior_bodies():
    kappa = 2.5
    A, Ia = math.pi * RADIUS**2, math.pi * RADIUS**4 / 4

    def quad(f):
        return integrate.quad(f, 0.0, L, epsabs=1e-14, epsrel=1e-13, limit=200)[0]

    # the arc's mass, first and second moments about the head by adaptive quadrature
    J = RHO * np.diag([2.0 * Ia, Ia, Ia])
    m = RHO * A * L
    first = np.array([quad(lambda X, i=i: RHO * A * _arc_pose(kappa, X)[1][i]) for i in range(3)])
    Io = np.array([[quad(lambda X, i=i, j=j: (lambda R, p: (R @ J @ R.T)[i, j] + RHO * A * (
        (p @ p) * (i == j) - p[i] * p[j]))(*_arc_pose(kappa, X))) for j in range(3)]
        for i in range(3)])
    parts = [(m, first / m, Io - m * ((first / m) @ (first / m) * np.eye(3)
                                     - np.outer(first / m, first / m)))]
    rng = np.random.default_rng(9)
    eta0, body_w = rng.normal(size=6), rng.normal(size=(2, 6))
    total = np.zeros(6)
    for (X, mb, c, I, (Ro, po)), F in zip(SPECS, body_w):
        Rb, pb = _arc_pose(kappa, X)
        parts.append((mb, pb + Rb @ (po + Ro @ c), Rb @ Ro @ I @ Ro.T @ Rb.T))
        f, origin = Rb @ Ro @ F[:3], pb + Rb @ po
        total += np.concatenate([f, np.cross(origin, f) + Rb @ Ro @ F[3:]])
    M = sum(p[0] for p in parts)
    C = sum(p[0] * p[1] for p in parts) / M
    I = sum(p[2] + p[0] * ((p[1] - C) @ (p[1] - C) * np.eye(3) - np.outer(p[1] - C, p[1] - C))
            for p in parts)
    b = ld.ModelBuilder("lump", base="free", gravity=(0.0, 0.0, 0.0))
    b.add_base("body", mass=M, com=C, inertia=I)
    model = b.build()
    expected = ld.aba(model, model.neutral(), eta0, total)
    rod = Rod(L, radius=RADIUS, density=RHO, young=1e6, shear=4e5,
              reference_strain=[1.0, 0, 0, 0, 0, kappa])
    res = imposed_dynamics(rod, ConstantStrain(np.zeros(6)), 0.0, head_twist=eta0,
                           bodies=_bodies(), body_wrenches=body_w, intervals=1024)
    err = np.max(np.abs(res.head_acceleration - expected)) / np.max(np.abs(expected))
    assert err <= RIGID_TOL, err


def test_clamped_rod_with_a_body_matches_its_statics():
    g = np.array([0.0, 0.0, -9.81])
    X_b, mb, c, I, (Ro, po) = SPECS[0]
    body = AttachedBody(X_b, spatial_inertia(mb, c, I), offset=(Ro, po))
    res = imposed_dynamics(_rod(), ConstantStrain(np.zeros(6)), 0.0, loads=[Gravity(g)],
                           bodies=[body], anchor=0.0, intervals=8)
    w = RHO * math.pi * RADIUS**2
    where = np.array([X_b, 0.0, 0.0]) + po + Ro @ c
    # Λ(X) = the weights beyond X, about the section X (at the body's node: X → X_b⁺)
    for X, stress in zip(res.X, res.stress):
        F = w * (L - X) * g
        C = np.cross(np.array([(L + X) / 2 - X, 0.0, 0.0]), F)
        if X < X_b - 1e-12:
            F = F + mb * g
            C = C + np.cross(where - np.array([X, 0.0, 0.0]), mb * g)
        scale = (w * L + mb) * 9.81
        assert np.max(np.abs(stress[:3] - F)) <= STATIC_TOL * scale
        assert np.max(np.abs(stress[3:] - C)) <= STATIC_TOL * scale * L
    # the clamp carries everything: minus the weights' wrench about X = 0
    F = w * L * g + mb * g
    C = np.cross([L / 2, 0.0, 0.0], w * L * g) + np.cross(where, mb * g)
    expected = -np.concatenate([F, C])
    assert np.max(np.abs(res.contact - expected)) <= STATIC_TOL * np.max(np.abs(expected))


def _wave():
    return TravellingWave("bend_z", amplitude=3.0, wavelength=0.6, frequency=1.3, phase=0.4)


def _to_inertial(M):
    """(mass, CoM, inertia about the CoM) of a 6×6 spatial inertia."""
    m = M[0, 0]
    C = M[3:, :3] / m
    c = np.array([C[2, 1], C[0, 2], C[1, 0]])
    return m, c, M[3:, 3:] + m * (C @ C)


def _chain_with_bodies(n, body_wrenches):
    """n rigid cylinders of pitch ℓ = L/n hinged about z at X_j = j ℓ (link 0 on a massless
    head frame), each attached body split half–half between the links meeting at X_b: on link j
    (X_j = X_b) at the offset, on link j − 1 at (ℓ, 0, 0) then the offset. Returns the model and
    the per-body external wrenches (nb, 6), link frames."""
    ell = L / n
    m = RHO * math.pi * RADIUS**2 * ell
    Ic = np.diag([0.5 * m * RADIUS**2, m * (RADIUS**2 / 4 + ell**2 / 12),
                  m * (RADIUS**2 / 4 + ell**2 / 12)])
    M = [spatial_inertia(m, (ell / 2, 0.0, 0.0), Ic) for _ in range(n)]
    fext = np.zeros((n + 1, 6))
    for (X, mb, c, I, (Ro, po)), F in zip(SPECS, body_wrenches):
        j = int(round(X / ell))
        Mb = spatial_inertia(mb, c, I)
        for link, origin in ((j, po), (j - 1, po + np.array([ell, 0.0, 0.0]))):
            A = se3.adjoint_inverse(Ro, origin)
            M[link] = M[link] + 0.5 * A.T @ Mb @ A
            fext[link + 1] += 0.5 * se3.force_to_parent(Ro, origin, F)
    b = ld.ModelBuilder(f"chain{n}", base="free", gravity=(0.0, 0.0, 0.0))
    b.add_base("head", mass=0.0)
    parent, xyz = "head", (0.0, 0.0, 0.0)
    for j in range(n):
        mj, cj, Ij = _to_inertial(M[j])
        b.add_body(f"link{j}", parent=parent, joint="revolute", axis=(0, 0, 1), xyz=xyz,
                   mass=mj, com=cj, inertia=Ij)
        parent, xyz = f"link{j}", (ell, 0.0, 0.0)
    return b.build(), fext


def test_discrete_chain_with_bodies_converges_to_rod():
    t, Nrod = 0.21, 256
    eta0 = np.array([0.3, -0.1, 0.0, 0.0, 0.0, 0.4])
    body_w = np.array([[0.2, -0.1, 0.3, 0.01, 0.02, -0.01], [0.0, 0.4, -0.2, 0.0, 0.01, 0.03]])
    ref = imposed_dynamics(_rod(), _wave(), t, head_twist=eta0, bodies=_bodies(),
                           body_wrenches=body_w, intervals=Nrod)
    acc_err, tau_err = [], []
    for n in (8, 16, 32, 64):
        model, fext = _chain_with_bodies(n, body_w)
        Xj, qj, qd, qdd = wave_joint_angles(n, t, L)
        q = model.neutral()
        q[7:] = qj
        res = ld.locomotion_dynamics(model, q, np.concatenate([eta0, qd]), qdd, fext=fext)
        acc_err.append(np.max(np.abs(res.base_acc - ref.head_acceleration)))
        # joint torques against −C_z(X_j), away from the bodies' joints (Λ jumps there)
        keep = [j for j in range(1, n) if all(abs(Xj[j] - s[0]) > 1e-9 for s in SPECS)]
        node = np.round(Xj[keep] / L * Nrod).astype(int)
        tau_err.append(np.max(np.abs(res.tau[keep] + ref.stress[node, 5])))
    scale = np.max(np.abs(ref.head_acceleration))
    assert acc_err[-1] <= DISCRETE_ERROR_64 * scale, (acc_err, scale)
    for name, errs in (("head acceleration", acc_err), ("joint torque", tau_err)):
        order = np.log2(np.asarray(errs[:-1]) / np.asarray(errs[1:]))
        assert np.all(order >= DISCRETE_ORDER_MIN), (name, errs, order)


def test_momentum_is_conserved_in_void_with_bodies():
    gait = (TravellingWave("bend_z", 5.0, 0.6, 1.0)
            + TravellingWave("bend_y", 1.5, 0.9, -1.4, 0.3))
    tr = simulate_imposed(_rod(), gait, 2.0, 0.01, head_twist=[0.1, 0, 0, 0, 0, 0.2],
                          bodies=_bodies(), intervals=48, record_every=5)
    P = tr.momentum
    drift = np.max(np.abs(P - P[0])) / np.max(np.abs(P))
    assert drift <= MOMENTUM_DRIFT_TOL, drift


def test_kinetic_energy_rate_is_the_stress_power_with_bodies():
    dt = 2e-3
    gait = (TravellingWave("bend_z", 5.0, 0.6, 1.0)
            + TravellingWave("bend_y", 1.5, 0.9, -1.4, 0.3))
    tr = simulate_imposed(_rod(), gait, 0.5, dt, head_twist=[0.1, 0, 0, 0, 0, 0.2],
                          bodies=_bodies(), intervals=60)
    E, P = tr.energy["kinetic"], tr.energy["actuation_power"]
    # dE/dt = (−E_{n+2} + 8 E_{n+1} − 8 E_{n−1} + E_{n−2}) / (12 dt)
    rate = (-E[4:] + 8 * E[3:-1] - 8 * E[1:-3] + E[:-4]) / (12 * dt)
    err = np.max(np.abs(rate - P[2:-2])) / np.max(np.abs(P))
    assert err <= ENERGY_BALANCE_TOL, err
    assert P.max() > 0.1 * np.abs(P).max() and P.min() < -0.1 * np.abs(P).max()


def test_stress_jump_at_each_body_is_its_balance():
    N = 128
    gait = _wave() + TravellingWave("bend_y", 1.0, 1.1, -0.7)
    body_w = np.random.default_rng(11).normal(size=(2, 6))
    res = imposed_dynamics(_rod(), gait, 0.37, head_twist=[0.2, -0.1, 0.05, 0.3, -0.2, 0.6],
                           bodies=_bodies(), body_wrenches=body_w, intervals=N)
    for i, (X, mb, c, I, (Ro, po)) in enumerate(SPECS):
        n = int(round(X / (L / N)))
        # the body's inertia and wrench in the section frame, its balance there
        A = se3.adjoint_inverse(Ro, po)
        Ms = A.T @ spatial_inertia(mb, c, I) @ A
        eta, acc = res.twist[n], res.acceleration[n]
        balance = Ms @ acc - se3.coad(eta) @ (Ms @ eta) - se3.force_to_parent(Ro, po, body_w[i])
        scale = np.max(np.abs(balance))
        assert np.max(np.abs(res.body_wrenches[i] - balance)) <= EXACT_TOL * scale
        # Λ(X_b⁻) from the cubic through the four nodes before X_b
        before = res.stress[n - 4:n]
        left = -before[0] + 4 * before[1] - 6 * before[2] + 4 * before[3]
        err = np.max(np.abs(res.stress[n] - left - balance)) / scale
        assert err <= JUMP_TOL, (i, err)


@pytest.mark.parametrize("make,needle", [
    (lambda: AttachedBody(0.1234, np.eye(6)), "bodies"),
    (lambda: AttachedBody(0.0, np.eye(6)), "interior"),
    (lambda: AttachedBody(L, np.eye(6)), "interior"),
    (lambda: AttachedBody(0.2, np.ones((3, 3))), "AttachedBody: inertia"),
    (lambda: AttachedBody(0.2, np.eye(6), offset=(np.ones((3, 3)), np.zeros(3))),
     "AttachedBody: offset"),
    (lambda: AttachedBody("mid", np.eye(6)), "AttachedBody: X"),
    (lambda: "battery", "bodies"),
])
def test_bad_body_arguments(make, needle):
    with pytest.raises(ValueError, match=needle):
        imposed_dynamics(_rod(), _wave(), 0.0, bodies=[make()], intervals=16)


def test_bad_body_wrenches():
    with pytest.raises(ValueError, match="body_wrenches"):
        imposed_dynamics(_rod(), _wave(), 0.0, bodies=_bodies(), body_wrenches=np.zeros(6),
                         intervals=16)
