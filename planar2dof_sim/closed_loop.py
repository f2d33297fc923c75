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
The closed loop of the paper, in one process: trajectory → PID per joint → plant (no ROS).

Control runs at a fixed period dt with a zero-order hold, exactly as in the ROS lockstep
loop: at t_k = k·dt the controllers read the joint state and the setpoint for t_k, and the
plant integrates over [t_k, t_k + dt) with those efforts held.

``command_delay`` N models the late commands of the realtime mode as a pure measurement
delay of N·dt: the controllers at t_k read the joint state of t_(k−N) (the initial state
while k < N), with the setpoint of t_k.

``controller`` puts a user's control law in place of the PIDs (as ``launch.sh --controller
none`` does for a user's node): the loop is the same, and its efforts are saturated at
``pid.effort_limit`` as the plant saturates commands.
"""

from dataclasses import dataclass
from numbers import Integral

import numpy as np

from . import params
from .assembly import build_controllers, build_plant, build_trajectory, step_count
from .compiled_loop import run_pid_loop
from .integrator import COMPILED_METHODS
from .metrics import tracking_errors
from .model.chain import TOTAL_END_EFFECTOR, TOTAL_GRAVITY, TOTAL_KINETIC, TOTAL_SPRING


@dataclass
class RunRecord:
    """
    One row per control instant t_k, k = 0 … N (arrays indexed [k] or [k, joint]).

    :ivar t: time [s]; :ivar q: joint angles [rad]; :ivar qd: joint rates [rad/s]
    :ivar tau: efforts computed at t_k and held over [t_k, t_k + dt) [N·m]
    :ivar q_des: setpoint angles [rad]; :ivar qd_des: setpoint rates [rad/s]
    :ivar end_effector: tip of the last link, world frame [m]
    :ivar stored_energy: kinetic + spring + gravity [J]
    :ivar actuator_work: [J]; :ivar dissipated_energy: [J]
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    tau: np.ndarray
    q_des: np.ndarray
    qd_des: np.ndarray
    end_effector: np.ndarray
    stored_energy: np.ndarray
    actuator_work: np.ndarray
    dissipated_energy: np.ndarray

    def tracking_error(self):
        """Return (max |e|, RMS e) per joint [rad], e = q_des − q over the run."""
        return tracking_errors(self.q_des, self.q)

    def energy_residual(self):
        """
        Return the relative energy-balance residual at the end of the run.

        (ΔE_stored − (W_actuator − E_dissipated)) divided by the largest of the three.
        """
        stored = self.stored_energy[-1] - self.stored_energy[0]
        supplied = self.actuator_work[-1] - self.dissipated_energy[-1]
        scale = max(abs(stored), abs(self.actuator_work[-1]), abs(self.dissipated_energy[-1]))
        return (stored - supplied) / scale if scale > 0.0 else 0.0

    def csv_columns(self):
        """Return (header, 2-D array) of the per-step table, SI units."""
        n = self.q.shape[1]
        names = ['t'] + [f'q{j + 1}' for j in range(n)] + [f'qd{j + 1}' for j in range(n)]
        names += [f'tau{j + 1}' for j in range(n)] + [f'q{j + 1}_des' for j in range(n)]
        names += [f'qd{j + 1}_des' for j in range(n)]
        names += ['x_ee', 'y_ee', 'z_ee', 'stored_energy', 'actuator_work', 'dissipated_energy']
        table = np.column_stack([self.t, self.q, self.qd, self.tau, self.q_des, self.qd_des,
                                 self.end_effector, self.stored_energy, self.actuator_work,
                                 self.dissipated_energy])
        return names, table


def control_efforts(controllers, q_des, qd_des, q, qd):
    """
    Return the PID effort of every joint [N·m] for setpoints and measured q, q̇.

    :param q_des: setpoint angles [rad]; :param qd_des: setpoint rates [rad/s]
    :param q: measured angles [rad]; :param qd: measured rates [rad/s]
    """
    return [c.update(q_des[j], qd_des[j], q[j], qd[j]) for j, c in enumerate(controllers)]


