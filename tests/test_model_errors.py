"""Malformed models give a clear ModelError (file, element, what is wrong), and URDF fixed
joints merge into their parent body exactly as Pinocchio merges them."""

import numpy as np
import pytest

import locodyn
from locodyn import ModelBuilder, ModelError, load_urdf
from random_urdf import random_urdf

#: Exact float64 identities (masses, mass matrices, poses) against Pinocchio.
PIN_TOL = 1e-9

INERTIA = 'ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"'
LIMIT = '<limit lower="-1" upper="1" effort="1" velocity="1"/>'


def link(name, mass="1", inertia=INERTIA, origin=""):
    return f'<link name="{name}"><inertial>{origin}<mass value="{mass}"/><inertia {inertia}/></inertial></link>'


def joint(name, parent, child, jtype="revolute", body='<axis xyz="0 0 1"/>'):
    return (f'<joint name="{name}" type="{jtype}"><parent link="{parent}"/><child link="{child}"/>'
            f'{body}{LIMIT}</joint>')


def robot(*parts):
    return '<robot name="bad">' + "".join(parts) + "</robot>"


CHAIN = (link("pelvis"), link("thigh"))  # two valid links for the joint cases

# (case id, URDF text, fragments the message must contain besides the file path)
URDF_CASES = [
    ("negative_mass", robot(link("pelvis"), link("thigh", mass="-2.5"), joint("hip", "pelvis", "thigh")),
     ["link 'thigh'", "mass", "-2.5"]),
    ("missing_mass", robot(link("pelvis"), f'<link name="thigh"><inertial><inertia {INERTIA}/></inertial></link>',
                           joint("hip", "pelvis", "thigh")),
     ["link 'thigh'", "missing <mass>"]),
    ("empty_inertial", robot('<link name="pelvis"><inertial/></link>'), ["link 'pelvis'", "missing <mass>"]),
    ("mass_without_value", robot(f'<link name="pelvis"><inertial><mass/><inertia {INERTIA}/></inertial></link>'),
     ["link 'pelvis'", "<mass>", "'value'"]),
    ("missing_inertia", robot('<link name="pelvis"><inertial><mass value="1"/></inertial></link>'),
     ["link 'pelvis'", "missing <inertia>"]),
    ("missing_inertia_component", robot(link("pelvis", inertia='iyy="1" izz="1" ixy="0" ixz="0" iyz="0"')),
     ["link 'pelvis'", "'ixx'"]),
    ("inertia_not_positive_definite",
     robot(link("pelvis", inertia='ixx="-0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"')),
     ["link 'pelvis'", "positive", "-0.1"]),
    ("unknown_joint_type", robot(*CHAIN, joint("hip", "pelvis", "thigh", jtype="ball")),
     ["joint 'hip'", "'ball'", "revolute"]),
    ("missing_joint_type", robot(*CHAIN, '<joint name="hip"><parent link="pelvis"/><child link="thigh"/></joint>'),
     ["joint 'hip'", "'type'"]),
    ("missing_parent", robot(*CHAIN, '<joint name="hip" type="fixed"><child link="thigh"/></joint>'),
     ["joint 'hip'", "<parent"]),
    ("missing_child", robot(*CHAIN, '<joint name="hip" type="fixed"><parent link="pelvis"/></joint>'),
     ["joint 'hip'", "<child"]),
    ("undefined_parent_link", robot(*CHAIN, joint("hip", "torso", "thigh")),
     ["joint 'hip'", "'torso'", "not defined"]),
    ("undefined_child_link", robot(*CHAIN, joint("hip", "pelvis", "shin")),
     ["joint 'hip'", "'shin'", "not defined"]),
    ("cycle", robot(*CHAIN, joint("hip", "pelvis", "thigh"), joint("back", "thigh", "pelvis")),
     ["'hip'", "'back'", "'pelvis'", "'thigh'", "cycle"]),
    ("cycle_off_the_root", robot(link("root"), *CHAIN, joint("hip", "pelvis", "thigh"),
                                 joint("back", "thigh", "pelvis")),
     ["'hip'", "'back'", "cycle"]),
    ("self_loop", robot(link("root"), link("thigh"), joint("hip", "thigh", "thigh")),
     ["joint 'hip'", "'thigh'", "same link"]),
    ("two_parents", robot(link("pelvis"), link("thigh"), link("shin"), joint("hip", "pelvis", "thigh"),
                          joint("knee", "thigh", "shin"), joint("loop", "pelvis", "shin")),
     ["joint 'loop'", "'shin'", "already has a parent joint 'knee'"]),
    ("several_roots", robot(link("pelvis"), link("thigh"), link("arm"), joint("hip", "pelvis", "thigh")),
     ["'pelvis'", "'arm'", "several root links"]),
    ("unparsable_origin", robot(*CHAIN, joint("hip", "pelvis", "thigh",
                                              body='<origin xyz="0 0.1 half"/><axis xyz="0 0 1"/>')),
     ["joint 'hip'", "<origin>", "'xyz'", "'0 0.1 half'", "3 numbers"]),
    ("wrong_count", robot(*CHAIN, joint("hip", "pelvis", "thigh", body='<origin rpy="0 1"/><axis xyz="0 0 1"/>')),
     ["joint 'hip'", "'rpy'", "3 finite numbers", "'0 1'"]),
    ("unparsable_mass", robot(link("pelvis", mass="heavy")), ["link 'pelvis'", "<mass>", "'heavy'"]),
    ("non_finite_inertia", robot(link("pelvis", inertia='ixx="nan" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"')),
     ["link 'pelvis'", "'ixx'", "'nan'"]),
    ("unparsable_limit", robot(*CHAIN, '<joint name="hip" type="revolute"><parent link="pelvis"/>'
                                       '<child link="thigh"/><limit lower="-1" upper="one"/></joint>'),
     ["joint 'hip'", "<limit>", "'upper'", "'one'"]),
    ("zero_axis", robot(*CHAIN, joint("hip", "pelvis", "thigh", body='<axis xyz="0 0 0"/>')),
     ["joint 'hip'", "<axis>", "non-zero", "[0.0, 0.0, 0.0]"]),
    ("duplicate_link", robot(link("pelvis"), link("pelvis")), ["link 'pelvis'", "defined twice"]),
    ("duplicate_joint", robot(link("pelvis"), link("thigh"), link("shin"), joint("hip", "pelvis", "thigh"),
                              joint("hip", "thigh", "shin")),
     ["joint 'hip'", "defined twice"]),
    ("nameless_link", robot('<link/>'), ["<link>", "'name'"]),
    ("no_link", robot(), ["<robot>", "no <link>"]),
    ("not_xml", "this is a mesh, not XML <<", ["not a valid XML file"]),
    ("empty_file", "", ["not a valid XML file"]),
    ("not_a_robot", '<sdf version="1.6"><model name="m"/></sdf>', ["<sdf>", "<robot>"]),
]


