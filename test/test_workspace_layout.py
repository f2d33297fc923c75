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
The package in a standard colcon workspace: cloned into ws/src/planar2dof_sim, built in ws/.

The tracked files are copied into <tmp>/ws/src/planar2dof_sim; `colcon build` and then
`colcon test` run in <tmp>/ws with the current venv (or system ROS 2), in an environment
that names nothing of this repository's own build (its install/ and build/ are taken out
of every path variable, COLCON_* and PYTEST_ADDOPTS unset), so the inner run can only find
the temporary workspace's install. The inner `colcon test` runs a selection that proves
the layout: the node set with the recorder started from the installed executables found
through the ament index (test_node_set_runs_from_the_ament_index, which records where they
were), the package.xml checks and the linters.
"""

import os
from pathlib import Path
import shutil
import subprocess
from xml.etree import ElementTree

from ament_index_python.packages import get_package_prefix
from harness.node_set import BIN, run_node_set
import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = 'planar2dof_sim'
DOMAIN_NODE_SET = 72
DOMAIN_INNER = 73  # ROS_DOMAIN_ID of the inner run's environment
INNER_TESTS = ['test/test_workspace_layout.py::test_node_set_runs_from_the_ament_index',
               'test/test_xmllint.py', 'test/test_flake8.py', 'test/test_pep257.py',
               'test/test_copyright.py']
BIN_PROPERTY = 'planar2dof_sim_bin'


def tracked_files():
    """Return the repository's tracked files that exist in the work tree (git ls-files)."""
    listed = subprocess.run(['git', 'ls-files', '-z'], cwd=ROOT, check=True,
                            capture_output=True, text=True).stdout.split('\0')
    return [name for name in listed if name and (ROOT / name).is_file()]


def in_git_work_tree():
    """Tell whether the package's source is a git work tree (a clone, not a copy)."""
    return subprocess.run(['git', 'rev-parse', '--is-inside-work-tree'], cwd=ROOT,
                          capture_output=True).returncode == 0 and (ROOT / '.git').exists()


def isolated_environment(ws):
    """
    Return the environment of the inner build and test: this process's, without this build.

    Path entries inside this repository's install/ and build/ (and the repository root
    itself) are dropped, so only the venv or a system ROS 2 stays; colcon's and pytest's
    variables of the outer `colcon test` are unset.
    """
    own = [ROOT / 'install', ROOT / 'build']

    def keep(entry):
        path = Path(entry)
        return entry and path != ROOT and path != ROOT / 'test' and not any(
            path == prefix or prefix in path.parents for prefix in own)

    env = {key: value for key, value in os.environ.items()
           if not key.startswith('COLCON') and key != 'PYTEST_ADDOPTS'}
    for key in ('AMENT_PREFIX_PATH', 'CMAKE_PREFIX_PATH', 'PYTHONPATH', 'PATH',
                'LD_LIBRARY_PATH'):
        if key in env:
            env[key] = os.pathsep.join(e for e in env[key].split(os.pathsep) if keep(e))
    env.update(ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', ROS_DOMAIN_ID=str(DOMAIN_INNER),
               ROS_LOG_DIR=str(ws / 'log' / 'ros'))
    return env


def run(command, cwd, env, log, timeout=300):
    """Run a command with its output in a log file; return (status, output)."""
    with open(log, 'w') as stream:
        status = subprocess.run(command, cwd=cwd, env=env, stdout=stream,
                                stderr=subprocess.STDOUT, timeout=timeout).returncode
    return status, log.read_text()


