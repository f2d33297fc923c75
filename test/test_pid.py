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

"""Tests of the per-joint PID law against hand formulas and analytic solutions."""

import dataclasses
import math
import re

from planar2dof_sim.pid import (
    GAIN_FIELDS, PidController, PidGains, PidParameterError)
import pytest

DT = 1e-3  # s, the 1 kHz control period the simulator runs at


def make_gains(**overrides):
    """Build gains that are all zero unless overridden, with a limit far out of the way."""
    values = {'kp': 0.0, 'ki': 0.0, 'kd': 0.0, 'effort_limit': 1e6}
    values.update(overrides)
    return PidGains(**values)


def diagnostics(controller):
    """Collect the last-update diagnostics as one comparable tuple."""
    return (controller.p_term, controller.i_term, controller.d_term,
            controller.unsaturated_output, controller.saturated)


def drive(controller, n_steps, error, *, rate_error=0.0):
    """Run ``n_steps`` updates at constant position and rate errors; return the outputs."""
    return [controller.update(error, rate_error, 0.0, 0.0) for _ in range(n_steps)]


def test_gain_fields_describe_every_gain():
    """Show that the shared range table has one entry per PidGains field, in order."""
    assert list(GAIN_FIELDS) == [field.name for field in dataclasses.fields(PidGains)]
    for name, spec in GAIN_FIELDS.items():
        assert spec.name == name
        assert spec.description
        assert bool(spec.choices) != bool(spec.unit)


def test_proportional_term_is_kp_times_error():
    """Show that with only kp the output is kp·(q_des − q) at every step."""
    kp = 2.5
    controller = PidController(make_gains(kp=kp), DT)
    for q_des, q in [(0.3, 0.1), (-1.2, 0.4), (0.0, 0.0), (2.0, -3.0)]:
        output = controller.update(q_des, 0.0, q, 0.0)
        assert output == pytest.approx(kp * (q_des - q), rel=1e-15)
        assert controller.p_term == output
        assert controller.i_term == 0.0
        assert controller.d_term == 0.0


def test_integral_term_of_constant_error_excludes_current_step():
    """Show that with only ki and constant e, step k (from 1) outputs ki·dt·(k − 1)·e."""
    ki, dt, error = 4.0, 2e-3, 0.3
    controller = PidController(make_gains(ki=ki), dt)
    for k, output in enumerate(drive(controller, 500, error), start=1):
        assert output == pytest.approx(ki * dt * (k - 1) * error, rel=1e-12, abs=1e-15)


def test_integral_term_sums_previous_errors():
    """Show that for a varying e the integral term is ki·dt·Σ e[j] over j < k (forward Euler)."""
    ki = 7.0
    controller = PidController(make_gains(ki=ki), DT)
    errors = [math.sin(0.01 * k) + 0.2 for k in range(400)]
    previous_sum = 0.0
    for error in errors:
        output = controller.update(error, 0.0, 0.0, 0.0)
        assert output == pytest.approx(ki * DT * previous_sum, rel=1e-12, abs=1e-15)
        assert controller.i_term == output
        previous_sum += error


def test_derivative_term_is_kd_times_rate_error():
    """Show that with only kd and no filter the output is kd·(qd_des − qd)."""
    kd = 1.5
    controller = PidController(make_gains(kd=kd), DT)
    for qd_des, qd in [(0.5, 0.0), (0.0, 2.0), (-1.0, -1.0), (3.0, 1.0)]:
        output = controller.update(0.7, qd_des, 0.7, qd)
        assert output == pytest.approx(kd * (qd_des - qd), rel=1e-15)
        assert controller.d_term == output


