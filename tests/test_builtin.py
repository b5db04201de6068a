"""Built-in models (locodyn.load): sizes, masses and frames against the data files' parameters
(analytic), shape inertias against quadrature and Pinocchio's formulas, and whole models
(CRBA, RNEA with gravity, frame poses) against Pinocchio models built here directly from the
same JSON parameters with Pinocchio's own API and inertia formulas."""

import json
import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import locodyn
from locodyn import ModelError
from locodyn.model import builtin
from locodyn.model.builtin import shapes

#: float64 identities (sums, products of a few terms, exact quadrature).
EXACT_TOL = 1e-12
#: agreement with Pinocchio (M(q), τ, poses), as the core's Pinocchio checks.
PIN_TOL = 1e-9
DATA_DIR = Path(builtin.__file__).parent
NAMES = ["arm7", "cat", "chaplygin_sleigh", "eel", "four_bar", "purcell", "satellite", "snake3d", "snake_ground", "snakeboard", "wheeled_snake"]


def _params(name, **overrides):
    """Parameter values straight from ``<name>.json`` (not through the loader), then overrides."""
    data = json.loads((DATA_DIR / f"{name}.json").read_text())
    values = {k: spec["value"] for k, spec in data["parameters"].items()}
    values.update(overrides)
    return values


# --- shapes ------------------------------------------------------------------------------


def _quadrature_inertia(points, weights):
    """I = Σ w (|x|² 1 − x xᵀ) about the origin, and the mass Σ w."""
    r2 = np.einsum("ki,ki->k", points, points)
    inertia = np.einsum("k,ij->ij", weights * r2, np.eye(3)) - np.einsum("k,ki,kj->ij", weights, points, points)
    return inertia, weights.sum()


def _frame_with_axis(axis, rng):
    """An orthonormal basis (3, 3) whose third column is the unit ``axis``."""
    a = axis / np.linalg.norm(axis)
    Q, _ = np.linalg.qr(np.column_stack([a, rng.normal(size=(3, 2))]))
    return np.column_stack([Q[:, 1], Q[:, 2], Q[:, 0] * np.sign(Q[:, 0] @ a)])


def test_cylinder_inertia_matches_exact_quadrature():
    rng = np.random.default_rng(1)
    for _ in range(5):
        radius, length, density = rng.uniform(0.02, 0.5), rng.uniform(0.01, 1.0), rng.uniform(100, 8000)
        axis = rng.normal(size=3)
        # ∫ ρ dV over (s, θ, z), dV = s ds dθ dz: Gauss–Legendre in s and z, trapezoid in θ,
        # exact for the integrands (polynomials of degree ≤ 3 in s and 2 in z, trig degree 2 in θ)
        gs, ws = np.polynomial.legendre.leggauss(4)
        gz, wz = np.polynomial.legendre.leggauss(3)
        s, w_s = 0.5 * radius * (gs + 1), 0.5 * radius * ws
        z, w_z = 0.5 * length * gz, 0.5 * length * wz
        theta = np.linspace(0, 2 * np.pi, 12, endpoint=False)
        S, T, Z = np.meshgrid(s, theta, z, indexing="ij")
        W = np.einsum("i,j,k->ijk", w_s * s, np.full(theta.size, 2 * np.pi / theta.size), w_z) * density
        local = np.column_stack([(S * np.cos(T)).ravel(), (S * np.sin(T)).ravel(), Z.ravel()])
        inertia, mass = _quadrature_inertia(local @ _frame_with_axis(axis, rng).T, W.ravel())
        assert mass == pytest.approx(shapes.cylinder_mass(density, radius, length), rel=EXACT_TOL)
        computed = shapes.cylinder_inertia(mass, radius, length, axis)
        np.testing.assert_allclose(computed, inertia, rtol=0, atol=EXACT_TOL * np.abs(inertia).max())


def test_eel_link_inertia_matches_exact_quadrature():
    """The solid elliptic cylinder: the circular cylinder's quadrature with y, z scaled by a, b."""
    from locodyn.model.builtin.models import elliptic_cylinder_inertia
    a, b, L, density = 0.013, 0.031, 0.07, 1100.0
    gs, ws = np.polynomial.legendre.leggauss(4)
    gx, wx = np.polynomial.legendre.leggauss(3)
    s, w_s = 0.5 * (gs + 1), 0.5 * ws
    x, w_x = 0.5 * L * gx, 0.5 * L * wx
    theta = np.linspace(0, 2 * np.pi, 12, endpoint=False)
    S, T, X = np.meshgrid(s, theta, x, indexing="ij")
    # dV = a b s ds dθ dx for (x, a s cos θ, b s sin θ)
    W = np.einsum("i,j,k->ijk", w_s * s, np.full(theta.size, 2 * np.pi / theta.size), w_x) * density * a * b
    points = np.column_stack([X.ravel(), a * (S * np.cos(T)).ravel(), b * (S * np.sin(T)).ravel()])
    inertia, mass = _quadrature_inertia(points, W.ravel())
    assert mass == pytest.approx(density * np.pi * a * b * L, rel=EXACT_TOL)
    np.testing.assert_allclose(elliptic_cylinder_inertia(mass, a, b, L), inertia, rtol=0,
                               atol=EXACT_TOL * np.abs(inertia).max())


