"""Property tests of locodyn.lie: SO(3), SE(3), SE(2).

Oracles, all independent of the code under test: the matrix exponential and its Fréchet
derivative (scipy.linalg.expm / expm_frechet) of hat matrices built here from their
definition, scipy's Rotation (quaternions, rotation vectors, Euler angles), matrix
products g ξ^ g⁻¹ and commutators [ξ^, η^] of those same hat matrices, central finite
differences, and the group axioms themselves. Twists and wrenches are (linear, angular),
quaternions (w, x, y, z).
"""

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from numba import njit
from scipy.linalg import expm, expm_frechet
from scipy.spatial.transform import Rotation

from locodyn.lie import se2, se3, so3

#: Exact float64 identities on O(1) inputs (|angle| ≤ π, |p|, |v| ≤ 2): group axioms, Ad, ad,
#: round trips; the kernels reach ~1e-15.
TOL = 1e-12
#: Against scipy's expm / expm_frechet / Rotation (themselves accurate to a few ulp here).
ORACLE_TOL = 1e-12
#: Relative accuracy of so3.trig_series (measured: 1.3e-15 at worst, s_5 near SERIES_ANGLE).
SERIES_TOL = 1e-14
#: Central finite differences with step FD_STEP: truncation O(h²) ~ 1e-10 and rounding
#: ε/h ~ 1e-11 on O(1) inputs.
FD_STEP = 1e-5
FD_TOL = 1e-8
#: Largest angle of the random rotation vectors (rad): the log is discontinuous at π.
MAX_ANGLE = math.pi - 1e-6

SETTINGS = settings(deadline=None, max_examples=60)

#: Angles (rad) that hit every branch of the kernels: 0, tiny, both sides of each series /
#: closed-form switch, the switch of so3.log to the symmetric part, and π.
ANGLES = [
    0.0,
    1e-8,
    1e-4,
    1e-2,
    so3.SMALL_ANGLE * (1 - 1e-9),
    so3.SMALL_ANGLE * (1 + 1e-9),
    so3.SERIES_ANGLE * (1 - 1e-9),
    so3.SERIES_ANGLE * (1 + 1e-9),
    so3.LOG_SYMMETRIC_ANGLE * (1 - 1e-9),
    so3.LOG_SYMMETRIC_ANGLE * (1 + 1e-9),
    math.pi - 1e-6,
    math.pi,
]


# --- independent hat maps and strategies -----------------------------------------------


def skew(w):
    """w^ (3, 3), written out from w^ x = w × x."""
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def hat6(xi):
    """ξ^ (4, 4) of a twist (v, ω)."""
    X = np.zeros((4, 4))
    X[:3, :3] = skew(xi[3:])
    X[:3, 3] = xi[:3]
    return X


def vee6(X):
    return np.concatenate([X[:3, 3], [X[2, 1], X[0, 2], X[1, 0]]])


def hat3(xi):
    """ξ^ (3, 3) of a planar twist (vx, vy, ω)."""
    return np.array([[0.0, -xi[2], xi[0]], [xi[2], 0.0, xi[1]], [0.0, 0.0, 0.0]])


def vee3(X):
    return np.array([X[0, 2], X[1, 2], X[1, 0]])


def hom(R, p):
    """[[R, p], [0, 1]] for R (n, n), p (n,)."""
    n = len(p)
    H = np.eye(n + 1)
    H[:n, :n] = R
    H[:n, n] = p
    return H


def close(a, b, tol=TOL):
    return np.max(np.abs(np.asarray(a) - np.asarray(b))) <= tol


bounded = st.floats(-2.0, 2.0, allow_nan=False, allow_infinity=False)
vec2 = arrays(np.float64, 2, elements=bounded)
vec3 = arrays(np.float64, 3, elements=bounded)
vec6 = arrays(np.float64, 6, elements=bounded)


@st.composite
def unit_vectors(draw):
    a = draw(arrays(np.float64, 3, elements=st.floats(-1.0, 1.0)))
    n = np.linalg.norm(a)
    assume(n > 0.1)
    return a / n


@st.composite
def rotvecs(draw, max_angle=MAX_ANGLE):
    """Rotation vectors θ a with θ in [0, max_angle]."""
    return draw(st.floats(0.0, max_angle)) * draw(unit_vectors())


