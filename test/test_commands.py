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

"""The plant's command gate: rejection reasons, saturation, the watchdog (no DDS)."""

import math

from planar2dof_sim.commands import CommandGate, SAFE_TORQUE
import pytest

JOINTS = ['joint1', 'joint2']


@pytest.fixture
def gate():
    """Return a gate with limits 5 and 2 N·m and a 0.5 s watchdog."""
    return CommandGate(JOINTS, [5.0, 2.0], 0.5)


@pytest.mark.parametrize('names, efforts, reason', [
    ([], [], 'malformed'),
    (['joint1', 'joint2'], [1.0, 1.0], 'malformed'),
    (['joint1'], [], 'malformed'),
    (['joint9'], [1.0], 'unknown_joint'),
    (['joint1'], [math.nan], 'non_finite'),
    (['joint1'], [math.inf], 'non_finite'),
    (['joint2'], [-math.inf], 'non_finite'),
])
def test_bad_commands_are_rejected_counted_and_never_applied(gate, names, efforts, reason):
    """Prove each kind of bad command is refused with its reason and changes nothing."""
    assert gate.offer(names, efforts) == reason
    assert gate.counts()[reason] == 1 and gate.pending == {}
    assert gate.hold(now=0.0) == [SAFE_TORQUE, SAFE_TORQUE]


def test_wrong_step_is_rejected_in_lockstep(gate):
    """Prove a command stamped for another step than the current one is refused."""
    assert gate.offer(['joint1'], [1.0], step=4, current_step=5) == 'wrong_step'
    assert gate.offer(['joint1'], [1.0], step=5, current_step=5) is None
    assert gate.pending == {'joint1': 1.0}


def test_efforts_beyond_the_limit_are_saturated(gate):
    """Prove finite efforts are clipped to ±limit per joint and the clip is counted."""
    gate.offer(['joint1'], [12.0])
    gate.offer(['joint2'], [-3.0])
    assert gate.complete() and gate.take() == [5.0, -2.0]
    assert gate.counts()['saturated'] == 2 and gate.pending == {}
    gate.offer(['joint1'], [4.9])
    assert gate.counts()['saturated'] == 2


def test_watchdog_applies_the_safe_torque_to_a_silent_joint(gate):
    """Prove the latest effort is held until the timeout, then the safe torque is applied."""
    gate.offer(['joint1'], [1.5], now=10.0)
    gate.offer(['joint2'], [0.5], now=10.0)
    assert gate.hold(now=10.4) == [1.5, 0.5] and gate.silent(10.4) == []
    gate.offer(['joint1'], [1.0], now=10.4)
    assert gate.silent(10.6) == ['joint2']
    assert gate.hold(now=10.6) == [1.0, SAFE_TORQUE]
    gate.offer(['joint2'], [0.25], now=10.7)
    assert gate.hold(now=10.7) == [1.0, 0.25]


def test_silence_counts_from_a_given_start(gate):
    """Prove a joint that never commanded is silent only once the timeout since start passed."""
    assert gate.silent(now=1.2, since=1.0) == []
    assert gate.silent(now=1.6, since=1.0) == JOINTS
