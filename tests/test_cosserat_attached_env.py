"""The environment's loads on a soft rod attached to a rigid tree (simulate_attached's ground,
drag, added_mass, buoyancy and lighthill).

Oracles: simulate_soft — whose loads are checked against PyElastica and closed forms in their
own tests — on the same rod: a tree with no joint carries the rod as simulate_soft(clamp="base")
with the placement mapped, per load (the trajectories and each load's energy record to the
Newton tolerance); a free base of zero inertia carries it as the free rod (clamp=None), on the
ground with the drag; closed forms: a light hub with a very stiff rod translating in a viscous
fluid decays as m V̇ = −c L V (axial and normal), second order in dt; the net weight of a rod
in a fluid, (ρ − ρ_f) A L g, on the joint that holds it, and a neutrally buoyant rod at rest;
invariants: the energy balance E − E(0) = ∫ (τ·v + the loads' power) dt, second order in dt,
with the drags, Lighthill's tail force, buoyancy and the added mass, and with the ground.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import locodyn as ld
from locodyn.cosserat import (AnisotropicGround, AttachedRod, Legendre, LighthillTail,
                              QuadraticDrag, Rod, simulate_attached, simulate_soft)
from locodyn.cosserat.added_mass import section_added_mass
from locodyn.forces import ResistiveForceTheory

#: world clamp against simulate_soft(clamp="base"), per load: each step converged to
#: NEWTON_TOL of its terms' scale by different Newton iterates (observed max |Δq| ≤ 8.6e-9
#: relative to max |q|, sections ≤ 1.8e-10 L, energies and works ≤ 4.2e-10 of the energy scale)
CLAMP_TRAJECTORY_TOL = 3e-8
#: the internal wrench there (from the recorded accelerations, which carry the Newton residual
#: through M⁻¹; observed ≤ 2.0e-8 relative: buoyancy 2.0e-8, added mass 1.3e-8, Lighthill 7.5e-9)
CLAMP_WRENCH_TOL = 1e-7
#: a free base of zero inertia against the free rod (clamp=None), on the ground with the RFT
#: drag (observed max |Δq| 7.9e-9 relative, sections 8.2e-13 L, head 3.9e-13 L, drag work
#: 5.9e-13 of the energy scale)
FREE_TRAJECTORY_TOL = 3e-8
#: the stiff rod on a light hub in a viscous fluid: max |V − V₀ e^(−c L t/m)| / V₀ over 0.4 s
#: at dt = 1 ms, axial (the rod has no stretch mode: rigid along itself; observed 2.1e-7, 8.3e-7
#: at 2 ms) and normal (with the stiff bending modes' transient, damped by ρ∞ = 0.5; observed
#: 4.1e-6, 3.6e-5 at 2 ms)
DECAY_TOL = {0: 5e-7, 1: 1e-5}
#: its order between dt = 2 and 1 ms (generalised-α: 2; observed 2.00 axial, 3.13 normal)
DECAY_ORDER = 1.8
#: the hub's angular velocity meanwhile (rad/s; V₀/L = 0.5 rad/s; observed 0 axial, 8.6e-6
#: normal at 1 ms: the bending transient)
NO_TURN_TOL = 3e-5
#: the net weight (ρ − ρ_f) A L g + m_b g on the joint holding the rod at rest: round-off
#: relative (observed 1.6e-16); a neutrally buoyant rod stays at rest (observed 0: the rest
#: state's residual is below the tolerance at the predictor)
WEIGHT_RTOL = 1e-12
REST_TOL = 1e-12
#: energy balance with the drags (RFT + quadratic), Lighthill, buoyancy and an added mass:
#: max |E − E(0) − W| / max |E parts| over 0.3 s at dt = 1 ms, ρ∞ = 1 (observed 1.18e-5; 4.67e-5
#: at 2 ms, 2.94e-6 at 0.5 ms)
ENERGY_RTOL = 2e-5
#: with the ground (a cart pulling the rod on it) over 0.2 s at dt = 0.5 ms (observed 1.94e-5;
#: 7.74e-5 at 1 ms)
GROUND_ENERGY_RTOL = 3e-5
#: their orders between the two steps (observed 1.98 and 2.00)
ENERGY_ORDER = 1.8

L, RADIUS, RHO = 0.4, 0.02, 1000.0
PLACEMENT = (Rotation.from_rotvec([0.2, -0.4, 0.9]).as_matrix(), np.array([0.4, 0.03, 0.05]))
GRAVITY = np.array([0.0, 0.0, -9.81])
#: a fluid like water on the rod
RHO_F = 1000.0


def _rod(young=2e5, modes=None):
    modes = modes or {"stretch": Legendre(1), "bend_y": Legendre(2), "bend_z": Legendre(2),
                      "torsion": Legendre(1)}
    return Rod(L, radius=RADIUS, density=RHO, young=young, poisson=0.5, modes=modes)


def _stand():
    """A fixed tree with no joint: the rod is clamped to the world at PLACEMENT."""
    b = ld.ModelBuilder("stand", base="fixed")
    b.add_base("support", mass=2.0)
    return b.build()


#: each load alone (the keyword, its value, the energy record it adds)
LOADS = {
    "rft": ("drag", ResistiveForceTheory(3.0, 6.0), "drag_work"),
    "quadratic": ("drag", QuadraticDrag(RHO_F, 1.2, 0.05), "drag_work"),
    "both_drags": ("drag", (ResistiveForceTheory(3.0, 6.0), QuadraticDrag(RHO_F, 1.2, 0.05)),
                   "drag_work"),
    "buoyancy": ("buoyancy", 600.0, "buoyancy"),
    "added_mass": ("added_mass", section_added_mass(_rod(), RHO_F), None),
    "lighthill": ("lighthill", LighthillTail(RHO_F), "lighthill_work"),
}


@pytest.mark.parametrize("name", list(LOADS))
def test_world_clamp_with_a_load_is_simulate_softs(name):
    rod = _rod()
    R, p = PLACEMENT
    keyword, value, record = LOADS[name]
    q0 = np.zeros(rod.basis.size)
    q0[3], q0[6] = 0.5, -0.3  # bends about y and z: the tail sweeps through the fluid
    a = simulate_attached(_stand(), rod, 0.2, 2e-3, body="support", placement=PLACEMENT,
                          rod_q0=q0, **{keyword: value})
    c = simulate_soft(rod, 0.2, 2e-3, gravity=R.T @ GRAVITY, clamp="base", q0=q0,
                      **{keyword: value})
    assert np.abs(a.q - c.q).max() < CLAMP_TRAJECTORY_TOL * np.abs(c.q).max()
    assert np.abs(a.p - (p + c.p @ R.T)).max() < CLAMP_TRAJECTORY_TOL * L
    scale = np.abs(c.energy["elastic"]).max() + np.abs(c.energy["kinetic"]).max()
    # the energy records mean the same: the same keys (and the tree's torque_work)
    assert set(a.energy) == set(c.energy) | {"torque_work"}
    for key in ("elastic", "kinetic") + ((record,) if record else ()):
        gap = a.energy[key] - c.energy[key]
        if key == "buoyancy":
            # ρ_f ∫ A gᵀ p dX in the world and in the clamp frame differ by ρ_f A L gᵀ p
            gap = gap - value * np.pi * RADIUS ** 2 * L * (GRAVITY @ p)
        assert np.abs(gap).max() < CLAMP_TRAJECTORY_TOL * scale, key
    # the internal wrench (buoyancy's net weight, 𝓐's inertia, Lighthill's tail force, the
    # drags' densities in the distal balance)
    assert np.abs(a.internal_wrench - c.internal_wrench).max() \
        < CLAMP_WRENCH_TOL * np.abs(c.internal_wrench).max()
    if record and record.endswith("_work"):
        # the load did work (the comparison is not of zeros)
        assert np.abs(c.energy[record][-1]) > 1e-3 * scale, record


def _hub(mass, com=(0.0, 0.0, 0.0), inertia=None, gravity=GRAVITY):
    """A free base: the rod's carrier alone."""
    b = ld.ModelBuilder("hub", base="free", gravity=tuple(gravity))
    b.add_base("hub", mass=mass, com=com, inertia=inertia)
    return b.build()


