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
The layering of ARCHITECTURE.md, read from the package's imports (ast, nothing imported).

Every import of the package, at module level or inside a function, is an edge. A module
may import its own layer or a lower one, never a higher one; the edges form no circle;
the ROS-free modules import no ROS package; a node imports no other node; and a file over
about 400 lines is one with a single job, named in :data:`SINGLE_JOB`. Beside the package,
``harness/``, ``test/`` and ``bench/`` sit above it: the package imports none of them,
``harness/`` neither of the other two, ``test/`` and ``bench/`` not each other, and no file
of them edits ``sys.path`` (they import each other as packages).
"""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / 'planar2dof_sim'
ARCHITECTURE = ROOT / 'ARCHITECTURE.md'
#: The folders beside the package (above it), each with the folders it must not import.
OUTSIDE = {'harness': ('test', 'bench'), 'test': ('bench',), 'bench': ('test',)}

#: Layers from the bottom: a module imports only from its own layer or below.
LAYERS = (
    ('model', {'model'}),
    ('control', {'kinematics', 'trajectory', 'pid', 'pid_law', 'integrator',
                 'integration_methods', 'params', 'description', 'urdf', 'assembly',
                 'compiled_loop', 'closed_loop', 'metrics', 'pacing', 'commands'}),
    ('study', {'study'}),
    ('ros', {'interface', 'lockstep', 'subscriber_gate', 'cdr', 'messages', 'markers',
             'node_main', 'ros_params', 'published_counts'}),
    ('bag', {'bag'}),
    ('top', {'plant_node', 'trajectory_node', 'pid_node', 'recorder_node', 'container',
             'simulate', 'run_summary', 'report'}),
)
#: Modules that import no ROS package, whatever their layer.
ROS_FREE_LAYERS = ('model', 'control', 'study')
ROS_FREE = {'lockstep', 'pacing', 'commands', 'cdr', 'messages', 'published_counts'}
#: Top-level packages that are ROS (middleware, message types).
ROS_PACKAGES = {'rclpy', 'rosidl_runtime_py', 'builtin_interfaces', 'rcl_interfaces',
                'rosgraph_msgs'}
#: Lines above which a file must be in SINGLE_JOB.
MAX_LINES = 400
#: Files kept over MAX_LINES, with the one job each does.
SINGLE_JOB = {
    'plant_node.py': 'the plant node: its lockstep/realtime state machine around one model',
    'bag/writer.py': 'the MCAP bag writer (rosbag2 layout, metadata, QoS, crash-safe chunks)',
    'bag/reader.py': 'the one bag reader: every run topic decoded, checked and counted',
    'recorder_node.py': 'the recorder node: subscriptions, parameters and its bag',
    'report/figures.py': 'the figures of a report: every PNG and the GIF, and what each needs',
    'params.py': 'the parameter schema and its validator',
}


def _module_name(path):
    """Return the dotted name below the package, e.g. ``model.chain``."""
    parts = path.relative_to(PACKAGE).with_suffix('').parts
    return '.'.join(parts[:-1] if parts[-1] == '__init__' else parts)


def _modules():
    return {_module_name(path): path for path in sorted(PACKAGE.rglob('*.py'))}


def _imports(name, path):
    """Return (package modules, top-level external packages) that ``name`` imports."""
    package = name.split('.')[:-1] if path.name != '__init__.py' else name.split('.')
    inside, outside = set(), set()
    for node in ast.walk(ast.parse(path.read_text(encoding='utf-8'))):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith('planar2dof_sim.'):
                    inside.add(alias.name.split('.', 1)[1])
                else:
                    outside.add(alias.name.split('.')[0])
        elif isinstance(node, ast.ImportFrom):
            if node.level == 0:
                if node.module.startswith('planar2dof_sim'):
                    base = node.module.split('.')[1:]
                else:
                    outside.add(node.module.split('.')[0])
                    continue
            else:
                base = package[:len(package) - node.level + 1] + (
                    node.module.split('.') if node.module else [])
            if node.module:
                inside.add('.'.join(base))
            else:
                inside.update('.'.join(base + [alias.name]) for alias in node.names)
    return {module for module in inside if module}, outside


def _layer(module):
    """Return the index of the layer of a module (its top-level name decides)."""
    top = module.split('.')[0]
    for index, (_, members) in enumerate(LAYERS):
        if top in members:
            return index
    raise AssertionError(f'{module} is in no layer: add it to LAYERS and ARCHITECTURE.md')


GRAPH = {name: _imports(name, path) for name, path in _modules().items() if name}


def test_every_module_has_a_layer_named_in_architecture_md():
    """Prove each module belongs to a layer, and ARCHITECTURE.md names each layer's modules."""
    text = ARCHITECTURE.read_text(encoding='utf-8')
    for name in GRAPH:
        _layer(name)
    for _, members in LAYERS:
        for member in members:
            assert f'`{member}' in text, f'ARCHITECTURE.md does not name {member}'


