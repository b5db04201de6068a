"""First-run compilation: which kernels of a job are missing from Numba's cache, and compiling some
of them in a worker process while the caller compiles the others.

Numba compiles a kernel on its first call and caches the machine code next to the sources
(``cache=True``); later runs load it in milliseconds. On a fresh install the first run of
``locodyn run`` compiles four large kernels one after the other (measured on the project's 2-core
machine: aba about 20 s, crba 9 s, rnea 6 s, forward kinematics 4 s). They do not depend on each
other, so on a machine with two cores or more the heaviest is compiled by a worker process
(``python -m locodyn._warmup JOB ...``) into the same cache while this process compiles the rest;
the caller waits for the worker just before its first call of that kernel, which then loads from
the cache. A first rollout's smaller kernels (the record, the kinematics, the group step…) are
shared by name: the caller compiles them from the first, the worker from the last once its own
jobs are done, each taking a piece by creating its claim file (:class:`Claims`), until they
meet. If the worker fails or the cache is not writable, the caller compiles the kernel itself on
that call, as it would have anyway: the worker only saves time, it is never needed.

The cache look-up reads Numba's cache index (private API, stable since Numba 0.49); if that ever
fails, every job counts as cached and nothing is started.
"""

from __future__ import annotations

import atexit
import importlib
import os
import shutil
import subprocess
import sys
import tempfile
import time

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
    # the rollout's other callees (sim/simulate.py: rollout_pieces), shared with the caller by
    # claims, last first, for models without / with added inertia (the record's key kernel)
    "pieces": ("locodyn.sim.stage", "record", 12.0),
    "pieces_added": ("locodyn.sim.stage", "record", 12.0),
}
#: the environment variable naming a worker's claims directory
CLAIMS_ENV = "LOCODYN_WARMUP_CLAIMS"
#: jobs a worker does after the ones its caller waits for, each only if it claims it first: the
#: caller takes one while it would otherwise wait, the worker after its marker :data:`READY`
AFTER_READY = ("forward_kinematics",)
#: the claim a worker creates once its caller need not wait any longer
READY = "ready"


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


class Claims:
    """Pieces of work shared by two processes: :meth:`take` creates the piece's claim file in
    ``directory`` (atomically, ``O_CREAT | O_EXCL``) and says whether this process got it; the
    other one then skips it. Without a directory every piece is taken (nothing is shared)."""

    def __init__(self, directory):
        self.directory = directory

    def take(self, name: str) -> bool:
        if self.directory is None:
            return True
        try:
            os.close(os.open(os.path.join(self.directory, name), os.O_CREAT | os.O_EXCL | os.O_WRONLY))
        except FileExistsError:
            return False
        except OSError:  # the directory is gone (the caller ended): nothing is left to share
            return False
        return True


class Worker:
    """A worker process compiling ``jobs`` into the cache; :meth:`wait` before the first call of
    one of them. ``claims``: its :class:`Claims` of the shared pieces (a fresh directory, removed
    on leaving). A context manager: leaving it ends the process if it still runs."""

    def __init__(self, jobs):
        self.jobs = list(jobs)
        self.claims = Claims(tempfile.mkdtemp(prefix="locodyn-warmup-"))
        package_parent = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
        env = dict(os.environ)
        env["PYTHONPATH"] = package_parent + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
        env[CLAIMS_ENV] = self.claims.directory
        self.process = subprocess.Popen([sys.executable, "-m", "locodyn._warmup", *self.jobs], env=env,
                                        stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                        stderr=subprocess.DEVNULL)

    def wait(self) -> bool:
        """Wait for the worker; True when it compiled every job."""
        return self.process.wait() == 0

    def running(self) -> bool:
        """True while the worker process runs."""
        return self.process.poll() is None

    def ready(self) -> bool:
        """True once the worker has done the jobs its caller waits for (:data:`READY`), or
        ended."""
        return not self.running() or os.path.exists(os.path.join(self.claims.directory, READY))

    def wait_ready(self) -> None:
        """Wait until :meth:`ready` (polled every 10 ms): the worker may still compile its
        :data:`AFTER_READY` jobs after that."""
        while not self.ready():
            time.sleep(0.01)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self.process.poll() is None:
            self.process.kill()
            self.process.wait()
        shutil.rmtree(self.claims.directory, ignore_errors=True)
        return False


def compile_jobs(jobs) -> None:
    """Call each job once on a small built-in model: its kernel compiles (or loads) for the
    argument types every model shares (int64 and float64 C arrays, float64 state vectors; the
    simulator's System and Work named tuples)."""
    import numpy as np

    import locodyn as ld

    model = ld.load("snake3d", n_links=2)
    q, v = model.neutral(), np.zeros(model.nv)
    immersed = model.with_added_inertia({"link_0": np.eye(6)})
    claims = Claims(os.environ.get(CLAIMS_ENV))
    calls = {"aba": lambda: ld.aba(model, q, v, v), "crba": lambda: ld.crba(model, q),
             "rnea": lambda: ld.rnea(model, q, v, v), "forward_kinematics": lambda: ld.forward_kinematics(model, q),
             "hybrid": lambda: _hybrid(model), "hybrid_added": lambda: _hybrid(immersed),
             "pieces": lambda: _pieces(model, claims), "pieces_added": lambda: _pieces(immersed, claims)}
    for job in jobs:
        if job in AFTER_READY:
            # the caller waits no longer; the job is this process's only if the caller has not
            # taken it meanwhile
            claims.take(READY)
            if not claims.take(job):
                continue
        calls[job]()
    claims.take(READY)


