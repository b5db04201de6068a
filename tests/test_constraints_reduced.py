"""Reduced dynamics in ker A against independent oracles, in the talk's three sub-cases:

* pure dynamic (no constraint, H = 1): the base acceleration of Boyer & Khalil's recursive
  locomotion algorithm (``ld.locomotion_dynamics``) on random free and planar trees;
* pure kinematic (the 3-link wheeled snake, H empty): central differences of
  η(t) = −𝒜(r(t)) ṙ(t) along a gait;
* mixed (the built-in snakeboard): the trajectory integrated from the reduced dynamics against
  the multiplier dynamics with the gait imposed (``constrained_dynamics(imposed=...)``), to the
  issue's 1e-6, with zero lateral slip at both trucks.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import locodyn as ld
from locodyn.constraints import (builtin_constraints, classify, constrained_dynamics, constraint_jacobian,
                                 kinematic_connection, reduced_dynamics)

#: two O(n) algorithms for the same η̇ (float64, a few hundred operations)
ALGORITHM_TOL = 1e-9
#: central differences of step 1e-5: truncation O(h²) ≈ 1e-10, rounding ≈ 1e-11
FD_TOL = 1e-7
#: two integrations (DOP853 at 1e-11) of the same motion from different equations (the issue's bound)
TRAJECTORY_TOL = 1e-6


@pytest.mark.parametrize("case", [("free", "chain", 5, 11), ("free", "branched", 7, 12),
                                  ("planar", "chain", 5, 13), ("planar", "branched", 6, 14)])
def test_without_constraints_it_is_the_locomotion_dynamics(random_model, case, rng):
    model = random_model(*case).model
    for _ in range(3):
        q, v = model.random_configuration(rng), rng.normal(size=model.nv)
        rdd = rng.normal(size=model.nv - model.nv_base)
        out = reduced_dynamics(model, [], q, v, rdd)
        ref = ld.locomotion_dynamics(model, q, v, rdd).base_acc
        assert out.H.shape == (model.nv_base, model.nv_base)
        err = np.max(np.abs(out.base_acc - ref)) / (1.0 + np.max(np.abs(ref)))
        assert err < ALGORITHM_TOL, err


def test_fully_constrained_it_is_the_derivative_of_the_connection():
    model = ld.load("wheeled_snake", gravity=(0, 0, 0))
    cs = builtin_constraints(model)
    gait = ld.gaits.sinusoid([0.25, 0.25], [0.5, 0.5], [0.0, np.pi / 2], [0.35, -0.35])

    def eta(t):
        r, rd, _ = gait.evaluate(t)
        return -kinematic_connection(model, cs, r) @ rd

    h = 1e-5
    for t in (0.1, 0.7, 1.3):
        r, rd, rdd = gait.evaluate(t)
        q, v = np.r_[0.2, -0.1, 0.4, r], np.r_[eta(t), rd]
        out = reduced_dynamics(model, cs, q, v, rdd)
        assert out.H.shape == (3, 0)
        fd = (eta(t + h) - eta(t - h)) / (2 * h)
        err = np.max(np.abs(out.base_acc - fd)) / (1.0 + np.max(np.abs(fd)))
        assert err < FD_TOL, err


@pytest.fixture(scope="module")
def board():
    model = ld.load("snakeboard")
    return model, builtin_constraints(model)


def _gait():
    # the rotor swings, the trucks turn in opposition (φ_b = −φ_f), a quarter period apart
    return ld.gaits.sinusoid([0.5, 0.5, 1.0], [1.0, 1.0, 1.0], [0.0, np.pi, np.pi / 2], joint_names=["front", "back", "rotor"])


def test_snakeboard_is_the_mixed_case(board):
    model, cs = board
    c = classify(model, cs, np.r_[0, 0, 0, 0.3, -0.3, 0.5])
    assert (c.kind, c.rank, c.H.shape) == ("under", 2, (3, 1))
    # with the trucks straight, ker A is the forward translation
    c = classify(model, cs, np.zeros(6))
    assert np.allclose(np.abs(c.H[:, 0]), [1, 0, 0], atol=1e-12)


def test_snakeboard_reduced_and_multiplier_dynamics_agree(board):
    model, cs = board
    gait = _gait()
    T = 3.0

    def qdot(q, v):
        c, s = np.cos(q[2]), np.sin(q[2])
        return np.r_[c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]]

    def reduced(t, y):
        g, eta = y[:3], y[3:]
        r, rd, rdd = gait.evaluate(t)
        q, v = np.r_[g, r], np.r_[eta, rd]
        return np.r_[qdot(q, v), reduced_dynamics(model, cs, q, v, rdd).base_acc]

    def multipliers(t, y):
        q, v = y[:6], y[6:]
        r, rd, rdd = gait.evaluate(t)
        out = constrained_dynamics(model, cs, q, v, imposed=dict(zip(["front", "back", "rotor"], rdd)))
        return np.r_[qdot(q, v), v[3:], out.vdot]

    r0, rd0, _ = gait.evaluate(0.0)
    c0 = classify(model, cs, np.r_[0, 0, 0, r0])
    eta0 = c0.shape_map @ rd0 + c0.H[:, 0] * 0.2  # some motion along ker A to start
    times = np.linspace(0, T, 31)
    a = solve_ivp(reduced, (0, T), np.r_[0, 0, 0, eta0], method="DOP853", rtol=1e-11, atol=1e-11, t_eval=times)
    b = solve_ivp(multipliers, (0, T), np.r_[0, 0, 0, r0, eta0, rd0], method="DOP853", rtol=1e-11, atol=1e-11,
                  t_eval=times)
    err = max(np.max(np.abs(a.y[:3] - b.y[:3])), np.max(np.abs(a.y[3:] - b.y[6:9])))
    assert err < TRAJECTORY_TOL, err
    # the board travels (the gait propels it) and neither truck slips sideways
    assert np.linalg.norm(a.y[:2, -1]) > 0.1
    slip = 0.0
    for t, y in zip(times, a.y.T):
        r, rd, _ = gait.evaluate(t)
        J, _ = constraint_jacobian(model, cs, np.r_[y[:3], r])
        slip = max(slip, np.max(np.abs(J @ np.r_[y[3:], rd])))
    assert slip < 1e-9, slip


@pytest.mark.parametrize("name, passive", [("snakeboard", ["rotor"]), ("snakeboard", ["back", "front"]),
                                           ("wheeled_snake", ["joint_2"])])
def test_passive_joints_join_the_unknowns(name, passive, rng):
    """Some joints passive (driven by torques), the others imposed: the reduced dynamics in
    ker A_u against the multiplier dynamics with the same joints imposed (KKT on M(q) by SVD)."""
    model = ld.load(name)
    cs = builtin_constraints(model)
    d = model.nv_base
    imposed = [j for j in model.joint_names if j not in passive]
    for _ in range(4):
        q = np.r_[rng.normal(size=d), rng.uniform(-0.6, 0.6, size=model.nv - d)]
        # a velocity in ker J_c
        n = np.linalg.svd(constraint_jacobian(model, cs, q)[0])[2]
        rank = len(cs)
        v = n[rank:].T @ rng.normal(size=model.nv - rank)
        rdd = rng.normal(size=model.nv - d)
        tau = rng.normal(size=len(passive))
        out = reduced_dynamics(model, cs, q, v, rdd, passive=passive, tau=tau)
        full_tau = np.zeros(model.nv - d)
        for j, t in zip(passive, tau):
            full_tau[model.joint_names.index(j)] = t
        ref = constrained_dynamics(model, cs, q, v, full_tau,
                                   imposed={j: rdd[model.joint_names.index(j)] for j in imposed})
        err = np.max(np.abs(np.r_[out.base_acc, out.joint_acc] - ref.vdot)) / (1.0 + np.max(np.abs(ref.vdot)))
        assert err < ALGORITHM_TOL, err
        # the imposed accelerations are kept, the passive ones moved
        for j in imposed:
            assert out.joint_acc[model.joint_names.index(j)] == rdd[model.joint_names.index(j)]
        assert out.H.shape[0] == d + len(passive)


def test_bad_passive_arguments(board):
    model, cs = board
    q, v = np.zeros(6), np.zeros(6)
    with pytest.raises(ValueError, match="passive: model 'snakeboard' has no joint 'tail'"):
        reduced_dynamics(model, cs, q, v, np.zeros(3), passive=["tail"])
    with pytest.raises(ValueError, match="tau: expected 1 finite torques"):
        reduced_dynamics(model, cs, q, v, np.zeros(3), passive=["rotor"], tau=[1.0, 2.0])
