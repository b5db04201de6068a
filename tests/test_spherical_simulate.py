"""``simulate`` on models with spherical (ball) joints: each ball joint is stepped in its chart
on SO(3) (q_j = q_j,n ⊗ exp Θ_j, Θ̇_j = dexp⁻¹_{−Θ_j} ω_j; :mod:`locodyn.sim.integrators`).

Oracles: MuJoCo's own RK4 on the same tree (its MJCF ball joints), the same motion as three
revolute joints Z, Y, X with two massless gimbal bodies (an independent model of the same
system, Euler rates mapped to ω), and the invariants — energy and momentum conservation,
the observed order 4 of RK4, unit quaternions, the energy balance with damping —, the Python
path against the compiled one, and the refusals by message.
"""

from __future__ import annotations

import numpy as np
import pytest

import locodyn as ld
from locodyn.lie import so3

#: a conserved quantity (energy, momentum, the energy balance) over 1 s of RK4, relative to its
#: scale: the integrator's error, measured 1.1e-11 … 4.2e-11 in these runs (order 4 in dt)
CONSERVATION_TOL = 1e-10
#: the Python path (same code, same operations, Python dispatch) against the compiled one
PATH_TOL = 1e-12
#: |quaternion| − 1 along a run (each chart fold normalises)
NORM_TOL = 1e-14
#: the observed self-convergence order of RK4 must lie in [ORDER_LOW, ORDER_HIGH]
ORDER_LOW, ORDER_HIGH = 3.7, 4.4
#: a bound is this factor times the step-halving estimate of the integrators' error (Richardson:
#: e(h) ≈ |x_h − x_{h/2}| · 2^p / (2^p − 1), at most 2 × it for any p ≥ 1)
HALVING_FACTOR = 2.0
#: output spacing and step (s) of the main runs, and their duration (s)
DT, DURATION = 1e-3, 1.0


def _arm(base="fixed", gravity=(0.0, 0.0, -9.81), name="ball_arm"):
    """A tree with three ball joints (a chain of two and a branch) and a revolute joint, every
    placement turned so that no frame is aligned with its parent."""
    b = ld.ModelBuilder(name, base=base, gravity=gravity)
    b.add_base("hub", mass=2.0, com=(0.05, 0.0, 0.02), inertia=np.diag([0.1, 0.2, 0.25]))
    b.add_body("shoulder", parent="hub", joint="spherical", xyz=(0.3, 0.1, 0.0), rpy=(0.2, 0.1, -0.3),
               mass=1.0, com=(0.2, 0.05, 0.0), inertia=np.diag([0.01, 0.02, 0.03]))
    b.add_body("elbow", parent="shoulder", joint="revolute", axis=(0.0, 0.6, 0.8), xyz=(0.4, 0.0, 0.0),
               mass=0.7, com=(0.1, 0.0, 0.02), inertia=np.diag([0.01, 0.015, 0.02]))
    b.add_body("wrist", parent="elbow", joint="spherical", xyz=(0.3, 0.0, 0.1), rpy=(-0.4, 0.3, 0.2),
               mass=0.5, com=(0.1, 0.02, 0.0), inertia=np.diag([0.004, 0.005, 0.006]))
    b.add_body("hip", parent="hub", joint="spherical", xyz=(-0.2, -0.2, 0.0), rpy=(0.5, -0.2, 0.1),
               mass=0.8, com=(0.0, 0.0, -0.15), inertia=np.diag([0.02, 0.02, 0.01]))
    return b.build()


def _state(model, seed=1, speed=1.5):
    rng = np.random.default_rng(seed)
    return model.random_configuration(rng), speed * rng.normal(size=model.nv)


def _ball_slices(model):
    """(q slice, v slice) of each spherical joint."""
    out = []
    for i in range(1, model.nbodies):
        if ld.model.joints.KINDS[int(model.joint_types[i])].name == "spherical":
            iq, iv = int(model.idx_q[i]), int(model.idx_v[i])
            out.append((slice(iq, iq + 4), slice(iv, iv + 3)))
    return out


