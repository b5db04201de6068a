"""The model's named per-element arrays (locodyn.model.layout) and the joint kinds' modules
(locodyn.model.joints): the packed tables hold what the Model's attributes say, the compiled
accessors read the element they name, and each kind's compiled transform, CasADi twin and
motion subspace agree."""

from __future__ import annotations

import numpy as np
import pytest
from numba import njit

import locodyn as ld
from locodyn.model import layout
from locodyn.model.joints import (
    JOINT_TYPES,
    KINDS,
    base_dexp_inverse,
    base_exp,
    joint_difference,
    joint_integrate,
    joint_transform,
    kind,
    motion_subspace,
)
from locodyn.model.model import spatial_inertia

#: exact identities (copies of the same floats)
EXACT = 0.0
#: a finite-difference derivative against the motion subspace (central differences, step H)
FD_TOL = 1e-8
H = 1e-6
#: the compiled transform against its CasADi twin (the same formulas, different rounding)
TWIN_TOL = 1e-14
#: a kind's integrate ∘ difference round trip, and its chart's exp against scipy's expm
RULE_TOL = 1e-13
#: draws of a joint's random configuration checked against its limits
RANDOM_DRAWS = 200


@pytest.fixture(params=[("free", "branched", 9, 1), ("planar", "chain", 7, 2), ("fixed", "branched", 8, 3)],
                ids=lambda p: f"{p[0]}-{p[1]}")
def model(request, random_model):
    return random_model(*request.param).model


def test_named_arrays_hold_the_model_attributes(model):
    """Every named array equals the Model attribute (or the quantity computed from them) it
    stands for, row by row."""
    a = model.arrays
    nb = model.nbodies
    assert set(a) == set(layout.INT_FIELDS) | set(layout.REAL_FIELDS)
    np.testing.assert_array_equal(a["body_parent"], model.parents)
    np.testing.assert_array_equal(a["joint_kind"], model.joint_types)
    np.testing.assert_array_equal(a["joint_q_start"], model.idx_q)
    np.testing.assert_array_equal(a["joint_v_start"], model.idx_v)
    nq = np.array([JOINT_TYPES[kind(t).name][1] for t in model.joint_types])
    nv = np.array([JOINT_TYPES[kind(t).name][2] for t in model.joint_types])
    np.testing.assert_array_equal(a["joint_nq"], nq)
    np.testing.assert_array_equal(a["joint_nv"], nv)
    np.testing.assert_array_equal(a["P_R_J"], model.placement_rotations.reshape(nb, 9))
    np.testing.assert_array_equal(a["P_p_J"], model.placement_translations)
    np.testing.assert_array_equal(a["joint_axis"], model.axes)
    np.testing.assert_array_equal(a["body_mass"], model.masses)
    np.testing.assert_array_equal(a["body_com"], model.coms)
    for i in range(nb):
        S = np.zeros((6, 6))
        S[:, : nv[i]] = motion_subspace(model.joint_types[i], model.axes[i])
        np.testing.assert_array_equal(a["motion_subspace"][i], S.ravel())
        M = spatial_inertia(model.masses[i], model.coms[i], model.inertias[i])
        np.testing.assert_array_equal(a["spatial_inertia"][i], M.ravel())
        rigid = np.concatenate([[model.masses[i]], model.masses[i] * model.coms[i], M[3:, 3:].ravel()])
        np.testing.assert_array_equal(a["rigid_inertia"][i], rigid)
        identity = np.array_equal(model.placement_rotations[i], np.eye(3))
        assert bool(a["body_flags"][i] & layout.PLACEMENT_ROTATION_IDENTITY) == identity
    assert not any(a[name].flags.writeable for name in a)


@njit(cache=False)
def _read_with_accessors(ints, reals, out_ints, out_reals):
    """Every element through the compiled accessors, into (nb, 8) ints and (nb, 104) reals in the
    order of named_arrays' fields."""
    for i in range(layout.nbodies(ints)):
        out_ints[i, 0] = layout.body_parent(ints, i)
        out_ints[i, 1] = layout.joint_kind(ints, i)
        out_ints[i, 2] = layout.joint_q_start(ints, i)
        out_ints[i, 3] = layout.joint_v_start(ints, i)
        out_ints[i, 4] = layout.joint_nq(ints, i)
        out_ints[i, 5] = layout.joint_nv(ints, i)
        out_ints[i, 6] = layout.body_flags(ints, i)
        out_ints[i, 7] = layout.run_start(ints, i)
        c = 0
        for j in range(9):
            out_reals[i, c] = layout.P_R_J(reals, i, j)
            c += 1
        for k in range(3):
            out_reals[i, c] = layout.P_p_J(reals, i, k)
            c += 1
        for k in range(3):
            out_reals[i, c] = layout.joint_axis(reals, i, k)
            c += 1
        for j in range(36):
            out_reals[i, c] = layout.motion_subspace(reals, i, j)
            c += 1
        for j in range(36):
            out_reals[i, c] = layout.spatial_inertia(reals, i, j)
            c += 1
        out_reals[i, c] = layout.body_mass(reals, i)
        c += 1
        for k in range(3):
            out_reals[i, c] = layout.body_com(reals, i, k)
            c += 1
        for k in range(13):
            out_reals[i, c] = layout.rigid_inertia(reals, i, k)
            c += 1


