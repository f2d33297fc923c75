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
``trajectory``: streams the cubic via-point setpoints and publishes the whole plan once.

The setpoints (q, q̇, q̈ per joint at every control step) go out in windows of
``trajectory.setpoint_window`` steps: one /setpoint message stamped with the sim time of its
first step, its points ``time_from_start`` = 0, dt, 2·dt … after it. Setpoints depend on
time alone, so each window goes out one /clock step before it begins (the first one at the
first step), ready before the states it goes with, and the PIDs wake for one setpoint
message per window rather than one per step. A step seen again (the plant re-sending) gets
the windows it covers again.
"""

import sys

from builtin_interfaces.msg import Duration as DurationMsg
import numpy as np
from rclpy.node import Node
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from . import assembly, interface, lockstep, params
from .node_main import counted_publisher, run
from .ros_params import NodeParameters
from .subscriber_gate import SubscriberGate

#: Sampling interval of the latched plan [s].
PLAN_SAMPLING = 0.01


class Trajectory(Node):
    """The joint-space planner as a ROS node."""

    def __init__(self, **node_options):
        """
        Declare and check the parameters, plan, publish the plan, follow /clock.

        :param node_options: keywords of ``rclpy.node.Node`` (``context``, ``cli_args``)
        """
        super().__init__('trajectory', **node_options)
        self.values = NodeParameters(self, params.NODE_PARAMETERS['trajectory']).values
        self.plan = assembly.build_trajectory(self.values)
        self.joint_names = assembly.joint_names(self.values)
        self.dt = self.values['control_period']
        self.window = self.values['trajectory.setpoint_window']
        setpoints = counted_publisher(self, interface.SETPOINT)
        # A controller (one may drive every joint), and the recorder when there is one, must
        # hear the first window; a controller that matches later gets it with the plant's
        # re-send of step 0. The window holding step k + 1 goes out by step k: the PIDs hold
        # its setpoint when the state of k + 1 arrives, so the planner is off the lockstep's
        # critical path.
        gate = SubscriberGate(self, setpoints, 1, self.values['wait_for_recorder'])
        self.reply = lockstep.StepReply(setpoints, gate.ready, lookahead=1, window=self.window)
        self._plan = counted_publisher(self, interface.PLAN)
        self.create_subscription(interface.CLOCK.type, interface.CLOCK.name, self._on_clock,
                                 interface.CLOCK.qos)
        self._plan.publish(self._plan_message())
        self.get_logger().info(f'trajectory: {self.plan.n_joints} joints, T = '
                               f'{self.plan.duration:g} s, knots at '
                               f'{self.plan.knot_times.tolist()} s, setpoints in windows of '
                               f'{self.window} steps')

    def _point(self, t, time_from_start):
        """Return the plan at ``t`` [s] as a point ``time_from_start`` [s] into its message."""
        q, qd, qdd = self.plan.sample(t)
        sec, nanosec = lockstep.split_nanoseconds(round(time_from_start * 1e9))
        return JointTrajectoryPoint(positions=q.tolist(), velocities=qd.tolist(),
                                    accelerations=qdd.tolist(),
                                    time_from_start=DurationMsg(sec=sec, nanosec=nanosec))

    def _plan_message(self):
        message = JointTrajectory(joint_names=self.joint_names)
        for t in np.arange(0.0, self.plan.duration + 0.5 * PLAN_SAMPLING, PLAN_SAMPLING):
            message.points.append(self._point(float(t), float(t)))
        return message

    def _on_clock(self, msg):
        first = not self.reply.published
        if self.reply.answer(lockstep.stamp_step(msg.clock, self.dt), self._setpoint) and first:
            self.get_logger().info('trajectory: streaming setpoints')

    def _setpoint(self, first_step):
        """Return the /setpoint window of steps first_step … first_step + window − 1."""
        message = JointTrajectory(joint_names=self.joint_names, points=[
            self._point((first_step + i) * self.dt, i * self.dt) for i in range(self.window)])
        message.header.stamp = interface.step_stamp(first_step, self.dt)
        return message

    def farewell(self):
        """Return the line printed at exit."""
        return (f'trajectory: published {self.reply.published} setpoint messages '
                f'({self.window} steps each)')


def main(args=None):
    """Run the trajectory node until a signal."""
    return run('trajectory', Trajectory, args=args)


if __name__ == '__main__':
    sys.exit(main())
