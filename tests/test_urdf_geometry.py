"""URDF <collision> and <visual> shapes: placements in the body frames after fixed-joint merging
against Pinocchio's GeometryModel (``buildGeomFromUrdf``) and MuJoCo's geoms of the same files,
mesh bounding boxes against coal's, and every bad-geometry error (file, link, element)."""

import struct

import numpy as np
import pytest

import locodyn as ld
from locodyn import ModelError, load_urdf
from random_urdf import random_urdf

pin = pytest.importorskip("pinocchio")

#: placements and sizes: float64 compositions of a few rotations, against the oracles' own.
PLACEMENT_TOL = 1e-12
#: world poses of the shapes at a random q (forward kinematics through up to 9 joints).
POSE_TOL = 1e-9
#: sizes read back from MuJoCo (its half sizes, float64) and bounds of STL vertices (float32).
SIZE_TOL = 1e-12
LIMIT = '<limit lower="-1" upper="1" effort="1" velocity="1"/>'
INERTIAL = ('<inertial><origin xyz="0.01 0.02 -0.03"/><mass value="{m}"/>'
            '<inertia ixx="0.01" iyy="0.012" izz="0.014" ixy="0" ixz="0" iyz="0"/></inertial>')


def _shape(kind, a, b, c):
    return {"box": f'<box size="{a} {b} {c}"/>', "cylinder": f'<cylinder radius="{a}" length="{b}"/>',
            "sphere": f'<sphere radius="{a}"/>'}[kind]


def _element(tag, name, kind, sizes, xyz, rpy):
    return (f'<{tag} name="{name}"><origin xyz="{xyz}" rpy="{rpy}"/><geometry>{_shape(kind, *sizes)}</geometry>'
            f'</{tag}>')


# A moving chain with fixed joints hanging from the root, from a moving body, in a chain (flange →
# tool), each link with shapes of distinct sizes at rotated origins (every size differs, so that
# the shapes can be matched across libraries by kind and size).
MERGED = f"""<robot name="shapes">
 <link name="base">{INERTIAL.format(m=3)}
  {_element("collision", "base_box", "box", (0.31, 0.21, 0.11), "0.05 0 0.02", "0.1 0.2 0.3")}
  {_element("visual", "base_look", "sphere", (0.17, 0, 0), "0 0 0.1", "0 0 0")}</link>
 <link name="sensor">{INERTIAL.format(m=0.4)}
  {_element("collision", "sensor_can", "cylinder", (0.023, 0.061, 0), "0.01 0.02 0.03", "0.4 -0.1 0.7")}</link>
 <link name="link1">{INERTIAL.format(m=1.2)}
  {_element("collision", "link1_rod", "cylinder", (0.041, 0.39, 0), "0 0 -0.2", "0 0 0")}
  {_element("collision", "link1_knob", "sphere", (0.052, 0, 0), "0 0.03 -0.4", "0.3 0.2 0.1")}</link>
 <link name="flange">{INERTIAL.format(m=0.3)}
  {_element("collision", "flange_plate", "box", (0.083, 0.084, 0.012), "0 0 0.005", "0 0 0.9")}</link>
 <link name="tool">{INERTIAL.format(m=0.2)}
  {_element("collision", "tool_tip", "sphere", (0.0123, 0, 0), "0.02 0 -0.07", "0 0 0")}
  {_element("visual", "tool_look", "cylinder", (0.0134, 0.07, 0), "0 0 -0.035", "1.2 0 0")}</link>
 <link name="finger">{INERTIAL.format(m=0.1)}
  {_element("collision", "finger_pad", "box", (0.021, 0.032, 0.043), "0 0.03 0", "-0.3 0.5 0.2")}</link>
 <joint name="mount" type="fixed"><parent link="base"/><child link="sensor"/>
  <origin xyz="0.2 -0.1 0.3" rpy="0.5 -0.2 1.0"/></joint>
 <joint name="shoulder" type="revolute"><parent link="base"/><child link="link1"/>
  <origin xyz="0 0.2 0" rpy="0 0.3 0"/><axis xyz="0 1 0"/>{LIMIT}</joint>
 <joint name="weld" type="fixed"><parent link="link1"/><child link="flange"/>
  <origin xyz="0 0 -0.4" rpy="0.2 0.1 -0.3"/></joint>
 <joint name="adapter" type="fixed"><parent link="flange"/><child link="tool"/>
  <origin xyz="0.05 0 -0.02" rpy="0 0 0.7"/></joint>
 <joint name="grip" type="revolute"><parent link="tool"/><child link="finger"/>
  <origin xyz="0 0 -0.05" rpy="0.1 0 0"/><axis xyz="1 0 0"/>{LIMIT}</joint>
</robot>"""


