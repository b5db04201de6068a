"""SE(2): rigid displacements of the plane, with twists and wrenches ordered (linear, angular).

A pose g = (R, p) is stored, as in :mod:`locodyn.lie.se3`, as a rotation R (2, 2) and a
translation p (2,) (m): the frame of a body expressed in its parent (or the world).
:func:`rotation` and :func:`angle` convert between R and the heading θ (rad) used in a
planar base's q = [x, y, θ]. A twist ξ = (vx, vy, ω) (3,) (m/s, rad/s) and a wrench
f = (Fx, Fy, τ) (3,) (N, N·m) are ordered (linear, angular).

With J = [[0, −1], [1, 0]] (rotation by +π/2, J v = (−vy, vx)) and this ordering

    ξ^ = [[ω J, v], [0, 0]]          Ad_g = [[R, −J p], [0, 1]]
    ad_ξ = [[ω J, −J v], [0, 0]]     ad*_ξ = −ad_ξᵀ (the planar force cross product)

All functions are Numba kernels (``njit(cache=True)``) on float64 arrays, callable from
other kernels and from plain Python. The scalar coefficients come from
:func:`locodyn.lie.so3.trig_series` (s_m(θ) = Σ (−θ²)ⁿ/(2n+m)!), accurate for every θ.
"""

import numpy as np
from numba import njit

from locodyn.lie.so3 import trig_series
# group operations (compose, inverse, act, to_homogeneous) are dimension-free: shared with SE(2)/SE(3)
from locodyn.lie._rigid import act, compose, inverse, to_homogeneous  # noqa: F401 (re-exported)

# --- rotations of the plane ----------------------------------------------------------


@njit(cache=True)
def rotation(theta):
    """R(θ) (2, 2) = [[cos θ, −sin θ], [sin θ, cos θ]] for an angle θ (rad)."""
    c, s = np.cos(theta), np.sin(theta)
    R = np.empty((2, 2))
    R[0, 0] = c
    R[0, 1] = -s
    R[1, 0] = s
    R[1, 1] = c
    return R


@njit(cache=True)
def angle(R):
    """The angle θ in [−π, π] (rad) of a rotation R (2, 2): atan2(R₁₀, R₀₀)."""
    return np.arctan2(R[1, 0], R[0, 0])


# --- Lie algebra ------------------------------------------------------------------


@njit(cache=True)
def hat(xi):
    """ξ^ (3, 3) = [[0, −ω, vx], [ω, 0, vy], [0, 0, 0]] of a twist ξ = (vx, vy, ω) (3,)."""
    X = np.zeros((3, 3))
    X[0, 1] = -xi[2]
    X[1, 0] = xi[2]
    X[0, 2] = xi[0]
    X[1, 2] = xi[1]
    return X


@njit(cache=True)
def vee(X):
    """Inverse of :func:`hat`: the twist (vx, vy, ω) (3,) of a (3, 3) element of se(2)."""
    return np.array([X[0, 2], X[1, 2], X[1, 0]])


@njit(cache=True)
def exp(xi):
    """Exponential map se(2) → SE(2): (R(ω), V(ω) v) for ξ = (vx, vy, ω) (3,).

    V(ω) = Σ (ω J)ᵏ/(k+1)! = s_1(ω) I + ω s_2(ω) J = [[sin ω/ω, −(1 − cos ω)/ω], [·, ·]].
    Returns (R (2, 2), p (2,)).
    """
    w = xi[2]
    a = trig_series(w, 1)
    b = w * trig_series(w, 2)
    # p = (a I + b J) v
    p = np.array([a * xi[0] - b * xi[1], b * xi[0] + a * xi[1]])
    return rotation(w), p


