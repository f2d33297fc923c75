# Copyright 2026 The planar2dof_sim Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
The URDF reader: merged mass properties, frames, limits, the tip and every refusal.

Every expected value is computed here, independently of the code under test: rotations
from scipy's ``Rotation.from_euler('xyz', rpy)`` (URDF roll-pitch-yaw about fixed axes),
the merged inertia of link3 and sensor_link from point masses that reproduce each link's
inertial and are moved as points (no tensor rotation, no parallel-axis formula), the
paper's arm from the parameter schema and the solid-cylinder formula, the mesh's box from
the box-inertia formula. The inputs are the numbers written in test/urdf/six_joint_arm.urdf.
"""

import math
from pathlib import Path
import re

from harness.published_arms import published_ur5
import numpy as np
from planar2dof_sim import params
from planar2dof_sim.description.urdf_reader import read_urdf, read_urdf_file, UrdfError
from planar2dof_sim.urdf import urdf_text
import pytest
from scipy.spatial.transform import Rotation

SIX_JOINT_ARM = Path(__file__).resolve().parent / 'urdf' / 'six_joint_arm.urdf'
#: One line: ``<source>: <element kind> '<name>': <what is wrong>; <what is accepted>``.
MESSAGE = re.compile(r"^(?P<source>[^:\n]+): (?P<kind>\w+) '(?P<name>[^'\n]*)': [^\n]+; [^\n]+$")


def rotation(rpy):
    """Return the URDF roll-pitch-yaw rotation, from scipy."""
    return Rotation.from_euler('xyz', rpy).as_matrix()


def tensor(ixx, ixy, ixz, iyy, iyz, izz):
    """Return the inertia tensor of the six URDF entries."""
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


# link3 and sensor_link of six_joint_arm.urdf, as written there.
LINK3 = {'mass': 2.0, 'xyz': (0.12, -0.01, 0.015), 'rpy': (0.3, -0.1, 0.25),
         'inertia': tensor(0.0155064, -0.0020154, -5.59835e-06, 0.00172242, -0.000497068,
                           0.0156045)}
SENSOR = {'mass': 0.4, 'xyz': (0.01, 0.005, -0.002), 'rpy': (0.6, 0.1, -0.3),
          'inertia': tensor(0.000119722, -2.37806e-05, 2.13698e-06, 0.000102194, 8.23712e-06,
                            0.000111417)}
SENSOR_JOINT = {'xyz': (0.1, 0.03, -0.04), 'rpy': (0.4, -0.2, 0.7)}


@pytest.fixture(scope='module')
def arm():
    """Return the six-joint arm as read."""
    return read_urdf_file(SIX_JOINT_ARM)


def point_masses(mass, inertia):
    """
    Return six point masses (masses, positions) with a given mass and central inertia.

    Masses m/6 at ±d_k along each principal axis have the second moment S = (m/3) diag(d²)
    and the inertia tr(S)·1 − S, so d_k² = 3 ((I_1 + I_2 + I_3)/2 − I_k) / m.
    """
    moments, axes = np.linalg.eigh(inertia)
    d = np.sqrt(3.0 * (moments.sum() / 2.0 - moments) / mass)
    positions = [sign * d[k] * axes[:, k] for k in range(3) for sign in (1.0, -1.0)]
    return np.full(6, mass / 6.0), np.array(positions)


def inertia_of_points(masses, positions):
    """Return the mass, centre of mass and central inertia of point masses, summed directly."""
    total = masses.sum()
    com = (masses[:, None] * positions).sum(axis=0) / total
    inertia = np.zeros((3, 3))
    for m, r in zip(masses, positions - com):
        inertia += m * (r @ r * np.eye(3) - np.outer(r, r))
    return total, com, inertia


def test_fixed_link_merges_into_its_parent_body(arm):
    """Prove link3 + sensor_link: mass, centre of mass and inertia of the joined point sets."""
    body = arm.bodies[2]
    assert body.name == 'link3'
    assert 'sensor_link' not in [b.name for b in arm.bodies]
    joint_turn, joint_offset = rotation(SENSOR_JOINT['rpy']), np.array(SENSOR_JOINT['xyz'])
    # By hand: the mass adds; the sensor's centre of mass moves through the fixed joint.
    sensor_com = joint_offset + joint_turn @ np.array(SENSOR['xyz'])
    mass = LINK3['mass'] + SENSOR['mass']
    com = (LINK3['mass'] * np.array(LINK3['xyz']) + SENSOR['mass'] * sensor_com) / mass
    assert body.mass == pytest.approx(2.4, rel=1e-15)
    np.testing.assert_allclose(body.com, com, rtol=0.0, atol=1e-15)
    # Point masses in each inertial frame, moved as points into link3's frame.
    masses, points = [], []
    for part, to_link3 in ((LINK3, lambda p: p),
                           (SENSOR, lambda p: joint_offset + joint_turn @ p)):
        m, local = point_masses(part['mass'], part['inertia'])
        moved = [to_link3(np.array(part['xyz']) + rotation(part['rpy']) @ p) for p in local]
        masses.append(m)
        points.append(np.array(moved))
    total, points_com, inertia = inertia_of_points(np.concatenate(masses), np.vstack(points))
    assert total == pytest.approx(body.mass)
    np.testing.assert_allclose(points_com, body.com, rtol=0.0, atol=1e-15)
    np.testing.assert_allclose(body.inertia, inertia, rtol=0.0, atol=1e-13 * np.abs(inertia).max())
    np.testing.assert_array_equal(body.inertia, body.inertia.T)
    # The sensor's visual moved into link3's frame with the fixed joint.
    sensor_box = [v for v in body.visuals if v.rgba == (0.1, 0.3, 0.9, 1.0)]
    assert len(sensor_box) == 1 and sensor_box[0].shape == 'box'
    np.testing.assert_allclose(sensor_box[0].position,
                               joint_offset + joint_turn @ np.array([0.01, 0.0, 0.0]), atol=1e-15)
    np.testing.assert_allclose(sensor_box[0].rotation, joint_turn @ rotation((0.0, 0.0, 0.5)),
                               atol=1e-15)
    np.testing.assert_allclose(sensor_box[0].size, (0.05, 0.04, 0.03))


def test_rotated_inertial_is_turned_into_the_link_frame(arm):
    """Prove I_link = R I Rᵀ: scipy's R for link2, eigenvalues kept, a quarter turn swaps."""
    urdf_inertia = tensor(0.0242523, 0.00157785, 0.00722916, 0.0264198, -0.00486049, 0.00720293)
    turn = rotation((-0.2, 0.05, 0.4))
    body = arm.bodies[1]
    assert body.name == 'link2'
    np.testing.assert_allclose(body.inertia, turn @ urdf_inertia @ turn.T, rtol=0.0, atol=1e-17)
    np.testing.assert_allclose(np.linalg.eigvalsh(body.inertia), np.linalg.eigvalsh(urdf_inertia),
                               rtol=1e-12)
    np.testing.assert_allclose(body.com, (0.15, 0.01, -0.01))
    quarter = read_urdf(_robot(
        _link('a') + _link('b', inertial=_inertial(1.0, rpy=(0.0, 0.0, math.pi / 2),
                                                   moments=(1e-3, 2e-3, 3e-3)))
        + _joint('j', 'a', 'b')))
    np.testing.assert_allclose(quarter.bodies[0].inertia, np.diag([2e-3, 1e-3, 3e-3]),
                               rtol=0.0, atol=1e-18)


