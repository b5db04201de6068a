"""Build a :class:`~locodyn.model.model.Model` body by body, in Python."""

from __future__ import annotations

import warnings

import numpy as np

from locodyn.errors import ModelError, ModelWarning
from locodyn.lie import so3
from locodyn.model.geometry import make_geometry
from locodyn.model.joints import BASE_TYPES, JOINT_TYPES, KINDS, cosserat_segment
from locodyn.model.model import Model

#: the kinds a body below the base may have (the others attach the base to the world)
JOINT_KINDS = tuple(k.name for k in KINDS.values() if not k.base)

#: Round-off. Deviations of an inertia up to INERTIA_TOL times its largest principal moment (a
#: negative moment, a triangle inequality I1 + I2 ≥ I3 missed, an asymmetry up to INERTIA_TOL times
#: its largest entry) are float64 rounding: accepted as they are, silently, whatever ``strict``.
INERTIA_TOL = 1e-9
#: A hair from positive semi-definite. A negative principal moment down to −NEGATIVE_MOMENT_TOL
#: times the largest is the rounding of printed digits (a CAD export with 3 or 4 significant
#: digits perturbs the moments by about 1e-4 of the largest): ``strict=False`` clips it to zero,
#: with a warning. A more negative one is a really broken tensor (a sign error, a wrong entry):
#: ModelError whatever ``strict``.
NEGATIVE_MOMENT_TOL = 1e-3
#: Singular. An inertia along a joint's motion at most SINGULAR_TOL times its scale (the whole
#: model's inertia along that motion; for a leaf body, its own m |c|² + tr I_c) is zero: forward
#: dynamics divides by it (locodyn.algorithms.singular).
SINGULAR_TOL = 1e-12


def _moments(x) -> str:
    return "[" + ", ".join(f"{float(v):.6g}" for v in x) + "]"


def repair_inertial(mass, inertia, where: str, strict: bool):
    """Check a mass (kg) and a rotational inertia (3, 3) about the CoM (kg m²); repair what is
    repairable. Returns (inertia (3, 3), notes): the inertia to use and one sentence per repair
    ("problem found, with numbers; what was done"); no repair returns the input unchanged and no
    notes.

    Always a ModelError naming ``where`` (really broken): a mass negative or not finite; an
    inertia not a finite 3×3 matrix, not symmetric (beyond INERTIA_TOL), or with a principal
    moment below −NEGATIVE_MOMENT_TOL times the largest. ModelError only with ``strict=True``, a
    repair with ``strict=False`` (the principal axes are kept; like MuJoCo's ``balanceinertia``,
    which sets the three moments to their mean instead):

    * a negative principal moment within NEGATIVE_MOMENT_TOL: clipped to 0;
    * principal moments I1 ≤ I2 ≤ I3 with I1 + I2 < I3 (beyond INERTIA_TOL): the smallest is
      raised to I3 − I2, the least change that meets the triangle inequality (a flat body);
    * a massless body (0 kg) with a non-zero inertia: kept as a pure rotational inertia (spatial
      inertia [[0, 0], [0, I]]), as Pinocchio and MuJoCo keep it (often a rotor's inertia, or a
      small one that keeps a simulator's solver regular).
    """
    if not np.isfinite(mass) or mass < 0.0:
        raise ModelError(f"{where}: mass must be a finite number ≥ 0 kg, found {mass!r}")
    inertia = np.asarray(inertia, dtype=np.float64)
    if inertia.shape != (3, 3) or not np.all(np.isfinite(inertia)):
        raise ModelError(f"{where}: inertia must be a finite 3×3 matrix, found {inertia.tolist()}")
    if not np.allclose(inertia, inertia.T, rtol=0.0, atol=INERTIA_TOL * float(np.abs(inertia).max())):
        raise ModelError(f"{where}: inertia must be symmetric, found {inertia.tolist()}")
    moments, axes = np.linalg.eigh(0.5 * (inertia + inertia.T))
    scale = float(np.abs(moments).max())
    hint = " (strict=True; strict=False repairs it)"
    if moments[0] < -NEGATIVE_MOMENT_TOL * scale:
        raise ModelError(
            f"{where}: inertia must be positive (semi-)definite, found principal moments {moments.tolist()} kg m² "
            f"(a negative moment beyond {NEGATIVE_MOMENT_TOL:g} of the largest is no rounding to repair)")
    notes = []
    fixed = moments.copy()
    if moments[0] < -INERTIA_TOL * scale:
        if strict:
            raise ModelError(f"{where}: inertia must be positive (semi-)definite, found principal moments "
                             f"{moments.tolist()} kg m²{hint}")
        fixed = np.maximum(fixed, 0.0)
        notes.append(f"principal moments {_moments(moments)} kg m² are not positive semi-definite (the smallest is "
                     f"{-moments[0] / scale:.2g} of the largest below 0, within the repair tolerance "
                     f"{NEGATIVE_MOMENT_TOL:g}): clipped the negative moment to 0")
    gap = fixed[2] - fixed[0] - fixed[1]
    if gap > INERTIA_TOL * scale:
        if strict:
            raise ModelError(f"{where}: principal moments {moments.tolist()} violate the triangle inequality "
                             f"I1 + I2 ≥ I3{hint}")
        raised = fixed[2] - fixed[1]
        notes.append(f"principal moments {_moments(fixed)} kg m² violate the triangle inequality I1 + I2 ≥ I3 by "
                     f"{gap:.3g} kg m² ({gap / fixed[2]:.2g} of I3): raised the smallest from {fixed[0]:.6g} to "
                     f"{raised:.6g} kg m² (principal axes kept)")
        fixed[0] = raised
    if mass == 0.0 and scale > 0.0:
        if strict:
            raise ModelError(f"{where}: a massless body must have zero inertia, found {inertia.tolist()}{hint}")
        notes.append(f"massless (0 kg) but with an inertia, principal moments {_moments(fixed)} kg m²: kept as a "
                     f"pure rotational inertia (as Pinocchio and MuJoCo keep it)")
    if np.any(fixed != moments):
        inertia = (axes * fixed) @ axes.T
        inertia = 0.5 * (inertia + inertia.T)
    return inertia, notes


