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
Read the URDF of a serial arm into an :class:`ArmDescription` (urdf_parser_py, no ROS).

The URDF is parsed by urdf_parser_py (urdfdom-py). Every link fixed to another is merged
into it: its inertial joins the parent's by the parallel-axis theorem, its visuals move
into the parent's link frame and the origins of the joints below it are composed. Each
movable (revolute or continuous) joint then carries one :class:`Body`; links fixed to the
root are the ground, their mass ignored. A mesh visual becomes the inertia-equivalent box
of its body (:func:`.mass_properties.equivalent_box`), since a mesh file is not read.

Frames are URDF link frames: a body's properties are in the frame of its link (the child
of its movable joint), a joint's origin in the frame of its parent body's link.

Refused, each with a :class:`UrdfError` of one line,
``<source>: <element kind> '<name>': <what is wrong>; <what is accepted>``: text that is
not XML, not a ``<robot>`` or that urdf_parser_py rejects; prismatic, floating and planar
joints; a link that is the child of two joints, or not below the root (closed loops); more
than one root; a body (or the ground) with more than one movable joint below it; no
movable joint; a body whose merged mass is not > 0 or whose merged inertia is not positive
definite or breaks the triangle inequality; a link with a negative mass or moment; a zero
axis; a number that is not finite; a negative effort or velocity limit; lower > upper.
"""

from dataclasses import dataclass
from pathlib import Path
import re
import xml.etree.ElementTree as ElementTree

import numpy as np
from urdf_parser_py.urdf import Cylinder, Mesh, Sphere, URDF
from urdf_parser_py.xml_reflection.core import ParseError

from .arm import ArmDescription, Body, frozen, JointDescription, Visual
from .mass_properties import (combined, equivalent_box, inertia_fault, inertia_matrix, moved,
                              rpy_matrix)

MOVABLE = ('revolute', 'continuous')
FIXED = 'fixed'
#: Among equally deep links fixed to the last body, this one is the tip (REP 199's flange).
TOOL_FLANGE = 'tool0'


class UrdfError(ValueError):
    """A URDF this reader refuses; the message is one line naming the element."""


def _element_of(path):
    """
    Return (kind, name, inner path) of the element a urdf_parser_py error path names.

    ``/robot[@name='r']/link[@name='a']/inertial`` gives ``('link', 'a', 'inertial')``;
    an element without a name is named by its position: ``/robot/link[2]`` gives
    ``('link', '#2', '')``.
    """
    named = list(re.finditer(r"(\w+)\[@name='([^']*)'\]", path))
    if named:
        last = named[-1]
        return last.group(1), last.group(2), path[last.end():].strip('/')
    kind, _, index = path.rstrip('/').rsplit('/', 1)[-1].partition('[')
    return kind or 'robot', f"#{index.rstrip(']')}" if index else '?', ''


@dataclass
class _Group:
    """A body (or the ground) being assembled: its links in its own link frame."""

    name: str
    parts: list            # (mass, com, inertia) per link, group frame
    visuals: list          # Visual, group frame
    mesh_colours: list     # rgba of each mesh visual (each becomes the equivalent box)
    fixed_links: list      # (depth, order, name, origin in group frame)
    movable: list          # (URDF joint, position, rotation) leaving the group


class _Reader:
    """One reading: the source named in the messages and the robot urdf_parser_py parsed."""

    def __init__(self, text, source):
        self.source = source
        self.robot = self._parse(text)
        self.name = self.robot.name

    def refuse(self, kind, name, wrong, accepted):
        """Raise the one-line :class:`UrdfError` of an element."""
        raise UrdfError(' '.join(f"{self.source}: {kind} '{name}': {wrong}; {accepted}"
                                 .split()))

    def _parse(self, text):
        try:
            root = ElementTree.fromstring(text)
        except ElementTree.ParseError as error:
            self.refuse('document', self.source, f'not XML ({error})',
                        'a URDF: an XML document whose root element is <robot>')
        if root.tag != 'robot':
            self.refuse('element', root.tag, 'the root element is not <robot>',
                        'a URDF: an XML document whose root element is <robot>')
        try:
            return URDF.from_xml_string(text.encode('utf-8'))
        except ParseError as error:
            kind, name, inner = _element_of(str(error.path))
            self.refuse(kind, name, (f'{inner}: ' if inner else '') + str(error.e),
                        'a URDF that urdf_parser_py reads')
        except (ValueError, TypeError, AssertionError, KeyError, AttributeError,
                SyntaxError) as error:
            self.refuse('robot', root.get('name', '?'), str(error),
                        'a URDF that urdf_parser_py reads')

    def finite(self, values, kind, name, what):
        """Return ``values`` as a float array, refusing NaN or infinity."""
        array = np.array(values if values is not None else (), dtype=float)
        if not np.all(np.isfinite(array)):
            self.refuse(kind, name, f'{what} {array.tolist()} is not finite',
                        'finite numbers')
        return array

    def pose(self, origin, kind, name):
        """Return (position [m], rotation) of an ``<origin>`` (identity when absent)."""
        if origin is None:
            return np.zeros(3), np.eye(3)
        xyz = self.finite(origin.xyz if origin.xyz is not None else (0, 0, 0), kind, name,
                          'origin xyz')
        rpy = self.finite(origin.rpy if origin.rpy is not None else (0, 0, 0), kind, name,
                          'origin rpy')
        return xyz, rpy_matrix(rpy)

    def colour(self, material):
        """Return the rgba of a visual's material (its own or the robot's named one)."""
        if material is None:
            return None
        colour = material.color
        if colour is None and material.name:
            named = [m for m in self.robot.materials if m.name == material.name]
            colour = named[0].color if named else None
        return None if colour is None else tuple(float(v) for v in colour.rgba)

    def inertial(self, link, check):
        """Return the (mass, com, inertia) of a link's ``<inertial>`` in its link frame."""
        if link.inertial is None:
            return None
        mass = float(self.finite([link.inertial.mass], 'link', link.name, 'mass')[0])
        com, rotation = self.pose(link.inertial.origin, 'link', link.name)
        tensor = link.inertial.inertia
        entries = ((0.0,) * 6 if tensor is None else
                   [getattr(tensor, key) for key in ('ixx', 'ixy', 'ixz', 'iyy', 'iyz', 'izz')])
        inertia = inertia_matrix(*self.finite(entries, 'link', link.name, 'inertia'))
        if check and mass < 0.0:
            self.refuse('link', link.name, f'mass {mass:g} kg is negative', 'a mass ≥ 0 [kg]')
        fault = inertia_fault(inertia, definite=False) if check else None
        if fault:
            self.refuse('link', link.name, fault,
                        'a symmetric inertia whose principal moments are ≥ 0 (> 0 for a '
                        'body) and satisfy the triangle inequality')
        return mass, com, rotation @ inertia @ rotation.T

    def visual(self, link, visual, position, rotation, group):
        """Add a link's visual to its group, moved into the group frame."""
        offset, turn = self.pose(visual.origin, 'link', link.name)
        geometry = visual.geometry
        rgba = self.colour(visual.material)
        if isinstance(geometry, Mesh):
            group.mesh_colours.append(rgba)
            return
        if isinstance(geometry, Cylinder):
            shape, size = 'cylinder', (geometry.radius, geometry.length)
        elif isinstance(geometry, Sphere):
            shape, size = 'sphere', (geometry.radius,)
        else:
            shape, size = 'box', geometry.size
        size = self.finite(size, 'link', link.name, f'{shape} size')
        group.visuals.append(Visual(shape, frozen(size, (len(size),)),
                                    frozen(position + rotation @ offset, 3),
                                    frozen(rotation @ turn, (3, 3)), rgba))


