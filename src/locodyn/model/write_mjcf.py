"""A Model as MuJoCo's MJCF text: nested bodies at the same placements, the same joints, masses,
CoMs and full inertias, the geometry as geoms, the named frames as sites, gravity in <option>.

MuJoCo then has the same M(q) and bias forces as locodyn (``tests/test_export_model.py``: 1e-9),
in its own coordinates:

* **Base.** free: ``<freejoint/>`` (qpos = (p, quaternion w x y z) as locodyn's q; but qvel =
  (linear velocity of the base origin *in the world frame*, angular velocity in the base frame),
  where locodyn's V is in the base frame: v_mj = T v, T = diag(R, I, I)). planar: three joints in
  the base body, slide x, slide y, hinge z (qvel = (ẋ, ẏ, θ̇) in the world: V_world = R(θ) V).
  fixed: a body welded to the world at its placement.
* **Joints.** hinge / slide about the same axis; ``range`` from the model's limits, except for a
  revolute joint at (−π, π), locodyn's default for a joint without limits (a continuous joint).
  A spherical joint is a ball joint (qpos the same quaternion (w, x, y, z), qvel the same
  body-frame angular velocity), except on a massless folded body (refused).
  MuJoCo numbers its dofs in its own order: find them by joint name (the model's joint names).
* **Massless bodies.** MuJoCo refuses a moving body without mass and inertia. A massless body of
  locodyn with one child, no shapes and no frames of its own (the falling cat's spine) is folded
  into its child: its joint becomes the child body's first joint, placed and oriented in the
  child's frame (MuJoCo applies a body's joints in order, each in the frame the previous ones
  moved: the same kinematics). Any other massless moving body is an error.
* **Shapes.** as geoms (sizes in MuJoCo's half-lengths); a disc as a cylinder :data:`DISC_THICKNESS`
  thick; a mesh as a mesh asset when the caller gives its file (``mesh_files``, STL or OBJ), else as
  its bounding box. Collision shapes collide (contype = conaffinity = 1), visual ones do not
  (group 1). The shapes carry no mass (``inertiafromgeom="false"``: the inertials are explicit).
"""

from __future__ import annotations

from xml.sax.saxutils import quoteattr

import numpy as np

from locodyn.lie import so3
from locodyn.model.joints import KINDS
from locodyn.model.write_urdf import DISC_THICKNESS, num

#: mesh files MuJoCo reads
MESH_FORMATS = (".stl", ".obj")


def _quat(R) -> np.ndarray:
    return so3.matrix_to_quat(np.ascontiguousarray(R, dtype=np.float64))


def _pose(R, p) -> str:
    return f'pos="{num(p)}" quat="{num(_quat(R))}"'


def base_joint_names(model) -> list[str]:
    """The MJCF joint names of the base: ``<base>_free``; ``<base>_x``, ``_y``, ``_yaw``; none."""
    b = model.body_names[0]
    return {"free": [f"{b}_free"], "planar": [f"{b}_x", f"{b}_y", f"{b}_yaw"], "fixed": []}[model.base]


def _children(model) -> dict:
    out = {i: [] for i in range(model.nbodies)}
    for i in range(1, model.nbodies):
        out[int(model.parents[i])].append(i)
    return out


def folded_bodies(model) -> set:
    """The massless moving bodies folded into their only child (module docstring). Raises
    ValueError naming a massless moving body that cannot be."""
    children = _children(model)
    own = set(model.body_names)
    framed = {int(b) for n, b in zip(model.frame_names, model.frame_bodies) if n not in own}
    shaped = {g.body for g in model.geometries}
    out = set()
    for i in range(model.nbodies):
        if i == 0 and model.base == "fixed":
            continue
        if model.masses[i] > 0.0 or np.any(np.asarray(model.inertias[i]) != 0.0):
            continue
        why = ("it is the base" if i == 0 else f"it has {len(children[i])} children" if len(children[i]) != 1
               else "it carries shapes" if i in shaped else "it carries frames" if i in framed else "")
        if why:
            raise ValueError(f"model {model.name!r}: body {model.body_names[i]!r} moves and has no mass, which "
                             f"MuJoCo refuses, and it cannot be folded into a child ({why})")
        out.add(i)
    return out


