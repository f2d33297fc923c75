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

"""The paced plant's deadline counting and its timing statistics (no DDS)."""

from planar2dof_sim.pacing import CommandAges, PeriodStatistics, RateMeter, StepClock
import pytest


def test_a_step_is_due_once_its_deadline_passed():
    """Prove step k -> k + 1 is due only from start + (k + 1) · period on."""
    clock = StepClock(start=10.0, period=0.001, catch_up_steps=3)
    assert not clock.due(0, 10.0005) and clock.due(0, 10.001)
    assert not clock.due(4, 10.0045) and clock.due(4, 10.005)


def test_missed_deadlines_are_caught_up_only_up_to_the_bound():
    """Prove a stalled plant catches up at most catch_up_steps; the rest is forgiven."""
    clock = StepClock(start=0.0, period=0.001, catch_up_steps=3)
    now = 0.0105  # ten deadlines passed while the plant waited at step 0
    step = 0
    while clock.due(step, now):  # the answers come at once: the plant steps without waiting
        step += 1
    assert step == 1 + 3
    # The first due step found the plant 10.5 - (1 - EARLY) periods late, 3 of them kept.
    assert clock.forgiven == pytest.approx(0.0105 - (1 - StepClock.EARLY) * 0.001 - 0.003)
    assert not clock.due(step, now) and clock.due(step, now + 0.0011)  # one period on


def test_rate_meter_divides_sim_time_by_wall_time():
    """Prove the real-time factor overall and over the last interval."""
    meter = RateMeter(start=100.0)
    assert meter.recent(101.0, 0.5) == pytest.approx(0.5)
    assert meter.recent(103.0, 2.5) == pytest.approx(1.0)
    assert meter.overall(104.0, 2.0) == pytest.approx(0.5)


def test_period_statistics_of_a_known_sequence():
    """Prove rate (4 periods in 5 ms) and share within ±10 % for one 2 ms gap in 1 ms steps."""
    stats = PeriodStatistics(capacity=10)
    for start in (0.0, 0.001, 0.002, 0.004, 0.005):
        stats.tick(start)
    line = stats.summary(0.001)
    assert 'rate 800.0 Hz' in line and '75.0 % within' in line


def test_command_ages_skip_joints_without_a_command():
    """Prove mean / p99 / max per joint, with -1 (no command yet) left out."""
    ages = CommandAges(capacity=4, joint_names=['joint1', 'joint2'])
    for row in ([-1, 0], [0, 0], [2, 1], [0, 3]):
        ages.note(row)
    stats = ages.statistics()
    assert stats['joint1'][0] == pytest.approx(2 / 3) and stats['joint1'][2] == 2
    assert stats['joint2'][0] == pytest.approx(1.0) and stats['joint2'][2] == 3
    assert 'joint2 mean 1.00' in ages.summary()