@st.composite
def quaternions(draw):
    """Unnormalised quaternions (w, x, y, z) with norm in [0.1, 2]."""
    q = draw(arrays(np.float64, 4, elements=st.floats(-1.0, 1.0)))
    assume(np.linalg.norm(q) > 0.1)
    return q


@st.composite
def rotations(draw):
    """Rotation matrices (3, 3) covering all of SO(3), through scipy's quaternions."""
    q = draw(quaternions())
    return Rotation.from_quat([q[1], q[2], q[3], q[0]]).as_matrix()


@st.composite
def poses3(draw):
    return draw(rotations()), draw(vec3)


@st.composite
def twists6(draw, max_angle=MAX_ANGLE):
    return np.concatenate([draw(vec3), draw(rotvecs(max_angle))])


@st.composite
def twists3(draw, max_angle=MAX_ANGLE):
    return np.array([draw(bounded), draw(bounded), draw(st.floats(-max_angle, max_angle))])


@st.composite
def poses2(draw):
    return se2.rotation(draw(st.floats(-math.pi, math.pi))), draw(vec2)


# --- SO(3) ---------------------------------------------------------------------------


@SETTINGS
@given(vec3, vec3)
def test_so3_hat_vee_cross(a, b):
    # a^ b = a × b, vee(a^) = a; ad_a = a^: [a^, b^] = (a × b)^
    assert close(so3.hat(a) @ b, np.cross(a, b))
    assert close(so3.cross(a, b), np.cross(a, b))
    assert close(so3.vee(skew(a)), a)
    A, B = so3.hat(a), so3.hat(b)
    assert close(A @ B - B @ A, skew(np.cross(a, b)))


@SETTINGS
@given(rotvecs())
def test_so3_exp_is_matrix_exponential(w):
    # exp(w) = expm(w^), and it is a rotation; axis_angle(a, θ) = exp(θ a)
    R = so3.exp(w)
    assert close(R, expm(skew(w)), ORACLE_TOL)
    assert close(R.T @ R, np.eye(3)) and abs(np.linalg.det(R) - 1.0) < TOL
    theta = np.linalg.norm(w)
    if theta > 0.1:
        assert close(so3.axis_angle(w / theta, theta), R)


@SETTINGS
@given(rotations(), rotations(), vec3)
def test_so3_group_axioms_and_adjoint(R1, R2, w):
    # closure, inverse exp(−w) = exp(w)ᵀ, Ad_R = R: R w^ Rᵀ = (R w)^
    R = R1 @ R2
    assert close(R.T @ R, np.eye(3)) and abs(np.linalg.det(R) - 1.0) < TOL
    assert close(so3.exp(-w) @ so3.exp(w), np.eye(3))
    assert close(so3.exp(np.zeros(3)), np.eye(3), 0.0)
    assert close(R1 @ so3.hat(w) @ R1.T, so3.hat(R1 @ w))


@SETTINGS
@given(rotvecs())
def test_so3_log_exp(w):
    # log ∘ exp = id for angles up to π − 1e-6
    assert close(so3.log(so3.exp(w)), w)


@SETTINGS
@given(rotations())
def test_so3_exp_log(R):
    # exp ∘ log = id, with the angle in [0, π]
    w = so3.log(R)
    assert np.linalg.norm(w) <= math.pi + TOL
    assert close(so3.exp(w), R)


@pytest.mark.parametrize("theta", ANGLES)
def test_so3_dedicated_angles(theta, rng):
    # exp against expm, log ∘ exp (±π a at θ = π), exp ∘ log, J_l against expm_frechet
    for _ in range(5):
        a = rng.normal(size=3)
        w = theta * a / np.linalg.norm(a)
        R = so3.exp(w)
        assert close(R, expm(skew(w)), ORACLE_TOL)
        wl = so3.log(R)
        if theta == math.pi:
            assert min(np.abs(wl - w).max(), np.abs(wl + w).max()) <= TOL
        else:
            assert close(wl, w)
        assert close(so3.exp(wl), R)
        assert close(so3.exp(so3.log(R.T)), R.T)
        delta = rng.normal(size=3)
        expected = so3.vee(expm_frechet(skew(w), skew(delta), compute_expm=False) @ R.T)
        assert close(so3.left_jacobian(w) @ delta, expected, ORACLE_TOL)
        assert close(so3.left_jacobian(w) @ so3.left_jacobian_inverse(w), np.eye(3))


