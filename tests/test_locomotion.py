"""The recursive Newton–Euler locomotion algorithm against independent oracles.

Oracles: the constrained block solve of M(q) v̇ + b(q, v) = Sᵀτ + Jᵀf_ext built from CRBA and
RNEA (the Lagrangian form of the same dynamics, computed by different recursions), Pinocchio's
RNEA for the torques and the joint wrenches (``data.f``) once the base and passive
accelerations are known — free, planar (gravity normal to, in and oblique to the plane) and
fixed bases, imposed, partly and all passive joints — and the Poincaré equations of the free
base (zero base wrench).
"""

import numpy as np
import pinocchio as pin
import pytest

import locodyn as ld
from pinocchio_bridge import PinocchioTwin

#: float64 identities between two O(n) recursions and a dense solve
EXACT_TOL = 1e-9

CASES = [
    (base, shape, nb, seed)
    for base in ("free", "planar", "fixed")
    for shape, nb in (("chain", 8), ("branched", 12), ("branched", 30))
    for seed in (0, 1)
]


def _block_solve(model, q, v, joint_acc, fext, passive, passive_tau):
    """v̇ and τ from M v̇ + b = [0; τ]: the base and passive rows are solved for their unknown
    accelerations, the imposed rows give the torques (dense linear algebra on CRBA + RNEA)."""
    M = ld.crba(model, q)
    b = ld.rnea(model, q, v, np.zeros(model.nv), fext=fext)
    nvb = model.nv_base
    pas = [model.joint_v_index(n) for n in passive]
    unknown = list(range(nvb)) + pas
    known = [i for i in range(nvb, model.nv) if i not in pas]
    vdot = np.zeros(model.nv)
    vdot[nvb:] = joint_acc
    force = np.zeros(model.nv)
    force[nvb:] = passive_tau
    rhs = force[unknown] - b[unknown] - M[np.ix_(unknown, known)] @ vdot[known]
    vdot[unknown] = np.linalg.solve(M[np.ix_(unknown, unknown)], rhs)
    tau = M @ vdot + b
    tau[unknown] = force[unknown]
    return vdot, tau[nvb:]


def _scale(x):
    return max(1.0, float(np.max(np.abs(x))))


@pytest.mark.parametrize("base,shape,nb,seed", CASES)
@pytest.mark.parametrize("with_fext", [False, True])
@pytest.mark.parametrize("passive_every", [0, 3])
def test_matches_block_solve(random_model, rng, base, shape, nb, seed, with_fext, passive_every):
    case = random_model(base, shape, nb, seed)
    model = case.model
    nj = model.nv - model.nv_base
    q = model.random_configuration(rng)
    v = rng.normal(size=model.nv)
    joint_acc = rng.normal(size=nj)
    fext = rng.normal(size=(model.nbodies, 6)) if with_fext else None
    passive = list(model.joint_names[::passive_every]) if passive_every else []
    passive_tau = rng.normal(size=nj)
    res = ld.locomotion_dynamics(model, q, v, joint_acc, fext=fext, passive=passive, passive_tau=passive_tau)
    vdot, tau = _block_solve(model, q, v, joint_acc, fext, passive, passive_tau)
    assert np.max(np.abs(res.acceleration - vdot)) <= EXACT_TOL * _scale(vdot)
    assert np.max(np.abs(res.tau - tau)) <= EXACT_TOL * _scale(tau)
    np.testing.assert_array_equal(res.base_acc, res.acceleration[: model.nv_base])
    # imposed joints keep their accelerations, passive joints their torques, exactly
    for k, name in enumerate(model.joint_names):
        if name in passive:
            assert res.tau[k] == passive_tau[k]
        else:
            assert res.joint_acc[k] == joint_acc[k]


def _root_wrench_from_pinocchio(twin, fext):
    """A fixed base's body-0 wrench (what the world exerts on the root link, in its frame) by the
    root's Newton–Euler equation on Pinocchio's results: f_0 = I_0 (−g) − f_ext,0 + Σ_j ⁰X*_j f_j
    over the joints j hung on the universe (the root does not move; Pinocchio keeps the root
    link's inertia on the universe, model.inertias[0], and computes no data.f[0])."""
    pm, pd = twin.pm, twin.pd
    f0 = pm.inertias[0] * pin.Motion(-pm.gravity.vector)
    if fext is not None:
        f0 -= pin.Force(np.asarray(fext[0], dtype=np.float64))
    for j in range(1, pm.njoints):
        if pm.parents[j] == 0:
            f0 += pd.liMi[j].act(pd.f[j])
    return f0.vector