def test_box_inertia_matches_exact_quadrature():
    rng = np.random.default_rng(2)
    size, density = rng.uniform(0.1, 2.0, 3), 2700.0
    # 2-point Gauss–Legendre per edge integrates x² exactly
    g, w = np.polynomial.legendre.leggauss(2)
    axes = [(0.5 * a * g, 0.5 * a * w) for a in size]
    X, Y, Z = np.meshgrid(*(p for p, _ in axes), indexing="ij")
    W = np.einsum("i,j,k->ijk", *(q for _, q in axes)) * density
    inertia, mass = _quadrature_inertia(np.column_stack([X.ravel(), Y.ravel(), Z.ravel()]), W.ravel())
    assert mass == pytest.approx(density * shapes.box_volume(size), rel=EXACT_TOL)
    np.testing.assert_allclose(shapes.box_inertia(mass, size), inertia, rtol=0, atol=EXACT_TOL * inertia.max())


def test_shapes_match_pinocchio_formulas_and_known_limits():
    m, r, L = 2.5, 0.2, 0.7
    np.testing.assert_allclose(shapes.cylinder_inertia(m, r, L), pin.Inertia.FromCylinder(m, r, L).inertia,
                               rtol=EXACT_TOL)
    np.testing.assert_allclose(shapes.box_inertia(m, (0.3, 0.5, 0.9)), pin.Inertia.FromBox(m, 0.3, 0.5, 0.9).inertia,
                               rtol=EXACT_TOL)
    # thin disc: m r²/2 about its axis, m r²/4 about a diameter
    np.testing.assert_allclose(shapes.disc_inertia(m, r, 0.0, (0, 1, 0)), np.diag([m * r * r / 4, m * r * r / 2,
                               m * r * r / 4]), rtol=EXACT_TOL)
    # a capsule: Pinocchio's formula; with L = 0 a ball (2/5 m r²)
    rho = m / shapes.capsule_volume(r, L)
    np.testing.assert_allclose(shapes.capsule_inertia(rho, r, L), pin.Inertia.FromCapsule(m, r, L).inertia,
                               rtol=EXACT_TOL)
    ball = shapes.capsule_inertia(m / shapes.capsule_volume(r, 0.0), r, 0.0, (1, 2, 3))
    np.testing.assert_allclose(ball, 0.4 * m * r * r * np.eye(3), rtol=0, atol=EXACT_TOL)
    # a cylinder of length √3 r is inertially a sphere: isotropic m r²/2
    np.testing.assert_allclose(shapes.cylinder_inertia(m, r, math.sqrt(3) * r, (1, 2, 3)),
                               0.5 * m * r * r * np.eye(3), rtol=0, atol=EXACT_TOL)


# --- the Pinocchio twin of each model, from the JSON parameters ---------------------------


def _rotated(inertia_z, axis):
    """A z-axis inertia rotated so that z goes to ``axis`` (Pinocchio's quaternion)."""
    R = pin.Quaternion.FromTwoVectors(np.array([0.0, 0.0, 1.0]), np.asarray(axis, float)).matrix()
    return R @ inertia_z @ R.T


def _twin_snake3d(p):
    n, L, r = p["n_links"], p["link_length"], p["link_radius"]
    m = p["density"] * math.pi * r * r * L
    inertia = pin.Inertia(m, np.array([-L / 2, 0, 0]), _rotated(pin.Inertia.FromCylinder(m, r, L).inertia, (1, 0, 0)))
    keys = ["link_0"] + [f"joint_{k}" for k in range(1, n)]
    bodies = [("link_0", None, None, (0, 0, 0), inertia)]
    bodies += [(keys[k], keys[k - 1], p["joint_axes"][(k - 1) % len(p["joint_axes"])], (-L, 0, 0), inertia)
               for k in range(1, n)]
    return bodies, [("head", keys[0], (0, 0, 0)), ("tail", keys[-1], (-L, 0, 0))], "free"


