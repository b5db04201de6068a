"""Real robot descriptions load: link inertias off by round-off pass silently, those a hair from
valid (a sloppy CAD export, a massless link with an inertia) load with one ModelWarning per link
naming the file, the link, the problem and the repair, and ``strict=True`` refuses them.

The repairs are checked against what they promise (the triangle inequality met with equality,
the principal axes and the other moments kept, positive semi-definiteness), computed here from
the URDF numbers; merged models and kept massless inertias against Pinocchio, which loads the
same files."""

import warnings

import numpy as np
import pytest

import locodyn as ld
from locodyn import ModelBuilder, ModelError, ModelWarning, load_urdf
from locodyn.lie import so3
from locodyn.model.builder import INERTIA_TOL, NEGATIVE_MOMENT_TOL
from random_urdf import random_urdf

#: float64 identities (eigen-decompositions, sums of a few terms), relative to the largest moment.
EXACT_TOL = 1e-12
#: agreement with Pinocchio (M(q), v̇), as the core's Pinocchio checks.
PIN_TOL = 1e-9
LIMIT = '<limit lower="-1" upper="1" effort="1" velocity="1"/>'


def _rotation(rpy):
    return so3.rpy_to_matrix(*rpy)


def _inertia_attrs(I):
    return (f'ixx="{I[0, 0]:.17g}" iyy="{I[1, 1]:.17g}" izz="{I[2, 2]:.17g}" ixy="{I[0, 1]:.17g}" '
            f'ixz="{I[0, 2]:.17g}" iyz="{I[1, 2]:.17g}"')


def _link(name, mass, I, origin='<origin xyz="0.02 -0.01 0.03" rpy="0.1 0.2 0.3"/>'):
    return (f'<link name="{name}"><inertial>{origin}<mass value="{mass!r}"/><inertia {_inertia_attrs(I)}/>'
            f'</inertial></link>')


def _rotated(moments, rpy=(0.4, -0.3, 1.1)):
    """A full tensor with the given principal moments about rotated axes (Q, I)."""
    Q = _rotation(rpy)
    return Q, Q @ np.diag(moments) @ Q.T


OK = np.diag([0.02, 0.03, 0.04])


def _robot(links, joints=""):
    return '<robot name="cad">' + "".join(links) + joints + "</robot>"


def _write(tmp_path, text, name="robot.urdf"):
    path = tmp_path / name
    path.write_text(text)
    return path


