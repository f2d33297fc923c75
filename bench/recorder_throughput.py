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
Messages per second the installed recorder takes into its bag with no message lost.

:usage: ``source scripts/env.sh && python -m bench.recorder_throughput [--seconds S]``

Each trial starts the ``recorder`` executable on a fresh bag, then a publisher process that
sends the node set's mix of one control step, 10 messages of the plant's and PIDs' types and
sizes (/clock, /joint_states, /link_poses, /link_momenta, /end_effector, /energy,
/joint1/reaction, /joint2/reaction, and /effort_commands twice) plus, every
SETPOINT_WINDOW steps, the trajectory's /setpoint window of as many points, step after step
at a given aggregate rate [messages/s] for a few seconds. It paces itself against
absolute perf_counter due times: it sleeps until a step is due and sends every step that is
due at once, so an overslept sleep makes a batch, not a drift (no busy wait: it would take
a CPU from the recorder on a 2-CPU machine). The messages are serialized before the clock
starts and published as CDR bytes, the publisher's cheapest way (``--objects``: message
objects, as the nodes publish). It reports the rate it achieved and its largest batch. Once
every subscriber acknowledged, the recorder gets SIGINT, and the bag's MCAP statistics are
compared with what was published, topic by topic.

:func:`max_sustained_rate` doubles the rate until a trial loses a message, then bisects; it
returns the highest achieved aggregate rate of a trial without loss. CPU time of the recorder
(all its threads: /proc/<pid>/stat, and its main Python thread alone:
/proc/<pid>/task/<pid>/stat) is taken over the publishing. Prints figures, never asserts on
time. Only loopback discovery (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST) on the domain given
(default 201). Processes are stopped as dds_pingpong's are (SIGINT, SIGTERM, SIGKILL:
harness.subprocess_lines), and its clean-up of Fast DDS shared-memory files runs after a
SIGKILL.

