"""Running a scenario: the rollout in segments (for progress reports), stitched into one
Trajectory, and its summary.

``simulate`` has no callback, and its whole rollout is one compiled kernel. So the runner splits
the duration into segments of whole steps, simulates each from the last state of the one before
with the gait shifted in time (:func:`locodyn.scenarios.build.shift`), and reports progress
between them. The work integrals are carried across segments. With a fixed-step integrator (rk4,
euler) every step is the one a single run takes, from the same state at the same time, so the
stitched trajectory equals a single run's to round-off (``tests/test_scenario.py`` asserts 1e-12
relative); the adaptive integrator restarts its step-size control at every segment, so its
result agrees with a single run to its tolerances, not to round-off.
"""

from __future__ import annotations

import math
import re
import sys
import time
from dataclasses import dataclass

import numpy as np

import locodyn as ld
from locodyn import _warmup
from locodyn.algorithms.kinematics import forward_kinematics
from locodyn.scenarios.build import (
    build_constraints,
    build_forces,
    build_gait,
    build_model,
    build_springs,
    initial_state,
)
from locodyn.scenarios.schema import ScenarioSpec
from locodyn.sim.trajectory import Contacts, Trajectory

#: a segment has at least this many steps, and at least 1/SEGMENTS of the run
MIN_SEGMENT_STEPS, SEGMENTS = 50, 100
#: each later segment is twice as long as the one before, up to 1/LONGEST_SEGMENTS of the run: a
#: simulate call costs about 2 ms of packing, so 100 short segments of a fast run would double its
#: time (measured on snake3d: 4000 steps in 1.23 s in 100 segments, 0.18 s in one), and sizes from
#: the step count alone make a run's result the same on any machine at any load
LONGEST_SEGMENTS = 10
#: the mean speed is taken over at most this many of the last gait cycles
SPEED_CYCLES = 2


@dataclass
class Plan:
    """The steps of a run: N steps of dt (the last one ending at ``duration``), a sample recorded
    every ``stride`` steps (and the last), a first segment of ``segment`` steps (a multiple of
    stride); later ones are sized by :meth:`size` (fixed when ``fixed``), from the step counts
    only, so that the segments and the result do not depend on the machine's speed."""

    dt: float
    duration: float
    steps: int
    stride: int
    segment: int
    fixed: bool

    @classmethod
    def of(cls, spec: ScenarioSpec, segment_steps=None) -> Plan:
        dt, duration = spec.integrator.dt, spec.duration
        steps = math.ceil(duration / dt - 1e-9)
        interval = spec.outputs.interval
        stride = max(1, round(interval / dt)) if interval > 0 else 1
        fixed = segment_steps is not None
        if not fixed:
            segment_steps = max(MIN_SEGMENT_STEPS, math.ceil(steps / SEGMENTS))
        return cls(dt, duration, steps, stride, cls._round(segment_steps, stride), fixed)

    @staticmethod
    def _round(n, stride):
        return max(stride, stride * math.ceil(n / stride))

    def size(self, previous) -> int:
        """Steps of the segment after one of ``previous`` steps: twice as many, at most
        1/:data:`LONGEST_SEGMENTS` of the run (and never fewer than the first segment's)."""
        if self.fixed:
            return self.segment
        longest = max(self.segment, self._round(math.ceil(self.steps / LONGEST_SEGMENTS), self.stride))
        return min(longest, self._round(2 * previous, self.stride))

    def end(self, k0, size) -> int:
        """The last step of the segment from step k0 of ``size`` steps; a last segment of one step
        shorter than dt (duration not a multiple of dt) joins this one."""
        k1 = min(k0 + size, self.steps)
        if self.steps - k1 == 1 and self.duration - k1 * self.dt < self.dt:
            k1 = self.steps
        return k1

    def local_duration(self, k0, k1) -> float:
        return (k1 - k0) * self.dt if k1 < self.steps else self.duration - k0 * self.dt


