"""Scenarios (locodyn.scenarios, ``locodyn run``/``list``): the built-in scenarios run and their
summaries are physically right, the TOML round trip, every input error path (file, key, line),
atomic results (also on failure and on SIGINT), and a rollout run in segments equal to one run."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import locodyn as ld
from locodyn.cli import main
from locodyn.scenarios import Scenario, ScenarioError, builtin_names
from locodyn.scenarios.build import build_forces, build_gait
from locodyn.scenarios.runner import simulate_scenario

HERE = os.path.dirname(os.path.abspath(__file__))
#: relative agreement of a rollout run in segments with one run, fixed step (round-off)
CHUNK_TOL = 1e-12
#: energy-balance residual relative to the work done, rk4 at the scenarios' steps
ENERGY_TOL = 1e-6
#: |h_G| (N s, N m s) of the free-floating satellite, which starts at zero momentum (rotor momentum ~5 N m s)
MOMENTUM_TOL = 1e-9
#: the simulated hub pose after each rotor cycle against the geometric phase (rk4 at dt = 5 ms)
PHASE_TOL = 1e-8
#: the eel scenario against examples/eel_swimming.py, one simulate call there, segments here
EXAMPLE_TOL = 1e-9
#: the damped torsional oscillator of a spring-loaded rotor against its closed form (rk4 at 2 ms)
SPRING_TOL = 1e-8
#: ∫ c ṙ² dt by the trapezoid rule on the 10 ms samples against the energy the damper took
TRAPEZOID_RTOL = 1e-3
#: the MP4's duration (s) against frames / fps: the container's rounding, well under one frame
MP4_DURATION_TOL = 0.02

MINIMAL = """
duration = 0.2
[model]
name = "snake3d"
parameters = { n_links = 3 }
[gait]
kind = "sinusoid"
amplitude = 0.3
frequency = 1.0
[environment]
gravity = [0.0, 0.0, 0.0]
[outputs]
plots = false
animation = false
"""


def _write(tmp_path, text, name="s.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def _error(capsys, argv, *fragments, code=2):
    rc = main(argv)
    captured = capsys.readouterr()
    assert rc == code, captured.err
    lines = [line for line in captured.err.splitlines() if not line.startswith("locodyn: compiling")]
    assert len(lines) == 1 and lines[0].startswith("locodyn: error: "), captured.err
    for fragment in fragments:
        assert fragment in lines[0], (fragment, lines[0])
    return lines[0]


# --- built-in scenarios -------------------------------------------------------------------


def test_list_prints_a_line_per_builtin(capsys):
    assert {"snake_ground", "falling_cat", "snake3d", "snake_rolling", "eel_swimming", "satellite",
            "wheeled_snake", "snakeboard", "four_bar", "chaplygin_sleigh", "purcell"} <= set(builtin_names())
    assert main(["list"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [line.split()[0] for line in lines] == builtin_names()
    assert all(len(line.split(None, 1)[1]) > 10 for line in lines)  # each with its description


def test_wheeled_snake_follows_its_kinematic_connection():
    """The wheeled_snake scenario (constraints from the model): its head moves as the forward
    locomotion kinematics of its wheels says (to 1e-6), no wheel slips sideways (1e-10)."""
    from locodyn.constraints import builtin_constraints, constraint_jacobian

    result = Scenario.builtin("wheeled_snake", ["duration=2.0"]).run()
    tr = result.trajectory
    model = ld.load("wheeled_snake")
    cs = builtin_constraints(model)
    gait = ld.gaits.sinusoid([0.25, 0.25], [0.5, 0.5], [0.0, np.pi / 2], [0.35, -0.35])
    kin = ld.forward_locomotion_kinematics(model, cs, gait, 2.0, steps=2000)
    np.testing.assert_allclose(tr.q, kin.q[::10], rtol=0, atol=1e-6)
    slip = max(np.max(np.abs(constraint_jacobian(model, cs, q)[0] @ v)) for q, v in zip(tr.q[::20], tr.v[::20]))
    assert slip < 1e-10, slip
    assert tr.multipliers.shape == (len(tr), 3)
    assert result.summary["net_displacement_m"][0] > 0.05


def test_purcell_scenario_swims_its_geometric_phase():
    """One stroke of the purcell scenario (links of 10 kg/m³ in RFT) ends where the zero-Reynolds
    motion does, the geometric phase of the viscous connection, to 1e-3 of the phase (measured
    3.6e-4: the O(ρ) inertial correction and the start from the mechanical connection)."""
    from locodyn.forces import ResistiveForceTheory

    tr = Scenario.builtin("purcell", ["duration=1.0"]).run().trajectory
    loop = ld.gaits.sinusoid([0.7, 0.4], 1.0, [0.0, 1.2], offset=[0.2, -0.1])
    phase = ld.geometric_phase(ld.load("purcell"), loop, drag=ResistiveForceTheory(1.3, 2.6))
    x, y, th = tr.q[-1, :3]
    G = np.array([[np.cos(th), -np.sin(th), x], [np.sin(th), np.cos(th), y], [0.0, 0.0, 1.0]])
    assert np.abs(G - phase.displacement).max() < 1e-3 * np.abs(phase.twist).max()
    assert np.abs(phase.twist).max() > 1e-3, "the stroke should move the swimmer"


def test_four_bar_scenario_keeps_its_loop():
    """The four_bar scenario: the crank turns about three times under its torque, the loop stays
    closed (drift below 1e-8 m; measured 5.2e-9 over 3 s at dt = 1e-3), the energy balance closes."""
    from locodyn.constraints import builtin_constraints, constraint_residual

    tr = Scenario.builtin("four_bar").run().trajectory
    model = ld.load("four_bar")
    cs = builtin_constraints(model)
    assert tr.q[-1, 0] - tr.q[0, 0] > 2 * np.pi
    drift = max(np.max(np.abs(constraint_residual(model, cs, q).phi)) for q in tr.q)
    assert drift < 1e-8, drift
    assert np.max(np.abs(tr.energy_residual())) < 1e-8


def test_chaplygin_sleigh_scenario_trades_spin_for_speed():
    """Energy conserved (1e-8 relative), no lateral velocity at the blade (1e-10), the spin
    decays while the forward speed grows (the sleigh's closed-form behaviour)."""
    tr = Scenario.builtin("chaplygin_sleigh").run().trajectory
    E = tr.kinetic_energy
    assert np.max(np.abs(E - E[0])) < 1e-8 * E[0]
    assert np.max(np.abs(tr.v[:, 1])) < 1e-10
    assert tr.v[-1, 2] < 0.5 * tr.v[0, 2] and tr.v[-1, 0] > tr.v[0, 0]


def test_snakeboard_scenario_rolls_without_lateral_slip():
    from locodyn.constraints import builtin_constraints, constraint_jacobian

    result = Scenario.builtin("snakeboard", ["duration=2.0"]).run()
    tr = result.trajectory
    model = ld.load("snakeboard")
    cs = builtin_constraints(model)
    slip = max(np.max(np.abs(constraint_jacobian(model, cs, q)[0] @ v)) for q, v in zip(tr.q[::20], tr.v[::20]))
    assert slip < 1e-10, slip
    assert result.summary["net_displacement_m"][0] > 0.02


def test_lugre_ground_scenario(tmp_path):
    """LuGre friction from a scenario file: one segment (its bristle state carried through the
    whole run), the bristles recorded, the energy balance closed."""
    text = MINIMAL.replace('name = "snake3d"', 'name = "snake_ground"').replace("n_links = 3", "n_links = 4") \
        .replace("gravity = [0.0, 0.0, 0.0]", "gravity = [0.0, 0.0, -9.81]") + \
        "[environment.ground]\nfriction = { static = 0.6, kinetic = 0.4, stiffness = 200.0, damping = 2.0 }\n" \
        "[integrator]\nmethod = \"adaptive\"\ndt = 0.01\n"
    result = Scenario.from_toml(_write(tmp_path, text)).run()
    tr = result.trajectory
    assert tr.force_state is not None and tr.force_state.shape == (len(tr), 3 * tr.contacts.point.shape[1])
    assert np.abs(tr.force_state).max() > 0.0
    assert np.max(np.abs(tr.energy_residual())) < 1e-6


def test_snake_ground_crawls_forward():
    result = Scenario.builtin("snake_ground", ["duration=2.0"]).run()
    s, tr = result.summary, result.trajectory
    # one cycle after the 1 s ramp: forward (+x, against the head-to-tail wave), barely sideways
    assert s["net_displacement_m"][0] > 0.008
    assert abs(s["net_displacement_m"][1]) < 0.3 * s["net_displacement_m"][0]
    assert s["mean_speed_m_s"] > 0.005 and "last 1 gait cycle" in s["mean_speed_over"]
    # on the ground, its weight on the contacts; the muscles' work into friction
    assert np.all(np.abs(tr.q[:, 2] - 0.01) < 1e-3)
    weight = s["total_mass_kg"] * 9.81
    np.testing.assert_allclose(tr.contacts.normal_force[-1, :, 2].sum(), weight, rtol=0.05)
    assert s["joint_work_J"] > 0 and s["dissipated_energy_J"] > 0.5 * s["joint_work_J"]
    assert s["cost_of_transport"] == pytest.approx(s["joint_work_J"] / (weight * s["net_displacement_horizontal_m"]))
    assert s["energy_residual_relative"] < ENERGY_TOL
    assert abs(s["heading_change_rad"]) < 0.3
    assert s["peak_torque_N_m"] >= s["rms_torque_N_m"] > 0
    assert set(s["peak_torques_N_m"]) == set(ld.load("snake_ground").joint_names)
    assert len(tr) == 201 and tr.t[-1] == pytest.approx(2.0)  # one sample every 0.01 s
    # the summary's centre of mass (from the forward kinematics) is center_of_mass's
    from locodyn.scenarios.runner import centers_of_mass

    np.testing.assert_allclose(centers_of_mass(result.model, tr.q[::50]), ld.center_of_mass(result.model, tr.q[::50]),
                               rtol=0, atol=1e-14)


def test_falling_cat_turns_over_as_the_example_does():
    sys.path.insert(0, os.path.join(HERE, "..", "examples"))
    try:
        import falling_cat
    finally:
        sys.path.pop(0)
    expected = falling_cat.main(verbose=False)
    result = Scenario.builtin("falling_cat").run()
    s = result.summary
    assert result.scenario.spec.gait.amplitude[0] == pytest.approx(expected["amplitude"], rel=1e-9)
    assert s["rotation_angle_rad"] == pytest.approx(expected["turned"], abs=1e-6)
    assert s["rotation_angle_rad"] == pytest.approx(np.pi, abs=1e-3)
    # from upside down to upright (the front half's back, body z, along the world's up)
    assert s["up_axis_start"] == pytest.approx(expected["up_start"], abs=1e-9) == -1.0
    assert s["up_axis_end"] == pytest.approx(expected["up_end"], abs=1e-6) and s["up_axis_end"] > 0.99
    # zero momentum, no force: the centre of mass stays put
    assert np.linalg.norm(s["net_displacement_m"]) < 1e-8
    assert s["energy_residual_relative"] < ENERGY_TOL


def test_snake_rolling_rolls_as_the_example_does():
    sys.path.insert(0, os.path.join(HERE, "..", "examples"))
    try:
        import snake_rolling_void
    finally:
        sys.path.pop(0)
    expected = snake_rolling_void.main(verbose=False)
    s = Scenario.builtin("snake_rolling").run().summary
    roll = float(expected["simulated_rolls"][-1])
    turned = abs(np.angle(np.exp(1j * roll)))  # the angle of that rotation, in [0, π]
    assert turned > 0.05 and s["rotation_angle_rad"] == pytest.approx(turned, abs=1e-7)
    assert np.linalg.norm(s["net_displacement_m"]) < 1e-8 and s["energy_residual_relative"] < ENERGY_TOL


def test_snake3d_in_void_keeps_its_centre_of_mass():
    s = Scenario.builtin("snake3d", ["duration=1.5"]).run().summary
    assert np.linalg.norm(s["net_displacement_m"]) < 1e-8
    assert s["rotation_angle_rad"] > 0.05  # but it turns: zero momentum is not zero rotation
    assert s["energy_residual_relative"] < ENERGY_TOL and s["cost_of_transport"] is None


def _example(name):
    sys.path.insert(0, os.path.join(HERE, "..", "examples"))
    try:
        return __import__(name)
    finally:
        sys.path.pop(0)


def test_eel_swims_head_first_as_the_example_does():
    cycles = 3  # the 1 s ramp, then 2 cycles
    expected = _example("eel_swimming").main(cycles=cycles, verbose=False)
    result = Scenario.builtin("eel_swimming", [f"duration={float(cycles)}"]).run()
    s, tr = result.summary, result.trajectory
    # the head's (base origin's) speed over each cycle, as the example measures it
    starts = tr.q[[int(np.argmin(np.abs(tr.t - k))) for k in range(cycles + 1)], :2]
    speeds = np.linalg.norm(np.diff(starts, axis=0), axis=1)
    np.testing.assert_allclose(speeds, expected["speeds"], rtol=EXAMPLE_TOL, atol=0)
    # forward, head first: the head (+x of the base at t = 0) leads, the heading barely turns
    d = np.asarray(s["net_displacement_m"])
    assert d[0] > 0.3 and abs(d[1]) < 0.1 * d[0] and abs(s["heading_change_rad"]) < 0.1
    assert speeds[-1] > speeds[0] > 0  # speeding up after the ramp
    # the fluid's three parts are there: added mass (the model's sections), drag and the tail force
    assert [type(f).__name__ for f in build_forces(result.scenario.spec, result.model)] == \
        ["LighthillTail", "QuadraticDrag"]
    assert result.model.total_mass > 0 and np.any(result.model.added_inertias)
    # the energy balance closes; the water took energy (drag, the wake)
    assert s["energy_residual_relative"] < ENERGY_TOL and s["dissipated_energy_J"] > 0
    assert expected["energy_residual"] < ENERGY_TOL * expected["external_work"] + 1e-12


def test_eel_without_lighthill_or_drag_swims_otherwise():
    base = ["duration=2.0", "outputs.interval=0.1"]
    full = Scenario.builtin("eel_swimming", base).run().summary["net_displacement_m"][0]
    no_tail = Scenario.builtin("eel_swimming", base + ["environment.fluid.lighthill=false"]).run().summary
    assert no_tail["net_displacement_m"][0] != pytest.approx(full, rel=1e-3)
    assert no_tail["energy_residual_relative"] < ENERGY_TOL


def test_satellite_reorients_at_zero_momentum():
    scenario = Scenario.builtin("satellite")
    result = scenario.run()
    s, tr, sat = result.summary, result.trajectory, result.model
    h = ld.centroidal_momentum(sat, tr.q, tr.v)
    assert np.abs(h).max() < MOMENTUM_TOL
    # while its attitude changes: after each cycle of the rotor loop, the geometric phase's pose
    gait, _, period = build_gait(scenario.spec, sat)
    phase = ld.geometric_phase(sat, gait, period=period)
    cycles = int(round(s["duration_s"] / period))
    assert cycles == 4
    for k in range(1, cycles + 1):
        i = int(np.argmin(np.abs(tr.t - k * period)))
        H = ld.frame_pose(sat, tr.q[i], "hub")
        np.testing.assert_allclose(H, np.linalg.matrix_power(phase.displacement, k), rtol=0, atol=PHASE_TOL)
    assert s["rotation_angle_rad"] > 0.3  # about 20 degrees
    assert np.linalg.norm(s["net_displacement_m"]) < 1e-9 and s["energy_residual_relative"] < ENERGY_TOL


SPRING = """
duration = 1.0
[model]
name = "satellite"
[gait]
kind = "constant"                    # rotor_x, rotor_y held at 0: rotor_z the one passive joint
joints = ["rotor_x", "rotor_y"]
[environment]
gravity = [0.0, 0.0, 0.0]
[joints]
stiffness = { rotor_z = 2.0 }
damping = { rotor_z = 0.05 }
rest = 0.1
[initial]
joints = { rotor_z = 0.6 }
[integrator]
dt = 0.002
[outputs]
interval = 0.01
plots = false
animation = false
viewer = false
"""


def test_joint_spring_and_damper_ring_as_a_damped_oscillator(tmp_path):
    # axisymmetric rotors: a constant connection, so rotor_z is an exact linear oscillator
    # I r'' = -k (r - r0) - c r' with I = w^T M w, w the zero-momentum velocity per unit r'
    result = Scenario.from_toml(_write(tmp_path, SPRING)).run()
    sat, tr = result.model, result.trajectory
    j = 6 + list(sat.joint_names).index("rotor_z")
    w = np.zeros(sat.nv)
    w[j] = 1.0
    w[:6] = -ld.mechanical_connection(sat, np.zeros(3))[:, 2]
    inertia = float(w @ ld.crba(sat, sat.neutral()) @ w)
    k, c, rest, r0 = 2.0, 0.05, 0.1, 0.6
    omega, zeta = np.sqrt(k / inertia), c / (2.0 * np.sqrt(k * inertia))
    wd = omega * np.sqrt(1.0 - zeta ** 2)
    t = tr.t
    expected = rest + (r0 - rest) * np.exp(-zeta * omega * t) * (np.cos(wd * t) + zeta / np.sqrt(1 - zeta ** 2) *
                                                                  np.sin(wd * t))
    np.testing.assert_allclose(tr.q[:, 7 + j - 6], expected, rtol=0, atol=SPRING_TOL)
    assert np.abs(ld.centroidal_momentum(sat, tr.q, tr.v)).max() < MOMENTUM_TOL
    # the spring-damper torque is joint work: kinetic + spring energy falls by the damper's ∫ c ṙ² dt
    r, rdot = tr.q[:, 7 + j - 6], tr.v[:, j]
    mechanical = tr.kinetic_energy + 0.5 * k * (r - rest) ** 2
    assert np.all(np.diff(mechanical) <= 1e-12)
    damper = np.trapezoid(c * rdot ** 2, tr.t)
    assert mechanical[0] - mechanical[-1] == pytest.approx(damper, rel=TRAPEZOID_RTOL)
    np.testing.assert_allclose(tr.joint_work, tr.kinetic_energy - tr.kinetic_energy[0], rtol=0, atol=1e-9)


# --- segments -------------------------------------------------------------------------------


def test_segments_equal_one_run_for_fixed_steps():
    spec = Scenario.builtin("snake_ground", ["duration=0.61", "outputs.interval=0.0"]).spec  # not a multiple
    _, one, _ = simulate_scenario(spec, segment_steps=10 ** 9)
    _, many, _ = simulate_scenario(spec, segment_steps=97)
    assert len(one) == len(many) == 3051 and one.stats["steps"] == many.stats["steps"] == 3050
    np.testing.assert_allclose(many.t, one.t, rtol=0, atol=1e-13)
    for name in ("q", "v", "tau", "base_acc", "joint_work", "external_work", "kinetic_energy",
                 "external_potential"):
        a, b = getattr(many, name), getattr(one, name)
        np.testing.assert_allclose(a, b, rtol=0, atol=CHUNK_TOL * max(1.0, np.abs(b).max()), err_msg=name)
    np.testing.assert_allclose(many.contacts.normal_force, one.contacts.normal_force, rtol=0,
                               atol=CHUNK_TOL * np.abs(one.contacts.normal_force).max())
    # the recorded samples are the rows of the full run on the sample grid
    spec2 = Scenario.builtin("snake_ground", ["duration=0.61"]).spec
    _, sampled, _ = simulate_scenario(spec2)
    rows = np.unique(np.r_[np.arange(0, 3051, 50), 3050])
    np.testing.assert_allclose(sampled.q, one.q[rows], rtol=0, atol=CHUNK_TOL)


def test_segments_depend_on_the_step_counts_only(monkeypatch):
    """The segments double from the first (50 steps, a multiple of the stride) up to 1/10 of the
    run, and tile it exactly; a run under a clock 1000× slower gives the same numbers bit for bit
    (they were sized by wall time before, so a loaded machine cut them, and moved the results,
    differently)."""
    from locodyn.scenarios import runner

    spec = Scenario.builtin("snake3d", ["duration=2.0"]).spec
    plan = runner.Plan.of(spec)
    sizes, k0, size = [], 0, plan.segment
    while k0 < plan.steps:
        k1 = plan.end(k0, size)
        sizes.append(k1 - k0)
        size, k0 = plan.size(k1 - k0), k1
    assert plan.steps == 2000 and plan.stride == 20
    assert sizes == [60, 120] + [200] * 9 + [20]
    _, fast, _ = simulate_scenario(spec)
    clock = time.perf_counter
    monkeypatch.setattr(runner.time, "perf_counter", lambda: 1000.0 * clock())
    _, slow, _ = simulate_scenario(spec)
    for name in ("t", "q", "v", "tau", "joint_work"):
        assert np.array_equal(getattr(fast, name), getattr(slow, name)), name


def test_adaptive_segments_agree_to_the_tolerance():
    spec = Scenario.builtin("falling_cat", ["duration=0.5", "integrator.method='adaptive'", "integrator.rtol=1e-9",
                                            "integrator.atol=1e-11", "integrator.dt=0.01"]).spec
    _, one, _ = simulate_scenario(spec, segment_steps=10 ** 9)
    _, many, _ = simulate_scenario(spec, segment_steps=5)
    np.testing.assert_allclose(many.q, one.q, rtol=0, atol=1e-7)


# --- round trip ------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["snake_ground", "falling_cat", "snake3d", "snake_rolling", "eel_swimming",
                                  "satellite", "wheeled_snake", "snakeboard", "purcell"])
