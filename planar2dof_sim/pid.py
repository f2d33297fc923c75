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
Scalar PID law for one joint of the planar two-link arm.

Per joint and control step *k* (fixed period ``dt``)::

    e[k]   = q_des[k] - q[k]                                   [rad]
    ė[k]   = qd_des[k] - qd[k]                                 [rad/s]
    ė_f[k] = a·ė_f[k-1] + (1 - a)·ė[k],   a = exp(-dt/τ)       (a = 0 when τ = 0)
    u[k]   = Kp·e[k] + I[k] + Kd·ė_f[k]                        [N·m]
    u_sat  = min(max(u[k], -effort_limit), effort_limit)

The derivative acts on the rate error built from the measured joint rate and the
setpoint rate, never on a numerical difference of ``e``: a jump of the position setpoint
(or a via point) moves only the P term, so there is no derivative kick.

The low-pass on ``ė`` is the step-invariant (zero-order-hold) discretisation of
``τ·ẏ + y = ė``, fed with the current sample so that the filter adds no extra period of
delay.

``I[k]`` is the integral term ``Ki·∫e dt`` itself, stored in torque units [N·m] so that a
change of ``ki`` is bumpless. It is advanced by forward Euler *after* the output has been
computed, so ``I[k]`` contains ``e[0] … e[k-1]`` and the output at step *k* depends on
``e[k]`` only through the P and D terms. Anti-windup strategies:

``'clamp'``
    conditional integration: the integral is frozen on a step where the unsaturated
    output is beyond the limit and ``e`` has the sign of that saturation; the integral term
    is also kept within ``±effort_limit``.
``'back_calculation'``
    ``I[k+1] = I[k] + dt·(Ki·e[k] + (u_sat[k] - u[k])/Tt)`` with the tracking time
    constant ``Tt``.
``'none'``
    plain integration, for comparison.

With ``ki = 0`` the integral term is held whatever the strategy.

The arithmetic is one numba-compiled kernel, :func:`planar2dof_sim.pid_law.pid_update`,
which :class:`PidController` calls and the compiled closed loop calls in its place.

