"""The soft-rod examples run (their default settings, a few seconds each) and their physics holds.

soft_cantilever: the viscous rod released under gravity overshoots its static sag, its energy
never increases and never falls below the total potential of the static shape (the equilibrium
is that potential's minimum), and it settles on the static shape of ``equilibrium``.
tendon_arm: each pulled tendon bends the tip towards its own side (azimuth), and with one tendon
held the arm settles on the analytic constant-curvature arc κ = T d/EI, Γ_x = 1 − T/EA.
soft_tip_arm: a PD-driven two-joint arm carrying a viscous soft tip (simulate_attached) comes to
rest with the tip on the static shape that equilibrium() gives in the clamp frame.
soft_swimmer: the filament in a viscous fluid (resistive force theory) swims against the muscles'
wave, straight, in a periodic regime, and its energy balances the muscles' and the fluid's work.
soft_tail_swimmer: a rigid head with a soft tail in water (simulate_attached with the Morison
drag, the added mass and Lighthill's tail force on the tail) swims forwards, against the
muscles' wave, faster each period, and its energy balances the muscles' and the fluid's work.
"""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"

#: energy may rise by round-off only (observed max step −2.7e-8 J: it always falls)
ENERGY_SLACK = 1e-9
#: the settled tip against the static tip after 4 s at damping ratio ≈ 0.2 (observed 1.2e-2 m,
#: from 0.5 m at release)
SETTLE_TOL = 3e-2
#: tip azimuth at each tendon's peak tension against the tendon's (observed ≤ 1.3°, the lag of
#: the viscous arm behind a 2 s pulse)
AZIMUTH_TOL_DEG = 3.0
#: the arm held by one tendon against the analytic arc (observed 4.4e-6 m after 3.5 s of hold)
ARC_SETTLE_TOL = 1e-4
#: equilibrium() under that tendon against the arc (observed 1.7e-16 m)
ARC_STATIC_TOL = 1e-9
#: the swimmer's E − E(0) − muscle work − drag work over |drag work| at dt = 10 ms (observed
#: 7.2e-4; 1.8e-4 at 5 ms: the generalised-α's second order)
SWIM_ENERGY_RTOL = 2e-3
#: the arm's soft tip at rest after 2.5 s against equilibrium() in the final clamp frame (m;
#: observed 6.5e-8 m, kinetic energy 3e-13 J left)
TIP_ARM_TOL = 1e-6
#: its speed in period 4 against period 3 (observed 0 to the printed digits, < 1e-4)
SWIM_PERIODIC_RTOL = 1e-3
#: the tail swimmer's max |E − E(0) − W| over the muscles' work at dt = 5 ms, ρ∞ = 1 (observed
#: 1.26e-3; 3.1e-4 at 2.5 ms: second order)
TAIL_SWIM_ENERGY_RTOL = 2e-3
#: its mean lateral velocity over the last period against the forward one (observed 2.6e-3)
TAIL_SWIM_STRAIGHT = 2e-2


def _load(name):
    spec = importlib.util.spec_from_file_location(f"example_{name}", EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_soft_cantilever(capsys):
    out = _load("soft_cantilever").main()
    assert "static sag" in capsys.readouterr().out
    E = out["energy"]
    assert np.diff(E).max() <= ENERGY_SLACK
    assert E.min() >= out["static_energy"] - ENERGY_SLACK
    static = out["static_tip"]
    assert out["lowest"] < static[2] - 0.1  # overshoot below the static sag
    released = np.linalg.norm(out["tip"][0] - static)
    assert released > 0.3 and out["final_offset"] < SETTLE_TOL


def test_tendon_arm(capsys):
    example = _load("tendon_arm")
    out = example.main()
    assert "analytic arc" in capsys.readouterr().out
    for tip, azimuth in zip(out["tip_at_peaks"], example.AZIMUTHS):
        assert math.hypot(tip[1], tip[2]) > 0.05  # it bent
        seen = math.atan2(tip[2], tip[1])
        gap = math.degrees(abs((seen - azimuth + math.pi) % (2 * math.pi) - math.pi))
        assert gap < AZIMUTH_TOL_DEG
    assert np.linalg.norm(out["final_tip"] - out["arc_tip"]) < ARC_SETTLE_TOL
    assert np.linalg.norm(out["static_tip"] - out["arc_tip"]) < ARC_STATIC_TOL


def test_soft_swimmer(capsys):
    out = _load("soft_swimmer").main()
    assert "body lengths per period" in capsys.readouterr().out
    assert out["reynolds"] < 0.1 and out["inertial_time"] < 1e-3  # low Reynolds number
    v = out["velocities"]
    # against the wave (it runs towards −x), straight, periodic
    assert v[-1, 0] > 0.0 and abs(v[-1, 1]) < 1e-2 * v[-1, 0]
    assert abs(v[-1, 0] - v[-2, 0]) <= SWIM_PERIODIC_RTOL * v[-1, 0]
    assert out["speed_per_period"] > 1e-3
    W, W_m, E = out["drag_work"], out["muscle_work"], out["energy"]
    assert np.all(np.diff(W) < 0.0)
    assert np.abs(E - E[0] - W_m - W).max() <= SWIM_ENERGY_RTOL * abs(W[-1])


def test_soft_tip_arm(capsys):
    out = _load("soft_tip_arm").main()
    assert "equilibrium() in the clamp frame" in capsys.readouterr().out
    tr = out["trajectory"]
    assert out["offset"] < TIP_ARM_TOL
    assert out["rise"] > 0.05  # the PD law lifted the arm
    # at rest (observed 3e-13 J of kinetic energy left)
    assert tr.energy["kinetic"][-1] < 1e-9


def test_soft_tail_swimmer(capsys):
    out = _load("soft_tail_swimmer").main()
    assert "swims forwards" in capsys.readouterr().out
    v = out["velocities"]
    # forwards (+x, against the wave running to the tail), faster each period, straight
    assert np.all(np.diff(v[:, 0]) > 0.0) and v[-1, 0] > 0.01
    assert abs(v[-1, 1]) < TAIL_SWIM_STRAIGHT * v[-1, 0] and np.abs(v[:, 2]).max() == 0.0
    e = out["trajectory"].energy
    assert out["balance"] < TAIL_SWIM_ENERGY_RTOL * e["muscle_work"][-1]
    # the fluid took work: the drag's and Lighthill's (≤ 0)
    assert e["drag_work"][-1] < 0.0 and e["lighthill_work"][-1] < 0.0
