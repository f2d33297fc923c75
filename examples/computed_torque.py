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
Computed-torque control of the planar two-link arm on its rigid model (no ROS).

The law, per control step, with e = q_des − q [rad] and ė = q̇_des − q̇ [rad/s]::

    τ = M(q) (q̈_des + Kp e + Kd ė) + C(q, q̇) q̇        [N·m], then |τ_j| ≤ effort_limit_j

M and C belong to the rigid planar two-link arm: solid cylinders of mass m_i, length L_i
and radius r_i along body x, centre of mass at L_i/2, each turning about the joint axis z
with the centroidal moment I_i = m_i (3 r_i² + L_i²) / 12; θ2 is relative to link 1, τ1
acts between the ground and link 1, τ2 between the links. Gravity acts along −z, parallel
to the joint axes, so it adds no torque about them and the rigid model has no gravity
term. On the rigid model the closed loop is ë + Kd ė + Kp e = 0 for each joint; the
plant's compliant joints are what the gains have to live with.

Plain Python floats throughout: ``examples/computed_torque_controller.py`` runs the law
as a ROS node, and an offline loop (``closed_loop.run(values, controller=...)``) runs the
very same arithmetic, so the two agree bit for bit.
"""

from dataclasses import dataclass
import math


@dataclass(frozen=True)
class RigidTwoLinkArm:
    """
    Inertia of the rigid planar two-link arm, from the links' sizes.

    :param mass: (m1, m2) [kg]
    :param length: (L1, L2) [m]
    :param radius: (r1, r2) [m]
    """

    mass: tuple
    length: tuple
    radius: tuple

    def __post_init__(self):
        """Check that there are two links."""
        if not len(self.mass) == len(self.length) == len(self.radius) == 2:
            raise ValueError(f'a two-link arm needs two masses, lengths and radii, not '
                             f'{self.mass}, {self.length}, {self.radius}')

    def mass_matrix(self, q):
        """
        Return M(q), the joint-space inertia [kg·m²], as rows ((M11, M12), (M21, M22)).

        :param q: joint angles (θ1, θ2) [rad], θ2 relative to link 1
        """
        (m1, m2), (l1, l2), (r1, r2) = self.mass, self.length, self.radius
        i1 = m1 * (3.0 * r1 * r1 + l1 * l1) / 12.0
        i2 = m2 * (3.0 * r2 * r2 + l2 * l2) / 12.0
        a1, a2 = 0.5 * l1, 0.5 * l2
        coupling = m2 * l1 * a2 * math.cos(q[1])
        m22 = i2 + m2 * a2 * a2
        m12 = m22 + coupling
        m11 = i1 + m1 * a1 * a1 + m2 * l1 * l1 + m22 + 2.0 * coupling
        return ((m11, m12), (m12, m22))

    def coriolis(self, q, qd):
        """
        Return C(q, q̇) q̇, the Coriolis and centrifugal torques [N·m], per joint.

        :param q: joint angles [rad]
        :param qd: joint rates [rad/s]
        """
        h = self.mass[1] * self.length[0] * 0.5 * self.length[1] * math.sin(q[1])
        return (-h * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]), h * qd[0] * qd[0])


class ComputedTorqueLaw:
    """
    The computed-torque law of both joints; it holds no state between steps.

    :param arm: :class:`RigidTwoLinkArm` of the run's links
    :param kp: (Kp1, Kp2) position gains [1/s²]
    :param kd: (Kd1, Kd2) rate gains [1/s]
    :param effort_limit: (limit1, limit2) symmetric saturation [N·m]
    """

    def __init__(self, arm, kp, kd, effort_limit):
        self.arm = arm
        self.kp = tuple(float(v) for v in kp)
        self.kd = tuple(float(v) for v in kd)
        self.effort_limit = tuple(float(v) for v in effort_limit)

    def __call__(self, q, qd, q_des, qd_des, qdd_des):
        """
        Return the saturated efforts (τ1, τ2) [N·m] for one control step.

        :param q: measured joint angles [rad]; :param qd: measured joint rates [rad/s]
        :param q_des: setpoint angles [rad]; :param qd_des: setpoint rates [rad/s]
        :param qdd_des: setpoint accelerations [rad/s²]
        """
        q, qd = [float(v) for v in q], [float(v) for v in qd]
        # The acceleration the rigid arm is asked for: feedforward plus PD on the error.
        command = [float(qdd_des[j]) + self.kp[j] * (float(q_des[j]) - q[j])
                   + self.kd[j] * (float(qd_des[j]) - qd[j]) for j in range(2)]
        inertia = self.arm.mass_matrix(q)
        bias = self.arm.coriolis(q, qd)
        efforts = [inertia[j][0] * command[0] + inertia[j][1] * command[1] + bias[j]
                   for j in range(2)]
        return tuple(min(max(effort, -limit), limit)
                     for effort, limit in zip(efforts, self.effort_limit))
