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
One schema for every parameter: defaults, units, accepted ranges and validation.

Names are the ROS parameter names (dotted, as a nested YAML file flattens them). Values
that exist once per link or per joint are arrays, base first; their length sets the number
of links. The PID reads its gains' ranges from here (:data:`planar2dof_sim.pid.GAIN_FIELDS`).

Each node declares only the names it reads (:data:`NODE_PARAMETERS`); a PID declares its
joint's gains as scalars without the ``pid.`` prefix (``kp`` …). The same YAML file serves
``--ros-args --params-file`` and ``simulate --params``: ``/**`` holds every whole-arm value
(each node takes the names it declares), a ``/**/pid_jointN`` section joint N's gains, which
:func:`read_yaml` maps back onto the schema's per-joint arrays. A file may hold only the
values it overrides.
"""

import array
from dataclasses import dataclass
import math
from numbers import Real
import os
import re

import numpy as np
import yaml

from . import integration_methods

PI = math.pi


class ParameterError(ValueError):
    """A parameter is unknown, of the wrong type or outside its accepted range."""


@dataclass(frozen=True)
class ParamSpec:
    """
    Accepted values, unit and meaning of one parameter.

    :param name: dotted parameter name
    :param default: default value (a list for array parameters)
    :param unit: SI unit ('' for strings and dimensionless values)
    :param description: one line, used in the ROS parameter descriptor and the README
    :param minimum: lower bound of numeric values (None: unbounded)
    :param minimum_inclusive: whether ``minimum`` itself is accepted
    :param maximum: upper bound of numeric values (None: unbounded)
    :param choices: accepted strings (string parameters only)
    :param per: ``'link'`` for an array with one value per link/joint, ``'list'`` for a
        free-length array, None for a scalar
    :param integer: whole numbers only (returned as int)
    """

    name: str
    default: object
    unit: str
    description: str
    minimum: float = None
    minimum_inclusive: bool = True
    maximum: float = None
    choices: tuple = ()
    per: str = None
    integer: bool = False

    @property
    def is_array(self):
        """Whether the value is a list of numbers."""
        return self.per is not None

    @property
    def is_text(self):
        """Whether the value is free text (a file path): a string default, no choices."""
        return isinstance(self.default, str) and not self.choices

    def constraint(self):
        """Describe the accepted values in words, e.g. ``must be a finite number > 0 [kg]``."""
        if self.choices:
            return 'must be one of ' + ', '.join(repr(c) for c in self.choices)
        if self.is_text:
            return 'must be a string'
        words = ['must be an integer' if self.integer else 'must be a finite number']
        if self.minimum is not None:
            words.append(('>= ' if self.minimum_inclusive else '> ') + f'{self.minimum:g}')
        if self.maximum is not None:
            words.append(('and ' if self.minimum is not None else '') + f'<= {self.maximum:g}')
        return ' '.join(words) + (f' [{self.unit}]' if self.unit else '')

    def _accepts(self, value):
        if self.choices:
            return type(value) is type(self.choices[0]) and value in self.choices
        if self.is_text:
            return isinstance(value, str)
        # bool is a Real subclass, but True as a mass is a configuration mistake.
        if isinstance(value, bool) or not isinstance(value, Real) or not math.isfinite(value):
            return False
        if self.integer and value != int(value):
            return False
        if self.minimum is not None and (value < self.minimum or (
                value == self.minimum and not self.minimum_inclusive)):
            return False
        return self.maximum is None or value <= self.maximum

    def check(self, value, error=None):
        """
        Return the value (floats for numbers) if accepted, else raise ``error``.

        :param value: candidate value
        :param error: ValueError subclass to raise (None: :class:`ParameterError`), so that
            a module with its own error type (the PID, the planner) words it the same way
        :raises ParameterError: naming the parameter, the value and :meth:`constraint`
        """
        error = error or ParameterError
        if not self.is_array:
            if not self._accepts(value):
                raise error(f'{self.name} = {value!r} is out of range: {self.constraint()}')
            if self.choices or self.is_text:
                return value
            return int(value) if self.integer else float(value)
        if not isinstance(value, (list, tuple, np.ndarray, array.array)):
            raise error(f'{self.name} = {value!r} must be a list of numbers; '
                        f'each {self.constraint()}')
        for i, item in enumerate(value):
            if not self._accepts(item):
                raise error(f'{self.name}[{i}] = {item!r} is out of range: '
                            f'{self.constraint()}')
        return [float(v) for v in value]


class YamlLoader(yaml.SafeLoader):
    """
    PyYAML's safe loader, reading numbers as YAML 1.2 and ROS's parameter parser do.

    PyYAML follows YAML 1.1, where ``1e6`` and ``1.0e6`` (no sign in the exponent) are
    strings: a stiffness written that way would be refused as text.
    """


YamlLoader.add_implicit_resolver(
    'tag:yaml.org,2002:float',
    re.compile(r'^[-+]?(?:[0-9][0-9_]*)?(?:\.[0-9_]*)?[eE][-+]?[0-9]+$'),
    list('-+0123456789.'))


def safe_load(stream):
    """Return the YAML document of a text or stream, read with :class:`YamlLoader`."""
    return yaml.load(stream, Loader=YamlLoader)


def fixed_substeps(control_period, max_step):
    """
    Return the number of fixed sub-steps of length ``max_step`` [s] in ``control_period`` [s].

    :raises ParameterError: unless control_period / max_step is a whole number (to 1e-9
        relative), naming integrator.max_step and control_period
    """
    count = round(control_period / max_step)
    if count < 1 or abs(count * max_step - control_period) > 1e-9 * control_period:
        raise ParameterError(f'integrator.max_step = {max_step:g} s must divide '
                             f'control_period = {control_period:g} s into a whole number of '
                             'sub-steps')
    return int(count)


#: Every parameter, in the order the README lists them.
SCHEMA = {spec.name: spec for spec in (
    ParamSpec('gravity', 9.81, 'm/s²', 'gravitational acceleration along −z; 0 turns it off',
              minimum=0.0),
    ParamSpec('link.mass', [1.0, 0.1], 'kg', 'mass of each link (Table 1)',
              minimum=0.0, minimum_inclusive=False, per='link'),
    ParamSpec('link.length', [0.1, 0.1], 'm', 'length of each cylindrical link (Table 1)',
              minimum=0.0, minimum_inclusive=False, per='link'),
    ParamSpec('link.radius', [0.05, 0.02], 'm', 'radius of each cylindrical link (Table 1)',
              minimum=0.0, minimum_inclusive=False, per='link'),
    ParamSpec('joint.k_xy', [1000.0, 1000.0], 'N/m',
              'translational stiffness along joint x and y (Table 2)', minimum=0.0, per='link'),
    ParamSpec('joint.k_z', [5000.0, 1000.0], 'N/m',
              'translational stiffness along joint z (Table 2)', minimum=0.0, per='link'),
    ParamSpec('joint.c_xy', [20.0, 20.0], 'N·s/m',
              'translational damping along joint x and y (Table 2)', minimum=0.0, per='link'),
    ParamSpec('joint.c_z', [100.0, 20.0], 'N·s/m',
              'translational damping along joint z (Table 2)', minimum=0.0, per='link'),
    ParamSpec('joint.k_tilt', [100.0, 1.0], 'N·m/rad',
              'rotational stiffness about joint x and y (Table 2)', minimum=0.0, per='link'),
    ParamSpec('joint.c_tilt', [20.0, 0.01], 'N·m·s/rad',
              'rotational damping about joint x and y (Table 2)', minimum=0.0, per='link'),
    ParamSpec('joint.gap', [0.0, 0.0], 'm',
              'rest length of the joint springs along joint z (gap between the links)',
              minimum=0.0, per='link'),
    ParamSpec('robot_description', '', '',
              "the arm's URDF as text, as robot_state_publisher takes it (a parameter file's "
              '`robot_description: |` block); wins over robot_description_file'),
    ParamSpec('robot_description_file', '', '',
              "URDF of a serial arm to simulate instead of the paper's (README, Your own arm); "
              "empty: the paper's arm, from link.* and joint.*, which a URDF run does not read"),
    ParamSpec('compliance_file', '', '',
              'YAML with the springs and dampers of each URDF joint (README, Your own arm); '
              'empty: the documented defaults for every joint'),
    ParamSpec('initial_positions', [PI / 6, PI / 6], 'rad',
              'joint angles at t = 0; the arm starts at rest, springs undeflected',
              minimum=-2 * PI, maximum=2 * PI, per='link'),
    ParamSpec('trajectory.start', [PI / 6, PI / 6], 'rad', 'start of the plan, per joint',
              minimum=-2 * PI, maximum=2 * PI, per='link'),
    ParamSpec('trajectory.via', [0.2606 * PI, 0.5384 * PI], 'rad or m',
              'via points, flattened row by row: joint angles per via (via_frame = joint) '
              'or end-effector x, y per via (via_frame = cartesian)', per='list'),
    ParamSpec('trajectory.via_times', [5.0], 's',
              'time of each via point, strictly increasing inside (0, duration)',
              minimum=0.0, minimum_inclusive=False, per='list'),
    ParamSpec('trajectory.final', [5 * PI / 6, -PI / 6], 'rad', 'end of the plan, per joint',
              minimum=-2 * PI, maximum=2 * PI, per='link'),
    ParamSpec('trajectory.duration', 10.0, 's', 'time T at which the plan reaches the end',
              minimum=0.0, minimum_inclusive=False),
    ParamSpec('trajectory.via_frame', 'joint', '', 'how trajectory.via is given',
              choices=('joint', 'cartesian')),
    ParamSpec('trajectory.elbow', 'positive', '',
              'inverse-kinematics branch for Cartesian via points (sign of θ2)',
              choices=('positive', 'negative')),
    ParamSpec('trajectory.setpoint_window', 100, 'control periods',
              'setpoints per /setpoint message: the planner sends the plan in windows of this '
              'many control steps, each one step before it begins (1: one message per step)',
              minimum=1, maximum=10000, integer=True),
    ParamSpec('pid.kp', [1.0, 0.4], 'N·m/rad', 'proportional gain', minimum=0.0, per='link'),
    ParamSpec('pid.ki', [4.0, 4.0], 'N·m/(rad·s)', 'integral gain', minimum=0.0, per='link'),
    ParamSpec('pid.kd', [0.07, 0.013], 'N·m·s/rad',
              'derivative gain, on the joint-rate error qd_des - qd', minimum=0.0, per='link'),
    ParamSpec('pid.derivative_filter_tau', [0.0, 0.0], 's',
              'time constant of the first-order low-pass on the rate error; 0 = no filter',
              minimum=0.0, per='link'),
    ParamSpec('pid.effort_limit', [5.0, 2.0], 'N·m', 'symmetric saturation of the joint effort',
              minimum=0.0, minimum_inclusive=False, per='link'),
    ParamSpec('pid.anti_windup', 'clamp', '', 'integrator anti-windup strategy',
              choices=('clamp', 'back_calculation', 'none')),
    ParamSpec('pid.tracking_time_constant', [0.1, 0.1], 's',
              'back-calculation tracking time constant (anti_windup = back_calculation)',
              minimum=0.0, minimum_inclusive=False, per='link'),
    ParamSpec('control_period', 0.001, 's',
              'PID period and plant step (zero-order hold of the effort)',
              minimum=0.0, minimum_inclusive=False, maximum=0.1),
    ParamSpec('run_duration', 10.0, 's', 'simulated time of a run',
              minimum=0.0, minimum_inclusive=False),
    ParamSpec('plant.mode', 'realtime', '',
              "lockstep: step once every joint's command for the current step is in, as fast "
              "as the node set answers (deterministic; launch.sh's default); realtime: the "
              "same, never before the step's wall-clock deadline (sim time falls behind when "
              'the node set is late; a joint without a live controller gets the safe torque); '
              'free_running: step on the wall clock with the newest command of each joint, '
              'whatever state it answered (for latency studies)',
              choices=('lockstep', 'realtime', 'free_running')),
    ParamSpec('plant.real_time_factor', 1.0, '',
              'realtime and free_running: sim time per wall time the plant aims at (0.5: half '
              'speed, 2: twice as fast)', minimum=0.0, minimum_inclusive=False, maximum=100.0),
    ParamSpec('plant.wait_for_controllers', 0, 'nodes',
              'controller nodes (publishers of effort_commands) to wait for before step 0; '
              'then realtime and free_running also wait until every joint answered step 0 '
              '(launch.sh passes its number of controllers; 0: start at once; lockstep waits '
              "for every joint's answer to each step either way)",
              minimum=0, maximum=1000, integer=True),
    ParamSpec('plant.max_command_age', 5, 'control periods',
              'free_running: warn when an applied command answered a state older than this',
              minimum=0, maximum=100000, integer=True),
    ParamSpec('plant.exit_when_done', True, '',
              'plant exits (status 0) after publishing /run_complete; false: it goes on '
              'stepping (the trajectory holds its end point) until a signal',
              choices=(True, False)),
    ParamSpec('plant.command_timeout', 0.5, 's',
              'watchdog: wall time after which a joint without commands is silent (realtime, '
              'free_running: dropped, safe torque 0 N·m; lockstep: reported while the plant '
              'waits)',
              minimum=0.0, minimum_inclusive=False),
    ParamSpec('plant.realtime_priority', 50, '',
              'realtime mode: SCHED_FIFO priority of the plant thread that steps the model (1 '
              "… 99, as ros2_control's thread_priority; 0 keeps the normal scheduler); where "
              'the system refuses it, the plant says so once and runs without',
              minimum=0, maximum=99, integer=True),
    ParamSpec('plant.marker_period', 0.02, 's',
              'sim-time interval of the /visualization_markers array (rounded to whole '
              'control periods)', minimum=0.0, minimum_inclusive=False),
    ParamSpec('wait_for_recorder', False, '',
              'publishers wait for the recorder (the node publishing recorder/progress) to '
              'subscribe before their first message',
              choices=(True, False)),
    ParamSpec('integrator.method', integration_methods.DEFAULT_METHOD, '',
              "scipy solve_ivp method (RK45 as the paper's ode45; Radau, BDF, LSODA stiff) or "
              'a compiled one (DOPRI5: adaptive Dormand-Prince 5(4) with the rtol/atol of '
              'RK45; RK4: classic Runge-Kutta, fixed sub-step integrator.max_step; ROSW: '
              'adaptive Rosenbrock-W ROS34PW2, implicit in the stiff modes, same rtol/atol)',
              choices=integration_methods.METHODS),
    ParamSpec('integrator.rtol', integration_methods.DEFAULT_RTOL, '',
              'relative tolerance of the integrator',
              minimum=1e-13, maximum=1e-2),
    ParamSpec('integrator.atol', integration_methods.DEFAULT_ATOL, '',
              'absolute tolerance of the integrator',
              minimum=1e-15, maximum=1e-2),
    ParamSpec('integrator.max_step', integration_methods.DEFAULT_MAX_STEP, 's',
              'sub-step of the fixed-step method (RK4); must divide control_period into a '
              'whole number of sub-steps and stay below the RK4 stability limit 2.8/|λ| of the '
              'stiffest mode (about 1.7e-4 s for the Table 2 tilt damper of joint 1); the '
              'adaptive methods ignore it',
              minimum=1e-7, maximum=0.1),
)}

PER_LINK = tuple(name for name, spec in SCHEMA.items() if spec.per == 'link')
#: Prefixes of the paper's arm: its cylinders and joints, not read when a URDF is given.
PAPER_ARM = ('link.', 'joint.')


def urdf_arm(values):
    """Return whether a run's (or a file's) values describe a URDF arm, not the paper's."""
    return bool(values.get('robot_description') or values.get('robot_description_file'))


