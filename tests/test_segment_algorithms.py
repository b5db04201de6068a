"""locomotion_dynamics, the connections and the batched algorithms on trees with Cosserat segment
joints (:mod:`locodyn.model.joints.cosserat_segment`, through the state table,
:mod:`locodyn.model.state_table`).

Oracles, each independent of the kernels (``tests/segment_models.py``):

* **Euler–Lagrange from the pose map alone** (CasADi): M and h of (η, ṙ). With the joint
  accelerations imposed, the base acceleration solves M_bb η̇ = −h_b − M_bj q̈_j and the torques
  are τ_j = M_jb η̇ + M_jj q̈_j + h_j; with some joints passive, the unknown rates U (base and
  passive joints) solve M_UU v̇_U = τ_U − h_U − M_UK q̈_K. The locked inertia and the coupling are
  M_bb, M_bj at the base identity, and the mechanical connection 𝒜 = M_bb⁻¹ M_bj (η = −𝒜 ṙ);
* **the body twists and poses of the pose map** (CasADi ``jtimes``): the momentum μ = Σ
  Ad_{g_0i}⁻ᵀ I_i ν_i in the base frame, which must equal 𝕄 η + m ṙ and vanish at η = −𝒜 ṙ; the
  world momentum, conserved in void along the motion locomotion_dynamics computes; and the
  locked damping Σ J_iᵀ C_i J_i of a viscous drag from those Jacobians;
* the batched forms (q of shape (B, nq)) give each state's one-state result bit for bit, and
  match the oracle at each state;
* the scallop theorem: a reciprocal shape loop gives no net motion (``geometric_phase``).
"""

from __future__ import annotations

import numpy as np
import pytest

import locodyn as ld
from locodyn.algorithms.viscous import locked_damping

pytest.importorskip("casadi")  # the Euler–Lagrange oracle (segment_models)
from segment_models import _spatial_inertia, body_jacobians_and_poses, euler_lagrange, fixed_tree, free_tree  # noqa: E402

#: the kernels against the Euler–Lagrange oracle (float64 both; relative to the largest entry;
#: observed ≤ 5.5e-14 on τ, 1.7e-16 on 𝕄 and m)
EL_TOL = 1e-12
#: a solve against the oracle's (relative; cond(M_bb) ≤ 31 here; observed ≤ 2.3e-14)
SOLVE_TOL = 1e-12
#: momentum from 𝕄 η + m ṙ against the bodies' twists (relative to Σ |I_i ν_i|; observed ≤ 4e-16)
MOMENTUM_TOL = 1e-13
#: d/dt of the world momentum in void by central differences of step MOMENTUM_STEP (truncation
#: O(δ²): observed ≤ 2.9e-8 of the rate with the base's acceleration left out)
MOMENTUM_RATE_TOL = 1e-6
MOMENTUM_STEP = 1e-4
#: net base displacement (m, rad) of a reciprocal shape loop (zero by the scallop theorem;
#: observed 1.1e-13 with 200 RKMK4 steps)
SCALLOP_TOL = 1e-11
#: random states per model; the batch size
STATES = 2
BATCH = 4


@pytest.fixture(scope="module", params=["fixed", "free"])
def model(request):
    return fixed_tree() if request.param == "fixed" else free_tree()


@pytest.fixture(scope="module")
def free():
    return free_tree()


def _state(model, rng):
    q = model.random_configuration(rng)
    q[model.nq_base:] = rng.uniform(-1.0, 1.0, model.nq - model.nq_base)
    return q, rng.normal(size=model.nv), rng.normal(size=model.nv)


def _rates(model, names):
    """The v indices of the joints ``names``."""
    out = []
    for name in names:
        i = model.joint_names.index(name) + 1
        out += list(range(model.idx_v[i], model.idx_v[i] + model.arrays["joint_nv"][i]))
    return out


def _hybrid_oracle(model, q, v, qdd, tau_passive, passive):
    """(v̇ (nv,), τ (nv,)) of the hybrid problem from the oracle's M and h: the base and the
    ``passive`` joints' rates U unknown, with τ_U given (zero on the base), the others' q̈ given."""
    M, h_of = euler_lagrange(model, q)
    h = h_of(v)
    U = list(range(model.nv_base)) + _rates(model, passive)
    K = [j for j in range(model.nv) if j not in U]
    a = qdd.copy()
    tau_U = tau_passive[U]
    # M_UU v̇_U = τ_U − h_U − M_UK q̈_K
    a[U] = np.linalg.solve(M[np.ix_(U, U)], tau_U - h[U] - M[np.ix_(U, K)] @ qdd[K])
    # τ = M v̇ + h
    return a, M @ a + h, M


