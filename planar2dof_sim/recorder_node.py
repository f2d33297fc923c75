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
The recorder node: interface topics into a rosbag2 (Jazzy, MCAP) bag, untouched.

Every topic it is given must be in the interface table (:func:`interface.all_topics`); it
subscribes to each with the table's type and QoS in raw mode and appends the CDR bytes as
they arrive, time stamped with the wall-clock receive time [ns since the Unix epoch]. The
bag stores the table's QoS as the offered profile, so a replay reaches the same subscribers.

Once every subscription exists it logs ``recorder ready: <bag path>``. What it publishes is
its progress (``/recorder/progress``: the stamp of the newest /clock message it wrote, every
:data:`PROGRESS_PERIOD` of wall time), so that a plant can wait for a recorder that falls
behind instead of overrunning the publishers' history, and, latched, how many publishers
each of its subscriptions has matched (``/recorder/matched``): a reliable volatile reader
drops what a writer sent before the reader matched that writer, even once the writer has
matched the reader, so a plant waits for both sides before step 0.
On SIGINT or SIGTERM it takes what its subscriptions still hold, finishes the bag and exits
with status 0. Bad parameters are one error line and exit status 2, before any bag exists.

SIGKILL (or a crash) leaves the MCAP file without summary and metadata.yaml; ``bag_repair
<bag path>`` rebuilds a complete bag from it. Every chunk is handed to the operating system as
it is finished, and a timer ends the chunk being filled every ``flush_interval`` [s] of wall
time. Lost are at most the messages received in the last ``flush_interval`` or the last
``chunk_size`` bytes of them, whichever is less, plus those still in DDS: per topic at most
``history_depth`` delivered but not taken yet (a recorder that keeps up holds almost none),
and the publisher's depth (1000 for the streamed topics) not delivered yet. Without the
timer a slow topic could leave no chunk complete, and nothing would be recoverable.
test_recorder_faults.py checks the bound; README (Reliability) gives what a run lost.

A write error (a full disk, a file size limit) ends the recording: one error line naming the
bag and the OS error, exit status 3. The complete chunks written before it stay readable by a
non-seeking MCAP reader, and ``bag_repair`` makes a complete bag of them (it must: there is no
summary and no metadata.yaml).

