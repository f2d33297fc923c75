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
Faults injected into the running node set (real processes, loopback, own domains).

Domains 120–129 belong to this file.
"""

import math
import os
from pathlib import Path
import shutil
import signal
import subprocess
import time

from harness.bag_checks import read_with_rosbags
from harness.node_set import (joint_states, node_environment, run_node_set, run_with_flood,
                              start, start_pid, stop, wait_for_line)
import numpy as np
from planar2dof_sim import closed_loop, interface, params
import pytest
from sensor_msgs.msg import JointState

ROOT = Path(__file__).resolve().parents[1]
SHORT = 0.5  # [s] of sim time: enough steps for a fault to land mid-run
FLOOD_RATE = 3000  # bad commands per second of wall time
#: [s] of sim time of the flooded run: at a real-time factor above 1 it must outlast the
#: flooder's own discovery (up to a few seconds) by several seconds of flooding.
FLOOD_DURATION = 8.0
#: The diagnostics topic as a bag of the root namespace names it.
DIAGNOSTICS = interface.resolve(interface.DIAGNOSTICS.name)


def flood(domain_id, stop_event, sent):
    """Publish FLOOD_RATE malformed effort commands per second until told to stop."""
    import rclpy
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain_id)
    node = rclpy.create_node('flooder', context=context)
    publisher = node.create_publisher(JointState, interface.EFFORT_COMMANDS.name,
                                      interface.EFFORT_COMMANDS.qos)
    bad = [JointState(name=['joint1'], effort=[math.nan]),
           JointState(name=['joint2'], effort=[math.inf]),
           JointState(name=['joint9'], effort=[1.0]),
           JointState(name=['joint1', 'joint1'], effort=[1.0, 1.0]),
           JointState(name=['joint1'], effort=[])]
    far_future = JointState(name=['joint1'], effort=[1e6])
    far_future.header.stamp.sec = 10_000  # a finite, huge effort for a step never current
    bad.append(far_future)
    burst = 30  # messages per burst, FLOOD_RATE / burst bursts per second
    started = time.monotonic()
    try:
        while not stop_event.is_set():
            for i in range(burst):
                publisher.publish(bad[(sent[0] + i) % len(bad)])
            sent[0] += burst
            time.sleep(max(0.0, started + sent[0] / FLOOD_RATE - time.monotonic()))
            sent[1] = time.monotonic() - started
    finally:
        node.destroy_node()
        rclpy.shutdown(context=context)


def test_flood_of_bad_commands_changes_nothing(tmp_path, reliability):
    """Prove 3000 bad commands per second are rejected, never applied, and the run ends."""
    sent = [0, 0.0]  # messages, seconds of flooding
    bag, codes, logs = run_with_flood(tmp_path, 120, flood, sent,
                                      ['-p', f'run_duration:={FLOOD_DURATION}'])
    rate = sent[0] / sent[1]
    assert all(code == 0 for code in codes.values()), codes
    assert rate > 0.9 * FLOOD_RATE, f'the flood reached only {rate:.0f} messages/s'
    record = closed_loop.run(params.load(overrides={'run_duration': FLOOD_DURATION}))
    states = joint_states(bag)
    ros_q = np.array([states[k][0] for k in sorted(states)])
    assert np.max(np.abs(ros_q - record.q)) <= 1e-9  # not one bad command was applied
    plant_log = (logs / 'plant.log').read_text()
    assert 'rejected effort commands: malformed' in plant_log
    messages, _times, _connections = read_with_rosbags(bag)
    reports = [s for array in messages[DIAGNOSTICS] for s in array.status
               if s.name == 'plant: effort commands']
    assert reports, 'no diagnostics report of the rejected commands'
    counts = {kv.key: int(kv.value) for kv in reports[-1].values}
    assert counts['non_finite'] > 0 and counts['malformed'] > 0
    assert counts['unknown_joint'] > 0 and counts['wrong_step'] > 0
    listing = ', '.join(f'{reason} {count}' for reason, count in counts.items())
    reliability('flood of bad effort commands (lockstep)',
                f'{sent[0]} commands at {rate:.0f}/s: NaN, ±inf, unknown joint, wrong size, '
                'wrong step',
                f'run completed; joint angles equal the clean offline run (≤ 1e-9 rad); '
                f'plant counted {listing}')


def kill_pid2_and_restart(after):
    """Return a fault: SIGKILL pid2, wait for the plant to report it, restart after ``after``."""
    def fault(processes, common, env, logs):
        for name, line in (('trajectory', 'streaming setpoints'), ('pid1', 'answering'),
                           ('pid2', 'answering')):
            wait_for_line(logs, name, line, processes[name])  # the loop runs, then the fault
        time.sleep(0.2)
        os.killpg(processes['pid2'].pid, signal.SIGKILL)
        processes['pid2'].wait()
        wait_for_line(logs, 'plant', 'no command from joint2', processes['plant'])
        time.sleep(after)
        processes['pid2_restarted'] = start_pid(2, common, env, logs, 'pid2_restarted')
        processes['pid2'] = processes.pop('pid2_restarted')
    return fault


# Realtime runs on the wall clock (about 1 s per simulated s) while the restarted PID
# starts (2 s under load) and discovers its peers (seen to take over 5 s on a busy fresh
# CI machine): its run must outlast the kill, the 0.5 s timeout, the 0.5 s before the
# restart and all of that.
@pytest.mark.parametrize('mode, domain_id, says, duration', [
    ('lockstep', 121, 'lockstep waits at step', SHORT),
    ('realtime', 122, 'applying the safe torque 0 N·m', 20.0),
])
def test_killed_pid_is_reported_and_a_restart_resumes(tmp_path, mode, domain_id, says,
                                                      duration, reliability):
    """Prove a SIGKILLed PID is named by the watchdog, and restarting it lets the run end."""
    bag, codes, logs = run_node_set(
        tmp_path, domain_id, ['-p', f'run_duration:={duration}', '-p', f'plant.mode:={mode}'],
        kill_pid2_and_restart(after=0.5))
    plant_log = (logs / 'plant.log').read_text()
    assert f'no command from joint2 for more than 0.5 s: {says}' in plant_log
    assert 'commands from joint2 resumed' in plant_log
    assert codes['plant'] == 0 and 'run complete' in plant_log
    messages, _times, _connections = read_with_rosbags(bag)
    watchdog = [s for array in messages[DIAGNOSTICS] for s in array.status
                if s.name == 'plant: command watchdog']
    # ERROR naming joint2 first; OK once it resumed. (Realtime under load may report other
    # joints late in between: a PID starting up competes for the 2 CPUs.)
    assert watchdog[0].level == 2 and 'joint2' in watchdog[0].message
    assert watchdog[-1].level == 0
    assert max(joint_states(bag)) == round(duration / 1e-3)
    reliability(f'PID of joint2 SIGKILLed mid-run ({mode})', 'SIGKILL, restart after 0.5 s',
                f'watchdog named joint2 after 0.5 s ({says}); resumed on restart; run '
                'completed, exit 0', '0 (bag complete)')


def test_non_finite_model_stops_the_plant_without_publishing_nan(tmp_path, reliability):
    """Prove absurd parameters stop the plant with status 1, a report, and no NaN sent."""
    bag, codes, logs = run_node_set(tmp_path, 123, ['-p', 'gravity:=1.0e300'])
    assert codes['plant'] == 1
    assert 'integration failed' in (logs / 'plant.log').read_text()
    states = joint_states(bag)
    assert all(np.all(np.isfinite(np.array(s[0] + s[1]))) for s in states.values())
    messages, _times, _connections = read_with_rosbags(bag)
    errors = [s for array in messages[DIAGNOSTICS] for s in array.status
              if s.level == 2 and s.name == 'plant: model']
    assert errors and 'integration failed' in errors[0].message
    reliability('non-finite model state', 'gravity = 1e300 m/s²',
                f'plant stopped at step {max(states)}, exit 1, diagnostics ERROR, no NaN '
                'published', '0')


def shared_memory():
    """Return the Fast DDS shared-memory files in /dev/shm."""
    prefixes = ('fastrtps', 'fast_datasharing')
    return {p.name for p in Path('/dev/shm').iterdir() if p.name.startswith(prefixes)}


@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_every_node_exits_within_a_second_and_cleans_up(tmp_path, signum, reliability):
    """Prove each node exits 0 within 1 s of SIGINT/SIGTERM and leaves no shm segments."""
    env = node_environment(124 if signum == signal.SIGINT else 125)
    logs = tmp_path
    before = shared_memory()
    exits = {}
    processes = {
        'recorder': start('recorder', ['recorder', '--ros-args', '-p',
                                       f'bag_path:={tmp_path / "bag"}'], env, logs),
        'trajectory': start('trajectory', ['trajectory', '--ros-args'], env, logs),
        'pid1': start_pid(1, [], env, logs),
        'plant': start('plant', ['plant', '--ros-args'], env, logs),
    }
    try:
        for name, line in (('recorder', 'recorder ready:'), ('trajectory', 'knots at'),
                           ('pid1', 'anti-windup'), ('plant', 'run starts')):
            wait_for_line(logs, name, line, processes[name])
        for name, process in processes.items():
            sent = time.monotonic()
            os.killpg(process.pid, signum)
            code = process.wait(10)
            elapsed = time.monotonic() - sent
            assert code == 0, (name, code, (logs / f'{name}.log').read_text()[-1500:])
            assert elapsed < 1.0, f'{name} took {elapsed:.2f} s to exit'
            exits[name] = elapsed
    finally:
        stop(processes)
    assert shared_memory() - before == set()
    reliability(f'{signal.Signals(signum).name} to every node', 'recorder, trajectory, pid, plant',
                'exit 0 within ' + ', '.join(f'{n} {t:.2f} s' for n, t in exits.items())
                + '; no shared-memory segments left', '0')


def test_launcher_notices_a_dead_node_and_exits_non_zero(tmp_path, reliability):
    """Prove launch.sh stops the rest cleanly and fails when a node dies mid-run."""
    env = node_environment(126)
    # One process per node: a node that dies alone (in one process, the set dies together).
    launcher = subprocess.Popen(
        [str(ROOT / 'launch.sh'), '--separate-processes', '--duration', '5', '--bag',
         f'fault_{os.getpid()}'],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
        start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        output = ''
        while 'run starts' not in output:
            line = launcher.stdout.readline()
            assert line and time.monotonic() < deadline, output
            output += line
        pid2 = subprocess.run(['pgrep', '-f', '__node:=pid_joint2'], capture_output=True,
                              text=True).stdout.split()
        pid2 = [p for p in pid2 if int(p) != os.getpid()]
        assert pid2, 'pid_joint2 not found'
        os.kill(int(pid2[0]), signal.SIGKILL)
        rest, _ = launcher.communicate(timeout=120)
        output += rest
    finally:
        if launcher.poll() is None:
            os.killpg(launcher.pid, signal.SIGKILL)
    assert launcher.returncode != 0
    assert 'pid_joint2 died during the run' in output
    leftovers = subprocess.run(['pgrep', '-f', f'bag_path:={ROOT}/bags/fault_{os.getpid()}'],
                               capture_output=True, text=True).stdout.split()
    assert not leftovers, 'the recorder outlived the launcher'
    bag = ROOT / 'bags' / f'fault_{os.getpid()}'
    assert (bag / 'metadata.yaml').exists()
    shutil.rmtree(bag)
    reliability('node dies under launch.sh', 'SIGKILL to pid_joint2',
                f'launch.sh named it, stopped the rest, exit {launcher.returncode}; bag '
                'finalised', '0')
