"""Joint kinds: one module each, and the registry and compiled dispatch over them.

Each body i is attached to its parent by one joint. The base (body 0) is attached to the
world by a FREE (SE(3)), PLANAR (SE(2) in the world x–y plane) or FIXED_BASE joint; every
other body by a REVOLUTE, PRISMATIC, SPHERICAL (ball) or SEGMENT (Cosserat segment) joint (URDF
fixed joints are merged away, URDF continuous joints are revolute).

The body frame is the joint frame after the motion: g_parent,i = placement_i · g_joint(q_i),
and the motion subspace S_i (6, nv_i) is constant in the body frame (velocity ν_J = S_i q̇_i,
ordered (linear, angular)) — except for the Cosserat segment, whose S depends on q.

A kind's module (``revolute.py``, …) holds everything about it: its code and sizes, its
motion subspace, its compiled ``transform`` and its CasADi twin, its URDF / MJCF names
(:class:`~locodyn.model.joints.kind.JointKind`). The packed model stores S_i per body
(``motion_subspace``, :mod:`locodyn.model.layout`), so the dynamics kernels' general path
(S q̇, Sᵀ f, S_b = Ad S) serves any kind with a constant S; the kernels' scalar fast paths for
the revolute joint and the free base are optimisations of that path. Each module also holds
its integration rule: ``integrate`` / ``difference`` (q ⊕ v dt and its inverse, dispatched by
:func:`joint_integrate` / :func:`joint_difference` for :meth:`locodyn.Model.integrate`), its
``neutral`` and ``random`` configurations, and for a base kind the chart the group integrator
steps in, ``exp_step`` / ``dexp_inverse`` (dispatched by :func:`base_exp` /
:func:`base_dexp_inverse`, :mod:`locodyn.sim.integrators`).

Adding a kind with a constant S is: a module here, its entry in ``KINDS`` and a branch in each
dispatch below (the spherical joint is one). A kind whose S depends on q
(:mod:`~locodyn.model.joints.cosserat_segment`) computes g_joint(q), S(q) and its bias Ṡ q̇ per
state into the model's state table (:mod:`locodyn.model.state_table`: its placement times
g_joint as the row's placement, S(q), Ṡ q̇ in ``joint_bias``); the kernels read them from there,
so the dispatch below gives it the identity transform (the ``else`` branch) and the kernels'
general path adds the bias for the bodies flagged VARIABLE_SUBSPACE. Its size k is per joint
(``Model.segments``; its JointKind says nq = nv = 0). The group
integrator carries the one-dof joints' coordinates as they are, and steps each joint with
non-Euclidean coordinates in its chart, as the base (:func:`chart_joints`): adding such a kind
is its module's ``exp_step`` / ``dexp_inverse`` and a branch in :func:`joint_exp` /
:func:`joint_dexp_inverse`. The parts that treat the shape r as a vector of Rⁿ (gaits'
imposed joints, the connections, reduced dynamics) refuse such a joint
(:func:`require_euclidean_shape`).
"""

import numpy as np
from numba import njit

from locodyn.model.joints import cosserat_segment, euclidean, fixed_base, free, planar, prismatic, revolute, spherical
from locodyn.model.joints.kind import JointKind

FIXED_BASE = fixed_base.CODE
FREE = free.CODE
PLANAR = planar.CODE
REVOLUTE = revolute.CODE
PRISMATIC = prismatic.CODE
SPHERICAL = spherical.CODE
SEGMENT = cosserat_segment.CODE

#: code → JointKind
KINDS = {k.code: k for k in (fixed_base.KIND, free.KIND, planar.KIND, revolute.KIND, prismatic.KIND,
                              spherical.KIND, cosserat_segment.KIND)}
#: name → (type code, nq, nv); (SEGMENT, 0, 0) for the Cosserat segment, whose count k is per joint
JOINT_TYPES = {k.name: (k.code, k.nq, k.nv) for k in KINDS.values()}
#: the builder's base names → the kind's name
BASE_TYPES = {"fixed": fixed_base.KIND.name, "free": free.KIND.name, "planar": planar.KIND.name}