def test_print_config_round_trip(capsys, tmp_path, name):
    assert main(["run", name, "--print-config", "--set", "gait.amplitude=0.5", "--duration", "1.5"]) == 0
    text = capsys.readouterr().out
    path = _write(tmp_path, text, "resolved.toml")
    assert main(["run", str(path), "--print-config"]) == 0
    assert capsys.readouterr().out == text
    again = Scenario.from_toml(path)
    assert again == Scenario.builtin(name, ["gait.amplitude=0.5", "duration=1.5"])
    assert again.spec.duration == 1.5 and again.spec.integrator.method == "rk4"


def test_default_serpenoid_positions_are_the_arc_lengths():
    from locodyn.scenarios.build import arc_positions

    model = ld.load("snake_ground", n_links=5)
    np.testing.assert_allclose(arc_positions(model, model.joint_names), 0.05 * np.arange(1, 5), rtol=1e-14)
    W_p = ld.forward_kinematics(model, model.neutral())[:, :3, 3]
    np.testing.assert_allclose(arc_positions(model, ["joint_3"]), [np.linalg.norm(W_p[3])], rtol=1e-14)


def test_relative_paths_resolve_against_the_file(tmp_path):
    (tmp_path / "sub").mkdir()
    csv = tmp_path / "sub" / "gait.csv"
    t = np.linspace(0, 1, 11)
    csv.write_text("t,joint_1,joint_2\n" + "\n".join(f"{x},{0.2 * np.sin(6 * x)},{0.1 * x}" for x in t) + "\n")
    path = _write(tmp_path / "sub", MINIMAL.replace('kind = "sinusoid"\namplitude = 0.3\nfrequency = 1.0',
                                                    'kind = "csv"\nfile = "gait.csv"'))
    scenario = Scenario.from_toml(path)
    assert scenario.spec.gait.file == str(csv)
    tr = scenario.run().trajectory
    np.testing.assert_allclose(tr.q[-1, 7:], [0.2 * np.sin(6 * 0.2), 0.02], atol=1e-3)


