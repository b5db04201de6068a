"""Deliberate bugs, one at a time, in a copy of the project: which tests catch each?

A check of the test suite, not part of it (it takes minutes: each bug in a compiled kernel
recompiles the kernels in its copy). For each mutation below the script copies the project's
files (tracked and untracked, not ignored) into a temporary folder, applies the edit (each
``old`` text must occur exactly once), clears Numba's caches there (a kernel calling an edited
kernel of another file would keep its stale machine code), runs the mutation's test files
with that copy first on ``sys.path``, and reports the tests that fail. A mutation that no test
catches is a gap in the suite.

    python tools/mutations.py                 # every mutation, on its own test files
    python tools/mutations.py --list          # names and where each bug goes
    python tools/mutations.py record-base-acc-sign period-shortest
    python tools/mutations.py --all-tests     # the whole suite for each (slow)

Exit code: 0 when every mutation run was caught, 1 when one was not, 2 on a broken mutation
(its ``old`` text is no longer in the file: update the list).
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Mutation:
    """A deliberate bug: in ``file``, each ``old`` text replaced by its ``new``; ``tests``: the
    test files (or node ids) that are expected to catch it."""

    name: str
    file: str
    edits: tuple[tuple[str, str], ...]
    tests: tuple[str, ...]
    what: str


MUTATIONS = (
    Mutation("stage-kinematics-before-gait", "src/locodyn/sim/stage.py",
             (("    gait_stage(sys, t, w)\n    torque_stage(sys, t, w)\n    kinematics_stage(sys, w)\n",
               "    kinematics_stage(sys, w)\n    gait_stage(sys, t, w)\n    torque_stage(sys, t, w)\n"),),
             ("tests/test_sim.py", "tests/test_locomotion.py"),
             "the stage's shared kinematics computed before the gait imposes q (stale transforms)"),
    Mutation("constrained-stage-forces-dropped", "src/locodyn/sim/stage.py",
             (("    constraint_stage(sys, w, use_fext)\n    derivatives(sys, Y, w, True, dY, charts)\n",
               "    constraint_stage(sys, w, False)\n    derivatives(sys, Y, w, True, dY, charts)\n"),),
             ("tests/test_constraints_simulate.py",),
             "a constrained run's stage drops the force models' wrenches (the rollout's second stage)"),
    Mutation("force-state-rate-dropped", "src/locodyn/sim/stage.py",
             (("dY[off + NZ + k] = w.dz[k]", "dY[off + NZ + k] = 0.0 * w.dz[k]"),),
             ("tests/test_lugre.py",),
             "the force models' state rate not put into dY: the bristles never move"),
    Mutation("record-work-offset", "src/locodyn/sim/stage.py",
             (("    off = nvb + sys.nj + w.v.shape[0]\n", "    off = nvb + sys.nj + w.v.shape[0] - 1\n"),),
             ("tests/test_energy_balance.py",),
             "the recorded works read one entry too early in Y"),
    Mutation("lugre-stribeck-shape", "src/locodyn/forces/lugre.py",
             (("g = mu_c + (mu_s - mu_c) * np.exp(-x * x)", "g = mu_c + (mu_s - mu_c) * np.exp(-x)"),),
             ("tests/test_lugre.py",),
             "the compiled Stribeck curve exp(−|u|/v_s) instead of exp(−(|u|/v_s)²)"),
    Mutation("lugre-plane-projection-dropped", "src/locodyn/forces/lugre.py",
             (("    d0, d1, d2 = d0 - dn * n0, d1 - dn * n1, d2 - dn * n2\n", ""),),
             ("tests/test_lugre.py",),
             "the compiled bristle rate not kept in the contact plane"),
    Mutation("data-locomotion-joint-acc", "src/locodyn/algorithms/locomotion.py",
             (("data.qdd_in[nvb:] = as_state(", "data.qdd_in[nvb:] = 0.5 * as_state("),),
             ("tests/test_data.py",),
             "locomotion_dynamics on a Data halves the imposed joint accelerations"),
    Mutation("constraint-bias-acceleration", "src/locodyn/constraints/rows.py",
             (("acc[i] = tmp + _cross_motion(nu[i], S @ v[iv:iv + nvi])", "acc[i] = tmp - _cross_motion(nu[i], S @ v[iv:iv + nvi])"),),
             ("tests/test_constraints_rows.py",),
             "the constraints' J̇ v with the velocity-product term ν × S q̇ of the wrong sign"),
    Mutation("constraint-stage-direction-rate", "src/locodyn/constraints/stage.py",
             (("            s += e0 * r0 + e1 * r1 + e2 * r2\n", ""),),
             ("tests/test_constraints_simulate.py",),
             "the compiled J̇_c v without the rate ω_A × d of a body-frame direction (wheels)"),
    Mutation("constraint-stage-dual-force-point", "src/locodyn/constraints/stage.py",
             (("add_point_force(fext, i, cr[k, c], cr[k, c + 1], cr[k, c + 2], f0, f1, f2)",
               "add_point_force(fext, i, 0.0, cr[k, c + 1], cr[k, c + 2], f0, f1, f2)"),),
             ("tests/test_constraints_simulate.py",),
             "a row's dual force applied off its point (the x of the point dropped)"),
    Mutation("projection-position-sign", "src/locodyn/sim/projection.py",
             (("        if charts is None:\n            for j in range(sys.nj):\n                Y0[nvb + j] += w.c_T[0, nvb + j]\n",
               "        if charts is None:\n            for j in range(sys.nj):\n                Y0[nvb + j] -= w.c_T[0, nvb + j]\n"),),
             ("tests/test_constraints_simulate.py",),
             "the Gauss–Newton correction of the step projection applied with the wrong sign"),
    Mutation("projection-velocity-skipped", "src/locodyn/sim/projection.py",
             (("        Y0[off + k] += w.c_T[0, k]\n", "        Y0[off + k] += 0.0 * w.c_T[0, k]\n"),),
             ("tests/test_constraints_simulate.py",),
             "the step projection leaves the velocity off J_c v = 0"),
    Mutation("rolling-bias-contact-rate", "src/locodyn/constraints/stage.py",
             (("    x0 = a0 + rho * (dt1 * w2 - dt2 * w1 + t1 * b2 - t2 * b1)\n",
               "    x0 = a0 + rho * (t1 * b2 - t2 * b1)\n"),),
             ("tests/test_constraints_rows.py",),
             "the rolling row's bias without the contact direction's rate ρ ṫ × ω (x component)"),
    Mutation("rolling-dual-force-at-centre", "src/locodyn/constraints/stage.py",
             (("        s0 = cr[k, C_SA] - rho * (R[0, 0] * t0 + R[1, 0] * t1 + R[2, 0] * t2)\n",
               "        s0 = cr[k, C_SA]\n"),
              ("        s2 = cr[k, C_SA + 2] - rho * (R[0, 2] * t0 + R[1, 2] * t1 + R[2, 2] * t2)\n",
               "        s2 = cr[k, C_SA + 2]\n"),),
             ("tests/test_constraints_simulate.py",),
             "a rolling wheel's dual force applied at its centre instead of the contact point"),
    Mutation("reduced-passive-torque-sign", "src/locodyn/constraints/reduced.py",
             (("residual_force[d:] -= tau_p[np.argsort(cols)]", "residual_force[d:] += tau_p[np.argsort(cols)]"),),
             ("tests/test_constraints_reduced.py",),
             "the passive joints' torques with the wrong sign in the reduced dynamics"),
    Mutation("weighted-forces-inverse-weights", "src/locodyn/constraints/dynamics.py",
             (("        scale = 1.0 / np.sqrt(w)\n", "        scale = np.sqrt(w)\n"),),
             ("tests/test_constraints_dynamics.py",),
             "the weighted distribution of redundant forces with the weights inverted"),
    Mutation("followers-stage-state", "src/locodyn/constraints/connection.py",
             (("        x3, f3, *_ = rates(2 * k + 1, rF + 0.5 * h * f2)\n", "        x3, f3, *_ = rates(2 * k + 1, rF + 0.5 * h * f1)\n"),),
             ("tests/test_constraints_simulate.py",),
             "the third RK4 stage of the followers' integration at the second stage's state (order lost)"),
    Mutation("imposed-bias-sign", "src/locodyn/cosserat/imposed.py",
             (("                u[k] = xidd[j, k] - c1[k]\n", "                u[k] = xidd[j, k] + c1[k]\n"),),
             ("tests/test_cosserat_imposed.py",),
             "the macro-continuous b′ = Ad_g (ξ̈ − ad_ξ̇ η) with the sign of ad_ξ̇ η flipped"),
    Mutation("imposed-gyroscopic-dropped", "src/locodyn/cosserat/imposed.py",
             (("                u[k] = Mb[k] + c1[k]\n", "                u[k] = Mb[k]\n"),),
             ("tests/test_cosserat_imposed.py", "tests/test_cosserat_locomotion.py"),
             "the sections' gyroscopic term ad_ηᵀ 𝓜 η left out of the composite bias"),
    Mutation("gvs-mass-lower-triangle", "src/locodyn/cosserat/gvs.py",
             (("            for j in range(i, n):\n                acc = 0.0\n",
               "            for j in range(i + 1, n):\n                acc = 0.0\n"),),
             ("tests/test_cosserat_dynamics.py",),
             "the GVS mass matrix without its diagonal"),
    Mutation("tendon-moment-sign", "src/locodyn/cosserat/actuation.py",
             (("        return T * np.concatenate([t, np.cross(self.offset, t)], axis=1)",
               "        return T * np.concatenate([t, -np.cross(self.offset, t)], axis=1)"),),
             ("tests/test_cosserat_statics.py",),
             "a tendon's stress moment d × t_c with its sign flipped (the Python stress)"),
    Mutation("muscle-stress-sign", "src/locodyn/cosserat/muscles.py",
             (("        out[:, :, self.index] = -tau", "        out[:, :, self.index] = tau"),),
             ("tests/test_cosserat_snake.py",),
             "the muscles' active stress with the sign of PyElastica's torque flipped"),
    Mutation("equilibrium-stability-ignored", "src/locodyn/cosserat/statics.py",
             (("    return float(eig.real.min()) > -STABILITY_TOL * float(np.abs(eig).max())",
               "    return True"),),
             ("tests/test_cosserat_statics.py",),
             "equilibrium() accepts any converged shape, the folded saddle included"),
    Mutation("internal-wrench-tip-lever-arm", "src/locodyn/cosserat/wrench.py",
             (("    total += force_to_parent(R[-1], p[-1], ",
               "    total += force_to_parent(R[-1], 0.0 * p[-1], "),),
             ("tests/test_cosserat_internal_wrench.py",),
             "the tip wrench carried to the world without its lever arm p_L × F"),
    Mutation("internal-wrench-acceleration-dropped", "src/locodyn/cosserat/wrench.py",
             (("            ed = etadot[k] + J[k] @ acc[i]\n",
               "            ed = etadot[k] + 0.0 * (J[k] @ acc[i])\n"),),
             ("tests/test_cosserat_internal_wrench.py",),
             "the recorded internal wrench's inertia without the J q̈ part of η̇ (J̇q̇ only)"),
    Mutation("internal-wrench-loads-dropped", "src/locodyn/cosserat/wrench.py",
             (("            f += fe\n", "            f += 0.0 * fe\n"),),
             ("tests/test_cosserat_wrench_loads.py",),
             "the recorded internal wrench without the drags' and the ground's densities"),
    Mutation("internal-wrench-rft-drag-dropped", "src/locodyn/cosserat/dynamics.py",
             (("        loads = ground_arrays(grid, ground, drag) + ",
               "        loads = ground_arrays(grid, ground, None) + "),),
             ("tests/test_cosserat_wrench_loads.py",),
             "the RFT drag's density left out of the internal wrench's integrand (the ground and "
             "the quadratic drag kept)"),
    Mutation("internal-wrench-quadratic-drag-dropped", "src/locodyn/cosserat/contact.py",
             (("            for i in range(3):\n                f[i] += fq[i]\n", ""),),
             ("tests/test_cosserat_wrench_loads.py",),
             "the quadratic drag's density left out of the internal wrench's integrand"),
    Mutation("internal-wrench-loads-at-gauss-only", "src/locodyn/cosserat/contact.py",
             (("            out[k, i] = f[i]\n", "            out[k, i] = f[i] if k % 3 != 0 else 0.0\n"),),
             ("tests/test_cosserat_wrench_loads.py",),
             "the environment's densities left 0 at the intervals' ends (the nodes the "
             "residual's quadrature weighs 0), which the partial intervals' rule uses"),
    Mutation("kinematic-connection-sign", "src/locodyn/constraints/connection.py",
             (("    return (Vt.T / sigma) @ (U.T @ B)\n", "    return -(Vt.T / sigma) @ (U.T @ B)\n"),),
             ("tests/test_constraints*.py",),
             "the kinematic connection A⁺B with its sign flipped"),
    Mutation("record-base-acc-sign", "src/locodyn/sim/stage.py",
             (("BASE_ACC[k, r] = w.qdd[r]", "BASE_ACC[k, r] = -w.qdd[r]"),),
             ("tests/test_sim.py", "tests/test_sim_*.py"),
             "the recorded base_acc of a Trajectory with its sign flipped"),
    Mutation("record-tau-row", "src/locodyn/sim/stage.py",
             (("TAU[k, j] = w.tau[nvb + j]", "TAU[k, j] = w.tau[nvb + j] * 1.001"),),
             ("tests/test_sim.py", "tests/test_sim_*.py"),
             "the recorded joint torques off by 0.1 %"),
    Mutation("passive-spring-sign", "src/locodyn/sim/stage.py",
             (("sys.tau0[j] - sys.stiffness[j] * (q[iq] - sys.rest[j])",
               "sys.tau0[j] + sys.stiffness[j] * (q[iq] - sys.rest[j])"),),
             ("tests/test_sim.py", "tests/test_sim_*.py"),
             "the passive joints' spring pushing away from its rest angle"),
    Mutation("period-shortest", "src/locodyn/gaits/program.py",
             (("T = max(periods)", "T = min(periods)"),),
             ("tests/test_connection.py", "tests/test_connection_*.py", "tests/test_gaits.py"),
             "the period of a gait loop taken as the shortest of its terms"),
    Mutation("phase-no-dexp-inverse", "src/locodyn/algorithms/connection.py",
             (("k2 = _group_dexp_inverse(-0.5 * h * k1) @ x1", "k2 = x1.copy()"),
              ("k3 = _group_dexp_inverse(-0.5 * h * k2) @ x1", "k3 = x1.copy()"),
              ("k4 = _group_dexp_inverse(-h * k3) @ x2", "k4 = x2.copy()")),
             ("tests/test_connection.py", "tests/test_connection_*.py", "tests/test_examples.py"),
             "the geometric phase integrated without the dexp⁻¹ correction"),
    Mutation("falling-cat-phase-inverse", "src/locodyn/algorithms/connection.py",
             (("        R, p = rkmk4(np.ascontiguousarray(xi), h)\n        return GeometricPhase(se3.to_homogeneous(R, p)",
               "        R, p = rkmk4(np.ascontiguousarray(xi), h)\n        R, p = R.T, -R.T @ p\n"
               "        return GeometricPhase(se3.to_homogeneous(R, p)"),),
             ("tests/test_examples.py", "tests/test_connection_phase.py"),
             "the SE(3) geometric phase returned as its inverse g(T)⁻¹"),
    Mutation("crba-support-scaled", "src/locodyn/algorithms/crba.py",
             (("""                for r in range(uint64(lo), uint64(top)):
                    e = Sb[r, 0] * f0 + Sb[r, 1] * f1 + Sb[r, 2] * f2 + Sb[r, 3] * f3 + Sb[r, 4] * f4 + Sb[r, 5] * f5
