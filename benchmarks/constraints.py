"""Constraints benchmark: locodyn's compiled constraint stage against MuJoCo's equality
constraints, in the same process, at equal accuracy.

    python benchmarks/constraints.py [--quick] [--json PATH]

* ``four_bar``: ``locodyn.load("four_bar", gravity=(0, -9.81, 0))`` closed by its Loop, driven
  by a crank torque of 3 N m against a crank damper of 0.5 N m s (the crank turns at about
  6 rad/s), from the crank at 0.4 rad moving at 2 rad/s, 10 s (2 s with ``--quick``).
  locodyn: ``simulate(..., constraints=...)``, RK4. MuJoCo: the same tree written by locodyn's
  own MJCF exporter (``locodyn.model.write_mjcf``), closed by a ``connect`` equality between the
  rocker tip and the ground pivot (solref 5e-4 s, solimp 0.99–0.999, as in
  tests/test_constraints_mujoco.py), the damper as the joint's damping, the torque as an applied
  force, RK4. Accuracy: the final joint angles against a reference (locodyn at dt = 1e-4 s,
  itself checked against dt = 5e-5 s); for each simulator the largest step of the ladder whose
  error is within that of locodyn at 1e-3 s is timed. MuJoCo's soft equality leaves an error
  floor (a velocity offset of ~3e-7 rad/s and a loop gap of ~1e-9 m, see the test): if no step
  reaches locodyn's accuracy, its finest step is timed and the row says so.
* ``wheeled_snake``: the built-in 3-link wheeled snake under the gait of
  tests/test_constraints_simulate.py, 10 s: locodyn's dynamics against its own kinematic limit
  (``forward_locomotion_kinematics``, fine steps). MuJoCo cannot express a wheel without lateral
  slip (its equalities are holonomic: connect, weld, joint, tendon; a knife edge made of
  friction contacts would be another, soft model), so locodyn alone.

The compile time of the constrained rollout is measured in a fresh interpreter with an empty
``NUMBA_CACHE_DIR`` (full run only). Nothing here is a test;
results in benchmarks/results/constraints.json.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

import mujoco
import numpy as np

import locodyn as ld
from locodyn.constraints import builtin_constraints, constraint_jacobian, constraint_residual, kinematic_connection
from locodyn.model.builtin.constrained import four_bar_configuration
from locodyn.model.write_mjcf import mjcf_text

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rigid import timed, write_results  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_JSON = os.path.join(HERE, "results", "constraints.json")
TORQUE, DAMPING = 3.0, 0.5
LOCODYN_DT = 1e-3
DTS = (1e-3, 5e-4, 2.5e-4, 1.25e-4, 6.25e-5)
#: a peer's error may exceed locodyn's by this factor and count as "as accurate"
EQUAL_ACCURACY = 1.1


def four_bar_case():
    model = ld.load("four_bar", gravity=(0.0, -9.81, 0.0))
    cs = builtin_constraints(model)
    q0 = four_bar_configuration(model, 0.4)
    n = np.linalg.svd(constraint_jacobian(model, cs, q0)[0])[2][-1]
    return model, cs, q0, n * 2.0 / n[0]


def run_locodyn_four_bar(case, T, dt):
    model, cs, q0, v0 = case
    return ld.simulate(model, q0, v0, duration=T, dt=dt, constraints=cs, tau=np.array([TORQUE, 0.0, 0.0]),
                       damping={"crank": DAMPING})


def mujoco_four_bar(model):
    xml = mjcf_text(model).replace(
        "</mujoco>", '  <equality><connect site1="rocker_tip" site2="ground_pivot" solref="0.0005 1" '
                     'solimp="0.99 0.999 0.001"/></equality>\n</mujoco>')
    mm = mujoco.MjModel.from_xml_string(xml)
    mm.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    mm.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    mm.dof_damping[mm.joint("crank").dofadr[0]] = DAMPING
    return mm


def run_mujoco_four_bar(case, mm, T, dt):
    model, cs, q0, v0 = case
    mm.opt.timestep = dt
    md = mujoco.MjData(mm)
    md.qpos[:], md.qvel[:] = q0, v0
    md.qfrc_applied[mm.joint("crank").dofadr[0]] = TORQUE
    for _ in range(int(round(T / dt))):
        mujoco.mj_step(mm, md)
    return md.qpos.copy(), md.qvel.copy()


def four_bar(T):
    case = four_bar_case()
    model, cs, *_ = case
    run_locodyn_four_bar(case, 0.01, LOCODYN_DT)  # compiled (or loaded), out of the timings
    print("four_bar: reference ...", file=sys.stderr, flush=True)
    ref = run_locodyn_four_bar(case, T, 1e-4)
    check = run_locodyn_four_bar(case, T, 5e-5)
    ref_err = float(np.max(np.abs(ref.q[-1] - check.q[-1])))
    tr, wall = timed(run_locodyn_four_bar, case, T, LOCODYN_DT, repeat=3)
    ours = float(np.max(np.abs(tr.q[-1] - ref.q[-1])))
    drift = max(float(np.max(np.abs(constraint_residual(model, cs, q).phi))) for q in tr.q[::100])
    rows = [{"run": "locodyn", "dt": LOCODYN_DT, "wall_s": wall, "q_err": ours, "loop_drift_m": drift}]
    mm = mujoco_four_bar(model)
    chosen = None
    for dt in DTS:
        print(f"four_bar: mujoco dt = {dt:g} ...", file=sys.stderr, flush=True)
        (q, v), w = timed(run_mujoco_four_bar, case, mm, T, dt, repeat=1 if dt < 2.5e-4 else 3)
        err = float(np.max(np.abs(q - ref.q[-1])))
        gap = float(np.max(np.abs(constraint_residual(model, cs, q).phi)))
        row = {"run": "mujoco", "dt": dt, "wall_s": w, "q_err": err, "loop_drift_m": gap,
               "as_accurate": bool(err <= EQUAL_ACCURACY * ours)}
        rows.append(row)
        if row["as_accurate"]:
            chosen = row
            break
    if chosen is None:
        chosen = rows[-1]
        chosen["note"] = "never as accurate as locodyn at dt = 1e-3 (its soft equality's floor): its finest step"
    return {"rows": rows, "reference_self_error": ref_err,
            "equal_accuracy": {"mujoco_dt": chosen["dt"], "mujoco_wall_s": chosen["wall_s"],
                               "locodyn_wall_s": wall, "speedup": chosen["wall_s"] / wall}}


def wheeled_snake(T):
    model = ld.load("wheeled_snake")
    cs = builtin_constraints(model)
    gait = ld.gaits.sinusoid([0.25, 0.25], [0.5, 0.5], [0.0, np.pi / 2], [0.35, -0.35])
    r0, rd0, _ = gait.evaluate(0.0)
    q0, v0 = model.neutral(), np.zeros(model.nv)
    q0[3:], v0[3:] = r0, rd0
    v0[:3] = -kinematic_connection(model, cs, r0) @ rd0
    steps = int(round(T / LOCODYN_DT))
    kin, t_kin = timed(ld.forward_locomotion_kinematics, model, cs, gait, T, steps=8 * steps)
    tr, wall = timed(ld.simulate, model, q0, v0, duration=T, dt=LOCODYN_DT, gait=gait, constraints=cs, repeat=3)
    err = float(np.max(np.abs(tr.q[-1] - kin.q[-1])))
    return {"locodyn_wall_s": wall, "pose_err_vs_kinematics": err, "kinematics_wall_s": t_kin,
            "travel_m": float(np.hypot(*(tr.q[-1, :2] - tr.q[0, :2]))),
            "mujoco": "not expressible: MuJoCo has no velocity-level (nonholonomic) equality"}


def cold_compile() -> float:
    """Wall time (s) of a first constrained simulate in a fresh interpreter with an empty
    NUMBA_CACHE_DIR (the import not counted)."""
    code = ("import time, numpy as np, locodyn as ld\n"
            "from locodyn.constraints import builtin_constraints\n"
            "from locodyn.model.builtin.constrained import four_bar_configuration\n"
            "m = ld.load('four_bar'); cs = builtin_constraints(m)\n"
            "t = time.perf_counter()\n"
            "ld.simulate(m, four_bar_configuration(m, 0.4), np.zeros(3), duration=0.01, dt=1e-3, constraints=cs)\n"
            "print(time.perf_counter() - t)\n")
    with tempfile.TemporaryDirectory() as cache:
        out = subprocess.run([sys.executable, "-c", code], env={**os.environ, "NUMBA_CACHE_DIR": cache},
                             capture_output=True, text=True, check=True)
    return float(out.stdout.strip().splitlines()[-1])


def report(results):
    fb = results["four_bar"]
    print(f"four_bar, {results['settings']['duration_s']:g} s (reference self-error {fb['reference_self_error']:.1e} rad):")
    print(f"  {'run':<9} {'dt s':>9} {'wall s':>8} {'q err rad':>10} {'loop m':>9}")
    for r in fb["rows"]:
        print(f"  {r['run']:<9} {r['dt']:>9g} {r['wall_s']:>8.3f} {r['q_err']:>10.2e} {r['loop_drift_m']:>9.1e}"
              f"  {r.get('note', '')}")
    e = fb["equal_accuracy"]
    faster = "locodyn" if e["speedup"] >= 1.0 else "MuJoCo"
    print(f"  at equal accuracy: MuJoCo dt {e['mujoco_dt']:g} s, {e['mujoco_wall_s']:.3f} s; locodyn "
          f"{e['locodyn_wall_s']:.3f} s: {faster} {max(e['speedup'], 1 / e['speedup']):.2f}x faster")
    cold = results.get("cold_compile_s")
    if cold is not None:
        print(f"  first constrained simulate in a fresh interpreter, empty Numba cache: {cold:.1f} s "
              f"(the rollout's compile)")
    ws = results["wheeled_snake"]
    print(f"wheeled_snake, {results['settings']['duration_s']:g} s: locodyn {ws['locodyn_wall_s']:.3f} s, "
          f"travel {ws['travel_m']:.3f} m, pose vs its kinematic limit {ws['pose_err_vs_kinematics']:.1e}; "
          f"MuJoCo: {ws['mujoco']}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="2 s instead of 10 s")
    ap.add_argument("--json", default=DEFAULT_JSON)
    args = ap.parse_args(argv)
    T = 2.0 if args.quick else 10.0
    load = os.getloadavg()
    results = {"settings": {"duration_s": T, "locodyn_dt": LOCODYN_DT, "integrator": "rk4 (both)"},
               "four_bar": four_bar(T), "wheeled_snake": wheeled_snake(T)}
    if not args.quick:
        print("cold compile in a fresh interpreter ...", file=sys.stderr, flush=True)
        results["cold_compile_s"] = cold_compile()
    write_results(results, load, args.json, report, mujoco=mujoco.__version__)
    return 0


if __name__ == "__main__":
    sys.exit(main())
