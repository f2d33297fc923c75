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
Fault tests of the recorder: SIGKILL, a full disk and a long stream, on real processes.

The installed recorder runs as a subprocess (test_recorder.RecorderProcess) with its own
ROS_DOMAIN_ID (140…149 belong to this file), fed by an in-test publisher; what it leaves is
rebuilt with the installed bag_repair and read back with rosbags (harness.bag_checks).
SIGINT and SIGTERM are covered by test_recorder.py. No process outlives a test. Smaller
checks, in process: fsync_every and BagWriter.flush(), the new parameters, bag_repair's
refusals.
"""

import math
import os
from pathlib import Path
import re
import resource
import signal
import subprocess
import time

from harness.bag_checks import assert_same_fields
from harness.bag_checks import read_with_rosbags
from mcap.reader import make_reader
from planar2dof_sim import interface
from planar2dof_sim.bag import repair as bag_repair
from planar2dof_sim.bag import writer as bag_writer
from planar2dof_sim.params import ParameterError
from planar2dof_sim.recorder_node import EXIT_WRITE_ERROR
from planar2dof_sim.recorder_node import FLUSH_INTERVAL_DEFAULT
from planar2dof_sim.recorder_node import Recorder
import pytest
import rclpy
from rclpy.duration import Duration as RclpyDuration
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from std_msgs.msg import Header
import test_recorder

BAG_REPAIR = test_recorder.RECORDER.with_name('bag_repair')

DOMAIN_KILL_FLUSH = 140
DOMAIN_KILL_CHUNK = 141
DOMAIN_DISK_FULL = 142
DOMAIN_MEMORY = 143
DOMAIN_PARAMETERS = 144

# The fixtures of test_recorder.py: recorder subprocesses and in-test nodes, torn down there.
start_recorder = test_recorder.start_recorder
ros_domain = test_recorder.ros_domain

#: Messages per topic DDS may hold at a SIGKILL [messages]: the recorder's subscription
#: history (delivered, not taken yet; the kill tests set history_depth to DEPTH) and the
#: publisher's (not yet delivered; these tests' publishers keep DEPTH), DEPTH each.
DEPTH = 100
CONTROL_PERIOD = 1e-3  # [s]: the simulation's 1 kHz steps
KILL_TOPICS = ['/joint_states', '/effort_commands']
KILL_STEPS = 1500  # 1.5 s at 1 kHz: three flush intervals and some
WARM_UP = -1  # the step of _publishers' first message
CATCH_UP = 10  # steps a late publisher may send at once [steps], far below DEPTH


def _message(topic, step, filler=()):
    """Return the message of `topic` for control step `step`, `filler` doubles appended."""
    values = [float(step), -0.5 * step] + list(filler)
    if topic in (interface.resolve(interface.JOINT_STATES.name),
                 interface.resolve(interface.EFFORT_COMMANDS.name)):
        return JointState(header=Header(stamp=interface.step_stamp(step, CONTROL_PERIOD)),
                          name=['joint1', 'joint2'], position=values, velocity=[1.0, 2.0],
                          effort=[0.25 * step, 0.0])
    return Float64MultiArray(data=values)


def _values(message):
    """Return the doubles _message() put first in a message: step, -step/2, filler."""
    return message.position if hasattr(message, 'position') else message.data


def _publishers(domain, topics):
    """
    Return {topic: publisher} on a node of `domain`, with the interface's types and QoS.

    Each publisher has matched the recorder's subscription both ways: the publisher sees
    the subscription at once, but the recorder may learn of the publisher later and then
    ignore what came before. So a warm-up message (step -1) goes out first, and only its
    acknowledgement proves the way open; the recorder may or may not have stored it.
    """
    node = domain.track(rclpy.create_node('faults_publisher', context=domain.context))
    table = {interface.resolve(topic.name): topic for topic in interface.all_topics(2)}
    qos = {name: QoSProfile(history=table[name].qos.history, depth=DEPTH,
                            reliability=table[name].qos.reliability,
                            durability=table[name].qos.durability) for name in topics}
    publishers = {name: node.create_publisher(table[name].type, name, qos[name])
                  for name in topics}
    for topic, publisher in publishers.items():
        domain.wait_matched(node, publisher)
        publisher.publish(_message(topic, WARM_UP))
    for publisher in publishers.values():
        # Within milliseconds, or at the writer's next heartbeat (3 s) if the first try was
        # ignored.
        assert publisher.wait_for_all_acked(RclpyDuration(seconds=test_recorder.DDS_TIMEOUT_S))
    return publishers


def _publish_steps(publishers, steps, step_rate, filler=(), stop=lambda: False):
    """
    Publish one message per topic and step at `step_rate` [Hz] until `steps` or stop().

    A late publisher catches up by at most CATCH_UP steps: a longer burst would flood the
    subscriptions' history beyond what a recorder at that rate has to take.

    :returns: {topic: [messages published]}
    """
    sent = {topic: [] for topic in publishers}
    period = 1.0 / step_rate
    due = time.monotonic()
    for step in range(steps):
        if stop():
            break
        delay = due - time.monotonic()
        if delay > 0:
            time.sleep(delay)  # pacing the publisher, not waiting for a condition
        due = max(due + period, time.monotonic() - CATCH_UP * period)
        for topic, publisher in publishers.items():
            message = _message(topic, step, filler)
            publisher.publish(message)
            sent[topic].append(message)
    return sent


def _bag_repair(path):
    """Run the installed bag_repair on `path`; return the CompletedProcess (text output)."""
    if not os.access(BAG_REPAIR, os.X_OK):
        pytest.fail(f'{BAG_REPAIR} is missing: run scripts/setup.sh (colcon build) first')
    return subprocess.run([str(BAG_REPAIR), str(path)], capture_output=True, text=True,
                          timeout=60, check=False)


def _recovered_counts(output):
    """Return {topic: count} from bag_repair's 'recovered N messages: {…}' line."""
    listing = re.search(r'recovered \d+ messages: \{(.*)\}', output).group(1)
    return {topic: int(count) for topic, count in
            (item.rsplit(': ', 1) for item in listing.split(', ') if item)}


