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
SubscriberGate over real DDS (domain 190, loopback): the recorder is told from a controller.

The planner's case that lost setpoint windows: two PIDs matched /setpoint before the
recorder did. The gate must wait for the recorder by its role (the node that publishes
recorder/progress, whatever its name), not for a count, and must not wait for a subscriber
whose QoS can never match.
"""

import time

from planar2dof_sim import interface
from planar2dof_sim.subscriber_gate import SubscriberGate
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, QoSProfile

DOMAIN_ID = 190


@pytest.fixture
def graph():
    """Yield (make_node, settle): nodes in one context on DOMAIN_ID, spun by settle."""
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=DOMAIN_ID)
    executor = SingleThreadedExecutor(context=context)
    nodes = []

    def make_node(name, namespace='/'):
        node = rclpy.create_node(name, namespace=namespace, context=context)
        executor.add_node(node)
        nodes.append(node)
        return node

    def settle(condition, timeout=10.0):
        """Spin until condition() or the timeout; return condition()."""
        end = time.monotonic() + timeout
        while not condition() and time.monotonic() < end:
            executor.spin_once(timeout_sec=0.02)
        return condition()

    yield make_node, settle
    for node in nodes:
        node.destroy_node()
    rclpy.shutdown(context=context)


def subscribe_setpoint(node, qos=interface.SETPOINT.qos):
    """Give ``node`` a /setpoint subscription (relative name, so in its namespace)."""
    return node.create_subscription(interface.SETPOINT.type, interface.SETPOINT.name,
                                    lambda _msg: None, qos)


def planner(make_node, recorder):
    """Return (publisher, gate) of a planner waiting for a controller and maybe the recorder."""
    node = make_node('trajectory')
    publisher = node.create_publisher(interface.SETPOINT.type, interface.SETPOINT.name,
                                      interface.SETPOINT.qos)
    return publisher, SubscriberGate(node, publisher, 1, recorder)


def test_two_controllers_do_not_stand_in_for_the_recorder(graph):
    """Prove two matched PIDs leave the gate shut until the recorder subscribes too."""
    make_node, settle = graph
    publisher, gate = planner(make_node, recorder=True)
    for j in (1, 2):
        subscribe_setpoint(make_node(f'pid_joint{j}'))
    assert settle(lambda: publisher.get_subscription_count() == 2)
    assert not settle(gate.ready, timeout=0.5)
    assert 'the recorder' in gate.missing() and '/setpoint' in gate.missing()
    # A renamed recorder is the recorder still: it publishes recorder/progress.
    recorder = make_node('my_bag_writer')
    recorder.create_publisher(interface.RECORDER_PROGRESS.type,
                              interface.RECORDER_PROGRESS.name, interface.RECORDER_PROGRESS.qos)
    assert not settle(gate.ready, timeout=0.5), 'a recorder not subscribed to /setpoint'
    subscribe_setpoint(recorder)
    assert settle(gate.ready) and gate.missing() == ''


def test_a_recorder_of_another_namespace_does_not_count(graph):
    """Prove /arm2's recorder opens no gate of /setpoint in the root namespace."""
    make_node, settle = graph
    publisher, gate = planner(make_node, recorder=True)
    subscribe_setpoint(make_node('pid_joint1'))
    other = make_node('recorder', namespace='/arm2')
    other.create_publisher(interface.RECORDER_PROGRESS.type, interface.RECORDER_PROGRESS.name,
                           interface.RECORDER_PROGRESS.qos)
    subscribe_setpoint(other)  # /arm2/setpoint
    assert settle(lambda: publisher.get_subscription_count() == 1)
    assert not settle(gate.ready, timeout=0.5)


def test_without_the_recorder_one_controller_is_enough(graph):
    """Prove wait_for_recorder false waits for one controller only."""
    make_node, settle = graph
    _publisher, gate = planner(make_node, recorder=False)
    assert not gate.ready() and '0 of 1 subscribers matched' in gate.missing()
    subscribe_setpoint(make_node('pid_joint1'))
    assert settle(gate.ready)


def test_a_subscriber_whose_qos_cannot_match_is_not_waited_for(graph):
    """Prove an incompatible reader (transient-local asked, volatile offered) blocks nothing."""
    make_node, settle = graph
    publisher, gate = planner(make_node, recorder=False)
    echo = make_node('echo')
    subscribe_setpoint(echo, QoSProfile(depth=10, durability=DurabilityPolicy.TRANSIENT_LOCAL))
    assert settle(lambda: len(echo.get_publishers_info_by_topic('/setpoint')) == 1)
    assert not gate.ready()  # nobody usable yet
    subscribe_setpoint(make_node('pid_joint1'))
    assert settle(gate.ready) and publisher.get_subscription_count() == 1
