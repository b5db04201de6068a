"""First-run compilation (locodyn._warmup): the cache look-up, the split between processes, the
worker that fills Numba's cache, and the note of ``locodyn info --timings``.

A fresh cache is a fresh NUMBA_CACHE_DIR in a subprocess (this process's kernels are already
compiled or loaded)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from locodyn import _warmup, cli
from locodyn.cli import main

#: the jobs of `locodyn info --timings` (the others are the simulator's, see test_simulator_worker)
ALL_JOBS = list(cli.RUN_ALGORITHMS)


def _python(code: str, cache_dir) -> str:
    """stdout of ``code`` run by this interpreter with Numba's cache in ``cache_dir``."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache_dir))
    return subprocess.run([sys.executable, "-c", code], env=env, check=True, capture_output=True, text=True,
                          timeout=600).stdout


def test_split_balances_the_measured_compile_times():
    ours, theirs = _warmup.split(ALL_JOBS)
    assert sorted(ours + theirs) == sorted(ALL_JOBS)
    assert "aba" in theirs  # the heaviest goes to the worker
    cost = {j: _warmup.JOBS[j][2] for j in ALL_JOBS}
    # longest-first greedy on two bins: the larger bin is at most the smaller plus the largest job
    t_ours, t_theirs = sum(cost[j] for j in ours), sum(cost[j] for j in theirs)
    assert abs(t_ours - t_theirs) <= max(cost.values())
    assert _warmup.split([]) == ([], [])
    assert _warmup.split(["rnea"]) == ([], ["rnea"])


def test_a_fresh_cache_misses_every_job_and_a_used_one_none(tmp_path):
    code = f"from locodyn import _warmup; print(_warmup.missing({ALL_JOBS!r}))"
    assert _python(code, tmp_path / "fresh").strip() == repr(ALL_JOBS)
    # this process has called every kernel through the suite's imports or loads them on demand
    _warmup.compile_jobs(ALL_JOBS)
    assert _warmup.missing(ALL_JOBS) == []


def test_worker_fills_the_cache(tmp_path):
    cache = tmp_path / "cache"
    code = ("from locodyn import _warmup\n"
            "with _warmup.Worker(['forward_kinematics']) as w:\n"
            "    print(w.wait())\n"
            f"print(_warmup.missing({ALL_JOBS!r}))")
    out = _python(code, cache).split("\n")
    assert out[0] == "True"
    assert out[1] == repr([j for j in ALL_JOBS if j != "forward_kinematics"])
    # a new process finds the worker's machine code in the cache
    check = "from locodyn import _warmup; print(_warmup.is_cached('forward_kinematics'))"
    assert _python(check, cache).strip() == "True"


def test_worker_rejects_unknown_jobs(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "locodyn._warmup", "crba", "jacobian"], capture_output=True,
                          text=True, env=dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path)), timeout=600)
    assert proc.returncode == 1
    assert "unknown job(s) ['jacobian']" in proc.stderr


class _FakeWorker:
    """Stands for _warmup.Worker: records the jobs and the waits (nothing is compiled)."""

    started: list = []

    def __init__(self, jobs):
        self.jobs = list(jobs)
        self.waits = 0
        self.claims = _warmup.Claims(None)  # every piece is the caller's
        _FakeWorker.started.append(self)

    def wait(self):
        self.waits += 1
        return True

    def running(self):
        return False

    def ready(self):
        return True

    def wait_ready(self):
        self.waits += 1

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


@pytest.mark.parametrize("cold", [[], ["aba"], ALL_JOBS])
def test_timings_print_the_note_and_hand_the_heaviest_kernels_to_a_worker(monkeypatch, capsys, tmp_path, cold):
    monkeypatch.setattr(_warmup, "missing", lambda jobs: [j for j in jobs if j in cold])
    monkeypatch.setattr(_warmup, "Worker", _FakeWorker)
    monkeypatch.setattr(os, "cpu_count", lambda: 2)
    _FakeWorker.started = []
    assert main(["info", "arm7", "--timings", "--out", str(tmp_path), "--calls", "2"]) == 0
    err = capsys.readouterr().err
    assert (cli.COMPILING_NOTE in err) == bool(cold)
    if len(cold) > 1:
        (worker,) = _FakeWorker.started
        assert worker.jobs == _warmup.split(cold)[1] and worker.waits >= 1
    else:
        assert _FakeWorker.started == []  # one kernel or none: nothing to share
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert set(summary["timings"]) == set(cli.RUN_ALGORITHMS)


#: the rollout's separately compiled callees that a first simulate compiles ahead of it, in this
#: process (sim/simulate.py: _first_pieces) or in the worker (hybrid_into): (module, kernel)
PIECES = (("locodyn.sim.stage", "record"), ("locodyn.sim.integrators", "combine"),
          ("locodyn.sim.integrators", "stage_point"), ("locodyn.sim.integrators", "next_step"),
          ("locodyn.sim.integrators", "base_exp"), ("locodyn.sim.integrators", "base_dexp_inverse"),
          ("locodyn.gaits.program", "evaluate_program"), ("locodyn.algorithms.kinematics", "local_transforms_into"),
          ("locodyn.algorithms.locomotion", "hybrid_into"))


