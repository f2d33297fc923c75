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
What a run waits for before step 0, over real DDS (domains 190 and 191, loopback).

Both sides of every match the recorder needs. The publisher's side (SubscriberGate): the
planner's case that lost setpoint windows, two PIDs matched /setpoint before the recorder
did, so the gate waits for the recorder by its role (the node that publishes
recorder/progress, whatever its name), not for a count, and never for a subscriber whose QoS
cannot match. The recorder's side (/recorder/matched): a reliable volatile reader drops what
a writer sent before the reader matched that writer, which cost a busy machine's bag its
first 119 steps, so the recorder reports what its readers matched and the plant waits for it.
"""

import time

from harness.node_set import node_environment, start, stop, wait_for_line
from planar2dof_sim import interface
from planar2dof_sim.recorder_node import Recorder
from planar2dof_sim.subscriber_gate import REPORT_AFTER, SubscriberGate
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, QoSProfile
from std_msgs.msg import String
import yaml

DOMAIN_ID = 190
#: Domain of the plant started as a process beside this test's nodes.
PLANT_DOMAIN_ID = 191
#: The plant's topics a run records, as the recorder's report names them.
PLANT_STREAMS = ('/clock', '/joint_states', '/link_poses', '/link_momenta', '/end_effector',
                 '/energy', '/visualization_markers', '/joint1/reaction', '/joint2/reaction')


def node_graph(domain_id):
    """Yield (make_node, settle): nodes in one context on a domain, spun by settle."""
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain_id)
    executor = SingleThreadedExecutor(context=context)
    nodes = []

    def make_node(name, namespace='/', node_class=None, **kwargs):
        node = (node_class(context=context, **kwargs) if node_class else
                rclpy.create_node(name, namespace=namespace, context=context))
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


@pytest.fixture
def graph():
    """Yield node_graph of DOMAIN_ID."""
    yield from node_graph(DOMAIN_ID)


@pytest.fixture
def plant_graph():
    """Yield node_graph of PLANT_DOMAIN_ID."""
    yield from node_graph(PLANT_DOMAIN_ID)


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


def test_the_recorder_reports_the_publishers_its_readers_matched(graph, tmp_path):
    """Prove /recorder/matched counts a topic's publishers as they match, latched."""
    make_node, settle = graph
    make_node('recorder', node_class=Recorder, parameter_overrides=[
        rclpy.parameter.Parameter('bag_path', value=str(tmp_path / 'bag'))])
    reports = []
    listener = make_node('listener')
    listener.create_subscription(interface.RECORDER_MATCHED.type, interface.RECORDER_MATCHED.name,
                                 lambda msg: reports.append(yaml.safe_load(msg.data)),
                                 interface.RECORDER_MATCHED.qos)
    assert settle(lambda: reports)
    assert set(reports[-1]) == {interface.resolve(topic.name)
                                for topic in interface.all_topics(2)}
    assert set(reports[-1].values()) == {0}
    talker = make_node('talker')
    for _ in range(2):
        talker.create_publisher(interface.JOINT_STATES.type, interface.JOINT_STATES.name,
                                interface.JOINT_STATES.qos)
    assert settle(lambda: reports[-1]['/joint_states'] == 2)
    assert reports[-1]['/clock'] == 0


class RecorderStandIn:
    """A node in the recorder's role whose report of matched publishers the test writes."""

    def __init__(self, make_node):
        self.node = make_node('recorder')
        self.node.create_publisher(interface.RECORDER_PROGRESS.type,
                                   interface.RECORDER_PROGRESS.name,
                                   interface.RECORDER_PROGRESS.qos)
        self.subscriptions = [self.node.create_subscription(
            topic.type, topic.name, lambda _msg: None, topic.qos)
            for topic in interface.all_topics(2)]
        self._report = self.node.create_publisher(interface.RECORDER_MATCHED.type,
                                                  interface.RECORDER_MATCHED.name,
                                                  interface.RECORDER_MATCHED.qos)

    def report(self, counts):
        """Publish ``counts`` ({topic: publishers matched}) as the recorder would."""
        self._report.publish(String(data=yaml.safe_dump(counts)))


def test_the_plant_waits_until_the_recorder_matched_it_too(plant_graph, tmp_path):
    """
    Prove a recorded run starts only once the recorder's readers matched the plant.

    The stand-in's readers have matched the plant's writers (so the plant's own side is
    complete), but its report says /clock has no publisher: the plant must wait, and say
    what for, until the report is complete; then it runs to the end.
    """
    make_node, settle = plant_graph
    recorder = RecorderStandIn(make_node)
    recorder.report(dict.fromkeys(PLANT_STREAMS, 1) | {'/clock': 0})
    logs = tmp_path / 'logs'
    logs.mkdir()
    plant = {'plant': start('plant', [
        'plant', '--ros-args', '-p', 'plant.mode:=realtime', '-p', 'run_duration:=0.2',
        '-p', 'wait_for_recorder:=true'], node_environment(PLANT_DOMAIN_ID), logs)}
    try:
        waited = 'waiting before step 0: the recorder has matched 0 of 1 publishers of /clock'
        assert settle(lambda: waited in (logs / 'plant.log').read_text(),
                      timeout=REPORT_AFTER + 20.0), (logs / 'plant.log').read_text()
        assert 'run starts' not in (logs / 'plant.log').read_text()
        recorder.report(dict.fromkeys(PLANT_STREAMS, 1))
        assert settle(lambda: plant['plant'].poll() is not None, timeout=30.0)
        wait_for_line(logs, 'plant', 'run complete', plant['plant'], timeout=1.0)
    finally:
        codes = stop(plant)
    assert codes['plant'] == 0, (logs / 'plant.log').read_text()
