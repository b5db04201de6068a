"""Gaits r(t): each law against its closed form, its derivatives against finite differences and
against analytic derivatives written out here; ramp continuity; linearity of sums; the spline's
interpolation, C² continuity, cubic reproduction and 4th-order convergence; the kernel called
from another compiled function; the slow Python path; CSV errors naming row and column."""

import re

import numpy as np
import pytest
from numba import njit
from scipy.interpolate import CubicSpline

import locodyn.gaits as gaits
from locodyn.gaits import GaitError

#: r against a closed form evaluated independently (float64 identities, values O(1–100))
CLOSED_FORM_TOL = 1e-12
#: ṙ, r̈ against analytic derivatives written in the test, relative to their scale
ANALYTIC_TOL = 1e-12
#: central finite differences: step (s) and tolerance relative to the derivative's scale
FD_STEP = 1e-5
FD_TOL = 1e-6
#: one-sided limits at a ramp end or a spline knot (t and its float64 neighbour) must agree
CONTINUITY_TOL = 1e-9
#: the spline passes through its samples, and reproduces a cubic with not-a-knot
SPLINE_TOL = 1e-12
#: the error ratio when halving the knot spacing for an O(h⁴) method (ideal 16)
CONVERGENCE_RATIO = (15.0, 17.0)


def assert_close(actual, expected, tol, what):
    """|actual − expected| ≤ tol · max(1, max |expected|), elementwise."""
    actual, expected = np.asarray(actual), np.asarray(expected)
    scale = max(1.0, float(np.max(np.abs(expected))))
    err = float(np.max(np.abs(actual - expected)))
    assert err <= tol * scale, f"{what}: error {err:.3e} > {tol:.1e} × {scale:.3g}"


def assert_fd_derivatives(gait, times):
    """ṙ against the central difference of r, and r̈ against that of ṙ, at each of ``times``."""
    _, rd, rdd = gait.sample(times)
    r_plus, rd_plus, _ = gait.sample(times + FD_STEP)
    r_minus, rd_minus, _ = gait.sample(times - FD_STEP)
    assert_close(rd, (r_plus - r_minus) / (2 * FD_STEP), FD_TOL, "rd vs finite differences of r")
    assert_close(rdd, (rd_plus - rd_minus) / (2 * FD_STEP), FD_TOL, "rdd vs finite differences of rd")


def quintic(x):
    """Smoothstep 10x³ − 15x⁴ + 6x⁵ clipped to [0, 1], with its first two x-derivatives."""
    x = np.clip(x, 0.0, 1.0)
    return (10 * x**3 - 15 * x**4 + 6 * x**5, 30 * x**2 - 60 * x**3 + 30 * x**4, 60 * x - 180 * x**2 + 120 * x**3)


# ---------------------------------------------------------------------------------------------
# analytic laws

def test_sinusoid_closed_form_and_derivatives(rng):
    n = 5
    amp, freq = rng.uniform(-1, 1, n), rng.uniform(0.2, 2.0, n)
    phase, offset = rng.uniform(-np.pi, np.pi, n), rng.uniform(-0.5, 0.5, n)
    gait = gaits.sinusoid(amp, freq, phase, offset)
    times = rng.uniform(-1.0, 3.0, 40)
    r, rd, rdd = gait.sample(times)
    x = 2 * np.pi * np.outer(times, freq) + phase
    assert gait.n == n and gait.compiled
    assert_close(r, offset + amp * np.sin(x), CLOSED_FORM_TOL, "r")
    assert_close(rd, amp * 2 * np.pi * freq * np.cos(x), ANALYTIC_TOL, "rd")
    assert_close(rdd, -amp * (2 * np.pi * freq) ** 2 * np.sin(x), ANALYTIC_TOL, "rdd")
    assert_fd_derivatives(gait, times)
    single = gait(times[0])
    assert all(a.shape == (n,) and a.dtype == np.float64 for a in single)
    assert_close(single[0], r[0], CLOSED_FORM_TOL, "evaluate vs sample")


