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

"""The plant's command gate: rejection reasons, saturation, live joints, the watchdog (no DDS)."""

import math

from planar2dof_sim.commands import CommandGate, SAFE_TORQUE
import pytest

JOINTS = ['joint1', 'joint2']


@pytest.fixture
def gate():
    """Return a stepped gate with limits 5 and 2 N·m and a 0.5 s watchdog."""
    return CommandGate(JOINTS, [5.0, 2.0], 0.5)


@pytest.mark.parametrize('names, efforts', [
    ([], []),
    (['joint1', 'joint1'], [1.0, 1.0]),
    (['joint1'], []),
    (['joint1', 'joint2'], [1.0]),
])
def test_malformed_messages_are_refused_whole(gate, names, efforts):
    """Prove a message without one effort per distinct name is refused and changes nothing."""
    assert gate.offer(names, efforts, step=0, current_step=0) == ['malformed']
    assert gate.counts()['malformed'] == 1 and gate.held == {}
    assert gate.efforts(0) == [SAFE_TORQUE, SAFE_TORQUE]


@pytest.mark.parametrize('names, efforts, reason', [
    (['joint9'], [1.0], 'unknown_joint'),
    (['joint1'], [math.nan], 'non_finite'),
    (['joint1'], [math.inf], 'non_finite'),
    (['joint2'], [-math.inf], 'non_finite'),
])
def test_bad_entries_are_rejected_counted_and_never_applied(gate, names, efforts, reason):
    """Prove each kind of bad entry is refused with its reason and changes nothing."""
    assert gate.offer(names, efforts, step=0, current_step=0) == [reason]
    assert gate.counts()[reason] == 1 and gate.held == {}
    assert gate.efforts(0) == [SAFE_TORQUE, SAFE_TORQUE]


def test_one_message_may_command_every_joint(gate):
    """Prove a multi-joint command completes a step, in the message's name order."""
    assert gate.offer(['joint2', 'joint1'], [0.5, -1.5], step=3, current_step=3) == []
    assert gate.ready(3) and gate.efforts(3) == [-1.5, 0.5]
    assert gate.live == set(JOINTS)


def test_valid_entries_of_a_partly_bad_message_are_taken(gate):
    """Prove one bad entry does not discard the valid one beside it."""
    assert gate.offer(['joint1', 'joint2'], [1.0, math.nan], step=0,
                      current_step=0) == ['non_finite']
    assert gate.efforts(0) == [1.0, SAFE_TORQUE] and gate.waiting(0) == []
    assert gate.live == {'joint1'}


def test_steps_other_than_the_current_one_are_refused_in_a_stepped_gate(gate):
    """Prove an older step is late, a step not yet published is wrong, a repeat duplicate."""
    assert gate.offer(['joint1'], [1.0], step=6, current_step=5) == ['wrong_step']
    assert gate.offer(['joint1'], [1.0], step=4, current_step=5) == ['late']
    assert gate.offer(['joint1'], [1.0], step=5, current_step=5) == []
    assert gate.offer(['joint1'], [2.0], step=5, current_step=5) == ['duplicate']
    assert gate.efforts(5) == [1.0, SAFE_TORQUE]  # the first answer stays
    assert gate.faults() == {'malformed': 0, 'unknown_joint': 0, 'non_finite': 0,
                             'wrong_step': 1, 'saturated': 0}


def test_lockstep_waits_for_every_joint_a_paced_gate_for_the_live_ones():
    """Prove readiness: all joints given as live, else only those that answered."""
    lockstep = CommandGate(JOINTS, [5.0, 2.0], 0.5, live=JOINTS)
    paced = CommandGate(JOINTS, [5.0, 2.0], 0.5)
    for gate in (lockstep, paced):
        gate.offer(['joint1'], [1.0], step=0, current_step=0)
    assert not lockstep.ready(0) and lockstep.waiting(0) == ['joint2']
    assert paced.ready(0) and paced.efforts(0) == [1.0, SAFE_TORQUE]
    assert not paced.ready(1) and paced.waiting(1) == ['joint1']
    paced.drop(['joint1'])
    assert paced.ready(1) and paced.efforts(1) == [SAFE_TORQUE, SAFE_TORQUE]


def test_efforts_beyond_the_limit_are_saturated(gate):
    """Prove finite efforts are clipped to ±limit per joint and the clip is counted."""
    gate.offer(['joint1'], [12.0], step=0, current_step=0)
    gate.offer(['joint2'], [-3.0], step=0, current_step=0)
    assert gate.ready(0) and gate.efforts(0) == [5.0, -2.0]
    assert gate.counts()['saturated'] == 2
    gate.offer(['joint1'], [4.9], step=1, current_step=1)
    assert gate.counts()['saturated'] == 2


def test_free_running_applies_the_newest_command_and_measures_its_age():
    """Prove a free-running gate holds the newest answer of any past step, and its age."""
    gate = CommandGate(JOINTS, [5.0, 2.0], 0.5, stepped=False)
    assert gate.ages(0) == [-1, -1]
    assert gate.offer(['joint1', 'joint2'], [1.0, 0.5], step=3, current_step=7) == []
    assert gate.offer(['joint1'], [9.0], step=2, current_step=7) == ['late']
    assert gate.offer(['joint1'], [1.5], step=6, current_step=7) == []
    assert gate.latest(now=0.0) == [1.5, 0.5] and gate.ages(7) == [1, 4]
    assert gate.live == set()


def test_watchdog_applies_the_safe_torque_to_a_silent_joint():
    """Prove the newest effort is held until the timeout, then the safe torque is applied."""
    gate = CommandGate(JOINTS, [5.0, 2.0], 0.5, stepped=False)
    gate.offer(['joint1'], [1.5], step=0, current_step=0, now=10.0)
    gate.offer(['joint2'], [0.5], step=0, current_step=0, now=10.0)
    assert gate.latest(now=10.4) == [1.5, 0.5] and gate.silent(10.4) == []
    gate.offer(['joint1'], [1.0], step=1, current_step=1, now=10.4)
    assert gate.silent(10.6) == ['joint2']
    assert gate.latest(now=10.6) == [1.0, SAFE_TORQUE]
    gate.offer(['joint2'], [0.25], step=2, current_step=2, now=10.7)
    assert gate.latest(now=10.7) == [1.0, 0.25]


def test_silence_counts_from_a_given_start(gate):
    """Prove a joint that never commanded is silent only once the timeout since start passed."""
    assert gate.silent(now=1.2, since=1.0) == []
    assert gate.silent(now=1.6, since=1.0) == JOINTS
