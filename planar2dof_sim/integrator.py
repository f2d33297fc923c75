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
Advance the plant over one control period under a zero-order-hold effort (no ROS).

The offline ``simulate`` and the ROS plant node both step the model through
:class:`PlantIntegrator`, so that the same inputs give bit-identical states in both.
"""

import numpy as np
from scipy.integrate import solve_ivp

METHODS = ('RK45', 'RK23', 'DOP853', 'Radau', 'BDF', 'LSODA')


class NonFiniteStateError(RuntimeError):
    """The integrated state became NaN or infinite; the model parameters are unphysical."""


class PlantIntegrator:
    """
    Integrate ẋ = f(x, τ) with scipy's solve_ivp, τ held over each period.

    solve_ivp restarts at every period because τ jumps there (a discontinuity no step may
    straddle); the last accepted step size seeds the next restart so the restart does not
    pay for a fresh initial-step search.

    :param chain: :class:`~planar2dof_sim.model.chain.SerialChain`
    :param method: solve_ivp method, one of :data:`METHODS`
    :param rtol: relative tolerance
    :param atol: absolute tolerance
    """

    def __init__(self, chain, method='RK45', rtol=1e-6, atol=1e-9):
        if method not in METHODS:
            raise ValueError(f'integrator.method = {method!r} is not one of {METHODS}')
        self.chain = chain
        self.method = method
        self.rtol = rtol
        self.atol = atol
        self._next_step = None
        self.evaluations = 0

    def step(self, x, motor_torques, t0, dt):
        """
        Return the state at t0 + dt starting from ``x`` at t0 [s] under held torques.

        :param x: state vector at t0
        :param motor_torques: joint torques about the joint z axes held over the period [N·m]
        :param t0: start time [s]
        :param dt: period [s]
        :raises NonFiniteStateError: when the integration yields NaN or ±inf
        """
        torques = np.array(motor_torques, dtype=float)
        # An unphysical model overflows on the way to failing; the check below reports it.
        with np.errstate(over='ignore', invalid='ignore'):
            solution = solve_ivp(lambda _t, y: self.chain.derivative(y, torques), (t0, t0 + dt), x,
                                 method=self.method, rtol=self.rtol, atol=self.atol,
                                 first_step=self._next_step)
        self.evaluations += solution.nfev
        x_next = solution.y[:, -1]
        if not solution.success or not np.all(np.isfinite(x_next)):
            raise NonFiniteStateError(
                f'integration failed at t = {t0:.6f} s ({solution.message}); the state is not '
                'finite: check the model parameters (stiffness, damping, masses)')
        if len(solution.t) > 1:
            self._next_step = min(float(solution.t[-1] - solution.t[-2]), dt)
        return self.chain.normalise(np.array(x_next))

    def reset(self):
        """Forget the step-size history (a new run starts with scipy's initial step)."""
        self._next_step = None
