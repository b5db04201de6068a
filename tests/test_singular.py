"""Forward dynamics of a model with a moving subtree without inertia: a ModelWarning naming the
joint at load time when it is singular at every configuration, and one SingularModelError naming
the joint and the reason from aba, locomotion_dynamics and simulate (never a bare
ZeroDivisionError from a kernel).

The oracle of "singular": Pinocchio's mass matrix of the same URDF has a null vector there (and
only there), along the joints named."""

import re
import warnings

import numpy as np
import pytest

import locodyn as ld
from locodyn import ModelWarning, SingularModelError
from locodyn.algorithms.singular import singular_joints
from random_urdf import random_urdf

#: M(q) is singular: its smallest eigenvalue at most this times its largest (rounding of the
#: kernels' sums, 1e-16 relative, lifted by the condition of the regular part).
SINGULAR_M_TOL = 1e-10
#: ... and regular: its smallest eigenvalue above this times its largest.
REGULAR_M_TOL = 1e-7
#: float64 identities, relative to the values.
EXACT_TOL = 1e-12
LIMIT = '<limit lower="-1" upper="1" effort="1" velocity="1"/>'


def _quiet_build(builder):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        model = builder.build()
    return model, [str(w.message) for w in caught if issubclass(w.category, ModelWarning)]


def _arm(base="fixed", ghost=True, gravity=(0.0, 0.0, -9.81)):
    """A pendulum arm with a massless, inertia-less 'ghost' link on a revolute joint at its tip."""
    b = ld.ModelBuilder("ghostly", base=base, gravity=gravity)
    b.add_base("support", mass=2.0, inertia=np.diag([0.1, 0.2, 0.25]))
    b.add_body("arm", parent="support", joint_name="shoulder", axis=(0, 1, 0), xyz=(0, 0, -0.1), mass=1.0,
               com=(0, 0, -0.2), inertia=np.eye(3) * 0.01)
    if ghost:
        b.add_body("ghost", parent="arm", joint_name="wrist", axis=(1, 0, 0), xyz=(0, 0, -0.4), mass=0.0)
    return _quiet_build(b)


# --- at load time ---------------------------------------------------------------------------


def test_always_singular_joints_warn_at_load_time():
    model, caught = _arm()
    assert len(caught) == 1
    for fragment in ("model 'ghostly'", "joint 'wrist'", "['ghost']", "no mass and no inertia", "singular"):
        assert fragment in caught[0], (fragment, caught[0])

    # a massless body with an inertia behind a prismatic joint: a translation moves mass only
    b = ld.ModelBuilder("slider", base="fixed")
    b.add_base("rail", mass=1.0, inertia=np.eye(3) * 0.1)
    with pytest.warns(ld.ModelWarning, match="body 'carriage': massless .* kept as a pure rotational inertia"):
        b.add_body("carriage", parent="rail", joint="prismatic", axis=(1, 0, 0), mass=0.0,
                   inertia=np.eye(3) * 1e-4)
    _, caught = _quiet_build(b)
    assert any("joint 'carriage'" in c and "no mass" in c for c in caught), caught

    # a point mass on the axis of a leaf revolute joint
    b = ld.ModelBuilder("bead", base="fixed")
    b.add_base("rod", mass=1.0, inertia=np.eye(3) * 0.1)
    b.add_body("bead", parent="rod", axis=(0, 0, 1), xyz=(0.1, 0.2, 0.0), mass=0.5, com=(0, 0, 0.3))
    _, caught = _quiet_build(b)
    assert len(caught) == 1 and "joint 'bead'" in caught[0] and "about the joint axis" in caught[0], caught

    # a free base that carries no mass at all
    b = ld.ModelBuilder("void", base="free")
    b.add_base("nothing", mass=0.0)
    _, caught = _quiet_build(b)
    assert len(caught) == 1 and "the free base" in caught[0], caught


def test_regular_models_do_not_warn():
    _, caught = _arm(ghost=False)
    assert caught == []
    with warnings.catch_warnings():
        warnings.simplefilter("error", ModelWarning)
        ld.load("cat")  # a massless 'spine' between two joints: it carries the rear half


def test_urdf_warning_names_the_file_and_the_joint(tmp_path):
    path = tmp_path / "ghost.urdf"
    path.write_text(_ghost_urdf())
    with pytest.warns(ModelWarning) as record:
        ld.load_urdf(path, base="fixed")
    messages = [str(w.message) for w in record]
    assert len(messages) == 1 and messages[0].startswith(f"{path}: joint 'wrist'"), messages


# --- the error of the algorithms -------------------------------------------------------------


def _ghost_urdf():
    return ('<robot name="ghostly">'
            '<link name="support"><inertial><mass value="2"/>'
            '<inertia ixx="0.1" iyy="0.2" izz="0.25" ixy="0" ixz="0" iyz="0"/></inertial></link>'
            '<link name="arm"><inertial><origin xyz="0 0 -0.2"/><mass value="1"/>'
            '<inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>'
            '<link name="ghost"/>'
            f'<joint name="shoulder" type="revolute"><parent link="support"/><child link="arm"/>'
            f'<origin xyz="0 0 -0.1"/><axis xyz="0 1 0"/>{LIMIT}</joint>'
            f'<joint name="wrist" type="revolute"><parent link="arm"/><child link="ghost"/>'
            f'<origin xyz="0 0 -0.4"/><axis xyz="1 0 0"/>{LIMIT}</joint></robot>')


