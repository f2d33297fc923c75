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

from dataclasses import dataclass
import math

from numba import njit
import numpy as np
from scipy.integrate import solve_ivp

from .integration_methods import (COMPILED_METHODS, DEFAULT_ATOL, DEFAULT_MAX_STEP,
                                  DEFAULT_METHOD, DEFAULT_RTOL, METHODS)
from .model.chain import chain_derivative, normalise_quaternions
from .params import fixed_substeps

#: Status codes of the compiled period integrators.
OK, STEP_TOO_SMALL, NOT_FINITE = 0, 1, 2
_MESSAGES = {STEP_TOO_SMALL: 'Required step size is less than spacing between numbers.',
             NOT_FINITE: 'the state became NaN or infinite'}

# Dormand–Prince 5(4) tableau, as in scipy.integrate.RK45 (FSAL: stage 7 is f(t + h, y_new)).
_C2, _C3, _C4, _C5 = 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0
_A21 = 1.0 / 5.0
_A31, _A32 = 3.0 / 40.0, 9.0 / 40.0
_A41, _A42, _A43 = 44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0
_A51, _A52, _A53, _A54 = 19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0
_A61, _A62, _A63, _A64, _A65 = (9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0,
                                49.0 / 176.0, -5103.0 / 18656.0)
_B1, _B3, _B4, _B5, _B6 = (35.0 / 384.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0,
                           11.0 / 84.0)
_E1, _E3, _E4, _E5, _E6, _E7 = (-71.0 / 57600.0, 71.0 / 16695.0, -71.0 / 1920.0,
                                17253.0 / 339200.0, -22.0 / 525.0, 1.0 / 40.0)
# scipy's step-size controller: factor = SAFETY · err^(−1/5), clipped to [MIN, MAX].
_SAFETY, _MIN_FACTOR, _MAX_FACTOR, _EXPONENT = 0.9, 0.2, 10.0, -1.0 / 5.0
# The same for the Rosenbrock–W pair: its error estimate is O(h³).
_ROSW_MAX_FACTOR, _ROSW_EXPONENT = 5.0, -1.0 / 3.0
#: Rows of the work array of :func:`dopri5_period`: stages K1…K7, then y_new.
DOPRI5_WORK_ROWS = 8
#: Rows of the work array of :func:`rk4_period`: stages k1…k4, then the stage argument.
RK4_WORK_ROWS = 5


@njit(cache=True, error_model='numpy')
def _rms_scaled(v, y, y_new, rtol, atol):
    """Return the RMS of v / (atol + rtol·max(|y|, |y_new|)) (scipy's error norm)."""
    total = 0.0
    for i in range(v.size):
        scale = atol + rtol * max(abs(y[i]), abs(y_new[i]))
        total += (v[i] / scale) ** 2
    return np.sqrt(total / v.size)


@njit(cache=True, error_model='numpy')
def _initial_step(y, f0, tau, interval, rtol, atol, links, joints, y1, f1):
    """Return scipy's initial step for a 4th-order error estimate (select_initial_step)."""
    d0 = _rms_scaled(y, y, y, rtol, atol)
    d1 = _rms_scaled(f0, y, y, rtol, atol)
    h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
    h0 = min(h0, interval)
    for i in range(y.size):
        y1[i] = y[i] + h0 * f0[i]
    chain_derivative(y1, tau, links, joints, f1)
    for i in range(y.size):
        y1[i] = f1[i] - f0[i]
    d2 = _rms_scaled(y1, y, y, rtol, atol) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 5.0)
    return min(100.0 * h0, h1, interval)


