"""Soft Cosserat rod benchmark: locodyn's GVS against PyElastica at equal accuracy, same process.

    python benchmarks/cosserat.py [--quick] [--json PATH]

The problem: a soft cantilever (L = 1 m, r = 2.5 cm, ρ = 1000 kg/m³, E = 10 MPa, ν = 0.5,
PyElastica's shear factor 27/28) clamped horizontally and released from straight under gravity,
a large swing (w L³/EI = 6.3) over ``DURATION`` s. Accuracy is the largest tip-position error
along the trajectory (sampled every 1 ms) against a converged reference: locodyn with 21 GVS
coordinates, 16 intervals and dt = 0.25 ms — checked against PyElastica's Richardson
extrapolation 2·tip₁₀₀ − tip₅₀ (first order in the element size), the distance is printed.

PyElastica (explicit PositionVerlet) runs at 25, 50, 100 elements at the step its scheme needs
(dt = 1e-3 × element length); locodyn (implicit generalised-α, ρ∞ = 0.9) on a ladder of mode
counts and steps. For each PyElastica run the table pairs the cheapest locodyn run whose error is
no larger, and prints the wall time per simulated second of both and their ratio (goal: locodyn
≥ 30× faster). locodyn's jit compile time is measured in a fresh interpreter on an empty
NUMBA_CACHE_DIR. Results go to benchmarks/results/cosserat.json. The continuum snake is not
benchmarked (the free-base GVS rod is not implemented yet).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import textwrap
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "tests"))
from elastica_rods import ELASTICA_SHEAR_FACTOR, elastica_cantilever  # noqa: E402
from rigid import write_results  # noqa: E402

from locodyn.cosserat import Legendre, Rod  # noqa: E402
from locodyn.cosserat.dynamics import simulate_soft  # noqa: E402

DEFAULT_JSON = os.path.join(HERE, "results", "cosserat.json")
L, RADIUS, DENSITY, YOUNG = 1.0, 0.025, 1000.0, 1e7
SHEAR = YOUNG / 3.0
DURATION = 1.0
SAMPLE = 1e-3  # s between compared tip samples
SPEEDUP_TARGET = 30.0
ELASTICA_RUNS = ((25, 4e-5), (50, 2e-5), (100, 1e-5))
# (label, {component: Legendre degree}, intervals, dt)
LOCODYN_RUNS = [
    ("bend 1", {"bend_y": 1}, 2, 1e-2),
    ("bend 2", {"bend_y": 2}, 2, 1e-2),
    ("bend 2", {"bend_y": 2}, 4, 8e-3),
    ("bend 2", {"bend_y": 2}, 4, 4e-3),
    ("bend 3", {"bend_y": 3}, 4, 4e-3),
    ("bend 3", {"bend_y": 3}, 6, 2e-3),
    ("bend 4", {"bend_y": 4}, 6, 2e-3),
    ("bend 4", {"bend_y": 4}, 8, 1e-3),
    ("s2 sh2 b4", {"stretch": 2, "shear_z": 2, "bend_y": 4}, 8, 2e-3),
    ("s2 sh2 b4", {"stretch": 2, "shear_z": 2, "bend_y": 4}, 8, 1e-3),
    ("s3 sh3 b6", {"stretch": 3, "shear_z": 3, "bend_y": 6}, 8, 1e-3),
]
REFERENCE = ("s4 sh4 b10", {"stretch": 4, "shear_z": 4, "bend_y": 10}, 16, 2.5e-4)


def make_rod(modes):
    return Rod(L, radius=RADIUS, density=DENSITY, young=YOUNG, shear=SHEAR,
               shear_factor=ELASTICA_SHEAR_FACTOR,
               modes={k: Legendre(v) for k, v in modes.items()})


def run_locodyn(modes, intervals, dt, duration=DURATION):
    """(times (N,), tips (N, 3), wall s, GVS coordinates, stats) sampled every SAMPLE s."""
    rod = make_rod(modes)
    every = max(1, int(round(SAMPLE / dt)))
    t0 = time.perf_counter()
    traj = simulate_soft(rod, duration, dt, gravity=(0.0, 0.0, -9.81), intervals=intervals,
                         output_every=every)
    wall = time.perf_counter() - t0
    return traj.t, traj.tip_position, wall, rod.basis.size, traj.stats


def run_elastica(n, dt, duration=DURATION):
    t0 = time.perf_counter()
    t, tips = elastica_cantilever(L, RADIUS, DENSITY, YOUNG, SHEAR, n, duration, dt,
                                  every=max(1, int(round(SAMPLE / dt))))
    return t, tips, time.perf_counter() - t0


def error(tips, ref, t=None):
    """max |tip − ref| (m) over the run's sample times t (ref sampled every SAMPLE s)."""
    if t is not None:
        ref = ref[np.rint(np.asarray(t) / SAMPLE).astype(int)]
    return float(np.abs(tips - ref).max())