def _assert_names_wrist(err, function):
    message = str(err.value)
    for fragment in (f"{function}:", "model 'ghostly'", "joint 'wrist' (revolute)", "['ghost']", "no inertia"):
        assert fragment in message, (fragment, message)
    assert isinstance(err.value, ValueError)


@pytest.mark.parametrize("base", ["fixed", "free"])
def test_aba_names_the_joint(base, rng):
    model, _ = _arm(base)
    q = model.random_configuration(rng)
    v, tau = rng.normal(size=model.nv), rng.normal(size=model.nv)
    with pytest.raises(SingularModelError) as err:  # the single-state fast path
        ld.aba(model, q, v, tau)
    _assert_names_wrist(err, "aba")
    with pytest.raises(SingularModelError) as err:  # with external wrenches
        ld.aba(model, q, v, tau, fext=np.zeros((model.nbodies, 6)))
    _assert_names_wrist(err, "aba")
    Q = np.stack([model.random_configuration(rng) for _ in range(5)])
    with pytest.raises(SingularModelError, match="at state 0 of the batch") as err:  # the parallel batch
        ld.aba(model, Q, np.zeros((5, model.nv)), np.zeros((5, model.nv)))
    _assert_names_wrist(err, "aba")


def test_locomotion_dynamics_names_a_passive_joint_and_computes_an_imposed_one(rng):
    model, _ = _arm("free", gravity=(0, 0, 0))
    q, v = model.random_configuration(rng), rng.normal(size=model.nv)
    qdd = rng.normal(size=model.nv - 6)
    with pytest.raises(SingularModelError) as err:
        ld.locomotion_dynamics(model, q, v, qdd, passive=["wrist"])
    _assert_names_wrist(err, "locomotion_dynamics")
    # imposed, the ghost is carried: it needs no torque and changes nothing (it has no inertia),
    # so the base moves as that of the same arm without it
    res = ld.locomotion_dynamics(model, q, v, qdd)
    assert res.tau[1] == 0.0
    bare, _ = _arm("free", ghost=False, gravity=(0, 0, 0))
    ref = ld.locomotion_dynamics(bare, q[:-1], v[:-1], qdd[:-1])
    np.testing.assert_allclose(res.base_acc, ref.base_acc, rtol=0, atol=EXACT_TOL * np.abs(ref.base_acc).max())
    np.testing.assert_allclose(res.tau[0], ref.tau[0], rtol=EXACT_TOL)


def test_simulate_names_the_joint_on_both_paths():
    model, _ = _arm("free", gravity=(0, 0, 0))
    q0, v0 = model.neutral(), np.zeros(model.nv)
    for kw in ({}, {"tau": lambda t, q, v: np.zeros(2)}):  # compiled rollout, Python loop
        with pytest.raises(SingularModelError, match="at q0") as err:
            ld.simulate(model, q0, v0, duration=0.01, dt=1e-3, **kw)
        _assert_names_wrist(err, "simulate")
    # the ghost driven by a gait is carried, and the rollout runs
    gait = ld.gaits.sinusoid([0.2], 1.0, [0.0])
    traj = ld.simulate(model, q0, v0, duration=0.01, dt=1e-3, gait=gait, imposed=["wrist"])
    assert np.all(np.isfinite(traj.q))


def test_simulate_leaves_a_callables_own_zero_division_alone():
    model, _ = _arm("free", ghost=False, gravity=(0, 0, 0))

    def broken(t, q, v):
        raise ZeroDivisionError("the user's own")

    with pytest.raises(ZeroDivisionError, match="the user's own"):
        ld.simulate(model, model.neutral(), np.zeros(model.nv), duration=0.01, dt=1e-3, tau=broken)


# --- the diagnosis against Pinocchio's mass matrix -------------------------------------------


def _pinocchio_M(xml, model, q):
    pin = pytest.importorskip("pinocchio")
    pm = pin.buildModelFromXML(xml, pin.JointModelFreeFlyer()) if model.base == "free" else pin.buildModelFromXML(xml)
    pd = pm.createData()
    q_pin = np.concatenate([q[:3], q[4:7], q[3:4], q[7:]]) if model.base == "free" else q
    M = pin.crba(pm, pd, q_pin)
    M = np.triu(M) + np.triu(M, 1).T
    # locodyn's joint order is the URDF's depth-first order, Pinocchio's too: map by name
    order = list(range(model.nv_base)) + [pm.joints[pm.getJointId(n)].idx_v for n in model.joint_names]
    return M[np.ix_(order, order)]


def _is_singular(M):
    w = np.linalg.eigvalsh(M)
    return w[0] <= SINGULAR_M_TOL * w[-1], w[0] > REGULAR_M_TOL * w[-1]