@njit(cache=True, error_model='numpy')
def dopri5_period(x, tau, t0, dt, h_abs, rtol, atol, links, joints, work, out):
    """
    Integrate over [t0, t0 + dt] with adaptive Dormand–Prince 5(4); write the end into out.

    Local extrapolation (the 5th-order solution is kept), scipy RK45's RMS error norm with
    scale atol + rtol·max(|y|, |y_new|), and its controller (safety 0.9, factor in
    [0.2, 10], no growth right after a rejection). The last step is cut to end on t0 + dt.

    :param x: state at t0 (not modified)
    :param tau: motor torques held over the period [N·m]
    :param t0: start time [s] (only sets the smallest step, as in scipy)
    :param dt: period [s]
    :param h_abs: proposed first step [s]; 0 selects it as scipy does
    :param work: (:data:`DOPRI5_WORK_ROWS`, n) scratch array
    :param out: state at t0 + dt (normalised quaternions)
    :return: (status, next proposed step [s], right-hand-side evaluations)
    """
    n = x.size
    k1, k2, k3, k4, k5, k6, k7, y_new = (work[0], work[1], work[2], work[3], work[4],
                                         work[5], work[6], work[7])
    for i in range(n):
        out[i] = x[i]
    y = out
    chain_derivative(y, tau, links, joints, k1)
    nfev = 1
    if h_abs <= 0.0:
        h_abs = _initial_step(y, k1, tau, dt, rtol, atol, links, joints, y_new, k2)
        nfev += 1
    t = 0.0
    while t < dt:
        min_step = 10.0 * (np.nextafter(t0 + t, np.inf) - (t0 + t))
        rejected = False
        while True:
            if not h_abs >= min_step:  # also catches a NaN step from a NaN state
                return STEP_TOO_SMALL, h_abs, nfev
            t_new = t + h_abs
            if t_new > dt:
                t_new = dt
            h = t_new - t
            for i in range(n):
                y_new[i] = y[i] + h * _A21 * k1[i]
            chain_derivative(y_new, tau, links, joints, k2)
            for i in range(n):
                y_new[i] = y[i] + h * (_A31 * k1[i] + _A32 * k2[i])
            chain_derivative(y_new, tau, links, joints, k3)
            for i in range(n):
                y_new[i] = y[i] + h * (_A41 * k1[i] + _A42 * k2[i] + _A43 * k3[i])
            chain_derivative(y_new, tau, links, joints, k4)
            for i in range(n):
                y_new[i] = y[i] + h * (_A51 * k1[i] + _A52 * k2[i] + _A53 * k3[i]
                                       + _A54 * k4[i])
            chain_derivative(y_new, tau, links, joints, k5)
            for i in range(n):
                y_new[i] = y[i] + h * (_A61 * k1[i] + _A62 * k2[i] + _A63 * k3[i]
                                       + _A64 * k4[i] + _A65 * k5[i])
            chain_derivative(y_new, tau, links, joints, k6)
            for i in range(n):
                y_new[i] = y[i] + h * (_B1 * k1[i] + _B3 * k3[i] + _B4 * k4[i]
                                       + _B5 * k5[i] + _B6 * k6[i])
            chain_derivative(y_new, tau, links, joints, k7)
            nfev += 6
            total = 0.0
            for i in range(n):
                error = h * (_E1 * k1[i] + _E3 * k3[i] + _E4 * k4[i] + _E5 * k5[i]
                             + _E6 * k6[i] + _E7 * k7[i])
                scale = atol + rtol * max(abs(y[i]), abs(y_new[i]))
                total += (error / scale) ** 2
            error_norm = np.sqrt(total / n)
            if error_norm < 1.0:
                if error_norm == 0.0:
                    factor = _MAX_FACTOR
                else:
                    factor = min(_MAX_FACTOR, _SAFETY * error_norm ** _EXPONENT)
                if rejected:
                    factor = min(1.0, factor)
                h_abs *= factor
                break
            if np.isfinite(error_norm):
                h_abs *= max(_MIN_FACTOR, _SAFETY * error_norm ** _EXPONENT)
            else:
                h_abs *= _MIN_FACTOR
            rejected = True
        t = t_new
        for i in range(n):
            y[i] = y_new[i]
            k1[i] = k7[i]
    normalise_quaternions(out, joints.shape[0])
    for i in range(n):
        if not np.isfinite(out[i]):
            return NOT_FINITE, h_abs, nfev
    return OK, h_abs, nfev


