"""The three benchmark models, as URDF text, built in both locodyn and Pinocchio on the same inputs.

* ``biped``: a wheeled-biped-like tree (SK8O-like): a base box and two legs of hip pitch, knee
  pitch, ankle pitch and wheel spin — 8 revolute joints on a free base, nq = 15, nv = 14.
* ``snake``: a 3D snake of 30 cylindrical links joined by 29 revolute joints that alternate
  yaw (z) and pitch (y), on a free base — nq = 36, nv = 35.
* ``arm``: a 7-joint arm (z, y, z, y, z, y, z) on a fixed base — nq = nv = 7.

Coordinate maps (ours → Pinocchio's): the free-flyer quaternion (w, x, y, z) → (x, y, z, w);
each joint coordinate and rate is moved by joint name, from ``model.joint_q_index(name)`` /
``joint_v_index(name)`` to ``pm.joints[pm.getJointId(name)].idx_q`` / ``idx_v``. Both libraries
express the base twist (linear, angular) in the base frame, so v, v̇ and τ are permuted only.
Units are SI (kg, m, rad); gravity is (0, 0, −9.81) m/s² in the world frame in both.
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

import locodyn as ld

GRAVITY = (0.0, 0.0, -9.81)
#: Pinocchio's crba conventions (its default is LOCAL); the benchmark times both and keeps the faster
CRBA_CONVENTIONS = {"local": pin.Convention.LOCAL, "world": pin.Convention.WORLD}
#: relative agreement required between the two libraries before anything is timed
AGREEMENT_RTOL = 1e-9

# --- URDF writing ------------------------------------------------------------------------


def _box_inertia(m, sx, sy, sz):
    """Diagonal (ixx, iyy, izz) kg m² of a solid box of mass m (kg) and sides sx, sy, sz (m)."""
    return (m * (sy**2 + sz**2) / 12, m * (sx**2 + sz**2) / 12, m * (sx**2 + sy**2) / 12)


def _cylinder_inertia(m, r, length, axis):
    """Diagonal inertia kg m² of a solid cylinder of radius r and length ``length`` along ``axis``."""
    ia = m * r**2 / 2
    it = m * (3 * r**2 + length**2) / 12
    return tuple(ia if k == axis else it for k in "xyz")


def _link(name, mass, com, diag, rpy=(0.0, 0.0, 0.0)):
    """A <link> with an inertial: CoM ``com`` (m) and principal axes rotated by ``rpy`` (rad)."""
    ixx, iyy, izz = diag
    return (
        f'  <link name="{name}"><inertial>'
        f'<origin xyz="{com[0]:.6g} {com[1]:.6g} {com[2]:.6g}" rpy="{rpy[0]:.6g} {rpy[1]:.6g} {rpy[2]:.6g}"/>'
        f'<mass value="{mass:.6g}"/>'
        f'<inertia ixx="{ixx:.6g}" ixy="0" ixz="0" iyy="{iyy:.6g}" iyz="0" izz="{izz:.6g}"/>'
        f"</inertial></link>"
    )


def _joint(name, parent, child, xyz, axis, lower=-np.pi, upper=np.pi, rpy=(0.0, 0.0, 0.0)):
    """A revolute <joint> at ``xyz`` (m) in the parent link, rotating about ``axis``."""
    return (
        f'  <joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="{xyz[0]:.6g} {xyz[1]:.6g} {xyz[2]:.6g}" rpy="{rpy[0]:.6g} {rpy[1]:.6g} {rpy[2]:.6g}"/>'
        f'<axis xyz="{axis[0]:.6g} {axis[1]:.6g} {axis[2]:.6g}"/>'
        f'<limit lower="{lower:.6g}" upper="{upper:.6g}" effort="100" velocity="10"/></joint>'
    )


def _robot(name, parts):
    return "\n".join([f'<robot name="{name}">', *parts, "</robot>"]) + "\n"


def biped_urdf() -> str:
    """Wheeled biped: base box 0.30 × 0.24 × 0.12 m, 6 kg; per leg thigh and shank 0.25 m,
    a short ankle link and a 0.08 m-radius wheel spinning about y (revolute, ±π, so that
    Pinocchio keeps one coordinate for it: a URDF ``continuous`` joint has two there)."""
    parts = [_link("base", 6.0, (0.01, 0.0, 0.02), _box_inertia(6.0, 0.30, 0.24, 0.12), rpy=(0.0, 0.05, 0.0))]
    for side, sy in (("left", 1.0), ("right", -1.0)):
        parts += [
            _joint(f"{side}_hip", "base", f"{side}_thigh", (0.0, sy * 0.14, -0.04), (0, 1, 0), -1.5, 1.5),
            _link(f"{side}_thigh", 1.2, (0.0, sy * 0.01, -0.12), _cylinder_inertia(1.2, 0.03, 0.25, "z")),
            _joint(f"{side}_knee", f"{side}_thigh", f"{side}_shank", (0.0, 0.0, -0.25), (0, 1, 0), -2.5, 0.0),
            _link(f"{side}_shank", 0.8, (0.005, 0.0, -0.12), _cylinder_inertia(0.8, 0.025, 0.25, "z")),
            _joint(f"{side}_ankle", f"{side}_shank", f"{side}_foot", (0.0, 0.0, -0.25), (0, 1, 0), -1.0, 1.0),
            _link(f"{side}_foot", 0.3, (0.0, sy * 0.02, -0.02), _box_inertia(0.3, 0.06, 0.04, 0.06)),
            _joint(f"{side}_wheel", f"{side}_foot", f"{side}_wheel_link", (0.0, sy * 0.04, -0.05), (0, 1, 0)),
            _link(f"{side}_wheel_link", 0.5, (0.0, 0.0, 0.0), _cylinder_inertia(0.5, 0.08, 0.03, "y")),
        ]
    return _robot("wheeled_biped", parts)


def snake_urdf(nlinks: int = 30) -> str:
    """3D snake: ``nlinks`` cylinders (0.1 m long along x, radius 0.02 m, 0.25 kg), joint i at
    the head end of link i − 1, alternating yaw (z, even i) and pitch (y, odd i), ±1.2 rad."""
    length, radius, mass = 0.1, 0.02, 0.25
    diag = _cylinder_inertia(mass, radius, length, "x")
    parts = [_link("link0", mass, (length / 2, 0.0, 0.0), diag)]
    for i in range(1, nlinks):
        axis = (0, 0, 1) if i % 2 == 0 else (0, 1, 0)
        parts.append(_joint(f"joint{i}", f"link{i - 1}", f"link{i}", (length, 0.0, 0.0), axis, -1.2, 1.2))
        parts.append(_link(f"link{i}", mass, (length / 2, 0.0, 0.0), diag))
    return _robot("snake3d", parts)


def arm_urdf() -> str:
    """7-joint arm, axes z y z y z y z, links 0.2–0.35 m, 4 kg down to 0.5 kg, offset CoMs."""
    axes = ["z", "y", "z", "y", "z", "y", "z"]
    offsets = [(0, 0, 0.10), (0, 0, 0.20), (0, 0, 0.15), (0.05, 0, 0.20), (0, 0, 0.15), (0.04, 0, 0.20), (0, 0, 0.10)]
    masses = [4.0, 3.0, 2.5, 2.0, 1.5, 1.0, 0.5]
    unit = {"x": (1, 0, 0), "y": (0, 1, 0), "z": (0, 0, 1)}
    parts = [_link("arm_base", 5.0, (0, 0, 0.05), _box_inertia(5.0, 0.2, 0.2, 0.1))]
    parent = "arm_base"
    for i in range(7):
        child = f"arm_link{i + 1}"
        parts.append(_joint(f"arm_joint{i + 1}", parent, child, offsets[i], unit[axes[i]], -2.8, 2.8))
        parts.append(_link(child, masses[i], (0.01, 0.005, 0.08), _cylinder_inertia(masses[i], 0.04, 0.2, "z"),
                           rpy=(0.1 * i, 0.0, 0.0)))
        parent = child
    return _robot("arm7", parts)


#: name → (URDF writer, base)
MODELS = {"biped": (biped_urdf, "free"), "snake": (snake_urdf, "free"), "arm": (arm_urdf, "fixed")}

# --- the two libraries on the same problem -----------------------------------------------


@dataclass
class Pair:
    """One model in both libraries and the coordinate maps between them (see module docstring).

    ``q_perm`` / ``v_perm``: Pinocchio's q (resp. v) = ours[q_perm] (resp. ours[v_perm]).
    """

    name: str
    urdf: str
    model: ld.Model
    pm: pin.Model
    pd: pin.Data
    q_perm: np.ndarray
    v_perm: np.ndarray

    def q_to_pin(self, q) -> np.ndarray:
        """Our q (nq,) or (batch, nq) → Pinocchio's (a new C-contiguous array)."""
        return np.ascontiguousarray(np.asarray(q)[..., self.q_perm])

    def v_to_pin(self, v) -> np.ndarray:
        """Our v, v̇ or τ (nv,) or (batch, nv) → Pinocchio's."""
        return np.ascontiguousarray(np.asarray(v)[..., self.v_perm])

    def v_from_pin(self, vp) -> np.ndarray:
        """Pinocchio's v, v̇ or τ (…, nv) → ours."""
        out = np.empty_like(vp)
        out[..., self.v_perm] = vp
        return out

    def matrix_from_pin(self, Mp) -> np.ndarray:
        """Pinocchio's M (nv, nv), upper triangle only → ours, full and symmetric."""
        U = np.triu(Mp)
        full = U + np.triu(U, 1).T
        inv = np.argsort(self.v_perm)
        return full[np.ix_(inv, inv)]


