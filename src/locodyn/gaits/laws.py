"""Analytic gait laws: constant, sinusoid, serpenoid (travelling body wave), start-up ramp, sums.

Every law returns an immutable :class:`~locodyn.gaits.program.Gait` whose ṙ and r̈ are the
exact time derivatives of r (no finite differences). Joint values are in rad (revolute) or m
(prismatic); t in s.
"""

from __future__ import annotations

import numpy as np

from locodyn.gaits.program import (
    CONSTANT,
    LEAVES,
    N_SERPENOID,
    O_CODE,
    O_OFFSET,
    OP_WIDTH,
    RAMP,
    SERPENOID,
    SINUSOID,
    Gait,
    GaitError,
    instructions,
    make_program,
    smoothstep,
    sum_gaits,
)


def _names(joint_names):
    if joint_names is None:
        return None
    names = tuple(str(name) for name in joint_names)
    if len(set(names)) != len(names):
        raise GaitError(f"joint_names has duplicates: {names}")
    return names


def _per_joint(label, value, n):
    """``value`` as a finite (n,) float64 array (scalars broadcast)."""
    a = np.asarray(value, dtype=np.float64)
    if a.ndim > 1 or (a.ndim == 1 and a.shape[0] not in (1, n)):
        raise GaitError(f"{label} has shape {a.shape}, expected a scalar or ({n},)")
    a = np.broadcast_to(a.reshape(-1), (n,)).copy()
    bad = np.flatnonzero(~np.isfinite(a))
    if bad.size:
        raise GaitError(f"{label}[{bad[0]}] = {a[bad[0]]} is not finite")
    return a


def _scalar(label, value, positive=False):
    x = np.asarray(value, dtype=np.float64)
    if x.shape != ():
        raise GaitError(f"{label} must be a scalar, found shape {x.shape}")
    x = float(x)
    if not np.isfinite(x) or (positive and x <= 0.0):
        raise GaitError(f"{label} must be {'positive and ' if positive else ''}finite, found {x}")
    return x


def _joint_count(joint_names, *values):
    """n from the joint names, else from the longest per-joint argument (1 if all are scalars)."""
    if joint_names is not None:
        return len(joint_names)
    return max([np.size(v) for v in values] + [1])


def constant(r, joint_names=None) -> Gait:
    """The constant gait r(t) = r, ṙ = r̈ = 0.

    Args:
        r: (n,) joint values (rad or m), or a scalar for every joint of ``joint_names``.
        joint_names: optional n names.
    """
    names = _names(joint_names)
    n = _joint_count(names, r)
    return make_program(n, [[CONSTANT, 0, 0, 0]], _per_joint("r", r, n), names)


def sinusoid(amplitude, frequency, phase=0.0, offset=0.0, joint_names=None) -> Gait:
    """r_i(t) = offset_i + amplitude_i · sin(2π frequency_i t + phase_i), per joint.

    Args:
        amplitude: (n,) or scalar, rad or m.
        frequency: (n,) or scalar, Hz (cycles per second, not rad/s).
        phase: (n,) or scalar, rad.
        offset: (n,) or scalar, rad or m.
        joint_names: optional n names; n is otherwise the length of the longest argument.

    ṙ = A ω cos(ωt + φ), r̈ = −A ω² sin(ωt + φ) with ω = 2π f.
    """
    names = _names(joint_names)
    n = _joint_count(names, amplitude, frequency, phase, offset)
    params = np.concatenate([_per_joint(label, value, n) for label, value in
                             (("amplitude", amplitude), ("frequency", frequency),
                              ("phase", phase), ("offset", offset))])
    return make_program(n, [[SINUSOID, 0, 0, 0]], params, names)


