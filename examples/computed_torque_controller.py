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

r"""
A user's controller in place of the PIDs: computed torque for both joints in one node.

Run it beside ``./launch.sh --controller none`` (same ROS_DOMAIN_ID)::

    source scripts/env.sh
    python examples/computed_torque_controller.py --ros-args \
        -p "computed_torque.kp:=[900.0, 4900.0]"

It pairs each /joint_states message with the setpoint of the same control step (the
/setpoint windows hold one point per step at header.stamp + time_from_start), computes
:class:`computed_torque.ComputedTorqueLaw` and answers with one /effort_commands
JointState naming both joints, stamped with the stamp of the state it answers. A state
the plant sends again gets the same message again (lockstep.StepReply), which is what
lockstep needs: an answer is made once per step.

The link sizes and the effort limits come from the run's parameter files and ``-p`` list,
read as the plant reads them (planar2dof_sim.ros_params.run_values), rather than from
parameters of its own: the node then takes the very ``--params-file`` the rest of the set
runs with, and its rigid model can only differ from the plant's links when the files
differ. Its own parameters are the two gains, under ``computed_torque.``, and the control
period and wait_for_recorder of the schema.
"""

import math
from numbers import Real
import sys

# computed_torque sits beside this file: Python puts a script's own folder on the path.
from computed_torque import ComputedTorqueLaw, RigidTwoLinkArm
from planar2dof_sim import interface, lockstep, params
from planar2dof_sim.node_main import counted_publisher, run, Throttle
from planar2dof_sim.ros_params import NodeParameters, run_values
from planar2dof_sim.subscriber_gate import SubscriberGate
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node
from sensor_msgs.msg import JointState

#: The gains: name: (default, unit, meaning). ω_n = (30, 70) rad/s, critically damped
#: (Kp = ω_n², Kd = 2 ω_n). Offline on the compliant plant with 5 ms of measurement delay,
#: joint 1 at 50 rad/s already rings (2° of error) and at 30 rad/s does not; joint 2 takes
#: 70 rad/s, which holds down the error its joint compliance under gravity brings (the
#: rigid model has no term for it): 0.06° at 30 rad/s, 0.011° at 70.
GAINS = {
    'computed_torque.kp': ([900.0, 4900.0], '1/s²',
                           'position gain Kp per joint (ω_n² of the error dynamics)'),
    'computed_torque.kd': ([60.0, 140.0], '1/s',
                           'rate gain Kd per joint (2 ζ ω_n of the error dynamics)'),
}
#: States kept while their setpoints have not come (10 s at 1 kHz) [messages].
PENDING_STATES = 10000
JOINTS = interface.joint_names(2)


def window_points(message, control_period):
    """
    Return the usable points of a /setpoint window as {step: (q_des, qd_des, qdd_des)}.

    :param message: trajectory_msgs/JointTrajectory, points at header.stamp + time_from_start
    :param control_period: step length [s]
    :return: per control step, setpoint angles [rad], rates [rad/s] and accelerations
        [rad/s²] of joint1 and joint2; a point without all of them, or not finite, is left out
    """
    if not all(joint in message.joint_names for joint in JOINTS):
        return {}
    index = [list(message.joint_names).index(joint) for joint in JOINTS]
    points = {}
    for nanoseconds, point in zip(lockstep.point_nanoseconds(message), message.points):
        fields = (point.positions, point.velocities, point.accelerations)
        if any(len(values) <= max(index) for values in fields):
            continue
        setpoint = tuple(tuple(values[i] for i in index) for values in fields)
        if all(math.isfinite(v) for values in setpoint for v in values):
            points[lockstep.time_step(nanoseconds, control_period)] = setpoint
    return points


def checked_gains(name, value, minimum):
    """
    Return two gains as floats, or raise ParameterError naming the parameter.

    :param minimum: smallest accepted value, in the gain's unit
    """
    if isinstance(value, (str, bool)) or not hasattr(value, '__len__') or len(value) != 2 or (
            not all(isinstance(v, Real) and not isinstance(v, bool) and math.isfinite(v)
                    and v >= minimum for v in value)):
        raise params.ParameterError(f'{name} = {list(value)!r} is out of range: must be two '
                                    f'finite numbers >= {minimum:g} [{GAINS[name][1]}]')
    return tuple(float(v) for v in value)


