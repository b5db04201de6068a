"""Body geometry: spheres, boxes, cylinders, capsules, discs and meshes attached to bodies.

A :class:`Geometry` is a shape of one body, placed in the body frame B by the pose (R_BG, p_BG)
of its own frame G. Sizes are in m, in G, with the shape centred on G's origin (the URDF
convention):

============  ======================  ===================================================
kind          ``size`` (3,)           shape in G
============  ======================  ===================================================
``sphere``    (r, 0, 0)               ball of radius r
``box``       (a, b, c)               box with edges a, b, c (full lengths) along x, y, z
``cylinder``  (r, L, 0)               solid cylinder of radius r, length L along z
``capsule``   (r, L, 0)               cylinder of radius r and length L along z capped by two
                                      half balls: the sphere centres at z = ±L/2, total
                                      length L + 2 r (as SDF and Drake's URDF extension)
``disc``      (r, 0, 0)               flat disc of radius r in the x–y plane, normal z
                                      (a wheel, a rotor): zero thickness
``mesh``      (a, b, c) or (0, 0, 0)  a mesh file (``mesh``, scaled by ``mesh_scale``);
                                      ``size`` = the edges of the bounding box of its scaled
                                      vertices in G, zeros when they were not read
============  ======================  ===================================================

The ``role`` is ``"collision"`` (the shape force models touch: contact, drag) or ``"visual"``
(for display only). Every value is checked when the Geometry is made: a ModelError names the
element and the field.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, field, replace

import numpy as np

from locodyn.errors import ModelError

#: kind codes of the flat per-geometry arrays of a Model (``model.geom_kinds``)
SPHERE, BOX, CYLINDER, CAPSULE, DISC, MESH = range(6)
KINDS = {"sphere": SPHERE, "box": BOX, "cylinder": CYLINDER, "capsule": CAPSULE, "disc": DISC, "mesh": MESH}
#: role codes (``model.geom_roles``)
COLLISION, VISUAL = 0, 1
ROLES = {"collision": COLLISION, "visual": VISUAL}
#: the size parameters each kind takes (builder keywords), in the order they fill ``size``
SIZE_FIELDS = {"sphere": ("radius",), "box": ("size",), "cylinder": ("radius", "length"),
               "capsule": ("radius", "length"), "disc": ("radius",), "mesh": ()}
#: mesh files larger than this are not read for their bounding box (bytes): reading is cheap
#: below it (a binary STL of 64 MiB holds 1.3 million triangles, read in well under a second)
MESH_BOUNDS_MAX_BYTES = 64 * 2**20
#: file types whose vertices are read for the bounding box (others are kept as references)
MESH_BOUNDS_FORMATS = (".stl", ".obj")


def _frozen(a) -> np.ndarray:
    a = np.array(a, dtype=np.float64)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Geometry:
    """One shape attached to a body (immutable).

    Attributes:
        body: index of the body that carries it (``model.body_names[body]``).
        kind: ``"sphere"``, ``"box"``, ``"cylinder"``, ``"capsule"``, ``"disc"`` or ``"mesh"``.
        role: ``"collision"`` or ``"visual"``.
        R_BG: (3, 3) orientation of the geometry frame G in the body frame B.
        p_BG: (3,) origin of G in B (m): the centre of the shape.
        size: (3,) size parameters in m, by kind (module table).
        name: the geometry's name (the URDF element's name, or ``<link>_<role>_<k>``).
        link: the frame it was given on: the URDF link (a link merged by a fixed joint keeps its
            name here while ``body`` is the moving body it was merged into), or the body name.
        mesh: the mesh file reference as written (URDF ``filename``), else None.
        mesh_path: that file resolved on this machine (relative to the URDF file, ``file://``,
            ``package://NAME/...`` searched in the URDF's folders), None when not found.
        mesh_scale: (3,) scale factors of the mesh (1 = the file's units are m); None if no mesh.
        mesh_bounds: (2, 3) corners (lower, upper) of the bounding box of the scaled vertices
            in G (m), or None when not read; ``mesh_note`` then says why.
    """

    body: int
    kind: str
    role: str
    R_BG: np.ndarray
    p_BG: np.ndarray
    size: np.ndarray
    name: str
    link: str
    mesh: str | None = None
    mesh_path: str | None = None
    mesh_scale: np.ndarray | None = None
    mesh_bounds: np.ndarray | None = field(default=None, repr=False)
    mesh_note: str = ""

    @property
    def radius(self) -> float:
        """r (m) of a sphere, cylinder, capsule or disc."""
        if self.kind not in ("sphere", "cylinder", "capsule", "disc"):
            raise AttributeError(f"a {self.kind} has no radius")
        return float(self.size[0])

    @property
    def length(self) -> float:
        """L (m) of a cylinder, or of a capsule's cylindrical part, along G's z axis."""
        if self.kind not in ("cylinder", "capsule"):
            raise AttributeError(f"a {self.kind} has no length")
        return float(self.size[1])

    def bounding_box(self):
        """(R_BG (3, 3), centre (3,) in B (m), edges (3,) (m)): the box in G that holds the shape,
        or None for a mesh whose vertices were not read."""
        r = self.size[0]
        if self.kind == "mesh":
            if self.mesh_bounds is None:
                return None
            lo, hi = self.mesh_bounds
            return self.R_BG, self.p_BG + self.R_BG @ (0.5 * (lo + hi)), hi - lo
        edges = {"sphere": (2 * r, 2 * r, 2 * r), "box": tuple(self.size),
                 "cylinder": (2 * r, 2 * r, self.size[1]), "capsule": (2 * r, 2 * r, self.size[1] + 2 * r),
                 "disc": (2 * r, 2 * r, 0.0)}[self.kind]
        return self.R_BG, self.p_BG.copy(), np.array(edges, dtype=np.float64)


def _positive(value, label: str, where: str) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        x = float("nan")
    if not np.isfinite(x) or x <= 0.0:
        raise ModelError(f"{where}: {label} must be a finite number > 0 (m), found {value!r}")
    return x


def make_geometry(kind, role, body: int, link: str, name: str, R_BG, p_BG, where: str, *, radius=None,
                  length=None, size=None, mesh=None, mesh_scale=None, base_dir=None) -> Geometry:
    """A checked Geometry. ``where`` names the element in the messages (file, link, element).

    The size parameters are those of ``SIZE_FIELDS[kind]``: ``radius`` and ``length`` (m, > 0),
    ``size`` (3 edges of a box, m, > 0); a mesh takes ``mesh`` (the file reference) and
    ``mesh_scale`` (3 finite non-zero factors, default 1; negative mirrors), resolved against
    ``base_dir``. Raises ModelError for an unknown kind or role, a missing, non-finite, zero or
    negative size, a parameter the kind does not take.
    """
    if kind not in KINDS:
        raise ModelError(f"{where}: unknown geometry kind {kind!r}; expected one of {list(KINDS)}")
    if role not in ROLES:
        raise ModelError(f"{where}: role must be one of {list(ROLES)}, found {role!r}")
    given = {"radius": radius, "length": length, "size": size}
    extra = [k for k, v in given.items() if v is not None and k not in SIZE_FIELDS[kind]]
    if extra or (mesh is not None and kind != "mesh"):
        raise ModelError(f"{where}: a {kind} takes {list(SIZE_FIELDS[kind]) or ['mesh', 'mesh_scale']}, "
                         f"found {extra or ['mesh']}")
    for k in SIZE_FIELDS[kind]:
        if given[k] is None:
            raise ModelError(f"{where}: a {kind} needs its {k} (m)")
    R = np.asarray(R_BG, dtype=np.float64)
    p = np.asarray(p_BG, dtype=np.float64)
    if R.shape != (3, 3) or not np.all(np.isfinite(R)) or not np.allclose(R.T @ R, np.eye(3), atol=1e-9) \
            or np.linalg.det(R) < 0:
        raise ModelError(f"{where}: the placement rotation must be a 3×3 rotation matrix, found {R_BG!r}")
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise ModelError(f"{where}: the placement xyz must be 3 finite numbers (m), found {p_BG!r}")
    extra_fields = {}
    if kind in ("sphere", "disc"):
        dims = (_positive(radius, "radius", where), 0.0, 0.0)
    elif kind in ("cylinder", "capsule"):
        dims = (_positive(radius, "radius", where), _positive(length, "length", where), 0.0)
    elif kind == "box":
        try:
            edges = [float(x) for x in size]
        except (TypeError, ValueError):
            edges = []
        if len(edges) != 3:
            raise ModelError(f"{where}: size must be 3 box edges (m), found {size!r}")
        dims = tuple(_positive(x, f"size[{k}]", where) for k, x in enumerate(edges))
    else:
        if not isinstance(mesh, str) or not mesh.strip():
            raise ModelError(f"{where}: a mesh needs its file name, found {mesh!r}")
        scale = np.ones(3) if mesh_scale is None else np.asarray(mesh_scale, dtype=np.float64)
        if scale.shape != (3,) or not np.all(np.isfinite(scale)) or np.any(scale == 0.0):
            raise ModelError(f"{where}: the mesh scale must be 3 finite non-zero factors, found {mesh_scale!r}")
        path = resolve_mesh(mesh, base_dir)
        bounds, note = mesh_bounds(path, scale) if path is not None else (None, "file not found")
        dims = (0.0, 0.0, 0.0) if bounds is None else tuple(bounds[1] - bounds[0])
        extra_fields = dict(mesh=mesh, mesh_path=path, mesh_scale=_frozen(scale),
                            mesh_bounds=None if bounds is None else _frozen(bounds), mesh_note=note)
    return Geometry(body=int(body), kind=kind, role=role, R_BG=_frozen(R), p_BG=_frozen(p), size=_frozen(dims),
                    name=name, link=link, **extra_fields)


def placed(g: Geometry, body: int, R, p) -> Geometry:
    """``g`` moved to ``body``, whose frame holds g's old body frame at (R, p): R_BG ← R R_BG,
    p_BG ← p + R p_BG (a URDF link merged by a fixed joint into its moving parent)."""
    return replace(g, body=int(body), R_BG=_frozen(R @ g.R_BG), p_BG=_frozen(p + R @ g.p_BG))


# --- mesh files: where they are, and their bounding box ------------------------------------


def resolve_mesh(reference: str, base_dir) -> str | None:
    """The file a URDF mesh reference names (a normalised path), or None if it is not found here.

    ``file://`` URIs and absolute paths as they are; relative paths against ``base_dir``;
    ``package://NAME/REST`` as REST below a folder NAME that is ``base_dir`` or one of its
    ancestors (or a sibling of one), as a ROS package layout has it.
    """
    ref = reference.strip()
    base = os.path.abspath(base_dir or ".")
    candidates = []
    if ref.startswith("file://"):
        candidates.append(ref[len("file://"):])
    elif ref.startswith("package://"):
        package, _, rest = ref[len("package://"):].partition("/")
        folder = base
        while True:
            candidates.append(os.path.join(folder, rest) if os.path.basename(folder) == package else
                              os.path.join(folder, package, rest))
            parent = os.path.dirname(folder)
            if parent == folder:
                break
            folder = parent
    else:
        candidates.append(ref if os.path.isabs(ref) else os.path.join(base, ref))
    for c in candidates:
        if os.path.isfile(c):
            return os.path.normpath(c)
    return None


_STL_VERTEX = re.compile(rb"vertex\s+(\S+)\s+(\S+)\s+(\S+)")


def _stl_vertices(data: bytes) -> np.ndarray:
    if len(data) >= 84:
        n = int(np.frombuffer(data, dtype="<u4", count=1, offset=80)[0])
        if len(data) == 84 + 50 * n:  # binary: 80-byte header, count, 50 bytes per triangle
            tri = np.frombuffer(data, dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")]),
                                count=n, offset=84)
            return tri["v"].reshape(-1, 3).astype(np.float64)
    return np.array(_STL_VERTEX.findall(data), dtype=np.float64).reshape(-1, 3)


def _obj_vertices(data: bytes) -> np.ndarray:
    rows = [line.split()[1:4] for line in data.splitlines() if line.startswith(b"v ")]
    return np.array(rows, dtype=np.float64).reshape(-1, 3)


def mesh_bounds(path: str, scale) -> tuple:
    """((2, 3) lower and upper corners of the scaled vertices (m), "") or (None, why not)."""
    ext = os.path.splitext(path)[1].lower()
    if ext not in MESH_BOUNDS_FORMATS:
        return None, f"bounding box not computed ({ext or 'no extension'} files are not read; " \
                     f"{'/'.join(MESH_BOUNDS_FORMATS)} are)"
    try:
        nbytes = os.path.getsize(path)
        if nbytes > MESH_BOUNDS_MAX_BYTES:
            return None, f"bounding box not computed (file of {nbytes} bytes > {MESH_BOUNDS_MAX_BYTES})"
        with open(path, "rb") as fh:
            data = fh.read()
        vertices = (_stl_vertices if ext == ".stl" else _obj_vertices)(data)
    except (OSError, ValueError) as err:
        return None, f"bounding box not computed (cannot read the file: {err})"
    if vertices.shape[0] == 0 or not np.all(np.isfinite(vertices)):
        return None, "bounding box not computed (no finite vertex in the file)"
    v = vertices * np.asarray(scale, dtype=np.float64)
    return np.array([v.min(axis=0), v.max(axis=0)]), ""


def rotation_z_to(axis) -> np.ndarray:
    """A rotation (3, 3) whose third column is the unit ``axis`` (3,): the frame of a cylinder,
    capsule or disc along ``axis``; for ±x and ±y, the rotation about y or x by ±π/2."""
    a = np.asarray(axis, dtype=np.float64)
    a = a / np.linalg.norm(a)
    # Rodrigues rotation taking e_z to a, about e_z × a (half-turn about x when a = −e_z)
    c = a[2]
    if c < -1.0 + 1e-12:
        return np.diag([1.0, -1.0, -1.0])
    k = np.array([-a[1], a[0], 0.0])  # e_z × a, |k| = sin θ
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + K + K @ K / (1.0 + c)


def flat_arrays(geometries, nbodies: int, where: str) -> dict:
    """The per-geometry arrays a Model holds for the kernels (read-only), for ng geometries:
    geom_bodies (ng,) int64, geom_kinds (ng,) int64 (KINDS codes), geom_roles (ng,) int64 (ROLES
    codes), geom_rotations (ng, 3, 3), geom_translations (ng, 3) m, geom_sizes (ng, 3) m.
    A mesh appears as its bounding box: placed at the box centre, sizes its edges (zeros when
    the bounds were not read)."""
    ng = len(geometries)
    out = dict(geom_bodies=np.zeros(ng, dtype=np.int64), geom_kinds=np.zeros(ng, dtype=np.int64),
               geom_roles=np.zeros(ng, dtype=np.int64), geom_rotations=np.zeros((ng, 3, 3)),
               geom_translations=np.zeros((ng, 3)), geom_sizes=np.zeros((ng, 3)))
    for k, g in enumerate(geometries):
        if not isinstance(g, Geometry) or not 0 <= g.body < nbodies:
            raise ModelError(f"{where}: geometries[{k}] must be a Geometry on a body in [0, {nbodies}), "
                             f"found {g!r}")
        out["geom_bodies"][k] = g.body
        out["geom_kinds"][k] = KINDS[g.kind]
        out["geom_roles"][k] = ROLES[g.role]
        out["geom_rotations"][k] = g.R_BG
        box = g.bounding_box() if g.kind == "mesh" else None
        out["geom_translations"][k] = box[1] if box is not None else g.p_BG
        out["geom_sizes"][k] = g.size
    for a in out.values():
        a.setflags(write=False)
    return out


__all__ = ["BOX", "CAPSULE", "COLLISION", "CYLINDER", "DISC", "Geometry", "KINDS", "MESH", "ROLES", "SPHERE",
           "VISUAL", "flat_arrays", "make_geometry", "mesh_bounds", "placed", "resolve_mesh", "rotation_z_to"]