def kind(code) -> JointKind:
    """The JointKind of a code; ValueError naming the known codes for another."""
    try:
        return KINDS[int(code)]
    except KeyError:
        raise ValueError(f"unknown joint type code {code}; expected one of "
                         f"{ {c: k.name for c, k in KINDS.items()} }") from None


def motion_subspace(jtype, axis):
    """S (6, nv) of a joint in its body frame, for ``jtype`` a code of this module."""
    return kind(jtype).subspace(np.asarray(axis, dtype=np.float64))


@njit(cache=True, inline="always")
def joint_transform(jtype, axis, q, iq, R, p):
    """Write g_joint(q) = (R (3, 3), p (3,)), the body frame in its joint frame, into R and p:
    the ``transform`` of the kind's module. FREE reads q[iq:iq+7] = (p, quaternion w x y z,
    normalised); PLANAR q[iq:iq+3] = (x, y, θ); REVOLUTE / PRISMATIC q[iq] (rad / m) along the
    unit ``axis`` (3,); SPHERICAL q[iq:iq+4] = a quaternion w x y z (normalised); SEGMENT the
    identity (the else branch: the state table holds the segment's exp(ℓ ξ^) in its placement,
    :mod:`locodyn.model.state_table`). The modules write element by element, never ``R[:, :] = …``: an array
    assignment compiles Numba's shape-mismatch error message (about 4 s of first-run compile
    time for the kernels that inline this one)."""
    if jtype == REVOLUTE:
        revolute.transform(axis, q, iq, R, p)
    elif jtype == PRISMATIC:
        prismatic.transform(axis, q, iq, R, p)
    elif jtype == FREE:
        free.transform(axis, q, iq, R, p)
    elif jtype == PLANAR:
        planar.transform(axis, q, iq, R, p)
    elif jtype == SPHERICAL:
        spherical.transform(axis, q, iq, R, p)
    else:
        fixed_base.transform(axis, q, iq, R, p)


@njit(cache=True, inline="always")
def joint_integrate(jtype, q, iq, v, iv, dt, out):
    """Write q ⊕ v dt of one joint into out[iq:iq+nq] (its coordinates q[iq:], its rates v[iv:],
    dt in s): the ``integrate`` of the kind's module (the group exponential for a base)."""
    if jtype == REVOLUTE or jtype == PRISMATIC:
        euclidean.integrate(q, iq, v, iv, dt, out)
    elif jtype == FREE:
        free.integrate(q, iq, v, iv, dt, out)
    elif jtype == PLANAR:
        planar.integrate(q, iq, v, iv, dt, out)
    elif jtype == SPHERICAL:
        spherical.integrate(q, iq, v, iv, dt, out)


@njit(cache=True, inline="always")
def joint_difference(jtype, q0, q1, iq, iv, out):
    """Write the rates from q0 to q1 of one joint into out[iv:iv+nv], the inverse of
    :func:`joint_integrate` at dt = 1 (log(g₀⁻¹ g₁) for a base)."""
    if jtype == REVOLUTE or jtype == PRISMATIC:
        euclidean.difference(q0, q1, iq, iv, out)
    elif jtype == FREE:
        free.difference(q0, q1, iq, iv, out)
    elif jtype == PLANAR:
        planar.difference(q0, q1, iq, iv, out)
    elif jtype == SPHERICAL:
        spherical.difference(q0, q1, iq, iv, out)


@njit(cache=True)
def base_exp(base_type, q_n, theta, q):
    """q[:nq_base] = the base of q_n moved by g_n exp(Θ) (Θ = theta[:nv_base] in the base frame
    at t_n), in scalars (no allocation): the base kind's ``exp_step``; nothing for a fixed base."""
    if base_type == FREE:
        free.exp_step(q_n, theta, q)
    elif base_type == PLANAR:
        planar.exp_step(q_n, theta, q)


@njit(cache=True)
def base_dexp_inverse(base_type, theta, eta, out):
    """out[:nv_base] = Θ̇ = dexp⁻¹_{−Θ} η, the base chart's rate (:mod:`locodyn.sim.integrators`):
    the base kind's ``dexp_inverse``; nothing for a fixed base."""
    if base_type == FREE:
        free.dexp_inverse(theta, eta, out)
    elif base_type == PLANAR:
        planar.dexp_inverse(theta, eta, out)


