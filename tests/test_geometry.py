"""Body geometry through the builder: the Geometry records, the flat arrays of the Model for
the kernels, immutability, the errors of a bad shape, and the mesh readers (their bounding boxes
against the vertices written)."""

import dataclasses
import os

import numpy as np
import pytest

import locodyn as ld
from locodyn import Geometry, ModelBuilder, ModelError
from locodyn.lie import so3
from locodyn.model import geometry

#: float64 identities (a rotation's columns, sums of a few terms).
EXACT_TOL = 1e-12
#: vertices stored as text with 9 significant digits.
TEXT_TOL = 1e-9


def _builder():
    b = ModelBuilder("shapes", base="free")
    b.add_base("hull", mass=2.0, inertia=np.diag([0.1, 0.2, 0.25]))
    b.add_body("wheel", parent="hull", axis=(0, 1, 0), xyz=(0.3, 0.2, 0.0), mass=0.5, inertia=np.diag([1e-3, 2e-3, 1e-3]))
    return b


def test_every_kind_through_the_builder():
    b = _builder()
    b.add_geometry("hull", "box", size=(0.6, 0.4, 0.2), name="shell")
    b.add_geometry("hull", "sphere", radius=0.05, xyz=(0.3, 0, 0.1), role="visual")
    b.add_geometry("hull", "capsule", radius=0.04, length=0.5, rpy=(0, np.pi / 2, 0))
    b.add_geometry("wheel", "disc", radius=0.1, rotation=geometry.rotation_z_to((0, 1, 0)))
    b.add_geometry("wheel", "cylinder", radius=0.1, length=0.02, xyz=(0, 0.01, 0), rotation=geometry.rotation_z_to((0, 1, 0)))
    model = b.build()
    shell, lamp, capsule, disc, tyre = model.geometries
    assert [g.kind for g in model.geometries] == ["box", "sphere", "capsule", "disc", "cylinder"]
    assert [g.role for g in model.geometries] == ["collision", "visual", "collision", "collision", "collision"]
    assert [g.name for g in model.geometries] == ["shell", "hull_visual_0", "hull_collision_1", "wheel_collision_0",
                                                  "wheel_collision_1"]
    assert [g.body for g in model.geometries] == [0, 0, 0, 1, 1]
    assert (lamp.radius, capsule.radius, capsule.length, tyre.length) == (0.05, 0.04, 0.5, 0.02)
    np.testing.assert_array_equal(shell.size, [0.6, 0.4, 0.2])
    np.testing.assert_array_equal(lamp.p_BG, [0.3, 0, 0.1])
    np.testing.assert_allclose(capsule.R_BG, so3.rpy_to_matrix(0, np.pi / 2, 0), rtol=0, atol=EXACT_TOL)
    np.testing.assert_allclose(disc.R_BG[:, 2], [0, 1, 0], rtol=0, atol=EXACT_TOL)  # the disc's normal: the axle
    with pytest.raises(AttributeError, match="a box has no radius"):
        shell.radius
    # bounding boxes (edges in G): a capsule's is L + 2 r long, a disc's flat
    edges = {g.kind: g.bounding_box()[2] for g in model.geometries}
    np.testing.assert_allclose(edges["sphere"], [0.1, 0.1, 0.1], rtol=0, atol=EXACT_TOL)
    np.testing.assert_allclose(edges["capsule"], [0.08, 0.08, 0.58], rtol=0, atol=EXACT_TOL)
    np.testing.assert_allclose(edges["disc"], [0.2, 0.2, 0.0], rtol=0, atol=EXACT_TOL)
    np.testing.assert_allclose(edges["cylinder"], [0.2, 0.2, 0.02], rtol=0, atol=EXACT_TOL)
    np.testing.assert_allclose(edges["box"], [0.6, 0.4, 0.2], rtol=0, atol=EXACT_TOL)
    # the flat arrays, one row per geometry, in the documented layout
    np.testing.assert_array_equal(model.geom_bodies, [0, 0, 0, 1, 1])
    np.testing.assert_array_equal(model.geom_kinds, [geometry.BOX, geometry.SPHERE, geometry.CAPSULE, geometry.DISC,
                                                     geometry.CYLINDER])
    assert (geometry.SPHERE, geometry.BOX, geometry.CYLINDER, geometry.CAPSULE, geometry.DISC, geometry.MESH) == \
        (0, 1, 2, 3, 4, 5)
    np.testing.assert_array_equal(model.geom_roles, [0, 1, 0, 0, 0])
    np.testing.assert_array_equal(model.geom_sizes, [[0.6, 0.4, 0.2], [0.05, 0, 0], [0.04, 0.5, 0], [0.1, 0, 0],
                                                     [0.1, 0.02, 0]])
    np.testing.assert_array_equal(model.geom_translations[1], [0.3, 0, 0.1])
    np.testing.assert_array_equal(model.geom_rotations[2], capsule.R_BG)
    assert model.geom_bodies.dtype == np.int64 and model.geom_kinds.dtype == np.int64
    assert model.geom_rotations.shape == (5, 3, 3) and model.geom_sizes.dtype == np.float64


