"""load_urdf(..., mimic="couple"): a URDF <mimic> element as a Coupling constraint.

A two-finger gripper whose right finger mimics the left one (multiplier −1, offset 0.1 rad),
driven by a torque on the left finger under gravity: simulated with the model's couplings, the
right finger follows q_r = −q_l + 0.1 along the run (the projection keeps it to round-off), and the
left finger's motion equals the closed form of the coupled system (one dof, the pair's inertia
about the common axis); by default (mimic="independent") the fingers are independent.
"""

from __future__ import annotations

import numpy as np
import pytest

import locodyn as ld
from locodyn.constraints import Coupling

#: the coupled coordinates along the run: kept by the projection after each step
COUPLING_TOL = 1e-12
#: RK4 at dt = 1e-3 on a smooth 1-dof motion, against its closed form
CLOSED_FORM_TOL = 1e-9

GRIPPER = """<robot name="gripper">
  <link name="palm"><inertial><mass value="1.0"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="left"><inertial><origin xyz="0.05 0 0"/><mass value="0.2"/><inertia ixx="1e-4" iyy="2e-4" izz="3e-4" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="right"><inertial><origin xyz="0.05 0 0"/><mass value="0.3"/><inertia ixx="1e-4" iyy="2e-4" izz="2.5e-4" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="left_joint" type="revolute"><parent link="palm"/><child link="left"/><origin xyz="0 0.02 0"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="right_joint" type="revolute"><parent link="palm"/><child link="right"/><origin xyz="0 -0.02 0"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>MIMIC</joint>
</robot>
"""


def _write(tmp_path, mimic='<mimic joint="left_joint" multiplier="-1" offset="0.1"/>'):
    path = tmp_path / "gripper.urdf"
    path.write_text(GRIPPER.replace("MIMIC", mimic))
    return path


def test_mimic_becomes_a_coupling(tmp_path):
    path = _write(tmp_path)
    assert ld.load_urdf(path, base="fixed").couplings == ()
    model = ld.load_urdf(path, base="fixed", mimic="couple")
    assert model.couplings == (Coupling("right_joint", "left_joint", ratio=-1.0, offset=0.1),)
    assert ld.constraints.builtin_constraints(model) == list(model.couplings)
    # the URDF defaults: multiplier 1, offset 0
    default = ld.load_urdf(_write(tmp_path, '<mimic joint="left_joint"/>'), base="fixed", mimic="couple")
    assert default.couplings == (Coupling("right_joint", "left_joint"),)


def test_coupled_gripper_moves_as_one_dof(tmp_path):
    """No gravity about the vertical axes: a constant torque τ on the left finger turns the pair
    with q̈_l = τ / (I_l + k² I_r), I about each joint axis (izz + m 0.05²), k = −1."""
    model = ld.load_urdf(_write(tmp_path), base="fixed", mimic="couple", gravity=(0.0, 0.0, -9.81))
    q0 = np.array([0.2, -0.2 + 0.1])
    T, tau = 0.5, 0.01
    tr = ld.simulate(model, q0, np.zeros(2), duration=T, dt=1e-3, tau=np.array([tau, 0.0]),
                     constraints=model.couplings)
    np.testing.assert_allclose(tr.q[:, 1], -tr.q[:, 0] + 0.1, rtol=0, atol=COUPLING_TOL)
    inertia = (3e-4 + 0.2 * 0.05**2) + (2.5e-4 + 0.3 * 0.05**2)
    np.testing.assert_allclose(tr.q[:, 0], 0.2 + 0.5 * tau / inertia * tr.t**2, rtol=0, atol=CLOSED_FORM_TOL)
    assert tr.q[-1, 0] - tr.q[0, 0] > 0.1, "the gripper should close"


@pytest.mark.parametrize("mimic, words", [
    ('<mimic joint="thumb"/>', ["right_joint", "<mimic>", "thumb", "not defined"]),
    ('<mimic/>', ["right_joint", "<mimic>", "missing attribute 'joint'"]),
    ('<mimic joint="left_joint" multiplier="x"/>', ["right_joint", "multiplier", "'x'"]),
    ('<mimic joint="right_joint"/>', ["right_joint", "itself"]),
])
def test_bad_mimic_elements_are_named(tmp_path, mimic, words):
    with pytest.raises(ld.ModelError) as err:
        ld.load_urdf(_write(tmp_path, mimic), base="fixed", mimic="couple")
    for word in words:
        assert word in str(err.value)


def test_bad_mimic_mode(tmp_path):
    with pytest.raises(ld.ModelError, match="mimic must be 'independent' or 'couple', found 'gear'"):
        ld.load_urdf(_write(tmp_path), mimic="gear")
