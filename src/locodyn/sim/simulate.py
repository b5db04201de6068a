"""``simulate``: argument checks, the packing of the problem into flat arrays, and the choice
between the compiled rollout and the Python slow path."""

from __future__ import annotations

import math

import numpy as np

from locodyn.algorithms.kinematics import local_transforms_into
from locodyn.algorithms.singular import is_division_by_zero, singular_error
from locodyn.constraints.program import N_CINTS, N_CREALS
from locodyn.forces.base import CONTACT_WIDTH, ForceModel, as_nonnegative, as_positive
from locodyn.forces.bound import BoundForces, bind_forces
from locodyn.forces.evaluate import evaluate_forces
from locodyn.gaits.program import Gait, as_gait, evaluate_program
from locodyn.model.joints import KINDS, chart_joints, joint_rate_slots, rate_coordinates
from locodyn.model.model import Model
from locodyn import _warmup
from locodyn.sim.integrators import (
    INTEGRATORS,
    MAX_ATTEMPTS,
    MIN_STEP_FRACTION,
    base_exp,
    combine,
    base_dexp_inverse,
    next_step,
    stage_point,
    tableau,
)
from locodyn.sim.rollout import OK, STEP_UNDERFLOW, rollout_kernel, rollout_python
from locodyn.sim.stage import NZ, Z_EXTERNAL, Z_JOINTS, System, make_work, record
from locodyn.sim.trajectory import Contacts, Trajectory

#: how far the starting state may be from the constraints (J_c v in m/s or rad/s, φ(q) in m or rad)
CONSTRAINT_START_TOL = 1e-8
#: relative tolerance on |quaternion| = 1 in q0 (it is then normalised exactly)
QUAT_NORM_TOL = 1e-6
#: default tolerances of the adaptive integrator
DEFAULT_RTOL, DEFAULT_ATOL = 1e-8, 1e-10


