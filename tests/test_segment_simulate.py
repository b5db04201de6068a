"""``simulate`` and the engine's stages on models with Cosserat segment joints
(:mod:`locodyn.model.joints.cosserat_segment`), whose motion subspace depends on q: the rollout
rewrites the state table at every integrator stage (:func:`locodyn.sim.stage.kinematics_stage`).

Oracles, each independent of the kernels:

* **Lagrange's equations of the pose map** (CasADi, written here from the formulas: Rodrigues'
  exp, the SE(3) exp of a segment ℓ ξ^), integrated by SciPy's DOP853 at a tolerance far below
  the rollout's error: the fixed-base trajectory, and its observed order 4 under rk4;
* the same oracle's inverse dynamics τ = M q̈ + h along a trajectory whose joints all follow a
  gait (the recorded torques), and, on a free base, its base rows M_bb η̇ = −h_b − M_bj q̈_j (the
  recorded base acceleration) and the momentum M_b· v it conserves in void;
* the energy balance E(t) − E(0) = W_joints(t) + W_external(t) with springs, dampers and gravity;
* the NRT allocation counter (a step allocates nothing) and the allocating aba (the engine stages).
"""

from __future__ import annotations

import numpy as np
import pytest

import locodyn as ld
from locodyn.forces import ViscousDrag
from locodyn.forces.bound import bind_forces
from test_sim_allocation import allocations

ca = pytest.importorskip("casadi")
solve_ivp = pytest.importorskip("scipy.integrate").solve_ivp
from segment_models import _hat, _segment_pose, _spatial_inertia, euler_lagrange, free_tree  # noqa: E402

#: the rk4 rollout at dt = ORACLE_DT against the DOP853 reference (relative to the state's range;
#: its truncation error is about 3e-9 there)
TRAJECTORY_TOL = 1e-8
ORACLE_DT = 2.5e-4
#: the reference's own tolerances (rtol, atol): far below TRAJECTORY_TOL
REFERENCE_RTOL, REFERENCE_ATOL = 1e-13, 1e-13
#: the observed order of rk4 between dt = 2 ORACLE_DT and ORACLE_DT (4 expected)
MIN_ORDER = 3.6
#: recorded torques / base accelerations against the oracle's (relative to their scale)
INVERSE_TOL = 1e-10
#: E − E(0) − W against max |E − E(0)| at dt = DT (rk4, a smooth flow)
ENERGY_TOL = 1e-6
#: the momentum of a free system in void, relative change along the run
MOMENTUM_TOL = 1e-8
#: constrained_dynamics against the oracle's KKT solve (two solves of cond ≈ 1e4 matrices)
KKT_TOL = 1e-11
#: an anchored point's distance from its anchor (m): with the projection (to 1e-13 by
#: Gauss–Newton) and without it (rk4's drift of the acceleration-level constraint over 0.3 s)
PROJECTED_DRIFT_TOL = 1e-12
FREE_DRIFT_TOL = 1e-10
#: the engine's stages against the allocating aba (the same kernels: rounding only)
STAGE_TOL = 1e-12

DT = 1e-3
DURATION = 0.3
GRAVITY = (0.4, -0.3, -9.81)


def _body(mass=0.6, com=(0.12, 0.03, -0.02), moments=(0.011, 0.017, 0.023)):
    return dict(mass=mass, com=com, inertia=np.diag(moments))


def _bent_tree():
    """Fixed base: a revolute joint, a bend (k = 2) segment, a full-strain (k = 6) segment and a
    torsion–stretch (k = 2) branch, each with a bent reference strain, so that |ω| of every
    segment stays far from 0 along the motion (the oracle's closed forms divide by it)."""
    b = ld.ModelBuilder("bent_tree", base="fixed", gravity=GRAVITY)
    b.add_base("ground", mass=0.0)
    b.add_body("arm", parent="ground", joint="revolute", axis=(0.0, 0.6, 0.8), xyz=(0.1, 0.0, 0.2),
               rpy=(0.2, -0.1, 0.3), **_body())
    b.add_body("bend", parent="arm", joint="cosserat_segment", length=0.4, strains=("bend_y", "bend_z"),
               reference_strain=(1.0, 0.0, 0.0, 0.0, 0.0, 2.5), xyz=(0.3, 0.0, 0.0), rpy=(0.1, 0.2, -0.2),
               **_body(mass=0.5))
    b.add_body("full", parent="bend", joint="cosserat_segment", length=0.25, strains=np.eye(6),
               reference_strain=(1.1, 0.05, -0.1, 0.9, -1.2, 1.6), **_body(mass=0.3))
    B = np.zeros((6, 2))
    B[0, 0], B[3, 0], B[3, 1], B[5, 1] = 1.0, 0.5, 1.0, -0.3
    b.add_body("twist", parent="arm", joint="cosserat_segment", length=0.3, strains=B,
               reference_strain=(1.0, 0.0, 0.0, 1.2, 0.0, 1.5), xyz=(0.0, 0.1, 0.0), **_body(mass=0.4))
    return b.build()