def test_paper_arm_reads_as_the_parameter_values():
    """Prove the paper's URDF reads as link1, link2 with the schema's mass, CM and inertia."""
    values = params.load()
    arm = read_urdf(urdf_text())
    assert [b.name for b in arm.bodies] == ['link1', 'link2']
    assert arm.joint_names == ['joint1', 'joint2']
    assert arm.root == 'world' and arm.tip_link == 'tool0'
    for i, body in enumerate(arm.bodies):
        m, length, r = (values[key][i] for key in ('link.mass', 'link.length', 'link.radius'))
        assert body.mass == pytest.approx(m, rel=1e-12)
        np.testing.assert_allclose(body.com, (length / 2, 0.0, 0.0), rtol=1e-12)
        solid_cylinder_along_x = np.diag([m * r * r / 2, m * (3 * r * r + length ** 2) / 12,
                                          m * (3 * r * r + length ** 2) / 12])
        np.testing.assert_allclose(body.inertia, solid_cylinder_along_x, rtol=1e-11, atol=0.0)
        (visual,) = body.visuals
        assert visual.shape == 'cylinder'
        np.testing.assert_allclose(visual.size, (r, length), rtol=1e-12)
        # The URDF writes π/2 to 12 digits.
        np.testing.assert_allclose(visual.rotation @ (0.0, 0.0, 1.0), (1.0, 0.0, 0.0), atol=1e-10)
    lengths = values['link.length']
    np.testing.assert_allclose(arm.tip, (lengths[1], 0.0, 0.0), rtol=1e-12)
    np.testing.assert_allclose(arm.joints[1].position,
                               (lengths[0], 0.0, values['joint.gap'][1]), rtol=1e-12)
    for joint, effort in zip(arm.joints, values['pid.effort_limit']):
        assert joint.kind == 'revolute' and joint.effort == pytest.approx(effort)
        np.testing.assert_array_equal(joint.axis, (0.0, 0.0, 1.0))
    assert arm.urdf == urdf_text()


