"""locodyn.Data: the algorithms' data= path and the engine's stage functions, against Pinocchio
(the same random URDF trees, mapped by tests/pinocchio_bridge.py) and the force models' Python
forms; a call on a Data allocates nothing (Numba's runtime counter); bad arguments are named."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest
from numba import njit

pin = pytest.importorskip("pinocchio")

import locodyn as ld  # noqa: E402
from locodyn.algorithms.articulated import articulated_data_kernel  # noqa: E402
from locodyn.algorithms.crba import crba_data_kernel  # noqa: E402
from locodyn.algorithms.rnea import rnea_data_kernel, rnea_kernel  # noqa: E402
from locodyn.forces import Gravity, Ground  # noqa: E402
from pinocchio_bridge import PinocchioTwin  # noqa: E402
from test_sim_allocation import allocations  # noqa: E402

#: relative agreement with Pinocchio (float64, same equations, different operation order)
RTOL = 1e-9
#: ABA∘RNEA = id on a model with added inertia (a solve of a well-conditioned M)
ROUND_TRIP_TOL = 1e-9
#: the compiled force program against the force models' Python forms (test_ground's tolerance)
FORCE_TOL = 1e-12
#: calls made on one Data when counting allocations (and memory)
N_CALLS = 50

CASES = [("free", "chain", 8, 0), ("planar", "branched", 8, 1), ("fixed", "branched", 30, 0), ("free", "branched", 30, 1)]
_twins: dict = {}


MOVING = [c for c in CASES if c[0] != "fixed"]


def _twin(random_model, key) -> PinocchioTwin:
    if key not in _twins:
        case = random_model(*key)
        _twins[key] = PinocchioTwin(case.text, case.model)
    return _twins[key]


@pytest.fixture(params=CASES, ids=[f"{b}-{s}-{n}-s{k}" for b, s, n, k in CASES])
def twin(request, random_model) -> PinocchioTwin:
    return _twin(random_model, request.param)


@pytest.fixture(params=MOVING, ids=[f"{b}-{s}-{n}-s{k}" for b, s, n, k in MOVING])
def moving_twin(request, random_model) -> PinocchioTwin:
    """The cases with a free or planar base (the locomotion problem)."""
    return _twin(random_model, request.param)


def close(ours, theirs, what, rtol=RTOL):
    theirs = np.asarray(theirs, dtype=np.float64)
    err = float(np.max(np.abs(np.asarray(ours) - theirs))) if theirs.size else 0.0
    scale = max(1.0, float(np.max(np.abs(theirs))) if theirs.size else 0.0)
    assert err <= rtol * scale, f"{what}: max error {err:.3e} > {rtol:g} × {scale:.3e}"


def state(model, rng):
    return (model.random_configuration(rng), rng.normal(size=model.nv), rng.normal(size=model.nv),
            rng.normal(size=(model.nbodies, 6)))


# --- the algorithms on a Data -----------------------------------------------------------


def test_rnea_crba_aba_on_data_match_pinocchio(twin, rng):
    m = twin.model
    data = ld.Data(m)
    for _ in range(3):
        q, v, a, fext = state(m, rng)
        tau = ld.rnea(m, q, v, a, data=data)
        assert tau is data.tau
        close(tau, twin.rnea(q, v, a), "rnea on data")
        close(ld.rnea(m, q, v, a, fext, data=data), twin.rnea(q, v, a, fext), "rnea on data with fext")
        M = ld.crba(m, q, data=data)
        assert M is data.M
        close(M, twin.crba(q), "crba on data")
        qdd = ld.aba(m, q, v, a, data=data)
        assert qdd is data.qdd
        close(qdd, twin.aba(q, v, a), "aba on data")
        close(ld.aba(m, q, v, a, fext, data=data), twin.aba(q, v, a, fext), "aba on data with fext")


def test_batched_data_matches_pinocchio(twin, rng):
    m = twin.model
    B = 5
    data = ld.Data(m, batch=B)
    Q = np.array([m.random_configuration(rng) for _ in range(B)])
    V, A = rng.normal(size=(B, m.nv)), rng.normal(size=(B, m.nv))
    assert ld.rnea(m, Q, V, A, data=data) is data.tau
    assert ld.crba(m, Q, data=data) is data.M
    assert ld.aba(m, Q, V, A, data=data) is data.qdd
    for k in range(B):
        close(data.tau[k], twin.rnea(Q[k], V[k], A[k]), f"batched rnea [{k}]")
        close(data.M[k], twin.crba(Q[k]), f"batched crba [{k}]")
        close(data.qdd[k], twin.aba(Q[k], V[k], A[k]), f"batched aba [{k}]")


def test_locomotion_dynamics_on_data_satisfies_pinocchio_rnea(moving_twin, rng):
    """η̇ and the imposed torques from the locomotion algorithm on a Data: Pinocchio's inverse
    dynamics at the resulting v̇ needs no base wrench and exactly those joint torques."""
    twin = moving_twin
    m = twin.model
    data = ld.Data(m)
    nvb = m.nv_base
    for _ in range(2):
        q, v, a, fext = state(m, rng)
        res = ld.locomotion_dynamics(m, q, v, a[nvb:], fext, data=data)
        assert res.acceleration is data.qdd and res.wrenches is data.wrenches
        np.testing.assert_array_equal(res.joint_acc, a[nvb:])  # the imposed joints keep their q̈
        tau_pin = twin.rnea(q, v, data.qdd, fext)
        close(tau_pin[:nvb], np.zeros(nvb), "base wrench of the locomotion solution", rtol=RTOL * max(1.0, np.abs(tau_pin).max()))
        close(res.tau, tau_pin[nvb:], "imposed joint torques")


def test_data_with_added_inertia_inverts(rng):
    """On a model with added inertias, aba(rnea(a)) = a and M a = rnea(a) − rnea(0) on a Data."""
    m = ld.load("snake3d", n_links=4)
    A = np.diag([0.3, 0.5, 0.7, 0.01, 0.02, 0.03])
    m = m.with_added_inertia({name: A for name in m.body_names[1:]})
    data = ld.Data(m)
    q, v, a, _ = state(m, rng)
    tau = ld.rnea(m, q, v, a, data=data).copy()
    close(ld.aba(m, q, v, tau, data=data), a, "aba∘rnea on a Data", rtol=ROUND_TRIP_TOL)
    bias = ld.rnea(m, q, v, np.zeros(m.nv), data=data).copy()
    close(ld.crba(m, q, data=data) @ a, tau - bias, "M a on a Data", rtol=ROUND_TRIP_TOL)


# --- the engine's stages ----------------------------------------------------------------


def test_engine_kinematics_matches_pinocchio(twin, rng):
    m = twin.model
    data = ld.Data(m)
    q, v, _, _ = state(m, rng)
    data.q[:], data.v[:] = q, v
    ld.engine.kinematics(m, data)
    pin.forwardKinematics(twin.pm, twin.pd, twin.q_to_pin(q), twin.v_to_pin(v))
    for i, j in enumerate(twin.body_joint):
        H = twin.pd.oMi[int(j)].homogeneous
        close(data.W_R_B[i], H[:3, :3], f"W_R_B[{i}]")
        close(data.W_p_B[i], H[:3, 3], f"W_p_B[{i}]")
        if j > 0:
            close(data.B_v_B[i], twin.pd.v[int(j)].vector, f"B_v_B[{i}]")


def test_engine_articulated_all_passive_is_pinocchio_aba(twin, rng):
    m = twin.model
    q, v, a, fext = state(m, rng)
    free = ld.Data(m)
    free.q[:], free.v[:], free.tau_in[:], free.fext[:] = q, v, a, fext
    ld.engine.kinematics(m, free)
    ld.engine.articulated(m, free)
    close(free.qdd, twin.aba(q, v, a, fext), "articulated stage, all passive")


def test_engine_articulated_all_imposed_satisfies_pinocchio_rnea(moving_twin, rng):
    """Every joint imposed: Pinocchio's RNEA at the v̇ found needs no base wrench and exactly
    the torques found."""
    twin = moving_twin
    m = twin.model
    q, v, a, _ = state(m, rng)
    nvb = m.nv_base
    loco = ld.Data(m, imposed="all")
    loco.q[:], loco.v[:], loco.qdd_in[nvb:] = q, v, a[nvb:]
    ld.engine.kinematics(m, loco)
    ld.engine.articulated(m, loco, use_fext=False)
    tau_pin = twin.rnea(q, v, loco.qdd)
    close(loco.qdd[nvb:], a[nvb:], "imposed accelerations kept")
    close(tau_pin[:nvb], np.zeros(nvb), "base wrench", rtol=RTOL * max(1.0, np.abs(tau_pin).max()))
    close(loco.tau[nvb:], tau_pin[nvb:], "imposed torques")


def test_engine_forces_match_the_python_forms():
    """A snake resting in the ground, sliding: the compiled program on the Data's kinematics equals
    the force models' Python forms (wrenches and potential) at the same pose and twists."""
    m = ld.load("snake_ground", n_links=4)
    models = [Ground(2000.0, 10.0, 0.4), Gravity()]
    data = ld.Data(m, forces=models)
    q = m.neutral()
    q[2] = 0.008  # the capsules sink into the ground
    v = np.zeros(m.nv)
    v[0], v[1], v[5], v[6:] = 0.3, -0.1, 0.2, 0.5
    data.q[:], data.v[:] = q, v
    ld.engine.kinematics(m, data)
    ld.engine.forces(m, data, 0.25)
    H = ld.forward_kinematics(m, q)
    expected = sum(f.wrenches(m, 0.25, H, data.B_v_B) for f in models)
    assert np.abs(expected).max() > 1.0, "the case has no contact force"
    close(data.fext, expected, "engine.forces vs Python forms", rtol=FORCE_TOL)
    close(data.energy[0], sum(f.potential_energy(m, 0.25, H) for f in models), "potential", rtol=FORCE_TOL)
    assert data.contacts.shape[0] == len(models[0].contact_names(m))