# --- errors ----------------------------------------------------------------------------------

ERRORS = [
    ("unknown_top_key", "speed = 3\n" + MINIMAL, ["unknown key 'speed'", "allowed keys: name, description, duration"]),
    ("unknown_gait_key", MINIMAL.replace("frequency = 1.0", "frequency = 1.0\namplitud = 2"),
     ["gait: unknown key 'amplitud'", "allowed keys:", "amplitude", "frequency", "ramp"]),
    ("unknown_ground_key", MINIMAL + "[environment.ground]\nstiff = 3\n",
     ["environment.ground: unknown key 'stiff'", "stiffness", "slip_velocity"]),
    ("wrong_type", MINIMAL.replace("duration = 0.2", 'duration = "long"'), ["duration:", "valid number", "'long'"]),
    ("bool_for_number", MINIMAL.replace("amplitude = 0.3", "amplitude = true"), ["gait.amplitude", "True"]),
    ("negative_dt", MINIMAL + "[integrator]\ndt = -1e-3\n", ["integrator.dt", "greater than 0", "-0.001"]),
    ("zero_duration", MINIMAL.replace("duration = 0.2", "duration = 0"), ["duration", "greater than 0"]),
    ("ground_stiffness", MINIMAL + "[environment.ground]\nstiffness = 0.0\n", ["environment.ground.stiffness"]),
    ("friction_negative", MINIMAL + "[environment.ground]\nfriction = { forward = -1, backward = 1, lateral = 1 }\n",
     ["environment.ground.friction.forward", "greater than or equal to 0"]),
    ("unknown_gait_kind", MINIMAL.replace('kind = "sinusoid"', 'kind = "wiggle"'),
     ["gait.kind", "'wiggle'", "serpenoid"]),
    ("unknown_joint", MINIMAL.replace("frequency = 1.0", 'frequency = 1.0\njoints = ["joint_1", "elbow"]'),
     ["gait.joints", "unknown joint 'elbow'", "joint_2"]),
    ("unknown_initial_joint", MINIMAL + "[initial]\njoints = { knee = 0.1 }\n", ["initial.joints", "'knee'"]),
    ("wrong_count", MINIMAL.replace("amplitude = 0.3", "amplitude = [0.3, 0.2, 0.1]"),
     ["gait.amplitude", "2 values"]),
    ("model_parameter", MINIMAL.replace("n_links = 3", "n_links = 0"), ["model.parameters", "n_links"]),
    ("unknown_model", MINIMAL.replace('name = "snake3d"', 'name = "dragon"'), ["model.name", "'dragon'"]),
    ("no_model", "duration = 1.0\n", ["model: missing (required)"]),
    ("urdf_missing", MINIMAL.replace('name = "snake3d"\nparameters = { n_links = 3 }', 'urdf = "robot.urdf"'),
     ["model.urdf", "robot.urdf"]),
    ("csv_missing", MINIMAL.replace('kind = "sinusoid"\namplitude = 0.3\nfrequency = 1.0',
                                    'kind = "csv"\nfile = "none.csv"'), ["gait.file", "none.csv"]),
    ("toml_syntax", MINIMAL.replace("frequency = 1.0", "frequency = = 1.0"), ["line 9", "invalid TOML"]),
    ("rtol_for_rk4", MINIMAL + "[integrator]\nrtol = 1e-6\n", ["integrator", "adaptive"]),
    ("unknown_fluid_key", MINIMAL + "[environment.fluid]\ndensty = 1.0\n",
     ["environment.fluid: unknown key 'densty'", "density", "lighthill"]),
    ("fluid_density", MINIMAL + "[environment.fluid]\ndensity = -1.0\n",
     ["environment.fluid.density", "greater than 0", "-1.0"]),
    ("fluid_twice", MINIMAL.replace("gravity = [0.0, 0.0, 0.0]", "gravity = [0.0, 0.0, 0.0]\nfluid_density = 1000.0")
     + "[environment.fluid]\n", ["environment:", "give the fluid once", "fluid.density = 1000.0"]),
    ("fluid_tail_frame", MINIMAL + "[environment.fluid]\ntail_frame = \"fin\"\n",
     ["environment.fluid.tail_frame", "no frame 'fin'", "lighthill = false"]),
    ("fluid_semi_axes", MINIMAL + "[environment.fluid]\ntail_semi_axes = [0.01, 0.0]\n",
     ["environment.fluid", "tail_semi_axes", "> 0", "[0.01, 0.0]"]),
    ("joint_damping", MINIMAL + "[joints]\ndamping = -0.1\n", ["joints", "damping", ">= 0", "-0.1"]),
    ("joint_spring_unknown", MINIMAL + "[joints]\nstiffness = { knee = 1.0 }\n",
     ["joints.stiffness", "unknown joint 'knee'"]),
    ("joint_spring_driven", MINIMAL + "[joints]\nstiffness = { joint_1 = 1.0 }\n",
     ["joints.stiffness.joint_1", "the gait drives"]),
    ("joint_spring_type", MINIMAL + "[joints]\nrest = \"up\"\n", ["joints.rest", "'up'"]),
    ("constraints_none", MINIMAL + "[constraints]\n", ["constraints.model", "no built-in constraints", "wheeled_snake"]),
    ("lugre_order", MINIMAL + "[environment.ground]\nfriction = { static = 0.3, kinetic = 0.5, stiffness = 1.0 }\n",
     ["environment.ground.friction", "must not exceed static"]),
    ("lugre_key", MINIMAL + "[environment.ground]\nfriction = { static = 0.6, kinetic = 0.5, stifness = 1.0 }\n",
     ["environment.ground.friction.stiffness: missing", "unknown key 'stifness'", "stribeck_velocity"]),
    ("torque_driven", MINIMAL + "[joints]\ntorque = { joint_1 = 1.0 }\n", ["joints.torque.joint_1", "the gait drives"]),
    ("torque_unknown", MINIMAL + "[joints]\ntorque = { knee = 1.0 }\n", ["joints.torque", "unknown joint 'knee'"]),
    ("constraints_alpha", MINIMAL + "[constraints]\nstabilization = -1.0\n",
     ["constraints.stabilization", "greater than or equal to 0"]),
]