def _q_distance(model, Q1, Q2):
    """max over the rows of |Model.difference(q1, q2)| (rad, m): quaternions up to sign."""
    return max(float(np.abs(model.difference(a, b)).max()) for a, b in zip(Q1, Q2))


# --- MuJoCo ----------------------------------------------------------------------------------


def _mujoco_run(model, q0, v0, dt, duration):
    """MuJoCo's RK4 (mjINT_RK4) on the model's MJCF from (q0, v0) (fixed base: qpos, qvel are
    ours joint by joint), sampled every DT: (Q, V) in locodyn's order."""
    mujoco = pytest.importorskip("mujoco")
    from locodyn.model.write_mjcf import mjcf_text

    mm = mujoco.MjModel.from_xml_string(mjcf_text(model))
    mm.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    mm.opt.timestep = dt
    qmap, vmap = np.zeros(model.nq, dtype=int), np.zeros(model.nv, dtype=int)
    for k, n in enumerate(model.joint_names):
        j = mm.joint(n)
        iq, iv = int(model.idx_q[k + 1]), int(model.idx_v[k + 1])
        nq, nv = int(model.arrays["joint_nq"][k + 1]), int(model.arrays["joint_nv"][k + 1])
        qmap[iq:iq + nq] = j.qposadr[0] + np.arange(nq)
        vmap[iv:iv + nv] = j.dofadr[0] + np.arange(nv)
    d = mujoco.MjData(mm)
    d.qpos[qmap], d.qvel[vmap] = q0, v0
    every = int(round(DT / dt))
    Q, V = [d.qpos[qmap].copy()], [d.qvel[vmap].copy()]
    for _ in range(int(round(duration / DT))):
        for _ in range(every):
            mujoco.mj_step(mm, d)
        Q.append(d.qpos[qmap].copy())
        V.append(d.qvel[vmap].copy())
    return np.array(Q), np.array(V)


def test_passive_tree_matches_mujoco_rk4():
    """A fixed-base tree of three ball joints and a revolute under gravity, 1 s: locodyn's RKMK
    RK4 and MuJoCo's RK4 (mjINT_RK4), both at the step h. The bound is twice the sum of the two
    runs' step-halving error estimates (h against h/2), measured 5.3e-10 rad for each; the two
    runs agree far better than that, 8.4e-14 rad in q and 6.4e-13 rad/s in ω at h = 5e-4 s
    (MuJoCo's RK4 takes the same stages on the ball joints' quaternions)."""
    model = _arm()
    q0, v0 = _state(model)
    h = DT / 2
    every = int(round(DT / h))
    ours, ours_half = (ld.simulate(model, q0, v0, duration=DURATION, dt=x) for x in (h, h / 2))
    Q, V, Q2, V2 = ours.q[::every], ours.v[::every], ours_half.q[::2 * every], ours_half.v[::2 * every]
    Qm, Vm = _mujoco_run(model, q0, v0, h, DURATION)
    Qm2, Vm2 = _mujoco_run(model, q0, v0, h / 2, DURATION)
    bound_q = HALVING_FACTOR * (_q_distance(model, Qm, Qm2) + _q_distance(model, Q, Q2))
    bound_v = HALVING_FACTOR * (float(np.abs(Vm - Vm2).max()) + float(np.abs(V - V2).max()))
    err_q, err_v = _q_distance(model, Q, Qm), float(np.abs(V - Vm).max())
    assert err_q <= bound_q, (err_q, bound_q)
    assert err_v <= bound_v, (err_v, bound_v)
    # at h/2 both errors are ~16 times smaller, and so is the gap
    assert _q_distance(model, Q2, Qm2) <= bound_q / 8
    # the run moves: the bound is not met by a trajectory that stands still
    assert _q_distance(model, Q[:1], Q[-1:]) > 0.3


# --- three revolute joints -------------------------------------------------------------------


