"""Locomotion in time of a rod with an imposed strain: the head's motion on SE(3) × R⁶.

The state is the head pose g₀ = (R, p) (world) and its twist η₀ (head frame), with ġ₀ = g₀ η̂₀
and η̇₀ from the macro-continuous algorithm (:func:`locodyn.cosserat.macro.evaluate`) at each
stage. A step of the Runge–Kutta–Munthe-Kaas method (the tableau of
:func:`locodyn.sim.integrators.tableau`, ``"rk4"`` by default) writes g₀(t) = g_n exp(Θ̂(t)) and
integrates the flat system

    Θ̇ = dexp⁻¹_{−Θ} η₀,   η̇₀ = a(t, g_n exp Θ, η₀)

then sets g_{n+1} = g_n exp(Θ_{n+1}) (Iserles et al. 2000). While an anchorage holds one or
several sections, η₀ is not a state but the kinematic η₀(t) = −a(X_a, t) of
:mod:`locodyn.cosserat.anchorage`, and only Θ̇ = dexp⁻¹_{−Θ} η₀ is integrated (η₀ is reset at
the end of each step to the kinematic value, so that leaving the anchorage starts from the true
twist).
"""

from __future__ import annotations

import numpy as np

from locodyn.cosserat.anchorage import Anchorage
from locodyn.cosserat.macro import ImposedProgram, _pose, _vector6, evaluate
from locodyn.cosserat.trajectory import RodTrajectory
from locodyn.lie import se3
from locodyn.sim.integrators import tableau


def _anchor_node(program, anchorages, t, gait):
    """The anchored nodes at t: None, or an increasing tuple of node indices."""
    if anchorages is None:
        return None
    d, _, _ = gait.evaluate(program.X, t)
    X_a = anchorages.section(t, program.X, program.rod.reference_strain(program.X) + d)
    if X_a is None:
        return None
    if np.ndim(X_a) == 0:
        return (program.node_index(X_a, "anchorages"),)
    nodes = tuple(sorted({program.node_index(x, "anchorages") for x in X_a}))
    return nodes if nodes else None


