"""Buoyancy on a soft rod: Archimedes' force of a fluid at rest, per unit length.

A rod of section area A(X) (m²) immersed in a fluid of density ρ_f (kg/m³) at rest under gravity
g (m/s², world) carries, per unit reference length, the force

    f_b(X) = −ρ_f A(X) g        (N/m, world frame, at the centreline)

opposite to gravity (the hydrostatic pressure's resultant on the section's lateral surface; the
section's centroid is on the centreline, so no couple). It is conservative, with the potential
V_b = ρ_f ∫ A(X) gᵀ p(X) dX (J). Since the rigid weight is f_g = ρ A g, both enter the GVS
kernels (:func:`locodyn.cosserat.gvs.assemble`) through one *weight inertia*: the quadrature-
weighted 𝓜 whose linear block w_k ρ A_k I₃ becomes w_k (ρ − ρ_f) A_k I₃ (the net weight), the
inertia of the equations (M, the bias) keeping ρ (and an added mass). A tip body
(:class:`~locodyn.cosserat.grid.TipBody`) gets no buoyancy (its volume is not known).
"""

from __future__ import annotations

import numpy as np


def line_displacement(grid, fluid_density):
    """w_k ρ_f A(X_k) (S+1,) (kg): the displaced fluid's mass at each quadrature node of a
    :class:`~locodyn.cosserat.grid.GVSGrid` (0 at the nodes of weight 0)."""
    area = np.asarray(grid.rod.section.area(grid.X), dtype=np.float64)
    return grid.w * (fluid_density * area)


def weight_inertia(grid, fluid_density):
    """The weight inertia (S+1, 6, 6) of :func:`~locodyn.cosserat.gvs.assemble`'s ``Mg``: the
    grid's rigid w_k 𝓜(X_k) (+ the tip body) with the displaced fluid's mass taken off the linear
    block, w_k (ρ − ρ_f) A_k I₃: gravity and buoyancy, Q = ∫ Jᵀ ((ρ − ρ_f) A Rᵀ g, 0) dX, and
    their potential. ``grid.Mw`` itself for ρ_f = None."""
    if fluid_density is None:
        return grid.Mw
    out = grid.Mw.copy()
    m = line_displacement(grid, fluid_density)
    # w (ρ − ρ_f) A on the linear diagonal: f_g + f_b = (ρ − ρ_f) A g
    for i in range(3):
        out[:, i, i] -= m
    return out


def buoyancy_potential(grid, fluid_density, gravity, p):
    """V_b = ρ_f ∫ A gᵀ p dX (J) at each recorded state: p (N, S+1, 3) the world positions of
    the grid's nodes (m), gravity (3,) (m/s²); (N,). The same quadrature as the kernels' V (the
    mass nodes are grid nodes), so that V_gravity = V_kernel − V_b is the rigid weight's."""
    m = line_displacement(grid, fluid_density)
    # V_b = Σ_k w_k ρ_f A_k gᵀ p_k
    return np.einsum("k,tki,i->t", m, p, np.asarray(gravity, dtype=np.float64))


__all__ = ["buoyancy_potential", "line_displacement", "weight_inertia"]
