"""Buoyancy on a rod with an imposed strain (the macro-continuous algorithm's Buoyancy load).

Oracles: Archimedes' force −ρ_f A g per unit length on a rod of uniform density ρ is the weight
of the rod under the scaled gravity (1 − ρ_f/ρ) g, while the inertia keeps ρ A — so a rod under
Gravity(g) + Buoyancy(ρ_f, g) moves and is stressed as the rod under Gravity((1 − ρ_f/ρ) g)
(the same instant of the algorithm, a tapered rod, a curved gait, a tilted and moving head); a
neutrally buoyant rod (ρ_f = ρ) swims as in void; the net force on a straight rod at rest is
(ρ − ρ_f) A L g, through the clamp's reaction and through the free rod's acceleration.
simulate_imposed records no gravity potential (only the kinetic energy and the actuation
power), so there is no buoyancy potential to balance.
"""

import math

import numpy as np
import pytest

import locodyn as ld
from locodyn.cosserat import Buoyancy, Gravity, imposed_dynamics, simulate_imposed
from locodyn.cosserat.gaits import ConstantStrain, TravellingWave
from locodyn.cosserat.rod import Rod

#: Gravity(g) + Buoyancy(ρ_f, g) against Gravity((1 − ρ_f/ρ) g), head acceleration and stress
#: relative to their largest entry: the two distributed forces differ by the rounding of
#: ρ A − ρ_f A against (ρ − ρ_f) A; observed 2.6e-15, 4.7e-17 (head acceleration) and 2.5e-15,
#: 3.0e-15 (stress) at ρ_f = ρ/4, 1.5 ρ, where the buoyancy moves the head acceleration by 28 %,
#: 19 %
SCALED_GRAVITY_RTOL = 1e-12
#: a neutrally buoyant rod against the rod in void: momentum and head position over 0.3 s,
#: relative to max |P| (ρ A − ρ A: the weight and the buoyancy cancel); observed 0 (bit-equal),
#: while gravity alone changes the momentum by 12 × max |P| of the void run
NEUTRAL_RTOL = 1e-12
#: the net force on a straight rod at rest against (ρ − ρ_f) A L g: Simpson/RK4 integrate the
#: constant density exactly; observed ≤ 3.8e-16 relative (clamp) and ≤ 2.4e-15 (free: rod.mass()
#: is its own 10-point Gauss sum)
NET_FORCE_RTOL = 1e-12

L, RHO = 0.7, 1050.0
G = np.array([0.0, -2.5, -9.81])


def _tapered_rod():
    """A rod of uniform density RHO whose radius falls from 3 cm to 1.2 cm (m)."""
    return Rod(L, radius=lambda X: 0.03 - 0.018 * X / L, density=RHO, young=1e6, shear=4e5)


def _wave():
    """A yaw curvature wave and a pitch wave (rad/m, m, Hz)."""
    return TravellingWave("bend_z", 5.0, 0.6, 1.0) + TravellingWave("bend_y", 1.5, 0.9, -1.4, 0.3)


def _tilted_head():
    """(R, p) a head pose rotated about an oblique axis (world frame, m)."""
    from scipy.spatial.transform import Rotation

    return Rotation.from_rotvec([0.3, -0.5, 0.8]).as_matrix(), np.array([0.1, -0.2, 0.3])


@pytest.mark.parametrize("fluid", [0.25 * RHO, 1.5 * RHO])
def test_buoyancy_is_gravity_scaled_by_the_net_density(fluid):
    rod = _tapered_rod()
    kw = dict(head_pose=_tilted_head(), head_twist=[0.2, -0.1, 0.05, 0.3, -0.4, 0.6],
              intervals=24)
    both = imposed_dynamics(rod, _wave(), 0.37, loads=[Gravity(G), Buoyancy(fluid, G)], **kw)
    scaled = imposed_dynamics(rod, _wave(), 0.37, loads=[Gravity((1.0 - fluid / RHO) * G)],
                              **kw)
    void = imposed_dynamics(rod, _wave(), 0.37, **kw)
    # the buoyancy is not negligible here: the head acceleration moves by ≥ 10 % with it
    da = np.abs(scaled.head_acceleration - void.head_acceleration).max()
    assert da > 0.1 * np.abs(void.head_acceleration).max()
    err_a = (np.abs(both.head_acceleration - scaled.head_acceleration).max()
             / np.abs(scaled.head_acceleration).max())
    err_s = np.abs(both.stress - scaled.stress).max() / np.abs(scaled.stress).max()
    assert err_a <= SCALED_GRAVITY_RTOL, err_a
    assert err_s <= SCALED_GRAVITY_RTOL, err_s