class Progress:
    """Progress of a run: a tqdm bar on a terminal, else a plain line on stderr every 10 %;
    nothing when quiet."""

    def __init__(self, duration, mode="auto", stream=None, label=""):
        self.duration, self.stream = duration, stream or sys.stderr
        self.mode = mode if mode != "auto" else ("bar" if self.stream.isatty() else "lines")
        self.bar, self.next_line, self.t_start = None, 0.1, time.perf_counter()
        if self.mode == "bar":
            from tqdm import tqdm

            self.bar = tqdm(total=duration, desc=label or "simulating", unit="s", file=self.stream,
                            bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.3f}/{total:.3f} s simulated "
                                       "[{elapsed}<{remaining}{postfix}]", leave=True)

    def update(self, t, steps):
        wall = time.perf_counter() - self.t_start
        rate = steps / wall if wall > 0 else float("nan")
        if self.bar is not None:
            self.bar.n = min(t, self.duration)
            self.bar.set_postfix_str(f"{rate:,.0f} steps/s", refresh=False)
            self.bar.refresh()
        elif self.mode == "lines" and (t >= self.next_line * self.duration - 1e-12 or t >= self.duration):
            eta = wall * (self.duration - t) / t if t > 0 else float("nan")
            print(f"locodyn: t = {t:.3f} / {self.duration:.3f} s ({100 * t / self.duration:.0f}%), "
                  f"{rate:,.0f} steps/s, ETA {eta:.1f} s", file=self.stream, flush=True)
            while self.next_line * self.duration <= t + 1e-12:
                self.next_line += 0.1

    def close(self):
        if self.bar is not None:
            self.bar.close()


def simulate_scenario(spec: ScenarioSpec, model=None, progress=None, segment_steps=None):
    """(model, Trajectory recorded every ``outputs.interval``, gait period or None) of ``spec``;
    ``progress`` an object with ``update(t, steps)`` or None; ``segment_steps`` steps per segment
    (None: about :data:`SEGMENTS` segments; ≥ the number of steps: one simulate call)."""
    model = build_model(spec) if model is None else model
    # a first run: the rollout's articulated solve compiles in a worker from now on
    _warmup.start_early(model.kernel_added is not None)
    gait, names, period = build_gait(spec, model)
    forces = build_forces(spec, model)
    q, v = initial_state(spec, model, gait, names)
    integ = spec.integrator
    plan = Plan.of(spec, segment_steps)
    if forces and ld.forces.bind_forces(model, forces).nstate:
        # a force model with state of its own (LuGre's bristles) runs in one segment: simulate
        # starts that state at zero
        plan = Plan.of(spec, plan.steps)
    kw = dict(dt=plan.dt, forces=forces, integrator=integ.method, rtol=integ.rtol, atol=integ.atol,
              imposed=names or None, **build_springs(spec, model, names))
    constraints = build_constraints(spec, model)
    if constraints is not None:
        kw.update(constraints=constraints, stabilization=spec.constraints.stabilization,
                  projection=spec.constraints.projection)
    parts, work_j, work_e, stats, steps = [], 0.0, 0.0, {}, 0
    k0, size = 0, plan.segment
    while k0 < plan.steps:
        k1 = plan.end(k0, size)
        d = plan.local_duration(k0, k1)
        t0 = k0 * plan.dt
        g = build_gait(spec, model, t0)[0] if (gait is not None and k0 > 0) else gait
        try:
            tr = ld.simulate(model, q, v, duration=d, gait=g, **kw)
        except RuntimeError as err:
            # simulate counts time from the segment's start: give the scenario's time
            raise RuntimeError(re.sub(r"t = ([-+0-9.eE]+) s", lambda m: f"t = {t0 + float(m.group(1)):g} s",
                                      str(err))) from None
        # keep the rows on the sample grid (global step k multiple of stride, and the last)
        k = k0 + np.arange(len(tr))
        keep = (k % plan.stride == 0) | (k == plan.steps)
        if k0 > 0:
            keep[0] = False  # the previous segment's last row
        parts.append((t0, tr, keep, work_j, work_e))
        work_j, work_e = work_j + tr.joint_work[-1], work_e + tr.external_work[-1]
        for key, value in tr.stats.items():
            stats[key] = stats.get(key, 0) + value
        q, v = tr.q[-1].copy(), tr.v[-1].copy()
        steps += tr.stats.get("steps", k1 - k0)
        if progress is not None:
            progress.update(t0 + d, steps)
        size = plan.size(k1 - k0)
        k0 = k1
    return model, stitch(parts, stats), period