def _check_against_pinocchio(case, rng, passive_every, with_fext):
    """locomotion_dynamics with the joints ``passive_every``-th passive (0: none) and random
    passive torques; then Pinocchio's RNEA at the computed v̇ must need no base wrench, give the
    imposed joints' torques, give back the passive torques (so the passive accelerations are
    right), and transmit the same joint wrenches (data.f: force from parent to child in the joint
    frame, which is our body frame, (linear, angular) like ours)."""
    model = case.model
    twin = PinocchioTwin(case.text, model)
    nvb, nj = model.nv_base, model.nv - model.nv_base
    q = model.random_configuration(rng)
    v = rng.normal(size=model.nv)
    fext = rng.normal(size=(model.nbodies, 6)) if with_fext else None
    passive = list(model.joint_names[::passive_every]) if passive_every else []
    passive_tau = rng.normal(size=nj)
    res = ld.locomotion_dynamics(model, q, v, rng.normal(size=nj), fext=fext, passive=passive,
                                 passive_tau=passive_tau)
    tau_pin = twin.rnea(q, v, res.acceleration, fext)
    f_pin = np.array([twin.pd.f[int(j)].vector for j in twin.body_joint])
    if model.base == "fixed":
        f_pin[0] = _root_wrench_from_pinocchio(twin, fext)
    scale = max(_scale(tau_pin), _scale(f_pin))
    assert np.max(np.abs(tau_pin[:nvb]), initial=0.0) <= EXACT_TOL * scale, "Pinocchio needs a base wrench"
    assert np.max(np.abs(tau_pin[nvb:] - res.tau)) <= EXACT_TOL * scale, "joint torques"
    is_passive = np.isin(model.joint_names, passive)
    assert np.max(np.abs(tau_pin[nvb:][is_passive] - passive_tau[is_passive]), initial=0.0) <= EXACT_TOL * scale
    err = np.abs(res.wrenches - f_pin).max(axis=1)
    assert err.max() <= EXACT_TOL * scale, f"joint wrenches: max error {err.max():.3e} on body {err.argmax()}"
    if model.base == "free":
        assert np.max(np.abs(res.wrenches[0])) <= EXACT_TOL * scale
    else:
        assert np.abs(f_pin[0]).max() > 1.0  # the world (plane) does hold the base
    return res, passive


WRENCH_TREES = [("branched", 12, 4), ("chain", 8, 1), ("branched", 30, 2)]


@pytest.mark.parametrize("passive_every", [0, 3, 1], ids=["imposed", "every3rd-passive", "all-passive"])
@pytest.mark.parametrize("shape,nb,seed", WRENCH_TREES)
@pytest.mark.parametrize("base", ["free", "planar", "fixed"])
def test_torques_and_joint_wrenches_match_pinocchio(random_model, rng, base, shape, nb, seed, passive_every):
    """With v̇ from the algorithm (imposed, partly passive or all-passive joints, external
    wrenches), Pinocchio's RNEA needs no base wrench (Poincaré equations of the reference body)
    and gives the same joint torques and joint wrenches (data.f); on a fixed base body 0's
    wrench is the root's Newton–Euler balance of Pinocchio's wrenches."""
    case = random_model(base, shape, nb, seed)
    res, passive = _check_against_pinocchio(case, rng, passive_every, with_fext=True)
    assert len(passive) == (0 if not passive_every else len(case.model.joint_names[::passive_every]))
    if passive:
        assert np.abs(res.joint_acc).max() > 0.0


#: gravity in the plane of a planar base (and one oblique to it): the base rows of g(q) do not vanish
PLANAR_GRAVITIES = [(0.0, -9.81, 0.0), (3.0, -9.0, 0.0), (2.0, -6.0, -7.0)]


@pytest.mark.parametrize("passive_every", [0, 3], ids=["imposed", "every3rd-passive"])
@pytest.mark.parametrize("gravity", PLANAR_GRAVITIES, ids=["in-plane-y", "in-plane-xy", "oblique"])
@pytest.mark.parametrize("shape,nb,seed", WRENCH_TREES[:2])
def test_planar_base_gravity_in_plane_matches_pinocchio(random_model, rng, shape, nb, seed, gravity, passive_every):
    """A planar base under gravity in its plane (every other planar test has it normal to the
    plane): torques, passive torques and joint wrenches against Pinocchio, with and without
    external wrenches; and the base rows of Pinocchio's g(q) are far from zero."""
    case = random_model("planar", shape, nb, seed, gravity=gravity)
    twin = PinocchioTwin(case.text, case.model)
    g_base = twin.generalized_gravity(case.model.random_configuration(rng))[:3]
    assert np.abs(g_base[:2]).max() > 1.0  # gravity does push the base in its plane
    for with_fext in (False, True):
        _check_against_pinocchio(case, rng, passive_every, with_fext)


