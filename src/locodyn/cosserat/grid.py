"""The static arrays of a GVS rod model: quadrature grid, modes, inertia, stiffness (built once).

:class:`GVSGrid` samples a :class:`~locodyn.cosserat.rod.Rod` at the nodes and Magnus points of
:mod:`locodyn.cosserat.gvs` and integrates the constant matrices K = ∫ΦᵀΣΦ dX and D = ∫ΦᵀΥΦ dX
by a finer Gauss rule. :class:`TipBody` is a rigid body fixed to the tip section.
"""

from __future__ import annotations

import math

import numpy as np

from locodyn.cosserat import gvs
from locodyn.cosserat._checks import fluid_density
from locodyn.cosserat.buoyancy import weight_inertia
from locodyn.cosserat.rod import Rod
from locodyn.cosserat.strain import gauss_legendre
from locodyn.lie import so3

#: Gauss points per interval of the rule for K, D and the tendon stress: exact for polynomial
#: integrands of degree 15 on each interval (Legendre modes up to degree 7 with a constant
#: section); the mass quadrature of the kinematic grid is the 2-point (order-4) rule
STIFFNESS_POINTS = 8
#: relative step of the central differences of :meth:`GVSGrid.external_tangent` (an iteration
#: matrix only: its O(step²) error slows Newton's convergence, never moves the solution)
TANGENT_STEP = 1e-6
_G = 0.5 - math.sqrt(3.0) / 6.0  # the first 2-point Gauss node on [0, 1]


def _count(label, value, low):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
        raise ValueError(f"{label} must be an integer ≥ {low}, found {value!r}")
    return int(value)


class TipBody:
    """A rigid body fixed to the rod's tip section.

    Args:
        mass: m (kg), > 0.
        inertia: (3, 3) rotational inertia about the body's centre of mass, in the tip frame
            (kg m²), symmetric positive semi-definite; zeros by default (a point mass).
        offset: (3,) position of the centre of mass in the tip frame (m); 0 by default.
    """

    def __init__(self, mass, inertia=None, offset=None):
        m = float(mass)
        if not (math.isfinite(m) and m > 0.0):
            raise ValueError(f"TipBody: mass must be finite and > 0 (kg), found {mass!r}")
        I = np.zeros((3, 3)) if inertia is None else np.asarray(inertia, dtype=np.float64)
        if I.shape != (3, 3) or not np.all(np.isfinite(I)) or not np.allclose(I, I.T) \
                or np.linalg.eigvalsh(0.5 * (I + I.T)).min() < -1e-12 * max(1.0, abs(I).max()):
            raise ValueError(f"TipBody: inertia must be a symmetric positive semi-definite (3, 3) "
                             f"matrix (kg m²), found {inertia!r}")
        c = np.zeros(3) if offset is None else np.asarray(offset, dtype=np.float64)
        if c.shape != (3,) or not np.all(np.isfinite(c)):
            raise ValueError(f"TipBody: offset must be 3 finite numbers (m), found {offset!r}")
        self.mass, self.inertia, self.offset = m, I, c

    def spatial_inertia(self):
        """(6, 6) [[m I, −m c^], [m c^, I_c − m c^ c^]] about the tip section's origin, in the
        tip frame (kg, kg m, kg m²)."""
        C = so3.hat(self.offset)
        out = np.zeros((6, 6))
        out[:3, :3] = self.mass * np.eye(3)
        out[:3, 3:] = -self.mass * C
        out[3:, :3] = self.mass * C
        out[3:, 3:] = self.inertia - self.mass * C @ C
        return out


