"""The environment along a rod: distributed loads f̄(X) and inertia densities fed to the
macro-continuous algorithm (:mod:`locodyn.cosserat.imposed`).

Every load model has three hooks, all optional in effect (returning None):

* ``inertia_density(X, rod)`` → (k, 6, 6): an extra inertia density 𝓜_a(X) (kg/m, kg m) added
  to 𝓜 (the added mass of a fluid: it then enters the Newton–Euler balance through 𝓜η̇, never
  as a lagged force);
* ``distributed(X, R, p, eta, rod)`` → (m, 6): f̄ (N/m, N m/m) in the section frame, given the
  reference arc lengths X (m,), the sections' world poses R (m, 3, 3), p (m, 3) and twists η
  (m, 6) (section frame);
* ``end_wrench(end, inertia, R, p, eta, rod)`` → (6,): a wrench on the rigid head body
  (``end = "head"``, head frame), tip body (``"tip"``, tip section frame) or a body attached
  to an interior section (``"body"``, that section's frame), with that body's 6×6 spatial
  inertia (in the same frame), the frame's world pose and twist.

Models: :class:`Gravity`; :class:`Buoyancy` (Archimedes' force −ρ_f A g of a fluid at rest,
per unit length at the centreline); :class:`AddedMass` (strip theory, the formulas of
:func:`locodyn.fluid.section_added_mass`: ρ_f π b² across y, ρ_f π a² across z, none axial, roll
ρ_f π (a² − b²)²/8 for an ellipse of semi-axes a along y, b along z); :class:`ResistiveDrag`
(resistive force theory, Gray & Hancock, as :class:`locodyn.forces.ResistiveForceTheory`:
f = −c_t (u·t) t − c_n (u − (u·t) t)); :class:`QuadraticDrag` (Morison/Taylor strip drag
½ ρ_f C_d d |u_n| u_n across the section and ½ ρ_f C_f π d |u_t| u_t along it);
:class:`LighthillTail` (the reactive force of the slice leaving the caudal section, the
formula of :class:`locodyn.forces.LighthillTail`, applied at X = L) and :class:`GroundContact`
(a penalty normal contact of the centreline's lowest section point with a horizontal plane and a
regularised anisotropic Coulomb friction, the law of :class:`locodyn.forces.Ground`, per unit
length) and :class:`DistributedLoad` (a user function of the sections' state).
"""

from __future__ import annotations

import math

import numpy as np

from locodyn.cosserat._checks import fluid_density
from locodyn.forces.base import as_nonnegative


def _vec3(label, value):
    v = np.asarray(value, dtype=np.float64)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise ValueError(f"{label} must be 3 finite numbers, found {value!r}")
    return v


def semi_axes(rod, X):
    """(a (k,), b (k,)) the section's semi-axes along y and z (m): a circle's radius twice, an
    ellipse's (a, b), a rectangle's half width and half height."""
    from locodyn.cosserat.sections import Circular, Elliptic, Rectangular

    X = np.atleast_1d(np.asarray(X, dtype=np.float64))
    s = rod.section
    if isinstance(s, Circular):
        r = np.broadcast_to(np.asarray(s._r(X), dtype=np.float64), X.shape)
        return r.copy(), r.copy()
    if isinstance(s, Elliptic):
        a, b = s._ab(X)
        return (np.broadcast_to(a, X.shape).astype(np.float64),
                np.broadcast_to(b, X.shape).astype(np.float64))
    if isinstance(s, Rectangular):
        w, h = s._wh(X)
        return (np.broadcast_to(0.5 * np.asarray(w), X.shape).astype(np.float64),
                np.broadcast_to(0.5 * np.asarray(h), X.shape).astype(np.float64))
    raise ValueError(f"semi_axes: unsupported section {s!r}")


class Load:
    """Base class: no inertia, no force."""

    def inertia_density(self, X, rod):
        return None

    def distributed(self, X, R, p, eta, rod):
        return None

    def end_wrench(self, end, inertia, R, p, eta, rod):
        return None


