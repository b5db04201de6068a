"""URDF import: links and joints → Model, fixed joints merged into their parent body.

As Pinocchio does, a URDF ``fixed`` joint does not make a body: the child link's inertia is
merged into the moving body it hangs from, and the child link becomes a named frame of that
body; its ``<collision>`` and ``<visual>`` shapes move to that body too, with the fixed
placements composed. ``continuous`` joints are revolute joints without limits. Every malformed
input raises :class:`locodyn.ModelError` naming the file, the element and what is wrong.

Each link's own ``<inertial>`` is checked before any merging, so that a message names the URDF
link that has the problem. Repairable inertias (:func:`locodyn.model.builder.repair_inertial`:
round-off beyond float64 rounding, a sloppy CAD export, a massless link with an inertia) load
with one :class:`locodyn.ModelWarning` per link unless ``strict=True``.
"""

from __future__ import annotations

import os
import warnings
import xml.etree.ElementTree as ET
from dataclasses import replace

import numpy as np

from locodyn.errors import ModelError, ModelWarning
from locodyn.lie import so3
from locodyn.model.builder import ModelBuilder, repair_inertial
from locodyn.model.geometry import make_geometry, placed
from locodyn.model.joints import BASE_TYPES

SUPPORTED_JOINTS = ("revolute", "continuous", "prismatic", "fixed")
#: URDF shape elements inside <geometry> (capsule: SDF's and Drake's extension, radius and the
#: length of the cylindrical part)
SUPPORTED_SHAPES = ("box", "cylinder", "sphere", "capsule", "mesh")


def _count(n: int, adjective: str = "") -> str:
    """``"1 number"``, ``"3 finite numbers"``: n numbers, in words."""
    return f"{n} {adjective}number{'' if n == 1 else 's'}"


class _Source:
    """Formats errors as ``file: element: message``."""

    def __init__(self, path: str):
        self.path = path

    def error(self, where: str, message: str) -> ModelError:
        return ModelError(f"{self.path}: {where}: {message}")

    def floats(self, element, attr: str, n: int, where: str, default=None) -> np.ndarray:
        text = element.get(attr) if element is not None else None
        if text is None:
            if default is None:
                raise self.error(where, f"missing attribute '{attr}' (expected {_count(n)})")
            return np.asarray(default, dtype=np.float64)
        try:
            values = np.array([float(x) for x in text.split()], dtype=np.float64)
        except ValueError:
            raise self.error(where, f"attribute '{attr}' must hold {_count(n)}, found {text!r}") from None
        if values.shape != (n,) or not np.all(np.isfinite(values)):
            raise self.error(where, f"attribute '{attr}' must hold {_count(n, 'finite ')}, found {text!r}")
        return values

    def origin(self, element, where: str):
        origin = element.find("origin")
        xyz = self.floats(origin, "xyz", 3, f"{where} <origin>", default=(0.0, 0.0, 0.0))
        rpy = self.floats(origin, "rpy", 3, f"{where} <origin>", default=(0.0, 0.0, 0.0))
        return so3.rpy_to_matrix(rpy[0], rpy[1], rpy[2]), xyz