@pytest.mark.parametrize("text, fragments", [c[1:] for c in ERRORS], ids=[c[0] for c in ERRORS])
def test_input_errors_name_file_and_key(capsys, tmp_path, text, fragments):
    path = _write(tmp_path, text)
    out = tmp_path / "out"
    line = _error(capsys, ["run", str(path), "--out", str(out)], *fragments)
    assert line.startswith(f"locodyn: error: {path}: ")
    assert not out.exists()
    with pytest.raises(ScenarioError):
        Scenario.from_toml(path).run()


def test_command_line_input_errors(capsys, tmp_path):
    _error(capsys, ["run", "no_such_scenario"], "unknown scenario 'no_such_scenario'", "snake_ground")
    _error(capsys, ["run", "arm7"], "it is a model", "locodyn info arm7 --timings")
    missing = tmp_path / "missing.toml"
    _error(capsys, ["run", str(missing)], str(missing), "cannot read")
    _error(capsys, ["run", "snake3d", "--set", "gait.amplitude"], "--set", "key=value")
    _error(capsys, ["run", "snake3d", "--set", "integrator.method=rk5"], "integrator.method", "'rk5'")
    _error(capsys, ["run", "snake3d", "--dt", "0"], "integrator.dt", "greater than 0")
    _error(capsys, ["run", "snake3d", "--duration", "-1"], "duration", "greater than 0")
    not_dir = _write(tmp_path, "keep me", "results")
    _error(capsys, ["run", "snake3d", "--out", str(not_dir)], "found a file")
    assert not_dir.read_text() == "keep me"
    busy = tmp_path / "busy"
    busy.mkdir()
    (busy / "notes.txt").write_text("mine")
    _error(capsys, ["run", "snake3d", "--out", str(busy)], "not empty")
    assert os.listdir(busy) == ["notes.txt"]


