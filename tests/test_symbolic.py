"""The CasADi twin (locodyn.symbolic) against the numeric core, finite differences and exact
identities, on random URDF trees with fixed, free and planar bases.

Oracles: the Numba kernels of locodyn.algorithms (an independent implementation, itself checked
against Pinocchio) for values; central finite differences of those numeric kernels for the
CasADi derivatives; ∂τ/∂a = M(q) and ∂aba/∂τ = M(q)⁻¹ with M from the numeric CRBA; the tangent
map T = ∂(q ⊕ δ)/∂δ written analytically, against differences through model.integrate.

Free-base derivatives with respect to q are taken, as CasADi sees them, with respect to the
four raw quaternion entries at a unit quaternion: both the numeric and the symbolic code
normalise the quaternion before use, so both define the same smooth map in a neighbourhood of
the unit sphere, and central differences of the numeric code along each q entry are valid.
"""

import subprocess
import sys

import casadi as ca
import numpy as np
import pytest
from random_urdf import random_urdf

import locodyn
import locodyn.symbolic as sym
from numdiff import central_difference

#: symbolic vs numeric values (float64 evaluations of the same equations), relative to the magnitude
EQ_TOL = 1e-10
#: exact identities (∂τ/∂a = M, M ∂aba/∂τ = I), relative to the magnitude
IDENTITY_TOL = 1e-10
#: CasADi Jacobians vs central differences, relative to the magnitude. Along q the step FD_STEP
#: balances truncation O(h²) and rounding O(ε/h); τ and v̇ are polynomials of degree ≤ 2 in
#: (v, a, τ, fext), for which central differences are exact up to rounding at any step, so
#: those directions take the larger FD_STEP_POLY. Worst errors observed: ~2e-9.
FD_STEP = 1e-5
FD_STEP_POLY = 1e-2
FD_TOL = 1e-7
#: saved and loaded Functions evaluate the same serialized graph
SAVE_TOL = 0.0
N_STATES = 3
REFERENCES = ("body", "world", "world_aligned")

# (base, number of URDF links, branched, seed); URDF fixed joints become frames of their parent
SPECS = [
    ("fixed", 6, False, 1),
    ("fixed", 12, True, 2),
    ("free", 1, False, 3),
    ("free", 5, False, 4),
    ("free", 15, True, 5),
    ("planar", 8, False, 6),
    ("planar", 11, True, 7),
]
IDS = [f"{b}-{n}-{'tree' if br else 'chain'}" for b, n, br, _ in SPECS]


FREE = [(spec, name) for spec, name in zip(SPECS, IDS) if spec[0] == "free"]


def _load(spec, tmp_path_factory):
    base, n, branched, seed = spec
    path = tmp_path_factory.mktemp("urdf") / f"{base}_{n}.urdf"
    path.write_text(random_urdf(np.random.default_rng(seed), n, branched=branched))
    return locodyn.load_urdf(str(path), base=base)


@pytest.fixture(scope="module", params=SPECS, ids=IDS)
def model(request, tmp_path_factory):
    return _load(request.param, tmp_path_factory)


@pytest.fixture(scope="module", params=[s for s, _ in FREE], ids=[n for _, n in FREE])
def free_model(request, tmp_path_factory):
    return _load(request.param, tmp_path_factory)


def _states(model, seed=0):
    """N_STATES random (q, v, a, fext) with q normalised and every entry of v, a, fext ~ N(0, 1)."""
    rng = np.random.default_rng(seed)
    return [(model.random_configuration(rng), rng.normal(size=model.nv), rng.normal(size=model.nv),
             rng.normal(size=(model.nbodies, 6))) for _ in range(N_STATES)]


def _np(x):
    return np.array(ca.DM(x).full())


def assert_close(found, expected, tol, what, allow_zero=False):
    """max |found − expected| ≤ tol · max(1, max |expected|); ``expected`` must be non-zero
    unless ``allow_zero`` (a quantity that is zero by the physics of that model)."""
    found, expected = np.asarray(found), np.asarray(expected)
    assert found.shape == expected.shape, what
    assert allow_zero or np.any(expected != 0.0), f"{what}: vacuous comparison, the expected value is zero"
    scale = max(1.0, np.abs(expected).max())
    err = np.abs(found - expected).max()
    assert err <= tol * scale, f"{what}: max error {err:.3e} > {tol:.0e} × {scale:.3g}"