@pytest.mark.filterwarnings("ignore:model 'hub'.*no mass and no inertia:UserWarning")
def test_a_free_hub_of_zero_inertia_carries_the_rod_as_the_free_rod_on_the_ground():
    # the hub adds no term: the coupled equations are the free rod's in the hub's velocities
    # (T = I for the identity placement; both step the head by g exp(Δ̂))
    rod = _rod(5e5)
    ground = AnisotropicGround(2e4, 20.0, mu_forward=0.2, mu_backward=0.4, mu_lateral=0.6,
                               slip_tol=1e-2)
    drag = ResistiveForceTheory(1.0, 2.0)
    p0 = np.array([0.0, 0.0, 0.99 * RADIUS])
    twist = np.array([0.3, 0.2, 0.0, 0.0, 0.0, 1.5])
    q0 = np.zeros(rod.basis.size)
    q0[6] = 0.4  # a bend in the plane of the ground
    model = _hub(0.0, inertia=np.zeros((3, 3)))
    a = simulate_attached(model, rod, 0.15, 1e-3, body="hub", q0=np.r_[p0, 1.0, 0.0, 0.0, 0.0],
                          v0=twist, rod_q0=q0, ground=ground, drag=drag, rho_inf=0.8)
    f = simulate_soft(rod, 0.15, 1e-3, gravity=GRAVITY, clamp=None, q0=q0, head=(np.eye(3), p0),
                      head_twist=twist, ground=ground, drag=drag, rho_inf=0.8)
    assert np.abs(a.q - f.q).max() < FREE_TRAJECTORY_TOL * np.abs(f.q).max()
    assert np.abs(a.p - f.p).max() < FREE_TRAJECTORY_TOL * L
    assert np.abs(a.head_p - f.head_p).max() < FREE_TRAJECTORY_TOL * L
    scale = np.abs(f.energy["kinetic"]).max() + np.abs(f.energy["elastic"]).max()
    assert np.abs(a.energy["drag_work"] - f.energy["drag_work"]).max() \
        < FREE_TRAJECTORY_TOL * scale
    # the rod slid on the ground (the friction acted) and turned
    assert a.energy["ground_work"][-1] < -1e-2 * scale
    assert np.abs(a.head_p[-1] - p0).max() > 0.01