def check_inertial(mass, inertia, where: str):
    """Validate a mass (kg) and a rotational inertia (3, 3) about the CoM (kg m²), strictly.

    Raises ModelError naming ``where`` when the mass is negative or not finite, or the inertia
    is not symmetric positive semi-definite or violates the triangle inequality of its principal
    moments (I1 + I2 ≥ I3), or a massless body has an inertia, beyond round-off (INERTIA_TOL);
    returns the inertia. :func:`repair_inertial` is the version that repairs.
    """
    return repair_inertial(mass, inertia, where, strict=True)[0]


def singular_subtrees(parents, joint_types, axes, masses, coms, inertias, base: str) -> list:
    """[(body index, sentence)]: the moving joints that make forward dynamics singular at every
    configuration — the bodies the joint moves (its child and all below) have zero mass and zero
    inertia, or zero mass behind a prismatic joint (a translation moves mass only), or the joint
    is revolute and moves one leaf body without inertia about the axis (a point mass on the
    axis: aᵀ I_o a ≤ SINGULAR_TOL (m |c|² + tr I_c)); body 0 for a free or planar base when the
    whole model is massless."""
    nb = len(parents)
    sub_mass = np.array(masses, dtype=np.float64)
    sub_inertia = np.array([float(np.abs(I).max()) for I in inertias])
    leaf = np.ones(nb, dtype=bool)
    for i in range(nb - 1, 0, -1):
        sub_mass[parents[i]] += sub_mass[i]
        sub_inertia[parents[i]] += sub_inertia[i]
        leaf[parents[i]] = False
    found = []
    prismatic, revolute = JOINT_TYPES["prismatic"][0], JOINT_TYPES["revolute"][0]
    for i in range(nb):
        if i == 0 and base == "fixed":
            continue
        if sub_mass[i] == 0.0 and (sub_inertia[i] == 0.0 or joint_types[i] == prismatic or i == 0):
            what = "no mass and no inertia" if sub_inertia[i] == 0.0 else "no mass (a translation moves mass only)"
            found.append((i, what))
        elif i > 0 and leaf[i] and joint_types[i] == revolute:
            a, c, m, I_c = axes[i], coms[i], masses[i], inertias[i]
            # inertia about the axis through the body origin: aᵀ I_c a + m |a × c|²
            about_axis = float(a @ I_c @ a) + m * float(np.sum(np.cross(a, c) ** 2))
            if about_axis <= SINGULAR_TOL * (m * float(c @ c) + float(np.trace(I_c))):
                found.append((i, f"no inertia about the joint axis ({about_axis:.3g} kg m²: a point mass on the axis?)"))
    return found


