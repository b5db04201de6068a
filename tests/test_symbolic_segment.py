"""The CasADi twin (locodyn.symbolic) on models with Cosserat segment joints, whose motion
subspace S(q) depends on q (:mod:`locodyn.symbolic.segment`, the twin of the state table).

Oracles:

* Lagrange's equations of the pose map alone (:mod:`segment_models`, CasADi AD of the world poses
  written from the formulas, independent of both the kernels and the twin): M, h, g, τ = M a + h;
  at the straight states (θ = 0) with the matrix-exponential series for the segments' poses;
* the numeric kernels (the state table: an independent implementation of the same equations in
  Numba, itself checked against that oracle, Pinocchio and the circular arc) for the values of
  every public function of the twin and of the exported Functions, loaded and compiled to C;
* central differences of the numeric kernels for the twin's derivatives along q and v;
* exact sums in decimal arithmetic (60 digits) of the series s_m(θ) = Σ (−θ²)ⁿ/(2n + m)! and of
  its t-derivative, for the twin's :func:`~locodyn.symbolic._spatial.trig_series`;
* forward- against reverse-mode AD, and the twin's two branches against each other at the switch
  θ = SERIES_ANGLE (the same smooth function on both sides).

Models: segment_models' fixed-base tree (a revolute joint, k = 2 and k = 6 segments in series, a
k = 2 branch with B a matrix, non-trivial ξ₀) and free-base tree (k = 1 from the base, k = 2
after a revolute joint, k = 6 on a branch); a single k = 6 segment for the angle sweep. States:
random ones, and "straight" ones where every segment whose strains cancel its reference's
curvature and torsion has ω = 0 exactly.
"""

from __future__ import annotations

import os
import subprocess
from decimal import Decimal, getcontext
from math import factorial

import casadi as ca
import numpy as np
import pytest
from numdiff import central_difference
from segment_models import GRAVITY, euler_lagrange, fixed_tree, free_tree, one_segment
from test_export import _np, assert_close
from test_symbolic import _jacobians

import locodyn as ld
import locodyn.symbolic as sym
from locodyn.lie.so3 import SERIES_ANGLE
from locodyn.symbolic._spatial import trig_series
from locodyn.symbolic.exporter import export, library_name

#: the twin against Lagrange's equations (relative to the largest entry; M, h, g, τ)
EL_TOL = 1e-12
#: the twin's aba of the oracle's τ against a (a forward solve: cond(M) ≈ 1e3 on these trees)
EL_ABA_TOL = 1e-11
#: the twin against the numeric kernels: float64 evaluations of the same equations in another
#: operation order, relative to max(1, |expected|)
EQ_TOL = 1e-12
#: the twin's Jacobians against central differences of the kernels (relative to max(1, |J|)): step
#: FD_STEP along q (truncation O(h²) and rounding O(ε/h), ~1e-10 each); τ and v̇ are quadratic in
#: v, for which central differences are exact up to rounding at any step: FD_STEP_POLY
FD_STEP = 1e-5
FD_STEP_POLY = 1e-2
FD_TOL = 1e-7
#: forward- and reverse-mode AD of the same expression; the two branches of s_m at the switch
AD_TOL = 1e-12
#: the twin's second derivatives at θ = 0 against central differences of its exact first ones
FD_HESSIAN_TOL = 1e-6
#: trig_series against the exact sums: values, and d s_m/dt (relative)
TRIG_TOL = 1e-14
TRIG_RATE_TOL = 1e-12
#: the angles θ = |ℓ ω| (rad) of the single-segment sweep: 0, tiny, small, around the switch, large
ANGLES = (0.0, 1e-9, 1e-4, 1.0, SERIES_ANGLE - 1e-3, SERIES_ANGLE + 1e-3, 5.0, 9.0)
STATES = 3
REFERENCES = ("body", "world", "world_aligned")


@pytest.fixture(scope="module", params=["fixed", "free"])
def model(request):
    return fixed_tree() if request.param == "fixed" else free_tree()


def _theta(segment, q, iq):
    """θ = |ℓ ω| (rad) of a segment at q."""
    X = segment.length * (segment.reference_strain + segment.basis @ q[iq:iq + segment.k])
    return float(np.linalg.norm(X[3:]))