@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="the worker needs a second core")
def test_simulator_worker_fills_the_cache_with_the_articulated_stage(tmp_path):
    """A first simulate hands the articulated solve to a worker (prepare_rollout) and loads it
    from the cache: its kernel is cached afterwards, and the rollout agrees with a second, warm
    run bit for bit. Every piece compiled ahead of the rollout was compiled for the very argument
    types the rollout passes: each has one signature in the cache (a second one would mean the
    rollout compiled it again)."""
    code = f"""
import importlib
import numpy as np, locodyn as ld
from locodyn import _warmup
model = ld.load("snake3d", n_links=3, gravity=(0, 0, 0))
gait = ld.gaits.serpenoid(positions=np.arange(model.nv - 6) * 0.1, wavelength=1.0, frequency=1.0, amplitude=0.3)
assert _warmup.missing(["hybrid"]) == ["hybrid"]
tr = ld.simulate(model, model.neutral(), np.full(model.nv, 0.1), duration=0.01, dt=1e-3, gait=gait)
assert _warmup.missing(["hybrid"]) == []
for module, name in {PIECES!r}:
    kernel = getattr(importlib.import_module(module), name)
    print(name, len(kernel._cache._cache_file._load_index()))
print(repr(tr.q[-1].tolist()))
"""
    first = _python(code, tmp_path).strip().split("\n")
    second = _python(code.replace('assert _warmup.missing(["hybrid"]) == ["hybrid"]', ""), tmp_path).strip().split("\n")
    assert first[-1] == second[-1]
    assert first[:-1] == [f"{name} 1" for _, name in PIECES]


def test_a_scenario_starts_the_worker_before_its_gait_and_the_rollout_waits_for_it(monkeypatch):
    """start_early (called by the scenario runner once the model is built) starts the worker of
    the first rollout; prepare_rollout then waits for that worker instead of starting one."""
    monkeypatch.setattr(_warmup, "_rollout_job", lambda added: "hybrid_added" if added else "hybrid")
    monkeypatch.setattr(_warmup, "Worker", _FakeWorker)
    monkeypatch.setattr(_warmup, "_early", {})
    _FakeWorker.started = []
    _warmup.start_early(False)
    _warmup.start_early(False)  # once per job
    (worker,) = _FakeWorker.started
    assert worker.jobs == ["hybrid", "pieces"] and worker.waits == 0
    compiled = []
    _warmup.prepare_rollout(None, None, False, [("record", lambda: compiled.append(1))])
    assert _FakeWorker.started == [worker] and worker.waits == 1 and compiled == [1]
    assert _warmup._early == {}
    # without an early worker, prepare_rollout starts its own
    _warmup.prepare_rollout(None, None, True, [])
    assert [w.jobs for w in _FakeWorker.started] == [["hybrid", "pieces"], ["hybrid_added", "pieces_added"]]


class _BusyWorker(_FakeWorker):
    """A worker still compiling its solve when the caller's pieces are done, ready after
    ``busy`` polls, and still running its AFTER_READY job afterwards when ``finishing``."""

    def __init__(self, jobs, claims, busy, finishing):
        super().__init__(jobs)
        self.claims, self.busy, self.finishing, self.ended = claims, busy, finishing, False

    def ready(self):
        return self.busy == 0

    def wait_ready(self):
        self.waits += 1
        self.busy = 0

    def running(self):
        return self.finishing

    def __exit__(self, *exc):
        self.ended = True
        return False


@pytest.mark.parametrize("busy, finishing", [(1, False), (0, True), (0, False)])
def test_the_caller_takes_the_drawing_kinematics_only_while_it_would_wait(monkeypatch, tmp_path, busy, finishing):
    """After its pieces, prepare_rollout compiles the AFTER_READY forward kinematics itself when
    the worker is not ready yet (its claim then stops the worker's); a ready worker keeps it and
    is not waited for: one still running it is kept to the end of the process, not killed."""
    worker = _BusyWorker(["hybrid", "pieces", "forward_kinematics"], _warmup.Claims(str(tmp_path)), busy, finishing)
    compiled = []
    monkeypatch.setattr(_warmup, "_early", {"hybrid": worker})
    monkeypatch.setattr(_warmup, "_finishing", [])
    monkeypatch.setattr(_warmup, "_compile_after_ready", compiled.append)
    _warmup.prepare_rollout(None, None, False, [("record", lambda: compiled.append("record"))])
    assert compiled == (["record", "forward_kinematics"] if busy else ["record"])
    # the claim is the caller's exactly when it compiled the job
    assert (tmp_path / "forward_kinematics").exists() == bool(busy)
    assert worker.waits == 1
    assert _warmup._finishing == ([worker] if finishing else []) and worker.ended != finishing


