"""The ``locodyn`` command.

``locodyn list``         the built-in scenarios, a line each.
``locodyn run SCENARIO`` simulate a scenario (a built-in name or a ``.toml`` file,
                         :mod:`locodyn.scenarios`) and write its results (trajectory, summary,
                         plots, animation, viewer.html) into ``DIR`` (default ``locodyn-out/NAME``),
                         atomically.
``locodyn info MODEL``   print the tree of a model (bodies, joints, masses, nq, nv, frames);
                         with ``--timings``, a summary (mass, nq/nv, condition number of M(q),
                         per-call timings of the algorithms), also written to ``DIR/summary.json``
                         with ``--out DIR``.
``locodyn export MODEL --format casadi|c|urdf|mjcf --out DIR``
                         write the model's equations (CasADi Functions or C code, with a
                         README) for model-based control (:mod:`locodyn.symbolic.exporter`),
                         or the model with its geometry as URDF or MJCF for other tools
                         (:mod:`locodyn.model.export_files`).
``locodyn verify MODEL`` the model's invariant checks as a table (:mod:`locodyn.verify`); exit 1
                         if one fails.
``locodyn bench``        run the benchmarks/ scripts of a source checkout, their tables.

MODEL is a built-in model name (``locodyn.model.builtin``) or a path to a URDF file. Errors in
the input (a malformed model or scenario, a missing file, an unknown name, a bad argument) print
one line ``locodyn: error: ...`` on stderr, without a traceback, and exit with code 2; nothing is
written. A run that fails (the integration diverges) exits with code 1, an interrupted one with
130; neither leaves results behind. A model that loads with repairs
(:class:`locodyn.ModelWarning`) prints one line ``locodyn: warning: ...`` per repair on stderr.
"""

from __future__ import annotations

import argparse
import ast
import contextlib
import json
import os
import sys
import tempfile
import time
import warnings

import numpy as np

import locodyn
from locodyn import _warmup
from locodyn.errors import ModelError
from locodyn.model.joints import JOINT_TYPES

#: Exit code of every input error (argparse's own code for bad arguments).
EXIT_INPUT_ERROR = 2
#: Exit code of a run that failed (the integration diverged).
EXIT_RUNTIME_ERROR = 1
#: Calls timed per algorithm by ``info --timings`` (after one first, compile or cache-load, call).
DEFAULT_CALLS = 300
#: Output folder of ``run``, below the current directory, one sub-folder per scenario.
DEFAULT_OUT = "locodyn-out"

_JOINT_NAMES = {code: name for name, (code, _, _) in JOINT_TYPES.items()}


class InputError(Exception):
    """An invalid command-line input that is not a model file error (unknown model name, …)."""


# --- models -----------------------------------------------------------------------------


def _strains(B) -> str:
    """A segment's strain basis B (6, k) in words: the strain names when B selects components."""
    from locodyn.model.joints.cosserat_segment import STRAIN_NAMES

    if np.all((B == 0.0) | (B == 1.0)) and np.all(B.sum(axis=0) == 1.0):
        return "strains " + ", ".join(STRAIN_NAMES[int(np.argmax(B[:, c]))] for c in range(B.shape[1]))
    return f"strain basis B (6, {B.shape[1]})"

def _is_path(spec: str) -> bool:
    return os.path.exists(spec) or spec.lower().endswith((".urdf", ".xml")) or os.sep in spec


def _param(text: str) -> tuple:
    """``key=value`` → (key, value): value a Python literal (30, 0.5, (0, 0, -9.81)) or else text."""
    key, sep, value = text.partition("=")
    if not sep or not key.strip():
        raise InputError(f"--param {text!r}: expected key=value")
    try:
        parsed = ast.literal_eval(value.strip())
    except (ValueError, SyntaxError):
        parsed = value.strip()
    return key.strip(), parsed


