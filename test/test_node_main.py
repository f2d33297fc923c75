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
A node's exit (node_main.run): on a signal or the launcher's exit, and bounded when it hangs.

Each case runs node_main.run in a process of its own, so the exit status and output are the
process's own: a stand-in node (no DDS participant is created) or a real one that publishes
(domain 33).
"""

import os
import signal
import subprocess
import sys
import time

from harness.node_set import node_environment
from planar2dof_sim import node_main
from planar2dof_sim.node_main import LAUNCHER_PID_VARIABLE

DOMAIN_ID = 170
#: Domain of the cases with a real node.
NODE_DOMAIN_ID = 33
#: The script: a stand-in node whose farewell (part of the teardown) sleeps ``argv[1]`` s.
SCRIPT = """
import sys
import time

from planar2dof_sim import node_main


class StandInNode:
    publishers = ()  # nothing to wait for at exit (node_main.flush_publishers)

    def farewell(self):
        time.sleep(float(sys.argv[1]))
        return 'stand-in: done'

    def destroy_node(self):
        pass


sys.exit(node_main.run('stand-in', StandInNode, spin=lambda node: 0, exit_deadline=0.5))
"""


def run_stand_in(teardown_seconds):
    """Return (exit status, stderr, wall time [s]) of one stand-in run."""
    start = time.monotonic()
    result = subprocess.run([sys.executable, '-c', SCRIPT, str(teardown_seconds)],
                            env=node_environment(DOMAIN_ID), capture_output=True, text=True,
                            timeout=120)
    return result.returncode, result.stderr, time.monotonic() - start


def test_a_hanging_teardown_prints_the_stacks_and_exits_1():
    """Prove a teardown stuck for 60 s ends at the deadline with status 1 and its stack."""
    status, stderr, wall = run_stand_in(60.0)
    assert status == 1
    assert 'Timeout' in stderr and 'in farewell' in stderr  # faulthandler's dump
    assert wall < 60.0  # it did not wait for the hang to end


def test_a_prompt_teardown_exits_0_without_a_dump():
    """Prove the deadline stays silent when the node exits in time."""
    status, stderr, _wall = run_stand_in(0.0)
    assert status == 0 and 'stand-in: done' in stderr and 'Timeout' not in stderr


def test_a_malformed_launcher_variable_is_one_line_and_exit_2():
    """Prove a launcher PID that is not a process id is refused in one line, status 2."""
    env = dict(node_environment(DOMAIN_ID), **{LAUNCHER_PID_VARIABLE: 'launch.sh'})
    result = subprocess.run([sys.executable, '-c', SCRIPT, '0'], env=env, capture_output=True,
                            text=True, timeout=120)
    assert result.returncode == 2
    assert result.stderr == (f"stand-in: {LAUNCHER_PID_VARIABLE} = 'launch.sh' is not a "
                             'process id\n')


#: A stand-in node whose construction (``argv[1]`` = 'build') or spin ('spin') raises ValueError.
RAISING_SCRIPT = """
import sys

from planar2dof_sim import node_main


class StandInNode:
    def __init__(self):
        if sys.argv[1] == 'build':
            raise ValueError('gain = -1 is negative')

    def farewell(self):
        return ''

    def destroy_node(self):
        pass


def spin(node):
    raise ValueError('from a callback')


sys.exit(node_main.run('stand-in', StandInNode, spin=spin))
"""


def run_raising(where):
    """Return the CompletedProcess of RAISING_SCRIPT raising at ``where`` (text output)."""
    return subprocess.run([sys.executable, '-c', RAISING_SCRIPT, where],
                          env=node_environment(DOMAIN_ID), capture_output=True, text=True,
                          timeout=120)


def test_a_value_error_while_building_is_one_line_and_exit_2():
    """Prove a refused parameter at construction is one line naming it, status 2."""
    result = run_raising('build')
    assert result.returncode == 2
    assert result.stderr == 'stand-in: gain = -1 is negative\n'


def test_a_value_error_while_spinning_is_a_real_error():
    """Prove a ValueError from a callback is not taken for a bad parameter: traceback, 1."""
    result = run_raising('spin')
    assert result.returncode == 1
    assert 'Traceback' in result.stderr and 'ValueError: from a callback' in result.stderr


#: A real node: a timer's first callback prints 'in callback', then publishes for ``argv[1]``
#: s of wall time (``argv[2]`` = 'sleep': it only sleeps, a callback that never returns).
NODE_SCRIPT = """
import sys
import time

