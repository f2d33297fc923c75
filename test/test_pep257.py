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

"""ament_pep257 over the package, harness, tests, benchmarks, examples and setup.py."""

from pathlib import Path

from ament_pep257.main import main
import pytest

ROOT = Path(__file__).resolve().parents[1]
CHECKED = [str(ROOT / name)
           for name in ('planar2dof_sim', 'harness', 'test', 'bench', 'examples',
                        'setup.py')]


@pytest.mark.pep257
@pytest.mark.linter
def test_pep257():
    """Prove that the code follows the ROS 2 pep257 configuration."""
    assert main(argv=CHECKED) == 0, 'pep257 found problems (listed above)'
