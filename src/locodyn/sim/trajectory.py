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
        tau: (N, nj) joint torques (N m or N): computed for the imposed joints, the applied ones
            (spring–damper and user torques) for the passive joints.
        wrenches: (N, nb, 6) wrench (force, torque) that each body's parent exerts on it through
            its joint, in the body frame (zero for the base of a free model: nothing holds it).
        kinetic_energy, potential_energy: (N,) J; the kinetic energy is ½ vᵀ M v, the bodies'
            added inertias included (:meth:`~locodyn.Model.with_added_inertia`); the potential is
            that of the model's own gravity on the rigid masses (external force models, e.g.
            :class:`~locodyn.forces.Gravity`, are not in it).
        joint_names: (nj,) names of the joints in q order; imposed: names of the joints the gait
            drove; model_name, base ("free", "planar", "fixed"), integrator.
        stats: {"steps", "rejected", "evaluations"}: accepted and rejected steps, stage
            evaluations of the dynamics.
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

    def __len__(self):
        return self.t.shape[0]

    @property
    def energy(self) -> np.ndarray:
        """(N,) mechanical energy T + U (J)."""
        return self.kinetic_energy + self.potential_energy

    def columns(self) -> list[str]:
        """CSV column names: t, q (base then joint names), v (base then ``<joint>_rate``), η̇
        (``dvx`` …), ``tau_<joint>``, kinetic_energy, potential_energy."""
        qb, vb, ab = BASE_COLUMNS[self.base]
        names = list(self.joint_names)
        return (["t", *qb, *names, *vb, *(f"{n}_rate" for n in names), *ab, *(f"tau_{n}" for n in names),
                 "kinetic_energy", "potential_energy"])

    def to_csv(self, path) -> None:
        """Write the columns of :meth:`columns` (one row per output time, full float64 precision,
        comma separated, header row first). The wrenches are not exported (see :meth:`save`)."""
        table = np.column_stack([self.t, self.q, self.v, self.base_acc, self.tau, self.kinetic_energy,
                                 self.potential_energy])
        np.savetxt(path, table, delimiter=",", header=",".join(self.columns()), comments="", fmt="%.17g")

    def save(self, path) -> None:
        """Save every field to a ``.npz`` file (no pickles); read it back with :meth:`load`."""
        data = {name: getattr(self, name) for name in _ARRAYS}
        data.update(joint_names=np.array(self.joint_names, dtype=str), imposed=np.array(self.imposed, dtype=str),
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
        return cls(**kw)

    def __repr__(self):
        return (f"Trajectory({self.model_name!r}, {len(self)} samples over [{self.t[0]:g}, {self.t[-1]:g}] s, "
                f"integrator={self.integrator!r})")