def _write(tmp_path, text, name="shapes.urdf"):
    path = tmp_path / name
    path.write_text(text)
    return path


def _pin_size(obj):
    g = obj.geometry
    name = type(g).__name__
    if name == "Box":
        return "box", 2 * np.asarray(g.halfSide)
    if name == "Cylinder":
        return "cylinder", np.array([g.radius, 2 * g.halfLength, 0.0])
    if name == "Sphere":
        return "sphere", np.array([g.radius, 0.0, 0.0])
    raise AssertionError(name)


def _body_of_pinocchio_joint(model, pm, joint_id):
    if joint_id == 0 or (model.base == "free" and joint_id == 1):
        return 0  # the universe (fixed base) or the root free flyer: the root link's frame
    return model.body_index(model.body_names[model.joint_names.index(pm.names[joint_id]) + 1])


def _check_against_pinocchio(model, xml, path, rng):
    pm = pin.buildModelFromXML(xml, pin.JointModelFreeFlyer()) if model.base == "free" else pin.buildModelFromXML(xml)
    pd = pm.createData()
    for role, gtype in (("collision", pin.GeometryType.COLLISION), ("visual", pin.GeometryType.VISUAL)):
        gm = pin.buildGeomFromUrdf(pm, str(path), gtype)
        gd = gm.createData()
        ours = [g for g in model.geometries if g.role == role]
        assert len(ours) == gm.ngeoms
        # Pinocchio names its objects <link>_<k>: match on the link and the rank within it
        by_link = {}
        for g in ours:
            by_link.setdefault(g.link, []).append(g)
        for obj in gm.geometryObjects:
            link, _, k = obj.name.rpartition("_")
            g = by_link[link][int(k)]
            kind, size = _pin_size(obj)
            assert g.kind == kind
            np.testing.assert_allclose(g.size, size, rtol=0, atol=PLACEMENT_TOL)
            assert g.body == _body_of_pinocchio_joint(model, pm, obj.parentJoint), (g.name, obj.parentJoint)
            np.testing.assert_allclose(g.R_BG, obj.placement.rotation, rtol=0, atol=PLACEMENT_TOL)
            np.testing.assert_allclose(g.p_BG, obj.placement.translation, rtol=0, atol=PLACEMENT_TOL)
        # and in the world at random configurations: W_H_B · B_H_G against updateGeometryPlacements
        for _ in range(2):
            q = model.random_configuration(rng)
            q_pin = np.concatenate([q[:3], q[4:7], q[3:4], q[7:]]) if model.base == "free" else q
            pin.forwardKinematics(pm, pd, q_pin)
            pin.updateGeometryPlacements(pm, pd, gm, gd)
            W_H_B = ld.forward_kinematics(model, q)
            for obj, placement in zip(gm.geometryObjects, gd.oMg):
                link, _, k = obj.name.rpartition("_")
                g = by_link[link][int(k)]
                B_H_G = np.eye(4)
                B_H_G[:3, :3], B_H_G[:3, 3] = g.R_BG, g.p_BG
                np.testing.assert_allclose(W_H_B[g.body] @ B_H_G, placement.homogeneous, rtol=0, atol=POSE_TOL)


@pytest.mark.parametrize("base", ["fixed", "free"])
def test_merged_shapes_match_pinocchio(tmp_path, base, rng):
    path = _write(tmp_path, MERGED)
    model = load_urdf(path, base=base)
    assert model.body_names == ("base", "link1", "finger")
    # the shapes of the merged links are on their moving parents, named after their own link
    on = {g.name: (model.body_names[g.body], g.link) for g in model.geometries}
    assert on["sensor_can"] == ("base", "sensor") and on["tool_tip"] == ("link1", "tool")
    assert on["flange_plate"] == ("link1", "flange") and on["finger_pad"] == ("finger", "finger")
    _check_against_pinocchio(model, MERGED, path, rng)


@pytest.mark.parametrize("base, seed", [("fixed", 1), ("free", 2), ("free", 3)])
def test_random_trees_shapes_match_pinocchio(tmp_path, base, seed):
    rng = np.random.default_rng(seed)
    xml = random_urdf(rng, 9, fixed_fraction=0.45, geometry=True)
    path = _write(tmp_path, xml)
    model = load_urdf(path, base=base)
    assert len(model.geometries) > 5 and model.nbodies < 9  # some shapes went through merging
    _check_against_pinocchio(model, xml, path, rng)


