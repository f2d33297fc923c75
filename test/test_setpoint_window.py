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
A PID's reading of /setpoint windows (lockstep.window_setpoints), without DDS.

Each point's step is worked out by hand from header.stamp + time_from_start.
"""

import math

from builtin_interfaces.msg import Duration, Time
from planar2dof_sim.lockstep import window_setpoints
from std_msgs.msg import Header
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

DT = 1e-3  # control period [s]


def window(points, names=('joint1', 'joint2'), stamp=Time(sec=1, nanosec=500_000_000)):
    """Return a /setpoint message at ``stamp`` from (time_from_start [ns], q, qd) points."""
    return JointTrajectory(header=Header(stamp=stamp), joint_names=list(names), points=[
        JointTrajectoryPoint(positions=q, velocities=qd,
                             time_from_start=Duration(sec=ns // 10**9, nanosec=ns % 10**9))
        for ns, q, qd in points])


def test_each_point_lands_on_its_own_step():
    """Prove point i of a window stamped 1.5 s at 1 ms spacing is step 1500 + i."""
    message = window([(i * 1_000_000, [0.1 * i, 9.0], [0.01 * i, 9.0]) for i in range(3)])
    assert window_setpoints(message, 'joint1', DT) == [
        (1500, (0.0, 0.0)), (1501, (0.1, 0.01)), (1502, (0.2, 0.02))]
    assert [s for _, (s, _) in window_setpoints(message, 'joint2', DT)] == [9.0, 9.0, 9.0]


def test_a_time_from_start_past_one_second_carries_into_the_seconds():
    """Prove 1.25 s into a window stamped 1.5 s is t = 2.75 s, step 2750."""
    message = window([(1_250_000_000, [1.0, 1.0], [0.0, 0.0])])
    assert window_setpoints(message, 'joint2', DT) == [(2750, (1.0, 0.0))]


def test_unusable_points_are_marked_and_the_good_ones_kept():
    """Prove a non-finite or short point is None while its neighbours stay usable."""
    message = window([(0, [0.1, 0.1], [0.0, 0.0]), (1_000_000, [math.nan, 0.1], [0.0, 0.0]),
                      (2_000_000, [0.3], [0.0]), (3_000_000, [0.4, 0.4], [math.inf, 0.0])])
    assert window_setpoints(message, 'joint1', DT) == [
        (1500, (0.1, 0.0)), (1501, None), (1502, (0.3, 0.0)), (1503, None)]
    assert window_setpoints(message, 'joint2', DT)[2] == (1502, None)  # joint2 has no value


def test_a_message_without_points_or_without_the_joint_is_one_unusable_step():
    """Prove an empty window, or one for other joints, counts once, at its own stamp."""
    assert window_setpoints(window([]), 'joint1', DT) == [(1500, None)]
    other = window([(0, [0.1], [0.0])], names=('joint7',))
    assert window_setpoints(other, 'joint1', DT) == [(1500, None)]


def test_a_bad_setpoint_never_replaces_a_good_one_of_the_same_step():
    """Prove a PID keeps the valid setpoints it holds when a bad window for them follows."""
    import os
    import rclpy
    from planar2dof_sim.pid_node import JointPid
    os.environ.update(ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', ROS_DOMAIN_ID='17')
    rclpy.init()
    try:
        pid = JointPid()
        good = window([(i * 1_000_000, [0.1 * i, 0.0], [0.0, 0.0]) for i in range(3)])
        pid._on_setpoint(good)
        foreign = window([(i * 1_000_000, [math.inf, 0.0], [0.0, 0.0]) for i in range(3)])
        pid._on_setpoint(foreign)
        assert pid.setpoints == {1500: (0.0, 0.0), 1501: (0.1, 0.0), 1502: (0.2, 0.0)}
        assert pid.bad_setpoints == 3
        later = window([(0, [math.nan, 0.0], [0.0, 0.0])], stamp=Time(sec=1, nanosec=503_000_000))
        pid._on_setpoint(later)  # a step without a setpoint yet holds the last valid one
        assert pid.setpoints[1503] == (0.2, 0.0)
        pid.destroy_node()
    finally:
        rclpy.try_shutdown()