@pytest.mark.parametrize("caller_took_it", [False, True])
def test_a_worker_marks_ready_before_the_drawing_kinematics_and_skips_it_if_claimed(tmp_path, caller_took_it):
    """A worker marks READY before its AFTER_READY job and compiles it into the cache only if
    the caller has not claimed it first."""
    claims = tmp_path / "claims"
    claims.mkdir()
    if caller_took_it:
        (claims / "forward_kinematics").touch()
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"), **{_warmup.CLAIMS_ENV: str(claims)})
    subprocess.run([sys.executable, "-m", "locodyn._warmup", "forward_kinematics"], env=env, check=True, timeout=600)
    assert (claims / _warmup.READY).exists()
    code = "from locodyn import _warmup; print(_warmup.missing(['forward_kinematics']))"
    assert _python(code, tmp_path / "cache").strip() == ("['forward_kinematics']" if caller_took_it else "[]")


def test_claims_give_each_piece_to_one_process(tmp_path):
    """Two Claims on one directory (the caller's and its worker's): each name is taken once, by
    the first to ask; without a directory every piece is taken; a removed directory takes none."""
    ours, theirs = _warmup.Claims(str(tmp_path)), _warmup.Claims(str(tmp_path))
    assert ours.take("record") and not theirs.take("record")
    assert theirs.take("group_step") and not ours.take("group_step")
    assert _warmup.Claims(None).take("record")
    assert not _warmup.Claims(str(tmp_path / "gone")).take("record")


def test_the_cli_starts_the_worker_with_the_drawing_kinematics_before_the_model(monkeypatch, tmp_path):
    """``locodyn run`` on a cold cache starts the first rollout's worker from the scenario's spec,
    before the model is built (its added inertia read from the spec), with the forward kinematics
    the drawing needs; the runner's own start_early then finds it started."""
    started = []
    monkeypatch.setattr(_warmup, "_rollout_job", lambda added: "hybrid_added" if added else "hybrid")
    monkeypatch.setattr(_warmup, "missing", lambda jobs: list(jobs))
    monkeypatch.setattr(_warmup, "Worker", _FakeWorker)
    monkeypatch.setattr(_warmup, "_early", {})
    monkeypatch.setattr(cli, "_rollout_cold", lambda: True)
    from locodyn.scenarios import build

    class Built(BaseException):
        """Ends the run once the model is to be built (nothing to simulate here)."""

    def build_model(spec):
        started.append([w.jobs for w in _FakeWorker.started])
        raise Built

    monkeypatch.setattr(build, "build_model", build_model)
    monkeypatch.setattr("locodyn.scenarios.runner.build_model", build_model)
    _FakeWorker.started = []
    with pytest.raises(Built):
        main(["run", "eel_swimming", "--out", str(tmp_path / "eel"), "--quiet"])
    assert started == [[["hybrid_added", "pieces_added", "forward_kinematics"]]]


@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="the worker needs a second core")
def test_the_workers_pieces_are_the_ones_a_rollout_loads(tmp_path):
    """The worker's share of the rollout's pieces (job "pieces", compiled on its own small
    model) has the argument types a rollout passes: after it, a first simulate of another
    model compiles none of the pieces again (each keeps one signature in the cache)."""
    code = f"""
import importlib
import numpy as np, locodyn as ld
from locodyn import _warmup
with _warmup.Worker(["pieces"]) as worker:
    assert worker.wait()
compiled = []
from numba.core import event
class Listener(event.Listener):
    def on_start(self, e):
        compiled.append(e.data["dispatcher"].py_func.__name__)
    def on_end(self, e):
        pass
event.register("numba:compile", Listener())
model = ld.load("snake3d", n_links=3, gravity=(0, 0, -9.81))
ld.simulate(model, model.neutral(), np.zeros(model.nv), duration=0.002, dt=1e-3)
print(sorted(set(compiled)))
for module, name in {PIECES!r}:
    kernel = getattr(importlib.import_module(module), name)
    print(name, len(kernel._cache._cache_file._load_index()))
"""
    out = _python(code, tmp_path).strip().split("\n")
    assert out[1:] == [f"{name} 1" for _, name in PIECES]
    pieces = {name for _, name in PIECES if name != "hybrid_into"}
    assert pieces.isdisjoint(eval(out[0])), out[0]


def test_the_spec_says_whether_the_model_will_carry_added_inertia():
    """has_added_inertia (read from the spec before any model is built, to pick the first run's
    worker job) agrees with the model build_model then builds, for every built-in scenario and a
    model immersed through environment.fluid_density."""
    from locodyn.scenarios import Scenario, builtin_names
    from locodyn.scenarios.build import build_model, has_added_inertia

    specs = [Scenario.builtin(name).spec for name in builtin_names()]
    specs.append(Scenario.resolve("snake3d", ["environment.fluid_density=1000.0"]).spec)
    answers = [(has_added_inertia(spec), build_model(spec).kernel_added is not None) for spec in specs]
    assert all(said == built for said, built in answers), answers
    assert any(said for said, _ in answers) and not all(said for said, _ in answers)
