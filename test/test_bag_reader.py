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
The bag reader on bags holding messages of other shapes than the node set's.

Bags of real lockstep runs with foreign messages added, a synthetic bag of a 3-joint run,
a run flooded with foreign messages over DDS, and two recordings of one run compared
message for message. Domains 40–49 belong to this file.
"""

from collections import Counter
import contextlib
import io
import math
import time

from builtin_interfaces.msg import Duration
from geometry_msgs.msg import PointStamped
from harness.bag_checks import write_bag
from harness.node_set import RUN_DURATION, run_node_set, run_with_flood
import numpy as np
from planar2dof_sim import closed_loop, interface, lockstep, metrics, params
from planar2dof_sim import run_summary
from planar2dof_sim.bag import reader as bag_reader
from planar2dof_sim.bag.writer import bag_message_counts, read_bag
from planar2dof_sim.report import cli as report
import pytest
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, String
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

#: The plant's per-step topics of a 2-joint run that the reader decodes, as a root-namespace
#: bag names them; the reader keys them by their relative names (READ_TOPICS).
PLANT_TOPICS = ('/joint_states', '/link_poses', '/link_momenta', '/end_effector', '/energy',
                '/joint1/reaction', '/joint2/reaction')
READ_TOPICS = tuple(topic.lstrip('/') for topic in PLANT_TOPICS)
TYPES = {JointState: 'sensor_msgs/msg/JointState', String: 'std_msgs/msg/String',
         JointTrajectory: 'trajectory_msgs/msg/JointTrajectory',
         PointStamped: 'geometry_msgs/msg/PointStamped',
         Float64MultiArray: 'std_msgs/msg/Float64MultiArray'}
FLOOD_DURATION = 4.0  # [s] of sim time: outlasts the flooder's discovery by a few seconds


@pytest.fixture(scope='module')
def lockstep_runs(tmp_path_factory):
    """
    Run the node set twice in lockstep (domains 41, 42): [(bag, exit codes, logs)].

    The second run sends its setpoints in windows of 7 steps (the first: the default 100),
    so its bag has other /setpoint messages and other re-send timing than the first.
    """
    runs = [run_node_set(tmp_path_factory.mktemp(f'run{i}'), 41 + i, extra)
            for i, extra in enumerate(([], ['-p', 'trajectory.setpoint_window:=7']))]
    for _bag, codes, logs in runs:
        assert all(code == 0 for code in codes.values()), (codes, logs)
    return runs


def stamped(message, stamp_ns):
    """Return ``message`` with header.stamp set to ``stamp_ns`` [ns]."""
    message.header.stamp.sec, message.header.stamp.nanosec = lockstep.split_nanoseconds(
        stamp_ns)
    return message


def setpoint(names, positions, velocities, accelerations, stamp_ns=0):
    """Return a one-point /setpoint window at ``stamp_ns`` [ns]."""
    return stamped(JointTrajectory(joint_names=names, points=[JointTrajectoryPoint(
        positions=positions, velocities=velocities, accelerations=accelerations,
        time_from_start=Duration())]), stamp_ns)


def message_record(topic, message, log_time):
    """Return the bag record of an rclpy message (serialize_message, as bag.py allows)."""
    return topic, TYPES[type(message)], log_time, serialize_message(message)


def foreign_messages(run_bag):
    """
    Return ([(topic, message)], {(topic, reason): count}) of a 2-joint run's foreign messages.

    The stamps are those of steps of the run, so only their shape tells them apart.
    """
    nan, inf = math.nan, math.inf
    step = int(run_bag.streams['joint_states'].stamps[10])
    both = ['joint1', 'joint2']
    plant = run_bag.streams['joint_states'].rows[10]
    other = plant + 1.0
    messages = [
        # A command may name any subset of the joints, each once (a multi-joint controller's
        # form, kept as valid): a repeated or unknown name is foreign.
        ('/effort_commands', JointState(name=['joint1', 'joint1'], effort=[1e9, -1e9])),
        ('/effort_commands', JointState(name=['joint2', 'joint3'], effort=[-1e9, 1e9])),
        ('/effort_commands', JointState(name=['shoulder'], effort=[1e9])),
        ('/effort_commands', JointState(name=['joint9'], effort=[1.0])),
        ('/effort_commands', JointState(name=['joint1'], effort=[nan])),
        ('/effort_commands', JointState(name=['joint2'], effort=[-inf])),
        ('/effort_commands', JointState(name=['joint1'], effort=[])),
        ('/joint_states', JointState(name=both + ['joint3'], position=[0.0] * 3,
                                     velocity=[0.0] * 3, effort=[0.0] * 3)),
        ('/joint_states', JointState(name=['shoulder', 'elbow'], position=[0.0] * 2,
                                     velocity=[0.0] * 2, effort=[0.0] * 2)),
        ('/joint_states', JointState(name=both, position=[nan, 0.0], velocity=[0.0] * 2,
                                     effort=[0.0] * 2)),
        ('/joint_states', JointState(name=both, position=[0.0] * 2, velocity=[0.0] * 2)),
        ('/joint_states', JointState(name=both, position=other[0].tolist(),
                                     velocity=other[1].tolist(), effort=other[2].tolist())),
        ('/setpoint', setpoint(['joint1'], [inf], [0.0], [0.0])),
        ('/setpoint', setpoint(both, [inf, 0.0], [0.0] * 2, [0.0] * 2)),
        ('/setpoint', setpoint(both, [0.5, 0.5], [], [])),
        ('/end_effector', PointStamped()),
        ('/energy', Float64MultiArray(data=[1.0, 2.0, 3.0])),
    ]
    messages[-2][1].point.x = nan
    for _topic, message in messages:
        if hasattr(message, 'header'):
            stamped(message, step)
    reasons = {('/effort_commands', bag_reader.OTHER_JOINTS): 4,
               ('/effort_commands', bag_reader.NON_FINITE): 2,
               ('/effort_commands', bag_reader.WRONG_SIZE): 1,
               ('/joint_states', bag_reader.OTHER_JOINTS): 2,
               ('/joint_states', bag_reader.NON_FINITE): 1,
               ('/joint_states', bag_reader.WRONG_SIZE): 1,
               ('/joint_states', bag_reader.REPEATED_OTHER): 1,
               ('/setpoint', bag_reader.OTHER_JOINTS): 1,
               ('/setpoint', bag_reader.NON_FINITE): 1,
               ('/setpoint', bag_reader.WRONG_SIZE): 1,
               ('/end_effector', bag_reader.NON_FINITE): 1,
               ('/energy', bag_reader.WRONG_SIZE): 1}
    return messages, reasons


def adversarial_copy(source, path):
    """
    Copy a 2-joint bag, adding foreign messages and one re-sent step; return expected counts.

    The re-send repeats the 30th message of every per-step topic (the plant publishes them
    together), the 30th effort command and the first /setpoint window, 1 ns after each.
    """
    records = list(read_bag(source))
    clean = bag_reader.read_run(source)
    messages, expected = foreign_messages(clean)
    middle = records[len(records) // 2][2]
    records += [message_record(topic, message, middle + i)
                for i, (topic, message) in enumerate(messages)]
    index = {}
    for topic, type_name, log_time, data in list(records):
        position = index.setdefault(topic, 0)
        index[topic] += 1
        repeat = {'/setpoint': 0}.get(topic, 29)
        if (topic in PLANT_TOPICS + ('/effort_commands', '/setpoint', '/clock')
                and position == repeat):
            records.append((topic, type_name, log_time + 1, data))
            if topic != '/clock':  # not decoded by the reader: neither checked nor counted
                expected[(topic, bag_reader.REPEATED_STAMP)] = 1
    write_bag(path, records)
    return expected


def as_read(expected):
    """Return {(topic, reason): count} of a root-namespace bag keyed as the reader keys it."""
    return {(topic.lstrip('/'), reason): count for (topic, reason), count in expected.items()}


def run_main(main, *argv):
    """Run a main() in this process; return (exit status, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main([str(arg) for arg in argv])
    return status, out.getvalue(), err.getvalue()


def section(markdown, heading):
    """Return the text of the '## heading' section of report.md (the timing line left out)."""
    text = markdown.split(f'## {heading}', 1)[1].split('\n## ', 1)[0]
    return text.split('Report written')[0].strip()


def assert_same_streams(first, second, topics):
    """Assert two RunBags hold equal stamps and values on ``topics``."""
    for topic in topics:
        a, b = first.streams[topic], second.streams[topic]
        assert np.array_equal(a.stamps, b.stamps), topic
        assert np.array_equal(a.rows, b.rows), topic


def test_foreign_messages_are_skipped_and_counted(lockstep_runs, tmp_path):
    """Prove the reader skips exactly the injected messages and the rest reads as clean."""
    source = lockstep_runs[0][0]
    expected = adversarial_copy(source, tmp_path / 'adversarial')
    clean, dirty = (bag_reader.read_run(path) for path in (source, tmp_path / 'adversarial'))
    assert Counter(dirty.skipped) == Counter(clean.skipped) + Counter(as_read(expected))
    assert set(dirty.streams) == set(clean.streams) >= set(READ_TOPICS) | {'setpoint'}
    assert_same_streams(clean, dirty, dirty.streams)
    assert dirty.unusable == clean.unusable == {}
    assert dirty.joints == ('joint1', 'joint2')


def test_report_of_a_bag_with_foreign_messages(lockstep_runs, tmp_path):
    """Prove report.md is written, lists the skipped messages, and its numbers are clean's."""
    source = lockstep_runs[0][0]
    adversarial = tmp_path / 'adversarial'
    expected = adversarial_copy(source, adversarial)
    outputs = {}
    for name, bag in (('clean', source), ('adversarial', adversarial)):
        status, stdout, stderr = run_main(report.main, bag, '--out', tmp_path / name)
        assert status == 0, stderr
        outputs[name] = ((tmp_path / name / 'report.md').read_text(encoding='utf-8'), stderr)
    (clean, _), (markdown, stderr) = outputs['clean'], outputs['adversarial']
    for heading in ('Table 3', 'Tracking error', 'Energy balance', 'Figures'):
        assert section(markdown, heading) == section(clean, heading), heading
    table = section(markdown, 'Messages skipped')
    run = bag_reader.read_run(adversarial)
    for (topic, reason), count in run.skipped.items():
        assert f'| {run.topic(topic)} | {reason} | {count} |' in table
    for topic, reason in expected:
        assert f'| {topic} | {reason} |' in table
        assert f'report: skipped {topic}: {reason}:' in stderr
    status, summary, _ = run_main(run_summary.main, adversarial)
    _, clean_summary, _ = run_main(run_summary.main, source)
    assert status == 0
    lines = summary.splitlines()
    assert [line for line in lines if not line.startswith('skipped ')] == [
        line for line in clean_summary.splitlines() if not line.startswith('skipped ')]
    assert f'skipped /effort_commands: {bag_reader.OTHER_JOINTS}: 4 messages' in lines


def three_joint_values():
    """Return valid parameters of a 3-link arm: the 2-link defaults, link 2 repeated."""
    defaults = params.load()
    overrides = {name: list(defaults[name]) + [defaults[name][-1]] for name in params.PER_LINK}
    overrides.update({'trajectory.final': [1.0, -0.5, 0.2], 'trajectory.via': [0.8, 0.1, 0.3],
                      'run_duration': 0.3})
    return params.load(overrides=overrides)


def three_joint_bag(path, values, record, with_parameters=True):
    """
    Write a bag of a 3-joint run from an offline closed-loop record; return expected skips.

    Every 100th state is re-sent (written twice); 2-joint messages, foreign in this run, go
    on /joint_states, /effort_commands and /setpoint.
    """
    names = interface.joint_names(3)
    dt = values['control_period']
    records = []
    if with_parameters:
        records.append(message_record('/run_parameters',
                                      String(data=params.ros_parameter_file(values)), 0))
    window = 50
    for k in range(len(record.t)):
        stamp, log_time = round(k * dt * 1e9), 1_000 + k * 10_000
        state = stamped(JointState(name=names, position=record.q[k].tolist(),
                                   velocity=record.qd[k].tolist(),
                                   effort=record.tau[k].tolist()), stamp)
        records.append(message_record('/joint_states', state, log_time))
        if k % 100 == 0:
            records.append(message_record('/joint_states', state, log_time + 1))
        for j, name in enumerate(names):
            records.append(message_record('/effort_commands', stamped(JointState(
                name=[name], effort=[float(record.tau[k, j])]), stamp), log_time + 2))
        if k % window == 0:
            points = [JointTrajectoryPoint(
                positions=record.q_des[i].tolist(), velocities=record.qd_des[i].tolist(),
                accelerations=[0.0] * 3, time_from_start=Duration(nanosec=round(
                    (i - k) * dt * 1e9))) for i in range(k, min(k + window, len(record.t)))]
            records.append(message_record('/setpoint', stamped(JointTrajectory(
                joint_names=names, points=points), stamp), log_time - 1))
    two = ['joint1', 'joint2']
    records += [
        message_record('/joint_states', JointState(name=two, position=[0.0] * 2,
                                                   velocity=[0.0] * 2, effort=[0.0] * 2),
                       50_000),
        # A command for two of the three joints is valid; one for a fourth joint is not.
        message_record('/effort_commands', JointState(name=['joint4'], effort=[1e9]), 60_000),
        message_record('/setpoint', setpoint(two, [0.0] * 2, [0.0] * 2, [0.0] * 2), 70_000),
    ]
    write_bag(path, records)
    return {('/joint_states', bag_reader.OTHER_JOINTS): 1,
            ('/effort_commands', bag_reader.OTHER_JOINTS): 1,
            ('/setpoint', bag_reader.OTHER_JOINTS): 1,
            ('/joint_states', bag_reader.REPEATED_STAMP): len(range(0, len(record.t), 100))}


@pytest.mark.parametrize('with_parameters', [True, False],
                         ids=['run_parameters', 'joints_from_joint_states'])
def test_three_joint_bag(tmp_path, with_parameters):
    """Prove a 3-joint run reads whole, 2-joint messages are foreign, re-sends collapse."""
    values = three_joint_values()
    record = closed_loop.run(values)
    bag = tmp_path / 'three'
    expected = three_joint_bag(bag, values, record, with_parameters)
    run = bag_reader.read_run(bag)
    assert run.joints == ('joint1', 'joint2', 'joint3')
    assert run.skipped == as_read(expected)
    states = run.streams['joint_states']
    assert np.array_equal(states.stamps, np.round(record.t * 1e9).astype(np.int64))
    assert np.array_equal(states.rows[:, 0], record.q)  # one row per step, the first kept
    assert np.array_equal(run.streams['setpoint'].rows[:, 0], record.q_des)
    assert (run.parameter_note is None) == with_parameters
    parameter_file = tmp_path / 'params.yaml'
    parameter_file.write_text(params.ros_parameter_file(values), encoding='utf-8')
    status, stdout, stderr = run_main(
        run_summary.main, bag, *(() if with_parameters else ('--params', parameter_file)))
    assert status == 0, stderr
    assert [line.split()[0] for line in stdout.splitlines()[2:5]] == ['θ1', 'θ2', 'θ3']
    if not with_parameters:  # the defaults are of 2 links: no summary without --params
        status, _stdout, stderr = run_main(run_summary.main, bag)
        assert status == 1 and 'joint1, joint2, joint3' in stderr
        status, _stdout, stderr = run_main(report.main, bag, '--out', tmp_path / 'out')
        assert status == 1 and 'no /run_parameters' in stderr
    else:
        status, _stdout, stderr = run_main(report.main, bag, '--out', tmp_path / 'out')
        assert status == 0, stderr
        markdown = (tmp_path / 'out' / 'report.md').read_text(encoding='utf-8')
        rows = [line for line in section(markdown, 'Table 3').splitlines()
                if line.startswith('| θ')]
        assert [row.split('|')[4].strip() for row in rows] == [
            metrics.degrees_minutes(q) for q in record.q[-1]]
        assert f'| /setpoint | {bag_reader.OTHER_JOINTS} | 1 |' in markdown


def flood(domain_id, stop_event, sent):
    """Publish foreign /effort_commands and /setpoint messages until told to stop."""
    import rclpy
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain_id)
    node = rclpy.create_node('foreign_publisher', context=context)
    both = ['joint1', 'joint2']
    topics = [
        (interface.EFFORT_COMMANDS, [JointState(name=['joint1', 'joint1'], effort=[1e9, -1e9]),
                                     JointState(name=['joint1'], effort=[math.nan])]),
        (interface.SETPOINT, [setpoint(['joint1'], [math.inf], [0.0], [0.0]),
                              setpoint(both, [math.nan, 0.0], [0.0] * 2, [0.0] * 2)]),
    ]
    publishers = [(interface.resolve(topic.name),
                   node.create_publisher(topic.type, topic.name, topic.qos), messages)
                  for topic, messages in topics]
    try:
        while not stop_event.is_set():
            for name, publisher, messages in publishers:
                for message in messages:
                    publisher.publish(message)
                    sent[name] = sent.get(name, 0) + 1
            time.sleep(0.002)
    finally:
        node.destroy_node()
        rclpy.shutdown(context=context)