def _one_coordinate_tree():
    """Fixed base: a revolute joint, then a bend-z segment and a stretch segment (k = 1 each):
    every joint can follow a gait."""
    b = ld.ModelBuilder("one_coordinate", base="fixed", gravity=GRAVITY)
    b.add_base("ground", mass=0.0)
    b.add_body("arm", parent="ground", joint="revolute", axis=(0.0, 0.0, 1.0), xyz=(0.1, 0.0, 0.2), **_body())
    b.add_body("bend", parent="arm", joint="cosserat_segment", length=0.4, strains=("bend_z",),
               reference_strain=(1.0, 0.0, 0.0, 0.0, 0.7, 2.0), xyz=(0.3, 0.0, 0.0), **_body(mass=0.5))
    b.add_body("stretch", parent="bend", joint="cosserat_segment", length=0.2, strains=("stretch",),
               reference_strain=(1.0, 0.0, 0.0, 0.5, 0.0, 1.0), **_body(mass=0.3))
    return b.build()


def _axis_rotation(axis, r):
    """exp(r a^) for a unit axis a: 1 + sin r a^ + (1 − cos r) a^² (regular at r = 0)."""
    A = _hat(ca.DM(axis))
    return ca.DM.eye(3) + ca.sin(r) * A + (1 - ca.cos(r)) * (A @ A)


def _lagrange_functions(model, point=None):
    """CasADi Functions M(q) (nv, nv) and h(q, v) (nv,) of a fixed-base tree of revolute and
    segment joints, from T = ½ Σ νᵀ I ν and V of gravity on the pose map (ν_i = (Rᵀ ṗ, vee(Rᵀ Ṙ)));
    with ``point`` = (body index, s (3,)), also (J(q) (3, nv), J̇(q, q̇) q̇ (3,)) of that body
    point's world position p(q) = p_i + R_i s (J = ∂p/∂q, J̇ q̇ = ∂(J q̇)/∂q q̇)."""
    assert model.base == "fixed"
    q = ca.SX.sym("q", model.nq)
    qd = ca.SX.sym("qd", model.nv)
    qs, nvs = model.arrays["joint_q_start"], model.arrays["joint_nv"]
    segs = {s.body: s for s in model.segments}
    R, p = [ca.DM.eye(3)], [ca.DM.zeros(3)]
    for i in range(1, model.nbodies):
        r = q[qs[i]:qs[i] + nvs[i]]
        if i in segs:
            s = segs[i]
            Rj, pj = _segment_pose(s.length * (ca.DM(s.reference_strain) + ca.DM(s.basis) @ r))
        elif model.joint_types[i] == ld.model.joints.REVOLUTE:
            Rj, pj = _axis_rotation(model.axes[i], r[0]), ca.DM.zeros(3)
        else:
            raise AssertionError("kind not in these trees")
        par = int(model.parents[i])
        Rp, pp = ca.DM(model.placement_rotations[i]), ca.DM(model.placement_translations[i])
        R.append(R[par] @ Rp @ Rj)
        p.append(p[par] + R[par] @ (pp + Rp @ pj))
    T, V = 0, 0
    g = ca.DM(model.gravity)
    for i in range(model.nbodies):
        Om = R[i].T @ ca.jtimes(R[i], q, qd)
        nu = ca.vertcat(R[i].T @ ca.jtimes(p[i], q, qd), ca.vertcat(Om[2, 1], Om[0, 2], Om[1, 0]))
        T = T + 0.5 * ca.dot(nu, ca.DM(_spatial_inertia(model.masses[i], model.coms[i], model.inertias[i])) @ nu)
        V = V - model.masses[i] * ca.dot(g, p[i] + R[i] @ ca.DM(model.coms[i]))
    dT = ca.gradient(T, qd)
    M = ca.jacobian(dT, qd)
    h = ca.jacobian(dT, q) @ qd - ca.gradient(T, q) + ca.gradient(V, q)
    functions = (ca.Function("M", [q], [M]), ca.Function("h", [q, qd], [h]))
    if point is None:
        return functions
    i, s = point
    J = ca.jacobian(p[i] + R[i] @ ca.DM(s), q)
    return functions + (ca.Function("J", [q], [J]), ca.Function("Jdv", [q, qd], [ca.jtimes(J @ qd, q, qd)]))


