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
Joint-space cubic via-point trajectories (no ROS).

Every joint follows piecewise cubic polynomials written, as in the paper, in
the single global time t in [0, T]:

    q_k(t) = c0 + c1 t + c2 t^2 + c3 t^3    for t in [t_k, t_(k+1)].

With M via points there are M + 1 segments and 4(M + 1) unknown coefficients
per joint, fixed by one linear system with one row per condition:

* each segment passes through the two knots that bound it,
* zero velocity at t = 0 and at t = T,
* equal velocity and acceleration of adjacent segments at every via point.

For M = 1 these are the paper's eight conditions. The paper prints the
velocity row as q1'(t_v) + q2'(t_v) = 0, which makes its matrix singular; the
continuity condition is q1'(t_v) - q2'(t_v) = 0, and that is what is used here.

These conditions define the cubic spline with clamped (zero-velocity) ends,
so the result can be checked against any clamped cubic spline implementation.
"""

import bisect
import math

import numpy as np

from .kinematics import planar_inverse_kinematics, TrajectoryError, UnreachablePointError
from .params import ParamSpec

#: Duration of a plan: finite, > 0 [s].
_DURATION = ParamSpec('duration', None, 's', 'time at which the plan reaches its end',
                      minimum=0.0, minimum_inclusive=False)


def _position_row(t):
    """Return the weights of c0..c3 in q(t) at global time t [s]."""
    return np.array([1.0, t, t * t, t * t * t])


def _velocity_row(t):
    """Return the weights of c0..c3 in q'(t) at global time t [s]."""
    return np.array([0.0, 1.0, 2.0 * t, 3.0 * t * t])


def _acceleration_row(t):
    """Return the weights of c0..c3 in q''(t) at global time t [s]."""
    return np.array([0.0, 0.0, 2.0, 6.0 * t])


def _solve_coefficients(knot_times, knot_positions):
    """
    Build and solve the linear system of the trajectory conditions.

    The matrix depends on the knot times only, so all joints are solved at once
    with one right-hand-side column per joint.

    :param knot_times: strictly increasing knot times, shape (n_knots,) [s]
    :param knot_positions: joint angles at the knots, shape (n_knots, n_joints) [rad]
    :return: coefficients c0..c3 in global time, shape (n_joints, n_segments, 4)
    """
    n_segments = len(knot_times) - 1
    n_joints = knot_positions.shape[1]
    at_rest = np.zeros(n_joints)
    rows = []
    values = []

    def condition(value, *terms):
        """Append the row: sum of weights . coefficients of each (segment, weights) = value."""
        row = np.zeros(4 * n_segments)
        for segment, weights in terms:
            row[4 * segment:4 * segment + 4] += weights
        rows.append(row)
        values.append(value)

    # For one via point these are the paper's rows: q1'(0) = 0; q1(0) = theta0,
    # q1(t_v) = theta_v, q2(t_v) = theta_v, q2(T) = theta_f; q1'(t_v) - q2'(t_v) = 0,
    # q1''(t_v) - q2''(t_v) = 0; q2'(T) = 0.
    start, end = knot_times[0], knot_times[-1]
    condition(at_rest, (0, _velocity_row(start)))
    for k in range(n_segments):
        condition(knot_positions[k], (k, _position_row(knot_times[k])))
        condition(knot_positions[k + 1], (k, _position_row(knot_times[k + 1])))
    for k in range(1, n_segments):
        t_via = knot_times[k]
        condition(at_rest, (k - 1, _velocity_row(t_via)), (k, -_velocity_row(t_via)))
        condition(at_rest, (k - 1, _acceleration_row(t_via)), (k, -_acceleration_row(t_via)))
    condition(at_rest, (n_segments - 1, _velocity_row(end)))

    solution = np.linalg.solve(np.array(rows), np.array(values))
    return solution.T.reshape(n_joints, n_segments, 4)


