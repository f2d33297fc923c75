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
Lockstep answers (lockstep.StepReply), without DDS: what is sent, once, and again.

A recording publisher stands in for rclpy's; messages are made by a counter, so a test can
tell a message made twice from one sent twice.
"""

from planar2dof_sim.lockstep import StepReply


class RecordingPublisher:
    """Publisher double: keeps what is published; its subscribers are there or not."""

    def __init__(self, subscribed=True):
        self.subscribed = subscribed
        self.sent = []

    def ready(self):
        """Return whether the test made the subscribers be there."""
        return self.subscribed

    def publish(self, message):
        """Keep the message."""
        self.sent.append(message)


class Maker:
    """make_message double: returns (step, how many messages were made before)."""

    def __init__(self):
        self.made = []

    def __call__(self, step):
        """Make the message of ``step``."""
        self.made.append(step)
        return (step, len(self.made))


def test_a_repeat_resends_the_same_message_without_making_it_again():
    """Prove the PID case (no lookahead): each step is made once; a repeat sends it again."""
    publisher, make = RecordingPublisher(), Maker()
    reply = StepReply(publisher, publisher.ready)
    for step in (0, 0, 1, 1, 1, 2):
        assert reply.answer(step, make)
    assert make.made == [0, 1, 2]
    assert publisher.sent == [(0, 1), (0, 1), (1, 2), (1, 2), (1, 2), (2, 3)]
    assert reply.published == 6 and reply.last_step == 2


def test_skipped_steps_are_never_made():
    """Prove a jump (a controller restarted mid-run) makes only the step asked for."""
    publisher, make = RecordingPublisher(), Maker()
    reply = StepReply(publisher, publisher.ready)
    reply.answer(3, make)
    reply.answer(7, make)
    assert make.made == [3, 7] and [m[0] for m in publisher.sent] == [3, 7]


def test_lookahead_sends_the_next_step_once_and_repeats_send_both():
    """Prove the planner case: step k brings k + 1 along; a repeat of k sends k and k + 1."""
    publisher, make = RecordingPublisher(), Maker()
    reply = StepReply(publisher, publisher.ready, lookahead=1)
    reply.answer(0, make)  # the first answer: steps 0 and 1
    reply.answer(1, make)  # step 1 went out already: only 2
    reply.answer(1, make)  # the plant re-sent step 1: 1 and 2 again, not remade
    reply.answer(2, make)
    assert make.made == [0, 1, 2, 3]
    assert [m[0] for m in publisher.sent] == [0, 1, 2, 1, 2, 3]
    assert publisher.sent[3] == publisher.sent[1]  # the very message sent before


def test_an_old_step_arriving_late_sends_only_what_is_still_held():
    """Prove a stale repeat neither fails nor remakes a step already dropped."""
    publisher, make = RecordingPublisher(), Maker()
    reply = StepReply(publisher, publisher.ready, lookahead=1)
    for step in (0, 1, 2):
        reply.answer(step, make)
    sent = len(publisher.sent)
    reply.answer(0, make)  # steps 0 and 1 are no longer held
    assert make.made == [0, 1, 2, 3] and len(publisher.sent) == sent


def test_nothing_is_sent_before_the_subscribers_were_there_once():
    """Prove the start-up wait, and that a subscriber lost later does not silence answers."""
    publisher, make = RecordingPublisher(subscribed=False), Maker()
    reply = StepReply(publisher, publisher.ready)
    assert not reply.answer(0, make) and publisher.sent == [] and make.made == []
    publisher.subscribed = True
    assert reply.answer(0, make)
    publisher.subscribed = False
    assert reply.answer(1, make) and [m[0] for m in publisher.sent] == [0, 1]


def test_a_window_is_made_once_and_sent_one_step_before_it_begins():
    """Prove the windowed planner: step k brings the window of k + 1 only when it starts."""
    publisher, make = RecordingPublisher(), Maker()
    reply = StepReply(publisher, publisher.ready, lookahead=1, window=4)
    sent_after = []
    for step in range(9):
        reply.answer(step, make)
        sent_after.append([m[0] for m in publisher.sent])
    assert make.made == [0, 4, 8]  # each window's first step, made once
    assert sent_after[0] == sent_after[2] == [0]  # window 0 at the first step
    assert sent_after[3] == sent_after[6] == [0, 4]  # window 1 (steps 4 … 7) with step 3
    assert sent_after[7] == [0, 4, 8]


def test_a_repeat_resends_every_window_it_covers():
    """Prove a re-sent step brings back its own window and the next one it looks into."""
    publisher, make = RecordingPublisher(), Maker()
    reply = StepReply(publisher, publisher.ready, lookahead=1, window=4)
    for step in (0, 1, 2, 3, 3, 5, 5):
        reply.answer(step, make)
    assert make.made == [0, 4]
    # 0 (first step), 4 (step 3 looks into it), 0 and 4 (repeat of 3), 4 (repeat of 5)
    assert [m[0] for m in publisher.sent] == [0, 4, 0, 4, 4]
    assert reply.published == 5 and reply.last_step == 5
