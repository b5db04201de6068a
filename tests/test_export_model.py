"""``locodyn export MODEL --format urdf|mjcf``: the URDF read back by load_urdf is the same model
(round trip), the MJCF loaded in MuJoCo has locodyn's M(q) and bias forces (an independent
oracle), and the command's bad inputs and atomic folder."""

from __future__ import annotations

import os

import numpy as np
import pytest

import locodyn as ld
from locodyn.cli import main
from locodyn.lie import so3
from locodyn.model.export_files import export_model
from locodyn.model.write_mjcf import mjcf_text
from locodyn.model.write_urdf import urdf_text
from random_urdf import random_urdf
from test_urdf_geometry import write_binary_stl

#: a URDF round trip changes a number by its decimal repr (exact) and rpy ↔ R (a few ulps)
ROUNDTRIP_TOL = 1e-12
#: MuJoCo's M(q) and bias forces against locodyn's, relative to max(1, |locodyn's|) (measured
#: at most 3.7e-15 over 20 states of each model: MuJoCo diagonalises the inertias, normalises
#: the quaternions)
MUJOCO_TOL = 1e-9
#: random states drawn per model
STATES = 3
BUILTINS = ("snake3d", "arm7", "cat", "satellite", "purcell")
RANDOM = [("free", 0), ("fixed", 1), ("planar", 2), ("free", 3)]


@pytest.fixture(scope="module")
def random_trees(tmp_path_factory):
    """Random URDF trees with shapes (tests/random_urdf.py), one per (base, seed) of RANDOM."""
    folder = tmp_path_factory.mktemp("trees")
    out = {}
    for base, seed in RANDOM:
        path = folder / f"tree{seed}.urdf"
        path.write_text(random_urdf(np.random.default_rng(seed), 9, geometry=True, name=f"tree{seed}"))
        out[(base, seed)] = ld.load_urdf(path, base=base)
    return out


def _models(random_trees):
    return [ld.load(n) for n in BUILTINS] + list(random_trees.values())


# --- URDF: the round trip -----------------------------------------------------------------------


def _roundtrip(model, tmp_path):
    path = tmp_path / f"{model.name}.urdf"
    path.write_text(urdf_text(model))
    return ld.load_urdf(path, base=model.base, gravity=model.gravity)


def assert_same_model(a, b, rng):
    """The same bodies, joints, inertias, placements, axes, limits, frames (by name), shapes (by
    name) and M(q) at random q, to ROUNDTRIP_TOL."""
    assert (b.name, b.base, b.body_names, b.joint_names) == (a.name, a.base, a.body_names, a.joint_names)
    assert np.array_equal(a.parents, b.parents) and np.array_equal(a.joint_types, b.joint_types)
    for field in ("masses", "coms", "inertias", "placement_rotations", "placement_translations", "axes",
                  "q_lower", "q_upper"):
        err = np.abs(np.asarray(getattr(a, field)) - np.asarray(getattr(b, field))).max()
        assert err <= ROUNDTRIP_TOL, f"{a.name}: {field} differs by {err:.3g}"
    frames = {n: (f, R, p) for n, f, R, p in zip(b.frame_names, b.frame_bodies, b.frame_rotations,
                                                   b.frame_translations)}
    assert sorted(frames) == sorted(a.frame_names)
    for n, f, R, p in zip(a.frame_names, a.frame_bodies, a.frame_rotations, a.frame_translations):
        assert frames[n][0] == f, n
        assert max(np.abs(frames[n][1] - R).max(), np.abs(frames[n][2] - p).max()) <= ROUNDTRIP_TOL, n
    shapes = {g.name: g for g in b.geometries}
    assert sorted(shapes) == sorted(g.name for g in a.geometries)
    for g in a.geometries:
        h = shapes[g.name]
        assert (h.kind, h.role, h.body, h.mesh_scale is None) == (g.kind, g.role, g.body, g.mesh_scale is None)
        err = max(np.abs(h.R_BG - g.R_BG).max(), np.abs(h.p_BG - g.p_BG).max(), np.abs(h.size - g.size).max())
        assert err <= ROUNDTRIP_TOL, f"{a.name}: shape {g.name} differs by {err:.3g}"
    for _ in range(STATES):
        q = a.random_configuration(rng)
        M = ld.crba(a, q)
        err = np.abs(ld.crba(b, q) - M).max() / max(1.0, np.abs(M).max())
        assert err <= ROUNDTRIP_TOL, f"{a.name}: M(q) differs by {err:.3g}"


def test_urdf_round_trip_of_builtins_and_random_trees(random_trees, tmp_path, rng):
    for model in _models(random_trees):
        assert_same_model(model, _roundtrip(model, tmp_path), rng)