def test_compiled_accessors_read_the_element_they_name(model):
    """The accessors the kernels use give, element by element, the named arrays of the Python
    side; model_nq / model_nv are the model's sizes."""
    ints, reals = model.kernel_tree
    out_ints = np.empty((model.nbodies, len(layout.INT_FIELDS)), dtype=np.int64)
    out_reals = np.empty((model.nbodies, layout.N_REALS))
    _read_with_accessors(ints, reals, out_ints, out_reals)
    a = model.arrays
    for col, name in enumerate(layout.INT_FIELDS):
        np.testing.assert_array_equal(out_ints[:, col], a[name], err_msg=name)
    expected = np.concatenate([a[name].reshape(model.nbodies, -1) for name in layout.REAL_FIELDS], axis=1)
    np.testing.assert_array_equal(out_reals, expected)
    assert njit(lambda i: layout.model_nq(i))(ints) == model.nq
    assert njit(lambda i: layout.model_nv(i))(ints) == model.nv


def test_registry_names_every_kind_once():
    """Codes, names and sizes: one module per kind, the builder's names, unknown codes refused."""
    assert sorted(KINDS) == list(range(len(KINDS)))
    assert {k.name for k in KINDS.values()} == set(JOINT_TYPES)
    for code, k in KINDS.items():
        assert JOINT_TYPES[k.name] == (code, k.nq, k.nv)
        if k.variable_subspace:  # S(q), k per joint: tests/test_cosserat_segment.py
            assert (k.nq, k.nv) == (0, 0)
            continue
        assert motion_subspace(code, np.array([0.0, 0.0, 1.0])).shape == (6, k.nv)
        assert k.urdf is None or not k.base  # a base has no URDF joint (a ball joint neither)
    with pytest.raises(ValueError, match="unknown joint type code 99"):
        kind(99)


#: the kinds with a constant S, whose registry entries carry their subspace, symbolic transform and
#: compiled rules; the Cosserat segment (S(q), k per joint) is checked in tests/test_cosserat_segment.py
CONSTANT_S_KINDS = sorted(c for c, k in KINDS.items() if not k.variable_subspace)


def _transform(code, axis, q):
    R, p = np.empty((3, 3)), np.empty(3)
    joint_transform(code, axis, q, 0, R, p)
    return R, p


@pytest.mark.parametrize("code", CONSTANT_S_KINDS)
def test_each_kind_transform_matches_its_casadi_twin(code, rng):
    """The compiled transform of a kind equals its symbolic_transform evaluated at the same q."""
    casadi = pytest.importorskip("casadi")
    k = KINDS[code]
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    q = rng.normal(size=max(k.nq, 1))
    if k.name == "free":
        q[3:7] /= np.linalg.norm(q[3:7])
    R, p = _transform(code, axis, q)
    Rs, ps = k.symbolic_transform(axis, casadi.DM(q), 0)
    np.testing.assert_allclose(np.array(casadi.DM(Rs)), R, rtol=0, atol=TWIN_TOL)
    np.testing.assert_allclose(np.array(casadi.DM(ps)).ravel(), p, rtol=0, atol=TWIN_TOL)
    assert np.allclose(R.T @ R, np.eye(3), atol=TWIN_TOL)


@pytest.mark.parametrize("name", ["revolute", "prismatic"])
def test_joint_subspace_is_the_derivative_of_its_transform(name, rng):
    """For the one-dof kinds, (g⁻¹ dg/dq)^∨ = S (the body twist of a unit rate), by central
    differences of the compiled transform."""
    code = JOINT_TYPES[name][0]
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    q0 = rng.normal(size=1)
    R, p = _transform(code, axis, q0)
    Rp, pp = _transform(code, axis, q0 + H)
    Rm, pm = _transform(code, axis, q0 - H)
    dR, dp = (Rp - Rm) / (2 * H), (pp - pm) / (2 * H)
    W = R.T @ dR
    twist = np.concatenate([R.T @ dp, [W[2, 1], W[0, 2], W[1, 0]]])
    np.testing.assert_allclose(twist, motion_subspace(code, axis)[:, 0], rtol=0, atol=FD_TOL)


