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
The lockstep protocol, apart from ROS: steps from stamps, setpoint windows, step replies.

A message's stamp is the sim time of the control step it belongs to; the nodes work from
stamps alone (never from a ROS clock), so the rules that turn a stamp into a step, read a
/setpoint window and answer each step once (re-sending a repeat) live here, used by the
nodes, the bag reader, the summary and the tests alike. Messages are taken by their fields
(``header.stamp``, ``points``, ``sec``/``nanosec``), so this module imports no ROS package.
"""

import math


def split_nanoseconds(nanoseconds):
    """Return (sec, nanosec) of a non-negative time in ns, as Time and Duration hold it."""
    return nanoseconds // 1_000_000_000, nanoseconds % 1_000_000_000


def stamp_nanoseconds(stamp):
    """Return a Time or Duration message as integer nanoseconds."""
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def time_step(nanoseconds, control_period):
    """Return the control step a sim time [ns] belongs to (the nearest one)."""
    return round(nanoseconds / (control_period * 1e9))


def stamp_step(stamp, control_period):
    """Return the control step a stamp belongs to (inverse of ``interface.step_stamp``)."""
    return time_step(stamp_nanoseconds(stamp), control_period)


def point_nanoseconds(message):
    """
    Return the sim time of each point of a /setpoint window [ns].

    A point's time is its message's header.stamp plus its own time_from_start.
    """
    start = stamp_nanoseconds(message.header.stamp)
    return [start + stamp_nanoseconds(point.time_from_start) for point in message.points]


class StepReply:
    """
    The answering side of lockstep: one new message per control step, repeats re-sent.

    The plant sends a step again when an answer is late, so a step seen again gets the
    same messages again and never recomputes them (a PID would integrate twice). With a
    ``lookahead`` of L, the answer to step k also carries the messages of steps k+1 … k+L
    (made once each): a planner whose setpoints depend on time alone sends them before the
    states they go with, which takes it off the loop's critical path. With a ``window`` of
    W, one message covers the W steps w·W … w·W + W − 1 (the planner's setpoint windows):
    it is made and sent once, when the first step it covers is due. Nothing is sent until
    ``ready()`` has been true once (start-up: the publisher's subscribers have matched; the
    plant's re-send brings the step back then); after that a subscriber that dies does not
    silence the answers the others still need.

    :param publisher: rclpy publisher of the answers
    :param ready: callable() -> bool, whether the subscribers to wait for are there (a
        :class:`planar2dof_sim.subscriber_gate.SubscriberGate`'s ``ready``)
    :param lookahead: steps answered ahead of the one asked for [steps]
    :param window: steps covered by one message [steps]
    """

    def __init__(self, publisher, ready, lookahead=0, window=1):
        self.publisher = publisher
        self.ready = ready
        self.lookahead = lookahead
        self.window = window
        self.last_step = -1
        self.sent_through = -1  # last window sent
        self.published = 0
        self._messages = {}  # window: message, for the windows a repeat may ask again

    def answer(self, step, make_message):
        """
        Publish the messages covering ``step`` … ``step + lookahead``, made the first time.

        Messages already sent are not sent again unless ``step`` is a repeat (not newer than
        the last step answered), which re-sends every one it covers.

        :param make_message: callable(first step) returning the message of the window that
            starts at that step
        :return: whether a message was published
        """
        if not self.published and not self.ready():
            return False
        first, last = step // self.window, (step + self.lookahead) // self.window
        if step <= self.last_step:  # a repeat: everything it asks for again, if still held
            due = [w for w in range(first, last + 1) if w in self._messages]
        else:
            due = list(range(max(first, self.sent_through + 1), last + 1))
            for w in due:
                self._messages[w] = make_message(w * self.window)
            for stale in [w for w in self._messages if w < first]:
                del self._messages[stale]
            self.sent_through = max(self.sent_through, last)
            self.last_step = step
        for w in due:
            self.publisher.publish(self._messages[w])
            self.published += 1
        return True


def window_setpoints(message, joint, control_period):
    """
    Return one joint's setpoints in a /setpoint window, one entry per point.

    :param message: trajectory_msgs/JointTrajectory, points at header.stamp + time_from_start
    :param joint: joint name, e.g. ``joint1``
    :param control_period: step length [s]
    :return: [(control step, (q_des [rad], qd_des [rad/s]) or None where unusable)]; a
        message without points, or without this joint, is one unusable point at its stamp
    """
    if not message.points or joint not in message.joint_names:
        return [(stamp_step(message.header.stamp, control_period), None)]
    i = list(message.joint_names).index(joint)
    steps = [time_step(t, control_period) for t in point_nanoseconds(message)]
    return [(step, _joint_setpoint(point, i)) for step, point in zip(steps, message.points)]


def _joint_setpoint(point, i):
    """Return (q_des, qd_des) of joint ``i`` of a point, or None if missing or not finite."""
    if len(point.positions) <= i or len(point.velocities) <= i:
        return None
    setpoint = (point.positions[i], point.velocities[i])
    return setpoint if all(math.isfinite(v) for v in setpoint) else None
