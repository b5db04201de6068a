"""Simulation of a soft rod clamped to a rigid tree: the Lie-group generalised-α scheme.

The coupled equations r(q_t, q, v, v̇) = 0 of :mod:`~locodyn.cosserat.attached` are integrated
by the generalised-α method of the soft rods (:mod:`~locodyn.cosserat.dynamics`, Arnold &
Brüls 2007) in its Lie-group form (Brüls & Cardona 2010; as :mod:`~locodyn.cosserat.free` for a
free head): with v = (v_t, q̇), v̇ = (v̇_t, q̈) and the pseudo-acceleration a,

    (1 − α_m) a_{n+1} + α_m a_n = (1 − α_f) v̇_{n+1} + α_f v̇_n
    Δ = h v_n + h² (1/2 − β) a_n + h² β a_{n+1},   q_t ← q_t ⊕ Δ_t,   q ← q + Δ_q
    v_{n+1} = v_n + h (1 − γ) a_n + h γ a_{n+1}

(q_t ⊕ Δ_t = :meth:`locodyn.Model.integrate`: g exp(Δ̂) on a free or planar base, R exp(Δ̂) on
a ball joint, q + Δ on a revolute or prismatic joint), the equations holding exactly at
t_{n+1} (the joint torques τ(t_{n+1}, q_{n+1}, v_{n+1}) too: a feedback law is implicit).
Newton on v̇_{n+1}: the iteration matrix by central differences of the exact residual through
the update every :data:`~locodyn.cosserat.dynamics.TANGENT_EVERY` steps, after
:data:`~locodyn.cosserat.dynamics.NEWTON_REFRESH` iterations and whenever an iteration fails to
halve ‖r‖, Broyden's rank-one update in between; a step converges when ‖r‖ ≤
:data:`~locodyn.cosserat.dynamics.NEWTON_TOL` × the scale of its terms. With a ground the
iteration matrix is S₀ + A as for a free rod (:mod:`~locodyn.cosserat.free`): the ground's
analytic slopes A = −Tᵀ (h γ c G_v + h² β c G_x) T at every iterate (the friction's slope
μN/v_tol turns with the slip from one iterate to the next), S₀ differenced and updated, and
each step backtracked (:data:`~locodyn.cosserat.free.LINE_SEARCH_HALVINGS`); without one, the
scheme is the one above unchanged. The loads' works (drag, ground, Lighthill) accumulate by
the trapezoidal rule on their powers at the accepted states, as the torques'.
"""

from __future__ import annotations

import numpy as np

from locodyn.algorithms.crba import crba_kernel
from locodyn.cosserat._checks import finite_number
from locodyn.cosserat.attached import AttachedRod, clamp_kinematics
from locodyn.cosserat.dynamics import (NEWTON_MAX_ITERATIONS, NEWTON_REFRESH, NEWTON_TOL,
                                       TANGENT_EVERY, _record, _split_buoyancy, _tensions,
                                       _wrenches, alpha_parameters)
from locodyn.cosserat.free import LINE_SEARCH_HALVINGS
from locodyn.cosserat.grid import TANGENT_STEP
from locodyn.cosserat.muscles import check_muscles, muscle_forces
from locodyn.model.model import _integrate as integrate_joints


