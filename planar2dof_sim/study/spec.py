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
A study's spec (YAML): what to sample, how many, with which options; checked in full first.

::

    name: gain_sweep               # optional, names the output folder
    seed: 0                        # random draws and the Latin hypercube (default 0)
    count: 1                       # random draws per grid point (default 1)
    fixed: {run_duration: 10.0}    # schema values of every sample (whole values)
    parameters:                    # schema names; NAME[i] is entry i (from 0) of an array
      pid.kp[0]: {grid: [0.5, 1.0, 2.0]}
      pid.kp[1]: {grid: {low: 0.1, high: 1.0, num: 4}}
      joint.k_xy[0]: {uniform: {low: 800.0, high: 1200.0}}
      link.mass[1]: {normal: {mean: 0.1, std: 0.01}}        # truncated to the schema range
      joint.k_z[0]: {latin-hypercube: {low: 4000.0, high: 6000.0}}
    options: {command_delay: 0, integrator: ROSW}            # per sample
    heatmap: {x: 'pid.kp[0]', y: 'pid.kp[1]', metric: max_error_rad}

The grid axes form a Cartesian product (in the order given); each grid point gets
``count`` draws of the random axes, so a study has ``product(grid sizes) × count``
samples. Every key, range and argument is checked against :data:`planar2dof_sim.params.SCHEMA`
(through :meth:`~planar2dof_sim.params.ParamSpec.check`) before anything runs; a bad spec
raises :class:`SpecError` with one line naming the key and what it accepts.
"""

from dataclasses import dataclass
import json
import math
from numbers import Integral, Real
import re

import yaml

from . import columns
from .. import params
from ..integration_methods import DEFAULT_STUDY_METHOD, METHODS

#: The spec's top-level keys.
TOP_KEYS = ('name', 'seed', 'count', 'fixed', 'parameters', 'options', 'heatmap')
#: Each distribution with its arguments (grid: a list, or these).
DISTRIBUTIONS = {'grid': ('low', 'high', 'num'), 'uniform': ('low', 'high'),
                 'normal': ('mean', 'std', 'low', 'high'),
                 'latin-hypercube': ('low', 'high')}
#: Arguments a distribution may leave out (normal: truncated to the schema's range).
OPTIONAL_ARGUMENTS = {'normal': ('low', 'high')}
#: Distributions drawn independently per sample (the others: grid, the hypercube design).
RANDOM = ('uniform', 'normal')
#: The per-sample options and their defaults. The integrator's is the studies' method
#: (ROSW, a third of DOPRI5's time at the same tolerances), unless ``fixed`` names one.
OPTION_DEFAULTS = {'command_delay': 0, 'integrator': DEFAULT_STUDY_METHOD}
KEY = re.compile(r'([a-z_][a-z0-9_.]*)(?:\[([0-9]+)\])?')


class SpecError(ValueError):
    """A study spec names an unknown key, a range outside the schema or a bad argument."""


@dataclass(frozen=True)
class Axis:
    """
    One swept key of the spec.

    :ivar key: as the spec names it (``pid.kp[1]``); :ivar name: the schema name
    :ivar index: entry of an array parameter (None: a scalar)
    :ivar kind: a key of :data:`DISTRIBUTIONS`
    :ivar arguments: the distribution's arguments, in the parameter's unit
    :ivar values: the grid's values (grid only)
    """

    key: str
    name: str
    index: int
    kind: str
    arguments: tuple = ()
    values: tuple = ()

    def argument(self, name):
        """Return one argument of the distribution (None when it was left out)."""
        return dict(self.arguments).get(name)


@dataclass(frozen=True)
class StudySpec:
    """
    A checked spec.

    :ivar base: the validated flat parameters every sample starts from (defaults + fixed)
    :ivar axes: the swept keys, in the spec's order
    :ivar command_delay: measurement delay of every sample [control periods]
    :ivar integrator: integrator.method of every sample
    :ivar heatmap: (x key, y key, metric column), or None
    :ivar text: the spec as compact JSON, in its own order (the order of the axes sets the
        samples): the table's metadata, which resume compares
    """

    name: str
    seed: int
    count: int
    base: dict
    axes: tuple
    command_delay: int
    integrator: str
    heatmap: tuple
    text: str

    @property
    def grid_axes(self):
        """Return the grid axes, in the spec's order."""
        return tuple(axis for axis in self.axes if axis.kind == 'grid')

    @property
    def n_samples(self):
        """Return the number of samples: product of the grid sizes times ``count``."""
        return math.prod(len(axis.values) for axis in self.grid_axes) * self.count

    @property
    def is_monte_carlo(self):
        """Whether some axis is drawn at random or from the hypercube."""
        return any(axis.kind != 'grid' for axis in self.axes)


def mapping(where, value):
    """Return value if it is a mapping, else raise SpecError naming ``where``."""
    if not isinstance(value, dict):
        raise SpecError(f'{where} must be a mapping, not {value!r}')
    return value