def test_six_joint_arm_joints_limits_and_tip(arm):
    """Prove the six joints: composed origins, unit axes, limits as written, the tip."""
    assert arm.name == 'six_joint_arm' and arm.root == 'world'
    assert [b.name for b in arm.bodies] == [f'link{i}' for i in range(1, 7)]
    assert arm.joint_names == [f'joint{i}' for i in range(1, 7)]
    assert [j.parent for j in arm.joints] == ['world'] + [f'link{i}' for i in range(1, 6)]
    assert [j.child for j in arm.joints] == [b.name for b in arm.bodies]
    # joint1 sits in world's frame: world_joint (0, 0, 0.02) composed with its own 0.1.
    np.testing.assert_allclose(arm.joints[0].position, (0.0, 0.0, 0.12))
    np.testing.assert_allclose(arm.joints[1].rotation, rotation((0.1, 0.0, 0.2)), atol=1e-15)
    np.testing.assert_allclose(arm.joints[2].axis, (0.0, 1 / math.sqrt(2), 1 / math.sqrt(2)))
    for joint in arm.joints:
        assert np.linalg.norm(joint.axis) == pytest.approx(1.0, rel=1e-15)
    assert [j.kind for j in arm.joints] == ['revolute'] * 5 + ['continuous']
    assert [(j.lower, j.upper) for j in arm.joints] == [(-2.5, 2.5)] * 3 + [(None, None)] + [
        (-2.5, 2.5), (None, None)]
    assert [j.effort for j in arm.joints] == [50.0, 50.0, 50.0, None, 20.0, 10.0]
    assert [j.velocity for j in arm.joints] == [3.0, 3.0, 3.0, None, 4.0, 6.0]
    assert arm.tip_link == 'tool0'
    np.testing.assert_allclose(arm.tip, (0.01, 0.0, 0.05))
    # base_link's 5 kg is ground: no body carries it.
    assert sum(b.mass for b in arm.bodies) == pytest.approx(3.0 + 2.5 + 2.4 + 1.2 + 0.8 + 0.3)
    with pytest.raises(ValueError):
        arm.bodies[0].com[0] = 1.0


def test_mesh_becomes_the_inertia_equivalent_box(arm):
    """Prove link5's mesh is a box at the CM whose box inertia is the body's inertia."""
    body = arm.bodies[4]
    (box,) = body.visuals
    assert box.shape == 'box' and box.rgba == (1.0, 0.5, 0.1, 1.0)
    a, b, c = box.size
    box_inertia = body.mass / 12.0 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])
    np.testing.assert_allclose(box.rotation.T @ box.rotation, np.eye(3), atol=1e-12)
    assert np.linalg.det(box.rotation) == pytest.approx(1.0)
    np.testing.assert_allclose(box.rotation @ box_inertia @ box.rotation.T, body.inertia,
                               rtol=0.0, atol=1e-12 * np.abs(body.inertia).max())
    np.testing.assert_array_equal(box.position, body.com)


