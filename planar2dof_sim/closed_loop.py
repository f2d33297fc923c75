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
"""

from dataclasses import dataclass
import math
from numbers import Integral

import numpy as np

from .integrator import PlantIntegrator
from .model.chain import (SerialChain, TOTAL_END_EFFECTOR, TOTAL_GRAVITY, TOTAL_KINETIC,
                          TOTAL_SPRING)
from .params import ModelParameters, pid_gains
from .pid import PidController
from .trajectory import JointTrajectory

#: Table 3 of the paper: the achieved final angles of its simulation [deg].
PAPER_ACHIEVED_DEG = (150.0 + 7.0 / 60.0, -(32.0 + 42.0 / 60.0))


def build_trajectory(values):
    """
    Return the :class:`~planar2dof_sim.trajectory.JointTrajectory` the parameters describe.

    :param values: validated flat parameters (:func:`planar2dof_sim.params.load`)
    """
    n_links = len(values['link.mass'])
    via = np.array(values['trajectory.via'])
    common = {'q_start': values['trajectory.start'], 'q_final': values['trajectory.final'],
              'duration': values['trajectory.duration'],
              'via_times': values['trajectory.via_times']}
    if values['trajectory.via_frame'] == 'cartesian':
        return JointTrajectory.from_cartesian_vias(
            via_points_xy=via.reshape(-1, 2), link_lengths=values['link.length'],
            elbow=values['trajectory.elbow'], **common)
    return JointTrajectory.from_via_points(q_vias=via.reshape(-1, n_links), **common)


def build_controllers(values):
    """Return one :class:`~planar2dof_sim.pid.PidController` per joint."""
    return [PidController(pid_gains(values, j), values['control_period'])
            for j in range(len(values['link.mass']))]


def build_plant(values):
    """Return (chain, integrator, initial state) for the parameters."""
    chain = SerialChain.from_parameters(ModelParameters.from_values(values))
    integrator = PlantIntegrator(chain, values['integrator.method'],
                                 values['integrator.rtol'], values['integrator.atol'],
                                 values['integrator.max_step'])
    return chain, integrator, chain.initial_state(values['initial_positions'])


def step_count(values):
    """Return the number of control periods in a run (run_duration / control_period)."""
    return int(round(values['run_duration'] / values['control_period']))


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


def run(values, progress=None, command_delay=0):
    """
    Run the closed loop for ``run_duration`` and return its :class:`RunRecord`.

    The record holds the true joint state of every instant; only the controllers see it
    ``command_delay`` periods late.

    :param values: validated flat parameters
    :param progress: optional callable(k, n_steps) called every control period
    :param command_delay: measurement delay of the controllers [control periods], an
        integer >= 0; 0 is the undelayed loop
    :raises ValueError: if ``command_delay`` is not an integer >= 0
    """
    if isinstance(command_delay, bool) or not isinstance(command_delay, Integral) or (
            command_delay < 0):
        raise ValueError(f'command_delay = {command_delay!r} must be an integer >= 0 '
                         '[control periods]')
    chain, integrator, x = build_plant(values)
    trajectory = build_trajectory(values)
    controllers = build_controllers(values)
    dt = values['control_period']
    n_steps = step_count(values)
    states = np.empty((n_steps + 1, chain.state_size))
    rows = []
    measured = []
    for k in range(n_steps + 1):
        t = k * dt
        states[k] = x
        # The same encoder values ChainOutputs reports (bit for bit), at a fraction of the cost.
        q, qd = chain.joint_angles(x)
        q_des, qd_des, _ = trajectory.sample(t)
        measured.append((q, qd))
        # Before t = N·dt a delayed sensor still shows the initial state (k = 0).
        q_seen, qd_seen = measured[max(k - command_delay, 0)]
        tau = control_efforts(controllers, q_des, qd_des, q_seen, qd_seen)
        rows.append((t, q, qd, tau, q_des, qd_des))
        if k < n_steps:
            x = integrator.step(x, tau, t, dt)
        if progress is not None:
            progress(k, n_steps)
    columns = [np.array(c, dtype=float) for c in zip(*rows)]
    # End effector and energies of every instant in one compiled pass (torques do not enter).
    _, totals = chain.output_arrays(states, np.zeros((n_steps + 1, chain.n_links)))
    stored = totals[:, TOTAL_KINETIC] + totals[:, TOTAL_SPRING] + totals[:, TOTAL_GRAVITY]
    return RunRecord(*columns,
                     end_effector=totals[:, TOTAL_END_EFFECTOR:TOTAL_END_EFFECTOR + 3],
                     stored_energy=stored,
                     actuator_work=states[:, chain.actuator_work_index].copy(),
                     dissipated_energy=states[:, chain.dissipated_energy_index].copy())


def saturation(tau, limits):
    """
    Return (share of instants with any joint at its limit, peak |tau| per joint [N·m]).

    An instant counts as saturated when |tau| >= limit for at least one joint: the PID
    clips to exactly ±limit, so equality is the saturated case.

    :param tau: efforts, one row per instant [N·m]
    :param limits: effort limit per joint [N·m]
    """
    magnitude = np.abs(np.asarray(tau, dtype=float))
    at_limit = np.any(magnitude >= np.asarray(limits, dtype=float), axis=1)
    return float(np.mean(at_limit)), np.max(magnitude, axis=0)


def degrees_minutes(angle):
    """
    Format an angle as degrees and arc minutes, e.g. ``150°7′``.

    :param angle: angle [rad]
    """
    total = round(abs(math.degrees(angle)) * 60.0)
    sign = '-' if angle < 0 and total else ''
    return f'{sign}{total // 60}°{total % 60}′'


def tracking_errors(q_des, q):
    """
    Return (max |e|, RMS e) per joint [rad] of e = q_des − q.

    :param q_des: setpoint angles, one row per instant [rad]
    :param q: measured angles at the same instants [rad]
    """
    error = np.asarray(q_des) - np.asarray(q)
    return np.max(np.abs(error), axis=0), np.sqrt(np.mean(error ** 2, axis=0))


def table3_lines(title, start, final, achieved):
    """
    Return Table 3 as text: initial, set and achieved angle per joint, the paper's beside.

    :param title: first line
    :param start: initial angles [rad]; :param final: set angles [rad]
    :param achieved: final measured angles [rad]
    """
    paper = PAPER_ACHIEVED_DEG if len(achieved) == 2 else ()
    lines = [title, f'{"joint":<7}{"initial":>10}{"set":>10}{"achieved":>11}{"paper":>10}']
    for j, angle in enumerate(achieved):
        reference = degrees_minutes(math.radians(paper[j])) if j < len(paper) else '-'
        lines.append(f'θ{j + 1:<6}{degrees_minutes(start[j]):>10}'
                     f'{degrees_minutes(final[j]):>10}{degrees_minutes(angle):>11}'
                     f'{reference:>10}')
    return lines
