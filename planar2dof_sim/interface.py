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
The ROS interface in one place: topic names, types and QoS, and sim-time helpers.

Every node, the recorder and the README use this table, so a topic is named once. The names
are relative: a node resolves them in its namespace (``joint_states`` is /joint_states by
default, /arm1/joint_states under ``--ros-args -r __ns:=/arm1``), so one node set per
namespace shares a domain with others. /clock too: each set's plant publishes its own
``<namespace>/clock``; the nodes never read a ROS clock (they work from message stamps).
"""

from dataclasses import dataclass

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped, PoseArray, WrenchStamped
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Float64MultiArray, String
from trajectory_msgs.msg import JointTrajectory
from visualization_msgs.msg import MarkerArray

from .lockstep import split_nanoseconds
from .model.names import numbered_names

#: Lockstep messages must all arrive: reliable, and deep enough for a burst of re-sends. A
#: reliable writer drops what a subscriber has not acknowledged once its history is full,
#: and a sample the transport dropped is asked for again only after the writer's next
#: heartbeat (Fast DDS: 3 s): 5000 (5 s at 1 kHz) keeps it that long (a load test lost 10
#: messages in a row with 100; with 1000, a recorder stopped for 1.5 s lost 8 in a row of
#: one topic, resent too late).
STREAM_QOS = QoSProfile(depth=5000, reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.VOLATILE, history=HistoryPolicy.KEEP_LAST)
#: Published once, kept for late joiners (the plan, the end-of-run flag).
LATCHED_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL,
                         history=HistoryPolicy.KEEP_LAST)

#: Entries of the /energy array, in order: ChainOutputs attributes and their units.
ENERGY_UNITS = {'kinetic_energy': 'J', 'spring_energy': 'J', 'gravity_energy': 'J',
                'stored_energy': 'J', 'dissipated_power': 'W', 'actuator_power': 'W',
                'actuator_work': 'J', 'dissipated_energy': 'J'}
ENERGY_FIELDS = tuple(ENERGY_UNITS)


@dataclass(frozen=True)
class Topic:
    """
    One topic of the interface.

    :param name: topic name
    :param type: message class
    :param qos: QoS profile of its publishers and subscribers
    :param publisher: node that publishes it
    :param rate: publication rate, in words
    :param description: content and units
    """

    name: str
    type: type  # noqa: A003 (the ROS word for it)
    qos: QoSProfile
    publisher: str
    rate: str
    description: str

    @property
    def type_name(self):
        """Return the ROS type name, e.g. ``sensor_msgs/msg/JointState``."""
        module = self.type.__module__.split('.')
        return f'{module[0]}/{module[1]}/{self.type.__name__}'


PER_STEP = 'once per control step (1 kHz of sim time by default)'

CLOCK = Topic('clock', Clock, STREAM_QOS, 'plant', PER_STEP, 'simulation time')
JOINT_STATES = Topic(
    'joint_states', JointState, STREAM_QOS, 'plant', PER_STEP,
    'joint1…N: position [rad], velocity [rad/s], effort = torque applied [N·m]; stamp = sim time')
EFFORT_COMMANDS = Topic(
    'effort_commands', JointState, STREAM_QOS, 'pid', PER_STEP,
    'one joint per message: name [jointN], effort [N·m]; stamp = stamp of the state it answers')
SETPOINT = Topic(
    'setpoint', JointTrajectory, STREAM_QOS, 'trajectory',
    'once per trajectory.setpoint_window control steps (10 Hz of sim time by default)',
    'a window of points, one per control step: positions [rad], velocities [rad/s], '
    'accelerations [rad/s²] at header.stamp + time_from_start')
PLAN = Topic('planned_trajectory', JointTrajectory, LATCHED_QOS, 'trajectory', 'once, latched',
             'the whole plan sampled every 10 ms, time_from_start from t = 0')
LINK_POSES = Topic('link_poses', PoseArray, STREAM_QOS, 'plant', PER_STEP,
                   'centre-of-mass pose of each link, frame world [m]')
LINK_MOMENTA = Topic('link_momenta', Float64MultiArray, STREAM_QOS, 'plant', PER_STEP,
                     'translational momentum of each link, world frame, rows (px, py, pz) '
                     '[kg·m/s]')
END_EFFECTOR = Topic('end_effector', PointStamped, STREAM_QOS, 'plant', PER_STEP,
                     'tip of the last link, frame world [m]')
ENERGY = Topic('energy', Float64MultiArray, STREAM_QOS, 'plant', PER_STEP,
               'energy balance: ' + ', '.join(f'{name} [{unit}]'
                                              for name, unit in ENERGY_UNITS.items()))
MARKERS = Topic('visualization_markers', MarkerArray, STREAM_QOS, 'plant',
                'every plant.marker_period of sim time (50 Hz by default)',
                'links as cylinders, joints as spheres, end-effector trail; frame world [m]')
RUN_COMPLETE = Topic('run_complete', Bool, LATCHED_QOS, 'plant', 'once, latched',
                     'true when run_duration is reached')
RUN_PARAMETERS = Topic('run_parameters', String, LATCHED_QOS, 'plant', 'once, latched',
                       'every parameter of the run as a ROS parameter file (YAML)')
ROBOT_DESCRIPTION = Topic('robot_description', String, LATCHED_QOS, 'plant',
                          'once at start, latched',
                          "URDF of the run's parameters: link sizes [m], masses [kg], inertias "
                          '[kg·m²], joints joint1…N revolute about z')
DIAGNOSTICS = Topic('diagnostics', DiagnosticArray, STREAM_QOS, 'all nodes', 'on events',
                    'warnings and errors (rejected commands, timeouts, failures)')
#: Not recorded (the recorder's own feedback): the plant waits for a recorder this far
#: behind, see plant_node.
RECORDER_PROGRESS = Topic('recorder/progress', Clock, LATCHED_QOS, 'recorder',
                          'every 20 ms of wall time while it records',
                          'stamp of the newest /clock message written to the bag')
#: Not recorded either: a reliable volatile reader drops what a writer sent before the
#: reader matched it too, so a plant waits until the recorder's readers have matched.
RECORDER_MATCHED = Topic('recorder/matched', String, LATCHED_QOS, 'recorder',
                         'latched, on every change',
                         'publishers each recorded topic has matched, YAML {topic: count}')
#: What each node published, so that the recorder can tell a whole bag from a short one:
#: every node of the set publishes it once, at its end, before it waits for acknowledgements.
PUBLISHED_COUNTS = Topic('published_counts', String, LATCHED_QOS, 'every node of the set',
                         "once, at the node's end",
                         'messages the node published per topic, YAML {node: fully '
                         'qualified node name, topics: {fully qualified topic: count}}')


def reaction_topic(joint_name):
    """Return the reaction-wrench topic of one joint (force and torque on its child)."""
    return Topic(f'{joint_name}/reaction', WrenchStamped, STREAM_QOS, 'plant', PER_STEP,
                 f'wrench of {joint_name} on its child link, frame {joint_name} [N, N·m]')


def joint_names(n_joints):
    """Return the joint names joint1 … jointN (the paper's arm's)."""
    return numbered_names('joint', n_joints)


def all_topics(joints):
    """
    Return every topic of a run, in README order.

    :param joints: the joints' names (a URDF arm's), or their number for joint1 … jointN
    """
    names = joint_names(joints) if isinstance(joints, int) else list(joints)
    return [CLOCK, JOINT_STATES, EFFORT_COMMANDS, SETPOINT, PLAN, LINK_POSES, LINK_MOMENTA,
            END_EFFECTOR, ENERGY, MARKERS] + [reaction_topic(j) for j in names] + [
            RUN_COMPLETE, RUN_PARAMETERS, ROBOT_DESCRIPTION, DIAGNOSTICS, PUBLISHED_COUNTS]


def resolve(name, namespace='/'):
    """
    Return the fully qualified name of a relative topic name in a namespace.

    ``resolve('joint_states')`` is /joint_states, ``resolve('joint_states', '/arm1')``
    /arm1/joint_states: what a node in that namespace publishes and a bag of it holds.
    """
    return f'{namespace.rstrip("/")}/{name}'


def diagnostic_name(namespace, name):
    """
    Return a DiagnosticStatus name, led by the node set's namespace outside the root.

    ``plant: timing`` in /, ``arm1/plant: timing`` in /arm1: statuses of several arms
    relayed to one /diagnostics stay apart in an aggregator.
    """
    return name if namespace == '/' else f'{namespace.strip("/")}/{name}'


def step_stamp(step, control_period):
    """Return the sim-time stamp of control step ``step`` (t = step · control_period)."""
    sec, nanosec = split_nanoseconds(round(step * control_period * 1e9))
    return Time(sec=sec, nanosec=nanosec)
