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

"""The parameter schema: shipped YAML, validation messages, file formats."""

import math
from pathlib import Path

from planar2dof_sim import assembly, params
from planar2dof_sim.pid import PidGains
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]


def test_shipped_yaml_equals_schema_defaults():
    """Prove config/params.yaml holds exactly the schema defaults, every key of the schema."""
    shipped = params.read_yaml(ROOT / 'config' / 'params.yaml')
    assert set(shipped) == set(params.SCHEMA)
    assert params.validate(shipped) == params.load()


def test_defaults_are_the_papers_tables():
    """Prove the defaults are Table 1, Table 2 and the paper's trajectory (SPEC §1, §3)."""
    v = params.load()
    assert v['link.mass'] == [1.0, 0.1] and v['link.length'] == [0.1, 0.1]
    assert v['link.radius'] == [0.05, 0.02]
    assert v['joint.k_z'] == [5000.0, 1000.0] and v['joint.c_tilt'] == [20.0, 0.01]
    assert v['trajectory.via'] == pytest.approx([0.2606 * math.pi, 0.5384 * math.pi])
    assert v['trajectory.final'] == pytest.approx([5 * math.pi / 6, -math.pi / 6])


@pytest.mark.parametrize('override, message', [
    ({'link.mass': [1.0, -0.1]}, r'link\.mass\[1\] = -0\.1 is out of range: .*> 0 \[kg\]'),
    ({'link.radius': [0.05, float('nan')]}, r'link\.radius\[1\] = nan'),
    ({'joint.k_z': [5000.0, -1.0]}, r'joint\.k_z\[1\] .*>= 0 \[N/m\]'),
    ({'gravity': True}, r'gravity = True is out of range'),
    ({'gravity': 'strong'}, r'gravity = .strong. is out of range'),
    ({'control_period': 0.0}, r'control_period = 0\.0 .*> 0 and <= 0\.1 \[s\]'),
    ({'control_period': 0.05, 'run_duration': 0.01}, r'control_period .* run_duration'),
    ({'pid.kp': [3.0]}, r'pid\.kp has 1 entries; .* one per link, 2'),
    ({'pid.effort_limit': [5.0, 0.0]}, r'pid\.effort_limit\[1\] = 0\.0 .*> 0 \[N·m\]'),
    ({'pid.anti_windup': 'sometimes'}, r"pid\.anti_windup .* must be one of 'clamp'"),
    ({'integrator.method': 'Euler'}, r"integrator\.method = 'Euler' .* one of 'RK45'"),
    ({'trajectory.via_times': [12.0]}, r'trajectory\.via_times .* inside \(0, '),
    ({'trajectory.via_times': [5.0, 4.0], 'trajectory.via': [0.1] * 4},
     r'strictly increasing'),
    ({'trajectory.via': [0.1, 0.2, 0.3]}, r'trajectory\.via has 3 values'),
    ({'link.mas': [1.0, 0.1]}, r"unknown parameter 'link\.mas'"),
    ({'link.mass': 1.0}, r'link\.mass = 1\.0 must be a list of numbers'),
    ({'plant.realtime_priority': 50.5}, r'realtime_priority = 50\.5 .*must be an integer >= 0'),
    ({'plant.realtime_priority': 100}, r'realtime_priority = 100 .* and <= 99'),
])
def test_bad_values_name_the_field_and_range(override, message):
    """Prove each bad value is refused with the parameter's name and its accepted range."""
    with pytest.raises(params.ParameterError, match=message):
        params.load(overrides=override)


def test_ros_and_plain_yaml_files(tmp_path):
    """Prove a ROS file (PID sections mapped onto the arrays) and a plain mapping both work."""
    ros_file = tmp_path / 'ros.yaml'
    ros_file.write_text('/**:\n  ros__parameters:\n    gravity: 0.0\n'
                        '/**/pid_joint2:\n  ros__parameters:\n    kp: 2.0\n')
    plain_file = tmp_path / 'plain.yaml'
    plain_file.write_text('gravity: 0.0\npid:\n  kp: [1.0, 2.0]\n')
    for path in (ros_file, plain_file):
        values = params.load(path)
        assert values['gravity'] == 0.0 and values['pid.kp'] == [1.0, 2.0]
        assert values['link.mass'] == [1.0, 0.1]


