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
The offline PID closed loop of a whole run inside one numba-compiled call (no ROS).

:func:`planar2dof_sim.closed_loop.run` comes here when it can: a compiled integrator
method, the PIDs (no user controller) and no progress callback. Per control instant t_k
the kernel does what the Python loop does, with the same compiled kernels in the same
order: the joint angles of the state (:func:`~planar2dof_sim.model.chain.
chain_joint_angles`), one :func:`~planar2dof_sim.pid_law.pid_update` per joint on the
joint state ``command_delay`` periods old, and the plant over [t_k, t_k + dt)
(:func:`~planar2dof_sim.integrator.integrate_period`, the plant's own workspace); so the
two loops give bit-identical records, and a run costs no Python per period.

numba caches this kernel with the machine code of everything it calls, checked against
this file only: ``scripts/setup.sh`` drops the caches when any compiled source changes.
"""

from numba import njit
import numpy as np

from .integrator import compiled_failure, integrate_period, OK
from .model.chain import chain_joint_angles
from .pid_law import pid_update


@njit(cache=True, error_model='numpy')
def pid_loop(times, dt, q_des, qd_des, delay, laws, links, joints, method, settings, work,
             memory, states, q, qd, tau):
    """
    Run the PID closed loop over every control instant; return (status, last step).

    Arrays are indexed [k] or [k, joint], k = 0 … N, as in a
    :class:`~planar2dof_sim.closed_loop.RunRecord`.

    :param times: t_k = k·dt [s]; :param dt: control period [s]
    :param q_des: setpoint angles [rad]; :param qd_des: setpoint rates [rad/s]
    :param delay: measurement delay of the controllers [control periods]
    :param laws: one :mod:`~planar2dof_sim.pid_law` row per joint, stepped in place
    :param links: the chain's link parameters; :param joints: its joint parameters
    :param method: the method code of the plant's
        :class:`~planar2dof_sim.integrator.PeriodWorkspace`
    :param settings: its settings; :param work: its scratch rows
    :param memory: what it carries from period to period (updated)
    :param states: the state of every instant; row 0 (the initial state) is read, the
        others written
    :param q: joint angles [rad]; :param qd: joint rates [rad/s] (written)
    :param tau: efforts computed at t_k and held over [t_k, t_k + dt) [N·m] (written)
    :return: (:data:`~planar2dof_sim.integrator.OK`, N), or the integrator's failure status
        and the step k whose period failed (rows after k are not written)
    """
    n_steps = times.size - 1
    for k in range(n_steps + 1):
        chain_joint_angles(states[k], links, q[k], qd[k])
        # Before t = delay·dt a delayed sensor still shows the initial state (k = 0).
        seen = max(k - delay, 0)
        for j in range(laws.shape[0]):
            tau[k, j] = pid_update(laws[j], q_des[k, j], qd_des[k, j], q[seen, j], qd[seen, j])
        if k < n_steps:
            status, _ = integrate_period(method, states[k], tau[k], times[k], dt, settings,
                                         links, joints, work, memory, states[k + 1])
            if status != OK:
                return status, k
    return OK, n_steps


def run_pid_loop(chain, integrator, controllers, x, dt, times, q_des, qd_des, command_delay):
    """
    Run the PID closed loop compiled and return (states, q, qd, tau) of every instant.

    :param chain: the :class:`~planar2dof_sim.model.chain.SerialChain`
    :param integrator: its :class:`~planar2dof_sim.integrator.PlantIntegrator`, of a
        compiled method
    :param controllers: one :class:`~planar2dof_sim.pid.PidController` per joint (their own
        state is left alone: the loop steps copies)
    :param x: initial state
    :param dt: control period [s]
    :param times: t_k = k·dt [s], shape (N + 1,)
    :param q_des: setpoint angles [rad]; :param qd_des: setpoint rates [rad/s], (N + 1, n)
    :param command_delay: measurement delay [control periods], an integer >= 0
    :return: (states (N + 1, state_size), q [rad], q̇ [rad/s], τ [N·m], each (N + 1, n))
    :raises NonFiniteStateError: where the Python loop raises it, with its message
    """
    states = np.empty((times.size, chain.state_size))
    states[0] = chain.checked_state(x)
    q, qd, tau = (np.empty((times.size, chain.n_links)) for _ in range(3))
    space = integrator.workspace(dt)
    # C-contiguous float64, the one layout the cached kernel is compiled for.
    times, q_des, qd_des = (np.ascontiguousarray(a, dtype=np.float64)
                            for a in (times, q_des, qd_des))
    status, step = pid_loop(
        times, dt, q_des, qd_des, command_delay, np.array([c.packed() for c in controllers]),
        chain.link_parameters, chain.joint_parameters, space.method, space.settings,
        space.work, space.memory, states, q, qd, tau)
    if status != OK:
        # PlantIntegrator.step's error, so both loops fail with the same message.
        raise compiled_failure(times[step], status)
    return states, q, qd, tau
