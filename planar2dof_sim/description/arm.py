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
The neutral description of a serial arm: bodies, joints and the end-effector point.

What the model builder consumes, whatever the arm was read from (:mod:`.urdf_reader`).
Frames are URDF link frames: a body's properties are in the frame of its link (the child
of its movable joint), a joint's origin in the frame of its parent body's link. Arrays are
float64 and read-only; the classes compare by identity (``eq=False``: numpy arrays have no
single truth value).
"""

from dataclasses import dataclass

import numpy as np


def frozen(values, shape):
    """Return a read-only float64 copy of ``values`` reshaped to ``shape``."""
    array = np.array(values, dtype=float).reshape(shape)
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class Visual:
    """
    One visual of a body, in the body's URDF link frame.

    :param shape: ``'cylinder'``, ``'box'`` or ``'sphere'`` (a mesh is read as the
        inertia-equivalent box of its body)
    :param size: cylinder (radius, length), box (x, y, z) full edges, sphere (radius,) [m]
    :param position: (3,) origin of the shape in the link frame [m]
    :param rotation: (3, 3) axes of the shape in the link frame (a cylinder's axis is its z)
    :param rgba: colour (red, green, blue, alpha) in [0, 1], or None when the URDF has none
    """

    shape: str
    size: np.ndarray
    position: np.ndarray
    rotation: np.ndarray
    rgba: tuple = None


@dataclass(frozen=True, eq=False)
class Body:
    """
    One moving link with every link fixed to it merged in.

    :param name: URDF name of the link (the child of its movable joint)
    :param mass: mass [kg] (> 0)
    :param com: (3,) centre of mass in the link frame [m]
    :param inertia: (3, 3) symmetric inertia about the centre of mass, link axes [kg·m²]
    :param visuals: tuple of :class:`Visual`
    """

    name: str
    mass: float
    com: np.ndarray
    inertia: np.ndarray
    visuals: tuple


@dataclass(frozen=True, eq=False)
class JointDescription:
    """
    One movable joint of the chain.

    :param name: URDF joint name
    :param kind: ``'revolute'`` or ``'continuous'``
    :param parent: URDF name of the parent body (of the root link for the first joint)
    :param child: URDF name of the child body
    :param position: (3,) joint origin in the parent body's link frame [m], the fixed
        joints in between composed in
    :param rotation: (3, 3) joint frame axes in the parent body's link frame
    :param axis: (3,) unit axis in the joint frame (= the child link frame)
    :param lower: lower position limit [rad]; None for continuous or without ``<limit>``
    :param upper: upper position limit [rad]; None likewise
    :param effort: effort limit [N·m] (> 0), None when absent or 0
    :param velocity: velocity limit [rad/s] (> 0), None when absent or 0
    """

    name: str
    kind: str
    parent: str
    child: str
    position: np.ndarray
    rotation: np.ndarray
    axis: np.ndarray
    lower: float = None
    upper: float = None
    effort: float = None
    velocity: float = None


@dataclass(frozen=True, eq=False)
class ArmDescription:
    """
    A serial arm read from a URDF.

    :param name: robot name
    :param root: root link name (the ground, with every link fixed to it)
    :param bodies: one :class:`Body` per movable joint, base first
    :param joints: :class:`JointDescription` per movable joint; ``joints[i]`` carries
        ``bodies[i]``
    :param tip: (3,) end-effector point in the last body's link frame [m]: the origin of
        the deepest link fixed to the last body, else (0, 0, 0)
    :param tip_link: name of that link (the last body's name when there is none)
    :param urdf: the URDF text read
    """

    name: str
    root: str
    bodies: tuple
    joints: tuple
    tip: np.ndarray
    tip_link: str
    urdf: str

    @property
    def joint_names(self):
        """Return the movable joints' names, base first."""
        return [joint.name for joint in self.joints]