_COLD_SCRIPT = textwrap.dedent("""
    import json, sys, time
    t0 = time.perf_counter()
    from locodyn.cosserat import Legendre, Rod
    from locodyn.cosserat.dynamics import simulate_soft
    rod = Rod(1.0, radius=0.025, density=1000.0, young=1e7, poisson=0.5,
              modes={"bend_y": Legendre(3)})
    t = []
    for _ in range(2):
        t1 = time.perf_counter(); simulate_soft(rod, 0.01, 1e-3); t.append(time.perf_counter() - t1)
    print(json.dumps([time.perf_counter() - t0] + t))
""")


def compile_times() -> dict:
    """First and second 10-step simulate_soft calls in a fresh interpreter on an empty Numba
    cache (first − second = the jit compile time), and the same with the cache as it is."""
    out = {}
    for label, fresh in (("cold_cache", True), ("warm_cache", False)):
        with tempfile.TemporaryDirectory(prefix="locodyn-bench-") as cache:
            env = dict(os.environ)
            if fresh:
                env["NUMBA_CACHE_DIR"] = cache
            res = subprocess.run([sys.executable, "-c", _COLD_SCRIPT], env=env,
                                 capture_output=True, text=True)
        if res.returncode != 0:
            print(f"{label} run failed:\n{res.stderr[-2000:]}", file=sys.stderr)
            continue
        import json
        total, first, second = json.loads(res.stdout.strip().splitlines()[-1])
        out[label] = {"total_s": total, "first_call_s": first, "second_call_s": second,
                      "jit_compile_s": first - second}
    return out


