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
Run the fault-injection tests and print README's Reliability table from what they measured.

:usage: ``source scripts/env.sh && python -m bench.reliability [--quick]``

Each row is written by the test that injected the fault (the ``reliability`` fixture of
test/conftest.py), so the table shows only what passed tests measured. ``--quick`` leaves
out the 60 s load test (about two minutes).
"""

import argparse
import json
import os
from pathlib import Path
import sys
import tempfile

import pytest

ROOT = Path(__file__).resolve().parents[1]
TESTS = ['test/test_faults.py', 'test/test_recorder_faults.py', 'test/test_load.py',
         'test/test_realtime.py', 'test/test_launcher.py',
         'test/test_node_set.py::test_bad_parameter_exits_2_naming_it',
         'test/test_node_set.py::test_pid_gains_change_at_run_time_and_bad_ones_are_refused']


def main():
    """Run the tests, then print the table; exit with pytest's status."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--quick', action='store_true', help='skip the 60 s load test')
    args = parser.parse_args()
    tests = [t for t in TESTS if not (args.quick and t == 'test/test_load.py')]
    with tempfile.TemporaryDirectory() as folder:
        log = Path(folder) / 'rows.jsonl'
        os.environ['PLANAR2DOF_RELIABILITY_LOG'] = str(log)
        status = pytest.main(['-q', '-p', 'no:cacheprovider', '--rootdir', str(ROOT)]
                             + [str(ROOT / t) for t in tests])
        rows = [json.loads(line) for line in log.read_text().splitlines()] if log.exists() else []
    print('\n| fault or bad input | what was injected | what happened | messages lost |')
    print('|---|---|---|---|')
    for row in rows:
        print(f'| {row["fault"]} | {row["injected"]} | {row["outcome"]} | {row["lost"]} |')
    return int(status)


if __name__ == '__main__':
    sys.exit(main())