def _start(model, seed=4, spread=0.3):
    rng = np.random.default_rng(seed)
    q0 = model.neutral()
    q0[model.nq_base:] = rng.uniform(-spread, spread, model.nq - model.nq_base)
    return q0, rng.normal(scale=0.5, size=model.nv)


def test_passive_rollout_follows_lagranges_equations_at_order_four():
    """A fixed-base tree of segments (k = 2, 6, 2) and a revolute joint, with gravity, springs
    about a rest shape and dampers: the rk4 rollout against DOP853 on the oracle's
    M(q) q̈ = τ − h(q, q̇), τ = −k (q − r₀) − c q̇, and its error order between dt and dt / 2."""
    model = _bent_tree()
    q0, v0 = _start(model)
    k = np.linspace(1.0, 3.0, model.nv)
    c = np.linspace(0.05, 0.01, model.nv)
    r0 = 0.1 * np.cos(np.arange(model.nv))
    M, h = _lagrange_functions(model)
    n = model.nv

    def rhs(_, y):
        q, v = y[:n], y[n:]
        tau = -k * (q - r0) - c * v
        return np.concatenate([v, np.linalg.solve(np.array(M(q)), tau - np.array(h(q, v)).ravel())])

    ref = solve_ivp(rhs, (0.0, DURATION), np.concatenate([q0, v0]), method="DOP853", rtol=REFERENCE_RTOL,
                    atol=REFERENCE_ATOL, t_eval=[DURATION])
    assert ref.success
    y_ref = ref.y[:, -1]
    errors = []
    for dt in (2 * ORACLE_DT, ORACLE_DT):
        traj = ld.simulate(model, q0, v0, duration=DURATION, dt=dt, stiffness=k, damping=c, rest=r0)
        errors.append(np.abs(np.concatenate([traj.q[-1], traj.v[-1]]) - y_ref).max())
    scale = np.abs(y_ref).max()
    assert errors[1] <= TRAJECTORY_TOL * scale, errors
    assert np.log2(errors[0] / errors[1]) >= MIN_ORDER, errors


@pytest.mark.parametrize("integrator", ["rk4", "adaptive"])
def test_energy_balance_with_springs_dampers_and_gravity(integrator):
    """E(t) − E(0) = W_joints(t) + W_external(t) on the fixed and free trees with segments
    (the springs' and dampers' work is joint work)."""
    for model in (_bent_tree(), free_tree()):
        q0, v0 = _start(model, seed=2)
        traj = ld.simulate(model, q0, v0, duration=DURATION, dt=DT, stiffness=2.0, damping=0.02,
                           integrator=integrator)
        E = traj.kinetic_energy + traj.potential_energy
        drift = E - E[0] - traj.joint_work - traj.external_work
        assert np.abs(E - E[0]).max() > 0.05, "the case exchanges no energy"
        assert np.abs(drift).max() <= ENERGY_TOL * np.abs(E - E[0]).max(), (model.name, np.abs(drift).max())


def test_drag_on_segment_bodies_balances_the_energy_and_matches_its_python_form():
    """A viscous drag on the free tree: BoundForces.at equals the model's Python form on the poses
    and body twists (frame_jacobian · v), and the rollout's energy balance holds with the drag's
    (negative) external work."""
    model = free_tree()
    drag = ViscousDrag(0.4, 0.03)
    q0, v0 = _start(model, seed=3)
    H = ld.forward_kinematics(model, q0)
    twists = np.array([ld.frame_jacobian(model, q0, name) @ v0 for name in model.body_names])
    expected = drag.wrenches(model, 0.0, H, twists)
    assert np.abs(expected).max() > 0.01
    got = bind_forces(model, drag).at(q0, v0)
    assert np.abs(got - expected).max() <= STAGE_TOL * np.abs(expected).max()
    traj = ld.simulate(model, q0, v0, duration=DURATION, dt=DT, forces=drag, stiffness=2.0)
    E = traj.kinetic_energy + traj.potential_energy
    assert traj.external_work[-1] < -0.01 * np.abs(E - E[0]).max(), "the drag does no work"
    drift = E - E[0] - traj.joint_work - traj.external_work
    assert np.abs(drift).max() <= ENERGY_TOL * np.abs(E - E[0]).max()


