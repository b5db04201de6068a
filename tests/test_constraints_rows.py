"""Constraint rows J_c v = 0 and their bias J̇_c v on random trees (free, planar, fixed base):

* J_c v against the point velocities of the body twists (kinematics.body_twists, a recursion
  independent of the Jacobian kernel): the velocity of a body point is W_R_B (v + ω × s);
* J̇_c v against five-point differences of J_c(q(t)) v along q(t) = q ⊕ v t (constant v, so
  v̇ = 0 and d/dt (J_c v) = J̇_c v exactly);
* the position residuals: d/dt φ(q(t)) = J_c[rows] v (five-point differences);
* the descriptions' errors name the argument, what was expected and what was found.
"""

import numpy as np
import pytest

import locodyn as ld
from locodyn import ModelError, UnknownNameError
from locodyn.algorithms.kinematics import body_twists, local_transforms, world_poses
from locodyn.constraints import Anchor, Coupling, Loop, Ring, Wheel, constraint_jacobian, constraint_residual
from locodyn.constraints.descriptions import normal_basis
from locodyn.model.joints import REVOLUTE

#: J_c v against the twist recursion: float64 identities over a few products
EXACT_TOL = 1e-12
#: five-point differences of step FD_STEP: truncation O(h⁴) ≈ 1e-14, rounding O(ε/h) ≈ 1e-12
FD_STEP = 3e-4
FD_TOL = 1e-8
CASES = [("free", "chain", 5, 1), ("free", "branched", 7, 2), ("planar", "chain", 5, 3),
         ("planar", "branched", 6, 4), ("fixed", "branched", 7, 5), ("fixed", "chain", 4, 6)]


def _random_constraints(model, rng):
    """One of each kind on random bodies, points and directions."""
    names = list(model.body_names)

    def pick():
        return names[rng.integers(len(names))]

    a, b = rng.choice(len(names), 2, replace=False)
    cs = [Wheel(pick(), rng.normal(size=3), rng.normal(size=3)),
          Ring(pick(), rng.normal(size=3), rng.normal(size=3)),
          Anchor(pick(), rng.normal(size=3)),
          Anchor(pick(), rng.normal(size=3), directions=rng.normal(size=(2, 3)), world=rng.normal(size=3)),
          Loop(names[a], rng.normal(size=3), names[b], rng.normal(size=3), align=rng.normal(size=3))]
    revolute = [i for i in range(1, model.nbodies) if model.joint_types[i] == REVOLUTE]
    if revolute:
        i = revolute[rng.integers(len(revolute))]
        cs.append(Wheel(names[i], rng.normal(size=3), model.axes[i], rolling=model.joint_names[i - 1],
                        radius=rng.uniform(0.1, 1.0), normal=rng.normal(size=3)))
    if len(model.joint_names) >= 2:
        j, k = rng.choice(len(model.joint_names), 2, replace=False)
        cs.append(Coupling(model.joint_names[j], model.joint_names[k], ratio=rng.normal(), offset=rng.normal()))
    return cs


def _five_point(f, h):
    return (f(-2 * h) - 8 * f(-h) + 8 * f(h) - f(2 * h)) / (12 * h)


def _point_velocities(model, q, v):
    """World position and velocity of body points from the twist recursion: p + R s, R (v + ω × s)."""
    ints, reals = model.kernel_data[:2]
    P_R_B, P_p_B = local_transforms(ints, reals, q)
    W_R_B, W_p_B = world_poses(ints, P_R_B, P_p_B)
    nu = body_twists(ints, reals, P_R_B, P_p_B, v)
    return W_R_B, W_p_B, nu