Memory stays bounded: a message is written (and its bytes dropped) as it is taken, chunks
go to the operating system as they are finished, and what may wait in DDS is bounded by
``history_depth`` per topic, only while the recorder is behind. The recorder's cost per
message is the executor's dispatch plus the MCAP write; above the rate that covers (see
bench/recorder_throughput.py and README, Performance) it falls behind for good and, once a
history is full, drops the oldest.
"""

import functools
import importlib.util
import os
import sys
import time

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.clock import Clock
from rclpy.clock import ClockType
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.serialization import deserialize_message
from std_msgs.msg import String
import yaml

from . import interface, published_counts
from .bag import writer as bag_writer
from .node_main import bounded_spin, run
from .params import ParameterError

#: Accepted subscription history depths [messages]: a depth is memory held per topic only
#: while the recorder is behind; above a million one topic could hold gigabytes.
HISTORY_DEPTH_RANGE = (1, 1_000_000)

#: Default subscription history depth [messages]: 10 s of a 1 kHz topic.
HISTORY_DEPTH_DEFAULT = 10_000

#: Exit status after a write error: the bag is incomplete (see ``bag_repair``).
EXIT_WRITE_ERROR = 3

#: Start of the info line logged once every subscription exists; the launcher waits for it.
READY = 'recorder ready:'

#: Accepted MCAP chunk sizes [bytes]: below 4 KiB chunk overhead dominates, above 1 GB a
#: crash loses too much and readers must hold a whole chunk in memory.
CHUNK_SIZE_RANGE = (4096, 1_000_000_000)

#: Accepted flush intervals [s of wall time]: below 10 ms the executor would mostly end
#: near-empty chunks (each costs a chunk index entry and a compression call); above an hour
#: the chunk size alone bounds what a crash loses.
FLUSH_INTERVAL_RANGE = (0.01, 3600.0)

#: Default flush interval [s of wall time]: at 1 kHz per topic, 500 messages a crash may lose.
FLUSH_INTERVAL_DEFAULT = 0.5

#: Chunk compressions, with the Python module each one needs (None: built in).
COMPRESSIONS = {'zstd': 'zstandard', 'lz4': 'lz4', 'none': None}


def _descriptor(description, constraints):
    # dynamic_typing, so that a value of the wrong type reaches Recorder's checks and is
    # refused in one line naming it, rather than by a traceback from declare_parameter.
    return ParameterDescriptor(description=description, additional_constraints=constraints,
                               read_only=True, dynamic_typing=True)


def _is_int(value):
    # bool is an int subclass, but `n_joints: true` is a configuration mistake.
    return isinstance(value, int) and not isinstance(value, bool)


def _is_real(value):
    # `flush_interval:=1` arrives as an int; it means 1.0 s.
    return _is_int(value) or isinstance(value, float)


def _refuse(name, value, right_type, constraint):
    """Return the ParameterError for a refused value, worded as params.py words them."""
    problem = 'out of range' if right_type else 'of the wrong type'
    return ParameterError(f'{name} = {value!r} is {problem}: must be {constraint}')


#: Wall time between two /recorder/progress messages [s].
PROGRESS_PERIOD = 0.02


class Recorder(Node):
    """
    Record interface topics into one bag; see the module docstring.

    Parameters (all read-only):

    - ``bag_path`` (string, required): bag directory to create; it must not exist.
    - ``topics`` (string array): topics to record, each a relative name of the interface
      table, subscribed in the recorder's namespace and stored in the bag under its fully
      qualified name (``joint_states`` is /arm1/joint_states under ``-r __ns:=/arm1``, as
      ``ros2 bag record`` names it); default: every topic of a run with ``n_joints`` joints.
    - ``n_joints`` (int >= 1, default 2): number of joints, which decides the per-joint
      topics (``jointN/reaction``) the table holds.
    - ``joint_names`` (string array): the joints' names instead (a URDF arm's), which give
      the per-joint topics (``<name>/reaction``); default joint1 … joint<n_joints>.
    - ``chunk_size`` (int, 4096 … 1e9 bytes, default 1048576): MCAP chunk size.
    - ``compression`` ('zstd', 'lz4' or 'none', default 'zstd'): chunk compression.
    - ``flush_interval`` (float, 0.01 … 3600 s of wall time, default 0.5): the chunk being
      filled is ended and handed to the OS this often, which bounds what SIGKILL loses.
    - ``fsync_every`` (int >= 0 chunks, default 0 = never): also force every this many
      finished chunks to the disk, against power loss (SIGKILL needs no fsync).
    - ``history_depth`` (int, 1 … 1e6 messages, default 10000): keep-last depth of every
      subscription, what may wait for the recorder per topic while it is busy (10 s at
      1 kHz); deeper than the publishers' 100 so that a recorder that falls behind for a
      moment (CPU contention, a chunk compression) catches up instead of dropping.

    :raises planar2dof_sim.params.ParameterError: a parameter is invalid or the bag exists;
        the error has been logged and the node destroyed.
    """

    def __init__(self, **kwargs):
        """Validate the parameters, create the bag and subscribe to every topic."""
        super().__init__('recorder', **kwargs)
        self._bag = None
        self._closed = False
        self._recorded = {}  # fully qualified name: (topic, subscription), in parameter order
        self._matched = {}  # fully qualified name: publishers its subscription matched
        self._clock_name = self.resolve_topic_name(interface.CLOCK.name)
        self._newest_clock = None  # CDR bytes of the newest clock message written
        # What each node of the set says it published (published_counts), newest per node.
        self._counts_name = self.resolve_topic_name(interface.PUBLISHED_COUNTS.name)
        self.reports = {}
        self._progress_sent = None
        try:
            self._start()
        except Exception as error:
            if isinstance(error, ParameterError):
                self.get_logger().error(str(error))
                error.logged = True  # node_main.run prints no second line
            if self._bag is not None:
                self._bag.close()  # an empty bag, but a readable one
            self.destroy_node()
            raise
        self.get_logger().info(f'{READY} {self._bag.path}')

    def _declare(self, name, default, description, constraints):
        descriptor = _descriptor(description, constraints)
        return self.declare_parameter(name, default, descriptor).value

    def _start(self):
        bag_path = self._declare('bag_path', '', 'bag directory to create (required)',
                                 'a path that does not exist yet')
        if not isinstance(bag_path, str) or not bag_path:
            raise _refuse('bag_path', bag_path, isinstance(bag_path, str),
                          'a directory path that does not exist yet (the parameter is '
                          'required)')
        n_joints = self._declare('n_joints', 2, 'number of joints (decides the per-joint '
                                 'topics)', 'an integer >= 1')
        if not _is_int(n_joints) or n_joints < 1:
            raise _refuse('n_joints', n_joints, _is_int(n_joints), 'an integer >= 1')
        joint_names = self._declare('joint_names', None, 'joint names (decide the per-joint '
                                    'topics; default: joint1 … joint<n_joints>)',
                                    'a list of distinct names, e.g. the URDF joint names')
        if joint_names is None:
            joint_names = interface.joint_names(n_joints)
        is_names = (isinstance(joint_names, list) and joint_names
                    and all(isinstance(name, str) and name for name in joint_names))
        if not is_names or len(set(joint_names)) != len(joint_names):
            raise _refuse('joint_names', joint_names, is_names,
                          'a list of distinct non-empty joint names')
        table = {topic.name: topic for topic in interface.all_topics(joint_names)}
        # A name as resolved in this namespace (/joint_states, /arm1/joint_states) is the same
        # topic, as ros2 bag record takes it.
        resolved = {self.resolve_topic_name(name): name for name in table}
        names = self._declare('topics', list(table), 'topics to record (default: all)',
                              'relative names from the interface table: ' + ', '.join(table))
        is_list = isinstance(names, list) and all(isinstance(name, str) for name in names)
        if not is_list or not names:
            raise _refuse('topics', names, is_list,
                          'a non-empty list of topic names from: ' + ', '.join(table))
        names = [resolved.get(name, name) for name in names]
        for name in names:
            if name not in table:
                raise ParameterError(f'topics: unknown topic {name!r}; known topics (with '
                                     f'n_joints = {n_joints}), relative or as resolved here: '
                                     + ', '.join(resolved))
            if names.count(name) > 1:
                raise ParameterError(f'topics: {name!r} is listed {names.count(name)} times; '
                                     'list each topic once')
        low, high = CHUNK_SIZE_RANGE
        chunk_size = self._declare('chunk_size', bag_writer.DEFAULT_CHUNK_SIZE,
                                   'MCAP chunk size [bytes]', f'an integer in {low} … {high}')
        if not _is_int(chunk_size) or not low <= chunk_size <= high:
            raise _refuse('chunk_size', chunk_size, _is_int(chunk_size),
                          f'an integer in {low} … {high} [bytes]')
        compression = self._declare('compression', 'zstd', 'MCAP chunk compression',
                                    'one of ' + ', '.join(map(repr, COMPRESSIONS)))
        if compression not in COMPRESSIONS:
            raise _refuse('compression', compression, isinstance(compression, str),
                          'one of ' + ', '.join(map(repr, COMPRESSIONS)))
        module = COMPRESSIONS[compression]
        if module is not None and importlib.util.find_spec(module) is None:
            raise ParameterError(f'compression = {compression!r} needs the Python module '
                                 f'{module!r}, which is not installed; use one of '
                                 + ', '.join(map(repr, COMPRESSIONS)))
        low, high = FLUSH_INTERVAL_RANGE
        flush_interval = self._declare('flush_interval', FLUSH_INTERVAL_DEFAULT,
                                       'wall time between forced ends of the chunk being '
                                       'filled [s]', f'a number in {low} … {high}')
        if not _is_real(flush_interval) or not low <= flush_interval <= high:
            raise _refuse('flush_interval', flush_interval, _is_real(flush_interval),
                          f'a number in {low} … {high} [s]')
        fsync_every = self._declare('fsync_every', 0, 'fsync every this many chunks [chunks] '
                                    '(0: never)', 'an integer >= 0')
        if not _is_int(fsync_every) or fsync_every < 0:
            raise _refuse('fsync_every', fsync_every, _is_int(fsync_every),
                          'an integer >= 0 [chunks]')
        low, high = HISTORY_DEPTH_RANGE
        self._history_depth = self._declare(
            'history_depth', HISTORY_DEPTH_DEFAULT, 'keep-last depth of every subscription '
            '[messages]', f'an integer in {low} … {high}')
        if not _is_int(self._history_depth) or not low <= self._history_depth <= high:
            raise _refuse('history_depth', self._history_depth, _is_int(self._history_depth),
                          f'an integer in {low} … {high} [messages]')

        topics = [table[name] for name in names]
        for topic in topics:
            # Fails on a missing .msg file before the bag directory exists, not after.
            bag_writer.message_definition(topic.type_name)
        try:
            self._bag = bag_writer.BagWriter(bag_path, chunk_size=chunk_size,
                                             compression=compression, fsync_every=fsync_every)
        except OSError as error:
            # FileExistsError also comes from a parent that is a file, not a directory.
            if isinstance(error, FileExistsError) and os.path.lexists(bag_path):
                raise ParameterError(f'bag_path = {bag_path!r} already exists; refusing to '
                                     'overwrite it: give a new directory') from None
            raise ParameterError(f'bag_path = {bag_path!r} cannot be created: {error}') from None
        self._matched_report = self.create_publisher(interface.RECORDER_MATCHED.type,
                                                     interface.RECORDER_MATCHED.name,
                                                     interface.RECORDER_MATCHED.qos)
        for topic in topics:
            name = self.resolve_topic_name(topic.name)
            self._bag.add_topic(name, topic.type_name,
                                bag_writer.QosDescription.from_rclpy(topic.qos))
            self._matched[name] = 0
            subscription = self.create_subscription(
                topic.type, topic.name, functools.partial(self._receive, name),
                self._subscription_qos(topic.qos), raw=True,
                event_callbacks=SubscriptionEventCallbacks(
                    matched=functools.partial(self._on_matched, name)))
            self._recorded[name] = (topic, subscription)
        self._report_matched()
        # Wall time, also when the node runs on sim time: the bound is on what a crash loses.
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(flush_interval, self._bag.flush, clock=steady)
        if self._clock_name in self._recorded:
            self._progress = self.create_publisher(interface.RECORDER_PROGRESS.type,
                                                   interface.RECORDER_PROGRESS.name,
                                                   interface.RECORDER_PROGRESS.qos)
            self.create_timer(PROGRESS_PERIOD, self._publish_progress, clock=steady)

    def _subscription_qos(self, offered):
        """Return the table's QoS with the recorder's own history depth (matching ignores it)."""
        return QoSProfile(history=offered.history, depth=self._history_depth,
                          reliability=offered.reliability, durability=offered.durability)

    @property
    def bag_path(self):
        """Return the bag directory (an absolute path)."""
        return self._bag.path

    @property
    def write_error(self):
        """Return the bag.writer.BagWriteError that ended the recording, or None."""
        return self._bag.error

    def _receive(self, topic, cdr_bytes):
        """
        Write the message the executor took, then those queued behind it on its topic.

        Taking a message here costs a fraction of a round of rclpy's executor for it, so a
        backlog is worked off before the history overflows: against a publisher flat out the
        recorder keeps several times the messages it keeps with one round per message.
        """
        self._write(topic, cdr_bytes)
        self._take_pending(topic, self._recorded[topic][1])

    def _write(self, topic, cdr_bytes):
        now_ns = time.time_ns()
        self._bag.write(topic, cdr_bytes, now_ns, now_ns)
        if topic == self._clock_name:
            self._newest_clock = cdr_bytes
        elif topic == self._counts_name:
            self._note_report(cdr_bytes)

    def _note_report(self, cdr_bytes):
        """Keep a node's report of what it published (a malformed one is only logged)."""
        try:
            node, counts = published_counts.parse_report(
                deserialize_message(cdr_bytes, interface.PUBLISHED_COUNTS.type).data)
        except published_counts.CountsError as error:
            self.get_logger().warning(f'{self._counts_name}: a report was not understood '
                                      f'({error}); it is recorded, not checked')
            return
        self.reports[node] = counts

    def completeness(self):
        """Return the line on whether the bag holds what every reporting node published."""
        return published_counts.completeness_line(self.reports, self.counts())

    def _on_matched(self, topic, info):
        """Keep the publishers one subscription has matched, and say so."""
        self._matched[topic] = info.current_count
        self._report_matched()

    def _report_matched(self):
        """Publish (latched) how many publishers each recorded topic has matched."""
        self._matched_report.publish(String(data=yaml.safe_dump(self._matched)))

    def _publish_progress(self):
        """Publish the stamp of the newest /clock written, when it changed."""
        if self._newest_clock is None or self._newest_clock is self._progress_sent:
            return
        self._progress.publish(deserialize_message(self._newest_clock, interface.CLOCK.type))
        self._progress_sent = self._newest_clock

    def counts(self):
        """Return {topic: messages written so far}, topics in parameter order."""
        return {name: self._bag.message_count(name) for name in self._recorded}

    def _take_pending(self, name, subscription):
        """
        Write what a subscription holds but the executor has not taken yet.

        At most a history depth of messages can wait, which also bounds the loop against a
        publisher that keeps sending. Their log time is the time they are taken here.
        """
        with subscription.handle:
            for _ in range(self._history_depth):
                taken = subscription.handle.take_message(subscription.msg_type, True)
                if taken is None:
                    break
                self._write(name, taken[0])

    def _drain(self):
        """
        Write what every subscription still holds (see :meth:`_take_pending`).

        A signal stops the executor at once; messages DDS had already delivered (and
        acknowledged) to this node would be lost with the node.
        """
        for name, (_, subscription) in self._recorded.items():
            try:
                self._take_pending(name, subscription)
            except RuntimeError as error:
                # rclpy's InvalidHandle and RCLError: the bag is closed regardless, so what
                # was recorded stays readable.
                self.get_logger().warning(f'could not take pending messages of '
                                          f'{name}: {error}')

    def close(self):
        """
        Finish the bag: take pending messages (see :meth:`_drain`), then close it.

        Closing writes the MCAP summary and metadata.yaml. Idempotent. It does not log: see
        :func:`record`, which logs the summary it returns. After a write error (see
        :attr:`write_error`, also for one while closing) the bag is left as it is.

        :returns: The summary line, ``recorded <total> messages: {topic: count, …} to <path>``,
            or after a write error ``took <total> messages: {…} before the write error``.
        """
        if not self._closed:
            self._closed = True
            try:
                if self.write_error is None:
                    self._drain()
                    self._bag.close()
            except bag_writer.BagWriteError:
                pass  # the bag keeps it: write_error
        counts = self.counts()
        listing = ', '.join(f'{name}: {count}' for name, count in counts.items())
        if self.write_error is not None:
            return f'took {sum(counts.values())} messages: {{{listing}}} before the write error'
        return f'recorded {sum(counts.values())} messages: {{{listing}}} to {self._bag.path}'

    def farewell(self):
        """Return the line printed at exit: none, :func:`record` logged the bag's summary."""
        return ''