# --- outputs ---------------------------------------------------------------------------------


def test_run_writes_results_and_replaces_an_earlier_run(capsys, tmp_path):
    out = tmp_path / "deep" / "cat"
    assert main(["run", "falling_cat", "--out", str(out), "--duration", "1", "--set", "outputs.csv=true",
                 "--set", "outputs.frames=8"]) == 0
    captured = capsys.readouterr()
    assert "rotation" in captured.out and f"into {out}" in captured.out
    assert "t = 1.000 / 1.000 s (100%)" in captured.err  # plain progress lines (not a terminal)
    mp4 = ["animation.mp4"] if shutil.which("ffmpeg") else []
    assert sorted(os.listdir(out)) == sorted(["animation.gif", "base_attitude.png", "base_path.png", "energy.png",
                                              "joint_angles.png", "scenario.toml", "summary.json", "torques.png",
                                              "trajectory.csv", "trajectory.npz", "viewer.html"] + mp4)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["rotation_angle_rad"] == pytest.approx(np.pi / 4, abs=1e-3) and summary["wall_time_s"] > 0
    tr = ld.Trajectory.load(out / "trajectory.npz")
    assert len(tr) == 51 and tr.t[-1] == pytest.approx(1.0)
    assert Scenario.from_toml(out / "scenario.toml").spec.duration == 1.0
    assert (out / "animation.gif").read_bytes()[:6] == b"GIF89a"
    # again, quiet, without plots: the earlier results are replaced whole
    assert main(["run", "falling_cat", "--out", str(out), "--duration", "0.5", "--quiet",
                 "--set", "outputs.plots=false", "--set", "outputs.animation=false",
                 "--set", "outputs.viewer=false"]) == 0
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == ""
    assert sorted(os.listdir(out)) == ["scenario.toml", "summary.json", "trajectory.npz"]
    assert sorted(os.listdir(tmp_path / "deep")) == ["cat"]  # no temporary folder left


