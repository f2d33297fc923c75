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
The realtime plant as a user meets it: beside a busy core, alone, with passing controllers.

Real processes, loopback discovery, their own domains.

Domains 10–19 belong to this file.
"""

import os
import re
import signal
import subprocess
import sys
import time

from harness.node_set import (joint_states, max_error_deg, node_environment,
                              published_and_recorded, run_node_set, start, start_pid, stop,
                              wait_for_line)
import numpy as np
from planar2dof_sim import closed_loop, interface, params
import pytest
from sensor_msgs.msg import JointState

PAPER_RUN = 10.0  # [s] of sim time: the whole maneuver


def busy_core():
    """Start a CPU-bound child at normal priority (a compile, a browser tab)."""
    return subprocess.Popen([sys.executable, '-c', 'while True: pass'])


@pytest.mark.parametrize('hog', [False, True], ids=['calm', 'beside_a_busy_core'])
def test_paced_realtime_tracks_as_lockstep_and_loses_nothing(tmp_path, hog, reliability):
    """Prove a realtime run equals the offline loop, tracks, and the bag holds everything."""
    hogs = []

    def start_hog(_processes, _common, _env, _logs):
        if hog:
            hogs.append(busy_core())

    try:
        bag, codes, logs = run_node_set(
            tmp_path, 10 + hog, ['-p', 'plant.mode:=realtime', '-p',
                                 f'run_duration:={PAPER_RUN}'], start_hog)
    finally:
        for process in hogs:
            process.kill()
            process.wait()
    plant_log = (logs / 'plant.log').read_text()
    assert all(code == 0 for code in codes.values()), (codes, plant_log[-2000:])
    assert 'no command from' not in plant_log, 'the watchdog fired'
    values = params.load(overrides={'run_duration': PAPER_RUN})
    states = joint_states(bag)
    assert sorted(states) == list(range(round(PAPER_RUN / values['control_period']) + 1))
    error = max_error_deg(states, values)
    assert np.all(error <= 0.05), f'max tracking error {error} deg'
    record = closed_loop.run(values)
    ros_q = np.array([states[k][0] for k in sorted(states)])
    assert np.max(np.abs(ros_q - record.q)) <= 1e-9  # no stale command was ever applied
    pairs = published_and_recorded(bag)
    short = {topic: pair for topic, pair in pairs.items() if pair[0] != pair[1]}
    assert not short, f'(published, recorded) differ: {short}'
    factor = float(plant_log.split('real-time factor ')[-1].split()[0])
    print(f'realtime {"beside a busy core" if hog else "calm"}: real-time factor {factor:.3f}, '
          f'max tracking error {error[0]:.4f}° / {error[1]:.4f}°')
    reliability(f'realtime run of the paper maneuver{" beside a busy core" if hog else ""}',
                '10 s, recorder on' + (', one CPU-bound process' if hog else ''),
                f'equal to simulate (≤ 1e-9 rad), max error {error.max():.4f}°, no watchdog, '
                f'real-time factor {factor:.2f}', '0')


def test_a_stalled_recorder_is_waited_for_and_loses_nothing(tmp_path, reliability):
    """Prove the plant waits for a recorder stopped mid-run, and the bag is complete."""
    stalled = 1.5  # [s] of wall time, far more than the writers' history lasts at 1 kHz

    def stall_recorder(processes, _common, _env, logs):
        wait_for_line(logs, 'plant', 'plant: t = 1.000 s', processes['plant'])
        os.kill(processes['recorder'].pid, signal.SIGSTOP)
        time.sleep(stalled)
        os.kill(processes['recorder'].pid, signal.SIGCONT)

    bag, codes, logs = run_node_set(tmp_path, 14, ['-p', 'plant.mode:=realtime', '-p',
                                                   'run_duration:=4.0'], stall_recorder)
    plant_log = (logs / 'plant.log').read_text()
    assert all(code == 0 for code in codes.values()), (codes, plant_log[-2000:])
    assert 'no longer waiting for it' not in plant_log
    pairs = published_and_recorded(bag)
    assert all(published == recorded for published, recorded in pairs.values()), {
        topic: pair for topic, pair in pairs.items() if pair[0] != pair[1]}
    assert sorted(joint_states(bag)) == list(range(4001))
    reliability('recorder stopped mid-run (realtime)', f'SIGSTOP for {stalled:g} s, then SIGCONT',
                'the plant waited for it (at most 500 steps ahead); run completed, exit 0',
                '0 (bag complete)')


class JointStateCounter:
    """A subscriber in the test process counting /joint_states (its own context)."""

    def __init__(self, domain_id):
        import rclpy
        self.rclpy = rclpy
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.node = rclpy.create_node('joint_state_counter', context=self.context)
        self.arrivals = []
        self.node.create_subscription(JointState, interface.JOINT_STATES.name,
                                      lambda msg: self.arrivals.append(time.monotonic()),
                                      interface.JOINT_STATES.qos)

    def spin(self, seconds):
        """Take messages for ``seconds`` of wall time."""
        from rclpy.executors import SingleThreadedExecutor
        executor = SingleThreadedExecutor(context=self.context)
        executor.add_node(self.node)
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.05)
        executor.remove_node(self.node)

    def close(self):
        """Destroy the node and its context."""
        self.node.destroy_node()
        self.rclpy.shutdown(context=self.context)


def test_the_plant_alone_comes_alive(tmp_path, reliability):
    """Prove `plant` with its defaults publishes /joint_states at the control rate at once."""
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env = node_environment(12)
    counter = JointStateCounter(12)
    started = time.monotonic()
    processes = {'plant': start('plant', ['plant'], env, tmp_path)}
    try:
        counter.spin(5.0)
        assert counter.arrivals, 'no /joint_states within 5 s'
        first = counter.arrivals[0] - started
        counter.arrivals.clear()
        counter.spin(3.0)
        rate = len(counter.arrivals) / 3.0
        os.killpg(processes['plant'].pid, signal.SIGINT)
        code = processes['plant'].wait(10)
    finally:
        stop(processes)
        counter.close()
    log = (tmp_path / 'plant.log').read_text()
    assert code == 0, log[-1500:]
    assert rate >= 500.0, f'/joint_states at {rate:.0f} Hz'
    assert 'safe torque 0 N·m until one answers' in log
    reliability('plant started alone (defaults)', 'no other node',
                f'first /joint_states {first:.1f} s after start, then {rate:.0f} Hz; exit 0 '
                'on SIGINT', '0')


def live_joints(text):
    """Return the joints a plant's log says are commanded: joined, and not dropped since."""
    live = set()
    for line in text.splitlines():
        if 'answers from step' in line:
            live |= set(re.findall(r'joint\d', line.split('controller of ')[-1]))
        elif 'no command from' in line:
            live -= set(re.findall(r'joint\d', line.split('no command from ')[-1].split(
                ' for more')[0]))
    return live


