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
The middleware's limit on lockstep: JointState round trips per second between two processes.

:usage: ``source scripts/env.sh && python -m bench.dds_pingpong [--duration S] [--repeats N]``

One process plays the plant: it publishes a /joint_states JointState of two joints (names,
position, velocity, effort, stamped with the step), waits for the answer and publishes the
next step when it comes, re-sending a step that got no answer in 0.25 s as the plant does.
The other plays one PID: it answers each state with one /effort_commands JointState of one
joint carrying the same stamp. Topics, types and QoS are interface.py's (STREAM_QOS); both
processes spin with ``spin_once(timeout_sec=0.1)`` loops as node_main.bounded_spin does, on
rclpy's default SingleThreadedExecutor or on rclpy.experimental.EventsExecutor.

:func:`round_trips_per_second` warms up for ``warmup`` s, then counts round trips in
``windows`` equal windows over ``duration`` s and returns the median window rate; ``__main__``
repeats that in fresh processes for each executor, alternating them, and prints median and
range. Prints figures, never asserts on time. Only loopback discovery
(ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST) on the domain given (default 200).

Both processes always end: a ping side that stalls reports it and exits, and each process is
stopped with SIGINT (after SIGCONT), then SIGTERM, then SIGKILL. After a SIGKILL the Fast DDS
shared-memory files made since the start that no process holds any more are removed (Fast
DDS removes its own on a clean exit); other files in /dev/shm are left alone.

The spread between runs on a shared machine is wide, hence medians and ranges over many
fresh runs, alternating the executors so that both see the same load; README (Performance)
holds the figures of a run and why the nodes spin in the EventsExecutor.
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

from harness.subprocess_lines import LineProcess

#: The repository root: the children run as ``python -m bench.dds_pingpong`` from there.
ROOT = Path(__file__).resolve().parents[1]
#: Executors to choose from: name -> what the report calls it.
EXECUTORS = {'single': 'SingleThreadedExecutor', 'events': 'EventsExecutor'}
#: Default ROS_DOMAIN_ID (this benchmark's range is 200 … 215).
DEFAULT_DOMAIN_ID = 200
#: Longest wait of one spin_once [s], as node_main.SPIN_WAKE_PERIOD.
SPIN_WAKE_PERIOD = 0.1
#: The plant re-sends a step with no answer after this long [s] (plant_node.RESEND_PERIOD).
RESEND_PERIOD = 0.25
#: Control period the stamps are made with [s] (the default 1 kHz).
CONTROL_PERIOD = 0.001
#: Longest wait for discovery to match both sides [s].
MATCH_TIMEOUT = 30.0
#: Longest wait for a process to start, or to exit after a signal [s].
START_TIMEOUT = 60.0
EXIT_TIMEOUT = 10.0
#: Line the echo side prints once its publisher and subscription exist.
READY = 'pingpong echo ready'


def _make_executor(kind):
    if kind == 'events':
        from rclpy.experimental import EventsExecutor
        return EventsExecutor()
    from rclpy.executors import SingleThreadedExecutor
    return SingleThreadedExecutor()


def _spin_until(executor, stop):
    """Spin with bounded waits until ``stop()`` or shutdown; return whether stop() ended it."""
    from rclpy.executors import ExternalShutdownException
    try:
        while executor.context.ok():
            if stop():
                return True
            executor.spin_once(timeout_sec=SPIN_WAKE_PERIOD)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RuntimeError:
        if executor.context.ok():  # not the shutdown race of ros2/ros2cli#854
            raise
    return False


