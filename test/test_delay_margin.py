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
The default gains keep their accuracy under a command delay (issue 11), offline, no DDS.

The delay is the measurement delay of ``closed_loop.run(..., command_delay=N)``: the PID at
step k reads the joint state of step k − N. A loop that tracks well drives what it *sees*,
q(t − τ), onto q_des(t), so the arm runs τ = N·dt ahead of the plan and its error is
q_des(t) − q_des(t + τ), about τ·max|q̇_des| at its peak, whatever the gains. That floor is
computed here from the paper's knots with scipy, independently of the package.
"""

import math

import numpy as np
from planar2dof_sim import closed_loop, params
import pytest
from scipy.interpolate import CubicSpline

#: The paper's plan: start, via at 5 s, final [rad] (Table 3 and section 4 of the paper).
KNOTS = np.array([[math.pi / 6, math.pi / 6], [0.2606 * math.pi, 0.5384 * math.pi],
                  [5 * math.pi / 6, -math.pi / 6]])
KNOT_TIMES = [0.0, 5.0, 10.0]
#: Delays of the saturation sweep [control periods of 1 ms].
SWEEP = (0, 5, 10, 15, 20)


def delay_floor(periods, dt=1e-3):
    """
    Return max over t of |q_des(t) − q_des(t + τ)| per joint [rad], τ = periods·dt.

    :param periods: delay [control periods]; :param dt: control period [s]
    """
    spline = CubicSpline(KNOT_TIMES, KNOTS, bc_type='clamped')
    t = np.arange(0.0, 10.0 - periods * dt + dt / 2, dt)
    return np.max(np.abs(spline(t) - spline(t + periods * dt)), axis=0)


@pytest.fixture(scope='module')
def runs():
    """
    Run the paper's maneuver (defaults, 10 s) at each delay of :data:`SWEEP`.

    N = 0 and N = 10, whose errors are compared with tight bounds, use the default
    integrator (DOPRI5, rtol 1e-6). The other delays only need the efforts against a limit
    hundreds of times above them, so they use RK4 at its default 125 µs sub-step, about
    twice as fast; its joint angles differ from DOPRI5's by far less than 1e-6 rad.
    """
    accurate = params.load()
    fast = params.load(overrides={'integrator.method': 'RK4'})
    return {n: (closed_loop.run(accurate if n in (0, 10) else fast, command_delay=n),
                accurate if n in (0, 10) else fast) for n in SWEEP}


def test_without_delay_the_error_stays_under_a_fiftieth_of_a_degree(runs):
    """Prove max |q_des − q| <= 0.02° on both joints without delay."""
    peak, _ = runs[0][0].tracking_error()
    assert np.all(np.degrees(peak) <= 0.02), np.degrees(peak)


def test_a_ten_ms_delay_costs_only_the_lead_it_forces(runs):
    """
    Prove the 10 ms error is within 5 % of the delay floor q_des(t) − q_des(t + τ).

    The floor is 0.28° and 0.36° here: no gains can bring it to 0.1°, and gains whose loop
    rang or burst at 10 ms would be far above it (the old defaults: 15° and 83°).
    """
    peak, _ = runs[10][0].tracking_error()
    floor = delay_floor(10)
    assert np.all(np.abs(peak / floor - 1.0) < 0.05), (np.degrees(peak), np.degrees(floor))


@pytest.mark.parametrize('periods', SWEEP)
def test_no_step_reaches_the_effort_limit_up_to_twenty_ms(runs, periods):
    """Prove no joint's |tau| reaches pid.effort_limit at any step, for delays 0 … 20 ms."""
    record, values = runs[periods]
    limits = np.array(values['pid.effort_limit'])
    assert np.all(np.abs(record.tau) < limits), np.max(np.abs(record.tau), axis=0)
    # At the floor as well: a loop ringing below the limit would show a larger error.
    peak, _ = record.tracking_error()
    assert np.all(peak <= 1.05 * delay_floor(periods) + math.radians(0.02)), np.degrees(peak)


def test_zero_delay_is_the_run_without_the_argument_bit_for_bit(runs):
    """Prove command_delay=0 records exactly what run(values) records (every array, every bit)."""
    plain = closed_loop.run(runs[0][1])
    delayed = runs[0][0]
    for name in ('t', 'q', 'qd', 'tau', 'q_des', 'qd_des', 'end_effector', 'stored_energy',
                 'actuator_work', 'dissipated_energy'):
        assert np.array_equal(getattr(plain, name), getattr(delayed, name)), name


def pid_efforts(record, values, periods):
    """
    Return the PID law of pid.py applied to the recorded q, q̇ of step k − periods [N·m].

    Written from the law in pid.py's docstring, not with PidController: per joint,
    e = q_des[k] − q[k − N], ė = q̇_des[k] − q̇[k − N] (row 0 while k < N), filtered
    derivative, integral after the output, clamp anti-windup.

    :param periods: the delay N [control periods]
    """
    dt = values['control_period']
    n_steps, n_joints = record.q.shape
    efforts = np.empty((n_steps, n_joints))
    for j in range(n_joints):
        kp, ki, kd = (values[f'pid.{name}'][j] for name in ('kp', 'ki', 'kd'))
        tau_f = values['pid.derivative_filter_tau'][j]
        limit = values['pid.effort_limit'][j]
        pole = math.exp(-dt / tau_f) if tau_f > 0.0 else 0.0
        integral = rate_filtered = 0.0
        for k in range(n_steps):
            seen = max(k - periods, 0)
            error = record.q_des[k, j] - record.q[seen, j]
            rate_filtered = pole * rate_filtered + (1.0 - pole) * (
                record.qd_des[k, j] - record.qd[seen, j])
            unsaturated = kp * error + integral + kd * rate_filtered
            efforts[k, j] = min(max(unsaturated, -limit), limit)
            if not (efforts[k, j] != unsaturated and error * unsaturated > 0.0):
                integral = min(max(integral + ki * dt * error, -limit), limit)
    return efforts


def test_the_controllers_see_the_state_exactly_n_periods_late():
    """
    Prove the efforts at step k are the PID law of the recorded state at step k − 7.

    The same law fed one period earlier or later misses by orders of magnitude more than
    the rounding tolerance, so an off-by-one delay would fail. 1 s with RK4 is enough: the
    efforts are compared with the recorded state, whatever the integrator's accuracy.
    """
    values = params.load(overrides={'integrator.method': 'RK4', 'run_duration': 1.0})
    record = closed_loop.run(values, command_delay=7)
    scale = np.max(np.abs(record.tau), axis=0)
    tolerance = 1e-9 * scale
    assert np.all(np.max(np.abs(pid_efforts(record, values, 7) - record.tau), axis=0)
                  <= tolerance)
    for wrong in (6, 8):
        miss = np.max(np.abs(pid_efforts(record, values, wrong) - record.tau), axis=0)
        assert np.all(miss > 1e3 * tolerance), (wrong, miss)


@pytest.mark.parametrize('bad', [-1, 1.5, True])
def test_a_bad_delay_is_refused(bad):
    """Prove command_delay must be an integer >= 0, and the error says so."""
    with pytest.raises(ValueError, match='command_delay .* must be an integer >= 0'):
        closed_loop.run(params.load(overrides={'run_duration': 0.01}), command_delay=bad)