@njit(cache=True, error_model='numpy')
def rk4_period(x, tau, dt, substeps, links, joints, work, out):
    """
    Integrate over one period of length dt [s] with ``substeps`` classic RK4 steps.

    :param x: state at the start (not modified)
    :param tau: motor torques held over the period [N·m]
    :param work: (:data:`RK4_WORK_ROWS`, n) scratch array
    :param out: state at the end (normalised quaternions)
    :return: (status, right-hand-side evaluations)
    """
    n = x.size
    k1, k2, k3, k4, arg = work[0], work[1], work[2], work[3], work[4]
    h = dt / substeps
    for i in range(n):
        out[i] = x[i]
    y = out
    for _ in range(substeps):
        chain_derivative(y, tau, links, joints, k1)
        for i in range(n):
            arg[i] = y[i] + 0.5 * h * k1[i]
        chain_derivative(arg, tau, links, joints, k2)
        for i in range(n):
            arg[i] = y[i] + 0.5 * h * k2[i]
        chain_derivative(arg, tau, links, joints, k3)
        for i in range(n):
            arg[i] = y[i] + h * k3[i]
        chain_derivative(arg, tau, links, joints, k4)
        for i in range(n):
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    normalise_quaternions(out, joints.shape[0])
    for i in range(n):
        if not np.isfinite(out[i]):
            return NOT_FINITE, 4 * substeps
    return OK, 4 * substeps


#: Entries of the settings array of :func:`integrate_period`.
SETTING_RTOL, SETTING_ATOL, SETTING_SUBSTEPS = 0, 1, 2
SETTINGS_SIZE = 3
#: Entries of the memory array :func:`integrate_period` carries from period to period
#: (zeros for a fresh start): the next proposed step of the adaptive methods [s] (0: none
#: yet); for ROSW whether it holds a Jacobian (1) and its time [s], and the step of its
#: iteration matrix [s] (0: none).
MEMORY_STEP, MEMORY_HAS_JACOBIAN, MEMORY_JACOBIAN_TIME, MEMORY_FACTOR_STEP = 0, 1, 2, 3
MEMORY_SIZE = 4


# ROS34PW2 (Rang & Angermann 2005): a Rosenbrock–W method of order 3, embedded order 2,
# 4 stages, L-stable and stiffly accurate. A W-method keeps its order with any matrix in
# place of the Jacobian, so one finite-difference Jacobian serves many steps: only the
# stability of the stiff modes needs it near the true one. Written in the transformed
# stage variables u_i = Σ_j γ_ij k_j (Hairer & Wanner, IV.7 (7.25)), so that no stage needs
# a Jacobian–vector product: (I/(hγ) − J) u_i = f(y + Σ a_ij u_j) + Σ (c_ij/h) u_j.
_ROSW_GAMMA = 4.3586652150845900e-01
_ROSW_ALPHA = np.array([[0.0, 0.0, 0.0, 0.0],
                        [8.7173304301691801e-01, 0.0, 0.0, 0.0],
                        [8.4457060015369423e-01, -1.1299064236484185e-01, 0.0, 0.0],
                        [0.0, 0.0, 1.0, 0.0]])
_ROSW_GAMMA_MATRIX = np.array([
    [_ROSW_GAMMA, 0.0, 0.0, 0.0],
    [-8.7173304301691801e-01, _ROSW_GAMMA, 0.0, 0.0],
    [-9.0338057013044082e-01, 5.4180672388095326e-02, _ROSW_GAMMA, 0.0],
    [2.4212380706095346e-01, -1.2232505839045147e+00, 5.4526025533510214e-01, _ROSW_GAMMA]])
_ROSW_B = np.array([2.4212380706095346e-01, -1.2232505839045147e+00,
                    1.5452602553351020e+00, _ROSW_GAMMA])
_ROSW_B_EMBEDDED = np.array([3.7810903145819369e-01, -9.6042292212423178e-02,
                             5.0000000000000000e-01, 2.1793326075422950e-01])
_GAMMA_INVERSE = np.linalg.inv(_ROSW_GAMMA_MATRIX)
#: Transformed tableau: stage arguments y + Σ a_ij u_j, stage terms Σ (c_ij / h) u_j,
#: solution y + Σ m_i u_i and its embedded companion y + Σ m̂_i u_i.
ROSW_A = _ROSW_ALPHA @ _GAMMA_INVERSE
ROSW_C = np.diag(1.0 / np.diag(_ROSW_GAMMA_MATRIX)) - _GAMMA_INVERSE
ROSW_M = _ROSW_B @ _GAMMA_INVERSE
ROSW_M_EMBEDDED = _ROSW_B_EMBEDDED @ _GAMMA_INVERSE
ROSW_STAGES = 4
#: Lifetime of a ROSW Jacobian [s of simulated time]: the stiff directions turn with the
#: links, a few degrees in this time at the paper's joint rates; a rejected step renews it
#: at once.
ROSW_JACOBIAN_LIFETIME = 0.05
#: Rows of the work array of :func:`rosw_period` besides its two n×n matrices: four stages,
#: the stage argument, f at the step start and y_new.
ROSW_VECTOR_ROWS = ROSW_STAGES + 3


