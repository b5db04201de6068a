"""The Cosserat segment joint (:mod:`locodyn.model.joints.cosserat_segment`), whose motion
subspace depends on q, on the rigid algorithms (through the state table,
:mod:`locodyn.model.state_table`).

Oracles, each independent of the kernels:

* **Euler–Lagrange from the pose map alone** (CasADi, :mod:`segment_models`, shared with the
  symbolic twin's tests): each body's world pose as a function of the coordinates, written from
  the formulas (Rodrigues' exp for SO(3) and its SE(3) translation for a segment's exp(ℓ ξ^), a
  truncated series for the free base's chart g₀ exp(ζ^)), the body twists by ``jtimes``,
  T = ½ Σ νᵀ I ν, V of gravity; M, h by AD;
* **Pinocchio**: a torsion-only segment with ξ₀ = 0 is a revolute joint about x of angle ℓ q, a
  stretch-only one a prismatic joint along x of ℓ q;
* **the circular arc**: a bend-only segment from ξ₀ = (1, 0, 0, 0, 0, 0) puts its tip at
  (sin θ / κ, (1 − cos θ) / κ) in its bending plane, θ = ℓ κ, down to κ = 0;
* finite differences of g_joint (S(q)) and of S(q(t)) q̇ (Ṡ q̇), at loose named tolerances;
* ABA ∘ RNEA = id; and the refusals of the parts that do not take the kind yet.
"""

from __future__ import annotations

import numpy as np
import pytest

import locodyn as ld
from locodyn.errors import ModelError
from locodyn.model.layout import REAL_FIELDS, N_REALS
from locodyn.model.state_table import state_kernel_data

pytest.importorskip("casadi")  # the Euler–Lagrange oracle (segment_models)
from segment_models import GRAVITY, euler_lagrange, fixed_tree, free_tree, inertia, one_segment  # noqa: E402

#: the kernels against the Euler–Lagrange oracle (float64 both; relative to the largest entry)
EL_TOL = 1e-10
#: aba of the oracle's τ against a (relative; a forward solve: cond(M) ≈ 1e3 here)
ABA_TOL = 1e-11
#: the special cases against Pinocchio (same equations, other operation order); aba's solve 10×
PIN_TOL = 1e-12
#: the arc's tip against its closed form (m)
ARC_TOL = 1e-13
#: aba ∘ rnea = id (relative)
ROUND_TRIP_TOL = 1e-11
#: S(q) against central differences of g_joint (step FD_STEP: truncation and rounding ~1e-11)
FD_S_TOL = 1e-8
#: Ṡ q̇ against central differences of S(q(t)) q̇
FD_BIAS_TOL = 1e-8
FD_STEP = 1e-5
#: random states per model
STATES = 3

@pytest.fixture(scope="module", params=["fixed", "free"])
def model(request):
    return fixed_tree() if request.param == "fixed" else free_tree()


def _states(model, rng):
    for _ in range(STATES):
        q = model.random_configuration(rng)
        q[model.nq_base:] = rng.uniform(-1.0, 1.0, model.nq - model.nq_base)
        yield q, rng.normal(size=model.nv), rng.normal(size=model.nv)


def testeuler_lagrange(model):
    """crba = M, nonlinear_effects = h, generalized_gravity = ∂V/∂x, rnea = M a + h,
    aba = M⁻¹ (τ − h) against Lagrange's equations of the pose map, on trees with segments
    (k = 1, 2, 6, non-trivial ξ₀, in series and after revolute joints, fixed and free base)."""
    rng = np.random.default_rng(7)
    for q, v, a in _states(model, rng):
        M_el, h_el = euler_lagrange(model, q)
        h = h_el(v)
        M = ld.crba(model, q)
        scale_M = np.abs(M_el).max()
        assert np.abs(M - M_el).max() <= EL_TOL * scale_M
        scale = np.abs(M_el @ a).max() + np.abs(h).max()
        assert np.abs(ld.nonlinear_effects(model, q, v) - h).max() <= EL_TOL * scale
        g_el = h_el(np.zeros(model.nv))
        assert np.abs(ld.generalized_gravity(model, q) - g_el).max() <= EL_TOL * np.abs(g_el).max()
        tau_el = M_el @ a + h
        assert np.abs(ld.rnea(model, q, v, a) - tau_el).max() <= EL_TOL * scale
        # forward dynamics of the oracle's τ: v̇ = M⁻¹ (τ − h) = a (the solve loses cond(M) ≈ 1e3 digits)
        assert np.abs(ld.aba(model, q, v, tau_el) - a).max() <= ABA_TOL * np.abs(a).max()


