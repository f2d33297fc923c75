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
The live markers against forward kinematics of the joint angles (no DDS).

The paper's arm against planar forward kinematics; a URDF arm (the six-joint test arm)
against the URDF's own kinematics, composed in the test from its joint origins.
"""

import math
from pathlib import Path

import numpy as np
from planar2dof_sim import assembly, params
from planar2dof_sim.description.compliance import read_compliance
from planar2dof_sim.description.compliant_chain import compliant_chain
from planar2dof_sim.description.urdf_reader import read_urdf_file
from planar2dof_sim.kinematics import planar_forward_kinematics
from planar2dof_sim.markers import ArmMarkers
import pytest
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation


def planar_points(q1, q2, l1, l2):
    """Return (link 1 CM, link 2 CM, joint 2, tip) of the rigid planar arm [m]."""
    elbow = np.array([l1 * math.cos(q1), l1 * math.sin(q1), 0.0])
    heading2 = np.array([math.cos(q1 + q2), math.sin(q1 + q2), 0.0])
    return elbow / 2, elbow + heading2 * l2 / 2, elbow, elbow + heading2 * l2


def marker_axis(marker):
    """Return the cylinder axis (marker z) of a marker in the world frame."""
    o = marker.pose.orientation
    return Rotation.from_quat([o.x, o.y, o.z, o.w]).apply([0.0, 0.0, 1.0])


SIX_JOINT_ARM = Path(__file__).resolve().parent / 'urdf' / 'six_joint_arm.urdf'


def markers_of(chain, values, **kwargs):
    """Return the ArmMarkers of the paper's arm, its visuals read from its URDF."""
    _text, description = assembly.robot_description(values)
    return ArmMarkers(chain, [body.visuals for body in description.bodies], **kwargs)


def arm_state(q, settle):
    """Return (chain, outputs) at joint angles q, after ``settle`` s of free sag."""
    values = params.load()
    chain, _, x = assembly.build_plant(values)
    x = chain.initial_state(q)
    if settle:
        x = solve_ivp(lambda _t, y: chain.derivative(y, (0.0, 0.0)), (0.0, settle), x,
                      method='LSODA', rtol=1e-8, atol=1e-10).y[:, -1]
    return chain, chain.outputs(x, (0.0, 0.0)), values


@pytest.mark.parametrize('q', [(math.pi / 6, math.pi / 6), (2.5, -0.5), (-1.0, 2.0)])
def test_markers_at_rest_match_forward_kinematics(q):
    """Prove link cylinders, joint spheres and the trail sit where planar FK puts them."""
    chain, out, values = arm_state(q, settle=0.0)
    l1, l2 = values['link.length']
    cm1, cm2, elbow, tip = planar_points(*out.joint_angles, l1, l2)
    markers = {(m.ns, m.id): m for m in markers_of(chain, values).build(out, None).markers}
    for i, (centre, heading) in enumerate([(cm1, q[0]), (cm2, q[0] + q[1])]):
        marker = markers[('links', i)]
        p = marker.pose.position
        assert np.allclose([p.x, p.y, p.z], centre, atol=1e-12)
        assert np.allclose(marker_axis(marker), [math.cos(heading), math.sin(heading), 0.0],
                           atol=1e-12)
        assert marker.scale.z == pytest.approx(values['link.length'][i])
        assert marker.scale.x == pytest.approx(2 * values['link.radius'][i])
    for i, joint in enumerate([np.zeros(3), elbow]):
        p = markers[('joints', i)].pose.position
        assert np.allclose([p.x, p.y, p.z], joint, atol=1e-12)
    trail = markers[('end_effector_trail', 0)].points
    assert np.allclose([trail[-1].x, trail[-1].y], planar_forward_kinematics(*q, l1, l2))
    assert all(m.header.frame_id == 'world' for m in markers.values())


def test_markers_of_a_sagging_arm_follow_the_measured_angles():
    """Prove that under gravity sag the markers stay within 1 mm of planar FK, in x–y."""
    chain, out, values = arm_state((math.pi / 6, math.pi / 6), settle=0.3)
    l1, l2 = values['link.length']
    cm1, cm2, elbow, _tip = planar_points(*out.joint_angles, l1, l2)
    markers = {(m.ns, m.id): m for m in markers_of(chain, values).build(out, None).markers}
    for key, expected in [(('links', 0), cm1), (('links', 1), cm2), (('joints', 1), elbow)]:
        p = markers[key].pose.position
        assert np.linalg.norm(np.array([p.x, p.y]) - expected[:2]) < 1e-3, key
    sag = markers[('links', 1)].pose.position.z
    assert sag < -1e-3  # the joints' z springs carry the weight: the arm hangs lower


def test_trail_keeps_the_latest_points():
    """Prove the trail is bounded and keeps the newest end-effector positions."""
    chain, out, values = arm_state((0.3, 0.4), settle=0.0)
    markers = markers_of(chain, values, trail_length=3)
    for _ in range(5):
        array = markers.build(out, None)
    assert len(array.markers[-1].points) == 3


def test_noted_instants_join_the_trail_of_the_next_array():
    """Prove note() (the plant's marker steps nobody watches) keeps the trail whole."""
    chain, out, values = arm_state((0.3, 0.4), settle=0.0)
    watched, unwatched = markers_of(chain, values), markers_of(chain, values)
    for _ in range(4):
        watched.build(out, None)
        unwatched.note(out)
    assert unwatched.build(out, None) == watched.build(out, None)
    assert len(watched.trail) == len(unwatched.trail) == 5


def test_a_urdf_arms_markers_are_its_visuals_where_the_urdf_puts_them():
    """
    Prove each visual of the six-joint arm is drawn at its URDF pose, at rest at q = 0.

    The link frames come from composing the URDF's joint origins in the test (at q = 0 a
    child link frame is its joint's frame); each marker must sit at link frame · visual
    origin, with the visual's axes, its size from the URDF shape.
    """
    description = read_urdf_file(SIX_JOINT_ARM)
    chain = compliant_chain(description, read_compliance('', description.joint_names), 0.0)
    out = chain.outputs(chain.initial_state(np.zeros(chain.n_links)), np.zeros(chain.n_links))
    built = [m for m in ArmMarkers(chain, [b.visuals for b in description.bodies]).build(
        out, None).markers if m.ns == 'links']
    expected = []
    rotation, position = np.eye(3), np.zeros(3)
    for joint, body in zip(description.joints, description.bodies):
        position, rotation = position + rotation @ joint.position, rotation @ joint.rotation
        expected += [(position + rotation @ v.position, rotation @ v.rotation, v)
                     for v in body.visuals]
    assert len(built) == len(expected)
    for marker, (where, axes, visual) in zip(built, expected):
        p, o = marker.pose.position, marker.pose.orientation
        np.testing.assert_allclose([p.x, p.y, p.z], where, atol=1e-12)
        np.testing.assert_allclose(Rotation.from_quat([o.x, o.y, o.z, o.w]).as_matrix(), axes,
                                   atol=1e-12)
        size = {'cylinder': (2 * visual.size[0], 2 * visual.size[0], visual.size[1]),
                'box': tuple(visual.size), 'sphere': (2 * visual.size[0],) * 3}[visual.shape]
        np.testing.assert_allclose([marker.scale.x, marker.scale.y, marker.scale.z], size)