def simulate_attached(model, rod, duration, dt, *, body, placement=None, q0=None, v0=None,
                      rod_q0=None, rod_qdot0=None, torques=None, gravity=None, tip_body=None,
                      actuators=(), muscles=None, intervals=8, rho_inf=0.9, output_every=1,
                      tip_force=None, tip_torque=None, tip_wrench=None, ground=None, drag=None,
                      added_mass=None, buoyancy=None, lighthill=None):
    """Simulate a rigid tree carrying a soft rod clamped to one of its bodies.

    The rod's X = 0 section is clamped to ``body`` at ``placement``; the equations are those
    of :class:`~locodyn.cosserat.attached.AttachedRod` (the tree's RNEA plus the free rod's
    GVS equations mapped by the clamp's Jacobian), integrated by the implicit Lie-group
    generalised-α scheme of the module docstring.

    Args:
        model: a :class:`locodyn.Model` (fixed, free or planar base; revolute, prismatic,
            spherical joints).
        rod: the :class:`~locodyn.cosserat.rod.Rod`.
        duration: simulated time (s), > 0.
        dt: time step (s), > 0.
        body: name of the body carrying the rod.
        placement: (R (3, 3), p (3,)) the clamp frame in the body's frame (rotation, m); the
            rod's reference centreline leaves p along R's x axis. None: the body frame.
        q0: the tree's initial configuration (nq,) (default ``model.neutral()``).
        v0: the tree's initial velocity (nv,) (zeros; a free base's twist in the base frame).
        rod_q0: the rod's initial GVS coordinates (n,) (zeros: the reference shape).
        rod_qdot0: their initial rates (n,) (zeros).
        torques: the tree's joint torques: None (zero), a constant (nv,) array or a callable
            (t, q, v) → (nv,) (N, N m; a free base's first 6 entries are a wrench on the base,
            base frame), evaluated at the end of each step (implicitly).
        gravity: (3,) m/s² in the world, on the tree and the rod; None: ``model.gravity``.
        tip_body: a :class:`~locodyn.cosserat.grid.TipBody` at the rod's tip, or None.
        actuators: :class:`~locodyn.cosserat.actuation.Tendon` objects of the rod.
        muscles: :class:`~locodyn.cosserat.muscles.MuscleTorques` of the rod, or None.
        intervals: the rod's grid (:class:`~locodyn.cosserat.grid.GVSGrid`), ≥ 1.
        rho_inf: the generalised-α spectral radius ρ∞ ∈ [0, 1] (1: no numerical dissipation).
        output_every: record every this many steps (≥ 1).
        tip_force: (3,) a dead force on the tip section's centre, world frame (N); 0 default.
        tip_torque: (3,) a dead couple on the tip section, world frame (N m); 0 default.
        tip_wrench: (6,) a follower wrench (F, τ) in the tip section frame (N, N m); 0 default.
        ground: an :class:`~locodyn.cosserat.contact.AnisotropicGround` (the plane z = 0 of
            the world, penalty contact and anisotropic friction) under the rod, or None.
        drag: a :class:`locodyn.forces.ResistiveForceTheory`, a quadratic drag
            (:class:`locodyn.cosserat.QuadraticDrag`, :class:`locodyn.forces.QuadraticDrag`) or
            a tuple of one of each, of a fluid at rest in the world, on the rod's sections.
        added_mass: the rod's added mass per unit length 𝓐, (6, 6) or a callable X → (k, 6, 6)
            (section frame), in the rod's inertia only.
        buoyancy: the fluid's density ρ_f (kg/m³): Archimedes' force −ρ_f A g on the rod's
            sections (not on a tip body).
        lighthill: ρ_f or a :class:`~locodyn.cosserat.loads.LighthillTail`: Lighthill's
            reactive force at the rod's tail X = L.
            These five are :func:`~locodyn.cosserat.dynamics.simulate_soft`'s keywords, with its
            meaning, checks and messages; the ground may be used here (the rod is free in the world
            at its clamp's motion). They act on the rod only: the tree's bodies feel them only
            through the clamp, and get no environment of their own (no drag, buoyancy, added mass or
            ground contact on a rigid body: those are :func:`locodyn.simulate`'s force models, not
            available with a soft rod).

    Returns:
        :class:`~locodyn.cosserat.trajectory.RodTrajectory`: the rod's sections in the world
        (R, p at the grid nodes X), strain, stress, q, qdot (n); head_R, head_p, head_twist,
        head_acceleration the clamp frame (world pose; twist and its rate in its own frame);
        tree_q (N, nq), tree_v (N, nv), tree_acceleration (N, nv), tree_torque (N, nv) the
        tree's; momentum (N, 6) the whole system's (P, H) in the world frame about its origin
        (conserved for a free base in void); energies kinetic (tree + rod), gravity (tree + rod
        weights), elastic ½qᵀKq, tendon Σ T ℓ (a potential for constant tensions), load
        −Fᵀp_L (with a dead tip force),
        torque_work ∫ τ·v_t dt and with muscles muscle_work −∫ A_m·q̇ dt (the trapezoidal rule
        at every step); with the loads, as simulate_soft records them, drag_work (J, ≤ 0),
        lighthill_work, buoyancy ρ_f ∫ A gᵀ p dX (gravity then the rigid weights' alone) and,
        with a ground, ground_work ∫ Q_g·v_f dt (contact, friction and velocity damping: the
        same rule; simulate_soft does not record it), the kinetic energy with 𝓐 that of rod +
        fluid; so that kinetic + gravity + elastic (+ tendon + load + buoyancy) − torque_work
        (− muscle_work − drag_work − lighthill_work − ground_work) is conserved without
        viscosity to the integrator's accuracy;
        internal_wrench (N, S+1, 6) Λ(X, t) in all six components
        (:mod:`~locodyn.cosserat.wrench`, the clamp's motion as a free head's): Λ(0) is the
        wrench the rod exerts on the body at the clamp (clamp frame), so that
        rnea(q_t, v_t, v̇_t) − τ = J_cᵀ Λ(0), with the drag and the ground in the rod's balance
        (as simulate_soft).

    Raises:
        ValueError: bad input (the message names the argument).
        locodyn.UnknownNameError: an unknown body (the message lists the model's bodies).
        RuntimeError: Newton failed in a step (reduce dt).
    """
    where = "simulate_attached"
    # the loads checked by AttachedRod as simulate_soft checks them, under this function's name
    attached = AttachedRod(model, rod, body, placement, intervals=intervals, tip_body=tip_body,
                           gravity=gravity, actuators=actuators, tip_force=tip_force,
                           tip_torque=tip_torque, tip_wrench=tip_wrench, ground=ground,
                           drag=drag, added_mass=added_mass, buoyancy=buoyancy,
                           lighthill=lighthill, _where=where)
    duration = finite_number(f"{where}: duration (s)", duration, positive=True)
    dt = finite_number(f"{where}: dt (s)", dt, positive=True)
    if isinstance(output_every, bool) or not isinstance(output_every, (int, np.integer)) \
            or output_every < 1:
        raise ValueError(f"{where}: output_every must be an integer ≥ 1, found "
                         f"{output_every!r}")
    alpha = alpha_parameters(rho_inf)
    q, v, rq, rv = attached.check_state(q0, v0, rod_q0, rod_qdot0,
                                        (f"{where}: q0", f"{where}: v0", f"{where}: rod_q0",
                                         f"{where}: rod_qdot0"))
    torque = _torque_law(torques, model.nv)
    muscles = check_muscles(muscles)
    steps = max(1, int(round(duration / dt)))
    times = np.arange(steps + 1) * dt
    tensions = _tensions(attached.tendons, times)
    internal = muscle_forces(attached.grid, muscles, times) if muscles else None
    return _run(attached, q, v, rq, rv, torque, times, dt, steps, alpha, tensions, internal,
                output_every, rho_inf)


