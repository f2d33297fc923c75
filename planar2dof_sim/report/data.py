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
terms are computed here, once for the figures and report.md alike, and what the bag lacks
(:func:`coverage`). Every instant a figure picks is one the bag holds.

The arm is the paper's planar one (``link.*`` and ``joint.*``, drawn in the x–y plane as
before) or a URDF's (:attr:`RunData.paper_arm` false): its links are then drawn from joint
to joint, projected on the planes of :data:`URDF_VIEWS`, from the recorded link poses and
the bag's own /robot_description (the link frames' centres of mass and the tip), and its
desired pose is the URDF's rigid forward kinematics at the setpoint (:func:`rigid_frames`).
"""

from dataclasses import dataclass
import os

import numpy as np
from scipy.spatial.transform import Rotation

from .. import assembly, interface, params
from ..bag.reader import joint_count, read_run, RunBag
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

    @property
    def joints(self):
        """Return the run's joint names, base first."""
        return self.bag.joints

    @property
    def arm(self):
        """Return the run's ArmDescription (None: unknown, see ``bag.arm_source``)."""
        return self.bag.arm

    @property
    def paper_arm(self):
        """Return whether the arm is the paper's (``link.*``, ``joint.*``), not a URDF's."""
        return not params.urdf_arm(self.bag.values) and (
            self.arm is None or self.arm.name == PAPER_ROBOT)

    @property
    def views(self):
        """Return the planes the arm is drawn in: (x, y) for the paper's, URDF_VIEWS else."""
        return PAPER_VIEWS if self.paper_arm else URDF_VIEWS

    def angle(self, j):
        """Return the name of the angle of joint j, 0-based: θ1, or θ1 (shoulder_pan_joint)."""
        return f'θ{j + 1}' if self.paper_arm else f'θ{j + 1} ({self.joints[j]})'

    def available(self, topic):
        """Return whether the data of ``topic`` is there to plot."""
        if topic == interface.JOINT_STATES.name:
            return self.run is not None
        if topic == interface.SETPOINT.name:
            return self.run is not None and len(self.run['t_matched']) > 0
        return topic in self.bag.streams

    def samples(self, topic):
        """Return how many steps of ``topic`` the figures have (/setpoint: at states' stamps)."""
        if not self.available(topic):
            return 0
        return len(self.run['t_matched'] if topic == interface.SETPOINT.name
                   else self.bag.streams[topic].stamps)

    def reason(self, topic):
        """Return why ``topic`` cannot be used, e.g. 'not in the bag'."""
        if topic in self.bag.unusable:
            return self.bag.unusable[topic]
        if topic == interface.SETPOINT.name and topic in self.bag.seen:
            return f'has no stamp in common with {self.bag.topic(interface.JOINT_STATES.name)}'
        return 'not in the bag'

    @property
    def lengths(self):
        """Return the link lengths [m] of the paper's arm."""
        return np.array(self.bag.values['link.length'])

    @property
    def period(self):
        """Return the control period of the run [s]."""
        return self.bag.values['control_period']

    @property
    def end_time(self):
        """Return the last sim time of the run [s]."""
        return float(self.run['t'][-1])

    def matched(self):
        """Return t [s], desired and achieved angles [rad] at the stamps both have."""
        return self.run['t_matched'], self.run['q_des'], self.run['q_matched']


#: The robot name of the paper's arm's URDF (:func:`planar2dof_sim.urdf.urdf_text`).
PAPER_ROBOT = 'planar2dof'
#: Planes the arms are drawn in, as (horizontal, vertical) world axes (0: x, 1: y, 2: z).
PAPER_VIEWS = ((0, 1),)
URDF_VIEWS = ((0, 1), (0, 2))
AXIS_NAMES = 'xyz'


def is_bag(path):
    """Return whether ``path`` is a bag directory (it holds a metadata.yaml)."""
    return os.path.isfile(os.path.join(path, 'metadata.yaml'))


def load_data(path):
    """
    Read a bag into a :class:`RunData`, in one pass (:func:`planar2dof_sim.bag.reader.read_run`).

    :raises OSError, ValueError, KeyError, McapError: the bag cannot be read
    """
    bag = read_run(path)
    if joint_count(bag.values) != len(bag.joints):
        raise ValueError(f'{bag.parameter_note}; the figures need the parameters of the run')
    try:
        run = run_arrays(bag)
    except LookupError:
        run = None
    return RunData(bag, run)


def nearest(t, instant):
    """Return the index of the sample of ``t`` [s] nearest to ``instant`` [s]."""
    return int(np.argmin(np.abs(np.asarray(t) - instant)))


