"""Builders of the built-in models: each turns its validated parameters (the values of its
JSON data file, after overrides) into a :class:`~locodyn.model.model.Model`.

The geometry of each model is described in its data file's "description" and in
:mod:`locodyn.model.builtin`; lengths in m, masses in kg, angles in rad, inertias from
:mod:`locodyn.model.builtin.shapes` (kg m², about each body's CoM, in its body frame). Every
body that has a solid gets that solid as a collision geometry (``model.geometries``): the same
radius, length and placement the inertia was computed from.
"""

from __future__ import annotations

from locodyn.errors import ModelError
from locodyn.model.builder import ModelBuilder
from locodyn.model.builtin import shapes
from locodyn.model.builtin.constrained import build_chaplygin_sleigh, build_four_bar, build_snakeboard, build_wheeled_snake
from locodyn.model.geometry import rotation_z_to
from locodyn.model.model import Model

import numpy as np

X_AXIS = (1.0, 0.0, 0.0)
Z_AXIS = (0.0, 0.0, 1.0)
#: frame of a cylinder along the body's x axis: the shape's z axis is the body's x
ALONG_X = rotation_z_to(X_AXIS)
#: frame of the eel's section cylinder: its x, y, z axes along the link's y, z, x (columns)
SECTION_ALONG_X = ((0.0, 0.0, 1.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0))


def build_snake3d(p: dict) -> Model:
    """N cylinders along x, head first (the base); joint k at the tail end of link k−1."""
    n, L, r = p["n_links"], p["link_length"], p["link_radius"]
    # m = ρ π r² L; the cylinder spans x ∈ [−L, 0] of its link frame
    mass = shapes.cylinder_mass(p["density"], r, L)
    inertia = shapes.cylinder_inertia(mass, r, L, X_AXIS)
    com = (-0.5 * L, 0.0, 0.0)
    limit = p["joint_limit"]
    axes = p["joint_axes"]
    b = ModelBuilder("snake3d", base="free", gravity=p["gravity"])
    b.add_base("link_0", mass=mass, com=com, inertia=inertia)
    for k in range(1, n):
        b.add_body(f"link_{k}", parent=f"link_{k - 1}", joint_name=f"joint_{k}", axis=axes[(k - 1) % len(axes)],
                   xyz=(-L, 0.0, 0.0), mass=mass, com=com, inertia=inertia, limits=(-limit, limit))
    for k in range(n):
        # the link's solid cylinder, centred at x = −L/2: it spans x ∈ [−L, 0]
        b.add_geometry(f"link_{k}", "cylinder", radius=r, length=L, xyz=com, rotation=ALONG_X)
    b.add_frame("head", body="link_0")
    b.add_frame("tail", body=f"link_{n - 1}", xyz=(-L, 0.0, 0.0))
    return b.build()


def build_snake_ground(p: dict) -> Model:
    """N capsules along x on the ground plane, head first (the base); yaw joints at the capsule
    junctions; link k spans x ∈ [−L, 0] of its frame, its capsule's cylinder x ∈ [−L + r, −r]."""
    n, L, r = p["n_links"], p["link_length"], p["link_radius"]
    if not L > 2.0 * r:
        raise ModelError(f"model 'snake_ground': link_length ({L} m) must exceed the capsule's diameter 2 x "
                         f"link_radius ({2.0 * r} m)")
    # m = ρ (π r² (L − 2r) + 4/3 π r³), the capsule centred at x = −L/2
    mass = p["density"] * shapes.capsule_volume(r, L - 2.0 * r)
    inertia = shapes.capsule_inertia(p["density"], r, L - 2.0 * r, X_AXIS)
    com = (-0.5 * L, 0.0, 0.0)
    limit = p["joint_limit"]
    b = ModelBuilder("snake_ground", base="free", gravity=p["gravity"])
    b.add_base("link_0", mass=mass, com=com, inertia=inertia)
    for k in range(1, n):
        b.add_body(f"link_{k}", parent=f"link_{k - 1}", joint_name=f"joint_{k}", axis=Z_AXIS, xyz=(-L, 0.0, 0.0),
                   mass=mass, com=com, inertia=inertia, limits=(-limit, limit))
    for k in range(n):
        b.add_geometry(f"link_{k}", "capsule", radius=r, length=L - 2.0 * r, xyz=com, rotation=ALONG_X)
    b.add_frame("head", body="link_0")
    b.add_frame("tail", body=f"link_{n - 1}", xyz=(-L, 0.0, 0.0))
    return b.build()