#: The PID gains: arrays in the schema, one scalar per PID node (``pid.kp`` -> ``kp``).
GAINS = tuple(name for name in SCHEMA if name.startswith('pid.'))
#: Names every PID declares besides its gains and joint_name.
PID_SHARED = ('control_period', 'wait_for_recorder')
#: The schema names each node declares, as its code reads them (see README, Parameters).
NODE_PARAMETERS = {
    'plant': tuple(name for name in SCHEMA if name.startswith(
        ('link.', 'joint.', 'plant.', 'integrator.')) or name in (
        'gravity', 'initial_positions', 'control_period', 'run_duration', 'wait_for_recorder',
        'robot_description', 'robot_description_file', 'compliance_file')),
    'trajectory': tuple(name for name in SCHEMA if name.startswith('trajectory.') or name in (
        'link.length', 'control_period', 'wait_for_recorder', 'robot_description',
        'robot_description_file')),
    'pid': PID_SHARED,
}
#: Node name of joint N's PID (launch.sh: ``-r __node:=pid_jointN``), the section of its gains.
PID_NODE = re.compile(r'pid_joint([1-9][0-9]*)')
#: Keys of the sections every node of the set reads.
WILDCARDS = ('**', '*')


def pid_node_name(joint_index):
    """Return the node name of a joint's PID (0-based index), e.g. ``pid_joint1``."""
    return f'pid_joint{joint_index + 1}'


