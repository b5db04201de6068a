"""Rank classes, the kinematic connection and forward locomotion kinematics on the three-link
wheeled snake (equal links, a passive wheeled axle at each link's middle; Boyer & Ali 2011):

* ``fully`` constrained away from the singular set; singular exactly where the two joint angles
  are equal — the links are then chords of one circle and the three axle lines (perpendicular
  bisectors of the chords) meet at its centre (the classical result of the talk);
* with η = −𝒜 ṙ every wheel's lateral velocity, from the twist recursion, is zero;
* the RKMK4 base motion against SciPy's DOP853 integration of q̇ = f(q, t) built from the same
  connection in world coordinates (ẋ, ẏ = R(θ) (Vx, Vy), θ̇ = Ω);
* under-constrained (two wheels) and over-constrained (a fourth wheel) classes and their H, C.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import locodyn as ld
from locodyn import SingularModelError
from locodyn.algorithms.kinematics import body_twists, local_transforms
from locodyn.constraints import (Wheel, classify, constraint_jacobian, forward_locomotion_kinematics,
                                 kinematic_connection)

#: lateral wheel velocity with η = −𝒜 ṙ: a float64 identity
EXACT_TOL = 1e-12
#: RKMK4 (2000 steps) against DOP853 at rtol = atol = 1e-12
INTEGRATION_TOL = 1e-9
#: Σ wheel forces against m × (second differences of the CoM, step 1e-4): truncation h² ≈ 1e-8,
#: rounding ε |c| / h² ≈ 1e-8
NEWTON_TOL = 1e-6
L = 0.2


def snake(n=3):
    b = ld.ModelBuilder(f"wheeled_snake{n}", base="planar", gravity=(0, 0, 0))
    inertia = np.diag([1e-4, 4e-3, 4e-3])
    b.add_base("link_0", mass=1.0, com=(-L / 2, 0, 0), inertia=inertia)
    for k in range(1, n):
        b.add_body(f"link_{k}", parent=f"link_{k - 1}", joint_name=f"joint_{k}", axis=(0, 0, 1), xyz=(-L, 0, 0),
                   mass=1.0, com=(-L / 2, 0, 0), inertia=inertia, limits=(-1.2, 1.2))
    return b.build()


def wheels(n=3):
    return [Wheel(f"link_{k}", (-L / 2, 0, 0), (0, 1, 0)) for k in range(n)]


@pytest.fixture(scope="module")
def model():
    return snake()


def test_fully_constrained_away_from_equal_angles_singular_on_them(model, rng):
    for _ in range(20):
        r = rng.uniform(-1.2, 1.2, 2)
        if abs(r[0] - r[1]) < 0.05:
            continue
        c = classify(model, wheels(), np.r_[rng.normal(size=3), r])
        assert (c.kind, c.rank, c.dim, c.generic_rank, c.singular) == ("fully", 3, 3, 3, False), (r, c)
        assert c.H.shape == (3, 0) and c.compatibility.shape == (0, 2)
    for angle in rng.uniform(-1.2, 1.2, 10):
        c = classify(model, wheels(), np.r_[rng.normal(size=3), angle, angle])
        assert c.singular and c.rank == 2 and c.generic_rank == 3 and c.kind == "under", (angle, c.sigma)
        # ker A: the rotation about the common point of the three axle lines (circle's centre)
        eta = c.H[:, 0]
        J, _ = constraint_jacobian(model, wheels(), np.r_[0, 0, 0, angle, angle])
        assert np.max(np.abs(J[:, :3] @ eta)) < EXACT_TOL
        if abs(angle) > 1e-3:
            # the base frame's velocity (Vx, Vy) = Ω ẑ × (p_base − c): c = −(Vy, −Vx)/Ω... in the base frame
            centre = np.array([-eta[1], eta[0]]) / eta[2]
            # the circle through the three link middles has its centre there
            mids = []
            th = 0.0
            p = np.zeros(2)
            for k in range(3):
                if k:
                    th += angle
                d = np.array([np.cos(th), np.sin(th)])
                mids.append(p - 0.5 * L * d)
                p = p - L * d
            radii = [np.linalg.norm(m - centre) for m in mids]
            assert np.ptp(radii) < 1e-9, radii


def test_singular_values_vanish_only_on_the_diagonal(model):
    # σ_min(A) along a line crossing r1 = r2 is zero exactly there
    r2 = 0.4
    s = [classify(model, wheels(), np.r_[0, 0, 0, r1, r2]).sigma[-1] for r1 in np.linspace(0.2, 0.6, 41)]
    assert int(np.argmin(s)) == 20 and s[20] < EXACT_TOL and min(s[:18] + s[23:]) > 1e-4


def test_kinematic_connection_zeroes_every_lateral_wheel_velocity(model, rng):
    ints, reals = model.kernel_data[:2]
    worst = 0.0
    for _ in range(10):
        r = rng.uniform(-1.2, 1.2, 2)
        if abs(r[0] - r[1]) < 0.1:
            continue
        A = kinematic_connection(model, wheels(), r)
        assert A.shape == (3, 2)
        rd = rng.normal(size=2)
        q, v = np.r_[rng.normal(size=3), r], np.r_[-A @ rd, rd]
        # the wheel centres' lateral velocity, from the body twists: (v + ω × s) · ŷ
        P_R_B, P_p_B = local_transforms(ints, reals, q)
        nu = body_twists(ints, reals, P_R_B, P_p_B, v)
        for k in range(3):
            worst = max(worst, abs((nu[k, :3] + np.cross(nu[k, 3:], (-L / 2, 0, 0)))[1]))
    assert worst < EXACT_TOL, worst
    # batched r gives the stack of single calls
    rs = np.array([[0.3, -0.2], [0.1, 0.5]])
    np.testing.assert_array_equal(kinematic_connection(model, wheels(), rs)[1], kinematic_connection(model, wheels(), rs[1]))


def test_kinematic_connection_refuses_the_singular_set(model):
    with pytest.raises(SingularModelError, match=r"r = \[0.3 +0.3\].*rank A = 2 < dim G = 3"):
        kinematic_connection(model, wheels(), [0.3, 0.3])
    with pytest.raises(ValueError, match="fixed base"):
        kinematic_connection(ld.load("four_bar"), [], [0, 0, 0])


def test_forward_locomotion_kinematics_matches_a_scipy_integration(model):
    # a gait that never crosses r1 = r2 (r1 ≥ 0.1 > −0.1 ≥ r2)
    gait = ld.gaits.sinusoid([0.2, 0.2], [1.0, 1.0], [0.0, np.pi / 2], [0.3, -0.3])
    T = 2.0
    out = forward_locomotion_kinematics(model, wheels(), gait, T, steps=2000, base=[0.1, -0.2, 0.3])
    assert out.q.shape == (2001, 5) and out.v.shape == (2001, 5)

    def f(t, y):
        r, rd, _ = gait.evaluate(t)
        eta = -kinematic_connection(model, wheels(), r) @ rd
        c, s = np.cos(y[2]), np.sin(y[2])
        return [c * eta[0] - s * eta[1], s * eta[0] + c * eta[1], eta[2]]

    sol = solve_ivp(f, (0, T), [0.1, -0.2, 0.3], method="DOP853", rtol=1e-12, atol=1e-12, dense_output=True)
    ref = sol.sol(out.times).T
    err = np.max(np.abs(out.q[:, :3] - ref))
    assert err < INTEGRATION_TOL, err
    # it moves: the gait is not reciprocal
    assert np.linalg.norm(out.q[-1, :2] - out.q[0, :2]) > 0.01
    # along the result every wheel keeps zero lateral velocity
    J = np.array([constraint_jacobian(model, wheels(), qk)[0] @ vk for qk, vk in zip(out.q[::100], out.v[::100])])
    assert np.max(np.abs(J)) < EXACT_TOL


def test_forward_locomotion_kinematics_refuses_to_cross_the_singular_set(model):
    # r1 = 0.3 sin, r2 = 0.3 cos: equal at t = 1/8 s, between the nodes 22/180 and 23/180 s
    gait = ld.gaits.sinusoid([0.3, 0.3], [1.0, 1.0], [0.0, np.pi / 2])
    with pytest.raises(SingularModelError, match=r"crosses a singular configuration.*between t = 0.122222 s.*"
                                                 r"t = 0.127778 s"):
        forward_locomotion_kinematics(model, wheels(), gait, 1.0, steps=90)
    # landing on it exactly: the connection's own error
    with pytest.raises(SingularModelError, match=r"rank A = 2 < dim G = 3"):
        forward_locomotion_kinematics(model, wheels(), ld.gaits.constant([0.2, 0.2]), 1.0, steps=10)


def test_under_and_over_constrained_classes(model, rng):
    q = np.r_[0, 0, 0, 0.3, -0.4]
    c = classify(model, wheels()[:2], q)
    assert (c.kind, c.rank, c.H.shape) == ("under", 2, (3, 1))
    J, _ = constraint_jacobian(model, wheels()[:2], q)
    # η = H η_r + shape_map ṙ satisfies A η + B ṙ = 0 for every η_r, ṙ
    rd, eta_r = rng.normal(size=2), rng.normal(size=1)
    eta = c.H @ eta_r + c.shape_map @ rd
    assert np.max(np.abs(J[:, :3] @ eta + J[:, 3:] @ rd)) < EXACT_TOL
    # a fourth wheel on link 1 at another point: one compatibility condition on ṙ
    extra = wheels() + [Wheel("link_1", (-0.9 * L, 0, 0), (0, 1, 0))]
    c = classify(model, extra, q)
    assert (c.kind, c.rank, c.compatibility.shape) == ("over", 3, (1, 2))
    J, _ = constraint_jacobian(model, extra, q)
    rd = np.linalg.svd(c.compatibility)[2][-1]  # C ṙ = 0
    eta = c.shape_map @ rd
    assert np.max(np.abs(J[:, :3] @ eta + J[:, 3:] @ rd)) < EXACT_TOL
    # a duplicated wheel is a dependent row, not a condition: still fully constrained
    c = classify(model, wheels() + [wheels()[0]], q)
    assert (c.kind, c.rows, c.independent_rows) == ("fully", 4, 3)


# --- the built-in wheeled snake -------------------------------------------------------------


def test_builtin_wheeled_snake_classes():
    from locodyn.constraints import builtin_constraints

    three = ld.load("wheeled_snake")
    cs = builtin_constraints(three)
    assert len(cs) == 3 and cs[1] == Wheel("link_1", (-0.1, 0.0, 0.0), (0.0, 1.0, 0.0))
    assert classify(three, cs, np.r_[0, 0, 0, 0.3, -0.2]).kind == "fully"
    assert classify(three, cs, np.r_[0, 0, 0, 0.3, 0.3]).singular
    five = ld.load("wheeled_snake", n_links=5)
    c = classify(five, builtin_constraints(five), np.r_[0, 0, 0, 0.3, -0.2, 0.1, 0.4])
    # five wheels, dim G = 3: two compatibility conditions on the four joint rates
    assert (c.kind, c.rank, c.compatibility.shape) == ("over", 3, (2, 4))
    with pytest.raises(ld.ModelError, match="wheel_position"):
        ld.load("wheeled_snake", wheel_position=0.5)


def test_builtin_wheeled_snake_kinematics_equals_its_constrained_dynamics():
    # the check: forward locomotion kinematics and the multiplier dynamics with the gait
    # imposed (hybrid) give the same trajectory; the wheels' lateral slip stays zero
    from locodyn.constraints import builtin_constraints, constrained_dynamics

    model = ld.load("wheeled_snake")
    cs = builtin_constraints(model)
    gait = ld.gaits.sinusoid([0.25, 0.25], [0.5, 0.5], [0.0, np.pi / 2], [0.35, -0.35])
    T = 2.0
    kin = forward_locomotion_kinematics(model, cs, gait, T, steps=1000)

    def f(t, y):
        q, v = y[:5], y[5:]
        r, rd, rdd = gait.evaluate(t)
        vdot = constrained_dynamics(model, cs, q, v, imposed={"joint_1": rdd[0], "joint_2": rdd[1]}).vdot
        c, s = np.cos(q[2]), np.sin(q[2])
        return np.r_[c * v[0] - s * v[1], s * v[0] + c * v[1], v[2:], vdot]

    r0, rd0, _ = gait.evaluate(0.0)
    v0 = np.r_[-kinematic_connection(model, cs, r0) @ rd0, rd0]
    sol = solve_ivp(f, (0, T), np.r_[0, 0, 0, r0, v0], method="DOP853", rtol=1e-11, atol=1e-11,
                    t_eval=kin.times[::50])
    err = np.max(np.abs(sol.y[:5].T - kin.q[::50]))
    assert err < 1e-6, err
    slip = max(np.max(np.abs(constraint_jacobian(model, cs, y[:5])[0] @ y[5:])) for y in sol.y.T)
    assert slip < 1e-10, slip


def test_wheel_forces_move_the_centre_of_mass():
    # Newton for the whole snake in the plane (no gravity in it): Σ wheel forces = m a_com, with
    # a_com by central differences of the centre of mass along the integrated motion
    from locodyn.constraints import builtin_constraints, constrained_dynamics, contact_forces

    model = ld.load("wheeled_snake")
    cs = builtin_constraints(model)
    gait = ld.gaits.sinusoid([0.25, 0.25], [0.5, 0.5], [0.0, np.pi / 2], [0.35, -0.35])
    names = {"joint_1": 0, "joint_2": 1}

    def f(t, y):
        q, v = y[:5], y[5:]
        rdd = gait.evaluate(t)[2]
        vdot = constrained_dynamics(model, cs, q, v, imposed={k: rdd[i] for k, i in names.items()}).vdot
        c, s = np.cos(q[2]), np.sin(q[2])
        return np.r_[c * v[0] - s * v[1], s * v[0] + c * v[1], v[2:], vdot]

    r0, rd0, _ = gait.evaluate(0.0)
    v0 = np.r_[-kinematic_connection(model, cs, r0) @ rd0, rd0]
    sol = solve_ivp(f, (0, 1.5), np.r_[0, 0, 0, r0, v0], method="DOP853", rtol=1e-12, atol=1e-12, dense_output=True)
    h = 1e-4
    worst = 0.0
    for t in (0.3, 0.8, 1.2):
        y = sol.sol(t)
        rdd = gait.evaluate(t)[2]
        out = constrained_dynamics(model, cs, y[:5], y[5:], imposed={k: rdd[i] for k, i in names.items()})
        total = sum(c.world for c in contact_forces(model, cs, y[:5], out.lam))
        com = [ld.center_of_mass(model, sol.sol(t + k * h)[:5]) for k in (-1, 0, 1)]
        a_com = (com[0] - 2 * com[1] + com[2]) / h**2
        worst = max(worst, np.max(np.abs(total - model.total_mass * a_com)[:2]))
        # each wheel's force is lateral to its link (along its axle, body y)
        for c in contact_forces(model, cs, y[:5], out.lam):
            assert abs(c.body_frame[0]) < EXACT_TOL and abs(c.body_frame[2]) < EXACT_TOL
    assert worst < NEWTON_TOL, worst
