"""Forward kinematics: body poses, frame poses, body twists.

Pose convention: ``W_H_B`` (4, 4) is the homogeneous matrix of body B's frame in the world W.
"""

import numpy as np
from numba import njit, prange

from locodyn.algorithms._inputs import as_state, batch_size
from locodyn.algorithms._spatial import motion_to_child
from locodyn.model.joints import FREE, REVOLUTE, joint_transform
from locodyn.model.layout import (
    PLACEMENT_ROTATION_IDENTITY,
    P_R_J,
    P_p_J,
    body_flags,
    body_parent,
    joint_axis,
    joint_axis_row,
    joint_kind,
    joint_nv,
    joint_q_start,
    joint_v_start,
    motion_subspace,
    nbodies,
)
from locodyn.model.state_table import each_state_kernel_data, state_kernel_data


@njit(cache=True)
def local_transforms(ints, reals, q):
    """P_R_B (nb, 3, 3), P_p_B (nb, 3): each body frame in its parent frame (the world for the base).

    Allocating form of :func:`local_transforms_into`.
    """
    nb = nbodies(ints)
    P_R_B = np.empty((nb, 3, 3))
    P_p_B = np.empty((nb, 3))
    local_transforms_into(ints, reals, q, P_R_B, P_p_B)
    return P_R_B, P_p_B


@njit(cache=True)
def local_transforms_into(ints, reals, q, P_R_B, P_p_B):
    """Write P_R_B (nb, 3, 3), P_p_B (nb, 3): each body frame in its parent frame (the world for
    the base).

    g_parent,i = placement_i · g_joint_i(q) (Featherstone's X_J X_T, as poses), in scalars: the
    revolute (Rodrigues) and free (unit quaternion) joints are written out, the others go through
    :func:`joint_transform`; the product with the placement rotation is skipped where that
    rotation is exactly the identity (bit-identical: x·1 + y·0 = x).
    """
    nb = nbodies(ints)
    for i in range(nb):
        jtype = joint_kind(ints, i)
        p0 = p1 = p2 = 0.0
        if jtype == REVOLUTE:
            # R_j = I + sin θ a^ + (1 − cos θ) a^²,  p_j = 0
            theta = q[joint_q_start(ints, i)]
            s = np.sin(theta)
            c1 = 1.0 - np.cos(theta)
            x, y, z = joint_axis(reals, i, 0), joint_axis(reals, i, 1), joint_axis(reals, i, 2)
            r00, r01, r02 = 1.0 - c1 * (y * y + z * z), -s * z + c1 * x * y, s * y + c1 * x * z
            r10, r11, r12 = s * z + c1 * x * y, 1.0 - c1 * (x * x + z * z), -s * x + c1 * y * z
            r20, r21, r22 = -s * y + c1 * x * z, s * x + c1 * y * z, 1.0 - c1 * (x * x + y * y)
        elif jtype == FREE:
            # R_j of the unit quaternion (w, x, y, z) = q[iq+3:iq+7] (normalised here), p_j = q[iq:iq+3]
            iq = joint_q_start(ints, i)
            p0, p1, p2 = q[iq], q[iq + 1], q[iq + 2]
            w, x, y, z = q[iq + 3], q[iq + 4], q[iq + 5], q[iq + 6]
            n2 = 2.0 / (w * w + x * x + y * y + z * z)
            r00, r01, r02 = 1.0 - n2 * (y * y + z * z), n2 * (x * y - w * z), n2 * (x * z + w * y)
            r10, r11, r12 = n2 * (x * y + w * z), 1.0 - n2 * (x * x + z * z), n2 * (y * z - w * x)
            r20, r21, r22 = n2 * (x * z - w * y), n2 * (y * z + w * x), 1.0 - n2 * (x * x + y * y)
        else:
            R_j = P_R_B[i]
            p_j = P_p_B[i]
            joint_transform(jtype, joint_axis_row(reals, i), q, joint_q_start(ints, i), R_j, p_j)
            r00, r01, r02 = R_j[0, 0], R_j[0, 1], R_j[0, 2]
            r10, r11, r12 = R_j[1, 0], R_j[1, 1], R_j[1, 2]
            r20, r21, r22 = R_j[2, 0], R_j[2, 1], R_j[2, 2]
            p0, p1, p2 = p_j[0], p_j[1], p_j[2]
        if body_flags(ints, i) & PLACEMENT_ROTATION_IDENTITY:
            P_R_B[i, 0, 0], P_R_B[i, 0, 1], P_R_B[i, 0, 2] = r00, r01, r02
            P_R_B[i, 1, 0], P_R_B[i, 1, 1], P_R_B[i, 1, 2] = r10, r11, r12
            P_R_B[i, 2, 0], P_R_B[i, 2, 1], P_R_B[i, 2, 2] = r20, r21, r22
            P_p_B[i, 0] = P_p_J(reals, i, 0) + p0
            P_p_B[i, 1] = P_p_J(reals, i, 1) + p1
            P_p_B[i, 2] = P_p_J(reals, i, 2) + p2
            continue
        # R = R_place R_j,  p = p_place + R_place p_j
        for r in range(3):
            a0 = P_R_J(reals, i, 3 * r)
            a1 = P_R_J(reals, i, 3 * r + 1)
            a2 = P_R_J(reals, i, 3 * r + 2)
            P_R_B[i, r, 0] = a0 * r00 + a1 * r10 + a2 * r20
            P_R_B[i, r, 1] = a0 * r01 + a1 * r11 + a2 * r21
            P_R_B[i, r, 2] = a0 * r02 + a1 * r12 + a2 * r22
            P_p_B[i, r] = P_p_J(reals, i, r) + a0 * p0 + a1 * p1 + a2 * p2