def _links_and_root(reader):
    """Return ({link name: link}, {link: joint to it}, root name), checking the tree."""
    robot = reader.robot
    links = {}
    for link in robot.links:
        if link.name in links:
            reader.refuse('link', link.name, 'is defined twice', 'unique link names')
        links[link.name] = link
    parent_joint, names = {}, set()
    for joint in robot.joints:
        if joint.name in names:
            reader.refuse('joint', joint.name, 'is defined twice', 'unique joint names')
        names.add(joint.name)
        for role, link in (('parent', joint.parent), ('child', joint.child)):
            if link not in links:
                reader.refuse('joint', joint.name, f"{role} link '{link}' is not defined",
                              'joints between the <link> elements of the URDF')
        if joint.type not in MOVABLE + (FIXED,):
            reader.refuse('joint', joint.name, f"type '{joint.type}' is not modelled",
                          'revolute, continuous or fixed joints')
        if joint.child in parent_joint:
            reader.refuse('link', joint.child,
                          f"is the child of joints '{parent_joint[joint.child].name}' and "
                          f"'{joint.name}' (a closed loop)", 'a tree: one parent joint per link')
        parent_joint[joint.child] = joint
    roots = [name for name in links if name not in parent_joint]
    if len(roots) != 1:
        reader.refuse('robot', reader.name,
                      f'{len(roots)} root links' + (': ' + ', '.join(f"'{r}'" for r in roots)
                                                    if roots else ''),
                      'one tree with one root link (the link no joint has as child)')
    return links, parent_joint, roots[0]