def resolve_model(spec: str, base: str | None = None, params=None):
    """(model, label): the built-in model called ``spec`` or the URDF file at path ``spec``.

    ``base`` ("free", "planar", "fixed") attaches a URDF model's root link to the world (None:
    "free"); a built-in model keeps its own base, and a different ``base`` is an error.
    ``params`` ({name: value}) overrides a built-in model's parameters (``locodyn.load``).
    ``label`` names the output folder (the built-in name or the file's stem).
    """
    if _is_path(spec):
        if params:
            raise InputError(f"--param applies to built-in models, not to the URDF file {spec!r}")
        model = locodyn.load_urdf(spec, base=base or "free")
        return model, os.path.splitext(os.path.basename(spec))[0] or model.name
    names = sorted(locodyn.available_models())
    if spec not in names:
        raise InputError(f"unknown model {spec!r}: expected a path to a .urdf file or a built-in model name "
                         f"(one of {names})")
    model = locodyn.load(spec, **(params or {}))
    if base is not None and base != model.base:
        raise InputError(f"--base {base}: the built-in model {spec!r} has a {model.base} base, which it "
                         f"cannot change (--base applies to URDF files)")
    return model, spec


# --- info -------------------------------------------------------------------------------


def _vec(x) -> str:
    return "(" + ", ".join(f"{float(c):.6g}" for c in x) + ")"


def _rpy(R) -> tuple:
    """URDF roll, pitch, yaw (rad) of a rotation R = Rz(yaw) Ry(pitch) Rx(roll)."""
    pitch = float(np.arcsin(np.clip(-R[2, 0], -1.0, 1.0)))
    # + 0.0 prints −0 as 0
    return float(np.arctan2(R[2, 1], R[2, 2])) + 0.0, pitch + 0.0, float(np.arctan2(R[1, 0], R[0, 0])) + 0.0


def _shape(g) -> str:
    """The kind and sizes of a geometry, in words."""
    if g.kind in ("sphere", "disc"):
        return f"{g.kind} radius {g.radius:.6g} m"
    if g.kind in ("cylinder", "capsule"):
        return f"{g.kind} radius {g.radius:.6g} m, length {g.length:.6g} m"
    if g.kind == "box":
        return f"box size {_vec(g.size)} m"
    text = f"mesh {g.mesh!r} scale {_vec(g.mesh_scale)}"
    return text + (f", bounding box {_vec(g.size)} m" if g.mesh_bounds is not None else f" ({g.mesh_note})")


def describe(model) -> list[str]:
    """The lines printed by ``locodyn info``: sizes, the tree indented by depth, named frames,
    the geometries (each with its body, role, shape, sizes and placement in the body frame)."""
    lines = [
        f"model: {model.name}",
        f"base: {model.base}",
        f"total mass: {model.total_mass:.6g} kg",
        f"nq: {model.nq}",
        f"nv: {model.nv}",
        f"bodies: {model.nbodies}",
        "tree:",
    ]
    depth = np.zeros(model.nbodies, dtype=int)
    children = {i: [] for i in range(-1, model.nbodies)}
    for i, par in enumerate(model.parents):
        children[int(par)].append(i)
        depth[i] = 0 if par < 0 else depth[par] + 1
    # depth-first, so each body is printed under its parent
    stack = list(reversed(children[-1]))
    while stack:
        i = stack.pop()
        indent = "  " * (int(depth[i]) + 1)
        if model.parents[i] < 0:
            joint = f"base joint {model.base}"
        else:
            jtype = _JOINT_NAMES[int(model.joint_types[i])]
            # a one-dof joint moves along its axis; a ball joint has none
            axis = f" axis {_vec(model.axes[i])}" if model.arrays["joint_nv"][i] == 1 else ""
            segment = next((s for s in model.segments if s.body == i), None)
            if segment is not None:
                # a Cosserat segment: its length, strain basis and reference strain
                axis = (f" length {segment.length:.6g} m, {_strains(segment.basis)}, reference strain "
                        f"{_vec(segment.reference_strain)}")
            joint = f"joint {model.joint_names[i - 1]!r} {jtype}{axis}"
        lines.append(f"{indent}{model.body_names[i]}  [{joint}]  mass {model.masses[i]:.6g} kg")
        stack.extend(reversed(children[i]))
    own = set(model.body_names)
    frames = [f for f, name in enumerate(model.frame_names) if name not in own]
    lines.append("frames:" if frames else "frames: (none)")
    for f in frames:
        body = model.body_names[int(model.frame_bodies[f])]
        lines.append(f"  {model.frame_names[f]}  on {body!r} at {_vec(model.frame_translations[f])} m")
    lines.append("geometries:" if model.geometries else "geometries: (none)")
    for g in model.geometries:
        body = model.body_names[g.body]
        link = f" (from link {g.link!r})" if g.link != body else ""
        lines.append(f"  {g.name}  on {body!r}{link}: {g.role} {_shape(g)}, at {_vec(g.p_BG)} m, "
                     f"rpy {_vec(_rpy(g.R_BG))} rad")
    return lines


