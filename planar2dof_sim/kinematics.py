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
Kinematics of the planar arm for everyone: forward and inverse, angles ↔ points (no ROS).

The planner (Cartesian via points), the report (arm drawings, end-effector paths) and the
tests use these functions, so that one formula draws the arm wherever it is drawn. Angles
are the joint angles of the model: θ1 of link 1 from the base x axis, θ2 of link 2 relative
to link 1, both about z.
"""

import math

import numpy as np

from .params import ParamSpec

ELBOW_CHOICES = ('positive', 'negative')

# Round-off alone can push cos(q2) slightly past +-1 for points on the
# workspace boundary; anything beyond this is a genuinely unreachable point.
_COS_ROUND_OFF = 1e-12


class TrajectoryError(ValueError):
    """Invalid input to a trajectory or kinematics function."""


class UnreachablePointError(TrajectoryError):
    """End-effector point outside the annulus the two-link arm can reach."""


_X = ParamSpec('x', None, 'm', 'end-effector x coordinate')
_Y = ParamSpec('y', None, 'm', 'end-effector y coordinate')
_L1 = ParamSpec('l1', None, 'm', 'length of link 1', minimum=0.0, minimum_inclusive=False)
_L2 = ParamSpec('l2', None, 'm', 'length of link 2', minimum=0.0, minimum_inclusive=False)


def planar_forward_kinematics(q1, q2, l1, l2):
    """
    Compute the end-effector (tip of link 2) position of the planar two-link arm.

    Works element-wise on scalars or numpy arrays of joint angles.

    :param q1: angle of link 1 from the base x axis [rad]
    :param q2: angle of link 2 relative to link 1 [rad]
    :param l1: length of link 1 [m]
    :param l2: length of link 2 [m]
    :return: end-effector position (x, y) in the base plane [m]
    """
    x = l1 * np.cos(q1) + l2 * np.cos(q1 + q2)
    y = l1 * np.sin(q1) + l2 * np.sin(q1 + q2)
    return x, y


def planar_inverse_kinematics(x, y, l1, l2, elbow='positive'):
    """
    Compute the joint angles that put the end effector of the two-link arm at (x, y).

    A point is reachable if its distance from the base lies in
    [|l1 - l2|, l1 + l2]. At the base itself (reachable only when l1 = l2)
    q1 is arbitrary and 0 is returned.

    :param x: end-effector x coordinate in the base plane [m]
    :param y: end-effector y coordinate in the base plane [m]
    :param l1: length of link 1, > 0 [m]
    :param l2: length of link 2, > 0 [m]
    :param elbow: 'positive' for the solution with q2 >= 0, 'negative' for q2 <= 0
    :return: joint angles (q1, q2), each in [-pi, pi] [rad]
    :raises UnreachablePointError: if (x, y) is outside the reachable range
    :raises TrajectoryError: if an argument is not of the accepted type or range
    """
    if elbow not in ELBOW_CHOICES:
        raise TrajectoryError(
            f"elbow = {elbow!r} is not accepted: must be 'positive' (q2 >= 0) or "
            f"'negative' (q2 <= 0)")
    x = _X.check(x, TrajectoryError)
    y = _Y.check(y, TrajectoryError)
    l1 = _L1.check(l1, TrajectoryError)
    l2 = _L2.check(l2, TrajectoryError)

    cos_q2 = (x * x + y * y - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
    if abs(cos_q2) > 1.0 + _COS_ROUND_OFF:
        raise UnreachablePointError(
            f'point (x={x:.6g} m, y={y:.6g} m) is unreachable: its distance '
            f'{math.hypot(x, y):.6g} m from the base is outside the reachable range '
            f'[|l1 - l2|, l1 + l2] = [{abs(l1 - l2):.6g}, {l1 + l2:.6g}] m')
    cos_q2 = min(1.0, max(-1.0, cos_q2))
    sin_q2 = math.sqrt(1.0 - cos_q2 * cos_q2)
    if elbow == 'negative':
        sin_q2 = -sin_q2
    q2 = math.atan2(sin_q2, cos_q2)
    q1 = math.atan2(y, x) - math.atan2(l2 * sin_q2, l1 + l2 * cos_q2)
    return math.remainder(q1, 2.0 * math.pi), q2


def chain_points(q, lengths):
    """
    Return joint 1, joint 2 and tip of the rigid arm for angles ``q`` [rad], shape (n, 3, 2) [m].

    :param q: joint angles, one row per instant [rad]
    :param lengths: link lengths [m]
    """
    q = np.atleast_2d(q)
    elbow = planar_forward_kinematics(q[:, 0], q[:, 1], lengths[0], 0.0)
    tip = planar_forward_kinematics(q[:, 0], q[:, 1], lengths[0], lengths[1])
    return np.stack([np.zeros((len(q), 2)), np.column_stack(elbow), np.column_stack(tip)], 1)
