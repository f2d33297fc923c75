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
The explicit compiled methods, DOPRI5 and RK4 (no ROS).

Adaptive Dormand–Prince 5(4) and classic fixed-step Runge–Kutta, each over one control
period in one numba-compiled call.
"""

from numba import njit
import numpy as np

from .step_control import (end_status, EXPONENT, initial_step, MAX_FACTOR, step_factor,
                           STEP_TOO_SMALL)
from ..model.chain import chain_derivative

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
#: Rows of the work array of :func:`dopri5_period`: stages K1…K7, then y_new.
DOPRI5_WORK_ROWS = 8
#: Rows of the work array of :func:`rk4_period`: stages k1…k4, then the stage argument.
RK4_WORK_ROWS = 5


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
        h_abs = initial_step(y, k1, tau, dt, rtol, atol, links, joints, y_new, k2)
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
            h_abs *= step_factor(error_norm, rejected, MAX_FACTOR, EXPONENT)
            if error_norm < 1.0:
                break
            rejected = True
        t = t_new
        for i in range(n):
            y[i] = y_new[i]
            k1[i] = k7[i]
    return end_status(out, joints.shape[0]), h_abs, nfev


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
    return end_status(out, joints.shape[0]), 4 * substeps