def _finite_array(name, value, unit):
    """
    Return value as a new float array, or raise TrajectoryError naming the field.

    The copy keeps later changes to the caller's array out of the trajectory.

    :param name: field name used in the error message
    :param value: array-like to convert
    :param unit: unit of the entries, e.g. 'rad'
    :return: float array of finite entries [unit]
    """
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise TrajectoryError(
            f'{name} must be an array of finite numbers [{unit}]; got {value!r}') from None
    if not np.all(np.isfinite(array)):
        raise TrajectoryError(
            f'{name} must contain only finite numbers [{unit}]; got {array.tolist()}')
    return array


def _joint_vector(name, value, n_joints=None):
    """
    Return one joint angle per joint as a float array of shape (n_joints,).

    :param name: field name used in the error message
    :param value: array-like of joint angles [rad]
    :param n_joints: required number of joints, or None to accept any number >= 1
    :return: joint angles, shape (n_joints,) [rad]
    """
    vector = _finite_array(name, value, 'rad')
    if n_joints is None:
        if vector.ndim != 1 or vector.size == 0:
            raise TrajectoryError(
                f'{name} must have shape (n_joints,) with n_joints >= 1, one angle per '
                f'joint [rad]; got shape {vector.shape}')
    elif vector.shape != (n_joints,):
        raise TrajectoryError(
            f'{name} must have shape ({n_joints},), one angle per joint [rad]; '
            f'got shape {vector.shape}')
    return vector


def _read_only(array):
    """Return array after making it read-only, so cached evaluation data stays valid."""
    array.setflags(write=False)
    return array


