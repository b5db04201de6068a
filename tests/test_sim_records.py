"""The recorded outputs of a Trajectory (base_acc, tau, wrenches) against oracles recomputed at
each recorded state.

Row k of a Trajectory is the dynamics evaluated at (t_k, q_k, v_k): the imposed joints at the
gait's r̈(t_k), the passive joints under τ = τ₀ + τ_user(t, q, v) − k (r − r₀) − c ṙ, the external
wrenches of the force models at that state. Two oracles recompute it from the recorded q_k, v_k
and the laws written in this file (the gait in closed form, the spring–damper law, the force
laws evaluated on Pinocchio's kinematics):

* ``ld.locomotion_dynamics`` called directly at (q_k, v_k, r̈(t_k)) with the same passive joints,
  passive torques and external wrenches: base_acc, tau and wrenches must be its outputs;
* Pinocchio alone: the passive accelerations solved from the passive rows of M v̇ + h = τ
  (pinocchio.crba, pinocchio.rnea at v̇ = 0), then pinocchio.rnea at the full v̇ = [base_acc,
  r̈] must need no base force (free, planar) and give the recorded torques of the imposed joints;
  the recorded wrenches must be Pinocchio's joint forces ``data.f`` (for a fixed base, body 0's
  wrench is its Newton–Euler balance written from Pinocchio's quantities).

Free, planar and fixed bases, two imposed and three passive joints with springs, dampers and rest
angles, gravity with a component in the planar base's plane, drag or a Python force law; the
compiled rollout and the Python loop (gait from ``ld.gaits.from_callable``, a τ callable, a
force callable).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import locodyn as ld
from locodyn.forces import ViscousDrag
from locodyn.gaits.laws import from_callable, sinusoid
from pinocchio_bridge import PinocchioTwin

#: row k against locomotion_dynamics recomputed at (q_k, v_k): the same kernel on the same
#: numbers, up to the external wrenches computed here from Pinocchio's kinematics; relative to
#: the largest entry of the row (measured ≤ 2.3e-15)
RECOMPUTE_TOL = 1e-13
#: row k against Pinocchio's RNEA and CRBA, relative to the largest torque or wrench of the row
#: (a dense solve and a different recursion; measured ≤ 1.0e-14)
PINOCCHIO_TOL = 1e-12
#: the imposed joints' recorded q, v against the closed-form law written here (the gait program
#: evaluates the same formula; libm rounding only)
IMPOSED_TOL = 1e-14
#: the passive joints must really move (rad/s or m/s somewhere along the run)
MIN_PASSIVE_RATE = 0.1

#: a random branched tree of 6 bodies: joints joint1, joint4, joint5, joint2, joint3 (joint2 prismatic)
CASE = ("branched", 6, 1)
#: gravity with a component in the plane of a planar base (m/s²)
GRAVITY = (1.0, -4.0, -9.0)
#: the imposed joints, given in an order that is not the model's
IMPOSED = ("joint4", "joint1")
#: their law r = r_off + A sin(ω t + φ), written out here (closed-form derivatives)
AMPLITUDE = np.array([0.6, 0.4])
OMEGA = 2 * np.pi * np.array([1.3, 0.7])
PHASE = np.array([0.3, -1.1])
OFFSET = np.array([0.2, -0.1])
#: spring–damper of the passive joints (per joint name) and a constant torque on them
STIFFNESS = {"joint5": 3.0, "joint2": 40.0, "joint3": 0.8}
DAMPING = {"joint5": 0.2, "joint2": 1.5, "joint3": 0.05}
REST = {"joint5": 0.4, "joint2": -0.05, "joint3": -0.3}
TAU0 = {"joint5": 0.3, "joint2": -2.0, "joint3": 0.1}
#: drag coefficients of the compiled force model (N s/m, N m s/rad)
DRAG = (0.7, 0.05)
DURATION, DT = 0.3, 0.01


def gait_law(t):
    """(r, ṙ, r̈) of the imposed joints at time t, in IMPOSED order."""
    phase = OMEGA * t + PHASE
    return (OFFSET + AMPLITUDE * np.sin(phase), AMPLITUDE * OMEGA * np.cos(phase),
            -AMPLITUDE * OMEGA**2 * np.sin(phase))


def user_tau(t, q, v):
    """A user torque law of the Python path: time and state dependent, (nj,) = (5,) on the last
    entries of q and v (read on the passive joints only)."""
    return 0.5 * np.sin(3.0 * t) + 0.2 * np.cos(q[-5:]) - 0.1 * v[-5:]


def user_forces(t, W_H_B, B_v_B):
    """A force law of the Python path: per body a world force pulling it towards a moving point,
    applied at its origin (in body axes), and a linear damping of its twist."""
    target = np.array([np.sin(2.0 * t), 0.3, -0.2 * t])
    out = -0.4 * B_v_B
    for i in range(W_H_B.shape[0]):
        R, p = W_H_B[i, :3, :3], W_H_B[i, :3, 3]
        out[i, :3] += R.T @ (1.5 * (target - p))
    return out


def per_joint(model, table):
    """{name: value} → (nj,) in model joint order (zero elsewhere)."""
    out = np.zeros(model.nv - model.nv_base)
    for name, x in table.items():
        out[model.joint_names.index(name)] = x
    return out


def pinocchio_body_state(twin, q, v):
    """(W_H_B (nb, 4, 4), B_v_B (nb, 6)) of our bodies from Pinocchio's forward kinematics."""
    pin.forwardKinematics(twin.pm, twin.pd, twin.q_to_pin(q), twin.v_to_pin(v))
    H = np.array([twin.pd.oMi[int(j)].homogeneous for j in twin.body_joint])
    V = np.array([twin.pd.v[int(j)].vector for j in twin.body_joint])
    return H, V


