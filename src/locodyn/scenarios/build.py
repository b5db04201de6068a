"""From a validated scenario to the arguments of :func:`locodyn.simulate`: the model, the gait
(optionally shifted in time, for a rollout run in segments), the force models and the initial
state. Errors name the scenario key (ScenarioError)."""

from __future__ import annotations

import math

import numpy as np

import locodyn as ld
from locodyn.errors import ModelError
from locodyn.forces.ground import contact_candidates
from locodyn.gaits.program import (RAMP, SERPENOID, SINUSOID, SPLINE, S_FREQ, S_PHASE, GaitError, instructions,
                                   make_program)
from locodyn.program_layout import O_ARG0, O_CODE, O_OFFSET
from locodyn.scenarios.config import ScenarioError
from locodyn.scenarios.schema import ScenarioSpec

NQ_BASE = {"free": 7, "planar": 3, "fixed": 0}


def _builtin_parameters(name) -> dict:
    """The parameter names → defaults of a built-in model ({} for an unknown name)."""
    from locodyn.model import builtin

    try:
        return builtin.parameters(name)
    except ModelError:
        return {}


def _sections_in_model(spec: ScenarioSpec) -> bool:
    """True when the fluid's added mass is built into the built-in model itself (its
    ``fluid_density`` parameter: the eel's elliptic sections)."""
    fluid, m = spec.environment.fluid, spec.model
    return (fluid is not None and fluid.added_mass and m.name is not None
            and "fluid_density" in _builtin_parameters(m.name))


def has_added_inertia(spec: ScenarioSpec) -> bool:
    """Whether :func:`build_model` gives ``spec``'s model added inertias (an ideal fluid around
    it), read from the spec alone, before any model is built: the first run's compile worker is
    chosen by it (:func:`locodyn._warmup.start_early`)."""
    env = spec.environment
    return _sections_in_model(spec) or env.fluid_density > 0.0 or (env.fluid is not None and env.fluid.added_mass)


def build_model(spec: ScenarioSpec):
    """The model of ``spec.model`` under ``environment.gravity``, immersed when
    ``environment.fluid_density`` > 0 or ``environment.fluid.added_mass`` (a built-in model with a
    ``fluid_density`` parameter built with ``environment.fluid.density``; any other through
    ``ld.fluid.immerse``)."""
    m, env = spec.model, spec.environment
    gravity = tuple(env.gravity)
    params = dict(m.parameters)
    if _sections_in_model(spec):
        if "fluid_density" in params:
            raise ScenarioError(f"model.parameters.fluid_density: the fluid is environment.fluid (density "
                                f"{env.fluid.density} kg/m³); found fluid_density = {params['fluid_density']} "
                                f"here too: give it once")
        params["fluid_density"] = env.fluid.density
    try:
        if m.urdf is not None:
            model = ld.load_urdf(m.urdf, base=m.base or "free", gravity=gravity)
        else:
            names = sorted(ld.available_models())
            if m.name not in names:
                raise ScenarioError(f"model.name: unknown built-in model {m.name!r} (one of {names}; or give "
                                    f"model.urdf)")
            model = ld.load(m.name, gravity=gravity, **params)
            if m.base is not None and m.base != model.base:
                raise ScenarioError(f"model.base: the built-in model {m.name!r} has a {model.base} base, which "
                                    f"it cannot change (model.base applies to URDF files)")
    except (ModelError, TypeError, ValueError) as err:
        if isinstance(err, ScenarioError):
            raise
        key = "model.urdf" if m.urdf is not None else "model.parameters"
        raise ScenarioError(f"{key}: {err}") from None
    except OSError as err:
        raise ScenarioError(f"model.urdf: cannot read {m.urdf}: {err.strerror or err}") from None
    density, key = env.fluid_density, "environment.fluid_density"
    if env.fluid is not None and env.fluid.added_mass and not _sections_in_model(spec):
        density, key = env.fluid.density, "environment.fluid.added_mass"
    if density > 0.0:
        try:
            model = ld.fluid.immerse(model, density)
        except ValueError as err:
            raise ScenarioError(f"{key}: {err}") from None
    return model


def _unknown_joints(model, names, key):
    unknown = [n for n in names if n not in model.joint_names]
    if unknown:
        raise ScenarioError(f"{key}: unknown joint {unknown[0]!r} (model {model.name!r} has "
                            f"{list(model.joint_names)})")