@njit(cache=True, inline="always")
def joint_exp(jtype, q_n, iq, theta, i, q):
    """q[iq:iq+nq] = the joint of q_n moved by its chart, q_n ⊕ Θ (Θ = theta[i:i+nv], i the
    joint's first rate index), in scalars: the ``exp_step`` of the kind's module, for the
    non-base joints whose coordinates are not Euclidean (:func:`chart_joints`)."""
    if jtype == SPHERICAL:
        spherical.exp_step(q_n, iq, theta, i, q)


@njit(cache=True, inline="always")
def joint_dexp_inverse(jtype, theta, v, i, out):
    """out[i:i+nv] = Θ̇ = dexp⁻¹_{−Θ} v of a joint's chart (Θ = theta[i:i+nv], its rates
    v[i:i+nv]): the ``dexp_inverse`` of the kind's module (:func:`joint_exp`)."""
    if jtype == SPHERICAL:
        spherical.dexp_inverse(theta, v, i, out)


def chart_joints(model) -> np.ndarray:
    """(n, 4) int64, one row (kind code, q index, v index, nv) per non-base joint whose
    coordinates are not Euclidean (nq ≠ nv: a spherical joint), which the group integrator steps
    in its chart (:func:`joint_exp`); (0, 4) for a model without."""
    rows = [(int(code), int(model.idx_q[i]), int(model.idx_v[i]), KINDS[int(code)].nv)
            for i, code in enumerate(model.joint_types) if i > 0 and KINDS[int(code)].nq != KINDS[int(code)].nv]
    return np.array(rows, dtype=np.int64).reshape(-1, 4)


def rate_coordinates(model) -> np.ndarray:
    """(nv − nv_base,) int64: for each joint rate, the q index of the coordinate it is the rate
    of, or −1 for the rates of a joint stepped in a chart (:func:`chart_joints`)."""
    nvb = model.nv_base
    out = np.full(model.nv - nvb, -1, dtype=np.int64)
    nqs, nvs = model.arrays["joint_nq"], model.arrays["joint_nv"]
    for i in range(1, model.nbodies):
        if nqs[i] == nvs[i]:
            for r in range(nvs[i]):
                out[int(model.idx_v[i]) - nvb + r] = int(model.idx_q[i]) + r
    return out


def joint_rate_slots(model) -> dict:
    """{joint name: range of its entries in the (nv − nv_base,) joint-rate vectors} (τ, ṙ …):
    one entry per one-dof joint, three for a spherical joint, k for a Cosserat segment."""
    nvb = model.nv_base
    nvs = model.arrays["joint_nv"]
    return {name: range(int(model.idx_v[i + 1]) - nvb, int(model.idx_v[i + 1]) - nvb + int(nvs[i + 1]))
            for i, name in enumerate(model.joint_names)}


def require_euclidean_shape(model, where: str) -> None:
    """Raise ModelError when ``model`` has a joint whose coordinates are not Euclidean (nq ≠ nv:
    a spherical joint's quaternion): ``where`` (a function's name) treats the shape r as a vector
    of Rⁿ, one coordinate and one rate per joint (the connections, reduced dynamics). The
    message names the joints."""
    from locodyn.errors import ModelError

    if not hasattr(model, "joint_types"):
        return  # not a Model: the caller's own argument check names it
    joints = [(name, KINDS[int(code)]) for name, code in zip(model.joint_names, model.joint_types[1:])]
    curved = [f"{name!r} ({k.name}: {k.nq} coordinates, {k.nv} rates)" for name, k in joints if k.nq != k.nv]
    if curved:
        raise ModelError(f"{where}: model {model.name!r} has joints whose coordinates are not a vector of "
                         f"Rⁿ, which {where} needs (one coordinate and one rate per joint): {', '.join(curved)}. "
                         f"The rigid algorithms (rnea, crba, aba, kinematics, Jacobians, "
                         f"locomotion_dynamics) take such joints.")
