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
The integrator's methods and default settings, apart from its numba code (no ROS).

:mod:`planar2dof_sim.integrator` steps the plant with these methods; the parameter schema
(:mod:`planar2dof_sim.params`) offers them as ``integrator.method`` and takes its defaults
from here. The lists live in this small module so that validating parameters does not load
numba and scipy.
"""

#: scipy's solve_ivp methods (RK45 as the paper's ode45; Radau, BDF, LSODA stiff).
SCIPY_METHODS = ('RK45', 'RK23', 'DOP853', 'Radau', 'BDF', 'LSODA')
#: Methods integrating a whole period in one numba-compiled call.
COMPILED_METHODS = ('DOPRI5', 'RK4', 'ROSW')
#: Every method, scipy's first, then the compiled ones.
METHODS = SCIPY_METHODS + COMPILED_METHODS
#: Methods with a fixed sub-step (integrator.max_step).
FIXED_STEP_METHODS = ('RK4',)

#: Default method: adaptive Dormand–Prince 5(4), compiled (the paper's ode45).
DEFAULT_METHOD = 'DOPRI5'
#: Default method of studies (thousands of offline runs): the Rosenbrock–W method, about
#: a third of DOPRI5's time per period on the paper's maneuver at the same tolerances.
DEFAULT_STUDY_METHOD = 'ROSW'
#: Default relative and absolute tolerances of the adaptive methods.
DEFAULT_RTOL = 1e-6
DEFAULT_ATOL = 1e-9
#: Default sub-step of the fixed-step method [s].
DEFAULT_MAX_STEP = 1.25e-4