def _vector(value, n: int, field: str, where: str) -> np.ndarray:
    """``value`` as a finite float64 array of shape (n,), or a ModelError naming ``field``."""
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        arr = None
    if arr is None or arr.shape != (n,) or not np.all(np.isfinite(arr)):
        raise ModelError(f"{where}: {field} must be {n} finite numbers, found {value!r}")
    return arr


def _mass(mass, where: str) -> float:
    try:
        return float(mass)
    except (TypeError, ValueError):
        raise ModelError(f"{where}: mass must be a finite number ≥ 0 kg, found {mass!r}") from None


def _limits(limits, where: str) -> tuple:
    lo, hi = _vector(limits, 2, "limits (lower, upper)", where)
    if lo > hi:
        raise ModelError(f"{where}: limits must satisfy lower ≤ upper, found {tuple(limits)!r}")
    return float(lo), float(hi)


def _rotation(rotation, rpy, where):
    if rotation is not None:
        try:
            R = np.asarray(rotation, dtype=np.float64)
        except (TypeError, ValueError):
            R = np.zeros(0)
        if R.shape != (3, 3) or not np.all(np.isfinite(R)) or not np.allclose(R.T @ R, np.eye(3), atol=1e-9) \
                or np.linalg.det(R) < 0:
            raise ModelError(f"{where}: rotation must be a 3×3 rotation matrix, found {rotation!r}")
        return R
    return so3.rpy_to_matrix(*(float(x) for x in _vector(rpy, 3, "rpy", where)))