def _ffprobe(path) -> dict:
    out = subprocess.run(["ffprobe", "-v", "error", "-count_frames", "-show_entries",
                          "format=format_name,duration:stream=codec_type,nb_read_frames,width,height",
                          "-of", "json", str(path)], capture_output=True, text=True, check=True).stdout
    info = json.loads(out)
    return {**info["format"], **info["streams"][0]}


def test_mp4_where_ffmpeg_is_present_and_a_note_where_not(capsys, tmp_path, monkeypatch):
    if shutil.which("ffmpeg") is None or shutil.which("ffprobe") is None:
        if os.environ.get("CI"):
            pytest.fail("ffmpeg/ffprobe missing in CI: .ci/run installs Debian's ffmpeg package")
        pytest.skip("ffmpeg/ffprobe not on PATH (outside CI)")
    from PIL import Image

    frames, fps = 8, 10
    argv = ["run", "falling_cat", "--duration", "1", "--set", "outputs.plots=false", "--set", "outputs.viewer=false",
            "--set", f"outputs.frames={frames}", "--set", f"outputs.fps={fps}"]
    assert main(argv + ["--out", str(tmp_path / "with")]) == 0
    assert "ffmpeg" not in capsys.readouterr().err
    gif = Image.open(tmp_path / "with" / "animation.gif")
    assert gif.n_frames == frames
    info = _ffprobe(tmp_path / "with" / "animation.mp4")
    assert "mp4" in info["format_name"].split(",") and info["codec_type"] == "video"
    assert int(info["nb_read_frames"]) == frames
    assert float(info["duration"]) == pytest.approx(frames / fps, abs=MP4_DURATION_TOL)
    assert (int(info["width"]), int(info["height"])) == gif.size  # 360 x 288: even, no padding
    assert "notes" not in json.loads((tmp_path / "with" / "summary.json").read_text())
    # ffmpeg hidden from PATH: no MP4, one note on stderr and in summary.json, exit 0
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))
    assert main(argv + ["--out", str(tmp_path / "without")]) == 0
    err = capsys.readouterr().err
    assert err.count("ffmpeg is not on PATH") == 1
    names = os.listdir(tmp_path / "without")
    assert "animation.gif" in names and "animation.mp4" not in names
    assert json.loads((tmp_path / "without" / "summary.json").read_text())["notes"] == [
        "ffmpeg is not on PATH: animation.mp4 not written (the GIF is)"]


