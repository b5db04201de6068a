"""The spherical (ball) joint kind (:mod:`locodyn.model.joints.spherical`): the rigid algorithms
on trees with ball joints against Pinocchio's ``JointModelSpherical`` and MuJoCo's ``ball``
joint (independent oracles, same equations), the symbolic twin against the kernels, and the
clear refusals of the parts of locodyn that need a Euclidean shape space (``simulate`` steps a
ball joint in its chart: tests/test_spherical_simulate.py).

The kernels were not changed for this kind: it is one module of ``model/joints/`` (its
transform, subspace, integration rule and configurations) and its branches in the dispatch.
"""

from __future__ import annotations

import numpy as np
import pytest

import locodyn as ld
from locodyn.errors import ModelError
from locodyn.model.joints import KINDS
from locodyn.model.write_mjcf import mjcf_text
from locodyn.model.write_urdf import urdf_text

pin = pytest.importorskip("pinocchio")

#: relative agreement with Pinocchio and MuJoCo (float64, same equations, other operation order)
RTOL = 1e-9
#: the symbolic twin against the kernels (the same operations in CasADi)
TWIN_TOL = 1e-11
#: aba ∘ rnea = id, integrate ∘ difference = id (float64 round trips)
ROUND_TRIP_TOL = 1e-11
#: random states per model
STATES = 3


def _tree(base):
    """A branched tree on ``base`` with two ball joints (one deep, one on a branch), a revolute
    and a prismatic joint; placements turned so that no frame is aligned with its parent."""
    b = ld.ModelBuilder(f"balls_{base}", base=base, gravity=(0.4, -0.3, -9.81))
    b.add_base("hub", mass=2.0, com=(0.05, 0.0, 0.02), inertia=np.diag([0.1, 0.2, 0.25]))
    b.add_body("shoulder", parent="hub", joint="spherical", xyz=(0.3, 0.1, 0.0), rpy=(0.2, 0.1, -0.3),
               mass=1.0, com=(0.2, 0.05, 0.0), inertia=np.diag([0.01, 0.02, 0.03]))
    b.add_body("elbow", parent="shoulder", joint="revolute", axis=(0.0, 0.6, 0.8), xyz=(0.4, 0.0, 0.0),
               mass=0.7, com=(0.1, 0.0, 0.02), inertia=np.diag([0.01, 0.015, 0.02]))
    b.add_body("wrist", parent="elbow", joint="spherical", xyz=(0.3, 0.0, 0.1), rpy=(-0.4, 0.3, 0.2),
               mass=0.5, com=(0.1, 0.02, 0.0), inertia=np.diag([0.004, 0.005, 0.006]))
    b.add_body("slider", parent="hub", joint="prismatic", axis=(1.0, 0.0, 0.0), xyz=(-0.2, 0.0, 0.1),
               mass=0.4, com=(0.0, 0.03, 0.0), inertia=np.diag([0.002, 0.003, 0.004]))
    b.add_body("hip", parent="slider", joint="spherical", xyz=(0.0, -0.2, 0.0), rpy=(0.5, -0.2, 0.1),
               mass=0.8, com=(0.0, 0.0, -0.15), inertia=np.diag([0.02, 0.02, 0.01]))
    b.add_frame("tool", body="wrist", xyz=(0.12, 0.0, 0.03), rpy=(0.1, 0.2, 0.3))
    return b.build()


@pytest.fixture(scope="module", params=["free", "fixed"])
def model(request):
    return _tree(request.param)


def _pinocchio(model):
    """(Pinocchio's twin, built joint by joint from the Model's arrays (``locodyn verify``'s),
    with the model's gravity; the joint id of each body)."""
    from locodyn.verify import _pinocchio_twin

    pm, ids = _pinocchio_twin(pin, model)
    pm.gravity = pin.Motion(np.concatenate([model.gravity, np.zeros(3)]))
    return pm, ids


def _q_to_pin(model, q):
    """locodyn q → Pinocchio's: quaternions (w, x, y, z) → (x, y, z, w); the joints in the same order
    (the twin adds them body by body), so v is the same vector."""
    parts = [np.r_[q[:3], q[4:7], q[3]]] if model.base == "free" else []
    for i in range(1, model.nbodies):
        s = int(model.idx_q[i])
        parts.append(np.r_[q[s + 1:s + 4], q[s]] if KINDS[int(model.joint_types[i])].name == "spherical"
                     else q[s:s + 1])
    return np.concatenate(parts)


def _states(model, rng):
    for _ in range(STATES):
        yield model.random_configuration(rng), rng.normal(size=model.nv), rng.normal(size=model.nv)