def test_sinusoid_broadcasts_scalars_to_named_joints():
    gait = gaits.sinusoid(0.3, 1.5, joint_names=("a", "b", "c"))
    r, _, _ = gait(0.1)
    assert gait.n == 3 and gait.joint_names == ("a", "b", "c")
    assert_close(r, np.full(3, 0.3 * np.sin(2 * np.pi * 1.5 * 0.1)), CLOSED_FORM_TOL, "broadcast r")
    with pytest.raises(GaitError, match="amplitude"):
        gaits.sinusoid([1.0, 2.0], 1.0, joint_names=("a", "b", "c"))
    with pytest.raises(GaitError, match="frequency"):
        gaits.sinusoid(1.0, np.nan)


def test_serpenoid_closed_form_and_derivatives(rng):
    s = np.sort(rng.uniform(0.0, 1.0, 8))
    lam, f, a0, a1, phi = 0.7, 1.3, 0.05, 0.4, 0.3
    offset = rng.uniform(-0.1, 0.1, 8)
    gait = gaits.serpenoid(s, wavelength=lam, frequency=f, amplitude=a0, amplitude_slope=a1, phase=phi,
                           offset=offset)
    times = rng.uniform(0.0, 4.0, 30)
    r, rd, rdd = gait.sample(times)
    envelope = a0 + a1 * s
    x = 2 * np.pi * f * times[:, None] - 2 * np.pi * s / lam + phi
    assert_close(r, envelope * np.sin(x) + offset, CLOSED_FORM_TOL, "r")
    assert_close(rd, envelope * 2 * np.pi * f * np.cos(x), ANALYTIC_TOL, "rd")
    assert_close(rdd, -envelope * (2 * np.pi * f) ** 2 * np.sin(x), ANALYTIC_TOL, "rdd")
    assert_fd_derivatives(gait, times)


def test_serpenoid_wave_travels_tailward_at_wavelength_times_frequency(rng):
    # constant envelope: joint j repeats joint i's motion (s_j − s_i)/(λ f) seconds later
    s = np.array([0.0, 0.13, 0.29, 0.5])
    lam, f = 0.8, 0.9
    gait = gaits.serpenoid(s, lam, f, amplitude=0.4)
    times = rng.uniform(0.0, 2.0, 20)
    r_head = gait.sample(times)[0][:, 0]
    for j in range(1, 4):
        delay = (s[j] - s[0]) / (lam * f)
        assert_close(gait.sample(times + delay)[0][:, j], r_head, CLOSED_FORM_TOL, f"joint {j} delayed")
    with pytest.raises(GaitError, match="wavelength"):
        gaits.serpenoid(s, 0.0, f, amplitude=0.4)


def test_constant():
    gait = gaits.constant([0.1, -0.2], joint_names=("hip", "knee"))
    r, rd, rdd = gait(12.5)
    assert np.array_equal(r, [0.1, -0.2]) and not rd.any() and not rdd.any()


# ---------------------------------------------------------------------------------------------
# ramp and sums

def test_ramp_follows_the_product_rule(rng):
    child = gaits.sinusoid(rng.uniform(0.5, 1, 3), rng.uniform(0.5, 2, 3), rng.uniform(0, 1, 3), 0.2)
    start, duration = 0.5, 1.7
    gait = gaits.ramp(child, duration, start=start)
    times = rng.uniform(0.0, 3.0, 50)
    g, gd, gdd = child.sample(times)
    S, dS, ddS = (v[:, None] for v in quintic((times - start) / duration))
    sd, sdd = dS / duration, ddS / duration**2
    r, rd, rdd = gait.sample(times)
    assert_close(r, S * g, CLOSED_FORM_TOL, "r = σ g")
    assert_close(rd, sd * g + S * gd, ANALYTIC_TOL, "rd")
    assert_close(rdd, sdd * g + 2 * sd * gd + S * gdd, ANALYTIC_TOL, "rdd")
    assert_fd_derivatives(gait, times)


