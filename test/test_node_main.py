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
A node's exit (node_main.run): bounded even when its teardown hangs.

Each case runs node_main.run in a process of its own with a stand-in node (no DDS
participant is created), so the exit status and stderr are the process's own.
"""

import subprocess
import sys
import time

from node_set_runner import node_environment

DOMAIN_ID = 170
#: The script: a stand-in node whose farewell (part of the teardown) sleeps ``argv[1]`` s.
SCRIPT = """
import sys
import time

from planar2dof_sim import node_main


class StandInNode:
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