def flatten(tree, prefix=''):
    """Return a nested mapping as a flat dict with dotted keys."""
    flat = {}
    for key, value in tree.items():
        name = f'{prefix}{key}'
        if isinstance(value, dict):
            flat.update(flatten(value, name + '.'))
        else:
            flat[name] = value
    return flat


def _node_of(key):
    """Return the node name a ROS parameter file section is for (``/**/plant`` -> plant)."""
    return str(key).rstrip('/').rsplit('/', 1)[-1]


def _read_section(where, node, section, flat, gains):
    """
    Merge one ``ros__parameters`` section into ``flat`` and the per-joint ``gains``.

    :param where: the section and file, for error lines
    :param node: the node the section is for (:func:`_node_of`)
    :param gains: {schema gain name: {joint index: value}}, filled from PID sections
    :raises ParameterError: for a name the section's node does not declare
    """
    pid = PID_NODE.fullmatch(node)
    for name, value in flatten(section).items():
        if node in WILDCARDS:
            if name in GAINS:
                raise ParameterError(f"{name} in {where}: a PID's gains are its own "
                                     f'parameters; give {name[len("pid."):]} in each '
                                     '/**/pid_jointN section')
            flat[name] = value
        elif pid and name in PID_SHARED:
            flat[name] = value
        elif pid and 'pid.' + name in GAINS:
            gains.setdefault('pid.' + name, {})[int(pid.group(1)) - 1] = value
        elif pid and name == 'joint_name':
            if not isinstance(value, str) or not value:
                raise ParameterError(f'joint_name = {value!r} in {where} must be the name of '
                                     f'joint {pid.group(1)} (a string)')
        elif pid:
            raise ParameterError(f'{name} in {where} is not a parameter of a PID; it declares '
                                 'joint_name, ' + ', '.join(
                                     PID_SHARED + tuple(n[len('pid.'):] for n in GAINS)))
        elif name in NODE_PARAMETERS[node]:
            flat[name] = value
        else:
            raise ParameterError(f'{name} in {where} is not a parameter of the {node} node; '
                                 'it declares ' + ', '.join(NODE_PARAMETERS[node]))