def _twin_snake_ground(p):
    n, L, r = p["n_links"], p["link_length"], p["link_radius"]
    # Pinocchio's capsule: a cylinder of height L − 2r and two half balls of radius r
    m = p["density"] * (math.pi * r * r * (L - 2 * r) + 4 / 3 * math.pi * r**3)
    I_rot = _rotated(pin.Inertia.FromCapsule(m, r, L - 2 * r).inertia, (1, 0, 0))
    inertia = pin.Inertia(m, np.array([-L / 2, 0, 0]), I_rot)
    keys = ["link_0"] + [f"joint_{k}" for k in range(1, n)]
    bodies = [("link_0", None, None, (0, 0, 0), inertia)]
    bodies += [(keys[k], keys[k - 1], (0, 0, 1), (-L, 0, 0), inertia) for k in range(1, n)]
    return bodies, [("head", keys[0], (0, 0, 0)), ("tail", keys[-1], (-L, 0, 0))], "free"


def _twin_eel(p):
    n, L, a, b = p["n_links"], p["link_length"], p["half_width"], p["half_height"]
    # the solid elliptic cylinder along x, semi-axes a (y) and b (z): ∫ y² dm = m a²/4, ∫ z² dm = m b²/4
    m = p["density"] * math.pi * a * b * L
    I_c = m * np.diag([a * a / 4 + b * b / 4, L * L / 12 + b * b / 4, L * L / 12 + a * a / 4])
    inertia = pin.Inertia(m, np.array([-L / 2, 0, 0]), I_c)
    keys = ["link_0"] + [f"joint_{k}" for k in range(1, n)]
    bodies = [("link_0", None, None, (0, 0, 0), inertia)]
    bodies += [(keys[k], keys[k - 1], (0, 0, 1), (-L, 0, 0), inertia) for k in range(1, n)]
    return bodies, [("head", keys[0], (0, 0, 0)), ("tail", keys[-1], (-L, 0, 0))], "planar" if p["planar"] else "free"


def _twin(name, p):
    """(bodies, frames, base): bodies are (joint name, parent's joint name, axis or None for the
    base, joint position xyz in the parent, pin.Inertia); frames are (name, joint name, xyz)."""
    if name == "snake3d":
        return _twin_snake3d(p)
    if name == "snake_ground":
        return _twin_snake_ground(p)
    if name == "eel":
        return _twin_eel(p)
    if name == "arm7":
        Ls, ms, rs = p["segment_lengths"], p["link_masses"], p["link_radii"]
        inertias = [pin.Inertia(ms[i], np.array([0, 0, Ls[i] / 2]),
                                pin.Inertia.FromCylinder(ms[i], rs[i], Ls[i]).inertia) for i in range(8)]
        bodies = [("link_0", None, None, (0, 0, 0), inertias[0])]
        bodies += [(f"joint_{i}", "link_0" if i == 1 else f"joint_{i - 1}", p["joint_axes"][i - 1], (0, 0, Ls[i - 1]),
                    inertias[i]) for i in range(1, 8)]
        frames, base = [("tool", "joint_7", (0, 0, Ls[7]))], "fixed"
    elif name == "cat":
        L, r, m = p["half_length"], p["half_radius"], p["half_mass"]
        I_rot = _rotated(pin.Inertia.FromCylinder(m, r, L).inertia, (1, 0, 0))
        front, rear = pin.Inertia(m, np.array([L / 2, 0, 0]), I_rot), pin.Inertia(m, np.array([-L / 2, 0, 0]), I_rot)
        bodies = [("front", None, None, (0, 0, 0), front)]
        if p["waist_dofs"] == 2:
            bodies += [("bend", "front", p["waist_axes"][0], (0, 0, 0), pin.Inertia.Zero()),
                       ("turn", "bend", p["waist_axes"][1], (0, 0, 0), rear)]
        else:
            bodies += [("bend", "front", p["waist_axes"][0], (0, 0, 0), rear)]
        frames, base = [("head", "front", (L, 0, 0)), ("tail", bodies[-1][0], (-L, 0, 0))], "free"
    elif name == "purcell":
        L, r = p["link_length"], p["link_radius"]
        m = p["density"] * math.pi * r * r * L
        I_rot = _rotated(pin.Inertia.FromCylinder(m, r, L).inertia, (1, 0, 0))
        bodies = [("middle", None, None, (0, 0, 0), pin.Inertia(m, np.zeros(3), I_rot)),
                  ("front", "middle", (0, 0, 1), (L / 2, 0, 0), pin.Inertia(m, np.array([L / 2, 0, 0]), I_rot)),
                  ("rear", "middle", (0, 0, 1), (-L / 2, 0, 0), pin.Inertia(m, np.array([-L / 2, 0, 0]), I_rot))]
        frames, base = [("head", "front", (L, 0, 0)), ("tail", "rear", (-L, 0, 0))], "planar"
    else:  # satellite
        a, b, c = p["hub_size"]
        m, r, h = p["rotor_mass"], p["rotor_radius"], p["rotor_thickness"]
        bodies = [("hub", None, None, (0, 0, 0), pin.Inertia.FromBox(p["hub_mass"], a, b, c))]
        for rotor, xyz, axis in zip(("rotor_x", "rotor_y", "rotor_z"), p["rotor_positions"], p["rotor_axes"]):
            disc = pin.Inertia(m, np.zeros(3), _rotated(pin.Inertia.FromCylinder(m, r, h).inertia, axis))
            bodies.append((rotor, "hub", axis, xyz, disc))
        frames, base = [], "free"
    return bodies, frames, base


