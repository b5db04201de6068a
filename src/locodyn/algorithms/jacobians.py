"""Frame Jacobians: the linear map from the generalized velocity v to a frame's twist."""

import numpy as np
from numba import njit, prange

from locodyn.algorithms._inputs import as_state, batch_size
from locodyn.algorithms.kinematics import local_transforms, world_poses
from locodyn.model.layout import body_parent, joint_nv, joint_v_start, motion_subspace
from locodyn.model.state_table import each_state_kernel_data, state_kernel_data

#: reference → code: "body" (F_v_F, twist in the frame itself), "world" (spatial twist in the
#: world frame, at the world origin), "world_aligned" (velocity of the frame origin and angular
#: velocity, both in world axes).
REFERENCES = {"body": 0, "world": 1, "world_aligned": 2}


@njit(cache=True)
def jacobian_kernel(ints, reals, q, body, B_R_F, B_p_F, reference, J):
    """Write J (6, nv) of a frame placed at (B_R_F, B_p_F) on ``body`` into ``J``.

    Column block of an ancestor joint j: Ad_{g_W,j} S_j in the world ("world"), then
    Ad_{g_W,F}⁻¹ of it in the frame ("body"), or rotated by W_R_F ("world_aligned"). In scalars:
    no array expression, whose shape checks would compile Numba's error-message code (3 s of a
    first call).
    """
    P_R_B, P_p_B = local_transforms(ints, reals, q)
    W_R_B, W_p_B = world_poses(ints, P_R_B, P_p_B)
    # the frame in the world: W_R_F = W_R_B B_R_F, W_p_F = W_p_B + W_R_B B_p_F
    W_R_F = np.empty((3, 3))
    W_p_F = np.empty(3)
    for r in range(3):
        W_p_F[r] = W_p_B[body, r] + (W_R_B[body, r, 0] * B_p_F[0] + W_R_B[body, r, 1] * B_p_F[1]
                                     + W_R_B[body, r, 2] * B_p_F[2])
        for c in range(3):
            W_R_F[r, c] = (W_R_B[body, r, 0] * B_R_F[0, c] + W_R_B[body, r, 1] * B_R_F[1, c]
                           + W_R_B[body, r, 2] * B_R_F[2, c])
    f0, f1, f2 = W_p_F[0], W_p_F[1], W_p_F[2]
    for r in range(6):
        for c in range(J.shape[1]):
            J[r, c] = 0.0
    j = body
    while j >= 0:
        iv = joint_v_start(ints, j)
        R = W_R_B[j]
        p0, p1, p2 = W_p_B[j, 0], W_p_B[j, 1], W_p_B[j, 2]
        for k in range(joint_nv(ints, j)):
            # the unit joint motion S_j,k = (s_v, s_ω) in body j's frame
            sv0, sv1, sv2 = motion_subspace(reals, j, k), motion_subspace(reals, j, 6 + k), motion_subspace(reals, j, 12 + k)
            sw0, sw1, sw2 = motion_subspace(reals, j, 18 + k), motion_subspace(reals, j, 24 + k), motion_subspace(reals, j, 30 + k)
            # spatial twist Ad_{g_W,j} S_j,k = (R s_v + p × R s_ω, R s_ω)
            w0 = R[0, 0] * sw0 + R[0, 1] * sw1 + R[0, 2] * sw2
            w1 = R[1, 0] * sw0 + R[1, 1] * sw1 + R[1, 2] * sw2
            w2 = R[2, 0] * sw0 + R[2, 1] * sw1 + R[2, 2] * sw2
            v0 = R[0, 0] * sv0 + R[0, 1] * sv1 + R[0, 2] * sv2 + (p1 * w2 - p2 * w1)
            v1 = R[1, 0] * sv0 + R[1, 1] * sv1 + R[1, 2] * sv2 + (p2 * w0 - p0 * w2)
            v2 = R[2, 0] * sv0 + R[2, 1] * sv1 + R[2, 2] * sv2 + (p0 * w1 - p1 * w0)
            if reference == 0:
                # in the frame: Ad_{g_W,F}⁻¹ (v, ω) = (W_R_Fᵀ (v − p_F × ω), W_R_Fᵀ ω)
                l0 = v0 - (f1 * w2 - f2 * w1)
                l1 = v1 - (f2 * w0 - f0 * w2)
                l2 = v2 - (f0 * w1 - f1 * w0)
                for r in range(3):
                    J[r, iv + k] = W_R_F[0, r] * l0 + W_R_F[1, r] * l1 + W_R_F[2, r] * l2
                    J[r + 3, iv + k] = W_R_F[0, r] * w0 + W_R_F[1, r] * w1 + W_R_F[2, r] * w2
                continue
            if reference == 2:
                # velocity of the frame origin: v_O + ω × p_F
                v0 += w1 * f2 - w2 * f1
                v1 += w2 * f0 - w0 * f2
                v2 += w0 * f1 - w1 * f0
            J[0, iv + k], J[1, iv + k], J[2, iv + k] = v0, v1, v2
            J[3, iv + k], J[4, iv + k], J[5, iv + k] = w0, w1, w2
        j = body_parent(ints, j)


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
    placement = (int(model.frame_bodies[f]), model.frame_rotations[f], model.frame_translations[f],
                 REFERENCES[reference])
    if model.kernel_segments is not None:
        # Cosserat segments: the kernel on the state table of q (J needs S(q), not its bias), a
        # batch state by state
        if batch_size(q) is None:
            jacobian_kernel(*state_kernel_data(model, q)[:2], q, *placement, J)
        else:
            for k, tables in each_state_kernel_data(model, q):
                jacobian_kernel(*tables[:2], q[k], *placement, J[k])
    elif batch_size(q) is None:
        jacobian_kernel(*model.kernel_data[:2], q, *placement, J)
    else:
        jacobian_batch_kernel(*model.kernel_data[:2], q, *placement, J)
    return J
