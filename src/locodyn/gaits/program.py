"""Gait programs: op codes, the Numba kernel that evaluates them, and the immutable ``Gait``.

A compiled gait is a *sum of terms*; each term is one leaf law multiplied by zero or more
start-up ramps,

    r(t) = Σ_k (Π_j σ_kj(t)) g_k(t),

so sums (SUM) are the instruction stream itself and a ramp of a sum is distributed over its
terms when the program is built; the kernel then needs no stack and no scratch memory.

Layout of the two arrays handed to :func:`evaluate_program`:

* ``ops`` (int64, flat): ``ops[0] = n`` (driven joints), ``ops[1] = K`` (instructions), then K
  instructions of ``OP_WIDTH`` ints ``(code, offset into params, arg0, arg1)``:

  =========  ================================================================================
  RAMP       params[o:o+2] = (start t0 s, duration T s); multiplies the next leaf by σ(t)
  CONSTANT   params[o:o+n] = r (rad or m)
  SINUSOID   params[o:o+4n] = amplitude (n), frequency (n, Hz), phase (n, rad), offset (n)
  SERPENOID  params[o:o+5] = (f Hz, λ m, φ rad, a0 rad, a1 rad/m), then s (n, m), offset (n)
  SPLINE     arg0 = m knots, arg1 = 1 to wrap t periodically (0: clamp);
             params[o:o+m] = knots (s), then coefficients c (4, m − 1, n) row-major, with
             r_i(t) = Σ_k c[k, j, i] (t − t_j)^(3−k) on [t_j, t_{j+1}]
  =========  ================================================================================

A term is ``RAMP* leaf``; an empty program (K = 0) is r ≡ 0.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from numba import njit

from locodyn.program_layout import O_ARG0, O_ARG1, O_CODE, O_OFFSET, OP_WIDTH

# op codes
CONSTANT, SINUSOID, SERPENOID, SPLINE, RAMP = 1, 2, 3, 4, 5
LEAVES = (CONSTANT, SINUSOID, SERPENOID, SPLINE)
# ops = [n, K, (code, offset, arg0, arg1) × K]
HEADER = 2
# serpenoid scalar parameters, then s (n), offset (n)
S_FREQ, S_WAVELENGTH, S_PHASE, S_A0, S_A1, N_SERPENOID = 0, 1, 2, 3, 4, 5

TWO_PI = 2.0 * np.pi
#: a term's period p divides the gait's period T when T / p is an integer to this tolerance
PERIOD_DIVIDES_TOL = 1e-9


class GaitError(ValueError):
    """A gait description (law parameters, sample table, CSV file) is invalid.

    For CSV files the message names the file, the row (1-based as in the file, the header is
    row 1) and the column.
    """


@njit(cache=True)
def smoothstep(t0, duration, t):
    """Quintic smoothstep σ(t) = S(x), x = (t − t0)/T, S = 10x³ − 15x⁴ + 6x⁵ on [0, 1], 0 before,
    1 after; returns (σ, σ̇, σ̈) (1, 1/s, 1/s²). S' = S'' = 0 at x = 0 and 1, so σ is C²."""
    x = (t - t0) / duration
    if x <= 0.0:
        return 0.0, 0.0, 0.0
    if x >= 1.0:
        return 1.0, 0.0, 0.0
    # S = x³(10 − 15x + 6x²),  S' = 30x²(1 − x)²,  S'' = 60x(1 − x)(1 − 2x)
    s = x * x * x * (10.0 + x * (-15.0 + 6.0 * x))
    ds = 30.0 * x * x * (1.0 - x) * (1.0 - x) / duration
    dds = 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x) / (duration * duration)
    return s, ds, dds


@njit(cache=True)
def _add_term(r, rd, rdd, i, s0, s1, s2, g0, g1, g2):
    # (σ g)' = σ' g + σ g',  (σ g)'' = σ'' g + 2 σ' g' + σ g''
    r[i] += s0 * g0
    rd[i] += s1 * g0 + s0 * g1
    rdd[i] += s2 * g0 + 2.0 * s1 * g1 + s0 * g2