def test_python_api_result(tmp_path):
    scenario = Scenario.from_toml(_write(tmp_path, MINIMAL))
    result = scenario.run()
    assert result.trajectory.q.shape == (21, 9) and result.summary["scenario"] == "s"
    plots = result.plot(tmp_path / "plots")
    assert len(plots) == 5 and all(os.path.getsize(p) > 1000 for p in plots)
    gif = result.animate(tmp_path / "snake.gif", frames=4)
    assert os.path.getsize(gif) > 1000
    names = result.save(tmp_path / "saved")
    assert names == ["scenario.toml", "summary.json", "trajectory.npz", "viewer.html"]


def test_failed_run_exits_1_and_leaves_nothing(capsys, tmp_path, monkeypatch):
    out = tmp_path / "out"
    assert main(["run", "falling_cat", "--out", str(out), "--duration", "0.2", "--quiet",
                 "--set", "outputs.plots=false", "--set", "outputs.animation=false",
                 "--set", "outputs.viewer=false"]) == 0
    before = (out / "summary.json").read_text()
    # the integration fails in the third segment: simulate's message, its times made the scenario's
    simulate, calls = ld.simulate, []

    def failing(*args, **kwargs):
        calls.append(kwargs["duration"])
        if len(calls) == 3:
            raise RuntimeError("simulate: the state (q, v) became non-finite at the output t = 0.01 s, after the "
                               "last finite one at t = 0.0075 s (...); try a smaller dt")
        return simulate(*args, **kwargs)

    monkeypatch.setattr(ld, "simulate", failing)
    line = _error(capsys, ["run", "falling_cat", "--out", str(out), "--duration", "1", "--quiet",
                           "--set", "outputs.interval=0"], "run:", "non-finite", "smaller dt", code=1)
    t0 = sum(calls[:2])
    assert f"t = {t0 + 0.01:g} s" in line and f"t = {t0 + 0.0075:g} s" in line
    assert (out / "summary.json").read_text() == before
    assert sorted(os.listdir(tmp_path)) == ["out"]