from planar2dof_sim import node_main
from rclpy.node import Node
from std_msgs.msg import String


class Busy(Node):
    def __init__(self):
        super().__init__('busy')
        self.publisher = self.create_publisher(String, 'busy', 10)
        self.create_timer(0.05, self.callback)
        self.published = 0

    def callback(self):
        if self.published:
            return
        print('in callback', flush=True)
        end = time.monotonic() + float(sys.argv[1])
        while time.monotonic() < end:
            if sys.argv[2] == 'sleep':
                time.sleep(0.01)
                continue
            self.publisher.publish(String(data='busy'))
            self.published += 1
        print('callback done', flush=True)

    def farewell(self):
        return f'busy: published {self.published}'


sys.exit(node_main.run('busy', Busy))
"""


def start_busy(tmp_path, seconds, what='publish', env=None):
    """Start the busy node; return (process, its log file) once its callback runs."""
    log = tmp_path / 'busy.log'
    with open(log, 'w') as stream:
        process = subprocess.Popen([sys.executable, '-c', NODE_SCRIPT, str(seconds), what],
                                   env=env or node_environment(NODE_DOMAIN_ID), stdout=stream,
                                   stderr=subprocess.STDOUT, start_new_session=True)
    deadline = time.monotonic() + 60.0
    while 'in callback' not in log.read_text():
        assert process.poll() is None, log.read_text()
        assert time.monotonic() < deadline, log.read_text()
        time.sleep(0.02)
    return process, log


def test_a_signal_mid_callback_lets_it_finish_and_exits_0(tmp_path):
    """Prove SIGINT during a publishing callback ends the node after it: no FATAL, exit 0."""
    process, log = start_busy(tmp_path, 1.0)
    try:
        os.killpg(process.pid, signal.SIGINT)
        status = process.wait(timeout=30)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
    text = log.read_text()
    assert status == 0, text
    # The callback kept publishing after the signal: the context stayed valid until the end.
    assert 'callback done' in text and 'SIGINT received; stopping' in text, text
    assert 'FATAL' not in text and 'Traceback' not in text, text


def test_a_second_signal_ends_a_node_stuck_in_a_callback(tmp_path):
    """Prove the first SIGINT waits for the callback, and a second one ends the process."""
    process, log = start_busy(tmp_path, 60.0, 'sleep')
    try:
        os.killpg(process.pid, signal.SIGINT)
        time.sleep(0.5)
        assert process.poll() is None  # the callback still runs: the stop waits for it
        os.killpg(process.pid, signal.SIGINT)
        status = process.wait(timeout=10)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
    assert status == -signal.SIGINT, log.read_text()


def test_the_launcher_s_exit_stops_the_node_like_a_signal(tmp_path):
    """Prove a node stops within 1 s once the process in the launcher variable exits."""
    launcher = subprocess.Popen(['sleep', '60'])
    env = dict(node_environment(NODE_DOMAIN_ID), **{LAUNCHER_PID_VARIABLE: str(launcher.pid)})
    process, log = start_busy(tmp_path, 0.0, env=env)
    try:
        time.sleep(0.5)
        assert process.poll() is None  # the launcher lives: the node goes on
        launcher.kill()
        gone = time.monotonic()
        status = process.wait(timeout=30)
        elapsed = time.monotonic() - gone
    finally:
        launcher.kill()
        launcher.wait()
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
    text = log.read_text()
    assert status == 0, text
    assert f'launcher {launcher.pid} is gone; stopping' in text, text
    assert elapsed < 1.0, f'the node exited {elapsed:.2f} s after the launcher'


def test_a_throttle_lets_one_event_through_per_period_the_first_at_once_or_after_one(
        monkeypatch):
    """Prove Throttle's timing on a stepped monotonic clock, with and without wait_first."""
    now = [100.0]
    monkeypatch.setattr(node_main.time, 'monotonic', lambda: now[0])
    throttles = {'at_once': node_main.Throttle(5.0),
                 'held': node_main.Throttle(5.0, wait_first=True)}
    passed = {name: [] for name in throttles}
    for second in range(13):
        now[0] = 100.0 + second
        for name, throttle in throttles.items():
            if throttle.ready():
                passed[name].append(second)
    assert passed == {'at_once': [0, 5, 10], 'held': [5, 10]}