def simulate(model, q0, v0, *, duration, dt, gait=None, imposed=None, tau=None, stiffness=0.0, damping=0.0,
             rest=0.0, forces=(), constraints=None, stabilization=0.0, projection=True, integrator="rk4",
             rtol=None, atol=None) -> Trajectory:
    """Simulate a mobile multibody system with imposed (gait-driven) and passive joints.

    Args:
        model: the Model (free, planar or fixed base); each body's inertia is I_rigid + I_added
            (:meth:`~locodyn.Model.with_added_inertia`: a symmetric 6×6 in the body frame,
            (linear, angular) order, kg, kg m, kg m²), the added mass without weight. A Cosserat
            segment joint's k strains are Euclidean coordinates (springs and dampers act on each;
            a gait drives a one-strain segment).
        q0: (nq,) initial configuration (free base [p, quaternion (w, x, y, z), joints]; a
            spherical joint's unit quaternion (w, x, y, z), normalised here).
        v0: (nv,) initial velocity (base twist η in the base frame, joint rates; a spherical
            joint's ω (3,) in its body frame). Spherical joints are stepped in a chart on SO(3)
            (:mod:`locodyn.sim.integrators`); they are passive (a gait naming one is refused).
        duration: simulated time (s) > 0; dt: output spacing (s) > 0 — and the step of the
            fixed-step integrators. Outputs at t = 0, dt, 2 dt, …, the last one at ``duration``.
        gait: None (every joint passive: forward dynamics) or a :class:`~locodyn.gaits.Gait` (a
            Python callable ``f(t) -> (r, ṙ, r̈)`` works too, with ``imposed``, on the slow path).
            The imposed joints follow it exactly at every stage and output time; their entries
            of q0 and v0 are overwritten by it.
        imposed: names of the joints the gait drives, in the order of its outputs; default the
            gait's ``joint_names``, else the first ``gait.n`` joints in model order.
        tau: torques added on the passive joints: None, an (nj,) array over the joint rates
            (constant; N m or N; a spherical joint's three entries the body-frame torque on its
            body), or a callable ``tau(t, q, v) -> (nj,)`` (slow path). Entries of imposed joints
            are ignored.
        stiffness: k of the spring–damper law τ = −k (r − r₀) − c ṙ of the passive joints, in
            N m/rad (N/m). Each of stiffness, damping and rest is a scalar, an (nj,) array (joint
            order) or a dict {joint name: value}, ignored on imposed joints. A spring needs a
            coordinate of Rⁿ: stiffness and rest must be 0 on a spherical joint (refused else).
        damping: c of that law, in N m s/rad (N s/m); on a spherical joint τ = −c ω.
        rest: r₀ of that law, in rad (m).
        forces: external wrench models — a :class:`~locodyn.forces.ForceModel` (compiled), a
            BoundForces, or a callable ``f(t, W_H_B (nb, 4, 4), B_v_B (nb, 6)) -> (nb, 6)`` of
            body-frame wrenches at the body origins (slow path); one or a sequence. The model's
            own gravity is always applied: do not add ``Gravity`` to a model that has gravity.
        constraints: ideal constraints (:mod:`locodyn.constraints`: ``Wheel`` (rolling or not),
            ``Ring``, ``Anchor``, ``Loop``, ``Coupling``; one or a sequence) enforced by their
            multipliers at every stage (J_c v̇ + J̇_c v = 0, :mod:`locodyn.constraints.stage`);
            the state (q0, v0, after the gait's entries) must satisfy them to
            CONSTRAINT_START_TOL (``locodyn.constraints.project`` makes it so). Their forces do
            no work on the constrained motion; they are counted with the external wrenches, and
            the multipliers are recorded (``Trajectory.multipliers``), and each constraint's force
            from them (``Trajectory.constraint_forces``: per wheel, ring, anchor and loop).
        stabilization: Baumgarte's rate α ≥ 0 (1/s) pulling the drift of the holonomic rows back,
            J_c v̇ + J̇_c v = −2α J_c v − α² φ(q); 0 (default): none.
        projection: with constraints, move the state back onto them after every step (default
            True; :mod:`locodyn.sim.projection`: φ(q) to 1e-13 on the holonomic rows by
            Gauss–Newton, then J_c v = 0, moving only the base and the passive joints); False
            leaves the drift to the integrator (and to ``stabilization``).
        integrator: "rk4" (Runge–Kutta–Munthe-Kaas, order 4), "euler" (explicit Euler on the
            group, order 1) or "adaptive" (RKMK Dormand–Prince 5(4) with error control on the
            flat coordinates (Θ, r, v) of the integrated components, its steps clipped to land on
            every output time).
        rtol: relative tolerance of "adaptive" (default 1e-8); not for the others.
        atol: absolute tolerance of "adaptive" (default 1e-10); not for the others.

    Returns:
        a :class:`Trajectory`. With only compiled parts (program gait, ForceModels, constant τ)
        the whole rollout is one Numba kernel; Python callables run the same loop in Python.
    """
    if not isinstance(model, Model):
        raise TypeError(f"model: expected a locodyn Model, found {type(model).__name__}")
    q0 = _initial_q(model, q0)
    v0 = _vector(model, "v0", v0, model.nv)
    times = _times(duration, dt)
    if integrator not in INTEGRATORS:
        raise ValueError(f"integrator must be one of {list(INTEGRATORS)}, found {integrator!r}")
    adaptive = integrator == "adaptive"
    if not adaptive and (rtol is not None or atol is not None):
        raise ValueError(f"rtol and atol apply to integrator='adaptive' only, not {integrator!r}")
    rtol = as_positive("rtol", DEFAULT_RTOL if rtol is None else rtol)
    atol = as_positive("atol", DEFAULT_ATOL if atol is None else atol)
    gait, names = _gait(model, gait, imposed)
    nj = model.nv - model.nv_base
    slots = joint_rate_slots(model)
    # per joint rate (one per one-dof joint, three per spherical joint)
    is_imposed = np.zeros(nj, dtype=np.bool_)
    for name in names:
        is_imposed[slots[name].start:slots[name].stop] = True
    passive = ~is_imposed
    k = _per_joint(model, "stiffness", stiffness, is_imposed) * passive
    c = _per_joint(model, "damping", damping, is_imposed) * passive
    r0 = _per_joint(model, "rest", rest, is_imposed) * passive
    _no_spring_on_charts(model, slots, k, r0, rest)
    tau_fn, tau0 = None, np.zeros(nj)
    if callable(tau):
        tau_fn = tau
    elif tau is not None:
        tau0 = _vector(model, "tau", tau, nj) * passive
    compiled, python_forces = _forces(model, forces)
    con_ints, con_reals, labels = _constraints(model, constraints, q0, v0, gait, names, times[0])
    alpha = as_nonnegative("stabilization", stabilization)
    if not isinstance(projection, (bool, np.bool_)):
        raise ValueError(f"projection must be True or False, found {projection!r}")
    sys = _system(model, gait, names, is_imposed, compiled, k, r0, c, tau0, con_ints, con_reals, alpha, projection)
    tab = tableau(integrator)
    nb, nc = model.nbodies, compiled.ncontacts
    out = output_arrays(model, times.shape[0], nc, compiled.nstate, len(labels))
    stats = np.zeros(4, dtype=np.int64)
    w = make_work(model.nq, model.nv, nb, 0 if gait is None else gait.n, nc, model.kernel_added is not None,
                  compiled.nstate, len(labels))
    h0 = times[1] - times[0]
    slow = tau_fn is not None or python_forces or (gait is not None and not gait.compiled)
    # None: the rollout compiles without the constraint stage
    rows = sys.con_ints if labels else None
    try:
        if slow:
            status = rollout_python(sys, tab, adaptive, rtol, atol, h0, times, q0, v0, w, out, stats, gait=gait,
                                    tau=tau_fn, forces=python_forces, compiled_forces_on=sys.force_ops[0] > 0,
                                    constraints=rows)
        else:
            A, b, cc, e, order = tab
            program = sys.force_ops if compiled.models else None
            _warmup.prepare_rollout(sys, w, model.kernel_added is not None,
                                    rollout_pieces(sys, w, q0, v0, times, out, tab, program is not None))
            # None: the rollout compiles without the spherical joints' charts
            charts = sys.charts if sys.charts.shape[0] else None
            status = rollout_kernel(sys, A, b, cc, e, order, adaptive, rtol, atol, h0, times, q0, v0, w, *out,
                                    stats, program, rows, charts)
    except (ZeroDivisionError, SystemError) as err:
        # the articulated pass met a joint without inertia: name it (at q0; a Python callable's
        # own error, with no singular joint at q0, goes on as it was)
        singular = singular_error(model, "simulate", q0, _body_mask(model, is_imposed), fallback=not slow,
                                  state="q0") if is_division_by_zero(err) else None
        if singular is None:
            raise
        raise singular from None
    if status != OK:
        k = int(stats[3])
        where = (f"simulate: integrator='adaptive' (rtol = {rtol:g}, atol = {atol:g}) failed between the outputs "
                 f"t = {times[k]:g} s and t = {times[k + 1]:g} s: ")
        if status == STEP_UNDERFLOW:
            raise RuntimeError(where + f"its step size fell below the floor of {MIN_STEP_FRACTION:g} x duration = "
                               f"{MIN_STEP_FRACTION * (times[-1] - times[0]):g} s. The dynamics is discontinuous, "
                               f"too stiff or non-finite there (a jump in a gait, torque or force law?); smooth "
                               f"the inputs or loosen rtol/atol")
        raise RuntimeError(where + f"it made more than {MAX_ATTEMPTS} step attempts in that output interval. The "
                           f"dynamics is too stiff for these tolerances (large stiffness or damping?); loosen "
                           f"rtol/atol, or use integrator='rk4' with a small enough dt")
    Q = out[0]
    if not np.all(np.isfinite(Q)) or not np.all(np.isfinite(out[1])):
        bad = int(np.flatnonzero(~np.isfinite(Q).all(axis=1) | ~np.isfinite(out[1]).all(axis=1))[0])
        raise RuntimeError(f"simulate: the state (q, v) became non-finite at the output t = {times[bad]:g} s, "
                           f"after the last finite one at t = {times[bad - 1]:g} s (integrator {integrator!r}, "
                           f"dt = {dt:g} s): the integration diverged, its step too large for the dynamics "
                           f"(stiff springs or dampers, large forces?); try a smaller dt or integrator='adaptive'")
    work, power = out[7], out[8]
    contacts = Contacts.from_table(_contact_names(model, compiled), out[10]) if nc else None
    return Trajectory(times, Q, out[1], out[2], out[3], out[4], out[5], out[6], tuple(model.joint_names),
                      tuple(names), model.name, model.base, integrator,
                      {"steps": int(stats[0]), "rejected": int(stats[1]), "evaluations": int(stats[2])},
                      joint_work=work[:, Z_JOINTS], external_work=work[:, Z_EXTERNAL],
                      joint_power=power[:, Z_JOINTS], external_power=power[:, Z_EXTERNAL],
                      external_potential=out[9], contacts=contacts,
                      force_state=out[11] if compiled.nstate else None,
                      multipliers=out[12] if labels else None, constraint_rows=tuple(labels),
                      _constraint_source=(model, constraints) if labels else None,
                      spherical_joints=_spherical_names(model))


