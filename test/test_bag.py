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
Tests of planar2dof_sim.bag.writer: bags it writes are read back by rosbags, mcap_ros2 and itself.

The messages are real ones: their CDR bytes are captured from an rclpy publisher through a
raw subscription in this process, exactly as a recorder receives them.
"""

import os
import time

from ament_index_python.packages import get_package_share_directory
from builtin_interfaces.msg import Duration
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point
from geometry_msgs.msg import PointStamped
from harness.bag_checks import assert_same_fields
from mcap.reader import make_reader
from mcap.writer import Writer
from mcap_ros2._dynamic import generate_dynamic
from mcap_ros2.decoder import DecoderFactory
from planar2dof_sim.bag import writer as bag_writer
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy
from rclpy.qos import QoSProfile
from rclpy.qos import ReliabilityPolicy
from rosbags.interfaces import QosDurability
from rosbags.interfaces import QosHistory
from rosbags.interfaces import QosReliability
from rosbags.rosbag2 import Reader
from rosbags.typesys import get_typestore
from rosbags.typesys import Stores
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import ColorRGBA
from std_msgs.msg import Float64MultiArray
from std_msgs.msg import Header
from std_msgs.msg import MultiArrayDimension
from std_msgs.msg import String
from visualization_msgs.msg import Marker
from visualization_msgs.msg import MarkerArray
from visualization_msgs.msg import UVCoordinate
import yaml

SEPARATOR = '\n' + '=' * 80 + '\n'
MESSAGES_PER_TOPIC = 5
START_NS = 1_700_000_000_000_000_000
STEP_NS = 1_000_000
TIMEOUT_S = 10.0
LATCHED = '/bag_test/robot_description'
LATCHED_QOS = bag_writer.QosDescription('reliable', 'transient_local', 'keep_last', 1)


def _joint_state(i):
    return JointState(
        header=Header(stamp=Time(sec=i, nanosec=250_000_000), frame_id='base_link'),
        name=['shoulder', 'elbow'],
        position=[0.125 * i, -1.0 / (i + 3)],
        velocity=[1e-3 * i, 2.5],
        effort=[])


def _point(i):
    return PointStamped(
        header=Header(stamp=Time(sec=100 + i, nanosec=i), frame_id='tool0'),
        point=Point(x=0.1 * i, y=-2.0, z=1e300))


def _array(i):
    dims = [MultiArrayDimension(label='joint', size=2, stride=2)]
    msg = Float64MultiArray(data=[float(i), 3.5, -0.0][:i % 3 + 1])
    msg.layout.dim = dims
    msg.layout.data_offset = i
    return msg


def _clock(i):
    return Clock(clock=Time(sec=i, nanosec=999_999_999 - i))


def _markers(i):
    # float32 fields (colours, uv) get values float32 holds exactly, so they compare equal.
    markers = []
    for k in range(i % 3):
        marker = Marker(
            header=Header(stamp=Time(sec=i, nanosec=k), frame_id='world'),
            ns='links', id=k, type=Marker.LINE_STRIP, action=Marker.ADD,
            color=ColorRGBA(r=0.5, g=0.25, b=1.0, a=0.75),
            lifetime=Duration(sec=1, nanosec=k),
            frame_locked=bool(k),
            points=[Point(x=float(j), y=0.5 * j, z=-1.0) for j in range(k + 2)],
            colors=[ColorRGBA(r=0.5, g=0.0, b=0.0, a=1.0)] * (k + 1),
            text=f'marker {k}')
        marker.pose.orientation.w = 1.0
        marker.scale.x = 0.01
        marker.texture.format = 'png'
        marker.texture.data = [1, 2, 3, k]
        marker.uv_coordinates = [UVCoordinate(u=0.5, v=0.25)]
        marker.mesh_file.filename = 'link.stl'
        marker.mesh_file.data = list(range(k + 1))
        markers.append(marker)
    return MarkerArray(markers=markers)


def _latched(i):
    return String(data=f'<robot name="planar2dof" rev="{i}"/>')


# topic -> (message class, type name, factory, publisher QoS)
SAMPLES = {
    '/bag_test/joint_states': (JointState, 'sensor_msgs/msg/JointState', _joint_state,
                               QoSProfile(depth=10)),
    '/bag_test/point': (PointStamped, 'geometry_msgs/msg/PointStamped', _point,
                        QoSProfile(depth=10)),
    '/bag_test/array': (Float64MultiArray, 'std_msgs/msg/Float64MultiArray', _array,
                        QoSProfile(depth=10)),
    '/bag_test/clock': (Clock, 'rosgraph_msgs/msg/Clock', _clock, QoSProfile(depth=1)),
    '/bag_test/markers': (MarkerArray, 'visualization_msgs/msg/MarkerArray', _markers,
                          QoSProfile(depth=10)),
    LATCHED: (String, 'std_msgs/msg/String', _latched,
              QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)),
}


def _spin_until(executor, done, what):
    deadline = time.monotonic() + TIMEOUT_S
    while not done():
        if time.monotonic() > deadline:
            pytest.fail(f'timed out waiting for {what}')
        executor.spin_once(timeout_sec=0.01)


@pytest.fixture(scope='module')
def captured(tmp_path_factory):
    """
    Publish every sample once over rclpy and keep the raw CDR bytes a subscription gets.

    Returns {topic: dict(type, qos, discovered_qos, messages, raw)}. rclpy is shut down again
    before any test runs, so no DDS participant outlives this fixture.
    """
    saved = {key: os.environ.get(key)
             for key in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE', 'ROS_LOG_DIR')}
    os.environ['ROS_DOMAIN_ID'] = str(100 + os.getpid() % 101)
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    os.environ.setdefault('ROS_LOG_DIR', str(tmp_path_factory.mktemp('roslog')))
    context = rclpy.Context()
    rclpy.init(context=context)
    node = None
    executor = None
    try:
        node = rclpy.create_node(f'bag_test_{os.getpid()}', context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        result = {}
        for topic, (msg_type, type_name, factory, qos) in SAMPLES.items():
            received = []
            publisher = node.create_publisher(msg_type, topic, qos)
            node.create_subscription(msg_type, topic, received.append, qos, raw=True)
            # Matched, not merely discovered: only then is the next publish() delivered.
            _spin_until(executor, lambda: publisher.get_subscription_count() >= 1
                        and node.count_publishers(topic) >= 1, f'{topic} to match')
            messages = [factory(i) for i in range(MESSAGES_PER_TOPIC)]
            for i, message in enumerate(messages):
                publisher.publish(message)
                # One at a time: the depth-1 publisher would drop unacknowledged samples.
                _spin_until(executor, lambda: len(received) > i, f'{topic} message {i}')
            endpoint = node.get_publishers_info_by_topic(topic)[0]
            result[topic] = {
                'type': type_name,
                'qos': bag_writer.QosDescription.from_rclpy(publisher.qos_profile),
                'discovered_qos': bag_writer.QosDescription.from_rclpy(endpoint.qos_profile),
                'messages': messages,
                'raw': received,
            }
        return result
    finally:
        if executor is not None:
            executor.shutdown()
        if node is not None:
            node.destroy_node()
        rclpy.shutdown(context=context)
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value


def _write_bag(path, captured, **options):
    """Write all captured messages, topics interleaved, log times increasing by STEP_NS."""
    with bag_writer.BagWriter(path, **options) as writer:
        for topic, sample in captured.items():
            writer.add_topic(topic, sample['type'], sample['qos'])
        time_ns = START_NS
        for i in range(MESSAGES_PER_TOPIC):
            for topic, sample in captured.items():
                writer.write(topic, sample['raw'][i], time_ns, publish_time_ns=time_ns - 7)
                time_ns += STEP_NS
        assert all(writer.message_count(topic) == MESSAGES_PER_TOPIC for topic in captured)
    return path


def _msg_file(type_name):
    package, _, name = type_name.split('/')
    path = os.path.join(get_package_share_directory(package), 'msg', name + '.msg')
    with open(path, encoding='utf-8', newline='') as stream:
        return stream.read()


def _sections(definition):
    """Split a concatenated definition into [(name or None for the root, .msg text)]."""
    root, *rest = definition.split(SEPARATOR)
    sections = [(None, root)]
    for section in rest:
        header, _, text = section.partition('\n')
        assert header.startswith('MSG: ')
        sections.append((header[len('MSG: '):], text))
    return sections


def test_joint_state_definition_is_own_text_then_header_then_time():
    """
    The JointState definition: its .msg, std_msgs/Header, then builtin_interfaces/Time.

    Each section is the installed .msg file verbatim, each dependency appears once, and
    mcap_ros2's schema parser (an independent implementation) builds decoders from it.
    """
    definition = bag_writer.message_definition('sensor_msgs/msg/JointState')
    sections = _sections(definition)
    assert [name for name, _ in sections] == [None, 'std_msgs/Header', 'builtin_interfaces/Time']
    assert sections[0][1] == _msg_file('sensor_msgs/msg/JointState')
    assert sections[1][1] == _msg_file('std_msgs/msg/Header')
    assert sections[2][1] == _msg_file('builtin_interfaces/msg/Time')
    assert definition.count('MSG: std_msgs/Header\n') == 1
    assert 'sensor_msgs/msg/JointState' in generate_dynamic('sensor_msgs/msg/JointState',
                                                            definition)


@pytest.mark.parametrize('type_name', [
    'geometry_msgs/msg/PoseStamped',
    'visualization_msgs/msg/MarkerArray',
    'std_msgs/msg/Float64MultiArray',
    'rosgraph_msgs/msg/Clock',
])
def test_nested_definitions_list_every_dependency_once(type_name):
    """
    All nested types appear exactly once, the same set rosbags' typestore resolves.

    rosbags generates its own concatenated definition from its built-in Jazzy types; its
    MSG: sections are an independent resolution of the dependency tree.
    """
    names = [name for name, _ in _sections(bag_writer.message_definition(type_name))[1:]]
    assert len(names) == len(set(names))
    reference, _ = get_typestore(Stores.ROS2_JAZZY).generate_msgdef(type_name, ros_version=2)
    assert set(names) == {name for name, _ in _sections(reference)[1:]}
    if type_name == 'geometry_msgs/msg/PoseStamped':
        assert set(names) == {'std_msgs/Header', 'builtin_interfaces/Time',
                              'geometry_msgs/Pose', 'geometry_msgs/Point',
                              'geometry_msgs/Quaternion'}
    for name, text in _sections(bag_writer.message_definition(type_name))[1:]:
        assert text == _msg_file(name.replace('/', '/msg/'))


def test_definition_field_type_rules(tmp_path, monkeypatch):
    """
    Builtins in every form are not dependencies; a bare name is the own package; cached.

    Uses a throw-away package on AMENT_PREFIX_PATH with bounded strings, wstring, fixed,
    bounded and unbounded arrays, constants, defaults and comments that look like types.
    """
    package = 'planar2dof_bag_test_msgs'
    share = tmp_path / 'share'
    (share / 'ament_index' / 'resource_index' / 'packages').mkdir(parents=True)
    (share / 'ament_index' / 'resource_index' / 'packages' / package).write_text('')
    (share / package / 'msg').mkdir(parents=True)
    outer = ('# Header not_a_field\n'
             'uint8 MODE_A=1\n'
             'string<=10 short_name\n'
             'wstring wide\n'
             'float64[3] fixed\n'
             'int32[<=5] bounded\n'
             'string[] names ["default"]\n'
             '  Inner[] inners\n'
             'std_msgs/Header header\n'
             'Inner single\n')
    inner = 'builtin_interfaces/Time stamp\nbyte[] blob\nchar c\n'
    (share / package / 'msg' / 'Outer.msg').write_text(outer)
    (share / package / 'msg' / 'Inner.msg').write_text(inner)
    monkeypatch.setenv('AMENT_PREFIX_PATH',
                       str(tmp_path) + os.pathsep + os.environ.get('AMENT_PREFIX_PATH', ''))

    definition = bag_writer.message_definition(f'{package}/msg/Outer')

    # Depth first with each level sorted, as rosbag2 orders them.
    assert [name for name, _ in _sections(definition)] == [
        None, f'{package}/Inner', 'builtin_interfaces/Time', 'std_msgs/Header']
    assert definition.startswith(outer + SEPARATOR + f'MSG: {package}/Inner\n' + inner)
    (share / package / 'msg' / 'Outer.msg').unlink()
    assert bag_writer.message_definition(f'{package}/msg/Outer') == definition
    with pytest.raises(LookupError, match='Missing'):
        bag_writer.message_definition(f'{package}/msg/Missing')
    with pytest.raises(LookupError, match='no_such_package'):
        bag_writer.message_definition('no_such_package/msg/Thing')


def test_round_trip_with_rosbags(tmp_path, captured):
    """
    The rosbags reader returns every message with equal fields, counts as written.

    The bytes are deserialised with rosbags' own Jazzy typestore, not with the bag's schema,
    so this also proves the bytes were stored untouched.
    """
    path = _write_bag(tmp_path / 'round_trip', captured)
    typestore = get_typestore(Stores.ROS2_JAZZY)
    total = len(captured) * MESSAGES_PER_TOPIC
    with Reader(path) as reader:
        assert reader.message_count == total
        assert reader.start_time == START_NS
        assert reader.end_time == START_NS + (total - 1) * STEP_NS + 1
        assert {c.topic: c.msgtype for c in reader.connections} == {
            topic: sample['type'] for topic, sample in captured.items()}
        assert all(c.msgcount == MESSAGES_PER_TOPIC for c in reader.connections)
        seen = {topic: [] for topic in captured}
        last_ns = 0
        for connection, time_ns, raw in reader.messages():
            assert time_ns > last_ns
            last_ns = time_ns
            seen[connection.topic].append(typestore.deserialize_cdr(raw, connection.msgtype))
    for topic, sample in captured.items():
        assert len(seen[topic]) == MESSAGES_PER_TOPIC, topic
        for expected, actual in zip(sample['messages'], seen[topic]):
            assert_same_fields(expected, actual, topic)
    info = yaml.safe_load((path / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert {t['topic_metadata']['name']: t['message_count']
            for t in info['topics_with_message_count']} == bag_writer.bag_message_counts(path)
    assert info['version'] == 9 and info['ros_distro'] == 'jazzy'
    assert info['relative_file_paths'] == ['round_trip_0.mcap']
    assert info['files'][0]['message_count'] == info['message_count'] == total
    assert info['duration']['nanoseconds'] == (total - 1) * STEP_NS


def test_round_trip_with_mcap_ros2(tmp_path, captured):
    """mcap_ros2 decodes every message from the bag's own schemas, with equal fields."""
    path = _write_bag(tmp_path / 'decoded', captured)
    decoded = {topic: [] for topic in captured}
    with open(path / 'decoded_0.mcap', 'rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == 'ros2'
        assert 'planar2dof_sim' in reader.get_header().library
        for schema, channel, message, value in reader.iter_decoded_messages():
            assert schema.encoding == 'ros2msg' and channel.message_encoding == 'cdr'
            assert schema.data.decode() == bag_writer.message_definition(schema.name)
            assert message.publish_time == message.log_time - 7
            decoded[channel.topic].append(value)
    for topic, sample in captured.items():
        assert len(decoded[topic]) == MESSAGES_PER_TOPIC, topic
        for expected, actual in zip(sample['messages'], decoded[topic]):
            assert_same_fields(expected, actual, topic)


def test_round_trip_with_read_bag(tmp_path, captured):
    """read_bag returns exactly the bytes written, with topic, type and time, in time order."""
    path = _write_bag(tmp_path / 'raw', captured)
    expected = []
    time_ns = START_NS
    for i in range(MESSAGES_PER_TOPIC):
        for topic, sample in captured.items():
            expected.append((topic, sample['type'], time_ns, sample['raw'][i]))
            time_ns += STEP_NS
    assert list(bag_writer.read_bag(path)) == expected
    assert bag_writer.bag_message_counts(path) == {topic: MESSAGES_PER_TOPIC for topic in captured}


def test_latched_qos_survives_round_trip(tmp_path, captured):
    """
    A transient_local, reliable, depth-1 topic keeps its QoS in metadata.yaml and MCAP.

    rosbags hands out messages only where both QoS copies agree, so messages coming back
    prove they do; reading the lone MCAP file checks the channel's copy by itself.
    """
    sample = captured[LATCHED]
    assert sample['qos'] == LATCHED_QOS
    path = _write_bag(tmp_path / 'latched', captured)
    for source in (path, path / 'latched_0.mcap'):
        with Reader(source) as reader:
            connection, = [c for c in reader.connections if c.topic == LATCHED]
            profile, = connection.ext.offered_qos_profiles
            assert profile.reliability == QosReliability.RELIABLE
            assert profile.durability == QosDurability.TRANSIENT_LOCAL
            assert profile.history == QosHistory.KEEP_LAST
            assert profile.depth == 1
            assert profile.deadline.sec == 9223372036
            assert len(list(reader.messages([connection]))) == MESSAGES_PER_TOPIC
    # One serialiser: the MCAP string and the metadata.yaml list hold the same profiles.
    info = yaml.safe_load((path / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    in_metadata = {t['topic_metadata']['name']: t['topic_metadata']['offered_qos_profiles']
                   for t in info['topics_with_message_count']}
    with open(path / 'latched_0.mcap', 'rb') as stream:
        channels = make_reader(stream).get_summary().channels.values()
    for channel in channels:
        assert yaml.safe_load(channel.metadata['offered_qos_profiles']) == \
            in_metadata[channel.topic]
        assert channel.metadata['topic_type_hash'] == ''


def test_other_qos_values_round_trip(tmp_path, captured):
    """best_effort, keep_all and discovered ('unknown' history, depth 0) QoS read back right."""
    discovered = captured[LATCHED]['discovered_qos']
    assert (discovered.history, discovered.depth) == ('unknown', 0)
    assert discovered.durability == 'transient_local'
    cases = {
        '/best_effort': bag_writer.QosDescription('best_effort', 'volatile', 'keep_all', 0),
        '/discovered': discovered,
    }
    raw = captured[LATCHED]['raw'][0]
    with bag_writer.BagWriter(tmp_path / 'qos') as writer:
        for topic, qos in cases.items():
            writer.add_topic(topic, 'std_msgs/msg/String', qos)
            writer.write(topic, raw, START_NS)
    with Reader(tmp_path / 'qos') as reader:
        got = {c.topic: c.ext.offered_qos_profiles[0] for c in reader.connections}
        assert len(list(reader.messages())) == len(cases)
    assert got['/best_effort'].reliability == QosReliability.BEST_EFFORT
    assert got['/best_effort'].history == QosHistory.KEEP_ALL
    assert got['/discovered'].history == QosHistory.UNKNOWN
    with pytest.raises(ValueError, match='reliability'):
        bag_writer.QosDescription(reliability='sometimes')
    with pytest.raises(ValueError, match='depth'):
        bag_writer.QosDescription(depth=0)


def test_existing_bag_directory_is_refused(tmp_path):
    """An existing directory is never overwritten; the error names it."""
    existing = tmp_path / 'taken'
    existing.mkdir()
    (existing / 'metadata.yaml').write_text('precious')
    with pytest.raises(FileExistsError, match=str(existing)):
        bag_writer.BagWriter(existing)
    assert (existing / 'metadata.yaml').read_text() == 'precious'


def test_empty_bag_closed_twice_is_readable(tmp_path):
    """A bag without messages is complete and readable; close() twice is harmless."""
    path = tmp_path / 'nested' / 'empty'
    writer = bag_writer.BagWriter(path, compression='none')
    writer.add_topic('/idle', 'std_msgs/msg/String', bag_writer.QosDescription())
    writer.close()
    writer.close()
    with pytest.raises(RuntimeError, match='closed'):
        writer.write('/idle', b'\x00\x01\x00\x00', START_NS)
    info = yaml.safe_load((path / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['message_count'] == 0
    assert info['starting_time']['nanoseconds_since_epoch'] == 2**63 - 1
    with Reader(path) as reader:
        assert reader.message_count == 0
        assert [(c.topic, c.msgcount) for c in reader.connections] == [('/idle', 0)]
        assert list(reader.messages()) == []
    assert list(bag_writer.read_bag(path)) == []
    assert bag_writer.bag_message_counts(path) == {'/idle': 0}


def test_close_during_write_finishes_after_it(tmp_path, captured, monkeypatch):
    """close() from a signal handler interrupting write() completes once write() returns."""
    raw = captured[LATCHED]['raw'][0]
    writer = bag_writer.BagWriter(tmp_path / 'interrupted')
    writer.add_topic('/t', 'std_msgs/msg/String', LATCHED_QOS)
    add_message = Writer.add_message

    def interrupted(self, *args, **kwargs):
        writer.close()  # what a SIGINT handler would do in the middle of the write
        assert not (tmp_path / 'interrupted' / 'metadata.yaml').exists()
        add_message(self, *args, **kwargs)

    monkeypatch.setattr(Writer, 'add_message', interrupted)
    writer.write('/t', raw, START_NS)
    assert (tmp_path / 'interrupted' / 'metadata.yaml').exists()
    assert list(bag_writer.read_bag(tmp_path / 'interrupted')) == [
        ('/t', 'std_msgs/msg/String', START_NS, raw)]
    writer.close()


def test_chunk_size_is_respected(tmp_path, captured):
    """A small chunk_size splits the data into many chunks; the default keeps one here."""
    chunk_size = 512
    small = _write_bag(tmp_path / 'small', captured, chunk_size=chunk_size, compression='zstd')
    large = _write_bag(tmp_path / 'large', captured, compression='none')
    with open(small / 'small_0.mcap', 'rb') as stream:
        small_chunks = make_reader(stream).get_summary().chunk_indexes
    with open(large / 'large_0.mcap', 'rb') as stream:
        large_chunks = make_reader(stream).get_summary().chunk_indexes
    payload = sum(len(raw) for sample in captured.values() for raw in sample['raw'])
    assert len(small_chunks) > payload // (2 * chunk_size) > 1
    assert {chunk.compression for chunk in small_chunks} == {'zstd'}
    assert len(large_chunks) == 1 and large_chunks[0].compression == ''
    # A chunk closes once it exceeds chunk_size: apart from the first (which also carries the
    # schemas), none is larger than chunk_size plus one message record.
    largest = max(len(raw) for sample in captured.values() for raw in sample['raw'])
    assert all(chunk.uncompressed_size <= chunk_size + largest + 64
               for chunk in small_chunks[1:])
    assert list(bag_writer.read_bag(small)) == list(bag_writer.read_bag(large))
    with pytest.raises(ValueError, match='chunk_size'):
        bag_writer.BagWriter(tmp_path / 'bad', chunk_size=0)
