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
One step of one joint's PID law, numba-compiled (no ROS).

The law itself is documented in :mod:`planar2dof_sim.pid`; :class:`~planar2dof_sim.pid.
PidController` (the ROS pid node's and the Python loop's) and the compiled closed loop
(:mod:`planar2dof_sim.compiled_loop`) both step it through :func:`pid_update`, so the two
run the same floating-point operations in the same order.

A joint's law is one float64 row of :data:`LAW_SIZE` entries: the coefficients
(:data:`KP` … :data:`ANTI_WINDUP`, written by ``PidController.set_gains``), then from
:data:`STATE` on what an update changes: the integral term and the filtered rate error it
carries to the next step, and the last update's diagnostics.
"""

from numba import njit

#: Anti-windup strategies as the codes the row holds at :data:`ANTI_WINDUP`.
CLAMP, BACK_CALCULATION, NO_ANTI_WINDUP = 0, 1, 2
ANTI_WINDUP_CODES = {'clamp': CLAMP, 'back_calculation': BACK_CALCULATION,
                     'none': NO_ANTI_WINDUP}

#: Coefficients: Kp [N·m/rad], Ki·dt [N·m/rad], Kd [N·m·s/rad], the filter pole
#: a = exp(−dt/τ) (0: no filter), the effort limit [N·m], the tracking gain dt/Tt and the
#: anti-windup code.
KP, KI_DT, KD, FILTER_POLE, LIMIT, TRACKING_GAIN, ANTI_WINDUP = range(7)
#: The integral term I [N·m] and the filtered rate error ė_f [rad/s] carried between steps.
INTEGRAL, RATE_ERROR = 7, 8
#: The last update's P, I and D terms, unsaturated output [N·m] and saturated flag (1.0).
P_TERM, I_TERM, D_TERM, UNSATURATED, SATURATED = 9, 10, 11, 12, 13
#: First entry an update changes (``reset`` zeroes the row from here).
STATE = INTEGRAL
LAW_SIZE = 14


# One signature only: Python ints and numpy scalars are converted to float64 on the way in,
# so a caller's argument types never compile a variant with other arithmetic.
@njit('float64(float64[::1], float64, float64, float64, float64)', cache=True,
      error_model='numpy')
def pid_update(law, q_des, qd_des, q, qd):
    """
    Advance one joint's law by one period; return the effort saturated to ±limit [N·m].

    :param law: the joint's :data:`LAW_SIZE` row; its state and diagnostics are updated
    :param q_des: position setpoint [rad]; :param qd_des: rate setpoint [rad/s]
    :param q: measured position [rad]; :param qd: measured rate [rad/s]
    """
    error = q_des - q
    pole = law[FILTER_POLE]
    rate_error = pole * law[RATE_ERROR] + (1.0 - pole) * (qd_des - qd)

    p_term = law[KP] * error
    i_term = law[INTEGRAL]
    d_term = law[KD] * rate_error
    unsaturated = p_term + i_term + d_term
    limit = law[LIMIT]
    if unsaturated > limit:
        output = limit
    elif unsaturated < -limit:
        output = -limit
    else:
        output = unsaturated
    saturated = output != unsaturated

    ki_dt = law[KI_DT]
    # Without this guard back-calculation alone would turn a saturated PD controller's
    # excess into a persistent offset that no integral gain ever unwinds.
    if ki_dt > 0.0:
        anti_windup = law[ANTI_WINDUP]
        if anti_windup == CLAMP:
            if not (saturated and error * unsaturated > 0.0):
                law[INTEGRAL] = min(max(i_term + ki_dt * error, -limit), limit)
        elif anti_windup == BACK_CALCULATION:
            law[INTEGRAL] = (i_term + ki_dt * error
                             + law[TRACKING_GAIN] * (output - unsaturated))
        else:
            law[INTEGRAL] = i_term + ki_dt * error
    law[RATE_ERROR] = rate_error

    law[P_TERM] = p_term
    law[I_TERM] = i_term
    law[D_TERM] = d_term
    law[UNSATURATED] = unsaturated
    law[SATURATED] = 1.0 if saturated else 0.0
    return output
