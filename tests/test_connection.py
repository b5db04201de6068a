"""The locked inertia, the mechanical connection and the geometric phase (free-floating, in void).

Oracles, each independent of the code under test:

* the CRBA (Featherstone's column recursion, a different traversal): 𝕄 and m are the base blocks
  of M(q) at any base pose, and 𝒜 = 𝕄⁻¹ m by a LAPACK solve;
* the physical invariant: at η = −𝒜 ṙ the momentum is zero (the RNEA's base rows of M v, and the
  centroidal momentum);
* the dynamics: an RK4 integration, written here, of the locomotion dynamics (Boyer & Khalil's
  algorithm, another code path) with an imposed gait in zero gravity from zero momentum keeps
  η = −𝒜 ṙ (drift of order 4 in dt) and ends at the pose :func:`geometric_phase` predicts;
* analytic results: for the satellite (axisymmetric rotors, so 𝒜 is constant) the attitude is
  the matrix exponential of −𝒜 Δr when the rotor rates stay proportional, and a four-stroke
  rotor cycle gives a product of four exponentials; the holonomy of the reversed loop is the
  inverse; a small loop's phase is its area × the curvature ∂₁𝒜̃₂ − ∂₂𝒜̃₁ + [𝒜̃₁, 𝒜̃₂] of
  𝒜̃ = −𝒜 (Stokes and the second Magnus term; Hatton & Choset 2011), with 𝒜's derivatives from
  finite differences; a one-dof reciprocal gait gives no net motion (scallop theorem).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

import locodyn as ld
import locodyn.gaits as gaits
from lie_matrices import hat

#: 𝒜 against 𝕄⁻¹ m from the CRBA blocks (relative to max |𝒜|)
CONNECTION_RTOL = 1e-10
#: 𝕄, m against the CRBA blocks (relative to max |M|): the same sums in another order
BLOCK_RTOL = 1e-12
#: zero momentum at η = −𝒜 ṙ (relative to the momentum of ṙ with the base locked)
MOMENTUM_RTOL = 1e-10
#: batch against the loop of single calls
BATCH_RTOL = 1e-14
#: RK4 momentum drift: observed order over two step halvings, and relative drift at the finest step
RK4_MIN_ORDER = 3.6
RK4_DRIFT_RTOL = 1e-7
#: dynamics-integrated pose (RK4, 400 steps a cycle) against geometric_phase (RKMK4, 2000 steps)
PHASE_TOL = 1e-8
#: the reversed loop's phase against the inverse of the forward one (two RKMK4 runs)
REVERSE_TOL = 1e-12
#: callable path (five-point differences) against the same loop as a Gait (exact ṙ), and a
#: slower Gait (RKMK4 error only)
PATH_TOL = 1e-8
#: scallop theorem: net displacement of a one-dof reciprocal gait, RKMK4 / RK4 (400 steps a period)
SCALLOP_KINEMATIC_TOL = 1e-12
SCALLOP_DYNAMIC_TOL = 1e-8
#: the non-vacuity threshold: a reorientation we call non-zero (rad)
NONZERO_ANGLE = 1e-2
#: small-loop curvature: |phase / area − F| ≤ CURVATURE_SLOPE · ε |F| for a loop of radius ε
CURVATURE_SLOPE = 1.0
CURVATURE_FD_STEP = 1e-5

NO_GRAVITY = (0.0, 0.0, 0.0)
CASES = [(b, s, n, seed) for b in ("free", "planar") for s, n, seed in
         (("chain", 8, 20), ("branched", 8, 21), ("chain", 30, 22), ("branched", 30, 23))]


def _ids(cases):
    return [f"{b}-{s}-{n}-s{seed}" for b, s, n, seed in cases]


@pytest.fixture(params=CASES, ids=_ids(CASES))
def model(request, random_model):
    return random_model(*request.param, gravity=NO_GRAVITY).model


def _joints(model, rng):
    return model.random_configuration(rng)[model.nq_base:]


def _bracket(a, b):
    """[a, b] of two se(3) twists (linear, angular), from the matrix commutator."""
    C = hat(a) @ hat(b) - hat(b) @ hat(a)
    return np.array([C[0, 3], C[1, 3], C[2, 3], C[2, 1], C[0, 2], C[1, 0]])


def _state(model, r, eta, rd):
    """q with the base at the identity (the void dynamics of η do not depend on g), and v."""
    q = model.neutral()
    q[model.nq_base:] = r
    return q, np.concatenate([eta, rd])


def integrate_void(model, gait, T, steps, record_drift=False):
    """RK4 on (g, η) of the locomotion dynamics with the joints imposed by ``gait(t) -> (r, ṙ, r̈)``
    (model order), from g = identity and zero momentum η(0) = −𝒜(r(0)) ṙ(0).

    The pose is integrated as a matrix ODE Ġ = G η^ (classical RK4 on the 16 or 9 entries, no Lie
    group machinery). Returns (G(T), max relative drift |η + 𝒜 ṙ| / max |𝒜 ṙ| over the steps).
    """
    nvb = model.nv_base

    def rhs(t, G, eta):
        r, rd, rdd = gait(t)
        q, v = _state(model, r, eta, rd)
        return G @ hat(eta), ld.locomotion_dynamics(model, q, v, rdd).base_acc

    r, rd, _ = gait(0.0)
    eta = -ld.mechanical_connection(model, r) @ rd
    G = np.eye(4 if nvb == 6 else 3)
    h = T / steps
    drift, scale = 0.0, 0.0
    for k in range(steps):
        t = k * h
        dG1, de1 = rhs(t, G, eta)
        dG2, de2 = rhs(t + h / 2, G + h / 2 * dG1, eta + h / 2 * de1)
        dG3, de3 = rhs(t + h / 2, G + h / 2 * dG2, eta + h / 2 * de2)
        dG4, de4 = rhs(t + h, G + h * dG3, eta + h * de3)
        G = G + h / 6 * (dG1 + 2 * dG2 + 2 * dG3 + dG4)
        eta = eta + h / 6 * (de1 + 2 * de2 + 2 * de3 + de4)
        if record_drift:
            r, rd, _ = gait(t + h)
            locked = ld.mechanical_connection(model, r) @ rd
            drift = max(drift, np.max(np.abs(eta + locked)))
            scale = max(scale, np.max(np.abs(locked)))
    return G, (drift / scale if record_drift else None)


def _sinusoid_all(model, rng, amplitude=0.4, frequency=1.0):
    """A closed loop in every joint: random phases, one frequency (period 1 / frequency)."""
    n = model.nv - model.nv_base
    return gaits.sinusoid(amplitude, frequency, rng.uniform(-np.pi, np.pi, n), offset=rng.uniform(-0.3, 0.3, n))


# --- the connection against the CRBA ------------------------------------------------------


def test_connection_is_locked_inertia_solve(model, rng):
    """𝕄, m are the base blocks of the CRBA's M at a random base pose; 𝒜 = 𝕄⁻¹ m."""
    nvb = model.nv_base
    for _ in range(3):
        q = model.random_configuration(rng)
        M = ld.crba(model, q)
        ML, m = ld.locked_inertia(model, q[model.nq_base:])
        scale = np.max(np.abs(M))
        assert ML.shape == (nvb, nvb) and m.shape == (nvb, model.nv - nvb)
        assert np.max(np.abs(ML - M[:nvb, :nvb])) <= BLOCK_RTOL * scale
        assert np.max(np.abs(m - M[:nvb, nvb:])) <= BLOCK_RTOL * scale
        A = ld.mechanical_connection(model, q[model.nq_base:])
        A_ref = np.linalg.solve(M[:nvb, :nvb], M[:nvb, nvb:])
        assert np.max(np.abs(A - A_ref)) <= CONNECTION_RTOL * np.max(np.abs(A_ref))


