"""RodTrajectory: a simulated rod, its sections' poses, strains and stresses along X and t."""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from pathlib import Path

import numpy as np


@dataclass
class RodTrajectory:
    """A rod's motion sampled at N output times and k sections X. SI units.

    Attributes:
        t: (N,) times (s).
        X: (k,) reference arc lengths of the recorded sections (m), 0 = base/head, L = tip.
        R: (N, k, 3, 3) orientation of each section frame in the world (x = tangent).
        p: (N, k, 3) position of each section's centre in the world (m).
        strain: (N, k, 6) ξ(X, t) = (Γ, K) in the section frame (—, rad/m).
        stress: (N, k, 6) Λ(X, t) = (N, C): the wrench (N, N m) the part beyond X exerts on the
            part before it, section frame — for an imposed strain, what the muscles must produce.
        q, qdot: (N, n) GVS strain coordinates and their rates (soft rods), else None.
        head_R, head_p: (N, 3, 3), (N, 3) the head / base frame in the world (the X = 0 section).
        head_twist: (N, 6) the head's twist η₀ = (V, Ω) in the head frame (m/s, rad/s).
        head_acceleration: (N, 6) η̇₀ in the head frame (m/s², rad/s²), or None.
        energy: {name: (N,)} kinetic, elastic, gravity, … (J) where the model computes them
            (a soft rod with an added mass: the kinetic energy of body + fluid).
        momentum: (N, 6) the total momentum (P, H) in the world frame about its origin
            (kg m/s, kg m²/s; with an added mass the total impulse of body + fluid), or None.
        contact: (N, 6) the anchorage's wrench on the rod (anchored section frame, N, N m; NaN
            where nothing is anchored), or None. anchor: (N,) the anchored grid node (−1: none),
            or None — with several anchors the first's; anchors (N, m), contacts (N, m, 6): every
            anchored node of each record and its contact wrench (padded with −1 and NaN).
        internal_wrench: (N, k, 6) a soft rod's internal wrench Λ(X, t) = (N, C) (N, N m),
            section frame, all six components (the stress's convention): from the balance of
            the distal part [X, L] — its weight and buoyancy, tip loads, Lighthill's tail force,
            the drag (RFT, quadratic) and the ground with its velocity damping, minus its
            inertial wrench 𝓜η̇ − ad_ηᵀ𝓜η (𝓜 with an added mass; a tip body's) from the
            recorded accelerations (:mod:`~locodyn.cosserat.wrench`); the total section wrench
            (tendons and muscles are internal). None for imposed-strain runs. Computed at its
            first access (about 0.2 ms a record).
        tree_q, tree_v, tree_acceleration, tree_torque: (N, nq), (N, nv), (N, nv), (N, nv) the
            configuration, velocity, its rate v̇ and the joint torques of the rigid tree that
            carries the rod
            (:func:`~locodyn.cosserat.attached_sim.simulate_attached`; head_R, head_p,
            head_twist are then the clamp frame's), else None.
        stats: {name: int} steps, iterations, evaluations.
        method: a short description of the model and the integrator.
    """

    t: np.ndarray
    X: np.ndarray
    R: np.ndarray
    p: np.ndarray
    strain: np.ndarray | None = None
    stress: np.ndarray | None = None
    q: np.ndarray | None = None
    qdot: np.ndarray | None = None
    head_R: np.ndarray | None = None
    head_p: np.ndarray | None = None
    head_twist: np.ndarray | None = None
    head_acceleration: np.ndarray | None = None
    energy: dict = field(default_factory=dict)
    momentum: np.ndarray | None = None
    contact: np.ndarray | None = None
    anchor: np.ndarray | None = None
    anchors: np.ndarray | None = None
    contacts: np.ndarray | None = None
    #: internal_wrench's storage: the array, None, or a function () ↦ array evaluated (and
    #: kept) at the first access — the simulators leave its cost out of the run
    _internal_wrench: object = field(default=None, repr=False)
    tree_q: np.ndarray | None = None
    tree_v: np.ndarray | None = None
    tree_acceleration: np.ndarray | None = None
    tree_torque: np.ndarray | None = None
    stats: dict = field(default_factory=dict)
    method: str = ""

    @property
    def internal_wrench(self):
        """(N, k, 6) Λ(X, t) in all six components, or None (see the class docstring);
        computed from the records at the first access."""
        if callable(self._internal_wrench):
            self._internal_wrench = self._internal_wrench()
        return self._internal_wrench

    @internal_wrench.setter
    def internal_wrench(self, value):
        """An array (N, k, 6), None, or a function () ↦ array evaluated at the first access."""
        self._internal_wrench = value

    @property
    def tip_position(self):
        """(N, 3) position of the X = L section (m)."""
        return self.p[:, -1]

    def save(self, path):
        """Write the trajectory to ``path`` (.npz): arrays, energies (``energy_<name>``), stats."""
        path = Path(path)
        self.internal_wrench  # evaluated, so that it is saved
        arrays = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, np.ndarray):
                arrays[f.name] = value
        for name, value in self.energy.items():
            arrays[f"energy_{name}"] = np.asarray(value)
        for name, value in self.stats.items():
            arrays[f"stats_{name}"] = np.asarray(value)
        arrays["method"] = np.asarray(self.method)
        np.savez(path, **arrays)

    @classmethod
    def load(cls, path):
        """Read a trajectory written by :meth:`save`."""
        with np.load(Path(path)) as data:
            names = {f.name for f in fields(cls)}
            kwargs = {k: data[k] for k in data.files if k in names and k != "method"}
            kwargs["energy"] = {k[7:]: data[k] for k in data.files if k.startswith("energy_")}
            kwargs["stats"] = {k[6:]: int(data[k]) for k in data.files if k.startswith("stats_")}
            kwargs["method"] = str(data["method"]) if "method" in data.files else ""
        return cls(**kwargs)
