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
``container``: plant, trajectory and PIDs as nodes of one process, on one executor.

:usage: ``container [--plant] [--trajectory] [--pid NODE=JOINT …] [--ros-args …]``

What a ROS component container does for C++ nodes: each node stays its own ROS node, with
its own name, parameters (``ros2 param set /pid_joint1 kp …``), topics and namespace, so the
graph, the bag and the tools see the same node set as with one process per node. What
changes is the cost of a message between them: Fast DDS hands a sample from a writer to a
reader of the same process without a socket, and one executor wakes once for what several
processes each woke for. ``launch.sh`` starts the node set this way unless
``--separate-processes``; a node of another process (``ros2 run planar2dof_sim pid``, a
user's controller) still closes the loop.

The ``--ros-args`` apply to every node, as launch.sh's common arguments do (a parameter file,
``-p plant.mode:=…``, ``-r __ns:=/arm1``); ``--pid pid_joint1=joint1`` adds a PID named
``pid_joint1`` for joint ``joint1`` (``-r __node:=pid_joint1 -p joint_name:=joint1`` of its
own). With the plant in the set the process ends when the plant's run does, with its exit
status; else on SIGINT or SIGTERM. Bad parameters of any node: one line naming the field,
exit status 2, no node left running.
"""

import argparse
import sys
import time

from rclpy.utilities import remove_ros_args

from .node_main import bounded_spin, run
from .pid_node import JointPid
from .plant_node import Plant
from .trajectory_node import Trajectory


def parse(args):
    """
    Return the nodes asked for: (plant?, trajectory?, [(node name, joint name)]).

    :param args: the process's arguments, ``--ros-args`` blocks included (left to rclpy)
    """
    parser = argparse.ArgumentParser(prog='container', description=__doc__.split('\n')[1])
    parser.add_argument('--plant', action='store_true', help='the plant node')
    parser.add_argument('--trajectory', action='store_true', help='the trajectory node')
    parser.add_argument('--pid', action='append', default=[], metavar='NODE=JOINT',
                        help='a PID node named NODE for joint JOINT (repeat per joint)')
    options = parser.parse_args(remove_ros_args(args)[1:])
    pids = []
    for item in options.pid:
        node, _, joint = item.partition('=')
        if not node or not joint:
            parser.error(f'--pid {item!r}: give NODE=JOINT, e.g. pid_joint1=joint1')
        pids.append((node, joint))
    if not (options.plant or options.trajectory or pids):
        parser.error('no node: give --plant, --trajectory and/or --pid NODE=JOINT')
    return options.plant, options.trajectory, pids


def make_nodes(args, plant, trajectory, pids):
    """
    Build the nodes in this process's context; on a refused parameter destroy those built.

    :return: list of nodes, the plant (if any) first
    """
    nodes = []
    try:
        if plant:
            nodes.append(Plant(args))
        if trajectory:
            nodes.append(Trajectory())
        for node, joint in pids:
            nodes.append(JointPid(cli_args=['--ros-args', '-r', f'__node:={node}',
                                            '-p', f'joint_name:={joint}']))
    except Exception:
        for built in nodes:
            built.destroy_node()
        raise
    return nodes


#: Wall time the PIDs of the process may take to answer the plant's last state [s].
LAST_ANSWER_TIMEOUT = 2.0


def spin_nodes(nodes):
    """
    Spin the nodes on one executor until the plant's run is complete (or a signal).

    Then the PIDs of the process answer the last state too, as they do in processes of
    their own (which run on until the launcher stops them): the bag holds the same messages.
    One spin throughout: a new executor would not hear of a message that came before it.
    """
    plant = nodes[0] if isinstance(nodes[0], Plant) else None
    if plant is None:
        bounded_spin(nodes)
        return 0
    pids = [node for node in nodes if isinstance(node, JointPid)]
    ended = []  # wall time the plant's run ended [s], once it has

    def over():
        if not plant.done:
            return False
        if not ended:
            ended.append(time.monotonic())
        return (plant.exit_code != 0 or time.monotonic() - ended[0] > LAST_ANSWER_TIMEOUT
                or all(pid.reply.last_step >= plant.step for pid in pids))

    bounded_spin(nodes, until=over)
    return plant.exit_code


def main(args=None):
    """Run the asked-for nodes in this process until the run is complete (or a signal)."""
    args = list(sys.argv if args is None else args)
    asked = parse(args)
    return run('container', lambda: make_nodes(args, *asked), spin_nodes, args)


if __name__ == '__main__':
    sys.exit(main())