def test_data_imposes_a_ball_joints_three_rates(model, rng):
    """Data(imposed=[a ball joint, the elbow]): the articulated stage keeps the three imposed
    rates of the ball (and the elbow's) and solves the rest; Pinocchio's RNEA at the v̇ found
    gives the torques found on the imposed joints and zero on the passive ones (it marked one
    entry per joint before, so a ball joint's last two rates stayed passive)."""
    pm, _ = _pinocchio(model)
    pd = pm.createData()
    nvb = model.nv_base
    wrist = slice(int(model.idx_v[3]), int(model.idx_v[3]) + 3)
    elbow = int(model.idx_v[2])
    for q, v, a in _states(model, rng):
        data = ld.Data(model, imposed=["wrist", "elbow"])
        data.q[:], data.v[:], data.qdd_in[:] = q, v, a
        data.tau_in[:] = 0.0
        ld.engine.kinematics(model, data)
        ld.engine.articulated(model, data, use_fext=False)
        np.testing.assert_array_equal(data.qdd[wrist], a[wrist])
        assert data.qdd[elbow] == a[elbow]
        tau_pin = pin.rnea(pm, pd, _q_to_pin(model, q), v, data.qdd)
        imposed = np.zeros(model.nv, dtype=bool)
        imposed[wrist], imposed[elbow] = True, True
        scale = max(1.0, np.abs(tau_pin).max())
        np.testing.assert_allclose(tau_pin[~imposed], 0.0, rtol=0, atol=RTOL * scale)
        np.testing.assert_allclose(data.tau[imposed], tau_pin[imposed], rtol=0, atol=RTOL * scale)
        assert nvb == 0 or np.abs(data.qdd[:nvb]).max() > 0.0


def test_coordinates_rates_and_configurations(model, rng):
    """Four coordinates and three rates per ball joint; the neutral and random configurations carry
    unit quaternions there."""
    nballs = 3
    assert model.nq - model.nq_base == 2 + 4 * nballs and model.nv - model.nv_base == 2 + 3 * nballs
    assert np.array_equal(model.neutral()[model.idx_q[1]:model.idx_q[1] + 4], [1.0, 0.0, 0.0, 0.0])
    q = model.random_configuration(rng)
    for i in (1, 3, 5):
        assert abs(np.linalg.norm(q[model.idx_q[i]:model.idx_q[i] + 4]) - 1.0) <= ROUND_TRIP_TOL


def test_dynamics_match_pinocchio(model, rng):
    """rnea, crba, aba, nonlinear effects and gravity against Pinocchio's spherical joints."""
    pm, _ = _pinocchio(model)
    pd = pm.createData()
    for q, v, a in _states(model, rng):
        qp = _q_to_pin(model, q)
        scale = max(1.0, np.abs(pin.rnea(pm, pd, qp, v, a)).max())
        assert np.abs(ld.rnea(model, q, v, a) - pin.rnea(pm, pd, qp, v, a)).max() <= RTOL * scale
        M = pin.crba(pm, pd, qp)
        M = np.triu(M) + np.triu(M, 1).T
        assert np.abs(ld.crba(model, q) - M).max() <= RTOL * max(1.0, np.abs(M).max())
        tau = ld.rnea(model, q, v, a)
        qdd = pin.aba(pm, pd, qp, v, tau)
        assert np.abs(ld.aba(model, q, v, tau) - qdd).max() <= RTOL * max(1.0, np.abs(qdd).max())
        assert np.abs(ld.aba(model, q, v, tau) - a).max() <= ROUND_TRIP_TOL * max(1.0, np.abs(a).max())
        b = pin.nonLinearEffects(pm, pd, qp, v)
        assert np.abs(ld.nonlinear_effects(model, q, v) - b).max() <= RTOL * max(1.0, np.abs(b).max())
        g = pin.computeGeneralizedGravity(pm, pd, qp)
        assert np.abs(ld.generalized_gravity(model, q) - g).max() <= RTOL * max(1.0, np.abs(g).max())


def test_kinematics_and_jacobians_match_pinocchio(model, rng):
    """Body poses, and every body's Jacobian in its own frame (Pinocchio's LOCAL)."""
    pm, ids = _pinocchio(model)
    pd = pm.createData()
    for q, _, _ in _states(model, rng):
        qp = _q_to_pin(model, q)
        pin.computeJointJacobians(pm, pd, qp)
        poses = ld.forward_kinematics(model, q)
        for i, name in enumerate(model.body_names):
            np.testing.assert_allclose(poses[i], pd.oMi[ids[i]].homogeneous, rtol=0, atol=RTOL)
            if ids[i] == 0:
                continue
            J = pin.getJointJacobian(pm, pd, ids[i], pin.ReferenceFrame.LOCAL)
            np.testing.assert_allclose(ld.frame_jacobian(model, q, name), J, rtol=0, atol=RTOL)


def test_integrate_and_difference_match_pinocchio(model, rng):
    """q ⊕ v dt = Pinocchio's integrate (q ⊗ exp(ω dt) on each ball), and difference inverts it."""
    pm, _ = _pinocchio(model)
    for q, v, _ in _states(model, rng):
        q1 = model.integrate(q, v, 0.3)
        np.testing.assert_allclose(_q_to_pin(model, q1), pin.integrate(pm, _q_to_pin(model, q), 0.3 * v),
                                   rtol=0, atol=RTOL)
        np.testing.assert_allclose(model.difference(q, q1), 0.3 * v, rtol=0, atol=ROUND_TRIP_TOL)


