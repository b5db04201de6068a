"""The ground's analytic velocity tangent (:func:`locodyn.cosserat.contact.ground_tangent`).

The free rod's Newton iteration matrix takes ∂Q/∂v of the ground, the velocity damping and the
RFT drag, and the ground's slope in the sections' positions, analytically
(:mod:`locodyn.cosserat.free`): here they are checked against central differences of the
generalised force itself (:func:`ground_wrench` through the kinematics of
:func:`gvs.forward` at a fixed configuration, the velocities perturbed one at a time), at random
states of a rod partly on the plane, with the slip far above v_tol (sliding: Coulomb's law, its
slope μN/|v|) and below it (sticking: the smoothed law's steep slope μN/v_tol), with the normal
damping, the velocity damping and the RFT drag on; the position slope against differences in
the head's position (a rigid shift of the rod, the one displacement it is exact for) and, per
section, in the height.
The one-pass Newton matrix (:func:`ground_newton_matrix`, the free rod's S − S₀) is checked
against M − c_v G − c_x Gx from these checked slopes.
"""

from __future__ import annotations

import numpy as np
import pytest

from locodyn.cosserat import Rod, gvs
from locodyn.cosserat.contact import (AnisotropicGround, ground_arrays, ground_force,
                                      ground_force_tangent, ground_newton_matrix,
                                      ground_tangent, ground_wrench)
from locodyn.cosserat.grid import GVSGrid
from locodyn.forces import ResistiveForceTheory
from locodyn.lie import se3

K_N, C_N, MU_F, MU_B, MU_L, V_TOL, NU = 2e3, 3.0, 0.3, 0.45, 0.6, 1e-4, 0.2
#: the central-difference step on the velocities, relative to the state's speed scale: its
#: truncation (e/v_s)² ≈ 1e-10 (v_s = max(|v|, v_tol), the scale of the law's curvature), its
#: round-off ε‖Q‖/e ≈ 1e-10 of G
FD_RSTEP = 1e-5
#: G against the central differences, relative to max |G| (observed ≤ 3e-10 sliding, 5e-11
#: sticking, over the states below)
TANGENT_RTOL = 1e-8
#: Gx's head columns against differences in the head's position, relative to max |Gx| (the law
#: is affine in the height where N > 0: round-off, observed ≤ 5e-12)
POSITION_RTOL = 1e-10
#: the force's tangent against central differences of ground_force, relative to its largest
#: entry (observed ≤ 3e-10)
FORCE_RTOL = 1e-8
#: the one-pass Newton matrix M − c_v G − c_x Gx against the same sum of ground_tangent's G
#: and Gx (checked above against differences), relative to its largest entry: the same
#: products summed in another order (round-off, observed ≤ 2.4e-16)
MATRIX_RTOL = 1e-13
#: the central-difference step on the head's position (m): the law is affine in x_z where N > 0
#: (truncation zero but where a section crosses the plane, none within 1e-7 m here)
FD_HEIGHT = 1e-7


def _rot(axis, angle):
    w = np.zeros(3)
    w[axis] = angle
    R, _ = se3.exp(np.r_[np.zeros(3), w])
    return R


def _ground():
    return AnisotropicGround(K_N, C_N, mu_forward=MU_F, mu_backward=MU_B, mu_lateral=MU_L,
                             slip_tol=V_TOL, velocity_damping=NU)


def _state(seed, speed):
    """(grid, q, v, R0, p0): random strains, a head tilted down (part of the rod on the plane),
    random velocities of scale ``speed`` (m/s; the vertical ones small)."""
    rod = Rod(0.4, radius=0.005, density=1000.0, young=1e6, poisson=0.5,
              modes={"stretch": 1, "bend_y": 1, "bend_z": 2})
    grid = GVSGrid(rod, 4, base="free")
    rng = np.random.default_rng(seed)
    q = np.r_[np.zeros(6), 0.02 * rng.standard_normal(grid.n - 6)]
    v = speed * np.r_[rng.standard_normal(6) * [1.0, 1.0, 0.03, 0.1, 0.1, 2.0],
                      rng.standard_normal(grid.n - 6)]
    R0 = _rot(2, rng.uniform(-np.pi, np.pi)) @ _rot(1, 0.01)
    p0 = np.array([0.0, 0.0, 0.006])
    return grid, q, v, R0, p0


