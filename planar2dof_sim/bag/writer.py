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
Rosbag2 (Jazzy, metadata version 9) bags in MCAP storage, written without a ROS runtime.

A bag is a directory ``<dir>/`` holding ``metadata.yaml`` and one MCAP file ``<dir>_0.mcap``,
laid out as ``ros2 bag record -s mcap`` lays it out (schemas, channel metadata and
metadata.yaml follow rosbag2's Jazzy sources), for rosbag2, rosbags and MCAP tools to read.
Messages go in as the CDR bytes a raw rclpy subscription hands over; they are stored untouched.

Time stamps are integer nanoseconds; for a recorder they are receive times since the Unix
epoch (or simulated time, if the recorder runs on /clock).

Crash safety: memory holds the chunk being filled (about `chunk_size` bytes) and a small index
entry per finished chunk, never the messages written before. Each chunk the MCAP writer finishes,
because it outgrew `chunk_size` or because :meth:`BagWriter.flush` ended it early, is handed to
the operating system at once, and every `fsync_every`-th one is also forced to the disk. A
process killed outright (SIGKILL) thus leaves an MCAP file without summary whose complete
chunks a non-seeking reader still reads; only the chunk being filled is lost, and
:mod:`planar2dof_sim.bag.repair` makes a complete bag of the rest. A write error (a full disk)
raises :class:`BagWriteError` and closes the bag for good, leaving the same kind of file.
"""

import contextlib
import dataclasses
import functools
import importlib.util
import os
import re
import threading

from ament_index_python.packages import get_package_share_directory
from ament_index_python.packages import PackageNotFoundError
from mcap.reader import make_reader
from mcap.writer import CompressionType
from mcap.writer import LIBRARY_IDENTIFIER
from mcap.writer import Writer
import yaml

#: Default MCAP chunk size [bytes]: a chunk is closed once its records exceed this.
DEFAULT_CHUNK_SIZE = 1024 * 1024

#: Chunk compression used when none is asked for: zstd needs the optional `zstandard` module.
DEFAULT_COMPRESSION = 'zstd' if importlib.util.find_spec('zstandard') else 'none'

_COMPRESSIONS = {
    'none': CompressionType.NONE,
    'lz4': CompressionType.LZ4,
    'zstd': CompressionType.ZSTD,
}

_LIBRARY = f'planar2dof_sim.bag ({LIBRARY_IDENTIFIER})'
_METADATA_FILE = 'metadata.yaml'
_METADATA_VERSION = 9
_ROS_DISTRO = 'jazzy'

# rosbag2 writes an empty bag's start as the largest time point (nanoseconds::max()).
_NO_START_NS = 2**63 - 1

# rmw's RMW_DURATION_INFINITE as {sec, nsec}: what rmw reports for a publisher that sets no
# deadline, lifespan or lease duration, and so what rosbag2 stores for discovered publishers.
_INFINITE_DURATION = {'sec': 9223372036, 'nsec': 854775807}

_SEPARATOR = '=' * 80

# rosbag2's own rule (LocalMessageDefinitionSource): a field's type is the first token of a
# line, optionally followed by an array suffix. Comments and constants' values never match,
# and `string<=10` fails the trailing whitespace, which is right: it is a builtin.
_MSG_FIELD_TYPE = re.compile(r'(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+')

# rosbag2 forgets `wstring` here (and then fails to find a `pkg/wstring`); it is a builtin.
_PRIMITIVE_TYPES = frozenset({
    'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16',
    'int32', 'uint32', 'int64', 'uint64', 'string', 'wstring',
})

_NAME = '[a-zA-Z][a-zA-Z0-9_]*'
_TYPE_NAME = re.compile(f'^({_NAME})/(?:({_NAME})/)?({_NAME})$')
_TOPIC_TYPE_NAME = re.compile(f'^{_NAME}/{_NAME}/{_NAME}$')


class _Rosbag2Dumper(yaml.SafeDumper):
    """YAML emitter laid out like yaml-cpp's, which rosbag2 writes with."""

    def increase_indent(self, flow=False, indentless=False):
        """Indent a list under its key, as yaml-cpp does (PyYAML would not)."""
        return super().increase_indent(flow, False)

    def ignore_aliases(self, data):
        """Repeat equal sub-documents: rosbag2 never writes anchors, so no reader expects them."""
        return True


def _dump_yaml(data):
    return yaml.dump(data, Dumper=_Rosbag2Dumper, default_flow_style=False, sort_keys=False)


@functools.lru_cache(maxsize=None)
def _msg_spec(type_name):
    """Return the .msg text of a type and its direct dependencies, sorted as rosbag2 sorts."""
    match = _TYPE_NAME.match(type_name)
    if match is None:
        raise ValueError(f'not a ROS 2 message type name: {type_name!r}')
    package, namespace, name = match.group(1), match.group(2) or 'msg', match.group(3)
    try:
        share = get_package_share_directory(package)
    except PackageNotFoundError:
        raise LookupError(
            f'no .msg definition for {type_name}: package {package!r} is not in '
            'AMENT_PREFIX_PATH') from None
    path = os.path.join(share, namespace, name + '.msg')
    try:
        # newline='' keeps the file byte for byte, as rosbag2 copies it.
        with open(path, encoding='utf-8', newline='') as stream:
            text = stream.read()
    except FileNotFoundError:
        raise LookupError(f'no .msg definition for {type_name}: {path} is missing') from None
    dependencies = set()
    for field_type in _MSG_FIELD_TYPE.findall(text):
        if field_type in _PRIMITIVE_TYPES:
            continue
        # A bare type name refers to the own package (ROS 2 has no implicit std_msgs/Header).
        dependencies.add(field_type if '/' in field_type else f'{package}/{field_type}')
    # rosbag2 keeps them in a std::set: sorted, not in order of first use.
    return text, tuple(sorted(dependencies))


@functools.lru_cache(maxsize=None)
def message_definition(type_name):
    """
    Return the full ros2msg definition of a message type, as rosbag2 puts it in MCAP schemas.

    The type's own .msg text comes first; then every type it depends on, directly or not, once
    each, depth first (each type's dependencies sorted by name, as rosbag2 does), each after a
    line of 80 '=' and a line ``MSG: pkg/Type``.

    :param type_name: 'pkg/msg/Type' (or 'pkg/Type'), e.g. 'sensor_msgs/msg/JointState'.

    :returns: The concatenated definition text.

    :raises ValueError: `type_name` is not a message type name.
    :raises LookupError: a package or .msg file is not installed under AMENT_PREFIX_PATH.
    """
    seen = set()

    def append(name):
        text, dependencies = _msg_spec(name)
        parts = [text]
        for dependency in dependencies:
            if dependency not in seen:
                seen.add(dependency)
                parts.append(f'\n{_SEPARATOR}\nMSG: {dependency}\n')
                parts.append(append(dependency))
        return ''.join(parts)

    return append(type_name)


@dataclasses.dataclass(frozen=True)
class QosDescription:
    """
    The QoS a topic's publisher offers, as a bag stores it for replay.

    Only the policies that decide whether a replaying publisher reaches its subscribers are
    kept. The others are stored as rosbag2 stores a discovered publisher's: infinite deadline,
    lifespan and liveliness lease duration, automatic liveliness.

    :ivar reliability: 'reliable' or 'best_effort'.
    :ivar durability: 'volatile' or 'transient_local'.
    :ivar history: 'keep_last', 'keep_all', or 'unknown' (what DDS discovery reports for other
        processes' publishers; rosbag2 stores it as is).
    :ivar depth: History depth [messages]; at least 1 for 'keep_last'. Discovery reports 0.
    """

    reliability: str = 'reliable'
    durability: str = 'volatile'
    history: str = 'keep_last'
    depth: int = 10

    def __post_init__(self):
        """Reject values rosbag2 would not write."""
        for field, allowed in (
                ('reliability', ('reliable', 'best_effort')),
                ('durability', ('volatile', 'transient_local')),
                ('history', ('keep_last', 'keep_all', 'unknown'))):
            if getattr(self, field) not in allowed:
                raise ValueError(f'{field} must be one of {allowed}, not {getattr(self, field)!r}')
        minimum_depth = 1 if self.history == 'keep_last' else 0
        if not isinstance(self.depth, int) or self.depth < minimum_depth:
            raise ValueError(f'invalid depth {self.depth!r} for history {self.history!r}')

    @classmethod
    def from_rclpy(cls, qos_profile):
        """
        Describe an rclpy QoSProfile (e.g. TopicEndpointInfo.qos_profile of a publisher).

        :raises ValueError: a policy is SYSTEM_DEFAULT, BEST_AVAILABLE or UNKNOWN (history
            excepted); resolve it to a concrete policy first.
        """
        from rclpy.qos import DurabilityPolicy
        from rclpy.qos import HistoryPolicy
        from rclpy.qos import ReliabilityPolicy

        reliability = {
            ReliabilityPolicy.RELIABLE: 'reliable',
            ReliabilityPolicy.BEST_EFFORT: 'best_effort',
        }
        durability = {
            DurabilityPolicy.VOLATILE: 'volatile',
            DurabilityPolicy.TRANSIENT_LOCAL: 'transient_local',
        }
        history = {
            HistoryPolicy.KEEP_LAST: 'keep_last',
            HistoryPolicy.KEEP_ALL: 'keep_all',
            HistoryPolicy.UNKNOWN: 'unknown',
        }
        policies = (
            (reliability, ReliabilityPolicy(qos_profile.reliability)),
            (durability, DurabilityPolicy(qos_profile.durability)),
            (history, HistoryPolicy(qos_profile.history)),
        )
        for names, policy in policies:
            if policy not in names:
                raise ValueError(f'cannot store QoS policy {policy!r} in a bag')
        return cls(*(names[policy] for names, policy in policies), depth=qos_profile.depth)

    def to_rosbag2(self):
        """Return the profile as rosbag2 (metadata version 9) writes one: a dict, keys in order."""
        return {
            'history': self.history,
            'depth': self.depth,
            'reliability': self.reliability,
            'durability': self.durability,
            'deadline': dict(_INFINITE_DURATION),
            'lifespan': dict(_INFINITE_DURATION),
            'liveliness': 'automatic',
            'liveliness_lease_duration': dict(_INFINITE_DURATION),
            'avoid_ros_namespace_conventions': False,
        }


class BagWriteError(OSError):
    """Writing a bag's file failed (e.g. no space left); the message names the bag and why."""


@dataclasses.dataclass
class _Topic:
    name: str
    type_name: str
    offered_qos_profiles: list  # the rosbag2 dicts, parsed from the channel's metadata string
    type_description_hash: str
    channel_id: int
    message_count: int = 0


class BagWriter:
    """
    Write a rosbag2 (Jazzy) bag directory with MCAP storage.

    Thread safe: calls are serialised, so executor threads may write concurrently. close() may
    also come from a signal handler (one that returns) that interrupted a write() on the same
    thread: the bag is then finished as soon as that write() returns, not in the middle of it.

    Use as a context manager, or call close(); until then the MCAP file has no summary and
    ``metadata.yaml`` does not exist.

    Once a call has raised BagWriteError, the bag is closed: it is left without summary and
    metadata.yaml (see :mod:`planar2dof_sim.bag.repair`) and later calls raise RuntimeError.
    """

    def __init__(self, path, chunk_size=DEFAULT_CHUNK_SIZE, compression=DEFAULT_COMPRESSION,
                 fsync_every=0):
        """
        Create the bag directory and start its MCAP file.

        :param path: Bag directory to create (its parents are created too); it must not exist.
        :param chunk_size: MCAP chunk size [bytes]; smaller chunks mean less data lost on a crash
            and finer seeking, larger ones better compression.
        :param compression: Chunk compression: 'zstd', 'lz4' or 'none'.
        :param fsync_every: Force every this many finished chunks to the disk with os.fsync
            [chunks]; 0 never does. Chunks reach the operating system at once regardless, which
            is all a killed process needs; fsync also guards against power loss.

        :raises FileExistsError: `path` already exists; an existing bag is never overwritten.
        :raises ValueError: bad `chunk_size`, `compression` or `fsync_every`.
        """
        if compression not in _COMPRESSIONS:
            raise ValueError(f'compression must be one of {sorted(_COMPRESSIONS)}, '
                             f'not {compression!r}')
        if not isinstance(chunk_size, int) or chunk_size < 1:
            raise ValueError(f'chunk_size must be a positive number of bytes, not {chunk_size!r}')
        if not isinstance(fsync_every, int) or fsync_every < 0:
            raise ValueError(f'fsync_every must be a number of chunks >= 0, not {fsync_every!r}')
        self._path = os.path.abspath(os.fspath(path))
        name = os.path.basename(self._path)
        self._file_name = f'{name}_0.mcap'
        parent = os.path.dirname(self._path)
        os.makedirs(parent, exist_ok=True)
        try:
            os.mkdir(self._path)
        except FileExistsError:
            raise FileExistsError(
                f'bag directory {self._path} already exists; refusing to overwrite it') from None
        self._lock = threading.RLock()
        self._topics = {}
        self._schema_ids = {}
        self._start_ns = _NO_START_NS
        self._end_ns = 0
        self._closed = False
        self._writing = False
        self._close_pending = False
        self._error = None
        self._fsync_every = fsync_every
        self._chunks_flushed = 0
        self._stream = open(os.path.join(self._path, self._file_name), 'xb')
        self._writer = Writer(
            self._stream, chunk_size=chunk_size, compression=_COMPRESSIONS[compression])
        self._writer.start(profile='ros2', library=_LIBRARY)
        # The mcap Writer writes to the stream only when it finishes a chunk (records outside
        # chunks aside), so a moved stream position means a finished chunk to flush.
        self._flushed_at = self._stream.tell()

    @property
    def path(self):
        """Return the bag directory (an absolute path)."""
        return self._path

    @property
    def error(self):
        """Return the BagWriteError that closed the bag, or None."""
        return self._error

    def add_topic(self, name, type_name, qos):
        """
        Register a topic; do it before writing its first message.

        :param name: Topic name, e.g. '/joint_states'.
        :param type_name: Message type, 'pkg/msg/Type'.
        :param qos: QosDescription of the publisher's offered QoS.

        :returns: The MCAP channel id of the topic.

        :raises ValueError: the topic is already registered, or the type name is malformed.
        :raises LookupError: the message definition is not installed.
        :raises RuntimeError: the bag is closed.
        :raises BagWriteError: the file could not be written.
        """
        if not _TOPIC_TYPE_NAME.match(type_name):
            raise ValueError(f'topic type must be pkg/msg/Type, not {type_name!r}')
        definition = message_definition(type_name)
        return self._add_channel(name, type_name, 'ros2msg', definition.encode(), 'cdr', {
            # Exactly the string rosbag2's MCAP plugin stores (yaml-cpp adds no final
            # newline); metadata.yaml holds the same profiles as a YAML list.
            'offered_qos_profiles': _dump_yaml([qos.to_rosbag2()]).rstrip('\n'),
            'topic_type_hash': '',
        })

    def copy_topic(self, schema, channel):
        """
        Register a topic as another rosbag2 MCAP file holds it, e.g. to rebuild a damaged bag.

        Schema and channel metadata are copied byte for byte: rosbags only hands out messages
        whose QoS strings in the MCAP channel and in metadata.yaml agree, and metadata.yaml gets
        the profiles parsed from that very string.

        :param schema: The topic's mcap.records.Schema; its name is the type, 'pkg/msg/Type'.
        :param channel: The topic's mcap.records.Channel, with rosbag2's metadata keys.

        :returns: The MCAP channel id of the topic in this bag.

        :raises ValueError: the topic is already registered.
        :raises KeyError: the channel has no 'offered_qos_profiles' metadata.
        :raises RuntimeError: the bag is closed.
        :raises BagWriteError: the file could not be written.
        """
        return self._add_channel(channel.topic, schema.name, schema.encoding, schema.data,
                                 channel.message_encoding, channel.metadata)

    def _add_channel(self, name, type_name, schema_encoding, schema_data, message_encoding,
                     metadata):
        with self._lock:
            self._check_open()
            if name in self._topics:
                raise ValueError(f'topic {name} is already in bag {self._path}')
            profiles = yaml.safe_load(metadata['offered_qos_profiles'])
            with self._storing():
                if type_name not in self._schema_ids:
                    self._schema_ids[type_name] = self._writer.register_schema(
                        name=type_name, encoding=schema_encoding, data=schema_data)
                channel_id = self._writer.register_channel(
                    topic=name, message_encoding=message_encoding,
                    schema_id=self._schema_ids[type_name], metadata=metadata)
                self._hand_over_chunk()  # registering can finish a chunk too
            self._topics[name] = _Topic(name, type_name, profiles,
                                        metadata.get('topic_type_hash', ''), channel_id)
            return channel_id

    def write(self, topic, cdr_bytes, log_time_ns, publish_time_ns=None, sequence=None):
        """
        Append one serialised message; hand the chunk it completes, if any, to the OS.

        :param topic: A registered topic name.
        :param cdr_bytes: The message as CDR, encapsulation header included (raw subscription
            bytes; rclpy.serialize_message() output works too, but may carry
            uninitialised padding bytes).
        :param log_time_ns: Receive time [ns]; rosbag2's time stamp for ordering and playback.
        :param publish_time_ns: Send time [ns]; defaults to `log_time_ns`.
        :param sequence: MCAP sequence number; defaults to the topic's message count so far,
            which stands in for the publisher's sequence number rosbag2 stores (a raw rclpy
            subscription does not hand it over).

        :raises KeyError: the topic is not registered.
        :raises ValueError: a negative time stamp.
        :raises RuntimeError: the bag is closed.
        :raises BagWriteError: the file could not be written; the bag is closed.
        """
        if publish_time_ns is None:
            publish_time_ns = log_time_ns
        if log_time_ns < 0 or publish_time_ns < 0:
            raise ValueError(f'time stamps must be >= 0 ns, not {log_time_ns}/{publish_time_ns}')
        with self._lock:
            self._check_open()
            try:
                entry = self._topics[topic]
            except KeyError:
                raise KeyError(f'topic {topic} was not added to bag {self._path}') from None
            self._writing = True
            try:
                with self._storing():
                    self._writer.add_message(
                        channel_id=entry.channel_id,
                        log_time=log_time_ns,
                        data=cdr_bytes,
                        publish_time=publish_time_ns,
                        sequence=entry.message_count if sequence is None else sequence,
                    )
                    self._hand_over_chunk()
                entry.message_count += 1
                self._start_ns = min(self._start_ns, log_time_ns)
                self._end_ns = max(self._end_ns, log_time_ns)
            finally:
                self._writing = False
                if self._close_pending:
                    self._finish()

    def flush(self):
        """
        End the chunk being filled early and hand it to the operating system.

        Bounds what a killed process loses to what arrived since the last call (or since the
        last full chunk). Every chunk costs a little compression and a chunk index entry; a
        call with nothing new to write costs nothing.

        :raises RuntimeError: the bag is closed.
        :raises BagWriteError: the file could not be written; the bag is closed.
        """
        with self._lock:
            self._check_open()
            with self._storing():
                self._writer.flush()  # finishes a chunk that holds messages, flushes the stream
                self._hand_over_chunk()

    def message_count(self, topic):
        """Return the number of messages written so far on `topic`."""
        with self._lock:
            return self._topics[topic].message_count

    def close(self):
        """
        Finish the bag: the MCAP summary first, then metadata.yaml.

        Idempotent; later calls do nothing. If it interrupted a write() on this thread (signal
        handler), the bag is finished when that write() returns.
        """
        with self._lock:
            if self._closed:
                return
            if self._writing:
                self._close_pending = True
                return
            self._finish()

    def __enter__(self):
        """Return the writer itself."""
        return self

    def __exit__(self, exc_type, exc_value, traceback):
        """Close the bag, also on error, so what was recorded stays readable."""
        self.close()

    def _check_open(self):
        if self._closed or self._close_pending:
            raise RuntimeError(f'bag {self._path} is closed')

    @contextlib.contextmanager
    def _storing(self):
        """Turn an OSError of the bag's files into BagWriteError, closing the bag for good."""
        try:
            yield
        except OSError as error:
            self._closed = True
            self._close_pending = False
            self._error = BagWriteError(f'cannot write bag {self._path}: {error}')
            try:
                self._stream.close()
            except OSError:
                pass  # the buffered bytes meet the same error; close() frees the file anyway
            raise self._error from error

    def _hand_over_chunk(self):
        """Flush a chunk the mcap Writer has just finished to the OS; fsync if it is due."""
        position = self._stream.tell()
        if position == self._flushed_at:
            return
        self._stream.flush()
        self._flushed_at = position
        self._chunks_flushed += 1
        if self._fsync_every and self._chunks_flushed % self._fsync_every == 0:
            os.fsync(self._stream.fileno())

    def _finish(self):
        # Marked closed first: whatever fails below, a second close() must not retry on a
        # half-finished file.
        self._closed = True
        self._close_pending = False
        info = self._metadata()
        with self._storing():
            try:
                # rosbag2 stores its metadata in the MCAP file too, so the file alone is
                # complete.
                self._writer.add_metadata('rosbag2', {'serialized_metadata': _dump_yaml(info)})
                self._writer.finish()
            finally:
                self._stream.close()
            temporary = os.path.join(self._path, _METADATA_FILE + '.tmp')
            with open(temporary, 'w', encoding='utf-8') as stream:
                stream.write(_dump_yaml({'rosbag2_bagfile_information': info}))
            # Atomic, so a reader never sees a truncated metadata.yaml.
            os.replace(temporary, os.path.join(self._path, _METADATA_FILE))

    def _metadata(self):
        count = sum(topic.message_count for topic in self._topics.values())
        start = self._start_ns if count else _NO_START_NS
        duration = {'nanoseconds': self._end_ns - start if count else 0}
        return {
            'version': _METADATA_VERSION,
            'storage_identifier': 'mcap',
            'duration': duration,
            'starting_time': {'nanoseconds_since_epoch': start},
            'message_count': count,
            'topics_with_message_count': [
                {
                    'topic_metadata': {
                        'name': topic.name,
                        'type': topic.type_name,
                        'serialization_format': 'cdr',
                        'offered_qos_profiles': topic.offered_qos_profiles,
                        'type_description_hash': topic.type_description_hash,
                    },
                    'message_count': topic.message_count,
                }
                for topic in self._topics.values()
            ],
            'compression_format': '',
            'compression_mode': '',
            'relative_file_paths': [self._file_name],
            'files': [{
                'path': self._file_name,
                'starting_time': {'nanoseconds_since_epoch': start},
                'duration': duration,
                'message_count': count,
            }],
            'custom_data': {},
            'ros_distro': _ROS_DISTRO,
        }


def _storage_files(path):
    """Return the MCAP files of a bag directory, in the order metadata.yaml lists them."""
    with open(os.path.join(path, _METADATA_FILE), encoding='utf-8') as stream:
        info = yaml.safe_load(stream)['rosbag2_bagfile_information']
    if info['storage_identifier'] != 'mcap':
        raise ValueError(f'bag {path} uses storage {info["storage_identifier"]!r}, not mcap')
    return [os.path.join(path, os.path.basename(name)) for name in info['relative_file_paths']]


def read_bag(path, topics=None):
    """
    Iterate over the messages of a bag directory, in log-time order within each file.

    :param path: Bag directory with metadata.yaml and MCAP storage.
    :param topics: only these topics (fully qualified names); None: every topic

    :yields: (topic, type_name, log_time_ns, cdr_bytes) tuples; log_time_ns in [ns].
    """
    for file_path in _storage_files(path):
        with open(file_path, 'rb') as stream:
            for schema, channel, message in make_reader(stream).iter_messages(
                    topics=topics, log_time_order=True):
                yield channel.topic, schema.name, message.log_time, message.data


def bag_message_counts(path):
    """
    Return {topic: message count} of a bag directory, from its MCAP summary statistics.

    Topics registered without messages count 0. Independent of metadata.yaml's counts, which
    makes it a check on them.

    :raises ValueError: an MCAP file has no statistics (it was not closed properly).
    """
    counts = {}
    for file_path in _storage_files(path):
        with open(file_path, 'rb') as stream:
            summary = make_reader(stream).get_summary()
        if summary is None or summary.statistics is None:
            raise ValueError(f'{file_path} has no summary statistics; was the bag closed?')
        per_channel = summary.statistics.channel_message_counts
        for channel_id, channel in summary.channels.items():
            counts[channel.topic] = counts.get(channel.topic, 0) + per_channel.get(channel_id, 0)
    return counts