# repairable with strict=False (tests/test_urdf_inertia.py), a ModelError with strict=True
STRICT_CASES = [
    ("inertia_triangle_inequality",
     robot(link("pelvis", inertia='ixx="0.1" iyy="0.1" izz="0.5" ixy="0" ixz="0" iyz="0"')),
     ["link 'pelvis'", "triangle inequality", "0.5", "strict=True"]),
    ("inertia_a_hair_negative",
     robot(link("pelvis", inertia='ixx="-1e-5" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"')),
     ["link 'pelvis'", "positive", "-1e-05", "strict=True"]),
    ("massless_with_inertia", robot(link("pelvis"), link("tip", mass="0"), joint("weld", "pelvis", "tip", "fixed")),
     ["link 'tip'", "massless", "strict=True"]),
]


def _assert_model_error(tmp_path, text, fragments, strict):
    path = tmp_path / "broken.urdf"
    path.write_text(text)
    with pytest.raises(ModelError) as info:
        load_urdf(path, strict=strict)
    message = str(info.value)
    assert message.startswith(f"{path}: ")
    for fragment in fragments:
        assert fragment in message, (fragment, message)
    assert "\n" not in message


@pytest.mark.parametrize("strict", [False, True])
@pytest.mark.parametrize("text, fragments", [c[1:] for c in URDF_CASES], ids=[c[0] for c in URDF_CASES])
def test_malformed_urdf(tmp_path, text, fragments, strict):
    """Really broken input is a ModelError whatever ``strict``."""
    _assert_model_error(tmp_path, text, fragments, strict)