def build_pair(name: str) -> Pair:
    """Build model ``name`` of :data:`MODELS` in locodyn (``ld.load_urdf``, via a temporary file)
    and Pinocchio (``pin.buildModelFromXML``, with a free-flyer root joint where free)."""
    writer, base = MODELS[name]
    text = writer()
    with tempfile.TemporaryDirectory() as folder:
        path = os.path.join(folder, f"{name}.urdf")
        with open(path, "w") as fh:
            fh.write(text)
        model = ld.load_urdf(path, base=base, gravity=GRAVITY)
    pm = pin.buildModelFromXML(text, pin.JointModelFreeFlyer()) if base == "free" else pin.buildModelFromXML(text)
    pm.gravity = pin.Motion(np.array(GRAVITY), np.zeros(3))
    assert (pm.nq, pm.nv) == (model.nq, model.nv), (name, pm.nq, pm.nv, model.nq, model.nv)
    q_perm = np.empty(model.nq, dtype=np.int64)
    v_perm = np.empty(model.nv, dtype=np.int64)
    if base == "free":
        root = pm.joints[pm.getJointId("root_joint")]
        iq, iv = root.idx_q, root.idx_v
        q_perm[iq : iq + 7] = [0, 1, 2, 4, 5, 6, 3]  # p, then (x, y, z, w) from our (w, x, y, z)
        v_perm[iv : iv + 6] = np.arange(6)
    for jname in model.joint_names:
        jid = pm.getJointId(jname)
        assert jid < pm.njoints, f"{name}: Pinocchio has no joint {jname!r}"
        q_perm[pm.joints[jid].idx_q] = model.joint_q_index(jname)
        v_perm[pm.joints[jid].idx_v] = model.joint_v_index(jname)
    assert sorted(q_perm) == list(range(model.nq)) and sorted(v_perm) == list(range(model.nv))
    return Pair(name, text, model, pm, pm.createData(), q_perm, v_perm)


