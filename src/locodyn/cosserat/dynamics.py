"""Dynamics of a soft rod clamped at its base: GVS equations, implicit generalised-α integrator.

The GVS equations of motion (Renda et al. 2018; Boyer et al. 2021) on the coordinates q (n,):

    M(q) q̈ + b(q, q̇) + K q + D q̇ + ∫ Φᵀ Λ_a(ξ, t) dX = Q_g(q) + Q_tip(q)

(M, b, Q by the recursive kernels of :mod:`~locodyn.cosserat.gvs`, K, D, tendons by Gauss
quadrature) are integrated by the generalised-α method of Chung & Hulbert in the form of Arnold
& Brüls (2007): the equations hold exactly at every t_{n+1}, with a pseudo-acceleration a,

    (1 − α_m) a_{n+1} + α_m a_n = (1 − α_f) q̈_{n+1} + α_f q̈_n
    q_{n+1} = q_n + h q̇_n + h² (1/2 − β) a_n + h² β a_{n+1}
    q̇_{n+1} = q̇_n + h (1 − γ) a_n + h γ a_{n+1}

α_m = (2ρ∞ − 1)/(ρ∞ + 1), α_f = ρ∞/(ρ∞ + 1), γ = 1/2 + α_f − α_m, β = (γ + 1/2)²/4: second
order, unconditionally stable on linear problems, ρ∞ ∈ [0, 1] the spectral radius at h → ∞
(ρ∞ = 1: no numerical dissipation, the trapezoidal rule). Each step solves the exact residual
for q̈_{n+1} by Newton with the iteration matrix

    S = M + γ' ∂r/∂q̇ + β' ∂r/∂q,  β' = β h² c, γ' = γ h c,  c = (1 − α_f)/(1 − α_m)

(∂r/∂q holds K, the tendons' stiffness, the geometric stiffness of gravity and of the tip load
and ∂(M q̈ + b)/∂q; ∂r/∂q̇ holds D and ∂b/∂q̇), formed by central differences of the exact
residual at the predictor every :data:`TANGENT_EVERY` steps and improved by Broyden's rank-one
update after every iteration: an iteration matrix only — the converged step zeroes the exact
residual to :data:`NEWTON_TOL`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from locodyn.cosserat import gvs
from locodyn.cosserat._checks import finite_number, fluid_density
from locodyn.cosserat.added_mass import added_mass_density
from locodyn.cosserat.buoyancy import buoyancy_potential
from locodyn.cosserat.actuation import check_tendons, tendon_arrays, tendon_force
from locodyn.cosserat.contact import (P_RFT, check_drag, drag_power, ground_arrays, ground_wrench,
                                      quadratic_arrays, quadratic_power, quadratic_wrench)
from locodyn.cosserat.grid import TANGENT_STEP, GVSGrid, TipBody
from locodyn.cosserat.muscles import check_muscles
from locodyn.cosserat.rod import Rod
from locodyn.cosserat.tail import T_ON, check_lighthill, tail_array, tail_force, tail_power
from locodyn.cosserat.trajectory import RodTrajectory
from locodyn.cosserat.wrench import record_wrenches

#: Newton stops when ‖r‖ ≤ NEWTON_TOL · (‖M q̈‖ + ‖b‖ + ‖K q‖ + ‖D q̇‖ + ‖A‖ + ‖Q‖), the scale of
#: the terms that cancel in r (each is exact to round-off, so ‖r‖ cannot go far below 1e-15 of it)
NEWTON_TOL = 1e-10
#: Newton iterations per step before the step is declared failed
NEWTON_MAX_ITERATIONS = 25
#: the same for a free rod: on a ground whose friction slope μN/v_tol is far steeper than M/dt
#: a few steps need many damped iterations (observed ≤ 176 in the soft-snake case at
#: dt = 5e-3 s, v_tol = 1e-4 m/s; 6 on average)
FREE_NEWTON_MAX_ITERATIONS = 400
#: the iteration matrix S is formed again every TANGENT_EVERY steps, and within a step that has
#: taken NEWTON_REFRESH iterations (S only sets the convergence rate, never the solution)
TANGENT_EVERY = 20
NEWTON_REFRESH = 8


def alpha_parameters(rho_inf):
    """(α_m, α_f, γ, β) of the generalised-α method for the spectral radius ρ∞ ∈ [0, 1]."""
    r = float(rho_inf)
    if not (0.0 <= r <= 1.0):
        raise ValueError(f"rho_inf must be in [0, 1], found {rho_inf!r}")
    am = (2.0 * r - 1.0) / (r + 1.0)
    af = r / (r + 1.0)
    gamma = 0.5 + af - am
    beta = 0.25 * (gamma + 0.5) ** 2
    return am, af, gamma, beta


@njit(cache=True)
def _terms(q, v, tensions, h, Phi_m, xi0_m, Mw, Mg, K, D, gravity, tip_world, tip_body,
           xi0_q, Phi_q, PwT_q, offsets, work, f_act, J_act, free=False):
    """M (work), the force f = b + K q + D q̇ + A − Q (n,), its scale (see NEWTON_TOL) and the
    gravity potential (J); ``free``: a free head; Mw the inertia (with an added mass), Mg the
    rigid one (the weight) (:func:`gvs.assemble`)."""
    R, p, J, eta, etadot, M, b, Q = work
    V = gvs.assemble(q, v, h, Phi_m, xi0_m, Mw, Mg, gravity, tip_world, tip_body, R, p, J, eta,
                     etadot, M, b, Q, free)
    tendon_force(q, xi0_q, Phi_q, PwT_q, offsets, tensions, f_act, J_act)
    Kq = K @ q
    Dv = D @ v
    f = b + Kq + Dv + f_act - Q
    scale = (np.sqrt(b @ b) + np.sqrt(Kq @ Kq) + np.sqrt(Dv @ Dv) + np.sqrt(f_act @ f_act)
             + np.sqrt(Q @ Q))
    return f, scale, V


@njit(cache=True)
def _clamped_terms(q, v, tensions, h, Phi_m, xi0_m, Mw, Mg, K, D, gravity, tip_world, tip_body,
                   xi0_q, Phi_q, PwT_q, offsets, work, f_act, J_act, drag, tail):
    """:func:`_terms` of a clamped rod with the viscous drag of resistive force theory and
    Lighthill's tail force: f − Q_drag − Q_tail (n,), Q_drag = Σ_k w_k J_kᵀ (−c_t V_x, −c_n V_y,
    −c_n V_z, 0, 0, 0) (the drag block of :func:`contact.ground_wrench`, the ground off);
    ``drag`` = (params, w, ρA, r, Q_drag work, quad) of :func:`contact.ground_arrays`, its P_RFT
    entry 0 without RFT drag (f untouched), and quad (S+1, 3) of :func:`contact.quadratic_arrays`
    (the quadratic drag, Σ_k w_k J_kᵀ (f_k, 0) of :func:`contact.quadratic_wrench`; (0, 3):
    none); Q_tail = J(L)ᵀ (F, 0) of :func:`tail.tail_force` (F from the
    tail section's velocity, section frame, N), ``tail`` = (on, m₁, m₂) of
    :func:`tail.tail_array`, f untouched when off — the free rod's term (``free._residual``)."""
    f, scale, V = _terms(q, v, tensions, h, Phi_m, xi0_m, Mw, Mg, K, D, gravity, tip_world,
                         tip_body, xi0_q, Phi_q, PwT_q, offsets, work, f_act, J_act)
    params, w, line, radius, Qd, quad = drag
    if params[P_RFT] != 0.0:
        R, p, J, eta = work[0], work[1], work[2], work[3]
        # Q_drag = Σ w_k J_kᵀ (Rᵀ F_k, 0); the head pose (only the ground uses it) is the clamp's,
        # R[0] = I, p[0] = 0
        ground_wrench(R[0], p[0], R, p, J, eta, w, line, radius, params, Qd)
        # r = M q̈ + b + K q + D q̇ + A − Q − Q_drag
        f -= Qd
        scale += np.sqrt(Qd @ Qd)
    if quad.shape[0] > 0:
        # r −= Σ w_k J_kᵀ (f_quadratic,k, 0)
        quadratic_wrench(work[2], work[3], w, quad, Qd)
        f -= Qd
        scale += np.sqrt(Qd @ Qd)
    if tail[T_ON] != 0.0:
        # r −= J(L)ᵀ (F_Lighthill, 0)  (the tail section's velocity eta[S], section frame)
        Qt = np.empty(q.shape[0])
        tail_force(work[2], work[3], tail, Qt)
        f -= Qt
        scale += np.sqrt(Qt @ Qt)
    return f, scale, V


@njit(cache=True)
def _integrate(q0, v0, steps, dt, every, am, af, gamma, beta, tensions, h, Phi_m, xi0_m, Mw,
               Mg, K, D, gravity, tip_world, tip_body, xi0_q, Phi_q, PwT_q, offsets, drag, work,
               tol, max_iter, tangent_step, tangent_every, out_q, out_v, out_acc, out_R, out_p,
               out_kin, out_V, out_W, stats, internal, out_Wm, tail, out_Wt):
    """Generalised-α steps; writes q, q̇, q̈, the section poses, ½q̇ᵀMq̇, V_g, the drag's
    work W (J, ≤ 0: the trapezoidal rule on its power at every step; 0 without drag) and the
    muscles' work W_m = −∫ A_m·q̇ dt (J, the same rule) every ``every`` steps into out_*;
    ``drag`` as in :func:`_clamped_terms`; ``internal``: (steps + 1, n) the muscles'
    generalised forces A_m = ∫ Φᵀ Λ_a dX at the step times (internal-force side of r, as
    K q), or (0, n) without muscles (r untouched); ``tail`` = (on, m₁, m₂) of Lighthill's tail
    force (:func:`~locodyn.cosserat.tail.tail_array`), its work W_t = ∫ F·V dt (J, the same
    rule) into out_Wt (0 when off); stats = (Newton iterations, kernel evaluations, largest
    iterations in a step, failed step index + 1 or 0)."""
    n = q0.shape[0]
    R, p, J, eta, etadot, M, b, Q = work
    f_act = np.zeros(n)
    J_act = np.zeros((n, n))
    q = q0.copy()
    v = v0.copy()
    # q̈₀ from M q̈₀ = −f(q₀, q̇₀)
    f, _, V = _clamped_terms(q, v, tensions[0], h, Phi_m, xi0_m, Mw, Mg, K, D, gravity,
                             tip_world, tip_body, xi0_q, Phi_q, PwT_q, offsets, work, f_act,
                             J_act, drag, tail)
    muscles = internal.shape[0] > 0
    if muscles:
        # r = M q̈ + f + A_m: the muscles' stress on the internal-force side (as K q)
        f = f + internal[0]
    acc = np.linalg.solve(M, -f)
    a = acc.copy()
    acc_old = acc.copy()
    out_q[0] = q
    out_v[0] = v
    out_acc[0] = acc
    out_R[0] = R
    out_p[0] = p
    out_kin[0] = 0.5 * v @ (M @ v)
    out_V[0] = V
    # the drag's power at t_0 (the work arrays hold that state)
    power = drag_power(eta, drag[1], drag[0]) + quadratic_power(eta, drag[1], drag[5])
    W = 0.0
    out_W[0] = W
    # Lighthill's tail power P_t = F·V at t_0 (0 when off)
    power_t = tail_power(eta, tail)
    Wt = 0.0
    out_Wt[0] = Wt
    # the muscles' power P_m = −A_m·q̇ at t_0 (their generalised force is −A_m)
    power_m = -(internal[0] @ v) if muscles else 0.0
    Wm = 0.0
    out_Wm[0] = Wm
    c = (1.0 - af) / (1.0 - am)
    bp = beta * dt * dt * c
    gp = gamma * dt * c
    evals = 1
    iters = 0
    worst = 0
    zero = np.zeros(n)
    Sm = np.empty((n, n))
    refresh = True
    for step in range(steps):
        T = tensions[step + 1]
        # predictor: q̈_{n+1} = 2 q̈_n − q̈_{n−1} (q̈_n after the first step)
        acc_new = 2.0 * acc - acc_old if step > 0 else acc.copy()
        a_new = (af * acc - am * a + (1.0 - af) * acc_new) / (1.0 - am)
        q_new = q + dt * v + dt * dt * ((0.5 - beta) * a + beta * a_new)
        v_new = v + dt * ((1.0 - gamma) * a + gamma * a_new)
        converged = False
        broyden = False
        delta = np.zeros(n)
        for it in range(max_iter + 1):
            f, scale, V = _clamped_terms(q_new, v_new, T, h, Phi_m, xi0_m, Mw, Mg, K, D,
                                         gravity, tip_world, tip_body, xi0_q, Phi_q, PwT_q,
                                         offsets, work, f_act, J_act, drag, tail)
            evals += 1
            Ma = M @ acc_new
            # r = M q̈ + b + K q + D q̇ + A − Q (+ A_m, the muscles: a function of t only)
            r = Ma + f
            if muscles:
                r += internal[step + 1]
                scale += np.sqrt(internal[step + 1] @ internal[step + 1])
            if np.sqrt(r @ r) <= tol * (scale + np.sqrt(Ma @ Ma)):
                converged = True
                break
            if it == max_iter:
                break
            if it > 0 and broyden:
                # Broyden's update from the last step δ: S += r δᵀ/(δᵀδ) (as S δ = −r_prev)
                Sm += np.outer(r, delta) / (delta @ delta)
            if refresh or it == NEWTON_REFRESH:
                refresh = False
                # S = M + γ' ∂r/∂q̇ + β' ∂r/∂q at fixed q̈ (differences of the exact residual;
                # A_m(t) depends on neither q nor q̇: no term)
                Sm[:, :] = M
                for i in range(n):
                    e = tangent_step * max(1.0, abs(q_new[i]))
                    dq = np.zeros(n)
                    dq[i] = e
                    rp, _, _ = _clamped_terms(q_new + dq, v_new, T, h, Phi_m, xi0_m, Mw, Mg,
                                              K, D, gravity, tip_world, tip_body, xi0_q,
                                              Phi_q, PwT_q, offsets, work, f_act, J_act,
                                              drag, tail)
                    rp += M @ acc_new
                    rm, _, _ = _clamped_terms(q_new - dq, v_new, T, h, Phi_m, xi0_m, Mw, Mg,
                                              K, D, gravity, tip_world, tip_body, xi0_q,
                                              Phi_q, PwT_q, offsets, work, f_act, J_act,
                                              drag, tail)
                    rm += M @ acc_new
                    Sm[:, i] += bp * (rp - rm) / (2.0 * e)
                    ev = tangent_step * max(1.0, abs(v_new[i]))
                    dv = np.zeros(n)
                    dv[i] = ev
                    rp, _, _ = _clamped_terms(q_new, v_new + dv, T, h, Phi_m, xi0_m, Mw, Mg,
                                              K, D, gravity, tip_world, tip_body, xi0_q,
                                              Phi_q, PwT_q, offsets, work, f_act, J_act,
                                              drag, tail)
                    rm, _, _ = _clamped_terms(q_new, v_new - dv, T, h, Phi_m, xi0_m, Mw, Mg,
                                              K, D, gravity, tip_world, tip_body, xi0_q,
                                              Phi_q, PwT_q, offsets, work, f_act, J_act,
                                              drag, tail)
                    Sm[:, i] += gp * (rp - rm) / (2.0 * ev)
                    evals += 4
            delta = np.linalg.solve(Sm, -r)
            broyden = True
            acc_new += delta
            a_new += c * delta
            q_new += bp * delta
            v_new += gp * delta
            iters += 1
            worst = max(worst, it + 1)
        if not converged:
            stats[0], stats[1], stats[2], stats[3] = iters, evals, worst, step + 1
            return
        acc_old = acc
        q, v, acc, a = q_new, v_new, acc_new, a_new
        # W₊ = W + h (P + P₊)/2, P₊ at the accepted state (the last evaluation)
        power_new = drag_power(eta, drag[1], drag[0]) + quadratic_power(eta, drag[1], drag[5])
        W += 0.5 * dt * (power + power_new)
        power = power_new
        # W_t₊ = W_t + h (P_t + P_t₊)/2, P_t = F·V at the tail
        power_t_new = tail_power(eta, tail)
        Wt += 0.5 * dt * (power_t + power_t_new)
        power_t = power_t_new
        # W_m₊ = W_m + h (P_m + P_m₊)/2, P_m = −A_m·q̇
        if muscles:
            power_m_new = -(internal[step + 1] @ v)
            Wm += 0.5 * dt * (power_m + power_m_new)
            power_m = power_m_new
        if (step + 1) % tangent_every == 0:
            refresh = True
        if (step + 1) % every == 0:
            k = (step + 1) // every
            out_q[k] = q
            out_v[k] = v
            out_acc[k] = acc
            # the last evaluation was at the accepted state
            out_R[k] = R
            out_p[k] = p
            out_kin[k] = 0.5 * v @ (M @ v)
            out_V[k] = V
            out_W[k] = W
            out_Wm[k] = Wm
            out_Wt[k] = Wt
    stats[0], stats[1], stats[2], stats[3] = iters, evals, worst, 0


def _tensions(tendons, times):
    """(N, m) tendon tensions at the step times (N)."""
    if not tendons:
        return np.zeros((times.shape[0], 0))
    return np.array([[t.tension_at(s) for t in tendons] for s in times])


def simulate_soft(rod, duration, dt, gravity=(0.0, 0.0, -9.81), clamp="base", *, q0=None,
                  qdot0=None, tip_force=None, tip_torque=None, tip_wrench=None, actuators=(),
                  tip_body=None, intervals=8, rho_inf=0.9, output_every=1, head=None,
                  head_twist=None, muscles=None, ground=None, drag=None, added_mass=None,
                  buoyancy=None, lighthill=None):
    """Simulate a soft rod clamped at X = 0, or free (generalised-α on the GVS equations).

    Args:
        rod: a :class:`~locodyn.cosserat.rod.Rod` (free components and bases: the coordinates).
        duration: simulated time (s), > 0; the number of steps is round(duration / dt).
        dt: time step h (s), > 0.
        gravity: (3,) world gravity (m/s²).
        clamp: "base": the X = 0 section fixed at the world frame, reference centreline along +x;
            None: a free rod (:mod:`~locodyn.cosserat.free`), its head at ``head``.
        q0: (n,) initial GVS coordinates (0: the reference shape).
        qdot0: (n,) initial rates (0: at rest).
        head: (R (3, 3), p (3,)) the free head's initial pose in the world (identity, 0).
        head_twist: (6,) the free head's initial twist η₀ = (V, Ω), head frame (m/s, rad/s).
        tip_force: (3,) dead tip force in the world frame (N).
        tip_torque: (3,) dead tip torque in the world frame (N m).
        tip_wrench: (6,) a follower wrench (F, τ) in the tip frame (N, N m).
        actuators: :class:`~locodyn.cosserat.actuation.Tendon` objects (tension schedules).
        tip_body: a :class:`~locodyn.cosserat.grid.TipBody` fixed to the tip.
        intervals: pieces of the quadrature / Magnus grid (:class:`GVSGrid`).
        rho_inf: the generalised-α spectral radius at infinity, in [0, 1] (1: no numerical
            dissipation).
        output_every: record every this many steps (and the initial state).
        muscles: :class:`~locodyn.cosserat.muscles.MuscleTorques` (one or several): an active
            internal couple Λ_a(X, t) (section frame, N m), its generalised force
            ∫ Φᵀ Λ_a dX (n,) on the internal-force side of the equations; clamped and free rods.
        ground: a :class:`~locodyn.cosserat.contact.AnisotropicGround`: the plane z = 0 with
            anisotropic friction and the optional velocity damping (free rods only).
        drag: a :class:`locodyn.forces.ResistiveForceTheory` (c_t, c_n N s/m²): the viscous
            drag F = −c_t (v·t) t − c_n (v − (v·t) t) (N/m, world) of a fluid at rest on every
            section, t = R e_x (:mod:`~locodyn.cosserat.contact`); or a quadratic (Morison)
            drag, a :class:`locodyn.cosserat.QuadraticDrag` (ρ_f, C_d, C_f) or
            :class:`locodyn.forces.QuadraticDrag` (ρ_f, C_n, C_t): f = (−c_x |V_x| V_x,
            −c_y u_n V_y, −c_z u_n V_z) (N/m, section frame, u_n = √(V_y² + V_z²), c_x =
            ½ ρ_f C_f π (a + b), c_y = ½ ρ_f C_d 2b, c_z = ½ ρ_f C_d 2a for the semi-axes a, b
            along y, z); or a tuple of one of each, both acting (a viscous and a quadratic part of
            the same fluid's drag); clamped and free rods.
        added_mass: the added (virtual) mass per unit length 𝓐 of an ideal fluid at rest
            (:mod:`~locodyn.cosserat.added_mass`): a symmetric positive semi-definite (6, 6)
            matrix in the section frame, (linear, angular) order (kg/m, kg m/m, kg m²/m),
            constant along X, or a callable X (k,) -> (k, 6, 6), e.g.
            :func:`~locodyn.cosserat.added_mass.section_added_mass`; None: none. It enters the
            inertia only (M and the bias with 𝓜 + 𝓐); the weight, the gravity potential and the
            mass records use the rigid 𝓜 (no weight, no buoyancy). Clamped and free rods.
        buoyancy: the density ρ_f (kg/m³, ≥ 0) of a fluid at rest: Archimedes' force
            −ρ_f A(X) g per unit length at the centreline (N/m, world; opposite to gravity) on
            every section (:mod:`~locodyn.cosserat.buoyancy`; not on a tip body), through the
            same kernel as the weight, whose ρ A becomes (ρ − ρ_f) A; None: none. Its potential
            ρ_f ∫ A gᵀ p dX is energy["buoyancy"]. Clamped and free rods.
        lighthill: Lighthill's reactive force at the tail X = L of a free or clamped rod
            (:mod:`~locodyn.cosserat.tail`): the fluid's density ρ_f (kg/m³, ≥ 0) or a
            :class:`~locodyn.cosserat.loads.LighthillTail`; the point force
            F = −u (m₁ w₁ n₁ + m₂ w₂ n₂) + ½ (m₁ w₁² + m₂ w₂²) t on the tail section (t = −x,
            n₁ = y, n₂ = z, V its velocity, section frame, u = V·t, w_k = V·n_k; m₁, m₂ the
            strip added masses of :func:`~locodyn.cosserat.added_mass.section_added_mass` at
            X = L), in the implicit residual; its work ∫ F·V dt is energy["lighthill_work"]
            (J). Pass the same fluid's ``added_mass`` for the theory's body term. Clamped and
            free rods (the same generalised force J(L)ᵀ (F, 0) in either residual).

    Returns:
        :class:`~locodyn.cosserat.trajectory.RodTrajectory` at the recorded times, sections at
        the grid nodes X (world frame); energies kinetic ½ vᵀMv (with ``added_mass``, M holds
        𝓜 + 𝓐: the kinetic energy of body + fluid, the one an ideal fluid conserves), elastic
        ½ qᵀKq, gravity −Σ m gᵀp (the rigid weight's), buoyancy ρ_f ∫ A gᵀp dX (with
        ``buoyancy``), load −Fᵀp_L (a dead tip force, clamped rods), tendon
        Σ T ℓ_cable (a potential for constant T); a free rod also has head_R, head_p,
        head_twist and momentum (P, H) in the world frame about its origin (with
        ``added_mass``, the total impulse of body + fluid, the head rows of M v, which no
        internal force changes); with ``drag``, energy["drag_work"] (J, ≤ 0) the
        drag's work ∫₀ᵗ ∫ F·v dX dt (trapezoidal rule on its power at every step); with
        ``muscles``, energy["muscle_work"] (J) the muscles' work −∫₀ᵗ (∫ Φᵀ Λ_a dX)·q̇ dt (the
        same rule; a free rod's q̇ with the head twist); with ``lighthill``,
        energy["lighthill_work"] (J) the tail force's work (the same rule); with ``ground``,
        energy["ground_work"] (J) the ground's work ∫ Q_g·v dt (the contact's penalty
        spring-damper, the friction and the velocity damping; the same rule), so that kinetic +
        elastic + gravity (+ buoyancy) − drag_work − muscle_work − lighthill_work − ground_work
        is conserved to the integrator's accuracy (without viscosity, whose work is not
        recorded).
        ``internal_wrench`` (N, k, 6): Λ(X, t) = (N, C) (N, N m, section frames), all six
        components, from the balance of the distal part with its inertial wrench at the
        recorded accelerations (:func:`~locodyn.cosserat.wrench.record_wrenches`, evaluated at
        its first access), with every load of the run in the distal part's balance: the weight
        and buoyancy, the added mass, the tip loads and body, Lighthill's tail force, the drag
        (RFT, quadratic or both) and the ground with its velocity damping (their densities at
        each node from its recorded pose and twist).

    Raises:
        ValueError: bad input (the message names the argument).
        RuntimeError: Newton failed in a step (reduce dt).
    """
    if not isinstance(rod, Rod):
        raise ValueError(f"simulate_soft: rod must be a locodyn.cosserat.Rod, found {rod!r}")
    if clamp not in ("base", None):
        raise ValueError(f"simulate_soft: clamp must be 'base' (the base section fixed at the "
                         f"world frame) or None (a free rod), found {clamp!r}")
    duration = finite_number("simulate_soft: duration (s)", duration, positive=True)
    dt = finite_number("simulate_soft: dt (s)", dt, positive=True)
    if isinstance(output_every, bool) or not isinstance(output_every, (int, np.integer)) \
            or output_every < 1:
        raise ValueError(f"simulate_soft: output_every must be an integer ≥ 1, found "
                         f"{output_every!r}")
    tendons = check_tendons(actuators)
    muscles = check_muscles(muscles)
    drag = check_drag(drag)
    buoyancy = fluid_density("simulate_soft", "buoyancy", buoyancy)
    lighthill = check_lighthill(lighthill)
    if clamp is not None and ground is not None:
        raise ValueError(f"simulate_soft: the ground is implemented for a free rod "
                         f"(clamp=None) only, found clamp={clamp!r} with ground={ground!r}")
    if tip_body is not None and not isinstance(tip_body, TipBody):
        raise ValueError(f"simulate_soft: tip_body must be a TipBody or None, found {tip_body!r}")
    am, af, gamma, beta = alpha_parameters(rho_inf)
    grid = GVSGrid(rod, intervals, tip_body, base="clamped" if clamp == "base" else "free",
                   buoyancy=buoyancy)
    # the inertia of the equations: w_k (𝓜 + 𝓐)(X_k); the rigid grid.Mw keeps the weight
    if added_mass is None:
        inertia = grid.Mw
    else:
        inertia = grid.Mw + grid.w[:, None, None] * added_mass_density(added_mass, grid.X)
    g = grid.vector("gravity (m/s²)", gravity)
    F = grid.vector("tip_force (N)", tip_force)
    tau = grid.vector("tip_torque (N m)", tip_torque)
    wb = grid.vector("tip_wrench (N, N m)", tip_wrench, 6)
    ns = rod.basis.size
    q = grid.vector("q0", q0, ns)
    v = grid.vector("qdot0", qdot0, ns)
    steps = max(1, int(round(duration / dt)))
    times = np.arange(steps + 1) * dt
    tensions = _tensions(tendons, times)
    offsets = tendon_arrays(tendons)
    outputs = steps // output_every + 1
    if clamp is None:
        return _simulate_free(grid, tendons, q, v, head, head_twist, steps, dt, output_every,
                              outputs, (am, af, gamma, beta), tensions, offsets, g, F, tau, wb,
                              times, rho_inf, muscles, ground, drag, inertia, buoyancy,
                              lighthill, added_mass)
    n = grid.n
    out_q, out_v, out_acc = (np.zeros((outputs, n)) for _ in range(3))
    k = grid.X.shape[0]
    out_R, out_p = np.zeros((outputs, k, 3, 3)), np.zeros((outputs, k, 3))
    out_kin, out_V, out_W = np.zeros(outputs), np.zeros(outputs), np.zeros(outputs)
    stats = np.zeros(4, dtype=np.int64)
    tip_world = np.concatenate([F, tau])
    params, line, radius = ground_arrays(grid, None, drag)
    drag_args = (params, grid.w.copy(), line, radius, np.zeros(n), quadratic_arrays(grid, drag))
    from locodyn.cosserat.muscles import muscle_forces

    # (steps + 1, n) the muscles' ∫ Φᵀ Λ_a dX at the step times; (0, n) without muscles
    internal = muscle_forces(grid, muscles, times) if muscles else np.zeros((0, n))
    out_Wm, out_Wt = np.zeros(outputs), np.zeros(outputs)
    tail = tail_array(grid, lighthill)
    _integrate(q, v, steps, dt, output_every, am, af, gamma, beta, tensions, grid.h, grid.Phi_m,
               grid.xi0_m, inertia, grid.Mg, grid.K, grid.D, g, tip_world, wb, grid.xi0_q,
               grid.Phi_q, grid.PwT_q, offsets, drag_args, grid.work(), NEWTON_TOL,
               NEWTON_MAX_ITERATIONS, TANGENT_STEP, TANGENT_EVERY, out_q, out_v, out_acc, out_R,
               out_p, out_kin, out_V, out_W, stats, internal, out_Wm, tail, out_Wt)
    if stats[3]:
        raise RuntimeError(f"simulate_soft: Newton did not converge in step {int(stats[3])} "
                           f"(t = {stats[3] * dt:.6g} s) within {NEWTON_MAX_ITERATIONS} "
                           f"iterations; reduce dt or use more modes / intervals")
    traj = _record(grid, tendons, times[::output_every][:outputs], out_q, out_v, out_R, out_p,
                   out_kin, out_V, F, tensions[::output_every][:outputs], stats, steps, rho_inf,
                   dt)
    if drag is not None:
        traj.energy["drag_work"] = out_W
    if muscles:
        traj.energy["muscle_work"] = out_Wm
    if lighthill is not None:
        traj.energy["lighthill_work"] = out_Wt
    traj.internal_wrench = _wrenches(grid, out_q, out_v, out_acc, added_mass, g, F, tau, wb,
                                     tail, drag, None, None)
    _split_buoyancy(traj, grid, buoyancy, g)
    return traj


def _wrenches(grid, out_q, out_v, out_acc, added_mass, gravity, F, tau, wb, tail, drag, ground,
              head_R, head_p=None):
    """RodTrajectory.internal_wrench (N, S+1, 6) as a function evaluated at its first access
    (:func:`wrench.record_wrenches`), the drag (RFT, quadratic or both) and the ground (with its
    velocity damping) in the distal balance at the sections' poses and twists; head_R, head_p
    (N, 3, 3), (N, 3) a free head's (or an attached rod's clamp's) world poses, None for a
    clamped rod."""
    # 𝓜 (+ 𝓐) at the nodes, not weighted (the tip body is the grid's)
    inertia = grid.rod.mass_density(grid.X)
    if added_mass is not None:
        inertia = inertia + added_mass_density(added_mass, grid.X)
    tip_world = np.concatenate([F, tau])
    loads = None
    if drag is not None or ground is not None:
        # the environment's densities at the nodes: the parameters of the residual's kernels
        loads = ground_arrays(grid, ground, drag) + (quadratic_arrays(grid, drag),)
    return lambda: record_wrenches(grid, out_q, out_v, out_acc, inertia, gravity, tip_world, wb,
                                   tail, head_R, head_p, loads)


def _simulate_free(grid, tendons, q, v, head, head_twist, steps, dt, every, outputs, alpha,
                   tensions, offsets, g, F, tau, wb, times, rho_inf, muscles=(), ground=None,
                   drag=None, inertia=None, buoyancy=None, lighthill=None, added_mass=None):
    """The free-rod branch of :func:`simulate_soft` (Lie-group generalised-α)."""
    from locodyn.cosserat.contact import ground_arrays
    from locodyn.cosserat.free import integrate_free
    from locodyn.cosserat.muscles import muscle_forces

    inertia = grid.Mw if inertia is None else inertia

    internal = muscle_forces(grid, muscles, times)
    params, line, radius = ground_arrays(grid, ground, drag)
    ground_args = (params, grid.w.copy(), line, radius, quadratic_arrays(grid, drag))

    if head is None:
        R0, p0 = np.eye(3), np.zeros(3)
    else:
        try:
            R0, p0 = (np.asarray(x, dtype=np.float64) for x in head)
        except (TypeError, ValueError):
            raise ValueError(f"simulate_soft: head must be (R (3, 3), p (3,)), found "
                             f"{head!r}") from None
        if R0.shape != (3, 3) or p0.shape != (3,) or not np.all(np.isfinite(R0)) \
                or np.abs(R0.T @ R0 - np.eye(3)).max() > 1e-9 or np.linalg.det(R0) < 0.0:
            raise ValueError(f"simulate_soft: head must be (R (3, 3) a rotation, p (3,)), found "
                             f"{head!r}")
    eta0 = grid.vector("head_twist", head_twist, 6)
    n, k = grid.n, grid.X.shape[0]
    q_ext, v_ext = np.r_[np.zeros(6), q], np.r_[eta0, v]
    out_q, out_v = np.zeros((outputs, n)), np.zeros((outputs, n))
    out_R0, out_p0 = np.zeros((outputs, 3, 3)), np.zeros((outputs, 3))
    out_R, out_p = np.zeros((outputs, k, 3, 3)), np.zeros((outputs, k, 3))
    out_kin, out_V, out_mom = np.zeros(outputs), np.zeros(outputs), np.zeros((outputs, 6))
    out_W, out_Wm, out_Wt = np.zeros(outputs), np.zeros(outputs), np.zeros(outputs)
    out_Wg = np.zeros(outputs)
    out_acc = np.zeros((outputs, n))
    tail = tail_array(grid, lighthill)
    stats = np.zeros(5, dtype=np.int64)
    am, af, gamma, beta = alpha
    integrate_free(R0.copy(), p0.copy(), q_ext, v_ext, steps, dt, every, am, af, gamma, beta,
                   tensions, internal, grid.h, grid.Phi_m, grid.xi0_m, inertia, grid.Mg, grid.K,
                   grid.D, g, np.concatenate([F, tau]), wb, grid.xi0_q, grid.Phi_q, grid.PwT_q,
                   offsets,
                   ground_args, grid.work(), NEWTON_TOL, FREE_NEWTON_MAX_ITERATIONS,
                   TANGENT_STEP, TANGENT_EVERY,
                   out_q, out_v, out_R0, out_p0, out_R, out_p, out_kin, out_V, out_mom, out_W,
                   stats, out_Wm, tail, out_Wt, out_acc, out_Wg)
    if stats[3]:
        raise RuntimeError(f"simulate_soft: Newton did not converge in step {int(stats[3])} "
                           f"(t = {stats[3] * dt:.6g} s) within {FREE_NEWTON_MAX_ITERATIONS} "
                           f"iterations; reduce dt (or raise the ground's slip_tol)")
    # world poses: R = R₀ R_rel, p = p₀ + R₀ p_rel
    R = np.einsum("tij,tkjl->tkil", out_R0, out_R)
    p = out_p0[:, None, :] + np.einsum("tij,tkj->tki", out_R0, out_p)
    traj = _record(grid, tendons, times[::every][:outputs], out_q, out_v, R, p, out_kin, out_V,
                   np.zeros(3), tensions[::every][:outputs], stats, steps, rho_inf, dt)
    traj.stats["tangents"] = int(stats[4])
    traj.q, traj.qdot = out_q[:, 6:].copy(), out_v[:, 6:].copy()
    traj.head_R, traj.head_p, traj.head_twist = out_R0, out_p0, out_v[:, :6].copy()
    traj.momentum = out_mom
    traj.internal_wrench = _wrenches(grid, out_q, out_v, out_acc, added_mass, g, F, tau, wb,
                                     tail, drag, ground, out_R0, out_p0)
    if drag is not None:
        traj.energy["drag_work"] = out_W
    if muscles:
        traj.energy["muscle_work"] = out_Wm
    if lighthill is not None:
        traj.energy["lighthill_work"] = out_Wt
    if ground is not None:
        traj.energy["ground_work"] = out_Wg
    _split_buoyancy(traj, grid, buoyancy, g)
    traj.method = "free head, Lie-group " + traj.method
    return traj


def _split_buoyancy(traj, grid, buoyancy, gravity):
    """energy["gravity"] (the kernels' V of the net weight (ρ − ρ_f) A g) split into the rigid
    weight's potential and energy["buoyancy"] = ρ_f ∫ A gᵀ p dX (world positions p)."""
    if buoyancy is None:
        return
    # V_net = V_g + V_b, V_b = Σ_k w_k ρ_f A_k gᵀ p_k
    V_b = buoyancy_potential(grid, buoyancy, gravity, traj.p)
    traj.energy["gravity"] = traj.energy["gravity"] - V_b
    traj.energy["buoyancy"] = V_b


def _record(grid, tendons, t, out_q, out_v, R, p, kinetic, gravity, F, tensions, stats, steps,
            rho_inf, dt):
    """The RodTrajectory of recorded states: strains, stresses, energies."""
    N = t.shape[0]
    # ξ = ξ₀ + Φ q;  Λ = Σ (ξ − ξ₀) + Υ Φ q̇ (material stress; the tendons' Λ_a is apart)
    strain = grid.xi0[None] + np.einsum("kin,tn->tki", grid.Phi, out_q)
    stress = (np.einsum("kij,tkj->tki", grid.Sigma, strain - grid.xi0[None])
              + np.einsum("kij,kjn,tn->tki", grid.Upsilon, grid.Phi, out_v))
    elastic = 0.5 * np.einsum("ti,ij,tj->t", out_q, grid.K, out_q)
    load = -p[:, -1] @ F
    tendon = np.zeros(N)
    for i in range(N if tendons else 0):
        xi_q = grid.xi0_q + grid.Phi_q @ out_q[i]
        tendon[i] = sum(T * td.length(xi_q, grid.wq) for T, td in zip(tensions[i], tendons))
    energy = {"kinetic": kinetic, "elastic": elastic, "gravity": gravity}
    if np.any(F):
        energy["load"] = load
    if tendons:
        energy["tendon"] = tendon
    return RodTrajectory(
        t=t, X=grid.X.copy(), R=R, p=p, strain=strain, stress=stress, q=out_q.copy(),
        qdot=out_v.copy(), head_R=np.broadcast_to(np.eye(3), (N, 3, 3)).copy(),
        head_p=np.zeros((N, 3)), head_twist=np.zeros((N, 6)), energy=energy,
        stats={"steps": int(steps), "newton_iterations": int(stats[0]),
               "evaluations": int(stats[1]), "max_iterations": int(stats[2])},
        method=f"GVS ({grid.n} coordinates, {grid.intervals} intervals, Magnus-4), "
               f"generalised-alpha rho_inf={rho_inf:g}, dt={dt:g} s",
    )


__all__ = ["FREE_NEWTON_MAX_ITERATIONS", "NEWTON_MAX_ITERATIONS", "NEWTON_TOL", "alpha_parameters",
           "simulate_soft"]
