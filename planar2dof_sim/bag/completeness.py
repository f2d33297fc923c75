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
Whether a bag holds every message the node set published, from the bag alone.

The nodes' reports (``published_counts``) are recorded like any topic; they are compared
with the bag's own message counts by :mod:`planar2dof_sim.published_counts`.
"""

from rclpy.serialization import deserialize_message
from std_msgs.msg import String

from .writer import bag_message_counts, read_bag
from .. import interface
from ..published_counts import completeness_line, CountsError, parse_report


def bag_reports(path):
    """
    Return the reports a bag holds, {node: {topic: count}}, the last one of each node.

    :param path: bag directory
    :raises CountsError: a report in the bag is malformed (named with its topic)
    """
    reports = {}
    for topic, _type, _time, data in read_bag(path, topics=_counts_topics(path)):
        try:
            node, counts = parse_report(deserialize_message(data, String).data)
        except CountsError as error:
            raise CountsError(f'{topic}: {error}') from None
        reports[node] = counts
    return reports


def _counts_topics(path):
    """Return the bag's ``published_counts`` topics, of every namespace."""
    return [topic for topic in bag_message_counts(path)
            if topic.rsplit('/', 1)[-1] == interface.PUBLISHED_COUNTS.name]


def bag_line(path):
    """
    Return the :func:`completeness_line` of a closed bag, from its own reports and counts.

    :raises CountsError: a report in the bag is malformed
    :raises ValueError: the bag was not closed (no summary statistics)
    """
    return completeness_line(bag_reports(path), bag_message_counts(path))
