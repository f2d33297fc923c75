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
URDF of the arm, written from the parameter schema (``python -m planar2dof_sim.urdf``).

The URDF is the rigid kinematic skeleton for robot_state_publisher and RViz: joint1 and
joint2 revolute about z, each link a cylinder along its x axis from its joint, with the
Table 1 mass and the solid-cylinder inertia about its centre of mass. The joints'
flexibility lives in the plant only.
"""

import math
import sys
import xml.etree.ElementTree as ElementTree

from . import params
from .model.names import numbered_names
from .model.rigid_link import cylinder_principal_moments


def _number(value):
    """Return a number as the shortest text that reads back to the same float."""
    return repr(float(value))


def _origin(parent, xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0)):
    ElementTree.SubElement(parent, 'origin', xyz=' '.join(_number(v) for v in xyz),
                           rpy=' '.join(_number(v) for v in rpy))


def _link(robot, name, mass, length, radius):
    link = ElementTree.SubElement(robot, 'link', name=name)
    # A cylinder's axis is its z: a quarter turn about y lays it along the link's x.
    along_x = (0.0, math.pi / 2, 0.0)
    for tag in ('visual', 'collision'):
        element = ElementTree.SubElement(link, tag)
        _origin(element, (length / 2, 0.0, 0.0), along_x)
        geometry = ElementTree.SubElement(element, 'geometry')
        ElementTree.SubElement(geometry, 'cylinder', radius=_number(radius),
                               length=_number(length))
    inertial = ElementTree.SubElement(link, 'inertial')
    _origin(inertial, (length / 2, 0.0, 0.0))
    ElementTree.SubElement(inertial, 'mass', value=_number(mass))
    axial, transverse, _ = cylinder_principal_moments(mass, length, radius)
    ElementTree.SubElement(inertial, 'inertia', ixx=_number(axial), iyy=_number(transverse),
                           izz=_number(transverse), ixy='0', ixz='0', iyz='0')


def urdf_text(values=None):
    """
    Return the URDF of the arm as XML text.

    :param values: validated flat parameters (default: the schema defaults); the plant
        publishes the URDF of its run's on robot_description
    """
    defaults = values is None
    values = params.load() if defaults else values
    robot = ElementTree.Element('robot', name='planar2dof')
    ElementTree.SubElement(robot, 'link', name='world')
    parent, offset = 'world', 0.0
    count = len(values['link.mass'])
    for i, (joint_name, link_name) in enumerate(zip(numbered_names('joint', count),
                                                    numbered_names('link', count))):
        _link(robot, link_name, values['link.mass'][i], values['link.length'][i],
              values['link.radius'][i])
        joint = ElementTree.SubElement(robot, 'joint', name=joint_name, type='revolute')
        ElementTree.SubElement(joint, 'parent', link=parent)
        ElementTree.SubElement(joint, 'child', link=link_name)
        _origin(joint, (offset, 0.0, values['joint.gap'][i]))
        ElementTree.SubElement(joint, 'axis', xyz='0 0 1')
        ElementTree.SubElement(joint, 'limit', lower=_number(-2 * math.pi),
                               upper=_number(2 * math.pi),
                               effort=_number(values['pid.effort_limit'][i]), velocity='10')
        parent, offset = link_name, values['link.length'][i]
    ElementTree.SubElement(robot, 'link', name='tool0')
    tool = ElementTree.SubElement(robot, 'joint', name='tool0_fixed', type='fixed')
    ElementTree.SubElement(tool, 'parent', link=parent)
    ElementTree.SubElement(tool, 'child', link='tool0')
    _origin(tool, (offset, 0.0, 0.0))
    ElementTree.indent(robot)
    source = ('`python -m planar2dof_sim.urdf` from the parameter defaults' if defaults
              else "planar2dof_sim.urdf from the run's parameters")
    return (f'<?xml version="1.0"?>\n<!-- Written by {source}. -->\n'
            + ElementTree.tostring(robot, encoding='unicode') + '\n')


if __name__ == '__main__':
    sys.stdout.write(urdf_text())