def _groups(reader, links, root):
    """Walk the tree from the root; return {group name: _Group} and each link's group."""
    children = {}
    for joint in reader.robot.joints:
        children.setdefault(joint.parent, []).append(joint)
    groups = {root: _Group(root, [], [], [], [], [])}
    owner = {root: (root, np.zeros(3), np.eye(3), 0)}
    stack, order = [root], 0
    while stack:
        name = stack.pop()
        group_name, position, rotation, depth = owner[name]
        group = groups[group_name]
        link = links[name]
        is_ground = group_name == root
        part = reader.inertial(link, check=not is_ground)
        if part is not None:
            group.parts.append(moved(*part, position, rotation))
        for visual in link.visuals:
            reader.visual(link, visual, position, rotation, group)
        if name != group_name:
            order += 1
            group.fixed_links.append((depth, order, name, position))
        for joint in reversed(children.get(name, [])):
            offset, turn = reader.pose(joint.origin, 'joint', joint.name)
            joint_position, joint_rotation = position + rotation @ offset, rotation @ turn
            if joint.type == FIXED:
                owner[joint.child] = (group_name, joint_position, joint_rotation, depth + 1)
            else:
                group.movable.append((joint, joint_position, joint_rotation))
                groups[joint.child] = _Group(joint.child, [], [], [], [], [])
                owner[joint.child] = (joint.child, np.zeros(3), np.eye(3), 0)
            stack.append(joint.child)
    for name in links:
        if name not in owner:
            reader.refuse('link', name, f"is not connected to the root link '{root}' "
                          '(a closed loop)', 'a tree: every link below the root')
    for group in groups.values():
        group.movable.reverse()
    return groups


def _joint(reader, parent, joint, position, rotation):
    """Return the :class:`JointDescription` of a movable URDF joint."""
    axis = reader.finite(joint.axis if joint.axis is not None else (1.0, 0.0, 0.0),
                         'joint', joint.name, 'axis')
    norm = float(np.linalg.norm(axis))
    if norm == 0.0:
        reader.refuse('joint', joint.name, 'the axis has zero length', 'a non-zero axis xyz')
    lower = upper = effort = velocity = None
    limit = joint.limit
    if limit is not None:
        effort, velocity = reader.finite([limit.effort, limit.velocity], 'joint', joint.name,
                                         'limit effort, velocity')
        for what, value, unit in (('effort', effort, 'N·m'), ('velocity', velocity, 'rad/s')):
            if value < 0.0:
                reader.refuse('joint', joint.name, f'limit {what} {value:g} {unit} is negative',
                              f'a limit ≥ 0 [{unit}] (0: no limit)')
        effort = float(effort) if effort > 0.0 else None
        velocity = float(velocity) if velocity > 0.0 else None
        if joint.type == 'revolute':
            lower, upper = (float(v) for v in reader.finite(
                [limit.lower, limit.upper], 'joint', joint.name, 'limit lower, upper'))
            if lower > upper:
                reader.refuse('joint', joint.name,
                              f'limit lower {lower:g} rad is above upper {upper:g} rad',
                              'lower ≤ upper')
    return JointDescription(joint.name, joint.type, parent, joint.child,
                            frozen(position, 3), frozen(rotation, (3, 3)),
                            frozen(axis / norm, 3), lower, upper, effort, velocity)