def test_urdf_of_a_free_base_says_how_to_load_it(tmp_path):
    text = urdf_text(ld.load("snake3d"))
    assert "base 'free'" in text and "base='free'" in text and "floating" in text
    assert "<joint" in text and 'type="floating"' not in text


# --- MJCF: MuJoCo as the oracle -----------------------------------------------------------------


# the coordinate map (free base: MuJoCo's world-frame linear velocity R V; planar: R(θ) (Vx, Vy))
# is locodyn.verify.mujoco_dynamics's, which `locodyn verify` prints: one copy of it
from locodyn.verify import mujoco_dynamics  # noqa: E402


def test_mjcf_in_mujoco_has_locodyns_mass_matrix_and_bias(random_trees, rng):
    mujoco = pytest.importorskip("mujoco")
    for model in _models(random_trees):
        mm = mujoco.MjModel.from_xml_string(mjcf_text(model))
        assert mm.nv == model.nv and mm.nq == model.nq
        for _ in range(STATES):
            q, v = model.random_configuration(rng), rng.normal(size=model.nv)
            M, b = mujoco_dynamics(model, mm, q, v)
            M0, b0 = ld.crba(model, q), ld.nonlinear_effects(model, q, v)
            err_M = np.abs(M - M0).max() / max(1.0, np.abs(M0).max())
            err_b = np.abs(b - b0).max() / max(1.0, np.abs(b0).max())
            assert err_M <= MUJOCO_TOL, f"{model.name}: MuJoCo's M(q) differs by {err_M:.3g}"
            assert err_b <= MUJOCO_TOL, f"{model.name}: MuJoCo's bias differs by {err_b:.3g}"


def test_mjcf_shapes_and_sites_in_mujoco(random_trees):
    mujoco = pytest.importorskip("mujoco")
    for model in _models(random_trees):
        mm = mujoco.MjModel.from_xml_string(mjcf_text(model))
        assert mm.ngeom == len(model.geometries)
        half = {"sphere": lambda s: s[:1], "box": lambda s: s / 2, "cylinder": lambda s: (s[0], s[1] / 2),
                "capsule": lambda s: (s[0], s[1] / 2)}
        for g in model.geometries:
            k = mm.geom(g.name)
            np.testing.assert_allclose(k.size[:len(half[g.kind](g.size))], half[g.kind](g.size), rtol=0,
                                       atol=ROUNDTRIP_TOL)
        own = set(model.body_names)
        assert mm.nsite == sum(1 for n in model.frame_names if n not in own)


def test_massless_chain_folded_into_its_child_keeps_the_dynamics(rng):
    # hub → two massless bodies in a chain (placed, turned) → a massive arm → a massless joint → a
    # tip: each massless body is folded into its first massive descendant (the cat's spine, and
    # harder: the cat's spine sits at its child's origin)
    mujoco = pytest.importorskip("mujoco")
    b = ld.ModelBuilder("gimbals", base="free")
    b.add_base("hub", mass=2.0, com=(0.01, 0, 0), inertia=np.diag([0.1, 0.2, 0.15]))
    chain = [("g1", "hub", (0.2, 0.1, 0.0), (0.3, 0.0, 0.2), (0, 0, 1), 0.0),
             ("g2", "g1", (0.0, 0.15, 0.05), (0.0, 0.4, -0.3), (1, 0, 0), 0.0),
             ("arm", "g2", (0.1, 0.0, 0.2), (0.2, -0.1, 0.5), (0, 1, 0), 1.0),
             ("wrist", "arm", (0.3, 0.0, 0.0), (0.0, 0.0, 0.7), (0, 0, 1), 0.0),
             ("tip", "wrist", (0.05, 0.02, 0.0), (0.5, 0.1, 0.0), (0, 1, 0), 0.3)]
    for name, parent, xyz, angles, axis, m in chain:
        b.add_body(name, parent=parent, joint="revolute", axis=axis, xyz=xyz, rotation=so3.rpy_to_matrix(*angles),
                   mass=m, com=(0.05, 0.01, 0) if m else (0, 0, 0), inertia=np.diag([0.01, 0.02, 0.015]) * m)
    model = b.build()
    text = mjcf_text(model)
    assert "['g1', 'g2', 'wrist']" in text
    mm = mujoco.MjModel.from_xml_string(text)
    assert mm.nbody == 1 + 3 and mm.nv == model.nv
    for _ in range(STATES):
        q, v = model.random_configuration(rng), rng.normal(size=model.nv)
        M, bias = mujoco_dynamics(model, mm, q, v)
        M0, b0 = ld.crba(model, q), ld.nonlinear_effects(model, q, v)
        assert np.abs(M - M0).max() / max(1.0, np.abs(M0).max()) <= MUJOCO_TOL
        assert np.abs(bias - b0).max() / max(1.0, np.abs(b0).max()) <= MUJOCO_TOL