def _moving_frame(model):
    """The last frame that moves with q (not on the root of a fixed-base tree)."""
    moving = [n for n, b in zip(model.frame_names, model.frame_bodies) if model.base != "fixed" or b != 0]
    return moving[-1]


def _central_difference(fun, x, h=FD_STEP):
    return central_difference(fun, x, h)


def _jacobians(f, wrt):
    """A Function of f's inputs giving ∂(first output)/∂(each input named in ``wrt``)."""
    syms = [ca.SX.sym(n, f.size1_in(i), f.size2_in(i)) for i, n in enumerate(f.name_in())]
    out = f(*syms)
    out = out[0] if isinstance(out, (list, tuple)) else out
    outs = [ca.jacobian(ca.vec(out), syms[f.name_in().index(n)]) for n in wrt]
    return ca.Function(f.name() + "_jac", syms, outs)


# --- values equal the numeric core --------------------------------------------------


def test_rnea_matches_numeric(model):
    f, fe = sym.rnea(model), sym.rnea(model, fext=True)
    assert (f.name_in(), f.name_out()) == (["q", "v", "a"], ["tau"])
    assert fe.name_in() == ["q", "v", "a", "fext"] and fe.size_in(3) == (model.nbodies, 6)
    for q, v, a, fext in _states(model):
        assert_close(_np(f(q, v, a)).ravel(), locodyn.rnea(model, q, v, a), EQ_TOL, "rnea")
        assert_close(_np(fe(q, v, a, fext)).ravel(), locodyn.rnea(model, q, v, a, fext), EQ_TOL, "rnea fext")


def test_nonlinear_effects_and_gravity_match_numeric(model):
    nle, grav = sym.nonlinear_effects(model), sym.generalized_gravity(model)
    assert (nle.name_in(), nle.name_out(), grav.name_in(), grav.name_out()) == (["q", "v"], ["nle"], ["q"], ["g"])
    for q, v, _, _ in _states(model):
        assert_close(_np(nle(q, v)).ravel(), locodyn.nonlinear_effects(model, q, v), EQ_TOL, "nle")
        assert_close(_np(grav(q)).ravel(), locodyn.generalized_gravity(model, q), EQ_TOL, "gravity")


def test_crba_matches_numeric(model):
    f = sym.crba(model)
    assert (f.name_in(), f.name_out()) == (["q"], ["M"])
    for q, _, _, _ in _states(model):
        assert_close(_np(f(q)), locodyn.crba(model, q), EQ_TOL, "crba")


def test_aba_matches_numeric_and_inverts_rnea(model):
    f, fe, rnea_fe = sym.aba(model), sym.aba(model, fext=True), sym.rnea(model, fext=True)
    assert (f.name_in(), f.name_out()) == (["q", "v", "tau"], ["a"])
    assert fe.name_in() == ["q", "v", "tau", "fext"]
    for q, v, a, fext in _states(model):
        tau = 5.0 * a
        assert_close(_np(f(q, v, tau)).ravel(), locodyn.aba(model, q, v, tau), EQ_TOL, "aba")
        assert_close(_np(fe(q, v, tau, fext)).ravel(), locodyn.aba(model, q, v, tau, fext), EQ_TOL, "aba fext")
        # forward ∘ inverse dynamics = identity, composed symbolically
        assert_close(_np(fe(q, v, rnea_fe(q, v, a, fext), fext)).ravel(), a, EQ_TOL, "aba ∘ rnea")


def test_forward_kinematics_matches_frame_pose(model):
    # every frame: body frames and the frames of URDF links merged by fixed joints
    states = _states(model)
    for name in model.frame_names:
        f = sym.forward_kinematics(model, name)
        assert (f.name_in(), f.name_out(), f.size_out(0)) == (["q"], ["W_H_F"], (4, 4))
        for q, _, _, _ in states:
            assert_close(_np(f(q)), locodyn.frame_pose(model, q, name), EQ_TOL, f"pose of {name}")
    assert sym.forward_kinematics(model, len(model.frame_names) - 1).name().endswith(model.frame_names[-1])