def _gain_arrays(path, flat, gains):
    """
    Return the schema's per-joint gain values from the PID sections and the defaults.

    :param flat: the file's other values (the first per-joint array it holds, initial
        positions first, sets the number of joints; without one, link.mass's default)
    :param gains: {schema gain name: {joint index: value}}
    :raises ParameterError: for a section of a joint the arm lacks, a joint's gain that is
        neither given nor defaulted, or anti-windup strategies that differ between joints
    """
    sizing = next((name for name in PER_LINK if isinstance(flat.get(name), list)
                   and not (urdf_arm(flat) and name.startswith(PAPER_ARM))), None)
    n_joints = len(flat[sizing] if sizing else SCHEMA['link.mass'].default)
    extra = sorted(j for given in gains.values() for j in given if j >= n_joints)
    if extra:
        raise ParameterError(f'section /**/{pid_node_name(extra[0])} of {path!r}: the arm has '
                             f'{n_joints} joints (the length of {sizing or "link.mass"})')
    arrays = {}
    for name in GAINS:
        spec, given = SCHEMA[name], gains.get(name, {})
        values = []
        for j in range(n_joints):
            if j in given:
                values.append(given[j])
            elif not spec.is_array:
                values.append(spec.default)
            elif j < len(spec.default):
                values.append(spec.default[j])
            else:
                raise ParameterError(f'{name[len("pid."):]} of joint{j + 1} has no default '
                                     f'(pid defaults cover {len(spec.default)} joints): give '
                                     f'it in the /**/{pid_node_name(j)} section of {path!r}')
        if not spec.is_array:
            if any(value != values[0] for value in values):
                raise ParameterError(f'{name[len("pid."):]} differs between the PIDs of '
                                     f'{path!r} ({values}): {name} is one value for the arm')
            values = values[0]
        arrays[name] = values
    return arrays


