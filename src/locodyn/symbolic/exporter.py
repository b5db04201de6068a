"""Export a model's equations for model-based control: CasADi ``.casadi`` files or C code.

:func:`export` writes, for one :class:`~locodyn.Model`, the CasADi Functions of its dynamics
(M(q), b(q, v), g(q), nle, rnea, aba, the state-space form ẋ = f(x, τ) and its Jacobians)
and of its named frames (poses and Jacobians), either serialized (``format="casadi"``, each
loadable with ``casadi.Function.load`` from Python or MATLAB) or as generated C code
(``format="c"``: one ``.c`` and one ``.h`` with a ``build.sh`` that builds a shared library),
and a ``README.md`` that lists each function's inputs and outputs with shapes, units and
conventions. The equations are those of the numeric core (the thesis' M v̇ + b + g = Sᵀτ,
here with τ (nv) the generalized forces: Sᵀτ for an actuated subset is the caller's choice).

The folder is written whole or not at all: everything goes into a temporary folder next to it,
which is renamed into place on success and removed on any error.
"""

from __future__ import annotations

import os
import stat
import time
from dataclasses import dataclass, field

import casadi as ca

from locodyn.export_folder import EQUATIONS_MARK, atomic_folder, checked_folder
from locodyn.symbolic import _spatial as sp
from locodyn.symbolic.aba import aba_expr
from locodyn.symbolic.crba import crba_expr
from locodyn.symbolic.kinematics import (REFERENCES, function_name, jacobian_expr, local_transforms, state_symbol,
                                         world_poses)
from locodyn.symbolic.rnea import rnea_expr

#: the formats :func:`export` writes
FORMATS = ("casadi", "c")
#: the ``reference`` values :func:`export` accepts (``"all"``: the three frame Jacobians)
EXPORT_REFERENCES = (*REFERENCES, "all")


@dataclass
class ExportResult:
    """What :func:`export` wrote: the folder, its files (paths, sorted) and the time taken (s)."""

    folder: str
    format: str
    files: list = field(default_factory=list)
    functions: list = field(default_factory=list)
    seconds: float = 0.0


# --- the functions ---------------------------------------------------------------------


def _q_dot(model, q, v):
    """q̇ (nq, 1) = T(q) v: the base's tangent map, identity on the joints.

    Free base: ṗ = R(quat) V (V, the linear part of the base twist, in the base frame; R from
    the normalised quaternion), quaṫ = ½ quat ⊗ (0, Ω) (quaternion kinematics with q's own,
    unnormalised quaternion: ṅ = 0 for n = |quat|², so the norm is kept by exact integration);
    planar base: (ẋ, ẏ) = R(θ) (Vx, Vy), θ̇ = Ω; fixed base: q̇ = v.
    """
    nqb, nvb = model.nq_base, model.nv_base
    joints = v[nvb:]
    if model.base == "free":
        w, x, y, z = q[3], q[4], q[5], q[6]
        ox, oy, oz = v[3], v[4], v[5]
        p_dot = ca.mtimes(sp.quat_to_matrix(q[3:7]), v[0:3])
        quat_dot = 0.5 * ca.vertcat(-x * ox - y * oy - z * oz,
                                    w * ox + y * oz - z * oy,
                                    w * oy + z * ox - x * oz,
                                    w * oz + x * oy - y * ox)
        return ca.vertcat(p_dot, quat_dot, joints)
    if model.base == "planar":
        c, s = ca.cos(q[2]), ca.sin(q[2])
        return ca.vertcat(c * v[0] - s * v[1], s * v[0] + c * v[1], v[2], joints)
    assert nqb == 0 and nvb == 0
    return v


def _frames(model, frames):
    """Indices of the frames to export (None: all named frames)."""
    if frames is None:
        return list(range(len(model.frame_names)))
    return [model.frame_index(f) for f in frames]


@dataclass
class _Spec:
    """One exported Function and its README entry."""

    function: ca.Function
    summary: str
    inputs: list  # (name, shape, meaning)
    outputs: list