@SETTINGS
@given(rotvecs(), vec3)
def test_so3_left_jacobian(w, delta):
    # (J_l(w) δ)^ = D expm(w^)[δ^] · exp(w)ᵀ, and J_l⁻¹ J_l = I
    expected = so3.vee(expm_frechet(skew(w), skew(delta), compute_expm=False) @ so3.exp(w).T)
    assert close(so3.left_jacobian(w) @ delta, expected, ORACLE_TOL)
    assert close(so3.left_jacobian_inverse(w) @ so3.left_jacobian(w), np.eye(3))


def _exact_series(theta, m, terms=40):
    """Σ_{n<terms} (−θ²)ⁿ/(2n+m)! in exact rational arithmetic, rounded once to float."""
    t2 = Fraction(theta) ** 2
    return float(sum((-t2) ** n / math.factorial(2 * n + m) for n in range(terms)))


@pytest.mark.parametrize("m", [1, 2, 3, 4, 5])
def test_so3_trig_series(m):
    # s_m(θ) = Σ (−θ²)ⁿ/(2n+m)! against the exact rational sum, on both sides of SERIES_ANGLE
    for theta in [0.0, 1e-8, 1e-4, 1e-2, 0.3, 1.0, 1.7, so3.SERIES_ANGLE * (1 - 1e-9),
                  so3.SERIES_ANGLE * (1 + 1e-9), 2.5, 3.0, math.pi]:
        exact = _exact_series(theta, m)
        for t in (theta, -theta):
            assert abs(so3.trig_series(t, m) - exact) <= SERIES_TOL * abs(exact)


@SETTINGS
@given(quaternions())
def test_quaternion_matrix_round_trip(q):
    # quat_to_matrix = scipy's (x, y, z, w) matrix; q ~ −q; matrix_to_quat returns ±q/|q|, w ≥ 0
    R = so3.quat_to_matrix(q)
    assert close(R, Rotation.from_quat([q[1], q[2], q[3], q[0]]).as_matrix(), ORACLE_TOL)
    assert close(so3.quat_to_matrix(-q), R)
    u = q / np.linalg.norm(q)
    back = so3.matrix_to_quat(R)
    assert back[0] >= 0.0 and abs(np.linalg.norm(back) - 1.0) < TOL
    assert min(np.abs(back - u).max(), np.abs(back + u).max()) <= TOL
    assert close(so3.quat_to_matrix(back), R)


@pytest.mark.parametrize(
    "rotvec",
    # one per branch of Shepperd's method (trace, then the largest diagonal x, y, z)
    [[0.1, 0.2, 0.3], [math.pi, 0, 0], [0, math.pi, 0], [0, 0, math.pi],
     [2.5, 0.5, 0.3], [0.3, 2.5, 0.5], [0.5, 0.3, 2.5],
     # trace 0 (θ = 2π/3), once with all three diagonal entries equal
     [0, 0, 2 * math.pi / 3], [2 * math.pi / 3 / math.sqrt(3)] * 3],
)
def test_matrix_to_quat_branches(rotvec):
    R = Rotation.from_rotvec(rotvec).as_matrix()
    x, y, z, w = Rotation.from_rotvec(rotvec).as_quat()
    expected = np.array([w, x, y, z]) * (1.0 if w >= 0 else -1.0)
    q = so3.matrix_to_quat(R)
    if abs(q[0]) < TOL:  # θ = π: q and −q both have w = 0
        assert min(np.abs(q - expected).max(), np.abs(q + expected).max()) <= ORACLE_TOL
    else:
        assert close(q, expected, ORACLE_TOL)


@SETTINGS
@given(quaternions(), quaternions(), quaternions())
def test_quat_multiply(a, b, c):
    # R(a ⊗ b) = R(a) R(b); associativity; identity (1, 0, 0, 0); inverse = conjugate/|q|²
    ab = so3.quat_multiply(a, b)
    assert close(so3.quat_to_matrix(ab), so3.quat_to_matrix(a) @ so3.quat_to_matrix(b))
    assert close(so3.quat_multiply(ab, c), so3.quat_multiply(a, so3.quat_multiply(b, c)))
    one = np.array([1.0, 0.0, 0.0, 0.0])
    assert close(so3.quat_multiply(a, one), a, 0.0) and close(so3.quat_multiply(one, a), a, 0.0)
    conj = np.array([a[0], -a[1], -a[2], -a[3]]) / (a @ a)
    assert close(so3.quat_multiply(a, conj), one)