def test_ramp_is_c2_at_both_ends_and_equals_the_child_after(rng):
    child = gaits.sinusoid([0.7, -0.4], [1.1, 0.6], [0.4, 1.0], [0.3, 0.1])
    duration = 2.0
    gait = gaits.ramp(child, duration)
    for edge in (0.0, duration):
        left = gait(np.nextafter(edge, -np.inf))
        right = gait(np.nextafter(edge, np.inf))
        for name, a, b in zip(("r", "rd", "rdd"), left, right):
            assert_close(a, b, CONTINUITY_TOL, f"{name} at t = {edge}")
    assert all(not v.any() for v in gait(-0.3)) and all(not v.any() for v in gait(0.0))
    times = rng.uniform(duration, duration + 5.0, 20)
    for a, b in zip(gait.sample(times), child.sample(times)):
        assert np.array_equal(a, b)
    # inside the ramp the gait differs from the child: the check above is not vacuous
    assert np.abs(gait(0.5 * duration)[0] - child(0.5 * duration)[0]).min() > 0.01


def test_nested_ramps_multiply_and_distribute_over_sums(rng):
    g1 = gaits.sinusoid([0.4, 0.2], [1.0, 2.0])
    g2 = gaits.constant([0.3, -0.1]) + gaits.sinusoid(0.1, 3.0, joint_names=None, offset=[0.0, 0.0])
    times = rng.uniform(-0.5, 4.0, 40)
    for a, b in zip(gaits.ramp(g1 + g2, 1.5).sample(times),
                    (gaits.ramp(g1, 1.5) + gaits.ramp(g2, 1.5)).sample(times)):
        assert_close(a, b, CLOSED_FORM_TOL, "ramp(g1 + g2) = ramp(g1) + ramp(g2)")
    twice = gaits.ramp(gaits.ramp(g1, 1.0), 3.0, start=0.5)
    S1, dS1, ddS1 = (v[:, None] for v in quintic(times / 1.0))
    S2, dS2, ddS2 = (v[:, None] for v in quintic((times - 0.5) / 3.0))
    dS2, ddS2 = dS2 / 3.0, ddS2 / 9.0
    # (σ1 σ2)' = σ1' σ2 + σ1 σ2',  (σ1 σ2)'' = σ1'' σ2 + 2 σ1' σ2' + σ1 σ2''
    P, dP, ddP = S1 * S2, dS1 * S2 + S1 * dS2, ddS1 * S2 + 2 * dS1 * dS2 + S1 * ddS2
    g, gd, gdd = g1.sample(times)
    r, rd, rdd = twice.sample(times)
    assert_close(r, P * g, CLOSED_FORM_TOL, "r of a nested ramp")
    assert_close(rd, dP * g + P * gd, ANALYTIC_TOL, "rd of a nested ramp")
    assert_close(rdd, ddP * g + 2 * dP * gd + P * gdd, ANALYTIC_TOL, "rdd of a nested ramp")


def test_sums_are_linear(rng):
    parts = [gaits.sinusoid(rng.uniform(size=4), rng.uniform(0.5, 2, 4), rng.uniform(size=4)),
             gaits.serpenoid(np.linspace(0, 1, 4), 0.9, 1.2, 0.3, amplitude_slope=0.2),
             gaits.tabulated(np.linspace(0, 2, 9), rng.normal(size=(9, 4))),
             gaits.constant(rng.normal(size=4))]
    times = rng.uniform(0.0, 2.0, 30)
    expected = [np.sum([p.sample(times)[k] for p in parts], axis=0) for k in range(3)]
    for total in (parts[0] + parts[1] + parts[2] + parts[3], gaits.sum_of(*parts), sum(parts)):
        for k in range(3):
            assert_close(total.sample(times)[k], expected[k], CLOSED_FORM_TOL, f"sum, output {k}")
    with pytest.raises(GaitError, match="numbers of joints"):
        parts[0] + gaits.constant([1.0, 2.0])
    with pytest.raises(GaitError, match="different joints"):
        gaits.constant([0.0], joint_names=("a",)) + gaits.constant([0.0], joint_names=("b",))