def _shape(n, m=1) -> str:
    return f"({n},)" if m == 1 else f"({n}, {m})"


def build_functions(model, reference: str = "all", frames=None) -> list[_Spec]:
    """The exported Functions of ``model`` (see :func:`export`), each with its README entry."""
    if reference not in EXPORT_REFERENCES:
        raise ValueError(f"reference: expected one of {list(EXPORT_REFERENCES)}, found {reference!r}")
    refs = list(REFERENCES) if reference == "all" else [reference]
    nq, nv = model.nq, model.nv
    nx = nq + nv
    q, v, a, tau = (state_symbol(n, k) for n, k in (("q", nq), ("v", nv), ("a", nv), ("tau", nv)))
    x = state_symbol("x", nx)
    zero = ca.DM.zeros(nv, 1)
    qi = ("q", _shape(nq), "configuration")
    vi = ("v", _shape(nv), "velocity")
    specs = []

    M = crba_expr(model, q)
    specs.append(_Spec(ca.Function("M", [q], [M], ["q"], ["M"]), "joint-space mass matrix M(q) (kg, kg m, kg m²)",
                       [qi], [("M", _shape(nv, nv), "symmetric positive definite")]))
    g = rnea_expr(model, q, zero, zero)
    nle = rnea_expr(model, q, v, zero)
    specs.append(_Spec(ca.Function("g", [q], [g], ["q"], ["g"]), "generalized gravity forces g(q) = rnea(q, 0, 0)",
                       [qi], [("g", _shape(nv), "N, N m")]))
    specs.append(_Spec(ca.Function("b", [q, v], [nle - g], ["q", "v"], ["b"]),
                       "Coriolis and centrifugal forces b(q, v) = rnea(q, v, 0) − g(q), without gravity",
                       [qi, vi], [("b", _shape(nv), "N, N m")]))
    specs.append(_Spec(ca.Function("nle", [q, v], [nle], ["q", "v"], ["nle"]),
                       "nonlinear effects b(q, v) + g(q) = rnea(q, v, 0)",
                       [qi, vi], [("nle", _shape(nv), "N, N m")]))
    specs.append(_Spec(ca.Function("rnea", [q, v, a], [rnea_expr(model, q, v, a)], ["q", "v", "a"], ["tau"]),
                       "inverse dynamics τ = M(q) a + b(q, v) + g(q)",
                       [qi, vi, ("a", _shape(nv), "acceleration v̇")], [("tau", _shape(nv), "generalized forces")]))
    acc = aba_expr(model, q, v, tau)
    specs.append(_Spec(ca.Function("aba", [q, v, tau], [acc], ["q", "v", "tau"], ["a"]),
                       "forward dynamics v̇ = M(q)⁻¹ (τ − b(q, v) − g(q)), by the articulated body algorithm",
                       [qi, vi, ("tau", _shape(nv), "generalized forces")], [("a", _shape(nv), "acceleration v̇")]))

    # state space: x = (q, v), ẋ = f(x, τ) = (T(q) v, aba(q, v, τ)), written on x directly
    xq, xv = x[:nq], x[nq:]
    fx = ca.vertcat(_q_dot(model, xq, xv), aba_expr(model, xq, xv, tau))
    xi = ("x", _shape(nx), "state (q, v)")
    ti = ("tau", _shape(nv), "generalized forces")
    specs.append(_Spec(ca.Function("dynamics", [x, tau], [fx], ["x", "tau"], ["xdot"]),
                       "state-space dynamics ẋ = f(x, τ) = (T(q) v, aba(q, v, τ))",
                       [xi, ti], [("xdot", _shape(nx), "(q̇, v̇)")]))
    A = ca.jacobian(fx, x)
    B = ca.jacobian(fx, tau)
    specs.append(_Spec(ca.Function("dynamics_jacobians", [x, tau], [fx, A, B], ["x", "tau"], ["xdot", "A", "B"]),
                       "f and its Jacobians A = ∂f/∂x, B = ∂f/∂τ",
                       [xi, ti], [("xdot", _shape(nx), "f(x, τ)"), ("A", _shape(nx, nx), "∂f/∂x"),
                                  ("B", _shape(nx, nv), "∂f/∂τ")]))

    # frames: one Function for the poses, one per reference for the Jacobians; an output per frame
    fr = _frames(model, frames)
    names = [function_name(model.frame_names[f]) for f in fr]
    if len(set(names)) != len(names):  # two frame names that differ only in non-word characters
        names = [f"{n}_{f}" for n, f in zip(names, fr)]
    poses, jacs = [], {r: [] for r in refs}
    bodies = sp.body_data(model, q)
    world = world_poses(bodies, *local_transforms(bodies, q))
    for f in fr:
        for r in refs:
            J, W_R_F, W_p_F = jacobian_expr(model, bodies, world, f, r)
            jacs[r].append(J)
        poses.append(ca.vertcat(ca.horzcat(W_R_F, W_p_F), ca.DM([[0.0, 0.0, 0.0, 1.0]])))
    if fr:
        specs.append(_Spec(ca.Function("frame_poses", [q], poses, ["q"], [f"H_{n}" for n in names]),
                           "pose W_H_F of each frame in the world (homogeneous 4×4: rotation, position in m)",
                           [qi], [(f"H_{n}", _shape(4, 4), f"frame {model.frame_names[f]!r}")
                                  for n, f in zip(names, fr)]))
        for r in refs:
            specs.append(_Spec(ca.Function(f"frame_jacobians_{r}", [q], jacs[r], ["q"], [f"J_{n}" for n in names]),
                               f"frame Jacobians, reference {r!r}: the frame twist (linear m/s, angular rad/s) is J v",
                               [qi], [(f"J_{n}", _shape(6, nv), f"frame {model.frame_names[f]!r}")
                                      for n, f in zip(names, fr)]))
    return specs


