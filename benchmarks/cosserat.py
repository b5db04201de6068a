"""Soft Cosserat rod benchmark: locodyn's GVS against PyElastica at equal accuracy, same process.

    python benchmarks/cosserat.py [--quick] [--snake] [--json PATH]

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
NUMBA_CACHE_DIR. Results go to benchmarks/results/cosserat.json.

The continuum snake (``examples/soft_snake.py``: PyElastica's ContinuumSnakeCase — muscle-torque
travelling wave, anisotropic kinetic friction, gravity, damping — on a free GVS rod): the mean
forward speed of the centre of mass over the last two of ``SNAKE_PERIODS`` periods. PyElastica
runs at 50 elements (dt = 1e-4 s, its case) and 100 (dt = 5e-5 s); its accuracy is the change
between the two (its own discretisation error). locodyn runs a ladder of yaw modes, intervals,
steps and slip regularisations; its accuracy is against its converged run (SNAKE_REFERENCE).
The row pairs PyElastica's 50-element run with the cheapest locodyn run at least as accurate,
prints the wall time per simulated second of both and their ratio, and the distance between the
two converged speeds (the models differ in their contact law: see locodyn.cosserat.contact).
``--snake`` runs only the snake (its full 4 periods) and replaces the ``snake`` entry of the
existing JSON, the cantilever's results and the machine record of their run kept.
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

sys.path.insert(0, os.path.join(os.path.dirname(HERE), "examples"))
import soft_snake  # noqa: E402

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

SNAKE_PERIODS = 4
SNAKE_ELASTICA = ((50, 1e-4), (100, 5e-5))
# (yaw Legendre degree, intervals, dt s, slip_tol m/s)
SNAKE_RUNS = [(4, 4, 2e-2, 1e-3), (4, 4, 1e-2, 1e-3), (6, 4, 2e-2, 3e-3), (6, 4, 2e-2, 1e-3),
              (6, 4, 1e-2, 1e-3), (6, 6, 1e-2, 1e-3), (6, 8, 5e-3, 1e-4)]
SNAKE_REFERENCE = (8, 12, 2.5e-3, 1e-4)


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
        # the samples within the reference's span (a run whose dt does not divide the duration
        # ends one step past it)
        idx = np.rint(np.asarray(t) / SAMPLE).astype(int)
        keep = idx < ref.shape[0]
        tips, ref = np.asarray(tips)[keep], ref[idx[keep]]
    return float(np.abs(tips - ref).max())


def elastica_snake(n_elements, dt, periods, every=None):
    """PyElastica's ContinuumSnakeCase on the plane z = 0 (its rod along +x, normal +z):
    (times (N,) s, centre of mass (N, 3) m), recorded every 10 ms."""
    import elastica as ea

    class Snake(ea.BaseSystemCollection, ea.Forcing, ea.Damping, ea.Contact):
        pass

    g, L, r, T = soft_snake.GRAVITY, soft_snake.LENGTH, soft_snake.RADIUS, soft_snake.PERIOD
    sim = Snake()
    rod = ea.CosseratRod.straight_rod(n_elements, np.zeros(3), np.array([1.0, 0.0, 0.0]),
                                      np.array([0.0, 0.0, 1.0]), L, r, soft_snake.DENSITY,
                                      youngs_modulus=soft_snake.YOUNG,
                                      shear_modulus=soft_snake.YOUNG / 1.5)
    sim.append(rod)
    sim.add_forcing_to(rod).using(ea.GravityForces, acc_gravity=np.array([0.0, 0.0, -g]))
    sim.add_forcing_to(rod).using(
        ea.MuscleTorques, base_length=L, b_coeff=np.asarray(soft_snake.B_COEFF), period=T,
        wave_number=2.0 * np.pi / soft_snake.WAVE_LENGTH, phase_shift=0.0,
        rest_lengths=rod.rest_lengths, ramp_up_time=T, direction=np.array([0.0, 0.0, 1.0]),
        with_spline=True)
    mu = L / (T * T * g * soft_snake.FROUDE)
    plane = ea.Plane(plane_origin=np.array([0.0, 0.0, -r]),
                     plane_normal=np.array([0.0, 0.0, 1.0]))
    sim.append(plane)
    sim.detect_contact_between(rod, plane).using(
        ea.RodPlaneContactWithAnisotropicFriction, k=1.0, nu=1e-6, slip_velocity_tol=1e-8,
        static_mu_array=np.zeros(3), kinetic_mu_array=np.array([mu, 1.5 * mu, 2.0 * mu]))
    sim.dampen(rod).using(ea.AnalyticalLinearDamper, damping_constant=soft_snake.DAMPING,
                          time_step=dt)
    sim.finalize()
    stepper = ea.PositionVerlet()
    steps = int(round(periods * T / dt))
    every = every or max(1, int(round(0.01 / dt)))
    m = rod.mass

    def com():
        return (rod.position_collection * m).sum(axis=1) / m.sum()
    t, c = [0.0], [com()]
    time_ = np.float64(0.0)
    for k in range(1, steps + 1):
        time_ = stepper.step(sim, time_, np.float64(dt))
        if k % every == 0:
            t.append(k * dt)
            c.append(com())
    return np.array(t), np.array(c)


def snake_speed(t, com, periods):
    """Mean forward (x) speed of the centre of mass over the last two periods (m/s)."""
    T = soft_snake.PERIOD
    i1 = int(np.argmin(np.abs(t - periods * T)))
    i0 = int(np.argmin(np.abs(t - (periods - 2) * T)))
    return float((com[i1, 0] - com[i0, 0]) / (t[i1] - t[i0]))


def run_snake_locodyn(degree, intervals, dt, slip_tol, periods):
    """(speed m/s, wall s, stats) of the GVS snake."""
    out = soft_snake.main(periods, dt, degree, intervals, slip_tol, verbose=False)
    return snake_speed(out["t"], out["com"], periods), out["wall_s"], out["stats"]


def snake_rows(periods) -> dict:
    """The continuum-snake row: PyElastica at two resolutions, locodyn's ladder, the pair."""
    duration = periods * soft_snake.PERIOD
    out = {"periods": periods, "duration_s": duration, "elastica": [], "locodyn": []}
    for n, dt in SNAKE_ELASTICA:
        print(f"snake: PyElastica {n} elements ...", file=sys.stderr, flush=True)
        t0 = time.perf_counter()
        t, com = elastica_snake(n, dt, periods)
        wall = time.perf_counter() - t0
        out["elastica"].append({"elements": n, "dt": dt, "speed_m_s": snake_speed(t, com, periods),
                                "wall_s": wall, "wall_per_sim_s": wall / duration})
    fine = out["elastica"][-1]["speed_m_s"]
    for e in out["elastica"]:
        e["error_vs_finer"] = abs(e["speed_m_s"] - fine) / abs(fine)
    print("snake: locodyn reference ...", file=sys.stderr, flush=True)
    ref, ref_wall, _ = run_snake_locodyn(*SNAKE_REFERENCE, periods)
    out["locodyn_reference"] = {"settings": SNAKE_REFERENCE, "speed_m_s": ref, "wall_s": ref_wall}
    out["converged_speeds_relative_gap"] = abs(ref - fine) / abs(fine)
    for degree, intervals, dt, tol in SNAKE_RUNS:
        print(f"snake: locodyn degree {degree}, {intervals} intervals, dt {dt:g} ...",
              file=sys.stderr, flush=True)
        best, speed, stats = None, None, None
        for _ in range(2):  # best of two: the cores are shared
            speed, wall, stats = run_snake_locodyn(degree, intervals, dt, tol, periods)
            best = wall if best is None else min(best, wall)
        out["locodyn"].append({"degree": degree, "intervals": intervals, "dt": dt,
                               "slip_tol": tol, "speed_m_s": speed,
                               "error_vs_reference": abs(speed - ref) / abs(ref),
                               "wall_s": best, "wall_per_sim_s": best / duration,
                               "newton_per_step": stats["newton_iterations"] / stats["steps"],
                               "residuals_per_step": stats["evaluations"] / stats["steps"],
                               "tangents_per_step": stats.get("tangents", 0) / stats["steps"]})
    e = out["elastica"][0]
    ok = [r for r in out["locodyn"] if r["error_vs_reference"] <= e["error_vs_finer"]]
    if ok:
        r = min(ok, key=lambda r: r["wall_s"])
        out["pair"] = {"elastica_elements": e["elements"], "elastica_error": e["error_vs_finer"],
                       "elastica_wall_per_sim_s": e["wall_per_sim_s"],
                       "locodyn": f"degree {r['degree']}, {r['intervals']} intervals, "
                                  f"dt {r['dt']:g}, slip_tol {r['slip_tol']:g}",
                       "locodyn_error": r["error_vs_reference"],
                       "locodyn_wall_per_sim_s": r["wall_per_sim_s"],
                       "speedup": e["wall_per_sim_s"] / r["wall_per_sim_s"]}
    else:
        out["pair"] = None
    return out