# ---------------------------------------------------------------------------------------------
# tabulated gaits (C² cubic spline)

def random_knots(rng, m, t0=0.0, t1=2.0):
    gaps = rng.uniform(0.5, 1.5, m - 1)
    return t0 + (t1 - t0) * np.concatenate([[0.0], np.cumsum(gaps) / gaps.sum()])


def test_spline_interpolates_the_samples_and_is_c2_at_the_knots(rng):
    t = random_knots(rng, 12)
    y = rng.normal(size=(12, 3))
    gait = gaits.tabulated(t, y)
    assert_close(gait.sample(t)[0], y, SPLINE_TOL, "r at the knots")
    for tk in t[1:-1]:
        left, right = gait(np.nextafter(tk, -np.inf)), gait(tk)
        for name, a, b in zip(("r", "rd", "rdd"), left, right):
            assert_close(a, b, CONTINUITY_TOL, f"{name} at knot {tk}")
    # third derivative jumps at knots: the continuity check compares two different cubics
    inner = t[2:-2]
    jerk_left = (gait.sample(inner - 1e-3)[2] - gait.sample(inner - 2e-3)[2])
    jerk_right = (gait.sample(inner + 2e-3)[2] - gait.sample(inner + 1e-3)[2])
    assert np.abs(jerk_left - jerk_right).max() > 1e-4


def test_spline_derivatives_match_scipy_and_finite_differences(rng):
    t = random_knots(rng, 10)
    y = rng.normal(size=(10, 2))
    mid = 0.5 * (t[:-1] + t[1:])
    inside = np.concatenate([mid, t[:-1] + 0.3 * np.diff(t)])
    for bc in ("not-a-knot", "natural", "clamped"):
        gait = gaits.tabulated(t, y, bc=bc)
        reference = CubicSpline(t, y, bc_type=bc)
        for k, value in enumerate(gait.sample(inside)):
            assert_close(value, reference(inside, k), SPLINE_TOL, f"{bc}: derivative {k} vs scipy")
        assert_fd_derivatives(gait, inside)


def test_spline_reproduces_a_cubic_with_not_a_knot(rng):
    t = random_knots(rng, 7, -1.0, 1.5)
    coef = rng.normal(size=(4, 2))  # p_j(t) = Σ_k coef[k, j] t^k
    p = lambda x: coef[0] + coef[1] * x + coef[2] * x**2 + coef[3] * x**3  # noqa: E731
    dp = lambda x: coef[1] + 2 * coef[2] * x + 3 * coef[3] * x**2  # noqa: E731
    ddp = lambda x: 2 * coef[2] + 6 * coef[3] * x  # noqa: E731
    gait = gaits.tabulated(t, p(t[:, None]))
    x = rng.uniform(t[0], t[-1], 50)[:, None]
    r, rd, rdd = gait.sample(x[:, 0])
    assert_close(r, p(x), SPLINE_TOL, "cubic r")
    assert_close(rd, dp(x), SPLINE_TOL, "cubic rd")
    assert_close(rdd, ddp(x), SPLINE_TOL, "cubic rdd")


