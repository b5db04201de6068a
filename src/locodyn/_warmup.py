"""First-run compilation: which kernels of a job are missing from Numba's cache, and compiling some
of them in a worker process while the caller compiles the others.

Numba compiles a kernel on its first call and caches the machine code next to the sources
(``cache=True``); later runs load it in milliseconds. On a fresh install the first run of
``locodyn run`` compiles four large kernels one after the other (measured on the project's 2-core
machine: aba about 20 s, crba 9 s, rnea 6 s, forward kinematics 4 s). They do not depend on each
other, so on a machine with two cores or more the heaviest is compiled by a worker process
(``python -m locodyn._warmup JOB ...``) into the same cache while this process compiles the rest;
the caller waits for the worker just before its first call of that kernel, which then loads from
the cache. If the worker fails or the cache is not writable, the caller compiles the kernel itself
on that call, as it would have anyway: the worker only saves time, it is never needed.

The cache look-up reads Numba's cache index (private API, stable since Numba 0.49); if that ever
fails, every job counts as cached and nothing is started.
"""

from __future__ import annotations

import atexit
import importlib
import os
import subprocess
import sys

#: job name → (module, kernel) whose cache entry the job's first call needs, and the measured
#: compile time on the project's 2-core machine (s), used to split the jobs between processes
JOBS = {
    "aba": ("locodyn.algorithms.aba", "aba_kernel", 20.0),
    "crba": ("locodyn.algorithms.crba", "crba_kernel", 9.0),
    "rnea": ("locodyn.algorithms.rnea", "rnea_kernel", 6.0),
    "forward_kinematics": ("locodyn.algorithms.kinematics", "_fk", 4.0),
    # the simulator's articulated solve (the stage's heaviest callee), for models without / with
    # added inertia
    "hybrid": ("locodyn.algorithms.locomotion", "hybrid_into", 13.0),
    "hybrid_added": ("locodyn.algorithms.locomotion", "hybrid_into", 13.0),
}


def _kernel(job: str):
    module, name, _ = JOBS[job]
    return getattr(importlib.import_module(module), name)


def is_cached(job: str) -> bool:
    """True when Numba's cache holds machine code of ``job``'s kernel for this machine (for the
    current source of its file); True as well when the cache cannot be read."""
    kernel = _kernel(job)
    try:
        index = kernel._cache._cache_file._load_index()
        magic = kernel.targetctx.codegen().magic_tuple()
    except Exception:  # noqa: BLE001 — a private API: if it changes, assume cached (print nothing)
        return True
    return any(key[1] == magic for key in index)


def missing(jobs) -> list[str]:
    """The jobs among ``jobs`` whose kernels are not in the cache yet, in the order given."""
    return [job for job in jobs if not is_cached(job)]


def split(jobs) -> tuple[list[str], list[str]]:
    """(for this process, for a worker): a longest-first split of ``jobs`` into two groups of
    about equal compile time; the worker gets the group of the heaviest job."""
    ours, theirs, t_ours, t_theirs = [], [], 0.0, 0.0
    for job in sorted(jobs, key=lambda j: -JOBS[j][2]):
        if t_theirs <= t_ours:
            theirs.append(job)
            t_theirs += JOBS[job][2]
        else:
            ours.append(job)
            t_ours += JOBS[job][2]
    return ours, theirs


class Worker:
    """A worker process compiling ``jobs`` into the cache; :meth:`wait` before the first call of
    one of them. A context manager: leaving it ends the process if it still runs."""

    def __init__(self, jobs):
        self.jobs = list(jobs)
        package_parent = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
        env = dict(os.environ)
        env["PYTHONPATH"] = package_parent + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
        self.process = subprocess.Popen([sys.executable, "-m", "locodyn._warmup", *self.jobs], env=env,
                                        stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                        stderr=subprocess.DEVNULL)

    def wait(self) -> bool:
        """Wait for the worker; True when it compiled every job."""
        return self.process.wait() == 0

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self.process.poll() is None:
            self.process.kill()
            self.process.wait()
        return False


def compile_jobs(jobs) -> None:
    """Call each job once on a small built-in model: its kernel compiles (or loads) for the
    argument types every model shares (int64 and float64 C arrays, float64 state vectors; the
    simulator's System and Work named tuples)."""
    import numpy as np

    import locodyn as ld

    model = ld.load("snake3d", n_links=2)
    q, v = model.neutral(), np.zeros(model.nv)
    calls = {"aba": lambda: ld.aba(model, q, v, v), "crba": lambda: ld.crba(model, q),
             "rnea": lambda: ld.rnea(model, q, v, v), "forward_kinematics": lambda: ld.forward_kinematics(model, q),
             "hybrid": lambda: _hybrid(model), "hybrid_added": lambda: _hybrid(
                 model.with_added_inertia({"link_0": np.eye(6)}))}
    for job in jobs:
        calls[job]()