def test_imposed_segments_record_the_oracles_torques():
    """Every joint (a revolute and two one-strain segments) follows a sinusoid: the recorded
    torques are the oracle's M(q) q̈ + h(q, q̇) at the recorded states, q̈ the gait's."""
    model = _one_coordinate_tree()
    gait = ld.gaits.sinusoid([0.4, 0.6, 0.2], [1.5, 2.0, 3.0], [0.0, 0.5, 1.0], joint_names=model.joint_names)
    traj = ld.simulate(model, model.neutral(), np.zeros(model.nv), duration=DURATION, dt=0.01, gait=gait)
    M, h = _lagrange_functions(model)
    for i in range(0, traj.t.shape[0], 7):
        q, v = traj.q[i], traj.v[i]
        r, rd, rdd = gait.evaluate(traj.t[i])
        np.testing.assert_array_equal(q, r)
        np.testing.assert_array_equal(v, rd)
        tau = np.array(M(q)) @ rdd + np.array(h(q, v)).ravel()
        assert np.abs(traj.tau[i] - tau).max() <= INVERSE_TOL * np.abs(tau).max()


def _free_tree_in_void():
    """free_tree's bodies without gravity (its momentum is then conserved)."""
    model = free_tree()
    b = ld.ModelBuilder("segments_void", base="free", gravity=(0.0, 0.0, 0.0))
    b.add_base("hub", mass=float(model.masses[0]), com=model.coms[0], inertia=model.inertias[0])
    segs = {s.body: s for s in model.segments}
    for i in range(1, model.nbodies):
        kw = dict(parent=model.body_names[int(model.parents[i])], xyz=model.placement_translations[i],
                  mass=float(model.masses[i]), com=model.coms[i], inertia=model.inertias[i])
        R = model.placement_rotations[i]
        kw["rpy"] = _rpy(R)
        if i in segs:
            s = segs[i]
            kw.update(joint="cosserat_segment", length=s.length, strains=s.basis, reference_strain=s.reference_strain)
        else:
            kw.update(joint="revolute", axis=model.axes[i])
        b.add_body(model.body_names[i], **kw)
    return b.build()


def _rpy(R):
    """(roll, pitch, yaw) of R = Rz(yaw) Ry(pitch) Rx(roll) (URDF's convention), |pitch| < π/2."""
    return (float(np.arctan2(R[2, 1], R[2, 2])), float(-np.arcsin(R[2, 0])), float(np.arctan2(R[1, 0], R[0, 0])))


def _world_momentum(model, q, v):
    """The oracle's momentum M_b· v (base frame, at the base origin), in the world at its origin."""
    M, _ = euler_lagrange(model, q)
    mu = M[:6] @ v
    R0 = ld.forward_kinematics(model, q)[0][:3, :3]
    lin = R0 @ mu[:3]
    return np.concatenate([lin, R0 @ mu[3:] + np.cross(q[:3], lin)])


def test_free_base_with_passive_segments_conserves_the_oracles_momentum():
    """A free hub with segments in void, springs on its joints: the oracle's momentum M_b· v,
    in the world, is constant along the rollout (no external force)."""
    model = _free_tree_in_void()
    q0, v0 = _start(model, seed=6)
    traj = ld.simulate(model, q0, v0, duration=DURATION, dt=DT, stiffness=3.0)
    h0 = _world_momentum(model, traj.q[0], traj.v[0])
    assert np.abs(h0).max() > 0.1
    for i in (100, 200, traj.t.shape[0] - 1):
        assert np.abs(_world_momentum(model, traj.q[i], traj.v[i]) - h0).max() <= MOMENTUM_TOL * np.abs(h0).max()