def _run_echo(kind):
    """Answer every /joint_states with one /effort_commands until SIGINT/SIGTERM."""
    import rclpy
    from planar2dof_sim import interface
    from sensor_msgs.msg import JointState

    rclpy.init()
    node = rclpy.create_node('pingpong_echo')
    executor = _make_executor(kind)
    commands = node.create_publisher(interface.EFFORT_COMMANDS.type,
                                     interface.EFFORT_COMMANDS.name,
                                     interface.EFFORT_COMMANDS.qos)
    answered = [0]

    def on_state(msg):
        command = JointState(name=['joint1'], effort=[-0.5 * msg.position[0]])
        command.header.stamp = msg.header.stamp
        commands.publish(command)
        answered[0] += 1

    node.create_subscription(interface.JOINT_STATES.type, interface.JOINT_STATES.name,
                             on_state, interface.JOINT_STATES.qos)
    executor.add_node(node)
    print(READY, flush=True)
    start_cpu = time.process_time()
    try:
        _spin_until(executor, lambda: False)
    finally:
        cpu = time.process_time() - start_cpu
        executor.remove_node(node)
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    print(json.dumps({'answered': answered[0], 'cpu_s': cpu}), flush=True)


def _run_ping(kind, warmup, duration, windows):
    """Play the plant side; print one JSON line with the window rates and latencies."""
    import rclpy
    from planar2dof_sim import interface, lockstep
    from sensor_msgs.msg import JointState

    rclpy.init()
    node = rclpy.create_node('pingpong_plant')
    executor = _make_executor(kind)
    states = node.create_publisher(interface.JOINT_STATES.type, interface.JOINT_STATES.name,
                                   interface.JOINT_STATES.qos)
    run = {'step': 0, 'sent_at': 0.0, 'resends': 0, 'done': 0, 'boundaries': [],
           'latencies': [], 'measuring': False, 'finished': False}
    names = ['joint1', 'joint2']

    def publish_step():
        step = run['step']
        msg = JointState(name=names, position=[0.001 * step, -0.002 * step],
                         velocity=[0.5, -0.25], effort=[0.1, -0.1])
        msg.header.stamp = interface.step_stamp(step, CONTROL_PERIOD)
        run['sent_at'] = time.perf_counter()
        states.publish(msg)

    def on_command(msg):
        if run['finished'] or lockstep.stamp_step(msg.header.stamp,
                                                  CONTROL_PERIOD) != run['step']:
            return  # the answer to a re-sent step, already counted
        now = time.perf_counter()
        run['done'] += 1
        if run['measuring']:
            run['latencies'].append(now - run['sent_at'])
            if now >= run['next_boundary']:
                run['boundaries'].append((now, run['done']))
                if len(run['boundaries']) > windows:
                    run['finished'] = True
                    return
                run['next_boundary'] = run['start'] + len(run['boundaries']) * window
        elif now >= warmup_end:
            run['measuring'] = True
            run['start'] = now
            run['cpu_start'] = time.process_time()
            run['boundaries'].append((now, run['done']))
            run['next_boundary'] = now + window
        run['step'] += 1
        publish_step()

    def resend():
        if not run['finished'] and time.perf_counter() - run['sent_at'] >= RESEND_PERIOD:
            run['resends'] += 1
            publish_step()

    node.create_subscription(interface.EFFORT_COMMANDS.type, interface.EFFORT_COMMANDS.name,
                             on_command, interface.EFFORT_COMMANDS.qos)
    node.create_timer(RESEND_PERIOD, resend)
    executor.add_node(node)
    window = duration / windows
    result = {'executor': kind}
    try:
        deadline = time.monotonic() + MATCH_TIMEOUT
        matched = _spin_until(executor, lambda: time.monotonic() > deadline or (
            states.get_subscription_count() >= 1
            and node.count_publishers(interface.EFFORT_COMMANDS.name) >= 1))
        if not matched or time.monotonic() > deadline:
            result['error'] = f'no match within {MATCH_TIMEOUT} s'
        else:
            warmup_end = time.perf_counter() + warmup
            publish_step()
            limit = time.perf_counter() + warmup + duration + MATCH_TIMEOUT
            _spin_until(executor, lambda: run['finished'] or time.perf_counter() > limit)
            if not run['finished']:
                result['error'] = 'stalled: the measured windows did not complete'
            else:
                cpu = time.process_time() - run['cpu_start']
                marks = run['boundaries']
                rates = [(n1 - n0) / (t1 - t0) for (t0, n0), (t1, n1) in zip(marks, marks[1:])]
                measured = marks[-1][1] - marks[0][1]
                latencies = sorted(run['latencies'])
                result.update(
                    window_rates=rates, round_trips=measured,
                    seconds=marks[-1][0] - marks[0][0], resends=run['resends'],
                    cpu_us_per_round_trip=cpu / measured * 1e6,
                    latency_us={'p50': latencies[len(latencies) // 2] * 1e6,
                                'p99': latencies[int(len(latencies) * 0.99)] * 1e6,
                                'max': latencies[-1] * 1e6})
    finally:
        executor.remove_node(node)
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    print(json.dumps(result), flush=True)


def _shm_files():
    try:
        return set(os.listdir('/dev/shm'))
    except OSError:
        return set()


def _files_in_use():
    """Return the /dev/shm names some process holds open or mapped (Linux /proc)."""
    used = set()
    for pid in filter(str.isdigit, os.listdir('/proc')):
        try:
            for fd in os.listdir(f'/proc/{pid}/fd'):
                target = os.readlink(f'/proc/{pid}/fd/{fd}')
                if target.startswith('/dev/shm/'):
                    used.add(target[len('/dev/shm/'):])
            with open(f'/proc/{pid}/maps', encoding='utf-8', errors='replace') as maps:
                for line in maps:
                    if '/dev/shm/' in line:
                        used.add(line.rsplit('/dev/shm/', 1)[1].strip())
        except OSError:
            continue  # gone meanwhile, or not ours to read
    return used


def remove_orphaned_shm(before):
    """
    Remove Fast DDS shared-memory files made since ``before`` that no process holds.

    Only needed after a process had to be killed (SIGKILL skips Fast DDS's clean-up); files
    that existed before, or that a live process holds, are left alone.

    :return: the names removed
    """
    new = {name for name in _shm_files() - before if 'fastrtps' in name}
    if not new:
        return []
    orphaned = sorted(new - _files_in_use())
    for name in orphaned:
        try:
            os.unlink(os.path.join('/dev/shm', name))
        except OSError:
            pass
    return orphaned


def _start(args, env):
    """Start one side: this module in a process of its own, ``python -m`` from the root."""
    return LineProcess([sys.executable, '-m', __spec__.name] + args, env, cwd=ROOT)


def measure(executor='events', duration=5.0, domain_id=DEFAULT_DOMAIN_ID, warmup=1.0,
            windows=5):
    """
    Run one ping-pong between two fresh processes; return the ping side's report.

    :param executor: 'events' (rclpy.experimental.EventsExecutor) or 'single'
        (SingleThreadedExecutor), used by both processes.
    :param duration: measured time [s], after ``warmup`` [s] of round trips.
    :param domain_id: ROS_DOMAIN_ID of both processes (200 … 215 for this benchmark).
    :param windows: the measured time is split into this many windows.
    :return: dict with window_rates [round trips/s], round_trips, seconds, resends,
        cpu_us_per_round_trip (plant-like process, all its threads), latency_us, echo_cpu_s.
    :raises RuntimeError: a process failed, stalled or timed out (both are stopped anyway).
    """
    if executor not in EXECUTORS:
        raise ValueError(f'executor = {executor!r}: must be one of {", ".join(EXECUTORS)}')
    before = _shm_files()
    log_dir = tempfile.mkdtemp(prefix='pingpong_log_')
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain_id), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               ROS_LOG_DIR=log_dir, PYTHONUNBUFFERED='1')
    children = []
    try:
        echo = _start(['--role', 'echo', '--executor', executor], env)
        children.append(echo)
        echo.wait_for(READY, START_TIMEOUT)
        ping = _start(['--role', 'ping', '--executor', executor, '--duration', str(duration),
                       '--warmup', str(warmup), '--windows', str(windows)], env)
        children.append(ping)
        status = ping.finish(START_TIMEOUT + MATCH_TIMEOUT * 2 + warmup + duration,
                             EXIT_TIMEOUT)
        lines = [line for line in ping.lines if line.startswith('{')]
        if status != 0 or not lines:
            raise RuntimeError(f'ping side failed ({status}):\n{ping.output}')
        report = json.loads(lines[-1])
        if 'error' in report:
            raise RuntimeError(f'ping side: {report["error"]}')
        echo.stop(EXIT_TIMEOUT)
        echo_lines = [line for line in echo.lines if line.startswith('{')]
        if echo_lines:
            report['echo_cpu_s'] = json.loads(echo_lines[-1])['cpu_s']
        return report
    finally:
        for child in children:
            child.stop(EXIT_TIMEOUT)  # only reaps and closes one that has exited
        shutil.rmtree(log_dir, ignore_errors=True)
        if any(child.killed for child in children):
            removed = remove_orphaned_shm(before)
            print(f'killed a process; removed {len(removed)} orphaned shm files',
                  file=sys.stderr)


