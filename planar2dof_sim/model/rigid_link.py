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

from collections import namedtuple

from numba import njit
import numpy as np

from . import quaternion
from .elements import (add, EulerJunctionStructure, gravity_potential, GravitySource,
                       gyroscopic_effort, lever_arm, mat_t_vec, mat_vec, ModulatedTransformer,
                       point_flow, rotational_energy, rotational_flow, RotationalInertia, sub,
                       translational_energy, translational_flow, TranslationalInertia, vec3,
                       ZERO3)

STATE_SIZE = 13
POSITION, ORIENTATION, MOMENTUM, ANGULAR_MOMENTUM = (slice(0, 3), slice(3, 7), slice(7, 10),
                                                     slice(10, 13))

#: Layout of a link's packed parameter row (:meth:`RigidLink.packed`): mass m [kg], the
#: diagonal J⁻¹ [1/(kg·m²)], the proximal and distal MTF offsets r_b [m], the weight m·g [N].
MASS, INVERSE_MOMENTS, PROXIMAL_OFFSET, DISTAL_OFFSET, WEIGHT = 0, 1, 4, 7, 10
LINK_PARAMETERS = 13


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


#: Power port of a body at a point: where a joint attaches. Fields (3-tuples, the rotation a
#: tuple of rows): position_w [m], velocity_w [m/s], rotation (port frame to world),
#: quaternion (the same orientation, w x y z, any norm), omega_w [rad/s] (angular velocity of
#: the port frame, world frame), lever_w [m] (port relative to the body centre of mass).
Port = namedtuple('Port', ('position_w', 'velocity_w', 'rotation', 'quaternion', 'omega_w',
                           'lever_w'))

#: Flows and orientation of one link, computed once per right-hand-side evaluation:
#: position_w [m], quaternion (as integrated), rotation (body to world, normalised),
#: momentum_w p [kg·m/s], angular_momentum_b h [kg·m²/s], velocity_w v_cm [m/s],
#: omega_b ω body frame [rad/s], omega_w ω world frame [rad/s].
LinkState = namedtuple('LinkState', ('position_w', 'quaternion', 'rotation', 'momentum_w',
                                     'angular_momentum_b', 'velocity_w', 'omega_b', 'omega_w'))


@njit(cache=True, error_model='numpy')
def ground_port():
    """Return the port of the inertial frame: at the world origin, at rest, unrotated."""
    return Port(ZERO3, ZERO3, ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)),
                (1.0, 0.0, 0.0, 0.0), ZERO3, ZERO3)


@njit(cache=True, error_model='numpy')
def link_state(x, offset, packed):
    """
    Return the :data:`LinkState` of the link whose 13 states start at ``x[offset]``.

    :param x: state vector (array)
    :param offset: index of the link's first state
    :param packed: the link's parameter row (:data:`MASS` … :data:`WEIGHT`)
    """
    position_w = vec3(x, offset)
    q = (x[offset + 3], x[offset + 4], x[offset + 5], x[offset + 6])
    rotation = quaternion.rotation(q)
    momentum_w = vec3(x, offset + 7)
    angular_momentum_b = vec3(x, offset + 10)
    velocity_w = translational_flow(momentum_w, packed[MASS])
    omega_b = rotational_flow(angular_momentum_b, vec3(packed, INVERSE_MOMENTS))
    return LinkState(position_w, q, rotation, momentum_w, angular_momentum_b, velocity_w,
                     omega_b, mat_vec(rotation, omega_b))


@njit(cache=True, error_model='numpy')
def body_port(s, offset_b):
    """Return the :data:`Port` at the body point ``offset_b`` [m] through its MTF."""
    lever_w = lever_arm(s.rotation, offset_b)
    return Port(add(s.position_w, lever_w), point_flow(s.velocity_w, s.omega_w, lever_w),
                s.rotation, s.quaternion, s.omega_w, lever_w)