def test_output_is_sum_of_terms():
    """Show that the unsaturated output is P + I + D computed by hand for all gains at once."""
    kp, ki, kd = 3.0, 2.0, 0.4
    controller = PidController(make_gains(kp=kp, ki=ki, kd=kd), DT)
    error_sum = 0.0
    for k in range(200):
        q_des, qd_des = math.sin(0.02 * k), 0.02 * math.cos(0.02 * k) / DT
        q, qd = 0.9 * q_des, 0.8 * qd_des
        output = controller.update(q_des, qd_des, q, qd)
        expected = kp * (q_des - q) + ki * DT * error_sum + kd * (qd_des - qd)
        assert output == pytest.approx(expected, rel=1e-12)
        assert controller.unsaturated_output == output
        error_sum += q_des - q


def test_saturation_bounds_output_and_flags_it():
    """Show that |u| ≤ effort_limit, saturated ⇔ |kp·e| > limit, and u = kp·e inside."""
    kp, limit = 10.0, 2.0
    controller = PidController(make_gains(kp=kp, effort_limit=limit), DT)
    for i in range(-50, 51):
        error = i / 50.0 + 1e-3  # offset keeps every sample off the exact corner |kp·e| = limit
        output = controller.update(error, 0.0, 0.0, 0.0)
        assert abs(output) <= limit
        assert controller.unsaturated_output == pytest.approx(kp * error, rel=1e-15)
        if abs(kp * error) > limit:
            assert controller.saturated
            assert output == math.copysign(limit, error)
        else:
            assert not controller.saturated
            assert output == controller.unsaturated_output


# Anti-windup scenario: a long phase saturated by a positive error, then the error reverses.
AW_KP, AW_KI, AW_LIMIT, AW_TT = 0.5, 10.0, 1.0, 0.1
AW_ERROR_SATURATING, AW_STEPS_SATURATING, AW_ERROR_REVERSED = 1.0, 2000, -0.7


def steps_until_unsaturated(anti_windup):
    """Run the anti-windup scenario; return the end-of-phase-1 I term and the recovery steps."""
    gains = make_gains(kp=AW_KP, ki=AW_KI, effort_limit=AW_LIMIT,
                       anti_windup=anti_windup, tracking_time_constant=AW_TT)
    controller = PidController(gains, DT)
    drive(controller, AW_STEPS_SATURATING, AW_ERROR_SATURATING)
    assert controller.saturated
    integral_after_phase_1 = controller.i_term
    for step in range(1, 100_000):
        controller.update(AW_ERROR_REVERSED, 0.0, 0.0, 0.0)
        if not controller.saturated:
            return integral_after_phase_1, step
    raise AssertionError('never left saturation')


def test_without_anti_windup_output_stays_saturated_after_reversal():
    """
    Show windup with 'none': recovery takes the analytically predicted number of steps.

    After N steps at e1 the integral holds I = ki·dt·N·e1 (the N-th update itself reports
    ki·dt·(N − 1)·e1, its own error not yet included). After the reversal it falls by
    ki·dt·|e2| a step, so step j has u = kp·e2 + I − ki·dt·|e2|·(j − 1), which comes back
    within the limit only after thousands of steps.
    """
    integral_after_phase_1, steps = steps_until_unsaturated('none')
    integral = AW_KI * DT * AW_STEPS_SATURATING * AW_ERROR_SATURATING
    assert integral_after_phase_1 == pytest.approx(integral - AW_KI * DT * AW_ERROR_SATURATING)
    decrement = AW_KI * DT * abs(AW_ERROR_REVERSED)
    expected = math.ceil((integral + AW_KP * AW_ERROR_REVERSED - AW_LIMIT) / decrement) + 1
    assert steps == expected
    assert steps > 1000


def test_clamp_anti_windup_leaves_saturation_at_once():
    """
    Show that conditional integration recovers on the first step after the reversal.

    Integration stops as soon as kp·e1 + I exceeds the limit, so I ends below
    limit − kp·e1 + ki·dt·e1; with that bound kp·e2 + I is already inside the limit.
    """
    integral_after_phase_1, steps = steps_until_unsaturated('clamp')
    bound = AW_LIMIT - AW_KP * AW_ERROR_SATURATING + AW_KI * DT * AW_ERROR_SATURATING
    assert integral_after_phase_1 <= bound
    assert AW_KP * AW_ERROR_REVERSED + bound <= AW_LIMIT
    assert steps == 1


