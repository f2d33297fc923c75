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
Declare the parameter schema on a node and validate it on start and on every set.

All nodes declare every parameter of :data:`planar2dof_sim.params.SCHEMA`, so one
``--params-file`` feeds the whole node set; a node lists the names it lets change while it
runs, every other one is read-only.
"""

import array

from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult

from . import params


def _plain(value):
    """Return a parameter value with arrays as lists (rclpy hands out array.array)."""
    return list(value) if isinstance(value, (array.array, tuple)) else value


class NodeParameters:
    """
    The schema on one node: declared with descriptors, validated as a whole.

    :param node: the rclpy node
    :param changeable: names that ``ros2 param set`` may change while the node runs
    :param on_change: callable(values) run after an accepted change, with the new values
    :raises planar2dof_sim.params.ParameterError: when the start-up values are invalid
    """

    def __init__(self, node, changeable=(), on_change=None):
        self._node = node
        self._changeable = set(changeable)
        self._on_change = on_change
        for name, spec in params.SCHEMA.items():
            descriptor = ParameterDescriptor(
                name=name, description=spec.description + (f' [{spec.unit}]' if spec.unit
                                                           else ''),
                additional_constraints=spec.constraint(), dynamic_typing=True,
                read_only=name not in self._changeable)
            node.declare_parameter(name, spec.default, descriptor)
        self.values = params.validate(
            {name: _plain(node.get_parameter(name).value) for name in params.SCHEMA})
        node.add_on_set_parameters_callback(self._check)

    def _check(self, changes):
        candidate = dict(self.values)
        for change in changes:
            if change.name not in params.SCHEMA:
                return SetParametersResult(successful=False,
                                           reason=f'unknown parameter {change.name!r}')
            candidate[change.name] = _plain(change.value)
        try:
            checked = params.validate(candidate)
        except params.ParameterError as error:
            return SetParametersResult(successful=False, reason=str(error))
        self.values = checked
        if self._on_change is not None:
            self._on_change(checked)
        return SetParametersResult(successful=True)
