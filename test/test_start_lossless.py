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
Step 0 of a recorded run reaches a reader the middleware matched, over DDS (domain 192).

The defect it guards against: the plant built a topic's message only once a matched event
had told its executor of a subscriber. The middleware matches first and the event reaches
the executor later, so at step 0 a recorder matched on both sides could still be unknown
to the plant, and the bag lacked step 0 of every topic only the recorder reads
(/link_poses, /energy, the reactions, the first marker array: 1 run in 4 on a busy
2-core machine). Here the plant's executor never runs, so no event is ever delivered: the
state of the middleware alone must decide.
"""

import time

from planar2dof_sim import interface, lockstep
from planar2dof_sim.plant_node import Plant
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor

DOMAIN_ID = 192
#: Topics of the plant that no node of the set reads, only the recorder.
RECORDER_ONLY = (interface.LINK_POSES, interface.LINK_MOMENTA, interface.END_EFFECTOR,
                 interface.ENERGY, interface.MARKERS, interface.reaction_topic('joint1'),
                 interface.reaction_topic('joint2'))


#: A recorded lockstep plant (lockstep: no SCHED_FIFO for the test process).
ARGS = ['plant', '--ros-args', '-p', 'wait_for_recorder:=true', '-p', 'plant.mode:=lockstep']


@pytest.fixture
def context():
    """Yield an rclpy context on DOMAIN_ID whose arguments are the plant's (ARGS)."""
    context = rclpy.Context()
    rclpy.init(args=ARGS, context=context, domain_id=DOMAIN_ID)
    yield context
    rclpy.shutdown(context=context)


def spin_until(executor, condition, timeout=10.0):
    """Spin ``executor`` until ``condition()`` or the timeout; return ``condition()``."""
    end = time.monotonic() + timeout
    while not condition() and time.monotonic() < end:
        executor.spin_once(timeout_sec=0.02)
    return condition()


def test_a_recorded_plant_sends_step_0_to_every_reader_matched_in_the_middleware(context):
    """Prove step 0 of each recorder-only topic is sent before any matched event is seen."""
    plant = Plant(ARGS, context=context)
    reader = rclpy.create_node('recorder_stand_in', context=context)
    received = {topic.name: [] for topic in RECORDER_ONLY}
    subscriptions = [reader.create_subscription(topic.type, topic.name,
                                                received[topic.name].append, topic.qos)
                     for topic in RECORDER_ONLY]
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(reader)  # the plant is never spun: its matched events stay queued
    try:
        publishers = [plant._topic_publishers[topic.name] for topic in RECORDER_ONLY]
        assert spin_until(executor, lambda: all(
            publisher.get_subscription_count() == 1 for publisher in publishers) and all(
            subscription.get_publisher_count() == 1 for subscription in subscriptions))
        assert not any(plant._matched[topic.name] for topic in RECORDER_ONLY), (
            'a matched event reached the plant; the test would prove nothing')
        plant._publish_state()  # step 0, as the start sends it
        assert spin_until(executor, lambda: all(received.values())), (
            'step 0 missing on ' + ', '.join(name for name, got in received.items() if not got))
        stamped = [interface.LINK_POSES, interface.END_EFFECTOR,
                   interface.reaction_topic('joint1'), interface.reaction_topic('joint2')]
        for topic in stamped:
            assert lockstep.stamp_step(received[topic.name][0].header.stamp, 0.001) == 0
    finally:
        executor.remove_node(reader)
        reader.destroy_node()
        plant.destroy_node()