def test_node_set_runs_from_the_ament_index(tmp_path, record_testsuite_property):
    """
    Prove that the tests start the executables the ament index finds, and that they run.

    The node set (recorder, trajectory, two PIDs, plant) runs from
    get_package_prefix('planar2dof_sim')/lib/planar2dof_sim, every node exits 0 and the
    bag is written. The executables' folder goes to the test report (a suite property), so
    the workspace test can check which install the inner run used.
    """
    prefix = Path(get_package_prefix(PACKAGE))
    assert BIN == prefix / 'lib' / PACKAGE
    record_testsuite_property(BIN_PROPERTY, str(BIN))
    bag, codes, logs = run_node_set(tmp_path, DOMAIN_NODE_SET)
    assert codes and set(codes.values()) == {0}, (codes, sorted(logs.iterdir()))
    assert (bag / 'metadata.yaml').is_file()


@pytest.mark.skipif(not in_git_work_tree(), reason='needs a git work tree (git ls-files)')
@pytest.mark.skipif(shutil.which('colcon') is None, reason='needs colcon')
def test_colcon_build_and_test_in_a_ws_src_layout(tmp_path):
    """
    Prove that `colcon build` and `colcon test` pass in ws/ with the package in ws/src.

    The inner tests ran (none failed or errored), and they started the temporary
    workspace's executables, not this repository's.
    """
    ws = tmp_path / 'ws'
    source = ws / 'src' / PACKAGE
    for name in tracked_files():
        (source / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / name, source / name)
    env = isolated_environment(ws)

    status, output = run(['colcon', 'build', '--event-handlers', 'console_direct+'], ws, env,
                         tmp_path / 'build.log')
    assert status == 0, output
    install = ws / 'install' / PACKAGE
    assert (install / 'lib' / PACKAGE / 'plant').is_file(), output

    status, output = run(['colcon', 'test', '--return-code-on-test-failure',
                          '--event-handlers', 'console_direct+',
                          '--pytest-args', '-q', '-p', 'no:cacheprovider'] + INNER_TESTS,
                         ws, env, tmp_path / 'test.log')
    assert status == 0, output
    report = ElementTree.parse(ws / 'build' / PACKAGE / 'pytest.xml').getroot()
    suite = report if report.tag == 'testsuite' else report.find('testsuite')
    counts = {key: int(suite.get(key)) for key in ('tests', 'failures', 'errors', 'skipped')}
    assert counts['tests'] >= len(INNER_TESTS) and counts['failures'] == 0, counts
    assert counts['errors'] == 0, counts
    properties = {p.get('name'): p.get('value') for p in suite.iter('property')}
    assert properties.get(BIN_PROPERTY) == str(install / 'lib' / PACKAGE), properties


def test_env_sh_gives_every_process_the_fast_dds_profile_unless_one_is_set():
    """
    Prove scripts/env.sh points Fast DDS at config/fastdds_profile.xml, heartbeats 100 ms.

    The profile is what lets a node stopped right after start exit at once (test_faults'
    exit test: with Fast DDS's 3 s heartbeats it waited up to 3 s for a repair); a profile
    the user set already is kept.
    """
    profile = ROOT / 'config' / 'fastdds_profile.xml'
    space = '{http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles}'
    writer = ElementTree.parse(profile).getroot().find(f'{space}data_writer')
    assert writer.get('is_default_profile') == 'true'
    period = writer.find(f'{space}times/{space}heartbeatPeriod')
    assert (int(period.find(f'{space}sec').text), int(period.find(f'{space}nanosec').text)) == (
        0, 100_000_000)
    script = f'source {ROOT}/scripts/env.sh && printf %s "$FASTRTPS_DEFAULT_PROFILES_FILE"'
    clean = {k: v for k, v in os.environ.items() if k != 'FASTRTPS_DEFAULT_PROFILES_FILE'}
    for given, expected in ((None, str(profile)), ('/own/profile.xml', '/own/profile.xml')):
        env = dict(clean, **({} if given is None else {'FASTRTPS_DEFAULT_PROFILES_FILE': given}))
        result = subprocess.run(['bash', '-c', script], env=env, capture_output=True, text=True,
                                check=True, timeout=60)
        assert result.stdout == expected