def test_every_name_is_read_by_a_node():
    """Prove the node sets and the PIDs' gains cover the schema, so a file reaches it all."""
    read = set(params.GAINS).union(*params.NODE_PARAMETERS.values())
    assert read == set(params.SCHEMA)
    assert not set(params.NODE_PARAMETERS['trajectory']) & {'gravity', 'link.mass'}


@pytest.mark.parametrize('text, message', [
    ('/**:\n  ros__parameters:\n    pid: {kp: [1.0, 2.0]}\n',
     r"pid\.kp in section '/\*\*' .*give kp in each /\*\*/pid_jointN section"),
    ('/**/trajectory:\n  ros__parameters:\n    gravity: 1.0\n',
     r'gravity in .* is not a parameter of the trajectory node'),
    ('/**/pid_joint1:\n  ros__parameters:\n    gravity: 1.0\n',
     r'gravity in .* is not a parameter of a PID'),
    ('/**/pid_joint3:\n  ros__parameters:\n    kp: 1.0\n',
     r'pid_joint3 of .*the arm has 2 joints'),
    ('/**:\n  ros__parameters:\n    link: {mass: [1.0, 1.0, 1.0]}\n',
     r'kp of joint3 has no default .* /\*\*/pid_joint3 section'),
    ('/**/pid_joint1:\n  ros__parameters:\n    anti_windup: none\n',
     r'anti_windup differs between the PIDs'),
])
def test_ros_file_sections_hold_only_their_nodes_names(tmp_path, text, message):
    """Prove a file the node set would read otherwise than simulate is refused, naming why."""
    path = tmp_path / 'bad.yaml'
    path.write_text(text)
    with pytest.raises(params.ParameterError, match=message):
        params.load(path)


def test_run_parameter_file_round_trips(tmp_path):
    """Prove the per-node file of a 3-link run reads back as the same values."""
    three = {name: spec.default + [spec.default[-1]] for name, spec in params.SCHEMA.items()
             if spec.per == 'link'}
    values = params.load(overrides=dict(three, **{'trajectory.via': [0.8, 1.7, 0.1]}))
    path = tmp_path / 'run_parameters.yaml'
    path.write_text(params.ros_parameter_file(values), encoding='utf-8')
    tree = yaml.safe_load(path.read_text(encoding='utf-8'))
    assert tree['/**/pid_joint3']['ros__parameters']['kp'] == values['pid.kp'][2]
    assert 'pid' not in tree['/**']['ros__parameters']
    assert params.load(path) == values


def test_node_part_is_checked_alone():
    """Prove validate checks one node's names, the links counted from its first array."""
    names = params.NODE_PARAMETERS['trajectory']
    part = {name: params.SCHEMA[name].default for name in names}
    assert set(params.validate(part, names)) == set(names)
    with pytest.raises(params.ParameterError, match=r'(the length of link\.length)'):
        params.validate(dict(part, **{'trajectory.start': [0.1]}), names)


def test_unreadable_file_is_a_clear_error(tmp_path):
    """Prove a missing or malformed file is reported with its path."""
    with pytest.raises(params.ParameterError, match='cannot be read'):
        params.load(tmp_path / 'missing.yaml')
    bad = tmp_path / 'bad.yaml'
    bad.write_text('- 1\n- 2\n')
    with pytest.raises(params.ParameterError, match='must hold a mapping'):
        params.load(bad)


def test_pid_gains_per_joint():
    """Prove pid_gains picks each joint's entries and the shared strategy."""
    values = params.load(overrides={'pid.kp': [1.5, 0.5], 'pid.anti_windup': 'none'})
    gains = assembly.pid_gains(values, 1)
    assert isinstance(gains, PidGains)
    assert gains.kp == 0.5 and gains.anti_windup == 'none'
    assert gains.effort_limit == values['pid.effort_limit'][1]


def test_nest_inverts_flatten():
    """Prove the YAML writer's nesting and the reader's flattening are inverse."""
    defaults = {name: spec.default for name, spec in params.SCHEMA.items()}
    assert params.flatten(params.nest(defaults)) == defaults
