"""Ground contact (locodyn.forces.Ground) against closed-form mechanics.

Oracles: a sphere launched sliding on a plane rolls at 5/7 of its speed from t = 2 v₀ / (7 μ g);
a box on a slope slides with g (sin α − μ cos α), or creeps at the speed the regularised friction
predicts; Hunt–Crossley's restitution from its first integral; the anisotropic law of Hu et al.
(2009) in closed form; the lowest point of a tilted rim by brute-force sampling.
"""

import numpy as np
import pytest
from scipy.optimize import brentq

import locodyn as ld
from locodyn.forces import AnisotropicFriction, Ground, bind_forces
from locodyn.forces.base import C_FRICTION, C_NORMAL, C_POINT, C_SLIP

G = 9.81
#: compiled and Python forms of the same law, relative to the largest force (round-off only)
FORMS_AGREE_TOL = 1e-12
#: closed-form friction of one contact at a given slip (exact arithmetic, round-off only)
FRICTION_LAW_TOL = 1e-12
#: rolling speed after the slip ends, relative: the regularised friction leaves a slip decaying
#: as exp(−t μ N / (m v_s)) ≈ 0 and RK4's error at h = 1e-4 s is ~1e-9
ROLL_SPEED_TOL = 1e-6
#: energy balance of the rolling sphere (J, for ½ m v₀² = 2 J): RK4 error at h = 1e-4 s
ROLL_ENERGY_TOL = 1e-7
#: the slip falls linearly at (7/2) μ g while |u| ≫ v_s; the regularisation changes the
#: friction by a factor 1/sqrt(1 + (v_s/u)²), i.e. by < 1e-4 relative where u > 100 v_s
SLIP_LINE_TOL = 1e-4
#: sliding box acceleration, relative: the friction is μN (1 − O((v_s/u)²)) once u ≫ v_s
SLIDE_ACC_TOL = 1e-4
#: creeping box speed against the regularised law's prediction, relative
CREEP_TOL = 1e-6
#: Hunt–Crossley restitution: adaptive integration at rtol 1e-10, no gravity
RESTITUTION_TOL = 1e-6
#: brute-force lowest rim point: 2·10⁵ samples of the rim, angular step 3e-5 rad
RIM_POINT_TOL = 1e-4


def ball(mass=1.0, radius=0.1, gravity=(0.0, 0.0, -G)):
    b = ld.ModelBuilder("ball", base="free", gravity=gravity)
    b.add_base("ball", mass=mass, inertia=0.4 * mass * radius**2 * np.eye(3))
    b.add_geometry("ball", "sphere", radius=radius)
    return b.build()


def world_velocity(model, tr):
    """(N, 3) velocity of the base origin in the world."""
    H = ld.forward_kinematics(model, tr.q)[:, 0]
    return np.einsum("nij,nj->ni", H[:, :3, :3], tr.v[:, :3])


def shapes_model():
    """A base box with a sphere, a capsule, a cylinder and a disc on four children."""
    b = ld.ModelBuilder("shapes", base="free")
    b.add_base("hub", mass=2.0, inertia=0.1 * np.eye(3))
    b.add_geometry("hub", "box", size=(0.3, 0.2, 0.1))
    for k, (kind, kw) in enumerate([("sphere", dict(radius=0.05)), ("capsule", dict(radius=0.03, length=0.2)),
                                    ("cylinder", dict(radius=0.04, length=0.15)), ("disc", dict(radius=0.06))]):
        b.add_body(f"b{k}", parent="hub", joint_name=f"j{k}", axis=(0.3, 1.0, 0.2), xyz=(0.1 * k - 0.1, 0.2, 0.0),
                   mass=0.5, inertia=0.01 * np.eye(3))
        b.add_geometry(f"b{k}", kind, xyz=(0.05, 0.0, -0.03), rpy=(0.4, -0.3, 0.2), **kw)
    return b.build()


def random_state(model, rng):
    q = model.random_configuration(rng)
    return q, rng.normal(size=model.nv)


def twists(model, q, v):
    """Body twists in the body frames from the frame Jacobians (an independent route)."""
    return np.array([ld.frame_jacobian(model, q, name, reference="body") @ v for name in model.body_names])