def _gimbal_twin(base="free", gravity=(0.0, 0.0, -9.81)):
    """One ball joint ("shoulder", a free base) and, the same system, as three revolute joints Z,
    Y, X through two massless gimbal bodies: R = Rz(a) Ry(b) Rx(c)."""
    def build(ball):
        b = ld.ModelBuilder("gimbal_" + ("ball" if ball else "zyx"), base=base, gravity=gravity)
        b.add_base("hub", mass=2.0, com=(0.05, 0.0, 0.02), inertia=np.diag([0.1, 0.2, 0.25]))
        arm = dict(mass=1.0, com=(0.2, 0.05, 0.03), inertia=np.diag([0.01, 0.02, 0.03]))
        place = dict(xyz=(0.3, 0.1, 0.0), rpy=(0.2, 0.1, -0.3))
        if ball:
            b.add_body("arm", parent="hub", joint="spherical", **place, **arm)
        else:
            b.add_body("gz", parent="hub", joint="revolute", axis=(0, 0, 1), **place, mass=0.0)
            b.add_body("gy", parent="gz", joint="revolute", axis=(0, 1, 0), mass=0.0)
            b.add_body("arm", parent="gy", joint="revolute", axis=(1, 0, 0), **arm)
        b.add_body("hand", parent="arm", joint="revolute", axis=(0.0, 0.6, 0.8), xyz=(0.4, 0.0, 0.0),
                   mass=0.7, com=(0.1, 0.0, 0.02), inertia=np.diag([0.01, 0.015, 0.02]))
        return b.build()
    return build(True), build(False)


def _zyx(a, b, c):
    return so3.axis_angle(np.array([0.0, 0.0, 1.0]), a) @ so3.axis_angle(np.array([0.0, 1.0, 0.0]), b) \
        @ so3.axis_angle(np.array([1.0, 0.0, 0.0]), c)


def _euler_rates_to_omega(b, c, rates):
    """ω in the body frame of R = Rz(a) Ry(b) Rx(c) from (ȧ, ḃ, ċ): Rxᵀ Ryᵀ e_z ȧ + Rxᵀ e_y ḃ + e_x ċ."""
    Rx, Ry = so3.axis_angle(np.array([1.0, 0.0, 0.0]), c), so3.axis_angle(np.array([0.0, 1.0, 0.0]), b)
    return Rx.T @ Ry.T @ np.array([0.0, 0.0, 1.0]) * rates[0] + Rx.T @ np.array([0.0, 1.0, 0.0]) * rates[1] \
        + np.array([1.0, 0.0, 0.0]) * rates[2]


def test_ball_joint_equals_three_revolute_joints():
    """Free base, gravity, 1 s of RK4: the ball-joint model and its Z-Y-X gimbal twin from the same
    state (away from gimbal lock, |b| < 1.2 rad along the run) give the same base pose, the same
    rotation and ω of the arm and the same hand angle, to the step-halving estimate of the two
    runs' integration errors."""
    ball, zyx = _gimbal_twin()
    rng = np.random.default_rng(3)
    a, b, c = 0.3, -0.4, 0.5
    rates = np.array([0.8, -0.6, 1.1])
    qz = zyx.neutral()
    qz[3:7] = so3.quat_exp(np.array([0.1, -0.2, 0.3]))
    qz[7:11] = a, b, c, 0.4
    vz = np.concatenate([0.5 * rng.normal(size=6), rates, [0.7]])
    qb = np.concatenate([qz[:7], so3.matrix_to_quat(_zyx(a, b, c)), [0.4]])
    vb = np.concatenate([vz[:6], _euler_rates_to_omega(b, c, rates), [0.7]])
    runs = {dt: (ld.simulate(ball, qb, vb, duration=DURATION, dt=dt),
                 ld.simulate(zyx, qz, vz, duration=DURATION, dt=dt)) for dt in (DT, DT / 2)}
    tb, tz = runs[DT]
    assert np.abs(tz.q[:, 8]).max() < 1.2

    def mapped(tz):
        R = np.array([_zyx(*x) for x in tz.q[:, 7:10]])
        w = np.array([_euler_rates_to_omega(x[1], x[2], r) for x, r in zip(tz.q[:, 7:10], tz.v[:, 6:9])])
        return R, w

    def gap(tb, tz):
        R, w = mapped(tz)
        Rb = np.array([so3.quat_to_matrix(np.ascontiguousarray(x)) for x in tb.q[:, 7:11]])
        return max(float(np.abs(tb.q[:, :7] - tz.q[:, :7]).max()), float(np.abs(Rb - R).max()),
                   float(np.abs(tb.q[:, 11] - tz.q[:, 10]).max()), float(np.abs(tb.v[:, 6:9] - w).max()),
                   float(np.abs(tb.v[:, :6] - tz.v[:, :6]).max()), float(np.abs(tb.v[:, 9] - tz.v[:, 9]).max()))

    fb, fz = runs[DT / 2]
    halving = _q_distance(ball, tb.q, fb.q[::2]) + _q_distance(zyx, tz.q, fz.q[::2]) \
        + float(np.abs(tb.v - fb.v[::2]).max()) + float(np.abs(tz.v - fz.v[::2]).max())
    err = gap(tb, tz)
    assert err <= HALVING_FACTOR * halving + 1e-12, (err, halving)
    assert err < 1e-9