def test_back_calculation_anti_windup_tracks_limit_and_recovers_quickly():
    """
    Show back-calculation's fixed point and its recovery bound.

    While saturated the integral settles where ki·e1 + (limit − u)/Tt = 0, i.e.
    I* = limit + Tt·ki·e1 − kp·e1. After the reversal each saturated step lowers I by at
    least ki·dt·|e2|, which bounds the recovery to a few tens of steps, about a hundredth
    of the steps 'none' needs.
    """
    integral_after_phase_1, steps = steps_until_unsaturated('back_calculation')
    fixed_point = AW_LIMIT + AW_TT * AW_KI * AW_ERROR_SATURATING - AW_KP * AW_ERROR_SATURATING
    assert integral_after_phase_1 == pytest.approx(fixed_point, abs=1e-6)
    decrement = AW_KI * DT * abs(AW_ERROR_REVERSED)
    bound = math.ceil((fixed_point + AW_KP * AW_ERROR_REVERSED - AW_LIMIT) / decrement) + 1
    assert steps <= bound
    _, steps_without_anti_windup = steps_until_unsaturated('none')
    assert 100 * bound < steps_without_anti_windup


def test_clamp_bounds_integral_when_saturated_against_the_error():
    """
    Show that 'clamp' keeps |I| ≤ limit when saturation and e have opposite signs.

    A large negative D term holds the output at −limit while e > 0, so conditional
    integration alone would let I grow as ki·dt·(k − 1)·e, as it does with 'none'.
    """
    ki, limit, error, n_steps = 10.0, 1.0, 1.0, 1000
    clamped, plain = (
        PidController(make_gains(ki=ki, kd=1.0, effort_limit=limit, anti_windup=anti_windup), DT)
        for anti_windup in ('clamp', 'none'))
    for _ in range(n_steps):
        for controller in (clamped, plain):
            assert controller.update(error, 0.0, 0.0, 20.0) == -limit
        assert clamped.i_term <= limit
    assert clamped.i_term == limit
    assert plain.i_term == pytest.approx(ki * DT * (n_steps - 1) * error)


def test_back_calculation_without_integral_gain_leaves_no_offset():
    """Show that a saturated PD controller with back-calculation keeps I = 0 (output = kp·e)."""
    kp = 10.0
    controller = PidController(
        make_gains(kp=kp, effort_limit=1.0, anti_windup='back_calculation'), DT)
    drive(controller, 100, 1.0)
    assert controller.saturated
    output = controller.update(0.05, 0.0, 0.0, 0.0)
    assert controller.i_term == 0.0
    assert output == pytest.approx(kp * 0.05)


@pytest.mark.parametrize('tau', [0.0, 0.01])
def test_setpoint_step_causes_no_derivative_kick(tau):
    """Show that a q_des step at equal, unchanged rates moves P by kp·Δq_des and leaves D at 0."""
    kp, step = 4.0, 1.0
    controller = PidController(make_gains(kp=kp, kd=2.0, derivative_filter_tau=tau), DT)
    rate = 0.4
    controller.update(0.0, rate, 0.0, rate)
    p_before, d_before = controller.p_term, controller.d_term
    controller.update(step, rate, 0.0, rate)
    assert d_before == 0.0
    assert controller.d_term == 0.0
    assert controller.p_term - p_before == pytest.approx(kp * step)