def rosw_work_rows(state_size):
    """Return the rows of :func:`rosw_period`'s work array for a state of ``state_size``."""
    return ROSW_VECTOR_ROWS + 2 * state_size


@njit(cache=True, error_model='numpy')
def _jacobian(y, f0, tau, links, joints, shifted, f_shifted, jacobian):
    """Write the forward-difference Jacobian ∂f/∂x at y (f0 = f(y)) into ``jacobian``."""
    n = y.size
    for i in range(n):
        shifted[i] = y[i]
    for j in range(n):
        # √ε relative shift, at least √ε absolute: half the digits on either side.
        delta = 1.4901161193847656e-08 * max(1.0, abs(y[j]))
        shifted[j] = y[j] + delta
        delta = shifted[j] - y[j]
        chain_derivative(shifted, tau, links, joints, f_shifted)
        for i in range(n):
            jacobian[i, j] = (f_shifted[i] - f0[i]) / delta
        shifted[j] = y[j]


@njit(cache=True, error_model='numpy')
def _iteration_matrix(jacobian, h, inverse):
    """Write (I/(hγ) − J)⁻¹ into ``inverse``; return False if it is singular or not finite."""
    n = jacobian.shape[0]
    matrix = -jacobian.copy()
    for i in range(n):
        matrix[i, i] += 1.0 / (h * _ROSW_GAMMA)
    for i in range(n):
        for j in range(n):
            if not np.isfinite(matrix[i, j]):
                return False
    if abs(np.linalg.det(matrix)) == 0.0:
        return False
    inverse[:, :] = np.linalg.inv(matrix)
    return True


