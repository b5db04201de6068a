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
    argument types every model shares (int64 and float64 C arrays, float64 state vectors)."""
    import numpy as np

    import locodyn as ld

    model = ld.load("snake3d", n_links=2)
    q, v = model.neutral(), np.zeros(model.nv)
    calls = {"aba": lambda: ld.aba(model, q, v, v), "crba": lambda: ld.crba(model, q),
             "rnea": lambda: ld.rnea(model, q, v, v), "forward_kinematics": lambda: ld.forward_kinematics(model, q)}
    for job in jobs:
        calls[job]()


if __name__ == "__main__":
    unknown = [job for job in sys.argv[1:] if job not in JOBS]
    if unknown:
        sys.exit(f"locodyn._warmup: unknown job(s) {unknown}; known: {sorted(JOBS)}")
    compile_jobs(sys.argv[1:])