@njit(cache=True)
def _spline_segment(params, knots, m, periodic, t):
    """(segment j, local time t − t_j, hold) for a spline with m knots at params[knots:];
    hold = True outside the samples when not periodic (end value, zero derivatives)."""
    x0 = params[knots]
    xn = params[knots + m - 1]
    tt = t
    hold = False
    if periodic:
        # wrap into [t_0, t_N): t ← t_0 + (t − t_0) mod P
        period = xn - x0
        tt = t - period * np.floor((t - x0) / period)
        if tt >= xn or tt < x0:
            tt = x0
    elif t < x0:
        return 0, 0.0, True
    elif t > xn:
        tt = xn
        hold = True
    # binary search: t_lo ≤ tt < t_hi (tt = t_N falls in the last segment)
    lo = 0
    hi = m - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if params[knots + mid] <= tt:
            lo = mid
        else:
            hi = mid
    return lo, tt - params[knots + lo], hold


@njit(cache=True)
def evaluate_program(ops, params, t, r, rd, rdd):
    """Write r(t), ṙ(t), r̈(t) (n,) of the gait program (ops, params) at time t (s) into the
    caller-owned arrays r, rd, rdd (rad or m, per s, per s²). No allocation: callable from a
    simulator kernel at every integrator stage."""
    n = ops[0]
    for i in range(n):
        r[i] = 0.0
        rd[i] = 0.0
        rdd[i] = 0.0
    # factor of the current term Π σ_j and its two derivatives
    s0, s1, s2 = 1.0, 0.0, 0.0
    for k in range(ops[1]):
        b = HEADER + OP_WIDTH * k
        code = ops[b + O_CODE]
        o = ops[b + O_OFFSET]
        if code == RAMP:
            a0, a1, a2 = smoothstep(params[o], params[o + 1], t)
            # product rule for (s σ), (s σ)', (s σ)''
            s0, s1, s2 = s0 * a0, s1 * a0 + s0 * a1, s2 * a0 + 2.0 * s1 * a1 + s0 * a2
            continue
        if code == CONSTANT:
            for i in range(n):
                _add_term(r, rd, rdd, i, s0, s1, s2, params[o + i], 0.0, 0.0)
        elif code == SINUSOID:
            # r = c + A sin(ωt + φ),  ṙ = A ω cos(ωt + φ),  r̈ = −A ω² sin(ωt + φ),  ω = 2πf
            for i in range(n):
                amp = params[o + i]
                w = TWO_PI * params[o + n + i]
                x = w * t + params[o + 2 * n + i]
                sx = np.sin(x)
                _add_term(r, rd, rdd, i, s0, s1, s2,
                          params[o + 3 * n + i] + amp * sx, amp * w * np.cos(x), -amp * w * w * sx)
        elif code == SERPENOID:
            # r_i = (a0 + a1 s_i) sin(2πf t − 2π s_i/λ + φ) + c_i
            w = TWO_PI * params[o + S_FREQ]
            k_wave = TWO_PI / params[o + S_WAVELENGTH]
            for i in range(n):
                s = params[o + N_SERPENOID + i]
                amp = params[o + S_A0] + params[o + S_A1] * s
                x = w * t - k_wave * s + params[o + S_PHASE]
                sx = np.sin(x)
                _add_term(r, rd, rdd, i, s0, s1, s2, params[o + N_SERPENOID + n + i] + amp * sx,
                          amp * w * np.cos(x), -amp * w * w * sx)
        elif code == SPLINE:
            m = ops[b + O_ARG0]
            j, h, hold = _spline_segment(params, o, m, ops[b + O_ARG1] != 0, t)
            c = o + m + j * n  # c[k, j, i] = params[c + k (m − 1) n + i]
            step = (m - 1) * n
            for i in range(n):
                c0 = params[c + i]
                c1 = params[c + step + i]
                c2 = params[c + 2 * step + i]
                c3 = params[c + 3 * step + i]
                # Horner: r = ((c0 h + c1) h + c2) h + c3,  ṙ = (3c0 h + 2c1) h + c2,  r̈ = 6c0 h + 2c1
                g0 = ((c0 * h + c1) * h + c2) * h + c3
                if hold:
                    _add_term(r, rd, rdd, i, s0, s1, s2, g0, 0.0, 0.0)
                else:
                    _add_term(r, rd, rdd, i, s0, s1, s2, g0, (3.0 * c0 * h + 2.0 * c1) * h + c2,
                              6.0 * c0 * h + 2.0 * c1)
        s0, s1, s2 = 1.0, 0.0, 0.0