def drag_wrenches(twin, B_v_B):
    """The viscous drag law (force −c_l v_c at the CoM, torque −c_a Ω), the CoMs from Pinocchio's
    inertias."""
    cl, ca = DRAG
    out = np.zeros((B_v_B.shape[0], 6))
    for i, j in enumerate(twin.body_joint):
        c = np.array(twin.pm.inertias[int(j)].lever)
        V, W = B_v_B[i, :3], B_v_B[i, 3:]
        F = -cl * (V + np.cross(W, c))
        out[i, :3] = F
        out[i, 3:] = np.cross(c, F) - ca * W
    return out


def fixed_root_wrench(twin, fext0):
    """Body 0 of a fixed base (at rest at the world origin): the wrench the world exerts on it
    balances its weight, the external wrench and the wrenches it exerts on its children
    (Pinocchio's data.f moved to body 0 by the children's placements liMi) — call after rnea."""
    pm, pd = twin.pm, twin.pd
    f = pm.inertias[0] * pin.Motion(-np.asarray(pm.gravity.linear), np.zeros(3))
    f = f.vector - fext0
    for j in range(1, pm.njoints):
        if pm.parents[j] == 0:
            f = f + pd.liMi[j].act(pd.f[j]).vector
    return f


@pytest.fixture(scope="module")
def twins(random_model):
    """{base: (model, PinocchioTwin)} for the random tree of CASE under GRAVITY."""
    out = {}
    for base in ("free", "planar", "fixed"):
        case = random_model(base, *CASE, gravity=GRAVITY)
        assert case.model.joint_names == ("joint1", "joint4", "joint5", "joint2", "joint3"), case.model.joint_names
        out[base] = case.model, PinocchioTwin(case.text, case.model)
    return out


CASES = [("free", "compiled", "rk4"), ("free", "python", "rk4"), ("free", "compiled", "adaptive"),
         ("planar", "compiled", "rk4"), ("planar", "python", "rk4"),
         ("fixed", "compiled", "rk4"), ("fixed", "python", "rk4")]


class Run:
    """One simulated case and, per output row, the laws of this file evaluated at its state."""

    def __init__(self, model, twin, path, integrator, seed):
        self.model, self.twin, self.path = model, twin, path
        self.passive = tuple(n for n in model.joint_names if n not in IMPOSED)
        self.iq = [model.joint_q_index(n) for n in IMPOSED]
        self.iv = [model.joint_v_index(n) for n in IMPOSED]
        self.ij = [model.joint_names.index(n) for n in IMPOSED]
        self.pj = [model.joint_names.index(n) for n in self.passive]
        self.pv = [model.joint_v_index(n) for n in self.passive]
        self.k, self.c, self.r0 = per_joint(model, STIFFNESS), per_joint(model, DAMPING), per_joint(model, REST)
        self.tau0 = per_joint(model, TAU0)
        gen = np.random.default_rng(seed)
        q0 = model.random_configuration(gen)
        v0 = gen.normal(size=model.nv)
        kw = dict(duration=DURATION, dt=DT, stiffness=STIFFNESS, damping=DAMPING, rest=REST, integrator=integrator)
        if integrator == "adaptive":
            kw.update(rtol=1e-7, atol=1e-9)
        if path == "compiled":
            gait = sinusoid(AMPLITUDE, OMEGA / (2 * np.pi), PHASE, OFFSET, joint_names=IMPOSED)
            kw.update(gait=gait, tau=self.tau0, forces=ViscousDrag(*DRAG))
        else:
            kw.update(gait=from_callable(gait_law, 2, joint_names=IMPOSED), tau=user_tau, forces=user_forces)
        self.tr = ld.simulate(model, q0, v0, **kw)
        assert self.tr.imposed == IMPOSED
        assert np.abs(self.tr.v[:, self.pv]).max() > MIN_PASSIVE_RATE

    def laws(self, row):
        """(t, q, v, r̈ of the imposed joints, passive torques τ (nj,), fext (nb, 6)) at row k; the
        imposed q, v checked against the closed-form law on the way."""
        model, tr = self.model, self.tr
        t, q, v = tr.t[row], tr.q[row], tr.v[row]
        r, rd, rdd = gait_law(t)
        np.testing.assert_allclose(q[self.iq], r, rtol=0, atol=IMPOSED_TOL)
        np.testing.assert_allclose(v[self.iv], rd, rtol=0, atol=IMPOSED_TOL * max(1.0, np.abs(rd).max()))
        H, B_v_B = pinocchio_body_state(self.twin, q, v)
        rj, rdj = q[model.nq_base:], v[model.nv_base:]
        if self.path == "compiled":
            tau_p = self.tau0 - self.k * (rj - self.r0) - self.c * rdj
            fext = drag_wrenches(self.twin, B_v_B)
        else:
            tau_p = user_tau(t, q, v) - self.k * (rj - self.r0) - self.c * rdj
            fext = user_forces(t, H, B_v_B)
        return t, q, v, rdd, tau_p, fext