def test_models_without_shapes_have_empty_arrays():
    model = _builder().build()
    assert model.geometries == ()
    assert model.geom_bodies.shape == (0,) and model.geom_rotations.shape == (0, 3, 3)
    assert model.geom_translations.shape == (0, 3) and model.geom_sizes.shape == (0, 3)


def test_the_model_and_its_geometry_stay_immutable():
    b = _builder()
    b.add_geometry("hull", "sphere", radius=0.1)
    model = b.build()
    with pytest.raises(dataclasses.FrozenInstanceError):
        model.geometries = ()
    with pytest.raises(dataclasses.FrozenInstanceError):
        model.geometries[0].body = 1
    for array in (model.geom_bodies, model.geom_kinds, model.geom_roles, model.geom_rotations,
                  model.geom_translations, model.geom_sizes, model.geometries[0].R_BG, model.geometries[0].p_BG,
                  model.geometries[0].size):
        with pytest.raises(ValueError, match="read-only"):
            array[...] = 0
    # a model built from another keeps the shapes (dataclasses.replace, as a later with_... will)
    other = dataclasses.replace(model, name="copy")
    assert other.geometries == model.geometries and other.geom_sizes[0, 0] == 0.1


BUILDER_BAD = [
    ("negative_radius", dict(kind="sphere", radius=-0.1), ["geometry of body 'hull'", "radius", "> 0", "-0.1"]),
    ("zero_length", dict(kind="cylinder", radius=0.1, length=0.0), ["length", "> 0", "0.0"]),
    ("nan_radius", dict(kind="disc", radius=float("nan")), ["radius", "finite"]),
    ("box_edges", dict(kind="box", size=(0.1, 0.2)), ["size", "3 box edges"]),
    ("box_zero_edge", dict(kind="box", size=(0.1, 0.0, 0.2)), ["size[1]", "> 0"]),
    ("unknown_kind", dict(kind="cone", radius=0.1), ["unknown geometry kind 'cone'", "capsule"]),
    ("unknown_role", dict(kind="sphere", radius=0.1, role="contact"), ["role", "'contact'", "visual"]),
    ("radius_of_a_box", dict(kind="box", size=(1, 1, 1), radius=0.1), ["a box takes ['size']", "radius"]),
    ("missing_length", dict(kind="capsule", radius=0.1), ["a capsule needs its length"]),
    ("mesh_without_file", dict(kind="mesh"), ["a mesh needs its file name"]),
    ("bad_xyz", dict(kind="sphere", radius=0.1, xyz=(0, 0)), ["xyz", "3 finite numbers"]),
    ("bad_rotation", dict(kind="sphere", radius=0.1, rotation=np.diag([1.0, 1.0, -1.0])), ["rotation matrix"]),
    ("unknown_body", dict(kind="sphere", radius=0.1, body="fin"), ["unknown body 'fin'", "'hull'"]),
]


@pytest.mark.parametrize("kwargs, fragments", [c[1:] for c in BUILDER_BAD], ids=[c[0] for c in BUILDER_BAD])
def test_bad_geometry_in_the_builder(kwargs, fragments):
    kwargs = dict(kwargs)
    body = kwargs.pop("body", "hull")
    kind = kwargs.pop("kind")
    with pytest.raises(ModelError) as info:
        _builder().add_geometry(body, kind, **kwargs)
    for fragment in fragments:
        assert fragment in str(info.value), (fragment, str(info.value))


def test_a_named_geometry_is_named_in_its_error():
    with pytest.raises(ModelError, match="geometry 'fender' on body 'wheel': radius must be"):
        _builder().add_geometry("wheel", "sphere", radius=0.0, name="fender")