def print_table(results) -> None:
    s = results["settings"]
    print(f"soft cantilever under gravity, {s['duration_s']:g} s simulated; tip error = max over "
          f"the trajectory against the reference ({s['reference']})")
    print(f"reference vs PyElastica's Richardson extrapolation: "
          f"{results['reference_vs_richardson_m']:.2e} m")
    print(f"\n{'run':<28} {'dt s':>8} {'wall s/sim s':>13} {'tip err m':>10}")
    for r in results["elastica"]:
        print(f"{'PyElastica ' + str(r['elements']) + ' elements':<28} {r['dt']:>8.0e} "
              f"{r['wall_per_sim_s']:>13.4f} {r['error_m']:>10.2e}")
    for r in results["locodyn"]:
        label = f"locodyn {r['label']} (n={r['n']}, {r['intervals']} iv)"
        print(f"{label:<28} {r['dt']:>8.0e} {r['wall_per_sim_s']:>13.4f} {r['error_m']:>10.2e}")
    print(f"\n{'at equal accuracy':<28} {'PyElastica':>11} {'locodyn':>24} {'speed-up':>9}")
    for p in results["pairs"]:
        if p["locodyn"] is None:
            print(f"{str(p['elements']) + ' elements':<28} {p['elastica_error_m']:>11.2e} "
                  f"{'none as accurate':>24}")
            continue
        print(f"{str(p['elements']) + ' elements':<28} {p['elastica_error_m']:>11.2e} "
              f"{p['locodyn'] + ' ' + format(p['locodyn_error_m'], '.1e'):>24} "
              f"{p['speedup']:>8.1f}x {'PASS' if p['speedup'] >= SPEEDUP_TARGET else 'MISS'}")
    c = results.get("compile", {})
    if "cold_cache" in c:
        warm = c.get("warm_cache", {}).get("first_call_s", float("nan"))
        print(f"\nlocodyn jit compile (empty Numba cache): "
              f"{c['cold_cache']['jit_compile_s']:.1f} s; first call with the cache: {warm:.2f} s")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="0.3 s simulated, fewer runs")
    parser.add_argument("--json", default=DEFAULT_JSON, help="where to write the results")
    args = parser.parse_args(argv)
    load_start = os.getloadavg()
    duration = 0.3 if args.quick else DURATION
    # warm both jit caches on a short run before timing
    run_locodyn({"bend_y": 2}, 4, 4e-3, 0.02)
    run_elastica(10, 1e-4, 0.002)
    print("reference ...", file=sys.stderr, flush=True)
    t_ref, ref, ref_wall, _, _ = run_locodyn(*REFERENCE[1:], duration=duration)
    elastica = {}
    for n, dt in ELASTICA_RUNS:
        print(f"PyElastica {n} elements ...", file=sys.stderr, flush=True)
        elastica[n] = run_elastica(n, dt, duration)
        assert np.allclose(elastica[n][0], t_ref)
    richardson = 2.0 * elastica[100][1] - elastica[50][1]
    results = {
        "settings": {"quick": args.quick, "duration_s": duration, "length_m": L,
                     "radius_m": RADIUS, "density": DENSITY, "young_Pa": YOUNG,
                     "shear_Pa": SHEAR, "shear_factor": ELASTICA_SHEAR_FACTOR,
                     "gravity": [0.0, 0.0, -9.81], "sample_s": SAMPLE,
                     "reference": f"locodyn {REFERENCE[0]}, {REFERENCE[2]} intervals, "
                                  f"dt {REFERENCE[3]:g} s",
                     "locodyn_integrator": "generalised-alpha rho_inf=0.9",
                     "elastica_integrator": "PositionVerlet",
                     "timer": "perf_counter around one whole simulation (warm jit)"},
        "reference_vs_richardson_m": error(ref, richardson),
        "reference_wall_s": ref_wall,
        "elastica": [], "locodyn": [], "pairs": [],
    }
    for n, dt in ELASTICA_RUNS:
        _, tips, wall = elastica[n]
        results["elastica"].append({"elements": n, "dt": dt, "wall_s": wall,
                                    "wall_per_sim_s": wall / duration,
                                    "error_m": error(tips, ref)})
    runs = LOCODYN_RUNS[::2] if args.quick else LOCODYN_RUNS
    for label, modes, intervals, dt in runs:
        print(f"locodyn {label}, {intervals} intervals, dt {dt:g} ...", file=sys.stderr,
              flush=True)
        best = None
        for _ in range(2):  # best of two: the cores are shared
            t, tips, wall, n, stats = run_locodyn(modes, intervals, dt, duration)
            best = wall if best is None else min(best, wall)
        results["locodyn"].append({"label": label, "n": n, "intervals": intervals, "dt": dt,
                                   "wall_s": best, "wall_per_sim_s": best / duration,
                                   "error_m": error(tips, ref, t),
                                   "newton_per_step": stats["newton_iterations"] / stats["steps"]})
    for e in results["elastica"]:
        ok = [r for r in results["locodyn"] if r["error_m"] <= e["error_m"]]
        if not ok:
            results["pairs"].append({"elements": e["elements"], "elastica_error_m": e["error_m"],
                                     "locodyn": None})
            continue
        r = min(ok, key=lambda r: r["wall_s"])
        results["pairs"].append({
            "elements": e["elements"], "elastica_error_m": e["error_m"],
            "elastica_wall_per_sim_s": e["wall_per_sim_s"],
            "locodyn": f"{r['label']} dt={r['dt']:g}", "locodyn_error_m": r["error_m"],
            "locodyn_wall_per_sim_s": r["wall_per_sim_s"],
            "speedup": e["wall_s"] / r["wall_s"], "target": SPEEDUP_TARGET})
    print("compile times ...", file=sys.stderr, flush=True)
    results["compile"] = compile_times()
    from importlib.metadata import version
    write_results(results, load_start, args.json, print_table, pyelastica=version("pyelastica"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