def _hybrid(model) -> None:
    """One call of the simulator's articulated solve on ``model`` at q = 0, v = 0, with the
    argument types of :func:`locodyn.sim.stage.articulated_stage` (no gait, no forces)."""
    import numpy as np

    from locodyn.algorithms.kinematics import local_transforms_into
    from locodyn.algorithms.locomotion import hybrid_into
    from locodyn.sim import stage
    from locodyn.sim.simulate import _forces, _system

    nj = model.nv - model.nv_base
    zeros = np.zeros(nj)
    bound, _ = _forces(model, ())
    sys = _system(model, None, (), np.zeros(nj, dtype=np.bool_), bound, zeros, zeros, zeros, zeros)
    w = stage.make_work(model.nq, model.nv, model.nbodies, 0, 0, model.kernel_added is not None)
    # the local transforms by the kernel's pure-Python code (compiling nothing but the solve here)
    local_transforms_into.py_func(sys.ints, sys.reals, model.neutral(), w.P_R_B, w.P_p_B)
    hybrid_into(sys.ints, sys.reals, sys.gravity, w.P_R_B, w.P_p_B, w.v, w.qdd_in, w.tau_in, sys.imposed, w.no_fext,
                w.qdd, w.tau, w.wrenches, w.scratch, sys.added)


#: workers started ahead of their rollout by :func:`start_early`, by job
_early: dict = {}


def _rollout_job(added: bool):
    """The worker job a first compiled rollout needs ("hybrid" or "hybrid_added"), or None when
    no worker helps: the rollout is cached already, the job's kernel too, or one core only."""
    from locodyn.sim.rollout import rollout_kernel

    if rollout_kernel.signatures or (os.cpu_count() or 1) < 2:
        return None
    job = "hybrid_added" if added else "hybrid"
    try:
        index = rollout_kernel._cache._cache_file._load_index()
        magic = rollout_kernel.targetctx.codegen().magic_tuple()
        cached = any(key[1] == magic for key in index)
    except Exception:  # noqa: BLE001 — a private API: if it changes, compile as usual
        cached = True
    if cached or not missing([job]):
        return None
    return job


def start_early(added: bool) -> None:
    """Start the worker of a coming first rollout now (a model ``added`` inertia or not), so that
    it compiles while the caller builds its gait and forces; :func:`prepare_rollout` then waits
    for this one instead of starting its own. Does nothing when no worker is needed."""
    job = _rollout_job(added)
    if job is not None and job not in _early:
        _early[job] = Worker([job])


@atexit.register
def _end_early_workers() -> None:
    """End the early workers whose rollout never came (an error before simulate)."""
    for worker in _early.values():
        worker.__exit__(None, None, None)
    _early.clear()


def prepare_rollout(sys, w, added: bool, first_pieces) -> None:
    """Before the first compiled rollout of this process: when its kernel is not in the cache,
    compile the articulated solve (``hybrid_into``, the stage's heaviest callee) in a worker
    process (or wait for the one :func:`start_early` started) while this one compiles
    ``first_pieces`` (callables that compile the rollout's other separately compiled callees:
    the group step, the gait program, the kinematics, the force program, the record and the step
    helpers), then wait for the worker so that the rollout's compilation loads all of them from
    the cache and compiles only the stage and the loop.

    The stage's sub-stages are inlined into it at Numba's IR level, so their own compiled forms
    would be of no use to it: the pieces call the kernels the sub-stages call. Measured on the
    project's 2-core machine (load about 1): the worker's solve takes 14 s with its start-up,
    the pieces about as long here, the stage and the loop then 9 s."""
    job = "hybrid_added" if added else "hybrid"
    worker = _early.pop(job, None)
    if worker is None:
        job = _rollout_job(added)
        if job is None:
            return
        worker = Worker([job])
    with worker:
        for piece in first_pieces:
            piece()
        worker.wait()


if __name__ == "__main__":
    unknown = [job for job in sys.argv[1:] if job not in JOBS]
    if unknown:
        sys.exit(f"locodyn._warmup: unknown job(s) {unknown}; known: {sorted(JOBS)}")
    compile_jobs(sys.argv[1:])