def build_arm7(p: dict) -> Model:
    """An upright chain of 8 cylinders along z (link_0 welded to the world), iiwa-like."""
    lengths, masses, radii = p["segment_lengths"], p["link_masses"], p["link_radii"]
    # link i: cylinder along z from its joint (z = 0) to the next joint (z = lengths[i])
    inertia = [shapes.cylinder_inertia(masses[i], radii[i], lengths[i], Z_AXIS) for i in range(8)]
    com = [(0.0, 0.0, 0.5 * lengths[i]) for i in range(8)]
    b = ModelBuilder("arm7", base="fixed", gravity=p["gravity"])
    b.add_base("link_0", mass=masses[0], com=com[0], inertia=inertia[0])
    for i in range(1, 8):
        limit = p["joint_limits"][i - 1]
        b.add_body(f"link_{i}", parent=f"link_{i - 1}", joint_name=f"joint_{i}", axis=p["joint_axes"][i - 1],
                   xyz=(0.0, 0.0, lengths[i - 1]), mass=masses[i], com=com[i], inertia=inertia[i],
                   limits=(-limit, limit))
    for i in range(8):
        # link i's cylinder along z, from its joint (z = 0) to the next (z = lengths[i])
        b.add_geometry(f"link_{i}", "cylinder", radius=radii[i], length=lengths[i], xyz=com[i])
    b.add_frame("tool", body="link_7", xyz=(0.0, 0.0, lengths[7]))
    return b.build()


def build_cat(p: dict) -> Model:
    """Front half (base, x ∈ [0, L]) and rear half (x ∈ [−L, 0]) joined at the waist."""
    L, r, m = p["half_length"], p["half_radius"], p["half_mass"]
    inertia = shapes.cylinder_inertia(m, r, L, X_AXIS)
    limits = (-p["waist_limit"], p["waist_limit"])
    bend, turn = p["waist_axes"]
    b = ModelBuilder("cat", base="free", gravity=p["gravity"])
    b.add_base("front", mass=m, com=(0.5 * L, 0.0, 0.0), inertia=inertia)
    if p["waist_dofs"] == 2:
        # universal waist: bend (massless spine) then turn, both at the waist point
        b.add_body("spine", parent="front", joint_name="bend", axis=bend, mass=0.0, limits=limits)
        b.add_body("rear", parent="spine", joint_name="turn", axis=turn,
                   mass=m, com=(-0.5 * L, 0.0, 0.0), inertia=inertia, limits=limits)
    else:
        b.add_body("rear", parent="front", joint_name="bend", axis=bend,
                   mass=m, com=(-0.5 * L, 0.0, 0.0), inertia=inertia, limits=limits)
    # the two halves' cylinders along x: front x ∈ [0, L], rear x ∈ [−L, 0] (the spine has none)
    b.add_geometry("front", "cylinder", radius=r, length=L, xyz=(0.5 * L, 0.0, 0.0), rotation=ALONG_X)
    b.add_geometry("rear", "cylinder", radius=r, length=L, xyz=(-0.5 * L, 0.0, 0.0), rotation=ALONG_X)
    b.add_frame("head", body="front", xyz=(L, 0.0, 0.0))
    b.add_frame("tail", body="rear", xyz=(-L, 0.0, 0.0))
    return b.build()


def build_satellite(p: dict) -> Model:
    """A box hub (base) with three discs spinning about its axes, off its centre."""
    b = ModelBuilder("satellite", base="free", gravity=p["gravity"])
    b.add_base("hub", mass=p["hub_mass"], inertia=shapes.box_inertia(p["hub_mass"], p["hub_size"]))
    b.add_geometry("hub", "box", size=p["hub_size"])
    m, r, h = p["rotor_mass"], p["rotor_radius"], p["rotor_thickness"]
    for name, xyz, axis in zip(("rotor_x", "rotor_y", "rotor_z"), p["rotor_positions"], p["rotor_axes"]):
        b.add_body(name, parent="hub", axis=axis, xyz=xyz, mass=m,
                   inertia=shapes.disc_inertia(m, r, h, axis))
        # the rotor: a cylinder of thickness h along its spin axis, a flat disc when h = 0
        if h > 0.0:
            b.add_geometry(name, "cylinder", radius=r, length=h, rotation=rotation_z_to(axis))
        else:
            b.add_geometry(name, "disc", radius=r, rotation=rotation_z_to(axis))
    return b.build()