def _pin_model(name, p):
    bodies, frames, base = _twin(name, p)
    pm = pin.Model()
    pm.gravity = pin.Motion(np.concatenate([np.asarray(p["gravity"], float), np.zeros(3)]))
    ids = {}
    for joint, parent, axis, xyz, inertia in bodies:
        if parent is None:
            flyer = {"free": pin.JointModelFreeFlyer, "planar": pin.JointModelPlanar}.get(base)
            jid = pm.addJoint(0, flyer(), pin.SE3.Identity(), "base") if flyer else 0
        else:
            jid = pm.addJoint(ids[parent], pin.JointModelRevoluteUnaligned(np.asarray(axis, float)),
                              pin.SE3(np.eye(3), np.asarray(xyz, float)), joint)
        pm.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
        ids[joint] = jid
    for frame, joint, xyz in frames:
        pm.addFrame(pin.Frame(frame, ids[joint], pin.SE3(np.eye(3), np.asarray(xyz, float)), pin.FrameType.OP_FRAME))
    return pm


def _to_pin(model, pm, q):
    """locodyn q → Pinocchio q (quaternion w x y z → x y z w, joints by name); and the map of
    Pinocchio's v indices for locodyn's v."""
    qp, perm = np.zeros(pm.nq), np.zeros(model.nv, dtype=int)
    if model.base == "free":
        qp[:3], qp[3:6], qp[6] = q[:3], q[4:7], q[3]
        perm[:6] = np.arange(6)
    elif model.base == "planar":  # Pinocchio's planar q = (x, y, cos θ, sin θ), v = (vx, vy, ω) in the body
        qp[:4] = q[0], q[1], math.cos(q[2]), math.sin(q[2])
        perm[:3] = np.arange(3)
    for k, joint in enumerate(model.joint_names):
        jp = pm.joints[pm.getJointId(joint)]  # the twin names its joints as locodyn does
        qp[jp.idx_q] = q[model.idx_q[k + 1]]
        perm[model.idx_v[k + 1]] = jp.idx_v
    return qp, perm


CASES = [
    ("snake3d", {}),
    ("snake3d", {"n_links": 6, "link_length": 0.15, "density": 500.0,
                 "joint_axes": [[0, 0, 1], [0, 1, 0], [1, 0, 0]], "gravity": [0.3, -1.0, -9.81]}),
    ("arm7", {}),
    ("arm7", {"link_radii": [0.2, 0.1, 0.05, 0.05, 0.04, 0.04, 0.03, 0.02], "gravity": [0.0, 2.0, -9.81]}),
    ("cat", {}),
    ("cat", {"waist_dofs": 1, "half_length": 0.3, "waist_axes": [[0, 0, 1], [0, 1, 0]]}),
    ("snake_ground", {}),
    ("snake_ground", {"n_links": 4, "link_length": 0.2, "link_radius": 0.05, "gravity": [0.0, 1.0, -9.81]}),
    ("eel", {}),
    ("eel", {"planar": 1, "n_links": 5, "half_width": 0.03, "half_height": 0.01, "density": 800.0,
             "gravity": [0.5, -1.0, -9.81]}),
    ("purcell", {}),
    ("purcell", {"link_length": 0.3, "link_radius": 0.02, "density": 50.0, "gravity": [0.5, -1.0, -9.81]}),
    ("satellite", {}),
    ("satellite", {"rotor_thickness": 0.0, "rotor_axes": [[1, 1, 0], [0, 1, 1], [1, 0, 1]], "gravity": [0, 0, 0]}),
]


