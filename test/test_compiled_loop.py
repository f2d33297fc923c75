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
The compiled closed loop equals the Python loop bit for bit, and fails where it fails.

``closed_loop.run`` takes the compiled loop for the PIDs on a compiled integrator method
without a progress callback; a progress callback forces the Python loop, one Python call
per joint law and plant step (``PidController.update``, ``PlantIntegrator.step``), as the
ROS nodes step them. Every field of the two records must be equal, not close.
"""

import dataclasses

import numpy as np
from planar2dof_sim import closed_loop, params
from planar2dof_sim.integrator import NonFiniteStateError
import pytest

#: Limits that put both joints at their effort limit on most steps of the run's start (and
#: off it on some), with a filtered derivative: saturation and the anti-windup strategies
#: all act.
HARD = {'pid.effort_limit': [2e-4, 1e-4], 'pid.derivative_filter_tau': [0.002, 0.005],
        'run_duration': 0.5}


def python_loop(values, command_delay=0):
    """Return the record of the Python loop (a progress callback takes it)."""
    return closed_loop.run(values, progress=lambda k, n_steps: None,
                           command_delay=command_delay)


def assert_records_equal(compiled, python):
    """Assert every array of two RunRecords is equal, entry for entry."""
    for field in dataclasses.fields(closed_loop.RunRecord):
        np.testing.assert_array_equal(getattr(compiled, field.name),
                                      getattr(python, field.name), err_msg=field.name)


def test_the_pids_on_a_compiled_method_take_the_compiled_loop(monkeypatch):
    """Prove run() calls the compiled loop only without progress, controller or scipy method."""
    calls = []
    compiled = closed_loop.run_pid_loop
    monkeypatch.setattr(closed_loop, 'run_pid_loop',
                        lambda *arguments: calls.append(1) or compiled(*arguments))
    values = params.load(overrides={'run_duration': 0.01})
    closed_loop.run(values)
    assert len(calls) == 1
    python_loop(values)
    closed_loop.run(values, controller=lambda t, q, qd, q_des, qd_des, qdd_des: [0.0, 0.0])
    closed_loop.run(params.validate(dict(values, **{'integrator.method': 'RK45'})))
    assert len(calls) == 1


@pytest.mark.parametrize('method', ['DOPRI5', 'RK4', 'ROSW'])
@pytest.mark.parametrize('command_delay', [0, 3])
@pytest.mark.parametrize('anti_windup', ['clamp', 'back_calculation', 'none'])
def test_compiled_loop_equals_the_python_loop_bit_for_bit(method, command_delay,
                                                          anti_windup):
    """Prove both loops give equal records with delay, anti-windup, filter and saturation."""
    values = params.load(overrides=dict(HARD, **{'integrator.method': method,
                                                 'pid.anti_windup': anti_windup}))
    compiled = closed_loop.run(values, command_delay=command_delay)
    assert_records_equal(compiled, python_loop(values, command_delay))
    at_limit = np.abs(compiled.tau) == np.array(values['pid.effort_limit'])
    assert np.all(np.any(at_limit, axis=0)) and not np.any(np.all(at_limit, axis=0))


@pytest.mark.parametrize('method', ['DOPRI5', 'ROSW'])
def test_compiled_loop_equals_the_python_loop_over_the_paper_maneuver(method):
    """Prove the records of the paper's 10 s maneuver (the plant's and the studies' method)."""
    values = params.load(overrides={'integrator.method': method})
    assert_records_equal(closed_loop.run(values), python_loop(values))


@pytest.mark.parametrize('overrides, when', [
    # PlantIntegrator's tests' absurd model: the first period fails.
    ({'gravity': 1e300}, 't = 0.000000 s'),
    ({'gravity': 1e300, 'integrator.method': 'RK4'}, 't = 0.000000 s'),
    ({'gravity': 1e300, 'integrator.method': 'ROSW'}, 't = 0.000000 s'),
    # An absurd gain the schema accepts: the first nonzero effort (k = 1) blows up DOPRI5.
    ({'pid.kp': [1e300, 0.4], 'pid.effort_limit': [1e300, 2.0]}, 't = 0.001000 s'),
    # test_study's diverging row: RK4's sub-step past its stability limit.
    ({'integrator.method': 'RK4', 'integrator.max_step': 1e-3}, 't = 0.005000 s'),
])
def test_a_diverging_run_fails_with_the_same_error_on_both_loops(overrides, when):
    """Prove both loops raise NonFiniteStateError with one message, naming the failed period."""
    values = params.load(overrides=dict(overrides, run_duration=0.1))
    with np.errstate(all='ignore'):
        with pytest.raises(NonFiniteStateError) as compiled:
            closed_loop.run(values)
        with pytest.raises(NonFiniteStateError) as python:
            python_loop(values)
    assert str(compiled.value) == str(python.value)
    assert f'integration failed at {when}' in str(compiled.value)