def rigid_frames(arm, q):
    """
    Return the link frames of a URDF arm's bodies at joint angles ``q``, springs at rest.

    The URDF's forward kinematics: each child link frame is its parent's moved by the
    joint's origin and turned by the angle about the joint's axis; the world is the root
    link's frame. (The description's arrays are read-only, which scipy's Rotation.apply
    refuses: they are copied.)

    :param arm: :class:`~planar2dof_sim.description.arm.ArmDescription`
    :param q: joint angles, one row per instant (m, n) [rad]
    :return: [(rotations (a scipy Rotation of m), origins (m, 3) [m])], one per body
    """
    q = np.atleast_2d(q)
    rotation, origin, frames = Rotation.identity(len(q)), np.zeros((len(q), 3)), []
    for i, joint in enumerate(arm.joints):
        origin = origin + rotation.apply(np.array(joint.position))
        rotation = (rotation * Rotation.from_matrix(np.array(joint.rotation))
                    * Rotation.from_rotvec(np.outer(q[:, i], joint.axis)))
        frames.append((rotation, origin))
    return frames


def rigid_points(arm, q):
    """Return each joint's point and the tip (m, n + 1, 3) [m] of the rigid URDF arm at ``q``."""
    frames = rigid_frames(arm, q)
    rotation, origin = frames[-1]
    return np.stack([o for _, o in frames] + [origin + rotation.apply(np.array(arm.tip))], axis=1)


def rigid_centre_of_mass(arm, q, k=0):
    """Return body k's centre of mass (m, 3) [m] of the rigid URDF arm at angles ``q``."""
    rotation, origin = rigid_frames(arm, q)[k]
    return origin + rotation.apply(np.array(arm.bodies[k].com))


def desired_points(data, q):
    """Return the joint points and tip (n + 1, 3) [m] of the rigid arm at angles ``q`` [rad]."""
    if data.paper_arm:
        xy = chain_points(q, data.lengths)[0]
        return np.column_stack([xy, np.zeros(len(xy))])
    return rigid_points(data.arm, q)[0]


def arm_topic(data):
    """Return the topic the arm is drawn from: /link_poses, unless it holds one step only."""
    poses = data.samples(interface.LINK_POSES.name)
    if poses > 1 or poses == 1 and data.samples(interface.JOINT_STATES.name) == 1:
        return interface.LINK_POSES.name
    return interface.JOINT_STATES.name  # by forward kinematics


def arm_points(data):
    """
    Return (t [s], points (n, links + 1, 3) [m], source): each joint's point and the tip.

    From the measured centre-of-mass poses when the bag has /link_poses, else from forward
    kinematics of the measured joint angles. The paper's arm: joint 1, joint 2 and tip (z of
    the x–y plane), the proximal end of link 1 CM₁ − R₁·(L₁/2, 0, 0), joint k + 1 at
    CMₖ + Rₖ·(Lₖ/2, 0, 0). A URDF arm (needs ``data.arm``): joint k at the origin of body k's
    link frame, CMₖ − Rₖ·comₖ, and the tip at CMₙ + Rₙ·(tip − comₙ).
    """
    if not data.paper_arm:
        return _urdf_arm_points(data)
    if arm_topic(data) == interface.JOINT_STATES.name:
        xy = chain_points(data.run['q'], data.lengths)
        return data.run['t'], np.concatenate([xy, np.zeros(xy.shape[:2] + (1,))], axis=2), \
            'FK of /joint_states'
    stream = data.bag.streams[interface.LINK_POSES.name]
    poses = stream.rows.reshape(len(stream.t), -1, 7)
    ends = []
    for k in range(poses.shape[1]):
        half = np.array([data.lengths[k] / 2.0, 0.0, 0.0])
        ends.append(Rotation.from_quat(poses[:, k, 3:]).apply(half))
    points = [poses[:, 0, :3] - ends[0]] + [poses[:, k, :3] + ends[k] for k in range(len(ends))]
    return stream.t, np.stack(points, axis=1), data.bag.topic(interface.LINK_POSES.name)


def _urdf_arm_points(data):
    """Return arm_points of a URDF arm (see :func:`arm_points`)."""
    arm = data.arm
    if arm_topic(data) == interface.JOINT_STATES.name:
        return data.run['t'], rigid_points(arm, data.run['q']), 'rigid FK of /joint_states'
    stream = data.bag.streams[interface.LINK_POSES.name]
    poses = stream.rows.reshape(len(stream.t), -1, 7)
    rotations = [Rotation.from_quat(poses[:, k, 3:]) for k in range(poses.shape[1])]
    points = [poses[:, k, :3] - rotations[k].apply(np.array(body.com))
              for k, body in enumerate(arm.bodies)]
    points.append(poses[:, -1, :3] + rotations[-1].apply(arm.tip - arm.bodies[-1].com))
    return stream.t, np.stack(points, axis=1), data.bag.topic(interface.LINK_POSES.name)


def arm_limits(points, margin=0.02):
    """
    Return (horizontal limits, vertical limits) [m] of arm points in one plane, base and margin.

    :param points: arm points projected on the plane, (..., 2) [m]
    """
    xy = np.concatenate([points.reshape(-1, 2), np.zeros((1, 2))])
    low, high = xy.min(axis=0) - margin, xy.max(axis=0) + margin
    return (low[0], high[0]), (low[1], high[1])