def test_spline_converges_at_fourth_order_on_a_sine():
    # interior error ≈ h⁴ max|r⁗|/384; near the ends not-a-knot has a boundary layer that, for
    # this odd sine, converges faster still, so the whole interval is only bounded below
    interior, whole = np.linspace(0.25, 0.75, 1001), np.linspace(0.0, 1.0, 2001)
    errors = []
    for m in (11, 21, 41, 81):
        t = np.linspace(0.0, 1.0, m)
        gait = gaits.tabulated(t, np.sin(2 * np.pi * t))
        errors.append([np.abs(gait.sample(x)[0][:, 0] - np.sin(2 * np.pi * x)).max() for x in (interior, whole)])
    errors = np.array(errors)
    ratios = errors[:-1] / errors[1:]
    low, high = CONVERGENCE_RATIO
    assert np.all((ratios[:, 0] > low) & (ratios[:, 0] < high)), ratios
    assert np.all(ratios[:, 1] > low), ratios


def test_spline_clamps_outside_the_samples(rng):
    t = random_knots(rng, 6)
    y = rng.normal(size=(6, 2))
    gait = gaits.tabulated(t, y)
    for time, end in ((t[0] - 0.5, y[0]), (t[-1] + 3.0, y[-1])):
        r, rd, rdd = gait(time)
        assert_close(r, end, SPLINE_TOL, f"held value at t = {time}")
        assert not rd.any() and not rdd.any()


def test_periodic_spline_wraps_and_is_c2_across_the_period(rng):
    t = random_knots(rng, 9, 0.25, 1.25)
    y = rng.normal(size=(9, 2))
    y[-1] = y[0]
    gait = gaits.tabulated(t, y, bc="periodic")
    period = t[-1] - t[0]
    for name, a, b in zip(("r", "rd", "rdd"), gait(np.nextafter(t[-1], -np.inf)), gait(t[0])):
        assert_close(a, b, CONTINUITY_TOL, f"{name} across the period")
    x = rng.uniform(t[0], t[-1], 20)
    reference = CubicSpline(t, y, bc_type="periodic")
    for shift in (-2, 0, 1, 3):
        for k, value in enumerate(gait.sample(x + shift * period)):
            assert_close(value, reference(x, k), SPLINE_TOL, f"derivative {k}, {shift} periods away")


# ---------------------------------------------------------------------------------------------
# compiled and Python paths

@njit
def accumulate_power(ops, params, times, torque):
    """Σ_k τ · ṙ(t_k): a compiled caller of the gait kernel, as a simulator would be."""
    n = ops[0]
    r, rd, rdd = np.empty(n), np.empty(n), np.empty(n)
    total = 0.0
    for k in range(times.shape[0]):
        gaits.evaluate_program(ops, params, times[k], r, rd, rdd)
        for i in range(n):
            total += torque[i] * rd[i]
    return total


def test_kernel_is_callable_from_compiled_code(rng):
    t = random_knots(rng, 8)
    gait = gaits.ramp(gaits.serpenoid([0.1, 0.3, 0.5], 0.6, 1.0, 0.2) + gaits.tabulated(t, rng.normal(size=(8, 3))),
                      0.8) + gaits.constant([0.0, 0.1, 0.2])
    times = rng.uniform(0.0, 2.0, 25)
    torque = rng.normal(size=3)
    expected = float(np.sum(gait.sample(times)[1] @ torque))
    assert abs(accumulate_power(gait.ops, gait.params, times, torque) - expected) <= CLOSED_FORM_TOL * (
        1 + abs(expected))
    assert not gait.ops.flags.writeable and not gait.params.flags.writeable


def test_malformed_programs_are_refused_before_reaching_the_kernel():
    good = gaits.sinusoid([0.1, 0.2], 1.0)
    short = good.params[:-1]
    with pytest.raises(GaitError, match="instruction 0"):
        gaits.Gait(2, None, good.ops, short)  # the kernel would read past params
    ops = good.ops.copy()
    ops[2] = 99  # unknown op code
    with pytest.raises(GaitError, match="code 99"):
        gaits.Gait(2, None, ops, good.params)
    with pytest.raises(GaitError, match="joint names"):
        gaits.Gait(2, ("a",), good.ops, good.params)
    assert gaits.Gait(2, None, good.ops.copy(), good.params.copy())(0.3)[0].shape == (2,)