def serpenoid(positions, wavelength, frequency, amplitude, amplitude_slope=0.0, phase=0.0,
              offset=0.0, joint_names=None) -> Gait:
    """A travelling body wave: r_i(t) = A(s_i) sin(2π f t − 2π s_i/λ + φ) + offset_i.

    The wave runs from s = 0 (head) towards increasing s (tail) at speed λ f for f > 0, as in
    anguilliform and carangiform swimming and in the serpenoid of snake robots (Hirose), whose
    joint i sits at s_i = i d. The amplitude envelope is linear along the body,
    A(s) = a0 + a1 s (a1 = 0: constant envelope).

    Args:
        positions: s_i (n,), arc-length position of each joint along the body, m.
        wavelength: λ > 0, body wavelength, m (same unit as ``positions``).
        frequency: f, Hz.
        amplitude: a0, the envelope at s = 0, rad (or m for prismatic joints).
        amplitude_slope: a1, rad per m of body.
        phase: φ, rad.
        offset: (n,) or scalar, rad (a constant bias, e.g. for turning).
        joint_names: optional n names.

    Only s/λ and a1 s enter the law, so s and λ may equally be given in body lengths, with
    a1 then in rad per body length.
    """
    s = np.asarray(positions, dtype=np.float64)
    if s.ndim != 1 or s.shape[0] == 0:
        raise GaitError(f"positions must be a non-empty 1-D array (one per joint), found shape {s.shape}")
    names = _names(joint_names)
    n = s.shape[0]
    if names is not None and len(names) != n:
        raise GaitError(f"{len(names)} joint names for {n} joint positions")
    head = [_scalar("frequency", frequency), _scalar("wavelength", wavelength, positive=True),
            _scalar("phase", phase), _scalar("amplitude", amplitude), _scalar("amplitude_slope", amplitude_slope)]
    assert len(head) == N_SERPENOID
    params = np.concatenate([head, _per_joint("positions", s, n), _per_joint("offset", offset, n)])
    return make_program(n, [[SERPENOID, 0, 0, 0]], params, names)


def ramp(gait: Gait, duration, start=0.0) -> Gait:
    """Smooth start-up: r(t) = σ(t) g(t), σ the quintic smoothstep from 0 at ``start`` to 1 at
    ``start + duration`` (s), 0 before and 1 after; σ is C², so r is C² whenever g is.

    ṙ = σ̇ g + σ ġ, r̈ = σ̈ g + 2 σ̇ ġ + σ g̈ (product rule, exact). After the ramp the gait equals
    g exactly; before it, r = ṙ = r̈ = 0.
    """
    if not isinstance(gait, Gait):
        raise GaitError(f"ramp expects a Gait, found {type(gait).__name__}; wrap callables with from_callable")
    duration = _scalar("duration", duration, positive=True)
    start = _scalar("start", start)
    if not gait.compiled:
        child = gait

        def ramped(t):
            # product rule on σ(t) g(t)
            s0, s1, s2 = smoothstep(start, duration, t)
            g0, g1, g2 = child.evaluate(t)
            return s0 * g0, s1 * g0 + s0 * g1, s2 * g0 + 2.0 * s1 * g1 + s0 * g2

        return Gait(gait.n, gait.joint_names, None, None, ramped)
    # distribute σ over the terms: put RAMP(start, duration) in front of each term
    rows = []
    term_start = True
    for row in instructions(gait.ops):
        if term_start:
            rows.append([RAMP, 0, 0, 0])
        row[O_OFFSET] += 2
        rows.append(row)
        term_start = row[O_CODE] in LEAVES
    table = np.array(rows, dtype=np.int64).reshape(-1, OP_WIDTH)
    return make_program(gait.n, table, np.concatenate([[start, duration], gait.params]), gait.joint_names)


def sum_of(*gaits) -> Gait:
    """r = Σ_k g_k(t) (and the same for ṙ, r̈); the same as ``g1 + g2 + …``. The gaits must drive
    the same number of joints, with the same names where they have names."""
    if len(gaits) == 1 and not isinstance(gaits[0], Gait):
        gaits = tuple(gaits[0])
    return sum_gaits(gaits)


def from_callable(function, n, joint_names=None) -> Gait:
    """Wrap a Python callable ``function(t) -> (r, ṙ, r̈)``, each (n,), as a Gait.

    This is the slow path: every evaluation is a Python call, so a simulator leaves its compiled
    loop at each integrator stage. The callable is trusted to return consistent derivatives.
    """
    if not callable(function):
        raise GaitError(f"expected a callable f(t) -> (r, rd, rdd), found {type(function).__name__}")
    names = _names(joint_names)
    n = int(n)
    if n < 1 or (names is not None and len(names) != n):
        raise GaitError(f"n = {n} joints, with joint_names {names}")
    return Gait(n, names, None, None, function)
