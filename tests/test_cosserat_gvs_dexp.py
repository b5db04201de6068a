"""The closed-form tangent map of a Magnus step (:func:`locodyn.cosserat.gvs.dexp_matrix_into`).

The GVS recursion (:func:`gvs.forward`) maps the Jacobian and the acceleration through a step by
T = dexp_{−Ω} = Σ_k (−ad_Ω)^k/(k+1)!, now in closed form (Barfoot's SE(3) left Jacobian at −Ω,
its coefficients s_m(θ) summed as Taylor series below θ = 2 rad). Checked against two
independent evaluations of the same function of Z = −ad_Ω: the upper-right block of
expm([[Z, I], [0, 0]]) (scipy's Padé exponential: Σ Z^k/(k+1)!) and the defining series summed
in NumPy until its terms vanish, at rotation angles from 0 through the θ → 0 branch, across its
switch at θ = 2 and up to θ = 3; and its application to a block of columns (the head's zero
columns left untouched).
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

from locodyn.cosserat import gvs

#: T against both oracles, relative to max(1, max |T|): round-off (observed ≤ 3e-15 at θ = 3,
#: ≤ 6e-16 for θ ≤ 2)
DEXP_RTOL = 1e-14
#: the application to columns against T @ X: the same products summed in another order
APPLY_RTOL = 1e-15
ANGLES = (0.0, 1e-12, 1e-8, 1e-4, 1e-2, 0.1, 0.5, 1.0, 1.5, 1.999999, 2.0, 2.000001, 2.5, 3.0)


def _hat(a):
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def _ad(x):
    """ad_x (6, 6), x = (v, ω): ad_x y = (ω × v_y + v × ω_y, ω × ω_y)."""
    out = np.zeros((6, 6))
    out[:3, :3] = _hat(x[3:])
    out[:3, 3:] = _hat(x[:3])
    out[3:, 3:] = _hat(x[3:])
    return out


def _omega(theta, seed):
    """A step Ω (6,) with |ω| = θ, random direction and a linear part of order 1."""
    rng = np.random.default_rng(seed)
    om = rng.normal(size=6)
    w = om[3:]
    om[3:] = theta * w / np.linalg.norm(w)
    return om


def _expm_oracle(om):
    Z = -_ad(om)
    B = np.zeros((12, 12))
    B[:6, :6] = Z
    B[:6, 6:] = np.eye(6)
    return scipy.linalg.expm(B)[:6, 6:]


def _series_oracle(om):
    Z = -_ad(om)
    total = np.eye(6)
    term = np.eye(6)
    for k in range(1, 200):
        term = term @ Z / (k + 1)
        total = total + term
        if np.abs(term).max() < 1e-30:
            break
    return total


@pytest.mark.parametrize("theta", ANGLES)
@pytest.mark.parametrize("seed", (0, 1, 2))
def test_closed_form_against_expm_and_series(theta, seed):
    om = _omega(theta, seed)
    T = np.empty((6, 6))
    gvs.dexp_matrix_into(om, T)
    scale = max(1.0, np.abs(T).max())
    assert np.abs(T - _expm_oracle(om)).max() <= DEXP_RTOL * scale
    assert np.abs(T - _series_oracle(om)).max() <= DEXP_RTOL * scale


def test_zero_step_is_identity():
    T = np.full((6, 6), np.nan)
    gvs.dexp_matrix_into(np.zeros(6), T)
    assert np.array_equal(T, np.eye(6))


def test_small_angle_branch_is_not_the_identity():
    """At θ = 1e-8 the linear terms ½ ad survive (a branch dropping them would fail)."""
    om = _omega(1e-8, 3)
    T = np.empty((6, 6))
    gvs.dexp_matrix_into(om, T)
    first = np.eye(6) - 0.5 * _ad(om) + _ad(om) @ _ad(om) / 6.0
    assert np.abs(T - first).max() <= DEXP_RTOL
    assert np.abs(T - np.eye(6)).max() > 0.1


@pytest.mark.parametrize("first", (0, 6))
def test_apply_to_columns(first):
    rng = np.random.default_rng(7)
    om = _omega(0.4, 5)
    X = rng.normal(size=(6, 14))
    X[:, :first] = 0.0
    out = np.full((6, 14), 7.0)
    T = np.empty((6, 6))
    gvs._dexp_apply(om, X, out, T, first)
    ref = _expm_oracle(om) @ X
    assert np.abs(out[:, first:] - ref[:, first:]).max() <= DEXP_RTOL * np.abs(ref).max()
    assert np.abs(out[:, first:] - T @ X[:, first:]).max() <= APPLY_RTOL * np.abs(ref).max()
    assert np.all(out[:, :first] == 7.0)