def test_merged_shapes_match_mujoco(tmp_path):
    mujoco = pytest.importorskip("mujoco")
    path = _write(tmp_path, MERGED)
    model = load_urdf(path, base="fixed")
    mj = mujoco.MjModel.from_xml_path(str(path))  # fuses the fixed links, drops visuals by default
    collision = [g for g in model.geometries if g.role == "collision"]
    assert mj.ngeom == len(collision)
    kinds = {mujoco.mjtGeom.mjGEOM_BOX: "box", mujoco.mjtGeom.mjGEOM_CYLINDER: "cylinder",
             mujoco.mjtGeom.mjGEOM_SPHERE: "sphere"}
    for k in range(mj.ngeom):
        kind = kinds[int(mj.geom_type[k])]
        half = mj.geom_size[k]
        size = {"box": 2 * half, "cylinder": np.array([half[0], 2 * half[1], 0.0]),
                "sphere": np.array([half[0], 0.0, 0.0])}[kind]
        match = [g for g in collision if g.kind == kind and np.allclose(g.size, size, rtol=0, atol=SIZE_TOL)]
        assert len(match) == 1, (kind, size)
        g = match[0]
        body = mujoco.mj_id2name(mj, mujoco.mjtObj.mjOBJ_BODY, int(mj.geom_bodyid[k]))
        assert (model.body_names[g.body] if g.body > 0 else "world") == body
        R = np.empty(9)
        mujoco.mju_quat2Mat(R, mj.geom_quat[k])
        np.testing.assert_allclose(g.R_BG, R.reshape(3, 3), rtol=0, atol=1e-7)  # MuJoCo's quaternion is normalised
        np.testing.assert_allclose(g.p_BG, mj.geom_pos[k], rtol=0, atol=PLACEMENT_TOL)


# --- meshes --------------------------------------------------------------------------------

BOX_LO, BOX_HI = np.array([-0.1, 0.2, -0.3]), np.array([0.4, 0.5, 0.1])


def _box_triangles():
    corners = np.array([[x, y, z] for x in (BOX_LO[0], BOX_HI[0]) for y in (BOX_LO[1], BOX_HI[1])
                        for z in (BOX_LO[2], BOX_HI[2])])
    faces = [(0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5), (0, 4, 5), (0, 5, 1), (2, 3, 7), (2, 7, 6), (0, 2, 6),
             (0, 6, 4), (1, 5, 7), (1, 7, 3)]
    return corners[np.array(faces)]


def write_binary_stl(path):
    tri = _box_triangles()
    with open(path, "wb") as fh:
        fh.write(b"\0" * 80 + struct.pack("<I", len(tri)))
        for t in tri:
            fh.write(struct.pack("<3f", 0, 0, 0) + b"".join(struct.pack("<3f", *v) for v in t) + b"\0\0")


def test_mesh_reference_scale_and_bounds_match_coal(tmp_path):
    package = tmp_path / "robo"
    (package / "meshes").mkdir(parents=True)
    (package / "urdf").mkdir()
    write_binary_stl(package / "meshes" / "box.stl")
    scale = (2.0, -1.0, 0.5)  # a negative factor mirrors
    xml = (f'<robot name="r"><link name="a">{INERTIAL.format(m=1)}<collision><origin xyz="0.1 0 0" rpy="0 0 0.5"/>'
           f'<geometry><mesh filename="package://robo/meshes/box.stl" scale="{" ".join(map(str, scale))}"/></geometry>'
           f'</collision><visual><geometry><mesh filename="../meshes/box.stl"/></geometry></visual>'
           f'<visual><geometry><mesh filename="package://robo/meshes/missing.dae"/></geometry></visual></link></robot>')
    path = _write(package / "urdf", xml, "r.urdf")
    model = load_urdf(path)
    collision, visual, missing = model.geometries
    assert collision.mesh == "package://robo/meshes/box.stl"
    assert collision.mesh_path == str(package / "meshes" / "box.stl") == visual.mesh_path
    np.testing.assert_array_equal(collision.mesh_scale, scale)
    np.testing.assert_array_equal(visual.mesh_scale, [1.0, 1.0, 1.0])
    # the oracle: coal's bounding box of the mesh Pinocchio loads with the same scale
    pm = pin.buildModelFromXML(xml)
    gm = pin.buildGeomFromUrdf(pm, str(path), pin.GeometryType.COLLISION, package_dirs=[str(tmp_path)])
    geometry = gm.geometryObjects[0].geometry
    geometry.computeLocalAABB()
    lo, hi = geometry.aabb_local.min_, geometry.aabb_local.max_
    np.testing.assert_allclose(collision.mesh_bounds, [lo, hi], rtol=0, atol=SIZE_TOL)
    np.testing.assert_allclose(collision.size, hi - lo, rtol=0, atol=SIZE_TOL)
    # and the vertices written, to float32: unscaled for the visual
    np.testing.assert_allclose(visual.mesh_bounds, [BOX_LO, BOX_HI], rtol=1e-7)
    # the flat arrays give the kernels the bounding box, placed at its centre
    i = model.geometries.index(collision)
    np.testing.assert_allclose(model.geom_translations[i],
                               collision.p_BG + collision.R_BG @ (0.5 * (lo + hi)), rtol=0, atol=SIZE_TOL)
    np.testing.assert_allclose(model.geom_sizes[i], hi - lo, rtol=0, atol=SIZE_TOL)
    assert missing.mesh_path is None and missing.mesh_bounds is None and "file not found" in missing.mesh_note
    np.testing.assert_array_equal(model.geom_sizes[2], [0.0, 0.0, 0.0])


