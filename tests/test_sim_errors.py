"""The failure paths of ``ld.simulate``: the exception type, and a message that names the argument,
the time and what went wrong — each time checked against where the failure was put.

* adaptive step underflow: a torque law with a jump at a known time (Python path), and a spring
  so stiff that no step above the floor is stable (compiled path);
* adaptive step count: a stiff spring that needs more steps per output interval than allowed;
* non-finite state: RK4 with a step far beyond its stability limit on a stiff spring, the named
  time checked as the first non-finite output (the run one output shorter is finite);
* the same joint named twice in ``imposed``.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

import locodyn as ld
from locodyn.gaits.laws import sinusoid
from locodyn.sim.integrators import MAX_ATTEMPTS, MIN_STEP_FRACTION

#: a number as the messages print it (format g)
NUMBER = r"([-+0-9.e]+)"
#: the jump of the Python torque law (s) and its size (N m): no step above the floor resolves it
JUMP_TIME, JUMP = 0.05, 1e8
#: output spacing of the adaptive runs (s)
OUTPUT_DT = 0.02
#: a spring so stiff that DP5's stable step (~3.3/ω, ω = √(k/I) ≈ 3e14 rad/s) is below the floor
#: 1e-12 × duration; and one that is stable at ~1e-7 s, more than MAX_ATTEMPTS steps per output
UNRESOLVABLE_STIFFNESS = 1e28
STIFF_STIFFNESS = 1e12
#: RK4 at dt = 0.1 s on ω ≈ 3.2e4 rad/s (hω ≈ 3e3, amplification ~1e12 per step): overflows
DIVERGING_STIFFNESS, DIVERGING_DT = 1e8, 0.1


def hinge():
    """A rod on a vertical hinge (no gravity torque), I = 0.1 kg m² about the axis."""
    b = ld.ModelBuilder("hinge", base="fixed")
    b.add_base("support", mass=0.0)
    b.add_body("rod", parent="support", joint_name="hinge", axis=(0, 0, 1), mass=1.0, com=(0.3, 0.0, 0.0),
               inertia=np.diag([0.001, 0.01, 0.01]))
    return b.build()


def jump_tau(t, q, v):
    return np.array([JUMP if t >= JUMP_TIME else 0.0])


def interval(message):
    """(t_a, t_b) of '... between the outputs t = t_a s and t = t_b s ...'."""
    m = re.search(rf"between the outputs t = {NUMBER} s and t = {NUMBER} s", message)
    assert m, message
    return float(m.group(1)), float(m.group(2))


@pytest.mark.parametrize("cause", ["jump", "stiff"])
def test_adaptive_step_underflow_names_the_interval_and_the_floor(cause):
    model = hinge()
    duration = 0.1
    kw = dict(duration=duration, dt=OUTPUT_DT, integrator="adaptive", rtol=1e-8, atol=1e-10)
    if cause == "jump":
        kw["tau"] = jump_tau  # Python path
    else:
        kw["stiffness"] = UNRESOLVABLE_STIFFNESS  # compiled path
    with pytest.raises(RuntimeError) as info:
        ld.simulate(model, [0.6], [-0.5], **kw)
    msg = str(info.value)
    assert msg.startswith("simulate: integrator='adaptive' (rtol = 1e-08, atol = 1e-10) failed"), msg
    assert f"its step size fell below the floor of {MIN_STEP_FRACTION:g} x duration = " \
           f"{MIN_STEP_FRACTION * duration:g} s" in msg, msg
    assert "discontinuous, too stiff or non-finite" in msg and "loosen rtol/atol" in msg, msg
    t_a, t_b = interval(msg)
    assert t_b - t_a == pytest.approx(OUTPUT_DT, abs=1e-15)
    if cause == "jump":
        # the interval named is the one that holds the jump; the run up to its start is fine
        assert t_a <= JUMP_TIME < t_b, msg
        tr = ld.simulate(model, [0.6], [-0.5], **dict(kw, duration=t_a))
        assert np.all(np.isfinite(tr.q))
    else:
        assert (t_a, t_b) == (0.0, OUTPUT_DT), msg  # stiff from the start


def test_adaptive_step_count_limit_names_the_interval():
    with pytest.raises(RuntimeError) as info:
        ld.simulate(hinge(), [0.6], [-0.5], duration=0.1, dt=OUTPUT_DT, integrator="adaptive",
                    stiffness=STIFF_STIFFNESS)
    msg = str(info.value)
    assert msg.startswith("simulate: integrator='adaptive' (rtol = 1e-08, atol = 1e-10) failed"), msg
    assert f"it made more than {MAX_ATTEMPTS} step attempts in that output interval" in msg, msg
    assert "too stiff" in msg and "loosen rtol/atol" in msg, msg
    assert interval(msg) == (0.0, OUTPUT_DT), msg


@pytest.mark.parametrize("path", ["compiled", "python"])
def test_non_finite_state_names_the_first_bad_output(path):
    model = hinge()
    kw = dict(dt=DIVERGING_DT, stiffness=DIVERGING_STIFFNESS)
    if path == "python":
        kw["tau"] = lambda t, q, v: np.zeros(1)
    with pytest.raises(RuntimeError) as info:
        ld.simulate(model, [0.6], [-0.5], duration=5.0, **kw)
    msg = str(info.value)
    m = re.fullmatch(rf"simulate: the state \(q, v\) became non-finite at the output t = {NUMBER} s, after the "
                     rf"last finite one at t = {NUMBER} s \(integrator 'rk4', dt = 0\.1 s\): the integration "
                     r"diverged, .*try a smaller dt or integrator='adaptive'", msg)
    assert m, msg
    t_bad, t_last = float(m.group(1)), float(m.group(2))
    assert t_bad - t_last == pytest.approx(DIVERGING_DT, abs=1e-12) and 0.0 < t_bad < 5.0
    # the named output is the first non-finite one: the run that stops at the one before is finite
    # and already huge, the run that stops there fails at the same time
    tr = ld.simulate(model, [0.6], [-0.5], duration=t_last, **kw)
    assert np.all(np.isfinite(tr.q)) and np.all(np.isfinite(tr.v)) and np.abs(tr.v[-1]).max() > 1e100
    with pytest.raises(RuntimeError, match=f"non-finite at the output t = {t_bad:g} s"):
        ld.simulate(model, [0.6], [-0.5], duration=t_bad, **kw)


@pytest.mark.parametrize("imposed", [("bend", "bend"), ["turn", "turn"]])
def test_repeated_imposed_joint_is_named(imposed):
    model = ld.load("cat", gravity=(0.0, 0.0, 0.0))
    gait = sinusoid([0.1, 0.2], 1.0)
    with pytest.raises(ValueError) as info:
        ld.simulate(model, model.neutral(), np.zeros(model.nv), duration=0.1, dt=0.05, gait=gait, imposed=imposed)
    name = imposed[0]
    assert str(info.value) == (f"imposed: joint {name!r} is named more than once in {list(imposed)}; each gait "
                               f"output drives its own joint, so the names must differ")
