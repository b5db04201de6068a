"""Several anchored sections at once: kinematic consistency, the statically indeterminate
contact wrenches and the stress jumps at the anchors.

Oracles: the earthworm's analytic displacement per cycle ελ sinc(πh/λ) with every contracted
segment anchored; the momentum balance Σ contacts = dP/dt − (external loads), from 4th-order
central differences of the recorded world momentum and the weight of the rod computed here
(Simpson quadrature of the section positions); the minimum-norm distribution against an
explicit least-squares solve of the stacked equilibrium, whose right-hand side is the single-
anchor contact (the existing one-anchor algorithm, checked against the clamped beam's closed-form
statics); the closed-form statics of a beam on two symmetric supports (equal shares of the
weight, piecewise-quadratic shear force and bending moment with the jumps); the stress's jump
at each anchor against a one-sided cubic extrapolation of the field from the nodes before it.
"""

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import simpson

from locodyn.cosserat.anchorage import ContractedSegments, Fixed
from locodyn.cosserat.gaits import ConstantStrain, TravellingWave, peristaltic_wave
from locodyn.cosserat.macro import AttachedBody, imposed_dynamics
from locodyn.cosserat.loads import Gravity
from locodyn.cosserat.locomotion import simulate_imposed
from locodyn.cosserat.rod import Rod
from locodyn.lie import se3, so3
from locodyn.model.model import spatial_inertia

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"

#: the earthworm with all its contracted segments anchored: the displacement per cycle against
#: ελ sinc(πh/λ) (N = 32): observed 8.8e-6 relative, the same as with the single most contracted
#: node (the anchors are one wavelength apart and imply the same head twist)
EARTHWORM_TOL = 2e-5
#: identities exact up to round-off (anchored twists, vertical load sharing, the least-squares
#: solve against the closed form): observed ≤ 3.5e-15 relative
EXACT_TOL = 1e-12
#: Σ contacts = dP/dt − weight, the momentum rate by 4th-order central differences (dt = 2e-3 s)
#: over 0.3 s, relative to max |dP/dt|: observed 1.5e-5 (N = 32) and 7.6e-7 (N = 64), the RKMK4
#: spatial error (∝ h⁴) of the momentum and of the Simpson centre of mass; 5.4e-7 (N = 64) with
#: a body on the tail (which raises max |dP/dt| from 0.46 to 0.65 N)
RATE_TOL = 5e-6
#: the two-support statics: the integrands are polynomials of degree ≤ 2 in X on a straight rod,
#: which RK4 (Simpson) integrates exactly; observed ≤ 4e-16 relative
STATIC_TOL = 1e-12
#: Λ(X_a⁻) by cubic extrapolation from the four nodes before X_a, error ∝ h⁴ Λ⁗: the jump
#: −F_a observed to 5.2e-3, 2.6e-4, 2.2e-5, 1.8e-6 relative for N = 16, 32, 64, 128 (and 1e-15
#: where the rod before X_a is at rest)
JUMP_TOL = 1e-4

L, RADIUS, RHO = 0.8, 0.03, 1100.0
#: two anchors, and a strain at rest between them (its amplitude vanishes on [X1, X2]):
#: the strain moves them rigidly relative to each other
X1, X2 = 0.3, 0.5


def _rod():
    return Rod(L, radius=RADIUS, density=RHO, young=1e6, shear=4e5)


def _envelope(X):
    X = np.asarray(X, dtype=np.float64)
    return 40.0 * np.where(X < X1, (X1 - X) ** 2, np.where(X > X2, (X - X2) ** 2, 0.0))


def _gait():
    """Bending waves in both planes, at rest on [X1, X2]: head and tail wave about the clamp."""
    return (TravellingWave("bend_z", _envelope, 0.6, 1.3, 0.4)
            + TravellingWave("bend_y", _envelope, 0.9, -0.8, 0.1))


G = np.array([0.3, -1.0, -9.81])


def _load(name):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_earthworm_with_every_contracted_segment_anchored():
    worm = _load("earthworm")
    strain, waves, length, N = 0.2, 2, 0.1, 32
    out = worm.main(strain=strain, cycles=1, intervals=N, substeps=2, anchorage="segments")
    lam, h = length / waves, length / N
    x = math.pi * h / lam
    nodal = strain * lam * math.sin(x) / x
    assert abs(out["step_per_cycle"] - nodal) <= EARTHWORM_TOL * nodal
    # two wavelengths on the body: two segments anchored at once for part of each cycle
    assert max(out["anchors"]) == 2 and min(out["anchors"]) >= 1
    # a straight worm: the segments share exactly its weight
    assert out["lateral_drift"] <= EXACT_TOL
    assert out["contact_vertical"] <= EXACT_TOL