@pytest.mark.parametrize("name,overrides", CASES, ids=[f"{n}-{i}" for i, (n, _) in enumerate(CASES)])
def test_matches_pinocchio_twin(name, overrides):
    model = locodyn.load(name, **overrides)
    p = _params(name, **overrides)
    for key in ("joint_axes", "waist_axes", "rotor_axes"):  # documented as normalised
        if key in p:
            p[key] = [np.asarray(a, float) / np.linalg.norm(a) for a in p[key]]
    pm = _pin_model(name, p)
    pd = pm.createData()
    # Pinocchio's planar joint holds θ as (cos θ, sin θ): one more q entry
    assert (model.nq + (model.base == "planar"), model.nv) == (pm.nq, pm.nv)
    # the named frames beyond the bodies' own are the twin's operational frames
    extra_frames = [f for f in model.frame_names if f not in model.body_names]
    assert extra_frames == [f.name for f in pm.frames if f.type == pin.FrameType.OP_FRAME]
    rng = np.random.default_rng(7)
    for _ in range(3):
        q = model.random_configuration(rng)
        v, a = rng.normal(size=model.nv), rng.normal(size=model.nv)
        qp, perm = _to_pin(model, pm, q)
        # M(q): Pinocchio fills the upper triangle only
        Mp = pin.crba(pm, pd, qp)
        Mp = np.triu(Mp) + np.triu(Mp, 1).T
        M = locodyn.crba(model, q)
        np.testing.assert_allclose(M, Mp[np.ix_(perm, perm)], rtol=0, atol=PIN_TOL * max(1.0, np.abs(Mp).max()))
        # τ = M a + C v + g (gravity from the data file or the override)
        vp, ap = np.zeros(pm.nv), np.zeros(pm.nv)
        vp[perm], ap[perm] = v, a
        tau_p = pin.rnea(pm, pd, qp, vp, ap)[perm]
        np.testing.assert_allclose(locodyn.rnea(model, q, v, a), tau_p, rtol=0,
                                   atol=PIN_TOL * max(1.0, np.abs(tau_p).max()))
        pin.framesForwardKinematics(pm, pd, qp)
        for frame in extra_frames:
            np.testing.assert_allclose(locodyn.frame_pose(model, q, frame), pd.oMf[pm.getFrameId(frame)].homogeneous,
                                       rtol=0, atol=PIN_TOL)


# --- sizes, masses, frames from the data files (analytic) ---------------------------------


@pytest.mark.parametrize("n", [1, 2, 10, 30])
def test_snake_sizes_mass_and_tail(n):
    model = locodyn.load("snake3d", n_links=n)
    p = _params("snake3d")
    assert (model.nq, model.nv, model.nbodies) == (7 + n - 1, 6 + n - 1, n)
    L, r = p["link_length"], p["link_radius"]
    assert model.total_mass == pytest.approx(n * p["density"] * math.pi * r * r * L, rel=EXACT_TOL)
    q0 = model.neutral()
    np.testing.assert_allclose(locodyn.frame_pose(model, q0, "tail")[:3, 3], [-n * L, 0, 0], atol=EXACT_TOL)
    np.testing.assert_allclose(locodyn.center_of_mass(model, q0), [-n * L / 2, 0, 0], atol=EXACT_TOL)
    # joints alternate yaw (z) and pitch (y)
    for k in range(1, n):
        np.testing.assert_array_equal(model.axes[k], [0, 0, 1] if k % 2 else [0, 1, 0])


def test_arm7_sizes_mass_and_flange():
    model = locodyn.load("arm7")
    p = _params("arm7")
    assert (model.nq, model.nv, model.base) == (7, 7, "fixed")
    assert model.total_mass == pytest.approx(sum(p["link_masses"]), rel=EXACT_TOL)
    assert model.total_mass == pytest.approx(30.61, rel=EXACT_TOL)  # Drake's iiwa14 masses
    tool = locodyn.frame_pose(model, model.neutral(), "tool")
    np.testing.assert_allclose(tool[:3, 3], [0, 0, sum(p["segment_lengths"])], atol=EXACT_TOL)
    assert sum(p["segment_lengths"]) == pytest.approx(1.306, abs=EXACT_TOL)  # iiwa 14 R820 to the flange
    # joint limits as in the data file
    np.testing.assert_allclose(model.q_upper, p["joint_limits"], rtol=0, atol=0)


