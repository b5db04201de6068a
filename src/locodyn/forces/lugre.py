"""LuGre friction: a contact with state of its own, the bristle deflection z — static friction
(stiction), the Stribeck effect and pre-sliding, which a regularised Coulomb law cannot give.

Canudas de Wit, Olsson, Åström & Lischinsky, "A new model for control of systems with
friction", IEEE TAC 40(3):419–425, 1995, in the normalised form for a varying normal load N
(Canudas de Wit & Tsiotras, CDC 1999), vector form in the contact plane. Per contact point with
slip velocity u (in the plane, m/s) and bristle deflection z (in the plane, m):

* Stribeck curve   g(u) = μ_c + (μ_s − μ_c) exp(−(|u| / v_s)²)  (dimensionless);
* bristle dynamics ż = u − σ0 |u| z / g(u)   (eq. 3 of the 1995 paper), projected on the plane;
* friction force   f = −N (σ0 z + σ1 ż) − σ2 u.

At constant slip speed the steady state is f = −(N g(|u|) + σ2 |u|) û: Coulomb's μ_c N at high
speed, up to μ_s N near zero speed. At rest (u = 0) the bristles hold any load below μ_s N
without creeping: ż = 0 with σ0 z N balancing it — a resting body stays. Out of contact (N = 0)
the bristles relax, ż = −z / T (``release_time``), so that a contact that lifts off and lands
again starts unloaded.

The bristle dynamics is stiff: its rate σ0 |u| / g is up to σ0 |u| / μ_c (1/s), which an
explicit step must resolve (RK4: dt ≲ 2.8 μ_c / (σ0 |u|)); ``integrator="adaptive"`` does it
itself. σ1 damps the bristles' pre-sliding vibration; the bristle spring's ½ σ0 N_el |z|²
(N_el the elastic part of the normal force, a function of the pose) is reported as potential
energy.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from locodyn.forces.base import as_nonnegative, as_positive

#: state entries per contact point: the bristle deflection z (3, m, world axes, in the plane)
LUGRE_STATE = 3


class LuGre:
    """LuGre friction parameters (module docstring), the ``friction`` of a
    :class:`~locodyn.forces.Ground`.

    Args:
        static: μ_s > 0, the friction coefficient at rest (breakaway).
        kinetic: μ_c > 0, the Coulomb coefficient when sliding fast (≤ static).
        stiffness: σ0 > 0 (1/m), the bristles' stiffness per unit normal load.
        damping: σ1 ≥ 0 (s/m), the bristles' damping per unit normal load.
        viscous: σ2 ≥ 0 (N s/m), viscous friction per contact point.
        stribeck_velocity: v_s > 0 (m/s), the speed over which μ falls from μ_s to μ_c.
        release_time: T > 0 (s), the bristles' relaxation time out of contact.
    """

    def __init__(self, static, kinetic, stiffness, damping=0.0, viscous=0.0, stribeck_velocity=1e-2,
                 release_time=1e-2):
        self.static = as_positive("LuGre: static", static)
        self.kinetic = as_positive("LuGre: kinetic", kinetic)
        if self.kinetic > self.static:
            raise ValueError(f"LuGre: kinetic (μ_c = {self.kinetic}) must not exceed static (μ_s = {self.static})")
        self.stiffness = as_positive("LuGre: stiffness", stiffness)
        self.damping = as_nonnegative("LuGre: damping", damping)
        self.viscous = as_nonnegative("LuGre: viscous", viscous)
        self.stribeck_velocity = as_positive("LuGre: stribeck_velocity", stribeck_velocity)
        self.release_time = as_positive("LuGre: release_time", release_time)

    def parameters(self) -> np.ndarray:
        """(μ_c, μ_s, σ0, σ1, σ2, v_s, T) as the kernel reads them."""
        return np.array([self.kinetic, self.static, self.stiffness, self.damping, self.viscous,
                         self.stribeck_velocity, self.release_time])

    def steady_friction(self, normal_force, speed) -> float:
        """|f| (N) of steady sliding at ``speed`` (m/s) under ``normal_force`` (N): N g + σ2 |u|."""
        s = abs(float(speed))
        g = self.kinetic + (self.static - self.kinetic) * np.exp(-((s / self.stribeck_velocity) ** 2))
        return float(normal_force) * g + self.viscous * s

    def law(self, N, u, z, n) -> tuple[np.ndarray, np.ndarray]:
        """Python form: (f (3,), ż (3,)) at normal force N (N), slip u (3,), deflection z (3,),
        plane normal n (3,) (module docstring)."""
        mu_c, mu_s, s0, s1, s2, vs, T = self.parameters()
        if N <= 0.0:
            return np.zeros(3), -z / T
        speed = float(np.linalg.norm(u))
        g = mu_c + (mu_s - mu_c) * np.exp(-((speed / vs) ** 2))
        zd = u - s0 * speed / g * z
        zd = zd - (n @ zd) * n
        return -N * (s0 * z + s1 * zd) - s2 * u, zd

    def __repr__(self):
        return (f"LuGre(static={self.static}, kinetic={self.kinetic}, stiffness={self.stiffness}, "
                f"damping={self.damping}, viscous={self.viscous}, stribeck_velocity={self.stribeck_velocity}, "
                f"release_time={self.release_time})")


@njit(cache=True, inline="always")
def lugre_law(N, u0, u1, u2, z0, z1, z2, n0, n1, n2, mu_c, mu_s, s0, s1, s2, vs, T):
    """(f0, f1, f2, ż0, ż1, ż2): the LuGre friction force (N) and bristle rate (m/s) of one
    contact point (module docstring; world axes)."""
    if N <= 0.0:
        # out of contact the bristles relax: ż = −z / T
        return 0.0, 0.0, 0.0, -z0 / T, -z1 / T, -z2 / T
    speed = np.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
    # g(u) = μ_c + (μ_s − μ_c) exp(−(|u|/v_s)²)   (the Stribeck curve)
    x = speed / vs
    g = mu_c + (mu_s - mu_c) * np.exp(-x * x)
    # ż = u − σ0 |u| z / g(u)   (Canudas de Wit et al. 1995, eq. 3), kept in the plane
    a = s0 * speed / g
    d0, d1, d2 = u0 - a * z0, u1 - a * z1, u2 - a * z2
    dn = n0 * d0 + n1 * d1 + n2 * d2
    d0, d1, d2 = d0 - dn * n0, d1 - dn * n1, d2 - dn * n2
    # f = −N (σ0 z + σ1 ż) − σ2 u
    return (-N * (s0 * z0 + s1 * d0) - s2 * u0, -N * (s0 * z1 + s1 * d1) - s2 * u1,
            -N * (s0 * z2 + s1 * d2) - s2 * u2, d0, d1, d2)