def read_yaml(path):
    """
    Return the flat parameter overrides in a YAML file.

    Accepts a ROS 2 parameter file (``<node or /**>: ros__parameters: {...}``; the sections
    are merged, later ones winning) or a plain nested mapping of schema names. In a ROS file
    ``/**`` holds the whole-arm values (no ``pid.*``), a ``/**/plant`` or
    ``/**/trajectory`` section only that node's names, and a ``/**/pid_jointN`` section
    joint N's gains (``kp`` …), mapped onto the ``pid.*`` arrays (the defaults fill the
    joints without a section); sections of other nodes (the recorder, one's own
    controller) are theirs and not read.

    :raises ParameterError: when the file is missing, not YAML or not a mapping, or a
        section holds a name its node does not declare
    """
    try:
        with open(path, encoding='utf-8') as stream:
            tree = safe_load(stream) or {}
    except (OSError, yaml.YAMLError) as error:
        raise ParameterError(f'parameter file {path!r} cannot be read: {error}') from error
    if not isinstance(tree, dict):
        raise ParameterError(f'parameter file {path!r} must hold a mapping')
    sections = {key: v['ros__parameters'] for key, v in tree.items()
                if isinstance(v, dict) and isinstance(v.get('ros__parameters'), dict)}
    if not sections:
        return flatten(tree)
    flat, gains = {}, {}
    for key, section in sections.items():
        node = _node_of(key)
        if node in WILDCARDS or node in NODE_PARAMETERS or PID_NODE.fullmatch(node):
            _read_section(f'section {key!r} of {path!r}', node, section, flat, gains)
    flat.update(_gain_arrays(path, flat, gains))
    return flat


