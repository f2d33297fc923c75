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
The compiled PID kernel: its row layout, and its arithmetic equal to Python's bit for bit.

test_pid.py proves the law through :class:`PidController`; these prove what the compiled
closed loop relies on: the kernel compiled gives the very floats its own source gives run
by the Python interpreter (``py_func``, the arithmetic ``PidController.update`` had before
the kernel), and a controller's :meth:`~PidController.packed` row stepped elsewhere gives
the controller's outputs.
"""

import numpy as np
from planar2dof_sim import pid_law
from planar2dof_sim.params import SCHEMA
from planar2dof_sim.pid import PidController, PidGains
import pytest

DT = 1e-3  # s

#: Gains that saturate often (limit 0.5 N·m against errors of up to 1 rad) and filter ė.
GAINS = {'kp': 2.0, 'ki': 30.0, 'kd': 0.2, 'derivative_filter_tau': 0.004,
         'effort_limit': 0.5, 'tracking_time_constant': 0.01}


def inputs(seed, n_steps=3000):
    """Return (n_steps, 4) random walks of q_des, qd_des, q, qd [rad, rad/s]."""
    rng = np.random.default_rng(seed)
    return np.cumsum(rng.normal(0.0, 0.05, (n_steps, 4)), axis=0)


def test_codes_cover_the_schema_strategies_and_the_layout_is_packed():
    """Prove every schema strategy has its own code and the row's entries are 0 … size − 1."""
    assert set(pid_law.ANTI_WINDUP_CODES) == set(SCHEMA['pid.anti_windup'].choices)
    assert len(set(pid_law.ANTI_WINDUP_CODES.values())) == len(pid_law.ANTI_WINDUP_CODES)
    entries = [pid_law.KP, pid_law.KI_DT, pid_law.KD, pid_law.FILTER_POLE, pid_law.LIMIT,
               pid_law.TRACKING_GAIN, pid_law.ANTI_WINDUP, pid_law.INTEGRAL,
               pid_law.RATE_ERROR, pid_law.P_TERM, pid_law.I_TERM, pid_law.D_TERM,
               pid_law.UNSATURATED, pid_law.SATURATED]
    assert entries == list(range(pid_law.LAW_SIZE))
    assert pid_law.STATE == pid_law.INTEGRAL


@pytest.mark.parametrize('anti_windup', SCHEMA['pid.anti_windup'].choices)
def test_compiled_kernel_equals_its_python_source_bit_for_bit(anti_windup):
    """Prove compiled pid_update returns and stores the floats of its interpreted source."""
    compiled = PidController(PidGains(**GAINS, anti_windup=anti_windup), DT).packed()
    interpreted = compiled.copy()
    saturated = 0
    for q_des, qd_des, q, qd in inputs(1):
        effort = pid_law.pid_update(compiled, q_des, qd_des, q, qd)
        assert effort == pid_law.pid_update.py_func(interpreted, q_des, qd_des, q, qd)
        np.testing.assert_array_equal(compiled, interpreted)
        saturated += bool(compiled[pid_law.SATURATED])
    assert 0 < saturated < len(inputs(1))


def test_a_packed_row_stepped_elsewhere_gives_the_controllers_outputs():
    """Prove packed() is the controller's law and state, and a copy: the controller is kept."""
    controller = PidController(PidGains(**GAINS, anti_windup='back_calculation'), DT)
    for row in inputs(2)[:100]:
        controller.update(*row)
    row = controller.packed()
    for q_des, qd_des, q, qd in inputs(3):
        assert pid_law.pid_update(row, q_des, qd_des, q, qd) == controller.update(
            q_des, qd_des, q, qd)
    np.testing.assert_array_equal(row, controller.packed())
    row[:] = np.nan
    assert np.isfinite(controller.update(0.1, 0.0, 0.0, 0.0))