def simulate_imposed(rod, gait, duration, dt, *, head_pose=None, head_twist=None,
                     head_inertia=None, tip_inertia=None, head_wrench=None, tip_wrench=None,
                     environment=(), anchorages=None, intervals=32, record_every=1,
                     method="rk4", t0=0.0, bodies=(), body_wrenches=None, anchor_weights=None):
    """Simulate a rod whose strain is imposed by ``gait``: the head's locomotion, the sections'
    poses and the stress along X and t.

    Args:
        rod: the :class:`~locodyn.cosserat.rod.Rod`; gait: a :mod:`locodyn.cosserat.gaits` law.
        duration: simulated time (s), > 0; dt: time step (s), > 0 (a whole number of steps is
            taken: ceil(duration / dt), the last one shortened).
        head_pose: (R, p) initial world pose of the head (X = 0) section (identity by default).
        head_twist: initial η₀ (6,), head frame (m/s, rad/s); zero by default.
        head_inertia: optional rigid head body (6×6 spatial inertia, head frame).
        tip_inertia: optional rigid tip body (6×6 spatial inertia, tip section frame).
        head_wrench: (6,) constant external wrench on the head (head frame), or a function
            t ↦ (6,).
        tip_wrench: the same on the tip (tip section frame).
        environment: loads of :mod:`locodyn.cosserat.loads` (gravity, drag, added mass,
            Lighthill, ground).
        anchorages: an :class:`~locodyn.cosserat.anchorage.Anchorage` schedule, or None. The
            anchored nodes (one or several at once) are held over each step (read at the step's
            midpoint): for the full order, choose dt so that the schedule switches on step
            boundaries. Several anchors must be kinematically consistent (ValueError otherwise).
        intervals: N, the RKMK4 intervals along X.
        record_every: keep one state every this many steps (the first and last always kept).
        method: the RKMK tableau, ``"rk4"`` (order 4) or ``"euler"``.
        t0: the initial time (s) of the gait.
        bodies: :class:`~locodyn.cosserat.macro.AttachedBody` rigid bodies at interior nodes.
        body_wrenches: (len(bodies), 6) constant external wrenches on them (body frame, N, N m),
            or a function t ↦ (len(bodies), 6).
        anchor_weights: None, (k,) or (k, 6) weights of the minimum-norm contact distribution
            (see :func:`~locodyn.cosserat.macro.imposed_dynamics`), or a function
            (t, anchored nodes) ↦ such weights when the number of anchors varies.
    Returns:
        :class:`~locodyn.cosserat.trajectory.RodTrajectory` with t, X (nodes), R, p (section
        poses), strain, stress, head_R, head_p, head_twist, head_acceleration, momentum (world,
        about the origin), ``energy`` {"kinetic" (J), "actuation_power" (W): see
        :class:`~locodyn.cosserat.macro.ImposedResult`} and ``stats`` (steps, evaluations,
        intervals); two extra attributes:
        ``contact`` (N, 6), the anchorage wrench on the rod (anchored section frame, N, N m;
        NaN where nothing is anchored) and ``anchor`` (N,), the anchored node (−1: none) — with
        several anchors, the first (least X) one's; ``anchors`` (N, m) every anchored node of
        each record (m the most held at once, −1 beyond) and ``contacts`` (N, m, 6) their
        contact wrenches (NaN beyond).
    """
    duration = float(duration)
    dt = float(dt)
    if not np.isfinite(duration) or duration <= 0.0:
        raise ValueError(f"duration must be finite and > 0 (s), found {duration!r}")
    if not np.isfinite(dt) or dt <= 0.0:
        raise ValueError(f"dt must be finite and > 0 (s), found {dt!r}")
    if isinstance(record_every, bool) or not isinstance(record_every, (int, np.integer)) \
            or record_every < 1:
        raise ValueError(f"record_every must be an integer ≥ 1, found {record_every!r}")
    if anchorages is not None and not isinstance(anchorages, Anchorage):
        raise ValueError(f"anchorages must be a locodyn.cosserat.anchorage schedule (Fixed, "
                         f"Alternating, MostContracted, ContractedSegments) or None, found "
                         f"{anchorages!r}")
    if method not in ("rk4", "euler"):
        raise ValueError(f"method must be 'rk4' or 'euler', found {method!r}")
    program = ImposedProgram(rod, intervals, head_inertia, tip_inertia, environment, bodies)
    A, b, c, _, _ = tableau(method)
    s = b.shape[0]

    def wrench(label, w, t):
        return _vector6(label, w(t) if callable(w) else w)

    def rhs(t, R, p, eta, anchor):
        Fb = body_wrenches(t) if callable(body_wrenches) else body_wrenches
        w = anchor_weights(t, anchor) if callable(anchor_weights) else anchor_weights
        return evaluate(program, gait, t, (R, p), eta, wrench("head_wrench", head_wrench, t),
                        wrench("tip_wrench", tip_wrench, t), anchor, Fb, w)

    R, p = _pose(head_pose)
    eta = _vector6("head_twist", head_twist)
    steps = int(np.ceil(duration / dt - 1e-9))
    records = []
    evaluations = 0

    def record(t, res):
        records.append((t, res))

    t = float(t0)
    anchor = _anchor_node(program, anchorages, t, gait)
    res = rhs(t, R, p, eta, anchor)
    evaluations += 1
    eta = res.head_twist.copy()
    record(t, res)
    KT = np.zeros((s, 6))
    Ke = np.zeros((s, 6))
    for n in range(steps):
        h = min(dt, t0 + duration - t)
        anchor = _anchor_node(program, anchorages, t + 0.5 * h, gait)
        for i in range(s):
            # stage: Θ_i = h Σ_j a_ij K^Θ_j, η_i = η_n + h Σ_j a_ij K^η_j
            theta = h * (A[i, :i] @ KT[:i])
            eta_i = eta + h * (A[i, :i] @ Ke[:i])
            Re, pe = se3.exp(theta)
            if i == 0 and res.anchors == (anchor or ()):
                # the first stage is the state the previous step ended on
                res_i = res
            else:
                res_i = rhs(t + c[i] * h, R @ Re, p + R @ pe, eta_i, anchor)
                evaluations += 1
            eta_i = res_i.head_twist
            # Θ̇ = dexp⁻¹_{−Θ} η₀,  η̇₀ = a(t, g, η₀)
            KT[i] = se3.dexp_inverse(-theta) @ eta_i
            Ke[i] = res_i.head_acceleration
        theta = h * (b @ KT)
        Re, pe = se3.exp(theta)
        R, p = R @ Re, p + R @ pe
        eta = eta + h * (b @ Ke)
        t = t0 + (n + 1) * dt if n + 1 < steps else t0 + duration
        if not (np.all(np.isfinite(R)) and np.all(np.isfinite(p)) and np.all(np.isfinite(eta))):
            raise FloatingPointError(
                f"simulate_imposed: the head state is not finite at t = {t!r} s: the explicit "
                f"step dt = {dt!r} s is too large for the environment's stiffness (drag per "
                f"unit mass) — reduce dt")
        # re-orthonormalise R (round-off only; exp keeps SO(3) exactly in exact arithmetic)
        u, _, vt = np.linalg.svd(R)
        R = u @ vt
        next_anchor = _anchor_node(program, anchorages, t, gait)
        res = rhs(t, R, p, eta, next_anchor)
        evaluations += 1
        if next_anchor is not None:
            eta = res.head_twist.copy()
        if (n + 1) % record_every == 0 or n + 1 == steps:
            record(t, res)
    return _trajectory(program, records, steps, evaluations, method)


def _trajectory(program, records, steps, evaluations, method):
    ts = np.array([t for t, _ in records])
    res = [r for _, r in records]
    traj = RodTrajectory(
        t=ts, X=program.X.copy(),
        R=np.stack([r.R for r in res]), p=np.stack([r.p for r in res]),
        strain=np.stack([r.strain for r in res]), stress=np.stack([r.stress for r in res]),
        head_R=np.stack([r.R[0] for r in res]), head_p=np.stack([r.p[0] for r in res]),
        head_twist=np.stack([r.head_twist for r in res]),
        head_acceleration=np.stack([r.head_acceleration for r in res]),
        momentum=np.stack([r.momentum for r in res]),
        energy={"kinetic": np.array([r.kinetic_energy for r in res]),
                "actuation_power": np.array([r.actuation_power for r in res])},
        stats={"steps": int(steps), "evaluations": int(evaluations),
               "intervals": int(program.N)},
        method=f"macro-continuous imposed strain, RKMK4 in X (N = {program.N}), "
               f"RKMK {method} in t",
        contact=np.stack([r.contact if r.contact is not None else np.full(6, np.nan) for r in res]),
        anchor=np.array([-1 if r.anchor is None else r.anchor for r in res]))
    # every anchor of each record, padded to the most held at once (−1, NaN beyond)
    width = max([len(r.anchors) for r in res] + [1])
    traj.anchors = np.full((len(res), width), -1, dtype=np.int64)
    traj.contacts = np.full((len(res), width, 6), np.nan)
    for k, r in enumerate(res):
        traj.anchors[k, :len(r.anchors)] = r.anchors
        if len(r.anchors):
            traj.contacts[k, :len(r.anchors)] = r.contacts
    return traj


__all__ = ["simulate_imposed"]