# --- invariants ------------------------------------------------------------------------------


def test_energy_is_conserved_at_order_four_and_quaternions_stay_unit():
    """Fixed base under gravity, no damping: E = T + U constant to the integrator's error, which
    falls by 2⁴ when dt halves (measured: ΔE / max T = 6.7e-10 at 1 ms, 4.2e-11 at 0.5 ms, order
    3.99); every ball quaternion has norm 1."""
    model = _arm()
    q0, v0 = _state(model)
    drift = {}
    for dt in (DT, DT / 2):
        tr = ld.simulate(model, q0, v0, duration=DURATION, dt=dt)
        scale = float(np.max(tr.kinetic_energy))
        drift[dt] = float(np.max(np.abs(tr.energy - tr.energy[0]))) / scale
        for sq, _ in _ball_slices(model):
            assert np.abs(np.linalg.norm(tr.q[:, sq], axis=1) - 1.0).max() <= NORM_TOL
    assert drift[DT / 2] <= CONSERVATION_TOL
    order = np.log2(drift[DT] / drift[DT / 2])
    assert ORDER_LOW <= order <= ORDER_HIGH, (drift, order)


def test_momentum_and_energy_are_conserved_in_void_with_a_free_base():
    """Free base, no gravity: the spatial momentum about the world origin (the centroidal one
    with the moving CoM's position) and the energy are constant."""
    model = _arm(base="free", gravity=(0.0, 0.0, 0.0), name="ball_arm_void")
    q0, v0 = _state(model, seed=2)
    tr = ld.simulate(model, q0, v0, duration=DURATION, dt=DT)
    h = np.stack([ld.centroidal_momentum(model, q, v) for q, v in zip(tr.q, tr.v)])
    scale = float(np.abs(h).max())
    assert np.abs(h[:, :3] - h[0, :3]).max() <= CONSERVATION_TOL * scale
    assert np.abs(h[:, 3:] - h[0, 3:]).max() <= CONSERVATION_TOL * scale
    assert np.max(np.abs(tr.energy - tr.energy[0])) <= CONSERVATION_TOL * np.max(tr.kinetic_energy)
    assert np.abs(h[:, 3:]).max() > 0.1


def test_rk4_converges_at_order_four_on_the_group():
    """Self-convergence of q (Model.difference: the base's and the ball joints' logs) at t = 0.5 s:
    |q_h − q_{h/2}| / |q_{h/2} − q_{h/4}| ≈ 2⁴ (the chart's dexp⁻¹ keeps the order; Θ̇ = ω would
    leave order 2). Measured: 2.1e-5, 1.3e-6 (h = 20, 10 ms), order 4.06."""
    model = _arm(base="free", name="ball_arm_free")
    q0, v0 = _state(model, seed=4)
    ends = [ld.simulate(model, q0, v0, duration=0.5, dt=h).q[-1] for h in (0.02, 0.01, 0.005)]
    e1 = np.abs(model.difference(ends[1], ends[0])).max()
    e2 = np.abs(model.difference(ends[2], ends[1])).max()
    order = np.log2(e1 / e2)
    assert ORDER_LOW <= order <= ORDER_HIGH, (e1, e2, order)


