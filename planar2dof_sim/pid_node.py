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
``pid``: the PID law of one joint over topics (one process per joint).

It pairs the joint state and the setpoint of the same step (matched by stamp; setpoints
come in windows, one point per step at header.stamp + time_from_start), computes the effort
once per step and publishes it stamped with that step. A step seen again (the
plant re-sending) gets the same command again, so a re-send never advances the integrator.
"""

from dataclasses import replace
import re
import sys

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node
from sensor_msgs.msg import JointState

from . import interface, lockstep, params
from .node_main import counted_publisher, run, Throttle
from .pid import GAIN_FIELDS, PidController, PidGains
from .ros_params import NodeParameters
from .subscriber_gate import SubscriberGate

#: States kept while their setpoints have not come (10 s at 1 kHz) [messages].
PENDING_STATES = 10000


class JointPid(Node):
    """One joint's controller as a ROS node; its gains may change while it runs."""

    def __init__(self, **node_options):
        """
        Declare and check the parameters, then wait for states and setpoints.

        :param node_options: keywords of ``rclpy.node.Node`` (``context``, ``cli_args``)
        """
        super().__init__('pid', **node_options)
        self.declare_parameter('joint_name', 'joint1', ParameterDescriptor(
            description="joint this controller drives: joint1 … jointN, or a URDF joint's "
            'name (then the node is named pid_jointN, N its place in the chain)',
            read_only=True))
        self.joint = self.get_parameter('joint_name').value
        # Joint N's default gains and file section: from the node name pid_jointN
        # (launch.sh's), else from a joint named jointN.
        number = (params.PID_NODE.fullmatch(self.get_name())
                  or re.fullmatch(r'joint([1-9][0-9]*)', str(self.joint)))
        if not isinstance(self.joint, str) or not self.joint or number is None:
            raise params.ParameterError(
                f'joint_name = {self.joint!r} is out of range: must be joint1, joint2 … '
                '(jointN of an N-link arm), or a URDF joint name with the node named '
                'pid_jointN (-r __node:=pid_jointN)')
        self.index = int(number.group(1)) - 1
        self._specs = own_specs(self.index)
        self.parameters = NodeParameters(self, changeable=GAIN_FIELDS, on_change=self._on_change,
                                         specs=self._specs, check=self._checked)
        values = self.parameters.values
        self.dt = values['control_period']
        self.controller = PidController(joint_gains(values), self.dt)
        self.states = {}
        self.setpoints = {}
        self.last_setpoint = None
        self.bad_setpoints = 0
        self._throttle = Throttle()
        self._diagnostics = counted_publisher(self, interface.DIAGNOSTICS)
        commands = counted_publisher(self, interface.EFFORT_COMMANDS)
        # The plant, and the recorder when there is one, must hear every command.
        self.reply = lockstep.StepReply(
            commands, SubscriberGate(self, commands, 1, values['wait_for_recorder']).ready)
        self.create_subscription(interface.JOINT_STATES.type, interface.JOINT_STATES.name,
                                 self._on_state, interface.JOINT_STATES.qos)
        self.create_subscription(interface.SETPOINT.type, interface.SETPOINT.name,
                                 self._on_setpoint, interface.SETPOINT.qos)
        gains = self.controller.gains
        self.get_logger().info(f'pid {self.joint}: kp {gains.kp:g}, ki {gains.ki:g}, '
                               f'kd {gains.kd:g}, effort limit {gains.effort_limit:g} N·m, '
                               f'anti-windup {gains.anti_windup}')

    def _checked(self, values):
        """Return the values checked by the schema and the PID law, or raise ValueError."""
        for name, value in values.items():
            if value is None:
                raise params.ParameterError(
                    f"joint_name = {self.joint!r} has no default {name} (the schema's "
                    f'pid.{name} covers {len(params.SCHEMA["pid." + name].default)} joints): '
                    f'give {name}, e.g. in the /**/{params.pid_node_name(self.index)} section '
                    'of the parameter file')
        checked = {name: spec.check(values[name]) for name, spec in self._specs.items()}
        # The law's own checks across names (back-calculation needs Tt >= control_period).
        PidController(joint_gains(checked), checked['control_period'])
        return checked

    def _on_change(self, values):
        self.controller.set_gains(joint_gains(values))
        self.get_logger().info(f'pid {self.joint}: gains now {self.controller.gains}')

    def _on_state(self, msg):
        if self.joint not in msg.name:
            return
        i = list(msg.name).index(self.joint)
        if len(msg.position) <= i or len(msg.velocity) <= i:
            return  # not a state this controller can use; the plant never sends one
        step = lockstep.stamp_step(msg.header.stamp, self.dt)
        self.states[step] = (msg.position[i], msg.velocity[i])
        if len(self.states) > PENDING_STATES:  # no setpoints for that long: keep the newest
            del self.states[next(iter(self.states))]
        self._answer(step)

    def _on_setpoint(self, msg):
        self._drop_answered()
        for step, setpoint in lockstep.window_setpoints(msg, self.joint, self.dt):
            if setpoint is None:
                self.bad_setpoints += 1
                self._report_bad_setpoint()
                if self.last_setpoint is None or step in self.setpoints:
                    # Nothing valid to hold yet, or a valid setpoint of that step already
                    # came: a bad message never replaces a good one.
                    continue
                setpoint = self.last_setpoint
            self.last_setpoint = setpoint
            self.setpoints[step] = setpoint
            self._answer(step)

    def _drop_answered(self):
        """Forget states and setpoints of steps older than the last one answered."""
        for held in (self.states, self.setpoints):
            for step in [k for k in held if k < self.reply.last_step]:
                del held[step]

    def _report_bad_setpoint(self):
        if not self._throttle.ready():
            return
        held = ('holding the last valid one' if self.last_setpoint is not None
                else 'no valid setpoint yet')
        message = f'{self.bad_setpoints} malformed or non-finite setpoint(s); {held}'
        self.get_logger().warning(f'pid {self.joint}: {message}')
        status = DiagnosticStatus(level=DiagnosticStatus.WARN, message=message,
                                  name=interface.diagnostic_name(self.get_namespace(),
                                                                 f'pid {self.joint}'),
                                  hardware_id='planar2dof_sim',
                                  values=[KeyValue(key='bad_setpoints',
                                                   value=str(self.bad_setpoints))])
        self._diagnostics.publish(DiagnosticArray(status=[status]))

    def _answer(self, step):
        if (step not in self.states or step not in self.setpoints
                or step < self.reply.last_step):
            return
        first = not self.reply.published
        if self.reply.answer(step, self._command) and first:
            self.get_logger().info(f'pid {self.joint}: answering')

    def _command(self, step):
        (q, qd), (q_des, qd_des) = self.states[step], self.setpoints[step]
        command = JointState(name=[self.joint],
                             effort=[self.controller.update(q_des, qd_des, q, qd)])
        command.header.stamp = interface.step_stamp(step, self.dt)
        return command

    def farewell(self):
        """Return the line printed at exit."""
        return f'pid {self.joint}: published {self.reply.published} commands'


def own_specs(joint_index):
    """
    Return the PID's parameters: control_period, wait_for_recorder and its joint's gains.

    The gains are the schema's ``pid.*`` entries as scalars named without the prefix
    (``kp`` …), defaulting to the joint's entry of the schema default (None beyond it).

    :param joint_index: 0-based index of the joint
    """
    specs = {name: params.SCHEMA[name] for name in params.PID_SHARED}
    for name, field in GAIN_FIELDS.items():
        default = params.SCHEMA['pid.' + name].default
        if isinstance(default, list):
            default = default[joint_index] if joint_index < len(default) else None
        specs[name] = replace(field, default=default)
    return specs


def joint_gains(values):
    """Return the :class:`~planar2dof_sim.pid.PidGains` of a PID's own checked values."""
    return PidGains(**{name: values[name] for name in GAIN_FIELDS})


def main(args=None):
    """Run one joint's PID until a signal."""
    return run('pid', JointPid, args=args)


if __name__ == '__main__':
    sys.exit(main())
