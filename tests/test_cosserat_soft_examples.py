"""The soft-rod examples run (their default settings, a few seconds each) and their physics holds.

soft_cantilever: the viscous rod released under gravity overshoots its static sag, its energy
never increases and never falls below the total potential of the static shape (the equilibrium
is that potential's minimum), and it settles on the static shape of ``equilibrium``.
tendon_arm: each pulled tendon bends the tip towards its own side (azimuth), and with one tendon
held the arm settles on the analytic constant-curvature arc κ = T d/EI, Γ_x = 1 − T/EA.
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
