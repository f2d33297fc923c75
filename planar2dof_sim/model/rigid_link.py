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
A rigid link as a multibond-graph object with a port at each end.

Body frame: origin at the centre of mass. For the paper's cylinders its x runs along the
cylinder axis (from the proximal to the distal end) and z is parallel to the joint axes
when the arm is flat; a link read from a URDF keeps the axes of its URDF link frame, with
the full inertia tensor in them. Each port (MTF) is a frame fixed in the body: an origin
(offset from the centre of mass) and axes (the joint frame, its z the joint axis).

State of one link (13 numbers, in this order): centre-of-mass position r_w [m],
orientation quaternion (w, x, y, z), translational momentum p_w [kg·m/s] (world frame) and
angular momentum h_b [kg·m²/s] (body frame) — the displacements of the two I elements.
"""

from collections import namedtuple

from numba import njit
import numpy as np

from . import quaternion
from .elements import (add, EulerJunctionStructure, gravity_potential, GravitySource,
                       gyroscopic_effort, lever_arm, mat_mat, mat_t_vec, mat_vec,
                       ModulatedTransformer, point_flow, rotational_energy, rotational_flow,
                       RotationalInertia, sub, translational_energy, translational_flow,
                       TranslationalInertia, vec3, ZERO3)

STATE_SIZE = 13
POSITION, ORIENTATION, MOMENTUM, ANGULAR_MOMENTUM = (slice(0, 3), slice(3, 7), slice(7, 10),
                                                     slice(10, 13))

#: Layout of a link's packed parameter row (:meth:`RigidLink.packed`): mass m [kg], J⁻¹
#: row by row (body frame) [1/(kg·m²)], the proximal and the distal port blocks, the weight
#: m·g (world frame) [N].
MASS, INVERSE_INERTIA, PROXIMAL_PORT, DISTAL_PORT, WEIGHT = 0, 1, 10, 26, 42
LINK_PARAMETERS = 45
#: Layout of a port block, from its start: the MTF offset r_b [m], the port axes in the body
#: frame R_p (row by row) and the same rotation as a unit quaternion q_p (w, x, y, z).
PORT_OFFSET, PORT_ROTATION, PORT_QUATERNION = 0, 3, 12
PORT_SIZE = 16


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
def mat3(a, start):
    """Return the 3×3 matrix stored row by row from ``a[start]`` as a tuple of rows."""
    return (vec3(a, start), vec3(a, start + 3), vec3(a, start + 6))


@njit(cache=True, error_model='numpy')
def vec4(a, start):
    """Return the quaternion ``(a[start], …, a[start + 3])`` of an array."""
    return (a[start], a[start + 1], a[start + 2], a[start + 3])


@njit(cache=True, error_model='numpy')
def ground_port(packed):
    """
    Return the port of the inertial frame at rest: joint 1's frame on the ground.

    :param packed: the ground's parameter row (only its distal port block is read: the
        offset is the frame's world position [m], the axes its world orientation)
    """
    return Port(vec3(packed, DISTAL_PORT + PORT_OFFSET), ZERO3,
                mat3(packed, DISTAL_PORT + PORT_ROTATION),
                vec4(packed, DISTAL_PORT + PORT_QUATERNION), ZERO3, ZERO3)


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
    omega_b = rotational_flow(angular_momentum_b, mat3(packed, INVERSE_INERTIA))
    return LinkState(position_w, q, rotation, momentum_w, angular_momentum_b, velocity_w,
                     omega_b, mat_vec(rotation, omega_b))


@njit(cache=True, error_model='numpy')
def body_port(s, packed, port):
    """
    Return the :data:`Port` of one of a link's port blocks through its MTF.

    :param s: :data:`LinkState`
    :param packed: the link's parameter row
    :param port: start of the block, :data:`PROXIMAL_PORT` or :data:`DISTAL_PORT`
    """
    lever_w = lever_arm(s.rotation, vec3(packed, port + PORT_OFFSET))
    return Port(add(s.position_w, lever_w), point_flow(s.velocity_w, s.omega_w, lever_w),
                mat_mat(s.rotation, mat3(packed, port + PORT_ROTATION)),
                quaternion.multiply_t(s.quaternion, vec4(packed, port + PORT_QUATERNION)),
                s.omega_w, lever_w)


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
            + rotational_energy(s.angular_momentum_b, mat3(packed, INVERSE_INERTIA)))


@njit(cache=True, error_model='numpy')
def link_potential_energy(s, packed):
    """Return the gravitational potential energy of the link [J]."""
    return gravity_potential(vec3(packed, WEIGHT), s.position_w)


def _port_block(transformer):
    """Return the packed block of one MTF port (layout :data:`PORT_OFFSET` …)."""
    block = np.empty(PORT_SIZE)
    block[PORT_OFFSET:PORT_OFFSET + 3] = transformer.offset_b
    block[PORT_ROTATION:PORT_ROTATION + 9] = transformer.rotation_b.ravel()
    block[PORT_QUATERNION:PORT_QUATERNION + 4] = quaternion.from_matrix(transformer.rotation_b)
    return block


class Ground:
    """
    The inertial frame as the first body of the chain: one port, joint 1's frame, at rest.

    :param position_w: joint 1's frame origin, world frame [m] (default: the origin)
    :param rotation_w: joint 1's frame axes in the world frame (default: the world's)
    """

    def __init__(self, position_w=(0.0, 0.0, 0.0), rotation_w=None):
        self.distal = ModulatedTransformer(position_w, rotation_w)

    def packed(self):
        """Return the ground's parameter row: only its distal port block is read."""
        row = np.zeros(LINK_PARAMETERS)
        row[DISTAL_PORT:DISTAL_PORT + PORT_SIZE] = _port_block(self.distal)
        return row

    def distal_port(self, _state=None):
        """Return the fixed port of joint 1's frame."""
        return ground_port(self.packed())


