"""Build a :class:`~locodyn.model.model.Model` body by body, in Python."""

from __future__ import annotations

import numpy as np

from locodyn.errors import ModelError
from locodyn.lie import so3
from locodyn.model.joints import BASE_TYPES, JOINT_TYPES
from locodyn.model.model import Model

#: Relative tolerance of the inertia checks (positive definiteness, triangle inequality).
INERTIA_TOL = 1e-9


def check_inertial(mass, inertia, where: str):
    """Validate a mass (kg) and a rotational inertia (3, 3) about the CoM (kg m²).

    Raises ModelError naming ``where`` when the mass is negative or not finite, or the inertia
    is not symmetric positive semi-definite or violates the triangle inequality of its principal
    moments (I1 + I2 ≥ I3).
    """
    if not np.isfinite(mass) or mass < 0.0:
        raise ModelError(f"{where}: mass must be a finite number ≥ 0 kg, found {mass!r}")
    inertia = np.asarray(inertia, dtype=np.float64)
    if inertia.shape != (3, 3) or not np.all(np.isfinite(inertia)):
        raise ModelError(f"{where}: inertia must be a finite 3×3 matrix, found {inertia.tolist()}")
    scale = max(1.0, float(np.abs(inertia).max()))
    if not np.allclose(inertia, inertia.T, atol=INERTIA_TOL * scale):
        raise ModelError(f"{where}: inertia must be symmetric, found {inertia.tolist()}")
    moments = np.linalg.eigvalsh(inertia)
    if moments[0] < -INERTIA_TOL * scale:
        raise ModelError(
            f"{where}: inertia must be positive (semi-)definite, found principal moments {moments.tolist()}"
        )
    if moments[0] + moments[1] < moments[2] - INERTIA_TOL * scale:
        raise ModelError(
            f"{where}: principal moments {moments.tolist()} violate the triangle inequality I1 + I2 ≥ I3"
        )
    if mass == 0.0 and np.abs(inertia).max() > 0.0:
        raise ModelError(f"{where}: a massless body must have zero inertia, found {inertia.tolist()}")
    return inertia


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
    """

    def __init__(self, name: str, base: str = "free", gravity=(0.0, 0.0, -9.81)):
        if base not in BASE_TYPES:
            raise ModelError(f"model {name!r}: base must be one of {sorted(BASE_TYPES)}, found {base!r}")
        self.name = name
        self.base = base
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
    ) -> None:
        """Add a body attached to ``parent`` by a ``"revolute"`` or ``"prismatic"`` joint.

        ``axis`` (3,) is the joint axis in the joint (= body) frame; ``xyz`` (m) and ``rpy``
        (rad, URDF convention) or ``rotation`` (3, 3) place the joint frame in the parent frame;
        ``limits`` (rad or m) bound :meth:`Model.random_configuration`.
        """
        where = f"body {name!r}"
        if not self._bodies:
            raise ModelError(f"{where}: add the base first (add_base)")
        if joint not in ("revolute", "prismatic"):
            raise ModelError(f"{where}: joint must be 'revolute' or 'prismatic', found {joint!r}")
        try:
            axis = np.asarray(axis, dtype=np.float64)
        except (TypeError, ValueError):
            raise ModelError(f"{where}: joint axis must be a non-zero 3-vector, found {axis!r}") from None
        norm = np.linalg.norm(axis) if axis.shape == (3,) else 0.0
        if axis.shape != (3,) or not np.isfinite(norm) or norm < 1e-12:
            raise ModelError(f"{where}: joint axis must be a non-zero 3-vector, found {axis.tolist()}")
        parent_index = self._index(parent, where)
        placement_R = _rotation(rotation, rpy, where)
        self._add(name, parent_index, JOINT_TYPES[joint][0], joint_name or name, axis / norm, placement_R,
                  _vector(xyz, 3, "xyz", where), mass, com, inertia, where, _limits(limits, where))

    def _add(self, name, parent, jtype, joint_name, axis, R, p, mass, com, inertia, where, limits):
        if any(b["name"] == name for b in self._bodies):
            raise ModelError(f"{where}: a body of that name already exists")
        inertia = np.zeros((3, 3)) if inertia is None else inertia
        try:
            inertia = np.asarray(inertia, dtype=np.float64)
        except (TypeError, ValueError):
            raise ModelError(f"{where}: inertia must be a finite 3×3 matrix, found {inertia!r}") from None
        inertia = check_inertial(_mass(mass, where), inertia, where)
        com = _vector(com, 3, "com", where)
        self._bodies.append(dict(name=name, parent=parent, jtype=jtype, joint_name=joint_name, axis=axis,
                                 R=R, p=p, mass=float(mass), com=com, inertia=inertia, limits=limits))

    def add_frame(self, name: str, *, body: str, xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0), rotation=None) -> None:
        """Attach a named frame (a point of interest: wheel centre, contact point, tool tip) to
        ``body``, placed by ``xyz`` (m) and ``rpy`` (rad) or ``rotation`` in the body frame."""
        where = f"frame {name!r}"
        self._frames.append((name, self._index(body, where), _rotation(rotation, rpy, where),
                             _vector(xyz, 3, "xyz", where)))

    def build(self) -> Model:
        """The immutable Model."""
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
        lower, upper = [], []
        for b in bodies[1:]:
            lower.append(b["limits"][0])
            upper.append(b["limits"][1])
        return Model(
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
        )


def _ro(a):
    a.setflags(write=False)
    return a


__all__ = ["ModelBuilder", "check_inertial"]
