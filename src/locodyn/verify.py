"""``locodyn verify MODEL``: the model's invariant checks, each a measured error against a named
tolerance, printed as a table (:func:`verify` returns the rows).

At ``states`` random states (q from ``model.random_configuration``, v and a standard normal):

* M(q) symmetric, and positive definite (Cholesky succeeds, and the smallest eigenvalue is at
  least SPD_MIN of the largest);
* ABA∘RNEA = identity: |aba(q, v, rnea(q, v, a)) − a|, relative to max(1, |a|), against
  IDENTITY_TOL × cond M (capped at 1e6: an error of round-off times the condition number);
* CRBA columns = RNEA(e_i) − RNEA(0) (Featherstone's unit-acceleration test);
* a free rollout (``ld.simulate``, every joint passive, no force, the model's gravity, RK4 with
  dt = 1e-3): the energy balance E(t) − E(0) (no work is done) relative to the largest kinetic
  energy, and for a free base without added inertia the centroidal momentum: linear
  h(t) − h(0) − m g t, angular about the CoM h(t) − h(0) (uniform gravity has no torque there);
* where installed, Pinocchio (from this model written as URDF, :mod:`locodyn.model.write_urdf`)
  and MuJoCo (from its MJCF, :mod:`locodyn.model.write_mjcf`): M(q) and the bias forces
  b(q, v) + g(q) equal locodyn's, relative to max(1, |locodyn's|) (skipped, with the reason, for
  what URDF and MJCF cannot hold: added inertias, Cosserat segment joints).
"""

from __future__ import annotations

import contextlib
import io
import math
import os
import tempfile
from dataclasses import dataclass

import numpy as np

import locodyn as ld
from locodyn.lie import so3

#: float64 identities (symmetry of M, CRBA columns against RNEA), relative
IDENTITY_TOL = 1e-10
#: M(q) positive definite: its smallest eigenvalue at least this fraction of its largest
SPD_MIN = 1e-14
#: locodyn against Pinocchio and MuJoCo (M and the bias forces), relative
ORACLE_TOL = 1e-9
#: the free rollout: energy drift relative to the largest kinetic energy, momentum drift relative
#: to the largest momentum (RK4, dt = ROLLOUT_DT, over ROLLOUT_DURATION)
ENERGY_TOL, MOMENTUM_TOL = 1e-6, 1e-6
ROLLOUT_DURATION, ROLLOUT_DT = 0.5, 1e-3


@dataclass
class Check:
    """One row: what was checked, the measured error, the tolerance; ``note`` says why a check
    was skipped (then ``measured`` is None) or qualifies it."""

    name: str
    measured: float | None
    tolerance: float | None
    note: str = ""
    #: True: the measured value must be at least the tolerance (else at most)
    at_least: bool = False

    @property
    def ok(self) -> bool:
        if self.measured is None:
            return True
        if not math.isfinite(self.measured):
            return False
        return self.measured >= self.tolerance if self.at_least else self.measured <= self.tolerance


def _rel(a, b) -> float:
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b))) / max(1.0, float(np.max(np.abs(b)))))


def _states(model, states, rng):
    return [(model.random_configuration(rng), rng.normal(size=model.nv), rng.normal(size=model.nv))
            for _ in range(states)]