class Gravity(Load):
    """Uniform gravity g (3,) (m/s², world frame) on the rod's rigid mass density and on the end
    bodies: f̄ = 𝓜 (Rᵀ g, 0) (the section's centroid is on the centreline), and M_body (Rᵀ g, 0)
    for a rigid body of spatial inertia M_body (its weight at its CoM, as a wrench at its frame
    origin). Added mass has no weight."""

    def __init__(self, g=(0.0, 0.0, -9.81)):
        self.g = _vec3("Gravity: g", g)

    def distributed(self, X, R, p, eta, rod):
        M = rod.mass_density(X)
        a = np.zeros((X.shape[0], 6))
        # (Rᵀ g, 0): gravity's acceleration in the section frame
        a[:, :3] = np.einsum("kji,j->ki", R, self.g)
        return np.einsum("kij,kj->ki", M, a)

    def end_wrench(self, end, inertia, R, p, eta, rod):
        a = np.zeros(6)
        a[:3] = R.T @ self.g
        return inertia @ a

    def __repr__(self):
        return f"Gravity({self.g.tolist()})"


class Buoyancy(Load):
    """Archimedes' force of a fluid of density ρ_f (kg/m³) at rest under gravity g (3,) (m/s²,
    world frame), per unit reference length at the centreline:

        f̄(X) = −ρ_f A(X) (Rᵀ g, 0)        (N/m, section frame: opposite to gravity)

    with A(X) the section's area (m²) — the resultant of the hydrostatic pressure on the
    section's lateral surface (its centroid is on the centreline: no couple). Pass the same g
    as :class:`Gravity`'s: together they give the net weight (ρ − ρ_f) A g, the inertia keeping
    ρ A (an :class:`AddedMass` is separate). End and attached bodies get none (their volume is
    not known: fold it into their weight). The soft model's ``buoyancy=ρ_f`` keyword
    (:mod:`locodyn.cosserat.buoyancy`) is the same force."""

    def __init__(self, density, g=(0.0, 0.0, -9.81)):
        if density is None:
            raise ValueError("Buoyancy: density must be the fluid's density ρ_f (kg/m³, a "
                             "number ≥ 0), found None")
        self.density = fluid_density("Buoyancy", "density", density)
        self.g = _vec3("Buoyancy: g", g)

    def distributed(self, X, R, p, eta, rod):
        """f̄ (m, 6) (N/m, section frame) at the arc lengths X (m,) for the world rotations R
        (m, 3, 3); p, eta unused."""
        A = np.broadcast_to(np.asarray(rod.section.area(X), dtype=np.float64), X.shape)
        f = np.zeros((X.shape[0], 6))
        # f̄ = −ρ_f A (Rᵀ g, 0): the displaced fluid's weight, reversed, in the section frame
        f[:, :3] = -(self.density * A)[:, None] * np.einsum("kji,j->ki", R, self.g)
        return f

    def __repr__(self):
        return f"Buoyancy(density={self.density!r}, g={self.g.tolist()})"


class AddedMass(Load):
    """Strip-theory added mass of a fluid of density ρ_f (kg/m³) at rest: per unit length, in the
    section frame, diag(0, ρ_f π b², ρ_f π a², ρ_f π (a² − b²)²/8, 0, 0) (kg/m, kg m) for the
    semi-axes a (along y), b (along z) of the section (:func:`semi_axes`). Its momentum is part
    of the algorithm's 𝓜; gravity does not act on it."""

    def __init__(self, density):
        self.density = as_nonnegative("AddedMass: density", density)

    def inertia_density(self, X, rod):
        a, b = semi_axes(rod, X)
        r = self.density
        out = np.zeros((X.shape[0], 6, 6))
        # m_y = ρπb², m_z = ρπa², roll ρπ(a² − b²)²/8 (locodyn.fluid.section_added_mass)
        out[:, 1, 1] = r * math.pi * b * b
        out[:, 2, 2] = r * math.pi * a * a
        out[:, 3, 3] = r * math.pi * (a * a - b * b) ** 2 / 8.0
        return out

    def __repr__(self):
        return f"AddedMass(density={self.density!r})"


class ResistiveDrag(Load):
    """Resistive force theory: f̄ = −c_t (V·t) t − c_n (V − (V·t) t), t = x the tangent, V the
    section's velocity in its frame; c_t, c_n ≥ 0 (N s/m²). Ground friction in its viscous,
    anisotropic form (c_n > c_t: a snake's scales) as well as low-Reynolds drag."""

    def __init__(self, c_t, c_n):
        self.c_t = as_nonnegative("ResistiveDrag: c_t", c_t)
        self.c_n = as_nonnegative("ResistiveDrag: c_n", c_n)

    def distributed(self, X, R, p, eta, rod):
        f = np.zeros((X.shape[0], 6))
        # section frame: t = e_x, so f = (−c_t V_x, −c_n V_y, −c_n V_z)
        f[:, 0] = -self.c_t * eta[:, 0]
        f[:, 1] = -self.c_n * eta[:, 1]
        f[:, 2] = -self.c_n * eta[:, 2]
        return f

    def __repr__(self):
        return f"ResistiveDrag(c_t={self.c_t!r}, c_n={self.c_n!r})"