@pytest.mark.parametrize("passive", [(), "segment"])
def test_locomotion_dynamics_against_euler_lagrange(model, passive):
    """locomotion_dynamics' η̇ and τ against M_bb η̇ = −h_b − M_bj q̈_j, τ_j = M_jb η̇ + M_jj q̈_j +
    h_j of the oracle (fixed base: τ = M q̈ + h); with a passive segment (and its given torque),
    the hybrid solve of the oracle's M and h."""
    rng = np.random.default_rng(17)
    names = () if passive == () else (("bend",) if model.base == "fixed" else ("s2",))
    nvb = model.nv_base
    for _ in range(STATES):
        q, v, qdd = _state(model, rng)
        qdd[:nvb] = 0.0
        tau_given = np.zeros(model.nv)
        tau_given[_rates(model, names)] = rng.normal(size=len(_rates(model, names)))
        a_el, tau_el, M = _hybrid_oracle(model, q, v, qdd, tau_given, names)
        res = ld.locomotion_dynamics(model, q, v, qdd[nvb:], passive=names, passive_tau=tau_given[nvb:])
        assert res.base_acc.shape == (nvb,)
        scale_a = np.abs(a_el).max()
        assert np.abs(res.acceleration - a_el).max() <= SOLVE_TOL * scale_a
        K = [j for j in range(nvb, model.nv) if j not in _rates(model, names)]
        assert np.array_equal(res.acceleration[K], qdd[K])
        scale_tau = np.abs(M @ a_el).max() + np.abs(tau_el).max()
        assert np.abs(res.tau - tau_el[nvb:]).max() <= EL_TOL * scale_tau
        # the passive joints' torques are the given ones
        assert np.array_equal(res.tau[np.array(_rates(model, names), dtype=int) - nvb], tau_given[_rates(model, names)])


def test_locomotion_dynamics_data_form_is_bit_identical(model):
    """locomotion_dynamics(data=Data(model)) = the allocating form, bit for bit, state after state
    (the Data's state table rewritten each call)."""
    rng = np.random.default_rng(4)
    data = ld.Data(model)
    nvb = model.nv_base
    for _ in range(STATES):
        q, v, qdd = _state(model, rng)
        fext = rng.normal(size=(model.nbodies, 6))
        ref = ld.locomotion_dynamics(model, q, v, qdd[nvb:], fext=fext)
        got = ld.locomotion_dynamics(model, q, v, qdd[nvb:], fext=fext, data=data)
        for field in ("acceleration", "tau", "wrenches"):
            assert np.array_equal(getattr(got, field), getattr(ref, field))


def _momentum_in_base(model, q, v):
    """μ (6,) = Σ Ad_{g_0i}⁻ᵀ I_i ν_i: the momentum of every body, in the base frame at its
    origin, from the oracle's twists ν_i = J_i v and poses g_0i = g_0⁻¹ g_i."""
    J, H = body_jacobians_and_poses(model, q)
    H0_inv = np.linalg.inv(H[0])
    mu = np.zeros(6)
    size = 0.0
    for i in range(model.nbodies):
        f = _spatial_inertia(model.masses[i], model.coms[i], model.inertias[i]) @ (J[i] @ v)
        G = H0_inv @ H[i]
        R, p = G[:3, :3], G[:3, 3]
        # a wrench (F, N) at body i's origin, in its frame → (R F, R N + p × R F) in the base frame
        F = R @ f[:3]
        mu += np.r_[F, R @ f[3:] + np.cross(p, F)]
        size += np.abs(f).sum()
    return mu, size


def _shape(model, r):
    q = model.neutral()
    q[model.nq_base:] = r
    return q


