"""The Numba kernel that evaluates a bound force program (see :mod:`locodyn.forces.base`).

Op codes (``ops = [K, (code, offset, contact rows, first contact row) × K]``):

=============  ==================================================================================
GRAVITY (1)    :class:`~locodyn.forces.gravity.Gravity`: params = g (3), then (m, c (3)) per body
VISCOUS_DRAG   :class:`~locodyn.forces.drag.ViscousDrag`: params = (c_l, c_a), then c (3) per body
(2)
RESISTIVE_     :class:`~locodyn.forces.resistive.ResistiveForceTheory`: params = (c_t, c_n, K), then
FORCE (3)      (body, p0 (3), t (3), L) per slender segment (body frame)
GROUND (4)     :class:`~locodyn.forces.ground.Ground`: params = the law's header, then per contact
               candidate (body, kind, centre (3), axis (3), radius); one contact row each
QUADRATIC_     :class:`~locodyn.forces.quadratic_drag.QuadraticDrag`: params = (n_seg, n_gauss,
DRAG (5)       nodes, weights), then (body, p (3), e (3), h, c_n, c_t) per segment
LIGHTHILL_     :class:`~locodyn.forces.lighthill.LighthillTail`: params = (body, p (3), t (3), n1 (3),
TAIL (6)       n2 (3), m1, m2): the tail tip, its axes, its added masses per length (body frame)
=============  ==================================================================================

To add a model: give it a code, a kernel ``kernel(params, offset, ..., out)`` that *adds* its
wrenches to ``out`` (and its potential to ``energy[0]``, its contact rows to ``contacts``) in a
module of its own, and one branch below.
"""

from numba import njit

from locodyn.forces.base import HEADER
from locodyn.forces.drag import VISCOUS_DRAG, drag_kernel
from locodyn.forces.gravity import GRAVITY, gravity_kernel
from locodyn.forces.ground import GROUND, ground_kernel
from locodyn.forces.lighthill import LIGHTHILL_TAIL, lighthill_tail_kernel
from locodyn.forces.quadratic_drag import QUADRATIC_DRAG, quadratic_drag_kernel
from locodyn.forces.resistive import RESISTIVE_FORCE, rft_kernel
from locodyn.program_layout import O_ARG1, O_CODE, O_OFFSET, OP_WIDTH


@njit(cache=True)
def evaluate_forces(ops, params, t, W_R_B, W_p_B, B_v_B, out, contacts, energy, state, rate):
    """Write the external wrenches (nb, 6) of the program (ops, params) into ``out``, the
    contact rows into ``contacts`` (ncontacts, CONTACT_WIDTH), the potential energy (J) of
    its conservative parts into ``energy`` (1,) and, for the models with state of their own
    (entries of ``state`` (nz,)), its time derivative into ``rate`` (nz,).

    t (s); W_R_B (nb, 3, 3), W_p_B (nb, 3): body poses in the world (m); B_v_B (nb, 6): body
    twists (linear m/s, angular rad/s) in the body frames. Each wrench (N, N m) is in its body
    frame at the body origin. No allocation: callable at every integrator stage.
    """
    for i in range(out.shape[0]):
        for r in range(6):
            out[i, r] = 0.0
    energy[0] = 0.0
    for k in range(ops[0]):
        b = HEADER + OP_WIDTH * k
        code = ops[b + O_CODE]
        o = ops[b + O_OFFSET]
        if code == GRAVITY:
            gravity_kernel(params, o, W_R_B, W_p_B, out, energy)
        elif code == VISCOUS_DRAG:
            drag_kernel(params, o, B_v_B, out)
        elif code == RESISTIVE_FORCE:
            rft_kernel(params, o, B_v_B, out)
        elif code == GROUND:
            s0 = ops[HEADER + OP_WIDTH * ops[0] + k]
            ground_kernel(params, o, ops[b + O_ARG1], W_R_B, W_p_B, B_v_B, out, contacts, energy, state, rate, s0)
        elif code == QUADRATIC_DRAG:
            quadratic_drag_kernel(params, o, B_v_B, out)
        elif code == LIGHTHILL_TAIL:
            lighthill_tail_kernel(params, o, B_v_B, out)