def _contact_names(model, bound):
    """``<force model index>:<contact name>`` per contact row of the bound program."""
    touching = [m for m in bound.models if hasattr(m, "contact_names")]
    names = []
    for k, m in enumerate(touching):
        names.extend(f"{k}:{n}" if len(touching) > 1 else n for n in m.contact_names(model))
    return tuple(names)


def output_arrays(model, N, ncontacts=0, nstate=0, nrows=0) -> tuple:
    """The arrays the rollout's record fills at N output times (:func:`~locodyn.sim.stage.record`):
    Q (N, nq), V (N, nv), BASE_ACC (N, nv_base), TAU (N, nj), WRENCHES (N, nb, 6), KE, PE (N,),
    WORK, POWER (N, NZ), EXT_PE (N,), CONTACTS (N, ncontacts, CONTACT_WIDTH), FSTATE (N, nstate),
    MULT (N, nrows)."""
    nb, nvb, nj = model.nbodies, model.nv_base, model.nv - model.nv_base
    return (np.empty((N, model.nq)), np.empty((N, model.nv)), np.empty((N, nvb)), np.empty((N, nj)),
            np.empty((N, nb, 6)), np.empty(N), np.empty(N), np.empty((N, NZ)), np.empty((N, NZ)), np.empty(N),
            np.empty((N, ncontacts, CONTACT_WIDTH)), np.empty((N, nstate)), np.empty((N, nrows)))