@pytest.mark.parametrize("law", ["linear", "hunt_crossley"])
@pytest.mark.parametrize("friction", [0.4, AnisotropicFriction(0.2, 0.5, 0.9)])
def test_compiled_form_equals_python_form(rng, law, friction):
    model = shapes_model()
    for _ in range(5):
        q, v = random_state(model, rng)
        H = ld.forward_kinematics(model, q)
        nu = twists(model, q, v)
        # the plane at the median height of the candidates: about half of them touch
        probe = Ground(1.0, 0.0, 0.0, height=1e3)
        heights = probe.contacts(model, 0.0, H, nu)[1][:, C_POINT + 2]
        ground = Ground(2e4, 50.0 if law == "linear" else 0.3, friction, height=float(np.median(heights)),
                        normal=(0.0, 0.0, 1.0), slip_velocity=0.05, law=law)
        bound = bind_forces(model, ground)
        wrench, table, energy, _ = bound.evaluate(0.0, H, nu)
        ref_wrench, ref_table, ref_energy = ground.contacts(model, 0.0, H, nu)
        scale = np.abs(ref_wrench).max()
        assert 0 < np.count_nonzero(ref_table[:, C_NORMAL + 2]) < len(ref_table)
        np.testing.assert_allclose(wrench, ref_wrench, rtol=0, atol=FORMS_AGREE_TOL * scale)
        np.testing.assert_allclose(table, ref_table, rtol=0, atol=FORMS_AGREE_TOL * scale)
        assert energy == pytest.approx(ref_energy, rel=FORMS_AGREE_TOL)


def test_candidates_are_the_lowest_points_of_their_shapes(rng):
    """Each candidate is the lowest point of its shape: the rim of a tilted cylinder end or disc
    sampled densely, the sphere's centre minus r n, a box's lowest corner among its 8."""
    model = shapes_model()
    q, v = random_state(model, rng)
    H = ld.forward_kinematics(model, q)
    table = Ground(1.0, 0.0, 0.0, height=1e3).contacts(model, 0.0, H, np.zeros((model.nbodies, 6)))[1]
    names = Ground(1.0, 0.0, 0.0).contact_names(model)
    theta = np.linspace(0.0, 2 * np.pi, 200_000, endpoint=False)
    row = 0
    for g in model.geometries:
        R = H[g.body, :3, :3] @ g.R_BG
        c = H[g.body, :3, :3] @ g.p_BG + H[g.body, :3, 3]
        r = g.size[0]
        if g.kind == "box":
            corners = [c + R @ (0.5 * g.size * np.array(s)) for s in np.ndindex(2, 2, 2) for s in [np.array(s) * 2 - 1]]
            lows = table[row:row + 8, C_POINT + 2]
            assert lows.min() == pytest.approx(min(x[2] for x in corners), abs=1e-12)
            row += 8
            continue
        centres = {"sphere": [c], "disc": [c], "capsule": [c + s * 0.5 * g.size[1] * R[:, 2] for s in (1, -1)],
                   "cylinder": [c + s * 0.5 * g.size[1] * R[:, 2] for s in (1, -1)]}[g.kind]
        for centre in centres:
            if g.kind in ("sphere", "capsule"):
                expected = centre - r * np.array([0.0, 0.0, 1.0])
            else:
                rim = centre[:, None] + r * (R[:, :1] * np.cos(theta) + R[:, 1:2] * np.sin(theta))
                expected = rim[:, np.argmin(rim[2])]
            np.testing.assert_allclose(table[row, C_POINT:C_POINT + 3], expected, rtol=0, atol=RIM_POINT_TOL * r,
                                       err_msg=names[row])
            row += 1
    assert row == len(table) == len(names)


