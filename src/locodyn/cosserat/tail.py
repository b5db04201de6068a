"""Lighthill's reactive force at the tail (X = L) of a soft rod (free or clamped) in a fluid at rest.

Large-amplitude elongated-body theory (Lighthill 1971; Candelier, Boyer & Leroyer 2011 in 3D):
the fluid's reactive force on a slender swimmer is −d/dt of the added mass's momentum along the
body (the strip added mass of ``simulate_soft(..., added_mass=...)``, the fluid's virtual
inertia) plus the momentum flux of the slice leaving through the caudal section. That last
term, the one of this module, is a point force at the tail section's centre X = L, from the tail
section's velocity V (m/s) in its own frame (x the centreline tangent, from head to tail; y, z
the principal axes of the section):

    t = −e_x (forward, towards the head), n₁ = e_y, n₂ = e_z,
    u = V·t = −V_x,  w₁ = V_y,  w₂ = V_z,
    F = −u (m₁ w₁ n₁ + m₂ w₂ n₂) + ½ (m₁ w₁² + m₂ w₂²) t          (N, section frame)

with m₁, m₂ (kg/m) the tail section's added masses per unit length for motions along y and z:
those of :func:`~locodyn.cosserat.added_mass.section_added_mass` at X = L (strip theory,
m₁ = ρ_f π b², m₂ = ρ_f π a² for semi-axes a along y, b along z) — the formula of
:class:`locodyn.forces.LighthillTail` and :class:`locodyn.cosserat.loads.LighthillTail`. No
couple about the centre. Its generalised force is Q = J(L)ᵀ (F, 0), J(L) the tail section's
Jacobian (section frame), so Q·v = F·V (the same function for a free rod, whose v holds the head
twist, and for a clamped one: ``free._residual`` and ``dynamics._clamped_terms``); its power P = F·V = −½ u (m₁ w₁² + m₂ w₂²) ≤ 0 while the
tail moves forwards (u > 0, the theory's setting: the tail is the trailing edge).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from locodyn.cosserat import _checks

#: the tail array: (on, m₁, m₂) (—, kg/m, kg/m); on = 0: no force (the residual untouched)
T_ON, T_M1, T_M2 = 0, 1, 2


def check_lighthill(lighthill, where="simulate_soft"):
    """``lighthill`` as the fluid's density ρ_f ≥ 0 (kg/m³): a number, a
    :class:`locodyn.cosserat.loads.LighthillTail` (its density), or the rigid bodies'
    :class:`locodyn.forces.LighthillTail` with its defaults (its density: the rod's tail section
    gives the semi-axes and its frame the tail frame); None; a ValueError naming it."""
    from locodyn.cosserat.loads import LighthillTail
    from locodyn.forces.lighthill import LighthillTail as RigidLighthillTail

    if lighthill is None:
        return None
    if isinstance(lighthill, LighthillTail):
        return float(lighthill.density)
    if isinstance(lighthill, RigidLighthillTail):
        if lighthill.semi_axes is not None or lighthill.frame != "tail":
            raise ValueError(f"{where}: lighthill is a locodyn.forces.LighthillTail with semi_axes="
                             f"{lighthill.semi_axes!r}, frame={lighthill.frame!r}; on a rod the tail section "
                             f"X = L gives both (its semi-axes, its frame): give the density alone, "
                             f"LighthillTail({lighthill.density!r}) or lighthill={lighthill.density!r}")
        return float(lighthill.density)
    return _checks.fluid_density(where, "lighthill", lighthill,
                                 also="a locodyn.cosserat.LighthillTail")


def tail_array(grid, fluid_density):
    """(3,) (on, m₁, m₂) of a :class:`~locodyn.cosserat.grid.GVSGrid` for the fluid density
    ρ_f (kg/m³), or zeros for None: m₁, m₂ the strip added masses at X = L along y and z."""
    from locodyn.cosserat.added_mass import section_added_mass

    out = np.zeros(3)
    if fluid_density is None:
        return out
    rod = grid.rod
    A = section_added_mass(rod, fluid_density)(np.array([rod.length]))[0]
    out[T_ON], out[T_M1], out[T_M2] = 1.0, A[1, 1], A[2, 2]
    return out


@njit(cache=True)
def tail_wrench(V, tail, f):
    """f (6,) ← Lighthill's wrench (F, 0) on the tail section (section frame, N, at its centre)
    from its velocity V (3,) (m/s, section frame) and tail = (on, m₁, m₂)."""
    m1, m2 = tail[T_M1], tail[T_M2]
    u, w1, w2 = -V[0], V[1], V[2]
    # F = −u (m₁ w₁ n₁ + m₂ w₂ n₂) + ½ (m₁ w₁² + m₂ w₂²) t,  t = −e_x, n₁ = e_y, n₂ = e_z
    f[0] = -0.5 * (m1 * w1 * w1 + m2 * w2 * w2)
    f[1] = -u * m1 * w1
    f[2] = -u * m2 * w2
    f[3] = 0.0
    f[4] = 0.0
    f[5] = 0.0


@njit(cache=True)
def tail_force(J, eta, tail, Q):
    """Q (n,) ← J(L)ᵀ (F, 0), Lighthill's generalised force, from the work arrays of
    :func:`locodyn.cosserat.gvs.forward` (J (S+1, 6, n), eta (S+1, 6)); zeros when off."""
    Q[:] = 0.0
    if tail[T_ON] == 0.0:
        return
    S = eta.shape[0] - 1
    f = np.empty(6)
    tail_wrench(eta[S, :3], tail, f)
    # Q = J(L)ᵀ (F, 0)
    for i in range(Q.shape[0]):
        acc = 0.0
        for l in range(3):
            acc += J[S, l, i] * f[l]
        Q[i] = acc


@njit(cache=True)
def tail_power(eta, tail):
    """P = F·V (W) of Lighthill's tail force at one state (eta the sections' twists); 0 when off."""
    if tail[T_ON] == 0.0:
        return 0.0
    S = eta.shape[0] - 1
    u, w1, w2 = -eta[S, 0], eta[S, 1], eta[S, 2]
    # P = −½ u (m₁ w₁² + m₂ w₂²)
    return -0.5 * u * (tail[T_M1] * w1 * w1 + tail[T_M2] * w2 * w2)


def lighthill_state(grid, fluid_density, head_twist, q, qdot):
    """(Q (n,), wrench (6,), V (3,)) at one state: Lighthill's generalised force, its wrench on
    the tail section (section frame, N) and the tail's velocity there (m/s) — the terms the
    integrators use, for checks. q, q̇ (n_s,) the strain coordinates and rates; on a free grid
    (``grid.free``) head_twist (6,) is the head's twist η₀ (head frame, m/s, rad/s) and Q has
    its n = 6 + n_s entries (head first); on a clamped grid head_twist must be None (the base
    is fixed) and Q has n_s entries."""
    from locodyn.cosserat import gvs

    tail = tail_array(grid, fluid_density)
    R, p, J, eta, etadot = grid.work()[:5]
    if grid.free:
        q_ext = np.r_[np.zeros(6), q]
        v_ext = np.r_[head_twist, qdot]
    else:
        if head_twist is not None:
            raise ValueError(f"lighthill_state: a clamped grid has no head twist, found "
                             f"head_twist={head_twist!r}")
        q_ext = np.asarray(q, dtype=np.float64)
        v_ext = np.asarray(qdot, dtype=np.float64)
    # η = J q̇ along X (the clamped or free kernel), then Q = J(L)ᵀ (F(η_L), 0)
    gvs.forward(q_ext, v_ext, grid.h, grid.Phi_m, grid.xi0_m, R, p, J, eta, etadot, grid.free)
    Q = np.zeros(grid.n)
    tail_force(J, eta, tail, Q)
    f = np.zeros(6)
    tail_wrench(eta[-1, :3].copy(), tail, f)
    return Q, f, eta[-1, :3].copy()


__all__ = ["check_lighthill", "lighthill_state", "tail_array", "tail_force", "tail_power",
           "tail_wrench"]