def test_adaptive_integrator_agrees_with_rk4():
    """The adaptive RKMK (Dormand–Prince) at tight tolerances and RK4 at DT agree on q and v."""
    model = _arm()
    q0, v0 = _state(model)
    tr = ld.simulate(model, q0, v0, duration=0.5, dt=DT)
    ta = ld.simulate(model, q0, v0, duration=0.5, dt=0.01, integrator="adaptive", rtol=1e-11, atol=1e-12)
    assert _q_distance(model, tr.q[::10], ta.q) <= 1e-8
    assert np.abs(tr.v[::10] - ta.v).max() <= 1e-7
    assert ta.stats["rejected"] >= 0 and ta.stats["steps"] > 50


def test_damped_and_driven_ball_joints_balance_energy():
    """Damping on a ball joint's ω (τ = −c ω) and a constant body-frame torque on another: the
    recorded torques are those, and E(t) − E(0) = W_joints(t) (J) to the integrator's error; the
    damping dissipates."""
    model = _arm()
    q0, v0 = _state(model)
    tau = np.zeros(model.nv)
    tau[model.joint_v_index("hip"):model.joint_v_index("hip") + 3] = (0.05, -0.1, 0.02)
    tr = ld.simulate(model, q0, v0, duration=DURATION, dt=DT / 2, damping={"shoulder": 0.3, "wrist": 0.1},
                     tau=tau)
    assert np.abs(tr.energy_residual()).max() <= CONSERVATION_TOL * np.max(tr.kinetic_energy)
    s = model.joint_v_index("shoulder")
    np.testing.assert_allclose(tr.tau[:, s:s + 3], -0.3 * tr.v[:, s:s + 3], rtol=0, atol=1e-15)
    h = model.joint_v_index("hip")
    np.testing.assert_allclose(tr.tau[:, h:h + 3], np.tile([0.05, -0.1, 0.02], (len(tr), 1)), rtol=0, atol=0)
    free = ld.simulate(model, q0, v0, duration=DURATION, dt=DT / 2, tau=tau)
    assert tr.energy[-1] < free.energy[-1]


def test_python_path_equals_the_compiled_path():
    """A Python τ(t, q, v) callable (slow path) that returns the constant torque gives the compiled
    run's trajectory: the same loop and stage, the same steps."""
    model = _arm(base="free", name="ball_arm_free")
    q0, v0 = _state(model)
    tau = np.linspace(-0.1, 0.1, model.nv - model.nv_base)
    fast = ld.simulate(model, q0, v0, duration=0.2, dt=DT, tau=tau, damping=0.05)
    slow = ld.simulate(model, q0, v0, duration=0.2, dt=DT, tau=lambda t, q, v: tau, damping=0.05)
    assert np.abs(fast.q - slow.q).max() <= PATH_TOL
    assert np.abs(fast.v - slow.v).max() <= PATH_TOL
    assert np.abs(fast.tau - slow.tau).max() <= PATH_TOL


def test_a_constraint_off_the_ball_joints_keeps_working():
    """An Anchor holds the wrist's tip on a world point (a loop through two ball joints and the
    revolute); the run keeps φ(q) at the projection's tolerance and conserves energy."""
    model = _arm(name="ball_arm_anchored")
    q0, v0 = _state(model, speed=0.0)
    from locodyn.constraints import Anchor, constraint_residual, project

    tip = np.array([0.1, 0.0, 0.05])
    H = ld.forward_kinematics(model, q0)[model.body_index("wrist")]
    anchor = Anchor(body="wrist", point=tuple(tip), world=tuple(H[:3, :3] @ tip + H[:3, 3]))
    rng = np.random.default_rng(5)
    projected = project(model, [anchor], q0, rng.normal(size=model.nv))
    q0, v0 = projected.q, projected.v
    tr = ld.simulate(model, q0, v0, duration=0.5, dt=DT, constraints=[anchor])
    res = max(float(np.abs(constraint_residual(model, [anchor], q).phi).max()) for q in tr.q)
    assert res <= 1e-12
    assert np.max(np.abs(tr.energy - tr.energy[0])) <= 1e-8 * max(1.0, np.max(tr.kinetic_energy))
    for sq, _ in _ball_slices(model):
        assert np.abs(np.linalg.norm(tr.q[:, sq], axis=1) - 1.0).max() <= NORM_TOL


