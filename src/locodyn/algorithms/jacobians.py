"""Frame Jacobians: the linear map from the generalized velocity v to a frame's twist."""

import numpy as np
from numba import njit, prange

from locodyn.algorithms._inputs import as_state, batch_size
from locodyn.algorithms.kinematics import local_transforms, world_poses
from locodyn.lie import se3, so3
from locodyn.model.model import I_IV, I_NV, I_PARENT, R_S

#: reference → code: "body" (F_v_F, twist in the frame itself), "world" (spatial twist in the
#: world frame, at the world origin), "world_aligned" (velocity of the frame origin and angular
#: velocity, both in world axes).
REFERENCES = {"body": 0, "world": 1, "world_aligned": 2}


@njit(cache=True)
def jacobian_kernel(ints, reals, q, body, B_R_F, B_p_F, reference, J):
    """Write J (6, nv) of a frame placed at (B_R_F, B_p_F) on ``body`` into ``J``.

    Column block of an ancestor joint j: Ad_{g_W,j} S_j in the world ("world"), then
    Ad_{g_W,F}⁻¹ of it in the frame ("body"), or rotated by W_R_F ("world_aligned").
    """
    P_R_B, P_p_B = local_transforms(ints, reals, q)
    W_R_B, W_p_B = world_poses(ints, P_R_B, P_p_B)
    W_R_F = W_R_B[body] @ B_R_F
    W_p_F = W_p_B[body] + W_R_B[body] @ B_p_F
    J[:, :] = 0.0
    j = body
    while j >= 0:
        iv = ints[j, I_IV]
        S = reals[j, R_S : R_S + 36].reshape(6, 6)
        for k in range(ints[j, I_NV]):
            # spatial twist of the unit joint motion: Ad_{g_W,j} S_j,k
            col = se3.motion_to_parent(W_R_B[j], W_p_B[j], S[:, k].copy())
            if reference == 0:
                col = se3.motion_to_child(W_R_F, W_p_F, col)
            elif reference == 2:
                # velocity of the frame origin: v_O + ω × p_F
                lin = col[:3] + so3.cross(col[3:], W_p_F)
                col[:3] = lin
            J[:, iv + k] = col
        j = ints[j, I_PARENT]


@njit(cache=True, parallel=True)
def jacobian_batch_kernel(ints, reals, q, body, B_R_F, B_p_F, reference, J):
    for k in prange(q.shape[0]):
        jacobian_kernel(ints, reals, q[k], body, B_R_F, B_p_F, reference, J[k])


def frame_jacobian(model, q, frame, reference: str = "body") -> np.ndarray:
    """Jacobian J (6, nv) of a frame: its twist (linear m/s, angular rad/s) is J v.

    Args:
        model: the Model.
        q: configuration (nq,) or a batch (batch, nq).
        frame: frame name or index (every body is a frame of its own name).
        reference: ``"body"`` — the twist in the frame's own axes at its origin (left
            trivialisation, Pinocchio's LOCAL); ``"world"`` — the spatial twist in the world frame,
            at the world origin (right trivialisation, Pinocchio's WORLD); ``"world_aligned"`` — the
            velocity of the frame origin and the angular velocity in world axes (Pinocchio's
            LOCAL_WORLD_ALIGNED).

    Returns:
        J (6, nv), or (batch, 6, nv).
    """
    if reference not in REFERENCES:
        raise ValueError(f"reference: expected one of {sorted(REFERENCES)}, found {reference!r}")
    q = as_state(model, "q", q, model.nq)
    f = model.frame_index(frame)
    J = np.empty(q.shape[:-1] + (6, model.nv))
    args = (*model.kernel_data[:2], q, int(model.frame_bodies[f]), model.frame_rotations[f],
            model.frame_translations[f], REFERENCES[reference], J)
    if batch_size(q) is None:
        jacobian_kernel(*args)
    else:
        jacobian_batch_kernel(*args)
    return J