It prints, per trial, the rate asked and reached, what was lost or late, and the CPU per
message of the recorder (all threads and main thread) and of the publisher, with the load
average beside: the recorder's CPU per message falls as the rate rises, since a backlog is
taken many messages at a time (recorder_node._take_pending) instead of one executor round
each. README (Performance) holds the figures of a run.
"""

import argparse
import json
import os
from pathlib import Path
import shutil
import statistics
import sys
import tempfile
import time

from bench.dds_pingpong import remove_orphaned_shm
from harness.subprocess_lines import LineProcess

ROOT = Path(__file__).resolve().parents[1]
RECORDER = ROOT / 'install' / 'planar2dof_sim' / 'lib' / 'planar2dof_sim' / 'recorder'
#: Default ROS_DOMAIN_ID (this benchmark's range is 200 … 215).
DEFAULT_DOMAIN_ID = 201
#: Topics of one control step, in the plant's order; /effort_commands comes once per PID.
STEP_TOPICS = ['/clock', '/joint_states', '/link_poses', '/link_momenta', '/end_effector',
               '/energy', '/joint1/reaction', '/joint2/reaction',
               '/effort_commands', '/effort_commands']
#: Steps per /setpoint window (trajectory.setpoint_window's default); one window goes with
#: the first step of each.
SETPOINT_WINDOW = 100
RECORDED_TOPICS = list(dict.fromkeys(STEP_TOPICS)) + ['/setpoint']
#: Messages of the mix per control step, on average.
MESSAGES_PER_STEP = len(STEP_TOPICS) + 1 / SETPOINT_WINDOW
CONTROL_PERIOD = 0.001
START_TIMEOUT = 60.0  # interpreter, rclpy, DDS participant: slow on a busy machine
MATCH_TIMEOUT = 30.0
ACK_TIMEOUT = 30.0
EXIT_TIMEOUT = 30.0
READY = 'recorder ready:'
#: A step sent later than this after its due time counts as late [s].
LATE = 0.002
CLOCK_TICKS = os.sysconf('SC_CLK_TCK')


def _step_messages():
    """Return {topic: [message]} of one control step, as the node set fills them."""
    from builtin_interfaces.msg import Duration
    from geometry_msgs.msg import Point, PointStamped, Pose, PoseArray, Quaternion
    from geometry_msgs.msg import WrenchStamped
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64MultiArray, MultiArrayDimension, MultiArrayLayout
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    def matrix(n_rows, n_cols, labels):
        layout = MultiArrayLayout(dim=[
            MultiArrayDimension(label=labels[0], size=n_rows, stride=n_rows * n_cols),
            MultiArrayDimension(label=labels[1], size=n_cols, stride=n_cols)])
        return Float64MultiArray(layout=layout,
                                 data=[0.1 * i + 0.123456789 for i in range(n_rows * n_cols)])

    poses = PoseArray(poses=[Pose(position=Point(x=0.2 * i, y=-0.1, z=0.0),
                                  orientation=Quaternion(w=0.9, x=0.0, y=0.0, z=0.43))
                             for i in range(2)])
    poses.header.frame_id = 'world'
    tip = PointStamped(point=Point(x=0.4, y=-0.3, z=0.0))
    tip.header.frame_id = 'world'
    wrenches = []
    for name in ('joint1', 'joint2'):
        wrench = WrenchStamped()
        wrench.header.frame_id = name
        wrench.wrench.force.x, wrench.wrench.force.y = 1.5, -9.81
        wrench.wrench.torque.z = 0.75
        wrenches.append(wrench)
    setpoint = JointTrajectory(joint_names=['joint1', 'joint2'], points=[JointTrajectoryPoint(
        positions=[0.3, -0.2], velocities=[0.1, 0.05], accelerations=[0.01, -0.02],
        time_from_start=Duration(sec=0, nanosec=round(i * CONTROL_PERIOD * 1e9)))
        for i in range(SETPOINT_WINDOW)])
    return {
        '/clock': [Clock()],
        '/joint_states': [JointState(name=['joint1', 'joint2'], position=[0.3, -0.2],
                                     velocity=[0.1, 0.05], effort=[1.25, -0.5])],
        '/link_poses': [poses],
        '/link_momenta': [matrix(2, 3, ('link', 'component'))],
        '/end_effector': [tip],
        '/energy': [matrix(1, 8, ('sample', 'value'))],
        '/joint1/reaction': [wrenches[0]],
        '/joint2/reaction': [wrenches[1]],
        '/setpoint': [setpoint],
        '/effort_commands': [JointState(name=[joint], effort=[0.5]) for joint in
                             ('joint1', 'joint2')],
    }


def _emit(**event):
    print(json.dumps(event), flush=True)


def _event(publisher, name, timeout):
    """Return the publisher's next JSON event line (see _emit), which must be ``name``."""
    event = json.loads(publisher.wait_for('{"event"', timeout))
    if event['event'] != name:
        raise RuntimeError(f'expected {name!r}, got {event}')
    return event


