"""The joint angles of a chain of rigid links that discretises a rod under a travelling
curvature wave K_z(X, t) = A sin(kX − ωt + φ): shared by the Cosserat discrete-limit tests."""

from __future__ import annotations

import math

import numpy as np


def wave_joint_angles(n, t, length, A=3.0, lam=0.6, f=1.3, phi=0.4):
    """q_j = ∫ K_z over [X_j − ℓ/2, X_j + ℓ/2] ∩ [0, L] (X_j = j ℓ, ℓ = L/n, j = 0 … n−1), in
    closed form, and its exact rates: (X_j, q, q̇, q̈), each (n,)."""
    ell = length / n
    Xj = ell * np.arange(n)
    k, w = 2 * math.pi / lam, 2 * math.pi * f
    # ∫ A sin(kX − ωt + φ) dX = −(A/k) cos(kX − ωt + φ)
    lo = k * np.maximum(Xj - ell / 2, 0.0) - w * t + phi
    hi = k * (Xj + ell / 2) - w * t + phi
    q = -(A / k) * (np.cos(hi) - np.cos(lo))
    qd = -(A / k) * w * (np.sin(hi) - np.sin(lo))
    qdd = (A / k) * w * w * (np.cos(hi) - np.cos(lo))
    return Xj, q, qd, qdd
