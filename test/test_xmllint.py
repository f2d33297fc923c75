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
package.xml: a valid format-3 manifest that names every package the code imports.

ament_xmllint is not on PyPI (there is no ros-jazzy-ament-xmllint), and it checks the
manifest against the schema its xml-model line names, fetched from download.ros.org; where a
system ROS 2 provides it, it runs. Everywhere, catkin_pkg (ros-infrastructure's manifest
parser, the one rosdep, colcon and bloom read package.xml with) parses it and validates
the format-3 rules: required elements, versions, dependency tags, no unknown elements.
"""

import ast
import importlib.util
from pathlib import Path
import re
import sys

from catkin_pkg.package import parse_package
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
MANIFEST = ROOT / 'package.xml'

# The rosdep key of each Python library the code imports (rosdistro's rosdep/python.yaml,
# or, for the -pip keys and numba on Ubuntu noble, rosdep/planar2dof_sim.yaml). A ROS
# package's module has the package's own name and key.
PYTHON_KEYS = {
    'catkin_pkg': 'python3-catkin-pkg-modules',
    'dask': 'python3-dask-pip',
    'distributed': 'python3-distributed-pip',
    'hypothesis': 'python3-hypothesis',
    'matplotlib': 'python3-matplotlib',
    'mcap': 'python3-mcap-pip',
    'mcap_ros2': 'python3-mcap-ros2-support-pip',
    'mujoco': 'python3-mujoco-pip',
    'numba': 'python3-numba',
    'numpy': 'python3-numpy',
    'optuna': 'python3-optuna-pip',
    'PIL': 'python3-pil',
    'pyarrow': 'python3-pyarrow-pip',
    'pytest': 'python3-pytest',
    'rosbags': 'python3-rosbags-pip',
    'scipy': 'python3-scipy',
    'tqdm': 'python3-tqdm-pip',
    'urdf_parser_py': 'urdfdom_py',
    'yaml': 'python3-yaml',
}


def imported_modules(folder):
    """Return {top-level module: first file importing it} of the .py files under folder."""
    found = {}
    for path in sorted(folder.rglob('*.py')):
        for node in ast.walk(ast.parse(path.read_text(encoding='utf-8'))):
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                names = [node.module]
            else:
                continue
            for name in names:
                found.setdefault(name.split('.')[0], path.relative_to(ROOT))
    return found


def is_local(module):
    """Tell whether a module is one of the repository's own (a package or a .py file)."""
    return (ROOT / module / '__init__.py').exists() or any(
        path for path in ROOT.glob(f'**/{module}.py') if '.venv' not in path.parts)


def required_keys(folder):
    """Return {rosdep key: importing file} for the non-standard imports under folder."""
    keys = {}
    for module, path in imported_modules(folder).items():
        if module in sys.stdlib_module_names or is_local(module):
            continue
        keys.setdefault(PYTHON_KEYS.get(module, module), path)
    return keys


@pytest.fixture(scope='module')
def manifest():
    """Parse package.xml with catkin_pkg; return the package and the parser's warnings."""
    warnings = []
    return parse_package(str(ROOT), warnings=warnings), warnings


@pytest.mark.xmllint
@pytest.mark.linter
@pytest.mark.skipif(importlib.util.find_spec('ament_xmllint') is None,
                    reason='ament_xmllint comes with a system ROS 2 install only')
def test_ament_xmllint():
    """Prove that ament_xmllint accepts package.xml (on machines that have it)."""
    from ament_xmllint.main import main
    assert main(argv=[str(MANIFEST)]) == 0


@pytest.mark.xmllint
@pytest.mark.linter
def test_package_xml_is_a_valid_format_3_manifest(manifest):
    """Prove that catkin_pkg parses package.xml as format 3 without a warning or an error."""
    package, warnings = manifest
    assert package.package_format == 3
    assert package.name == 'planar2dof_sim'
    assert not warnings
    package.validate()
    assert 'package_format3.xsd' in MANIFEST.read_text().split('<package', 1)[0]


@pytest.mark.linter
def test_every_imported_package_is_a_dependency(manifest):
    """
    Prove that package.xml names the rosdep key of every package the code imports.

    The nodes' imports (planar2dof_sim/) are exec_depends, so that `rosdep install` on a
    system ROS gives the nodes what they need to start; the tests' imports (test/ and the
    harness/ they share with the benchmarks) are exec_ or test_depends. setuptools, which
    setup.py imports, is a build_depend.
    """
    package, _ = manifest
    run = {d.name for d in package.exec_depends}
    test = run | {d.name for d in package.test_depends}
    missing = [f'{key} (imported by {path})' for key, path in
               required_keys(ROOT / 'planar2dof_sim').items() if key not in run]
    missing += [f'{key} (imported by {path})' for folder in ('test', 'harness') for key, path
                in required_keys(ROOT / folder).items() if key not in test]
    assert not missing, 'package.xml lacks: ' + ', '.join(missing)
    assert 'python3-setuptools' in {d.name for d in package.build_depends}


@pytest.mark.linter
def test_pip_keys_are_defined_and_pinned(manifest):
    """
    Prove that each -pip key of package.xml has a rule in rosdep/planar2dof_sim.yaml.

    Each rule installs PyPI packages that requirements.txt pins for the venv, so the
    system-ROS path and the venv path get the same libraries.
    """
    package, _ = manifest
    rules = yaml.safe_load((ROOT / 'rosdep' / 'planar2dof_sim.yaml').read_text())
    pinned = {re.split(r'[=<>\[ ]', line, maxsplit=1)[0].lower()
              for line in (ROOT / 'requirements.txt').read_text().splitlines()
              if line and not line.startswith('#')}
    keys = [d.name for d in package.exec_depends + package.test_depends]
    pip_keys = [key for key in keys if key.endswith('-pip')]
    assert pip_keys
    for key in pip_keys:
        assert key in rules, f'{key} has no rule in rosdep/planar2dof_sim.yaml'
        for platform in ('debian', 'ubuntu'):
            for name in rules[key][platform]['pip']['packages']:
                assert name.lower() in pinned, f'{key}: {name} is not in requirements.txt'