class ComputedTorqueController(Node):
    """Both joints' computed-torque controller as one ROS node."""

    def __init__(self):
        """Read the run's parameters and the gains, then wait for states and setpoints."""
        super().__init__('computed_torque_controller')
        gains = {}
        # Before the schema: its set-parameters check refuses every name it does not know.
        for name, (default, unit, meaning) in GAINS.items():
            self.declare_parameter(name, default, ParameterDescriptor(
                description=f'{meaning} [{unit}]', read_only=True, dynamic_typing=True,
                additional_constraints=f'two finite numbers >= 0 [{unit}]'))
            gains[name] = checked_gains(name, self.get_parameter(name).value, 0.0)
        # The few it reads as parameters of its own; the links and the effort limits from
        # the run's files and -p list, read as the plant reads them.
        values = run_values(self, NodeParameters(
            self, ('control_period', 'wait_for_recorder')).values)
        if len(values['link.mass']) != 2:
            raise params.ParameterError(f'link.mass = {values["link.mass"]} names '
                                        f'{len(values["link.mass"])} links: this controller '
                                        'is for the two-link arm')
        arm = RigidTwoLinkArm(tuple(values['link.mass']), tuple(values['link.length']),
                              tuple(values['link.radius']))
        self.law = ComputedTorqueLaw(arm, gains['computed_torque.kp'],
                                     gains['computed_torque.kd'], values['pid.effort_limit'])
        self.dt = values['control_period']
        self.states = {}  # step: (stamp, q [rad], qd [rad/s])
        self.setpoints = {}  # step: (q_des [rad], qd_des [rad/s], qdd_des [rad/s²])
        self.unusable = 0
        self._throttle = Throttle()
        commands = counted_publisher(self, interface.EFFORT_COMMANDS)
        # The plant, and the recorder when the run is recorded, must hear every command.
        self.reply = lockstep.StepReply(
            commands, SubscriberGate(self, commands, 1, values['wait_for_recorder']).ready)
        self.create_subscription(interface.JOINT_STATES.type, interface.JOINT_STATES.name,
                                 self._on_state, interface.JOINT_STATES.qos)
        self.create_subscription(interface.SETPOINT.type, interface.SETPOINT.name,
                                 self._on_setpoint, interface.SETPOINT.qos)
        self.get_logger().info(
            f'computed torque: Kp {list(self.law.kp)} 1/s², Kd {list(self.law.kd)} 1/s, '
            f'effort limit {list(self.law.effort_limit)} N·m, links m {values["link.mass"]} '
            f'kg, L {values["link.length"]} m, r {values["link.radius"]} m')

    def _on_state(self, msg):
        if not all(joint in msg.name for joint in JOINTS):
            return
        index = [list(msg.name).index(joint) for joint in JOINTS]
        if any(len(msg.position) <= i or len(msg.velocity) <= i for i in index):
            return  # not a state this controller can use; the plant never sends one
        step = lockstep.stamp_step(msg.header.stamp, self.dt)
        self.states[step] = (msg.header.stamp, [msg.position[i] for i in index],
                             [msg.velocity[i] for i in index])
        if len(self.states) > PENDING_STATES:  # no setpoints for that long: keep the newest
            del self.states[next(iter(self.states))]
        self._answer(step)

    def _on_setpoint(self, msg):
        # Steps before the last one answered never come again (a re-send is of that step).
        for held in (self.states, self.setpoints):
            for step in [k for k in held if k < self.reply.last_step]:
                del held[step]
        points = window_points(msg, self.dt)
        if len(points) < len(msg.points) or not msg.points:
            self.unusable += max(len(msg.points) - len(points), 1)
            if self._throttle.ready():
                self.get_logger().warning(f'computed torque: {self.unusable} unusable '
                                          'setpoint(s) so far; their steps get no answer')
        self.setpoints.update(points)
        for step in points:
            self._answer(step)

    def _answer(self, step):
        if (step not in self.states or step not in self.setpoints
                or step < self.reply.last_step):
            return
        first = not self.reply.published
        if self.reply.answer(step, self._command) and first:
            self.get_logger().info('computed torque: answering')

    def _command(self, step):
        stamp, q, qd = self.states[step]
        q_des, qd_des, qdd_des = self.setpoints[step]
        command = JointState(name=JOINTS, effort=list(self.law(q, qd, q_des, qd_des, qdd_des)))
        command.header.stamp = stamp
        return command

    def farewell(self):
        """Return the line printed at exit."""
        return f'computed torque: published {self.reply.published} commands'


def main(args=None):
    """Run the controller until a signal (node_main: a clean stop between two callbacks)."""
    return run('computed_torque_controller', ComputedTorqueController, args=args)


if __name__ == '__main__':
    sys.exit(main())
