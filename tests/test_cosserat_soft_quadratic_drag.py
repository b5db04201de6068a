"""Quadratic (Morison) drag on soft rods: simulate_soft(..., drag=ld.cosserat.QuadraticDrag(...)).

Per unit length, in the section frame (V the section's velocity, u_n = √(V_y² + V_z²)):
f = (−c_x |V_x| V_x, −c_y u_n V_y, −c_z u_n V_z), c_x = ½ ρ_f C_f π (a + b), c_y = ½ ρ_f C_d 2b,
c_z = ½ ρ_f C_d 2a. Checks:

* at a random state of a tapered elliptic free rod, the kernel's generalised force is the
  quadrature Σ w_k J_kᵀ (f_k, 0) of the imposed-strain model's QuadraticDrag.distributed (an
  independent NumPy form of the law) and Q·v is its power ∫ f·V dX (quadratic_power);
* a straight free rod translating along and across itself: m V̇ = −c V |V| per unit length,
  V(t) = V₀ / (1 + c V₀ t / ρA) in closed form, at the integrator's order 2;
* a clamped cantilever flapping (ρ∞ = 1): kinetic + elastic − drag_work is conserved at order 2,
  and the work never increases;
* with resistive force theory as well (drag=(rft, quadratic)): ρA V̇ = −c V − c_q V |V| in
  closed form, at order 2;
* locodyn.forces.QuadraticDrag with the same coefficients gives the same run; a bad drag is a
  clear error.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import locodyn as ld
from locodyn.cosserat import Elliptic, Legendre, QuadraticDrag, Rod, gvs
from locodyn.cosserat.contact import quadratic_arrays, quadratic_power, quadratic_wrench
from locodyn.cosserat.dynamics import simulate_soft
from locodyn.cosserat.grid import GVSGrid

NO_GRAVITY = (0.0, 0.0, 0.0)
WATER = 1000.0
#: the kernel against the imposed model's law (the same products in another order) and Q·v
#: against its power: round-off, observed 1.2e-16 (Q), 0 (the power) and 1.6e-16 (Q·v) relative
FORMULA_RTOL = 1e-12
#: the straight rod's velocity against V₀/(1 + c V₀ t/ρA) over 0.5 s at dt = 2.5 ms, relative
#: to V₀ (across: c V₀/ρA = 16 /s, V falls to 11 %; along: 0.3 /s); observed 1.2e-4 and 2.7e-8
#: (1.9e-3, 4.7e-4 across at 10, 5 ms)
DECAY_RTOL = 3e-4
#: its order from dt = 5 to 2.5 ms: observed 2.01 (across)
ORDER_RANGE = (1.9, 2.1)
#: the clamped flapper's |E − E(0) − W| / |W(end)| at dt = 2.5 ms (observed 3.5e-4; 1.4e-3 at
#: 5 ms, 8.7e-5 at 1.25 ms: order 2.00; the drag takes 71 % of the energy) and its least order
ENERGY_RTOL = 1e-3
ORDER_MIN = 1.8


def _tapered_elliptic():
    """A free-swimming elliptic rod whose semi-axes (a along y, b along z, m) shrink to the tail."""
    return Rod(1.0, section=Elliptic(lambda X: 0.02 - 0.01 * X, lambda X: 0.008 - 0.002 * X),
               density=1000.0, young=1e6, shear=4e5,
               modes={"bend_z": Legendre(2), "bend_y": Legendre(2), "stretch": Legendre(1)})


def test_quadratic_drag_is_the_strip_law_and_its_virtual_power():
    rod = _tapered_elliptic()
    drag = QuadraticDrag(WATER, 1.2, 0.02)
    grid = GVSGrid(rod, 4, base="free")
    rng = np.random.default_rng(3)
    q = np.r_[np.zeros(6), 0.4 * rng.standard_normal(grid.n - 6)]
    v = rng.standard_normal(grid.n)
    R, p, J, eta, etadot = grid.work()[:5]
    gvs.forward(q, v, grid.h, grid.Phi_m, grid.xi0_m, R, p, J, eta, etadot, True)
    quad = quadratic_arrays(grid, drag)
    Q = np.zeros(grid.n)
    quadratic_wrench(J, eta, grid.w, quad, Q)
    # the imposed model's law (loads.QuadraticDrag.distributed) on the same sections
    f = drag.distributed(grid.X, R, p, eta, rod)
    Q_ref = np.einsum("k,kic,ki->c", grid.w, J, f)
    err_Q = np.abs(Q - Q_ref).max() / np.abs(Q_ref).max()
    assert err_Q <= FORMULA_RTOL, err_Q
    # Q·v = ∫ f·V dX < 0
    P = quadratic_power(eta, grid.w, quad)
    assert P < 0.0
    assert abs(P - np.einsum("k,ki,ki->", grid.w, f, eta)) <= FORMULA_RTOL * abs(P)
    err_P = abs(Q @ v - P) / abs(P)
    assert err_P <= FORMULA_RTOL, err_P


def _translate(dt, drag=None):
    # a straight circular rod translating along (0.3 m/s) and across (0.5 m/s) itself
    rod = Rod(1.0, radius=0.01, density=1000.0, young=1e6, shear=4e5,
              modes={"bend_z": Legendre(2), "bend_y": Legendre(1)})
    drag = QuadraticDrag(WATER, 1.0, 0.01) if drag is None else drag
    return simulate_soft(rod, 0.5, dt, gravity=NO_GRAVITY, clamp=None, intervals=4,
                         head_twist=[0.3, 0.5, 0.0, 0.0, 0.0, 0.0], drag=drag)


def _decay_errors(tr):
    r, rho_A = 0.01, 1000.0 * math.pi * 0.01**2
    c_y = 0.5 * WATER * 1.0 * 2.0 * r
    c_x = 0.5 * WATER * 0.01 * math.pi * 2.0 * r
    # ρA V̇ = −c V |V|:  V(t) = V₀ / (1 + c V₀ t / ρA)
    Vy = 0.5 / (1.0 + c_y * 0.5 * tr.t / rho_A)
    Vx = 0.3 / (1.0 + c_x * 0.3 * tr.t / rho_A)
    return (np.abs(tr.head_twist[:, 1] - Vy).max() / 0.5,
            np.abs(tr.head_twist[:, 0] - Vx).max() / 0.3, Vy[-1] / 0.5)


def test_a_translating_rod_decays_as_the_closed_form():
    coarse = _translate(5e-3)
    fine = _translate(2.5e-3)
    across, along, left = _decay_errors(fine)
    assert left < 0.2  # the drag is strong: the lateral speed falls below 20 %
    assert across <= DECAY_RTOL, across
    assert along <= DECAY_RTOL, along
    order = math.log2(_decay_errors(coarse)[0] / across)
    assert ORDER_RANGE[0] <= order <= ORDER_RANGE[1], order
    # it stays straight and moves as one body
    assert np.abs(fine.q).max() < 1e-9
    # (to Newton's tolerance: observed 4.8e-11 m/s at 5 ms)
    np.testing.assert_allclose(fine.head_twist[:, 2:], 0.0, atol=1e-9)


def _combined_decay_errors(tr, c_t, c_n):
    r, rho_A = 0.01, 1000.0 * math.pi * 0.01**2
    c_y = 0.5 * WATER * 1.0 * 2.0 * r
    c_x = 0.5 * WATER * 0.01 * math.pi * 2.0 * r

    def decay(V0, c_lin, c_quad):
        # ρA V̇ = −c_lin V − c_quad V |V|:  V(t) = α V₀ e^{−αt} / (α + β V₀ (1 − e^{−αt})), α = c_lin/ρA, β = c_quad/ρA
        a, b = c_lin / rho_A, c_quad / rho_A
        e = np.exp(-a * tr.t)
        return a * V0 * e / (a + b * V0 * (1.0 - e))

    Vy, Vx = decay(0.5, c_n, c_y), decay(0.3, c_t, c_x)
    return (np.abs(tr.head_twist[:, 1] - Vy).max() / 0.5,
            np.abs(tr.head_twist[:, 0] - Vx).max() / 0.3, Vy[-1] / 0.5)


def test_viscous_and_quadratic_drag_together_decay_as_the_closed_form():
    """drag=(ResistiveForceTheory, QuadraticDrag): both act, ρA V̇ = −c V − c_q V |V| across and
    along the rod, whose closed form neither drag alone follows (observed at 2.5 ms: 2.0e-4 across,
    6.0e-8 along, order 2.00; the quadratic drag alone is 0.14 off it)."""
    c_t, c_n = 0.05, 2.0
    both = (ld.forces.ResistiveForceTheory(c_t, c_n), QuadraticDrag(WATER, 1.0, 0.01))
    coarse, fine = _translate(5e-3, both), _translate(2.5e-3, both)
    across, along, left = _combined_decay_errors(fine, c_t, c_n)
    assert left < 0.05  # the lateral speed falls to 1.2 % (11 % with the quadratic drag alone)
    assert across <= DECAY_RTOL, across
    assert along <= DECAY_RTOL, along
    order = math.log2(_combined_decay_errors(coarse, c_t, c_n)[0] / across)
    assert ORDER_RANGE[0] <= order <= ORDER_RANGE[1], order
    # the quadratic drag alone is far from this closed form: the viscous part is not ignored
    assert _combined_decay_errors(_translate(2.5e-3), c_t, c_n)[0] > 100 * DECAY_RTOL
    W = fine.energy["drag_work"]
    assert np.all(np.diff(W) <= 0.0)


def test_a_drag_tuple_holds_one_model_of_each_kind():
    rod = Rod(1.0, radius=0.01, density=1000.0, young=1e6, poisson=0.5, modes={"bend_z": Legendre(1)})
    rft = ld.forces.ResistiveForceTheory(0.1, 0.2)
    for bad in ((rft, rft), (), (rft, "water")):
        with pytest.raises(ValueError, match=r"simulate_soft: drag must be .* or a tuple of at most one of "
                                             r"each; found the tuple"):
            simulate_soft(rod, 0.01, 0.01, drag=bad)


def test_the_rigid_sides_quadratic_drag_gives_the_same_run():
    a = _translate(1e-2)
    b = _translate(1e-2, ld.forces.QuadraticDrag(WATER, normal=1.0, tangential=0.01))
    np.testing.assert_array_equal(a.head_twist, b.head_twist)
    np.testing.assert_array_equal(a.energy["drag_work"], b.energy["drag_work"])


def _clamped_flap(dt):
    rod = Rod(1.0, section=Elliptic(0.02, 0.008), density=1000.0, young=2e5, shear=8e4,
              modes={"stretch": Legendre(1), "bend_z": Legendre(2), "bend_y": Legendre(1)})
    tr = simulate_soft(rod, 0.5, dt, gravity=NO_GRAVITY, intervals=4, rho_inf=1.0,
                       qdot0=[-0.3, 0.1, 1.0, 0.3, 1.0, 0.0, 0.5],
                       drag=QuadraticDrag(WATER, 1.0, 0.01))
    e = tr.energy
    W = e["drag_work"]
    E = e["kinetic"] + e["elastic"]
    return np.abs(E - E[0] - W).max() / abs(W[-1]), W, E


def test_clamped_energy_balance_converges_at_order_two():
    coarse, _, _ = _clamped_flap(5e-3)
    fine, W, E = _clamped_flap(2.5e-3)
    assert -W[-1] > 0.2 * E[0]  # the drag takes a good part of the energy
    assert np.all(np.diff(W) <= 0.0)  # it only dissipates
    assert fine <= ENERGY_RTOL, fine
    order = math.log2(coarse / fine)
    assert order >= ORDER_MIN, (coarse, fine, order)


def test_bad_drag_is_a_clear_error():
    rod = Rod(1.0, radius=0.01, density=1000.0, young=1e6, poisson=0.5, modes={"bend_z": Legendre(1)})
    with pytest.raises(ValueError, match=r"simulate_soft: drag must be a locodyn.forces."
                                         r"ResistiveForceTheory.*locodyn.cosserat.QuadraticDrag"
                                         r".*a tuple of one of each.* found 'water'"):
        simulate_soft(rod, 0.01, 0.01, drag="water")