def test_massless_body_that_cannot_fold_is_refused(tmp_path):
    b = ld.ModelBuilder("forked", base="free")
    b.add_base("hub", mass=1.0, com=(0, 0, 0), inertia=np.eye(3) * 0.1)
    b.add_body("joint_only", parent="hub", joint="revolute", axis=(0, 0, 1), mass=0.0, com=(0, 0, 0),
               inertia=np.zeros((3, 3)))
    for k in range(2):
        b.add_body(f"leg{k}", parent="joint_only", joint="revolute", axis=(0, 1, 0), xyz=(0.3, 0.1 * k, 0),
                   mass=1.0, com=(0.1, 0, 0), inertia=np.eye(3) * 0.01)
    with pytest.raises(ValueError, match=r"body 'joint_only' moves and has no mass.*\(it has 2 children\)"):
        mjcf_text(b.build())


# --- meshes -------------------------------------------------------------------------------------


def test_mesh_files_travel_with_the_export(tmp_path, rng):
    mujoco = pytest.importorskip("mujoco")
    (tmp_path / "src" / "meshes").mkdir(parents=True)
    write_binary_stl(tmp_path / "src" / "meshes" / "box.stl")
    inertial = ('<inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>'
                '</inertial>')
    (tmp_path / "src" / "robot.urdf").write_text(
        f'<robot name="meshy"><link name="a">{inertial}<collision><origin xyz="0.1 0 0" rpy="0 0.3 0"/>'
        f'<geometry><mesh filename="meshes/box.stl" scale="0.5 1 2"/></geometry></collision></link>'
        f'<link name="b">{inertial}</link><joint name="j" type="revolute"><parent link="a"/><child link="b"/>'
        f'<axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint></robot>')
    model = ld.load_urdf(tmp_path / "src" / "robot.urdf")
    for fmt in ("urdf", "mjcf"):
        out = tmp_path / fmt
        export_model(model, out, fmt)
        assert sorted(os.listdir(out / "meshes")) == ["box.stl"]
    back = ld.load_urdf(tmp_path / "urdf" / "meshy.urdf")
    assert_same_model(model, back, rng)
    assert back.geometries[0].mesh == "meshes/box.stl" and back.geometries[0].mesh_bounds is not None
    mm = mujoco.MjModel.from_xml_path(str(tmp_path / "mjcf" / "meshy.xml"))
    assert mm.nmesh == 1 and int(mm.geom_type[0]) == mujoco.mjtGeom.mjGEOM_MESH


# --- the command ---------------------------------------------------------------------------------


def test_cli_export_urdf_and_mjcf(capsys, tmp_path):
    for fmt, file in (("urdf", "snake3d.urdf"), ("mjcf", "snake3d.xml")):
        out = tmp_path / fmt
        assert main(["export", "snake3d", "--format", fmt, "--out", str(out)]) == 0
        assert sorted(os.listdir(out)) == ["README.md", file]
        assert f"({fmt}) into {out}" in capsys.readouterr().out
        # again: an earlier export is replaced whole
        assert main(["export", "snake3d", "--format", fmt, "--out", str(out), "--param", "n_links=4"]) == 0
        assert "joint_4" not in (out / file).read_text()
    assert ld.load_urdf(tmp_path / "urdf" / "snake3d.urdf").nbodies == 4


@pytest.mark.parametrize("args, message", [
    (["export", "snake3d", "--format", "sdf"], "argument --format: invalid choice: 'sdf'"),
    (["export", "kitten", "--format", "urdf"], "unknown model 'kitten'"),
    (["export", "nothere.urdf", "--format", "mjcf"], "nothere.urdf: no such file"),
])
def test_cli_bad_input_exits_2_and_writes_nothing(capsys, tmp_path, args, message):
    out = tmp_path / "deep" / "out"
    assert main([*args, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("locodyn: error: ") and message in err, err
    assert os.listdir(tmp_path) == []


def test_cli_refuses_a_foreign_folder_and_a_failed_write_leaves_nothing(capsys, tmp_path, monkeypatch):
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("keep")
    assert main(["export", "cat", "--format", "urdf", "--out", str(foreign)]) == 2
    assert "neither empty nor an earlier locodyn export" in capsys.readouterr().err
    assert os.listdir(foreign) == ["notes.txt"]
    # a write that fails half-way leaves no folder and no temporary one
    import locodyn.model.export_files as ef

    def broken(*a, **k):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(ef, "_readme", broken)
    assert main(["export", "cat", "--format", "mjcf", "--out", str(tmp_path / "a" / "b")]) == 2
    assert "No space left on device" in capsys.readouterr().err
    assert sorted(os.listdir(tmp_path)) == ["mine"]
