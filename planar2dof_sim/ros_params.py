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
Declare a node's parameters with typed descriptors and validate them on start and on every set.

Each node declares only the schema names it reads (:data:`planar2dof_sim.params.NODE_PARAMETERS`;
a PID its own scalar gains): fixed types, ``FloatingPointRange`` / ``IntegerRange`` from the
schema's bounds (ROS ranges are inclusive: an exclusive minimum is said in the description;
on an array the range is per element, and rclpy applies ranges to scalars only), read-only
unless the node lets the name change while it runs. The schema's own check words every
refusal, at start-up and on a set.

The plant also needs the values of the other nodes for ``/run_parameters``:
:func:`run_values` reads them from the parameter files and ``-p`` assignments of its own
command line, as ``simulate --params`` reads the same file.
"""

import array
import math
import sys

from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                ParameterType, SetParametersResult)
import yaml

from . import params

#: ``--ros-args`` options followed by a value (rcl_arguments), besides -p and --params-file.
_VALUED_OPTIONS = ('-r', '--remap', '-e', '--enclave', '--log-level', '--log-config-file',
                   '--log-file-name')


def _plain(value):
    """Return a parameter value with arrays as lists (rclpy hands out array.array)."""
    return list(value) if isinstance(value, (array.array, tuple)) else value


def _type(spec):
    """Return the fixed ROS parameter type of a schema entry."""
    if spec.choices:
        return (ParameterType.PARAMETER_BOOL if isinstance(spec.choices[0], bool)
                else ParameterType.PARAMETER_STRING)
    if spec.is_text:
        return ParameterType.PARAMETER_STRING
    if spec.is_array:
        return ParameterType.PARAMETER_DOUBLE_ARRAY
    return ParameterType.PARAMETER_INTEGER if spec.integer else ParameterType.PARAMETER_DOUBLE


def descriptor(spec, read_only):
    """
    Return the ParameterDescriptor of a schema entry: type, range, unit, read-only.

    :param spec: the :class:`~planar2dof_sim.params.ParamSpec` (its name is the ROS name)
    :param read_only: whether ``ros2 param set`` is refused
    """
    text = spec.description + (f' [{spec.unit}]' if spec.unit else '')
    if spec.is_array:
        text += '; one value per ' + ('link/joint, base first' if spec.per == 'link'
                                      else 'entry')
    if spec.minimum is not None and not spec.minimum_inclusive:
        text += (f'; exclusive minimum: must be > {spec.minimum:g} (the range shown includes '
                 'it, ROS ranges being inclusive)')
    result = ParameterDescriptor(name=spec.name, type=_type(spec), description=text,
                                 additional_constraints=spec.constraint(), read_only=read_only)
    if spec.choices or (spec.minimum is None and spec.maximum is None):
        return result
    if spec.integer:  # every integer of the schema is bounded on both sides
        result.integer_range = [IntegerRange(from_value=int(spec.minimum),
                                             to_value=int(spec.maximum), step=1)]
    else:
        low = -math.inf if spec.minimum is None else float(spec.minimum)
        high = math.inf if spec.maximum is None else float(spec.maximum)
        result.floating_point_range = [FloatingPointRange(from_value=low, to_value=high,
                                                          step=0.0)]
    return result


class NodeParameters:
    """
    A node's parameters: declared with typed descriptors, validated as a whole.

    :param node: the rclpy node
    :param names: schema names the node declares (None: all of them); ignored with ``specs``
    :param changeable: names that ``ros2 param set`` may change while the node runs
    :param on_change: callable(values) run after an accepted change, with the new values
    :param specs: {ROS name: ParamSpec} declared instead of schema names (a PID's own gains)
    :param check: callable(values) -> checked values, raising ValueError with one line
        (default: :func:`planar2dof_sim.params.validate` of ``names``)
    :raises ValueError: (ParameterError) when the start-up values are invalid
    """

    def __init__(self, node, names=None, changeable=(), on_change=None, specs=None,
                 check=None):
        names = tuple(params.SCHEMA) if names is None else tuple(names)
        self.specs = specs or {name: params.SCHEMA[name] for name in names}
        self._check_values = check or (lambda values: params.validate(values, names))
        self._changeable = set(changeable)
        self._on_change = on_change
        # Read the start-up value of any type first, so that a bad one is refused in the
        # schema's words (rclpy would raise its own type or range exception) and an
        # integer is accepted for a float (run_duration:=3): the typed declaration follows.
        given = {}
        for name, spec in self.specs.items():
            node.declare_parameter(name, spec.default, ParameterDescriptor(dynamic_typing=True))
            given[name] = _plain(node.get_parameter(name).value)
            node.undeclare_parameter(name)
        self.values = self._check_values(given)
        for name, spec in self.specs.items():
            node.declare_parameter(name, self.values[name],
                                   descriptor(spec, read_only=name not in self._changeable),
                                   ignore_override=True)
        node.add_on_set_parameters_callback(self._check)

    def _check(self, changes):
        candidate = dict(self.values)
        for change in changes:
            if change.name not in self.specs:
                return SetParametersResult(successful=False,
                                           reason=f'unknown parameter {change.name!r}')
            candidate[change.name] = _plain(change.value)
        try:
            checked = self._check_values(candidate)
        except ValueError as error:
            return SetParametersResult(successful=False, reason=str(error))
        self.values = checked
        if self._on_change is not None:
            self._on_change(checked)
        return SetParametersResult(successful=True)


def command_line(node_name, args=None):
    """
    Return the parameter files and the ``-p`` values of schema names on a command line.

    :param node_name: the node's name: ``-p node_name:name:=value`` counts, another node's not
    :param args: the process's arguments (None: ``sys.argv``), ``--ros-args`` blocks read
    :return: (list of ``--params-file`` paths, {schema name: value}) in command-line order
    """
    tokens = list(sys.argv if args is None else args)
    files, values, inside, i = [], {}, False, 0
    while i < len(tokens):
        token = tokens[i]
        if token in ('--ros-args', '--'):
            inside = token == '--ros-args'
        elif inside and token == '--params-file' and i + 1 < len(tokens):
            files.append(tokens[i + 1])
            i += 1
        elif inside and token in ('-p', '--param') and i + 1 < len(tokens):
            name, _, text = tokens[i + 1].partition(':=')
            target, _, name = name.rpartition(':')
            if target in ('', node_name) and name in params.SCHEMA:
                values[name] = yaml.safe_load(text)
            i += 1
        elif inside and token in _VALUED_OPTIONS:
            i += 1
        i += 1
    return files, values


def run_values(node, own, args=None):
    """
    Return every value of the run: the command line's files and ``-p`` values, then ``own``.

    The files are read as ``simulate --params`` reads them (:func:`planar2dof_sim.params.
    read_yaml`: the PID sections mapped onto the ``pid.*`` arrays), so the values are those
    of the whole node set started with the same files and ``-p`` list (launch.sh gives every
    node the same). A value given to another process alone, or set while running, is not
    seen.

    :param node: the rclpy node (its name selects ``-p node:name:=value``)
    :param own: the node's own checked values, which win
    :param args: the process's arguments (None: ``sys.argv``)
    :raises ValueError: (ParameterError) for a bad file or value, naming it
    """
    files, values = command_line(node.get_name(), args)
    flat = {}
    for path in files:
        flat.update(params.read_yaml(path))
    return params.load(overrides={**flat, **values, **own})