class QuadraticDrag(Load):
    """Strip drag of a fluid of density ρ_f at rest: across the section the normal velocity
    u_n = (0, V_y, V_z) pays ½ ρ_f C_d d |u_n| u_n with d = 2a (y) or 2b (z) the section's width
    facing each normal direction; along it ½ ρ_f C_f π (a + b) |V_x| V_x (skin friction on the
    perimeter, a circle's 2πr). Section frame, N/m."""

    def __init__(self, density, normal_coefficient=1.0, tangential_coefficient=0.01):
        self.density = as_nonnegative("QuadraticDrag: density", density)
        self.c_d = as_nonnegative("QuadraticDrag: normal_coefficient", normal_coefficient)
        self.c_f = as_nonnegative("QuadraticDrag: tangential_coefficient", tangential_coefficient)

    def distributed(self, X, R, p, eta, rod):
        a, b = semi_axes(rod, X)
        V = eta[:, :3]
        un = np.sqrt(V[:, 1] ** 2 + V[:, 2] ** 2)
        h = 0.5 * self.density
        f = np.zeros((X.shape[0], 6))
        # f_n = −½ ρ C_d d |u_n| u_n (d = 2b facing y motion, 2a facing z motion)
        f[:, 1] = -h * self.c_d * 2.0 * b * un * V[:, 1]
        f[:, 2] = -h * self.c_d * 2.0 * a * un * V[:, 2]
        # f_t = −½ ρ C_f π (a + b) |V_x| V_x
        f[:, 0] = -h * self.c_f * math.pi * (a + b) * np.abs(V[:, 0]) * V[:, 0]
        return f

    def __repr__(self):
        return (f"QuadraticDrag(density={self.density!r}, normal_coefficient={self.c_d!r}, "
                f"tangential_coefficient={self.c_f!r})")


class LighthillTail(Load):
    """Lighthill's reactive force at the caudal section X = L, a fluid of density ρ_f at rest:

        F = −u (m₁ w₁ n₁ + m₂ w₂ n₂) + ½ (m₁ w₁² + m₂ w₂²) t

    with t = −x (pointing forward, towards the head), n₁ = y, n₂ = z of the tip section, V its
    velocity, u = V·t, w_k = V·n_k, m₁ = ρ_f π b², m₂ = ρ_f π a² (:class:`AddedMass` at X = L).
    Applied at the tip section's centre, on the tip (a tip body if there is one: the wrench
    goes into the tip equation). Its power is −½ u (m₁ w₁² + m₂ w₂²) ≤ 0 while u > 0.
    """

    def __init__(self, density):
        self.density = as_nonnegative("LighthillTail: density", density)

    def end_wrench(self, end, inertia, R, p, eta, rod):
        if end != "tip":
            return None
        a, b = semi_axes(rod, np.array([rod.length]))
        m1 = self.density * math.pi * b[0] ** 2
        m2 = self.density * math.pi * a[0] ** 2
        V = eta[:3]
        u, w1, w2 = -V[0], V[1], V[2]
        f = np.zeros(6)
        # F = −u (m₁ w₁ n₁ + m₂ w₂ n₂) + ½ (m₁ w₁² + m₂ w₂²) t,  t = −e_x
        f[0] = -0.5 * (m1 * w1 * w1 + m2 * w2 * w2)
        f[1] = -u * m1 * w1
        f[2] = -u * m2 * w2
        return f

    def __repr__(self):
        return f"LighthillTail(density={self.density!r})"