def test_zero_momentum(random_model, rng):
    """At v = (−𝒜 ṙ, ṙ): the base rows of M v (RNEA with q̈ = v, no velocity, no gravity) vanish,
    and for a free base so does the centroidal momentum (another kernel)."""
    for base in ("free", "planar"):
        model = random_model(base, "branched", 12, 24, gravity=NO_GRAVITY).model
        nvb = model.nv_base
        for _ in range(3):
            q = model.random_configuration(rng)
            rd = rng.normal(size=model.nv - nvb)
            locked = np.concatenate([np.zeros(nvb), rd])
            v = np.concatenate([-ld.mechanical_connection(model, q[model.nq_base:]) @ rd, rd])
            mu = ld.rnea(model, q, np.zeros(model.nv), v)[:nvb]
            mu0 = ld.rnea(model, q, np.zeros(model.nv), locked)[:nvb]
            assert np.max(np.abs(mu)) <= MOMENTUM_RTOL * np.max(np.abs(mu0))
            if base == "free":
                h = ld.centroidal_momentum(model, q, v)
                h0 = ld.centroidal_momentum(model, q, locked)
                assert np.max(np.abs(h)) <= MOMENTUM_RTOL * np.max(np.abs(h0))


def test_batch_equals_loop(random_model, rng):
    for base in ("free", "planar"):
        model = random_model(base, "chain", 8, 25).model
        r = np.stack([_joints(model, rng) for _ in range(5)])
        A = ld.mechanical_connection(model, r)
        ML, m = ld.locked_inertia(model, r)
        for k in range(5):
            np.testing.assert_allclose(A[k], ld.mechanical_connection(model, r[k]), rtol=BATCH_RTOL, atol=0)
            np.testing.assert_allclose(ML[k], ld.locked_inertia(model, r[k])[0], rtol=BATCH_RTOL, atol=0)
            np.testing.assert_allclose(m[k], ld.locked_inertia(model, r[k])[1], rtol=BATCH_RTOL, atol=0)


