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
Every source file carries the copyright line and the Apache-2.0 notice.

ament_copyright is not published on PyPI; where a system ROS 2 provides it, it runs too.
"""

import importlib.util
from pathlib import Path
import subprocess

import pytest

ROOT = Path(__file__).resolve().parents[1]


def source_files():
    """Return the tracked (or, outside git, present) Python and shell sources."""
    try:
        listed = subprocess.run(['git', 'ls-files', '*.py', '*.sh', '.ci/run'], cwd=ROOT,
                                check=True, capture_output=True, text=True).stdout.split()
        files = [ROOT / name for name in listed]
    except (OSError, subprocess.CalledProcessError):
        files = [path for folder in ('planar2dof_sim/**', 'harness', 'test', 'bench')
                 for path in ROOT.glob(f'{folder}/*.py')]
    return [f for f in files if f.exists()]


@pytest.mark.copyright
@pytest.mark.linter
def test_copyright_notice():
    """Prove that each source file names the copyright holder and the Apache-2.0 licence."""
    files = source_files()
    assert files, 'no source files found'
    missing = []
    for path in files:
        head = '\n'.join(path.read_text(encoding='utf-8').splitlines()[:16])
        if 'Copyright 2026 The planar2dof_sim Authors' not in head or (
                'Apache License, Version 2.0' not in head
                and 'SPDX-License-Identifier: Apache-2.0' not in head):
            missing.append(str(path.relative_to(ROOT)))
    assert not missing, 'files without the copyright/licence header: ' + ', '.join(missing)


@pytest.mark.copyright
@pytest.mark.linter
@pytest.mark.skipif(importlib.util.find_spec('ament_copyright') is None,
                    reason='ament_copyright comes with a system ROS 2 install only')
def test_ament_copyright():
    """Prove that ament_copyright accepts the package (on machines that have it)."""
    from ament_copyright.main import main
    assert main(argv=[str(ROOT / name) for name in ('planar2dof_sim', 'test', 'examples')]) == 0
