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
The plant's integrator: one control period under a held effort (no ROS).

By a compiled method or by scipy's solve_ivp.
"""

import numpy as np
from scipy.integrate import solve_ivp

from .period import integrate_period, PeriodWorkspace
from .step_control import MESSAGES, OK
from ..integration_methods import (COMPILED_METHODS, DEFAULT_ATOL, DEFAULT_MAX_STEP,
                                   DEFAULT_METHOD, DEFAULT_RTOL, METHODS)
from ..params import fixed_substeps


class NonFiniteStateError(RuntimeError):
    """The integrated state became NaN or infinite; the model parameters are unphysical."""


def failure(t0, message):
    """Return the :class:`NonFiniteStateError` of a period from ``t0`` [s] that failed."""
    return NonFiniteStateError(
        f'integration failed at t = {t0:.6f} s ({message}); the state is not '
        'finite: check the model parameters (stiffness, damping, masses)')


def compiled_failure(t0, status):
    """Return the error of a compiled period from ``t0`` [s] that ended with ``status``."""
    return failure(t0, MESSAGES[status])


class PlantIntegrator:
    """
    Integrate ẋ = f(x, τ) over one control period, τ held over the period.

    Every period is a fresh initial-value problem because τ jumps there (a discontinuity no
    step may straddle). The adaptive methods (DOPRI5 and scipy's) seed each period with the
    step size the previous one ended on, so a restart does not pay for a new step search.

    :param chain: :class:`~planar2dof_sim.model.chain.SerialChain`
    :param method: one of :data:`~planar2dof_sim.integration_methods.METHODS` (defaults:
        :mod:`planar2dof_sim.integration_methods`, as in the parameter schema)
    :param rtol: relative tolerance (adaptive methods)
    :param atol: absolute tolerance (adaptive methods)
    :param max_step: sub-step of the fixed-step method RK4 [s]; must divide the control
        period (the adaptive methods ignore it)
    """

    def __init__(self, chain, method=DEFAULT_METHOD, rtol=DEFAULT_RTOL, atol=DEFAULT_ATOL,
                 max_step=DEFAULT_MAX_STEP):
        if method not in METHODS:
            raise ValueError(f'integrator.method = {method!r} is not one of {METHODS}')
        if not max_step > 0.0:
            raise ValueError(f'integrator.max_step = {max_step!r} must be > 0 s')
        self.chain = chain
        self.method = method
        self.rtol = float(rtol)
        self.atol = float(atol)
        self.max_step = float(max_step)
        self._next_step = None
        self.evaluations = 0
        self._workspaces = {}

    def step(self, x, motor_torques, t0, dt):
        """
        Return the state at t0 + dt starting from ``x`` at t0 [s] under held torques.

        :param x: state vector at t0
        :param motor_torques: joint torques about the joint z axes held over the period [N·m]
        :param t0: start time [s]
        :param dt: period [s]
        :raises NonFiniteStateError: when the integration yields NaN or ±inf
        """
        torques = self.chain.checked_torques(motor_torques)
        if self.method in COMPILED_METHODS:
            return self._compiled_step(self.chain.checked_state(x), torques, t0, dt)
        # An unphysical model overflows on the way to failing; the check below reports it.
        with np.errstate(over='ignore', invalid='ignore'):
            solution = solve_ivp(lambda _t, y: self.chain.derivative(y, torques), (t0, t0 + dt), x,
                                 method=self.method, rtol=self.rtol, atol=self.atol,
                                 first_step=self._next_step)
        self.evaluations += solution.nfev
        x_next = solution.y[:, -1]
        if not solution.success or not np.all(np.isfinite(x_next)):
            raise failure(t0, solution.message)
        if len(solution.t) > 1:
            self._next_step = min(float(solution.t[-1] - solution.t[-2]), dt)
        return self.chain.normalise(np.array(x_next))

    def _compiled_step(self, x, torques, t0, dt):
        space = self.workspace(dt)
        out = np.empty(self.chain.state_size)
        status, nfev = integrate_period(
            space.method, x, torques, float(t0), float(dt), space.settings,
            self.chain.link_parameters, self.chain.joint_parameters, space.work, space.memory,
            out)
        self.evaluations += nfev
        if status != OK:
            raise compiled_failure(t0, status)
        return out

    def workspace(self, dt):
        """
        Return the :class:`PeriodWorkspace` of a compiled method for periods of ``dt`` [s].

        One per period length (RK4's sub-step count depends on it), kept between steps so
        that the adaptive step carries over.
        """
        space = self._workspaces.get(dt)
        if space is None:
            substeps = fixed_substeps(dt, self.max_step) if self.method == 'RK4' else 1
            space = self._workspaces[dt] = PeriodWorkspace.create(
                self.method, self.chain.state_size, self.rtol, self.atol, substeps)
        return space

    def reset(self):
        """Forget the step-size history (a new run starts with a fresh initial step)."""
        self._next_step = None
        self._workspaces.clear()