@njit(cache=True)
def world_poses(ints, P_R_B, P_p_B):
    """W_R_B (nb, 3, 3), W_p_B (nb, 3) from the local transforms: g_W,i = g_W,parent · g_parent,i."""
    nb = nbodies(ints)
    W_R_B = np.empty((nb, 3, 3))
    W_p_B = np.empty((nb, 3))
    compose_poses_into(ints, P_R_B, P_p_B, False, W_R_B, W_p_B)
    return W_R_B, W_p_B


@njit(cache=True)
def compose_poses_into(ints, P_R_B, P_p_B, base_at_identity, R_out, p_out):
    """Write R_out (nb, 3, 3), p_out (nb, 3): the body poses composed along the tree,
    g_i = g_parent · g_parent,i, from the root's own pose (the world frame) or, with
    ``base_at_identity``, from the identity (every pose then in the base frame, B0)."""
    nb = nbodies(ints)
    for i in range(nb):
        par = body_parent(ints, i)
        if par < 0:
            for r in range(3):
                for c in range(3):
                    R_out[i, r, c] = (1.0 if r == c else 0.0) if base_at_identity else P_R_B[i, r, c]
                p_out[i, r] = 0.0 if base_at_identity else P_p_B[i, r]
            continue
        for r in range(3):
            a0, a1, a2 = R_out[par, r, 0], R_out[par, r, 1], R_out[par, r, 2]
            for c in range(3):
                R_out[i, r, c] = a0 * P_R_B[i, 0, c] + a1 * P_R_B[i, 1, c] + a2 * P_R_B[i, 2, c]
            p_out[i, r] = p_out[par, r] + a0 * P_p_B[i, 0] + a1 * P_p_B[i, 1] + a2 * P_p_B[i, 2]


#: :func:`local_transforms_into` and :func:`compose_poses_into` inlined where they are called
#: (Numba IR inlining; never called on their own, so not cached): a call between compiled
#: functions costs about 12 ns per array argument here, 5 % of a 14-DoF CRBA. The CRBA and the
#: RNEA use them; in the articulated kernel (inlined into three callers) the extra compile time
#: outweighs a 2 % gain.
local_transforms_inline = njit(inline="always")(local_transforms_into.py_func)
compose_poses_inline = njit(inline="always")(compose_poses_into.py_func)


@njit(cache=True, inline="always")
def joint_motion(ints, reals, i, qd, out):
    """out = S_i q̇_i (6,): the joint twist of body i in its body frame, for the rates ``qd`` (nv,)."""
    iv = joint_v_start(ints, i)
    if joint_kind(ints, i) == REVOLUTE:
        # S = (0, a): a pure rotation about the axis
        w = qd[iv]
        out[0] = out[1] = out[2] = 0.0
        out[3] = joint_axis(reals, i, 0) * w
        out[4] = joint_axis(reals, i, 1) * w
        out[5] = joint_axis(reals, i, 2) * w
    else:
        nvi = joint_nv(ints, i)
        for r in range(6):
            s = 0.0
            for k in range(nvi):
                s += motion_subspace(reals, i, 6 * r + k) * qd[iv + k]
            out[r] = s


