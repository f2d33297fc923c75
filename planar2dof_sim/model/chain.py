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
Junction structure of a serial chain: ground, N rigid links, N flexible joints.

Joint i connects body i−1 (the ground for i = 1) at its distal port to link i at its
proximal port. The ground is body 0: row 0 of the packed link table, of which only the
distal port (joint 1's frame) is read. The chain gathers the joint efforts on every body
(the 0-junctions of each body's velocity and angular velocity) and writes ẋ = f(x, τ).

State vector: the 13 states of each link in order, then two energy accounts, the actuator
work [J] and the dissipated energy [J], integrated with the rest so that the energy balance
can be checked to the integrator's tolerance.

The junction structure is compiled with numba (:func:`chain_derivative`,
:func:`chain_outputs`) over the parameter rows the links and joints pack
(:meth:`~planar2dof_sim.model.rigid_link.RigidLink.packed`,
:meth:`~planar2dof_sim.model.joint.FlexibleJoint.packed`); :class:`SerialChain` is the
Python face of it and the compiled integrators call :func:`chain_derivative` directly.
"""

from dataclasses import dataclass
import math

from numba import njit
import numpy as np

from . import quaternion
from .elements import add, torque_of, ZERO3
from .joint import (child_axis, FlexibleJoint, joint_angle, joint_interaction,
                    JOINT_PARAMETERS, joint_spring_energy, tilt_angles)
from .names import numbered_names
from .rigid_link import (body_port, DISTAL_PORT, Ground, ground_port, link_kinetic_energy,
                         LINK_PARAMETERS, link_potential_energy, link_rate, link_state,
                         PROXIMAL_PORT, RigidLink, STATE_SIZE)

#: Columns of the per-joint output table :func:`chain_outputs` writes (one row per joint i
#: and its child link i).
(OUT_ANGLE, OUT_RATE, OUT_TILT, OUT_DISPLACEMENT, OUT_CM, OUT_MOMENTUM, OUT_ORIENTATION,
 OUT_FORCE, OUT_TORQUE) = 0, 1, 2, 4, 7, 10, 13, 17, 20
OUT_COLUMNS = 23
#: Entries of the chain totals :func:`chain_outputs` writes.
(TOTAL_END_EFFECTOR, TOTAL_KINETIC, TOTAL_SPRING, TOTAL_GRAVITY, TOTAL_DISSIPATED,
 TOTAL_ACTUATOR) = 0, 3, 4, 5, 6, 7
TOTAL_ENTRIES = 8


@njit(cache=True, error_model='numpy')
def chain_derivative(x, motor_torques, links, joints, xdot):
    """
    Write ẋ = f(x, τ) into ``xdot``: the junction structure of the whole chain.

    Joint i joins body i−1's distal port (the ground for i = 0) to link i's proximal port;
    the 0-junctions of each body gather the efforts of its two joints. Link i's derivative
    is written once joint i + 1 has added its reaction.

    :param x: state vector (13 per link, then the two energy accounts)
    :param motor_torques: actuator torque of each joint about its z axis [N·m] (array)
    :param links: packed link parameters: row 0 the ground, then one row per link
    :param joints: packed joint parameters, one row per joint
    :param xdot: output array, same layout as ``x``
    """
    n = joints.shape[0]
    parent = ground_port(links[0])
    previous = link_state(x, 0, links[1])
    force_previous = ZERO3
    torque_previous = ZERO3
    actuator_power = 0.0
    dissipated_power = 0.0
    for i in range(n):
        s = link_state(x, STATE_SIZE * i, links[i + 1])
        child = body_port(s, links[i + 1], PROXIMAL_PORT)
        act = joint_interaction(parent, child, motor_torques[i], joints[i])
        if i > 0:
            force_previous = add(force_previous, act.force_parent_w)
            torque_previous = add(torque_previous, add(
                act.torque_parent_w, torque_of(act.force_parent_w, parent.lever_w)))
            link_rate(previous, force_previous, torque_previous, links[i], xdot,
                      STATE_SIZE * (i - 1))
        force_previous = add(ZERO3, act.force_child_w)
        torque_previous = add(ZERO3, add(act.torque_child_w,
                                         torque_of(act.force_child_w, child.lever_w)))
        actuator_power += act.actuator_power
        dissipated_power += act.dissipated_power
        parent = body_port(s, links[i + 1], DISTAL_PORT)
        previous = s
    link_rate(previous, force_previous, torque_previous, links[n], xdot,
              STATE_SIZE * (n - 1))
    xdot[STATE_SIZE * n] = actuator_power
    xdot[STATE_SIZE * n + 1] = dissipated_power


@njit(cache=True, error_model='numpy')
def chain_outputs(x, motor_torques, links, joints, table, totals):
    """
    Write everything the model reports at state ``x`` into ``table`` and ``totals``.

    :param table: (n, :data:`OUT_COLUMNS`) array, row i for joint i and link i
    :param totals: (:data:`TOTAL_ENTRIES`,) array: end effector [m], kinetic, spring and
        gravity energy [J], dissipated and actuator power [W]
    """
    n = joints.shape[0]
    parent = ground_port(links[0])
    kinetic = spring = gravity = dissipated = actuator = 0.0
    for i in range(n):
        s = link_state(x, STATE_SIZE * i, links[i + 1])
        child = body_port(s, links[i + 1], PROXIMAL_PORT)
        act = joint_interaction(parent, child, motor_torques[i], joints[i])
        row = table[i]
        row[OUT_ANGLE] = joint_angle(parent, child)
        row[OUT_RATE] = act.relative_omega_j[2]
        row[OUT_TILT], row[OUT_TILT + 1] = tilt_angles(child_axis(parent, child))
        norm = math.sqrt(s.quaternion[0] ** 2 + s.quaternion[1] ** 2 + s.quaternion[2] ** 2
                         + s.quaternion[3] ** 2)
        for k in range(3):
            row[OUT_DISPLACEMENT + k] = act.displacement_j[k]
            row[OUT_CM + k] = s.position_w[k]
            row[OUT_MOMENTUM + k] = s.momentum_w[k]
            row[OUT_FORCE + k] = act.force_j[k]
            row[OUT_TORQUE + k] = act.torque_j[k]
        for k in range(4):
            row[OUT_ORIENTATION + k] = s.quaternion[k] / norm
        kinetic += link_kinetic_energy(s, links[i + 1])
        spring += joint_spring_energy(parent, child, joints[i])
        gravity += link_potential_energy(s, links[i + 1])
        dissipated += act.dissipated_power
        actuator += act.actuator_power
        parent = body_port(s, links[i + 1], DISTAL_PORT)
    for k in range(3):
        totals[TOTAL_END_EFFECTOR + k] = parent.position_w[k]
    totals[TOTAL_KINETIC] = kinetic
    totals[TOTAL_SPRING] = spring
    totals[TOTAL_GRAVITY] = gravity
    totals[TOTAL_DISSIPATED] = dissipated
    totals[TOTAL_ACTUATOR] = actuator


@njit(cache=True, error_model='numpy')
def chain_outputs_along(states, motor_torques, links, joints, tables, totals):
    """Run :func:`chain_outputs` on every row of ``states`` (rows of tables, totals)."""
    for k in range(states.shape[0]):
        chain_outputs(states[k], motor_torques[k], links, joints, tables[k], totals[k])


@njit(cache=True, error_model='numpy')
def chain_joint_angles(x, links, angles, rates):
    """Write the joint angles [rad] and rates [rad/s] (what the encoders measure)."""
    parent = ground_port(links[0])
    for i in range(links.shape[0] - 1):
        s = link_state(x, STATE_SIZE * i, links[i + 1])
        child = body_port(s, links[i + 1], PROXIMAL_PORT)
        angles[i] = joint_angle(parent, child)
        r = parent.rotation
        rates[i] = (r[0][2] * (child.omega_w[0] - parent.omega_w[0])
                    + r[1][2] * (child.omega_w[1] - parent.omega_w[1])
                    + r[2][2] * (child.omega_w[2] - parent.omega_w[2]))
        parent = body_port(s, links[i + 1], DISTAL_PORT)


@njit(cache=True, error_model='numpy')
def normalise_quaternions(x, n_links):
    """Renormalise the quaternion of each of the ``n_links`` links of ``x`` in place."""
    for i in range(n_links):
        start = STATE_SIZE * i + 3
        norm = math.sqrt(x[start] ** 2 + x[start + 1] ** 2 + x[start + 2] ** 2
                         + x[start + 3] ** 2)
        for k in range(4):
            x[start + k] /= norm


@dataclass
class ChainOutputs:
    """
    Everything the model reports at one instant (arrays have one row per link/joint).

    :ivar joint_angles: θ_i [rad] (θ2 relative to link 1)
    :ivar joint_rates: relative angular velocity about each joint z [rad/s]
    :ivar tilt_angles: (α, β) tilt of each joint about its x, y axes [rad]
    :ivar joint_displacements: translational spring displacement, joint frames [m]
    :ivar cm_positions: link centres of mass, world frame [m]
    :ivar link_momenta: link translational momenta, world frame [kg·m/s]
    :ivar link_orientations: link quaternions (w, x, y, z)
    :ivar end_effector: tip of the last link, world frame [m]
    :ivar reaction_forces: force of each joint on its child, joint frame [N]
    :ivar reaction_torques: torque of each joint on its child, joint frame [N·m]
    :ivar kinetic_energy: [J]; :ivar spring_energy: [J]; :ivar gravity_energy: [J]
    :ivar dissipated_power: [W]; :ivar actuator_power: [W]
    :ivar actuator_work: integrated actuator power [J]
    :ivar dissipated_energy: integrated dissipated power [J]
    """

    joint_angles: np.ndarray
    joint_rates: np.ndarray
    tilt_angles: np.ndarray
    joint_displacements: np.ndarray
    cm_positions: np.ndarray
    link_momenta: np.ndarray
    link_orientations: np.ndarray
    end_effector: np.ndarray
    reaction_forces: np.ndarray
    reaction_torques: np.ndarray
    kinetic_energy: float
    spring_energy: float
    gravity_energy: float
    dissipated_power: float
    actuator_power: float
    actuator_work: float
    dissipated_energy: float

    @property
    def stored_energy(self):
        """Kinetic + spring + gravity energy [J]."""
        return self.kinetic_energy + self.spring_energy + self.gravity_energy


class SerialChain:
    """
    N rigid links on N flexible joints, the first joint to the ground.

    :param links: list of :class:`RigidLink`, base first
    :param joints: list of :class:`FlexibleJoint`, joint i carries link i
    :param ground: :class:`Ground`, joint 1's frame (default: the world frame)
    :ivar link_parameters: (n + 1, LINK_PARAMETERS) packed rows the compiled code reads: the
        ground's, then one per link
    :ivar joint_parameters: (n, JOINT_PARAMETERS) packed joint rows
    """

    def __init__(self, links, joints, ground=None):
        if len(links) != len(joints) or not links:
            raise ValueError('a chain needs as many joints as links, at least one; '
                             f'got {len(links)} links and {len(joints)} joints')
        self.links = list(links)
        self.joints = list(joints)
        self.ground = Ground() if ground is None else ground
        self.n_links = len(links)
        self.state_size = STATE_SIZE * self.n_links + 2
        self._slices = [slice(STATE_SIZE * i, STATE_SIZE * (i + 1))
                        for i in range(self.n_links)]
        self.actuator_work_index = self.state_size - 2
        self.dissipated_energy_index = self.state_size - 1
        self.link_parameters = np.array(
            [self.ground.packed()] + [link.packed() for link in self.links]).reshape(
            self.n_links + 1, LINK_PARAMETERS)
        self.joint_parameters = np.array([joint.packed() for joint in self.joints]).reshape(
            self.n_links, JOINT_PARAMETERS)

    @classmethod
    def from_parameters(cls, model):
        """Build the chain from a :class:`~planar2dof_sim.assembly.ModelParameters`."""
        gravity_w = np.array([0.0, 0.0, -model.gravity])
        link_names = numbered_names('link', model.n_links)
        joint_names = numbered_names('joint', model.n_links)
        links = [RigidLink.cylinder(link_names[i], model.mass[i], model.length[i],
                                    model.radius[i], gravity_w) for i in range(model.n_links)]
        joints = [FlexibleJoint(joint_names[i],
                                (model.k_xy[i], model.k_xy[i], model.k_z[i]),
                                (model.c_xy[i], model.c_xy[i], model.c_z[i]),
                                (model.k_tilt[i], model.k_tilt[i]),
                                (model.c_tilt[i], model.c_tilt[i]),
                                model.gap[i]) for i in range(model.n_links)]
        return cls(links, joints)

    def checked_state(self, x):
        """Return ``x`` as the float64 state vector compiled code takes; ValueError if not."""
        return _float_vector(x, self.state_size, 'the state')

    def checked_torques(self, motor_torques):
        """Return the joint torques as compiled code takes them [N·m]; ValueError if not."""
        return _float_vector(motor_torques, self.n_links, 'motor_torques')

    def initial_state(self, joint_angles):
        """
        Return the state of the arm at rest at the given angles, springs at rest length.

        :param joint_angles: θ_i [rad], one per joint
        :return: state vector (energy accounts zero)
        """
        joint_angles = np.asarray(joint_angles, dtype=float)
        if joint_angles.shape != (self.n_links,):
            raise ValueError(f'joint_angles must have {self.n_links} entries; '
                             f'got shape {joint_angles.shape}')
        x = np.zeros(self.state_size)
        parent = self.ground.distal_port()
        for link, joint, angle, sl in zip(self.links, self.joints, joint_angles, self._slices):
            # The child's port: the joint frame turned by θ about its z, the gap along it.
            link.place(np.asarray(parent.position_w)
                       + np.asarray(parent.rotation) @ joint.rest_offset_j,
                       quaternion.multiply(parent.quaternion, quaternion.about_z(angle)), x[sl])
            parent = link.distal_port(link.state(x[sl]))
        return x

    def link_states(self, x):
        """Return the :data:`~planar2dof_sim.model.rigid_link.LinkState` of every link."""
        x = self.checked_state(x)
        return [link.state(x[sl]) for link, sl in zip(self.links, self._slices)]

    def derivative(self, x, motor_torques):
        """
        Return ẋ = f(x, τ).

        :param x: state vector
        :param motor_torques: actuator torque of each joint about its z axis [N·m]
        :return: state derivative (same layout as ``x``)
        """
        xdot = np.empty(self.state_size)
        chain_derivative(self.checked_state(x), self.checked_torques(motor_torques),
                         self.link_parameters, self.joint_parameters, xdot)
        return xdot

    def joint_angles(self, x):
        """Return the joint angles [rad] and rates [rad/s] (what the encoders measure)."""
        angles = np.empty(self.n_links)
        rates = np.empty(self.n_links)
        chain_joint_angles(self.checked_state(x), self.link_parameters, angles, rates)
        return angles, rates

    def outputs(self, x, motor_torques):
        """Return the :class:`ChainOutputs` at state ``x`` under the given motor torques."""
        x = self.checked_state(x)
        table = np.empty((self.n_links, OUT_COLUMNS))
        totals = np.empty(TOTAL_ENTRIES)
        chain_outputs(x, self.checked_torques(motor_torques), self.link_parameters,
                      self.joint_parameters, table, totals)
        return ChainOutputs(
            joint_angles=table[:, OUT_ANGLE],
            joint_rates=table[:, OUT_RATE],
            tilt_angles=table[:, OUT_TILT:OUT_TILT + 2],
            joint_displacements=table[:, OUT_DISPLACEMENT:OUT_DISPLACEMENT + 3],
            cm_positions=table[:, OUT_CM:OUT_CM + 3],
            link_momenta=table[:, OUT_MOMENTUM:OUT_MOMENTUM + 3],
            link_orientations=table[:, OUT_ORIENTATION:OUT_ORIENTATION + 4],
            end_effector=totals[TOTAL_END_EFFECTOR:TOTAL_END_EFFECTOR + 3],
            reaction_forces=table[:, OUT_FORCE:OUT_FORCE + 3],
            reaction_torques=table[:, OUT_TORQUE:OUT_TORQUE + 3],
            kinetic_energy=float(totals[TOTAL_KINETIC]),
            spring_energy=float(totals[TOTAL_SPRING]),
            gravity_energy=float(totals[TOTAL_GRAVITY]),
            dissipated_power=float(totals[TOTAL_DISSIPATED]),
            actuator_power=float(totals[TOTAL_ACTUATOR]),
            actuator_work=float(x[self.actuator_work_index]),
            dissipated_energy=float(x[self.dissipated_energy_index]),
        )

    def output_arrays(self, states, motor_torques):
        """
        Return what :meth:`outputs` reports, for many states at once, as two arrays.

        :param states: (m, state_size) array, one state per row
        :param motor_torques: (m, n_links) torques, one row per state [N·m]
        :return: (tables, totals): (m, n_links, :data:`OUT_COLUMNS`) per-joint values in the
            columns ``OUT_ANGLE`` … ``OUT_TORQUE``, and (m, :data:`TOTAL_ENTRIES`) chain
            totals in ``TOTAL_END_EFFECTOR`` … ``TOTAL_ACTUATOR`` (SI units as in
            :class:`ChainOutputs`)
        """
        states = np.ascontiguousarray(states, dtype=np.float64)
        torques = np.ascontiguousarray(motor_torques, dtype=np.float64)
        m = states.shape[0]
        if states.shape != (m, self.state_size) or torques.shape != (m, self.n_links):
            raise ValueError(f'states must be (m, {self.state_size}) and motor_torques '
                             f'(m, {self.n_links}); got {states.shape} and {torques.shape}')
        tables = np.empty((m, self.n_links, OUT_COLUMNS))
        totals = np.empty((m, TOTAL_ENTRIES))
        chain_outputs_along(states, torques, self.link_parameters, self.joint_parameters,
                            tables, totals)
        return tables, totals

    def normalise(self, x):
        """Renormalise every link quaternion in place (integration drifts their norm)."""
        normalise_quaternions(x, self.n_links)
        return x


def _float_vector(values, size, what):
    """Return ``values`` as a contiguous float64 vector of ``size`` entries (for compiled code)."""
    vector = np.ascontiguousarray(values, dtype=np.float64)
    if vector.shape != (size,):
        raise ValueError(f'{what} must have {size} entries; got shape {vector.shape}')
    return vector