# --- no allocation ------------------------------------------------------------------------
#
# A call from Python unboxes each array argument into one NRT meminfo (a 3-array njit function
# counts 3 per call): the counter cannot tell those from the arrays a kernel allocates. So the
# kernels behind data= are counted when called from compiled code (N and 2N calls must allocate
# the same), and the public calls by the memory numpy reports to tracemalloc.


@njit
def _drive(n, m_ints, m_reals, gravity, q, v, a, fext, data_arrays, plain):
    tau, M, qdd, R_r, rows_r, R_c, rows_c, passive, R_a, rows_a, IA, rigid = data_arrays
    for _ in range(n):
        if plain:
            rnea_kernel(m_ints, m_reals, gravity, q, v, a, fext, tau, None)
        else:
            rnea_data_kernel(m_ints, m_reals, gravity, q, v, a, fext, tau, R_r, rows_r, None)
            crba_data_kernel(m_ints, m_reals, q, M, R_c, rows_c, None)
            for outputs in (False, True):
                articulated_data_kernel(m_ints, m_reals, gravity, q, v, a, a, passive, fext, qdd, tau, fext, outputs,
                                        R_a, rows_a, IA, rigid, None)


def test_kernels_on_a_data_allocate_nothing(rng):
    m = ld.load("snake3d", n_links=6)
    q, v, a, fext = state(m, rng)
    d = ld.Data(m)
    arrays = (d.tau, d.M, d.qdd, *d.rnea_scratch, *d.crba_scratch, d.all_passive, *d.articulated_scratch)
    args = (*m.kernel_data, q, v, a, fext, arrays)

    def count(n, plain):
        _drive(1, *args, plain)  # compiled, and the first call's unboxing out of the count
        return allocations(lambda: _drive(n, *args, plain))

    assert count(2 * N_CALLS, True) - count(N_CALLS, True) >= N_CALLS, "the counter misses rnea's scratch"
    assert count(2 * N_CALLS, False) == count(N_CALLS, False)


