"""Symbolic forward kinematics and frame Jacobians: CasADi twins of
:mod:`locodyn.algorithms.kinematics` and :mod:`locodyn.algorithms.jacobians`.

Pose convention: ``W_H_F`` (4, 4) is the homogeneous matrix of frame F in the world W.
"""

from __future__ import annotations

import re

import casadi as ca

from locodyn.symbolic import _spatial as sp

#: reference → code, as in :data:`locodyn.algorithms.jacobians.REFERENCES`.
REFERENCES = {"body": 0, "world": 1, "world_aligned": 2}


def state_symbol(name: str, size: int):
    """A symbolic column ``name`` (size, 1) of CasADi SX."""
    return ca.SX.sym(name, size, 1)


def function_name(*parts) -> str:
    """A CasADi-valid Function name (letters, digits, underscores) made of ``parts``."""
    name = "_".join(str(p) for p in parts)
    name = re.sub(r"\W", "_", name, flags=re.ASCII)
    return name if re.match(r"[A-Za-z]", name) else "f_" + name


def local_transforms(bodies, q):
    """Lists P_R_B [(3, 3)] and P_p_B [(3, 1)]: each body frame in its parent (world for the base).

    g_parent,i = placement_i · g_joint_i(q), as in kinematics.local_transforms.
    """
    P_R_B, P_p_B = [], []
    for b in bodies:
        R_j, p_j = sp.joint_transform(b, q)
        P_R_B.append(ca.mtimes(b.R_place, R_j))
        P_p_B.append(b.p_place + ca.mtimes(b.R_place, p_j))
    return P_R_B, P_p_B


def world_poses(bodies, P_R_B, P_p_B):
    """Lists W_R_B, W_p_B: g_W,i = g_W,parent · g_parent,i (kinematics.world_poses)."""
    W_R_B, W_p_B = [], []
    for i, b in enumerate(bodies):
        if b.parent < 0:
            W_R_B.append(P_R_B[i])
            W_p_B.append(P_p_B[i])
        else:
            W_R_B.append(ca.mtimes(W_R_B[b.parent], P_R_B[i]))
            W_p_B.append(W_p_B[b.parent] + ca.mtimes(W_R_B[b.parent], P_p_B[i]))
    return W_R_B, W_p_B


def _frame(model, frame):
    """(index, body, B_R_F DM (3, 3), B_p_F DM (3, 1)) of a frame given by name or index."""
    f = model.frame_index(frame)
    return (f, int(model.frame_bodies[f]), ca.DM(model.frame_rotations[f]),
            ca.DM(model.frame_translations[f]))


def frame_in_world(model, poses, frame):
    """(W_R_F, W_p_F, body) of a frame from the bodies' world poses ``poses`` = (W_R_B, W_p_B)."""
    _, body, B_R_F, B_p_F = _frame(model, frame)
    W_R_B, W_p_B = poses
    # g_W,F = g_W,B · g_B,F
    return ca.mtimes(W_R_B[body], B_R_F), W_p_B[body] + ca.mtimes(W_R_B[body], B_p_F), body


def _frame_in_world(model, q, frame):
    """(W_R_F, W_p_F, body, W_R_B, W_p_B) for a frame, symbolic in q."""
    bodies = sp.body_data(model, q)
    W_R_B, W_p_B = world_poses(bodies, *local_transforms(bodies, q))
    W_R_F, W_p_F, body = frame_in_world(model, (W_R_B, W_p_B), frame)
    return bodies, W_R_F, W_p_F, body, W_R_B, W_p_B


def jacobian_expr(model, bodies, poses, frame, reference):
    """(J (6, nv), W_R_F, W_p_F): the Jacobian of a frame in ``reference`` (see
    :func:`frame_jacobian`) as an expression of the bodies' world poses (W_R_B, W_p_B)."""
    W_R_F, W_p_F, body = frame_in_world(model, poses, frame)
    W_R_B, W_p_B = poses
    J = ca.SX(6, model.nv)
    j = body
    while j >= 0:
        b = bodies[j]
        for k in range(b.nv):
            # spatial twist of the unit joint motion: Ad_{g_W,j} S_j,k
            col = sp.motion_to_parent(W_R_B[j], W_p_B[j], b.S[:, k])
            if reference == "body":
                col = sp.motion_to_child(W_R_F, W_p_F, col)
            elif reference == "world_aligned":
                # velocity of the frame origin: v_O + ω × p_F
                col = ca.vertcat(col[0:3] + sp.cross(col[3:6], W_p_F), col[3:6])
            J[:, b.iv + k] = col
        j = b.parent
    return J, W_R_F, W_p_F


def forward_kinematics(model, frame) -> ca.Function:
    """CasADi Function ``q (nq) → W_H_F (4, 4)``: the pose of a frame in the world (m).

    Args:
        model: the Model; q follows its layout (free base: p, quaternion w x y z — normalised
            inside, as the numeric core does — then joints).
        frame: frame name or index (every body is a frame of its own name); the frame's
            placement in its body is included.

    Returns:
        ``casadi.Function`` named ``forward_kinematics_<frame>`` with input ``q`` and output
        ``W_H_F``; it equals :func:`locodyn.frame_pose`.
    """
    f = model.frame_index(frame)
    q = state_symbol("q", model.nq)
    _, W_R_F, W_p_F, _, _, _ = _frame_in_world(model, q, f)
    H = ca.vertcat(ca.horzcat(W_R_F, W_p_F), ca.DM([[0.0, 0.0, 0.0, 1.0]]))
    return ca.Function(function_name("forward_kinematics", model.frame_names[f]), [q], [H],
                       ["q"], ["W_H_F"])


def frame_jacobian(model, frame, reference: str = "body") -> ca.Function:
    """CasADi Function ``q (nq) → J (6, nv)``: the frame twist (linear m/s, angular rad/s) is J v.

    ``reference`` as in :func:`locodyn.frame_jacobian`: ``"body"`` (twist in the frame's own
    axes at its origin), ``"world"`` (spatial twist in the world frame at the world origin),
    ``"world_aligned"`` (frame-origin velocity and angular velocity in world axes). Columns of
    joints that do not support the frame are structural zeros.
    """
    if reference not in REFERENCES:
        raise ValueError(f"reference: expected one of {sorted(REFERENCES)}, found {reference!r}")
    f = model.frame_index(frame)
    q = state_symbol("q", model.nq)
    bodies = sp.body_data(model, q)
    poses = world_poses(bodies, *local_transforms(bodies, q))
    J, _, _ = jacobian_expr(model, bodies, poses, f, reference)
    return ca.Function(function_name("frame_jacobian", model.frame_names[f], reference), [q], [J],
                       ["q"], ["J"])