def arc_positions(model, names) -> np.ndarray:
    """s (m) of each named joint: the length of the path along the tree from the base origin to
    the joint, at q = neutral, where each body's origin sits at its joint placement in the parent
    (no kernel: nothing to compile on a first run)."""
    s = np.zeros(model.nbodies)
    for i, par in enumerate(model.parents):
        if par >= 0:
            s[i] = s[par] + float(np.linalg.norm(model.placement_translations[i]))
    return np.array([s[list(model.joint_names).index(n) + 1] for n in names])


def build_gait(spec: ScenarioSpec, model, t0: float = 0.0):
    """(gait, joint names, period) of ``spec.gait`` as seen from time ``t0``: g_t0(t) = g(t0 + t);
    the period (s) of the law before its ramp, None if not periodic; (None, (), None) without a gait."""
    g = spec.gait
    if g is None:
        return None, (), None
    if model.nv == model.nv_base:
        raise ScenarioError(f"gait: model {model.name!r} has no joints to drive")
    try:
        if g.kind == "csv":
            if g.joints is not None:
                _unknown_joints(model, g.joints, "gait.joints")
            try:
                gait = ld.gaits.from_csv(g.file, joint_names=g.joints, bc=g.bc, degrees=g.degrees)
            except OSError as err:
                raise ScenarioError(f"gait.file: cannot read {g.file}: {err.strerror or err}") from None
            except GaitError as err:
                raise ScenarioError(f"gait.file: {err}") from None
            names = tuple(gait.joint_names)
            _unknown_joints(model, names, f"gait.file ({g.file}: the columns)")
        else:
            names = tuple(g.joints) if g.joints is not None else tuple(model.joint_names)
            _unknown_joints(model, names, "gait.joints")
            if len(set(names)) != len(names):
                raise ScenarioError(f"gait.joints: duplicate names in {list(names)}")
            n = len(names)
            if g.kind == "serpenoid":
                s = np.asarray(g.positions) if g.positions is not None else arc_positions(model, names)
                if s.shape != (n,):
                    raise ScenarioError(f"gait.positions: expected {n} values (one per driven joint), found "
                                        f"{s.shape[0]}")
                gait = ld.gaits.serpenoid(s, g.wavelength, g.frequency, g.amplitude, g.amplitude_slope, g.phase,
                                          _per_joint(g.offset, n, "gait.offset"), joint_names=names)
            elif g.kind == "sinusoid":
                gait = ld.gaits.sinusoid(*(_per_joint(getattr(g, k), n, f"gait.{k}")
                                           for k in ("amplitude", "frequency", "phase", "offset")), joint_names=names)
            else:
                gait = ld.gaits.constant(_per_joint(g.value, n, "gait.value"), joint_names=names)
        try:
            period = gait.period()
        except GaitError:
            period = None
        if g.ramp > 0.0:
            gait = ld.gaits.ramp(gait, g.ramp)
    except GaitError as err:
        raise ScenarioError(f"gait: {err}") from None
    return (shift(gait, t0) if t0 != 0.0 else gait), names, period


def _per_joint(value, n, key):
    a = np.asarray(value, dtype=np.float64)
    if a.ndim == 1 and a.shape[0] != n:
        raise ScenarioError(f"{key}: expected a number or {n} values (one per driven joint), found {a.shape[0]}")
    return np.broadcast_to(a, (n,)).copy()


def shift(gait, t0: float):
    """The compiled gait g(t0 + t): ramps start t0 earlier, sinusoid and serpenoid phases advance by
    2π f t0, spline knots move by −t0. Equal to g(t0 + t) up to round-off."""
    params = np.array(gait.params, dtype=np.float64)
    table = instructions(gait.ops)
    n = gait.n
    for row in table:
        code, o = int(row[O_CODE]), int(row[O_OFFSET])
        if code == RAMP:
            params[o] -= t0
        elif code == SINUSOID:
            params[o + 2 * n:o + 3 * n] += 2.0 * math.pi * params[o + n:o + 2 * n] * t0
        elif code == SERPENOID:
            params[o + S_PHASE] += 2.0 * math.pi * params[o + S_FREQ] * t0
        elif code == SPLINE:
            params[o:o + int(row[O_ARG0])] -= t0
    return make_program(n, np.asarray(table, dtype=np.int64), params, gait.joint_names)