def number(where, value):
    """Return value as a float if it is a finite number, else raise SpecError."""
    if isinstance(value, bool) or not isinstance(value, Real) or not math.isfinite(value):
        raise SpecError(f'{where} = {value!r} must be a finite number')
    return float(value)


def whole(where, value, minimum):
    """Return value as an int if it is an integer >= minimum, else raise SpecError."""
    if isinstance(value, bool) or not isinstance(value, Integral) or value < minimum:
        raise SpecError(f'{where} = {value!r} must be an integer >= {minimum}')
    return int(value)


def parse_key(key, base):
    """
    Return (schema name, entry index or None) of a parameter key, e.g. ``pid.kp[1]``.

    :param base: the flat parameters the key must fit (array lengths)
    :raises SpecError: for an unknown name, an array without an entry, an entry of a
        scalar or one past the array's end
    """
    match = KEY.fullmatch(str(key))
    if not match or match.group(1) not in params.SCHEMA:
        raise SpecError(f'parameters: unknown key {key!r}; accepted: a schema name ('
                        + ', '.join(params.SCHEMA) + '), NAME[i] for entry i of an array')
    name, index = match.group(1), match.group(2)
    spec = params.SCHEMA[name]
    if spec.is_array and index is None:
        raise SpecError(f'parameters.{key}: {name} is an array of {len(base[name])}; name one '
                        f'entry, {name}[0] … {name}[{len(base[name]) - 1}]')
    if not spec.is_array and index is not None:
        raise SpecError(f'parameters.{key}: {name} is a scalar; name it without [{index}]')
    if index is not None and int(index) >= len(base[name]):
        raise SpecError(f'parameters.{key}: {name} has {len(base[name])} entries, '
                        f'{name}[0] … {name}[{len(base[name]) - 1}]')
    return name, None if index is None else int(index)


def check_value(where, name, value):
    """
    Return a value of one schema entry if the schema accepts it, else raise SpecError.

    :param where: the spec's key of the value, for the error line
    """
    spec = params.SCHEMA[name]
    try:
        checked = spec.check([value] if spec.is_array else value)
    except params.ParameterError:
        raise SpecError(f'{where} = {value!r} is outside the schema: {name} '
                        f'{spec.constraint()}') from None
    return checked[0] if spec.is_array else checked


def _arguments(key, kind, given):
    """Return the distribution's arguments as {name: value}, every required one present."""
    where = f'parameters.{key}.{kind}'
    given = mapping(where, given)
    accepted = DISTRIBUTIONS[kind]
    unknown = [a for a in given if a not in accepted]
    if unknown:
        raise SpecError(f'{where}: unknown argument {unknown[0]!r}; {kind} takes '
                        + ', '.join(accepted))
    missing = [a for a in accepted if a not in given and a not in OPTIONAL_ARGUMENTS.get(kind, ())]
    if missing:
        raise SpecError(f'{where}: missing {missing[0]!r}; {kind} takes ' + ', '.join(accepted))
    return given


def _grid_values(key, name, given):
    """Return the grid's values: a list as given, or num points from low to high."""
    where = f'parameters.{key}.grid'
    if isinstance(given, list):
        if not given:
            raise SpecError(f'{where} is empty; give a list of values or low, high, num')
        return tuple(check_value(f'{where}[{i}]', name, v) for i, v in enumerate(given))
    arguments = _arguments(key, 'grid', given)
    low = check_value(f'{where}.low', name, arguments['low'])
    high = check_value(f'{where}.high', name, arguments['high'])
    num = whole(f'{where}.num', arguments['num'], 1)
    if high < low:
        raise SpecError(f'{where}: high = {high!r} must be >= low = {low!r}')
    points = [low + (high - low) * i / (num - 1) for i in range(num)] if num > 1 else [low]
    integer = params.SCHEMA[name].integer
    return tuple(check_value(where, name, round(p) if integer else p) for p in points)


def _continuous(key, name, kind, given):
    """Return the checked arguments of a uniform, normal or hypercube axis as a tuple."""
    spec = params.SCHEMA[name]
    where = f'parameters.{key}.{kind}'
    if spec.choices or spec.integer:
        raise SpecError(f'{where}: {name} {spec.constraint()}; draw it with grid')
    arguments = _arguments(key, kind, given)
    checked = {}
    for argument in ('low', 'high', 'mean'):
        if argument in arguments:
            checked[argument] = check_value(f'{where}.{argument}', name, arguments[argument])
    if 'std' in arguments:
        checked['std'] = number(f'{where}.std', arguments['std'])
        if checked['std'] <= 0.0:
            raise SpecError(f'{where}.std = {arguments["std"]!r} must be > 0 [{spec.unit}]')
    if 'low' in checked and 'high' in checked and checked['high'] <= checked['low']:
        raise SpecError(f'{where}: high = {checked["high"]!r} must be > low = '
                        f'{checked["low"]!r}')
    return tuple(checked.items())


