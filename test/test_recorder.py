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
Tests of the recorder node: the installed executable, real DDS on loopback, real signals.

The recorder runs as a subprocess with its own ROS_DOMAIN_ID (151…159 belong to this file);
an in-test node publishes to it, a signal stops it, and the bag is read back with rosbags
and mcap_ros2, two readers independent of planar2dof_sim.bag.writer. No process outlives a test.
"""

import os
from pathlib import Path
import signal
import subprocess
import time

from ament_index_python.packages import get_package_prefix
from builtin_interfaces.msg import Duration
from builtin_interfaces.msg import Time
from harness.bag_checks import assert_same_fields
from harness.bag_checks import read_with_rosbags
from harness.subprocess_lines import LineNotSeen, LineProcess
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from planar2dof_sim import interface
from planar2dof_sim.bag import writer as bag_writer
from planar2dof_sim.recorder_node import Recorder
import pytest
import rclpy
from rclpy.duration import Duration as RclpyDuration
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rosbags.interfaces import QosDurability
from rosbags.interfaces import QosReliability
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Header
from trajectory_msgs.msg import JointTrajectory
from trajectory_msgs.msg import JointTrajectoryPoint

RECORDER = Path(get_package_prefix('planar2dof_sim')) / 'lib' / 'planar2dof_sim' / 'recorder'

DOMAIN_SIGINT = 151
DOMAIN_SIGTERM = 152
DOMAIN_BAD_PARAMETERS = 153
DOMAIN_IN_PROCESS = 154

TOPICS = ['/joint_states', '/clock', '/planned_trajectory']
MESSAGES_PER_TOPIC = 25  # per streamed topic; below STREAM_QOS's depth, so none can drop

READY_TIMEOUT_S = 30.0  # interpreter start, rclpy import, DDS participant: slow on a busy CI
EXIT_TIMEOUT_S = 5.0
DDS_TIMEOUT_S = 10.0


def _joint_state(i):
    return JointState(
        header=Header(stamp=Time(sec=i, nanosec=1_000_000 * i), frame_id=''),
        name=['joint1', 'joint2'],
        position=[0.01 * i, -1.0 / (i + 3)],
        velocity=[0.5 * i, 2.0],
        effort=[1e-3 * i, -0.25 * i])


def _clock(i):
    return Clock(clock=Time(sec=i // 1000, nanosec=(i % 1000) * 1_000_000 + 7))


def _plan():
    points = [JointTrajectoryPoint(positions=[0.1 * k, -0.2 * k], velocities=[1.0, -1.0 * k],
                                   accelerations=[], effort=[],
                                   time_from_start=Duration(sec=k // 100,
                                                            nanosec=(k % 100) * 10_000_000))
              for k in range(50)]
    return JointTrajectory(header=Header(frame_id='plan'), joint_names=['joint1', 'joint2'],
                           points=points)


class RecorderProcess(LineProcess):
    """The installed recorder executable as a subprocess, its output read by a thread."""

    def __init__(self, domain_id, log_dir, parameters):
        """
        Start the recorder.

        :param domain_id: ROS_DOMAIN_ID of the subprocess.
        :param log_dir: ROS_LOG_DIR of the subprocess, so no log lands in the repository.
        :param parameters: 'name:=value' strings, each passed as ``-p name:=value``.
        """
        if not os.access(RECORDER, os.X_OK):
            pytest.fail(f'{RECORDER} is missing: run scripts/setup.sh (colcon build) first')
        # The environment of scripts/env.sh (or colcon test) is this process's.
        env = dict(os.environ, ROS_DOMAIN_ID=str(domain_id),
                   ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', ROS_LOG_DIR=str(log_dir),
                   RCUTILS_COLORIZED_OUTPUT='0', PYTHONUNBUFFERED='1',
                   # SIGABRT then dumps every thread's stack: what a hung recorder was doing.
                   PYTHONFAULTHANDLER='1')
        command = [str(RECORDER), '--ros-args']
        for parameter in parameters:
            command += ['-p', parameter]
        super().__init__(command, env)

    def wait_for_line(self, text, timeout=READY_TIMEOUT_S):
        """Return the first output line containing `text`; fail on timeout or exit."""
        try:
            return self.wait_for(text, timeout)
        except LineNotSeen as error:
            pytest.fail(f'recorder: {error}')

    def wait(self, timeout):
        """Return the exit status; fail if the recorder is still running after `timeout` s."""
        try:
            self.process.wait(timeout)
        except subprocess.TimeoutExpired:
            self.process.send_signal(signal.SIGABRT)
            try:
                self.process.wait(EXIT_TIMEOUT_S)
            except subprocess.TimeoutExpired:
                pass
            self.kill()
            pytest.fail(f'recorder still running {timeout} s later; output (with stacks):\n'
                        f'{self.output}')
        return self.close(timeout)

    def kill(self):
        """Kill the recorder if it still runs, and reap it."""
        if self.process.poll() is None:
            self.process.kill()
        self.close(EXIT_TIMEOUT_S)


@pytest.fixture
def start_recorder(tmp_path):
    """Return a function starting a RecorderProcess; teardown kills all it started."""
    started = []

    def start(domain_id, *parameters):
        process = RecorderProcess(domain_id, tmp_path / 'roslog', parameters)
        started.append(process)
        return process

    yield start
    for process in started:
        process.kill()


class RosDomain:
    """An rclpy context on one domain, its nodes and an executor, torn down together."""

    def __init__(self, domain_id):
        """Initialise a context of its own (no signal handlers) on `domain_id`."""
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.executor = SingleThreadedExecutor(context=self.context)
        self._nodes = []

    def track(self, node, spin=True):
        """Destroy `node` at teardown; `spin`: let spin_until() run its callbacks."""
        self._nodes.append(node)
        if spin:
            self.executor.add_node(node)
        return node

    def spin_until(self, done, what, timeout=DDS_TIMEOUT_S):
        """Spin until done() is true; fail after `timeout` s."""
        deadline = time.monotonic() + timeout
        while not done():
            if time.monotonic() > deadline:
                pytest.fail(f'timed out after {timeout} s waiting for {what}')
            self.executor.spin_once(timeout_sec=0.01)

    def wait_matched(self, node, publisher):
        """Wait until a subscriber is discovered and matched with `publisher`."""
        # Matched, not merely discovered: only then is the next publish() delivered.
        self.spin_until(lambda: node.count_subscribers(publisher.topic_name) >= 1
                        and publisher.get_subscription_count() >= 1,
                        f'a subscriber on {publisher.topic_name}')

    def close(self):
        """Destroy every node (no writer may outlive its test) and shut the context down."""
        self.executor.shutdown()
        for node in self._nodes:
            node.destroy_node()
        self.context.try_shutdown()


@pytest.fixture
def ros_domain(monkeypatch, tmp_path):
    """Return a function making a RosDomain; teardown closes all it made."""
    domains = []
    # rcl reads these at init: loopback discovery, and logs out of the repository.
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    monkeypatch.setenv('ROS_LOG_DIR', str(tmp_path / 'roslog'))

    def make(domain_id):
        domain = RosDomain(domain_id)
        domains.append(domain)
        return domain

    yield make
    for domain in domains:
        domain.close()


def _read_with_mcap_ros2(path):
    """Return {topic: [decoded message]}, checking publish time = log time on the way."""
    decoded = {}
    with open(path / f'{path.name}_0.mcap', 'rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        for _, channel, message, value in reader.iter_decoded_messages(log_time_order=True):
            assert message.publish_time == message.log_time
            decoded.setdefault(channel.topic, []).append(value)
    return decoded


@pytest.mark.parametrize('signum, domain_id', [
    (signal.SIGINT, DOMAIN_SIGINT),
    (signal.SIGTERM, DOMAIN_SIGTERM),
], ids=['SIGINT', 'SIGTERM'])
def test_signal_finishes_a_complete_bag(signum, domain_id, tmp_path, start_recorder,
                                        ros_domain):
    """
    After SIGINT or SIGTERM, exit 0 within 5 s, and the bag holds every message, unchanged.

    The plan is published (latched) before the recorder starts, so it arrives through
    transient_local durability. Publishers wait until the recorder acknowledged every
    message, then the signal comes; messages the recorder had not yet taken must be
    written too. Both readers must give back each message's values in publish order.
    """
    domain = ros_domain(domain_id)
    node = domain.track(rclpy.create_node('recorder_test_publisher', context=domain.context))
    publishers = {interface.resolve(topic.name): node.create_publisher(topic.type, topic.name,
                                                                       topic.qos)
                  for topic in interface.all_topics(2) if interface.resolve(topic.name) in TOPICS}
    published = {
        '/joint_states': [_joint_state(i) for i in range(MESSAGES_PER_TOPIC)],
        '/clock': [_clock(i) for i in range(MESSAGES_PER_TOPIC)],
        '/planned_trajectory': [_plan()],
    }
    publishers['/planned_trajectory'].publish(published['/planned_trajectory'][0])

    path = tmp_path / 'bag'
    start_ns = time.time_ns()
    recorder = start_recorder(domain_id, f'bag_path:={path}', f'topics:={TOPICS!r}')
    ready = recorder.wait_for_line('recorder ready:')
    assert ready.endswith(f'recorder ready: {path}')
    for publisher in publishers.values():
        domain.wait_matched(node, publisher)
    for joint_state, clock in zip(published['/joint_states'], published['/clock']):
        publishers['/joint_states'].publish(joint_state)
        publishers['/clock'].publish(clock)
    for name, publisher in publishers.items():
        assert publisher.wait_for_all_acked(RclpyDuration(seconds=DDS_TIMEOUT_S)), name
    # It publishes nothing but what every node has (/rosout, /parameter_events), its
    # progress and its readers' matches, which a plant waits for.
    # The by-node queries raise for a node not discovered yet, hence the name check first.
    domain.spin_until(lambda: 'recorder' in node.get_node_names() and len(
        node.get_subscriber_names_and_types_by_node('recorder', '/')) >= len(TOPICS),
        'the recorder subscriptions in the graph')
    assert {name for name, _ in node.get_publisher_names_and_types_by_node(
        'recorder', '/')} <= {'/rosout', '/parameter_events',
                              interface.resolve(interface.RECORDER_PROGRESS.name),
                              interface.resolve(interface.RECORDER_MATCHED.name)}

    recorder.process.send_signal(signum)
    assert recorder.wait(EXIT_TIMEOUT_S) == 0, recorder.output
    end_ns = time.time_ns()

    expected_counts = {topic: len(messages) for topic, messages in published.items()}
    listing = ', '.join(f'{topic}: {count}' for topic, count in expected_counts.items())
    assert (f'recorded {sum(expected_counts.values())} messages: {{{listing}}} to {path}'
            in recorder.output)
    assert 'Traceback' not in recorder.output and 'ERROR' not in recorder.output
    assert bag_writer.bag_message_counts(path) == expected_counts

    messages, times, connections = read_with_rosbags(path)
    assert {topic: c.msgcount for topic, c in connections.items()} == expected_counts
    assert {topic: c.msgtype for topic, c in connections.items()} == {
        interface.resolve(topic.name): topic.type_name for topic in interface.all_topics(2)
        if interface.resolve(topic.name) in TOPICS}
    latched, = connections['/planned_trajectory'].ext.offered_qos_profiles
    assert latched.durability == QosDurability.TRANSIENT_LOCAL and latched.depth == 1
    assert latched.reliability == QosReliability.RELIABLE
    for topic, expected in published.items():
        assert len(messages[topic]) == len(expected), topic
        for i, (sent, stored) in enumerate(zip(expected, messages[topic])):
            assert_same_fields(sent, stored, f'{topic}[{i}]')
        # Wall-clock receive times [ns], in order of arrival.
        assert start_ns <= times[topic][0] and times[topic][-1] <= end_ns, topic
        assert times[topic] == sorted(times[topic]), topic

    decoded = _read_with_mcap_ros2(path)
    for topic, expected in published.items():
        assert len(decoded[topic]) == len(expected), topic
        for i, (sent, stored) in enumerate(zip(expected, decoded[topic])):
            assert_same_fields(sent, stored, f'{topic}[{i}]')


@pytest.mark.parametrize('bag_dir, parameters, expected', [
    pytest.param(None, [], ['bag_path', "''", 'required'], id='empty-bag_path'),
    pytest.param('new', ["topics:=['/joint_states', '/no_such_topic']"],
                 ['/no_such_topic', 'known topics', '/joint_states', '/planned_trajectory'],
                 id='unknown-topic'),
    pytest.param('new', ['compression:=gzip'],
                 ['compression', "'gzip'", "'zstd'", "'lz4'", "'none'"], id='gzip'),
    pytest.param('new', ['chunk_size:=100'], ['chunk_size', '100', '4096', '1000000000'],
                 id='chunk_size-too-small'),
    pytest.param('new', ['n_joints:=0'], ['n_joints', '0', '>= 1'], id='no-joints'),
    pytest.param('new', ['n_joints:=two'], ['n_joints', "'two'", 'wrong type'],
                 id='n_joints-type'),
    pytest.param('existing', [], ['bag_path', 'already exists'], id='existing-bag_path'),
    pytest.param('under-a-file', [], ['bag_path', 'cannot be created'], id='unusable-bag_path'),
])
def test_bad_parameters_exit_2_with_one_error_line(bag_dir, parameters, expected, tmp_path,
                                                   start_recorder):
    """
    A bad parameter: one error line naming it, its value and what is accepted; status 2.

    :param bag_dir: None to give no bag_path, 'new' for a path that does not exist,
        'existing' for a directory holding a metadata.yaml, 'under-a-file' for a path whose
        parent is a regular file.

    No bag directory is created, and an existing one is left as it was.
    """
    path = tmp_path / 'bag'
    if bag_dir == 'existing':
        path.mkdir()
        (path / 'metadata.yaml').write_text('precious')
        expected = expected + [str(path)]
    elif bag_dir == 'under-a-file':
        (tmp_path / 'file').write_text('')
        path = tmp_path / 'file' / 'bag'
        expected = expected + [str(path)]
    if bag_dir is not None:
        parameters = [f'bag_path:={path}'] + parameters
    recorder = start_recorder(DOMAIN_BAD_PARAMETERS, *parameters)
    assert recorder.wait(READY_TIMEOUT_S) == 2, recorder.output
    errors = [line for line in recorder.lines if '[ERROR]' in line]
    assert len(errors) == 1, recorder.output
    for fragment in expected:
        assert fragment in errors[0], (fragment, errors[0])
    assert 'Traceback' not in recorder.output
    assert 'recorder ready:' not in recorder.output
    if bag_dir == 'existing':
        assert [p.name for p in path.iterdir()] == ['metadata.yaml']
        assert (path / 'metadata.yaml').read_text() == 'precious'
    else:
        assert not os.path.lexists(path)


def test_close_writes_messages_never_taken(tmp_path, ros_domain):
    """
    close() after the context is shut down still writes what DDS had delivered.

    A signal shuts the context down and stops the executor before it takes what has
    arrived. Here the recorder is never spun at all: every message waits in its
    subscription, and close() must take them all; counts() reports them.
    """
    domain = ros_domain(DOMAIN_IN_PROCESS)
    path = tmp_path / 'bag'
    recorder = domain.track(Recorder(context=domain.context, parameter_overrides=[
        Parameter('bag_path', value=str(path)),
        Parameter('topics', value=['/joint_states']),
        Parameter('compression', value='lz4'),
    ]), spin=False)
    assert recorder.bag_path == str(path)
    node = domain.track(rclpy.create_node('recorder_test_publisher', context=domain.context))
    publisher = node.create_publisher(JointState, '/joint_states', interface.STREAM_QOS)
    domain.wait_matched(node, publisher)
    sent = [_joint_state(i) for i in range(MESSAGES_PER_TOPIC)]
    for message in sent:
        publisher.publish(message)
    assert publisher.wait_for_all_acked(RclpyDuration(seconds=DDS_TIMEOUT_S))
    assert recorder.counts() == {'/joint_states': 0}
    domain.context.shutdown()

    summary = recorder.close()
    assert recorder.close() == summary  # idempotent
    assert summary == (f'recorded {MESSAGES_PER_TOPIC} messages: '
                       f'{{/joint_states: {MESSAGES_PER_TOPIC}}} to {path}')
    assert recorder.counts() == {'/joint_states': MESSAGES_PER_TOPIC}
    messages, _, _ = read_with_rosbags(path)
    assert len(messages['/joint_states']) == MESSAGES_PER_TOPIC
    for i, (message, stored) in enumerate(zip(sent, messages['/joint_states'])):
        assert_same_fields(message, stored, f'/joint_states[{i}]')