def _cmd_info(args) -> int:
    model, _ = resolve_model(args.model, args.base)
    if args.timings:
        return _timings(model, args)
    if args.out is not None:
        raise InputError("--out applies to --timings (info prints the tree on stdout)")
    print("\n".join(describe(model)))
    return 0


# --- run --------------------------------------------------------------------------------


def _time(fn, calls: int) -> dict:
    """First-call time (Numba compile or cache load) and mean time of ``calls`` more calls (s)."""
    t0 = time.perf_counter()
    fn()
    first = time.perf_counter() - t0
    t0 = time.perf_counter()
    for _ in range(calls):
        fn()
    return {"first_call_s": first, "mean_call_s": (time.perf_counter() - t0) / calls, "calls": calls}


#: the algorithms ``run`` times (crba first; on a first run the worker's kernels last)
RUN_ALGORITHMS = ("crba", "rnea", "aba", "forward_kinematics")
#: the note printed on stderr when kernels are missing from Numba's cache
COMPILING_NOTE = "locodyn: compiling kernels (first run only)…"


def summarize(model, seed: int = 0, calls: int = DEFAULT_CALLS) -> dict:
    """The ``run`` summary of ``model`` at a random state drawn with ``seed``.

    Keys: model, base, total_mass_kg, nq, nv, nbodies, seed, q (the configuration, nq),
    mass_matrix_condition_number (2-norm condition number of M(q)), timings
    ({rnea, crba, aba, forward_kinematics} → first_call_s, mean_call_s, calls), locodyn_version.

    On a first run (kernels missing from Numba's cache) it prints :data:`COMPILING_NOTE` on
    stderr and, with two cores or more, compiles part of the kernels in a worker process
    (:mod:`locodyn._warmup`); a first call then includes the wait for that worker.

    Raises:
        ModelError: M(q) is not positive definite (a massless body on a moving joint).
    """
    rng = np.random.default_rng(seed)
    q = model.random_configuration(rng)
    v, a, tau = (rng.normal(size=model.nv) for _ in range(3))
    cold = _warmup.missing(RUN_ALGORITHMS)
    if cold:
        print(COMPILING_NOTE, file=sys.stderr, flush=True)
    ours, theirs = _warmup.split(cold) if len(cold) > 1 and (os.cpu_count() or 1) > 1 else (cold, [])
    with contextlib.ExitStack() as stack:
        worker = stack.enter_context(_warmup.Worker(theirs)) if theirs else None
        calls_of = {"crba": lambda: locodyn.crba(model, q), "rnea": lambda: locodyn.rnea(model, q, v, a),
                    "aba": lambda: locodyn.aba(model, q, v, tau),
                    "forward_kinematics": lambda: locodyn.forward_kinematics(model, q)}
        timings = {}
        # crba first (a singular M stops the run), then this process's kernels, then the worker's
        order = ["crba"] + [n for n in RUN_ALGORITHMS if n != "crba" and n not in theirs] + \
            [n for n in RUN_ALGORITHMS if n != "crba" and n in theirs]
        for name in order:
            if name in theirs:
                worker.wait()  # its kernel then loads from the cache (or compiles here if it failed)
            timings[name] = _time(calls_of[name], calls)
            if name == "crba":
                M = locodyn.crba(model, q)
                try:
                    np.linalg.cholesky(M)
                except np.linalg.LinAlgError:
                    raise ModelError(f"model {model.name!r}: the mass matrix M(q) is not positive definite "
                                     f"(a massless body on a moving joint?); forward dynamics is undefined") from None
    return {
        "model": model.name,
        "base": model.base,
        "total_mass_kg": model.total_mass,
        "nq": model.nq,
        "nv": model.nv,
        "nbodies": model.nbodies,
        "seed": seed,
        "q": q.tolist(),
        "mass_matrix_condition_number": float(np.linalg.cond(M)),
        "timings": {k: timings[k] for k in ("rnea", "crba", "aba", "forward_kinematics")},
        "locodyn_version": locodyn.__version__,
    }