def test_python_callable_path(rng):
    amp, w = np.array([0.5, 0.2]), np.array([2.0, 3.0])

    def law(t):
        return amp * np.sin(w * t), amp * w * np.cos(w * t), -amp * w**2 * np.sin(w * t)

    gait = gaits.from_callable(law, 2)
    assert gait.ops is None and not gait.compiled and gaits.as_gait(law, 2).n == 2
    compiled = gaits.sinusoid(amp, w / (2 * np.pi))
    times = rng.uniform(0.0, 3.0, 15)
    for slow, fast in ((gait, compiled), (gaits.ramp(gait, 1.0), gaits.ramp(compiled, 1.0)),
                       (gait + compiled, compiled + compiled)):
        for k, (a, b) in enumerate(zip(slow.sample(times), fast.sample(times))):
            assert_close(a, b, CLOSED_FORM_TOL, f"callable vs compiled, output {k}")
    assert_fd_derivatives(gaits.ramp(gait, 1.0), times)
    with pytest.raises(GaitError, match="shape"):
        gaits.from_callable(lambda t: (np.zeros(3), np.zeros(2), np.zeros(2)), 2)(0.0)
    with pytest.raises(GaitError, match="drives 2 joints"):
        gaits.as_gait(gait, 3)


# ---------------------------------------------------------------------------------------------
# CSV files