def test_sphere_sliding_then_rolling():
    """v(t) = v₀ − μ g t and ω r = (5/2) μ g t until the slip u = v − ω r vanishes at
    T = 2 v₀ / (7 μ g); then it rolls at 5/7 v₀, having dissipated (2/7) · ½ m v₀²."""
    m, r, mu, v0, vs = 1.0, 0.1, 0.3, 2.0, 1e-3
    model = ball(m, r)
    k = 1e5
    ground = Ground(k, 2 * np.sqrt(k * m), mu, slip_velocity=vs)
    q0 = np.array([0.0, 0.0, r - m * G / k, 1.0, 0.0, 0.0, 0.0])
    v = np.zeros(6)
    v[0] = v0
    tr = ld.simulate(model, q0, v, duration=0.4, dt=1e-4, forces=[ground])
    speed = world_velocity(model, tr)[:, 0]
    slip = np.linalg.norm(tr.contacts.slip_velocity[:, 0], axis=1)
    a = 3.5 * mu * G
    T = 2 * v0 / (7 * mu * G)
    sliding = slip > 100 * vs
    np.testing.assert_allclose(slip[sliding], v0 - a * tr.t[sliding], rtol=SLIP_LINE_TOL)
    # u reaches 10 v_s at T − 10 v_s / a (up to the regularisation's 0.5 % there), one step
    t10 = tr.t[np.argmax(slip < 10 * vs)]
    assert abs(t10 - (T - 10 * vs / a)) < 0.01 * 10 * vs / a + 2e-4
    assert speed[-1] == pytest.approx(5 / 7 * v0, rel=ROLL_SPEED_TOL)
    assert tr.dissipated_energy()[-1] == pytest.approx(2 / 7 * 0.5 * m * v0**2, rel=ROLL_SPEED_TOL)
    assert np.abs(tr.energy_residual()).max() < ROLL_ENERGY_TOL
    assert np.all(np.diff(tr.dissipated_energy()) > -ROLL_ENERGY_TOL)


def box_on_slope(alpha, mu, vs=1e-4, duration=0.5):
    """A box flat on the plane z = 0 under gravity tilted by α about y: the slope runs down +x."""
    m, size, k = 1.0, np.array([0.2, 0.1, 0.05]), 2e5
    b = ld.ModelBuilder("box", base="free", gravity=(G * np.sin(alpha), 0.0, -G * np.cos(alpha)))
    b.add_base("box", mass=m, inertia=ld.model.builtin.shapes.box_inertia(m, size))
    b.add_geometry("box", "box", size=size)
    model = b.build()
    ground = Ground(k, 2 * np.sqrt(k * m / 4), mu, slip_velocity=vs)
    q0 = np.array([0.0, 0.0, 0.5 * size[2] - m * G * np.cos(alpha) / (4 * k), 1.0, 0.0, 0.0, 0.0])
    tr = ld.simulate(model, q0, np.zeros(6), duration=duration, dt=1e-4, forces=[ground])
    return model, tr


def test_box_slides_down_a_steep_slope():
    """tan α > μ: ẍ = g (sin α − μ cos α)."""
    alpha, mu = np.radians(25.0), 0.3
    model, tr = box_on_slope(alpha, mu)
    speed = world_velocity(model, tr)[:, 0]
    late = tr.t > 0.25
    acc = np.polyfit(tr.t[late], speed[late], 1)[0]
    assert acc == pytest.approx(G * (np.sin(alpha) - mu * np.cos(alpha)), rel=SLIDE_ACC_TOL)


def test_box_stays_on_a_gentle_slope():
    """tan α < μ: the box holds, creeping at the speed where the regularised friction
    μ N u / sqrt(u² + v_s²) balances m g sin α: u = v_s x / sqrt(1 − x²), x = tan α / μ."""
    alpha, mu, vs = np.radians(20.0), 0.5, 1e-3
    model, tr = box_on_slope(alpha, mu, vs)
    x = np.tan(alpha) / mu
    creep = vs * x / np.sqrt(1 - x * x)
    speed = world_velocity(model, tr)[:, 0]
    assert speed[-1] == pytest.approx(creep, rel=CREEP_TOL)
    assert tr.q[-1, 0] - tr.q[0, 0] < 1.01 * creep * tr.t[-1]