def write_json_atomic(path: str, data: dict) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder and os.replace,
    so ``path`` is either the old file or the complete new one; the temporary file is removed
    on any error."""
    folder = os.path.dirname(path) or "."
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=".summary-", suffix=".json.tmp")
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes the file private; give it the usual mode
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            json.dump(data, fh, indent=2, allow_nan=False)
            fh.write("\n")
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise


def _missing_folders(folder: str) -> list[str]:
    """The folders that ``os.makedirs(folder)`` would create, deepest first."""
    missing = []
    folder = os.path.abspath(folder)
    while not os.path.exists(folder):
        missing.append(folder)
        folder = os.path.dirname(folder)
    return missing


def _cmd_list(args) -> int:
    from locodyn.scenarios import Scenario, builtin_names

    names = builtin_names()
    width = max(len(n) for n in names)
    for name in names:
        print(f"{name:<{width}s}  {Scenario.builtin(name).spec.description}")
    return 0


def _cmd_run(args) -> int:
    """``run SCENARIO``: validate, simulate (progress on stderr), write the results atomically."""
    from locodyn.scenarios import Scenario, ScenarioError, builtin_names, is_scenario_path
    from locodyn.scenarios.outputs import prepare_out

    sets = list(args.set)
    if args.duration is not None:
        sets.append(f"duration={args.duration!r}")
    if args.dt is not None:
        sets.append(f"integrator.dt={args.dt!r}")
    try:
        if not is_scenario_path(args.scenario) and args.scenario in locodyn.available_models() and \
                args.scenario not in builtin_names():
            raise ScenarioError(f"unknown scenario {args.scenario!r}: it is a model; run one of the built-in "
                                f"scenarios (`locodyn list`) or a .toml file, or see the model's timings with "
                                f"'locodyn info {args.scenario} --timings'")
        scenario = Scenario.resolve(args.scenario, sets)
    except ScenarioError as err:
        raise InputError(str(err)) from None
    if args.print_config:
        sys.stdout.write(scenario.to_toml())
        return 0
    out = args.out if args.out is not None else os.path.join(DEFAULT_OUT, scenario.spec.name)
    try:
        prepare_out(out)
    except FileExistsError as err:
        raise InputError(str(err)) from None
    cold = _rollout_cold()
    if cold and not args.quiet:
        print(COMPILING_ROLLOUT_NOTE, file=sys.stderr, flush=True)
    if cold:
        # a first run: the rollout's articulated solve, the drawing's kinematics and a share of
        # the rollout's smaller kernels compile in a worker on the second core from now on, while
        # this process builds the model and the gait (locodyn._warmup)
        from locodyn.scenarios.build import has_added_inertia

        _warmup.start_early(has_added_inertia(scenario.spec), outputs=True)
    try:
        result = scenario.run(progress=not args.quiet)
    except ScenarioError as err:
        raise InputError(str(err)) from None
    except RuntimeError as err:
        raise RunFailed(str(err)) from None
    names = result.save(out)
    s = result.summary
    if not args.quiet:
        for note in result.notes:
            print(f"locodyn: note: {note}", file=sys.stderr)
        d = s["net_displacement_m"]
        print(f"scenario: {s['scenario']} (model {s['model']}, {s['duration_s']:g} s, {s['integrator']} "
              f"dt {s['dt_s']:g} s, {s['steps']} steps in {s['wall_time_s']:.2f} s)")
        print(f"net displacement of the CoM: ({d[0]:.4g}, {d[1]:.4g}, {d[2]:.4g}) m; mean speed "
              f"{s['mean_speed_m_s']:.4g} m/s over the {s['mean_speed_over']}")
        print(f"heading change {s['heading_change_rad']:.4g} rad; base rotation {s['rotation_angle_rad']:.4g} rad")
        cot = "n/a" if s["cost_of_transport"] is None else f"{s['cost_of_transport']:.4g}"
        print(f"joint work {s['joint_work_J']:.4g} J; cost of transport {cot}; peak torque "
              f"{s['peak_torque_N_m']:.4g} N m, RMS {s['rms_torque_N_m']:.4g} N m")
        print(f"energy balance residual max {s['energy_residual_max_J']:.3g} J "
              f"({s['energy_residual_relative']:.3g} of the work)")
        print(f"wrote {', '.join(names)} into {out}")
    return 0


#: the note printed on stderr when the rollout kernel is missing from Numba's cache
COMPILING_ROLLOUT_NOTE = "locodyn: compiling the simulation kernel (first run only, about a minute)…"


def _rollout_cold() -> bool:
    """True when the compiled rollout is not in Numba's cache yet (private API: False if unreadable)."""
    from locodyn.sim.rollout import rollout_kernel

    try:
        index = rollout_kernel._cache._cache_file._load_index()
        magic = rollout_kernel.targetctx.codegen().magic_tuple()
    except Exception:  # noqa: BLE001
        return False
    return not any(key[1] == magic for key in index)