@pytest.mark.parametrize("dofs", [1, 2])
def test_cat_sizes_mass_and_symmetry(dofs):
    model = locodyn.load("cat", waist_dofs=dofs)
    p = _params("cat")
    L = p["half_length"]
    assert (model.nq, model.nv) == (7 + dofs, 6 + dofs)
    assert model.total_mass == pytest.approx(2 * p["half_mass"], rel=EXACT_TOL)
    q0 = model.neutral()
    np.testing.assert_allclose(locodyn.center_of_mass(model, q0), 0.0, atol=EXACT_TOL)  # waist at the CoM
    np.testing.assert_allclose(locodyn.frame_pose(model, q0, "head")[:3, 3], [L, 0, 0], atol=EXACT_TOL)
    np.testing.assert_allclose(locodyn.frame_pose(model, q0, "tail")[:3, 3], [-L, 0, 0], atol=EXACT_TOL)


def test_satellite_sizes_mass_and_com():
    model = locodyn.load("satellite")
    p = _params("satellite")
    assert (model.nq, model.nv) == (10, 9)
    total = p["hub_mass"] + 3 * p["rotor_mass"]
    assert model.total_mass == pytest.approx(total, rel=EXACT_TOL)
    com = p["rotor_mass"] * np.sum(p["rotor_positions"], axis=0) / total
    np.testing.assert_allclose(locodyn.center_of_mass(model, model.neutral()), com, atol=EXACT_TOL)
    assert np.linalg.norm(com) > 1e-3  # rotors off-centre: the system CoM is not the hub's
    # the locked rotational inertia about the hub centre has products of inertia
    M0 = locodyn.crba(model, model.neutral())
    assert np.abs(M0[3:6, 3:6] - np.diag(np.diag(M0[3:6, 3:6]))).max() > 1e-3
    # spinning the rotors leaves the locked inertia unchanged (axisymmetric discs)
    q = model.neutral()
    q[7:] = (0.4, -1.3, 2.9)
    np.testing.assert_allclose(locodyn.crba(model, q)[:6, :6], M0[:6, :6], rtol=0, atol=EXACT_TOL * np.abs(M0).max())


# --- geometry: the solids of the data files, placed as documented ---------------------------


def _axis_ends(g):
    """The two end points (2, 3) of a cylinder's axis in its body frame (sorted)."""
    half = 0.5 * g.length * g.R_BG[:, 2]
    return np.array(sorted([tuple(g.p_BG - half), tuple(g.p_BG + half)]))


def _is_the_solid_of_the_inertia(model, g):
    """The body's CoM is the cylinder's centre and its inertia that of a solid cylinder of the
    geometry's radius and length about the geometry's axis (formula checked by quadrature above)."""
    b = g.body
    np.testing.assert_allclose(model.coms[b], g.p_BG, rtol=0, atol=EXACT_TOL)
    expected = shapes.cylinder_inertia(model.masses[b], g.radius, g.length, g.R_BG[:, 2])
    np.testing.assert_allclose(model.inertias[b], expected, rtol=0, atol=EXACT_TOL * np.abs(expected).max())


def _check_flat_arrays(model):
    from locodyn.model import geometry
    for k, g in enumerate(model.geometries):
        assert model.geom_bodies[k] == g.body and model.geom_kinds[k] == geometry.KINDS[g.kind]
        assert model.geom_roles[k] == geometry.COLLISION and g.role == "collision"
        np.testing.assert_array_equal(model.geom_rotations[k], g.R_BG)
        np.testing.assert_array_equal(model.geom_translations[k], g.p_BG)
        np.testing.assert_array_equal(model.geom_sizes[k], g.size)
        np.testing.assert_allclose(g.R_BG.T @ g.R_BG, np.eye(3), rtol=0, atol=EXACT_TOL)


@pytest.mark.parametrize("planar", [0, 1])
def test_eel_sizes_frames_and_section_geometry(planar):
    """N links of mass ρ π a b L; the tail tip at (−N L, 0, 0) with the link's axes; each link's
    collision cylinder spans x ∈ [−L, 0], has radius max(a, b) and its frame's x, y along the
    link's y, z (the section's axes); no added mass unless fluid_density > 0."""
    n, L, a, b = 7, 0.04, 0.012, 0.025
    model = locodyn.load("eel", n_links=n, link_length=L, half_width=a, half_height=b, planar=planar)
    p = _params("eel")
    nb = 3 if planar else 6
    assert model.base == ("planar" if planar else "free")
    assert (model.nv, model.nbodies) == (nb + n - 1, n)
    assert model.total_mass == pytest.approx(n * p["density"] * math.pi * a * b * L, rel=EXACT_TOL)
    tail = locodyn.frame_pose(model, model.neutral(), "tail")
    np.testing.assert_allclose(tail, np.block([[np.eye(3), np.array([[-n * L], [0], [0]])], [np.zeros((1, 3)), 1]]),
                               rtol=0, atol=EXACT_TOL)
    for g in model.geometries:
        assert (g.kind, g.role) == ("cylinder", "collision") and g.size[0] == max(a, b) and g.size[1] == L
        np.testing.assert_array_equal(g.R_BG, [[0, 0, 1], [1, 0, 0], [0, 1, 0]])
        np.testing.assert_allclose(g.p_BG, [-L / 2, 0, 0], rtol=0, atol=EXACT_TOL)
    assert not np.any(model.added_inertias)
    assert np.all(locodyn.load("eel", fluid_density=1000.0).added_inertias[:, 1, 1] > 0.0)


