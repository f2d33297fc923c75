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
The ``main()`` of the plant, trajectory and pid nodes, written once.

The pattern of ros2/examples ``rclpy/topics``: init, build the node, spin, and leave
quietly on SIGINT/SIGTERM (KeyboardInterrupt or ExternalShutdownException).
"""

import sys

import rclpy
from rclpy.executors import ExternalShutdownException


def run(name, make_node, spin=rclpy.spin, args=None):
    """
    Run a node until ``spin`` returns or a signal arrives; return the exit status.

    :param name: executable name, prefixed to error lines
    :param make_node: callable returning the node (may raise ValueError on bad parameters)
    :param spin: callable(node) -> exit status or None
    :param args: command-line arguments for rclpy.init
    :return: 0, the status ``spin`` returned, or 2 when the parameters were refused
    """
    rclpy.init(args=args)
    node = None
    status = 0
    try:
        node = make_node()
        status = spin(node) or 0
    except ValueError as error:  # ParameterError, TrajectoryError: one line naming the field
        print(f'{name}: {error}', file=sys.stderr)
        status = 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            farewell = node.farewell()
            node.destroy_node()
            if farewell:
                # The context may be gone after a signal: print rather than log.
                print(farewell, file=sys.stderr)
        rclpy.try_shutdown()
    return status