@njit(cache=True)
def sample_program(ops, params, times, r, rd, rdd):
    """Evaluate the program at each of ``times`` (T,) into r, rd, rdd (T, n)."""
    for k in range(times.shape[0]):
        evaluate_program(ops, params, times[k], r[k], rd[k], rdd[k])


def _frozen(a, dtype):
    a = np.array(a, dtype=dtype)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False, repr=False)
class Gait:
    """An imposed shape motion r(t) with exact ṙ(t), r̈(t). Immutable.

    Attributes:
        n: number of driven joints.
        joint_names: tuple of n names, or None (the joints are then taken in model order).
        ops, params: the program (read-only int64 and float64 arrays, see the module
            docstring), evaluated by :func:`evaluate_program`; both None for a gait wrapping a
            Python callable (the slow path: each evaluation is a Python call).
        function: the wrapped callable ``f(t) -> (r, ṙ, r̈)`` of the slow path, else None.
    """

    n: int
    joint_names: tuple | None
    ops: np.ndarray | None
    params: np.ndarray | None
    function: Callable | None = None

    def __post_init__(self):
        if (self.ops is None) != (self.params is None) or (self.ops is None) == (self.function is None):
            raise GaitError("a Gait holds exactly one of: a program (ops and params), a Python function")
        object.__setattr__(self, "n", int(self.n))
        if self.joint_names is not None:
            object.__setattr__(self, "joint_names", tuple(str(name) for name in self.joint_names))
        if self.ops is not None:
            # the kernel does no bounds checks: check the program once, here
            object.__setattr__(self, "ops", _frozen(self.ops, np.int64))
            object.__setattr__(self, "params", _frozen(self.params, np.float64))
            check_program(self.n, self.ops, self.params)
            # writable copies for the kernel calls: the simulator's stage evaluates writable
            # arrays, and a read-only argument would compile the kernel a second time (1 s)
            object.__setattr__(self, "_kernel_program", (self.ops.copy(), self.params.copy()))
        if self.joint_names is not None and len(self.joint_names) != self.n:
            raise GaitError(f"{len(self.joint_names)} joint names for a gait of {self.n} joints")

    @property
    def compiled(self) -> bool:
        """True when the gait is a program (fast path), False for a wrapped callable."""
        return self.ops is not None

    def period(self) -> float:
        """The period T (s) of a periodic gait, r(t + T) = r(t) for every t: 1/f of a sinusoid
        or serpenoid, the knot span of a periodic spline; with several terms, the longest of
        their periods, which every other period must divide (1 Hz + 2 Hz: 1 s).

        Raises:
            GaitError: a callable gait (its period is unknown), a ramp or a clamped spline (not
                periodic), no term with a non-zero amplitude and frequency, or periods that do
                not all divide the longest (1 Hz + √2 Hz has no period; 1 Hz + 1.5 Hz has 2 s,
                longer than its terms': not inferred).
        """
        if self.ops is None:
            raise GaitError("the period of a callable gait is unknown")
        n, par = self.n, self.params
        periods = []
        for code, o, arg0, arg1 in instructions(self.ops):
            if code == RAMP or (code == SPLINE and not arg1):
                raise GaitError("the gait is not periodic (a ramp or a clamped spline)")
            # T = 1/f for each sinusoid component and serpenoid with a non-zero amplitude
            if code == SINUSOID:
                amp, freq = par[o:o + n], par[o + n:o + 2 * n]
                periods += [1.0 / abs(f) for a, f in zip(amp, freq) if a != 0.0 and f != 0.0]
            elif code == SERPENOID and (par[o + S_A0] != 0.0 or par[o + S_A1] != 0.0):
                periods.append(1.0 / abs(par[o + S_FREQ]))
            elif code == SPLINE:
                periods.append(par[o + arg0 - 1] - par[o])  # t_N − t_0
        if not periods:
            raise GaitError("the gait has no periodic term")
        T = max(periods)
        if any(abs(T / p - round(T / p)) > PERIOD_DIVIDES_TOL for p in periods):
            raise GaitError(f"the gait's periods {[float(p) for p in periods]} s do not all divide the longest, "
                            f"{float(T)} s (they are not commensurate, or their common period is longer)")
        return float(T)

    def evaluate(self, t):
        """(r, ṙ, r̈) at time t (s): three (n,) float64 arrays (rad or m, per s, per s²)."""
        t = float(t)
        if self.ops is not None:
            r, rd, rdd = np.empty(self.n), np.empty(self.n), np.empty(self.n)
            evaluate_program(*self._kernel_program, t, r, rd, rdd)
            return r, rd, rdd
        return _call(self.function, self.n, t)

    __call__ = evaluate

    def sample(self, times):
        """(r, ṙ, r̈) at each of ``times`` (T,) s: three (T, n) float64 arrays."""
        times = np.ascontiguousarray(times, dtype=np.float64).reshape(-1)
        out = [np.empty((times.shape[0], self.n)) for _ in range(3)]
        if self.ops is not None:
            sample_program(*self._kernel_program, times, *out)
        else:
            for k, t in enumerate(times):
                for arr, val in zip(out, _call(self.function, self.n, float(t))):
                    arr[k] = val
        return tuple(out)

    def __add__(self, other):
        if not isinstance(other, Gait):
            return NotImplemented
        return sum_gaits((self, other))

    def __radd__(self, other):
        # lets the builtin sum([g1, g2, ...]) start from 0
        if isinstance(other, (int, float)) and other == 0:
            return self
        return NotImplemented

    def __repr__(self):
        kind = f"{num_instructions(self.ops)} instructions" if self.ops is not None else "Python callable"
        names = f", joint_names={self.joint_names}" if self.joint_names is not None else ""
        return f"Gait(n={self.n}{names}, {kind})"