def both_live_for(path, seconds, plant, timeout=30.0):
    """
    Wait until the plant's log says both joints are commanded, unchanged for ``seconds``.

    :return: the log's length then: what follows happened with both controllers live
    """
    deadline = time.monotonic() + timeout
    quiet_since, seen = time.monotonic(), None
    while True:
        text = path.read_text()
        events = text.count('answers from step') + text.count('no command from')
        if events != seen:
            quiet_since, seen = time.monotonic(), events
        elif (time.monotonic() - quiet_since >= seconds
              and live_joints(text) == {'joint1', 'joint2'}):
            return len(text)
        assert plant.poll() is None and time.monotonic() < deadline, text[-2000:]
        time.sleep(0.05)


def test_controllers_join_and_leave_a_running_plant(tmp_path):
    """Prove a controller is waited for from its first answer on, and dropped when it dies."""
    env = node_environment(13)
    common = ['-p', 'run_duration:=60.0']
    processes = {'plant': start('plant', ['plant', '--ros-args'] + common, env, tmp_path)}
    try:
        wait_for_line(tmp_path, 'plant', 'plant: run starts', processes['plant'])
        processes['trajectory'] = start('trajectory', ['trajectory', '--ros-args'] + common,
                                        env, tmp_path)
        for j in (1, 2):
            processes[f'pid{j}'] = start_pid(j, common, env, tmp_path)
        for j in (1, 2):
            wait_for_line(tmp_path, 'plant', f'controller of joint{j} answers from step',
                          processes['plant'])
        # Three processes starting beside a running plant on 2 cores can starve the planner
        # past the watchdog once (both joints dropped, then back): start from a settled set.
        settled = both_live_for(tmp_path / 'plant.log', 1.0, processes['plant'])
        os.killpg(processes['pid2'].pid, signal.SIGKILL)
        processes.pop('pid2').wait()
        dropped = time.monotonic() + 30.0
        while not re.search(r'no command from [^\n]*joint2[^\n]* for more than 0\.5 s: '
                            'applying the safe torque',
                            (tmp_path / 'plant.log').read_text()[settled:]):
            assert time.monotonic() < dropped, 'the plant did not drop the dead joint2'
            time.sleep(0.05)
        left = time.monotonic()
        log = (tmp_path / 'plant.log').read_text()
        progress = log.count('plant: t = ')
        while log.count('plant: t = ') < progress + 2:  # two more seconds of sim time
            assert time.monotonic() - left < 10.0, 'the plant stopped stepping'
            time.sleep(0.1)
            log = (tmp_path / 'plant.log').read_text()
    finally:
        codes = stop(processes)
    assert all(code == 0 for code in codes.values()), codes
    # Joint 1's controller went on answering: it was never reported silent once settled.
    assert 'no command from joint1' not in log[settled:], log[settled:][-2000:]