class RunFailed(Exception):
    """A scenario whose integration failed (exit code 1)."""


def _timings(model, args) -> int:
    """``info MODEL --timings``: print the summary; with ``--out DIR`` also write DIR/summary.json."""
    out = args.out
    if out is None:
        _print_timings(summarize(model, seed=args.seed, calls=args.calls), args)
        return 0
    if os.path.exists(out) and not os.path.isdir(out):
        raise InputError(f"--out {out!r}: expected a folder, found a file")
    summary = summarize(model, seed=args.seed, calls=args.calls)
    # write first, so that a failed write prints nothing but the error
    path = os.path.join(out, "summary.json")
    created = _missing_folders(out)
    try:
        os.makedirs(out, exist_ok=True)
        write_json_atomic(path, summary)
    except BaseException:
        for folder in created:  # deepest first; leave no empty folder behind
            try:
                os.rmdir(folder)
            except OSError:
                break
        raise
    _print_timings(summary, args)
    print(f"wrote {path}")
    return 0


def _print_timings(summary, args) -> None:
    t = summary["timings"]
    print(f"model: {summary['model']} (base {summary['base']})")
    print(f"total mass: {summary['total_mass_kg']:.6g} kg")
    print(f"nq: {summary['nq']}  nv: {summary['nv']}  bodies: {summary['nbodies']}")
    print(f"cond M(q) (seed {args.seed}): {summary['mass_matrix_condition_number']:.6g}")
    print(f"timings over {args.calls} calls (first call = compile or cache load):")
    for name, rec in t.items():
        mean_us, first_ms = rec["mean_call_s"] * 1e6, rec["first_call_s"] * 1e3
        print(f"  {name:<20s} {mean_us:10.2f} us/call   first call {first_ms:9.2f} ms")


# --- export -------------------------------------------------------------------------