def test_free_base_follows_its_imposed_segment():
    """The free tree's one-strain segment s1 and its revolute joint follow a gait, the other
    segments passive: the recorded base acceleration satisfies the oracle's base rows
    M_b· v̇ + h_b = 0 with the recorded v̇ (base acceleration, imposed q̈, passive q̈ unknown:
    checked through the full equations of the passive rows too, M v̇ + h = (0, τ))."""
    model = free_tree()
    names = ("s1", "elbow")
    gait = ld.gaits.sinusoid([0.5, 0.8], [2.0, 1.0], joint_names=names)
    traj = ld.simulate(model, model.neutral(), np.zeros(model.nv), duration=DURATION, dt=DT, gait=gait)
    imposed_v = [model.joint_v_index(n) for n in names]
    for i in (50, 150, traj.t.shape[0] - 1):
        q, v = traj.q[i], traj.v[i]
        M, h = euler_lagrange(model, q)
        # v̇ of the passive joints from the rollout's next derivative: solve the oracle for the
        # unknowns instead, given η̇ recorded and q̈ imposed: the base rows then hold exactly
        _, _, rdd = gait.evaluate(traj.t[i])
        passive = [j for j in range(6, model.nv) if j not in imposed_v]
        known = np.zeros(model.nv)
        known[:6] = traj.base_acc[i]
        known[imposed_v] = rdd
        hv = h(v)
        # the passive joints' rows: M_pp q̈_p = −h_p − M_p,known known (τ_p = 0: no spring)
        qdd_p = np.linalg.solve(M[np.ix_(passive, passive)], -hv[passive] - M[passive] @ known)
        a = known.copy()
        a[passive] = qdd_p
        base = M[:6] @ a + hv[:6]
        assert np.abs(base).max() <= INVERSE_TOL * (np.abs(M[:6] @ a).max() + np.abs(hv[:6]).max())
        tau = M[imposed_v] @ a + hv[imposed_v]
        assert np.abs(traj.tau[i, np.array(imposed_v) - 6] - tau).max() <= INVERSE_TOL * np.abs(tau).max()


@pytest.mark.parametrize("integrator", ["rk4", "adaptive"])
def test_segment_rollout_steps_allocate_nothing(integrator):
    """The state table is rewritten at every stage on the Work's scratch: 2N steps allocate as
    many arrays as N."""
    model = free_tree()
    q0, v0 = _start(model)

    def run(duration):
        return lambda: ld.simulate(model, q0, v0, duration=duration, dt=DT, integrator=integrator,
                                   stiffness=1.0, damping=0.01)

    run(0.01)()
    short, long = allocations(run(0.05)), allocations(run(0.10))
    assert long == short, f"{(long - short) / 50:g} allocations per step"


def test_python_torque_callable_runs_the_same_stages():
    """The slow path (a Python τ(t, q, v)) gives the compiled path's trajectory for the same
    constant torque (one loop, one stage: rounding of the same operations)."""
    model = _bent_tree()
    q0, v0 = _start(model)
    tau = 0.1 * np.arange(model.nv)
    fast = ld.simulate(model, q0, v0, duration=0.05, dt=DT, tau=tau, stiffness=1.0)
    slow = ld.simulate(model, q0, v0, duration=0.05, dt=DT, tau=lambda t, q, v: tau, stiffness=1.0)
    assert np.abs(fast.q - slow.q).max() <= STAGE_TOL * np.abs(fast.q).max()
    assert np.abs(fast.v - slow.v).max() <= STAGE_TOL * np.abs(fast.v).max()


def test_engine_stages_on_a_segment_model():
    """engine.kinematics then engine.articulated (all passive) equal aba, and the body twists
    equal the body Jacobians times v, on the free tree at random states."""
    model = free_tree()
    rng = np.random.default_rng(9)
    data = ld.Data(model)
    for _ in range(3):
        q = model.random_configuration(rng)
        q[model.nq_base:] = rng.uniform(-1.0, 1.0, model.nq - model.nq_base)
        v, tau = rng.normal(size=model.nv), rng.normal(size=model.nv)
        data.q[:], data.v[:], data.tau_in[:] = q, v, tau
        ld.engine.kinematics(model, data)
        for i, name in enumerate(model.body_names):
            twist = ld.frame_jacobian(model, q, name) @ v
            assert np.abs(data.B_v_B[i] - twist).max() <= STAGE_TOL * max(1.0, np.abs(twist).max())
        ld.engine.articulated(model, data, use_fext=False)
        a = ld.aba(model, q, v, tau)
        assert np.abs(data.qdd - a).max() <= STAGE_TOL * np.abs(a).max()


def test_a_gait_on_a_segment_of_two_strains_is_refused_naming_it():
    """A gait output drives one coordinate: a segment of two strains cannot follow one."""
    model = free_tree()
    q, v = model.neutral(), np.zeros(model.nv)
    with pytest.raises(ValueError, match="imposed: joint 's2' of model 'segments_free' has 2 coordinates"):
        ld.simulate(model, q, v, duration=0.01, dt=0.01, gait=ld.gaits.constant([0.1], joint_names=("s2",)))


