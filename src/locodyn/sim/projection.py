"""Projection of the simulated state back onto the constraint manifold after every step.

The index-1 form J_c v̇ + J̇_c v = 0 that the constraint stage enforces keeps the constraints
only up to the integrator's error, which accumulates (a four-bar at dt = 1 ms drifts 3.5e-7 m in
10 s); Baumgarte's terms damp the drift but do not remove it. After each accepted step the
rollout moves the state to the nearest consistent one (coordinate projection, Hairer, Lubich &
Roche 1989, which keeps the integrator's order):

* positions: Gauss–Newton on the holonomic rows, q ← q ⊕ δv with δv = −J_hᵀ (J_h J_hᵀ)⁺ φ(q)
  (the minimum-norm correction), until max |φ| ≤ PROJECTION_TOL;
* velocities: v ← v − J_cᵀ (J_c J_cᵀ)⁺ J_c v on every row, so that J_c v = 0.

Both move only the integrated coordinates (the base and the passive joints): the columns of the
gait-imposed joints are left out of the corrections, so the imposed motion is kept. Dependent
rows (a loop closed twice, a planar loop in 3D) are handled by the pivoted Cholesky solve of the
constraint stage (their multipliers are zero). The norm is the coordinates' own (m and rad
together for a free base): any such projection is consistent; the correction is of the size of
the one-step drift.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from locodyn.algorithms.kinematics import body_twists_into, compose_poses_into, local_transforms_into
from locodyn.constraints.program import K_HOLO
from locodyn.constraints.stage import residuals, row_values, solve_multipliers
from locodyn.model.state_table import refresh_state_table
from locodyn.sim.integrators import base_exp, joint_exp
from locodyn.sim.stage import assemble

#: Gauss–Newton stops when max |φ| ≤ PROJECTION_TOL (m, rad) on the holonomic rows
PROJECTION_TOL = 1e-13
#: and stops trying after this many steps (the state is then left as it is: the next steps'
#: projections go on from there; the recorded residual shows it)
PROJECTION_MAX_STEPS = 8


@njit(cache=True)
def _jacobian_into(sys, w, holonomic_only):
    """w.c_G[:m, :nv] = J_c (the holonomic rows only, others zero, when ``holonomic_only``), with
    the imposed joints' columns zeroed: the coordinates a projection may move. Reads the world
    poses w.W_R_B and local transforms w.P_R_B, w.P_p_B; uses w.c_tau as the unit vector."""
    ci, cr = sys.con_ints, sys.con_reals
    m, nv = ci.shape[0], w.v.shape[0]
    x = w.c_tau
    for r in range(nv):
        x[r] = 0.0
    for c in range(nv):
        if c >= sys.nvb and _is_imposed_column(sys, c):
            for k in range(m):
                w.c_G[k, c] = 0.0
            continue
        x[c] = 1.0
        body_twists_into(sys.ints, sys.reals, w.P_R_B, w.P_p_B, x, w.c_nu)
        row_values(ci, cr, w.W_R_B, w.c_nu, x, w.c_val)
        x[c] = 0.0
        for k in range(m):
            w.c_G[k, c] = 0.0 if holonomic_only and ci[k, K_HOLO] == 0 else w.c_val[k]


@njit(cache=True, inline="always")
def _is_imposed_column(sys, c):
    """Whether velocity entry c (≥ nvb) is a gait-imposed joint's."""
    for i in range(sys.gait_v.shape[0]):
        if sys.gait_v[i] == c:
            return True
    return False


@njit(cache=True)
def _min_norm_correction(w, m, nv, rhs):
    """w.c_T[0] (nv,) = −Jᵀ (J Jᵀ)⁺ rhs, J = w.c_G (m, nv): the minimum-norm δ with J δ = −rhs
    (dependent rows by the pivoted Cholesky of the constraint stage)."""
    for r in range(m):
        for c in range(r + 1):
            s = 0.0
            for j in range(nv):
                s += w.c_G[r, j] * w.c_G[c, j]
            w.c_A[r, c] = s
            w.c_A[c, r] = s
    solve_multipliers(w.c_A, rhs, w.c_lam, w.c_L, w.c_order)
    for j in range(nv):
        s = 0.0
        for k in range(m):
            s += w.c_G[k, j] * w.c_lam[k]
        w.c_T[0, j] = -s


@njit(cache=True)
def project_step(sys, w, q_n, Y0, charts):
    """Move the step start (q_n, Y0 = (0, r, v, …)) onto φ(q) = 0 and J_c(q) v = 0 (module
    docstring); ``charts`` None or sys.charts (:func:`locodyn.sim.stage.stage`). Returns the
    number of Gauss–Newton steps taken. Scratch: the constraint stage's arrays of w (overwritten
    by the next stage anyway)."""
    ci, cr = sys.con_ints, sys.con_reals
    m, nv, nvb = ci.shape[0], w.v.shape[0], sys.nvb
    steps = 0
    while True:
        # φ(q) at q = (q_n, r) of Y0
        assemble(sys, q_n, Y0, w.q, w.v, charts)
        # (a model with Cosserat segments: their g_joint(q) and S(q) in the state table first)
        refresh_state_table(sys.ints, sys.segments, w.q, w.v, sys.reals, w.s_scratch)
        local_transforms_into(sys.ints, sys.reals, w.q, w.P_R_B, w.P_p_B)
        compose_poses_into(sys.ints, w.P_R_B, w.P_p_B, False, w.W_R_B, w.W_p_B)
        residuals(ci, cr, w.W_R_B, w.W_p_B, w.q, w.c_phi)
        err = 0.0
        for k in range(m):
            err = max(err, abs(w.c_phi[k]))
        if err <= PROJECTION_TOL or steps == PROJECTION_MAX_STEPS:
            break
        # δv = −J_hᵀ (J_h J_hᵀ)⁺ φ, q ← q ⊕ δv (base and chart joints by their exponentials,
        # folded into q_n, their Θ staying 0; one-dof joints added)
        _jacobian_into(sys, w, True)
        _min_norm_correction(w, m, nv, w.c_phi)
        for r in range(q_n.shape[0]):
            w.q_old[r] = q_n[r]
        base_exp(sys.base_type, w.q_old, w.c_T[0, :nvb], q_n)
        if charts is None:
            for j in range(sys.nj):
                Y0[nvb + j] += w.c_T[0, nvb + j]
        else:
            for c in range(charts.shape[0]):
                joint_exp(charts[c, 0], w.q_old, charts[c, 1], w.c_T[0], charts[c, 2], q_n)
            for j in range(sys.nj):
                if sys.r_q[j] >= 0:
                    Y0[nvb + j] += w.c_T[0, nvb + j]
        steps += 1
    # v ← v − J_cᵀ (J_c J_cᵀ)⁺ J_c v at the projected q (poses of the last residual evaluation)
    _jacobian_into(sys, w, False)
    body_twists_into(sys.ints, sys.reals, w.P_R_B, w.P_p_B, w.v, w.c_nu)
    row_values(ci, cr, w.W_R_B, w.c_nu, w.v, w.c_val)
    for k in range(m):
        w.c_rhs[k] = w.c_val[k]
    _min_norm_correction(w, m, nv, w.c_rhs)
    off = nvb + sys.nj
    for k in range(nv):
        Y0[off + k] += w.c_T[0, k]
    return steps