# --- README ----------------------------------------------------------------------------


def _conventions(model) -> list[str]:
    nq, nv = model.nq, model.nv
    lines = ["## Conventions", "",
             "SI units throughout: m, rad, kg, s, N, N m. Gravity (world frame): "
             f"({', '.join(f'{g:.6g}' for g in model.gravity)}) m/s².", ""]
    if model.base == "free":
        lines += [f"* q ({nq}) = [p (3): base position in the world, m; quaternion (4) **w x y z** of the base "
                  "orientation (base → world); joint positions (rad or m)]. The quaternion is normalised "
                  "inside every function, so derivatives with respect to its four entries are those of "
                  "the normalised map (orthogonal to q's quaternion).",
                  f"* v ({nv}) = [base twist in the **base frame**, (linear V (3) m/s, angular Ω (3) rad/s); "
                  "joint rates]. v is not q̇: the base's q̇ is T(q) v below.",
                  "* tau (nv): generalized forces; the first 6 are a base wrench (force N, torque N m) in the "
                  "base frame at its origin (zero for an unactuated, floating base), then joint torques/forces.",
                  "* State x = (q, v), nx = nq + nv. q̇ = T(q) v: ṗ = R(quat) V, "
                  "quaṫ = ½ quat ⊗ (0, Ω) (quaternion kinematics, Hamilton product, with the state's own "
                  "quaternion: the norm of quat is constant along exact solutions; renormalise after each "
                  "step of a discrete integrator), joints: q̇ = v.",
                  "* `A = ∂f/∂x`: its quaternion columns are derivatives with respect to the four raw "
                  "entries of quat at the given state (of the normalised map inside M, b, g, aba, and of "
                  "the linear quaternion kinematics); a linearisation in the nv-dimensional tangent space "
                  "of the base composes them with T(q)."]
    elif model.base == "planar":
        lines += [f"* q ({nq}) = [x, y (m), θ (rad): the base in the world's xy plane; joint positions].",
                  f"* v ({nv}) = [base twist in the **base frame**: (Vx, Vy) m/s, Ω rad/s; joint rates].",
                  "* tau (nv): generalized forces; the first 3 a planar base wrench (Fx, Fy N, torque N m) in "
                  "the base frame, then joint torques/forces.",
                  "* State x = (q, v), nx = nq + nv. q̇ = T(q) v: (ẋ, ẏ) = R(θ) (Vx, Vy), θ̇ = Ω, "
                  "joints q̇ = v."]
    else:
        lines += [f"* q ({nq}): joint positions (rad or m), fixed base; v ({nv}) = q̇: joint rates; "
                  "tau (nv): joint torques/forces.",
                  "* State x = (q, v), nx = nq + nv; q̇ = v."]
    lines += ["* Equations of motion: M(q) v̇ + b(q, v) + g(q) = τ (the thesis' M u̇ + b + g = Sᵀτ, with "
              "τ = Sᵀτ_actuators the full generalized force).",
              "* Twists and wrenches are (linear, angular) 6-vectors. Frame Jacobians map v to the frame's "
              "twist: reference `body` — in the frame's own axes at its origin; `world` — the spatial "
              "twist in world axes at the world origin; `world_aligned` — the velocity of the frame origin "
              "and the angular velocity, in world axes.",
              "* Shapes: vectors are column vectors (n, 1) in CasADi; matrices are dense in value "
              "(structural zeros may be stored sparse: use `full()` in Python or MATLAB).", ""]
    return lines