def algebra_checks(model, samples) -> list[Check]:
    """M symmetric and positive definite, ABA∘RNEA, CRBA columns, at each (q, v, a) of samples."""
    sym = ident = crba_cols = 0.0
    cond, spd = 1.0, math.inf
    nv = model.nv
    for q, v, a in samples:
        M = ld.crba(model, q)
        sym = max(sym, float(np.max(np.abs(M - M.T))) / max(1.0, float(np.max(np.abs(M)))))
        w = np.linalg.eigvalsh(0.5 * (M + M.T))
        ratio = float(w[0] / w[-1]) if w[-1] > 0 else -math.inf
        try:
            np.linalg.cholesky(M)
        except np.linalg.LinAlgError:
            ratio = min(ratio, 0.0)
        spd = min(spd, ratio)
        cond = max(cond, 1.0 / ratio if ratio > 0 else math.inf)
        tau = ld.rnea(model, q, v, a)
        ident = max(ident, _rel(ld.aba(model, q, v, tau), a))
        r0 = ld.rnea(model, q, np.zeros(nv), np.zeros(nv))
        cols = np.stack([ld.rnea(model, q, np.zeros(nv), e) - r0 for e in np.eye(nv)], axis=1)
        crba_cols = max(crba_cols, _rel(cols, M))
    return [Check("M(q) symmetric", sym, IDENTITY_TOL),
            # λmin/λmax = 1 / cond M, and Cholesky succeeds
            Check("M(q) positive definite (λmin/λmax)", spd, SPD_MIN, f"cond M ≤ {cond:.3g}", at_least=True),
            Check("aba(q, v, rnea(q, v, a)) = a", ident, IDENTITY_TOL * min(max(1.0, cond), 1e6)),
            Check("crba columns = rnea(e_i) − rnea(0)", crba_cols, IDENTITY_TOL)]


def rollout_checks(model, rng) -> list[Check]:
    """The energy (and for a free base the momentum) of a free passive rollout."""
    q0 = model.random_configuration(rng)
    v0 = 0.5 * rng.normal(size=model.nv)
    tr = ld.simulate(model, q0, v0, duration=ROLLOUT_DURATION, dt=ROLLOUT_DT)
    scale = max(float(np.max(tr.kinetic_energy)), 1e-300)
    energy = float(np.max(np.abs(tr.energy - tr.energy[0]))) / scale
    label = f"{ROLLOUT_DURATION:g} s free rollout, RK4 dt {ROLLOUT_DT:g} s"
    rows = [Check("energy conserved (ΔE / max T)", energy, ENERGY_TOL, label)]
    if model.base != "free":
        rows.append(Check("momentum conserved", None, None, f"not for a {model.base} base (the world pushes it)"))
    elif np.any(np.asarray(model.added_inertias) != 0.0):
        rows.append(Check("momentum conserved", None, None, "added inertias: the fluid's momentum is not counted"))
    else:
        h = np.stack([ld.centroidal_momentum(model, q, v) for q, v in zip(tr.q, tr.v)])
        expected = h[0, :3] + model.total_mass * np.outer(tr.t, model.gravity)
        scale = max(float(np.max(np.abs(h))), 1e-300)
        rows.append(Check("linear momentum h − h0 − m g t", float(np.max(np.abs(h[:, :3] - expected))) / scale,
                          MOMENTUM_TOL, label))
        rows.append(Check("angular momentum about the CoM", float(np.max(np.abs(h[:, 3:] - h[0, 3:]))) / scale,
                          MOMENTUM_TOL, label))
    return rows


# --- oracles ------------------------------------------------------------------------------------


def _pinocchio_twin(pin, model):
    """(Pinocchio's model of ``model`` built joint by joint through its API (for the joints URDF
    cannot hold: spherical), the joint id of each body): the base a free-flyer or planar root
    joint, every body's inertia at its joint (the Model's placements, axes, masses, CoMs and
    inertias)."""
    from locodyn.model.joints import KINDS

    pm = pin.Model()
    root = {"free": pin.JointModelFreeFlyer, "planar": pin.JointModelPlanar}.get(model.base)
    ids = [pm.addJoint(0, root(), pin.SE3.Identity(), "root") if root else 0]
    pm.appendBodyToJoint(ids[0], pin.Inertia(model.masses[0], model.coms[0], model.inertias[0]), pin.SE3.Identity())
    for i in range(1, model.nbodies):
        kind = KINDS[int(model.joint_types[i])].name
        joint = {"revolute": lambda: pin.JointModelRevoluteUnaligned(model.axes[i]),
                 "prismatic": lambda: pin.JointModelPrismaticUnaligned(model.axes[i]),
                 "spherical": pin.JointModelSpherical}[kind]()
        placement = pin.SE3(model.placement_rotations[i], model.placement_translations[i])
        ids.append(pm.addJoint(ids[model.parents[i]], joint, placement, model.joint_names[i - 1]))
        pm.appendBodyToJoint(ids[i], pin.Inertia(model.masses[i], model.coms[i], model.inertias[i]),
                             pin.SE3.Identity())
    return pm, ids


