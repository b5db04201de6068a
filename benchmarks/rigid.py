"""Rigid-body benchmark: locodyn against Pinocchio, in the same process, on the same inputs.

    python benchmarks/rigid.py [--quick] [--json PATH]

For three models (benchmarks/_models.py: a 14-DoF wheeled biped, a 35-DoF 3D snake, a fixed
7-DoF arm) it prints, side by side:

* single-call latency (µs) of rnea, crba, aba, both libraries called from Python;
* batched throughput on 1024 states (µs per state): locodyn's batched call (``prange`` over
  ``numba.get_num_threads()`` threads) against a Python loop over Pinocchio;
* the time to build the symbolic twin (``locodyn.symbolic``, CasADi SX Functions);
* locodyn's cold (empty Numba cache: the jit compile time) and warm start-up, each in a fresh
  subprocess: import + load a URDF + first calls.

Ratios are locodyn time / Pinocchio time (below 1: locodyn is faster). Results go to
benchmarks/results/rigid.json. Nothing here is a test: the targets are printed, never asserted.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import textwrap
import time
import timeit

import numba
import numpy as np
import pinocchio as pin

import locodyn as ld

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _models import CRBA_CONVENTIONS, MODELS, build_pair, check_agreement, random_inputs  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_JSON = os.path.join(HERE, "results", "rigid.json")
BATCH = 1024
SEED = 20240611
ALGORITHMS = ("rnea", "crba", "aba")
#: targets on locodyn / Pinocchio time ratios; batch: ≥ 3× Pinocchio's loop throughput
SINGLE_TARGETS = {"snake": 1.0, "biped": 1.5}
BATCH_TARGET = 1.0 / 3.0
WARM_START_TARGET_S = 2.0
#: the batch rows are timed in this many passes over the three models, tens of seconds apart,
#: each side keeping its best pass: the parallel call needs the second core, which other tenants
#: of a shared machine take for seconds to minutes at a time (one pass measures their load)
BATCH_PASSES = 3


# --- timing ----------------------------------------------------------------------------


def _calls_for(f, budget_s: float) -> int:
    """Number of calls of ``f`` that take about ``budget_s`` seconds (at least 1)."""
    n = 1
    while True:
        t = timeit.timeit(f, number=n)
        if t >= budget_s / 4 or n >= 1 << 22:
            return max(1, int(n * budget_s / max(t, 1e-9)))
        n *= 4


def compare(f_ours, f_peer, repeat: int, budget_s: float) -> tuple[float, float]:
    """(ours, peer) seconds per call: min over ``repeat`` rounds, the two timed alternately in
    each round so that both see the same load on a shared machine."""
    f_ours(), f_peer()  # warm-up (first calls, caches)
    n_ours, n_peer = _calls_for(f_ours, budget_s), _calls_for(f_peer, budget_s)
    best_ours = best_peer = float("inf")
    for _ in range(repeat):
        best_ours = min(best_ours, timeit.timeit(f_ours, number=n_ours) / n_ours)
        best_peer = min(best_peer, timeit.timeit(f_peer, number=n_peer) / n_peer)
    return best_ours, best_peer


def crba_convention(pair, qp, repeat, budget_s) -> str:
    """The faster of Pinocchio's crba conventions (:data:`CRBA_CONVENTIONS`) on ``qp``, so that
    the peer is timed at its best."""
    times = {}
    for key, conv in CRBA_CONVENTIONS.items():
        f = lambda c=conv: pin.crba(pair.pm, pair.pd, qp, c)  # noqa: E731
        n = _calls_for(f, budget_s / 2)
        times[key] = min(timeit.repeat(f, number=n, repeat=max(2, repeat // 2))) / n
    return min(times, key=times.get)


def single_calls(pair, rng, repeat, budget_s) -> dict:
    """µs per call of rnea(q, v, a), crba(q), aba(q, v, τ) for one random state, allocating
    their results and on a :class:`locodyn.Data` (``data=``)."""
    m, pm, pd = pair.model, pair.pm, pair.pd
    q, v, a, tau = random_inputs(m, rng)
    qp, vp, ap, tp = pair.q_to_pin(q), pair.v_to_pin(v), pair.v_to_pin(a), pair.v_to_pin(tau)
    conv = crba_convention(pair, qp, repeat, budget_s)
    crba_conv = CRBA_CONVENTIONS[conv]
    data = ld.Data(m)
    calls = {
        "rnea": (lambda: ld.rnea(m, q, v, a), lambda: pin.rnea(pm, pd, qp, vp, ap)),
        "crba": (lambda: ld.crba(m, q), lambda: pin.crba(pm, pd, qp, crba_conv)),
        "aba": (lambda: ld.aba(m, q, v, tau), lambda: pin.aba(pm, pd, qp, vp, tp)),
        # on a preallocated Data, as Pinocchio always is (results into data.tau, data.M, data.qdd)
        "rnea data=": (lambda: ld.rnea(m, q, v, a, data=data), lambda: pin.rnea(pm, pd, qp, vp, ap)),
        "crba data=": (lambda: ld.crba(m, q, data=data), lambda: pin.crba(pm, pd, qp, crba_conv)),
        "aba data=": (lambda: ld.aba(m, q, v, tau, data=data), lambda: pin.aba(pm, pd, qp, vp, tp)),
    }
    out = {}
    for algo, (ours, peer) in calls.items():
        t_ours, t_peer = compare(ours, peer, repeat, budget_s)
        out[algo] = {"locodyn_us": t_ours * 1e6, "pinocchio_us": t_peer * 1e6, "ratio": t_ours / t_peer}
    out["crba"]["pinocchio_convention"] = conv
    return out


def batched_calls(pair, rng, batch, repeat, budget_s) -> dict:
    """µs per state on a batch: locodyn's batched call against a Python loop over Pinocchio
    that stores each result in a preallocated array (Pinocchio's crba: upper triangle only)."""
    m, pm, pd = pair.model, pair.pm, pair.pd
    Q, V, A, T = random_inputs(m, rng, batch)
    Qp, Vp, Ap, Tp = pair.q_to_pin(Q), pair.v_to_pin(V), pair.v_to_pin(A), pair.v_to_pin(T)
    tau_out, M_out = np.empty((batch, m.nv)), np.empty((batch, m.nv, m.nv))
    conv_name = crba_convention(pair, Qp[0], repeat, budget_s)
    conv = CRBA_CONVENTIONS[conv_name]

    def loop_rnea():
        for k in range(batch):
            tau_out[k] = pin.rnea(pm, pd, Qp[k], Vp[k], Ap[k])

    def loop_crba():
        for k in range(batch):
            M_out[k] = pin.crba(pm, pd, Qp[k], conv)

    def loop_aba():
        for k in range(batch):
            tau_out[k] = pin.aba(pm, pd, Qp[k], Vp[k], Tp[k])

    calls = {
        "rnea": (lambda: ld.rnea(m, Q, V, A), loop_rnea),
        "crba": (lambda: ld.crba(m, Q), loop_crba),
        "aba": (lambda: ld.aba(m, Q, V, T), loop_aba),
    }
    out = {}
    threads = numba.get_num_threads()
    for algo, (ours, peer) in calls.items():
        t_ours, t_peer = compare(ours, peer, repeat, budget_s)
        # the same batched call on one thread: how much the parallel loop gains (or loses to
        # other processes competing for the cores)
        numba.set_num_threads(1)
        try:
            n = _calls_for(ours, budget_s)
            t_one = min(timeit.repeat(ours, number=n, repeat=repeat)) / n
        finally:
            numba.set_num_threads(threads)
        out[algo] = {"locodyn_us": t_ours / batch * 1e6, "pinocchio_us": t_peer / batch * 1e6,
                     "ratio": t_ours / t_peer, "speedup": t_peer / t_ours, "threads": threads,
                     "locodyn_1thread_us": t_one / batch * 1e6}
    out["crba"]["pinocchio_convention"] = conv_name
    return out


def best_of_passes(passes: list[dict]) -> dict:
    """One batch row per algorithm from the :func:`batched_calls` of several passes: each time
    (locodyn, Pinocchio, locodyn on one thread) the minimum over the passes, the ratio of those
    minima, and every pass's own ratio (``pass_ratios``) to show the spread."""
    out = {}
    for algo, first in passes[0].items():
        rows = [p[algo] for p in passes]
        best = dict(first)
        for key in ("locodyn_us", "pinocchio_us", "locodyn_1thread_us"):
            best[key] = min(r[key] for r in rows)
        best["ratio"] = best["locodyn_us"] / best["pinocchio_us"]
        best["speedup"] = 1.0 / best["ratio"]
        best["pass_ratios"] = [r["ratio"] for r in rows]
        out[algo] = best
    return out


def timed_rows(pairs, rng, passes, repeat, budget_s) -> tuple[dict, dict]:
    """(single, batch) rows per model, with their targets: the single calls once, the batch in
    ``passes`` passes over all the models (:func:`best_of_passes`), on the same batch each time."""
    single, batch_passes = {}, {name: [] for name in pairs}
    for k in range(passes):
        for name, pair in pairs.items():
            if k == 0:
                print(f"timing {name} (nv = {pair.model.nv}) ...", file=sys.stderr, flush=True)
                single[name] = single_calls(pair, rng, repeat, budget_s)
                for r in single[name].values():
                    r["target"] = SINGLE_TARGETS.get(name)
                    r["pass"] = None if r["target"] is None else bool(r["ratio"] <= r["target"])
            else:
                print(f"batch pass {k + 1}/{passes}: {name} ...", file=sys.stderr, flush=True)
            batch_rng = np.random.default_rng([SEED, list(MODELS).index(name)])
            batch_passes[name].append(batched_calls(pair, batch_rng, BATCH, repeat, budget_s))
    batch = {name: best_of_passes(runs) for name, runs in batch_passes.items()}
    for per in batch.values():
        for r in per.values():
            r["target"], r["pass"] = BATCH_TARGET, bool(r["ratio"] <= BATCH_TARGET)
    return single, batch


def symbolic_builds(pairs, repeat) -> dict | None:
    """ms to build each CasADi twin Function (min over ``repeat`` builds), or None if
    ``locodyn.symbolic`` cannot be imported."""
    try:
        import locodyn.symbolic as sym
    except Exception as err:  # the package is optional here: report, do not fail
        print(f"symbolic: not available ({type(err).__name__}: {err})")
        return None
    out = {}
    for name, pair in pairs.items():
        out[name] = {}
        for algo in ALGORITHMS:
            build = getattr(sym, algo)
            times = []
            for _ in range(repeat):
                t0 = time.perf_counter()
                build(pair.model)
                times.append(time.perf_counter() - t0)
            out[name][algo] = min(times) * 1e3
    return out


# --- start-up --------------------------------------------------------------------------

_STARTUP_SCRIPT = textwrap.dedent("""
    import json, sys, time
    t = {"start": time.time()}
    import numpy as np
    import locodyn as ld
    t["import"] = time.time()
    model = ld.load_urdf(sys.argv[1], base="free")
    t["load"] = time.time()
    q, z = model.neutral(), np.zeros(model.nv)
    ld.rnea(model, q, z, z); t["rnea"] = time.time()
    ld.crba(model, q); t["crba"] = time.time()
    ld.aba(model, q, z, z); t["aba"] = time.time()
    Q, Z = np.tile(q, (8, 1)), np.zeros((8, model.nv))
    ld.rnea(model, Q, Z, Z); t["batch_rnea"] = time.time()
    ld.crba(model, Q); t["batch_crba"] = time.time()
    ld.aba(model, Q, Z, Z); t["batch_aba"] = time.time()
    print(json.dumps(t))
""")


def startup_run(cache_dir: str, urdf_path: str) -> dict:
    """One fresh interpreter with ``NUMBA_CACHE_DIR=cache_dir``: seconds from spawn to the end
    of import, of the first single calls (rnea, crba, aba) and of the whole process, and the
    duration of each first call (on an empty cache: its jit compile time)."""
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
    t_spawn = time.time()
    res = subprocess.run([sys.executable, "-c", _STARTUP_SCRIPT, urdf_path], env=env,
                         capture_output=True, text=True, check=True)
    t_end = time.time()
    t = json.loads(res.stdout.strip().splitlines()[-1])
    keys = ["start", "import", "load", "rnea", "crba", "aba", "batch_rnea", "batch_crba", "batch_aba"]
    first = {k: t[k] - t[prev] for prev, k in zip(keys[2:], keys[3:])}
    return {
        "import_s": t["import"] - t_spawn,
        "import_and_first_calls_s": t["aba"] - t_spawn,
        "process_s": t_end - t_spawn,
        "load_urdf_s": t["load"] - t["import"],  # includes Numba's first-dispatch set-up
        "first_call_s": first,
    }


def startup(warm_runs: int) -> dict:
    """Cold (empty Numba cache) then warm (same cache directory, filled) start-ups, on the biped."""
    writer, _ = MODELS["biped"]
    with tempfile.TemporaryDirectory(prefix="locodyn-bench-") as folder:
        urdf_path = os.path.join(folder, "biped.urdf")
        with open(urdf_path, "w") as fh:
            fh.write(writer())
        cache_dir = os.path.join(folder, "numba_cache")
        os.mkdir(cache_dir)
        cold = startup_run(cache_dir, urdf_path)
        warm = [startup_run(cache_dir, urdf_path) for _ in range(warm_runs)]
    return {"model": "biped", "cold": cold, "warm": warm[0], "warm_runs": warm,
            "target_s": WARM_START_TARGET_S,
            "pass": warm[0]["import_and_first_calls_s"] < WARM_START_TARGET_S}


# --- report ----------------------------------------------------------------------------


def machine_info() -> dict:
    cpu = "unknown"
    try:
        with open("/proc/cpuinfo") as fh:
            cpu = next((ln.split(":", 1)[1].strip() for ln in fh if ln.startswith("model name")), cpu)
    except OSError:
        pass
    try:
        commit = subprocess.run(["git", "-C", HERE, "describe", "--always", "--dirty"],
                                capture_output=True, text=True).stdout.strip() or None
    except OSError:
        commit = None
    return {
        "cpu": cpu, "cores": os.cpu_count(), "usable_cores": len(os.sched_getaffinity(0)),
        "numba_threads": numba.get_num_threads(), "numba_threading_layer": _threading_layer(),
        "python": platform.python_version(), "numpy": np.__version__, "numba": numba.__version__,
        "pinocchio": pin.__version__, "locodyn": ld.__version__, "locodyn_git": commit,
        "platform": platform.platform(), "date": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
    }


def timed(f, *args, repeat=1, **kw):
    """(result, best wall time s over ``repeat`` calls)."""
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = f(*args, **kw)
        best = min(best, time.perf_counter() - t0)
    return out, best


def write_results(results: dict, load_start, path: str, report, **versions) -> None:
    """Add the machine (and the peers' ``versions``) and the load average at the start and the
    end — other processes on the cores skew every number, the parallel batch most — then print
    ``report(results)`` and write the JSON to ``path``."""
    results["machine"] = machine_info()
    results["machine"].update(versions)
    results["machine"]["loadavg_1min_start_end"] = [load_start[0], os.getloadavg()[0]]
    print()
    report(results)
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w") as fh:
        json.dump(results, fh, indent=2)
    print(f"\nwrote {path}")


def _threading_layer() -> str | None:
    try:
        return numba.threading_layer()
    except ValueError:  # no parallel kernel has run yet
        return None


def _status(ratio, target) -> str:
    return "" if target is None else ("PASS" if ratio <= target else "MISS")


def print_table(results: dict) -> None:
    head = f"{'model':<7} {'algorithm':<11} {'locodyn µs':>11} {'pinocchio µs':>13} {'ratio':>7}  {'target':<20} status"
    print(head)
    print("-" * len(head))
    for name, per in results["single"].items():
        for algo, r in per.items():
            target = r.get("target")
            tgt = f"≤ {target:.2f}×" if target is not None else ""
            print(f"{name:<7} {algo:<11} {r['locodyn_us']:>11.2f} {r['pinocchio_us']:>13.2f} "
                  f"{r['ratio']:>6.2f}×  {tgt:<20} {_status(r['ratio'], target)}")
        for algo, r in results["batch"][name].items():
            tgt = f"≤ {BATCH_TARGET:.2f}× (≥ 3× thr.)"
            print(f"{name:<7} {'batch ' + algo:<11} {r['locodyn_us']:>11.2f} {r['pinocchio_us']:>13.2f} "
                  f"{r['ratio']:>6.2f}×  {tgt:<20} {_status(r['ratio'], BATCH_TARGET)}"
                  f"  ({r['speedup']:.1f}× thr.; 1 thread {r['locodyn_1thread_us']:.2f} µs)")
    la = results["machine"]["loadavg_1min_start_end"]
    print(f"(1-min load average {la[0]:.1f} at start, {la[1]:.1f} at end, on {results['machine']['cores']} cores)")
    print(f"(batch rows: µs per state over {results['settings']['batch']} states; locodyn's batched call on "
          f"{results['machine']['numba_threads']} Numba threads ({results['machine']['numba_threading_layer']}), "
          f"Pinocchio a Python loop; best of {results['settings']['batch_passes']} passes, each pass's ratio in the JSON)")
    sym = results["symbolic"]
    print("\nsymbolic twin build (CasADi SX Function), ms:")
    if sym is None:
        print("  symbolic: not available")
    else:
        for name, per in sym.items():
            print(f"  {name:<7} " + "  ".join(f"{a} {t:8.1f}" for a, t in per.items()))
    st = results["startup"]
    if st is not None:
        print(f"\nstart-up ({st['model']}, fresh interpreter; s from spawn):")
        for label in ("cold", "warm"):
            r = st[label]
            fc = r["first_call_s"]
            print(f"  {label:<5} import {r['import_s']:6.2f}  import+first calls {r['import_and_first_calls_s']:6.2f}"
                  f"  whole process {r['process_s']:6.2f}   first calls: "
                  + " ".join(f"{k} {v:.2f}" for k, v in fc.items()))
        w = st["warm"]["import_and_first_calls_s"]
        print(f"  warm import+first calls {w:.2f} s, target < {st['target_s']:.1f} s: {'PASS' if st['pass'] else 'MISS'}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="fewer and shorter repeats (a smoke run)")
    parser.add_argument("--json", default=DEFAULT_JSON, help=f"where to write the results (default {DEFAULT_JSON})")
    args = parser.parse_args(argv)
    repeat, budget_s, warm_runs = (3, 0.02, 1) if args.quick else (7, 0.1, 3)
    passes = 1 if args.quick else BATCH_PASSES
    rng = np.random.default_rng(SEED)

    load_start = os.getloadavg()
    pairs = {name: build_pair(name) for name in MODELS}
    results = {"settings": {"quick": args.quick, "batch": BATCH, "repeat": repeat, "budget_s": budget_s,
                            "seed": SEED, "batch_passes": passes,
                            "timer": "timeit, min over repeats, alternating locodyn/Pinocchio; "
                                     "batch rows: min over the passes"},
               "models": {}, "agreement": {}, "single": {}, "batch": {}}
    for name, pair in pairs.items():
        m = pair.model
        results["models"][name] = {"nq": m.nq, "nv": m.nv, "nbodies": m.nbodies, "base": m.base}
        # same problem first: both libraries agree to 1e-9 on single and batched inputs
        results["agreement"][name] = {"single": check_agreement(pair, *random_inputs(m, rng)),
                                      "batch": check_agreement(pair, *random_inputs(m, rng, BATCH))}
    results["single"], results["batch"] = timed_rows(pairs, rng, passes, repeat, budget_s)
    print("symbolic twin builds ...", file=sys.stderr, flush=True)
    results["symbolic"] = symbolic_builds(pairs, 1 if args.quick else 3)
    print("start-up (cold compile, then warm) ...", file=sys.stderr, flush=True)
    results["startup"] = startup(warm_runs)
    write_results(results, load_start, args.json, print_table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
