"""The rigid-body algorithms against Pinocchio on random URDF trees.

Each case writes a random tree (tests/random_urdf.py), reads it with ``locodyn.load_urdf`` and
with Pinocchio's URDF parser (tests/pinocchio_bridge.py maps the coordinates by joint name), and
compares the two on random states: inverse and forward dynamics with and without external
wrenches, the mass matrix, nonlinear effects, gravity, kinematics, frame Jacobians in the three
references, centre of mass, centroidal momentum and its matrix, energies, and the configuration
space operations integrate / difference; and the dynamics of a planar base under gravity in
(and oblique to) its plane.

Agreement: max|ours − Pinocchio| ≤ RTOL · max(1, max|Pinocchio|).
"""

from __future__ import annotations

import numpy as np
import pytest

pin = pytest.importorskip("pinocchio")

import locodyn as ld  # noqa: E402
from locodyn.model.joints import PRISMATIC, REVOLUTE  # noqa: E402
from pinocchio_bridge import PinocchioTwin  # noqa: E402

#: relative agreement with Pinocchio (float64, same equations, different operation order)
RTOL = 1e-9
#: symmetry of M to rounding (a multi-dof base block S^T I^c S is summed in two orders)
SYM_TOL = 1e-15
#: random states drawn per case and per test
N_STATES = 3

BASES = ("fixed", "free", "planar")
SHAPES = ("chain", "branched")
SIZES = (2, 8, 30)
SEEDS = (0, 1)
CASES = [(b, s, n, seed) for b in BASES for s in SHAPES for n in SIZES for seed in SEEDS]
CASE_IDS = [f"{b}-{s}-{n}-s{seed}" for b, s, n, seed in CASES]

_twins: dict = {}


@pytest.fixture(params=CASES, ids=CASE_IDS)
def twin(request, random_model) -> PinocchioTwin:
    """The locodyn model of a random case and its Pinocchio twin (cached per session)."""
    case = random_model(*request.param)
    if request.param not in _twins:
        _twins[request.param] = PinocchioTwin(case.text, case.model)
    return _twins[request.param]


def assert_close(ours, theirs, what: str, rtol: float = RTOL):
    """max|ours − theirs| ≤ rtol · max(1, max|theirs|); ours must be float64 of the same shape."""
    ours = np.asarray(ours)
    theirs = np.asarray(theirs, dtype=np.float64)
    assert ours.dtype == np.float64, f"{what}: dtype {ours.dtype}, expected float64"
    assert ours.shape == theirs.shape, f"{what}: shape {ours.shape}, Pinocchio's {theirs.shape}"
    err = float(np.max(np.abs(ours - theirs))) if ours.size else 0.0
    scale = max(1.0, float(np.max(np.abs(theirs))) if theirs.size else 0.0)
    assert err <= rtol * scale, f"{what}: max error {err:.3e} > {rtol:g} × {scale:.3e}"


def states(model, rng, n=N_STATES):
    """n random (q, v, a, tau, fext): q from random_configuration, the rest standard normal."""
    for _ in range(n):
        yield (model.random_configuration(rng), rng.normal(size=model.nv), rng.normal(size=model.nv),
               rng.normal(size=model.nv), rng.normal(size=(model.nbodies, 6)))


# --- the parametrisation is not vacuous ------------------------------------------------


def test_cases_cover_merged_frames_and_every_joint_type(random_model):
    """Some cases have links merged by fixed joints (extra frames), and prismatic joints."""
    models = [random_model(*c).model for c in CASES]
    assert any(len(m.frame_names) > m.nbodies for m in models)
    types = set(np.concatenate([m.joint_types[1:] for m in models]).tolist())
    assert types == {REVOLUTE, PRISMATIC}
    assert max(m.nbodies for m in models) >= 20


def test_coordinate_maps_round_trip(twin, rng):
    """q ↦ Pinocchio ↦ q and v ↦ Pinocchio ↦ v are identities (a bijection by joint name)."""
    m = twin.model
    for q, v, *_ in states(m, rng):
        q_back = twin.q_from_pin(twin.q_to_pin(q))
        np.testing.assert_array_equal(q_back[m.nq_base:], q[m.nq_base:])
        assert_close(q_back, q, "q round trip", rtol=1e-15)
        np.testing.assert_array_equal(twin.v_from_pin(twin.v_to_pin(v)), v)


# --- dynamics ------------------------------------------------------------------------


def test_rnea(twin, rng):
    m = twin.model
    for q, v, a, _, fext in states(m, rng):
        assert_close(ld.rnea(m, q, v, a), twin.rnea(q, v, a), "rnea")
        assert_close(ld.rnea(m, q, v, a, fext), twin.rnea(q, v, a, fext), "rnea with fext")


def test_crba_full_symmetric(twin, rng):
    m = twin.model
    for q, *_ in states(m, rng):
        M = ld.crba(m, q)
        assert_close(M, twin.crba(q), "crba")
        assert_close(M, M.T, "crba symmetry", rtol=SYM_TOL)


def test_nonlinear_effects_and_gravity(twin, rng):
    m = twin.model
    for q, v, *_ in states(m, rng):
        assert_close(ld.nonlinear_effects(m, q, v), twin.nonlinear_effects(q, v), "nonlinear_effects")
        assert_close(ld.generalized_gravity(m, q), twin.generalized_gravity(q), "generalized_gravity")


