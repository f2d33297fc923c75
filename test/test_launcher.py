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
The ends of a ``./launch.sh`` run cut short: Ctrl-C and SIGKILL (real processes).

Each test starts launch.sh as a terminal's shell would (its own process group, SIGINT not
ignored) with a run id of its own, cuts the run once both PIDs answer the plant, and removes
the run's log folder and bag afterwards. Domains 30 and 31 belong to this file.
"""

import os
from pathlib import Path
import shutil
import signal
import subprocess
import time

from harness.bag_checks import read_with_rosbags
from harness.node_set import node_environment
from planar2dof_sim.node_main import LAUNCHER_PID_VARIABLE
import pytest

ROOT = Path(__file__).resolve().parents[1]
#: Simulated time asked for [s]: far longer than a test lets the run go, so it is cut mid-run.
DURATION = 60
#: Wall time from the launch to the PIDs' first answers at most [s] (set-up check included).
START_TIMEOUT = 40.0
#: Wall time the run goes on after that, before it is cut [s]: messages are flowing.
RUNNING = 1.0
#: The nodes launch.sh starts (a 2-joint model).
NODES = ('recorder', 'trajectory', 'pid_joint1', 'pid_joint2', 'plant')


def _as_from_a_terminal():
    # A non-interactive shell starts `&` jobs with SIGINT ignored, and an ignored signal
    # stays ignored across exec: a Ctrl-C in a terminal reaches a shell that handles it.
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def run_processes(launcher_pid):
    """Return the PIDs of the live processes started by the launcher (found by its variable)."""
    tag = f'{LAUNCHER_PID_VARIABLE}={launcher_pid}'.encode() + b'\0'
    found = []
    for entry in Path('/proc').iterdir():
        if not entry.name.isdigit():
            continue
        try:
            # A zombie (exited, not reaped yet) shows an empty environment: not alive.
            if tag in (entry / 'environ').read_bytes():
                found.append(int(entry.name))
        except OSError:  # gone meanwhile, or not ours to read
            continue
    return found


def alive(pid):
    """Return whether a process runs (exists and is not a zombie waiting to be reaped)."""
    try:
        stat = Path(f'/proc/{pid}/stat').read_text()
    except FileNotFoundError:
        return False
    return stat[stat.rindex(')') + 2] not in 'ZX'


class Launch:
    """One launch.sh run of the node set with a unique run id, in one domain."""

    def __init__(self, tmp_path, domain_id):
        self.run_id = f'test_launcher_{domain_id}_{os.getpid()}_{time.time_ns()}'
        self.logs = ROOT / 'log' / 'runs' / self.run_id
        self.bag = ROOT / 'bags' / self.run_id
        self.output = tmp_path / 'launch.out'
        with open(self.output, 'w') as stream:
            # A file, not a pipe: after a SIGKILL the launcher's tail would hold a pipe open.
            self.process = subprocess.Popen(
                [str(ROOT / 'launch.sh'), '--duration', str(DURATION), '--bag', self.run_id,
                 '--no-report'], cwd=ROOT, env=node_environment(domain_id), stdout=stream,
                stderr=subprocess.STDOUT, start_new_session=True,
                preexec_fn=_as_from_a_terminal)

    def log(self, name):
        """Return the text of a node's log file (empty before the node started)."""
        path = self.logs / f'{name}.log'
        return path.read_text() if path.exists() else ''

    def wait_until_running(self):
        """Wait until both PIDs answer the plant (the run is under way), then RUNNING s more."""
        deadline = time.monotonic() + START_TIMEOUT
        while not all('answering' in self.log(pid) for pid in ('pid_joint1', 'pid_joint2')):
            assert self.process.poll() is None, self.output.read_text()
            assert time.monotonic() < deadline, (
                f'no run within {START_TIMEOUT} s:\n' + self.output.read_text())
            time.sleep(0.05)
        time.sleep(RUNNING)

    def node_pids(self):
        """Return {node name: PID} as launch.sh wrote them into the run's log folder."""
        lines = (self.logs / 'pids').read_text().split('\n')
        return {name: int(pid) for name, pid in (line.split() for line in lines if line)}

    def clean_up(self):
        """Kill what is left of the run, then remove its log folder and its bag."""
        if self.process.poll() is None:
            os.killpg(self.process.pid, signal.SIGKILL)
            self.process.wait()
        for pid in run_processes(self.process.pid):
            os.kill(pid, signal.SIGKILL)
        shutil.rmtree(self.logs, ignore_errors=True)
        shutil.rmtree(self.bag, ignore_errors=True)