def test_locked_inertia_and_connection_against_euler_lagrange(free):
    """𝕄 = M_bb, m = M_bj of the oracle at the base identity; 𝒜 = M_bb⁻¹ M_bj; a batch of shapes
    gives each shape's value bit for bit."""
    rng = np.random.default_rng(21)
    nj = free.nq - free.nq_base
    R = rng.uniform(-1.0, 1.0, (BATCH, nj))
    ML, mc = ld.locked_inertia(free, R)
    A = ld.mechanical_connection(free, R)
    for k in range(STATES):
        M, _ = euler_lagrange(free, _shape(free, R[k]))
        scale = np.abs(M).max()
        ML_k, mc_k = ld.locked_inertia(free, R[k])
        assert np.abs(ML_k - M[:6, :6]).max() <= EL_TOL * scale
        assert np.abs(mc_k - M[:6, 6:]).max() <= EL_TOL * scale
        A_el = np.linalg.solve(M[:6, :6], M[:6, 6:])
        A_k = ld.mechanical_connection(free, R[k])
        assert np.abs(A_k - A_el).max() <= SOLVE_TOL * np.abs(A_el).max()
        assert np.array_equal(ML[k], ML_k) and np.array_equal(mc[k], mc_k) and np.array_equal(A[k], A_k)


def test_momentum_is_locked_inertia_times_twist_plus_coupling(free):
    """μ = 𝕄 η + m ṙ equals the momentum summed from the bodies' twists (the oracle's); at
    η = −𝒜 ṙ it vanishes."""
    rng = np.random.default_rng(8)
    for _ in range(STATES):
        q, v, _ = _state(free, rng)
        q = _shape(free, q[7:])
        ML, mc = ld.locked_inertia(free, q[7:])
        mu, size = _momentum_in_base(free, q, v)
        assert np.abs(ML @ v[:6] + mc @ v[6:] - mu).max() <= MOMENTUM_TOL * size
        v0 = v.copy()
        v0[:6] = -ld.mechanical_connection(free, q[7:]) @ v[6:]
        mu0, size0 = _momentum_in_base(free, q, v0)
        assert np.abs(mu0).max() <= MOMENTUM_TOL * size0


def _world_momentum(model, q, v):
    """The momentum (6,) of every body in the world frame at its origin, from the oracle."""
    J, H = body_jacobians_and_poses(model, q)
    out = np.zeros(6)
    for i in range(model.nbodies):
        f = _spatial_inertia(model.masses[i], model.coms[i], model.inertias[i]) @ (J[i] @ v)
        R, p = H[i, :3, :3], H[i, :3, 3]
        F = R @ f[:3]
        out += np.r_[F, R @ f[3:] + np.cross(p, F)]
    return out


def test_locomotion_in_void_conserves_the_world_momentum():
    """In void the world momentum is constant: its central difference along the motion of
    locomotion_dynamics (q(t ± δ) = q ⊕ (±δ v + δ²/2 v̇), v(t ± δ) = v ± δ v̇) vanishes, to the
    differences' O(δ²); with the base's acceleration left out it does not (the check can fail)."""
    model = free_tree(gravity=(0.0, 0.0, 0.0))
    rng = np.random.default_rng(12)
    d = MOMENTUM_STEP
    for _ in range(STATES):
        q, v, qdd = _state(model, rng)
        a = ld.locomotion_dynamics(model, q, v, qdd[6:]).acceleration

        def rate(a):
            plus = _world_momentum(model, model.integrate(q, v + 0.5 * d * a, d), v + d * a)
            minus = _world_momentum(model, model.integrate(q, -v + 0.5 * d * a, d), v - d * a)
            return (plus - minus) / (2 * d)

        a_wrong = a.copy()
        a_wrong[:6] = 0.0
        wrong = np.abs(rate(a_wrong)).max()
        assert wrong > 1e-2
        assert np.abs(rate(a)).max() <= MOMENTUM_RATE_TOL * wrong