def round_trips_per_second(executor='events', duration=5.0, domain_id=DEFAULT_DOMAIN_ID):
    """
    Return the median round trips per second of one run (see :func:`measure`).

    One pair of fresh processes; 1 s of warm-up, then ``duration`` s in 5 windows, of which
    the median window rate is returned.
    """
    return statistics.median(measure(executor, duration, domain_id)['window_rates'])


def main():
    """Print the round trips per second of both executors (or run one side: --role)."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--role', choices=['ping', 'echo'], help=argparse.SUPPRESS)
    parser.add_argument('--executor', choices=list(EXECUTORS), default=None,
                        help='measure only this executor (default: both)')
    parser.add_argument('--duration', type=float, default=5.0, help='measured s per run')
    parser.add_argument('--warmup', type=float, default=1.0, help='s before measuring')
    parser.add_argument('--windows', type=int, default=5, help='windows per run')
    parser.add_argument('--repeats', type=int, default=5, help='runs per executor')
    parser.add_argument('--domain-id', type=int, default=DEFAULT_DOMAIN_ID)
    args = parser.parse_args()
    if args.role == 'echo':
        return _run_echo(args.executor or 'events')
    if args.role == 'ping':
        return _run_ping(args.executor or 'events', args.warmup, args.duration, args.windows)
    kinds = [args.executor] if args.executor else list(EXECUTORS)
    before = _shm_files()
    medians = {kind: [] for kind in kinds}
    print('executor                 run  round trips/s (median of windows, min … max)  '
          'latency p50/p99 [µs]  CPU µs/rt plant-like  load avg 1 min')
    for repeat in range(args.repeats):
        for kind in kinds:  # alternating, so a burst of load hits both alike
            report = measure(kind, args.duration, args.domain_id, args.warmup, args.windows)
            rates = report['window_rates']
            medians[kind].append(statistics.median(rates))
            latency = report['latency_us']
            print(f'{EXECUTORS[kind]:24} {repeat + 1:3}  {statistics.median(rates):8.0f} '
                  f'({min(rates):.0f} … {max(rates):.0f}){"":22}  '
                  f'{latency["p50"]:6.0f} / {latency["p99"]:6.0f}     '
                  f'{report["cpu_us_per_round_trip"]:6.0f}{"":16}{os.getloadavg()[0]:5.2f}',
                  flush=True)
    print()
    for kind in kinds:
        values = medians[kind]
        print(f'{EXECUTORS[kind]}: median {statistics.median(values):.0f} round trips/s over '
              f'{len(values)} runs (range {min(values):.0f} … {max(values):.0f})')
    left = sorted(name for name in _shm_files() - before - _files_in_use() if 'fastrtps' in name)
    print(f'Fast DDS shared-memory files new since the start and held by no process: {left}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