def default_config_path():
    """Return the path of the shipped ``config/params.yaml`` (installed share or source)."""
    here = os.path.dirname(os.path.abspath(__file__))
    source = os.path.join(os.path.dirname(here), 'config', 'params.yaml')
    if os.path.exists(source):
        return source
    from ament_index_python.packages import get_package_share_directory
    return os.path.join(get_package_share_directory('planar2dof_sim'), 'config', 'params.yaml')


def validate(values, names=None):
    """
    Check a complete flat parameter dict, or one node's part; return it with numbers as floats.

    :param names: the schema names ``values`` holds, e.g. :data:`NODE_PARAMETERS` ``['plant']``
        (None: all); a check across several names runs where they are all present, the
        number of links is the length of the first per-link name present
    :raises ParameterError: the first problem found, naming the parameter and the range
    """
    names = tuple(SCHEMA) if names is None else tuple(names)
    unknown = sorted(set(values) - set(names))
    if unknown:
        raise ParameterError(f'unknown parameter {unknown[0]!r}; known parameters: '
                             + ', '.join(names))
    checked = {name: SCHEMA[name].check(values[name]) for name in SCHEMA if name in names}
    per_link = [name for name in PER_LINK if name in checked and not (
        urdf_arm(checked) and name.startswith(PAPER_ARM))]
    if not per_link:
        return checked
    n_links = len(checked[per_link[0]])
    if n_links < 1:
        raise ParameterError(f'{per_link[0]} must have at least one entry (one per link)')
    for name in per_link:
        if len(checked[name]) != n_links:
            raise ParameterError(f'{name} has {len(checked[name])} entries; it must have one '
                                 f'per link, {n_links} (the length of {per_link[0]})')
    if {'control_period', 'run_duration'} <= set(checked) and (
            checked['control_period'] > checked['run_duration']):
        raise ParameterError(f'control_period = {checked["control_period"]} s must be <= '
                             f'run_duration = {checked["run_duration"]} s')
    if {'integrator.method', 'integrator.max_step', 'control_period'} <= set(checked) and (
            checked['integrator.method'] in integration_methods.FIXED_STEP_METHODS):
        fixed_substeps(checked['control_period'], checked['integrator.max_step'])
    if 'trajectory.via' in checked:
        _check_vias(checked, n_links)
    return checked