def test_mjcf_ball_joints_give_mujocos_mass_matrix_and_bias(model, rng):
    """The MJCF writes each spherical joint as a ball joint; MuJoCo's M(q) and bias equal ours."""
    mujoco = pytest.importorskip("mujoco")
    from locodyn.verify import mujoco_dynamics

    text = mjcf_text(model)
    assert text.count('type="ball"') == 3
    mm = mujoco.MjModel.from_xml_string(text)
    assert (mm.nq, mm.nv) == (model.nq, model.nv)
    for q, v, _ in _states(model, rng):
        M, b = mujoco_dynamics(model, mm, q, v)
        M0, b0 = ld.crba(model, q), ld.nonlinear_effects(model, q, v)
        assert np.abs(M - M0).max() <= RTOL * max(1.0, np.abs(M0).max())
        assert np.abs(b - b0).max() <= RTOL * max(1.0, np.abs(b0).max())


def test_symbolic_twin_matches_the_kernels(model, rng):
    """The CasADi twin's rnea and crba on ball joints (the kind's symbolic transform)."""
    pytest.importorskip("casadi")
    import locodyn.symbolic as sym

    rnea, crba = sym.rnea(model), sym.crba(model)
    for q, v, a in _states(model, rng):
        tau = np.asarray(rnea(q, v, a)).ravel()
        assert np.abs(tau - ld.rnea(model, q, v, a)).max() <= TWIN_TOL * max(1.0, np.abs(tau).max())
        M = np.asarray(crba(q))
        assert np.abs(M - ld.crba(model, q)).max() <= TWIN_TOL * max(1.0, np.abs(M).max())


def test_locomotion_dynamics_agrees_with_aba(rng):
    """Imposed ball joints (ω̇ given): the base acceleration and the torques that locomotion_dynamics
    returns are those aba reproduces, base unactuated."""
    model = _tree("free")
    for q, v, a in _states(model, rng):
        nvb = model.nv_base
        res = ld.locomotion_dynamics(model, q, v, a[nvb:])
        tau = np.concatenate([np.zeros(nvb), res.tau])
        qdd = ld.aba(model, q, v, tau)
        np.testing.assert_allclose(qdd[:nvb], res.base_acc, rtol=0, atol=ROUND_TRIP_TOL * max(1.0, np.abs(qdd).max()))
        np.testing.assert_allclose(qdd[nvb:], a[nvb:], rtol=0, atol=ROUND_TRIP_TOL * max(1.0, np.abs(a).max()))


@pytest.mark.parametrize("call, where", [
    (lambda m: ld.mechanical_connection(m, m.neutral()[m.nq_base:]), "mechanical_connection"),
    (lambda m: ld.locked_inertia(m, m.neutral()[m.nq_base:]), "locked_inertia"),
])
def test_euclidean_shape_parts_refuse_ball_joints_by_name(call, where):
    """The parts that treat the shape as a vector of Rⁿ say so, naming the ball joints."""
    model = _tree("free")
    with pytest.raises(ModelError, match=f"{where}.*'shoulder' \\(spherical: 4 coordinates, 3 rates\\)"):
        call(model)


def test_writers_refuse_what_their_format_cannot_hold():
    """URDF has no ball joint; MJCF folds a massless body into its child, where a ball would turn
    the child's frame: both refuse, naming the body."""
    with pytest.raises(ValueError, match="body 'shoulder' has a spherical joint, which URDF cannot hold"):
        urdf_text(_tree("free"))
    b = ld.ModelBuilder("massless_ball", base="free")
    b.add_base("hub", mass=1.0, com=(0, 0, 0), inertia=np.eye(3) * 0.1)
    b.add_body("gimbal", parent="hub", joint="spherical", xyz=(0.2, 0, 0), mass=0.0)
    b.add_body("arm", parent="gimbal", joint="revolute", xyz=(0.1, 0, 0), rpy=(0.3, 0, 0), mass=1.0,
               com=(0.1, 0, 0), inertia=np.eye(3) * 0.01)
    with pytest.raises(ValueError, match="body 'gimbal' has no mass and a spherical joint"):
        mjcf_text(b.build())


def test_joint_constraints_refuse_a_ball_joint_by_name(rng):
    """A Coupling acts on one rate: naming a ball joint is an error that says so."""
    model = _tree("free")
    coupling = ld.constraints.Coupling(joint="wrist", master="elbow")
    with pytest.raises(ModelError, match="joint 'wrist' is a spherical joint \\(3 rates\\)"):
        ld.constraints.constraint_jacobian(model, [coupling], model.random_configuration(rng))