def _cmd_export(args) -> int:
    model, _ = resolve_model(args.model, args.base, dict(_param(p) for p in args.param))
    if args.format in ("urdf", "mjcf"):
        return _export_model(model, args)
    from locodyn.symbolic.exporter import export  # imports CasADi: only for this command

    try:
        result = export(model, args.out, format=args.format, reference=args.reference)
    except ValueError as err:
        raise InputError(str(err)) from None
    print(f"model: {model.name} (base {model.base}, nq {model.nq}, nv {model.nv}, bodies {model.nbodies})")
    print(f"functions: {', '.join(result.functions)}")
    print(f"wrote {len(result.files)} files ({args.format}) into {result.folder}")
    print(f"export time: {result.seconds:.2f} s")
    return 0


def _export_model(model, args) -> int:
    """``export MODEL --format urdf|mjcf``: the model with its geometry, for other tools."""
    from locodyn.model.export_files import export_model

    try:
        result = export_model(model, args.out, args.format)
    except ValueError as err:
        raise InputError(str(err)) from None
    print(f"model: {model.name} (base {model.base}, nq {model.nq}, nv {model.nv}, bodies {model.nbodies}, "
          f"{len(model.geometries)} shapes)")
    print(f"wrote {', '.join(os.path.basename(f) for f in result.files)} ({args.format}) into {result.folder}")
    return 0


# --- verify, bench ----------------------------------------------------------------------


def _cmd_verify(args) -> int:
    """``verify MODEL``: the invariant checks as a table; exit 1 if one fails."""
    model, _ = resolve_model(args.model, args.base, dict(_param(p) for p in args.param))
    from locodyn.verify import table, verify

    if not args.no_rollout and _rollout_cold():
        print(COMPILING_ROLLOUT_NOTE, file=sys.stderr, flush=True)
    rows = verify(model, states=args.states, seed=args.seed, rollout=not args.no_rollout)
    print(f"model: {model.name} (base {model.base}, nq {model.nq}, nv {model.nv}, bodies {model.nbodies}); "
          f"{args.states} random states, seed {args.seed}")
    print("\n".join(table(rows)))
    failed = [r.name for r in rows if not r.ok]
    if failed:
        print(f"locodyn: error: verify: {len(failed)} check(s) failed: {', '.join(failed)}", file=sys.stderr)
        return EXIT_RUNTIME_ERROR
    return 0


#: the benchmark scripts ``locodyn bench`` runs (benchmarks/NAME.py of a source checkout), and
#: whether each takes --quick
BENCHMARKS = {"rigid": True, "locomotion": True, "environment": True, "hu2009": False}


def benchmarks_folder() -> str | None:
    """The ``benchmarks/`` folder of the source checkout this locodyn runs from, or of the current
    folder; None when there is none (an installed package has no benchmarks)."""
    here = os.path.dirname(os.path.abspath(__file__))
    for folder in (os.path.join(here, "..", "..", "benchmarks"), os.path.join(os.getcwd(), "benchmarks")):
        if os.path.isfile(os.path.join(folder, "rigid.py")):
            return os.path.normpath(folder)
    return None


def _cmd_bench(args) -> int:
    """``bench [NAME ...]``: run the benchmark scripts, their tables on stdout; their JSON results
    go to a temporary folder unless ``--save`` (then benchmarks/results/, the committed ones)."""
    import subprocess

    folder = benchmarks_folder()
    if folder is None:
        raise InputError("bench: no benchmarks/ folder found (locodyn bench runs the benchmarks of a source "
                         "checkout: run it from the repository, or from an editable install)")
    names = args.names or list(BENCHMARKS)
    unknown = [n for n in names if n not in BENCHMARKS]
    if unknown:
        raise InputError(f"bench: unknown benchmark {unknown[0]!r}; expected one of {list(BENCHMARKS)}")
    results = None if args.save else tempfile.mkdtemp(prefix="locodyn-bench-")
    failed = []
    for name in names:
        cmd = [sys.executable, os.path.join(folder, f"{name}.py")]
        if args.quick and BENCHMARKS[name]:
            cmd.append("--quick")
        if results is not None:
            cmd += ["--json", os.path.join(results, f"{name}.json")]
        print(f"== {name}: {' '.join(os.path.basename(c) if c == cmd[1] else c for c in cmd[1:])}", flush=True)
        if subprocess.run(cmd).returncode != 0:
            failed.append(name)
    if results is not None:
        print(f"results (JSON) in {results}; --save writes them to {os.path.join(folder, 'results')}")
    if failed:
        print(f"locodyn: error: bench: {', '.join(failed)} failed", file=sys.stderr)
        return EXIT_RUNTIME_ERROR
    return 0