def test_aba(twin, rng):
    m = twin.model
    for q, v, _, tau, fext in states(m, rng):
        assert_close(ld.aba(m, q, v, tau), twin.aba(q, v, tau), "aba")
        assert_close(ld.aba(m, q, v, tau, fext), twin.aba(q, v, tau, fext), "aba with fext")


#: gravity in the plane of a planar base, and one oblique to it (the CASES put it normal to the
#: plane, where the base rows of g(q) vanish)
PLANAR_GRAVITIES = [(0.0, -9.81, 0.0), (3.0, -9.0, 0.0), (2.0, -6.0, -7.0)]
PLANAR_TREES = [(s, n, seed) for s in SHAPES for n in (8, 30) for seed in (0,)]


@pytest.mark.parametrize("gravity", PLANAR_GRAVITIES, ids=["in-plane-y", "in-plane-xy", "oblique"])
@pytest.mark.parametrize("shape,nb,seed", PLANAR_TREES)
def test_planar_base_gravity_in_plane(random_model, rng, shape, nb, seed, gravity):
    """rnea, crba, aba (with and without external wrenches), nonlinear effects, generalized
    gravity and potential energy of a planar base under gravity in its plane."""
    case = random_model("planar", shape, nb, seed, gravity=gravity)
    m = case.model
    twin = PinocchioTwin(case.text, m)
    for q, v, a, tau, fext in states(m, rng):
        g = twin.generalized_gravity(q)
        assert np.abs(g[:2]).max() > 1.0  # gravity pushes the base in its plane
        assert_close(ld.generalized_gravity(m, q), g, "generalized_gravity")
        assert_close(ld.nonlinear_effects(m, q, v), twin.nonlinear_effects(q, v), "nonlinear_effects")
        assert_close(ld.rnea(m, q, v, a), twin.rnea(q, v, a), "rnea")
        assert_close(ld.rnea(m, q, v, a, fext), twin.rnea(q, v, a, fext), "rnea with fext")
        assert_close(ld.crba(m, q), twin.crba(q), "crba")
        assert_close(ld.aba(m, q, v, tau), twin.aba(q, v, tau), "aba")
        assert_close(ld.aba(m, q, v, tau, fext), twin.aba(q, v, tau, fext), "aba with fext")
        assert_close(ld.potential_energy(m, q), twin.potential_energy(q), "potential_energy")


# --- kinematics ----------------------------------------------------------------------


def test_forward_kinematics_and_frame_poses(twin, rng):
    """Body poses (data.oMi) and every frame's pose (data.oMf), merged links included."""
    m = twin.model
    for q, *_ in states(m, rng):
        assert_close(ld.forward_kinematics(m, q), twin.body_poses(q), "forward_kinematics")
        for name in m.frame_names:
            assert_close(ld.frame_pose(m, q, name), twin.frame_pose(q, name), f"frame_pose {name}")


@pytest.mark.parametrize("reference", ["body", "world", "world_aligned"])
def test_frame_jacobians(twin, rng, reference):
    """J of every frame (merged links included) against computeFrameJacobian with
    LOCAL / WORLD / LOCAL_WORLD_ALIGNED."""
    m = twin.model
    for q, *_ in states(m, rng, n=2):
        for name in m.frame_names:
            assert_close(ld.frame_jacobian(m, q, name, reference), twin.frame_jacobian(q, name, reference),
                         f"frame_jacobian {name} {reference}")


# --- centroidal quantities and energies ----------------------------------------------


def test_center_of_mass_and_centroidal_momentum(twin, rng):
    """CoM (world), h_G (linear, angular about the CoM, world axes) and A_G, against
    centerOfMass / computeCentroidalMomentum / computeCentroidalMap."""
    m = twin.model
    for q, v, *_ in states(m, rng):
        c, hg, Ag = twin.centroidal(q, v)
        assert_close(ld.center_of_mass(m, q), c, "center_of_mass")
        assert_close(ld.centroidal_momentum(m, q, v), hg, "centroidal_momentum")
        h, A = ld.centroidal_momentum_matrix(m, q, v)
        assert_close(h, hg, "centroidal_momentum_matrix h")
        assert_close(A, Ag, "centroidal_momentum_matrix A")


def test_energies(twin, rng):
    m = twin.model
    for q, v, *_ in states(m, rng):
        assert_close(ld.kinetic_energy(m, q, v), twin.kinetic_energy(q, v), "kinetic_energy")
        assert_close(ld.potential_energy(m, q), twin.potential_energy(q), "potential_energy")


# --- configuration space ---------------------------------------------------------------


def test_integrate_and_difference(twin, rng):
    """model.integrate(q, v, dt) = pin.integrate(q, v dt) (exponential map on the base, body
    twist), model.difference = pin.difference."""
    m = twin.model
    for q0, v, *_ in states(m, rng):
        dt = 0.7
        q1 = m.integrate(q0, v, dt)
        q1_pin = pin.integrate(twin.pm, twin.q_to_pin(q0), twin.v_to_pin(v) * dt)
        assert_close(twin.q_to_pin(q1), q1_pin, "integrate")
        q2 = m.random_configuration(rng)
        d_pin = pin.difference(twin.pm, twin.q_to_pin(q0), twin.q_to_pin(q2))
        assert_close(m.difference(q0, q2), twin.v_from_pin(d_pin), "difference")