""", """                for r in range(uint64(lo), uint64(top)):
                    e = 1.01 * (Sb[r, 0] * f0 + Sb[r, 1] * f1 + Sb[r, 2] * f2 + Sb[r, 3] * f3 + Sb[r, 4] * f4 + Sb[r, 5] * f5)
"""),),
             ("tests/test_identities.py",),
             "the CRBA's coupling entries (the support walk) scaled by 1.01: Ṁ − 2C skew must fail"),
    Mutation("planar-gravity-unrotated", "src/locodyn/algorithms/articulated.py",
             (("g00 = R0[0, 0] * gravity[0] + R0[1, 0] * gravity[1] + R0[2, 0] * gravity[2]",
               "g00 = gravity[0]"),),
             ("tests/test_vs_pinocchio.py", "tests/test_locomotion.py"),
             "the x component of gravity not rotated into the base frame in the articulated kernel"),
    Mutation("added-mass-weighs", "src/locodyn/algorithms/rnea.py",
             (("z0, z1, z2, z3, z4, z5 = inertia36_times(added, i, 0, acc[i, 0] + g0, acc[i, 1] + g1, acc[i, 2] + g2,",
               "z0, z1, z2, z3, z4, z5 = inertia36_times(added, i, 0, acc[i, 0], acc[i, 1], acc[i, 2],"),),
             ("tests/test_added_inertia.py",),
             "the RNEA's added mass given weight (the fictitious gravity acceleration not removed)"),
    Mutation("symbolic-no-quat-normalisation", "src/locodyn/symbolic/_spatial.py",
             (("n = ca.sqrt(quat[0] ** 2 + quat[1] ** 2 + quat[2] ** 2 + quat[3] ** 2)", "n = 1.0"),),
             ("tests/test_symbolic.py",),
             "the symbolic twin without quaternion normalisation"),
    Mutation("se2-step-without-V", "src/locodyn/model/joints/planar.py",
             (("a, b = so3.trig_series(w, 1), w * so3.trig_series(w, 2)", "a, b = 1.0, 0.0"),),
             ("tests/test_sim.py", "tests/test_sim_*.py"),
             "the SE(2) base step without V(Θ)"),
    Mutation("joint-wrench-torque-sign", "src/locodyn/algorithms/articulated.py",
             (("wrenches[i, 3 + r] = R[0, r] * t0 + R[1, r] * t1 + R[2, r] * t2",
               "wrenches[i, 3 + r] = -(R[0, r] * t0 + R[1, r] * t1 + R[2, r] * t2)"),),
             ("tests/test_locomotion.py", "tests/test_vs_pinocchio.py", "tests/test_pin_*.py"),
             "the torque part of the joint wrenches with its sign flipped"),
    Mutation("batch-shape-check", "src/locodyn/algorithms/_inputs.py",
             (("if shape[0] == size and (batch is None or batch is EITHER):", "if shape[0] == size:"),
              ("elif len(shape) == 2 and shape[1] == size and (batch is EITHER or shape[0] == batch):",
               "elif len(shape) == 2 and shape[1] == size:"),
              ("if arr.ndim == 1 and arr.shape[0] == size and (batch is None or batch is EITHER):",
               "if arr.ndim == 1 and arr.shape[0] == size:"),
              ("if arr.ndim == 2 and arr.shape[1] == size and (batch is EITHER or arr.shape[0] == batch):",
               "if arr.ndim == 2 and arr.shape[1] == size:")),
             ("tests/test_input_errors.py",),
             "one state q taken with a batched v (the check of batch sizes removed)"),
    Mutation("ground-anisotropy-swapped", "src/locodyn/forces/ground.py",
             (("mt = (mu_f if ut > 0.0 else mu_b) * ut", "mt = (mu_b if ut > 0.0 else mu_f) * ut"),),
             ("tests/test_ground.py", "tests/test_snake_ground.py"),
             "the forward and backward friction coefficients swapped in the compiled ground"),
    Mutation("ground-torque-dropped", "src/locodyn/forces/ground.py",
             (("add_point_force(out, i, x0, x1, x2, g0, g1, g2)", "add_point_force(out, i, x0, 0.0, x2, g0, g1, g2)"),),
             ("tests/test_ground.py",),
             "the contact force's moment about the body origin without the point's y coordinate"),
    Mutation("rollout-retry-stale-step", "src/locodyn/sim/rollout.py",
             (("            # retry from the same (tc, Y0): its stage 0 stands\n            rem = t_next - tc\n"
               "            clipped = (not adaptive) or h >= rem\n            hh = rem if clipped else h\n",
               "            # retry from the same (tc, Y0): its stage 0 stands\n"),),
             ("tests/test_sim.py", "tests/test_sim_errors.py", "tests/test_energy_balance.py"),
             "a rejected adaptive step retried with the rejected step size"),
    Mutation("rollout-output-missed", "src/locodyn/sim/rollout.py",
             (("            if tc >= t_next:\n                k += 1\n", "            if tc > t_next:\n                k += 1\n"),),
             ("tests/test_sim.py", "tests/test_locomotion.py"),
             "a step landing exactly on the next output time not taken as that output"),
    Mutation("rollout-stage-time", "src/locodyn/sim/rollout.py",
             (("            ts = tc + c[i] * hh\n", "            ts = tc + c[i - 1] * hh\n"),),
             ("tests/test_sim.py", "tests/test_locomotion.py"),
             "the Runge–Kutta stages evaluated at the previous stage's time"),
    Mutation("soft-drag-coefficients-swapped", "src/locodyn/cosserat/contact.py",
             (("            f[0] -= ct * eta[k, 0]\n", "            f[0] -= cn * eta[k, 0]\n"),),
             ("tests/test_cosserat_drag.py",),
             "the soft rod's axial drag with the normal coefficient"),
    Mutation("soft-drag-power-halved", "src/locodyn/cosserat/contact.py",
             (("        P -= w[k] * (ct * eta[k, 0] * eta[k, 0]\n", "        P -= 0.5 * w[k] * (ct * eta[k, 0] * eta[k, 0]\n"),),
             ("tests/test_cosserat_drag.py",),
             "the recorded drag power half the true one (the energy balance would not close)"),
    Mutation("layout-rigid-inertia-offset", "src/locodyn/model/layout.py",
             (("    return reals[i, _RIGID + k]\n", "    return reals[i, _RIGID - 1 + k]\n"),),
             ("tests/test_layout.py", "tests/test_vs_pinocchio.py"),
             "the kernels' rigid_inertia accessor one column early (reads the CoM's last entry as the mass)"),
    Mutation("layout-run-start-column", "src/locodyn/model/layout.py",
             (("    return ints[i, _RUN]\n", "    return ints[i, _FLAGS]\n"),),
             ("tests/test_layout.py", "tests/test_vs_pinocchio.py"),
             "run_start read from the flags column: the CRBA's support walk takes wrong dof ranges"),
    Mutation("joint-kind-prismatic-sign", "src/locodyn/model/joints/prismatic.py",
             (("        p[r] = axis[r] * q[iq]\n", "        p[r] = -axis[r] * q[iq]\n"),),
             ("tests/test_layout.py", "tests/test_vs_pinocchio.py"),
             "the prismatic kind's compiled transform moving against its axis (its twin and S disagree)"),
    Mutation("joint-rule-planar-difference", "src/locodyn/model/joints/planar.py",
             (("    R0 = se2.rotation(q0[iq + 2])\n", "    R0 = se2.rotation(-q0[iq + 2])\n"),),
             ("tests/test_layout.py", "tests/test_vs_pinocchio.py"),
             "the planar base's difference expressing p₁ − p₀ in a frame turned the wrong way"),
    Mutation("joint-rule-free-chart-sign", "src/locodyn/model/joints/free.py",
             (("    s2, s3 = so3.trig_series(angle, 2), so3.trig_series(angle, 3)\n",
               "    s2, s3 = -so3.trig_series(angle, 2), so3.trig_series(angle, 3)\n"),),
             ("tests/test_layout.py", "tests/test_sim.py"),
             "the free base's chart exp_step with J_l's first-order term negated (J_l → J_r)"),
    Mutation("joint-rule-random-ignores-limits", "src/locodyn/model/joints/euclidean.py",
             (("    return rng.uniform(lower, upper, size=1)\n", "    return rng.uniform(-1.0, 1.0, size=1)\n"),),
             ("tests/test_layout.py",),
             "a joint's random configuration drawn in [−1, 1] whatever its limits"),
    Mutation("muscle-travel-sign", "src/locodyn/cosserat/muscles.py",
             (('    TRAVEL = {"head": -1.0, "tail": 1.0}\n', '    TRAVEL = {"head": 1.0, "tail": -1.0}\n'),),
             ("tests/test_cosserat_snake.py",),
             "the muscle wave running the other way (towards the tail for travel='head')"),
    Mutation("gvs-dexp-closed-form-c5-sign", "src/locodyn/cosserat/gvs.py",
             (("    c5 = 0.5 * s4 - 1.5 * s5\n", "    c5 = 0.5 * s4 + 1.5 * s5\n"),),
             ("tests/test_cosserat_gvs_dexp.py", "tests/test_cosserat_dynamics.py"),
             "the closed-form dexp's last coefficient of Q with the wrong sign (the Magnus step's tangent)"),
    Mutation("free-ground-work-rectangle", "src/locodyn/cosserat/free.py",
             (("        Wg += 0.5 * dt * (power_g + power_g_new)\n", "        Wg += dt * power_g_new\n"),),
             ("tests/test_cosserat_snake.py",),
             "the free rod's ground_work by the rectangle rule on the end power (first order)"),
    Mutation("free-ground-power-with-drag", "src/locodyn/cosserat/free.py",
             (("    params_ground[P_RFT] = 0.0\n", "    params_ground[P_RFT] = params_ground[P_RFT]\n"),),
             ("tests/test_cosserat_snake.py",),
             "the RFT drag's power counted in ground_work too (twice with drag_work)"),
    Mutation("attached-clamp-bias-dropped", "src/locodyn/cosserat/attached.py",
             (("        eta0dot = J @ acc[:nv] + bias\n", "        eta0dot = J @ acc[:nv] + 0.0 * bias\n"),),
             ("tests/test_cosserat_attached.py",),
             "the attached rod's clamp acceleration without its bias J̇_c v (the tree's centripetal terms)"),
    Mutation("attached-drag-dropped", "src/locodyn/cosserat/attached.py",
             (("        params, line, radius = ground_arrays(self.grid, ground, self.drag)\n",
               "        params, line, radius = ground_arrays(self.grid, ground, None)\n"),),
             ("tests/test_cosserat_attached_env.py",),
             "the attached rod's RFT drag not wired (its quadratic drag and ground still are)"),
    Mutation("attached-added-mass-dropped", "src/locodyn/cosserat/attached.py",
             (("                                  self.inertia, g.Mg,",
               "                                  g.Mw, g.Mg,"),),
             ("tests/test_cosserat_attached_env.py",),
             "the attached rod's equations without its added mass (the rigid inertia alone)"),
    Mutation("attached-lighthill-dropped", "src/locodyn/cosserat/attached.py",
             (("        self._tail = tail_array(self.grid, self.lighthill)\n",
               "        self._tail = tail_array(self.grid, None)\n"),),
             ("tests/test_cosserat_attached_env.py",),
             "the attached rod's Lighthill tail force not wired"),
    Mutation("drag-tuple-rft-dropped", "src/locodyn/cosserat/contact.py",
             (('    rft = _part(check_drag(drag, "ground_arrays"), _is_rft)\n',
               '    rft = drag if _is_rft(drag) else None\n'),),
             ("tests/test_cosserat_soft_quadratic_drag.py",),
             "a drag tuple's resistive-force-theory part ignored (only a lone RFT drag acts)"),
    Mutation("ground-tangent-mu-slope-dropped", "src/locodyn/cosserat/contact.py",
             (("    fa_a = -N * (dmu * va / wn + mu_a * (1.0 / wn - va * va / w3))\n",
               "    fa_a = -N * (mu_a * (1.0 / wn - va * va / w3))\n"),),
             ("tests/test_cosserat_ground_tangent.py",),
             "the ground's analytic tangent without the slope of μ(v_a) (forward/backward friction)"),
    Mutation("spherical-chart-dexp-sign", "src/locodyn/model/joints/spherical.py",
             (("    out[i], out[i + 1], out[i + 2] = o0 - 0.5 * x0 + cj * y0, o1 - 0.5 * x1 + cj * y1, o2 - 0.5 * x2 + cj * y2\n",
               "    out[i], out[i + 1], out[i + 2] = o0 + 0.5 * x0 + cj * y0, o1 + 0.5 * x1 + cj * y1, o2 + 0.5 * x2 + cj * y2\n"),),
             ("tests/test_spherical_simulate.py",),
             "a ball joint's chart rate dexp⁻¹ with the wrong sign of its ½ Θ × ω term (order lost)"),
    Mutation("spherical-difference-order", "src/locodyn/model/joints/spherical.py",
             (("    out[iv : iv + 3] = so3.log(R0.T @ R1)\n", "    out[iv : iv + 3] = so3.log(R1 @ R0.T)\n"),),
             ("tests/test_spherical.py", "tests/test_layout.py"),
             "the ball joint's difference in the parent's axes instead of the body's"),
    Mutation("spherical-subspace-linear", "src/locodyn/model/joints/spherical.py",
             (("    S[3, 0] = S[4, 1] = S[5, 2] = 1.0\n", "    S[0, 0] = S[4, 1] = S[5, 2] = 1.0\n"),),
             ("tests/test_spherical.py",),
             "the ball joint's first rate a translation (S's first column linear)"),
    Mutation("jacobian-body-frame-offset", "src/locodyn/algorithms/jacobians.py",
             (("                l0 = v0 - (f1 * w2 - f2 * w1)\n", "                l0 = v0 + (f1 * w2 - f2 * w1)\n"),),
             ("tests/test_vs_pinocchio.py", "tests/test_identities.py"),
             "the frame Jacobian's body-frame column with p_F × ω added instead of subtracted (x row)"),
    Mutation("soft-added-mass-weighs", "src/locodyn/cosserat/gvs.py",
             (("        _mv(Gk, a, hk)\n", "        _mv(Mk, a, hk)\n"),),
             ("tests/test_cosserat_added_mass.py",),
             "a soft rod's added mass given weight (gravity on 𝓜 + 𝓐)"),
    Mutation("soft-added-mass-bias-rigid", "src/locodyn/cosserat/gvs.py",
             (("        _mv(Mk, eta[k], hk)\n", "        _mv(Gk, eta[k], hk)\n"),),
             ("tests/test_cosserat_added_mass.py",),
             "the Kirchhoff bias of a soft rod without its added mass's momentum"),
    Mutation("clamped-muscles-sign", "src/locodyn/cosserat/dynamics.py",
             (("                r += internal[step + 1]\n", "                r -= internal[step + 1]\n"),),
             ("tests/test_cosserat_clamped_muscles.py",),
             "a clamped rod's muscle couple on the wrong side of its equations (in the steps only)"),
    Mutation("soft-buoyancy-sign", "src/locodyn/cosserat/buoyancy.py",
             (("        out[:, i, i] -= m\n", "        out[:, i, i] += m\n"),),
             ("tests/test_cosserat_buoyancy.py",),
             "a soft rod's buoyancy pulling with gravity instead of against it"),
    Mutation("soft-buoyancy-potential-sign", "src/locodyn/cosserat/buoyancy.py",
             (('    return np.einsum("k,tki,i->t", m, p,', '    return -np.einsum("k,tki,i->t", m, p,'),),
             ("tests/test_cosserat_buoyancy.py",),
             "the buoyancy's potential recorded with the wrong sign (the force itself right)"),
    Mutation("imposed-buoyancy-sign", "src/locodyn/cosserat/loads.py",
             (("        f[:, :3] = -(self.density * A)[:, None]", "        f[:, :3] = (self.density * A)[:, None]"),),
             ("tests/test_cosserat_imposed_buoyancy.py",),
             "the imposed-strain Buoyancy load pulling with gravity instead of against it"),
    Mutation("soft-lighthill-axial-sign", "src/locodyn/cosserat/tail.py",
             (("    f[0] = -0.5 * (m1 * w1 * w1 + m2 * w2 * w2)\n",
               "    f[0] = 0.5 * (m1 * w1 * w1 + m2 * w2 * w2)\n"),),
             ("tests/test_cosserat_lighthill_soft.py",),
             "Lighthill's tail force ½ m w² t pointing backwards (t = +x)"),
    Mutation("soft-lighthill-lateral-dropped", "src/locodyn/cosserat/tail.py",
             (("    f[1] = -u * m1 * w1\n", "    f[1] = 0.0 * u * m1 * w1\n"),),
             ("tests/test_cosserat_lighthill_soft.py",),
             "Lighthill's tail force without the convected momentum −u m₁ w₁ n₁"),
    Mutation("soft-lighthill-out-of-residual", "src/locodyn/cosserat/free.py",
             (("        r -= Qt\n", "        r -= 0.0 * Qt\n"),),
             ("tests/test_cosserat_lighthill_soft.py",),
             "Lighthill's tail force recorded but left out of the free rod's equations"),
    Mutation("soft-lighthill-work-halved", "src/locodyn/cosserat/free.py",
             (("        Wt += 0.5 * dt * (power_t + power_t_new)\n",
               "        Wt += 0.25 * dt * (power_t + power_t_new)\n"),),
             ("tests/test_cosserat_lighthill_soft.py",),
             "the tail force's work record halved (the motion right)"),
    Mutation("clamped-lighthill-out-of-residual", "src/locodyn/cosserat/dynamics.py",
             (("        f -= Qt\n", "        f -= 0.0 * Qt\n"),),
             ("tests/test_cosserat_lighthill_soft.py",),
             "Lighthill's tail force recorded but left out of the clamped rod's equations"),
    Mutation("clamped-lighthill-work-halved", "src/locodyn/cosserat/dynamics.py",
             (("        Wt += 0.5 * dt * (power_t + power_t_new)\n",
               "        Wt += 0.25 * dt * (power_t + power_t_new)\n"),),
             ("tests/test_cosserat_lighthill_soft.py",),
             "the clamped rod's tail-force work record halved (the motion right)"),
    Mutation("soft-quadratic-drag-widths-swapped", "src/locodyn/cosserat/contact.py",
             (("        f[1] = -quad[k, 1] * un * Vy\n", "        f[1] = -quad[k, 2] * un * Vy\n"),),
             ("tests/test_cosserat_soft_quadratic_drag.py",),
             "a soft rod's Morison drag across y on the width facing z (2a instead of 2b)"),
    Mutation("soft-quadratic-drag-power-dropped", "src/locodyn/cosserat/dynamics.py",
             (("        power_new = drag_power(eta, drag[1], drag[0]) + quadratic_power(eta, drag[1], drag[5])\n",
               "        power_new = drag_power(eta, drag[1], drag[0])\n"),),
             ("tests/test_cosserat_soft_quadratic_drag.py",),
             "a clamped rod's Morison drag left out of its recorded drag work"),
    Mutation("statics-muscles-sign", "src/locodyn/cosserat/statics.py",
             (("            r = r + lam * muscle\n", "            r = r - lam * muscle\n"),),
             ("tests/test_cosserat_clamped_muscles.py",),
             "the muscles' couple on the wrong side of the static residual"),
    Mutation("hunt-crossley-rate-sign", "src/locodyn/forces/ground.py",
             (("N = N_el * (1.0 - c * vn)", "N = N_el * (1.0 + c * vn)"),),
             ("tests/test_ground.py",),
             "Hunt–Crossley damping with the penetration rate's sign flipped"),
    Mutation("external-power-sign", "src/locodyn/sim/stage.py",
             (("p_external += w.fext[i, r] * w.B_v_B[i, r]", "p_external -= w.fext[i, r] * w.B_v_B[i, r]"),),
             ("tests/test_energy_balance.py",),
             "the power of the external forces with its sign flipped"),
    Mutation("joint-power-applied-only", "src/locodyn/sim/stage.py",
             (("p_joints += w.tau[j] * w.v[j]", "p_joints += w.tau_in[j] * w.v[j]"),),
             ("tests/test_energy_balance.py",),
             "the joint power without the imposed joints' torques (only the applied ones)"),
    Mutation("viewer-pose-transposed", "src/locodyn/viewer/viewer.js",
             (("P[o], P[o + 1], P[o + 2], P[o + 9], P[o + 3]", "P[o], P[o + 3], P[o + 2], P[o + 9], P[o + 1]"),),
             ("tests/test_viewer.py",),
             "the page reads part of each body's rotation transposed"),
    Mutation("viewer-slider-unwired", "src/locodyn/viewer/viewer.js",
             (("    setFrame(Number(slider.value));\n", ""),),
             ("tests/test_viewer.py",),
             "moving the slider pauses but does not move the robot"),
    Mutation("urdf-pitch-sign", "src/locodyn/model/write_urdf.py",
             (("pitch = np.arctan2(-R[2, 0], c)", "pitch = np.arctan2(R[2, 0], c)"),),
             ("tests/test_export_model.py",),
             "the URDF's rpy with the pitch's sign flipped"),
    Mutation("mjcf-folded-joint-place", "src/locodyn/model/write_mjcf.py",
             (("_joint(model, j, Rk.T, -Rk.T @ pk, pad", "_joint(model, j, Rk.T, pk, pad"),),
             ("tests/test_export_model.py",),
             "a folded massless body's joint placed at the wrong point of its child"),
    Mutation("mjcf-fullinertia-order", "src/locodyn/model/write_mjcf.py",
             (("full = (I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2])",
               "full = (I[0, 0], I[1, 1], I[2, 2], I[0, 2], I[0, 1], I[1, 2])"),),
             ("tests/test_export_model.py",),
             "MuJoCo's fullinertia with the off-diagonal products swapped"),
    Mutation("segment-bias-dropped", "src/locodyn/model/state_table.py",
             (("            out[i, _BIAS + r] = bias[r]", "            out[i, _BIAS + r] = 0.0 * bias[r]"),),
             ("tests/test_cosserat_segment.py",),
             "a Cosserat segment's bias Ṡ q̇ left out of the state table (c = ν × S q̇ only)"),
    Mutation("segment-subspace-constant", "src/locodyn/model/joints/cosserat_segment.py",
             (("                S[r, c] += a[n] * y[r]", "                S[r, c] += 0.0 * a[n] * y[r]"),),
             ("tests/test_cosserat_segment.py",),
             "a Cosserat segment's S taken constant, ℓ B, instead of T(ℓ ξ) ℓ B"),
    Mutation("segment-rnea-bias-dropped", "src/locodyn/algorithms/rnea.py",
             (("                k0, k1, k2 = k0 + joint_bias(reals, i, 0)", "                k0, k1, k2 = k0 + 0.0 * joint_bias(reals, i, 0)"),),
             ("tests/test_cosserat_segment.py",),
             "the RNEA's forward pass drops the linear part of a segment's bias"),
    Mutation("simulate-segment-table-stale", "src/locodyn/sim/stage.py",
             (("    refresh_state_table(sys.ints, sys.segments, w.q, w.v, sys.reals, w.s_scratch)\n",
               "    pass\n"),),
             ("tests/test_segment_simulate.py",),
             "the rollout never rewrites the state table: every segment stays at its reference strain"),
    Mutation("simulate-segment-bias-at-zero-rate", "src/locodyn/sim/stage.py",
             (("    refresh_state_table(sys.ints, sys.segments, w.q, w.v, sys.reals, w.s_scratch)",
               "    refresh_state_table(sys.ints, sys.segments, w.q, w.c_zero_v, sys.reals, w.s_scratch)"),),
             ("tests/test_segment_simulate.py",),
             "the rollout's state table built at q̇ = 0: S(q) right, the bias Ṡ q̇ left out"),
    Mutation("segment-transform-second-order-sign", "src/locodyn/model/joints/cosserat_segment.py",
             (("            sq = om[r] * om[c] - tt * e", "            sq = om[r] * om[c] + tt * e"),),
             ("tests/test_cosserat_segment.py",),
             "ω^² written ω ωᵀ + θ² 1 in the segment's exp (a wrong pose and translation)"),
    Mutation("constraint-responses-with-segment-bias", "src/locodyn/sim/stage.py",
             (("    refresh_state_table(sys.ints, sys.segments, w.q, w.c_zero_v, sys.reals, w.s_scratch)\n    for k",
               "    refresh_state_table(sys.ints, sys.segments, w.q, w.v, sys.reals, w.s_scratch)\n    for k"),),
             ("tests/test_segment_simulate.py",),
             "the constraint stage's unit responses (v = 0) keep the segments' bias Ṡ q̇ of the actual q̇"),
    Mutation("constraint-stage-segment-bias-dropped", "src/locodyn/constraints/stage.py",
             (("                acc[i, r] += joint_bias(reals, i, r)", "                acc[i, r] += 0.0 * joint_bias(reals, i, r)"),),
             ("tests/test_segment_simulate.py",),
             "the compiled J̇_c v leaves out the segments' Ṡ q̇"),
    Mutation("constraint-rows-segment-bias-dropped", "src/locodyn/constraints/rows.py",
             (("            acc[i] += bias[i]", "            acc[i] += 0.0 * bias[i]"),),
             ("tests/test_segment_simulate.py",),
             "the Python rows' J̇_c v leaves out the segments' Ṡ q̇"),
    Mutation("segment-batch-tables-at-zero-rate", "src/locodyn/model/state_table.py",
             (("q[k], zero if v is None else v[k], table, scratch)", "q[k], zero, table, scratch)"),),
             ("tests/test_segment_algorithms.py",),
             "a batch's state tables built at q̇ = 0: the segments' bias Ṡ q̇ left out of batched rnea and aba"),
    Mutation("symbolic-segment-bias-a2-dropped", "src/locodyn/symbolic/segment.py",
             (("        return total + a[2] * u[1] + a[3]", "        return total + 0.0 * a[2] * u[1] + a[3]"),),
             ("tests/test_symbolic_segment.py",),
             "the twin's Ṡ q̇ loses its a₂ ad_Z ad_X Z term"),
)


def project_files() -> list[str]:
    """The project's files: tracked and untracked, not ignored (what a fresh clone would hold)."""
    out = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard", "-z"], cwd=ROOT,
                         check=True, capture_output=True).stdout
    return [f for f in out.decode().split("\0") if f and (ROOT / f).is_file()]