def random_inputs(model, rng: np.random.Generator, batch: int | None = None):
    """(q, v, a, tau) in our coordinates: q from ``model.random_configuration``, the others
    standard normal (rad/s, rad/s², N m); with ``batch``, arrays of shape (batch, ·)."""
    if batch is None:
        q = model.random_configuration(rng)
        return q, rng.normal(size=model.nv), rng.normal(size=model.nv), rng.normal(size=model.nv)
    q = np.stack([model.random_configuration(rng) for _ in range(batch)])
    v, a, tau = (rng.normal(size=(batch, model.nv)) for _ in range(3))
    return q, v, a, tau


def _rel_error(ours, theirs) -> float:
    """max |ours − theirs| / max(1, max |theirs|)."""
    theirs = np.asarray(theirs)
    return float(np.max(np.abs(np.asarray(ours) - theirs)) / max(1.0, float(np.max(np.abs(theirs)))))


def check_agreement(pair: Pair, q, v, a, tau, rtol: float = AGREEMENT_RTOL) -> dict:
    """Assert that rnea, crba (each of Pinocchio's :data:`CRBA_CONVENTIONS`) and aba agree
    between the libraries on the inputs (single states (n,) or batches (batch, n); batches go
    through locodyn's batched call). Returns the largest relative error of each algorithm."""
    pm, pd, m = pair.pm, pair.pd, pair.model
    Q, V, A, T = (np.atleast_2d(x) for x in (q, v, a, tau))
    batched = np.ndim(q) == 2
    tau_ld = np.atleast_2d(ld.rnea(m, q, v, a))
    M_ld = ld.crba(m, q).reshape(-1, m.nv, m.nv)
    acc_ld = np.atleast_2d(ld.aba(m, q, v, tau))
    Qp, Vp, Ap, Tp = pair.q_to_pin(Q), pair.v_to_pin(V), pair.v_to_pin(A), pair.v_to_pin(T)
    errors = {"rnea": 0.0, "crba": 0.0, "aba": 0.0}
    for k in range(Q.shape[0]):
        tau_pin = pair.v_from_pin(pin.rnea(pm, pd, Qp[k], Vp[k], Ap[k]))
        M_pins = [pair.matrix_from_pin(pin.crba(pm, pd, Qp[k], c)) for c in CRBA_CONVENTIONS.values()]
        acc_pin = pair.v_from_pin(pin.aba(pm, pd, Qp[k], Vp[k], Tp[k]))
        errors["rnea"] = max(errors["rnea"], _rel_error(tau_ld[k], tau_pin))
        errors["crba"] = max([errors["crba"]] + [_rel_error(M_ld[k], M_pin) for M_pin in M_pins])
        errors["aba"] = max(errors["aba"], _rel_error(acc_ld[k], acc_pin))
    for algo, err in errors.items():
        kind = "batched" if batched else "single"
        assert err <= rtol, f"{pair.name}: {algo} ({kind}) differs from Pinocchio by {err:.2e} > {rtol:g}"
    return errors