def build_forces(spec: ScenarioSpec, model) -> list:
    """The force models of ``spec.environment``: Ground, then the drag model, then the fluid's
    (:func:`build_fluid_forces`)."""
    env, forces = spec.environment, []
    if env.ground is not None:
        g = env.ground
        f = g.friction
        if isinstance(f, float):
            friction = f
        elif hasattr(f, "forward"):
            friction = ld.forces.AnisotropicFriction(f.forward, f.backward, f.lateral)
        else:
            try:
                friction = ld.forces.LuGre(f.static, f.kinetic, f.stiffness, f.damping, f.viscous, f.stribeck_velocity,
                                           f.release_time)
            except ValueError as err:
                raise ScenarioError(f"environment.ground.friction: {err}") from None
        damping = g.damping
        if damping == "critical":
            ncontacts = len(contact_candidates(model)[1])
            if ncontacts == 0:
                raise ScenarioError(f"environment.ground: model {model.name!r} has no collision geometry to touch "
                                    f"the ground")
            damping = 2.0 * math.sqrt(g.stiffness * model.total_mass / ncontacts)
        try:
            forces.append(ld.forces.Ground(g.stiffness, damping, friction, height=g.height, normal=g.normal,
                                           slip_velocity=g.slip_velocity, law=g.law, exponent=g.exponent))
        except ValueError as err:
            raise ScenarioError(f"environment.ground: {err}") from None
    d = env.drag
    if d is not None:
        if d.kind == "viscous":
            forces.append(ld.forces.ViscousDrag(d.linear, d.angular))
        elif d.kind == "quadratic":
            forces.append(ld.forces.QuadraticDrag(d.density, d.normal, d.tangential, d.order))
        else:
            forces.append(ld.forces.ResistiveForceTheory(d.c_t, d.c_n))
        try:
            forces[-1].instruction(model)  # no slender geometry: say so now
        except ValueError as err:
            raise ScenarioError(f"environment.drag: {err}") from None
    return forces + build_fluid_forces(spec, model)


def build_fluid_forces(spec: ScenarioSpec, model) -> list:
    """The force models of ``environment.fluid``: Lighthill's tail force, then the Morison drag."""
    fluid, forces = spec.environment.fluid, []
    if fluid is None:
        return forces
    if fluid.lighthill:
        axes = fluid.tail_semi_axes
        if axes is None and spec.model.name is not None:
            p = _builtin_parameters(spec.model.name)
            if "half_width" in p and "half_height" in p:
                p = {**p, **spec.model.parameters}
                axes = (float(p["half_width"]), float(p["half_height"]))
        if fluid.tail_frame not in model.frame_names:
            raise ScenarioError(f"environment.fluid.tail_frame: model {model.name!r} has no frame "
                                f"{fluid.tail_frame!r} (its frames: {list(model.frame_names)}); name its tail tip "
                                f"or set environment.fluid.lighthill = false")
        try:
            forces.append(ld.forces.LighthillTail(fluid.density, semi_axes=axes, frame=fluid.tail_frame))
            forces[-1].instruction(model)
        except ValueError as err:
            raise ScenarioError(f"environment.fluid.lighthill: {err}") from None
    if fluid.drag_normal > 0.0 or fluid.drag_tangential > 0.0:
        forces.append(ld.forces.QuadraticDrag(fluid.density, fluid.drag_normal, fluid.drag_tangential,
                                              fluid.drag_order))
        try:
            forces[-1].instruction(model)
        except ValueError as err:
            raise ScenarioError(f"environment.fluid.drag_normal: {err}") from None
    return forces


def build_springs(spec: ScenarioSpec, model, names) -> dict:
    """simulate's ``stiffness``, ``damping``, ``rest`` and ``tau`` of ``spec.joints`` (scalars or
    {joint: value}; ``torque`` as the (nj,) ``tau``); a table naming an unknown or a gait-driven
    joint is an error."""
    out = {}
    for key in ("stiffness", "damping", "rest", "torque"):
        value = getattr(spec.joints, key)
        if isinstance(value, dict):
            _unknown_joints(model, list(value), f"joints.{key}")
            driven = [n for n in value if n in names]
            if driven:
                raise ScenarioError(f"joints.{key}.{driven[0]}: the gait drives this joint; springs and dampers "
                                    f"act on the passive joints only (passive: "
                                    f"{[n for n in model.joint_names if n not in names]})")
            value = dict(value)
        out[key] = value
    # τ₀ on the passive joints: simulate's constant ``tau`` (nj,)
    torque = out.pop("torque")
    if isinstance(torque, dict):
        tau = np.zeros(len(model.joint_names))
        for name, x in torque.items():
            tau[list(model.joint_names).index(name)] = x
        torque = tau
    if np.any(np.asarray(torque) != 0.0):
        out["tau"] = np.broadcast_to(np.asarray(torque, dtype=np.float64), (len(model.joint_names),)).copy()
    return out


