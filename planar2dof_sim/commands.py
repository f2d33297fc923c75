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

A command message names any subset of the plant's joints, each once, with one effort per
name [N·m] (a JointState with ``name`` and ``effort``; a PID sends its own joint, a
multi-joint controller sends every joint in one message). Its stamp is the stamp of the
state it answers, so every entry of a message is for one control step. The message is
``malformed`` (nothing of it is taken) when it names no joint, names one twice, or has
not one effort per name. Each entry is then checked on its own: an ``unknown_joint``, a
``non_finite`` effort (NaN, ±∞), a step not yet published (``wrong_step``), a step older
than the one the joint's effort is taken for (``late``), or a second effort for a joint
and step already held (``duplicate``, the first one is kept: a re-sent state gets the
same answer again) is refused and counted; the valid entries of the same message are
taken. A finite effort beyond the joint's limit is saturated; the saturated value is what
the plant applies and publishes as /joint_states effort.

Which step an effort is taken for depends on how the plant steps (see plant_node):
stepped plants (lockstep, paced realtime) take the effort stamped for the current step
(:meth:`CommandGate.efforts`); a free-running plant applies the newest effort of each
joint whatever step it answered (:meth:`CommandGate.latest`), and the difference is the
command's age.

Live joints are the ones whose controller a stepped plant waits for. Every entry it
accepts (one for the current step) makes its joint live; :meth:`CommandGate.drop` removes
the silent ones.
Watchdog (like ros2_control's ``cmd_timeout``): a joint whose last accepted command is
older than ``timeout`` [s of wall time] is silent.
"""

import math

#: Torque applied to a joint without a controller (none yet, or silent): motor off [N·m].
SAFE_TORQUE = 0.0
REASONS = ('malformed', 'unknown_joint', 'non_finite', 'wrong_step', 'late', 'duplicate')
#: Reasons that say a publisher is wrong; ``late`` and ``duplicate`` are what a re-sent
#: or delayed step brings in normal operation.
FAULTS = ('malformed', 'unknown_joint', 'non_finite', 'wrong_step')


class CommandGate:
    """
    The plant's input stage for effort commands.

    :param joint_names: joints in chain order
    :param effort_limits: symmetric limit of each joint [N·m]
    :param timeout: watchdog timeout [s]
    :param stepped: the plant takes the effort stamped for its current step (lockstep,
        paced realtime); False: the newest effort of each joint, whatever its step
    :param live: joints waited for from the start (lockstep: every joint)
    """

    def __init__(self, joint_names, effort_limits, timeout, stepped=True, live=()):
        self.joint_names = list(joint_names)
        self.limits = dict(zip(self.joint_names, effort_limits))
        self.timeout = timeout
        self.rejected = dict.fromkeys(REASONS, 0)
        self.saturated = 0
        self.held = {}  # joint: (control step, effort [N·m]), the newest accepted entry
        self.received_at = {}  # joint: wall time of its newest accepted entry [s]
        self.stepped = stepped
        self.live = set(live)

    def offer(self, names, efforts, step, current_step, now=0.0):
        """
        Take the valid entries of one command message; return the reasons of the refused.

        :param names: joint names of the message
        :param efforts: efforts of the message, one per name [N·m]
        :param step: control step the message is stamped for
        :param current_step: the newest step the plant published (-1: none yet)
        :param now: wall time of arrival [s]
        :return: one reason per refused entry (a malformed message: one), empty if none
        """
        if not names or len(efforts) != len(names) or len(set(names)) != len(names):
            return self._refuse(['malformed'])
        reasons = []
        for name, effort in zip(names, efforts):
            reason = self._check(name, effort, step, current_step)
            if reason is not None:
                reasons.append(reason)
                continue
            limit = self.limits[name]
            applied = min(max(effort, -limit), limit)
            self.saturated += applied != effort
            self.held[name] = (step, applied)
            self.received_at[name] = now
            if self.stepped:
                self.live.add(name)
        return self._refuse(reasons)

    def _check(self, name, effort, step, current_step):
        if name not in self.limits:
            return 'unknown_joint'
        if not math.isfinite(effort):
            return 'non_finite'
        if step > current_step:
            return 'wrong_step'
        held_step = self.held.get(name, (-1, None))[0]
        if step == held_step:
            return 'duplicate'
        if step < held_step or (self.stepped and step < current_step):
            return 'late'
        return None

    def _refuse(self, reasons):
        for reason in reasons:
            self.rejected[reason] += 1
        return reasons

    def ready(self, step):
        """Return whether every live joint holds its effort for ``step`` (a stepped plant)."""
        return all(self.held.get(name, (None,))[0] == step for name in self.live)

    def waiting(self, step):
        """Return the live joints whose effort for ``step`` has not come."""
        return [name for name in self.joint_names
                if name in self.live and self.held.get(name, (None,))[0] != step]

    def efforts(self, step):
        """
        Return each joint's effort stamped for ``step`` [N·m], in joint order.

        A joint without one (no controller, or a silent one that was dropped) gets
        :data:`SAFE_TORQUE`.
        """
        return [effort if held_step == step else SAFE_TORQUE
                for held_step, effort in (self.held.get(name, (None, SAFE_TORQUE))
                                          for name in self.joint_names)]

    def latest(self, now):
        """Return the newest effort of each joint, SAFE_TORQUE for a silent one [N·m]."""
        silent = set(self.silent(now))
        return [SAFE_TORQUE if name in silent or name not in self.held
                else self.held[name][1] for name in self.joint_names]

    def ages(self, step):
        """
        Return how old each joint's newest effort is at ``step`` [control steps].

        The age is ``step`` minus the step of the state the command answered: 0 when it
        answers the state it is applied after. A joint without any command gets -1.
        """
        return [step - self.held[name][0] if name in self.held else -1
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

    def drop(self, names):
        """Stop waiting for these joints (their controller fell silent): SAFE_TORQUE."""
        self.live.difference_update(names)

    def counts(self):
        """Return the rejection counts by reason and the saturation count."""
        return dict(self.rejected, saturated=self.saturated)

    def faults(self):
        """Return the counts of the reasons that say a publisher is wrong, and saturation."""
        return dict({reason: self.rejected[reason] for reason in FAULTS},
                    saturated=self.saturated)