def test_contracted_segments_are_one_wavelength_apart():
    N, lam = 32, 0.4
    X = np.linspace(0.0, L, N + 1)
    gait = peristaltic_wave(0.2, lam, 1.0, 0.3)
    schedule = ContractedSegments()
    for t in np.linspace(0.0, 1.0, 23):
        d, _, _ = gait.evaluate(X, t)
        sections = schedule.section(t, X, d + np.array([1.0, 0, 0, 0, 0, 0]))
        nodes = np.round(np.asarray(sections) / (L / N)).astype(int)
        assert np.all(np.diff(nodes) == round(lam / (L / N))), (t, nodes)
        assert np.all((nodes > 0) & (nodes < N))
        # each is the least-stretch node of its run of contracted nodes
        stretch = 1.0 + d[:, 0]
        for n in nodes:
            assert stretch[n] < 1.0 and stretch[n] <= min(stretch[n - 1], stretch[n + 1])


def test_anchored_sections_do_not_move():
    res = imposed_dynamics(_rod(), _gait(), 0.21, loads=[Gravity(G)], anchor=[X1, X2],
                           intervals=32)
    assert res.anchors == (12, 20)
    scale = np.max(np.abs(res.twist))
    assert scale > 0.1
    assert np.max(np.abs(res.twist[list(res.anchors)])) <= EXACT_TOL * scale
    assert np.max(np.abs(res.acceleration[list(res.anchors)])) <= EXACT_TOL * np.max(
        np.abs(res.acceleration))


#: a rigid body on the waving tail (X_b = 0.75 m, a node of N = 64): mass (kg), CoM and
#: inertia about it in its frame, and its frame's offset in the section frame
BODY = (0.3, np.array([0.0, 0.01, -0.02]), np.diag([2e-4, 1e-4, 3e-4]),
        (so3.exp(np.array([0.2, 0.1, -0.4])), np.array([0.01, 0.0, 0.02])))
X_BODY = 0.75


@pytest.mark.parametrize("with_body", [False, True])
def test_sum_of_contacts_is_the_momentum_rate_minus_the_weight(with_body):
    dt, N = 2e-3, 64
    w = RHO * math.pi * RADIUS**2
    mb, cb, Ib, (Ro, po) = BODY
    bodies = [AttachedBody(X_BODY, spatial_inertia(mb, cb, Ib), offset=(Ro, po))] \
        if with_body else []
    nb = int(round(X_BODY / (L / N)))
    totals = []
    for weights in (None, [1.0, 10.0]):
        tr = simulate_imposed(_rod(), _gait(), 0.3, dt, environment=[Gravity(G)],
                              anchorages=Fixed([X1, X2]), intervals=N, anchor_weights=weights,
                              bodies=bodies)
        P = tr.momentum
        # dP/dt by the 4th-order central difference
        rate = (-P[4:] + 8 * P[3:-1] - 8 * P[1:-3] + P[:-4]) / (12 * dt)
        total = []
        for k in range(2, tr.t.size - 2):
            # the contacts and the weight (at the centre of mass) as world wrenches about O
            contact = sum(se3.force_to_parent(tr.R[k, n], tr.p[k, n], F)
                          for n, F in zip(tr.anchors[k], tr.contacts[k]) if n >= 0)
            com = simpson(tr.p[k], x=tr.X, axis=0)
            weight = w * L * np.concatenate([G, np.cross(com / L, G)])
            if with_body:
                where = tr.p[k, nb] + tr.R[k, nb] @ (po + Ro @ cb)
                weight = weight + mb * np.concatenate([G, np.cross(where, G)])
            total.append(contact + weight)
        total = np.array(total)
        assert all(tuple(a[a >= 0]) == (24, 40) for a in tr.anchors)
        err = np.max(np.abs(total - rate)) / np.max(np.abs(rate))
        assert err <= RATE_TOL, err
        totals.append((total, tr.contacts[5]))
    # the total does not depend on the distribution, the distribution does on the weights
    np.testing.assert_allclose(totals[0][0], totals[1][0], rtol=0,
                               atol=EXACT_TOL * np.max(np.abs(totals[0][0])))
    assert np.max(np.abs(totals[0][1] - totals[1][1])) > 0.1 * np.max(np.abs(totals[0][1]))


@pytest.mark.parametrize("weights", [None, [2.0, 0.5], [[1.0, 2.0, 3.0, 0.5, 0.2, 4.0],
                                                         [3.0, 1.0, 1.0, 2.0, 5.0, 0.1]]])
