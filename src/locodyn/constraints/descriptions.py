"""Ideal kinematic constraints: what each one says, checked when it is made and when it meets a model.

A constraint is a frozen description (names and body-frame geometry); it becomes rows of the
velocity form J_c(q) v = 0 when :func:`locodyn.constraint_jacobian` binds it to a model
(:func:`bind`: names resolved to indices, errors naming the constraint and its argument).

Frames and units: a ``point`` is in the named body's frame (m); an ``axle``, ``direction`` or
``align`` axis is a direction in that body frame (normalised here); ``directions`` of an
:class:`Anchor` are world directions. Rows of each constraint (ν_B = (v, ω) the body twist in
its own frame, u = v + ω × s the body-frame velocity of the point s, W_R_B the body rotation):

* :class:`Wheel` — 1 row: e · u = 0, e the unit axle (no lateral slip of a knife edge / wheel);
  with ``rolling``, 2 rows: the in-plane velocity of the wheel's contact point is zero.
* :class:`Ring` — 2 rows: e₁ · u = 0, e₂ · u = 0, (e₁, e₂) an orthonormal basis of the plane
  normal to the body direction d (the body point slides along d through a ring fixed in the world).
* :class:`Anchor` — k rows: Dᵀ W_R_B u = 0, D (3, k) the unit world directions (identity: the point
  is fixed in the world).
* :class:`Loop` — 3 rows: W_R_A u_A − W_R_B u_B = 0 (the two points move together), and with
  ``align`` 2 more: e_k · (ω_A − ω_B) = 0 in world axes, e_k ⊥ the axis (a revolute cut joint).
* :class:`Coupling` — 1 row: q̇_joint − ratio · q̇_master = 0 (a URDF ``<mimic>``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from locodyn.errors import ModelError, UnknownNameError
from locodyn.model.joints import KINDS

#: a direction (axle, ring direction, align axis, anchor direction) shorter than this is refused
MIN_DIRECTION_NORM = 1e-12
#: anchor directions must be independent: smallest singular value ≥ this × largest
DIRECTION_RANK_TOL = 1e-9


def _vector(value, name: str, where: str) -> tuple:
    """A finite 3-vector as a tuple of floats, or a ModelError naming the argument."""
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ModelError(f"{where}: {name} must be 3 numbers, found {value!r}") from None
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ModelError(f"{where}: {name} must be 3 finite numbers, found {np.asarray(value).tolist()!r} "
                         f"(shape {a.shape})")
    return tuple(float(x) for x in a)


def _direction(value, name: str, where: str) -> tuple:
    """A unit 3-vector (normalised), or a ModelError naming the argument when it is zero."""
    a = np.array(_vector(value, name, where))
    n = float(np.linalg.norm(a))
    if n < MIN_DIRECTION_NORM:
        raise ModelError(f"{where}: {name} must be a non-zero direction, found {list(a)}")
    return tuple(float(x) for x in a / n)


def _name(value, name: str, where: str) -> str:
    if not isinstance(value, str) or not value:
        raise ModelError(f"{where}: {name} must be a body or joint name (a non-empty string), found {value!r}")
    return value


def normal_basis(d) -> np.ndarray:
    """(e₁, e₂) (2, 3): an orthonormal basis of the plane normal to the unit d, with e₁ × e₂ = d.

    e₁ is d × x̂ (or d × ŷ when d is nearly along x̂), normalised; e₂ = d × e₁.
    """
    d = np.asarray(d, dtype=np.float64)
    helper = np.array([1.0, 0.0, 0.0]) if abs(d[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = np.cross(d, helper)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(d, e1)
    return np.array([e1, e2])


@dataclass(frozen=True)
class Wheel:
    """A knife edge or a wheel without lateral slip: the body point has no velocity along the
    unit body-frame axle, e · (v + ω × s) = 0 (1 row, body frame, m/s).

    With ``rolling``, a wheel of radius ρ that rolls without slipping on the ground plane of
    world normal n: ``body`` is then the wheel itself, spinning about ``axle`` on the joint
    ``rolling`` (the body's own joint), and ``point`` its centre. The wheel touches the plane at
    C = centre − ρ t, t the unit direction of n − (n · e) e in the wheel's plane (e = W_R_B axle);
    the wheel's material point at C has no velocity in the ground plane: 2 rows, world axes, m/s,

        ℓ · v_C = 0 (lateral, ℓ = n × f),   f · v_C = 0 (rolling, f = e × n / |e × n|),

    v_C = v_centre + ω × (C − centre). (The normal row n · v_C = 0, the wheel's height, is not
    included: on a planar model it holds by construction.) Refused at a configuration where the
    axle is normal to the plane (the wheel lies flat).

    Args:
        body: the body's name.
        point: s (3,), the contact point (or wheel centre) in the body frame (m).
        axle: e (3,), the axle direction in the body frame (normalised here).
        rolling: None, or the name of the wheel's spin joint (revolute, the body's own joint,
            its axis along ``axle``).
        radius: ρ > 0 (m), with ``rolling`` only.
        normal: n (3,), the ground plane's world normal (normalised here), with ``rolling``.
    """

    body: str
    point: tuple = (0.0, 0.0, 0.0)
    axle: tuple = (0.0, 1.0, 0.0)
    rolling: str | None = None
    radius: float | None = None
    normal: tuple = (0.0, 0.0, 1.0)

    def __post_init__(self):
        where = f"Wheel(body={self.body!r})"
        object.__setattr__(self, "body", _name(self.body, "body", where))
        object.__setattr__(self, "point", _vector(self.point, "point", where))
        object.__setattr__(self, "axle", _direction(self.axle, "axle", where))
        object.__setattr__(self, "normal", _direction(self.normal, "normal", where))
        if self.rolling is None:
            if self.radius is not None:
                raise ModelError(f"{where}: radius is only read with rolling=joint_name, found radius={self.radius!r} "
                                 "and rolling=None")
            return
        object.__setattr__(self, "rolling", _name(self.rolling, "rolling", where))
        r = self.radius
        if isinstance(r, bool) or not isinstance(r, (int, float, np.integer, np.floating)) or not r > 0.0 \
                or not np.isfinite(r):
            raise ModelError(f"{where}: rolling={self.rolling!r} needs radius > 0 (m), found {r!r}")
        object.__setattr__(self, "radius", float(r))


@dataclass(frozen=True)
class Ring:
    """An annular support: the body slides through a ring fixed in the world.

    The ring sits where the body point s is now; the body may slide along its body-frame
    direction d through it and turn freely in it, but the point has no velocity across d:
    (1 − d dᵀ) (v + ω × s) = 0, written as the 2 rows e₁ · u = 0, e₂ · u = 0 with (e₁, e₂, d)
    a right-handed orthonormal body frame (:func:`normal_basis`). This is a velocity-level
    (instantaneous) constraint like the knife edge: the material point at the ring changes as
    the body slides, so it has no position residual. On a planar model the row across the plane
    is identically zero (a dependent row, handled as such).

    Args:
        body: the body's name.
        point: s (3,), the body point in the ring (body frame, m).
        direction: d (3,), the body direction that slides through the ring (normalised here).
    """

    body: str
    point: tuple = (0.0, 0.0, 0.0)
    direction: tuple = (1.0, 0.0, 0.0)

    def __post_init__(self):
        where = f"Ring(body={self.body!r})"
        object.__setattr__(self, "body", _name(self.body, "body", where))
        object.__setattr__(self, "point", _vector(self.point, "point", where))
        object.__setattr__(self, "direction", _direction(self.direction, "direction", where))


@dataclass(frozen=True)
class Anchor:
    """A point fixed in the world: its velocity is zero (3 rows, world axes, m/s), or only its
    components along the given world directions (k rows).

    Args:
        body: the body's name.
        point: s (3,), the anchored point in the body frame (m).
        directions: None (all three world axes) or (k, 3), 1 ≤ k ≤ 3, independent world
            directions (each normalised here).
        world: None, or the world position (3,) (m) the point is anchored at: then
            :func:`locodyn.constraint_residual` reports the position error Dᵀ (p − world).
    """

    body: str
    point: tuple = (0.0, 0.0, 0.0)
    directions: tuple | None = None
    world: tuple | None = None

    def __post_init__(self):
        where = f"Anchor(body={self.body!r})"
        object.__setattr__(self, "body", _name(self.body, "body", where))
        object.__setattr__(self, "point", _vector(self.point, "point", where))
        if self.world is not None:
            object.__setattr__(self, "world", _vector(self.world, "world", where))
        if self.directions is None:
            return
        try:
            D = np.asarray(self.directions, dtype=np.float64)
        except (TypeError, ValueError):
            raise ModelError(f"{where}: directions must be (k, 3) numbers, found {self.directions!r}") from None
        if D.ndim == 1:
            D = D[None, :]
        if D.ndim != 2 or D.shape[1] != 3 or not 1 <= D.shape[0] <= 3:
            raise ModelError(f"{where}: directions must have shape (k, 3) with 1 ≤ k ≤ 3, found {D.shape}")
        rows = tuple(_direction(d, f"directions[{k}]", where) for k, d in enumerate(D))
        s = np.linalg.svd(np.array(rows), compute_uv=False)
        if s[-1] < DIRECTION_RANK_TOL * s[0]:
            raise ModelError(f"{where}: directions must be independent, found singular values {s.tolist()}")
        object.__setattr__(self, "directions", rows)


@dataclass(frozen=True)
class Loop:
    """A cut joint closing a kinematic loop: point a of body_a and point b of body_b coincide
    (3 rows, world axes, m/s); with ``align``, the body_a axis ``align`` and the same axis of
    body_b (each in its own frame) stay aligned: the relative angular velocity has no component
    across that axis (2 more rows, world axes, rad/s) — a revolute cut joint.

    Args:
        body_a: the first body's name (either body may be the base).
        point_a: the point (3,) in body_a's frame (m).
        body_b: the second body's name.
        point_b: the point (3,) in body_b's frame (m).
        align: None, or the axis (3,) in both body frames (normalised here).
    """

    body_a: str
    point_a: tuple
    body_b: str
    point_b: tuple
    align: tuple | None = None

    def __post_init__(self):
        where = f"Loop(body_a={self.body_a!r}, body_b={self.body_b!r})"
        object.__setattr__(self, "body_a", _name(self.body_a, "body_a", where))
        object.__setattr__(self, "body_b", _name(self.body_b, "body_b", where))
        object.__setattr__(self, "point_a", _vector(self.point_a, "point_a", where))
        object.__setattr__(self, "point_b", _vector(self.point_b, "point_b", where))
        if self.body_a == self.body_b:
            raise ModelError(f"{where}: body_a and body_b must differ, found {self.body_a!r} twice")
        if self.align is not None:
            object.__setattr__(self, "align", _direction(self.align, "align", where))


@dataclass(frozen=True)
class Coupling:
    """A joint driven by another: q_joint = ratio · q_master + offset (1 row:
    q̇_joint − ratio · q̇_master = 0), what a URDF ``<mimic>`` element says.

    Args:
        joint: the driven one-dof joint's name (revolute or prismatic).
        master: the driving one-dof joint's name, different from ``joint``.
        ratio: the gear ratio (1).
        offset: rad or m.
    """

    joint: str
    master: str
    ratio: float = 1.0
    offset: float = 0.0

    def __post_init__(self):
        where = f"Coupling(joint={self.joint!r})"
        object.__setattr__(self, "joint", _name(self.joint, "joint", where))
        object.__setattr__(self, "master", _name(self.master, "master", where))
        if self.joint == self.master:
            raise ModelError(f"{where}: master must be another joint, found {self.master!r}")
        for key in ("ratio", "offset"):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) \
                    or not np.isfinite(value):
                raise ModelError(f"{where}: {key} must be a finite number, found {value!r}")
            object.__setattr__(self, key, float(value))


CONSTRAINT_TYPES = (Wheel, Ring, Anchor, Loop, Coupling)


@dataclass(frozen=True)
class Bound:
    """One constraint resolved on a model: its kind, body indices, geometry as arrays, its first
    row and row count in J_c."""

    constraint: object
    kind: str
    bodies: tuple
    start: int
    rows: int
    data: dict


def _body(model, name, arg, where) -> int:
    try:
        return model.body_index(name)
    except UnknownNameError:
        raise UnknownNameError(f"{where}: {arg} {name!r} is not a body of model {model.name!r}; "
                               f"bodies: {list(model.body_names)}") from None


def _joint(model, name, arg, where) -> int:
    if name not in model.joint_names:
        raise UnknownNameError(f"{where}: {arg} {name!r} is not a joint of model {model.name!r}; "
                               f"joints: {list(model.joint_names)}")
    # a joint constraint acts on one rate: a one-dof joint (revolute, prismatic), not a ball joint
    i = model.joint_names.index(name) + 1
    if model.arrays["joint_nv"][i] != 1:
        kind = KINDS[int(model.joint_types[i])]
        raise ModelError(f"{where}: {arg} {name!r} is a {kind.name} joint ({kind.nv} rates); a joint "
                         f"constraint takes a one-dof (revolute or prismatic) joint")
    return model.joint_v_index(name)


def as_list(constraints) -> list:
    """A single constraint or a sequence of them as a list; TypeError naming what was found."""
    if isinstance(constraints, CONSTRAINT_TYPES):
        return [constraints]
    try:
        items = list(constraints)
    except TypeError:
        raise TypeError(f"constraints: expected a constraint or a sequence of them ({', '.join(c.__name__ for c in CONSTRAINT_TYPES)}), "
                        f"found {type(constraints).__name__}") from None
    for k, c in enumerate(items):
        if not isinstance(c, CONSTRAINT_TYPES):
            raise TypeError(f"constraints[{k}]: expected one of {[t.__name__ for t in CONSTRAINT_TYPES]}, found "
                            f"{type(c).__name__}")
    return items


def bind(model, constraints) -> tuple:
    """Resolve ``constraints`` on ``model``: a tuple of :class:`Bound`, rows numbered in order.

    Raises UnknownNameError naming the constraint, the argument and the model's bodies / joints;
    ModelError for a coupling on a joint with more than one dof.
    """
    out = []
    start = 0
    for k, c in enumerate(as_list(constraints)):
        where = f"constraints[{k}] ({type(c).__name__})"
        if isinstance(c, Wheel) and c.rolling is not None:
            i = _body(model, c.body, "body", where)
            _joint(model, c.rolling, "rolling", where)
            if i == 0 or model.joint_names[i - 1] != c.rolling:
                raise ModelError(f"{where}: rolling {c.rolling!r} must be the joint of body {c.body!r} (the wheel "
                                 f"spins on it), found the joint {model.joint_names[i - 1] if i else None!r}")
            if abs(abs(float(np.dot(model.axes[i], c.axle))) - 1.0) > DIRECTION_RANK_TOL:
                raise ModelError(f"{where}: the axle {list(c.axle)} must be the spin joint's axis "
                                 f"{model.axes[i].tolist()} (body frame)")
            b = Bound(c, "rolling", (i,), start, 2,
                      dict(point=np.array(c.point), axle=np.array(c.axle), normal=np.array(c.normal), radius=c.radius))
        elif isinstance(c, Wheel):
            b = Bound(c, "wheel", (_body(model, c.body, "body", where),), start, 1,
                      dict(point=np.array(c.point), E=np.array([c.axle])))
        elif isinstance(c, Ring):
            b = Bound(c, "ring", (_body(model, c.body, "body", where),), start, 2,
                      dict(point=np.array(c.point), E=normal_basis(c.direction)))
        elif isinstance(c, Anchor):
            D = np.eye(3) if c.directions is None else np.array(c.directions)
            b = Bound(c, "anchor", (_body(model, c.body, "body", where),), start, D.shape[0],
                      dict(point=np.array(c.point), D=D, world=None if c.world is None else np.array(c.world)))
        elif isinstance(c, Loop):
            ia = _body(model, c.body_a, "body_a", where)
            ib = _body(model, c.body_b, "body_b", where)
            data = dict(point_a=np.array(c.point_a), point_b=np.array(c.point_b))
            if c.align is not None:
                data["align"] = np.array(c.align)
                data["E"] = normal_basis(c.align)
            b = Bound(c, "loop", (ia, ib), start, 3 + (2 if c.align is not None else 0), data)
        else:
            b = Bound(c, "coupling", (), start, 1,
                      dict(joint=_joint(model, c.joint, "joint", where), master=_joint(model, c.master, "master", where)))
        out.append(b)
        start += b.rows
    return tuple(out)


def row_labels(model, constraints) -> list:
    """One label per row of J_c, e.g. ``"Wheel(link_1).axle"``, ``"Loop(rocker, ground).y"``."""
    labels = []
    for b in bind(model, constraints):
        c = b.constraint
        if b.kind == "wheel":
            labels.append(f"Wheel({c.body}).axle")
        elif b.kind == "rolling":
            labels += [f"Wheel({c.body}).lateral", f"Wheel({c.body}).rolling"]
        elif b.kind == "ring":
            labels += [f"Ring({c.body}).e1", f"Ring({c.body}).e2"]
        elif b.kind == "anchor":
            labels += [f"Anchor({c.body}).d{k}" for k in range(b.rows)]
        elif b.kind == "loop":
            labels += [f"Loop({c.body_a}, {c.body_b}).{x}" for x in "xyz"]
            if b.rows == 5:
                labels += [f"Loop({c.body_a}, {c.body_b}).align_e1", f"Loop({c.body_a}, {c.body_b}).align_e2"]
        else:
            labels.append(f"Coupling({c.joint}, {c.master})")
    return labels


__all__ = ["Anchor", "Coupling", "Loop", "Ring", "Wheel", "bind", "normal_basis", "row_labels"]
