"""A Model as URDF text: one link per body, one joint per moving joint, the named frames as
massless links on fixed joints, the geometry as <collision> and <visual> elements.

:func:`locodyn.load_urdf` reads the text back to the same model (same body and joint names,
masses, CoMs, inertias, placements, axes, limits, frames and shapes, to round-off; the tests
check 1e-12), when given the same ``base``:

* **Base.** URDF has no floating joint a loader agrees on (``floating`` and ``planar`` joint types
  exist in the specification but most parsers drop them), so the base body is the URDF's root
  link, with no parent joint, and the *loader* attaches it to the world: a free base with
  ``load_urdf(path, base="free")`` (Pinocchio: ``buildModelFromUrdf(path, JointModelFreeFlyer())``),
  a planar one with ``base="planar"``, a fixed one with ``base="fixed"``. The file's first comment
  says which. (A base placed away from the world origin, which neither the builder nor load_urdf
  makes, is refused.)
* **Gravity** is not part of URDF: the comment gives the model's; ``load_urdf`` takes it as an
  argument.
* **Shapes.** sphere, box, cylinder as URDF has them; capsule as ``<capsule radius length>`` (SDF's
  and Drake's extension, which ``load_urdf`` reads); a disc (zero thickness, not in URDF) as a
  cylinder of length :data:`DISC_THICKNESS`; a mesh as ``<mesh filename scale>`` naming the file
  the caller gives (``mesh_files``: the export copies the files beside the URDF), else its
  original reference.
* **Limits.** every revolute joint gets its ``<limit>`` (load_urdf reads a revolute joint without
  one as ±π); effort and velocity limits are not part of a Model (written as 0).
"""

from __future__ import annotations

from xml.sax.saxutils import quoteattr

import numpy as np

from locodyn.model.joints import KINDS

#: a disc (zero thickness) is written as a cylinder this thick (m)
DISC_THICKNESS = 1e-3


def num(x) -> str:
    """Numbers in full precision (repr of float64), space separated."""
    return " ".join(repr(float(v) + 0.0) for v in np.ravel(x))


def rpy(R) -> np.ndarray:
    """URDF (roll, pitch, yaw) (rad) of a rotation R (3, 3) = Rz(yaw) Ry(pitch) Rx(roll); the pitch by
    atan2 (well conditioned near ±π/2, where arcsin is not); at gimbal lock yaw = 0."""
    R = np.asarray(R, dtype=np.float64)
    c = np.hypot(R[0, 0], R[1, 0])
    pitch = np.arctan2(-R[2, 0], c)
    if c > 1e-12:
        return np.array([np.arctan2(R[2, 1], R[2, 2]), pitch, np.arctan2(R[1, 0], R[0, 0])])
    return np.array([np.arctan2(-R[1, 2], R[1, 1]), pitch, 0.0])


def _origin(R, p, pad) -> str:
    return f'{pad}<origin xyz="{num(p)}" rpy="{num(rpy(R))}"/>'


def _shape(g, mesh_files) -> str:
    if g.kind == "sphere":
        return f'<sphere radius="{num(g.size[0])}"/>'
    if g.kind == "box":
        return f'<box size="{num(g.size)}"/>'
    if g.kind in ("cylinder", "capsule"):
        return f'<{g.kind} radius="{num(g.size[0])}" length="{num(g.size[1])}"/>'
    if g.kind == "disc":
        return f'<cylinder radius="{num(g.size[0])}" length="{num(DISC_THICKNESS)}"/>'
    filename = (mesh_files or {}).get(g.name, g.mesh)
    return f'<mesh filename={quoteattr(filename)} scale="{num(g.mesh_scale)}"/>'


def _inertial(model, i, pad) -> list[str]:
    I = np.asarray(model.inertias[i])
    return [f"{pad}<inertial>",
            f'{pad}  <origin xyz="{num(model.coms[i])}" rpy="0 0 0"/>',
            f'{pad}  <mass value="{num(model.masses[i])}"/>',
            f'{pad}  <inertia ixx="{num(I[0, 0])}" ixy="{num(I[0, 1])}" ixz="{num(I[0, 2])}" '
            f'iyy="{num(I[1, 1])}" iyz="{num(I[1, 2])}" izz="{num(I[2, 2])}"/>',
            f"{pad}</inertial>"]


def urdf_text(model, mesh_files=None) -> str:
    """The URDF of ``model`` (module docstring); ``mesh_files``: {geometry name: file name to
    write} for the mesh geometries (default: their references as read)."""
    lines = ['<?xml version="1.0"?>',
             f"<!-- written by locodyn from model {model.name!r}: base {model.base!r} (load with "
             f"locodyn.load_urdf(path, base={model.base!r}), gravity {num(model.gravity)} m/s^2 in the world "
             f"frame; URDF has no floating joint: the root link is the base -->",
             f"<robot name={quoteattr(model.name)}>"]
    own = set(model.body_names)
    R0, p0 = model.placement_rotations[0], model.placement_translations[0]
    if not (np.array_equal(R0, np.eye(3)) and not np.any(p0)):
        raise ValueError(f"model {model.name!r}: its base has a placement in the world (not the identity), "
                         f"which a URDF root link cannot hold")
    for i, name in enumerate(model.body_names):
        lines.append(f"  <link name={quoteattr(name)}>")
        lines += _inertial(model, i, "    ")
        for g in model.geometries:
            if g.body != i:
                continue
            lines += [f"    <{g.role} name={quoteattr(g.name)}>", _origin(g.R_BG, g.p_BG, "      "),
                      f"      <geometry>{_shape(g, mesh_files)}</geometry>", f"    </{g.role}>"]
        lines.append("  </link>")
        if i == 0:
            continue
        jtype = int(model.joint_types[i])
        kind = KINDS[jtype].urdf if jtype in KINDS else None
        if kind is None:
            what = f"a {KINDS[jtype].name} joint" if jtype in KINDS else f"a joint of type code {jtype}"
            raise ValueError(f"model {model.name!r}: body {name!r} has {what}, which URDF cannot hold (expected "
                             f"revolute or prismatic; write_mjcf holds a spherical joint as a ball joint)")
        k = int(model.idx_q[i]) - model.nq_base
        lines += [f"  <joint name={quoteattr(model.joint_names[i - 1])} type={quoteattr(kind)}>",
                  f"    <parent link={quoteattr(model.body_names[int(model.parents[i])])}/>",
                  f"    <child link={quoteattr(name)}/>",
                  _origin(model.placement_rotations[i], model.placement_translations[i], "    "),
                  f'    <axis xyz="{num(model.axes[i])}"/>',
                  f'    <limit lower="{num(model.q_lower[k])}" upper="{num(model.q_upper[k])}" effort="0" '
                  f'velocity="0"/>',
                  "  </joint>"]
    for f, fname in enumerate(model.frame_names):
        if fname in own:
            continue
        body = model.body_names[int(model.frame_bodies[f])]
        lines += [f"  <link name={quoteattr(fname)}/>",
                  f"  <joint name={quoteattr(fname + '_frame')} type=\"fixed\">",
                  f"    <parent link={quoteattr(body)}/>", f"    <child link={quoteattr(fname)}/>",
                  _origin(model.frame_rotations[f], model.frame_translations[f], "    "), "  </joint>"]
    lines += ["</robot>", ""]
    return "\n".join(lines)


__all__ = ["DISC_THICKNESS", "rpy", "urdf_text"]