def test_minimum_norm_distribution_against_least_squares(weights):
    kw = dict(loads=[Gravity(G)], intervals=32)
    res = imposed_dynamics(_rod(), _gait(), 0.21, anchor=[X1, X2], anchor_weights=weights, **kw)
    # the single-anchor solution gives the total contact (head frame = world here)
    one = imposed_dynamics(_rod(), _gait(), 0.21, anchor=X1, **kw)
    np.testing.assert_allclose(res.head_acceleration, one.head_acceleration, rtol=0, atol=1e-14)
    T = [se3.adjoint_inverse(res.R[n], res.p[n]).T for n in res.anchors]
    total = T[0] @ one.contact
    # min Σ w F² over Σ T_a F_a = total: scaled least squares on the stacked equilibrium
    w = np.ones((2, 6)) if weights is None else np.broadcast_to(
        np.asarray(weights, dtype=float).reshape(2, -1), (2, 6))
    s = 1.0 / np.sqrt(w.reshape(-1))
    F = s * np.linalg.lstsq(np.hstack(T) * s, total, rcond=None)[0]
    scale = np.max(np.abs(F))
    assert np.max(np.abs(res.contacts - F.reshape(2, 6))) <= EXACT_TOL * scale
    assert np.max(np.abs(res.contact - F[:6])) <= EXACT_TOL * scale


def test_symmetric_supports_share_the_weight_and_match_beam_statics():
    g, N = 9.81, 8
    w = RHO * math.pi * RADIUS**2 * g
    supports = (L / 4, 3 * L / 4)
    res = imposed_dynamics(_rod(), ConstantStrain(np.zeros(6)), 0.0, loads=[Gravity((0, 0, -g))],
                           anchor=supports, intervals=N)
    # the symmetric split: each support carries half the weight, no moment
    expected = np.array([0.0, 0.0, w * L / 2, 0.0, 0.0, 0.0])
    assert np.max(np.abs(res.contacts - expected)) <= STATIC_TOL * w * L
    # statics of the part beyond X (the stress at a support is the limit X → X_a⁺):
    # N_z = −w (L − X) + Σ_{X_a > X} wL/2,  C_y = w (L − X)²/2 − Σ_{X_a > X} (wL/2)(X_a − X)
    X = res.X
    beyond = [(Xa > X + 1e-12) for Xa in supports]
    Nz = -w * (L - X) + sum(b * w * L / 2 for b in beyond)
    Cy = w * (L - X) ** 2 / 2 - sum(b * (w * L / 2) * (Xa - X) for b, Xa in zip(beyond, supports))
    assert np.max(np.abs(res.stress[:, 2] - Nz)) <= STATIC_TOL * w * L
    assert np.max(np.abs(res.stress[:, 4] - Cy)) <= STATIC_TOL * w * L * L
    assert np.max(np.abs(res.stress[:, [0, 1, 3, 5]])) <= STATIC_TOL * w * L * L
    assert np.max(np.abs(res.tip_residual)) <= STATIC_TOL * w * L


def test_stress_jump_at_each_anchor_is_its_contact():
    N = 64
    res = imposed_dynamics(_rod(), _gait(), 0.21, loads=[Gravity(G)], anchor=[X1, X2],
                           intervals=N)
    for n, F in zip(res.anchors, res.contacts):
        # Λ(X_a⁻): the cubic through the four nodes before X_a, extrapolated to X_a
        before = res.stress[n - 4:n]
        left = -before[0] + 4 * before[1] - 6 * before[2] + 4 * before[3]
        jump = res.stress[n] - left
        err = np.max(np.abs(jump + F)) / np.max(np.abs(F))
        assert err <= JUMP_TOL, (n, err)


def test_inconsistent_anchors_raise_naming_the_sections():
    wave = TravellingWave("bend_z", 3.0, 0.6, 1.3, 0.4)
    with pytest.raises(ValueError, match=r"anchorages: the anchored sections X = 0 m and "
                                         r"X = 0\.8 m imply different head twists"):
        imposed_dynamics(_rod(), wave, 0.1, anchor=[0.0, L], intervals=16)
    with pytest.raises(ValueError, match="X = 0.3 m and X = 0.8 m"):
        simulate_imposed(_rod(), _gait(), 0.1, 0.05, anchorages=Fixed([X1, L]), intervals=16)


@pytest.mark.parametrize("kwargs,needle", [
    (dict(anchor=[X1, X2], anchor_weights=[1.0, 2.0, 3.0]), "anchor_weights"),
    (dict(anchor=[X1, X2], anchor_weights=[1.0, -2.0]), "anchor_weights"),
    (dict(anchor=[X1, 0.1234]), "anchorage"),
    (dict(anchor=[]), "anchorage"),
])
def test_bad_anchor_arguments(kwargs, needle):
    with pytest.raises(ValueError, match=needle):
        imposed_dynamics(_rod(), _gait(), 0.0, intervals=32, **kwargs)


def test_bad_schedule_arguments():
    with pytest.raises(ValueError, match="Fixed: X"):
        Fixed([])
    with pytest.raises(ValueError, match="Fixed: X"):
        Fixed([0.1, "tail"])
    with pytest.raises(ValueError, match="threshold"):
        ContractedSegments(float("nan"))