class JointTrajectory:
    """
    Joint-space trajectory of piecewise cubics through knots, at rest at both ends.

    Positions, velocities and accelerations are continuous over [0, T]; the
    velocity is zero at t = 0 and t = T.
    """

    def __init__(self, knot_times, knot_positions):
        """
        Validate the knots and solve for the polynomial coefficients.

        :param knot_times: strictly increasing times, starting at 0 and ending at
            the duration T, shape (n_knots,) with n_knots >= 2 [s]
        :param knot_positions: joint angles at the knots, shape (n_knots, n_joints) [rad]
        :raises TrajectoryError: if the knots are not of the accepted shape or range
        """
        times = _finite_array('knot_times', knot_times, 's')
        if times.ndim != 1 or times.size < 2:
            raise TrajectoryError(
                'knot_times must have shape (n_knots,) with n_knots >= 2 [s]; '
                f'got shape {times.shape}')
        if times[0] != 0.0:
            raise TrajectoryError(
                f'knot_times must start at 0 s; got knot_times[0] = {float(times[0])!r} s')
        if not np.all(np.diff(times) > 0.0):
            raise TrajectoryError(
                f'knot_times must be strictly increasing; got {times.tolist()}')
        positions = _finite_array('knot_positions', knot_positions, 'rad')
        if positions.ndim != 2 or positions.shape[0] != times.size or positions.shape[1] == 0:
            raise TrajectoryError(
                f'knot_positions must have shape (n_knots, n_joints) = ({times.size}, '
                f'n_joints) with n_joints >= 1, one row per knot [rad]; '
                f'got shape {positions.shape}')

        self._knot_times = _read_only(times)
        self._knot_positions = _read_only(positions)
        self._coefficients = _read_only(_solve_coefficients(times, positions))

        # sample() runs at the simulation rate, so everything it needs is
        # precomputed here: plain-float knots for bisect, and per segment the
        # contiguous Horner coefficients of q, q' and q''.
        self._knot_list = times.tolist()
        self._last_segment = times.size - 2
        self._horner = []
        for segment in range(times.size - 1):
            c0, c1, c2, c3 = (self._coefficients[:, segment, i].copy() for i in range(4))
            self._horner.append((c0, c1, c2, c3, 2.0 * c2, 3.0 * c3, 6.0 * c3))

    @property
    def duration(self):
        """Total duration T [s]."""
        return self._knot_list[-1]

    @property
    def n_joints(self):
        """Count of joints."""
        return self._knot_positions.shape[1]

    @property
    def knot_times(self):
        """Knot times, read-only, shape (n_knots,) [s]."""
        return self._knot_times

    @property
    def knot_positions(self):
        """Joint angles at the knots, read-only, shape (n_knots, n_joints) [rad]."""
        return self._knot_positions

    @property
    def coefficients(self):
        """
        Polynomial coefficients in global time, read-only, shape (n_joints, n_segments, 4).

        coefficients[j, k] = (c0, c1, c2, c3) gives joint j on segment k as
        q(t) = c0 + c1 t + c2 t^2 + c3 t^3 [rad] with t the global time [s].
        """
        return self._coefficients

    def sample(self, t):
        """
        Evaluate the trajectory at one time.

        Before t = 0 the start is held, after t = T the final value is held,
        both at rest.

        :param t: time [s]
        :return: joint angles q [rad], velocities qd [rad/s] and accelerations
            qdd [rad/s^2], each of shape (n_joints,)
        :raises TrajectoryError: if t is not a finite number
        """
        if not math.isfinite(t):
            raise TrajectoryError(f't = {t!r} s is out of range: must be a finite number')
        if t < 0.0:
            return (self._knot_positions[0].copy(), np.zeros(self.n_joints),
                    np.zeros(self.n_joints))
        if t > self._knot_list[-1]:
            return (self._knot_positions[-1].copy(), np.zeros(self.n_joints),
                    np.zeros(self.n_joints))
        segment = min(bisect.bisect_right(self._knot_list, t) - 1, self._last_segment)
        c0, c1, c2, c3, c2_x2, c3_x3, c3_x6 = self._horner[segment]
        q = ((c3 * t + c2) * t + c1) * t + c0
        qd = (c3_x3 * t + c2_x2) * t + c1
        qdd = c3_x6 * t + c2_x2
        return q, qd, qdd

    def sample_many(self, times):
        """
        Evaluate the trajectory at many times at once, bit for bit as :meth:`sample` does.

        :param times: times, shape (m,) [s]
        :return: joint angles q [rad], velocities qd [rad/s] and accelerations
            qdd [rad/s^2], each of shape (m, n_joints)
        :raises TrajectoryError: if a time is not a finite number, naming the first
        """
        times = np.asarray(times, dtype=float)
        if times.ndim != 1:
            raise TrajectoryError(f'times must have shape (m,) [s]; got shape {times.shape}')
        if not np.all(np.isfinite(times)):
            first = int(np.argmin(np.isfinite(times)))
            raise TrajectoryError(f'times[{first}] = {float(times[first])!r} s is out of '
                                  'range: must be a finite number')
        segments = np.minimum(np.searchsorted(self._knot_times, times, side='right') - 1,
                              self._last_segment)
        # Times before 0 pick segment −1 here; they are replaced by the held start below.
        c0, c1, c2, c3, c2_x2, c3_x3, c3_x6 = np.moveaxis(
            np.array(self._horner)[segments], 1, 0)
        t = times[:, np.newaxis]
        q = ((c3 * t + c2) * t + c1) * t + c0
        qd = (c3_x3 * t + c2_x2) * t + c1
        qdd = c3_x6 * t + c2_x2
        for held, knot in ((times < 0.0, 0), (times > self._knot_list[-1], -1)):
            q[held] = self._knot_positions[knot]
            qd[held] = 0.0
            qdd[held] = 0.0
        return q, qd, qdd

    @classmethod
    def from_via_points(cls, q_start, q_vias, q_final, duration, via_times=None):
        """
        Create a trajectory from start, via and final joint angles.

        :param q_start: joint angles at t = 0, shape (n_joints,) [rad]
        :param q_vias: joint angles at the M >= 1 via points, shape (M, n_joints),
            or shape (n_joints,) for a single via point [rad]
        :param q_final: joint angles at t = duration, shape (n_joints,) [rad]
        :param duration: total duration T > 0 [s]
        :param via_times: strictly increasing via times inside (0, T), shape (M,) [s];
            None spaces the via points evenly over (0, T)
        :return: the trajectory
        :raises TrajectoryError: if an argument is not of the accepted shape or range
        """
        duration = _DURATION.check(duration, TrajectoryError)
        q_start = _joint_vector('q_start', q_start)
        n_joints = q_start.size
        vias = _finite_array('q_vias', q_vias, 'rad')
        if vias.shape == (n_joints,):
            vias = vias[np.newaxis, :]
        if vias.ndim != 2 or vias.shape[0] == 0 or vias.shape[1] != n_joints:
            raise TrajectoryError(
                f'q_vias must have shape (M, {n_joints}) with M >= 1 via points, or '
                f'({n_joints},) for a single via point [rad]; got shape {vias.shape}')
        q_final = _joint_vector('q_final', q_final, n_joints)
        n_vias = vias.shape[0]

        if via_times is None:
            times = np.linspace(0.0, duration, n_vias + 2)[1:-1]
        else:
            times = _finite_array('via_times', via_times, 's')
            if times.shape != (n_vias,):
                raise TrajectoryError(
                    f'via_times must have shape ({n_vias},), one time per via point [s]; '
                    f'got shape {times.shape}')
            if not (times[0] > 0.0 and times[-1] < duration and np.all(np.diff(times) > 0.0)):
                raise TrajectoryError(
                    f'via_times must be strictly increasing inside (0, duration={duration!r} '
                    f's); got {times.tolist()}')

        knot_times = np.concatenate(([0.0], times, [duration]))
        knot_positions = np.vstack((q_start, vias, q_final))
        return cls(knot_times, knot_positions)

    @classmethod
    def from_cartesian_vias(cls, q_start, via_points_xy, q_final, duration, link_lengths,
                            elbow='positive', via_times=None):
        """
        Create a two-joint trajectory whose via points are end-effector positions.

        Each via point is converted to joint angles by planar_inverse_kinematics
        and the trajectory is then planned in joint space.

        :param q_start: joint angles at t = 0, shape (2,) [rad]
        :param via_points_xy: end-effector via points (x, y) in the base plane,
            shape (M, 2) with M >= 1, or shape (2,) for a single via point [m]
        :param q_final: joint angles at t = duration, shape (2,) [rad]
        :param duration: total duration T > 0 [s]
        :param link_lengths: link lengths (l1, l2), each > 0 [m]
        :param elbow: 'positive' (q2 >= 0) or 'negative' (q2 <= 0) at every via point
        :param via_times: strictly increasing via times inside (0, T), shape (M,) [s];
            None spaces the via points evenly over (0, T)
        :return: the trajectory
        :raises UnreachablePointError: if a via point is outside the workspace
        :raises TrajectoryError: if an argument is not of the accepted shape or range
        """
        q_start = _joint_vector('q_start', q_start, 2)
        points = _finite_array('via_points_xy', via_points_xy, 'm')
        if points.shape == (2,):
            points = points[np.newaxis, :]
        if points.ndim != 2 or points.shape[0] == 0 or points.shape[1] != 2:
            raise TrajectoryError(
                'via_points_xy must have shape (M, 2) with M >= 1 via points, or (2,) for a '
                f'single via point [m]; got shape {points.shape}')
        lengths = _finite_array('link_lengths', link_lengths, 'm')
        if lengths.shape != (2,) or not np.all(lengths > 0.0):
            raise TrajectoryError(
                'link_lengths must be two finite lengths (l1, l2), each > 0 [m]; '
                f'got {lengths.tolist()}')

        q_vias = []
        for index, (x, y) in enumerate(points):
            try:
                q_vias.append(planar_inverse_kinematics(x, y, lengths[0], lengths[1], elbow))
            except UnreachablePointError as error:
                raise UnreachablePointError(f'via_points_xy[{index}]: {error}') from error
        return cls.from_via_points(q_start, q_vias, q_final, duration, via_times)

    @classmethod
    def paper_case(cls):
        """
        Create the paper's default trajectory: T = 10 s, one via point at T/2.

        Joint 1 moves pi/6 -> 0.2606 pi -> 5 pi/6, joint 2 moves
        pi/6 -> 0.5384 pi -> -pi/6 [rad].

        :return: the trajectory
        """
        return cls.from_via_points(
            q_start=[math.pi / 6.0, math.pi / 6.0],
            q_vias=[0.2606 * math.pi, 0.5384 * math.pi],
            q_final=[5.0 * math.pi / 6.0, -math.pi / 6.0],
            duration=10.0)
