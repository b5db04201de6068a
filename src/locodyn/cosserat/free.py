"""Dynamics of a free soft rod (no clamp): a head pose on SE(3) and GVS strain coordinates.

The configuration is (g₀, q), g₀ = (R₀, p₀) the X = 0 section (the head) in the world, with
velocities v = (η₀, q̇), η₀ the head's twist in its own frame. The equations are those of
:mod:`~locodyn.cosserat.dynamics` with the Jacobians' head columns (:class:`GVSGrid` with
``base="free"``): their first six rows are the Newton–Euler equations of the whole rod about the
head, M₀₀ η̇₀ + M₀q q̈ + b₀ = Q₀. They are integrated by the Lie-group generalised-α method
(Brüls & Cardona 2010; Arnold, Brüls & Cardona 2015): with the pseudo-acceleration a,

    Δ = h v_n + h² (1/2 − β) a_n + h² β a_{n+1},   g₀ ← g₀ exp(Δ̂₀),  q ← q + Δ_q,
    v_{n+1} = v_n + h (1 − γ) a_n + h γ a_{n+1},
    (1 − α_m) a_{n+1} + α_m a_n = (1 − α_f) v̇_{n+1} + α_f v̇_n,

the residual holding exactly at t_{n+1}; Newton on v̇_{n+1} with the iteration matrix
S = S₀ + A: with the ground on, its analytic part A = M − h γ c G_v − h² β c G_x
(c = (1 − α_f)/(1 − α_m)) taken at every iterate (A = 0 without it) — the mass matrix and the
ground's slopes in the velocities and the sections' positions
(:func:`~locodyn.cosserat.contact.ground_tangent`: the smoothed friction's slope μN/v_tol is far
steeper than M/h and turns with the slip direction from one iterate to the next) — and the rest
S₀ = ∂r/∂v̇₊ − A by central differences of that exact residual (composed with the update maps)
every :data:`~locodyn.cosserat.dynamics.TANGENT_EVERY` steps, again whenever an iteration fails
to halve ‖r‖, and Broyden's update of S₀ in between; each step backtracked (halved while ‖r‖
does not decrease, :data:`LINE_SEARCH_HALVINGS`). S sets the convergence rate only: the
converged step solves the same residual to the same tolerance. Gravity and dead tip loads enter
in the head frame,
R₀ᵀ g; muscle stresses (:mod:`~locodyn.cosserat.muscles`) as a generalised force per step; the
viscous drag of resistive force theory with the ground (:func:`contact.ground_wrench`), its
work W = ∫ P dt accumulated by the trapezoidal rule on the power at every step.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from locodyn.cosserat.contact import (P_ON, P_RFT, drag_power, ground_newton_matrix,
                                      ground_wrench, quadratic_power, quadratic_wrench)
from locodyn.cosserat.dynamics import NEWTON_REFRESH, _terms
from locodyn.cosserat.tail import T_ON, tail_force, tail_power
from locodyn.lie import se3

#: at most this many halvings of a Newton step whose residual norm does not decrease (a
#: backtracking line search: the smoothed friction law's slope μN/v_tol is steep)
LINE_SEARCH_HALVINGS = 8


@njit(cache=True)
def _advance(R0, p0, q, v, a, acc, acc_new, dt, am, af, gamma, beta):
    """(R₀, p₀, q, v, a) at t_{n+1} from v̇_{n+1} = acc_new (Lie-group generalised-α), given the
    state, pseudo-acceleration a and v̇ = acc at t_n. q, v, a, acc: (6 + n,), q[:6] = 0."""
    # (1 − α_m) a₊ + α_m a = (1 − α_f) v̇₊ + α_f v̇
    a_new = (af * acc - am * a + (1.0 - af) * acc_new) / (1.0 - am)
    # Δ = h v + h² ((1/2 − β) a + β a₊),  v₊ = v + h ((1 − γ) a + γ a₊)
    delta = dt * v + dt * dt * ((0.5 - beta) * a + beta * a_new)
    v_new = v + dt * ((1.0 - gamma) * a + gamma * a_new)
    # g₀₊ = g₀ exp(Δ̂₀), q₊ = q + Δ_q
    Rs, ps = se3.exp(delta[:6].copy())
    R_new = R0 @ Rs
    p_new = p0 + R0 @ ps
    q_new = q.copy()
    q_new[6:] += delta[6:]
    return R_new, p_new, q_new, v_new, a_new


@njit(cache=True)
def _residual(R0, p0, q, v, acc_new, tensions, internal, h, Phi_m, xi0_m, Mw, Mg, K, D,
              gravity, tip_world, tip_body, xi0_q, Phi_q, PwT_q, offsets, ground, work, f_act,
              J_act, tail):
    """(r = M v̇ + b + K q + D v + A + A_m − Q − Q_ground − Q_tail, its scale, V_rel) at a head
    pose (R₀, p₀) (world loads turned into the head frame); ``internal`` (n,) the muscles'
    ∫ Φᵀ Λ_a dX, ``ground`` = (params, w, ρA, r, quad) of :func:`contact.ground_wrench` (the
    ground, the velocity damping and the RFT drag) and :func:`contact.quadratic_wrench` (quad
    (S+1, 3) or (0, 3): the quadratic drag), ``tail`` = (on, m₁, m₂) of
    :func:`~locodyn.cosserat.tail.tail_array` (Lighthill's tail force; r untouched when off)."""
    gh = R0.T @ gravity
    tw = np.empty(6)
    tw[:3] = R0.T @ tip_world[:3]
    tw[3:] = R0.T @ tip_world[3:]
    f, scale, V = _terms(q, v, tensions, h, Phi_m, xi0_m, Mw, Mg, K, D, gh, tw, tip_body, xi0_q,
                         Phi_q, PwT_q, offsets, work, f_act, J_act, True)
    R, p, J, eta = work[0], work[1], work[2], work[3]
    params, w, line, radius, quad = ground
    Qg = np.empty(q.shape[0])
    ground_wrench(R0, p0, R, p, J, eta, w, line, radius, params, Qg)
    if quad.shape[0] > 0:
        # Q_ground += Σ w_k J_kᵀ (f_quadratic,k, 0)
        Qq = np.empty(q.shape[0])
        quadratic_wrench(J, eta, w, quad, Qq)
        Qg += Qq
    Ma = work[5] @ acc_new
    # r = M v̇ + (b + K q + D v + A − Q) + A_m − Q_ground
    r = Ma + f + internal - Qg
    scale = scale + np.sqrt(Ma @ Ma) + np.sqrt(internal @ internal) + np.sqrt(Qg @ Qg)
    if tail[T_ON] != 0.0:
        # r −= J(L)ᵀ (F_Lighthill, 0)  (the tail section's velocity eta[S])
        Qt = np.empty(q.shape[0])
        tail_force(J, eta, tail, Qt)
        r -= Qt
        scale += np.sqrt(Qt @ Qt)
    return r, scale, V


@njit(cache=True)
def _ground_power(R0, p0, work, v, ground, params_ground, Q_g):
    """P_g = Q_g·v (W): the power of the ground (contact, friction, velocity damping) at the
    state of the last residual evaluation (the work arrays hold its poses, Jacobians and
    twists; head at (R0, p0), v (n,) the free rod's velocities); 0 without a ground."""
    if params_ground[P_ON] == 0.0:
        return 0.0
    # Q_g = Σ_k w_k J_kᵀ f̄_k (contact.ground_wrench, the RFT drag off)
    ground_wrench(R0, p0, work[0], work[1], work[2], work[3], ground[1], ground[2], ground[3],
                  params_ground, Q_g)
    return Q_g @ v


@njit(cache=True)
def integrate_free(R0, p0, q0, v0, steps, dt, every, am, af, gamma, beta, tensions, internal,
                   h, Phi_m, xi0_m, Mw, Mg, K, D, gravity, tip_world, tip_body, xi0_q, Phi_q, PwT_q,
                   offsets, ground, work, tol, max_iter, tangent_step, tangent_every, out_q,
                   out_v, out_R0, out_p0, out_R, out_p, out_kin, out_V, out_mom, out_W, stats,
                   out_Wm, tail, out_Wt, out_acc, out_Wg):
    """Lie-group generalised-α steps of a free rod; records every ``every`` steps the
    coordinates, the head pose, the sections' poses in the head frame, ½vᵀMv, V_g (world), the
    momentum (P, H) in the world frame about its origin and the drag's work W (J, ≤ 0, the
    trapezoidal rule on its power at every step; 0 without drag) and the muscles' work
    W_m = −∫ A_m·v dt (J, the same rule; A_m = internal); stats as in
    :func:`locodyn.cosserat.dynamics._integrate` and stats[4] the number of differenced
    tangents (stats (5,) int64). internal: (steps+1, n) the muscles'
    generalised forces at the step times; ground: (params, w, ρA, r) of
    :func:`locodyn.cosserat.contact.ground_wrench` and the quadratic drag's quad; tail: (on, m₁, m₂) of Lighthill's tail force
    (:func:`~locodyn.cosserat.tail.tail_array`), its work W_t = ∫ F·V dt (J, the same rule)
    into out_Wt; out_acc (records, n) the accelerations v̇ = (η̇₀, q̈) of the recorded states;
    out_Wg (records,) the ground's work W_g = ∫ Q_g·v dt (J, the same rule; Q_g the generalised
    force of the contact, its friction and the velocity damping, the RFT drag apart; 0 without
    a ground)."""
    n = q0.shape[0]
    f_act = np.zeros(n)
    J_act = np.zeros((n, n))
    mass = 0.0
    # the rigid mass (Mg): an added mass moves no centre of mass and has no weight
    for k in range(Mg.shape[0]):
        mass += Mg[k, 0, 0]
    q, v, R, p = q0.copy(), v0.copy(), R0.copy(), p0.copy()
    zero = np.zeros(n)
    r, _, V = _residual(R, p, q, v, zero, tensions[0], internal[0], h, Phi_m, xi0_m, Mw, Mg, K,
                        D, gravity, tip_world, tip_body, xi0_q, Phi_q, PwT_q, offsets, ground, work,
                        f_act, J_act, tail)
    M = work[5]
    # the drag's power at t_0 (the work arrays hold that state)
    power = drag_power(work[3], ground[1], ground[0]) + quadratic_power(work[3], ground[1],
                                                                         ground[4])
    W = 0.0
    # the muscles' power P_m = −A_m·v at t_0 (their generalised force is −A_m)
    power_m = -(internal[0] @ v)
    Wm = 0.0
    # Lighthill's tail power P_t = F·V at t_0
    power_t = tail_power(work[3], tail)
    Wt = 0.0
    # the ground's power P_g = Q_g·v at t_0 (its parameters with the RFT drag switched off)
    params_ground = ground[0].copy()
    params_ground[P_RFT] = 0.0
    Q_g = np.zeros(n)
    power_g = _ground_power(R, p, work, v, ground, params_ground, Q_g)
    Wg = 0.0
    acc = np.linalg.solve(M, -r)
    a = acc.copy()
    acc_old = acc.copy()
    Sm = np.empty((n, n))
    # S = S₀ + A, A = M − h γ c G − h² β c Gx at every iterate with the ground on: the mass
    # matrix M and the ground's slopes in the velocities (G) and the sections' positions (Gx)
    # analytic (contact.ground_tangent, summed in one pass by contact.ground_newton_matrix;
    # ∂v₊/∂v̇₊ = h γ c, ∂Δ/∂v̇₊ = h² β c), the rest S₀ by
    # differences at the last refresh and Broyden's update in between
    S0 = np.zeros((n, n))
    A = np.zeros((n, n))
    A_prev = np.zeros((n, n))
    refresh = True
    evals, iters, worst, tangents = 1, 0, 0, 0
    c = (1.0 - af) / (1.0 - am)
    cg = dt * gamma * c
    cb = dt * dt * beta * c
    params_g, w_g, line_g, radius_g = ground[0], ground[1], ground[2], ground[3]
    # the analytic part only with the ground on (A = 0 otherwise: S as differenced and updated)
    analytic = params_g[P_ON] != 0.0
    for step in range(steps + 1):
        if step % every == 0:
            k = step // every
            # record the state of t_step: the work arrays hold its (converged) evaluation
            Mv = work[5] @ v
            out_q[k] = q
            out_v[k] = v
            out_R0[k] = R
            out_p0[k] = p
            out_R[k] = work[0]
            out_p[k] = work[1]
            out_kin[k] = 0.5 * v @ Mv
            out_V[k] = V - mass * (gravity @ p)
            # μ_world = Ad_{g₀⁻¹}ᵀ μ_head: P = R₀ P_h, H = R₀ H_h + p₀ × R₀ P_h
            P = R @ Mv[:3]
            out_mom[k, :3] = P
            out_mom[k, 3:] = R @ Mv[3:6] + np.cross(p, P)
            out_W[k] = W
            out_Wm[k] = Wm
            out_Wt[k] = Wt
            out_Wg[k] = Wg
            # v̇ of this state (the converged step's, or M⁻¹(−r) at t_0)
            out_acc[k] = acc
        if step == steps:
            break
        T = tensions[step + 1]
        A_m = internal[step + 1]
        acc_new = 2.0 * acc - acc_old if step > 0 else acc.copy()
        converged = False
        broyden = False
        delta = np.zeros(n)
        r_prev = np.zeros(n)
        lam = 1.0
        Rn, pn, qn, vn, an = _advance(R, p, q, v, a, acc, acc_new, dt, am, af, gamma, beta)
        r, scale, V = _residual(Rn, pn, qn, vn, acc_new, T, A_m, h, Phi_m, xi0_m, Mw, Mg, K, D,
                                gravity, tip_world, tip_body, xi0_q, Phi_q, PwT_q, offsets,
                                ground, work, f_act, J_act, tail)
        evals += 1
        for it in range(max_iter + 1):
            if np.sqrt(r @ r) <= tol * scale:
                converged = True
                break
            if it == max_iter:
                break
            # the analytic part A = M − h γ c G − h² β c Gx at this iterate (the work arrays hold
            # its evaluation)
            if analytic:
                A_prev[:, :] = A
                ground_newton_matrix(Rn, pn, work[0], work[1], work[2], work[3], w_g, line_g,
                                     radius_g, params_g, work[5], cg, cb, A)
            if it > 0 and broyden:
                # Broyden on S₀ for S = S₀ + A: S₀ += (r − r_prev − S δ) δᵀ/(δᵀδ) with the
                # secant taken by the new S, and S_prev δ = −λ r_prev
                S0 += np.outer(r - (1.0 - lam) * r_prev - (A - A_prev) @ delta,
                               delta) / (delta @ delta)
            # a fresh S when asked, after NEWTON_REFRESH iterations, or when the last
            # iteration did not halve ‖r‖ (Broyden's S gone stale on a sharp friction slope)
            slow = it > 0 and np.sqrt(r @ r) > 0.5 * np.sqrt(r_prev @ r_prev)
            if refresh or it == NEWTON_REFRESH or slow:
                refresh = False
                # S = ∂r/∂v̇₊ by central differences of the exact residual through _advance
                # (the step moves v̇ by ~tangent_step/dt: velocities by ~tangent_step m/s, below
                # the friction laws' slip scales)
                for i in range(n):
                    e = tangent_step * max(1.0, abs(acc_new[i])) / (c * dt)
                    d = np.zeros(n)
                    d[i] = e
                    Rp_, pp_, qp_, vp_, _ = _advance(R, p, q, v, a, acc, acc_new + d, dt, am, af,
                                                     gamma, beta)
                    rp, _, _ = _residual(Rp_, pp_, qp_, vp_, acc_new + d, T, A_m, h, Phi_m,
                                         xi0_m, Mw, Mg, K, D, gravity, tip_world, tip_body, xi0_q,
                                         Phi_q, PwT_q, offsets, ground, work, f_act, J_act,
                                         tail)
                    Rm_, pm_, qm_, vm_, _ = _advance(R, p, q, v, a, acc, acc_new - d, dt, am, af,
                                                     gamma, beta)
                    rm, _, _ = _residual(Rm_, pm_, qm_, vm_, acc_new - d, T, A_m, h, Phi_m,
                                         xi0_m, Mw, Mg, K, D, gravity, tip_world, tip_body, xi0_q,
                                         Phi_q, PwT_q, offsets, ground, work, f_act, J_act,
                                         tail)
                    S0[:, i] = (rp - rm) / (2.0 * e)
                    evals += 2
                # S₀ = ∂r/∂v̇₊ − A: the analytic part taken out
                S0 -= A
                tangents += 1
            Sm[:, :] = S0 + A
            full = np.linalg.solve(Sm, -r)
            # backtracking: halve the step while ‖r‖ does not decrease (friction's sharp slope)
            norm0 = np.sqrt(r @ r)
            lam = 1.0
            for ls in range(LINE_SEARCH_HALVINGS + 1):
                trial = acc_new + lam * full
                Rn, pn, qn, vn, an = _advance(R, p, q, v, a, acc, trial, dt, am, af, gamma, beta)
                rt, st, Vt = _residual(Rn, pn, qn, vn, trial, T, A_m, h, Phi_m, xi0_m, Mw, Mg,
                                       K, D, gravity, tip_world, tip_body, xi0_q, Phi_q,
                                       PwT_q, offsets, ground, work, f_act, J_act, tail)
                evals += 1
                if np.sqrt(rt @ rt) < norm0 or ls == LINE_SEARCH_HALVINGS:
                    break
                lam *= 0.5
            delta = lam * full
            acc_new = trial
            r_prev = r
            r, scale, V = rt, st, Vt
            broyden = True
            iters += 1
            worst = max(worst, it + 1)
        if not converged:
            stats[0], stats[1], stats[2], stats[3] = iters, evals, worst, step + 1
            stats[4] = tangents
            return
        acc_old = acc
        R, p, q, v, a, acc = Rn, pn, qn, vn, an, acc_new
        # W₊ = W + h (P + P₊)/2, P₊ at the accepted state (the last evaluation)
        power_new = drag_power(work[3], ground[1], ground[0]) + quadratic_power(
            work[3], ground[1], ground[4])
        W += 0.5 * dt * (power + power_new)
        power = power_new
        # W_m₊ = W_m + h (P_m + P_m₊)/2
        power_m_new = -(internal[step + 1] @ v)
        Wm += 0.5 * dt * (power_m + power_m_new)
        power_m = power_m_new
        # W_t₊ = W_t + h (P_t + P_t₊)/2, P_t₊ at the accepted state (the last evaluation)
        power_t_new = tail_power(work[3], tail)
        Wt += 0.5 * dt * (power_t + power_t_new)
        power_t = power_t_new
        # W_g₊ = W_g + h (P_g + P_g₊)/2, P_g₊ at the accepted state (the last evaluation)
        power_g_new = _ground_power(R, p, work, v, ground, params_ground, Q_g)
        Wg += 0.5 * dt * (power_g + power_g_new)
        power_g = power_g_new
        if (step + 1) % tangent_every == 0:
            refresh = True
    stats[0], stats[1], stats[2], stats[3] = iters, evals, worst, 0
    stats[4] = tangents


__all__ = ["LINE_SEARCH_HALVINGS", "integrate_free"]