def _small_system(model):
    """(System, Work) of a simulate of ``model`` without gait, forces or constraints: the argument
    types of every rollout's stage (the same named tuples of int64 and float64 C arrays)."""
    import numpy as np

    from locodyn.sim import stage
    from locodyn.sim.simulate import _forces, _system

    nj = model.nv - model.nv_base
    zeros = np.zeros(nj)
    bound, _ = _forces(model, ())
    sys = _system(model, None, (), np.zeros(nj, dtype=np.bool_), bound, zeros, zeros, zeros, zeros)
    return sys, stage.make_work(model.nq, model.nv, model.nbodies, 0, 0, model.kernel_added is not None)


def _pieces(model, claims) -> None:
    """The rollout's pieces (:func:`locodyn.sim.simulate.rollout_pieces`, with the argument types
    of a first rollout), from the last: each one not claimed by the caller yet, until it meets one
    that is (the caller compiles the rest, from the first)."""
    import numpy as np

    from locodyn.sim.integrators import tableau
    from locodyn.sim.simulate import output_arrays, rollout_pieces

    sys, w = _small_system(model)
    times = np.array([0.0, 1e-3])
    q0, v0 = model.neutral(), np.zeros(model.nv)
    pieces = rollout_pieces(sys, w, q0, v0, times, output_arrays(model, 2), tableau("rk4"), False)
    for name, piece in reversed(pieces):
        if not claims.take(name):
            break
        piece()


def _hybrid(model) -> None:
    """One call of the simulator's articulated solve on ``model`` at q = 0, v = 0, with the
    argument types of :func:`locodyn.sim.stage.articulated_stage` (no gait, no forces)."""
    from locodyn.algorithms.kinematics import local_transforms_into
    from locodyn.algorithms.locomotion import hybrid_into

    sys, w = _small_system(model)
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


def _worker_jobs(job: str, outputs: bool) -> list[str]:
    """A first rollout's worker jobs: its articulated solve ``job``, its share of the rollout's
    pieces, then, when the caller draws the run (``outputs``) and that kernel is not cached, the
    forward kinematics (:data:`AFTER_READY`: the worker's while the caller compiles the rollout,
    or the caller's if it would otherwise wait)."""
    jobs = [job, "pieces_added" if job == "hybrid_added" else "pieces"]
    if outputs and missing(["forward_kinematics"]):
        jobs.append("forward_kinematics")
    return jobs


def start_early(added: bool, outputs: bool = False) -> None:
    """Start the worker of a coming first rollout now (a model ``added`` inertia or not), so that
    it compiles while the caller builds its model, gait and forces; :func:`prepare_rollout` then
    waits for this one instead of starting its own. ``outputs``: the caller draws the run
    afterwards (``locodyn run``): the worker compiles the forward kinematics too. Does nothing
    when no worker is needed, or when one for the same solve was started already."""
    job = _rollout_job(added)
    if job is not None and job not in _early:
        _early[job] = Worker(_worker_jobs(job, outputs))


#: workers still compiling their AFTER_READY jobs once their rollout has started
_finishing: list = []


@atexit.register
def _end_early_workers() -> None:
    """End the early workers whose rollout never came (an error before simulate), and those
    still compiling their :data:`AFTER_READY` jobs."""
    for worker in [*_early.values(), *_finishing]:
        worker.__exit__(None, None, None)
    _early.clear()
    _finishing.clear()


def prepare_rollout(sys, w, added: bool, pieces) -> None:
    """Before the first compiled rollout of this process: when its kernel is not in the cache,
    compile the articulated solve (``hybrid_into``, the stage's heaviest callee) in a worker
    process (or wait for the one :func:`start_early` started) while this one compiles the
    ``pieces`` ((name, call) pairs that compile the rollout's other separately compiled callees:
    the force program, the group step, the gait program, the kinematics, the record and the step
    helpers: :func:`locodyn.sim.simulate.rollout_pieces`) from the first, and the worker, once
    its solve is done, from the last (each piece taken by its claim); then wait for the worker,
    so that the rollout's compilation loads all of them from the cache and compiles only the
    stage and the loop. The worker's :data:`AFTER_READY` jobs (the drawing's forward kinematics)
    are not waited for: this process takes them if the worker is still busy once its pieces are
    done, else the worker compiles them while this process compiles the rollout (it is ended at
    exit).

    The stage's sub-stages are inlined into it at Numba's IR level, so their own compiled forms
    would be of no use to it: the pieces call the kernels the sub-stages call."""
    job = "hybrid_added" if added else "hybrid"
    worker = _early.pop(job, None)
    if worker is None:
        job = _rollout_job(added)
        if job is None:
            return
        worker = Worker(_worker_jobs(job, False))
    try:
        for name, piece in pieces:
            if worker.claims.take(name):
                piece()
        # still waiting for the worker: take its AFTER_READY jobs meanwhile
        for name in AFTER_READY:
            if name in worker.jobs and not worker.ready() and worker.claims.take(name):
                _compile_after_ready(name)
        worker.wait_ready()
    except BaseException:
        worker.__exit__(None, None, None)
        raise
    if worker.running():
        # it compiles an AFTER_READY job while this process compiles the rollout
        _finishing.append(worker)
    else:
        worker.__exit__(None, None, None)


def _compile_after_ready(job: str) -> None:
    """Compile an :data:`AFTER_READY` job in this process, on the worker's small model (this
    process has no claims directory of its own: the job is compiled unconditionally)."""
    compile_jobs([job])


if __name__ == "__main__":
    unknown = [job for job in sys.argv[1:] if job not in JOBS]
    if unknown:
        sys.exit(f"locodyn._warmup: unknown job(s) {unknown}; known: {sorted(JOBS)}")
    compile_jobs(sys.argv[1:])
