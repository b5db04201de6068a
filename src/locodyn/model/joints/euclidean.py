"""The integration rule shared by the one-coordinate Euclidean kinds (revolute, prismatic):
q ∈ R, q̇ = v, so q ⊕ v dt = q + v dt and the difference is q₁ − q₀. The group integrator
carries these coordinates as they are (no local chart), so they need no exp_step / dexp⁻¹."""

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def integrate(q, iq, v, iv, dt, out):
    """out[iq] = q[iq] + v[iv] dt."""
    out[iq] = q[iq] + v[iv] * dt


@njit(cache=True, inline="always")
def difference(q0, q1, iq, iv, out):
    """out[iv] = q1[iq] − q0[iq]."""
    out[iv] = q1[iq] - q0[iq]


def neutral():
    """q = 0."""
    return np.zeros(1)


def random(rng, lower, upper):
    """q (1,) uniform in [lower, upper] (rad or m: the joint's limits, scalars or (1,))."""
    return rng.uniform(lower, upper, size=1)