def test_bad_inputs(random_model):
    fixed = random_model("fixed", "chain", 4, 26).model
    with pytest.raises(ValueError, match="fixed base"):
        ld.mechanical_connection(fixed, np.zeros(fixed.nq))
    cat = ld.load("cat", gravity=NO_GRAVITY)
    with pytest.raises(ValueError, match="r: expected"):
        ld.mechanical_connection(cat, np.zeros(3))
    with pytest.raises(ValueError, match="does not close"):
        ld.geometric_phase(cat, gaits.sinusoid([0.3, 0.3], 1.0), period=0.75)
    with pytest.raises(ValueError, match="every joint"):
        ld.geometric_phase(cat, gaits.sinusoid([0.3], 1.0, joint_names=["bend"]))
    with pytest.raises(ValueError, match="not periodic"):
        ld.geometric_phase(cat, gaits.ramp(gaits.sinusoid([0.3, 0.3], 1.0), 1.0))


# --- momentum conservation along the dynamics ---------------------------------------------


@pytest.mark.parametrize("base", ["free", "planar"])
def test_dynamics_conserve_zero_momentum(random_model, rng, base):
    """Integrating the locomotion dynamics keeps η = −𝒜(r) ṙ; the drift shrinks at order 4."""
    model = random_model(base, "branched", 8, 27, gravity=NO_GRAVITY).model
    gait = _sinusoid_all(model, rng)
    drifts = [integrate_void(model, gait, 1.0, n, record_drift=True)[1] for n in (25, 50, 100)]
    orders = np.log2(np.array(drifts[:-1]) / np.array(drifts[1:]))
    assert np.all(orders >= RK4_MIN_ORDER), (drifts, orders)
    assert drifts[-1] <= RK4_DRIFT_RTOL


# --- satellite with rotors ------------------------------------------------------------------


@pytest.fixture(scope="module")
def satellite():
    return ld.load("satellite", gravity=NO_GRAVITY)


def test_satellite_connection_is_constant(satellite, rng):
    """Axisymmetric rotors spinning about their own axes do not change the mass distribution."""
    A0 = ld.mechanical_connection(satellite, np.zeros(3))
    A = ld.mechanical_connection(satellite, rng.uniform(-10, 10, (6, 3)))
    assert np.max(np.abs(A - A0)) <= CONNECTION_RTOL * np.max(np.abs(A0))