def _recorded(path, topics):
    """
    Read a bag with rosbags; check each topic holds steps 0, 1, 2 … without a gap.

    :returns: {topic: [message]}, without the warm-up message (see :func:`_publishers`).
    """
    messages, _, connections = read_with_rosbags(path)
    assert set(connections) == set(topics)
    recorded = {}
    for topic in topics:
        stored = messages.get(topic, [])
        if stored and _values(stored[0])[0] == WARM_UP:
            stored = stored[1:]
        steps = [round(_values(message)[0]) for message in stored]
        missing = sorted(set(range(max(steps, default=-1) + 1)) - set(steps))
        assert steps == list(range(len(steps))), f'{topic}: steps {missing[:20]} missing'
        recorded[topic] = stored
    return recorded


def _assert_prefix(sent, path):
    """
    Check that a bag holds the first messages of each topic as sent, in order, unchanged.

    :returns: {topic: messages in the bag}, the warm-up message not counted.
    """
    recorded = _recorded(path, sent)
    for topic, stored in recorded.items():
        for i, (expected, actual) in enumerate(zip(sent[topic], stored)):
            assert_same_fields(expected, actual, f'{topic}[{i}]')
    return {topic: len(stored) for topic, stored in recorded.items()}


def _status_kib(pid, field):
    """Return a memory figure of /proc/<pid>/status, e.g. 'VmHWM' (peak RSS) [KiB]."""
    with open(f'/proc/{pid}/status', encoding='ascii') as stream:
        for line in stream:
            if line.startswith(field + ':'):
                return int(line.split()[1])
    raise LookupError(f'no {field} in /proc/{pid}/status')


def _record_size(message):
    """Return the bytes one message takes in an uncompressed MCAP chunk (record + index)."""
    # opcode and length (9), channel id, sequence, log and publish time (22), CDR bytes;
    # its message index entry holds log time and offset (16).
    return 9 + 22 + len(serialize_message(message)) + 16


