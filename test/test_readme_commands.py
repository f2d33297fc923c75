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
Every command of README's ```bash blocks that the venv can run, runs as written.

Each command runs in bash after `source scripts/env.sh` and the block's earlier `source`,
`export` and assignment lines, in a temporary folder of its block (so that files the
commands write, such as my.yaml and run.csv, land there for the block's later commands; the
repository paths of a command are made absolute), on this test's own ROS_DOMAIN_ID. A run
is shortened where the command allows it, and a command that runs until a signal is stopped
with SIGINT after a while: it must still be running then and exit 0. Exit status 127
(command not found) or any other non-zero status fails. What is not run is listed in
SKIPPED, with the reason.
"""

import os
from pathlib import Path
import re
import shlex
import signal
import subprocess
import time

from ament_index_python.packages import get_package_prefix
import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / 'README.md'
DOMAIN_ID = 71  # in place of the README's ROS_DOMAIN_ID (60, launch.sh's), to meet no run
SHORT_RUN = '0.2'  # simulated seconds for a command that would run the 10 s maneuver
UNTIL_SIGNAL_S = 4.0  # wall time a command that runs until Ctrl-C runs before SIGINT
TIMEOUT_S = 180.0

# Commands (by their first words) that this test does not run, and why.
SKIPPED = {
    # Need ROS 2 tools that only a system ROS 2 install has (no ros2cli/rosbag2 on PyPI).
    'ros2': 'needs a system ROS 2 (ros2cli and rosbag2 are not on PyPI)',
    'rviz2': 'needs a system ROS 2 and a display',
    # The README's two top-level commands: .ci/run runs run_tests.sh (and so this test);
    # test_launcher.py and test_faults.py run launch.sh.
    './launch.sh': 'the main job: tested by test_launcher.py and test_faults.py',
    './run_tests.sh': 'the test command: .ci/run runs it (and so this test)',
    # run_tests.sh and launch.sh run it first; again here it would rebuild the install/
    # that this test runs from while colcon test uses it.
    './scripts/setup.sh': 'run by run_tests.sh before this test',
    # Long runs.
    './scripts/benchmark.sh': 'the benchmark: about 10 minutes, and installs MuJoCo',
    'python -m bench.reliability': 'runs the fault-injection tests (several minutes), '
                                   'which run_tests.sh runs anyway',
}
# Blocks whose setting is a system ROS 2: every command after `source /opt/ros/...` in the
# same block runs in that setting, so none of them is run here.
SYSTEM_ROS_BLOCK = 'source /opt/ros/'
# Executables whose run length an argument sets: (its text, the arguments appended to
# shorten the run unless the command sets it already).
SHORTENED = {
    'simulate': ('--duration', ['--duration', SHORT_RUN]),
    'plant': ('run_duration:=', ['-p', f'run_duration:={SHORT_RUN}']),  # a ROS argument
}
# Commands that run until a signal (by a text they contain).
UNTIL_SIGNAL = ('plant.exit_when_done:=false',)
REPOSITORY_PATH = re.compile(r'(?<![\w/.$-])(?:\./)?(scripts|install|bench|bags|config|test)/')


def bash_blocks():
    """Return README's ```bash blocks, each a list of (line number, command)."""
    blocks, block, pending = [], None, ''
    for number, line in enumerate(README.read_text(encoding='utf-8').splitlines(), 1):
        if block is None:
            if line.strip() == '```bash':
                block = []
            continue
        if line.strip() == '```':
            blocks.append(block)
            block = None
            continue
        code = pending + line
        if code.endswith('\\'):
            pending = code[:-1]
            continue
        pending = ''
        code = re.sub(r'(^|\s)#.*$', '', code).strip()  # comments: no '#' in the commands
        for part in code.split(' && '):
            if part.strip():
                block.append((number, part.strip()))
    return blocks


def skip_reason(command):
    """Return why a command is not run, or None."""
    for start, reason in SKIPPED.items():
        if command == start or command.startswith(start + ' '):
            return reason
    return None


