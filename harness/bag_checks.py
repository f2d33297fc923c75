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

"""Checks on recorded bags for the tests: the independent rosbags reader, field comparison."""

from planar2dof_sim.bag.writer import BagWriter, QosDescription
from rosbags.rosbag2 import Reader
from rosbags.typesys import get_typestore
from rosbags.typesys import Stores


def assert_same_fields(expected, actual, where='msg'):
    """Compare an rclpy message field by field with one another library decoded."""
    if hasattr(expected, 'get_fields_and_field_types'):
        for field in expected.get_fields_and_field_types():
            assert_same_fields(getattr(expected, field), getattr(actual, field),
                               f'{where}.{field}')
    elif isinstance(expected, (str, bool, int, float)):
        assert expected == actual, where
    else:
        # Sequences come as list, array.array, bytes or numpy arrays depending on the library.
        expected, actual = list(expected), list(actual)
        assert len(expected) == len(actual), where
        for i, (item, other) in enumerate(zip(expected, actual)):
            assert_same_fields(item, other, f'{where}[{i}]')


def read_with_rosbags(path):
    """
    Read a bag with the independent rosbags reader and its own Jazzy typestore.

    :param path: bag directory
    :return: ({topic: [message]}, {topic: [log time ns]}, {topic: Connection})
    """
    typestore = get_typestore(Stores.ROS2_JAZZY)
    messages, times, connections = {}, {}, {}
    with Reader(path) as reader:
        for connection in reader.connections:
            connections[connection.topic] = connection
        for connection, time_ns, raw in reader.messages():
            messages.setdefault(connection.topic, []).append(
                typestore.deserialize_cdr(raw, connection.msgtype))
            times.setdefault(connection.topic, []).append(time_ns)
    return messages, times, connections


def write_bag(path, records):
    """Write (topic, type name, log time [ns], CDR bytes) records by log time; return path."""
    added = set()
    with BagWriter(path) as writer:
        for topic, type_name, log_time, data in sorted(records, key=lambda r: r[2]):
            if topic not in added:
                writer.add_topic(topic, type_name, QosDescription())
                added.add(topic)
            writer.write(topic, data, log_time)
    return path