def run(values, progress=None, command_delay=0, controller=None):
    """
    Run the closed loop for ``run_duration`` and return its :class:`RunRecord`.

    The record holds the true joint state of every instant; only the controllers see it
    ``command_delay`` periods late. With the PIDs, a compiled integrator method and no
    ``progress``, the whole run is one compiled call (:mod:`planar2dof_sim.compiled_loop`),
    bit-identical to the Python loop that runs otherwise.

    :param values: validated flat parameters
    :param progress: optional callable(k, n_steps) called every control period
    :param command_delay: measurement delay of the controllers [control periods], an
        integer >= 0; 0 is the undelayed loop
    :param controller: optional callable(t_k [s], q [rad], q̇ [rad/s], q_des [rad],
        q̇_des [rad/s], q̈_des [rad/s²]) returning one effort per joint [N·m], called once
        per control step in place of the PIDs; the record holds its efforts saturated at
        ``pid.effort_limit`` (what the plant applies). None: one PID per joint
    :raises ValueError: if ``command_delay`` is not an integer >= 0
    :raises NonFiniteStateError: if the plant's state stops being finite
    """
    if isinstance(command_delay, bool) or not isinstance(command_delay, Integral) or (
            command_delay < 0):
        raise ValueError(f'command_delay = {command_delay!r} must be an integer >= 0 '
                         '[control periods]')
    chain, integrator, x = build_plant(values)
    dt = values['control_period']
    times = np.arange(step_count(values) + 1) * dt
    q_des, qd_des, qdd_des = setpoints = build_trajectory(values).sample_many(times)
    if controller is None:
        controllers = build_controllers(values)
        if progress is None and integrator.method in COMPILED_METHODS:
            states, q, qd, tau = run_pid_loop(chain, integrator, controllers, x, dt, times,
                                              q_des, qd_des, command_delay)
            return _record(chain, times, states, q, qd, tau, q_des, qd_des)

        def efforts(_t, q_seen, qd_seen, q_des_k, qd_des_k, _qdd_des_k):
            return control_efforts(controllers, q_des_k, qd_des_k, q_seen, qd_seen)
    else:
        limits = values['pid.effort_limit']

        def efforts(*arguments):
            # The plant's saturation (commands.CommandGate): the record is what it applies.
            return [min(max(effort, -limit), limit)
                    for effort, limit in zip(controller(*arguments), limits)]
    states, q, qd, tau = _python_loop(chain, integrator, x, dt, times, setpoints,
                                      command_delay, efforts, progress)
    return _record(chain, times, states, q, qd, tau, q_des, qd_des)


def _python_loop(chain, integrator, x, dt, times, setpoints, command_delay, efforts,
                 progress):
    """
    Run the loop in Python, one call per law and plant step; return (states, q, qd, tau).

    :param setpoints: (q_des [rad], q̇_des [rad/s], q̈_des [rad/s²]) of every instant
    :param efforts: callable(t_k, q, q̇, q_des, q̇_des, q̈_des) → one effort per joint [N·m]
    """
    states, q, qd, tau = (np.empty((times.size, size)) for size in (
        chain.state_size, chain.n_links, chain.n_links, chain.n_links))
    q_des, qd_des, qdd_des = setpoints
    n_steps = times.size - 1
    for k, t in enumerate(times.tolist()):
        states[k] = x
        # The same encoder values ChainOutputs reports (bit for bit), at a fraction of the cost.
        q[k], qd[k] = chain.joint_angles(x)
        # Before t = N·dt a delayed sensor still shows the initial state (k = 0).
        seen = max(k - command_delay, 0)
        tau[k] = chain.checked_torques(
            efforts(t, q[seen], qd[seen], q_des[k], qd_des[k], qdd_des[k]))
        if k < n_steps:
            x = integrator.step(x, tau[k], t, dt)
        if progress is not None:
            progress(k, n_steps)
    return states, q, qd, tau


def _record(chain, times, states, q, qd, tau, q_des, qd_des):
    """Return the :class:`RunRecord` of a run's instants (arrays indexed [k] or [k, joint])."""
    # End effector and energies of every instant in one compiled pass (torques do not enter).
    _, totals = chain.output_arrays(states, np.zeros((times.size, chain.n_links)))
    stored = totals[:, TOTAL_KINETIC] + totals[:, TOTAL_SPRING] + totals[:, TOTAL_GRAVITY]
    return RunRecord(times, q, qd, tau, q_des, qd_des,
                     end_effector=totals[:, TOTAL_END_EFFECTOR:TOTAL_END_EFFECTOR + 3],
                     stored_energy=stored,
                     actuator_work=states[:, chain.actuator_work_index].copy(),
                     dissipated_energy=states[:, chain.dissipated_energy_index].copy())


def warm_up():
    """
    Compile, or load from numba's on-disk cache, everything a run calls.

    ``scripts/setup.sh`` calls it after the build, so that the first node or ``simulate``
    run of a fresh install loads machine code instead of compiling it.
    """
    values = params.load(overrides={'run_duration': 0.002, 'control_period': 0.001})
    for method in COMPILED_METHODS:
        method_values = dict(values, **{'integrator.method': method})
        run(method_values)
        # A progress callback takes the Python loop: the plant node's PlantIntegrator.step.
        run(method_values, progress=lambda k, n_steps: None)
    chain, _, x = build_plant(values)
    chain.outputs(x, np.zeros(chain.n_links))
    chain.derivative(x, np.zeros(chain.n_links))