@pytest.mark.parametrize("text, fragments", [c[1:] for c in STRICT_CASES], ids=[c[0] for c in STRICT_CASES])
def test_strict_refuses_what_it_would_repair(tmp_path, text, fragments):
    _assert_model_error(tmp_path, text, fragments, strict=True)


def test_missing_file(tmp_path):
    path = tmp_path / "nowhere" / "robot.urdf"
    with pytest.raises(ModelError, match="no such file") as info:
        load_urdf(path)
    assert str(path) in str(info.value)


def test_directory_is_not_a_file(tmp_path):
    with pytest.raises(ModelError, match="is a directory") as info:
        load_urdf(tmp_path)
    assert str(tmp_path) in str(info.value)


def test_bad_base_argument(tmp_path):
    path = tmp_path / "ok.urdf"
    path.write_text(robot(link("pelvis")))
    with pytest.raises(ModelError) as info:
        load_urdf(path, base="flying")
    assert str(path) in str(info.value) and "'flying'" in str(info.value) and "planar" in str(info.value)


# --- builder errors -----------------------------------------------------------------------


def _builder(strict=True):
    b = ModelBuilder("toy", base="fixed", strict=strict)
    b.add_base("support", mass=1.0, inertia=np.eye(3) * 0.1)
    return b


BUILDER_CASES = [
    ("negative_mass", dict(mass=-1.5), ["body 'arm'", "mass", "-1.5"]),
    ("mass_not_a_number", dict(mass="heavy"), ["body 'arm'", "mass", "'heavy'"]),
    ("zero_axis", dict(mass=1.0, axis=(0, 0, 0)), ["body 'arm'", "axis", "[0.0, 0.0, 0.0]"]),
    ("short_axis", dict(mass=1.0, axis=(0, 1)), ["body 'arm'", "axis", "3-vector", "[0.0, 1.0]"]),
    ("axis_not_numbers", dict(mass=1.0, axis="z"), ["body 'arm'", "axis", "'z'"]),
    ("unknown_parent", dict(mass=1.0, parent="shoulder"), ["body 'arm'", "unknown body 'shoulder'", "'support'"]),
    ("unknown_joint_type", dict(mass=1.0, joint="ball"), ["body 'arm'", "'ball'", "revolute"]),
    ("bad_xyz", dict(mass=1.0, xyz=(1.0, 2.0)), ["body 'arm'", "xyz", "3 finite numbers"]),
    ("bad_rpy", dict(mass=1.0, rpy=(0.0, float("nan"), 0.0)), ["body 'arm'", "rpy", "nan"]),
    ("not_a_rotation", dict(mass=1.0, rotation=np.diag([1.0, 1.0, -1.0])), ["body 'arm'", "rotation matrix"]),
    ("bad_com", dict(mass=1.0, com=(0.0,)), ["body 'arm'", "com", "3 finite numbers"]),
    ("bad_inertia_shape", dict(mass=1.0, inertia=np.eye(2)), ["body 'arm'", "3×3"]),
    ("asymmetric_inertia", dict(mass=1.0, inertia=np.array([[1.0, 0.5, 0], [0, 1.0, 0], [0, 0, 1.0]])),
     ["body 'arm'", "symmetric"]),
    ("massless_with_inertia", dict(mass=0.0, inertia=np.eye(3)), ["body 'arm'", "massless", "strict=True"]),
    ("triangle_inequality", dict(mass=1.0, inertia=np.diag([0.1, 0.1, 0.3])), ["body 'arm'", "triangle", "0.3"]),
    ("indefinite_inertia", dict(mass=1.0, inertia=np.diag([-0.05, 0.1, 0.1])), ["body 'arm'", "positive", "-0.05"]),
    ("limits_reversed", dict(mass=1.0, limits=(1.0, -1.0)), ["body 'arm'", "lower ≤ upper", "(1.0, -1.0)"]),
    ("limits_not_a_pair", dict(mass=1.0, limits=(1.0,)), ["body 'arm'", "limits", "2 finite numbers"]),
]


