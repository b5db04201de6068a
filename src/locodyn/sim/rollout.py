"""The rollout loop: from (q0, v0) along an output time grid, one Numba kernel for the whole run.

:func:`rollout_kernel` is the fast path (compiled gait and force programs, constant torques:
no Python call per step). :func:`rollout_python` is the documented slow path for Python
callables (gait, τ(t, q, v), forces): the same kernel's code run by Python, its stage's gait,
torque and force sub-stages rebound to Python functions that call the callables
(:func:`locodyn.sim.stage.rebind`); there is one loop and one stage in the source.

Output grid: the fixed-step methods take one step per output interval (h = t_{k+1} − t_k). The
adaptive method takes as many steps as its error control needs inside each interval, the last
one clipped to land on t_{k+1} (step clipping, no dense output), so every output is a step point.
At every output time the dynamics is evaluated once at the state (the first stage of the next
step), which gives the recorded base acceleration, torques and wrenches.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from locodyn.sim.integrators import (
    MAX_ATTEMPTS,
    MIN_STEP_FRACTION,
    base_exp,
    combine,
    joint_exp,
    next_step,
    stage_point,
)
from locodyn.model.layout import nbodies
from locodyn.sim.projection import project_step
from locodyn.sim.stage import (
    NZ,
    body_state,
    compiled_forces,
    constrained_stage,
    impose,
    inputs_stage,
    passive_torques,
    rebind,
    record,
    restart,
    stage,
)

#: status codes returned by the rollouts
OK, TOO_MANY_STEPS, STEP_UNDERFLOW = 0, 1, 2


@njit(cache=True, inline="always")
def _advance(sys, w, q_n, Y1, Y0, charts):
    """g_n ← g_n exp(Θ₁), q_j,n ← q_j,n ⊗ exp(Θ_j,1) per chart joint, Y0 ← (0, r₁, v₁, W₁) (the
    charts' Θ_j = 0 too): the new step start."""
    q_old = w.q_old
    for r in range(q_n.shape[0]):
        q_old[r] = q_n[r]
    base_exp(sys.base_type, q_old, Y1[: sys.nvb], q_n)
    for r in range(Y0.shape[0]):
        Y0[r] = Y1[r]
    for r in range(sys.nvb):
        Y0[r] = 0.0
    if charts is not None:
        # each chart joint's Θ_j folded into q_j,n (normalised), its Θ_j restarted at 0
        for c in range(charts.shape[0]):
            iv = charts[c, 2]
            joint_exp(charts[c, 0], q_old, charts[c, 1], Y1, iv, q_n)
            for r in range(iv, iv + charts[c, 3]):
                Y0[r] = 0.0


#: (no C-callable wrapper: the rollout is called from Python only, and the wrapper's unboxing of
#: the System and Work named tuples was 12 % of its module's LLVM code)
@njit(cache=True, no_cfunc_wrapper=True)
def rollout_kernel(sys, A, b, c, e, order, adaptive, rtol, atol, h0, times, q0, v0, w,
                   Q, V, BASE_ACC, TAU, WRENCHES, KE, PE, WORK, POWER, EXT_PE, CONTACTS, FSTATE, MULT, stats,
                   forces, constraints, charts):
    """Integrate from (q0, v0) at times[0] and write every output row k at times[k].

    A, b, c, e, order: the tableau (:func:`locodyn.sim.integrators.tableau`); ``adaptive``: use
    e for error control with rtol, atol, first trial step h0 (s). ``stats`` (4,) int64 receives
    (accepted steps, rejected steps, stage evaluations, time index of a failure); ``forces`` and
    ``constraints`` None (compiled without that code), or ``sys.force_ops`` and the constraint
    rows (:func:`locodyn.sim.stage.stage`); ``charts`` None (a model without spherical joints:
    compiled without their charts) or ``sys.charts``. Returns a status.
    """
    s = b.shape[0]
    nY = sys.nvb + sys.nj + v0.shape[0] + NZ + w.z.shape[0]
    K = np.empty((s, nY))
    Y0 = np.zeros(nY)
    Ys = np.empty(nY)
    Y1 = np.empty(nY)
    q_n = q0.copy()
    if charts is None:
        for j in range(sys.nj):
            Y0[sys.nvb + j] = q0[sys.nqb + j]
    else:
        # Y0 = (0, r₀, v₀): a chart joint's Θ_j = 0 (q_n holds its q_j,n)
        for j in range(sys.nj):
            if sys.r_q[j] >= 0:
                Y0[sys.nvb + j] = q0[sys.r_q[j]]
    for k in range(v0.shape[0]):
        Y0[sys.nvb + sys.nj + k] = v0[k]
    h = h0
    span = times[times.shape[0] - 1] - times[0]
    last = times.shape[0] - 1
    # One call of the stage in the source (Numba inlines it here once): i is the stage to
    # evaluate next, of the step from tc; its stage 0 at an output time (``at_output``) is the
    # dynamics recorded in row k, and the first stage of the next step. (k and i start as
    # np.int64: a literal 0 would make Numba compile the callees once more for Literal[int](0).)
    k = np.int64(0)
    tc = times[0]
    t_next = tc
    at_output = True
    attempts = 0
    i = np.int64(0)
    hh = h
    clipped = True
    while True:
        if i == 0:
            ts = tc
            Yi = Y0
        else:
            # stage i at t + c_i h, Y0 + h Σ_j a_ij K_j
            ts = tc + c[i] * hh
            stage_point(Y0, K, A, i, hh, Ys)
            Yi = Ys
        if constraints is None:
            stage(sys, ts, q_n, Yi, w, K[i], forces, charts)
        else:
            constrained_stage(sys, ts, q_n, Yi, w, K[i], forces, charts)
        stats[2] += 1
        if i == 0:
            if at_output:
                record(sys, k, w, Y0, Q, V, BASE_ACC, TAU, WRENCHES, KE, PE, WORK, POWER, EXT_PE, CONTACTS, FSTATE,
                       MULT)
            restart(sys, w, Y0, charts)
            if at_output:
                if k == last:
                    break
                t_next = times[k + 1]
                attempts = 0
                at_output = False
                if tc >= t_next:
                    # an empty output interval: the next row at once
                    k += 1
                    tc = times[k]
                    at_output = True
                    continue
            # a new step from (tc, Y0), clipped to land on the next output
            rem = t_next - tc
            clipped = (not adaptive) or h >= rem
            hh = rem if clipped else h
        if i < s - 1:
            i += 1
            continue
        err = combine(Y0, K, b, e, hh, sys.integrated, rtol, atol, Y1)
        attempts += 1
        if not adaptive or err <= 1.0:
            tc = t_next if clipped else tc + hh
            _advance(sys, w, q_n, Y1, Y0, charts)
            if constraints is not None:
                # back onto φ(q) = 0, J_c v = 0 (compiled only for runs with constraints)
                if sys.projection:
                    project_step(sys, w, q_n, Y0, charts)
            stats[0] += 1
            if adaptive:
                hn = next_step(hh, err, order)
                h = max(hn, h) if clipped else hn
            if tc >= t_next:
                k += 1
                tc = times[k]
                at_output = True
            i = np.int64(0)
        else:
            stats[1] += 1
            h = next_step(hh, err, order)
            if h < MIN_STEP_FRACTION * span:
                stats[3] = k
                return STEP_UNDERFLOW
            # retry from the same (tc, Y0): its stage 0 stands
            rem = t_next - tc
            clipped = (not adaptive) or h >= rem
            hh = rem if clipped else h
            i = np.int64(1) if s > 1 else np.int64(0)
        if attempts > MAX_ATTEMPTS:
            stats[3] = k
            return TOO_MANY_STEPS
    return OK


def rollout_python(sys, tab, adaptive, rtol, atol, h0, times, q0, v0, w, out, stats,
                   gait=None, tau=None, forces=(), compiled_forces_on=False, constraints=None):
    """The slow path: :func:`rollout_kernel`'s own code run by Python, its stages calling the
    user's callables (:func:`locodyn.sim.stage.rebind`).

    ``gait``: an object with ``evaluate(t) -> (r, ṙ, r̈)`` or None (then the compiled gait
    program, if any); ``tau``: ``tau(t, q, v) -> (nj,)`` added to the passive joints' torques,
    or None; ``forces``: callables ``f(t, W_H_B (nb, 4, 4), B_v_B (nb, 6)) -> (nb, 6)`` added to
    the compiled force program (run when ``compiled_forces_on``). ``out`` = (Q, V, BASE_ACC, TAU,
    WRENCHES, KE, PE, WORK, POWER, EXT_PE, CONTACTS, FSTATE, MULT), the arrays
    :func:`~locodyn.sim.stage.record` fills.
    """
    nb, nvb, nj = nbodies(sys.ints), sys.nvb, sys.nj

    def gait_py(sys, t, w):
        r, rd, rdd = gait.evaluate(t)
        impose(sys, r, rd, rdd, w.q, w.v, w.qdd_in)

    def torque_py(sys, t, w):
        passive_torques(sys, w.q, w.v, w.tau_in)
        w.tau_in[nvb:] += _checked(tau(t, w.q.copy(), w.v.copy()), (nj,), "tau(t, q, v)", t)

    def force_py(sys, t, w):
        if compiled_forces_on:
            compiled_forces(sys, t, w)
        else:
            w.fext[:] = 0.0
            body_state(sys, w)
        if forces:
            W_H_B = np.zeros((nb, 4, 4))
            W_H_B[:, :3, :3] = w.W_R_B
            W_H_B[:, :3, 3] = w.W_p_B
            W_H_B[:, 3, 3] = 1.0
            for f in forces:
                w.fext[:] += _checked(f(t, W_H_B.copy(), w.B_v_B.copy()), (nb, 6), f"force {f!r}", t)
        return compiled_forces_on or bool(forces)

    parts = {"force_stage": force_py}
    if gait is not None:
        parts["gait_stage"] = gait_py
    if tau is not None:
        parts["torque_stage"] = torque_py
    inputs = rebind(inputs_stage, "inputs_stage_python", **parts)
    loop = rebind(rollout_kernel, "rollout_python_loop", stage=rebind(stage, "stage_python", inputs_stage=inputs),
                  constrained_stage=rebind(constrained_stage, "constrained_stage_python", inputs_stage=inputs))
    A, b, c, e, order = tab
    # the force sub-stage runs on this path (it calls the Python force callables)
    return loop(sys, A, b, c, e, order, adaptive, rtol, atol, h0, times, q0, v0, w, *out, stats, sys.force_ops,
                constraints, sys.charts if sys.charts.shape[0] else None)


def _checked(value, shape, label, t):
    a = np.asarray(value, dtype=np.float64)
    if a.shape != shape:
        raise ValueError(f"{label} at t = {t} returned shape {a.shape}, expected {shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{label} at t = {t} returned non-finite values")
    return a
