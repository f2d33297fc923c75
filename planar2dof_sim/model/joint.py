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
- end stops (optional, a URDF joint's position limits): past a limit the joint angle θ
  meets a C element (stiffness k_s) and an R element (damping c_s) in parallel, effort
  −k_s δ − c_s θ̇ on θ (δ the angle past the limit, zero inside the limits), applied along
  θ's own direction (:func:`end_stop_torque`), about joint z when the joint is not tilted.
  Its energy ½ k_s δ² is counted with the springs and its power c_s θ̇² with the dampers.
"""

from collections import namedtuple
import math

from numba import njit
import numpy as np

from . import quaternion
from .elements import (add, cross, Damper, damper_dissipation, damper_effort, dot, mat_t_vec,
                       mat_vec, neg, Spring, spring_effort, spring_energy, sub, vec3)

#: Layout of a joint's packed parameter row (:meth:`FlexibleJoint.packed`): translational
#: stiffness K_t [N/m] and damping C_t [N·s/m] (x, y, z), tilt stiffness (k_x, k_y)
#: [N·m/rad], rotational damping (c_x, c_y, 0) [N·m·s/rad], spring rest offset (0, 0, gap) [m],
#: the end stops' lower and upper limits [rad] (∓inf: none), stiffness k_s [N·m/rad] and
#: damping c_s [N·m·s/rad].
(STIFFNESS, DAMPING, TILT_STIFFNESS, TILT_DAMPING, REST_OFFSET, LIMITS, STOP_STIFFNESS,
 STOP_DAMPING) = 0, 3, 6, 8, 11, 14, 16, 17
JOINT_PARAMETERS = 18

#: What a joint does to its two bodies at one instant (3-tuples): force_child_w and
#: torque_child_w (on the child at its port, world frame [N], [N·m]), force_parent_w and
#: torque_parent_w (on the parent), force_j and torque_j (on the child, joint frame),
#: displacement_j (translational spring displacement d [m]), relative_omega_j
#: (ω_child − ω_parent, joint frame [rad/s]), dissipated_power [W] (into the R elements),
#: actuator_power [W] (delivered by the motor).
JointInteraction = namedtuple('JointInteraction', (
    'force_child_w', 'torque_child_w', 'force_parent_w', 'torque_parent_w', 'force_j',
    'torque_j', 'displacement_j', 'relative_omega_j', 'dissipated_power', 'actuator_power'))


@njit(cache=True, error_model='numpy')
def tilt_angles(u_j):
    """Return the tilt α, β [rad] of the child z axis ``u_j`` (joint frame)."""
    return math.atan2(-u_j[1], u_j[2]), math.atan2(u_j[0], u_j[2])


@njit(cache=True, error_model='numpy')
def tilt_energy(stiffness_xy, u_j):
    """Return the tilt spring's stored energy ½(k_x α² + k_y β²) [J], k [N·m/rad]."""
    alpha, beta = tilt_angles(u_j)
    return 0.5 * (stiffness_xy[0] * alpha * alpha + stiffness_xy[1] * beta * beta)


@njit(cache=True, error_model='numpy')
def tilt_torque_on_child(stiffness_xy, u_j):
    """
    Return the tilt spring torque on the child, joint frame [N·m].

    For a small rotation δφ of the child, δu = δφ × u, so δV = δφ·(u × ∇V): the torque
    is −u × ∇V.
    """
    ux, uy, uz = u_j[0], u_j[1], u_j[2]
    alpha, beta = tilt_angles(u_j)
    a = stiffness_xy[0] * alpha / (uy * uy + uz * uz)
    b = stiffness_xy[1] * beta / (ux * ux + uz * uz)
    return neg(cross(u_j, (b * uz, -a * uz, a * uy - b * ux)))


@njit(cache=True, error_model='numpy')
def child_axis(parent, child):
    """Return the child's z axis in the joint frame (the tilt spring's coordinate)."""
    r = child.rotation
    return mat_t_vec(parent.rotation, (r[0][2], r[1][2], r[2][2]))


@njit(cache=True, error_model='numpy')
def joint_displacement(parent, child, rest_offset_j):
    """Return (Δ_w, d_j): port separation [m] and spring displacement in the joint frame."""
    separation_w = sub(child.position_w, parent.position_w)
    return separation_w, sub(mat_t_vec(parent.rotation, separation_w), rest_offset_j)


@njit(cache=True, error_model='numpy')
def joint_angle(parent, child):
    """Return the joint angle: the child's twist about joint z relative to the parent [rad]."""
    relative = quaternion.multiply_t(quaternion.conjugate_t(parent.quaternion), child.quaternion)
    return quaternion.twist_angle(relative)


@njit(cache=True, error_model='numpy')
def end_stop_penetration(parent, child, packed):
    """Return δ, how far the joint angle is past a limit [rad] (0 inside, no limits: 0)."""
    lower, upper = packed[LIMITS], packed[LIMITS + 1]
    if lower == -math.inf and upper == math.inf:
        return 0.0
    angle = joint_angle(parent, child)
    if angle > upper:
        return angle - upper
    if angle < lower:
        return angle - lower
    return 0.0


@njit(cache=True, error_model='numpy')
def end_stop_torque(parent, child, omega_rel_j, penetration, packed):
    """
    Return (torque on the child, joint frame [N·m], dissipated power [W]) of the end stop.

    The stop's C element stores ½ k_s δ² of the twist angle θ, whose rate is not ω_rel,z
    once the joint tilts: with q = (w, x, y, z) the child's rotation relative to the joint
    frame and ω_c the relative angular velocity in the child's port frame, θ̇ = g·ω_c with
    g = (zx − wy, wx + zy, w² + z²) / (w² + z²). The effort −(k_s δ + c_s θ̇) g (child
    frame) therefore delivers exactly −(k_s δ + c_s θ̇) θ̇: the spring conserves energy and
    the damper dissipates c_s θ̇², at any tilt.
    """
    q = quaternion.multiply_t(quaternion.conjugate_t(parent.quaternion), child.quaternion)
    w, x, y, z = q[0], q[1], q[2], q[3]
    twist_norm = w * w + z * z
    g_c = ((z * x - w * y) / twist_norm, (w * x + z * y) / twist_norm, 1.0)
    relative = quaternion.rotation(q)  # child port frame to joint frame
    twist_rate = dot(g_c, mat_t_vec(relative, omega_rel_j))
    effort = -packed[STOP_STIFFNESS] * penetration - packed[STOP_DAMPING] * twist_rate
    return (mat_vec(relative, (effort * g_c[0], effort * g_c[1], effort * g_c[2])),
            packed[STOP_DAMPING] * twist_rate * twist_rate)


@njit(cache=True, error_model='numpy')
def joint_interaction(parent, child, motor_torque, packed):
    """
    Return the :data:`JointInteraction` of two ports under a motor torque.

    :param parent: parent :data:`~planar2dof_sim.model.rigid_link.Port`
    :param child: child port
    :param motor_torque: actuator torque about the joint z axis, on the child [N·m]
    :param packed: the joint's parameter row (:data:`STIFFNESS` … :data:`STOP_DAMPING`)
    """
    frame = parent.rotation
    separation_w, d_j = joint_displacement(parent, child, vec3(packed, REST_OFFSET))
    d_rate_j = mat_t_vec(frame, sub(sub(child.velocity_w, parent.velocity_w),
                                    cross(parent.omega_w, separation_w)))
    damping = vec3(packed, DAMPING)
    force_j = neg(add(spring_effort(vec3(packed, STIFFNESS), d_j),
                      damper_effort(damping, d_rate_j)))

    omega_rel_j = mat_t_vec(frame, sub(child.omega_w, parent.omega_w))
    tilt_damping = vec3(packed, TILT_DAMPING)
    torque_j = sub(tilt_torque_on_child((packed[TILT_STIFFNESS], packed[TILT_STIFFNESS + 1]),
                                        child_axis(parent, child)),
                   damper_effort(tilt_damping, omega_rel_j))
    dissipated = (damper_dissipation(damping, d_rate_j)
                  + damper_dissipation(tilt_damping, omega_rel_j))
    penetration = end_stop_penetration(parent, child, packed)
    if penetration != 0.0:
        stop_j, stop_dissipated = end_stop_torque(parent, child, omega_rel_j, penetration,
                                                  packed)
        torque_j = add(torque_j, stop_j)
        dissipated += stop_dissipated
    torque_j = (torque_j[0], torque_j[1], torque_j[2] + motor_torque)

    force_w = mat_vec(frame, force_j)
    torque_w = mat_vec(frame, torque_j)
    return JointInteraction(
        force_w, torque_w, neg(force_w), sub(cross(force_w, separation_w), torque_w),
        force_j, torque_j, d_j, omega_rel_j, dissipated, motor_torque * omega_rel_j[2])


@njit(cache=True, error_model='numpy')
def joint_spring_energy(parent, child, packed):
    """Return the energy stored in the translational, tilt and end-stop springs [J]."""
    _, d_j = joint_displacement(parent, child, vec3(packed, REST_OFFSET))
    penetration = end_stop_penetration(parent, child, packed)
    return (spring_energy(vec3(packed, STIFFNESS), d_j)
            + tilt_energy((packed[TILT_STIFFNESS], packed[TILT_STIFFNESS + 1]),
                          child_axis(parent, child))
            + 0.5 * packed[STOP_STIFFNESS] * penetration * penetration)


class TiltSpring:
    """
    C element on the tilt of the child's z axis u, expressed in the joint frame.

    Tilt coordinates are the projected angles α = atan2(−u_y, u_z) about joint x and
    β = atan2(u_x, u_z) about joint y, exact for a tilt about one axis; the stored energy is
    ½(k_x α² + k_y β²) and the torque is its exact gradient, so the model stays conservative
    at any tilt.

    :param stiffness_xy: (k_x, k_y) [N·m/rad]
    """

    angles = staticmethod(tilt_angles)

    def __init__(self, stiffness_xy):
        self.k_x, self.k_y = (float(k) for k in stiffness_xy)

    def energy(self, u_j):
        """Return the stored energy [J]."""
        return tilt_energy((self.k_x, self.k_y), u_j)

    def torque_on_child(self, u_j):
        """Return the spring torque on the child, joint frame [N·m]."""
        return np.array(tilt_torque_on_child((self.k_x, self.k_y), u_j))


class EndStop:
    """
    C and R elements about joint z that act past a position limit (the joint's end stops).

    :param lower: lower limit of the joint angle [rad] (−inf: none)
    :param upper: upper limit [rad] (inf: none)
    :param stiffness: k_s [N·m/rad]
    :param damping: c_s [N·m·s/rad]
    """

    def __init__(self, lower, upper, stiffness, damping):
        if not lower < upper:
            raise ValueError(f'end stop: lower limit {lower} rad must be below the upper '
                             f'limit {upper} rad')
        self.lower, self.upper = float(lower), float(upper)
        self.stiffness, self.damping = float(stiffness), float(damping)


#: No end stops: the joint turns freely (a continuous joint, or the paper's arm).
FREE = EndStop(-math.inf, math.inf, 0.0, 0.0)


class FlexibleJoint:
    """
    A revolute joint about z made of springs and dampers in the other five directions.

    The chain reads the parameters through :meth:`packed` when it is built; change a joint
    by building a new chain.

    :param name: joint name, e.g. ``joint1`` (a URDF joint name for a read arm)
    :param stiffness_xyz: translational stiffness (k_x, k_y, k_z) [N/m]
    :param damping_xyz: translational damping (c_x, c_y, c_z) [N·s/m]
    :param tilt_stiffness_xy: rotational stiffness about joint x, y [N·m/rad]
    :param tilt_damping_xy: rotational damping about joint x, y [N·m·s/rad]
    :param gap: spring rest length along joint z between the two attachment points [m]
    :param end_stop: :class:`EndStop` (default :data:`FREE`)
    :param effort_limit: the actuator's symmetric torque limit [N·m] (the plant saturates
        commands to it; inf: none)
    """

    child_axis = staticmethod(child_axis)
    angle = staticmethod(joint_angle)

    def __init__(self, name, stiffness_xyz, damping_xyz, tilt_stiffness_xy, tilt_damping_xy,
                 gap=0.0, end_stop=FREE, effort_limit=math.inf):
        self.name = name
        self.translational_spring = Spring(stiffness_xyz)
        self.translational_damper = Damper(damping_xyz)
        self.tilt_spring = TiltSpring(tilt_stiffness_xy)
        self.tilt_damper = Damper([tilt_damping_xy[0], tilt_damping_xy[1], 0.0])
        self.rest_offset_j = np.array([0.0, 0.0, float(gap)])
        self.end_stop = end_stop
        self.effort_limit = float(effort_limit)
        self._packed = self.packed()

    def packed(self):
        """Return the parameter row the compiled laws read (layout :data:`STIFFNESS` …)."""
        row = np.empty(JOINT_PARAMETERS)
        row[STIFFNESS:STIFFNESS + 3] = self.translational_spring.stiffness
        row[DAMPING:DAMPING + 3] = self.translational_damper.damping
        row[TILT_STIFFNESS:TILT_STIFFNESS + 2] = (self.tilt_spring.k_x, self.tilt_spring.k_y)
        row[TILT_DAMPING:TILT_DAMPING + 3] = self.tilt_damper.damping
        row[REST_OFFSET:REST_OFFSET + 3] = self.rest_offset_j
        row[LIMITS:LIMITS + 2] = (self.end_stop.lower, self.end_stop.upper)
        row[STOP_STIFFNESS] = self.end_stop.stiffness
        row[STOP_DAMPING] = self.end_stop.damping
        return row

    def displacement(self, parent, child):
        """Return (Δ_w, d_j): port separation [m] and spring displacement in the joint frame."""
        return joint_displacement(parent, child, vec3(self._packed, REST_OFFSET))

    def interact(self, parent, child, motor_torque):
        """
        Return the :data:`JointInteraction` of two ports under a motor torque.

        :param parent: parent :data:`~planar2dof_sim.model.rigid_link.Port`
        :param child: child port
        :param motor_torque: actuator torque about the joint z axis, on the child [N·m]
        """
        return joint_interaction(parent, child, float(motor_torque), self._packed)

    def spring_energy(self, parent, child):
        """Return the energy stored in the translational and tilt springs [J]."""
        return joint_spring_energy(parent, child, self._packed)