@pytest.fixture
def launch(tmp_path):
    """Return a function starting a Launch in a given domain; every one is cleaned up."""
    launches = []

    def start(domain_id):
        launches.append(Launch(tmp_path, domain_id))
        return launches[-1]
    yield start
    for each in launches:
        each.clean_up()


def assert_clean_logs(run):
    """Assert every node's log holds no FATAL line and no traceback."""
    for name in NODES:
        text = run.log(name)
        assert 'FATAL' not in text and 'Traceback' not in text, f'{name}.log:\n{text[-3000:]}'


def assert_farewells(run):
    """Assert every node but the plant (it says nothing more when cut) wrote its last line."""
    assert 'recorded ' in run.log('recorder')
    assert 'published ' in run.log('trajectory')
    for name in ('pid_joint1', 'pid_joint2'):
        assert 'published ' in run.log(name), name


def assert_bag_holds_the_run(run):
    """Assert rosbags reads the bag (so it is finalised), with the streamed topics in it."""
    messages, _times, _connections = read_with_rosbags(run.bag)
    for topic in ('/joint_states', '/effort_commands', '/setpoint'):
        assert messages.get(topic), f'no {topic} in the bag:\n' + run.log('recorder')


def test_ctrl_c_stops_every_node_cleanly(launch, reliability):
    """Prove SIGINT to launch.sh's group ends every node with status 0, no FATAL, a bag."""
    run = launch(30)
    run.wait_until_running()
    sent = time.monotonic()
    os.killpg(run.process.pid, signal.SIGINT)
    status = run.process.wait(timeout=20)
    elapsed = time.monotonic() - sent
    output = run.output.read_text()
    assert status == 130, output  # the trap's status for an interrupted run
    # launch.sh names every node whose exit status was not 0.
    assert 'exited with status' not in output and 'died' not in output, output
    assert_clean_logs(run)
    for name in NODES:
        assert 'SIGINT received; stopping' in run.log(name), (name, run.log(name)[-1500:])
    assert_farewells(run)
    assert_bag_holds_the_run(run)
    # Stopped in order, every node reported what it published, and the bag holds it all.
    assert 'bag complete: ' in run.log('recorder'), run.log('recorder')[-2000:]
    reliability('Ctrl-C on launch.sh', 'SIGINT to its process group mid-run',
                f'every node exit 0, no FATAL or traceback; launch.sh exit {status} '
                f'{elapsed:.2f} s after the signal; bag finalised', '0')


def test_every_node_stops_by_itself_when_launch_sh_is_sigkilled(launch, reliability):
    """Prove a SIGKILLed launch.sh leaves no process of its run after 3 s, and a whole bag."""
    run = launch(31)
    run.wait_until_running()
    pids = run.node_pids()
    # Every node by name, and the one process they share (launch.sh's default layout).
    assert set(pids) == set(NODES) | {'node_set'}
    sent = time.monotonic()
    run.process.kill()
    run.process.wait()
    nodes_gone = None  # [s] after the SIGKILL
    while run_processes(run.process.pid) and time.monotonic() - sent < 10.0:
        if nodes_gone is None and not any(alive(pid) for pid in pids.values()):
            nodes_gone = time.monotonic() - sent
        time.sleep(0.01)
    elapsed = time.monotonic() - sent
    nodes_gone = elapsed if nodes_gone is None else nodes_gone
    assert not run_processes(run.process.pid), f'alive {elapsed:.1f} s after the SIGKILL'
    # Its nodes and its own children (the plant log's tail, grep) alike.
    assert elapsed < 3.0, f'the last process of the run took {elapsed:.2f} s to exit'
    assert_clean_logs(run)
    for name in NODES:
        assert f'launcher {run.process.pid} is gone; stopping' in run.log(name), name
    assert_farewells(run)
    assert (run.bag / 'metadata.yaml').exists()
    assert_bag_holds_the_run(run)
    reliability('launch.sh SIGKILLed', 'SIGKILL to launch.sh mid-run',
                f'every node stopped by itself ("launcher <pid> is gone"): the nodes gone '
                f'{nodes_gone:.2f} s, every process of the run {elapsed:.2f} s after the '
                'SIGKILL; bag finalised', '0')