def make_copy(dest: Path, files: list[str]) -> None:
    for f in files:
        (dest / f).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / f, dest / f)


def apply(mutation: Mutation, copy: Path) -> None:
    path = copy / mutation.file
    text = path.read_text()
    for old, new in mutation.edits:
        n = text.count(old)
        if n != 1:
            raise LookupError(f"{mutation.name}: {mutation.file} holds {n} copies of {old!r}, expected 1")
        text = text.replace(old, new)
    path.write_text(text)


def test_targets(mutation: Mutation, copy: Path, all_tests: bool) -> list[str]:
    if all_tests:
        return ["tests"]
    found = []
    for pattern in mutation.tests:
        found += sorted(str(p.relative_to(copy)) for p in copy.glob(pattern))
    return found


def run(mutation: Mutation, all_tests: bool, timeout: float) -> tuple[bool, list[str], float]:
    """(caught, failing test ids, seconds) for one mutation."""
    with tempfile.TemporaryDirectory(prefix=f"mutation-{mutation.name}-") as tmp:
        copy = Path(tmp)
        make_copy(copy, project_files())
        apply(mutation, copy)
        env = dict(os.environ, PYTHONPATH=str(copy / "src") + os.pathsep + os.environ.get("PYTHONPATH", ""),
                   NUMBA_CACHE_DIR=str(copy / ".numba-cache"))
        targets = test_targets(mutation, copy, all_tests)
        start = time.perf_counter()
        try:
            proc = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-rf", *targets],
                                  cwd=copy, env=env, capture_output=True, text=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            # the mutant hangs the tests (a loop over garbage bounds): not a pass, but not a clean catch
            return True, [f"timeout: the target tests ran over {timeout:.0f} s"], time.perf_counter() - start
        seconds = time.perf_counter() - start
        failed = re.findall(r"^FAILED (\S+)", proc.stdout, flags=re.M)
        errors = re.findall(r"^ERROR (\S+)", proc.stdout, flags=re.M)
        if proc.returncode not in (0, 1):
            failed += errors or [f"pytest exit {proc.returncode}: {proc.stdout.strip().splitlines()[-1:]}"]
        return bool(failed), failed, seconds


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("names", nargs="*", help="mutations to run (default: all)")
    ap.add_argument("--list", action="store_true", help="list the mutations and exit")
    ap.add_argument("--all-tests", action="store_true", help="run the whole suite for each mutation")
    ap.add_argument("--timeout", type=float, default=1800.0, help="seconds per mutation (default 1800)")
    args = ap.parse_args(argv)
    by_name = {m.name: m for m in MUTATIONS}
    unknown = [n for n in args.names if n not in by_name]
    if unknown:
        ap.error(f"unknown mutation(s) {unknown}; known: {sorted(by_name)}")
    chosen = [by_name[n] for n in args.names] or list(MUTATIONS)
    if args.list:
        for m in chosen:
            print(f"{m.name:32s} {m.file}: {m.what}")
        return 0
    missed = broken = 0
    for m in chosen:
        try:
            caught, failed, seconds = run(m, args.all_tests, args.timeout)
        except LookupError as e:
            print(f"BROKEN  {e}")
            broken += 1
            continue
        missed += not caught
        print(f"{'caught' if caught else 'MISSED'}  {m.name} ({m.what}; {seconds:.0f} s)", flush=True)
        for test in failed:
            print(f"        {test}")
    print(f"{len(chosen) - missed - broken} caught, {missed} missed, {broken} broken")
    return 2 if broken else (1 if missed else 0)


if __name__ == "__main__":
    sys.exit(main())