def _readme(model, specs, fmt, lib, frames) -> str:
    lines = [f"# {model.name}: {EQUATIONS_MARK}", "",
             f"Model `{model.name}`, {model.base} base: nq = {model.nq}, nv = {model.nv}, "
             f"{model.nbodies} bodies, total mass {model.total_mass:.6g} kg.", ""]
    if fmt == "casadi":
        lines += ["Each function is a serialized CasADi Function (`<name>.casadi`). Load it with",
                  "", "```python", "import casadi", "M = casadi.Function.load('M.casadi')",
                  "print(M(q))  # or M(q=q)['M']", "```", "", "```matlab",
                  "import casadi.*", "M = Function.load('M.casadi');", "full(M(q))", "```", ""]
    else:
        lines += [f"All functions are generated C (CasADi's code generator) in `{lib}.c` / `{lib}.h`. "
                  f"Build the shared library `lib{lib}.so` with `sh build.sh` (`CC` and `CFLAGS` may be set; "
                  "default `cc -O2`), then", "", "```python", "import casadi",
                  f"M = casadi.external('M', './lib{lib}.so')", "```", "",
                  "or call the C API directly (see the header: `<name>(arg, res, iw, w, mem)`, with the "
                  "`<name>_work` sizes and `<name>_sparsity_in/out`). The code grows with the model "
                  "(the Jacobians of f dominate): for a 30-body model, 14 MB of C that `CFLAGS=-O1 sh build.sh` "
                  "compiles in minutes.", ""]
    lines += _conventions(model)
    if frames:
        lines += ["## Frames", "", "| output suffix | frame | on body | position in body (m) |", "|---|---|---|---|"]
        for suffix, f in frames:
            body = model.body_names[int(model.frame_bodies[f])]
            p = ", ".join(f"{c:.6g}" for c in model.frame_translations[f])
            lines.append(f"| `{suffix}` | {model.frame_names[f]} | {body} | ({p}) |")
        lines.append("")
    lines += ["## Functions", ""]
    for s in specs:
        name = s.function.name()
        where = f"`{name}.casadi`" if fmt == "casadi" else f"`{name}` in `{lib}.c`"
        lines += [f"### {name}", "", f"{s.summary}. File: {where}.", "", "| | name | shape | meaning |",
                  "|---|---|---|---|"]
        lines += [f"| in | `{n}` | {sh} | {m} |" for n, sh, m in s.inputs]
        lines += [f"| out | `{n}` | {sh} | {m} |" for n, sh, m in s.outputs]
        lines.append("")
    return "\n".join(lines)


# --- writing -----------------------------------------------------------------------------