def test_hunt_crossley_restitution():
    """m δ̈ = −k δ^p (1 + c δ̇) has the first integral m (δ̇/c − ln(1 + c δ̇)/c²) + k δ^(p+1)/(p+1):
    the sphere leaves at e v_in with c v_in − ln(1 + c v_in) = −c e v_in − ln(1 − c e v_in)."""
    m, r, v_in, c = 0.5, 0.05, 1.5, 0.25
    model = ball(m, r, gravity=(0.0, 0.0, 0.0))
    ground = Ground(1e6, c, 0.0, law="hunt_crossley", exponent=1.5)
    q0 = np.array([0.0, 0.0, r + 1e-3, 1.0, 0.0, 0.0, 0.0])
    v = np.zeros(6)
    v[2] = -v_in
    tr = ld.simulate(model, q0, v, duration=0.01, dt=1e-4, forces=[ground], integrator="adaptive", rtol=1e-11,
                     atol=1e-13)
    x = c * v_in
    e = brentq(lambda e: x - np.log1p(x) + x * e + np.log1p(-x * e), 1e-9, 1.0 / x - 1e-12 if x > 1 else 1.0)
    assert not tr.contacts.in_contact[-1, 0]
    assert tr.v[-1, 2] == pytest.approx(e * v_in, rel=RESTITUTION_TOL)
    assert 0.5 < e < 0.95  # the case is one with real damping


@pytest.mark.parametrize("yaw", [0.0, 0.7])
def test_anisotropic_friction_law(yaw):
    """One capsule end pressed into the ground (N = k δ) and slipping at u in the plane: the
    friction is −N (μ_t (û·t̂) t̂ + μ_n (û·n̂) n̂), μ_t = forward / backward by the sign of û·t̂."""
    k, delta, vs = 1e4, 1e-3, 0.01
    fwd, bwd, lat = 0.1, 0.3, 0.7
    b = ld.ModelBuilder("stick", base="free")
    b.add_base("stick", mass=1.0, inertia=0.01 * np.eye(3))
    b.add_geometry("stick", "sphere", radius=0.02)
    model = b.build()
    ground = Ground(k, 0.0, AnisotropicFriction(fwd, bwd, lat), slip_velocity=vs)
    bound = bind_forces(model, ground)
    H = np.eye(4)[None].copy()
    H[0, :3, :3] = [[np.cos(yaw), -np.sin(yaw), 0], [np.sin(yaw), np.cos(yaw), 0], [0, 0, 1]]
    H[0, 2, 3] = 0.02 - delta
    t_hat = np.array([np.cos(yaw), np.sin(yaw), 0.0])
    n_hat = np.array([-np.sin(yaw), np.cos(yaw), 0.0])
    for angle in np.linspace(0, 2 * np.pi, 13):
        for speed in (0.3 * vs, 20 * vs):
            u = speed * (np.cos(angle) * t_hat + np.sin(angle) * n_hat)
            nu = np.zeros((1, 6))
            nu[0, :3] = H[0, :3, :3].T @ u
            _, table, _, _ = bound.evaluate(0.0, H, nu)
            N = k * delta
            e = u / np.sqrt(u @ u + vs**2)
            mu_t = fwd if e @ t_hat > 0 else bwd
            expected = -N * (mu_t * (e @ t_hat) * t_hat + lat * (e @ n_hat) * n_hat)
            np.testing.assert_allclose(table[0, C_FRICTION:C_FRICTION + 3], expected, rtol=0,
                                       atol=FRICTION_LAW_TOL * N)
            np.testing.assert_allclose(table[0, C_NORMAL:C_NORMAL + 3], [0, 0, N], rtol=FRICTION_LAW_TOL)
            np.testing.assert_allclose(table[0, C_SLIP:C_SLIP + 3], u, rtol=0, atol=FRICTION_LAW_TOL)


def test_no_force_off_the_ground_and_never_pulling():
    model = ball(1.0, 0.1)
    bound = bind_forces(model, Ground(1e4, 500.0, 0.5))
    H = np.eye(4)[None].copy()
    H[0, 2, 3] = 0.1005
    wrench, table, energy, _ = bound.evaluate(0.0, H, np.array([[1.0, 0, -2.0, 0, 3.0, 0]]))
    assert not wrench.any() and not table[0, C_NORMAL:C_SLIP].any() and energy == 0.0
    # in contact but leaving fast: k δ + c δ̇ < 0 gives no pull
    H[0, 2, 3] = 0.0999
    wrench, table, energy, _ = bound.evaluate(0.0, H, np.array([[0.0, 0, 1.0, 0, 0, 0]]))
    assert not wrench.any() and energy == pytest.approx(0.5 * 1e4 * 1e-4**2, rel=1e-9)