def _run_publisher(rate, seconds, objects=False):
    """
    Publish the step mix at ``rate`` messages/s for ``seconds``; report on stdout.

    Every step's messages are serialized before the clock starts and published as CDR bytes
    (cheaper than publishing a message object, which rclpy serializes on every publish),
    so that the publisher leaves more of the CPUs to the recorder; ``objects`` publishes
    message objects stamped step by step instead, as the nodes do.
    """
    import rclpy
    from rclpy.duration import Duration
    from rclpy.serialization import serialize_message
    from planar2dof_sim import interface

    rclpy.init()
    node = rclpy.create_node('throughput_publisher')
    table = {interface.resolve(topic.name): topic for topic in interface.all_topics(2)}
    messages = _step_messages()
    publishers = {name: node.create_publisher(table[name].type, name, table[name].qos)
                  for name in RECORDED_TOPICS}
    every_step = [(publishers[name], msg) for name in dict.fromkeys(STEP_TOPICS)
                  for msg in messages[name]]
    window = [(publishers['/setpoint'], msg) for msg in messages['/setpoint']]

    def stamp(step):
        plan = every_step + (window if step % SETPOINT_WINDOW == 0 else [])
        time_stamp = interface.step_stamp(step, CONTROL_PERIOD)
        for _, msg in plan:
            if hasattr(msg, 'clock'):
                msg.clock = time_stamp
            elif hasattr(msg, 'header'):
                msg.header.stamp = time_stamp
        return plan

    try:
        deadline = time.monotonic() + MATCH_TIMEOUT
        while not all(p.get_subscription_count() >= 1 for p in publishers.values()):
            if time.monotonic() > deadline:
                _emit(event='error', error=f'no subscriber matched within {MATCH_TIMEOUT} s')
                return 1
            time.sleep(0.01)
        n_steps = max(1, round(rate * seconds / MESSAGES_PER_STEP))
        if objects:
            steps = map(stamp, range(n_steps))
        else:
            steps = iter([[(publisher, serialize_message(msg)) for publisher, msg in stamp(step)]
                          for step in range(n_steps)])
        period = MESSAGES_PER_STEP / rate
        late_steps = batch = max_batch = 0
        _emit(event='start')
        start_cpu = time.process_time()
        t0 = time.perf_counter()
        for step, items in enumerate(steps):
            due = t0 + step * period
            now = time.perf_counter()
            if now < due:
                time.sleep(due - now)  # no busy wait: it would take a CPU from the recorder
                batch = 0
            elif now - due > LATE:
                late_steps += 1
            batch += 1
            max_batch = max(max_batch, batch)
            for publisher, item in items:
                publisher.publish(item)
        elapsed = time.perf_counter() - t0
        cpu = time.process_time() - start_cpu
        counts = {name: n_steps * len(messages[name]) for name in dict.fromkeys(STEP_TOPICS)}
        counts['/setpoint'] = -(-n_steps // SETPOINT_WINDOW) * len(messages['/setpoint'])
        total = sum(counts.values())
        _emit(event='published', counts=counts, seconds=elapsed,
              achieved_rate=total / elapsed, late_steps=late_steps, max_batch=max_batch,
              publisher_cpu_us_per_message=cpu / total * 1e6)
        deadline = time.monotonic() + ACK_TIMEOUT
        acked = all(p.wait_for_all_acked(Duration(seconds=max(0.0, deadline - time.monotonic())))
                    for p in publishers.values())
        _emit(event='acked', acked=acked)
        return 0
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def cpu_seconds(pid):
    """Return (all threads, main thread) CPU time [s] of a process, utime + stime."""
    def ticks(path):
        with open(path, encoding='utf-8') as stream:
            fields = stream.read().rsplit(')', 1)[1].split()
        return int(fields[11]) + int(fields[12])  # fields 14, 15 of proc(5)
    return (ticks(f'/proc/{pid}/stat') / CLOCK_TICKS,
            ticks(f'/proc/{pid}/task/{pid}/stat') / CLOCK_TICKS)


def trial(rate, seconds=4.0, domain_id=DEFAULT_DOMAIN_ID, compression='zstd',
          objects=False):
    """
    Run the recorder against the step mix at ``rate`` messages/s; return what happened.

    :param rate: requested aggregate rate [messages/s over all topics].
    :param seconds: publishing time [s].
    :param domain_id: ROS_DOMAIN_ID of both processes (200 … 215 for this benchmark).
    :param compression: the recorder's ``compression`` parameter.
    :param objects: publish message objects rather than bytes serialized ahead (see
        :func:`_run_publisher`).
    :return: dict: requested_rate, achieved_rate [messages/s], published and recorded
        {topic: count}, lost (total), late_steps (over LATE late), max_batch (most steps
        sent without a sleep between them), recorder_cpu_us_per_message (all threads,
        and main_thread_ over the publishing), recorder_cpu_share (all threads, CPU s per s).
    :raises RuntimeError: a process failed or timed out (both are stopped anyway).
    """
    from planar2dof_sim.bag.writer import bag_message_counts
    if not os.access(RECORDER, os.X_OK):
        raise RuntimeError(f'{RECORDER} is missing: run scripts/setup.sh (colcon build)')
    folder = tempfile.mkdtemp(prefix='recorder_throughput_')
    bag_path = os.path.join(folder, 'bag')
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain_id), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               ROS_LOG_DIR=os.path.join(folder, 'log'), PYTHONUNBUFFERED='1',
               RCUTILS_COLORIZED_OUTPUT='0')
    topics = '[' + ','.join(f"'{name}'" for name in RECORDED_TOPICS) + ']'
    recorder = publisher = None
    shm_before = set(os.listdir('/dev/shm')) if os.path.isdir('/dev/shm') else set()
    try:
        recorder = LineProcess([str(RECORDER), '--ros-args', '-p', f'bag_path:={bag_path}',
                                '-p', f'topics:={topics}', '-p', f'compression:={compression}'],
                               env)
        recorder.wait_for(READY, START_TIMEOUT)
        publisher = LineProcess([sys.executable, '-m', __spec__.name, '--role', 'publisher',
                                 '--rate', str(rate), '--seconds', str(seconds)]
                                + (['--objects'] if objects else []), env, cwd=ROOT)
        _event(publisher, 'start', START_TIMEOUT + MATCH_TIMEOUT)
        cpu_start, wall_start = cpu_seconds(recorder.process.pid), time.monotonic()
        published = _event(publisher, 'published', seconds * 3 + 30)
        cpu_end, wall_end = cpu_seconds(recorder.process.pid), time.monotonic()
        acked = _event(publisher, 'acked', ACK_TIMEOUT + 10)['acked']
        if publisher.finish(EXIT_TIMEOUT, EXIT_TIMEOUT) != 0:
            raise RuntimeError(f'publisher failed:\n{publisher.output}')
        time.sleep(0.2)  # let the recorder's spin take what was acknowledged last
        status = recorder.stop(EXIT_TIMEOUT)
        if status != 0:
            raise RuntimeError(f'recorder exited {status}:\n{recorder.output}')
        recorded = bag_message_counts(bag_path)
        total_recorded = sum(recorded.values())
        lost = sum(max(0, count - recorded.get(name, 0))
                   for name, count in published['counts'].items())
        return {
            'requested_rate': rate, 'achieved_rate': published['achieved_rate'],
            'seconds': published['seconds'], 'late_steps': published['late_steps'],
            'max_batch': published['max_batch'],
            'published': published['counts'], 'recorded': recorded, 'lost': lost,
            'acked': acked, 'publisher_cpu_us_per_message':
                published['publisher_cpu_us_per_message'],
            'recorder_cpu_us_per_message': (cpu_end[0] - cpu_start[0]) / total_recorded * 1e6,
            'recorder_main_thread_cpu_us_per_message':
                (cpu_end[1] - cpu_start[1]) / total_recorded * 1e6,
            'recorder_cpu_share': (cpu_end[0] - cpu_start[0]) / (wall_end - wall_start),
            'recorder_main_thread_cpu_share':
                (cpu_end[1] - cpu_start[1]) / (wall_end - wall_start)}
    finally:
        children = [child for child in (publisher, recorder) if child is not None]
        for child in children:
            child.stop(EXIT_TIMEOUT)  # only reaps and closes one that has exited
        shutil.rmtree(folder, ignore_errors=True)
        if any(child.killed for child in children):
            removed = remove_orphaned_shm(shm_before)
            print(f'killed a process; removed {len(removed)} orphaned shm files',
                  file=sys.stderr)


