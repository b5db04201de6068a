"""The constraints of a model as flat arrays for the simulator's compiled constraint stage.

Every row of J_c(q) v = 0 (:func:`locodyn.constraint_jacobian`, same rows in the same order) is
one of three kinds, each with its dual force — the generalized force J_kᵀ of a unit multiplier,
applied by the stage as body wrenches (or joint torques), so that λ_k J_k v is its power:

=========  =====================================================================================
LINEAR     d · (v_A(s_A) − v_B(s_B)): the world velocity of point s_A of body A (minus that of
           s_B of body B, or nothing) along the unit direction d — fixed in body A's frame
           (``FRAME_BODY``: wheels, rings) or in the world (``FRAME_WORLD``: anchors, loop points);
           dual: the force d at s_A on A and −d at s_B on B
ANGULAR    d · (ω_A − ω_B), d fixed in body A's frame (a loop's align rows); dual: the torque d
           on A, −d on B
COUPLING   q̇_j − ratio q̇_m; dual: the generalized force +1 on joint j and −ratio on joint m
ROLLING    d · v_C of a rolling wheel (body A, spinning on its own joint): v_C = v_A(s_A) + ρ t × ω_A
           the velocity of the wheel's material point at the contact C = centre − ρ t, with
           e = R_A axle, t ∝ n − (n·e) e, f ∝ e × n, ℓ = n × f and d = ℓ (``FRAME_BODY`` slot 0:
           the lateral row) or f (1: the rolling row); s_A the centre, the axle in d's slot, the
           world normal n in s_B's, ρ in target's; dual: the force d at C
=========  =====================================================================================

``ints`` (m, N_CINTS) = (kind, frame, body A, body B (−1: none; for a coupling the bodies of
joints j and m), v index of j, v index of m, q index of j, q index of m, holonomic); ``reals`` (m, N_CREALS) = (s_A (3), s_B (3), d (3),
target, ratio, offset). A holonomic row has the position residual φ whose rate it is (for
Baumgarte stabilisation): d · (p_A − p_B) − target for the world-frame LINEAR rows of loops and
of anchors with a ``world`` position, q_j − ratio q_m − offset for couplings.
"""

from __future__ import annotations

import numpy as np

from locodyn.constraints.descriptions import bind

#: row kinds and direction frames
LINEAR, ANGULAR, COUPLING, ROLLING = 0, 1, 2, 3
#: a ROLLING row's slot in the frame column: the lateral (ℓ) or the rolling (f) row
ROLLING_LATERAL, ROLLING_FORWARD = 0, 1
FRAME_BODY, FRAME_WORLD = 0, 1
#: columns of ``ints`` and ``reals``
K_KIND, K_FRAME, K_A, K_B, K_IVJ, K_IVM, K_IQJ, K_IQM, K_HOLO = range(9)
N_CINTS = 9
C_SA, C_SB, C_D, C_TARGET, C_RATIO, C_OFFSET = 0, 3, 6, 9, 10, 11
N_CREALS = 12


def constraint_program(model, constraints) -> tuple[np.ndarray, np.ndarray]:
    """(ints (m, N_CINTS) int64, reals (m, N_CREALS) float64) of ``constraints`` on ``model``
    (module docstring), the rows of :func:`locodyn.constraint_jacobian` in its order.

    """
    ints, reals = [], []

    def row(kind, frame, a, b, sa=(0, 0, 0), sb=(0, 0, 0), d=(0, 0, 0), holonomic=0, target=0.0, joints=(-1,) * 4,
            ratio=0.0, offset=0.0):
        ints.append([kind, frame, a, b, *joints, holonomic])
        reals.append([*sa, *sb, *d, target, ratio, offset])

    for bc in bind(model, constraints):
        c, d = bc.constraint, bc.data
        if bc.kind == "rolling":
            for slot in (ROLLING_LATERAL, ROLLING_FORWARD):
                row(ROLLING, slot, bc.bodies[0], -1, sa=d["point"], sb=d["normal"], d=d["axle"], target=d["radius"])
        elif bc.kind in ("wheel", "ring"):
            for e in d["E"]:
                row(LINEAR, FRAME_BODY, bc.bodies[0], -1, sa=d["point"], d=e)
        elif bc.kind == "anchor":
            world = d["world"]
            for e in d["D"]:
                row(LINEAR, FRAME_WORLD, bc.bodies[0], -1, sa=d["point"], d=e, holonomic=int(world is not None),
                    target=0.0 if world is None else float(np.dot(e, world)))
        elif bc.kind == "loop":
            ia, ib = bc.bodies
            for e in np.eye(3):
                row(LINEAR, FRAME_WORLD, ia, ib, sa=d["point_a"], sb=d["point_b"], d=e, holonomic=1)
            if bc.rows == 5:
                for e in d["E"]:
                    row(ANGULAR, FRAME_BODY, ia, ib, d=e)
        else:
            jv, mv = model.joint_v_index(c.joint), model.joint_v_index(c.master)
            jq, mq = model.joint_q_index(c.joint), model.joint_q_index(c.master)
            ja, ma = (list(model.joint_names).index(n) + 1 for n in (c.joint, c.master))
            row(COUPLING, FRAME_WORLD, ja, ma, holonomic=1, joints=(jv, mv, jq, mq), ratio=c.ratio, offset=c.offset)
    return (np.array(ints, dtype=np.int64).reshape(-1, N_CINTS),
            np.array(reals, dtype=np.float64).reshape(-1, N_CREALS))