def test_movable_joint_below_a_fixed_link_composes_the_origins():
    """Prove a joint below a fixed link is placed in the parent body's frame (scipy)."""
    fixed_offset, fixed_rpy = np.array([0.1, 0.2, -0.05]), (0.3, -0.4, 0.5)
    joint_offset, joint_rpy = np.array([0.02, -0.03, 0.07]), (-0.2, 0.1, 0.6)
    arm = read_urdf(_robot(
        _link('a') + _link('b', inertial=_inertial(1.0)) + _link('c')
        + _link('d', inertial=_inertial(0.5)) + _joint('j1', 'a', 'b')
        + _joint('f', 'b', 'c', kind='fixed', xyz=fixed_offset, rpy=fixed_rpy)
        + _joint('j2', 'c', 'd', xyz=joint_offset, rpy=joint_rpy)))
    joint = arm.joints[1]
    assert joint.parent == 'b' and arm.tip_link == 'd'
    np.testing.assert_allclose(joint.position, fixed_offset + rotation(fixed_rpy) @ joint_offset,
                               atol=1e-15)
    np.testing.assert_allclose(joint.rotation, rotation(fixed_rpy) @ rotation(joint_rpy),
                               atol=1e-15)
    assert joint.lower is None and joint.upper is None and joint.effort is None


def _inertial(mass, xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0), moments=(1e-3, 1e-3, 1e-3)):
    ixx, iyy, izz = moments
    return (f'<inertial><origin xyz="{" ".join(map(str, xyz))}" rpy="{" ".join(map(str, rpy))}"/>'
            f'<mass value="{mass}"/><inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{iyy}" iyz="0"'
            f' izz="{izz}"/></inertial>')


def _link(name, inertial=''):
    return f'<link name="{name}">{inertial}</link>'


def _joint(name, parent, child, kind='revolute', axis='0 0 1', xyz=(0, 0, 0), rpy=(0, 0, 0),
           extra=''):
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="{child}"/><origin xyz="{" ".join(map(str, xyz))}"'
            f' rpy="{" ".join(map(str, rpy))}"/><axis xyz="{axis}"/>{extra}</joint>')


def _robot(body):
    return f'<?xml version="1.0"?>\n<robot name="small">{body}</robot>'


BODY = _inertial(1.0)
REFUSED = {
    'prismatic': (_link('a') + _link('b', BODY) + _joint('slide', 'a', 'b', kind='prismatic'),
                  'joint', 'slide'),
    'floating': (_link('a') + _link('b', BODY) + _joint('free', 'a', 'b', kind='floating'),
                 'joint', 'free'),
    'branching': (_link('a') + _link('b', BODY) + _link('c', BODY) + _link('d', BODY)
                  + _joint('j1', 'a', 'b') + _joint('j2', 'b', 'c') + _joint('j3', 'b', 'd'),
                  'link', 'b'),
    'branching below a fixed link': (
        _link('a') + _link('b', BODY) + _link('s') + _link('c', BODY) + _link('d', BODY)
        + _joint('j1', 'a', 'b') + _joint('j2', 'b', 'c') + _joint('f', 'b', 's', kind='fixed')
        + _joint('j3', 's', 'd'), 'link', 'b'),
    'branching ground': (_link('a') + _link('b', BODY) + _link('c', BODY)
                         + _joint('j1', 'a', 'b') + _joint('j2', 'a', 'c'), 'link', 'a'),
    'two parents': (_link('a') + _link('b', BODY) + _link('c', BODY) + _joint('j1', 'a', 'b')
                    + _joint('j2', 'b', 'c') + _joint('j3', 'a', 'c'), 'link', 'c'),
    'two roots': (_link('a') + _link('b', BODY) + _link('z') + _joint('j1', 'a', 'b'),
                  'robot', 'small'),
    'no movable joint': (_link('a') + _link('b', BODY) + _joint('f', 'a', 'b', kind='fixed'),
                         'robot', 'small'),
    'missing inertial': (_link('a') + _link('b', BODY) + _link('c') + _joint('j1', 'a', 'b')
                         + _joint('j2', 'b', 'c'), 'link', 'c'),
    'zero mass': (_link('a') + _link('b', _inertial(0.0)) + _joint('j1', 'a', 'b'), 'link', 'b'),
    'triangle inequality': (_link('a') + _link('b', _inertial(1.0, moments=(1e-3, 1e-3, 3e-3)))
                            + _joint('j1', 'a', 'b'), 'link', 'b'),
    'not positive definite': (_link('a') + _link('b', _inertial(1.0, moments=(1e-3, 1e-3, 0)))
                              + _joint('j1', 'a', 'b'), 'link', 'b'),
    'negative moment on a fixed link': (
        _link('a') + _link('b', BODY) + _link('s', _inertial(0.1, moments=(-1e-4, 1e-3, 1e-3)))
        + _joint('j1', 'a', 'b') + _joint('f', 'b', 's', kind='fixed'), 'link', 's'),
    'zero axis': (_link('a') + _link('b', BODY) + _joint('j1', 'a', 'b', axis='0 0 0'),
                  'joint', 'j1'),
    'not finite': (_link('a') + _link('b', BODY) + _joint('j1', 'a', 'b', xyz=(0, 'nan', 0)),
                   'joint', 'j1'),
    'negative effort': (_link('a') + _link('b', BODY) + _joint(
        'j1', 'a', 'b', extra='<limit lower="-1" upper="1" effort="-5" velocity="1"/>'),
        'joint', 'j1'),
    'undefined link': (_link('a') + _joint('j1', 'a', 'ghost'), 'joint', 'j1'),
    'detached loop': (_link('a') + _link('b', BODY) + _link('c', BODY) + _link('d', BODY)
                      + _joint('j1', 'a', 'b') + _joint('j2', 'c', 'd') + _joint('j3', 'd', 'c'),
                      'link', 'c'),
    'planar': (_link('a') + _link('b', BODY) + _joint('plane', 'a', 'b', kind='planar'),
               'joint', 'plane'),
    'parser: no mass element': (_link('a') + '<link name="b"><inertial/></link>'
                                + _joint('j1', 'a', 'b'), 'link', 'b'),
}


