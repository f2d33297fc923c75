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
What the compiled adaptive methods share (no ROS).

Status codes, scipy's error norm and initial step, the step-size controller's constants, and
the memory one period leaves the next.
"""

from numba import njit
import numpy as np

from ..model.chain import chain_derivative, normalise_quaternions

#: Status codes of the compiled period integrators.
OK, STEP_TOO_SMALL, NOT_FINITE = 0, 1, 2
MESSAGES = {STEP_TOO_SMALL: 'Required step size is less than spacing between numbers.',
            NOT_FINITE: 'the state became NaN or infinite'}

# scipy's step-size controller: factor = SAFETY · err^(−1/5), clipped to [MIN, MAX].
SAFETY, MIN_FACTOR, MAX_FACTOR, EXPONENT = 0.9, 0.2, 10.0, -1.0 / 5.0

#: Entries of the memory array :func:`integrate_period` carries from period to period
#: (zeros for a fresh start): the next proposed step of the adaptive methods [s] (0: none
#: yet); for ROSW whether it holds a Jacobian (1) and its time [s], and the step of its
#: iteration matrix [s] (0: none).
MEMORY_STEP, MEMORY_HAS_JACOBIAN, MEMORY_JACOBIAN_TIME, MEMORY_FACTOR_STEP = 0, 1, 2, 3
MEMORY_SIZE = 4


@njit(cache=True, error_model='numpy')
def end_status(out, n_links):
    """
    Finish a period's end state in place: normalise its quaternions; return its status.

    :param out: the state at the period's end
    :param n_links: links of the chain (one quaternion each)
    :return: OK, or NOT_FINITE when an entry is NaN or infinite
    """
    normalise_quaternions(out, n_links)
    for i in range(out.size):
        if not np.isfinite(out[i]):
            return NOT_FINITE
    return OK


@njit(cache=True, error_model='numpy')
def step_factor(error_norm, rejected, max_factor, exponent):
    """
    Return the factor on the step after a step with RMS error ``error_norm`` (scipy's rule).

    Accepted (error_norm < 1): SAFETY·err^exponent up to ``max_factor`` (``max_factor`` for
    a zero error), no growth right after a rejection. Rejected: the same, down to
    MIN_FACTOR, and MIN_FACTOR for a non-finite error.

    :param rejected: whether a step of this period was rejected before this one
    :param exponent: −1/(order of the error estimate + 1)
    """
    if error_norm < 1.0:
        if error_norm == 0.0:
            factor = max_factor
        else:
            factor = min(max_factor, SAFETY * error_norm ** exponent)
        return min(1.0, factor) if rejected else factor
    if np.isfinite(error_norm):
        return max(MIN_FACTOR, SAFETY * error_norm ** exponent)
    return MIN_FACTOR


@njit(cache=True, error_model='numpy')
def rms_scaled(v, y, y_new, rtol, atol):
    """Return the RMS of v / (atol + rtol·max(|y|, |y_new|)) (scipy's error norm)."""
    total = 0.0
    for i in range(v.size):
        scale = atol + rtol * max(abs(y[i]), abs(y_new[i]))
        total += (v[i] / scale) ** 2
    return np.sqrt(total / v.size)


@njit(cache=True, error_model='numpy')
def initial_step(y, f0, tau, interval, rtol, atol, links, joints, y1, f1):
    """Return scipy's initial step for a 4th-order error estimate (select_initial_step)."""
    d0 = rms_scaled(y, y, y, rtol, atol)
    d1 = rms_scaled(f0, y, y, rtol, atol)
    h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
    h0 = min(h0, interval)
    for i in range(y.size):
        y1[i] = y[i] + h0 * f0[i]
    chain_derivative(y1, tau, links, joints, f1)
    for i in range(y.size):
        y1[i] = f1[i] - f0[i]
    d2 = rms_scaled(y1, y, y, rtol, atol) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 5.0)
    return min(100.0 * h0, h1, interval)