def max_sustained_rate(start=1000.0, seconds=4.0, domain_id=DEFAULT_DOMAIN_ID, bisections=4,
                       ceiling=200_000.0, report=None, compression='zstd', objects=False):
    """
    Return the highest achieved aggregate rate [messages/s] of a trial that lost nothing.

    Doubles the requested rate from ``start`` until a trial loses a message (or ``ceiling``),
    then bisects ``bisections`` times between the last good and the first bad rate. One trial
    per rate: on a busy machine the boundary moves from run to run.

    :param report: callable(trial dict) called after every trial, e.g. to print it.
    :return: (best achieved rate or 0.0 if none passed, [trial dicts])
    """
    trials = []

    def run(rate):
        result = trial(rate, seconds, domain_id, compression, objects)
        trials.append(result)
        if report is not None:
            report(result)
        return result['lost'] == 0

    good, bad = None, None
    rate = start
    while rate <= ceiling:
        if run(rate):
            good = rate
            rate *= 2
        else:
            bad = rate
            break
    if good is not None and bad is not None:
        for _ in range(bisections):
            middle = (good + bad) / 2
            if run(middle):
                good = middle
            else:
                bad = middle
    passed = [t['achieved_rate'] for t in trials if t['lost'] == 0]
    return (max(passed) if passed else 0.0), trials