@njit(cache=True)
def log(R, p):
    """Logarithm SE(2) → se(2): the twist (vx, vy, ω) (3,) with exp(ξ) = (R, p), ω in [−π, π].

    v = V(ω)⁻¹ p with V⁻¹ = (ω/2) cot(ω/2) I − (ω/2) J, finite up to |ω| = π.
    """
    w = angle(R)
    # (ω/2) cot(ω/2) = s_1(ω) / (2 s_2(ω)), with no 0/0 at ω = 0
    a = trig_series(w, 1) / (2.0 * trig_series(w, 2))
    b = 0.5 * w
    # v = (a I − b J) p
    return np.array([a * p[0] + b * p[1], -b * p[0] + a * p[1], w])


@njit(cache=True)
def adjoint(R, p):
    """Ad_g (3, 3) = [[R, (p_y, −p_x)ᵀ], [0, 1]]: maps a twist in frame b to frame a, g = g_ab."""
    A = np.zeros((3, 3))
    A[:2, :2] = R
    # −J p = (p_y, −p_x)
    A[0, 2] = p[1]
    A[1, 2] = -p[0]
    A[2, 2] = 1.0
    return A


@njit(cache=True)
def adjoint_inverse(R, p):
    """Ad_{g⁻¹} (3, 3) = [[Rᵀ, Rᵀ J p], [0, 1]]: a twist in frame a expressed in frame b."""
    Ri, pi = inverse(R, p)
    return adjoint(Ri, pi)


@njit(cache=True)
def ad(xi):
    """ad_ξ (3, 3) = [[0, −ω, vy], [ω, 0, −vx], [0, 0, 0]], the Lie bracket [ξ, ·]."""
    A = np.zeros((3, 3))
    A[0, 1] = -xi[2]
    A[1, 0] = xi[2]
    # −J v = (vy, −vx)
    A[0, 2] = xi[1]
    A[1, 2] = -xi[0]
    return A


@njit(cache=True)
def coadjoint(R, p):
    """Ad_gᵀ (3, 3): maps a wrench in frame a to frame b for g = g_ab (Ad_gᵀ f_a = f_b)."""
    return adjoint(R, p).T.copy()


@njit(cache=True)
def coad(xi):
    """ad_ξᵀ (3, 3); the planar force cross product is ad*_ξ = −ad_ξᵀ."""
    return ad(xi).T.copy()


@njit(cache=True)
def dexp(xi):
    """Tangent map of exp (3, 3), left trivialised: d exp(ξ) = (dexp_ξ dξ)^ exp(ξ).

    dexp_ξ = Σ_k ad_ξᵏ/(k+1)! = [[V(ω), u], [0, 1]] with V(ω) as in :func:`exp` and
    u = (s_2(ω) I + ω s_3(ω) J)(−J v) = ω s_3 v − s_2 J v. The right-trivialised map is
    ``dexp(-xi)``.
    """
    w = xi[2]
    a = trig_series(w, 1)
    s2 = trig_series(w, 2)
    b = w * s2
    c = w * trig_series(w, 3)
    out = np.zeros((3, 3))
    # V = a I + b J
    out[0, 0] = a
    out[0, 1] = -b
    out[1, 0] = b
    out[1, 1] = a
    # u = c v − s_2 J v, J v = (−vy, vx)
    out[0, 2] = c * xi[0] + s2 * xi[1]
    out[1, 2] = c * xi[1] - s2 * xi[0]
    out[2, 2] = 1.0
    return out


@njit(cache=True)
def dexp_inverse(xi):
    """Inverse of :func:`dexp` (3, 3): [[V⁻¹, −V⁻¹ u], [0, 1]], finite for |ω| < 2π.

    V⁻¹ = (ω/2) cot(ω/2) I − (ω/2) J, as in :func:`log`.
    """
    D = dexp(xi)
    w = xi[2]
    a = trig_series(w, 1) / (2.0 * trig_series(w, 2))
    b = 0.5 * w
    out = np.zeros((3, 3))
    # V⁻¹ = a I − b J
    out[0, 0] = a
    out[0, 1] = b
    out[1, 0] = -b
    out[1, 1] = a
    # −V⁻¹ u
    out[0, 2] = -(a * D[0, 2] + b * D[1, 2])
    out[1, 2] = -(-b * D[0, 2] + a * D[1, 2])
    out[2, 2] = 1.0
    return out