def test_derivative_filter_step_response_matches_continuous_solution():
    """
    Show that the filtered D term's step response is kd·(1 − a^k), a = exp(−dt/τ).

    The reference is the continuous first-order step response kd·(1 − exp(−t/τ)) sampled
    at t = k·dt, which the zero-order-hold discretisation reproduces exactly.
    """
    kd, tau = 3.0, 0.02
    controller = PidController(make_gains(kd=kd, derivative_filter_tau=tau), DT)
    for k in range(1, 201):
        controller.update(0.0, 1.0, 0.0, 0.0)
        assert controller.d_term == pytest.approx(kd * (1.0 - math.exp(-k * DT / tau)),
                                                  rel=1e-12)


def test_reset_matches_fresh_controller():
    """Show that after reset the outputs and diagnostics equal a newly built controller's."""
    gains = make_gains(kp=2.0, ki=3.0, kd=0.5, derivative_filter_tau=0.01, effort_limit=5.0)
    used, fresh = PidController(gains, DT), PidController(gains, DT)
    for k in range(300):
        used.update(math.sin(0.01 * k), 1.0, 0.0, -0.5)
    assert used.i_term != 0.0
    used.reset()
    assert diagnostics(used) == diagnostics(fresh)
    for k in range(300):
        sample = (0.5 * math.cos(0.02 * k), 0.3, 0.1, 0.2 * math.sin(0.03 * k))
        assert used.update(*sample) == fresh.update(*sample)
        assert diagnostics(used) == diagnostics(fresh)


def test_set_gains_changing_ki_is_bumpless():
    """
    Show that raising ki at constant e changes the slope of u, not its value.

    The step across the change equals the old increment ki_old·dt·e, not the jump
    (ki_new − ki_old)·dt·Σe that rescaling a stored ∫e would give; the next step rises by
    ki_new·dt·e.
    """
    ki_old, ki_new, error, n_steps = 5.0, 50.0, 0.2, 300
    controller = PidController(make_gains(ki=ki_old), DT)
    before = drive(controller, n_steps, error)[-1]
    controller.set_gains(make_gains(ki=ki_new))
    across, after = drive(controller, 2, error)
    assert across - before == pytest.approx(ki_old * DT * error)
    assert after - across == pytest.approx(ki_new * DT * error)
    rescaling_jump = (ki_new - ki_old) * DT * n_steps * error
    assert abs(across - before) < rescaling_jump / 100


def test_set_gains_clamps_held_integral_to_new_limit():
    """Show that with 'clamp' lowering effort_limit brings the held I term within it."""
    controller = PidController(make_gains(ki=10.0, effort_limit=5.0), DT)
    drive(controller, 300, 1.0)
    assert controller.update(1.0, 0.0, 0.0, 0.0) > 2.0
    controller.set_gains(make_gains(ki=10.0, effort_limit=2.0))
    controller.update(0.0, 0.0, 0.0, 0.0)
    assert controller.i_term == 2.0


NUMERIC_BAD = [-1.0, -math.inf, math.inf, math.nan, '1.0', None, True]
BAD_FIELD_VALUES = (
    [(name, value) for name in ('kp', 'ki', 'kd', 'derivative_filter_tau')
     for value in NUMERIC_BAD]
    + [(name, value) for name in ('effort_limit', 'tracking_time_constant')
       for value in NUMERIC_BAD + [0.0]]
    + [('anti_windup', value) for value in ['Clamp', '', 'windup', None, 1]])


@pytest.mark.parametrize(('field', 'value'), BAD_FIELD_VALUES)
def test_bad_gain_is_rejected_naming_the_field(field, value):
    """Show that every out-of-range field raises PidParameterError naming field and range."""
    gains = make_gains(**{field: value})
    expected = rf'^{field} = {re.escape(repr(value))} is out of range: must be '
    with pytest.raises(PidParameterError, match=expected):
        gains.validate()
    with pytest.raises(PidParameterError, match=expected):
        PidController(gains, DT)