@pytest.mark.parametrize('name', sorted(GRAPH))
def test_no_module_imports_a_higher_layer(name):
    """Prove a module imports only its own layer or the ones below."""
    higher = [m for m in GRAPH[name][0] if _layer(m) > _layer(name)]
    assert not higher, f'{name} ({LAYERS[_layer(name)][0]}) imports {higher} from above'


def test_no_node_imports_another_node():
    """Prove the nodes are adapters side by side: none imports another."""
    for name, (inside, _) in GRAPH.items():
        if name.endswith('_node'):
            assert not [m for m in inside if m.endswith('_node')], name


def test_the_ros_free_modules_import_no_ros_package():
    """Prove model, control, study, lockstep, pacing and commands run without ROS."""
    for name, (_, outside) in GRAPH.items():
        if LAYERS[_layer(name)][0] in ROS_FREE_LAYERS or name in ROS_FREE:
            ros = {p for p in outside if p in ROS_PACKAGES or p.endswith('_msgs')}
            assert not ros, f'{name} imports {sorted(ros)}'


def test_the_imports_form_no_circle():
    """Prove the package's import graph is acyclic (a circle is listed if found)."""
    done, path = set(), []

    def visit(module):
        if module in path:
            raise AssertionError('import circle: ' + ' -> '.join(
                path[path.index(module):] + [module]))
        if module in done or module not in GRAPH:
            return
        path.append(module)
        for imported in sorted(GRAPH[module][0]):
            visit(imported)
        path.pop()
        done.add(module)

    for module in sorted(GRAPH):
        visit(module)


def test_a_long_file_has_one_named_job():
    """Prove every file over MAX_LINES lines is listed, with its one job, in SINGLE_JOB."""
    for path in sorted(PACKAGE.rglob('*.py')):
        lines = len(path.read_text(encoding='utf-8').splitlines())
        key = str(path.relative_to(PACKAGE))
        if lines > MAX_LINES:
            assert key in SINGLE_JOB, f'{key} has {lines} lines: split it or name its one job'


def _names(folder):
    """Return the top-level names that import a folder's modules: a package's, or each file's."""
    if (ROOT / folder / '__init__.py').exists():
        return {folder}
    return {path.stem for path in (ROOT / folder).glob('*.py')}


def _top_level_imports(path):
    """Return the top-level names of a file's absolute imports."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text(encoding='utf-8'))):
        if isinstance(node, ast.Import):
            names.update(alias.name.split('.')[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0:
            names.add(node.module.split('.')[0])
    return names


def test_the_package_imports_nothing_beside_it():
    """Prove planar2dof_sim imports neither harness, nor bench, nor a test module."""
    beside = set().union(*(_names(folder) for folder in OUTSIDE))
    for name, (_, outside) in GRAPH.items():
        assert not outside & beside, f'{name} imports {sorted(outside & beside)}'


def test_the_folders_beside_the_package_import_only_what_they_may():
    """Prove harness imports neither test nor bench, and test and bench not each other."""
    for folder, forbidden in OUTSIDE.items():
        names = set().union(*(_names(other) for other in forbidden))
        for path in sorted((ROOT / folder).glob('*.py')):
            wrong = _top_level_imports(path) & names
            assert not wrong, f'{folder}/{path.name} imports {sorted(wrong)}'


def test_no_file_beside_the_package_edits_sys_path():
    """Prove harness, test and bench import one another as packages, never via sys.path."""
    for folder in OUTSIDE:
        for path in sorted((ROOT / folder).glob('*.py')):
            for node in ast.walk(ast.parse(path.read_text(encoding='utf-8'))):
                if (isinstance(node, ast.Attribute) and node.attr == 'path'
                        and isinstance(node.value, ast.Name) and node.value.id == 'sys'):
                    raise AssertionError(f'{path.relative_to(ROOT)}:{node.lineno} uses sys.path')