@pytest.mark.parametrize('domain_id, parameters', [
    (DOMAIN_KILL_FLUSH, []),
    # No timer flush to speak of (given as an int, which is accepted).
    (DOMAIN_KILL_CHUNK, ['chunk_size:=4096', 'flush_interval:=3600']),
], ids=['flush_interval-bound', 'chunk_size-bound'])
def test_sigkill_then_bag_repair_loses_at_most_the_bound(domain_id, parameters, tmp_path,
                                                         start_recorder, ros_domain,
                                                         reliability):
    """
    SIGKILL right after the 1500th step; bag_repair recovers all but the documented bound.

    Two topics at 1 kHz, as the simulation publishes them. With the defaults (chunk_size
    1 MiB, flush_interval 0.5 s) the timer bounds the loss: per topic 500 messages, plus up to
    2 DEPTH still in DDS. Without the timer all 1500 would be lost: they fill no 1 MiB chunk.
    With 4 KiB chunks and no timer flush, the chunk in progress bounds it: what fits in 4096
    bytes, plus 2 DEPTH per topic. What is recovered must be the first messages of each
    topic, unchanged, readable by rosbags.
    """
    domain = ros_domain(domain_id)
    path = tmp_path / 'bag'
    recorder = start_recorder(domain_id, f'bag_path:={path}', f'topics:={KILL_TOPICS!r}',
                              f'history_depth:={DEPTH}', *parameters)
    recorder.wait_for_line('recorder ready:')
    publishers = _publishers(domain, KILL_TOPICS)
    sent = _publish_steps(publishers, KILL_STEPS, 1.0 / CONTROL_PERIOD)
    recorder.process.send_signal(signal.SIGKILL)
    assert recorder.wait(test_recorder.EXIT_TIMEOUT_S) == -signal.SIGKILL
    assert not (path / 'metadata.yaml').exists()

    repair = _bag_repair(path)
    assert repair.returncode == 0, repair.stdout + repair.stderr
    assert (path / f'{path.name}_0.mcap.damaged').is_file()
    recovered = _assert_prefix(sent, path)
    assert bag_writer.bag_message_counts(path) == _recovered_counts(repair.stdout)
    assert all(0 <= count - recovered[topic] <= 1  # the warm-up message
               for topic, count in _recovered_counts(repair.stdout).items())
    lost = {topic: KILL_STEPS - count for topic, count in recovered.items()}
    if parameters:
        record = min(_record_size(messages[0]) for messages in sent.values())
        bound = 4096 // record + 1 + 2 * DEPTH * len(KILL_TOPICS)
        assert sum(lost.values()) <= bound, (lost, bound)
        case = 'chunk_size 4 KiB, no timer flush'
        measured = f'{sum(lost.values())} in all'
    else:
        bound = math.ceil(FLUSH_INTERVAL_DEFAULT / CONTROL_PERIOD) + 2 * DEPTH
        assert max(lost.values()) <= bound, (lost, bound)
        case = f'flush_interval {FLUSH_INTERVAL_DEFAULT} s'
        measured = f'{max(lost.values())} a topic'
    reliability(f'recorder SIGKILLed mid-recording ({case})',
                f'SIGKILL after {KILL_STEPS} messages on each of 2 topics at 1 kHz',
                'bag_repair rebuilt the bag; rosbags reads the first '
                + ', '.join(f'{count} of {topic}' for topic, count in recovered.items())
                + ', unchanged', f'{measured} (bound {bound})')