def build_purcell(p: dict) -> Model:
    """Purcell's swimmer: the middle link (planar base, x ∈ [−L/2, L/2]) and two outer links
    on revolute joints about z at its ends (front x ∈ [0, L], rear x ∈ [−L, 0] of their frames)."""
    L, r = p["link_length"], p["link_radius"]
    # m = ρ π r² L, the solid cylinder's inertia about its CoM (axis x)
    mass = shapes.cylinder_mass(p["density"], r, L)
    inertia = shapes.cylinder_inertia(mass, r, L, X_AXIS)
    limits = (-p["joint_limit"], p["joint_limit"])
    b = ModelBuilder("purcell", base="planar", gravity=p["gravity"])
    b.add_base("middle", mass=mass, inertia=inertia)
    b.add_body("front", parent="middle", joint_name="front", axis=Z_AXIS, xyz=(0.5 * L, 0.0, 0.0), mass=mass,
               com=(0.5 * L, 0.0, 0.0), inertia=inertia, limits=limits)
    b.add_body("rear", parent="middle", joint_name="rear", axis=Z_AXIS, xyz=(-0.5 * L, 0.0, 0.0), mass=mass,
               com=(-0.5 * L, 0.0, 0.0), inertia=inertia, limits=limits)
    # each link's cylinder along x, centred on its CoM
    for name, x in (("middle", 0.0), ("front", 0.5 * L), ("rear", -0.5 * L)):
        b.add_geometry(name, "cylinder", radius=r, length=L, xyz=(x, 0.0, 0.0), rotation=ALONG_X)
    b.add_frame("head", body="front", xyz=(L, 0.0, 0.0))
    b.add_frame("tail", body="rear", xyz=(-L, 0.0, 0.0))
    return b.build()


def elliptic_cylinder_inertia(mass: float, a: float, b: float, length: float) -> np.ndarray:
    """Inertia (3, 3) about the CoM of a homogeneous solid elliptic cylinder along x, semi-axes a
    along y and b along z (m): diag(m (a² + b²)/4, m (b²/4 + L²/12), m (a²/4 + L²/12)) (kg m²);
    a = b is the circular cylinder of :func:`shapes.cylinder_inertia`."""
    return mass * np.diag([(a * a + b * b) / 4.0, b * b / 4.0 + length**2 / 12.0, a * a / 4.0 + length**2 / 12.0])


def build_eel(p: dict) -> Model:
    """N elliptic links along x, head first (the base); yaw joints at the link junctions; the
    added mass of the elliptic sections when fluid_density > 0."""
    n, L, a, b = p["n_links"], p["link_length"], p["half_width"], p["half_height"]
    # m = ρ π a b L, the elliptic cylinder spanning x ∈ [−L, 0] of its link frame
    mass = p["density"] * np.pi * a * b * L
    inertia = elliptic_cylinder_inertia(mass, a, b, L)
    com = (-0.5 * L, 0.0, 0.0)
    limit = p["joint_limit"]
    bld = ModelBuilder("eel", base="planar" if p["planar"] else "free", gravity=p["gravity"])
    bld.add_base("link_0", mass=mass, com=com, inertia=inertia)
    for k in range(1, n):
        bld.add_body(f"link_{k}", parent=f"link_{k - 1}", joint_name=f"joint_{k}", axis=Z_AXIS, xyz=(-L, 0.0, 0.0),
                     mass=mass, com=com, inertia=inertia, limits=(-limit, limit))
    for k in range(n):
        # the envelope cylinder of the elliptic section; its frame's x, y along the link's y, z
        bld.add_geometry(f"link_{k}", "cylinder", radius=max(a, b), length=L, xyz=com, rotation=SECTION_ALONG_X)
    bld.add_frame("head", body="link_0")
    bld.add_frame("tail", body=f"link_{n - 1}", xyz=(-L, 0.0, 0.0))
    model = bld.build()
    if p["fluid_density"] > 0.0:
        from locodyn.fluid.sections import immerse_sections  # the fluid package imports no model code

        model = immerse_sections(model, p["fluid_density"], {name: (a, b) for name in model.body_names})
    return model


#: model name → builder (the data file is ``<name>.json`` next to this module).
BUILDERS = {
    "arm7": build_arm7,
    "cat": build_cat,
    "chaplygin_sleigh": build_chaplygin_sleigh,
    "eel": build_eel,
    "four_bar": build_four_bar,
    "purcell": build_purcell,
    "satellite": build_satellite,
    "snake3d": build_snake3d,
    "snake_ground": build_snake_ground,
    "snakeboard": build_snakeboard,
    "wheeled_snake": build_wheeled_snake,
}

__all__ = ["BUILDERS", "build_arm7", "build_cat", "build_eel", "build_purcell", "build_satellite", "build_snake3d",
           "build_snake_ground"]