def _load(path, **kw):
    """(model, [warning messages]) with every ModelWarning recorded."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        model = load_urdf(path, **kw)
    return model, [str(w.message) for w in caught if issubclass(w.category, ModelWarning)]


def _body_inertia_in_link(model, body, rpy):
    """The model's rotational inertia of ``body`` about its CoM, in the inertial frame of the
    URDF link (rotated by ``rpy``)."""
    R = _rotation(rpy)
    return R.T @ model.inertias[model.body_index(body)] @ R


# --- round-off is silent, repairs warn, strict refuses ------------------------------------


def test_round_off_loads_silently_and_unchanged(tmp_path):
    # a triangle inequality missed and a moment below zero by 1e-12 of the largest: float rounding
    s = 0.05
    Q, I_tri = _rotated([0.02, 0.03, 0.05 * (1 + 1e-12)])
    _, I_neg = _rotated([-1e-12 * s, s, s], rpy=(0.2, 0.1, -0.5))
    path = _write(tmp_path, _robot([_link("base", 2.0, I_tri, ""), _link("arm", 1.0, I_neg, "")],
                                   f'<joint name="j" type="revolute"><parent link="base"/><child link="arm"/>'
                                   f'<axis xyz="0 0 1"/>{LIMIT}</joint>'))
    assert 1e-12 < INERTIA_TOL
    for strict in (False, True):
        model, caught = _load(path, strict=strict)
        assert caught == []
        # unchanged: the tensor as written (up to the 17 printed digits)
        np.testing.assert_allclose(model.inertias[0], I_tri, rtol=0, atol=EXACT_TOL * 0.05)
        np.testing.assert_allclose(model.inertias[1], I_neg, rtol=0, atol=EXACT_TOL * s)


def test_triangle_inequality_repaired_on_the_principal_axes(tmp_path):
    # principal moments (0.02, 0.03, 0.06): I1 + I2 misses I3 by 0.01 (a sloppy CAD export)
    rpy = (0.1, 0.2, 0.3)
    Q, I = _rotated([0.02, 0.03, 0.06])
    path = _write(tmp_path, _robot([_link("pelvis", 1.5, I)]))
    model, caught = _load(path)
    assert len(caught) == 1
    message = caught[0]
    for fragment in (str(path), "link 'pelvis'", "triangle inequality", "raised the smallest", "0.02", "0.03",
                     "0.06", "0.01"):
        assert fragment in message, (fragment, message)
    # what the repair promises: I1' = I3 − I2 = 0.03, the other moments and the axes kept
    J = _body_inertia_in_link(model, "pelvis", rpy)
    expected = Q @ np.diag([0.03, 0.03, 0.06]) @ Q.T
    np.testing.assert_allclose(J, expected, rtol=0, atol=EXACT_TOL * 0.06)
    moments = np.linalg.eigvalsh(J)
    assert abs(moments[0] + moments[1] - moments[2]) < EXACT_TOL * 0.06  # met with equality
    assert model.masses[0] == 1.5
    np.testing.assert_allclose(model.coms[0], [0.02, -0.01, 0.03], rtol=0, atol=EXACT_TOL)
    with pytest.raises(ModelError, match="link 'pelvis'.*triangle inequality"):
        load_urdf(path, strict=True)


def test_a_hair_below_positive_semidefinite_is_clipped(tmp_path):
    # a thin rod along its first axis, exported with its axial moment −2e-6 instead of 0
    Q, I = _rotated([-2e-6, 0.01, 0.01])
    assert 2e-6 / 0.01 < NEGATIVE_MOMENT_TOL
    path = _write(tmp_path, _robot([_link("rod", 0.3, I)]))
    model, caught = _load(path)
    assert len(caught) == 1
    for fragment in ("link 'rod'", "not positive semi-definite", "clipped", "-2e-06"):
        assert fragment in caught[0], (fragment, caught[0])
    np.testing.assert_allclose(_body_inertia_in_link(model, "rod", (0.1, 0.2, 0.3)),
                               Q @ np.diag([0.0, 0.01, 0.01]) @ Q.T, rtol=0, atol=EXACT_TOL * 0.01)
    assert np.linalg.eigvalsh(model.inertias[0]).min() >= -EXACT_TOL * 0.01


def test_two_problems_of_one_link_give_one_warning(tmp_path):
    # clipped to (0, 0.01, 0.03), which misses the triangle inequality: raised to (0.02, 0.01, 0.03)
    Q, I = _rotated([-1e-6, 0.01, 0.03])
    path = _write(tmp_path, _robot([_link("plate", 0.3, I)]))
    model, caught = _load(path)
    assert len(caught) == 1 and "clipped" in caught[0] and "triangle" in caught[0]
    np.testing.assert_allclose(_body_inertia_in_link(model, "plate", (0.1, 0.2, 0.3)),
                               Q @ np.diag([0.02, 0.01, 0.03]) @ Q.T, rtol=0, atol=EXACT_TOL * 0.03)


def test_clearly_negative_moment_is_an_error_whatever_strict(tmp_path):
    _, I = _rotated([-0.002, 0.01, 0.01])  # −0.2 of the largest: no rounding
    path = _write(tmp_path, _robot([_link("base", 1.0, OK), _link("bad", 1.0, I)],
                                   '<joint name="weld" type="fixed"><parent link="base"/><child link="bad"/></joint>'))
    for strict in (False, True):
        with pytest.raises(ModelError, match=r"link 'bad' <inertial>: inertia must be positive"):
            load_urdf(path, strict=strict)


# --- a problem on a merged link names that link --------------------------------------------

MERGED_RPY = (0.5, -0.2, 1.0)


def _merged_urdf(sensor_inertia):
    return _robot(
        [_link("base", 3.0, OK), _link("sensor", 0.4, sensor_inertia), _link("arm", 1.2, np.diag([0.02, 0.02, 0.005]))],
        '<joint name="mount" type="fixed"><parent link="base"/><child link="sensor"/>'
        f'<origin xyz="0.2 -0.1 0.3" rpy="{" ".join(map(str, MERGED_RPY))}"/></joint>'
        f'<joint name="shoulder" type="revolute"><parent link="base"/><child link="arm"/>'
        f'<origin xyz="0 0.2 0"/><axis xyz="0 1 0"/>{LIMIT}</joint>')


def _pinocchio_mass_matrices(xml, model, states):
    pin = pytest.importorskip("pinocchio")
    pm = pin.buildModelFromXML(xml, pin.JointModelFreeFlyer())
    pd = pm.createData()
    out = []
    for q in states:
        q_pin = np.concatenate([q[:3], q[4:7], q[3:4], q[7:]])  # quaternion (w, x, y, z) → (x, y, z, w)
        M = pin.crba(pm, pd, q_pin)
        out.append(np.triu(M) + np.triu(M, 1).T)
    return out


def test_problem_on_a_fixed_child_names_the_child_and_merges_the_repair(tmp_path):
    Q, I = _rotated([0.001, 0.002, 0.0036])  # misses by 0.0006
    path = _write(tmp_path, _merged_urdf(I))
    model, caught = _load(path)
    assert len(caught) == 1
    assert "link 'sensor'" in caught[0] and "'base'" not in caught[0], caught[0]
    assert model.body_names == ("base", "arm")
    # the oracle: Pinocchio merging the repaired sensor (I1 raised to 0.0036 − 0.002 = 0.0016)
    repaired = _merged_urdf(Q @ np.diag([0.0016, 0.002, 0.0036]) @ Q.T)
    rng = np.random.default_rng(3)
    states = [model.random_configuration(rng) for _ in range(3)]
    for q, M_pin in zip(states, _pinocchio_mass_matrices(repaired, model, states)):
        assert np.abs(ld.crba(model, q) - M_pin).max() < PIN_TOL


def test_massless_links_with_inertia_are_kept_as_pinocchio_keeps_them(tmp_path):
    # a massless fixed child with an inertia, and a massless leaf on a revolute joint whose small
    # inertia keeps forward dynamics regular (a rotor)
    tiny = np.diag([1e-6, 1e-6, 2e-6])
    xml = _robot([_link("base", 3.0, OK), _link("camera", 0.0, tiny), _link("rotor", 0.0, tiny, "")],
                 '<joint name="mount" type="fixed"><parent link="base"/><child link="camera"/>'
                 '<origin xyz="0.1 0 0.2" rpy="0 0.3 0"/></joint>'
                 f'<joint name="spin" type="revolute"><parent link="base"/><child link="rotor"/>'
                 f'<origin xyz="0 0.1 0"/><axis xyz="0 0 1"/>{LIMIT}</joint>')
    path = _write(tmp_path, xml)
    model, caught = _load(path)
    assert len(caught) == 2
    assert "link 'camera'" in caught[0] and "massless" in caught[0] and "kept" in caught[0]
    assert "link 'rotor'" in caught[1] and "massless" in caught[1]
    pin = pytest.importorskip("pinocchio")
    pm = pin.buildModelFromXML(xml, pin.JointModelFreeFlyer())
    pd = pm.createData()
    rng = np.random.default_rng(4)
    states = [model.random_configuration(rng) for _ in range(3)]
    for q, M_pin in zip(states, _pinocchio_mass_matrices(xml, model, states)):
        assert np.abs(ld.crba(model, q) - M_pin).max() < PIN_TOL
        v, tau = rng.normal(size=model.nv), rng.normal(size=model.nv)
        q_pin = np.concatenate([q[:3], q[4:7], q[3:4], q[7:]])
        a_pin = pin.aba(pm, pd, q_pin, v, tau)
        np.testing.assert_allclose(ld.aba(model, q, v, tau), a_pin, rtol=PIN_TOL, atol=PIN_TOL * np.abs(a_pin).max())


# --- the builder, the built-in models, the random test trees --------------------------------


def test_builder_repairs_unless_strict():
    def build(strict):
        b = ModelBuilder("toy", base="fixed", strict=strict)
        b.add_base("support", mass=1.0, inertia=OK)
        b.add_body("arm", parent="support", mass=1.0, inertia=np.diag([0.01, 0.01, 0.03]))
        return b.build()

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        model = build(strict=False)
    messages = [str(w.message) for w in caught if issubclass(w.category, ModelWarning)]
    assert len(messages) == 1 and "model 'toy'" in messages[0] and "body 'arm'" in messages[0], messages
    assert caught[0].filename == __file__  # points at the add_body call
    np.testing.assert_allclose(np.sort(np.linalg.eigvalsh(model.inertias[1])), [0.01, 0.02, 0.03], atol=EXACT_TOL)
    with pytest.raises(ModelError, match="body 'arm'.*triangle"):
        build(strict=True)


@pytest.mark.parametrize("name", ld.available_models())
def test_builtin_models_load_without_warnings(name):
    with warnings.catch_warnings():
        warnings.simplefilter("error", ModelWarning)
        ld.load(name)


def test_random_test_trees_load_without_warnings(tmp_path):
    rng = np.random.default_rng(7)
    for k in range(5):
        path = _write(tmp_path, random_urdf(rng, 12, fixed_fraction=0.4), f"tree{k}.urdf")
        assert _load(path)[1] == []