def test_snake_ground_capsules_touch_at_the_joints():
    """Each capsule spans x ∈ [−L, 0] of its link (its half balls end at the joints), carries
    the link's mass and inertia, and lies on z = 0 with the base at height r."""
    model = locodyn.load("snake_ground", n_links=5, link_length=0.1, link_radius=0.02)
    assert [g.kind for g in model.geometries] == ["capsule"] * 5
    for g in model.geometries:
        ends = sorted((g.p_BG + s * (0.5 * g.length + g.radius) * g.R_BG[:, 2])[0] for s in (-1, 1))
        np.testing.assert_allclose(ends, [-0.1, 0.0], rtol=0, atol=EXACT_TOL)
        rho = 1000.0
        np.testing.assert_allclose(model.inertias[g.body], shapes.capsule_inertia(rho, 0.02, 0.06, (1, 0, 0)),
                                   rtol=EXACT_TOL)
        assert model.masses[g.body] == pytest.approx(rho * shapes.capsule_volume(0.02, 0.06), rel=EXACT_TOL)
    with pytest.raises(locodyn.ModelError, match="link_length .* must exceed"):
        locodyn.load("snake_ground", link_length=0.01, link_radius=0.01)


@pytest.mark.parametrize("overrides", [{}, {"n_links": 3, "link_length": 0.25, "link_radius": 0.05}])
def test_snake_geometry_spans_each_link(overrides):
    model = locodyn.load("snake3d", **overrides)
    p = _params("snake3d", **overrides)
    L, r = p["link_length"], p["link_radius"]
    assert [g.body for g in model.geometries] == list(range(p["n_links"]))
    for g in model.geometries:
        assert (g.kind, g.radius, g.length) == ("cylinder", r, L)
        np.testing.assert_allclose(_axis_ends(g), [[-L, 0, 0], [0, 0, 0]], rtol=0, atol=EXACT_TOL)  # x ∈ [−L, 0]
        assert model.masses[g.body] == pytest.approx(p["density"] * math.pi * r * r * L, rel=EXACT_TOL)
        _is_the_solid_of_the_inertia(model, g)
    _check_flat_arrays(model)


def test_arm7_geometry_stacks_to_the_flange():
    model = locodyn.load("arm7")
    p = _params("arm7")
    assert [g.body for g in model.geometries] == list(range(8))
    for i, g in enumerate(model.geometries):
        assert (g.kind, g.radius, g.length) == ("cylinder", p["link_radii"][i], p["segment_lengths"][i])
        np.testing.assert_allclose(_axis_ends(g), [[0, 0, 0], [0, 0, p["segment_lengths"][i]]], rtol=0, atol=EXACT_TOL)
        _is_the_solid_of_the_inertia(model, g)
    # the top of the last cylinder is the flange frame 'tool'
    top = _axis_ends(model.geometries[7])[1]
    np.testing.assert_allclose(top, model.frame_translations[model.frame_index("tool")], rtol=0, atol=EXACT_TOL)
    _check_flat_arrays(model)


@pytest.mark.parametrize("dofs", [1, 2])
def test_cat_geometry_halves(dofs):
    model = locodyn.load("cat", waist_dofs=dofs)
    p = _params("cat")
    L, r = p["half_length"], p["half_radius"]
    front, rear = model.geometries
    assert (model.body_names[front.body], model.body_names[rear.body]) == ("front", "rear")  # the spine has none
    for g, span in ((front, [[0, 0, 0], [L, 0, 0]]), (rear, [[-L, 0, 0], [0, 0, 0]])):
        assert (g.kind, g.radius, g.length) == ("cylinder", r, L)
        np.testing.assert_allclose(_axis_ends(g), span, rtol=0, atol=EXACT_TOL)
        _is_the_solid_of_the_inertia(model, g)
    _check_flat_arrays(model)


