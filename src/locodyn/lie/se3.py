"""SE(3): rigid displacements, with twists and wrenches ordered (linear, angular).

A pose g = (R, p) is stored as a rotation (3, 3) and a translation (3,): the frame of a
body expressed in its parent (or the world). A twist ξ = (v, ω) (6,) and a wrench
f = (F, τ) (6,) are ordered (linear, angular), as in Boyer's papers (η = (V, Ω)).

With this ordering

    Ad_g = [[R, p^ R], [0, R]]          ad_ξ = [[ω^, v^], [0, ω^]]
    ad*_ξ = −ad_ξᵀ = [[ω^, 0], [v^, ω^]]  (the force cross product)

The ``*_motion`` / ``*_force`` kernels apply these operators to vectors without forming
the 6×6 matrices: they are the inner loops of the recursive algorithms. All functions are
Numba kernels callable from Python.
"""

import numpy as np
from numba import njit

from locodyn.lie import so3
# group operations (compose, inverse, act, to_homogeneous) are dimension-free: shared with SE(2)/SE(3)
from locodyn.lie._rigid import act, compose, inverse, to_homogeneous  # noqa: F401 (re-exported)

# --- Lie algebra ------------------------------------------------------------------


@njit(cache=True)
def hat(xi):
    """ξ^ (4, 4) of a twist ξ = (v, ω) (6,)."""
    X = np.zeros((4, 4))
    X[:3, :3] = so3.hat(xi[3:])
    X[:3, 3] = xi[:3]
    return X


@njit(cache=True)
def vee(X):
    """Inverse of :func:`hat`: the twist (v, ω) (6,) of a (4, 4) element of se(3)."""
    out = np.empty(6)
    out[:3] = X[:3, 3]
    out[3:] = so3.vee(X[:3, :3])
    return out


@njit(cache=True)
def _q_matrix(v, w):
    """Barfoot's Q(v, ω) (3, 3), the off-diagonal block of the SE(3) left Jacobian.

    Q = Σ_{n,m≥0} (ω^)ⁿ v^ (ω^)ᵐ / (n+m+2)!  (Barfoot & Furgale, IEEE TRO 2014).
    """
    theta = np.sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
    V = so3.hat(v)
    W = so3.hat(w)
    # c1 = (θ − sin θ)/θ³, c2 = (θ² + 2 cos θ − 2)/(2θ⁴), c3 = (2θ − 3 sin θ + θ cos θ)/(2θ⁵)
    s4 = so3.trig_series(theta, 4)
    c1 = so3.trig_series(theta, 3)
    c2 = s4
    c3 = 0.5 * s4 - 1.5 * so3.trig_series(theta, 5)
    WV = W @ V
    VW = V @ W
    WVW = WV @ W
    return (
        0.5 * V
        + c1 * (WV + VW + WVW)
        + c2 * (W @ WV + VW @ W - 3.0 * WVW)
        + c3 * (WVW @ W + W @ WVW)
    )


@njit(cache=True)
def exp(xi):
    """Exponential map se(3) → SE(3): (R, p) = (exp(ω^), J_l(ω) v) for ξ = (v, ω)."""
    R = so3.exp(xi[3:])
    p = so3.left_jacobian(xi[3:]) @ xi[:3]
    return R, p


@njit(cache=True)
def log(R, p):
    """Logarithm SE(3) → se(3): the twist (v, ω) (6,) with exp(ξ) = (R, p)."""
    out = np.empty(6)
    w = so3.log(R)
    out[3:] = w
    out[:3] = so3.left_jacobian_inverse(w) @ p
    return out


@njit(cache=True)
def adjoint(R, p):
    """Ad_g (6, 6): maps a twist in frame b to frame a for g = g_ab."""
    A = np.zeros((6, 6))
    A[:3, :3] = R
    A[:3, 3:] = so3.hat(p) @ R
    A[3:, 3:] = R
    return A


@njit(cache=True)
def adjoint_inverse(R, p):
    """Ad_{g⁻¹} (6, 6) = [[Rᵀ, −Rᵀ p^], [0, Rᵀ]]."""
    Ri, pi = inverse(R, p)
    return adjoint(Ri, pi)


