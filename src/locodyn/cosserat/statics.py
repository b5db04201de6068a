"""Static equilibrium of a soft rod clamped at its base (GVS coordinates, Newton, load stepping).

With ξ = ξ₀ + Φ q, the equilibrium under dead loads is the root of the exact residual

    r(q) = K q + ∫ Φᵀ Λ_a(ξ) dX + ∫ Φᵀ Λ_m dX − Q_g(q) − Q_tip(q)            (n,)

(elastic force, tendon stresses of :mod:`~locodyn.cosserat.actuation`, the muscles' couples
Λ_m(X, t) of :mod:`~locodyn.cosserat.muscles` frozen at one instant — a constant vector —,
gravity and the tip load of :func:`locodyn.cosserat.gvs.assemble`). Newton's iteration matrix
is K + ∂(∫ΦᵀΛ_a)/∂q (analytic) − ∂Q/∂q, the last term by central differences of the exact Q
(:meth:`~locodyn.cosserat.grid.GVSGrid.external_tangent`): an iteration matrix only — the
converged q zeroes the exact residual to :data:`RESIDUAL_TOL`. Large loads are applied in
increments λ ∈ (0, 1] (load stepping), halved when Newton fails to converge or converges to an
unstable equilibrium (a negative eigenvalue of the tangent stiffness: under a large load, Newton
started from the straight rod can land on a folded shape that is a saddle of the energy); where
the load path itself loses stability (buckling) the result says so (``stable``, a warning).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from locodyn.cosserat.actuation import actuation_force, actuation_stress, check_tendons
from locodyn.cosserat.grid import GVSGrid, TipBody
from locodyn.cosserat.muscles import check_muscles, muscle_forces
from locodyn.cosserat.rod import Rod
from locodyn.cosserat.wrench import distal_wrench, static_density, static_tip
from locodyn.cosserat._checks import finite_number, fluid_density

#: Newton stops when ‖r‖ ≤ RESIDUAL_TOL · (‖K q‖ + ‖Q‖ + ‖∫ΦᵀΛ_a‖), or ‖r‖ at round-off (a
#: few ulp of the largest term)
RESIDUAL_TOL = 1e-12
#: Newton iterations per load increment before the increment is halved
MAX_ITERATIONS = 30
#: an equilibrium is stable when no eigenvalue of its tangent stiffness has a real part below
#: −STABILITY_TOL × the largest modulus (the tangent's ∂Q/∂q is a central difference: ~1e-8)
STABILITY_TOL = 1e-7
#: an unstable increment is retried in halves down to this load step; below it, the path itself
#: is taken to lose stability there (buckling) and the rest is solved without the check
STABILITY_MIN_STEP = 1.0 / 64.0
#: the smallest load increment before giving up
MIN_INCREMENT = 1e-4


@dataclass
class Equilibrium:
    """A static shape. SI units; section quantities at the grid's nodes X.

    Attributes:
        X: (k,) reference arc lengths of the sections (m), 0 at the clamp, L at the tip.
        positions: (k, 3) section centres in the clamp (= world) frame (m).
        rotations: (k, 3, 3) section frames in the world (x = tangent).
        q: (n,) GVS coordinates.
        strain: (k, 6) ξ(X) (—, rad/m).
        stress: (k, 6) the material stress Σ(ξ − ξ₀) (N, N m), section frame: the wrench the
            material beyond X exerts on the material before (components the rod locks carry a
            reaction that the GVS coordinates do not give: 0 there).
        actuation: (k, 6) the tendons' and the muscles' stress Λ_a (N, N m): with no external
            load the material stress balances it, stress + actuation = 0 (on the modes: exactly
            where Λ_a lies in the span of Σ Φ).
        iterations: Newton iterations, all increments together.
        increments: load increments taken.
        stable: whether the shape is a stable equilibrium (its tangent stiffness has no negative
            eigenvalue); False after a RuntimeWarning that the load path lost stability.
        residual: ‖r(q)‖ at the solution (N m per unit q).
        internal_wrench: (k, 6) Λ(X) = (N, C) (N, N m), section frame of X, all six
            components: the wrench the part beyond X exerts on the part before it, from the
            balance of the distal part [X, L] under its external loads (weight and buoyancy, tip
            loads, a tip body's weight; :func:`~locodyn.cosserat.wrench.distal_wrench`). It is
            the *total* section wrench — material + tendons + muscles (a cut at X cuts the
            tendons too) —, so in the free components it equals stress + actuation to the GVS
            discretisation error, and in the locked ones it gives the reaction ``stress`` lacks.
    """

    X: np.ndarray
    positions: np.ndarray
    rotations: np.ndarray
    q: np.ndarray
    strain: np.ndarray
    stress: np.ndarray
    actuation: np.ndarray
    iterations: int
    increments: int
    residual: float
    stable: bool = True
    internal_wrench: np.ndarray | None = None

    @property
    def tip_position(self):
        """(3,) position of the X = L section (m)."""
        return self.positions[-1]


def _check_clamp(clamp):
    if clamp != "base":
        raise ValueError(f"clamp must be 'base' (the base section fixed at the world frame), "
                         f"found {clamp!r}")


def _solve(grid, tendons, q, lam, gravity, tip_world, tip_body, t, muscle=None):
    """Newton on r(q) at load factor lam; returns (q, iterations, ‖r‖, converged). ``muscle``
    (n,): the muscles' ∫ Φᵀ Λ_m dX (a constant: no term in the iteration matrix), or None."""
    zero = np.zeros(grid.n)
    best = np.inf
    for it in range(MAX_ITERATIONS + 1):
        _, _, Q, _ = grid.evaluate(q, zero, lam * gravity, lam * tip_world, lam * tip_body)
        A, dA = actuation_force(grid, tendons, q, t, jacobian=True)
        Kq = grid.K @ q
        # r(q) = K q + λ ∫ΦᵀΛ_a − Q(λ)
        r = Kq + lam * A - Q
        norm = np.linalg.norm(r)
        scale = np.linalg.norm(Kq) + np.linalg.norm(Q) + lam * np.linalg.norm(A)
        if muscle is not None:
            # r += λ ∫ΦᵀΛ_m (the muscles, frozen in time)
            r = r + lam * muscle
            norm = np.linalg.norm(r)
            scale += lam * np.linalg.norm(muscle)
        if norm <= RESIDUAL_TOL * scale or norm <= 1e-15 * (scale + 1e-300) * grid.n:
            return q, it, norm, True
        if it == MAX_ITERATIONS or not np.isfinite(norm) or (it > 3 and norm > 1e3 * best):
            return q, it, norm, False
        best = min(best, norm)
        # iteration matrix K + λ ∂A/∂q − ∂Q/∂q
        H = grid.K + lam * dA - grid.external_tangent(q, lam * gravity, lam * tip_world,
                                                      lam * tip_body)
        q = q - np.linalg.solve(H, r)
    return q, MAX_ITERATIONS, norm, False


def _stable(grid, tendons, q, lam, gravity, tip_world, tip_body):
    """Whether q is a stable equilibrium at load factor lam: every eigenvalue of the tangent
    K + λ ∂A/∂q − ∂Q/∂q has a real part above −STABILITY_TOL × the largest modulus (a folded
    shape that Newton can reach from far away is a saddle of the potential energy)."""
    _, dA = actuation_force(grid, tendons, q, 0.0, jacobian=True)
    H = grid.K + lam * dA - grid.external_tangent(q, lam * gravity, lam * tip_world, lam * tip_body)
    eig = np.linalg.eigvals(H)
    return float(eig.real.min()) > -STABILITY_TOL * float(np.abs(eig).max())


def equilibrium(rod, tip_force=None, tip_torque=None, gravity=None, clamp="base", *,
                tip_wrench=None, actuators=(), tip_body=None, intervals=8, q0=None,
                increments=1, buoyancy=None, muscles=None, muscle_time=None):
    """The static shape of a rod clamped at X = 0 under dead loads, by Newton on q.

    Args:
        rod: a :class:`~locodyn.cosserat.rod.Rod`; its free components and bases are the GVS
            coordinates (lock what the model should not have, e.g. stretch and shear for the
            elastica).
        tip_force: (3,) dead force at the tip section's centre, world frame (N); 0 by default.
        tip_torque: (3,) dead couple on the tip section, world frame (N m); 0 by default.
        gravity: (3,) gravity (m/s²) in the world frame; 0 by default.
        clamp: "base": the X = 0 section fixed at the world frame, reference centreline along +x.
        tip_wrench: (6,) a follower wrench (F, τ) in the tip section frame (N, N m).
        actuators: :class:`~locodyn.cosserat.actuation.Tendon` objects (their tension at t = 0).
        tip_body: a :class:`~locodyn.cosserat.grid.TipBody` (its weight).
        intervals: pieces of the quadrature / Magnus grid (:class:`GVSGrid`).
        q0: (n,) initial guess (0: the reference shape).
        increments: initial number of equal load increments (halved adaptively when Newton fails
            or lands on an unstable equilibrium).
        buoyancy: the density ρ_f (kg/m³, ≥ 0) of a fluid at rest: Archimedes' force
            −ρ_f A(X) g per unit length on the sections (:mod:`~locodyn.cosserat.buoyancy`; not
            on a tip body); None: none.
        muscles: :class:`~locodyn.cosserat.muscles.MuscleTorques` (one or several): their
            internal couple Λ_m(X, t) frozen at t = ``muscle_time``, on the internal-force side
            (as in :func:`~locodyn.cosserat.dynamics.simulate_soft`): a couple τ uniform in X
            bends the rod to the curvature τ/EI of its component. Scaled with the loads by the
            load stepping.
        muscle_time: the instant (s) at which the muscles' couples are taken; None: the end of
            their longest ramp (max ramp_up_time, the first instant at full amplitude).

    Returns:
        :class:`Equilibrium`.
    """
    if not isinstance(rod, Rod):
        raise ValueError(f"equilibrium: rod must be a locodyn.cosserat.Rod, found {rod!r}")
    _check_clamp(clamp)
    tendons = check_tendons(actuators)
    if tip_body is not None and not isinstance(tip_body, TipBody):
        raise ValueError(f"equilibrium: tip_body must be a TipBody or None, found {tip_body!r}")
    grid = GVSGrid(rod, intervals, tip_body,
                   buoyancy=fluid_density("equilibrium", "buoyancy", buoyancy))
    F = grid.vector("tip_force (N)", tip_force)
    tau = grid.vector("tip_torque (N m)", tip_torque)
    g = grid.vector("gravity (m/s²)", gravity)
    wb = grid.vector("tip_wrench (N, N m)", tip_wrench, 6)
    q = grid.coordinates("q0", q0).copy()
    if isinstance(increments, bool) or not isinstance(increments, (int, np.integer)) \
            or increments < 1:
        raise ValueError(f"equilibrium: increments must be an integer ≥ 1, found {increments!r}")
    tip_world = np.concatenate([F, tau])
    muscles = check_muscles(muscles)
    if muscle_time is None:
        t_m = max((m.ramp_up_time for m in muscles), default=0.0)
    else:
        t_m = finite_number("equilibrium: muscle_time (s)", muscle_time)
    # ∫ Φᵀ Λ_m(X, t_m) dX (n,): the muscles' generalised force, constant in q
    muscle = muscle_forces(grid, muscles, [t_m])[0] if muscles else None
    lam, step = 0.0, 1.0 / increments
    total, taken, stable = 0, 0, True
    norm = 0.0
    while lam < 1.0:
        target = min(1.0, lam + step)
        q_new, it, norm, ok = _solve(grid, tendons, q.copy(), target, g, tip_world, wb, 0.0,
                                     muscle)
        total += it
        if ok and stable and not _stable(grid, tendons, q_new, target, g, tip_world, wb):
            if step > STABILITY_MIN_STEP:
                # an increment that lands on an unstable equilibrium is retried in smaller steps
                ok = False
            else:
                # a small increment from a stable shape: the path itself loses stability here
                stable = False
                warnings.warn(f"equilibrium: the equilibrium path becomes unstable at load factor "
                              f"{target:.4g} (a negative eigenvalue of the tangent stiffness: "
                              f"buckling); the shape returned is an unstable equilibrium",
                              RuntimeWarning, stacklevel=2)
        if ok:
            q, lam = q_new, target
            taken += 1
            step = min(2.0 * step, 1.0)
        else:
            step *= 0.5
            if step < MIN_INCREMENT:
                raise RuntimeError(f"equilibrium: Newton did not converge (residual {norm:.3e} at "
                                   f"load factor {target:.4g}); try more increments or modes")
    R, p = grid.poses(q)
    xi = grid.strain(q)
    # Λ = Σ (ξ − ξ₀), Λ_a = Σ_i T_i (t_c, d × t_c)
    stress = np.einsum("kij,kj->ki", grid.Sigma, xi - grid.xi0)
    # Λ_a of the tendons + Σ_m Λ_m(X, t_m) of the muscles
    actuation = actuation_stress(grid, tendons, xi, 0.0)
    for m in muscles:
        actuation = actuation + m.stress(grid.X, rod.length, t_m)
    # Λ(X) = Ad*_{g(X)⁻¹} [∫_X^L Ad*_g f̄ ds + Ad*_{g(L)} f_L] (the distal part's balance)
    wrench = distal_wrench(grid, R, p, static_density(grid, R, g),
                           static_tip(grid, R, tip_world, wb, g))
    return Equilibrium(X=grid.X.copy(), positions=p, rotations=R, q=q, strain=xi, stress=stress,
                       actuation=actuation, iterations=total,
                       increments=taken, residual=float(norm), stable=stable,
                       internal_wrench=wrench)


__all__ = ["MAX_ITERATIONS", "RESIDUAL_TOL", "STABILITY_TOL", "Equilibrium", "equilibrium"]
