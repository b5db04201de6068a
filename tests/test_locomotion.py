"""The recursive Newton–Euler locomotion algorithm against independent oracles.

Oracles: the constrained block solve of M(q) v̇ + b(q, v) = Sᵀτ + Jᵀf_ext built from CRBA and
RNEA (the Lagrangian form of the same dynamics, computed by different recursions), Pinocchio's
RNEA for the torques and the joint wrenches (``data.f``) once the base acceleration is known,
and the Poincaré equations of the free base (zero base wrench).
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


@pytest.mark.parametrize("base", ["free", "planar"])
def test_base_wrench_vanishes_and_torques_match_pinocchio(random_model, rng, base):
    """With η̇ from the algorithm, Pinocchio's RNEA needs no base wrench (Poincaré equations of
    the reference body) and gives the same joint torques and joint wrenches (data.f)."""
    case = random_model(base, "branched", 12, 4)
    model = case.model
    twin = PinocchioTwin(case.text, model)
    q = model.random_configuration(rng)
    v = rng.normal(size=model.nv)
    fext = rng.normal(size=(model.nbodies, 6))
    res = ld.locomotion_dynamics(model, q, v, rng.normal(size=model.nv - model.nv_base), fext=fext)
    tau_pin = twin.rnea(q, v, res.acceleration, fext)
    scale = _scale(tau_pin)
    assert np.max(np.abs(tau_pin[: model.nv_base])) <= EXACT_TOL * scale
    assert np.max(np.abs(tau_pin[model.nv_base:] - res.tau)) <= EXACT_TOL * scale
    for i, jid in enumerate(twin.body_joint):
        f_pin = twin.pd.f[int(jid)].vector
        assert np.max(np.abs(res.wrenches[i] - f_pin)) <= EXACT_TOL * scale
    if base == "free":
        assert np.max(np.abs(res.wrenches[0])) <= EXACT_TOL * scale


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