@njit(cache=True, inline="always")
def joint_force(ints, reals, i, f, out):
    """out[iv:iv+nv_i] = S_iᵀ f: the generalized force of a body-frame wrench f (6,) on joint i."""
    iv = joint_v_start(ints, i)
    if joint_kind(ints, i) == REVOLUTE:
        out[iv] = joint_axis(reals, i, 0) * f[3] + joint_axis(reals, i, 1) * f[4] + joint_axis(reals, i, 2) * f[5]
    else:
        for k in range(joint_nv(ints, i)):
            s = 0.0
            for r in range(6):
                s += motion_subspace(reals, i, 6 * r + k) * f[r]
            out[iv + k] = s


@njit(cache=True)
def body_twists(ints, reals, P_R_B, P_p_B, v):
    """B_v_B (nb, 6): each body's twist (linear, angular) in its own frame.

    Allocating form of :func:`body_twists_into`.
    """
    nu = np.empty((nbodies(ints), 6))
    body_twists_into(ints, reals, P_R_B, P_p_B, v, nu)
    return nu


@njit(cache=True)
def body_twists_into(ints, reals, P_R_B, P_p_B, v, nu):
    """Write nu = B_v_B (nb, 6): each body's twist (linear, angular) in its own frame.

    ν_i = Ad_{g_parent,i}⁻¹ ν_parent + S_i q̇_i (Featherstone RNEA forward pass, eq. 5.7).
    """
    nb = nbodies(ints)
    for i in range(nb):
        par = body_parent(ints, i)
        if par >= 0:
            motion_to_child(P_R_B[i], P_p_B[i], nu[par], nu[i])
        else:
            for r in range(6):
                nu[i, r] = 0.0
        # + S_i q̇_i
        iv = joint_v_start(ints, i)
        if joint_kind(ints, i) == REVOLUTE:
            for r in range(3):
                nu[i, 3 + r] += joint_axis(reals, i, r) * v[iv]
        else:
            for r in range(6):
                for k in range(joint_nv(ints, i)):
                    nu[i, r] += motion_subspace(reals, i, 6 * r + k) * v[iv + k]


@njit(cache=True)
def _fk(ints, reals, q, W_H_B):
    P_R_B, P_p_B = local_transforms(ints, reals, q)
    W_R_B, W_p_B = world_poses(ints, P_R_B, P_p_B)
    for i in range(nbodies(ints)):
        for r in range(3):
            for c in range(3):
                W_H_B[i, r, c] = W_R_B[i, r, c]
            W_H_B[i, r, 3] = W_p_B[i, r]
            W_H_B[i, 3, r] = 0.0
        W_H_B[i, 3, 3] = 1.0


@njit(cache=True, parallel=True)
def _fk_batch(ints, reals, q, W_H_B):
    for k in prange(q.shape[0]):
        _fk(ints, reals, q[k], W_H_B[k])


def forward_kinematics(model, q) -> np.ndarray:
    """World poses of every body.

    Args:
        model: the Model.
        q: configuration (nq,) or a batch (batch, nq).

    Returns:
        W_H_B: (nb, 4, 4) homogeneous matrices of the body frames in the world (m), or
        (batch, nb, 4, 4).
    """
    q = as_state(model, "q", q, model.nq)
    W_H_B = np.empty(q.shape[:-1] + (model.nbodies, 4, 4))
    if model.kernel_segments is not None:
        # Cosserat segments: the kernel on the state table of q (locodyn.model.state_table), a
        # batch state by state
        if batch_size(q) is None:
            _fk(*state_kernel_data(model, q)[:2], q, W_H_B)
        else:
            for k, tables in each_state_kernel_data(model, q):
                _fk(*tables[:2], q[k], W_H_B[k])
    elif batch_size(q) is None:
        _fk(*model.kernel_data[:2], q, W_H_B)
    else:
        _fk_batch(*model.kernel_data[:2], q, W_H_B)
    return W_H_B


def frame_pose(model, q, frame) -> np.ndarray:
    """W_H_F (4, 4): pose of the named frame (or frame index) in the world; (batch, 4, 4)
    for a batch of configurations q (batch, nq)."""
    f = model.frame_index(frame)
    W_H_B = forward_kinematics(model, q)[..., model.frame_bodies[f], :, :]
    B_H_F = np.eye(4)
    B_H_F[:3, :3] = model.frame_rotations[f]
    B_H_F[:3, 3] = model.frame_translations[f]
    return W_H_B @ B_H_F