@pytest.mark.parametrize('case', sorted(REFUSED))
def test_refusals_name_the_element_in_one_line(case):
    """Prove each refused URDF raises UrdfError, one line naming the source and the element."""
    body, kind, name = REFUSED[case]
    with pytest.raises(UrdfError) as refused:
        read_urdf(_robot(body), source='test.urdf')
    match = MESSAGE.match(str(refused.value))
    assert match, str(refused.value)
    assert (match['source'], match['kind'], match['name']) == ('test.urdf', kind, name), \
        str(refused.value)


@pytest.mark.parametrize('text', ['not xml at all', '<robot name="r">', '<launch/>'])
def test_text_that_is_not_a_urdf_is_refused(text):
    """Prove text that is not XML, or not a <robot>, is a one-line UrdfError naming the source."""
    with pytest.raises(UrdfError) as refused:
        read_urdf(text, source='robot_description')
    assert MESSAGE.match(str(refused.value)), str(refused.value)
    assert str(refused.value).startswith('robot_description: ')


def test_file_errors_name_the_path(tmp_path):
    """Prove read_urdf_file names the file in its messages."""
    path = tmp_path / 'bad.urdf'
    path.write_text(_robot(_link('a')), encoding='utf-8')
    with pytest.raises(UrdfError, match=f"^{re.escape(str(path))}: robot 'small': "):
        read_urdf_file(path)


@pytest.mark.skipif(published_ur5() is None,
                    reason='example-robot-data (a published UR5 URDF) is not installed')
def test_published_ur5_reads_as_six_bodies():
    """Prove the published UR5 URDF reads: six bodies, the UR joint names, tool0 the tip."""
    arm = read_urdf_file(published_ur5())
    assert arm.name == 'ur5' and arm.root == 'world'
    assert arm.joint_names == ['shoulder_pan_joint', 'shoulder_lift_joint', 'elbow_joint',
                               'wrist_1_joint', 'wrist_2_joint', 'wrist_3_joint']
    assert [b.name for b in arm.bodies] == ['shoulder_link', 'upper_arm_link', 'forearm_link',
                                            'wrist_1_link', 'wrist_2_link', 'wrist_3_link']
    # The masses written in the file; base_link's 4 kg is ground.
    np.testing.assert_allclose([b.mass for b in arm.bodies],
                               [3.7, 8.393, 2.275, 1.219, 1.219, 0.1879])
    # tool0 and ee_link are both fixed to wrist_3_link at (0, 0.0823, 0): tool0 is the tip.
    assert arm.tip_link == 'tool0'
    np.testing.assert_allclose(arm.tip, (0.0, 0.0823, 0.0))
    assert all(v.shape == 'box' for b in arm.bodies for v in b.visuals)