@pytest.fixture(scope="module")
def runs(twins):
    """run(base, path, integrator) -> Run, simulated once per module."""
    cache = {}

    def get(base, path, integrator):
        key = (base, path, integrator)
        if key not in cache:
            model, twin = twins[base]
            cache[key] = Run(model, twin, path, integrator, seed=[CASES.index(key), 14])
        return cache[key]

    return get


def _err(got, want):
    return float(np.abs(np.asarray(got) - want).max()) if np.size(got) else 0.0


@pytest.mark.parametrize("base,path,integrator", CASES)
def test_recorded_rows_equal_locomotion_dynamics_at_the_recorded_state(runs, base, path, integrator):
    """Row k = ld.locomotion_dynamics(q_k, v_k, r̈(t_k), passive joints, their torque law, fext)."""
    run = runs(base, path, integrator)
    model, tr = run.model, run.tr
    worst = 0.0
    for row in range(len(tr)):
        t, q, v, rdd, tau_p, fext = run.laws(row)
        joint_acc = np.zeros(model.nv - model.nv_base)
        joint_acc[run.ij] = rdd
        res = ld.locomotion_dynamics(model, q, v, joint_acc, fext=fext, passive=run.passive, passive_tau=tau_p)
        scale = max(1.0, np.abs(res.tau).max(), np.abs(res.wrenches).max(), np.abs(res.base_acc).max(initial=0.0))
        for name, got, want in (("base_acc", tr.base_acc[row], res.base_acc), ("tau", tr.tau[row], res.tau),
                                ("wrenches", tr.wrenches[row], res.wrenches),
                                ("passive tau law", tr.tau[row, run.pj], tau_p[run.pj])):
            err = _err(got, want)
            assert err <= RECOMPUTE_TOL * scale, (name, row, t, err, got, want)
            worst = max(worst, err / scale)
    print(f"{base}/{path}/{integrator}: worst relative error {worst:.1e}")


@pytest.mark.parametrize("base,path,integrator", CASES)
def test_recorded_rows_satisfy_pinocchio_rnea(runs, base, path, integrator):
    """Pinocchio alone: with the passive accelerations solved from the passive rows of
    M v̇ + h = τ (its CRBA and RNEA), RNEA at v̇ = [base_acc_k, r̈(t_k), passive] needs no base
    force, gives the recorded imposed torques, and its joint forces data.f are the recorded
    wrenches."""
    run = runs(base, path, integrator)
    model, twin, tr = run.model, run.twin, run.tr
    nvb = model.nv_base
    iv, pv = run.iv, run.pv
    worst = 0.0
    for row in range(len(tr)):
        t, q, v, rdd, tau_p, fext = run.laws(row)
        M = twin.crba(q)
        h = twin.rnea(q, v, np.zeros(model.nv), fext)
        vdot = np.zeros(model.nv)
        vdot[:nvb] = tr.base_acc[row]
        vdot[iv] = rdd
        known = list(range(nvb)) + iv
        rhs = tau_p[run.pj] - h[pv] - M[np.ix_(pv, known)] @ vdot[known]
        vdot[pv] = np.linalg.solve(M[np.ix_(pv, pv)], rhs)
        tau_pin = twin.rnea(q, v, vdot, fext)
        f_pin = np.array([twin.pd.f[int(j)].vector for j in twin.body_joint])
        if base == "fixed":
            f_pin[0] = fixed_root_wrench(twin, fext[0])
        scale = max(1.0, np.abs(tau_pin).max(), np.abs(f_pin).max())
        for name, got, want in (("base force", tau_pin[:nvb], 0.0), ("imposed tau", tau_pin[iv], tr.tau[row, run.ij]),
                                ("passive tau", tau_pin[pv], tr.tau[row, run.pj]),
                                ("wrenches", f_pin, tr.wrenches[row])):
            err = _err(got, want)
            assert err <= PINOCCHIO_TOL * scale, (name, row, t, err, got, want)
            worst = max(worst, err / scale)
    print(f"{base}/{path}/{integrator}: worst relative error {worst:.1e}")