def test_capsule_is_read(tmp_path):
    path = _write(tmp_path, f'<robot name="c"><link name="a">{INERTIAL.format(m=1)}<collision><origin xyz="0 0 0.2"/>'
                            f'<geometry><capsule radius="0.05" length="0.3"/></geometry></collision></link></robot>')
    (g,) = load_urdf(path).geometries
    assert g.kind == "capsule" and (g.radius, g.length) == (0.05, 0.3)
    np.testing.assert_allclose(g.bounding_box()[2], [0.1, 0.1, 0.4], rtol=0, atol=SIZE_TOL)  # L + 2 r


# --- bad geometry ----------------------------------------------------------------------------


def _link_with(element):
    return f'<robot name="bad"><link name="base">{INERTIAL.format(m=1)}</link><link name="hand">{element}</link>' \
           f'<joint name="wrist" type="fixed"><parent link="base"/><child link="hand"/></joint></robot>'


def _collision(geometry, name=""):
    attr = f' name="{name}"' if name else ""
    return f"<collision{attr}>{geometry}</collision>"


BAD = [
    ("negative_radius", _collision('<geometry><sphere radius="-0.1"/></geometry>'),
     ["link 'hand'", "<collision> #1", "<sphere>", "radius", "> 0", "-0.1"]),
    ("zero_length", _collision('<geometry><cylinder radius="0.1" length="0"/></geometry>', "can"),
     ["link 'hand'", "<collision name='can'>", "<cylinder>", "length", "> 0", "0.0"]),
    ("zero_box_edge", "<visual><geometry><box size='0.1 0 0.2'/></geometry></visual>",
     ["link 'hand'", "<visual> #1", "<box>", "size[1]", "> 0"]),
    ("box_two_numbers", _collision('<geometry><box size="0.1 0.2"/></geometry>'),
     ["link 'hand'", "<box>", "'size'", "3 finite numbers", "'0.1 0.2'"]),
    ("radius_not_a_number", _collision('<geometry><sphere radius="big"/></geometry>'),
     ["link 'hand'", "<sphere>", "'radius'", "'big'"]),
    ("missing_radius", _collision('<geometry><cylinder length="0.2"/></geometry>'),
     ["link 'hand'", "<cylinder>", "missing attribute 'radius'"]),
    ("missing_filename", _collision('<geometry><mesh scale="1 1 1"/></geometry>'),
     ["link 'hand'", "<mesh>", "missing attribute 'filename'"]),
    ("zero_mesh_scale", _collision('<geometry><mesh filename="a.stl" scale="1 0 1"/></geometry>'),
     ["link 'hand'", "<mesh>", "scale", "non-zero"]),
    ("unknown_shape", _collision('<geometry><cone radius="0.1" length="0.2"/></geometry>'),
     ["link 'hand'", "<cone>", "unknown shape element", "cylinder"]),
    ("missing_geometry", _collision('<origin xyz="0 0 0"/>'), ["link 'hand'", "<collision> #1", "missing <geometry>"]),
    ("empty_geometry", _collision("<geometry/>"), ["link 'hand'", "<geometry>", "expected one shape element", "none"]),
    ("two_shapes", _collision('<geometry><sphere radius="0.1"/><box size="1 1 1"/></geometry>'),
     ["link 'hand'", "<geometry>", "expected one shape element", "'sphere', 'box'"]),
    ("bad_origin", _collision('<origin xyz="0 0"/><geometry><sphere radius="0.1"/></geometry>'),
     ["link 'hand'", "<collision> #1 <origin>", "'xyz'", "3 finite numbers"]),
]


@pytest.mark.parametrize("element, fragments", [c[1:] for c in BAD], ids=[c[0] for c in BAD])
def test_bad_geometry(tmp_path, element, fragments):
    path = _write(tmp_path, _link_with(element), "bad.urdf")
    with pytest.raises(ModelError) as info:
        load_urdf(path)
    message = str(info.value)
    assert message.startswith(f"{path}: "), message
    for fragment in fragments:
        assert fragment in message, (fragment, message)