@pytest.mark.parametrize("make, message", [
    (lambda: Ground(-1.0, 0.0, 0.5), "Ground: stiffness must be a finite number > 0, found -1.0"),
    (lambda: Ground(1.0, float("nan"), 0.5), "Ground: damping must be a finite number ≥ 0, found nan"),
    (lambda: Ground(1.0, 0.0, -0.5), "Ground: friction must be a finite number ≥ 0, found -0.5"),
    (lambda: Ground(1.0, 0.0, 0.5, normal=(0, 0, 0)), "Ground: normal must be a nonzero vector"),
    (lambda: Ground(1.0, 0.0, 0.5, slip_velocity=0.0), "Ground: slip_velocity must be a finite number > 0"),
    (lambda: Ground(1.0, 0.0, 0.5, law="hertz"), "Ground: law must be one of ['linear', 'hunt_crossley'], found 'hertz'"),
    (lambda: Ground(1.0, 0.0, 0.5, height="low"), "Ground: height must be a finite number (m), found 'low'"),
    (lambda: AnisotropicFriction(0.1, -0.2, 0.3), "AnisotropicFriction: backward must be a finite number ≥ 0"),
])
def test_bad_parameters_are_named(make, message):
    with pytest.raises(ValueError) as info:
        make()
    assert message in str(info.value)


def test_model_without_geometry_is_an_error():
    b = ld.ModelBuilder("bare", base="free")
    b.add_base("core", mass=1.0, inertia=np.eye(3))
    with pytest.raises(ValueError, match="Ground: model 'bare' has no collision geometry"):
        ld.simulate(b.build(), [0, 0, 0, 1, 0, 0, 0], np.zeros(6), duration=0.1, dt=0.05, forces=[Ground(1, 0, 0)])


def test_contacts_are_saved_and_loaded(tmp_path):
    model = ball()
    tr = ld.simulate(model, [0, 0, 0.099, 1, 0, 0, 0], np.zeros(6), duration=0.01, dt=1e-3,
                     forces=[Ground(1e4, 100.0, 0.5)])
    assert tr.contacts.names == ("ball_collision_0",)
    tr.save(tmp_path / "run.npz")
    back = ld.Trajectory.load(tmp_path / "run.npz")
    assert back.contacts.names == tr.contacts.names
    for name in ("point", "normal_force", "friction_force", "slip_velocity"):
        np.testing.assert_array_equal(getattr(back.contacts, name), getattr(tr.contacts, name))
    np.testing.assert_array_equal(back.external_work, tr.external_work)


def test_forces_at_a_state_feed_locomotion_dynamics():
    """BoundForces.at(q, v) is the fext of the dynamics algorithms: the snake held on the ground
    by its weight, with a gait, gets the same base acceleration from locomotion_dynamics as the
    simulator records at that state."""
    model = ld.load("snake_ground", n_links=4)
    ground = Ground(2000.0, 5.0, AnisotropicFriction(0.1, 0.2, 0.5), slip_velocity=0.01)
    gait = ld.gaits.serpenoid(0.05 * np.arange(1, 4), 0.4, 1.0, 0.5)
    q0 = model.neutral()
    q0[2] = 0.0099
    tr = ld.simulate(model, q0, np.zeros(model.nv), duration=0.2, dt=1e-3, gait=gait, forces=[ground])
    bound = bind_forces(model, ground)
    k = 150
    fext = bound.at(tr.q[k], tr.v[k], tr.t[k])
    _, _, rdd = gait.evaluate(tr.t[k])
    res = ld.locomotion_dynamics(model, tr.q[k], tr.v[k], rdd, fext=fext)
    np.testing.assert_allclose(res.base_acc, tr.base_acc[k], rtol=0, atol=1e-10 * np.abs(tr.base_acc[k]).max())
    assert np.abs(fext).max() > 0.1
    with pytest.raises(ValueError, match=r"BoundForces.at: expected q \(10,\)"):
        bound.at(np.zeros(3), tr.v[k])
