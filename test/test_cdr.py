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

"""The fixed-layout CDR encoders, decoded by rclpy and by the independent rosbags library."""

import math
import random

from geometry_msgs.msg import PointStamped, PoseArray, WrenchStamped
from planar2dof_sim import cdr
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.typesys import get_typestore, Stores
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


def numbers(count, seed):
    """Return ``count`` floats of all magnitudes, signs and a few special values."""
    rng = random.Random(seed)
    pool = [0.0, -0.0, 1e-300, -1e300, math.pi]
    return [rng.choice(pool) if rng.random() < 0.2 else rng.uniform(-1e3, 1e3)
            for _ in range(count)]


CASES = {
    'joint_state': (lambda: cdr.joint_state(['joint1', 'joint2', 'elbow_3']), JointState, 9,
                    lambda m: [m.header.stamp.sec, m.header.stamp.nanosec, *m.position,
                               *m.velocity, *m.effort], lambda m: list(m.name)),
    'clock': (cdr.clock, Clock, 0, lambda m: [m.clock.sec, m.clock.nanosec], lambda m: []),
    'pose_array': (lambda: cdr.pose_array(2, 'world'), PoseArray, 14,
                   lambda m: [m.header.stamp.sec, m.header.stamp.nanosec] + [
                       v for p in m.poses for v in (p.position.x, p.position.y, p.position.z,
                                                    p.orientation.x, p.orientation.y,
                                                    p.orientation.z, p.orientation.w)],
                   lambda m: [m.header.frame_id]),
    'point_stamped': (lambda: cdr.point_stamped('world'), PointStamped, 3,
                      lambda m: [m.header.stamp.sec, m.header.stamp.nanosec, m.point.x,
                                 m.point.y, m.point.z], lambda m: [m.header.frame_id]),
    'wrench_stamped': (lambda: cdr.wrench_stamped('joint12'), WrenchStamped, 6,
                       lambda m: [m.header.stamp.sec, m.header.stamp.nanosec, m.wrench.force.x,
                                  m.wrench.force.y, m.wrench.force.z, m.wrench.torque.x,
                                  m.wrench.torque.y, m.wrench.torque.z],
                       lambda m: [m.header.frame_id]),
    'float64_multi_array': (lambda: cdr.float64_multi_array(('link', 'component'), (2, 3)),
                            Float64MultiArray, 6, lambda m: list(m.data),
                            lambda m: [(d.label, d.size, d.stride) for d in m.layout.dim]
                            + [m.layout.data_offset]),
}
CONSTANTS = {
    'joint_state': ['joint1', 'joint2', 'elbow_3'], 'clock': [], 'pose_array': ['world'],
    'point_stamped': ['world'], 'wrench_stamped': ['joint12'],
    'float64_multi_array': [('link', 2, 6), ('component', 3, 3), 0],
}


@pytest.mark.parametrize('name', CASES)
def test_rclpy_and_rosbags_decode_what_was_packed(name):
    """Prove both decoders read back every number and constant, and the size is rclpy's."""
    make, msg_type, n_floats, fields, constants = CASES[name]
    encoder = make()
    stamp = [] if name == 'float64_multi_array' else [1_234_567, 999_999_999]
    values = stamp + numbers(n_floats, seed=len(name))
    data = encoder.pack(*values)
    ours = deserialize_message(data, msg_type)
    assert fields(ours) == values and constants(ours) == CONSTANTS[name]
    assert len(data) == len(serialize_message(ours)) == encoder.size
    package = msg_type.__module__.split('.')[0]
    theirs = TYPESTORE.deserialize_cdr(data, f'{package}/msg/{msg_type.__name__}')
    assert fields(theirs) == values
    assert data[len(cdr.ENCAPSULATION):] == encoder.pack(*values)[4:]  # packing is stateless


def test_padding_is_zero():
    """Prove the alignment gaps are zeros (rclpy leaves them uninitialised)."""
    data = cdr.joint_state(['j1']).pack(1, 2, 0.0, 0.0, 0.0)
    # frame_id '' ends at payload byte 13; the names count starts at 16: bytes 13-15 pad.
    assert data[4 + 13:4 + 16] == b'\x00\x00\x00'