@njit(cache=True, error_model='numpy')
def rosw_period(x, tau, t0, dt, rtol, atol, links, joints, work, memory, out):
    """
    Integrate over [t0, t0 + dt] with the adaptive Rosenbrock–W method ROS34PW2.

    The Jacobian (forward differences, n right-hand sides) is kept for
    :data:`ROSW_JACOBIAN_LIFETIME` and renewed after a rejected step; the iteration matrix
    (I/(hγ) − J)⁻¹ is kept while the step size is unchanged, which is the whole period
    whenever one step covers it. Error norm and tolerances as in :func:`dopri5_period`
    (scipy's RMS norm); step factor 0.9·err^(−1/3) in [0.2, 5], no growth right after a
    rejection. The rest of the period is split into equal steps no longer than the
    proposed one, so that they end on t0 + dt and share one iteration matrix.

    :param x: state at t0 (not modified)
    :param tau: motor torques held over the period [N·m]
    :param t0: start time [s]; :param dt: period [s]
    :param work: (:func:`rosw_work_rows` (n), n) scratch array; its last 2n rows keep the
        Jacobian and the iteration matrix from period to period
    :param memory: :data:`MEMORY_SIZE` entries carried from period to period (zeros for a
        fresh start)
    :param out: state at t0 + dt (normalised quaternions)
    :return: (status, right-hand-side evaluations)
    """
    n = x.size
    stages = work[:ROSW_STAGES]
    arg, f0, y_new = work[ROSW_STAGES], work[ROSW_STAGES + 1], work[ROSW_STAGES + 2]
    jacobian = work[ROSW_VECTOR_ROWS:ROSW_VECTOR_ROWS + n]
    inverse = work[ROSW_VECTOR_ROWS + n:ROSW_VECTOR_ROWS + 2 * n]
    for i in range(n):
        out[i] = x[i]
    y = out
    chain_derivative(y, tau, links, joints, f0)
    nfev = 1
    h_abs = memory[MEMORY_STEP]
    if h_abs <= 0.0:
        h_abs = _initial_step(y, f0, tau, dt, rtol, atol, links, joints, y_new, arg)
        nfev += 1
    t = 0.0
    fresh = False
    while t < dt:
        min_step = 10.0 * (np.nextafter(t0 + t, np.inf) - (t0 + t))
        rejected = False
        while True:
            if not h_abs >= min_step:
                return STEP_TOO_SMALL, nfev
            # Equal steps to the period's end: the step, and so the iteration matrix, stays
            # the same from step to step and from period to period.
            steps_left = math.ceil((dt - t) / h_abs)
            h = (dt - t) / steps_left
            t_new = dt if steps_left == 1 else t + h
            stale = memory[MEMORY_HAS_JACOBIAN] == 0.0 or not (
                0.0 <= t0 + t - memory[MEMORY_JACOBIAN_TIME] < ROSW_JACOBIAN_LIFETIME)
            if stale or (rejected and not fresh):
                _jacobian(y, f0, tau, links, joints, arg, y_new, jacobian)
                nfev += n
                memory[MEMORY_HAS_JACOBIAN] = 1.0
                memory[MEMORY_JACOBIAN_TIME] = t0 + t
                memory[MEMORY_FACTOR_STEP] = 0.0
                fresh = True
            if memory[MEMORY_FACTOR_STEP] != h:
                if not _iteration_matrix(jacobian, h, inverse):
                    return NOT_FINITE, nfev
                memory[MEMORY_FACTOR_STEP] = h
            for stage in range(ROSW_STAGES):
                if stage == 0:
                    for i in range(n):
                        arg[i] = f0[i]
                else:
                    for i in range(n):
                        value = y[i]
                        for j in range(stage):
                            value += ROSW_A[stage, j] * stages[j, i]
                        y_new[i] = value
                    chain_derivative(y_new, tau, links, joints, arg)
                    nfev += 1
                    for i in range(n):
                        value = arg[i]
                        for j in range(stage):
                            value += ROSW_C[stage, j] / h * stages[j, i]
                        arg[i] = value
                current = stages[stage]
                for i in range(n):
                    value = 0.0
                    for j in range(n):
                        value += inverse[i, j] * arg[j]
                    current[i] = value
            total = 0.0
            for i in range(n):
                solution = y[i]
                embedded = y[i]
                for j in range(ROSW_STAGES):
                    solution += ROSW_M[j] * stages[j, i]
                    embedded += ROSW_M_EMBEDDED[j] * stages[j, i]
                y_new[i] = solution
                scale = atol + rtol * max(abs(y[i]), abs(solution))
                total += ((solution - embedded) / scale) ** 2
            error_norm = np.sqrt(total / n)
            if error_norm < 1.0:
                if error_norm == 0.0:
                    factor = _ROSW_MAX_FACTOR
                else:
                    factor = min(_ROSW_MAX_FACTOR, _SAFETY * error_norm ** _ROSW_EXPONENT)
                if rejected:
                    factor = min(1.0, factor)
                h_abs = h * factor
                break
            if np.isfinite(error_norm):
                h_abs = h * max(_MIN_FACTOR, _SAFETY * error_norm ** _ROSW_EXPONENT)
            else:
                h_abs = h * _MIN_FACTOR
            rejected = True
        t = t_new
        for i in range(n):
            y[i] = y_new[i]
        if t < dt:
            chain_derivative(y, tau, links, joints, f0)
            nfev += 1
    memory[MEMORY_STEP] = h_abs
    normalise_quaternions(out, joints.shape[0])
    for i in range(n):
        if not np.isfinite(out[i]):
            return NOT_FINITE, nfev
    return OK, nfev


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


class NonFiniteStateError(RuntimeError):
    """The integrated state became NaN or infinite; the model parameters are unphysical."""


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
            raise self._failure(t0, solution.message)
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
            raise self._failure(t0, _MESSAGES[status])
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

    @staticmethod
    def _failure(t0, message):
        return NonFiniteStateError(
            f'integration failed at t = {t0:.6f} s ({message}); the state is not '
            'finite: check the model parameters (stiffness, damping, masses)')

    def reset(self):
        """Forget the step-size history (a new run starts with a fresh initial step)."""
        self._next_step = None
        self._workspaces.clear()