def test_a_neutrally_buoyant_rod_swims_as_in_void():
    rod = _tapered_rod()
    kw = dict(head_pose=_tilted_head(), head_twist=[0.1, 0.0, 0.0, 0.0, 0.0, 0.2], intervals=16,
              record_every=5)
    wet = simulate_imposed(rod, _wave(), 0.3, 0.01, environment=[Gravity(G), Buoyancy(RHO, G)],
                           **kw)
    void = simulate_imposed(rod, _wave(), 0.3, 0.01, **kw)
    sink = simulate_imposed(rod, _wave(), 0.3, 0.01, environment=[Gravity(G)], **kw)
    scale = np.abs(void.momentum).max()
    # gravity alone changes the momentum by m g t: far above the tolerance
    assert np.abs(sink.momentum - void.momentum).max() > 0.1 * scale
    err_P = np.abs(wet.momentum - void.momentum).max() / scale
    err_p = np.abs(wet.head_p - void.head_p).max() / L
    assert err_P <= NEUTRAL_RTOL, err_P
    assert err_p <= NEUTRAL_RTOL, err_p


@pytest.mark.parametrize("fluid", [0.0, 0.4 * RHO, RHO, 2.0 * RHO])
def test_net_force_on_a_straight_rod_at_rest(fluid):
    radius = 0.02
    rod = Rod(L, radius=radius, density=RHO, young=1e6, shear=4e5)
    R, p = _tilted_head()
    loads = [Gravity(G), Buoyancy(fluid, G)]
    # F = (ρ − ρ_f) A L g (world), R_hᵀ F in the head frame
    F = (RHO - fluid) * math.pi * radius**2 * L * (R.T @ G)
    scale = RHO * math.pi * radius**2 * L * np.linalg.norm(G)
    # clamped at the head: the clamp's reaction on the rod balances the net force
    held = imposed_dynamics(rod, ConstantStrain(np.zeros(6)), 0.0, (R, p), loads=loads,
                            anchor=0.0, intervals=8)
    err_clamp = np.abs(held.contact[:3] + F).max() / scale
    assert err_clamp <= NET_FORCE_RTOL, err_clamp
    # free: m η̇₀ = F (a straight rod at rest: no rotation, the CoM's acceleration is the head's)
    free = imposed_dynamics(rod, ConstantStrain(np.zeros(6)), 0.0, (R, p), loads=loads,
                            intervals=8)
    err_free = np.abs(rod.mass() * free.head_acceleration[:3] - F).max() / scale
    assert err_free <= NET_FORCE_RTOL, err_free
    np.testing.assert_allclose(free.head_acceleration[3:], 0.0, atol=NET_FORCE_RTOL)


def test_buoyancy_is_exported():
    assert ld.cosserat.Buoyancy is Buoyancy
    assert "Buoyancy" in ld.cosserat.__all__
    assert repr(Buoyancy(1000.0, (0, 0, -1))) == "Buoyancy(density=1000.0, g=[0.0, 0.0, -1.0])"


@pytest.mark.parametrize("args, message", [
    ((-1.0,), r"Buoyancy: density \(the fluid's density ρ_f, kg/m³\) must be ≥ 0, found -1"),
    ((math.nan,), r"Buoyancy: density .* must be finite, found nan"),
    (("water",), r"Buoyancy: density .* must be a number, found 'water'"),
    ((True,), r"Buoyancy: density must be the fluid's density ρ_f .* found True"),
    ((None,), r"Buoyancy: density must be the fluid's density ρ_f .* found None"),
    ((1000.0, (0.0, -9.81)), r"Buoyancy: g must be 3 finite numbers, found \(0.0, -9.81\)"),
    ((1000.0, (0.0, 0.0, math.inf)), r"Buoyancy: g must be 3 finite numbers"),
])
def test_bad_buoyancy_is_a_clear_error(args, message):
    with pytest.raises(ValueError, match=message):
        Buoyancy(*args)