def test_rotation_z_to_is_a_rotation_onto_the_axis(rng):
    for axis in [*rng.normal(size=(20, 3)), (0, 0, 1), (0, 0, -1), (0, 0, -1 + 1e-15), (1, 0, 0), (0, -3, 0)]:
        R = geometry.rotation_z_to(axis)
        np.testing.assert_allclose(R.T @ R, np.eye(3), rtol=0, atol=EXACT_TOL)
        assert np.linalg.det(R) == pytest.approx(1.0, abs=EXACT_TOL)
        np.testing.assert_allclose(R[:, 2], np.asarray(axis) / np.linalg.norm(axis), rtol=0, atol=EXACT_TOL)


# --- mesh files ----------------------------------------------------------------------------

VERTICES = np.array([[0.1, -0.2, 0.3], [1.5, 0.25, -0.75], [-0.5, 2.0, 0.0], [0.2, 0.3, 1.25]])


def test_ascii_stl_and_obj_bounds(tmp_path):
    stl = tmp_path / "part.STL"
    facets = "".join(f"facet normal 0 0 1\n outer loop\n" + "".join(f"  vertex {x:.9g} {y:.9g} {z:.9g}\n" for x, y, z in tri)
                     + " endloop\nendfacet\n" for tri in (VERTICES[:3], VERTICES[1:]))
    stl.write_text(f"solid part\n{facets}endsolid part\n")
    obj = tmp_path / "part.obj"
    obj.write_text("# a few vertices\n" + "".join(f"v {x} {y} {z}\n" for x, y, z in VERTICES) + "vn 0 0 1\nf 1 2 3\n")
    scale = np.array([0.001, -2.0, 1.0])
    for path in (stl, obj):
        bounds, note = geometry.mesh_bounds(str(path), scale)
        scaled = VERTICES * scale
        np.testing.assert_allclose(bounds, [scaled.min(axis=0), scaled.max(axis=0)], rtol=0, atol=TEXT_TOL)
        assert note == ""


def test_mesh_bounds_say_why_not(tmp_path):
    dae = tmp_path / "part.dae"
    dae.write_text("<COLLADA/>")
    bounds, note = geometry.mesh_bounds(str(dae), np.ones(3))
    assert bounds is None and ".dae files are not read" in note and ".stl/.obj are" in note
    empty = tmp_path / "empty.stl"
    empty.write_text("solid nothing\nendsolid nothing\n")
    bounds, note = geometry.mesh_bounds(str(empty), np.ones(3))
    assert bounds is None and "no finite vertex" in note


def test_mesh_references_resolve_like_a_ros_package(tmp_path):
    pkg = tmp_path / "ws" / "src" / "robot_description"
    (pkg / "meshes").mkdir(parents=True)
    (pkg / "urdf").mkdir()
    mesh = pkg / "meshes" / "arm.stl"
    mesh.write_text("solid a\nendsolid a\n")
    urdf_dir = str(pkg / "urdf")
    expected = os.path.normpath(str(mesh))
    assert geometry.resolve_mesh("package://robot_description/meshes/arm.stl", urdf_dir) == expected
    assert geometry.resolve_mesh("package://robot_description/meshes/arm.stl", str(tmp_path / "ws" / "src")) == expected
    assert geometry.resolve_mesh("../meshes/arm.stl", urdf_dir) == expected
    assert geometry.resolve_mesh(f"file://{mesh}", "/") == expected
    assert geometry.resolve_mesh(str(mesh), "/") == expected
    assert geometry.resolve_mesh("package://other_package/meshes/arm.stl", urdf_dir) is None
    assert geometry.resolve_mesh("meshes/arm.stl", urdf_dir) is None


def test_a_mesh_through_the_builder(tmp_path):
    obj = tmp_path / "fin.obj"
    obj.write_text("".join(f"v {x} {y} {z}\n" for x, y, z in VERTICES))
    b = _builder()
    b.add_geometry("hull", "mesh", mesh=str(obj), mesh_scale=(2, 2, 2), xyz=(1, 0, 0), role="visual")
    (g,) = b.build().geometries
    assert isinstance(g, Geometry) and g.kind == "mesh" and g.mesh_path == str(obj)
    np.testing.assert_allclose(g.size, 2 * (VERTICES.max(axis=0) - VERTICES.min(axis=0)), rtol=0, atol=EXACT_TOL)
    R, centre, edges = g.bounding_box()
    np.testing.assert_allclose(centre, [1, 0, 0] + (VERTICES.max(axis=0) + VERTICES.min(axis=0)), rtol=0, atol=EXACT_TOL)
    with pytest.raises(ModelError, match="mesh scale must be 3 finite non-zero factors"):
        _builder().add_geometry("hull", "mesh", mesh=str(obj), mesh_scale=(1, 0, 1))


def test_geometry_is_exported():
    assert ld.Geometry is Geometry
