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
The nodes' reports of what they published, and whether a bag holds all of it (no ROS).

Every node of the set counts what each of its publishers sent and says so once, at its end,
on ``published_counts`` (latched; YAML ``{node: /plant, topics: {/joint_states: 10001,
…}}``), before it waits for its subscribers' acknowledgements. The recorder writes those
reports into the bag like any message, so the check needs nothing but the bag: the recorder
makes it when it closes the bag, ``run_summary`` (and so ``launch.sh``) from the bag later.

A topic is short when the bag holds fewer messages than its publishers' reports add up to.
A bag may hold more (a publisher that does not report, ``ros2 topic pub``), which is not a
loss. A node that reported nothing (killed, or not of this package) is not counted: the line
names the nodes whose counts were checked.
"""

from collections import Counter

import yaml


class CountsError(ValueError):
    """A ``published_counts`` message that is not a node's report."""


def parse_report(text):
    """
    Return (node, {topic: count}) of one ``published_counts`` message.

    :param text: the message's data, YAML ``{node: NAME, topics: {TOPIC: COUNT}}``
    :raises CountsError: the text is not such a report
    """
    try:
        report = yaml.safe_load(text)
    except yaml.YAMLError as error:
        raise CountsError(f'not YAML: {error}') from None
    if not isinstance(report, dict) or not isinstance(report.get('node'), str) or (
            not isinstance(report.get('topics'), dict)):
        raise CountsError('not a mapping with node (a name) and topics (a mapping)')
    topics = report['topics']
    if not all(isinstance(topic, str) and isinstance(count, int) and count >= 0
               for topic, count in topics.items()):
        raise CountsError('topics must map topic names to counts >= 0')
    return report['node'], dict(topics)


def report_text(node, counts):
    """Return the ``published_counts`` data of a node: YAML {node, topics: {topic: count}}."""
    return yaml.safe_dump({'node': node, 'topics': dict(counts)}, sort_keys=False)


def shortfalls(reports, recorded):
    """
    Return the recorded topics that hold fewer messages than their publishers sent.

    :param reports: {node: {topic: messages it published}}
    :param recorded: {topic: messages in the bag} of every topic the bag records (a topic
        published but not recorded is not a loss)
    :return: {topic: (recorded, published)}, in the order of ``recorded``
    """
    published = Counter()
    for counts in reports.values():
        published.update(counts)
    return {topic: (count, published[topic]) for topic, count in recorded.items()
            if count < published[topic]}


def completeness_line(reports, recorded):
    """
    Return one line on a bag's completeness: ``bag complete``, ``bag short`` or ``bag unchecked``.

    :param reports: {node: {topic: messages it published}}
    :param recorded: {topic: messages in the bag}
    """
    if not reports:
        return 'bag unchecked: no node reported what it published (published_counts)'
    nodes = ', '.join(sorted(reports))
    short = shortfalls(reports, recorded)
    if not short:
        checked = sum(count for counts in reports.values()
                      for topic, count in counts.items() if topic in recorded)
        return (f'bag complete: all {checked} messages that {nodes} published on the '
                'recorded topics are in the bag')
    return 'bag short: ' + '; '.join(
        f'{topic} {count} of {published} ({published - count} missing)'
        for topic, (count, published) in short.items()) + f' (counts of {nodes})'


def is_short(line):
    """Return whether a :func:`completeness_line` says that messages are missing."""
    return line.startswith('bag short')
