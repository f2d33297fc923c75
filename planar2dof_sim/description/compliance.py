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
Compliance of each joint of a URDF arm: the springs and dampers a rigid URDF lacks.

A compliance file is YAML with two optional sections::

    default:                 # every joint not named below (each key optional)
      stiffness: [1.0e6, 1.0e6, 1.0e6]
    joints:
      elbow_joint: {tilt_stiffness: [2.0e4, 2.0e4]}

Keys, all in the joint frame (z the joint axis), with the defaults of :data:`DEFAULTS`:
``stiffness`` and ``damping`` along x, y, z, ``tilt_stiffness`` and ``tilt_damping`` about
x and y, ``gap`` (rest length of the springs along z: the parent attachment sits that far
before the URDF joint origin), ``end_stop_stiffness`` and ``end_stop_damping`` (the joint's
position limits, where the URDF has them). Dampings not given follow ``damping_ratio`` ζ:
c = 2ζ√(k·m) along each axis with the child link's mass m, c = 2ζ√(k_t·J) about each tilt
axis with the child link's inertia J about the joint point
(:func:`~planar2dof_sim.description.compliant_chain.compliant_chain` computes them): one
damping ratio suits a 10 kg upper arm and a 0.2 kg wrist flange alike, where one damping
value would leave the first ringing and make the second so stiff a mode that the
integrator's steps shrink tenfold. The values are checked by the parameter schema's
validator (:class:`~planar2dof_sim.params.ParamSpec`), so a bad entry is one error naming the
joint, the key and the accepted range.
"""

from dataclasses import dataclass

import numpy as np
import yaml

from ..params import ParameterError, ParamSpec, safe_load

#: Every key of a joint's compliance: (spec, number of entries; 0 for a scalar).
FIELDS = {spec.name: (spec, size) for spec, size in (
    (ParamSpec('stiffness', [1.0e6, 1.0e6, 1.0e6], 'N/m',
               'translational stiffness along joint x, y, z', minimum=0.0, per='list'), 3),
    (ParamSpec('damping', None, 'N·s/m', 'translational damping along joint x, y, z '
               '(default: from damping_ratio)', minimum=0.0, per='list'), 3),
    (ParamSpec('tilt_stiffness', [1.0e5, 1.0e5], 'N·m/rad',
               'rotational stiffness about joint x, y', minimum=0.0, per='list'), 2),
    (ParamSpec('tilt_damping', None, 'N·m·s/rad', 'rotational damping about joint x, y '
               '(default: from damping_ratio)', minimum=0.0, per='list'), 2),
    (ParamSpec('damping_ratio', 0.2, '', 'damping ratio ζ of the dampings not given, against '
               'the child link', minimum=0.0), 0),
    (ParamSpec('gap', 0.0, 'm', 'rest length of the springs along joint z', minimum=0.0), 0),
    (ParamSpec('end_stop_stiffness', 1.0e3, 'N·m/rad',
               "stiffness of the end stops at the URDF's position limits", minimum=0.0), 0),
    (ParamSpec('end_stop_damping', 10.0, 'N·m·s/rad',
               'damping of the end stops (acts past a limit only)', minimum=0.0), 0),
)}


@dataclass(frozen=True)
class JointCompliance:
    """
    Springs and dampers of one joint, joint frame (z the joint axis).

    :ivar stiffness: translational stiffness (x, y, z) [N/m]
    :ivar damping: translational damping (x, y, z) [N·s/m] (None: from damping_ratio)
    :ivar tilt_stiffness: about x, y [N·m/rad]
    :ivar tilt_damping: about x, y [N·m·s/rad] (None: from damping_ratio)
    :ivar damping_ratio: ζ of the dampings not given
    :ivar gap: spring rest length along z [m]
    :ivar end_stop_stiffness: [N·m/rad]
    :ivar end_stop_damping: [N·m·s/rad]
    """

    stiffness: tuple
    damping: tuple
    tilt_stiffness: tuple
    tilt_damping: tuple
    damping_ratio: float
    gap: float
    end_stop_stiffness: float
    end_stop_damping: float


#: The documented defaults: a stiff joint (1 µm per N, 10 µrad per N·m), stiff enough
#: that PIDs of 40 rad/s bandwidth (:mod:`.arm_parameters`) stay well below its modes on
#: arms of a few kilograms, soft enough for the explicit integrator to keep up.
DEFAULTS = JointCompliance(**{name: (tuple(spec.default) if size and spec.default
                                     else spec.default)
                              for name, (spec, size) in FIELDS.items()})


def _checked(where, entries, base):
    """Return ``base`` with the entries of one YAML mapping validated and applied."""
    if not isinstance(entries, dict):
        raise ParameterError(f'{where} must be a mapping of compliance keys '
                             f'({", ".join(FIELDS)}); got {entries!r}')
    values = dict(base.__dict__)
    for key, value in entries.items():
        if key not in FIELDS:
            raise ParameterError(f'{where}.{key} is not a compliance key; known keys: '
                                 + ', '.join(FIELDS))
        spec, size = FIELDS[key]
        named = ParamSpec(f'{where}.{key}', spec.default, spec.unit, spec.description,
                          minimum=spec.minimum, per=spec.per)
        checked = named.check(value)
        if size and len(checked) != size:
            raise ParameterError(f'{where}.{key} = {value!r} must have {size} entries '
                                 f'({spec.description}) [{spec.unit}]')
        values[key] = tuple(checked) if size else checked
    return JointCompliance(**values)


def read_compliance(text, joint_names, source='compliance'):
    """
    Return one :class:`JointCompliance` per joint from compliance YAML text.

    :param text: YAML (empty: every joint gets :data:`DEFAULTS`)
    :param joint_names: the arm's joint names, base first (a name in the file that is not
        one of them is refused: a misspelt joint must not fall back to the defaults)
    :param source: what to name in errors (the file path)
    :raises ParameterError: one line naming the joint, the key and the accepted range
    """
    try:
        tree = safe_load(text) or {}
    except yaml.YAMLError as error:
        raise ParameterError(f'{source}: not valid YAML: {" ".join(str(error).split())}'
                             ) from None
    if not isinstance(tree, dict) or set(tree) - {'default', 'joints'}:
        raise ParameterError(f'{source}: a compliance file holds the sections default and '
                             f'joints only; got {tree!r:.200}')
    common = _checked(f'{source}: default', tree.get('default') or {}, DEFAULTS)
    per_joint = tree.get('joints') or {}
    if not isinstance(per_joint, dict):
        raise ParameterError(f'{source}: joints must map joint names to compliance keys')
    unknown = sorted(set(per_joint) - set(joint_names))
    if unknown:
        raise ParameterError(f'{source}: joints.{unknown[0]} is not a joint of the arm; its '
                             'joints: ' + ', '.join(joint_names))
    return [_checked(f'{source}: joints.{name}', per_joint[name], common)
            if name in per_joint else common for name in joint_names]


def read_compliance_file(path, joint_names):
    """Return :func:`read_compliance` of a file (errors name the path)."""
    try:
        with open(path, encoding='utf-8') as stream:
            text = stream.read()
    except OSError as error:
        raise ParameterError(f'compliance file {path!r} cannot be read: {error}') from None
    return read_compliance(text, joint_names, source=str(path))


def from_parameters(values):
    """
    Return the compliance of the paper's arm from the schema's joint.* values.

    :param values: validated flat parameters (:func:`planar2dof_sim.params.load`)
    """
    n = len(values['joint.k_xy'])
    column = {key: np.array(values[f'joint.{key}']) for key in
              ('k_xy', 'k_z', 'c_xy', 'c_z', 'k_tilt', 'c_tilt', 'gap')}
    return [JointCompliance(
        stiffness=(column['k_xy'][i], column['k_xy'][i], column['k_z'][i]),
        damping=(column['c_xy'][i], column['c_xy'][i], column['c_z'][i]),
        tilt_stiffness=(column['k_tilt'][i],) * 2, tilt_damping=(column['c_tilt'][i],) * 2,
        damping_ratio=DEFAULTS.damping_ratio,
        gap=column['gap'][i], end_stop_stiffness=DEFAULTS.end_stop_stiffness,
        end_stop_damping=DEFAULTS.end_stop_damping) for i in range(n)]