@SETTINGS
@given(rotvecs(math.pi))
def test_quat_exp(w):
    # quat_exp(w) is the unit quaternion of exp(w) (scipy's rotation vector)
    q = so3.quat_exp(w)
    x, y, z, s = Rotation.from_rotvec(w).as_quat()
    ref = np.array([s, x, y, z]) * (1.0 if s >= 0 else -1.0)
    assert close(q, ref, ORACLE_TOL)
    assert close(so3.quat_to_matrix(q), so3.exp(w))


@pytest.mark.parametrize("theta", ANGLES)
def test_quat_exp_dedicated(theta):
    w = theta * np.array([2.0, -3.0, 6.0]) / 7.0
    q = so3.quat_exp(w)
    assert close(q, [math.cos(theta / 2), *(math.sin(theta / 2) * w / max(theta, 1e-300))], TOL)
    assert close(so3.quat_to_matrix(q), expm(skew(w)), ORACLE_TOL)


@SETTINGS
@given(st.floats(-math.pi, math.pi), st.floats(-math.pi, math.pi), st.floats(-math.pi, math.pi))
def test_rpy_to_matrix(roll, pitch, yaw):
    # URDF: R = Rz(yaw) Ry(pitch) Rx(roll), from the elementary rotations
    def elementary(axis, t):
        c, s = math.cos(t), math.sin(t)
        i, j = [(1, 2), (2, 0), (0, 1)][axis]
        R = np.eye(3)
        R[i, i], R[i, j], R[j, i], R[j, j] = c, -s, s, c
        return R

    expected = elementary(2, yaw) @ elementary(1, pitch) @ elementary(0, roll)
    assert close(so3.rpy_to_matrix(roll, pitch, yaw), expected)
    assert close(expected, Rotation.from_euler("xyz", [roll, pitch, yaw]).as_matrix(), ORACLE_TOL)


# --- SE(3) ---------------------------------------------------------------------------


@SETTINGS
@given(twists6())
def test_se3_hat_vee_exp(xi):
    # hat/vee against the definition; exp(ξ) = expm(ξ^)
    assert close(se3.hat(xi), hat6(xi), 0.0)
    assert close(se3.vee(hat6(xi)), xi, 0.0)
    R, p = se3.exp(xi)
    assert close(hom(R, p), expm(hat6(xi)), ORACLE_TOL)
    assert close(se3.to_homogeneous(R, p), hom(R, p), 0.0)


@SETTINGS
@given(poses3(), poses3(), poses3(), vec3)
def test_se3_group_axioms(g1, g2, g3, x):
    # compose = product of homogeneous matrices; associativity; identity; inverse; action
    H1, H2 = hom(*g1), hom(*g2)
    g12 = se3.compose(*g1, *g2)
    assert close(hom(*g12), H1 @ H2)
    assert close(hom(*se3.compose(*g12, *g3)), hom(*se3.compose(*g1, *se3.compose(*g2, *g3))))
    eye = (np.eye(3), np.zeros(3))
    assert close(hom(*se3.compose(*g1, *eye)), H1, 0.0)
    assert close(hom(*se3.compose(*se3.inverse(*g1), *g1)), np.eye(4))
    assert close(hom(*se3.inverse(*g1)), np.linalg.inv(H1))
    assert close(se3.act(*g1, x), (H1 @ np.append(x, 1.0))[:3])


@SETTINGS
@given(twists6())
def test_se3_log_exp(xi):
    assert close(se3.log(*se3.exp(xi)), xi)


@SETTINGS
@given(poses3())
def test_se3_exp_log(g):
    xi = se3.log(*g)
    assert np.linalg.norm(xi[3:]) <= math.pi + TOL
    assert close(hom(*se3.exp(xi)), hom(*g))


def _se3_dexp_oracle(xi, delta):
    """vee(D expm(ξ^)[δ^] · expm(ξ^)⁻¹): the left-trivialised derivative of exp."""
    E, D = expm_frechet(hat6(xi), hat6(delta))
    return vee6(D @ np.linalg.inv(E))