def test_round_trip_and_data(model):
    """aba(rnea(a)) = a; the Data forms give the allocating forms' values bit for bit."""
    rng = np.random.default_rng(3)
    data = ld.Data(model)
    for q, v, a in _states(model, rng):
        tau = ld.rnea(model, q, v, a)
        assert np.abs(ld.aba(model, q, v, tau) - a).max() <= ROUND_TRIP_TOL * np.abs(a).max()
        assert np.array_equal(ld.rnea(model, q, v, a, data=data), tau)
        assert np.array_equal(ld.crba(model, q, data=data), ld.crba(model, q))
        assert np.array_equal(ld.aba(model, q, v, tau, data=data), ld.aba(model, q, v, tau))


def test_kinetic_energy(model):
    """½ vᵀ M v = kinetic_energy (body by body) on the state table."""
    rng = np.random.default_rng(5)
    for q, v, _ in _states(model, rng):
        M = ld.crba(model, q)
        assert abs(ld.kinetic_energy(model, q, v) - 0.5 * v @ M @ v) <= ROUND_TRIP_TOL * abs(v @ M @ v)


# --- finite differences of the formula ------------------------------------------------------


def test_a_segment_carrying_no_inertia_is_a_singular_model_error_naming_it():
    """aba on a segment whose body has no mass: SingularModelError naming the segment joint (the
    error path reads S(q) from the state table), not a bare ZeroDivisionError."""
    b = ld.ModelBuilder("empty", base="fixed", gravity=(0.0, 0.0, -9.81))
    b.add_base("start", mass=0.0)
    b.add_body("tip", parent="start", joint="cosserat_segment", length=0.5, strains=("bend_y", "bend_z"),
               mass=0.0)
    q = np.array([0.3, -0.2])
    with pytest.warns(ld.ModelWarning, match="no mass"):
        model = b.build()
    with pytest.raises(ld.SingularModelError, match="tip"):
        ld.aba(model, q, np.zeros(2), np.zeros(2))


@pytest.mark.parametrize("strains, xi0", [
    (("bend_y", "bend_z"), (1.0, 0, 0, 0, 0, 0)),
    (np.eye(6), (1.0, 0.1, -0.2, 0.3, 0.5, -0.4)),
    (("stretch",), (0.0, 0, 0, 0, 0, 0)),
    (("torsion", "shear_z"), (1.0, 0, 0, 0, 2.5, 0)),
])
def test_subspace_and_bias_by_finite_differences(strains, xi0):
    """S(q) (the body Jacobian of the tip) against central differences of g_joint along q̇, and
    Ṡ q̇ (the state table's bias) against central differences of S(q + t q̇) q̇."""
    m = one_segment(strains, xi0)
    rng = np.random.default_rng(11)
    S_lo, S_hi = REAL_FIELDS["motion_subspace"]
    for _ in range(STATES):
        q = rng.uniform(-1.5, 1.5, m.nq)
        v = rng.normal(size=m.nv)
        H = ld.forward_kinematics(m, q)[1]
        Hp, Hm = ld.forward_kinematics(m, q + FD_STEP * v)[1], ld.forward_kinematics(m, q - FD_STEP * v)[1]
        D = np.linalg.inv(H) @ (Hp - Hm) / (2 * FD_STEP)
        nu_fd = np.r_[D[:3, 3], D[2, 1], D[0, 2], D[1, 0]]
        J = ld.frame_jacobian(m, q, "tip")
        assert np.abs(J @ v - nu_fd).max() <= FD_S_TOL * max(1.0, np.abs(nu_fd).max())
        table = state_kernel_data(m, q, v)[1]
        assert table.shape[1] == N_REALS + 6
        bias = table[1, N_REALS:]
        Sv = lambda t: ld.frame_jacobian(m, q + t * v, "tip") @ v  # noqa: E731
        fd = (Sv(FD_STEP) - Sv(-FD_STEP)) / (2 * FD_STEP)
        assert np.abs(bias - fd).max() <= FD_BIAS_TOL * max(1.0, np.abs(fd).max())
        S = table[1, S_lo:S_hi].reshape(6, 6)[:, : m.nv]
        assert np.abs(S - J).max() <= ROUND_TRIP_TOL * np.abs(S).max()


# --- the analytic arc ------------------------------------------------------------------------