class ModelBuilder:
    """Assemble a tree of bodies; :meth:`build` returns the immutable Model.

    >>> b = ModelBuilder("pendulum", base="fixed")
    >>> b.add_base("support", mass=0.0)
    >>> b.add_body("link", parent="support", joint="revolute", axis=(0, 1, 0),
    ...            mass=1.0, com=(0, 0, -0.5), inertia=np.eye(3) * 1e-3)
    >>> model = b.build()

    Bodies must be added parents first. Lengths in m, masses in kg, inertias in kg m² about
    the body's CoM in its body frame; placements place the joint frame in the parent frame.

    ``strict`` (default False, as :func:`locodyn.load_urdf`): an inertia that is off by more
    than round-off but repairable (a negative principal moment within NEGATIVE_MOMENT_TOL, a
    triangle inequality missed, a massless body with an inertia) is repaired by
    :func:`repair_inertial` with one :class:`locodyn.ModelWarning` per body; ``strict=True``
    raises ModelError instead. What is really broken (a negative or non-finite mass, a
    non-symmetric inertia, a clearly negative moment) is a ModelError either way. :meth:`build`
    warns, whatever ``strict``, about a moving joint whose subtree has no inertia (forward
    dynamics is singular there at every configuration; inverse dynamics, and locomotion with
    that joint imposed, still work).
    """

    def __init__(self, name: str, base: str = "free", gravity=(0.0, 0.0, -9.81), strict: bool = False):
        if base not in BASE_TYPES:
            raise ModelError(f"model {name!r}: base must be one of {sorted(BASE_TYPES)}, found {base!r}")
        self.name = name
        self.base = base
        self.strict = bool(strict)
        # the URDF reader reports its links' repairs itself, naming the link (and the file)
        self._report_repairs = True
        self._geometries: list = []
        self.gravity = np.asarray(gravity, dtype=np.float64)
        if self.gravity.shape != (3,) or not np.all(np.isfinite(self.gravity)):
            raise ModelError(f"model {name!r}: gravity must be 3 finite numbers, found {gravity!r}")
        self._bodies: list[dict] = []
        self._frames: list[tuple] = []

    def _index(self, body: str, where: str) -> int:
        for i, b in enumerate(self._bodies):
            if b["name"] == body:
                return i
        raise ModelError(f"{where}: unknown body {body!r} (bodies so far: {[b['name'] for b in self._bodies]})")

    def add_base(self, name: str, *, mass: float, com=(0.0, 0.0, 0.0), inertia=None) -> None:
        """Add the base (reference) body, attached to the world by the model's base joint."""
        if self._bodies:
            raise ModelError(f"model {self.name!r}: the base must be the first body")
        self._add(name, -1, JOINT_TYPES[BASE_TYPES[self.base]][0], None, np.zeros(3), np.eye(3),
                  np.zeros(3), mass, com, inertia, f"body {name!r}", (0.0, 0.0))

    def add_body(
        self,
        name: str,
        *,
        parent: str,
        joint: str = "revolute",
        joint_name: str | None = None,
        axis=(0.0, 0.0, 1.0),
        xyz=(0.0, 0.0, 0.0),
        rpy=(0.0, 0.0, 0.0),
        rotation=None,
        mass: float,
        com=(0.0, 0.0, 0.0),
        inertia=None,
        limits=(-np.pi, np.pi),
        length=None,
        strains=None,
        reference_strain=cosserat_segment.STRAIGHT,
    ) -> None:
        """Add a body attached to ``parent`` by a ``"revolute"``, ``"prismatic"``,
        ``"spherical"`` joint (a ball joint: a unit quaternion (w, x, y, z), rates the body-frame
        angular velocity; :mod:`locodyn.model.joints.spherical`) or ``"cosserat_segment"``.

        A ``"cosserat_segment"`` (:mod:`locodyn.model.joints.cosserat_segment`) is a rod segment
        of reference ``length`` ℓ > 0 (m) and constant strain ξ = ξ₀ + B q: the body frame is the
        segment's tip, exp(ℓ ξ^) from the joint frame (its start). ``strains`` names the k
        components q controls, among ``"stretch"``, ``"shear_y"``, ``"shear_z"``, ``"torsion"``,
        ``"bend_y"``, ``"bend_z"`` (e.g. ``("bend_y", "bend_z")``), or is a (6, k) matrix B of full
        column rank; ``reference_strain`` ξ₀ (6,) defaults to (1, 0, 0, 0, 0, 0), straight along
        the body x axis. ``axis`` is unused; ``limits`` bound each strain coordinate of
        :meth:`Model.random_configuration`. It has no URDF or MJCF element.

        ``axis`` (3,) is the joint axis in the joint (= body) frame (unused by a spherical
        joint); ``xyz`` (m) and ``rpy`` (rad, URDF convention) or ``rotation`` (3, 3) place the
        joint frame in the parent frame; ``limits`` (rad or m) bound
        :meth:`Model.random_configuration` (a spherical joint draws a uniform rotation).
        """
        where = f"body {name!r}"
        if not self._bodies:
            raise ModelError(f"{where}: add the base first (add_base)")
        if joint not in JOINT_KINDS:
            raise ModelError(f"{where}: joint must be one of {list(JOINT_KINDS)}, found {joint!r}")
        if joint == cosserat_segment.KIND.name:
            axis = (1.0, 0.0, 0.0)  # unused by a segment
        try:
            axis = np.asarray(axis, dtype=np.float64)
        except (TypeError, ValueError):
            raise ModelError(f"{where}: joint axis must be a non-zero 3-vector, found {axis!r}") from None
        norm = np.linalg.norm(axis) if axis.shape == (3,) else 0.0
        if axis.shape != (3,) or not np.isfinite(norm) or norm < 1e-12:
            raise ModelError(f"{where}: joint axis must be a non-zero 3-vector, found {axis.tolist()}")
        parent_index = self._index(parent, where)
        placement_R = _rotation(rotation, rpy, where)
        segment = None
        if joint == cosserat_segment.KIND.name:
            segment = _segment(length, strains, reference_strain, where)
            axis, norm = np.zeros(3), 1.0
        elif length is not None or strains is not None:
            raise ModelError(f"{where}: length and strains belong to a cosserat_segment joint, found them for a "
                             f"{joint} joint")
        self._add(name, parent_index, JOINT_TYPES[joint][0], joint_name or name, axis / norm, placement_R,
                  _vector(xyz, 3, "xyz", where), mass, com, inertia, where, _limits(limits, where))
        self._bodies[-1]["segment"] = segment

    def _add(self, name, parent, jtype, joint_name, axis, R, p, mass, com, inertia, where, limits):
        if any(b["name"] == name for b in self._bodies):
            raise ModelError(f"{where}: a body of that name already exists")
        inertia = np.zeros((3, 3)) if inertia is None else inertia
        try:
            inertia = np.asarray(inertia, dtype=np.float64)
        except (TypeError, ValueError):
            raise ModelError(f"{where}: inertia must be a finite 3×3 matrix, found {inertia!r}") from None
        inertia, notes = repair_inertial(_mass(mass, where), inertia, where, self.strict)
        if notes and self._report_repairs:
            # stacklevel 3: the user's add_base / add_body call
            warnings.warn(f"model {self.name!r}: {where}: " + "; ".join(notes), ModelWarning, stacklevel=3)
        com = _vector(com, 3, "com", where)
        self._bodies.append(dict(name=name, parent=parent, jtype=jtype, joint_name=joint_name, axis=axis,
                                 R=R, p=p, mass=float(mass), com=com, inertia=inertia, limits=limits))

    def add_frame(self, name: str, *, body: str, xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0), rotation=None) -> None:
        """Attach a named frame (a point of interest: wheel centre, contact point, tool tip) to
        ``body``, placed by ``xyz`` (m) and ``rpy`` (rad) or ``rotation`` in the body frame."""
        where = f"frame {name!r}"
        self._frames.append((name, self._index(body, where), _rotation(rotation, rpy, where),
                             _vector(xyz, 3, "xyz", where)))

    def add_geometry(self, body: str, kind: str, *, role: str = "collision", name: str | None = None,
                     radius=None, length=None, size=None, mesh=None, mesh_scale=None,
                     xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0), rotation=None) -> None:
        """Attach a shape to ``body`` (:mod:`locodyn.model.geometry`): ``kind`` one of
        ``"sphere"`` (radius), ``"box"`` (size: 3 edges), ``"cylinder"`` and ``"capsule"``
        (radius, length along the shape's z axis), ``"disc"`` (radius; in the shape's x–y plane)
        or ``"mesh"`` (mesh: file, relative to the current folder; mesh_scale: 3 non-zero
        factors); all in m, > 0. ``xyz`` (m) and ``rpy`` (rad) or
        ``rotation`` (3, 3) place the shape's frame G in the body frame (its centre at xyz);
        ``role`` is ``"collision"`` or ``"visual"``. ModelError for a bad size, kind or role."""
        where = f"geometry {name!r} on body {body!r}" if name else f"geometry of body {body!r}"
        index = self._index(body, where)
        count = sum(1 for g in self._geometries if g.body == index and g.role == role)
        self._geometries.append(make_geometry(
            kind, role, index, body, name or f"{body}_{role}_{count}", _rotation(rotation, rpy, where),
            _vector(xyz, 3, "xyz", where), where, radius=radius, length=length, size=size, mesh=mesh,
            mesh_scale=mesh_scale))

    def build(self) -> Model:
        """The immutable Model. Warns (:class:`locodyn.ModelWarning`) about each moving joint whose
        subtree has no inertia (:func:`singular_subtrees`)."""
        model, notes = self._build()
        for note in notes:
            warnings.warn(f"model {self.name!r}: {note}", ModelWarning, stacklevel=2)
        return model

    def _build(self):
        """(Model, the sentences of the warnings :meth:`build` gives)."""
        if not self._bodies:
            raise ModelError(f"model {self.name!r}: no body")
        bodies = self._bodies
        frames = [(b["name"], i, np.eye(3), np.zeros(3)) for i, b in enumerate(bodies)] + self._frames
        names = [f[0] for f in frames]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ModelError(f"model {self.name!r}: frame names must be unique, repeated: {dup}")
        joint_names = [b["joint_name"] for b in bodies[1:]]
        dup = sorted({n for n in joint_names if joint_names.count(n) > 1})
        if dup:
            raise ModelError(f"model {self.name!r}: joint names must be unique, repeated: {dup}")
        # one limit per joint coordinate (a spherical joint's four are not used by its random law)
        lower, upper = [], []
        for b in bodies[1:]:
            nq = b["segment"][2].shape[1] if b.get("segment") is not None else KINDS[b["jtype"]].nq
            lower += [b["limits"][0]] * nq
            upper += [b["limits"][1]] * nq
        model = Model(
            name=self.name,
            base=self.base,
            body_names=tuple(b["name"] for b in bodies),
            joint_names=tuple(joint_names),
            parents=_ro(np.array([b["parent"] for b in bodies], dtype=np.int64)),
            joint_types=_ro(np.array([b["jtype"] for b in bodies], dtype=np.int64)),
            axes=_ro(np.array([b["axis"] if b["axis"] is not None else np.zeros(3) for b in bodies])),
            placement_rotations=_ro(np.array([b["R"] for b in bodies])),
            placement_translations=_ro(np.array([b["p"] for b in bodies])),
            masses=_ro(np.array([b["mass"] for b in bodies])),
            coms=_ro(np.array([b["com"] for b in bodies])),
            inertias=_ro(np.array([b["inertia"] for b in bodies])),
            q_lower=_ro(np.array(lower, dtype=np.float64)),
            q_upper=_ro(np.array(upper, dtype=np.float64)),
            frame_names=tuple(names),
            frame_bodies=_ro(np.array([f[1] for f in frames], dtype=np.int64)),
            frame_rotations=_ro(np.array([f[2] for f in frames])),
            frame_translations=_ro(np.array([f[3] for f in frames])),
            gravity=_ro(self.gravity.copy()),
            geometries=tuple(self._geometries),
            segments=tuple(cosserat_segment.Segment(i, *b["segment"]) for i, b in enumerate(bodies)
                           if b.get("segment") is not None),
        )
        notes = []
        for i, what in singular_subtrees(model.parents, model.joint_types, model.axes, model.masses, model.coms,
                                         model.inertias, self.base):
            carried = [model.body_names[k] for k in range(i, model.nbodies) if _in_subtree(model.parents, k, i)]
            joint = f"the {self.base} base" if i == 0 else f"joint {model.joint_names[i - 1]!r}"
            notes.append(f"{joint} moves bodies {carried} with {what}: forward dynamics (aba, simulate, "
                         f"locomotion_dynamics with the joint passive) is singular at every configuration; give "
                         f"them a mass and inertia, make the joint fixed, or impose its motion")
        return model, notes