def _torque_law(torques, nv):
    """A function (t, q, v) → τ (nv,) checked at each call, from None, an array or a callable."""
    if torques is None:
        zero = np.zeros(nv)
        return lambda t, q, v: zero
    if callable(torques):
        def law(t, q, v):
            tau = np.asarray(torques(t, q.copy(), v.copy()), dtype=np.float64)
            if tau.shape != (nv,) or not np.all(np.isfinite(tau)):
                raise ValueError(f"simulate_attached: torques(t, q, v) must return {nv} finite "
                                 f"numbers (one per tree velocity), found {tau!r} at t = {t:.6g} s")
            return tau
        return law
    try:
        tau = np.array(torques, dtype=np.float64)
    except (TypeError, ValueError):
        tau = None
    if tau is None or tau.shape != (nv,) or not np.all(np.isfinite(tau)):
        raise ValueError(f"simulate_attached: torques must be None, {nv} finite numbers (one per "
                         f"tree velocity) or a callable (t, q, v) → ({nv},), found {torques!r}")
    return lambda t, q, v: tau


def _run(ar, q, v, rq, rv, torque, times, dt, steps, alpha, tensions, internal, every, rho_inf):
    """The time loop (module docstring) and the records."""
    am, af, gamma, beta = alpha
    model, nv, n = ar.model, ar.nv, ar.n
    ints, nq = model.kernel_tree[0], model.nq
    N = nv + n
    c = (1.0 - af) / (1.0 - am)
    zeros = np.zeros(6 + n)

    def advance(q, rq, vel, a, acc, acc_new):
        # (1 − α_m) a₊ + α_m a = (1 − α_f) v̇₊ + α_f v̇
        a_new = (af * acc - am * a + (1.0 - af) * acc_new) / (1.0 - am)
        # Δ = h v + h² ((1/2 − β) a + β a₊),  v₊ = v + h ((1 − γ) a + γ a₊)
        delta = dt * vel + dt * dt * ((0.5 - beta) * a + beta * a_new)
        v_new = vel + dt * ((1.0 - gamma) * a + gamma * a_new)
        # q_t₊ = q_t ⊕ Δ_t (Model.integrate's compiled loop: the joints' own rules), q₊ = q + Δ_q
        q_new = np.empty(nq)
        integrate_joints(ints, q, delta[:nv], 1.0, q_new)
        return q_new, rq + delta[nv:], v_new, a_new

    def evaluate(k, q, rq, vel, acc):
        tau = torque(times[k], q, vel[:nv])
        A_m = zeros if internal is None else internal[k]
        r, scale, st = ar.residual(q, vel[:nv], rq, vel[nv:], acc, tau, tensions[k], A_m)
        return r, scale, st, tau

    vel = np.concatenate([v, rv])
    # v̇₀ from M v̇₀ = −r(v̇ = 0)
    r, _, _, _ = evaluate(0, q, rq, vel, np.zeros(N))
    acc = np.linalg.solve(ar.mass_matrix(q, rq), -r)
    r, scale, st, tau = evaluate(0, q, rq, vel, acc)
    a = acc.copy()
    acc_old = acc.copy()
    records = steps // every + 1
    rec = _Records(ar, records)
    def power(k, tau, vel, st):
        # (τ·v_t, −A_m·q̇, P_drag, P_ground, P_tail): the torques', the muscles' and the rod's
        # environment's powers at step k (the work arrays hold its evaluation)
        return np.array([tau @ vel[:nv], 0.0 if internal is None else
                         -(internal[k][6:] @ vel[nv:]), *ar.load_powers(st, vel[nv:])])

    powers = power(0, tau, vel, st)
    work = np.zeros(5)
    rec.store(0, q, rq, vel, acc, tau, st, work)
    Sm = np.empty((N, N))
    # with the ground: S = S₀ + A, A = −Tᵀ (h γ c G_v + h² β c G_x) T at every iterate (the
    # ground's analytic slopes, free.py's, mapped by T = blockdiag(J_c, I): ∂v₊/∂v̇₊ = h γ c,
    # ∂Δ/∂v̇₊ = h² β c), S₀ differenced and Broyden-updated; A = 0 without it
    analytic = ar.ground_on
    A = np.zeros((N, N))
    A_prev = np.zeros((N, N))
    cg, cb = dt * gamma * c, dt * dt * beta * c

    def ground_part(st):
        # A = −Tᵀ (cg G_v + cb G_x) T
        Gv, Gx = ar.ground_slopes(st)
        T = np.zeros((6 + n, N))
        T[:6, :nv] = st["J_c"]
        T[6:, nv:] = np.eye(n)
        return -(T.T @ (cg * Gv + cb * Gx) @ T)

    refresh = True
    iters = evals = worst = 0
    for step in range(steps):
        k = step + 1
        acc_new = 2.0 * acc - acc_old if step > 0 else acc.copy()
        qn, rqn, vn, an = advance(q, rq, vel, a, acc, acc_new)
        r, scale, st, tau = evaluate(k, qn, rqn, vn, acc_new)
        evals += 1
        converged = False
        r_prev = delta = None
        lam = 1.0
        for it in range(NEWTON_MAX_ITERATIONS + 1):
            if np.sqrt(r @ r) <= NEWTON_TOL * scale:
                converged = True
                break
            if it == NEWTON_MAX_ITERATIONS:
                break
            if analytic:
                # the ground's part at this iterate (the work arrays hold its evaluation)
                A_prev, A = A, ground_part(st)
            if r_prev is not None:
                # Broyden: S += (r − r_prev − S δ) δᵀ/(δᵀδ), S δ = −r_prev
                if analytic:
                    # on S₀ for S = S₀ + A, S_prev δ = −λ r_prev (free.py's update)
                    Sm += np.outer(r - (1.0 - lam) * r_prev - (A - A_prev) @ delta,
                                   delta) / (delta @ delta)
                else:
                    Sm += np.outer(r, delta) / (delta @ delta)
            slow = r_prev is not None and np.sqrt(r @ r) > 0.5 * np.sqrt(r_prev @ r_prev)
            if refresh or it == NEWTON_REFRESH or slow:
                refresh = False
                # S = ∂r/∂v̇₊ by central differences of the exact residual through the update
                for i in range(N):
                    e = TANGENT_STEP * max(1.0, abs(acc_new[i])) / (c * dt)
                    d = np.zeros(N)
                    d[i] = e
                    rp = evaluate(k, *_take(advance(q, rq, vel, a, acc, acc_new + d)),
                                  acc_new + d)[0]
                    rm = evaluate(k, *_take(advance(q, rq, vel, a, acc, acc_new - d)),
                                  acc_new - d)[0]
                    Sm[:, i] = (rp - rm) / (2.0 * e)
                    evals += 2
                if analytic:
                    # S₀ = ∂r/∂v̇₊ − A
                    Sm -= A
                # (the work arrays now hold a differenced state's: the Newton update below
                # evaluates its iterate again before any record reads them)
            full = np.linalg.solve(Sm + A if analytic else Sm, -r)
            r_prev = r
            lam = 1.0
            for ls in range(LINE_SEARCH_HALVINGS + 1 if analytic else 1):
                # with the ground, backtracking: halve the step while ‖r‖ does not decrease
                trial = acc_new + lam * full
                qn, rqn, vn, an = advance(q, rq, vel, a, acc, trial)
                r, scale, st, tau = evaluate(k, qn, rqn, vn, trial)
                evals += 1
                if not analytic or np.sqrt(r @ r) < np.sqrt(r_prev @ r_prev) \
                        or ls == LINE_SEARCH_HALVINGS:
                    break
                lam *= 0.5
            delta = lam * full
            acc_new = trial
            iters += 1
            worst = max(worst, it + 1)
        if not converged:
            raise RuntimeError(f"simulate_attached: Newton did not converge in step {k} "
                               f"(t = {times[k]:.6g} s) within {NEWTON_MAX_ITERATIONS} "
                               f"iterations; reduce dt or use more modes / intervals")
        acc_old = acc
        q, rq, vel, a, acc = qn, rqn, vn, an, acc_new
        # W₊ = W + h (P + P₊)/2: the torques' power τ·v_t, the muscles' −A_m·q̇, the loads'
        new = power(k, tau, vel, st)
        work += 0.5 * dt * (powers + new)
        powers = new
        if k % every == 0:
            rec.store(k // every, q, rq, vel, acc, tau, st, work)
        if k % TANGENT_EVERY == 0:
            refresh = True
    stats = np.array([iters, evals, worst, 0])
    return rec.trajectory(times[::every][:records], tensions[::every][:records], stats, steps,
                          rho_inf, dt, internal is not None)


def _take(advanced):
    """(q_t, q, v) of an advance() result (its pseudo-acceleration dropped)."""
    return advanced[:3]


class _Records:
    """The recorded states of :func:`_run` and the RodTrajectory made of them."""

    def __init__(self, ar, records):
        m, g = ar.model, ar.grid
        k, n = g.X.shape[0], ar.n
        self.ar = ar
        self.q, self.v = np.zeros((records, m.nq)), np.zeros((records, m.nv))
        self.tau, self.acc = np.zeros((records, m.nv)), np.zeros((records, m.nv))
        self.racc = np.zeros((records, 6 + n))
        self.rq, self.rv = np.zeros((records, 6 + n)), np.zeros((records, 6 + n))
        self.R_c, self.p_c = np.zeros((records, 3, 3)), np.zeros((records, 3))
        self.R, self.p = np.zeros((records, k, 3, 3)), np.zeros((records, k, 3))
        self.kinetic, self.gravity = np.zeros(records), np.zeros(records)
        self.work, self.momentum = np.zeros((records, 5)), np.zeros((records, 6))
        # each body's spatial inertia (rigid + added), its own frame at its origin
        self.inertia = np.asarray(m.arrays["spatial_inertia"]).reshape(m.nbodies, 6, 6) \
            + np.asarray(m.added_inertias)

    def store(self, i, q, rq, vel, acc, tau, st, work):
        """Record the state (its accelerations ``acc`` (v̇_t, q̈)) whose residual evaluation
        ``st`` was the last one made."""
        ar, m = self.ar, self.ar.model
        nv = ar.nv
        v_f = np.concatenate([st["eta0"], vel[nv:]])
        Mv = st["M_f"] @ v_f
        # the nodes in the world: R = R_c R_rel, p = p_c + R_c p_rel
        self.R[i] = np.einsum("ij,kjl->kil", st["R_c"], st["R"])
        self.p[i] = st["p_c"] + st["p"] @ st["R_c"].T
        ints, reals = m.kernel_tree
        M_t = np.empty((nv, nv))
        crba_kernel(ints, reals, q, M_t, m.kernel_added)
        vt = vel[:nv]
        # T = ½ v_tᵀ M_t v_t + ½ v_fᵀ M_f v_f
        self.kinetic[i] = 0.5 * vt @ M_t @ vt + 0.5 * v_f @ Mv
        _, _, _, _, W_R, W_p, nu = clamp_kinematics(ints, reals, q, vt, ar.body, ar.R_bc, ar.p_bc,
                                                    np.empty((6, nv)))
        # V = −Σ m_i gᵀ (p_i + R_i c_i) (tree) + the rod's weight
        com = W_p + np.einsum("bij,bj->bi", W_R, m.coms)
        self.gravity[i] = -(m.masses @ (com @ ar.gravity)) + st["V_rod"]
        # μ = Σ (R f, R n + p × R f) of each body's I ν, + the rod's head rows (clamp frame)
        mu = np.einsum("bij,bj->bi", self.inertia, nu)
        P = np.einsum("bij,bj->bi", W_R, mu[:, :3])
        H = np.einsum("bij,bj->bi", W_R, mu[:, 3:]) + np.cross(W_p, P)
        P_rod = st["R_c"] @ Mv[:3]
        H_rod = st["R_c"] @ Mv[3:6] + np.cross(st["p_c"], P_rod)
        self.momentum[i, :3] = P.sum(axis=0) + P_rod
        self.momentum[i, 3:] = H.sum(axis=0) + H_rod
        self.q[i], self.v[i], self.tau[i] = q, vt, tau
        self.rq[i, 6:], self.rv[i] = rq, v_f
        self.acc[i] = acc[:nv]
        # the free rod's v̇_f = (η̇₀, q̈)
        self.racc[i, :6], self.racc[i, 6:] = st["eta0dot"], acc[nv:]
        self.R_c[i], self.p_c[i] = st["R_c"], st["p_c"]
        self.work[i] = work

    def trajectory(self, t, tensions, stats, steps, rho_inf, dt, muscles):
        ar = self.ar
        F, tau = ar.tip_world[:3], ar.tip_world[3:]
        traj = _record(ar.grid, ar.tendons, t, self.rq, self.rv, self.R, self.p, self.kinetic,
                       self.gravity, F, tensions, stats, steps, rho_inf, dt)
        traj.q, traj.qdot = self.rq[:, 6:].copy(), self.rv[:, 6:].copy()
        traj.head_R, traj.head_p, traj.head_twist = self.R_c, self.p_c, self.rv[:, :6].copy()
        traj.head_acceleration = self.racc[:, :6].copy()
        traj.tree_q, traj.tree_v, traj.tree_torque = self.q, self.v, self.tau
        traj.tree_acceleration = self.acc
        # Λ(X, t) from the distal balance, the clamp's motion as a free head's (world gravity
        # turned into the clamp frame)
        traj.internal_wrench = _wrenches(ar.grid, self.rq, self.rv, self.racc, ar.added_mass,
                                         ar.gravity, F, tau, ar.tip_wrench, ar._tail, ar.drag,
                                         ar.ground, self.R_c, self.p_c)
        traj.momentum = self.momentum
        traj.energy["torque_work"] = self.work[:, 0].copy()
        if muscles:
            traj.energy["muscle_work"] = self.work[:, 1].copy()
        # the loads' works and the buoyancy's potential, under simulate_soft's names
        if ar.drag is not None:
            traj.energy["drag_work"] = self.work[:, 2].copy()
        if ar.ground is not None:
            traj.energy["ground_work"] = self.work[:, 3].copy()
        if ar.lighthill is not None:
            traj.energy["lighthill_work"] = self.work[:, 4].copy()
        _split_buoyancy(traj, ar.grid, ar.buoyancy, ar.gravity)
        traj.method = (f"rod clamped to body {ar.body_name!r} of model {ar.model.name!r} "
                       f"({ar.nv} tree velocities), Lie-group " + traj.method)
        return traj


__all__ = ["simulate_attached"]
