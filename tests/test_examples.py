"""Each script of examples/ runs (small settings) and its physically meaningful outputs hold.

The examples simulate with :func:`locodyn.simulate` (RKMK4 on the full dynamics) and predict
with :func:`locodyn.geometric_phase` (the kinematic connection); the checks below are physical:
momentum stays zero in void, a closed shape loop reorients the body by a non-zero angle, the
reorientation accumulates cycle after cycle, and an analytic product of exponentials for the
satellite (its connection is constant).
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest
from scipy.linalg import expm

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"

#: simulation (RK4, dt = 5 ms … 20 ms) against the geometric phase
PREDICTION_TOL = 1e-6
#: momentum in void, relative to the momentum of the shape motion with the base held
MOMENTUM_RTOL = 1e-7
#: reorientation adding up over cycles (rotations about one axis)
ACCUMULATION_TOL = 1e-6
#: symmetry identities of the snake's displacement (exact up to the RKMK4 error)
SYMMETRY_TOL = 1e-9
#: non-vacuity: the smallest net rotation per cycle we accept as a reorientation (rad)
NONZERO_ROTATION = 1e-3


def _load(name):
    spec = importlib.util.spec_from_file_location(f"example_{name}", EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _rotation_angle(R):
    return float(np.arccos(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)))


def test_satellite_rotors(capsys):
    example = _load("satellite_rotors")
    delta = 4.0 * np.pi
    out = example.main(delta=delta, cycles=2, dt=0.02)
    assert "deg per cycle" in capsys.readouterr().out
    # analytic: g = e^{Δξx} e^{Δξy} e^{−Δξx} e^{−Δξy}, ξ_k = −𝒜 e_k (𝒜 constant)
    A = out["connection"]

    def hat(xi):
        v, w = xi[:3], xi[3:]
        return np.array([[0.0, -w[2], w[1], v[0]], [w[2], 0.0, -w[0], v[1]], [-w[1], w[0], 0.0, v[2]],
                         [0.0, 0.0, 0.0, 0.0]])

    ex, ey = expm(hat(-delta * A[:, 0])), expm(hat(-delta * A[:, 1]))
    cycle = ex @ ey @ np.linalg.inv(ex) @ np.linalg.inv(ey)
    assert abs(out["angle_per_cycle"] - _rotation_angle(cycle[:3, :3])) <= PREDICTION_TOL
    assert out["angle_per_cycle"] >= NONZERO_ROTATION
    np.testing.assert_allclose(out["angles"], [out["angle_per_cycle"], 2 * out["angle_per_cycle"]],
                               rtol=0, atol=ACCUMULATION_TOL)
    assert out["prediction_error"] <= PREDICTION_TOL
    assert out["momentum_drift"] <= MOMENTUM_RTOL * out["momentum_scale"]


def test_falling_cat(capsys):
    example = _load("falling_cat")
    out = example.main(cycles=4, dt=0.005)
    assert "turned by" in capsys.readouterr().out
    # half a turn in four cycles, from upside down to (almost) upright: the roll axis is the body
    # x axis tilted by the small z component of the phase, so z·z ends at cos(2 tilt), not 1
    assert abs(out["roll_per_cycle"] - np.pi / 4) <= PREDICTION_TOL
    assert abs(out["turned"] - np.pi) <= PREDICTION_TOL
    assert out["up_start"] == pytest.approx(-1.0, abs=1e-15)
    assert out["up_end"] >= 0.99
    assert 0.0 < out["amplitude"] <= np.pi / 4
    assert out["prediction_error"] <= PREDICTION_TOL
    assert out["momentum_drift"] <= MOMENTUM_RTOL * out["momentum_scale"]


def test_snake_rolling_void(capsys):
    example = _load("snake_rolling_void")
    out = example.main(n_links=10, cycles=2, dt=0.005)
    assert "body axis" in capsys.readouterr().out
    assert abs(out["roll_per_cycle"]) >= NONZERO_ROTATION
    # in void the CoM stays put, and by symmetry the net motion is a roll about the body axis
    assert out["com_shift"] <= SYMMETRY_TOL
    assert abs(out["axis_alignment"] - 1.0) <= SYMMETRY_TOL
    np.testing.assert_allclose(out["simulated_rolls"], [out["roll_per_cycle"], 2 * out["roll_per_cycle"]],
                               rtol=0, atol=ACCUMULATION_TOL)
    assert out["prediction_error"] <= PREDICTION_TOL
    assert out["momentum_drift"] <= MOMENTUM_RTOL * out["momentum_scale"]
