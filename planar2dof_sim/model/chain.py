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
proximal port. The chain gathers the joint efforts on every body (the 0-junctions of each
body's velocity and angular velocity) and writes ẋ = f(x, τ).

State vector: the 13 states of each link in order, then two energy accounts, the actuator
work [J] and the dissipated energy [J], integrated with the rest so that the energy balance
can be checked to the integrator's tolerance.
"""

from dataclasses import dataclass

import numpy as np

from . import rigid_link
from .elements import ModulatedTransformer
from .joint import FlexibleJoint
from .rigid_link import Ground, RigidLink

torque_of = ModulatedTransformer.torque_of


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
    """

    def __init__(self, links, joints):
        if len(links) != len(joints) or not links:
            raise ValueError('a chain needs as many joints as links, at least one; '
                             f'got {len(links)} links and {len(joints)} joints')
        self.links = list(links)
        self.joints = list(joints)
        self.ground = Ground()
        self.n_links = len(links)
        self.state_size = rigid_link.STATE_SIZE * self.n_links + 2
        self._slices = [slice(rigid_link.STATE_SIZE * i, rigid_link.STATE_SIZE * (i + 1))
                        for i in range(self.n_links)]
        self.actuator_work_index = self.state_size - 2
        self.dissipated_energy_index = self.state_size - 1

    @classmethod
    def from_parameters(cls, model):
        """Build the chain from a :class:`~planar2dof_sim.params.ModelParameters`."""
        gravity_w = np.array([0.0, 0.0, -model.gravity])
        links = [RigidLink(f'link{i + 1}', model.mass[i], model.length[i], model.radius[i],
                           gravity_w) for i in range(model.n_links)]
        joints = [FlexibleJoint(f'joint{i + 1}',
                                (model.k_xy[i], model.k_xy[i], model.k_z[i]),
                                (model.c_xy[i], model.c_xy[i], model.c_z[i]),
                                (model.k_tilt[i], model.k_tilt[i]),
                                (model.c_tilt[i], model.c_tilt[i]),
                                model.gap[i]) for i in range(model.n_links)]
        return cls(links, joints)

    def initial_state(self, joint_angles):
        """
        Return the state of the arm at rest, flat, springs at their rest length.

        :param joint_angles: θ_i [rad], one per joint
        :return: state vector (energy accounts zero)
        """
        joint_angles = np.asarray(joint_angles, dtype=float)
        if joint_angles.shape != (self.n_links,):
            raise ValueError(f'joint_angles must have {self.n_links} entries; '
                             f'got shape {joint_angles.shape}')
        x = np.zeros(self.state_size)
        parent = self.ground.distal_port()
        heading = 0.0
        for link, joint, angle, sl in zip(self.links, self.joints, joint_angles, self._slices):
            heading += angle
            link.place(parent.position_w + parent.rotation @ joint.rest_offset_j, heading, x[sl])
            parent = link.distal_port(link.state(x[sl]))
        return x

    def link_states(self, x):
        """Return the :class:`~planar2dof_sim.model.rigid_link.LinkState` of every link."""
        return [link.state(x[sl]) for link, sl in zip(self.links, self._slices)]

    def _ports(self, states):
        """Return (parent port, child port) of every joint."""
        parents = [self.ground.distal_port()] + [
            link.distal_port(s) for link, s in zip(self.links[:-1], states[:-1])]
        children = [link.proximal_port(s) for link, s in zip(self.links, states)]
        return parents, children

    def _interactions(self, states, motor_torques):
        parents, children = self._ports(states)
        return parents, children, [joint.interact(p, c, tau) for joint, p, c, tau in
                                   zip(self.joints, parents, children, motor_torques)]

    def derivative(self, x, motor_torques):
        """
        Return ẋ = f(x, τ).

        :param x: state vector
        :param motor_torques: actuator torque of each joint about its z axis [N·m]
        :return: state derivative (same layout as ``x``)
        """
        states = self.link_states(x)
        parents, children, interactions = self._interactions(states, motor_torques)
        forces = [np.zeros(3) for _ in states]
        torques = [np.zeros(3) for _ in states]
        for i, (parent, child, act) in enumerate(zip(parents, children, interactions)):
            forces[i] += act.force_child_w
            torques[i] += act.torque_child_w + torque_of(act.force_child_w, child.lever_w)
            if i > 0:
                forces[i - 1] += act.force_parent_w
                torques[i - 1] += (act.torque_parent_w
                                   + torque_of(act.force_parent_w, parent.lever_w))
        xdot = np.empty_like(x)
        for link, s, sl, f, t in zip(self.links, states, self._slices, forces, torques):
            link.derivative(s, f, t, xdot[sl])
        xdot[self.actuator_work_index] = sum(a.actuator_power for a in interactions)
        xdot[self.dissipated_energy_index] = sum(a.dissipated_power for a in interactions)
        return xdot

    def joint_angles(self, x):
        """Return the joint angles [rad] and rates [rad/s] (what the encoders measure)."""
        states = self.link_states(x)
        parents, children = self._ports(states)
        angles = np.array([j.angle(p, c) for j, p, c in zip(self.joints, parents, children)])
        rates = np.array([(p.rotation.T @ (c.omega_w - p.omega_w))[2]
                          for p, c in zip(parents, children)])
        return angles, rates

    def outputs(self, x, motor_torques):
        """Return the :class:`ChainOutputs` at state ``x`` under the given motor torques."""
        states = self.link_states(x)
        parents, children, interactions = self._interactions(states, motor_torques)
        joints = list(zip(self.joints, parents, children))
        return ChainOutputs(
            joint_angles=np.array([j.angle(p, c) for j, p, c in joints]),
            joint_rates=np.array([a.relative_omega_j[2] for a in interactions]),
            tilt_angles=np.array([j.tilt_spring.angles(j.child_axis(p, c)) for j, p, c in joints]),
            joint_displacements=np.array([a.displacement_j for a in interactions]),
            cm_positions=np.array([s.position_w for s in states]),
            link_momenta=np.array([s.momentum_w for s in states]),
            link_orientations=np.array([s.quaternion / np.linalg.norm(s.quaternion)
                                        for s in states]),
            end_effector=self.links[-1].distal_port(states[-1]).position_w,
            reaction_forces=np.array([a.force_j for a in interactions]),
            reaction_torques=np.array([a.torque_j for a in interactions]),
            kinetic_energy=sum(link.kinetic_energy(s) for link, s in zip(self.links, states)),
            spring_energy=sum(j.spring_energy(p, c) for j, p, c in joints),
            gravity_energy=sum(link.weight.potential(s.position_w)
                               for link, s in zip(self.links, states)),
            dissipated_power=sum(a.dissipated_power for a in interactions),
            actuator_power=sum(a.actuator_power for a in interactions),
            actuator_work=float(x[self.actuator_work_index]),
            dissipated_energy=float(x[self.dissipated_energy_index]),
        )

    def normalise(self, x):
        """Renormalise every link quaternion in place (integration drifts their norm)."""
        for sl in self._slices:
            q = x[sl][rigid_link.ORIENTATION]
            q /= np.linalg.norm(q)
        return x
