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
A rigid cylindrical link as a multibond-graph object with a port at each end.

Body frame: origin at the centre of mass, x along the cylinder axis (from the proximal to
the distal end), z parallel to the joint axes when the arm is flat.

State of one link (13 numbers, in this order): centre-of-mass position r_w [m],
orientation quaternion (w, x, y, z), translational momentum p_w [kg·m/s] (world frame) and
angular momentum h_b [kg·m²/s] (body frame) — the displacements of the two I elements.
"""

import numpy as np

from . import quaternion
from .elements import (EulerJunctionStructure, GravitySource, ModulatedTransformer,
                       RotationalInertia, TranslationalInertia)

STATE_SIZE = 13
POSITION, ORIENTATION, MOMENTUM, ANGULAR_MOMENTUM = (slice(0, 3), slice(3, 7), slice(7, 10),
                                                     slice(10, 13))


def cylinder_principal_moments(mass, length, radius):
    """
    Return the principal moments of a solid cylinder about its centre of mass.

    :param mass: mass [kg]
    :param length: length along the cylinder axis [m]
    :param radius: radius [m]
    :return: (J_axis, J_perp, J_perp) [kg·m²], axis first (body x)
    """
    axial = 0.5 * mass * radius ** 2
    transverse = mass * (3.0 * radius ** 2 + length ** 2) / 12.0
    return np.array([axial, transverse, transverse])


class Port:
    """
    Power port of a body at a point: where a joint attaches.

    :ivar position_w: port position, world frame [m]
    :ivar velocity_w: port velocity, world frame [m/s]
    :ivar rotation: port frame orientation (port to world), 3×3
    :ivar quaternion: the same orientation as a unit quaternion
    :ivar omega_w: angular velocity of the port frame, world frame [rad/s]
    :ivar lever_w: port position relative to the body centre of mass, world frame [m]
    """

    __slots__ = ('position_w', 'velocity_w', 'rotation', 'quaternion', 'omega_w', 'lever_w')

    def __init__(self, position_w, velocity_w, rotation, quaternion_, omega_w, lever_w):
        self.position_w = position_w
        self.velocity_w = velocity_w
        self.rotation = rotation
        self.quaternion = quaternion_
        self.omega_w = omega_w
        self.lever_w = lever_w


class Ground:
    """The inertial frame as the first body of the chain: one port at the origin, at rest."""

    def __init__(self):
        zero = np.zeros(3)
        self._port = Port(zero, zero, np.eye(3), np.array([1.0, 0.0, 0.0, 0.0]), zero, zero)

    def distal_port(self, _state=None):
        """Return the fixed port at the world origin (joint 1's frame)."""
        return self._port


class LinkState:
    """
    Flows and orientation of one link, computed once per right-hand-side evaluation.

    :ivar position_w: centre of mass [m]; :ivar momentum_w: p [kg·m/s]
    :ivar angular_momentum_b: h [kg·m²/s]; :ivar quaternion: orientation (normalised)
    :ivar rotation: body to world; :ivar velocity_w: v_cm [m/s]
    :ivar omega_b: ω body frame [rad/s]; :ivar omega_w: ω world frame [rad/s]
    """

    __slots__ = ('position_w', 'quaternion', 'rotation', 'momentum_w', 'angular_momentum_b',
                 'velocity_w', 'omega_b', 'omega_w')


class RigidLink:
    """
    A rigid solid cylinder: two I elements, the Euler junction structure, two MTF ports.

    :param name: link name, e.g. ``link1``
    :param mass: mass [kg]
    :param length: length along the body x axis [m]; the ports sit at ∓length/2
    :param radius: cylinder radius [m]
    :param gravity_w: gravitational acceleration, world frame [m/s²]
    """

    def __init__(self, name, mass, length, radius, gravity_w):
        self.name = name
        self.length = float(length)
        self.radius = float(radius)
        self.translational = TranslationalInertia(mass)
        self.rotational = RotationalInertia(cylinder_principal_moments(mass, length, radius))
        self.junction = EulerJunctionStructure()
        self.proximal = ModulatedTransformer([-0.5 * length, 0.0, 0.0])
        self.distal = ModulatedTransformer([0.5 * length, 0.0, 0.0])
        self.weight = GravitySource(mass, gravity_w)

    @property
    def mass(self):
        """Link mass [kg]."""
        return self.translational.mass

    def state(self, x):
        """Return the :class:`LinkState` for this link's 13 states ``x``."""
        s = LinkState()
        s.position_w = x[POSITION]
        s.quaternion = x[ORIENTATION]
        s.rotation = quaternion.to_matrix(s.quaternion)
        s.momentum_w = x[MOMENTUM]
        s.angular_momentum_b = x[ANGULAR_MOMENTUM]
        s.velocity_w = self.translational.flow(s.momentum_w)
        s.omega_b = self.rotational.flow(s.angular_momentum_b)
        s.omega_w = s.rotation @ s.omega_b
        return s

    def _port(self, s, transformer):
        lever_w = transformer.lever_arm(s.rotation)
        return Port(s.position_w + lever_w,
                    transformer.point_flow(s.velocity_w, s.omega_w, lever_w),
                    s.rotation, s.quaternion, s.omega_w, lever_w)

    def proximal_port(self, s):
        """Return the port at the proximal end (where this link's joint attaches)."""
        return self._port(s, self.proximal)

    def distal_port(self, s):
        """Return the port at the distal end (the next joint, or the end effector)."""
        return self._port(s, self.distal)

    def derivative(self, s, force_w, torque_w, out):
        """
        Write this link's state derivative into ``out`` (13 numbers).

        :param s: :class:`LinkState`
        :param force_w: sum of port forces, world frame [N] (the weight is added here)
        :param torque_w: sum of torques about the centre of mass, world frame [N·m]
        :param out: view of the chain's derivative vector
        """
        out[POSITION] = s.velocity_w
        out[ORIENTATION] = quaternion.rate(s.quaternion, s.omega_b)
        out[MOMENTUM] = force_w + self.weight.force_w
        torque_b = s.rotation.T @ torque_w
        out[ANGULAR_MOMENTUM] = torque_b - self.junction.gyroscopic_effort(
            s.omega_b, s.angular_momentum_b)

    def kinetic_energy(self, s):
        """Return translational plus rotational kinetic energy [J]."""
        return (self.translational.energy(s.momentum_w)
                + self.rotational.energy(s.angular_momentum_b))

    def place(self, proximal_point_w, heading, out):
        """
        Write the 13 states of this link at rest, flat, proximal end at a given point.

        :param proximal_point_w: proximal port position, world frame [m]
        :param heading: rotation of the body x axis about world z [rad]
        :param out: view of the chain's state vector
        """
        q = quaternion.about_z(heading)
        out[ORIENTATION] = q
        out[POSITION] = proximal_point_w - quaternion.to_matrix(q) @ self.proximal.offset_b
        out[MOMENTUM] = 0.0
        out[ANGULAR_MOMENTUM] = 0.0
