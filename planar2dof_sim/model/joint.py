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
A flexible joint: C and R elements on the relative flows of two ports, plus the motor.

The joint frame is the parent's port frame (the ground frame for joint 1, fixed in link 1
for joint 2). With Δ = x_child − x_parent the separation of the two attachment points
(world frame) and R_j the joint frame:

- translation (x, y, z): a 1-junction of common flow ḋ joins a C element (stiffness K_t)
  and an R element (damping C_t); d = R_jᵀΔ − (0, 0, gap) is the spring displacement in the
  joint frame and ḋ = R_jᵀ(v_child − v_parent − ω_parent × Δ) its rate seen from the joint
  frame. The effort F_j = K_t d + C_t ḋ pulls the child back and pushes the parent, and the
  parent also takes the moment Δ × F that the joint frame carries, so the pair of wrenches
  has zero resultant moment and exactly the power F_j·ḋ.
- tilt (about joint x and y): a C element on the tilt of the child's z axis and an R element
  on the relative angular velocity ω_rel,j = R_jᵀ(ω_child − ω_parent), x and y components.
- rotation about joint z is free: the actuator (an effort source, the PID torque) acts
  equal and opposite on the two bodies about the joint z axis.
"""

import math

import numpy as np

from . import quaternion
from .elements import cross, Damper, Spring


class TiltSpring:
    """
    C element on the tilt of the child's z axis u, expressed in the joint frame.

    Tilt coordinates are the projected angles α = atan2(−u_y, u_z) about joint x and
    β = atan2(u_x, u_z) about joint y, exact for a tilt about one axis; the stored energy is
    ½(k_x α² + k_y β²) and the torque is its exact gradient, so the model stays conservative
    at any tilt.

    :param stiffness_xy: (k_x, k_y) [N·m/rad]
    """

    def __init__(self, stiffness_xy):
        self.k_x, self.k_y = (float(k) for k in stiffness_xy)

    @staticmethod
    def angles(u_j):
        """Return the tilt α, β [rad] of the child z axis ``u_j`` (joint frame)."""
        return math.atan2(-u_j[1], u_j[2]), math.atan2(u_j[0], u_j[2])

    def energy(self, u_j):
        """Return the stored energy [J]."""
        alpha, beta = self.angles(u_j)
        return 0.5 * (self.k_x * alpha * alpha + self.k_y * beta * beta)

    def torque_on_child(self, u_j):
        """
        Return the spring torque on the child, joint frame [N·m].

        For a small rotation δφ of the child, δu = δφ × u, so δV = δφ·(u × ∇V): the torque
        is −u × ∇V.
        """
        ux, uy, uz = u_j
        alpha, beta = self.angles(u_j)
        a = self.k_x * alpha / (uy * uy + uz * uz)
        b = self.k_y * beta / (ux * ux + uz * uz)
        gradient = np.array([b * uz, -a * uz, a * uy - b * ux])
        return -cross(u_j, gradient)


class JointInteraction:
    """
    What a joint does to its two bodies at one instant.

    :ivar force_child_w: force on the child at its port, world frame [N]
    :ivar torque_child_w: pure torque on the child, world frame [N·m]
    :ivar force_parent_w: force on the parent at its port, world frame [N]
    :ivar torque_parent_w: pure torque on the parent, world frame [N·m]
    :ivar force_j: force the joint exerts on the child, joint frame [N]
    :ivar torque_j: torque the joint exerts on the child, joint frame [N·m]
    :ivar displacement_j: translational spring displacement d, joint frame [m]
    :ivar relative_omega_j: ω_child − ω_parent in the joint frame [rad/s]
    :ivar dissipated_power: power into the R elements [W]
    :ivar actuator_power: power delivered by the motor [W]
    """

    __slots__ = ('force_child_w', 'torque_child_w', 'force_parent_w', 'torque_parent_w',
                 'force_j', 'torque_j', 'displacement_j', 'relative_omega_j',
                 'dissipated_power', 'actuator_power')


class FlexibleJoint:
    """
    A revolute joint about z made of springs and dampers in the other five directions.

    :param name: joint name, e.g. ``joint1``
    :param stiffness_xyz: translational stiffness (k_x, k_y, k_z) [N/m]
    :param damping_xyz: translational damping (c_x, c_y, c_z) [N·s/m]
    :param tilt_stiffness_xy: rotational stiffness about joint x, y [N·m/rad]
    :param tilt_damping_xy: rotational damping about joint x, y [N·m·s/rad]
    :param gap: spring rest length along joint z between the two attachment points [m]
    """

    def __init__(self, name, stiffness_xyz, damping_xyz, tilt_stiffness_xy, tilt_damping_xy,
                 gap=0.0):
        self.name = name
        self.translational_spring = Spring(stiffness_xyz)
        self.translational_damper = Damper(damping_xyz)
        self.tilt_spring = TiltSpring(tilt_stiffness_xy)
        self.tilt_damper = Damper([tilt_damping_xy[0], tilt_damping_xy[1], 0.0])
        self.rest_offset_j = np.array([0.0, 0.0, float(gap)])

    def displacement(self, parent, child):
        """Return (Δ_w, d_j): port separation [m] and spring displacement in the joint frame."""
        separation_w = child.position_w - parent.position_w
        return separation_w, parent.rotation.T @ separation_w - self.rest_offset_j

    @staticmethod
    def child_axis(parent, child):
        """Return the child's z axis in the joint frame (the tilt spring's coordinate)."""
        return parent.rotation.T @ child.rotation[:, 2]

    def interact(self, parent, child, motor_torque):
        """
        Return the :class:`JointInteraction` of two ports under a motor torque.

        :param parent: parent :class:`~planar2dof_sim.model.rigid_link.Port`
        :param child: child port
        :param motor_torque: actuator torque about the joint z axis, on the child [N·m]
        """
        frame = parent.rotation
        separation_w, d_j = self.displacement(parent, child)
        d_rate_j = frame.T @ (child.velocity_w - parent.velocity_w
                              - cross(parent.omega_w, separation_w))
        spring_force = self.translational_spring.effort(d_j)
        damper_force = self.translational_damper.effort(d_rate_j)
        force_j = -(spring_force + damper_force)

        omega_rel_j = frame.T @ (child.omega_w - parent.omega_w)
        torque_j = (self.tilt_spring.torque_on_child(self.child_axis(parent, child))
                    - self.tilt_damper.effort(omega_rel_j))
        torque_j[2] += motor_torque

        force_w = frame @ force_j
        torque_w = frame @ torque_j
        out = JointInteraction()
        out.force_child_w = force_w
        out.torque_child_w = torque_w
        out.force_parent_w = -force_w
        out.torque_parent_w = cross(force_w, separation_w) - torque_w
        out.force_j = force_j
        out.torque_j = torque_j
        out.displacement_j = d_j
        out.relative_omega_j = omega_rel_j
        out.dissipated_power = (self.translational_damper.dissipation(d_rate_j)
                                + self.tilt_damper.dissipation(omega_rel_j))
        out.actuator_power = motor_torque * omega_rel_j[2]
        return out

    def angle(self, parent, child):
        """Return the joint angle: the child's twist about joint z relative to the parent [rad]."""
        relative = quaternion.multiply(quaternion.conjugate(parent.quaternion), child.quaternion)
        return quaternion.twist_angle(relative)

    def spring_energy(self, parent, child):
        """Return the energy stored in the translational and tilt springs [J]."""
        _, d_j = self.displacement(parent, child)
        return (self.translational_spring.energy(d_j)
                + self.tilt_spring.energy(self.child_axis(parent, child)))