def _call(function, n, t):
    out = function(t)
    if not isinstance(out, tuple | list) or len(out) != 3:
        raise GaitError(f"gait function {function!r} must return (r, rd, rdd), found {type(out).__name__}")
    arrays = []
    for label, value in zip(("r", "rd", "rdd"), out):
        a = np.array(value, dtype=np.float64)
        if a.shape == () and n == 1:
            a = a.reshape(1)
        if a.shape != (n,):
            raise GaitError(f"gait function {function!r}: {label} at t = {t} has shape {np.shape(value)}, "
                            f"expected ({n},)")
        arrays.append(a)
    return tuple(arrays)


def check_program(n, ops, params):
    """Raise GaitError unless (ops, params) is a well-formed program for n joints: known op
    codes, every parameter block inside ``params``, increasing spline knots, positive ramp
    durations and non-zero wavelengths, and a leaf closing each term."""
    if ops.ndim != 1 or ops.shape[0] < HEADER or ops[0] != n or n < 1 or params.ndim != 1:
        raise GaitError(f"malformed gait program header {ops[:HEADER]} for n = {n}")
    if ops.shape[0] != HEADER + OP_WIDTH * ops[1]:
        raise GaitError(f"gait program: {ops[1]} instructions declared, {ops.shape[0] - HEADER} ints follow")
    last = None
    for k, (code, o, arg0, _) in enumerate(instructions(ops)):
        m = arg0
        sizes = {CONSTANT: n, SINUSOID: 4 * n, SERPENOID: N_SERPENOID + 2 * n, RAMP: 2,
                 SPLINE: m + 4 * (m - 1) * n if m >= 2 else -1}
        if code not in sizes or sizes[code] < 0 or o < 0 or o + sizes[code] > params.shape[0]:
            raise GaitError(f"gait program: instruction {k} (code {code}, offset {o}, arg {arg0}) is invalid "
                            f"for n = {n} and {params.shape[0]} parameters")
        block = params[o:o + sizes[code]]
        if ((code == RAMP and not block[1] > 0.0) or (code == SERPENOID and block[S_WAVELENGTH] == 0.0)
                or (code == SPLINE and not np.all(np.diff(block[:m]) > 0.0))):
            raise GaitError(f"gait program: instruction {k} (code {code}) has invalid parameters")
        last = code
    if last == RAMP:
        raise GaitError("gait program: a RAMP must be followed by a leaf law")