def _segment(length, strains, reference_strain, where) -> tuple:
    """(ℓ, ξ₀ (6,), B (6, k)) of a cosserat_segment body, checked; ModelError naming ``where``
    and the argument otherwise."""
    try:
        ell = float(length)
    except (TypeError, ValueError):
        raise ModelError(f"{where}: length must be a positive number of m for a cosserat_segment joint, found "
                         f"{length!r}") from None
    if not np.isfinite(ell) or ell <= 0.0:
        raise ModelError(f"{where}: length must be a positive number of m for a cosserat_segment joint, found {ell!r}")
    if strains is None:
        raise ModelError(f"{where}: a cosserat_segment joint needs strains: names among "
                         f"{list(cosserat_segment.STRAIN_NAMES)} or a (6, k) matrix")
    B = cosserat_segment.basis_matrix(strains, where)
    xi0 = _vector(reference_strain, 6, "reference_strain (stretch, shear_y, shear_z, torsion, bend_y, bend_z)", where)
    return ell, xi0, B


def _ro(a):
    a.setflags(write=False)
    return a


def _in_subtree(parents, k: int, i: int) -> bool:
    """Body k is body i or below it."""
    while k > i:
        k = int(parents[k])
    return k == i


__all__ = ["INERTIA_TOL", "NEGATIVE_MOMENT_TOL", "SINGULAR_TOL", "ModelBuilder", "check_inertial", "repair_inertial",
           "singular_subtrees"]