def _body(reader, group):
    """Return the :class:`Body` of an assembled group, checking its mass properties."""
    mass, com, inertia = combined(group.parts)
    if not mass > 0.0:
        reader.refuse('link', group.name,
                      f'the body has mass {mass:g} kg (its <inertial> and those of the links '
                      'fixed to it)', 'a movable link whose merged mass is > 0 [kg]')
    fault = inertia_fault(inertia)
    if fault:
        reader.refuse('link', group.name, f'the body (with the links fixed to it): {fault}',
                      'a positive definite inertia whose principal moments satisfy the '
                      'triangle inequality')
    visuals = list(group.visuals)
    if group.mesh_colours:
        edges, axes = equivalent_box(mass, inertia)
        visuals.append(Visual('box', frozen(edges, 3), frozen(com, 3), frozen(axes, (3, 3)),
                              group.mesh_colours[0]))
    return Body(group.name, mass, frozen(com, 3), frozen(inertia, (3, 3)), tuple(visuals))


def _tip(group):
    """Return (origin [m], name) of the deepest link fixed to the last body."""
    if not group.fixed_links:
        return np.zeros(3), group.name
    deepest = max(depth for depth, _, _, _ in group.fixed_links)
    candidates = sorted((name != TOOL_FLANGE, order, name, position)
                        for depth, order, name, position in group.fixed_links
                        if depth == deepest)
    _, _, name, position = candidates[0]
    return position, name


def read_urdf(text, source='robot_description'):
    """
    Return the :class:`ArmDescription` of the URDF of a serial arm.

    :param text: URDF XML text (str, or UTF-8 bytes)
    :param source: where the text came from, the first word of every error message
    :raises UrdfError: for a URDF this reader refuses (see the module docstring)
    """
    if isinstance(text, bytes):
        text = text.decode('utf-8')
    reader = _Reader(text, source)
    links, _, root = _links_and_root(reader)
    groups = _groups(reader, links, root)
    joints, group = [], groups[root]
    while group.movable:
        if len(group.movable) > 1:
            names = ', '.join(f"'{joint.name}'" for joint, _, _ in group.movable)
            reader.refuse('link', group.name,
                          f'{len(group.movable)} movable joints below it ({names}): a branching '
                          'tree', 'a serial chain: at most one movable joint below each body')
        joint, position, rotation = group.movable[0]
        joints.append(_joint(reader, group.name, joint, position, rotation))
        group = groups[joint.child]
    if not joints:
        reader.refuse('robot', reader.name, 'has no movable joint',
                      'at least one revolute or continuous joint')
    bodies = tuple(_body(reader, groups[joint.child]) for joint in joints)
    tip, tip_link = _tip(group)
    return ArmDescription(reader.name, root, bodies, tuple(joints), frozen(tip, 3), tip_link,
                          text)


def read_urdf_file(path):
    """
    Return the :class:`ArmDescription` of a URDF file (its path names it in errors).

    :param path: URDF file path
    :raises UrdfError: for a URDF this reader refuses
    :raises OSError: when the file cannot be read
    """
    return read_urdf(Path(path).read_text(encoding='utf-8'), source=str(path))


__all__ = ['ArmDescription', 'Body', 'JointDescription', 'read_urdf', 'read_urdf_file',
           'UrdfError', 'Visual']