@pytest.mark.parametrize("theta", ANGLES)
def test_se3_dedicated_angles(theta, rng):
    # exp against expm, exp ∘ log, log ∘ exp (ω = ±π a at θ = π), dexp against expm_frechet
    for _ in range(5):
        a = rng.normal(size=3)
        xi = np.concatenate([rng.uniform(-2, 2, 3), theta * a / np.linalg.norm(a)])
        R, p = se3.exp(xi)
        assert close(hom(R, p), expm(hat6(xi)), ORACLE_TOL)
        back = se3.log(R, p)
        if theta == math.pi:
            assert min(np.abs(back[3:] - xi[3:]).max(), np.abs(back[3:] + xi[3:]).max()) <= TOL
        else:
            assert close(back, xi)
        assert close(hom(*se3.exp(back)), hom(R, p))
        delta = rng.normal(size=6)
        assert close(se3.dexp(xi) @ delta, _se3_dexp_oracle(xi, delta), ORACLE_TOL)
        assert close(se3.dexp(xi) @ se3.dexp_inverse(xi), np.eye(6))


@SETTINGS
@given(poses3(), poses3(), twists6())
def test_se3_adjoint(g, h, xi):
    # Ad_g ξ = (g ξ^ g⁻¹)^; Ad_{gh} = Ad_g Ad_h; Ad_{g⁻¹} = Ad_g⁻¹
    H = hom(*g)
    Ad = se3.adjoint(*g)
    assert close(Ad @ xi, vee6(H @ hat6(xi) @ np.linalg.inv(H)))
    assert close(se3.adjoint(*se3.compose(*g, *h)), Ad @ se3.adjoint(*h))
    assert close(se3.adjoint_inverse(*g) @ Ad, np.eye(6))


@SETTINGS
@given(twists6(), twists6())
def test_se3_ad(xi, eta):
    # ad_ξ η = [ξ^, η^]^; ad_ξ = d/dt Ad_{exp(tξ)} at t = 0 (central difference)
    X, Y = hat6(xi), hat6(eta)
    assert close(se3.ad(xi) @ eta, vee6(X @ Y - Y @ X))
    h = FD_STEP
    fd = (se3.adjoint(*se3.exp(h * xi)) - se3.adjoint(*se3.exp(-h * xi))) / (2 * h)
    assert close(fd, se3.ad(xi), FD_TOL)


@SETTINGS
@given(poses3(), twists6(), twists6(), vec6)
def test_se3_coadjoint_duality(g, xi, eta, f):
    # ⟨Ad*_g f, ξ⟩ = ⟨f, Ad_g ξ⟩ and ⟨ad*_ξ f, η⟩ = ⟨f, [ξ, η]⟩, with Ad and [·,·] as matrices
    H = hom(*g)
    Ad_xi = vee6(H @ hat6(xi) @ np.linalg.inv(H))
    assert abs(se3.coadjoint(*g) @ f @ xi - f @ Ad_xi) <= TOL * 10
    X, Y = hat6(xi), hat6(eta)
    assert abs(se3.coad(xi) @ f @ eta - f @ vee6(X @ Y - Y @ X)) <= TOL * 10


@SETTINGS
@given(poses3(), twists6(), twists6(), vec6)
def test_se3_vector_kernels(g, a, b, f):
    # the fast kernels equal the 6×6 operators applied, and the matrix definitions
    H = hom(*g)
    Hi = np.linalg.inv(H)
    assert close(se3.motion_to_parent(*g, a), se3.adjoint(*g) @ a)
    assert close(se3.motion_to_parent(*g, a), vee6(H @ hat6(a) @ Hi))
    assert close(se3.motion_to_child(*g, a), se3.adjoint_inverse(*g) @ a)
    assert close(se3.motion_to_child(*g, a), vee6(Hi @ hat6(a) @ H))
    # wrench to the parent: Ad_{g⁻¹}ᵀ f, i.e. the power ⟨f, ν⟩ is frame independent
    fp = se3.force_to_parent(*g, f)
    assert close(fp, se3.coadjoint(*se3.inverse(*g)) @ f)
    assert abs(fp @ se3.motion_to_parent(*g, a) - f @ a) <= TOL * 10
    assert close(se3.cross_motion(a, b), se3.ad(a) @ b)
    assert close(se3.cross_force(a, f), -se3.coad(a) @ f)
    # ⟨ad*_a f, b⟩ = −⟨f, [a, b]⟩
    A, B = hat6(a), hat6(b)
    assert abs(se3.cross_force(a, f) @ b + f @ vee6(A @ B - B @ A)) <= TOL * 10