@pytest.mark.parametrize("kappa", [2.3, -0.7, 1e-4, 1e-9, 0.0])
def test_bend_is_a_circular_arc(kappa):
    """A bend-z segment from the straight reference is an arc of curvature κ: tip at
    (sin θ / κ, (1 − cos θ) / κ, 0), rotated by θ = ℓ κ about z; a bend-y one at
    (sin θ / κ, 0, −(1 − cos θ) / κ), rotated by θ about y. κ → 0: the straight segment (ℓ, 0, 0)."""
    ell = 0.6
    th = ell * kappa
    # sin θ / κ = ℓ sinc, (1 − cos θ)/κ = ℓ θ/2 sinc²(θ/2), exact forms regular at κ = 0
    along = ell * np.sinc(th / np.pi)
    across = ell * 0.5 * th * np.sinc(th / (2 * np.pi)) ** 2
    for name, tip, rot in (("bend_z", (along, across, 0.0), [[np.cos(th), -np.sin(th), 0], [np.sin(th), np.cos(th), 0],
                                                               [0, 0, 1]]),
                           ("bend_y", (along, 0.0, -across), [[np.cos(th), 0, np.sin(th)], [0, 1, 0],
                                                               [-np.sin(th), 0, np.cos(th)]])):
        m = one_segment((name,), (1.0, 0, 0, 0, 0, 0), ell)
        H = ld.forward_kinematics(m, np.array([kappa]))[1]
        assert np.abs(H[:3, 3] - tip).max() <= ARC_TOL
        assert np.abs(H[:3, :3] - np.array(rot)).max() <= ARC_TOL


# --- special cases against Pinocchio ---------------------------------------------------------


def _chain(joint, strains=None, base="fixed"):
    """A three-body chain: a revolute joint, then ``joint`` (a segment with ``strains`` and ξ₀ = 0,
    or its rigid twin), then a revolute joint."""
    b = ld.ModelBuilder(f"chain_{joint}", base=base, gravity=GRAVITY)
    b.add_base("hub", mass=1.5, com=(0.02, 0.0, 0.01), inertia=np.diag([0.05, 0.06, 0.07]))
    b.add_body("a", parent="hub", joint="revolute", axis=(0.0, 0.0, 1.0), xyz=(0.2, 0.0, 0.0), **inertia())
    kw = dict(xyz=(0.3, 0.05, 0.0), rpy=(0.2, 0.1, -0.3), **inertia(mass=0.5))
    if joint == "cosserat_segment":
        b.add_body("mid", parent="a", joint=joint, length=0.8, strains=strains, reference_strain=np.zeros(6), **kw)
    else:
        b.add_body("mid", parent="a", joint=joint, axis=(1.0, 0.0, 0.0), **kw)
    b.add_body("c", parent="mid", joint="revolute", axis=(0.0, 1.0, 0.0), xyz=(0.25, 0.0, 0.0), **inertia())
    return b.build()


@pytest.mark.parametrize("strain, rigid", [("torsion", "revolute"), ("stretch", "prismatic")])
@pytest.mark.parametrize("base", ["fixed", "free"])
def test_special_cases_against_pinocchio(strain, rigid, base):
    """A torsion-only segment with ξ₀ = 0 is a revolute joint about x of angle ℓ q, a stretch-only
    one a prismatic joint along x of ℓ q: rnea, crba, aba against Pinocchio's twin of the rigid
    chain, with the chain rule q_pin = ℓ q (τ = ℓ τ_pin, M = L M_pin L, L = diag(1, …, ℓ, …))."""
    pin = pytest.importorskip("pinocchio")
    from locodyn.verify import _pinocchio_twin

    seg, twin = _chain("cosserat_segment", (strain,), base), _chain(rigid, None, base)
    pm, _ = _pinocchio_twin(pin, twin)
    pm.gravity = pin.Motion(np.concatenate([twin.gravity, np.zeros(3)]))
    pd = pm.createData()
    ell = 0.8
    L = np.ones(seg.nv)
    L[seg.idx_v[2]] = ell
    Lq = np.ones(seg.nq)
    Lq[seg.idx_q[2]] = ell
    rng = np.random.default_rng(2)
    for q, v, a in _states(seg, rng):
        qp = q * Lq
        if base == "free":
            qp = np.r_[qp[:3], qp[4:7], qp[3], qp[7:]]
        tau_pin = pin.rnea(pm, pd, qp, v * L, a * L)
        tau = ld.rnea(seg, q, v, a)
        assert np.abs(tau - L * tau_pin).max() <= PIN_TOL * max(1.0, np.abs(tau_pin).max())
        M_pin = pin.crba(pm, pd, qp)
        M_pin = np.triu(M_pin) + np.triu(M_pin, 1).T
        assert np.abs(ld.crba(seg, q) - L[:, None] * M_pin * L[None, :]).max() <= PIN_TOL * np.abs(M_pin).max()
        qdd_pin = pin.aba(pm, pd, qp, v * L, tau_pin)
        assert np.abs(ld.aba(seg, q, v, tau) * L - qdd_pin).max() <= PIN_TOL * 10 * max(1.0, np.abs(qdd_pin).max())