def test_constraint_rows_on_segments_against_the_pose_map():
    """constraint_jacobian's J_c and J̇_c v of an anchored point on the k = 6 segment's body, and
    constrained_dynamics' v̇ and λ, against the oracle's ∂p/∂q, ∂(J q̇)/∂q q̇ and its KKT solve."""
    model = _bent_tree()
    body, s = model.body_names.index("full"), np.array([0.05, 0.02, -0.01])
    M, h, J, Jdv = _lagrange_functions(model, (body, s))
    anchor = ld.constraints.Anchor("full", s)
    for seed in range(3):
        q, v = _start(model, seed=seed, spread=1.0)
        tau = np.linspace(-1.0, 1.0, model.nv)
        Jc, bias = ld.constraint_jacobian(model, anchor, q, v)
        J_el, b_el = np.array(J(q)), np.array(Jdv(q, v)).ravel()
        assert np.abs(Jc - J_el).max() <= INVERSE_TOL * np.abs(J_el).max()
        assert np.abs(bias - b_el).max() <= INVERSE_TOL * np.abs(b_el).max()
        kkt = np.block([[np.array(M(q)), -J_el.T], [J_el, np.zeros((3, 3))]])
        x = np.linalg.solve(kkt, np.concatenate([tau - np.array(h(q, v)).ravel(), -b_el]))
        out = ld.constrained_dynamics(model, anchor, q, v, tau)
        assert np.abs(out.vdot - x[:model.nv]).max() <= KKT_TOL * np.abs(x[:model.nv]).max()
        assert np.abs(out.lam - x[model.nv:]).max() <= KKT_TOL * np.abs(x[model.nv:]).max()


@pytest.mark.parametrize("projection", [False, True])
def test_anchored_segment_follows_the_constrained_lagrange_equations(projection):
    """The bent tree with a point of its k = 6 segment's body anchored where it starts (3 rows):
    the rk4 rollout against DOP853 on the oracle's index-1 equations [[M, −Jᵀ], [J, 0]] (q̈, λ) =
    (τ − h, −J̇ q̇), J of the point written from the pose map; the anchor's drift, and the energy
    (the constraint force does no work)."""
    model = _bent_tree()
    body, s = model.body_names.index("full"), np.array([0.05, 0.02, -0.01])
    M, h, J, Jdv = _lagrange_functions(model, (body, s))
    q0, v0 = _start(model, seed=8)
    # v0 in the oracle's null space of J(q0)
    J0 = np.array(J(q0))
    v0 = v0 - np.linalg.pinv(J0) @ (J0 @ v0)
    H = ld.forward_kinematics(model, q0)[body]
    anchor = ld.constraints.Anchor("full", s, world=H[:3, :3] @ s + H[:3, 3])
    k, n = 1.5, model.nv

    def rhs(_, y):
        q, v = y[:n], y[n:]
        Jq = np.array(J(q))
        kkt = np.block([[np.array(M(q)), -Jq.T], [Jq, np.zeros((3, 3))]])
        b = np.concatenate([-k * q - np.array(h(q, v)).ravel(), -np.array(Jdv(q, v)).ravel()])
        return np.concatenate([v, np.linalg.solve(kkt, b)[:n]])

    ref = solve_ivp(rhs, (0.0, DURATION), np.concatenate([q0, v0]), method="DOP853", rtol=REFERENCE_RTOL,
                    atol=REFERENCE_ATOL, t_eval=[DURATION])
    assert ref.success
    traj = ld.simulate(model, q0, v0, duration=DURATION, dt=ORACLE_DT, stiffness=k, constraints=anchor,
                       projection=projection)
    y = np.concatenate([traj.q[-1], traj.v[-1]])
    assert np.abs(y - ref.y[:, -1]).max() <= TRAJECTORY_TOL * np.abs(ref.y[:, -1]).max()
    drift = max(np.abs(ld.constraint_residual(model, anchor, q).phi).max() for q in traj.q[::100])
    assert drift <= (PROJECTED_DRIFT_TOL if projection else FREE_DRIFT_TOL)
    E = traj.kinetic_energy + traj.potential_energy
    assert np.abs(E - E[0] - traj.joint_work - traj.external_work).max() <= ENERGY_TOL * np.abs(E - E[0]).max()