def _straight(model, rng):
    """A random configuration where each segment's coordinate of a unit strain column e_r (r ≥ 3:
    torsion, bends) is −ξ₀_r: ω = 0 exactly for the segments whose strains control every nonzero
    angular component of ξ₀. Returns (q, names of the segments at θ = 0)."""
    q = model.random_configuration(rng)
    q[model.nq_base:] = rng.uniform(-1.0, 1.0, model.nq - model.nq_base)
    straight = []
    for seg in model.segments:
        iq = int(model.idx_q[seg.body])
        for c in range(seg.k):
            r = int(np.flatnonzero(seg.basis[:, c])[0])
            if r >= 3 and np.count_nonzero(seg.basis[:, c]) == 1 and seg.basis[r, c] == 1.0:
                q[iq + c] = -seg.reference_strain[r]
        if _theta(seg, q, iq) == 0.0:
            straight.append(model.joint_names[seg.body - 1])
    return q, straight


def _states(model, seed):
    """STATES random (q, v, a, fext), then STATES straight ones (θ = 0 on at least two segments)."""
    rng = np.random.default_rng(seed)
    out = []
    for n in range(2 * STATES):
        if n < STATES:
            q = model.random_configuration(rng)
            q[model.nq_base:] = rng.uniform(-1.0, 1.0, model.nq - model.nq_base)
        else:
            q, straight = _straight(model, rng)
            assert len(straight) >= 2, straight
        out.append((q, rng.normal(size=model.nv), rng.normal(size=model.nv), rng.normal(size=(model.nbodies, 6))))
    return out


# --- Lagrange's equations ------------------------------------------------------------------------


def test_twin_against_euler_lagrange(model):
    """sym.crba = M, sym.nonlinear_effects = h, sym.generalized_gravity = ∂V/∂x, sym.rnea = M a + h
    and sym.aba(τ) = a of Lagrange's equations of the pose map, at random and straight states."""
    crba, nle, grav = sym.crba(model), sym.nonlinear_effects(model), sym.generalized_gravity(model)
    rnea, aba = sym.rnea(model), sym.aba(model)
    for n, (q, v, a, _) in enumerate(_states(model, seed=7)):
        M_el, h_el = euler_lagrange(model, q, series=n >= STATES)
        h, g_el = h_el(v), h_el(np.zeros(model.nv))
        assert np.abs(_np(crba(q)) - M_el).max() <= EL_TOL * np.abs(M_el).max()
        scale = np.abs(M_el @ a).max() + np.abs(h).max()
        assert np.abs(_np(nle(q, v)).ravel() - h).max() <= EL_TOL * scale
        assert np.abs(_np(grav(q)).ravel() - g_el).max() <= EL_TOL * np.abs(g_el).max()
        tau_el = M_el @ a + h
        assert np.abs(_np(rnea(q, v, a)).ravel() - tau_el).max() <= EL_TOL * scale
        assert np.abs(_np(aba(q, v, tau_el)).ravel() - a).max() <= EL_ABA_TOL * np.abs(a).max()


# --- the numeric kernels -------------------------------------------------------------------------


def test_dynamics_equal_numeric(model):
    """rnea, nonlinear_effects, generalized_gravity, crba, aba (with and without fext) equal the
    kernels, at random and straight states; aba ∘ rnea = id symbolically."""
    rnea, rnea_fe = sym.rnea(model), sym.rnea(model, fext=True)
    aba, aba_fe = sym.aba(model), sym.aba(model, fext=True)
    nle, grav, crba = sym.nonlinear_effects(model), sym.generalized_gravity(model), sym.crba(model)
    for q, v, a, fext in _states(model, seed=1):
        tau = 5.0 * a
        assert_close(_np(rnea(q, v, a)).ravel(), ld.rnea(model, q, v, a), EQ_TOL, "rnea")
        assert_close(_np(rnea_fe(q, v, a, fext)).ravel(), ld.rnea(model, q, v, a, fext), EQ_TOL, "rnea fext")
        assert_close(_np(nle(q, v)).ravel(), ld.nonlinear_effects(model, q, v), EQ_TOL, "nle")
        assert_close(_np(grav(q)).ravel(), ld.generalized_gravity(model, q), EQ_TOL, "gravity")
        assert_close(_np(crba(q)), ld.crba(model, q), EQ_TOL, "crba")
        assert_close(_np(aba(q, v, tau)).ravel(), ld.aba(model, q, v, tau), EQ_TOL, "aba")
        assert_close(_np(aba_fe(q, v, tau, fext)).ravel(), ld.aba(model, q, v, tau, fext), EQ_TOL, "aba fext")
        assert_close(_np(aba_fe(q, v, rnea_fe(q, v, a, fext), fext)).ravel(), a, EQ_TOL, "aba ∘ rnea")