def quaternion_rpy(roll, pitch, yaw) -> np.ndarray:
    """(w, x, y, z) of R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return np.array([cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                     cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy])


def build_constraints(spec: ScenarioSpec, model) -> list | None:
    """The ideal constraints of ``spec.constraints`` (the built-in model's), or None."""
    c = spec.constraints
    if c is None or not c.model:
        return None
    constraints = ld.constraints.builtin_constraints(model)
    if not constraints:
        raise ScenarioError(f"constraints.model: model {model.name!r} has no built-in constraints (those with some: "
                            f"wheeled_snake, snakeboard, chaplygin_sleigh, four_bar); remove [constraints]")
    return constraints


def initial_state(spec: ScenarioSpec, model, gait, names):
    """(q0, v0) of ``spec.initial``, the driven joints at the gait's r(0), ṙ(0)."""
    ini, base = spec.initial, model.base
    nqb, nvb = NQ_BASE[base], model.nv_base
    q0, v0 = model.neutral(), np.zeros(model.nv)
    if base == "fixed" and (ini.position is not None or ini.rpy is not None):
        raise ScenarioError("initial.position, initial.rpy: a fixed-base model has no base pose")
    if ini.position is not None:
        want = 3 if base == "free" else 2
        if len(ini.position) != want:
            raise ScenarioError(f"initial.position: expected {want} numbers for a {base} base, found "
                                f"{len(ini.position)}")
        q0[:want] = ini.position
    if ini.rpy is not None:
        if base == "free":
            if len(ini.rpy) != 3:
                raise ScenarioError(f"initial.rpy: expected 3 angles (roll, pitch, yaw) for a free base, found "
                                    f"{len(ini.rpy)}")
            q0[3:7] = quaternion_rpy(*ini.rpy)
        else:
            if len(ini.rpy) != 1:
                raise ScenarioError(f"initial.rpy: expected 1 angle [θ] for a planar base, found {len(ini.rpy)}")
            q0[2] = ini.rpy[0]
    for key, table, x, off in (("initial.joints", ini.joints, q0, nqb),
                               ("initial.joint_velocities", ini.joint_velocities, v0, nvb)):
        _unknown_joints(model, list(table), key)
        for name, value in table.items():
            if name in names:
                raise ScenarioError(f"{key}.{name}: the gait drives this joint; its state comes from the gait")
            x[off + list(model.joint_names).index(name)] = value
    if gait is not None:
        r, rd, _ = gait(0.0)
        for k, name in enumerate(names):
            j = list(model.joint_names).index(name)
            q0[nqb + j], v0[nvb + j] = r[k], rd[k]
    bv = ini.base_velocity
    constraints = build_constraints(spec, model)
    if bv == "zero_momentum" and constraints is not None and base != "fixed":
        # the base twist the constraints allow: A η = −B ṙ in the least-squares sense
        J, _ = ld.constraint_jacobian(model, constraints, q0)
        v0[:nvb] = -np.linalg.lstsq(J[:, :nvb], J[:, nvb:] @ v0[nvb:], rcond=None)[0]
    elif bv == "zero_momentum":
        # (at rest, e.g. a ramped gait: η = 0 without the connection's kernels to compile)
        if base != "fixed" and model.nv > nvb and np.any(v0[nvb:] != 0.0):
            v0[:nvb] = -ld.mechanical_connection(model, q0[nqb:]) @ v0[nvb:]
    else:
        if base == "fixed":
            raise ScenarioError("initial.base_velocity: a fixed-base model has no base velocity")
        if len(bv) != nvb:
            raise ScenarioError(f"initial.base_velocity: expected {nvb} numbers for a {base} base, found {len(bv)}")
        v0[:nvb] = bv
    return q0, v0