@pytest.mark.parametrize("overrides", [{}, {"rotor_thickness": 0.0, "rotor_axes": [[1, 1, 0], [0, 1, 1], [1, 0, 1]]}])
def test_satellite_geometry(overrides):
    model = locodyn.load("satellite", **overrides)
    p = _params("satellite", **overrides)
    hub, *rotors = model.geometries
    assert hub.kind == "box" and hub.body == 0
    np.testing.assert_array_equal(hub.size, p["hub_size"])
    np.testing.assert_array_equal(hub.p_BG, 0.0)
    np.testing.assert_array_equal(hub.R_BG, np.eye(3))
    for name, axis, g in zip(("rotor_x", "rotor_y", "rotor_z"), p["rotor_axes"], rotors):
        assert model.body_names[g.body] == name and g.radius == p["rotor_radius"]
        if p["rotor_thickness"] > 0:
            assert g.kind == "cylinder" and g.length == p["rotor_thickness"]
            _is_the_solid_of_the_inertia(model, g)
        else:
            assert g.kind == "disc"
        np.testing.assert_allclose(g.R_BG[:, 2], np.asarray(axis) / np.linalg.norm(axis), rtol=0, atol=EXACT_TOL)
        np.testing.assert_array_equal(g.p_BG, 0.0)  # centred on the rotor frame
    _check_flat_arrays(model)


# --- loading, overrides, errors, documentation --------------------------------------------


def test_available_and_default_gravity():
    assert locodyn.available_models() == NAMES
    for name in NAMES:
        np.testing.assert_array_equal(locodyn.load(name).gravity, [0, 0, -9.81])
        model = locodyn.load(name, gravity=(0, 0, 0))
        np.testing.assert_array_equal(locodyn.generalized_gravity(model, model.neutral()), 0.0)


@pytest.mark.parametrize("call,words", [
    (lambda: locodyn.load("snek"), ["snek", "snake3d", "arm7", "cat", "satellite"]),
    (lambda: locodyn.load("snake3d", nlinks=3), ["nlinks", "n_links", "link_radius"]),
    (lambda: locodyn.load("snake3d", n_links=0), ["n_links", "≥ 1"]),
    (lambda: locodyn.load("snake3d", n_links=2.5), ["n_links", "integer"]),
    (lambda: locodyn.load("snake3d", n_links=True), ["n_links", "integer"]),
    (lambda: locodyn.load("snake3d", link_radius=-0.1), ["link_radius", "> 0"]),
    (lambda: locodyn.load("snake3d", density=float("nan")), ["density", "finite"]),
    (lambda: locodyn.load("snake3d", joint_axes=[[0, 0, 0]]), ["joint_axes[0]", "non-zero"]),
    (lambda: locodyn.load("cat", waist_dofs=3), ["waist_dofs", "[1, 2]"]),
    (lambda: locodyn.load("cat", gravity=(0, -9.81)), ["gravity", "3 numbers"]),
    (lambda: locodyn.load("arm7", link_masses=[1.0] * 7), ["link_masses", "8"]),
    (lambda: locodyn.load("arm7", link_masses=[1.0] * 7 + [-1.0]), ["link_masses[7]", "> 0"]),
    (lambda: locodyn.load("satellite", rotor_positions="centre"), ["rotor_positions", "3-vectors"]),
])
def test_bad_names_and_parameters_raise_model_error(call, words):
    with pytest.raises(ModelError) as info:
        call()
    for word in words:
        assert word in str(info.value)


def test_overrides_take_effect():
    model = locodyn.load("snake3d", n_links=4, link_length=0.5, gravity=(0, 0, -1.62))
    assert model.nbodies == 4 and model.nv == 9
    np.testing.assert_array_equal(model.gravity, [0, 0, -1.62])
    np.testing.assert_allclose(locodyn.frame_pose(model, model.neutral(), "tail")[:3, 3], [-2.0, 0, 0], atol=EXACT_TOL)
    # numpy scalars and arrays are accepted as values
    assert locodyn.load("snake3d", n_links=np.int64(3)).nbodies == 3
    assert locodyn.load("satellite", hub_mass=np.float64(50.0)).total_mass == pytest.approx(65.0, rel=EXACT_TOL)


@pytest.mark.parametrize("name", NAMES)
def test_data_file_documents_every_parameter(name):
    data = json.loads((DATA_DIR / f"{name}.json").read_text())
    assert data["name"] == name and len(data["description"]) > 100
    assert data["parameters"]
    for key, spec in data["parameters"].items():
        assert spec["doc"].strip() and spec["units"].strip(), key
        if key != "gravity":
            assert key in builtin.__doc__, f"{key} is not documented in locodyn.model.builtin"
    assert f'"{name}"' in builtin.__doc__