class GVSGrid:
    """Static arrays of a rod for the GVS kernels (clamped base at X = 0).

    Args:
        rod: the :class:`~locodyn.cosserat.rod.Rod` (its ``basis`` gives Φ, n = basis.size).
        intervals: equal pieces of [0, L], each with 2 Gauss points (mass quadrature) and 3
            Magnus steps; ≥ 1.
        tip_body: an optional :class:`TipBody`.
        base: "clamped" (X = 0 fixed at the world frame) or "free" (a free head: the
            coordinates are then (0₆, q) with rates (η₀, q̇), n = 6 + basis.size, and Φ, K, D
            carry 6 zero head columns first).
        buoyancy: the fluid's density ρ_f (kg/m³, ≥ 0) of Archimedes' force on the sections
            (:mod:`~locodyn.cosserat.buoyancy`), or None.

    Attributes:
        X: (S+1,) node arc lengths (m), S = 3·intervals; X[0] = 0, X[-1] = L.
        h: (S,) step lengths (m).
        Phi_m, xi0_m: (S, 2, 6, n), (S, 2, 6) Φ and ξ₀ at each step's Gauss points.
        Mw: (S+1, 6, 6) weighted inertia w_k 𝓜(X_k) (kg, kg m) (+ the tip body at node S).
        Mg: (S+1, 6, 6) the weight inertia: ``Mw`` itself, or with buoyancy the linear block
            w_k (ρ − ρ_f) A_k I₃ (the net weight; :func:`buoyancy.weight_inertia`).
        Phi, xi0, Sigma, Upsilon: (S+1, 6, n), (S+1, 6), (S+1, 6, 6) ×2 at the nodes (output).
        Xq, wq, Phi_q, xi0_q: the fine rule (k,), (k,), (k, 6, n), (k, 6) for K, D, tendons.
        K, D: (n, n) stiffness ∫ΦᵀΣΦ (N m … per unit q²) and viscosity ∫ΦᵀΥΦ.
    """

    def __init__(self, rod, intervals=8, tip_body=None, base="clamped", buoyancy=None):
        if base not in ("clamped", "free"):
            raise ValueError(f"base must be 'clamped' or 'free', found {base!r}")
        self.free = base == "free"
        if not isinstance(rod, Rod):
            raise ValueError(f"rod must be a locodyn.cosserat.Rod, found {rod!r}")
        intervals = _count("intervals", intervals, 1)
        if tip_body is not None and not isinstance(tip_body, TipBody):
            raise ValueError(f"tip_body must be a TipBody or None, found {tip_body!r}")
        L = rod.length
        self.rod, self.intervals, self.tip_body = rod, intervals, tip_body
        head = 6 if self.free else 0
        self.n = rod.basis.size + head

        def modes(X):  # Φ (k, 6, n) with the head's zero columns first
            Phi = rod.basis.evaluate(X, L)
            return np.concatenate([np.zeros((Phi.shape[0], 6, head)), Phi], axis=2)
        H = L / intervals
        a = np.arange(intervals) * H
        nodes = np.stack([a, a + _G * H, a + (1.0 - _G) * H], axis=1).reshape(-1)
        self.X = np.append(nodes, L)
        self.h = np.diff(self.X)
        S = self.h.shape[0]
        # Magnus points: each step's own two Gauss points
        Xm = (self.X[:-1, None] + self.h[:, None] * np.array([_G, 1.0 - _G])[None, :]).reshape(-1)
        self.Phi_m = np.ascontiguousarray(modes(Xm).reshape(S, 2, 6, self.n))
        self.xi0_m = rod.reference_strain(Xm).reshape(S, 2, 6)
        # mass quadrature: weight H/2 at the Gauss nodes (indices 3i+1, 3i+2), 0 at the ends
        w = np.zeros(S + 1)
        w[1:-1:3] = 0.5 * H
        w[2:-1:3] = 0.5 * H
        self.w = w
        self.Mw = w[:, None, None] * rod.mass_density(self.X)
        if tip_body is not None:
            self.Mw[-1] += tip_body.spatial_inertia()
        self.buoyancy = fluid_density("GVSGrid", "buoyancy", buoyancy)
        self.Mg = weight_inertia(self, self.buoyancy)
        self.Phi = modes(self.X)
        self.xi0 = rod.reference_strain(self.X)
        self.Sigma = rod.hooke(self.X)
        self.Upsilon = rod.viscous(self.X)
        self.Xq, self.wq = gauss_legendre(intervals, L, points=STIFFNESS_POINTS)
        self.Phi_q = modes(self.Xq)
        self.xi0_q = rod.reference_strain(self.Xq)
        PwT = self.wq[:, None, None] * np.transpose(self.Phi_q, (0, 2, 1))
        self.K = np.einsum("kai,kij,kjb->ab", PwT, rod.hooke(self.Xq), self.Phi_q)
        self.D = np.einsum("kai,kij,kjb->ab", PwT, rod.viscous(self.Xq), self.Phi_q)
        self.PwT_q = np.ascontiguousarray(PwT)  # (k, n, 6) w Φᵀ on the fine rule
        self._work = None

    def work(self):
        """Preallocated work arrays (R, p, J, eta, etadot, M, b, Q) of :func:`gvs.assemble`."""
        if self._work is None:
            S1, n = self.X.shape[0], self.n
            self._work = (np.empty((S1, 3, 3)), np.empty((S1, 3)), np.empty((S1, 6, n)),
                          np.empty((S1, 6)), np.empty((S1, 6)), np.empty((n, n)), np.empty(n),
                          np.empty(n))
        return self._work

    def evaluate(self, q, qdot, gravity, tip_world, tip_body):
        """(M (n, n), b (n,), Q (n,), V (J)) of :func:`gvs.assemble` (views of the work arrays:
        copy what must outlive the next call)."""
        R, p, J, eta, etadot, M, b, Q = self.work()
        V = gvs.assemble(q, qdot, self.h, self.Phi_m, self.xi0_m, self.Mw, self.Mg, gravity,
                         tip_world, tip_body, R, p, J, eta, etadot, M, b, Q, self.free)
        return M, b, Q, V

    def external_tangent(self, q, gravity, tip_world, tip_body):
        """∂Q/∂q (n, n) of the external generalised force (gravity, tip loads) by central
        differences: only ever an *iteration matrix* of a Newton method whose residual is exact."""
        n = self.n
        out = np.empty((n, n))
        zero = np.zeros(n)
        for i in range(n):
            e = TANGENT_STEP * max(1.0, abs(q[i]))
            dq = np.zeros(n)
            dq[i] = e
            Qp = self.evaluate(q + dq, zero, gravity, tip_world, tip_body)[2].copy()
            Qm = self.evaluate(q - dq, zero, gravity, tip_world, tip_body)[2]
            out[:, i] = (Qp - Qm) / (2.0 * e)
        return out

    def poses(self, q):
        """(R (S+1, 3, 3), p (S+1, 3)) of the sections at coordinates q (copies)."""
        R, p, J, eta, etadot = self.work()[:5]
        gvs.forward(q, np.zeros(self.n), self.h, self.Phi_m, self.xi0_m, R, p, J, eta, etadot)
        return R.copy(), p.copy()

    def strain(self, q):
        """ξ = ξ₀ + Φ q at the nodes: (S+1, 6)."""
        return self.xi0 + self.Phi @ q

    def vector(self, label, value, size=3):
        """A finite (size,) float array, or a ValueError naming ``label``."""
        try:
            out = np.zeros(size) if value is None else np.asarray(value, dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError(f"{label} must be {size} finite numbers, found {value!r}") from None
        if out.shape != (size,) or not np.all(np.isfinite(out)):
            raise ValueError(f"{label} must be {size} finite numbers, found {value!r}")
        return out

    def coordinates(self, label, value):
        """A finite (n,) array of GVS coordinates (zeros for None), or a ValueError."""
        return self.vector(label, value, self.n)


__all__ = ["STIFFNESS_POINTS", "GVSGrid", "TipBody"]