# --- the builder, info, writers and refusals -------------------------------------------------


@pytest.mark.parametrize("kw, message", [
    (dict(length=0.0, strains=("bend_y",)), "length must be a positive number of m"),
    (dict(length=-1.0, strains=("bend_y",)), "length must be a positive number of m"),
    (dict(length=0.3, strains=("bend_x",)), "unknown strain name(s) ['bend_x']"),
    (dict(length=0.3, strains=("bend_y", "bend_y")), "distinct components"),
    (dict(length=0.3, strains=np.ones((6, 2))), "must have full column rank 2, found rank 1"),
    (dict(length=0.3, strains=np.ones((5, 2))), "must have shape (6, k)"),
    (dict(length=0.3), "needs strains"),
    (dict(length=0.3, strains=("torsion",), reference_strain=(1, 0, 0)), "reference_strain"),
])
def test_builder_errors(kw, message):
    b = ld.ModelBuilder("bad", base="fixed")
    b.add_base("root", mass=0.0)
    with pytest.raises(ModelError) as err:
        b.add_body("rod", parent="root", joint="cosserat_segment", mass=1.0, **kw)
    assert "body 'rod'" in str(err.value) and message in str(err.value)


def test_builder_refuses_segment_arguments_on_a_rigid_joint():
    b = ld.ModelBuilder("bad", base="fixed")
    b.add_base("root", mass=0.0)
    with pytest.raises(ModelError, match="body 'link': length and strains belong to a cosserat_segment joint"):
        b.add_body("link", parent="root", joint="revolute", length=0.3, mass=1.0)


def test_model_sizes_integrate_and_info():
    m = fixed_tree()
    assert m.nq == m.nv == 1 + 2 + 6 + 2
    assert np.array_equal(m.neutral(), np.zeros(m.nq))
    q, v = np.arange(m.nq) * 0.25, np.ones(m.nv)  # exact in binary: q + v − q = v
    assert np.array_equal(m.integrate(q, v, 0.5), q + 0.5 * v)
    assert np.array_equal(m.difference(q, q + v), v)
    from locodyn.cli import describe

    text = "\n".join(describe(m))
    assert "joint 'bend' cosserat_segment length 0.4 m, strains bend_y, bend_z, reference strain" in text
    assert "joint 'full' cosserat_segment length 0.25 m, strains stretch, shear_y, shear_z, torsion, bend_y, bend_z" \
        in text
    assert "joint 'twist' cosserat_segment length 0.3 m, strain basis B (6, 2)" in text


def test_writers_refuse():
    from locodyn.model.write_mjcf import mjcf_text
    from locodyn.model.write_urdf import urdf_text

    m = fixed_tree()
    with pytest.raises(ValueError, match="body 'bend' has a cosserat_segment joint, which URDF cannot hold"):
        urdf_text(m)
    with pytest.raises(ValueError, match="body 'bend' has a cosserat_segment joint, which MJCF cannot hold"):
        mjcf_text(m)


def test_unsupported_algorithms_refuse():
    """The parts that do not take a q-dependent S yet refuse such a model, naming the joints and
    what takes them (the symbolic twin: tests/test_symbolic_segment.py; locomotion_dynamics, the
    connections and the batches: tests/test_segment_algorithms.py)."""
    m = free_tree()
    names = "['s1', 's2', 's3']"
    calls = {
        "AttachedRod": lambda: ld.cosserat.AttachedRod(
            m, ld.cosserat.Rod(0.3, radius=0.01, density=1000.0, young=1e6, poisson=0.5,
                               modes={"bend_z": 1}), "s3"),
    }
    for where, call in calls.items():
        with pytest.raises(NotImplementedError) as err:
            call()
        text = str(err.value)
        assert text.startswith(f"{where}: model 'segments_free' has Cosserat segment joints {names}")
        assert "does not support them yet" in text
        assert "locomotion_dynamics, locked_inertia, mechanical_connection" in text
