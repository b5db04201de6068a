"""The static, immutable description of a mobile multibody system."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from numba import njit

from locodyn.errors import ModelError, UnknownNameError
from locodyn.lie import so3
from locodyn.model.geometry import flat_arrays
from locodyn.model.layout import (
    REAL_FIELDS,
    ADDED_INERTIA,
    ADDED_INERTIA_BELOW,
    ANY_VARIABLE_SUBSPACE,
    PLACEMENT_ROTATION_IDENTITY,
    VARIABLE_SUBSPACE,
    has_added_inertia,
    joint_kind,
    joint_nq,
    joint_q_start,
    joint_v_start,
    named_arrays,
    nbodies,
    pack,
)
from locodyn.model.joints import (
    JOINT_TYPES,
    SEGMENT,
    euclidean,
    joint_difference,
    joint_integrate,
    kind,
    motion_subspace,
)
from locodyn.model.state_table import STATE_SCRATCH, write_state_table

# the per-body buffers handed to the Numba kernels, and their named views: model/layout.py
# added[i] (the kernels' ``added`` argument, Model.kernel_added) = body i's added inertia as 36
# numbers (6×6 row-major, symmetric positive semi-definite, body frame, (linear, angular) order;
# zero unless the ADDED_INERTIA flag is set) — or None for a model without added inertia: the
# kernels test ``added is None``, which Numba decides when it compiles them (dead-branch
# pruning), so that the rigid-only specialisation holds no added-inertia code at all
N_ADDED = 36

#: symmetry of an added inertia: max |A − Aᵀ| ≤ ADDED_SYMMETRY_TOL · max |A| (then symmetrised)
ADDED_SYMMETRY_TOL = 1e-9
#: positive semi-definiteness of an added inertia: smallest eigenvalue ≥ −ADDED_PSD_TOL · max |eig|
ADDED_PSD_TOL = 1e-12


def spatial_inertia(mass, com, inertia_com):
    """Spatial inertia (6, 6) at the body origin, (linear, angular) ordering.

    M = [[m I, −m c^], [m c^, I_c − m c^ c^]] for a mass m (kg), a centre of mass c (3,)
    (m) and a rotational inertia I_c (3, 3) (kg m²) about the CoM, all in the body frame.
    """
    C = so3.hat(np.asarray(com, dtype=np.float64))
    M = np.zeros((6, 6))
    M[:3, :3] = mass * np.eye(3)
    M[:3, 3:] = -mass * C
    M[3:, :3] = mass * C
    M[3:, 3:] = np.asarray(inertia_com) - mass * (C @ C)
    return M


def check_added_inertia(value, where: str) -> np.ndarray:
    """An added inertia as a symmetric (6, 6) float64 array, checked: finite, symmetric to
    ADDED_SYMMETRY_TOL (then symmetrised exactly), positive semi-definite to ADDED_PSD_TOL.

    The block is in the body frame at the body origin, (linear, angular) order:
    [[kg, kg m], [kg m, kg m²]]. ``where`` names it in the ModelError raised otherwise.
    """
    try:
        A = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ModelError(f"{where}: expected a (6, 6) matrix of numbers, found {value!r}") from None
    if A.shape != (6, 6):
        raise ModelError(f"{where}: expected a (6, 6) matrix in the body frame, (linear, angular) order, "
                         f"found shape {A.shape}")
    if not np.all(np.isfinite(A)):
        bad = [tuple(int(x) for x in rc) for rc in np.argwhere(~np.isfinite(A))]
        raise ModelError(f"{where}: entries must be finite, found {A[bad[0]]} at (row, column) {bad}")
    scale = float(np.max(np.abs(A)))
    asym = float(np.max(np.abs(A - A.T)))
    if asym > ADDED_SYMMETRY_TOL * scale:
        r, c = (int(x) for x in np.unravel_index(np.argmax(np.abs(A - A.T)), A.shape))
        raise ModelError(f"{where}: must be symmetric, found A[{r}, {c}] = {A[r, c]:.6g} but A[{c}, {r}] = "
                         f"{A[c, r]:.6g} (max |A − Aᵀ| = {asym:.3g}, tolerance {ADDED_SYMMETRY_TOL:g} × max |A|)")
    A = 0.5 * (A + A.T)
    eig = np.linalg.eigvalsh(A)
    if eig[0] < -ADDED_PSD_TOL * float(np.max(np.abs(eig))):
        raise ModelError(f"{where}: must be positive semi-definite (a kinetic energy ½ νᵀ A ν ≥ 0), found the "
                         f"eigenvalue {eig[0]:.6g} (eigenvalues {np.array2string(eig, precision=4)})")
    return A


def _frozen(a, dtype=np.float64):
    a = np.array(a, dtype=dtype)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Model:
    """A tree of rigid bodies on a moving base. Immutable; build it with
    :class:`locodyn.ModelBuilder`, :func:`locodyn.load_urdf` or :func:`locodyn.load`.

    Bodies are numbered in topological order (``parents[i] < i``); body 0 is the base.
    Configuration ``q`` (nq,) and velocity ``v`` (nv,):

    * ``base="free"``: q = [p (3, m, world), quaternion (w, x, y, z) (4), joints],
      v = [V (3, m/s), Ω (3, rad/s) — the base twist in the base frame, joint rates];
    * ``base="planar"``: q = [x, y (m), θ (rad), joints], v = [Vx, Vy, Ω (body frame), rates];
    * ``base="fixed"``: q = joints, v = joint rates.

    Each joint's coordinates and rates sit at ``idx_q[i]``, ``idx_v[i]``: one of each for a
    revolute (rad) or prismatic (m) joint; a unit quaternion (w, x, y, z) and the body-frame
    angular velocity (rad/s) for a spherical joint (:mod:`locodyn.model.joints`).

    The arrays below are read-only.

    Attributes:
        name: model name.
        base: ``"free"``, ``"planar"`` or ``"fixed"``.
        body_names: (nb,) names; ``joint_names``: (nb − 1,) names of the joints of bodies 1…nb−1.
        parents: (nb,) parent index, −1 for the base.
        joint_types: (nb,) codes of :mod:`locodyn.model.joints`.
        axes: (nb, 3) unit joint axes in the body frame (zero for the base).
        placement_rotations, placement_translations: (nb, 3, 3), (nb, 3): joint frame in the
            parent body frame at q = 0.
        masses, coms, inertias: (nb,) kg; (nb, 3) m in the body frame; (nb, 3, 3) kg m² about
            the CoM.
        q_lower, q_upper: (nq − nq_base,) joint position limits (rad or m), one per joint
            coordinate, used by :meth:`random_configuration` (not by a spherical joint's).
        frame_names, frame_bodies, frame_rotations, frame_translations: named frames (every body
            has one of its own name, at its origin) and their placement in their body.
        gravity: (3,) m/s² in the world frame.
        added_inertias: (nb, 6, 6) the added (virtual) inertia of each body, zero by default —
            a fluid's added mass, symmetric positive semi-definite, not of rigid-body form: in the
            body frame at the body origin, (linear, angular) order, blocks [[kg, kg m], [kg m,
            kg m²]]. Every dynamics algorithm uses I_rigid + I_added (see
            :meth:`with_added_inertia`); set it with that method.
        couplings: tuple of :class:`locodyn.constraints.Coupling` — the joints another joint
            drives (``load_urdf(..., mimic="couple")``: one per URDF ``<mimic>`` element), empty by
            default; enforced where passed as constraints (``simulate(constraints=...)``,
            :func:`locodyn.constraints.builtin_constraints` includes them).
        geometries: tuple of :class:`locodyn.model.geometry.Geometry` — the shapes attached to
            the bodies (collision and visual), each placed in its body's frame (R_BG, p_BG), sizes
            in m; a URDF link merged by a fixed joint brings its shapes to the moving body.
        geom_bodies, geom_kinds, geom_roles, geom_rotations, geom_translations, geom_sizes: the
            same as flat arrays for the kernels, ng = len(geometries) rows: body index (ng,)
            int64; kind code (ng,) int64 (geometry.SPHERE 0, BOX 1, CYLINDER 2, CAPSULE 3, DISC 4,
            MESH 5); role code (ng,) int64 (COLLISION 0, VISUAL 1); R_BG (ng, 3, 3); p_BG (ng, 3)
            m; size (ng, 3) m — sphere (r, 0, 0), box (a, b, c) full edges along G's x, y, z,
            cylinder and capsule (r, L, 0) along G's z (L the cylindrical part), disc (r, 0, 0)
            in G's x–y plane; a mesh is given by its bounding box: p_BG its centre, size its
            edges (zeros if the mesh file was not read).
        arrays: the per-element arrays the kernels read, by name ({name: read-only array}:
            body_parent, joint_kind, joint_q_start, joint_v_start, joint_nq, joint_nv,
            body_flags, run_start, P_R_J, P_p_J, joint_axis, motion_subspace, spatial_inertia,
            body_mass, body_com, rigid_inertia; shapes and meaning in
            :mod:`locodyn.model.layout`); ``ints``, ``reals`` the two packed tables they are
            views of, which the kernels read through that module's accessors;
            ``kernel_data`` = (ints, reals, gravity) as handed to them, and
            ``kernel_tree`` = (ints, reals) for the kernels that need no gravity;
            ``kernel_added`` = the added inertias (nb, 36) (6×6 row-major) for the kernels, or
            None when the model has none; and
            ``matrix_shape`` = (nv, nv), prebuilt for the outputs of the single-state fast paths
            (private).
        segments: the Cosserat segment joints (:class:`~locodyn.model.joints.cosserat_segment.Segment`,
            one per body whose joint is a ``cosserat_segment``: its length, reference strain and
            strain basis); ``kernel_segments`` = (their body indices (ns,) int64, their parameter
            rows (ns, N_PARAMS)) for the state-table kernel
            (:mod:`locodyn.model.state_table`), or None for a model without (its kernels
            then read ``reals`` as they are).
    """

    name: str
    base: str
    body_names: tuple
    joint_names: tuple
    parents: np.ndarray
    joint_types: np.ndarray
    axes: np.ndarray
    placement_rotations: np.ndarray
    placement_translations: np.ndarray
    masses: np.ndarray
    coms: np.ndarray
    inertias: np.ndarray
    q_lower: np.ndarray
    q_upper: np.ndarray
    frame_names: tuple
    frame_bodies: np.ndarray
    frame_rotations: np.ndarray
    frame_translations: np.ndarray
    gravity: np.ndarray
    geometries: tuple = ()
    added_inertias: np.ndarray | None = None
    couplings: tuple = ()
    segments: tuple = ()
    nq: int = field(init=False)
    nv: int = field(init=False)
    idx_q: np.ndarray = field(init=False, repr=False)
    idx_v: np.ndarray = field(init=False, repr=False)
    ints: np.ndarray = field(init=False, repr=False)
    reals: np.ndarray = field(init=False, repr=False)
    arrays: dict = field(init=False, repr=False)
    kernel_data: tuple = field(init=False, repr=False)
    kernel_tree: tuple = field(init=False, repr=False)
    kernel_added: np.ndarray | None = field(init=False, repr=False)
    kernel_segments: tuple | None = field(init=False, repr=False)
    matrix_shape: tuple = field(init=False, repr=False)
    geom_bodies: np.ndarray = field(init=False, repr=False)
    geom_kinds: np.ndarray = field(init=False, repr=False)
    geom_roles: np.ndarray = field(init=False, repr=False)
    geom_rotations: np.ndarray = field(init=False, repr=False)
    geom_translations: np.ndarray = field(init=False, repr=False)
    geom_sizes: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        nb = len(self.body_names)
        nq_j = np.zeros(nb, dtype=np.int64)
        nv_j = np.zeros(nb, dtype=np.int64)
        by_code = {code: (nq, nv) for code, nq, nv in JOINT_TYPES.values()}
        for i, jt in enumerate(self.joint_types):
            nq_j[i], nv_j[i] = by_code[int(jt)]
        segments = self._checked_segments(nb)
        for seg in segments:
            nq_j[seg.body] = nv_j[seg.body] = seg.k
        idx_q = np.concatenate([[0], np.cumsum(nq_j)[:-1]]).astype(np.int64)
        idx_v = np.concatenate([[0], np.cumsum(nv_j)[:-1]]).astype(np.int64)
        added = self._checked_added_inertias(nb)
        # body_flags, run_start: per body; the ADDED_INERTIA_BELOW bit of each body's subtree,
        # leaves to root (parents[i] < i)
        flags = np.zeros(nb, dtype=np.int64)
        runs = np.zeros(nb, dtype=np.int64)
        for i in range(nb):
            if np.array_equal(self.placement_rotations[i], np.eye(3)) and self.joint_types[i] != SEGMENT:
                flags[i] |= PLACEMENT_ROTATION_IDENTITY
            if np.any(added[i] != 0.0):
                flags[i] |= ADDED_INERTIA | ADDED_INERTIA_BELOW
            par = int(self.parents[i])
            runs[i] = runs[par] if par >= 0 and par == i - 1 else i
        for i in range(nb - 1, 0, -1):
            if flags[i] & ADDED_INERTIA_BELOW and self.parents[i] >= 0:
                flags[self.parents[i]] |= ADDED_INERTIA_BELOW
        # Cosserat segments: their bodies' S depends on q (the kernels read the state table)
        for seg in segments:
            flags[seg.body] |= VARIABLE_SUBSPACE
            flags[0] |= ANY_VARIABLE_SUBSPACE
        S = np.zeros((nb, 6, 6))
        spatial = np.zeros((nb, 6, 6))
        for i in range(nb):
            if self.joint_types[i] != SEGMENT:
                S[i, :, : nv_j[i]] = motion_subspace(int(self.joint_types[i]), self.axes[i])
            spatial[i] = spatial_inertia(self.masses[i], self.coms[i], self.inertias[i])
        # the same inertia as 13 numbers: m, h = m c, I_o = I_c − m c^ c^ (the 6×6 blocks)
        rigid = np.concatenate([self.masses[:, None], self.masses[:, None] * self.coms,
                                spatial[:, 3:, 3:].reshape(nb, 9)], axis=1)
        ints, reals = pack({
            "body_parent": self.parents, "joint_kind": self.joint_types, "joint_q_start": idx_q,
            "joint_v_start": idx_v, "joint_nq": nq_j, "joint_nv": nv_j, "body_flags": flags, "run_start": runs,
            "P_R_J": self.placement_rotations, "P_p_J": self.placement_translations, "joint_axis": self.axes,
            "motion_subspace": S, "spatial_inertia": spatial, "body_mass": self.masses, "body_com": self.coms,
            "rigid_inertia": rigid}, state_columns=bool(segments))
        if segments:
            # the model's own table holds the state q = 0, v = 0 of its segments (S(0), zero bias)
            bodies = np.array([seg.body for seg in segments], dtype=np.int64)
            params = np.array([seg.params() for seg in segments])
            zero = np.zeros(int(nv_j.sum()))
            table = reals.copy()
            write_state_table(ints, reals, bodies, params, np.zeros(int(nq_j.sum())), zero, table,
                              np.empty(STATE_SCRATCH))
            lo, hi = REAL_FIELDS["motion_subspace"]
            for seg in segments:
                reals[seg.body, lo:hi] = table[seg.body, lo:hi]
            kernel_segments = (bodies, params)
        else:
            kernel_segments = None
        set_ = object.__setattr__
        set_(self, "added_inertias", _frozen(added))
        set_(self, "geometries", tuple(self.geometries))
        for key, value in flat_arrays(self.geometries, nb, f"model {self.name!r}").items():
            set_(self, key, value)
        set_(self, "nq", int(nq_j.sum()))
        set_(self, "nv", int(nv_j.sum()))
        set_(self, "idx_q", _frozen(idx_q, np.int64))
        set_(self, "idx_v", _frozen(idx_v, np.int64))
        # the kernels get writable arrays (Numba dispatches on read-only arrays about 0.15 µs
        # slower each); the public attributes are read-only views of the same memory
        gravity = np.array(self.gravity, dtype=np.float64)
        set_(self, "kernel_data", (ints, reals, gravity))
        set_(self, "kernel_tree", (ints, reals))
        has_added = bool(np.any(added != 0.0))
        set_(self, "kernel_added", np.ascontiguousarray(added.reshape(nb, N_ADDED)) if has_added else None)
        set_(self, "matrix_shape", (self.nv, self.nv))
        set_(self, "segments", segments)
        set_(self, "kernel_segments", kernel_segments)
        set_(self, "ints", ints.view())
        set_(self, "reals", reals.view())
        self.ints.setflags(write=False)
        self.reals.setflags(write=False)
        set_(self, "arrays", named_arrays(self.ints, self.reals))

    def _checked_added_inertias(self, nb) -> np.ndarray:
        """The added inertias (nb, 6, 6), zeros when none were given, each checked
        (:func:`check_added_inertia`)."""
        if self.added_inertias is None:
            return np.zeros((nb, 6, 6))
        given = np.asarray(self.added_inertias, dtype=np.float64)
        if given.shape != (nb, 6, 6):
            raise ModelError(f"model {self.name!r}: added_inertias must have shape ({nb}, 6, 6), one per body, "
                             f"found {given.shape}")
        return np.array([check_added_inertia(given[i], f"model {self.name!r}: added inertia of body "
                                             f"{self.body_names[i]!r}") for i in range(nb)]).reshape(nb, 6, 6)

    def _checked_segments(self, nb) -> tuple:
        """The segments as a tuple sorted by body, one per body whose joint is a Cosserat segment
        and none elsewhere; ModelError naming the body otherwise."""
        segments = tuple(sorted(self.segments, key=lambda seg: seg.body))
        have = [seg.body for seg in segments]
        want = [i for i in range(nb) if self.joint_types[i] == SEGMENT]
        if have != want:
            raise ModelError(f"model {self.name!r}: segments must give one Cosserat segment per body whose joint is a "
                             f"cosserat_segment, bodies {want}, found them for bodies {have}")
        return segments

    def with_added_inertia(self, added: dict) -> Model:
        """A new Model whose named bodies carry the given added (virtual) inertias.

        An added inertia A (6, 6) is a symmetric positive semi-definite matrix, not of rigid-body
        form — typically a fluid's added mass (Kirchhoff, Lamb). It is in the body frame at the
        body origin, (linear, angular) order, with blocks [[kg, kg m], [kg m, kg m²]]: the
        body's kinetic energy becomes ½ νᵀ (I_rigid + A) ν for its twist ν = (v, ω) in its frame.
        Every dynamics algorithm (rnea, nonlinear_effects, crba, aba, locomotion_dynamics,
        locked_inertia, mechanical_connection, geometric_phase, simulate, kinetic_energy and the
        symbolic twin) then uses I = I_rigid + A in the body's Newton–Euler (Kirchhoff) equations

            f = I a + ν ×* (I ν)     (the bias −ad*_ν (I ν) of the Poincaré form),

        with a the body's true acceleration: the added mass has no weight (gravity acts on the
        rigid mass only; a body's buoyancy is not modelled) and generalized_gravity is unchanged. The
        centre of mass, the centroidal momentum and the potential energy stay those of the rigid
        bodies (the momentum of body + added inertia is μ = 𝕄 η + m ṙ of :func:`locked_inertia`).

        Args:
            added: {body name: (6, 6) array}. The named bodies get these added inertias (replacing
                theirs); the others keep theirs. A zero matrix removes a body's added inertia.

        Raises:
            UnknownNameError: a name that is not a body of the model.
            ModelError: a matrix that is not (6, 6), not finite, not symmetric (to
                ADDED_SYMMETRY_TOL) or not positive semi-definite (to ADDED_PSD_TOL); the message
                names the body and what was found.
        """
        if not isinstance(added, dict):
            raise TypeError(f"with_added_inertia: expected a dict {{body name: (6, 6) array}}, found "
                            f"{type(added).__name__}")
        new = np.array(self.added_inertias)
        for name, value in added.items():
            i = self.body_index(name)
            new[i] = check_added_inertia(value, f"model {self.name!r}: added inertia of body {name!r}")
        return replace(self, added_inertias=new)

    # --- sizes and look-ups ---------------------------------------------------------

    @property
    def nbodies(self) -> int:
        """Number of bodies, base included."""
        return len(self.body_names)

    @property
    def nq_base(self) -> int:
        """Size of the base part of q: 7 (free), 3 (planar) or 0 (fixed)."""
        return {"free": 7, "planar": 3, "fixed": 0}[self.base]

    @property
    def nv_base(self) -> int:
        """Size of the base part of v: 6 (free), 3 (planar) or 0 (fixed)."""
        return {"free": 6, "planar": 3, "fixed": 0}[self.base]

    @property
    def total_mass(self) -> float:
        """Sum of the body masses (kg)."""
        return float(self.masses.sum())

    def body_index(self, name: str) -> int:
        """Index of the body called ``name``."""
        try:
            return self.body_names.index(name)
        except ValueError:
            raise UnknownNameError(f"model {self.name!r} has no body {name!r}; bodies: {list(self.body_names)}") from None

    def frame_index(self, frame) -> int:
        """Index of a frame given by name or index."""
        if isinstance(frame, (int, np.integer)) and not isinstance(frame, bool):
            if not 0 <= frame < len(self.frame_names):
                raise IndexError(f"frame: index {frame} out of range [0, {len(self.frame_names)}) for model "
                                 f"{self.name!r}")
            return int(frame)
        try:
            return self.frame_names.index(frame)
        except ValueError:
            raise UnknownNameError(f"model {self.name!r} has no frame {frame!r}; frames: {list(self.frame_names)}") from None

    def joint_q_index(self, joint_name: str) -> int:
        """Index in q of the (one-dof) joint called ``joint_name``."""
        return int(self.idx_q[self.joint_names.index(joint_name) + 1])

    def joint_v_index(self, joint_name: str) -> int:
        """Index in v of the (one-dof) joint called ``joint_name``."""
        return int(self.idx_v[self.joint_names.index(joint_name) + 1])

    # --- configurations -------------------------------------------------------------

    def neutral(self) -> np.ndarray:
        """The neutral configuration (nq,): each joint kind's own (base at the origin with the
        identity quaternion, joints 0)."""
        nqs = self.arrays["joint_nq"]
        return np.concatenate([np.zeros(nqs[i]) if jt == SEGMENT else kind(jt).neutral()
                               for i, jt in enumerate(self.joint_types)])

    def random_configuration(self, rng: np.random.Generator) -> np.ndarray:
        """A random configuration (nq,) by each joint kind's law, the joints first in body order
        (uniform in [q_lower, q_upper]; a spherical joint a uniform rotation), then the base:
        position uniform in [−1, 1]³ m (x, y for planar), orientation uniform on SO(3) (θ in
        [−π, π])."""
        q = np.empty(self.nq)
        qs, nqs = self.arrays["joint_q_start"], self.arrays["joint_nq"]
        for i in range(1, self.nbodies):
            lo, hi = qs[i] - self.nq_base, qs[i] - self.nq_base + nqs[i]
            law = kind(self.joint_types[i]).random
            q[qs[i] : qs[i] + nqs[i]] = law(rng, self.q_lower[lo:hi], self.q_upper[lo:hi])
        q[: self.nq_base] = kind(self.joint_types[0]).random(rng, None, None)
        return q

    def _check_pair(self, name_a, a, size_a, name_b, b, size_b):
        """Shapes (size,) or (batch, size) for both, with the same batch; ValueError naming them."""
        a = np.asarray(a, dtype=np.float64)
        b = np.asarray(b, dtype=np.float64)
        ok_a = a.ndim in (1, 2) and a.shape[-1] == size_a
        ok_b = b.ndim in (1, 2) and b.shape[-1] == size_b
        if not ok_a:
            raise ValueError(f"{name_a}: expected shape ({size_a},) or (batch, {size_a}) for model {self.name!r}, found {a.shape}")
        if not ok_b:
            raise ValueError(f"{name_b}: expected shape ({size_b},) or (batch, {size_b}) for model {self.name!r}, found {b.shape}")
        if a.shape[:-1] != b.shape[:-1]:
            raise ValueError(f"{name_b}: expected the batch shape of {name_a}, {a.shape[:-1]}, found {b.shape[:-1]} "
                             f"(shapes {a.shape} and {b.shape})")
        return np.ascontiguousarray(a), np.ascontiguousarray(b)

    def integrate(self, q, v, dt=1.0) -> np.ndarray:
        """q ⊕ v·dt (nq,), joint by joint by its kind's rule: the base moves along the
        exponential map of its body twist (g ← g · exp(η dt) on SE(3) or SE(2)), a spherical
        joint by q ⊗ exp(ω dt), the other joints by q + q̇ dt. Accepts batches (leading
        dimension on q and v)."""
        q, v = self._check_pair("q", q, self.nq, "v", v, self.nv)
        out = np.empty_like(q)
        for qi, vi, oi in zip(q.reshape(-1, self.nq), v.reshape(-1, self.nv), out.reshape(-1, self.nq)):
            _integrate(self.ints, qi, vi, float(dt), oi)
        return out

    def difference(self, q0, q1) -> np.ndarray:
        """The velocity v (nv,) with integrate(q0, v, 1) = q1, joint by joint by its kind's
        rule: log(g0⁻¹ g1) on the base, log(R0ᵀ R1) on a spherical joint, q1 − q0 on the
        others. Accepts batches."""
        q0, q1 = self._check_pair("q0", q0, self.nq, "q1", q1, self.nq)
        out = np.empty(q0.shape[:-1] + (self.nv,))
        for a, b, oi in zip(q0.reshape(-1, self.nq), q1.reshape(-1, self.nq), out.reshape(-1, self.nv)):
            _difference(self.ints, a, b, oi)
        return out


@njit(cache=True)
def _integrate(ints, q, v, dt, out):
    """out (nq,) = q ⊕ v dt, each joint by :func:`~locodyn.model.joints.joint_integrate`."""
    for i in range(nbodies(ints)):
        if joint_kind(ints, i) == SEGMENT:
            # a segment's k coordinates: q + q̇ dt (the Euclidean rule, entry by entry)
            for k in range(joint_nq(ints, i)):
                euclidean.integrate(q, joint_q_start(ints, i) + k, v, joint_v_start(ints, i) + k, dt, out)
            continue
        joint_integrate(joint_kind(ints, i), q, joint_q_start(ints, i), v, joint_v_start(ints, i), dt, out)


@njit(cache=True)
def _difference(ints, q0, q1, out):
    """out (nv,) = the rates from q0 to q1, each joint by :func:`~locodyn.model.joints.joint_difference`."""
    for i in range(nbodies(ints)):
        if joint_kind(ints, i) == SEGMENT:
            for k in range(joint_nq(ints, i)):
                euclidean.difference(q0, q1, joint_q_start(ints, i) + k, joint_v_start(ints, i) + k, out)
            continue
        joint_difference(joint_kind(ints, i), q0, q1, joint_q_start(ints, i), joint_v_start(ints, i), out)