@njit(cache=True, error_model='numpy')
def link_rate(s, force_w, torque_w, packed, out, offset):
    """
    Write a link's 13 state derivatives into ``out[offset:offset + 13]``.

    ṙ = v, q̇ = ½ q ⊗ ω_b, ṗ = F + m·g, ḣ_b = Rᵀτ − ω_b × h_b.

    :param s: :data:`LinkState`
    :param force_w: sum of port forces, world frame [N] (the weight is added here)
    :param torque_w: sum of torques about the centre of mass, world frame [N·m]
    :param packed: the link's parameter row
    """
    q_rate = quaternion.rate_t(s.quaternion, s.omega_b)
    torque_b = sub(mat_t_vec(s.rotation, torque_w),
                   gyroscopic_effort(s.omega_b, s.angular_momentum_b))
    for k in range(3):
        out[offset + k] = s.velocity_w[k]
        out[offset + 7 + k] = force_w[k] + packed[WEIGHT + k]
        out[offset + 10 + k] = torque_b[k]
    for k in range(4):
        out[offset + 3 + k] = q_rate[k]


@njit(cache=True, error_model='numpy')
def link_kinetic_energy(s, packed):
    """Return translational plus rotational kinetic energy [J]."""
    return (translational_energy(s.momentum_w, packed[MASS])
            + rotational_energy(s.angular_momentum_b, vec3(packed, INVERSE_MOMENTS)))


@njit(cache=True, error_model='numpy')
def link_potential_energy(s, packed):
    """Return the gravitational potential energy of the link [J]."""
    return gravity_potential(vec3(packed, WEIGHT), s.position_w)


class Ground:
    """The inertial frame as the first body of the chain: one port at the origin, at rest."""

    def distal_port(self, _state=None):
        """Return the fixed port at the world origin (joint 1's frame)."""
        return ground_port()


class RigidLink:
    """
    A rigid solid cylinder: two I elements, the Euler junction structure, two MTF ports.

    The chain reads the parameters through :meth:`packed` when it is built; change a link by
    building a new chain.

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
        self._packed = self.packed()

    @property
    def mass(self):
        """Link mass [kg]."""
        return self.translational.mass

    def packed(self):
        """Return the parameter row the compiled laws read (layout :data:`MASS` …)."""
        row = np.empty(LINK_PARAMETERS)
        row[MASS] = self.translational.mass
        row[INVERSE_MOMENTS:INVERSE_MOMENTS + 3] = self.rotational.inverse_moments
        row[PROXIMAL_OFFSET:PROXIMAL_OFFSET + 3] = self.proximal.offset_b
        row[DISTAL_OFFSET:DISTAL_OFFSET + 3] = self.distal.offset_b
        row[WEIGHT:WEIGHT + 3] = self.weight.force_w
        return row

    def state(self, x):
        """Return the :data:`LinkState` for this link's 13 states ``x``."""
        return link_state(np.ascontiguousarray(x, dtype=float), 0, self._packed)

    def proximal_port(self, s):
        """Return the port at the proximal end (where this link's joint attaches)."""
        return body_port(s, vec3(self._packed, PROXIMAL_OFFSET))

    def distal_port(self, s):
        """Return the port at the distal end (the next joint, or the end effector)."""
        return body_port(s, vec3(self._packed, DISTAL_OFFSET))

    def derivative(self, s, force_w, torque_w, out):
        """
        Write this link's state derivative into ``out`` (13 numbers).

        :param s: :data:`LinkState`
        :param force_w: sum of port forces, world frame [N] (the weight is added here)
        :param torque_w: sum of torques about the centre of mass, world frame [N·m]
        :param out: view of the chain's derivative vector
        """
        link_rate(s, tuple(force_w), tuple(torque_w), self._packed, out, 0)

    def kinetic_energy(self, s):
        """Return translational plus rotational kinetic energy [J]."""
        return link_kinetic_energy(s, self._packed)

    def place(self, proximal_point_w, heading, out):
        """
        Write the 13 states of this link at rest, flat, proximal end at a given point.

        :param proximal_point_w: proximal port position, world frame [m]
        :param heading: rotation of the body x axis about world z [rad]
        :param out: view of the chain's state vector
        """
        q = quaternion.about_z(heading)
        out[ORIENTATION] = q
        out[POSITION] = (np.asarray(proximal_point_w)
                         - self.proximal.lever_arm(quaternion.to_matrix(q)))
        out[MOMENTUM] = 0.0
        out[ANGULAR_MOMENTUM] = 0.0