def pinocchio_check(model, samples) -> Check:
    """M and b + g of Pinocchio, built from this model's URDF (free-flyer or planar root joint),
    or joint by joint through Pinocchio's API when the model has spherical joints (which URDF
    cannot hold)."""
    name = "Pinocchio: M(q), b(q, v) + g(q)"
    try:
        import pinocchio as pin
    except ImportError:
        return Check(name, None, None, "pinocchio not installed (pip install pin)")
    from locodyn.model.write_urdf import urdf_text

    if np.any(np.asarray(model.added_inertias) != 0.0):
        return Check(name, None, None, "added inertias: not in URDF")
    if model.segments:
        return Check(name, None, None, "Cosserat segment joints: not in URDF")
    nq_joint = model.arrays["joint_nq"][1:]
    if np.any(nq_joint == 4):
        pm, source = _pinocchio_twin(pin, model)[0], "built joint by joint (spherical joints: no URDF)"
    else:
        root = {"free": pin.JointModelFreeFlyer, "planar": pin.JointModelPlanar}.get(model.base)
        text = urdf_text(model)
        with contextlib.redirect_stderr(io.StringIO()):
            pm = pin.buildModelFromXML(text, root()) if root else pin.buildModelFromXML(text)
        source = "from the model's URDF"
    pm.gravity.linear = np.asarray(model.gravity, dtype=float)
    pd = pm.createData()
    err = 0.0
    for q, v, _ in samples:
        qp, vp, perm = np.zeros(pm.nq), np.zeros(pm.nv), np.zeros(model.nv, dtype=int)
        if model.base == "free":
            qp[:3], qp[3:6], qp[6] = q[:3], q[4:7], q[3]  # quaternion (x, y, z, w)
            perm[:6] = np.arange(6)
        elif model.base == "planar":
            qp[:4] = q[0], q[1], np.cos(q[2]), np.sin(q[2])
            perm[:3] = np.arange(3)
        for k, jname in enumerate(model.joint_names):
            joint = pm.joints[pm.getJointId(jname)]
            iq, iv = int(model.idx_q[k + 1]), int(model.idx_v[k + 1])
            if nq_joint[k] == 4:
                # a ball joint: the quaternion (w, x, y, z) as Pinocchio's (x, y, z, w), the same
                # body-frame angular velocity
                qp[joint.idx_q:joint.idx_q + 4] = q[iq + 1:iq + 4].tolist() + [q[iq]]
                perm[iv:iv + 3] = joint.idx_v + np.arange(3)
            else:
                qp[joint.idx_q], perm[iv] = q[iq], joint.idx_v
        vp[perm] = v
        M = pin.crba(pm, pd, qp)
        M = np.triu(M) + np.triu(M, 1).T
        b = pin.nonLinearEffects(pm, pd, qp, vp)
        err = max(err, _rel(M[np.ix_(perm, perm)], ld.crba(model, q)),
                  _rel(b[perm], ld.nonlinear_effects(model, q, v)))
    return Check(name, err, ORACLE_TOL, f"pinocchio {pin.__version__}, {source}")