def test_viscous_connection_against_the_oracles_jacobians(free):
    """locked_damping = the base rows of Σ J_iᵀ C_i J_i with the oracle's body Jacobians (base at
    the identity), viscous_connection = 𝕂⁻¹ 𝔹; a batch of shapes bit for bit each shape's."""
    drag = ld.forces.ViscousDrag(linear=0.8, angular=0.05)
    C = drag.damping_matrices(free)
    rng = np.random.default_rng(5)
    R = rng.uniform(-1.0, 1.0, (STATES, free.nq - free.nq_base))
    K_b, B_b = locked_damping(free, R, drag)
    A_b = ld.viscous_connection(free, R, drag)
    for k in range(STATES):
        J, _ = body_jacobians_and_poses(free, _shape(free, R[k]))
        D = np.einsum("bki,bkl,blj->ij", J, C, J)
        K, B = locked_damping(free, R[k], drag)
        assert np.abs(K - D[:6, :6]).max() <= EL_TOL * np.abs(D).max()
        assert np.abs(B - D[:6, 6:]).max() <= EL_TOL * np.abs(D).max()
        A_el = np.linalg.solve(D[:6, :6], D[:6, 6:])
        A = ld.viscous_connection(free, R[k], drag)
        assert np.abs(A - A_el).max() <= SOLVE_TOL * np.abs(A_el).max()
        assert np.array_equal(K_b[k], K) and np.array_equal(B_b[k], B) and np.array_equal(A_b[k], A)


def _batch(model, rng):
    Q = np.empty((BATCH, model.nq))
    V, A = rng.normal(size=(BATCH, model.nv)), rng.normal(size=(BATCH, model.nv))
    for k in range(BATCH):
        Q[k] = _state(model, rng)[0]
    return Q, V, A, rng.normal(size=(BATCH, model.nbodies, 6))


def test_batches_equal_one_call_per_state(model):
    """Each batched form (q (B, nq)) gives, at each state, the one-state call's result bit for bit:
    rnea (with fext), crba, aba, nonlinear_effects, generalized_gravity, forward_kinematics,
    frame_pose, frame_jacobian (three references), center_of_mass, centroidal_momentum(_matrix),
    kinetic and potential energy, locomotion_dynamics (fext, a passive segment), and the batched
    Data forms of rnea, crba, aba."""
    rng = np.random.default_rng(30)
    Q, V, A, F = _batch(model, rng)
    nvb = model.nv_base
    passive = ("bend",) if model.base == "fixed" else ("s2",)
    tau = ld.rnea(model, Q, V, A, fext=F)
    data = ld.Data(model, batch=BATCH)
    batched = {
        "rnea": tau,
        "crba": ld.crba(model, Q),
        "aba": ld.aba(model, Q, V, tau, fext=F),
        "nle": ld.nonlinear_effects(model, Q, V),
        "gravity": ld.generalized_gravity(model, Q),
        "fk": ld.forward_kinematics(model, Q),
        "pose": ld.frame_pose(model, Q, model.body_names[-1]),
        "com": ld.center_of_mass(model, Q),
        "h": ld.centroidal_momentum(model, Q, V),
        "AG": ld.centroidal_momentum_matrix(model, Q, V)[1],
        "T": ld.kinetic_energy(model, Q, V),
        "U": ld.potential_energy(model, Q),
        "data_rnea": ld.rnea(model, Q, V, A, fext=F, data=data).copy(),
        "data_crba": ld.crba(model, Q, data=data).copy(),
        "data_aba": ld.aba(model, Q, V, tau, fext=F, data=data).copy(),
    }
    for ref in ("body", "world", "world_aligned"):
        batched[f"J_{ref}"] = ld.frame_jacobian(model, Q, model.body_names[2], ref)
    loco = ld.locomotion_dynamics(model, Q, V, A[:, nvb:], fext=F, passive=passive, passive_tau=A[:, nvb:])
    for k in range(BATCH):
        q, v, a, f = Q[k], V[k], A[k], F[k]
        one = {
            "rnea": ld.rnea(model, q, v, a, fext=f),
            "crba": ld.crba(model, q),
            "aba": ld.aba(model, q, v, tau[k], fext=f),
            "nle": ld.nonlinear_effects(model, q, v),
            "gravity": ld.generalized_gravity(model, q),
            "fk": ld.forward_kinematics(model, q),
            "pose": ld.frame_pose(model, q, model.body_names[-1]),
            "com": ld.center_of_mass(model, q),
            "h": ld.centroidal_momentum(model, q, v),
            "AG": ld.centroidal_momentum_matrix(model, q, v)[1],
            "T": ld.kinetic_energy(model, q, v),
            "U": ld.potential_energy(model, q),
        }
        one["data_rnea"], one["data_crba"], one["data_aba"] = one["rnea"], one["crba"], one["aba"]
        for ref in ("body", "world", "world_aligned"):
            one[f"J_{ref}"] = ld.frame_jacobian(model, q, model.body_names[2], ref)
        for name, value in one.items():
            assert np.array_equal(batched[name][k], value), name
        res = ld.locomotion_dynamics(model, q, v, a[nvb:], fext=f, passive=passive, passive_tau=a[nvb:])
        for field in ("acceleration", "tau", "wrenches"):
            assert np.array_equal(getattr(loco, field)[k], getattr(res, field)), field


