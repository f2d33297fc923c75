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

"""Fixtures shared by the test files: the node-set runs are made once per session."""

from harness.node_set import run_node_set
import pytest


@pytest.fixture(scope='session')
def two_runs(tmp_path_factory):
    """
    Run the node set twice in separate domains (163, 164): [(bag, exit codes, logs)].

    The first run is composed in one process (container), as launch.sh starts it; the second
    runs one process per node and sends its setpoints in windows of 7 steps (the first: the
    default 100), so that comparing the two also proves that neither the process layout nor
    the window size changes anything.
    """
    return [run_node_set(tmp_path_factory.mktemp(f'run{i}'), 163 + i, extra, composed=not i)
            for i, extra in enumerate(([], ['-p', 'trajectory.setpoint_window:=7']))]


@pytest.fixture
def reliability():
    """
    Return a function that records one row of README's Reliability table.

    Rows go to the JSON-lines file named by PLANAR2DOF_RELIABILITY_LOG when it is set
    (``python -m bench.reliability`` sets it and prints the table); otherwise nowhere.
    """
    import json
    import os

    def record(fault, injected, outcome, lost='0'):
        path = os.environ.get('PLANAR2DOF_RELIABILITY_LOG')
        if path:
            with open(path, 'a', encoding='utf-8') as stream:
                stream.write(json.dumps({'fault': fault, 'injected': injected,
                                         'outcome': outcome, 'lost': lost}) + '\n')
    return record