def _decay_error(dt, axis):
    """max |V − V₀ e^(−c L t/m)| / V₀ of a light hub (its centre of mass at the rod's middle)
    carrying a very stiff rod, translating along ``axis`` (0: the rod's axis, c = c_t; 1:
    across it, c = c_n) in a viscous fluid, no gravity."""
    c_t, c_n, V0 = 4.0, 4.0, 0.2
    m_h = 0.3
    model = _hub(m_h, com=(L / 2, 0.0, 0.0), inertia=np.diag([1e-4, 1e-3, 1e-3]),
                 gravity=np.zeros(3))
    rod = _rod(1e12, {"bend_y": Legendre(1), "bend_z": Legendre(1)})
    v0 = np.zeros(6)
    v0[axis] = V0
    tr = simulate_attached(model, rod, 0.4, dt, body="hub", v0=v0, gravity=np.zeros(3),
                           drag=ResistiveForceTheory(c_t, c_n), rho_inf=0.5,
                           output_every=round(1e-2 / dt))
    m = m_h + RHO * np.pi * RADIUS ** 2 * L
    c = (c_t, c_n)[axis]
    # m V̇ = −c L V: the drag on the rod alone (no load on the hub)
    exact = V0 * np.exp(-c * L * tr.t / m)
    return np.abs(tr.tree_v[:, axis] - exact).max() / V0, tr


@pytest.mark.parametrize("axis", [0, 1])
def test_a_stiff_rod_on_a_light_hub_decays_as_the_closed_form(axis):
    errors = []
    for dt in (2e-3, 1e-3):
        error, tr = _decay_error(dt, axis)
        errors.append(error)
    assert errors[-1] < DECAY_TOL[axis]
    assert np.log2(errors[0] / errors[1]) > DECAY_ORDER, errors
    # it translated without turning (the drag's resultant through the centre of mass) and
    # the velocity fell by e^(−c L T/m) (over 50 %: the closed form was tested on a decay)
    assert np.abs(tr.tree_v[:, 3:]).max() < NO_TURN_TOL
    assert tr.tree_v[-1, axis] < 0.5 * tr.tree_v[0, axis]