@SETTINGS
@given(twists6(), vec6)
def test_se3_dexp(xi, delta):
    # dexp against expm_frechet; exp(ξ + εδ) exp(ξ)⁻¹ ≈ exp(ε dexp_ξ δ) (central difference
    # of the log); right trivialisation exp(ξ)⁻¹ exp(ξ + εδ) ≈ exp(ε dexp_{−ξ} δ); inverse
    D = se3.dexp(xi)
    assert close(D @ delta, _se3_dexp_oracle(xi, delta), ORACLE_TOL)
    h = FD_STEP
    Ri, pi = se3.inverse(*se3.exp(xi))

    def left(s):
        return se3.log(*se3.compose(*se3.exp(xi + s * delta), Ri, pi))

    def right(s):
        return se3.log(*se3.compose(Ri, pi, *se3.exp(xi + s * delta)))

    assert close((left(h) - left(-h)) / (2 * h), D @ delta, FD_TOL)
    assert close((right(h) - right(-h)) / (2 * h), se3.dexp(-xi) @ delta, FD_TOL)
    assert close(D @ se3.dexp_inverse(xi), np.eye(6))
    assert close(se3.dexp_inverse(xi) @ D, np.eye(6))


# --- SE(2) ---------------------------------------------------------------------------


@SETTINGS
@given(st.floats(-math.pi, math.pi))
def test_se2_rotation_angle(theta):
    # R(θ) = expm(θ J); angle ∘ rotation = id on [−π, π]
    R = se2.rotation(theta)
    assert close(R, expm(np.array([[0.0, -theta], [theta, 0.0]])), ORACLE_TOL)
    assert abs(se2.angle(R) - theta) <= TOL or abs(abs(theta) - math.pi) < TOL
    assert close(se2.rotation(se2.angle(R)), R)


@SETTINGS
@given(twists3())
def test_se2_hat_vee_exp(xi):
    assert close(se2.hat(xi), hat3(xi), 0.0)
    assert close(se2.vee(hat3(xi)), xi, 0.0)
    R, p = se2.exp(xi)
    assert close(hom(R, p), expm(hat3(xi)), ORACLE_TOL)
    assert close(se2.to_homogeneous(R, p), hom(R, p), 0.0)


@SETTINGS
@given(poses2(), poses2(), poses2(), vec2)
def test_se2_group_axioms(g1, g2, g3, x):
    H1, H2 = hom(*g1), hom(*g2)
    g12 = se2.compose(*g1, *g2)
    assert close(hom(*g12), H1 @ H2)
    assert close(hom(*se2.compose(*g12, *g3)), hom(*se2.compose(*g1, *se2.compose(*g2, *g3))))
    eye = (np.eye(2), np.zeros(2))
    assert close(hom(*se2.compose(*g1, *eye)), H1, 0.0)
    assert close(hom(*se2.compose(*se2.inverse(*g1), *g1)), np.eye(3))
    assert close(hom(*se2.inverse(*g1)), np.linalg.inv(H1))
    assert close(se2.act(*g1, x), (H1 @ np.append(x, 1.0))[:2])


@SETTINGS
@given(twists3(math.pi))
def test_se2_log_exp(xi):
    # log ∘ exp = id for |ω| ≤ π (atan2 keeps ±π)
    assert close(se2.log(*se2.exp(xi)), xi)


@SETTINGS
@given(poses2())
def test_se2_exp_log(g):
    xi = se2.log(*g)
    assert abs(xi[2]) <= math.pi
    assert close(hom(*se2.exp(xi)), hom(*g))


def _se2_dexp_oracle(xi, delta):
    E, D = expm_frechet(hat3(xi), hat3(delta))
    return vee3(D @ np.linalg.inv(E))


