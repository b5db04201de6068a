"""Low Reynolds number locomotion: the viscous connection.

At zero Reynolds number the inertia of the swimmer and of the fluid vanishes, and the external
wrench on the whole system is zero at every instant (Purcell 1977, "Life at low Reynolds
number"). With a drag law linear in the body twists — resistive force theory (Gray & Hancock
1955; Lighthill 1975) or a uniform viscous drag — each body i of the tree feels

    f_i = −C_i ν_i,     ν_i = J_i^b η + J_i^r ṙ,

with C_i (6, 6) its damping matrix (body frame, at the body origin;
:meth:`~locodyn.forces.ResistiveForceTheory.damping_matrices`), and J_i = [J_i^b, J_i^r] its body
Jacobian with the base at the identity (J_i^b = Ad_{g_0i}⁻¹ S_0 carries the base twist into
body i's frame, J_i^r the joint columns). The balance of the whole system on the base's
directions, Σ_i J_i^bᵀ f_i = 0, is linear in (η, ṙ):

    𝕂(r) η + 𝔹(r) ṙ = 0,   𝕂 = Σ_i J_i^bᵀ C_i J_i^b,   𝔹 = Σ_i J_i^bᵀ C_i J_i^r,

so η = −𝒜_v(r) ṙ with the **viscous connection** 𝒜_v = 𝕂⁻¹ 𝔹 (Kelly & Murray 1995; Hatton &
Choset 2011, 2013) — the mechanical connection 𝕄⁻¹ m (:func:`locodyn.mechanical_connection`)
with the locked inertia replaced by the locked damping 𝕂. The motion is kinematic: g(t) follows
from the shape path alone by ġ = g (−𝒜_v ṙ)^, independent of its timing
(:func:`locodyn.geometric_phase` with ``drag=``). 𝒜_v is homogeneous of degree 0 in C: scaling
every coefficient leaves it unchanged (for RFT only c_n/c_t matters). For a planar base only
the in-plane balance (Fx, Fy, τz) is imposed — the rest is carried by the plane.

Frames and units: η = (V, Ω) the base twist in the base frame (m/s, rad/s), (linear, angular);
planar η = (Vx, Vy, Ω). 𝒜_v is (6, nj) (free base) or (3, nj) (planar base), in m/rad and 1 for
revolute joints. 𝕂 in N s/m, N s, N m s by block.
"""

from __future__ import annotations

import numpy as np

from locodyn.algorithms.connection import _shape_configurations
from locodyn.algorithms.jacobians import frame_jacobian
from locodyn.model.joints import require_euclidean_shape

#: 𝕂 must be positive definite: its smallest eigenvalue > LOCKED_DAMPING_TOL × its largest
LOCKED_DAMPING_TOL = 1e-12


def damping_matrices(model, drag) -> np.ndarray:
    """C (nb, 6, 6): the summed damping matrices of ``drag`` — one force model linear in the
    twists (:class:`~locodyn.forces.ViscousDrag`, :class:`~locodyn.forces.ResistiveForceTheory`)
    or a sequence of them — f_i = −C_i ν_i, body frame, at the body origin.

    Raises TypeError for a model that is not linear in the twists (one with no
    ``damping_matrices``: gravity, a Python callable)."""
    models = drag if isinstance(drag, (list, tuple)) else (drag,)
    if not models:
        raise TypeError("viscous_connection: drag is empty; pass a ResistiveForceTheory or a ViscousDrag")
    C = np.zeros((model.nbodies, 6, 6))
    for m in models:
        if not callable(getattr(m, "damping_matrices", None)):
            raise TypeError(f"viscous_connection: drag must be linear in the body twists (ResistiveForceTheory, "
                            f"ViscousDrag), found {type(m).__name__}")
        C += m.damping_matrices(model)
    return C


def locked_damping(model, r, drag):
    """(𝕂, 𝔹): the locked damping 𝕂 (nvb, nvb) and the shape coupling 𝔹 (nvb, nj) of the force
    balance 𝕂 η + 𝔹 ṙ = 0 at shape r (module docstring); a leading batch dimension when r is
    batched (batch, nj). Base at the identity (both are independent of the base pose)."""
    require_euclidean_shape(model, "locked_damping")
    C = damping_matrices(model, drag)
    q = _shape_configurations(model, r)
    # J_i (…, 6, nv): body Jacobians of every body, base at the identity
    J = np.stack([frame_jacobian(model, q, name, "body") for name in model.body_names], axis=-3)
    # Σ_i J_iᵀ C_i J_i, then its base rows
    M = np.einsum("...bki,bkl,...blj->...ij", J, C, J)
    nvb = model.nv_base
    return M[..., :nvb, :nvb], M[..., :nvb, nvb:]


def viscous_connection(model, r, drag) -> np.ndarray:
    """The viscous connection 𝒜_v(r) = 𝕂⁻¹(r) 𝔹(r): at zero Reynolds number, η = −𝒜_v(r) ṙ.

    Same sign convention and shapes as :func:`locodyn.mechanical_connection`. η = (V, Ω) is the
    base twist in the base frame (m/s, rad/s), ṙ the joint rates. The model's inertia is not
    read: the force balance Σ J_i^bᵀ f_i = 0 of the drag alone decides the motion.

    Args:
        model: a Model with a free or planar base.
        r: joint coordinates (nq − nq_base,) (rad or m), or a batch (batch, nq − nq_base).
        drag: a force model linear in the twists — :class:`~locodyn.forces.ResistiveForceTheory`
            or :class:`~locodyn.forces.ViscousDrag` — or a sequence of them (their damping adds).

    Returns:
        𝒜_v (6, nj) for a free base, (3, nj) (rows Vx, Vy, Ω) for a planar base; (batch, …) for
        a batch.

    Raises:
        ValueError: fixed base; r of the wrong shape; RFT on a model without slender collision
            geometry; a drag that does not resist every base motion at r (𝕂 singular: its
            smallest eigenvalue ≤ LOCKED_DAMPING_TOL × its largest).
        TypeError: a drag not linear in the twists (gravity, a callable).
    """
    require_euclidean_shape(model, "viscous_connection")
    if model.base == "fixed":
        raise ValueError(f"model {model.name!r} has a fixed base: it has no viscous connection")
    K, B = locked_damping(model, r, drag)
    eig = np.linalg.eigvalsh(K)
    if np.any(eig[..., 0] <= LOCKED_DAMPING_TOL * np.abs(eig[..., -1])):
        raise ValueError(f"viscous_connection: the drag on model {model.name!r} does not resist every motion of "
                         f"its base (the locked damping is singular, eigenvalues {eig.reshape(-1, eig.shape[-1])[0]})")
    return np.linalg.solve(K, B)


__all__ = ["damping_matrices", "locked_damping", "viscous_connection"]