_BUILD_SH = """#!/bin/sh
# Build lib{lib}.so from {lib}.c with the system's C compiler (CC, CFLAGS may be set).
set -e
cd "$(dirname "$0")"
${{CC:-cc}} ${{CFLAGS:--O2}} -fPIC -shared {lib}.c -o lib{lib}.so -lm
echo "built $(pwd)/lib{lib}.so"
"""


def library_name(model) -> str:
    """The C file stem of ``model``'s export: ``locodyn_<model name>``."""
    return function_name("locodyn", model.name)


def _write(folder, model, specs, fmt, frames) -> list[str]:
    """Write the files into ``folder`` (existing, empty); returns their names."""
    lib = library_name(model)
    names = []
    if fmt == "casadi":
        for s in specs:
            s.function.save(os.path.join(folder, s.function.name() + ".casadi"))
            names.append(s.function.name() + ".casadi")
    else:
        gen = ca.CodeGenerator(lib + ".c", {"with_header": True, "with_mem": False})
        for s in specs:
            gen.add(s.function)
        gen.generate(folder + os.sep)  # the prefix: <folder>/<lib>.c and .h
        path = os.path.join(folder, "build.sh")
        with open(path, "w", encoding="utf-8") as fh:
            fh.write(_BUILD_SH.format(lib=lib))
        os.chmod(path, os.stat(path).st_mode | stat.S_IXUSR | stat.S_IXGRP | stat.S_IXOTH)
        names += [lib + ".c", lib + ".h", "build.sh"]
    with open(os.path.join(folder, "README.md"), "w", encoding="utf-8") as fh:
        fh.write(_readme(model, specs, fmt, lib, frames))
        fh.write("\n")
    names.append("README.md")
    return sorted(names)


def export(model, folder, format: str = "casadi", reference: str = "all", frames=None) -> ExportResult:
    """Write ``model``'s equations into ``folder``; return what was written.

    Args:
        model: a :class:`locodyn.Model`.
        folder: the output folder; created (with its parents) if missing. An existing folder
            must be empty or an earlier export, which is replaced as a whole once the new one is
            complete; any other existing folder, or a file, is refused.
        format: ``"casadi"`` (one ``<name>.casadi`` per Function, for ``casadi.Function.load``)
            or ``"c"`` (``locodyn_<model>.c``, ``.h`` and ``build.sh``).
        reference: frame-Jacobian reference ``"body"``, ``"world"``, ``"world_aligned"`` or
            ``"all"`` (one Function per reference).
        frames: names or indices of the frames to export (None: all the model's frames).

    Functions (see the README written with them): ``M``, ``g``, ``b`` (Coriolis and
    centrifugal, without gravity), ``nle`` (= b + g), ``rnea``, ``aba``, ``dynamics``
    (ẋ = f(x, τ), x = (q, v)), ``dynamics_jacobians`` (f, ∂f/∂x, ∂f/∂τ), ``frame_poses``,
    ``frame_jacobians_<reference>``.

    Raises:
        ValueError: unknown format or reference. NotADirectoryError: ``folder`` is a file.
        FileExistsError: ``folder`` holds other files.
        OSError: the folder cannot be written (nothing is left behind).
    """
    t0 = time.perf_counter()
    if format not in FORMATS:
        raise ValueError(f"format: expected one of {list(FORMATS)}, found {format!r}")
    folder = checked_folder(folder)
    specs = build_functions(model, reference=reference, frames=frames)
    fr = _frames(model, frames)
    frame_outputs = [(s_name[2:], f) for (s_name, _, _), f in zip(specs[-1].outputs, fr)] if fr else []
    with atomic_folder(folder) as tmp:
        names = _write(tmp, model, specs, format, frame_outputs)
    return ExportResult(folder=folder, format=format, files=[os.path.join(folder, n) for n in names],
                        functions=[s.function.name() for s in specs], seconds=time.perf_counter() - t0)


__all__ = ["EXPORT_REFERENCES", "FORMATS", "ExportResult", "build_functions", "export", "library_name"]