def test_satellite_attitude_is_integral_of_connection(satellite):
    """Rotors turned by r(t) = σ(t) Δr (proportional rates): η = −𝒜 Δr σ̇ keeps one direction, so
    g(T) = exp(−(𝒜 Δr)^), the exponential of the integral of −𝒜 ṙ."""
    dr = np.array([2.0 * np.pi, -np.pi, 1.5 * np.pi])
    gait = gaits.ramp(gaits.constant(dr), 1.0)
    G, _ = integrate_void(satellite, gait, 1.0, 100)
    expected = expm(hat(-ld.mechanical_connection(satellite, np.zeros(3)) @ dr))
    assert np.max(np.abs(G - expected)) <= PHASE_TOL
    angle = np.arccos(np.clip((np.trace(G[:3, :3]) - 1) / 2, -1, 1))
    assert angle >= NONZERO_ANGLE


def _four_stroke(delta):
    """x by +Δ, then y by +Δ, x by −Δ, y by −Δ, each stroke a quintic smoothstep over 1 s."""

    def gait(t):
        r, rd, rdd = np.zeros(3), np.zeros(3), np.zeros(3)
        k = min(int(t), 3)
        x = t - k
        # σ = 10x³ − 15x⁴ + 6x⁵ and its derivatives
        s, ds, dds = x**3 * (10 - 15 * x + 6 * x * x), 30 * x * x * (1 - x) ** 2, 60 * x * (1 - x) * (1 - 2 * x)
        joint, sign = (0, 1, 0, 1)[k], (1, 1, -1, -1)[k]
        r[0] = delta if k in (1, 2) else 0.0
        r[1] = delta if k == 3 else 0.0
        r[joint] += sign * delta * s
        rd[joint] = sign * delta * ds
        rdd[joint] = sign * delta * dds
        return r, rd, rdd

    return gait


def test_satellite_rotor_cycle_reorients(satellite):
    """A closed rotor cycle reorients the hub: g = e^{Δξx} e^{Δξy} e^{−Δξx} e^{−Δξy}, ξ = −𝒜 e_k —
    by the dynamics and by geometric_phase."""
    delta = 4.0 * np.pi
    xi = -ld.mechanical_connection(satellite, np.zeros(3))
    ex, ey = expm(hat(delta * xi[:, 0])), expm(hat(delta * xi[:, 1]))
    expected = ex @ ey @ np.linalg.inv(ex) @ np.linalg.inv(ey)
    stroke = _four_stroke(delta)
    G, _ = integrate_void(satellite, stroke, 4.0, 400)
    phase = ld.geometric_phase(satellite, gaits.from_callable(stroke, 3), period=4.0, steps=2000)
    assert np.max(np.abs(G - expected)) <= PHASE_TOL
    assert np.max(np.abs(phase.displacement - expected)) <= PHASE_TOL
    assert np.linalg.norm(phase.twist[3:]) >= NONZERO_ANGLE**2


# --- falling cat --------------------------------------------------------------------------


@pytest.fixture(scope="module")
def cat():
    return ld.load("cat", gravity=NO_GRAVITY)


AMPLITUDE = 0.6


def _cat_loop(sign=1.0, amplitude=AMPLITUDE, offset=(0.0, 0.0)):
    """bend = a sin(2π t), turn = a cos(2π t) (90° out of phase); sign = −1 runs it backwards."""
    return gaits.sinusoid([sign * amplitude, amplitude], 1.0, [0.0, np.pi / 2], offset=offset)


def test_cat_reorients_as_geometric_phase_predicts(cat):
    loop = _cat_loop()
    G, _ = integrate_void(cat, loop, 1.0, 400)
    phase = ld.geometric_phase(cat, loop)
    assert np.max(np.abs(G - phase.displacement)) <= PHASE_TOL
    assert np.linalg.norm(phase.twist[3:]) >= 10 * NONZERO_ANGLE
    # it is a net rotation, and the twist is its logarithm
    assert np.max(np.abs(expm(hat(phase.twist)) - phase.displacement)) <= REVERSE_TOL


def test_cat_reversed_loop_inverts_phase(cat):
    forward = ld.geometric_phase(cat, _cat_loop(1.0))
    backward = ld.geometric_phase(cat, _cat_loop(-1.0))
    assert np.max(np.abs(forward.displacement @ backward.displacement - np.eye(4))) <= REVERSE_TOL
    assert np.max(np.abs(forward.twist + backward.twist)) <= REVERSE_TOL