@pytest.mark.parametrize("case", CASES, ids=lambda c: "-".join(map(str, c)))
def test_rows_are_the_point_velocities_of_the_body_twists(random_model, case, rng):
    model = random_model(*case).model
    worst = 0.0
    for _ in range(3):
        cs = _random_constraints(model, rng)
        q, v = model.random_configuration(rng), rng.normal(size=model.nv)
        J, _ = constraint_jacobian(model, cs, q)
        R, _, nu = _point_velocities(model, q, v)
        expect = []
        for c in cs:
            if isinstance(c, Wheel) and c.rolling is not None:
                # v_C = R (v + ω × s) + ρ t × R ω, t ∝ n − (n·e) e, f ∝ e × n, ℓ = n × f (world)
                i = model.body_index(c.body)
                e, n = R[i] @ np.array(c.axle), np.array(c.normal)
                t = n - (n @ e) * e
                t /= np.linalg.norm(t)
                f = np.cross(e, n)
                f /= np.linalg.norm(f)
                vC = R[i] @ (nu[i, :3] + np.cross(nu[i, 3:], c.point)) + c.radius * np.cross(t, R[i] @ nu[i, 3:])
                expect += [np.cross(n, f) @ vC, f @ vC]
            elif isinstance(c, (Wheel, Ring)):
                i = model.body_index(c.body)
                u = nu[i, :3] + np.cross(nu[i, 3:], c.point)
                E = [c.axle] if isinstance(c, Wheel) else normal_basis(c.direction)
                expect += list(np.asarray(E) @ u)
            elif isinstance(c, Anchor):
                i = model.body_index(c.body)
                D = np.eye(3) if c.directions is None else np.array(c.directions)
                expect += list(D @ R[i] @ (nu[i, :3] + np.cross(nu[i, 3:], c.point)))
            elif isinstance(c, Loop):
                ia, ib = model.body_index(c.body_a), model.body_index(c.body_b)
                va = R[ia] @ (nu[ia, :3] + np.cross(nu[ia, 3:], c.point_a))
                vb = R[ib] @ (nu[ib, :3] + np.cross(nu[ib, 3:], c.point_b))
                expect += list(va - vb)
                E = normal_basis(c.align) @ R[ia].T
                expect += list(E @ (R[ia] @ nu[ia, 3:] - R[ib] @ nu[ib, 3:]))
            else:
                expect.append(v[model.joint_v_index(c.joint)] - c.ratio * v[model.joint_v_index(c.master)])
        worst = max(worst, np.max(np.abs(J @ v - np.array(expect))))
    assert worst < EXACT_TOL, worst


@pytest.mark.parametrize("case", CASES, ids=lambda c: "-".join(map(str, c)))
def test_bias_is_the_derivative_of_the_rows_along_the_motion(random_model, case, rng):
    model = random_model(*case).model
    worst = 0.0
    for _ in range(3):
        cs = _random_constraints(model, rng)
        q, v = model.random_configuration(rng), rng.normal(size=model.nv)
        _, Jdv = constraint_jacobian(model, cs, q, v)
        # d/dt J_c(q ⊕ v t) v at t = 0, v constant (v̇ = 0)
        fd = _five_point(lambda t: constraint_jacobian(model, cs, model.integrate(q, v, t))[0] @ v, FD_STEP)
        worst = max(worst, np.max(np.abs(fd - Jdv)) / (1.0 + np.max(np.abs(Jdv))))
    assert worst < FD_TOL, worst


@pytest.mark.parametrize("case", CASES, ids=lambda c: "-".join(map(str, c)))
def test_residual_rates_are_the_holonomic_rows(random_model, case, rng):
    model = random_model(*case).model
    cs = [c for c in _random_constraints(model, rng) if not isinstance(c, Loop)]
    names = list(model.body_names)
    q, v = model.random_configuration(rng), rng.normal(size=model.nv)
    # a loop whose points coincide at q (point b placed where point a is)
    R, p, _ = _point_velocities(model, q, v)
    ia, ib = 0, len(names) - 1
    s_a = rng.normal(size=3)
    s_b = R[ib].T @ (p[ia] + R[ia] @ s_a - p[ib])
    cs.append(Loop(names[ia], s_a, names[ib], s_b))
    res = constraint_residual(model, cs, q)
    J, _ = constraint_jacobian(model, cs, q)
    assert res.rows.size >= 3 and np.max(np.abs(res.phi[-3:])) < EXACT_TOL
    # d/dt φ(q ⊕ v t) = J_c[rows] v
    fd = _five_point(lambda t: constraint_residual(model, cs, model.integrate(q, v, t)).phi, FD_STEP)
    err = np.max(np.abs(fd - J[res.rows] @ v)) / (1.0 + np.max(np.abs(J[res.rows] @ v)))
    assert err < FD_TOL, err