def test_frame_jacobian_matches_numeric(model):
    frames = {model.frame_names[-1], _moving_frame(model), model.body_names[-1], model.body_names[0]}
    for name in frames:
        for ref in REFERENCES:
            f = sym.frame_jacobian(model, name, ref)
            assert f.size_out(0) == (6, model.nv)
            # a frame on the root of a fixed-base tree does not move: J = 0 there
            on_fixed_root = model.base == "fixed" and model.frame_bodies[model.frame_index(name)] == 0
            for q, _, _, _ in _states(model):
                assert_close(_np(f(q)), locodyn.frame_jacobian(model, q, name, ref), EQ_TOL,
                             f"J of {name} ({ref})", allow_zero=on_fixed_root)


#: scales of the base quaternion for the normalisation test (a quaternion off the unit sphere)
QUAT_SCALES = (0.6, 1.7)


@pytest.mark.parametrize("scale", QUAT_SCALES)
def test_non_unit_base_quaternion_is_normalised(free_model, scale):
    """The twin at a scaled base quaternion equals the numeric core at the unit one: both treat q
    through R(q/|q|) (the derivative tests rely on this), and every value test above is at |q| = 1."""
    model = free_model
    f_rnea, f_crba, f_aba = sym.rnea(model), sym.crba(model), sym.aba(model)
    f_pose = sym.forward_kinematics(model, _moving_frame(model))
    for q, v, a, _ in _states(model):
        q_off = q.copy()
        q_off[3:7] *= scale
        assert_close(_np(f_rnea(q_off, v, a)).ravel(), locodyn.rnea(model, q, v, a), EQ_TOL, "rnea off |q| = 1")
        assert_close(_np(f_crba(q_off)), locodyn.crba(model, q), EQ_TOL, "crba off |q| = 1")
        assert_close(_np(f_aba(q_off, v, a)).ravel(), locodyn.aba(model, q, v, a), EQ_TOL, "aba off |q| = 1")
        assert_close(_np(f_pose(q_off)), locodyn.frame_pose(model, q, _moving_frame(model)), EQ_TOL,
                     "pose off |q| = 1")


# --- exact derivatives ----------------------------------------------------------------


def test_aba_derivatives_match_finite_differences(model):
    J = _jacobians(sym.aba(model), ["q", "v", "tau"])
    for q, v, a, _ in _states(model, seed=1):
        tau = 5.0 * a
        Jq, Jv, Jtau = (_np(x) for x in J(q, v, tau))
        assert_close(Jq, _central_difference(lambda x: locodyn.aba(model, x, v, tau), q), FD_TOL, "∂aba/∂q")
        assert_close(Jv, _central_difference(lambda x: locodyn.aba(model, q, x, tau), v, FD_STEP_POLY),
                     FD_TOL, "∂aba/∂v")
        # ∂aba/∂τ = M(q)⁻¹ exactly: M ∂aba/∂τ = I, with M from the numeric CRBA
        assert_close(locodyn.crba(model, q) @ Jtau, np.eye(model.nv), IDENTITY_TOL, "M ∂aba/∂τ")


def test_rnea_derivatives_match_finite_differences(model):
    J = _jacobians(sym.rnea(model, fext=True), ["q", "v", "a", "fext"])
    for q, v, a, fext in _states(model, seed=2):
        Jq, Jv, Ja, Jf = (_np(x) for x in J(q, v, a, fext))
        assert_close(Jq, _central_difference(lambda x: locodyn.rnea(model, x, v, a, fext), q), FD_TOL, "∂τ/∂q")
        assert_close(Jv, _central_difference(lambda x: locodyn.rnea(model, q, x, a, fext), v, FD_STEP_POLY),
                     FD_TOL, "∂τ/∂v")
        # ∂τ/∂a = M(q) exactly, against the numeric CRBA
        assert_close(Ja, locodyn.crba(model, q), IDENTITY_TOL, "∂τ/∂a")
        # CasADi vectorises an (nb, 6) input column-major: entry (i, c) is column c·nb + i
        fd = _central_difference(
            lambda x: locodyn.rnea(model, q, v, a, x.reshape(6, model.nbodies).T), fext.T.ravel(), FD_STEP_POLY)
        assert_close(Jf, fd, FD_TOL, "∂τ/∂fext")