def _read_inertial(src: _Source, link, strict: bool, notes: list) -> tuple:
    """(mass, com (3,), inertia about the CoM (3, 3)) in the link frame; zeros if absent.

    A repairable inertia is repaired (``strict=False``) and its warning text appended to
    ``notes``; ``strict=True`` raises ModelError instead."""
    where = f"link {link.get('name')!r} <inertial>"
    inertial = link.find("inertial")
    if inertial is None:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    mass_el = inertial.find("mass")
    if mass_el is None:
        raise src.error(where, "missing <mass> element")
    mass = float(src.floats(mass_el, "value", 1, f"{where} <mass>")[0])
    R, com = src.origin(inertial, where)
    inertia_el = inertial.find("inertia")
    if inertia_el is None:
        raise src.error(where, "missing <inertia> element")
    comps = {k: float(src.floats(inertia_el, k, 1, f"{where} <inertia>")[0])
             for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
    I = np.array([[comps["ixx"], comps["ixy"], comps["ixz"]],
                  [comps["ixy"], comps["iyy"], comps["iyz"]],
                  [comps["ixz"], comps["iyz"], comps["izz"]]])
    I, repairs = repair_inertial(mass, I, f"{src.path}: {where}", strict)
    if repairs:
        notes.append(f"{src.path}: {where}: " + "; ".join(repairs))
    return mass, com, R @ I @ R.T


def _read_geometries(src: _Source, link) -> list:
    """The link's <collision> and <visual> shapes as Geometry objects on body −1 (placed later),
    in the link frame. ModelError for a missing or unknown shape element, a missing attribute, a
    size that is not a finite number > 0."""
    lname = link.get("name")
    base_dir = os.path.dirname(os.path.abspath(src.path))
    out = []
    for role, tag in (("collision", "collision"), ("visual", "visual")):
        for k, el in enumerate(link.findall(tag)):
            label = f"<{tag} name={el.get('name')!r}>" if el.get("name") else f"<{tag}> #{k + 1}"
            where = f"link {lname!r} {label}"
            R, p = src.origin(el, where)
            geometry = el.find("geometry")
            if geometry is None:
                raise src.error(where, "missing <geometry> element")
            shapes = list(geometry)
            if len(shapes) != 1:
                raise src.error(f"{where} <geometry>", f"expected one shape element among {list(SUPPORTED_SHAPES)}, "
                                                       f"found {[s.tag for s in shapes] or 'none'}")
            shape = shapes[0]
            at = f"{where} <{shape.tag}>"
            if shape.tag not in SUPPORTED_SHAPES:
                raise src.error(at, f"unknown shape element; expected one of {list(SUPPORTED_SHAPES)}")
            size = {}
            if shape.tag in ("cylinder", "capsule"):
                size = dict(radius=src.floats(shape, "radius", 1, at)[0], length=src.floats(shape, "length", 1, at)[0])
            elif shape.tag == "sphere":
                size = dict(radius=src.floats(shape, "radius", 1, at)[0])
            elif shape.tag == "box":
                size = dict(size=src.floats(shape, "size", 3, at))
            else:
                if shape.get("filename") is None:
                    raise src.error(at, "missing attribute 'filename'")
                size = dict(mesh=shape.get("filename"),
                            mesh_scale=src.floats(shape, "scale", 3, at, default=(1.0, 1.0, 1.0)))
            name = el.get("name") or f"{lname}_{role}_{k}"
            out.append(make_geometry(shape.tag, role, -1, lname, name, R, p, f"{src.path}: {at}",
                                     base_dir=base_dir, **size))
    return out


def _merge(a, b):
    """Sum of two inertials (mass, com, I_com) expressed in the same frame (parallel axis theorem)."""
    (ma, ca, Ia), (mb, cb, Ib) = a, b
    m = ma + mb
    if m == 0.0:
        # no mass: the rotational inertias (kept on massless links) add about any point
        return 0.0, np.zeros(3), Ia + Ib
    c = (ma * ca + mb * cb) / m

    def shift(mass, com, I):
        d = com - c
        return I + mass * (d @ d * np.eye(3) - np.outer(d, d))

    return m, c, shift(ma, ca, Ia) + shift(mb, cb, Ib)


def _transform_inertial(inertial, R, p):
    """An inertial given in a frame placed at (R, p), expressed in the outer frame."""
    m, c, I = inertial
    return m, R @ c + p, R @ I @ R.T


def load_urdf(path, base: str = "free", gravity=(0.0, 0.0, -9.81), name: str | None = None,
              strict: bool = False, mimic: str = "independent"):
    """Read a URDF file into a Model.

    Args:
        path: the .urdf file.
        base: ``"free"`` (SE(3) reference body), ``"planar"`` (SE(2) in the world x–y plane) or
            ``"fixed"``: how the root link is attached to the world.
        gravity: (3,) m/s² in the world frame.
        name: model name (default: the robot's name attribute).
        strict: False (default): a link inertia off by more than round-off but repairable (a
            principal moment a hair below zero, the triangle inequality missed, a massless link
            with an inertia; :func:`locodyn.model.builder.repair_inertial`) is repaired, with one
            :class:`locodyn.ModelWarning` per link naming the file, the link, the problem and the
            repair. True: those raise ModelError.
        mimic: what a joint's ``<mimic joint="m" multiplier="k" offset="c"/>`` means:
            ``"independent"`` (default): nothing, the joint is a joint like the others;
            ``"couple"``: the model's ``couplings`` get one
            :class:`locodyn.constraints.Coupling` (q_joint = k · q_m + c; multiplier 1 and
            offset 0 by default, as in the URDF specification) per mimic element — pass them as
            constraints (``simulate(constraints=model.couplings)``).

    Shapes: each link's ``<collision>`` and ``<visual>`` (box, cylinder, sphere, capsule, mesh)
    become ``model.geometries`` on the link's body (a merged link's on the moving body it is
    merged into). A ``<mesh>`` is kept as its file reference and scale, with the bounding box of
    its vertices when the file is found and is an STL or OBJ file (else ``mesh_note`` says why).

    Warns (ModelWarning, whatever ``strict``) about a moving joint whose subtree has no inertia:
    forward dynamics is singular there.

    Raises:
        ModelError: the file is missing or not XML, or an element is malformed (whatever
            ``strict``: a NaN, a negative mass, a clearly indefinite inertia, an unknown joint type
            or shape, a missing parent, a size ≤ 0); the message names the file, the element and
            what was expected.
    """
    path = os.fspath(path)
    src = _Source(path)
    if mimic not in ("independent", "couple"):
        raise ModelError(f"{path}: mimic must be 'independent' or 'couple', found {mimic!r}")
    if base not in BASE_TYPES:
        raise ModelError(f"{path}: base must be one of {sorted(BASE_TYPES)}, found {base!r}")
    if not os.path.exists(path):
        raise ModelError(f"{path}: no such file")
    if os.path.isdir(path):
        raise ModelError(f"{path}: is a directory, expected a URDF file")
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as err:
        raise ModelError(f"{path}: not a valid XML file ({err})") from None
    except OSError as err:
        raise ModelError(f"{path}: cannot read the file ({err.strerror or err})") from None
    if root.tag != "robot":
        raise src.error(f"<{root.tag}>", "the root element must be <robot>")
    links, shapes, notes = {}, {}, []
    for link in root.findall("link"):
        lname = link.get("name")
        if not lname:
            raise src.error("<link>", "missing attribute 'name'")
        if lname in links:
            raise src.error(f"link {lname!r}", "defined twice")
        links[lname] = _read_inertial(src, link, strict, notes)
        shapes[lname] = _read_geometries(src, link)
    if not links:
        raise src.error("<robot>", "no <link> element")

    joints, children, parent_of = {}, {n: [] for n in links}, {}
    for joint in root.findall("joint"):
        jname = joint.get("name")
        where = f"joint {jname!r}"
        if not jname:
            raise src.error("<joint>", "missing attribute 'name'")
        if jname in joints:
            raise src.error(where, "defined twice")
        jtype = joint.get("type")
        if jtype is None:
            raise src.error(where, f"missing attribute 'type' (expected one of {list(SUPPORTED_JOINTS)})")
        if jtype not in SUPPORTED_JOINTS:
            raise src.error(where, f"unknown or unsupported joint type {jtype!r}; "
                                   f"expected one of {list(SUPPORTED_JOINTS)}")
        ends = {}
        for tag in ("parent", "child"):
            el = joint.find(tag)
            lname = el.get("link") if el is not None else None
            if lname is None:
                raise src.error(where, f"missing <{tag} link=...>")
            if lname not in links:
                raise src.error(where, f"<{tag}> names link {lname!r}, which is not defined")
            ends[tag] = lname
        if ends["parent"] == ends["child"]:
            raise src.error(where, f"parent and child are the same link {ends['child']!r} (a cycle)")
        if ends["child"] in parent_of:
            raise src.error(where, f"link {ends['child']!r} already has a parent joint "
                                   f"{parent_of[ends['child']]!r} (a cycle or a closed loop)")
        parent_of[ends["child"]] = jname
        R, p = src.origin(joint, where)
        axis = src.floats(joint.find("axis"), "xyz", 3, f"{where} <axis>", default=(1.0, 0.0, 0.0))
        if jtype != "fixed" and np.linalg.norm(axis) < 1e-12:
            raise src.error(f"{where} <axis>", f"axis must be non-zero, found {axis.tolist()}")
        limits = (-np.pi, np.pi) if jtype in ("revolute", "continuous") else (-1.0, 1.0)
        limit = joint.find("limit")
        if jtype in ("revolute", "prismatic") and limit is not None:
            lo = float(src.floats(limit, "lower", 1, f"{where} <limit>", default=(0.0,))[0])
            hi = float(src.floats(limit, "upper", 1, f"{where} <limit>", default=(0.0,))[0])
            if hi > lo:
                limits = (lo, hi)
        joints[jname] = dict(type=jtype, parent=ends["parent"], child=ends["child"], R=R, p=p,
                             axis=axis, limits=limits, mimic=_read_mimic(src, joint, where))
        children[ends["parent"]].append(jname)

    roots = [n for n in links if n not in parent_of]
    if not roots:
        raise _cycle_error(src, next(iter(links)), parent_of, joints)
    if len(roots) > 1:
        raise src.error("<robot>", f"the links must form one tree; found several root links {roots} "
                                   f"(links without a parent joint)")

    # Depth-first traversal; each link maps to (moving body, placement of the link in that body).
    builder_bodies = []  # dicts for ModelBuilder, parents first
    frames = []  # (frame name, body name, R, p)
    link_in_body = {roots[0]: (roots[0], np.eye(3), np.zeros(3))}
    inertials = {roots[0]: links[roots[0]]}
    order = [roots[0]]
    stack = [(roots[0], j) for j in reversed(children[roots[0]])]
    visited = {roots[0]}
    order_links = [roots[0]]  # every link, in traversal order (the order of their shapes)
    while stack:
        _, jname = stack.pop()
        j = joints[jname]
        child = j["child"]
        if child in visited:
            raise src.error(f"joint {jname!r}", f"link {child!r} reached twice (a cycle)")
        visited.add(child)
        order_links.append(child)
        body, B_R_L, B_p_L = link_in_body[j["parent"]]
        # joint frame in the moving body: (B_R_L, B_p_L) · (R, p)
        R = B_R_L @ j["R"]
        p = B_p_L + B_R_L @ j["p"]
        if j["type"] == "fixed":
            link_in_body[child] = (body, R, p)
            inertials[body] = _merge(inertials[body], _transform_inertial(links[child], R, p))
            frames.append((child, body, R, p))
        else:
            link_in_body[child] = (child, np.eye(3), np.zeros(3))
            inertials[child] = links[child]
            order.append(child)
            builder_bodies.append(dict(name=child, parent=body, joint_name=jname, R=R, p=p,
                                       joint="prismatic" if j["type"] == "prismatic" else "revolute",
                                       axis=j["axis"], limits=j["limits"]))
        stack.extend((child, c) for c in reversed(children[child]))
    if len(visited) != len(links):
        # every link has at most one parent, so a link the root does not reach sits on or below a cycle
        unreached = next(n for n in links if n not in visited)
        raise _cycle_error(src, unreached, parent_of, joints)

    try:
        builder = ModelBuilder(name or root.get("name") or os.path.basename(path), base=base, gravity=gravity,
                               strict=strict)
        # each link's repairs are reported above, naming the link; what merging adds is round-off
        builder._report_repairs = False
        m, c, I = inertials[roots[0]]
        builder.add_base(roots[0], mass=m, com=c, inertia=I)
        for b in builder_bodies:
            m, c, I = inertials[b["name"]]
            builder.add_body(b["name"], parent=b["parent"], joint=b["joint"], joint_name=b["joint_name"],
                             axis=b["axis"], rotation=b["R"], xyz=b["p"], mass=m, com=c, inertia=I,
                             limits=b["limits"])
        for fname, body, R, p in frames:
            builder.add_frame(fname, body=body, rotation=R, xyz=p)
        body_index = {b: i for i, b in enumerate([roots[0]] + [b["name"] for b in builder_bodies])}
        for lname in order_links:
            body, B_R_L, B_p_L = link_in_body[lname]
            builder._geometries.extend(placed(g, body_index[body], B_R_L, B_p_L) for g in shapes[lname])
        model, singular = builder._build()
    except ModelError as err:
        raise ModelError(f"{path}: {err}") from None
    for note in notes + [f"{path}: {s}" for s in singular]:
        warnings.warn(note, ModelWarning, stacklevel=2)
    if mimic == "couple":
        model = replace(model, couplings=_couplings(src, joints))
    return model


def _read_mimic(src, joint, where):
    """(master, multiplier, offset) of the joint's <mimic> element, or None."""
    el = joint.find("mimic")
    if el is None:
        return None
    master = el.get("joint")
    if not master:
        raise src.error(f"{where} <mimic>", "missing attribute 'joint' (the joint it follows)")
    k = float(src.floats(el, "multiplier", 1, f"{where} <mimic>", default=(1.0,))[0])
    c = float(src.floats(el, "offset", 1, f"{where} <mimic>", default=(0.0,))[0])
    return master, k, c


def _couplings(src, joints):
    """One Coupling per joint with a <mimic>, its master checked to be a moving joint."""
    from locodyn.constraints.descriptions import Coupling

    out = []
    for jname, j in joints.items():
        if j["mimic"] is None:
            continue
        master, k, c = j["mimic"]
        where = f"joint {jname!r} <mimic>"
        if j["type"] == "fixed":
            raise src.error(where, "a fixed joint cannot mimic another (it has no coordinate)")
        if master not in joints:
            raise src.error(where, f"names joint {master!r}, which is not defined")
        if joints[master]["type"] == "fixed":
            raise src.error(where, f"follows joint {master!r}, which is fixed (it has no coordinate)")
        if master == jname:
            raise src.error(where, "a joint cannot mimic itself")
        out.append(Coupling(jname, master, ratio=k, offset=c))
    return tuple(out)


def _cycle_error(src: _Source, start: str, parent_of: dict, joints: dict) -> ModelError:
    """The error naming the joints and links of the cycle met walking up from link ``start``
    (each link has at most one parent joint, so the walk ends on a cycle or at the root)."""
    path = []
    link = start
    while link in parent_of and link not in path:
        path.append(link)
        link = joints[parent_of[link]]["parent"]
    cycle = path[path.index(link):] if link in path else path
    cycle_joints = [parent_of[n] for n in cycle]
    return src.error(f"joint {cycle_joints[0]!r}",
                     f"joints {cycle_joints} form a cycle through links {cycle}; "
                     f"expected a tree (closed loops are not supported)")