def _joint(model, i, R_CJ, p_CJ, pad) -> str:
    """The <joint> of body i, its frame J at (R_CJ, p_CJ) in the MJCF body C that holds it."""
    jtype = int(model.joint_types[i])
    kind = KINDS[jtype].mjcf if jtype in KINDS else None
    if kind is None:
        what = f"a {KINDS[jtype].name} joint" if jtype in KINDS else f"a joint of type code {jtype}"
        raise ValueError(f"model {model.name!r}: body {model.body_names[i]!r} has {what}, which MJCF cannot "
                         f"hold; expected revolute, prismatic or spherical")
    if kind == "ball":
        # MuJoCo's ball quaternion turns the MJCF body C: it is ours only when C is body i's frame
        if not (np.array_equal(R_CJ, np.eye(3)) and not np.any(p_CJ)):
            raise ValueError(f"model {model.name!r}: body {model.body_names[i]!r} has no mass and a spherical "
                             f"joint; MJCF folds such a body into its child, where a ball joint would turn the "
                             f"child's frame instead (give the body a mass)")
        return f'{pad}<joint name={quoteattr(model.joint_names[i - 1])} type="ball" pos="0 0 0"/>'
    k = int(model.idx_q[i]) - model.nq_base
    lo, hi = float(model.q_lower[k]), float(model.q_upper[k])
    limited = not (kind == "hinge" and lo == -np.pi and hi == np.pi)
    limits = f' range="{num((lo, hi))}"' if limited else ""
    return (f'{pad}<joint name={quoteattr(model.joint_names[i - 1])} type="{kind}" pos="{num(p_CJ)}" '
            f'axis="{num(R_CJ @ np.asarray(model.axes[i]))}"{limits}/>')


def _geom(g, mesh_assets, pad) -> str:
    R, p = g.R_BG, g.p_BG
    if g.kind == "sphere":
        shape = f'type="sphere" size="{num(g.size[0])}"'
    elif g.kind == "box":
        shape = f'type="box" size="{num(0.5 * g.size)}"'
    elif g.kind in ("cylinder", "capsule"):
        shape = f'type="{g.kind}" size="{num((g.size[0], 0.5 * g.size[1]))}"'
    elif g.kind == "disc":
        shape = f'type="cylinder" size="{num((g.size[0], 0.5 * DISC_THICKNESS))}"'
    elif g.name in mesh_assets:
        shape = f'type="mesh" mesh={quoteattr(mesh_assets[g.name])}'
    else:
        box = g.bounding_box()
        if box is None:
            shape = 'type="sphere" size="0.01"'
        else:
            R, p, edges = box
            shape = f'type="box" size="{num(0.5 * np.maximum(edges, 1e-6))}"'
    contact = 'contype="1" conaffinity="1" group="0"' if g.role == "collision" else \
        'contype="0" conaffinity="0" group="1"'
    return f"{pad}<geom name={quoteattr(g.name)} {shape} {_pose(R, p)} {contact}/>"


def _inertial(model, i, pad) -> str:
    I = np.asarray(model.inertias[i])
    full = (I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2])
    return f'{pad}<inertial pos="{num(model.coms[i])}" mass="{num(model.masses[i])}" fullinertia="{num(full)}"/>'