def stitch(parts, stats) -> Trajectory:
    """One Trajectory of the kept rows of each segment (t0, tr, keep, W_joints(t0), W_external(t0))."""
    def cat(get):
        return np.concatenate([get(tr)[keep] for _, tr, keep, _, _ in parts])

    first = parts[0][1]
    contacts = None
    if first.contacts is not None:
        contacts = Contacts(first.contacts.names, *(cat(lambda tr, n=n: getattr(tr.contacts, n))
                                                    for n in ("point", "normal_force", "friction_force",
                                                              "slip_velocity")))
    return Trajectory(
        np.concatenate([t0 + tr.t[keep] for t0, tr, keep, _, _ in parts]),
        cat(lambda tr: tr.q), cat(lambda tr: tr.v), cat(lambda tr: tr.base_acc), cat(lambda tr: tr.tau),
        cat(lambda tr: tr.wrenches), cat(lambda tr: tr.kinetic_energy), cat(lambda tr: tr.potential_energy),
        first.joint_names, first.imposed, first.model_name, first.base, first.integrator, stats,
        joint_work=np.concatenate([wj + tr.joint_work[keep] for _, tr, keep, wj, _ in parts]),
        external_work=np.concatenate([we + tr.external_work[keep] for _, tr, keep, _, we in parts]),
        joint_power=cat(lambda tr: tr.joint_power), external_power=cat(lambda tr: tr.external_power),
        external_potential=cat(lambda tr: tr.external_potential), contacts=contacts,
        multipliers=None if first.multipliers is None else cat(lambda tr: tr.multipliers),
        constraint_rows=first.constraint_rows,
        force_state=None if first.force_state is None else cat(lambda tr: tr.force_state))


# --- summary --------------------------------------------------------------------------------


def base_rotations(model, Q) -> np.ndarray:
    """(N, 3, 3) the base attitude along a trajectory (identity for a fixed base)."""
    N = Q.shape[0]
    if model.base == "free":
        w, x, y, z = Q[:, 3], Q[:, 4], Q[:, 5], Q[:, 6]
        return np.stack([np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
                         np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
                         np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1)], 1)
    R = np.tile(np.eye(3), (N, 1, 1))
    if model.base == "planar":
        c, s = np.cos(Q[:, 2]), np.sin(Q[:, 2])
        R[:, 0, 0], R[:, 0, 1], R[:, 1, 0], R[:, 1, 1] = c, -s, s, c
    return R


def base_positions(model, Q) -> np.ndarray:
    """(N, 3) the base origin in the world (m)."""
    P = np.zeros((Q.shape[0], 3))
    if model.base == "free":
        P[:] = Q[:, :3]
    elif model.base == "planar":
        P[:, :2] = Q[:, :2]
    return P


def rpy(R) -> np.ndarray:
    """(N, 3) roll, pitch, yaw (rad) of R = Rz Ry Rx, yaw unwrapped."""
    pitch = np.arcsin(np.clip(-R[:, 2, 0], -1.0, 1.0))
    out = np.stack([np.arctan2(R[:, 2, 1], R[:, 2, 2]), pitch, np.arctan2(R[:, 1, 0], R[:, 0, 0])], -1)
    out[:, 0], out[:, 2] = np.unwrap(out[:, 0]), np.unwrap(out[:, 2])
    return out


