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
The one reader of the node set's bags: ``run_summary``, ``report`` and the tests use it.

:func:`read_run` reads a bag once and decodes the topics of the run's data. A bag holds
whatever was published on those topics, also by other publishers (``ros2 topic pub``), so
every message is checked against the shape the node set gives it: the joints of the run,
as many values as they need, all finite. A message of another shape is skipped and counted
per topic and reason, never a crash. The joints come from the bag itself: the URDF the
plant published (/robot_description, latched), else the run's parameters (/run_parameters,
latched: ``robot_description_file``'s joints, or joint1 … jointN of the paper's arm) or, in a
bag without them, the joint names most /joint_states messages carry. The arm
(:attr:`RunBag.arm`) is read from that URDF too, so a report needs no file of the machine
that ran: a bag without /robot_description (an older recording) falls back to the
parameters.

A bag stores fully qualified names, and a node set started in a namespace (``-r
__ns:=/arm1``) publishes under it: its run is found by the namespace of the bag's
run_parameters topic (else of its joint_states), and topics of other namespaces are not the
run's. The reader keys what it returns by the interface's relative names (``joint_states``),
whatever the namespace; :attr:`RunBag.namespace` and :meth:`RunBag.topic` give the names in
the bag.

A step the plant re-sends (after 0.25 s without an answer) is in the bag twice with the same
stamp, and so are the answers to it. Such repeats are collapsed, the first kept, and counted
too, so a reader sees one message per step and two recordings of one lockstep run compare
equal message for message.
"""

from collections import Counter
from dataclasses import dataclass
import os
import re
import tempfile

import numpy as np
from rclpy.serialization import deserialize_message

from .writer import read_bag
from .. import assembly, interface, lockstep, params
from ..description.urdf_reader import read_urdf, UrdfError

#: Reasons a message is skipped, as report.md and run_summary print them.
OTHER_TYPE = 'other message type than the topic has in the node set'
UNDECODABLE = 'undecodable CDR'
OTHER_JOINTS = "other joint names than the run's"
WRONG_SIZE = 'values missing or extra for the joints of the run'
NON_FINITE = 'non-finite value'
REPEATED_STAMP = 'repeated stamp, same values (a re-sent step; first kept)'
REPEATED_OTHER = 'repeated stamp, other values (first kept)'
REPEATED_PARAMETERS = 'repeated (the first is used)'

#: A joint's reaction topic, ``<joint name>/reaction`` (joint1/reaction, a URDF joint's).
_REACTION_TOPIC = re.compile(r'^([^/]+)/reaction$')
#: A fully qualified name: its namespace ('' for the root) and its relative name in it.
_QUALIFIED = re.compile(r'^(?P<namespace>(?:/[^/]+)*?)/(?P<name>[^/]+/reaction|[^/]+)$')


@dataclass(frozen=True)
class Stream:
    """
    One message per stamp of a topic, in stamp order.

    :ivar stamps: sim-time stamps, sorted and unique [ns] (int64)
    :ivar rows: the values of each stamp, one array row per stamp (shape per topic, see
        :data:`SPECS`; units of the topic, see interface.py)
    """

    stamps: np.ndarray
    rows: np.ndarray

    @property
    def t(self):
        """Return the stamps as sim time [s]."""
        return self.stamps * 1e-9


@dataclass(frozen=True)
class _Spec:
    """
    The shape of one topic's messages in the node set.

    :ivar topic: the topic of the interface (its message type)
    :ivar extract: function(message) -> (stamp [ns] or None, joint names or None, values)
    :ivar shape: function(joint count) -> shape of the values; None stands for any number
        (None for 'subset' topics: one value per name)
        (at least one) of /setpoint points
    :ivar names: 'all' (the run's joints, in order), 'subset' (some of them, each once: an
        effort command) or None (no names)
    """

    topic: interface.Topic
    extract: object
    shape: object
    names: object = None


def _stamp(message):
    return lockstep.stamp_nanoseconds(message.header.stamp)


def _joint_state(msg):
    return _stamp(msg), tuple(msg.name), [list(msg.position), list(msg.velocity),
                                          list(msg.effort)]


def _effort_command(msg):
    return _stamp(msg), tuple(msg.name), list(msg.effort)


def _setpoint(msg):
    # The points' offsets go with the values, so one array check covers them too.
    return _stamp(msg), tuple(msg.joint_names), [
        [list(p.positions), list(p.velocities), list(p.accelerations)] for p in msg.points], [
        lockstep.stamp_nanoseconds(p.time_from_start) for p in msg.points]


def _poses(msg):
    return _stamp(msg), None, [value for pose in msg.poses for value in (
        pose.position.x, pose.position.y, pose.position.z, pose.orientation.x,
        pose.orientation.y, pose.orientation.z, pose.orientation.w)]


def _point(msg):
    return _stamp(msg), None, [msg.point.x, msg.point.y, msg.point.z]


def _wrench(msg):
    force, torque = msg.wrench.force, msg.wrench.torque
    return _stamp(msg), None, [force.x, force.y, force.z, torque.x, torque.y, torque.z]


def _array(msg):
    return None, None, list(msg.data)


_REACTION = _Spec(interface.reaction_topic('joint1'), _wrench, lambda n: (6,))

#: The topics the reader decodes and the shape of their values per stamp (n: joint count).
#: /joint_states: position [rad], velocity [rad/s], effort [N·m] rows of n; /setpoint: per
#: point positions, velocities, accelerations rows of n; /link_poses: x, y, z [m], quaternion
#: x, y, z, w per link; /link_momenta: px, py, pz [kg·m/s] per link; /end_effector: x, y, z
#: [m]; /energy: interface.ENERGY_FIELDS; /jointN/reaction: force [N], torque [N·m].
SPECS = {
    interface.JOINT_STATES.name: _Spec(interface.JOINT_STATES, _joint_state,
                                       lambda n: (3, n), 'all'),
    interface.EFFORT_COMMANDS.name: _Spec(interface.EFFORT_COMMANDS, _effort_command,
                                          None, 'subset'),
    interface.SETPOINT.name: _Spec(interface.SETPOINT, _setpoint,
                                   lambda n: (None, 3, n), 'all'),
    interface.LINK_POSES.name: _Spec(interface.LINK_POSES, _poses, lambda n: (7 * n,)),
    interface.LINK_MOMENTA.name: _Spec(interface.LINK_MOMENTA, _array,
                                       lambda n: (3 * n,)),
    interface.END_EFFECTOR.name: _Spec(interface.END_EFFECTOR, _point, lambda n: (3,)),
    interface.ENERGY.name: _Spec(interface.ENERGY, _array,
                                 lambda n: (len(interface.ENERGY_FIELDS),)),
}

# Read for the run's parameters, its arm and joints, not checked for a shape.
_PARAMETERS = _Spec(interface.RUN_PARAMETERS, None, None)
_DESCRIPTION = _Spec(interface.ROBOT_DESCRIPTION, None, None)
_LATCHED = {spec.topic.name: spec for spec in (_PARAMETERS, _DESCRIPTION)}


def _spec(topic):
    """Return the _Spec of a topic, or None for a topic the reader does not decode."""
    if _REACTION_TOPIC.match(topic):
        return _REACTION
    return SPECS.get(topic)


@dataclass
class RunBag:
    """
    What :func:`read_run` read from a bag.

    Topics are keyed by their relative names (``joint_states``), in every namespace.

    :ivar path: bag directory (absolute)
    :ivar values: validated flat parameters of the run
    :ivar parameter_note: why ``values`` may not be the run's own (None: they are)
    :ivar joints: joint names of the run
    :ivar streams: {topic: Stream} of every decoded topic with usable messages, but
        /effort_commands (checked and counted only); /setpoint: one row per point, at its
        stamp plus its time_from_start
    :ivar unusable: {topic: why its messages cannot be used}
    :ivar skipped: {(topic, reason): messages skipped}, in order of first occurrence
    :ivar seen: every topic of the run's namespace with messages in the bag
    :ivar wall: first and last receive time of the /joint_states kept [s], or None
    :ivar namespace: the run's namespace, '/' or e.g. '/arm1'
    :ivar arm: the run's :class:`~planar2dof_sim.description.arm.ArmDescription` (its
        ``name``, ``joint_names``, ``bodies``, ``tip``), or None when neither the bag's
        /robot_description nor the parameters give one with the run's joints
    :ivar arm_source: where ``arm`` comes from, or why there is none (one line)
    """

    path: str
    values: dict
    parameter_note: object
    joints: tuple
    streams: dict
    unusable: dict
    skipped: dict
    seen: set
    wall: object
    namespace: str = '/'
    arm: object = None
    arm_source: str = None

    def topic(self, name):
        """Return the name in the bag of a relative topic name, e.g. /arm1/joint_states."""
        return interface.resolve(name, self.namespace)


def skipped_lines(run):
    """Return one line per topic (as the bag names it) and reason: 'TOPIC: REASON: COUNT'."""
    return [f'{run.topic(topic)}: {reason}: {count} message{"" if count == 1 else "s"}'
            for (topic, reason), count in run.skipped.items()]


def run_parameters(text):
    """
    Return (validated flat parameters, note or None, whether they are the run's own).

    :param text: the /run_parameters YAML (a ROS parameter file), or None when the bag has
        none: then the defaults of params.load() are used and the note says so
    """
    if text is None:
        return params.load(), ('the bag has no /run_parameters (an older recording): the '
                               'defaults of params.load() are used and may differ from the '
                               'run'), False
    # params.read_yaml reads files only; one temporary file keeps a single YAML reading.
    with tempfile.TemporaryDirectory() as folder:
        path = os.path.join(folder, 'run_parameters.yaml')
        with open(path, 'w', encoding='utf-8') as stream:
            stream.write(text)
        try:
            flat = params.read_yaml(path)
        except params.ParameterError as error:
            return params.load(), f'/run_parameters was rejected ({error}): defaults are used', \
                False
    unknown = sorted(set(flat) - set(params.SCHEMA))
    try:
        values = params.load(overrides={k: v for k, v in flat.items() if k in params.SCHEMA})
    except params.ParameterError as error:
        return params.load(), f'/run_parameters was rejected ({error}): defaults are used', \
            False
    note = f'parameters unknown to this version ignored: {", ".join(unknown)}' if unknown else None
    return values, note, True


class _Tally:
    """Skipped messages per (topic, reason), in order of first occurrence."""

    def __init__(self):
        self.counts = {}

    def add(self, topic, reason, count=1):
        if count:
            self.counts[(topic, reason)] = self.counts.get((topic, reason), 0) + count


def _check(spec, names, values, joints):
    """Return (reason or None, values as a float array) of one extracted message."""
    if spec.names == 'all' and names != joints:
        return OTHER_JOINTS, None
    if spec.names == 'subset' and (not names or len(set(names)) != len(names)
                                   or not set(names) <= set(joints)):
        return OTHER_JOINTS, None
    try:
        array = np.asarray(values, dtype=float)
    except ValueError:  # ragged: some field has another length than the others
        return WRONG_SIZE, None
    expected = (len(names),) if spec.names == 'subset' else spec.shape(len(joints))
    if array.ndim != len(expected) or any(
            size != want if want is not None else size < 1
            for size, want in zip(array.shape, expected)):
        return WRONG_SIZE, None
    if not np.all(np.isfinite(array)):
        return NON_FINITE, None
    return None, array


def _collapse(kept, key, topic, tally):
    """
    Return (the first sample of each key, in key order; the samples but other-valued repeats).

    A repeat with the values of the first is a re-send (REPEATED_STAMP); one with other
    values is another publisher's (REPEATED_OTHER) and does not take a place in receive order.
    """
    first, rest = {}, []
    for sample in kept:
        earlier = first.setdefault(key(sample), sample)
        if earlier is sample:
            rest.append(sample)
        elif np.array_equal(earlier[3], sample[3]) and earlier[4] == sample[4]:
            tally.add(topic, REPEATED_STAMP)
            rest.append(sample)
        else:
            tally.add(topic, REPEATED_OTHER)
    return [first[k] for k in sorted(first)], rest


def joint_count(values):
    """Return the number of joints the per-joint parameters are given for."""
    return len(values['trajectory.start'])


def _bag_arm(text):
    """Return (ArmDescription or None, note or None) of the bag's /robot_description text."""
    if text is None:
        return None, None
    try:
        return read_urdf(text, source=interface.ROBOT_DESCRIPTION.name), None
    except UrdfError as error:
        return None, f'/{interface.ROBOT_DESCRIPTION.name} is not read ({error})'


def _parameter_arm(values):
    """Return (ArmDescription or None, source or why not) of the run's parameters."""
    try:
        arm = assembly.robot_description(values)[1]
    except params.ParameterError as error:
        return None, f'no /{interface.ROBOT_DESCRIPTION.name} in the bag, and {error}'
    if params.urdf_arm(values):
        where = ('the robot_description parameter' if values.get('robot_description')
                 else f'robot_description_file {values["robot_description_file"]}')
        return arm, f'{where} (the bag has no /{interface.ROBOT_DESCRIPTION.name})'
    return arm, "the paper's arm, from the link.* and joint.* parameters"


def _arm_and_joints(values, own, samples, text):
    """
    Return (arm or None, where it comes from or why there is none, the run's joint names).

    The joints are the bag's /robot_description's; else the run's parameters' (of
    robot_description_file, or joint1 … jointN); else, without the run's parameters or
    with a URDF that cannot be read here, the most common on /joint_states.
    """
    arm, note = _bag_arm(text)
    if arm is not None:
        return arm, f"the bag's /{interface.ROBOT_DESCRIPTION.name} (URDF)", tuple(
            arm.joint_names)
    arm, source = _parameter_arm(values)
    source = f'{note}; {source}' if note else source
    if arm is not None and (own or not samples):
        joints = tuple(arm.joint_names)
    elif samples:
        joints = Counter(names for _, _, names, _, _ in samples).most_common(1)[0][0]
    else:
        joints = tuple(interface.joint_names(joint_count(values)))
    if arm is not None and tuple(arm.joint_names) != joints:
        arm, source = None, (f"the parameters' arm has the joints {', '.join(arm.joint_names)}"
                             f", the bag's {', '.join(joints)}")
    return arm, source, joints


def _split(topic):
    """Return (namespace or None when not fully qualified, relative name) of a topic name."""
    match = _QUALIFIED.match(topic)
    if match is None:
        return None, topic
    return match['namespace'] or '/', match['name']


def _run_namespace(topics, namespace):
    """
    Return the run's namespace: ``namespace``, else the one of its run_parameters topic.

    A bag without run_parameters (an older recording) is read by its joint_states; one
    without either is the root namespace's.

    :raises ValueError: no ``namespace`` given and the bag has those topics in several
    """
    if namespace is not None:
        return '/' + namespace.strip('/') if namespace.strip('/') else '/'
    for name in (interface.RUN_PARAMETERS.name, interface.JOINT_STATES.name):
        found = sorted({space for space, relative in map(_split, topics) if relative == name})
        if len(found) > 1:
            raise ValueError(f'the bag holds the {name} of several namespaces '
                             f'({", ".join(found)}): read one with namespace=')
        if found:
            return found[0]
    return '/'


def read_run(path, namespace=None):
    """
    Read a bag of the node set once; check, collapse and count the messages of its run.

    :param path: bag directory (rosbag2 layout, MCAP storage)
    :param namespace: the run's namespace, e.g. '/arm1'; None: the namespace of the bag's
        run_parameters (else joint_states) topic
    :return: :class:`RunBag`
    :raises OSError, ValueError, KeyError, mcap.exceptions.McapError: the bag cannot be read
        (ValueError also: runs of several namespaces and no ``namespace``)
    """
    tally = _Tally()
    samples, seen, parameters = {}, set(), {}
    specs = {}  # per topic: its _Spec, or None when not decoded
    for topic, type_name, log_time, data in read_bag(path):
        if topic not in specs:
            seen.add(topic)
            relative = _split(topic)[1]
            specs[topic] = _LATCHED.get(relative) or _spec(relative)
        spec = specs[topic]
        if spec is None:
            continue
        if type_name != spec.topic.type_name:
            tally.add(topic, OTHER_TYPE)
            continue
        try:
            msg = deserialize_message(data, spec.topic.type)
        except RuntimeError:  # rclpy's RMWError: the bytes are not a message of this type
            tally.add(topic, UNDECODABLE)
            continue
        if spec.topic.name in _LATCHED:
            if topic not in parameters:
                parameters[topic] = msg.data
            else:
                tally.add(topic, REPEATED_PARAMETERS)
            continue
        stamp, names, values, *offsets = spec.extract(msg)
        samples.setdefault(topic, []).append(
            (log_time, stamp, names, values, offsets[0] if offsets else None))
    # From here on the run's own topics only, by their relative names.
    namespace = _run_namespace(seen, namespace)
    in_run = {topic: relative for topic in seen
              for space, relative in [_split(topic)] if space == namespace}
    samples = {in_run[topic]: rows for topic, rows in samples.items() if topic in in_run}
    tally.counts = {(in_run[topic], reason): count
                    for (topic, reason), count in tally.counts.items() if topic in in_run}
    values, note, own = run_parameters(
        parameters.get(interface.resolve(interface.RUN_PARAMETERS.name, namespace)))
    arm, arm_source, joints = _arm_and_joints(
        values, own, samples.get(interface.JOINT_STATES.name),
        parameters.get(interface.resolve(interface.ROBOT_DESCRIPTION.name, namespace)))
    if not own and len(joints) != joint_count(values):
        note += f"; the bag's /joint_states name {len(joints)} joints"
    streams, unusable, wall = _streams(samples, joints, tally)
    for topic in samples:
        if topic not in streams and topic not in unusable and topic != (
                interface.EFFORT_COMMANDS.name):
            unusable[topic] = 'has no message of the shape the node set gives it'
    return RunBag(os.path.abspath(path), values, note, joints, streams, unusable,
                  tally.counts, set(in_run.values()), wall, namespace, arm, arm_source)


def _streams(samples, joints, tally):
    """Return ({topic: Stream}, {topic: reason}, wall) of the checked samples."""
    valid = {}
    for topic, rows in samples.items():
        spec = _spec(topic)
        reaction = _REACTION_TOPIC.match(topic)
        kept = []
        for log_time, stamp, names, values, offsets in rows:
            if reaction and reaction.group(1) not in joints:
                reason, array = OTHER_JOINTS, None
            else:
                reason, array = _check(spec, names, values, joints)
            if reason is None:
                kept.append((log_time, stamp, names, array, offsets))
            else:
                tally.add(topic, reason)
        valid[topic] = kept
    streams, unusable, wall, reference = {}, {}, None, []

    def stamp(sample):
        return sample[1]

    # /joint_states first: its receive order gives the unstamped topics their stamps.
    for topic in sorted(valid, key=lambda name: name != interface.JOINT_STATES.name):
        kept = valid[topic]
        if not kept:
            continue
        if kept[0][1] is None:
            # The plant publishes every per-step topic once per state it sends, re-sends
            # included, so an unstamped message has the stamp of the state in the same place.
            if len(kept) != len(reference):
                unusable[topic] = (f'has {len(kept)} usable messages but '
                                   f'{interface.JOINT_STATES.name} {len(reference)}, so they '
                                   'cannot be matched to steps')
                continue
            kept = [(log_time, state[1], names, array, offsets) for (
                log_time, _, names, array, offsets), state in zip(kept, reference)]
        if topic == interface.EFFORT_COMMANDS.name:
            _collapse(kept, lambda sample: (sample[1], sample[2]), topic, tally)
            continue
        first, in_order = _collapse(kept, stamp, topic, tally)
        if topic == interface.JOINT_STATES.name:
            reference = in_order
            received = [sample[0] for sample in first]
            wall = (min(received) * 1e-9, max(received) * 1e-9)
        if topic == interface.SETPOINT.name:
            streams[topic] = _points(first)
        else:
            streams[topic] = Stream(np.array([sample[1] for sample in first], dtype=np.int64),
                                    np.array([sample[3] for sample in first]))
    return streams, unusable, wall


def _points(windows):
    """Return the Stream of /setpoint points, one per sim time, the first window's kept."""
    points = {}
    for _, stamp, _, array, offsets in windows:
        for offset, row in zip(offsets, array):
            points.setdefault(stamp + offset, row)
    times = sorted(points)
    return Stream(np.array(times, dtype=np.int64), np.array([points[t] for t in times]))
