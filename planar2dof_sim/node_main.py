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
The ``main()`` of every node (plant, trajectory, pid, recorder), written once: :func:`run`.

The pattern of ros2/examples ``rclpy/topics`` (init, build the node, spin, leave quietly on
SIGINT/SIGTERM), except for how a signal ends the spin: it only requests a stop
(:data:`STOP`), the spin ends between two callbacks, and the context is shut down after the
node was destroyed. rclpy's own handlers (Jazzy) shut the context down from their thread
whatever the main thread is doing: a callback running then fails at its next publish
("publisher's context is invalid"), which the EventsExecutor logs as FATAL with a traceback.

A node started by ``launch.sh`` also stops, the same way, once the launcher is gone (even
SIGKILLed): the launcher's PID is in :data:`LAUNCHER_PID_VARIABLE`.
"""

import faulthandler
import gc
import os
import select
import signal
import sys
import threading
import time

import rclpy
from rclpy.duration import Duration
from rclpy.experimental import EventsExecutor
from rclpy.publisher import Publisher
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import String

from . import interface
from .published_counts import report_text


#: Longest single wait of the executor [s] (see :func:`bounded_spin`).
SPIN_WAKE_PERIOD = 0.1
#: Longest a node may take from the end of its spin to its exit [s] (see :func:`run`).
EXIT_DEADLINE = 5.0
#: Exit status for invalid parameters (as argparse uses for bad command lines).
EXIT_BAD_PARAMETER = 2
#: Longest wait at a node's exit for every subscriber's acknowledgement of what it published
#: [s of wall time]: more than one of Fast DDS's default 3 s heartbeat periods, after which a
#: sample the transport dropped (a busy recorder's full queue) is sent again; a writer gone
#: before that takes it with it. Below the 10 s a launcher waits before it kills. With the
#: project's profile (config/fastdds_profile.xml, set by scripts/env.sh) heartbeats come
#: every 100 ms and the wait is that short.
ACK_TIMEOUT = 5.0
#: Environment variable with the PID of the process that started the node (launch.sh sets it).
LAUNCHER_PID_VARIABLE = 'PLANAR2DOF_SIM_LAUNCHER_PID'
#: Signals that request a stop (see :func:`init`).
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class StopRequest:
    """
    The process-wide request to end the spin, with its reason.

    Set by a signal handler (on the main thread) or by the launcher watch (its own thread),
    read by :func:`bounded_spin` between callbacks. A plain attribute, no lock: a signal
    handler waiting for a lock its own thread holds would never return.
    """

    def __init__(self):
        self.reason = None

    def request(self, reason):
        """Request the stop, unless one is requested already (the first reason stays)."""
        if self.reason is None:
            self.reason = reason


#: This process's stop request.
STOP = StopRequest()


class Throttle:
    """
    Let an event through at most once per period of wall time (throttled reports).

    :param period: shortest interval between two events [s]
    :param wait_first: hold the first event back for a period too (a wait is reported only
        once it has lasted that long)
    """

    def __init__(self, period=1.0, wait_first=False):
        self.period = period
        self._last = time.monotonic() if wait_first else None

    def ready(self):
        """Return whether the period has passed since the last event let through."""
        now = time.monotonic()
        if self._last is not None and now - self._last < self.period:
            return False
        self._last = now
        return True


class CountedPublisher(Publisher):
    """
    An rclpy publisher that counts the messages it sent (see :func:`publish_counts`).

    :ivar sent: messages published so far, re-sent ones included
    """

    def __init__(self, *args, **kwargs):
        """Create the publisher (rclpy's arguments), with nothing sent yet."""
        super().__init__(*args, **kwargs)
        self.sent = 0

    def publish(self, msg):
        """Publish a message (an object or its CDR bytes) and count it."""
        super().publish(msg)
        self.sent += 1


def counted_publisher(node, topic, **kwargs):
    """
    Return a :class:`CountedPublisher` of an interface topic (its type, name and QoS).

    :param node: the rclpy node
    :param topic: :class:`planar2dof_sim.interface.Topic`
    :param kwargs: more keywords of ``Node.create_publisher`` (``event_callbacks``)
    """
    return node.create_publisher(topic.type, topic.name, topic.qos,
                                 publisher_class=CountedPublisher, **kwargs)


class PublishedCounts:
    """
    A node's report of what its counted publishers sent, on ``published_counts`` (latched).

    The publisher is made when the node has been built, long before the report goes out at
    the node's end, so that the recorder has matched it by then.
    """

    def __init__(self, node):
        self.node = node
        self._publisher = node.create_publisher(
            interface.PUBLISHED_COUNTS.type, interface.PUBLISHED_COUNTS.name,
            interface.PUBLISHED_COUNTS.qos)

    def counts(self):
        """Return {fully qualified topic: messages sent} of every counted publisher."""
        counts = {}
        for publisher in self.node.publishers:
            if isinstance(publisher, CountedPublisher):
                counts[publisher.topic_name] = counts.get(publisher.topic_name, 0) + (
                    publisher.sent)
        return counts

    def publish(self):
        """Publish the counts (see :mod:`planar2dof_sim.bag.completeness`)."""
        self._publisher.publish(String(data=report_text(
            self.node.get_fully_qualified_name(), self.counts())))


def make_executor():
    """
    Return the executor every node of the set spins in: rclpy's EventsExecutor.

    It dispatches each ready callback from C++ events instead of rebuilding a wait set per
    callback as the default SingleThreadedExecutor does, which is most of a lockstep step's
    cost in Python (see README, Performance).
    """
    return EventsExecutor()


def nodes_of(made):
    """Return a node, or a list of nodes (one process of several), as a list."""
    return list(made) if isinstance(made, (list, tuple)) else [made]


def bounded_spin(node, until=None):
    """
    Spin like rclpy.spin until a stop is requested, never waiting longer than SPIN_WAKE_PERIOD.

    A stop request (:data:`STOP`) wakes nothing: the bounded wait is what lets the loop see it,
    within SPIN_WAKE_PERIOD [s] of wall time after the callback running then has returned.
    Every node logs the reason, e.g. ``SIGINT received; stopping``.

    :param node: the node to spin, or a list of nodes spun by one executor (a node set
        composed in one process)
    :param until: optional callable; spinning also ends once it returns True
    """
    nodes = nodes_of(node)
    executor = make_executor()
    for each in nodes:
        executor.add_node(each)
    try:
        while (STOP.reason is None and executor.context.ok()
               and not (until is not None and until())):
            executor.spin_once(timeout_sec=SPIN_WAKE_PERIOD)
    finally:
        for each in nodes:
            executor.remove_node(each)
    if STOP.reason is not None:
        for each in nodes:
            each.get_logger().info(f'{STOP.reason}; stopping')


def _request_stop(signum, _frame):
    STOP.request(f'{signal.Signals(signum).name} received')
    # A second signal takes the default action: a node stuck in a callback, which never
    # returns to the spin loop, can still be ended without SIGKILL.
    for other in STOP_SIGNALS:
        signal.signal(other, signal.SIG_DFL)


def _wait_for_exit(pidfd, reason):
    poller = select.poll()
    poller.register(pidfd, select.POLLIN)  # a pidfd is readable once its process has exited
    poller.poll()
    os.close(pidfd)
    STOP.request(reason)


def watch_launcher(environ=os.environ):
    """
    Request a stop once the process named by LAUNCHER_PID_VARIABLE has exited.

    A pidfd refers to that very process, so a reused PID cannot pass for it, and a daemon
    thread blocks on it: no polling. The launcher is not the parent with ``ros2 run`` (its
    wrapper is), hence no PR_SET_PDEATHSIG. Without the variable nothing is watched.

    :param environ: the environment to read the variable from
    :return: the watching thread, or None (no variable, or the launcher is gone already:
        then the stop is requested at once)
    :raises ValueError: the variable is not a process id
    """
    value = environ.get(LAUNCHER_PID_VARIABLE)
    if value is None:
        return None
    if not value.isdigit() or int(value) < 1:
        raise ValueError(f'{LAUNCHER_PID_VARIABLE} = {value!r} is not a process id')
    reason = f'launcher {value} is gone'
    try:
        pidfd = os.pidfd_open(int(value))
    except ProcessLookupError:
        STOP.request(reason)
        return None
    thread = threading.Thread(target=_wait_for_exit, args=(pidfd, reason),
                              name='launcher watch', daemon=True)
    thread.start()
    return thread


def init(args=None):
    """
    Initialise rclpy for one node process; SIGINT, SIGTERM and the launcher's exit stop it.

    rclpy installs no signal handlers: a stop signal sets :data:`STOP` instead of shutting the
    context down under a running callback (see the module docstring). They are installed
    after rclpy.init, so a signal while rcl initialises still ends the process at once.

    :param args: command-line arguments for rclpy.init
    :raises ValueError: LAUNCHER_PID_VARIABLE is set but not a process id
    """
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    for signum in STOP_SIGNALS:
        signal.signal(signum, _request_stop)
    watch_launcher()


def freeze_start_up_objects():
    """
    Exempt everything alive after start-up from the garbage collector's full collections.

    The imported modules (numpy, scipy, numba's compiled code, rclpy, the message types)
    leave some hundred thousand tracked objects, and one full (generation 2) collection
    walks them all: a stall of many control periods whenever it came. Frozen, they are no
    longer walked; what a step allocates and frees is still collected.
    """
    gc.collect()
    gc.freeze()


def flush_publishers(node, timeout=ACK_TIMEOUT):
    """
    Wait until every subscriber acknowledged what the node's publishers sent (reliable QoS).

    A topic still unacknowledged after ``timeout`` (a subscriber gone without a goodbye, or
    one that did not catch up) is named in a warning.

    :param timeout: wall time the whole wait may take [s]
    :return: the names of the topics left unacknowledged
    """
    deadline = time.monotonic() + timeout
    late = [publisher.topic_name for publisher in node.publishers
            if not publisher.wait_for_all_acked(Duration(
                seconds=max(0.0, deadline - time.monotonic())))]
    if late:
        node.get_logger().warning(
            f'not every subscriber acknowledged {", ".join(late)} within {timeout:g} s; '
            'they may have missed the last messages')
    return late


def run(name, make_node, spin=bounded_spin, args=None, exit_deadline=EXIT_DEADLINE):
    """
    Run a node until ``spin`` returns (after a stop request: see :func:`init`); return the status.

    Once ``spin`` has returned, a node with counted publishers reports what they sent
    (:class:`PublishedCounts`), then it waits (:func:`flush_publishers`) until its
    subscribers have what it published, so that nothing a recorder still needed is lost with
    the process. Then (or once ``spin`` raised) it has ``exit_deadline`` to tear down and
    exit: a node still alive then (a shutdown hang: one was seen twice in the tests) prints
    every thread's Python stack to stderr and exits with status 1 instead of hanging on.
    Work that must not be cut short (the recorder finishing its bag) belongs in ``spin``,
    before the deadline is armed, not in the node's ``farewell``.

    A ValueError while the node is built (ParameterError, TrajectoryError, a bad launcher
    variable) is one line naming the field, ``name: <error>`` (not printed again when the
    error carries ``logged = True``: the node logged it), and exit status 2. Raised later,
    from a callback, it is a real error: it propagates with its traceback.

    :param name: executable name, prefixed to error lines
    :param make_node: callable returning the node, or a list of nodes that share this process
        (may raise ValueError on bad parameters)
    :param spin: callable(what make_node returned) -> exit status or None
    :param args: command-line arguments for rclpy.init
    :param exit_deadline: wall time from the end of the spin to the exit [s]
    :return: 0, the status ``spin`` returned, or :data:`EXIT_BAD_PARAMETER` when the
        parameters (or the launcher variable) were refused
    """
    # `kill -USR1` prints every thread's Python stack to stderr: what a hung node is doing.
    faulthandler.register(signal.SIGUSR1, all_threads=True)
    made = None
    try:
        try:
            init(args)
            made = make_node()
        except ValueError as error:
            if not getattr(error, 'logged', False):
                print(f'{name}: {error}', file=sys.stderr)
            return EXIT_BAD_PARAMETER
        nodes = nodes_of(made)
        counted = [PublishedCounts(node) for node in nodes if any(
            isinstance(publisher, CountedPublisher)
            for publisher in getattr(node, 'publishers', ()))]
        freeze_start_up_objects()
        status = spin(made) or 0
        for report in counted:
            report.publish()
        for node in nodes:
            flush_publishers(node)
        return status
    finally:
        faulthandler.dump_traceback_later(exit_deadline, exit=True)
        for node in nodes_of(made) if made is not None else ():
            farewell = node.farewell()
            node.destroy_node()
            if farewell:
                print(farewell, file=sys.stderr)
        rclpy.try_shutdown()