@pytest.mark.parametrize("kwargs, fragments", [c[1:] for c in BUILDER_CASES], ids=[c[0] for c in BUILDER_CASES])
def test_builder_errors(kwargs, fragments):
    kwargs = {"parent": "support", **kwargs}
    with pytest.raises(ModelError) as info:
        _builder().add_body("arm", **kwargs)
    for fragment in fragments:
        assert fragment in str(info.value), (fragment, str(info.value))


def test_builder_duplicate_body_names():
    b = _builder()
    b.add_body("arm", parent="support", mass=1.0)
    with pytest.raises(ModelError, match="body 'arm': a body of that name already exists"):
        b.add_body("arm", parent="support", mass=1.0)
    with pytest.raises(ModelError, match="body 'support': a body of that name already exists"):
        b.add_body("support", parent="arm", mass=1.0)


def test_builder_duplicate_frame_and_joint_names():
    b = _builder()
    b.add_body("arm", parent="support", joint_name="j", mass=1.0)
    b.add_body("hand", parent="arm", joint_name="j", mass=1.0)
    with pytest.raises(ModelError, match=r"joint names must be unique, repeated: \['j'\]"):
        b.build()
    b = _builder()
    b.add_frame("support", body="support")
    with pytest.raises(ModelError, match=r"frame names must be unique, repeated: \['support'\]"):
        b.build()


def test_builder_order_and_base():
    with pytest.raises(ModelError, match="base must be one of .*'flying'"):
        ModelBuilder("toy", base="flying")
    with pytest.raises(ModelError, match="add the base first"):
        ModelBuilder("toy").add_body("arm", parent="support", mass=1.0)
    with pytest.raises(ModelError, match="the base must be the first body"):
        _builder().add_base("second", mass=1.0)
    with pytest.raises(ModelError, match="frame 'tip': unknown body 'hand'"):
        _builder().add_frame("tip", body="hand")


# --- fixed joints merge into the parent body, as in Pinocchio ----------------------------

# Fixed joints hanging from the root, from a moving body, in a chain (flange → tool), and moving
# bodies hanging from merged links (finger on the tool, slider on the sensor).
FIXED_URDF = """<robot name="merged">
 <link name="base"><inertial><origin xyz="0.1 0 0" rpy="0.3 0 0"/><mass value="3"/>
  <inertia ixx="0.3" iyy="0.2" izz="0.25" ixy="0.01" ixz="0" iyz="0.02"/></inertial></link>
 <link name="sensor"><inertial><origin xyz="0 0.05 0.02" rpy="0 0.4 0.1"/><mass value="0.4"/>
  <inertia ixx="0.002" iyy="0.003" izz="0.004" ixy="0" ixz="0.0005" iyz="0"/></inertial></link>
 <link name="link1"><inertial><origin xyz="0 0 -0.2"/><mass value="1.2"/>
  <inertia ixx="0.02" iyy="0.02" izz="0.005" ixy="0" ixz="0" iyz="0"/></inertial></link>
 <link name="flange"><inertial><origin xyz="0.01 0 0"/><mass value="0.3"/>
  <inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
 <link name="tool"/>
 <link name="finger"><inertial><origin xyz="0 0.03 0"/><mass value="0.1"/>
  <inertia ixx="0.0001" iyy="0.0001" izz="0.0001" ixy="0" ixz="0" iyz="0"/></inertial></link>
 <link name="slider"><inertial><mass value="0.7"/>
  <inertia ixx="0.004" iyy="0.005" izz="0.006" ixy="0" ixz="0" iyz="0"/></inertial></link>
 <joint name="mount" type="fixed"><parent link="base"/><child link="sensor"/>
  <origin xyz="0.2 -0.1 0.3" rpy="0.5 -0.2 1.0"/></joint>
 <joint name="shoulder" type="revolute"><parent link="base"/><child link="link1"/>
  <origin xyz="0 0.2 0" rpy="0 0.3 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
 <joint name="weld" type="fixed"><parent link="link1"/><child link="flange"/>
  <origin xyz="0 0 -0.4" rpy="0.2 0.1 -0.3"/></joint>
 <joint name="adapter" type="fixed"><parent link="flange"/><child link="tool"/>
  <origin xyz="0.05 0 -0.02" rpy="0 0 0.7"/></joint>
 <joint name="grip" type="revolute"><parent link="tool"/><child link="finger"/>
  <origin xyz="0 0 -0.05" rpy="0.1 0 0"/><axis xyz="1 0 0"/>
  <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
 <joint name="rail" type="prismatic"><parent link="sensor"/><child link="slider"/>
  <origin xyz="0.1 0 0"/><axis xyz="0.6 0 0.8"/><limit lower="-0.5" upper="0.5" effort="1" velocity="1"/></joint>
</robot>"""
FIXED_CHILDREN = {"sensor", "flange", "tool"}