def test_models_built_with_every_kind_load(rng):
    """A chain with revolute and prismatic joints on each base kind builds and reports its kinds."""
    for base in ("free", "planar", "fixed"):
        b = ld.ModelBuilder(f"kinds_{base}", base=base)
        b.add_base("base", mass=1.0, com=(0, 0, 0), inertia=np.eye(3) * 0.1)
        b.add_body("a", parent="base", joint="revolute", axis=(0, 0, 1), mass=1.0, com=(0.1, 0, 0),
                   inertia=np.eye(3) * 0.01)
        b.add_body("b", parent="a", joint="prismatic", axis=(1, 0, 0), mass=1.0, com=(0.1, 0, 0),
                   inertia=np.eye(3) * 0.01)
        m = b.build()
        assert [KINDS[int(t)].name for t in m.joint_types] == [{"free": "free", "planar": "planar",
                                                                "fixed": "fixed_base"}[base], "revolute", "prismatic"]
        assert m.arrays["joint_nv"].sum() == m.nv


def _pose(code, q):
    """The 4×4 homogeneous matrix of a base kind's coordinates (FREE: p, quaternion; PLANAR: x, y, θ)."""
    T = np.eye(4)
    R, p = _transform(code, np.zeros(3), q)
    T[:3, :3], T[:3, 3] = R, p
    return T


def _twist_matrix(code, theta):
    """θ^ (4, 4) of a base kind's twist: (v, ω) on SE(3), (vx, vy, ω) on SE(2) in the x–y plane."""
    xi = np.zeros(6)
    if KINDS[code].name == "free":
        xi[:] = theta
    else:
        xi[0], xi[1], xi[5] = theta
    v, w = xi[:3], xi[3:]
    X = np.zeros((4, 4))
    X[:3, :3] = [[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]]
    X[:3, 3] = v
    return X


@pytest.mark.parametrize("code", CONSTANT_S_KINDS)
def test_each_kind_carries_a_consistent_integration_rule(code, rng):
    """Each kind's neutral and random configurations have its nq coordinates (a Euclidean joint's
    random one inside its limits); its integrate then difference gives back v dt; integrate with v = 0 is
    the identity, bit for bit."""
    k = KINDS[code]
    lower, upper = -0.4, 0.9
    q_neutral = k.neutral()
    assert q_neutral.shape == (k.nq,)
    q = k.random(rng, lower, upper)
    assert q.shape == (k.nq,)
    if not k.base and k.nq == k.nv:  # a Euclidean joint: uniform in its limits (a ball has none)
        draws = np.concatenate([k.random(rng, lower, upper) for _ in range(RANDOM_DRAWS)])
        assert np.all((lower <= draws) & (draws <= upper))
        # uniform over the whole range: both ends approached (a miss has probability 2 · 0.9^200)
        assert draws.min() < lower + 0.1 * (upper - lower) and draws.max() > upper - 0.1 * (upper - lower)
    v, dt = rng.normal(size=k.nv), 0.37
    q1, back = np.empty(k.nq), np.empty(k.nv)
    joint_integrate(code, q, 0, v, 0, dt, q1)
    joint_difference(code, q, q1, 0, 0, back)
    np.testing.assert_allclose(back, v * dt, rtol=0, atol=RULE_TOL)
    same = np.empty(k.nq)
    joint_integrate(code, q_neutral, 0, np.zeros(k.nv), 0, dt, same)
    np.testing.assert_array_equal(same, q_neutral)


@pytest.mark.parametrize("name", ["free", "planar"])
def test_base_chart_is_the_group_exponential(name, rng):
    """A base kind's chart: exp_step(q_n, Θ) is g_n · expm(Θ^) (scipy's matrix exponential, an
    independent oracle), equal to its own integrate at dt = 1; its dexp⁻¹ at Θ = 0 is the
    identity."""
    from scipy.linalg import expm

    code = JOINT_TYPES[name][0]
    k = KINDS[code]
    q_n = k.random(rng, None, None)
    theta = rng.normal(size=k.nv)
    q, q_integrate = np.empty(k.nq), np.empty(k.nq)
    base_exp(code, q_n, theta, q)
    joint_integrate(code, q_n, 0, theta, 0, 1.0, q_integrate)
    np.testing.assert_allclose(_pose(code, q), _pose(code, q_n) @ expm(_twist_matrix(code, theta)),
                               rtol=0, atol=RULE_TOL)
    np.testing.assert_allclose(q, q_integrate, rtol=0, atol=RULE_TOL)
    eta, rate = rng.normal(size=k.nv), np.empty(k.nv)
    base_dexp_inverse(code, np.zeros(k.nv), eta, rate)
    np.testing.assert_allclose(rate, eta, rtol=0, atol=EXACT)