def record(node):
    """
    Spin the recorder until a stop request or a write error, then finish its bag.

    A signal or the launcher's exit ends the spin between callbacks (:func:`node_main.init`),
    never in the middle of a bag write. The bag is finished here, with the context still
    valid and before :func:`node_main.run` arms its exit deadline, so the deadline never cuts
    a bag close short; it is finished too when the spin raised (then the error propagates).

    :param node: the :class:`Recorder`
    :returns: 0 after a stop request (bag finished), :data:`EXIT_WRITE_ERROR` after a write
        error (bag incomplete).
    """
    try:
        bounded_spin(node)
    except bag_writer.BagWriteError:
        pass  # from a callback; the node keeps it (write_error) and it is logged below
    finally:
        summary = node.close()
        if node.write_error is not None:
            node.get_logger().error(f'{node.write_error}; recording stopped: bag_repair '
                                    f'{node.bag_path} rebuilds the bag from what was '
                                    'written')
        node.get_logger().info(summary)
        line = node.completeness()
        (node.get_logger().error if published_counts.is_short(line) else
         node.get_logger().info)(line)
    return EXIT_WRITE_ERROR if node.write_error is not None else 0


def main(args=None):
    """
    Run the recorder until a signal, a write error or the launcher's exit; return the status.

    :returns: 0 after a stop request (bag finished), 2 for invalid parameters (or an invalid
        launcher variable), 3 after a write error (bag incomplete).
    """
    return run('recorder', Recorder, record, args)


if __name__ == '__main__':
    sys.exit(main())
