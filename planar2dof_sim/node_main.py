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

import faulthandler
import gc
import signal
import sys
import time

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor


#: Longest single wait of the executor [s] (see :func:`bounded_spin`).
SPIN_WAKE_PERIOD = 0.1
#: Longest a node may take from the end of its spin to its exit [s] (see :func:`run`).
EXIT_DEADLINE = 5.0


class Throttle:
    """
    Let an event through at most once per period of wall time (throttled reports).

    :param period: shortest interval between two events [s]
    """

    def __init__(self, period=1.0):
        self.period = period
        self._last = None

    def ready(self):
        """Return whether the period has passed since the last event let through."""
        now = time.monotonic()
        if self._last is not None and now - self._last < self.period:
            return False
        self._last = now
        return True


def make_executor():
    """
    Return the executor every node of the set spins in: rclpy's EventsExecutor.

    It dispatches each ready callback from C++ events instead of rebuilding a wait set per
    callback as the default SingleThreadedExecutor does, which is most of a lockstep step's
    cost in Python (see README, Performance).
    """
    return EventsExecutor()


def bounded_spin(node, until=None):
    """
    Spin like rclpy.spin, but never wait longer than SPIN_WAKE_PERIOD at a time.

    On a signal, rclpy's (Jazzy) signal thread first wakes the executors and then shuts the
    contexts down. An executor woken in between finds the context still valid and starts a
    new, unbounded wait that nothing ends: the process hangs (seen by the recorder's tests
    under CPU load, a few signals in a hundred). A bounded wait sees the shut-down context.

    :param node: the node to spin
    :param until: optional callable; spinning also ends once it returns True
    """
    executor = make_executor()
    executor.add_node(node)
    try:
        while executor.context.ok() and not (until is not None and until()):
            executor.spin_once(timeout_sec=SPIN_WAKE_PERIOD)
    finally:
        executor.remove_node(node)


def freeze_start_up_objects():
    """
    Exempt everything alive after start-up from the garbage collector's full collections.

    The imported modules (numpy, scipy, numba's compiled code, rclpy, the message types)
    leave some 140 000 tracked objects, and one full (generation 2) collection over them
    took 61 ms here: a stall of 61 control periods whenever it came. Frozen, the same
    collection takes microseconds; what a step allocates and frees is still collected.
    """
    gc.collect()
    gc.freeze()


def run(name, make_node, spin=bounded_spin, args=None, exit_deadline=EXIT_DEADLINE):
    """
    Run a node until ``spin`` returns or a signal arrives; return the exit status.

    Once the spin has ended, the node has ``exit_deadline`` to tear down and exit: a node
    still alive then (a shutdown hang: one was seen twice in the tests) prints every
    thread's Python stack to stderr and exits with status 1 instead of hanging on.

    :param name: executable name, prefixed to error lines
    :param make_node: callable returning the node (may raise ValueError on bad parameters)
    :param spin: callable(node) -> exit status or None
    :param args: command-line arguments for rclpy.init
    :param exit_deadline: wall time from the end of the spin to the exit [s]
    :return: 0, the status ``spin`` returned, or 2 when the parameters were refused
    """
    # `kill -USR1` prints every thread's Python stack to stderr: what a hung node is doing.
    faulthandler.register(signal.SIGUSR1, all_threads=True)
    rclpy.init(args=args)
    node = None
    status = 0
    try:
        node = make_node()
        freeze_start_up_objects()
        status = spin(node) or 0
    except ValueError as error:  # ParameterError, TrajectoryError: one line naming the field
        print(f'{name}: {error}', file=sys.stderr)
        status = 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RuntimeError:
        # A signal between the executor's context check and its wait-set construction
        # raises RCLError ('the given context is not valid', ros2/ros2cli#854) instead of
        # ExternalShutdownException: still a shutdown. Anything else is a real error.
        if node is None or node.context.ok():
            raise
    finally:
        faulthandler.dump_traceback_later(exit_deadline, exit=True)
        if node is not None:
            farewell = node.farewell()
            node.destroy_node()
            if farewell:
                # The context may be gone after a signal: print rather than log.
                print(farewell, file=sys.stderr)
        rclpy.try_shutdown()
    return status
