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
The Rosenbrock–W method ROS34PW2 (ROSW) over one control period (no ROS).

Linearly implicit, so the stiff tilt dampers do not bound its step.
"""

import math

from numba import njit
import numpy as np

from .step_control import (end_status, initial_step, MEMORY_FACTOR_STEP, MEMORY_HAS_JACOBIAN,
                           MEMORY_JACOBIAN_TIME, MEMORY_STEP, NOT_FINITE, step_factor,
                           STEP_TOO_SMALL)
from ..model.chain import chain_derivative
from ..model.rigid_link import STATE_SIZE

# The same for the Rosenbrock–W pair: its error estimate is O(h³).
ROSW_MAX_FACTOR, ROSW_EXPONENT = 5.0, -1.0 / 3.0

# ROS34PW2 (Rang & Angermann 2005): a Rosenbrock–W method of order 3, embedded order 2,
# 4 stages, L-stable and stiffly accurate. A W-method keeps its order with any matrix in
# place of the Jacobian, so one finite-difference Jacobian serves many steps: only the
# stability of the stiff modes needs it near the true one. Written in the transformed
# stage variables u_i = Σ_j γ_ij k_j (Hairer & Wanner, IV.7 (7.25)), so that no stage needs
# a Jacobian–vector product: (I/(hγ) − J) u_i = f(y + Σ a_ij u_j) + Σ (c_ij/h) u_j.
ROSW_GAMMA = 4.3586652150845900e-01
_ROSW_ALPHA = np.array([[0.0, 0.0, 0.0, 0.0],
                        [8.7173304301691801e-01, 0.0, 0.0, 0.0],
                        [8.4457060015369423e-01, -1.1299064236484185e-01, 0.0, 0.0],
                        [0.0, 0.0, 1.0, 0.0]])
_ROSW_GAMMA_MATRIX = np.array([
    [ROSW_GAMMA, 0.0, 0.0, 0.0],
    [-8.7173304301691801e-01, ROSW_GAMMA, 0.0, 0.0],
    [-9.0338057013044082e-01, 5.4180672388095326e-02, ROSW_GAMMA, 0.0],
    [2.4212380706095346e-01, -1.2232505839045147e+00, 5.4526025533510214e-01, ROSW_GAMMA]])
_ROSW_B = np.array([2.4212380706095346e-01, -1.2232505839045147e+00,
                    1.5452602553351020e+00, ROSW_GAMMA])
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
#: A ROSW Jacobian is renewed once it is this old [s of simulated time], or once a link has
#: turned by :data:`ROSW_JACOBIAN_TURN` [rad] since: the stiff tilt directions turn with
#: the links, and a Jacobian that has lost them keeps the method stable only with shorter
#: steps (joint 2 spinning at 40 rad/s: 0.08 ms steps on age alone, about 0.3 ms with the
#: turn, 16 right-hand sides per period against DOPRI5's 43). A rejected step renews it at
#: once.
ROSW_JACOBIAN_LIFETIME = 0.05
ROSW_JACOBIAN_TURN = 0.2
#: Rows of the work array of :func:`rosw_period` besides its two n×n matrices: four stages,
#: the stage argument, f at the step start, y_new and the state of the Jacobian.
ROSW_VECTOR_ROWS = ROSW_STAGES + 4


@njit(cache=True, error_model='numpy')
def _largest_turn(y, y_then, n_links):
    """Return the largest rotation of a link between states ``y_then`` and ``y`` [rad]."""
    largest = 0.0
    for i in range(n_links):
        start = STATE_SIZE * i + 3
        dot = 0.0
        for k in range(4):
            dot += y[start + k] * y_then[start + k]
        largest = max(largest, 2.0 * math.acos(min(abs(dot), 1.0)))
    return largest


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
        matrix[i, i] += 1.0 / (h * ROSW_GAMMA)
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
    :data:`ROSW_JACOBIAN_LIFETIME` or until a link has turned by :data:`ROSW_JACOBIAN_TURN`,
    and renewed after a rejected step; the iteration matrix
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
    arg, f0, y_new, y_jacobian = (work[ROSW_STAGES], work[ROSW_STAGES + 1],
                                  work[ROSW_STAGES + 2], work[ROSW_STAGES + 3])
    jacobian = work[ROSW_VECTOR_ROWS:ROSW_VECTOR_ROWS + n]
    inverse = work[ROSW_VECTOR_ROWS + n:ROSW_VECTOR_ROWS + 2 * n]
    for i in range(n):
        out[i] = x[i]
    y = out
    chain_derivative(y, tau, links, joints, f0)
    nfev = 1
    h_abs = memory[MEMORY_STEP]
    if h_abs <= 0.0:
        h_abs = initial_step(y, f0, tau, dt, rtol, atol, links, joints, y_new, arg)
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
                0.0 <= t0 + t - memory[MEMORY_JACOBIAN_TIME] < ROSW_JACOBIAN_LIFETIME) or (
                _largest_turn(y, y_jacobian, joints.shape[0]) > ROSW_JACOBIAN_TURN)
            if stale or (rejected and not fresh):
                _jacobian(y, f0, tau, links, joints, arg, y_new, jacobian)
                nfev += n
                for i in range(n):
                    y_jacobian[i] = y[i]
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
            h_abs = h * step_factor(error_norm, rejected, ROSW_MAX_FACTOR, ROSW_EXPONENT)
            if error_norm < 1.0:
                break
            rejected = True
        t = t_new
        for i in range(n):
            y[i] = y_new[i]
        if t < dt:
            chain_derivative(y, tau, links, joints, f0)
            nfev += 1
    memory[MEMORY_STEP] = h_abs
    return end_status(out, joints.shape[0]), nfev
