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
Whether a publisher has the subscribers a run waits for before its first message.

A count alone cannot tell the recorder from one more controller: /setpoint has a subscriber
per PID and the recorder, and "two matched" came true with both PIDs while the recorder was
still discovering the planner (a discovery packet lost on a busy machine is repaired only
seconds later): the bag missed the first setpoint windows. So the recorder is recognised in
the ROS graph, as the node in this namespace that publishes ``recorder/progress`` (the
recorder node of this package, whatever it was renamed to), and it must be among the
publisher's subscribers. Every subscriber the graph shows whose QoS can match must also have
matched the publisher: a reliable volatile writer delivers nothing to a reader it matches
after the write.
"""

import time

from rclpy.qos import qos_check_compatible, QoSCompatibility, QoSProfile

from . import interface

#: Wall time a publisher waits silently; then it says every this often what it waits for [s].
REPORT_AFTER = 5.0


class SubscriberGate:
    """
    The subscribers one publisher waits for: ``others`` of any node, and the recorder.

    :param node: the rclpy node that owns the publisher
    :param publisher: rclpy publisher
    :param others: subscribers to wait for besides the recorder (controllers, the planner)
    :param recorder: wait for the recorder too (``wait_for_recorder``)
    """

    def __init__(self, node, publisher, others, recorder):
        self.node = node
        self.publisher = publisher
        self.others = others
        self.recorder = recorder
        self._qos = publisher.qos_profile
        self._progress_topic = node.resolve_topic_name(interface.RECORDER_PROGRESS.name)
        self._reported = time.monotonic()

    def missing(self):
        """Return what the publisher still waits for, as words ('' once it has them all)."""
        if not self.others and not self.recorder:
            return ''
        subscribers = [info for info in self.node.get_subscriptions_info_by_topic(
            self.publisher.topic_name) if self._can_match(info.qos_profile)]
        matched = self.publisher.get_subscription_count()
        wanted = max(len(subscribers), self.others + int(self.recorder))
        if matched < wanted:
            return f'{self.publisher.topic_name}: {matched} of {wanted} subscribers matched'
        if self.recorder:
            recorders = {(info.node_name, info.node_namespace) for info in
                         self.node.get_publishers_info_by_topic(self._progress_topic)}
            if not any((info.node_name, info.node_namespace) in recorders
                       for info in subscribers):
                return (f'{self.publisher.topic_name}: the recorder (publisher of '
                        f'{self._progress_topic}) has not subscribed yet')
        return ''

    def _can_match(self, requested):
        """
        Return whether a reader asking ``requested`` can match this publisher.

        Reliability and durability only: the graph reports a reader's deadline and liveliness
        as durations where the publisher's own profile holds "default", which the check
        would call a mismatch; the interface's topics set neither.
        """
        asked = QoSProfile(history=requested.history, depth=max(1, requested.depth),
                           reliability=requested.reliability, durability=requested.durability)
        return qos_check_compatible(self._qos, asked)[0] != QoSCompatibility.ERROR

    def ready(self):
        """Return whether the publisher has every subscriber it waits for; say what it lacks."""
        missing = self.missing()
        if missing and time.monotonic() - self._reported >= REPORT_AFTER:
            self._reported = time.monotonic()
            self.node.get_logger().info(f'{self.node.get_name()}: waiting before the first '
                                        f'message: {missing}')
        return not missing
