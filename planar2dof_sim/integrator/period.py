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
One control period of any compiled method (no ROS).

:func:`integrate_period` is the one entry point of the compiled methods;
:class:`PeriodWorkspace` holds what it runs in.
"""

from dataclasses import dataclass

from numba import njit
import numpy as np

from .explicit import dopri5_period, DOPRI5_WORK_ROWS, rk4_period, RK4_WORK_ROWS
from .rosenbrock import rosw_period, rosw_work_rows
from .step_control import MEMORY_SIZE, MEMORY_STEP
from ..integration_methods import COMPILED_METHODS

#: Entries of the settings array of :func:`integrate_period`.
SETTING_RTOL, SETTING_ATOL, SETTING_SUBSTEPS = 0, 1, 2
SETTINGS_SIZE = 3
#: Codes of the compiled methods in :func:`integrate_period`: their index in
#: :data:`~planar2dof_sim.integration_methods.COMPILED_METHODS`.
METHOD_CODES = {name: code for code, name in enumerate(COMPILED_METHODS)}
DOPRI5_CODE, RK4_CODE, ROSW_CODE = (METHOD_CODES['DOPRI5'], METHOD_CODES['RK4'],
                                    METHOD_CODES['ROSW'])


@dataclass
class PeriodWorkspace:
    """
    What :func:`integrate_period` needs besides the state: settings, scratch and memory.

    :ivar method: code of the compiled method (:data:`METHOD_CODES`)
    :ivar settings: rtol, atol, RK4 sub-steps per period (:data:`SETTINGS_SIZE`,)
    :ivar work: scratch rows of the method, (rows, n)
    :ivar memory: carried from period to period (:data:`MEMORY_SIZE`,)
    """

    method: int
    settings: np.ndarray
    work: np.ndarray
    memory: np.ndarray

    @classmethod
    def create(cls, method, state_size, rtol, atol, substeps):
        """Return a fresh workspace for ``method`` (a compiled method's name)."""
        settings = np.array([rtol, atol, substeps], dtype=float)
        explicit_rows = max(DOPRI5_WORK_ROWS, RK4_WORK_ROWS)
        rows = rosw_work_rows(state_size) if method == 'ROSW' else explicit_rows
        return cls(METHOD_CODES[method], settings, np.zeros((rows, state_size)),
                   np.zeros(MEMORY_SIZE))


@njit(cache=True, error_model='numpy')
def integrate_period(method, x, tau, t0, dt, settings, links, joints, work, memory, out):
    """
    Integrate over [t0, t0 + dt] with the compiled ``method``; write the end into ``out``.

    The one entry point of the compiled methods, for :class:`PlantIntegrator` and for
    compiled callers (the offline closed loop), so that both step the plant identically.

    :param method: :data:`METHOD_CODES` entry
    :param x: state at t0 (not modified)
    :param tau: motor torques held over the period [N·m]
    :param t0: start time [s]; :param dt: period [s]
    :param settings: :data:`SETTINGS_SIZE` entries (rtol, atol, RK4 sub-steps)
    :param work: the method's scratch array (:class:`PeriodWorkspace`)
    :param memory: :data:`MEMORY_SIZE` entries carried from period to period (zeros for a
        fresh start)
    :param out: state at t0 + dt (normalised quaternions)
    :return: (status, right-hand-side evaluations)
    """
    if method == DOPRI5_CODE:
        status, h_next, nfev = dopri5_period(
            x, tau, t0, dt, memory[MEMORY_STEP], settings[SETTING_RTOL],
            settings[SETTING_ATOL], links, joints, work, out)
        memory[MEMORY_STEP] = min(h_next, dt)
        return status, nfev
    if method == ROSW_CODE:
        return rosw_period(x, tau, t0, dt, settings[SETTING_RTOL], settings[SETTING_ATOL],
                           links, joints, work, memory, out)
    return rk4_period(x, tau, dt, int(settings[SETTING_SUBSTEPS]), links, joints, work, out)