def test_align_residual_rates_at_alignment(rng):
    # body b turns about u relative to a (placement rotation identity): R_b u = R_a u, aligned
    u = rng.normal(size=3)
    u /= np.linalg.norm(u)
    b = ld.ModelBuilder("pair", base="free", gravity=(0, 0, 0))
    b.add_base("a", mass=1.0, inertia=np.eye(3))
    b.add_body("b", parent="a", axis=u, xyz=rng.normal(size=3), mass=1.0, inertia=np.eye(3))
    model = b.build()
    q, v = model.random_configuration(rng), rng.normal(size=model.nv)
    c = Loop("a", model.placement_translations[1], "b", (0, 0, 0), align=u)
    res = constraint_residual(model, [c], q)
    J, _ = constraint_jacobian(model, [c], q)
    assert np.max(np.abs(res.phi)) < EXACT_TOL
    # the joint's own rate does not enter the align rows (it turns about u)
    assert np.max(np.abs(J[3:5, 6])) < EXACT_TOL
    fd = _five_point(lambda t: constraint_residual(model, [c], model.integrate(q, v, t)).phi, FD_STEP)
    err = np.max(np.abs(fd - J @ v))
    assert err < FD_TOL, err


@pytest.mark.parametrize("make,words", [
    (lambda: Wheel("b", (0, 0, 0), (0, 0, 0)), ["Wheel", "axle", "non-zero"]),
    (lambda: Wheel("b", (0, 0), (0, 1, 0)), ["Wheel", "point", "3 finite numbers", "(2,)"]),
    (lambda: Ring("b", (0, 0, 0), (0, 0, 0)), ["Ring", "direction", "non-zero"]),
    (lambda: Anchor("b", (0, 0, 0), directions=[[1, 0, 0], [2, 0, 0]]), ["Anchor", "independent"]),
    (lambda: Anchor("b", (0, 0, 0), directions=np.ones((4, 3))), ["directions", "(k, 3)", "(4, 3)"]),
    (lambda: Loop("a", (0, 0, 0), "a", (1, 0, 0)), ["Loop", "differ", "'a'"]),
    (lambda: Loop("a", (0, 0, 0), "b", (1, 0, 0), align=(0, 0, 0)), ["align", "non-zero"]),
    (lambda: Coupling("j", "j"), ["Coupling", "master", "another joint"]),
    (lambda: Coupling("j", "k", ratio=float("nan")), ["ratio", "finite"]),
    (lambda: Wheel(3, (0, 0, 0)), ["body", "name", "3"]),
    (lambda: Wheel("w", rolling="spin"), ["rolling='spin'", "radius > 0", "None"]),
    (lambda: Wheel("w", radius=0.1), ["radius", "only read with rolling"]),
    (lambda: Wheel("w", rolling="spin", radius=0.1, normal=(0, 0, 0)), ["normal", "non-zero"]),
])
def test_descriptions_name_the_bad_argument(make, words):
    with pytest.raises(ModelError) as info:
        make()
    for word in words:
        assert word in str(info.value), (word, str(info.value))


def test_unknown_names_name_the_constraint_and_the_model():
    model = ld.load("four_bar")
    q = np.zeros(3)
    for c, words in [(Wheel("crank2"), ["constraints[1]", "Wheel", "body", "crank2", "four_bar", "coupler"]),
                     (Loop("rocker", (0, 0, 0), "grund", (0, 0, 0)), ["body_b", "grund", "ground"]),
                     (Coupling("rocker", "crankk"), ["master", "crankk", "joints", "coupler"])]:
        with pytest.raises(UnknownNameError) as info:
            constraint_jacobian(model, [Wheel("crank"), c], q)
        for word in words:
            assert word in str(info.value), (word, str(info.value))
    with pytest.raises(TypeError, match=r"constraints\[0\].*Wheel.*int"):
        constraint_jacobian(model, [3], q)
    with pytest.raises(ValueError, match=r"q: expected.*\(3,\)"):
        constraint_jacobian(model, [Wheel("crank")], np.zeros(4))


def _cart(radius=0.2):
    """A planar chassis (CoM on its x axis) with one wheel at (0, 0, ρ), spinning about the chassis y axis."""
    b = ld.ModelBuilder("cart", base="planar", gravity=(0, 0, -9.81))
    b.add_base("chassis", mass=3.0, com=(0.1, 0.0, 0.0), inertia=np.diag([0.02, 0.03, 0.04]))
    b.add_body("wheel", parent="chassis", joint_name="spin", axis=(0, 1, 0), xyz=(0, 0, radius), mass=0.5,
               inertia=np.diag([0.002, 0.004, 0.002]))
    return b.build()