def print_snake(s) -> None:
    print(f"\ncontinuum snake, {s['periods']} periods; mean forward speed over the last two")
    print(f"{'run':<44} {'speed mm/s':>10} {'wall s/sim s':>13} {'rel err':>9} "
          f"{'Newton/step':>11} {'r/step':>7}")
    for e in s["elastica"]:
        print(f"{'PyElastica ' + str(e['elements']) + ' elements dt ' + format(e['dt'], 'g'):<44} "
              f"{e['speed_m_s'] * 1e3:>10.3f} {e['wall_per_sim_s']:>13.4f} "
              f"{e['error_vs_finer']:>9.1e}")
    r = s["locodyn_reference"]
    print(f"{'locodyn reference ' + str(r['settings']):<44} {r['speed_m_s'] * 1e3:>10.3f}")
    for r in s["locodyn"]:
        label = (f"locodyn deg {r['degree']}, {r['intervals']} iv, dt {r['dt']:g}, "
                 f"tol {r['slip_tol']:g}")
        print(f"{label:<44} {r['speed_m_s'] * 1e3:>10.3f} {r['wall_per_sim_s']:>13.4f} "
              f"{r['error_vs_reference']:>9.1e} {r['newton_per_step']:>11.2f} "
              f"{r.get('residuals_per_step', float('nan')):>7.2f}")
    print(f"converged speeds, locodyn vs PyElastica 100: {s['converged_speeds_relative_gap']:.1e}")
    p = s["pair"]
    if p is None:
        print("no locodyn run as accurate as PyElastica's 50-element run")
    else:
        print(f"at equal accuracy: PyElastica {p['elastica_elements']} el "
              f"({p['elastica_error']:.1e}) "
              f"{p['elastica_wall_per_sim_s']:.3f} s/s vs locodyn {p['locodyn']} "
              f"({p['locodyn_error']:.1e}) {p['locodyn_wall_per_sim_s']:.3f} s/s: "
              f"{p['speedup']:.1f}x {'PASS' if p['speedup'] >= SPEEDUP_TARGET else 'MISS'}")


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
    if "snake" in results:
        print_snake(results["snake"])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="0.3 s simulated, fewer runs")
    parser.add_argument("--json", default=DEFAULT_JSON, help="where to write the results")
    parser.add_argument("--snake", action="store_true",
                        help="only the continuum snake, merged into the existing JSON")
    args = parser.parse_args(argv)
    load_start = os.getloadavg()
    if args.snake:
        import json
        with open(args.json) as fh:
            results = json.load(fh)
        soft_snake.main(1, 1e-2, 6, 4, 1e-3, verbose=False)  # warm the jit cache
        elastica_snake(10, 1e-4, 0.01)
        results["snake"] = snake_rows(SNAKE_PERIODS)
        results["snake"]["loadavg_1min_start_end"] = [load_start[0], os.getloadavg()[0]]
        print_snake(results["snake"])
        with open(args.json, "w") as fh:
            json.dump(results, fh, indent=2)
        print(f"\nwrote {args.json}")
        return 0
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
    results["snake"] = snake_rows(2 if args.quick else SNAKE_PERIODS)
    print("compile times ...", file=sys.stderr, flush=True)
    results["compile"] = compile_times()
    from importlib.metadata import version
    write_results(results, load_start, args.json, print_table, pyelastica=version("pyelastica"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