def test_batches_against_euler_lagrange(model):
    """The batched crba, rnea and locomotion_dynamics against the oracle at each state."""
    rng = np.random.default_rng(31)
    Q, V, A, _ = _batch(model, rng)
    nvb = model.nv_base
    M_b, tau_b = ld.crba(model, Q), ld.rnea(model, Q, V, A)
    loco = ld.locomotion_dynamics(model, Q, V, A[:, nvb:])
    for k in range(STATES):
        M, h_of = euler_lagrange(model, Q[k])
        h = h_of(V[k])
        assert np.abs(M_b[k] - M).max() <= EL_TOL * np.abs(M).max()
        scale = np.abs(M @ A[k]).max() + np.abs(h).max()
        assert np.abs(tau_b[k] - (M @ A[k] + h)).max() <= EL_TOL * scale
        a = A[k].copy()
        if nvb:
            a[:6] = np.linalg.solve(M[:6, :6], -h[:6] - M[:6, 6:] @ A[k, 6:])
        assert np.abs(loco.acceleration[k] - a).max() <= SOLVE_TOL * np.abs(a).max()
        assert np.abs(loco.tau[k] - (M @ a + h)[nvb:]).max() <= EL_TOL * scale


def test_batch_errors_name_the_argument_and_the_state():
    """A batch with a segment model: a v of another batch size is refused naming v and the shapes;
    a batched Data of another size likewise; a singular state is named by its index."""
    m = fixed_tree()
    Q = np.zeros((3, m.nq))
    with pytest.raises(ValueError, match=r"v: expected shape \(3, 11\), a batch like q .* found \(2, 11\)"):
        ld.rnea(m, Q, np.zeros((2, m.nv)), np.zeros((3, m.nv)))
    with pytest.raises(ValueError, match=r"q: expected shape \(2, 11\), a batch like q .* found \(3, 11\)"):
        ld.crba(m, Q, data=ld.Data(m, batch=2))
    b = ld.ModelBuilder("empty", base="fixed", gravity=(0.0, 0.0, -9.81))
    b.add_base("start", mass=0.0)
    b.add_body("tip", parent="start", joint="cosserat_segment", length=0.5, strains=("bend_y", "bend_z"),
               mass=0.0)
    with pytest.warns(ld.ModelWarning, match="no mass"):
        empty = b.build()
    with pytest.raises(ld.SingularModelError, match="at state 0 of the batch: joint 'tip'"):
        ld.aba(empty, np.array([[0.3, -0.2], [0.1, 0.0]]), np.zeros((2, 2)), np.zeros((2, 2)))


def test_geometric_phase_scallop_theorem_on_segments(free):
    """geometric_phase on a segment tree (its mechanical connection, batched over the RKMK4 nodes):
    a reciprocal loop of one segment strain retraces itself, so the base returns (scallop theorem,
    to the integration's rounding); a loop of two strains of s2 encloses an area and moves it."""
    nj = free.nq - free.nq_base
    r0 = np.linspace(-0.3, 0.4, nj)
    j1, j2 = free.idx_q[free.joint_names.index("s2") + 1] - free.nq_base + np.array([0, 1])

    def reciprocal(s):
        r = r0.copy()
        r[j1] += 0.5 * np.sin(2 * np.pi * s)
        return r

    def loop(s):
        r = reciprocal(s)
        r[j2] += 0.5 * np.cos(2 * np.pi * s) - 0.5
        return r

    still = ld.geometric_phase(free, reciprocal, steps=200).twist
    moved = ld.geometric_phase(free, loop, steps=200).twist
    assert np.abs(still).max() <= SCALLOP_TOL
    assert np.abs(moved).max() > 1e-3