class RigidLink:
    """
    A rigid body: two I elements, the Euler junction structure, two MTF ports, its weight.

    The chain reads the parameters through :meth:`packed` when it is built; change a link by
    building a new chain.

    :param name: link name, e.g. ``link1`` (a URDF link name for a read arm)
    :param mass: mass [kg]
    :param inertia_b: inertia tensor about the centre of mass, body frame [kg·m²] (3×3)
    :param proximal: :class:`~planar2dof_sim.model.elements.ModulatedTransformer` to the
        port where this link's joint attaches (its axes: the joint frame at zero angle)
    :param distal: MTF to the port of the next joint's frame (or the end effector)
    :param gravity_w: gravitational acceleration, world frame [m/s²]
    """

    def __init__(self, name, mass, inertia_b, proximal, distal, gravity_w):
        self.name = name
        self.translational = TranslationalInertia(mass)
        self.rotational = RotationalInertia(inertia_b)
        self.junction = EulerJunctionStructure()
        self.proximal = proximal
        self.distal = distal
        self.weight = GravitySource(mass, gravity_w)
        self._packed = self.packed()

    @classmethod
    def cylinder(cls, name, mass, length, radius, gravity_w):
        """
        Return the paper's link: a solid cylinder along body x, a port at each end.

        :param length: length along the body x axis [m]; the ports sit at ∓length/2
        :param radius: cylinder radius [m]
        """
        return cls(name, mass, np.diag(cylinder_principal_moments(mass, length, radius)),
                   ModulatedTransformer([-0.5 * length, 0.0, 0.0]),
                   ModulatedTransformer([0.5 * length, 0.0, 0.0]), gravity_w)

    @property
    def mass(self):
        """Link mass [kg]."""
        return self.translational.mass

    def packed(self):
        """Return the parameter row the compiled laws read (layout :data:`MASS` …)."""
        row = np.empty(LINK_PARAMETERS)
        row[MASS] = self.translational.mass
        row[INVERSE_INERTIA:INVERSE_INERTIA + 9] = self.rotational.inverse_inertia.ravel()
        row[PROXIMAL_PORT:PROXIMAL_PORT + PORT_SIZE] = _port_block(self.proximal)
        row[DISTAL_PORT:DISTAL_PORT + PORT_SIZE] = _port_block(self.distal)
        row[WEIGHT:WEIGHT + 3] = self.weight.force_w
        return row

    def state(self, x):
        """Return the :data:`LinkState` for this link's 13 states ``x``."""
        return link_state(np.ascontiguousarray(x, dtype=float), 0, self._packed)

    def proximal_port(self, s):
        """Return the port where this link's joint attaches."""
        return body_port(s, self._packed, PROXIMAL_PORT)

    def distal_port(self, s):
        """Return the port of the next joint (or the end effector)."""
        return body_port(s, self._packed, DISTAL_PORT)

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

    def place(self, port_position_w, port_quaternion, out):
        """
        Write the 13 states of this link at rest with its proximal port at a given frame.

        :param port_position_w: where the proximal port's origin goes, world frame [m]
        :param port_quaternion: the proximal port frame's orientation (w, x, y, z)
        :param out: view of the chain's state vector
        """
        # The body is the port frame turned back by the port's own axes: q_b = q_port ⊗ q_p⁻¹.
        q = quaternion.multiply(port_quaternion,
                                quaternion.conjugate(quaternion.from_matrix(
                                    self.proximal.rotation_b)))
        out[ORIENTATION] = q
        out[POSITION] = (np.asarray(port_position_w)
                         - self.proximal.lever_arm(quaternion.to_matrix(q)))
        out[MOMENTUM] = 0.0
        out[ANGULAR_MOMENTUM] = 0.0
