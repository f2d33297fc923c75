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

Two families of methods (:mod:`planar2dof_sim.integration_methods` lists them):

- the compiled ones integrate a whole period inside one numba-compiled call on the
  compiled right-hand side (:func:`~planar2dof_sim.model.chain.chain_derivative`):
  ``DOPRI5``, the adaptive Dormand–Prince 5(4) pair with scipy RK45's error norm and step
  control (same rtol/atol meaning), ``RK4``, the classic fixed-step Runge–Kutta with
  the sub-step ``max_step``, and ``ROSW``, the adaptive Rosenbrock–W method ROS34PW2
  (order 3, L-stable) on a finite-difference Jacobian kept for many steps;
- scipy's call solve_ivp on the same compiled right-hand side.

The default is DOPRI5, the paper's ode45: it adapts its step by itself. The stiff joint-1
tilt-damper mode (about −1.6e4 1/s) bounds every explicit method's step near 0.17 ms, so
adapting gains little there, and a fixed sub-step (RK4) diverges once stiffer dampers push
that mode past its stability limit. ROSW takes that mode implicitly and steps a whole
1 ms period at once on the paper's maneuver, its error held by the same tolerances; it is
the studies' method (``python -m bench.bench_core`` measures every method's time and its
distance to a tight-tolerance run).
"""

from .explicit import dopri5_period, rk4_period
from .period import integrate_period, METHOD_CODES, PeriodWorkspace
from .plant import compiled_failure, NonFiniteStateError, PlantIntegrator
from .rosenbrock import rosw_period
from .step_control import NOT_FINITE, OK, STEP_TOO_SMALL
from ..integration_methods import COMPILED_METHODS

__all__ = ['compiled_failure', 'COMPILED_METHODS', 'dopri5_period', 'integrate_period',
           'METHOD_CODES', 'NonFiniteStateError', 'NOT_FINITE', 'OK', 'PeriodWorkspace',
           'PlantIntegrator', 'rk4_period', 'rosw_period', 'STEP_TOO_SMALL']