No ROS import: the ranges in :data:`GAIN_FIELDS`, the parameter schema's, are the single
source for both :meth:`PidGains.validate` and the ROS parameter descriptors.
"""

from dataclasses import dataclass, KW_ONLY, replace
import math
from types import MappingProxyType

import numpy as np

from . import pid_law
from .params import ParamSpec, SCHEMA

ANTI_WINDUP_STRATEGIES = SCHEMA['pid.anti_windup'].choices


class PidParameterError(ValueError):
    """A PID gain or the control period is outside its accepted range."""


#: Range, unit and description of every :class:`PidGains` field, in declaration order:
#: the schema's ``pid.*`` entries (:data:`planar2dof_sim.params.SCHEMA`), for one joint.
GAIN_FIELDS = MappingProxyType({
    name[len('pid.'):]: replace(spec, name=name[len('pid.'):], default=None, per=None)
    for name, spec in SCHEMA.items() if name.startswith('pid.')})

#: Range of the control period passed to :class:`PidController`.
DT_FIELD = ParamSpec('dt', None, 's', 'fixed control period', minimum=0.0,
                     minimum_inclusive=False)


@dataclass(frozen=True)
class PidGains:
    """
    Gains and limits of one joint's PID controller.

    Frozen, so a controller's cached coefficients cannot go stale behind its back; use
    :func:`dataclasses.replace` and :meth:`PidController.set_gains` to change them. The
    fields after ``kd`` are keyword-only because ``effort_limit`` has no sensible default.
    Ranges are in :data:`GAIN_FIELDS`.

    :param kp: proportional gain [N·m/rad]
    :param ki: integral gain [N·m/(rad·s)]
    :param kd: derivative gain [N·m·s/rad]
    :param derivative_filter_tau: time constant of the low-pass on the rate error [s];
        0 disables the filter
    :param effort_limit: output saturation ±effort_limit [N·m]; finite, > 0
    :param anti_windup: ``'clamp'``, ``'back_calculation'`` or ``'none'``
    :param tracking_time_constant: back-calculation tracking time constant Tt [s]
    """

    kp: float
    ki: float
    kd: float
    _: KW_ONLY
    derivative_filter_tau: float = 0.0
    effort_limit: float
    anti_windup: str = 'clamp'
    tracking_time_constant: float = 0.1

    def validate(self) -> None:
        """
        Check every field against :data:`GAIN_FIELDS`.

        :raises PidParameterError: for the first field out of range, naming it, its value
            and the accepted range
        """
        for name, spec in GAIN_FIELDS.items():
            spec.check(getattr(self, name), PidParameterError)


class PidController:
    """
    PID controller of one joint, stepped at a fixed period.

    The arithmetic is :func:`~planar2dof_sim.pid_law.pid_update`'s, on the law's row that
    this object owns (:meth:`packed` hands a copy to compiled callers).

    :param gains: gains and limits; validated here
    :param dt: control period [s]; finite, > 0
    :raises PidParameterError: if ``gains`` or ``dt`` is out of range, or if
        ``anti_windup = 'back_calculation'`` with ``tracking_time_constant < dt``
    """

    def __init__(self, gains: PidGains, dt: float) -> None:
        """Validate ``dt`` and ``gains`` and start from zero integral and filter state."""
        DT_FIELD.check(dt, PidParameterError)
        self._dt = float(dt)
        self._law = np.zeros(pid_law.LAW_SIZE)
        self.set_gains(gains)

    def set_gains(self, gains: PidGains) -> None:
        """
        Replace the gains without resetting the controller.

        The integral is stored as the integral term Ki·∫e [N·m], so a change of ``ki``
        changes only its future slope, not its value: the output does not jump. Setting
        ``ki`` to 0 therefore holds the accumulated term; :meth:`reset` drops it. With
        ``'clamp'`` the held term is brought within the new ``±effort_limit``.

        Back-calculation requires ``tracking_time_constant >= dt``: the forward-Euler
        tracking step removes a fraction dt/Tt of the excess per period, which overshoots
        for dt/Tt > 1 and diverges for dt/Tt > 2.

        :param gains: new gains and limits
        :raises PidParameterError: if ``gains`` is out of range; nothing is changed then
        """
        gains.validate()
        if gains.anti_windup == 'back_calculation' and gains.tracking_time_constant < self._dt:
            raise PidParameterError(
                f'tracking_time_constant = {gains.tracking_time_constant!r} is out of range: '
                f'must be >= dt = {self._dt!r} [s] with anti_windup = {gains.anti_windup!r}')
        self._gains = gains
        law = self._law
        law[pid_law.KP] = gains.kp
        law[pid_law.KI_DT] = gains.ki * self._dt
        law[pid_law.KD] = gains.kd
        tau = gains.derivative_filter_tau
        law[pid_law.FILTER_POLE] = math.exp(-self._dt / tau) if tau > 0.0 else 0.0
        law[pid_law.LIMIT] = gains.effort_limit
        law[pid_law.TRACKING_GAIN] = self._dt / gains.tracking_time_constant
        law[pid_law.ANTI_WINDUP] = pid_law.ANTI_WINDUP_CODES[gains.anti_windup]
        if gains.anti_windup == 'clamp':
            limit = law[pid_law.LIMIT]
            law[pid_law.INTEGRAL] = min(max(law[pid_law.INTEGRAL], -limit), limit)

    def reset(self) -> None:
        """Zero the integral and derivative-filter state and the last-update diagnostics."""
        self._law[pid_law.STATE:] = 0.0

    def update(self, q_des: float, qd_des: float, q: float, qd: float) -> float:
        """
        Advance the controller by one period and return the joint effort.

        :param q_des: position setpoint [rad]
        :param qd_des: rate setpoint [rad/s]
        :param q: measured position [rad]
        :param qd: measured rate [rad/s]
        :return: effort saturated to ±effort_limit [N·m]
        :raises ValueError: naming the first non-finite argument; the state is unchanged
        """
        isfinite = math.isfinite
        if not (isfinite(q_des) and isfinite(qd_des) and isfinite(q) and isfinite(qd)):
            for name, value in (('q_des', q_des), ('qd_des', qd_des), ('q', q), ('qd', qd)):
                if not isfinite(value):
                    raise ValueError(f'{name} = {value!r} is not finite')
        return pid_law.pid_update(self._law, q_des, qd_des, q, qd)

    def packed(self) -> np.ndarray:
        """
        Return a copy of the law's row, coefficients and state (:mod:`~planar2dof_sim.pid_law`).

        What a compiled caller steps with :func:`~planar2dof_sim.pid_law.pid_update` in this
        controller's place; the copy leaves this controller's state alone.
        """
        return self._law.copy()

    @property
    def gains(self) -> PidGains:
        """Gains in use (read-only; change them with :meth:`set_gains`)."""
        return self._gains

    @property
    def p_term(self) -> float:
        """Proportional term Kp·e of the last update [N·m]."""
        return float(self._law[pid_law.P_TERM])

    @property
    def i_term(self) -> float:
        """Integral term of the last update, from e up to the previous step [N·m]."""
        return float(self._law[pid_law.I_TERM])

    @property
    def d_term(self) -> float:
        """D term Kd·ė_f of the last update, on the filtered rate error [N·m]."""
        return float(self._law[pid_law.D_TERM])

    @property
    def unsaturated_output(self) -> float:
        """Sum of the P, I and D terms of the last update, before saturation [N·m]."""
        return float(self._law[pid_law.UNSATURATED])

    @property
    def saturated(self) -> bool:
        """Whether the last update's output was clipped to ±effort_limit."""
        return bool(self._law[pid_law.SATURATED])