def test_interrupt_leaves_nothing(tmp_path):
    out = tmp_path / "results"
    env = dict(os.environ, PYTHONPATH=os.path.join(HERE, "..", "src") + os.pathsep + os.environ.get("PYTHONPATH", ""))
    proc = subprocess.Popen([sys.executable, "-m", "locodyn", "run", "snake_ground", "--out", str(out),
                             "--duration", "60"], cwd=tmp_path, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        # wait for the first progress line: the run is under way, its temporary folder exists
        deadline = time.time() + 300
        while time.time() < deadline:
            line = proc.stderr.readline()
            if line.startswith("locodyn: t ="):
                break
            assert line, "the run ended before reporting progress"
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, err
    assert "interrupted" in err
    assert os.listdir(tmp_path) == []


# --- docs --------------------------------------------------------------------------------------

DOCS = os.path.join(HERE, "..", "docs", "scenarios.md")


def _schema_keys():
    from locodyn.scenarios import schema as S

    tables = [(S.ScenarioSpec, ""), (S.ModelSpec, "model."), (S.EnvironmentSpec, "environment."),
              (S.GroundSpec, "environment.ground."), (S.Friction, "environment.ground.friction."),
              (S.LuGreFriction, "environment.ground.friction."),
              (S.FluidSpec, "environment.fluid."), (S.JointsSpec, "joints."), (S.ConstraintsSpec, "constraints."),
              (S.InitialSpec, "initial."), (S.IntegratorSpec, "integrator."), (S.OutputsSpec, "outputs.")]
    tables += [(cls, "gait.") for cls in S.GAIT_KINDS.values()]
    tables += [(cls, "environment.drag.") for cls in S.DRAG_KINDS.values()]
    return {(cls, prefix + name) for cls, prefix in tables for name in cls.model_fields}


def test_every_key_and_default_is_documented():
    text = open(DOCS, encoding="utf-8").read()
    for cls, key in _schema_keys():
        field = cls.model_fields[key.rsplit(".", 1)[-1]]
        assert field.description, key
        assert f"| `{key}` |" in text, f"{key} is not in docs/scenarios.md"


def test_docs_examples_are_valid_scenarios(tmp_path):
    import re
    import tomllib

    text = open(DOCS, encoding="utf-8").read()
    blocks = re.findall(r"```toml\n(.*?)```", text, flags=re.S)
    assert len(blocks) == 3
    crawl, eel, tracked = (tomllib.loads(b) for b in blocks)
    Scenario.from_dict(tracked)  # valid (its files are the reader's)
    assert Scenario.from_dict(crawl) == Scenario.from_dict({**crawl, "name": "crawl"})
    s = Scenario.from_dict(eel, "eel").with_overrides(["duration=0.3", "outputs.plots=false"]).run().summary
    assert s["energy_residual_relative"] < ENERGY_TOL and s["dissipated_energy_J"] > 0


def test_interrupt_while_writing_leaves_the_earlier_results(capsys, tmp_path, monkeypatch):
    out = tmp_path / "out"
    quick = ["--duration", "0.2", "--quiet", "--set", "outputs.animation=false"]
    assert main(["run", "falling_cat", "--out", str(out), *quick]) == 0
    before = sorted(os.listdir(out)), (out / "summary.json").read_text()
    from locodyn.scenarios import outputs

    def interrupted(*args):
        raise KeyboardInterrupt

    monkeypatch.setattr(outputs, "plot", interrupted)  # Ctrl-C while the plots are drawn
    assert main(["run", "falling_cat", "--out", str(out), *quick, "--duration", "0.4"]) == 130
    assert "interrupted" in capsys.readouterr().err
    assert (sorted(os.listdir(out)), (out / "summary.json").read_text()) == before
    assert os.listdir(tmp_path) == ["out"]


def test_progress_bar_on_a_terminal_and_lines_otherwise():
    import io

    from locodyn.scenarios.runner import Progress

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    for stream, mode in ((Terminal(), "bar"), (io.StringIO(), "lines")):
        progress = Progress(4.0, stream=stream, label="demo")
        assert progress.mode == mode
        for k in range(1, 5):
            progress.update(float(k), 1000 * k)
        progress.close()
        text = stream.getvalue()
        if mode == "bar":
            assert "demo: 100%" in text and "4.000/4.000 s simulated" in text and "steps/s" in text
        else:
            assert text.splitlines()[-1].startswith("locodyn: t = 4.000 / 4.000 s (100%)")
            assert len(text.splitlines()) == 4 and "ETA" in text


def test_urdf_scenario_with_ground_and_drag(tmp_path):
    from test_cli import TOY_URDF

    (tmp_path / "toy.urdf").write_text(TOY_URDF)
    path = _write(tmp_path, """
duration = 0.3
[model]
urdf = "toy.urdf"
base = "free"
[gait]
kind = "sinusoid"
joints = ["shoulder"]
amplitude = 0.3
frequency = 2.0
ramp = 0.1
[environment.ground]
friction = 0.4
height = -0.48                         # the tip sphere touches it
slip_velocity = 0.01                   # mu N / (m v_s) = 2.7e3 /s < 2.8 / dt
[environment.drag]
kind = "viscous"
linear = 0.1
angular = 0.01
[initial]
position = [0.0, 0.0, 0.0]
[integrator]
dt = 5e-4
[outputs]
plots = false
animation = false
""")
    result = Scenario.from_toml(path).run()
    s = result.summary
    assert s["model"] == "toy" and s["base"] == "free" and list(s["peak_torques_N_m"]) == ["shoulder"]
    assert result.trajectory.contacts is not None
    assert s["energy_residual_relative"] < 1e-4 and s["dissipated_energy_J"] > 0


def test_first_run_prints_the_note_and_leaves_the_worker_to_simulate(capsys, tmp_path, monkeypatch):
    """The CLI says it compiles; the worker process is simulate's own (its articulated stage,
    tests/test_warmup.py) — here the rollout is compiled in this process already, so none starts."""
    from locodyn import _warmup, cli

    started = []

    class FakeWorker:
        def __init__(self, jobs):
            self.jobs, self.waits = list(jobs), 0
            started.append(self)

        def wait(self):
            self.waits += 1
            return True

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            return False

    monkeypatch.setattr(cli, "_rollout_cold", lambda: True)
    monkeypatch.setattr(_warmup, "missing", lambda jobs: list(jobs))
    monkeypatch.setattr(_warmup, "Worker", FakeWorker)
    monkeypatch.setattr(os, "cpu_count", lambda: 2)
    assert main(["run", "falling_cat", "--out", str(tmp_path / "o"), "--duration", "0.2",
                 "--set", "outputs.animation=false", "--set", "outputs.plots=false"]) == 0
    assert cli.COMPILING_ROLLOUT_NOTE in capsys.readouterr().err
    assert started == []