def test_public_calls_on_a_data_allocate_no_array(rng):
    """The peak of numpy's traced memory over repeated data= calls stays below one output array
    of the model (a 20-link snake: M is 26 × 26 float64, 5.4 kB), which the plain calls reach."""
    m = ld.load("snake3d", n_links=20)
    q, v, a, fext = state(m, rng)
    data = ld.Data(m)
    joint_acc = a[m.nv_base:]

    def on_data():
        for _ in range(N_CALLS):
            ld.rnea(m, q, v, a, data=data)
            ld.rnea(m, q, v, a, fext, data=data)
            ld.crba(m, q, data=data)
            ld.aba(m, q, v, a, data=data)
            ld.locomotion_dynamics(m, q, v, joint_acc, data=data)

    def plain():
        ld.crba(m, q)

    def peak(run):
        run()  # compiled, caches filled
        tracemalloc.start()
        try:
            run()
            current, top = tracemalloc.get_traced_memory()
            return top - current
        finally:
            tracemalloc.stop()

    one_matrix = m.nv * m.nv * 8
    assert peak(plain) >= one_matrix, "tracemalloc does not see numpy's allocations"
    assert peak(on_data) < one_matrix / 4


# --- bad arguments -----------------------------------------------------------------------


def test_bad_arguments_are_named():
    m = ld.load("snake3d", n_links=3)
    other = ld.load("snake3d", n_links=4)
    q, v = m.neutral(), np.zeros(m.nv)
    with pytest.raises(ValueError, match=r"rnea: data was made for model .* not for the model"):
        ld.rnea(other, other.neutral(), np.zeros(other.nv), np.zeros(other.nv), data=ld.Data(m))
    with pytest.raises(ValueError, match=r"q: expected shape \(\d+,\)"):
        ld.rnea(m, q[:-1], v, v, data=ld.Data(m))
    with pytest.raises(ValueError, match=r"q: expected shape \(3, \d+\)"):
        ld.crba(m, q, data=ld.Data(m, batch=3))
    with pytest.raises(ValueError, match="takes a one-state Data"):
        ld.engine.kinematics(m, ld.Data(m, batch=2))
    with pytest.raises(ValueError, match="one-state Data"):
        ld.locomotion_dynamics(m, q, v, v[6:], data=ld.Data(m, batch=2))
    for bad in (0, -1, 2.5, True):
        with pytest.raises(ValueError, match="batch must be None"):
            ld.Data(m, batch=bad)
    with pytest.raises(TypeError, match="expected a locodyn Model"):
        ld.Data("snake3d")
    with pytest.raises(TypeError, match="compiled force models"):
        ld.Data(m, forces=[lambda t, H, V: np.zeros((m.nbodies, 6))])
    with pytest.raises(ValueError, match="imposed names a joint 'elbow'"):
        ld.Data(m, imposed=["elbow"])