def summarize(spec: ScenarioSpec, model, tr: Trajectory, period, wall_s: float) -> dict:
    """The ``summary.json`` of a run (SI units; null where a quantity is undefined)."""
    com = centers_of_mass(model, tr.q)
    disp = com[-1] - com[0]
    g = np.asarray(model.gravity, dtype=float)
    g_norm = float(np.linalg.norm(g))
    up = -g / g_norm if g_norm > 0 else np.array([0.0, 0.0, 1.0])
    horizontal = disp - (disp @ up) * up
    # mean speed of the CoM over the last cycles (after any ramp), else over the second half
    T = tr.t[-1]
    ramp = spec.gait.ramp if spec.gait is not None else 0.0
    if period is not None and T - ramp >= period:
        cycles = min(SPEED_CYCLES, int(math.floor((T - ramp) / period + 1e-9)))
        window = cycles * period
        speed_over = f"last {cycles} gait cycle{'s' if cycles > 1 else ''} ({window:g} s)"
    else:
        window = 0.5 * T
        speed_over = f"second half of the run ({window:g} s)"
    k = int(np.searchsorted(tr.t, T - window - 1e-9))
    speed = (com[-1] - com[k]) / (T - tr.t[k]) if T > tr.t[k] else np.zeros(3)
    R = base_rotations(model, tr.q)
    angles = rpy(R)
    R_net = R[0].T @ R[-1]
    rotation = float(np.arccos(np.clip((np.trace(R_net) - 1.0) / 2.0, -1.0, 1.0)))
    # heading: the base yaw at the end, averaged over the last gait cycle (the undulation cancels)
    if period is not None and T >= period:
        last = tr.t >= T - period - 1e-9
        y, t = angles[last, 2], tr.t[last]
        end_yaw = float(0.5 * np.sum((y[1:] + y[:-1]) * np.diff(t)) / (t[-1] - t[0])) if t.size > 1 \
            else float(angles[-1, 2])
    else:
        end_yaw = float(angles[-1, 2])
    heading = end_yaw - float(angles[0, 2])
    residual = tr.energy_residual()
    joint_work = float(tr.joint_work[-1])
    distance = float(np.linalg.norm(horizontal))
    weight = model.total_mass * g_norm
    cot = joint_work / (weight * distance) if weight > 0 and distance > 1e-9 else None
    tau = tr.tau[:, [list(tr.joint_names).index(n) for n in tr.imposed]] if tr.imposed else tr.tau
    peak = np.abs(tau).max(axis=0) if tau.size else np.zeros(0)
    rms = np.sqrt((tau ** 2).mean(axis=0)) if tau.size else np.zeros(0)
    names = list(tr.imposed) if tr.imposed else list(tr.joint_names)
    work_scale = max(float(np.abs(tr.joint_work).max()), float(np.abs(tr.external_work).max()),
                     float(np.abs(tr.energy - tr.energy[0]).max()))
    return {
        "scenario": spec.name,
        "model": model.name,
        "base": model.base,
        "duration_s": float(T),
        "samples": len(tr),
        "total_mass_kg": float(model.total_mass),
        "net_displacement_m": disp.tolist(),
        "net_displacement_horizontal_m": distance,
        "mean_speed_m_s": float(np.linalg.norm(speed - (speed @ up) * up)),
        "mean_velocity_m_s": speed.tolist(),
        "mean_speed_over": speed_over,
        "gait_period_s": period,
        "heading_change_rad": heading,
        "rotation_angle_rad": rotation,
        "up_axis_start": float(R[0, :, 2] @ up),
        "up_axis_end": float(R[-1, :, 2] @ up),
        "joint_work_J": joint_work,
        "external_work_J": float(tr.external_work[-1]),
        "dissipated_energy_J": float(tr.dissipated_energy()[-1]),
        "cost_of_transport": cot,
        "peak_torque_N_m": float(peak.max()) if peak.size else 0.0,
        "rms_torque_N_m": float(np.sqrt(np.mean(rms ** 2))) if rms.size else 0.0,
        "peak_torques_N_m": dict(zip(names, peak.tolist())),
        "rms_torques_N_m": dict(zip(names, rms.tolist())),
        "energy_residual_max_J": float(np.abs(residual).max()),
        "energy_residual_relative": float(np.abs(residual).max() / work_scale) if work_scale > 0 else 0.0,
        "integrator": tr.integrator,
        "dt_s": spec.integrator.dt,
        "steps": int(tr.stats.get("steps", 0)),
        "rejected_steps": int(tr.stats.get("rejected", 0)),
        "wall_time_s": wall_s,
        "steps_per_s": int(tr.stats.get("steps", 0)) / wall_s if wall_s > 0 else None,
        "locodyn_version": ld.__version__,
    }


def centers_of_mass(model, Q) -> np.ndarray:
    """(N, 3) the centre of mass of the rigid bodies (m, world) along Q, c = Σ m_i (R_i c_i + p_i) / m,
    from the forward kinematics the animation needs anyway (one kernel fewer to compile on a
    first run than ``center_of_mass``)."""
    m = np.asarray(model.masses, dtype=float)
    c = np.asarray(model.coms, dtype=float)
    out = np.empty((Q.shape[0], 3))
    for k, q in enumerate(Q):
        H = forward_kinematics(model, q)
        out[k] = np.einsum("i,ij->j", m, np.einsum("ijk,ik->ij", H[:, :3, :3], c) + H[:, :3, 3]) / m.sum()
    return out