def test_disk_full_exits_3_and_leaves_a_repairable_prefix(tmp_path, start_recorder,
                                                          ros_domain, reliability):
    """
    A file size limit hit mid-recording: one error line, exit 3, a prefix bag_repair rebuilds.

    RLIMIT_FSIZE (set on the running recorder) stands in for a full disk: a write beyond it
    fails with EFBIG, as Python ignores SIGXFSZ (checked here: otherwise the signal would kill
    the recorder). The recorder must name the bag and the error in one line and exit 3; no
    metadata.yaml is written; the complete chunks before the limit come back as the first
    messages of each topic, and they fill at least half the limit.
    """
    limit = 256 * 1024  # [bytes]
    domain = ros_domain(DOMAIN_DISK_FULL)
    path = tmp_path / 'bag'
    recorder = start_recorder(DOMAIN_DISK_FULL, f'bag_path:={path}',
                              f'topics:={KILL_TOPICS!r}', 'chunk_size:=4096',
                              'compression:=none')
    recorder.wait_for_line('recorder ready:')
    pid = recorder.process.pid
    ignored = int(re.search(r'^SigIgn:\s*([0-9a-f]+)$',
                            Path(f'/proc/{pid}/status').read_text(), re.M).group(1), 16)
    assert ignored >> (signal.SIGXFSZ - 1) & 1, 'SIGXFSZ is not ignored by the recorder'
    resource.prlimit(pid, resource.RLIMIT_FSIZE, (limit, limit))
    publishers = _publishers(domain, KILL_TOPICS)
    sent = _publish_steps(publishers, 10 * KILL_STEPS, 1.0 / CONTROL_PERIOD,
                          stop=lambda: recorder.process.poll() is not None)
    assert recorder.wait(test_recorder.EXIT_TIMEOUT_S) == EXIT_WRITE_ERROR, recorder.output

    errors = [line for line in recorder.lines if '[ERROR]' in line]
    assert len(errors) == 1, recorder.output
    assert f'cannot write bag {path}: [Errno 27] File too large' in errors[0]
    assert f'bag_repair {path}' in errors[0]
    assert 'Traceback' not in recorder.output
    assert not (path / 'metadata.yaml').exists()
    assert os.path.getsize(path / f'{path.name}_0.mcap') <= limit

    repair = _bag_repair(path)
    assert repair.returncode == 0, repair.stdout + repair.stderr
    recovered = _assert_prefix(sent, path)
    payload = sum(_record_size(sent[topic][0]) * count for topic, count in recovered.items())
    assert payload >= limit // 2, recovered
    taken = int(re.search(r'took (\d+) messages', recorder.output).group(1))
    reliability('disk full while recording', f'RLIMIT_FSIZE of {limit // 1024} KiB on the '
                'recorder', 'one error line naming the bag and "[Errno 27] File too large", '
                'exit 3; bag_repair rebuilt the bag up to its last complete chunk',
                f'{taken - sum(bag_writer.bag_message_counts(path).values())} '
                'taken but not written')


def test_memory_stays_bounded_and_nothing_drops(tmp_path, start_recorder, ros_domain,
                                                reliability):
    """
    50 000 messages of 1 KiB raise the recorder's peak RSS by < 25 MiB, and all are recorded.

    Kept in memory they would need over 50 MB; the writer holds one chunk (1 MiB, a few
    copies of it while it is compressed) and DDS what the recorder has not taken yet, up to
    its history_depth per topic while it is behind; a recorder that keeps up holds almost
    none, so the bound leaves room for allocator noise and stays far below what retention
    costs. Four topics at the simulation's 1 kHz each (about 3900 messages/s reached).
    The peak (VmHWM) is read just before SIGINT, against the RSS once the recorder is ready
    and matched.
    """
    topics = ['/joint_states', '/effort_commands', '/energy', '/link_momenta']
    steps = 12_500
    filler = [0.125] * 126  # 128 doubles: 1 KiB of payload per message
    domain = ros_domain(DOMAIN_MEMORY)
    path = tmp_path / 'bag'
    recorder = start_recorder(DOMAIN_MEMORY, f'bag_path:={path}', f'topics:={topics!r}')
    recorder.wait_for_line('recorder ready:')
    publishers = _publishers(domain, topics)
    ready_kib = _status_kib(recorder.process.pid, 'VmRSS')
    started = time.monotonic()
    sent = _publish_steps(publishers, steps, 1.0 / CONTROL_PERIOD, filler)
    rate = len(topics) * steps / (time.monotonic() - started)
    time.sleep(0.5)  # let the recorder take the last ones (close() would take them too)
    growth_mib = (_status_kib(recorder.process.pid, 'VmHWM') - ready_kib) / 1024
    recorder.process.send_signal(signal.SIGINT)
    assert recorder.wait(test_recorder.EXIT_TIMEOUT_S) == 0, recorder.output

    assert growth_mib < 25, f'peak RSS grew by {growth_mib:.1f} MiB'
    # No gap (checked by _recorded) and none missing at the end: 0 dropped.
    counts = {topic: len(stored) for topic, stored in _recorded(path, topics).items()}
    assert counts == {topic: len(messages) for topic, messages in sent.items()}, (
        f'dropped at {rate:.0f} messages/s: {counts} of {steps} per topic')
    reliability('recorder memory under a stream', f'{sum(counts.values())} messages of 1 KiB '
                f'on {len(topics)} topics at {rate:.0f}/s', 'peak RSS '
                f'{growth_mib:.1f} MiB above the {ready_kib / 1024:.0f} MiB of the ready '
                'recorder (bound 25 MiB); every message in the bag', '0')