def mjcf_text(model, mesh_files=None) -> str:
    """The MJCF of ``model`` (module docstring). ``mesh_files``: {geometry name: file name relative
    to the MJCF file} of the mesh geometries whose files were copied beside it."""
    folded = folded_bodies(model)
    children = _children(model)
    own = set(model.body_names)
    R0, p0 = model.placement_rotations[0], model.placement_translations[0]
    if model.base != "fixed" and not (np.array_equal(R0, np.eye(3)) and not np.any(p0)):
        raise ValueError(f"model {model.name!r}: its {model.base} base has a placement in the world (not the "
                         f"identity), which MJCF's base joints cannot hold")
    mesh_assets, assets = {}, []
    for g in model.geometries:
        f = (mesh_files or {}).get(g.name)
        if g.kind == "mesh" and f is not None and f.lower().endswith(MESH_FORMATS):
            mesh_assets[g.name] = f"mesh_{len(assets)}"
            assets.append(f'    <mesh name="{mesh_assets[g.name]}" file={quoteattr(f)} scale="{num(g.mesh_scale)}"/>')

    def body(i, depth, pending):
        """Body i (not folded) and its subtree; ``pending``: the folded ancestors (top first) whose
        joints it takes, with their placements."""
        pad = "  " * depth
        # H = P_f1 … P_fk P_i: body i in the MJCF parent, at q = 0
        chain = [*pending, i]
        Hs = []
        R, p = np.eye(3), np.zeros(3)
        for j in reversed(chain):  # Hs[k] = pose of body i in body chain[k]'s frame
            R, p = model.placement_rotations[j] @ R, model.placement_rotations[j] @ p + model.placement_translations[j]
            Hs.append((R, p))
        Hs = Hs[::-1]
        lines = [f"{pad}<body name={quoteattr(model.body_names[i])} {_pose(*Hs[0])}>"]
        if i == 0:
            names = base_joint_names(model)
            if model.base == "free":
                lines.append(f"{pad}  <freejoint name={quoteattr(names[0])}/>")
            elif model.base == "planar":
                lines += [f'{pad}  <joint name={quoteattr(names[0])} type="slide" axis="1 0 0"/>',
                          f'{pad}  <joint name={quoteattr(names[1])} type="slide" axis="0 1 0"/>',
                          f'{pad}  <joint name={quoteattr(names[2])} type="hinge" axis="0 0 1"/>']
        else:
            # the joint of chain[k] sits at that body's origin: in body i's frame, H_k⁻¹ · 0
            for k, j in enumerate(chain):
                Rk, pk = Hs[k + 1] if k + 1 < len(chain) else (np.eye(3), np.zeros(3))
                lines.append(_joint(model, j, Rk.T, -Rk.T @ pk, pad + "  "))
        lines.append(_inertial(model, i, pad + "  "))
        lines += [_geom(g, mesh_assets, pad + "  ") for g in model.geometries if g.body == i]
        for f, fname in enumerate(model.frame_names):
            if fname not in own and int(model.frame_bodies[f]) == i:
                lines.append(f"{pad}  <site name={quoteattr(fname)} "
                             f"{_pose(model.frame_rotations[f], model.frame_translations[f])}/>")
        for c in children[i]:
            stack = []
            while c in folded:  # a chain of folded bodies: each has one child
                stack.append(c)
                (c,) = children[c]
            lines += body(c, depth + 1, stack)
        return lines + [f"{pad}</body>"]

    head = [f"<mujoco model={quoteattr(model.name)}>",
            f"  <!-- written by locodyn from model {model.name!r}, base {model.base!r}"
            + (f"; bodies {sorted(model.body_names[i] for i in folded)} have no mass and are folded into their "
               f"child (their joints are the child's first joints)" if folded else "") + " -->",
            '  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>',
            f'  <option gravity="{num(model.gravity)}"/>']
    if assets:
        head += ["  <asset>", *assets, "  </asset>"]
    return "\n".join([*head, "  <worldbody>", *body(0, 2, []), "  </worldbody>", "</mujoco>", ""])


__all__ = ["MESH_FORMATS", "base_joint_names", "folded_bodies", "mjcf_text"]
