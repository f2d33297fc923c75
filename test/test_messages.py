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

"""The plant's per-step messages: what a subscriber decodes is the chain's outputs."""

from geometry_msgs.msg import PointStamped, PoseArray, WrenchStamped
import numpy as np
from planar2dof_sim import assembly, interface, params
from planar2dof_sim.messages import StepMessages
import pytest
from rclpy.serialization import deserialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

SEC, NANOSEC = 3, 250_000_000


@pytest.fixture(scope='module')
def step():
    """Return (names, outputs, efforts) of a 3-link arm after 50 ms of a torque pulse."""
    overrides = {name: spec.default + spec.default[-1:] for name, spec in params.SCHEMA.items()
                 if spec.per == 'link'}  # a third link like the second
    overrides.update({'initial_positions': [0.3, -0.2, 0.5], 'trajectory.via': [0.1] * 3})
    values = params.load(overrides=overrides)
    chain, integrator, state = assembly.build_plant(values)
    efforts = [0.4, -0.1, 0.05]
    for k in range(50):
        state = integrator.step(state, efforts, k * 1e-3, 1e-3)
    return interface.joint_names(3), chain.outputs(state, efforts), efforts


def test_joint_state_and_clock(step):
    """Prove /joint_states carries the names, angles, rates and applied efforts."""
    names, out, efforts = step
    build = StepMessages(names)
    msg = deserialize_message(build.joint_state(SEC, NANOSEC, out, efforts), JointState)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (SEC, NANOSEC)
    assert list(msg.name) == names and list(msg.effort) == efforts
    assert list(msg.position) == out.joint_angles.tolist()
    assert list(msg.velocity) == out.joint_rates.tolist()
    clock = deserialize_message(build.clock(SEC, NANOSEC), Clock)
    assert (clock.clock.sec, clock.clock.nanosec) == (SEC, NANOSEC)


def test_world_frame_outputs(step):
    """Prove poses (quaternion x, y, z, w), momenta rows, tip and energy fields."""
    names, out, _ = step
    build = StepMessages(names)
    poses = deserialize_message(build.link_poses(SEC, NANOSEC, out), PoseArray)
    assert poses.header.frame_id == 'world' and len(poses.poses) == 3
    for pose, p, q in zip(poses.poses, out.cm_positions, out.link_orientations):
        assert [pose.position.x, pose.position.y, pose.position.z] == p.tolist()
        assert [pose.orientation.w, pose.orientation.x, pose.orientation.y,
                pose.orientation.z] == q.tolist()
    momenta = deserialize_message(build.link_momenta(out), Float64MultiArray)
    assert [(d.label, d.size, d.stride) for d in momenta.layout.dim] == [
        ('link', 3, 9), ('component', 3, 3)]
    assert np.array_equal(np.reshape(momenta.data, (3, 3)), out.link_momenta)
    tip = deserialize_message(build.end_effector(SEC, NANOSEC, out), PointStamped)
    assert [tip.point.x, tip.point.y, tip.point.z] == out.end_effector.tolist()
    energy = deserialize_message(build.energy(out), Float64MultiArray)
    assert list(energy.data) == [getattr(out, name) for name in interface.ENERGY_FIELDS]


def test_reactions_are_in_their_joint_frame(step):
    """Prove each joint's wrench carries its own frame, force and torque."""
    names, out, _ = step
    build = StepMessages(names)
    for j, name in enumerate(names):
        wrench = deserialize_message(build.reaction(j, SEC, NANOSEC, out), WrenchStamped)
        assert wrench.header.frame_id == name
        w = wrench.wrench
        assert [w.force.x, w.force.y, w.force.z] == out.reaction_forces[j].tolist()
        assert [w.torque.x, w.torque.y, w.torque.z] == out.reaction_torques[j].tolist()