@pytest.mark.parametrize('fsync_every', [0, 3])
def test_fsync_every_nth_chunk(fsync_every, tmp_path, monkeypatch):
    """
    fsync_every = N forces every N-th chunk to the disk, 0 none; flush() ends a chunk early.

    os.fsync is counted, not done. Also without closing, the file holds every message written
    before the last flush(): what SIGKILL would leave, read by bag_repair's reader.
    """
    synced = []
    monkeypatch.setattr(os, 'fsync', synced.append)
    raw = serialize_message(_message('/energy', 1, [0.0] * 30))  # 256 bytes of doubles
    path = tmp_path / 'synced'
    writer = bag_writer.BagWriter(path, chunk_size=4096, compression='none',
                                  fsync_every=fsync_every)
    writer.add_topic('/energy', interface.ENERGY.type_name,
                     bag_writer.QosDescription.from_rclpy(interface.ENERGY.qos))
    for i in range(100):
        writer.write('/energy', raw, 1_000 + i)
    writer.flush()
    writer.write('/energy', raw, 2_000)  # in the next chunk, which nothing ends
    with bag_writer.BagWriter(tmp_path / 'copy') as copy:
        assert bag_repair.recover(path / 'synced_0.mcap', copy) == (
            {'/energy': 100}, 'the file ends without its summary')
    writer.close()
    with open(path / 'synced_0.mcap', 'rb') as stream:
        chunks = len(make_reader(stream).get_summary().chunk_indexes)
    assert chunks > 6  # 100 records of about 300 bytes in chunks of 4096, and the last one
    # Every chunk but the last, which close() wrote, went through a write() or flush().
    assert len(synced) == ((chunks - 1) // fsync_every if fsync_every else 0)


def test_bag_repair_refuses_a_directory_without_mcap(tmp_path):
    """No <name>_0.mcap: exit 1, one line naming the directory and the file; nothing made."""
    path = tmp_path / 'not_a_bag'
    path.mkdir()
    repair = _bag_repair(path)
    assert repair.returncode == 1
    assert repair.stdout == ''
    assert f'{path} holds no MCAP file not_a_bag_0.mcap' in repair.stderr
    assert list(path.iterdir()) == []


def test_bag_repair_leaves_a_complete_bag_alone(tmp_path):
    """A closed bag is reported complete (exit 0) and left byte for byte as it was."""
    path = tmp_path / 'complete'
    with bag_writer.BagWriter(path) as writer:
        writer.add_topic('/energy', interface.ENERGY.type_name,
                         bag_writer.QosDescription.from_rclpy(interface.ENERGY.qos))
        writer.write('/energy', serialize_message(_message('/energy', 1)), 1_000)
    before = {child.name: child.read_bytes() for child in path.iterdir()}
    repair = _bag_repair(path)
    assert repair.returncode == 0, repair.stderr
    assert 'complete; nothing to repair' in repair.stdout
    assert {child.name: child.read_bytes() for child in path.iterdir()} == before


@pytest.mark.parametrize('name, value, problem', [
    ('flush_interval', 0.0, 'out of range'),
    ('flush_interval', 7200.0, 'out of range'),
    ('flush_interval', 'soon', 'of the wrong type'),
    ('fsync_every', -1, 'out of range'),
    ('fsync_every', 2.5, 'of the wrong type'),
])
def test_bad_flush_parameters_are_refused(name, value, problem, tmp_path, ros_domain):
    """A bad flush_interval or fsync_every is refused, naming it, before any bag exists."""
    domain = ros_domain(DOMAIN_PARAMETERS)
    path = tmp_path / 'bag'
    with pytest.raises(ParameterError, match=f'{name} = {value!r} is {problem}'):
        Recorder(context=domain.context, parameter_overrides=[
            Parameter('bag_path', value=str(path)), Parameter(name, value=value)])
    assert not path.exists()
