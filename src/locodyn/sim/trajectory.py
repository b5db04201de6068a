"""The result of a simulation: a time series of states, accelerations, torques, wrenches and
energies, savable to ``.npz`` and exportable to CSV."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

#: column names of the base part of q, v and of η̇, per base type
BASE_COLUMNS = {
    "free": (("x", "y", "z", "qw", "qx", "qy", "qz"), ("vx", "vy", "vz", "wx", "wy", "wz"),
             ("dvx", "dvy", "dvz", "dwx", "dwy", "dwz")),
    "planar": (("x", "y", "theta"), ("vx", "vy", "w"), ("dvx", "dvy", "dw")),
    "fixed": ((), (), ()),
}
_ARRAYS = ("t", "q", "v", "base_acc", "tau", "wrenches", "kinetic_energy", "potential_energy")
#: the energy-balance arrays (absent from files saved before they existed: loaded as NaN)
_BALANCE = ("joint_work", "external_work", "joint_power", "external_power", "external_potential")
_CONTACT_ARRAYS = ("point", "normal_force", "friction_force", "slip_velocity")
# the (N, 3) arrays of a constraint force (locodyn.constraints.ContactForce)
_FORCE_PARTS = ("world", "body_frame", "point")


@dataclass(frozen=True, eq=False)
class Contacts:
    """The contact points of a simulation's contact models (:class:`locodyn.forces.Ground`), one
    per contact candidate of the model's collision geometry, at every output time; world frame,
    SI units.

    Attributes:
        names: (nc,) the geometry of each point (``<geometry>:<k>`` for the k-th point of a
            shape with several: a capsule's two ends, a box's corners).
        point: (N, nc, 3) where the point is (m): the lowest point of its shape.
        normal_force: (N, nc, 3) N n (N), zero when the point is off the ground.
        friction_force: (N, nc, 3) the friction force (N), in the ground plane.
        slip_velocity: (N, nc, 3) the tangential velocity of the body's material point there (m/s).
    """

    names: tuple
    point: np.ndarray
    normal_force: np.ndarray
    friction_force: np.ndarray
    slip_velocity: np.ndarray

    @classmethod
    def from_table(cls, names, table) -> Contacts:
        """From the recorded contact rows (N, nc, CONTACT_WIDTH) of :mod:`locodyn.forces.base`."""
        return cls(tuple(names), *(np.ascontiguousarray(table[:, :, 3 * k:3 * k + 3]) for k in range(4)))

    @property
    def in_contact(self) -> np.ndarray:
        """(N, nc) bool: the points that bear a normal force."""
        return np.linalg.norm(self.normal_force, axis=-1) > 0.0


@dataclass(frozen=True, eq=False)
class Trajectory:
    """A simulated motion, sampled at N output times. SI units, the conventions of
    :class:`locodyn.Model`.

    Attributes:
        t: (N,) times (s).
        q: (N, nq) configurations: free base [p (3, m, world), quaternion (w, x, y, z)
            (continuous: no sign flips along the run), joints]; planar [x, y, θ (unwrapped),
            joints]; fixed base: joints.
        v: (N, nv) velocities [η (base twist in the base frame), joint rates].
        base_acc: (N, nv_base) η̇, in the base frame (m/s², rad/s²).
        tau: (N, nj) joint torques (N m or N), one per joint rate (three per spherical joint: the
            torque on its body in its body frame): computed for the imposed joints, the applied
            ones (spring–damper and user torques) for the passive joints.
        wrenches: (N, nb, 6) wrench (force, torque) that each body's parent exerts on it through
            its joint, in the body frame (zero for the base of a free model: nothing holds it).
        kinetic_energy, potential_energy: (N,) J; the kinetic energy is ½ vᵀ M v, the bodies'
            added inertias included (:meth:`~locodyn.Model.with_added_inertia`); the potential is
            that of the model's own gravity on the rigid masses (external force models, e.g.
            :class:`~locodyn.forces.Gravity`, are not in it).
        joint_names: names of the joints in q order; spherical_joints: those of them that are
            spherical (4 coordinates, the unit quaternion (w, x, y, z) continuous along the run,
            and 3 rates ω in the body frame); imposed: names of the joints the gait
            drove; model_name, base ("free", "planar", "fixed"), integrator.
        stats: {"steps", "rejected", "evaluations"}: accepted and rejected steps, stage
            evaluations of the dynamics.
        joint_work, external_work: (N,) J, the work done since t = 0 by the joint torques (Σ τ_j ṙ_j
            over every joint: the gait's actuators and the applied spring, damper and user torques)
            and by the external force models (Σ f_iᵀ ν_i), integrated with the state by the same
            integrator; joint_power, external_power: (N,) W, their rates at each output.
        external_potential: (N,) J, the potential energy stored by the conservative parts of the
            compiled force models (Gravity, the contact springs of Ground), for the record: it is
            part of the external work, so not added again in :meth:`energy_residual`.
        contacts: a :class:`Contacts` when a contact model was simulated, else None.
        force_state: (N, nz) the force models' own state (LuGre friction's bristle deflections,
            3 per contact point, m, world axes, in contact-row order) when one has some, else None.
        multipliers: (N, m) the constraints' multipliers λ when the run had constraints (else
            None), one per row of ``constraint_rows`` (labels of
            :func:`locodyn.constraints.row_labels`): the force (N) along a linear row's direction,
            the torque (N m) of an angular row, the generalized force of a coupling.
        constraint_forces: one :class:`locodyn.constraints.ContactForce` per wheel, ring, anchor
            and loop of the run (couplings carry no force), from the multipliers: its
            ``constraint`` label (``"Wheel(link_1)"``), the body, and (N, 3) arrays ``world``,
            ``body_frame`` (N) and ``point`` (world, m) — e.g. each wheel's lateral force.
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    base_acc: np.ndarray
    tau: np.ndarray
    wrenches: np.ndarray
    kinetic_energy: np.ndarray
    potential_energy: np.ndarray
    joint_names: tuple
    imposed: tuple
    model_name: str
    base: str
    integrator: str
    stats: dict = field(default_factory=dict)
    joint_work: np.ndarray | None = None
    external_work: np.ndarray | None = None
    joint_power: np.ndarray | None = None
    external_power: np.ndarray | None = None
    external_potential: np.ndarray | None = None
    contacts: Contacts | None = None
    force_state: np.ndarray | None = None
    multipliers: np.ndarray | None = None
    constraint_rows: tuple = ()
    spherical_joints: tuple = ()
    # the constraint forces: given (a loaded trajectory), or computed on first use from the run's
    # (model, constraints) — a batched kinematics pass over the outputs that most runs never need
    _constraint_forces: tuple | None = field(default=None, repr=False)
    _constraint_source: tuple | None = field(default=None, repr=False)

    def __len__(self):
        return self.t.shape[0]

    @property
    def constraint_forces(self) -> tuple:
        """The :class:`locodyn.constraints.ContactForce` of each wheel, ring, anchor and loop
        along the run (attribute list above), computed on first use."""
        if self._constraint_forces is None:
            forces = ()
            if self._constraint_source is not None and self.multipliers is not None:
                from locodyn.constraints.forces import contact_force_history

                model, constraints = self._constraint_source
                forces = contact_force_history(model, constraints, self.q, self.multipliers)
            object.__setattr__(self, "_constraint_forces", forces)
        return self._constraint_forces

    @property
    def energy(self) -> np.ndarray:
        """(N,) mechanical energy T + U (J)."""
        return self.kinetic_energy + self.potential_energy

    def energy_residual(self) -> np.ndarray:
        """(N,) E(t) − E(0) − W_joints(t) − W_external(t) (J): the energy balance, zero up to the
        integrator's error for every simulation (E = T + U of the model's own gravity)."""
        return self.energy - self.energy[0] - self.joint_work - self.external_work

    def dissipated_energy(self) -> np.ndarray:
        """(N,) J, the energy the external force models took out of the system and did not store:
        −(W_external(t) + U_external(t) − U_external(0)); non-decreasing for passive models
        (drag, ground contact with friction)."""
        return -(self.external_work + self.external_potential - self.external_potential[0])

    def columns(self) -> list[str]:
        """CSV column names: t, q (base then joint names), v (base then ``<joint>_rate``), η̇
        (``dvx`` …), ``tau_<joint>``, kinetic_energy, potential_energy; a spherical joint's
        columns are ``<joint>_qw`` … ``_qz``, ``<joint>_wx`` … ``_wz`` and ``tau_<joint>_x`` … ``_z``."""
        qb, vb, ab = BASE_COLUMNS[self.base]
        qn, vn, tn = [], [], []
        for n in self.joint_names:
            if n in self.spherical_joints:
                qn += [f"{n}_q{a}" for a in "wxyz"]
                vn += [f"{n}_w{a}" for a in "xyz"]
                tn += [f"tau_{n}_{a}" for a in "xyz"]
            else:
                qn.append(n)
                vn.append(f"{n}_rate")
                tn.append(f"tau_{n}")
        return ["t", *qb, *qn, *vb, *vn, *ab, *tn, "kinetic_energy", "potential_energy"]

    def to_csv(self, path) -> None:
        """Write the columns of :meth:`columns` (one row per output time, full float64 precision,
        comma separated, header row first). The wrenches are not exported (see :meth:`save`)."""
        table = np.column_stack([self.t, self.q, self.v, self.base_acc, self.tau, self.kinetic_energy,
                                 self.potential_energy])
        np.savetxt(path, table, delimiter=",", header=",".join(self.columns()), comments="", fmt="%.17g")

    def save(self, path) -> None:
        """Save every field to a ``.npz`` file (no pickles); read it back with :meth:`load`."""
        data = {name: getattr(self, name) for name in _ARRAYS + _BALANCE}
        if self.contacts is not None:
            data.update({f"contact_{n}": getattr(self.contacts, n) for n in _CONTACT_ARRAYS},
                        contact_names=np.array(self.contacts.names, dtype=str))
        if self.force_state is not None:
            data["force_state"] = self.force_state
        if self.multipliers is not None:
            data.update(multipliers=self.multipliers, constraint_rows=np.array(self.constraint_rows, dtype=str))
        if self.constraint_forces:
            data.update(constraint_force_labels=np.array([c.constraint for c in self.constraint_forces], dtype=str),
                        constraint_force_bodies=np.array([c.body for c in self.constraint_forces], dtype=str),
                        **{f"constraint_force_{k}_{part}": getattr(c, part) for k, c in enumerate(self.constraint_forces)
                           for part in _FORCE_PARTS})
        data.update(joint_names=np.array(self.joint_names, dtype=str), imposed=np.array(self.imposed, dtype=str),
                    spherical_joints=np.array(self.spherical_joints, dtype=str),
                    model_name=np.array(self.model_name), base=np.array(self.base),
                    integrator=np.array(self.integrator),
                    stats_keys=np.array(list(self.stats), dtype=str),
                    stats_values=np.array(list(self.stats.values()), dtype=np.int64))
        np.savez(path, **data)

    @classmethod
    def load(cls, path) -> Trajectory:
        """The Trajectory saved by :meth:`save` at ``path``."""
        with np.load(path, allow_pickle=False) as f:
            missing = [n for n in (*_ARRAYS, "joint_names", "model_name", "base") if n not in f.files]
            if missing:
                raise ValueError(f"{path}: not a saved Trajectory, missing {missing}")
            kw = {name: f[name] for name in _ARRAYS}
            kw.update(joint_names=tuple(str(x) for x in f["joint_names"]),
                      imposed=tuple(str(x) for x in f["imposed"]), model_name=str(f["model_name"]),
                      base=str(f["base"]), integrator=str(f["integrator"]),
                      stats={str(k): int(v) for k, v in zip(f["stats_keys"], f["stats_values"])})
            if "spherical_joints" in f.files:
                kw["spherical_joints"] = tuple(str(x) for x in f["spherical_joints"])
            for name in _BALANCE:
                kw[name] = f[name] if name in f.files else np.full(kw["t"].shape, np.nan)
            if "force_state" in f.files:
                kw["force_state"] = f["force_state"]
            if "multipliers" in f.files:
                kw["multipliers"] = f["multipliers"]
                kw["constraint_rows"] = tuple(str(x) for x in f["constraint_rows"])
            if "constraint_force_labels" in f.files:
                from locodyn.constraints.forces import ContactForce

                kw["_constraint_forces"] = tuple(
                    ContactForce(str(label), str(body), *(f[f"constraint_force_{k}_{part}"] for part in _FORCE_PARTS))
                    for k, (label, body) in enumerate(zip(f["constraint_force_labels"], f["constraint_force_bodies"])))
            if "contact_names" in f.files:
                kw["contacts"] = Contacts(tuple(str(x) for x in f["contact_names"]),
                                          *(f[f"contact_{n}"] for n in _CONTACT_ARRAYS))
        return cls(**kw)

    def __repr__(self):
        return (f"Trajectory({self.model_name!r}, {len(self)} samples over [{self.t[0]:g}, {self.t[-1]:g}] s, "
                f"integrator={self.integrator!r})")