def test_kinematics_equal_numeric(model):
    """forward_kinematics and frame_jacobian (three references) of every frame equal the kernels'
    frame_pose and frame_jacobian, at random and straight states."""
    states = _states(model, seed=2)
    for name in model.frame_names:
        pose = sym.forward_kinematics(model, name)
        jacs = {r: sym.frame_jacobian(model, name, r) for r in REFERENCES}
        on_fixed_root = model.base == "fixed" and model.frame_bodies[model.frame_index(name)] == 0
        for q, _, _, _ in states:
            assert_close(_np(pose(q)), ld.frame_pose(model, q, name), EQ_TOL, f"pose of {name}")
            if on_fixed_root:
                continue  # J = 0: checked structurally by test_symbolic.py
            for r, f in jacs.items():
                assert_close(_np(f(q)), ld.frame_jacobian(model, q, name, r), EQ_TOL, f"J of {name} ({r})")


def test_derivatives_match_finite_differences(model):
    """∂aba/∂(q, v), ∂rnea/∂(q, v), ∂M/∂q and ∂W_H_F/∂q of the twin against central differences of
    the kernels; ∂rnea/∂a = M and M ∂aba/∂τ = I exactly (M from the numeric CRBA)."""
    Ja = _jacobians(sym.aba(model), ["q", "v", "tau"])
    Jr = _jacobians(sym.rnea(model), ["q", "v", "a"])
    Jm = _jacobians(sym.crba(model), ["q"])
    tip = model.body_names[-1]
    Jh = _jacobians(sym.forward_kinematics(model, tip), ["q"])
    for q, v, a, _ in _states(model, seed=3)[STATES - 1 : STATES + 1]:  # one random, one straight
        tau = 5.0 * a
        M = ld.crba(model, q)
        Jq, Jv, Jtau = (_np(x) for x in Ja(q, v, tau))
        assert_close(Jq, central_difference(lambda x: ld.aba(model, x, v, tau), q, FD_STEP), FD_TOL, "∂aba/∂q")
        assert_close(Jv, central_difference(lambda x: ld.aba(model, q, x, tau), v, FD_STEP_POLY), FD_TOL, "∂aba/∂v")
        assert_close(M @ Jtau, np.eye(model.nv), EQ_TOL, "M ∂aba/∂τ")
        Jq, Jv, Jacc = (_np(x) for x in Jr(q, v, a))
        assert_close(Jq, central_difference(lambda x: ld.rnea(model, x, v, a), q, FD_STEP), FD_TOL, "∂τ/∂q")
        assert_close(Jv, central_difference(lambda x: ld.rnea(model, q, x, a), v, FD_STEP_POLY), FD_TOL, "∂τ/∂v")
        assert_close(Jacc, M, EQ_TOL, "∂τ/∂a")
        # ca.vec and ravel(order="F") both stack columns
        assert_close(_np(Jm(q)), central_difference(lambda x: ld.crba(model, x).ravel(order="F"), q, FD_STEP),
                     FD_TOL, "∂M/∂q")
        assert_close(_np(Jh(q)), central_difference(lambda x: ld.frame_pose(model, x, tip).ravel(order="F"), q,
                                                    FD_STEP), FD_TOL, "∂W_H_F/∂q")


# --- small and large angles ----------------------------------------------------------------------

#: the sweep's segment: all six strains, a reference with shear and curvature
SWEEP_XI0 = np.array([1.0, 0.1, -0.2, 0.3, 0.5, -0.4])
SWEEP_LENGTH = 0.6
#: the direction of ℓ ω in the sweep (unit)
SWEEP_AXIS = np.array([0.48, -0.6, 0.64])


@pytest.fixture(scope="module")
def sweep():
    """(model, its twin's aba, ∂aba/∂(q, v), the reverse-mode product wᵀ ∂aba/∂q, the Hessian of
    ½|aba|² in q, rnea, crba, pose and body Jacobian of the tip)."""
    m = one_segment(np.eye(6), SWEEP_XI0, SWEEP_LENGTH, gravity=GRAVITY)
    f = sym.aba(m)
    q, v, tau, w = (ca.SX.sym(n, 6) for n in ("q", "v", "tau", "w"))
    out = f(q, v, tau)
    J = ca.Function("J", [q, v, tau], [ca.jacobian(out, q), ca.jacobian(out, v)])
    JT = ca.Function("JT", [q, v, tau, w], [ca.jtimes(out, q, w, True)])
    H = ca.Function("H", [q, v, tau], [ca.hessian(0.5 * ca.sumsqr(out), q)[0]])
    return dict(model=m, aba=f, J=J, JT=JT, H=H, rnea=sym.rnea(m), crba=sym.crba(m),
                pose=sym.forward_kinematics(m, "tip"), jac=sym.frame_jacobian(m, "tip", "body"))