class GroundContact(Load):
    """A horizontal plane z = ``height`` (world) under a rod of section semi-axis b along z:
    per unit length a penalty normal force N = max(0, k δ + c δ̇) with δ = height − (p_z − r)
    the penetration of the section's lowest point (r the section's largest semi-axis, the rod
    assumed nearly horizontal), and a regularised anisotropic Coulomb friction on the slip u of
    the centreline (its world velocity projected on the plane):

        f = −N (μ_t(û·t̂) (û·t̂) t̂ + μ_n (û·n̂) n̂),  û = u / sqrt(|u|² + v_s²)

    with t̂ the section's tangent projected on the plane, n̂ = e_z × t̂ and μ_t = ``forward`` for
    slip along −X (towards the head: t̂ = −x, the locodyn snakes' +x is head-wards), else
    ``backward`` — the law of :class:`locodyn.forces.Ground` with its AnisotropicFriction.
    The force acts at the centreline (no moment about it: the lever r of the contact point is
    neglected, a slender-body assumption). k (N/m²), c (N s/m²), μ (—), v_s (m/s).
    """

    def __init__(self, stiffness, damping, forward, backward, lateral, height=0.0,
                 slip_velocity=1e-3):
        self.k = as_nonnegative("GroundContact: stiffness", stiffness)
        self.c = as_nonnegative("GroundContact: damping", damping)
        self.forward = as_nonnegative("GroundContact: forward", forward)
        self.backward = as_nonnegative("GroundContact: backward", backward)
        self.lateral = as_nonnegative("GroundContact: lateral", lateral)
        self.height = float(height)
        self.vs = as_nonnegative("GroundContact: slip_velocity", slip_velocity)
        if self.vs == 0.0:
            raise ValueError("GroundContact: slip_velocity must be > 0 (the regularisation), "
                             "found 0")

    def distributed(self, X, R, p, eta, rod):
        a, b = semi_axes(rod, X)
        r = np.maximum(a, b)
        # world velocity of the centreline: v = R V
        v = np.einsum("kij,kj->ki", R, eta[:, :3])
        delta = self.height - (p[:, 2] - r)
        # N = max(0, k δ + c δ̇), δ̇ = −v_z (the damping resists the penetration rate)
        N = np.where(delta > 0.0, np.maximum(0.0, self.k * delta - self.c * v[:, 2]), 0.0)
        u = v.copy()
        u[:, 2] = 0.0
        s = 1.0 / np.sqrt(np.sum(u * u, axis=1) + self.vs**2)
        e = u * s[:, None]
        # t̂: −(section x) projected on the plane (head-wards), n̂ = e_z × t̂
        t = -R[:, :, 0].copy()
        t[:, 2] = 0.0
        tn = np.linalg.norm(t, axis=1)
        t = t / np.maximum(tn, 1e-12)[:, None]
        n = np.stack([-t[:, 1], t[:, 0], np.zeros_like(tn)], axis=1)
        ut = np.sum(e * t, axis=1)
        ul = np.sum(e * n, axis=1)
        mu_t = np.where(ut > 0.0, self.forward, self.backward)
        fw = -N[:, None] * (mu_t[:, None] * ut[:, None] * t + self.lateral * ul[:, None] * n)
        fw[:, 2] += N
        out = np.zeros((X.shape[0], 6))
        # back to the section frame: F = Rᵀ f_world
        out[:, :3] = np.einsum("kji,kj->ki", R, fw)
        return out

    def __repr__(self):
        return (f"GroundContact(stiffness={self.k!r}, damping={self.c!r}, forward="
                f"{self.forward!r}, backward={self.backward!r}, lateral={self.lateral!r})")


class DistributedLoad(Load):
    """A user's distributed load: ``function(X, R, p, eta)`` → (m, 6) f̄ in the section frame
    (N/m, N m/m), with the arguments of :meth:`Load.distributed` (the rod left out)."""

    def __init__(self, function):
        if not callable(function):
            raise ValueError(f"DistributedLoad: function must be a callable (X, R, p, eta) -> "
                             f"(m, 6), found {function!r}")
        self.function = function

    def distributed(self, X, R, p, eta, rod):
        f = np.asarray(self.function(X, R, p, eta), dtype=np.float64)
        if f.shape != (X.shape[0], 6) or not np.all(np.isfinite(f)):
            raise ValueError(f"DistributedLoad: function must return a finite ({X.shape[0]}, 6) "
                             f"array, found shape {f.shape}")
        return f

    def __repr__(self):
        return f"DistributedLoad({getattr(self.function, '__name__', self.function)!r})"


__all__ = ["AddedMass", "Buoyancy", "DistributedLoad", "GroundContact", "Gravity", "LighthillTail",
           "Load", "QuadraticDrag", "ResistiveDrag", "semi_axes"]