def rollout_pieces(sys, w, q0, v0, times, out, tab, with_forces):
    """(name, call) pairs that compile the rollout's separately compiled callees other than the
    articulated solve (the force program ``with_forces``, the group step, the gait program, the
    kinematics, the record, the integrator's helpers), for :func:`locodyn._warmup.prepare_rollout`
    (which shares them with its worker by name); each writes only into the Work, scratch arrays
    and the first output row, which the rollout then overwrites. The stage's sub-stages are
    inlined into it, so these are the kernels they call."""
    nY = sys.nvb + sys.nj + v0.shape[0] + NZ + w.z.shape[0]
    Y, dY, Y1 = np.zeros(nY), np.zeros(nY), np.zeros(nY)
    A, b, c, e, order = tab
    K = np.zeros((b.shape[0], nY))

    def group_step():
        base_exp(sys.base_type, q0, Y[: sys.nvb], w.q)
        base_dexp_inverse(sys.base_type, Y[: sys.nvb], v0, dY)

    def gait_and_kinematics():
        w.q[:], w.v[:] = q0, v0
        # compiled into the stage with or without a gait (an empty program writes nothing)
        evaluate_program(sys.gait_ops, sys.gait_params, times[0], w.r, w.rd, w.rdd)
        local_transforms_into(sys.ints, sys.reals, w.q, w.P_R_B, w.P_p_B)

    def forces():
        evaluate_forces(sys.force_ops, sys.force_params, times[0], w.W_R_B, w.W_p_B, w.B_v_B, w.fext, w.contacts,
                        w.energy, w.z, w.dz)

    def first_record():
        record(sys, 0, w, Y, *out)

    def integrator_steps():
        if b.shape[0] > 1:
            stage_point(Y, K, A, 1, 0.0, Y1)
        err = combine(Y, K, b, e, 0.0, sys.integrated, 1e-6, 1e-9, Y1)
        next_step(1.0, err, order)

    pieces = (("group_step", group_step), ("gait_and_kinematics", gait_and_kinematics),
              ("record", first_record), ("integrator_steps", integrator_steps))
    return (("forces", forces),) + pieces if with_forces else pieces


# --- argument checks ---------------------------------------------------------------------


