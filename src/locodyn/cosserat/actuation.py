"""Internal actuation of a soft rod: tendons (cables) routed along the rod (Renda's model).

A tendon runs at a constant offset d = (0, d_y, d_z) (m) from the centreline in the section frame,
from the base to the tip, where it is anchored; pulled with tension T ≥ 0 (N) at the base it adds
to the rod's stress the wrench (Renda et al., IEEE T-RO 2018, "Discrete Cosserat approach")

    Λ_a(X) = T (t_c, d × t_c),   t_c = u / |u|,   u = Γ + K × d          (N, N m; section frame)

with t_c the cable's unit tangent in the section frame. Its generalised force on the GVS
coordinates is ∫ Φᵀ Λ_a dX (on the internal-force side of the equations), the gradient of the
potential T ℓ_cable, ℓ_cable = ∫ |u| dX: a pulled tendon shortens itself. The Jacobian
∂Λ_a/∂ξ = T [I; d^] (I − t_c t_cᵀ)/|u| [I, −d^] is exact.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from locodyn.lie import so3


class Tendon:
    """A cable at a constant offset from the axis, from the base to the tip.

    Args:
        offset: (d_y, d_z) or (0, d_y, d_z): the cable's position in the section frame (m), not
            on the axis.
        tension: T (N, ≥ 0): a number or a function t (s) ↦ T (the tension schedule).
    """

    def __init__(self, offset, tension):
        d = np.asarray(offset, dtype=np.float64)
        if d.shape == (2,):
            d = np.array([0.0, d[0], d[1]])
        if d.shape != (3,) or not np.all(np.isfinite(d)) or d[0] != 0.0 or not np.any(d[1:]):
            raise ValueError(f"Tendon: offset must be (d_y, d_z) (m), finite, not both 0 (a cable "
                             f"in the section plane, off the axis), found {offset!r}")
        self.offset = d
        if not callable(tension):
            T = float(tension)
            if not (math.isfinite(T) and T >= 0.0):
                raise ValueError(f"Tendon: tension must be finite and ≥ 0 (N), found {tension!r}")
        self.tension = tension

    def tension_at(self, t):
        """T(t) (N), checked finite and ≥ 0."""
        T = float(self.tension(t)) if callable(self.tension) else float(self.tension)
        if not (math.isfinite(T) and T >= 0.0):
            raise ValueError(f"Tendon: tension({t!r}) must be finite and ≥ 0 (N), found {T!r}")
        return T

    def stress(self, xi, T):
        """Λ_a (k, 6) at strains ξ (k, 6) for tension T (N)."""
        # u = Γ + K × d, t_c = u/|u|, Λ_a = T (t_c, d × t_c)
        u = xi[:, :3] + np.cross(xi[:, 3:], self.offset)
        t = u / np.linalg.norm(u, axis=1)[:, None]
        return T * np.concatenate([t, np.cross(self.offset, t)], axis=1)

    def stress_jacobian(self, xi, T):
        """∂Λ_a/∂ξ (k, 6, 6) at strains ξ (k, 6) for tension T (N)."""
        u = xi[:, :3] + np.cross(xi[:, 3:], self.offset)
        norm = np.linalg.norm(u, axis=1)
        t = u / norm[:, None]
        P = (np.eye(3)[None] - t[:, :, None] * t[:, None, :]) / norm[:, None, None]
        Dh = so3.hat(self.offset)
        left = np.concatenate([np.broadcast_to(np.eye(3), P.shape), np.broadcast_to(Dh, P.shape)],
                              axis=1)  # [I; d^] (k, 6, 3)
        right = np.concatenate([np.eye(3), -Dh], axis=1)  # [I, −d^] (3, 6)
        return T * left @ P @ right

    def length(self, xi, w):
        """ℓ_cable = Σ w |Γ + K × d| (m) on a quadrature rule (ξ (k, 6), w (k,))."""
        return float(w @ np.linalg.norm(xi[:, :3] + np.cross(xi[:, 3:], self.offset), axis=1))

    def __repr__(self):
        return f"Tendon(offset={self.offset[1:].tolist()!r}, tension={self.tension!r})"


def check_tendons(tendons):
    """A tuple of :class:`Tendon`, or a ValueError naming ``actuators``."""
    tendons = tuple(tendons or ())
    for a in tendons:
        if not isinstance(a, Tendon):
            raise ValueError(f"actuators must be Tendon objects, found {a!r}")
    return tendons


@njit(cache=True)
def tendon_force(q, xi0_q, Phi_q, PwT_q, offsets, tensions, f, Jm):
    """f = ∫ Φᵀ Σ_i Λ_a,i dX (n,) and Jm = ∂f/∂q (n, n) (out), on a quadrature rule.

    Args:
        q: (n,) GVS coordinates.
        xi0_q, Phi_q: (k, 6), (k, 6, n) ξ₀ and Φ at the rule's nodes; PwT_q: (k, n, 6) w Φᵀ.
        offsets: (m, 3) tendon offsets d_i (m); tensions: (m,) T_i (N).
    """
    f[:] = 0.0
    Jm[:, :] = 0.0
    if offsets.shape[0] == 0:
        # no tendon: f = 0, Jm = 0 (skip the rule's ξ = ξ₀ + Φ q)
        return
    eye = np.eye(3)
    lam = np.empty(6)
    L6 = np.empty((6, 3))
    R6 = np.empty((3, 6))
    for k in range(xi0_q.shape[0]):
        xi = xi0_q[k] + Phi_q[k] @ q
        for i in range(offsets.shape[0]):
            T = tensions[i]
            if T == 0.0:
                continue
            d = offsets[i]
            # u = Γ + K × d, t_c = u/|u|, Λ_a = T (t_c, d × t_c)
            u = xi[:3] + so3.cross(xi[3:], d)
            norm = math.sqrt(u @ u)
            t = u / norm
            lam[:3] = T * t
            lam[3:] = T * so3.cross(d, t)
            f += PwT_q[k] @ lam
            # ∂Λ_a/∂ξ = T [I; d^] (I − t tᵀ)/|u| [I, −d^]
            P = (eye - np.outer(t, t)) / norm
            Dh = so3.hat(d)
            L6[:3] = eye
            L6[3:] = Dh
            R6[:, :3] = eye
            R6[:, 3:] = -Dh
            Jm += PwT_q[k] @ ((T * (L6 @ P)) @ R6) @ Phi_q[k]


def tendon_arrays(tendons):
    """(m, 3) offsets of the tendons."""
    return np.array([t.offset for t in tendons], dtype=np.float64).reshape(-1, 3)


def actuation_force(grid, tendons, q, t, jacobian=False):
    """∫ Φᵀ Σ_i Λ_a,i dX (n,) at time t (s) on the grid's fine rule, and its q-Jacobian (n, n)
    when ``jacobian`` (else None)."""
    n = grid.n
    f = np.zeros(n)
    Jm = np.zeros((n, n))
    if tendons:
        tensions = np.array([tendon.tension_at(t) for tendon in tendons])
        tendon_force(q, grid.xi0_q, grid.Phi_q, grid.PwT_q, tendon_arrays(tendons), tensions,
                     f, Jm)
    return f, (Jm if jacobian else None)


def actuation_stress(grid, tendons, strain, t):
    """Σ_i Λ_a,i (k, 6) at the strains ``strain`` (k, 6) at time t (s)."""
    out = np.zeros_like(strain)
    for tendon in tendons:
        T = tendon.tension_at(t)
        if T != 0.0:
            out += tendon.stress(strain, T)
    return out


__all__ = ["Tendon", "actuation_force", "actuation_stress", "check_tendons", "tendon_arrays",
           "tendon_force"]