def test_crba_and_pose_derivatives_match_finite_differences(model):
    name = _moving_frame(model)
    Jm = _jacobians(sym.crba(model), ["q"])
    Jh = _jacobians(sym.forward_kinematics(model, name), ["q"])
    for q, _, _, _ in _states(model, seed=3):
        # ca.vec and ravel(order="F") both stack columns
        # a single free body has a constant M (its inertia in its own frame)
        assert_close(_np(Jm(q)), _central_difference(lambda x: locodyn.crba(model, x).ravel(order="F"), q),
                     FD_TOL, "∂M/∂q", allow_zero=model.nbodies == 1)
        assert_close(_np(Jh(q)), _central_difference(
            lambda x: locodyn.frame_pose(model, x, name).ravel(order="F"), q), FD_TOL, "∂W_H_F/∂q")


def _tangent(model, q):
    """T (nq, nv) = d(q ⊕ δ)/dδ at δ = 0, written analytically. Free base: dp = R δV,
    d quat = ½ quat ⊗ (0, δΩ); planar: d(x, y) = R(θ) (δVx, δVy), dθ = δΩ; joints: identity."""
    T = np.zeros((model.nq, model.nv))
    nqb, nvb = model.nq_base, model.nv_base
    T[nqb:, nvb:] = np.eye(model.nq - nqb)
    if model.base == "free":
        w, x, y, z = q[3:7]
        T[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]
        # quat ⊗ (0, e) as a (4, 3) matrix acting on e
        T[3:7, 3:6] = 0.5 * np.array([[-x, -y, -z], [w, -z, y], [z, w, -x], [-y, x, w]])
    elif model.base == "planar":
        c, s = np.cos(q[2]), np.sin(q[2])
        T[:3, :3] = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
    return T


def test_tangent_derivative_matches_integrate_differences(model):
    """∂aba/∂q · T(q) = the derivative of aba(q ⊕ δ) along the Lie-group tangent δ (nv), as an
    MPC on the manifold uses it; the right side by central differences through model.integrate."""
    J = _jacobians(sym.aba(model), ["q"])
    for q, v, a, _ in _states(model, seed=4):
        tau = 5.0 * a
        Jq = _np(J(q, v, tau))
        fd = _central_difference(lambda d: locodyn.aba(model, model.integrate(q, d), v, tau), np.zeros(model.nv))
        assert_close(Jq @ _tangent(model, q), fd, FD_TOL, "∂aba/∂q · T")
        if model.base == "free":
            # the quaternion is normalised inside: moving along q's own quaternion changes nothing
            radial = np.zeros(model.nq)
            radial[3:7] = q[3:7]
            assert np.abs(Jq @ radial).max() <= EQ_TOL * max(1.0, np.abs(Jq).max())


# --- serialisation, packaging, errors -------------------------------------------------


def test_saved_functions_load_and_agree(model, tmp_path):
    q, v, a, fext = _states(model, seed=5)[0]
    for f, args in [(sym.rnea(model, fext=True), (q, v, a, fext)), (sym.crba(model), (q,)),
                    (sym.aba(model, fext=True), (q, v, 5.0 * a, fext)),
                    (sym.forward_kinematics(model, model.frame_names[-1]), (q,))]:
        path = tmp_path / f"{f.name()}.casadi"
        f.save(str(path))
        g = ca.Function.load(str(path))
        assert (g.name_in(), g.name_out()) == (f.name_in(), f.name_out())
        assert_close(_np(g(*args)), _np(f(*args)), SAVE_TOL, f"loaded {f.name()}")


def test_import_locodyn_does_not_import_casadi():
    code = "import sys, locodyn; assert 'casadi' not in sys.modules; import locodyn.symbolic; assert 'casadi' in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)


def test_bad_frame_and_reference_raise(model):
    with pytest.raises(KeyError, match="no frame"):
        sym.forward_kinematics(model, "no_such_frame")
    with pytest.raises(ValueError, match="reference"):
        sym.frame_jacobian(model, model.body_names[0], "spatial")