@pytest.mark.parametrize("theta", ANGLES + [-a for a in ANGLES[1:]])
def test_se2_dedicated_angles(theta, rng):
    for _ in range(5):
        xi = np.array([*rng.uniform(-2, 2, 2), theta])
        R, p = se2.exp(xi)
        assert close(hom(R, p), expm(hat3(xi)), ORACLE_TOL)
        assert close(se2.log(R, p), xi)
        delta = rng.normal(size=3)
        assert close(se2.dexp(xi) @ delta, _se2_dexp_oracle(xi, delta), ORACLE_TOL)
        assert close(se2.dexp(xi) @ se2.dexp_inverse(xi), np.eye(3))


@SETTINGS
@given(poses2(), poses2(), twists3(), twists3(), vec3)
def test_se2_adjoint_ad_coadjoint(g, h, xi, eta, f):
    # Ad_g ξ = (g ξ^ g⁻¹)^, Ad_{gh} = Ad_g Ad_h, Ad_{g⁻¹} = Ad_g⁻¹, ad_ξ η = [ξ^, η^]^,
    # ad = d/dt Ad_{exp(tξ)} at 0, and the coadjoint dualities
    H = hom(*g)
    Ad = se2.adjoint(*g)
    Ad_xi = vee3(H @ hat3(xi) @ np.linalg.inv(H))
    assert close(Ad @ xi, Ad_xi)
    assert close(se2.adjoint(*se2.compose(*g, *h)), Ad @ se2.adjoint(*h))
    assert close(se2.adjoint_inverse(*g) @ Ad, np.eye(3))
    X, Y = hat3(xi), hat3(eta)
    bracket = vee3(X @ Y - Y @ X)
    assert close(se2.ad(xi) @ eta, bracket)
    hstep = FD_STEP
    fd = (se2.adjoint(*se2.exp(hstep * xi)) - se2.adjoint(*se2.exp(-hstep * xi))) / (2 * hstep)
    assert close(fd, se2.ad(xi), FD_TOL)
    assert abs(se2.coadjoint(*g) @ f @ xi - f @ Ad_xi) <= TOL * 10
    assert abs(se2.coad(xi) @ f @ eta - f @ bracket) <= TOL * 10


@SETTINGS
@given(twists3(), vec3)
def test_se2_dexp(xi, delta):
    D = se2.dexp(xi)
    assert close(D @ delta, _se2_dexp_oracle(xi, delta), ORACLE_TOL)
    h = FD_STEP
    Ri, pi = se2.inverse(*se2.exp(xi))

    def left(s):
        return se2.log(*se2.compose(*se2.exp(xi + s * delta), Ri, pi))

    def right(s):
        return se2.log(*se2.compose(Ri, pi, *se2.exp(xi + s * delta)))

    assert close((left(h) - left(-h)) / (2 * h), D @ delta, FD_TOL)
    assert close((right(h) - right(-h)) / (2 * h), se2.dexp(-xi) @ delta, FD_TOL)
    assert close(D @ se2.dexp_inverse(xi), np.eye(3))
    assert close(se2.dexp_inverse(xi) @ D, np.eye(3))


# --- use from a Numba kernel -----------------------------------------------------------


@njit(cache=True)
def _integrate_in_kernel(xi3, xi6, n):
    """n steps g ← g exp(ξ/n) on SE(2) and SE(3) inside compiled code."""
    R2, p2 = np.eye(2), np.zeros(2)
    R3, p3 = np.eye(3), np.zeros(3)
    for _ in range(n):
        Rb, pb = se2.exp(xi3 / n)
        R2, p2 = se2.compose(R2, p2, Rb, pb)
        Ra, pa = se3.exp(xi6 / n)
        R3, p3 = se3.compose(R3, p3, Ra, pa)
    return se2.log(R2, p2), se3.log(R3, p3), so3.log(R3)


def test_kernels_callable_from_njit():
    # exp(ξ) = exp(ξ/n)ⁿ for the one-parameter subgroup, computed in a jitted loop
    xi3 = np.array([0.3, -1.2, 2.0])
    xi6 = np.array([0.3, -1.2, 0.5, 0.4, -1.0, 2.2])
    l2, l6, w = _integrate_in_kernel(xi3, xi6, 16)
    assert close(l2, xi3, TOL * 10)
    assert close(l6, xi6, TOL * 10)
    assert close(w, xi6[3:], TOL * 10)