def test_trajectory_columns_name_the_ball_joints_parts():
    model = _arm()
    q0, v0 = _state(model)
    tr = ld.simulate(model, q0, v0, duration=0.01, dt=DT)
    cols = tr.columns()
    assert len(cols) == 1 + model.nq + 2 * model.nv + 2
    assert cols[1:6] == ["shoulder_qw", "shoulder_qx", "shoulder_qy", "shoulder_qz", "elbow"]
    assert "shoulder_wx" in cols and "elbow_rate" in cols and "tau_wrist_z" in cols and "tau_elbow" in cols
    assert tr.spherical_joints == ("shoulder", "wrist", "hip")


# --- refusals --------------------------------------------------------------------------------


def test_a_gait_on_a_ball_joint_is_refused_by_name():
    """A gait imposes r, ṙ, r̈ in Rⁿ: naming a ball joint (explicitly or as the first joints) says so."""
    model = _arm()
    q0, v0 = _state(model)
    with pytest.raises(ValueError, match="imposed: joint 'shoulder' of model 'ball_arm' is a spherical joint"):
        ld.simulate(model, q0, v0, duration=0.1, dt=0.01, gait=lambda t: ([0.0], [0.0], [0.0]),
                    imposed=["shoulder"])
    with pytest.raises(ValueError, match="imposed: joint 'shoulder' .* is a spherical joint"):
        ld.simulate(model, q0, v0, duration=0.1, dt=0.01, gait=ld.gaits.constant([0.0]))
    # a gait on the revolute joint among the ball joints runs (compiled and Python gaits), the
    # joint at its own q and v indices (after the shoulder's 4 and 3)
    tr = ld.simulate(model, q0, v0, duration=0.05, dt=0.01, gait=ld.gaits.constant([0.2], joint_names=["elbow"]))
    np.testing.assert_array_equal(tr.q[:, model.joint_q_index("elbow")], 0.2)
    np.testing.assert_array_equal(tr.v[:, model.joint_v_index("elbow")], 0.0)
    assert tr.imposed == ("elbow",)
    tr = ld.simulate(model, q0, v0, duration=0.05, dt=0.01, gait=lambda t: ([0.1 * t], [0.1], [0.0]),
                     imposed=["elbow"])
    np.testing.assert_allclose(tr.q[:, model.joint_q_index("elbow")], 0.1 * tr.t, rtol=0, atol=1e-15)


def test_a_spring_on_a_ball_joint_is_refused_by_name():
    model = _arm()
    q0, v0 = _state(model)
    with pytest.raises(ValueError, match="stiffness: joint 'shoulder' is a spherical joint"):
        ld.simulate(model, q0, v0, duration=0.1, dt=0.01, stiffness=1.0)
    with pytest.raises(ValueError, match="rest: joint 'wrist' is a spherical joint"):
        ld.simulate(model, q0, v0, duration=0.1, dt=0.01, stiffness={"elbow": 1.0}, rest={"wrist": 0.2})
    # a spring on the one-dof joint alone is fine
    tr = ld.simulate(model, q0, v0, duration=0.05, dt=0.01, stiffness={"elbow": 1.0}, rest=0.2)
    assert np.isfinite(tr.q).all()


def test_a_non_unit_ball_quaternion_is_refused_by_name():
    model = _arm()
    q0, v0 = _state(model)
    q0[int(model.idx_q[3])] += 0.1
    with pytest.raises(ValueError, match="q0: the quaternion of spherical joint 'wrist'"):
        ld.simulate(model, q0, v0, duration=0.1, dt=0.01)


def test_a_coupling_on_a_ball_joint_is_refused_by_name():
    model = _arm()
    q0, v0 = _state(model)
    coupling = ld.constraints.Coupling(joint="wrist", master="elbow")
    with pytest.raises(ValueError, match="joint 'wrist' is a spherical joint \\(3 rates\\)"):
        ld.simulate(model, q0, v0, duration=0.1, dt=0.01, constraints=[coupling])