def mujoco_dynamics(model, mm, q, v):
    """(M, bias) of MuJoCo model ``mm`` (this model's MJCF) at locodyn's (q, v), in locodyn's
    coordinates: v_mj = T v (free base: world-frame linear velocity R V; planar: R(θ) (Vx, Vy)),
    M = Tᵀ M_mj T, b = Tᵀ (b_mj + M_mj Ṫ v); the dofs found by joint name."""
    import mujoco

    from locodyn.model.write_mjcf import base_joint_names

    qpos, qvel = np.zeros(mm.nq), np.zeros(mm.nv)
    perm = np.zeros(model.nv, dtype=int)
    T, Tdv = np.eye(model.nv), np.zeros(model.nv)
    names = base_joint_names(model)
    if model.base == "free":
        j = mm.joint(names[0])
        qpos[j.qposadr[0]:j.qposadr[0] + 7] = q[:7]
        perm[:6] = j.dofadr[0] + np.arange(6)
        R = so3.quat_to_matrix(np.ascontiguousarray(q[3:7]))
        T[:3, :3], Tdv[:3] = R, R @ np.cross(v[3:6], v[:3])
    elif model.base == "planar":
        for k, n in enumerate(names):
            j = mm.joint(n)
            qpos[j.qposadr[0]], perm[k] = q[k], j.dofadr[0]
        c, s = math.cos(q[2]), math.sin(q[2])
        R = np.array([[c, -s], [s, c]])
        T[:2, :2], Tdv[:2] = R, R @ np.array([-v[2] * v[1], v[2] * v[0]])
    # each joint's coordinates and rates as they are (a ball joint: the same quaternion and
    # body-frame angular velocity)
    for k, n in enumerate(model.joint_names):
        j, iq, iv = mm.joint(n), int(model.idx_q[k + 1]), int(model.idx_v[k + 1])
        nq, nv = int(model.arrays["joint_nq"][k + 1]), int(model.arrays["joint_nv"][k + 1])
        qpos[j.qposadr[0]:j.qposadr[0] + nq] = q[iq:iq + nq]
        perm[iv:iv + nv] = j.dofadr[0] + np.arange(nv)
    qvel[perm] = T @ v
    d = mujoco.MjData(mm)
    d.qpos[:], d.qvel[:] = qpos, qvel
    mujoco.mj_forward(mm, d)
    M = np.zeros((mm.nv, mm.nv))
    mujoco.mj_fullM(mm, d, M)
    M = M[np.ix_(perm, perm)]
    return T.T @ M @ T, T.T @ (d.qfrc_bias[perm] + M @ Tdv)


def mujoco_check(model, samples) -> Check:
    """M and b + g of MuJoCo, from this model's MJCF."""
    name = "MuJoCo: M(q), b(q, v) + g(q)"
    try:
        import mujoco
    except ImportError:
        return Check(name, None, None, "mujoco not installed (pip install mujoco)")
    from locodyn.model.write_mjcf import mjcf_text

    if np.any(np.asarray(model.added_inertias) != 0.0):
        return Check(name, None, None, "added inertias: not in MJCF")
    if model.segments:
        return Check(name, None, None, "Cosserat segment joints: not in MJCF")
    try:
        mm = mujoco.MjModel.from_xml_string(mjcf_text(model))
    except ValueError as err:
        return Check(name, None, None, f"no MJCF: {err}")
    err = 0.0
    for q, v, _ in samples:
        M, b = mujoco_dynamics(model, mm, q, v)
        err = max(err, _rel(M, ld.crba(model, q)), _rel(b, ld.nonlinear_effects(model, q, v)))
    return Check(name, err, ORACLE_TOL, f"mujoco {mujoco.__version__}")


def verify(model, states: int = 5, seed: int = 0, rollout: bool = True) -> list[Check]:
    """The rows of ``locodyn verify`` for ``model`` (module docstring)."""
    rng = np.random.default_rng(seed)
    samples = _states(model, states, rng)
    rows = algebra_checks(model, samples)
    if rollout:
        rows += rollout_checks(model, rng)
    return rows + [pinocchio_check(model, samples), mujoco_check(model, samples)]


def table(rows) -> list[str]:
    """The rows as text lines: check, measured, tolerance, result, note."""
    width = max(len(r.name) for r in rows)
    out = [f"{'check':<{width}}  {'measured':>9}  {'tolerance':>9}  result  note"]
    for r in rows:
        measured = "-" if r.measured is None else f"{r.measured:9.2e}"
        tol = "-" if r.tolerance is None else ("≥" if r.at_least else "≤") + f"{r.tolerance:.0e}"
        result = "skip" if r.measured is None else ("ok" if r.ok else "FAIL")
        out.append(f"{r.name:<{width}}  {measured:>9}  {tol:>9}  {result:<6}  {r.note}".rstrip())
    return out


__all__ = ["Check", "ENERGY_TOL", "IDENTITY_TOL", "MOMENTUM_TOL", "ORACLE_TOL", "mujoco_dynamics", "table", "verify"]