def snapshot_times(data):
    """
    Return {instant: (time [s], description)} of Figs. 9–11: start, via point, end of run.

    The first and last recorded steps, and the first via time of the trajectory, or the
    middle of the recording when the via time is not in it (the run ended before it, or
    the recording started after it).
    """
    first, end = float(data.run['t'][0]), data.end_time
    via, via_text = data.bag.values['trajectory.via_times'][0], 'via point'
    if not first <= via <= end:
        via, via_text = (first + end) / 2.0, (f'mid-recording; via time {via:g} s not in '
                                              f'the recorded {first:g}–{end:g} s')
    start_text = 'initial position' if first < data.period / 2.0 else (
        'first recorded position; t = 0 not recorded')
    return {'start': (first, start_text), 'via': (via, via_text),
            'final': (end, 'final position')}


def strobe_indices(t, every):
    """
    Return the indices of the samples of ``t`` [s] drawn every ``every`` [s], each once.

    The instants t[0] + n·every run from the first sample to the last one, never past it:
    one beyond the data (a recording that starts after t = 0 ends off the grid) is the last
    sample, and each instant is the sample nearest to it, so a gap gives fewer drawings, not
    a pose that was not recorded.
    """
    instants = np.minimum(t[0] + every * np.arange(round((t[-1] - t[0]) / every) + 1), t[-1])
    return np.unique([nearest(t, instant) for instant in instants])


def desired_knots(data):
    """
    Return [(label, time [s], setpoint angles [rad])] at t = 0, the via times and the end.

    The setpoint recorded at that time when the run reached it, else the plan of the run
    parameters sampled there (labelled 'planned, not recorded': the run ended before, or
    the recording started after it).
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
            knots.append((f'{label} (planned, not recorded)', instant, plan.sample(instant)[0]))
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


@dataclass(frozen=True)
class Coverage:
    """
    Which of the run's control steps one per-step topic holds (step k is at t = k · period).

    :ivar topic: relative topic name
    :ivar steps: the steps of the run it holds, sorted
    :ivar missing: the runs of steps of the run it lacks, [(first, last)], inclusive
    :ivar reason: why it holds none (:meth:`RunData.reason`), or None
    """

    topic: str
    steps: np.ndarray
    missing: list
    reason: object


def per_step_topics(data):
    """Return the relative names of the per-step topics the report reads, /setpoint second."""
    return (interface.JOINT_STATES.name, interface.SETPOINT.name, interface.LINK_POSES.name,
            interface.LINK_MOMENTA.name, interface.END_EFFECTOR.name,
            interface.ENERGY.name) + tuple(interface.reaction_topic(j).name for j in data.joints)


def topic_steps(data, topic):
    """Return the control steps (the nearest to each stamp) ``topic`` has, sorted, unique."""
    stamps = data.bag.streams[topic].stamps if topic in data.bag.streams else np.empty(0)
    return np.unique(np.rint(stamps / (data.period * 1e9)).astype(np.int64))


def last_run_step(data):
    """
    Return (the run's last control step N, how it is known): a whole run has steps 0 … N.

    N is run_duration / control_period (/run_parameters), or the last step the plant's
    topics hold when later (plant.exit_when_done false) or without /run_parameters; the
    /setpoint windows, which reach past the run, do not count.
    """
    plant = [topic_steps(data, t) for t in per_step_topics(data) if t != interface.SETPOINT.name]
    last = max((int(steps[-1]) for steps in plant if len(steps)), default=0)
    if interface.RUN_PARAMETERS.name not in data.bag.seen:
        return last, (f'the last step recorded: the bag has no '
                      f'{data.bag.topic(interface.RUN_PARAMETERS.name)}')
    planned = assembly.step_count(data.bag.values)
    if last > planned:
        return last, 'the last step recorded, after run_duration (the plant stepped on)'
    return planned, f'run_duration = {data.bag.values["run_duration"]:g} s'


def missing_runs(steps, last):
    """Return the runs of the steps 0 … ``last`` not in ``steps``, [(first, last)] inclusive."""
    absent = np.setdiff1d(np.arange(last + 1), steps)
    return list(zip(absent[np.diff(absent, prepend=-2) > 1].tolist(),
                    absent[np.diff(absent, append=last + 2) > 1].tolist()))


def coverage(data):
    """Return (N, how N is known, [Coverage] of every per-step topic): what the bag holds."""
    last, source = last_run_step(data)
    covered = []
    for topic in per_step_topics(data):
        steps = topic_steps(data, topic)
        steps = steps[steps <= last]  # the setpoint windows' points past the run's end
        covered.append(Coverage(topic, steps, missing_runs(steps, last),
                                None if len(steps) else data.reason(topic)))
    return last, source, covered