def write(tmp_path, text, name="gait.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_csv_selects_joints_by_name_and_interpolates(tmp_path, rng):
    t = np.linspace(0.0, 1.0, 11)
    table = np.column_stack([t, np.sin(t), np.cos(t), t**2])
    lines = ["# tracked at 10 Hz", "time,hip,knee,ankle"] + [",".join(f"{v:.17g}" for v in row) for row in table]
    path = write(tmp_path, "\n".join(lines) + "\n\n")
    gait = gaits.from_csv(path, joint_names=("ankle", "hip"))
    assert gait.n == 2 and gait.joint_names == ("ankle", "hip")
    assert_close(gait.sample(t)[0], table[:, [3, 1]], SPLINE_TOL, "CSV samples")
    all_joints = gaits.from_csv(path)
    assert all_joints.joint_names == ("hip", "knee", "ankle")
    in_degrees = write(tmp_path, "t,a\n" + "".join(f"{x},{float(np.rad2deg(v))!r}\n" for x, v in zip(t, np.sin(t))),
                       "deg.csv")
    assert_close(gaits.from_csv(in_degrees, degrees=True).sample(t)[0][:, 0], np.sin(t), SPLINE_TOL, "degrees")


GOOD_ROWS = "0,0.1,0.2\n0.1,0.2,0.3\n0.2,0.3,0.4\n0.3,0.4,0.5\n"

# (case id, file text, joint_names, bc, fragments of the message besides the file name)
CSV_CASES = [
    ("empty_file", "", None, "not-a-knot", ["empty file"]),
    ("only_comments", "# nothing\n\n", None, "not-a-knot", ["empty file"]),
    ("no_time_column", "frame,a,b\n" + GOOD_ROWS, None, "not-a-knot", ["row 1", "column 'frame'", "'t' or 'time'"]),
    ("no_joint_column", "t\n0\n1\n2\n3\n", None, "not-a-knot", ["row 1", "column 't'", "no joint column"]),
    ("duplicate_column", "t,a,a\n" + GOOD_ROWS, None, "not-a-knot", ["row 1", "column 'a'", "duplicate"]),
    ("missing_joint", "t,a,b\n" + GOOD_ROWS, ("a", "tail"), "not-a-knot", ["row 1", "column 'tail'", "missing"]),
    ("non_numeric", "t,a,b\n0,0.1,0.2\n0.1,0.2,0.3\n0.2,0.3,abc\n0.3,0.4,0.5\n", None, "not-a-knot",
     ["row 4", "column 'b'", "'abc' is not a number"]),
    ("empty_cell", "t,a,b\n0,0.1,0.2\n0.1,,0.3\n0.2,0.3,0.4\n0.3,0.4,0.5\n", None, "not-a-knot",
     ["row 3", "column 'a'", "empty cell"]),
    ("nan", "t,a,b\n" + GOOD_ROWS + "0.4,nan,0.6\n", None, "not-a-knot", ["row 6", "column 'a'", "not finite"]),
    ("inf_time", "t,a,b\n0,0.1,0.2\ninf,0.2,0.3\n0.2,0.3,0.4\n0.3,0.4,0.5\n", None, "not-a-knot",
     ["row 3", "column 't'", "not finite"]),
    ("repeated_time", "t,a,b\n0,0.1,0.2\n0.1,0.2,0.3\n0.1,0.3,0.4\n0.3,0.4,0.5\n", None, "not-a-knot",
     ["row 4", "column 't'", "strictly increasing"]),
    ("decreasing_time", "time,a,b\n0,0.1,0.2\n0.1,0.2,0.3\n0.2,0.3,0.4\n0.15,0.4,0.5\n", None, "not-a-knot",
     ["row 5", "column 'time'", "strictly increasing"]),
    ("three_samples", "t,a,b\n0,0.1,0.2\n0.1,0.2,0.3\n0.2,0.3,0.4\n", None, "not-a-knot",
     ["3 samples", "row 4", "column 't'", "at least 4"]),
    ("missing_cell", "t,a,b\n0,0.1,0.2\n0.1,0.2\n0.2,0.3,0.4\n0.3,0.4,0.5\n", None, "not-a-knot",
     ["row 3", "column 'b'", "missing cell"]),
    ("extra_cell", "t,a,b\n0,0.1,0.2\n0.1,0.2,0.3,9\n0.2,0.3,0.4\n0.3,0.4,0.5\n", None, "not-a-knot",
     ["row 3", "column 4", "extra cell"]),
    ("periodic_ends_differ", "t,a,b\n" + GOOD_ROWS, None, "periodic", ["row 5", "column 'a'", "periodic"]),
    ("comment_lines_keep_file_rows", "# from video\nt,a\n0,0\n0.1,0.2\n\n0.2,NaN\n0.3,0.4\n", None, "not-a-knot",
     ["row 6", "column 'a'", "not finite"]),
    ("bad_bc", "t,a,b\n" + GOOD_ROWS, None, "cubic", ["bc must be one of"]),
]


@pytest.mark.parametrize("text, joint_names, bc, fragments", [c[1:] for c in CSV_CASES],
                         ids=[c[0] for c in CSV_CASES])
def test_csv_errors_name_row_and_column(tmp_path, text, joint_names, bc, fragments):
    path = write(tmp_path, text, "tracked_eel.csv")
    with pytest.raises(GaitError) as err:
        gaits.from_csv(path, joint_names=joint_names, bc=bc)
    message = str(err.value)
    for fragment in [str(path)] + fragments:
        assert fragment in message, f"{fragment!r} not in {message!r}"


def test_csv_ignores_bad_cells_in_unused_columns_and_reports_missing_files(tmp_path):
    path = write(tmp_path, "t,a,junk\n0,0.1,x\n0.1,0.2,nan\n0.2,0.3,\n0.3,0.4,?\n")
    assert gaits.from_csv(path, joint_names=["a"]).n == 1
    with pytest.raises(GaitError, match="no such file"):
        gaits.from_csv(tmp_path / "absent.csv")


def test_tabulated_array_errors_name_sample_and_column():
    t = np.array([0.0, 0.1, 0.2, 0.3, 0.4])
    y = np.zeros((5, 2))
    y[3, 1] = np.nan
    with pytest.raises(GaitError, match=r"sample 3, column 'knee'.*not finite"):
        gaits.tabulated(t, y, joint_names=("hip", "knee"))
    with pytest.raises(GaitError, match=r"sample 2, column 't'.*strictly increasing"):
        gaits.tabulated([0.0, 0.2, 0.1, 0.3], np.zeros(4))
    with pytest.raises(GaitError, match="shape"):
        gaits.tabulated(t, np.zeros((4, 2)))


# --- the period of a gait ----------------------------------------------------------------

#: r(t + T) = r(t) (and ṙ, r̈) for the period a gait reports, relative to max(1, |r̈|)
PERIOD_REPEAT_TOL = 1e-9
#: the gait must not repeat at T/2: some sample differs by at least this much
NOT_SHORTER = 1e-3
PERIOD_TIMES = np.linspace(0.0, 0.9, 10)
_T_SPLINE = np.linspace(0.5, 2.5, 9)
_R_SPLINE = np.stack([np.sin(np.pi * (_T_SPLINE - 0.5)), np.cos(np.pi * (_T_SPLINE - 0.5)) ** 3], axis=1)

PERIODIC = {
    "1Hz+2Hz-per-joint": (lambda: gaits.sinusoid([0.3, 0.2], [1.0, 2.0]), 1.0),
    "0.5Hz+1.5Hz-sum": (lambda: gaits.sinusoid(0.3, 0.5) + gaits.sinusoid(0.1, 1.5, phase=0.4), 2.0),
    "serpenoid-2Hz+sinusoid-1Hz": (lambda: gaits.serpenoid([0.1, 0.2], 1.0, 2.0, 0.4)
                                   + gaits.sinusoid([0.1, 0.0], 1.0), 1.0),
    "periodic-spline-2s": (lambda: gaits.tabulated(_T_SPLINE, _R_SPLINE, bc="periodic"), 2.0),
    "spline+zero-amplitude-term": (lambda: gaits.tabulated(_T_SPLINE, _R_SPLINE, bc="periodic")
                                   + gaits.sinusoid([0.0, 0.0], 7.3), 2.0),
}


@pytest.mark.parametrize("case", list(PERIODIC))
def test_period_is_the_smallest_shift_that_repeats_the_gait(case):
    make, expected = PERIODIC[case]
    gait = make()
    T = gait.period()
    assert T == pytest.approx(expected, rel=1e-15)
    now, later, half = gait.sample(PERIOD_TIMES), gait.sample(PERIOD_TIMES + T), gait.sample(PERIOD_TIMES + T / 2)
    for a, b in zip(now, later):
        assert np.max(np.abs(a - b)) <= PERIOD_REPEAT_TOL * max(1.0, np.max(np.abs(now[2])))
    assert max(np.max(np.abs(a - b)) for a, b in zip(now, half)) > NOT_SHORTER


NOT_PERIODIC = {
    "ramp": (lambda: gaits.ramp(gaits.sinusoid(0.3, 1.0), 1.0), "not periodic (a ramp or a clamped spline)"),
    "clamped-spline": (lambda: gaits.tabulated(_T_SPLINE, _R_SPLINE), "not periodic (a ramp or a clamped spline)"),
    "constant": (lambda: gaits.constant([0.1, 0.2]), "no periodic term"),
    "zero-frequency": (lambda: gaits.sinusoid(0.3, 0.0, offset=0.1), "no periodic term"),
    "callable": (lambda: gaits.from_callable(lambda t: (np.zeros(1), np.zeros(1), np.zeros(1)), 1),
                 "the period of a callable gait is unknown"),
    "incommensurate": (lambda: gaits.sinusoid([0.3, 0.2], [1.0, np.sqrt(2.0)]), "do not all divide the longest"),
    "common-period-longer": (lambda: gaits.sinusoid([0.3, 0.2], [1.0, 1.5]), "do not all divide the longest"),
}


@pytest.mark.parametrize("case", list(NOT_PERIODIC))
def test_period_refuses_what_it_cannot_infer(case):
    make, words = NOT_PERIODIC[case]
    with pytest.raises(GaitError, match=re.escape(words)):
        make().period()