def _at_angle(theta, linear):
    """q (6,): stretch and shears ``linear`` (3,), and |ℓ ω| = θ along SWEEP_AXIS (ω = 0 exactly
    for θ = 0)."""
    return np.concatenate([linear, -SWEEP_XI0[3:] + theta / SWEEP_LENGTH * SWEEP_AXIS / np.linalg.norm(SWEEP_AXIS)])


@pytest.mark.parametrize("theta", ANGLES)
def test_angle_sweep_values_and_derivatives(sweep, theta):
    """A k = 6 segment at θ = 0, 1e-9, 1e-4, 1, either side of the series' switch, 5 and 12 rad:
    aba, rnea, crba, the tip's pose and Jacobian equal the kernels; ∂aba/∂q and ∂aba/∂v equal
    central differences of the kernels (finite: the branch not taken is never 0/0); reverse-mode
    wᵀ ∂aba/∂q equals the forward-mode Jacobian's; the Hessian is finite."""
    m = sweep["model"]
    rng = np.random.default_rng(int(1e3 * theta) % 997)
    q = _at_angle(theta, rng.uniform(-0.5, 0.5, 3))
    seg = m.segments[0]
    assert abs(_theta(seg, q, 0) - theta) <= 1e-15 * max(1.0, theta)
    if theta == 0.0:
        assert _theta(seg, q, 0) == 0.0
    v, a, tau, w = (rng.normal(size=6) for _ in range(4))
    assert_close(_np(sweep["aba"](q, v, tau)).ravel(), ld.aba(m, q, v, tau), EQ_TOL, "aba")
    assert_close(_np(sweep["rnea"](q, v, a)).ravel(), ld.rnea(m, q, v, a), EQ_TOL, "rnea")
    assert_close(_np(sweep["crba"](q)), ld.crba(m, q), EQ_TOL, "crba")
    assert_close(_np(sweep["pose"](q)), ld.frame_pose(m, q, "tip"), EQ_TOL, "pose")
    assert_close(_np(sweep["jac"](q)), ld.frame_jacobian(m, q, "tip", "body"), EQ_TOL, "J")
    Jq, Jv = (_np(x) for x in sweep["J"](q, v, tau))
    assert np.all(np.isfinite(Jq)) and np.all(np.isfinite(Jv))
    assert_close(Jq, central_difference(lambda x: ld.aba(m, x, v, tau), q, FD_STEP), FD_TOL, "∂aba/∂q")
    assert_close(Jv, central_difference(lambda x: ld.aba(m, q, x, tau), v, FD_STEP_POLY), FD_TOL, "∂aba/∂v")
    assert_close(_np(sweep["JT"](q, v, tau, w)).ravel(), Jq.T @ w, AD_TOL, "reverse mode")
    assert np.all(np.isfinite(_np(sweep["H"](q, v, tau))))


def test_second_derivatives_at_zero_angle(sweep):
    """At θ = 0 exactly, the twin's Hessian of ½|aba|² in q equals central differences of its own
    exact gradient (Jᵀ aba): the series branch is smooth to second order there."""
    m = sweep["model"]
    rng = np.random.default_rng(4)
    q = _at_angle(0.0, rng.uniform(-0.5, 0.5, 3))
    v, tau = rng.normal(size=6), rng.normal(size=6)

    def gradient(x):
        return _np(sweep["J"](x, v, tau)[0]).T @ _np(sweep["aba"](x, v, tau)).ravel()

    assert_close(_np(sweep["H"](q, v, tau)), central_difference(gradient, q, FD_STEP), FD_HESSIAN_TOL,
                 "∂²(½|aba|²)/∂q²")
    assert _theta(m.segments[0], q, 0) == 0.0


def test_branches_agree_at_the_switch(sweep):
    """Just below and just above θ = SERIES_ANGLE (series and closed form): the twin's aba and its
    Jacobians agree to AD_TOL — one smooth function across the switch."""
    rng = np.random.default_rng(5)
    linear = rng.uniform(-0.5, 0.5, 3)
    below, above = _at_angle(SERIES_ANGLE * (1 - 1e-14), linear), _at_angle(SERIES_ANGLE * (1 + 1e-14), linear)
    seg = sweep["model"].segments[0]
    assert _theta(seg, below, 0) < SERIES_ANGLE < _theta(seg, above, 0)
    v, tau = rng.normal(size=6), rng.normal(size=6)
    assert_close(_np(sweep["aba"](above, v, tau)), _np(sweep["aba"](below, v, tau)), AD_TOL, "aba")
    for Ja, Jb, what in zip(sweep["J"](above, v, tau), sweep["J"](below, v, tau), ("∂aba/∂q", "∂aba/∂v")):
        assert_close(_np(Ja), _np(Jb), AD_TOL, what)


