"""The stages of the simulator's step, one by one on a :class:`~locodyn.engine.Data`.

Each function runs the compiled stage function of :mod:`locodyn.sim.stage` that the rollout
runs at every integrator stage, on the Data's arrays: the same code, called from Python.
"""

from __future__ import annotations

from locodyn.forces.evaluate import evaluate_forces
from locodyn.sim.stage import articulated_stage, body_state, kinematics_stage


def _one_state(model, data, who):
    if data.check(model, who) is not None:
        raise ValueError(f"{who}: takes a one-state Data (Data(model)), found a batched one")


def kinematics(model, data) -> None:
    """The kinematics of (data.q, data.v), computed once and shared by the stages after it:
    the joints' local transforms data.P_R_B (nb, 3, 3), data.P_p_B (nb, 3); the body poses in
    the world data.W_R_B, data.W_p_B (m); the body twists data.B_v_B (nb, 6) in the body frames
    (ν_i = Ad_{g_λ,i}⁻¹ ν_λ + S_i q̇_i); for a model with Cosserat segments, first the state
    table of (q, v) (their g_joint(q), S(q) and Ṡ q̇, read by :func:`articulated`)."""
    _one_state(model, data, "kinematics")
    kinematics_stage(data.system, data.work)
    body_state(data.system, data.work)


def forces(model, data, t: float = 0.0) -> None:
    """The force models the Data was made with, at time t (s), from the kinematics in the Data
    (call :func:`kinematics` first) and their state data.force_state: data.fext (nb, 6) the
    external wrenches in the body frames at the body origins (N, N m), data.contacts the contact
    rows, data.energy (1,) their potential energy (J), data.force_state_rate its derivative."""
    _one_state(model, data, "forces")
    sys, w = data.system, data.work
    evaluate_forces(sys.force_ops, sys.force_params, float(t), w.W_R_B, w.W_p_B, w.B_v_B, w.fext, w.contacts,
                    w.energy, w.z, w.dz)


def articulated(model, data, use_fext: bool = True) -> None:
    """Hybrid dynamics from the Data's kinematics (call :func:`kinematics` first) and velocity
    data.v: the joints the Data was made with as ``imposed`` take data.qdd_in, the others (the
    base among them) data.tau_in; with ``use_fext``, data.fext acts on the bodies. Writes v̇ into
    data.qdd (nv,), the generalized forces into data.tau (nv,) (computed on the imposed joints,
    copied on the passive ones), and each joint's wrench into data.wrenches (nb, 6).

    Raises:
        SingularModelError: the passive part is singular at the state (a joint or the base
            meets no inertia along its motion); the message names the joint.
    """
    _one_state(model, data, "articulated")
    try:
        articulated_stage(data.system, data.work, bool(use_fext))
    except (ZeroDivisionError, SystemError) as err:
        from locodyn.algorithms.singular import is_division_by_zero, singular_error

        if not is_division_by_zero(err):
            raise
        raise singular_error(model, "articulated", data.q.copy(), data.system.imposed) from None