# --- entry point ------------------------------------------------------------------------


def _positive_int(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, found {text!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, found {text!r}")
    return n


class _Parser(argparse.ArgumentParser):
    """argparse, with its errors on one line: ``locodyn: error: <command>: <what> (see --help)``."""

    def error(self, message):
        command = self.prog.removeprefix("locodyn").strip()
        where = f"{command}: " if command else ""
        self.exit(EXIT_INPUT_ERROR, f"locodyn: error: {where}{message} (see '{self.prog} --help')\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="locodyn",
        description="Locomotion dynamics of bio-inspired mobile multibody systems.",
    )
    parser.add_argument("--version", action="version", version=f"locodyn {locodyn.__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    model_help = "a built-in model name (snake3d, arm7, cat, satellite, ...) or a path to a .urdf file"
    base_help = "how a URDF model's root link is attached to the world (default: free)"

    lst = sub.add_parser("list", help="list the built-in scenarios, a line each")
    lst.set_defaults(func=_cmd_list)

    run = sub.add_parser("run", help="simulate a scenario; write trajectory, summary, plots, animation, viewer.html "
                         "into DIR")
    run.add_argument("scenario", metavar="SCENARIO",
                     help="a built-in scenario name (locodyn list) or a path to a .toml scenario file")
    run.add_argument("--out", metavar="DIR", help=f"output folder (default: {DEFAULT_OUT}/NAME); an existing one "
                     "must be empty or an earlier run's, which is replaced")
    run.add_argument("--duration", type=float, metavar="S", help="simulated time (s), overrides duration")
    run.add_argument("--dt", type=float, metavar="S", help="time step (s), overrides integrator.dt")
    run.add_argument("--set", metavar="KEY=VALUE", action="append", default=[],
                     help="override a scenario key (dotted, value in TOML), e.g. --set gait.amplitude=0.5 "
                          "(repeatable)")
    run.add_argument("--print-config", action="store_true",
                     help="print the resolved scenario as TOML (which run accepts back) and exit")
    run.add_argument("--quiet", action="store_true", help="print nothing but errors")
    run.set_defaults(func=_cmd_run)

    info = sub.add_parser("info", help="print the tree of a model: bodies, joints, masses, nq, nv, frames, geometry; "
                          "--timings: the algorithms' timings")
    info.add_argument("model", metavar="MODEL", help=model_help)
    info.add_argument("--base", choices=("free", "planar", "fixed"), help=base_help)
    info.add_argument("--timings", action="store_true",
                      help="print mass, nq/nv, cond M(q) and per-call timings of rnea, crba, aba, forward kinematics")
    info.add_argument("--out", metavar="DIR", help="with --timings: also write DIR/summary.json")
    info.add_argument("--seed", type=int, default=0, help="with --timings: seed of the random state (default: 0)")
    info.add_argument("--calls", type=_positive_int, default=DEFAULT_CALLS,
                      help=f"with --timings: timed calls per algorithm (default: {DEFAULT_CALLS})")
    info.set_defaults(func=_cmd_info)

    exp = sub.add_parser("export", help="write the model's equations (CasADi Functions or C code), or the model "
                         "itself (URDF, MJCF), into DIR")
    exp.add_argument("model", metavar="MODEL", help=model_help)
    exp.add_argument("--format", choices=("casadi", "c", "urdf", "mjcf"), required=True,
                     help="casadi: .casadi files for casadi.Function.load; c: C code with build.sh; "
                          "urdf, mjcf: the model with its geometry (MuJoCo's MJCF), for other tools")
    exp.add_argument("--out", metavar="DIR", required=True,
                     help="output folder (created; an existing one must be empty or an earlier export)")
    exp.add_argument("--reference", choices=("body", "world", "world_aligned", "all"), default="all",
                     help="frame Jacobian reference(s) (default: all three)")
    exp.add_argument("--base", choices=("free", "planar", "fixed"), help=base_help)
    exp.add_argument("--param", metavar="KEY=VALUE", action="append", default=[],
                     help="a built-in model's parameter, e.g. --param n_links=30 (repeatable)")
    exp.set_defaults(func=_cmd_export)

    ver = sub.add_parser("verify", help="check the model's invariants (M symmetric positive definite, "
                         "ABA∘RNEA, energy and momentum of a free rollout, Pinocchio and MuJoCo where installed); "
                         "exit 1 if one fails")
    ver.add_argument("model", metavar="MODEL", help=model_help)
    ver.add_argument("--base", choices=("free", "planar", "fixed"), help=base_help)
    ver.add_argument("--param", metavar="KEY=VALUE", action="append", default=[],
                     help="a built-in model's parameter, e.g. --param n_links=30 (repeatable)")
    ver.add_argument("--states", type=_positive_int, default=5, help="random states checked (default: 5)")
    ver.add_argument("--seed", type=int, default=0, help="seed of the random states (default: 0)")
    ver.add_argument("--no-rollout", action="store_true",
                     help="skip the free rollout (its kernel compiles once per machine, about a minute)")
    ver.set_defaults(func=_cmd_verify)

    bench = sub.add_parser("bench", help="run the benchmarks/ tables of a source checkout (timings against "
                           "Pinocchio and MuJoCo)")
    bench.add_argument("names", metavar="NAME", nargs="*", help=f"benchmarks to run (default: all of "
                       f"{', '.join(BENCHMARKS)})")
    bench.add_argument("--quick", action="store_true", help="short smoke runs (the scripts' --quick)")
    bench.add_argument("--save", action="store_true",
                       help="write the results to benchmarks/results/ (default: a temporary folder)")
    bench.set_defaults(func=_cmd_bench)
    return parser


def _error_text(err: BaseException) -> str:
    if isinstance(err, OSError) and err.strerror:
        return f"{err.filename}: {err.strerror}" if err.filename else err.strerror
    return " ".join(str(err).split("\n"))


def _show_warning(message, category, filename, lineno, file=None, line=None):
    """One line ``locodyn: warning: …`` on stderr (Python's default adds the source line)."""
    print(f"locodyn: warning: {_error_text(message) if isinstance(message, Warning) else message}",
          file=sys.stderr if file is None else file)


def main(argv=None) -> int:
    """Run the ``locodyn`` command with ``argv`` (default: sys.argv[1:]); return the exit code."""
    with warnings.catch_warnings():
        warnings.showwarning = _show_warning
        return _main(argv)


def _main(argv) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exit_:  # --help, --version (0) and argument errors (2, already printed)
        return exit_.code if isinstance(exit_.code, int) else (0 if exit_.code is None else EXIT_INPUT_ERROR)
    try:
        return args.func(args)
    except BrokenPipeError:  # stdout closed early (locodyn info … | head): stop quietly
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        except (OSError, ValueError, AttributeError):
            pass
        return 1
    except (ModelError, InputError, OSError) as err:
        print(f"locodyn: error: {_error_text(err)}", file=sys.stderr)
        return EXIT_INPUT_ERROR
    except RunFailed as err:
        print(f"locodyn: error: run: {_error_text(err)}", file=sys.stderr)
        return EXIT_RUNTIME_ERROR
    except KeyboardInterrupt:
        print("locodyn: interrupted", file=sys.stderr)
        return 130


__all__ = ["describe", "main", "resolve_model", "summarize", "write_json_atomic"]