@pytest.mark.parametrize("seed", range(6))
def test_singular_joints_are_those_pinocchio_finds(tmp_path, seed):
    """Random trees with some links massless (no <inertial>): the joints named are those whose
    subtree is all massless, and Pinocchio's M(q) is singular exactly when there is one."""
    rng = np.random.default_rng(100 + seed)
    xml = random_urdf(rng, 8, fixed_fraction=0.25)
    massless = {k for k in range(1, 8) if rng.uniform() < 0.35}
    for k in massless:
        start = xml.index(f'<link name="link{k}">')
        xml = xml[:start] + f'<link name="link{k}"/>' + xml[xml.index("</link>", start) + len("</link>"):]
    path = tmp_path / "tree.urdf"
    path.write_text(xml)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ModelWarning)
        model = ld.load_urdf(path, base="free" if seed % 2 else "fixed")
    # expected, from the URDF alone: the moving joints whose child links (through fixed joints
    # too) are all massless
    parent = {int(c): int(p) for p, c in re.findall(r'<parent link="link(\d+)"/><child link="link(\d+)"/>', xml)}
    jtype = dict(re.findall(r'<joint name="(joint\d+)" type="(\w+)"', xml))

    def subtree(k):
        return {c for c in range(1, 8) if _ancestor_or_self(parent, c, k)}

    expected = {f"joint{k}" for k in range(1, 8) if jtype[f"joint{k}"] != "fixed" and subtree(k) <= massless}
    for _ in range(2):
        q = model.random_configuration(rng)
        found = {label.split("'")[1] for label, _ in singular_joints(model, q)}
        assert found == expected, (found, expected, massless)
        singular, regular = _is_singular(_pinocchio_M(xml, model, q))
        assert singular if expected else regular
        v, tau = rng.normal(size=model.nv), rng.normal(size=model.nv)
        if expected:
            with pytest.raises(SingularModelError) as err:
                ld.aba(model, q, v, tau)
            for name in expected:
                assert f"joint {name!r}" in str(err.value)
        else:
            assert np.all(np.isfinite(ld.aba(model, q, v, tau)))


def _ancestor_or_self(parent, c, k):
    while c != k and c in parent:
        c = parent[c]
    return c == k


def _write(tmp_path, text):
    path = tmp_path / "model.urdf"
    path.write_text(text)
    return path


def test_a_joint_parallel_to_the_one_below_a_massless_body(tmp_path, rng):
    """Two coaxial revolute joints with a massless body between them: the subtree of the first
    has inertia, but the second lets it turn away; M(q) has the null vector (1, −1) on them."""
    xml = ('<robot name="coaxial"><link name="support"><inertial><mass value="1"/>'
           '<inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>'
           '<link name="hub"/><link name="blade"><inertial><origin xyz="0.3 0 0"/><mass value="1"/>'
           '<inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>'
           f'<joint name="outer" type="revolute"><parent link="support"/><child link="hub"/>'
           f'<origin xyz="0.1 0 0" rpy="0.3 0 0"/><axis xyz="0 0 1"/>{LIMIT}</joint>'
           f'<joint name="inner" type="revolute"><parent link="hub"/><child link="blade"/>'
           f'<axis xyz="0 0 1"/>{LIMIT}</joint></robot>')
    b_model = ld.load_urdf(_write(tmp_path, xml), base="fixed")
    for _ in range(2):
        q = b_model.random_configuration(rng)
        found = singular_joints(b_model, q)
        assert [label for label, _ in found] == ["joint 'outer' (revolute)"]
        assert "articulated inertia is zero" in found[0][1] and "['hub', 'blade']" in found[0][1]
        M = _pinocchio_M(xml, b_model, q)
        w, V = np.linalg.eigh(M)
        assert w[0] <= SINGULAR_M_TOL * w[-1]
        np.testing.assert_allclose(np.abs(V[:, 0]), [2 ** -0.5, 2 ** -0.5], atol=1e-8)
        assert V[0, 0] * V[1, 0] < 0


def test_a_point_mass_on_the_axis_is_singular(tmp_path, rng):
    xml = ('<robot name="bead"><link name="rod"><inertial><mass value="1"/>'
           '<inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>'
           '<link name="bead"><inertial><origin xyz="0 0 0.3"/><mass value="0.5"/>'
           '<inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial></link>'
           f'<joint name="spin" type="revolute"><parent link="rod"/><child link="bead"/>'
           f'<origin xyz="0.1 0.2 0" rpy="0.2 0.1 0"/><axis xyz="0 0 1"/>{LIMIT}</joint></robot>')
    with pytest.warns(ModelWarning, match="joint 'spin'.*about the joint axis"):
        model = ld.load_urdf(_write(tmp_path, xml), base="free")
    q = model.random_configuration(rng)
    found = singular_joints(model, q)
    assert [label for label, _ in found] == ["joint 'spin' (revolute)"]
    assert _is_singular(_pinocchio_M(xml, model, q))[0]