def _slider(body_mass=0.5):
    """A vertical prismatic joint carrying the rod horizontally (along x)."""
    b = ld.ModelBuilder("slider", base="fixed")
    b.add_base("ground", mass=0.0)
    b.add_body("carriage", parent="ground", joint="prismatic", axis=(0, 0, 1),
               mass=body_mass, inertia=np.diag([1e-3, 1e-3, 1e-3]))
    return b.build()


def test_the_joint_holding_the_rod_carries_its_net_weight_in_a_fluid():
    rod, rho_f, m_b = _rod(), 600.0, 0.5
    for placement in (None, (Rotation.from_rotvec([0.0, 1.1, 0.3]).as_matrix(),
                             np.array([0.05, 0.0, 0.1]))):
        attached = AttachedRod(_slider(m_b), rod, "carriage", placement, buoyancy=rho_f)
        zero = np.zeros(attached.n)
        h = attached.bias(np.zeros(1), np.zeros(1), zero, zero)
        # at rest: τ = (m_b + (ρ − ρ_f) A L) g
        expected = (m_b + (RHO - rho_f) * np.pi * RADIUS ** 2 * L) * 9.81
        assert abs(h[0] - expected) < WEIGHT_RTOL * expected
    # neutrally buoyant: the rod stays straight, the carriage held by m_b g stays at rest
    z = 0.3
    tr = simulate_attached(_slider(m_b), rod, 0.05, 2e-3, body="carriage", buoyancy=RHO,
                           q0=[z], torques=[m_b * 9.81])
    assert np.abs(tr.q).max() < REST_TOL and np.abs(tr.tree_q - z).max() < REST_TOL
    # the buoyancy's potential ρ_f A L gᵀ p_mid, apart from the rigid weights' −(m_b + ρ A L) gᵀ p
    V_b = RHO * np.pi * RADIUS ** 2 * L * (-9.81 * z)
    assert np.abs(tr.energy["buoyancy"] - V_b).max() < WEIGHT_RTOL * abs(V_b)
    assert np.abs(tr.energy["gravity"] + V_b + m_b * (-9.81 * z)).max() < WEIGHT_RTOL * abs(V_b)


def _arm():
    b = ld.ModelBuilder("arm", base="fixed")
    b.add_base("base", mass=3.0, com=(0.0, 0.0, 0.05), inertia=np.diag([0.02, 0.03, 0.04]))
    b.add_body("link_1", parent="base", joint="revolute", axis=(0, 0, 1), xyz=(0, 0, 0.1),
               mass=1.0, com=(0.25, 0, 0), inertia=np.diag([1e-3, 2e-2, 2e-2]))
    b.add_body("link_2", parent="link_1", joint="revolute", axis=(0, 1, 0), xyz=(0.5, 0, 0),
               mass=0.5, com=(0.2, 0.01, 0), inertia=np.diag([3e-3, 1e-2, 1.2e-2]))
    return b.build()


def _balance(tr):
    """max |E − E(0) − W| / max |each part| (E the energies, W the works)."""
    e = tr.energy
    works = [k for k in e if k.endswith("_work")]
    E = sum(e[k] for k in e if k not in works) - sum(e[k] for k in works)
    return np.abs(E - E[0]).max() / max(np.abs(v).max() for v in e.values())


