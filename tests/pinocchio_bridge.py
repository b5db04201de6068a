"""Pinocchio twin of a locodyn Model built from the same URDF text, and the coordinate maps.

Pinocchio (``pip install pin``) is a test-only oracle. The two libraries describe the same
tree with different coordinates; this module converts between them, and nothing else.

Mappings (ours ↔ Pinocchio):

* **Model.** ``pin.buildModelFromXML(text, pin.JointModelFreeFlyer())`` for ``base="free"``,
  ``pin.JointModelPlanar()`` for ``"planar"``, no root joint for ``"fixed"`` (the root link is
  then attached to Pinocchio's ``universe``, joint 0). Both libraries merge the links hung by
  URDF ``fixed`` joints into the moving body above them, so our body ``i`` is Pinocchio's joint
  named ``model.joint_names[i - 1]`` (matched by name, never by position), and our base body is
  Pinocchio's ``root_joint`` (joint 1) or, for a fixed base, the universe (joint 0).
* **Body frame = joint frame.** Our body frame is the joint frame after the joint motion, which
  is Pinocchio's joint frame (``data.oMi[j]``): poses compare directly.
* **q.** Revolute / prismatic joints: one coordinate each, same value (rad / m), moved from our
  ``model.idx_q`` to Pinocchio's ``joints[j].idx_q``. Free base: ours ``[p (3), w, x, y, z]``,
  Pinocchio's ``[p (3), x, y, z, w]`` (the quaternion's scalar part moves from first to last).
  Planar base: ours ``[x, y, θ]``, Pinocchio's ``[x, y, cos θ, sin θ]``.
* **v, a, τ.** Same values, permuted by joint name. Both libraries express the free-flyer twist
  (linear, angular) and the planar velocity (vx, vy, ωz) in the base (local) frame, and order
  6-vectors (linear, angular): no change of frame, no reordering.
* **f_ext.** Ours: (nb, 6), one wrench (force, torque) per body in its body frame at its
  origin. Pinocchio's: a ``pin.StdVec_Force`` of ``njoints`` entries, each in the local joint
  frame: the same numbers, moved by joint name (a fixed base's body 0 goes to the universe,
  whose wrench does not enter τ in either library; it does enter our body-0 joint wrench,
  which Pinocchio does not compute: see tests/test_locomotion.py).
* **Joint wrenches.** Pinocchio's ``data.f[j]`` (after ``rnea``) is the wrench the parent
  transmits to the child through joint j, in joint j's local frame, (linear, angular): our
  ``locomotion_dynamics(...).wrenches[i]`` for body i ↔ joint ``body_joint[i]``, with no change
  of frame or order. ``data.f[0]`` (the universe) is left at zero.
* **Frames.** Our frame names are the link names; Pinocchio has a ``BODY`` frame of each
  link's name (merged links included). Jacobian references: ours ``"body"`` / ``"world"`` /
  ``"world_aligned"`` ↔ ``pin.LOCAL`` / ``pin.WORLD`` / ``pin.LOCAL_WORLD_ALIGNED``.
* **Fixed-base root mass.** For a fixed base Pinocchio keeps the root link's inertia on the
  universe (``model.inertias[0]``) and leaves it out of the centre of mass, the centroidal
  momentum and the potential energy; locodyn counts it (body 0 is a body like any other).
  :meth:`PinocchioTwin.centroidal` and :meth:`PinocchioTwin.potential_energy` add it back, so
  that they return the quantities in our convention.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

#: our Jacobian reference → Pinocchio's ReferenceFrame
REFERENCES = {"body": pin.LOCAL, "world": pin.WORLD, "world_aligned": pin.LOCAL_WORLD_ALIGNED}


def build_pinocchio_model(urdf_text: str, base: str, gravity) -> pin.Model:
    """The Pinocchio model of ``urdf_text`` with the root joint of ``base`` and ``gravity`` (3,)."""
    root = {"free": pin.JointModelFreeFlyer, "planar": pin.JointModelPlanar}.get(base)
    pm = pin.buildModelFromXML(urdf_text) if root is None else pin.buildModelFromXML(urdf_text, root())
    pm.gravity = pin.Motion(np.asarray(gravity, dtype=np.float64), np.zeros(3))
    return pm


class PinocchioTwin:
    """Pinocchio model and data for a locodyn ``model`` read from the same URDF text, with the
    maps of the module docstring. Methods take and return our conventions unless named
    ``*_to_pin`` (ours → Pinocchio's) or ``*_from_pin``."""

    def __init__(self, urdf_text: str, model):
        self.model = model
        self.pm = build_pinocchio_model(urdf_text, model.base, model.gravity)
        self.pd = self.pm.createData()
        pm = self.pm
        assert pm.nv == model.nv, (pm.nv, model.nv)
        # Pinocchio joint id of each of our bodies
        base_joint = 0 if model.base == "fixed" else 1
        self.body_joint = np.array([base_joint] + [pm.getJointId(n) for n in model.joint_names])
        assert np.all(self.body_joint[1:] < pm.njoints), "a joint name is missing in Pinocchio"
        # v permutation: ours[i] = Pinocchio's[self.v_perm[i]]
        self.v_perm = np.empty(model.nv, dtype=np.int64)
        nvb = model.nv_base
        self.v_perm[:nvb] = np.arange(nvb) + (pm.joints[1].idx_v if nvb else 0)
        for name in model.joint_names:
            self.v_perm[model.joint_v_index(name)] = pm.joints[pm.getJointId(name)].idx_v
        assert sorted(self.v_perm) == list(range(model.nv))
        # joint q indices (one coordinate per moving joint)
        self.q_ours = np.array([model.joint_q_index(n) for n in model.joint_names], dtype=np.int64)
        self.q_pin = np.array([pm.joints[pm.getJointId(n)].idx_q for n in model.joint_names], dtype=np.int64)
        self.iq_base = pm.joints[1].idx_q if model.base != "fixed" else 0

    # --- coordinates ----------------------------------------------------------------

    def q_to_pin(self, q) -> np.ndarray:
        """Our q (nq,) → Pinocchio's (pm.nq,)."""
        out = np.zeros(self.pm.nq)
        out[self.q_pin] = q[self.q_ours]
        b = self.iq_base
        if self.model.base == "free":
            out[b : b + 3] = q[:3]
            out[b + 3 : b + 6] = q[4:7]  # (x, y, z)
            out[b + 6] = q[3]  # w last
        elif self.model.base == "planar":
            out[b : b + 2] = q[:2]
            out[b + 2] = np.cos(q[2])
            out[b + 3] = np.sin(q[2])
        return out

    def q_from_pin(self, qp) -> np.ndarray:
        """Pinocchio's q (pm.nq,) → ours (nq,); planar θ in (−π, π]."""
        out = np.zeros(self.model.nq)
        out[self.q_ours] = qp[self.q_pin]
        b = self.iq_base
        if self.model.base == "free":
            out[:3] = qp[b : b + 3]
            out[3] = qp[b + 6]
            out[4:7] = qp[b + 3 : b + 6]
        elif self.model.base == "planar":
            out[:2] = qp[b : b + 2]
            out[2] = np.arctan2(qp[b + 3], qp[b + 2])
        return out

    def v_to_pin(self, v) -> np.ndarray:
        """Our v, v̇ or τ (nv,) → Pinocchio's (same values, joint order by name)."""
        out = np.empty(self.pm.nv)
        out[self.v_perm] = v
        return out

    def v_from_pin(self, vp) -> np.ndarray:
        """Pinocchio's v, v̇ or τ (nv,) → ours."""
        return np.asarray(vp)[self.v_perm]

    def matrix_from_pin(self, Mp) -> np.ndarray:
        """An (nv, nv) matrix in Pinocchio's v order → ours (rows and columns permuted)."""
        Mp = np.asarray(Mp).reshape(self.pm.nv, self.pm.nv)
        return Mp[np.ix_(self.v_perm, self.v_perm)]

    def columns_from_pin(self, Jp) -> np.ndarray:
        """A (k, nv) matrix acting on Pinocchio's v → acting on ours (the bindings return a
        (k,) vector when nv = 1)."""
        return np.asarray(Jp).reshape(-1, self.pm.nv)[:, self.v_perm]

    def fext_to_pin(self, fext) -> pin.StdVec_Force:
        """Our body wrenches (nb, 6) (force, torque) in the body frames → Pinocchio's per-joint
        forces in the joint frames (njoints entries, zero where no body maps)."""
        out = pin.StdVec_Force()
        for _ in range(self.pm.njoints):
            out.append(pin.Force.Zero())
        for i, j in enumerate(self.body_joint):
            out[int(j)] = pin.Force(np.asarray(fext[i], dtype=np.float64))
        return out

    def frame_id(self, name: str) -> int:
        """Pinocchio's BODY frame of the link ``name`` (= our frame ``name``)."""
        fid = self.pm.getFrameId(name, pin.BODY)
        assert fid < self.pm.nframes, f"Pinocchio has no BODY frame {name!r}"
        return fid

    # --- algorithms, in our conventions -----------------------------------------------

    def rnea(self, q, v, a, fext=None) -> np.ndarray:
        args = (self.pm, self.pd, self.q_to_pin(q), self.v_to_pin(v), self.v_to_pin(a))
        tau = pin.rnea(*args) if fext is None else pin.rnea(*args, self.fext_to_pin(fext))
        return self.v_from_pin(tau)

    def aba(self, q, v, tau, fext=None) -> np.ndarray:
        args = (self.pm, self.pd, self.q_to_pin(q), self.v_to_pin(v), self.v_to_pin(tau))
        a = pin.aba(*args) if fext is None else pin.aba(*args, self.fext_to_pin(fext))
        return self.v_from_pin(a)

    def crba(self, q) -> np.ndarray:
        """Full symmetric M (Pinocchio fills only the upper triangle)."""
        Mp = np.triu(pin.crba(self.pm, self.pd, self.q_to_pin(q)))
        return self.matrix_from_pin(Mp + np.triu(Mp, 1).T)

    def nonlinear_effects(self, q, v) -> np.ndarray:
        return self.v_from_pin(pin.nonLinearEffects(self.pm, self.pd, self.q_to_pin(q), self.v_to_pin(v)))

    def generalized_gravity(self, q) -> np.ndarray:
        return self.v_from_pin(pin.computeGeneralizedGravity(self.pm, self.pd, self.q_to_pin(q)))

    def body_poses(self, q) -> np.ndarray:
        """W_H_B (nb, 4, 4) of our bodies from ``data.oMi`` (identity for a fixed base's body 0)."""
        pin.forwardKinematics(self.pm, self.pd, self.q_to_pin(q))
        return np.array([self.pd.oMi[int(j)].homogeneous for j in self.body_joint])

    def frame_pose(self, q, name) -> np.ndarray:
        pin.framesForwardKinematics(self.pm, self.pd, self.q_to_pin(q))
        return self.pd.oMf[self.frame_id(name)].homogeneous.copy()

    def frame_jacobian(self, q, name, reference) -> np.ndarray:
        J = pin.computeFrameJacobian(self.pm, self.pd, self.q_to_pin(q), self.frame_id(name), REFERENCES[reference])
        return self.columns_from_pin(J)

    def _universe(self):
        """(m0 (kg), world CoM c0 (3,) m) of the inertia Pinocchio keeps on the universe."""
        I0 = self.pm.inertias[0]
        return float(I0.mass), np.array(I0.lever)

    def centroidal(self, q, v):
        """(c (3,), h_G (6,), A_G (6, nv)) in our convention: CoM of all bodies, momentum
        (linear, angular about c) in world axes. Pinocchio's are about its own CoM, which omits
        a fixed base's root link: L_c = L_c' + (c' − c) × P moves them to ours."""
        qp = self.q_to_pin(q)
        Ag = self.columns_from_pin(pin.computeCentroidalMap(self.pm, self.pd, qp)).copy()
        hg = np.array(pin.computeCentroidalMomentum(self.pm, self.pd, qp, self.v_to_pin(v)).vector)
        c_pin = np.array(pin.centerOfMass(self.pm, self.pd, qp))
        m0, c0 = self._universe()
        mass = pin.computeTotalMass(self.pm)
        c = (mass * c_pin + m0 * c0) / (mass + m0)
        shift = c_pin - c
        hg[3:] += np.cross(shift, hg[:3])
        Ag[3:] += np.cross(shift, Ag[:3].T).T
        return c, hg, Ag

    def kinetic_energy(self, q, v) -> float:
        return float(pin.computeKineticEnergy(self.pm, self.pd, self.q_to_pin(q), self.v_to_pin(v)))

    def potential_energy(self, q) -> float:
        """U = −Σ m g · c over all bodies, a fixed base's root link included."""
        m0, c0 = self._universe()
        U = pin.computePotentialEnergy(self.pm, self.pd, self.q_to_pin(q))
        return float(U - m0 * np.asarray(self.model.gravity) @ c0)