def _exact_series(theta, m, rate=False):
    """s_m(θ) = Σ (−t)ⁿ/(2n + m)! (t = θ²), or d s_m/dt = −Σ_{n≥1} n (−t)ⁿ⁻¹/(2n + m)!, summed in
    60-digit decimal arithmetic until a term falls below 1e-40 of the sum."""
    getcontext().prec = 60
    t = Decimal(theta) * Decimal(theta)
    total, power, n = Decimal(0), Decimal(1), 1 if rate else 0  # power = (−t)^(n − rate)
    while True:
        term = (-n if rate else 1) * power / factorial(2 * n + m)
        total += term
        if n > 5 and abs(term) <= Decimal("1e-40") * abs(total):
            return float(total)
        power *= -t
        n += 1


@pytest.mark.parametrize("m", range(1, 8))
def test_trig_series_against_exact_sums(m):
    """The twin's s_m(t) and its AD derivative d s_m/dt (t = θ²) against the series summed exactly,
    for θ = 0 to 30 rad, either side of the switch included."""
    t = ca.SX.sym("t")
    s = trig_series(t, m)
    f = ca.Function("s", [t], [s, ca.jacobian(s, t)])
    for theta in (0.0, 1e-9, 1e-4, 0.5, SERIES_ANGLE * (1 - 1e-9), SERIES_ANGLE * (1 + 1e-9), 3.0, 10.0, 30.0):
        value, rate = (float(x) for x in f(theta * theta))
        exact, exact_rate = _exact_series(theta, m), _exact_series(theta, m, rate=True)
        assert abs(value - exact) <= TRIG_TOL * abs(exact), (theta, value, exact)
        assert abs(rate - exact_rate) <= TRIG_RATE_TOL * abs(exact_rate), (theta, rate, exact_rate)


# --- the exporter --------------------------------------------------------------------------------


def test_exported_c_of_a_segment_model_equals_numeric(tmp_path):
    """The free-base tree exported as C (one frame) and compiled: M, nle, rnea, aba, the
    state-space f(x, τ) and the frame's pose and body Jacobian equal the kernels at a random and a
    straight state; the saved .casadi Functions give the same numbers."""
    model = free_tree()
    tip = model.body_names[-1]
    export(model, tmp_path / "c", format="c", frames=[tip])
    export(model, tmp_path / "casadi", format="casadi", frames=[tip])
    # -O0: IEEE arithmetic as -O2 (no fast-math), in half the compile time
    subprocess.run(["sh", str(tmp_path / "c" / "build.sh")], check=True, capture_output=True,
                   env={**os.environ, "CFLAGS": "-O0"})
    lib = str(tmp_path / "c" / f"lib{library_name(model)}.so")
    for fun, label in ((lambda n: ca.external(n, lib), "C"),
                       (lambda n: ca.Function.load(str(tmp_path / "casadi" / f"{n}.casadi")), "casadi")):
        M, nle, rnea, aba, dyn = (fun(n) for n in ("M", "nle", "rnea", "aba", "dynamics"))
        poses, jac = fun("frame_poses"), fun("frame_jacobians_body")
        for q, v, a, _ in _states(model, seed=6)[STATES - 1 : STATES + 1]:
            tau = 5.0 * a
            assert_close(_np(M(q)), ld.crba(model, q), EQ_TOL, f"{label} M")
            assert_close(_np(nle(q, v)).ravel(), ld.nonlinear_effects(model, q, v), EQ_TOL, f"{label} nle")
            assert_close(_np(rnea(q, v, a)).ravel(), ld.rnea(model, q, v, a), EQ_TOL, f"{label} rnea")
            acc = ld.aba(model, q, v, tau)
            assert_close(_np(aba(q, v, tau)).ravel(), acc, EQ_TOL, f"{label} aba")
            xdot = _np(dyn(np.concatenate([q, v]), tau)).ravel()
            assert_close(xdot[model.nq:], acc, EQ_TOL, f"{label} dynamics v̇")
            assert_close(xdot[7:model.nq], v[6:], 0.0, f"{label} dynamics q̇ of the joints")
            assert_close(_np(poses(q)), ld.frame_pose(model, q, tip), EQ_TOL, f"{label} pose")
            assert_close(_np(jac(q)), ld.frame_jacobian(model, q, tip, "body"), EQ_TOL, f"{label} J")