def num_instructions(ops) -> int:
    return int(ops[1])


def instructions(ops) -> np.ndarray:
    """The (K, OP_WIDTH) instruction table of a program (a copy)."""
    return np.array(ops[HEADER:], dtype=np.int64).reshape(-1, OP_WIDTH)


def make_program(n, table, params, joint_names=None) -> Gait:
    """A compiled Gait from an instruction table (K, OP_WIDTH) and its parameter vector."""
    table = np.asarray(table, dtype=np.int64).reshape(-1, OP_WIDTH)
    ops = np.concatenate([np.array([n, table.shape[0]], dtype=np.int64), table.reshape(-1)])
    return Gait(int(n), joint_names, ops, params)


def merged_names(gaits):
    """The common joint names of gaits summed together (None where none is named)."""
    names = None
    for g in gaits:
        if g.joint_names is None:
            continue
        if names is not None and g.joint_names != names:
            raise GaitError(f"cannot add gaits on different joints: {names} and {g.joint_names}")
        names = g.joint_names
    return names


def sum_gaits(gaits) -> Gait:
    """r = Σ g_k(t) (and the same for ṙ, r̈): the programs are concatenated, each one's
    parameter offsets shifted past the parameters of those before it."""
    gaits = tuple(gaits)
    if not gaits:
        raise GaitError("a sum needs at least one gait")
    for g in gaits:
        if not isinstance(g, Gait):
            raise GaitError(f"cannot add a {type(g).__name__} to a gait; wrap callables with from_callable")
    n = gaits[0].n
    if any(g.n != n for g in gaits):
        raise GaitError(f"cannot add gaits with different numbers of joints: {[g.n for g in gaits]}")
    names = merged_names(gaits)
    if not all(g.compiled for g in gaits):
        parts = tuple(gaits)

        def total(t):
            values = [g.evaluate(t) for g in parts]
            return tuple(np.sum([v[k] for v in values], axis=0) for k in range(3))

        return Gait(n, names, None, None, total)
    tables, params, shift = [], [], 0
    for g in gaits:
        table = instructions(g.ops)
        table[:, O_OFFSET] += shift
        tables.append(table)
        params.append(g.params)
        shift += g.params.shape[0]
    return make_program(n, np.concatenate(tables), np.concatenate(params), names)


def as_gait(gait, n=None) -> Gait:
    """A Gait from a Gait (returned as is) or a plain callable ``f(t) -> (r, ṙ, r̈)`` (wrapped,
    slow path); checks the number of joints against ``n`` when given."""
    if not isinstance(gait, Gait):
        if not callable(gait):
            raise GaitError(f"expected a Gait or a callable f(t) -> (r, rd, rdd), found {type(gait).__name__}")
        if n is None:
            raise GaitError("the number of joints n is needed to wrap a callable as a gait")
        gait = Gait(int(n), None, None, None, gait)
    if n is not None and gait.n != n:
        raise GaitError(f"the gait drives {gait.n} joints, expected {n}")
    return gait