def _pinocchio_maps(model, pm):
    """qmap, vmap: locodyn q[k] is Pinocchio's q[qmap[k]], v[k] is Pinocchio's v[vmap[k]]."""
    qmap = np.empty(model.nq, dtype=int)
    vmap = np.empty(model.nv, dtype=int)
    if model.base == "free":
        qmap[:7] = [0, 1, 2, 6, 3, 4, 5]  # (p, w, x, y, z) → Pinocchio's (p, x, y, z, w)
        vmap[:6] = np.arange(6)
    for name in model.joint_names:
        j = pm.joints[pm.getJointId(name)]
        qmap[model.joint_q_index(name)] = j.idx_q
        vmap[model.joint_v_index(name)] = j.idx_v
    return qmap, vmap


def _check_against_pinocchio(tmp_path, xml, base, merged_links, seed):
    pin = pytest.importorskip("pinocchio")
    path = tmp_path / "merged.urdf"
    path.write_text(xml)
    model = load_urdf(path, base=base)
    pm = pin.buildModelFromXML(xml, pin.JointModelFreeFlyer()) if base == "free" else pin.buildModelFromXML(xml)
    pd = pm.createData()

    assert set(model.frame_names) - set(model.body_names) == set(merged_links)
    assert model.nv == pm.nv and model.nq == pm.nq
    # Pinocchio keeps the inertia welded to the world (fixed base) in inertias[0], the universe
    assert abs(model.total_mass - sum(I.mass for I in pm.inertias)) < PIN_TOL

    qmap, vmap = _pinocchio_maps(model, pm)
    assert sorted(vmap) == list(range(pm.nv))
    rng = np.random.default_rng(seed)
    for _ in range(3):
        q = model.random_configuration(rng)
        q_pin = np.empty(pm.nq)
        q_pin[qmap] = q
        M_pin = pin.crba(pm, pd, q_pin)
        M_pin = np.triu(M_pin) + np.triu(M_pin, 1).T  # Pinocchio fills the upper triangle
        assert np.abs(locodyn.crba(model, q) - M_pin[np.ix_(vmap, vmap)]).max() < PIN_TOL
        pin.framesForwardKinematics(pm, pd, q_pin)
        for name in merged_links:
            W_H_F = pd.oMf[pm.getFrameId(name, pin.FrameType.BODY)].homogeneous
            assert np.abs(locodyn.frame_pose(model, q, name) - W_H_F).max() < PIN_TOL, name


@pytest.mark.parametrize("base", ["fixed", "free"])
def test_fixed_joints_merge_like_pinocchio(tmp_path, base):
    _check_against_pinocchio(tmp_path, FIXED_URDF, base, FIXED_CHILDREN, seed=1)
    model = load_urdf(tmp_path / "merged.urdf", base=base)
    parent = {model.body_names[i]: model.body_names[p] for i, p in enumerate(model.parents) if p >= 0}
    assert parent == {"link1": "base", "finger": "link1", "slider": "base"}  # merged links are no bodies
    assert set(model.joint_names) == {"shoulder", "grip", "rail"}


@pytest.mark.parametrize("base, fixed_fraction, seed", [("fixed", 0.5, 3), ("free", 0.5, 4), ("free", 1.0, 5)])
def test_random_fixed_joints_merge_like_pinocchio(tmp_path, base, fixed_fraction, seed):
    rng = np.random.default_rng(seed)
    xml = random_urdf(rng, 9, fixed_fraction=fixed_fraction)
    fixed_children = {f"link{k}" for k in range(1, 9) if f'name="joint{k}" type="fixed"' in xml}
    assert fixed_children  # the case is not vacuous
    _check_against_pinocchio(tmp_path, xml, base, fixed_children, seed)