@njit(cache=True)
def ad(xi):
    """ad_ξ (6, 6) = [[ω^, v^], [0, ω^]], the Lie bracket [ξ, ·]."""
    A = np.zeros((6, 6))
    W = so3.hat(xi[3:])
    A[:3, :3] = W
    A[:3, 3:] = so3.hat(xi[:3])
    A[3:, 3:] = W
    return A


@njit(cache=True)
def coadjoint(R, p):
    """Ad_gᵀ (6, 6): maps a wrench in frame a to frame b for g = g_ab (Ad_gᵀ f_a = f_b)."""
    return adjoint(R, p).T.copy()


@njit(cache=True)
def coad(xi):
    """ad_ξᵀ (6, 6); the force cross product is ad*_ξ = −ad_ξᵀ."""
    return ad(xi).T.copy()


@njit(cache=True)
def dexp(xi):
    """Tangent map of exp (6, 6), left trivialised: d exp(ξ) = (dexp_ξ dξ)^ exp(ξ).

    dexp_ξ = Σ_k ad_ξᵏ / (k+1)! = [[J_l(ω), Q(v, ω)], [0, J_l(ω)]] (closed form).
    The right-trivialised map is ``dexp(-xi)``.
    """
    J = so3.left_jacobian(xi[3:])
    out = np.zeros((6, 6))
    out[:3, :3] = J
    out[3:, 3:] = J
    out[:3, 3:] = _q_matrix(xi[:3], xi[3:])
    return out


@njit(cache=True)
def dexp_inverse(xi):
    """Inverse of :func:`dexp` (6, 6): [[J⁻¹, −J⁻¹ Q J⁻¹], [0, J⁻¹]]."""
    Ji = so3.left_jacobian_inverse(xi[3:])
    out = np.zeros((6, 6))
    out[:3, :3] = Ji
    out[3:, 3:] = Ji
    out[:3, 3:] = -(Ji @ _q_matrix(xi[:3], xi[3:]) @ Ji)
    return out


# --- fast operators on vectors (the inner loops of the recursive algorithms) -------


@njit(cache=True)
def motion_to_child(R, p, nu):
    """Ad_{g⁻¹} ν: a twist ν (6,) in the parent frame, expressed in the child frame.

    g = (R, p) is the child frame in the parent: Ad_{g⁻¹} ν = (Rᵀ (v − p × ω), Rᵀ ω).
    """
    out = np.empty(6)
    w = nu[3:]
    lin = nu[:3] - so3.cross(p, w)
    out[:3] = R.T @ lin
    out[3:] = R.T @ w
    return out


@njit(cache=True)
def motion_to_parent(R, p, nu):
    """Ad_g ν: a twist ν (6,) in the child frame, expressed in the parent: (R v + p × R ω, R ω)."""
    out = np.empty(6)
    Rw = R @ nu[3:]
    out[:3] = R @ nu[:3] + so3.cross(p, Rw)
    out[3:] = Rw
    return out


@njit(cache=True)
def force_to_parent(R, p, f):
    """Ad_{g⁻¹}ᵀ f: a wrench f (6,) in the child frame, expressed in the parent.

    (R F, p × R F + R τ) for g = (R, p) the child frame in the parent.
    """
    out = np.empty(6)
    RF = R @ f[:3]
    out[:3] = RF
    out[3:] = so3.cross(p, RF) + R @ f[3:]
    return out


@njit(cache=True)
def cross_motion(a, b):
    """ad_a b = (ω_a × v_b + v_a × ω_b, ω_a × ω_b) for twists a, b (6,)."""
    out = np.empty(6)
    out[:3] = so3.cross(a[3:], b[:3]) + so3.cross(a[:3], b[3:])
    out[3:] = so3.cross(a[3:], b[3:])
    return out


@njit(cache=True)
def cross_force(a, f):
    """ad*_a f = −ad_aᵀ f = (ω × F, ω × τ + v × F) for a twist a and a wrench f (6,)."""
    out = np.empty(6)
    out[:3] = so3.cross(a[3:], f[:3])
    out[3:] = so3.cross(a[3:], f[3:]) + so3.cross(a[:3], f[:3])
    return out
