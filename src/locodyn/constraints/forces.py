"""Contact forces of wheels, rings, anchors and loops from their multipliers.

The multiplier λ_k of a row with world direction d_k (or body direction e_k) is the force along
that direction at the constraint's point: J_cᵀ λ is the generalized force of Σ_k λ_k d_k applied
at the point (for a loop: on body_a at point_a, and its opposite on body_b). Summing a constraint's
rows gives its force as a vector, in the world and in the body frame.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from locodyn.algorithms.kinematics import forward_kinematics, local_transforms, world_poses
from locodyn.constraints.descriptions import bind
from locodyn.model.state_table import kernel_tables


class ContactForce(NamedTuple):
    """The force one constraint exerts on its body (on body_a for a loop), N.

    Attributes:
        constraint: the description (its label, e.g. ``"Wheel(link_1)"``, in a Trajectory's
            ``constraint_forces``). body: the body's name.
        world: (3,) in world axes. body_frame: (3,) in the body's axes. point: (3,) where it acts,
            world position (m): the body point, or a rolling wheel's contact point. Along a
            trajectory each is (N, 3), one row per output time.
    """

    constraint: object
    body: str
    world: np.ndarray
    body_frame: np.ndarray
    point: np.ndarray


def _label(b):
    """The constraint's label: its rows' labels (:func:`~locodyn.constraints.row_labels`) less the
    row suffix."""
    c = b.constraint
    if b.kind == "loop":
        return f"Loop({c.body_a}, {c.body_b})"
    return f"{type(c).__name__}({c.body})"


def _forces(bound, W_R_B, W_p_B, lam, labels=False):
    """:class:`ContactForce` per force-carrying constraint of ``bound`` at N states: world poses
    W_R_B (N, nb, 3, 3), W_p_B (N, nb, 3), multipliers lam (N, m); arrays (N, 3)."""
    out = []
    for b in bound:
        i, d = b.bodies[0] if b.bodies else None, b.data
        lk = lam[:, b.start:b.start + b.rows]
        R = W_R_B[:, i] if i is not None else None

        def world(x):  # R x for body vectors x (N, 3) or (3,)
            return np.einsum("nij,nj->ni", R, np.broadcast_to(x, lk.shape[:1] + (3,)))

        def body(x):  # Rᵀ x for world vectors x (N, 3)
            return np.einsum("nji,nj->ni", R, x)

        if b.kind in ("wheel", "ring"):
            # Σ λ_k e_k in the body frame
            f_body = lk @ d["E"]
            f = world(f_body)
            point = W_p_B[:, i] + world(d["point"])
        elif b.kind == "rolling":
            # λ_ℓ ℓ + λ_f f at the contact C = centre − ρ t (world)
            n = d["normal"]
            e = world(d["axle"])
            t = n - (e @ n)[:, None] * e
            t /= np.linalg.norm(t, axis=1, keepdims=True)
            fdir = np.cross(e, n)
            fdir /= np.linalg.norm(fdir, axis=1, keepdims=True)
            f = lk[:, :1] * np.cross(n, fdir) + lk[:, 1:2] * fdir
            f_body = body(f)
            point = W_p_B[:, i] + world(d["point"]) - d["radius"] * t
        elif b.kind == "anchor":
            # Σ λ_k d_k in the world
            f = lk @ d["D"]
            f_body = body(f)
            point = W_p_B[:, i] + world(d["point"])
        elif b.kind == "loop":
            f = lk[:, :3].copy()
            f_body = body(f)
            point = W_p_B[:, i] + world(d["point_a"])
        else:
            continue
        name = b.constraint.body_a if b.kind == "loop" else b.constraint.body
        out.append(ContactForce(_label(b) if labels else b.constraint, name, f, f_body, point))
    return out


def _checked_multipliers(bound, lam, shape):
    m = sum(b.rows for b in bound)
    lam = np.asarray(lam, dtype=np.float64)
    if lam.shape != shape + (m,):
        raise ValueError(f"lam: expected one multiplier per row, shape {shape + (m,)}, found {lam.shape}")
    return lam


def contact_forces(model, constraints, q, lam) -> list:
    """The force of each wheel, ring, anchor and loop constraint from the multipliers ``lam`` (m,)
    of :func:`locodyn.constrained_dynamics` or :func:`locodyn.constraint_forces` (couplings and
    loop align rows carry torques and are left out; a loop's force is the one on body_a).

    Returns:
        a list of :class:`ContactForce`, in the order of the constraints.
    """
    bound = bind(model, constraints)
    lam = _checked_multipliers(bound, lam, ())
    W_R_B, W_p_B = world_poses(model.kernel_data[0], *local_transforms(*kernel_tables(model, q), q))
    return [ContactForce(c.constraint, c.body, c.world[0], c.body_frame[0], c.point[0])
            for c in _forces(bound, W_R_B[None], W_p_B[None], lam[None])]


def contact_force_history(model, constraints, q, lam) -> tuple:
    """:func:`contact_forces` along a run: q (N, nq), lam (N, m) (a Trajectory's ``q`` and
    ``multipliers``). Returns a tuple of :class:`ContactForce` whose ``constraint`` is the label
    (``"Wheel(link_1)"``, ``"Loop(rocker, ground)"``) and whose arrays are (N, 3)."""
    bound = bind(model, constraints)
    q = np.asarray(q, dtype=np.float64)
    lam = _checked_multipliers(bound, lam, q.shape[:1])
    W_H_B = forward_kinematics(model, q)
    return tuple(_forces(bound, W_H_B[..., :3, :3], W_H_B[..., :3, 3], lam, labels=True))


__all__ = ["ContactForce", "contact_force_history", "contact_forces"]