def test_energy_balance_in_a_fluid_is_second_order_in_dt():
    rod = _rod(1e6)
    loads = dict(drag=(ResistiveForceTheory(0.5, 1.0), QuadraticDrag(RHO_F, 1.0, 0.02)),
                 lighthill=RHO_F, buoyancy=400.0, added_mass=section_added_mass(rod, RHO_F))
    errors = []
    for dt in (2e-3, 1e-3):
        tr = simulate_attached(_arm(), rod, 0.3, dt, body="link_2", placement=PLACEMENT,
                               q0=[0.3, -0.4], v0=[2.0, -1.5], rho_inf=1.0,
                               torques=lambda t, q, v: np.array([0.8 * np.sin(6 * t),
                                                                 0.5 * np.cos(4 * t)]), **loads)
        errors.append(_balance(tr))
    assert errors[-1] < ENERGY_RTOL
    assert np.log2(errors[0] / errors[1]) > ENERGY_ORDER, errors
    # every load did work or held energy
    e = tr.energy
    for key in ("drag_work", "lighthill_work", "buoyancy"):
        assert np.abs(e[key] - e[key][0]).max() > 1e-3 * np.abs(e["kinetic"]).max(), key


def _cart():
    """A cart on a prismatic x joint with a turret (revolute z), its rod lying on the ground."""
    b = ld.ModelBuilder("cart", base="fixed")
    b.add_base("rail", mass=0.0)
    b.add_body("cart", parent="rail", joint="prismatic", axis=(1, 0, 0),
               xyz=(0.0, 0.0, 0.0), mass=1.0, inertia=np.diag([1e-2, 1e-2, 1e-2]))
    b.add_body("turret", parent="cart", joint="revolute", axis=(0, 0, 1), mass=0.2,
               inertia=np.diag([1e-3, 1e-3, 1e-3]))
    return b.build()


def test_energy_balance_with_the_ground_is_second_order_in_dt():
    rod = _rod(5e5)
    ground = AnisotropicGround(2e4, 20.0, mu_forward=0.2, mu_backward=0.4, mu_lateral=0.6,
                               slip_tol=1e-2)
    placement = (np.eye(3), np.array([0.0, 0.0, RADIUS]))
    errors = []
    for dt in (1e-3, 5e-4):
        tr = simulate_attached(_cart(), rod, 0.2, dt, body="turret", placement=placement,
                               ground=ground, rho_inf=1.0,
                               torques=lambda t, q, v: np.array([-3.0 * np.sin(8 * t),
                                                                 0.3 * np.cos(5 * t)]))
        errors.append(_balance(tr))
    assert errors[-1] < GROUND_ENERGY_RTOL
    assert np.log2(errors[0] / errors[1]) > ENERGY_ORDER, errors
    e = tr.energy
    assert e["ground_work"][-1] < -0.1 * np.abs(e["torque_work"]).max()
    # the internal wrench is recorded with the ground (its balance at the clamp against the
    # tree's inverse dynamics: test_cosserat_wrench_loads.py)
    assert tr.internal_wrench.shape == tr.stress.shape
    assert np.all(np.isfinite(tr.internal_wrench))


def test_bad_loads_get_simulate_softs_messages():
    rod, stand = _rod(), _stand()
    bad = [dict(drag="water"), dict(drag=(ResistiveForceTheory(1.0, 2.0),) * 2),
           dict(buoyancy=-1.0), dict(buoyancy=True), dict(lighthill="water"),
           dict(added_mass=np.eye(5)), dict(added_mass=-np.eye(6))]
    for kwargs in bad:
        with pytest.raises(ValueError) as soft:
            simulate_soft(rod, 0.1, 1e-3, **kwargs)
        with pytest.raises(ValueError) as attached:
            simulate_attached(stand, rod, 0.1, 1e-3, body="support", **kwargs)
        # the same message, the function's name at its head
        assert str(attached.value) == str(soft.value).replace("simulate_soft",
                                                              "simulate_attached"), kwargs
    with pytest.raises(ValueError, match=r"simulate_attached: drag must be a "
                                         r"locodyn.forces.ResistiveForceTheory"):
        simulate_attached(stand, rod, 0.1, 1e-3, body="support", drag="water")
    with pytest.raises(ValueError, match=r"ground must be an AnisotropicGround or None, found 3"):
        simulate_attached(stand, rod, 0.1, 1e-3, body="support", ground=3)
    with pytest.raises(ValueError, match=r"AttachedRod: buoyancy \(the fluid's density"):
        AttachedRod(stand, rod, "support", buoyancy=-2.0)
