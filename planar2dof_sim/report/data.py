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
What a report is made of: a bag read once (:func:`load_data`) and what the figures derive from it.

:class:`RunData` holds the reader's :class:`~planar2dof_sim.bag.reader.RunBag` and the run's
per-step arrays; the arm's points, the snapshot instants, the setpoint knots and the energy
terms are computed here, once for the figures and report.md alike.
"""

from dataclasses import dataclass
import os

import numpy as np
from scipy.spatial.transform import Rotation

from .. import assembly, interface
from ..bag.reader import read_run, RunBag
from ..kinematics import chain_points
from ..run_summary import run_arrays


@dataclass
class RunData:
    """
    Everything the figures and report.md are made of: the bag as read, and its run arrays.

    :ivar bag: the :class:`planar2dof_sim.bag.reader.RunBag` of the run (path, values,
        parameter note, streams keyed by relative topic names, unusable topics, skipped
        messages, namespace)
    :ivar run: :func:`planar2dof_sim.run_summary.run_arrays` result (None without usable
        /joint_states): angles [rad], times [s]
    """

    bag: RunBag
    run: object

    def available(self, topic):
        """Return whether the data of ``topic`` is there to plot."""
        if topic == interface.JOINT_STATES.name:
            return self.run is not None
        if topic == interface.SETPOINT.name:
            return self.run is not None and len(self.run['t_matched']) > 0
        return topic in self.bag.streams

    def reason(self, topic):
        """Return why ``topic`` cannot be used, e.g. 'not in the bag'."""
        if topic in self.bag.unusable:
            return self.bag.unusable[topic]
        if topic == interface.SETPOINT.name and topic in self.bag.seen:
            return f'has no stamp in common with {self.bag.topic(interface.JOINT_STATES.name)}'
        return 'not in the bag'

    @property
    def lengths(self):
        """Return the link lengths [m]."""
        return np.array(self.bag.values['link.length'])

    @property
    def end_time(self):
        """Return the last sim time of the run [s]."""
        return float(self.run['t'][-1])

    def matched(self):
        """Return t [s], desired and achieved angles [rad] at the stamps both have."""
        return self.run['t_matched'], self.run['q_des'], self.run['q_matched']


def is_bag(path):
    """Return whether ``path`` is a bag directory (it holds a metadata.yaml)."""
    return os.path.isfile(os.path.join(path, 'metadata.yaml'))


def load_data(path):
    """
    Read a bag into a :class:`RunData`, in one pass (:func:`planar2dof_sim.bag.reader.read_run`).

    :raises OSError, ValueError, KeyError, McapError: the bag cannot be read
    """
    bag = read_run(path)
    if len(bag.values['link.mass']) != len(bag.joints):
        raise ValueError(f'{bag.parameter_note}; the figures need the parameters of the run')
    try:
        run = run_arrays(bag)
    except LookupError:
        run = None
    return RunData(bag, run)


def nearest(t, instant):
    """Return the index of the sample of ``t`` [s] nearest to ``instant`` [s]."""
    return int(np.argmin(np.abs(np.asarray(t) - instant)))


def arm_points(data):
    """
    Return (t [s], points (n, 3, 2) [m], source): joint 1, joint 2 and tip in the x–y plane.

    From the measured centre-of-mass poses when the bag has /link_poses (the proximal end of
    link 1 is CM₁ − R₁·(L₁/2, 0, 0), joint k + 1 is CMₖ + Rₖ·(Lₖ/2, 0, 0)), else from forward
    kinematics of the measured joint angles.
    """
    if not data.available(interface.LINK_POSES.name):
        return data.run['t'], chain_points(data.run['q'], data.lengths), 'FK of /joint_states'
    stream = data.bag.streams[interface.LINK_POSES.name]
    poses = stream.rows.reshape(len(stream.t), -1, 7)
    ends = []
    for k in range(poses.shape[1]):
        half = np.array([data.lengths[k] / 2.0, 0.0, 0.0])
        ends.append(Rotation.from_quat(poses[:, k, 3:]).apply(half))
    points = [poses[:, 0, :3] - ends[0]] + [poses[:, k, :3] + ends[k] for k in range(len(ends))]
    return stream.t, np.stack(points, axis=1)[:, :, :2], data.bag.topic(interface.LINK_POSES.name)


def arm_limits(points, margin=0.02):
    """Return (x limits, y limits) [m] holding every arm point and the base, plus a margin."""
    xy = np.concatenate([points.reshape(-1, 2), np.zeros((1, 2))])
    low, high = xy.min(axis=0) - margin, xy.max(axis=0) + margin
    return (low[0], high[0]), (low[1], high[1])


def snapshot_times(data):
    """
    Return {instant: (time [s], description)} of Figs. 9–11: start, via point, end of run.

    The via instant is the first via time of the trajectory, or mid-run when the run ends
    before it.
    """
    via = data.bag.values['trajectory.via_times'][0]
    end = data.end_time
    via_text = 'via point'
    if via > end:
        via, via_text = end / 2.0, f'mid-run; via time {via:g} s not reached'
    return {'start': (float(data.run['t'][0]), 'initial position'),
            'via': (via, via_text), 'final': (end, 'final position')}


def desired_knots(data):
    """
    Return [(label, time [s], setpoint angles [rad])] at t = 0, the via times and the end.

    The setpoint recorded at that time when the run reached it, else the plan of the run
    parameters sampled there (labelled 'planned, not reached').
    """
    t, q_des, _ = data.matched() if data.available(interface.SETPOINT.name) else ([], [], [])
    plan = assembly.build_trajectory(data.bag.values)
    times = [('start', 0.0)] + [('via', v) for v in data.bag.values['trajectory.via_times']]
    times.append(('final', data.bag.values['trajectory.duration']))
    knots = []
    for label, instant in times:
        index = nearest(t, instant) if len(t) else None
        half_period = data.bag.values['control_period'] / 2.0
        if index is not None and abs(t[index] - instant) <= half_period:
            knots.append((label, instant, q_des[index]))
        else:
            knots.append((f'{label} (planned, not reached)', instant, plan.sample(instant)[0]))
    return knots


def energy_terms(stream):
    """
    Return the energy-balance terms of an /energy stream, each from its first sample [J].

    :return: {'stored': ΔE_stored, 'work': W_actuator, 'dissipated': E_dissipated,
        'residual': ΔE − (W − E_dissipated)}, arrays over the stream's times
    """
    column = {name: stream.rows[:, i] for i, name in enumerate(interface.ENERGY_FIELDS)}
    terms = {key: column[name] - column[name][0] for key, name in (
        ('stored', 'stored_energy'), ('work', 'actuator_work'),
        ('dissipated', 'dissipated_energy'))}
    terms['residual'] = terms['stored'] - (terms['work'] - terms['dissipated'])
    return terms