@pytest.mark.parametrize(('field', 'value'), [
    ('kp', 0.0), ('ki', 0), ('kd', 0.0), ('derivative_filter_tau', 0.0),
    ('effort_limit', 1e-9), ('tracking_time_constant', DT),
    ('anti_windup', 'clamp'), ('anti_windup', 'back_calculation'), ('anti_windup', 'none')])
def test_boundary_values_are_accepted(field, value):
    """Show that the documented inclusive bounds and every strategy name validate."""
    PidController(make_gains(**{field: value}), DT)


def test_error_message_states_value_range_and_unit():
    """Show the full message format for a negative kp."""
    with pytest.raises(PidParameterError) as raised:
        make_gains(kp=-1.0).validate()
    assert str(raised.value) == 'kp = -1.0 is out of range: must be a finite number >= 0 [N·m/rad]'
    assert isinstance(raised.value, ValueError)


@pytest.mark.parametrize('dt', [0.0, -1e-3, math.nan, math.inf, '0.001', None])
def test_bad_control_period_is_rejected(dt):
    """Show that a non-positive or non-finite dt raises a ValueError naming dt."""
    with pytest.raises(ValueError, match=r'^dt = '):
        PidController(make_gains(), dt)


def test_back_calculation_requires_tracking_time_constant_not_below_dt():
    """Show that Tt < dt, for which the Euler tracking step overshoots, is rejected."""
    gains = make_gains(anti_windup='back_calculation', tracking_time_constant=DT / 2)
    with pytest.raises(PidParameterError, match=r'^tracking_time_constant = .* >= dt'):
        PidController(gains, DT)
    PidController(dataclasses.replace(gains, anti_windup='clamp'), DT)


@pytest.mark.parametrize('bad', [
    make_gains(kp=-2.0),
    make_gains(ki=1.0, anti_windup='back_calculation', tracking_time_constant=DT / 10)])
def test_failed_set_gains_keeps_old_gains_and_state(bad):
    """Show that a rejected set_gains leaves gains, state and later outputs as a twin's."""
    gains = make_gains(kp=1.0, ki=2.0, kd=0.3, derivative_filter_tau=0.01, effort_limit=3.0)
    controller, twin = PidController(gains, DT), PidController(gains, DT)
    for each in (controller, twin):
        drive(each, 50, 0.5, rate_error=0.2)
    with pytest.raises(PidParameterError):
        controller.set_gains(bad)
    assert controller.gains is gains
    for k in range(50):
        assert controller.update(0.1 * k, 0.0, 0.0, 0.0) == twin.update(0.1 * k, 0.0, 0.0, 0.0)


@pytest.mark.parametrize('index', range(4))
@pytest.mark.parametrize('bad', [math.nan, math.inf, -math.inf])
def test_non_finite_input_is_rejected_without_changing_state(index, bad):
    """Show that a non-finite argument raises naming it, and later outputs match a twin's."""
    names = ('q_des', 'qd_des', 'q', 'qd')
    gains = make_gains(kp=1.0, ki=2.0, kd=0.3, derivative_filter_tau=0.01, effort_limit=3.0)
    controller, twin = PidController(gains, DT), PidController(gains, DT)
    for each in (controller, twin):
        drive(each, 50, 0.5, rate_error=0.2)
    before = diagnostics(controller)
    arguments = [0.4, 0.1, 0.0, 0.0]
    arguments[index] = bad
    with pytest.raises(ValueError, match=rf'^{names[index]} = '):
        controller.update(*arguments)
    assert diagnostics(controller) == before
    for k in range(50):
        assert controller.update(0.1 * k, 0.2, 0.0, 0.0) == twin.update(0.1 * k, 0.2, 0.0, 0.0)


def test_gains_are_immutable():
    """Show that gains cannot be edited behind the controller's cached coefficients."""
    controller = PidController(make_gains(kp=1.0), DT)
    with pytest.raises(dataclasses.FrozenInstanceError):
        controller.gains.kp = 2.0
