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
Tests for planar2dof_sim.trajectory.

Every expected value comes from something independent of the code under test:
the trajectory conditions written out here, scipy's clamped cubic spline, the
closed-form via velocity, or forward kinematics written out with math.
"""

import math
import re

import numpy as np
from numpy.polynomial import polynomial

from planar2dof_sim.kinematics import planar_forward_kinematics, planar_inverse_kinematics
from planar2dof_sim.trajectory import JointTrajectory, TrajectoryError, UnreachablePointError

import pytest

from scipy.interpolate import CubicSpline

PAPER_DURATION = 10.0
PAPER_VIA_TIME = 5.0
PAPER_START = np.array([math.pi / 6.0, math.pi / 6.0])
PAPER_VIA = np.array([0.2606 * math.pi, 0.5384 * math.pi])
PAPER_FINAL = np.array([5.0 * math.pi / 6.0, -math.pi / 6.0])
PAPER_LINK_LENGTH = 0.1


def segment_derivatives(coefficients, t):
    """Return (q, q', q'') of one global-time cubic c0..c3 at time t [s]."""
    return (polynomial.polyval(t, coefficients),
            polynomial.polyval(t, polynomial.polyder(coefficients, 1)),
            polynomial.polyval(t, polynomial.polyder(coefficients, 2)))


def tip_position(q1, q2, l1, l2):
    """Return the two-link tip (x, y) [m], written out independently of the module."""
    return (l1 * math.cos(q1) + l2 * math.cos(q1 + q2),
            l1 * math.sin(q1) + l2 * math.sin(q1 + q2))


def wrapped(angle):
    """Return angle wrapped to [-pi, pi] [rad]."""
    return math.remainder(angle, 2.0 * math.pi)


def random_case(seed):
    """Return (knot_times, knot_positions) of a random trajectory with uneven via times."""
    rng = np.random.default_rng(seed)
    n_joints = int(rng.integers(1, 5))
    n_vias = int(rng.integers(1, 7))
    duration = rng.uniform(1.0, 20.0)
    # Gaps bounded away from zero keep the knots well separated.
    gaps = rng.uniform(0.2, 1.0, n_vias + 1)
    knot_times = np.concatenate(([0.0], np.cumsum(gaps) / np.sum(gaps) * duration))
    knot_times[-1] = duration
    knot_positions = rng.uniform(-math.pi, math.pi, (n_vias + 2, n_joints))
    return knot_times, knot_positions


@pytest.mark.parametrize('joint', [0, 1])
def test_paper_case_coefficients_satisfy_the_eight_conditions(joint):
    """Prove the paper's eight (corrected) conditions hold for the solved coefficients."""
    segment_1, segment_2 = JointTrajectory.paper_case().coefficients[joint]
    q1_start, qd1_start, _ = segment_derivatives(segment_1, 0.0)
    q1_via, qd1_via, qdd1_via = segment_derivatives(segment_1, PAPER_VIA_TIME)
    q2_via, qd2_via, qdd2_via = segment_derivatives(segment_2, PAPER_VIA_TIME)
    q2_final, qd2_final, _ = segment_derivatives(segment_2, PAPER_DURATION)

    assert q1_start == pytest.approx(PAPER_START[joint], abs=1e-12)
    assert qd1_start == pytest.approx(0.0, abs=1e-12)
    assert q1_via == pytest.approx(PAPER_VIA[joint], abs=1e-12)
    assert q2_via == pytest.approx(PAPER_VIA[joint], abs=1e-12)
    assert q2_final == pytest.approx(PAPER_FINAL[joint], abs=1e-12)
    assert qd2_final == pytest.approx(0.0, abs=1e-12)
    assert qd1_via - qd2_via == pytest.approx(0.0, abs=1e-12)
    assert qdd1_via - qdd2_via == pytest.approx(0.0, abs=1e-12)


def test_paper_case_sample_satisfies_the_eight_conditions():
    """Prove sample() meets the eight conditions, with segment 1 taken from its coefficients."""
    trajectory = JointTrajectory.paper_case()
    q_start, qd_start, _ = trajectory.sample(0.0)
    q_via, qd_via, qdd_via = trajectory.sample(PAPER_VIA_TIME)
    q_final, qd_final, _ = trajectory.sample(PAPER_DURATION)
    np.testing.assert_allclose(q_start, PAPER_START, rtol=0.0, atol=1e-12)
    np.testing.assert_allclose(qd_start, 0.0, rtol=0.0, atol=1e-12)
    np.testing.assert_allclose(q_via, PAPER_VIA, rtol=0.0, atol=1e-12)
    np.testing.assert_allclose(q_final, PAPER_FINAL, rtol=0.0, atol=1e-12)
    np.testing.assert_allclose(qd_final, 0.0, rtol=0.0, atol=1e-12)
    for joint in range(2):
        # sample() at t_v evaluates segment 2, so segment 1 comes from its coefficients.
        q1, qd1, qdd1 = segment_derivatives(trajectory.coefficients[joint, 0], PAPER_VIA_TIME)
        assert q1 == pytest.approx(q_via[joint], abs=1e-12)
        assert qd1 == pytest.approx(qd_via[joint], abs=1e-12)
        assert qdd1 == pytest.approx(qdd_via[joint], abs=1e-12)


def test_paper_case_shapes_and_knots():
    """Prove paper_case() has the paper's knots and the documented array shapes."""
    trajectory = JointTrajectory.paper_case()
    assert trajectory.duration == PAPER_DURATION
    assert trajectory.n_joints == 2
    np.testing.assert_array_equal(trajectory.knot_times, [0.0, PAPER_VIA_TIME, PAPER_DURATION])
    np.testing.assert_allclose(trajectory.knot_positions,
                               np.vstack((PAPER_START, PAPER_VIA, PAPER_FINAL)),
                               rtol=0.0, atol=1e-15)
    assert trajectory.coefficients.shape == (2, 2, 4)
    for value in trajectory.sample(3.0):
        assert value.shape == (2,)


def assert_matches_clamped_spline(trajectory, knot_times, knot_positions):
    """Assert sample() and sample_many() equal scipy's clamped cubic spline in q, qd, qdd."""
    spline = CubicSpline(knot_times, knot_positions, bc_type='clamped', axis=0)
    times = np.concatenate((np.linspace(0.0, knot_times[-1], 1001), knot_times))
    for t in times:
        q, qd, qdd = trajectory.sample(t)
        np.testing.assert_allclose(q, spline(t), rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(qd, spline(t, 1), rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(qdd, spline(t, 2), rtol=1e-9, atol=1e-9)
    for order, values in enumerate(trajectory.sample_many(times)):
        np.testing.assert_allclose(values, spline(times, order), rtol=1e-9, atol=1e-9)


def assert_sample_many_is_sample(trajectory, times):
    """Assert sample_many(times) holds sample(t) of every t, bit for bit."""
    one_by_one = [np.array(values) for values in zip(*map(trajectory.sample, times))]
    for rows, expected in zip(trajectory.sample_many(times), one_by_one, strict=True):
        np.testing.assert_array_equal(rows, expected)


def test_paper_case_matches_clamped_cubic_spline():
    """Prove the paper case equals scipy's clamped cubic spline through its three knots."""
    knot_times = np.array([0.0, PAPER_VIA_TIME, PAPER_DURATION])
    knot_positions = np.vstack((PAPER_START, PAPER_VIA, PAPER_FINAL))
    assert_matches_clamped_spline(JointTrajectory.paper_case(), knot_times, knot_positions)


def test_three_uneven_vias_match_clamped_cubic_spline():
    """Prove a 3-via trajectory with uneven via times equals scipy's clamped cubic spline."""
    via_times = [1.0, 2.5, 7.0]
    q_vias = [[0.3, 1.2], [-0.4, 0.9], [1.1, -0.7]]
    trajectory = JointTrajectory.from_via_points(
        [0.0, 0.5], q_vias, [2.0, -1.0], 8.0, via_times=via_times)
    knot_times = np.array([0.0, *via_times, 8.0])
    knot_positions = np.vstack(([0.0, 0.5], q_vias, [2.0, -1.0]))
    assert_matches_clamped_spline(trajectory, knot_times, knot_positions)


@pytest.mark.parametrize('seed', range(8))
def test_random_cases_match_clamped_cubic_spline(seed):
    """Prove random knots (fixed seeds) give scipy's clamped cubic spline."""
    knot_times, knot_positions = random_case(seed)
    trajectory = JointTrajectory(knot_times, knot_positions)
    assert_matches_clamped_spline(trajectory, knot_times, knot_positions)


def test_from_via_points_matches_constructor():
    """Prove from_via_points() builds the knots the constructor is given directly."""
    knot_times, knot_positions = random_case(42)
    trajectory = JointTrajectory.from_via_points(
        knot_positions[0], knot_positions[1:-1], knot_positions[-1], knot_times[-1],
        via_times=knot_times[1:-1])
    np.testing.assert_array_equal(trajectory.knot_times, knot_times)
    np.testing.assert_array_equal(trajectory.knot_positions, knot_positions)
    np.testing.assert_array_equal(trajectory.coefficients,
                                  JointTrajectory(knot_times, knot_positions).coefficients)


def test_default_via_times_are_evenly_spaced():
    """Prove via_times=None spaces M via points evenly over (0, T)."""
    trajectory = JointTrajectory.from_via_points(
        [0.0], [[1.0], [2.0], [0.5]], [3.0], duration=8.0)
    np.testing.assert_allclose(trajectory.knot_times, [0.0, 2.0, 4.0, 6.0, 8.0],
                               rtol=0.0, atol=1e-15)


def test_single_via_of_shape_n_joints_equals_one_row():
    """Prove a single via of shape (n_joints,) is the same as one of shape (1, n_joints)."""
    flat = JointTrajectory.from_via_points(PAPER_START, PAPER_VIA, PAPER_FINAL, 10.0)
    row = JointTrajectory.from_via_points(PAPER_START, [PAPER_VIA], PAPER_FINAL, 10.0)
    np.testing.assert_array_equal(flat.coefficients, row.coefficients)


@pytest.mark.parametrize('seed', range(4))
def test_single_via_at_half_duration_has_closed_form_velocity(seed):
    """Prove the velocity at a single via at T/2 is 3 (theta_f - theta_0) / (2 T)."""
    if seed == 0:
        trajectory = JointTrajectory.paper_case()
        q_start, q_final, duration = PAPER_START, PAPER_FINAL, PAPER_DURATION
    else:
        rng = np.random.default_rng(seed)
        q_start, q_via, q_final = rng.uniform(-math.pi, math.pi, (3, 3))
        duration = rng.uniform(0.5, 30.0)
        trajectory = JointTrajectory.from_via_points(q_start, q_via, q_final, duration)
    _, qd_via, _ = trajectory.sample(duration / 2.0)
    np.testing.assert_allclose(qd_via, 3.0 * (q_final - q_start) / (2.0 * duration),
                               rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize('t', [-1e-9, -0.5, -1e6])
def test_holds_start_before_zero(t):
    """Prove the start angles are held at rest before t = 0."""
    q, qd, qdd = JointTrajectory.paper_case().sample(t)
    np.testing.assert_allclose(q, PAPER_START, rtol=0.0, atol=1e-15)
    np.testing.assert_array_equal(qd, [0.0, 0.0])
    np.testing.assert_array_equal(qdd, [0.0, 0.0])


@pytest.mark.parametrize('t', [PAPER_DURATION + 1e-9, PAPER_DURATION + 0.5, 1e6])
def test_holds_final_value_after_duration(t):
    """Prove the final angles are held at rest after t = T."""
    q, qd, qdd = JointTrajectory.paper_case().sample(t)
    np.testing.assert_allclose(q, PAPER_FINAL, rtol=0.0, atol=1e-15)
    np.testing.assert_array_equal(qd, [0.0, 0.0])
    np.testing.assert_array_equal(qdd, [0.0, 0.0])


@pytest.mark.parametrize('seed', range(4))
def test_sample_many_is_sample_bit_for_bit(seed):
    """Prove sample_many equals sample exactly: inside, at the knots, held before 0 and after T."""
    knot_times, knot_positions = random_case(seed)
    trajectory = JointTrajectory(knot_times, knot_positions)
    duration = knot_times[-1]
    times = np.concatenate((np.linspace(0.0, duration, 2001), knot_times,
                            [-1e6, -0.5, -1e-9, -0.0, duration + 1e-9, duration + 0.5, 1e6]))
    assert_sample_many_is_sample(trajectory, times)


def test_sample_many_is_sample_at_every_control_instant_of_the_paper_case():
    """Prove the offline loop's setpoints (t_k = k·1 ms, k = 0 … 10000) are sample's."""
    assert_sample_many_is_sample(JointTrajectory.paper_case(), np.arange(10001) * 1e-3)


def test_sample_many_of_no_time_is_empty():
    """Prove an empty time array gives empty (0, n_joints) arrays."""
    for values in JointTrajectory.paper_case().sample_many([]):
        assert values.shape == (0, 2)


@pytest.mark.parametrize('times, match', [
    ([0.0, 1.0, math.nan, math.inf], r'times\[2\] = nan s is out of range: must be a finite'),
    ([[0.0, 1.0]], r'times must have shape \(m,\) \[s\]; got shape \(1, 2\)'),
])
def test_sample_many_refuses_bad_times_naming_them(times, match):
    """Prove non-finite or non-vector times raise TrajectoryError naming the first bad one."""
    with pytest.raises(TrajectoryError, match=match):
        JointTrajectory.paper_case().sample_many(times)


def test_state_cannot_be_changed_through_returned_arrays():
    """Prove callers cannot alter the trajectory through arrays it returns or was given."""
    knot_positions = np.vstack((PAPER_START, PAPER_VIA, PAPER_FINAL))
    trajectory = JointTrajectory([0.0, 5.0, 10.0], knot_positions)
    knot_positions[0] = 99.0
    trajectory.sample(-1.0)[0][0] = 99.0
    trajectory.sample(11.0)[0][0] = 99.0
    np.testing.assert_allclose(trajectory.sample(-1.0)[0], PAPER_START, rtol=0.0, atol=1e-15)
    np.testing.assert_allclose(trajectory.sample(11.0)[0], PAPER_FINAL, rtol=0.0, atol=1e-15)
    for array in (trajectory.knot_times, trajectory.knot_positions, trajectory.coefficients):
        with pytest.raises(ValueError):
            array[0] = 0.0


@pytest.mark.parametrize('q1, q2, expected', [
    (0.0, 0.0, (0.5, 0.0)),
    (math.pi / 2.0, 0.0, (0.0, 0.5)),
    (0.0, math.pi / 2.0, (0.3, 0.2)),
    (math.pi, math.pi, (-0.1, 0.0)),
])
def test_forward_kinematics_known_poses(q1, q2, expected):
    """Prove forward kinematics of hand-checked poses with l1 = 0.3 m, l2 = 0.2 m."""
    x, y = planar_forward_kinematics(q1, q2, 0.3, 0.2)
    assert (x, y) == pytest.approx(expected, abs=1e-15)


@pytest.mark.parametrize('elbow', ['positive', 'negative'])
@pytest.mark.parametrize('l1, l2', [(0.1, 0.1), (0.3, 0.2), (0.15, 0.4)])
def test_inverse_kinematics_round_trips(elbow, l1, l2):
    """Prove IK recovers random joint angles of the chosen elbow and lands on the point."""
    rng = np.random.default_rng(7)
    sign = 1.0 if elbow == 'positive' else -1.0
    for _ in range(200):
        q1 = rng.uniform(-math.pi, math.pi)
        # Staying off q2 = 0 and q2 = +-pi keeps the elbow choice unambiguous.
        q2 = sign * rng.uniform(0.05, math.pi - 0.05)
        x, y = tip_position(q1, q2, l1, l2)
        ik_q1, ik_q2 = planar_inverse_kinematics(x, y, l1, l2, elbow=elbow)
        assert sign * ik_q2 >= 0.0
        assert wrapped(ik_q1 - q1) == pytest.approx(0.0, abs=1e-9)
        assert ik_q2 == pytest.approx(q2, abs=1e-9)
        assert tip_position(ik_q1, ik_q2, l1, l2) == pytest.approx((x, y), abs=1e-12)


def test_inverse_kinematics_elbow_sign_and_mirror():
    """Prove the two elbows give opposite q2 and both reach the same point."""
    x, y = 0.12, 0.05
    q1_pos, q2_pos = planar_inverse_kinematics(x, y, 0.1, 0.1, elbow='positive')
    q1_neg, q2_neg = planar_inverse_kinematics(x, y, 0.1, 0.1, elbow='negative')
    assert q2_pos > 0.0
    assert q2_neg == pytest.approx(-q2_pos, abs=1e-15)
    assert tip_position(q1_pos, q2_pos, 0.1, 0.1) == pytest.approx((x, y), abs=1e-15)
    assert tip_position(q1_neg, q2_neg, 0.1, 0.1) == pytest.approx((x, y), abs=1e-15)


@pytest.mark.parametrize('angle', np.linspace(-math.pi, math.pi, 13))
def test_inverse_kinematics_accepts_outer_boundary_with_round_off(angle):
    """
    Prove points on the outer boundary, computed with round-off, are reached with q2 ~ 0.

    On the boundary q2 = acos(cos_q2) turns a round-off of 1e-16 in cos_q2 into
    about 1e-8 rad, so the angles are checked to 1e-7 and the tip to 1e-12 m.
    """
    x, y = 0.5 * math.cos(angle), 0.5 * math.sin(angle)
    q1, q2 = planar_inverse_kinematics(x, y, 0.3, 0.2)
    assert q2 >= 0.0
    assert q2 == pytest.approx(0.0, abs=1e-7)
    assert wrapped(q1 - angle) == pytest.approx(0.0, abs=1e-7)
    assert tip_position(q1, q2, 0.3, 0.2) == pytest.approx((x, y), abs=1e-12)


def test_inverse_kinematics_too_far_raises_with_range():
    """Prove a point beyond l1 + l2 raises UnreachablePointError naming the range."""
    with pytest.raises(UnreachablePointError,
                       match=re.escape('distance 0.3 m from the base is outside the reachable '
                                       'range [|l1 - l2|, l1 + l2] = [0, 0.2] m')) as info:
        planar_inverse_kinematics(0.3, 0.0, 0.1, 0.1)
    assert 'x=0.3 m, y=0 m' in str(info.value)
    assert isinstance(info.value, ValueError)


def test_inverse_kinematics_too_close_raises_with_range():
    """Prove a point inside |l1 - l2| raises UnreachablePointError naming the range."""
    with pytest.raises(UnreachablePointError,
                       match=re.escape('distance 0.05 m from the base is outside the reachable '
                                       'range [|l1 - l2|, l1 + l2] = [0.1, 0.5] m')):
        planar_inverse_kinematics(0.03, -0.04, 0.3, 0.2)


def test_paper_via_point_round_trips_through_kinematics():
    """Prove FK of the paper's joint via point, then IK with the positive elbow, gives it back."""
    x, y = planar_forward_kinematics(PAPER_VIA[0], PAPER_VIA[1],
                                     PAPER_LINK_LENGTH, PAPER_LINK_LENGTH)
    assert (x, y) == pytest.approx(
        tip_position(PAPER_VIA[0], PAPER_VIA[1], PAPER_LINK_LENGTH, PAPER_LINK_LENGTH),
        abs=1e-15)
    q1, q2 = planar_inverse_kinematics(x, y, PAPER_LINK_LENGTH, PAPER_LINK_LENGTH,
                                       elbow='positive')
    assert q1 == pytest.approx(0.2606 * math.pi, abs=1e-12)
    assert q2 == pytest.approx(0.5384 * math.pi, abs=1e-12)


@pytest.mark.parametrize('elbow', ['positive', 'negative'])
def test_from_cartesian_vias_equals_joint_space_vias(elbow):
    """Prove Cartesian vias give the same trajectory as their IK joint angles."""
    points = [[0.12, 0.05], [-0.02, 0.15], [0.0, -0.09]]
    via_times = [1.0, 4.0, 4.5]
    lengths = (0.1, 0.08)
    q_vias = [planar_inverse_kinematics(x, y, *lengths, elbow=elbow) for x, y in points]
    cartesian = JointTrajectory.from_cartesian_vias(
        PAPER_START, points, PAPER_FINAL, 6.0, lengths, elbow=elbow, via_times=via_times)
    joint_space = JointTrajectory.from_via_points(
        PAPER_START, q_vias, PAPER_FINAL, 6.0, via_times=via_times)
    np.testing.assert_array_equal(cartesian.knot_times, joint_space.knot_times)
    np.testing.assert_array_equal(cartesian.coefficients, joint_space.coefficients)


def test_from_cartesian_vias_reproduces_paper_case():
    """Prove the paper's via as an end-effector point (l1 = l2 = 0.1 m) gives paper_case()."""
    via_xy = tip_position(PAPER_VIA[0], PAPER_VIA[1], PAPER_LINK_LENGTH, PAPER_LINK_LENGTH)
    trajectory = JointTrajectory.from_cartesian_vias(
        PAPER_START, via_xy, PAPER_FINAL, PAPER_DURATION,
        (PAPER_LINK_LENGTH, PAPER_LINK_LENGTH))
    np.testing.assert_allclose(trajectory.coefficients,
                               JointTrajectory.paper_case().coefficients, rtol=0.0, atol=1e-10)


def test_from_cartesian_vias_unreachable_names_the_via():
    """Prove an unreachable Cartesian via is reported with its index."""
    with pytest.raises(UnreachablePointError, match=re.escape('via_points_xy[1]: point')):
        JointTrajectory.from_cartesian_vias(
            PAPER_START, [[0.1, 0.1], [0.3, 0.0]], PAPER_FINAL, 10.0, (0.1, 0.1))


def paper_vias(**overrides):
    """Call from_via_points() with the paper case, some arguments replaced."""
    arguments = {'q_start': PAPER_START, 'q_vias': PAPER_VIA, 'q_final': PAPER_FINAL,
                 'duration': PAPER_DURATION}
    arguments.update(overrides)
    return JointTrajectory.from_via_points(**arguments)


def paper_cartesian(**overrides):
    """Call from_cartesian_vias() with a reachable case, some arguments replaced."""
    arguments = {'q_start': PAPER_START, 'via_points_xy': [0.1, 0.1], 'q_final': PAPER_FINAL,
                 'duration': PAPER_DURATION, 'link_lengths': (0.1, 0.1)}
    arguments.update(overrides)
    return JointTrajectory.from_cartesian_vias(**arguments)


@pytest.mark.parametrize('build, match', [
    (lambda: paper_vias(duration=-1.0),
     'duration = -1.0 is out of range: must be a finite number > 0 [s]'),
    (lambda: paper_vias(duration=0.0),
     'duration = 0.0 is out of range: must be a finite number > 0 [s]'),
    (lambda: paper_vias(duration=math.inf),
     'duration = inf is out of range: must be a finite number > 0 [s]'),
    (lambda: paper_vias(duration='ten'),
     "duration = 'ten' is out of range: must be a finite number > 0 [s]"),
    (lambda: paper_vias(via_times=[12.0]),
     'via_times must be strictly increasing inside (0, duration=10.0 s); got [12.0]'),
    (lambda: paper_vias(via_times=[-1.0]),
     'via_times must be strictly increasing inside (0, duration=10.0 s); got [-1.0]'),
    (lambda: paper_vias(via_times=[0.0]),
     'via_times must be strictly increasing inside (0, duration=10.0 s); got [0.0]'),
    (lambda: paper_vias(via_times=[10.0]),
     'via_times must be strictly increasing inside (0, duration=10.0 s); got [10.0]'),
    (lambda: paper_vias(q_vias=[PAPER_VIA, PAPER_VIA], via_times=[6.0, 4.0]),
     'via_times must be strictly increasing inside (0, duration=10.0 s); got [6.0, 4.0]'),
    (lambda: paper_vias(via_times=[2.0, 4.0]),
     'via_times must have shape (1,), one time per via point [s]; got shape (2,)'),
    (lambda: paper_vias(via_times=[math.nan]),
     'via_times must contain only finite numbers [s]; got [nan]'),
    (lambda: paper_vias(q_start=[0.0, math.nan]),
     'q_start must contain only finite numbers [rad]; got [0.0, nan]'),
    (lambda: paper_vias(q_start=[]),
     'q_start must have shape (n_joints,) with n_joints >= 1'),
    (lambda: paper_vias(q_final=[0.0, 1.0, 2.0]),
     'q_final must have shape (2,), one angle per joint [rad]; got shape (3,)'),
    (lambda: paper_vias(q_vias=[[0.1, 0.2, 0.3]]),
     'q_vias must have shape (M, 2) with M >= 1 via points, or (2,) for a single via point '
     '[rad]; got shape (1, 3)'),
    (lambda: paper_vias(q_vias=np.zeros((0, 2))),
     'q_vias must have shape (M, 2) with M >= 1 via points'),
    (lambda: paper_vias(q_vias=[[0.1, 0.2], [math.inf, 0.0]]),
     'q_vias must contain only finite numbers [rad]'),
    (lambda: JointTrajectory([0.0, 5.0, 5.0], np.zeros((3, 2))),
     'knot_times must be strictly increasing; got [0.0, 5.0, 5.0]'),
    (lambda: JointTrajectory([1.0, 5.0, 10.0], np.zeros((3, 2))),
     'knot_times must start at 0 s; got knot_times[0] = 1.0 s'),
    (lambda: JointTrajectory([0.0], np.zeros((1, 2))),
     'knot_times must have shape (n_knots,) with n_knots >= 2 [s]; got shape (1,)'),
    (lambda: JointTrajectory([0.0, 5.0, 10.0], np.zeros((2, 2))),
     'knot_positions must have shape (n_knots, n_joints) = (3, n_joints) with n_joints >= 1, '
     'one row per knot [rad]; got shape (2, 2)'),
    (lambda: JointTrajectory([0.0, 5.0, 10.0], np.zeros(3)),
     'knot_positions must have shape (n_knots, n_joints) = (3, n_joints)'),
    (lambda: JointTrajectory.paper_case().sample(math.nan),
     't = nan s is out of range: must be a finite number'),
    (lambda: planar_inverse_kinematics(0.1, 0.1, 0.1, 0.1, elbow='up'),
     "elbow = 'up' is not accepted: must be 'positive' (q2 >= 0) or 'negative' (q2 <= 0)"),
    (lambda: planar_inverse_kinematics(0.1, 0.1, -0.1, 0.1),
     'l1 = -0.1 is out of range: must be a finite number > 0 [m]'),
    (lambda: planar_inverse_kinematics(0.1, 0.1, 0.1, 0.0),
     'l2 = 0.0 is out of range: must be a finite number > 0 [m]'),
    (lambda: planar_inverse_kinematics(math.nan, 0.1, 0.1, 0.1),
     'x = nan is out of range: must be a finite number [m]'),
    (lambda: planar_inverse_kinematics(0.1, None, 0.1, 0.1),
     'y = None is out of range: must be a finite number [m]'),
    (lambda: paper_cartesian(link_lengths=(0.1, -0.1)),
     'link_lengths must be two finite lengths (l1, l2), each > 0 [m]; got [0.1, -0.1]'),
    (lambda: paper_cartesian(link_lengths=(0.1,)),
     'link_lengths must be two finite lengths (l1, l2), each > 0 [m]; got [0.1]'),
    (lambda: paper_cartesian(via_points_xy=[[0.1, 0.1, 0.0]]),
     'via_points_xy must have shape (M, 2) with M >= 1 via points'),
    (lambda: paper_cartesian(q_start=[0.0, 0.0, 0.0]),
     'q_start must have shape (2,), one angle per joint [rad]; got shape (3,)'),
    (lambda: paper_cartesian(elbow='down'),
     "elbow = 'down' is not accepted"),
])
def test_bad_inputs_raise_errors_naming_the_field(build, match):
    """Prove each bad input raises a TrajectoryError (a ValueError) naming field and range."""
    with pytest.raises(TrajectoryError, match=re.escape(match)) as info:
        build()
    assert isinstance(info.value, ValueError)