def _wrench(grid, q, v, R0, p0, params, line, radius):
    """(Q (n,), the work arrays (R, p, J, eta)) of ground_wrench at the state."""
    R, p, J, eta, etadot = grid.work()[:5]
    gvs.forward(q, v, grid.h, grid.Phi_m, grid.xi0_m, R, p, J, eta, etadot, True)
    Q = np.empty(grid.n)
    ground_wrench(R0, p0, R, p, J, eta, grid.w, line, radius, params, Q)
    return Q, (R.copy(), p.copy(), J.copy(), eta.copy())


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
@pytest.mark.parametrize("speed", [0.3, 0.3 * V_TOL], ids=["sliding", "sticking"])
@pytest.mark.parametrize("drag", [None, ResistiveForceTheory(0.4, 0.9)], ids=["ground", "rft"])
def test_ground_tangent_is_the_slope_of_the_generalised_force(seed, speed, drag):
    grid, q, v, R0, p0 = _state(seed, speed)
    params, line, radius = ground_arrays(grid, _ground(), drag)
    _, (R, p, J, eta) = _wrench(grid, q, v, R0, p0, params, line, radius)
    G, Gx = np.empty((grid.n, grid.n)), np.empty((grid.n, grid.n))
    ground_tangent(R0, p0, R, p, J, eta, grid.w, line, radius, params, G, Gx)
    fd = np.empty_like(G)
    e = FD_RSTEP * speed
    for i in range(grid.n):
        d = np.zeros(grid.n)
        d[i] = e
        fd[:, i] = (_wrench(grid, q, v + d, R0, p0, params, line, radius)[0]
                    - _wrench(grid, q, v - d, R0, p0, params, line, radius)[0]) / (2 * e)
    # the state has sections on the plane and off it, and the friction's slope dominates
    F = np.empty(3)
    x = p0 + p @ R0.T
    touching = [ground_force(x[k], R0 @ R[k], R0 @ R[k] @ eta[k, :3], radius[k], params, F) > 0
                for k in range(R.shape[0]) if grid.w[k] > 0]
    assert 0 < sum(touching) < len(touching)
    assert np.abs(G - fd).max() <= TANGENT_RTOL * np.abs(G).max()
    # Gx's head-translation columns: ∂Q/∂δ with p₀ ← p₀ + R₀ δ (the sections shift, J and η held)
    fdx = np.empty((grid.n, 3))
    for i in range(3):
        d = np.zeros(3)
        d[i] = FD_HEIGHT
        fdx[:, i] = (_wrench(grid, q, v, R0, p0 + R0 @ d, params, line, radius)[0]
                     - _wrench(grid, q, v, R0, p0 - R0 @ d, params, line, radius)[0])
        fdx[:, i] /= 2 * FD_HEIGHT
    assert np.abs(Gx[:, :3] - fdx).max() <= POSITION_RTOL * np.abs(Gx).max()
    # not vacuous: the vertical entry is the penalty −k Σ w over the touching sections (the tilt
    # of 0.01 rad and the strains turn a little of it)
    w_touching = sum(grid.w[k] for k, on in zip(np.flatnonzero(grid.w > 0), touching) if on)
    assert abs(Gx[2, 2] + K_N * w_touching) <= 1e-2 * K_N * w_touching


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("speed", [0.5, 0.5 * V_TOL], ids=["sliding", "sticking"])
def test_ground_force_tangent_is_its_slope(seed, speed):
    rng = np.random.default_rng(100 + seed)
    params, _, _ = ground_arrays(GVSGrid(Rod(0.4, radius=0.005, density=1000.0, young=1e6,
                                             poisson=0.5, modes={"bend_z": 1}), 2, base="free"),
                                 _ground())
    Rw = _rot(1, rng.uniform(-0.3, 0.3)) @ _rot(2, rng.uniform(-np.pi, np.pi))
    x = np.array([0.0, 0.0, 0.004])
    v = speed * rng.standard_normal(3) * [1.0, 1.0, 0.01]
    dF, dFz = np.empty((3, 3)), np.empty(3)
    ground_force_tangent(x, Rw, v, 0.005, params, dF, dFz)
    fd = np.empty((3, 3))
    Fp, Fm = np.empty(3), np.empty(3)
    for j in range(3):
        d = np.zeros(3)
        d[j] = FD_RSTEP * speed
        ground_force(x, Rw, v + d, 0.005, params, Fp)
        ground_force(x, Rw, v - d, 0.005, params, Fm)
        fd[:, j] = (Fp - Fm) / (2 * d[j])
    assert np.abs(dF - fd).max() <= FORCE_RTOL * np.abs(dF).max()
    # the slope in the height x_z
    dz = np.array([0.0, 0.0, FD_HEIGHT])
    ground_force(x + dz, Rw, v, 0.005, params, Fp)
    ground_force(x - dz, Rw, v, 0.005, params, Fm)
    assert np.abs(dFz - (Fp - Fm) / (2 * FD_HEIGHT)).max() <= FORCE_RTOL * K_N
    # off the plane: no slope
    ground_force_tangent(np.array([0.0, 0.0, 0.006]), Rw, v, 0.005, params, dF, dFz)
    assert np.all(dF == 0.0) and np.all(dFz == 0.0)


@pytest.mark.parametrize("seed", [0, 1])
@pytest.mark.parametrize("drag", [None, ResistiveForceTheory(0.4, 0.9)], ids=["ground", "rft"])
def test_ground_newton_matrix_is_the_mass_matrix_less_the_scaled_slopes(seed, drag):
    grid, q, v, R0, p0 = _state(seed, 0.3)
    params, line, radius = ground_arrays(grid, _ground(), drag)
    _, (R, p, J, eta) = _wrench(grid, q, v, R0, p0, params, line, radius)
    G, Gx = np.empty((grid.n, grid.n)), np.empty((grid.n, grid.n))
    ground_tangent(R0, p0, R, p, J, eta, grid.w, line, radius, params, G, Gx)
    M = grid.evaluate(q, v, np.zeros(3), np.zeros(6), np.zeros(6))[0].copy()
    cv, cx = 7e-3, 3e-5  # h γ c and h² β c of a 10 ms step (the sizes the integrator uses)
    S = np.empty_like(M)
    ground_newton_matrix(R0, p0, R, p, J, eta, grid.w, line, radius, params, M, cv, cx, S)
    expected = M - cv * G - cx * Gx
    assert np.abs(S - expected).max() <= MATRIX_RTOL * np.abs(expected).max()
    # not vacuous: the ground's part is far from round-off of M
    assert np.abs(cv * G + cx * Gx).max() > 1e3 * MATRIX_RTOL * np.abs(M).max()
    # the ground and the drag off: S is M itself
    off = params.copy()
    off[:] = 0.0
    ground_newton_matrix(R0, p0, R, p, J, eta, grid.w, line, radius, off, M, cv, cx, S)
    assert np.array_equal(S, M)