def test_rolling_wheel_closed_form():
    # x = ρ φ: with Ω = 0 (the traction passes through the CoM, so it stays 0) the cart is one dof, T = ½ (m ρ² + I_w) φ̇², so φ̈ = τ / (m ρ² + I_w)
    rho, m, Iw = 0.2, 3.5, 0.004
    model = _cart(rho)
    c = Wheel("wheel", (0, 0, 0), (0, 1, 0), rolling="spin", radius=rho)
    q, v = np.array([0.3, -0.2, 0.9, 0.4]), np.array([rho * 1.7, 0.0, 0.0, 1.7])
    J, Jdv = constraint_jacobian(model, [c], q, v)
    # lateral: Vy = 0; rolling: Vx − ρ φ̇ = 0 (body x is the rolling direction at the chassis' θ)
    np.testing.assert_allclose(J, [[0, 1, 0, 0], [1, 0, 0, -rho]], atol=EXACT_TOL)
    assert np.max(np.abs(Jdv)) < EXACT_TOL
    tau = 0.7
    out = ld.constrained_dynamics(model, [c], q, v, tau=[tau])
    phidd = tau / (m * rho**2 + Iw)
    np.testing.assert_allclose(out.vdot, [rho * phidd, 0.0, 0.0, phidd], rtol=0, atol=EXACT_TOL)
    # the traction force along the rolling direction drives the whole mass: λ_f = m ẍ
    assert abs(out.lam[1] - m * rho * phidd) < EXACT_TOL and abs(out.lam[0]) < EXACT_TOL


def test_rolling_wheel_errors():
    model = _cart()
    q = model.neutral()
    with pytest.raises(ModelError, match="rolling 'spin' must be the joint of body 'chassis'"):
        constraint_jacobian(model, [Wheel("chassis", rolling="spin", radius=0.1)], q)
    with pytest.raises(ModelError, match=r"axle \[0.0, 0.0, 1.0\] must be the spin joint's axis"):
        constraint_jacobian(model, [Wheel("wheel", axle=(0, 0, 1), rolling="spin", radius=0.1)], q)
    with pytest.raises(UnknownNameError, match="rolling 'spn'"):
        constraint_jacobian(model, [Wheel("wheel", rolling="spn", radius=0.1)], q)
    with pytest.raises(ModelError, match="lies flat"):
        constraint_jacobian(model, [Wheel("wheel", rolling="spin", radius=0.1, normal=(0, 1, 0))], q)


@pytest.mark.parametrize("case", CASES, ids=lambda c: "-".join(map(str, c)))
def test_compiled_rows_equal_the_python_rows(random_model, case, rng):
    """The simulator's compiled rows (constraints/program.py + stage.py: J_c v, J̇_c v) against
    constraint_jacobian's on every kind, tilted rolling wheels included, at random states."""
    from locodyn.algorithms.kinematics import body_twists_into, compose_poses_into, local_transforms_into
    from locodyn.constraints.program import constraint_program
    from locodyn.constraints.stage import bias_accelerations_into, row_biases, row_values

    model = random_model(*case).model
    ints, reals = model.kernel_data[:2]
    nb = model.nbodies
    for _ in range(3):
        cs = _random_constraints(model, rng)
        q, v = model.random_configuration(rng), rng.normal(size=model.nv)
        J, Jdv = constraint_jacobian(model, cs, q, v)
        ci, cr = constraint_program(model, cs)
        P_R_B, P_p_B = np.zeros((nb, 3, 3)), np.zeros((nb, 3))
        W_R_B, W_p_B, nu, acc = np.zeros((nb, 3, 3)), np.zeros((nb, 3)), np.zeros((nb, 6)), np.zeros((nb, 6))
        local_transforms_into(ints, reals, q, P_R_B, P_p_B)
        compose_poses_into(ints, P_R_B, P_p_B, False, W_R_B, W_p_B)
        body_twists_into(ints, reals, P_R_B, P_p_B, v, nu)
        bias_accelerations_into(ints, reals, P_R_B, P_p_B, nu, v, acc)
        values, biases = np.zeros(len(ci)), np.zeros(len(ci))
        row_values(ci, cr, W_R_B, nu, v, values)
        row_biases(ci, cr, W_R_B, nu, acc, biases)
        scale = 1.0 + np.abs(J @ v).max() + np.abs(Jdv).max()
        np.testing.assert_allclose(values, J @ v, rtol=0, atol=EXACT_TOL * scale)
        np.testing.assert_allclose(biases, Jdv, rtol=0, atol=EXACT_TOL * scale)
