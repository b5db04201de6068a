"""Contact forces of wheels, rings, anchors and loops from their multipliers.

The multiplier λ_k of a row with world direction d_k (or body direction e_k) is the force along
that direction at the constraint's point: J_cᵀ λ is the generalized force of Σ_k λ_k d_k applied
at the point (for a loop: on body_a at point_a, and its opposite on body_b). Summing a constraint's
rows gives its force as a vector, in the world and in the body frame.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from locodyn.algorithms.kinematics import local_transforms, world_poses
from locodyn.constraints.descriptions import bind


class ContactForce(NamedTuple):
    """The force one constraint exerts on its body (on body_a for a loop), N.

    Attributes:
        constraint: the description. body: the body's name.
        world: (3,) in world axes. body_frame: (3,) in the body's axes. point: (3,) where it acts,
            world position (m): the body point, or a rolling wheel's contact point.
    """

    constraint: object
    body: str
    world: np.ndarray
    body_frame: np.ndarray
    point: np.ndarray


def contact_forces(model, constraints, q, lam) -> list:
    """The force of each wheel, ring, anchor and loop constraint from the multipliers ``lam`` (m,)
    of :func:`locodyn.constrained_dynamics` or :func:`locodyn.constraint_forces` (couplings and
    loop align rows carry torques and are left out; a loop's force is the one on body_a).

    Returns:
        a list of :class:`ContactForce`, in the order of the constraints.
    """
    bound = bind(model, constraints)
    lam = np.asarray(lam, dtype=np.float64)
    m = sum(b.rows for b in bound)
    if lam.shape != (m,):
        raise ValueError(f"lam: expected one multiplier per row, shape ({m},), found {lam.shape}")
    W_R_B, W_p_B = world_poses(model.kernel_data[0], *local_transforms(*model.kernel_data[:2], q))
    out = []
    for b in bound:
        i, d = b.bodies[0] if b.bodies else None, b.data
        lk = lam[b.start:b.start + b.rows]
        R = W_R_B[i] if i is not None else None
        if b.kind in ("wheel", "ring"):
            # Σ λ_k e_k in the body frame
            f_body = d["E"].T @ lk
            f = R @ f_body
            point = W_p_B[i] + R @ d["point"]
        elif b.kind == "rolling":
            # λ_ℓ ℓ + λ_f f at the contact C = centre − ρ t (world)
            n, e = d["normal"], R @ d["axle"]
            t = n - (n @ e) * e
            t /= np.linalg.norm(t)
            fdir = np.cross(e, n)
            fdir /= np.linalg.norm(fdir)
            f = lk[0] * np.cross(n, fdir) + lk[1] * fdir
            f_body = R.T @ f
            point = W_p_B[i] + R @ d["point"] - d["radius"] * t
        elif b.kind == "anchor":
            # Σ λ_k d_k in the world
            f = d["D"].T @ lk
            f_body = R.T @ f
            point = W_p_B[i] + R @ d["point"]
        elif b.kind == "loop":
            f = lk[:3].copy()
            f_body = R.T @ f
            point = W_p_B[i] + R @ d["point_a"]
        else:
            continue
        name = b.constraint.body_a if b.kind == "loop" else b.constraint.body
        out.append(ContactForce(b.constraint, name, f, f_body, point))
    return out


__all__ = ["ContactForce", "contact_forces"]