def test_cat_path_callable_and_joint_names(cat):
    """The same loop as a callable s ↦ r(s) (finite-difference dr/ds, integrated in s), and as a
    gait twice as slow (period 2 s, inferred) naming the joints in the other order: the phase
    depends on the loop only, not on its timing."""
    a = AMPLITUDE
    ref = ld.geometric_phase(cat, _cat_loop())
    path = ld.geometric_phase(cat, lambda s: np.array([a * np.sin(2 * np.pi * s), a * np.cos(2 * np.pi * s)]))
    assert np.max(np.abs(path.twist - ref.twist)) <= PATH_TOL
    named = gaits.sinusoid([a, a], 0.5, [np.pi / 2, 0.0], joint_names=["turn", "bend"])
    assert np.max(np.abs(ld.geometric_phase(cat, named).twist - ref.twist)) <= PATH_TOL


def test_small_loops_follow_the_curvature(cat):
    """phase / area → F = ∂₁𝒜̃₂ − ∂₂𝒜̃₁ + [𝒜̃₁, 𝒜̃₂] (𝒜̃ = −𝒜) for counter-clockwise circles of
    radius ε about r0 in the (bend, turn) plane; the phase scales with the area ε²."""
    r0 = np.array([0.3, -0.2])
    d = CURVATURE_FD_STEP
    At = [(-ld.mechanical_connection(cat, r0 + d * e) + ld.mechanical_connection(cat, r0 - d * e)) / (2 * d)
          for e in np.eye(2)]
    A = -ld.mechanical_connection(cat, r0)
    F = At[0][:, 1] - At[1][:, 0] + _bracket(A[:, 0], A[:, 1])
    twists = {}
    for eps in (0.02, 0.01):
        # r = r0 + ε (cos 2πt, sin 2πt): counter-clockwise
        loop = gaits.sinusoid([eps, eps], 1.0, [np.pi / 2, 0.0], offset=r0)
        twists[eps] = ld.geometric_phase(cat, loop).twist
        err = np.linalg.norm(twists[eps] / (np.pi * eps**2) - F)
        assert err <= CURVATURE_SLOPE * eps * np.linalg.norm(F)
    ratio = np.linalg.norm(twists[0.02]) / np.linalg.norm(twists[0.01])
    assert abs(ratio - 4.0) <= 4.0 * CURVATURE_SLOPE * 0.02


# --- scallop theorem ------------------------------------------------------------------------


def test_scallop_one_dof_gives_no_net_motion():
    """A reciprocal one-dof gait returns the cat to its pose after every period, though it turns
    during the period."""
    cat1 = ld.load("cat", gravity=NO_GRAVITY, waist_dofs=1)
    loop = gaits.sinusoid([0.8], 1.0, [0.3])
    phase = ld.geometric_phase(cat1, loop)
    assert np.max(np.abs(phase.displacement - np.eye(4))) <= SCALLOP_KINEMATIC_TOL
    for periods in (1, 2, 3):
        G, _ = integrate_void(cat1, loop, float(periods), 400 * periods)
        assert np.max(np.abs(G - np.eye(4))) <= SCALLOP_DYNAMIC_TOL
    quarter, _ = integrate_void(cat1, loop, 0.25, 50)
    assert np.max(np.abs(quarter[:3, :3] - np.eye(3))) >= NONZERO_ANGLE


def test_planar_phase_matches_dynamics(random_model, rng):
    """SE(2): a random planar tree's loop, by the dynamics and by geometric_phase."""
    model = random_model("planar", "chain", 4, 28, gravity=NO_GRAVITY).model
    loop = _sinusoid_all(model, rng, amplitude=1.0)
    G, _ = integrate_void(model, loop, 1.0, 400)
    phase = ld.geometric_phase(model, loop)
    assert phase.displacement.shape == (3, 3) and phase.twist.shape == (3,)
    assert np.max(np.abs(G - phase.displacement)) <= PHASE_TOL
    assert np.max(np.abs(expm(hat(phase.twist)) - phase.displacement)) <= REVERSE_TOL
    assert np.max(np.abs(phase.twist)) >= NONZERO_ANGLE