def test_flooded_run_gives_a_complete_report(tmp_path):
    """Prove a run flooded with foreign messages over DDS gives a whole report listing them."""
    sent = {}
    bag, codes, _logs = run_with_flood(tmp_path, 40, flood, sent,
                                       ['-p', f'run_duration:={FLOOD_DURATION}'])
    assert all(code == 0 for code in codes.values()), codes
    run = bag_reader.read_run(bag)
    counts = bag_message_counts(bag)
    for topic in ('/effort_commands', '/setpoint'):
        foreign = sum(n for (name, reason), n in run.skipped.items()
                      if run.topic(name) == topic and reason != bag_reader.REPEATED_STAMP)
        # Not every message sent is in the bag: some left before the recorder matched.
        assert 0 < foreign <= min(sent[topic], counts[topic]), (topic, run.skipped)
    steps = round(FLOOD_DURATION / run.values['control_period']) + 1
    assert len(run.streams['joint_states'].stamps) == steps
    status, _stdout, stderr = run_main(report.main, bag, '--out', tmp_path / 'out')
    assert status == 0, stderr
    markdown = (tmp_path / 'out' / 'report.md').read_text(encoding='utf-8')
    assert '## Skipped' not in markdown  # every figure was drawn
    assert len([line for line in section(markdown, 'Table 3').splitlines()
                if line.startswith('| θ')]) == 2
    table = section(markdown, 'Messages skipped')
    for reason in (bag_reader.OTHER_JOINTS, bag_reader.NON_FINITE):
        assert f'| /effort_commands | {reason} |' in table
    assert f'| /setpoint | {bag_reader.OTHER_JOINTS} |' in table
    assert f'| /setpoint | {bag_reader.NON_FINITE} |' in table


def test_two_recordings_of_one_run_are_equal_message_for_message(lockstep_runs):
    """Prove two lockstep bags of one run read equal on the plant topics and the setpoints."""
    first, second = (bag_reader.read_run(bag) for bag, _codes, _logs in lockstep_runs)
    assert set(first.streams) == set(second.streams)
    assert_same_streams(first, second, READ_TOPICS)
    # The windows of 100 and of 7 steps reach past the run's end by different amounts.
    first_run, second_run = (run_summary.run_arrays(run) for run in (first, second))
    assert np.array_equal(first_run['t_matched'], first_run['t'])
    for key in ('t_matched', 'q_des'):
        assert np.array_equal(first_run[key], second_run[key]), key
    steps = round(RUN_DURATION / first.values['control_period']) + 1
    assert len(first.streams['joint_states'].stamps) == steps
