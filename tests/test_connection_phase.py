"""The geometric phase on loops of several frequencies and tabulated loops, its error branches,
and its convergence order in ``steps``.

Oracle for every value: an independent integration of the reconstruction equation written here,
scipy's ``solve_ivp`` (DOP853, tolerances ORACLE_RTOL) of the matrix ODE Ġ = G ξ^ on the 16 (or
9) entries of G, with ξ = −𝕄⁻¹ m ṙ from the base blocks of the CRBA's M(q) (a LAPACK solve, not
the connection kernel) and r(t), ṙ(t) in closed form (NumPy sinusoids) or from scipy's own
periodic CubicSpline — neither the gait kernel, nor the RKMK4 scheme, nor the connection kernel.

The period of a loop of several commensurate frequencies is the longest of its terms' periods by
construction (1 Hz + 2 Hz: 1 s); the shorter ones do not close the loop. The convergence order
in ``steps`` is observed against the oracle over two step doublings, on a free (SE(3), the cat)
and a planar (SE(2)) model: RKMK4 is of order 4, and without the dexp⁻¹ correction of its
stages it drops to 2.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

import locodyn as ld
import locodyn.gaits as gaits
from locodyn.algorithms.connection import _gait_period
from lie_matrices import hat

#: the oracle's solve_ivp tolerances (rtol = atol); its error on G is then ≲ 1e-12
ORACLE_RTOL = 1e-13
#: geometric_phase at its default 2000 steps against the oracle (observed ≤ 3e-13 on these loops)
ORACLE_TOL = 1e-11
#: smallest observed order of the error in ``steps`` over two doublings (RKMK4: 4; without the
#: dexp⁻¹ correction of its stages: 2); observed 3.97–4.03 at ORDER_STEPS
MIN_ORDER = 3.8
ORDER_STEPS = (32, 64, 128)
#: the errors whose ratios give the order must stand well above the oracle's own error (≤
#: ORACLE_TOL, observed ≤ 3e-13), so that it moves an order by < 0.02 (observed errors at 128
#: steps: 3.5e-9 free, 1.2e-9 planar)
ORDER_ERROR_FLOOR = 1e2 * ORACLE_TOL
#: the inferred period against the period built into the loop (s): exact up to rounding
PERIOD_TOL = 1e-12
#: non-vacuity: the smallest net displacement (rad or m) we accept as a phase
NONZERO_PHASE = 1e-3

NO_GRAVITY = (0.0, 0.0, 0.0)


@pytest.fixture(scope="module")
def cat():
    return ld.load("cat", gravity=NO_GRAVITY)


@pytest.fixture
def planar(random_model):
    return random_model("planar", "chain", 4, 28, gravity=NO_GRAVITY).model


# --- the oracle -----------------------------------------------------------------------------


def oracle_phase(model, law, T, breaks=()):
    """G(T) of Ġ = G ξ^, G(0) = I, ξ = −𝕄⁻¹ m ṙ with 𝕄, m the base blocks of the CRBA's M at
    q = (identity, r(t)); ``law(t) -> (r, ṙ)`` in model joint order. ``breaks``: the times in
    (0, T) where the law is not smooth (a spline's knots); the ODE is integrated piece by piece
    between them (one adaptive run across a knot stalls at ≈ 2e-10)."""
    nvb = model.nv_base
    d = 4 if nvb == 6 else 3

    def rhs(t, y):
        r, rd = law(t)
        q = model.neutral()
        q[model.nq_base:] = r
        M = ld.crba(model, q)
        xi = -np.linalg.solve(M[:nvb, :nvb], M[:nvb, nvb:] @ rd)
        return (y.reshape(d, d) @ hat(xi)).ravel()

    y = np.eye(d).ravel()
    ends = np.unique(np.concatenate([[0.0, T], [b for b in breaks if 0.0 < b < T]]))
    for a, b in zip(ends[:-1], ends[1:]):
        sol = solve_ivp(rhs, (a, b), y, method="DOP853", rtol=ORACLE_RTOL, atol=ORACLE_RTOL)
        assert sol.success, sol.message
        y = sol.y[:, -1]
    return y.reshape(d, d)


class Harmonics:
    """r(t) = c + Σ_k A_k sin(2π f_k t + φ_k) per joint, in closed form (the oracle's law), and
    the same loop as a locodyn gait: a sum of ``gaits.sinusoid`` terms, one per frequency."""

    def __init__(self, offset, terms):
        self.offset = np.asarray(offset, dtype=float)
        self.terms = [(np.asarray(a, dtype=float), np.asarray(f, dtype=float) * np.ones(len(self.offset)),
                       np.asarray(p, dtype=float)) for a, f, p in terms]

    def __call__(self, t):
        r, rd = self.offset.copy(), np.zeros_like(self.offset)
        for a, f, p in self.terms:
            w = 2.0 * np.pi * f
            r += a * np.sin(w * t + p)
            rd += a * w * np.cos(w * t + p)
        return r, rd

    def gait(self):
        a, f, p = self.terms[0]
        g = gaits.sinusoid(a, f, p, offset=self.offset)
        for a, f, p in self.terms[1:]:
            g = g + gaits.sinusoid(a, f, p)
        return g


# --- loops of several commensurate frequencies -------------------------------------------------

# (law, its period T (s), a shorter period of one of its terms, at which the loop does not close)
MULTI = {
    # bend at 1 Hz, turn at 2 Hz: one sinusoid term with per-joint frequencies (a Lissajous loop)
    "per-joint-1+2Hz": (Harmonics([0.2, -0.1], [([0.6, 0.5], [1.0, 2.0], [0.4, 0.7])]), 1.0, 0.5),
    # a sum of sinusoids: 1 Hz + 2 Hz in both joints
    "sum-1+2Hz": (Harmonics([0.2, -0.1], [([0.6, 0.5], 1.0, [0.0, np.pi / 2]), ([0.3, -0.2], 2.0, [0.4, 1.0])]),
                  1.0, 0.5),
    # three terms, 1 + 2 + 3 Hz
    "sum-1+2+3Hz": (Harmonics([0.0, 0.1], [([0.5, 0.4], 1.0, [0.0, np.pi / 2]), ([0.2, 0.2], 2.0, [0.3, 0.0]),
                                           ([0.1, -0.1], 3.0, [0.0, 0.5])]), 1.0, 1.0 / 3.0),
    # 0.5 Hz + 1.5 Hz: the period is 2 s, neither 1 s nor 2/3 s
    "sum-0.5+1.5Hz": (Harmonics([0.1, 0.0], [([0.6, 0.6], 0.5, [0.0, np.pi / 2]), ([0.2, 0.1], 1.5, [1.0, 0.0])]),
                      2.0, 2.0 / 3.0),
}


@pytest.mark.parametrize("name", list(MULTI))
def test_multi_frequency_loop_period_is_the_longest(cat, name):
    """The inferred period is the longest of the terms' periods; over it the phase equals the
    oracle's; over a shorter one the loop does not close."""
    law, T, shorter = MULTI[name]
    gait = law.gait()
    r0, _ = law(0.0)
    assert np.max(np.abs(law(T)[0] - r0)) <= PERIOD_TOL and np.max(np.abs(law(shorter)[0] - r0)) > 1e-2
    assert abs(_gait_period(gait) - T) <= PERIOD_TOL
    phase = ld.geometric_phase(cat, gait)
    expected = oracle_phase(cat, law, T)
    assert np.max(np.abs(phase.displacement - expected)) <= ORACLE_TOL
    assert np.linalg.norm(phase.twist) >= NONZERO_PHASE
    with pytest.raises(ValueError, match="does not close"):
        ld.geometric_phase(cat, gait, period=shorter)


def test_serpenoid_plus_sinusoid_period(cat):
    """A 2 Hz serpenoid on the two waist joints plus a 1 Hz sinusoid: period 1 s (the SERPENOID
    branch of the period inference), phase against the oracle."""
    s, lam, f2, a2 = np.array([0.0, 0.25]), 1.0, 2.0, 0.25
    law = Harmonics([0.1, 0.0], [([0.6, 0.6], 1.0, [0.0, np.pi / 2]),
                                 # (a0) sin(2π f t − 2π s/λ)
                                 ([a2, a2], f2, -2.0 * np.pi * s / lam)])
    gait = gaits.sinusoid([0.6, 0.6], 1.0, [0.0, np.pi / 2], offset=[0.1, 0.0]) + \
        gaits.serpenoid(s, wavelength=lam, frequency=f2, amplitude=a2)
    assert abs(_gait_period(gait) - 1.0) <= PERIOD_TOL
    phase = ld.geometric_phase(cat, gait)
    assert np.max(np.abs(phase.displacement - oracle_phase(cat, law, 1.0))) <= ORACLE_TOL
    assert np.linalg.norm(phase.twist) >= NONZERO_PHASE


# --- a periodic tabulated loop -----------------------------------------------------------------

#: samples of the tabulated loop over its period, and its knots (s)
SPLINE_SAMPLES = 40
SPLINE_T0, SPLINE_PERIOD = 0.5, 2.0


def _spline_samples():
    """A two-harmonic loop of period 2 s sampled at SPLINE_SAMPLES + 1 knots from t0 = 0.5 s
    (not 0: the gait wraps time into [t0, t0 + P)); the last sample repeats the first."""
    law = Harmonics([0.1, -0.1], [([0.6, 0.5], 0.5, [0.0, np.pi / 2]), ([0.15, 0.1], 1.0, [0.3, 0.0])])
    t = np.linspace(SPLINE_T0, SPLINE_T0 + SPLINE_PERIOD, SPLINE_SAMPLES + 1)
    y = np.array([law(x)[0] for x in t])
    y[-1] = y[0]
    return t, y


def _spline_law(t, y):
    """scipy's periodic spline through the samples (periodic extrapolation), as the oracle's law."""
    spline = CubicSpline(t, y, axis=0, bc_type="periodic")
    d1 = spline.derivative()
    return lambda x: (spline(x), d1(x))


def test_periodic_tabulated_loop(cat, tmp_path):
    """A periodic spline through sampled joint angles (``tabulated`` and the same table read by
    ``from_csv``, columns in the other order): period = the knot span, phase = the oracle's
    integration over scipy's own evaluation of the spline."""
    t, y = _spline_samples()
    expected = oracle_phase(cat, _spline_law(t, y), SPLINE_PERIOD, breaks=np.mod(t, SPLINE_PERIOD))
    table = gaits.tabulated(t, y, joint_names=["bend", "turn"], bc="periodic")
    path = tmp_path / "waist.csv"
    rows = ["t,turn,bend"] + [f"{x:.17g},{b:.17g},{a:.17g}" for x, (a, b) in zip(t, y)]
    path.write_text("\n".join(rows) + "\n")
    read = gaits.from_csv(path, bc="periodic")
    for gait in (table, read):
        assert abs(_gait_period(gait) - SPLINE_PERIOD) <= PERIOD_TOL
        phase = ld.geometric_phase(cat, gait)
        assert np.max(np.abs(phase.displacement - expected)) <= ORACLE_TOL
        assert np.linalg.norm(phase.twist) >= NONZERO_PHASE


def test_periodic_spline_plus_sinusoid(cat):
    """A 2 s periodic spline plus a 1 Hz sinusoid: period 2 s (the longest term)."""
    t, y = _spline_samples()
    spline = _spline_law(t, y)
    wobble = Harmonics([0.0, 0.0], [([0.1, 0.05], 1.0, [0.0, 1.0])])

    def law(x):
        (a, da), (b, db) = spline(x), wobble(x)
        return a + b, da + db

    gait = gaits.tabulated(t, y, bc="periodic") + wobble.gait()
    assert abs(_gait_period(gait) - SPLINE_PERIOD) <= PERIOD_TOL
    phase = ld.geometric_phase(cat, gait)
    expected = oracle_phase(cat, law, SPLINE_PERIOD, breaks=np.mod(t, SPLINE_PERIOD))
    assert np.max(np.abs(phase.displacement - expected)) <= ORACLE_TOL


# --- convergence order in steps -----------------------------------------------------------------


def _order_case(model, rng):
    """A 1 Hz + 2 Hz loop in every joint of ``model``, random amplitudes, phases, offsets."""
    n = model.nv - model.nv_base
    return Harmonics(rng.uniform(-0.3, 0.3, n), [(rng.uniform(0.3, 0.8, n), 1.0, rng.uniform(-np.pi, np.pi, n)),
                                                 (rng.uniform(0.1, 0.4, n), 2.0, rng.uniform(-np.pi, np.pi, n))])


@pytest.mark.parametrize("which", ["free-cat", "planar-chain-4-s28"])
def test_convergence_order_in_steps(cat, planar, which):
    """|G_steps − G_oracle| falls as steps⁻⁴ (observed order ≥ MIN_ORDER over two doublings), on
    SE(3) and on SE(2); the default 2000 steps reach the oracle to ORACLE_TOL."""
    model = cat if which.startswith("free") else planar
    law = _order_case(model, np.random.default_rng(1))
    gait = law.gait()
    expected = oracle_phase(model, law, 1.0)
    errors = np.array([np.max(np.abs(ld.geometric_phase(model, gait, steps=n).displacement - expected))
                       for n in ORDER_STEPS])
    orders = np.log2(errors[:-1] / errors[1:])
    assert np.all(errors >= ORDER_ERROR_FLOOR), errors
    assert np.all(orders >= MIN_ORDER), (errors, orders)
    phase = ld.geometric_phase(model, gait)
    assert np.max(np.abs(phase.displacement - expected)) <= ORACLE_TOL
    assert np.max(np.abs(phase.twist)) >= NONZERO_PHASE


# --- error branches -------------------------------------------------------------------------------


def _callable_gait():
    """A closed loop as a Python callable gait (no program, so no period to infer)."""
    law = Harmonics([0.0, 0.0], [([0.3, 0.3], 1.0, [0.0, np.pi / 2])])

    def f(t):
        r, rd = law(t)
        return r, rd, np.zeros(2)

    return gaits.from_callable(f, 2)


# (name, gait_loop (built lazily), keyword arguments, ValueError message (a regular expression))
ERRORS = [
    ("steps-zero", lambda: MULTI["sum-1+2Hz"][0].gait(), {"steps": 0},
     re.escape("geometric_phase: steps must be a positive integer, found 0")),
    ("steps-negative", lambda: MULTI["sum-1+2Hz"][0].gait(), {"steps": -5},
     re.escape("geometric_phase: steps must be a positive integer, found -5")),
    ("steps-fraction", lambda: MULTI["sum-1+2Hz"][0].gait(), {"steps": 0.5},
     re.escape("geometric_phase: steps must be a positive integer, found 0.5")),
    ("period-zero", lambda: MULTI["sum-1+2Hz"][0].gait(), {"period": 0.0},
     re.escape("geometric_phase: period must be positive, found 0.0")),
    ("period-negative", lambda: MULTI["sum-1+2Hz"][0].gait(), {"period": -1.0},
     re.escape("geometric_phase: period must be positive, found -1.0")),
    ("period-nan", lambda: MULTI["sum-1+2Hz"][0].gait(), {"period": float("nan")},
     re.escape("geometric_phase: period must be positive, found nan")),
    ("callable-gait-no-period", _callable_gait, {},
     re.escape("geometric_phase: the period of a callable gait is unknown; pass period=")),
    ("ramp", lambda: gaits.ramp(gaits.sinusoid([0.3, 0.3], 1.0), 1.0), {},
     re.escape("geometric_phase: the gait is not periodic (a ramp or a clamped spline); pass period=")),
    ("clamped-spline", lambda: gaits.tabulated(*_spline_samples()), {},
     re.escape("geometric_phase: the gait is not periodic (a ramp or a clamped spline); pass period=")),
    ("constant", lambda: gaits.constant([0.1, 0.2]), {},
     re.escape("geometric_phase: the gait has no periodic term; pass period=")),
    ("zero-amplitude-and-frequency", lambda: gaits.sinusoid([0.0, 0.3], [1.0, 0.0]), {},
     re.escape("geometric_phase: the gait has no periodic term; pass period=")),
    ("zero-amplitude-serpenoid", lambda: gaits.serpenoid([0.1, 0.2], 1.0, 1.0, 0.0) + gaits.constant([0.1, 0.0]),
     {}, re.escape("geometric_phase: the gait has no periodic term; pass period=")),
    ("incommensurate", lambda: gaits.sinusoid([0.3, 0.3], [1.0, np.sqrt(2.0)]), {},
     r"geometric_phase: the gait's periods \[1\.0, 0\.707\d*\] s do not all divide the longest, 1\.0 s .*"
     r"not commensurate.*; pass period="),
    ("commensurate-beyond-the-longest", lambda: gaits.sinusoid([0.3, 0.3], [1.0, 1.5]), {},
     r"geometric_phase: the gait's periods \[1\.0, 0\.666\d*\] s do not all divide the longest, 1\.0 s .*"
     r"common period is longer.*; pass period="),
    ("too-many-joints", lambda: gaits.sinusoid([0.3, 0.3, 0.3], 1.0), {},
     re.escape("geometric_phase: the gait drives 3 joints, model 'cat' has 2")),
    ("named-missing", lambda: gaits.sinusoid([0.3], 1.0, joint_names=["bend"]), {},
     re.escape("geometric_phase: the gait must drive every joint of model 'cat'; missing ['turn'], unknown []")),
    ("named-unknown", lambda: gaits.sinusoid([0.3, 0.3], 1.0, joint_names=["bend", "tail"]), {},
     re.escape("geometric_phase: the gait must drive every joint of model 'cat'; missing ['turn'], "
               "unknown ['tail']")),
    ("gait-does-not-close", lambda: gaits.sinusoid([0.3, 0.3], 1.0), {"period": 0.75},
     r"geometric_phase: the shape loop does not close: \|r\(T\) − r\(0\)\| = 0\.3 \(T = 0\.75 s\); "
     r"pass the gait's period"),
    ("path-does-not-close", lambda: (lambda s: np.array([0.5 * s, 0.0])), {},
     r"geometric_phase: the shape loop does not close: \|r\(1\) − r\(0\)\| = 0\.5; a path s -> r\(s\) "
     r"must return to r\(0\) at s = 1"),
    ("path-wrong-shape", lambda: (lambda s: np.zeros(3)), {},
     re.escape("geometric_phase: the path returns shape (3,), expected (2,)")),
    ("wrong-type", lambda: 3.0, {},
     re.escape("geometric_phase: gait_loop must be a locodyn Gait or a callable s -> r(s), found float")),
    ("wrong-type-array", lambda: np.zeros(2), {},
     re.escape("geometric_phase: gait_loop must be a locodyn Gait or a callable s -> r(s), found ndarray")),
]


@pytest.mark.parametrize("name, make, kwargs, message", ERRORS, ids=[e[0] for e in ERRORS])
def test_errors(cat, name, make, kwargs, message):
    with pytest.raises(ValueError, match=message):
        ld.geometric_phase(cat, make(), **kwargs)


def test_error_fixed_base(random_model):
    fixed = random_model("fixed", "chain", 4, 26).model
    with pytest.raises(ValueError, match=re.escape(f"model {fixed.name!r} has a fixed base: no geometric phase")):
        ld.geometric_phase(fixed, gaits.sinusoid(np.full(fixed.nq, 0.3), 1.0))


def test_period_given_overrides_inference(cat):
    """period= rescues the cases the inference refuses: 1 Hz + 1.5 Hz (common period 2 s) and a
    callable gait; the phase then matches the oracle."""
    law = Harmonics([0.0, 0.1], [([0.5, 0.5], [1.0, 1.5], [0.0, np.pi / 2])])
    phase = ld.geometric_phase(cat, law.gait(), period=2.0)
    assert np.max(np.abs(phase.displacement - oracle_phase(cat, law, 2.0))) <= ORACLE_TOL
    loop = _callable_gait()
    expected = oracle_phase(cat, lambda t: loop(t)[:2], 1.0)
    assert np.max(np.abs(ld.geometric_phase(cat, loop, period=1.0).displacement - expected)) <= ORACLE_TOL