def test_all_passive_equals_aba(random_model, rng):
    """Every joint passive: the algorithm is forward dynamics, compared with Pinocchio's ABA."""
    case = random_model("free", "branched", 12, 5)
    model = case.model
    twin = PinocchioTwin(case.text, model)
    q = model.random_configuration(rng)
    v = rng.normal(size=model.nv)
    tau = rng.normal(size=model.nv - model.nv_base)
    res = ld.locomotion_dynamics(model, q, v, np.zeros_like(tau), passive=model.joint_names, passive_tau=tau)
    expected = twin.aba(q, v, np.concatenate([np.zeros(6), tau]))
    assert np.max(np.abs(res.acceleration - expected)) <= EXACT_TOL * _scale(expected)


def test_fixed_base_all_imposed_equals_rnea(random_model, rng):
    """On a fixed base with every joint imposed, the torques are Pinocchio's inverse dynamics."""
    case = random_model("fixed", "chain", 8, 6)
    model = case.model
    twin = PinocchioTwin(case.text, model)
    q = model.random_configuration(rng)
    v, a = rng.normal(size=(2, model.nv))
    res = ld.locomotion_dynamics(model, q, v, a)
    expected = twin.rnea(q, v, a)
    assert np.max(np.abs(res.tau - expected)) <= EXACT_TOL * _scale(expected)


def test_batch_equals_loop(random_model, rng):
    model = random_model("free", "branched", 12, 7).model
    n, nj = 5, model.nv - model.nv_base
    Q = np.stack([model.random_configuration(rng) for _ in range(n)])
    V = rng.normal(size=(n, model.nv))
    A = rng.normal(size=(n, nj))
    F = rng.normal(size=(n, model.nbodies, 6))
    passive = model.joint_names[:2]
    T = rng.normal(size=(n, nj))
    batch = ld.locomotion_dynamics(model, Q, V, A, fext=F, passive=passive, passive_tau=T)
    for k in range(n):
        one = ld.locomotion_dynamics(model, Q[k], V[k], A[k], fext=F[k], passive=passive, passive_tau=T[k])
        np.testing.assert_array_equal(batch.acceleration[k], one.acceleration)
        np.testing.assert_array_equal(batch.tau[k], one.tau)
        np.testing.assert_array_equal(batch.wrenches[k], one.wrenches)


def test_zero_gravity_rest_stays_at_rest():
    """Analytic: in void, at rest, with no joint acceleration, nothing accelerates and no torque is needed."""
    model = ld.load("snake3d", n_links=6, gravity=(0.0, 0.0, 0.0))
    res = ld.locomotion_dynamics(model, model.neutral(), np.zeros(model.nv), np.zeros(model.nv - 6))
    assert np.max(np.abs(res.acceleration)) == 0.0
    assert np.max(np.abs(res.tau)) == 0.0


def test_free_fall_under_gravity():
    """Analytic: a free body under gravity, shape frozen, falls with η̇ = (Rᵀ g, 0), no torque."""
    model = ld.load("snake3d", n_links=5)
    rng = np.random.default_rng(8)
    q = model.random_configuration(rng)
    res = ld.locomotion_dynamics(model, q, np.zeros(model.nv), np.zeros(model.nv - 6))
    R = pin.Quaternion(q[3], q[4], q[5], q[6]).normalized().matrix()
    np.testing.assert_allclose(res.base_acc[:3], R.T @ model.gravity, rtol=0, atol=EXACT_TOL)
    np.testing.assert_allclose(res.base_acc[3:], 0.0, rtol=0, atol=EXACT_TOL)
    np.testing.assert_allclose(res.tau, 0.0, rtol=0, atol=EXACT_TOL)


def test_bad_arguments_are_named():
    model = ld.load("cat")
    with pytest.raises(ValueError, match="joint_acc"):
        ld.locomotion_dynamics(model, model.neutral(), np.zeros(model.nv), np.zeros(model.nv))
    with pytest.raises(ValueError, match="no joint 'tail'"):
        ld.locomotion_dynamics(model, model.neutral(), np.zeros(model.nv), np.zeros(model.nv - 6), passive=["tail"])
