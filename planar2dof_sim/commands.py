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
Effort commands on their way into the plant: checked, saturated, counted (no ROS).

A command names one joint and carries one effort [N·m]. It is rejected, never applied,
when it is malformed (not exactly one name and one effort), names an unknown joint, is
NaN or ±∞, or (lockstep) is stamped for another step than the current one. A finite
effort beyond the joint's limit is saturated; the saturated value is what the plant
applies and publishes as /joint_states effort.

Watchdog (like ros2_control's ``cmd_timeout``): a joint whose last accepted command is
older than ``timeout`` [s of wall time] is silent. In realtime mode a silent joint gets
:data:`SAFE_TORQUE`; in lockstep mode the plant keeps waiting and reports the silent joint.
"""

import math

#: Torque applied to a silent joint in realtime mode: motor off [N·m].
SAFE_TORQUE = 0.0
REASONS = ('malformed', 'unknown_joint', 'non_finite', 'wrong_step')


class CommandGate:
    """
    The plant's input stage for effort commands.

    :param joint_names: joints in chain order
    :param effort_limits: symmetric limit of each joint [N·m]
    :param timeout: watchdog timeout [s]
    """

    def __init__(self, joint_names, effort_limits, timeout):
        self.joint_names = list(joint_names)
        self.limits = dict(zip(self.joint_names, effort_limits))
        self.timeout = timeout
        self.rejected = dict.fromkeys(REASONS, 0)
        self.saturated = 0
        self.pending = {}
        self.received_at = {}

    def offer(self, names, efforts, step=None, current_step=None, now=0.0):
        """
        Take one command if it is valid; return the reason it was rejected, or None.

        :param names: joint names of the message
        :param efforts: efforts of the message [N·m]
        :param step: control step the command is stamped for (lockstep)
        :param current_step: the step the plant waits for (None: realtime, any step goes)
        :param now: wall time of arrival [s]
        """
        if len(names) != 1 or len(efforts) != 1:
            reason = 'malformed'
        elif names[0] not in self.limits:
            reason = 'unknown_joint'
        elif not math.isfinite(efforts[0]):
            reason = 'non_finite'
        elif current_step is not None and step != current_step:
            reason = 'wrong_step'
        else:
            limit = self.limits[names[0]]
            effort = min(max(efforts[0], -limit), limit)
            self.saturated += effort != efforts[0]
            self.pending[names[0]] = effort
            self.received_at[names[0]] = now
            return None
        self.rejected[reason] += 1
        return reason

    def complete(self):
        """Return whether every joint has a command (lockstep can step)."""
        return len(self.pending) == len(self.joint_names)

    def take(self):
        """Return the efforts in joint order and forget them (lockstep: one use per step)."""
        efforts = [self.pending[name] for name in self.joint_names]
        self.pending = {}
        return efforts

    def hold(self, now):
        """Return the latest effort of each joint, SAFE_TORQUE for a silent one (realtime)."""
        silent = set(self.silent(now))
        return [SAFE_TORQUE if name in silent else self.pending.get(name, SAFE_TORQUE)
                for name in self.joint_names]

    def silent(self, now, since=None):
        """
        Return the joints without an accepted command for longer than the timeout.

        :param now: wall time [s]
        :param since: wall time a joint without any command is counted from (default: it
            is silent from the start)
        """
        return [name for name in self.joint_names
                if now - self.received_at.get(name, -math.inf if since is None else since)
                > self.timeout]

    def counts(self):
        """Return the rejection counts by reason and the saturation count."""
        return dict(self.rejected, saturated=self.saturated)
