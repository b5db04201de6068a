"""Integrators on the Lie group G × Rⁿ of a mobile multibody system: Runge–Kutta–Munthe-Kaas.

The state is the base pose g ∈ G (SE(3) for a free base, SE(2) for a planar one, nothing for a
fixed base), the joint coordinates r and the velocity v = (η, ṙ), η the base twist in the base
frame, with ġ = g η^ (left-invariant). A step from t_n writes g(t) = g_n exp(Θ(t)), Θ(t_n) = 0,
and integrates the vector ODE

    Θ̇ = dexp⁻¹_{−Θ} η,   ṙ = ṙ,   v̇ = a(t, g_n exp Θ, r, v)            (RKMK; Iserles et al. 2000)

with an explicit Runge–Kutta tableau in the flat coordinates Y = (Θ, r, v), then sets
g_{n+1} = g_n exp(Θ_{n+1}). Why dexp⁻¹_{−Θ}: with :func:`locodyn.lie.se3.dexp`'s convention
d exp(Θ) = (dexp_Θ dΘ)^ exp(Θ), one gets exp(Θ)⁻¹ (d/dt) exp(Θ) = (Ad_{exp(−Θ)} dexp_Θ Θ̇)^ =
(dexp_{−Θ} Θ̇)^, and this must equal η^. The map is exact (closed form), so an RK method of
order p keeps order p on the group; dropping it (Θ̇ = η) would leave order 2.

Tableaux: ``euler`` (1 stage: g ← g exp(h η), r ← r + h ṙ, v ← v + h a), ``rk4`` (the classical
4-stage, order 4) and ``adaptive`` (Dormand & Prince 5(4), order 5 with a 4th-order embedded
error estimate). All functions are Numba kernels. The chart of each base kind (g_n exp Θ and
dexp⁻¹_{−Θ}) is in that kind's module (:mod:`locodyn.model.joints.free`, ``planar``):
:func:`base_exp` and :func:`base_dexp_inverse` here dispatch to it.

A joint whose coordinates are not Euclidean (a spherical joint, q_j a unit quaternion) gets the
same kind of chart: the state carries Θ_j ∈ R³ at the joint's rate indices of r, with
q_j = q_j,n ⊗ exp(Θ_j) and Θ̇_j = dexp⁻¹_{−Θ_j} ω_j on SO(3) (right-trivialised, ω_j the body-
frame rate), and the step's end folds Θ_j into q_j,n+1 (normalised); the kind's module holds
its ``exp_step`` / ``dexp_inverse`` (:mod:`locodyn.model.joints.spherical`), dispatched by
:func:`joint_exp` / :func:`joint_dexp_inverse` over the system's ``charts``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

# the base's and the chart joints' charts, re-exported
from locodyn.model.joints import base_dexp_inverse, base_exp, joint_dexp_inverse, joint_exp  # noqa: F401

INTEGRATORS = ("rk4", "euler", "adaptive")

# step-size control of the adaptive scheme (Hairer, Nørsett & Wanner I, §II.4)
SAFETY = 0.9
FACTOR_MIN = 0.2
FACTOR_MAX = 5.0
#: the adaptive scheme gives up when its step falls below this fraction of the output spacing
MIN_STEP_FRACTION = 1e-12
#: … or when it takes more than this many attempts in one output interval
MAX_ATTEMPTS = 100_000


def tableau(name):
    """(A (s, s), b (s,), c (s,), e (s,), order) of an integrator: Butcher's coefficients, and
    e = b − b̂ the weights of the embedded error estimate (zeros for the fixed-step methods);
    ``order`` is the order of the estimate's lower-order method (for step control)."""
    if name == "euler":
        return np.zeros((1, 1)), np.ones(1), np.zeros(1), np.zeros(1), 1
    if name == "rk4":
        A = np.zeros((4, 4))
        A[1, 0] = A[2, 1] = 0.5
        A[3, 2] = 1.0
        return A, np.array([1.0, 2.0, 2.0, 1.0]) / 6.0, np.array([0.0, 0.5, 0.5, 1.0]), np.zeros(4), 4
    if name == "adaptive":
        # Dormand & Prince (1980), RK5(4)7M
        A = np.zeros((7, 7))
        A[1, :1] = [1 / 5]
        A[2, :2] = [3 / 40, 9 / 40]
        A[3, :3] = [44 / 45, -56 / 15, 32 / 9]
        A[4, :4] = [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729]
        A[5, :5] = [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656]
        A[6, :6] = [35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84]
        b = np.array([35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0.0])
        b_hat = np.array([5179 / 57600, 0.0, 7571 / 16695, 393 / 640, -92097 / 339200, 187 / 2100, 1 / 40])
        c = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0])
        return A, b, c, b - b_hat, 4
    raise ValueError(f"integrator must be one of {list(INTEGRATORS)}, found {name!r}")


@njit(cache=True)
def stage_point(Y0, K, A, i, h, Ys):
    """Ys = Y0 + h Σ_{j<i} A[i, j] K[j], the state at stage i."""
    for r in range(Y0.shape[0]):
        s = 0.0
        for j in range(i):
            s += A[i, j] * K[j, r]
        Ys[r] = Y0[r] + h * s


@njit(cache=True)
def combine(Y0, K, b, e, h, integrated, rtol, atol, Y1):
    """Y1 = Y0 + h Σ b_i K_i; returns the scaled RMS error ‖h Σ e_i K_i / (atol + rtol max(|Y0|,
    |Y1|))‖ over the ``integrated`` components (0 for the fixed-step methods, e = 0)."""
    acc = 0.0
    count = 0
    for r in range(Y0.shape[0]):
        s = 0.0
        d = 0.0
        for i in range(b.shape[0]):
            s += b[i] * K[i, r]
            d += e[i] * K[i, r]
        Y1[r] = Y0[r] + h * s
        if integrated[r]:
            scale = atol + rtol * max(abs(Y0[r]), abs(Y1[r]))
            x = h * d / scale
            acc += x * x
            count += 1
    return np.sqrt(acc / max(count, 1))


@njit(cache=True)
def next_step(h, err, order):
    """Step proposal h · clamp(SAFETY err^(−1/(order+1)), FACTOR_MIN, FACTOR_MAX)."""
    if err == 0.0:
        return h * FACTOR_MAX
    return h * min(FACTOR_MAX, max(FACTOR_MIN, SAFETY * err ** (-1.0 / (order + 1))))