def _axis(key, entry, base):
    """Return the :class:`Axis` of one ``parameters`` entry."""
    name, index = parse_key(key, base)
    entry = mapping(f'parameters.{key}', entry)
    if len(entry) != 1 or next(iter(entry)) not in DISTRIBUTIONS:
        raise SpecError(f'parameters.{key} = {entry!r} must name one distribution: '
                        + ', '.join(DISTRIBUTIONS) + ' (e.g. {uniform: {low: 1, high: 2}})')
    kind, given = next(iter(entry.items()))
    if kind == 'grid':
        return Axis(key, name, index, kind, values=_grid_values(key, name, given))
    return Axis(key, name, index, kind, arguments=_continuous(key, name, kind, given))


def _base(fixed):
    """Return the defaults with the spec's fixed values, validated."""
    fixed = mapping('fixed', fixed)
    try:
        return params.load(overrides=fixed)
    except params.ParameterError as error:
        raise SpecError(f'fixed: {error}') from None


def _options(given, fixed):
    options = dict(OPTION_DEFAULTS)
    if 'integrator.method' in fixed:
        options['integrator'] = fixed['integrator.method']
    for name, value in mapping('options', given).items():
        if name not in OPTION_DEFAULTS:
            raise SpecError(f'options: unknown option {name!r}; accepted: '
                            + ', '.join(OPTION_DEFAULTS))
        options[name] = value
    options['command_delay'] = whole('options.command_delay', options['command_delay'], 0)
    if options['integrator'] not in METHODS:
        raise SpecError(f'options.integrator = {options["integrator"]!r} must be one of '
                        + ', '.join(METHODS))
    return options


def _heatmap(given, axes, n_joints):
    """Return (x, y, metric) of the heat map, or None without two grid axes."""
    grid = [axis.key for axis in axes if axis.kind == 'grid']
    metrics = columns.numeric_metric_names(n_joints)
    if given is None:
        return (grid[0], grid[1], 'max_error_rad') if len(grid) >= 2 else None
    given = mapping('heatmap', given)
    unknown = [k for k in given if k not in ('x', 'y', 'metric')]
    if unknown:
        raise SpecError(f'heatmap: unknown key {unknown[0]!r}; accepted: x, y, metric')
    x, y = given.get('x'), given.get('y')
    for where, value in (('heatmap.x', x), ('heatmap.y', y)):
        if value not in grid:
            raise SpecError(f'{where} = {value!r} must be a grid axis: ' + (
                ', '.join(grid) or 'the spec has none'))
    if x == y:
        raise SpecError(f'heatmap: x and y are both {x!r}; name two grid axes')
    metric = given.get('metric', 'max_error_rad')
    if metric not in metrics:
        raise SpecError(f'heatmap.metric = {metric!r} must be one of ' + ', '.join(metrics))
    return x, y, metric


def parse(tree):
    """
    Return the :class:`StudySpec` of a spec mapping.

    :raises SpecError: one line naming the first bad key and what it accepts
    """
    tree = mapping('the spec', tree)
    unknown = [k for k in tree if k not in TOP_KEYS]
    if unknown:
        raise SpecError(f'unknown key {unknown[0]!r}; accepted: ' + ', '.join(TOP_KEYS))
    base = _base(tree.get('fixed', {}))
    given = mapping('parameters', tree.get('parameters'))
    if not given:
        raise SpecError('parameters: give at least one key to sample')
    axes = tuple(_axis(key, entry, base) for key, entry in given.items())
    keys = [(axis.name, axis.index) for axis in axes]
    count = whole('count', tree.get('count', 1), 1)
    if count > 1 and not any(axis.kind != 'grid' for axis in axes):
        raise SpecError(f'count = {count}: every axis is a grid, so the draws would repeat; '
                        'give count 1 or a uniform, normal or latin-hypercube axis')
    if len(set(keys)) != len(keys):
        raise SpecError('parameters: an entry is named twice (e.g. by two spellings)')
    options = _options(tree.get('options', {}), tree.get('fixed', {}))
    name = str(tree.get('name', 'study'))
    if not re.fullmatch(r'[A-Za-z0-9_.-]+', name):
        raise SpecError(f'name = {name!r} must be letters, digits, _ . or -')
    return StudySpec(name=name, seed=whole('seed', tree.get('seed', 0), 0), count=count,
                     base=base, axes=axes, command_delay=options['command_delay'],
                     integrator=options['integrator'],
                     heatmap=_heatmap(tree.get('heatmap'), axes, len(base['link.mass'])),
                     text=json.dumps(tree, separators=(',', ':')))


def load(path):
    """
    Return the :class:`StudySpec` of a YAML file.

    :raises SpecError: when the file cannot be read or the spec is bad (see :func:`parse`)
    """
    try:
        with open(path, encoding='utf-8') as stream:
            tree = yaml.safe_load(stream)
    except (OSError, yaml.YAMLError) as error:
        raise SpecError(f'spec {str(path)!r} cannot be read: {error}') from None
    return parse(tree)