def _vector(model, label, x, size):
    try:
        a = np.array(x, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{label}: expected {size} numbers for model {model.name!r}, found {x!r}") from None
    if a.shape != (size,):
        raise ValueError(f"{label}: expected shape ({size},) for model {model.name!r}, found {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{label}: entries must be finite, found {a.tolist()}")
    return a


def _initial_q(model, q0):
    q0 = _vector(model, "q0", q0, model.nq)
    if model.base == "free":
        n = np.linalg.norm(q0[3:7])
        if abs(n - 1.0) > QUAT_NORM_TOL:
            raise ValueError(f"q0: the base quaternion q0[3:7] = {q0[3:7].tolist()} must have unit norm, "
                             f"found {n}")
        q0[3:7] /= n
    for name, (_, iq, _, _) in zip(_spherical_names(model), chart_joints(model)):
        n = np.linalg.norm(q0[iq:iq + 4])
        if abs(n - 1.0) > QUAT_NORM_TOL:
            raise ValueError(f"q0: the quaternion of spherical joint {name!r}, q0[{iq}:{iq + 4}] = "
                             f"{q0[iq:iq + 4].tolist()}, must have unit norm, found {n}")
        q0[iq:iq + 4] /= n
    return q0


def _spherical_names(model) -> tuple:
    """The names of the joints stepped in a chart (spherical joints), in model order (the rows of
    :func:`locodyn.model.joints.chart_joints`)."""
    return tuple(name for name, code in zip(model.joint_names, model.joint_types[1:])
                 if KINDS[int(code)].nq != KINDS[int(code)].nv)


def _body_mask(model, is_imposed) -> np.ndarray:
    """(nb,) bool per body from the (nj,) per-rate ``is_imposed``: whether its joint is imposed."""
    mask = np.zeros(model.nbodies, dtype=np.bool_)
    nvb = model.nv_base
    nvs = model.arrays["joint_nv"]
    for i in range(1, model.nbodies):
        if nvs[i] > 0:
            mask[i] = is_imposed[int(model.idx_v[i]) - nvb]
    return mask


def _no_spring_on_charts(model, slots, k, r0, rest) -> None:
    """A spring acts on a joint coordinate of Rⁿ: on a spherical joint's quaternion it is not
    defined (damping on its ω is: τ = −c ω), so k and (explicitly given: a dict or an array) r₀
    must be zero there; a scalar r₀, meant for the one-dof joints, is zeroed in ``r0`` there."""
    for name in _spherical_names(model):
        sl = slots[name]
        if np.any(k[sl.start:sl.stop] != 0.0):
            raise ValueError(f"stiffness: joint {name!r} is a spherical joint (a quaternion, 3 rates): a spring "
                             f"τ = −k (r − r₀) needs a coordinate of Rⁿ, so its stiffness must be 0 (found "
                             f"{k[sl.start:sl.stop].tolist()}); give stiffness per joint as a dict of its one-dof "
                             f"joints. Damping on a spherical joint acts on its angular velocity: τ = −c ω")
        if (isinstance(rest, dict) or np.ndim(rest) > 0) and np.any(r0[sl.start:sl.stop] != 0.0):
            raise ValueError(f"rest: joint {name!r} is a spherical joint (a quaternion, 3 rates), which has no "
                             f"spring and so no rest coordinate; its entries must be 0 (found "
                             f"{r0[sl.start:sl.stop].tolist()})")
    for name in _spherical_names(model):
        sl = slots[name]
        r0[sl.start:sl.stop] = 0.0


def _times(duration, dt):
    for label, x in (("duration", duration), ("dt", dt)):
        if not isinstance(x, (int, float, np.integer, np.floating)) or not math.isfinite(x) or x <= 0:
            raise ValueError(f"{label} must be a finite number > 0 (s), found {x!r}")
    if dt > duration:
        raise ValueError(f"dt = {dt} s must not exceed duration = {duration} s")
    n = math.ceil(duration / dt - 1e-9)
    times = dt * np.arange(n + 1, dtype=np.float64)
    times[-1] = duration
    return times


def _gait(model, gait, imposed):
    """(Gait or None, names of the imposed joints in gait-output order)."""
    if gait is None:
        if imposed is not None:
            raise ValueError("imposed: names the joints a gait drives, but gait is None")
        return None, ()
    if imposed is not None:
        if isinstance(imposed, str):
            imposed = (imposed,)
        imposed = tuple(imposed)
    try:
        gait = as_gait(gait, None if isinstance(gait, Gait) else (len(imposed) if imposed else None))
    except ValueError as exc:
        raise ValueError(f"gait: {exc}") from None
    nj = model.nv - model.nv_base
    if imposed is None:
        if gait.joint_names is not None:
            imposed = tuple(gait.joint_names)
        elif gait.n > nj:
            raise ValueError(f"gait: drives {gait.n} joints but model {model.name!r} has {nj}")
        else:
            imposed = tuple(model.joint_names[: gait.n])
    elif gait.joint_names is not None and tuple(gait.joint_names) != imposed:
        raise ValueError(f"imposed: {list(imposed)} differs from the gait's joint_names {list(gait.joint_names)}")
    if len(imposed) != gait.n:
        raise ValueError(f"imposed: {len(imposed)} joint names for a gait of {gait.n} outputs")
    for name in imposed:
        if name not in model.joint_names:
            raise ValueError(f"imposed: model {model.name!r} has no joint {name!r}; joints: {list(model.joint_names)}")
    nvs = model.arrays["joint_nv"]
    for name in imposed:
        nv_joint = int(nvs[model.joint_names.index(name) + 1])
        if name not in _spherical_names(model) and nv_joint > 1:
            raise ValueError(f"imposed: joint {name!r} of model {model.name!r} has {nv_joint} coordinates (a Cosserat "
                             f"segment of {nv_joint} strains); a gait output drives one coordinate, so it drives "
                             f"one-coordinate joints only. Leave {name!r} passive (torques by tau=, springs by "
                             f"stiffness=), or give it one strain")
        if name in _spherical_names(model):
            raise ValueError(f"imposed: joint {name!r} of model {model.name!r} is a spherical joint (a quaternion, "
                             f"3 rates); a gait imposes one coordinate r, its rate and acceleration per output, a "
                             f"vector of Rⁿ, so it drives one-dof joints only. Leave {name!r} passive (torques "
                             f"by tau=, damping by damping=)")
    repeated = sorted({name for name in imposed if imposed.count(name) > 1})
    if repeated:
        raise ValueError(f"imposed: joint {repeated[0]!r} is named more than once in {list(imposed)}; each gait "
                         f"output drives its own joint, so the names must differ")
    return gait, imposed


def _per_joint(model, label, value, is_imposed):
    """A spring–damper parameter as an (nj,) array over the joint rates (one per one-dof joint,
    three per spherical joint): scalar, (nj,) array or {name: value} (a spherical joint's value
    on its three rates)."""
    nj = is_imposed.shape[0]
    if isinstance(value, dict):
        out = np.zeros(nj)
        slots = joint_rate_slots(model)
        for name, x in value.items():
            if name not in model.joint_names:
                raise ValueError(f"{label}: model {model.name!r} has no joint {name!r}; "
                                 f"joints: {list(model.joint_names)}")
            sl = slots[name]
            if is_imposed[sl.start]:
                raise ValueError(f"{label}: joint {name!r} is imposed by the gait; a spring–damper acts on "
                                 f"passive joints only")
            out[sl.start:sl.stop] = _finite(label, x)
        return out
    a = np.asarray(value, dtype=np.float64) if not isinstance(value, str) else None
    if a is None or a.shape not in ((), (nj,)):
        raise ValueError(f"{label}: expected a scalar, ({nj},) or a dict {{joint name: value}}, found {value!r}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{label}: entries must be finite, found {value!r}")
    return np.broadcast_to(a, (nj,)).astype(np.float64)


def _finite(label, x):
    try:
        x = float(x)
    except (TypeError, ValueError):
        raise ValueError(f"{label}: expected a finite number, found {x!r}") from None
    if not math.isfinite(x):
        raise ValueError(f"{label}: expected a finite number, found {x!r}")
    return x


def _forces(model, forces):
    """(BoundForces of the compiled models, list of Python callables). The table of a model's
    contact points is one row per point of each contact model, in the order given."""
    if forces is None:
        forces = ()
    if isinstance(forces, (ForceModel, BoundForces)) or (callable(forces) and not isinstance(forces, (list, tuple))):
        forces = (forces,)
    compiled, python = [], []
    for f in forces:
        if isinstance(f, ForceModel):
            compiled.append(f)
        elif isinstance(f, BoundForces):
            if f.model is not model:
                raise ValueError(f"forces: {f!r} is bound to another model than {model.name!r}")
            compiled.extend(f.models)
        elif callable(f):
            python.append(f)
        else:
            raise TypeError(f"forces: expected ForceModel instances or callables f(t, W_H_B, B_v_B), "
                            f"found {type(f).__name__}")
    return bind_forces(model, compiled), python


def _constraints(model, constraints, q0, v0, gait, names, t0):
    """(rows' ints, reals, labels) of ``constraints`` (:mod:`locodyn.constraints.program`), after
    checking that the starting state — q0, v0 with the gait's entries at t0 — satisfies them."""
    from locodyn.constraints import constraint_jacobian, constraint_residual, row_labels
    from locodyn.constraints.program import constraint_program

    if constraints is None or (isinstance(constraints, (list, tuple)) and not constraints):
        return np.zeros((0, N_CINTS), dtype=np.int64), np.zeros((0, N_CREALS)), []
    ints, reals = constraint_program(model, constraints)
    labels = row_labels(model, constraints)
    q, v = q0.copy(), v0.copy()
    if gait is not None:
        r, rd, _ = gait.evaluate(t0)
        for n, x, xd in zip(names, r, rd):
            q[model.joint_q_index(n)], v[model.joint_v_index(n)] = x, xd
    J, _ = constraint_jacobian(model, constraints, q)
    bad = [(float(abs(x)), labels[i], "J_c v", "m/s or rad/s") for i, x in enumerate(J @ v)]
    res = constraint_residual(model, constraints, q)
    bad += [(float(abs(x)), labels[i], "φ(q)", "m or rad") for x, i in zip(res.phi, res.rows)]
    worst = max(bad)
    if worst[0] > CONSTRAINT_START_TOL:
        raise ValueError(f"simulate: the starting state violates the constraints: row {worst[1]!r} has {worst[2]} = "
                         f"{worst[0]:.3g} {worst[3]} (tolerance {CONSTRAINT_START_TOL:g}); start from a consistent "
                         f"state, e.g. locodyn.constraints.project(model, constraints, q0, v0)")
    return ints, reals, labels


def _system(model, gait, names, is_imposed, bound, k, r0, c, tau0, con_ints=None, con_reals=None,
            stabilization=0.0, projection=False) -> System:
    nqb, nvb = model.nq_base, model.nv_base
    nj = model.nv - nvb
    mask = _body_mask(model, is_imposed)
    gait_q = np.array([model.joint_q_index(n) for n in names], dtype=np.int64)
    gait_v = np.array([model.joint_v_index(n) for n in names], dtype=np.int64)
    # error control on (Θ, r, v) of the integrated joints; not on the works (outputs, not state)
    integrated = np.concatenate([np.ones(nvb, dtype=np.bool_), ~is_imposed, np.ones(nvb, dtype=np.bool_),
                                 ~is_imposed, np.zeros(NZ, dtype=np.bool_), np.ones(bound.nstate, dtype=np.bool_)])
    if gait is not None and gait.compiled:
        ops, params = np.array(gait.ops, dtype=np.int64), np.array(gait.params, dtype=np.float64)
    else:
        ops, params = np.zeros(2, dtype=np.int64), np.zeros(0)
    added = None if model.kernel_added is None else np.array(model.kernel_added)
    # a model with segments: System.reals is the state table the stages rewrite (a copy), read
    # from the model's own table
    segments = None if model.kernel_segments is None else (np.array(model.reals),) + tuple(
        np.array(a) for a in model.kernel_segments)
    return System(np.array(model.ints), np.array(model.reals), np.array(model.gravity, dtype=np.float64), added,
                  int(model.joint_types[0]), nqb, nvb, nj, mask, ops, params, gait_q, gait_v,
                  np.array(bound.ops, dtype=np.int64), np.array(bound.params, dtype=np.float64),
                  np.ascontiguousarray(k), np.ascontiguousarray(r0), np.ascontiguousarray(c),
                  np.ascontiguousarray(tau0), integrated,
                  np.zeros((0, N_CINTS), dtype=np.int64) if con_ints is None else np.ascontiguousarray(con_ints),
                  np.zeros((0, N_CREALS)) if con_reals is None else np.ascontiguousarray(con_reals),
                  float(stabilization), bool(projection), rate_coordinates(model), chart_joints(model), segments)