def is_state(command):
    """Tell whether a command sets shell state that the block's later commands use."""
    return (command.startswith(('source ', 'export ', '. '))
            or re.match(r'^[A-Za-z_][A-Za-z_0-9]*=\S*$', command) is not None)


def as_run_here(command):
    """Return the command as run by the test: absolute repository paths, own domain, short."""
    command = REPOSITORY_PATH.sub(lambda m: f'{ROOT}/{m.group(1)}/', command)
    command = re.sub(r'\bROS_DOMAIN_ID=\d+', f'ROS_DOMAIN_ID={DOMAIN_ID}', command)
    words = shlex.split(command)
    text, extra = SHORTENED.get(words[0], (None, []))
    if text and text not in command:
        if extra[0] == '-p' and '--ros-args' not in words:
            extra = ['--ros-args'] + extra
        command = command + ' ' + ' '.join(extra)
    return command


def classified():
    """Return [(block, line, as written, why it is skipped or None, as run, state)]."""
    found = []
    for index, block in enumerate(bash_blocks()):
        state = []
        system_ros = False
        for number, command in block:
            system_ros = system_ros or command.startswith(SYSTEM_ROS_BLOCK)
            reason = ('in a block that sources a system ROS 2' if system_ros
                      else skip_reason(command))
            found.append((index, number, command, reason, as_run_here(command), list(state)))
            if reason is None and is_state(command):
                state.append(as_run_here(command))
    return found


def runnable_commands():
    """Return [(block, line, command as written, as run, state lines before it)]."""
    return [(index, number, command, run_as, state)
            for index, number, command, reason, run_as, state in classified() if reason is None]


def readme_layout():
    """Tell whether the sourced install is the repository's own install/ (scripts/setup.sh)."""
    return Path(get_package_prefix('planar2dof_sim')) == ROOT / 'install' / 'planar2dof_sim'


def test_readme_blocks_are_read():
    """Prove the parser finds README's blocks, and runs simulate and plant among them."""
    assert len(bash_blocks()) >= 5
    run = [shlex.split(command)[0] for _, _, command, _, _ in runnable_commands()]
    assert {'simulate', 'plant'} <= set(run)
    assert as_run_here('plant') == f'plant --ros-args -p run_duration:={SHORT_RUN}'
    assert as_run_here('simulate --duration 1') == 'simulate --duration 1'


@pytest.fixture(scope='module')
def block_folder(tmp_path_factory):
    """Return a function giving each README block one working folder of its own."""
    folders = {}

    def folder(block):
        if block not in folders:
            folders[block] = tmp_path_factory.mktemp(f'readme_block{block}')
        return folders[block]
    return folder


@pytest.mark.skipif(not readme_layout(),
                    reason="README's commands are for the repository's own install/ "
                           '(scripts/setup.sh); this package was built in another workspace')
@pytest.mark.parametrize('block, line, written, command, state', runnable_commands(),
                         ids=lambda value: str(value) if isinstance(value, int) else None)
def test_readme_command_runs(block, line, written, command, state, block_folder):
    """Prove that one README command runs in the venv as written (exit 0, not 127)."""
    folder = block_folder(block)
    script = '\n'.join([f'source {ROOT}/scripts/env.sh'] + state + [command])
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               ROS_DOMAIN_ID=str(DOMAIN_ID), ROS_LOG_DIR=str(folder / 'roslog'))
    until_signal = any(text in command for text in UNTIL_SIGNAL)
    started = time.monotonic()
    process = subprocess.Popen(['bash', '-c', script], cwd=folder, env=env,
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                               start_new_session=True)
    try:
        if until_signal:
            with pytest.raises(subprocess.TimeoutExpired):
                output, _ = process.communicate(timeout=UNTIL_SIGNAL_S)
            os.killpg(process.pid, signal.SIGINT)
        output, _ = process.communicate(timeout=TIMEOUT_S)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
    where = f'README.md:{line}: {written!r} (run as {command!r}) '
    assert process.returncode != 127, where + 'command not found:\n' + output
    assert process.returncode == 0, where + f'exit status {process.returncode}:\n' + output
    if until_signal:
        assert time.monotonic() - started >= UNTIL_SIGNAL_S