def _print_trial(result):
    print(f'{result["requested_rate"]:10.0f} {result["achieved_rate"]:10.0f} '
          f'{sum(result["published"].values()):8d} {sum(result["recorded"].values()):8d} '
          f'{result["lost"]:6d} {result["late_steps"]:6d} {result["max_batch"]:5d} '
          f'{result["recorder_cpu_us_per_message"]:8.1f} '
          f'{result["recorder_main_thread_cpu_us_per_message"]:8.1f} '
          f'{result["recorder_cpu_share"]:6.2f} {result["recorder_main_thread_cpu_share"]:6.2f} '
          f'{result["publisher_cpu_us_per_message"]:7.1f} {os.getloadavg()[0]:5.2f}', flush=True)
    if result['lost']:
        lost = {name: count - result['recorded'].get(name, 0)
                for name, count in result['published'].items()
                if count != result['recorded'].get(name, 0)}
        print(f'{"":10} lost per topic: {lost}', flush=True)


def main():
    """Print the trials of max_sustained_rate and its result (or publish: --role)."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--role', choices=['publisher'], help=argparse.SUPPRESS)
    parser.add_argument('--rate', type=float, help='one trial at this rate [messages/s]')
    parser.add_argument('--start', type=float, default=1000.0, help='first rate [messages/s]')
    parser.add_argument('--seconds', type=float, default=4.0, help='publishing s per trial')
    parser.add_argument('--bisections', type=int, default=4)
    parser.add_argument('--repeats', type=int, default=1, help='searches to run')
    parser.add_argument('--objects', action='store_true',
                        help='publish message objects, not bytes serialized ahead')
    parser.add_argument('--compression', default='zstd', choices=['zstd', 'lz4', 'none'])
    parser.add_argument('--domain-id', type=int, default=DEFAULT_DOMAIN_ID)
    args = parser.parse_args()
    if args.role == 'publisher':
        return _run_publisher(args.rate, args.seconds, args.objects)
    print(f'{MESSAGES_PER_STEP:g} messages per step on {len(RECORDED_TOPICS)} topics, '
          f'{args.seconds:g} s per trial, compression {args.compression}, '
          f'{"message objects" if args.objects else "serialized ahead"}; CPU over the '
          'publishing')
    print('  req msg/s  got msg/s     sent recorded   lost   late batch  rec µs/m main µs/m '
          ' rec%  main%  pub µs/m  load')
    if args.rate:
        _print_trial(trial(args.rate, args.seconds, args.domain_id, args.compression,
                           args.objects))
        return 0
    results = []
    for search in range(args.repeats):
        best, trials = max_sustained_rate(args.start, args.seconds, args.domain_id,
                                          args.bisections, report=_print_trial,
                                          compression=args.compression, objects=args.objects)
        results.append(best)
        print(f'search {search + 1}: highest achieved rate with 0 lost: {best:.0f} messages/s '
              f'({best / MESSAGES_PER_STEP:.0f} control steps/s) over {len(trials)} trials',
              flush=True)
    if len(results) > 1:
        print(f'median of {len(results)} searches: {statistics.median(results):.0f} messages/s '
              f'(range {min(results):.0f} … {max(results):.0f})')
    return 0


if __name__ == '__main__':
    sys.exit(main())