def _check_vias(checked, n_links):
    """Check the via points and their times against the arm and the plan's duration."""
    per_via = n_links if checked['trajectory.via_frame'] == 'joint' else 2
    via = checked['trajectory.via']
    if not via or len(via) % per_via:
        raise ParameterError(f'trajectory.via has {len(via)} values; it must hold one or more '
                             f'via points of {per_via} values each')
    if checked['trajectory.via_frame'] == 'cartesian' and n_links != 2:
        raise ParameterError('trajectory.via_frame = cartesian needs a 2-link arm; '
                             f'this one has {n_links} links')
    n_via = len(via) // per_via
    times = checked['trajectory.via_times']
    duration = checked['trajectory.duration']
    if len(times) != n_via or any(b <= a for a, b in zip(times, times[1:])) or (
            times and times[-1] >= duration):
        raise ParameterError(f'trajectory.via_times = {times} must hold {n_via} strictly '
                             f'increasing times inside (0, trajectory.duration = {duration} s)')


def load(path=None, overrides=None):
    """
    Return the validated flat parameters: defaults, then a YAML file, then overrides.

    :param path: YAML file of overrides (None: only the defaults)
    :param overrides: flat dict of further overrides
    :raises ParameterError: naming the first bad or unknown parameter
    """
    values = {name: spec.default for name, spec in SCHEMA.items()}
    if path is not None:
        values.update(read_yaml(path))
    values.update(overrides or {})
    return validate(values)


def nest(values):
    """Return a flat dotted-key dict as the nested mapping a YAML file holds."""
    tree = {}
    for name, value in values.items():
        *parents, leaf = name.split('.')
        node = tree
        for parent in parents:
            node = node.setdefault(parent, {})
        node[leaf] = value
    return tree


def ros_parameter_file(values=None):
    """
    Return a ROS 2 parameter file of every parameter, laid out as the nodes declare them.

    ``/**`` holds every whole-arm value, each node taking the names it declares (a
    command-line ``-p name:=value`` still wins over it; rclpy lets a node's own section win
    over every ``/**`` value, the command line's included), and one ``/**/pid_jointN``
    section per joint holds that PID's gains.

    :param values: complete flat parameters (default: the schema defaults)
    """
    values = values or {name: spec.default for name, spec in SCHEMA.items()}
    # A URDF run reads no link.* and joint.*: its file does not hold them.
    tree = {'/**': {'ros__parameters': nest(
        {name: value for name, value in values.items() if name not in GAINS
         and not (urdf_arm(values) and name.startswith(PAPER_ARM))})}}
    for j in range(len(values['pid.kp'])):
        tree['/**/' + pid_node_name(j)] = {'ros__parameters': {
            name[len('pid.'):]: values[name][j] if SCHEMA[name].is_array else values[name]
            for name in GAINS}}
    body = yaml.safe_dump(tree, sort_keys=False, default_flow_style=None, allow_unicode=True)
    return ('# Parameters of every planar2dof_sim node and of `simulate --params`.\n'
            '# Written by `python -m planar2dof_sim.params`; the schema in params.py holds the\n'
            '# units and ranges (see README). Override any subset in a file of your own.\n'
            "# /**: every node takes the names it declares; /**/pid_jointN: joint N's PID.\n"
            + body)


if __name__ == '__main__':
    print(ros_parameter_file(), end='')
